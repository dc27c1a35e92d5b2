//! The bottom panel's plots of the model shown, drawn from the library's
//! plot specs
//! ([`handarm::draw::figure::model`]), the ones `handarm-headless figures`
//! writes: Bode of the chosen coordinate, the impedance with the ISO band,
//! the fit and the data (or the apparent mass, or each group's share of
//! the impedance), the power per damper or per group, a run's q(t) and
//! energy account, and the mode sweep over any of the model's keys.

use egui::Color32;

use super::analyses::{SweepInputs, sweep};
use super::plot_common::{
    MarkerNames, add_fit, basis_label, no_run, now_marker, power_basis_menu, resonances, show_spec,
};
use super::session::Session;
use super::state::{AppState, PlotTab};
use handarm::draw::figure::captions;
use handarm::draw::figure::model::{
    PowerUnit, apparent_mass_plot, bode_plot, carrying_group_names, damper_power_plot_in,
    group_power_plot_in, impedance_plot, impedance_shares_plot, moving_coords, ratio_unit,
    response_points, trajectory_plot,
};
use handarm::draw::figure::plot::Plot;
use handarm::draw::figure::{self, BAND_HZ, ImpedanceReference, Resonance};
use handarm::hav::iso10068::compare;
use handarm::physics::network::linear::Linear;
use handarm::physics::response::PowerBasis;

const ERROR: Color32 = Color32::from_rgb(230, 90, 90);

/// Shows the plot tab of the model in `state`.
pub fn show(ui: &mut egui::Ui, state: &mut AppState) {
    let res = resonances(state);
    match state.plot {
        PlotTab::Bode => bode(ui, state, &res),
        PlotTab::Impedance => impedance(ui, state, &res),
        PlotTab::Power => power(ui, state, &res),
        PlotTab::Coordinates => coordinates(ui, state),
        PlotTab::Energy => energy(ui, state),
        PlotTab::Sweep => {
            let origin = state.origin.clone();
            show_sweep(ui, &mut state.session, &origin);
        }
    }
}

fn numbers(res: &[Resonance]) -> Vec<usize> {
    res.iter().map(|r| r.mode).collect()
}

/// A choice kept in egui's memory from frame to frame.
fn remembered<T: Clone + Send + Sync + 'static>(ui: &egui::Ui, what: &str, default: T) -> T {
    let id = egui::Id::unique(("handarm network plot", what));
    ui.data(|d| d.get_temp::<T>(id)).unwrap_or(default)
}

fn remember<T: Clone + Send + Sync + 'static>(ui: &egui::Ui, what: &str, value: T) {
    let id = egui::Id::unique(("handarm network plot", what));
    ui.data_mut(|d| d.insert_temp(id, value));
}

fn bode(ui: &mut egui::Ui, state: &AppState, res: &[Resonance]) {
    let net = &state.session;
    let lin = &net.solution.lin;
    let pts = &net.solution.response;
    let moving = moving_coords(lin, pts);
    let Some(&first) = moving.first() else {
        ui.label("No coordinate moves with the handle.");
        return;
    };
    let mut c = remembered(ui, "bode coordinate", first);
    if c >= lin.dof() {
        c = first;
    }
    ui.horizontal(|ui| {
        ui.label("coordinate");
        egui::ComboBox::from_id_salt("bode coordinate")
            .selected_text(&lin.coordinates[c].name)
            .show_ui(ui, |ui| {
                for &m in &moving {
                    ui.selectable_value(&mut c, m, &lin.coordinates[m].name);
                }
            });
    });
    remember(ui, "bode coordinate", c);
    let spec = bode_plot(lin, pts, c, res);
    let name = &lin.coordinates[c].name;
    let caption = captions::bode(
        &state.origin,
        name,
        ratio_unit(lin, c),
        BAND_HZ,
        &numbers(res),
    );
    show_spec(ui, "bode", &spec, &caption, MarkerNames::Resonances, res);
}

/// What the impedance tab shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ImpedanceView {
    Impedance,
    Shares,
    ApparentMass,
}

fn impedance(ui: &mut egui::Ui, state: &AppState, res: &[Resonance]) {
    let net = &state.session;
    let mut view = remembered(ui, "impedance view", ImpedanceView::Impedance);
    ui.horizontal(|ui| {
        ui.selectable_value(&mut view, ImpedanceView::Impedance, "impedance |Z|, N s/m");
        ui.selectable_value(&mut view, ImpedanceView::Shares, "shares by group");
        ui.selectable_value(
            &mut view,
            ImpedanceView::ApparentMass,
            "apparent mass |M|, kg",
        );
    });
    remember(ui, "impedance view", view);
    let lin = &net.solution.lin;
    let pts = &net.solution.response;
    let n = numbers(res);
    let (spec, caption) = match view {
        ImpedanceView::Impedance => impedance_with_references(state, net, res),
        ImpedanceView::Shares => (
            impedance_shares_plot(lin, pts, res),
            captions::impedance_shares(&state.origin, &carrying_group_names(lin, pts), BAND_HZ, &n),
        ),
        ImpedanceView::ApparentMass => (
            apparent_mass_plot(pts, res),
            captions::apparent_mass(&state.origin, BAND_HZ, &n),
        ),
    };
    show_spec(
        ui,
        "impedance",
        &spec,
        &caption,
        MarkerNames::Resonances,
        res,
    );
}

