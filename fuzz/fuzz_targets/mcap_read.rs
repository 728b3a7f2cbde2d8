//! Fuzz the MCAP path (catalog, summary or linear scan, chunk decompression, record parsing,
//! CDR decoding): any file gives Ok or a clean error, never a panic or an abort.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("allanrs-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let p = dir.join("in.mcap");
    if std::fs::write(&p, data).is_ok() {
        let _ = allan_core::io::mcap::fuzz_read(&p.to_string_lossy());
    }
});
