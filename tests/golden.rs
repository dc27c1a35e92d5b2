//! Golden images: fixed phases of the report's five modes rendered on the
//! GPU and compared with committed PNGs under `tests/golden/`; and the
//! renderer's other promises that need a GPU (two prepared scenes in one
//! submission, the GIF palette's ramps matching its blending).
//!
//! The images were generated on lavapipe (Mesa's software Vulkan) at
//! 320x240. Bless new ones with `HANDARM_BLESS=1 cargo test --test golden`;
//! a failing comparison writes `target/golden-diff/<name>.png` (differing
//! pixels in red over a faded copy of the expected image).
//!
//! A comparison has two bounds: few pixels may differ by much (edges that
//! moved: another rasteriser's anti-aliasing), and the drawing's colour may
//! not drift on average (a missing or doubled sRGB encode, a wrong palette
//! colour: they move every pixel of a colour a little, under the per-pixel
//! bound).
//!
//! GPU tests need an adapter. In CI (`CI` set) a missing adapter fails the
//! test; elsewhere the tests report themselves skipped.

use std::path::{Path, PathBuf};

use handarm::draw::colour::{linear_from_srgb, srgb_from_linear, to_u8};
use handarm::draw::export::GifPalette;
use handarm::draw::render::{Gpu, Offscreen};
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion, UNIT_PEAK_M};
use handarm::draw::scene::layout::{Frame, Layout, build};
use handarm::draw::scene::{PALETTE, Primitive, Rect, Rgba, Scene, ViewOptions};
use handarm::physics::modal::network_modes;
use handarm::physics::network::builtin;
use handarm::physics::network::linear::Linear;

const SIZE: [u32; 2] = [320, 240];

/// A pixel differs when one channel moves by more than this. An edge that
/// shifts by a fraction of a pixel changes its anti-aliased pixels by about
/// that fraction of the edge's contrast; a line that appears or vanishes
/// changes them by the full contrast (the spring blue on white: 224).
const CHANNEL_TOLERANCE: u8 = 96;

/// How many pixels may differ. Measured on lavapipe (the report's mode 1,
/// drawn by the network's layout since 2026-12-21): an identical render
/// differs in 0 pixels, the whole picture shifted by 0.1 px in 2 and by
/// 0.25 px in 11, the palm drawn 2 mm (about 1 px) off in 35. The limit
/// sits between the 0.25 px shift and the misplaced palm. (Half a pixel is
/// not noise: it moves the pixel-snapped text by a whole pixel.)
const PIXEL_LIMIT: usize = 24;

/// The largest colour bias allowed, levels: per channel, the mean signed
/// difference over the drawing's pixels (those not background in the
/// expected image). Anti-aliasing differences move edges both ways and
/// cancel; a colour error moves every pixel of that colour one way.
/// Measured on lavapipe (the report's mode 1): a 0.1 px shift 0.08, a
/// 0.25 px shift 0.89; the springs drawn in the damper's grey 3.95, a
/// doubled sRGB encode 43.8, a missing one 49.7. The limit sits near the
/// geometric mean of the 0.25 px shift and the grey springs, a factor 2
/// from each.
const BIAS_LIMIT: f64 = 1.9;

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
    gpu: Gpu,
    target: Offscreen,
}

fn setup() -> Option<Setup> {
    let gpu = gpu()?;
    let target = Offscreen::new(&gpu, SIZE).expect("target");
    Some(Setup { gpu, target })
}

/// Mode `r` of a built-in model at phase 90° (its extreme), drawn with
/// `view` for a picture of `size`, with `nudge` (m, drawn) added to
/// coordinate `c`'s displacement.
fn mode_scene(
    preset: &str,
    r: usize,
    view: &ViewOptions,
    size: [u32; 2],
    nudge: Option<(usize, f64)>,
) -> Scene {
    let n = builtin::load(preset).expect("built-in").network(preset);
    let lin = Linear::new(&n);
    let modes = network_modes(&lin).expect("solves");
    let anim = ModeAnimation::of_mode(&lin, &modes, r, ModeMotion::Undamped).expect("mode");
    let scale = 0.035 / UNIT_PEAK_M;
    let mut pose = anim.pose_at(anim.period_s() / 4.0);
    if let Some((c, drawn_m)) = nudge {
        pose.q[c] += drawn_m / scale;
    }
    let caption = vec![format!("{preset} mode {r}, phase 90°")];
    build(&Frame {
        network: &n,
        layout: &Layout::of(&n),
        pose: &pose,
        scale,
        overlays: &[],
        caption: &caption,
        view,
        aspect: size[0] as f64 / size[1] as f64,
    })
}

