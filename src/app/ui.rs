//! The explorer's panels, drawn each frame from [`AppState`] with egui:
//! the top bar (presets, parameter files, export, messages), the parameter
//! panel (left), modes, animation and trajectory (right), the plots
//! (bottom) and the linkage view (centre).
//!
//! Panels change the state directly; what needs the GPU (exports) comes
//! back as [`UiActions`] for the window loop to carry out.

use egui::{Color32, RichText};

use super::plots;
use super::shared::ParamField;
use super::state::{AppState, ExcitationKind, Extras, Level, PlotTab, SimInputs, Source};
use handarm::draw::number::{Digits, cell, fixed, places, sci};
use handarm::draw::scene::animate::ModeMotion;
use handarm::physics::network::builtin;
use handarm::physics::network::{Field, Key, Network, Part};

/// State of the UI itself (not of the model).
#[derive(Debug, Clone)]
pub struct Chrome {
    /// Path of the still exports (its extension follows the format saved).
    pub still_path: String,
    /// Path of the GIF export.
    pub gif_path: String,
    /// Frames of an exported GIF.
    pub gif_frames: usize,
    /// Size of exports, px.
    pub export_size: [u32; 2],
    /// Progress of a running GIF export, 0..1.
    pub gif_progress: Option<f64>,
    /// A line of frame statistics for the status bar.
    pub frame_stats: String,
    /// The right panel's tab: modes or trajectory.
    pub right_tab: RightTab,
}

/// Tabs of the right panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RightTab {
    /// Modes table and animation.
    Modes,
    /// Trajectory runs.
    Trajectory,
    /// Daily exposure and what it does to the arm.
    Exposure,
    /// The ISO 10068 band and parameter identification.
    Fit,
    /// A glove (ISO 10819).
    Glove,
}

impl Default for Chrome {
    fn default() -> Chrome {
        Chrome {
            still_path: "handarm-view.png".to_string(),
            gif_path: "handarm.gif".to_string(),
            gif_frames: 48,
            export_size: [800, 600],
            gif_progress: None,
            frame_stats: String::new(),
            right_tab: RightTab::Modes,
        }
    }
}

/// The formats of a still export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StillFormat {
    /// Raster, through the GPU renderer.
    Png,
    /// Vector.
    Svg,
    /// Vector, DejaVu Sans embedded.
    Pdf,
}

impl StillFormat {
    /// The file extension and button label.
    pub fn extension(self) -> &'static str {
        match self {
            StillFormat::Png => "png",
            StillFormat::Svg => "svg",
            StillFormat::Pdf => "pdf",
        }
    }
}

/// What the panels asked for this frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UiActions {
    /// The view's rectangle, points.
    pub view_rect: Option<egui::Rect>,
    /// Save the current view as a still in this format.
    pub export_still: Option<StillFormat>,
    /// Export the current mode or trajectory as a GIF.
    pub export_gif: bool,
    /// The state changed in a way the next frame must show.
    pub changed: bool,
}

const ERROR: Color32 = Color32::from_rgb(220, 60, 50);

/// Draws every panel.
pub fn draw(
    ui: &mut egui::Ui,
    state: &mut AppState,
    chrome: &mut Chrome,
    view_texture: egui::TextureId,
) -> UiActions {
    let mut out = UiActions::default();
    keys(ui.ctx(), state, &mut out);
    egui::Panel::top("top bar").show(ui, |ui| top_bar(ui, state, chrome, &mut out));
    egui::Panel::bottom("plots")
        .resizable(false)
        .show(ui, |ui| {
            ui.horizontal(|ui| {
                for tab in PlotTab::ALL {
                    ui.selectable_value(&mut state.plot, tab, tab.label());
                }
            });
            plots::show(ui, state);
        });
    egui::Panel::left("parameters")
        .default_size(360.0)
        .min_size(350.0)
        .resizable(true)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| parameters(ui, state, &mut out));
        });
    // Its width is the user's: content wraps rather than widening it (a
    // fit's notes once pushed it over the linkage view).
    egui::Panel::right("modes and trajectory")
        .default_size(380.0)
        .size_range(300.0..=560.0)
        .resizable(true)
        .show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut chrome.right_tab, RightTab::Modes, "Modes");
                ui.selectable_value(&mut chrome.right_tab, RightTab::Trajectory, "Trajectory");
                ui.selectable_value(&mut chrome.right_tab, RightTab::Exposure, "Exposure");
                ui.selectable_value(&mut chrome.right_tab, RightTab::Fit, "Fit");
                ui.selectable_value(&mut chrome.right_tab, RightTab::Glove, "Glove");
            });
            ui.separator();
            egui::ScrollArea::vertical().show(ui, |ui| match chrome.right_tab {
                RightTab::Modes => {
                    modes(ui, state, &mut out);
                    ui.separator();
                    animation(ui, state, &mut out);
                }
                RightTab::Trajectory => {
                    trajectory(ui, state, &mut out);
                    ui.separator();
                    animation(ui, state, &mut out);
                }
                RightTab::Exposure => super::hav::show_exposure(ui, state),
                RightTab::Fit => out.changed |= super::fit_panel::show(ui, state),
                RightTab::Glove => out.changed |= super::glove_panel::show(ui, state),
            });
        });
    egui::CentralPanel::no_frame().show(ui, |ui| view(ui, state, view_texture, &mut out));
    out
}

