//! [`StreamCheck`]: the timing check over a stream of stamps in constant memory.
//!
//! The median interval $\tilde\Delta$ (gap threshold $g\tilde\Delta$, gap-corrected index
//! $k_i$ of the clock line), the grid of the long intervals (`dt_grid_s`) and the quantiles come
//! from a head of the record; every interval
//! $\Delta_i = t_{i+1} - t_i$ of the whole stream then goes through the pass of
//! [`check()`].

use super::accumulators::{Pass, Scales};
use super::{CheckOptions, Stamp, TimingReport};

#[cfg(doc)]
use super::check;

/// [`check()`] in one pass over a stream of stamps, in constant memory: the median interval (gap
/// threshold, gap-corrected index of the fit) and the quantiles come from a head of the record
/// (its own [`check()`]); every interval of the whole stream then goes through the same pass as
/// in [`check()`]. When the head is the whole record the report equals [`check()`]'s.
pub struct StreamCheck<S: Stamp> {
    pass: Pass,
    opts: CheckOptions,
    quantiles: Vec<f64>,
    exact: bool,
    first: Option<S>,
    last: Option<S>,
    n: usize,
}

impl<S: Stamp> StreamCheck<S> {
    /// A pass using the median and quantiles of `head` (the check of the first stamps).
    pub fn from_head(head: &TimingReport, opts: &CheckOptions) -> Self {
        Self {
            pass: Pass::new(
                Scales {
                    median: head.median_dt_s,
                    grid: head.dt_grid_s,
                    period: head.duration_s / head.n_samples.saturating_sub(1) as f64,
                },
                opts,
            ),
            opts: *opts,
            quantiles: head.dt_quantiles_s.clone(),
            exact: head.quantiles_exact,
            first: None,
            last: None,
            n: 0,
        }
    }

    /// Add stamps in arrival order.
    pub fn extend(&mut self, t: &[S]) {
        let scale = self.opts.unit.scale();
        for &v in t {
            if self.first.is_none() {
                // the first stamp is point (0, 0) of both line fits
                self.pass.fit.add(0.0, 0.0);
                self.pass.plain.add(0.0, 0.0);
            }
            let first = *self.first.get_or_insert(v);
            if let Some(prev) = self.last {
                self.pass
                    .add(v.seconds_since(prev, scale), v.seconds_since(first, scale));
            }
            self.last = Some(v);
            self.n += 1;
        }
    }

    /// The report over every stamp added. `head_is_all`: the head held every stamp (then the
    /// quantiles are exact if the head's were).
    pub fn finish(self, head_is_all: bool) -> TimingReport {
        let duration = match (self.first, self.last) {
            (Some(a), Some(b)) => b.seconds_since(a, self.opts.unit.scale()),
            _ => 0.0,
        };
        let exact = head_is_all && self.exact;
        let mut pass = self.pass;
        pass.close_run(); // the last run of regular intervals ends with the stream
        pass.finish(self.n, duration, self.quantiles, exact, &self.opts)
    }
}
