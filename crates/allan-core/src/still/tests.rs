//! Tests of the still check against independent generators.

use super::*;

/// xorshift + Box–Muller: an independent Gaussian source for the tests.
struct Rng(u64);
impl Rng {
    fn u(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn g(&mut self) -> f64 {
        (-2.0 * self.u().ln()).sqrt() * (std::f64::consts::TAU * self.u()).cos()
    }
}

fn still(n: usize, fs: f64, ng: f64, na: f64, seed: u64) -> (Vec<i64>, Vec<[f64; 6]>) {
    let mut r = Rng(seed | 1);
    let s = fs.sqrt();
    let t = (0..n).map(|k| (k as f64 / fs * 1e9) as i64).collect();
    let rows = (0..n)
        .map(|_| {
            [
                0.01 + ng * s * r.g(),
                -0.02 + ng * s * r.g(),
                0.005 + ng * s * r.g(),
                0.1 + na * s * r.g(),
                -0.2 + na * s * r.g(),
                G0 - 0.05 + na * s * r.g(),
            ]
        })
        .collect();
    (t, rows)
}

#[test]
fn streaming_stats_equal_the_direct_two_pass_ones() {
    let (t, rows) = still(5000, 200.0, 3e-3, 2e-3, 7);
    let mut acc = StillAccumulator::new(StillOptions::default(), true, true).unwrap();
    for (tc, rc) in t.chunks(333).zip(rows.chunks(333)) {
        acc.push(tc, rc);
    }
    acc.fix_window();
    let direct = window_stats_direct(&t, &rows, acc.window_ns * 1e-9);
    assert_eq!(acc.windows.len(), direct.len());
    for (a, d) in acc.windows.iter().zip(&direct) {
        assert_eq!(a.n, d.n);
        for i in 0..6 {
            assert!((a.mean[i] - d.mean[i]).abs() <= 1e-12 * (1.0 + d.mean[i].abs()));
            assert!((a.m2[i] - d.m2[i]).abs() <= 1e-9 * (1e-12 + d.m2[i]));
            assert_eq!(a.min[i], d.min[i]);
            assert_eq!(a.max[i], d.max[i]);
        }
    }
}

#[test]
fn still_noise_at_the_mems_extremes_never_moves() {
    for (seed, (ng, na, fs)) in [
        (1e-4, 1e-4, 100.0),
        (1e-2, 1e-2, 1000.0),
        (3e-3, 5e-3, 250.0),
    ]
    .into_iter()
    .enumerate()
    {
        let (t, rows) = still((fs * 120.0) as usize, fs, ng, na, seed as u64 + 11);
        let r = check(&t, &rows, true, true, &StillOptions::default()).unwrap();
        assert!(
            r.still,
            "false alarm at N = {ng}, {na}, fs = {fs}: {:?}",
            r.moving
        );
        assert_eq!(r.accel_unit, AccelUnit::Si);
        assert!(!r.gyro_looks_deg);
        let (a, b) = r.longest_still.unwrap();
        assert!(a == 0.0 && (b - r.duration_s).abs() < 1e-9);
    }
}

#[test]
fn a_rotation_segment_is_found_and_bounded() {
    let fs = 200.0;
    let (t, mut rows) = still((fs * 100.0) as usize, fs, 2e-3, 2e-3, 5);
    // 0.5 rad/s about z from 40 s to 50 s
    for (k, r) in rows.iter_mut().enumerate() {
        let tk = k as f64 / fs;
        if (40.0..50.0).contains(&tk) {
            r[2] += 0.5;
        }
    }
    let r = check(&t, &rows, true, true, &StillOptions::default()).unwrap();
    assert!(!r.still);
    assert_eq!(r.moving.len(), 1);
    let m = r.moving[0];
    assert_eq!(m.motion, Motion::Rotation);
    assert!(
        (m.start_s - 40.0).abs() <= 1.0 && (m.end_s - 50.0).abs() <= 1.0,
        "{m:?}"
    );
    assert!((m.peak_rotation - 0.5).abs() < 0.1);
    let (a, b) = r.longest_still.unwrap();
    assert!(
        (50.0..=52.0).contains(&a) && (b - r.duration_s).abs() < 1e-9,
        "{a} {b}"
    );
}

#[test]
fn g_and_deg_per_s_are_recognised() {
    let (t, rows) = still(20_000, 200.0, 3e-3, 2e-3, 9);
    let conv: Vec<[f64; 6]> = rows
        .iter()
        .map(|r| {
            let d = 180.0 / std::f64::consts::PI;
            [
                r[0] * d,
                r[1] * d,
                r[2] * d,
                r[3] / G0,
                r[4] / G0,
                r[5] / G0,
            ]
        })
        .collect();
    let r = check(&t, &conv, true, true, &StillOptions::default()).unwrap();
    assert_eq!(r.accel_unit, AccelUnit::G);
    assert!(r.gyro_looks_deg);
    assert!((r.gravity_magnitude - 1.0).abs() < 0.01);
}

#[test]
fn bad_input_is_rejected() {
    assert!(check(&[0], &[[0.0; 6]], true, true, &StillOptions::default()).is_err());
    assert!(check(&[0, 1], &[[0.0; 6]], true, true, &StillOptions::default()).is_err());
    let o = StillOptions {
        window_s: 0.0,
        ..Default::default()
    };
    assert!(StillAccumulator::new(o, true, true).is_err());
}
