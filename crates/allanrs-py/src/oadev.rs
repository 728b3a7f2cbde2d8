//! Binding of `allan_core::adev::oadev` (a list of segments goes to [`crate::segmented`]).

use allan_core::adev::family::{self, Statistic, TheoBias};
use allan_core::{Estimator, Oadev, Options, Sample, ci, edf, oadev as core_oadev};
use numpy::{Element, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::error::{PyAllanErr, invalid};
use crate::result::{intervals, to_dict};

/// Overlapping Allan variance of a 2-D float32/float64 array, or pooled over a list of float64
/// `(N_s, k)` segments (see `allanrs.adev`).
#[pyfunction]
#[pyo3(signature = (data, fs, *, estimator, kind, convention, taus_name, n_taus, taus, stop_ratio, confidence=None, theo_bias="noise"))]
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
    theo_bias: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let bias: TheoBias = theo_bias.parse().map_err(PyAllanErr)?;
    if let Some(c) = confidence {
        ci::check_confidence(c).map_err(PyAllanErr)?;
    }
    let stat = family_statistic(estimator)?;
    let opts = Options {
        estimator: match stat {
            Some(_) => Estimator::Overlapping,
            None => estimator.parse().map_err(PyAllanErr)?,
        },
        kind: kind.parse().map_err(PyAllanErr)?,
        convention: convention.parse().map_err(PyAllanErr)?,
        grid: convert::grid(taus_name, n_taus, taus)?,
        stop_ratio,
        identify_noise: confidence.is_some(),
    };
    if let Ok(list) = data.cast::<pyo3::types::PyList>() {
        if stat.is_some() {
            return Err(invalid(
                "estimator",
                format!("{estimator:?} needs one unbroken record (no segments or gaps)"),
            )
            .into());
        }
        let segments: Vec<PyReadonlyArray2<'py, f64>> = list.extract()?;
        return crate::segmented::run(py, &segments, fs, &opts, confidence);
    }
    let out = if let Ok(a) = data.extract::<PyReadonlyArray2<'py, f64>>() {
        run(py, &a, fs, &opts, stat, bias)?
    } else {
        let a = data.extract::<PyReadonlyArray2<'py, f32>>()?;
        run(py, &a, fs, &opts, stat, bias)?
    };
    let intervals = match (stat, confidence) {
        (Some(st), Some(c)) => Some(
            py.detach(|| edf::intervals_all(&out, st, c))
                .map_err(PyAllanErr)?,
        ),
        _ => intervals(&out, confidence)?,
    };
    to_dict(py, out, intervals)
}

/// The family statistic named by `estimator`, or `None` for the OADEV estimators.
fn family_statistic(estimator: &str) -> PyResult<Option<Statistic>> {
    if estimator.parse::<Estimator>().is_ok() {
        return Ok(None);
    }
    match estimator.parse::<Statistic>() {
        Ok(s) => Ok(Some(s)),
        Err(_) => {
            let names = Estimator::ALL
                .iter()
                .map(|e| e.name())
                .chain(Statistic::ALL.iter().map(|s| s.name()));
            Err(PyAllanErr(allan_core::names::unknown(
                "estimator",
                names,
                None,
                estimator,
            ))
            .into())
        }
    }
}

fn run<T: Sample + Element>(
    py: Python<'_>,
    arr: &PyReadonlyArray2<'_, T>,
    fs: f64,
    opts: &Options,
    stat: Option<Statistic>,
    bias: TheoBias,
) -> Result<Oadev, PyAllanErr> {
    let cols = convert::columns(arr)?;
    py.detach(|| match stat {
        Some(st) => family::deviation_with(&cols, fs, st, opts, bias),
        None => core_oadev(&cols, fs, opts),
    })
    .map_err(PyAllanErr)
}

/// The cluster sizes `m` (Theo1's even averaging factors on its part) that `allanrs.adev` with
/// `estimator` (a family statistic) evaluates on `n_rate_samples` samples of the named grid,
/// without any data (the CLI's cost estimate before it reads a recording).
#[pyfunction]
#[pyo3(signature = (estimator, n_rate_samples, fs, *, taus_name, n_taus, stop_ratio))]
pub fn family_sizes(
    estimator: &str,
    n_rate_samples: usize,
    fs: f64,
    taus_name: &str,
    n_taus: usize,
    stop_ratio: f64,
) -> PyResult<Vec<usize>> {
    let Some(stat) = family_statistic(estimator)? else {
        return Err(PyAllanErr(allan_core::AllanError::InvalidParameter {
            name: "estimator",
            message: format!("{estimator:?} is an OADEV estimator, not one of the family"),
        })
        .into());
    };
    let opts = allan_core::Options {
        grid: convert::grid(Some(taus_name), n_taus, None)?,
        stop_ratio,
        ..Default::default()
    };
    let ms = if stat.is_theo() {
        family::theo_sizes(stat, &opts, n_rate_samples, fs)
    } else {
        family::cluster_sizes(stat, &opts, n_rate_samples, fs)
    };
    Ok(ms.map_err(PyAllanErr)?)
}

/// Whether ThêoBR (`theo_bias="theobr"`) runs on a record of `n_rate_samples` rate samples
/// (`n + 1` phase points): an `AllanError` naming the estimated cost when it would take longer
/// than the core accepts (`allan_core::adev::theobr::check`), or below 90 phase points; the
/// CLI's check before it reads a recording.
#[pyfunction]
pub fn theobr_check(n_rate_samples: usize) -> PyResult<()> {
    Ok(allan_core::adev::theobr::check(n_rate_samples + 1).map_err(PyAllanErr)?)
}
