//! Growth laws of dead-reckoning errors: the variance of one calibrated k-fold integral `e_k(t)`
//! (see [`crate::drift`]) per noise term, vectorised over `t` (slice in, `Vec` out).
//!
//! Closed forms (docs/theory.md §6; `[der]` = derived here, each checked by the tests against
//! [`crate::drift::reference`] — direct numerical integration of the kernel against the
//! autocovariance — and, for the Gauss–Markov law, against Monte Carlo):
//!
//! | term | law (variance; ramp and constant are signed errors) | source |
//! |---|---|---|
//! | white `N` | `N² t^(2k−1) / ((2k−1) ((k−1)!)²)` in window, `+ (t^k/k!)² N²/T_c` calibration | §6.1, §6.2 |
//! | RRW `K` | `K² t^(2k+1) / ((2k+1) (k!)²) + (t^k/k!)² K² T_c/3` | §6.1 `I_k`, backward walk `[der]` |
//! | ramp `R` | `R t^(k+1)/(k+1)! + (t^k/k!) R T_c/2` | §6.2 |
//! | constant `b` | `b t^k/k!` | §6.2 |
//! | Gauss–Markov `(σ, T)` | `σ² [F_k(t) + c_k² F_1(T_c) − 2 c_k T (1 − e^{−T_c/T}) t^k φ_k(−t/T)]` | §6.2 GM rows `[der]` |
//! | flicker `B` | `(B²/π) t^(2k) [−J_ww + 2 c̃ J_wc(ρ) − c̃² ρ² (ln ρ − 3/2)]`, `ρ = T_c/t`, `c̃ = 1/(k! ρ)` | §6.4 `[der]` |
//! | sinusoid `(A, f0)` | `(A²/2) |t^k φ_k(iωt) − (t^k/k!) φ_1(−iωT_c)|²`, `ω = 2π f0`, random phase | `[der]` |
//! | resonance `(σ, f0, Q)` | `σ² Re[C (G_k(t) + c_k² G_1(T_c) − 2 c_k T_c φ_1(−sT_c) t^k φ_k(−st))]`, `G_k` = `F_k` at `1/T = s = a − ib`, `C = 1 − ia/b` | §6.4 `[der]` |
//! | quantization `Q` | `Q² [δ_k1 + (t^(k−1)/(k−1)! + c_k)² + c_k²]` (leading order in 1/fs) | `[der]` |
//!
//! with `φ_k(z) = Σ_j z^j/(j+k)! = (e^z − Σ_{j<k} z^j/j!)/z^k` and
//! `F_k(t) = 2 t^(2k)/(k−1)! Σ_m (−t/T)^m / ((k+m)! (2k+m))` the uncalibrated GM variance
//! (unit σ; series for `t < T`, its closed form above).
//!
//! **Flicker (bias instability).** `S(f) = B²/(2π|f|)` (two-sided) has the generalised
//! autocovariance `R(u) = −(B²/π) ln|u| + C`; the constant drops out of a kernel with zero
//! integral, so the calibrated variance is `−(B²/π) ∬ h(s) h(s') ln|s − s'| ds ds'` exactly `[der]`.
//! In units of `t` the kernel is `p(x) = (1−x)^(k−1)/(k−1)!` on `[0, 1]` and `−c̃` on `[−ρ, 0]`:
//! `J_ww = ∬ p p ln|x−y|` (−3/2, −7/16, −1/18 for k = 1, 2, 3, from
//! `∬ u^a v^b ln|u−v| = −Σ_{(a,b),(b,a)} [1/((b+1) n²) + H_{b+1}/((b+1) n)]`, `n = a+b+2`),
//! `J_cc = ρ² (ln ρ − 3/2)` and the cross term `J_wc(ρ) = ∫_0^1 p(x) [(x+ρ) ln(x+ρ) − x ln x − ρ] dx`
//! (16-point Gauss–Legendre for ρ ≥ 1, exact there; the exact antiderivative for ρ < 1, where the
//! cross term loses ~ε/ρ to cancellation: 1e-8 relative at t = 1e7 s, T_c = 0.5 s, the far end of
//! the [`crate::drift::predict::TIME_GRID`]). At `T_c = t`, k = 1 this is
//! `4 ln 2 B² t²/π = 2 t² AVAR_flicker`, the model-free `√2 t ADEV(t)` of §6.4. It replaces the
//! surrogate sum of log-spaced Gauss–Markov processes (4 per decade, `σ_i² = B² ln(r)/π`,
//! docs/theory.md §8.1), which [`crate::drift::reference::flicker_gm_sum`] keeps as the test yardstick.
//! Uncalibrated, bias instability is treated as a random constant of size `B`: `(B t^k/k!)²`.

use std::sync::OnceLock;

use rustfft::num_complex::Complex64;

use crate::error::{AllanError, Result};

/// Which integral of the sensor error: velocity from an accelerometer is `One`, position `Two`;
/// a gyro's tilt is `One`, its velocity (times g) `Two`, its position `Three`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Order {
    /// Single integral.
    One = 1,
    /// Double integral.
    Two = 2,
    /// Triple integral.
    Three = 3,
}

impl Order {
    /// `k` as a number.
    pub fn k(self) -> usize {
        self as usize
    }

    /// The order of `k` (1, 2 or 3).
    ///
    /// # Errors
    /// `InvalidParameter` for any other `k`.
    pub fn new(k: usize) -> Result<Self> {
        match k {
            1 => Ok(Self::One),
            2 => Ok(Self::Two),
            3 => Ok(Self::Three),
            _ => Err(AllanError::InvalidParameter {
                name: "k",
                message: format!("must be 1, 2 or 3 (the integral order), got {k}"),
            }),
        }
    }
}

