//! The explorer on a network, without a window: a built-in model loads
//! with its modes (the digits of `handarm-headless modes`), its keys edit
//! and re-solve under the model file's rules, it saves and loads as a
//! model file, runs, fits and draws; the seed arm is one model among
//! them.
use super::state::{AppState, Level, Source};
use handarm::Params;
use handarm::physics::network::Network;

fn model_2() -> AppState {
    let mut app = AppState::of_params(Params::preset("report").expect("preset"), "preset `report`");
    app.load_preset("iso10068-c2-zh");
    assert_eq!(app.origin, "preset `iso10068-c2-zh`", "{:?}", app.messages);
    app
}

fn key(app: &AppState, name: &str) -> handarm::physics::network::Key {
    app.session.network().key(name).expect("a key of the model")
}

/// Frequency (Hz) of undamped track `n`.
fn track_hz(app: &AppState, n: usize) -> f64 {
    let s = &app.session.solution;
    s.modes.undamped[s.tracks.undamped[n]].freq_hz
}

#[test]
fn a_built_in_model_loads_with_its_modes() {
    let app = model_2();
    assert_eq!(app.origin, "preset `iso10068-c2-zh`");
    // `handarm-headless --preset iso10068-c2-zh modes`: 35.457 and 247.918 Hz.
    assert_eq!(app.track_count(), 2);
    assert!((track_hz(&app, 0) - 35.457).abs() < 5e-4);
    assert!((track_hz(&app, 1) - 247.918).abs() < 5e-4);
    let rows = app.mode_rows();
    let (_, zeta, overdamped) = rows[0].damped.expect("damped mode 1");
    assert!((zeta.expect("oscillating") - 0.4656).abs() < 5e-5 && !overdamped);
    let shape = app.selected_shape();
    assert_eq!(shape[0].0, "hand");
    assert_eq!(shape[1].0, "fingers");
    assert_eq!(app.resonances([1.0, 1000.0]).len(), 2);
    let net = &app.session;
    assert_eq!(net.solution.response.len(), super::shared::PLOT_POINTS);
    // The Fit tab's rows are the model's keys: its handle contacts free.
    let free: Vec<String> = app
        .fit
        .free()
        .iter()
        .map(|f| net.network().key_name(f.key))
        .collect();
    assert_eq!(
        free,
        [
            "hand.mass",
            "palm-contact.k",
            "palm-contact.c",
            "finger-contact.k",
            "finger-contact.c"
        ]
    );
}

#[test]
fn the_band_follows_the_models_axis() {
    let mut app = model_2();
    assert_eq!(app.fit.axis, handarm::hav::iso10068::Axis::Zh);
    app.load_preset("iso10068-c2-xh");
    assert_eq!(app.fit.axis, handarm::hav::iso10068::Axis::Xh);
    assert_eq!(
        app.fit.target().expect("the ISO mean").1,
        "the ISO 10068 xh mean"
    );
}

#[test]
fn a_key_edits_and_re_solves_under_the_files_rules() {
    let mut app = model_2();
    let k = key(&app, "finger-link.k");
    let f2 = track_hz(&app, 1);
    assert!(app.set_value(k, 4.0 * 12000.0));
    // The fingers' mode: their mass on finger-contact + finger-link,
    // √(222542 / 186542) = 1.092 times higher with the hand nearly still.
    let ratio = track_hz(&app, 1) / f2;
    assert!(
        (ratio - 1.092).abs() < 0.01,
        "the fingers' mode stiffens: {ratio}"
    );
    let net = &app.session;
    assert_eq!(net.network().get(k), 48000.0);
    assert_eq!(net.field(k).text, "48000");
    // A broken rule: the value stays in its field, red, the model as it was.
    let m = key(&app, "fingers.mass");
    assert!(!app.set_value(m, -1.0));
    let net = &app.session;
    assert_eq!(net.network().get(m), 0.0769);
    let error = net.field(m).error.clone().expect("an error");
    assert!(error.contains("fingers.mass"), "{error}");
    assert!(error.contains("must be between"), "{error}");
    // Typed text: checked while typing, applied on commit, and a value
    // left as shown is not applied again.
    let net = &mut app.session;
    net.edit_text(m, "0.1x");
    assert_eq!(
        net.field(m).error.as_deref(),
        Some("`0.1x` is not a number")
    );
    net.edit_text(m, "0.1");
    assert!(app.commit_text(m));
    assert_eq!(app.session.network().get(m), 0.1);
    assert!(!app.commit_text(m));
}

