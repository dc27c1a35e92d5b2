//! Numbers as text, one formatter for every printed number: the CLI's
//! tables and running text, and the explorer's fields and Fit tab.

/// How many digits a number shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Digits {
    /// This many places after the point, in fixed point; exponent form with
    /// up to four mantissa places.
    Places(usize),
    /// This many significant digits; in fixed point from 1e-3 to 1e6.
    Significant(usize),
}

/// A table cell: `v` right-aligned in `width` characters.
///
/// Fixed point where that fits the width and, for [`Digits::Places`],
/// shows at least two significant digits (|v| ≥ 10^(1 − places), ≥ 1 for
/// no places) and stays below 1e6; otherwise exponent form, `1.2345e12`, with as many mantissa
/// digits as fit (down to `1e12`). So a column keeps its width whether a
/// value is ordinary or many orders of magnitude off, and never prints
/// dozens of digits. Zero is fixed point, and −0 prints as 0.
pub fn cell(v: f64, width: usize, digits: Digits) -> String {
    format!("{:>width$}", number(v, width, digits))
}

/// The text of [`cell`], unpadded.
pub fn number(v: f64, width: usize, digits: Digits) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let fixed = match digits {
        Digits::Places(places) => {
            let smallest = if places == 0 {
                1.0
            } else {
                10f64.powi(1 - places as i32)
            };
            (v == 0.0 || (smallest..1e6).contains(&v.abs())).then(|| format!("{v:.places$}"))
        }
        Digits::Significant(_) if v == 0.0 => Some("0".to_owned()),
        Digits::Significant(n) => {
            let magnitude = v.abs().log10().floor() as i32;
            (-3..6)
                .contains(&magnitude)
                .then(|| format!("{v:.*}", (n as i32 - 1 - magnitude).max(0) as usize))
        }
    };
    if let Some(text) = fixed.map(without_negative_zero)
        && text.len() <= width
    {
        return text;
    }
    let most = match digits {
        Digits::Places(_) => 4,
        Digits::Significant(n) => n.saturating_sub(1),
    };
    (0..=most)
        .rev()
        .map(|m| format!("{v:.m$e}"))
        .find(|text| text.len() <= width)
        .unwrap_or_else(|| format!("{v:.0e}"))
}

/// A value with `n` places for running text, as [`cell`] writes it
/// (exponent form below two significant digits and from 1e6).
pub fn places(v: f64, n: usize) -> String {
    number(v, usize::MAX, Digits::Places(n))
}

/// A value to `n` significant digits for running text, in fixed point
/// where that stays short (1e-3 to 1e6), else in exponent form.
pub fn sig(v: f64, n: usize) -> String {
    number(v, usize::MAX, Digits::Significant(n))
}

/// A value to six significant digits, in fixed point where that stays
/// short (1e-3 to 1e6), else in exponent form.
pub fn six_digits(v: f64) -> String {
    sig(v, 6)
}

/// A value to `n` significant digits as [`sig`] writes it, trailing zeros
/// dropped (`1000`, `0.062331`, `1.5e-8`): a value as typed.
pub fn trimmed(v: f64, n: usize) -> String {
    let text = sig(v, n);
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, ""));
    let mantissa = without_trailing_zeros(mantissa);
    if exponent.is_empty() {
        mantissa.to_owned()
    } else {
        format!("{mantissa}e{exponent}")
    }
}

/// Hours as "2 h 28 min" (rounded down to the minute: the time is a limit);
/// from 1000 h on as hours in exponent form where long.
pub fn hours_minutes(hours: f64) -> String {
    if !hours.is_finite() {
        return "never".to_owned();
    }
    if hours >= 1000.0 {
        return format!("{} h", number(hours.floor(), 8, Digits::Places(0)));
    }
    let minutes = (hours * 60.0 + 1e-9).floor() as u64;
    match (minutes / 60, minutes % 60) {
        (0, m) => format!("{m} min"),
        (h, 0) => format!("{h} h"),
        (h, m) => format!("{h} h {m:02} min"),
    }
}

/// Fixed-point text without the zeros after its last significant decimal
/// (`2.50` → `2.5`, `3.000` → `3`; `100` stays).
pub fn without_trailing_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// Fixed-point text of a value rounding to zero without its sign.
fn without_negative_zero(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_owned()
    } else {
        s
    }
}

/// Fixed-point text with `digits` places, a value rounding to zero as
/// plain zero: for quantities read to an absolute resolution (degrees,
/// percentages, milliseconds, counts, ratios near one).
pub fn fixed(x: f64, digits: usize) -> String {
    without_negative_zero(format!("{x:.digits$}"))
}