const N_FACT: usize = 48;

const fn factorials() -> [f64; N_FACT] {
    let mut f = [1.0; N_FACT];
    let mut i = 1;
    while i < N_FACT {
        f[i] = f[i - 1] * i as f64;
        i += 1;
    }
    f
}

const FACT: [f64; N_FACT] = factorials();

/// `n!` as f64 (n < 48).
pub(crate) fn fact(n: usize) -> f64 {
    FACT[n]
}

/// Terms of the power series of [`phi`] and of the Gauss–Markov `F_k` (used for |z| < 1).
const SERIES_TERMS: usize = 30;

fn pw(t: f64, n: usize) -> f64 {
    t.powi(n as i32)
}

/// `c_k = t^k/(k! T_c)`, the weight of the bias estimate (0 uncalibrated).
pub(crate) fn calibration_weight(k: usize, t: f64, tc: Option<f64>) -> f64 {
    tc.map_or(0.0, |tc| pw(t, k) / (fact(k) * tc))
}

/// `φ_k(x) = Σ_j x^j/(j+k)!` for real `x`: the series for |x| < 1, `(e^x − Σ_{j<k} x^j/j!)/x^k` above.
pub fn phi_real(k: usize, x: f64) -> f64 {
    if x.abs() < 1.0 {
        let (mut acc, mut term) = (0.0, 1.0 / fact(k));
        for j in 0..SERIES_TERMS {
            acc += term;
            term *= x / (j + k + 1) as f64;
        }
        acc
    } else {
        let head: f64 = (0..k).map(|j| pw(x, j) / fact(j)).sum();
        (x.exp() - head) / pw(x, k)
    }
}

/// `φ_k(z)` for complex `z` (same split at |z| = 1).
pub fn phi(k: usize, z: Complex64) -> Complex64 {
    if z.norm() < 1.0 {
        let mut acc = Complex64::new(0.0, 0.0);
        let mut term = Complex64::new(1.0 / fact(k), 0.0);
        for j in 0..SERIES_TERMS {
            acc += term;
            term = term * z / (j + k + 1) as f64;
        }
        acc
    } else {
        let mut head = Complex64::new(0.0, 0.0);
        let mut zj = Complex64::new(1.0, 0.0);
        for j in 0..k {
            head += zj / fact(j);
            zj *= z;
        }
        (z.exp() - head) / zj
    }
}

/// In-window part of white noise `N`: `N² t^(2k−1)/((2k−1)((k−1)!)²)` (docs/theory.md §6.1;
/// the seed paper's eq. 7 for k = 1, eq. 8 for k = 2).
pub fn white(k: Order, t: &[f64], n: f64) -> Vec<f64> {
    t.iter().map(|&t| white_at(k.k(), t, n)).collect()
}

pub(crate) fn white_at(k: usize, t: f64, n: f64) -> f64 {
    n * n * pw(t, 2 * k - 1) / ((2 * k - 1) as f64 * fact(k - 1) * fact(k - 1))
}

/// Bias-estimate error of white noise: a random constant of std `N/√T_c` integrated k times,
/// `(N t^k/k!)²/T_c`.
pub fn calibration_white(k: Order, t: &[f64], n: f64, tc: f64) -> Vec<f64> {
    t.iter()
        .map(|&t| calibration_white_at(k.k(), t, n, tc))
        .collect()
}

pub(crate) fn calibration_white_at(k: usize, t: f64, n: f64, tc: f64) -> f64 {
    (n * pw(t, k) / fact(k)).powi(2) / tc
}

/// Rate random walk `K`: the forward `I_k` of docs/theory.md §6.1,
/// `K² t^(2k+1)/((2k+1)(k!)²)`, plus the backward calibration walk `(t^k/k!)² K² T_c/3`.
pub fn rrw(k: Order, t: &[f64], kk: f64, tc: Option<f64>) -> Vec<f64> {
    t.iter().map(|&t| rrw_at(k.k(), t, kk, tc)).collect()
}

pub(crate) fn rrw_at(k: usize, t: f64, kk: f64, tc: Option<f64>) -> f64 {
    let fwd = kk * kk * pw(t, 2 * k + 1) / ((2 * k + 1) as f64 * fact(k) * fact(k));
    fwd + tc.map_or(0.0, |tc| kk * kk * (pw(t, k) / fact(k)).powi(2) * tc / 3.0)
}

/// Signed error of a rate ramp `R` (the same in every window): `R t^(k+1)/(k+1)!`, plus
/// `(t^k/k!) R T_c/2` calibrated (the calibration mean lags the ramp by `T_c/2`).
pub fn ramp(k: Order, t: &[f64], r: f64, tc: Option<f64>) -> Vec<f64> {
    t.iter().map(|&t| ramp_at(k.k(), t, r, tc)).collect()
}

pub(crate) fn ramp_at(k: usize, t: f64, r: f64, tc: Option<f64>) -> f64 {
    let fwd = r * pw(t, k + 1) / fact(k + 1);
    fwd + tc.map_or(0.0, |tc| r * (pw(t, k) / fact(k)) * tc / 2.0)
}

/// Signed error of a constant bias `b` integrated k times: `b t^k/k!`.
pub fn constant(k: Order, t: &[f64], b: f64) -> Vec<f64> {
    t.iter().map(|&t| constant_at(k.k(), t, b)).collect()
}

