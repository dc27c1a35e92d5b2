//! The model's physical parameters: reading them from TOML, presets, and the
//! rules they must obey.
//!
//! Raw input becomes a [`Params`] once, through [`Params::new`]; everything
//! downstream takes `Params` and so never sees a negative mass or a
//! non-finite stiffness. [`ParamValues`] is the plain, editable record the
//! app and the sweeps change before validating again.
//!
//! A parameter file is flat TOML with the keys of [`ParamKey`]. It may start
//! from a preset (`preset = "report"`) and override any key; without a preset
//! every key is required. Unknown keys are an error, so a typo never silently
//! leaves a default in place.

use std::f64::consts::PI;
use std::fmt;
use std::path::Path;

use serde::Serialize;

/// Presets shipped in `assets/presets/`, compiled in so that the binaries
/// work from any directory. Each file states where its values come from.
const PRESETS: &[(&str, &str)] = &[
    ("report", include_str!("../../assets/presets/report.toml")),
    (
        "undamped",
        include_str!("../../assets/presets/undamped.toml"),
    ),
    (
        "iso10068-zh",
        include_str!("../../assets/presets/iso10068-zh.toml"),
    ),
];

/// Names of the shipped presets, in the order they are listed to users.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|(name, _)| *name)
}

/// The plain parameter record: 18 physical parameters and the rest angle.
///
/// Values are SI: kg, kg m², m, N/m, N m/rad, N s/m, N m s/rad, rad.
/// Nothing here is checked; turn it into [`Params`] to use it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamValues {
    /// Palm mass m1, kg.
    pub m1: f64,
    /// Forearm mass m2, kg.
    pub m2: f64,
    /// Upper-arm mass m3, kg.
    pub m3: f64,
    /// Upper-arm moment of inertia about its centre of mass J3g, kg m².
    pub j3g: f64,
    /// Upper-arm length L (elbow to shoulder), m.
    pub l: f64,
    /// Distance of the upper arm's centre of mass from the elbow Lg, m.
    pub lg: f64,
    /// Handle–palm stiffness k1, N/m.
    pub k1: f64,
    /// Palm–forearm stiffness k2, N/m.
    pub k2: f64,
    /// Forearm–elbow stiffness k3, N/m.
    pub k3: f64,
    /// Shoulder–body stiffness along x, k4, N/m.
    pub k4: f64,
    /// Shoulder–body stiffness along y, k5, N/m.
    pub k5: f64,
    /// Shoulder rotational stiffness kt3, N m/rad.
    pub kt3: f64,
    /// Handle–palm damping c1, N s/m.
    pub c1: f64,
    /// Palm–forearm damping c2, N s/m.
    pub c2: f64,
    /// Forearm–elbow damping c3, N s/m.
    pub c3: f64,
    /// Shoulder–body damping along x, c4, N s/m.
    pub c4: f64,
    /// Shoulder–body damping along y, c5, N s/m.
    pub c5: f64,
    /// Shoulder rotational damping ct3, N m s/rad.
    pub ct3: f64,
    /// Rest angle of the upper arm from the x axis θ̃, rad.
    pub theta_eq: f64,
}

/// One of the 19 parameters, by name. The order is the order of the file
/// format and of every table the tool prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[allow(
    missing_docs,
    reason = "the variants are the parameters' own names, documented on ParamValues"
)]
pub enum ParamKey {
    M1,
    M2,
    M3,
    J3g,
    L,
    Lg,
    K1,
    K2,
    K3,
    K4,
    K5,
    Kt3,
    C1,
    C2,
    C3,
    C4,
    C5,
    Ct3,
    ThetaEq,
}

impl ParamKey {
    /// Every key, in file order.
    pub const ALL: [ParamKey; 19] = [
        ParamKey::M1,
        ParamKey::M2,
        ParamKey::M3,
        ParamKey::J3g,
        ParamKey::L,
        ParamKey::Lg,
        ParamKey::K1,
        ParamKey::K2,
        ParamKey::K3,
        ParamKey::K4,
        ParamKey::K5,
        ParamKey::Kt3,
        ParamKey::C1,
        ParamKey::C2,
        ParamKey::C3,
        ParamKey::C4,
        ParamKey::C5,
        ParamKey::Ct3,
        ParamKey::ThetaEq,
    ];

