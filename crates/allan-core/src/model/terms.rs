//! IEEE 952 noise terms and their exact Allan variance.
//!
//! $$\sigma^2(\tau) = \frac{3Q^2}{\tau^2} + \frac{N^2}{\tau} + \frac{2\ln 2}{\pi}B^2 + \frac{K^2\tau}{3}
//!   + \frac{R^2\tau^2}{2} + \Omega_0^2\frac{\sin^4(\pi f_0\tau)}{(\pi f_0\tau)^2}
//!   + \frac{2\sigma_{GM}^2 T_c}{\tau}\Big[1 - \frac{T_c}{2\tau}\big(3 - 4e^{-\tau/T_c} + e^{-2\tau/T_c}\big)\Big]$$
//!
//! (docs/theory.md §2.2–2.4; independent terms add). Every term is `c · φ(τ; θ)`: a non-negative
//! coefficient `c` (the square of the IEEE parameter: Q², N², B², K², R², Ω0², σ²) times a shape `φ`
//! that depends on at most two nonlinear parameters (sinusoid frequency f0 in Hz, Gauss–Markov
//! correlation time Tc in s; the resonance's centre f0 in Hz and quality factor Q, [`resonance_shape`]).
//! That is what makes the fit a non-negative linear least-squares problem with an outer search over
//! θ ([`crate::model::fit`]).
//!
//! Units (rate input in u/s, e.g. rad/s): Q in u (rad), N in u/√s, B in u/s, K in u/s/√s,
//! R in u/s², Ω0 in u/s, σ in u/s. The flicker term is the continuous-time 1/f floor
//! `S(f) = B²/(2πf)` without a low-frequency cut-off; the Gauss–Markov term is `dx/dt = −x/Tc + w`
//! with stationary standard deviation σ; the resonance is `x'' + (ω0/Q)x' + ω0²x = w` (ω0 = 2πf0)
//! with stationary standard deviation σ in u/s, Q dimensionless.

use std::f64::consts::{LN_2, PI};

use rustfft::num_complex::Complex64;

/// The kind of a noise term (without its parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TermKind {
    /// Quantization (white angle noise), parameter Q.
    Quantization,
    /// White rate noise (angle / velocity random walk), parameter N.
    White,
    /// Flicker rate noise (bias instability), parameter B.
    Flicker,
    /// Rate random walk, parameter K.
    Rrw,
    /// Deterministic rate ramp, parameter R.
    Ramp,
    /// Sinusoid of peak amplitude Ω0 at frequency f0.
    Sinusoid,
    /// First-order Gauss–Markov process of standard deviation σ and correlation time Tc.
    GaussMarkov,
    /// Second-order Gauss–Markov process (a damped oscillator driven by white noise) of standard
    /// deviation σ, centre frequency f0 and quality factor Q: narrowband noise.
    Resonance,
    /// White noise of low-frequency density N through a triangular (Bartlett) decimation filter
    /// of span W, read as point samples every τ₀ ([`crate::model::decimated`]).
    DecimatedWhite,
}

/// Every term kind, in canonical order.
pub const ALL_TERMS: [TermKind; 9] = [
    TermKind::Quantization,
    TermKind::White,
    TermKind::Flicker,
    TermKind::Rrw,
    TermKind::Ramp,
    TermKind::Sinusoid,
    TermKind::GaussMarkov,
    TermKind::Resonance,
    TermKind::DecimatedWhite,
];

/// Smallest quality factor of a resonance: below it the oscillator is (near) critically damped
/// and its spectrum has no peak (docs/theory.md §2.3; the search and the simulator keep Q ≥ this).
pub const RESONANCE_Q_MIN: f64 = 0.6;
/// Smallest quality factor the fit searches: below Q = 2 the resonance's AVAR is a broad hump
/// (peak-to-plateau PSD ratio under Q² = 4) that a Gauss–Markov term or band-limited white
/// describes with one parameter fewer; searched from 0.6, the diagnosis traded them (a hidden
/// Gauss–Markov term named a Q = 0.61 resonance; the ADIS16405 gyro x white floor taken as a
/// Q = 0.64 resonance at 36 Hz). docs/theory.md §2.3.
pub const RESONANCE_FIT_Q_MIN: f64 = 2.0;
/// Largest quality factor of a resonance the fit searches (a line is a sinusoid, not a Q of 10⁴).
pub const RESONANCE_Q_MAX: f64 = 200.0;