pub(crate) fn constant_at(k: usize, t: f64, b: f64) -> f64 {
    b * pw(t, k) / fact(k)
}

/// `F_k(t)/σ²`: variance of the uncalibrated k-fold integral of a unit-variance stationary GM of
/// correlation time `tau`. Series in `x = t/τ` below 1, closed form above (docs/theory.md §6.2).
pub(crate) fn gm_f(k: usize, t: f64, tau: f64) -> f64 {
    let x = t / tau;
    if x < 1.0 {
        let mut acc = 0.0;
        let mut xm = 1.0;
        for m in 0..SERIES_TERMS {
            acc += xm / (fact(k + m) * (2 * k + m) as f64);
            xm *= -x;
        }
        return 2.0 * pw(t, 2 * k) / fact(k - 1) * acc;
    }
    let e = (-x).exp();
    let tt = tau;
    match k {
        1 => 2.0 * tt * (t - tt * (1.0 - e)),
        2 => {
            2.0 * tt.powi(4) * (1.0 - e) - 2.0 * tt.powi(3) * t * e - tt * tt * t * t
                + 2.0 * tt * t.powi(3) / 3.0
        }
        _ => {
            -2.0 * tt.powi(6) * (1.0 - e)
                + 2.0 * tt.powi(5) * t * e
                + tt.powi(4) * t * t * e
                + tt.powi(3) * t.powi(3) / 3.0
                - tt * tt * t.powi(4) / 4.0
                + tt * t.powi(5) / 10.0
        }
    }
}

/// A Gauss–Markov process (std `sigma`, correlation time `tau`) prepared for one calibration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GaussMarkov {
    k: usize,
    tau: f64,
    /// `(T_c, F_1(T_c), T (1 − e^{−T_c/T}))` when calibrated.
    cal: Option<(f64, f64, f64)>,
}

impl GaussMarkov {
    pub(crate) fn new(k: usize, tau: f64, tc: Option<f64>) -> Self {
        let cal = tc.map(|tc| (tc, gm_f(1, tc, tau), tau * -(-tc / tau).exp_m1()));
        Self { k, tau, cal }
    }

    /// Variance of `e_k(t)` for unit σ.
    pub(crate) fn at(&self, t: f64) -> f64 {
        let f = gm_f(self.k, t, self.tau);
        match self.cal {
            None => f,
            Some((tc, d, cross)) => {
                let ck = pw(t, self.k) / (fact(self.k) * tc);
                let g = pw(t, self.k) * phi_real(self.k, -t / self.tau);
                (f + ck * ck * d - 2.0 * ck * cross * g).max(0.0)
            }
        }
    }
}

/// Variance of `e_k(t)` for a first-order Gauss–Markov error of std `sigma` and correlation
/// time `tau`: `σ² [F_k(t) + c_k² F_1(T_c) − 2 c_k T (1 − e^{−T_c/T}) t^k φ_k(−t/T)]`
/// (uncalibrated: `σ² F_k(t)`, the GM rows of docs/theory.md §6.2 for k = 1, 2).
pub fn gauss_markov(k: Order, t: &[f64], sigma: f64, tau: f64, tc: Option<f64>) -> Vec<f64> {
    let gm = GaussMarkov::new(k.k(), tau, tc);
    t.iter().map(|&t| sigma * sigma * gm.at(t)).collect()
}

/// [`gm_f`] continued to a complex rate `s = 1/τ`: `∬_{[0,t]²} p(u) p(v) e^{−s|u−v|} du dv` with
/// `p(u) = (t−u)^(k−1)/(k−1)!`. Entire in `s`; the same series (`|st| < 1`) and closed forms
/// (`τ = 1/s`) as the real function, which they continue (identity theorem).
pub(crate) fn gm_f_complex(k: usize, t: f64, s: Complex64) -> Complex64 {
    let x = s * t;
    if x.norm() < 1.0 {
        let mut acc = Complex64::new(0.0, 0.0);
        let mut xm = Complex64::new(1.0, 0.0);
        for m in 0..SERIES_TERMS {
            acc += xm / (fact(k + m) * (2 * k + m) as f64);
            xm *= -x;
        }
        return acc * (2.0 * pw(t, 2 * k) / fact(k - 1));
    }
    let e = (-x).exp();
    let one = Complex64::new(1.0, 0.0);
    let tt = one / s;
    let p = |n: i32| tt.powi(n);
    match k {
        1 => 2.0 * tt * (t - tt * (one - e)),
        2 => {
            2.0 * p(4) * (one - e) - 2.0 * p(3) * t * e - p(2) * (t * t)
                + 2.0 * tt * (t.powi(3) / 3.0)
        }
        _ => {
            -2.0 * p(6) * (one - e)
                + 2.0 * p(5) * t * e
                + p(4) * (t * t) * e
                + p(3) * (t.powi(3) / 3.0)
                - p(2) * (t.powi(4) / 4.0)
                + tt * (t.powi(5) / 10.0)
        }
    }
}

/// A resonance (second-order Gauss–Markov process, centre `f0` Hz, quality factor `Q`) prepared
/// for one calibration: [`Resonance::at`] is the variance of `e_k(t)` for unit σ, see
/// [`resonance`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Resonance {
    k: usize,
    /// `s = a − ib`, the complex rate of the autocovariance `Re[C e^{−s|u|}]`.
    s: Complex64,
    /// `C = 1 − i a/b`.
    c: Complex64,
    /// `(T_c, G_1(T_c; s), T_c φ_1(−s T_c))` when calibrated.
    cal: Option<(f64, Complex64, Complex64)>,
}