    /// The six springs' keys: k1 … k5 and kt3, in the dampers' order.
    pub const STIFFNESSES: [ParamKey; 6] = [
        ParamKey::K1,
        ParamKey::K2,
        ParamKey::K3,
        ParamKey::K4,
        ParamKey::K5,
        ParamKey::Kt3,
    ];

    /// The six dampers' keys: c1 … c5 and ct3.
    pub const DAMPINGS: [ParamKey; 6] = [
        ParamKey::C1,
        ParamKey::C2,
        ParamKey::C3,
        ParamKey::C4,
        ParamKey::C5,
        ParamKey::Ct3,
    ];

    /// The TOML key.
    pub const fn name(self) -> &'static str {
        match self {
            ParamKey::M1 => "m1",
            ParamKey::M2 => "m2",
            ParamKey::M3 => "m3",
            ParamKey::J3g => "j3g",
            ParamKey::L => "l",
            ParamKey::Lg => "lg",
            ParamKey::K1 => "k1",
            ParamKey::K2 => "k2",
            ParamKey::K3 => "k3",
            ParamKey::K4 => "k4",
            ParamKey::K5 => "k5",
            ParamKey::Kt3 => "kt3",
            ParamKey::C1 => "c1",
            ParamKey::C2 => "c2",
            ParamKey::C3 => "c3",
            ParamKey::C4 => "c4",
            ParamKey::C5 => "c5",
            ParamKey::Ct3 => "ct3",
            ParamKey::ThetaEq => "theta_eq",
        }
    }

    /// The key with this TOML name, if there is one.
    pub fn from_name(name: &str) -> Option<ParamKey> {
        ParamKey::ALL.into_iter().find(|k| k.name() == name)
    }

    /// SI unit of the value.
    pub fn unit(self) -> &'static str {
        match self {
            ParamKey::M1 | ParamKey::M2 | ParamKey::M3 => "kg",
            ParamKey::J3g => "kg m²",
            ParamKey::L | ParamKey::Lg => "m",
            ParamKey::K1 | ParamKey::K2 | ParamKey::K3 | ParamKey::K4 | ParamKey::K5 => "N/m",
            ParamKey::Kt3 => "N m/rad",
            ParamKey::C1 | ParamKey::C2 | ParamKey::C3 | ParamKey::C4 | ParamKey::C5 => "N s/m",
            ParamKey::Ct3 => "N m s/rad",
            ParamKey::ThetaEq => "rad",
        }
    }

    /// What the parameter is, in a few words.
    pub fn description(self) -> &'static str {
        match self {
            ParamKey::M1 => "palm mass",
            ParamKey::M2 => "forearm mass",
            ParamKey::M3 => "upper-arm mass",
            ParamKey::J3g => "upper-arm inertia about its centre of mass",
            ParamKey::L => "upper-arm length, elbow to shoulder",
            ParamKey::Lg => "elbow to upper-arm centre of mass",
            ParamKey::K1 => "handle-palm stiffness",
            ParamKey::K2 => "palm-forearm stiffness",
            ParamKey::K3 => "forearm-elbow stiffness",
            ParamKey::K4 => "shoulder stiffness along x",
            ParamKey::K5 => "shoulder stiffness along y",
            ParamKey::Kt3 => "shoulder rotational stiffness",
            ParamKey::C1 => "handle-palm damping",
            ParamKey::C2 => "palm-forearm damping",
            ParamKey::C3 => "forearm-elbow damping",
            ParamKey::C4 => "shoulder damping along x",
            ParamKey::C5 => "shoulder damping along y",
            ParamKey::Ct3 => "shoulder rotational damping",
            ParamKey::ThetaEq => "upper-arm rest angle from the x axis",
        }
    }

    /// The values this parameter may take, the range handarm computes.
    ///
    /// The bounds lie orders of magnitude beyond the lumped hand-arm models
    /// of the literature on each side (those use masses from about 10 g, the
    /// skin of the palm, to a few kg, stiffnesses of 1e2 to 1e7 N/m and
    /// dampings of 1 to 1e4 N s/m), and close enough together that every
    /// eigenvalue of every arm inside them lies within the reach of the
    /// modal solver's double-double arithmetic (see `modal`). A stiffness
    /// or damping may also be exactly 0, which removes the element.
    pub fn range(self) -> ParamRange {
        let r = |min: f64, max: f64, zero_allowed: bool| ParamRange {
            min,
            max,
            zero_allowed,
        };
        match self {
            ParamKey::M1 | ParamKey::M2 | ParamKey::M3 => r(1e-4, 1e3, false),
            ParamKey::J3g => r(1e-9, 10.0, false),
            ParamKey::L | ParamKey::Lg => r(1e-3, 10.0, false),
            ParamKey::K1 | ParamKey::K2 | ParamKey::K3 | ParamKey::K4 | ParamKey::K5 => {
                r(1e-2, 1e12, true)
            }
            ParamKey::Kt3 => r(1e-4, 1e6, true),
            ParamKey::C1 | ParamKey::C2 | ParamKey::C3 | ParamKey::C4 | ParamKey::C5 => {
                r(1e-3, 1e6, true)
            }
            ParamKey::Ct3 => r(1e-5, 1e4, true),
            ParamKey::ThetaEq => r(THETA_MARGIN, PI - THETA_MARGIN, false),
        }
    }
}

