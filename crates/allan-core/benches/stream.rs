//! The streaming estimator ([`allan_core::adev::stream::StreamOadev`]): six interleaved axes of
//! 2²⁰ samples (6.3 million values) pushed in pieces of 4096 rows (as the MCAP reader feeds it), then finished.
//!
//! `cargo bench -p allan-core --bench stream` (see `benches/README.md`).

mod common;

use std::hint::black_box;
use std::time::Duration;

use allan_core::adev::stream::StreamOadev;
use allan_core::grid::{self, Convention, TauGrid};
use criterion::{Criterion, SamplingMode, Throughput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const K: usize = 6;
const ROWS: usize = 1 << 20;
const PIECE: usize = 4096;

fn push(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let rows: Vec<f64> = (0..ROWS * K)
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    let ms = grid::cluster_sizes(
        &TauGrid::Log { n_taus: 100 },
        ROWS,
        1.0,
        Convention::Nist,
        4.0,
    )
    .unwrap();
    let mut g = c.benchmark_group("stream");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(ROWS as u64));
    g.bench_function("push_6axes_1M_log100", |b| {
        b.iter(|| {
            let mut s = StreamOadev::new(K, ms.clone()).unwrap();
            for piece in black_box(&rows).chunks(PIECE * K) {
                s.push(piece).unwrap();
            }
            s.finish(100.0).unwrap()
        })
    });
    g.finish();
}

fn main() {
    common::run(Duration::from_secs(5), &[push]);
}
