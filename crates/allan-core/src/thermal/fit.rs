//! Weighted polynomial fit of the block means against temperature, its uncertainties, the
//! significance of the thermal effect and the heating-versus-cooling (hysteresis) test
//! (docs/theory.md §16.2–§16.4).
//!
//! With $x_k = (T_k - T_{ref})/s$ ($s$ the largest $|T - T_{ref}|$, so $|x| \le 1$) and the
//! design row $\varphi_k = (1, x_k, \dots, x_k^d)$, the weighted least-squares solution is
//! $\hat a = A^{-1} b$, $A = \sum_k n_k \varphi_k\varphi_k^\top$, $b = \sum_k n_k \varphi_k \bar y_k$.
//! The per-sample variance is estimated from the residuals,
//! $\hat\sigma^2 = \sum_k n_k r_k^2 / (B - p)$, and the covariance
//! $\mathrm{Cov}(\hat a) = \hat\sigma^2 A^{-1} \cdot F$ is inflated by the batch-means
//! variance ratio of the standardized residuals $e_k = r_k\sqrt{n_k}$ in time order: with $S_j$
//! the sums of $e$ over consecutive batches of $m$ blocks,
//! $R(m) = \overline{S_j^2} / (m\,\overline{e^2})$ (1 for independent residuals), and
//! $F = \max(1, \max_m R(m))$ over $m = 1, 2, 4, \dots$ while at least 16 batches remain.
//! Correlated noise (flicker, random walk) makes neighbouring blocks agree, which the white-noise
//! formula would count as independent evidence; the polynomial is decided by the slow part of
//! the record, so the ratio is taken up to long batches (a lag-1 AR(1) factor sees only the
//! shortest scale, where white noise hides a random walk).
//! Coefficients of $\Delta T^j$ are $c_j = a_j / s^j$.

use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

use crate::error::{AllanError, Result};

/// A weighted least-squares solution with its (inflated) covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Coefficients (in the scaled variable, plus any extra columns).
    pub coef: Vec<f64>,
    /// Covariance of `coef`, row-major `p × p`, inflated by `inflation`.
    pub cov: Vec<f64>,
    /// Weighted residuals `r_k = ȳ_k − φ_k·a` of every block.
    pub residuals: Vec<f64>,
    /// Per-sample variance estimate `σ̂²`.
    pub sigma2: f64,
    /// Lag-1 autocorrelation of the standardized residuals (clipped to `[0, 0.98]`; reported).
    pub ar1: f64,
    /// The batch-means variance inflation `F` applied to the covariance.
    pub inflation: f64,
}

/// Inverse of the symmetric positive definite `p × p` matrix `a` (row-major); None when it is
/// singular to working precision ([`crate::linalg::invert`] at 1e-13).
pub fn invert(a: &[f64], p: usize) -> Option<Vec<f64>> {
    crate::linalg::invert(a, p, 1e-13)
}

