use super::*;
use crate::test_util::{Lcg, rel, white};

/// `n` samples at `fs` Hz with temperature `temp(t)` and bias `bias(T)` plus white noise `sigma`.
fn record(
    n: usize,
    fs: f64,
    sigma: f64,
    seed: u64,
    temp: impl Fn(f64) -> f64,
    bias: impl Fn(f64, f64) -> f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let c: Vec<f64> = t.iter().map(|&s| temp(s)).collect();
    let e = white(n, seed);
    let y = t
        .iter()
        .zip(&c)
        .zip(&e)
        .map(|((&s, &cc), &ee)| bias(s, cc) + sigma * ee)
        .collect();
    (t, c, y)
}

#[test]
fn block_means_match_the_direct_definition() {
    let mut g = Lcg::new(7);
    let mut t = 0.0;
    let mut ts = Vec::new();
    for _ in 0..3000 {
        t += 0.005 + 0.02 * g.uniform(); // irregular, sorted
        ts.push(1.0e4 + t);
    }
    let c: Vec<f64> = ts
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if i % 97 == 5 {
                f64::NAN
            } else {
                30.0 + (s * 0.01).sin()
            }
        })
        .collect();
    let y0: Vec<f64> = (0..ts.len()).map(|_| 1e3 + g.centred()).collect();
    let y1: Vec<f64> = (0..ts.len()).map(|_| -2e-3 * g.centred()).collect();
    let fast = block_means(&ts, &c, &[&y0, &y1], 0.7).unwrap();
    let direct = block_means_direct(&ts, &c, &[&y0, &y1], 0.7).unwrap();
    assert_eq!(fast.count, direct.count);
    assert_eq!(fast.n_no_temperature, direct.n_no_temperature);
    assert_eq!(
        fast.n_no_temperature,
        (0..3000).filter(|i| i % 97 == 5).count()
    );
    for (a, b) in fast.t_s.iter().zip(&direct.t_s) {
        assert!(rel(*a, *b) < 1e-13, "{a} {b}");
    }
    for (a, b) in fast.temperature.iter().zip(&direct.temperature) {
        assert!(rel(*a, *b) < 1e-13, "{a} {b}");
    }
    for ax in 0..2 {
        for (a, b) in fast.means[ax].iter().zip(&direct.means[ax]) {
            assert!((a - b).abs() < 1e-12 * b.abs().max(1e-3), "{a} {b}");
        }
    }
}

#[test]
fn px4_offset_clips_and_compensation_subtracts() {
    let p = Px4Poly {
        t_ref: 40.0,
        t_min: 30.0,
        t_max: 50.0,
        x: [0.01, 2e-3, -3e-5, 4e-7],
    };
    for c in [20.0, 30.0, 35.5, 40.0, 49.9, 60.0] {
        assert!(rel(p.offset(c), p.offset_direct(c)) < 1e-14);
    }
    // clipped to TMIN / TMAX as calc_thermal_offsets_3D does
    assert_eq!(p.offset(20.0), p.offset(30.0));
    assert_eq!(p.offset(60.0), p.offset(50.0));
    let d: f64 = 5.0;
    let want = 0.01 + 2e-3 * d - 3e-5 * d * d + 4e-7 * d.powi(3);
    assert!(rel(p.offset(45.0), want) < 1e-14);
    let y = [1.0, 2.0];
    let c = [45.0, 100.0];
    let out = compensate(&y, &c, &p, 1.0).unwrap();
    assert!(rel(out[0], 1.0 - want) < 1e-14 && rel(out[1], 2.0 - p.offset(50.0)) < 1e-14);
    let back = compensate(&out, &c, &p, -1.0).unwrap();
    assert!(rel(back[0], 1.0) < 1e-14 && rel(back[1], 2.0) < 1e-14);
    let e = compensate(&y, &[45.0, f64::NAN], &p, 1.0).unwrap_err();
    assert!(
        e.to_string()
            .contains("1 NaN/inf value(s) (the first at sample 1)"),
        "{e}"
    );
}

