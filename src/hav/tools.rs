//! Power-tool presets and the task specs of a working day.
//!
//! A tool preset (`assets/tools/NAME.toml`, compiled in) gives a tool's
//! frequency-weighted vibration total value and dominant frequency, each
//! with its published source, so that an exposure assessment can start from
//! a name. Values are the UK HSE's typical values; frequencies are blow
//! rates or disc speeds. The file's comments say where each number comes
//! from and what was assumed.
//!
//! A task spec is `TOOL:HOURS` (a preset), `A:HOURS` (a weighted value in
//! m/s², no frequency) or `A@F:HOURS` (a value at a dominant frequency in
//! Hz); it becomes an [`exposure::Task`](crate::hav::exposure::Task).

use serde::{Deserialize, Serialize};

use crate::hav::exposure::{ExposureError, Task, ToneMotion};

/// The shipped tool presets, by name.
const TOOLS: &[(&str, &str)] = &[
    (
        "angle-grinder-125",
        include_str!("../../assets/tools/angle-grinder-125.toml"),
    ),
    (
        "angle-grinder-230",
        include_str!("../../assets/tools/angle-grinder-230.toml"),
    ),
    (
        "chipping-hammer",
        include_str!("../../assets/tools/chipping-hammer.toml"),
    ),
    (
        "hammer-drill",
        include_str!("../../assets/tools/hammer-drill.toml"),
    ),
];

/// Names of the shipped tool presets, in the order they are listed to users.
pub fn tool_names() -> impl Iterator<Item = &'static str> {
    TOOLS.iter().map(|(name, _)| *name)
}

/// Why a tool or a task spec was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ToolError {
    /// A tool name that is not a preset.
    #[error("unknown tool `{name}`; the tools are {}", tool_names().collect::<Vec<_>>().join(", "))]
    UnknownTool {
        /// The name as given.
        name: String,
    },
    /// A tool file that does not parse or breaks a rule.
    #[error("{source_name}: {message}")]
    Invalid {
        /// The file or preset.
        source_name: String,
        /// What is wrong, naming the key and value.
        message: String,
    },
    /// A malformed task spec.
    #[error("task `{spec}`: {message}")]
    TaskSpec {
        /// The spec as given.
        spec: String,
        /// What is wrong.
        message: String,
    },
    /// A value the exposure arithmetic refuses.
    #[error(transparent)]
    Exposure(#[from] ExposureError),
}

/// A power tool's vibration, as published.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tool {
    /// The preset's name.
    pub name: String,
    /// What the tool is, in a few words.
    pub description: String,
    /// Frequency-weighted vibration total value a_hv, m/s².
    pub accel_ms2: f64,
    /// The published range (lowest, highest), m/s², where there is one.
    pub accel_range_ms2: Option<[f64; 2]>,
    /// Dominant frequency, Hz.
    pub freq_hz: f64,
    /// Where the vibration value comes from.
    pub accel_source: String,
    /// Where the frequency comes from.
    pub freq_source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ToolFile {
    description: String,
    accel_ms2: f64,
    accel_range_ms2: Option<[f64; 2]>,
    freq_hz: f64,
    accel_source: String,
    freq_source: String,
}

