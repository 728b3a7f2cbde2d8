//! The registry of noise terms: one table, one row per [`TermKind`], that every front end reads.
//!
//! Each row ([`TermSpec`]) gives the name users type, the parameter keys with their symbols and
//! the unit rule of each parameter ([`UnitRule`], for a rate measured in some unit u/s), whether
//! the term is in the default model, the one-sided power spectral density ([`TermKind::psd`],
//! [`TermKind::line`]), the drift law of dead reckoning that applies to it, and the plain words of
//! its meaning and its usual cause (composed with fitted values by [`crate::model::meaning`]).
//! The AVAR of each term is [`TermKind::shape`] ([`crate::model::terms`]).
//!
//! # Spectral densities
//!
//! `S(f)` is the **one-sided** PSD of the rate (u²/Hz, `∫₀^∞ S df` = variance), the convention of
//! NIST SP 1065 eq. (65), in which the Allan variance is the exact transfer-function integral
//!
//! $$\sigma^2(\tau) = 2\int_0^\infty S(f)\,\frac{\sin^4(\pi f\tau)}{(\pi f\tau)^2}\,df .$$
//!
//! IEEE Std 952-1997 Annex C writes the same integral with a factor 4 and its `S_Ω(f)` (so
//! `S = 2 S_Ω`): white `S_Ω = N²`, flicker `S_Ω = B²/(2πf)`, RRW `S_Ω = (K/2π)²/f²`,
//! quantization `S_Ω = (4Q²/τ0) sin²(πfτ0)`. With unit coefficient (`c` = 1 in `c·φ(τ)`):
//!
//! | term | one-sided `S(f)` | AVAR |
//! |---|---|---|
//! | quantization | `(8/τ0) sin²(πfτ0)` (sampled at τ0) | `3/τ²` at `τ = mτ0` |
//! | white | `2` | `1/τ` |
//! | flicker | `1/(πf)` (no cut-off) | `2 ln 2/π` |
//! | rrw | `1/(2π²f²)` | `τ/3` |
//! | ramp | none (deterministic, not stationary) | `τ²/2` |
//! | sinusoid | a line of power `1/2` at f0: `½ δ(f − f0)` | `sin⁴(πf0τ)/(πf0τ)²` |
//! | gauss_markov | `4Tc/(1 + (2πfTc)²)` (unit variance) | [`crate::model::terms::gauss_markov_shape`] |
//! | resonance | `(4ω0³/Q) / ((ω0² − ω²)² + (ω0ω/Q)²)`, `ω = 2πf` (unit variance) | [`crate::model::terms::resonance_shape`] |
//!
//! The ramp `R t` has no PSD: IEEE 952's formal `R²/(2πf)³` makes the integral above diverge at
//! `f → 0`, and its AVAR `R²τ²/2` follows from the time domain (a deterministic drift), so
//! [`TermKind::psd`] returns NaN for it. The sinusoid `Ω0 sin(2πf0t + φ)` has all its power
//! `Ω0²/2` on one line ([`TermKind::line`]); its density part is 0. The Gauss–Markov process
//! `dx/dt = −x/Tc + w` of stationary variance σ² has the Lorentzian above (Gelb, *Applied Optimal
//! Estimation*, Table 3.1-1; `S(0) = 4σ²Tc = 2 N_eq²` with `N_eq = σ√(2Tc)`, the white density
//! it carries below its corner `1/(2πTc)`). Quantization is white noise on the integrated signal,
//! sampled at τ0: its rate PSD depends on τ0, so [`TermKind::psd`] takes it.
//!
//! The resonance `x'' + (ω0/Q)x' + ω0²x = w` (w white of two-sided intensity `q`, `ω0 = 2πf0`)
//! has the one-sided PSD `2q/((ω0² − ω²)² + (ω0ω/Q)²)` and the variance `qQ/(2ω0³)` (the
//! integral `∫|H(iω)|²dω = πQ/ω0³` of a second-order system; e.g. Gelb, *Applied Optimal
//! Estimation*, Table 3.1-1, second-order Markov row); with `q = 2σ²ω0³/Q` its variance is σ²,
//! the row above. Its peak sits at `ω0√(1 − 1/(2Q²))` with half-power width `≈ f0/Q`; below it the
//! PSD is flat at `S(0) = 4σ²/(Qω0)`. A narrowband noise, not a line: unlike the sinusoid its power
//! is spread over `≈ f0/Q` and its phase wanders over the envelope time `2Q/ω0`.
//!
//! The diagnosis also proposes `band_limited_white`: not a term but a change of the model
//! ([`crate::model::diagnose::Change::BandLimitedWhite`]), white noise replaced by a Gauss–Markov
//! term of short Tc; its parameters are the `gauss_markov` ones.

