//! Plain words for a diagnosis candidate: what the term is physically and where it usually comes
//! from ([`crate::model::registry`]), with the fitted values.
//!
//! Numbers are written as Python's `format(v, ".3g")` writes them ([`format_g`], byte for byte),
//! so the text is the same whichever front end shows it.
//!
//! A Gauss–Markov term counts as band-limited white ([`is_band_limited`]) when its correlation
//! time is under 10 samples and the white density it carries below its corner,
//! `N_eq = σ√(2Tc)` (its PSD level `4σ²Tc = 2N_eq²`, [`crate::model::registry`]), exceeds the
//! white term's N; its corner is `fc = 1/(2πTc)` with `σ_fc = fc σ_Tc / Tc` ([`corner_frequency`]).

use crate::error::{AllanError, Result};
use crate::model::diagnose::Change;
use crate::model::fit::FittedTerm;
use crate::model::terms::{RESONANCE_Q_MAX, TermKind};

/// `v` as Python's `format(v, f".{precision}g")`: `precision` significant digits, fixed notation
/// for decimal exponents in `[-4, precision)`, otherwise `d.ddde±XX`; trailing zeros and a bare
/// decimal point removed; `nan`, `inf`, `-inf`, `-0`.
pub fn format_g(v: f64, precision: usize) -> String {
    let p = precision.max(1);
    if v.is_nan() {
        return "nan".into();
    }
    let sign = if v.is_sign_negative() { "-" } else { "" };
    if v.is_infinite() {
        return format!("{sign}inf");
    }
    let a = v.abs();
    if a == 0.0 {
        return format!("{sign}0");
    }
    // Correctly rounded (ties to even on the exact binary value), as CPython's formatter.
    let sci = format!("{:.*e}", p - 1, a);
    let (mantissa, exp) = sci.split_once('e').expect("exponent format");
    let exp: i32 = exp.parse().expect("decimal exponent");
    let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
    let body = if (-4..p as i32).contains(&exp) {
        if exp >= 0 {
            let (int, frac) = digits.split_at(exp as usize + 1);
            strip_zeros(format!("{int}.{frac}"))
        } else {
            strip_zeros(format!("0.{}{digits}", "0".repeat((-exp - 1) as usize)))
        }
    } else {
        let (first, rest) = digits.split_at(1);
        let m = strip_zeros(format!("{first}.{rest}"));
        format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    };
    format!("{sign}{body}")
}

