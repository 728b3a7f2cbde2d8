//! Timing check and repair inside the streaming pass (docs/theory.md §5.3), as a [`ChunkStage`].
//!
//! $$y^{\rm out}_j = \frac{\theta(g_{j+1}) - \theta(g_j)}{h},\qquad g_j = g_0 + j h,\quad
//!   h = \hat\tau_0 = \text{fit period of the first } K \text{ stamps}$$
//!
//! (integrate, interpolate the integral, difference: [`crate::resample`], docs/theory.md §5.2 (d)).
//!
//! **The rate is fixed before any sample is placed.** The stage holds back the first
//! [`RepairOptions::head`] samples (default [`DEFAULT_HEAD`] = 65 536, about 3.7 MB), runs the
//! full [`timing::check()`] on their stamps and takes from it
//!
//! * the grid step and nominal input interval `h = fit_period_s` (least-squares line of `t`
//!   against the gap-corrected index, the rate [`crate::resample`] uses in memory);
//! * the decision ([`decide`], docs/theory.md §5.3 step 4): a clean periodic clock (no defect) is
//!   not resampled; hardware-uniform samples with noisy stamps (and a uniform clock with gaps
//!   or duplicates) go on index time; real interval variation, bursts or skew is resampled on
//!   the timestamps; buffered stamps (a uniform clock read in bursts, §5.4) pass through
//!   as they are at the head's mean rate (the plain-index line);
//! * the gap threshold `1.5 h` (a gap lost samples) and the split threshold `4 h` (a longer
//!   stretch ends the segment; shorter ones are filled with the local mean rate), the defaults
//!   of `allanrs.resample`.
//!
//! Then the held samples and every later chunk stream through one [`Resampler`] (state O(k),
//! independent of the record length) and a [`StreamCheck`] of every stamp. At the end the
//! full-record fit rate is compared with the head's (`rate_discrepancy_ppm`): τ is off by that
//! relative amount, and a large value (a clock that changes rate) is reported. A record shorter
//! than the head is checked and repaired as a whole, exactly as in memory.
//!
//! **Duplicates and order** — the rules of the in-memory path: each decoded chunk is sorted
//! by time (stable; the readers sort whole records the same way; the backward steps put right
//! are counted in `sorted_in_chunk`); a repeated stamp with identical payload is dropped, with
//! a different payload merged (mean); a stamp earlier than the previous chunk's last one starts
//! a new segment (`out_of_order_splits`). Segment starts reach the streaming OADEV through
//! [`ChunkStage::segment_starts`], so no second difference spans a gap.

use crate::error::{AllanError, Result};
use crate::io::ChunkStage;
use crate::io::SortChunk;
use crate::io::mcap::ImuBatch;
use crate::resample::{
    DuplicatePolicy, OrderPolicy, ResampleOptions, ResampleOutput, ResampleReport,
    ResampleTimeBase, Resampler, Sampling,
};
use crate::series::Series;
use crate::timing::{self, CheckOptions, StreamCheck, TimeBase, TimeUnit, TimingReport};

/// Samples held back to fix the rate and the decision (2^16).
pub const DEFAULT_HEAD: usize = 1 << 16;

/// Gap threshold in fitted periods (an interval longer than this lost samples).
pub const GAP_FACTOR: f64 = 1.5;

/// Missing stretches longer than this many fitted periods split the record.
pub const SPLIT_PERIODS: f64 = 4.0;

/// Axes of an [`ImuBatch`] row.
const K: usize = 6;

/// What the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RepairMode {
    /// Decide from the timing check of the head ([`decide`]).
    #[default]
    Auto,
    /// Check only; the samples are used as they are (uniform sampling assumed).
    None,
    /// Always resample on the timestamps.
    Resample,
}

impl RepairMode {
    /// `"auto"`, `"none"`, `"resample"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::None => "none",
            Self::Resample => "resample",
        }
    }
}

