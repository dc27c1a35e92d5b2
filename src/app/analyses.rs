//! The GUI-free side of the explorer's hand-arm vibration views: what the
//! exposure tab and the mode sweep evaluate, and the evaluation itself,
//! computed by the library (`exposure`, `tools`, `sweep`), the same code as
//! `handarm-headless exposure` and `sweep`, and the Glove tab's ISO 10819
//! figures and power (`handarm-headless glove`). Plain data, tested without a
//! window; [`super::hav`], [`super::plots`] and [`super::glove_panel`] draw
//! it.

use handarm::hav::exposure::{ArmResponse, DailyExposure, Task, ToneMotion};
use handarm::hav::tools::Tool;
use handarm::physics::iso10819::{self, Transmissibility};
use handarm::physics::network::glove::{DEFAULT_ADAPTER_KG, DEFAULT_SKIN_KG, Glove, Material};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::network::{Field, Key, Network};
use handarm::physics::sweep::{Sweep, sweep_modes, sweep_values};

/// What the exposure tab evaluates.
#[derive(Debug, Clone, PartialEq)]
pub struct ExposureInputs {
    /// A tool preset, or `None` for the values below.
    pub tool: Option<String>,
    /// Frequency-weighted vibration total value a_hv, m/s² (custom tool).
    pub accel_ms2: f64,
    /// Dominant frequency, Hz (custom tool).
    pub freq_hz: f64,
    /// Daily exposure time, h.
    pub hours: f64,
}

impl Default for ExposureInputs {
    fn default() -> ExposureInputs {
        ExposureInputs {
            tool: Some("hammer-drill".to_owned()),
            accel_ms2: 9.0,
            freq_hz: 72.0,
            hours: 2.0,
        }
    }
}

/// The exposure figures and the arm's response.
#[derive(Debug, Clone)]
pub struct ExposureView {
    /// The tool preset, if one is picked.
    pub tool: Option<Tool>,
    /// A(8), points, verdict.
    pub day: DailyExposure,
    /// What the tone does to the linearised arm.
    pub arm: ArmResponse,
}

/// Evaluates `inputs` on the linearised model `lin`: the tool's day and
/// what its tone does to the arm; the error is the library's message.
pub fn evaluate(inputs: &ExposureInputs, lin: &Linear) -> Result<ExposureView, String> {
    let (tool, task) = match &inputs.tool {
        Some(name) => {
            let tool = Tool::preset(name).map_err(|e| e.to_string())?;
            let task = tool.task(inputs.hours).map_err(|e| e.to_string())?;
            (Some(tool), task)
        }
        None => {
            let task = Task::new("custom tool", inputs.accel_ms2, inputs.hours)
                .and_then(|t| t.with_freq_hz(inputs.freq_hz))
                .map_err(|e| e.to_string())?;
            (None, task)
        }
    };
    let freq_hz = task.freq_hz.unwrap_or(inputs.freq_hz);
    let motion = ToneMotion::from_weighted(task.accel_ms2, freq_hz).map_err(|e| e.to_string())?;
    let arm = ArmResponse::of(lin, &motion).map_err(|e| e.to_string())?;
    let day = DailyExposure::of(vec![task]).map_err(|e| e.to_string())?;
    Ok(ExposureView { tool, day, arm })
}

/// What the sweep plot varies: a key of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepInputs {
    /// The parameter.
    pub key: Key,
    /// First value, SI.
    pub from: f64,
    /// Last value, SI.
    pub to: f64,
    /// Number of values.
    pub points: usize,
    /// Log spacing.
    pub log: bool,
}

impl SweepInputs {
    /// A network's default sweep of `key`: from half to twice its value
    /// (a link's rest angle over the useful postures), evenly spaced, so
    /// the axis keeps its tick labels over less than a decade.
    pub fn around(network: &Network, key: Key) -> SweepInputs {
        let v = network.get(key);
        let (from, to) = ends_around(key.field == Field::RestAngle, v);
        SweepInputs {
            key,
            from,
            to,
            points: 41,
            log: false,
        }
    }
}

/// The default ends of a sweep of a value `v`: an angle over the useful
/// postures, anything else from half to twice it.
pub fn ends_around(angle: bool, v: f64) -> (f64, f64) {
    if angle {
        (0.3, 2.8)
    } else {
        (0.5 * v.max(1e-6), 2.0 * v.max(1e-6))
    }
}

/// A sweep and what it was computed from, so it is redone only when the
/// inputs or the model change.
#[derive(Debug, Clone)]
pub struct SweepCache {
    inputs: SweepInputs,
    network: Network,
    /// The curves, or why there are none.
    pub result: Result<Sweep, String>,
}

