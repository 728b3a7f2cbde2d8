//! Mergeable streaming sums of the timing pass: bursts, lag-1 products of regular intervals,
//! moments and the least-squares clock line (docs/theory.md §5.1, §5.3 step 4).
//!
//! Each chunk of intervals is summed on its own and merged in order. The clock line
//! $t_i - k_i\tilde\Delta = a + b\,k_i$ is fitted from centred co-moments merged pairwise
//! (Chan, Golub & LeVeque): for two sets $A, B$ with $\delta_x = \bar x_B - \bar x_A$,
//!
//! $$S_{xy} = S^A_{xy} + S^B_{xy} + \delta_x \delta_y \frac{n_A n_B}{n_A + n_B}, \qquad
//!   b = S_{xy}/S_{xx},$$
//!
//! and the lag-1 correlation $r_1$ of consecutive regular intervals needs one product per
//! interval (see [`Lag1`]). The plain-index line $t_i - i\tilde\Delta = a + b\,i$ (every stamp
//! one sample) is fitted the same way; its index is exact in every chunk, so it merges without
//! a shift. Its slope and residual RMS decide the buffered-stamps class (§5.4).

use super::{
    BUFFERED_MEDIAN_RATIO, BUFFERED_MIN_WAITS, BUFFERED_OFFGRID, BUFFERED_RMS_PER_WAIT,
    CheckOptions, Defect, TIMESTAMP_NOISE_R1, TimeBase, TimingReport, UNIFORM_REL_JITTER,
};

/// Runs of short (burst) intervals, mergeable across chunks.
#[derive(Debug, Clone, Copy, Default)]
struct Bursts {
    /// Short intervals.
    n_intervals: usize,
    /// Runs started (a short interval after a non-short one).
    n_runs: usize,
    /// The previous interval was short.
    prev_short: bool,
    /// Current run length (counted from this chunk's start).
    run: usize,
    /// Longest run seen (counted from this chunk's start).
    longest: usize,
    /// Length of the leading run when the first non-short interval came (`None`: all short).
    lead: Option<usize>,
}

impl Bursts {
    #[inline(always)]
    fn add(&mut self, short: bool) {
        if short {
            self.n_intervals += 1;
            self.n_runs += usize::from(!self.prev_short);
            self.run += 1;
            self.longest = self.longest.max(self.run);
        } else {
            if self.lead.is_none() {
                self.lead = Some(self.run);
            }
            self.run = 0;
        }
        self.prev_short = short;
    }

    /// Append the runs of the chunk that follows.
    fn absorb(&mut self, o: &Bursts) {
        let o_lead = o.lead.unwrap_or(o.run);
        self.longest = self.longest.max(o.longest).max(self.run + o_lead);
        if self.lead.is_none() {
            self.lead = o.lead.map(|l| self.run + l);
        }
        self.run = if o.lead.is_none() {
            self.run + o.run
        } else {
            o.run
        };
        self.n_intervals += o.n_intervals;
        self.n_runs += o.n_runs;
        self.prev_short = o.prev_short;
    }
}

/// Lag-1 products of consecutive regular intervals, with the values at the runs' ends.
///
/// Over the pairs $(p, x)$ of a run $x_1..x_m$: $\sum p = \sum x_j - x_m$,
/// $\sum x = \sum x_j - x_1$ (same for squares), so only $\sum p x$ is summed per interval
/// and the rest comes from the regular-interval sums and the runs' first and last values.
#[derive(Debug, Clone, Copy, Default)]
struct Lag1 {
    n_pairs: usize,
    spx: f64,
    first: f64,
    first_sq: f64,
    last: f64,
    last_sq: f64,
}

impl Lag1 {
    fn absorb(&mut self, o: &Lag1) {
        self.n_pairs += o.n_pairs;
        self.spx += o.spx;
        self.first += o.first;
        self.first_sq += o.first_sq;
        self.last += o.last;
        self.last_sq += o.last_sq;
    }

