//! The white-noise density a model carries below its correlated terms: the `N` a Kalibr or VIO
//! noise file needs (docs/theory.md §13.5).
//!
//! An estimator that models the rate error as white noise plus a random-walk bias needs the
//! density of everything that is white *on the time scales it propagates over*. A model may
//! hold that density in more than one term:
//!
//! * `white` — `N²` (one-sided `S = 2N²`);
//! * a Gauss–Markov term of correlation time `Tc` at most a tenth of `τ_min`: there and beyond it
//!   is band-limited white (at `τ ≫ Tc` its AVAR is `2σ²Tc/τ`, the AVAR of white noise of
//!   density `σ√(2Tc)`; its PSD is flat at `4σ²Tc` below its corner `1/(2πTc)`). `τ_min` is the
//!   τ in the fitted range where the ADEV is smallest once every Gauss–Markov term is replaced by
//!   that white asymptote — where the white part meets the bias part. A Gauss–Markov term of
//!   longer `Tc` shapes the bias-instability region: a slow bias process, not white, left out;
//!   so is one with `Tc` over [`MAX_WHITE_TC`], which is not white on the time scale an aided
//!   estimator propagates over.
//!   (Neither the model's own ADEV minimum — a Gauss–Markov AVAR falls as `1/τ` past its bump,
//!   so the minimum can sit at the longest τ — nor that of the other terms alone — without a
//!   white term it sits at the shortest τ — would do.)
//!
//! The density is `N_eq = √(N² + Σ 2σ_i²Tc_i)`, with the uncertainty propagated to first order
//! from the terms' one-sigma values as if independent (the fit's covariance is not carried):
//! `σ(N_eq²)² = (2Nσ_N)² + Σ (4σTc σ_σ)² + (2σ² σ_Tc)²`. Quantization, flicker, random walks,
//! ramps and sinusoids carry no white density (quantization's rate PSD vanishes at `f → 0`).
//! A resonance's band power is not white density either (docs/theory.md §2.3): it sits around f0,
//! inside the band an estimator integrates over at the sensor rate. Its low-frequency plateau
//! `S(0) = 4σ²/(Qω0)` is, though, exactly like a Gauss–Markov term's: at `τ ≫ 2Q/ω0` (its
//! envelope time) its AVAR is `2σ²/(Qω0τ)`, white noise of density `N_r = σ√(2/(Qω0))`. It is
//! counted by the Gauss–Markov rule — when the envelope time `2Q/ω0` is under the split τ — with
//! `σ(N_r²)² = (2N_r²σ_σ/σ)² + (N_r²σ_f0/f0)² + (N_r²σ_Q/Q)²`. (A narrow resonance at 20 Hz,
//! Q = 12, has an envelope time of 0.19 s and is not counted; a broad fitted one, Q ≈ 2 at 10 Hz,
//! takes over part of the white floor and must give it back: without it the N of the real
//! ADIS16405 gyro z fell 35–50 % below its measured PSD level.)

use crate::model::{FittedTerm, Term, TermKind, total_avar};

/// The longest correlation time (s) of a Gauss–Markov term counted as white: it must be white
/// (`τ ≥ 10 Tc`) by 1 s, the longest interval over which an aided estimator (a VIO filter at a
/// camera rate ≥ 1 Hz) propagates the IMU alone; a corner `1/(2πTc)` of 1.6 Hz or more.
pub const MAX_WHITE_TC: f64 = 0.1;

/// The white-equivalent density of a model and where it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct WhiteLevel {
    /// `N_eq`, input unit·√s (= unit/√Hz).
    pub density: f64,
    /// One-sigma uncertainty of `density` (NaN when a part has none).
    pub sigma: f64,
    /// The `white` term's share, `N` (0 without one).
    pub white: f64,
    /// Each Gauss–Markov term counted: `(Tc s, σ√(2Tc))`.
    pub band_limited: Vec<(f64, f64)>,
    /// Each resonance whose low-frequency plateau is counted: `(f0 Hz, σ√(2/(Qω0)))`.
    pub resonant: Vec<(f64, f64)>,
    /// Each decimated-white term counted: `(filter span W s, N)`.
    pub decimated: Vec<(f64, f64)>,
    /// The τ (s) below which a Gauss–Markov `Tc` counts as band-limited white
    /// (`min(τ_min/10, MAX_WHITE_TC)`, module docs).
    pub split_tau: f64,
}

