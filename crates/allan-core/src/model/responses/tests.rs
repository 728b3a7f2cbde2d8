use std::f64::consts::{LN_2, PI};

use super::*;
use crate::adev::family::deviation;
use crate::adev::oadev::Options;
use crate::grid::TauGrid;
use crate::series::Series;
use crate::simulate::{AxisSpec, simulate_axis};
use crate::test_util::{rel, resonance, term};

const TAU0: f64 = 0.01;

fn rec(l: usize) -> Record {
    Record {
        tau0: TAU0,
        n_rate_samples: l,
    }
}

/// Asserts `rel(got, want) < tol`; a failure names the term and the case.
#[track_caller]
fn assert_rel(kind: TermKind, case: std::fmt::Arguments<'_>, got: f64, want: f64, tol: f64) {
    assert!(rel(got, want) < tol, "{kind:?} {case}: {got} vs {want}");
}

/// The Monte Carlo mean of `n` replicas, from their sum and sum of squares `(s1, s2)`, against
/// the response `want`: within 4 standard errors (asserted; a failure names the term and the
/// case). Returns the relative difference `|mean/want − 1|`.
#[track_caller]
fn assert_mc_mean(
    kind: TermKind,
    case: std::fmt::Arguments<'_>,
    (s1, s2): (f64, f64),
    n: f64,
    want: f64,
) -> f64 {
    let mean = s1 / n;
    let sd = ((s2 / n - mean * mean).max(0.0) * n / (n - 1.0)).sqrt();
    let se = sd / n.sqrt();
    assert!(
        (mean - want).abs() < 4.0 * se,
        "{kind:?} {case}: MC {mean:.5e} ± {se:.2e} vs response {want:.5e}"
    );
    (mean / want - 1.0).abs()
}

/// Every stochastic term of the registry with a representative θ.
fn stochastic() -> Vec<Term> {
    vec![
        term(TermKind::Quantization, 1.0, 0.0),
        term(TermKind::White, 1.0, 0.0),
        term(TermKind::Flicker, 1.0, 0.0),
        term(TermKind::Rrw, 1.0, 0.0),
        term(TermKind::GaussMarkov, 1.0, 0.37),
        resonance(1.0, 3.0, 6.0),
        Term {
            kind: TermKind::DecimatedWhite,
            value: 1.0,
            theta: 0.0183,
            theta2: TAU0,
        },
    ]
}

/// The engine's AVAR (from the phase covariance `K`) is every term's closed-form AVAR
/// ([`TermKind::shape`], tested against the PSD integrals in `terms`): this pins the constants
/// of the `K` table.
#[test]
fn the_phase_covariances_reproduce_every_closed_form_avar() {
    for t in stochastic() {
        let cov = PhaseCov::of(t.kind, t.theta, t.theta2, TAU0).unwrap();
        for m in [1usize, 2, 3, 10, 77, 1000, 50_000] {
            let tau = m as f64 * TAU0;
            let got = avar_lin(&cov, m) / (tau * tau);
            let want = t.kind.shape(tau, t.theta, t.theta2);
            assert_rel(t.kind, format_args!("m={m}"), got, want, 1e-7);
        }
    }
}

#[test]
fn hadamard_closed_forms() {
    let r = rec(1_000_000);
    for m in [1usize, 4, 100, 9000] {
        let tau = m as f64 * TAU0;
        let h = |k: TermKind, th: f64| k.response(Response::Hvar, tau, th, 0.0, &r);
        assert!(rel(h(TermKind::White, 0.0), 1.0 / tau) < 1e-10);
        let fl = (8.0 * LN_2 - 3.0 * 3f64.ln()) / (2.0 * PI);
        assert!(rel(h(TermKind::Flicker, 0.0), fl) < 1e-10, "{m}");
        // the published ratio HVAR/AVAR of flicker FM: (4 ln 2 − 1.5 ln 3)/(2 ln 2) = 0.8113
        assert!(
            (h(TermKind::Flicker, 0.0) / TermKind::Flicker.shape(tau, 0.0, 0.0) - 0.8113).abs()
                < 1e-4
        );
        assert!(rel(h(TermKind::Rrw, 0.0), tau / 6.0) < 1e-10);
        assert!(rel(h(TermKind::Quantization, 0.0), 10.0 / (3.0 * tau * tau)) < 1e-12);
        assert_eq!(h(TermKind::Ramp, 0.0), 0.0);
        // the sinusoid: (8/3) sin⁶x/x² against its line of power 1/2
        let f0 = 1.3;
        let x = PI * f0 * tau;
        assert!(
            rel(
                h(TermKind::Sinusoid, f0),
                4.0 / 3.0 * x.sin().powi(6) / (x * x)
            ) < 1e-12
        );
    }
}

