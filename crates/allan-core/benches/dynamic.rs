//! The dynamic (sliding-window) OADEV of a 3 h, 1 kHz axis (10.8 M samples), window 10 min,
//! steps 1 min and 6 s, octave τ up to W/4, with the in-process baseline: the plain `oadev` of each
//! window's samples (what a per-window loop costs). Also the whole `stationarity::analyze`.
//!
//! `cargo bench -p allan-core --bench dynamic` — prints the times and the ratio; no Criterion
//! (one run of each takes seconds).

use std::hint::black_box;
use std::time::Instant;

use allan_core::grid::TauGrid;
use allan_core::phase::integrate_rate;
use allan_core::stationarity::{StationarityOptions, analyze, dynamic};
use allan_core::{Options, Series, oadev};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn main() {
    let fs = 1000.0;
    let n = 3 * 3600 * 1000;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut walk = 0.0;
    let y: Vec<f64> = (0..n)
        .map(|_| {
            let a: f64 = StandardNormal.sample(&mut rng);
            let b: f64 = StandardNormal.sample(&mut rng);
            walk += 1e-3 * b;
            9.81 + a + walk
        })
        .collect();
    let w = 600_000usize;
    let ms: Vec<usize> = (0..20)
        .map(|k| 1usize << k)
        .filter(|&m| m <= w / 4)
        .collect();
    let theta = integrate_rate(&Series::contiguous(&y), 0).unwrap();
    let opts = Options {
        grid: TauGrid::Explicit(ms.iter().map(|&m| m as f64 / fs).collect()),
        stop_ratio: 2.0,
        ..Options::default()
    };
    println!(
        "dynamic OADEV, N = {n} (3 h at 1 kHz), W = {w} (10 min), {} octave τ",
        ms.len()
    );
    for s in [60_000usize, 6_000] {
        let t0 = Instant::now();
        let fast = dynamic::dynamic_avar(&theta, w, s, &ms).unwrap();
        let t_fast = t0.elapsed().as_secs_f64();
        let n_win = fast[0].len();
        // Baseline: oadev of every `every`-th window, scaled to all windows.
        let every = n_win / 12;
        let t1 = Instant::now();
        let mut worst = 0.0f64;
        let mut done = 0;
        for k in (0..n_win).step_by(every) {
            let a = k * s;
            let r = oadev(&[Series::contiguous(&y[a..a + w])], fs, &opts).unwrap();
            for (i, v) in r.avar[0].iter().enumerate() {
                worst = worst.max((v - fast[i][k]).abs() / v);
            }
            done += 1;
            black_box(&r);
        }
        let t_base = t1.elapsed().as_secs_f64() * n_win as f64 / done as f64;
        println!("  S = {s}: {n_win} windows");
        println!("    fast (prefix sums at the window bounds; phase excluded): {t_fast:.3} s");
        println!("    baseline (oadev per window; {done} of {n_win} timed, scaled): {t_base:.3} s");
        println!(
            "    baseline / fast = {:.1}x; largest relative difference {worst:.1e}",
            t_base / t_fast
        );
    }

    let t2 = Instant::now();
    let st = analyze(&y, fs, &StationarityOptions::default()).unwrap();
    let t_all = t2.elapsed().as_secs_f64();
    black_box(&st);

    println!("  whole stationarity::analyze (defaults: W = L/6, S = W/8): {t_all:.3} s");
}