fn strip_zeros(s: String) -> String {
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn g3(v: f64) -> String {
    format_g(v, 3)
}

/// Corner `fc = 1/(2π Tc)` (Hz) of a Gauss–Markov term and its one-sigma uncertainty
/// `fc σ_Tc / Tc` (first-order propagation).
pub fn corner_frequency(tc: f64, tc_sigma: f64) -> (f64, f64) {
    let fc = 1.0 / (2.0 * std::f64::consts::PI * tc);
    (fc, fc * tc_sigma / tc)
}

fn find(terms: &[FittedTerm], kind: TermKind) -> Option<&FittedTerm> {
    terms.iter().find(|t| t.term.kind == kind)
}

fn need(terms: &[FittedTerm], kind: TermKind) -> Result<&FittedTerm> {
    find(terms, kind).ok_or_else(|| AllanError::InvalidParameter {
        name: "model",
        message: format!(
            "must have a {} term to describe this candidate, got [{}]",
            kind.name(),
            terms
                .iter()
                .map(|t| t.term.kind.name())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

/// Whether the model's Gauss–Markov term is band-limited white: `Tc ≤ 10/fs` (`fs` finite) and
/// `σ√(2Tc)` above the white term's N. False without both terms.
pub fn is_band_limited(terms: &[FittedTerm], fs: f64) -> bool {
    let (Some(gm), Some(white)) = (
        find(terms, TermKind::GaussMarkov),
        find(terms, TermKind::White),
    ) else {
        return false;
    };
    let (sigma, tc) = (gm.term.value, gm.term.theta);
    let n_eq = sigma * (2.0 * tc).sqrt();
    let short = fs.is_finite() && tc <= 10.0 / fs;
    short && n_eq > white.term.value
}

/// The meaning of candidate `change` with the fitted `terms` of its model (`fs` in Hz, for the
/// band-limited test): the registry's words with the values, e.g.
/// `white rate noise, slope -1/2 (N = 0.001): broadband sensor noise (ARW/VRW)`.
///
/// # Errors
/// `InvalidParameter` when `terms` lacks the term the text needs.
pub fn meaning(change: Change, terms: &[FittedTerm], fs: f64) -> Result<String> {
    let kind = match change {
        Change::Add(kind) => kind,
        Change::BandLimitedWhite => {
            let gm = need(terms, TermKind::GaussMarkov)?;
            let (fc, fc_sigma) = corner_frequency(gm.term.theta, gm.theta_sigma);
            let n_eq = gm.term.value * (2.0 * gm.term.theta).sqrt();
            return Ok(format!(
                "white noise low-pass filtered inside the sensor (anti-alias / decimation filter): corner \
                 fc = {} ± {} Hz, density N = {} below it; neighbouring samples are correlated, so the \
                 ADEV falls below the -1/2 line at the smallest τ",
                g3(fc),
                g3(fc_sigma),
                g3(n_eq)
            ));
        }
    };
    let spec = kind.spec();
    let t = need(terms, kind)?;
    Ok(match kind {
        TermKind::Sinusoid => {
            let f0 = t.term.theta;
            format!(
                "{} at f0 = {} ± {} Hz (period {} s, amplitude {}): {}",
                spec.meaning,
                g3(f0),
                g3(t.theta_sigma),
                g3(1.0 / f0),
                g3(t.term.value),
                spec.suggestion
            )
        }
        TermKind::DecimatedWhite => {
            let (w, tau0) = (t.term.theta, t.term.theta2);
            format!(
                "{}: a Bartlett (triangular) average of span W = {} ± {} ms ({} output samples) \
                 read every {} s, density N = {} below it; {}",
                spec.meaning,
                g3(w * 1e3),
                g3(t.theta_sigma * 1e3),
                g3(w / tau0),
                g3(tau0),
                g3(t.term.value),
                spec.suggestion
            )
        }
        // Q at the top of the searched range (RESONANCE_Q_MAX): the fit did not locate a width,
        // so no Q ± σ is quoted as if it were measured.
        TermKind::Resonance if t.term.theta2 >= RESONANCE_Q_MAX * (1.0 - 1e-6) => format!(
            "{} at f0 = {} ± {} Hz, Q at the search bound {}: a line or a very narrow resonance, not \
             told apart by this record (half-power width ≤ {} Hz, rms σ = {}): {}",
            spec.meaning,
            g3(t.term.theta),
            g3(t.theta_sigma),
            g3(RESONANCE_Q_MAX),
            g3(t.term.theta / t.term.theta2),
            g3(t.term.value),
            spec.suggestion
        ),
        TermKind::Resonance => format!(
            "{} at f0 = {} ± {} Hz, Q ≈ {} ± {} (half-power width ≈ {} Hz, rms σ = {}): {}",
            spec.meaning,
            g3(t.term.theta),
            g3(t.theta_sigma),
            g3(t.term.theta2),
            g3(t.theta2_sigma),
            g3(t.term.theta / t.term.theta2),
            g3(t.term.value),
            spec.suggestion
        ),
        TermKind::GaussMarkov if is_band_limited(terms, fs) => {
            let (fc, fc_sigma) = corner_frequency(t.term.theta, t.theta_sigma);
            let white = need(terms, TermKind::White)?;
            format!(
                "white noise low-pass filtered inside the sensor (anti-alias / decimation filter): a \
                 Gauss-Markov term with a short Tc = {} s, corner fc = {} ± {} Hz, carries the white noise \
                 below the corner; a small unfiltered white floor N = {} remains (band_limited_white has \
                 no floor)",
                g3(t.term.theta),
                g3(fc),
                g3(fc_sigma),
                g3(white.term.value)
            )
        }
        TermKind::GaussMarkov => format!(
            "{} with Tc = {} ± {} s (σ = {}): {}",
            spec.meaning,
            g3(t.term.theta),
            g3(t.theta_sigma),
            g3(t.term.value),
            spec.suggestion
        ),
        _ => format!(
            "{} ({} = {}): {}",
            spec.meaning,
            spec.params[0].symbol,
            g3(t.term.value),
            spec.suggestion
        ),
    })
}

/// A p-value for a sentence: `format_g(p, 2)`, or `< 1e-15` below double precision's resolution
/// of `1 − CDF` (where the computed value is 0 or noise).
pub fn p_text(p: f64) -> String {
    if p < 1e-15 {
        "< 1e-15".into()
    } else {
        format!("= {}", format_g(p, 2))
    }
}

/// The fix of a temperature-driven bias (docs/theory.md §16.5).
pub const THERMAL_FIX: &str = "a heater that holds the IMU at one temperature, or a thermal \
     calibration (subtract the fitted polynomial, e.g. as PX4 TC_* parameters)";

/// The finding "temperature-driven bias" of one axis (docs/theory.md §16.5): not an IEEE 952
/// term (it is a regression on the temperature channel; its fitted signal's Allan variance ranks
/// it with the candidates, [`crate::model::effects`]), an explained effect with its physical
/// cause and its fix. `span` is the bias
/// change over `[t_lo, t_hi]` °C in `unit`, `p_value` the Wald test's; `collinear` adds that a
/// monotonic warm-up cannot separate it from a random walk.
pub fn temperature_driven_bias(
    axis: &str,
    span: f64,
    unit: &str,
    t_lo: f64,
    t_hi: f64,
    p_value: f64,
    collinear: bool,
) -> String {
    let mut s = format!(
        "temperature-driven bias on {axis}: the bias changes by {} {unit} over {}–{} °C (p {}): the \
         sensor's offset follows its die temperature (thermal stress of the MEMS structure and drift of \
         its electronics), so it drifts while the IMU warms up or the ambient changes; fix: {THERMAL_FIX}",
        g3(span),
        format_g(t_lo, 3),
        format_g(t_hi, 3),
        p_text(p_value)
    );
    if collinear {
        s.push_str(
            "; the temperature only moved one way, so the same data also fit a slow random walk: \
             the split between the two (and K) is not determined by this record — a record with the \
             temperature going up and down separates them",
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::terms::Term;

    /// Expected strings from CPython 3.11 `format(v, ".{p}g")` for p = 1, 2, 3, 4.
    #[test]
    fn format_g_matches_python() {
        let cases: [(f64, [&str; 4]); 26] = [
            (0.0, ["0", "0", "0", "0"]),
            (-0.0, ["-0", "-0", "-0", "-0"]),
            (1e-05, ["1e-05", "1e-05", "1e-05", "1e-05"]),
            (9.995e-05, ["0.0001", "0.0001", "0.0001", "9.995e-05"]),
            (0.0001, ["0.0001", "0.0001", "0.0001", "0.0001"]),
            (9.995e-05, ["0.0001", "0.0001", "0.0001", "9.995e-05"]),
            (123456.0, ["1e+05", "1.2e+05", "1.23e+05", "1.235e+05"]),
            (999.5, ["1e+03", "1e+03", "1e+03", "999.5"]),
            (1000.0, ["1e+03", "1e+03", "1e+03", "1000"]),
            (0.125, ["0.1", "0.12", "0.125", "0.125"]),
            (2.675, ["3", "2.7", "2.67", "2.675"]),
            (1e+16, ["1e+16", "1e+16", "1e+16", "1e+16"]),
            (1.5e-300, ["2e-300", "1.5e-300", "1.5e-300", "1.5e-300"]),
            (5e-324, ["5e-324", "4.9e-324", "4.94e-324", "4.941e-324"]),
            (
                1.7976931348623157e+308,
                ["2e+308", "1.8e+308", "1.8e+308", "1.798e+308"],
            ),
            (f64::NAN, ["nan", "nan", "nan", "nan"]),
            (f64::INFINITY, ["inf", "inf", "inf", "inf"]),
            (f64::NEG_INFINITY, ["-inf", "-inf", "-inf", "-inf"]),
            (-1.23456, ["-1", "-1.2", "-1.23", "-1.235"]),
            (100.0, ["1e+02", "1e+02", "100", "100"]),
            (99.95, ["1e+02", "1e+02", "100", "99.95"]),
            (0.30000000000000004, ["0.3", "0.3", "0.3", "0.3"]),
            (7.957747154594767, ["8", "8", "7.96", "7.958"]),
            (0.0012345, ["0.001", "0.0012", "0.00123", "0.001234"]),
            (12.5, ["1e+01", "12", "12.5", "12.5"]),
            (1255.0, ["1e+03", "1.3e+03", "1.26e+03", "1255"]),
        ];
        for (v, want) in cases {
            for (p, w) in (1..=4).zip(want) {
                assert_eq!(format_g(v, p), w, "{v} at .{p}g");
            }
        }
    }

    fn ft(kind: TermKind, value: f64, theta: f64, theta_sigma: f64) -> FittedTerm {
        FittedTerm {
            term: Term::new(kind, value, theta),
            sigma: 0.0,
            theta_sigma,
            theta2_sigma: 0.0,
            at_zero: false,
        }
    }

    /// Strings as `allanrs.diagnose._meaning` wrote them before the text moved here (captured
    /// from that Python code for these inputs).
    #[test]
    fn meanings_read_as_before() {
        let w = ft(TermKind::White, 1e-3, 0.0, 0.0);
        let cases = [
            (
                Change::Add(TermKind::Quantization),
                vec![w, ft(TermKind::Quantization, 2.5e-5, 0.0, 0.0)],
                "white angle noise, ADEV slope -1 at the smallest τ (Q = 2.5e-05): ADC or timestamp \
                 resolution; if it sits only at the smallest τ, check the timestamps first",
            ),
            (
                Change::Add(TermKind::White),
                vec![w],
                "white rate noise, slope -1/2 (N = 0.001): broadband sensor noise (ARW/VRW)",
            ),
            (
                Change::Add(TermKind::Flicker),
                vec![w, ft(TermKind::Flicker, 3.21e-4, 0.0, 0.0)],
                "bias instability, a flat floor (B = 0.000321): 1/f noise of the sensor and its electronics",
            ),
            (
                Change::Add(TermKind::Rrw),
                vec![w, ft(TermKind::Rrw, 1.0e-5, 0.0, 0.0)],
                "rate random walk, slope +1/2 (K = 1e-05): the bias wanders (often temperature-driven)",
            ),
            (
                Change::Add(TermKind::Ramp),
                vec![w, ft(TermKind::Ramp, 3.0e-6, 0.0, 0.0)],
                "slow deterministic drift, slope +1 at the largest τ (R = 3e-06): typically a temperature \
                 change during the recording; biases settle only once the sensor (and any heater) is \
                 thermally stable",
            ),
            (
                Change::Add(TermKind::Sinusoid),
                vec![w, ft(TermKind::Sinusoid, 2e-3, 5.0, 0.0123)],
                "periodic disturbance at f0 = 5 ± 0.0123 Hz (period 0.2 s, amplitude 0.002): vibration, \
                 fan, pump, heater PWM or thermal cycling",
            ),
            (
                Change::Add(TermKind::Resonance),
                vec![
                    w,
                    FittedTerm {
                        term: crate::test_util::resonance(2.5e-3, 20.0, 12.0),
                        sigma: 0.0,
                        theta_sigma: 0.2,
                        theta2_sigma: 1.5,
                        at_zero: false,
                    },
                ],
                "narrowband noise at f0 = 20 ± 0.2 Hz, Q ≈ 12 ± 1.5 (half-power width ≈ 1.67 Hz, rms σ = \
                 0.0025): a mechanical resonance of the sensor or its mount — not a periodic disturbance",
            ),
            (
                Change::Add(TermKind::GaussMarkov),
                vec![w, ft(TermKind::GaussMarkov, 1e-4, 30.0, 4.5)],
                "exponentially correlated noise with Tc = 30 ± 4.5 s (σ = 0.0001): a thermal time constant \
                 or internal filtering",
            ),
            (
                Change::Add(TermKind::GaussMarkov),
                vec![
                    ft(TermKind::White, 1e-5, 0.0, 0.0),
                    ft(TermKind::GaussMarkov, 5e-3, 0.02, 0.001),
                ],
                "white noise low-pass filtered inside the sensor (anti-alias / decimation filter): a \
                 Gauss-Markov term with a short Tc = 0.02 s, corner fc = 7.96 ± 0.398 Hz, carries the white \
                 noise below the corner; a small unfiltered white floor N = 1e-05 remains (band_limited_white \
                 has no floor)",
            ),
            (
                Change::BandLimitedWhite,
                vec![
                    ft(TermKind::GaussMarkov, 5e-3, 0.02, 0.001),
                    ft(TermKind::Rrw, 1e-5, 0.0, 0.0),
                ],
                "white noise low-pass filtered inside the sensor (anti-alias / decimation filter): corner \
                 fc = 7.96 ± 0.398 Hz, density N = 0.001 below it; neighbouring samples are correlated, so \
                 the ADEV falls below the -1/2 line at the smallest τ",
            ),
        ];
        for (change, terms, want) in cases {
            assert_eq!(meaning(change, &terms, 100.0).unwrap(), want);
        }
    }

    #[test]
    fn a_resonance_q_at_the_search_bound_is_not_quoted_as_measured() {
        let r = |q: f64| FittedTerm {
            term: crate::test_util::resonance(2.5e-3, 20.0, q),
            sigma: 0.0,
            theta_sigma: 0.2,
            theta2_sigma: 855.0,
            at_zero: false,
        };
        let w = ft(TermKind::White, 1e-3, 0.0, 0.0);
        let s = meaning(
            Change::Add(TermKind::Resonance),
            &[w, r(RESONANCE_Q_MAX)],
            100.0,
        )
        .unwrap();
        assert!(
            s.starts_with("narrowband noise at f0 = 20 ± 0.2 Hz, Q at the search bound 200: a line or a very narrow resonance, not told apart by this record (half-power width ≤ 0.1 Hz"),
            "{s}"
        );
        assert!(!s.contains("855") && !s.contains("Q ≈"), "{s}");
        // just inside the bound: a measured Q with its σ
        let s = meaning(Change::Add(TermKind::Resonance), &[w, r(150.0)], 100.0).unwrap();
        assert!(s.contains("Q ≈ 150 ± 855"), "{s}");
    }

    #[test]
    fn band_limited_needs_a_short_tc_and_more_density_than_the_white_floor() {
        let gm = ft(TermKind::GaussMarkov, 5e-3, 0.02, 0.0); // N_eq = 1e-3
        let floor = |n| ft(TermKind::White, n, 0.0, 0.0);
        assert!(is_band_limited(&[floor(1e-5), gm], 100.0));
        assert!(!is_band_limited(&[floor(2e-3), gm], 100.0)); // white dominates
        assert!(!is_band_limited(&[floor(1e-5), gm], 1000.0)); // Tc = 20 samples
        assert!(!is_band_limited(&[floor(1e-5), gm], f64::NAN));
        assert!(!is_band_limited(&[gm], 100.0));
        // Exactly 10 samples still counts.
        assert!(is_band_limited(&[floor(1e-5), gm], 500.0));
        let e = meaning(Change::Add(TermKind::Sinusoid), &[gm], 100.0).unwrap_err();
        assert!(e.to_string().contains("sinusoid term"), "{e}");
    }

    #[test]
    fn corner_of_a_20_ms_time_constant() {
        let (fc, s) = corner_frequency(0.02, 0.001);
        assert!((fc - 7.957_747_154_594_767).abs() < 1e-12);
        assert!((s - fc * 0.05).abs() < 1e-12);
    }

    #[test]
    fn temperature_finding_names_cause_and_fix() {
        let s = temperature_driven_bias("gyro_x", 4.2e-3, "rad/s", 25.0, 55.0, 2.5e-5, true);
        assert!(s.starts_with("temperature-driven bias on gyro_x: the bias changes by 0.0042 rad/s over 25–55 °C (p = 2.5e-05)"), "{s}");
        assert!(
            s.contains("a heater")
                && s.contains("thermal calibration")
                && s.contains("random walk")
        );
        assert!(
            !temperature_driven_bias("a", 1.0, "g", 1.0, 2.0, 0.5, false).contains("random walk")
        );
    }
}