/// MVAR, independently of the γ(k) bookkeeping: the coefficient vector of `S` on the phase
/// points written out, `Σ_ij a_i a_j K(i − j)` by a double loop.
fn mvar_brute(cov: &PhaseCov, m: usize) -> f64 {
    let mut a = vec![0.0; 3 * m];
    for i in 0..m {
        a[i] += 1.0;
        a[i + m] -= 2.0;
        a[i + 2 * m] += 1.0;
    }
    let mut e = 0.0;
    for (i, ai) in a.iter().enumerate() {
        for (j, aj) in a.iter().enumerate() {
            e += ai * aj * cov.at(i as i64 - j as i64);
        }
    }
    let tau = m as f64 * TAU0;
    e / (2.0 * (m * m) as f64 * tau * tau)
}

/// TOTVAR brute force: the reflected series' coefficients on the original points, centre by
/// centre, over a short record.
fn totvar_brute(cov: &PhaseCov, m: usize, np: usize) -> f64 {
    let reflect = |k: i64| -> Vec<(i64, f64)> {
        let top = np as i64 - 1;
        if k < 0 {
            vec![(0, 2.0), (-k, -1.0)]
        } else if k > top {
            vec![(top, 2.0), (2 * top - k, -1.0)]
        } else {
            vec![(k, 1.0)]
        }
    };
    let mi = m as i64;
    let mut total = 0.0;
    for c in 1..(np as i64 - 1) {
        let mut a = vec![0.0; np];
        for (k, w) in [(c - mi, 1.0), (c, -2.0), (c + mi, 1.0)] {
            for (i, v) in reflect(k) {
                a[i as usize] += w * v;
            }
        }
        let nz: Vec<(usize, f64)> = a
            .iter()
            .copied()
            .enumerate()
            .filter(|p| p.1 != 0.0)
            .collect();
        for &(i, ai) in &nz {
            for &(j, aj) in &nz {
                total += ai * aj * cov.at(i as i64 - j as i64);
            }
        }
    }
    let tau = m as f64 * TAU0;
    total / (2.0 * tau * tau * (np - 2) as f64)
}

#[test]
fn modified_and_total_sums_equal_their_brute_force() {
    for t in stochastic() {
        let cov = PhaseCov::of(t.kind, t.theta, t.theta2, TAU0).unwrap();
        for m in [1usize, 2, 5, 16] {
            let tau = m as f64 * TAU0;
            let got = mvar_lin(&cov, m) / (tau * tau);
            let want = mvar_brute(&cov, m);
            assert_rel(t.kind, format_args!("MVAR m={m}"), got, want, 1e-9);
            for np in [2 * m + 1, 2 * m + 7, 101] {
                let got = totvar_lin(&cov, m, np) / (tau * tau);
                let want = totvar_brute(&cov, m, np);
                assert_rel(
                    t.kind,
                    format_args!("TOTVAR m={m} np={np}"),
                    got,
                    want,
                    1e-9,
                );
            }
        }
    }
}

