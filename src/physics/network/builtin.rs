//! The built-in models and their presets, compiled in so the binaries work
//! from any directory.
//!
//! - `seed-arm`: the report's arm of `model.md` (palm, forearm, rotating
//!   upper arm), presets `report`, `undamped` and `iso10068-zh`
//!   (`assets/presets/`, flat parameter files).
//! - `iso10068-c2`: ISO 10068:2012 Annex C model 2, the fingers apart from
//!   the palm, presets `iso10068-c2-xh`, `iso10068-c2-yh`,
//!   `iso10068-c2-zh` (`assets/models/`).
//! - `report-fingers`: the report arm with the fingers beside the palm
//!   (`assets/models/report-fingers.toml`).

use super::{Network, NetworkError};
use crate::physics::params::{Params, ParamsError, preset_names};

/// One built-in model: a topology and its presets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuiltinModel {
    /// The model's name (`--model NAME` loads its first preset).
    pub name: &'static str,
    /// What it is, in a line.
    pub description: &'static str,
    /// Its presets; the first is the default.
    pub presets: &'static [&'static str],
}

/// Every built-in model, in the order they are listed.
pub const MODELS: [BuiltinModel; 3] = [
    BuiltinModel {
        name: "seed-arm",
        description: "the report's planar 5-DOF arm: palm, forearm and a rotating upper arm (src/physics/model.md)",
        presets: &["report", "undamped", "iso10068-zh"],
    },
    BuiltinModel {
        name: "iso10068-c2",
        description: "ISO 10068:2012 Annex C model 2: hand-forearm, fingers and palm contacts, skin masses on the handle",
        presets: &["iso10068-c2-xh", "iso10068-c2-yh", "iso10068-c2-zh"],
    },
    BuiltinModel {
        name: "report-fingers",
        description: "the report arm with the fingers beside the palm (model 2's zh finger elements)",
        presets: &["report-fingers"],
    },
];

/// The model files of the presets that are not the seed arm's.
const MODEL_FILES: &[(&str, &str)] = &[
    (
        "iso10068-c2-xh",
        include_str!("../../../assets/models/iso10068-c2-xh.toml"),
    ),
    (
        "iso10068-c2-yh",
        include_str!("../../../assets/models/iso10068-c2-yh.toml"),
    ),
    (
        "iso10068-c2-zh",
        include_str!("../../../assets/models/iso10068-c2-zh.toml"),
    ),
    (
        "report-fingers",
        include_str!("../../../assets/models/report-fingers.toml"),
    ),
];

/// A built-in preset: the seed arm's parameters, or a network.
#[derive(Debug, Clone, PartialEq)]
pub enum Preset {
    /// A seed-arm preset, by its flat parameters ([`Preset::network`]
    /// gives it as [`Network::seed`]).
    Seed(Params),
    /// Any other model.
    Network(Network),
}

impl Preset {
    /// The preset as a network (the seed arm's as [`Network::seed`]).
    pub fn network(&self, name: &str) -> Network {
        match self {
            Preset::Seed(p) => Network::seed(p, Some(name)),
            Preset::Network(n) => n.clone(),
        }
    }
}

/// Why a built-in could not be loaded: never for the shipped files (a
/// test loads each), but a name may be unknown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuiltinError {
    /// Not a model or preset name.
    #[error("unknown model or preset `{name}`; the models are {}, the presets {}", model_names().join(", "), all_presets().join(", "))]
    Unknown {
        /// The name as given.
        name: String,
    },
    /// A seed preset failed to load.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// A model file failed to load.
    #[error(transparent)]
    Network(#[from] NetworkError),
}

/// The names of the built-in models.
pub fn model_names() -> Vec<&'static str> {
    MODELS.iter().map(|m| m.name).collect()
}

/// Every preset of every model, in listing order.
pub fn all_presets() -> Vec<&'static str> {
    MODELS
        .iter()
        .flat_map(|m| m.presets.iter().copied())
        .collect()
}

/// The model a preset belongs to.
pub fn model_of(preset: &str) -> Option<&'static BuiltinModel> {
    MODELS.iter().find(|m| m.presets.contains(&preset))
}