/// The AVAR floor of unit flicker noise, `2 ln 2 / π` (ADEV floor 0.66428 B).
pub const FLICKER_FLOOR: f64 = 2.0 * LN_2 / PI;

impl TermKind {
    /// Name as users type it: `quantization`, `white`, `flicker`, `rrw`, `ramp`, `sinusoid`,
    /// `gauss_markov`, `resonance`.
    pub fn name(self) -> &'static str {
        match self {
            TermKind::Quantization => "quantization",
            TermKind::White => "white",
            TermKind::Flicker => "flicker",
            TermKind::Rrw => "rrw",
            TermKind::Ramp => "ramp",
            TermKind::Sinusoid => "sinusoid",
            TermKind::GaussMarkov => "gauss_markov",
            TermKind::Resonance => "resonance",
            TermKind::DecimatedWhite => "decimated_white",
        }
    }

    /// Parse a user-facing name.
    ///
    /// # Errors
    /// `InvalidParameter` naming the allowed set.
    pub fn parse(name: &str) -> crate::Result<Self> {
        ALL_TERMS
            .into_iter()
            .find(|t| t.name() == name)
            .ok_or_else(|| crate::AllanError::InvalidParameter {
                name: "terms",
                message: format!(
                    "must name terms among {}, got {name:?}",
                    ALL_TERMS.map(|t| format!("'{}'", t.name())).join(", ")
                ),
            })
    }

    /// Every parameter's unit, symbol, PSD, drift law and meaning: [`crate::model::registry`].
    pub fn spec(self) -> &'static crate::model::registry::TermSpec {
        crate::model::registry::spec(self)
    }

    /// Whether the shape has a nonlinear parameter (f0, Tc, or f0 and Q).
    pub fn is_nonlinear(self) -> bool {
        self.n_theta() > 0
    }

    /// Number of nonlinear parameters: 0; 1 for the sinusoid (f0) and Gauss–Markov (Tc); 2 for
    /// the resonance (f0 in `theta`, Q in `theta2`).
    pub fn n_theta(self) -> usize {
        match self {
            TermKind::Sinusoid | TermKind::GaussMarkov | TermKind::DecimatedWhite => 1,
            TermKind::Resonance => 2,
            _ => 0,
        }
    }

    /// Symbol of nonlinear parameter `slot` (0: `theta`, 1: `theta2`): `f0`, `Tc` or `Q`
    /// (`θ` for a slot the term does not have).
    pub fn theta_symbol(self, slot: usize) -> &'static str {
        match (self, slot) {
            (TermKind::Sinusoid | TermKind::Resonance, 0) => "f0",
            (TermKind::GaussMarkov, 0) => "Tc",
            (TermKind::Resonance, 1) => "Q",
            (TermKind::DecimatedWhite, 0) => "W",
            (TermKind::DecimatedWhite, 1) => "τ0",
            _ => "θ",
        }
    }

    /// Whether `theta2` holds a fixed setting rather than a searched parameter: the sample
    /// interval τ₀ (s) of `decimated_white`, taken from the curve's sample rate by the fit.
    pub fn fixed_theta2(self) -> bool {
        self == TermKind::DecimatedWhite
    }

    /// Number of fitted parameters: the coefficient and the nonlinear parameters.
    pub fn n_params(self) -> usize {
        1 + self.n_theta()
    }

    /// Shape `φ(τ; θ, θ₂)`: AVAR of the term with unit coefficient, at `tau` seconds.
    /// `theta` is f0 (Hz) for the sinusoid and the resonance, Tc (s) for Gauss–Markov, the
    /// filter span W (s) for decimated white, ignored otherwise; `theta2` is the resonance's Q
    /// or decimated white's sample interval τ₀ (s), ignored otherwise.
    pub fn shape(self, tau: f64, theta: f64, theta2: f64) -> f64 {
        match self {
            TermKind::Quantization => 3.0 / (tau * tau),
            TermKind::White => 1.0 / tau,
            TermKind::Flicker => FLICKER_FLOOR,
            TermKind::Rrw => tau / 3.0,
            TermKind::Ramp => tau * tau / 2.0,
            TermKind::Sinusoid => sinusoid_shape(tau, theta),
            TermKind::GaussMarkov => gauss_markov_shape(tau, theta),
            TermKind::Resonance => resonance_shape(tau, theta, theta2),
            TermKind::DecimatedWhite => {
                crate::model::decimated::decimated_white_shape(tau, theta, theta2)
            }
        }
    }

    /// Local PSD exponent α of the term at τ (for the EDF of a model point, docs/theory.md §4.4):
    /// quantization +2, white 0, flicker −1, RRW and ramp −2; sinusoid, Gauss–Markov and
    /// resonance from the local log-log slope μ of their AVAR, `α = −μ − 1`, rounded and clamped
    /// to [−2, 0].
    pub fn local_alpha(self, tau: f64, theta: f64, theta2: f64) -> i32 {
        match self {
            TermKind::Quantization => 2,
            // decimated white: white beyond its first few τ (its deficit there is not a slope)
            TermKind::White | TermKind::DecimatedWhite => 0,
            TermKind::Flicker => -1,
            TermKind::Rrw | TermKind::Ramp => -2,
            TermKind::Sinusoid | TermKind::GaussMarkov | TermKind::Resonance => {
                let h = 1e-3;
                let (a, b) = (
                    self.shape(tau * (1.0 - h), theta, theta2),
                    self.shape(tau * (1.0 + h), theta, theta2),
                );
                if !(a > 0.0 && b > 0.0) {
                    return 0;
                }
                let mu = (b.ln() - a.ln()) / ((1.0 + h).ln() - (1.0 - h).ln());
                ((-mu - 1.0).round() as i32).clamp(-2, 0)
            }
        }
    }
}

