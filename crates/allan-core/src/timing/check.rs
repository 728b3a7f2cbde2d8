//! The whole-array timestamp check: validation, the positive-interval sample for the median
//! and quantiles, and the main pass in parallel chunks (docs/theory.md §5.1–§5.3).
//!
//! The median and quantiles use linear interpolation between order statistics (numpy's
//! default method): with $n$ sorted intervals $\Delta_{(0)} \le \dots \le \Delta_{(n-1)}$ and
//! $p = q\,(n-1)$,
//!
//! $$Q(q) = \Delta_{(\lfloor p \rfloor)} + (p - \lfloor p \rfloor)
//!   \bigl(\Delta_{(\lfloor p \rfloor + 1)} - \Delta_{(\lfloor p \rfloor)}\bigr),$$
//!
//! from all positive intervals up to [`QUANTILE_SAMPLE`], from a uniform-stride subsample above.

use super::accumulators::{Pass, Scales};
use super::{CheckOptions, QUANTILE_LEVELS, QUANTILE_SAMPLE, Stamp, TimingReport};
use crate::error::{AllanError, Result};

/// Check timestamps `t` (at least 3, finite, not all equal).
///
/// # Errors
/// `NonFiniteTime`, `InvalidParameter` (fewer than 3 stamps, `t` never increases;
/// bad `nominal_fs`, `gap_factor` or `burst_factor`).
pub fn check<S: Stamp>(t: &[S], opts: &CheckOptions) -> Result<TimingReport> {
    validate_options(opts)?;
    if t.len() < 3 {
        validate_stamps(t)?;
    }
    let scale = opts.unit.scale();
    let (mut sample, exact) = positive_interval_sample(t, scale);
    select_quantile_ranks(&mut sample);
    let Some(median) = quantile(&sample, 0.5) else {
        validate_stamps(t)?;
        return Err(no_increase(t, scale));
    };
    let scales = Scales {
        median,
        grid: regular_mean(&sample, opts.gap_factor * median),
        period: t[t.len() - 1].seconds_since(t[0], scale) / (t.len() - 1) as f64,
    };
    let pass = main_pass(t, scales, opts);
    if !pass.finite {
        // the pass saw a NaN/inf stamp: report it exactly as the upfront check would
        validate_stamps(t)?;
    }
    let duration = t[t.len() - 1].seconds_since(t[0], scale);
    let quantiles = QUANTILE_LEVELS
        .iter()
        .map(|&q| quantile(&sample, q).unwrap_or(f64::NAN))
        .collect();
    Ok(pass.finish(t.len(), duration, quantiles, exact, opts))
}

/// Mean of the regular intervals `0 < Δ ≤ gap threshold` of the quantile sample: the grid the
/// long intervals are measured against (docs/theory.md §5.4); NaN without any.
fn regular_mean(sample: &[f64], gap_thr: f64) -> f64 {
    let (n, sum) = sample
        .iter()
        .filter(|&&d| d <= gap_thr)
        .fold((0usize, 0.0), |(n, s), &d| (n + 1, s + d));
    sum / n as f64
}

fn validate_options(opts: &CheckOptions) -> Result<()> {
    if let Some(fs) = opts.nominal_fs {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(AllanError::BadRate { fs });
        }
    }
    if !(opts.gap_factor.is_finite() && opts.gap_factor > 1.0) {
        return Err(AllanError::InvalidParameter {
            name: "gap_factor",
            message: format!(
                "must be a finite number > 1 (gap: dt > gap_factor * median dt), got {}",
                opts.gap_factor
            ),
        });
    }
    if !(opts.burst_factor.is_finite() && opts.burst_factor > 0.0 && opts.burst_factor < 1.0) {
        return Err(AllanError::InvalidParameter {
            name: "burst_factor",
            message: format!(
                "must be in (0, 1) (burst: dt < burst_factor * median dt), got {}",
                opts.burst_factor
            ),
        });
    }
    Ok(())
}

/// Stamps per block of the finiteness scan (a branch-free fold per block vectorizes).
const FINITE_BLOCK: usize = 1 << 14;

