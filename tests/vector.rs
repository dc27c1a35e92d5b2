//! The vector backends against the GPU renderer and against their own
//! promises.
//!
//! - The SVG of a scene, rasterised by resvg (with the bundled font), looks
//!   like the GPU's PNG of the same scene at the same pixel size: a mean
//!   and a percentile bound on the difference, and a picture with one
//!   colour changed or its text moved fails them.
//! - The SVG is vector only (no `<image>`, no base64), parses with usvg and
//!   draws each spring and each curve as one `<path>`.
//! - The PDF is a PDF with the font embedded (with a ToUnicode map) and a
//!   page of the asked size in points.
//!
//! The comparisons need a GPU adapter. In CI (`CI` set) a missing adapter
//! fails them; elsewhere they report themselves skipped. Every picture
//! compared is written to `target/vector/` to look at.

use std::path::{Path, PathBuf};

use handarm::draw::export::movie::write_scene_png;
use handarm::draw::figure::plot::{self, Marker, Panel, Plot, SERIES_COLOURS, Series, Style};
use handarm::draw::render::Gpu;
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion, UNIT_PEAK_M};
use handarm::draw::scene::layout::{Frame, Layout, build};
use handarm::draw::scene::{Overlay, PALETTE, Primitive, Scene, ViewOptions};
use handarm::draw::vector::{pdf, svg};
use handarm::physics::modal::network_modes;
use handarm::physics::network::builtin;
use handarm::physics::network::linear::Linear;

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

fn out_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/vector");
    std::fs::create_dir_all(&dir).expect("output dir");
    dir
}

/// The report preset's mode 1 at one extreme with the other overlaid, as
/// `handarm-headless render --png` draws it, for a figure `size_mm` wide
/// and high.
fn linkage_scene(size_mm: [f64; 2]) -> Scene {
    let network = builtin::load("report").expect("built-in").network("report");
    let lin = Linear::new(&network);
    let modes = network_modes(&lin).expect("solves");
    let anim = ModeAnimation::of_mode(&lin, &modes, 1, ModeMotion::Undamped).expect("mode 1");
    let [a, b] = anim.extremes();
    let overlay = [Overlay {
        pose: b,
        color: PALETTE.extreme_b,
        alpha: 0.7,
    }];
    let caption = vec![
        "Mode 1 & its extremes".to_owned(),
        "shape scaled to 35 mm peak; both extremes (the second in green)".to_owned(),
    ];
    build(&Frame {
        network: &network,
        layout: &Layout::of(&network),
        pose: &a,
        scale: 0.035 / UNIT_PEAK_M,
        overlays: &overlay,
        caption: &caption,
        view: &ViewOptions::default(),
        aspect: size_mm[0] / size_mm[1],
    })
}

/// Line series of the plot scene.
const PLOT_CURVES: usize = 2;

/// Points per millimetre.
const PT_PER_MM: f64 = 72.0 / 25.4;

/// A small plot for a figure `size_mm` wide and high: two curves on log
/// axes, one series of markers, a marker line and a legend.
fn plot_scene(size_mm: [f64; 2]) -> Scene {
    let curve = |f: fn(f64) -> f64| -> Vec<[f64; 2]> {
        (0..=120)
            .map(|i| {
                let x = 10f64.powf(i as f64 / 40.0);
                [x, f(x)]
            })
            .collect()
    };
    let p = Plot {
        title: vec!["Transmissibility of the palm (fit, <test>)".to_owned()],
        x_label: "frequency f, Hz".to_owned(),
        x_log: true,
        x_range: None,
        panels: vec![Panel {
            y_label: "|T|".to_owned(),
            y_log: true,
            y_step: None,
            series: vec![
                Series {
                    label: "x1".to_owned(),
                    points: curve(|x| {
                        1.0 / ((1.0 - (x / 30.0).powi(2)).powi(2) + 0.04 * (x / 30.0).powi(2))
                            .sqrt()
                    }),
                    color: SERIES_COLOURS[0],
                    style: Style::Line,
                },
                Series {
                    label: "x2".to_owned(),
                    points: curve(|x| 1.0 / (1.0 + (x / 80.0).powi(2))),
                    color: SERIES_COLOURS[1],
                    style: Style::Line,
                },
                Series {
                    label: "measured".to_owned(),
                    points: vec![[3.0, 1.1], [10.0, 1.3], [30.0, 3.5], [100.0, 0.3]],
                    color: SERIES_COLOURS[2],
                    style: Style::Markers,
                },
            ],
        }],
        markers: vec![Marker {
            x: 30.0,
            label: "f1".to_owned(),
            color: plot::INK,
        }],
        legend_extra: vec![],
    };
    let size_pt = size_mm.map(|m| m * PT_PER_MM);
    plot::build(&p, size_pt)
}

