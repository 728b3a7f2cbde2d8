//! Removing spectral lines from a record before its Allan deviation (docs/theory.md §13.9).
//!
//! **A steady line** (coherent over the record, [`Line::drift_hz`] = 0) is subtracted as
//! measured on the whole record: `x_t − A cos(2πf t/fs + φ)`.
//!
//! **A wandering series** (a fundamental whose frequency drifts, with its harmonics) cannot be
//! subtracted with one frequency: after `1/(δf)` seconds its phase has slipped by a cycle, and a
//! whole-record sinusoid removes almost nothing. It is followed instead, block by block. The
//! record is cut into blocks of `T_b` seconds (default `max(16/f₁, T/256)`: at least 16 cycles
//! of the fundamental, at most 256 blocks); in block `b`
//!
//! 1. the fundamental frequency is the one that maximises the summed periodogram of the series,
//!    `f_b = argmax_f Σ_m |Σ_t (x_t − x̄_b) e^{−2πi m f t/fs}|²` over the harmonics `m` of the
//!    series: the lowest harmonic's periodogram is searched in `f₁ ± (4 δf + 1/T_b)` (`δf` = the
//!    measured wander) on a grid of `1/(4 T_b)` (its main lobe is `2/T_b` wide), and the whole
//!    series' sum is maximised by golden section within one grid step of that;
//! 2. `x_t ≈ c + Σ_m a_m cos(2π m f_b t/fs) + b_m sin(2π m f_b t/fs)` is solved by least squares
//!    (the normal equations, `2H + 1` unknowns) and the sinusoids are subtracted (the constant
//!    stays: it is the bias).
//!
//! What this removes besides the disturbance: `2H` degrees of freedom per block, i.e. the noise in
//! a band of about `1/T_b` around each harmonic — for 256 blocks, 5 harmonics and 10⁶ samples,
//! 2 560 of 10⁶ degrees of freedom, all at the harmonics. The Allan variance at any τ integrates
//! the spectrum over an octave-wide band, so this changes it by about that fraction of the band's
//! noise (documented in §13.9 with the test that measures it).

use crate::error::{AllanError, Result};
use crate::spectrum::lines::Line;

/// Largest number of blocks of the default block length.
pub const MAX_BLOCKS: usize = 256;

/// Smallest number of fundamental cycles in a block of the default length.
pub const MIN_CYCLES: f64 = 16.0;

/// What was removed of one line or series.
#[derive(Debug, Clone, PartialEq)]
pub struct RemovedSeries {
    /// Fundamental frequency (the series' mean over the blocks when tracked), Hz.
    pub fundamental_hz: f64,
    /// Harmonic numbers removed (1 for a lone line).
    pub harmonics: Vec<usize>,
    /// True when followed block by block (a wandering series), false for a steady line.
    pub tracked: bool,
    /// Blocks (1 for a steady line).
    pub blocks: usize,
    /// Block length, s (the record's length for a steady line).
    pub block_s: f64,
    /// Lowest and highest fundamental frequency fitted in a block, Hz.
    pub freq_min_hz: f64,
    /// See `freq_min_hz`.
    pub freq_max_hz: f64,
    /// Mean square of what was subtracted, u².
    pub power: f64,
}

/// The record with its lines removed and what was removed, per line or series.
#[derive(Debug, Clone, PartialEq)]
pub struct Removal {
    /// The samples less the lines.
    pub cleaned: Vec<f64>,
    /// One entry per steady line and per wandering series, in order of frequency.
    pub series: Vec<RemovedSeries>,
}