impl Tool {
    /// A shipped tool preset by name.
    pub fn preset(name: &str) -> Result<Tool, ToolError> {
        let text = TOOLS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| *text)
            .ok_or_else(|| ToolError::UnknownTool {
                name: name.to_owned(),
            })?;
        Tool::from_toml_str(name, text, &format!("tool `{name}`"))
    }

    /// Parses a tool file; `source_name` names it in messages.
    pub fn from_toml_str(name: &str, text: &str, source_name: &str) -> Result<Tool, ToolError> {
        let invalid = |message: String| ToolError::Invalid {
            source_name: source_name.to_owned(),
            message,
        };
        let file: ToolFile = toml::from_str(text).map_err(|e| invalid(e.message().to_owned()))?;
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(format!(
                    "key `{key}` = {v}: must be a finite number > 0"
                )))
            }
        };
        positive("accel_ms2", file.accel_ms2)?;
        positive("freq_hz", file.freq_hz)?;
        if let Some([low, high]) = file.accel_range_ms2
            && !(low.is_finite()
                && high.is_finite()
                && low <= file.accel_ms2
                && file.accel_ms2 <= high)
        {
            return Err(invalid(format!(
                "key `accel_range_ms2` = [{low}, {high}]: must contain accel_ms2 = {}",
                file.accel_ms2
            )));
        }
        Ok(Tool {
            name: name.to_owned(),
            description: file.description,
            accel_ms2: file.accel_ms2,
            accel_range_ms2: file.accel_range_ms2,
            freq_hz: file.freq_hz,
            accel_source: file.accel_source,
            freq_source: file.freq_source,
        })
    }

    /// The task of using this tool for `hours` a day.
    pub fn task(&self, hours: f64) -> Result<Task, ExposureError> {
        Ok(Task::new(self.name.clone(), self.accel_ms2, hours)?
            .with_freq_hz(self.freq_hz)?
            .with_source(self.accel_source.clone()))
    }

    /// The handle motion this tool's vibration implies (one tone at its
    /// dominant frequency).
    pub fn handle_motion(&self) -> Result<ToneMotion, ExposureError> {
        ToneMotion::from_weighted(self.accel_ms2, self.freq_hz)
    }
}

