//! Fuzz the ROS 2 Imu CDR decoder: any bytes give Ok or a clean error; what decodes re-encodes
//! to a payload that decodes to the same values.
#![no_main]
use allan_core::io::cdr::{decode_imu, encode_imu};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = decode_imu(data) {
        let le = data[1] == 1;
        let again = decode_imu(&encode_imu(&m, "f", le)).expect("re-encoded message decodes");
        assert_eq!(again.stamp_ns, m.stamp_ns);
        for i in 0..3 {
            assert_eq!(again.gyro[i].to_bits(), m.gyro[i].to_bits());
            assert_eq!(again.accel[i].to_bits(), m.accel[i].to_bits());
        }
    }
});