crate::named_enum!(RepairMode, "repair", [Auto, None, Resample]);

/// What the stage did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RepairAction {
    /// Samples used as they are (no resampling).
    None,
    /// Index time: each sample placed in its own grid cell at the fitted period; gaps filled
    /// or split, duplicates merged (hardware-uniform clock, docs/theory.md §5.3 step 4).
    Index,
    /// Integrate, interpolate at uniform times, difference (real interval variation).
    Resample,
    /// Samples used as they are at the mean rate of the plain-index line (buffered stamps of a
    /// uniform clock, docs/theory.md §5.4): every stamp one sample, no gap filled.
    MeanRate,
}

impl RepairAction {
    /// `"none"`, `"index"`, `"resample"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Index => "index",
            Self::Resample => "resample",
            Self::MeanRate => "mean_rate",
        }
    }
}

/// The decision of [`RepairMode::Auto`] from the check of the head (docs/theory.md §5.3 step 4):
/// no defect → [`RepairAction::None`]; recommended time base `resample` (interval variation,
/// the only class where the intervals really vary) → [`RepairAction::Resample`]; buffered
/// stamps (time base `mean_rate`) → [`RepairAction::MeanRate`]; otherwise
/// (timestamp jitter on a uniform clock, or a uniform clock with gaps, duplicates, bursts or
/// backward steps) → [`RepairAction::Index`].
pub fn decide(mode: RepairMode, head: &TimingReport) -> RepairAction {
    decide_on(mode, !head.defects.is_empty(), head.time_base)
}

/// [`decide`] from the two facts of the check it uses: whether any defect was found and the
/// recommended time base (the in-memory path of `allanrs.timing.repair_action` calls this).
pub fn decide_on(mode: RepairMode, has_defects: bool, time_base: TimeBase) -> RepairAction {
    match mode {
        RepairMode::None => RepairAction::None,
        RepairMode::Resample => RepairAction::Resample,
        RepairMode::Auto if !has_defects => RepairAction::None,
        RepairMode::Auto => match time_base {
            TimeBase::Resample => RepairAction::Resample,
            TimeBase::MeanRate => RepairAction::MeanRate,
            TimeBase::Index | TimeBase::Uniform => RepairAction::Index,
        },
    }
}

/// Options of [`RepairStage`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepairOptions {
    /// Requested repair.
    pub mode: RepairMode,
    /// Samples held back to fix the rate and the decision (>= 3).
    pub head: usize,
    /// What each value is (ROS 2 `Imu` drivers: averages over the output period).
    pub sampling: Sampling,
}

impl Default for RepairOptions {
    fn default() -> Self {
        Self {
            mode: RepairMode::Auto,
            head: DEFAULT_HEAD,
            sampling: Sampling::Average,
        }
    }
}

/// What the stage found and did; complete after [`ChunkStage::finish`].
#[derive(Debug, Clone, PartialEq)]
pub struct RepairSummary {
    /// Requested mode.
    pub mode: RepairMode,
    /// What was done.
    pub action: RepairAction,
    /// Samples the rate and the decision came from.
    pub head_samples: usize,
    /// Check of the head's stamps (the rate and the decision).
    pub head: TimingReport,
    /// Check of every stamp (median and quantiles from the head).
    pub full: TimingReport,
    /// `(full.fit_rate_hz / head.fit_rate_hz − 1)·10⁶`: the relative error of τ, ppm.
    pub rate_discrepancy_ppm: f64,
    /// Backward steps inside decoded chunks, put right by sorting the chunk.
    pub sorted_in_chunk: usize,
    /// What the resampler did (`None` for [`RepairAction::None`] and [`RepairAction::MeanRate`]).
    pub resample: Option<ResampleReport>,
}

/// State after the decision.
struct Running {
    action: RepairAction,
    head: TimingReport,
    check: StreamCheck<i64>,
    resampler: Option<Resampler<i64>>,
    fs: f64,
}

