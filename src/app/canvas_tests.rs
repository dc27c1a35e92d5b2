//! The canvas repaints only what changed, and what it repaints is what a
//! whole repaint gives: byte for byte on the GPU (lavapipe in CI), at 1,
//! 1.25 and 1.5 pixels per point, with a moving plot cursor, a readout, a widget
//! that appears, a window over the view and the view's texture redrawn.
use super::*;
use egui::epaint::Stroke;
use egui::{Pos2, pos2};

fn shape(clip: Rect, s: impl Into<Shape>) -> ClippedShape {
    ClippedShape::new(clip, s)
}

fn line(x: f32) -> Shape {
    Shape::LineSegment {
        points: [pos2(x, 10.0), pos2(x, 90.0)],
        stroke: Stroke::new(1.0, Color32::RED),
    }
}

fn with_bounds(shapes: Vec<ClippedShape>) -> (Vec<ClippedShape>, Vec<Rect>) {
    let b = shapes.iter().map(bounds).collect();
    (shapes, b)
}

const SCREEN: [u32; 2] = [200, 100];

#[test]
fn a_moved_line_damages_its_old_and_new_place_only() {
    let clip = Rect::from_min_size(Pos2::ZERO, egui::vec2(200.0, 100.0));
    let label = shape(
        clip,
        Shape::rect_filled(
            Rect::from_min_size(pos2(150.0, 5.0), egui::vec2(20.0, 10.0)),
            0.0,
            Color32::GRAY,
        ),
    );
    let (old, ob) = with_bounds(vec![label.clone(), shape(clip, line(40.0))]);
    let (new, nb) = with_bounds(vec![label, shape(clip, line(60.0))]);
    assert!(damage((&old, &ob), (&old, &ob), 1.0, SCREEN).is_empty());
    let rects = damage((&old, &ob), (&new, &nb), 1.0, SCREEN);
    assert_eq!(rects.len(), 2, "{rects:?}");
    // Each MARGIN_PX around the line's stroke (half a pixel either side
    // of x, rows 9.5 to 90.5).
    for (r, x) in rects.iter().zip([40, 60]) {
        assert_eq!((r.x0, r.x1, r.y0, r.y1), (x - 3, x + 3, 7, 93), "{r:?}");
    }
}

#[test]
fn an_added_shape_damages_itself_only() {
    let clip = Rect::from_min_size(Pos2::ZERO, egui::vec2(200.0, 100.0));
    let (old, ob) = with_bounds(vec![shape(clip, line(10.0)), shape(clip, line(190.0))]);
    let (new, nb) = with_bounds(vec![
        shape(clip, line(10.0)),
        shape(clip, line(100.0)),
        shape(clip, line(190.0)),
    ]);
    let rects = damage((&old, &ob), (&new, &nb), 1.0, SCREEN);
    assert_eq!(rects.len(), 1, "{rects:?}");
    assert!(rects[0].x0 <= 100 && rects[0].x1 > 100 && rects[0].x1 < 110);
}