    /// Co-moments of the pairs, given `Σx` and `Σx²` over all regular intervals.
    fn moments(&self, sx: f64, sxx: f64) -> Moments {
        Moments {
            n: self.n_pairs as f64,
            sx: sx - self.last,
            sy: sx - self.first,
            sxx: sxx - self.last_sq,
            sxy: self.spx,
            syy: sxx - self.first_sq,
        }
    }
}

/// The scales a pass measures against, fixed before it starts.
#[derive(Debug, Clone, Copy)]
pub(super) struct Scales {
    /// Median positive interval (gap and burst thresholds, gap-corrected index).
    pub(super) median: f64,
    /// Mean regular interval (the grid of the long intervals).
    pub(super) grid: f64,
    /// A mean-period estimate, `duration / (n − 1)` (the plain-index line is fitted to the small
    /// deviation from it, so its residual keeps full precision).
    pub(super) period: f64,
}

/// Streaming state of the main pass (one chunk of intervals).
pub(super) struct Pass {
    median: f64,
    /// Grid the long intervals are measured against (mean regular interval of the sample).
    grid: f64,
    /// Reference slope of the plain-index line (its fit is of the small `t_i − i·period`).
    period: f64,
    gap_thr: f64,
    burst_thr: f64,
    dt_min: f64,
    dt_max: f64,
    /// `n, Σx, Σx²` of the regular `x = Δ − median`.
    n_regular: usize,
    sx: f64,
    sxx: f64,
    lag1: Lag1,
    prev_regular: Option<f64>,
    pub(super) fit: BlockFit,
    /// Gap-corrected index at the chunk's start (an estimate after the first chunk).
    pub(super) k0: f64,
    pub(super) k: f64,
    /// Line of the stamps against their plain index (every stamp one sample).
    pub(super) plain: BlockFit,
    /// Plain index of the last stamp (exact in every chunk).
    pub(super) i: f64,
    n_gaps: usize,
    /// `Σ |Δ/grid − round(Δ/grid)|` over the gaps.
    offgrid: f64,
    longest_gap: f64,
    missing_time: f64,
    missing_samples: u64,
    bursts: Bursts,
    n_dup: usize,
    n_ooo: usize,
    backstep: f64,
    pub(super) finite: bool,
}

impl Pass {
    pub(super) fn new(s: Scales, opts: &CheckOptions) -> Self {
        let Scales {
            median,
            grid,
            period,
        } = s;
        Self {
            median,
            grid,
            period,
            gap_thr: opts.gap_factor * median,
            burst_thr: opts.burst_factor * median,
            dt_min: f64::INFINITY,
            dt_max: f64::NEG_INFINITY,
            n_regular: 0,
            sx: 0.0,
            sxx: 0.0,
            lag1: Lag1::default(),
            prev_regular: None,
            fit: BlockFit::default(),
            k0: 0.0,
            k: 0.0,
            plain: BlockFit::default(),
            i: 0.0,
            n_gaps: 0,
            offgrid: 0.0,
            longest_gap: 0.0,
            missing_time: 0.0,
            missing_samples: 0,
            bursts: Bursts::default(),
            n_dup: 0,
            n_ooo: 0,
            backstep: 0.0,
            finite: true,
        }
    }

    /// Start a chunk after an interval `dt` of the previous chunk: is it short, regular?
    pub(super) fn start_after(&mut self, dt: f64) {
        self.bursts.prev_short = dt > 0.0 && dt < self.burst_thr;
        self.prev_regular = (dt > 0.0 && dt <= self.gap_thr).then_some(dt - self.median);
    }

    /// The run of regular intervals (if any) ends: record its last value.
    #[inline(always)]
    pub(super) fn close_run(&mut self) {
        if let Some(p) = self.prev_regular.take() {
            self.lag1.last += p;
            self.lag1.last_sq += p * p;
        }
    }