impl std::str::FromStr for TermKind {
    type Err = crate::AllanError;

    fn from_str(s: &str) -> crate::Result<Self> {
        Self::parse(s)
    }
}

/// `sin⁴(π f0 τ)/(π f0 τ)²` (continuous, interval-averaged sinusoid, unit peak amplitude).
pub fn sinusoid_shape(tau: f64, f0: f64) -> f64 {
    let x = PI * f0 * tau;
    if x.abs() < 1e-8 {
        return x * x;
    }
    x.sin().powi(4) / (x * x)
}

/// `(2 Tc/τ)[1 − (Tc/2τ)(3 − 4e^{−τ/Tc} + e^{−2τ/Tc})]` (unit stationary variance).
///
/// For `x = τ/Tc < 10⁻³` the bracket is evaluated by its series `x²/3 − x³/4 + 7x⁴/60 − x⁵/24`,
/// avoiding the cancellation of the closed form.
pub fn gauss_markov_shape(tau: f64, tc: f64) -> f64 {
    if tc.is_nan() || tc <= 0.0 {
        return 0.0;
    }
    let x = tau / tc;
    let bracket = if x < 1e-3 {
        x * x / 3.0 - x.powi(3) / 4.0 + 7.0 * x.powi(4) / 60.0 - x.powi(5) / 24.0
    } else {
        1.0 - (-4.0 * (-x).exp_m1() + (-2.0 * x).exp_m1()) / (2.0 * x)
    };
    2.0 / x * bracket
}

/// The resonance's decay rate and damped angular frequency `(a, b)` (1/s, rad/s):
/// `a = ω0/(2Q)`, `b = ω0 √(1 − 1/(4Q²))`, `ω0 = 2π f0` (NaN `b` for Q ≤ 1/2).
pub fn resonance_rates(f0: f64, q: f64) -> (f64, f64) {
    let w0 = 2.0 * PI * f0;
    (w0 / (2.0 * q), w0 * (1.0 - 1.0 / (4.0 * q * q)).sqrt())
}