/// `x` at `fs` Hz with `lines` removed (module docs): steady lines subtracted as measured, each
/// wandering series followed in blocks of `block_s` seconds (default: module docs). Lines that are
/// not lines (`is_line` false: narrowband noise) are refused, not skipped.
///
/// # Errors
/// `InvalidParameter` for a bad rate, a non-line, a line at or above Nyquist, or a block shorter
/// than two periods of its fundamental or longer than the record.
pub fn remove_lines(x: &[f64], fs: f64, lines: &[Line], block_s: Option<f64>) -> Result<Removal> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(AllanError::InvalidParameter {
            name: "fs",
            message: format!("must be a finite sample rate > 0, got {fs}"),
        });
    }
    for l in lines {
        if !l.is_line {
            return Err(AllanError::InvalidParameter {
                name: "lines",
                message: format!(
                    "the peak at {:.4} Hz is narrowband noise, not a line: it cannot be subtracted",
                    l.freq_hz
                ),
            });
        }
        if !(l.freq_hz > 0.0 && l.freq_hz < fs / 2.0 && l.amplitude.is_finite()) {
            return Err(AllanError::InvalidParameter {
                name: "lines",
                message: format!(
                    "a line needs 0 < frequency < Nyquist ({} Hz) and a finite amplitude, got {} Hz, {}",
                    fs / 2.0,
                    l.freq_hz,
                    l.amplitude
                ),
            });
        }
    }
    let n = x.len();
    let t_rec = n as f64 / fs;
    let mut y = x.to_vec();
    let mut out = Vec::new();
    for l in lines
        .iter()
        .filter(|l| l.drift_hz.is_nan() || l.drift_hz <= 0.0)
    {
        let w = 2.0 * std::f64::consts::PI * l.freq_hz / fs;
        let mut p = 0.0;
        for (t, v) in y.iter_mut().enumerate() {
            let s = l.amplitude * (w * t as f64 + l.phase_rad).cos();
            *v -= s;
            p += s * s;
        }
        out.push(RemovedSeries {
            fundamental_hz: l.freq_hz,
            harmonics: vec![1],
            tracked: false,
            blocks: 1,
            block_s: t_rec,
            freq_min_hz: l.freq_hz,
            freq_max_hz: l.freq_hz,
            power: p / n.max(1) as f64,
        });
    }
    for s in wandering_series(lines) {
        let tb = block_s.unwrap_or_else(|| (MIN_CYCLES / s.f1).max(t_rec / MAX_BLOCKS as f64));
        if !(tb.is_finite() && tb >= 2.0 / s.f1 && tb <= t_rec) {
            return Err(AllanError::InvalidParameter {
                name: "block_s",
                message: format!(
                    "must lie between two periods of the {:.4} Hz line ({:.3} s) and the record ({t_rec:.3} s), got {tb}",
                    s.f1,
                    2.0 / s.f1
                ),
            });
        }
        out.push(track(&mut y, fs, &s, tb));
    }
    out.sort_by(|a, b| a.fundamental_hz.total_cmp(&b.fundamental_hz));
    Ok(Removal {
        cleaned: y,
        series: out,
    })
}

/// A wandering series: its fundamental's frequency and wander, and its harmonic numbers.
struct Series {
    f1: f64,
    wander: f64,
    harmonics: Vec<usize>,
}

/// The wandering lines grouped by fundamental frequency `f/m` (the same within three times the
/// larger wander).
fn wandering_series(lines: &[Line]) -> Vec<Series> {
    let mut out: Vec<Series> = Vec::new();
    let mut ws: Vec<&Line> = lines.iter().filter(|l| l.drift_hz > 0.0).collect();
    ws.sort_by_key(|l| l.harmonic.max(1));
    for l in ws {
        let m = l.harmonic.max(1);
        let f1 = l.freq_hz / m as f64;
        let d1 = l.drift_hz / m as f64;
        match out
            .iter_mut()
            .find(|s| (s.f1 - f1).abs() <= 3.0 * s.wander.max(d1) && !s.harmonics.contains(&m))
        {
            Some(s) => s.harmonics.push(m),
            None => out.push(Series {
                f1,
                wander: d1,
                harmonics: vec![m],
            }),
        }
    }
    for s in &mut out {
        s.harmonics.sort_unstable();
    }
    out
}

/// `Σ_m |Σ_t (x_t − x̄) e^{−2πi m f t/fs}|²` over the block `x` (module docs, step 1).
fn series_power(x: &[f64], mean: f64, fs: f64, f: f64, harmonics: &[usize]) -> f64 {
    harmonics
        .iter()
        .map(|&m| crate::spectrum::lines::periodogram(x, mean, fs, m as f64 * f))
        .sum()
}

