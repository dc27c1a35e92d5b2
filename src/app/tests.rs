//! The desktop explorer's state and panel logic, without a window: editing
//! re-solves, invalid values are rejected with their message, the selected
//! mode keeps its identity while frequencies cross, simulations run off
//! the calling thread, and parameter files round-trip.
use super::shared::SimJob;
use super::state::{AppState, ExcitationKind, Extras, Level, Movie, Source};
use handarm::draw::scene::animate::ModeMotion;
use handarm::{ParamKey, Params};

fn app() -> AppState {
    AppState::new(Params::preset("report").expect("preset"), "preset `report`")
}

/// Frequency (Hz) of undamped mode track `n` (0-based).
fn track_hz(app: &AppState, n: usize) -> f64 {
    let s = &app.solution;
    s.modes.undamped[s.tracks.undamped[n]].freq_hz
}

/// The y3 component of track `n`'s undamped shape.
fn track_y3(app: &AppState, n: usize) -> f64 {
    let s = &app.solution;
    s.modes.undamped[s.tracks.undamped[n]].shape[3]
}

#[test]
fn a_parameter_change_resolves_at_once() {
    let mut app = app();
    // Mode 2 is the shoulder's vertical mode: ω² = k5 / m3 at θ̃ = π/2.
    assert!((track_hz(&app, 1) - 22.027).abs() < 1e-3);
    assert!(app.set_value(ParamKey::K5, 4.0 * 40225.0));
    assert_eq!(app.params().k5, 160900.0);
    // Four times the stiffness doubles the frequency (exact for this mode).
    assert!(
        (track_hz(&app, 1) - 2.0 * 22.027).abs() < 2e-3,
        "{}",
        track_hz(&app, 1)
    );
    assert_eq!(app.field(ParamKey::K5).text, "160900");
    assert_eq!(app.field(ParamKey::K5).error, None);
    // The plots' sweep is solved with the model.
    assert_eq!(app.solution.response.len(), super::shared::PLOT_POINTS);
    assert!(app.solution.solve_s > 0.0);
}

#[test]
fn an_invalid_value_is_rejected_with_its_message() {
    let mut app = app();
    let before = *app.params();
    assert!(!app.set_value(ParamKey::M3, -2.1));
    assert_eq!(*app.params(), before, "the model keeps the last valid set");
    assert_eq!(
        app.field(ParamKey::M3).error.as_deref(),
        Some("key `m3` = -2.1: must be between 1e-4 and 1000 kg")
    );
    // Text that is not a number: shown while typing, not applied on Enter.
    app.edit_text(ParamKey::K1, "1.5e5x");
    assert_eq!(
        app.field(ParamKey::K1).error.as_deref(),
        Some("`1.5e5x` is not a number")
    );
    assert!(!app.commit_text(ParamKey::K1));
    assert_eq!(app.params().k1, before.k1);
    assert_eq!(
        app.field(ParamKey::K1).text,
        "1.5e5x",
        "the text stays for fixing"
    );
    // The cross rule lg <= l lands on the field edited.
    app.edit_text(ParamKey::Lg, "0.5");
    assert!(!app.commit_text(ParamKey::Lg));
    let e = app.field(ParamKey::Lg).error.clone().expect("an error");
    assert!(e.contains("lg") && e.contains("0.5"), "{e}");
    // A valid text is applied, and clears the error.
    app.edit_text(ParamKey::K1, "1.5e5");
    assert_eq!(app.field(ParamKey::K1).error, None);
    assert!(app.commit_text(ParamKey::K1));
    assert_eq!(app.params().k1, 1.5e5);
    assert_eq!(app.field(ParamKey::K1).text, "150000");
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
        assert!(app.set_value(ParamKey::K5, k5));
    }
    let s = &app.solution;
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
    assert!(jump.set_value(ParamKey::K5, 8000.0));
    assert!(track_y3(&jump, 1).abs() > 0.5);
    // Loading a preset starts the tracks afresh in frequency order.
    app.load_preset("report");
    assert_eq!(app.solution.tracks.undamped, vec![0, 1, 2, 3, 4]);
}

#[test]
fn keys_and_clicks_select_modes_in_range_only() {
    let mut app = app();
    app.select_mode(4);
    assert_eq!(app.selected, 4);
    app.select_mode(7);
    assert_eq!(app.selected, 4);
    // An overdamped mode cannot loop steadily: the caption says why.
    app.set_motion(ModeMotion::DampedSteady);
    let (_, _, caption) = app.frame_content();
    assert!(caption.iter().all(|l| !l.is_empty()));
}

