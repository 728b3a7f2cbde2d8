//! Is the record still? Moving intervals, the longest still interval and a unit check, from
//! windowed statistics of the gyro rate and the accelerometer (docs/theory.md §11).
//!
//! Allan analysis assumes the IMU sat still: a flight or a hand-held record gives ADEVs 100–500×
//! a real sensor's. The check cuts the record into windows of `window_s` (1 s, at least
//! `min_window_samples` samples) and computes per window and axis the mean, the standard
//! deviation, the minimum and the maximum — one streaming pass ([`StillAccumulator`], fed with
//! the decoded rows of the MCAP pass or with in-memory arrays), checked against the direct
//! two-pass computation [`window_stats_direct`]. Then, with `b_i` / `c_i` the median over the
//! windows of the gyro / accel window means (the bias and the gravity components), `s̃` the
//! median over the windows of the largest per-axis standard deviation and `fs` the mean rate, a
//! window **moved** when any of
//!
//! * rotation, mean: `max_i |ω̄_i − b_i| > gyro_mean_limit` (0.1 rad/s = 5.7 °/s);
//! * rotation, spread: `max_i σ_ω,i > min(gyro_density_limit·√fs, max(spread_factor·s̃_ω,
//!   gyro_floor_density·√fs))`, i.e. the window is noisier than `spread_factor` (4) times the
//!   record's typical window, above a floor of 1e-3 rad/s/√Hz, or noisier than a white noise of
//!   0.03 rad/s/√Hz whatever the rest of the record does;
//! * acceleration, mean: `max_i |ā_i − c_i| > accel_mean_limit` (0.3 m/s²);
//! * acceleration, spread: as for rotation, with 0.03 m/s²/√Hz and a floor of 1e-3 m/s²/√Hz;
//! * gravity: `| |ā| − g₀ | > gravity_window_tol` (1.0 m/s²), g₀ = 9.80665 m/s² (only when the
//!   unit check below recognised m/s² or g: not on a record whose driver removed gravity).
//!
//! Why these are safe for a still MEMS IMU (white noise N = 1e-4…1e-2 rad/s/√Hz or m/s²/√Hz):
//! a window mean has standard deviation `N/√window_s` ≤ 0.01, so the mean limits are ≥ 10σ
//! (gyro) and ≥ 30σ (accel) — no false alarm in 10⁶ windows; a window of n ≥ 20 samples has a
//! sample standard deviation within a factor 1 ± 3/√(2n) of the truth, far from 4× or from the
//! 3× margin of the absolute density limit over the noisiest MEMS; bias drift over hours (rate
//! random walk, warm-up) stays well below 0.1 rad/s and 0.3 m/s². A flight moves by 0.3–3 rad/s
//! and vibrates by 1–10 m/s² rms. What the rule cannot see: a rotation or acceleration below
//! the limits (a slow tilt under 5.7 °/s, a gentle slide), and a record that rotates at a
//! constant rate throughout (a turntable) — the unit check reports a gyro bias above 0.2 rad/s.
//!
//! Moving windows separated by at most one still window merge into one interval; the still
//! intervals are what remains, less one window on each side next to a motion (settling).
//!
//! Unit check (the median window is taken over the still windows when there are any): the
//! median `|ā|` within ±15 % of 9.80665 says m/s², within ±15 % of 1.0 says g (certain: nothing
//! else reads 1 in a still record); a gyro whose `max_i |b_i| > 0.2 rad/s` or whose median
//! implied white-noise density `s̃_ω/√fs > 0.03 rad/s/√Hz` is *probably* in deg/s (57.3×): a
//! MEMS gyro in rad/s rarely has a bias above 0.2 rad/s (11 °/s) or noise above 0.03. Either can
//! misfire (an uncalibrated gyro with a large bias, a record that rotates at a constant rate,
//! a very noisy sensor) and a deg/s gyro with a small bias and low noise passes unseen: the gyro
//! verdict is a warning, never a refusal.

mod decide;
#[cfg(test)]
mod tests;
mod windows;

pub use decide::decide;
pub use windows::{StillAccumulator, WindowStats, window_stats_direct};

use crate::{AllanError, Result};

/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;

/// Thresholds of the still check (the defaults are those of the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StillOptions {
    /// Window length, s.
    pub window_s: f64,
    /// Minimum samples per window (the window grows to hold them at low rates).
    pub min_window_samples: usize,
    /// Rotation: limit on `|window mean − bias|`, rad/s.
    pub gyro_mean_limit: f64,
    /// Acceleration: limit on `|window mean − median mean|`, m/s².
    pub accel_mean_limit: f64,
    /// Spread limit relative to the record's median window standard deviation.
    pub spread_factor: f64,
    /// Absolute spread limit as a white-noise density, rad/s/√Hz.
    pub gyro_density_limit: f64,
    /// Absolute spread limit as a white-noise density, m/s²/√Hz.
    pub accel_density_limit: f64,
    /// Floor of the relative spread limit, rad/s/√Hz.
    pub gyro_floor_density: f64,
    /// Floor of the relative spread limit, m/s²/√Hz.
    pub accel_floor_density: f64,
    /// Per-window limit on `| |ā| − g₀ |`, m/s².
    pub gravity_window_tol: f64,
    /// Relative tolerance of the unit check of gravity (0.15: ±15 %).
    pub gravity_unit_tol: f64,
    /// Gyro bias above which the gyro looks like deg/s, rad/s.
    pub gyro_bias_deg_hint: f64,
    /// Gyro white-noise density above which the gyro looks like deg/s.
    pub gyro_density_deg_hint: f64,
}

