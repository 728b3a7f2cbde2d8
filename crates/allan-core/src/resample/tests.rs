//! Tests of the resampler: the direct integrate / interpolate / difference definition, the
//! repair rules and counts, chunked equal to one shot, and the fast paths equal to the general
//! path (bit for bit between the fast paths, to rounding against the general one).

use super::resampler::FastPaths;
use super::*;
use crate::error::AllanError;
use crate::test_util::{Lcg, non_finite};

fn run(t: &[f64], y: &[f64], opts: ResampleOptions) -> (ResampleOutput, ResampleReport) {
    resample(t, None, &[Series::contiguous(y)], &opts).unwrap()
}

#[test]
fn uniform_input_is_returned_unchanged() {
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
    let y: Vec<f64> = (0..100).map(|i| ((i * 37) % 11) as f64).collect();
    let (out, rep) = run(&t, &y, ResampleOptions::at_rate(100.0));
    assert_eq!(out.rows(), 100);
    for (a, b) in out.values.iter().zip(&y) {
        assert!((a - b).abs() < 1e-9, "{a} {b}");
    }
    assert!(rep.bridge_var_s < 1e-12);
    assert_eq!(rep.n_segments, 1);
}

#[test]
fn integral_is_preserved_for_averages_and_deltas() {
    // intervals 1, 1.5, 0.5, 1, 1 (s); rates 1, 2, 3, 4, 5 → θ = 1, 4, 5.5, 9.5, 14.5 at t = 1 .. 5
    let t = [1.0, 2.5, 3.0, 4.0, 5.0];
    let y = [1.0, 2.0, 3.0, 4.0, 5.0];
    let mut opts = ResampleOptions::at_rate(1.0);
    opts.gap_threshold_s = 10.0;
    opts.split_gap_s = 10.0;
    let (out, _) = run(&t, &y, opts);
    // grid from 0 (first sample covers [0, 1]): cells [0,1] [1,2] [2,3] [3,4] [4,5]
    let want = [1.0, 2.0, 0.5 * 2.0 + 0.5 * 3.0, 4.0, 5.0];
    assert_eq!(out.rows(), 5);
    for (a, b) in out.values.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{a} {b}");
    }
    let deltas: Vec<f64> = y
        .iter()
        .zip([1.0, 1.5, 0.5, 1.0, 1.0])
        .map(|(r, d)| r * d)
        .collect();
    let (out_d, rep_d) = run(
        &t,
        &deltas,
        ResampleOptions {
            sampling: Sampling::Delta,
            ..opts
        },
    );
    // the first increment only anchors the time line at t = 1
    assert_eq!(rep_d.increments_replaced, 1);
    assert_eq!(out_d.rows(), 4);
    for (a, b) in out_d.values.iter().zip(&want[1..]) {
        assert!((a - b).abs() < 1e-12, "{a} {b}");
    }
}

#[test]
fn duplicates_dropped_or_merged_and_counted() {
    let t = [0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 4.0];
    let y = [1.0, 2.0, 2.0, 3.0, 5.0, 1.0, 1.0];
    let (out, rep) = run(&t, &y, ResampleOptions::at_rate(1.0));
    assert_eq!(rep.duplicates_dropped, 1);
    assert_eq!(rep.duplicates_merged, 1);
    assert_eq!(out.values, vec![1.0, 2.0, 4.0, 1.0, 1.0]);
    let strict = ResampleOptions {
        duplicates: DuplicatePolicy::Error,
        ..ResampleOptions::at_rate(1.0)
    };
    let e = resample(&t, None, &[Series::contiguous(&y)], &strict).unwrap_err();
    assert!(e.to_string().contains("index 2"), "{e}");
}

