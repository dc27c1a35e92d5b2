//! `figures` end to end: the whole set for a report, checked file by file,
//! and its refusals.
//!
//! The vector-only run needs no GPU. The full runs (PNGs, GIFs) need an
//! adapter (lavapipe in CI); with `CI` set a missing one fails them,
//! elsewhere they report themselves skipped. `check_figure_set` is also
//! what `.ci/run` runs on the set it writes to `target/figures/`
//! (`HANDARM_FIGURES_DIR`); without that variable the test writes a set
//! of its own.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

use common::{Bounds, check_gif_against_pngs, run, user_error};
use serde_json::Value;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("handarm-figures-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Whether a run that draws with the GPU found no adapter, reported as
/// skipped. Any other failure fails the test, and so does a missing
/// adapter under `CI`, where lavapipe must be there.
fn skipped_without_gpu(out: &Output) -> bool {
    if out.status.success() {
        return false;
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no GPU adapter"), "unexpected failure: {err}");
    assert!(
        std::env::var_os("CI").is_none(),
        "GPU tests must run in CI: {err}"
    );
    eprintln!("SKIPPED: {err}");
    true
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("JSON")
}

/// The kinds every set holds (without a simulation).
const KINDS: [&str; 11] = [
    "mode-still",
    "mode-gif",
    "mode-strobe",
    "bode",
    "impedance",
    "apparent-mass",
    "transmissibility",
    "damper-power",
    "sweep",
    "table-modes",
    "table-params",
];

/// Runs `handarm-headless ARGS`, a `figures` run into `dir`, and reads the
/// manifest it wrote.
fn figures_manifest(args: &[&str], dir: &Path) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    json(&dir.join("figures.json"))
}

/// The manifest's `field` of every figure.
fn listed<'a>(manifest: &'a serde_json::Value, field: &str) -> BTreeSet<&'a str> {
    (manifest["figures"].as_array().expect("figures").iter())
        .map(|f| f[field].as_str().expect(field))
        .collect()
}

/// Checks a written set: the manifest lists exactly the files there, every
/// kind is present in every format, SVGs are vector only, PDFs are PDFs
/// with an embedded font, the modes CSV equals `modes --json` of the same
/// parameters, and index.md embeds every figure.
fn check_figure_set(dir: &Path, formats: &[&str], gifs: bool, params: &[&str]) {
    let manifest = json(&dir.join("figures.json"));
    let figures = manifest["figures"].as_array().expect("figures array");
    let mut listed = BTreeSet::new();
    let mut kinds = BTreeSet::new();
    for f in figures {
        let file = f["file"].as_str().expect("file");
        let kind = f["kind"].as_str().expect("kind");
        let format = f["format"].as_str().expect("format");
        let caption = f["caption"].as_str().expect("caption");
        assert!(caption.len() > 20, "{file}: caption `{caption}`");
        assert!(file.ends_with(&format!(".{format}")), "{file} is {format}");
        assert!(listed.insert(file.to_owned()), "{file} listed twice");
        kinds.insert((kind.to_owned(), format.to_owned()));
        let path = dir.join(file);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
        match format {
            "svg" => {
                let text = String::from_utf8(bytes).expect("utf-8 SVG");
                assert!(text.contains("<svg"), "{file}");
                for raster in ["<image", "base64", "data:image"] {
                    assert!(!text.contains(raster), "{file} holds a raster ({raster})");
                }
                assert!(text.contains("<path"), "{file}: no paths");
                assert!(text.contains("<text"), "{file}: no text");
            }
            "pdf" => {
                assert!(bytes.starts_with(b"%PDF-"), "{file}");
                let has = |s: &[u8]| bytes.windows(s.len()).any(|w| w == s);
                assert!(has(b"/FontFile"), "{file}: no embedded font");
            }
            "png" => assert!(bytes.starts_with(b"\x89PNG"), "{file}"),
            "gif" => assert!(bytes.starts_with(b"GIF89a"), "{file}"),
            _ => {}
        }
    }
    let on_disk: BTreeSet<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().into_string().expect("utf-8"))
        .filter(|n| n != "figures.json" && n != "index.md")
        .collect();
    assert_eq!(listed, on_disk, "the manifest lists exactly the files");
    for kind in KINDS {
        let wanted: Vec<&str> = match kind {
            "mode-gif" if !gifs => continue,
            "mode-gif" => vec!["gif"],
            "table-modes" | "table-params" => vec!["csv", "md", "tex"],
            _ => formats.to_vec(),
        };
        for format in wanted {
            assert!(
                kinds.contains(&(kind.to_owned(), format.to_owned())),
                "no {kind} as {format}"
            );
        }
    }
    check_modes_csv(dir, params);
    let index = std::fs::read_to_string(dir.join("index.md")).expect("index.md");
    for f in figures {
        let file = f["file"].as_str().expect("file");
        let stem = file.rsplit_once('.').expect("ext").0;
        if !f["kind"].as_str().expect("kind").starts_with("table") {
            assert!(
                index.contains(&format!("({stem}.")),
                "index.md lacks {file}"
            );
        }
    }
    assert!(
        index.contains("| mode | ω (rad/s)"),
        "index.md lacks the modes table"
    );
}

