//! Parsing of string options (done once, here) and of numpy arrays into core views.

use allan_core::{AllanError as CoreError, Convention, Kind, Sample, Series, TauGrid};
use numpy::prelude::*;
use numpy::{Element, PyReadonlyArray2};

use crate::error::PyAllanErr;

fn bad(name: &'static str, message: String) -> PyAllanErr {
    PyAllanErr(CoreError::InvalidParameter { name, message })
}

/// `"rate"` | `"phase"`.
pub fn kind(s: &str) -> Result<Kind, PyAllanErr> {
    match s {
        "rate" => Ok(Kind::Rate),
        "phase" => Ok(Kind::Phase),
        other => Err(bad("kind", format!("must be 'rate' or 'phase', got {other:?}"))),
    }
}

/// `"nist"` | `"matlab"`.
pub fn convention(s: &str) -> Result<Convention, PyAllanErr> {
    match s {
        "nist" => Ok(Convention::Nist),
        "matlab" => Ok(Convention::Matlab),
        other => Err(bad("convention", format!("must be 'nist' or 'matlab', got {other:?}"))),
    }
}

/// A grid name, or explicit τ in seconds when `taus` is given.
pub fn grid(name: Option<&str>, n_taus: usize, taus: Option<Vec<f64>>) -> Result<TauGrid, PyAllanErr> {
    if let Some(t) = taus {
        return Ok(TauGrid::Explicit(t));
    }
    match name.unwrap_or("log") {
        "octave" => Ok(TauGrid::Octave),
        "decade" => Ok(TauGrid::Decade),
        "log" => Ok(TauGrid::Log { n_taus }),
        "all" => Ok(TauGrid::All),
        other => Err(bad(
            "taus",
            format!("must be 'octave', 'decade', 'log', 'all' or an array of seconds, got {other:?}"),
        )),
    }
}

/// Zero-copy column views of a C- or Fortran-contiguous `(N, k)` array.
pub fn columns<'a, T: Sample + Element>(
    arr: &'a PyReadonlyArray2<'_, T>,
) -> Result<Vec<Series<'a, T>>, PyAllanErr> {
    let shape = arr.shape();
    let (n, k) = (shape[0], shape[1]);
    let c_order = arr.is_c_contiguous();
    let data = arr
        .as_slice()
        .map_err(|_| bad("data", "must be C- or Fortran-contiguous (internal: call np.ascontiguousarray)".into()))?;
    (0..k)
        .map(|j| if c_order { Series::c_order_column(data, n, k, j) } else { Series::f_order_column(data, n, j) })
        .collect::<Result<Vec<_>, _>>()
        .map_err(PyAllanErr)
}