/// Weighted least squares of `y` on the design rows `rows` (each of length `p`) with weights
/// `w`, the covariance inflated for correlated residuals (batch means, module docs).
///
/// # Errors
/// `InvalidParameter` when there are fewer than `p + 2` rows or the design is singular.
pub fn solve(rows: &[Vec<f64>], y: &[f64], w: &[f64]) -> Result<Solution> {
    let p = rows.first().map_or(0, Vec::len);
    let nb = rows.len();
    if nb < p + 2 {
        return Err(AllanError::InvalidParameter {
            name: "temperature",
            message: format!(
                "gives {nb} averaged block(s); a degree-{} fit needs at least {} (record longer, or a shorter block_s)",
                p.saturating_sub(1),
                p + 2
            ),
        });
    }
    let wsum: f64 = w.iter().sum();
    let ymean = y.iter().zip(w).map(|(v, wi)| v * wi).sum::<f64>() / wsum;
    let mut a = vec![0.0; p * p];
    let mut b = vec![0.0; p];
    for ((r, &v), &wi) in rows.iter().zip(y).zip(w) {
        for i in 0..p {
            b[i] += wi * r[i] * (v - ymean);
            for j in 0..p {
                a[i * p + j] += wi * r[i] * r[j];
            }
        }
    }
    let inv = invert(&a, p).ok_or_else(|| AllanError::InvalidParameter {
        name: "temperature",
        message:
            "does not vary enough across the blocks to determine the polynomial (singular design); \
                  use a lower degree"
                .into(),
    })?;
    let mut coef: Vec<f64> = (0..p)
        .map(|i| (0..p).map(|j| inv[i * p + j] * b[j]).sum())
        .collect();
    let residuals: Vec<f64> = rows
        .iter()
        .zip(y)
        .map(|(r, &v)| v - ymean - r.iter().zip(&coef).map(|(x, c)| x * c).sum::<f64>())
        .collect();
    coef[0] += ymean; // the first column is the constant
    let sigma2 = residuals
        .iter()
        .zip(w)
        .map(|(r, wi)| wi * r * r)
        .sum::<f64>()
        / (nb - p) as f64;
    let e: Vec<f64> = residuals
        .iter()
        .zip(w)
        .map(|(r, wi)| r * wi.sqrt())
        .collect();
    let den: f64 = e.iter().map(|v| v * v).sum();
    let num: f64 = e.windows(2).map(|x| x[0] * x[1]).sum();
    let ar1 = if den > 0.0 {
        (num / den).clamp(0.0, 0.98)
    } else {
        0.0
    };
    let inflation = (1.0 + ar1) / (1.0 - ar1);
    let cov = inv.iter().map(|v| v * sigma2 * inflation).collect();
    Ok(Solution {
        coef,
        cov,
        residuals,
        sigma2,
        ar1,
        inflation,
    })
}

/// The batch-means variance ratio `F = max(1, max_m R(m))` of the series `e` (module docs).
pub fn batch_inflation(e: &[f64]) -> f64 {
    let n = e.len();
    let var0 = e.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64;
    if var0 <= 0.0 {
        return 1.0;
    }
    let mut f: f64 = 1.0;
    let mut m = 1;
    while n / m >= 16 {
        let batches = n / m;
        let s2: f64 = e
            .chunks_exact(m)
            .map(|c| c.iter().sum::<f64>().powi(2))
            .sum::<f64>()
            / batches as f64;
        f = f.max(s2 / (m as f64 * var0));
        m *= 2;
    }
    f
}

/// Wald χ² of the coefficients `idx` of `s` against zero, and its p-value (χ² with `idx.len()`
/// degrees of freedom); `(NaN, NaN)` when their covariance is singular.
pub fn wald(s: &Solution, idx: &[usize]) -> (f64, f64) {
    let p = s.coef.len();
    let q = idx.len();
    if q == 0 {
        return (f64::NAN, f64::NAN);
    }
    let sub: Vec<f64> = idx
        .iter()
        .flat_map(|&i| idx.iter().map(move |&j| (i, j)))
        .map(|(i, j)| s.cov[i * p + j])
        .collect();
    let Some(inv) = invert(&sub, q) else {
        return (f64::NAN, f64::NAN);
    };
    let c: Vec<f64> = idx.iter().map(|&i| s.coef[i]).collect();
    let chi2: f64 = (0..q)
        .map(|i| (0..q).map(|j| c[i] * inv[i * q + j] * c[j]).sum::<f64>())
        .sum();
    let pval = ChiSquared::new(q as f64).map_or(f64::NAN, |d| 1.0 - d.cdf(chi2));
    (chi2, pval)
}

/// Two-sided normal p-value of `z`.
pub fn normal_p(z: f64) -> f64 {
    if !z.is_finite() {
        return f64::NAN;
    }
    2.0 * (1.0 - Normal::standard().cdf(z.abs()))
}