impl Default for StillOptions {
    fn default() -> Self {
        Self {
            window_s: 1.0,
            min_window_samples: 20,
            gyro_mean_limit: 0.1,
            accel_mean_limit: 0.3,
            spread_factor: 4.0,
            gyro_density_limit: 0.03,
            accel_density_limit: 0.03,
            gyro_floor_density: 1e-3,
            accel_floor_density: 1e-3,
            gravity_window_tol: 1.0,
            gravity_unit_tol: 0.15,
            gyro_bias_deg_hint: 0.2,
            gyro_density_deg_hint: 0.03,
        }
    }
}

/// What moved in an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// The gyro rules fired.
    Rotation,
    /// The accelerometer rules fired.
    Acceleration,
    /// Both.
    Both,
}

impl Motion {
    /// `"rotation"`, `"acceleration"` or `"both"`.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Rotation => "rotation",
            Motion::Acceleration => "acceleration",
            Motion::Both => "both",
        }
    }
}

/// One interval where the IMU moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingInterval {
    /// Start, s from the first sample.
    pub start_s: f64,
    /// End, s from the first sample.
    pub end_s: f64,
    /// What moved.
    pub motion: Motion,
    /// Largest `|ω_i − b_i|` of any sample and axis in the interval, rad/s (0 without gyro).
    pub peak_rotation: f64,
    /// Largest `|a_i − c_i|` of any sample and axis in the interval, m/s² (0 without accel).
    pub peak_accel: f64,
}

/// Accelerometer unit verdict from the gravity magnitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccelUnit {
    /// |a| ≈ 9.81: m/s².
    Si,
    /// |a| ≈ 1: g.
    G,
    /// Neither (or no accelerometer).
    Unknown,
}

impl AccelUnit {
    /// `"m/s^2"`, `"g"` or `"unknown"`.
    pub fn name(self) -> &'static str {
        match self {
            AccelUnit::Si => "m/s^2",
            AccelUnit::G => "g",
            AccelUnit::Unknown => "unknown",
        }
    }
}

/// Result of the still check.
#[derive(Debug, Clone, PartialEq)]
pub struct StillReport {
    /// True when no window moved.
    pub still: bool,
    /// Window length used, s.
    pub window_s: f64,
    /// Mean sample rate, Hz.
    pub fs: f64,
    /// Record length (last − first time), s.
    pub duration_s: f64,
    /// Windows with enough samples to judge.
    pub n_windows: usize,
    /// Start of each window, s.
    pub window_start_s: Vec<f64>,
    /// Whether each window moved (a window with too few samples counts as still).
    pub window_moving: Vec<bool>,
    /// Largest `|ω̄_i − b_i|` per window, rad/s.
    pub window_gyro_dev: Vec<f64>,
    /// Largest `|ā_i − c_i|` per window, m/s².
    pub window_accel_dev: Vec<f64>,
    /// Largest gyro standard deviation per window, rad/s.
    pub window_gyro_std: Vec<f64>,
    /// Largest accel standard deviation per window, m/s².
    pub window_accel_std: Vec<f64>,
    /// `|ā|` per window, m/s² (in the input's unit).
    pub window_gravity: Vec<f64>,
    /// Moving intervals, in time order.
    pub moving: Vec<MovingInterval>,
    /// Longest still interval `(start_s, end_s)`, if any.
    pub longest_still: Option<(f64, f64)>,
    /// Fraction of the judged windows that moved.
    pub moving_fraction: f64,
    /// Gyro bias estimate `b` (median window mean per axis), rad/s.
    pub gyro_bias: [f64; 3],
    /// Median over the windows of the largest per-axis gyro std, rad/s.
    pub gyro_typical_std: f64,
    /// Median over the windows of the largest per-axis accel std, m/s².
    pub accel_typical_std: f64,
    /// Median `|ā|` (of the still windows when there are any), in the input's unit.
    pub gravity_magnitude: f64,
    /// Accelerometer unit read from `gravity_magnitude`.
    pub accel_unit: AccelUnit,
    /// Implied gyro white-noise density `gyro_typical_std/√fs` (the Allan white-noise N of a white noise: ADEV(1/fs) = N√fs).
    pub gyro_density: f64,
    /// The gyro looks like deg/s (a warning: see the module documentation).
    pub gyro_looks_deg: bool,
    /// The thresholds used.
    pub options: StillOptions,
    /// Whether the record had a gyro / an accelerometer.
    pub has_gyro: bool,
    /// Whether the record had an accelerometer.
    pub has_accel: bool,
}

/// The still check of in-memory samples (`rows[k] = [gx, gy, gz, ax, ay, az]`).
pub fn check(
    t_ns: &[i64],
    rows: &[[f64; 6]],
    has_gyro: bool,
    has_accel: bool,
    opts: &StillOptions,
) -> Result<StillReport> {
    if t_ns.len() != rows.len() {
        return Err(AllanError::InvalidParameter {
            name: "t_ns",
            message: format!("has {} times for {} rows", t_ns.len(), rows.len()),
        });
    }
    let mut acc = StillAccumulator::new(*opts, has_gyro, has_accel)?;
    acc.push(t_ns, rows);
    acc.finish()
}