/// How close the rest angle may come to 0 or π, rad: the upper arm lying
/// on the forearm axis is a degenerate posture (the shoulder springs then
/// act on one line), and 1 mrad is far below any posture a study uses.
pub const THETA_MARGIN: f64 = 1e-3;

/// The values one parameter may take: `min..=max`, or exactly 0 where
/// `zero_allowed` (the element removed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamRange {
    /// Smallest positive value, in the key's unit.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Whether exactly 0 is also allowed.
    pub zero_allowed: bool,
}

impl ParamRange {
    /// Whether `v` lies in the range.
    pub fn contains(&self, v: f64) -> bool {
        (self.zero_allowed && v == 0.0) || (self.min..=self.max).contains(&v)
    }
}

/// A number as a person reads it, exactly (the shortest text that reads
/// back to the same f64): plain from 1e-3 up to 1e6 (`0.5`, `195810`),
/// scientific outside (`1e12`, `2.5e-20`), so no value prints as hundreds
/// of digits.
pub fn readable_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

impl fmt::Display for ParamKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl ParamValues {
    /// The value of one parameter.
    pub fn get(&self, key: ParamKey) -> f64 {
        *self.field(key)
    }

    /// Sets one parameter (unchecked: validate with [`Params::new`]).
    pub fn set(&mut self, key: ParamKey, value: f64) {
        *self.field_mut(key) = value;
    }

    /// The six spring stiffnesses, in [`ParamKey::STIFFNESSES`] order.
    pub fn stiffnesses(&self) -> [f64; 6] {
        ParamKey::STIFFNESSES.map(|k| self.get(k))
    }

    /// The six damping coefficients, in [`ParamKey::DAMPINGS`] order.
    pub fn dampings(&self) -> [f64; 6] {
        ParamKey::DAMPINGS.map(|k| self.get(k))
    }

    fn field(&self, key: ParamKey) -> &f64 {
        match key {
            ParamKey::M1 => &self.m1,
            ParamKey::M2 => &self.m2,
            ParamKey::M3 => &self.m3,
            ParamKey::J3g => &self.j3g,
            ParamKey::L => &self.l,
            ParamKey::Lg => &self.lg,
            ParamKey::K1 => &self.k1,
            ParamKey::K2 => &self.k2,
            ParamKey::K3 => &self.k3,
            ParamKey::K4 => &self.k4,
            ParamKey::K5 => &self.k5,
            ParamKey::Kt3 => &self.kt3,
            ParamKey::C1 => &self.c1,
            ParamKey::C2 => &self.c2,
            ParamKey::C3 => &self.c3,
            ParamKey::C4 => &self.c4,
            ParamKey::C5 => &self.c5,
            ParamKey::Ct3 => &self.ct3,
            ParamKey::ThetaEq => &self.theta_eq,
        }
    }

