//! The white + random-walk model that overbounds a measured Allan deviation (docs/theory.md §17.1).
//!
//! Kalibr-style estimators (Kalibr, OpenVINS, VINS, ORB-SLAM3, PX4's EKF2) model each IMU axis
//! with two densities only, white noise `N` and a random-walk bias `K`. A best fit of those two
//! lies *below* the measured curve wherever an effect they cannot represent (flicker,
//! Gauss–Markov, a resonance, a line, a ramp) adds variance, and inside the scatter everywhere
//! else. The overbound (Lethander & Taylor, NAVIGATION 70(3), 2023) is the pair whose ADEV lies
//! at or above the upper confidence bound of the measurement at every usable τ:
//!
//! $$\frac{N^2}{\tau_i} + \frac{K^2\tau_i}{3} \;\ge\; u_i = \hat\sigma^2(\tau_i)\,
//!   \frac{\nu_i}{\chi^2_{\nu_i}\big((1-c)/2\big)}\quad\text{for every usable } i,$$
//!
//! the upper end of the two-sided χ² interval of confidence `c` (docs/theory.md §4.1). The
//! constraints are linear in `(a, b) = (N², K²)`, so the feasible set is a convex polygon in the
//! positive quadrant and the smallest model is a linear programme. The objective is the sum of
//! the two variance inflations against a reference (the best fit),
//!
//! $$\min_{a\ge N_0^2,\; b\ge K_0^2}\; \frac{a}{N_0^2} + \frac{b}{K_0^2},$$
//!
//! which treats a doubling of either density alike and, unlike a minimax factor, does not inflate
//! the term that does not need it. The lower bounds keep each value at or above the best fit's: a
//! value no `τ` forces stays *at* the best fit (and is flagged so, [`Overbound::white_at_floor`],
//! [`Overbound::rrw_at_floor`]) instead of dropping to 0 while the other one grows; an estimator is
//! never handed less noise than the best fit measured. With `a = N₀² + a'`, `b = K₀² + b'` the
//! programme is the same one in `(a', b') ≥ 0` against `u_i − N₀²/τ_i − K₀²τ_i/3`. Without a
//! usable reference (`N₀` or `K₀` not > 0) its lower bound is 0 and its normaliser the
//! single-term overbound of its own (`N₀² = max u_iτ_i`, `K₀² = max 3u_i/τ_i`).
//! [`cover`] is the same programme for any two non-negative columns (`a·p_i + b·q_i ≥ u_i`); the
//! measured inflation of docs/theory.md §17.4 uses it with the dead-reckoning variances of the
//! white and random-walk terms. A linear objective over a polygon is minimal at a vertex: a point where two constraints meet,
//! or where one meets an axis; there are at most `n(n−1)/2 + 2` of them and every one is tried
//! (`O(n³)` for the ≤ a few hundred τ of a curve). The constraints met by the solution are the
//! binding τ; the term of the best-fit model that dominates its AVAR there is the effect that
//! forces the inflation.

use crate::ci::chi2_quantile;
use crate::error::{Result, bad};
use crate::model::{Term, TermKind};

/// Relative slack with which a constraint counts as met (rounding of the 2×2 solve).
const TOL: f64 = 1e-9;

/// The overbounding white + random-walk model of one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Overbound {
    /// White-noise density `N`, unit·√s (= unit/√Hz).
    pub white: f64,
    /// Random-walk density `K`, unit/√s.
    pub rrw: f64,
    /// Indices (into the input arrays) of the usable points where the model meets the bound.
    pub binding: Vec<usize>,
    /// For each binding point, the term of the reference model with the largest AVAR there
    /// (`None` without a reference model).
    pub binding_terms: Vec<Option<TermKind>>,
    /// Upper AVAR bound `u_i` of every input point (NaN where the point is not usable).
    pub upper: Vec<f64>,
    /// Usable points (finite, τ in range, EDF ≥ the minimum).
    pub n_used: usize,
    /// `white` is the reference's `N₀` (its lower bound), not raised by any point: the data do not
    /// force it (with no usable `N₀`: `white` is 0).
    pub white_at_floor: bool,
    /// `rrw` is the reference's `K₀` (its lower bound), not raised by any point (with no usable
    /// `K₀`: `rrw` is 0).
    pub rrw_at_floor: bool,
}