impl Resonance {
    pub(crate) fn new(k: usize, f0: f64, q: f64, tc: Option<f64>) -> Self {
        let (a, b) = crate::model::terms::resonance_rates(f0, q);
        let s = Complex64::new(a, -b);
        let c = Complex64::new(1.0, -a / b);
        let cal = tc.map(|tc| (tc, gm_f_complex(1, tc, s), phi(1, -s * tc) * tc));
        Self { k, s, c, cal }
    }

    /// Variance of `e_k(t)` for unit σ.
    pub(crate) fn at(&self, t: f64) -> f64 {
        let k = self.k;
        let mut g = gm_f_complex(k, t, self.s);
        if let Some((tc, d, cross)) = self.cal {
            let ck = pw(t, k) / (fact(k) * tc);
            let w = phi(k, -self.s * t) * pw(t, k);
            g += d * (ck * ck) - cross * w * (2.0 * ck);
        }
        (self.c * g).re.max(0.0)
    }
}

/// Variance of `e_k(t)` for a resonance `x'' + (ω0/Q) x' + ω0² x = w` of stationary std `sigma`,
/// centre `f0` Hz (`ω0 = 2π f0`) and quality factor `q` > 1/2 (underdamped; NaN otherwise):
///
/// $$\mathrm{Var}\,e_k(t) = \sigma^2\,\mathrm{Re}\Big[C\,\big(G_k(t) + c_k^2 G_1(T_c) -
///   2 c_k T_c \varphi_1(-sT_c)\, t^k \varphi_k(-st)\big)\Big],
///   \qquad C = 1 - i\frac{a}{b},\quad s = a - ib,$$
///
/// `a = ω0/(2Q)`, `b = ω0 √(1 − 1/(4Q²))` ([`crate::model::terms::resonance_rates`]), `G_k` the
/// unit Gauss–Markov variance `F_k` of [`gauss_markov`] at the complex rate `1/T = s`
/// (uncalibrated: `σ² Re[C G_k(t)]`). `[der]`: the autocovariance is
/// `R(u) = σ² e^{−a|u|}(cos bu + (a/b) sin b|u|) = σ² Re[C e^{−s|u|}]` for every real `u`; the
/// variance of `e_k = ∫ h y` is `∬ h(u) h(v) R(u − v)`, linear in `R`, and `h` is real, so it is
/// `σ² Re[C ∬ h h e^{−s|u−v|}]`. That double integral over a bounded region is entire in `s` and
/// equals the Gauss–Markov law (with `s = 1/T`) for real `s > 0`, so it is that law's closed form
/// at complex `s` (docs/theory.md §6.4). Series for `|st| < 1` as for the real law; the linear
/// term of `G` in `s` cancels in `Re[C ·]` (`Re[C s] = 0`, the process is differentiable), so
/// small `t ≪ 1/f0` gives `σ² (t^k/k!)²` uncalibrated. As `Q → ∞` (`s → −iω0`, `C → 1`) it is the
/// random-phase [`sinusoid`] of amplitude `σ√2` for `t + T_c ≪ Q/ω0`; for `t ≫ Q/ω0` the
/// low-frequency plateau acts as white noise of density `N² = 2σ²/(Qω0)` (`2 Re[C/s] = 2/(Qω0)`).
pub fn resonance(k: Order, t: &[f64], sigma: f64, f0: f64, q: f64, tc: Option<f64>) -> Vec<f64> {
    if !(f0 > 0.0 && q > 0.5) {
        return vec![f64::NAN; t.len()];
    }
    let r = Resonance::new(k.k(), f0, q, tc);
    t.iter().map(|&t| sigma * sigma * r.at(t)).collect()
}

