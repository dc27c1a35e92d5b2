//! The plots of the bottom panel (egui_plot), drawn from the library's
//! plot specs ([`handarm::draw::figure`]): the same series, labels,
//! legend names and captions as the exported figures, with egui_plot's
//! zoom, pan and hover on top. Bode magnitude and phase of each
//! coordinate, the driving-point impedance and the apparent mass (each on
//! its own axes), the power per damper on a logarithmic frequency axis
//! with the resonances marked, a trajectory's q(t) and energy account, and
//! the mode sweep (legend by mode).
//!
//! A network's tabs are [`super::net_plots`]'s, which [`show`] hands the
//! panel to; the adapter both draw through, and the resonance markers, are
//! [`super::plot_common`]'s.

use super::analyses::{SweepCache, SweepInputs, ends_around, sweep};
use super::plot_common::{
    MarkerNames, add_fit, basis_label, no_run, now_marker, power_basis_menu, resonances, show_spec,
};
use super::state::{AppState, PlotTab};
use handarm::draw::figure::captions;
use handarm::draw::figure::plot::Plot;
use handarm::draw::figure::{self, ImpedanceReference};
use handarm::hav::iso10068::compare;
use handarm::physics::model::Model;
use handarm::physics::params::{ParamKey, Params};
use handarm::physics::response::PowerBasis;

/// Shows the plot tab of `state`.
pub fn show(ui: &mut egui::Ui, state: &mut AppState) {
    if state.net.is_some() {
        return super::net_plots::show(ui, state);
    }
    match state.plot {
        PlotTab::Bode => bode(ui, state),
        PlotTab::Impedance => impedance(ui, state),
        PlotTab::Power => power(ui, state),
        PlotTab::Coordinates => coordinates(ui, state),
        PlotTab::Energy => energy(ui, state),
        PlotTab::Sweep => {
            let params = *state.params();
            let origin = state.origin.clone();
            show_sweep(
                ui,
                &mut state.sweep,
                &mut state.sweep_cache,
                &params,
                &origin,
            );
        }
    }
}

fn bode(ui: &mut egui::Ui, state: &AppState) {
    let res = resonances(state);
    let pts = &state.solution.response;
    let spec = figure::bode_overview_plot(pts, &res);
    let numbers: Vec<usize> = res.iter().map(|r| r.mode).collect();
    let coords = figure::moving_coords(pts);
    let caption = captions::bode_overview(&state.origin, &coords, figure::BAND_HZ, &numbers);
    show_spec(ui, "bode", &spec, &caption, MarkerNames::Resonances, &res);
}

fn impedance(ui: &mut egui::Ui, state: &AppState) {
    let res = resonances(state);
    let numbers: Vec<usize> = res.iter().map(|r| r.mode).collect();
    let pts = &state.solution.response;
    // Impedance or apparent mass: N s/m and kg do not share one axis.
    let id = egui::Id::unique("impedance shows apparent mass");
    let mut mass = ui.data(|d| d.get_temp::<bool>(id)).unwrap_or(false);
    ui.horizontal(|ui| {
        ui.selectable_value(&mut mass, false, "impedance |Z|, N s/m");
        ui.selectable_value(&mut mass, true, "apparent mass |M|, kg");
    });
    ui.data_mut(|d| d.insert_temp(id, mass));
    let (spec, caption) = if mass {
        (
            figure::apparent_mass_plot(pts, &res),
            captions::apparent_mass(&state.origin, figure::BAND_HZ, &numbers),
        )
    } else {
        impedance_with_references(state, &res, &numbers)
    };
    show_spec(
        ui,
        "impedance",
        &spec,
        &caption,
        MarkerNames::Resonances,
        &res,
    );
}

/// The impedance plot with what the Fit tab asks for: the ISO band behind
/// it, the loaded data over it, and a fit not yet accepted as a dashed
/// curve.
fn impedance_with_references(
    state: &AppState,
    res: &[figure::Resonance],
    numbers: &[usize],
) -> (Plot, String) {
    let reference = ImpedanceReference {
        band: state.fit.show_band.then_some(state.fit.axis),
        data: state.fit.data.as_ref().map(|(name, d)| (name.as_str(), d)),
    };
    let mut spec = figure::impedance_plot_with(&state.solution.response, res, &reference);
    let band = (reference.band)
        .and_then(|axis| Some(compare(&state.solution.model, axis).ok()?.magnitude_count()));
    let mut caption = captions::impedance_with(
        &state.origin,
        figure::BAND_HZ,
        numbers,
        band,
        reference.data.map(|(name, _)| name),
    );
    if let Some((report, _)) = &state.fit_result
        && let Ok(fitted) = figure::response_points(&Model::new(report.params))
    {
        add_fit(
            &mut spec,
            figure::impedance_plot(&fitted, &[]),
            &mut caption,
        );
    }
    (spec, caption)
}

fn power(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal(|ui| {
        ui.label("time-averaged power per damper");
        power_basis_menu(ui, state);
    });
    let state = &*state;
    let res = resonances(state);
    let amplitude_m =
        (state.power_basis == PowerBasis::Displacement).then_some(state.power_amp_mm * 1e-3);
    let spec = figure::damper_power_plot(
        &state.solution.response,
        state.power_basis,
        amplitude_m,
        &res,
    );
    let numbers: Vec<usize> = res.iter().map(|r| r.mode).collect();
    let caption = match state.power_basis {
        PowerBasis::Acceleration => {
            captions::damper_power(&state.origin, figure::BAND_HZ, &numbers)
        }
        basis => format!(
            "Time-averaged power dissipated in each damper {} and their total (the power absorbed at the handle). Parameter set: {}.",
            basis_label(basis),
            state.origin
        ),
    };
    show_spec(
        ui,
        "damper power",
        &spec,
        &caption,
        MarkerNames::Resonances,
        &res,
    );
}

fn coordinates(ui: &mut egui::Ui, state: &AppState) {
    let Some(run) = &state.run else {
        return no_run(ui);
    };
    let mut spec = figure::trajectory_plot(&run.trajectory, &run.params);
    now_marker(&mut spec, state.anim.t_s);
    let caption = captions::trajectory(&state.origin, &run.spec);
    show_spec(ui, "q(t)", &spec, &caption, MarkerNames::Own, &[]);
}

fn energy(ui: &mut egui::Ui, state: &AppState) {
    let Some(run) = &state.run else {
        return no_run(ui);
    };
    let mut spec = figure::energy_plot(&run.trajectory);
    now_marker(&mut spec, state.anim.t_s);
    let caption = captions::energy(&state.origin, &run.spec);
    show_spec(ui, "energy", &spec, &caption, MarkerNames::Own, &[]);
}

/// The sweep plot tab.
pub fn show_sweep(
    ui: &mut egui::Ui,
    inputs: &mut SweepInputs,
    cache: &mut Option<SweepCache>,
    params: &Params,
    origin: &str,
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
                        (inputs.from, inputs.to) =
                            ends_around(key == ParamKey::ThetaEq, params.get(key));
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
    let spec = match figure::sweep_plot(sweep, params) {
        Ok(spec) => spec,
        Err(e) => {
            ui.colored_label(egui::Color32::from_rgb(230, 90, 90), e.to_string());
            return;
        }
    };
    let key = sweep.key;
    let (from, to) = (
        sweep.steps.first().map_or(inputs.from, |s| s.value),
        sweep.steps.last().map_or(inputs.to, |s| s.value),
    );
    let caption = captions::sweep(origin, key, from, to, params.get(key));
    show_spec(ui, "sweep", &spec, &caption, MarkerNames::Own, &[]);
}
