//! The window's UI picture, kept between frames and repainted only where
//! egui's shapes changed.
//!
//! On a software rasteriser (lavapipe) painting egui's whole window is
//! fill-bound: 50–70 ns a pixel, 60–120 ms for 1280x800 on two cores,
//! whatever the plots hold. While a mode or a trajectory plays, little of
//! the window changes: the view's image, a time cursor in each plot, a
//! readout. [`Canvas`] keeps the last picture in a texture, compares the
//! frame's shapes with the last frame's, and repaints only the pixel
//! rectangles where they differ (the old and the new place of each changed
//! shape, and the view); the window then copies the picture onto its
//! surface. A repainted rectangle is cleared and painted with every shape
//! that reaches it, in egui's order, clipped to it, so its pixels are those
//! a whole repaint gives (a GPU test compares them byte for byte).

use egui::epaint::{ClippedPrimitive, ClippedShape, Shape};
use egui::{Color32, Rect};

use handarm::draw::export::write_png;
use handarm::draw::render::{Gpu, Readback};

/// Pixels around a changed shape's bounds that are repainted with it: the
/// tessellator's feathering reaches half a pixel beyond a shape's
/// geometry, and its bounds are in points, rounded out here.
const MARGIN_PX: f32 = 2.0;

/// Above this share of the window, a partial repaint is no cheaper than a
/// whole one (and draws many rectangles).
const WHOLE_FRACTION: f64 = 0.6;

/// More changed rectangles than this are gathered on a grid of
/// [`TILE_PX`] tiles instead of merged pairwise (which takes a time
/// cubic in their number).
const MAX_RECTS: usize = 48;

/// The side of a tile of [`on_tiles`], px.
const TILE_PX: u32 = 16;

/// The colour a whole repaint clears to (egui's panels cover it).
const CLEAR: Color32 = Color32::BLACK;