    fn field_mut(&mut self, key: ParamKey) -> &mut f64 {
        match key {
            ParamKey::M1 => &mut self.m1,
            ParamKey::M2 => &mut self.m2,
            ParamKey::M3 => &mut self.m3,
            ParamKey::J3g => &mut self.j3g,
            ParamKey::L => &mut self.l,
            ParamKey::Lg => &mut self.lg,
            ParamKey::K1 => &mut self.k1,
            ParamKey::K2 => &mut self.k2,
            ParamKey::K3 => &mut self.k3,
            ParamKey::K4 => &mut self.k4,
            ParamKey::K5 => &mut self.k5,
            ParamKey::Kt3 => &mut self.kt3,
            ParamKey::C1 => &mut self.c1,
            ParamKey::C2 => &mut self.c2,
            ParamKey::C3 => &mut self.c3,
            ParamKey::C4 => &mut self.c4,
            ParamKey::C5 => &mut self.c5,
            ParamKey::Ct3 => &mut self.ct3,
            ParamKey::ThetaEq => &mut self.theta_eq,
        }
    }

    /// The values as a flat TOML document with every key, readable back by
    /// [`Params::from_toml_str`].
    pub fn to_toml(&self) -> String {
        let mut out = String::from("# handarm parameter file (SI units, radians)\n");
        for key in ParamKey::ALL {
            // `{:?}` prints the shortest text that reads back to the same f64.
            out.push_str(&format!(
                "{} = {:?}  # {}, {}\n",
                key.name(),
                self.get(key),
                key.description(),
                key.unit()
            ));
        }
        out
    }

    fn from_fn(mut value: impl FnMut(ParamKey) -> f64) -> ParamValues {
        let mut v = ParamValues {
            m1: 0.0,
            m2: 0.0,
            m3: 0.0,
            j3g: 0.0,
            l: 0.0,
            lg: 0.0,
            k1: 0.0,
            k2: 0.0,
            k3: 0.0,
            k4: 0.0,
            k5: 0.0,
            kt3: 0.0,
            c1: 0.0,
            c2: 0.0,
            c3: 0.0,
            c4: 0.0,
            c5: 0.0,
            ct3: 0.0,
            theta_eq: 0.0,
        };
        for key in ParamKey::ALL {
            v.set(key, value(key));
        }
        v
    }
}

/// A parameter set that obeys every rule: every value finite and inside
/// [`ParamKey::range`], and `lg <= l`.
///
/// Read-only access to the values goes through `Deref` to [`ParamValues`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Params(ParamValues);

impl std::ops::Deref for Params {
    type Target = ParamValues;
    fn deref(&self) -> &ParamValues {
        &self.0
    }
}

/// Why a parameter set or file was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamsError {
    /// The file could not be read.
    #[error("{source_name}: cannot read the file: {message}")]
    Io {
        /// The file.
        source_name: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not valid TOML.
    #[error("{source_name}: TOML syntax error at line {line}, column {column}: {message}")]
    Syntax {
        /// File or preset the text came from.
        source_name: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column (in characters) of the error.
        column: usize,
        /// The parser's description.
        message: String,
    },
    /// A key that is not a parameter (nor `preset`).
    #[error(
        "{source_name}: unknown key `{key}`; the keys are preset, {}",
        ParamKey::ALL.map(ParamKey::name).join(", ")
    )]
    UnknownKey {
        /// File or preset.
        source_name: String,
        /// The key as written.
        key: String,
    },
    /// A parameter is absent and no preset supplies it.
    #[error(
        "{source_name}: missing key `{key}` ({}, {}); give it, or start from a preset with `preset = \"report\"`",
        key.description(),
        key.unit()
    )]
    MissingKey {
        /// File or preset.
        source_name: String,
        /// The absent parameter.
        key: ParamKey,
    },
    /// A value of the wrong TOML type.
    #[error("{source_name}: key `{key}` must be {expected}, found {found}")]
    WrongType {
        /// File or preset.
        source_name: String,
        /// The key as written.
        key: String,
        /// What the key takes.
        expected: &'static str,
        /// The TOML type found.
        found: String,
    },
    /// A preset name that does not exist.
    #[error("{source_name}: unknown preset `{name}`; the presets are {}", preset_names().collect::<Vec<_>>().join(", "))]
    UnknownPreset {
        /// Where the name was given.
        source_name: String,
        /// The name as written.
        name: String,
    },
    /// Presets refer to each other in a loop.
    #[error("{source_name}: preset `{name}` refers back to itself")]
    PresetCycle {
        /// Where the name was given.
        source_name: String,
        /// The preset in the loop.
        name: String,
    },
    /// A value breaks its rule.
    #[error("{source_name}{}key `{key}` = {}: {rule}", if source_name.is_empty() { "" } else { ": " }, readable_number(*value))]
    Rule {
        /// File or preset, or empty for values not read from a file.
        source_name: String,
        /// The parameter.
        key: ParamKey,
        /// Its value.
        value: f64,
        /// The rule, in words.
        rule: String,
    },
}

