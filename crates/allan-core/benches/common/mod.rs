//! What every bench shares: the Criterion settings (ten samples, a short warm-up) and the run
//! of a bench's groups followed by the summary.

use std::time::Duration;

use criterion::Criterion;

/// Ten samples after a 300 ms warm-up, `measurement` each, then the command-line options.
pub fn criterion(measurement: Duration) -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(measurement)
        .configure_from_args()
}

/// Run `groups` with [`criterion`]`(measurement)`, then print the summary.
#[allow(dead_code)] // the adev bench prints a ratio after the summary
pub fn run(measurement: Duration, groups: &[fn(&mut Criterion)]) {
    let mut c = criterion(measurement);
    for g in groups {
        g(&mut c);
    }
    c.final_summary();
}
