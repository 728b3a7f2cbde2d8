//! Time-domain effects ranked with the Allan-curve candidates, by the same criterion
//! (docs/theory.md §15.7).
//!
//! A warm-up transient, a bias step and a temperature-driven bias are estimated in the time
//! domain as a deterministic signal `s(t)`: `A·e^{−t/T}` (§14), `Σ δ_k·H(t − t_k)` (§15.5),
//! `b(T(t))` the fitted thermal polynomial at the sample temperatures (§16.2). The record is
//! `y = s + n`, so the overlapping estimator is
//!
//! $$\hat\sigma^2_y(\tau) = \hat\sigma^2_s(\tau) + \hat\sigma^2_n(\tau) + 2\,\widehat{\mathrm{cov}}_{s,n}(\tau),
//!   \qquad E\,\widehat{\mathrm{cov}} = 0,$$
//!
//! and the effect's Allan variance is the OADEV² of its estimated signal on the curve's
//! cluster sizes ([`signal_avar`], the second-difference kernel of [`crate::adev::oadev`]). A
//! noise-level step (§15.4) is not a signal but a white level that changes at `t_0`; its exact
//! expected AVAR is [`noise_step_avar`].
//!
//! The candidate of an effect is the base model's terms refitted (at their f0 / Tc,
//! [`fit_at_with`]) to the measured AVAR less the effect's, with the weights and EDFs of base +
//! effect, then compared with the measurement as base + effect ([`compare_with`]) with
//! `k_base + k_effect` parameters. Its `IC = χ²_eff + k ln n_eff` is the
//! IC of the IEEE 952 candidates ([`crate::model::diagnose`]), so one [`rank`] orders both.
//! The effect's share of the model enters the EDF as a power law of `α = −2` (a drift, as the
//! ramp) or `α = 0` (the noise-level step, white).

use crate::adev::oadev::second_difference_sums;
use crate::error::{Result, bad};
use crate::model::diagnose::{Comparison, compare_with};
use crate::model::fit::{Curve, Fit, FitOptions, fit_at_with};
use crate::model::terms::Term;
use crate::sum::Neumaier;

/// A time-domain effect that can be ranked with the Allan-curve candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Exponential settling of the bias after power-on (docs/theory.md §14).
    Warmup,
    /// A jump of the bias at one instant (§15.5).
    BiasStep,
    /// A change of the white level at one instant (§15.4).
    NoiseStep,
    /// The bias following the temperature channel (§16).
    Thermal,
}

/// Every effect, in the order of their names in [`Effect::name`].
pub const EFFECTS: [Effect; 4] = [
    Effect::Warmup,
    Effect::NoiseStep,
    Effect::BiasStep,
    Effect::Thermal,
];

impl Effect {
    /// The name the diagnosis uses: `warm-up transient`, `noise-level step`, `bias step`,
    /// `temperature-driven bias`.
    pub fn name(self) -> &'static str {
        match self {
            Effect::Warmup => "warm-up transient",
            Effect::NoiseStep => "noise-level step",
            Effect::BiasStep => "bias step",
            Effect::Thermal => "temperature-driven bias",
        }
    }

    /// α of the power law whose EDF the effect's share of the model AVAR gets.
    pub fn alpha(self) -> i32 {
        match self {
            Effect::NoiseStep => 0,
            _ => -2,
        }
    }

    /// The effect of `name`.
    ///
    /// # Errors
    /// `InvalidParameter` for an unknown name.
    pub fn parse(name: &str) -> Result<Self> {
        EFFECTS
            .into_iter()
            .find(|e| e.name() == name)
            .ok_or_else(|| {
                crate::names::unknown("effect", EFFECTS.iter().map(|e| e.name()), None, name)
            })
    }
}