#[test]
fn the_animation_moves_with_the_app_clock_only() {
    let mut app = app();
    let (p0, _, _) = app.frame_content();
    assert_eq!(p0.q[4], app.params().theta_eq, "t = 0: at rest");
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
    assert!(app.job.is_some());
    app.wait_for_job();
    let run = app.run.as_ref().expect("a run");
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
    assert!(app.job.is_none());
    let m = app.messages.last().expect("a message");
    assert_eq!(m.level, Level::Error);
    assert!(m.text.contains("/nonexistent/recording.csv"), "{}", m.text);
}

#[test]
fn a_simulation_worker_that_panics_is_a_failure_not_a_cancellation() {
    let mut app = app();
    let params = *app.params();
    app.job = Some(SimJob::spawn(
        "sine:amp=0.001,hz=50".to_owned(),
        params,
        false,
        |progress| {
            progress(0.5);
            panic!("the integrator broke");
        },
    ));
    app.wait_for_job();
    assert!(app.job.is_none(), "the job ends");
    assert!(app.run.is_none(), "no run is shown");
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
    assert!(app.set_value(ParamKey::K5, 8000.0));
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
    assert!(app.set_value(ParamKey::ThetaEq, 1.2));
    app.save_file(&path);
    let mut other = self::app();
    other.load_file(&path);
    assert_eq!(other.params(), app.params());
    assert_eq!(other.field(ParamKey::ThetaEq).text, "1.2");
    other.load_file(&dir.join("missing.toml"));
    let m = other.messages.last().expect("a message");
    assert_eq!(m.level, Level::Error);
    assert!(m.text.contains("missing.toml"), "{}", m.text);
    assert_eq!(
        other.params(),
        app.params(),
        "a failed load changes nothing"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_fit_runs_off_the_thread_and_is_accepted_and_undone() {
    let mut app = app();
    let before = *app.params();
    app.start_fit();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while app.fit_job.is_some() {
        app.poll_fit();
        assert!(
            std::time::Instant::now() < deadline,
            "the fit did not finish"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let (report, what) = app.fit_result.clone().expect("a result");
    assert_eq!(what, "the ISO 10068 zh mean");
    // k1, c1, m1 free by default: the zh misfit falls.
    assert!(
        report.rms_ln_abs < 0.5 * report.rms_ln_abs_before,
        "{report:?}"
    );
    app.accept_fit();
    assert_eq!(app.params().k1, report.params.k1);
    assert_ne!(app.params().k1, before.k1);
    assert_eq!(
        app.field(ParamKey::K1).text,
        super::shared::format_value(report.params.k1)
    );
    // Shown to six digits, as the CLI shows values; leaving the field as
    // shown keeps every digit of the fitted value.
    let digits = app
        .field(ParamKey::K1)
        .text
        .chars()
        .filter(char::is_ascii_digit)
        .count();
    assert!(digits <= 7, "{}", app.field(ParamKey::K1).text);
    assert!(!app.commit_text(ParamKey::K1));
    assert_eq!(app.params().k1, report.params.k1);
    assert!(
        app.origin.contains("fitted to the ISO 10068 zh mean"),
        "{}",
        app.origin
    );
    app.undo_fit();
    assert_eq!(*app.params(), before);
    assert_eq!(app.origin, "preset `report`");
}

#[test]
fn a_fit_without_data_or_parameters_is_a_message() {
    let mut app = app();
    app.fit.source = super::calibration::FitSource::Data;
    app.start_fit();
    assert!(app.fit_job.is_none());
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

#[test]
fn the_gif_export_shows_what_the_window_shows() {
    // With the extremes on, every frame of the movie carries the window's
    // two faint extremes at the same time, and the same caption.
    let mut app = app();
    app.anim.extras = Extras::Extremes;
    let Movie::Seed(_, frames) = app.export_movie(6) else {
        panic!("the seed arm's movie")
    };
    assert_eq!(frames.len(), 6);
    let loop_s = app.animation().expect("mode 1 animates").loop_s();
    for (k, shown) in frames.iter().enumerate() {
        let (pose, overlays, caption) = app.frame_at(loop_s * k as f64 / 6.0);
        assert_eq!(shown.overlays.len(), 2, "frame {k}: the two extremes");
        assert_eq!(shown.overlays, overlays, "frame {k}");
        assert_eq!(shown.pose, pose, "frame {k}");
        assert_eq!(shown.caption, caption, "frame {k}");
    }
}