/// A rectangle of whole pixels, `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PxRect {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl PxRect {
    /// The pixels `rect` (points) touches, with [`MARGIN_PX`] around it,
    /// within a window of `size`; `None` when that is empty.
    pub fn covering(rect: Rect, ppp: f32, [w, h]: [u32; 2]) -> Option<PxRect> {
        if !(rect.min.x <= rect.max.x && rect.min.y <= rect.max.y) {
            return None;
        }
        let lo = |v: f32, max: u32| ((v * ppp - MARGIN_PX).floor().max(0.0) as u32).min(max);
        let hi = |v: f32, max: u32| ((v * ppp + MARGIN_PX).ceil().max(0.0) as u32).min(max);
        let r = PxRect {
            x0: lo(rect.min.x, w),
            y0: lo(rect.min.y, h),
            x1: hi(rect.max.x, w),
            y1: hi(rect.max.y, h),
        };
        (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
    }

    pub fn area(&self) -> u64 {
        u64::from(self.x1 - self.x0) * u64::from(self.y1 - self.y0)
    }

    /// The part of `self` inside `o`, if any.
    fn within(&self, o: &PxRect) -> Option<PxRect> {
        let r = PxRect {
            x0: self.x0.max(o.x0),
            y0: self.y0.max(o.y0),
            x1: self.x1.min(o.x1),
            y1: self.y1.min(o.y1),
        };
        (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
    }

    fn union(&self, o: &PxRect) -> PxRect {
        PxRect {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }

    /// The rectangle in points (its edges land on these pixel edges again
    /// when egui's renderer rounds a clip rectangle to its scissor).
    fn points(&self, ppp: f32) -> Rect {
        Rect::from_min_max(
            egui::pos2(self.x0 as f32 / ppp, self.y0 as f32 / ppp),
            egui::pos2(self.x1 as f32 / ppp, self.y1 as f32 / ppp),
        )
    }
}

/// Where a shape can paint: its visual bounds (moved where it is drawn)
/// within its clip rectangle.
pub fn bounds(s: &ClippedShape) -> Rect {
    let drawn = s.transform_after_tessellation * s.shape.visual_bounding_rect();
    drawn.intersect(s.clip_rect)
}

/// How far ahead [`damage`] looks for a shape again after an inserted or
/// removed one.
const LOOKAHEAD: usize = 16;

/// The pixels where a frame of `new` shapes differs from one of `old`.
///
/// The two lists are matched in order, equal shape to equal shape (a shape
/// inserted or removed is skipped over when the next one is found again
/// within [`LOOKAHEAD`]); the bounds of every shape left unmatched, old or
/// new, are damaged. Outside them, each pixel is covered by the same shapes
/// in the same order in both frames, so it keeps its colour.
pub fn damage(
    old: (&[ClippedShape], &[Rect]),
    new: (&[ClippedShape], &[Rect]),
    ppp: f32,
    size: [u32; 2],
) -> Vec<PxRect> {
    let (old_s, old_b) = old;
    let (new_s, new_b) = new;
    let mut rects = Vec::new();
    let mut add = |bounds: &[Rect]| {
        rects.extend(
            bounds
                .iter()
                .filter_map(|&r| PxRect::covering(r, ppp, size)),
        );
    };
    let (mut i, mut j) = (0, 0);
    while i < old_s.len() && j < new_s.len() {
        if old_s[i] == new_s[j] {
            i += 1;
            j += 1;
            continue;
        }
        let ahead = |list: &[ClippedShape], from: usize, shape: &ClippedShape| {
            (1..=LOOKAHEAD).find(|&d| list.get(from + d) == Some(shape))
        };
        if let Some(d) = ahead(old_s, i, &new_s[j]) {
            add(&old_b[i..i + d]);
            i += d;
        } else if let Some(d) = ahead(new_s, j, &old_s[i]) {
            add(&new_b[j..j + d]);
            j += d;
        } else {
            add(&old_b[i..=i]);
            add(&new_b[j..=j]);
            i += 1;
            j += 1;
        }
    }
    add(&old_b[i..]);
    add(&new_b[j..]);
    rects
}

/// Fewer, larger rectangles: two merge when their union is not much larger
/// than the pixels they stand for (overlapping ones usually do); more than
/// [`MAX_RECTS`] gather on tiles ([`on_tiles`]). Painting a
/// pixel twice, or one that did not change, only costs time: merging never
/// changes a pixel.
pub fn merge(rects: Vec<PxRect>) -> Vec<PxRect> {
    if rects.len() > MAX_RECTS {
        return on_tiles(&rects);
    }
    // Each rectangle with the pixels it stands for (its parts' areas), so
    // that a chain of merges cannot grow a rectangle far past its parts.
    let mut rects: Vec<(PxRect, u64)> = rects.into_iter().map(|r| (r, r.area())).collect();
    // Each pass merges one pair or ends: at most `rects.len()` passes.
    'pass: loop {
        for i in 0..rects.len() {
            for j in i + 1..rects.len() {
                let u = rects[i].0.union(&rects[j].0);
                let parts = rects[i].1 + rects[j].1;
                if u.area() <= parts + parts / 4 + 256 {
                    rects[i] = (u, parts.min(u.area()));
                    rects.swap_remove(j);
                    continue 'pass;
                }
            }
        }
        return rects.into_iter().map(|(r, _)| r).collect();
    }
}

/// The tiles of a [`TILE_PX`] grid that `rects` touch, as disjoint
/// rectangles: runs of touched tiles along each row of tiles, a run
/// extended down while the next row has the same one; cut to the
/// rectangles' bounding box. Time and output are bounded by the number of
/// tiles the rectangles span.
fn on_tiles(rects: &[PxRect]) -> Vec<PxRect> {
    let Some(&first) = rects.first() else {
        return Vec::new();
    };
    let all = rects.iter().fold(first, |u, r| u.union(r));
    let (tx0, ty0) = (all.x0 / TILE_PX, all.y0 / TILE_PX);
    let cols = (all.x1.div_ceil(TILE_PX) - tx0) as usize;
    let rows = (all.y1.div_ceil(TILE_PX) - ty0) as usize;
    let span = |lo: u32, hi: u32, t0: u32| {
        (lo / TILE_PX - t0) as usize..(hi.div_ceil(TILE_PX) - t0) as usize
    };
    let mut touched = vec![false; cols * rows];
    for r in rects {
        for ty in span(r.y0, r.y1, ty0) {
            touched[ty * cols..(ty + 1) * cols][span(r.x0, r.x1, tx0)].fill(true);
        }
    }
    let mut out: Vec<PxRect> = Vec::new();
    // The runs (first column, end column) of the row above, each with the
    // rectangle it belongs to.
    let mut above: Vec<(usize, usize, usize)> = Vec::new();
    for ty in 0..rows {
        let row = &touched[ty * cols..(ty + 1) * cols];
        let y = (ty0 + ty as u32) * TILE_PX;
        let mut here = Vec::new();
        let mut c = 0;
        while c < cols {
            if !row[c] {
                c += 1;
                continue;
            }
            let start = c;
            while c < cols && row[c] {
                c += 1;
            }
            let k = match above.iter().find(|&&(a, b, _)| (a, b) == (start, c)) {
                Some(&(_, _, k)) => k,
                None => {
                    out.push(PxRect {
                        x0: (tx0 + start as u32) * TILE_PX,
                        y0: y,
                        x1: (tx0 + c as u32) * TILE_PX,
                        y1: y,
                    });
                    out.len() - 1
                }
            };
            out[k].y1 = y + TILE_PX;
            here.push((start, c, k));
        }
        above = here;
    }
    // Every run holds a pixel of some rectangle, so none is emptied.
    for r in &mut out {
        *r = r.within(&all).unwrap_or(*r);
    }
    out
}

/// A texture whose content changed this frame (the view's).
#[derive(Clone, Copy, Debug)]
pub struct Redrawn {
    pub texture: egui::TextureId,
    /// Every texel opaque: where its image lies, nothing beneath shows.
    pub opaque: bool,
}

/// Where `redrawn`'s images lie, in two lists: the interiors of opaque
/// images (a pixel inside their edges, within their clip rectangles), to
/// be repainted apart; and the rest (rings around those interiors, other
/// images whole), to be merged with the damage.
fn redrawn_rects(
    shapes: &[ClippedShape],
    redrawn: Redrawn,
    ppp: f32,
    size: [u32; 2],
) -> (Vec<PxRect>, Vec<PxRect>) {
    let (mut interiors, mut rest) = (Vec::new(), Vec::new());
    let opaque = redrawn.opaque.then_some(redrawn.texture);
    for s in shapes
        .iter()
        .filter(|s| s.shape.texture_id() == redrawn.texture)
    {
        let Some(d) = PxRect::covering(bounds(s), ppp, size) else {
            continue;
        };
        let Some(o) = opaque_interior(s, ppp, opaque).and_then(|o| o.within(&d)) else {
            rest.push(d);
            continue;
        };
        interiors.push(o);
        let ring = [
            (d.x0, d.y0, d.x1, o.y0),
            (d.x0, o.y1, d.x1, d.y1),
            (d.x0, o.y0, o.x0, o.y1),
            (o.x1, o.y0, d.x1, o.y1),
        ];
        for (x0, y0, x1, y1) in ring {
            if x0 < x1 && y0 < y1 {
                rest.push(PxRect { x0, y0, x1, y1 });
            }
        }
    }
    (interiors, rest)
}

/// The whole pixels an opaque rectangle alone decides: a plain filled
/// rectangle (opaque colour, or an opaque texture untinted), unrotated,
/// unblurred, untransformed; a pixel inside its edges (which the
/// tessellator may snap by half a pixel and feathers by half a pixel), its
/// stroke and its corner radius; within its clip rectangle as the
/// renderer's scissor rounds it.
fn opaque_interior(
    s: &ClippedShape,
    ppp: f32,
    opaque_texture: Option<egui::TextureId>,
) -> Option<PxRect> {
    let Shape::Rect(r) = &s.shape else {
        return None;
    };
    let fill_opaque = match &r.brush {
        None => r.fill.a() == 255,
        Some(b) => Some(b.fill_texture_id) == opaque_texture && r.fill == Color32::WHITE,
    };
    let plain = fill_opaque
        && r.blur_width == 0.0
        && r.angle == 0.0
        && s.transform_after_tessellation == egui::emath::TSTransform::IDENTITY;
    if !plain {
        return None;
    }
    let c = r.corner_radius;
    let radius = c.nw.max(c.ne).max(c.sw).max(c.se);
    let inset = 1.0 + (f32::from(radius) + r.stroke.width) * ppp;
    let x0 = (r.rect.min.x * ppp + inset)
        .ceil()
        .max((s.clip_rect.min.x * ppp).ceil());
    let y0 = (r.rect.min.y * ppp + inset)
        .ceil()
        .max((s.clip_rect.min.y * ppp).ceil());
    let x1 = (r.rect.max.x * ppp - inset)
        .floor()
        .min((s.clip_rect.max.x * ppp).floor());
    let y1 = (r.rect.max.y * ppp - inset)
        .floor()
        .min((s.clip_rect.max.y * ppp).floor());
    (x0 >= 0.0 && y0 >= 0.0 && x0 < x1 && y0 < y1).then_some(PxRect {
        x0: x0 as u32,
        y0: y0 as u32,
        x1: x1 as u32,
        y1: y1 as u32,
    })
}

/// What to paint for `shapes` inside `rects` only. Per rectangle: from the
/// last shape that alone decides all its pixels (an opaque rectangle over
/// it, see [`opaque_interior`]), or else from a clear, every shape that
/// reaches it, clipped to it.
fn clipped_to(
    shapes: &[ClippedShape],
    bounds: &[Rect],
    rects: &[PxRect],
    ppp: f32,
    opaque_texture: Option<egui::TextureId>,
) -> Vec<ClippedShape> {
    let mut out = Vec::new();
    for r in rects {
        let area = r.points(ppp);
        let covers = |s: &ClippedShape| {
            opaque_interior(s, ppp, opaque_texture).is_some_and(|o| o.within(r) == Some(*r))
        };
        let from = shapes.iter().rposition(covers);
        if from.is_none() {
            out.push(ClippedShape::new(
                area,
                Shape::rect_filled(area.expand(MARGIN_PX / ppp), 0.0, CLEAR),
            ));
        }
        let from = from.unwrap_or(0);
        for (s, b) in shapes.iter().zip(bounds).skip(from) {
            let clip = s.clip_rect.intersect(area);
            // Snapped to pixels and feathered, a shape paints up to a pixel
            // beyond its bounds.
            if b.expand(MARGIN_PX / ppp).intersects(area) && clip.is_positive() {
                out.push(ClippedShape {
                    clip_rect: clip,
                    ..s.clone()
                });
            }
        }
    }
    out
}

/// The window's last UI picture and the shapes it shows.
pub struct Canvas {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: [u32; 2],
    ppp: f32,
    shapes: Vec<ClippedShape>,
    bounds: Vec<Rect>,
}

/// One frame's repaint of the canvas.
pub struct Repaint {
    /// Tessellated shapes to paint into the canvas.
    pub jobs: Vec<ClippedPrimitive>,
    /// The canvas is cleared and painted whole (else painted over).
    pub whole: bool,
    /// Pixels repainted.
    pub pixels: u64,
    /// Rectangles repainted (1 when whole).
    pub rects: usize,
}

/// How much of the last picture this frame may keep.
pub enum Reuse {
    /// Whatever did not change: compare the shapes and repaint where they
    /// differ, and where `redrawn`'s images lie.
    Unchanged { redrawn: Option<Redrawn> },
    /// Nothing (a texture egui's shapes use was replaced).
    Nothing,
}

impl Canvas {
    /// A canvas of `size` px in `format`, holding nothing yet.
    fn new(gpu: &Gpu, format: wgpu::TextureFormat, size: [u32; 2]) -> Canvas {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let texture = target_texture(gpu, "handarm UI canvas", format, size, usage);
        Canvas {
            view: texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("handarm UI canvas view"),
                ..Default::default()
            }),
            texture,
            size,
            ppp: 0.0,
            shapes: Vec::new(),
            bounds: Vec::new(),
        }
    }

    /// Brings `canvas` (made or remade for `size`) up to this frame's
    /// `shapes`: what to tessellate and paint, the shapes kept for the next
    /// frame's comparison.
    pub fn prepare(
        canvas: &mut Option<Canvas>,
        gpu: &Gpu,
        format: wgpu::TextureFormat,
        (ctx, shapes, ppp): (&egui::Context, Vec<ClippedShape>, f32),
        size: [u32; 2],
        reuse: Reuse,
    ) -> Repaint {
        let bounds: Vec<Rect> = shapes.iter().map(bounds).collect();
        let c = match canvas.take() {
            Some(c) if c.size == size => c,
            _ => Canvas::new(gpu, format, size),
        };
        let c = canvas.insert(c);
        let screen = u64::from(size[0]) * u64::from(size[1]);
        let opaque = match &reuse {
            Reuse::Unchanged {
                redrawn: Some(r), ..
            } if r.opaque => Some(r.texture),
            _ => None,
        };
        let rects = match reuse {
            Reuse::Unchanged { redrawn } if c.ppp == ppp => {
                let mut changed = damage((&c.shapes, &c.bounds), (&shapes, &bounds), ppp, size);
                let (mut apart, rest) =
                    redrawn.map_or_else(Default::default, |r| redrawn_rects(&shapes, r, ppp, size));
                changed.extend(rest);
                apart.extend(merge(changed));
                let pixels: u64 = apart.iter().map(PxRect::area).sum();
                (pixels as f64 <= WHOLE_FRACTION * screen as f64).then_some((apart, pixels))
            }
            _ => None,
        };
        let repaint = match rects {
            Some((rects, pixels)) => Repaint {
                jobs: ctx.tessellate(clipped_to(&shapes, &bounds, &rects, ppp, opaque), ppp),
                whole: false,
                pixels,
                rects: rects.len(),
            },
            None => Repaint {
                jobs: ctx.tessellate(shapes.clone(), ppp),
                whole: true,
                pixels: screen,
                rects: 1,
            },
        };
        c.shapes = shapes;
        c.bounds = bounds;
        c.ppp = ppp;
        repaint
    }

    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }
}