/// What to do about `effect`: for a warm-up `t_s` is its settling time ("let it warm up ~N
/// min", [`crate::warmup::meaning::warmup_fix`]), for a step its time ("check power and
/// mounting at t = …", [`crate::stationarity::meaning::effect_meaning`]); a temperature-driven
/// bias needs a heater or a thermal calibration ([`crate::model::meaning::THERMAL_FIX`]).
pub fn fix(effect: Effect, t_s: f64) -> String {
    match effect {
        Effect::Warmup => crate::warmup::meaning::warmup_fix(t_s),
        Effect::Thermal => crate::model::meaning::THERMAL_FIX.to_string(),
        Effect::BiasStep | Effect::NoiseStep => {
            // a step's fix does not depend on a temperature channel
            crate::stationarity::meaning::effect_meaning(effect.name(), t_s, false)
                .map(|(_, f)| f)
                .unwrap_or_default()
        }
    }
}

/// OADEV² of the signal `y` (one value per sample) at each cluster size `m`, in the unit of `y`²:
/// `D_m / (2 m² (L − 2m + 1))` with `D_m` the sum of squared second differences of the phase
/// `θ_j = Σ_{i<j} y_i` (docs/theory.md §1.2). NaN where `2m ≥ L`.
pub fn signal_avar(y: &[f64], m: &[usize]) -> Vec<f64> {
    let mut theta = Vec::with_capacity(y.len() + 1);
    let mut s = Neumaier::new();
    theta.push(0.0);
    for &v in y {
        s.add(v);
        theta.push(s.value());
    }
    let l = y.len();
    let mut ok: Vec<usize> = m.iter().copied().filter(|&k| k >= 1 && 2 * k < l).collect();
    ok.sort_unstable();
    ok.dedup();
    let d = second_difference_sums(&theta, &ok, 0);
    m.iter()
        .map(|&k| match ok.binary_search(&k) {
            Ok(i) => d[i] / (2.0 * (k * k) as f64 * (l - 2 * k + 1) as f64),
            Err(_) => f64::NAN,
        })
        .collect()
}

/// `A·e^{−t_i/T}` at `t_i = i/fs`, `i < n` (the warm-up transient of docs/theory.md §14.1).
pub fn warmup_signal(n: usize, fs: f64, amplitude: f64, time_constant_s: f64) -> Vec<f64> {
    (0..n)
        .map(|i| amplitude * (-(i as f64) / fs / time_constant_s).exp())
        .collect()
}

/// `Σ_k δ_k·[t_i ≥ t_k]` at `t_i = i/fs` for the steps `(t_k s, δ_k)`.
pub fn step_signal(n: usize, fs: f64, steps: &[(f64, f64)]) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for &(t, size) in steps {
        let first = ((t * fs).ceil().max(0.0) as usize).min(n);
        for v in &mut out[first..] {
            *v += size;
        }
    }
    out
}

/// `Σ_{j<s} c_j(m)`, `c_j` the number of overlapping pair positions `k ∈ [0, K)` whose span
/// `[k, k + 2m)` holds sample `j`: `Σ_{k<K} clamp(s − k, 0, 2m)`.
fn covered(s: i64, m: i64, k_terms: i64) -> f64 {
    let last = k_terms - 1;
    let full_hi = last.min(s - 2 * m);
    let full = if full_hi >= 0 {
        (full_hi + 1) as f64
    } else {
        0.0
    };
    let (lo, hi) = ((s - 2 * m + 1).max(0), last.min(s - 1));
    let part = if hi >= lo {
        ((s - lo) + (s - hi)) as f64 * (hi - lo + 1) as f64 / 2.0
    } else {
        0.0
    };
    2.0 * m as f64 * full + part
}

