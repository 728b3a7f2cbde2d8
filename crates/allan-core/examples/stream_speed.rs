use allan_core::grid::{Convention, TauGrid, cluster_sizes};
use allan_core::stream::StreamOadev;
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
    let small: Vec<usize> = ms.iter().copied().filter(|&m| m < 16384).collect();
    let large: Vec<usize> = ms.iter().copied().filter(|&m| m >= 16384).collect();
    for (name, g) in [("all", ms.clone()), ("small", small), ("large", large)] {
        let t = Instant::now();
        let mut st = StreamOadev::new(k, g.clone()).unwrap();
        for c in rows.chunks(3236 * k) {
            st.push(c).unwrap();
        }
        let r = st.finish(1000.0).unwrap();
        let el = t.elapsed().as_secs_f64();
        println!(
            "{name}: {} m, {:.2} s, {:.2} ns/element",
            r.m.len(),
            el,
            el * 1e9 / (n * k * g.len()) as f64
        );
    }
}
