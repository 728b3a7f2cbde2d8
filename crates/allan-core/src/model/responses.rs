//! The expectation of every estimator of the family for every noise term: what a model predicts
//! for an MDEV, TDEV, HDEV/OHDEV or TOTDEV curve (docs/theory.md §18.9).
//!
//! Every statistic is the mean of squared linear combinations `Σ_i a_i θ(t_i)` of phase points
//! (`θ` the integrated rate, `t_i` on the sample grid `dτ₀`) whose coefficients annihilate a
//! constant and a linear phase (`Σ a_i = Σ a_i t_i = 0`). For a noise term whose phase has the
//! generalized covariance `K(t)` (an intrinsic random function of order 1: the covariance up to a
//! polynomial `c₀ + c₂t²`, which such combinations do not see)
//!
//! $$E\Big[\big(\textstyle\sum_i a_i\theta(t_i)\big)^2\Big] = \sum_{i,j} a_i a_j\,K(t_i - t_j),$$
//!
//! exactly, whatever the estimator; it equals the transfer-function integral
//! `∫₀^∞ S(f)|H(f)|² df` of the one-sided rate PSD `S` against the estimator's `|H|²`. Per unit
//! coefficient (`c · φ`, [`crate::model::terms`]):
//!
//! | term | `K(t)` (phase units², t in s) |
//! |---|---|
//! | quantization | `δ_{t,0}` (white phase noise at the sample points) |
//! | white | `−|t|/2` |
//! | flicker | `t² ln|t| / (2π)` |
//! | rrw | `|t|³/12` |
//! | sinusoid | `cos(2πf₀t)/(2(2πf₀)²)` (random phase) |
//! | gauss_markov | `−T_c²(e^{−x} − 1 + x − x²/2)`, `x = |t|/T_c` |
//! | resonance | `−Re[C h(s|t|)/s²]`, `h(z) = e^{−z} − 1 + z − z²/2`, `C`, `s` of [`crate::model::terms::resonance_shape`] |
//! | decimated_white | `−V(t)/2` with the samples' own `V(nτ₀) = τ₀² Σ_{|k|<n} (n − |k|) r_k` |
//!
//! (the constants are those that reproduce each term's AVAR `φ`, checked against
//! [`TermKind::shape`] below). The ramp `R t` is deterministic: its phase `R t²/2` enters squared,
//! `(Σ a_i t_i²/2)²`. The statistics, with `τ = mτ₀` and `Np = L + 1` phase points:
//!
//! * AVAR: `(θ₀ − 2θ_m + θ_{2m})²/(2τ²)`;
//! * HVAR (= OHVAR in expectation): `(θ₀ − 3θ_m + 3θ_{2m} − θ_{3m})²/(6τ²)`;
//! * MVAR: `E[S²]/(2m⁴τ₀²)`, `S = Σ_{i<m} D_i`, `D_i` the second difference at `i`:
//!   `E[S²] = Σ_{|k|<m} (m − |k|) γ(k)`, `γ(k) = E[D₀D_k] = 6K(k) − 4K(k ± m) + K(k ± 2m)`;
//!   TVAR `= τ²/3 · MVAR`;
//! * TOTVAR: `[(Np − 2m) E[D²] + 2 Σ_{c=1}^{m−1} E[(2θ₀ − θ_{m−c} − 2θ_c + θ_{c+m})²]] /
//!   (2τ²(Np − 2))`: the `Np − 2m` centres inside the record are Allan terms, the `2(m − 1)`
//!   near the ends reach into the reflected series (both ends alike by time reversal). It depends
//!   on the record length; `TOTVAR/AVAR → 1 − a τ/T` with `a` = 0 (white), `1/(3 ln 2)` (flicker),
//!   `3/4` (rrw), Howe's bias of *NIST SP 1065* §5.2.11 (checked below, not assumed).
//!
//! Closed forms (tested): HVAR white `1/τ`, flicker `(8 ln 2 − 3 ln 3)/(2π)`, rrw `τ/6`,
//! quantization `10/(3τ²)`, ramp 0, sinusoid `(4/3) sin⁶x/x²` (`x = πf₀τ`); MVAR quantization
//! `3τ₀/τ³`, ramp `τ²/2`, sinusoid `sin⁶x/(m² x² sin²(x/m))` (the discrete transfer function of
//! Walls & Allan); TOTVAR ramp `τ²/2 · [1 − 2m/(Np−2)·…]` summed exactly.
//!
//! **Cost.** The O(1) statistics (AVAR, HVAR) cost a few evaluations of `K`. MVAR's and TOTVAR's
//! sums over `k` or `c` are summed directly up to [`DIRECT`] terms; beyond, their smooth summand
//! is integrated (Gauss–Legendre on panels graded towards the ends, where the lags vanish) with
//! the Euler–Maclaurin end correction (relative error `O(1/m²)` < 1e-8 there), and the terms with
//! a finite-support part of `K` (quantization, decimated white) are added exactly at the few
//! indices where that part is non-zero. The sinusoid's sums are geometric (closed form).
//!
//! New estimators (Theo1, TheoH, MTOTVAR, …) plug in as one more [`Response`] with its linear
//! combinations; the EDF of a curve comes from [`CurveStat::edf`].

use std::f64::consts::PI;
use std::sync::OnceLock;

use rustfft::num_complex::Complex64;

use crate::adev::family::Statistic;
use crate::adev::theo;
use crate::ci::edf_simple;
use crate::error::{AllanError, Result};
use crate::model::decimated::normalised_autocovariance;
use crate::model::terms::{Term, TermKind, resonance_rates, sinusoid_shape};

