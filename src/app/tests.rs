//! The desktop explorer's state and panel logic, without a window: editing
//! re-solves, invalid values are rejected with their message, the selected
//! mode keeps its identity while frequencies cross, keys and clicks reach
//! the state through the window's panels, simulations run off the calling
//! thread, parameter files round-trip, and the GIF export shows what the
//! window shows.
use super::shared::ParamField;
use super::shared::SimJob;
use super::state::{AppState, ExcitationKind, Extras, Level, Movie, Source};
use super::ui::{self, Chrome, UiActions};
use handarm::draw::scene::Scene;
use handarm::draw::scene::animate::ModeMotion;
use handarm::draw::scene::drawing::ModelDrawing;
use handarm::physics::network::Key;
use handarm::{ParamKey, Params};

fn app() -> AppState {
    AppState::of_params(Params::preset("report").expect("preset"), "preset `report`")
}

/// The seed arm's key named `name` (its flat alias).
fn key(app: &AppState, name: &str) -> Key {
    app.key_named(name).expect("a key of the seed arm")
}

/// The seed arm's parameters shown.
fn params(app: &AppState) -> Params {
    app.session.network().as_seed().expect("the seed arm")
}

/// [`AppState::set_value`] of the key `name`.
fn set(app: &mut AppState, name: &str, value: f64) -> bool {
    let k = key(app, name);
    app.set_value(k, value)
}

/// The text field of the key `name`.
fn field(app: &AppState, name: &str) -> ParamField {
    app.session.field(key(app, name)).clone()
}

/// Types `text` into the key `name`'s field.
fn edit(app: &mut AppState, name: &str, text: &str) {
    let k = key(app, name);
    app.session.edit_text(k, text);
}

/// Enter in the key `name`'s field.
fn commit(app: &mut AppState, name: &str) -> bool {
    let k = key(app, name);
    app.commit_text(k)
}

/// Frequency (Hz) of undamped mode track `n` (0-based).
fn track_hz(app: &AppState, n: usize) -> f64 {
    let s = &app.session.solution;
    s.modes.undamped[s.tracks.undamped[n]].freq_hz
}

/// The y3 component of track `n`'s undamped shape.
fn track_y3(app: &AppState, n: usize) -> f64 {
    let s = &app.session.solution;
    s.modes.undamped[s.tracks.undamped[n]].shape[3]
}

#[test]
fn a_parameter_change_resolves_at_once() {
    let mut app = app();
    // Mode 2 is the shoulder's vertical mode: ω² = k5 / m3 at θ̃ = π/2.
    assert!((track_hz(&app, 1) - 22.027).abs() < 1e-3);
    assert!(set(&mut app, ParamKey::K5.name(), 4.0 * 40225.0));
    assert_eq!(params(&app).k5, 160900.0);
    // Four times the stiffness doubles the frequency (exact for this mode).
    assert!(
        (track_hz(&app, 1) - 2.0 * 22.027).abs() < 2e-3,
        "{}",
        track_hz(&app, 1)
    );
    assert_eq!(field(&app, ParamKey::K5.name()).text, "160900");
    assert_eq!(field(&app, ParamKey::K5.name()).error, None);
    // The plots' sweep is solved with the model.
    assert_eq!(
        app.session.solution.response.len(),
        super::shared::PLOT_POINTS
    );
    assert!(app.session.solution.solve_s > 0.0);
}