use std::f64::consts::PI;

use crate::error::Result;
use crate::model::terms::{ALL_TERMS, TermKind};

/// Which number of a [`crate::model::Term`] a parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// `Term::value`: Q, N, B, K, R, Ω0 or σ.
    Value,
    /// `Term::theta`: f0 (Hz) or Tc (s).
    Theta,
    /// `Term::theta2`: the resonance's quality factor Q.
    Theta2,
}

/// How a parameter's unit follows from the rate unit `u` (e.g. `rad/s`, `m/s^2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitRule {
    /// The integrated unit: `rad` for `rad/s`, `m/s` for `m/s^2`, `deg` for `deg/s`, else `u·s`.
    Integrated,
    /// A white density: `u/√Hz`.
    Density,
    /// The rate unit itself: `u`.
    Rate,
    /// A random-walk density: (`u` per second)`/√Hz`, e.g. `rad/s^2/√Hz`.
    PerSecondDensity,
    /// `u` per second: `rad/s^2` for `rad/s`, `m/s^3` for `m/s^2`, `deg/s^2`, else `u/s`.
    PerSecond,
    /// `Hz`.
    Hertz,
    /// `s`.
    Seconds,
    /// Dimensionless (a quality factor): the empty unit.
    Dimensionless,
}

impl UnitRule {
    /// Short name (`integrated`, `density`, `rate`, `per_second_density`, `per_second`, `hertz`,
    /// `seconds`).
    pub fn name(self) -> &'static str {
        match self {
            UnitRule::Integrated => "integrated",
            UnitRule::Density => "density",
            UnitRule::Rate => "rate",
            UnitRule::PerSecondDensity => "per_second_density",
            UnitRule::PerSecond => "per_second",
            UnitRule::Hertz => "hertz",
            UnitRule::Seconds => "seconds",
            UnitRule::Dimensionless => "dimensionless",
        }
    }

    /// The unit for a rate in `rate_unit` (`""` means unknown and reads `u`).
    pub fn unit(self, rate_unit: &str) -> String {
        let u = if rate_unit.is_empty() { "u" } else { rate_unit };
        let per_s = || match u {
            "rad/s" => "rad/s^2".to_string(),
            "m/s^2" => "m/s^3".to_string(),
            "deg/s" => "deg/s^2".to_string(),
            _ => format!("{u}/s"),
        };
        match self {
            UnitRule::Integrated => match u {
                "rad/s" => "rad".to_string(),
                "m/s^2" => "m/s".to_string(),
                "deg/s" => "deg".to_string(),
                _ => format!("{u}·s"),
            },
            UnitRule::Density => format!("{u}/√Hz"),
            UnitRule::Rate => u.to_string(),
            UnitRule::PerSecondDensity => format!("{}/√Hz", per_s()),
            UnitRule::PerSecond => per_s(),
            UnitRule::Hertz => "Hz".to_string(),
            UnitRule::Seconds => "s".to_string(),
            UnitRule::Dimensionless => String::new(),
        }
    }
}

/// One parameter of a term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamSpec {
    /// Key as users write it (`white`, `sinusoid_frequency`, …).
    pub key: &'static str,
    /// IEEE / textbook symbol (`N`, `f0`, …).
    pub symbol: &'static str,
    /// Unit rule.
    pub unit: UnitRule,
    /// Which number of the term it is.
    pub slot: Slot,
}

/// What the spectrum of a term is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spectrum {
    /// A density [`TermKind::psd`].
    Density,
    /// One spectral line [`TermKind::line`] (the density part is 0).
    Line,
    /// No stationary spectrum (deterministic drift): [`TermKind::psd`] is NaN.
    NotStationary,
}

impl Spectrum {
    /// `density`, `line` or `not_stationary`.
    pub fn name(self) -> &'static str {
        match self {
            Spectrum::Density => "density",
            Spectrum::Line => "line",
            Spectrum::NotStationary => "not_stationary",
        }
    }
}