/// Expected OADEV² of white noise whose level changes at the steps `(t_k s, ratio_k)` (the
/// standard deviation after over before), scaled so that its duration-weighted mean level is
/// the white density `white` (unit·√s) — the white term it replaces:
///
/// `E σ̂²(m) = Σ_j v_j c_j(m) / (2 m² K)`, `K = L − 2m + 1`, `v_j` the per-sample variance,
///
/// `c_j(m)` as in [`covered`]. For a constant `v` it is `v/m = N²/τ`; a step changes it only
/// through the weights `c_j`, which differ from uniform within `2m` of the record's ends
/// (docs/theory.md §15.7).
pub fn noise_step_avar(
    n: usize,
    fs: f64,
    white: f64,
    steps: &[(f64, f64)],
    m: &[usize],
) -> Vec<f64> {
    let mut cuts: Vec<(usize, f64)> = steps
        .iter()
        .map(|&(t, r)| (((t * fs).round().max(0.0) as usize).min(n), r * r))
        .collect();
    cuts.sort_by_key(|c| c.0);
    // segments [start, end) with their relative variance
    let mut segs: Vec<(usize, usize, f64)> = Vec::new();
    let (mut start, mut v) = (0, 1.0);
    for &(at, r2) in &cuts {
        segs.push((start, at, v));
        (start, v) = (at, v * r2);
    }
    segs.push((start, n, v));
    let mean: f64 = segs.iter().map(|s| (s.1 - s.0) as f64 * s.2).sum::<f64>() / n as f64;
    let scale = white * white * fs / mean;
    m.iter()
        .map(|&k| {
            if k == 0 || 2 * k >= n {
                return f64::NAN;
            }
            let (ki, kt) = (k as i64, (n - 2 * k + 1) as i64);
            let total: f64 = segs
                .iter()
                .map(|&(a, b, rel)| rel * (covered(b as i64, ki, kt) - covered(a as i64, ki, kt)))
                .sum();
            scale * total / (2.0 * (k * k) as f64 * kt as f64)
        })
        .collect()
}

/// The refitted base of an effect and its comparison with the measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectCandidate {
    /// The effect.
    pub effect: Effect,
    /// The base terms refitted to the measured AVAR less the effect's.
    pub fit: Fit,
    /// Base + effect against the measured curve, with `k_base + k_effect` parameters.
    pub comparison: Comparison,
    /// The effect's AVAR at each curve point.
    pub avar: Vec<f64>,
}