/// RGBA8 pixels of a PNG.
fn read_png(path: &Path) -> Vec<u8> {
    image::open(path).expect("png").to_rgba8().into_raw()
}

/// The SVG rasterised by resvg at `size_px`, RGBA8 straight alpha.
fn rasterise(doc: &str, size_px: [u32; 2]) -> Vec<u8> {
    let tree = resvg::usvg::Tree::from_str(doc, &pdf::svg_options()).expect("the SVG parses");
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size_px[0], size_px[1]).expect("pixmap");
    let s = tree.size();
    let t = resvg::tiny_skia::Transform::from_scale(
        size_px[0] as f32 / s.width(),
        size_px[1] as f32 / s.height(),
    );
    resvg::render(&tree, t, &mut pixmap.as_mut());
    pixmap
        .pixels()
        .iter()
        .flat_map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue(), c.alpha()]
        })
        .collect()
}

fn write_rgba(path: &Path, pixels: &[u8], size_px: [u32; 2]) {
    image::save_buffer(
        path,
        pixels,
        size_px[0],
        size_px[1],
        image::ColorType::Rgba8,
    )
    .expect("write png");
}

/// How far two pictures are apart.
#[derive(Debug, Clone, Copy)]
struct Difference {
    /// Mean over pixels and colour channels of |Δ|, levels.
    mean: f64,
    /// The 99.9th percentile, over 4×4-pixel blocks, of the block's
    /// largest channel |Δ| (block means compared), levels.
    local: f64,
}

/// The mean error may be this large, levels. Measured on lavapipe: the
/// linkage 1.24, the plot 0.89; the linkage with its text moved 3 px 2.55,
/// with a background 15 levels too dark 15.0 (while its local error, 47,
/// passes).
/// What remains between two right pictures is anti-aliasing: the GPU blends
/// coverage and translucent colours in linear light, resvg (like every SVG
/// viewer) in sRGB, and the GPU snaps glyphs to whole pixels.
const MEAN_LIMIT: f64 = 2.0;

/// The local error may be this large, levels. Blocks of 4×4 pixels average
/// out where an anti-aliased edge falls (per pixel, right pictures reach
/// 108 levels at the 99.9th percentile, wrong ones 169); a wrong colour or
/// a moved label does not average out. Measured on lavapipe: right
/// pictures 39 (linkage) and 31 (plot); springs or a curve recoloured 80
/// and 113, text moved by 3 px 87 and 85. The limit sits near the
/// geometric mean of 39 and 80, a factor 1.4 from each.
const LOCAL_LIMIT: f64 = 56.0;

/// Block means of the RGB channels over `b`×`b` pixels.
fn block_means(p: &[u8], size: [u32; 2], b: u32) -> Vec<[f64; 3]> {
    let (w, h) = (size[0] / b, size[1] / b);
    let mut out = vec![[0.0; 3]; (w * h) as usize];
    let share = 1.0 / f64::from(b * b);
    for y in 0..h * b {
        for x in 0..w * b {
            let i = ((y * size[0] + x) * 4) as usize;
            let o = &mut out[((y / b) * w + x / b) as usize];
            for c in 0..3 {
                o[c] += f64::from(p[i + c]) * share;
            }
        }
    }
    out
}

fn difference(a: &[u8], b: &[u8], size: [u32; 2]) -> Difference {
    assert_eq!(a.len(), b.len());
    let sum: u64 = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .map(|(p, q)| (0..3).map(|c| u64::from(p[c].abs_diff(q[c]))).sum::<u64>())
        .sum();
    let mut local: Vec<f64> = block_means(a, size, 4)
        .iter()
        .zip(&block_means(b, size, 4))
        .map(|(p, q)| (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f64::max))
        .collect();
    local.sort_by(f64::total_cmp);
    let n = local.len();
    Difference {
        mean: sum as f64 / (3 * a.len() / 4) as f64,
        local: local[(n * 999 / 1000).min(n - 1)],
    }
}

impl Difference {
    fn within_limits(&self) -> bool {
        self.mean <= MEAN_LIMIT && self.local <= LOCAL_LIMIT
    }
}