/// Sums of at most this many terms are summed directly (exact); longer ones by quadrature with the
/// Euler–Maclaurin correction (module docs).
pub const DIRECT: usize = 4096;

/// The expectation a curve's points estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Response {
    /// Allan variance (overlapping or not).
    #[default]
    Avar,
    /// Modified Allan variance.
    Mvar,
    /// Time variance `τ²/3 · MVAR`.
    Tvar,
    /// Hadamard variance (overlapping or not: the same expectation).
    Hvar,
    /// Total variance (depends on the record length).
    Totvar,
    /// Modified total variance ([`windows`]).
    Mtotvar,
    /// Time total variance `τ²/3 · MTOTVAR`.
    Ttotvar,
    /// Hadamard total variance (OHVAR at `m = 1`).
    Htotvar,
    /// Theo1 at `τ = 0.75 m τ₀` **uncorrected** ([`theo1_response`]; a curve's points are
    /// compared with it after [`theo_uncorrected`]).
    Theo1,
    /// TheoH: AVAR for `τ ≤ T/10`, the uncorrected Theo1 beyond (needs the record length).
    Theoh,
}

impl Response {
    /// `avar`, `mvar`, `tvar`, `hvar`, `totvar`.
    pub fn name(self) -> &'static str {
        match self {
            Response::Avar => "avar",
            Response::Mvar => "mvar",
            Response::Tvar => "tvar",
            Response::Hvar => "hvar",
            Response::Totvar => "totvar",
            Response::Mtotvar => "mtotvar",
            Response::Ttotvar => "ttotvar",
            Response::Htotvar => "htotvar",
            Response::Theo1 => "theo1",
            Response::Theoh => "theoh",
        }
    }
}

/// The estimator of a curve's point: the Allan variance (the fit's and the diagnosis's EDFs, SP
/// 1065 simple forms) or one of the family ([`crate::edf::edf`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveStat {
    /// OADEV or the non-overlapping ADEV (`"overlapping"`, `"non-overlapping"`).
    #[default]
    Allan,
    /// A statistic of the family.
    Family(Statistic),
}

impl CurveStat {
    /// The estimator named as `allanrs.adev(estimator=...)`.
    ///
    /// # Errors
    /// `InvalidParameter` naming the known estimators.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "overlapping" | "non-overlapping" => Ok(CurveStat::Allan),
            _ => name
                .parse::<Statistic>()
                .map(CurveStat::Family)
                .map_err(|_| {
                    crate::names::unknown(
                        "estimator",
                        ["overlapping", "non-overlapping"]
                            .into_iter()
                            .chain(Statistic::ALL.iter().map(|s| s.name())),
                        None,
                        name,
                    )
                }),
        }
    }

    /// Its name (`overlapping` for the Allan variance).
    pub fn name(self) -> &'static str {
        match self {
            CurveStat::Allan => "overlapping",
            CurveStat::Family(s) => s.name(),
        }
    }

    /// The expectation its points estimate.
    ///
    /// # Errors
    /// `InvalidParameter` for a statistic without a model response (yet).
    pub fn response(self) -> Result<Response> {
        let CurveStat::Family(s) = self else {
            return Ok(Response::Avar);
        };
        Ok(match s {
            Statistic::Mdev => Response::Mvar,
            Statistic::Tdev => Response::Tvar,
            Statistic::Hdev | Statistic::Ohdev => Response::Hvar,
            Statistic::Totdev => Response::Totvar,
            Statistic::Mtotdev => Response::Mtotvar,
            Statistic::Ttotdev => Response::Ttotvar,
            Statistic::Htotdev => Response::Htotvar,
            Statistic::Theo1 => Response::Theo1,
            Statistic::Theoh => Response::Theoh,
        })
    }

    /// EDF of a point at cluster size `m` over `l` rate samples for noise exponent `alpha`.
    pub fn edf(self, alpha: i32, l: usize, m: usize) -> f64 {
        match self {
            CurveStat::Allan => edf_simple(alpha, l + 1, m),
            CurveStat::Family(s) => crate::edf::edf(s, alpha, l, m),
        }
    }
}

/// What a response needs to know of the record: the sample interval and the length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Sample interval τ₀ = 1/fs, s.
    pub tau0: f64,
    /// Rate samples `L` (0 when unknown: TOTVAR then has no response).
    pub n_rate_samples: usize,
}

impl Term {
    /// The expectation of `resp` for this term at `tau` seconds.
    pub fn response(&self, resp: Response, tau: f64, rec: &Record) -> f64 {
        self.value * self.value * self.kind.response(resp, tau, self.theta, self.theta2, rec)
    }
}

/// The expectation of `resp` for the sum of independent `terms` at `tau` seconds.
pub fn total_response(terms: &[Term], resp: Response, tau: f64, rec: &Record) -> f64 {
    terms.iter().map(|t| t.response(resp, tau, rec)).sum()
}