/// AVAR of a unit-variance resonance (docs/theory.md §2.3): with the autocovariance
/// `R(u) = e^{−a|u|}(cos bu + (a/b) sin b|u|) = Re[C e^{−su}]`, `C = 1 − i a/b`, `s = a − ib`
/// (u ≥ 0), the variance of the integral over `t` is `V(t) = 2∫₀^t (t−u)R(u)du
/// = 2 Re[C (st − 1 + e^{−st})/s²]`, and
///
/// $$\sigma^2(\tau) = \frac{4V(\tau) - V(2\tau)}{2\tau^2}
///   = \frac{\mathrm{Re}\big[C\,h(s\tau)/s^2\big]}{\tau^2},\qquad h(z) = 2z - 3 + 4e^{-z} - e^{-2z}.$$
///
/// `h(z) = Σ_{k≥3} (−1)^k (4 − 2^k) z^k/k!`; its `z³` term contributes `(2/3)τ Re[Cs] = 0`
/// exactly, so for `|z| = ω0τ < 1` the series from `k = 4` is summed (the closed form would
/// lose `(ω0τ)^{-3}` to cancellation; small τ gives `σ²(τ) → ω0²τ²/2`, the AVAR of a smooth
/// process of derivative variance `ω0²`). 0 for f0 ≤ 0 or Q ≤ 1/2 (no oscillation; the range
/// the fit and the simulator use is `[RESONANCE_Q_MIN, RESONANCE_Q_MAX]`).
pub fn resonance_shape(tau: f64, f0: f64, q: f64) -> f64 {
    if !(f0 > 0.0 && q > 0.5 && f0.is_finite() && q.is_finite() && tau > 0.0) {
        return 0.0;
    }
    let (a, b) = resonance_rates(f0, q);
    let s = Complex64::new(a, -b);
    let c = Complex64::new(1.0, -a / b);
    let z = s * tau;
    let h = if z.norm() < 1.0 {
        // Σ_{k≥4} (−1)^k (4 − 2^k) z^k / k!, to |z|^k/k! < 1e-19.
        let mut term = z * z * z / 6.0; // z^k/k! at k = 3
        let mut acc = Complex64::new(0.0, 0.0);
        let mut two_k = 8.0;
        for k in 4..24 {
            term = term * z / k as f64;
            two_k *= 2.0;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            acc += term * (sign * (4.0 - two_k));
        }
        acc
    } else {
        2.0 * z - 3.0 + 4.0 * (-z).exp() - (-2.0 * z).exp()
    };
    ((c * h / (s * s)).re / (tau * tau)).max(0.0)
}

/// A term with its parameters (IEEE units; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// Which term.
    pub kind: TermKind,
    /// Q, N, B, K, R, Ω0 (peak) or σ.
    pub value: f64,
    /// f0 (Hz) for the sinusoid and the resonance, Tc (s) for Gauss–Markov, 0 otherwise.
    pub theta: f64,
    /// The resonance's quality factor Q, 0 otherwise.
    pub theta2: f64,
}

impl Term {
    /// A term without a second nonlinear parameter (`theta2 = 0`).
    pub fn new(kind: TermKind, value: f64, theta: f64) -> Self {
        Self {
            kind,
            value,
            theta,
            theta2: 0.0,
        }
    }

    /// Allan variance of this term at `tau` seconds.
    pub fn avar(&self, tau: f64) -> f64 {
        self.value * self.value * self.kind.shape(tau, self.theta, self.theta2)
    }
}

