//! The sensor's sampling chain seen in its samples: the lag-1 and lag-2 autocorrelation of a
//! record, and the internal filters that explain them (docs/theory.md §2.9).
//!
//! A sensor that averages internally and is read as point samples every `τ₀` gives samples
//! whose white part is correlated: with `h` the filter's impulse response and
//! `R(t) = ∫ h(s) h(s + t) ds` its autocorrelation, the samples' autocorrelation at lag `k` is
//! `ρ_k = R(kτ₀)/R(0)` (plus what slower noise adds, small over a short block). Four families:
//!
//! | filter | parameter | `ρ(t)` |
//! |---|---|---|
//! | moving average of span `W` | `W` | `max(0, 1 − |t|/W)` |
//! | Bartlett (two moving averages of `W/2`) | `W` | `M₄(t/a)/M₄(0)`, `a = W/2` |
//! | first-order low-pass | `T` | `e^{−|t|/T}` |
//! | second-order (two first-order) | `T` | `(1 + |t|/T) e^{−|t|/T}` |
//!
//! with `M₄` the cubic B-spline `M₄(u) = 2/3 − u² + |u|³/2` for `|u| ≤ 1`, `(2 − |u|)³/6` for
//! `1 ≤ |u| ≤ 2`, 0 beyond. Each family's parameter is solved from `ρ₁` (each `ρ₁(param)` is
//! monotone) and its `ρ₂` predicted; a family is consistent with the record when the measured
//! `ρ₂` lies within 3σ of that prediction (`σ ≈ 1/√n`, Bartlett's formula for the lags of a
//! short-correlated series). A moving average and a Bartlett filter shorter than `2τ₀` both leave
//! `ρ₂ = 0`: from point samples they are indistinguishable (the samples form the same MA(1)
//! process), and the density they imply is the same.
//!
//! **The autocorrelation.** The record is cut into blocks of `B` samples, each with its mean
//! removed (so a bias wander or a rate random walk does not leak into the lags), and
//! `ρ̂_k = Σ y_t y_{t+k} / Σ y_t²` over the pairs inside a block. Removing the mean biases every
//! lag by `−S/B` where `S = 1 + 2Σ_k ρ_k` (the long-run variance over the lag-0 variance); the
//! estimate is corrected to first order: `ρ_k = ρ̂_k + S/B`, with `S` from the corrected lags.

use crate::error::{AllanError, Result};

/// Default block length of [`autocorrelation`].
pub const BLOCK: usize = 4096;

/// The autocorrelation at lags `0..=max_lag` of a record (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Autocorrelation {
    /// `ρ_k`, `k = 0..=max_lag` (`ρ₀ = 1`), bias-corrected.
    pub rho: Vec<f64>,
    /// One-sigma uncertainty of each `ρ_k`, `1/√n` (n the pairs counted).
    pub sigma: f64,
    /// Samples counted (whole blocks).
    pub n: usize,
    /// Block length used.
    pub block: usize,
}

/// Autocorrelation of `x` at lags `0..=max_lag` over blocks of `block` samples (module docs).
///
/// # Errors
/// `InvalidParameter` when `max_lag` is 0 or not below `block/4`, or `x` holds fewer than two
/// blocks; `NonFinite` for a NaN or infinite sample; `InvalidParameter` for a constant record.
pub fn autocorrelation(x: &[f64], max_lag: usize, block: usize) -> Result<Autocorrelation> {
    if max_lag == 0 || 4 * max_lag >= block {
        return Err(AllanError::InvalidParameter {
            name: "max_lag",
            message: format!(
                "must be at least 1 and below block/4 ({}), got {max_lag}",
                block / 4
            ),
        });
    }
    let n_blocks = x.len() / block;
    if n_blocks < 2 {
        return Err(AllanError::InvalidParameter {
            name: "x",
            message: format!(
                "needs at least two blocks of {block} samples for its autocorrelation, got {} samples",
                x.len()
            ),
        });
    }
    let bad = x.iter().filter(|v| !v.is_finite()).count();
    crate::error::found_non_finite(bad, x.iter().position(|v| !v.is_finite()).map(|i| (i, 0)))?;
    let mut sums = vec![0.0; max_lag + 1];
    let mut y = vec![0.0; block];
    for b in x.chunks_exact(block) {
        let mean = crate::sum::sum(b.iter().copied()) / block as f64;
        for (o, v) in y.iter_mut().zip(b) {
            *o = v - mean;
        }
        for (k, s) in sums.iter_mut().enumerate() {
            *s += y[..block - k]
                .iter()
                .zip(&y[k..])
                .map(|(a, c)| a * c)
                .sum::<f64>();
        }
    }
    if sums[0] <= 0.0 {
        return Err(AllanError::InvalidParameter {
            name: "x",
            message: "is constant within every block: it has no autocorrelation".into(),
        });
    }
    let n = n_blocks * block;
    // Each lag's mean product, over its own pair count, against lag 0's.
    let c0 = sums[0] / n as f64;
    let raw: Vec<f64> = (0..=max_lag)
        .map(|k| sums[k] / (n_blocks * (block - k)) as f64 / c0)
        .collect();
    // Block-mean bias: E ρ̂_k ≈ ρ_k − S/B, S = 1 + 2 Σ ρ_k (iterated twice from the raw lags).
    let mut rho = raw.clone();
    for _ in 0..2 {
        let s = 1.0 + 2.0 * rho[1..].iter().sum::<f64>();
        for k in 1..=max_lag {
            rho[k] = raw[k] + s / block as f64;
        }
    }
    rho[0] = 1.0;
    Ok(Autocorrelation {
        rho,
        sigma: 1.0 / (n as f64).sqrt(),
        n,
        block,
    })
}