    /// One interval `dt` ending at `t_rel` (seconds since the first stamp).
    #[inline(always)]
    pub(super) fn add(&mut self, dt: f64, t_rel: f64) {
        self.dt_max = self.dt_max.max(dt);
        self.i += 1.0;
        self.plain.add(self.i, t_rel - self.i * self.period);
        self.bursts.add(dt > 0.0 && dt < self.burst_thr);
        if dt < 0.0 {
            self.n_ooo += 1;
            self.backstep = self.backstep.max(-dt);
            self.close_run();
            return;
        }
        if dt == 0.0 {
            self.n_dup += 1;
            self.close_run();
            return;
        }
        self.dt_min = self.dt_min.min(dt);
        if dt > self.gap_thr {
            self.add_gap(dt, t_rel);
            return;
        }
        self.k += 1.0;
        // fit the small deviation from k·median (no cancellation in the residual sums)
        self.fit.add(self.k, t_rel - self.k * self.median);
        let x = dt - self.median;
        self.n_regular += 1;
        self.sx += x;
        self.sxx += x * x;
        match self.prev_regular {
            Some(p) => {
                self.lag1.n_pairs += 1;
                self.lag1.spx += p * x;
            }
            None => {
                self.lag1.first += x;
                self.lag1.first_sq += x * x;
            }
        }
        self.prev_regular = Some(x);
    }

    /// A gap interval: it advances the index by `round(Δ/median) ≥ 1` steps.
    #[inline(never)]
    fn add_gap(&mut self, dt: f64, t_rel: f64) {
        let steps = (dt / self.median).round_ties_even().max(1.0);
        let q = dt / self.grid;
        self.offgrid += (q - q.round_ties_even()).abs();
        self.k += steps;
        self.fit.add(self.k, t_rel - self.k * self.median);
        self.n_gaps += 1;
        self.longest_gap = self.longest_gap.max(dt);
        self.missing_time += dt - self.median;
        self.missing_samples += (steps - 1.0) as u64;
        self.close_run();
    }

    /// Append the chunk that follows (it started from this one's last interval).
    pub(super) fn absorb(&mut self, o: Pass) {
        self.dt_min = self.dt_min.min(o.dt_min);
        self.dt_max = self.dt_max.max(o.dt_max);
        self.n_regular += o.n_regular;
        self.sx += o.sx;
        self.sxx += o.sxx;
        self.lag1.absorb(&o.lag1);
        self.prev_regular = o.prev_regular;
        // the chunk's index started at k0; here it truly starts at self.k
        let shift = self.k - o.k0;
        let mut fit = o.fit.finish();
        fit.shift(shift, -shift * self.median);
        self.fit.flush();
        self.fit.total.merge(&fit);
        self.k = o.k + shift;
        self.plain.flush();
        self.plain.total.merge(&o.plain.finish());
        self.i = o.i;
        self.n_gaps += o.n_gaps;
        self.offgrid += o.offgrid;
        self.longest_gap = self.longest_gap.max(o.longest_gap);
        self.missing_time += o.missing_time;
        self.missing_samples += o.missing_samples;
        self.bursts.absorb(&o.bursts);
        self.n_dup += o.n_dup;
        self.n_ooo += o.n_ooo;
        self.backstep = self.backstep.max(o.backstep);
        self.finite &= o.finite;
    }

    /// `n, Σx, Σx²` of the regular intervals as [`Moments`] (x paired with itself).
    fn regular(&self) -> Moments {
        Moments {
            n: self.n_regular as f64,
            sx: self.sx,
            sy: self.sx,
            sxx: self.sxx,
            sxy: self.sxx,
            syy: self.sxx,
        }
    }

    /// The plain-index line and the long intervals: `(line, mean long interval, off-grid
    /// distance, buffered?)` by the rule of docs/theory.md §5.4.
    fn buffered(&self) -> (LineFit, f64, f64, bool) {
        let plain = self.plain.finish();
        let (n_long, median) = (self.n_gaps as f64, self.median);
        // Σ over gaps of (Δ − median) is the missing time
        let long_mean = self.missing_time / n_long + median;
        let offgrid = self.offgrid / n_long;
        let mean_period = self.period + plain.slope();
        let is = self.n_dup == 0
            && self.n_ooo == 0
            && self.n_gaps >= BUFFERED_MIN_WAITS
            && median <= BUFFERED_MEDIAN_RATIO * mean_period
            && plain.residual_rms() <= BUFFERED_RMS_PER_WAIT * long_mean
            && offgrid >= BUFFERED_OFFGRID;
        (plain, long_mean, offgrid, is)
    }

