//! The explorer's hand-arm vibration views: the daily exposure of a tool
//! with what it does to the arm (a right-panel tab), and the mode sweep
//! against one parameter with the current value marked (a plot tab).
//!
//! The inputs and their evaluation are plain data and functions (tested
//! without a window); the `show_*` functions only draw them. Everything is
//! computed by the library (`exposure`, `tools`, `sweep`), the same code as
//! `handarm-headless exposure` and `sweep`.

use egui_plot::{Line, Plot, PlotPoints, Points, VLine};

use handarm::hav::exposure::{
    ACTION_VALUE_MS2, ArmResponse, DailyExposure, LIMIT_VALUE_MS2, Task, ToneMotion, Verdict,
    WEIGHTED_INFORMATIVE,
};
use handarm::hav::tools::{Tool, tool_names};
use handarm::physics::model::Model;
use handarm::physics::params::{ParamKey, Params};
use handarm::physics::sweep::{ModeSweep, sweep_modes, sweep_values};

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

/// Evaluates `inputs` on `model`; the error is the library's message.
pub fn evaluate(inputs: &ExposureInputs, model: &Model) -> Result<ExposureView, String> {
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
    let arm = ArmResponse::of(model, &motion).map_err(|e| e.to_string())?;
    let day = DailyExposure::of(vec![task]).map_err(|e| e.to_string())?;
    Ok(ExposureView { tool, day, arm })
}

/// What the sweep plot varies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepInputs {
    /// The parameter.
    pub key: ParamKey,
    /// First value, SI.
    pub from: f64,
    /// Last value, SI.
    pub to: f64,
    /// Number of values.
    pub points: usize,
    /// Log spacing.
    pub log: bool,
}

impl Default for SweepInputs {
    fn default() -> SweepInputs {
        SweepInputs {
            key: ParamKey::ThetaEq,
            from: 0.3,
            to: 2.8,
            points: 41,
            log: false,
        }
    }
}

/// A sweep and what it was computed from, so it is redone only when the
/// inputs or the parameters change.
#[derive(Debug, Clone)]
pub struct SweepCache {
    inputs: SweepInputs,
    params: Params,
    /// The curves, or why there are none.
    pub result: Result<ModeSweep, String>,
}

/// The sweep of `inputs` around `params`, from `cache` when it is current.
pub fn sweep<'a>(
    cache: &'a mut Option<SweepCache>,
    inputs: &SweepInputs,
    params: &Params,
) -> &'a Result<ModeSweep, String> {
    let stale = cache
        .as_ref()
        .is_none_or(|c| c.inputs != *inputs || c.params != *params);
    if stale {
        let result = sweep_values(
            inputs.key,
            inputs.from,
            inputs.to,
            inputs.points,
            inputs.log,
        )
        .map_err(|e| e.to_string())
        .and_then(|values| {
            sweep_modes(&params.values(), inputs.key, &values).map_err(|e| e.to_string())
        });
        *cache = Some(SweepCache {
            inputs: *inputs,
            params: *params,
            result,
        });
    }
    &cache.as_ref().expect("filled just above").result
}

