use allan_core::io::mcap::{self, Control, TimeSource};
use std::time::Instant;
fn main() {
    let p = std::env::args().nth(1).unwrap();
    let c = mcap::catalog(&p).unwrap();
    let (topic, ids) = mcap::select_imu(&c, None).unwrap();
    for _ in 0..2 {
        let t = Instant::now();
        let ctl = Control::default();
        let mut n = 0usize;
        mcap::stream_imu(&c, &ids, &topic, TimeSource::Header, &ctl, &mut |b| {
            n += b.len();
            Ok(())
        })
        .unwrap();
        println!("decode {:?} {n}", t.elapsed());
    }
}
