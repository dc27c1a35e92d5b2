//! The per-frame half of the renderer: a [`Scene`] converted on the CPU to
//! target pixels and uploaded into buffers that a [`PreparedScene`] owns.
//!
//! Preparing maps world coordinates to pixels (y down), turns colours
//! linear and premultiplied, and lays text out against the renderer's glyph
//! atlas. A prepared scene holds its own uniform, bind group and instance
//! buffers, so any number of them can be prepared and then drawn in one
//! submission; nothing in one is overwritten by preparing another.

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use glam::Vec2;
use wgpu::util::DeviceExt;

use super::Gpu;
use super::instances::{Globals, ShapeInstance};
use super::pipelines::{AtlasPage, Renderer};
use super::text::{GlyphAtlas, GlyphInstance};
use crate::draw::colour::premultiplied_linear;
use crate::draw::scene::{Primitive, Rgba, Scene};

const KIND_CAPSULE: u32 = 0;
const KIND_DISC: u32 = 1;
const KIND_BOX: u32 = 2;

/// A text primitive converted to pixels, waiting for layout.
#[derive(Debug, Clone, PartialEq)]
struct TextRun<'a> {
    text: &'a str,
    size_px: f32,
    at_px: [f32; 2],
    anchor: [f32; 2],
    color: [f32; 4],
}

/// A scene ready to draw into a target of its size: its buffers, its bind
/// group and the atlas page its glyphs sample. Draw it with the
/// [`Renderer`] that prepared it.
pub struct PreparedScene {
    size_px: [u32; 2],
    background: Option<crate::draw::scene::Rgba>,
    globals_group: wgpu::BindGroup,
    shapes: Option<(wgpu::Buffer, u32)>,
    glyphs: Option<(wgpu::Buffer, u32)>,
    atlas: Arc<AtlasPage>,
}

impl std::fmt::Debug for PreparedScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedScene")
            .field("size_px", &self.size_px)
            .field("shapes", &self.shapes.as_ref().map_or(0, |s| s.1))
            .field("glyphs", &self.glyphs.as_ref().map_or(0, |g| g.1))
            .finish()
    }
}

impl PreparedScene {
    /// The target size it was prepared for, px.
    pub fn size_px(&self) -> [u32; 2] {
        self.size_px
    }

    /// Whether its background is transparent (the target then holds
    /// premultiplied colour).
    pub fn is_transparent(&self) -> bool {
        self.background.is_none()
    }

    /// What a pass drawing it clears the target to.
    pub fn clear_color(&self) -> wgpu::Color {
        clear_color(self.background)
    }
}

/// World to target pixels for one scene and target size.
struct PxMap {
    min: Vec2,
    max_y: f32,
    k: f32,
    ky: f32,
}

impl PxMap {
    fn new(scene: &Scene, size_px: [u32; 2]) -> PxMap {
        let (w, h) = (size_px[0].max(1) as f32, size_px[1].max(1) as f32);
        let span = scene.view.size();
        PxMap {
            min: scene.view.min,
            max_y: scene.view.max.y,
            k: w / span.x.max(f32::MIN_POSITIVE),
            ky: h / span.y.max(f32::MIN_POSITIVE),
        }
    }

    fn px(&self, p: Vec2) -> [f32; 2] {
        [(p.x - self.min.x) * self.k, (self.max_y - p.y) * self.ky]
    }

    /// A line width in px; hairlines stay visible at small sizes.
    fn width(&self, w: f32) -> f32 {
        (w * self.k).max(1.0)
    }

    /// An outline width in px, 0 for none.
    fn stroke(&self, w: f32) -> f32 {
        if w > 0.0 { self.width(w) } else { 0.0 }
    }
}