/// Options of [`overbound`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverboundOptions {
    /// Two-sided confidence `c` of the interval whose upper end is bounded, in (0, 1).
    pub confidence: f64,
    /// Points with a smaller EDF are not used: their upper bound says how little they know, not
    /// how much noise there is (at ν = 3 and c = 0.95 it is 14× the estimate in AVAR).
    pub min_edf: f64,
    /// Smallest and largest τ used, s.
    pub tau_min: f64,
    /// See `tau_min`.
    pub tau_max: f64,
}

impl Default for OverboundOptions {
    fn default() -> Self {
        Self {
            confidence: 0.95,
            min_edf: 15.0,
            tau_min: 0.0,
            tau_max: f64::INFINITY,
        }
    }
}

/// Upper end of the two-sided χ² interval of confidence `c` for an AVAR estimate `avar` with
/// `edf` degrees of freedom: `avar · ν / χ²_ν((1−c)/2)` (docs/theory.md §4.1).
///
/// # Errors
/// `InvalidParameter` for `c` outside (0, 1) or `edf` not finite and > 0.
pub fn upper_avar(avar: f64, edf: f64, confidence: f64) -> Result<f64> {
    crate::error::in_open_unit("confidence", confidence, "a confidence level")?;
    Ok(avar * edf / chi2_quantile((1.0 - confidence) / 2.0, edf)?)
}

/// The smallest white + random-walk model (module formula) above the upper bounds of the curve
/// `tau` (s), `avar` with `edf` per point and at or above `reference_nk`. `reference` is the
/// best-fit model: its white density and `rrw` value are the lower bounds of the two values and
/// normalise the objective, its terms name the binding effect (give `&[]` and `(0, 0)` for none).
///
/// # Errors
/// `InvalidParameter` for mismatched lengths, bad options, or no usable point.
pub fn overbound(
    tau: &[f64],
    avar: &[f64],
    edf: &[f64],
    reference: &[Term],
    reference_nk: (f64, f64),
    opts: &OverboundOptions,
) -> Result<Overbound> {
    if avar.len() != tau.len() || edf.len() != tau.len() {
        return Err(bad(
            "result",
            format!(
                "tau, avar and edf differ in length: {}, {}, {}",
                tau.len(),
                avar.len(),
                edf.len()
            ),
        ));
    }
    if !(opts.min_edf.is_finite() && opts.min_edf > 0.0) {
        return Err(bad(
            "min_edf",
            format!("must be a finite number > 0, got {}", opts.min_edf),
        ));
    }
    let mut upper = vec![f64::NAN; tau.len()];
    let mut used = Vec::new();
    for i in 0..tau.len() {
        let (t, v, e) = (tau[i], avar[i], edf[i]);
        let ok = t.is_finite() && t > 0.0 && v.is_finite() && v > 0.0 && e.is_finite();
        if ok && e >= opts.min_edf && t >= opts.tau_min && t <= opts.tau_max {
            upper[i] = upper_avar(v, e, opts.confidence)?;
            used.push(i);
        }
    }
    if used.is_empty() {
        return Err(bad(
            "result",
            format!(
                "has no usable point for an overbound ({} τ; each needs a finite ADEV, EDF ≥ {} and τ in [{}, {}] s)",
                tau.len(),
                opts.min_edf,
                opts.tau_min,
                opts.tau_max
            ),
        ));
    }
    let pts: Vec<(f64, f64)> = used.iter().map(|&i| (tau[i], upper[i])).collect();
    let (a, b, at_floor) = solve(&pts, reference_nk);
    let binding: Vec<usize> = used
        .iter()
        .copied()
        .filter(|&i| a / tau[i] + b * tau[i] / 3.0 <= upper[i] * (1.0 + TOL))
        .collect();
    let binding_terms = binding
        .iter()
        .map(|&i| dominant(reference, tau[i]))
        .collect();
    Ok(Overbound {
        white: a.sqrt(),
        rrw: b.sqrt(),
        binding,
        binding_terms,
        upper,
        n_used: used.len(),
        white_at_floor: at_floor.0,
        rrw_at_floor: at_floor.1,
    })
}

/// The term of `terms` with the largest AVAR at `tau` (`None` for an empty model).
pub fn dominant(terms: &[Term], tau: f64) -> Option<TermKind> {
    terms
        .iter()
        .map(|t| (t.kind, t.avar(tau)))
        .filter(|(_, v)| v.is_finite())
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(k, _)| k)
}

