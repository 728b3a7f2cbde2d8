//! Binding of `allan_core::warmup`: the warm-up transient of one axis.

use allan_core::warmup::meaning::warmup_meaning;
use allan_core::warmup::{NoiseLevels, WarmupOptions, detect, reference::detect_direct};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::dict::{put, put_arrays};
use crate::error::PyAllanErr;

/// Exponential warm-up transient of `x` (N,) at `fs` Hz whose noise is (white N, flicker B,
/// rrw K); `direct` runs the reference implementation; `unit` names the data unit in the
/// meaning text.
#[pyfunction]
#[pyo3(signature = (x, fs, white, flicker, rrw, *, n_windows=240, alpha=0.01, t_min_windows=1.0,
    t_min_s=10.0, t_max_fraction=0.25, n_grid=96, settle_fraction=0.01, direct=false, unit=""))]
#[allow(clippy::too_many_arguments)]
pub fn warmup_fit<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    white: f64,
    flicker: f64,
    rrw: f64,
    n_windows: usize,
    alpha: f64,
    t_min_windows: f64,
    t_min_s: f64,
    t_max_fraction: f64,
    n_grid: usize,
    settle_fraction: f64,
    direct: bool,
    unit: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let v: Vec<f64> = x.as_array().iter().copied().collect();
    let lv = NoiseLevels {
        white,
        flicker,
        rrw,
    };
    let o = WarmupOptions {
        n_windows,
        alpha,
        t_min_windows,
        t_min_s,
        t_max_fraction,
        n_grid,
        settle_fraction,
    };
    let r = py
        .detach(|| {
            if direct {
                detect_direct(&v, fs, &lv, &o)
            } else {
                detect(&v, fs, &lv, &o)
            }
        })
        .map_err(PyAllanErr)?;
    let d = PyDict::new(py);
    d.set_item("meaning", warmup_meaning(&r, unit))?;
    put!(d, r; found, p_value, z_max, arc_length, amplitude, amplitude_sigma, time_constant_s,
        time_constant_sigma_s, settled_bias, settled_bias_sigma, floor, settle_s, settle_sigma_s,
        settle_fraction_s, settle_fraction, at_grid_edge, too_slow, t_min_s, t_max_s, window_s,
        window_samples);
    put_arrays!(py, d, r; window_start_s, window_mean, fitted);
    Ok(d)
}