/// The sweep of `inputs` around `network`, from `cache` when it is current.
pub fn sweep<'a>(
    cache: &'a mut Option<SweepCache>,
    inputs: &SweepInputs,
    network: &Network,
) -> &'a Result<Sweep, String> {
    let stale = cache
        .as_ref()
        .is_none_or(|c| c.inputs != *inputs || c.network != *network);
    if stale {
        let name = network.key_name(inputs.key);
        let result = sweep_values(&name, inputs.from, inputs.to, inputs.points, inputs.log)
            .map_err(|e| e.to_string())
            .and_then(|values| {
                sweep_modes(network, inputs.key, &values).map_err(|e| e.to_string())
            });
        *cache = Some(SweepCache {
            inputs: *inputs,
            network: network.clone(),
            result,
        });
    }
    &cache.as_ref().expect("filled just above").result
}

/// The Glove tab's inputs: the material, the adapter, the file it came
/// from, and the bare model while a glove is worn.
#[derive(Debug, Clone, PartialEq)]
pub struct GloveInputs {
    /// The material's stiffness, N/m.
    pub k: f64,
    /// Its damping, N s/m.
    pub c: f64,
    /// The palm adapter's mass, kg.
    pub adapter_kg: f64,
    /// Per-group materials (from a glove file).
    pub groups: Vec<(String, Material)>,
    /// The mass of a node the model gives none, kg.
    pub skin_kg: f64,
    /// Path in the glove file field.
    pub file_path: String,
    /// While a glove is worn: the bare model and its origin.
    pub worn: Option<(Network, String)>,
}

impl Default for GloveInputs {
    fn default() -> GloveInputs {
        GloveInputs {
            k: 30000.0,
            c: 20.0,
            adapter_kg: DEFAULT_ADAPTER_KG,
            groups: Vec::new(),
            skin_kg: DEFAULT_SKIN_KG,
            file_path: "glove.toml".to_owned(),
            worn: None,
        }
    }
}

impl GloveInputs {
    /// The glove of these inputs, checked.
    pub fn glove(&self) -> Result<Glove, String> {
        let g = Glove::new(self.k, self.c, self.adapter_kg).map_err(|e| e.to_string())?;
        Ok(Glove {
            groups: self.groups.clone(),
            skin_kg: self.skin_kg,
            ..g
        })
    }

    /// Takes a glove file's values.
    pub fn set(&mut self, glove: &Glove) {
        self.k = glove.material.k;
        self.c = glove.material.c;
        self.adapter_kg = glove.adapter_kg;
        self.groups = glove.groups.clone();
        self.skin_kg = glove.skin_kg;
    }
}

/// What the Glove tab shows: the bands and averages, and the power by
/// group with and without the glove at the exposure tab's tone.
#[derive(Debug, Clone)]
pub struct GloveView {
    /// ISO 10819's figures.
    pub transmissibility: Transmissibility,
    /// The tone's words (`hammer-drill at 72 Hz`) and, by group and
    /// total (and the glove's), W without and with the glove.
    pub power: (String, Vec<(String, f64, f64)>),
}

/// A glove's evaluation and what it was of, so that the Glove tab redoes
/// it only when the glove, the model or the Exposure tab's tone changes.
#[derive(Debug)]
pub struct GloveCache {
    inputs: GloveInputs,
    bare: Network,
    exposure: ExposureInputs,
    view: Result<GloveView, String>,
}

/// [`evaluate_glove`] of these, from `cache` when it is current.
pub fn glove_view<'a>(
    cache: &'a mut Option<GloveCache>,
    inputs: &GloveInputs,
    bare: &Network,
    exposure: &ExposureInputs,
) -> &'a Result<GloveView, String> {
    let stale = cache
        .as_ref()
        .is_none_or(|c| c.inputs != *inputs || c.bare != *bare || c.exposure != *exposure);
    if stale {
        *cache = Some(GloveCache {
            view: evaluate_glove(inputs, bare, exposure),
            inputs: inputs.clone(),
            bare: bare.clone(),
            exposure: exposure.clone(),
        });
    }
    &cache.as_ref().expect("filled just above").view
}

