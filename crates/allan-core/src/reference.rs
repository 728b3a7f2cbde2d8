//! Direct, obviously correct estimators (O(L·m)), the yardstick for the fast kernels.
//!
//! Overlapping Allan variance from cluster means (NIST SP 1065 eq. 11):
//!
//! $$\hat\sigma^2(\tau) = \frac{1}{2(L-2m+1)} \sum_{k=1}^{L-2m+1} \left(\bar y_{k+m}(m) - \bar y_k(m)\right)^2,
//! \qquad \bar y_k(m) = \frac1m \sum_{i=k}^{k+m-1} y_i$$
//!
//! These are deliberately naive: no prefix sums, no blocking, no parallelism.

/// Overlapping AVAR of rate samples `y` at cluster size `m` (units of `y`²), `L − 2m + 1` terms.
///
/// Returns NaN when `2m > L` (no term).
pub fn oavar_rate(y: &[f64], m: usize) -> f64 {
    let l = y.len();
    if m == 0 || 2 * m > l {
        return f64::NAN;
    }
    let mean = |k: usize| y[k..k + m].iter().sum::<f64>() / m as f64;
    let n = l - 2 * m + 1;
    let total: f64 = (0..n).map(|k| (mean(k + m) - mean(k)).powi(2)).sum();
    total / (2.0 * n as f64)
}

/// Non-overlapping AVAR (IEEE 952 cluster method): `K = ⌊L/m⌋` disjoint clusters, `K − 1` differences.
///
/// Returns NaN when `K < 2`.
pub fn avar_rate_nonoverlapping(y: &[f64], m: usize) -> f64 {
    if m == 0 || y.len() / m < 2 {
        return f64::NAN;
    }
    let means: Vec<f64> = y.chunks_exact(m).map(|c| c.iter().sum::<f64>() / m as f64).collect();
    let total: f64 = means.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    total / (2.0 * (means.len() - 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NIST SP 1065 NBS14 9-point set: OADEV(1) = 91.22945, OADEV(2) = 85.95287, ADEV(2) = 115.8082.
    #[test]
    fn nbs14_nine_point_published_values() {
        let y = [892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0];
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(rel(oavar_rate(&y, 1).sqrt(), 91.22945) < 1e-6);
        assert!(rel(oavar_rate(&y, 2).sqrt(), 85.95287) < 1e-6);
        assert!(rel(avar_rate_nonoverlapping(&y, 2).sqrt(), 115.8082) < 1e-6);
    }
}