/// modes.csv against `modes --json`: the same numbers to the last digit,
/// each undamped mode beside the damped mode its shape matches best.
fn check_modes_csv(dir: &Path, params: &[&str]) {
    let mut args = params.to_vec();
    args.extend(["modes", "--json"]);
    let out = run(&args);
    assert!(out.status.success());
    let modes: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let csv = std::fs::read_to_string(dir.join("modes.csv")).expect("modes.csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("mode,omega_rad_s,freq_hz,sigma_1_s,omega_d_rad_s,omega_n_rad_s,zeta")
    );
    let undamped = modes["undamped"].as_array().expect("undamped");
    let damped = modes["damped"].as_array().expect("damped");
    let mac = modes["mac"].as_array().expect("mac");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), undamped.len(), "{csv}");
    for (i, row) in rows.iter().enumerate() {
        let cells: Vec<f64> = row.split(',').map(|c| c.parse().expect(c)).collect();
        let u = &undamped[i];
        assert_eq!(cells[0], (i + 1) as f64);
        assert_eq!(cells[1], u["omega_rad_s"].as_f64().expect("ω"));
        assert_eq!(cells[2], u["freq_hz"].as_f64().expect("f"));
        let row_mac: Vec<f64> = mac[i]
            .as_array()
            .expect("row")
            .iter()
            .map(|v| v.as_f64().expect("mac"))
            .collect();
        let j = (0..row_mac.len())
            .max_by(|&a, &b| row_mac[a].total_cmp(&row_mac[b]))
            .expect("a damped mode");
        let d = &damped[j];
        assert_eq!(cells[3], d["sigma_1_s"].as_f64().expect("σ"));
        assert_eq!(cells[4], d["omega_d_rad_s"].as_f64().expect("ω_d"));
        assert_eq!(cells[5], d["omega_n_rad_s"].as_f64().expect("ω_n"));
        assert_eq!(cells[6], d["zeta"].as_f64().expect("ζ"));
    }
}

