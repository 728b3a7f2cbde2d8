//! Binding of `allan_core::model` (terms, fit) and `allan_core::simulate`.
//!
//! Terms cross the boundary as `(name, value, theta, theta2)` tuples: `value` is Q, N, B, K, R,
//! Ω0 or σ, `theta` the sinusoid or resonance frequency (Hz) or the Gauss–Markov time (s),
//! `theta2` the resonance's quality factor; 0 where a term has none.

use allan_core::model::responses::{self, CurveStat, Record, total_response};
use allan_core::model::{Curve, Fit, FitOptions, Term, TermKind, fit, total_avar};
use allan_core::simulate::{AxisSpec, simulate_axis};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::dict::put;
use crate::error::{PyAllanErr, invalid};

/// `(name, value, theta, theta2)` as sent from Python.
pub(crate) type TermTuple = (String, f64, f64, f64);

pub(crate) fn parse_terms(terms: &[TermTuple]) -> Result<Vec<Term>, PyAllanErr> {
    terms
        .iter()
        .map(|(name, value, theta, theta2)| {
            Ok(Term {
                kind: name.parse()?,
                value: *value,
                theta: *theta,
                theta2: *theta2,
            })
        })
        .collect()
}

/// Term kinds from their names.
pub(crate) fn parse_kinds(names: &[String]) -> Result<Vec<TermKind>, PyAllanErr> {
    Ok(names
        .iter()
        .map(|n| n.parse())
        .collect::<Result<Vec<TermKind>, _>>()?)
}

/// AVAR of a sum of terms at each τ (s).
#[pyfunction]
pub fn model_avar<'py>(
    py: Python<'py>,
    terms: Vec<TermTuple>,
    tau: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let terms = parse_terms(&terms)?;
    let out: Vec<f64> = tau
        .as_slice()?
        .iter()
        .map(|&t| total_avar(&terms, t))
        .collect();
    Ok(out.into_pyarray(py))
}

/// Weighted NNLS fit of `terms` (names) to one AVAR curve (see `allanrs.fit`).
#[pyfunction]
#[pyo3(signature = (tau, avar, *, terms, n_rate_samples, fs, tau_min, tau_max, start, estimators = vec![]))]
#[allow(clippy::too_many_arguments)]
pub fn fit_curve<'py>(
    py: Python<'py>,
    tau: PyReadonlyArray1<'py, f64>,
    avar: PyReadonlyArray1<'py, f64>,
    terms: Vec<String>,
    n_rate_samples: Option<usize>,
    fs: Option<f64>,
    tau_min: f64,
    tau_max: f64,
    start: Vec<TermTuple>,
    estimators: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let kinds = parse_kinds(&terms)?;
    let stats = parse_stats(&estimators)?;
    let start = parse_terms(&start)?;
    let (tau, avar) = (tau.as_slice()?, avar.as_slice()?);
    let curve = Curve {
        tau,
        avar,
        n_rate_samples,
        fs,
        stats: &stats,
    };
    let opts = FitOptions { tau_min, tau_max };
    let f = py
        .detach(|| fit(&curve, &kinds, &opts, &start))
        .map_err(PyAllanErr)?;
    fit_dict(py, &f)
}

/// Estimators by name (`"overlapping"`, `"mdev"`, …).
pub(crate) fn parse_stats(names: &[String]) -> Result<Vec<CurveStat>, PyAllanErr> {
    Ok(names
        .iter()
        .map(|n| CurveStat::parse(n))
        .collect::<Result<Vec<_>, _>>()?)
}

/// The expectation of `estimator` for a sum of terms at each τ (s) of a record of
/// `n_rate_samples` samples at `fs` Hz (`allan_core::model::responses`; `"overlapping"` is the
/// AVAR of `model_avar`).
#[pyfunction]
#[pyo3(signature = (terms, tau, *, estimator, fs, n_rate_samples))]
pub fn model_response<'py>(
    py: Python<'py>,
    terms: Vec<TermTuple>,
    tau: PyReadonlyArray1<'py, f64>,
    estimator: &str,
    fs: f64,
    n_rate_samples: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let terms = parse_terms(&terms)?;
    let resp = CurveStat::parse(estimator)
        .and_then(CurveStat::response)
        .map_err(PyAllanErr)?;
    let rec = Record {
        tau0: 1.0 / fs,
        n_rate_samples,
    };
    let tau = tau.as_slice()?;
    let out: Vec<f64> = py.detach(|| {
        tau.iter()
            .map(|&t| total_response(&terms, resp, t, &rec))
            .collect()
    });
    Ok(out.into_pyarray(py))
}