/// Past [`DIRECT`] terms the sums are integrated: against the direct sums at m = 6000 and 20 000.
#[test]
fn quadrature_of_long_sums_equals_the_direct_sums() {
    for t in stochastic() {
        let cov = PhaseCov::of(t.kind, t.theta, t.theta2, TAU0).unwrap();
        for m in [6000usize, 20_000] {
            let (mi, mf) = (m as i64, m as f64);
            let direct_m = (mf * gamma(&cov, mi, 0, &PhaseCov::at)
                + 2.0
                    * (1..mi)
                        .map(|k| (mf - k as f64) * gamma(&cov, mi, k, &PhaseCov::at))
                        .sum::<f64>())
                / (2.0 * mf * mf);
            let got = mvar_lin(&cov, m);
            assert_rel(t.kind, format_args!("MVAR m={m}"), got, direct_m, 1e-8);
            let np = 7 * m + 3;
            let edges: f64 = (1..mi).map(|c| edge(&cov, mi, c, &PhaseCov::at)).sum();
            let direct_t = ((np - 2 * m) as f64 * 2.0 * avar_lin(&cov, m) + 2.0 * edges)
                / (2.0 * (np - 2) as f64);
            let got = totvar_lin(&cov, m, np);
            assert_rel(t.kind, format_args!("TOTVAR m={m}"), got, direct_t, 1e-8);
        }
    }
}

#[test]
fn modified_closed_forms_and_published_ratios() {
    let r = rec(10_000_000);
    for m in [1usize, 3, 64, 5000, 100_000] {
        let tau = m as f64 * TAU0;
        let mv = |k: TermKind, th: f64| k.response(Response::Mvar, tau, th, 0.0, &r);
        // white phase noise: 3τ₀/τ³ (slope τ⁻³, white rate noise's τ⁻¹)
        assert!(
            rel(mv(TermKind::Quantization, 0.0), 3.0 * TAU0 / tau.powi(3)) < 1e-12,
            "{m}"
        );
        assert!(rel(mv(TermKind::Ramp, 0.0), 0.5 * tau * tau) < 1e-12);
        let tv = TermKind::Ramp.response(Response::Tvar, tau, 0.0, 0.0, &r);
        assert!(rel(tv, tau.powi(4) / 6.0) < 1e-12);
        let f0 = 0.7;
        let (x, y) = (PI * f0 * tau, PI * f0 * TAU0);
        let want = x.sin().powi(6) / (x * x * (m * m) as f64 * y.sin().powi(2));
        assert!(rel(mv(TermKind::Sinusoid, f0), want) < 1e-10);
    }
    // m = 1: MVAR is AVAR
    for t in stochastic() {
        let a = t.kind.response(Response::Mvar, TAU0, t.theta, t.theta2, &r);
        assert!(
            rel(a, t.kind.shape(TAU0, t.theta, t.theta2)) < 1e-9,
            "{:?}",
            t.kind
        );
    }
    // large m: the MVAR/AVAR ratios of SP 1065 (white FM 0.50, flicker FM 0.67, RW FM 0.82)
    let tau = 100_000.0 * TAU0;
    for (k, want, tol) in [
        (TermKind::White, 0.5, 1e-4),
        (TermKind::Flicker, 0.674, 2e-3),
        (TermKind::Rrw, 0.824, 2e-3),
    ] {
        let ratio = k.response(Response::Mvar, tau, 0.0, 0.0, &r) / k.shape(tau, 0.0, 0.0);
        assert!((ratio - want).abs() < tol, "{k:?}: {ratio}");
    }
}

/// Howe's TOTVAR bias (*SP 1065* §5.2.11): `TOTVAR/AVAR ≈ 1 − a τ/T`, a = 0 (white FM),
/// 1/(3 ln 2) (flicker FM), 3/4 (RW FM), for τ ≪ T.
#[test]
fn total_variance_has_the_published_bias() {
    let m = 3000usize;
    for (k, a) in [
        (TermKind::White, 0.0),
        (TermKind::Flicker, 1.0 / (3.0 * LN_2)),
        (TermKind::Rrw, 0.75),
    ] {
        for t_over_tau in [20usize, 100] {
            let l = m * t_over_tau;
            let tau = m as f64 * TAU0;
            let ratio =
                k.response(Response::Totvar, tau, 0.0, 0.0, &rec(l)) / k.shape(tau, 0.0, 0.0);
            let a_eff = (1.0 - ratio) * t_over_tau as f64;
            assert!(
                (a_eff - a).abs() < 0.01,
                "{k:?} T/τ={t_over_tau}: a = {a_eff}, published {a}"
            );
        }
    }
}

