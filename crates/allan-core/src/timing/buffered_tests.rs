//! The buffered-stamps class (docs/theory.md §5.4): FIFO bursts of a uniform clock are
//! recognised in memory, in parallel chunks and in the stream; lost samples, periodic losses,
//! jitter and noisy stamps are not.

use super::repair::{RepairAction, RepairOptions, RepairStage};
use super::{CheckOptions, Defect, StreamCheck, TimeBase, TimeUnit, check};
use crate::io::ChunkStage;
use crate::io::mcap::ImuBatch;
use crate::test_util::{Lcg, rel};

/// Host-arrival stamps of a sensor sampling at `fs` into a FIFO: the host waits 28–48 ms, reads
/// every sample taken by then, one every 1.2–3 ms, and waits again after the last.
fn fifo_stamps(n: usize, fs: f64, t0: f64, seed: u64) -> Vec<f64> {
    let mut lcg = Lcg::new(seed);
    let mut out = Vec::with_capacity(n);
    let mut read = t0;
    while out.len() < n {
        read += 0.028 + 0.020 * lcg.uniform();
        let mut at = read;
        while out.len() < n && t0 + out.len() as f64 / fs <= read {
            out.push(at);
            at += 0.0012 + 0.0018 * lcg.uniform();
        }
        read = at;
    }
    out
}

fn opts(nominal_fs: Option<f64>) -> CheckOptions {
    CheckOptions {
        nominal_fs,
        ..CheckOptions::default()
    }
}

#[test]
fn fifo_bursts_of_a_uniform_clock_are_buffered_stamps() {
    let fs = 99.3;
    let t = fifo_stamps(100_000, fs, 0.0, 1);
    let r = check(&t, &opts(Some(fs))).unwrap();
    assert_eq!(r.defects, vec![Defect::BufferedStamps]);
    assert_eq!(r.time_base, TimeBase::MeanRate);
    // the index rate is the sensor's; the latency is bounded, so over 1000 s it is exact to ~1e-6
    assert!(rel(r.fit_rate_hz, fs) < 1e-5, "{}", r.fit_rate_hz);
    assert_eq!(r.fit_rate_hz, r.mean_rate_hz);
    assert!(r.clock_drift_ppm.abs() < 10.0, "{}", r.clock_drift_ppm);
    // the median interval is the transfer time (1.2–3 ms), not the sample period
    assert!(r.median_dt_s < 0.003 && r.median_dt_s > 0.0012);
    // no sample lost: the waits are counted as waits, not as gaps
    let waits = t
        .windows(2)
        .filter(|w| w[1] - w[0] > r.gap_threshold_s)
        .count();
    assert_eq!((r.n_waits, r.n_gaps, r.missing_samples), (waits, 0, 0));
    assert_eq!(r.missing_time_s, 0.0);
    // arrival − sample time lies within one read cycle (< 48 ms + a burst)
    assert!(r.mean_rate_residual_rms_s < 0.5 * r.long_dt_mean_s);
    assert!(r.long_dt_offgrid > 0.15, "{}", r.long_dt_offgrid);
}

#[test]
fn parallel_chunks_and_the_stream_classify_alike() {
    // > 2^19 intervals: the in-memory check merges several chunks
    let t = fifo_stamps(700_000, 250.0, 1.7e3, 2);
    let whole = check(&t, &opts(None)).unwrap();
    assert_eq!(whole.time_base, TimeBase::MeanRate);
    let mut all = StreamCheck::from_head(&whole, &opts(None));
    for c in t.chunks(4093) {
        all.extend(c);
    }
    let seq = all.finish(true);
    assert_eq!(seq.defects, whole.defects);
    assert_eq!(seq.n_waits, whole.n_waits);
    assert!(rel(seq.mean_rate_hz, whole.mean_rate_hz) < 1e-12);
    assert!(rel(seq.mean_rate_residual_rms_s, whole.mean_rate_residual_rms_s) < 1e-9);
    // the streaming rule: median from a head, every stamp through the pass
    let head = check(&t[..65_536], &opts(None)).unwrap();
    assert_eq!(head.time_base, TimeBase::MeanRate);
    let mut s = StreamCheck::from_head(&head, &opts(None));
    s.extend(&t);
    let r = s.finish(false);
    assert_eq!(r.time_base, TimeBase::MeanRate);
    assert!(rel(r.mean_rate_hz, whole.mean_rate_hz) < 1e-12);
}