#[test]
fn an_invalid_value_is_rejected_with_its_message() {
    let mut app = app();
    let before = params(&app);
    assert!(!set(&mut app, ParamKey::M3.name(), -2.1));
    assert_eq!(params(&app), before, "the model keeps the last valid set");
    assert_eq!(
        field(&app, ParamKey::M3.name()).error.as_deref(),
        Some("upper-arm.mass = -2.1: must be between 1e-4 and 1000 kg")
    );
    // Text that is not a number: shown while typing, not applied on Enter.
    edit(&mut app, ParamKey::K1.name(), "1.5e5x");
    assert_eq!(
        field(&app, ParamKey::K1.name()).error.as_deref(),
        Some("`1.5e5x` is not a number")
    );
    assert!(!commit(&mut app, ParamKey::K1.name()));
    assert_eq!(params(&app).k1, before.k1);
    assert_eq!(
        field(&app, ParamKey::K1.name()).text,
        "1.5e5x",
        "the text stays for fixing"
    );
    // The cross rule lg <= l lands on the field edited.
    edit(&mut app, ParamKey::Lg.name(), "0.5");
    assert!(!commit(&mut app, ParamKey::Lg.name()));
    let e = field(&app, ParamKey::Lg.name())
        .error
        .clone()
        .expect("an error");
    assert!(e.contains("upper-arm.com") && e.contains("0.5"), "{e}");
    // A valid text is applied, and clears the error.
    edit(&mut app, ParamKey::K1.name(), "1.5e5");
    assert_eq!(field(&app, ParamKey::K1.name()).error, None);
    assert!(commit(&mut app, ParamKey::K1.name()));
    assert_eq!(params(&app).k1, 1.5e5);
    assert_eq!(field(&app, ParamKey::K1.name()).text, "150000");
}

#[test]
fn the_selected_mode_is_tracked_through_a_frequency_crossing() {
    let mut app = app();
    app.select_mode(1);
    assert!(track_y3(&app, 1).abs() > 0.5, "mode 2 is the y3 mode");
    // Soften k5 until the y3 mode drops below the 16.6 Hz mode, in steps as
    // a slider moves.
    let mut k5 = 40225.0;
    while k5 > 8000.0 {
        k5 *= 0.9;
        assert!(set(&mut app, ParamKey::K5.name(), k5));
    }
    let s = &app.session.solution;
    // Sorted by frequency the y3 mode is now first...
    assert!(s.modes.undamped[0].shape[3].abs() > 0.5);
    // ...but it is still shown as mode 2, and selected.
    assert_eq!(app.selected, 1);
    assert!(track_y3(&app, 1).abs() > 0.5);
    assert!(track_hz(&app, 1) < track_hz(&app, 0));
    assert_eq!(s.tracks.sorted_mode(1, ModeMotion::Undamped), Some(1));
    // The damped modes are tracked the same way.
    let d = &s.modes.damped[s.tracks.damped[1]];
    assert!(d.shape[3].norm() > 0.9, "damped track 2 is the y3 mode");
    // The animation shows the tracked mode.
    let a = app.animation().expect("mode");
    assert_eq!(a.mode, 1, "sorted index of the y3 mode");
    // One jump across the crossing is tracked too (the shapes are M-orthogonal).
    let mut jump = self::app();
    jump.select_mode(1);
    assert!(set(&mut jump, ParamKey::K5.name(), 8000.0));
    assert!(track_y3(&jump, 1).abs() > 0.5);
    // Loading a preset starts the tracks afresh in frequency order.
    app.load_preset("report");
    assert_eq!(app.session.solution.tracks.undamped, vec![0, 1, 2, 3, 4]);
}

/// The window's panels ([`ui::draw`]) run frame by frame on raw input, as
/// the window runs them, with AccessKit on so that a widget is found by its
/// label where the last frame put it.
struct Panels {
    ctx: egui::Context,
    chrome: Chrome,
    time_s: f64,
    /// The last frame's widgets.
    widgets: Vec<egui::accesskit::Node>,
}

impl Panels {
    /// The panels after the frames egui needs to lay them out (grids
    /// measure themselves unseen on their first frame).
    fn new(app: &mut AppState) -> Panels {
        let ctx = egui::Context::default();
        ctx.enable_accesskit();
        let mut panels = Panels {
            ctx,
            chrome: Chrome::default(),
            time_s: 0.0,
            widgets: Vec::new(),
        };
        for _ in 0..3 {
            panels.frame(app, Vec::new());
        }
        panels
    }