impl TermKind {
    /// Expectation of `resp` at `tau` (s) for the term with unit coefficient (module docs):
    /// AVAR is [`TermKind::shape`]; the others need `rec.tau0` (τ is rounded to `m = τ/τ₀`),
    /// TOTVAR also the record length. NaN when those are missing or `τ` is out of range
    /// (`m < 1`; TOTVAR `2m > L`).
    pub fn response(self, resp: Response, tau: f64, theta: f64, theta2: f64, rec: &Record) -> f64 {
        if resp == Response::Avar {
            return self.shape(tau, theta, theta2);
        }
        let tau0 = rec.tau0;
        if !(tau0.is_finite() && tau0 > 0.0 && tau.is_finite() && tau > 0.0) {
            return f64::NAN;
        }
        if matches!(resp, Response::Theo1 | Response::Theoh) {
            return theo1_response(self, resp, tau, theta, theta2, rec);
        }
        if matches!(
            resp,
            Response::Mtotvar | Response::Ttotvar | Response::Htotvar
        ) {
            return total_window_response(self, resp, tau, theta, theta2, rec);
        }
        let m = (tau / tau0).round().max(1.0) as usize;
        let tau = m as f64 * tau0;
        let l = rec.n_rate_samples;
        if resp == Response::Totvar && !(l >= 2 && 2 * m <= l) {
            return f64::NAN;
        }
        match self {
            TermKind::Ramp => ramp(resp, m, tau0, l),
            TermKind::Sinusoid => sinusoid(resp, m, tau0, l, theta),
            _ => {
                let Some(cov) = PhaseCov::of(self, theta, theta2, tau0) else {
                    return 0.0;
                };
                let v = match resp {
                    Response::Hvar => hvar_lin(&cov, m),
                    Response::Mvar | Response::Tvar => mvar_lin(&cov, m),
                    Response::Totvar => totvar_lin(&cov, m, l + 1),
                    _ => avar_lin(&cov, m),
                };
                let v = v.max(0.0) / (tau * tau);
                if resp == Response::Tvar {
                    v * tau * tau / 3.0
                } else {
                    v
                }
            }
        }
    }
}

/// The generalized covariance of a term's phase at a lag of `d` samples (module table):
/// a smooth part and a part of finite support `|d| ≤ local.len() − 1`.
struct PhaseCov {
    smooth: Smooth,
    tau0: f64,
    /// `K_local(d)` for `d = 0, 1, …` (empty: none).
    local: Vec<f64>,
}

#[derive(Clone, Copy)]
enum Smooth {
    None,
    White,
    Flicker,
    Rrw,
    GaussMarkov(f64),
    /// `(a, b)` of [`resonance_rates`].
    Resonance(f64, f64),
}

impl PhaseCov {
    fn of(kind: TermKind, theta: f64, theta2: f64, tau0: f64) -> Option<Self> {
        let (smooth, local) = match kind {
            TermKind::Quantization => (Smooth::None, vec![1.0]),
            TermKind::White => (Smooth::White, Vec::new()),
            TermKind::Flicker => (Smooth::Flicker, Vec::new()),
            TermKind::Rrw => (Smooth::Rrw, Vec::new()),
            TermKind::GaussMarkov => {
                if !(theta.is_finite() && theta > 0.0) {
                    return None;
                }
                (Smooth::GaussMarkov(theta), Vec::new())
            }
            TermKind::Resonance => {
                if !(theta > 0.0 && theta2 > 0.5 && theta.is_finite() && theta2.is_finite()) {
                    return None;
                }
                let (a, b) = resonance_rates(theta, theta2);
                (Smooth::Resonance(a, b), Vec::new())
            }
            TermKind::DecimatedWhite => {
                let t0 = if theta2.is_finite() && theta2 > 0.0 {
                    theta2
                } else {
                    tau0
                };
                let r = normalised_autocovariance(theta, t0);
                if r.is_empty() {
                    return None;
                }
                (Smooth::White, decimated_local(&r, t0))
            }
            TermKind::Ramp | TermKind::Sinusoid => return None,
        };
        Some(Self {
            smooth,
            tau0,
            local,
        })
    }

    /// The smooth part at a lag of `d ≥ 0` samples (real, for the quadrature).
    fn smooth(&self, d: f64) -> f64 {
        let t = d.abs() * self.tau0;
        match self.smooth {
            Smooth::None => 0.0,
            Smooth::White => -0.5 * t,
            Smooth::Flicker => {
                if t == 0.0 {
                    0.0
                } else {
                    t * t * t.ln() / (2.0 * PI)
                }
            }
            Smooth::Rrw => t * t * t / 12.0,
            Smooth::GaussMarkov(tc) => -tc * tc * exp_tail3(t / tc),
            Smooth::Resonance(a, b) => {
                let s = Complex64::new(a, -b);
                let c = Complex64::new(1.0, -a / b);
                -(c * exp_tail3_c(s * t) / (s * s)).re
            }
        }
    }

    /// `K(d)` at an integer lag.
    fn at(&self, d: i64) -> f64 {
        let k = d.unsigned_abs() as usize;
        self.smooth(k as f64) + self.local.get(k).copied().unwrap_or(0.0)
    }

    /// `K(d)` at the integer lags `d = 0 ..= n`: [`Self::at`] at each, except the resonance's
    /// smooth part, whose `e^{−s t}` at `t = dτ₀` is the power `w^d` of `w = e^{−sτ₀}`,
    /// carried by one complex product a lag and taken exactly again every
    /// [`RESONANCE_ANCHOR`] lags (its rounding then stays below `64 ε` of `|w^d| ≤ 1`, where
    /// a complex exponential per lag dominated the HDEV/TOTDEV responses of a resonance).
    fn table(&self, n: usize) -> Vec<f64> {
        let Smooth::Resonance(a, b) = self.smooth else {
            return (0..=n as i64).map(|d| self.at(d)).collect();
        };
        let s = Complex64::new(a, -b);
        let c = Complex64::new(1.0, -a / b);
        let step = (-s * self.tau0).exp();
        let mut pow = Complex64::new(1.0, 0.0); // w^k
        (0..=n)
            .map(|k| {
                let z = s * (k as f64 * self.tau0);
                if k % RESONANCE_ANCHOR == 0 {
                    pow = (-z).exp();
                }
                let tail = if z.norm_sqr() < 0.25 {
                    exp_tail3_c(z)
                } else {
                    pow - 1.0 + z - 0.5 * z * z
                };
                pow *= step;
                -(c * tail / (s * s)).re + self.local_at(k as i64)
            })
            .collect()
    }