#[test]
fn out_of_order_split_drop_error() {
    let t = [0.0, 1.0, 2.0, 1.5, 2.5, 3.5];
    let y = [1.0; 6];
    let (out, rep) = run(&t, &y, ResampleOptions::at_rate(1.0));
    assert_eq!(rep.out_of_order_splits, 1);
    assert_eq!(rep.n_segments, 2);
    assert_eq!(out.segment_starts, vec![0, 3]);
    let drop = ResampleOptions {
        out_of_order: OrderPolicy::Drop,
        ..ResampleOptions::at_rate(1.0)
    };
    let (out, rep) = run(&t, &y, drop);
    assert_eq!(rep.out_of_order_dropped, 1);
    assert_eq!(rep.n_segments, 1);
    // intervals [-1,0] [0,1] [1,2] [2,2.5] [2.5,3.5]: four full cells, 0.5 s discarded
    assert_eq!(out.rows(), 4);
    assert!((rep.discarded_time_s - 0.5).abs() < 1e-12);
    let err = ResampleOptions {
        out_of_order: OrderPolicy::Error,
        ..ResampleOptions::at_rate(1.0)
    };
    assert!(resample(&t, None, &[Series::contiguous(&y)], &err).is_err());
}

#[test]
fn short_gaps_filled_long_gaps_split() {
    // one missing sample at t = 3 (filled), then 10 missing after t = 6 (split)
    let t = [0.0, 1.0, 2.0, 4.0, 5.0, 6.0, 17.0, 18.0, 19.0];
    let y = [2.0; 9];
    let (out, rep) = run(&t, &y, ResampleOptions::at_rate(1.0));
    assert_eq!(rep.gaps_filled, 1);
    assert!((rep.filled_time_s - 1.0).abs() < 1e-12);
    assert_eq!(rep.gaps_split, 1);
    assert!((rep.split_time_s - 10.0).abs() < 1e-12);
    assert_eq!(rep.n_segments, 2);
    assert_eq!(out.segment_starts, vec![0, 7]);
    assert_eq!(out.rows(), 10);
    assert!(out.values.iter().all(|&v| (v - 2.0).abs() < 1e-12));
}

#[test]
fn chunked_equals_one_shot() {
    let mut lcg = Lcg::new(5);
    let mut next = || lcg.uniform();
    let mut t = vec![0.0];
    for _ in 0..19_999 {
        let last = *t.last().unwrap();
        t.push(last + 0.004 * (0.9 + 0.2 * next()));
    }
    let y: Vec<f64> = (0..20_000).map(|_| next() - 0.5).collect();
    let opts = ResampleOptions::at_rate(250.0);
    let (whole, rep_whole) = run(&t, &y, opts);
    let mut rs = Resampler::<f64>::new(opts, 1).unwrap();
    let mut out = ResampleOutput::new(1);
    for (tc, yc) in t.chunks(777).zip(y.chunks(777)) {
        rs.push(tc, &[Series::contiguous(yc)], &mut out).unwrap();
    }
    let rep = rs.finish(&mut out);
    assert_eq!(out, whole);
    assert_eq!(rep, rep_whole);
    // ±10 % uniform intervals, grid phase randomised by the wandering time line:
    // v̄ → E[Δ²]/(6E[Δ]) = Δ(1 + 0.01/3)/6 (docs/theory.md §5.2 (d)); the first ~100 samples are
    // still phase-locked to the grid (smaller v̄), hence the 5 % tolerance.
    assert!(
        (rep.bridge_var_s / (0.004 * (1.0 + 0.01 / 3.0) / 6.0) - 1.0).abs() < 0.05,
        "{}",
        rep.bridge_var_s
    );
}

#[test]
fn index_time_base_snaps_noisy_stamps() {
    let t: Vec<f64> = (0..200)
        .map(|i| i as f64 * 0.01 + if i % 2 == 0 { 0.001 } else { -0.001 })
        .collect();
    let y: Vec<f64> = (0..200).map(|i| i as f64).collect();
    let opts = ResampleOptions {
        time_base: ResampleTimeBase::Index,
        ..ResampleOptions::at_rate(100.0)
    };
    let (out, rep) = run(&t, &y, opts);
    assert_eq!(out.rows(), 200);
    for (a, b) in out.values.iter().zip(&y) {
        assert!((a - b).abs() < 1e-9);
    }
    assert!(rep.bridge_var_s < 1e-12);
}