#[test]
fn ramp_and_sinusoid_totals_equal_their_direct_sums() {
    let (m, l) = (37usize, 1000usize);
    let tau = m as f64 * TAU0;
    let np = l + 1;
    // ramp: phase t²/2 on the reflected series, summed centre by centre
    let p = |k: i64| -> f64 {
        let top = np as i64 - 1;
        let q = |j: i64| 0.5 * (j as f64 * TAU0).powi(2);
        if k < 0 {
            2.0 * q(0) - q(-k)
        } else if k > top {
            2.0 * q(top) - q(2 * top - k)
        } else {
            q(k)
        }
    };
    let mi = m as i64;
    let direct: f64 = (1..np as i64 - 1)
        .map(|c| (p(c - mi) - 2.0 * p(c) + p(c + mi)).powi(2))
        .sum::<f64>()
        / (2.0 * tau * tau * (np - 2) as f64);
    let got = TermKind::Ramp.response(Response::Totvar, tau, 0.0, 0.0, &rec(l));
    assert!(rel(got, direct) < 1e-12, "{got} vs {direct}");
    // sinusoid: the geometric sums against the pairs summed one by one
    let f0 = 0.9;
    let w = 2.0 * PI * f0;
    let k = |d: i64| (w * d as f64 * TAU0).cos() / (2.0 * w * w);
    let d2 = 6.0 * k(0) - 8.0 * k(mi) + 2.0 * k(2 * mi);
    let edges: f64 = (1..mi)
        .map(|c| {
            10.0 * k(0) - 4.0 * k(mi - c) - 8.0 * k(c) + 4.0 * k(c + mi) + 4.0 * k(mi - 2 * c)
                - 2.0 * k(2 * c)
                - 4.0 * k(mi)
        })
        .sum();
    let want = ((np - 2 * m) as f64 * d2 + 2.0 * edges) / (2.0 * tau * tau * (np - 2) as f64);
    let got = TermKind::Sinusoid.response(Response::Totvar, tau, f0, 0.0, &rec(l));
    assert!(rel(got, want) < 1e-9, "{got} vs {want}");
    // the interior alone is the AVAR: d2/(2τ²)
    assert!(rel(d2 / (2.0 * tau * tau), sinusoid_shape(tau, f0)) < 1e-10);
}

#[test]
fn names_and_missing_inputs() {
    assert_eq!(CurveStat::parse("overlapping").unwrap(), CurveStat::Allan);
    assert_eq!(
        CurveStat::parse("non-overlapping").unwrap(),
        CurveStat::Allan
    );
    for (name, resp) in [
        ("mdev", Response::Mvar),
        ("tdev", Response::Tvar),
        ("hdev", Response::Hvar),
        ("ohdev", Response::Hvar),
        ("totdev", Response::Totvar),
    ] {
        let s = CurveStat::parse(name).unwrap();
        assert_eq!(s.response().unwrap(), resp);
        assert_eq!(s.name(), name);
    }
    let e = CurveStat::parse("pdev").unwrap_err().to_string();
    assert!(
        e.contains("'overlapping'") && e.contains("'totdev'") && e.contains("\"pdev\""),
        "{e}"
    );
    let none = Record {
        tau0: f64::NAN,
        n_rate_samples: 0,
    };
    assert!(
        TermKind::White
            .response(Response::Mvar, 1.0, 0.0, 0.0, &none)
            .is_nan()
    );
    assert!(TermKind::White.response(Response::Avar, 1.0, 0.0, 0.0, &none) == 1.0);
    // TOTVAR needs the record length, and m ≤ L/2
    assert!(
        TermKind::White
            .response(Response::Totvar, 1.0, 0.0, 0.0, &rec(0))
            .is_nan()
    );
    assert!(
        TermKind::White
            .response(Response::Totvar, 1.0, 0.0, 0.0, &rec(150))
            .is_nan()
    );
}

