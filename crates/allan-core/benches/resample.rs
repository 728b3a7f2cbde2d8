//! The resampler ([`allan_core::resample`]) on 2²⁰ jittered stamps (1 kHz, ±5 % uniform
//! interval variation) with six axes: the whole-array [`allan_core::resample::resample`] (two
//! chunks in parallel) and the streaming [`allan_core::resample::Resampler`] fed in pieces of
//! 4096 rows (one thread, the register-resident fast path).
//!
//! `cargo bench -p allan-core --bench resample` (see `benches/README.md`).

mod common;

use std::hint::black_box;
use std::time::Duration;

use allan_core::Series;
use allan_core::resample::{ResampleOptions, ResampleOutput, Resampler, resample};
use criterion::{Criterion, SamplingMode, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const K: usize = 6;
const ROWS: usize = 1 << 20;
const PIECE: usize = 4096;

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut t = Vec::with_capacity(ROWS);
    let mut now = 100.0;
    for _ in 0..ROWS {
        now += 1e-3 * (1.0 + rng.random_range(-0.05..0.05));
        t.push(now);
    }
    let y: Vec<f64> = (0..ROWS * K).map(|_| rng.random_range(-1.0..1.0)).collect();
    let cols: Vec<Series<'_, f64>> = (0..K)
        .map(|j| Series::strided(&y, j, K, ROWS).unwrap())
        .collect();
    let opts = ResampleOptions::at_rate(1000.0);
    let mut g = c.benchmark_group("resample/6axes_1M");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(ROWS as u64));
    g.bench_function("whole_array", |b| {
        b.iter(|| resample(black_box(&t), None, &cols, &opts).unwrap())
    });
    g.bench_function("streaming_push", |b| {
        b.iter(|| {
            let mut rs = Resampler::<f64>::new(opts, K).unwrap();
            let mut out = ResampleOutput::new(K);
            for (i, tc) in black_box(&t).chunks(PIECE).enumerate() {
                let lo = i * PIECE;
                let piece: Vec<Series<'_, f64>> = (0..K)
                    .map(|j| Series::strided(&y[lo * K..], j, K, tc.len()).unwrap())
                    .collect();
                rs.push(tc, &piece, &mut out).unwrap();
                out.clear();
            }
            rs.finish(&mut out)
        })
    });
    g.finish();
}

fn main() {
    common::run(Duration::from_secs(3), &[bench]);
}
