//! ROS 2 `sensor_msgs/msg/Imu` and `sensor_msgs/msg/Temperature` in plain CDR (XCDR1), little
//! or big endian.
//!
//! $$\text{payload} = \underbrace{\texttt{00 0e oo oo}}_{\text{encapsulation}}\;\|\;
//!   \text{sec}_{i32}\;\text{nsec}_{u32}\;L_{u32}\;\text{frame\_id}[L]\;\text{pad}_{A}\;
//!   \text{f64}[37],\qquad A = \lceil (12 + L)/8 \rceil \cdot 8$$
//!
//! Offsets are relative to the byte after the 4-byte encapsulation header; `float64` is aligned
//! to 8 there. Angular velocity is at `A + 104`, linear acceleration at `A + 200`, the body ends
//! at `A + 296` (docs/theory.md §12.2, verified against mcap-ros2-support and rosbags).
//! `e = 1` is CDR_LE, `e = 0` CDR_BE; the option bytes are ignored. XCDR2 (which aligns
//! `float64` to 4), parameter-list and every other encapsulation are rejected, as are truncated
//! payloads, a `frame_id` that is not NUL-terminated, `nanosec ≥ 10⁹`, and more than 7 bytes
//! after the message (a different message type under the Imu name), so nothing is misread.

use crate::error::{AllanError, Result};

/// Schema names accepted as `sensor_msgs/msg/Imu`.
pub const IMU_SCHEMA_NAMES: [&str; 2] = ["sensor_msgs/msg/Imu", "sensor_msgs/Imu"];

/// Body bytes from the first `float64` to the end of the message (37 doubles).
const BODY_DOUBLES: usize = 37;

/// One decoded IMU message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuMessage {
    /// `header.stamp` in nanoseconds (`sec·10⁹ + nanosec`; `sec` is signed).
    pub stamp_ns: i64,
    /// Angular velocity x, y, z, rad/s.
    pub gyro: [f64; 3],
    /// Linear acceleration x, y, z, m/s².
    pub accel: [f64; 3],
}

fn err(message: String) -> AllanError {
    AllanError::Cdr { message }
}

/// Byte order of a CDR payload from its encapsulation header.
///
/// # Errors
/// `Cdr` for a header shorter than 4 bytes or any encapsulation other than CDR_LE / CDR_BE.
pub fn byte_order(buf: &[u8]) -> Result<bool> {
    match buf.get(..4) {
        Some([0, 1, _, _]) => Ok(true),
        Some([0, 0, _, _]) => Ok(false),
        Some(h) => Err(err(format!(
            "unsupported encapsulation {h:02x?}: only plain CDR (00 01 = little endian, 00 00 = big endian) \
             is decoded; XCDR2 and parameter-list encodings align float64 differently"
        ))),
        None => Err(err(format!(
            "payload of {} byte(s) is shorter than the 4-byte encapsulation header",
            buf.len()
        ))),
    }
}

/// The `std_msgs/Header` at the start of a CDR payload: `(little endian, stamp ns, offset of
/// the first float64 after it in the body)`; `what` names the message in errors.
fn header(buf: &[u8], what: &str) -> Result<(bool, i64, usize)> {
    let le = byte_order(buf)?;
    let body = &buf[4..];
    let u32_at = |o: usize| -> Result<u32> {
        let s: [u8; 4] = body
            .get(o..o + 4)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| {
                err(format!(
                    "truncated: {} byte(s), the {what} header needs at least 16",
                    buf.len()
                ))
            })?;
        Ok(if le {
            u32::from_le_bytes(s)
        } else {
            u32::from_be_bytes(s)
        })
    };
    let sec = u32_at(0)? as i32;
    let nsec = u32_at(4)?;
    let len = u32_at(8)? as usize;
    if nsec >= 1_000_000_000 {
        return Err(err(format!(
            "header.stamp.nanosec = {nsec} is not below 1e9 (not an {what} message?)"
        )));
    }
    let str_end = 12usize
        .checked_add(len)
        .filter(|&e| e <= body.len())
        .ok_or_else(|| {
            err(format!(
                "truncated: frame_id length {len} runs past the end of a {}-byte payload",
                buf.len()
            ))
        })?;
    if len > 0 && body[str_end - 1] != 0 {
        return Err(err(format!(
            "frame_id of length {len} is not NUL-terminated (not plain CDR?)"
        )));
    }
    let stamp = i64::from(sec) * 1_000_000_000 + i64::from(nsec);
    Ok((le, stamp, (str_end + 7) & !7))
}

