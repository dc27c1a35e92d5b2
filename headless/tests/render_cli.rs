//! The exporter end to end: GIFs and PNGs decoded and checked.
//!
//! These need a GPU adapter (lavapipe in CI). With `CI` set a missing
//! adapter fails them; elsewhere they report themselves skipped.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::{
    Bounds, FrameError, check_gif_against_pngs, decode_gif, frame_error, png_frames, run, worst,
};
use handarm::draw::export::GifPalette;
use handarm::draw::scene::{PALETTE, Palette};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("handarm-render-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Whether a GPU adapter exists; panics in CI when it does not.
fn have_gpu(test: &str) -> bool {
    let dir = temp_dir(&format!("probe-{test}"));
    let out = run(&[
        "render",
        "--mode",
        "1",
        "--size",
        "32x32",
        "--png",
        dir.join("p.png").to_str().expect("path"),
    ]);
    std::fs::remove_dir_all(&dir).ok();
    if out.status.success() {
        return true;
    }
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(err.contains("no GPU adapter"), "unexpected failure: {err}");
    if std::env::var_os("CI").is_some() {
        panic!("GPU tests must run in CI: {err}");
    }
    eprintln!("SKIPPED: {err}");
    false
}

fn ok(args: &[&str]) {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
}

/// Renders `args` (a `render` command without its output) as a GIF and
/// as PNG frames into `dir`, and checks every GIF frame against its PNG.
fn gif_and_pngs(args: &[&str], dir: &Path, bounds: Bounds) -> GifCheck {
    let gif = dir.join("check.gif");
    let pngs = dir.join("check-frames");
    for out in [
        ["--out", gif.to_str().expect("path")],
        ["--png-dir", pngs.to_str().expect("path")],
    ] {
        ok(&[&["render"], args, &out, &["--quiet"]].concat());
    }
    let errors = check_gif_against_pngs(&gif, &pngs, bounds);
    let (_, _, _, frames) = decode_gif(&gif);
    GifCheck {
        frames: frames.into_iter().map(|(_, rgba)| rgba).collect(),
        pngs: png_frames(&pngs, errors.len()),
        errors,
        bytes: std::fs::metadata(&gif).expect("gif").len(),
    }
}

/// What [`gif_and_pngs`] found.
struct GifCheck {
    frames: Vec<Vec<u8>>,
    pngs: Vec<Vec<u8>>,
    errors: Vec<FrameError>,
    bytes: u64,
}

#[test]
fn gif_frames_match_the_pngs_of_the_same_frames() {
    if !have_gpu("match") {
        return;
    }
    let dir = temp_dir("match");
    // The default size and the report's mode 1, as `render --mode 1
    // --out x.gif` writes it, 24 frames of the loop. Measured: mean 0.12
    // to 0.17 levels, 99.9th percentile 24 to 28, largest 60.
    let check = gif_and_pngs(&["--mode", "1", "--frames", "24"], &dir, Bounds::FULL_SIZE);
    assert_eq!(check.errors.len(), 24);
    let (mean, p999) = worst(&check.errors);
    eprintln!(
        "mode 1, 24 frames 800x600: {} bytes; worst mean {mean:.3}, 99.9th percentile {p999}",
        check.bytes
    );
    // The bounds reject a wrong GIF. Each frame against the next frame's
    // PNG (a frame dropped or repeated): measured mean 0.69 to 1.97,
    // 99.9th percentile 153 to 221.
    for k in 0..24 {
        let e = frame_error(&check.frames[k], &check.pngs[(k + 1) % 24]);
        assert!(
            !Bounds::FULL_SIZE.hold(e),
            "frame {k} passes for frame {}: {e:?}",
            k + 1
        );
    }
    // And frames quantised with a palette that lacks the arm's colours
    // (its edges and fill fall on the nearest other colour): measured
    // mean 0.45 to 0.49, 99.9th percentile 47.
    let mut lacking = GifPalette::new(&Palette {
        arm: PALETTE.ink,
        ..PALETTE
    });
    let mut indices = Vec::new();
    for png in &check.pngs {
        lacking.quantise(png, &mut indices);
        let shown: Vec<u8> = indices
            .iter()
            .flat_map(|&i| {
                let i = usize::from(i);
                [
                    lacking.rgb[3 * i],
                    lacking.rgb[3 * i + 1],
                    lacking.rgb[3 * i + 2],
                    255,
                ]
            })
            .collect();
        let e = frame_error(&shown, png);
        assert!(
            !Bounds::FULL_SIZE.hold(e),
            "a palette without the arm passes: {e:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gif_loops_with_the_right_frames_and_delays() {
    if !have_gpu("gif") {
        return;
    }
    let dir = temp_dir("gif");
    let path = dir.join("check.gif");
    // The frames match the PNGs of the same frames. Measured: mean up to
    // 0.42 levels, 99.9th percentile up to 46 (a small picture: more of
    // it is edges). Against the next frame's PNG: mean 2.3 to 3.8,
    // 99.9th percentile 215 to 216.
    let check = gif_and_pngs(
        &[
            "--mode", "1", "--frames", "8", "--fps", "24", "--size", "240x180",
        ],
        &dir,
        Bounds::SMALL,
    );
    for k in 0..8 {
        let e = frame_error(&check.frames[k], &check.pngs[(k + 1) % 8]);
        assert!(
            !Bounds::SMALL.hold(e),
            "frame {k} passes for frame {}: {e:?}",
            k + 1
        );
    }
    let (w, h, looping, frames) = decode_gif(&path);
    assert_eq!((w, h), (240, 180));
    assert!(looping, "loops forever");
    assert_eq!(frames.len(), 8);
    // GIF delays are whole centiseconds: at 24 fps they alternate so that
    // frame k ends at round(100 (k + 1) / 24) cs, 8 frames in 33 cs.
    let delays: Vec<u16> = frames.iter().map(|(delay, _)| *delay).collect();
    assert_eq!(delays, [4, 4, 5, 4, 4, 4, 4, 4], "24 fps on average");
    for pair in frames.windows(2) {
        assert_ne!(pair[0].1, pair[1].1, "consecutive frames differ");
    }
    // Every frame is opaque and mostly background.
    for (_, rgba) in &frames {
        assert!(rgba.chunks_exact(4).all(|p| p[3] == 255));
        let white = rgba
            .chunks_exact(4)
            .filter(|p| p[..3] == [255, 255, 255])
            .count();
        assert!(white > rgba.len() / 8, "background is white");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn damped_decay_and_trajectories_render() {
    if !have_gpu("more") {
        return;
    }
    let dir = temp_dir("more");
    // The decaying mode's GIF matches the PNGs of the same frames.
    // Measured: mean up to 0.51, 99.9th percentile up to 50.
    let check = gif_and_pngs(
        &[
            "--mode", "2", "--damped", "--decay", "--frames", "6", "--size", "160x120",
        ],
        &dir,
        Bounds::SMALL,
    );
    assert_eq!(check.frames.len(), 6);
    let traj = dir.join("frames");
    ok(&[
        "render",
        "--excitation",
        "sine:amp=0.001,hz=20",
        "--duration",
        "0.1",
        "--frames",
        "3",
        "--size",
        "160x120",
        "--png-dir",
        traj.to_str().expect("path"),
    ]);
    for k in 0..3 {
        let img = image::open(traj.join(format!("frame_{k:04}.png")))
            .expect("png")
            .to_rgba8();
        assert_eq!(img.dimensions(), (160, 120));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn png_dir_is_written_whole_and_replaces_only_an_earlier_export() {
    let dir = temp_dir("pngdir");
    let frames = dir.join("frames");
    let f = frames.to_str().expect("path");
    let render = |count: &str| {
        run(&[
            "render",
            "--mode",
            "1",
            "--frames",
            count,
            "--size",
            "64x48",
            "--png-dir",
            f,
        ])
    };
    // Checked before any work, GPU or not: a missing parent, or a
    // directory that holds somebody else's file, which stays as it was.
    let e = user_error(&[
        "render",
        "--mode",
        "1",
        "--png-dir",
        dir.join("no/such").to_str().expect("path"),
    ]);
    assert!(e.contains("does not exist"), "{e}");
    std::fs::create_dir(&frames).expect("dir");
    std::fs::write(frames.join("notes.txt"), "mine").expect("write");
    let out = render("2");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("notes.txt") && err.contains("left alone"),
        "{err}"
    );
    assert_eq!(names(&frames), ["notes.txt"]);
    assert_eq!(names(&dir), ["frames"], "no temporary directory left");
    std::fs::remove_dir_all(&frames).expect("clean");
    if !have_gpu("pngdir") {
        std::fs::remove_dir_all(&dir).ok();
        return;
    }
    // Written whole: the frames, and nothing beside the directory.
    let out = render("3");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        names(&frames),
        ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    );
    assert_eq!(names(&dir), ["frames"], "no temporary directory left");
    // An earlier export is replaced whole: no stale third frame.
    let out = render("2");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(names(&frames), ["frame_0000.png", "frame_0001.png"]);
    assert_eq!(names(&dir), ["frames"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn still_png_is_opaque_or_transparent_as_asked() {
    if !have_gpu("png") {
        return;
    }
    let dir = temp_dir("png");
    let opaque = dir.join("o.png");
    let clear = dir.join("t.png");
    ok(&[
        "render",
        "--mode",
        "3",
        "--size",
        "300x200",
        "--png",
        opaque.to_str().expect("path"),
    ]);
    ok(&[
        "render",
        "--mode",
        "3",
        "--size",
        "300x200",
        "--png",
        clear.to_str().expect("path"),
        "--transparent",
    ]);
    let o = image::open(&opaque).expect("png").to_rgba8();
    assert_eq!(o.dimensions(), (300, 200));
    assert!(o.pixels().all(|p| p.0[3] == 255));
    let t = image::open(&clear).expect("png").to_rgba8();
    assert_eq!(t.get_pixel(0, 0).0[3], 0, "background transparent");
    assert!(t.pixels().any(|p| p.0[3] == 255), "the drawing is opaque");
    assert!(
        t.pixels().any(|p| p.0[3] > 0 && p.0[3] < 255),
        "edges are anti-aliased"
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn user_error(args: &[&str]) -> String {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).expect("utf-8");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn bad_render_requests_are_clear_errors_and_leave_no_file() {
    let dir = temp_dir("bad");
    let gif = dir.join("x.gif");
    let g = gif.to_str().expect("path");
    assert!(
        user_error(&["render", "--mode", "1", "--out", g, "--transparent"])
            .contains("--transparent applies to PNG output")
    );
    assert!(
        user_error(&["render", "--mode", "1", "--out", g, "--size", "800"])
            .contains("is not WIDTHxHEIGHT")
    );
    assert!(
        user_error(&["render", "--mode", "1", "--out", g, "--size", "8x8"])
            .contains("from 16 to 8192")
    );
    assert!(
        user_error(&["render", "--mode", "1", "--out", "/nonexistent-dir/x.gif"])
            .contains("does not exist")
    );
    assert!(
        user_error(&[
            "render",
            "--mode",
            "1",
            "--out",
            dir.join("x.png").to_str().expect("path")
        ])
        .contains("must end in .gif")
    );
    assert!(user_error(&["render", "--out", g]).contains("--mode"));
    assert!(user_error(&["render", "--mode", "1"]).contains("--out"));
    let e = user_error(&["render", "--mode", "9", "--out", g]);
    assert!(e.contains("mode 9: the model has modes 1 to 5"), "{e}");
    let e = user_error(&[
        "render",
        "--excitation",
        "sine:amp=0.001",
        "--duration",
        "1",
        "--out",
        g,
    ]);
    assert!(e.contains("missing key `hz`"), "{e}");
    assert_eq!(
        std::fs::read_dir(&dir).expect("dir").count(),
        0,
        "no file, no partial file"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn without_an_adapter_the_error_says_how_to_get_one() {
    // No Metal on Linux (and no DX12): the adapter request fails at once.
    let backend = if cfg!(target_os = "macos") {
        "dx12"
    } else {
        "metal"
    };
    let dir = temp_dir("noadapter");
    let path = dir.join("x.png");
    let out = Command::new(env!("CARGO_BIN_EXE_handarm-headless"))
        .args([
            "render",
            "--mode",
            "1",
            "--png",
            path.to_str().expect("path"),
        ])
        .env("WGPU_BACKEND", backend)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no GPU adapter found"), "{err}");
    assert!(err.contains("apt-get install mesa-vulkan-drivers"), "{err}");
    assert!(!path.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn without_xdg_runtime_dir_drawing_commands_print_no_loader_noise() {
    if !have_gpu("xdg") {
        return;
    }
    let dir = temp_dir("xdg");
    let still = dir.join("still.png");
    let plot = dir.join("plot.png");
    let commands: [&[&str]; 2] = [
        &[
            "render",
            "--mode",
            "1",
            "--size",
            "64x48",
            "--png",
            still.to_str().expect("path"),
        ],
        &[
            "sweep",
            "--param",
            "k1",
            "--from",
            "1e5",
            "--to",
            "2e5",
            "--points",
            "2",
            "--png",
            plot.to_str().expect("path"),
            "--size",
            "120x90",
        ],
    ];
    for args in commands {
        let out = Command::new(env!("CARGO_BIN_EXE_handarm-headless"))
            .args(args)
            .env_remove("XDG_RUNTIME_DIR")
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {err}");
        assert!(!err.contains("XDG_RUNTIME_DIR"), "{args:?}: {err}");
    }
    assert!(still.exists() && plot.exists());
    // The exit status of a failure still comes through.
    let out = Command::new(env!("CARGO_BIN_EXE_handarm-headless"))
        .args([
            "render",
            "--mode",
            "9",
            "--png",
            still.to_str().expect("path"),
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim_end(),
        "error: mode 9: the model has modes 1 to 5"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweep_plot_is_written_as_png() {
    if !have_gpu("sweep") {
        return;
    }
    let dir = temp_dir("sweep");
    let path = dir.join("sweep.png");
    let out = run(&[
        "sweep",
        "--param",
        "theta_eq",
        "--from",
        "0.5",
        "--to",
        "2.5",
        "--points",
        "5",
        "--png",
        path.to_str().expect("path"),
        "--size",
        "450x300",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("Undamped modes"),
        "the table still prints"
    );
    let img = image::open(&path).expect("png").to_rgba8();
    assert_eq!(img.dimensions(), (450, 300));
    // The five curves' colours are all there.
    for c in &handarm_series_colours() {
        assert!(
            img.pixels()
                .any(|p| p.0[..3].iter().zip(c).all(|(a, b)| a.abs_diff(*b) <= 6)),
            "curve colour {c:?} missing"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The first five plot colours of handarm::draw::figure::plot::SERIES_COLOURS, as bytes.
fn handarm_series_colours() -> [[u8; 3]; 5] {
    [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
    ]
}