    /// The finite-support part at an integer lag.
    fn local_at(&self, d: i64) -> f64 {
        self.local
            .get(d.unsigned_abs() as usize)
            .copied()
            .unwrap_or(0.0)
    }

    /// Largest lag of the finite-support part (`None`: no such part).
    fn local_reach(&self) -> Option<usize> {
        self.local.len().checked_sub(1)
    }
}

/// Lags between two exact `e^{−sτ}` of [`PhaseCov::table`]'s resonance recurrence.
const RESONANCE_ANCHOR: usize = 64;

/// `e^{−x} − 1 + x − x²/2` without cancellation (its series `Σ_{k≥3} (−x)^k/k!` for small x).
fn exp_tail3(x: f64) -> f64 {
    if x < 0.5 {
        let (mut term, mut acc): (f64, f64) = (-x * x * x / 6.0, 0.0);
        let mut k = 3.0;
        while term.abs() > 1e-18 * acc.abs().max(f64::MIN_POSITIVE) {
            acc += term;
            k += 1.0;
            term *= -x / k;
        }
        acc
    } else {
        (-x).exp_m1() + x - 0.5 * x * x
    }
}

/// [`exp_tail3`] of a complex argument.
fn exp_tail3_c(z: Complex64) -> Complex64 {
    if z.norm_sqr() < 0.25 {
        // (−z)³ Σ_{j=0}^{15} (−z)^j/(j+3)! by Horner: for |z| < 1/2 the first term left out,
        // 2⁻¹⁶/19!, is 10⁻²¹ of the sum's 1/6
        let u = -z;
        let p = SERIES3
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |p, &c| p * u + c);
        u * u * u * p
    } else if z.re > DECAYED {
        // |e^{−z}| < e^{−40} ≈ 4·10⁻¹⁸: below half an ulp of the polynomial part's −1, so
        // dropping it changes nothing but the cost of a complex exponential
        z - 1.0 - 0.5 * z * z
    } else {
        (-z).exp() - 1.0 + z - 0.5 * z * z
    }
}

/// `1/(j+3)!` for `j = 0 … 15`: the series of [`exp_tail3_c`] for `|z| < 1/2`.
const SERIES3: [f64; 16] = {
    let mut c = [0.0; 16];
    let mut f = 6.0; // 3!
    let mut j = 0;
    while j < 16 {
        c[j] = 1.0 / f;
        f *= (j + 4) as f64;
        j += 1;
    }
    c
};

/// `Re z` beyond which [`exp_tail3_c`]'s `e^{−z}` is below the rounding of its other terms.
const DECAYED: f64 = 40.0;

/// Decimated white's finite-support part: `−V(d)/2 + dτ₀/2 − τ₀² Σ_k k r_k` for
/// `d = 0 … M` (zero beyond: there `V` is linear, `dτ₀ − 2τ₀² Σ k r_k`).
fn decimated_local(r: &[f64], tau0: f64) -> Vec<f64> {
    let big_m = r.len() - 1;
    let s1: f64 = (1..r.len()).map(|k| k as f64 * r[k]).sum();
    let v = |n: usize| -> f64 {
        let nf = n as f64;
        let mut acc = nf * r[0];
        for (k, rk) in r.iter().enumerate().take(n).skip(1) {
            acc += 2.0 * (nf - k as f64) * rk;
        }
        tau0 * tau0 * acc
    };
    (0..=big_m)
        .map(|d| -0.5 * v(d) + 0.5 * d as f64 * tau0 - tau0 * tau0 * s1)
        .collect()
}

/// `Σ_i a_i² K(0) + 2 Σ_{i<j} a_i a_j K(t_i − t_j)` for points `(t_i, a_i)` (t in samples).
fn quad(cov: &PhaseCov, pts: &[(i64, f64)], k: &impl Fn(&PhaseCov, i64) -> f64) -> f64 {
    let mut acc = 0.0;
    for (i, &(ti, ai)) in pts.iter().enumerate() {
        acc += ai * ai * k(cov, 0);
        for &(tj, aj) in &pts[i + 1..] {
            acc += 2.0 * ai * aj * k(cov, ti - tj);
        }
    }
    acc
}

/// `E[D²]` of the second difference at lag m, times τ₀² (so that `/τ²` gives AVAR).
fn avar_lin(cov: &PhaseCov, m: usize) -> f64 {
    let m = m as i64;
    quad(cov, &[(0, 1.0), (m, -2.0), (2 * m, 1.0)], &PhaseCov::at) / 2.0
}

/// `E[third difference²]/6` (HVAR · τ²).
fn hvar_lin(cov: &PhaseCov, m: usize) -> f64 {
    let m = m as i64;
    quad(
        cov,
        &[(0, -1.0), (m, 3.0), (2 * m, -3.0), (3 * m, 1.0)],
        &PhaseCov::at,
    ) / 6.0
}

