//! How far a noise model's spectrum is from the measured one, band by band: the misfit on the
//! PSD beside the misfit on the Allan curve (docs/theory.md §13.8).
//!
//! A log band's mean `d` of a Welch estimate is `S·χ²_ν/ν` around the density `S` it estimates
//! (`ν` its degrees of freedom, [`crate::spectrum::bands`]), so `ln(d/e)` against a model's
//! expected band mean `e` has mean ≈ 0 and variance `ψ₁(ν/2)` (the trigamma function; `≈ 2/ν` for
//! large ν) when the model is right. The normalised residual of a band is
//!
//! $$z = \frac{\ln(d/e) - (\psi(\nu/2) - \ln(\nu/2))}{\sqrt{\psi_1(\nu/2)}}$$
//!
//! (the first term's mean `E ln(χ²_ν/ν) = ψ(ν/2) − ln(ν/2)` removed), and `Σz²` over `n` bands is
//! ≈ `χ²_n` (the bands are near independent: adjacent bands share no bin). A misfit range is a run
//! of bands of one sign whose `d/e` lies outside the `α/(2n)` and `1 − α/(2n)` quantiles of
//! `χ²_ν/ν` (`α = 0.01`, `n` bands: family-wise, and exact for few degrees of freedom, where
//! `ln χ²` has a long left tail). Bands below `min_hz` are left out: the lowest
//! bins of a Welch estimate hold a few strongly correlated segment values when a random walk
//! dominates there, so `ν` overstates what they know (on a simulated white + flicker + RRW record
//! the first band read `z ≈ +10` against the right model). Bands are weighted equally here, unlike the Allan curve's
//! octave weighting: at 20 bands per decade the spectrum's high frequencies hold most bands and the
//! largest ν, so a model off by 2 % at 40 Hz shows as a misfit; the ratio `d/e` says how large.

use crate::error::{AllanError, Result};
use crate::model::diagnose::log_chi2_moments;

/// A run of bands the model misses, all on one side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsdRange {
    /// Lowest and highest band centres, Hz.
    pub low_hz: f64,
    /// See [`PsdRange::low_hz`].
    pub high_hz: f64,
    /// `d/e` of the band of largest `|z|` in the run (> 1: the data have more power).
    pub ratio: f64,
    /// That band's `z`.
    pub z: f64,
}

/// The misfit of one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct PsdMisfit {
    /// `z` per band (module formula; NaN where a band has no estimate or no model value).
    pub z: Vec<f64>,
    /// `Σ z²` over the finite bands.
    pub chi2: f64,
    /// Number of finite bands.
    pub n: usize,
    /// The runs beyond [`PsdMisfit::threshold`], by frequency.
    pub ranges: Vec<PsdRange>,
    /// The per-band two-sided tail probability of the ranges, `α/n` (module docs).
    pub threshold: f64,
}

/// Family-wise false-alarm probability of a misfit range over the bands of one axis.
pub const FALSE_ALARM: f64 = 0.01;