/// The vertex of `{a/τ + bτ/3 ≥ u, a ≥ N₀², b ≥ K₀²}` (over `pts = (τ, u)`) that minimises
/// `a/N₀² + b/K₀²` (module docs), and whether each value sits at its lower bound. A reference
/// that is not finite and > 0 gives the lower bound 0 and the single-term overbound as normaliser.
fn solve(pts: &[(f64, f64)], (n0, k0): (f64, f64)) -> (f64, f64, (bool, bool)) {
    let p: Vec<f64> = pts.iter().map(|&(t, _)| 1.0 / t).collect();
    let q: Vec<f64> = pts.iter().map(|&(t, _)| t / 3.0).collect();
    let u: Vec<f64> = pts.iter().map(|&(_, u)| u).collect();
    let usable = |x: f64| (x.is_finite() && x > 0.0).then_some(x * x);
    let (a0, b0) = (usable(n0), usable(k0));
    let single = |col: &[f64]| {
        let m = u.iter().zip(col).map(|(u, c)| u / c).fold(0.0, f64::max);
        (m.is_finite() && m > 0.0).then_some(m)
    };
    let (wa, wb) = (a0.or_else(|| single(&p)), b0.or_else(|| single(&q)));
    let (fa, fb) = (a0.unwrap_or(0.0), b0.unwrap_or(0.0));
    let rest: Vec<f64> = (0..u.len()).map(|i| u[i] - fa * p[i] - fb * q[i]).collect();
    let (da, db) = cover(&p, &q, &rest, (wa, wb));
    let at = |d: f64, f: f64| d <= TOL * f;
    (fa + da, fb + db, (at(da, fa), at(db, fb)))
}

/// The smallest `(a, b) ≥ 0` with `a·p_i + b·q_i ≥ u_i` for every `i`, in `a/w_a + b/w_b`: the
/// two-variable linear programme of the module docs, solved at its best vertex. A weight that is
/// `None` is replaced by the single-variable cover `max u_i/p_i` (or `max u_i/q_i`). Constraints
/// with `u_i ≤ 0` always hold; `p_i, q_i` must be ≥ 0 (a constraint with both 0 and `u_i > 0`
/// cannot be met and is left out).
pub fn cover(p: &[f64], q: &[f64], u: &[f64], (wa, wb): (Option<f64>, Option<f64>)) -> (f64, f64) {
    let rows: Vec<(f64, f64, f64)> = p
        .iter()
        .zip(q)
        .zip(u)
        .map(|((&p, &q), &u)| (p, q, u))
        .filter(|&(p, q, u)| u > 0.0 && (p > 0.0 || q > 0.0))
        .collect();
    let only = |col: fn(&(f64, f64, f64)) -> f64| {
        rows.iter()
            .map(|r| {
                if col(r) > 0.0 {
                    r.2 / col(r)
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max)
    };
    let a_only = only(|r| r.0);
    let b_only = only(|r| r.1);
    let pick = |w: Option<f64>, single: f64| match w {
        Some(w) if w.is_finite() && w > 0.0 => w,
        _ if single.is_finite() && single > 0.0 => single,
        _ => 1.0,
    };
    let (wa, wb) = (pick(wa, a_only), pick(wb, b_only));
    let cost = |(a, b): (f64, f64)| a / wa + b / wb;
    let feasible = |(a, b): (f64, f64)| {
        rows.iter()
            .all(|&(p, q, u)| a * p + b * q >= u * (1.0 - TOL))
    };
    let mut best = if cost((a_only, 0.0)) <= cost((0.0, b_only)) {
        (a_only, 0.0)
    } else {
        (0.0, b_only)
    };
    for (i, &ri) in rows.iter().enumerate() {
        for &rj in &rows[i + 1..] {
            let Some((a, b)) = intersect(ri, rj) else {
                continue;
            };
            if a < 0.0 || b < 0.0 || cost((a, b)) >= cost(best) {
                continue;
            }
            if feasible((a, b)) {
                best = (a, b);
            }
        }
    }
    best
}

/// The tightest cover: `(a, b) ≥ 0` and the smallest `t ≥ 1` with
/// `u_i ≤ c_i + a·p_i + b·q_i ≤ t·u_i` at every `i` with `u_i > 0` — the prediction `c` plus `a`
/// and `b` times two non-negative columns, above the measurement `u` everywhere and above it by
/// as little as possible (docs/theory.md §17.4). Bisection on `t` (to a relative 1e-6) between
/// `max(1, c_i/u_i)` and the over-prediction of [`cover`]'s solution; at each `t` the feasible
/// polygon is tried at every pairwise intersection of its edges, and of those points the one
/// with the smallest `a + b` is kept. Returns `(a, b, t)`.
pub fn tightest_cover(p: &[f64], q: &[f64], c: &[f64], u: &[f64]) -> (f64, f64, f64) {
    let rows: Vec<[f64; 4]> = (0..p.len().min(q.len()).min(c.len()).min(u.len()))
        .filter(|&i| u[i] > 0.0 && p[i] >= 0.0 && q[i] >= 0.0)
        .map(|i| [p[i], q[i], c[i], u[i]])
        .collect();
    if rows.is_empty() {
        return (0.0, 0.0, 1.0);
    }
    let need: Vec<f64> = rows.iter().map(|r| r[3] - r[2]).collect();
    let (pp, qq): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[0], r[1])).unzip();
    let (a0, b0) = cover(&pp, &qq, &need, (Some(1.0), Some(1.0)));
    let over = |a: f64, b: f64| {
        rows.iter()
            .map(|r| (r[2] + a * r[0] + b * r[1]) / r[3])
            .fold(1.0, f64::max)
    };
    let t_lo = rows.iter().map(|r| r[2] / r[3]).fold(1.0, f64::max);
    let mut best = (a0, b0, over(a0, b0));
    let mut lo = t_lo;
    let mut hi = best.2;
    while hi > lo * (1.0 + 1e-6) {
        let mid = 0.5 * (lo + hi);
        match feasible_at(&rows, mid) {
            Some((a, b)) => {
                best = (a, b, over(a, b));
                hi = mid;
            }
            None => lo = mid,
        }
    }
    best
}