/// The `n` float64 from offset `a` of the body, after checking the payload ends there (at
/// most 7 padding bytes after); `what` names the message in errors.
fn doubles<const N: usize>(buf: &[u8], le: bool, a: usize, what: &str) -> Result<[f64; N]> {
    let body = &buf[4..];
    let end = a + 8 * N;
    if body.len() < end {
        return Err(err(format!(
            "truncated: this {what} needs {} bytes, got {}",
            end + 4,
            buf.len()
        )));
    }
    if body.len() - end > 7 {
        return Err(err(format!(
            "{} bytes after the end of the {what} message ({} expected): not a {what} layout",
            body.len() - end,
            end + 4
        )));
    }
    Ok(std::array::from_fn(|i| {
        let mut s = [0u8; 8];
        s.copy_from_slice(&body[a + 8 * i..a + 8 * i + 8]);
        if le {
            f64::from_le_bytes(s)
        } else {
            f64::from_be_bytes(s)
        }
    }))
}

/// Decode a `sensor_msgs/msg/Imu` CDR payload (encapsulation header included).
///
/// # Errors
/// `Cdr` naming what is wrong (encapsulation, truncation with needed/received sizes,
/// unterminated `frame_id`, out-of-range `nanosec`, trailing bytes).
pub fn decode_imu(buf: &[u8]) -> Result<ImuMessage> {
    let (le, stamp_ns, a) = header(buf, "Imu")?;
    let d: [f64; BODY_DOUBLES] = doubles(buf, le, a, "sensor_msgs/msg/Imu")?;
    Ok(ImuMessage {
        stamp_ns,
        gyro: [d[13], d[14], d[15]],
        accel: [d[25], d[26], d[27]],
    })
}

/// Schema names accepted as `sensor_msgs/msg/Temperature`.
pub const TEMPERATURE_SCHEMA_NAMES: [&str; 2] =
    ["sensor_msgs/msg/Temperature", "sensor_msgs/Temperature"];

/// One decoded `sensor_msgs/msg/Temperature`: header, `float64 temperature` (°C),
/// `float64 variance` (docs/theory.md §12.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TemperatureMessage {
    /// `header.stamp` in nanoseconds.
    pub stamp_ns: i64,
    /// Temperature, °C.
    pub temperature: f64,
    /// Its variance, °C² (0: unknown).
    pub variance: f64,
}

/// Decode a `sensor_msgs/msg/Temperature` CDR payload (encapsulation header included): the
/// header as in [`decode_imu`], then two float64 aligned to 8.
///
/// # Errors
/// `Cdr` as [`decode_imu`].
pub fn decode_temperature(buf: &[u8]) -> Result<TemperatureMessage> {
    let (le, stamp_ns, a) = header(buf, "Temperature")?;
    let [temperature, variance] = doubles(buf, le, a, "sensor_msgs/msg/Temperature")?;
    Ok(TemperatureMessage {
        stamp_ns,
        temperature,
        variance,
    })
}

/// Encode a Temperature message as plain CDR: the inverse of [`decode_temperature`].
pub fn encode_temperature(m: &TemperatureMessage, frame_id: &str, little_endian: bool) -> Vec<u8> {
    let mut b = encode_header(m.stamp_ns, frame_id, little_endian);
    for v in [m.temperature, m.variance] {
        b.extend(if little_endian {
            v.to_le_bytes()
        } else {
            v.to_be_bytes()
        });
    }
    b
}

/// Encapsulation, `std_msgs/Header` and the padding to the first float64.
fn encode_header(stamp_ns: i64, frame_id: &str, little_endian: bool) -> Vec<u8> {
    let mut b: Vec<u8> = vec![0, u8::from(little_endian), 0, 0];
    let put32 = |b: &mut Vec<u8>, v: u32| {
        b.extend(if little_endian {
            v.to_le_bytes()
        } else {
            v.to_be_bytes()
        })
    };
    let sec = stamp_ns.div_euclid(1_000_000_000);
    let nsec = stamp_ns.rem_euclid(1_000_000_000);
    put32(&mut b, sec as i32 as u32);
    put32(&mut b, nsec as u32);
    put32(&mut b, frame_id.len() as u32 + 1);
    b.extend(frame_id.as_bytes());
    b.push(0);
    while (b.len() - 4) % 8 != 0 {
        b.push(0);
    }
    b
}