    pub(super) fn finish(
        self,
        n: usize,
        duration: f64,
        quantiles: Vec<f64>,
        exact: bool,
        opts: &CheckOptions,
    ) -> TimingReport {
        let (plain, long_mean, offgrid, buffered) = self.buffered();
        let mean_period = self.period + plain.slope();
        let fit = self.fit.finish();
        let nominal_dt = opts.nominal_fs.map_or(f64::NAN, |fs| 1.0 / fs);
        let regular = self.regular();
        let dt_std = regular.std_x();
        let rel_jitter = dt_std / self.median;
        let r1 = self.lag1.moments(self.sx, self.sxx).corr();
        let b = self.bursts;
        let mut defects = Vec::new();
        let flags = [
            (self.n_ooo > 0, Defect::OutOfOrder),
            (self.n_dup > 0, Defect::Duplicates),
            (self.n_gaps > 0, Defect::Gaps),
            (b.n_runs > 0, Defect::Bursts),
        ];
        let (period, residual_rms) = if buffered {
            (mean_period, plain.residual_rms())
        } else {
            (self.median + fit.slope(), fit.residual_rms())
        };
        // NaN jitter (fewer than 2 regular intervals) counts as uniform: nothing to repair
        let time_base = if buffered {
            // the waits are the buffer's, not lost samples; the short intervals are its transfers
            defects.push(Defect::BufferedStamps);
            TimeBase::MeanRate
        } else {
            defects.extend(flags.iter().filter(|f| f.0).map(|f| f.1));
            if rel_jitter.is_nan() || rel_jitter <= UNIFORM_REL_JITTER {
                TimeBase::Uniform
            } else if r1 < TIMESTAMP_NOISE_R1 {
                defects.push(Defect::TimestampJitter);
                TimeBase::Index
            } else {
                defects.push(Defect::IntervalVariation);
                TimeBase::Resample
            }
        };
        let gaps = if buffered {
            (0, 0.0, 0.0, 0)
        } else {
            (
                self.n_gaps,
                self.longest_gap,
                self.missing_time,
                self.missing_samples,
            )
        };
        TimingReport {
            n_samples: n,
            duration_s: duration,
            median_dt_s: self.median,
            nominal_rate_hz: 1.0 / self.median,
            fit_period_s: period,
            fit_rate_hz: 1.0 / period,
            clock_drift_ppm: (nominal_dt / period - 1.0) * 1e6,
            fit_residual_rms_s: residual_rms,
            mean_rate_hz: 1.0 / mean_period,
            mean_rate_residual_rms_s: plain.residual_rms(),
            dt_mean_s: self.median + regular.mean_x(),
            dt_std_s: dt_std,
            rel_jitter,
            dt_lag1_autocorr: r1,
            dt_min_s: self.dt_min,
            dt_max_s: self.dt_max,
            dt_quantiles_s: quantiles,
            quantiles_exact: exact,
            gap_threshold_s: self.gap_thr,
            dt_grid_s: self.grid,
            long_dt_mean_s: long_mean,
            long_dt_offgrid: offgrid,
            n_waits: if buffered { self.n_gaps } else { 0 },
            n_gaps: gaps.0,
            longest_gap_s: gaps.1,
            missing_time_s: gaps.2,
            missing_samples: gaps.3,
            n_burst_intervals: b.n_intervals,
            n_bursts: b.n_runs,
            longest_burst_samples: if b.longest > 0 { b.longest + 1 } else { 0 },
            n_duplicates: self.n_dup,
            n_out_of_order: self.n_ooo,
            largest_backstep_s: self.backstep,
            defects,
            time_base,
        }
    }
}