/// The shape instance of a primitive, or `None` for text.
fn shape(prim: &Primitive, m: &PxMap) -> Option<ShapeInstance> {
    let s = match prim {
        Primitive::Segment { a, b, width, color } => ShapeInstance {
            p0: m.px(*a),
            p1: m.px(*b),
            radius: 0.5 * m.width(*width),
            kind: KIND_CAPSULE,
            fill: premultiplied_linear(*color),
            ..ShapeInstance::zeroed()
        },
        Primitive::Disc {
            center,
            radius,
            fill,
            stroke,
            stroke_width,
        } => ShapeInstance {
            p0: m.px(*center),
            p1: m.px(*center),
            radius: radius * m.k,
            stroke_width: m.stroke(*stroke_width),
            kind: KIND_DISC,
            fill: premultiplied_linear(*fill),
            stroke: premultiplied_linear(*stroke),
            ..ShapeInstance::zeroed()
        },
        Primitive::RoundedBox {
            center,
            half,
            angle,
            corner,
            fill,
            stroke,
            stroke_width,
        } => {
            // y flips between world and pixels, so angles do too.
            let (s, c) = (-angle).sin_cos();
            let half_px = [half.x * m.k, half.y * m.k];
            ShapeInstance {
                p0: m.px(*center),
                half_size: half_px,
                radius: (corner * m.k).min(half_px[0]).min(half_px[1]),
                stroke_width: m.stroke(*stroke_width),
                rotation: [c, s],
                kind: KIND_BOX,
                fill: premultiplied_linear(*fill),
                stroke: premultiplied_linear(*stroke),
                ..ShapeInstance::zeroed()
            }
        }
        Primitive::Text { .. } => return None,
    };
    Some(s)
}

/// The scene's shapes in painter's order, and its text runs.
fn convert(scene: &Scene, size_px: [u32; 2]) -> (Vec<ShapeInstance>, Vec<TextRun<'_>>) {
    let m = PxMap::new(scene, size_px);
    let shapes = scene
        .primitives
        .iter()
        .filter_map(|p| shape(p, &m))
        .collect();
    let texts = scene
        .primitives
        .iter()
        .filter_map(|p| match p {
            Primitive::Text {
                pos,
                text,
                size,
                color,
                anchor,
            } => Some(TextRun {
                text,
                size_px: size * m.ky,
                at_px: m.px(*pos),
                anchor: *anchor,
                color: premultiplied_linear(*color),
            }),
            _ => None,
        })
        .collect();
    (shapes, texts)
}

/// Lays every run out against `atlas` into `out` (cleared first).
fn lay_out(atlas: &mut GlyphAtlas, texts: &[TextRun], out: &mut Vec<GlyphInstance>) {
    out.clear();
    for t in texts {
        let [tw, th] = atlas.measure(t.text, t.size_px);
        let top_left = [t.at_px[0] - t.anchor[0] * tw, t.at_px[1] - t.anchor[1] * th];
        atlas.layout(t.text, t.size_px, top_left, t.color, out);
    }
}

/// A vertex buffer holding `data`, or `None` when it is empty.
fn instance_buffer<T: Pod>(
    device: &wgpu::Device,
    label: &str,
    data: &[T],
) -> Option<(wgpu::Buffer, u32)> {
    (!data.is_empty()).then(|| {
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::VERTEX,
        });
        (buffer, data.len() as u32)
    })
}

impl Renderer {
    /// Converts `scene` for a target of `size_px` and uploads it into new
    /// buffers. Shapes keep the scene's painter's order; text is drawn on
    /// top of them.
    pub fn prepare(&self, gpu: &Gpu, scene: &Scene, size_px: [u32; 2]) -> PreparedScene {
        let (shapes, texts) = convert(scene, size_px);
        let mut glyphs = Vec::new();
        let atlas = self.layout_text(&gpu.device, &gpu.queue, |a| lay_out(a, &texts, &mut glyphs));
        let globals = gpu
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("handarm globals"),
                contents: bytemuck::bytes_of(&Globals::new(size_px.map(|s| s.max(1) as f32))),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let globals_group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("handarm globals"),
            layout: &self.globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        PreparedScene {
            size_px,
            background: scene.background,
            globals_group,
            shapes: instance_buffer(&gpu.device, "handarm shape instances", &shapes),
            glyphs: instance_buffer(&gpu.device, "handarm glyph instances", &glyphs),
            atlas,
        }
    }

