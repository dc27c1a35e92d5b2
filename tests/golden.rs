//! Golden images: fixed phases of the report's five modes rendered on the
//! GPU and compared with committed PNGs under `tests/golden/`.
//!
//! The images were generated on lavapipe (Mesa's software Vulkan) at
//! 320x240 with one sample per pixel, the renderer's deterministic option.
//! Bless new ones with `HANDARM_BLESS=1 cargo test --test golden`; a failing
//! comparison writes `target/golden-diff/<name>.png` (differing pixels in
//! red over a faded copy of the expected image).
//!
//! GPU tests need an adapter. In CI (`CI` set) a missing adapter fails the
//! test; elsewhere the tests report themselves skipped.

use std::path::{Path, PathBuf};

use handarm::draw::animate::{ModeAnimation, ModeMotion, UNIT_PEAK_M};
use handarm::draw::render::{Gpu, OFFSCREEN_FORMAT, Offscreen, Renderer};
use handarm::draw::scene::{self, Frame, Layout, ViewOptions};
use handarm::{Model, Modes, Params};

const SIZE: [u32; 2] = [320, 240];

/// A pixel differs when one channel moves by more than this. An edge that
/// shifts by a fraction of a pixel changes its anti-aliased pixels by about
/// that fraction of the edge's contrast; a line that appears or vanishes
/// changes them by the full contrast (the spring blue on white: 224).
const CHANNEL_TOLERANCE: u8 = 96;

/// How many pixels may differ. Measured on lavapipe (mode 1): an identical
/// render differs in 0 pixels, the whole picture shifted by 0.1 px in 0 and
/// by 0.25 px in 10, k1 drawn with one zig-zag point fewer in 56. The limit
/// sits at their geometric mean, a factor 2.4 from each. (Half a pixel is
/// not noise: it moves the pixel-snapped text by a whole pixel.)
const PIXEL_LIMIT: usize = 24;

fn gpu() -> Option<Gpu> {
    match Gpu::headless() {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("CI").is_some() => panic!("GPU tests must run in CI: {e}"),
        Err(e) => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

struct Setup {
    params: Params,
    model: Model,
    modes: Modes,
    gpu: Gpu,
    renderer: Renderer,
    target: Offscreen,
}

fn setup() -> Option<Setup> {
    let gpu = gpu()?;
    let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, 1);
    let target = Offscreen::new(&gpu, &renderer, SIZE).expect("target");
    let params = Params::preset("report").expect("report");
    let model = Model::new(params);
    let modes = Modes::of(&model.linearise()).expect("solves");
    Some(Setup {
        params,
        model,
        modes,
        gpu,
        renderer,
        target,
    })
}

/// Mode `r` at phase 90° (its extreme), drawn with `layout` and `pan`.
fn render_mode(s: &mut Setup, r: usize, layout: &Layout, pan: [f64; 2]) -> Vec<u8> {
    let anim = ModeAnimation::new(&s.model, &s.modes, r, ModeMotion::Undamped).expect("mode");
    let pose = anim.pose_at(anim.period_s() / 4.0);
    let view = ViewOptions {
        pan,
        ..ViewOptions::default()
    };
    let caption = vec![format!("mode {r}, phase 90°")];
    let scene = scene::build(&Frame {
        params: &s.params,
        layout,
        pose,
        scale: 0.035 / UNIT_PEAK_M,
        overlays: &[],
        caption: &caption,
        view: &view,
        aspect: SIZE[0] as f64 / SIZE[1] as f64,
    });
    let mut pixels = Vec::new();
    s.target
        .render(&s.gpu, &mut s.renderer, &scene, &mut pixels)
        .expect("render");
    pixels
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

/// Pixels whose largest channel difference exceeds CHANNEL_TOLERANCE.
fn differing(a: &[u8], b: &[u8]) -> Vec<bool> {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .map(|(p, q)| {
            p.iter()
                .zip(q)
                .any(|(x, y)| x.abs_diff(*y) > CHANNEL_TOLERANCE)
        })
        .collect()
}

fn write_diff(name: &str, expected: &[u8], mask: &[bool]) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden-diff");
    std::fs::create_dir_all(&dir).expect("diff dir");
    let mut out = Vec::with_capacity(expected.len());
    for (p, &bad) in expected.chunks_exact(4).zip(mask) {
        if bad {
            out.extend_from_slice(&[255, 0, 0, 255]);
        } else {
            out.extend(p[..3].iter().map(|c| 255 - (255 - c) / 4));
            out.push(255);
        }
    }
    image::save_buffer(
        dir.join(format!("{name}.png")),
        &out,
        SIZE[0],
        SIZE[1],
        image::ExtendedColorType::Rgba8,
    )
    .expect("write diff");
}

fn load(path: &Path) -> Vec<u8> {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with HANDARM_BLESS=1)", path.display()))
        .to_rgba8();
    assert_eq!(img.dimensions(), (SIZE[0], SIZE[1]), "{}", path.display());
    img.into_raw()
}

/// Compares with the golden image, blessing it when asked.
fn check(name: &str, pixels: &[u8]) {
    let path = golden_path(name);
    if std::env::var_os("HANDARM_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().expect("golden dir")).expect("golden dir");
        image::save_buffer(
            &path,
            pixels,
            SIZE[0],
            SIZE[1],
            image::ExtendedColorType::Rgba8,
        )
        .expect("bless");
        return;
    }
    let expected = load(&path);
    let mask = differing(&expected, pixels);
    let count = mask.iter().filter(|&&b| b).count();
    if count > PIXEL_LIMIT {
        write_diff(name, &expected, &mask);
        panic!(
            "{name}: {count} pixels differ (limit {PIXEL_LIMIT}); diff in target/golden-diff/{name}.png"
        );
    }
}

#[test]
fn report_modes_match_their_golden_images() {
    let Some(mut s) = setup() else { return };
    let layout = Layout::default();
    for r in 1..=5 {
        let pixels = render_mode(&mut s, r, &layout, [0.0, 0.0]);
        check(&format!("report_mode{r}_phase90"), &pixels);
    }
}

#[test]
fn tolerance_accepts_subpixel_shifts_and_rejects_a_wrong_spring() {
    let Some(mut s) = setup() else { return };
    let layout = Layout::default();
    let reference = render_mode(&mut s, 1, &layout, [0.0, 0.0]);
    let count = |other: &[u8]| differing(&reference, other).iter().filter(|&&b| b).count();

    assert_eq!(
        count(&render_mode(&mut s, 1, &layout, [0.0, 0.0])),
        0,
        "rendering is deterministic"
    );
    // Rasteriser noise: the whole picture a fraction of a pixel off.
    for frac in [0.1, 0.25] {
        let shift = frac / SIZE[0] as f64;
        let n = count(&render_mode(&mut s, 1, &layout, [shift, shift * 0.7]));
        eprintln!("shift {frac} px: {n} pixels differ");
        assert!(
            n <= PIXEL_LIMIT,
            "a {frac}-pixel shift must pass: {n} differ"
        );
    }
    // k1 drawn one link off.
    let mut wrong = layout;
    wrong.coils[0] -= 1;
    let n = count(&render_mode(&mut s, 1, &wrong, [0.0, 0.0]));
    eprintln!("k1 one link off: {n} pixels differ");
    assert!(
        n > PIXEL_LIMIT,
        "a spring one link off must fail: only {n} differ"
    );
}
