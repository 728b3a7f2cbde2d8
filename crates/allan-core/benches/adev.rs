//! The overlapping ADEV kernel ([`allan_core::oadev`]) over N and the number of τ, and the
//! direct sums of [`allan_core::reference`] on a small input as the in-process baseline: the
//! run ends with the ratio of their mean times per call.
//!
//! `cargo bench -p allan-core --bench adev` (see `benches/README.md`).

mod common;

use std::cell::Cell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use allan_core::grid::{self, Convention, TauGrid};
use allan_core::{Options, Series, oadev, reference};
use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// `n` white rate samples (unit variance, gravity-sized offset), seeded.
fn white(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let v: f64 = StandardNormal.sample(&mut rng);
            9.81 + v
        })
        .collect()
}

fn options(n_taus: usize) -> Options {
    Options {
        grid: TauGrid::Log { n_taus },
        ..Options::default()
    }
}

/// Total time and calls measured by criterion for one function (`iter_custom`).
#[derive(Default)]
struct Tally {
    time: Cell<Duration>,
    calls: Cell<u64>,
}

impl Tally {
    /// Mean time per call, s (`None` when the bench did not run, e.g. filtered out).
    fn mean_s(&self) -> Option<f64> {
        let calls = self.calls.get();
        (calls > 0).then(|| self.time.get().as_secs_f64() / calls as f64)
    }

    /// Time `iters` calls of `f`, adding them to the tally.
    fn run<R>(&self, iters: u64, f: &mut impl FnMut() -> R) -> Duration {
        let start = Instant::now();
        for _ in 0..iters {
            black_box(f());
        }
        let took = start.elapsed();
        self.time.set(self.time.get() + took);
        self.calls.set(self.calls.get() + iters);
        took
    }
}

/// `oadev` on one axis at 100 log-spaced τ, N = 1e4 … 1e6.
fn over_n(c: &mut Criterion) {
    let mut g = c.benchmark_group("oadev/log100");
    g.sampling_mode(SamplingMode::Flat);
    for n in [10_000, 100_000, 1_000_000] {
        let y = white(n, 1);
        let opts = options(100);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &y, |b, y| {
            b.iter(|| oadev(&[Series::contiguous(black_box(y))], 100.0, &opts).unwrap())
        });
    }
    g.finish();
}

/// `oadev` on one axis of 1e6 samples at 10, 100 and 400 requested τ.
fn over_taus(c: &mut Criterion) {
    let n = 1_000_000;
    let y = white(n, 2);
    let mut g = c.benchmark_group("oadev/n1e6");
    g.sampling_mode(SamplingMode::Flat);
    for n_taus in [10, 100, 400] {
        let opts = options(n_taus);
        g.bench_with_input(BenchmarkId::new("taus", n_taus), &opts, |b, opts| {
            b.iter(|| oadev(&[Series::contiguous(black_box(&y))], 100.0, opts).unwrap())
        });
    }
    g.finish();
}

/// The direct O(L·m) sums and `oadev` on the same small input and grid; returns the ratio of
/// their mean times per call and the grid size.
fn baseline(c: &mut Criterion) -> (Option<f64>, usize) {
    let n = 4096;
    let y = white(n, 3);
    let opts = options(20);
    let ms = grid::cluster_sizes(&opts.grid, n, 1.0, Convention::Nist, opts.stop_ratio).unwrap();
    let (direct, fast) = (Tally::default(), Tally::default());
    let mut g = c.benchmark_group(format!("baseline/n{n}"));
    g.bench_function("reference", |b| {
        b.iter_custom(|iters| {
            direct.run(iters, &mut || {
                ms.iter()
                    .map(|&m| reference::oavar_rate(black_box(&y), m))
                    .sum::<f64>()
            })
        })
    });
    g.bench_function("oadev", |b| {
        b.iter_custom(|iters| {
            fast.run(iters, &mut || {
                oadev(&[Series::contiguous(black_box(&y))], 1.0, &opts).unwrap()
            })
        })
    });
    g.finish();
    let ratio = direct.mean_s().zip(fast.mean_s()).map(|(d, f)| d / f);
    (ratio, ms.len())
}

fn main() {
    let mut c = common::criterion(Duration::from_secs(2));
    over_n(&mut c);
    over_taus(&mut c);
    let (ratio, taus) = baseline(&mut c);
    c.final_summary();
    if let Some(r) = ratio {
        println!("baseline N=4096 taus={taus}: reference / oadev = {r:.0}x");
    }
}
