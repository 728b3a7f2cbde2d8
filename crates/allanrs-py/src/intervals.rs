//! EDF, χ² ADEV bounds and identified α of an `Oadev` as numpy arrays (see `allanrs.adev`).

use allan_core::{Oadev, ci};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::PyAllanErr;

/// `(k, n_tau)` array from one row per axis.
fn rows<'py, T: numpy::Element>(
    py: Python<'py>,
    rows: Vec<Vec<T>>,
    n_tau: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<T>>> {
    let k = rows.len();
    let flat: Vec<T> = rows.into_iter().flatten().collect();
    let a = numpy::ndarray::Array2::from_shape_vec((k, n_tau), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// `{"edf", "ci_low", "ci_high", "alpha"}` as `(k, n_tau)` arrays and `"alpha_carried"` per axis.
pub fn intervals_dict<'py>(
    py: Python<'py>,
    r: &Oadev,
    confidence: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let iv = r
        .avar
        .iter()
        .zip(&r.alpha)
        .map(|(v, a)| ci::intervals(v, a, &r.m, r.n_rate_samples, confidence))
        .collect::<Result<Vec<_>, _>>()
        .map_err(PyAllanErr)?;
    let n_tau = r.m.len();
    let d = PyDict::new(py);
    d.set_item(
        "edf",
        rows(py, iv.iter().map(|i| i.edf.clone()).collect(), n_tau)?,
    )?;
    d.set_item(
        "ci_low",
        rows(py, iv.iter().map(|i| i.adev_lo.clone()).collect(), n_tau)?,
    )?;
    d.set_item(
        "ci_high",
        rows(py, iv.iter().map(|i| i.adev_hi.clone()).collect(), n_tau)?,
    )?;
    let alpha: Vec<Vec<i64>> = r
        .alpha
        .iter()
        .map(|a| a.iter().map(|&v| i64::from(v)).collect())
        .collect();
    d.set_item("alpha", rows(py, alpha, n_tau)?)?;
    let carried: Vec<u64> = r.alpha_carried.iter().map(|&c| c as u64).collect();
    d.set_item("alpha_carried", carried)?;
    Ok(d)
}
