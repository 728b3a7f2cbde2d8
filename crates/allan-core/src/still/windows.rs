//! Window statistics of the still check: one streaming pass ([`StillAccumulator`]) and the
//! direct two-pass reference it is tested against ([`window_stats_direct`]) (docs/theory.md §11).

use super::{StillOptions, StillReport, decide};
use crate::{AllanError, Result};

/// Statistics of one window: per axis (gyro x, y, z, accel x, y, z) count, mean, M2 (sum of
/// squared deviations), minimum and maximum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowStats {
    /// Samples in the window.
    pub n: u64,
    /// Mean per axis.
    pub mean: [f64; 6],
    /// Sum of squared deviations from the mean per axis.
    pub m2: [f64; 6],
    /// Minimum per axis.
    pub min: [f64; 6],
    /// Maximum per axis.
    pub max: [f64; 6],
}

impl Default for WindowStats {
    fn default() -> Self {
        Self {
            n: 0,
            mean: [0.0; 6],
            m2: [0.0; 6],
            min: [f64::INFINITY; 6],
            max: [f64::NEG_INFINITY; 6],
        }
    }
}

impl WindowStats {
    /// Welford's update with one row.
    fn add(&mut self, row: &[f64; 6]) {
        self.n += 1;
        let n = self.n as f64;
        for (i, &x) in row.iter().enumerate() {
            let d = x - self.mean[i];
            self.mean[i] += d / n;
            self.m2[i] += d * (x - self.mean[i]);
            self.min[i] = self.min[i].min(x);
            self.max[i] = self.max[i].max(x);
        }
    }

    /// Sample standard deviation of axis `i` (0 for fewer than 2 samples).
    pub fn std(&self, i: usize) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.m2[i] / (self.n - 1) as f64).max(0.0).sqrt()
        }
    }
}

/// Streaming window statistics: push rows in (roughly) time order, then [`finish`](Self::finish).
#[derive(Debug, Clone)]
pub struct StillAccumulator {
    opts: StillOptions,
    has_gyro: bool,
    has_accel: bool,
    t0: Option<i64>,
    t_min: i64,
    t_max: i64,
    n: u64,
    pub(super) window_ns: f64,
    pub(super) windows: Vec<WindowStats>,
    fixed: bool,
    head: Vec<(i64, [f64; 6])>,
}

/// Rows held before the window length is fixed from their rate.
const HEAD_ROWS: usize = 4096;

impl StillAccumulator {
    /// A new accumulator. Missing sensors' columns are ignored (pass anything, e.g. NaN).
    pub fn new(opts: StillOptions, has_gyro: bool, has_accel: bool) -> Result<Self> {
        let w = opts.window_s;
        if !(w.is_finite() && w > 0.0) {
            let message = format!("must be a finite window length > 0 s, got {w}");
            return Err(AllanError::InvalidParameter {
                name: "window_s",
                message,
            });
        }
        Ok(Self {
            opts,
            has_gyro,
            has_accel,
            t0: None,
            t_min: i64::MAX,
            t_max: i64::MIN,
            n: 0,
            window_ns: opts.window_s * 1e9,
            windows: Vec::new(),
            fixed: false,
            head: Vec::new(),
        })
    }

    /// Add samples: `t_ns[k]` and `rows[k] = [gx, gy, gz, ax, ay, az]`.
    pub fn push(&mut self, t_ns: &[i64], rows: &[[f64; 6]]) {
        for (&t, r) in t_ns.iter().zip(rows) {
            if self.t0.is_none() {
                self.t0 = Some(t);
            }
            self.t_min = self.t_min.min(t);
            self.t_max = self.t_max.max(t);
            self.n += 1;
            if self.fixed {
                self.place(t, r);
            } else {
                self.head.push((t, *r));
                if self.head.len() >= HEAD_ROWS {
                    self.fix_window();
                }
            }
        }
    }

    /// Window length from the head's rate: `max(window_s, min_window_samples / fs)`.
    pub(super) fn fix_window(&mut self) {
        let span = (self.t_max - self.t_min) as f64 * 1e-9;
        let fs = if span > 0.0 {
            (self.n - 1) as f64 / span
        } else {
            f64::INFINITY
        };
        let w = self
            .opts
            .window_s
            .max(self.opts.min_window_samples as f64 / fs);
        self.window_ns = w * 1e9;
        self.fixed = true;
        for (t, r) in std::mem::take(&mut self.head) {
            self.place(t, &r);
        }
    }

    fn place(&mut self, t: i64, r: &[f64; 6]) {
        let t0 = self.t0.unwrap_or(t);
        let k = ((t.saturating_sub(t0)).max(0) as f64 / self.window_ns) as usize;
        if k >= self.windows.len() {
            self.windows.resize(k + 1, WindowStats::default());
        }
        self.windows[k].add(r);
    }

    /// The report.
    pub fn finish(mut self) -> Result<StillReport> {
        if !self.fixed {
            self.fix_window();
        }
        let span = if self.n >= 2 {
            (self.t_max - self.t_min) as f64 * 1e-9
        } else {
            0.0
        };
        decide(
            &self.windows,
            self.window_ns * 1e-9,
            self.n,
            span,
            self.has_gyro,
            self.has_accel,
            &self.opts,
        )
    }
}

/// Direct two-pass window statistics (the reference of [`StillAccumulator`]): windows of
/// `window_s` from `t_ns[0]`, mean then squared deviations.
pub fn window_stats_direct(t_ns: &[i64], rows: &[[f64; 6]], window_s: f64) -> Vec<WindowStats> {
    let Some(&t0) = t_ns.first() else {
        return Vec::new();
    };
    let idx: Vec<usize> = t_ns
        .iter()
        .map(|&t| ((t - t0).max(0) as f64 / (window_s * 1e9)) as usize)
        .collect();
    let nw = idx.iter().max().map_or(0, |m| m + 1);
    let mut out = vec![WindowStats::default(); nw];
    for (k, w) in out.iter_mut().enumerate() {
        let members: Vec<&[f64; 6]> = rows
            .iter()
            .zip(&idx)
            .filter(|(_, j)| **j == k)
            .map(|(r, _)| r)
            .collect();
        w.n = members.len() as u64;
        if members.is_empty() {
            continue;
        }
        for i in 0..6 {
            let mean = members.iter().map(|r| r[i]).sum::<f64>() / members.len() as f64;
            w.mean[i] = mean;
            w.m2[i] = members.iter().map(|r| (r[i] - mean).powi(2)).sum();
            w.min[i] = members.iter().map(|r| r[i]).fold(f64::INFINITY, f64::min);
            w.max[i] = members
                .iter()
                .map(|r| r[i])
                .fold(f64::NEG_INFINITY, f64::max);
        }
    }
    out
}