#[test]
fn integration_dt_bridges_long_intervals_and_places_increments() {
    // PX4 sensor_combined: one sample integrated over two periods (dt = 2) is not a gap
    let t = [1.0, 2.0, 4.0, 5.0];
    let dt = [1.0, 1.0, 2.0, 1.0];
    let y = [1.0, 2.0, 3.0, 4.0];
    let opts = ResampleOptions::at_rate(1.0);
    let mut rs = Resampler::<f64>::new(opts, 1).unwrap();
    let mut out = ResampleOutput::new(1);
    rs.push_with_dt(&t, &dt, &[Series::contiguous(&y)], &mut out)
        .unwrap();
    let rep = rs.finish(&mut out);
    assert_eq!(rep.gaps_filled + rep.gaps_split, 0);
    assert_eq!(out.values, vec![1.0, 2.0, 3.0, 3.0, 4.0]);
    // increments with dt: a real gap [2, 3] is filled, the increment after it keeps its interval
    let t = [1.0, 2.0, 4.0, 5.0];
    let dt = [1.0, 1.0, 1.0, 1.0];
    let d = [1.0, 2.0, 3.0, 4.0];
    let opts = ResampleOptions {
        sampling: Sampling::Delta,
        ..ResampleOptions::at_rate(1.0)
    };
    let mut rs = Resampler::<f64>::new(opts, 1).unwrap();
    let mut out = ResampleOutput::new(1);
    rs.push_with_dt(&t, &dt, &[Series::contiguous(&d)], &mut out)
        .unwrap();
    let rep = rs.finish(&mut out);
    assert_eq!((rep.gaps_filled, rep.increments_replaced), (1, 0));
    assert_eq!(out.values[..2], [1.0, 2.0]);
    assert_eq!(out.values[3..], [3.0, 4.0]);
    // the filled cell holds the local mean (between the rates seen so far)
    assert!(out.values[2] > 1.0 && out.values[2] < 2.0);
    let mut rs = Resampler::<f64>::new(ResampleOptions::at_rate(1.0), 1).unwrap();
    assert!(
        rs.push_with_dt(
            &t,
            &[1.0, 0.0, 1.0, 1.0],
            &[Series::contiguous(&d)],
            &mut out
        )
        .is_err()
    );
    assert!(
        rs.push_with_dt(&t, &[1.0], &[Series::contiguous(&d)], &mut out)
            .is_err()
    );
}