/// A preset by name, or a model by name (its first preset).
pub fn load(name: &str) -> Result<Preset, BuiltinError> {
    let preset = MODELS
        .iter()
        .find(|m| m.name == name)
        .map_or(name, |m| m.presets[0]);
    if preset_names().any(|p| p == preset) {
        return Ok(Preset::Seed(Params::preset(preset)?));
    }
    let text = file_text(preset).ok_or_else(|| BuiltinError::Unknown {
        name: name.to_owned(),
    })?;
    Ok(Preset::Network(Network::from_toml_str(
        text,
        &format!("built-in model `{preset}`"),
    )?))
}

/// The shipped model file of a non-seed preset.
pub fn file_text(preset: &str) -> Option<&'static str> {
    MODEL_FILES
        .iter()
        .find(|(n, _)| *n == preset)
        .map(|(_, t)| *t)
}

/// A preset or model as a model file that `--model FILE` reads back to
/// the same numbers: the shipped file with its sources, or, for a seed
/// preset, [`Network::to_toml`] of [`Network::seed`] with a note where
/// its values come from.
pub fn show(name: &str) -> Result<String, BuiltinError> {
    let preset = MODELS
        .iter()
        .find(|m| m.name == name)
        .map_or(name, |m| m.presets[0]);
    if let Some(text) = file_text(preset) {
        return Ok(text.to_owned());
    }
    match load(preset)? {
        Preset::Seed(p) => Ok(format!(
            "# The seed arm's preset `{preset}` as a model file (its values and their\n# source: assets/presets/{preset}.toml and src/physics/model.md). The seed's\n# flat keys m1 ... theta_eq work on it as aliases of the keys below.\n{}",
            Network::seed(&p, Some(preset)).to_toml()
        )),
        Preset::Network(n) => Ok(n.to_toml()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_loads_and_every_model_file_is_listed() {
        for name in all_presets() {
            load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(
                model_of(name).map(|m| m.presets.contains(&name)),
                Some(true)
            );
        }
        for name in model_names() {
            assert!(load(name).is_ok(), "{name}");
        }
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models");
        for entry in std::fs::read_dir(dir).expect("models dir") {
            let path = entry.expect("entry").path();
            let stem = path.file_stem().and_then(|s| s.to_str()).expect("name");
            assert!(file_text(stem).is_some(), "{stem} not in MODEL_FILES");
        }
        assert!(matches!(load("elbow"), Err(BuiltinError::Unknown { .. })));
    }

    #[test]
    fn shown_models_read_back_to_the_same_model() {
        for name in all_presets() {
            let text = show(name).expect("shows");
            let back = Network::from_toml_str(&text, name).expect("reads back");
            let direct = load(name).expect("loads").network(name);
            assert_eq!(back, direct, "{name}");
            if let Preset::Seed(p) = load(name).expect("loads") {
                assert_eq!(
                    back.as_seed(),
                    Some(p),
                    "{name}: recognised as the seed arm"
                );
            }
        }
    }

    #[test]
    fn the_iso_presets_hold_table_c1() {
        // ISO 10068:2012 Table C.1, zh: m1, m2, m3, m4, k1..k4, c1..c4.
        let Preset::Network(n) = load("iso10068-c2-zh").expect("loads") else {
            panic!("a network")
        };
        let key = |name: &str| n.get(n.key(name).expect(name));
        let values = [
            "hand.mass",
            "fingers.mass",
            "palm-skin.mass",
            "finger-skin.mass",
            "tie.k",
            "finger-link.k",
            "palm-contact.k",
            "finger-contact.k",
            "tie.c",
            "finger-link.c",
            "palm-contact.c",
            "finger-contact.c",
        ]
        .map(key);
        assert_eq!(
            values,
            [
                1.1252, 0.0769, 0.02, 0.01, 1000.0, 12000.0, 43635.0, 174542.0, 111.5, 39.3, 86.8,
                121.0
            ]
        );
        assert_eq!(n.axis(), Some(super::super::Axis::Zh));
    }
}