#[test]
fn merging_joins_neighbours_but_does_not_snowball() {
    let r = |x0, y0, x1, y1| PxRect { x0, y0, x1, y1 };
    // Dashes of one cursor: one strip.
    let dashes: Vec<PxRect> = (0..10).map(|k| r(50, 10 * k, 53, 10 * k + 7)).collect();
    assert_eq!(merge(dashes), vec![r(50, 0, 53, 97)]);
    // A large rectangle and a small one far from it stay apart, and so
    // do the pieces of a second strip that would each merge with the
    // growing union if merges compared only the two rectangles.
    let mut rects = vec![r(0, 0, 100, 100)];
    rects.extend((0..10).map(|k| r(150, 100 + 10 * k, 153, 107 + 10 * k)));
    let merged = merge(rects);
    assert_eq!(merged.len(), 2, "{merged:?}");
    assert!(merged.contains(&r(0, 0, 100, 100)));
    // Many rectangles go on a grid of tiles: disjoint, covering them all,
    // within their bounding box, and not their bounding box.
    let many: Vec<PxRect> = (0..100)
        .map(|k| r(7 * k % 300, 40 * (k % 3), 7 * k % 300 + 5, 40 * (k % 3) + 9))
        .collect();
    let tiled = merge(many.clone());
    assert!(tiled.len() > 1 && tiled.len() < 20, "{tiled:?}");
    for (i, a) in tiled.iter().enumerate() {
        assert!(a.x1 <= 300 && a.y1 <= 89, "{a:?}");
        assert!(
            tiled[i + 1..].iter().all(|b| a.within(b).is_none()),
            "{tiled:?}"
        );
    }
    for m in &many {
        let covered: u64 = tiled
            .iter()
            .filter_map(|t| m.within(t))
            .map(|p| p.area())
            .sum();
        assert_eq!(covered, m.area(), "{m:?} not covered by {tiled:?}");
    }
    let area: u64 = tiled.iter().map(PxRect::area).sum();
    assert!(area < 300 * 89 * 3 / 4, "{area}");
    // Overlapping ones merge.
    assert_eq!(
        merge(vec![r(0, 0, 10, 10), r(5, 5, 15, 15)]),
        vec![r(0, 0, 15, 15)]
    );
}

// ---- On the GPU ----

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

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

/// A texture standing for the view: opaque, its content set per frame.
struct Image {
    texture: wgpu::Texture,
    id: egui::TextureId,
}

const IMAGE: [u32; 2] = [120, 90];

impl Image {
    fn new(gpu: &Gpu, rend: &mut egui_wgpu::Renderer) -> Image {
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("test view"),
            size: wgpu::Extent3d {
                width: IMAGE[0],
                height: IMAGE[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let id = rend.register_native_texture(&gpu.device, &view, wgpu::FilterMode::Linear);
        Image { texture, id }
    }

    /// A diagonal gradient that moves with `t`: every texel changes.
    fn fill(&self, gpu: &Gpu, t: f32) {
        let mut px = Vec::new();
        for y in 0..IMAGE[1] {
            for x in 0..IMAGE[0] {
                let v = ((x + y) as f32 * 2.0 + 97.0 * t) as u32 % 256;
                px.extend_from_slice(&[v as u8, 255 - v as u8, 128, 255]);
            }
        }
        gpu.queue.write_texture(
            self.texture.as_image_copy(),
            &px,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(IMAGE[0] * 4),
                rows_per_image: Some(IMAGE[1]),
            },
            wgpu::Extent3d {
                width: IMAGE[0],
                height: IMAGE[1],
                depth_or_array_layers: 1,
            },
        );
    }
}

/// What a frame shows besides the cursor and the readout.
#[derive(Clone, Copy, Debug)]
struct More {
    button: bool,
    window: bool,
}

const PLAIN: More = More {
    button: false,
    window: false,
};

/// One frame of a small explorer: parameters left, the view in the
/// middle, a plot with a cursor at `t` below; `more` adds a button, and a
/// window over the view.
fn run(
    ctx: &egui::Context,
    image: egui::TextureId,
    t: f64,
    more: More,
    ppp: f32,
) -> egui::FullOutput {
    let input = egui::RawInput {
        screen_rect: Some(Rect::from_min_size(
            Pos2::ZERO,
            egui::vec2(480.0, 320.0) / ppp,
        )),
        viewports: std::iter::once((
            egui::ViewportId::ROOT,
            egui::ViewportInfo {
                native_pixels_per_point: Some(ppp),
                ..Default::default()
            },
        ))
        .collect(),
        ..Default::default()
    };
    ctx.run_ui(input, |ui| {
        egui::Panel::left("params").show(ui, |ui| {
            ui.label(format!("t = {t:.3} s"));
            let mut v = t;
            ui.add(egui::Slider::new(&mut v, 0.0..=1.0));
            if more.button {
                let _ = ui.button("Accept");
            }
        });
        egui::Panel::bottom("plot")
            .exact_size(110.0)
            .show(ui, |ui| {
                let pts: egui_plot::PlotPoints = (0..400)
                    .map(|k| {
                        let x = k as f64 / 400.0;
                        [x, (40.0 * x).sin()]
                    })
                    .collect();
                egui_plot::Plot::new("q").show(ui, |p| {
                    p.line(egui_plot::Line::new("q", pts));
                    p.vline(
                        egui_plot::VLine::new("now", t).style(egui_plot::LineStyle::dashed_loose()),
                    );
                });
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let size = ui.available_size();
            ui.add(egui::Image::new(egui::load::SizedTexture::new(image, size)));
        });
        if more.window {
            egui::Window::new("over the view")
                .fixed_pos(pos2(200.0, 60.0) / ppp)
                .show(ui.ctx(), |ui| ui.label("a window above the view"));
        }
    })
}

struct Painter {
    gpu: Gpu,
    ctx: egui::Context,
    rend: egui_wgpu::Renderer,
    image: Image,
}

impl Painter {
    /// A painter on a headless device, with its view texture; `None`
    /// (skipped) where no adapter exists outside CI.
    fn new() -> Option<Painter> {
        let gpu = gpu()?;
        let mut rend =
            egui_wgpu::Renderer::new(&gpu.device, FORMAT, egui_wgpu::RendererOptions::default());
        let image = Image::new(&gpu, &mut rend);
        Some(Painter {
            gpu,
            ctx: egui::Context::default(),
            rend,
            image,
        })
    }

