//! Binding of `allan_core::model::diagnose` (compare a model with a curve, rank candidates).
//!
//! Models cross the boundary as `(terms, n_params)` with terms as `(name, value, theta)` tuples.

use allan_core::model::diagnose::{self, Comparison, changes, compare, rank};
use allan_core::model::{Curve, FitOptions, Term, TermKind};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::error::PyAllanErr;
use crate::model::{TermTuple, parse_terms};

/// A model as sent from Python: its terms and its number of fitted parameters.
type ModelSpec = (Vec<TermTuple>, usize);

fn comparison_dict<'py>(py: Python<'py>, c: &Comparison) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("residual", c.residual.clone().into_pyarray(py))?;
    d.set_item("edf", c.edf.clone().into_pyarray(py))?;
    d.set_item("model_avar", c.model_avar.clone().into_pyarray(py))?;
    let ranges = PyList::empty(py);
    for r in &c.ranges {
        let e = PyDict::new(py);
        e.set_item("first", r.first)?;
        e.set_item("last", r.last)?;
        e.set_item("tau_lo", r.tau_lo)?;
        e.set_item("tau_hi", r.tau_hi)?;
        e.set_item("sign", r.sign)?;
        e.set_item("max_abs", r.max_abs)?;
        e.set_item("significant", r.significant)?;
        ranges.append(e)?;
    }
    d.set_item("ranges", ranges)?;
    d.set_item("n_used", c.n_used)?;
    d.set_item("n_nonfinite", c.n_nonfinite)?;
    d.set_item("n_outside", c.n_outside)?;
    d.set_item("n_low_edf", c.n_low_edf)?;
    d.set_item("n_model_zero", c.n_model_zero)?;
    d.set_item("chi2", c.chi2)?;
    d.set_item("n_eff", c.n_eff)?;
    d.set_item("chi2_eff", c.chi2_eff)?;
    d.set_item("n_params", c.n_params)?;
    d.set_item("dof_eff", c.dof_eff)?;
    d.set_item("p_value", c.p_value)?;
    d.set_item("ic", c.ic)?;
    d.set_item("range_threshold", c.range_threshold)?;
    d.set_item("consistent", c.consistent)?;
    Ok(d)
}

fn compare_all(
    curve: &Curve<'_>,
    models: &[(Vec<Term>, usize)],
    opts: &FitOptions,
) -> Result<Vec<Comparison>, PyAllanErr> {
    models
        .iter()
        .map(|(terms, k)| compare(curve, terms, *k, opts).map_err(PyAllanErr))
        .collect()
}

fn parse_models(models: &[ModelSpec]) -> Result<Vec<(Vec<Term>, usize)>, PyAllanErr> {
    models
        .iter()
        .map(|(t, k)| Ok((parse_terms(t)?, *k)))
        .collect()
}

/// Compare one model with one AVAR curve (see `allanrs.NoiseModel.compare`).
#[pyfunction]
#[pyo3(signature = (tau, avar, *, model, n_rate_samples, fs, tau_min, tau_max))]
#[allow(clippy::too_many_arguments)]
pub fn compare_curve<'py>(
    py: Python<'py>,
    tau: PyReadonlyArray1<'py, f64>,
    avar: PyReadonlyArray1<'py, f64>,
    model: ModelSpec,
    n_rate_samples: Option<usize>,
    fs: Option<f64>,
    tau_min: f64,
    tau_max: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let models = parse_models(&[model])?;
    let (tau, avar) = (tau.as_slice()?, avar.as_slice()?);
    let curve = Curve {
        tau,
        avar,
        n_rate_samples,
        fs,
    };
    let opts = FitOptions { tau_min, tau_max };
    let mut c = py.detach(|| compare_all(&curve, &models, &opts))?;
    comparison_dict(py, &c.remove(0))
}

/// Compare a base model and its candidates with one curve and rank the candidates.
#[pyfunction]
#[pyo3(signature = (tau, avar, *, base, candidates, n_rate_samples, fs, tau_min, tau_max))]
#[allow(clippy::too_many_arguments)]
pub fn rank_curve<'py>(
    py: Python<'py>,
    tau: PyReadonlyArray1<'py, f64>,
    avar: PyReadonlyArray1<'py, f64>,
    base: ModelSpec,
    candidates: Vec<ModelSpec>,
    n_rate_samples: Option<usize>,
    fs: Option<f64>,
    tau_min: f64,
    tau_max: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let models = parse_models(&[&[base][..], &candidates[..]].concat())?;
    let (tau, avar) = (tau.as_slice()?, avar.as_slice()?);
    let curve = Curve {
        tau,
        avar,
        n_rate_samples,
        fs,
    };
    let opts = FitOptions { tau_min, tau_max };
    let (cmps, ranking) = py.detach(|| {
        compare_all(&curve, &models, &opts).map(|c| {
            let r = rank(tau, &c[0], &c[1..]);
            (c, r)
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("base", comparison_dict(py, &cmps[0])?)?;
    let list = PyList::empty(py);
    for c in &cmps[1..] {
        list.append(comparison_dict(py, c)?)?;
    }
    d.set_item("candidates", list)?;
    let ranked = PyList::empty(py);
    for r in &ranking.ranked {
        let e = PyDict::new(py);
        e.set_item("index", r.index)?;
        e.set_item("delta_ic", r.delta_ic)?;
        e.set_item("explains", r.explains)?;
        e.set_item("significant", r.significant)?;
        ranked.append(e)?;
    }
    d.set_item("ranked", ranked)?;
    d.set_item("verdict", ranking.verdict.name())?;
    Ok(d)
}

/// The candidate changes of a base model: `[(name, terms)]` (each absent term, band-limited white).
#[pyfunction]
pub fn candidate_changes(base: Vec<String>) -> PyResult<Vec<(String, Vec<String>)>> {
    let kinds = base
        .iter()
        .map(|n| TermKind::parse(n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(PyAllanErr)?;
    Ok(changes(&kinds)
        .into_iter()
        .map(|c| {
            let names = c
                .apply(&kinds)
                .iter()
                .map(|k| k.name().to_string())
                .collect();
            (c.name().to_string(), names)
        })
        .collect())
}

/// Thresholds of the diagnosis: `(residual_limit, p_reject, min_edf, min_delta_ic, strong_delta_ic)`.
#[pyfunction]
pub fn diagnose_constants() -> (f64, f64, f64, f64, f64) {
    (
        diagnose::RESIDUAL_LIMIT,
        diagnose::P_REJECT,
        diagnose::MIN_EDF,
        diagnose::MIN_DELTA_IC,
        diagnose::STRONG_DELTA_IC,
    )
}