/// A point `(a, b) ≥ 0` with `u ≤ c + a p + b q ≤ t u` on every row, the one with the smallest
/// `a + b` among the polygon's vertices, or `None`.
fn feasible_at(rows: &[[f64; 4]], t: f64) -> Option<(f64, f64)> {
    // Edges as (p, q, rhs): p·a + q·b = rhs.
    let mut edges: Vec<(f64, f64, f64)> = vec![(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)];
    for r in rows {
        edges.push((r[0], r[1], r[3] - r[2]));
        edges.push((r[0], r[1], t * r[3] - r[2]));
    }
    let ok = |a: f64, b: f64| {
        a >= -TOL
            && b >= -TOL
            && rows.iter().all(|r| {
                let v = r[2] + a * r[0] + b * r[1];
                v >= r[3] * (1.0 - TOL) && v <= t * r[3] * (1.0 + TOL)
            })
    };
    let mut best: Option<(f64, f64)> = None;
    for (i, &e1) in edges.iter().enumerate() {
        for &e2 in &edges[i + 1..] {
            let Some((a, b)) = intersect(e1, e2) else {
                continue;
            };
            if best.is_some_and(|(x, y)| x + y <= a + b) || !ok(a, b) {
                continue;
            }
            best = Some((a.max(0.0), b.max(0.0)));
        }
    }
    best
}