/// At least 3 stamps, all finite (blocks scanned in parallel; the error counts them all).
pub(crate) fn validate_stamps<S: Stamp>(t: &[S]) -> Result<()> {
    use rayon::prelude::*;
    if t.len() < 3 {
        return Err(AllanError::InvalidParameter {
            name: "t",
            message: format!("needs at least 3 timestamps, got {}", t.len()),
        });
    }
    let all_finite = t
        .par_chunks(FINITE_BLOCK)
        .all(|c| c.iter().fold(true, |ok, v| ok & v.is_finite_stamp()));
    if all_finite {
        return Ok(());
    }
    let mut bad = t
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_finite_stamp())
        .map(|(i, _)| i);
    match bad.next() {
        Some(first_index) => Err(AllanError::NonFiniteTime {
            count: 1 + bad.count(),
            first_index,
        }),
        None => Ok(()),
    }
}

fn no_increase<S: Stamp>(t: &[S], scale: f64) -> AllanError {
    let all_equal = t.iter().all(|&v| v.seconds_since(t[0], scale) == 0.0);
    let message = if all_equal {
        format!(
            "all {} timestamps are equal; need increasing times",
            t.len()
        )
    } else {
        format!(
            "never increases ({} timestamps, each <= the previous); need increasing times",
            t.len()
        )
    };
    AllanError::InvalidParameter { name: "t", message }
}

/// Positive intervals (unsorted): all of them, or a uniform-stride subsample of about
/// [`QUANTILE_SAMPLE`] when there are more. Returns `(intervals, exact)`.
fn positive_interval_sample<S: Stamp>(t: &[S], scale: f64) -> (Vec<f64>, bool) {
    let n_dt = t.len() - 1;
    let stride = n_dt.div_ceil(QUANTILE_SAMPLE).max(1);
    let v: Vec<f64> = (0..n_dt)
        .step_by(stride)
        .map(|i| t[i + 1].seconds_since(t[i], scale))
        .filter(|&d| d > 0.0)
        .collect();
    if v.is_empty() && stride > 1 {
        let all = (0..n_dt)
            .map(|i| t[i + 1].seconds_since(t[i], scale))
            .filter(|&d| d > 0.0)
            .collect();
        return (all, true);
    }
    (v, stride == 1)
}

/// Put the order statistics that [`quantile`] reads for [`QUANTILE_LEVELS`] (ranks
/// `⌊q(n−1)⌋` and the next) at their sorted positions, the rest partitioned between them:
/// recursive `select_nth_unstable` on the middle rank, `O(n log r)` for `r` ranks instead of a
/// full `O(n log n)` sort, and [`quantile`] then returns the same values as on sorted data.
fn select_quantile_ranks(v: &mut [f64]) {
    let n = v.len();
    if n == 0 {
        return;
    }
    let mut ranks: Vec<usize> = QUANTILE_LEVELS
        .iter()
        .flat_map(|&q| {
            let lo = (q * (n - 1) as f64).floor() as usize;
            [lo, (lo + 1).min(n - 1)]
        })
        .collect();
    ranks.sort_unstable();
    ranks.dedup();
    select_ranks(v, &ranks);
}

/// Place each of the sorted, distinct `ranks` (indices into `v`) at its sorted position.
fn select_ranks(v: &mut [f64], ranks: &[usize]) {
    if ranks.is_empty() {
        return;
    }
    let mid = ranks.len() / 2;
    let r = ranks[mid];
    let (left, _, right) = v.select_nth_unstable_by(r, f64::total_cmp);
    select_ranks(left, &ranks[..mid]);
    let above: Vec<usize> = ranks[mid + 1..].iter().map(|&x| x - r - 1).collect();
    select_ranks(right, &above);
}

/// Linear-interpolation quantile of sorted data (numpy's default method); `None` when empty.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let frac = pos - lo as f64;
    Some(sorted[lo] + frac * (sorted[hi] - sorted[lo]))
}

/// Fewest intervals per parallel chunk of the main pass.
const MIN_CHUNK: usize = 1 << 18;