/// The repair stage: see the module docs.
pub struct RepairStage {
    opts: RepairOptions,
    head_t: Vec<i64>,
    head_rows: Vec<[f64; K]>,
    head_samples: usize,
    run: Option<Running>,
    out: ResampleOutput,
    starts: Vec<usize>,
    sorted_in_chunk: usize,
    /// First stamp (grid times of the emitted rows count from it).
    t0: Option<i64>,
    rows_out: u64,
    /// Stamps that reached the check.
    n_stamps: usize,
    summary: Option<RepairSummary>,
}

impl RepairStage {
    /// A stage with `opts`.
    ///
    /// # Errors
    /// `InvalidParameter` for `head < 3`.
    pub fn new(opts: RepairOptions) -> Result<Self> {
        if opts.head < 3 {
            return Err(AllanError::InvalidParameter {
                name: "head",
                message: format!(
                    "must be >= 3 stamps (the rate is fitted on them), got {}",
                    opts.head
                ),
            });
        }
        Ok(Self {
            opts,
            head_t: Vec::new(),
            head_rows: Vec::new(),
            head_samples: 0,
            run: None,
            out: ResampleOutput::new(K),
            starts: Vec::new(),
            sorted_in_chunk: 0,
            t0: None,
            rows_out: 0,
            n_stamps: 0,
            summary: None,
        })
    }

    /// The report, once the stream is finished.
    pub fn summary(&self) -> Option<&RepairSummary> {
        self.summary.as_ref()
    }

    /// Bytes held by the stage (head buffers until the decision, then the resampler's O(k)
    /// vectors and the reused output buffer): independent of the record length.
    pub fn state_bytes(&self) -> usize {
        let head = self.head_t.capacity() * 8 + self.head_rows.capacity() * 8 * K;
        let out = self.out.values.capacity() * 8
            + self.out.segment_starts.capacity() * 8
            + self.starts.capacity() * 8;
        // the resampler: ten vectors of k values (pending, last, scratch, EMA, d², cell sums)
        let rs = self.run.as_ref().map_or(0, |r| {
            usize::from(r.resampler.is_some())
                * (std::mem::size_of::<Resampler<i64>>() + 10 * 8 * K)
        });
        std::mem::size_of::<Self>() + head + out + rs
    }

    /// Check the head, decide, and start the resampler.
    fn start(&mut self) -> Result<Running> {
        let copts = CheckOptions {
            unit: TimeUnit::Nanoseconds,
            ..CheckOptions::default()
        };
        let head = timing::check(&self.head_t, &copts)?;
        let action = decide(self.opts.mode, &head);
        let mut check = StreamCheck::from_head(&head, &copts);
        check.extend(&self.head_t);
        let period = head.fit_period_s;
        let resampler = match action {
            RepairAction::None | RepairAction::MeanRate => None,
            RepairAction::Index | RepairAction::Resample => {
                let time_base = if action == RepairAction::Index {
                    ResampleTimeBase::Index
                } else {
                    ResampleTimeBase::Timestamps
                };
                let ropts = ResampleOptions {
                    fs: head.fit_rate_hz,
                    input_dt_s: period,
                    sampling: self.opts.sampling,
                    time_base,
                    unit: TimeUnit::Nanoseconds,
                    gap_threshold_s: GAP_FACTOR * period,
                    split_gap_s: SPLIT_PERIODS * period,
                    duplicates: DuplicatePolicy::Merge,
                    out_of_order: OrderPolicy::Split,
                };
                Some(Resampler::new(ropts, K)?)
            }
        };
        Ok(Running {
            action,
            fs: head.fit_rate_hz,
            head,
            check,
            resampler,
        })
    }

    /// Decide on the held-back head and push it through; its rows go to `batch`.
    fn release(&mut self, batch: &mut ImuBatch) -> Result<()> {
        let run = self.start()?;
        self.run = Some(run);
        self.head_samples = self.head_t.len();
        let t = std::mem::take(&mut self.head_t);
        let rows = std::mem::take(&mut self.head_rows);
        self.feed_and_emit(&t, rows, batch, true)
    }

