//! Binding of `allan_core::oadev`.

use allan_core::{Oadev, Options, Sample, ci, oadev as core_oadev};
use numpy::{Element, IntoPyArray, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::error::PyAllanErr;

/// Overlapping Allan variance of a 2-D float32/float64 array (see `allanrs.adev`).
#[pyfunction]
#[pyo3(signature = (data, fs, *, kind, convention, taus_name, n_taus, taus, stop_ratio, confidence=None))]
#[allow(clippy::too_many_arguments)]
pub fn oadev<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    fs: f64,
    kind: &str,
    convention: &str,
    taus_name: Option<&str>,
    n_taus: usize,
    taus: Option<Vec<f64>>,
    stop_ratio: f64,
    confidence: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(c) = confidence {
        ci::check_confidence(c).map_err(PyAllanErr)?;
    }
    let opts = Options {
        kind: convert::kind(kind)?,
        convention: convert::convention(convention)?,
        grid: convert::grid(taus_name, n_taus, taus)?,
        stop_ratio,
        identify_noise: confidence.is_some(),
    };
    let out = if let Ok(a) = data.extract::<PyReadonlyArray2<'py, f64>>() {
        run(py, &a, fs, &opts)?
    } else {
        let a = data.extract::<PyReadonlyArray2<'py, f32>>()?;
        run(py, &a, fs, &opts)?
    };
    let intervals = confidence.map(|c| crate::intervals::intervals_dict(py, &out, c)).transpose()?;
    let d = to_dict(py, out)?;
    if let Some(extra) = intervals {
        d.update(extra.as_mapping())?;
    }
    Ok(d)
}

fn run<T: Sample + Element>(
    py: Python<'_>,
    arr: &PyReadonlyArray2<'_, T>,
    fs: f64,
    opts: &Options,
) -> Result<Oadev, PyAllanErr> {
    let cols = convert::columns(arr)?;
    py.detach(|| core_oadev(&cols, fs, opts)).map_err(PyAllanErr)
}

fn to_dict(py: Python<'_>, r: Oadev) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let k = r.avar.len();
    let n_tau = r.m.len();
    let flat: Vec<f64> = r.avar.into_iter().flatten().collect();
    let avar = numpy::ndarray::Array2::from_shape_vec((k, n_tau), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    d.set_item("m", r.m.into_iter().map(|m| m as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("tau", r.tau.into_pyarray(py))?;
    d.set_item("n_pairs", r.n_terms.into_iter().map(|m| m as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("avar", avar.into_pyarray(py))?;
    d.set_item("n_rate_samples", r.n_rate_samples)?;
    Ok(d)
}