/// One row of the registry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TermSpec {
    /// The term.
    pub kind: TermKind,
    /// Parameters: the value first, then θ for the nonlinear terms (and θ₂ for the resonance).
    pub params: &'static [ParamSpec],
    /// Whether the term is in the default model (`white, flicker, rrw`).
    pub default: bool,
    /// What its spectrum is.
    pub spectrum: Spectrum,
    /// The one-sided PSD in words (see the module table).
    pub psd: &'static str,
    /// Name of the dead-reckoning drift law that applies (the functions of the drift module:
    /// `quantization`, `white`, `flicker`, `rrw`, `ramp`, `sinusoid`, `gauss_markov`, `resonance`).
    pub drift_law: &'static str,
    /// Label of the term in a drift budget.
    pub drift_label: &'static str,
    /// What the term is, physically, and its ADEV signature.
    pub meaning: &'static str,
    /// Where it usually comes from / what to check.
    pub suggestion: &'static str,
}

const fn p(key: &'static str, symbol: &'static str, unit: UnitRule, slot: Slot) -> ParamSpec {
    ParamSpec {
        key,
        symbol,
        unit,
        slot,
    }
}

/// The registry, in [`ALL_TERMS`] order.
pub static REGISTRY: [TermSpec; 9] = [
    TermSpec {
        kind: TermKind::Quantization,
        params: &[p("quantization", "Q", UnitRule::Integrated, Slot::Value)],
        default: false,
        spectrum: Spectrum::Density,
        psd: "S(f) = (8 Q²/τ0) sin²(π f τ0)",
        drift_law: "quantization",
        drift_label: "quantization",
        meaning: "white angle noise, ADEV slope -1 at the smallest τ",
        suggestion: "ADC or timestamp resolution; if it sits only at the smallest τ, check the timestamps first",
    },
    TermSpec {
        kind: TermKind::White,
        params: &[p("white", "N", UnitRule::Density, Slot::Value)],
        default: true,
        spectrum: Spectrum::Density,
        psd: "S(f) = 2 N²",
        drift_law: "white",
        drift_label: "white noise (random walk)",
        meaning: "white rate noise, slope -1/2",
        suggestion: "broadband sensor noise (ARW/VRW)",
    },
    TermSpec {
        kind: TermKind::Flicker,
        params: &[p("flicker", "B", UnitRule::Rate, Slot::Value)],
        default: true,
        spectrum: Spectrum::Density,
        psd: "S(f) = B²/(π f)",
        drift_law: "flicker",
        drift_label: "bias instability",
        meaning: "bias instability, a flat floor",
        suggestion: "1/f noise of the sensor and its electronics",
    },
    TermSpec {
        kind: TermKind::Rrw,
        params: &[p("rrw", "K", UnitRule::PerSecondDensity, Slot::Value)],
        default: true,
        spectrum: Spectrum::Density,
        psd: "S(f) = K²/(2π² f²)",
        drift_law: "rrw",
        drift_label: "bias random walk",
        meaning: "rate random walk, slope +1/2",
        suggestion: "the bias wanders (often temperature-driven)",
    },
    TermSpec {
        kind: TermKind::Ramp,
        params: &[p("ramp", "R", UnitRule::PerSecond, Slot::Value)],
        default: false,
        spectrum: Spectrum::NotStationary,
        psd: "none: a deterministic ramp R t is not stationary (AVAR R² τ²/2 from the time domain)",
        drift_law: "ramp",
        drift_label: "bias ramp (temperature)",
        meaning: "slow deterministic drift, slope +1 at the largest τ",
        suggestion: "typically a temperature change during the recording; biases settle only once the sensor \
                     (and any heater) is thermally stable",
    },
    TermSpec {
        kind: TermKind::Sinusoid,
        params: &[
            p("sinusoid_amplitude", "Ω0", UnitRule::Rate, Slot::Value),
            p("sinusoid_frequency", "f0", UnitRule::Hertz, Slot::Theta),
        ],
        default: false,
        spectrum: Spectrum::Line,
        psd: "a line of power Ω0²/2 at f0: S(f) = (Ω0²/2) δ(f − f0)",
        drift_law: "sinusoid",
        drift_label: "sinusoid",
        meaning: "periodic disturbance",
        suggestion: "vibration, fan, pump, heater PWM or thermal cycling",
    },
    TermSpec {
        kind: TermKind::GaussMarkov,
        params: &[
            p("gauss_markov_sigma", "σ", UnitRule::Rate, Slot::Value),
            p("gauss_markov_tau", "Tc", UnitRule::Seconds, Slot::Theta),
        ],
        default: false,
        spectrum: Spectrum::Density,
        psd: "S(f) = 4 σ² Tc / (1 + (2π f Tc)²)",
        drift_law: "gauss_markov",
        drift_label: "Gauss-Markov bias",
        meaning: "exponentially correlated noise",
        suggestion: "a thermal time constant or internal filtering",
    },
    TermSpec {
        kind: TermKind::Resonance,
        params: &[
            p("resonance_sigma", "σ", UnitRule::Rate, Slot::Value),
            p("resonance_frequency", "f0", UnitRule::Hertz, Slot::Theta),
            p("resonance_q", "Q", UnitRule::Dimensionless, Slot::Theta2),
        ],
        default: false,
        spectrum: Spectrum::Density,
        psd: "S(f) = (4 σ² ω0³/Q) / ((ω0² − ω²)² + (ω0 ω/Q)²), ω = 2π f, ω0 = 2π f0",
        drift_law: "resonance",
        drift_label: "resonance (narrowband noise)",
        meaning: "narrowband noise",
        suggestion: "a mechanical resonance of the sensor or its mount — not a periodic disturbance",
    },
    TermSpec {
        kind: TermKind::DecimatedWhite,
        params: &[
            p("decimated_white", "N", UnitRule::Density, Slot::Value),
            p("decimated_white_span", "W", UnitRule::Seconds, Slot::Theta),
            p(
                "decimated_white_interval",
                "τ0",
                UnitRule::Seconds,
                Slot::Theta2,
            ),
        ],
        default: false,
        spectrum: Spectrum::Density,
        psd: "S(f) = 2 N² τ0 Σ_m r_m cos(2π f m τ0), r_m the Bartlett kernel's autocorrelation at lag m τ0 (aliased, f ≤ 1/(2τ0))",
        drift_law: "white",
        drift_label: "white noise (random walk)",
        meaning: "white noise through the sensor's decimation filter, read as point samples",
        suggestion: "the sensor averages internally (a Bartlett / two-stage decimation filter) and its output is read, not averaged, at each sample",
    },
];