/// The exposure tab.
pub fn show_exposure(ui: &mut egui::Ui, inputs: &mut ExposureInputs, model: &Model) {
    ui.heading("Daily exposure");
    ui.horizontal(|ui| {
        ui.label("tool");
        let current = inputs.tool.clone().unwrap_or_else(|| "custom".to_owned());
        egui::ComboBox::from_id_salt("exposure tool")
            .selected_text(current)
            .show_ui(ui, |ui| {
                for name in tool_names() {
                    ui.selectable_value(&mut inputs.tool, Some(name.to_owned()), name);
                }
                ui.selectable_value(&mut inputs.tool, None, "custom");
            });
    });
    if inputs.tool.is_none() {
        ui.horizontal(|ui| {
            ui.label("a_hv");
            ui.add(
                egui::DragValue::new(&mut inputs.accel_ms2)
                    .range(0.1..=100.0)
                    .speed(0.05)
                    .suffix(" m/s²"),
            );
            ui.label("at");
            ui.add(
                egui::DragValue::new(&mut inputs.freq_hz)
                    .range(1.0..=2000.0)
                    .speed(0.5)
                    .suffix(" Hz"),
            );
        });
    }
    ui.horizontal(|ui| {
        ui.label("exposure time");
        ui.add(
            egui::DragValue::new(&mut inputs.hours)
                .range(0.01..=24.0)
                .speed(0.02)
                .suffix(" h"),
        );
    });
    let view = match evaluate(inputs, model) {
        Ok(v) => v,
        Err(e) => {
            ui.colored_label(egui::Color32::from_rgb(230, 90, 90), e);
            return;
        }
    };
    if let Some(tool) = &view.tool {
        ui.small(format!(
            "{}: a_hv {} m/s² at {} Hz",
            tool.description, tool.accel_ms2, tool.freq_hz
        ));
        ui.small(format!("source: {}", tool.accel_source));
    }
    let part = &view.day.partials[0];
    let colour = match view.day.verdict {
        Verdict::BelowActionValue => egui::Color32::from_rgb(110, 190, 110),
        Verdict::ActionValueReached => egui::Color32::from_rgb(230, 180, 60),
        Verdict::LimitValueExceeded => egui::Color32::from_rgb(230, 90, 90),
    };
    egui::Grid::new("exposure figures")
        .num_columns(2)
        .show(ui, |ui| {
            ui.label("A(8)");
            ui.colored_label(colour, format!("{:.2} m/s²", view.day.a8_ms2));
            ui.end_row();
            ui.label("HSE points");
            ui.label(format!("{:.0}", view.day.points));
            ui.end_row();
            ui.label(format!("to the action value {ACTION_VALUE_MS2} m/s²"));
            ui.label(hours_text(part.hours_to_action));
            ui.end_row();
            ui.label(format!("to the limit value {LIMIT_VALUE_MS2} m/s²"));
            ui.label(hours_text(part.hours_to_limit));
            ui.end_row();
        });
    ui.colored_label(colour, view.day.verdict.describe());
    if let Some(years) = view.day.vwf_years {
        ui.small(format!(
            "ISO 5349-1 Annex C (informative): {years:.1} years to 10 % vibration white finger"
        ));
    }
    ui.separator();
    let m = &view.arm.motion;
    ui.label(format!(
        "The arm under one tone at {:.1} Hz: |Wh| = {:.4}, handle {:.2} m/s² r.m.s. unweighted, {:.3} mm peak",
        m.freq_hz,
        m.wh_magnitude,
        m.accel_ms2,
        m.amplitude_m * 1e3
    ));
    ui.small("The model's x, along the forearm, is ISO 5349-1's z_h axis in the standard posture.");
    egui::Grid::new("exposure arm")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            for h in ["point", "transmissibility", "a m/s²", "a_hw m/s²"] {
                ui.strong(h);
            }
            ui.end_row();
            for ((name, p), informative) in ["palm", "forearm", "elbow", "shoulder"]
                .iter()
                .zip(&view.arm.points)
                .zip(WEIGHTED_INFORMATIVE)
            {
                ui.label(*name);
                ui.monospace(format!("{:.4}", p.transmissibility));
                ui.monospace(format!("{:.3}", p.accel_ms2));
                if informative {
                    ui.monospace(format!("{:.3}*", p.weighted_accel_ms2))
                        .on_hover_text(INFORMATIVE);
                } else {
                    ui.monospace(format!("{:.3} ", p.weighted_accel_ms2));
                }
                ui.end_row();
            }
        });
    ui.small(format!("* {INFORMATIVE}"));
    ui.label(format!(
        "absorbed power ½|V|² Re Z = {:.4} W",
        view.arm.absorbed_power_w
    ));
    let split: Vec<String> = ["c1", "c2", "c3", "c4", "c5", "ct3"]
        .iter()
        .zip(view.arm.damper_power_w)
        .map(|(n, w)| {
            format!(
                "{n} {:.1} %",
                100.0 * w / view.arm.absorbed_power_w.max(f64::MIN_POSITIVE)
            )
        })
        .collect();
    ui.small(split.join(", "));
}

/// Why the elbow's and shoulder's weighted values are marked.
const INFORMATIVE: &str = "informative: Wh (ISO 5349-1, ISO 8041-1) is defined for the hand only; at the elbow and shoulder a_hw is the hand weighting applied to arm motion";

fn hours_text(hours: f64) -> String {
    if !hours.is_finite() {
        "never".to_owned()
    } else if hours >= 1.0 {
        format!(
            "{} h {:02} min",
            hours.floor(),
            ((hours - hours.floor()) * 60.0).round()
        )
    } else {
        format!("{:.0} min", hours * 60.0)
    }
}