#[test]
fn noise_free_cubic_is_recovered() {
    // temperature sweeps 20 → 60 °C and back; bias an exact cubic about 35 °C
    let x = [0.02, 1.5e-3, -4e-5, 6e-7];
    let bias = |_: f64, c: f64| {
        let d = c - 35.0;
        x[0] + x[1] * d + x[2] * d * d + x[3] * d * d * d
    };
    let (t, c, y) = record(
        20_000,
        10.0,
        0.0,
        1,
        |s| 40.0 - 20.0 * (s / 300.0).cos(),
        bias,
    );
    let opts = ThermalOptions {
        t_ref: 35.0,
        ..Default::default()
    };
    let f = thermal_fit(&t, &c, &[&y], &opts).unwrap();
    let a = &f.axes[0];
    // the block means average a curved function over 1 s: exact only to the curvature within
    // a block (~1e-6 relative here)
    for (j, want) in x.iter().enumerate() {
        assert!(
            rel(a.poly.x[j], *want) < 1e-4,
            "x{j}: {} vs {want}",
            a.poly.x[j]
        );
    }
    assert_eq!((f.t_ref, f.block_s), (35.0, 1.0));
    assert!(!f.monotonic && !f.collinear);
}

#[test]
fn noisy_quadratic_coefficients_within_their_sigma_and_significant() {
    // a heating run: 25 → 55 °C, time constant 300 s, 1 h at 100 Hz
    let (c1, c2) = (2e-4, -3e-6);
    let bias = |_: f64, c: f64| c1 * (c - 25.0) + c2 * (c - 25.0).powi(2);
    let (t, c, y) = record(
        360_000,
        100.0,
        5e-3,
        11,
        |s| 55.0 - 30.0 * (-s / 300.0).exp(),
        bias,
    );
    let opts = ThermalOptions {
        t_ref: 25.0,
        degree: 2,
        ..Default::default()
    };
    let f = thermal_fit(&t, &c, &[&y], &opts).unwrap();
    let a = &f.axes[0];
    assert!(a.significant && a.p_value < 1e-10);
    assert!(
        (a.poly.x[1] - c1).abs() < 4.0 * a.sigma[1],
        "{:?} {:?}",
        a.poly.x,
        a.sigma
    );
    assert!(
        (a.poly.x[2] - c2).abs() < 4.0 * a.sigma[2],
        "{:?} {:?}",
        a.poly.x,
        a.sigma
    );
    assert!(rel(a.poly.x[1], c1) < 0.05 && rel(a.poly.x[2], c2) < 0.05);
    // white noise: the residual noise estimate is the truth, no inflation to speak of
    assert!(rel(a.noise_sigma, 5e-3) < 0.05, "{}", a.noise_sigma);
    assert!(a.ar1 < 0.1);
    assert!(f.monotonic && f.collinear && f.direction == 1);
    assert!(!a.hysteresis.testable && a.hysteresis.reason.contains("only rises"));
}

#[test]
fn no_thermal_effect_is_not_significant() {
    let mut false_alarms = 0;
    for seed in 0..20 {
        let (t, c, y) = record(
            60_000,
            50.0,
            1e-2,
            100 + seed,
            |s| 40.0 + 8.0 * (s / 90.0).sin(),
            |_, _| 0.0,
        );
        let f = thermal_fit(&t, &c, &[&y], &ThermalOptions::default()).unwrap();
        let a = &f.axes[0];
        false_alarms += usize::from(a.significant || a.hysteresis.detected);
        assert!(a.hysteresis.testable);
    }
    // alpha = 1e-3 per test, two tests, 20 seeds: any false alarm is unexpected
    assert_eq!(false_alarms, 0);
}