impl Params {
    /// Checks every rule and returns the validated set, or the first broken
    /// rule (in file order).
    pub fn new(values: ParamValues) -> Result<Params, ParamsError> {
        Params::check(values, "")
    }

    fn check(values: ParamValues, source_name: &str) -> Result<Params, ParamsError> {
        let broken = |key: ParamKey, rule: String| ParamsError::Rule {
            source_name: source_name.to_owned(),
            key,
            value: values.get(key),
            rule,
        };
        for key in ParamKey::ALL {
            let v = values.get(key);
            if !v.is_finite() {
                return Err(broken(key, "must be a finite number".into()));
            }
            let range = key.range();
            if !range.contains(v) {
                let span = if key == ParamKey::ThetaEq {
                    format!(
                        "must lie between {} and pi - {} = {} rad",
                        readable_number(range.min),
                        readable_number(THETA_MARGIN),
                        range.max
                    )
                } else {
                    let zero = if range.zero_allowed {
                        "0 (no element) or "
                    } else {
                        ""
                    };
                    format!(
                        "must be {zero}between {} and {} {}",
                        readable_number(range.min),
                        readable_number(range.max),
                        key.unit()
                    )
                };
                return Err(broken(key, span));
            }
        }
        if values.lg > values.l {
            return Err(broken(
                ParamKey::Lg,
                format!(
                    "must be <= l = {} (the centre of mass lies on the upper arm)",
                    values.l
                ),
            ));
        }
        Ok(Params(values))
    }

    /// The values, to edit and validate again.
    pub fn values(&self) -> ParamValues {
        self.0
    }

    /// A shipped preset by name.
    pub fn preset(name: &str) -> Result<Params, ParamsError> {
        let text = preset_text(name, "--preset")?;
        Params::from_toml_str(text, &format!("preset `{name}`"))
    }

    /// Reads a parameter file.
    pub fn from_file(path: &Path) -> Result<Params, ParamsError> {
        let source_name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamsError::Io {
            source_name: source_name.clone(),
            message: e.to_string(),
        })?;
        Params::from_toml_str(&text, &source_name)
    }

    /// Parses parameter TOML; `source_name` names the text in messages.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Params, ParamsError> {
        let values = resolve(text, source_name, &mut Vec::new())?;
        Params::check(values, source_name)
    }
}

fn preset_text(name: &str, source_name: &str) -> Result<&'static str, ParamsError> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .ok_or_else(|| ParamsError::UnknownPreset {
            source_name: source_name.to_owned(),
            name: name.to_owned(),
        })
}

