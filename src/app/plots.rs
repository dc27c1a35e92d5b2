//! The plots of the bottom panel (egui_plot): Bode magnitude and phase of
//! each coordinate, the driving-point impedance and the power per damper
//! on a logarithmic frequency axis with the resonances marked, and a
//! trajectory's q(t) and energy account.
//!
//! The resonances are the damped modes' natural frequencies
//! f_n = ω_n/2π = |λ|/2π, not the undamped ω: with the arm's damping
//! (ζ up to 0.81) the undamped frequency can sit where the response has no
//! peak at all. Overdamped modes (real λ) have no resonance and no marker.
//!
//! egui_plot has linear axes only, so log axes plot log10 of the value and
//! label the ticks with the value itself.

use std::f64::consts::TAU;

use egui::Color32;
use egui_plot::{
    GridMark, HoverPosition, Legend, Line, LineStyle, Plot, PlotPoints, Points, VLine,
};

use super::analyses::{SweepCache, SweepInputs, sweep};
use super::state::{AppState, PLOT_FROM_HZ, PLOT_TO_HZ, PlotTab};
use handarm::physics::model::{ELEMENT_NAMES, coord};
use handarm::physics::params::{ParamKey, Params};
use handarm::physics::response::{Point, PowerBasis};

/// Height of a plot, points (the bottom panel sizes to it).
pub const PLOT_HEIGHT: f32 = 230.0;

/// One colour per coordinate, damper, or energy term.
const COLOURS: [Color32; 7] = [
    Color32::from_rgb(31, 119, 180),
    Color32::from_rgb(255, 127, 14),
    Color32::from_rgb(44, 160, 44),
    Color32::from_rgb(214, 39, 40),
    Color32::from_rgb(148, 103, 189),
    Color32::from_rgb(140, 86, 75),
    Color32::from_rgb(90, 90, 90),
];

/// Shows the plot tab of `state`.
pub fn show(ui: &mut egui::Ui, state: &mut AppState) {
    match state.plot {
        PlotTab::Bode => bode(ui, state),
        PlotTab::Impedance => impedance(ui, state),
        PlotTab::Power => power(ui, state),
        PlotTab::Coordinates => coordinates(ui, state),
        PlotTab::Energy => energy(ui, state),
        PlotTab::Sweep => {
            let params = *state.params();
            show_sweep(ui, &mut state.sweep, &mut state.sweep_cache, &params);
        }
    }
}

fn log_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let v = 10f64.powf(mark.value);
    if (mark.value - mark.value.round()).abs() > 1e-9 {
        return String::new();
    }
    if (1e-2..1e4).contains(&v) {
        format!("{}", (v * 1e6).round() / 1e6)
    } else {
        format!("1e{}", mark.value.round())
    }
}

/// The legend entry of the resonance markers.
const RESONANCES: &str = "resonances: damped f_n = |λ|/2π";

/// A damped mode's resonance: its track number (1-based), f_n = |λ|/2π in
/// Hz, and ζ.
#[derive(Debug, Clone, Copy)]
struct Resonance {
    mode: usize,
    freq_hz: f64,
    zeta: f64,
}

/// The resonances of every oscillating damped mode inside the plotted
/// band, in track order; overdamped modes have none (a marker outside the
/// band would stretch the axis past the data).
fn resonances(state: &AppState) -> Vec<Resonance> {
    let s = &state.solution;
    s.damped_track
        .iter()
        .enumerate()
        .filter_map(|(n, &i)| {
            let d = &s.modes.damped[i];
            let zeta = d.zeta.filter(|_| !d.overdamped)?;
            let freq_hz = d.omega_n_rad_s / TAU;
            (PLOT_FROM_HZ..=PLOT_TO_HZ)
                .contains(&freq_hz)
                .then_some(Resonance {
                    mode: n + 1,
                    freq_hz,
                    zeta,
                })
        })
        .collect()
}