#[test]
fn bad_options_and_input() {
    let t = [0.0, 1.0, 2.0];
    let y = [0.0; 3];
    assert!(
        resample(
            &t,
            None,
            &[Series::contiguous(&y[..2])],
            &ResampleOptions::at_rate(1.0)
        )
        .is_err()
    );
    assert!(
        resample(
            &t,
            None,
            &[Series::contiguous(&y)],
            &ResampleOptions::at_rate(0.0)
        )
        .is_err()
    );
    let at1 = |t: &[f64], y: &[f64]| {
        resample(
            t,
            None,
            &[Series::contiguous(y)],
            &ResampleOptions::at_rate(1.0),
        )
    };
    let e = at1(&[0.0, f64::NAN, 2.0], &y).unwrap_err();
    assert!(matches!(e, AllanError::NonFiniteTime { .. }));
    let e = at1(&t, &[0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(matches!(e, AllanError::NonFinite { .. }));
}

/// Reference: θ at the stamps (first sample covers `[t0 − dt, t0]`), linear interpolation at
/// the grid, differences × fs — the definition, computed directly.
fn reference_rows(t: &[f64], y: &[f64], dt_in: f64, fs: f64, rows: usize) -> Vec<f64> {
    let mut knots = vec![(t[0] - dt_in, 0.0)];
    for (i, (&ti, &yi)) in t.iter().zip(y).enumerate() {
        let (a, th) = knots[i];
        knots.push((ti, th + yi * (ti - a)));
    }
    let theta = |g: f64| {
        let k = knots
            .partition_point(|&(x, _)| x <= g)
            .clamp(1, knots.len() - 1);
        let ((a, ta), (b, tb)) = (knots[k - 1], knots[k]);
        ta + (tb - ta) * (g - a) / (b - a)
    };
    let g0 = knots[0].0;
    (0..rows)
        .map(|j| (theta(g0 + (j + 1) as f64 / fs) - theta(g0 + j as f64 / fs)) * fs)
        .collect()
}

/// Whole-array resampling with the fast paths on and off.
fn both_paths(
    t: &[f64],
    cols: &[Series<'_, f64>],
    opts: &ResampleOptions,
) -> [Result<(ResampleOutput, ResampleReport)>; 3] {
    [FastPaths::Run, FastPaths::PerSample, FastPaths::None].map(|fast| {
        let mut rs = Resampler::new(*opts, cols.len())?;
        rs.fast_paths = fast;
        resample_with(&mut rs, t, None, cols, opts)
    })
}

/// Same shape, segments and counts; every float within a few ulps (relative 1e-13).
pub(super) fn same_to_rounding(
    a: &(ResampleOutput, ResampleReport),
    b: &(ResampleOutput, ResampleReport),
) -> bool {
    let close = |x: f64, y: f64| {
        (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-13 * (1.0 + x.abs().max(y.abs()))
    };
    let (ra, rb) = (&a.1, &b.1);
    let counts = |r: &ResampleReport| {
        [
            r.n_in,
            r.n_out,
            r.n_segments,
            r.duplicates_dropped,
            r.duplicates_merged,
            r.out_of_order_dropped,
            r.out_of_order_splits,
            r.gaps_filled,
            r.gaps_split,
            r.increments_replaced,
            r.repeated_payloads,
        ]
    };
    let floats = |r: &ResampleReport| {
        let mut v = vec![
            r.filled_time_s,
            r.split_time_s,
            r.discarded_time_s,
            r.bridge_var_s,
        ];
        v.extend(&r.white_psd);
        v
    };
    a.0.k == b.0.k
        && a.0.segment_starts == b.0.segment_starts
        && a.0.values.len() == b.0.values.len()
        && a.0
            .values
            .iter()
            .zip(&b.0.values)
            .all(|(&x, &y)| close(x, y))
        && counts(ra) == counts(rb)
        && floats(ra).len() == floats(rb).len()
        && floats(ra).iter().zip(floats(rb)).all(|(&x, y)| close(x, y))
}

#[test]
fn non_finite_value_in_a_later_chunk_is_at_its_record_index() {
    let t: Vec<f64> = (0..50).map(|i| i as f64).collect();
    let mut y = vec![1.0; 50];
    y[33] = f64::NAN; // row 33: the second chunk's row 13
    let mut rs = Resampler::<f64>::new(ResampleOptions::at_rate(1.0), 1).unwrap();
    let mut out = ResampleOutput::new(1);
    rs.push(&t[..20], &[Series::contiguous(&y[..20])], &mut out)
        .unwrap();
    let e = rs
        .push(&t[20..], &[Series::contiguous(&y[20..])], &mut out)
        .unwrap_err();
    assert_eq!(e, non_finite(1, 33, 0));
}

#[test]
fn non_finite_value_found_while_reading_gives_the_upfront_error() {
    let t: Vec<f64> = (0..50).map(|i| i as f64).collect();
    let mut y = vec![1.0; 100];
    y[71] = f64::INFINITY; // axis 1, row 35
    y[91] = f64::NAN; // axis 1, row 45
    let cols = [0, 1].map(|j| Series::strided(&y, j, 2, 50).unwrap());
    for r in both_paths(&t, &cols, &ResampleOptions::at_rate(1.0)) {
        let e = r.unwrap_err();
        assert!(
            matches!(
                e,
                AllanError::NonFinite {
                    count: 2,
                    first_index: 35,
                    axis: 1
                }
            ),
            "{e:?}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// The run fast path gives bit-for-bit the rows and report of the general per-sample
    /// path, on jittered stamps with gaps, long gaps, repeats and backward steps.
    #[test]
    fn fast_path_equals_general_path(
        kinds in proptest::collection::vec(0u8..40, 3..600),
        jit in proptest::collection::vec(-0.3..0.3f64, 600),
        vals in proptest::collection::vec(-5.0..5.0f64, 600 * 6),
        k_sel in 0usize..5,
        fs_out in 0.3..3.0f64,
        delta in proptest::bool::ANY,
        order in 0u8..2,
    ) {
        let k = [1, 2, 3, 4, 6][k_sel];
        let n = kinds.len();
        let mut t = Vec::with_capacity(n);
        let mut acc = 100.0;
        for (i, &c) in kinds.iter().enumerate() {
            acc += match c {
                0 => 0.0,               // repeated stamp
                1 => -0.7,              // backward step
                2 => 2.0 + jit[i],      // short gap (filled)
                3 => 9.0,               // long gap (split)
                _ => 1.0 + jit[i],      // regular, ±30 % jitter
            };
            t.push(acc);
        }
        let y = &vals[..n * k];
        let cols: Vec<Series<'_, f64>> =
            (0..k).map(|j| Series::strided(y, j, k, n).unwrap()).collect();
        let mut opts = ResampleOptions::at_rate(fs_out);
        opts.input_dt_s = 1.0;
        opts.gap_threshold_s = 1.5;
        opts.split_gap_s = 5.0;
        opts.sampling = if delta { Sampling::Delta } else { Sampling::Average };
        opts.out_of_order = if order == 0 { OrderPolicy::Split } else { OrderPolicy::Drop };
        let [run, per_sample, general] = both_paths(&t, &cols, &opts);
        let (run, per_sample, general) = (run.unwrap(), per_sample.unwrap(), general.unwrap());
        // the run path repeats the per-sample fast path's arithmetic: bit for bit
        // (NaN-aware report comparison: white_psd / bridge_var_s are NaN without data)
        proptest::prop_assert_eq!(&run.0, &per_sample.0);
        proptest::prop_assert_eq!(format!("{:?}", run.1), format!("{:?}", per_sample.1));
        // against the general path: same rows, segments and counts; values to rounding
        // (the fast paths multiply by 1/Δ where the general path divides by Δ)
        proptest::prop_assert!(same_to_rounding(&run, &general), "{:?}\n{:?}", run, general);
        // streaming through push() in chunks takes the same paths
        let mut rs = Resampler::<f64>::new(opts, k).unwrap();
        let mut out = ResampleOutput::new(k);
        for lo in (0..n).step_by(37) {
            let hi = (lo + 37).min(n);
            let c: Vec<Series<'_, f64>> = (0..k)
                .map(|j| Series::strided(&y[lo * k..hi * k], j, k, hi - lo).unwrap())
                .collect();
            rs.push(&t[lo..hi], &c, &mut out).unwrap();
        }
        let rep = rs.finish(&mut out);
        proptest::prop_assert_eq!(&out, &run.0);
        proptest::prop_assert_eq!(format!("{rep:?}"), format!("{:?}", run.1));
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    #[test]
    fn matches_direct_integrate_interpolate_difference(
        steps in proptest::collection::vec(0.7..1.3f64, 3..400),
        vals in proptest::collection::vec(-5.0..5.0f64, 400),
        fs_out in 0.5..2.0f64,
        chunk in 1usize..50,
    ) {
        let mut t = Vec::with_capacity(steps.len());
        let mut acc = 0.0;
        for s in &steps {
            acc += s;
            t.push(acc);
        }
        let y = &vals[..t.len()];
        let mut opts = ResampleOptions::at_rate(fs_out);
        opts.input_dt_s = 1.0;
        opts.gap_threshold_s = 10.0;
        opts.split_gap_s = 10.0;
        let (out, rep) = resample(&t, None, &[Series::contiguous(y)], &opts).unwrap();
        let want = reference_rows(&t, y, 1.0, fs_out, out.rows());
        for (a, b) in out.values.iter().zip(&want) {
            proptest::prop_assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{} vs {}", a, b);
        }
        // every input second is on a row or counted as discarded
        let covered = out.rows() as f64 / fs_out + rep.discarded_time_s;
        proptest::prop_assert!((covered - (t[t.len() - 1] - t[0] + 1.0)).abs() < 1e-9);
        // chunk by chunk gives the same rows
        let mut rs = Resampler::<f64>::new(opts, 1).unwrap();
        let mut o2 = ResampleOutput::new(1);
        for (tc, yc) in t.chunks(chunk).zip(y.chunks(chunk)) {
            rs.push(tc, &[Series::contiguous(yc)], &mut o2).unwrap();
        }
        let rep2 = rs.finish(&mut o2);
        proptest::prop_assert_eq!(&o2, &out);
        proptest::prop_assert_eq!(rep2, rep);
    }
}