/// `γ(k) = E[D₀ D_k]` of second differences at lag m, with `K` given by `k`.
fn gamma(cov: &PhaseCov, m: i64, kk: i64, k: &impl Fn(&PhaseCov, i64) -> f64) -> f64 {
    6.0 * k(cov, kk) - 4.0 * (k(cov, kk + m) + k(cov, kk - m))
        + k(cov, kk + 2 * m)
        + k(cov, kk - 2 * m)
}

/// `E[S²]/(2m²)` (MVAR · τ²): `E[S²] = m γ(0) + 2 Σ_{k=1}^{m−1} (m − k) γ(k)`.
fn mvar_lin(cov: &PhaseCov, m: usize) -> f64 {
    let mi = m as i64;
    let mf = m as f64;
    let e = if m <= DIRECT {
        // every lag of γ(k), k < m, is below 3m: one table ([`PhaseCov::table`])
        let lags = cov.table(3 * m);
        let at = |_: &PhaseCov, d: i64| lags[d.unsigned_abs() as usize];
        let tail: f64 = (1..mi)
            .map(|k| (mf - k as f64) * gamma(cov, mi, k, &at))
            .sum();
        mf * gamma(cov, mi, 0, &at) + 2.0 * tail
    } else {
        // smooth part by quadrature (γ is smooth on (0, m): the lags k, m − k, m + k, 2m ± k
        // vanish only at the ends), finite-support part where it is non-zero
        let g = |k: f64| {
            let s = |d: f64| cov.smooth(d);
            (mf - k)
                * (6.0 * s(k) - 4.0 * (s(k + mf) + s(mf - k)) + s(k + 2.0 * mf) + s(2.0 * mf - k))
        };
        let g0 = 6.0 * cov.smooth(0.0) - 8.0 * cov.smooth(mf) + 2.0 * cov.smooth(2.0 * mf);
        let mut e = mf * g0 + 2.0 * sum_smooth(&g, 1, mi - 1);
        if let Some(reach) = cov.local_reach() {
            let reach = reach as i64;
            let lg = |k: i64| gamma(cov, mi, k, &PhaseCov::local_at);
            e += mf * lg(0);
            let mut ks: Vec<i64> = (1..=reach.min(mi - 1))
                .chain((mi - reach).max(1)..mi)
                .collect();
            ks.sort_unstable();
            ks.dedup();
            e += 2.0 * ks.iter().map(|&k| (mf - k as f64) * lg(k)).sum::<f64>();
        }
        e
    };
    e / (2.0 * mf * mf)
}

/// The end term at centre `c` (`2θ₀ − θ_{m−c} − 2θ_c + θ_{c+m}`), with `K` given by `k`.
fn edge(cov: &PhaseCov, m: i64, c: i64, k: &impl Fn(&PhaseCov, i64) -> f64) -> f64 {
    quad(cov, &[(0, 2.0), (m - c, -1.0), (c, -2.0), (c + m, 1.0)], k)
}

/// TOTVAR · τ² over `np` phase points (module docs).
fn totvar_lin(cov: &PhaseCov, m: usize, np: usize) -> f64 {
    let mi = m as i64;
    let mf = m as f64;
    let interior = (np - 2 * m) as f64 * 2.0 * avar_lin(cov, m);
    let edges = if m <= DIRECT {
        // every lag of the end terms is below 2m: one table ([`PhaseCov::table`])
        let lags = cov.table(2 * m);
        let k = |_: &PhaseCov, d: i64| lags[d.unsigned_abs() as usize];
        (1..mi).map(|c| edge(cov, mi, c, &k)).sum::<f64>()
    } else {
        let s = |d: f64| cov.smooth(d);
        // the smooth end term at a real centre c (the same pairs as `edge`)
        let g = |c: f64| {
            10.0 * s(0.0) - 4.0 * s(mf - c) - 8.0 * s(c)
                + 4.0 * s(c + mf)
                + 4.0 * s((mf - 2.0 * c).abs())
                - 2.0 * s(2.0 * c)
                - 4.0 * s(mf)
        };
        // |m − 2c| has its kink at c = m/2: two smooth pieces
        let half = mi / 2;
        let mut e = sum_smooth(&g, 1, half) + sum_smooth(&g, half + 1, mi - 1);
        if let Some(reach) = cov.local_reach() {
            let reach = reach as i64;
            let mut cs: Vec<i64> = (1..=reach)
                .chain((mi - reach).max(1)..mi)
                .chain((half - reach).max(1)..=(half + reach + 1).min(mi - 1))
                .collect();
            cs.sort_unstable();
            cs.dedup();
            // every centre carries the diagonal 10 K_local(0); the pairs only where a lag is short
            let diag = 10.0 * cov.local_at(0);
            e += (mi - 1) as f64 * diag;
            e += cs
                .iter()
                .map(|&c| edge(cov, mi, c, &PhaseCov::local_at) - diag)
                .sum::<f64>();
        }
        e
    };
    (interior + 2.0 * edges) / (2.0 * (np - 2) as f64)
}

/// Gauss–Legendre nodes and weights on [−1, 1] (12 points).
fn nodes() -> &'static (Vec<f64>, Vec<f64>) {
    static GL: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
    GL.get_or_init(|| crate::drift::laws::gauss_legendre(12))
}