fn log_plot(id: &str, y_log: bool, marks: Vec<Resonance>) -> Plot<'static> {
    let plot = Plot::new(id.to_string())
        .legend(Legend::default().position(egui_plot::Corner::LeftBottom))
        .x_axis_formatter(log_label)
        .x_grid_spacer(egui_plot::log_grid_spacer(10))
        .x_axis_label("f Hz")
        .link_axis(egui::Id::unique("handarm frequency axis"), [true, false])
        .label_formatter(move |h| {
            let (name, p) = match h {
                HoverPosition::NearDataPoint {
                    plot_name,
                    position,
                    ..
                } => (*plot_name, position),
                HoverPosition::Elsewhere { position } => ("", position),
            };
            let f = 10f64.powf(p.x);
            // Within 1 % of a marker: which mode's resonance it is.
            let near = marks
                .iter()
                .find(|r| (r.freq_hz.log10() - p.x).abs() < 0.0043);
            let y = if y_log { 10f64.powf(p.y) } else { p.y };
            let mut text = match name {
                "" => format!("f = {f:.3} Hz\ny = {y:.4}"),
                _ => format!("{name}\nf = {f:.3} Hz\ny = {y:.4}"),
            };
            if let Some(r) = near {
                text += &format!(
                    "\nresonance of damped mode {}: f_n = |λ|/2π = {:.3} Hz, ζ = {:.3}",
                    r.mode, r.freq_hz, r.zeta
                );
            }
            Some(text)
        });
    if y_log {
        plot.y_axis_formatter(log_label)
            .y_grid_spacer(egui_plot::log_grid_spacer(10))
    } else {
        plot
    }
}

/// Dashed lines at the damped modes' natural frequencies f_n = |λ|/2π
/// (see the module docs). They share one name, so the legend has one entry
/// for them all.
fn mark_resonances(plot: &mut egui_plot::PlotUi<'_>, state: &AppState) {
    for r in resonances(state) {
        plot.vline(
            VLine::new(RESONANCES, r.freq_hz.log10())
                .style(LineStyle::dashed_loose())
                .color(Color32::from_gray(140))
                .width(1.0),
        );
    }
}

/// Phase in degrees, unwrapped along the sweep (no ±180° jumps).
fn unwrapped_deg(state: &AppState, f: impl Fn(&Point) -> f64) -> PlotPoints<'static> {
    let mut prev: Option<f64> = None;
    state
        .solution
        .response
        .iter()
        .map(|p| {
            let mut a = f(p).to_degrees();
            if let Some(q) = prev {
                a -= 360.0 * ((a - q) / 360.0).round();
            }
            prev = Some(a);
            [p.hz.log10(), a]
        })
        .collect::<Vec<_>>()
        .into()
}

/// Whether coordinate `c` moves at all (y3 does not at θ̃ = π/2: its
/// response is rounding noise).
fn moves(state: &AppState, c: usize) -> bool {
    let r = &state.solution.response;
    let peak = |c: usize| r.iter().map(|p| p.h[c].norm()).fold(0.0, f64::max);
    let largest = (0..4).map(peak).fold(0.0, f64::max);
    peak(c) > 1e-9 * largest.max(f64::MIN_POSITIVE)
}

fn log_points(state: &AppState, f: impl Fn(&Point) -> f64) -> PlotPoints<'static> {
    state
        .solution
        .response
        .iter()
        .filter_map(|p| {
            let v = f(p);
            (v > 0.0 && v.is_finite()).then(|| [p.hz.log10(), v.log10()])
        })
        .collect::<Vec<_>>()
        .into()
}

fn bode(ui: &mut egui::Ui, state: &AppState) {
    let height = PLOT_HEIGHT;
    ui.columns(2, |cols| {
        cols[0].label(
            "|H| per handle displacement (θ3: rad/m); x, along the forearm, is ISO 5349-1's z_h",
        );
        log_plot("bode magnitude", true, resonances(state))
            .height(height - 24.0)
            .show(&mut cols[0], |plot| {
                for c in (0..5).filter(|&c| moves(state, c)) {
                    plot.line(
                        Line::new(coord::NAMES[c], log_points(state, |p| p.h[c].norm()))
                            .color(COLOURS[c]),
                    );
                }
                mark_resonances(plot, state);
            });
        cols[1].label("phase of H, degrees (unwrapped)");
        log_plot("bode phase", false, resonances(state))
            .height(height - 24.0)
            .show(&mut cols[1], |plot| {
                for c in (0..5).filter(|&c| moves(state, c)) {
                    plot.line(
                        Line::new(coord::NAMES[c], unwrapped_deg(state, |p| p.h[c].arg()))
                            .color(COLOURS[c]),
                    );
                }
                mark_resonances(plot, state);
            });
    });
}

