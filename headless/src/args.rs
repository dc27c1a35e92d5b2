//! The command line's typed values: clap value parsers for what was once
//! split by hand (`--set KEY=VALUE`, `KEY=LO..HI`), the axes as value
//! enums, the numeric options' ranges, and the one-line message a value
//! the parsers refuse is reported as.

use clap::ValueEnum;
use clap::error::{ContextKind, ContextValue, ErrorKind};
use handarm::hav::iso10068::Axis;

/// One `--set KEY=VALUE`: the key as typed, its value, and the value's
/// text (the origin phrase repeats it as typed).
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The key, trimmed (`tie.k`, or a seed-arm alias `k1`).
    pub key: String,
    /// The value, in the key's SI unit.
    pub value: f64,
    /// The value as typed, trimmed.
    pub text: String,
}

/// Parses `KEY=VALUE` (the key is checked against the model later, where
/// the model is known).
pub fn setting(text: &str) -> Result<Setting, String> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| "write KEY=VALUE".to_owned())?;
    let value = value.trim();
    Ok(Setting {
        key: key.trim().to_owned(),
        value: value
            .parse()
            .map_err(|_| format!("`{value}` is not a number"))?,
        text: value.to_owned(),
    })
}

/// One `KEY=LO..HI` (`--bounds`, `--sweep`): the key as typed and the two
/// ends, finite numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyRange {
    /// The whole text as typed, trimmed, for messages.
    pub text: String,
    /// The key, trimmed.
    pub key: String,
    /// The first end.
    pub from: f64,
    /// The second end.
    pub to: f64,
}

/// Parses `KEY=A..B`; the message where it is not names the `form` and
/// an `example`.
fn key_range(text: &str, form: &str, example: &str) -> Result<KeyRange, String> {
    let bad = || format!("must be {form}, e.g. {example}");
    let (key, range) = text.split_once('=').ok_or_else(bad)?;
    let (a, b) = range.split_once("..").ok_or_else(bad)?;
    let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match (num(a), num(b)) {
        (Some(from), Some(to)) => Ok(KeyRange {
            text: text.trim().to_owned(),
            key: key.trim().to_owned(),
            from,
            to,
        }),
        _ => Err(bad()),
    }
}

/// `fit --bounds KEY=LO..HI`.
pub fn bounds(text: &str) -> Result<KeyRange, String> {
    key_range(text, "KEY=LO..HI", "k1=1e4..1e6")
}

/// `figures --sweep KEY=FROM..TO`: two different ends.
pub fn sweep_range(text: &str) -> Result<KeyRange, String> {
    let range = key_range(text, "KEY=FROM..TO", "theta_eq=0.3..2.8")?;
    if range.from == range.to {
        return Err("the two ends must differ".to_owned());
    }
    Ok(range)
}

/// An ISO 5349-1 hand axis (`iso10068 --axis`, `fit --iso`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AxisArg {
    /// Along the forearm: the seed arm's x in the standard posture.
    Zh,
    /// Across the palm.
    Xh,
    /// Along the handle.
    Yh,
}

impl From<AxisArg> for Axis {
    fn from(a: AxisArg) -> Axis {
        match a {
            AxisArg::Zh => Axis::Zh,
            AxisArg::Xh => Axis::Xh,
            AxisArg::Yh => Axis::Yh,
        }
    }
}

/// `figures --iso-axis`: an axis, or no band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IsoAxisArg {
    /// Along the forearm.
    Zh,
    /// Across the palm.
    Xh,
    /// Along the handle.
    Yh,
    /// No ISO band behind the impedance.
    None,
}

impl IsoAxisArg {
    /// The axis, or `None` for no band.
    pub fn axis(self) -> Option<Axis> {
        match self {
            IsoAxisArg::Zh => Some(Axis::Zh),
            IsoAxisArg::Xh => Some(Axis::Xh),
            IsoAxisArg::Yh => Some(Axis::Yh),
            IsoAxisArg::None => None,
        }
    }
}

/// A finite number that `ok` admits, else `rule`.
fn number(text: &str, ok: impl Fn(f64) -> bool, rule: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && ok(*v))
        .ok_or_else(|| rule.to_owned())
}

/// A whole number from `lo` to `hi`.
fn count(text: &str, lo: usize, hi: usize) -> Result<usize, String> {
    text.trim()
        .parse::<usize>()
        .ok()
        .filter(|n| (lo..=hi).contains(n))
        .ok_or_else(|| format!("must be from {lo} to {hi}"))
}