/// `Σ_{k=a}^{b} g(k)` for `g` smooth on `[a, b]`: directly when short, else `∫_a^b g` on panels
/// of width 1, 1, 2, 4, … from each end plus the Euler–Maclaurin terms
/// `(g(a) + g(b))/2 + (g'(b) − g'(a))/12` (one-sided differences of `g` at the ends).
fn sum_smooth(g: &impl Fn(f64) -> f64, a: i64, b: i64) -> f64 {
    if b < a {
        return 0.0;
    }
    if ((b - a) as usize) < DIRECT {
        return (a..=b).map(|k| g(k as f64)).sum();
    }
    // the ends directly (where the lags are short and a resonance or Gauss–Markov term still
    // has structure on the scale of samples), the smooth middle by quadrature
    let h = (DIRECT / 2) as i64;
    let ends: f64 = (a..a + h).chain(b - h + 1..=b).map(|k| g(k as f64)).sum();
    ends + integrate_em(g, a + h, b - h)
}

/// `Σ_{k=a}^{b} g(k)` by the graded quadrature and the Euler–Maclaurin end terms (see
/// [`sum_smooth`]).
fn integrate_em(g: &impl Fn(f64) -> f64, a: i64, b: i64) -> f64 {
    let (af, bf) = (a as f64, b as f64);
    let mid = 0.5 * (af + bf);
    let (x, w) = nodes();
    let panel = |lo: f64, hi: f64| -> f64 {
        let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        x.iter()
            .zip(w)
            .map(|(xi, wi)| wi * g(c + h * xi))
            .sum::<f64>()
            * h
    };
    let mut integral = 0.0;
    for (from, dir) in [(af, 1.0), (bf, -1.0)] {
        let (mut lo, mut width) = (0.0f64, 1.0f64);
        let half = (mid - af).abs();
        while lo < half {
            let hi = (lo + width).min(half);
            let (p, q) = (from + dir * lo, from + dir * hi);
            integral += panel(p.min(q), p.max(q));
            lo = hi;
            if lo >= 2.0 {
                width *= 2.0;
            }
        }
    }
    let d_a = (-3.0 * g(af) + 4.0 * g(af + 1.0) - g(af + 2.0)) / 2.0;
    let d_b = (3.0 * g(bf) - 4.0 * g(bf - 1.0) + g(bf - 2.0)) / 2.0;
    integral + 0.5 * (g(af) + g(bf)) + (d_b - d_a) / 12.0
}

/// The ramp `t` (unit R): phase `t²/2`, deterministic.
fn ramp(resp: Response, m: usize, tau0: f64, l: usize) -> f64 {
    let tau = m as f64 * tau0;
    match resp {
        Response::Avar | Response::Mvar => 0.5 * tau * tau,
        Response::Tvar => tau.powi(4) / 6.0,
        Response::Hvar => 0.0,
        // by total_window_response / theo1_response
        Response::Mtotvar
        | Response::Ttotvar
        | Response::Htotvar
        | Response::Theo1
        | Response::Theoh => f64::NAN,
        Response::Totvar => {
            // interior: (τ²)² each; end term at centre c: (c(2m − c) τ₀²)², summed in closed form
            let (mf, np) = (m as f64, (l + 1) as f64);
            let n = mf - 1.0;
            let s2 = n * (n + 1.0) * (2.0 * n + 1.0) / 6.0;
            let s3 = (n * (n + 1.0) / 2.0).powi(2);
            let s4 = n * (n + 1.0) * (2.0 * n + 1.0) * (3.0 * n * n + 3.0 * n - 1.0) / 30.0;
            let edges = 4.0 * mf * mf * s2 - 4.0 * mf * s3 + s4;
            let t04 = tau0.powi(4);
            ((np - 2.0 * mf) * mf.powi(4) * t04 + 2.0 * edges * t04)
                / (2.0 * tau * tau * (np - 2.0))
        }
    }
}

/// `Σ_{c=1}^{n} cos(α + βc)` (geometric; directly where `sin(β/2)` vanishes).
fn sum_cos(alpha: f64, beta: f64, n: i64) -> f64 {
    if n <= 0 {
        return 0.0;
    }
    let sb = (0.5 * beta).sin();
    if sb.abs() < 1e-9 {
        return (1..=n).map(|c| (alpha + beta * c as f64).cos()).sum();
    }
    let nf = n as f64;
    (0.5 * nf * beta).sin() * (alpha + 0.5 * (nf + 1.0) * beta).cos() / sb
}

/// The sinusoid of unit peak amplitude at `f0` Hz, random phase: `K(t) = cos(ωt)/(2ω²)`.
fn sinusoid(resp: Response, m: usize, tau0: f64, l: usize, f0: f64) -> f64 {
    if !(f0.is_finite() && f0 > 0.0) {
        return 0.0;
    }
    let tau = m as f64 * tau0;
    let x = PI * f0 * tau;
    match resp {
        Response::Avar => sinusoid_shape(tau, f0),
        Response::Mtotvar
        | Response::Ttotvar
        | Response::Htotvar
        | Response::Theo1
        | Response::Theoh => f64::NAN, // by total_window_response / theo1_response
        Response::Hvar => {
            if x.abs() < 1e-8 {
                return 0.0;
            }
            4.0 / 3.0 * x.sin().powi(6) / (x * x)
        }
        Response::Mvar | Response::Tvar => {
            let y = x / m as f64;
            let v = if y.sin().abs() < 1e-300 {
                0.0
            } else {
                x.sin().powi(6) / (x * x * (m as f64).powi(2) * y.sin().powi(2))
            };
            if resp == Response::Tvar {
                v * tau * tau / 3.0
            } else {
                v
            }
        }
        Response::Totvar => {
            let w = 2.0 * PI * f0 * tau0; // ω per sample
            let k = |d: f64| (w * d).cos() / (2.0 * (2.0 * PI * f0).powi(2));
            let (mi, mf) = (m as i64, m as f64);
            let n = mi - 1;
            let c0 = 1.0 / (2.0 * (2.0 * PI * f0).powi(2));
            // Σ_c of the pairs of the end term (`edge`), each cos(w·(α + βc)) summed in closed form
            let sc = |alpha: f64, beta: f64| c0 * sum_cos(w * alpha, w * beta, n);
            let edges = 10.0 * k(0.0) * n as f64 - 4.0 * sc(mf, -1.0) - 8.0 * sc(0.0, 1.0)
                + 4.0 * sc(mf, 1.0)
                + 4.0 * sc(mf, -2.0)
                - 2.0 * sc(0.0, 2.0)
                - 4.0 * k(mf) * n as f64;
            let d2 = 6.0 * k(0.0) - 8.0 * k(mf) + 2.0 * k(2.0 * mf);
            let np = (l + 1) as f64;
            ((np - 2.0 * mf) * d2 + 2.0 * edges) / (2.0 * tau * tau * (np - 2.0))
        }
    }
}