#[test]
fn a_model_saves_and_loads_as_a_model_file() {
    let dir = std::env::temp_dir().join(format!("handarm-net-state-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let mut app = model_2();
    let k = key(&app, "tie.k");
    assert!(app.set_value(k, 2500.0));
    let path = dir.join("edited.toml");
    app.save_model_file(&path);
    assert_eq!(app.messages.last().map(|m| m.level), Some(Level::Info));
    let saved = Network::from_file(&path).expect("reads back");
    assert_eq!(&saved, app.session.network());
    // No half-written file where the directory is missing.
    let nowhere = dir.join("no-such-dir").join("m.toml");
    app.save_model_file(&nowhere);
    let last = app.messages.last().expect("a message");
    assert_eq!(last.level, Level::Error);
    assert!(last.text.contains("no-such-dir"), "{}", last.text);
    assert!(!nowhere.exists());
    // Loading it again: the edited value, the file as the origin.
    app.load_preset("report");
    assert!(
        app.session.network().as_seed().is_some(),
        "the seed arm shown"
    );
    app.load_model_file(&path);
    assert_eq!(app.origin, path.display().to_string());
    assert_eq!(app.session.network().get(k), 2500.0);
    // A file that breaks a rule is a message; the model stays.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[[body]]\nname = \"handle\"\nmass = 1.0\n").expect("write");
    app.load_model_file(&bad);
    let last = app.messages.last().expect("a message");
    assert_eq!(last.level, Level::Error);
    assert!(last.text.contains("bad.toml"), "{}", last.text);
    assert_eq!(app.origin, path.display().to_string());
    // The seed arm saved as a model file is the seed arm again.
    app.load_preset("report");
    let seed = dir.join("seed.toml");
    app.save_model_file(&seed);
    app.load_model_file(&seed);
    assert_eq!(
        app.session.network().as_seed(),
        Some(Params::preset("report").expect("report"))
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_run_of_a_network_plays_in_the_view() {
    let mut app = AppState::of_params(Params::preset("report").expect("preset"), "preset `report`");
    app.load_preset("report-fingers");
    app.sim.duration_s = 0.05;
    app.start_simulation();
    assert!(app.sim_progress().is_some());
    app.wait_for_job();
    let info = app.run_info().expect("a run");
    assert_eq!(info.samples, 101);
    assert!(info.imbalance_j < 1e-6, "{info:?}");
    assert_eq!(app.source, Source::Trajectory);
    let net = &app.session;
    let (pose, _, caption) = app.frame_at(0.02);
    assert!(
        caption[0].contains("nonlinear simulation, sine"),
        "{caption:?}"
    );
    assert_eq!(pose.q.len(), net.solution.lin.dof());
    assert!(pose.x0.abs() > 0.0, "the handle moves");
    let scene = app.view_scene(1.4);
    assert!(!scene.primitives.is_empty());
    let movie = app.export_movie(8);
    assert_eq!(&movie.network, net.network());
    assert_eq!(movie.frames.len(), 8);
}

#[test]
fn a_fit_of_a_network_is_accepted_and_undone() {
    let mut app = model_2();
    let before = app.session.network().clone();
    app.fit.starts = 1;
    app.start_fit();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while app.fit_progress().is_some() {
        app.poll_fit();
        assert!(
            std::time::Instant::now() < deadline,
            "the fit did not finish"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(app.has_fit_result(), "{:?}", app.messages);
    let report = app.session.fit_result.clone().expect("a report").0;
    assert!(report.rms_ln_abs <= report.rms_ln_abs_before);
    app.accept_fit();
    let after = app.session.network().clone();
    assert_eq!(after, report.params);
    assert!(
        app.origin.ends_with("fitted to the ISO 10068 zh mean"),
        "{}",
        app.origin
    );
    app.undo_fit();
    assert_eq!(app.session.network(), &before);
    assert_eq!(app.origin, "preset `iso10068-c2-zh`");
}

#[test]
fn a_glove_goes_on_and_comes_off() {
    let mut app = model_2();
    // The Glove tab's figures: `handarm-headless --preset iso10068-c2-zh
    // glove --k 30000 --c 20` gives TR_M 0.435, TR_H 0.165 at the palm.
    let bare = app.bare_model();
    let view =
        super::analyses::evaluate_glove(&app.glove, &bare, &app.exposure).expect("evaluates");
    let t = &view.transmissibility;
    assert!(
        (t.tr_m - 0.435).abs() < 5e-4 && (t.tr_h - 0.165).abs() < 5e-4,
        "{t:?}"
    );
    assert!(t.passes);
    let (tone, rows) = &view.power;
    assert_eq!(tone, "hammer-drill at 72 Hz");
    let total = rows.iter().find(|r| r.0 == "total").expect("total");
    let parts: f64 = rows.iter().filter(|r| r.0 != "total").map(|r| r.2).sum();
    assert!((parts - total.2).abs() < 1e-9 * total.2, "{rows:?}");
    assert!(total.2 < total.1, "the glove lets less power in");
    // Wearing it: the gloved model is shown, its glove elements keys.
    app.wear_glove();
    assert!(app.glove.worn.is_some(), "{:?}", app.messages);
    assert_eq!(app.origin, "preset `iso10068-c2-zh` with a glove");
    let net = &app.session;
    assert_eq!(net.network().bodies().len(), 4);
    let glove_k = net
        .network()
        .key("glove-palm-contact.k")
        .expect("a glove key");
    assert_eq!(net.network().get(glove_k), 30000.0);
    // A value of the arm edited while gloved stays when the glove comes off.
    let tie = key(&app, "tie.k");
    assert!(app.set_value(tie, 2000.0));
    app.take_off_glove();
    assert!(app.glove.worn.is_none());
    assert_eq!(app.origin, "preset `iso10068-c2-zh`");
    let net = &app.session;
    assert_eq!(net.network().bodies().len(), 2);
    assert_eq!(
        net.network().get(net.network().key("tie.k").expect("key")),
        2000.0
    );
    assert_eq!(
        net.network().rigids().len(),
        2,
        "the skin back on the handle"
    );
    // A glove the model refuses is a message and changes nothing.
    app.glove.k = -1.0;
    app.wear_glove();
    assert!(app.glove.worn.is_none());
    let last = app.messages.last().expect("a message");
    assert!(last.text.contains("glove.k = -1"), "{}", last.text);
    // The seed arm wears one too, and is itself again without it.
    app.glove.k = 30000.0;
    app.load_preset("report");
    app.wear_glove();
    assert!(app.session.network().as_seed().is_none(), "gloved");
    app.take_off_glove();
    assert_eq!(
        app.session.network().as_seed(),
        Some(Params::preset("report").expect("report"))
    );
}

#[test]
fn a_modes_animation_is_built_once_per_solution() {
    use handarm::draw::scene::animate::{ModeAnimation, ModeMotion};
    let mut app = model_2();
    let s = &app.session.solution;
    for motion in [ModeMotion::Undamped, ModeMotion::DampedSteady] {
        let first = s.animation(1, motion).expect("mode 1 animates");
        // The same one each time it is asked for, and what building it
        // afresh gives.
        assert!(std::ptr::eq(first, s.animation(1, motion).expect("again")));
        let fresh = ModeAnimation::of_mode(&s.lin, &s.modes, 1, motion).expect("builds");
        assert_eq!(*first, fresh);
    }
    assert!(s.animation(99, ModeMotion::Undamped).is_err());
    // A new solution builds its own.
    let before = s
        .animation(1, ModeMotion::Undamped)
        .expect("mode 1")
        .period_s();
    let k = key(&app, "palm-contact.k");
    let value = app.session.solution.network().get(k);
    assert!(
        app.session.set_value(k, value * 4.0),
        "a stiffer palm contact is valid"
    );
    let after = (app.session.solution.animation(1, ModeMotion::Undamped))
        .expect("mode 1")
        .period_s();
    assert!(after < before, "stiffer: {after} s against {before} s");
}
