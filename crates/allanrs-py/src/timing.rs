//! Bindings of `allan_core::timing` (check) and `allan_core::resample` (resampler).
//!
//! String options are parsed by the core enums' `FromStr` (`allan_core::names`).

use allan_core::AllanError as CoreError;
use allan_core::Series;
use allan_core::resample::{ResampleOptions, ResampleOutput, ResampleReport};
use allan_core::timing::{self, CheckOptions, Stamp, TimingReport};
use numpy::prelude::*;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::error::PyAllanErr;

fn bad(name: &'static str, message: String) -> PyAllanErr {
    PyAllanErr(CoreError::InvalidParameter { name, message })
}

/// The contiguous data of a 1-D array (Python passes `np.ascontiguousarray`).
fn contiguous<'a, S: numpy::Element>(
    a: &'a PyReadonlyArray1<'_, S>,
    name: &'static str,
) -> Result<&'a [S], PyAllanErr> {
    a.as_slice().map_err(|_| {
        bad(
            name,
            "must be contiguous (internal: call np.ascontiguousarray)".into(),
        )
    })
}

/// Timestamp check of a float64 or int64 1-D array (see `allanrs.timing.check`).
#[pyfunction]
#[pyo3(signature = (t, *, unit, nominal_fs, gap_factor, burst_factor))]
pub fn check_timing<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    unit: &str,
    nominal_fs: Option<f64>,
    gap_factor: f64,
    burst_factor: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = CheckOptions {
        unit: unit.parse().map_err(PyAllanErr)?,
        nominal_fs,
        gap_factor,
        burst_factor,
    };
    let report = if let Ok(a) = t.extract::<PyReadonlyArray1<'py, i64>>() {
        run_check(py, &a, &opts)?
    } else {
        let a = t.extract::<PyReadonlyArray1<'py, f64>>()?;
        run_check(py, &a, &opts)?
    };
    report_dict(py, &report)
}

fn run_check<S: Stamp + numpy::Element>(
    py: Python<'_>,
    t: &PyReadonlyArray1<'_, S>,
    opts: &CheckOptions,
) -> Result<TimingReport, PyAllanErr> {
    let s = contiguous(t, "t")?;
    py.detach(|| timing::check(s, opts)).map_err(PyAllanErr)
}

pub(crate) fn report_dict<'py>(py: Python<'py>, r: &TimingReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("n_samples", r.n_samples)?;
    d.set_item("duration_s", r.duration_s)?;
    d.set_item("median_dt_s", r.median_dt_s)?;
    d.set_item("nominal_rate_hz", r.nominal_rate_hz)?;
    d.set_item("fit_period_s", r.fit_period_s)?;
    d.set_item("fit_rate_hz", r.fit_rate_hz)?;
    d.set_item("clock_drift_ppm", r.clock_drift_ppm)?;
    d.set_item("fit_residual_rms_s", r.fit_residual_rms_s)?;
    d.set_item("mean_rate_hz", r.mean_rate_hz)?;
    d.set_item("mean_rate_residual_rms_s", r.mean_rate_residual_rms_s)?;
    d.set_item("dt_mean_s", r.dt_mean_s)?;
    d.set_item("dt_std_s", r.dt_std_s)?;
    d.set_item("rel_jitter", r.rel_jitter)?;
    d.set_item("dt_lag1_autocorr", r.dt_lag1_autocorr)?;
    d.set_item("dt_min_s", r.dt_min_s)?;
    d.set_item("dt_max_s", r.dt_max_s)?;
    d.set_item("dt_quantile_levels", timing::QUANTILE_LEVELS.to_vec())?;
    d.set_item("dt_quantiles_s", r.dt_quantiles_s.clone())?;
    d.set_item("quantiles_exact", r.quantiles_exact)?;
    d.set_item("gap_threshold_s", r.gap_threshold_s)?;
    d.set_item("dt_grid_s", r.dt_grid_s)?;
    d.set_item("long_dt_mean_s", r.long_dt_mean_s)?;
    d.set_item("long_dt_offgrid", r.long_dt_offgrid)?;
    d.set_item("n_waits", r.n_waits)?;
    d.set_item("n_gaps", r.n_gaps)?;
    d.set_item("longest_gap_s", r.longest_gap_s)?;
    d.set_item("missing_time_s", r.missing_time_s)?;
    d.set_item("missing_samples", r.missing_samples)?;
    d.set_item("n_burst_intervals", r.n_burst_intervals)?;
    d.set_item("n_bursts", r.n_bursts)?;
    d.set_item("longest_burst_samples", r.longest_burst_samples)?;
    d.set_item("n_duplicates", r.n_duplicates)?;
    d.set_item("n_out_of_order", r.n_out_of_order)?;
    d.set_item("largest_backstep_s", r.largest_backstep_s)?;
    d.set_item(
        "defects",
        r.defects.iter().map(|x| x.name()).collect::<Vec<_>>(),
    )?;
    d.set_item("time_base", r.time_base.name())?;
    Ok(d)
}