/// The registry row of `kind`.
pub fn spec(kind: TermKind) -> &'static TermSpec {
    let i = ALL_TERMS
        .iter()
        .position(|&k| k == kind)
        .expect("ALL_TERMS lists every kind");
    &REGISTRY[i]
}

/// The terms of the default model, in canonical order.
pub fn default_terms() -> Vec<TermKind> {
    REGISTRY
        .iter()
        .filter(|s| s.default)
        .map(|s| s.kind)
        .collect()
}

/// The term and parameter spec that own parameter `key`, if any.
pub fn param(key: &str) -> Option<(TermKind, &'static ParamSpec)> {
    REGISTRY
        .iter()
        .flat_map(|s| s.params.iter().map(move |p| (s.kind, p)))
        .find(|(_, p)| p.key == key)
}

/// Unit of parameter `key` for a rate in `rate_unit` (e.g. `white` in `rad/s` → `rad/s/√Hz`).
///
/// # Errors
/// `InvalidParameter` naming the keys when `key` is none of them.
pub fn param_unit(key: &str, rate_unit: &str) -> Result<String> {
    param(key)
        .map(|(_, p)| p.unit.unit(rate_unit))
        .ok_or_else(|| {
            crate::names::unknown(
                "key",
                REGISTRY.iter().flat_map(|s| s.params.iter().map(|p| p.key)),
                None,
                key,
            )
        })
}