    /// Records `scene`'s draws into `pass`, whose viewport is a target of
    /// the scene's size and this renderer's format.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, scene: &PreparedScene) {
        pass.set_bind_group(0, &scene.globals_group, &[]);
        if let Some((buffer, count)) = &scene.shapes {
            pass.set_pipeline(&self.shapes);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..4, 0..*count);
        }
        if let Some((buffer, count)) = &scene.glyphs {
            pass.set_pipeline(&self.text);
            pass.set_bind_group(1, &scene.atlas.group, &[]);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..4, 0..*count);
        }
    }

    /// Records a pass that clears `view` to the scene's background and
    /// draws `scene` into it (the view: a target of the scene's size).
    pub fn render(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        scene: &PreparedScene,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("handarm scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(scene.clear_color()),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.draw(&mut pass, scene);
    }
}

/// The clear colour for a scene's background (linear, premultiplied), or
/// transparent.
pub fn clear_color(background: Option<Rgba>) -> wgpu::Color {
    match background {
        Some(c) => {
            let [r, g, b, a] = premultiplied_linear(c);
            wgpu::Color {
                r: r as f64,
                g: g as f64,
                b: b as f64,
                a: a as f64,
            }
        }
        None => wgpu::Color::TRANSPARENT,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::scene::Rect;

    fn scene(primitives: Vec<Primitive>) -> Scene {
        Scene {
            view: Rect {
                min: Vec2::new(-1.0, 0.0),
                max: Vec2::new(3.0, 2.0),
            },
            background: None,
            primitives,
        }
    }

    #[test]
    fn world_maps_to_pixels_with_y_down() {
        let s = scene(vec![Primitive::Segment {
            a: Vec2::new(-1.0, 2.0),
            b: Vec2::new(3.0, 0.0),
            width: 0.001,
            color: [1.0, 0.0, 0.0, 0.5],
        }]);
        let (shapes, texts) = convert(&s, [400, 100]);
        assert!(texts.is_empty());
        let [seg] = shapes[..] else {
            panic!("{shapes:?}")
        };
        assert_eq!(seg.p0, [0.0, 0.0], "top-left of the view is pixel (0, 0)");
        assert_eq!(seg.p1, [400.0, 100.0]);
        assert_eq!(seg.radius, 0.5, "a hairline is at least 1 px wide");
        assert_eq!(seg.fill, [0.5, 0.0, 0.0, 0.5], "premultiplied");
    }

    #[test]
    fn text_is_kept_apart_from_shapes_in_order() {
        let disc = |x: f32| Primitive::Disc {
            center: Vec2::new(x, 1.0),
            radius: 0.5,
            fill: [1.0; 4],
            stroke: [0.0, 0.0, 0.0, 1.0],
            stroke_width: 0.0,
        };
        let s = scene(vec![
            disc(0.0),
            Primitive::Text {
                pos: Vec2::new(1.0, 1.0),
                text: "k1".into(),
                size: 0.2,
                color: [0.0, 0.0, 0.0, 1.0],
                anchor: [0.5, 0.5],
            },
            disc(2.0),
        ]);
        let (shapes, texts) = convert(&s, [400, 200]);
        assert_eq!(shapes.len(), 2);
        assert!(shapes[0].p0[0] < shapes[1].p0[0], "painter's order kept");
        assert_eq!((shapes[0].radius, shapes[0].stroke_width), (50.0, 0.0));
        assert_eq!(texts.len(), 1);
        assert_eq!((texts[0].at_px, texts[0].size_px), ([200.0, 100.0], 20.0));
    }
}
