//! Binding of `allan_core::segmented::oadev_segments`.

use allan_core::segmented::oadev_segments as core_oadev_segments;
use allan_core::{Oadev, Options, Series};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::error::PyAllanErr;
use crate::oadev::to_dict;

/// Overlapping Allan variance pooled over a list of float64 `(N_s, k)` segments (see `allanrs.adev`).
#[pyfunction]
#[pyo3(signature = (segments, fs, *, kind, convention, taus_name, n_taus, taus, stop_ratio))]
#[allow(clippy::too_many_arguments)]
pub fn oadev_segments<'py>(
    py: Python<'py>,
    segments: Vec<PyReadonlyArray2<'py, f64>>,
    fs: f64,
    kind: &str,
    convention: &str,
    taus_name: Option<&str>,
    n_taus: usize,
    taus: Option<Vec<f64>>,
    stop_ratio: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = Options {
        kind: convert::kind(kind)?,
        convention: convert::convention(convention)?,
        grid: convert::grid(taus_name, n_taus, taus)?,
        stop_ratio,
    };
    let cols: Vec<Vec<Series<'_, f64>>> = segments
        .iter()
        .map(convert::columns)
        .collect::<Result<_, _>>()?;
    let out: Oadev = py
        .detach(|| core_oadev_segments(&cols, fs, &opts))
        .map_err(PyAllanErr)?;
    to_dict(py, out)
}