    /// Paints `output` into `canvas` as the window does, returns its
    /// pixels and what was repainted. Its texture deltas are applied (and
    /// drained, as egui asks) the first time it is painted.
    fn paint(
        &mut self,
        canvas: &mut Option<Canvas>,
        output: &mut egui::FullOutput,
        reuse: Reuse,
    ) -> (Vec<u8>, Repaint) {
        let ppp = output.pixels_per_point;
        let size = [480, 320];
        for (id, deltas) in std::mem::take(&mut output.textures_delta.set) {
            for d in deltas {
                self.rend
                    .update_texture(&self.gpu.device, &self.gpu.queue, id, &d);
            }
        }
        output.textures_delta.clear();
        let frame = (&self.ctx, output.shapes.clone(), ppp);
        let repaint = Canvas::prepare(canvas, &self.gpu, FORMAT, frame, size, reuse);
        let c = canvas.as_ref().expect("a canvas");
        let pixels = self.draw(c, &repaint.jobs, ppp, !repaint.whole);
        (pixels, repaint)
    }

    /// Paints `jobs` into `canvas` (over what it holds, if `over`) and
    /// returns the canvas's pixels.
    fn draw(
        &mut self,
        canvas: &Canvas,
        jobs: &[ClippedPrimitive],
        ppp: f32,
        over: bool,
    ) -> Vec<u8> {
        let size = [480, 320];
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: ppp,
        };
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        let extra = self.rend.update_buffers(
            &self.gpu.device,
            &self.gpu.queue,
            &mut encoder,
            jobs,
            &screen,
        );
        paint(&mut encoder, &self.rend, canvas.view(), jobs, &screen, over);
        let capture = Capture::new(&self.gpu, FORMAT, size);
        copy_whole(&mut encoder, canvas.texture(), &capture.texture, size);
        capture.copy(&mut encoder);
        self.gpu
            .queue
            .submit(extra.into_iter().chain([encoder.finish()]));
        capture.read(&self.gpu).expect("read back")
    }
}

/// The first pixels (x, y) that differ.
fn where_differing(a: &[u8], b: &[u8]) -> Vec<(usize, usize)> {
    let px = a.chunks_exact(4).zip(b.chunks_exact(4)).enumerate();
    px.filter(|(_, (p, q))| p != q)
        .map(|(k, _)| (k % 480, k / 480))
        .take(8)
        .collect()
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p != q)
        .count()
}