#[test]
fn a_vector_set_needs_no_gpu_and_is_complete() {
    let dir = temp_dir("vector").join("report");
    let out = run(&[
        "figures",
        "--out",
        dir.to_str().expect("path"),
        "--formats",
        "svg,pdf",
        "--no-gif",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert!(text.starts_with("wrote "), "{text}");
    check_figure_set(&dir, &["svg", "pdf"], false, &[]);
    // Run again: the earlier set is replaced whole.
    let again = run(&[
        "figures",
        "--out",
        dir.to_str().expect("path"),
        "--formats",
        "svg",
        "--no-gif",
    ]);
    assert!(again.status.success());
    check_figure_set(&dir, &["svg"], false, &[]);
    std::fs::remove_dir_all(dir.parent().expect("parent")).ok();
}

#[test]
fn the_full_set_draws_pngs_and_gifs() {
    let dir = temp_dir("full").join("set");
    let out = run(&[
        "--preset",
        "undamped",
        "figures",
        "--out",
        dir.to_str().expect("path"),
        "--dpi",
        "100",
    ]);
    if skipped_without_gpu(&out) {
        return;
    }
    check_figure_set(
        &dir,
        &["png", "svg", "pdf"],
        true,
        &["--preset", "undamped"],
    );
    // 85 mm at 100 px/in is 335 px wide.
    let png = image::open(dir.join("mode-1.png")).expect("png").to_rgba8();
    assert_eq!(png.width(), 335);
    // The mode GIFs match the PNGs of the same frames (`render` draws the
    // same 48 frames at 640x480). Measured: mean up to 0.21, 99.9th
    // percentile up to 31.
    for n in ["1", "5"] {
        let frames = dir.parent().expect("parent").join(format!("frames-{n}"));
        let out = run(&[
            "--preset",
            "undamped",
            "render",
            "--mode",
            n,
            "--frames",
            "48",
            "--size",
            "640x480",
            "--png-dir",
            frames.to_str().expect("path"),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let gif = dir.join(format!("mode-{n}.gif"));
        let errors = check_gif_against_pngs(&gif, &frames, Bounds::FULL_SIZE);
        assert_eq!(errors.len(), 48);
    }
    std::fs::remove_dir_all(dir.parent().expect("parent")).ok();
}

#[test]
fn a_simulation_adds_trajectory_and_energy_figures() {
    // The seed arm and a network with fingers: one set builder for both.
    for model in [&[][..], &["--model", "report-fingers"][..]] {
        let dir = temp_dir("sim").join("set");
        let mut args: Vec<&str> = model.to_vec();
        args.extend([
            "figures",
            "--out",
            dir.to_str().expect("path"),
            "--formats",
            "svg",
            "--no-gif",
            "--simulate",
            "sine:amp=0.001,hz=20",
            "--duration",
            "0.3",
        ]);
        let manifest = figures_manifest(&args, &dir);
        let kinds = listed(&manifest, "kind");
        assert!(
            kinds.contains("trajectory") && kinds.contains("energy"),
            "{model:?}: {kinds:?}"
        );
        // q(t) names each moving coordinate as the model does.
        let q = std::fs::read_to_string(dir.join("trajectory.svg")).expect("trajectory.svg");
        assert!(q.contains(">palm<") && q.contains(">forearm<"), "{model:?}");
        assert_eq!(q.contains(">fingers<"), !model.is_empty(), "{model:?}");
        // A model with a link gets its rest-angle sweep unasked.
        assert!(
            dir.join("sweep-upper-arm.rest_angle.svg").is_file(),
            "{model:?}"
        );
        std::fs::remove_dir_all(dir.parent().expect("parent")).ok();
    }
}

#[test]
fn the_impedance_figure_shows_the_iso_band_and_measured_data() {
    let dir = temp_dir("data").join("set");
    let data = dir.parent().expect("parent").join("grip.csv");
    std::fs::write(&data, "hz,z_abs,z_deg\n10,150,30\n40,300,0\n200,190,20\n").expect("csv");
    let out = run(&[
        "figures",
        "--out",
        dir.to_str().expect("path"),
        "--formats",
        "svg",
        "--no-gif",
        "--data",
        data.to_str().expect("path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest = json(&dir.join("figures.json"));
    let caption = manifest["figures"]
        .as_array()
        .expect("array")
        .iter()
        .find(|f| f["kind"] == "impedance")
        .and_then(|f| f["caption"].as_str())
        .expect("impedance caption")
        .to_owned();
    assert!(caption.contains("ISO 10068 zh reference"), "{caption}");
    assert!(caption.contains("inside it in 6 of 18"), "{caption}");
    assert!(caption.contains("grip.csv"), "{caption}");
    let svg = std::fs::read_to_string(dir.join("impedance.svg")).expect("svg");
    assert!(
        svg.contains("ISO 10068 zh mean") && svg.contains("grip.csv"),
        "legend"
    );
    std::fs::remove_dir_all(dir.parent().expect("parent")).ok();
}

#[test]
fn bad_requests_are_one_line_and_leave_nothing() {
    let base = temp_dir("bad");
    let out = base.join("set");
    let out_s = out.to_str().expect("path");
    let e = user_error(&["figures", "--out", out_s, "--formats", "png,jpg"]);
    assert!(e.contains("--formats jpg: not one of png, svg, pdf"), "{e}");
    let e = user_error(&["figures", "--out", out_s, "--width-mm", "5"]);
    assert!(e.contains("--width-mm") && e.contains('5'), "{e}");
    let e = user_error(&["figures", "--out", out_s, "--dpi", "1e6"]);
    assert!(e.contains("dpi"), "{e}");
    let e = user_error(&["figures", "--out", out_s, "--sweep", "k9=1..2"]);
    assert!(e.contains("k9"), "{e}");
    let e = user_error(&["figures", "--out", out_s, "--iso-axis", "qh", "--no-gif"]);
    assert!(e.contains("--iso-axis qh"), "{e}");
    let missing = base.join("no/such/dir");
    let e = user_error(&[
        "figures",
        "--out",
        missing.to_str().expect("path"),
        "--no-gif",
    ]);
    assert!(e.contains("does not exist"), "{e}");
    // A directory of someone else's files is left alone.
    let theirs = base.join("thesis");
    std::fs::create_dir_all(&theirs).expect("dir");
    std::fs::write(theirs.join("chapter1.tex"), "mine").expect("write");
    let e = user_error(&[
        "figures",
        "--out",
        theirs.to_str().expect("path"),
        "--no-gif",
    ]);
    assert!(e.contains("chapter1.tex"), "{e}");
    assert_eq!(
        std::fs::read_to_string(theirs.join("chapter1.tex")).expect("kept"),
        "mine"
    );
    assert!(!out.exists(), "nothing written");
    let left: Vec<_> = std::fs::read_dir(&base)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(left.len(), 1, "no temporary directory left: {left:?}");
    std::fs::remove_dir_all(&base).ok();
}

/// The report arm's whole set (PNG, SVG, PDF, GIFs, tables) is complete:
/// the set `.ci/run` writes to `target/figures/` (`HANDARM_FIGURES_DIR`),
/// or else one this test writes itself. Without an adapter it fails
/// under `CI` and reports itself skipped elsewhere.
#[test]
fn the_ci_figure_set_is_complete() {
    let formats = ["png", "svg", "pdf"];
    if let Some(dir) = std::env::var_os("HANDARM_FIGURES_DIR") {
        check_figure_set(Path::new(&dir), &formats, true, &[]);
        return;
    }
    let dir = temp_dir("ci").join("set");
    let out = run(&["figures", "--out", dir.to_str().expect("path")]);
    if skipped_without_gpu(&out) {
        return;
    }
    check_figure_set(&dir, &formats, true, &[]);
    std::fs::remove_dir_all(dir.parent().expect("parent")).ok();
}

#[test]
fn a_network_gets_its_frequency_figures_tables_and_sweep() {
    let dir = temp_dir("network").join("model2");
    let model = ["--preset", "iso10068-c2-zh"];
    let mut args = model.to_vec();
    args.extend([
        "figures",
        "--out",
        dir.to_str().expect("path"),
        "--formats",
        "svg,pdf",
        "--no-gif",
        "--sweep",
        "palm-contact.k=1e4..1e5",
    ]);
    let manifest = figures_manifest(&args, &dir);
    let files = listed(&manifest, "file");
    for stem in [
        "mode-1",
        "strobe-1",
        "mode-2",
        "strobe-2",
        "bode-hand",
        "bode-fingers",
        "impedance",
        "impedance-shares",
        "apparent-mass",
        "transmissibility",
        "damper-power",
        "group-power",
        "sweep-palm-contact.k",
    ] {
        for ext in ["svg", "pdf"] {
            assert!(
                files.contains(format!("{stem}.{ext}").as_str()),
                "{stem}.{ext}"
            );
        }
    }
    // Two modes, two of each linkage picture, no GIF (--no-gif).
    let count = |prefix: &str| files.iter().filter(|f| f.starts_with(prefix)).count();
    assert_eq!((count("mode-"), count("strobe-")), (4, 4), "{files:?}");
    assert!(!files.iter().any(|f| f.ends_with(".gif")), "{files:?}");
    // The modes table is `modes --json`'s numbers; the values table names
    // every key with its value.
    check_modes_csv(&dir, &model);
    let params = std::fs::read_to_string(dir.join("params.csv")).expect("params.csv");
    assert!(
        params.contains("palm-contact.k,43635,N/m,\"stiffness, handle–hand (palm)\""),
        "{params}"
    );
    assert!(params.contains("finger-skin.mass,0.01,kg,mass moving with the handle (fingers)"));
    // The impedance caption counts the model's own axis, as iso10068 does.
    let iso = run(&["--preset", "iso10068-c2-zh", "iso10068", "--json"]);
    let iso: Value = serde_json::from_slice(&iso.stdout).expect("JSON");
    let inside = iso["bands"]
        .as_array()
        .expect("bands")
        .iter()
        .filter(|b| b["inside_abs"].as_bool() == Some(true))
        .count();
    let caption = manifest["figures"]
        .as_array()
        .expect("figures")
        .iter()
        .find(|f| f["file"] == "impedance.svg")
        .and_then(|f| f["caption"].as_str())
        .expect("impedance caption")
        .to_owned();
    assert!(
        caption.contains("ISO 10068 zh reference")
            && caption.contains(&format!("in {inside} of 18")),
        "{caption}"
    );
    let index = std::fs::read_to_string(dir.join("index.md")).expect("index.md");
    assert!(
        index.contains("the lumped network iso10068-c2-zh: bodies hand, fingers"),
        "{index}"
    );
    // A network's sweep takes its own keys; a run's spec is checked
    // before anything is written.
    for (extra, message) in [
        (
            &["--sweep", "k1=1..2"][..],
            "--sweep k1=1..2: unknown parameter `k1`",
        ),
        (
            &["--simulate", "free:mode=3,amp=0.001", "--duration", "0.1"][..],
            "`mode` = `3`: must be a whole number from 1 to 2",
        ),
    ] {
        let other = temp_dir("network-bad").join("set");
        let mut args = model.to_vec();
        args.extend([
            "figures",
            "--out",
            other.to_str().expect("path"),
            "--formats",
            "svg",
        ]);
        args.extend(extra);
        let e = user_error(&args);
        assert!(e.contains(message), "{e}");
        assert!(!other.exists(), "nothing written");
    }
    std::fs::remove_dir_all(dir.parent().expect("parent")).ok();
}