/// Nodes and weights of 16-point Gauss–Legendre on [0, 1].
fn gl16() -> &'static ([f64; 16], [f64; 16]) {
    static GL: OnceLock<([f64; 16], [f64; 16])> = OnceLock::new();
    GL.get_or_init(|| {
        let (x, w) = gauss_legendre(16);
        let mut nodes = [0.0; 16];
        let mut weights = [0.0; 16];
        for i in 0..16 {
            nodes[i] = 0.5 * (x[i] + 1.0);
            weights[i] = 0.5 * w[i];
        }
        (nodes, weights)
    })
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the Legendre recurrence).
pub(crate) fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for j in 2..=n {
                let p2 = ((2 * j - 1) as f64 * z * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Binomial coefficient as f64 (small n).
fn binom(n: usize, j: usize) -> f64 {
    fact(n) / (fact(j) * fact(n - j))
}

/// `J_ww = ∬_{[0,1]²} p(x) p(y) ln|x − y|` for `p = (1−x)^(k−1)/(k−1)!`.
fn flicker_jww(k: usize) -> f64 {
    let a = k - 1;
    let n = (2 * a + 2) as f64;
    let h: f64 = (1..=a + 1).map(|i| 1.0 / i as f64).sum();
    let b1 = (a + 1) as f64;
    2.0 * (-1.0 / (b1 * n * n) - h / (b1 * n)) / (fact(a) * fact(a))
}

/// `E_k = ∫_0^1 p(x) x ln x dx` (binomial expansion, `∫ x^(j+1) ln x = −1/(j+2)²`).
fn flicker_e(k: usize) -> f64 {
    let a = k - 1;
    (0..=a)
        .map(|j| {
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            -sign * binom(a, j) / ((j + 2) as f64).powi(2)
        })
        .sum::<f64>()
        / fact(a)
}

/// `∫_0^1 p(x) (x+ρ) ln(x+ρ) dx`.
fn flicker_xlogx(k: usize, rho: f64) -> f64 {
    let a = k - 1;
    if rho >= 1.0 {
        // analytic on [0, 1], nearest singularity at x = −ρ ≤ −1: 16 nodes are exact to rounding
        let (x, w) = gl16();
        let p = |x: f64| pw(1.0 - x, a) / fact(a);
        return (0..16)
            .map(|i| w[i] * p(x[i]) * (x[i] + rho) * (x[i] + rho).ln())
            .sum();
    }
    // v = x + ρ: p = (1 + ρ − v)^a / a! = Σ_j C(a,j) (1+ρ)^(a−j) (−v)^j / a!, and
    // ∫ v^m ln v dv = v^(m+1) (ln v/(m+1) − 1/(m+1)²) with m = j + 1.
    let anti = |v: f64, m: usize| {
        let m1 = (m + 1) as f64;
        pw(v, m + 1) * (v.ln() / m1 - 1.0 / (m1 * m1))
    };
    let hi = 1.0 + rho;
    (0..=a)
        .map(|j| {
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            let c = sign * binom(a, j) * pw(hi, a - j);
            c * (anti(hi, j + 1) - anti(rho, j + 1))
        })
        .sum::<f64>()
        / fact(a)
}

/// Calibrated flicker variance for unit `B` (see the module docs).
pub(crate) fn flicker_calibrated_at(k: usize, t: f64, tc: f64) -> f64 {
    let rho = tc / t;
    let jww = flicker_jww(k);
    let jwc = flicker_xlogx(k, rho) - rho / fact(k) - flicker_e(k);
    let jcc = rho * rho * (rho.ln() - 1.5);
    let c = 1.0 / (fact(k) * rho);
    let inner = -jww + 2.0 * c * jwc - c * c * jcc;
    (pw(t, 2 * k) * inner / std::f64::consts::PI).max(0.0)
}

/// Variance of `e_k(t)` for bias instability `b` (`S(f) = b²/(2πf)`), calibrated over `tc`
/// (exact, see the module docs); uncalibrated, a random constant of size `b`: `(b t^k/k!)²`.
pub fn flicker(k: Order, t: &[f64], b: f64, tc: Option<f64>) -> Vec<f64> {
    t.iter().map(|&t| flicker_at(k.k(), t, b, tc)).collect()
}

pub(crate) fn flicker_at(k: usize, t: f64, b: f64, tc: Option<f64>) -> f64 {
    match tc {
        None => (b * pw(t, k) / fact(k)).powi(2),
        Some(tc) => b * b * flicker_calibrated_at(k, t, tc),
    }
}

/// Variance of `e_k(t)` for a sinusoid of peak `amp` and frequency `freq` with random phase:
/// `(A²/2) |W(ω)|²`, `W(ω) = ∫ h(s) e^{iωs} ds = t^k φ_k(iωt) − (t^k/k!) φ_1(−iωT_c)` the Fourier
/// transform of the kernel (`∫_{−T_c}^0 e^{iωs} ds = T_c φ_1(−iωT_c)`).
pub fn sinusoid(k: Order, t: &[f64], amp: f64, freq: f64, tc: Option<f64>) -> Vec<f64> {
    t.iter()
        .map(|&t| sinusoid_at(k.k(), t, amp, freq, tc))
        .collect()
}

pub(crate) fn sinusoid_at(k: usize, t: f64, amp: f64, freq: f64, tc: Option<f64>) -> f64 {
    let w = 2.0 * std::f64::consts::PI * freq;
    let mut fwd = phi(k, Complex64::new(0.0, w * t)) * pw(t, k);
    if let Some(tc) = tc {
        fwd -= phi(1, Complex64::new(0.0, -w * tc)) * (pw(t, k) / fact(k));
    }
    amp * amp / 2.0 * fwd.norm_sqr()
}

/// Quantization `q` (a white error on the integrated signal, leading order in 1/fs): the error of
/// the sample at the window end (k = 1), at the window start (weight `t^(k−1)/(k−1)! + c_k`) and
/// at the calibration start (weight `c_k`): `q² [δ_k1 + (t^(k−1)/(k−1)! + c_k)² + c_k²]`.
pub fn quantization(k: Order, t: &[f64], q: f64, tc: Option<f64>) -> Vec<f64> {
    t.iter()
        .map(|&t| quantization_at(k.k(), t, q, tc))
        .collect()
}

pub(crate) fn quantization_at(k: usize, t: f64, q: f64, tc: Option<f64>) -> f64 {
    let ck = calibration_weight(k, t, tc);
    let lead = pw(t, k - 1) / fact(k - 1);
    let base = if k == 1 { 1.0 } else { 0.0 };
    q * q * (base + (lead + ck).powi(2) + ck * ck)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drift::reference;
    use crate::test_util::rel;

    const ORDERS: [Order; 3] = [Order::One, Order::Two, Order::Three];

    #[test]
    fn flicker_constants_are_the_hand_reduced_fractions() {
        // J_ww, E_k reduced by hand from the formulas in the module docs (the code sums them)
        let expect = [-1.5, -7.0 / 16.0, -1.0 / 18.0];
        let e_expect = [-0.25, -5.0 / 36.0, -13.0 / 288.0];
        for k in 1..=3 {
            assert!(rel(flicker_jww(k), expect[k - 1]) < 1e-15, "{k}");
            assert!(rel(flicker_e(k), e_expect[k - 1]) < 1e-15, "{k}");
        }
    }

    #[test]
    fn flicker_at_calibration_equal_to_horizon_is_twice_t2_avar() {
        // docs/theory.md §6.4: σ(t) = √2 t ADEV(t), flicker AVAR = 2 B² ln 2 / π (infinite cut-off)
        for t in [1e-3, 0.3, 3.0, 300.0, 1e5] {
            let v = flicker(Order::One, &[t], 2.0, Some(t))[0];
            let expect = 2.0 * t * t * 2.0 * 4.0 * std::f64::consts::LN_2 / std::f64::consts::PI;
            assert!(rel(v, expect) < 1e-13, "{t}: {v} vs {expect}");
        }
    }

    #[test]
    fn flicker_closed_form_matches_the_gauss_markov_sum_and_the_log_kernel() {
        for k in ORDERS {
            for tc in [0.5, 30.0, 600.0] {
                for t in [1e-6, 1e-3, 0.07, 1.0, 29.0, 30.0, 31.0, 500.0, 1e4, 1e7] {
                    let v = flicker(k, &[t], 1.0, Some(tc))[0];
                    // 8 GM per decade spanning 1e-9 min(t, Tc) .. 1e9 (t + Tc)
                    let s = reference::flicker_gm_sum(k, t, 1.0, tc, 8, 1e-9);
                    assert!(rel(v, s) < 1e-7, "k={k:?} t={t} tc={tc}: {v} vs {s}");
                }
                for t in [0.01, 1.0, 30.0, 3000.0] {
                    let v = flicker(k, &[t], 1.0, Some(tc))[0];
                    let d = reference::kernel_variance(k.k(), t, Some(tc), f64::INFINITY, |u| {
                        -u.ln() / std::f64::consts::PI
                    });
                    assert!(rel(v, d) < 1e-9, "k={k:?} t={t} tc={tc}: {v} vs {d}");
                }
            }
        }
    }

    #[test]
    fn gauss_markov_matches_the_kernel_autocovariance_integral() {
        for k in ORDERS {
            for tau in [0.01, 3.0, 50.0, 1e4] {
                for tc in [None, Some(5.0), Some(30.0)] {
                    for t in [0.05, 1.0, 10.0, 100.0, 2000.0] {
                        let v = gauss_markov(k, &[t], 1.5, tau, tc)[0];
                        let d = reference::kernel_variance(k.k(), t, tc, f64::INFINITY, |u| {
                            2.25 * (-u / tau).exp()
                        });
                        // the closed form loses ~ε τ/(t+Tc) to cancellation when τ ≫ t, Tc
                        let tol = 1e-10 * (1.0 + tau / (t + tc.unwrap_or(0.0)));
                        assert!(
                            rel(v, d) < tol,
                            "k={k:?} τ={tau} tc={tc:?} t={t}: {v} vs {d}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn gauss_markov_calibrated_matches_monte_carlo() {
        // Exact AR(1) samples of a unit GM (T = 2 s) every dt = 0.02 s; e_k as the sum of the
        // cell integrals of the kernel times the sample. 8000 runs: sampling sd √(2/n) = 1.6 %
        // (the band is 4 sd), plus the O(dt/T) = 1 % discretisation.
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let (tau, tc, t, dt, runs): (f64, f64, f64, f64, usize) = (2.0, 3.0, 4.0, 0.02, 8000);
        let (nc, nw) = ((tc / dt) as usize, (t / dt) as usize);
        let rho: f64 = (-dt / tau).exp();
        let innov = (1.0 - rho * rho).sqrt();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for k in ORDERS {
            let kk = k.k();
            // exact cell integrals of h: ∫ (t−s)^(k−1)/(k−1)! = −(t−s)^k/k! over the cell
            let ck = t.powi(kk as i32) / (fact(kk) * tc);
            let w: Vec<f64> = (0..nc)
                .map(|_| -ck * dt)
                .chain((0..nw).map(|i| {
                    let (a, b) = (i as f64 * dt, (i + 1) as f64 * dt);
                    ((t - a).powi(kk as i32) - (t - b).powi(kk as i32)) / fact(kk)
                }))
                .collect();
            let mut sum2 = 0.0;
            for _ in 0..runs {
                let mut y: f64 = StandardNormal.sample(&mut rng);
                let mut e = 0.0;
                for wi in &w {
                    e += wi * y;
                    let z: f64 = StandardNormal.sample(&mut rng);
                    y = rho * y + innov * z;
                }
                sum2 += e * e;
            }
            let mc = sum2 / runs as f64;
            let law = gauss_markov(k, &[t], 1.0, tau, Some(tc))[0];
            assert!(rel(mc, law) < 0.075, "k={k:?}: MC {mc} vs law {law}");
        }
    }

    /// The resonance autocovariance for unit σ, written out: `e^{−a|u|}(cos bu + (a/b) sin b|u|)`.
    fn resonance_acov(f0: f64, q: f64) -> impl Fn(f64) -> f64 {
        let w0 = 2.0 * std::f64::consts::PI * f0;
        let a = w0 / (2.0 * q);
        let b = (w0 * w0 - a * a).sqrt();
        move |u: f64| (-a * u.abs()).exp() * ((b * u).cos() + a / b * (b * u.abs()).sin())
    }

    #[test]
    fn resonance_matches_the_kernel_autocovariance_integral() {
        let (mut worst, mut worst_raw): (f64, f64) = (0.0, 0.0);
        for k in ORDERS {
            for (f0, q) in [
                (0.7, 0.8),
                (0.7, 3.0),
                (0.7, 30.0),
                (13.0, 3.0),
                (0.013, 30.0),
            ] {
                let acov = resonance_acov(f0, q);
                for tc in [None, Some(5.0), Some(0.37)] {
                    for t in [0.01, 0.3, 2.0, 41.0] {
                        let v = resonance(k, &[t], 1.5, f0, q, tc)[0];
                        let d =
                            reference::kernel_variance(k.k(), t, tc, 0.05 / f0, |u| 2.25 * acov(u));
                        // when t + T_c ≪ 1/f0 the calibrated kernel leaves only the curvature of
                        // R: both sides lose ~ε/(ω0 (t + T_c))² to cancellation
                        let span = 2.0 * std::f64::consts::PI * f0 * (t + tc.unwrap_or(0.0));
                        let tol = 1e-11 * (1.0 + tc.map_or(0.0, |_| span.powi(-2)));
                        let r = rel(v, d);
                        worst = worst.max(r / tol * 1e-11);
                        worst_raw = worst_raw.max(r);
                        assert!(
                            r < tol,
                            "k={k:?} f0={f0} Q={q} tc={tc:?} t={t}: {v} vs {d} ({r:e})"
                        );
                    }
                }
            }
        }
        eprintln!(
            "resonance vs kernel integral: relative error ≤ {worst_raw:e} ({worst:e} scaled)"
        );
    }

    #[test]
    fn resonance_uncalibrated_limits() {
        // t ≪ 1/f0: a random constant of std σ; t ≫ Q/ω0 (k = 1): white of N² = 2σ²/(Qω0)
        let (f0, q) = (2.0, 5.0);
        let w0 = 2.0 * std::f64::consts::PI * f0;
        for k in ORDERS {
            let t = 1e-4;
            let v = resonance(k, &[t], 1.0, f0, q, None)[0];
            let want = (t.powi(k.k() as i32) / fact(k.k())).powi(2);
            assert!(rel(v, want) < 1e-6, "k={k:?}: {v} vs {want}");
        }
        let t = 1e5;
        let v = resonance(Order::One, &[t], 1.0, f0, q, None)[0];
        assert!(rel(v, 2.0 * t / (q * w0)) < 1e-4, "{v}");
        assert!(resonance(Order::One, &[1.0], 1.0, f0, 0.5, None)[0].is_nan());
    }

    #[test]
    fn resonance_tends_to_the_random_phase_sinusoid_at_large_q() {
        // Q → ∞ at fixed σ: R(u) → σ² cos ω0u, the sinusoid of amplitude σ√2; the difference is
        // first order in a (t + T_c) = ω0 (t + T_c)/(2Q)
        let (f0, sigma) = (0.83, 0.4);
        let w0 = 2.0 * std::f64::consts::PI * f0;
        for k in ORDERS {
            for (t, tc) in [
                (0.05, None),
                (0.7, Some(3.1)),
                (6.3, Some(0.45)),
                (13.7, None),
            ] {
                let sin = sinusoid(k, &[t], sigma * 2f64.sqrt(), f0, tc)[0];
                let mut prev = f64::INFINITY;
                for q in [1e3, 1e4, 1e5, 1e6] {
                    let v = resonance(k, &[t], sigma, f0, q, tc)[0];
                    let first = w0 * (t + tc.unwrap_or(0.0)) / (2.0 * q);
                    let r = rel(v, sin);
                    assert!(r < 3.0 * first, "k={k:?} t={t} Q={q}: {v} vs {sin} ({r:e})");
                    assert!(r < prev, "k={k:?} t={t} Q={q}: not converging");
                    prev = r;
                }
            }
        }
    }

    #[test]
    fn resonance_calibrated_matches_monte_carlo() {
        // Exact discrete recursion of the state (x, x'): Φ = e^{−ah}[cos bh I + sin bh/b (A + aI)],
        // innovation covariance P − Φ P Φᵀ, P = diag(1, ω0²). Each sample stands for its cell's
        // midpoint (the process is stationary), weighted by the exact cell integral of h:
        // O((ω0 dt)²) = 4e-3 discretisation. 8000 runs: sampling sd √(2/n) = 1.6 %, band 4 sd.
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let (f0, q, tc, t, dt, runs): (f64, f64, f64, f64, f64, usize) =
            (0.5, 3.0, 3.0, 4.0, 0.02, 8000);
        let w0 = 2.0 * std::f64::consts::PI * f0;
        let a = w0 / (2.0 * q);
        let b = (w0 * w0 - a * a).sqrt();
        let (e, cs, sn) = ((-a * dt).exp(), (b * dt).cos(), (b * dt).sin() / b);
        let phi = [
            [e * (cs + sn * a), e * sn],
            [-e * sn * w0 * w0, e * (cs - sn * a)],
        ];
        let p = [1.0, w0 * w0];
        // Q_d = P − Φ P Φᵀ and its Cholesky factor
        let qd = |i: usize, j: usize| {
            let pp = if i == j { p[i] } else { 0.0 };
            pp - (phi[i][0] * p[0] * phi[j][0] + phi[i][1] * p[1] * phi[j][1])
        };
        let l00 = qd(0, 0).sqrt();
        let l10 = qd(1, 0) / l00;
        let l11 = (qd(1, 1) - l10 * l10).sqrt();
        let (nc, nw) = ((tc / dt).round() as usize, (t / dt).round() as usize);
        let weights: Vec<Vec<f64>> = ORDERS
            .iter()
            .map(|k| {
                let kk = k.k() as i32;
                let ck = t.powi(kk) / (fact(k.k()) * tc);
                (0..nc)
                    .map(|_| -ck * dt)
                    .chain((0..nw).map(|i| {
                        let (lo, hi) = (i as f64 * dt, (i + 1) as f64 * dt);
                        ((t - lo).powi(kk) - (t - hi).powi(kk)) / fact(k.k())
                    }))
                    .collect()
            })
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut sum2 = [0.0; 3];
        for _ in 0..runs {
            let z0: f64 = StandardNormal.sample(&mut rng);
            let z1: f64 = StandardNormal.sample(&mut rng);
            let (mut x, mut v) = (z0, w0 * z1);
            let mut acc = [0.0; 3];
            for i in 0..nc + nw {
                for (a, w) in acc.iter_mut().zip(&weights) {
                    *a += w[i] * x;
                }
                let n0: f64 = StandardNormal.sample(&mut rng);
                let n1: f64 = StandardNormal.sample(&mut rng);
                let xn = phi[0][0] * x + phi[0][1] * v + l00 * n0;
                v = phi[1][0] * x + phi[1][1] * v + l10 * n0 + l11 * n1;
                x = xn;
            }
            for (s, a) in sum2.iter_mut().zip(acc) {
                *s += a * a;
            }
        }
        for (i, k) in ORDERS.iter().enumerate() {
            let mc = sum2[i] / runs as f64;
            let law = resonance(*k, &[t], 1.0, f0, q, Some(tc))[0];
            let z = (mc - law) / (law * (2.0 / runs as f64).sqrt());
            eprintln!(
                "resonance MC k={}: MC {mc:.6e} law {law:.6e} z = {z:.2}",
                k.k()
            );
            assert!(z.abs() < 4.0, "k={k:?}: MC {mc} vs law {law} (z = {z})");
        }
    }

    #[test]
    fn gauss_markov_series_and_closed_form_agree_across_the_switch() {
        for k in 1..=3 {
            for x in [0.5, 0.999_999, 1.0, 1.5, 3.0, 6.0] {
                let (t, tau) = (x * 7.0, 7.0);
                let a = gm_f(k, t, tau);
                let b = reference::gm_series(k, t, tau);
                assert!(rel(a, b) < 1e-11, "k={k} x={x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn rrw_sinusoid_and_white_match_the_kernel_integral() {
        // RRW: generalised autocovariance −K²|u|/2 (calibrated kernel integrates to zero)
        for k in ORDERS {
            for (t, tc) in [(0.3, 30.0), (10.0, 5.0), (100.0, 100.0)] {
                let v = rrw(k, &[t], 2e-3, Some(tc))[0];
                let d = reference::kernel_variance(k.k(), t, Some(tc), f64::INFINITY, |u| {
                    -4e-6 * u / 2.0
                });
                assert!(rel(v, d) < 1e-11, "rrw k={k:?} t={t}: {v} vs {d}");
                // white: R = N² δ(u) → N² ∫ h², the kernel autocorrelation at 0
                let w = white(k, &[t], 0.7)[0] + calibration_white(k, &[t], 0.7, tc)[0];
                let a0 = 0.49 * reference::kernel_autocorrelation(k.k(), t, Some(tc), 0.0);
                assert!(rel(w, a0) < 1e-12, "white k={k:?} t={t}: {w} vs {a0}");
                // sinusoid: R = (A²/2) cos(ωu); frequencies off whole periods of t and T_c
                for f in [0.0371, 0.3137, 1.7321] {
                    let v = sinusoid(k, &[t], 1.3, f, Some(tc))[0];
                    let om = 2.0 * std::f64::consts::PI * f;
                    let d = reference::kernel_variance(k.k(), t, Some(tc), 0.25 / f, |u| {
                        1.69 / 2.0 * (om * u).cos()
                    });
                    assert!(rel(v, d) < 1e-9, "sin k={k:?} t={t} f={f}: {v} vs {d}");
                }
            }
        }
    }

    #[test]
    fn uncalibrated_rows_of_the_theory_tables() {
        // docs/theory.md §6.1–§6.2: N√t, N t^1.5/√3, K t^1.5/√3, K t^2.5/√20, K t^3.5/√252, R t²/2
        let t = [0.5, 7.0, 120.0];
        for &ti in &t {
            let cases = [
                (white(Order::One, &[ti], 2.0)[0], 4.0 * ti),
                (white(Order::Two, &[ti], 2.0)[0], 4.0 * ti.powi(3) / 3.0),
                (rrw(Order::One, &[ti], 3.0, None)[0], 9.0 * ti.powi(3) / 3.0),
                (
                    rrw(Order::Two, &[ti], 3.0, None)[0],
                    9.0 * ti.powi(5) / 20.0,
                ),
                (
                    rrw(Order::Three, &[ti], 3.0, None)[0],
                    9.0 * ti.powi(7) / 252.0,
                ),
                (ramp(Order::One, &[ti], 5.0, None)[0], 5.0 * ti * ti / 2.0),
                (
                    ramp(Order::Two, &[ti], 5.0, None)[0],
                    5.0 * ti.powi(3) / 6.0,
                ),
            ];
            for (i, (got, want)) in cases.into_iter().enumerate() {
                assert!(rel(got, want) < 1e-14, "case {i} t={ti}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn order_new_rejects_other_k() {
        assert_eq!(Order::new(2).unwrap(), Order::Two);
        let e = Order::new(4).unwrap_err().to_string();
        assert!(e.contains("must be 1, 2 or 3"), "{e}");
    }
}