/// An Allan curve with its long-τ end from a curve of another estimator of the same record
/// (`allan_core::model::responses::merge_long_tau`): `{"tau", "avar", "estimators", "from_tau",
/// "n_replaced", "n_added"}`.
#[pyfunction]
#[pyo3(signature = (tau, avar, edf, *, long_tau, long_avar, long_edf, estimator))]
#[allow(clippy::too_many_arguments)]
pub fn merge_long_tau<'py>(
    py: Python<'py>,
    tau: PyReadonlyArray1<'py, f64>,
    avar: PyReadonlyArray1<'py, f64>,
    edf: PyReadonlyArray1<'py, f64>,
    long_tau: PyReadonlyArray1<'py, f64>,
    long_avar: PyReadonlyArray1<'py, f64>,
    long_edf: PyReadonlyArray1<'py, f64>,
    estimator: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let stat = CurveStat::parse(estimator).map_err(PyAllanErr)?;
    let m = responses::merge_long_tau(
        (tau.as_slice()?, avar.as_slice()?, edf.as_slice()?),
        (
            long_tau.as_slice()?,
            long_avar.as_slice()?,
            long_edf.as_slice()?,
        ),
        stat,
    )
    .map_err(PyAllanErr)?;
    let d = PyDict::new(py);
    d.set_item("tau", m.tau.clone().into_pyarray(py))?;
    d.set_item("avar", m.avar.clone().into_pyarray(py))?;
    let names: Vec<&str> = m.stats.iter().map(|s| s.name()).collect();
    d.set_item("estimators", names)?;
    put!(d, m; from_tau, n_replaced, n_added);
    Ok(d)
}

/// The dict of one fit (`FitOut` in `_core.pyi`).
pub(crate) fn fit_dict<'py>(py: Python<'py>, f: &Fit) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let list = PyList::empty(py);
    for t in &f.terms {
        let e = PyDict::new(py);
        e.set_item("name", t.term.kind.name())?;
        put!(e, t.term; value, theta, theta2);
        put!(e, t; sigma, theta_sigma, theta2_sigma, at_zero);
        list.append(e)?;
    }
    d.set_item("terms", list)?;
    put!(d, f; chi2, n_used, n_nonfinite, n_outside, n_params, edf_known, inflation, n_eff, scale,
        iterations);
    Ok(d)
}