/// First-order lag of `c(t)` with time constant `tau` (exact for a sampled input held between
/// samples).
fn lagged(t: &[f64], c: &[f64], tau: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(c.len());
    let mut s = c[0];
    for i in 0..c.len() {
        if i > 0 {
            let a = (-(t[i] - t[i - 1]) / tau).exp();
            s = a * s + (1.0 - a) * c[i - 1];
        }
        out.push(s);
    }
    out
}

#[test]
fn hysteresis_of_a_lagging_die_is_detected_and_absent_without_lag() {
    // case temperature 30 ± 10 °C with a 20 min period; the bias follows the die temperature,
    // which lags the case by 60 s
    let fs = 20.0;
    let n = (3.0 * 3600.0 * fs) as usize;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let case: Vec<f64> = t
        .iter()
        .map(|s| 30.0 + 10.0 * (2.0 * std::f64::consts::PI * s / 1200.0).sin())
        .collect();
    let die = lagged(&t, &case, 60.0);
    let e = white(n, 5);
    let k = 1e-3;
    let y_lag: Vec<f64> = die
        .iter()
        .zip(&e)
        .map(|(d, w)| k * (d - 30.0) + 2e-3 * w)
        .collect();
    let y_now: Vec<f64> = case
        .iter()
        .zip(&e)
        .map(|(d, w)| k * (d - 30.0) + 2e-3 * w)
        .collect();
    let f = thermal_fit(&t, &case, &[&y_lag, &y_now], &ThermalOptions::default()).unwrap();
    let (lag, now) = (&f.axes[0].hysteresis, &f.axes[1].hysteresis);
    assert!(lag.testable && lag.detected, "{lag:?}");
    // heating: the die is colder than the case, so its bias is lower: heating minus cooling
    // ≈ −2k·lag·mean|dT/dt| (mean |dT/dt| of a sine = 4A/P) to first order in ω·lag
    assert!(lag.width < 0.0);
    let mean_slope = 4.0 * 10.0 / 1200.0;
    assert!(
        rel(-lag.width, 2.0 * k * 60.0 * mean_slope) < 0.2,
        "{}",
        lag.width
    );
    assert!(now.testable && !now.detected, "{now:?}");
    assert!(!f.monotonic && !f.collinear);
}

#[test]
fn bad_inputs_are_one_line_errors() {
    let t = [0.0, 1.0, 2.0];
    let y = [1.0, 2.0, 3.0];
    let e = thermal_fit(&t, &[30.0; 3], &[&y], &ThermalOptions::default()).unwrap_err();
    assert!(e.to_string().contains("is constant (30 °C"), "{e}");
    let o = ThermalOptions {
        degree: 4,
        ..Default::default()
    };
    assert!(
        thermal_fit(&t, &[1.0, 2.0, 3.0], &[&y], &o)
            .unwrap_err()
            .to_string()
            .contains("1, 2 or 3")
    );
    let e = thermal_fit(&t, &[1.0, 2.0, 3.0], &[&y], &ThermalOptions::default()).unwrap_err();
    assert!(e.to_string().contains("needs at least 6"), "{e}");
    let e = thermal_fit(
        &[0.0, 2.0, 1.0],
        &[1.0, 2.0, 3.0],
        &[&y],
        &ThermalOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("non-decreasing"), "{e}");
    let e = thermal_fit(&t, &[1.0, 2.0], &[&y], &ThermalOptions::default()).unwrap_err();
    assert!(e.to_string().contains("one value per sample"), "{e}");
}

#[test]
fn invert_matches_a_known_inverse() {
    let a = [4.0, 2.0, 0.6, 2.0, 2.0, 0.5, 0.6, 0.5, 3.0];
    let inv = fit::invert(&a, 3).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            let v: f64 = (0..3).map(|k| a[i * 3 + k] * inv[k * 3 + j]).sum();
            assert!((v - f64::from(u8::from(i == j))).abs() < 1e-14);
        }
    }
    assert!(fit::invert(&[1.0, 2.0, 2.0, 4.0], 2).is_none());
}
