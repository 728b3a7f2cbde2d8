//! The decision rule of the still check on window statistics: moving windows, intervals, the
//! still intervals and the unit check (the rule is the module documentation of
//! [`crate::still`]; docs/theory.md §11).

use super::{AccelUnit, G0, Motion, MovingInterval, StillOptions, StillReport, WindowStats};
use crate::{AllanError, Result};

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn max_over(r: std::ops::Range<usize>, f: impl Fn(usize) -> f64) -> f64 {
    r.map(f).fold(0.0, f64::max)
}

/// The decision rule of the module documentation on window statistics.
pub fn decide(
    windows: &[WindowStats],
    window_s: f64,
    n: u64,
    duration_s: f64,
    has_gyro: bool,
    has_accel: bool,
    o: &StillOptions,
) -> Result<StillReport> {
    if n < 2 || duration_s <= 0.0 {
        return Err(AllanError::TooShort {
            n: n as usize,
            need: 2,
        });
    }
    let fs = (n - 1) as f64 / duration_s;
    let sqrt_fs = fs.sqrt();
    let judged: Vec<usize> = (0..windows.len())
        .filter(|&k| windows[k].n >= (o.min_window_samples as u64).min(n).max(2))
        .collect();
    let med_mean = |i: usize| median(judged.iter().map(|&k| windows[k].mean[i]).collect());
    let b = [med_mean(0), med_mean(1), med_mean(2)];
    let c = [med_mean(3), med_mean(4), med_mean(5)];
    let nw = windows.len();
    let gstd: Vec<f64> = windows
        .iter()
        .map(|w| max_over(0..3, |i| w.std(i)))
        .collect();
    let astd: Vec<f64> = windows
        .iter()
        .map(|w| max_over(3..6, |i| w.std(i)))
        .collect();
    let gdev: Vec<f64> = windows
        .iter()
        .map(|w| max_over(0..3, |i| (w.mean[i] - b[i]).abs()))
        .collect();
    let adev: Vec<f64> = windows
        .iter()
        .map(|w| max_over(3..6, |i| (w.mean[i] - c[i - 3]).abs()))
        .collect();
    let grav: Vec<f64> = windows
        .iter()
        .map(|w| (w.mean[3].powi(2) + w.mean[4].powi(2) + w.mean[5].powi(2)).sqrt())
        .collect();
    let gtyp = median(judged.iter().map(|&k| gstd[k]).collect());
    let atyp = median(judged.iter().map(|&k| astd[k]).collect());
    // unit verdict from the whole record first (the still windows refine gravity below)
    let g_all = median(judged.iter().map(|&k| grav[k]).collect());
    let unit_of = |g: f64| {
        if !has_accel || !g.is_finite() {
            AccelUnit::Unknown
        } else if (g / G0 - 1.0).abs() <= o.gravity_unit_tol {
            AccelUnit::Si
        } else if (g - 1.0).abs() <= o.gravity_unit_tol {
            AccelUnit::G
        } else {
            AccelUnit::Unknown
        }
    };
    // the gravity rule needs a known unit: a record whose |ā| matches neither (gravity removed
    // by the driver, another unit) is judged by the other rules only
    let (g_ref, scale) = match unit_of(g_all) {
        AccelUnit::Si => (G0, 1.0),
        AccelUnit::G => (1.0, 1.0 / G0), // the accel limits in the input's unit
        AccelUnit::Unknown => (f64::NAN, 1.0),
    };
    let g_spread_lim = (o.gyro_density_limit * sqrt_fs)
        .min((o.spread_factor * gtyp).max(o.gyro_floor_density * sqrt_fs));
    let a_spread_lim = scale
        * (o.accel_density_limit * sqrt_fs)
            .min((o.spread_factor * atyp / scale).max(o.accel_floor_density * sqrt_fs));
    let mut rot = vec![false; nw];
    let mut acc = vec![false; nw];
    for &k in &judged {
        if has_gyro {
            rot[k] = gdev[k] > o.gyro_mean_limit || gstd[k] > g_spread_lim;
        }
        if has_accel {
            acc[k] = adev[k] > o.accel_mean_limit * scale
                || astd[k] > a_spread_lim
                || (g_ref.is_finite() && (grav[k] - g_ref).abs() > o.gravity_window_tol * scale);
        }
    }
    let moving_w: Vec<bool> = (0..nw).map(|k| rot[k] || acc[k]).collect();
    // intervals: runs of moving windows, merged across single still windows
    let mut moving = Vec::new();
    let mut k = 0;
    while k < nw {
        if !moving_w[k] {
            k += 1;
            continue;
        }
        let start = k;
        let mut end = k; // last moving window
        let mut j = k + 1;
        while j < nw {
            if moving_w[j] {
                end = j;
                j += 1;
            } else if j + 1 < nw && moving_w[j + 1] {
                j += 1;
            } else {
                break;
            }
        }
        let (mut r, mut a) = (false, false);
        let (mut pr, mut pa) = (0.0f64, 0.0f64);
        for (q, w) in windows.iter().enumerate().take(end + 1).skip(start) {
            r |= rot[q];
            a |= acc[q];
            if w.n == 0 {
                continue;
            }
            if has_gyro {
                pr = pr.max(max_over(0..3, |i| {
                    (w.max[i] - b[i]).abs().max((w.min[i] - b[i]).abs())
                }));
            }
            if has_accel {
                pa = pa.max(max_over(3..6, |i| {
                    (w.max[i] - c[i - 3]).abs().max((w.min[i] - c[i - 3]).abs())
                }));
            }
        }
        let motion = match (r, a) {
            (true, true) => Motion::Both,
            (true, false) => Motion::Rotation,
            _ => Motion::Acceleration,
        };
        moving.push(MovingInterval {
            start_s: start as f64 * window_s,
            end_s: ((end + 1) as f64 * window_s).min(duration_s),
            motion,
            peak_rotation: pr,
            peak_accel: pa,
        });
        k = end + 1;
    }
    // still intervals: the complement, less one window next to each motion
    let mut longest: Option<(f64, f64)> = None;
    let mut cursor = 0.0;
    let bounds: Vec<(f64, f64)> = moving.iter().map(|m| (m.start_s, m.end_s)).collect();
    for (i, &(s, e)) in bounds
        .iter()
        .chain(std::iter::once(&(duration_s, duration_s)))
        .enumerate()
    {
        let lo = if i == 0 { cursor } else { cursor + window_s };
        let hi = if s >= duration_s { s } else { s - window_s };
        if hi > lo && longest.is_none_or(|(a, b)| hi - lo > b - a) {
            longest = Some((lo, hi));
        }
        cursor = e;
    }
    let n_moving = judged.iter().filter(|&&k| moving_w[k]).count();
    let still_g: Vec<f64> = judged
        .iter()
        .filter(|&&k| !moving_w[k])
        .map(|&k| grav[k])
        .collect();
    let gravity = if still_g.is_empty() {
        g_all
    } else {
        median(still_g)
    };
    let gyro_density = gtyp / sqrt_fs;
    let gyro_looks_deg = has_gyro
        && (max_over(0..3, |i| b[i].abs()) > o.gyro_bias_deg_hint
            || gyro_density > o.gyro_density_deg_hint);
    Ok(StillReport {
        still: n_moving == 0,
        window_s,
        fs,
        duration_s,
        n_windows: judged.len(),
        window_start_s: (0..nw).map(|k| k as f64 * window_s).collect(),
        window_moving: moving_w,
        window_gyro_dev: gdev,
        window_accel_dev: adev,
        window_gyro_std: gstd,
        window_accel_std: astd,
        window_gravity: grav,
        moving,
        longest_still: longest,
        moving_fraction: if judged.is_empty() {
            0.0
        } else {
            n_moving as f64 / judged.len() as f64
        },
        gyro_bias: b,
        gyro_typical_std: gtyp,
        accel_typical_std: atyp,
        gravity_magnitude: gravity,
        accel_unit: unit_of(gravity),
        gyro_density,
        gyro_looks_deg,
        options: *o,
        has_gyro,
        has_accel,
    })
}