fn render(s: &Setup, scene: &Scene) -> Vec<u8> {
    let mut pixels = Vec::new();
    s.target.render(&s.gpu, scene, &mut pixels).expect("render");
    pixels
}

/// The report arm's mode `r` at phase 90°, rendered at [`SIZE`] with `pan`
/// and `nudge`.
fn render_mode(s: &Setup, r: usize, pan: [f64; 2], nudge: Option<(usize, f64)>) -> Vec<u8> {
    let view = ViewOptions {
        pan,
        ..ViewOptions::default()
    };
    render(s, &mode_scene("report", r, &view, SIZE, nudge))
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

/// The colour bias of `actual` against `expected` (see [`BIAS_LIMIT`]):
/// the largest over R, G, B of the mean signed difference over the pixels
/// not background in `expected`.
fn colour_bias(expected: &[u8], actual: &[u8]) -> f64 {
    let bg = PALETTE.background.map(to_u8);
    let mut sum = [0i64; 3];
    let mut n = 0i64;
    for (p, q) in expected.chunks_exact(4).zip(actual.chunks_exact(4)) {
        if p[..3] != bg[..3] {
            for (i, s) in sum.iter_mut().enumerate() {
                *s += q[i] as i64 - p[i] as i64;
            }
            n += 1;
        }
    }
    sum.iter()
        .map(|s| (*s as f64 / n.max(1) as f64).abs())
        .fold(0.0, f64::max)
}

/// What is wrong with `actual` as a copy of `expected`, if anything.
struct Verdict {
    mask: Vec<bool>,
    differing: usize,
    bias: f64,
}

impl Verdict {
    fn of(expected: &[u8], actual: &[u8]) -> Verdict {
        let mask = differing(expected, actual);
        Verdict {
            differing: mask.iter().filter(|&&b| b).count(),
            bias: colour_bias(expected, actual),
            mask,
        }
    }

    fn passes(&self) -> bool {
        self.differing <= PIXEL_LIMIT && self.bias <= BIAS_LIMIT
    }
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
    let v = Verdict::of(&expected, pixels);
    let exact = expected
        .chunks_exact(4)
        .zip(pixels.chunks_exact(4))
        .filter(|(p, q)| p != q);
    eprintln!(
        "{name}: {} pixels not identical, {} over the tolerance, colour bias {:.3}",
        exact.count(),
        v.differing,
        v.bias
    );
    if !v.passes() {
        write_diff(name, &expected, &v.mask);
        panic!(
            "{name}: {} pixels differ (limit {PIXEL_LIMIT}), colour bias {:.2} levels (limit {BIAS_LIMIT}); diff in target/golden-diff/{name}.png",
            v.differing, v.bias
        );
    }
}

#[test]
fn report_modes_match_their_golden_images() {
    let Some(s) = setup() else { return };
    for r in 1..=5 {
        let pixels = render_mode(&s, r, [0.0, 0.0], None);
        check(&format!("report_mode{r}_phase90"), &pixels);
    }
}

#[test]
fn tolerance_accepts_subpixel_shifts_and_rejects_a_misplaced_body() {
    let Some(s) = setup() else { return };
    let reference = render_mode(&s, 1, [0.0, 0.0], None);
    let verdict = |other: &[u8]| Verdict::of(&reference, other);

    let same = verdict(&render_mode(&s, 1, [0.0, 0.0], None));
    assert_eq!(
        (same.differing, same.bias),
        (0, 0.0),
        "rendering is deterministic"
    );
    // Rasteriser noise: the whole picture a fraction of a pixel off.
    for frac in [0.1, 0.25] {
        let shift = frac / SIZE[0] as f64;
        let v = verdict(&render_mode(&s, 1, [shift, shift * 0.7], None));
        eprintln!(
            "shift {frac} px: {} pixels differ, bias {:.3}",
            v.differing, v.bias
        );
        assert!(v.passes(), "a {frac}-pixel shift must pass");
    }
    // The palm drawn 2 mm (about 1 px) off.
    let v = verdict(&render_mode(&s, 1, [0.0, 0.0], Some((0, 0.002))));
    eprintln!("palm 2 mm off: {} pixels differ", v.differing);
    assert!(
        v.differing > PIXEL_LIMIT && !v.passes(),
        "a misplaced body must fail: only {} differ",
        v.differing
    );
}

/// Every colour channel mapped through `f` (0..=1 to 0..=1).
fn recode(pixels: &[u8], f: impl Fn(f32) -> f32) -> Vec<u8> {
    pixels
        .chunks_exact(4)
        .flat_map(|p| {
            [
                f(p[0] as f32 / 255.0),
                f(p[1] as f32 / 255.0),
                f(p[2] as f32 / 255.0),
            ]
            .map(to_u8)
            .into_iter()
            .chain([p[3]])
        })
        .collect()
}

/// The scene with every primitive colour `from` replaced by `to`.
fn recolour(mut scene: Scene, from: Rgba, to: Rgba) -> Scene {
    let swap = |c: &mut Rgba| {
        if c[..3] == from[..3] {
            c[..3].copy_from_slice(&to[..3]);
        }
    };
    for p in &mut scene.primitives {
        match p {
            Primitive::Segment { color, .. } | Primitive::Text { color, .. } => swap(color),
            Primitive::Disc { fill, stroke, .. } | Primitive::RoundedBox { fill, stroke, .. } => {
                swap(fill);
                swap(stroke);
            }
        }
    }
    scene
}

#[test]
fn tolerance_rejects_a_recoloured_picture() {
    let Some(s) = setup() else { return };
    let golden = load(&golden_path("report_mode1_phase90"));
    let scene = mode_scene("report", 1, &ViewOptions::default(), SIZE, None);
    let cases = [
        // The stored bytes encoded once more (sRGB applied twice) ...
        ("a doubled sRGB encode", recode(&golden, srgb_from_linear)),
        // ... or not at all (linear values stored as if encoded).
        ("a missing sRGB encode", recode(&golden, linear_from_srgb)),
        (
            "the springs in the damper's grey",
            render(&s, &recolour(scene, PALETTE.spring, PALETTE.damper)),
        ),
    ];
    for (what, pixels) in cases {
        let v = Verdict::of(&golden, &pixels);
        eprintln!("{what}: {} pixels differ, bias {:.2}", v.differing, v.bias);
        // Every one of them slips under the per-pixel bound: the colour
        // bound is what catches it.
        assert!(v.differing <= PIXEL_LIMIT, "{what}: {} differ", v.differing);
        assert!(!v.passes(), "{what} must fail: bias only {:.2}", v.bias);
    }
}

#[test]
fn two_prepared_scenes_draw_in_one_submission_as_each_alone() {
    let Some(s) = setup() else { return };
    let size_b = [240, 120];
    let a = mode_scene("report", 1, &ViewOptions::default(), SIZE, None);
    let transparent = ViewOptions {
        transparent: true,
        ..ViewOptions::default()
    };
    let b = mode_scene("report", 3, &transparent, size_b, None);
    let target_b = Offscreen::new(&s.gpu, size_b).expect("target");
    let alone_a = render(&s, &a);
    let mut alone_b = Vec::new();
    target_b.render(&s.gpu, &b, &mut alone_b).expect("render");

    // Both prepared before either is drawn, drawn by one encoder, one
    // submission: neither's buffers may hold the other's scene.
    let renderer = s.gpu.renderer();
    let prepared_a = renderer.prepare(&s.gpu, &a, SIZE);
    let prepared_b = renderer.prepare(&s.gpu, &b, size_b);
    let mut encoder = s
        .gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("two scenes"),
        });
    s.target.encode(&s.gpu, &mut encoder, &prepared_a);
    target_b.encode(&s.gpu, &mut encoder, &prepared_b);
    s.gpu.queue.submit([encoder.finish()]);
    let (mut got_a, mut got_b) = (Vec::new(), Vec::new());
    s.target
        .read(&s.gpu, &prepared_a, &mut got_a)
        .expect("read");
    target_b
        .read(&s.gpu, &prepared_b, &mut got_b)
        .expect("read");
    assert!(
        got_a == alone_a,
        "scene A drawn beside B differs from A alone"
    );
    assert!(
        got_b == alone_b,
        "scene B drawn beside A differs from B alone"
    );
    assert!(alone_a != alone_b[..], "two different pictures");
    // B is transparent around the drawing, A is not.
    assert_eq!((alone_a[3], alone_b[3]), (255, 0));
}