/// Simulated interval-averaged rate samples, `(n, k)`, one `(terms, bias)` spec per axis.
#[pyfunction]
#[pyo3(signature = (axes, fs, n, seed))]
pub fn simulate<'py>(
    py: Python<'py>,
    axes: Vec<(Vec<TermTuple>, f64)>,
    fs: f64,
    n: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let specs = axes
        .iter()
        .map(|(terms, bias)| {
            Ok(AxisSpec {
                terms: parse_terms(terms)?,
                bias: *bias,
            })
        })
        .collect::<Result<Vec<_>, PyAllanErr>>()?;
    let cols = py
        .detach(|| {
            specs
                .iter()
                .enumerate()
                .map(|(j, s)| simulate_axis(s, fs, n, seed, j as u64))
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(PyAllanErr)?;
    let k = cols.len();
    let mut flat = vec![0.0; n * k];
    for (j, c) in cols.iter().enumerate() {
        for (i, &v) in c.iter().enumerate() {
            flat[i * k + j] = v;
        }
    }
    let a = numpy::ndarray::Array2::from_shape_vec((n, k), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// The lag autocorrelation of `x` (float64) and the internal filter families that explain its
/// lags 1 and 2 at the sample interval `1/fs` (`allan_core::model::chain`); `block` defaults to
/// `chain::BLOCK` (4096, written out for the signature Python sees).
#[pyfunction]
#[pyo3(signature = (x, fs, *, max_lag=3, block=4096))]
pub fn sampling_chain<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    fs: f64,
    max_lag: usize,
    block: usize,
) -> PyResult<Bound<'py, PyDict>> {
    use allan_core::model::chain;
    let xs = x.as_slice()?;
    let a = py
        .detach(|| chain::autocorrelation(xs, max_lag, block))
        .map_err(PyAllanErr)?;
    let fits = chain::identify(a.rho[1], a.rho[2], a.sigma, 1.0 / fs);
    let d = PyDict::new(py);
    put!(d, a; sigma, n, block);
    d.set_item("rho", a.rho.clone().into_pyarray(py))?;
    let rows = fits
        .iter()
        .map(|f| {
            let r = PyDict::new(py);
            r.set_item("family", f.family.name())?;
            put!(r, f; param_s, rho2, z);
            Ok(r)
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("fits", rows)?;
    Ok(d)
}

/// The smallest white + random-walk model above the upper confidence bounds of one AVAR curve
/// (`allan_core::model::overbound`; `OverboundOut` in `_core.pyi`). `reference` is the best-fit
/// model (its terms name the binding effect), `reference_nk` its `(N, K)`.
#[pyfunction]
#[pyo3(signature = (tau, avar, edf, *, reference, reference_nk, confidence, min_edf, tau_min, tau_max))]
#[allow(clippy::too_many_arguments)]
pub fn overbound_curve<'py>(
    py: Python<'py>,
    tau: PyReadonlyArray1<'py, f64>,
    avar: PyReadonlyArray1<'py, f64>,
    edf: PyReadonlyArray1<'py, f64>,
    reference: Vec<TermTuple>,
    reference_nk: (f64, f64),
    confidence: f64,
    min_edf: f64,
    tau_min: f64,
    tau_max: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use allan_core::model::overbound::{OverboundOptions, overbound};
    let reference = parse_terms(&reference)?;
    let (tau, avar, edf) = (tau.as_slice()?, avar.as_slice()?, edf.as_slice()?);
    let opts = OverboundOptions {
        confidence,
        min_edf,
        tau_min,
        tau_max,
    };
    let ob = py
        .detach(|| overbound(tau, avar, edf, &reference, reference_nk, &opts))
        .map_err(PyAllanErr)?;
    let d = PyDict::new(py);
    put!(d, ob; white, rrw, binding, n_used, white_at_floor, rrw_at_floor);
    let names: Vec<Option<&str>> = ob
        .binding_terms
        .iter()
        .map(|k| k.map(|k| k.name()))
        .collect();
    d.set_item("binding_terms", names)?;
    d.set_item("upper", ob.upper.into_pyarray(py))?;
    Ok(d)
}

/// For each term named in `kinds`: the relative one-sigma uncertainty a fit of `n_samples` at
/// `fs` Hz has, and the samples needed for it to reach `target`
/// (`allan_core::model::record`), as `(name, current, needed_samples)`.
#[pyfunction]
#[pyo3(signature = (terms, kinds, *, fs, n_samples, n_taus, target))]
pub fn record_length(
    py: Python<'_>,
    terms: Vec<TermTuple>,
    kinds: Vec<String>,
    fs: f64,
    n_samples: usize,
    n_taus: usize,
    target: f64,
) -> PyResult<Vec<(String, f64, f64)>> {
    let terms = parse_terms(&terms)?;
    let kinds = parse_kinds(&kinds)?;
    let out = py
        .detach(|| {
            allan_core::model::record::record_length(&terms, &kinds, fs, n_samples, n_taus, target)
        })
        .map_err(PyAllanErr)?;
    Ok(out
        .iter()
        .map(|r| (r.kind.name().to_string(), r.current, r.needed_samples))
        .collect())
}

/// The smallest `(a, b) ≥ 0` with `a·p + b·q ≥ u` at every point, in `a/wa + b/wb`
/// (`allan_core::model::overbound::cover`; a weight of None: the single-variable cover).
#[pyfunction]
#[pyo3(signature = (p, q, u, *, wa, wb))]
pub fn cover_lp(
    p: PyReadonlyArray1<'_, f64>,
    q: PyReadonlyArray1<'_, f64>,
    u: PyReadonlyArray1<'_, f64>,
    wa: Option<f64>,
    wb: Option<f64>,
) -> PyResult<(f64, f64)> {
    let (p, q, u) = (p.as_slice()?, q.as_slice()?, u.as_slice()?);
    same_lengths(&[p, q, u])?;
    Ok(allan_core::model::overbound::cover(p, q, u, (wa, wb)))
}

/// The tightest cover `u ≤ c + a·p + b·q ≤ t·u` (`allan_core::model::overbound::tightest_cover`),
/// as `(a, b, t)`.
#[pyfunction]
pub fn tightest_cover_lp(
    p: PyReadonlyArray1<'_, f64>,
    q: PyReadonlyArray1<'_, f64>,
    c: PyReadonlyArray1<'_, f64>,
    u: PyReadonlyArray1<'_, f64>,
) -> PyResult<(f64, f64, f64)> {
    let (p, q, c, u) = (p.as_slice()?, q.as_slice()?, c.as_slice()?, u.as_slice()?);
    same_lengths(&[p, q, c, u])?;
    Ok(allan_core::model::overbound::tightest_cover(p, q, c, u))
}

/// The columns of a cover have one value per point each.
fn same_lengths(cols: &[&[f64]]) -> Result<(), PyAllanErr> {
    let lens: Vec<usize> = cols.iter().map(|c| c.len()).collect();
    if lens.windows(2).all(|w| w[0] == w[1]) {
        return Ok(());
    }
    Err(invalid(
        "p",
        format!("and the other columns differ in length: {lens:?}"),
    ))
}

/// A Theo1/TheoH curve's points with the estimator's bias factor divided out of its Theo1
/// points (`allan_core::model::responses::theo_uncorrected`); other estimators' points as they are.
#[pyfunction]
#[pyo3(signature = (tau, avar, alpha, *, estimator, fs, n_rate_samples, kappa=None))]
#[allow(clippy::too_many_arguments)]
pub fn theo_uncorrected<'py>(
    py: Python<'py>,
    tau: PyReadonlyArray1<'py, f64>,
    avar: PyReadonlyArray1<'py, f64>,
    alpha: Vec<i32>,
    estimator: &str,
    fs: f64,
    n_rate_samples: usize,
    kappa: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let stat = CurveStat::parse(estimator).map_err(PyAllanErr)?;
    let rec = Record {
        tau0: 1.0 / fs,
        n_rate_samples,
    };
    let out =
        responses::theo_uncorrected(stat, tau.as_slice()?, avar.as_slice()?, &alpha, &rec, kappa);
    Ok(out.into_pyarray(py))
}
