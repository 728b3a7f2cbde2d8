//! One IRLS solve at fixed nonlinear parameters: NNLS with weights from the model's own variance.
//!
//! $$w_i^{(k+1)} = \frac{d_i\,\nu_i}{2\,\big(\sigma^{2\,(k)}_{model}(\tau_i)\big)^2}$$
//!
//! (docs/theory.md §2.6.) The first weights come from the measured values and white noise's EDF;
//! each next one from the model of the previous solve, with `ν_i` the EDF of the term dominating
//! it at `τ_i`, until the model changes by less than 1e-7 (relative) at every point.
//! [`IrlsWork`] keeps the design, the weights and the NNLS buffers from one solve to the next: the
//! outer search of f0 / Tc runs a few hundred solves per fit.

use super::Points;
use super::nnls::{NnlsWork, weighted_design};
use crate::model::terms::TermKind;

/// IRLS iterations at most (at least one is needed: the last model is that of the last solve).
const MAX_IRLS: usize = 30;

/// One IRLS solve at fixed nonlinear parameters.
pub(super) struct Solution {
    pub(super) coef: Vec<f64>,
    pub(super) weights: Vec<f64>,
    pub(super) chi2: f64,
    pub(super) iterations: usize,
}

/// Term shapes `φ_j(τ_i; θ_j)`, row-major (`n × p`).
pub(super) fn shapes(pts: &Points, kinds: &[TermKind], theta: &[f64], out: &mut Vec<f64>) {
    out.clear();
    for &t in &pts.tau {
        out.extend(kinds.iter().zip(theta).map(|(k, &th)| k.shape(t, th)));
    }
}

/// The buffers of an IRLS solve, reused from one solve to the next.
#[derive(Default)]
pub(super) struct IrlsWork {
    /// `φ_ij`, row-major.
    phi: Vec<f64>,
    /// Local α of every term at every point (row-major, for [`edf_at`]); empty when the record
    /// length is unknown (the EDF then does not depend on it).
    alpha: Vec<i32>,
    var_basis: Vec<f64>,
    weights: Vec<f64>,
    model: Vec<f64>,
    coef: Vec<f64>,
    design: Vec<f64>,
    rhs: Vec<f64>,
    norms: Vec<f64>,
    nnls: NnlsWork,
}

/// EDF of point `i` (shapes `phi`, local α `alpha`, both of that point): that of the term
/// dominating the model there (white before there is a model), or `τ_0/τ_i` when the record
/// length is unknown.
pub(super) fn edf_at(
    pts: &Points,
    alpha: &[i32],
    phi: &[f64],
    coef: Option<&[f64]>,
    i: usize,
) -> f64 {
    if pts.edf_basis.is_none() {
        return pts.tau[0] / pts.tau[i];
    }
    let a = match coef {
        None => 0,
        Some(c) => {
            let j = (0..phi.len())
                .max_by(|&a, &b| (c[a] * phi[a]).total_cmp(&(c[b] * phi[b])))
                .unwrap_or(0);
            if c[j] * phi[j] > 0.0 { alpha[j] } else { 0 }
        }
    };
    pts.edf_table[i][(a.clamp(-2, 2) + 2) as usize]
}

impl IrlsWork {
    /// `w_i = d_i ν_i / (2 v_i²)` at every point, `ν_i` from the model `coef` (or white).
    fn set_weights(&mut self, pts: &Points, p: usize, coef: Option<&[f64]>) {
        let known = pts.edf_basis.is_some();
        for i in 0..pts.tau.len() {
            let alpha = if known {
                &self.alpha[i * p..(i + 1) * p]
            } else {
                &[][..]
            };
            let edf = edf_at(pts, alpha, &self.phi[i * p..(i + 1) * p], coef, i);
            let v = self.var_basis[i];
            self.weights[i] = pts.density[i] * edf / (2.0 * v * v);
        }
    }

    /// `Σ_j φ_ij c_j` at every point into `model`.
    fn set_model(&mut self, p: usize) {
        let c = &self.coef;
        self.model.clear();
        self.model.extend(
            self.phi
                .chunks_exact(p)
                .map(|row| row.iter().zip(c).map(|(p, c)| p * c).sum::<f64>()),
        );
    }

    /// Solve at `theta`; χ² `Σ w_i r_i²` with the final weights, and the iterations taken.
    pub(super) fn solve(
        &mut self,
        pts: &Points,
        kinds: &[TermKind],
        theta: &[f64],
    ) -> (f64, usize) {
        let (n, p) = (pts.tau.len(), kinds.len());
        shapes(pts, kinds, theta, &mut self.phi);
        self.alpha.clear();
        if pts.edf_basis.is_some() {
            for &t in &pts.tau {
                self.alpha
                    .extend(kinds.iter().zip(theta).map(|(k, &th)| k.local_alpha(t, th)));
            }
        }
        self.var_basis.clear();
        self.var_basis.extend_from_slice(&pts.avar);
        self.weights.clear();
        self.weights.resize(n, 0.0);
        let mut have_coef = false;
        let mut iterations = 0;
        for it in 0..MAX_IRLS {
            iterations = it + 1;
            let coef = std::mem::take(&mut self.coef);
            self.set_weights(pts, p, have_coef.then_some(&coef[..]));
            self.coef = coef;
            weighted_design(
                &self.phi,
                p,
                &pts.avar,
                &self.weights,
                (&mut self.design, &mut self.rhs, &mut self.norms),
            );
            let x = self.nnls.solve(&self.design, n, p, &self.rhs);
            self.coef.clear();
            self.coef
                .extend(x.iter().zip(&self.norms).map(|(x, s)| x / s));
            have_coef = true;
            self.set_model(p);
            let change = self
                .model
                .iter()
                .zip(&self.var_basis)
                .map(|(m, v)| if *m > 0.0 { (m - v).abs() / v } else { 0.0 })
                .fold(0.0, f64::max);
            for i in 0..n {
                // Where the model is 0 (e.g. a sinusoid notch alone) keep the measured value as basis.
                self.var_basis[i] = if self.model[i] > 0.0 {
                    self.model[i]
                } else {
                    pts.avar[i]
                };
            }
            if change < 1e-7 && it > 0 {
                break;
            }
        }
        let coef = std::mem::take(&mut self.coef);
        self.set_weights(pts, p, Some(&coef));
        self.coef = coef;
        let chi2 = (0..n)
            .map(|i| self.weights[i] * (pts.avar[i] - self.model[i]).powi(2))
            .sum();
        (chi2, iterations)
    }

    /// The solution of the last [`IrlsWork::solve`].
    fn solution(&self, chi2: f64, iterations: usize) -> Solution {
        Solution {
            coef: self.coef.clone(),
            weights: self.weights.clone(),
            chi2,
            iterations,
        }
    }
}

/// One IRLS solve at `theta` (coefficients, final weights, χ², iterations).
pub(super) fn irls(pts: &Points, kinds: &[TermKind], theta: &[f64]) -> Solution {
    let mut work = IrlsWork::default();
    let (chi2, iterations) = work.solve(pts, kinds, theta);
    work.solution(chi2, iterations)
}

/// χ² of one IRLS solve at `theta`, with the buffers of `work`.
pub(super) fn irls_chi2(
    pts: &Points,
    kinds: &[TermKind],
    theta: &[f64],
    work: &mut IrlsWork,
) -> f64 {
    work.solve(pts, kinds, theta).0
}