/// The streaming pass over all intervals, in chunks run in parallel and merged in order.
///
/// Each chunk starts from the interval before it (is it regular, short?), so lag-1 pairs and
/// burst starts across a boundary count once; its gap-corrected index starts at the estimate
/// $\operatorname{round}((t_{lo} - t_0)/\tilde\Delta)$ and the merge shifts its line fit by
/// the true offset (centred co-moments do not change under a shift).
fn main_pass<S: Stamp>(t: &[S], scales: Scales, opts: &CheckOptions) -> Pass {
    use rayon::prelude::*;
    let n_dt = t.len() - 1;
    let chunks = (4 * rayon::current_num_threads())
        .min(n_dt / MIN_CHUNK)
        .max(1);
    let size = n_dt.div_ceil(chunks);
    let parts: Vec<Pass> = (0..chunks)
        .into_par_iter()
        .map(|c| chunk_pass(t, c * size, ((c + 1) * size).min(n_dt), scales, opts))
        .collect();
    let mut it = parts.into_iter();
    let mut pass = it.next().unwrap_or_else(|| Pass::new(scales, opts));
    for p in it {
        pass.absorb(p);
    }
    pass.close_run();
    pass
}

/// Intervals `lo..hi` (`dt_i = t[i+1] − t[i]`).
fn chunk_pass<S: Stamp>(t: &[S], lo: usize, hi: usize, s: Scales, opts: &CheckOptions) -> Pass {
    let scale = opts.unit.scale();
    let mut pass = Pass::new(s, opts);
    if lo == 0 {
        pass.fit.add(0.0, 0.0);
        pass.plain.add(0.0, 0.0);
        pass.finite = t[0].is_finite_stamp();
    } else {
        pass.i = lo as f64;
        pass.start_after(t[lo].seconds_since(t[lo - 1], scale));
        pass.k = (t[lo].seconds_since(t[0], scale) / s.median).round_ties_even();
        pass.k0 = pass.k;
    }
    let mut finite = pass.finite;
    for i in lo..hi {
        let dt = t[i + 1].seconds_since(t[i], scale);
        finite &= t[i + 1].is_finite_stamp();
        pass.add(dt, t[i + 1].seconds_since(t[0], scale));
    }
    pass.finite = finite;
    pass
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::Lcg;
    use crate::timing::{Defect, TimeBase, TimeUnit};

    #[test]
    fn uniform_record() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.004).collect();
        let r = check(&t, &CheckOptions::default()).unwrap();
        assert!((r.nominal_rate_hz - 250.0).abs() < 1e-9);
        assert!((r.fit_rate_hz - 250.0).abs() < 1e-9);
        assert_eq!(r.time_base, TimeBase::Uniform);
        assert!(r.defects.is_empty());
        assert!(r.clock_drift_ppm.is_nan());
    }

    #[test]
    fn counts_gaps_duplicates_out_of_order_and_bursts() {
        // 0, 1, 2, 2 (dup), 5 (gap: 2 missing), 6, 5.5 (backstep), 6.5, 6.6, 6.7 (burst of 2), 7.7
        let t = [0.0, 1.0, 2.0, 2.0, 5.0, 6.0, 5.5, 6.5, 6.6, 6.7, 7.7];
        let r = check(&t, &CheckOptions::default()).unwrap();
        assert_eq!(r.n_duplicates, 1);
        assert_eq!(r.n_out_of_order, 1);
        assert_eq!(r.largest_backstep_s, 0.5);
        assert_eq!(r.n_gaps, 1);
        assert_eq!(r.missing_samples, 2);
        assert_eq!(r.longest_gap_s, 3.0);
        assert_eq!(r.n_burst_intervals, 2);
        assert_eq!(r.n_bursts, 1);
        assert_eq!(r.longest_burst_samples, 3);
        assert_eq!(
            &r.defects[..4],
            &[
                Defect::OutOfOrder,
                Defect::Duplicates,
                Defect::Gaps,
                Defect::Bursts
            ]
        );
    }

    #[test]
    fn integer_nanoseconds_match_float_seconds() {
        let mut lcg = Lcg::new(3);
        let t_ns: Vec<i64> = (0..5000)
            .map(|i| 1_700_000_000_000_000_000 + i * 1_000_000 + (lcg.uniform() * 50_000.0) as i64)
            .collect();
        let t_s: Vec<f64> = t_ns.iter().map(|&v| (v - t_ns[0]) as f64 * 1e-9).collect();
        let a = check(
            &t_ns,
            &CheckOptions {
                unit: TimeUnit::Nanoseconds,
                ..CheckOptions::default()
            },
        )
        .unwrap();
        let b = check(&t_s, &CheckOptions::default()).unwrap();
        assert!((a.median_dt_s - b.median_dt_s).abs() < 1e-15);
        assert!((a.dt_std_s - b.dt_std_s).abs() < 1e-15);
    }

    #[test]
    fn classifies_timestamp_noise_vs_interval_variation() {
        let mut lcg = Lcg::new(11);
        // hardware-uniform samples, stamps with ±5 % white noise: r1 ≈ −0.5
        let noisy: Vec<f64> = (0..20_000)
            .map(|i| i as f64 * 1e-3 + (lcg.uniform() - 0.5) * 1e-4)
            .collect();
        let r = check(&noisy, &CheckOptions::default()).unwrap();
        assert!(
            (r.dt_lag1_autocorr + 0.5).abs() < 0.03,
            "{}",
            r.dt_lag1_autocorr
        );
        assert_eq!(r.time_base, TimeBase::Index);
        // independent intervals, ±5 %: r1 ≈ 0
        let mut t = vec![0.0];
        for _ in 0..20_000 {
            let last = *t.last().unwrap();
            t.push(last + 1e-3 * (1.0 + (lcg.uniform() - 0.5) * 0.1));
        }
        let r = check(&t, &CheckOptions::default()).unwrap();
        assert!(r.dt_lag1_autocorr.abs() < 0.03, "{}", r.dt_lag1_autocorr);
        assert_eq!(r.time_base, TimeBase::Resample);
        // uniform U(−a, a)·Δ has std a/√3·Δ
        assert!((r.rel_jitter - 0.05 / 3f64.sqrt()).abs() < 2e-3);
    }

    #[test]
    fn drift_against_declared_rate() {
        // 1 kHz declared, clock runs 100 ppm fast: stamps are spaced 1 ms / (1 + 1e-4)
        let t: Vec<f64> = (0..10_000)
            .map(|i| i as f64 * 1e-3 / (1.0 + 1e-4))
            .collect();
        let opts = CheckOptions {
            nominal_fs: Some(1000.0),
            ..CheckOptions::default()
        };
        let r = check(&t, &opts).unwrap();
        assert!(
            (r.clock_drift_ppm - 100.0).abs() < 1e-6,
            "{}",
            r.clock_drift_ppm
        );
    }

    #[test]
    fn gap_corrected_fit_is_unbiased_by_drops() {
        let t: Vec<f64> = (0..3000)
            .filter(|i| i % 97 != 5)
            .map(|i| i as f64 * 2e-3)
            .collect();
        let r = check(&t, &CheckOptions::default()).unwrap();
        assert!((r.fit_period_s - 2e-3).abs() < 1e-15);
        assert_eq!(r.missing_samples, 31);
        assert!(r.fit_residual_rms_s < 1e-12);
    }

    #[test]
    fn bad_input() {
        let e = check(&[0.0, 1.0], &CheckOptions::default()).unwrap_err();
        assert_eq!(e.to_string(), "`t` needs at least 3 timestamps, got 2");
        let e = check(
            &[0.0, f64::NAN, 1.0, f64::INFINITY],
            &CheckOptions::default(),
        )
        .unwrap_err();
        assert_eq!(
            e,
            AllanError::NonFiniteTime {
                count: 2,
                first_index: 1
            }
        );
        let e = check(&[2.0, 2.0, 2.0], &CheckOptions::default()).unwrap_err();
        assert!(e.to_string().contains("all 3 timestamps are equal"));
        let e = check(&[3.0, 2.0, 1.0], &CheckOptions::default()).unwrap_err();
        assert!(e.to_string().contains("never increases"));
        let bad = CheckOptions {
            gap_factor: 0.9,
            ..CheckOptions::default()
        };
        assert!(check(&[0.0, 1.0, 2.0], &bad).is_err());
    }

    #[test]
    fn quantiles_match_numpy_linear_method() {
        let s = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&s, 0.5), Some(2.5));
        assert_eq!(quantile(&s, 0.0), Some(1.0));
        assert_eq!(quantile(&s, 1.0), Some(4.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
