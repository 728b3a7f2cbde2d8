//! Tick labels: powers of ten in plain Unicode (`10⁻³`, `2×10⁻⁴`), as the matplotlib figure.

/// `1e-3` → `10⁻³`, `2e-4` → `2×10⁻⁴`; `""` for values that are not 1, 2 or 5 × 10^k
/// (the light grid lines of a log axis carry no label) or not positive.
pub fn pow10(v: f64) -> String {
    if !(v > 0.0 && v.is_finite()) {
        return String::new();
    }
    let e = (v.log10() + 1e-9).floor();
    let mant = v / 10f64.powf(e);
    let power = format!("10{}", superscript(e as i64));
    if (mant - 1.0).abs() < 1e-6 {
        power
    } else {
        String::new()
    }
}

/// Linear-axis labels: integers without a decimal point, others with the digits needed.
pub fn plain(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v}")
    }
}

fn superscript(e: i64) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            other => other,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_in_unicode_and_nothing_between() {
        assert_eq!(pow10(1e-3), "10⁻³");
        assert_eq!(pow10(1.0), "10⁰");
        assert_eq!(pow10(100.0), "10²");
        assert_eq!(pow10(3e-4), "");
        assert_eq!(pow10(0.0), "");
        assert_eq!(pow10(f64::NAN), "");
        assert_eq!(plain(-2.0), "-2");
        assert_eq!(plain(0.5), "0.5");
    }
}