    /// One frame of a 1600x1000 pt window on `events`: what the panels
    /// asked for.
    fn frame(&mut self, app: &mut AppState, events: Vec<egui::Event>) -> UiActions {
        self.time_s += 1.0 / 60.0;
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1600.0, 1000.0),
            )),
            time: Some(self.time_s),
            events,
            ..Default::default()
        };
        let mut actions = UiActions::default();
        let chrome = &mut self.chrome;
        let mut output = self.ctx.run_ui(input, |ui| {
            actions = ui::draw(ui, app, chrome, egui::TextureId::default());
        });
        let update = output
            .platform_output
            .accesskit_update
            .expect("AccessKit is on");
        self.widgets = update.nodes.into_iter().map(|(_, node)| node).collect();
        // No renderer takes the font atlas here.
        output.textures_delta.clear();
        actions
    }

    /// Presses and releases `key`.
    fn press(&mut self, app: &mut AppState, key: egui::Key) -> UiActions {
        let event = |pressed| egui::Event::Key {
            key,
            physical_key: None,
            pressed,
            repeat: false,
            modifiers: egui::Modifiers::NONE,
        };
        self.frame(app, vec![event(true), event(false)])
    }

    /// Clicks the one clickable widget labelled `label`, in its middle.
    fn click(&mut self, app: &mut AppState, label: &str) -> UiActions {
        let at: Vec<egui::Pos2> = (self.widgets.iter())
            .filter(|w| {
                w.label() == Some(label) && w.supports_action(egui::accesskit::Action::Click)
            })
            .filter_map(|w| w.bounds())
            .map(|r| egui::pos2(((r.x0 + r.x1) / 2.0) as f32, ((r.y0 + r.y1) / 2.0) as f32))
            .collect();
        assert_eq!(at.len(), 1, "one `{label}` to click: {at:?}");
        let pos = at[0];
        let button = |pressed| egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        };
        self.frame(app, vec![egui::Event::PointerMoved(pos), button(true)]);
        self.frame(app, vec![button(false)])
    }
}

/// Keys 1–5 and clicks on the modes table's rows, through the window's
/// panels, select that mode track; a key past the last mode changes
/// nothing; an overdamped mode played as a steady loop says why it cannot.
#[test]
fn keys_and_clicks_select_modes_in_range_only() {
    use egui::Key;
    let mut app = app();
    let mut panels = Panels::new(&mut app);
    assert_eq!(app.track_count(), 5);
    // Keys 1–5 select tracks 0–4, in any order.
    for (n, key) in [
        (2, Key::Num3),
        (0, Key::Num1),
        (4, Key::Num5),
        (1, Key::Num2),
        (3, Key::Num4),
    ] {
        let actions = panels.press(&mut app, key);
        assert_eq!(app.selected, n, "{key:?}");
        assert!(actions.changed, "{key:?} redraws");
    }
    // Past the fifth mode: nothing changes.
    for key in [Key::Num6, Key::Num9] {
        panels.press(&mut app, key);
        assert_eq!(app.selected, 3, "{key:?} selects nothing");
    }
    // A click on a row's number selects that track; the rows are 1 to 5.
    for n in [5, 2] {
        let actions = panels.click(&mut app, &n.to_string());
        assert_eq!(app.selected, n - 1, "row {n}");
        assert!(actions.changed, "row {n} redraws");
    }
    assert!(
        !panels.widgets.iter().any(|w| w.label() == Some("6")),
        "no sixth row"
    );
    // An overdamped mode cannot loop steadily: the caption says why. With
    // c5 = 2000 N s/m the y3 mode's pair splits into two real roots
    // (`handarm-headless --set c5=2e3 modes --json`: -20.56 and -931.82
    // 1/s, zeta null), which become tracks of their own.
    assert!(set(&mut app, ParamKey::C5.name(), 2e3));
    panels.frame(&mut app, Vec::new());
    panels.click(&mut app, "damped steady");
    assert_eq!(app.motion, ModeMotion::DampedSteady);
    let rows = app.mode_rows();
    assert_eq!(rows.len(), 6, "five pairs less one, and two real roots");
    let overdamped: Vec<usize> = (0..rows.len())
        .filter(|&n| rows[n].damped.is_some_and(|(_, _, over)| over))
        .collect();
    assert_eq!(overdamped, [1, 5], "the y3 track and a sixth");
    let says_why = |app: &AppState| {
        let (_, _, caption) = app.frame_content();
        let why = "1/s is real): it does not oscillate; animate its decay instead";
        let said = caption
            .iter()
            .any(|l| l.contains("is overdamped (λ = -") && l.contains(why));
        (said, caption)
    };
    panels.click(&mut app, "1");
    assert_eq!(app.selected, 0);
    let (said, caption) = says_why(&app);
    assert!(!said && app.mode_playable().is_ok(), "{caption:?}");
    // Key 6 is in range now.
    panels.press(&mut app, Key::Num6);
    assert_eq!(app.selected, 5);
    let (said, caption) = says_why(&app);
    assert!(said, "{caption:?}");
    panels.click(&mut app, "2");
    assert_eq!(app.selected, 1);
    let (said, caption) = says_why(&app);
    assert!(said, "{caption:?}");
    assert!(app.mode_playable().is_err(), "nothing to play in a loop");
}