fn impedance(ui: &mut egui::Ui, state: &AppState) {
    let height = PLOT_HEIGHT;
    ui.columns(2, |cols| {
        cols[0].label("|Z| = |F/(iΩX0)| N s/m; |M| = |F/(−Ω²X0)| kg; along x = ISO 5349-1's z_h");
        log_plot("impedance magnitude", true, resonances(state))
            .height(height - 24.0)
            .show(&mut cols[0], |plot| {
                plot.line(
                    Line::new("|Z|", log_points(state, |p| p.impedance.norm())).color(COLOURS[0]),
                );
                plot.line(
                    Line::new(
                        "|apparent mass| kg",
                        log_points(state, |p| p.apparent_mass().norm()),
                    )
                    .color(COLOURS[1]),
                );
                mark_resonances(plot, state);
            });
        cols[1].label("arg Z, degrees");
        log_plot("impedance phase", false, resonances(state))
            .height(height - 24.0)
            .show(&mut cols[1], |plot| {
                plot.line(
                    Line::new("arg Z", unwrapped_deg(state, |p| p.impedance.arg()))
                        .color(COLOURS[0]),
                );
                mark_resonances(plot, state);
            });
    });
}

/// The power plot's basis in words, for its menu.
fn basis_label(basis: PowerBasis) -> &'static str {
    match basis {
        PowerBasis::Acceleration => "per unit handle acceleration, W/(m/s²)²",
        PowerBasis::Velocity => "per unit handle velocity, W/(m/s)²",
        PowerBasis::Displacement => "for a handle displacement amplitude, W",
    }
}

fn power(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal(|ui| {
        ui.label("time-averaged power per damper");
        egui::ComboBox::from_id_salt("power basis")
            .selected_text(basis_label(state.power_basis))
            .show_ui(ui, |ui| {
                for basis in PowerBasis::ALL {
                    ui.selectable_value(&mut state.power_basis, basis, basis_label(basis));
                }
            });
        if state.power_basis == PowerBasis::Displacement {
            ui.add(
                egui::DragValue::new(&mut state.power_amp_mm)
                    .range(1e-3..=10.0)
                    .speed(0.01)
                    .suffix(" mm"),
            );
        }
    });
    let state = &*state;
    // Per damper, per unit amplitude of the basis or for the displacement.
    let dampers = |p: &Point| match state.power_basis {
        PowerBasis::Displacement => p.damper_power_w(state.power_amp_mm * 1e-3),
        basis => p.damper_power_per(basis),
    };
    let absorbed = |p: &Point| match state.power_basis {
        PowerBasis::Displacement => p.absorbed_power_w(state.power_amp_mm * 1e-3),
        basis => p.absorbed_power_per(basis),
    };
    let height = PLOT_HEIGHT - 24.0;
    log_plot("damper power", true, resonances(state))
        .height(height)
        .show(ui, |plot| {
            let r = &state.solution.response;
            let total = r.iter().map(absorbed).fold(0.0, f64::max);
            for (e, name) in ELEMENT_NAMES.iter().enumerate() {
                // A damper that does not work (c5 at θ̃ = π/2) shows rounding noise.
                let peak = r.iter().map(|p| dampers(p)[e]).fold(0.0, f64::max);
                if peak <= 1e-9 * total {
                    continue;
                }
                plot.line(
                    Line::new(format!("c{name}"), log_points(state, |p| dampers(p)[e]))
                        .color(COLOURS[e]),
                );
            }
            plot.line(
                Line::new("total", log_points(state, absorbed))
                    .color(COLOURS[6])
                    .width(2.5),
            );
            mark_resonances(plot, state);
        });
}

fn no_run(ui: &mut egui::Ui) {
    ui.label(
        "No trajectory yet: choose an excitation in the Trajectory tab (right) and press Simulate.",
    );
}