/// An Allan curve with its longest τ taken from another estimator of the same record
/// ([`merge_long_tau`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// τ (s), ascending.
    pub tau: Vec<f64>,
    /// The variance of each point (its estimator's).
    pub avar: Vec<f64>,
    /// The estimator of each point.
    pub stats: Vec<CurveStat>,
    /// τ (s) from which the long-τ estimator's points are used (NaN: none used).
    pub from_tau: f64,
    /// Allan points replaced by the long-τ estimator's at the same τ.
    pub n_replaced: usize,
    /// Long-τ points beyond the Allan curve's last τ.
    pub n_added: usize,
}

/// The Allan curve `a` = (τ, variance, EDF) with its long-τ end from curve `b` of estimator
/// `b_stat` (TOTDEV; TheoH when the family has it): from the start of the last run of common τ
/// at which `b`'s EDF exceeds `a`'s (or, without one, where `b` reaches past `a`'s last τ) every
/// point is `b`'s (docs/theory.md §18.10). Points match by τ to 1e-9 relative; NaN EDFs never
/// count as larger.
///
/// # Errors
/// `InvalidParameter` for arrays of unequal lengths, an Allan `b`, a `b` without a response,
/// or non-ascending τ.
pub fn merge_long_tau(
    a: (&[f64], &[f64], &[f64]),
    b: (&[f64], &[f64], &[f64]),
    b_stat: CurveStat,
) -> Result<Merged> {
    let bad = |message: String| AllanError::InvalidParameter {
        name: "long_tau",
        message,
    };
    if a.0.len() != a.1.len()
        || a.0.len() != a.2.len()
        || b.0.len() != b.1.len()
        || b.0.len() != b.2.len()
    {
        return Err(bad(
            "must give τ, variance and EDF of equal lengths for each curve".into(),
        ));
    }
    if b_stat == CurveStat::Allan {
        return Err(bad(
            "must be a curve of another estimator than the Allan variance (e.g. 'totdev')".into(),
        ));
    }
    b_stat.response()?;
    let ascending = |t: &[f64]| t.windows(2).all(|w| w[0] < w[1]);
    if !ascending(a.0) || !ascending(b.0) {
        return Err(bad("must give τ in ascending order".into()));
    }
    let a_last = a.0.last().copied().unwrap_or(f64::NEG_INFINITY);
    let same = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs();
    // the common τ (b index, a index), ascending; the switch is the start of the last run of
    // common τ where b's EDF is larger (at m = 1 TOTDEV is OADEV, and the EDF formulas of the
    // two can disagree spuriously at short τ), else b's first τ past a's last
    let common: Vec<(usize, usize)> = (0..b.0.len())
        .filter_map(|i| a.0.iter().position(|&ta| same(ta, b.0[i])).map(|j| (i, j)))
        .collect();
    let run = common
        .iter()
        .rev()
        .take_while(|&&(i, j)| b.2[i] > a.2[j])
        .last()
        .map(|&(i, _)| b.0[i]);
    let beyond = b.0.iter().copied().find(|&t| t > a_last * (1.0 + 1e-9));
    let from_tau = run.or(beyond).unwrap_or(f64::NAN);
    let mut out = Merged {
        tau: Vec::new(),
        avar: Vec::new(),
        stats: Vec::new(),
        from_tau,
        n_replaced: 0,
        n_added: 0,
    };
    let switch = |t: f64| from_tau.is_finite() && t >= from_tau * (1.0 - 1e-9);
    for (&t, &v) in a.0.iter().zip(a.1) {
        if switch(t) {
            out.n_replaced += usize::from(b.0.iter().any(|&tb| same(tb, t)));
            if b.0.iter().any(|&tb| same(tb, t)) {
                continue;
            }
        }
        out.tau.push(t);
        out.avar.push(v);
        out.stats.push(CurveStat::Allan);
    }
    for (&t, &v) in b.0.iter().zip(b.1) {
        if switch(t) {
            out.n_added += usize::from(t > a_last * (1.0 + 1e-9));
            out.tau.push(t);
            out.avar.push(v);
            out.stats.push(b_stat);
        }
    }
    let mut order: Vec<usize> = (0..out.tau.len()).collect();
    order.sort_by(|&i, &j| out.tau[i].total_cmp(&out.tau[j]));
    out.tau = order.iter().map(|&i| out.tau[i]).collect();
    out.avar = order.iter().map(|&i| out.avar[i]).collect();
    out.stats = order.iter().map(|&i| out.stats[i]).collect();
    Ok(out)
}

