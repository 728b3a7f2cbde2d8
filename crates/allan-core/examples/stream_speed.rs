use allan_core::grid::{Convention, TauGrid, cluster_sizes};
use allan_core::stream::StreamOadev;
use allan_core::{Options, Series, oadev};
use std::time::Instant;
fn main() {
    let n = 3_600_000usize;
    let k = 6;
    let mut s = 12345u64;
    let rows: Vec<f64> = (0..n * k)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let ms = cluster_sizes(
        &TauGrid::Log { n_taus: 100 },
        n,
        1000.0,
        Convention::Nist,
        4.0,
    )
    .unwrap();
    for _ in 0..2 {
        let t = Instant::now();
        let mut st = StreamOadev::new(k, ms.clone()).unwrap();
        for c in rows.chunks(3236 * k) {
            st.push(c).unwrap();
        }
        let r = st.finish(1000.0).unwrap();
        println!("stream {:?} {}", t.elapsed(), r.m.len());
        let t = Instant::now();
        let cols: Vec<Series<f64>> = (0..k)
            .map(|j| Series::c_order_column(&rows, n, k, j).unwrap())
            .collect();
        let r = oadev(&cols, 1000.0, &Options::default()).unwrap();
        println!("batch {:?} {}", t.elapsed(), r.m.len());
    }
}
