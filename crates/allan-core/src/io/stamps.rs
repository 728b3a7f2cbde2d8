//! Constant-memory statistics of sample times.
//!
//! $$\bar f_s = \frac{n - 1}{t_{n} - t_1},\qquad \Delta t_i = t_{i+1} - t_i$$
//!
//! Counts backward steps (`Δt < 0`), duplicates (`Δt = 0`) and gaps (`Δt > 1.5·median`, the
//! median taken over the first [`MEDIAN_WINDOW`] intervals), and keeps min/max `Δt`. This is the
//! quick report of `allanrs-cli info`; the full timing check and repair is a separate stage.

/// Intervals used for the median.
pub const MEDIAN_WINDOW: usize = 65_536;

/// Running statistics of a stream of times in ns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StampStats {
    /// Samples seen.
    pub n: u64,
    /// First time, ns.
    pub first_ns: i64,
    /// Last time, ns.
    pub last_ns: i64,
    /// Smallest interval, ns.
    pub min_dt_ns: i64,
    /// Largest interval, ns.
    pub max_dt_ns: i64,
    /// Intervals < 0 (time went backwards).
    pub n_backwards: u64,
    /// Intervals == 0 (duplicate stamps).
    pub n_duplicates: u64,
    /// Intervals > 1.5 × median.
    pub n_gaps: u64,
    /// Median interval over the first [`MEDIAN_WINDOW`] intervals, ns (0 until known).
    pub median_dt_ns: i64,
    window: Vec<i64>,
}

impl StampStats {
    /// Add times in arrival order.
    pub fn extend(&mut self, t: &[i64]) {
        for &v in t {
            if self.n == 0 {
                self.first_ns = v;
                self.min_dt_ns = i64::MAX;
                self.max_dt_ns = i64::MIN;
            } else {
                let dt = v.saturating_sub(self.last_ns);
                self.min_dt_ns = self.min_dt_ns.min(dt);
                self.max_dt_ns = self.max_dt_ns.max(dt);
                self.n_backwards += u64::from(dt < 0);
                self.n_duplicates += u64::from(dt == 0);
                if self.median_dt_ns > 0 {
                    self.n_gaps += u64::from(dt > self.median_dt_ns + self.median_dt_ns / 2);
                } else {
                    self.window.push(dt);
                    if self.window.len() == MEDIAN_WINDOW {
                        self.settle();
                    }
                }
            }
            self.last_ns = v;
            self.n += 1;
        }
    }

    fn settle(&mut self) {
        let mut w = std::mem::take(&mut self.window);
        if w.is_empty() {
            return;
        }
        w.sort_unstable();
        let med = w[w.len() / 2];
        if med > 0 {
            self.median_dt_ns = med;
            self.n_gaps += w.iter().filter(|&&d| d > med + med / 2).count() as u64;
        }
    }

    /// Finalise the median when fewer than [`MEDIAN_WINDOW`] intervals were seen.
    pub fn close(&mut self) {
        if self.median_dt_ns == 0 {
            self.settle();
        }
    }

    /// Mean rate `(n − 1)/(t_n − t_1)` in Hz, when the times advance.
    pub fn mean_rate_hz(&self) -> Option<f64> {
        let span = self.last_ns.checked_sub(self.first_ns)?;
        (self.n >= 2 && span > 0).then(|| (self.n - 1) as f64 * 1e9 / span as f64)
    }

    /// Duration `t_n − t_1`, s.
    pub fn duration_s(&self) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.last_ns as f64 - self.first_ns as f64) * 1e-9
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_defects() {
        let mut s = StampStats::default();
        let mut t: Vec<i64> = (0..100).map(|i| i * 1_000_000).collect();
        t[50] = t[49]; // duplicate, then a 2 ms step
        t.push(98_000_000); // backwards
        t.push(200_000_000); // gap
        s.extend(&t[..60]);
        s.extend(&t[60..]);
        s.close();
        assert_eq!(s.n, 102);
        assert_eq!(s.median_dt_ns, 1_000_000);
        assert_eq!((s.n_duplicates, s.n_backwards), (1, 1));
        assert_eq!(s.n_gaps, 2);
        assert_eq!(s.max_dt_ns, 102_000_000);
        assert!((s.mean_rate_hz().unwrap() - 101.0 / 0.2).abs() < 1e-9);
    }
}
