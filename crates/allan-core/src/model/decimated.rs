//! White noise through a sensor's decimation filter, read as point samples: the
//! `decimated_white` term (docs/theory.md §2.8).
//!
//! Many MEMS IMUs sample internally far above their output rate, average with a decimation
//! filter and hand out the filtered value at each read (the ADIS16405: 819.2 Hz, a Bartlett
//! window of two cascaded 8-tap averages, registers read at 100 Hz). The output is then a
//! *point sample* of a low-passed signal, not the interval average IEEE 952 assumes: adjacent
//! samples are correlated (lag-1 autocorrelation +0.17…+0.31 on the ADIS16405) and the ADEV at
//! the first few τ falls below the white `N/√τ` line. The band-limited-white term (a
//! Gauss–Markov term of short Tc, interval-averaged) can only mimic that with a "corner" above
//! Nyquist. This term describes it directly.
//!
//! **Model.** White noise `w` of two-sided density `N₀²` through a triangular (Bartlett) kernel
//! `h` of total span `W` (two cascaded moving averages of `W/2`, `∫h = 1`; a sinc² or two-stage
//! CIC decimator), sampled every `τ₀`: `y_k = (h ∗ w)(kτ₀)`. The kernel's autocorrelation is the
//! cubic B-spline of knot spacing `c = W/2`,
//!
//! $$\rho(u) = \frac{1}{c} M_4\!\left(\frac{u}{c}\right),\quad M_4(x) = \begin{cases}
//!   \frac23 - x^2 + \frac{|x|^3}{2} & |x| \le 1\\ \frac{(2-|x|)^3}{6} & 1 \le |x| \le 2\\
//!   0 & \text{else}\end{cases}$$
//!
//! so the samples have the autocovariance `R_m = N₀² ρ(mτ₀)`, zero beyond `M = ⌊W/τ₀⌋` lags.
//! The term's coefficient is the density the *samples* carry at low frequency,
//! `N² = τ₀ Σ_m R_m` (their PSD is flat at `2N²` one-sided well below the filter: the level a
//! VIO filter must use, aliasing included). With `r_m = R_m / N²` the AVAR of the mean of `n`
//! consecutive samples (τ = nτ₀) is, exactly for any stationary sequence,
//!
//! $$\sigma^2(n\tau_0) = \frac{N^2}{n^2}\sum_{|k|<n} (n - |k|)\,(r_k - r_{n+k})
//!   = \frac{N^2}{n^2}\Big(\frac{n}{\tau_0} - 3\sum_{k=1}^{M} k\, r_k\Big)\quad (n > M)$$
//!
//! (the second form because `Σ_{|k|≤M} r_k = 1/τ₀`), which tends to `N²/τ`; its one-sided PSD
//! is the aliased `S(f) = 2N²τ₀ Σ_m r_m cos(2πfmτ₀)` for `f ≤ 1/(2τ₀)`. The kernel is continuous
//! (the internal rate taken as ≫ the output rate): a filter of `L` internal samples differs from
//! it by `O(1/L²)` in `r_m` (1.6 % for the ADIS16405's 8-sample stages). Left out: other filter
//! shapes (a single moving average, first/second-order low-pass, a sinc³ CIC) — a first-order
//! low-pass is what band-limited white describes.

/// Smallest and largest span `W/τ₀` the fit searches: below ½ the samples are nearly
/// uncorrelated (white), above 20 the filter shapes τ well beyond the first decade.
pub const SPAN_RANGE: (f64, f64) = (0.5, 20.0);

/// `M₄(x)`, the centred cubic B-spline (module formula).
fn bspline4(x: f64) -> f64 {
    let a = x.abs();
    if a <= 1.0 {
        2.0 / 3.0 - a * a + a * a * a / 2.0
    } else if a <= 2.0 {
        (2.0 - a).powi(3) / 6.0
    } else {
        0.0
    }
}

/// `r_m = R_m/N²` for `m = 0 … M` (1/s): the normalised autocovariance of the samples of a
/// span-`span` (s) filter read every `tau0` (s). Empty for bad arguments.
pub fn normalised_autocovariance(span: f64, tau0: f64) -> Vec<f64> {
    if !(span > 0.0 && tau0 > 0.0 && span.is_finite() && tau0.is_finite()) {
        return Vec::new();
    }
    let c = span / 2.0;
    let m_max = (span / tau0).floor() as usize;
    let rho: Vec<f64> = (0..=m_max)
        .map(|m| bspline4(m as f64 * tau0 / c) / c)
        .collect();
    let total = tau0 * (rho[0] + 2.0 * rho[1..].iter().sum::<f64>());
    rho.iter().map(|v| v / total).collect()
}