/// Each term's own simulator (`crate::simulate`, interval averages) against its response: the
/// mean of `R` replicas of each estimator within 4 standard errors of the response (the standard
/// error from the replicas' own scatter), at m where the simulator is exact (below). Prints the
/// largest relative difference per estimator (`--nocapture`).
#[test]
fn monte_carlo_of_each_terms_simulator() {
    let (fs, l, reps) = (100.0, 4096usize, 150u64);
    let ms = [2usize, 8, 32, 128];
    let stats = [
        (Statistic::Mdev, Response::Mvar),
        (Statistic::Tdev, Response::Tvar),
        (Statistic::Ohdev, Response::Hvar),
        (Statistic::Hdev, Response::Hvar),
        (Statistic::Totdev, Response::Totvar),
    ];
    let mut terms = stochastic();
    terms.push(term(TermKind::Ramp, 1.0, 0.0));
    terms.push(term(TermKind::Sinusoid, 1.0, 1.7));
    let r = Record {
        tau0: 1.0 / fs,
        n_rate_samples: l,
    };
    let mut worst = vec![0.0f64; stats.len()];
    for t in &terms {
        // flicker's simulator is a discrete 1/f filter (the continuous floor for m ≳ 16);
        // decimated white's a 16-sub-sample FIR, which differs from the continuous kernel of the
        // term by ~1 % in the variance of the first τ (docs/theory.md §2.8): both from m = 32
        let ms_t: Vec<usize> = if matches!(t.kind, TermKind::Flicker | TermKind::DecimatedWhite) {
            vec![32, 128]
        } else {
            ms.to_vec()
        };
        let opts = Options {
            grid: TauGrid::Explicit(ms_t.iter().map(|&m| m as f64 / fs).collect()),
            ..Options::default()
        };
        // sums[stat][m] of the estimates and their squares, one simulation per replica
        let mut sums = vec![vec![(0.0f64, 0.0f64); ms_t.len()]; stats.len()];
        for seed in 0..reps {
            let spec = AxisSpec {
                terms: vec![*t],
                bias: 0.0,
            };
            let y = simulate_axis(&spec, fs, l, 1000 + seed, 0).unwrap();
            for (s, &(stat, _)) in stats.iter().enumerate() {
                let out = deviation(&[Series::contiguous(&y)], fs, stat, &opts).unwrap();
                for (i, v) in out.avar[0].iter().enumerate() {
                    sums[s][i].0 += v;
                    sums[s][i].1 += v * v;
                }
            }
        }
        for (s, &(stat, resp)) in stats.iter().enumerate() {
            for (i, &m) in ms_t.iter().enumerate() {
                let want = t.response(resp, m as f64 / fs, &r);
                let n = reps as f64;
                let mean = sums[s][i].0 / n;
                if t.kind == TermKind::Ramp {
                    // deterministic: every replica is the response (HVAR's 0 up to rounding)
                    let tol = if resp == Response::Hvar {
                        1e-20
                    } else {
                        1e-9 * want
                    };
                    assert!(
                        (mean - want).abs() <= tol,
                        "ramp {stat:?} m={m}: {mean} vs {want}"
                    );
                    continue;
                }
                let d = assert_mc_mean(t.kind, format_args!("{stat:?} m={m}"), sums[s][i], n, want);
                worst[s] = worst[s].max(d);
            }
        }
    }
    for (s, &(stat, _)) in stats.iter().enumerate() {
        eprintln!(
            "MC vs response, {stat:?}: max relative difference {:.2} %",
            100.0 * worst[s]
        );
    }
}