/// The candidate of `effect` whose AVAR at each curve point is `avar` and which has `k_effect`
/// parameters: `base` refitted at its f0 / Tc with `avar` as a fixed part of the model
/// ([`fit_at_with`]), then compared as base + effect.
///
/// # Errors
/// `InvalidParameter` when `avar` is not one value per point, or from [`fit_at_with`] and
/// [`compare_with`].
pub fn effect_candidate(
    curve: &Curve<'_>,
    base: &[Term],
    effect: Effect,
    avar: Vec<f64>,
    k_effect: usize,
    opts: &FitOptions,
) -> Result<EffectCandidate> {
    let n = curve.n_points()?;
    if avar.len() != n {
        return Err(bad(
            "avar",
            format!(
                "must give one AVAR per curve point ({n}), got {}",
                avar.len()
            ),
        ));
    }
    let extra: Vec<f64> = avar
        .iter()
        .map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 })
        .collect();
    let fit = fit_at_with(curve, base, Some((&extra, effect.alpha())), opts)?;
    let terms: Vec<Term> = fit.terms.iter().map(|t| t.term).collect();
    let comparison = compare_with(
        curve,
        &terms,
        Some((&extra, effect.alpha())),
        fit.n_params + k_effect,
        opts,
    )?;
    Ok(EffectCandidate {
        effect,
        fit,
        comparison,
        avar: extra,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct O(L·m) overlapping AVAR of `y` at `m`.
    fn direct(y: &[f64], m: usize) -> f64 {
        let mean = |a: usize| y[a..a + m].iter().sum::<f64>() / m as f64;
        let k = y.len() - 2 * m + 1;
        (0..k).map(|i| (mean(i + m) - mean(i)).powi(2)).sum::<f64>() / (2.0 * k as f64)
    }

    #[test]
    fn signal_avar_matches_the_direct_sum() {
        let y = warmup_signal(2000, 10.0, 0.3, 25.0);
        let steps = step_signal(2000, 10.0, &[(61.3, 0.2), (150.0, -0.1)]);
        for sig in [&y, &steps] {
            let got = signal_avar(sig, &[1, 3, 64, 999, 1000]);
            for (i, m) in [1, 3, 64, 999].into_iter().enumerate() {
                assert!(
                    (got[i] / direct(sig, m) - 1.0).abs() < 1e-9,
                    "{m}: {}",
                    got[i]
                );
            }
            assert!(got[4].is_nan());
        }
    }

    #[test]
    fn a_step_is_rate_random_walk_like_at_mid_tau() {
        // δ at mid-record: the 2m pairs straddling it differ by a triangle of height δ, so
        // σ² ≈ δ²·m/(3L) for 1 ≪ m ≪ L — the AVAR K²τ/3 of a random walk with K² = δ²/T
        let (n, d) = (100_000, 1.0);
        let s = step_signal(n, 1.0, &[(50_000.0, d)]);
        let got = signal_avar(&s, &[100])[0];
        let want = d * d * 100.0 / (3.0 * n as f64);
        assert!((got / want - 1.0).abs() < 0.01, "{got} {want}");
    }

    #[test]
    fn noise_step_avar_is_the_expectation_of_the_estimator() {
        // Exact: a per-sample variance v_j gives E σ̂² = Σ_j v_j c_j / (2m²K); check c_j by
        // counting directly.
        let (n, fs, white) = (300, 1.0, 1.0);
        let steps = [(100.0, 2.0)];
        let v: Vec<f64> = (0..n).map(|j| if j < 100 { 1.0 } else { 4.0 }).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        for m in [1usize, 7, 50, 149] {
            let k = n - 2 * m + 1;
            let mut acc = 0.0;
            for start in 0..k {
                acc += v[start..start + 2 * m].iter().sum::<f64>();
            }
            let want = acc / mean / (2.0 * (m * m) as f64 * k as f64);
            let got = noise_step_avar(n, fs, white, &steps, &[m])[0];
            assert!((got / want - 1.0).abs() < 1e-12, "{m}: {got} {want}");
        }
        // no step: white's N²/τ
        let flat = noise_step_avar(1000, 100.0, 2e-3, &[], &[1, 10, 100]);
        for (f, m) in flat.iter().zip([1.0, 10.0, 100.0]) {
            assert!((f / (4e-6 / (m / 100.0)) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn every_effect_has_its_fix() {
        assert!(fix(Effect::Warmup, 130.0).starts_with("let it warm up ~3 min"));
        assert!(fix(Effect::Thermal, 0.0).contains("a heater"));
        for e in [Effect::BiasStep, Effect::NoiseStep] {
            assert!(fix(e, 2430.4).contains("check power and mounting at t = 2430 s"));
        }
    }

    #[test]
    fn a_term_given_as_the_fixed_part_is_not_fitted_again() {
        use crate::model::terms::{TermKind, total_avar};
        use crate::test_util::term;
        let (fs, l) = (100.0, 360_000);
        let tau: Vec<f64> = (0..16).map(|j| (1usize << j) as f64 / fs).collect();
        let truth = [
            term(TermKind::White, 1e-3, 0.0),
            term(TermKind::Rrw, 1e-5, 0.0),
        ];
        let avar: Vec<f64> = tau.iter().map(|&t| total_avar(&truth, t)).collect();
        let curve = Curve::new(&tau, &avar, Some(l), Some(fs));
        let fixed: Vec<f64> = tau.iter().map(|&t| truth[1].avar(t)).collect();
        let base = [
            term(TermKind::White, 0.0, 0.0),
            term(TermKind::Rrw, 0.0, 0.0),
        ];
        let c = effect_candidate(
            &curve,
            &base,
            Effect::Warmup,
            fixed,
            2,
            &FitOptions::default(),
        )
        .unwrap();
        let (w, k) = (c.fit.terms[0].term.value, c.fit.terms[1].term.value);
        assert!((w / 1e-3 - 1.0).abs() < 1e-6 && k < 1e-8, "{w} {k}");
        assert!(c.comparison.consistent && c.comparison.n_params == 4);
    }

    #[test]
    fn names_parse_back() {
        for e in EFFECTS {
            assert_eq!(Effect::parse(e.name()).unwrap(), e);
        }
        assert!(Effect::parse("drift").is_err());
    }
}