/// AVAR shape `σ²(τ)/N²` at `tau = nτ₀` (module formula; `n` rounded from `tau/tau0`, at least
/// 1). 0 for bad arguments.
pub fn decimated_white_shape(tau: f64, span: f64, tau0: f64) -> f64 {
    let r = normalised_autocovariance(span, tau0);
    if r.is_empty() || tau.is_nan() || tau <= 0.0 {
        return 0.0;
    }
    let n = (tau / tau0).round().max(1.0) as usize;
    let at = |k: usize| r.get(k).copied().unwrap_or(0.0);
    let nf = n as f64;
    let sum = if n > r.len() - 1 {
        let s1: f64 = (1..r.len()).map(|k| k as f64 * r[k]).sum();
        nf / tau0 - 3.0 * s1
    } else {
        let mut s = nf * (at(0) - at(n));
        for k in 1..n {
            s += 2.0 * (nf - k as f64) * at(k) - (nf - k as f64) * (at(n + k) + at(n - k));
        }
        s
    };
    (sum / (nf * nf)).max(0.0)
}

/// One-sided PSD per unit `N²` of the samples at `f` Hz (`f ≤ 1/(2τ₀)`; module formula).
pub fn decimated_white_psd(f: f64, span: f64, tau0: f64) -> f64 {
    let r = normalised_autocovariance(span, tau0);
    if r.is_empty() {
        return 0.0;
    }
    let w = 2.0 * std::f64::consts::PI * f * tau0;
    let s: f64 = r[0]
        + 2.0
            * r[1..]
                .iter()
                .enumerate()
                .map(|(i, v)| v * (w * (i + 1) as f64).cos())
                .sum::<f64>();
    2.0 * tau0 * s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent of the closed forms: the AVAR of `n`-sample means of the sequence whose
    /// autocovariance is `r`, from the variance of one mean and the covariance of two adjacent
    /// ones, each a double sum over the samples.
    fn brute(r: &[f64], n: usize) -> f64 {
        let cov = |i: i64, j: i64| {
            r.get((i - j).unsigned_abs() as usize)
                .copied()
                .unwrap_or(0.0)
        };
        let (mut var, mut cross) = (0.0, 0.0);
        for i in 0..n as i64 {
            for j in 0..n as i64 {
                var += cov(i, j);
                cross += cov(i, j + n as i64);
            }
        }
        (var - cross) / (n * n) as f64
    }

    #[test]
    fn the_shape_is_the_avar_of_means_and_tends_to_white() {
        for (span, tau0) in [(0.0183, 0.01), (0.005, 0.01), (0.1, 0.01), (0.03, 0.001)] {
            let r = normalised_autocovariance(span, tau0);
            assert!((tau0 * (r[0] + 2.0 * r[1..].iter().sum::<f64>()) - 1.0).abs() < 1e-12);
            for n in [1usize, 2, 3, 5, 17, 64, 200] {
                let got = decimated_white_shape(n as f64 * tau0, span, tau0);
                let want = brute(&r, n);
                assert!(
                    (got / want - 1.0).abs() < 1e-10,
                    "{span} {n}: {got} vs {want}"
                );
            }
            // far beyond the filter: white, N²/τ (the deficit falls as 1/n)
            let t = 1e6 * tau0;
            assert!((decimated_white_shape(t, span, tau0) * t - 1.0).abs() < 1e-4);
        }
        // A span below one interval: uncorrelated samples, exactly white.
        let t0 = 0.01;
        assert!((decimated_white_shape(3.0 * t0, 0.4 * t0, t0) * 3.0 * t0 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_psd_integrates_to_the_sample_variance_and_is_flat_at_twice_n2() {
        let (span, tau0) = (0.0183, 0.01);
        let r = normalised_autocovariance(span, tau0);
        let fn_ = 0.5 / tau0;
        let k = 20_000;
        let var: f64 = (0..k)
            .map(|i| decimated_white_psd((i as f64 + 0.5) * fn_ / k as f64, span, tau0))
            .sum::<f64>()
            * fn_
            / k as f64;
        assert!((var / r[0] - 1.0).abs() < 1e-6, "{var} vs {}", r[0]);
        assert!((decimated_white_psd(0.0, span, tau0) - 2.0).abs() < 1e-12);
    }
}