impl WhiteLevel {
    /// Plain words for where the density comes from (`white`, `band-limited white (corner
    /// 58.3 Hz)`, both joined by `+`, or `none`).
    pub fn source(&self) -> String {
        let mut parts = Vec::new();
        if self.white > 0.0 {
            parts.push("white".to_string());
        }
        for (tc, _) in &self.band_limited {
            let fc = 1.0 / (2.0 * std::f64::consts::PI * tc);
            parts.push(format!("band-limited white (corner {fc:.3} Hz)"));
        }
        for (f0, _) in &self.resonant {
            parts.push(format!("the plateau of a resonance at {f0:.3} Hz"));
        }
        for (w, _) in &self.decimated {
            parts.push(format!(
                "white behind the sensor's decimation filter (span {:.3} ms)",
                w * 1e3
            ));
        }
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(" + ")
        }
    }
}

/// τ (s) in `[tau_lo, tau_hi]` where the model's ADEV is smallest, on a grid of 64 points per
/// decade (`tau_hi` when the ADEV falls all the way).
pub fn adev_minimum_tau(terms: &[Term], tau_lo: f64, tau_hi: f64) -> f64 {
    if !(tau_lo > 0.0 && tau_hi > tau_lo) {
        return tau_hi;
    }
    let n = ((tau_hi / tau_lo).log10() * 64.0).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| tau_lo * (tau_hi / tau_lo).powf(i as f64 / n as f64))
        .map(|t| (t, total_avar(terms, t)))
        .fold((tau_hi, f64::INFINITY), |best, (t, a)| {
            if a < best.1 { (t, a) } else { best }
        })
        .0
}

/// The white-equivalent density of `terms` fitted on `[tau_lo, tau_hi]` s (module formula).
pub fn white_level(terms: &[FittedTerm], tau_lo: f64, tau_hi: f64) -> WhiteLevel {
    // Every Gauss–Markov term as the white noise it becomes at τ ≫ Tc.
    let as_white: Vec<Term> = terms
        .iter()
        .map(|t| match t.term.kind {
            TermKind::GaussMarkov => Term::new(
                TermKind::White,
                t.term.value * (2.0 * t.term.theta.max(0.0)).sqrt(),
                0.0,
            ),
            TermKind::Resonance => Term::new(TermKind::White, resonance_plateau(&t.term).0, 0.0),
            TermKind::DecimatedWhite => Term::new(TermKind::White, t.term.value, 0.0),
            _ => t.term,
        })
        .collect();
    let split_tau = (adev_minimum_tau(&as_white, tau_lo, tau_hi) / 10.0).min(MAX_WHITE_TC);
    let (mut n2, mut var) = (0.0, 0.0);
    let mut white = 0.0;
    let mut band_limited = Vec::new();
    let mut resonant = Vec::new();
    let mut decimated = Vec::new();
    for t in terms {
        let (v, th) = (t.term.value, t.term.theta);
        match t.term.kind {
            TermKind::White if v > 0.0 => {
                white = v;
                n2 += v * v;
                var += (2.0 * v * t.sigma).powi(2);
            }
            TermKind::GaussMarkov if v > 0.0 && th > 0.0 && th < split_tau => {
                n2 += 2.0 * v * v * th;
                var += (4.0 * v * th * t.sigma).powi(2) + (2.0 * v * v * t.theta_sigma).powi(2);
                band_limited.push((th, v * (2.0 * th).sqrt()));
            }
            // its coefficient is the samples' low-frequency density (model::decimated)
            TermKind::DecimatedWhite if v > 0.0 => {
                n2 += v * v;
                var += (2.0 * v * t.sigma).powi(2);
                decimated.push((th, v));
            }
            TermKind::Resonance if v > 0.0 && th > 0.0 => {
                let (n_r, envelope) = resonance_plateau(&t.term);
                if envelope < split_tau {
                    let n_r2 = n_r * n_r;
                    n2 += n_r2;
                    var += (2.0 * n_r2 * t.sigma / v).powi(2)
                        + (n_r2 * t.theta_sigma / th).powi(2)
                        + (n_r2 * t.theta2_sigma / t.term.theta2).powi(2);
                    resonant.push((th, n_r));
                }
            }
            _ => {}
        }
    }
    let density = n2.sqrt();
    WhiteLevel {
        density,
        sigma: if density > 0.0 {
            var.sqrt() / (2.0 * density)
        } else {
            f64::NAN
        },
        white,
        band_limited,
        resonant,
        decimated,
        split_tau,
    }
}

