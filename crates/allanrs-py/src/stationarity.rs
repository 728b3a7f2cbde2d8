//! Binding of `allan_core::stationarity::analyze`: one axis in, one dict out.

use allan_core::stationarity::{StationarityOptions, analyze};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::dict::{indices, put, shaped};
use crate::error::PyAllanErr;

/// Stationarity of one axis of rate samples (see `allan_core::stationarity`).
#[pyfunction]
#[pyo3(signature = (y, fs, *, n_segments=3, segment_len=None, test_stop_ratio=8.0,
    confidence=0.683, alpha=0.01, window=None, step=None, dynamic_stop_ratio=4.0,
    bias_window=None, min_segment=None, max_steps=5))]
#[allow(clippy::too_many_arguments)]
pub fn stationarity<'py>(
    py: Python<'py>,
    y: PyReadonlyArray1<'py, f64>,
    fs: f64,
    n_segments: usize,
    segment_len: Option<usize>,
    test_stop_ratio: f64,
    confidence: f64,
    alpha: f64,
    window: Option<usize>,
    step: Option<usize>,
    dynamic_stop_ratio: f64,
    bias_window: Option<usize>,
    min_segment: Option<usize>,
    max_steps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let v: Vec<f64> = y.as_array().to_vec();
    let opts = StationarityOptions {
        n_segments,
        segment_len,
        test_stop_ratio,
        confidence,
        alpha,
        window,
        step,
        dynamic_stop_ratio,
        bias_window,
        min_segment,
        max_steps,
    };
    let r = py.detach(|| analyze(&v, fs, &opts)).map_err(PyAllanErr)?;
    let d = PyDict::new(py);
    put!(d, r; fs, n_samples, alpha, segment_ratio, stationary);
    d.set_item("min_noise_step", allan_core::stationarity::MIN_NOISE_STEP)?;
    d.set_item(
        "min_segment_ratio",
        allan_core::stationarity::MIN_SEGMENT_RATIO,
    )?;
    let s = r.segments;
    let sd = PyDict::new(py);
    let k = s.bounds.len();
    let nt = s.m.len();
    let flat = |v: Vec<Vec<f64>>| v.into_iter().flatten().collect::<Vec<f64>>();
    sd.set_item(
        "bounds",
        shaped(
            py,
            (k, 2),
            s.bounds
                .iter()
                .flat_map(|&(a, b)| [a as u64, b as u64])
                .collect(),
        )?,
    )?;
    sd.set_item("m", indices(py, &s.m))?;
    put!(sd, s; tau, alpha, statistic, dof, p_value, p_family);
    sd.set_item("avar", shaped(py, (k, nt), flat(s.avar))?)?;
    sd.set_item("edf", shaped(py, (k, nt), flat(s.edf))?)?;
    sd.set_item("adev_lo", shaped(py, (k, nt), flat(s.adev_lo))?)?;
    sd.set_item("adev_hi", shaped(py, (k, nt), flat(s.adev_hi))?)?;
    d.set_item("segments", sd)?;
    let dy = r.dynamic;
    let dd = PyDict::new(py);
    put!(dd, dy; window, step, tau, edf);
    dd.set_item("start", indices(py, &dy.start))?;
    dd.set_item("m", indices(py, &dy.m))?;
    let (ntd, nw) = (dy.m.len(), dy.start.len());
    dd.set_item("avar", shaped(py, (ntd, nw), flat(dy.avar))?)?;
    d.set_item("dynamic", dd)?;
    let ns = PyList::empty(py);
    for n in &r.noise_steps {
        let x = PyDict::new(py);
        put!(x, n; index, time_s, time_sigma_s, ratio, ratio_sigma, level_before, level_after,
            p_value);
        ns.append(x)?;
    }
    d.set_item("noise_steps", ns)?;
    let b = r.bias;
    let bd = PyDict::new(py);
    put!(bd, b; window, windows, trends, sigma_d, z_max, p_first);
    let bs = PyList::empty(py);
    for st in &b.steps {
        let x = PyDict::new(py);
        put!(x, st; index, time_s, time_sigma_s, size, size_sigma, z, p_value, window);
        bs.append(x)?;
    }
    bd.set_item("steps", bs)?;
    d.set_item("bias", bd)?;
    Ok(d)
}

/// `(meaning, fix)` of a stationarity effect at time `t_s` (`has_temperature`: the record has a
/// temperature channel).
#[pyfunction]
#[pyo3(signature = (name, t_s, has_temperature = false))]
pub fn effect_meaning(name: &str, t_s: f64, has_temperature: bool) -> PyResult<(String, String)> {
    Ok(
        allan_core::stationarity::meaning::effect_meaning(name, t_s, has_temperature)
            .map_err(PyAllanErr)?,
    )
}