/// Allan variance of the sum of independent `terms` at `tau` seconds (docs/theory.md §2.4).
pub fn total_avar(terms: &[Term], tau: f64) -> f64 {
    terms.iter().map(|t| t.avar(tau)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::rel;

    /// `4 ∫ S(f) sin⁴(πfτ)/(πfτ)² df` (docs/theory.md §2.1) by Simpson's rule in `u = πfτ`, up to
    /// `u_max`, plus the tail with sin⁴ replaced by its mean 3/8 (valid when S is smooth there).
    fn psd_avar(s: impl Fn(f64) -> f64, tau: f64, u_max: f64, tail: bool) -> f64 {
        let n = (u_max * 400.0) as usize * 2;
        let h = u_max / n as f64;
        let g = |u: f64| {
            let u = u.max(1e-9);
            s(u / (PI * tau)) * u.sin().powi(4) / (u * u)
        };
        let mut acc = g(0.0) + g(u_max);
        for i in 1..n {
            acc += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        let mut integral = acc * h / 3.0;
        if tail {
            // ∫_{u_max}^{∞} S(u/(πτ)) (3/8)/u² du by Simpson in v = 1/u on (0, 1/u_max].
            let m = 2000;
            let vh = (1.0 / u_max) / m as f64;
            let gv = |v: f64| {
                if v == 0.0 {
                    0.0
                } else {
                    s(1.0 / (v * PI * tau)) * 3.0 / 8.0
                }
            };
            let mut t = gv(0.0) + gv(1.0 / u_max);
            for i in 1..m {
                t += gv(i as f64 * vh) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            integral += t * vh / 3.0;
        }
        4.0 * integral / (PI * tau)
    }

    #[test]
    fn white_rrw_gm_flicker_match_their_psd_integrals() {
        let (n, k, b) = (1.7e-4, 2e-5, 4e-5);
        for tau in [0.01, 1.0, 37.0] {
            let white = psd_avar(|_| n * n, tau, 2000.0, true);
            assert!(
                rel(white, n * n * TermKind::White.shape(tau, 0.0, 0.0)) < 1e-5,
                "white tau={tau}"
            );
            let kk = k / (2.0 * PI);
            let rrw = psd_avar(|f| kk * kk / (f * f), tau, 200.0, false);
            assert!(
                rel(rrw, k * k * TermKind::Rrw.shape(tau, 0.0, 0.0)) < 1e-5,
                "rrw tau={tau}"
            );
            for tc in [0.05 * tau, tau, 20.0 * tau] {
                let (sigma, qc) = (3e-3, (2.0f64).sqrt() * 3e-3 / tc.sqrt());
                let gm = psd_avar(
                    |f| (qc * tc).powi(2) / (1.0 + (2.0 * PI * f * tc).powi(2)),
                    tau,
                    2000.0,
                    true,
                );
                let want = sigma * sigma * TermKind::GaussMarkov.shape(tau, tc, 0.0);
                assert!(rel(gm, want) < 1e-4, "gm tau={tau} tc={tc}: {gm} vs {want}");
            }
            // Flicker with a cut-off far above 1/τ: within 0.1 % of the floor (docs/theory.md §2.3).
            let f0 = 3000.0 / tau;
            let u0 = PI * f0 * tau;
            let fl = psd_avar(
                |f| if f <= f0 { b * b / (2.0 * PI * f) } else { 0.0 },
                tau,
                u0,
                false,
            );
            assert!(
                rel(fl, b * b * FLICKER_FLOOR) < 1e-3,
                "flicker tau={tau}: {fl}"
            );
        }
    }

    /// Quantization: S(f) = (4Q²/τ0) sin²(πfτ0) gives 3Q²/τ² at τ = mτ0 (docs/theory.md §2.3). The
    /// integrand decays only as 1/u², so integrate far (u ≤ 20000) with no tail (error ~1e-4).
    #[test]
    fn quantization_matches_its_psd_integral() {
        let (q, tau0) = (2e-3, 0.01);
        for m in [1usize, 2, 5] {
            let tau = m as f64 * tau0;
            let s = |f: f64| 4.0 * q * q / tau0 * (PI * f * tau0).sin().powi(2);
            let got = psd_avar(s, tau, 20_000.0, false);
            let want = q * q * TermKind::Quantization.shape(tau, 0.0, 0.0);
            assert!(rel(got, want) < 1e-3, "m={m}: {got} vs {want}");
        }
    }

    #[test]
    fn read_off_points_and_peaks_from_theory_table() {
        // ADEV(√3) = Q, ADEV(1) = N, ADEV(3) = K, ADEV(√2) = R (docs/theory.md §2.2).
        assert!(rel(TermKind::Quantization.shape(3f64.sqrt(), 0.0, 0.0), 1.0) < 1e-12);
        assert!(rel(TermKind::Rrw.shape(3.0, 0.0, 0.0), 1.0) < 1e-12);
        assert!(rel(TermKind::Ramp.shape(2f64.sqrt(), 0.0, 0.0), 1.0) < 1e-12);
        assert!(rel(FLICKER_FLOOR.sqrt(), 0.66428) < 1e-5);
        // Sinusoid: peak ADEV 0.72461 Ω0 at τ = 0.37101/f0; zeros at τ = k/f0.
        let f0 = 2.5;
        let peak = (1..100_000)
            .map(|i| sinusoid_shape(i as f64 * 1e-5, f0))
            .fold(0.0, f64::max);
        assert!(rel(peak.sqrt(), 0.72461) < 1e-4);
        assert!(rel(sinusoid_shape(0.37101 / f0, f0).sqrt(), 0.72461) < 1e-4);
        assert!(sinusoid_shape(2.0 / f0, f0) < 1e-28);
        // Gauss–Markov: peak ADEV 0.61736 σ at τ = 1.8926 Tc; limits 2σ²Tc/τ and 2σ²τ/(3Tc).
        let tc = 7.0;
        assert!(rel(gauss_markov_shape(1.8926 * tc, tc).sqrt(), 0.61736) < 1e-4);
        assert!(rel(gauss_markov_shape(1e4 * tc, tc), 2.0 * tc / (1e4 * tc)) < 2e-4);
        for x in [1e-6, 5e-4, 1.1e-3, 1e-2] {
            assert!(
                rel(
                    gauss_markov_shape(x * tc, tc),
                    2.0 * x / 3.0 * (1.0 - 0.75 * x)
                ) < 1e-4,
                "x={x}"
            );
        }
    }

    /// The resonance's one-sided PSD written out (docs/theory.md §2.3), independent of the
    /// registry's code: `S(f) = (4ω0³/Q)/((ω0² − ω²)² + (ω0ω/Q)²)` for unit variance.
    fn resonance_psd(f: f64, f0: f64, q: f64) -> f64 {
        let (w0, w) = (2.0 * PI * f0, 2.0 * PI * f);
        4.0 * w0.powi(3) / q / ((w0 * w0 - w * w).powi(2) + (w0 * w / q).powi(2))
    }

    /// `∫₀^F g(f) df` by 4-point Gauss–Legendre panels no wider than `dmax`, a quarter of the
    /// half-width `γ = f0/(2Q)` near the peak and an eighth of the distance to it elsewhere, up
    /// to `F` (the integrands here decay as f⁻⁴ or faster past F).
    fn peak_integral(g: impl Fn(f64) -> f64, f0: f64, q: f64, dmax: f64, f_end: f64) -> f64 {
        const X: [f64; 4] = [
            -0.861_136_311_594_053,
            -0.339_981_043_584_856,
            0.339_981_043_584_856,
            0.861_136_311_594_053,
        ];
        const W: [f64; 4] = [
            0.347_854_845_137_454,
            0.652_145_154_862_546,
            0.652_145_154_862_546,
            0.347_854_845_137_454,
        ];
        let gamma = f0 / (2.0 * q);
        let (mut f, mut acc) = (0.0, 0.0);
        while f < f_end {
            let width = dmax.min((gamma / 4.0).max((f - f0).abs() / 8.0));
            let (c, h) = (f + 0.5 * width, 0.5 * width);
            acc += X.iter().zip(W).map(|(x, w)| w * g(c + h * x)).sum::<f64>() * h;
            f += width;
        }
        acc
    }

    /// Unit variance: `∫₀^∞ S df = 1` (the PSD against its own integral).
    #[test]
    fn resonance_psd_integrates_to_unit_variance() {
        for (f0, q) in [(20.0, 12.0), (0.3, 0.6), (5.0, 200.0), (17.0, 9.0)] {
            let var = peak_integral(|f| resonance_psd(f, f0, q), f0, q, f0, 2000.0 * f0);
            // The tail past F = 2000 f0: ∫ 4ω0³/(Qω⁴) df = 4/(3Q(2π)·2000³·…) — below 1e-10.
            assert!(rel(var, 1.0) < 1e-8, "f0={f0} Q={q}: {var}");
            // The registry's PSD is the same function.
            for f in [0.0, 0.5 * f0, f0, 3.0 * f0] {
                let reg = TermKind::Resonance.psd(f, f0, q, f64::NAN);
                assert!(rel(reg, resonance_psd(f, f0, q)) < 1e-14);
            }
        }
    }

    /// The closed-form AVAR against `2∫₀^∞ S(f) sin⁴(πfτ)/(πfτ)² df` by direct quadrature, over
    /// τ from far below 1/f0 (series branch) to far above it, Q from 0.6 to 200.
    #[test]
    fn resonance_avar_matches_its_psd_integral() {
        for (f0, q) in [(20.0, 12.0), (0.3, 0.6), (5.0, 200.0), (17.0, 1.5)] {
            for tau in [
                1e-3 / f0,
                0.05 / f0,
                0.2 / f0,
                0.37 / f0,
                1.0 / f0,
                3.3 / f0,
                40.0 / f0,
            ] {
                let g = |f: f64| {
                    let u = PI * f * tau;
                    let t = if u < 1e-6 {
                        u * u
                    } else {
                        u.sin().powi(4) / (u * u)
                    };
                    2.0 * resonance_psd(f, f0, q) * t
                };
                let f_end = (200.0 * f0).max(400.0 / tau);
                let num = peak_integral(g, f0, q, 1.0 / (8.0 * tau), f_end);
                let want = resonance_shape(tau, f0, q);
                assert!(
                    rel(num, want) < 1e-6,
                    "f0={f0} Q={q} τ={tau}: quadrature {num} vs closed form {want}"
                );
            }
        }
    }

    /// Limits: `ω0²τ²/2` for τ ≪ 1/f0 (a smooth process), `S(0)/(2τ) = 2/(Qω0τ)` for τ ≫ Q/f0
    /// (white at its low-frequency level); the series and the closed form meet at `ω0τ = 1`;
    /// no oscillation (Q ≤ 1/2) or f0 ≤ 0 give 0.
    #[test]
    fn resonance_shape_limits_and_branch_switch() {
        let (f0, q) = (20.0, 12.0);
        let w0 = 2.0 * PI * f0;
        let small = 1e-5 / w0;
        assert!(rel(resonance_shape(small, f0, q), 0.5 * (w0 * small).powi(2)) < 1e-4);
        let large = 1e5 * q / w0;
        assert!(rel(resonance_shape(large, f0, q), 2.0 / (q * w0 * large)) < 1e-4);
        let (a, b) = (
            resonance_shape(0.999_999_9 / w0, f0, q),
            resonance_shape(1.000_000_1 / w0, f0, q),
        );
        assert!(rel(a, b) < 1e-6, "{a} vs {b}");
        assert_eq!(resonance_shape(1.0, f0, 0.5), 0.0);
        assert_eq!(resonance_shape(1.0, 0.0, q), 0.0);
        assert_eq!(TermKind::Resonance.n_params(), 3);
    }

    #[test]
    fn gm_series_and_closed_form_agree_at_the_switch() {
        let (a, b) = (
            gauss_markov_shape(0.999_999e-3, 1.0),
            gauss_markov_shape(1.000_001e-3, 1.0),
        );
        assert!(rel(a, b) < 1e-5);
    }

    #[test]
    fn parse_names() {
        assert_eq!(TermKind::parse("rrw").unwrap(), TermKind::Rrw);
        let e = TermKind::parse("pink").unwrap_err().to_string();
        assert!(
            e.contains("'gauss_markov'") && e.contains("\"pink\""),
            "{e}"
        );
    }
}