#[test]
fn gif_ramps_hold_the_renderers_blends() {
    let Some(s) = setup() else { return };
    let gif = GifPalette::new(&PALETTE);
    let target = Offscreen::new(&s.gpu, [8, 8]).expect("target");
    let view = Rect {
        min: glam::Vec2::ZERO,
        max: glam::Vec2::ONE,
    };
    // The whole target covered by each of `fills` in turn.
    let render = |fills: &[[f32; 4]]| {
        let scene = Scene {
            view,
            background: Some(PALETTE.background),
            primitives: fills
                .iter()
                .map(|&fill| Primitive::RoundedBox {
                    center: glam::Vec2::splat(0.5),
                    half: glam::Vec2::ONE,
                    angle: 0.0,
                    corner: 0.0,
                    fill,
                    stroke: [0.0; 4],
                    stroke_width: 0.0,
                })
                .collect(),
        };
        let mut pixels = Vec::new();
        target.render(&s.gpu, &scene, &mut pixels).expect("render");
        [pixels[4 * 27], pixels[4 * 27 + 1], pixels[4 * 27 + 2]]
    };
    // How far a drawn colour is from the nearest palette colour (the
    // largest channel difference).
    let distance = |drawn: [u8; 3]| {
        gif.rgb
            .chunks_exact(3)
            .map(|c| (0..3).map(|k| c[k].abs_diff(drawn[k])).max().unwrap_or(0))
            .min()
            .unwrap_or(u8::MAX)
    };
    let with_alpha = |c: [f32; 4], alpha: f32| [c[0], c[1], c[2], alpha];
    let mut between = 0;
    for colour in PALETTE.colours().into_iter().skip(1) {
        // The palette's own steps (quarters of alpha) are in it, to the
        // rounding of one level.
        for alpha in [0.25, 0.5, 0.75, 1.0] {
            let drawn = render(&[with_alpha(colour, alpha)]);
            assert!(
                distance(drawn) <= 1,
                "{colour:?} at alpha {alpha} renders as {drawn:?}, which the GIF palette lacks"
            );
        }
        // Coverage between the steps falls between two palette colours:
        // an edge pixel is at most half a step of alpha (1/8) off, which
        // gamma makes largest next to full cover. Measured on lavapipe:
        // at most 36 levels, the spring's blue at 7/8 (red channel 104,
        // between 140 at 3/4 and 31 at 1). With the former 8 steps the same
        // arithmetic gives 26 (blue at 15/16: 78, between 104 and 31).
        for eighth in [1, 3, 5, 7] {
            let drawn = render(&[with_alpha(colour, eighth as f32 / 8.0)]);
            between = between.max(distance(drawn));
        }
    }
    assert!(between <= 40, "between the steps: {between} levels off");
    // The ink outline's edge over the fills it encloses is in it too.
    for fill in PALETTE.outlined() {
        for alpha in [0.25, 0.5, 0.75] {
            let drawn = render(&[fill, with_alpha(PALETTE.ink, alpha)]);
            assert!(
                distance(drawn) <= 1,
                "ink at alpha {alpha} over {fill:?} renders as {drawn:?}, which the GIF palette lacks"
            );
        }
    }
}