fn keys(ctx: &egui::Context, state: &mut AppState, out: &mut UiActions) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    let keys = [
        egui::Key::Num1,
        egui::Key::Num2,
        egui::Key::Num3,
        egui::Key::Num4,
        egui::Key::Num5,
        egui::Key::Num6,
        egui::Key::Num7,
        egui::Key::Num8,
        egui::Key::Num9,
    ];
    ctx.input(|i| {
        for (n, key) in keys.iter().enumerate() {
            if i.key_pressed(*key) {
                state.select_mode(n);
                out.changed = true;
            }
        }
        if i.key_pressed(egui::Key::Space) {
            state.anim.playing = !state.anim.playing;
            out.changed = true;
        }
    });
}

fn top_bar(ui: &mut egui::Ui, state: &mut AppState, chrome: &mut Chrome, out: &mut UiActions) {
    ui.horizontal(|ui| {
        ui.strong("handarm");
        ui.separator();
        model_picker(ui, state, out);
        ui.separator();
        ui.label("File:");
        ui.add(egui::TextEdit::singleline(&mut state.file_path).desired_width(160.0));
        if ui
            .button("Load model")
            .on_hover_text("a model file (docs/models.md)")
            .clicked()
        {
            let p = state.file_path();
            state.load_model_file(&p);
            out.changed = true;
        }
        if ui
            .button("Save model")
            .on_hover_text("the model in use as a model file, written atomically")
            .clicked()
        {
            let p = state.file_path();
            state.save_model_file(&p);
        }
        if state.session.network().as_seed().is_some() {
            if ui
                .button("Load params")
                .on_hover_text("a seed-arm parameter file (m1 … theta_eq)")
                .clicked()
            {
                let p = state.file_path();
                state.load_file(&p);
                out.changed = true;
            }
            if ui.button("Save params").clicked() {
                let p = state.file_path();
                state.save_file(&p);
            }
        }
        ui.separator();
        ui.add(egui::TextEdit::singleline(&mut chrome.still_path).desired_width(110.0));
        ui.label("Save");
        for (format, label) in [
            (StillFormat::Png, "PNG"),
            (StillFormat::Svg, "SVG"),
            (StillFormat::Pdf, "PDF"),
        ] {
            if ui.button(label).clicked() {
                out.export_still = Some(format);
            }
        }
        ui.add(egui::TextEdit::singleline(&mut chrome.gif_path).desired_width(90.0));
        match chrome.gif_progress {
            Some(f) => {
                ui.add(egui::ProgressBar::new(f as f32).desired_width(80.0));
            }
            None => {
                if ui.button("Save GIF").clicked() {
                    out.export_gif = true;
                }
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label(
            RichText::new(format!(
                "{} · solve {} µs · {}",
                state.origin,
                fixed(state.solve_s() * 1e6, 0),
                chrome.frame_stats
            ))
            .small(),
        );
        if let Some(m) = state.messages.last() {
            ui.separator();
            let color = match m.level {
                Level::Info => ui.visuals().text_color(),
                Level::Error => ERROR,
            };
            ui.label(RichText::new(&m.text).color(color).small());
        }
    });
}

/// The built-in models and their presets, as a menu.
fn model_picker(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    ui.label("Model:");
    egui::ComboBox::from_id_salt("model picker")
        .selected_text(&state.origin)
        .width(200.0)
        .show_ui(ui, |ui| {
            for model in builtin::MODELS {
                ui.label(RichText::new(model.name).strong())
                    .on_hover_text(model.description);
                for &preset in model.presets {
                    if ui.selectable_label(false, format!("   {preset}")).clicked() {
                        state.load_preset(preset);
                        out.changed = true;
                    }
                }
            }
        });
}

fn parameters(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    ui.heading("Parameters");
    ui.label(RichText::new("SI units; Enter applies a typed value").small());
    model_parameters(ui, state, out);
}

/// The model's parameters, grouped by part: its bodies, its link, its
/// elements, its rigid masses.
fn model_parameters(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    let net = &state.session;
    let network = net.network().clone();
    let keys = net.keys().to_vec();
    let part_of = |p: Part| match p {
        Part::Body(i) => (
            "Bodies",
            format!(
                "{} (group {})",
                network.bodies()[i].name,
                network.bodies()[i].group
            ),
        ),
        Part::Link(i) => ("Link", network.links()[i].name.clone()),
        Part::Element(i) => {
            let e = &network.elements()[i];
            let [a, b] = e.between;
            let ends = format!("{} – {}", network.node_name(a), network.node_name(b));
            (
                "Elements",
                format!("{} ({ends}, group {})", e.name, e.group),
            )
        }
        Part::Rigid(i) => (
            "Rigid masses",
            format!(
                "{} (group {})",
                network.rigids()[i].name,
                network.rigids()[i].group
            ),
        ),
    };
    let mut section = "";
    let mut part = None;
    let mut grid_keys: Vec<Vec<Key>> = Vec::new();
    let mut heads: Vec<(bool, String, String)> = Vec::new();
    for &key in &keys {
        let (sec, name) = part_of(key.part);
        if part != Some(key.part) {
            heads.push((sec != section, sec.to_owned(), name));
            grid_keys.push(Vec::new());
            section = sec;
            part = Some(key.part);
        }
        if let Some(last) = grid_keys.last_mut() {
            last.push(key);
        }
    }
    for ((new_section, sec, name), keys) in heads.into_iter().zip(grid_keys) {
        if new_section {
            ui.separator();
            ui.strong(sec);
        }
        ui.label(RichText::new(name).small());
        egui::Grid::new(("net parameter grid", keys[0].part))
            .num_columns(4)
            .spacing([6.0, 2.0])
            .show(ui, |ui| {
                for key in keys {
                    key_row(ui, state, &network, key, out);
                }
            });
    }
}

fn key_row(
    ui: &mut egui::Ui,
    state: &mut AppState,
    network: &Network,
    key: Key,
    out: &mut UiActions,
) {
    let r = key.field.range();
    let value = network.get(key);
    let unit = if key.field == Field::RestAngle {
        format!("rad ({}°)", fixed(value.to_degrees(), 1))
    } else {
        key.field.unit().to_owned()
    };
    let row = Row {
        name: key.field.name().to_owned(),
        description: format!("{}: {}", network.key_name(key), key.field.description()),
        unit,
        range: (
            if r.zero_allowed { 0.0 } else { r.min },
            r.max,
            key.field != Field::RestAngle,
            r.min,
        ),
        value,
    };
    match value_row(ui, &row, state.session.field(key)) {
        Edit::None => {}
        Edit::Slider(v) => {
            state.set_value(key, v);
            out.changed = true;
        }
        Edit::Text(text) => state.session.edit_text(key, &text),
        Edit::Commit => out.changed |= state.commit_text(key),
    }
    error_row(ui, state.session.field(key));
}

/// What a parameter row shows.
struct Row {
    name: String,
    description: String,
    unit: String,
    /// Slider's low and high ends, log scale, smallest positive value.
    range: (f64, f64, bool, f64),
    value: f64,
}

/// What the user did to a parameter row.
enum Edit {
    None,
    Slider(f64),
    Text(String),
    Commit,
}

/// One parameter's grid row: name, slider, typed value (red when it
/// breaks a rule), unit.
fn value_row(ui: &mut egui::Ui, row: &Row, field: &ParamField) -> Edit {
    let mut edit = Edit::None;
    ui.label(&row.name).on_hover_text(&row.description);
    let (lo, hi, log, smallest) = row.range;
    let mut v = row.value;
    let slider = egui::Slider::new(&mut v, lo..=hi)
        .logarithmic(log)
        .smallest_positive(smallest)
        .show_value(false)
        .clamping(egui::SliderClamping::Never);
    if ui.add_sized([96.0, 18.0], slider).changed() {
        edit = Edit::Slider(v);
    }
    let mut text = field.text.clone();
    let text_edit = egui::TextEdit::singleline(&mut text)
        .desired_width(104.0)
        .text_color_opt(field.error.as_ref().map(|_| ERROR));
    let response = ui
        .add_sized([100.0, 18.0], text_edit)
        .on_hover_text(&row.description);
    if response.changed() {
        edit = Edit::Text(text);
    }
    let enter = ui.input(|i| i.key_pressed(egui::Key::Enter));
    if response.lost_focus() || (response.has_focus() && enter) {
        edit = Edit::Commit;
    }
    ui.label(&row.unit);
    ui.end_row();
    edit
}

/// A field's error under its row.
fn error_row(ui: &mut egui::Ui, field: &ParamField) {
    if let Some(e) = &field.error {
        ui.label("");
        ui.label(RichText::new(e).color(ERROR).small());
        ui.end_row();
    }
}

fn modes(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    ui.heading("Modes");
    ui.horizontal(|ui| {
        for (m, label) in [
            (ModeMotion::Undamped, "undamped"),
            (ModeMotion::DampedSteady, "damped steady"),
            (ModeMotion::DampedDecaying, "damped decaying"),
        ] {
            if ui.selectable_label(state.motion == m, label).clicked() {
                state.set_motion(m);
                state.source = Source::Mode;
                out.changed = true;
            }
        }
    });
    ui.label(RichText::new("Click a row or press 1–9; numbers follow each mode by its shape (mass MAC) as parameters change.").small());
    let clicked = modes_table(ui, state);
    if let Some(n) = clicked {
        state.select_mode(n);
        out.changed = true;
    }
    let shape = state.selected_shape();
    if !shape.is_empty() {
        ui.label(RichText::new("Undamped shape (m, rad per √kg):").small());
        ui.horizontal_wrapped(|ui| {
            for (name, v) in shape {
                let text = fixed(v, 4);
                let sign = if text.starts_with('-') { "" } else { "+" };
                ui.monospace(format!("{name} {sign}{text}"));
            }
        });
    }
}

/// The modes table's headings and their hover texts.
const MODE_COLUMNS: [(&str, &str); 7] = [
    ("#", "mode track"),
    ("ω rad/s", "undamped mode: det(K − ω²M) = 0"),
    ("f Hz", "undamped mode: ω/2π"),
    (
        "ω_n rad/s",
        "damped mode: ω_n = |λ|, the natural frequency of the damped mode (not the undamped ω)",
    ),
    ("f_n Hz", "damped mode: |λ|/2π"),
    ("ζ", "damped mode: −σ/|λ|"),
    ("", ""),
];

/// The modes table, one row per mode track; the row clicked, if any.
fn modes_table(ui: &mut egui::Ui, state: &AppState) -> Option<usize> {
    let mut clicked = None;
    egui::Grid::new("modes table")
        .striped(true)
        .num_columns(MODE_COLUMNS.len())
        .show(ui, |ui| {
            for (h, tip) in MODE_COLUMNS {
                let label = ui.strong(h);
                if !tip.is_empty() {
                    label.on_hover_text(tip);
                }
            }
            ui.end_row();
            for (n, row) in state.mode_rows().into_iter().enumerate() {
                let selected = n == state.selected && state.source == Source::Mode;
                if ui
                    .selectable_label(selected, format!("{}", n + 1))
                    .clicked()
                {
                    clicked = Some(n);
                }
                match row.undamped {
                    Some((omega, f)) => {
                        ui.monospace(cell(omega, 9, Digits::Places(2)));
                        ui.monospace(cell(f, 8, Digits::Places(3)));
                    }
                    None => {
                        ui.label("");
                        ui.label("");
                    }
                }
                match row.damped {
                    Some((omega_n, zeta, overdamped)) => {
                        ui.monospace(cell(omega_n, 9, Digits::Places(2)));
                        ui.monospace(cell(omega_n / std::f64::consts::TAU, 8, Digits::Places(3)));
                        match zeta {
                            Some(z) => ui.monospace(places(z, 4)),
                            None => ui.monospace("—"),
                        };
                        ui.label(if overdamped { "overdamped" } else { "" });
                    }
                    None => {
                        for _ in 0..4 {
                            ui.label("");
                        }
                    }
                }
                ui.end_row();
            }
        });
    clicked
}

fn animation(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    ui.heading("Animation");
    let a = &mut state.anim;
    let mut changed = false;
    ui.horizontal(|ui| {
        let label = if a.playing { "Pause" } else { "Play" };
        if ui.button(label).on_hover_text("Space").clicked() {
            a.playing = !a.playing;
            changed = true;
        }
        if ui.button("Restart").clicked() {
            a.t_s = 0.0;
            changed = true;
        }
    });
    ui.horizontal(|ui| {
        changed |= ui
            .checkbox(&mut a.auto_slow, "auto slow motion")
            .on_hover_text("one mode cycle lasts 1.5 s")
            .changed();
        ui.add_enabled_ui(!a.auto_slow, |ui| {
            changed |= ui
                .add(
                    egui::Slider::new(&mut a.slow_factor, 1.0..=10000.0)
                        .logarithmic(true)
                        .suffix("× slower"),
                )
                .changed();
        });
    });
    ui.horizontal(|ui| {
        ui.label("amplitude");
        changed |= ui
            .add(
                egui::Slider::new(&mut a.amplitude_m, 0.002..=0.15)
                    .custom_formatter(|v, _| format!("{} mm", fixed(v * 1e3, 0)))
                    .custom_parser(|s| {
                        s.trim_end_matches("mm")
                            .trim()
                            .parse::<f64>()
                            .ok()
                            .map(|v| v * 1e-3)
                    }),
            )
            .on_hover_text("largest displacement drawn (the upper arm is about 0.33 m)")
            .changed();
    });
    ui.horizontal(|ui| {
        changed |= ui.checkbox(&mut a.view.ghost, "ghost").changed();
        changed |= ui.checkbox(&mut a.view.labels, "labels").changed();
        for (e, label) in [
            (Extras::None, "plain"),
            (Extras::Extremes, "extremes"),
            (Extras::Trail, "trail"),
        ] {
            changed |= ui.radio_value(&mut a.extras, e, label).changed();
        }
    });
    ui.horizontal(|ui| {
        ui.label(format!("zoom {}×", fixed(a.view.zoom, 2)));
        if ui.button("reset view").clicked() {
            a.view.zoom = 1.0;
            a.view.pan = [0.0, 0.0];
            changed = true;
        }
        ui.label(RichText::new("wheel zooms, drag pans").small());
    });
    out.changed |= changed;
}

fn trajectory(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    ui.heading("Trajectory");
    let modes = state.mode_rows().len().max(1);
    let s = &mut state.sim;
    egui::ComboBox::from_label("excitation")
        .selected_text(s.kind.label())
        .show_ui(ui, |ui| {
            for k in ExcitationKind::ALL {
                ui.selectable_value(&mut s.kind, k, k.label());
            }
        });
    excitation_inputs(ui, s, modes);
    number(ui, "duration", &mut s.duration_s, 0.001..=60.0, "s");
    number(ui, "samples", &mut s.sample_hz, 10.0..=100000.0, "per s");
    ui.checkbox(&mut s.linear, "linearised equations");
    ui.monospace(state.excitation_spec());
    ui.horizontal(|ui| {
        let progress = state.sim_progress();
        if progress.is_some() {
            if ui.button("Cancel").clicked() {
                state.cancel_simulation();
                out.changed = true;
            }
        } else if ui.button("Simulate").clicked() {
            state.start_simulation();
            out.changed = true;
        }
        if let Some(f) = progress {
            ui.add(egui::ProgressBar::new(f as f32).show_percentage());
        }
    });
    run_summary(ui, state, out);
}

/// The inputs of the chosen excitation kind.
fn excitation_inputs(ui: &mut egui::Ui, s: &mut SimInputs, modes: usize) {
    match s.kind {
        ExcitationKind::Sine => {
            number(ui, "amplitude", &mut s.amp_mm, 0.0..=50.0, "mm");
            number(ui, "frequency", &mut s.hz, 0.1..=2000.0, "Hz");
        }
        ExcitationKind::Chirp => {
            number(ui, "amplitude", &mut s.amp_mm, 0.0..=50.0, "mm");
            number(ui, "from", &mut s.from_hz, 0.1..=2000.0, "Hz");
            number(ui, "to", &mut s.to_hz, 0.1..=2000.0, "Hz");
        }
        ExcitationKind::Step => {
            number(ui, "amplitude", &mut s.amp_mm, 0.0..=50.0, "mm");
            number(ui, "rise", &mut s.rise_ms, 0.1..=1000.0, "ms");
        }
        ExcitationKind::Csv => {
            ui.horizontal(|ui| {
                ui.label("file");
                ui.add(
                    egui::TextEdit::singleline(&mut s.csv_path).hint_text("time_s,displacement_m"),
                );
            });
            number(ui, "scale", &mut s.csv_scale, -1e6..=1e6, "");
        }
        ExcitationKind::Free => {
            ui.horizontal(|ui| {
                ui.label("mode");
                ui.add(egui::DragValue::new(&mut s.free_mode).range(1..=modes));
            });
            number(ui, "peak", &mut s.amp_mm, 0.0..=50.0, "mm");
        }
    }
}

/// The last run: its figures and the timeline.
fn run_summary(ui: &mut egui::Ui, state: &mut AppState, out: &mut UiActions) {
    let Some(run) = state.run_info() else {
        return;
    };
    let duration = run.duration_s;
    ui.label(format!(
        "{}: {} samples in {} ms, {} steps; energy balance error ≤ {} J",
        run.spec,
        run.samples,
        fixed(run.wall_s * 1e3, 0),
        run.steps,
        sci(run.imbalance_j, 2)
    ));
    ui.horizontal(|ui| {
        if ui
            .selectable_label(state.source == Source::Trajectory, "show trajectory")
            .clicked()
        {
            state.source = Source::Trajectory;
            out.changed = true;
        }
        ui.label("timeline");
        let mut t = state.anim.t_s.clamp(0.0, duration);
        let r = ui.add(
            egui::Slider::new(&mut t, 0.0..=duration.max(1e-9))
                .custom_formatter(|v, _| format!("{} s", fixed(v, 4))),
        );
        if r.changed() {
            state.anim.t_s = t;
            state.anim.playing = false;
            state.source = Source::Trajectory;
            out.changed = true;
        }
    });
}

/// A labelled drag value with a unit.
fn number(
    ui: &mut egui::Ui,
    label: &str,
    v: &mut f64,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) {
    ui.horizontal(|ui| {
        ui.label(label);
        let speed = 0.01 * v.abs().max(1.0);
        ui.add(
            egui::DragValue::new(v)
                .range(range)
                .speed(speed)
                .suffix(format!(" {unit}")),
        );
    });
}

fn view(ui: &mut egui::Ui, state: &mut AppState, texture: egui::TextureId, out: &mut UiActions) {
    let rect = ui.available_rect_before_wrap();
    out.view_rect = Some(rect);
    let image = egui::Image::new(egui::load::SizedTexture::new(texture, rect.size()))
        .sense(egui::Sense::click_and_drag());
    let response = ui.put(rect, image);
    let view = &mut state.anim.view;
    if response.dragged() {
        let d = response.drag_delta();
        // Pan is in fractions of the fitted view; zoomed views move less.
        view.pan[0] -= d.x as f64 / rect.width().max(1.0) as f64 / view.zoom;
        view.pan[1] += d.y as f64 / rect.height().max(1.0) as f64 / view.zoom;
        out.changed = true;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            view.zoom = (view.zoom * (scroll as f64 / 200.0).exp()).clamp(0.2, 20.0);
            out.changed = true;
        }
    }
    if response.double_clicked() {
        view.zoom = 1.0;
        view.pan = [0.0, 0.0];
        out.changed = true;
    }
}