/// A finite number > 0 (`--amplitude-m`, `--slow-motion`).
pub fn positive(text: &str) -> Result<f64, String> {
    number(text, |v| v > 0.0, "must be a finite number > 0")
}

/// `render --fps`: > 0 and at most 100.
pub fn fps(text: &str) -> Result<f64, String> {
    number(
        text,
        |v| v > 0.0 && v <= 100.0,
        "must be a number > 0 and at most 100",
    )
}

/// `render --amplitude`: > 0 and at most 0.2 m on the drawing's scale.
pub fn drawn_amplitude(text: &str) -> Result<f64, String> {
    number(
        text,
        |v| v > 0.0 && v <= 0.2,
        "must be a number > 0 and at most 0.2 (m, on the drawing's scale)",
    )
}

/// `render --frames`, `fit --max-iterations`: 1 to 100000.
pub fn up_to_1e5(text: &str) -> Result<usize, String> {
    count(text, 1, 100_000)
}

/// `fit --starts`: 1 to 1000.
pub fn starts(text: &str) -> Result<usize, String> {
    count(text, 1, 1000)
}

/// The flag a clap error is about, without its value name
/// (`--set` of `--set <KEY=VALUE>`), and the value refused.
fn flag_and_value(e: &clap::Error) -> Option<(String, String)> {
    let arg = match e.get(ContextKind::InvalidArg)? {
        ContextValue::String(s) => s.split(' ').next().unwrap_or(s).to_owned(),
        _ => return None,
    };
    let value = match e.get(ContextKind::InvalidValue)? {
        ContextValue::String(s) => s.clone(),
        _ => return None,
    };
    Some((arg, value))
}

/// A value the parsers refuse, as the one line every other input error
/// is (`--set tie.k: write KEY=VALUE`, `--formats jpg: not one of png,
/// svg, pdf`); `None` for clap's other errors (usage, help, version),
/// which clap reports itself.
pub fn one_line(e: &clap::Error) -> Option<String> {
    let (flag, value) = flag_and_value(e)?;
    match e.kind() {
        ErrorKind::ValueValidation => {
            let why = std::error::Error::source(e)?;
            Some(format!("{flag} {value}: {why}"))
        }
        ErrorKind::InvalidValue => {
            let valid = match e.get(ContextKind::ValidValue) {
                Some(ContextValue::Strings(v)) => v.join(", "),
                _ => return None,
            };
            Some(if value.is_empty() {
                format!("{flag}: an empty entry; give one of {valid}")
            } else {
                format!("{flag} {value}: not one of {valid}")
            })
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_setting_is_a_key_and_a_number() {
        let s = setting(" tie.k = 2e3 ").expect("valid");
        assert_eq!(
            s,
            Setting {
                key: "tie.k".into(),
                value: 2000.0,
                text: "2e3".into()
            }
        );
        assert_eq!(setting("tie.k").expect_err("no ="), "write KEY=VALUE");
        assert_eq!(
            setting("tie.k=soft").expect_err("not a number"),
            "`soft` is not a number"
        );
    }

    #[test]
    fn ranges_parse_and_bad_ones_say_the_form() {
        let r = bounds("k1=1e4..1e6").expect("valid");
        assert_eq!((r.key.as_str(), r.from, r.to), ("k1", 1e4, 1e6));
        for bad in ["k1", "k1=1", "k1=a..2", "k1=1..inf"] {
            assert!(bounds(bad).expect_err(bad).contains("KEY=LO..HI"), "{bad}");
        }
        assert!(sweep_range("k1=2..2").is_err());
        assert!(sweep_range("k1=1..2").is_ok());
    }

    #[test]
    fn numbers_outside_their_ranges_are_refused() {
        assert_eq!(fps("24"), Ok(24.0));
        for bad in ["0", "-1", "101", "nan", "inf", "x"] {
            assert!(fps(bad).is_err(), "{bad}");
        }
        assert_eq!(up_to_1e5("1"), Ok(1));
        assert!(up_to_1e5("0").is_err() && up_to_1e5("100001").is_err());
        assert_eq!(starts("1000"), Ok(1000));
        assert!(starts("1001").is_err());
        assert!(positive("0").is_err() && positive("1e-3").is_ok());
        assert!(drawn_amplitude("0.21").is_err() && drawn_amplitude("0.2").is_ok());
    }
}