/// A resonance's low-frequency white density `σ√(2/(Qω0))` and its envelope time `2Q/ω0` (s).
fn resonance_plateau(t: &Term) -> (f64, f64) {
    let w0q = 2.0 * std::f64::consts::PI * t.theta * t.theta2;
    if w0q.is_nan() || w0q <= 0.0 {
        return (0.0, f64::INFINITY);
    }
    let w0 = 2.0 * std::f64::consts::PI * t.theta;
    (t.value * (2.0 / w0q).sqrt(), 2.0 * t.theta2 / w0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::rel;

    fn fitted(kind: TermKind, value: f64, theta: f64, sigma: f64, theta_sigma: f64) -> FittedTerm {
        FittedTerm {
            term: Term::new(kind, value, theta),
            sigma,
            theta_sigma,
            theta2_sigma: 0.0,
            at_zero: false,
        }
    }

    #[test]
    fn white_plus_short_gauss_markov_is_the_quadrature_sum() {
        let (n, s, tc) = (2.5e-4, 0.05, 0.0027); // a corner near 59 Hz, like a band-limited fit
        let terms = [
            fitted(TermKind::White, n, 0.0, 1e-6, 0.0),
            fitted(TermKind::GaussMarkov, s, tc, 1e-3, 1e-4),
            fitted(TermKind::Rrw, 1e-5, 0.0, 1e-6, 0.0),
        ];
        let w = white_level(&terms, 0.01, 1000.0);
        assert_eq!(w.split_tau, MAX_WHITE_TC);
        assert!(rel(w.density, (n * n + 2.0 * s * s * tc).sqrt()) < 1e-15);
        assert_eq!(w.band_limited.len(), 1);
        assert_eq!(w.source(), "white + band-limited white (corner 58.946 Hz)");
        // the propagated σ against a central difference of N_eq in each parameter
        let neq = |n: f64, s: f64, tc: f64| (n * n + 2.0 * s * s * tc).sqrt();
        let h = 1e-7;
        let d = [
            (neq(n + h, s, tc) - neq(n - h, s, tc)) / (2.0 * h) * 1e-6,
            (neq(n, s + h, tc) - neq(n, s - h, tc)) / (2.0 * h) * 1e-3,
            (neq(n, s, tc + h) - neq(n, s, tc - h)) / (2.0 * h) * 1e-4,
        ];
        let want = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(rel(w.sigma, want) < 1e-5, "{} vs {want}", w.sigma);
    }

    #[test]
    fn a_slow_gauss_markov_is_bias_not_white() {
        // white + rrw: ADEV minimum where N²/τ = K²τ/3, τ = √3 N/K (closed form).
        let (n, k) = (1e-3, 1e-5);
        let tau_min = 3f64.sqrt() * n / k;
        let wr = [
            fitted(TermKind::White, n, 0.0, 0.0, 0.0),
            fitted(TermKind::Rrw, k, 0.0, 0.0, 0.0),
        ];
        let raw: Vec<Term> = wr.iter().map(|t| t.term).collect();
        assert!(rel(adev_minimum_tau(&raw, 0.01, 1e4), tau_min) < 0.02);
        assert!(rel(adev_minimum_tau(&raw, 0.01, 1.0), 1.0) < 1e-12); // falls all the way
        let s = 1e-4;
        for (tc, counted) in [(300.0, false), (10.0, false), (0.05, true)] {
            let mut terms = wr.to_vec();
            terms.push(fitted(TermKind::GaussMarkov, s, tc, 0.0, 0.0));
            let w = white_level(&terms, 0.01, 1e4);
            // the minimum with the Gauss–Markov term as white of density σ√(2Tc)
            let n_all = (n * n + 2.0 * s * s * tc).sqrt();
            let split = (3f64.sqrt() * n_all / k / 10.0).min(MAX_WHITE_TC);
            assert!(rel(w.split_tau, split) < 0.02, "{} vs {split}", w.split_tau);
            assert_eq!(w.band_limited.len() == 1, counted, "Tc = {tc}");
        }
        // A band-limited floor with no white term (the fit of a filtered sensor): it is the N.
        let bl = [
            fitted(TermKind::GaussMarkov, 0.02, 0.0027, 0.0, 0.0),
            fitted(TermKind::Flicker, 1e-4, 0.0, 0.0, 0.0),
            fitted(TermKind::Rrw, 1e-5, 0.0, 0.0, 0.0),
        ];
        let w = white_level(&bl, 0.01, 1e3);
        assert!(
            rel(w.density, 0.02 * (2.0f64 * 0.0027).sqrt()) < 1e-15,
            "{w:?}"
        );
        // No white term and no short Gauss–Markov: nothing white, said so.
        let only = [fitted(TermKind::Flicker, 1e-4, 0.0, 0.0, 0.0)];
        let w = white_level(&only, 0.01, 100.0);
        assert_eq!((w.density, w.source().as_str()), (0.0, "none"));
    }
}