/// Parses one document, following its `preset` (if any) for the keys it does
/// not give. `chain` holds the presets already being resolved.
fn resolve(
    text: &str,
    source_name: &str,
    chain: &mut Vec<String>,
) -> Result<ParamValues, ParamsError> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let (line, column) = e
            .span()
            .map(|span| line_column(text, span.start))
            .unwrap_or((1, 1));
        ParamsError::Syntax {
            source_name: source_name.to_owned(),
            line,
            column,
            message: e.message().trim().to_owned(),
        }
    })?;

    let mut base: Option<ParamValues> = None;
    let mut given: Vec<(ParamKey, f64)> = Vec::new();
    for (key, value) in &table {
        if key == "preset" {
            let toml::Value::String(name) = value else {
                return Err(ParamsError::WrongType {
                    source_name: source_name.to_owned(),
                    key: key.clone(),
                    expected: "a string naming a preset",
                    found: value.type_str().to_owned(),
                });
            };
            if chain.contains(name) {
                return Err(ParamsError::PresetCycle {
                    source_name: source_name.to_owned(),
                    name: name.clone(),
                });
            }
            let preset = preset_text(name, source_name)?;
            chain.push(name.clone());
            base = Some(resolve(preset, &format!("preset `{name}`"), chain)?);
            chain.pop();
            continue;
        }
        let Some(param) = ParamKey::from_name(key) else {
            return Err(ParamsError::UnknownKey {
                source_name: source_name.to_owned(),
                key: key.clone(),
            });
        };
        let number = match value {
            toml::Value::Float(f) => *f,
            // Integers are exact in f64 up to 2^53; larger ones are still
            // the nearest double, which is what a user writing them means.
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(ParamsError::WrongType {
                    source_name: source_name.to_owned(),
                    key: key.clone(),
                    expected: "a number",
                    found: other.type_str().to_owned(),
                });
            }
        };
        given.push((param, number));
    }

    let mut missing = None;
    let mut values = ParamValues::from_fn(|key| {
        if let Some(b) = base {
            b.get(key)
        } else {
            if missing.is_none() && !given.iter().any(|(k, _)| *k == key) {
                missing = Some(key);
            }
            f64::NAN
        }
    });
    if let Some(key) = missing {
        return Err(ParamsError::MissingKey {
            source_name: source_name.to_owned(),
            key,
        });
    }
    for (key, v) in given {
        values.set(key, v);
    }
    Ok(values)
}