/// Parses a task spec: `TOOL:HOURS`, `A:HOURS` or `A@F:HOURS`.
pub fn parse_task(spec: &str) -> Result<Task, ToolError> {
    let err = |message: String| ToolError::TaskSpec {
        spec: spec.to_owned(),
        message,
    };
    let Some((what, hours)) = spec.rsplit_once(':') else {
        return Err(err(
            "expected TOOL:HOURS, A:HOURS or A@F:HOURS (e.g. hammer-drill:2 or 4.6@72:2)".into(),
        ));
    };
    let (what, hours) = (what.trim(), hours.trim());
    let number = |key: &str, text: &str| -> Result<f64, ToolError> {
        text.parse::<f64>()
            .map_err(|_| err(format!("{key} `{text}` is not a number")))
    };
    let hours = number("hours", hours)?;
    if let Some((accel, freq)) = what.split_once('@') {
        let (accel, freq) = (accel.trim(), freq.trim());
        let label = format!("{accel} m/s² at {freq} Hz");
        let accel = number("vibration value", accel)?;
        let freq = number("frequency", freq)?;
        return Ok(Task::new(label, accel, hours)?.with_freq_hz(freq)?);
    }
    if let Ok(accel) = what.parse::<f64>() {
        return Ok(Task::new(format!("{what} m/s²"), accel, hours)?);
    }
    if what.is_empty() {
        return Err(err("no tool or vibration value before `:`".into()));
    }
    Ok(Tool::preset(what)?.task(hours)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tool_file_is_listed_and_names_its_source() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/tools");
        let mut stems = Vec::new();
        for entry in std::fs::read_dir(dir).expect("tools dir") {
            let path = entry.expect("entry").path();
            let stem = path.file_stem().and_then(|s| s.to_str()).expect("name");
            assert!(tool_names().any(|n| n == stem), "{stem} not in TOOLS");
            let text = std::fs::read_to_string(&path).expect("read");
            assert!(text.trim_start().starts_with('#'), "{stem}: no comment");
            stems.push(stem.to_owned());
        }
        assert_eq!(stems.len(), TOOLS.len());
        for name in tool_names() {
            let tool = Tool::preset(name).expect("valid preset");
            assert!(tool.accel_source.contains("HSE"), "{name}");
            assert!(!tool.freq_source.is_empty(), "{name}");
        }
    }

    #[test]
    fn presets_hold_the_published_values() {
        // HSE INDG175, typical vibration levels for common tools: 9 m/s²
        // for hammer drills, 18 for chipping hammers; 4300 blows/min ≈ 72 Hz
        // and 12 200 rpm ≈ 203 Hz as in the tool files.
        let drill = Tool::preset("hammer-drill").expect("preset");
        assert_eq!((drill.accel_ms2, drill.freq_hz), (9.0, 72.0));
        assert_eq!(drill.accel_range_ms2, Some([6.0, 25.0]));
        assert_eq!(Tool::preset("chipping-hammer").expect("p").accel_ms2, 18.0);
        assert_eq!(Tool::preset("angle-grinder-125").expect("p").freq_hz, 203.0);
        assert_eq!(Tool::preset("angle-grinder-230").expect("p").freq_hz, 111.0);
        // The blow rate and disc speeds the frequencies stand for.
        assert!((4300.0 / 60.0 - drill.freq_hz).abs() < 0.5);
        assert!((12200.0 / 60.0 - 203.0f64).abs() < 0.5);
    }

    #[test]
    fn task_specs() {
        let t = parse_task("hammer-drill:2").expect("tool");
        assert_eq!((t.accel_ms2, t.hours, t.freq_hz), (9.0, 2.0, Some(72.0)));
        assert!(t.source.is_some());
        let t = parse_task("4.6:2").expect("value");
        assert_eq!((t.accel_ms2, t.hours, t.freq_hz), (4.6, 2.0, None));
        let t = parse_task("4.6@35:1.5").expect("value at a frequency");
        assert_eq!((t.accel_ms2, t.hours, t.freq_hz), (4.6, 1.5, Some(35.0)));
        assert_eq!(t.label, "4.6 m/s² at 35 Hz");
    }

    #[test]
    fn bad_task_specs_say_what_is_wrong() {
        let e = |spec: &str| parse_task(spec).expect_err("bad").to_string();
        assert!(e("drill").starts_with("task `drill`: expected TOOL:HOURS"));
        assert_eq!(
            e("drill:2"),
            "unknown tool `drill`; the tools are angle-grinder-125, angle-grinder-230, chipping-hammer, hammer-drill"
        );
        assert_eq!(e("4.6:two"), "task `4.6:two`: hours `two` is not a number");
        assert_eq!(
            e("4.6:30"),
            "daily duration (h) of `4.6 m/s²` = 30: must be > 0 and at most 24"
        );
        assert_eq!(
            e("4.6@-5:1"),
            "dominant frequency (Hz) of `4.6 m/s² at -5 Hz` = -5: must lie between 1 and 10000 (the hand-arm band is 6.3 to 1250 Hz)"
        );
        assert_eq!(
            e("-4:1"),
            "vibration value (m/s²) of `-4 m/s²` = -4: must be > 0 and at most 1000"
        );
        assert!(e(":1").contains("no tool or vibration value"));
    }

    #[test]
    fn bad_tool_files_name_key_and_value() {
        let e = |text: &str| {
            Tool::from_toml_str("t", text, "t.toml")
                .expect_err("bad")
                .to_string()
        };
        let good = "description = \"x\"\naccel_ms2 = 5.0\nfreq_hz = 50.0\naccel_source = \"s\"\nfreq_source = \"s\"\n";
        assert!(Tool::from_toml_str("t", good, "t.toml").is_ok());
        assert_eq!(
            e(&good.replace("5.0", "-5.0")),
            "t.toml: key `accel_ms2` = -5: must be a finite number > 0"
        );
        assert!(e(&format!("{good}colour = 1\n")).contains("unknown field `colour`"));
        assert!(
            e(&format!("{good}accel_range_ms2 = [6.0, 8.0]\n"))
                .contains("must contain accel_ms2 = 5")
        );
    }

    proptest::proptest! {
        #[test]
        fn any_task_spec_parses_or_errs_without_panic(spec in "\\PC{0,24}") {
            let _ = parse_task(&spec);
        }
    }
}
