//! The Glove tab of the right panel (ISO 10819): the glove's material and
//! palm adapter, a glove file, wearing it and taking it off; each branch's
//! band transmissibility against the criteria with TR_M, TR_H and the
//! verdict; the power by group with and without the glove at the
//! exposure tab's tone. The inputs and their evaluation are in
//! [`super::analyses`] (`handarm-headless glove`'s code).

use egui::{Color32, RichText};
use handarm::draw::figure::glove::glove_tr_plot;
use handarm::draw::number::{fixed, sig};
use handarm::physics::network::glove::Glove;

use super::analyses::glove_view;
use super::plot_common::{MarkerNames, show_spec};
use super::state::{AppState, Level};

const PASS: Color32 = Color32::from_rgb(110, 190, 110);
const FAIL: Color32 = Color32::from_rgb(230, 90, 90);

/// Draws the tab; returns whether the model changed (a glove put on or
/// taken off).
pub fn show(ui: &mut egui::Ui, state: &mut AppState) -> bool {
    ui.heading("Glove (ISO 10819)");
    let changed = material(ui, state);
    ui.separator();
    let bare = state.bare_model();
    let view = match glove_view(&mut state.glove_cache, &state.glove, &bare, &state.exposure) {
        Ok(v) => v,
        Err(e) => {
            ui.colored_label(FAIL, e);
            return changed;
        }
    };
    let t = &view.transmissibility;
    let (verdict, colour) = if t.passes {
        ("an anti-vibration glove: TR_M ≤ 0.90 and TR_H ≤ 0.60", PASS)
    } else {
        (
            "not an anti-vibration glove: it needs TR_M ≤ 0.90 and TR_H ≤ 0.60",
            FAIL,
        )
    };
    ui.add(egui::Label::new(RichText::new(verdict).color(colour)).wrap());
    egui::Grid::new("glove averages")
        .striped(true)
        .show(ui, |ui| {
            for h in ["branch", "TR_M 25–200 Hz", "TR_H 200–1250 Hz"] {
                ui.strong(h);
            }
            ui.end_row();
            for (i, b) in t.branches.iter().enumerate() {
                let name = if i == 0 {
                    format!("{} (ISO)", b.group)
                } else {
                    b.group.clone()
                };
                ui.label(name);
                ui.monospace(fixed(b.tr_m, 3));
                ui.monospace(fixed(b.tr_h, 3));
                ui.end_row();
            }
        });
    let caption = "Each branch's TR = |X_node/X0| at the band centres; red dashed: the limits across their ranges; black: the palm's averages.";
    show_spec(
        ui,
        "glove tr",
        &glove_tr_plot(t),
        caption,
        MarkerNames::Own,
        &[],
    );
    ui.separator();
    let (tone, rows) = &view.power;
    ui.label(format!(
        "time-averaged power under {tone} (the Exposure tab's tool), W:"
    ));
    egui::Grid::new("glove power").striped(true).show(ui, |ui| {
        for h in ["", "without the glove", "with it"] {
            ui.strong(h);
        }
        ui.end_row();
        for (name, without, with) in rows {
            ui.label(name);
            ui.monospace(sig(*without, 3));
            ui.monospace(sig(*with, 3));
            ui.end_row();
        }
    });
    if state.glove.worn.is_some() {
        ui.small("The glove is on: every tab shows the gloved model, its glove elements (glove-…) editable in the parameter panel.");
    }
    changed
}

/// The material, the adapter, the file, and the buttons; returns whether
/// the model changed.
fn material(ui: &mut egui::Ui, state: &mut AppState) -> bool {
    let g = &mut state.glove;
    egui::Grid::new("glove material")
        .num_columns(3)
        .show(ui, |ui| {
            let row = |ui: &mut egui::Ui, label: &str, v: &mut f64, unit: &str| {
                ui.label(label);
                let speed = 0.005 * v.abs().max(1e-6);
                ui.add(egui::DragValue::new(v).speed(speed).range(0.0..=1e12));
                ui.label(unit);
                ui.end_row();
            };
            row(ui, "k", &mut g.k, "N/m");
            row(ui, "c", &mut g.c, "N s/m");
            row(ui, "palm adapter", &mut g.adapter_kg, "kg");
        });
    if !g.groups.is_empty() {
        let names: Vec<String> = (g.groups.iter())
            .map(|(n, m)| format!("{n}: k {} N/m, c {} N s/m", sig(m.k, 4), sig(m.c, 4)))
            .collect();
        ui.small(format!(
            "other materials (the file's): {}",
            names.join("; ")
        ));
    }
    let mut load = false;
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut g.file_path).desired_width(150.0));
        load = ui.button("Load glove file").clicked();
    });
    if load {
        let path = std::path::PathBuf::from(state.glove.file_path.trim());
        match Glove::from_file(&path) {
            Ok(glove) => {
                state.glove.set(&glove);
                state.message(Level::Info, format!("loaded glove {}", path.display()));
            }
            Err(e) => state.message(Level::Error, e.to_string()),
        }
    }
    let mut changed = false;
    ui.horizontal(|ui| {
        if state.glove.worn.is_none() {
            if ui
                .button("Wear it")
                .on_hover_text("put the glove on the model: every tab shows the gloved model")
                .clicked()
            {
                state.wear_glove();
                changed = true;
            }
        } else {
            if ui.button("Apply changes").clicked() {
                state.wear_glove();
                changed = true;
            }
            if ui.button("Take it off").clicked() {
                state.take_off_glove();
                changed = true;
            }
        }
    });
    ui.small("The figures below are the glove on the bare model, worn or not; the adapter's default mass is an assumption (docs/gloves.md).");
    changed
}
