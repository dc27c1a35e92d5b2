//! The explorer's daily-exposure tab: a tool's exposure with what it does
//! to the arm (a right-panel tab). The inputs and their evaluation are in
//! [`super::analyses`]; this only draws them, with the absorbed power by
//! group.

use handarm::draw::number::{fixed, hours_minutes, places, sig};
use handarm::hav::exposure::{ACTION_VALUE_MS2, LIMIT_VALUE_MS2, Verdict};
use handarm::hav::tools::tool_names;
use handarm::physics::network::linear::Linear;
use handarm::physics::params::readable_number;

use super::analyses::{ExposureInputs, ExposureView, evaluate};
use super::state::AppState;

/// The exposure tab, on the model shown.
pub fn show_exposure(ui: &mut egui::Ui, state: &mut AppState) {
    exposure_inputs(ui, &mut state.exposure);
    let lin = &state.session.solution.lin;
    let evaluated = evaluate(&state.exposure, lin);
    let view = match evaluated {
        Ok(v) => v,
        Err(e) => {
            ui.colored_label(egui::Color32::from_rgb(230, 90, 90), e);
            return;
        }
    };
    day(ui, &view);
    let axis = match lin.network.axis() {
        Some(axis) => format!(
            "The model moves along ISO 5349-1's {} axis (its file's `axis`).",
            axis.name()
        ),
        None => "The model file names no ISO 5349-1 axis; the tool's value is applied along its handle's axis.".to_owned(),
    };
    arm(ui, &view, &axis);
    groups(ui, &view, lin);
}

/// The absorbed power by group (a network's): each element's and link
/// pair's power summed over its group.
fn groups(ui: &mut egui::Ui, view: &ExposureView, lin: &Linear) {
    let total = view.arm.absorbed_power_w.max(f64::MIN_POSITIVE);
    let split: Vec<String> = (lin.groups.iter())
        .map(|g| {
            let w: f64 = (lin.stretches.iter())
                .zip(&view.arm.damper_power_w)
                .filter(|(s, _)| &s.group == g)
                .map(|(_, (_, w))| w)
                .sum();
            format!("{g} {} W ({} %)", sig(w, 4), fixed(100.0 * w / total, 1))
        })
        .collect();
    ui.label(format!("by group: {}", split.join(", ")));
}

/// The tool, its value and frequency, the hours.
fn exposure_inputs(ui: &mut egui::Ui, inputs: &mut ExposureInputs) {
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
}

/// The day's figures and verdict.
fn day(ui: &mut egui::Ui, view: &ExposureView) {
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
            ui.colored_label(colour, format!("{} m/s²", places(view.day.a8_ms2, 2)));
            ui.end_row();
            ui.label("HSE points");
            ui.label(places(view.day.points, 0));
            ui.end_row();
            ui.label(format!("to the action value {ACTION_VALUE_MS2} m/s²"));
            ui.label(hours_minutes(part.hours_to_action));
            ui.end_row();
            ui.label(format!("to the limit value {LIMIT_VALUE_MS2} m/s²"));
            ui.label(hours_minutes(part.hours_to_limit));
            ui.end_row();
        });
    ui.colored_label(colour, view.day.verdict.describe());
    if let Some(years) = view.day.vwf_years {
        ui.small(format!(
            "ISO 5349-1 Annex C (informative): {} years to 10 % vibration white finger",
            places(years, 1)
        ));
    }
}

/// What the tool's vibration does to the arm.
fn arm(ui: &mut egui::Ui, view: &ExposureView, axis: &str) {
    ui.separator();
    let m = &view.arm.motion;
    ui.label(format!(
        "The arm under one tone at {} Hz: |Wh| = {}, handle {} m/s² r.m.s. unweighted, {} mm peak",
        readable_number(m.freq_hz),
        sig(m.wh_magnitude, 4),
        sig(m.accel_ms2, 4),
        sig(m.amplitude_m * 1e3, 4)
    ));
    ui.small(axis);
    egui::Grid::new("exposure arm")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            for h in ["point", "transmissibility", "a m/s²", "a_hw m/s²"] {
                ui.strong(h);
            }
            ui.end_row();
            for point in &view.arm.points {
                let (p, informative) = (&point.motion, point.informative);
                ui.label(&point.name);
                ui.monospace(places(p.transmissibility, 4));
                ui.monospace(places(p.accel_ms2, 3));
                let a_hw = places(p.weighted_accel_ms2, 3);
                if informative {
                    ui.monospace(format!("{a_hw}*")).on_hover_text(INFORMATIVE);
                } else {
                    ui.monospace(format!("{a_hw} "));
                }
                ui.end_row();
            }
        });
    ui.small(format!("* {INFORMATIVE}"));
    ui.label(format!(
        "absorbed power ½|V|² Re Z = {} W",
        sig(view.arm.absorbed_power_w, 4)
    ));
    let split: Vec<String> = view
        .arm
        .damper_power_w
        .iter()
        .map(|(n, w)| {
            format!(
                "{n} {} %",
                fixed(
                    100.0 * w / view.arm.absorbed_power_w.max(f64::MIN_POSITIVE),
                    1
                )
            )
        })
        .collect();
    ui.small(split.join(", "));
}

/// Why the weighted values of the points the handle does not touch are
/// marked.
const INFORMATIVE: &str = "informative: Wh (ISO 5349-1, ISO 8041-1) is defined for the hand only; at a point the handle does not touch a_hw is the hand weighting applied to arm motion";
