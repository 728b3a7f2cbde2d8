//! The weighted model fit ([`allan_core::model::fit`]) on a 50-point exact curve, log-spaced
//! from 0.01 s to 1000 s: the linear IEEE 952 terms, and a model with the nonlinear sinusoid
//! and Gauss-Markov terms; and the diagnosis ([`allan_core::model::diagnose::suggest`]) on a
//! short record's curve.
//!
//! `cargo bench -p allan-core --bench fit` (see `benches/README.md`).

mod common;

use std::hint::black_box;
use std::time::Duration;

use allan_core::model::{Curve, FitOptions, Term, TermKind, diagnose, fit, total_avar};
use criterion::{Criterion, SamplingMode};

fn term(kind: TermKind, value: f64, theta: f64) -> Term {
    Term::new(kind, value, theta)
}

fn fits(c: &mut Criterion) {
    use TermKind::*;
    let tau: Vec<f64> = (0..50)
        .map(|i| 0.01 * (1000.0f64 / 0.01).powf(i as f64 / 49.0))
        .collect();
    let cases: [(&str, Vec<Term>, &[TermKind]); 2] = [
        (
            "linear_5_terms",
            vec![
                term(White, 1.7e-4, 0.0),
                term(Flicker, 3e-5, 0.0),
                term(Rrw, 2e-6, 0.0),
            ],
            &[Quantization, White, Flicker, Rrw, Ramp],
        ),
        (
            "nonlinear_3_terms",
            vec![
                term(White, 1e-3, 0.0),
                term(Sinusoid, 2e-3, 0.8),
                term(GaussMarkov, 4e-4, 40.0),
            ],
            &[White, Sinusoid, GaussMarkov],
        ),
    ];
    let mut g = c.benchmark_group("fit/50_points");
    g.sampling_mode(SamplingMode::Flat);
    for (name, truth, kinds) in &cases {
        let avar: Vec<f64> = tau.iter().map(|&t| total_avar(truth, t)).collect();
        let curve = Curve::new(&tau, &avar, Some(400_000), Some(100.0));
        g.bench_function(*name, |b| {
            b.iter(|| fit(black_box(&curve), kinds, &FitOptions::default(), &[]).unwrap())
        });
    }
    g.finish();
}

/// `model::diagnose::suggest` of white + flicker + RRW on a short record's curve (60 s at 100 Hz,
/// 40 log-spaced τ from 0.01 s to 15 s) that has a sinusoid: every candidate is refitted, the
/// sinusoid, Gauss-Markov and band-limited-white ones with their search of f0 / Tc.
fn suggests(c: &mut Criterion) {
    use TermKind::*;
    let (fs, l) = (100.0, 6_000);
    let tau: Vec<f64> = (0..40)
        .map(|i| 0.01 * (15.0f64 / 0.01).powf(i as f64 / 39.0))
        .collect();
    let truth = [
        term(White, 1e-3, 0.0),
        term(Flicker, 2e-5, 0.0),
        term(Rrw, 2e-6, 0.0),
        term(Sinusoid, 3e-3, 2.0),
    ];
    let avar: Vec<f64> = tau.iter().map(|&t| total_avar(&truth, t)).collect();
    let curve = Curve::new(&tau, &avar, Some(l), Some(fs));
    let mut g = c.benchmark_group("suggest/short_curve");
    g.sampling_mode(SamplingMode::Flat);
    g.bench_function("white_flicker_rrw_with_a_sinusoid", |b| {
        b.iter(|| {
            diagnose::suggest(
                black_box(&curve),
                &[White, Flicker, Rrw],
                &FitOptions::default(),
                &diagnose::SuggestOptions::default(),
            )
            .unwrap()
        })
    });
    g.finish();
}

fn main() {
    common::run(Duration::from_secs(3), &[fits, suggests]);
}