#[test]
fn merge_takes_the_long_estimator_from_where_its_edf_is_larger() {
    let tot = CurveStat::parse("totdev").unwrap();
    let ta = [1.0, 2.0, 4.0, 8.0];
    let (va, ea) = ([1.0, 2.0, 3.0, 4.0], [100.0, 50.0, 10.0, 2.0]);
    let tb = [2.0, 4.0, 8.0, 16.0];
    let (vb, eb) = ([20.0, 30.0, 40.0, 50.0], [40.0, 12.0, 4.0, 2.5]);
    let m = merge_long_tau((&ta, &va, &ea), (&tb, &vb, &eb), tot).unwrap();
    assert_eq!(m.tau, [1.0, 2.0, 4.0, 8.0, 16.0]);
    assert_eq!(m.avar, [1.0, 2.0, 30.0, 40.0, 50.0]);
    assert_eq!(m.stats[1], CurveStat::Allan);
    assert_eq!(m.stats[2], tot);
    assert_eq!((m.from_tau, m.n_replaced, m.n_added), (4.0, 2, 1));
    // never more EDF and no longer τ: the Allan curve as it is
    let m = merge_long_tau((&ta, &va, &ea), (&tb[..3], &vb[..3], &[1.0, 1.0, 1.0]), tot).unwrap();
    assert_eq!(m.avar, va);
    assert!(m.from_tau.is_nan());
    // a larger EDF at a short τ alone (then smaller again) does not switch
    let spurious = [60.0, 9.0, 4.0, 2.5];
    let m = merge_long_tau((&ta, &va, &ea), (&tb, &vb, &spurious), tot).unwrap();
    assert_eq!(m.from_tau, 8.0);
    assert_eq!(m.avar, [1.0, 2.0, 3.0, 40.0, 50.0]);
    assert!(merge_long_tau((&ta, &va, &ea), (&tb, &vb, &eb), CurveStat::Allan).is_err());
    assert!(merge_long_tau((&ta, &va[..2], &ea), (&tb, &vb, &eb), tot).is_err());
}

mod window_stats;

/// The resonance's lag table by the `w^d` recurrence equals `K(d)` with one complex
/// exponential a lag (`PhaseCov::at`), across f0 from 10⁻³ fs (slow decay, where most lags use
/// the direct formula's cancellation) to near Nyquist, Q from 0.6 to 200, 10⁵ lags. The
/// tolerance is relative to the table's largest entry: the recurrence's rounding is a few ε of
/// `|w^d| ≤ 1` against the polynomial part's growth.
#[test]
fn resonance_lag_table_equals_the_lag_by_lag_kernel() {
    let n = 100_000;
    for &f0 in &[0.1, 1.3, 9.6, 31.0, 49.0] {
        for &q in &[0.6, 2.0, 8.0, 200.0] {
            let cov = PhaseCov::of(TermKind::Resonance, f0, q, TAU0).unwrap();
            let table = cov.table(n);
            assert_eq!(table.len(), n + 1);
            let scale = table.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (d, &got) in table.iter().enumerate() {
                let want = cov.at(d as i64);
                assert!(
                    (got - want).abs() <= 1e-13 * scale,
                    "f0 {f0} Q {q} lag {d}: {got} vs {want} (scale {scale})"
                );
            }
        }
    }
}

/// `e^{−z} − 1 + z − z²/2` for `|z| < 1/2` (Horner on 16 terms) against its series summed term
/// by term to k = 60, on a grid of the disc, and continuous across `|z| = 1/2` with the direct
/// formula (where that one has lost at most ~2 digits to cancellation).
#[test]
fn exp_tail3_c_equals_its_series_and_meets_the_direct_formula() {
    for i in 0..=40 {
        for j in 0..=40 {
            let z = Complex64::new(-0.5 + i as f64 / 40.0, -0.5 + j as f64 / 40.0);
            if z.norm_sqr() >= 0.25 || z.norm_sqr() == 0.0 {
                continue;
            }
            let (mut term, mut want) = (-z * z * z / 6.0, Complex64::new(0.0, 0.0));
            for k in 4..=60 {
                want += term;
                term = -term * z / k as f64;
            }
            let got = exp_tail3_c(z);
            assert!(
                (got - want).norm() <= 1e-15 * want.norm(),
                "{z}: {got} vs {want}"
            );
        }
    }
    for k in 0..16 {
        let phi = k as f64 * PI / 8.0;
        let (inside, outside) = (0.5 * (1.0 - 1e-15), 0.5 * (1.0 + 1e-15));
        let a = exp_tail3_c(Complex64::from_polar(inside, phi));
        let b = exp_tail3_c(Complex64::from_polar(outside, phi));
        assert!((a - b).norm() <= 1e-12 * a.norm(), "φ {phi}: {a} vs {b}");
    }
}
