//! Segment-wise overlapping AVAR and its homogeneity test across segments
//! (docs/theory.md §15.1, §15.3).
//!
//! The record is cut into `K` contiguous segments of (nearly) equal length; each segment's AVAR
//! is the plain overlapping estimator of its own samples ([`crate::oadev`]) on a common τ grid,
//! with the SP 1065 EDF `ν_k` ([`crate::ci::edf_simple`], noise type identified on the whole
//! record by [`crate::noise_id`]) and its χ² interval ([`crate::ci::intervals_pooled`] with one
//! segment).
//!
//! Under stationarity the segment estimates are independent `σ̂²_k ≈ σ²·χ²_{ν_k}/ν_k` with a
//! common `σ²`. Bartlett's homogeneity statistic (the likelihood ratio of `K` scaled χ² with a
//! common scale against `K` scales, divided by its first-order correction):
//!
//! $$T = \frac{N \ln \bar s^2 - \sum_k \nu_k \ln \hat\sigma^2_k}
//!   {1 + \frac{1}{3(K-1)}\left(\sum_k \frac1{\nu_k} - \frac1N\right)},\qquad
//!   N = \sum_k \nu_k,\quad \bar s^2 = \frac1N \sum_k \nu_k \hat\sigma^2_k$$
//!
//! is `χ²_{K−1}` under the null (Bartlett 1937); `p = P(χ²_{K−1} > T)` per τ. The τ points are
//! correlated, so the family-wise p-value is Bonferroni's `min(1, n_τ · min_τ p)`, which keeps
//! the family-wise error at or below its level whatever the correlation.

use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::ci;
use crate::error::{AllanError, Result};
use crate::grid::TauGrid;
use crate::{Options, Series, oadev};

/// Segment bounds `[b_k, b_{k+1})`, `b_k = ⌊k·L/K⌋`: every sample in exactly one segment.
///
/// # Errors
/// `InvalidParameter` when `K < 2` or a segment would hold fewer than 4 samples.
pub fn equal_bounds(l: usize, k: usize) -> Result<Vec<(usize, usize)>> {
    if k < 2 || l / k < 4 {
        return Err(AllanError::InvalidParameter {
            name: "n_segments",
            message: format!(
                "must be at least 2 with 4 samples or more per segment, got {k} for {l} samples"
            ),
        });
    }
    Ok((0..k).map(|i| (i * l / k, (i + 1) * l / k)).collect())
}

/// The segment-wise AVAR and the homogeneity test of one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Segments {
    /// `[start, end)` sample indices of each segment.
    pub bounds: Vec<(usize, usize)>,
    /// Cluster sizes of the common τ grid.
    pub m: Vec<usize>,
    /// Averaging times, s.
    pub tau: Vec<f64>,
    /// Noise exponent α per τ used for the EDF.
    pub alpha: Vec<i32>,
    /// `avar[k][i]`: AVAR of segment `k` at `tau[i]`.
    pub avar: Vec<Vec<f64>>,
    /// EDF of each segment's AVAR.
    pub edf: Vec<Vec<f64>>,
    /// Lower ADEV bound at the confidence asked.
    pub adev_lo: Vec<Vec<f64>>,
    /// Upper ADEV bound.
    pub adev_hi: Vec<Vec<f64>>,
    /// Bartlett's statistic per τ.
    pub statistic: Vec<f64>,
    /// Its degrees of freedom, `K − 1`.
    pub dof: usize,
    /// `P(χ²_{K−1} > T)` per τ.
    pub p_value: Vec<f64>,
    /// Bonferroni family-wise p-value over the τ.
    pub p_family: f64,
}

/// Segment-wise AVAR of `y` (rate samples at `fs` Hz) on cluster sizes `ms`, with the noise
/// exponents `alpha` (one per `m`) for the EDF, intervals at `confidence`, and the test.
///
/// # Errors
/// `InvalidParameter` for bounds outside `y`, `alpha` of the wrong length, an `m` too large for
/// the shortest segment; errors of [`crate::oadev`] and [`crate::ci::intervals_pooled`].
pub fn segments(
    y: &[f64],
    fs: f64,
    bounds: &[(usize, usize)],
    ms: &[usize],
    alpha: &[i32],
    confidence: f64,
) -> Result<Segments> {
    if alpha.len() != ms.len() {
        return Err(AllanError::InvalidParameter {
            name: "alpha",
            message: format!("needs one value per τ ({}), got {}", ms.len(), alpha.len()),
        });
    }
    if bounds.iter().any(|&(a, b)| a >= b || b > y.len()) {
        return Err(AllanError::InvalidParameter {
            name: "bounds",
            message: format!("must be non-empty ranges inside the {} samples", y.len()),
        });
    }
    let shortest = bounds.iter().map(|&(a, b)| b - a).min().unwrap_or(0);
    if let Some(&m) = ms.iter().find(|&&m| 2 * m > shortest) {
        return Err(AllanError::InvalidParameter {
            name: "taus",
            message: format!(
                "cluster size m = {m} does not fit the shortest segment ({shortest} samples)"
            ),
        });
    }
    let opts = Options {
        grid: TauGrid::Explicit(ms.iter().map(|&m| m as f64 / fs).collect()),
        stop_ratio: 2.0,
        ..Options::default()
    };
    let mut out = Segments {
        bounds: bounds.to_vec(),
        m: ms.to_vec(),
        tau: ms.iter().map(|&m| m as f64 / fs).collect(),
        alpha: alpha.to_vec(),
        avar: Vec::new(),
        edf: Vec::new(),
        adev_lo: Vec::new(),
        adev_hi: Vec::new(),
        statistic: Vec::new(),
        dof: bounds.len().saturating_sub(1),
        p_value: Vec::new(),
        p_family: 1.0,
    };
    for &(a, b) in bounds {
        let r = oadev(&[Series::contiguous(&y[a..b])], fs, &opts)?;
        debug_assert_eq!(r.m, ms);
        let iv = ci::intervals_pooled(&r.avar[0], alpha, ms, &[b - a], confidence)?;
        out.avar.push(r.avar[0].clone());
        out.edf.push(iv.edf);
        out.adev_lo.push(iv.adev_lo);
        out.adev_hi.push(iv.adev_hi);
    }
    for i in 0..ms.len() {
        let v: Vec<f64> = out.avar.iter().map(|s| s[i]).collect();
        let nu: Vec<f64> = out.edf.iter().map(|s| s[i]).collect();
        let (t, p) = bartlett(&v, &nu);
        out.statistic.push(t);
        out.p_value.push(p);
    }
    let p_min = out.p_value.iter().copied().fold(1.0f64, f64::min);
    out.p_family = (p_min * ms.len() as f64).min(1.0);
    Ok(out)
}