/// Resample `(t, samples)` onto a uniform grid (see `allanrs.resample`).
#[pyfunction]
#[pyo3(signature = (t, samples, *, dt, unit, fs, input_dt, sampling, time_base, gap_threshold, split_gap, duplicates, out_of_order))]
#[allow(clippy::too_many_arguments)]
pub fn resample<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    samples: PyReadonlyArray2<'py, f64>,
    dt: Option<PyReadonlyArray1<'py, f64>>,
    unit: &str,
    fs: f64,
    input_dt: f64,
    sampling: &str,
    time_base: &str,
    gap_threshold: f64,
    split_gap: f64,
    duplicates: &str,
    out_of_order: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = ResampleOptions {
        fs,
        input_dt_s: input_dt,
        sampling: sampling.parse().map_err(PyAllanErr)?,
        time_base: time_base.parse().map_err(PyAllanErr)?,
        unit: unit.parse().map_err(PyAllanErr)?,
        gap_threshold_s: gap_threshold,
        split_gap_s: split_gap,
        duplicates: duplicates.parse().map_err(PyAllanErr)?,
        out_of_order: out_of_order.parse().map_err(PyAllanErr)?,
    };
    let cols = convert::columns(&samples)?;
    let dt_slice = match &dt {
        Some(d) => Some(contiguous(d, "dt")?),
        None => None,
    };
    let (out, report) = if let Ok(a) = t.extract::<PyReadonlyArray1<'py, i64>>() {
        run_resample(py, &a, dt_slice, &cols, &opts)?
    } else {
        let a = t.extract::<PyReadonlyArray1<'py, f64>>()?;
        run_resample(py, &a, dt_slice, &cols, &opts)?
    };
    let d = PyDict::new(py);
    let rows = out.rows();
    let values = numpy::ndarray::Array2::from_shape_vec((rows, out.k), out.values)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    d.set_item("values", values.into_pyarray(py))?;
    d.set_item(
        "segment_starts",
        out.segment_starts
            .iter()
            .map(|&v| v as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("report", resample_report_dict(py, &report)?)?;
    Ok(d)
}

fn run_resample<S: Stamp + numpy::Element>(
    py: Python<'_>,
    t: &PyReadonlyArray1<'_, S>,
    dt: Option<&[f64]>,
    cols: &[Series<'_, f64>],
    opts: &ResampleOptions,
) -> Result<(ResampleOutput, ResampleReport), PyAllanErr> {
    let s = contiguous(t, "t")?;
    py.detach(|| allan_core::resample::resample(s, dt, cols, opts))
        .map_err(PyAllanErr)
}

pub(crate) fn resample_report_dict<'py>(
    py: Python<'py>,
    r: &ResampleReport,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("n_in", r.n_in)?;
    d.set_item("n_out", r.n_out)?;
    d.set_item("n_segments", r.n_segments)?;
    d.set_item("duplicates_dropped", r.duplicates_dropped)?;
    d.set_item("duplicates_merged", r.duplicates_merged)?;
    d.set_item("out_of_order_dropped", r.out_of_order_dropped)?;
    d.set_item("out_of_order_splits", r.out_of_order_splits)?;
    d.set_item("gaps_filled", r.gaps_filled)?;
    d.set_item("filled_time_s", r.filled_time_s)?;
    d.set_item("gaps_split", r.gaps_split)?;
    d.set_item("split_time_s", r.split_time_s)?;
    d.set_item("discarded_time_s", r.discarded_time_s)?;
    d.set_item("increments_replaced", r.increments_replaced)?;
    d.set_item("repeated_payloads", r.repeated_payloads)?;
    d.set_item("bridge_var_s", r.bridge_var_s)?;
    d.set_item("white_psd", r.white_psd.clone())?;
    Ok(d)
}