/// Renders `scene` on the GPU and its SVG (and each of `variants`' SVGs)
/// with resvg at `size_px`, writes all of them under target/vector/, and
/// returns the difference of each SVG picture from the GPU picture, the
/// scene's own first.
fn compare(
    gpu: &Gpu,
    name: &str,
    scene: &Scene,
    variants: &[(&str, Scene)],
    size_px: [u32; 2],
    size_mm: [f64; 2],
) -> Vec<Difference> {
    let dir = out_dir();
    let png = dir.join(format!("{name}-gpu.png"));
    write_scene_png(gpu, scene, size_px, &png).expect("GPU render");
    let gpu_pixels = read_png(&png);
    let own = ("svg", scene.clone());
    let mut out = Vec::new();
    for (label, s) in std::iter::once(&own).chain(variants) {
        let doc = svg::to_svg(s, size_mm);
        std::fs::write(dir.join(format!("{name}-{label}.svg")), &doc).expect("write svg");
        let pixels = rasterise(&doc, size_px);
        write_rgba(&dir.join(format!("{name}-{label}.png")), &pixels, size_px);
        let d = difference(&gpu_pixels, &pixels, size_px);
        eprintln!(
            "{name} {label}: mean {:.2} levels (limit {MEAN_LIMIT}), local {:.0} levels (limit {LOCAL_LIMIT})",
            d.mean, d.local
        );
        out.push(d);
    }
    out
}

/// The scene with everything drawn or filled in colour `from` in `to`.
fn recoloured(scene: &Scene, from: [f32; 4], to: [f32; 4]) -> Scene {
    let mut s = scene.clone();
    for p in &mut s.primitives {
        match p {
            Primitive::Segment { color, .. } | Primitive::Text { color, .. } if *color == from => {
                *color = to
            }
            Primitive::Disc { fill, .. } | Primitive::RoundedBox { fill, .. } if *fill == from => {
                *fill = to
            }
            _ => {}
        }
    }
    s
}

/// The scene with every text moved by `px` target pixels right and down.
fn text_moved(scene: &Scene, size_px: [u32; 2], px: f32) -> Scene {
    let mut s = scene.clone();
    let by = glam::Vec2::new(
        px * scene.view.size().x / size_px[0] as f32,
        -px * scene.view.size().y / size_px[1] as f32,
    );
    for p in &mut s.primitives {
        if let Primitive::Text { pos, .. } = p {
            *pos += by;
        }
    }
    s
}

/// The scene's SVG is within both limits of its GPU picture, and every
/// variant (a wrong picture) is outside them.
fn check(d: &[Difference], variants: &[(&str, Scene)]) {
    assert!(
        d[0].within_limits(),
        "the SVG differs from the GPU picture: {:?}",
        d[0]
    );
    for ((label, _), e) in variants.iter().zip(&d[1..]) {
        assert!(
            !e.within_limits(),
            "a wrong picture ({label}) passes: {e:?}"
        );
    }
}

#[test]
fn linkage_svg_looks_like_the_gpu_png() {
    let Some(gpu) = gpu() else { return };
    let size_px = [800, 600];
    let size_mm = [120.0, 90.0];
    let scene = linkage_scene(size_mm);
    let variants = [
        (
            "springs-red",
            recoloured(&scene, PALETTE.spring, PALETTE.extreme_a),
        ),
        ("text-moved", text_moved(&scene, size_px, 3.0)),
        // Slightly grey everywhere: locally faint, caught by the mean.
        (
            "background-grey",
            Scene {
                background: Some([0.94, 0.94, 0.94, 1.0]),
                ..scene.clone()
            },
        ),
    ];
    let d = compare(&gpu, "linkage", &scene, &variants, size_px, size_mm);
    check(&d, &variants);
}

#[test]
fn plot_svg_looks_like_the_gpu_png() {
    let Some(gpu) = gpu() else { return };
    let size_px = [900, 600];
    let size_mm = [150.0, 100.0];
    let scene = plot_scene(size_mm);
    let variants = [
        (
            "curve-red",
            recoloured(&scene, SERIES_COLOURS[0], SERIES_COLOURS[3]),
        ),
        ("text-moved", text_moved(&scene, size_px, 3.0)),
    ];
    let d = compare(&gpu, "plot", &scene, &variants, size_px, size_mm);
    check(&d, &variants);
}

/// Lines of `doc` that stroke in `colour` at full opacity, by element.
fn stroked(doc: &str, colour: [f32; 4]) -> (usize, usize) {
    let b = |x: f32| (x * 255.0).round() as u8;
    let attr = format!(
        r##"stroke="#{:02x}{:02x}{:02x}""##,
        b(colour[0]),
        b(colour[1]),
        b(colour[2])
    );
    let opaque = doc
        .lines()
        .filter(|l| l.contains(&attr) && !l.contains("stroke-opacity"));
    let (mut paths, mut others) = (0, 0);
    for l in opaque {
        if l.starts_with("<path") {
            paths += 1;
        } else {
            others += 1;
        }
    }
    (paths, others)
}

fn segments(scene: &Scene) -> usize {
    scene
        .primitives
        .iter()
        .filter(|p| matches!(p, Primitive::Segment { .. }))
        .count()
}