/// The sweep plot tab.
pub fn show_sweep(
    ui: &mut egui::Ui,
    inputs: &mut SweepInputs,
    cache: &mut Option<SweepCache>,
    params: &Params,
) {
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt("sweep key")
            .selected_text(inputs.key.name())
            .show_ui(ui, |ui| {
                for key in ParamKey::ALL {
                    if ui
                        .selectable_value(&mut inputs.key, key, key.name())
                        .changed()
                    {
                        let v = params.get(key);
                        (inputs.from, inputs.to) = if key == ParamKey::ThetaEq {
                            (0.3, 2.8)
                        } else {
                            (0.5 * v.max(1e-6), 2.0 * v.max(1e-6))
                        };
                    }
                }
            });
        ui.label("from");
        let speed = inputs.from.abs().max(1e-3) * 0.01;
        ui.add(egui::DragValue::new(&mut inputs.from).speed(speed));
        ui.label("to");
        let speed = inputs.to.abs().max(1e-3) * 0.01;
        ui.add(egui::DragValue::new(&mut inputs.to).speed(speed));
        ui.label(inputs.key.unit());
        ui.add(
            egui::DragValue::new(&mut inputs.points)
                .range(2..=400)
                .suffix(" points"),
        );
        ui.checkbox(&mut inputs.log, "log");
    });
    let sweep = match sweep(cache, inputs, params) {
        Ok(s) => s,
        Err(e) => {
            ui.colored_label(egui::Color32::from_rgb(230, 90, 90), e);
            return;
        }
    };
    ui.small("lines: undamped f of each curve (one physical mode, tracked by the mass-weighted MAC); markers: damped f_n; grey: the current value");
    let colours = handarm::draw::plot::SERIES_COLOURS;
    let colour = |c: usize| {
        let [r, g, b, _] = colours[c % colours.len()];
        egui::Color32::from_rgb((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
    };
    Plot::new("sweep plot")
        .height(super::plots::PLOT_HEIGHT - 24.0)
        .legend(egui_plot::Legend::default())
        .x_axis_label(format!("{} ({})", inputs.key.name(), inputs.key.unit()))
        .y_axis_label("f, Hz")
        .show(ui, |plot| {
            for c in 0..sweep.undamped_curves() {
                let pts: PlotPoints = sweep
                    .steps
                    .iter()
                    .map(|s| [s.value, s.undamped(c).freq_hz])
                    .collect();
                plot.line(
                    Line::new(format!("curve {}", c + 1), pts)
                        .color(colour(c))
                        .width(2.0),
                );
            }
            // A damped curve in the colour of its undamped twin (MAC at the first step).
            let pairing = sweep.damped_pairing(&params.values()).unwrap_or_default();
            for c in 0..sweep.damped_curves() {
                let twin = pairing
                    .get(c)
                    .copied()
                    .flatten()
                    .unwrap_or(sweep.undamped_curves() + c);
                let pts: PlotPoints = sweep
                    .steps
                    .iter()
                    .filter_map(|s| {
                        s.damped(c)
                            .map(|d| [s.value, d.omega_n_rad_s / std::f64::consts::TAU])
                    })
                    .collect();
                plot.points(
                    Points::new(format!("damped {}", c + 1), pts)
                        .color(colour(twin))
                        .radius(2.5),
                );
            }
            plot.vline(
                VLine::new("current value", params.get(inputs.key)).color(egui::Color32::GRAY),
            );
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> Model {
        Model::new(Params::preset("report").expect("report"))
    }

    #[test]
    fn a_tool_preset_gives_the_commands_figures() {
        // `handarm-headless exposure --tool hammer-drill --hours 2`: A(8) 4.50, 324 points.
        let v = evaluate(&ExposureInputs::default(), &report()).expect("evaluates");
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
        assert!(evaluate(&inputs, &report()).is_err());
    }

    #[test]
    fn the_sweep_is_cached_until_something_changes() {
        let params = Params::preset("report").expect("report");
        let mut cache = None;
        let inputs = SweepInputs::default();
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
            key: ParamKey::Lg,
            from: 0.1,
            to: 0.5,
            ..inputs
        };
        assert!(
            sweep(&mut cache, &bad, &params)
                .as_ref()
                .expect_err("lg > l")
                .contains("must be <= l")
        );
    }
}