/// Bartlett's statistic and p-value for the variances `var` with degrees of freedom `nu`
/// (`(NaN, 1)` when fewer than two are positive and finite).
pub fn bartlett(var: &[f64], nu: &[f64]) -> (f64, f64) {
    let pairs: Vec<(f64, f64)> = var
        .iter()
        .zip(nu)
        .filter(|(v, n)| v.is_finite() && **v > 0.0 && n.is_finite() && **n > 0.0)
        .map(|(&v, &n)| (v, n))
        .collect();
    let k = pairs.len();
    if k < 2 {
        return (f64::NAN, 1.0);
    }
    let n_tot: f64 = pairs.iter().map(|p| p.1).sum();
    let pooled = pairs.iter().map(|(v, n)| v * n).sum::<f64>() / n_tot;
    let m = n_tot * pooled.ln() - pairs.iter().map(|(v, n)| n * v.ln()).sum::<f64>();
    let c =
        1.0 + (pairs.iter().map(|p| 1.0 / p.1).sum::<f64>() - 1.0 / n_tot) / (3.0 * (k - 1) as f64);
    let t = (m / c).max(0.0);
    let dist = ChiSquared::new((k - 1) as f64).expect("k ≥ 2");
    (t, (1.0 - dist.cdf(t)).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;
    use crate::test_util::{rel, rng, white};
    use rand_distr::{ChiSquared as Chi2, Distribution};

    #[test]
    fn bounds_cover_every_sample() {
        let b = equal_bounds(13, 3).unwrap();
        assert_eq!(b, vec![(0, 4), (4, 8), (8, 13)]);
        assert!(equal_bounds(13, 1).is_err());
        assert!(equal_bounds(13, 4).is_err());
    }

    #[test]
    fn segment_avar_is_the_plain_oadev_of_the_segment() {
        let y: Vec<f64> = white(3001, 5).iter().map(|v| 1.0 + v).collect();
        let b = equal_bounds(y.len(), 3).unwrap();
        let ms = [1usize, 2, 4, 8, 64];
        let s = segments(&y, 10.0, &b, &ms, &[0; 5], 0.683).unwrap();
        for (k, &(a, e)) in b.iter().enumerate() {
            for (i, &m) in ms.iter().enumerate() {
                assert!(rel(s.avar[k][i], reference::oavar_rate(&y[a..e], m)) < 1e-12);
                assert!(s.adev_lo[k][i] < s.avar[k][i].sqrt());
                assert!(s.adev_hi[k][i] > s.avar[k][i].sqrt());
            }
        }
        assert_eq!(s.dof, 2);
    }

    /// Scaled χ² variates with a common scale: the p-values are uniform (the test is exact up
    /// to Bartlett's O(1/ν²) correction); an 80 % difference in scale at ν = 200 is found.
    #[test]
    fn bartlett_is_calibrated_on_scaled_chi_square() {
        let mut r = rng(17);
        let nus = [3.0, 8.0, 40.0];
        let (n, mut below_5, mut below_1) = (20_000, 0, 0);
        for _ in 0..n {
            let v: Vec<f64> = nus
                .iter()
                .map(|&nu| Chi2::new(nu).unwrap().sample(&mut r) / nu)
                .collect();
            let (_, p) = bartlett(&v, &nus);
            below_5 += usize::from(p < 0.05);
            below_1 += usize::from(p < 0.01);
        }
        let f5 = below_5 as f64 / n as f64;
        let f1 = below_1 as f64 / n as f64;
        // binomial σ: 0.0015 and 0.0007
        assert!((f5 - 0.05).abs() < 0.006, "{f5}");
        assert!((f1 - 0.01).abs() < 0.003, "{f1}");
        let (_, p) = bartlett(&[1.0, 1.8, 1.0], &[200.0; 3]);
        assert!(p < 1e-4, "{p}");
    }
}