#[test]
fn svg_is_vector_only_with_one_path_per_spring_and_curve() {
    let size_mm = [120.0, 80.0];
    for (name, scene) in [
        ("linkage", linkage_scene(size_mm)),
        ("plot", plot_scene(size_mm)),
    ] {
        let doc = svg::to_svg(&scene, size_mm);
        for raster in ["<image", "base64", "data:", "<foreignObject"] {
            assert!(!doc.contains(raster), "{name}: {raster} in the SVG");
        }
        resvg::usvg::Tree::from_str(&doc, &pdf::svg_options()).expect("the SVG parses");
        assert!(doc.contains(r#"width="120mm" height="80mm""#), "{name}");
        // Far fewer elements than segments: chains are single paths.
        let elements = doc.lines().filter(|l| l.starts_with('<')).count();
        eprintln!(
            "{name}: {} segments, {elements} SVG elements",
            segments(&scene)
        );
        assert!(
            elements < segments(&scene) / 2,
            "{name}: {elements} elements"
        );
    }
    // The main pose draws k1..k5 and the spiral kt3 in the spring colour
    // (the ghost and the overlay are tinted): six springs, six paths.
    let doc = svg::to_svg(&linkage_scene([120.0, 90.0]), [120.0, 90.0]);
    assert_eq!(stroked(&doc, PALETTE.spring), (6, 0));
    // Each curve is one path; its colour's other stroke is the legend's
    // sample line.
    let doc = svg::to_svg(&plot_scene([150.0, 100.0]), [150.0, 100.0]);
    for colour in &SERIES_COLOURS[..PLOT_CURVES] {
        assert_eq!(stroked(&doc, *colour), (1, 1), "{colour:?}");
    }
}

/// The numbers of `/MediaBox [a b c d]`.
fn media_box(pdf: &[u8]) -> [f64; 4] {
    let text = String::from_utf8_lossy(pdf);
    let at = text.find("/MediaBox [").expect("a MediaBox") + "/MediaBox [".len();
    let end = at + text[at..].find(']').expect("closed");
    let v: Vec<f64> = text[at..end]
        .split_whitespace()
        .map(|x| x.parse().expect("a number"))
        .collect();
    [v[0], v[1], v[2], v[3]]
}

fn contains(hay: &[u8], needle: &str) -> bool {
    hay.windows(needle.len()).any(|w| w == needle.as_bytes())
}

#[test]
fn pdf_embeds_the_font_and_has_the_page_size() {
    for (name, scene, mm) in [
        ("linkage", linkage_scene([85.0, 63.75]), [85.0, 63.75]),
        ("plot", plot_scene([170.0, 113.3]), [170.0, 113.3]),
    ] {
        let bytes = pdf::to_pdf(&scene, mm).expect("PDF");
        std::fs::write(out_dir().join(format!("{name}.pdf")), &bytes).expect("write");
        assert!(bytes.starts_with(b"%PDF-"), "{name}");
        for key in ["/FontFile2", "/ToUnicode", "DejaVuSans"] {
            assert!(contains(&bytes, key), "{name}: no {key}");
        }
        assert!(
            !contains(&bytes, "/Subtype /Image"),
            "{name}: a raster image"
        );
        let [x0, y0, x1, y1] = media_box(&bytes);
        let pt = mm.map(|m| m / 25.4 * 72.0);
        assert!(x0 == 0.0 && y0 == 0.0, "{name}");
        assert!(
            (x1 - pt[0]).abs() < 0.01 && (y1 - pt[1]).abs() < 0.01,
            "{name}: page {x1} x {y1} pt, expected {pt:?}"
        );
    }
}

#[test]
fn files_appear_whole_or_not_at_all() {
    let dir = out_dir();
    let scene = plot_scene([90.0, 60.0]);
    let (s, p) = (dir.join("written.svg"), dir.join("written.pdf"));
    svg::write_svg(&s, &scene, [90.0, 60.0]).expect("svg");
    pdf::write_pdf(&p, &scene, [90.0, 60.0]).expect("pdf");
    assert_eq!(
        std::fs::read_to_string(&s).expect("read"),
        svg::to_svg(&scene, [90.0, 60.0])
    );
    assert!(std::fs::read(&p).expect("read").starts_with(b"%PDF-"));
    let missing = dir.join("no-such-dir/figure.svg");
    let e = svg::write_svg(&missing, &scene, [90.0, 60.0]).expect_err("no directory");
    assert!(e.to_string().contains("figure.svg"), "{e}");
    let e = pdf::write_pdf(&missing.with_extension("pdf"), &scene, [90.0, 60.0])
        .expect_err("no directory");
    assert!(e.to_string().contains("figure.pdf"), "{e}");
    assert!(!dir.join("no-such-dir").exists());
}
