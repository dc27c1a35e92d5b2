//! What every plot tab draws through, the model's ([`super::plots`]) and
//! the Glove tab's: the one
//! egui_plot adapter of the library's plot specs
//! ([`handarm::draw::figure::plot::Plot`]: panels side by side, log axes,
//! series, dashed markers, the hover readout), and what the tabs share
//! (the resonance markers, the power basis menu, a fit not yet applied,
//! a run's "now" marker). It imports no tab module: the tabs import from
//! here, one way.
//!
//! The resonances are the damped modes' natural frequencies
//! f_n = ω_n/2π = |λ|/2π, not the undamped ω: with the arm's damping
//! (ζ up to 0.81) the undamped frequency can sit where the response has no
//! peak at all. Overdamped modes (real λ) have no resonance and no marker.
//!
//! egui_plot has linear axes only, so log axes plot log10 of the value and
//! label the ticks with the value itself.

use egui::Color32;
use egui_plot::{GridMark, HoverPosition, Legend, Line, LineStyle, PlotPoints, Points, VLine};

use super::shared::{PLOT_FROM_HZ, PLOT_TO_HZ};
use super::state::AppState;
use handarm::draw::figure;
use handarm::draw::figure::plot::{Marker, Plot, Style};
use handarm::draw::number::{fixed, places};
use handarm::draw::scene::Rgba;
use handarm::physics::response::PowerBasis;

/// Height of a plot, points (the bottom panel sizes to it).
pub const PLOT_HEIGHT: f32 = 230.0;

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

/// The resonances of every oscillating damped mode inside the plotted
/// band, numbered by track (the explorer's mode numbers); overdamped
/// modes have none (a marker outside the band would stretch the axis past
/// the data).
pub(super) fn resonances(state: &AppState) -> Vec<figure::Resonance> {
    state.resonances([PLOT_FROM_HZ, PLOT_TO_HZ])
}

fn colour(c: Rgba) -> Color32 {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgba_unmultiplied(b(c[0]), b(c[1]), b(c[2]), b(c[3]))
}

/// How the vertical markers of a spec are named in the legend: one entry
/// for all resonances, or each marker by its own label.
#[derive(Debug, Clone, Copy)]
pub(super) enum MarkerNames {
    Resonances,
    Own,
}

/// The hover text of a frequency plot: the point, and which resonance it
/// is near.
fn frequency_hover(h: &HoverPosition, y_log: bool, marks: &[figure::Resonance]) -> Option<String> {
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
    let reading = format!("f = {} Hz\ny = {}", fixed(f, 3), places(y, 4));
    let mut text = match name {
        "" => reading,
        _ => format!("{name}\n{reading}"),
    };
    if let Some(r) = near {
        text += &format!(
            "\nresonance of damped mode {}: f_n = |λ|/2π = {} Hz, ζ = {}",
            r.mode,
            fixed(r.freq_hz, 3),
            fixed(r.zeta, 3)
        );
    }
    Some(text)
}

/// One panel of a library plot spec as an egui_plot plot: log axes as
/// log10, series by their own names and colours, markers dashed.
fn panel_plot<'a>(
    id: &str,
    spec: &Plot,
    i: usize,
    marks: &[figure::Resonance],
) -> egui_plot::Plot<'a> {
    let panel = &spec.panels[i];
    let mut plot = egui_plot::Plot::new(format!("{id} {i}"))
        .legend(Legend::default().position(egui_plot::Corner::LeftBottom))
        .x_axis_label(spec.x_label.clone())
        .y_axis_label(panel.y_label.clone())
        .link_axis(egui::Id::unique(("handarm x axis", id)), [true, false]);
    let tx = |x: f64| if spec.x_log { x.log10() } else { x };
    if let Some([a, b]) = spec.x_range {
        plot = plot.include_x(tx(a)).include_x(tx(b));
    }
    if spec.x_log {
        let marks = marks.to_vec();
        let y_log = panel.y_log;
        plot = plot
            .x_axis_formatter(log_label)
            .x_grid_spacer(egui_plot::log_grid_spacer(10))
            .label_formatter(move |h| frequency_hover(h, y_log, &marks));
    }
    if panel.y_log {
        plot = plot
            .y_axis_formatter(log_label)
            .y_grid_spacer(egui_plot::log_grid_spacer(10));
    }
    plot
}

