//! A Welch estimate averaged over log-spaced frequency bands, for storage and plotting
//! (docs/theory.md §13.6).
//!
//! The bins `k ≥ 1` are grouped into bands of equal width in `log10 f`, `per_decade` per
//! decade, the first starting at `f_1 = fs/N`; a band holding no bin centre is skipped, so at low
//! frequency a band is one bin. Each band keeps the mean frequency and the mean density of its
//! `M` bins. Adjacent bins of a tapered segment are correlated: for a spectrum flat across the
//! band, the periodograms of bins `l` apart correlate with `ρ_l² = |Σ_t h_t² e^{−2πilt/N}|²`
//! (`h_t = w_t/√Σw²`; 4/9 and 1/36 at `l = 1, 2` for Hann, 0 for the boxcar), so the band's
//! mean has
//!
//! $$\nu_{band} = \frac{\sum_k \nu_k}{1 + 2\sum_{l=1}^{M-1}\left(1 - \frac{l}{M}\right)\rho_l^2}$$
//!
//! equivalent degrees of freedom — the plain sum for the boxcar, about half of it for a wide
//! Hann band [src: Percival & Walden 1993, sect. 6.7, the smoothing of a direct spectral estimator
//! over frequency].

use crate::ci;
use crate::error::{AllanError, Result};
use crate::spectrum::welch::{PerAxis, Psd};

/// The log-binned estimate of every axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Bands {
    /// Mean frequency of each band's bins, Hz.
    pub freq: Vec<f64>,
    /// `density[axis][band]`: the mean of the band's estimates, u²/Hz.
    pub density: PerAxis,
    /// `low[axis][band]`, `high[axis][band]`: the χ² interval at the requested confidence.
    pub low: PerAxis,
    /// See [`Bands::low`].
    pub high: PerAxis,
    /// Equivalent degrees of freedom of each band (module formula).
    pub edf: Vec<f64>,
    /// Bins averaged in each band.
    pub n_bins: Vec<usize>,
}

/// `ρ_l²` for `l = 0 … max_lag` (module formula) of the window of `psd`.
fn bin_correlation(psd: &Psd, max_lag: usize) -> Vec<f64> {
    let n = psd.options.nperseg;
    let w2: Vec<f64> = psd
        .options
        .window
        .coefficients(n)
        .iter()
        .map(|w| w * w)
        .collect();
    let norm: f64 = w2.iter().sum();
    (0..=max_lag.min(n / 2))
        .map(|l| {
            let (mut re, mut im) = (0.0, 0.0);
            for (t, v) in w2.iter().enumerate() {
                let ph = -2.0 * std::f64::consts::PI * (l * t) as f64 / n as f64;
                re += v * ph.cos();
                im += v * ph.sin();
            }
            (re * re + im * im) / (norm * norm)
        })
        .collect()
}

/// The estimate `psd` averaged over log bands, `per_decade` per decade, with χ² intervals at
/// `confidence` (module formulas).
///
/// # Errors
/// `InvalidParameter` if `per_decade` is 0 or `confidence` not in (0, 1).
pub fn log_bands(psd: &Psd, per_decade: usize, confidence: f64) -> Result<Bands> {
    if per_decade == 0 {
        return Err(AllanError::InvalidParameter {
            name: "per_decade",
            message: "must be at least 1".into(),
        });
    }
    let n_f = psd.freq.len();
    // Band of each bin k >= 1: floor(per_decade · log10(k)) (k = f/f_1).
    let mut groups: Vec<(usize, usize)> = Vec::new(); // [start, end) bin ranges
    for k in 1..n_f {
        let b = band_of(k, per_decade);
        match groups.last_mut() {
            Some((s, e)) if band_of(*s, per_decade) == b => *e = k + 1,
            _ => groups.push((k, k + 1)),
        }
    }
    let widest = groups.iter().map(|(s, e)| e - s).max().unwrap_or(1);
    // The correlation falls as 1/l⁴ for Hann: 64 lags hold all of it that matters.
    let rho2 = bin_correlation(psd, widest.min(64));
    let mut out = Bands {
        freq: Vec::with_capacity(groups.len()),
        density: vec![Vec::with_capacity(groups.len()); psd.density.len()],
        low: vec![Vec::new(); psd.density.len()],
        high: vec![Vec::new(); psd.density.len()],
        edf: Vec::with_capacity(groups.len()),
        n_bins: Vec::with_capacity(groups.len()),
    };
    for &(s, e) in &groups {
        let m = e - s;
        let mf = m as f64;
        out.freq.push(psd.freq[s..e].iter().sum::<f64>() / mf);
        let corr: f64 = (1..m.min(rho2.len()))
            .map(|l| (1.0 - l as f64 / mf) * rho2[l])
            .sum();
        let nu = psd.edf[s..e].iter().sum::<f64>() / (1.0 + 2.0 * corr);
        let (lo, hi) = ci::chi2_interval(1.0, nu, confidence)?;
        for (axis, d) in psd.density.iter().enumerate() {
            let mean = d[s..e].iter().sum::<f64>() / mf;
            out.density[axis].push(mean);
            out.low[axis].push(mean * lo);
            out.high[axis].push(mean * hi);
        }
        out.edf.push(nu);
        out.n_bins.push(m);
    }
    Ok(out)
}

