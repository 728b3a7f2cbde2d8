//! The outer search of the nonlinear parameters (sinusoid f0, Gauss–Markov Tc) and their σ.
//!
//! $$\hat\theta_j = \arg\min_{\ln\theta_j} \chi^2\big(\theta_j;\ \theta_{k\ne j}\big)$$
//!
//! (docs/theory.md §2.6): coordinate by coordinate, a 120-point grid in ln θ over the range the
//! data's τ span can show, then golden-section refinement between the grid neighbours of the
//! best point; at most three rounds over the coordinates, stopping when a round gains nothing.
//! A coordinate whose other coordinates have not moved since its last search is not searched
//! again: the search would repeat itself exactly (same grid, same χ²) and could not improve.
//! Each χ² is one IRLS solve ([`super::irls`]).

use rayon::prelude::*;

use super::Points;
use super::irls::{IrlsWork, irls_chi2};
use crate::model::terms::{Term, TermKind};

const GRID: usize = 120;
/// Golden-section steps at most; it stops sooner once the bracket is [`GOLDEN_TOL`] wide.
const GOLDEN_ITERS: usize = 40;
/// Width of the golden-section bracket in ln θ at which it stops (θ to 1e-5 relative, far
/// below any σ of f0 or Tc the data can give).
const GOLDEN_TOL: f64 = 1e-5;

/// Search range of f0 (Hz) or Tc (s) for the data's τ span.
pub(super) fn theta_range(kind: TermKind, pts: &Points, fs: Option<f64>) -> (f64, f64) {
    let (lo, hi) = (pts.tau[0], pts.tau[pts.tau.len() - 1]);
    match kind {
        // ADEV peak at τ = 0.371/f0.
        TermKind::Sinusoid => {
            let top = fs.map_or(0.75 / lo, |f| (0.75 / lo).min(f / 2.0));
            (0.185 / hi, top)
        }
        // ADEV peak at τ = 1.89 Tc.
        _ => (lo / 4.0, hi),
    }
}

/// Starting θ of a term: that of `start` when it has the term, else the middle of the range (in ln θ).
pub(super) fn initial_theta(kind: TermKind, pts: &Points, start: &[Term], fs: Option<f64>) -> f64 {
    if !kind.is_nonlinear() {
        return 0.0;
    }
    if let Some(t) = start.iter().find(|t| t.kind == kind && t.theta > 0.0) {
        return t.theta;
    }
    let (a, b) = theta_range(kind, pts, fs);
    (a * b).sqrt()
}

/// Coordinate-wise grid + golden-section search of the nonlinear parameters (in ln θ).
pub(super) fn search_theta(
    pts: &Points,
    kinds: &[TermKind],
    theta: &mut [f64],
    nonlinear: &[usize],
    fs: Option<f64>,
) {
    let mut work = IrlsWork::default();
    let mut best = irls_chi2(pts, kinds, theta, &mut work);
    // The other coordinates each search last ran with (its own set to 0).
    let mut seen: Vec<Option<Vec<f64>>> = vec![None; nonlinear.len()];
    for _round in 0..3 {
        let before = best;
        for (k, &j) in nonlinear.iter().enumerate() {
            let mut others = theta.to_vec();
            others[j] = 0.0;
            if seen[k].as_ref() == Some(&others) {
                continue;
            }
            seen[k] = Some(others);
            let (lt, f) = search_one(pts, kinds, theta, j, fs, &mut work);
            if f < best {
                best = f;
                theta[j] = lt.exp();
            }
        }
        if best >= before * (1.0 - 1e-9) {
            break;
        }
    }
}

/// The best ln θ_j with the other coordinates at `theta`, and its χ².
fn search_one(
    pts: &Points,
    kinds: &[TermKind],
    theta: &[f64],
    j: usize,
    fs: Option<f64>,
    work: &mut IrlsWork,
) -> (f64, f64) {
    let (a, b) = theta_range(kinds[j], pts, fs);
    let grid = log_grid(a, b);
    // The grid points are independent: evaluated in parallel (same values as in turn).
    let vals: Vec<f64> = grid
        .par_iter()
        .map_init(
            || (IrlsWork::default(), theta.to_vec()),
            |(w, t), &g| {
                t[j] = g.exp();
                irls_chi2(pts, kinds, t, w)
            },
        )
        .collect();
    let mut th = theta.to_vec();
    refine(&grid, &vals, |lt| {
        th[j] = lt.exp();
        irls_chi2(pts, kinds, &th, work)
    })
}

/// [`GRID`] points evenly spaced in `ln θ` from `ln a` to `ln b`.
pub(super) fn log_grid(a: f64, b: f64) -> Vec<f64> {
    let (la, lb) = (a.ln(), b.ln());
    (0..GRID)
        .map(|i| la + (lb - la) * i as f64 / (GRID - 1) as f64)
        .collect()
}

/// Golden-section refinement of the grid's best point between its neighbours: `(ln θ, χ²)` of
/// the best of the refined point and the grid point (`eval(ln θ)` is the χ²).
pub(super) fn refine(grid: &[f64], vals: &[f64], mut eval: impl FnMut(f64) -> f64) -> (f64, f64) {
    let last = grid.len() - 1;
    let ib = (0..grid.len())
        .min_by(|&x, &y| vals[x].total_cmp(&vals[y]))
        .unwrap_or(0);
    let (mut x0, mut x1) = (grid[ib.saturating_sub(1)], grid[(ib + 1).min(last)]);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (x1 - g * (x1 - x0), x0 + g * (x1 - x0));
    let (mut fc, mut fd) = (eval(c), eval(d));
    for _ in 0..GOLDEN_ITERS {
        if x1 - x0 < GOLDEN_TOL {
            break;
        }
        if fc < fd {
            x1 = d;
            d = c;
            fd = fc;
            c = x1 - g * (x1 - x0);
            fc = eval(c);
        } else {
            x0 = c;
            c = d;
            fc = fd;
            d = x0 + g * (x1 - x0);
            fd = eval(d);
        }
    }
    let (lt, f) = if fc < fd { (c, fc) } else { (d, fd) };
    if vals[ib] < f {
        (grid[ib], vals[ib])
    } else {
        (lt, f)
    }
}

/// σ of θ_j from the curvature of the profile χ² in ln θ (Δχ² = 1).
pub(super) fn profile_sigma(
    pts: &Points,
    kinds: &[TermKind],
    theta: &[f64],
    j: usize,
    chi0: f64,
) -> f64 {
    let h = 0.02f64;
    let mut work = IrlsWork::default();
    let mut th = theta.to_vec();
    th[j] = theta[j] * h.exp();
    let up = irls_chi2(pts, kinds, &th, &mut work);
    th[j] = theta[j] * (-h).exp();
    let down = irls_chi2(pts, kinds, &th, &mut work);
    let curv = (up - 2.0 * chi0 + down) / (h * h);
    if curv > 0.0 {
        theta[j] * (2.0 / curv).sqrt()
    } else {
        f64::INFINITY
    }
}
