//! The Fit tab of the right panel: choose what to fit (the ISO 10068 mean
//! of an axis or a loaded CSV), the free parameters and their bounds; run
//! the fit on a thread with progress and Cancel; read the fitted values,
//! their standard errors and identifiability; accept (the arm animates the
//! fitted parameters at once) or undo. The inputs and the job are in
//! [`super::calibration`]; the fitted curve and the data are drawn over
//! the impedance plot ([`super::plots`]).

use egui::{Color32, RichText};
use handarm::draw::figure::captions;
use handarm::draw::number::sig;
use handarm::hav::iso10068::{Axis, compare};
use handarm::physics::fit::{FitModel, FitReport};
use handarm::physics::network::Network;

use super::calibration::{FitSource, FreeRow, misfit};
use super::state::AppState;

const WARN: Color32 = Color32::from_rgb(230, 150, 60);

/// Draws the tab; returns whether the parameters changed (a fit accepted
/// or undone).
pub fn show(ui: &mut egui::Ui, state: &mut AppState) -> bool {
    ui.heading("ISO 10068 band");
    band_row(ui, state);
    ui.separator();
    ui.heading("Fit");
    target_rows(ui, state);
    ui.label(RichText::new("free parameters and bounds (SI units):").small());
    free_table(ui, state);
    run_row(ui, state);
    result(ui, state)
}

fn band_row(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal(|ui| {
        ui.checkbox(&mut state.fit.show_band, "draw behind the impedance plot");
        egui::ComboBox::from_id_salt("iso axis")
            .selected_text(state.fit.axis.name())
            .show_ui(ui, |ui| {
                for axis in Axis::ALL {
                    ui.selectable_value(&mut state.fit.axis, axis, axis.name());
                }
            });
    });
    let compared = compare(&state.session.solution.lin, state.fit.axis);
    match compared {
        Ok(c) => {
            ui.label(format!(
                "inside the {} band: {}; r.m.s. misfit against the mean: {}",
                c.axis.name(),
                captions::band_inside(&c),
                captions::band_misfit(&c)
            ));
        }
        Err(e) => {
            ui.colored_label(WARN, e.to_string());
        }
    }
    let note = match state.session.network().axis() {
        Some(axis) => format!("the model file's axis is {}", axis.name()),
        None => "the model file names no axis".to_owned(),
    };
    ui.label(RichText::new(note).small());
}

fn target_rows(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal(|ui| {
        ui.label("fit to");
        ui.radio_value(&mut state.fit.source, FitSource::Iso, "the ISO mean");
        ui.radio_value(&mut state.fit.source, FitSource::Data, "measured data");
    });
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut state.fit.data_path).desired_width(180.0));
        if ui.button("Load CSV").clicked() {
            let path = std::path::PathBuf::from(state.fit.data_path.trim());
            match state.fit.load_data(&path) {
                Ok(n) => state.message(
                    super::state::Level::Info,
                    format!("loaded {n} points from {}", path.display()),
                ),
                Err(e) => state.message(super::state::Level::Error, e),
            }
        }
    });
    if let Some((file, data)) = &state.fit.data {
        ui.label(RichText::new(format!("{file}: {} points", data.points.len())).small());
    }
}

fn free_table(ui: &mut egui::Ui, state: &mut AppState) {
    let network = state.session.network().clone();
    rows_grid(ui, &mut state.fit.rows, &network);
}

/// The free-parameter rows of `model`: tick, bounds, unit.
fn rows_grid(ui: &mut egui::Ui, rows: &mut [FreeRow], model: &Network) {
    egui::Grid::new("fit free")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            for row in rows {
                ui.checkbox(&mut row.on, model.key_name(row.key));
                let r = model.key_range(row.key);
                let (lo_speed, hi_speed) = (0.01 * row.lower, 0.01 * row.upper);
                ui.add(
                    egui::DragValue::new(&mut row.lower)
                        .range(r.min..=r.max)
                        .speed(lo_speed),
                );
                ui.add(
                    egui::DragValue::new(&mut row.upper)
                        .range(r.min..=r.max)
                        .speed(hi_speed),
                );
                ui.label(RichText::new(model.key_unit(row.key)).small());
                ui.end_row();
            }
        });
}

fn run_row(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal(|ui| {
        match state.fit_progress() {
            Some(f) => {
                ui.add(egui::ProgressBar::new(f as f32).desired_width(140.0));
                if ui.button("Cancel").clicked() {
                    state.cancel_fit();
                }
            }
            None => {
                if ui.button("Run fit").clicked() {
                    state.start_fit();
                }
            }
        }
        ui.add(
            egui::DragValue::new(&mut state.fit.starts)
                .range(1..=50)
                .suffix(" starts"),
        );
        if ui.button("bounds around current").clicked() {
            let network = state.session.network().clone();
            state.fit.rebound(&network);
        }
    });
}

fn result(ui: &mut egui::Ui, state: &mut AppState) -> bool {
    let mut changed = false;
    if state.has_fit_result() {
        if let Some((report, what)) = &state.session.fit_result {
            report_rows(ui, report, what);
        }
        ui.horizontal(|ui| {
            if ui.button("Accept").clicked() {
                state.accept_fit();
                changed = true;
            }
            if ui.button("Discard").clicked() {
                state.discard_fit();
            }
        });
    }
    if state.can_undo_fit() && ui.button("Undo the last accepted fit").clicked() {
        state.undo_fit();
        changed = true;
    }
    changed
}

/// A fit's summary, its values with their standard errors, and its notes.
fn report_rows<M: FitModel>(ui: &mut egui::Ui, report: &FitReport<M>, what: &str) {
    ui.add(
        egui::Label::new(format!(
            "fit to {what}: r.m.s. {}, {} after {} iterations",
            misfit(report),
            if report.converged {
                "converged"
            } else {
                "NOT converged"
            },
            report.iterations
        ))
        .wrap(),
    );
    egui::Grid::new("fit result").striped(true).show(ui, |ui| {
        for f in &report.free {
            ui.label(report.params.key_name(f.key));
            // As `handarm-headless fit` prints them: the value to five
            // significant digits, its standard error to three.
            ui.label(sig(f.value, 5));
            ui.label(if f.std_error.is_finite() {
                format!("± {}", sig(f.std_error, 3))
            } else {
                "± ∞".to_owned()
            });
            // Short in the grid (it must not widen the panel); what it
            // means is said once below it, wrapped.
            if f.at_bound {
                ui.colored_label(WARN, "at a bound");
            } else if !f.identifiable {
                ui.colored_label(WARN, "not identifiable");
            } else {
                ui.label("");
            }
            ui.end_row();
        }
    });
    let note = |ui: &mut egui::Ui, text: &str| {
        ui.add(egui::Label::new(RichText::new(text).color(WARN).small()).wrap());
    };
    if report.free.iter().any(|f| f.at_bound) {
        note(
            ui,
            "at a bound: the data push it further; widen the bounds or hold it fixed",
        );
    }
    if report.free.iter().any(|f| !f.at_bound && !f.identifiable) {
        note(
            ui,
            "not identifiable: these data do not determine it; do not trust its value",
        );
    }
}