/// Draws `jobs` into `target`: cleared first, or (`over`) on top of what it
/// holds.
pub fn paint(
    encoder: &mut wgpu::CommandEncoder,
    rend: &egui_wgpu::Renderer,
    target: &wgpu::TextureView,
    jobs: &[ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
    over: bool,
) {
    let clear = wgpu::Color {
        r: f64::from(CLEAR.r()) / 255.0,
        g: f64::from(CLEAR.g()) / 255.0,
        b: f64::from(CLEAR.b()) / 255.0,
        a: 1.0,
    };
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("handarm egui pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if over {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(clear)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime();
    rend.render(&mut pass, jobs, screen);
}

/// A 2D texture of `size` px to paint into.
fn target_texture(
    gpu: &Gpu,
    label: &str,
    format: wgpu::TextureFormat,
    [width, height]: [u32; 2],
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// Copies the whole of `from` onto `to` (same size and format).
pub fn copy_whole(
    encoder: &mut wgpu::CommandEncoder,
    from: &wgpu::Texture,
    to: &wgpu::Texture,
    [width, height]: [u32; 2],
) {
    encoder.copy_texture_to_texture(
        from.as_image_copy(),
        to.as_image_copy(),
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
}

/// The window painted once more into a texture that can be read back.
pub struct Capture {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    readback: Readback,
    size: [u32; 2],
    bgra: bool,
}

impl Capture {
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat, size: [u32; 2]) -> Capture {
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST;
        let texture = target_texture(gpu, "handarm screenshot", format, size, usage);
        Capture {
            view: texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("handarm screenshot view"),
                ..Default::default()
            }),
            texture,
            readback: Readback::new(gpu, size, "handarm screenshot readback"),
            size,
            bgra: matches!(
                format,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
            ),
        }
    }

    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder) {
        self.readback.copy_from(encoder, &self.texture);
    }

    /// The copied pixels, RGBA with opaque alpha (after [`Capture::copy`] was
    /// submitted).
    pub fn read(&self, gpu: &Gpu) -> Result<Vec<u8>, String> {
        let mut pixels = Vec::new();
        (self.readback.read(gpu, None, &mut pixels)).map_err(|e| e.to_string())?;
        for px in pixels.chunks_exact_mut(4) {
            if self.bgra {
                px.swap(0, 2);
            }
            px[3] = 255;
        }
        Ok(pixels)
    }

    /// Writes the copied pixels as a PNG.
    pub fn save(&self, gpu: &Gpu, path: &std::path::Path) -> Result<(), String> {
        write_png(path, &self.read(gpu)?, self.size).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
#[path = "canvas_tests.rs"]
mod tests;