#[test]
fn the_animation_moves_with_the_app_clock_only() {
    let mut app = app();
    let (p0, _, _) = app.frame_content();
    assert_eq!(p0.q[4], params(&app).theta_eq, "t = 0: at rest");
    assert!(app.advance(0.3));
    let (p1, _, _) = app.frame_content();
    assert_ne!(p0.q, p1.q);
    // Same time, same picture.
    assert_eq!(app.frame_content().0, p1);
    app.anim.playing = false;
    assert!(!app.advance(0.3));
    assert_eq!(app.frame_content().0, p1);
}

#[test]
fn a_simulation_runs_on_a_thread_and_is_shown() {
    let mut app = app();
    app.sim.kind = ExcitationKind::Sine;
    app.sim.duration_s = 0.05;
    app.sim.sample_hz = 1000.0;
    app.start_simulation();
    assert!(app.session.job.is_some());
    app.wait_for_job();
    let run = app.session.run.as_ref().expect("a run");
    assert_eq!(run.spec, "sine:amp=0.001,hz=50");
    assert_eq!(run.trajectory.t.len(), 51);
    assert!(run.drawn.peak_m() > 0.0);
    assert_eq!(app.source, Source::Trajectory);
    assert_eq!(app.plot, super::state::PlotTab::Coordinates);
    // A tab the command line chose stays for its run, and only that one.
    app.plot = super::state::PlotTab::Bode;
    app.keep_plot_tab = true;
    app.start_simulation();
    app.wait_for_job();
    assert_eq!(app.plot, super::state::PlotTab::Bode);
    app.start_simulation();
    app.wait_for_job();
    assert_eq!(app.plot, super::state::PlotTab::Coordinates);
    // A bad spec is a message, not a panic.
    app.sim.kind = ExcitationKind::Csv;
    app.sim.csv_path = "/nonexistent/recording.csv".into();
    app.start_simulation();
    assert!(app.session.job.is_none());
    let m = app.messages.last().expect("a message");
    assert_eq!(m.level, Level::Error);
    assert!(m.text.contains("/nonexistent/recording.csv"), "{}", m.text);
}