/// Where the lines `p₁a + q₁b = r₁` and `p₂a + q₂b = r₂` meet (Cramer's rule), `None` when
/// they are parallel.
fn intersect((p1, q1, r1): (f64, f64, f64), (p2, q2, r2): (f64, f64, f64)) -> Option<(f64, f64)> {
    let det = p1 * q2 - p2 * q1;
    if det.abs() <= 1e-12 * (p1 * q2).abs().max((p2 * q1).abs()) {
        return None;
    }
    Some(((r1 * q2 - r2 * q1) / det, (p1 * r2 - p2 * r1) / det))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{log_taus, rel};

    fn wr(n: f64, k: f64, tau: &[f64]) -> Vec<f64> {
        tau.iter().map(|t| n * n / t + k * k * t / 3.0).collect()
    }

    #[test]
    fn upper_bound_is_the_chi2_interval_end() {
        // ν = 10, c = 0.95: χ²₁₀(0.025) = 3.2470 (tables), so u = 10/3.2470 = 3.0798 × the estimate.
        let u = upper_avar(1.0, 10.0, 0.95).unwrap();
        assert!((u - 10.0 / 3.246_97).abs() < 1e-4, "{u}");
        assert!(upper_avar(1.0, 10.0, 1.0).is_err());
        assert!(upper_avar(1.0, 0.0, 0.5).is_err());
    }

    #[test]
    fn a_white_rrw_curve_is_bounded_by_its_own_model_scaled() {
        // With the same EDF everywhere every u_i = f·σ²_true(τ_i): the overbound is √f × (N, K).
        let tau = log_taus(0.01, 1000.0, 60);
        let (n, k) = (1e-3, 1e-5);
        let edf = vec![50.0; tau.len()];
        let ob = overbound(
            &tau,
            &wr(n, k, &tau),
            &edf,
            &[],
            (n, k),
            &Default::default(),
        )
        .unwrap();
        let f = upper_avar(1.0, 50.0, 0.95).unwrap().sqrt();
        assert!(
            rel(ob.white, f * n) < 1e-6 && rel(ob.rrw, f * k) < 1e-6,
            "{ob:?}"
        );
        assert_eq!(ob.n_used, 60);
    }

    #[test]
    fn every_bound_is_met_and_the_vertex_beats_a_brute_force_grid() {
        // A curve with a bump (a Gauss–Markov term) between the white and rrw regions.
        let tau = log_taus(0.01, 3000.0, 80);
        let gm = Term::new(TermKind::GaussMarkov, 2e-4, 20.0);
        let (n, k) = (1e-3, 2e-6);
        let avar: Vec<f64> = wr(n, k, &tau)
            .iter()
            .zip(&tau)
            .map(|(v, &t)| v + gm.avar(t))
            .collect();
        let edf: Vec<f64> = tau.iter().map(|t| (1e5 / t).clamp(5.0, 1e4)).collect();
        let model = [
            Term::new(TermKind::White, n, 0.0),
            Term::new(TermKind::Rrw, k, 0.0),
            gm,
        ];
        let ob = overbound(&tau, &avar, &edf, &model, (n, k), &Default::default()).unwrap();
        let (a, b) = (ob.white.powi(2), ob.rrw.powi(2));
        let mut worst = f64::INFINITY;
        for (i, &t) in tau.iter().enumerate() {
            if ob.upper[i].is_finite() {
                worst = worst.min((a / t + b * t / 3.0) / ob.upper[i]);
            }
        }
        assert!(worst >= 1.0 - 1e-9, "{worst}");
        assert!(!ob.binding.is_empty());
        assert!(
            ob.binding_terms.contains(&Some(TermKind::GaussMarkov)),
            "{ob:?}"
        );
        // No feasible point of a 400 × 400 log grid around the solution has a lower cost.
        let cost = |a: f64, b: f64| a / (n * n) + b / (k * k);
        let best = cost(a, b);
        for i in 0..400 {
            for j in 0..400 {
                let (ga, gb) = (
                    a * 10f64.powf(-1.0 + 2.0 * i as f64 / 399.0),
                    b * 10f64.powf(-1.0 + 2.0 * j as f64 / 399.0),
                );
                let ok = tau.iter().enumerate().all(|(q, &t)| {
                    !ob.upper[q].is_finite() || ga / t + gb * t / 3.0 >= ob.upper[q]
                });
                if ok {
                    assert!(cost(ga, gb) >= best * (1.0 - 1e-9), "{ga} {gb}");
                }
            }
        }
    }

    #[test]
    fn a_curve_with_only_white_noise_needs_no_random_walk() {
        let tau = log_taus(0.01, 10.0, 30);
        let ob = overbound(
            &tau,
            &wr(1e-3, 0.0, &tau),
            &vec![100.0; 30],
            &[],
            (0.0, 0.0),
            &Default::default(),
        )
        .unwrap();
        assert_eq!(ob.rrw, 0.0);
        assert_eq!(ob.binding.len(), 30); // every point of a pure −½ line binds
    }

    #[test]
    fn a_value_no_point_forces_stays_at_the_best_fit() {
        // A short white-only record (τ ≤ 10 s) with a best fit that has K₀ > 0: no point forces K,
        // so K stays at K₀ (not 0 with N inflated), N covers what K₀ leaves.
        let tau = log_taus(0.01, 10.0, 30);
        let (n, k) = (1e-3, 1e-5);
        let ob = overbound(
            &tau,
            &wr(n, 0.0, &tau),
            &vec![100.0; 30],
            &[],
            (n, k),
            &Default::default(),
        )
        .unwrap();
        assert_eq!(ob.rrw, k, "{ob:?}");
        assert!(ob.rrw_at_floor && !ob.white_at_floor, "{ob:?}");
        // N² is the largest of (u_i − K₀²τ_i/3)·τ_i, u_i = f·N²/τ_i: the τ where K₀ helps least.
        let f = upper_avar(1.0, 100.0, 0.95).unwrap();
        let need = tau
            .iter()
            .map(|&t| (f * n * n / t - k * k * t / 3.0) * t)
            .fold(0.0, f64::max);
        assert!(
            rel(ob.white, need.sqrt()) < 1e-9,
            "{} {}",
            ob.white,
            need.sqrt()
        );
        // A curve below the best fit everywhere forces neither: both at the floor.
        let ob = overbound(
            &tau,
            &wr(0.5 * n, 0.0, &tau),
            &vec![100.0; 30],
            &[],
            (n, k),
            &Default::default(),
        )
        .unwrap();
        assert_eq!((ob.white, ob.rrw), (n, k));
        assert!(ob.white_at_floor && ob.rrw_at_floor && ob.binding.is_empty());
    }

    #[test]
    fn the_general_cover_meets_each_constraint_it_needs() {
        // Two separate constraints: each variable covers its own.
        assert_eq!(
            cover(&[1.0, 0.0], &[0.0, 1.0], &[2.0, 3.0], (None, None)),
            (2.0, 3.0)
        );
        // One constraint shared: the variable with the larger normaliser (cost b/4) takes it all.
        let (a, b) = cover(&[1.0], &[1.0], &[2.0], (Some(1.0), Some(4.0)));
        assert_eq!((a, b), (0.0, 2.0));
        // Two crossing constraints meet at a vertex: a + 2b ≥ 4, 2a + b ≥ 4 → a = b = 4/3.
        let (a, b) = cover(
            &[1.0, 2.0],
            &[2.0, 1.0],
            &[4.0, 4.0],
            (Some(1.0), Some(1.0)),
        );
        assert!(
            (a - 4.0 / 3.0).abs() < 1e-12 && (b - 4.0 / 3.0).abs() < 1e-12,
            "{a} {b}"
        );
        // Constraints that already hold (u ≤ 0) need nothing.
        assert_eq!(cover(&[1.0], &[1.0], &[-1.0], (None, None)), (0.0, 0.0));
    }

    #[test]
    fn the_tightest_cover_follows_the_shape_it_can() {
        // The measurement is exactly 1·c + 3·p + 0.5·q: the cover finds it, t = 1.
        let p = [1.0, 0.5, 0.2, 0.1];
        let q = [0.1, 0.3, 0.9, 2.0];
        let c = [0.2, 0.2, 0.2, 0.2];
        let u: Vec<f64> = (0..4).map(|i| c[i] + 3.0 * p[i] + 0.5 * q[i]).collect();
        let (a, b, t) = tightest_cover(&p, &q, &c, &u);
        assert!(
            (a - 3.0).abs() < 1e-4 && (b - 0.5).abs() < 1e-4 && (t - 1.0).abs() < 1e-5,
            "{a} {b} {t}"
        );
        // A shape the columns cannot follow: covered everywhere, over by the least possible.
        let u2 = [1.0, 1.0, 1.0, 1.0];
        let (a, b, t) = tightest_cover(&p, &q, &[0.0; 4], &u2);
        for i in 0..4 {
            let v = a * p[i] + b * q[i];
            assert!(v >= 1.0 - 1e-9 && v <= t * (1.0 + 1e-9), "{i}: {v} {t}");
        }
        // the cheapest cover over-predicts more
        let (ca, cb) = cover(&p, &q, &u2, (Some(1.0), Some(1.0)));
        let t_cover = (0..4).map(|i| ca * p[i] + cb * q[i]).fold(0.0, f64::max);
        assert!(t <= t_cover + 1e-9, "{t} {t_cover}");
    }

    #[test]
    fn no_usable_point_and_bad_options_are_errors() {
        let tau = [1.0, 2.0];
        let e = overbound(
            &tau,
            &[1.0, 1.0],
            &[2.0, 2.0],
            &[],
            (1.0, 1.0),
            &Default::default(),
        );
        assert!(e.unwrap_err().to_string().contains("no usable point"));
        let opts = OverboundOptions {
            min_edf: f64::NAN,
            ..Default::default()
        };
        assert!(overbound(&tau, &[1.0, 1.0], &[20.0, 20.0], &[], (1.0, 1.0), &opts).is_err());
        assert!(
            overbound(
                &tau,
                &[1.0],
                &[20.0, 20.0],
                &[],
                (1.0, 1.0),
                &Default::default()
            )
            .is_err()
        );
    }
}