    /// Feed a sorted chunk to the running stage (check, then resampler or pass-through) and
    /// put what it yields into `batch`. `checked`: the stamps already went to the check.
    fn feed_and_emit(
        &mut self,
        t: &[i64],
        rows: Vec<[f64; K]>,
        batch: &mut ImuBatch,
        checked: bool,
    ) -> Result<()> {
        let Some(run) = self.run.as_mut() else {
            return Ok(());
        };
        if !checked {
            run.check.extend(t);
        }
        self.n_stamps += t.len();
        self.starts.clear();
        let fs = run.fs;
        let Some(rs) = run.resampler.as_mut() else {
            batch.t_ns = t.to_vec();
            batch.rows = rows;
            return Ok(());
        };
        let n = rows.len();
        let flat = rows.as_flattened();
        let cols: Vec<Series<'_, f64>> = (0..K)
            .map(|a| Series::c_order_column(flat, n, K, a))
            .collect::<Result<_>>()?;
        rs.push(t, &cols, &mut self.out)?;
        self.emit(batch, fs);
        Ok(())
    }

    /// Move the resampled rows of `self.out` to the end of `batch` (times: grid cell ends
    /// counted from the first stamp, segments not separated in them).
    fn emit(&mut self, batch: &mut ImuBatch, fs: f64) {
        let offset = batch.rows.len();
        self.starts
            .extend(self.out.segment_starts.iter().map(|s| s + offset));
        let t0 = self.t0.unwrap_or(0);
        for (i, c) in self.out.values.chunks_exact(K).enumerate() {
            let cell = (self.rows_out + i as u64 + 1) as f64;
            batch.t_ns.push(t0.saturating_add((cell * 1e9 / fs) as i64));
            batch.rows.push(std::array::from_fn(|j| c[j]));
        }
        self.rows_out += self.out.rows() as u64;
        self.out.clear();
    }
}