/// Follow the series `s` through `y` in blocks of `tb` seconds, subtracting it (module docs).
fn track(y: &mut [f64], fs: f64, s: &Series, tb: f64) -> RemovedSeries {
    let n = y.len();
    let len = ((tb * fs).round() as usize).clamp(1, n);
    let n_blocks = (n / len).max(1);
    let h_max = *s.harmonics.last().unwrap_or(&1) as f64;
    let (mut fmin, mut fmax, mut fsum, mut power) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
    for b in 0..n_blocks {
        // The last block takes the remainder.
        let hi = if b + 1 == n_blocks { n } else { (b + 1) * len };
        let blk = &mut y[b * len..hi];
        let t_b = blk.len() as f64 / fs;
        let mean = crate::sum::sum(blk.iter().copied()) / blk.len() as f64;
        let half = 4.0 * s.wander + 1.0 / t_b;
        // The grid on the lowest harmonic (the widest peak), spacing 1/(4 T_b); the golden
        // section on the whole series within one grid step.
        let low = &s.harmonics[..1];
        let k = (2.0 * half * 4.0 * t_b).ceil().max(2.0) as usize;
        let lo = (s.f1 - half).max(0.25 / t_b);
        let grid_step = 2.0 * half / k as f64;
        let f0 = (0..=k)
            .map(|i| lo + i as f64 * grid_step)
            .map(|f| (f, series_power(blk, mean, fs, f, low)))
            .max_by(|a, c| a.1.total_cmp(&c.1))
            .map_or(s.f1, |(f, _)| f);
        let f = crate::linalg::golden_max(
            |f| series_power(blk, mean, fs, f, &s.harmonics),
            f0 - grid_step,
            f0 + grid_step,
            1e-3 / t_b / h_max,
            200,
        );
        let fitted = fit_harmonics(blk, fs, f, &s.harmonics);
        for (v, e) in blk.iter_mut().zip(&fitted) {
            *v -= e;
            power += e * e;
        }
        fmin = fmin.min(f);
        fmax = fmax.max(f);
        fsum += f;
    }
    RemovedSeries {
        fundamental_hz: fsum / n_blocks as f64,
        harmonics: s.harmonics.clone(),
        tracked: true,
        blocks: n_blocks,
        block_s: len as f64 / fs,
        freq_min_hz: fmin,
        freq_max_hz: fmax,
        power: power / n.max(1) as f64,
    }
}