#[test]
fn the_repair_stage_passes_buffered_rows_through_at_the_mean_rate() {
    let t = fifo_stamps(30_000, 200.0, 0.0, 3);
    let mut b = ImuBatch::default();
    for (i, &v) in t.iter().enumerate() {
        b.t_ns
            .push(1_700_000_000_000_000_000 + (v * 1e9).round() as i64);
        b.rows.push(std::array::from_fn(|j| (i * 6 + j) as f64));
    }
    let mut st = RepairStage::new(RepairOptions {
        head: 4096,
        ..RepairOptions::default()
    })
    .unwrap();
    let mut out = ImuBatch::default();
    for (tc, rc) in b.t_ns.chunks(1000).zip(b.rows.chunks(1000)) {
        let mut x = ImuBatch {
            t_ns: tc.to_vec(),
            rows: rc.to_vec(),
        };
        st.process(&mut x).unwrap();
        assert!(st.segment_starts().is_empty());
        out.rows.extend(x.rows);
    }
    out.rows.extend(st.finish().unwrap().rows);
    let s = st.summary().unwrap();
    assert_eq!(s.action, RepairAction::MeanRate);
    assert!(s.resample.is_none());
    assert_eq!(out.rows, b.rows);
    let full = check(
        &b.t_ns,
        &CheckOptions {
            unit: TimeUnit::Nanoseconds,
            ..CheckOptions::default()
        },
    )
    .unwrap();
    assert_eq!(full.time_base, TimeBase::MeanRate);
    let f = st.output_rate_hz().unwrap();
    assert!(
        rel(f, full.mean_rate_hz) < 1e-12 && rel(f, 200.0) < 1e-4,
        "{f}"
    );
}

/// A 100 Hz clock keeping the samples where `keep(k)` holds, with stamp noise `noise` (in
/// periods, uniform).
fn kept(n: usize, noise: f64, seed: u64, keep: impl Fn(usize, f64) -> bool) -> Vec<f64> {
    let mut lcg = Lcg::new(seed);
    (0..n)
        .filter_map(|k| {
            let u = lcg.uniform();
            let e = lcg.centred();
            keep(k, u).then_some((k as f64 + noise * e) * 0.01)
        })
        .collect()
}

#[test]
fn lost_samples_jitter_and_noise_are_not_buffered_stamps() {
    let not_buffered = |t: &[f64], what: &str| {
        let r = check(t, &opts(None)).unwrap();
        assert!(
            r.time_base != TimeBase::MeanRate && !r.defects.contains(&Defect::BufferedStamps),
            "{what}: {r:?}"
        );
        assert_eq!(r.n_waits, 0, "{what}");
        r
    };
    // random losses of 1 %, 20 %, 50 %, 70 % (the phase random-walks away from any line)
    for (i, p) in [0.01, 0.2, 0.5, 0.7].into_iter().enumerate() {
        for n in [600, 20_000] {
            let t = kept(n, 0.0, 10 + i as u64, |k, u| k == 0 || u >= p);
            let r = not_buffered(&t, &format!("loss {p}, n {n}"));
            assert!(r.n_gaps > 0);
        }
    }
    // a periodic pattern (3 kept of 10): bounded phase, but the waits are whole periods
    let t = kept(30_000, 0.0, 20, |k, _| k % 10 < 3);
    let r = not_buffered(&t, "3 of 10");
    assert!(r.long_dt_offgrid < 1e-9 && r.mean_rate_residual_rms_s < 0.5 * r.long_dt_mean_s);
    // the same with ±5 % stamp noise: still whole periods to within the noise
    let t = kept(30_000, 0.1, 21, |k, _| k % 10 < 3);
    not_buffered(&t, "3 of 10, noisy");
    // the same with independent ±8 % intervals (the waits spread by √8 of that)
    let mut lcg = Lcg::new(25);
    let mut t = Vec::new();
    let mut at = 0.0;
    for k in 0..30_000 {
        at += 0.01 * (1.0 + 0.16 * lcg.centred());
        if k % 10 < 3 {
            t.push(at);
        }
    }
    let r = not_buffered(&t, "3 of 10, jittered");
    assert!(r.long_dt_offgrid > 0.05 && r.long_dt_offgrid < 0.15);
    // one long dropout in a clean clock; noisy stamps; independent ±8 % intervals
    let t = kept(20_000, 0.0, 22, |k, _| !(5_000..9_000).contains(&k));
    not_buffered(&t, "dropout");
    let t = kept(20_000, 0.1, 23, |_, _| true);
    assert_eq!(not_buffered(&t, "noisy stamps").time_base, TimeBase::Index);
    let mut lcg = Lcg::new(24);
    let mut t = vec![0.0];
    for _ in 0..20_000 {
        let last = t[t.len() - 1];
        t.push(last + 0.01 * (1.0 + 0.16 * lcg.centred()));
    }
    assert_eq!(not_buffered(&t, "jitter").time_base, TimeBase::Resample);
}

#[test]
fn a_backward_step_or_repeated_stamp_keeps_the_old_classes() {
    let mut t = fifo_stamps(20_000, 100.0, 0.0, 4);
    t[5_000] = t[4_999];
    let r = check(&t, &opts(None)).unwrap();
    assert!(r.defects.contains(&Defect::Duplicates) && r.n_waits == 0);
    assert!(r.n_gaps > 1000, "the waits are gaps again: {}", r.n_gaps);
}