/// Exponent form with `places` mantissa places (`1.234560e-3`), zero of
/// either sign as `0.000000e0`: for columns whose values span decades.
pub fn sci(x: f64, places: usize) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:.places$e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_keep_their_width_from_tiny_to_huge() {
        assert_eq!(cell(1.5, 8, Digits::Places(4)), "  1.5000");
        assert_eq!(cell(0.0, 8, Digits::Places(4)), "  0.0000");
        assert_eq!(cell(-0.00001, 9, Digits::Places(2)), "-1.000e-5");
        assert_eq!(cell(-1e-7, 8, Digits::Places(4)), "-1.00e-7");
        assert_eq!(cell(1e12, 9, Digits::Places(2)), "1.0000e12");
        assert_eq!(cell(99999.99, 11, Digits::Places(2)), "   99999.99");
        // Below two significant digits, and from 1e6 on: exponent form.
        assert_eq!(cell(0.0005, 8, Digits::Places(4)), "5.000e-4");
        assert_eq!(cell(0.001, 8, Digits::Places(4)), "  0.0010");
        assert_eq!(cell(2.5e6, 11, Digits::Places(2)), "   2.5000e6");
        assert_eq!(cell(0.4, 7, Digits::Places(0)), "4.00e-1");
        assert_eq!(cell(324.0, 7, Digits::Places(0)), "    324");
        for width in [7, 8, 9, 11] {
            for v in [
                1e-300, 1e-20, 3.3e-5, 0.0123, 1.0, 123.456, 99999.99, 1e6, 7.3e12, 1e300,
            ] {
                for v in [v, -v] {
                    let text = cell(v, width, Digits::Places(4));
                    assert_eq!(text.len(), width, "{v} in {width}: {text:?}");
                    // Read back to within the digits shown (at worst one
                    // mantissa digit: 5 %).
                    let back: f64 = text.trim().parse().expect("a number");
                    assert!((back - v).abs() <= 0.05 * v.abs(), "{v}: {text:?}");
                }
            }
        }
    }

    #[test]
    fn significant_digits_are_the_old_six_digit_text() {
        assert_eq!(six_digits(107.552_01), "107.552");
        assert_eq!(six_digits(-46.600_33), "-46.6003");
        assert_eq!(six_digits(0.433_281), "0.433281");
        assert_eq!(six_digits(1.234_567_89e8), "1.23457e8");
        assert_eq!(six_digits(4.2e-5), "4.20000e-5");
        assert_eq!(six_digits(0.0), "0");
        assert_eq!(
            cell(-1.234_567_89e-10, 12, Digits::Significant(6)),
            "-1.23457e-10"
        );
        assert_eq!(
            cell(-1.234_567_89e-10, 10, Digits::Significant(6)),
            "-1.235e-10"
        );
    }

    #[test]
    fn short_numbers() {
        assert_eq!(trimmed(0.035 / 1e-3, 6), "35");
        assert_eq!(trimmed(195810.0, 6), "195810");
        assert_eq!(trimmed(0.21, 6), "0.21");
        assert_eq!(trimmed(2.5e-7, 6), "2.5e-7");
        assert_eq!(trimmed(1000.0, 6), "1000");
    }

    #[test]
    fn fixed_and_exponent_forms_print_no_negative_zero() {
        assert_eq!(fixed(-0.04, 1), "0.0");
        assert_eq!(fixed(-0.06, 1), "-0.1");
        assert_eq!(fixed(12.345, 2), "12.35");
        assert_eq!(fixed(-0.0, 0), "0");
        assert_eq!(sci(-0.0, 3), "0.000e0");
        assert_eq!(sci(1.234_567e-3, 6), "1.234567e-3");
        assert_eq!(sci(-5.0e12, 2), "-5.00e12");
    }

    #[test]
    fn durations_round_down_to_the_minute() {
        assert_eq!(hours_minutes(8.0 * (2.5f64 / 9.0).powi(2)), "37 min");
        assert_eq!(hours_minutes(8.0 * (5.0f64 / 9.0).powi(2)), "2 h 28 min");
        // 2 h 59.7 min is still 2 h 59 min, never "2 h 60 min".
        assert_eq!(hours_minutes(2.0 + 59.7 / 60.0), "2 h 59 min");
        assert_eq!(hours_minutes(2.0), "2 h");
        assert_eq!(hours_minutes(12_345.6), "12345 h");
        assert_eq!(hours_minutes(f64::INFINITY), "never");
    }
}