/// The internal filter families of the module table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// One moving average of span `W`.
    MovingAverage,
    /// Two cascaded moving averages of `W/2` (a triangular, Bartlett window of span `W`).
    Bartlett,
    /// A first-order low-pass of time constant `T`.
    FirstOrder,
    /// Two cascaded first-order low-passes of time constant `T`.
    SecondOrder,
}

impl Family {
    /// Every family, in the module table's order.
    pub const ALL: [Family; 4] = [
        Family::MovingAverage,
        Family::Bartlett,
        Family::FirstOrder,
        Family::SecondOrder,
    ];

    /// Its name (as the Python side reports it).
    pub fn name(self) -> &'static str {
        match self {
            Family::MovingAverage => "moving_average",
            Family::Bartlett => "bartlett",
            Family::FirstOrder => "first_order",
            Family::SecondOrder => "second_order",
        }
    }

    /// `ρ(t)` at `t ≥ 0` for the parameter `p` (span `W` or time constant `T`, s).
    pub fn rho(self, t: f64, p: f64) -> f64 {
        let t = t.abs();
        match self {
            Family::MovingAverage => (1.0 - t / p).max(0.0),
            Family::Bartlett => {
                let u = t / (p / 2.0);
                let m4 = if u <= 1.0 {
                    2.0 / 3.0 - u * u + u * u * u / 2.0
                } else if u <= 2.0 {
                    (2.0 - u).powi(3) / 6.0
                } else {
                    0.0
                };
                m4 / (2.0 / 3.0)
            }
            Family::FirstOrder => (-t / p).exp(),
            Family::SecondOrder => (1.0 + t / p) * (-t / p).exp(),
        }
    }

    /// The parameter whose `ρ(τ₀)` is `rho1` (bisection in `ln p`; `ρ(τ₀)` rises with `p`),
    /// or None outside `(0, 1)`.
    pub fn solve(self, tau0: f64, rho1: f64) -> Option<f64> {
        if !(rho1 > 0.0 && rho1 < 1.0) {
            return None;
        }
        let (mut lo, mut hi) = ((tau0 * 1e-3).ln(), (tau0 * 1e6).ln());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.rho(tau0, mid.exp()) < rho1 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some((0.5 * (lo + hi)).exp())
    }
}

/// One family's reading of a record's lag-1 and lag-2 autocorrelation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyFit {
    /// The family.
    pub family: Family,
    /// Its parameter from `ρ₁`: span `W` (averages) or time constant `T` (low-passes), s.
    pub param_s: f64,
    /// The `ρ₂` it predicts.
    pub rho2: f64,
    /// `(ρ₂ measured − predicted)/σ`.
    pub z: f64,
}