fn time_plot(id: &str, y_label: &str) -> Plot<'static> {
    Plot::new(id.to_string())
        .legend(Legend::default())
        .x_axis_label("t s")
        .y_axis_label(y_label.to_string())
}

fn coordinates(ui: &mut egui::Ui, state: &AppState) {
    let Some(run) = &state.run else {
        return no_run(ui);
    };
    let tr = &run.trajectory;
    let theta_eq = run.params.theta_eq;
    let height = PLOT_HEIGHT;
    time_plot("q(t)", "mm (θ3 − θ̃ in mrad)")
        .height(height)
        .show(ui, |plot| {
            let series = |f: &dyn Fn(usize) -> f64| -> PlotPoints<'static> {
                (0..tr.t.len())
                    .map(|i| [tr.t[i], f(i)])
                    .collect::<Vec<_>>()
                    .into()
            };
            plot.line(Line::new("x0 (handle)", series(&|i| tr.x0[i] * 1e3)).color(COLOURS[6]));
            for c in 0..4 {
                plot.line(
                    Line::new(coord::NAMES[c], series(&|i| tr.q[i][c] * 1e3)).color(COLOURS[c]),
                );
            }
            plot.line(
                Line::new("θ3 − θ̃", series(&|i| (tr.q[i][4] - theta_eq) * 1e3)).color(COLOURS[4]),
            );
            plot.vline(VLine::new("now", state.anim.t_s).color(Color32::from_gray(120)));
        });
}

fn energy(ui: &mut egui::Ui, state: &AppState) {
    let Some(run) = &state.run else {
        return no_run(ui);
    };
    let tr = &run.trajectory;
    let e = &tr.energy;
    let height = PLOT_HEIGHT;
    time_plot("energy", "J").height(height).show(ui, |plot| {
        let series = |v: &[f64]| -> PlotPoints<'static> {
            tr.t.iter()
                .zip(v)
                .map(|(&t, &y)| [t, y])
                .collect::<Vec<_>>()
                .into()
        };
        plot.line(Line::new("kinetic T", series(&e.kinetic)).color(COLOURS[0]));
        plot.line(Line::new("potential V", series(&e.potential)).color(COLOURS[1]));
        plot.line(Line::new("dissipated", series(&e.dissipated)).color(COLOURS[2]));
        plot.line(Line::new("handle work", series(&e.input)).color(COLOURS[3]));
        let imbalance: Vec<f64> = (0..tr.t.len()).map(|i| e.imbalance(i)).collect();
        plot.line(Line::new("T + V + E_diss − W − E0", series(&imbalance)).color(COLOURS[6]));
        plot.vline(VLine::new("now", state.anim.t_s).color(Color32::from_gray(120)));
    });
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
        .height(PLOT_HEIGHT - 24.0)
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
    use handarm::physics::params::Params;

    #[test]
    fn resonances_sit_at_the_damped_natural_frequencies() {
        let state = AppState::new(Params::preset("report").expect("report"), "report");
        let f: Vec<f64> = resonances(&state).iter().map(|r| r.freq_hz).collect();
        // `handarm-headless modes`: f_n of the damped modes, not the
        // undamped 16.600, 22.027, 105.473, 122.597, 221.426 Hz.
        let want = [17.117, 22.027, 104.093, 124.926, 213.517];
        assert_eq!(f.len(), want.len());
        for (got, want) in f.iter().zip(want) {
            assert!((got - want).abs() < 5e-4, "{got} vs {want}");
        }
    }

    #[test]
    fn overdamped_modes_have_no_resonance() {
        let mut v = Params::preset("report").expect("report").values();
        // A palm damper this strong leaves the palm mode overdamped.
        v.set(handarm::physics::params::ParamKey::C1, 2e4);
        let state = AppState::new(Params::new(v).expect("valid"), "strong c1");
        let modes = &state.solution.modes;
        let oscillating = modes.damped.iter().filter(|d| !d.overdamped).count();
        assert!(oscillating < modes.damped.len(), "some mode is overdamped");
        assert_eq!(resonances(&state).len(), oscillating);
    }
}
