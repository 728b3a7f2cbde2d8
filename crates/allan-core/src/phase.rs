//! Rate samples → integrated signal ("phase"), centred for precision.
//!
//! $$\theta_0 = 0,\qquad \theta_j = \sum_{k=1}^{j} (y_k - \bar y),\quad j = 0..L$$
//!
//! stored in sample units (multiply by `τ0` for rad or m/s). Removing the mean `ȳ` does not change any
//! second difference `θ_{j+2m} − 2θ_{j+m} + θ_j` in exact arithmetic, but keeps `|θ|` small so
//! rounding stays at `ε·|θ|` instead of `ε·ȳ·L` (an accelerometer z axis at 9.81 m/s² over 10⁸ samples
//! loses about six digits otherwise). Both the mean and the running sum use Neumaier compensated
//! summation (THEORY.md §7.4; allantools' `frequency2phase` also removes the mean).
//!
//! Phase input (`kind = "phase"`) is centred the same way: subtracting `θ_0 + j·(θ_L − θ_0)/L`
//! removes a constant and the mean rate, which cancel exactly in every second difference.

use crate::error::Result;
use crate::series::{Sample, Series};
use crate::sum::{self, Neumaier};

/// Integrate rate samples (mean removed) into `L + 1` phase points, in sample units.
///
/// # Errors
/// `NonFinite` if any sample is NaN or ±inf (`axis` names the column).
pub fn integrate_rate<T: Sample>(y: &Series<'_, T>, axis: usize) -> Result<Vec<f64>> {
    y.check_finite(axis)?;
    let l = y.len();
    let mean = if l == 0 { 0.0 } else { sum::sum(y.iter()) / l as f64 };
    let mut theta = Vec::with_capacity(l + 1);
    theta.push(0.0);
    let mut acc = Neumaier::new();
    for v in y.iter() {
        acc.add(v - mean);
        theta.push(acc.value());
    }
    Ok(theta)
}

/// Centre phase samples: `θ_j − θ_0 − j·(θ_L − θ_0)/L` (removes offset and mean rate).
///
/// # Errors
/// `NonFinite` if any sample is NaN or ±inf.
pub fn centre_phase<T: Sample>(x: &Series<'_, T>, axis: usize) -> Result<Vec<f64>> {
    x.check_finite(axis)?;
    let np = x.len();
    if np < 2 {
        return Ok(x.iter().map(|_| 0.0).collect());
    }
    let x0 = x.get(0);
    let slope = (x.get(np - 1) - x0) / (np - 1) as f64;
    Ok(x.iter().enumerate().map(|(j, v)| (v - x0) - j as f64 * slope).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_with_leading_zero_and_mean_removed() {
        let y = [1.0, 2.0, 3.0, 6.0];
        let th = integrate_rate(&Series::contiguous(&y), 0).unwrap();
        assert_eq!(th, vec![0.0, -2.0, -3.0, -3.0, 0.0]);
    }

    #[test]
    fn centring_phase_keeps_second_differences() {
        let x = [5.0, 7.0, 12.0, 13.0, 20.0];
        let c = centre_phase(&Series::contiguous(&x), 0).unwrap();
        let d2 = |v: &[f64], j: usize| v[j + 2] - 2.0 * v[j + 1] + v[j];
        for j in 0..3 {
            assert!((d2(&x, j) - d2(&c, j)).abs() < 1e-12);
        }
        assert_eq!(c[0], 0.0);
        assert!(c[4].abs() < 1e-12);
    }

    #[test]
    fn rejects_non_finite_with_count_and_index() {
        let y = [1.0, f64::NAN, 2.0, f64::INFINITY];
        let e = integrate_rate(&Series::contiguous(&y), 3).unwrap_err();
        assert!(e.to_string().contains("2 non-finite"));
        assert!(e.to_string().contains("index 1 of axis 3"));
    }
}