/// The least-squares sinusoids `Σ_m a_m cos(2π m f t/fs) + b_m sin(2π m f t/fs)` of `x` (with a
/// constant fitted beside them and not returned), evaluated at every sample of `x`.
fn fit_harmonics(x: &[f64], fs: f64, f: f64, harmonics: &[usize]) -> Vec<f64> {
    let k = 2 * harmonics.len() + 1;
    let row = |t: usize, r: &mut Vec<f64>| {
        r.clear();
        r.push(1.0);
        for &m in harmonics {
            let (s, c) = (2.0 * std::f64::consts::PI * m as f64 * f * t as f64 / fs).sin_cos();
            r.push(c);
            r.push(s);
        }
    };
    let mut a = vec![0.0; k * k];
    let mut rhs = vec![0.0; k];
    let mut r = Vec::with_capacity(k);
    for (t, &v) in x.iter().enumerate() {
        row(t, &mut r);
        for p in 0..k {
            rhs[p] += r[p] * v;
            for q in 0..k {
                a[p * k + q] += r[p] * r[q];
            }
        }
    }
    let coef = crate::linalg::solve(a, rhs, k);
    (0..x.len())
        .map(|t| {
            row(t, &mut r);
            (1..k).map(|p| r[p] * coef[p]).sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::white;
    use std::f64::consts::PI;

    fn line(freq_hz: f64, amplitude: f64, phase_rad: f64, drift_hz: f64, harmonic: usize) -> Line {
        Line::given(freq_hz, amplitude, phase_rad, drift_hz, harmonic, true)
    }

    /// Mean square of `cleaned − sig·e` (what is left besides the noise).
    fn left_over(cleaned: &[f64], e: &[f64], sig: f64) -> f64 {
        cleaned
            .iter()
            .zip(e)
            .map(|(c, ei)| (c - sig * ei).powi(2))
            .sum::<f64>()
            / cleaned.len() as f64
    }

    #[test]
    fn a_steady_line_is_subtracted_exactly() {
        let fs = 100.0;
        let x: Vec<f64> = (0..10_000)
            .map(|t| 0.3 + 2.0 * (2.0 * PI * 1.5 * t as f64 / fs + 0.4).cos())
            .collect();
        let r = remove_lines(&x, fs, &[line(1.5, 2.0, 0.4, 0.0, 1)], None).unwrap();
        assert!(r.cleaned.iter().all(|v| (v - 0.3).abs() < 1e-9));
        assert_eq!(r.series.len(), 1);
        assert!(!r.series[0].tracked);
        assert!((r.series[0].power - 2.0).abs() < 1e-3); // A²/2
    }

    #[test]
    fn a_wandering_square_wave_is_followed_and_removed() {
        // Independent generator: a ±h square wave whose frequency wanders slowly around f0
        // (phase = the integral of f(t)), on white noise; its odd harmonics 1, 3, 5, 7.
        let (fs, f0, h, sig, n) = (100.0, 0.55, 0.01, 0.02, 600_000);
        let e = white(n, 3);
        let mut ph = 0.1;
        let x: Vec<f64> = (0..n)
            .map(|t| {
                let f = f0 + 0.002 * (2.0 * PI * t as f64 / fs / 2400.0).sin();
                ph += f / fs;
                sig * e[t] + if ph.fract() < 0.5 { h } else { -h }
            })
            .collect();
        let ls: Vec<Line> = [1usize, 3, 5, 7]
            .iter()
            .map(|&m| {
                line(
                    m as f64 * f0,
                    4.0 * h / (PI * m as f64),
                    0.0,
                    0.0014 * m as f64,
                    m,
                )
            })
            .collect();
        let r = remove_lines(&x, fs, &ls, None).unwrap();
        assert_eq!(r.series.len(), 1);
        let s = &r.series[0];
        assert!(s.tracked && s.harmonics == vec![1, 3, 5, 7], "{s:?}");
        assert!(s.freq_min_hz > 0.545 && s.freq_max_hz < 0.555, "{s:?}");
        // What remains: the square wave's harmonics above 7 — its power h² less the four
        // removed, Σ_{m=1,3,5,7} 8h²/(π²m²) = 0.9496 h² — and the noise the fit took, 2H
        // degrees of freedom per block of σ². Tracking errors may add 1 % of h² at most.
        let removed: f64 = [1.0f64, 3.0, 5.0, 7.0]
            .iter()
            .map(|m| 8.0 / (PI * PI * m * m))
            .sum();
        let floor = (1.0 - removed) * h * h + 8.0 * s.blocks as f64 / n as f64 * sig * sig;
        let resid = left_over(&r.cleaned, &e, sig);
        assert!(
            (resid - floor).abs() < 0.01 * h * h,
            "residual power {resid:.4e} vs {floor:.4e} expected (h² = {:.1e})",
            h * h
        );
        // Subtracted power: the four harmonics' 0.9496 h², within 3 %.
        let expect = removed * h * h;
        assert!(
            (s.power / expect - 1.0).abs() < 0.03,
            "{} vs {expect}",
            s.power
        );
        // A whole-record subtraction of the same lines leaves most of the wave.
        let steady: Vec<Line> = ls
            .iter()
            .map(|l| Line {
                drift_hz: 0.0,
                ..*l
            })
            .collect();
        let r0 = remove_lines(&x, fs, &steady, None).unwrap();
        let resid0 = left_over(&r0.cleaned, &e, sig);
        assert!(resid0 > 0.5 * h * h, "{resid0:.3e}");
    }

    #[test]
    fn on_noise_alone_tracking_removes_only_a_sliver_of_the_variance() {
        // 2H degrees of freedom per block: 4 harmonics × 2 × 256 blocks of 10⁶ samples.
        let (fs, n) = (100.0, 1_000_000);
        let e = white(n, 9);
        let ls: Vec<Line> = [1usize, 3, 5, 7]
            .iter()
            .map(|&m| line(m as f64 * 0.55, 0.01, 0.0, 0.001 * m as f64, m))
            .collect();
        let r = remove_lines(&e, fs, &ls, None).unwrap();
        let v0 = e.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let frac = r.series[0].power / v0;
        // Expected ≈ 2·4·256/10⁶ = 2.0e-3 of the variance (the fit also picks the best
        // frequency in each block, a little more).
        assert!(frac < 6e-3, "{frac:.2e}");
    }

    #[test]
    fn bad_input_is_refused() {
        let x = vec![0.0; 1000];
        let noise = Line::given(1.0, 1.0, 0.0, f64::NAN, 1, false);
        assert!(remove_lines(&x, 100.0, &[noise], None).is_err());
        assert!(remove_lines(&x, 100.0, &[line(60.0, 1.0, 0.0, 0.0, 1)], None).is_err());
        assert!(remove_lines(&x, 100.0, &[line(1.0, 1.0, 0.0, 0.01, 1)], Some(0.5)).is_err());
        assert!(remove_lines(&x, f64::NAN, &[], None).is_err());
    }
}