impl TermKind {
    /// One-sided PSD `S(f)` (u²/Hz per unit coefficient) of the term at `f` Hz (module table):
    /// `theta` is Tc for Gauss–Markov and f0 for the resonance, `theta2` the resonance's Q, `tau0`
    /// the sample interval (s) for quantization; they are ignored otherwise. The sinusoid's
    /// density part is 0 (its power is a line, [`Self::line`]); the ramp has no PSD (NaN).
    pub fn psd(self, f: f64, theta: f64, theta2: f64, tau0: f64) -> f64 {
        match self {
            TermKind::Quantization => {
                if tau0.is_nan() || tau0 <= 0.0 {
                    return f64::NAN;
                }
                8.0 / tau0 * (PI * f * tau0).sin().powi(2)
            }
            TermKind::White => 2.0,
            TermKind::Flicker => 1.0 / (PI * f),
            TermKind::Rrw => 1.0 / (2.0 * PI * PI * f * f),
            TermKind::Ramp => f64::NAN,
            TermKind::Sinusoid => 0.0,
            TermKind::GaussMarkov => {
                if theta.is_nan() || theta <= 0.0 {
                    return 0.0;
                }
                4.0 * theta / (1.0 + (2.0 * PI * f * theta).powi(2))
            }
            TermKind::DecimatedWhite => {
                crate::model::decimated::decimated_white_psd(f, theta, theta2)
            }
            TermKind::Resonance => {
                let (f0, q) = (theta, theta2);
                if !(f0 > 0.0 && q > 0.5) {
                    return 0.0;
                }
                let (w0, w) = (2.0 * PI * f0, 2.0 * PI * f);
                4.0 * w0.powi(3) / q / ((w0 * w0 - w * w).powi(2) + (w0 * w / q).powi(2))
            }
        }
    }