/// Draws panel `i` of `spec` into `ui`, `height` high.
fn show_panel(
    ui: &mut egui::Ui,
    id: &str,
    spec: &Plot,
    i: usize,
    height: f32,
    names: MarkerNames,
    marks: &[figure::Resonance],
) {
    let panel = &spec.panels[i];
    let tx = |x: f64| if spec.x_log { x.log10() } else { x };
    let ty = |y: f64| if panel.y_log { y.log10() } else { y };
    let drawable = |p: &[f64; 2]| {
        p[0].is_finite()
            && p[1].is_finite()
            && (!spec.x_log || p[0] > 0.0)
            && (!panel.y_log || p[1] > 0.0)
    };
    panel_plot(id, spec, i, marks)
        .height(height)
        .show(ui, |pui| {
            for s in &panel.series {
                let pts: Vec<[f64; 2]> = s
                    .points
                    .iter()
                    .filter(|p| drawable(p))
                    .map(|p| [tx(p[0]), ty(p[1])])
                    .collect();
                let pts: PlotPoints = pts.into();
                let c = colour(s.color);
                match s.style {
                    Style::Line => pui.line(Line::new(s.label.clone(), pts).color(c)),
                    Style::Dashed => pui.line(
                        Line::new(s.label.clone(), pts)
                            .color(c)
                            .style(LineStyle::dashed_loose()),
                    ),
                    Style::Markers => {
                        pui.points(Points::new(s.label.clone(), pts).color(c).radius(2.5))
                    }
                }
            }
            for m in &spec.markers {
                let name = match names {
                    MarkerNames::Resonances => RESONANCES.to_owned(),
                    MarkerNames::Own => m.label.clone(),
                };
                pui.vline(
                    VLine::new(name, tx(m.x))
                        .style(LineStyle::dashed_loose())
                        .color(colour(m.color))
                        .width(1.0),
                );
            }
        });
}

/// A library plot spec with its caption: the panels side by side (the
/// bottom panel is short), x axes linked.
pub(super) fn show_spec(
    ui: &mut egui::Ui,
    id: &str,
    spec: &Plot,
    caption: &str,
    names: MarkerNames,
    marks: &[figure::Resonance],
) {
    ui.small(caption);
    let height = PLOT_HEIGHT - 30.0;
    let n = spec.panels.len();
    if n <= 1 {
        if n == 1 {
            show_panel(ui, id, spec, 0, height, names, marks);
        }
        return;
    }
    ui.columns(n, |cols| {
        for (i, col) in cols.iter_mut().enumerate() {
            show_panel(col, id, spec, i, height, names, marks);
        }
    });
}

/// A fit not yet applied over `spec`: `fit`'s curves dashed in red, the
/// caption saying so.
pub(super) fn add_fit(spec: &mut Plot, fit: Plot, caption: &mut String) {
    for (panel, fit_panel) in spec.panels.iter_mut().zip(fit.panels) {
        for mut s in fit_panel.series {
            s.style = Style::Dashed;
            s.color = FIT_COLOUR;
            s.label = if panel.y_log {
                "fit (not applied)".to_owned()
            } else {
                String::new()
            };
            panel.series.push(s);
        }
    }
    *caption += " Dashed: the last fit, not yet applied (Fit tab: Accept).";
}

/// The colour of a fitted curve not yet applied.
const FIT_COLOUR: Rgba = [0.84, 0.15, 0.16, 1.0];

/// The power plot's basis in words, for its menu.
pub(super) fn basis_label(basis: PowerBasis) -> &'static str {
    match basis {
        PowerBasis::Acceleration => "per unit handle acceleration, W/(m/s²)²",
        PowerBasis::Velocity => "per unit handle velocity, W/(m/s)²",
        PowerBasis::Displacement => "for a handle displacement amplitude, W",
    }
}

/// The power plot's basis menu and amplitude.
pub(super) fn power_basis_menu(ui: &mut egui::Ui, state: &mut AppState) {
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
}

pub(super) fn no_run(ui: &mut egui::Ui) {
    ui.label(
        "No trajectory yet: choose an excitation in the Trajectory tab (right) and press Simulate.",
    );
}

/// The animation's current time as a marker.
pub(super) fn now_marker(spec: &mut Plot, t_s: f64) {
    spec.markers.push(Marker {
        x: t_s,
        label: "now".to_owned(),
        color: [0.47, 0.47, 0.47, 1.0],
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use handarm::physics::params::Params;

    #[test]
    fn resonances_sit_at_the_damped_natural_frequencies() {
        let state = AppState::of_params(Params::preset("report").expect("report"), "report");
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
        let state = AppState::of_params(Params::new(v).expect("valid"), "strong c1");
        let modes = &state.session.solution.modes;
        let oscillating = modes.damped.iter().filter(|d| !d.overdamped).count();
        assert!(oscillating < modes.damped.len(), "some mode is overdamped");
        assert_eq!(resonances(&state).len(), oscillating);
    }
}