/// Encode an Imu message as plain CDR (orientation w = 1, covariances 0): the inverse of
/// [`decode_imu`], for fixtures and round-trip tests.
pub fn encode_imu(m: &ImuMessage, frame_id: &str, little_endian: bool) -> Vec<u8> {
    let mut b = encode_header(m.stamp_ns, frame_id, little_endian);
    let mut d = [0.0f64; BODY_DOUBLES];
    d[3] = 1.0;
    d[13..16].copy_from_slice(&m.gyro);
    d[25..28].copy_from_slice(&m.accel);
    for v in d {
        b.extend(if little_endian {
            v.to_le_bytes()
        } else {
            v.to_be_bytes()
        });
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Independent fixture: the 324-byte message mcap-ros2-support writes for frame_id
    /// "imu_link" (docs/theory.md §12.2), built byte by byte here.
    fn handmade_le() -> Vec<u8> {
        let mut b = vec![0u8, 1, 0, 0];
        b.extend(7i32.to_le_bytes());
        b.extend(500u32.to_le_bytes());
        b.extend(9u32.to_le_bytes());
        b.extend(b"imu_link\0");
        b.extend([0u8; 3]); // 12 + 9 = 21 -> align to 24
        for i in 0..37 {
            b.extend((i as f64 * 0.5).to_le_bytes());
        }
        b
    }

    #[test]
    fn handmade_little_endian() {
        let b = handmade_le();
        assert_eq!(b.len(), 324);
        let m = decode_imu(&b).unwrap();
        assert_eq!(m.stamp_ns, 7_000_000_500);
        assert_eq!(m.gyro, [6.5, 7.0, 7.5]);
        assert_eq!(m.accel, [12.5, 13.0, 13.5]);
    }

    #[test]
    fn big_endian_and_negative_sec() {
        let m = ImuMessage {
            stamp_ns: -1_500_000_000,
            gyro: [1.0, -2.0, 3.5],
            accel: [0.1, 0.2, 9.81],
        };
        let b = encode_imu(&m, "", false);
        assert_eq!(&b[..2], &[0, 0]);
        assert_eq!(b.len(), 316);
        assert_eq!(decode_imu(&b).unwrap(), m);
    }

    #[test]
    fn rejects_bad_inputs() {
        let good = handmade_le();
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (vec![], "shorter than the 4-byte"),
            (vec![0, 7, 0, 0], "unsupported encapsulation"),
            (
                [&[0u8, 0x0b, 0, 0][..], &good[4..]].concat(),
                "unsupported encapsulation",
            ),
            (good[..10].to_vec(), "truncated"),
            (good[..300].to_vec(), "truncated"),
            ([&good[..], &[0u8; 8][..]].concat(), "bytes after the end"),
        ];
        for (b, want) in cases {
            let e = decode_imu(&b).unwrap_err().to_string();
            assert!(e.contains(want), "{e:?} should contain {want:?}");
        }
        let mut huge = good.clone();
        huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(
            decode_imu(&huge)
                .unwrap_err()
                .to_string()
                .contains("runs past")
        );
        let mut nonul = good.clone();
        nonul[24] = b'x';
        assert!(decode_imu(&nonul).unwrap_err().to_string().contains("NUL"));
        let mut ns = good;
        ns[8..12].copy_from_slice(&1_000_000_000u32.to_le_bytes());
        assert!(decode_imu(&ns).unwrap_err().to_string().contains("nanosec"));
    }

    /// Independent fixture: `sensor_msgs/msg/Temperature` with frame_id "imu" at 42.5 °C,
    /// variance 0.01, built byte by byte (docs/theory.md §12.3).
    #[test]
    fn handmade_temperature_both_byte_orders() {
        let mut b = vec![0u8, 1, 0, 0];
        b.extend(12i32.to_le_bytes());
        b.extend(250_000_000u32.to_le_bytes());
        b.extend(4u32.to_le_bytes());
        b.extend(b"imu\0");
        // 12 + 4 = 16: already aligned to 8
        b.extend(42.5f64.to_le_bytes());
        b.extend(0.01f64.to_le_bytes());
        assert_eq!(b.len(), 36);
        let m = decode_temperature(&b).unwrap();
        assert_eq!(
            m,
            TemperatureMessage {
                stamp_ns: 12_250_000_000,
                temperature: 42.5,
                variance: 0.01
            }
        );
        assert_eq!(encode_temperature(&m, "imu", true), b);
        let be = encode_temperature(&m, "imu_link", false);
        assert_eq!(decode_temperature(&be).unwrap(), m);
        // an Imu payload is no Temperature (trailing bytes), a short one is truncated
        let imu = handmade_le();
        let e = decode_temperature(&imu).unwrap_err().to_string();
        assert!(e.contains("bytes after the end"), "{e}");
        let e = decode_temperature(&b[..30]).unwrap_err().to_string();
        assert!(e.contains("truncated"), "{e}");
        let e = decode_imu(&b).unwrap_err().to_string();
        assert!(e.contains("truncated"), "{e}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn round_trip(sec in -1_000_000i64..2_000_000_000i64, ns in 0i64..1_000_000_000, v in prop::array::uniform6(any::<f64>()),
                      frame in "[a-z_/]{0,20}", le in any::<bool>()) {
            let m = ImuMessage { stamp_ns: sec * 1_000_000_000 + ns, gyro: [v[0], v[1], v[2]], accel: [v[3], v[4], v[5]] };
            let d = decode_imu(&encode_imu(&m, &frame, le)).unwrap();
            prop_assert_eq!(d.stamp_ns, m.stamp_ns);
            for i in 0..3 {
                prop_assert_eq!(d.gyro[i].to_bits(), m.gyro[i].to_bits());
                prop_assert_eq!(d.accel[i].to_bits(), m.accel[i].to_bits());
            }
        }

        /// Fuzz-style: arbitrary bytes never panic.
        #[test]
        fn arbitrary_bytes_never_panic(b in prop::collection::vec(any::<u8>(), 0..400)) {
            let _ = decode_imu(&b);
        }
    }
}