/// One line of large text across a `size` target.
fn text_scene(text: &str, size: [u32; 2]) -> Scene {
    let view = Rect {
        min: glam::Vec2::ZERO,
        max: glam::Vec2::new(size[0] as f32, size[1] as f32),
    };
    Scene {
        view,
        background: Some(PALETTE.background),
        primitives: vec![Primitive::Text {
            pos: glam::Vec2::new(4.0, size[1] as f32 / 2.0),
            text: text.to_owned(),
            size: size[1] as f32 * 0.8,
            color: PALETTE.text,
            anchor: [0.0, 0.5],
        }],
    }
}

#[test]
fn a_full_glyph_atlas_starts_over_without_disturbing_prepared_scenes() {
    let Some(s) = setup() else { return };
    let a = mode_scene("report", 1, &ViewOptions::default(), SIZE, None);
    let alone_a = render(&s, &a);
    let renderer = s.gpu.renderer();
    let prepared_a = renderer.prepare(&s.gpu, &a, SIZE);

    // 52 letters at 200 px fill most of the 1024² atlas; the same at 190 px
    // do not fit beside them, so the atlas starts over (a new texture of
    // the same side) while A waits to be drawn.
    let letters: String = ('A'..='Z').chain('a'..='z').collect();
    let before = renderer.atlas_generation();
    let mut pixels = Vec::new();
    for height in [250, 238] {
        let scene = text_scene(&letters, [8192, height]);
        let target = Offscreen::new(&s.gpu, [8192, height]).expect("target");
        target.render(&s.gpu, &scene, &mut pixels).expect("render");
    }
    assert!(
        renderer.atlas_generation() > before,
        "the atlas started over"
    );
    let mut got_a = Vec::new();
    let mut encoder = s
        .gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("after the atlas started over"),
        });
    s.target.encode(&s.gpu, &mut encoder, &prepared_a);
    s.gpu.queue.submit([encoder.finish()]);
    s.target
        .read(&s.gpu, &prepared_a, &mut got_a)
        .expect("read");
    assert!(got_a == alone_a, "A's glyphs were overwritten");
}