#[test]
fn a_partial_repaint_gives_the_pixels_of_a_whole_one() {
    let Some(mut p) = Painter::new() else { return };
    let id = p.image.id;
    let redrawn = Some(Redrawn {
        texture: id,
        opaque: true,
    });
    for ppp in [1.0, 1.25, 1.5] {
        // Frames to settle egui's layout (first-frame sizing passes).
        let mut canvas = None;
        for _ in 0..3 {
            let mut out = run(&p.ctx, id, 0.2, PLAIN, ppp);
            p.image.fill(&p.gpu, 0.2);
            p.paint(&mut canvas, &mut out, Reuse::Unchanged { redrawn });
        }
        let mut a = run(&p.ctx, id, 0.2, PLAIN, ppp);
        let (before, _) = p.paint(&mut canvas, &mut a, Reuse::Unchanged { redrawn });
        let button = More {
            button: true,
            window: false,
        };
        let both = More {
            button: true,
            window: true,
        };
        // Whether each frame must be a partial repaint: those that only
        // move the cursor and change the readout and the view (a window
        // fades in over several frames, over the view).
        let frames = [
            (0.35, PLAIN, true),
            (0.4, PLAIN, true),
            (0.5, button, false),
            (0.52, button, true),
            (0.55, both, false),
            (0.6, both, false),
            (0.65, PLAIN, false),
            (0.7, PLAIN, true),
        ];
        let mut before = before;
        for (t, more, partial_expected) in frames {
            let mut b = run(&p.ctx, id, t, more, ppp);
            p.image.fill(&p.gpu, t as f32);
            let (partial, repaint) = p.paint(&mut canvas, &mut b, Reuse::Unchanged { redrawn });
            let (whole, w) = p.paint(&mut None, &mut b, Reuse::Unchanged { redrawn });
            assert!(w.whole);
            if partial_expected {
                // The view, and a tenth of the window for the rest.
                let view = b
                    .shapes
                    .iter()
                    .filter(|s| s.shape.texture_id() == id)
                    .filter_map(|s| PxRect::covering(bounds(s), ppp, [480, 320]))
                    .map(|r| r.area())
                    .sum::<u64>();
                assert!(!repaint.whole, "ppp {ppp}, t {t}: repainted whole");
                assert!(
                    repaint.pixels < view + 480 * 320 / 10,
                    "ppp {ppp}, t {t}: {} px repainted, the view {view}",
                    repaint.pixels
                );
            }
            // The frame did change, by more than the view.
            assert!(differing(&before, &whole) > 90 * 120, "ppp {ppp}, t {t}");
            assert_eq!(
                differing(&partial, &whole),
                0,
                "ppp {ppp}, t {t}, more {more:?}: {} pixels differ from a whole repaint, at {:?}",
                differing(&partial, &whole),
                where_differing(&partial, &whole)
            );
            before = partial;
        }
    }
}

#[test]
fn a_repaint_that_missed_the_old_cursor_would_be_seen() {
    // The comparison above can fail: repainting only the view (leaving
    // out the shapes' damage) leaves the old cursor and readout behind.
    let Some(mut p) = Painter::new() else { return };
    let id = p.image.id;
    let mut canvas = None;
    for _ in 0..4 {
        let mut out = run(&p.ctx, id, 0.2, PLAIN, 1.0);
        p.paint(&mut canvas, &mut out, Reuse::Nothing);
    }
    let mut b = run(&p.ctx, id, 0.6, PLAIN, 1.0);
    let (whole, _) = p.paint(&mut None, &mut b, Reuse::Nothing);
    // Only the view's rectangles: what `prepare` would do if `damage` found
    // nothing.
    let c = canvas.as_ref().expect("canvas");
    let shapes = b.shapes.clone();
    let bounds: Vec<Rect> = shapes.iter().map(bounds).collect();
    let view = Redrawn {
        texture: id,
        opaque: true,
    };
    let (mut rects, rest) = redrawn_rects(&shapes, view, 1.0, [480, 320]);
    rects.extend(rest);
    assert!(!rects.is_empty());
    let jobs = clipped_to(&shapes, &bounds, &rects, 1.0, Some(id));
    let jobs = p.ctx.tessellate(jobs, 1.0);
    let stale = p.draw(c, &jobs, 1.0, true);
    let n = differing(&stale, &whole);
    assert!(n > 100, "only {n} pixels differ");
}