    /// The spectral line of the term, `(frequency Hz, power per unit coefficient)`: `(f0, 1/2)`
    /// for the sinusoid (`theta` = f0), `None` for every other term.
    pub fn line(self, theta: f64) -> Option<(f64, f64)> {
        (self == TermKind::Sinusoid).then_some((theta, 0.5))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::terms::FLICKER_FLOOR;
    use crate::test_util::rel;

    /// 5-point Gauss–Legendre on [a, b].
    fn gl5(g: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        X.iter().zip(W).map(|(x, w)| w * g(c + h * x)).sum::<f64>() * h
    }

    /// `∫₀^U g(u) du`: a geometric mesh from 1e-7 up to π/8 (resolves structure near u = 0), then
    /// steps of π/8 (16 per period of sin⁴).
    fn integral_to(g: &impl Fn(f64) -> f64, u_max: f64) -> f64 {
        let step = PI / 8.0;
        let mut acc = gl5(g, 0.0, 1e-7);
        let mut a = 1e-7;
        while a < step {
            let b = (a * 1.05).min(step);
            acc += gl5(g, a, b);
            a = b;
        }
        let n = ((u_max - step) / step).round() as usize;
        for i in 0..n {
            acc += gl5(g, step * (1 + i) as f64, step * (2 + i) as f64);
        }
        acc
    }

    /// The exact transfer-function integral `σ²(τ) = 2∫₀^∞ S(f) sin⁴(πfτ)/(πfτ)² df` in
    /// `u = πfτ` (df = du/(πτ)) up to `u_max`, with the tail `∫_U^∞ S sin⁴/u²` evaluated with
    /// sin⁴ replaced by its mean 3/8 (S smooth there; the oscillating rest is O(S/U²)), by
    /// Gauss–Legendre in `v = 1/u` on (0, 1/U].
    fn avar_from_psd(s: impl Fn(f64) -> f64, tau: f64, u_max: f64) -> f64 {
        let g = |u: f64| s(u / (PI * tau)) * u.sin().powi(4) / (u * u);
        let head = integral_to(&g, u_max);
        let gv = |v: f64| s(1.0 / (v * PI * tau)) * 3.0 / 8.0;
        let tail: f64 = (0..200)
            .map(|i| {
                gl5(
                    &gv,
                    i as f64 / (200.0 * u_max),
                    (i + 1) as f64 / (200.0 * u_max),
                )
            })
            .sum();
        2.0 * (head + tail) / (PI * tau)
    }

    #[test]
    fn white_flicker_rrw_and_gauss_markov_psds_integrate_to_their_avar() {
        for tau in [0.01, 1.0, 37.0] {
            for kind in [TermKind::White, TermKind::Flicker, TermKind::Rrw] {
                let got = avar_from_psd(|f| kind.psd(f, 0.0, 0.0, f64::NAN), tau, 4000.0 * PI);
                let want = kind.shape(tau, 0.0, 0.0);
                assert!(rel(got, want) < 1e-6, "{kind:?} τ={tau}: {got} vs {want}");
            }
            for tc in [0.05 * tau, tau, 20.0 * tau] {
                let gm = TermKind::GaussMarkov;
                let got = avar_from_psd(|f| gm.psd(f, tc, 0.0, f64::NAN), tau, 4000.0 * PI);
                let want = gm.shape(tau, tc, 0.0);
                assert!(rel(got, want) < 1e-6, "GM τ={tau} Tc={tc}: {got} vs {want}");
            }
        }
        // The flicker floor is the closed form 2 ln 2/π (∫ sin⁴u/u³ du = ln 2).
        assert!(rel(TermKind::Flicker.shape(1.0, 0.0, 0.0), 2.0 * 2f64.ln() / PI) < 1e-15);
        assert_eq!(FLICKER_FLOOR, TermKind::Flicker.shape(5.0, 0.0, 0.0));
    }

    /// Independent of the AVAR: a unit-variance Gauss–Markov PSD integrates to 1 over f, and its
    /// low-frequency level is `2 N_eq²` with `N_eq = σ√(2Tc)` (the white level of the table).
    #[test]
    fn gauss_markov_psd_has_unit_variance_and_the_white_level_below_its_corner() {
        for tc in [1e-3, 0.7, 40.0] {
            let s = |f: f64| TermKind::GaussMarkov.psd(f, tc, 0.0, 0.0);
            // ∫₀^∞ S df in f = tan(φ)/(2πTc), φ ∈ [0, π/2).
            let g = |phi: f64| s(phi.tan() / (2.0 * PI * tc)) / (2.0 * PI * tc * phi.cos().powi(2));
            let var: f64 = (0..400)
                .map(|i| gl5(&g, i as f64 * PI / 800.0, (i + 1) as f64 * PI / 800.0))
                .sum();
            assert!(rel(var, 1.0) < 1e-12, "Tc={tc}: {var}");
            let n_eq2 = 2.0 * tc; // (σ√(2Tc))² with σ = 1
            assert!(rel(s(0.0), n_eq2 * TermKind::White.psd(1.0, 0.0, 0.0, 0.0)) < 1e-15);
        }
    }

    /// Quantization sampled at τ0: `S(f) = (8/τ0) sin²(πfτ0)` gives `3/τ²` at `τ = mτ0`. The
    /// integrand `(8/τ0) sin²(u/m) sin⁴(u)/u²` is periodic over `mπ` in `u` apart from `1/u²`, so
    /// the tail past `U = K mπ` is `⟨sin²(u/m) sin⁴u⟩ / U` up to O(mπ/U³) (the mean over one period
    /// is integrated numerically here too).
    #[test]
    fn quantization_psd_integrates_to_its_avar_at_multiples_of_the_sample_interval() {
        let tau0 = 0.01;
        for m in [1usize, 2, 5] {
            let tau = m as f64 * tau0;
            let period = m as f64 * PI;
            let u_max = period * (20_000.0 / period).ceil();
            let s = |f: f64| TermKind::Quantization.psd(f, 0.0, 0.0, tau0);
            let g = |u: f64| s(u / (PI * tau)) * u.sin().powi(4) / (u * u);
            let head = integral_to(&g, u_max);
            let p = |u: f64| (8.0 / tau0) * (u / m as f64).sin().powi(2) * u.sin().powi(4);
            let mean = (0..(64 * m))
                .map(|i| {
                    let h = period / (64 * m) as f64;
                    gl5(&p, i as f64 * h, (i + 1) as f64 * h)
                })
                .sum::<f64>()
                / period;
            let got = 2.0 * (head + mean / u_max) / (PI * tau);
            let want = TermKind::Quantization.shape(tau, 0.0, 0.0);
            assert!(rel(got, want) < 1e-6, "m={m}: {got} vs {want}");
        }
        assert!(TermKind::Quantization.psd(1.0, 0.0, 0.0, 0.0).is_nan());
    }

    /// A sinusoid of peak Ω0 has mean square Ω0²/2, all on its line: `2·(1/2)·sin⁴(πf0τ)/(πf0τ)²`
    /// is its AVAR; the ramp has no stationary PSD.
    #[test]
    fn sinusoid_is_a_line_and_the_ramp_has_no_psd() {
        let f0 = 2.5;
        // ⟨sin²(2πf0 t)⟩ over a period = 1/2 (trapezoid over one period is exact for it).
        let n = 1000;
        let ms: f64 = (0..n)
            .map(|i| (2.0 * PI * i as f64 / n as f64).sin().powi(2))
            .sum::<f64>()
            / n as f64;
        let (f, power) = TermKind::Sinusoid.line(f0).unwrap();
        assert_eq!(f, f0);
        assert!(rel(power, ms) < 1e-12);
        for tau in [0.05, 0.37101 / f0, 3.3] {
            let x = PI * f0 * tau;
            let from_line = 2.0 * power * x.sin().powi(4) / (x * x);
            assert!(rel(from_line, TermKind::Sinusoid.shape(tau, f0, 0.0)) < 1e-14);
        }
        assert_eq!(TermKind::Sinusoid.psd(f0, f0, 0.0, 0.01), 0.0);
        assert!(TermKind::Ramp.psd(1.0, 0.0, 0.0, 0.01).is_nan());
        for k in ALL_TERMS {
            assert_eq!(k.line(1.0).is_some(), k.spec().spectrum == Spectrum::Line);
            assert_eq!(
                k.psd(1.0, 1.0, 0.0, 0.01).is_nan(),
                k.spec().spectrum == Spectrum::NotStationary
            );
        }
    }

    #[test]
    fn rows_follow_the_canonical_order_and_keys_are_unique() {
        for (k, s) in ALL_TERMS.iter().zip(&REGISTRY) {
            assert_eq!(*k, s.kind);
            // decimated white's third parameter is its fixed sample interval, not fitted
            assert_eq!(s.params.len(), k.n_params() + usize::from(k.fixed_theta2()));
            assert_eq!(s.params[0].slot, Slot::Value);
            assert_eq!(
                s.params.len() == 2,
                s.params.last().unwrap().slot == Slot::Theta
            );
            assert!(s.params[0].key.starts_with(k.name()));
        }
        let keys: Vec<&str> = REGISTRY
            .iter()
            .flat_map(|s| s.params.iter().map(|p| p.key))
            .collect();
        let mut dedup = keys.clone();
        dedup.sort_unstable();
        dedup.dedup();
        assert_eq!(dedup.len(), keys.len());
        assert_eq!(
            default_terms(),
            [TermKind::White, TermKind::Flicker, TermKind::Rrw]
        );
    }

    /// The unit rules, written out for the three known rate units and an unknown one.
    #[test]
    fn parameter_units_follow_the_rate_unit() {
        let want = [
            ("quantization", ["rad", "m/s", "deg", "V·s", "u·s"]),
            (
                "white",
                ["rad/s/√Hz", "m/s^2/√Hz", "deg/s/√Hz", "V/√Hz", "u/√Hz"],
            ),
            ("flicker", ["rad/s", "m/s^2", "deg/s", "V", "u"]),
            (
                "rrw",
                [
                    "rad/s^2/√Hz",
                    "m/s^3/√Hz",
                    "deg/s^2/√Hz",
                    "V/s/√Hz",
                    "u/s/√Hz",
                ],
            ),
            ("ramp", ["rad/s^2", "m/s^3", "deg/s^2", "V/s", "u/s"]),
            ("sinusoid_amplitude", ["rad/s", "m/s^2", "deg/s", "V", "u"]),
            ("sinusoid_frequency", ["Hz"; 5]),
            ("gauss_markov_sigma", ["rad/s", "m/s^2", "deg/s", "V", "u"]),
            ("gauss_markov_tau", ["s"; 5]),
            ("resonance_sigma", ["rad/s", "m/s^2", "deg/s", "V", "u"]),
            ("resonance_frequency", ["Hz"; 5]),
            ("resonance_q", [""; 5]),
            (
                "decimated_white",
                ["rad/s/√Hz", "m/s^2/√Hz", "deg/s/√Hz", "V/√Hz", "u/√Hz"],
            ),
            ("decimated_white_span", ["s"; 5]),
            ("decimated_white_interval", ["s"; 5]),
        ];
        for (key, units) in want {
            for (rate, unit) in ["rad/s", "m/s^2", "deg/s", "V", ""].iter().zip(units) {
                assert_eq!(param_unit(key, rate).unwrap(), unit, "{key} in {rate:?}");
            }
        }
        let e = param_unit("pink", "rad/s").unwrap_err().to_string();
        assert!(
            e.starts_with("`key` must be 'quantization', 'white'"),
            "{e}"
        );
        assert!(
            e.ends_with("or 'decimated_white_interval', got \"pink\""),
            "{e}"
        );
    }
}