#[test]
fn a_recording_whose_path_holds_a_comma_runs() {
    // The app hands the library the path as a value: a spec's comma (the
    // separator of its keys) does not split it.
    let dir = std::env::temp_dir().join(format!("handarm-app-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("subject 3, 40 N.csv");
    let rows: String = (0..=100)
        .map(|i| {
            let t = i as f64 * 5e-4;
            format!("{t},{}\n", 1e-3 * (std::f64::consts::TAU * 50.0 * t).sin())
        })
        .collect();
    std::fs::write(&path, rows).expect("write");
    let mut app = app();
    app.sim.kind = ExcitationKind::Csv;
    app.sim.csv_path = path.display().to_string();
    app.sim.duration_s = 0.05;
    app.sim.sample_hz = 1000.0;
    app.start_simulation();
    app.wait_for_job();
    let run = app.session.run.as_ref().expect("the recording runs");
    assert_eq!(run.trajectory.t.len(), 51);
    // Driven by the recording: the palm moves.
    let peak = run
        .trajectory
        .q
        .iter()
        .map(|q| q[0].abs())
        .fold(0.0, f64::max);
    assert!(peak > 1e-5, "palm peak {peak} m");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_simulation_worker_that_panics_is_a_failure_not_a_cancellation() {
    let mut app = app();
    let lin = app.session.solution.lin.clone();
    app.session.job = Some(SimJob::spawn(
        "sine:amp=0.001,hz=50".to_owned(),
        lin,
        false,
        |progress| {
            progress(0.5);
            panic!("the integrator broke");
        },
    ));
    app.wait_for_job();
    assert!(app.session.job.is_none(), "the job ends");
    assert!(app.session.run.is_none(), "no run is shown");
    let m = app.messages.last().expect("a message");
    assert_eq!(m.level, Level::Error);
    assert_eq!(
        m.text,
        "the simulation of sine:amp=0.001,hz=50 failed unexpectedly: the worker thread panicked: the integrator broke"
    );
    assert!(!m.text.contains("cancel"), "{}", m.text);
}

#[test]
fn free_vibration_uses_the_tracked_mode_number() {
    let mut app = app();
    assert!(set(&mut app, ParamKey::K5.name(), 8000.0));
    app.sim.kind = ExcitationKind::Free;
    app.sim.free_mode = 2;
    // Track 2 (the y3 mode) is now first by frequency.
    assert_eq!(app.excitation_spec(), "free:mode=1,amp=0.001");
}

#[test]
fn parameter_files_round_trip_and_bad_files_are_messages() {
    let dir = std::env::temp_dir().join(format!("handarm-app-state-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("arm.toml");
    let mut app = app();
    assert!(set(&mut app, ParamKey::ThetaEq.name(), 1.2));
    app.save_file(&path);
    let mut other = self::app();
    other.load_file(&path);
    assert_eq!(params(&other), params(&app));
    assert_eq!(field(&other, ParamKey::ThetaEq.name()).text, "1.2");
    other.load_file(&dir.join("missing.toml"));
    let m = other.messages.last().expect("a message");
    assert_eq!(m.level, Level::Error);
    assert!(m.text.contains("missing.toml"), "{}", m.text);
    assert_eq!(
        params(&other),
        params(&app),
        "a failed load changes nothing"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_fit_runs_off_the_thread_and_is_accepted_and_undone() {
    let mut app = app();
    let before = params(&app);
    app.start_fit();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while app.session.fit_job.is_some() {
        app.poll_fit();
        assert!(
            std::time::Instant::now() < deadline,
            "the fit did not finish"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let (report, what) = app.session.fit_result.clone().expect("a result");
    assert_eq!(what, "the ISO 10068 zh mean");
    // k1, c1, m1 free by default: the zh misfit falls.
    assert!(
        report.rms_ln_abs < 0.5 * report.rms_ln_abs_before,
        "{report:?}"
    );
    app.accept_fit();
    assert_eq!(
        params(&app).k1,
        report.params.as_seed().expect("the seed arm").k1
    );
    assert_ne!(params(&app).k1, before.k1);
    assert_eq!(
        field(&app, ParamKey::K1.name()).text,
        super::shared::format_value(report.params.as_seed().expect("the seed arm").k1)
    );
    // Shown to six digits, as the CLI shows values; leaving the field as
    // shown keeps every digit of the fitted value.
    let digits = field(&app, ParamKey::K1.name())
        .text
        .chars()
        .filter(char::is_ascii_digit)
        .count();
    assert!(digits <= 7, "{}", field(&app, ParamKey::K1.name()).text);
    assert!(!commit(&mut app, ParamKey::K1.name()));
    assert_eq!(
        params(&app).k1,
        report.params.as_seed().expect("the seed arm").k1
    );
    assert!(
        app.origin.contains("fitted to the ISO 10068 zh mean"),
        "{}",
        app.origin
    );
    app.undo_fit();
    assert_eq!(params(&app), before);
    assert_eq!(app.origin, "preset `report`");
}

#[test]
fn a_fit_without_data_or_parameters_is_a_message() {
    let mut app = app();
    app.fit.source = super::calibration::FitSource::Data;
    app.start_fit();
    assert!(app.session.fit_job.is_none());
    assert!(
        app.messages
            .last()
            .expect("message")
            .text
            .contains("load a data file first")
    );
    app.fit.source = super::calibration::FitSource::Iso;
    for row in &mut app.fit.rows {
        row.on = false;
    }
    app.start_fit();
    assert!(
        app.messages
            .last()
            .expect("message")
            .text
            .contains("at least one parameter")
    );
    let e = app
        .fit
        .load_data(std::path::Path::new("/no/such.csv"))
        .expect_err("missing");
    assert!(e.contains("/no/such.csv"), "{e}");
}

#[test]
fn values_show_six_digits_without_trailing_zeros() {
    use super::shared::format_value;
    assert_eq!(format_value(0.06233103508901379), "0.062331");
    assert_eq!(format_value(1000.0), "1000");
    assert_eq!(format_value(43635.0), "43635");
    assert_eq!(format_value(std::f64::consts::FRAC_PI_2), "1.5708");
    assert_eq!(format_value(1.5e-8), "1.5e-8");
    assert_eq!(format_value(2.0e12), "2e12");
    assert_eq!(format_value(0.0), "0");
}

/// The scene the window shows at animation time `t_s`, reached as the
/// window reaches it: Restart (t = 0), then the clock advanced by the wall
/// time that plays `t_s`. With slow motion a power of two the clock lands
/// on `t_s` exactly.
fn window_scene_at(app: &mut AppState, t_s: f64, aspect: f64) -> Scene {
    app.anim.t_s = 0.0;
    app.anim.playing = true;
    if t_s > 0.0 {
        assert!(app.advance(t_s / app.speed()));
    }
    assert_eq!(app.anim.t_s, t_s, "the clock at {t_s} s");
    app.view_scene(aspect)
}

/// The scenes the GIF export draws of `movie`: its frames through the
/// model's drawing, as [`super::export::start_gif`] hands them to the
/// exporter.
fn export_scenes(app: &AppState, movie: &Movie, aspect: f64) -> Vec<Scene> {
    let drawing = ModelDrawing::new(movie.network.clone());
    (movie.frames.iter())
        .map(|f| {
            let frame = (&app.anim.view, app.scale(), aspect);
            drawing.scene(&f.pose, &f.overlays, &f.caption, frame)
        })
        .collect()
}

/// Every frame of the GIF export is the window's picture at that frame's
/// time, its overlays and caption included: a mode's loop (`count` frames
/// over one loop) and a run (start to end). On a GPU, the GIF the Save GIF
/// button writes is decoded and held against the window's scene rendered
/// at the same times.
#[test]
fn the_gif_export_shows_what_the_window_shows() {
    // Five frames: no two poses of an undamped loop coincide (with six,
    // sin 60° = sin 120°), so a frame at the wrong time looks wrong.
    let count = 5;
    let aspect = 4.0 / 3.0;
    let mut app = app();
    app.anim.extras = Extras::Extremes;
    app.anim.auto_slow = false;
    app.anim.slow_factor = 4.0;
    let loop_s = app.animation().expect("mode 1 animates").loop_s();
    let movie = app.export_movie(count);
    let exported = export_scenes(&app, &movie, aspect);
    assert_eq!(exported.len(), count);
    for (k, scene) in exported.iter().enumerate() {
        let t_s = loop_s * k as f64 / count as f64;
        let (_, overlays, _) = app.frame_at(t_s);
        assert_eq!(overlays.len(), 2, "frame {k}: the window's two extremes");
        let window = window_scene_at(&mut app, t_s, aspect);
        assert!(
            *scene == window,
            "frame {k} (t = {t_s} s) differs from the window's"
        );
    }
    // A run with its trail: the frames span it from start to end.
    app.sim.kind = ExcitationKind::Sine;
    app.sim.duration_s = 0.05;
    app.sim.sample_hz = 1000.0;
    app.start_simulation();
    app.wait_for_job();
    assert_eq!(app.source, Source::Trajectory);
    app.anim.extras = Extras::Trail;
    let end_s = app.run_duration_s().expect("a run");
    let movie = app.export_movie(count);
    for (k, scene) in export_scenes(&app, &movie, aspect).iter().enumerate() {
        let t_s = end_s * k as f64 / (count - 1) as f64;
        let window = window_scene_at(&mut app, t_s, aspect);
        assert!(
            *scene == window,
            "run frame {k} (t = {t_s} s) differs from the window's"
        );
    }
    app.select_mode(0);
    app.anim.extras = Extras::Extremes;
    gif_export_pixels_match_the_window(&mut app, count);
}

/// A headless device; in CI a missing adapter fails the test.
fn gpu() -> Option<std::sync::Arc<handarm::draw::render::Gpu>> {
    match handarm::draw::render::Gpu::headless() {
        Ok(g) => Some(std::sync::Arc::new(g)),
        Err(e) if std::env::var_os("CI").is_some() => panic!("GPU tests must run in CI: {e}"),
        Err(e) => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

/// The frames of a GIF as full RGBA pictures (a frame's transparent
/// pixels keep what the frames before it left).
fn decode_gif(path: &std::path::Path) -> Vec<Vec<u8>> {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = (options.read_info(std::fs::File::open(path).expect("open"))).expect("a GIF");
    let w = usize::from(decoder.width());
    let mut canvas = vec![0u8; w * usize::from(decoder.height()) * 4];
    let mut frames = Vec::new();
    while let Some(f) = decoder.read_next_frame().expect("a frame") {
        let (left, top, fw) = (
            usize::from(f.left),
            usize::from(f.top),
            usize::from(f.width),
        );
        for (i, px) in f.buffer.chunks_exact(4).enumerate() {
            if px[3] != 0 {
                let at = ((top + i / fw) * w + left + i % fw) * 4;
                canvas[at..at + 4].copy_from_slice(px);
            }
        }
        frames.push(canvas.clone());
    }
    frames
}

/// A GIF frame's error against a picture, in 8-bit levels: the mean over
/// the channels R, G, B of every pixel, and the 99.9th percentile of a
/// pixel's largest channel error (the measure of headless/tests/common).
fn frame_error(gif: &[u8], png: &[u8]) -> (f64, u8) {
    assert_eq!(gif.len(), png.len(), "one size");
    let mut sum = 0u64;
    let mut worst: Vec<u8> = (gif.chunks_exact(4).zip(png.chunks_exact(4)))
        .map(|(g, p)| {
            let e = [0, 1, 2].map(|c| g[c].abs_diff(p[c]));
            sum += e.iter().map(|&x| u64::from(x)).sum::<u64>();
            e.into_iter().max().unwrap_or(0)
        })
        .collect();
    worst.sort_unstable();
    let n = worst.len();
    (sum as f64 / (3 * n) as f64, worst[(n - 1) * 999 / 1000])
}

/// The GIF the Save GIF button writes ([`super::export::start_gif`], on its
/// thread), decoded, against the window's scene at each frame's time drawn
/// by the same renderer, at 640x480. Bounds, a mean of 0.5 levels and a
/// 99.9th percentile of 60: the palette's error here, measured on
/// lavapipe, is up to 0.31 and 35 (headless/tests/common's
/// `Bounds::FULL_SIZE` is 0.35 and 40, measured on `render`); a frame
/// against the window one frame later is at least 2.3 and 200 off, and
/// must fall outside them.
fn gif_export_pixels_match_the_window(app: &mut AppState, count: usize) {
    let Some(gpu) = gpu() else { return };
    let size = [640, 480];
    let dir = std::env::temp_dir().join(format!("handarm-app-gif-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let chrome = Chrome {
        gif_path: dir.join("mode.gif").display().to_string(),
        gif_frames: count,
        export_size: size,
        ..Chrome::default()
    };
    let loop_s = app.animation().expect("mode 1 animates").loop_s();
    let mut job = super::export::start_gif(app, &chrome, gpu.clone()).expect("a job");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let path = loop {
        if let Some(result) = job.poll() {
            break result.expect("the GIF is written");
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the GIF export did not finish"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let frames = decode_gif(&path);
    assert_eq!(frames.len(), count);
    let target = handarm::draw::render::Offscreen::new(&gpu, size).expect("a target");
    let window: Vec<Vec<u8>> = (0..count)
        .map(|k| {
            let scene = window_scene_at(app, loop_s * k as f64 / count as f64, 640.0 / 480.0);
            let mut pixels = Vec::new();
            target.render(&gpu, &scene, &mut pixels).expect("rendered");
            pixels
        })
        .collect();
    let within = |(mean, p999): (f64, u8)| mean <= 0.5 && p999 <= 60;
    for (k, gif) in frames.iter().enumerate() {
        let e = frame_error(gif, &window[k]);
        assert!(within(e), "frame {k} against the window: {e:?}");
        let next = frame_error(gif, &window[(k + 1) % count]);
        assert!(
            !within(next),
            "frame {k} against the window's next: {next:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
