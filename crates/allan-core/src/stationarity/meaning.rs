//! Plain words for the effects a stationarity analysis finds: what each is physically and what
//! to do about it (beside the IEEE 952 candidates' meanings of [`crate::model::meaning`]; the
//! steps are ranked with those candidates through their Allan variance,
//! [`crate::model::effects`], docs/theory.md §15.7).

use crate::error::{AllanError, Result};

/// The effects, by the name the front ends use.
pub const EFFECTS: [&str; 3] = ["noise-level step", "bias step", "segment mismatch"];

/// `(meaning, fix)` of the effect `name` at time `t_s` (s from the first sample); a record that
/// already has a temperature channel (`has_temperature`) is not told to record one.
///
/// # Errors
/// `InvalidParameter` for an unknown name.
pub fn effect_meaning(name: &str, t_s: f64, has_temperature: bool) -> Result<(String, String)> {
    let t = crate::model::meaning::format_g(t_s, 4);
    let (m, f) = match name {
        "noise-level step" => (
            "the white (sample-to-sample) noise changes level at one instant: a change of the \
             sensor's supply voltage or of its internal filter/range setting, a loose connector, \
             or a vibration source switching on or off nearby"
                .to_string(),
            format!(
                "check power and mounting at t = {t} s; analyse the parts before and after \
                 separately (one noise model does not describe both)"
            ),
        ),
        "bias step" => (
            "the bias (mean rate) jumps at one instant: a mechanical shock or a shift of the \
             mounting, a power glitch resetting the sensor's internal state, or a temperature \
             jump; two opposite steps close together are a transient bump"
                .to_string(),
            format!(
                "check power and mounting at t = {t} s; a step inflates the long-τ ADEV and is \
                 read as rate random walk: analyse the parts between the steps"
            ),
        ),
        "segment mismatch" => (
            "the Allan deviation differs between parts of the record beyond their confidence \
             intervals: usually a warm-up drift at the start (bias settling as the sensor heats) \
             or a slow temperature change"
                .to_string(),
            format!(
                "let the sensor warm up before recording, or trim the start{}",
                if has_temperature {
                    ""
                } else {
                    "; record temperature"
                }
            ),
        ),
        other => {
            return Err(AllanError::InvalidParameter {
                name: "effect",
                message: format!("must be one of {EFFECTS:?}, got {other:?}"),
            });
        }
    };
    Ok((m, f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_effect_has_words_and_the_time() {
        for e in EFFECTS {
            let (m, f) = effect_meaning(e, 5012.3, false).unwrap();
            assert!(!m.is_empty());
            if e != "segment mismatch" {
                assert!(f.contains("t = 5012 s"), "{f}");
            }
        }
        assert!(effect_meaning("drift", 0.0, false).is_err());
        let (_, with) = effect_meaning("segment mismatch", 0.0, true).unwrap();
        let (_, without) = effect_meaning("segment mismatch", 0.0, false).unwrap();
        assert!(without.ends_with("; record temperature") && !with.contains("temperature"));
    }
}