/// The misfit of the expected band means `expected` against the measured ones `measured`
/// (`edf` per band, band centres `freq` Hz), bands from `min_hz` up.
///
/// # Errors
/// `InvalidParameter` for mismatched lengths.
pub fn psd_misfit(
    freq: &[f64],
    measured: &[f64],
    expected: &[f64],
    edf: &[f64],
    min_hz: f64,
) -> Result<PsdMisfit> {
    let n = freq.len();
    if measured.len() != n || expected.len() != n || edf.len() != n {
        return Err(AllanError::InvalidParameter {
            name: "measured",
            message: format!(
                "freq, measured, expected and edf need one value per band: {n}, {}, {}, {}",
                measured.len(),
                expected.len(),
                edf.len()
            ),
        });
    }
    let z: Vec<f64> = (0..n)
        .map(|i| {
            let (d, e, nu) = (measured[i], expected[i], edf[i]);
            if freq[i] >= min_hz && d > 0.0 && e > 0.0 && nu > 0.0 && d.is_finite() && e.is_finite()
            {
                let (mean, var) = log_chi2_moments(nu);
                ((d / e).ln() - mean) / var.sqrt()
            } else {
                f64::NAN
            }
        })
        .collect();
    let finite: Vec<f64> = z.iter().copied().filter(|v| v.is_finite()).collect();
    let threshold = FALSE_ALARM / finite.len().max(1) as f64;
    let outside: Vec<bool> = (0..n)
        .map(|i| {
            if z[i].is_nan() {
                return false;
            }
            let r = measured[i] / expected[i];
            let q = |p: f64| crate::ci::chi2_quantile(p, edf[i]).map(|v| v / edf[i]);
            match (q(threshold / 2.0), q(1.0 - threshold / 2.0)) {
                (Ok(lo), Ok(hi)) => r < lo || r > hi,
                _ => false,
            }
        })
        .collect();
    let mut ranges = Vec::new();
    let mut i = 0;
    while i < n {
        if !outside[i] {
            i += 1;
            continue;
        }
        let sign = z[i].signum();
        let start = i;
        let mut top = i;
        while i < n && outside[i] && z[i].signum() == sign {
            if z[i].abs() > z[top].abs() {
                top = i;
            }
            i += 1;
        }
        ranges.push(PsdRange {
            low_hz: freq[start],
            high_hz: freq[i - 1],
            ratio: measured[top] / expected[top],
            z: z[top],
        });
    }
    Ok(PsdMisfit {
        chi2: finite.iter().map(|v| v * v).sum(),
        n: finite.len(),
        z,
        ranges,
        threshold,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A Gamma(ν/2, 2/ν) draw (the band mean of a flat spectrum of unit density) as a mean of
    /// ν/2 exponentials (ν even).
    fn band_mean(rng: &mut rand_chacha::ChaCha8Rng, nu: usize) -> f64 {
        (0..nu / 2)
            .map(|_| -(1.0 - rng.random::<f64>()).ln())
            .sum::<f64>()
            * 2.0
            / nu as f64
    }

    #[test]
    fn the_right_model_gives_unit_variance_and_a_wrong_one_a_range() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 2000;
        let freq: Vec<f64> = (0..n).map(|i| 0.01 * 1.01f64.powi(i as i32)).collect();
        let edf: Vec<f64> = (0..n).map(|i| [4.0, 20.0, 200.0][i % 3]).collect();
        let d: Vec<f64> = edf
            .iter()
            .map(|&nu| band_mean(&mut rng, nu as usize))
            .collect();
        let ok = psd_misfit(&freq, &d, &vec![1.0; n], &edf, 0.0).unwrap();
        // family-wise: no range by chance
        assert!(ok.ranges.is_empty(), "{:?}", ok.ranges);
        assert!((ok.threshold - 0.01 / 2000.0).abs() < 1e-12);
        assert!(
            (ok.chi2 / n as f64 - 1.0).abs() < 0.1,
            "{}",
            ok.chi2 / n as f64
        );
        let mean: f64 = ok.z.iter().sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.1, "{mean}");
        // a model at half the density on bands 100..110, of 200 dof (z ≈ 7): one range there,
        // ratio ≈ 2
        let mut e = vec![1.0; n];
        (100..110).for_each(|i| e[i] = 0.5);
        let edf2 = vec![200.0; n];
        let d2: Vec<f64> = edf2
            .iter()
            .map(|&nu| band_mean(&mut rng, nu as usize))
            .collect();
        let bad = psd_misfit(&freq, &d2, &e, &edf2, 0.0).unwrap();
        let big: Vec<&PsdRange> = bad
            .ranges
            .iter()
            .filter(|r| r.high_hz >= freq[95] && r.low_hz <= freq[115])
            .collect();
        assert_eq!(big.len(), 1, "{:?}", bad.ranges);
        assert_eq!((big[0].low_hz, big[0].high_hz), (freq[100], freq[109]));
        assert!(big[0].z > 3.0 && (big[0].ratio * 0.5 - 1.0).abs() < 0.3);
        assert!(psd_misfit(&freq, &d2[1..], &e, &edf2, 0.0).is_err());
        // bands below min_hz are not judged
        let low = psd_misfit(&freq, &d2, &e, &edf2, freq[110]).unwrap();
        assert!(low.ranges.iter().all(|r| r.low_hz >= freq[110]) && low.z[105].is_nan());
    }
}