/// `⌊per_decade · log10 k⌋`: the band of bin `k ≥ 1`.
fn band_of(k: usize, per_decade: usize) -> i64 {
    (per_decade as f64 * (k as f64).log10() + 1e-9).floor() as i64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::series::Series;
    use crate::spectrum::welch::{WelchOptions, Window, welch};
    use crate::test_util::white;

    #[test]
    fn hann_bin_correlation_is_four_ninths_then_one_36th() {
        let x = white(4096, 1);
        let p = welch(
            &[Series::contiguous(&x)],
            1.0,
            &WelchOptions::half_overlap(256),
        )
        .unwrap();
        let r = bin_correlation(&p, 3);
        assert!((r[0] - 1.0).abs() < 1e-12);
        assert!((r[1] - 4.0 / 9.0).abs() < 1e-12, "{}", r[1]);
        assert!((r[2] - 1.0 / 36.0).abs() < 1e-12, "{}", r[2]);
        assert!(r[3].abs() < 1e-12);
    }

    #[test]
    fn bands_are_log_spaced_cover_every_bin_and_keep_the_mean() {
        let x: Vec<f64> = white(100_000, 2);
        let p = welch(
            &[Series::contiguous(&x)],
            100.0,
            &WelchOptions::half_overlap(4096),
        )
        .unwrap();
        let b = log_bands(&p, 10, 0.683).unwrap();
        assert_eq!(b.n_bins.iter().sum::<usize>(), p.freq.len() - 1);
        assert_eq!(b.n_bins[0], 1); // the first band is bin 1 alone
        let r: Vec<f64> = b.freq.windows(2).map(|w| w[1] / w[0]).collect();
        let tail = &r[r.len() - 10..r.len() - 1];
        for q in tail {
            assert!((q.log10() - 0.1).abs() < 0.01, "{r:?}");
        }
        // The weighted mean of the bands is the mean of the bins.
        let total: f64 = b.density[0]
            .iter()
            .zip(&b.n_bins)
            .map(|(d, &m)| d * m as f64)
            .sum();
        let direct: f64 = p.density[0][1..].iter().sum();
        assert!((total / direct - 1.0).abs() < 1e-12);
    }

    #[test]
    fn band_dof_matches_the_scatter_of_white_noise_estimates() {
        // A wide band (one band per decade: the top band holds ~460 bins) over many records.
        for (window, overlap) in [(Window::Hann, 128), (Window::Rectangular, 0)] {
            let opts = WelchOptions {
                nperseg: 1024,
                noverlap: overlap,
                window,
            };
            let mut vals = Vec::new();
            let mut nu = 0.0;
            for seed in 0..1000 {
                let x = white(8192, 500 + seed);
                let p = welch(&[Series::contiguous(&x)], 1.0, &opts).unwrap();
                let b = log_bands(&p, 1, 0.683).unwrap();
                let k = b.freq.len() - 2; // 10-99: 90 bins, not touching Nyquist
                assert_eq!(b.n_bins[k], 90);
                vals.push(b.density[0][k]);
                nu = b.edf[k];
            }
            let mean = vals.iter().sum::<f64>() / vals.len() as f64;
            let var =
                vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (vals.len() - 1) as f64;
            let nu_seen = 2.0 * mean * mean / var;
            assert!(
                (nu_seen / nu - 1.0).abs() < 0.15,
                "{window:?}: ν {nu} predicted, {nu_seen} seen"
            );
        }
    }
}