/// The impedance with the ISO band, the loaded data, and a fit not yet
/// applied dashed.
fn impedance_with_references(state: &AppState, net: &Session, res: &[Resonance]) -> (Plot, String) {
    let lin = &net.solution.lin;
    let reference = ImpedanceReference {
        band: state.fit.show_band.then_some(state.fit.axis),
        data: state.fit.data.as_ref().map(|(name, d)| (name.as_str(), d)),
    };
    let mut spec = impedance_plot(&net.solution.response, res, &reference);
    let band = (reference.band).and_then(|axis| Some(compare(lin, axis).ok()?.magnitude_count()));
    let mut caption = captions::impedance_with(
        &state.origin,
        BAND_HZ,
        &numbers(res),
        band,
        reference.data.map(|(name, _)| name),
    );
    if let Some((report, _)) = &net.fit_result
        && let Ok(fitted) = response_points(&Linear::new(&report.params))
    {
        let fit = impedance_plot(&fitted, &[], &ImpedanceReference::default());
        add_fit(&mut spec, fit, &mut caption);
    }
    (spec, caption)
}

fn power(ui: &mut egui::Ui, state: &mut AppState, res: &[Resonance]) {
    let mut groups = remembered(ui, "power by group", true);
    ui.horizontal(|ui| {
        ui.label("time-averaged power");
        ui.selectable_value(&mut groups, true, "per group");
        ui.selectable_value(&mut groups, false, "per damper");
        power_basis_menu(ui, state);
    });
    remember(ui, "power by group", groups);
    let net = &state.session;
    let unit = PowerUnit {
        basis: state.power_basis,
        amplitude_m: (state.power_basis == PowerBasis::Displacement)
            .then_some(state.power_amp_mm * 1e-3),
    };
    let lin = &net.solution.lin;
    let pts = &net.solution.response;
    let n = numbers(res);
    let (spec, caption) = if groups {
        (
            group_power_plot_in(lin, pts, unit, res),
            captions::group_power(&state.origin, &lin.groups, BAND_HZ, &n),
        )
    } else {
        (
            damper_power_plot_in(lin, pts, unit, res),
            captions::damper_power(&state.origin, BAND_HZ, &n),
        )
    };
    let caption = match unit.basis {
        PowerBasis::Acceleration => caption,
        _ => format!("{caption} Here {}.", basis_label(unit.basis)),
    };
    show_spec(ui, "power", &spec, &caption, MarkerNames::Resonances, res);
}

fn coordinates(ui: &mut egui::Ui, state: &AppState) {
    let Some(run) = state.session.run.as_ref() else {
        return no_run(ui);
    };
    let mut spec = trajectory_plot(&run.lin, &run.trajectory);
    now_marker(&mut spec, state.anim.t_s);
    let angles = spec.panels.len() > 1;
    let caption = captions::trajectory(&state.origin, &run.spec, angles);
    show_spec(ui, "q(t)", &spec, &caption, MarkerNames::Own, &[]);
}

fn energy(ui: &mut egui::Ui, state: &AppState) {
    let Some(run) = state.session.run.as_ref() else {
        return no_run(ui);
    };
    let mut spec = figure::energy_account_plot(&run.trajectory.t, &run.trajectory.energy);
    now_marker(&mut spec, state.anim.t_s);
    let caption = captions::energy(&state.origin, &run.spec);
    show_spec(ui, "energy", &spec, &caption, MarkerNames::Own, &[]);
}

/// The sweep tab on a network: any of its keys.
fn show_sweep(ui: &mut egui::Ui, net: &mut Session, origin: &str) {
    let network = net.network().clone();
    let keys = net.keys().to_vec();
    let inputs = &mut net.sweep;
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt("net sweep key")
            .selected_text(network.key_name(inputs.key))
            .show_ui(ui, |ui| {
                for &key in &keys {
                    if ui
                        .selectable_label(inputs.key == key, network.key_name(key))
                        .clicked()
                    {
                        *inputs = SweepInputs::around(&network, key);
                    }
                }
            });
        range_inputs(ui, inputs);
    });
    let key = inputs.key;
    let inputs = *inputs;
    let sweep = match sweep(&mut net.sweep_cache, &inputs, &network) {
        Ok(s) => s,
        Err(e) => {
            ui.colored_label(ERROR, e);
            return;
        }
    };
    let spec = match figure::sweep_plot(sweep, &network) {
        Ok(spec) => spec,
        Err(e) => {
            ui.colored_label(ERROR, e.to_string());
            return;
        }
    };
    let (from, to) = (
        sweep.steps.first().map_or(inputs.from, |s| s.value),
        sweep.steps.last().map_or(inputs.to, |s| s.value),
    );
    let name = network.key_name(key);
    let caption = captions::sweep(
        origin,
        (&name, key.field.description(), key.field.unit()),
        from,
        to,
        network.get(key),
    );
    show_spec(ui, "sweep", &spec, &caption, MarkerNames::Own, &[]);
}

/// From, to, points and spacing of a sweep.
fn range_inputs(ui: &mut egui::Ui, inputs: &mut SweepInputs) {
    ui.label("from");
    let speed = inputs.from.abs().max(1e-3) * 0.01;
    ui.add(egui::DragValue::new(&mut inputs.from).speed(speed));
    ui.label("to");
    let speed = inputs.to.abs().max(1e-3) * 0.01;
    ui.add(egui::DragValue::new(&mut inputs.to).speed(speed));
    ui.label(inputs.key.field.unit());
    ui.add(
        egui::DragValue::new(&mut inputs.points)
            .range(2..=400)
            .suffix(" points"),
    );
    ui.checkbox(&mut inputs.log, "log");
}
