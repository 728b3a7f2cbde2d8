//! Binding of `allan_core::oadev`.

use allan_core::ci::{self, Intervals};
use allan_core::{Oadev, Options, Sample, oadev as core_oadev};
use numpy::{Element, IntoPyArray, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::error::PyAllanErr;

/// Overlapping Allan variance of a 2-D float32/float64 array, or pooled over a list of float64
/// `(N_s, k)` segments (see `allanrs.adev`).
#[pyfunction]
#[pyo3(signature = (data, fs, *, estimator, kind, convention, taus_name, n_taus, taus, stop_ratio, confidence=None))]
#[allow(clippy::too_many_arguments)]
pub fn oadev<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    fs: f64,
    estimator: &str,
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
        estimator: convert::estimator(estimator)?,
        kind: convert::kind(kind)?,
        convention: convert::convention(convention)?,
        grid: convert::grid(taus_name, n_taus, taus)?,
        stop_ratio,
        identify_noise: confidence.is_some(),
    };
    if let Ok(list) = data.cast::<pyo3::types::PyList>() {
        let segments: Vec<PyReadonlyArray2<'py, f64>> = list.extract()?;
        return crate::segmented::run(py, &segments, fs, &opts, confidence);
    }
    let out = if let Ok(a) = data.extract::<PyReadonlyArray2<'py, f64>>() {
        run(py, &a, fs, &opts)?
    } else {
        let a = data.extract::<PyReadonlyArray2<'py, f32>>()?;
        run(py, &a, fs, &opts)?
    };
    let intervals = intervals(&out, confidence)?;
    to_dict(py, out, intervals)
}

/// χ² intervals of every axis when a confidence level is given (EDF pooled over segments).
/// Called with the GIL held; released while the axes are computed in parallel.
pub(crate) fn intervals(out: &Oadev, confidence: Option<f64>) -> PyResult<Option<Vec<Intervals>>> {
    let Some(c) = confidence else { return Ok(None) };
    let iv = Python::attach(|py| py.detach(|| ci::intervals_all(out, c))).map_err(PyAllanErr)?;
    Ok(Some(iv))
}

fn run<T: Sample + Element>(
    py: Python<'_>,
    arr: &PyReadonlyArray2<'_, T>,
    fs: f64,
    opts: &Options,
) -> Result<Oadev, PyAllanErr> {
    let cols = convert::columns(arr)?;
    py.detach(|| core_oadev(&cols, fs, opts))
        .map_err(PyAllanErr)
}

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

pub(crate) fn to_dict(
    py: Python<'_>,
    r: Oadev,
    intervals: Option<Vec<Intervals>>,
) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let n_tau = r.m.len();
    let avar = rows(py, r.avar, n_tau)?;
    if let Some(iv) = intervals {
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
        d.set_item(
            "alpha_carried",
            r.alpha_carried
                .iter()
                .map(|&c| c as u64)
                .collect::<Vec<_>>(),
        )?;
    }
    d.set_item(
        "m",
        r.m.into_iter()
            .map(|m| m as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("tau", r.tau.into_pyarray(py))?;
    d.set_item(
        "n_pairs",
        r.n_terms
            .into_iter()
            .map(|m| m as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("avar", avar)?;
    d.set_item("n_rate_samples", r.n_rate_samples)?;
    Ok(d)
}