impl ChunkStage for RepairStage {
    fn process(&mut self, batch: &mut ImuBatch) -> Result<()> {
        self.sorted_in_chunk += batch.t_ns.windows(2).filter(|w| w[1] < w[0]).count();
        SortChunk.process(batch)?;
        if self.t0.is_none() {
            self.t0 = batch.t_ns.first().copied();
        }
        let t = std::mem::take(&mut batch.t_ns);
        let rows = std::mem::take(&mut batch.rows);
        if self.run.is_some() {
            return self.feed_and_emit(&t, rows, batch, false);
        }
        // exactly `head` stamps are held back; the rest of this chunk follows the release
        let take = (self.opts.head - self.head_t.len()).min(t.len());
        self.head_t.extend_from_slice(&t[..take]);
        self.head_rows.extend_from_slice(&rows[..take]);
        if self.head_t.len() < self.opts.head {
            return Ok(()); // still held back: an empty batch
        }
        self.release(batch)?;
        if take < t.len() {
            let mut rest = ImuBatch::default();
            let keep = self.starts.clone();
            self.feed_and_emit(&t[take..], rows[take..].to_vec(), &mut rest, false)?;
            let offset = batch.rows.len();
            self.starts = keep
                .into_iter()
                .chain(self.starts.iter().map(|s| s + offset))
                .collect();
            batch.t_ns.extend(rest.t_ns);
            batch.rows.extend(rest.rows);
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<ImuBatch> {
        let mut batch = ImuBatch::default();
        self.starts.clear();
        if self.run.is_none() && self.summary.is_none() {
            if self.head_t.len() < 3 {
                return Err(AllanError::TooShort {
                    n: self.head_t.len(),
                    need: 3,
                });
            }
            self.release(&mut batch)?;
        }
        let Some(run) = self.run.take() else {
            return Ok(batch);
        };
        let resample = run.resampler.map(|rs| {
            let rep = rs.finish(&mut self.out);
            self.emit(&mut batch, run.fs);
            rep
        });
        let full = run.check.finish(self.head_samples == self.n_stamps);
        self.summary = Some(RepairSummary {
            mode: self.opts.mode,
            action: run.action,
            head_samples: self.head_samples,
            rate_discrepancy_ppm: (full.fit_rate_hz / run.head.fit_rate_hz - 1.0) * 1e6,
            head: run.head,
            full,
            sorted_in_chunk: self.sorted_in_chunk,
            resample,
        });
        Ok(batch)
    }

    fn segment_starts(&self) -> &[usize] {
        &self.starts
    }

    fn output_rate_hz(&self) -> Option<f64> {
        let s = self.summary.as_ref()?;
        match s.action {
            RepairAction::None => None,
            // rows untouched: their rate is the mean rate of every stamp, known at the end
            RepairAction::MeanRate => Some(s.full.mean_rate_hz),
            RepairAction::Index | RepairAction::Resample => Some(s.head.fit_rate_hz),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::resample::resample;
    use crate::test_util::Lcg;

    /// PX4-like stamps: 250 Hz with ±`jit` uniform interval variation, duplicates at `dups`,
    /// samples removed at `drop` (a gap), and white rows with gravity on accel z.
    fn record(n: usize, jit: f64, dups: &[usize], drop: std::ops::Range<usize>) -> ImuBatch {
        let mut lcg = Lcg::new(12345);
        let mut u = || lcg.centred();
        let mut t = 1_700_000_000_000_000_000i64;
        let mut b = ImuBatch::default();
        for i in 0..n {
            t += (4e6 * (1.0 + 2.0 * jit * u())) as i64;
            if drop.contains(&i) {
                continue;
            }
            let row: [f64; K] =
                std::array::from_fn(|j| u() * 1e-2 + if j == 5 { 9.81 } else { 0.0 });
            b.t_ns.push(t);
            b.rows.push(row);
            if dups.contains(&i) {
                b.t_ns.push(t);
                b.rows.push(row.map(|v| v + 1e-3));
            }
        }
        b
    }

    fn run_stage(
        b: &ImuBatch,
        opts: RepairOptions,
        chunk: usize,
    ) -> (RepairStage, ImuBatch, Vec<usize>) {
        let mut st = RepairStage::new(opts).unwrap();
        let mut out = ImuBatch::default();
        let mut starts = Vec::new();
        let mut take = |x: ImuBatch, st: &RepairStage, out: &mut ImuBatch| {
            starts.extend(st.segment_starts().iter().map(|s| s + out.rows.len()));
            out.t_ns.extend(x.t_ns);
            out.rows.extend(x.rows);
        };
        for (t, r) in b.t_ns.chunks(chunk).zip(b.rows.chunks(chunk)) {
            let mut x = ImuBatch {
                t_ns: t.to_vec(),
                rows: r.to_vec(),
            };
            st.process(&mut x).unwrap();
            take(x, &st, &mut out);
        }
        let tail = st.finish().unwrap();
        take(tail, &st, &mut out);
        (st, out, starts)
    }

    /// The in-memory resampler on the whole record with the head's period.
    fn in_memory(
        b: &ImuBatch,
        head: usize,
        base: ResampleTimeBase,
    ) -> (ResampleOutput, ResampleReport) {
        let copts = CheckOptions {
            unit: TimeUnit::Nanoseconds,
            ..CheckOptions::default()
        };
        let h = timing::check(&b.t_ns[..head.min(b.len())], &copts).unwrap();
        let p = h.fit_period_s;
        let flat = b.rows.as_flattened();
        let cols: Vec<Series<'_, f64>> = (0..K)
            .map(|a| Series::c_order_column(flat, b.len(), K, a).unwrap())
            .collect();
        let opts = ResampleOptions {
            fs: h.fit_rate_hz,
            input_dt_s: p,
            time_base: base,
            unit: TimeUnit::Nanoseconds,
            gap_threshold_s: 1.5 * p,
            split_gap_s: 4.0 * p,
            ..ResampleOptions::at_rate(h.fit_rate_hz)
        };
        resample(&b.t_ns, None, &cols, &opts).unwrap()
    }

    #[test]
    fn chunked_stage_equals_the_in_memory_resampler_bit_for_bit() {
        let b = record(30_000, 0.05, &[100, 7_000, 20_001], 12_000..12_040);
        for (head, chunk) in [(DEFAULT_HEAD, 997), (5_000, 4096), (5_000, 1)] {
            let opts = RepairOptions {
                head,
                ..RepairOptions::default()
            };
            let (st, out, starts) = run_stage(&b, opts, chunk);
            let s = st.summary().unwrap();
            assert_eq!(
                s.action,
                RepairAction::Resample,
                "jitter 5 %: interval variation"
            );
            let (want, rep) = in_memory(&b, head, ResampleTimeBase::Timestamps);
            let got: Vec<f64> = out.rows.iter().flatten().copied().collect();
            assert!(
                got == want.values,
                "head {head}, chunk {chunk}: rows differ"
            );
            assert_eq!(starts, want.segment_starts);
            assert_eq!(s.resample.as_ref().unwrap(), &rep);
            assert_eq!(
                (rep.duplicates_merged, rep.gaps_split, rep.n_segments),
                (3, 1, 2)
            );
            assert_eq!(s.head_samples, head.min(b.len()));
            // the full check sees every stamp; the head's rate is within ~1e-3 of the full one
            assert_eq!(s.full.n_samples, b.len());
            assert_eq!((s.full.n_duplicates, s.full.n_gaps), (3, 1));
            assert!(
                s.rate_discrepancy_ppm.abs() < 1000.0,
                "{}",
                s.rate_discrepancy_ppm
            );
            assert_eq!(st.output_rate_hz(), Some(s.head.fit_rate_hz));
        }
    }

    #[test]
    fn a_record_shorter_than_the_head_gets_the_full_check() {
        let b = record(3_000, 0.05, &[10], 0..0);
        let (st, _, _) = run_stage(&b, RepairOptions::default(), 500);
        let s = st.summary().unwrap();
        let copts = CheckOptions {
            unit: TimeUnit::Nanoseconds,
            ..CheckOptions::default()
        };
        let want = timing::check(&b.t_ns, &copts).unwrap();
        // (Debug text: NaN fields compare unequal)
        assert_eq!(format!("{:?}", s.full), format!("{want:?}"));
        assert_eq!(format!("{:?}", s.head), format!("{want:?}"));
        assert_eq!(s.rate_discrepancy_ppm, 0.0);
    }

    #[test]
    fn clean_clock_is_passed_through_untouched() {
        let mut b = record(20_000, 0.0, &[], 0..0);
        b.t_ns = (0..b.len() as i64).map(|i| 5_000 + 4_000_000 * i).collect();
        let opts = RepairOptions {
            head: 1000,
            ..RepairOptions::default()
        };
        let (st, out, starts) = run_stage(&b, opts, 333);
        let s = st.summary().unwrap();
        assert_eq!(s.action, RepairAction::None);
        assert!(s.head.defects.is_empty() && s.full.defects.is_empty());
        assert!(s.resample.is_none());
        assert_eq!(out, b);
        assert!(starts.is_empty());
        assert_eq!(st.output_rate_hz(), None);
        // the same clock with a gap: index time, gap split, rows otherwise unchanged
        let mut g = b.clone();
        g.t_ns.drain(9_000..9_100);
        g.rows.drain(9_000..9_100);
        // (the gap must lie in the head: a clean head means no repair, see the CLI warning)
        let (st, out, starts) = run_stage(&g, RepairOptions::default(), 333);
        let s = st.summary().unwrap();
        assert_eq!(s.action, RepairAction::Index);
        assert_eq!(starts, vec![0, 9_000]);
        let rep = s.resample.as_ref().unwrap();
        assert_eq!((rep.gaps_split, rep.gaps_filled, rep.n_segments), (1, 0, 2));
        // each row is its own sample up to the rounding of the cell boundaries (the fitted
        // period to ~1e-13, accumulated over thousands of cells: weights of ~1e-9 from a neighbour)
        assert_eq!(out.rows.len(), g.rows.len());
        for (i, (a, w)) in out.rows.iter().zip(&g.rows).enumerate() {
            for j in 0..K {
                assert!(
                    (a[j] - w[j]).abs() <= 1e-9 * w[j].abs().max(1.0),
                    "row {i} axis {j}: {} vs {}",
                    a[j],
                    w[j]
                );
            }
        }
    }

    #[test]
    fn decisions_follow_the_defect_class() {
        let clean = record(2_000, 0.0, &[], 0..0);
        let mut c = clean.clone();
        c.t_ns = (0..c.len() as i64).map(|i| 4_000_000 * i).collect();
        let copts = CheckOptions {
            unit: TimeUnit::Nanoseconds,
            ..CheckOptions::default()
        };
        let h = timing::check(&c.t_ns, &copts).unwrap();
        assert_eq!(decide(RepairMode::Auto, &h), RepairAction::None);
        assert_eq!(decide(RepairMode::Resample, &h), RepairAction::Resample);
        // white stamp noise on a uniform clock (lag-1 r ≈ −1/2): index time, not resampled
        let mut noisy = c.t_ns.clone();
        let mut s = 7u64;
        for v in &mut noisy {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            *v += ((s >> 40) % 200_000) as i64;
        }
        let h = timing::check(&noisy, &copts).unwrap();
        assert_eq!(h.time_base, TimeBase::Index);
        assert_eq!(decide(RepairMode::Auto, &h), RepairAction::Index);
        let j = record(2_000, 0.05, &[], 0..0);
        let h = timing::check(&j.t_ns, &copts).unwrap();
        assert_eq!(decide(RepairMode::Auto, &h), RepairAction::Resample);
        assert_eq!(decide(RepairMode::None, &h), RepairAction::None);
        assert!(
            RepairStage::new(RepairOptions {
                head: 2,
                ..RepairOptions::default()
            })
            .is_err()
        );
    }

    #[test]
    fn backward_steps_are_sorted_in_a_chunk_and_split_across_chunks() {
        let mut b = record(4_000, 0.05, &[], 0..0);
        b.t_ns.swap(10, 11); // inside the first chunk of 1000
        b.t_ns.swap(1_999, 2_000); // across chunks 2 and 3
        let opts = RepairOptions {
            head: 500,
            ..RepairOptions::default()
        };
        let (st, _, starts) = run_stage(&b, opts, 1000);
        let s = st.summary().unwrap();
        assert_eq!(s.sorted_in_chunk, 1);
        assert_eq!(s.resample.as_ref().unwrap().out_of_order_splits, 1);
        assert_eq!(s.full.n_out_of_order, 1);
        assert_eq!(starts.len(), 2);
    }

    #[test]
    fn state_is_independent_of_the_record_length() {
        let short = record(20_000, 0.05, &[5], 0..0);
        let long = record(400_000, 0.05, &[5], 0..0);
        let opts = RepairOptions {
            head: 4_096,
            ..RepairOptions::default()
        };
        let (a, _, _) = run_stage(&short, opts, 4096);
        let (b, _, _) = run_stage(&long, opts, 4096);
        assert_eq!(a.state_bytes(), b.state_bytes());
        // head buffers released; what is left is the reused output buffer and O(k) state
        assert!(b.state_bytes() < 64 * 4096 * 8, "{}", b.state_bytes());
    }
}