/// The glove of `inputs` on `bare`; the power at the tone of `exposure`.
pub fn evaluate_glove(
    inputs: &GloveInputs,
    bare: &Network,
    exposure: &ExposureInputs,
) -> Result<GloveView, String> {
    let glove = inputs.glove()?;
    let gloved = glove.apply(bare).map_err(|e| e.to_string())?;
    let transmissibility = iso10819::transmissibility(&gloved).map_err(|e| e.to_string())?;
    let (words, accel, hz) = match &exposure.tool {
        Some(name) => {
            let tool = Tool::preset(name).map_err(|e| e.to_string())?;
            (
                format!("{name} at {} Hz", tool.freq_hz),
                tool.accel_ms2,
                tool.freq_hz,
            )
        }
        None => (
            format!("{} m/s² at {} Hz", exposure.accel_ms2, exposure.freq_hz),
            exposure.accel_ms2,
            exposure.freq_hz,
        ),
    };
    let tone = ToneMotion::from_weighted(accel, hz).map_err(|e| e.to_string())?;
    let power = |lin: &Linear, glove: &[usize]| -> Result<Vec<(String, f64)>, String> {
        let frf = Harmonic::new(lin).at(hz).map_err(|e| e.to_string())?;
        Ok(iso10819::power_by_group(
            lin,
            &frf.point(0),
            glove,
            tone.amplitude_m,
        ))
    };
    let elements: Vec<usize> = gloved.contacts.iter().map(|c| c.glove).collect();
    let bare_power = power(&Linear::new(bare), &[])?;
    let gloved_power = power(&Linear::new(&gloved.network), &elements)?;
    let of = |v: &[(String, f64)], name: &str| {
        v.iter().find(|(n, _)| n == name).map_or(0.0, |(_, w)| *w)
    };
    // The gloved model's rows (its groups, the glove, the total), each
    // beside the bare model's.
    let rows = gloved_power
        .iter()
        .map(|(n, with)| (n.clone(), of(&bare_power, n), *with))
        .collect();
    Ok(GloveView {
        transmissibility,
        power: (words, rows),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> Network {
        let params = handarm::physics::params::Params::preset("report").expect("report");
        Network::seed(&params, Some("report"))
    }

    #[test]
    fn a_tool_preset_gives_the_commands_figures() {
        // `handarm-headless exposure --tool hammer-drill --hours 2`: A(8) 4.50, 324 points.
        let v = evaluate(&ExposureInputs::default(), &Linear::new(&report())).expect("evaluates");
        assert!((v.day.a8_ms2 - 4.5).abs() < 1e-12);
        assert!((v.day.points - 324.0).abs() < 1e-9);
        assert!(
            (v.arm.absorbed_power_w - v.arm.damper_power_sum_w()).abs()
                < 1e-9 * v.arm.absorbed_power_w
        );
    }

    #[test]
    fn bad_custom_values_are_messages() {
        let inputs = ExposureInputs {
            tool: None,
            accel_ms2: -1.0,
            ..ExposureInputs::default()
        };
        assert!(evaluate(&inputs, &Linear::new(&report())).is_err());
    }

    #[test]
    fn the_glove_is_evaluated_again_only_when_something_changes() {
        let bare = handarm::physics::network::builtin::load("iso10068-c2-zh")
            .expect("built in")
            .network("iso10068-c2-zh");
        let exposure = ExposureInputs::default();
        let mut glove = GloveInputs::default();
        let mut cache = None;
        let tr_m = |cache: &mut Option<GloveCache>, glove: &GloveInputs, e: &ExposureInputs| {
            let view = glove_view(cache, glove, &bare, e)
                .as_ref()
                .expect("evaluates");
            (view.transmissibility.branches[0].tr_m, view.power.0.clone())
        };
        let (soft, tone) = tr_m(&mut cache, &glove, &exposure);
        // The same inputs: the evaluation kept, not redone (a marked
        // cache comes back as it is).
        cache.as_mut().expect("filled").view = Err("kept".to_owned());
        assert_eq!(
            glove_view(&mut cache, &glove, &bare, &exposure)
                .as_ref()
                .err(),
            Some(&"kept".to_owned())
        );
        // A stiffer glove transmits more; another tone is another power.
        glove.k *= 10.0;
        assert!(tr_m(&mut cache, &glove, &exposure).0 > soft);
        let other = ExposureInputs {
            tool: None,
            freq_hz: 40.0,
            ..exposure.clone()
        };
        assert_ne!(tr_m(&mut cache, &glove, &other).1, tone);
    }

    #[test]
    fn the_sweep_is_cached_until_something_changes() {
        let params = report();
        let mut cache = None;
        let rest = params.key("upper-arm.rest_angle").expect("a link");
        let inputs = SweepInputs::around(&params, rest);
        let n = sweep(&mut cache, &inputs, &params)
            .as_ref()
            .expect("sweeps")
            .steps
            .len();
        assert_eq!(n, 41);
        let again = SweepInputs {
            points: 11,
            ..inputs
        };
        assert_eq!(
            sweep(&mut cache, &again, &params)
                .as_ref()
                .expect("sweeps")
                .steps
                .len(),
            11
        );
        let bad = SweepInputs {
            key: params.key("lg").expect("the seed's alias"),
            from: 0.1,
            to: 0.5,
            ..inputs
        };
        assert!(
            sweep(&mut cache, &bad, &params)
                .as_ref()
                .expect_err("lg > l")
                .contains("must be <= upper-arm.length")
        );
    }
}
