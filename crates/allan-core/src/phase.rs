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

use rayon::prelude::*;

use crate::error::Result;
use crate::series::{Sample, Series};
use crate::sum::Neumaier;

/// Samples per block of the blocked prefix sum.
const BLOCK: usize = 4096;

/// Integrate rate samples (mean removed) into `L + 1` phase points, in sample units.
///
/// Blocked prefix sum: each block of [`BLOCK`] samples is summed locally from zero (so its rounding
/// is relative to the block's own partial sums), and the block offsets are accumulated with
/// Neumaier compensation; `θ_j = offset_b + local_j` is rounded once. Blocks run in parallel.
///
/// # Errors
/// `NonFinite` if any sample is NaN or ±inf (`axis` names the column).
pub fn integrate_rate<T: Sample>(y: &Series<'_, T>, axis: usize) -> Result<Vec<f64>> {
    let l = y.len();
    let n_blocks = l.div_ceil(BLOCK);
    let block = |b: usize| (b * BLOCK, ((b + 1) * BLOCK).min(l));
    // Pass 1: raw block sums (for the mean); a NaN or inf makes its block sum non-finite.
    let raw: Vec<f64> = (0..n_blocks)
        .into_par_iter()
        .map(|b| {
            let (lo, hi) = block(b);
            y.block_sum(lo, hi, 0.0)
        })
        .collect();
    if raw.iter().any(|s| !s.is_finite()) {
        // Overflow of a finite block sum is impossible for finite f64 inputs below 1e304;
        // check_finite names the count and first index of the offending samples.
        y.check_finite(axis)?;
    }
    let mean = if l == 0 {
        0.0
    } else {
        compensated(raw.iter().copied()) / l as f64
    };
    // Pass 2: block sums of the centred samples, then compensated offsets.
    let sums: Vec<f64> = (0..n_blocks)
        .into_par_iter()
        .map(|b| {
            let (lo, hi) = block(b);
            y.block_sum(lo, hi, mean)
        })
        .collect();
    let mut offsets = Vec::with_capacity(n_blocks);
    let mut acc = Neumaier::new();
    for s in &sums {
        offsets.push(acc.value());
        acc.add(*s);
    }
    // Pass 3: local prefix sums plus offsets, written in parallel.
    let mut theta = vec![0.0; l + 1];
    theta[1..]
        .par_chunks_mut(BLOCK)
        .enumerate()
        .for_each(|(b, out)| y.prefix_into(b * BLOCK, mean, offsets[b], out));
    Ok(theta)
}

fn compensated(values: impl Iterator<Item = f64>) -> f64 {
    let mut acc = Neumaier::new();
    values.for_each(|v| acc.add(v));
    acc.value()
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
    Ok(x.iter()
        .enumerate()
        .map(|(j, v)| (v - x0) - j as f64 * slope)
        .collect())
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