/// 1-based line and character column of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        match Params::from_toml_str(text, "test.toml") {
            Ok(p) => panic!("expected an error, got {p:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn report_preset_has_the_table_values() {
        let p = Params::preset("report").expect("report preset");
        assert_eq!(p.m1, 0.5);
        assert_eq!(p.k1, 195810.0);
        assert_eq!(p.ct3, 4.716);
        assert_eq!(p.theta_eq, std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn undamped_is_report_without_damping() {
        let r = Params::preset("report").expect("report");
        let u = Params::preset("undamped").expect("undamped");
        for key in ParamKey::ALL {
            let expect = if key.name().starts_with('c') {
                0.0
            } else {
                r.get(key)
            };
            assert_eq!(u.get(key), expect, "{key}");
        }
    }

    #[test]
    fn every_preset_file_is_listed() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets");
        for entry in std::fs::read_dir(dir).expect("presets dir") {
            let path = entry.expect("entry").path();
            let stem = path.file_stem().and_then(|s| s.to_str()).expect("name");
            assert!(preset_names().any(|n| n == stem), "{stem} not in PRESETS");
            let text = std::fs::read_to_string(&path).expect("read");
            assert!(
                text.trim_start().starts_with('#'),
                "{stem} has no source comment"
            );
        }
    }

    #[test]
    fn overrides_apply_on_top_of_a_preset() {
        let p = Params::from_toml_str("preset = \"report\"\nk1 = 1e5\ntheta_eq = 1", "t")
            .expect("valid");
        assert_eq!(p.k1, 1e5);
        assert_eq!(p.theta_eq, 1.0);
        assert_eq!(p.m3, 2.1);
    }

    #[test]
    fn round_trips_through_to_toml() {
        let p = Params::preset("report").expect("report");
        let back = Params::from_toml_str(&p.to_toml(), "saved").expect("reads back");
        assert_eq!(back, p);
    }

    #[test]
    fn errors_name_key_value_and_rule() {
        assert_eq!(
            err("preset = \"report\"\nk1 = -5"),
            "test.toml: key `k1` = -5: must be 0 (no element) or between 0.01 and 1e12 N/m"
        );
        assert_eq!(
            err("preset = \"report\"\nm2 = 0"),
            "test.toml: key `m2` = 0: must be between 1e-4 and 1000 kg"
        );
        assert_eq!(
            err("preset = \"report\"\nlg = 0.5"),
            "test.toml: key `lg` = 0.5: must be <= l = 0.328 (the centre of mass lies on the upper arm)"
        );
        assert_eq!(
            err("preset = \"report\"\ntheta_eq = 3.5"),
            "test.toml: key `theta_eq` = 3.5: must lie between 0.001 and pi - 0.001 = 3.1405926535897932 rad"
        );
        assert_eq!(
            err("preset = \"report\"\nc3 = nan"),
            "test.toml: key `c3` = NaN: must be a finite number"
        );
        assert!(err("preset = \"report\"\nk9 = 1").starts_with("test.toml: unknown key `k9`"));
        assert!(err("m1 = 1").starts_with("test.toml: missing key `m2`"));
        assert_eq!(
            err("preset = \"report\"\nk1 = \"stiff\""),
            "test.toml: key `k1` must be a number, found string"
        );
        assert!(err("preset = \"elbow\"").starts_with("test.toml: unknown preset `elbow`"));
    }

    #[test]
    fn values_outside_the_ranges_are_refused() {
        // Files that passed the rules before every key had a range.
        assert_eq!(
            err("preset = \"report\"\nk1 = 1e300"),
            "test.toml: key `k1` = 1e300: must be 0 (no element) or between 0.01 and 1e12 N/m"
        );
        assert_eq!(
            err("preset = \"report\"\nm3 = 1e-12"),
            "test.toml: key `m3` = 1e-12: must be between 1e-4 and 1000 kg"
        );
        assert_eq!(
            err("preset = \"report\"\nj3g = 1e-20"),
            "test.toml: key `j3g` = 1e-20: must be between 1e-9 and 10 kg m²"
        );
        assert!(err("preset = \"report\"\nm1 = 1e-300\nc2 = 1e200").contains("key `m1`"));
        assert!(err("preset = \"report\"\nc2 = 1e200").contains("key `c2`"));
        assert!(err("preset = \"report\"\nct3 = 2e4").contains("between 1e-5 and 10000 N m s/rad"));
        assert!(err("preset = \"report\"\nkt3 = 1e-5").contains("between 1e-4 and 1e6 N m/rad"));
        assert!(err("preset = \"report\"\ntheta_eq = 0.0005").contains("key `theta_eq`"));
        // The ends of every range, and 0 where an element may be removed.
        for key in ParamKey::ALL {
            let r = key.range();
            let mut v = Params::preset("report").expect("report").values();
            if key == ParamKey::Lg {
                v.set(ParamKey::L, r.max);
            }
            for good in [r.min, r.max] {
                v.set(key, good);
                if key == ParamKey::L {
                    v.set(ParamKey::Lg, good.min(0.1804));
                }
                assert!(Params::new(v).is_ok(), "{key} = {good}");
            }
            for bad in [r.min * (1.0 - 1e-12), r.max * (1.0 + 1e-12), -r.min] {
                v.set(key, bad);
                assert!(Params::new(v).is_err(), "{key} = {bad}");
            }
            v.set(key, 0.0);
            assert_eq!(Params::new(v).is_ok(), r.zero_allowed, "{key} = 0");
        }
    }

    #[test]
    fn syntax_errors_give_line_and_column() {
        let e = err("preset = \"report\"\nk1 = = 3\n");
        assert!(
            e.starts_with("test.toml: TOML syntax error at line 2, column 6"),
            "{e}"
        );
    }

    #[test]
    fn values_not_from_a_file_have_no_source_prefix() {
        let mut v = Params::preset("report").expect("report").values();
        v.set(ParamKey::M1, -1.0);
        assert_eq!(
            Params::new(v).expect_err("negative mass").to_string(),
            "key `m1` = -1: must be between 1e-4 and 1000 kg"
        );
    }
}