#[test]
fn text_too_big_for_the_glyph_atlas_grows_it() {
    let Some(s) = setup() else { return };
    let renderer = s.gpu.renderer();
    // 62 letters and digits at 256 px, some beyond the right edge (laid
    // out all the same): about 2 Mpx of glyphs, more than a 1024² atlas
    // holds on its own.
    let size = [8192, 320];
    let letters: String = ('A'..='Z').chain('a'..='z').chain('0'..='9').collect();
    let big = text_scene(&letters, size);
    let target = Offscreen::new(&s.gpu, size).expect("target");
    let (mut first, mut second) = (Vec::new(), Vec::new());
    let before = renderer.atlas_generation();
    target.render(&s.gpu, &big, &mut first).expect("render");
    assert!(
        renderer.atlas_generation() > before,
        "the atlas started over"
    );
    // Again, now that every glyph is in the grown atlas from the start: the
    // picture drawn through the start-over is the same.
    let after = renderer.atlas_generation();
    target.render(&s.gpu, &big, &mut second).expect("render");
    assert_eq!(renderer.atlas_generation(), after, "it fits now");
    assert!(first == second, "text drawn across a start-over differs");
    let inked = first.chunks_exact(4).filter(|p| p[0] < 128).count();
    assert!(inked > 100_000, "the letters show: {inked} dark pixels");
}

#[test]
fn network_modes_match_their_golden_images() {
    let Some(s) = setup() else { return };
    for (preset, r) in [
        ("iso10068-c2-zh", 1),
        ("iso10068-c2-zh", 2),
        ("report-fingers", 1),
        ("report-fingers", 2),
    ] {
        let pixels = render(
            &s,
            &mode_scene(preset, r, &ViewOptions::default(), SIZE, None),
        );
        check(&format!("{preset}_mode{r}_phase90"), &pixels);
    }
}

#[test]
fn network_goldens_catch_a_wrong_colour_and_a_misplaced_body() {
    let Some(s) = setup() else { return };
    let reference = render(
        &s,
        &mode_scene("iso10068-c2-zh", 2, &ViewOptions::default(), SIZE, None),
    );
    // The fingers (coordinate 1) filled in the palm's colour.
    let wrong = recolour(
        mode_scene("iso10068-c2-zh", 2, &ViewOptions::default(), SIZE, None),
        PALETTE.branch,
        PALETTE.mass,
    );
    let v = Verdict::of(&reference, &render(&s, &wrong));
    eprintln!(
        "fingers in the palm's colour: {} pixels, bias {:.2}",
        v.differing, v.bias
    );
    assert!(!v.passes(), "a wrong fill must fail");
    // The fingers drawn 3 mm (about 1.5 px) off.
    let moved = render(
        &s,
        &mode_scene(
            "iso10068-c2-zh",
            2,
            &ViewOptions::default(),
            SIZE,
            Some((1, 0.003)),
        ),
    );
    let v = Verdict::of(&reference, &moved);
    eprintln!(
        "fingers 3 mm off: {} pixels, bias {:.2}",
        v.differing, v.bias
    );
    assert!(!v.passes(), "a misplaced body must fail");
}
