//! The real desktop app under Xvfb: it starts, plays a mode for some
//! frames, saves its window (`--screenshot FILE --frames N`) and exits; the
//! picture must have the window's size and show the UI and the arm, in the
//! palette's colours (a wrong sRGB path between the renderer's texture and
//! the window shifts them by tens of levels).
//!
//! Needs `xvfb-run` and a wgpu adapter (lavapipe). In CI (`CI` set) their
//! absence fails the test; elsewhere it reports itself skipped.
#![cfg(feature = "gui")]

use std::process::Command;

use handarm::draw::colour::{blend_over, to_u8};
use handarm::draw::figure::BAND_GREY;
use handarm::draw::figure::plot::SERIES_COLOURS;
use handarm::draw::scene::PALETTE;

/// The linkage view's rectangle (x0, y0, x1, y1, exclusive ends): the
/// columns and rows that are mostly its white background (the egui panels
/// around it are dark).
fn view_rect(img: &image::RgbaImage) -> (u32, u32, u32, u32) {
    let white = |x: u32, y: u32| img.get_pixel(x, y).0[..3] == [255, 255, 255];
    let (w, h) = img.dimensions();
    let cols: Vec<u32> = (0..w)
        .filter(|&x| (0..h).filter(|&y| white(x, y)).count() > h as usize / 4)
        .collect();
    let rows: Vec<u32> = (0..h)
        .filter(|&y| (0..w).filter(|&x| white(x, y)).count() > w as usize / 8)
        .collect();
    match (cols.first(), cols.last(), rows.first(), rows.last()) {
        (Some(&x0), Some(&x1), Some(&y0), Some(&y1)) => (x0, y0, x1 + 1, y1 + 1),
        _ => panic!("no white view on the screenshot"),
    }
}

/// Pixels in `rect` within `tol` levels (every channel) of `colour`.
fn count_near(img: &image::RgbaImage, rect: (u32, u32, u32, u32), colour: [u8; 3]) -> usize {
    // The view is shown 1:1, so a colour's flat interior arrives exactly;
    // 6 levels absorb any rounding on the way, while a missing or doubled
    // sRGB encode moves these colours by 20 to 70 levels.
    const TOL: u8 = 6;
    let (x0, y0, x1, y1) = rect;
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            (0..3).all(|i| p[i].abs_diff(colour[i]) <= TOL)
        })
        .count()
}

fn skip_or_fail(why: &str) {
    if std::env::var_os("CI").is_some() {
        panic!("the app smoke test must run in CI: {why}");
    }
    eprintln!("app_smoke: skipped: {why}");
}

/// Runs the app under Xvfb at 1280x800 with `args`, saving its window to
/// `shot`: its stderr, or `None` where the test is skipped.
fn run_app(args: &[&str], shot: &std::path::Path) -> Option<String> {
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        skip_or_fail("xvfb-run not found (apt-get install xvfb xauth)");
        return None;
    }
    let out = Command::new("xvfb-run")
        .env_remove("XDG_RUNTIME_DIR")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_handarm"))
        .args(["--size", "1280x800"])
        .args(args)
        .arg("--screenshot")
        .arg(shot)
        .output()
        .expect("run xvfb-run");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() && stderr.contains("no GPU adapter") {
        skip_or_fail(&stderr);
        return None;
    }
    assert!(out.status.success(), "the app failed: {stderr}");
    Some(stderr)
}