/// Plain sums of pairs of small (centred) values: `n, Σx, Σy, Σx², Σxy, Σy²`.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    sxy: f64,
    syy: f64,
}

impl Moments {
    #[inline(always)]
    fn add(&mut self, x: f64, y: f64) {
        self.n += 1.0;
        self.sx += x;
        self.sy += y;
        self.sxx += x * x;
        self.sxy += x * y;
        self.syy += y * y;
    }

    fn mean_x(&self) -> f64 {
        self.sx / self.n
    }

    fn cxx(&self) -> f64 {
        self.sxx - self.sx * self.sx / self.n
    }

    fn cxy(&self) -> f64 {
        self.sxy - self.sx * self.sy / self.n
    }

    fn cyy(&self) -> f64 {
        self.syy - self.sy * self.sy / self.n
    }

    /// Sample standard deviation of x (ddof = 1); NaN below 2 values.
    fn std_x(&self) -> f64 {
        if self.n < 2.0 {
            f64::NAN
        } else {
            (self.cxx().max(0.0) / (self.n - 1.0)).sqrt()
        }
    }

    /// Correlation of x and y; NaN below 2 pairs or without spread.
    fn corr(&self) -> f64 {
        let (a, b) = (self.cxx(), self.cyy());
        if self.n < 2.0 || a <= 0.0 || b <= 0.0 {
            f64::NAN
        } else {
            self.cxy() / (a * b).sqrt()
        }
    }
}

/// Least-squares line `y = a + b x` from centred co-moments (Chan et al. pairwise merging).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LineFit {
    n: f64,
    mx: f64,
    my: f64,
    sxx: f64,
    sxy: f64,
    syy: f64,
}

impl LineFit {
    /// Merge another set of points given by its count, means and centred co-moments.
    fn merge(&mut self, o: &LineFit) {
        if o.n == 0.0 {
            return;
        }
        let n = self.n + o.n;
        let (dx, dy) = (o.mx - self.mx, o.my - self.my);
        let f = self.n * o.n / n;
        self.sxx += o.sxx + dx * dx * f;
        self.sxy += o.sxy + dx * dy * f;
        self.syy += o.syy + dy * dy * f;
        self.mx += dx * o.n / n;
        self.my += dy * o.n / n;
        self.n = n;
    }

    /// Move every point by `(dx, dy)`: the means move, the centred co-moments do not.
    fn shift(&mut self, dx: f64, dy: f64) {
        self.mx += dx;
        self.my += dy;
    }

    pub(crate) fn slope(&self) -> f64 {
        self.sxy / self.sxx
    }

    fn residual_rms(&self) -> f64 {
        ((self.syy - self.sxy * self.sxy / self.sxx).max(0.0) / self.n).sqrt()
    }
}

/// Points per block of [`BlockFit`].
const FIT_BLOCK: f64 = 4096.0;

/// Streaming line fit: plain sums over short blocks (values relative to the block's first
/// point, so no cancellation), merged into a [`LineFit`] once per block.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct BlockFit {
    x0: f64,
    y0: f64,
    block: Moments,
    total: LineFit,
}

impl BlockFit {
    #[inline(always)]
    pub(super) fn add(&mut self, x: f64, y: f64) {
        if self.block.n == 0.0 {
            self.x0 = x;
            self.y0 = y;
        }
        self.block.add(x - self.x0, y - self.y0);
        if self.block.n >= FIT_BLOCK {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let b = &self.block;
        if b.n > 0.0 {
            let piece = LineFit {
                n: b.n,
                mx: self.x0 + b.sx / b.n,
                my: self.y0 + b.sy / b.n,
                sxx: b.cxx(),
                sxy: b.cxy(),
                syy: b.cyy(),
            };
            self.total.merge(&piece);
        }
        self.block = Moments::default();
    }

    fn finish(mut self) -> LineFit {
        self.flush();
        self.total
    }
}