/// Each family's fit to `rho1`, `rho2` (measured, `sigma` each) at the sample interval `tau0`
/// (module docs); empty when `rho1` is not positive.
pub fn identify(rho1: f64, rho2: f64, sigma: f64, tau0: f64) -> Vec<FamilyFit> {
    Family::ALL
        .iter()
        .filter_map(|&family| {
            let p = family.solve(tau0, rho1)?;
            let pred = family.rho(2.0 * tau0, p);
            Some(FamilyFit {
                family,
                param_s: p,
                rho2: pred,
                z: (rho2 - pred) / sigma,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::white;

    /// Independent generator: white noise at `up`× the output rate through `taps` (an FIR at the
    /// internal rate), read every `up`-th sample (point samples).
    fn point_sampled(taps: &[f64], up: usize, n: usize, seed: u64) -> Vec<f64> {
        let e = white(n * up + taps.len(), seed);
        (0..n)
            .map(|i| {
                let t = i * up + taps.len();
                taps.iter().enumerate().map(|(j, h)| h * e[t - j]).sum()
            })
            .collect()
    }

    #[test]
    fn white_noise_has_no_lag_correlation() {
        let x = white(400_000, 1);
        let a = autocorrelation(&x, 3, BLOCK).unwrap();
        for k in 1..=3 {
            assert!(a.rho[k].abs() < 4.0 * a.sigma, "{k}: {}", a.rho[k]);
        }
        assert!(identify(a.rho[1], a.rho[2], a.sigma, 0.01).len() <= 4);
    }

    #[test]
    fn a_point_sampled_bartlett_average_is_read_back() {
        // Two cascaded 8-tap averages at 819.2 Hz, read at 102.4 Hz (every 8th sample): a
        // triangle of 15 taps, span W = 16/819.2 s = 19.5 ms, τ₀ = 9.77 ms.
        let box8 = [1.0 / 8.0; 8];
        let mut tri = vec![0.0; 15];
        for (i, a) in box8.iter().enumerate() {
            for (j, b) in box8.iter().enumerate() {
                tri[i + j] += a * b;
            }
        }
        let (fs_in, up) = (819.2, 8);
        let x = point_sampled(&tri, up, 600_000, 2);
        let a = autocorrelation(&x, 3, BLOCK).unwrap();
        let tau0 = up as f64 / fs_in;
        // The exact discrete lag-1 correlation of the taps: Σ h_j h_{j+8} / Σ h_j².
        let r = |k: usize| -> f64 { (0..tri.len() - k).map(|j| tri[j] * tri[j + k]).sum() };
        let rho1 = r(8) / r(0);
        assert!(
            (a.rho[1] - rho1).abs() < 4.0 * a.sigma,
            "{} vs {rho1}",
            a.rho[1]
        );
        assert!(a.rho[2].abs() < 4.0 * a.sigma, "{}", a.rho[2]);
        let fits = identify(a.rho[1], a.rho[2], a.sigma, tau0);
        let bart = fits.iter().find(|f| f.family == Family::Bartlett).unwrap();
        // The continuous triangle of span 16/819.2 s approximates the 15 discrete taps.
        assert!(
            (bart.param_s / (16.0 / fs_in) - 1.0).abs() < 0.05,
            "{bart:?}"
        );
        assert!(bart.z.abs() < 3.0);
        let first = fits
            .iter()
            .find(|f| f.family == Family::FirstOrder)
            .unwrap();
        assert!(
            first.z < -3.0,
            "a first-order low-pass would leave lag 2 at ρ₁²: {first:?}"
        );
    }

    #[test]
    fn a_first_order_low_pass_is_told_from_an_average() {
        // y_t = α y_{t−1} + (1 − α) e_t at 1 kHz (T = −1 ms/ln α), read every 10th sample.
        let (alpha, up, n) = (0.99f64, 10usize, 400_000usize);
        let e = white(n * up, 3);
        let mut y = 0.0;
        let mut x = Vec::with_capacity(n);
        for (t, v) in e.iter().enumerate() {
            y = alpha * y + (1.0 - alpha) * v;
            if t % up == up - 1 {
                x.push(y);
            }
        }
        let a = autocorrelation(&x, 3, BLOCK).unwrap();
        let tau0 = up as f64 * 1e-3;
        let t_true = -1e-3 / alpha.ln();
        let fits = identify(a.rho[1], a.rho[2], a.sigma, tau0);
        let first = fits
            .iter()
            .find(|f| f.family == Family::FirstOrder)
            .unwrap();
        assert!(
            (first.param_s / t_true - 1.0).abs() < 0.03,
            "{first:?} vs {t_true}"
        );
        assert!(first.z.abs() < 3.0, "{first:?}");
        for f in fits.iter().filter(|f| f.family != Family::FirstOrder) {
            assert!(f.z.abs() > 3.0, "{f:?} should not fit");
        }
    }

    #[test]
    fn the_block_mean_bias_is_corrected_on_a_slow_walk_plus_white() {
        // White noise plus a random walk of 1e-3 of its σ per step (4× the ADIS16405 gyro's
        // K/(N·fs) = 2.3e-4): the walk moves the block means; what it leaves inside a block,
        // (1e-3)²·B/6 = 7e-4 of the variance, stays below the lags' 4σ.
        let e = white(300_000, 4);
        let w = white(300_000, 5);
        let mut s = 0.0;
        let x: Vec<f64> = e
            .iter()
            .zip(&w)
            .map(|(a, b)| {
                s += 1e-3 * b;
                a + s
            })
            .collect();
        let a = autocorrelation(&x, 2, BLOCK).unwrap();
        assert!(
            a.rho[1].abs() < 4.0 * a.sigma && a.rho[2].abs() < 4.0 * a.sigma,
            "{a:?}"
        );
    }

    #[test]
    fn the_families_solve_and_bad_input_is_refused() {
        for f in Family::ALL {
            let p = f.solve(0.01, 0.3).unwrap();
            assert!((f.rho(0.01, p) - 0.3).abs() < 1e-9, "{f:?}");
        }
        assert!(Family::Bartlett.solve(0.01, 0.0).is_none());
        assert!(autocorrelation(&[1.0; 100], 2, BLOCK).is_err());
        assert!(autocorrelation(&white(20_000, 1), 0, BLOCK).is_err());
        assert!(autocorrelation(&vec![1.0; 20_000], 2, BLOCK).is_err());
        let mut x = white(20_000, 1);
        x[7] = f64::NAN;
        assert!(autocorrelation(&x, 2, BLOCK).is_err());
    }
}