fn temp_dir(what: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("handarm-app-{what}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn rgb(c: [f32; 4]) -> [u8; 3] {
    [to_u8(c[0]), to_u8(c[1]), to_u8(c[2])]
}

#[test]
fn the_app_renders_a_playing_mode_and_saves_its_window() {
    let dir = temp_dir("smoke");
    let shot = dir.join("window.png");
    let Some(stderr) = run_app(&["--mode", "1", "--frames", "12"], &shot) else {
        return;
    };
    // Mesa's start-up noise stays off the terminal (xvfb-run sets no
    // XDG_RUNTIME_DIR unless the caller has one).
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
    let img = image::open(&shot).expect("the screenshot").to_rgba8();
    assert_eq!(img.dimensions(), (1280, 800), "the window's size");
    // Not blank: the panels (dark egui theme) and the view (light
    // background) both show, with text and anti-aliased lines in many
    // colours.
    let mut colours = std::collections::HashSet::new();
    let (mut light, mut dark) = (0usize, 0usize);
    for p in img.pixels() {
        colours.insert([p[0], p[1], p[2]]);
        let l = p[0] as u32 + p[1] as u32 + p[2] as u32;
        if l > 600 {
            light += 1;
        } else if l < 200 {
            dark += 1;
        }
    }
    let n = (1280 * 800) as f64;
    assert!(colours.len() > 200, "only {} colours", colours.len());
    assert!(light as f64 / n > 0.05, "no view: {light} light pixels");
    assert!(dark as f64 / n > 0.2, "no panels: {dark} dark pixels");

    assert_palette_shows(&img);
    std::fs::remove_dir_all(&dir).ok();
}

/// The arm in its colours: mode 1 at 35 mm shows every element.
fn assert_palette_shows(img: &image::RgbaImage) {
    // The least counts are about a quarter of those measured on lavapipe
    // (98, 290, 1558, 1365, 2241, 53 at 1280x800, the seed arm drawn by the
    // network's layout since 2026-12-21; the seed's own drawing, with its
    // flat labels in ink, gave 264, 640, 4153, 2372, 3153, 717). With the
    // view's texture sampled through its sRGB view (one decode too many)
    // the spring, mass and arm colours fell to 0 pixels and the handle's
    // to 122.
    let rect = view_rect(img);
    eprintln!("view {rect:?}");
    let (x0, y0, x1, y1) = rect;
    assert!(x1 - x0 > 300 && y1 - y0 > 300, "view {rect:?}");
    let missing: Vec<String> = [
        ("spring blue", PALETTE.spring, 25),
        ("damper grey", PALETTE.damper, 70),
        ("mass yellow", PALETTE.mass, 390),
        ("arm orange", PALETTE.arm, 340),
        ("handle grey", PALETTE.handle, 560),
        ("ink", PALETTE.ink, 13),
    ]
    .into_iter()
    .filter_map(|(name, colour, least)| {
        let rgb = rgb(colour);
        let n = count_near(img, rect, rgb);
        eprintln!("{name} {rgb:?}: {n} pixels");
        (n < least).then(|| format!("{name} {rgb:?}: {n} pixels, want {least}"))
    })
    .collect();
    assert!(
        missing.is_empty(),
        "palette colours missing from the view: {}",
        missing.join("; ")
    );
}

/// ISO 10068's model 2 from a model file, as a user loads it: its view
/// draws the hand and the fingers (no upper arm), and its impedance tab
/// draws the model's |Z| over the ISO band. On the Bode tab the band is
/// absent, and on the seed arm the fingers are: each check can fail.
#[test]
fn the_app_loads_model_2_and_shows_its_impedance_tab() {
    let dir = temp_dir("model-2");
    let model = dir.join("model-2.toml");
    let text = handarm::physics::network::builtin::show("iso10068-c2-zh").expect("built in");
    std::fs::write(&model, text).expect("write the model file");
    let model = model.to_str().expect("utf-8 path");
    let counts = |tab: &str, name: &str| {
        let shot = dir.join(format!("{name}.png"));
        // Damped mode 2 at t = 0 holds the fingers off their ghost, on
        // the white.
        let args = [
            "--model", model, "--tab", tab, "--mode", "2", "--motion", "steady", "--pause",
            "--frames", "12",
        ];
        let stderr = run_app(&args, &shot)?;
        assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
        let img = image::open(&shot).expect("the screenshot").to_rgba8();
        let view = view_rect(&img);
        let below = (0, view.3 + 40, img.width(), img.height());
        // The fingers' fill: the spring blue at half opacity over the
        // view's white, blended as the renderer blends.
        let fingers = blend_over(PALETTE.branch, 1.0, [1.0; 4]);
        Some((
            stderr,
            count_near(&img, view, rgb(PALETTE.mass)),
            count_near(&img, view, rgb(PALETTE.arm)),
            count_near(&img, view, fingers),
            count_near(&img, below, rgb(BAND_GREY)),
            count_near(&img, below, rgb(SERIES_COLOURS[0])),
        ))
    };
    let Some((stderr, mass, arm, fingers, band, model_line)) = counts("impedance", "impedance")
    else {
        return;
    };
    eprintln!(
        "impedance tab: mass {mass}, arm {arm}, fingers {fingers}, band {band}, model {model_line}"
    );
    assert!(
        stderr.contains(&format!("{model}, Impedance tab")),
        "the window shows the model file's impedance: {stderr}"
    );
    assert!(mass > 1000, "the hand in yellow: {mass} pixels");
    assert!(
        fingers > 300,
        "the fingers in their branch fill: {fingers} pixels"
    );
    assert!(arm < 20, "model 2 has no upper arm: {arm} orange pixels");
    assert!(
        model_line > 150,
        "the model's |Z| and phase: {model_line} pixels"
    );
    let Some((_, _, _, _, bode_band, _)) = counts("bode", "bode") else {
        return;
    };
    eprintln!("Bode tab: band {bode_band}");
    // The resonance markers' grey is the band's within the tolerance, and
    // both tabs draw them: the band is what the impedance tab has more of
    // (about 1250 pixels on lavapipe).
    assert!(
        band > bode_band + 300,
        "the band's lines: {band} grey pixels on the impedance tab, {bode_band} on Bode"
    );
    std::fs::remove_dir_all(&dir).ok();
}