/// The phase covariance of `kind` at the integer sample lags `0 ..= n` (the sinusoid's
/// `cos(ωt)/(2ω²)` included), or None for the ramp (deterministic) and for a term without one
/// (zero response).
fn lag_table(
    kind: TermKind,
    theta: f64,
    theta2: f64,
    tau0: f64,
    n: usize,
) -> Option<windows::Lags> {
    if kind == TermKind::Sinusoid {
        if !(theta.is_finite() && theta > 0.0) {
            return None;
        }
        let w = 2.0 * PI * theta;
        return Some(windows::Lags::new(n, |d| {
            (w * d as f64 * tau0).cos() / (2.0 * w * w)
        }));
    }
    let cov = PhaseCov::of(kind, theta, theta2, tau0)?;
    Some(windows::Lags::from_values(cov.table(n)))
}

/// MTOTVAR, TTOTVAR or HTOTVAR of `kind` at `τ = mτ₀` ([`windows`]); NaN for `m < 1`.
fn total_window_response(
    kind: TermKind,
    resp: Response,
    tau: f64,
    theta: f64,
    theta2: f64,
    rec: &Record,
) -> f64 {
    let tau0 = rec.tau0;
    let m = (tau / tau0).round().max(1.0) as usize;
    let tau = m as f64 * tau0;
    let mf = m as f64;
    if resp == Response::Htotvar && m == 1 {
        return kind.response(Response::Hvar, tau, theta, theta2, rec);
    }
    let v = if kind == TermKind::Ramp {
        // unit R: phase (kτ₀)²/2; HTOT's detrend removes the linear rate exactly
        if resp == Response::Htotvar {
            0.0
        } else {
            windows::mtot_ramp(m) * tau0.powi(4) / (12.0 * mf.powi(3) * tau * tau)
        }
    } else {
        let Some(lags) = lag_table(kind, theta, theta2, tau0, 3 * m + 3) else {
            return 0.0;
        };
        if resp == Response::Htotvar {
            windows::htot_sum(&lags, m) / (36.0 * mf.powi(3) * tau0 * tau0)
        } else {
            windows::mtot_sum(&lags, m) / (12.0 * mf.powi(3) * tau * tau)
        }
    };
    let v = v.max(0.0);
    if resp == Response::Ttotvar {
        v * tau * tau / 3.0
    } else {
        v
    }
}

/// Theo1 (or TheoH) of `kind` at `tau` s: TheoH is AVAR for `τ ≤ ⌊L/10⌋τ₀`; Theo1 is at
/// `τ = 0.75 m τ₀` (`m` even, NaN otherwise), the exact expectation of the statistic **without**
/// Howe's bias factor ([`windows`]). The estimator multiplies each point by the factor of the
/// noise type it identifies there, which at TheoH's longest τ (fewer than 8 windows) is often
/// carried from a shorter τ; the model is therefore compared with the points with that factor
/// divided out again ([`theo_uncorrected`], docs/theory.md §18.12).
fn theo1_response(
    kind: TermKind,
    resp: Response,
    tau: f64,
    theta: f64,
    theta2: f64,
    rec: &Record,
) -> f64 {
    let tau0 = rec.tau0;
    if resp == Response::Theoh {
        let l = rec.n_rate_samples;
        if l < 10 {
            return f64::NAN;
        }
        if tau <= (l / 10) as f64 * tau0 * (1.0 + 1e-9) {
            return kind.shape(tau, theta, theta2);
        }
    }
    let m = (tau / (0.75 * tau0)).round() as usize;
    if m < 2 || m % 2 == 1 {
        return f64::NAN;
    }
    let raw_sum = if kind == TermKind::Ramp {
        windows::theo1_ramp(m) * tau0.powi(4)
    } else {
        let Some(lags) = lag_table(kind, theta, theta2, tau0, m + 1) else {
            return 0.0;
        };
        windows::theo1_sum(&lags, m)
    };
    raw_sum.max(0.0) / (0.75 * (m * m) as f64 * tau0 * tau0)
}

/// The points of a Theo1 or TheoH curve (`avar` at `tau` s, the noise exponent `alpha` the
/// estimator identified at each) with the bias factor divided out of the Theo1 points: what
/// [`Response::Theo1`] / [`Response::Theoh`] predict. The factor is Howe's for the noise type
/// `alpha` (docs/theory.md §18.6), or the record's ThêoBR factor `kappa` when the curve was
/// computed with it (§18.16). Other estimators' points are returned as they are.
pub fn theo_uncorrected(
    stat: CurveStat,
    tau: &[f64],
    avar: &[f64],
    alpha: &[i32],
    rec: &Record,
    kappa: Option<f64>,
) -> Vec<f64> {
    let CurveStat::Family(s) = stat else {
        return avar.to_vec();
    };
    if !s.is_theo() {
        return avar.to_vec();
    }
    let l = rec.n_rate_samples;
    tau.iter()
        .zip(avar)
        .zip(alpha.iter().map(Some).chain(std::iter::repeat(None)))
        .map(|((&t, &v), a)| {
            let theo_part = s == Statistic::Theo1 || t > (l / 10) as f64 * rec.tau0 * (1.0 + 1e-9);
            match (theo_part, kappa, a) {
                (false, _, _) => v,
                (true, Some(k), _) => v / k,
                (true, None, Some(&a)) => v / theo::theo1_bias(a, t / rec.tau0),
                (true, None, None) => f64::NAN,
            }
        })
        .collect()
}

mod windows;

#[cfg(test)]
mod tests;
