//! The GPU renderer: a [`Scene`] into pixels of any texture it is given.
//!
//! **How it works.** The pipelines (instanced SDF shapes, CPU-triangulated
//! fills, atlas text) are built once in [`Renderer::new`]. Each frame,
//! [`Renderer::prepare`] maps the scene's world coordinates to target pixels
//! on the CPU, converts colours to linear premultiplied, and uploads
//! per-frame instance and uniform buffers; [`Renderer::draw`] records the
//! draws into a render pass the caller owns. Runs of shapes and fills keep
//! the scene's painter's order; text is drawn last. Shapes are signed
//! distance fields with a one-pixel coverage ramp, on top of 4x MSAA (or
//! 1x, the deterministic option); the target is sRGB, so blending happens
//! in linear light and the stored bytes are sRGB.
//!
//! The renderer knows nothing of windows, egui or the physics: the window
//! and the headless exporter are two callers of the same code
//! ([`Offscreen`] is the exporter's target).

pub mod text;

use bytemuck::{Pod, Zeroable};
use glam::Vec2;

use crate::draw::scene::{Primitive, Rgba, Scene};
use text::{ATLAS_SIZE, GlyphAtlas, GlyphInstance};

/// The colour format of offscreen targets.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Why the GPU could not be used.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter: no GPU and no software driver.
    #[error(
        "no GPU adapter found ({0}); install a Vulkan driver, e.g. on Debian/Ubuntu Mesa's software renderer: apt-get install mesa-vulkan-drivers"
    )]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the GPU adapter `{adapter}` refused a device: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// Its reason.
        message: String,
    },
    /// Reading pixels back failed.
    #[error("reading the rendered image back from the GPU failed: {0}")]
    Readback(String),
    /// A target size the GPU cannot hold.
    #[error("image size {width}x{height}: {rule}")]
    BadSize {
        /// Width, px.
        width: u32,
        /// Height, px.
        height: u32,
        /// The rule.
        rule: String,
    },
}

/// A device and queue, with what they run on.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description (name, backend).
    pub info: wgpu::AdapterInfo,
    /// Sample counts the offscreen format supports.
    pub msaa_counts: Vec<u32>,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu")
            .field("adapter", &self.info.name)
            .finish()
    }
}

impl Gpu {
    /// A headless device: the first adapter of the primary backends (Vulkan,
    /// Metal, DX12), then OpenGL. `WGPU_BACKEND` overrides the choice.
    pub fn headless() -> Result<Gpu, RenderError> {
        let tries = match wgpu::Backends::from_env() {
            Some(b) => vec![b],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
        };
        let mut reasons = Vec::new();
        for backends in tries {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            match pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                ..Default::default()
            })) {
                Ok(adapter) => return Gpu::from_adapter(&adapter),
                Err(e) => reasons.push(e.to_string()),
            }
        }
        Err(RenderError::NoAdapter(reasons.join("; ")))
    }

    /// A device on a given adapter (the window's, for instance).
    pub fn from_adapter(adapter: &wgpu::Adapter) -> Result<Gpu, RenderError> {
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("handarm device"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Device {
            adapter: info.name.clone(),
            message: e.to_string(),
        })?;
        let msaa_counts = adapter
            .get_texture_format_features(OFFSCREEN_FORMAT)
            .flags
            .supported_sample_counts();
        Ok(Gpu {
            device,
            queue,
            info,
            msaa_counts,
        })
    }

    /// The sample count to use: 4 where supported and asked for, else 1.
    pub fn sample_count(&self, msaa: bool) -> u32 {
        if msaa && self.msaa_counts.contains(&4) {
            4
        } else {
            1
        }
    }
}

/// Uniforms shared by every pipeline. Mirrors `Globals` in the shaders.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Globals {
    viewport_px: [f32; 2],
    _pad: [f32; 2],
}
const _: () = assert!(std::mem::size_of::<Globals>() == 16);

/// One shape. Mirrors `Instance` in shaders/shapes.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ShapeInstance {
    p0: [f32; 2],
    p1: [f32; 2],
    half_size: [f32; 2],
    radius: f32,
    stroke_width: f32,
    rotation: [f32; 2],
    kind: u32,
    _pad: u32,
    fill: [f32; 4],
    stroke: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<ShapeInstance>() == 80);

const KIND_CAPSULE: u32 = 0;
const KIND_DISC: u32 = 1;
const KIND_BOX: u32 = 2;

/// One vertex of a filled polygon. Mirrors `Vertex` in shaders/fill.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
struct FillVertex {
    pos: [f32; 2],
    color: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<FillVertex>() == 24);

/// A text primitive converted to pixels, waiting for layout.
struct TextRun<'a> {
    text: &'a str,
    size_px: f32,
    at_px: [f32; 2],
    anchor: [f32; 2],
    color: [f32; 4],
}

/// A run of consecutive primitives drawn by one pipeline.
#[derive(Debug, Clone, PartialEq)]
enum Batch {
    Shapes(std::ops::Range<u32>),
    Fills(std::ops::Range<u32>),
}

/// sRGB component to linear.
fn linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A straight sRGB colour as the shaders take it: linear, premultiplied.
pub fn premultiplied_linear(c: Rgba) -> [f32; 4] {
    let a = c[3].clamp(0.0, 1.0);
    [linear(c[0]) * a, linear(c[1]) * a, linear(c[2]) * a, a]
}

/// A buffer that grows to fit what it is given.
struct GrowBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> GrowBuffer {
        let capacity = 4096;
        GrowBuffer {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: capacity,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            capacity,
            usage,
            label,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let need = bytes.len() as u64;
        if need > self.capacity {
            self.capacity = need.next_power_of_two();
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: self.capacity,
                usage: self.usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// The long-lived renderer: pipelines, atlas and per-frame buffers.
pub struct Renderer {
    format: wgpu::TextureFormat,
    sample_count: u32,
    shapes: wgpu::RenderPipeline,
    fills: wgpu::RenderPipeline,
    text: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    atlas_texture: wgpu::Texture,
    atlas_group: wgpu::BindGroup,
    atlas: GlyphAtlas,
    shape_buffer: GrowBuffer,
    fill_buffer: GrowBuffer,
    glyph_buffer: GrowBuffer,
    // Per-frame CPU staging, kept to reuse their allocations.
    shape_data: Vec<ShapeInstance>,
    fill_data: Vec<FillVertex>,
    glyph_data: Vec<GlyphInstance>,
    batches: Vec<Batch>,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("format", &self.format)
            .field("sample_count", &self.sample_count)
            .finish()
    }
}

fn blend_target(format: wgpu::TextureFormat) -> [Option<wgpu::ColorTargetState>; 1] {
    [Some(wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        write_mask: wgpu::ColorWrites::ALL,
    })]
}

/// The WGSL sources, by file name, for the pipelines and the validation test.
pub const SHADERS: &[(&str, &str)] = &[
    ("shapes.wgsl", include_str!("../../../shaders/shapes.wgsl")),
    ("fill.wgsl", include_str!("../../../shaders/fill.wgsl")),
    ("text.wgsl", include_str!("../../../shaders/text.wgsl")),
];

impl Renderer {
    /// Builds the pipelines for targets of `format` with `sample_count`
    /// samples (1 or 4).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Renderer {
        let module = |name: &str| {
            let source = SHADERS
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, s)| *s)
                .expect("every pipeline's shader is in SHADERS");
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("handarm globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<Globals>() as u64),
                },
                count: None,
            }],
        });
        let atlas_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("handarm glyph atlas"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("handarm globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("handarm globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let atlas_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("handarm glyph atlas"),
            size: wgpu::Extent3d {
                width: ATLAS_SIZE,
                height: ATLAS_SIZE,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("handarm glyph atlas"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        let atlas_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("handarm glyph atlas"),
            layout: &atlas_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(
                        &atlas_texture.create_view(&wgpu::TextureViewDescriptor::default()),
                    ),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });

        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let pipeline = |label: &str,
                        shader: &wgpu::ShaderModule,
                        layouts: &[Option<&wgpu::BindGroupLayout>],
                        buffer: wgpu::VertexBufferLayout,
                        topology: wgpu::PrimitiveTopology| {
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: layouts,
                immediate_size: 0,
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(buffer)],
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    ..Default::default()
                },
                depth_stencil: None,
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: shader,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &blend_target(format),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        const SHAPE_ATTRS: [wgpu::VertexAttribute; 9] = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x2, 3 => Float32, 4 => Float32,
            5 => Float32x2, 6 => Uint32, 7 => Float32x4, 8 => Float32x4
        ];
        // The u32 padding after `kind` is skipped by the offsets: kind sits at 40,
        // fill at 48.
        const _: () = assert!(std::mem::offset_of!(ShapeInstance, fill) == 48);
        const FILL_ATTRS: [wgpu::VertexAttribute; 2] =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4];
        const GLYPH_ATTRS: [wgpu::VertexAttribute; 3] =
            wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
        let mut shape_attrs = SHAPE_ATTRS;
        // vertex_attr_array packs attributes back to back; skip the padding.
        shape_attrs[7].offset = std::mem::offset_of!(ShapeInstance, fill) as u64;
        shape_attrs[8].offset = std::mem::offset_of!(ShapeInstance, stroke) as u64;

        let shapes_module = module("shapes.wgsl");
        let fill_module = module("fill.wgsl");
        let text_module = module("text.wgsl");
        let shapes = pipeline(
            "handarm shapes",
            &shapes_module,
            &[Some(&globals_layout)],
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<ShapeInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &shape_attrs,
            },
            wgpu::PrimitiveTopology::TriangleStrip,
        );
        let fills = pipeline(
            "handarm fills",
            &fill_module,
            &[Some(&globals_layout)],
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<FillVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &FILL_ATTRS,
            },
            wgpu::PrimitiveTopology::TriangleList,
        );
        let text = pipeline(
            "handarm text",
            &text_module,
            &[Some(&globals_layout), Some(&atlas_layout)],
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<GlyphInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &GLYPH_ATTRS,
            },
            wgpu::PrimitiveTopology::TriangleStrip,
        );
        Renderer {
            format,
            sample_count,
            shapes,
            fills,
            text,
            globals,
            globals_group,
            atlas_texture,
            atlas_group,
            atlas: GlyphAtlas::new(),
            shape_buffer: GrowBuffer::new(
                device,
                "handarm shape instances",
                wgpu::BufferUsages::VERTEX,
            ),
            fill_buffer: GrowBuffer::new(
                device,
                "handarm fill vertices",
                wgpu::BufferUsages::VERTEX,
            ),
            glyph_buffer: GrowBuffer::new(
                device,
                "handarm glyph instances",
                wgpu::BufferUsages::VERTEX,
            ),
            shape_data: Vec::new(),
            fill_data: Vec::new(),
            glyph_data: Vec::new(),
            batches: Vec::new(),
        }
    }

    /// Samples per pixel of the targets this renderer draws into.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// The colour format it draws.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Converts `scene` for a target of `size_px` and uploads it.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        size_px: [u32; 2],
    ) {
        let (w, h) = (size_px[0].max(1) as f32, size_px[1].max(1) as f32);
        let view = scene.view;
        let span = view.size();
        let k = w / span.x.max(f32::MIN_POSITIVE);
        let ky = h / span.y.max(f32::MIN_POSITIVE);
        let px = |p: Vec2| [(p.x - view.min.x) * k, (view.max.y - p.y) * ky];
        // Hairlines stay visible at small sizes.
        let width = |w: f32| (w * k).max(1.0);

        self.shape_data.clear();
        self.fill_data.clear();
        self.batches.clear();
        let mut texts: Vec<TextRun> = Vec::new();
        for prim in &scene.primitives {
            match prim {
                Primitive::Segment {
                    a,
                    b,
                    width: wd,
                    color,
                } => {
                    self.push_shape(ShapeInstance {
                        p0: px(*a),
                        p1: px(*b),
                        radius: 0.5 * width(*wd),
                        kind: KIND_CAPSULE,
                        fill: premultiplied_linear(*color),
                        ..ShapeInstance::zeroed()
                    });
                }
                Primitive::Disc {
                    center,
                    radius,
                    fill,
                    stroke,
                    stroke_width,
                } => {
                    self.push_shape(ShapeInstance {
                        p0: px(*center),
                        p1: px(*center),
                        radius: radius * k,
                        stroke_width: if *stroke_width > 0.0 {
                            width(*stroke_width)
                        } else {
                            0.0
                        },
                        kind: KIND_DISC,
                        fill: premultiplied_linear(*fill),
                        stroke: premultiplied_linear(*stroke),
                        ..ShapeInstance::zeroed()
                    });
                }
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
                    self.push_shape(ShapeInstance {
                        p0: px(*center),
                        half_size: [half.x * k, half.y * k],
                        radius: (corner * k).min(half.x * k).min(half.y * k),
                        stroke_width: if *stroke_width > 0.0 {
                            width(*stroke_width)
                        } else {
                            0.0
                        },
                        rotation: [c, s],
                        kind: KIND_BOX,
                        fill: premultiplied_linear(*fill),
                        stroke: premultiplied_linear(*stroke),
                        ..ShapeInstance::zeroed()
                    });
                }
                Primitive::Polygon { points, color } => {
                    let flat: Vec<f64> =
                        points.iter().flat_map(|p| px(*p)).map(f64::from).collect();
                    let Ok(indices) = earcutr::earcut(&flat, &[], 2) else {
                        continue;
                    };
                    let color = premultiplied_linear(*color);
                    let start = self.fill_data.len() as u32;
                    for i in indices {
                        self.fill_data.push(FillVertex {
                            pos: [flat[2 * i] as f32, flat[2 * i + 1] as f32],
                            color,
                        });
                    }
                    let end = self.fill_data.len() as u32;
                    match self.batches.last_mut() {
                        Some(Batch::Fills(r)) if r.end == start => r.end = end,
                        _ => self.batches.push(Batch::Fills(start..end)),
                    }
                }
                Primitive::Text {
                    pos,
                    text,
                    size,
                    color,
                    anchor,
                } => texts.push(TextRun {
                    text,
                    size_px: size * ky,
                    at_px: px(*pos),
                    anchor: *anchor,
                    color: premultiplied_linear(*color),
                }),
            }
        }

        // Text: if the atlas fills up mid-frame it starts over, and the
        // frame's glyphs are laid out again against the new atlas.
        for _ in 0..2 {
            let generation = self.atlas.generation;
            self.glyph_data.clear();
            for t in &texts {
                let [tw, th] = self.atlas.measure(t.text, t.size_px);
                let top_left = [t.at_px[0] - t.anchor[0] * tw, t.at_px[1] - t.anchor[1] * th];
                self.atlas
                    .layout(t.text, t.size_px, top_left, t.color, &mut self.glyph_data);
            }
            if self.atlas.generation == generation {
                break;
            }
        }
        for u in self.atlas.take_updates() {
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.atlas_texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: u.xy[0],
                        y: u.xy[1],
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                &u.pixels,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(u.size[0]),
                    rows_per_image: Some(u.size[1]),
                },
                wgpu::Extent3d {
                    width: u.size[0],
                    height: u.size[1],
                    depth_or_array_layers: 1,
                },
            );
        }

        queue.write_buffer(
            &self.globals,
            0,
            bytemuck::bytes_of(&Globals {
                viewport_px: [w, h],
                _pad: [0.0; 2],
            }),
        );
        self.shape_buffer
            .write(device, queue, bytemuck::cast_slice(&self.shape_data));
        self.fill_buffer
            .write(device, queue, bytemuck::cast_slice(&self.fill_data));
        self.glyph_buffer
            .write(device, queue, bytemuck::cast_slice(&self.glyph_data));
    }

    fn push_shape(&mut self, s: ShapeInstance) {
        let i = self.shape_data.len() as u32;
        self.shape_data.push(s);
        match self.batches.last_mut() {
            Some(Batch::Shapes(r)) if r.end == i => r.end = i + 1,
            _ => self.batches.push(Batch::Shapes(i..i + 1)),
        }
    }

    /// Records the prepared scene into `pass` (whose target has this
    /// renderer's format and sample count).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.globals_group, &[]);
        for batch in &self.batches {
            match batch {
                Batch::Shapes(r) => {
                    pass.set_pipeline(&self.shapes);
                    pass.set_vertex_buffer(0, self.shape_buffer.buffer.slice(..));
                    pass.draw(0..4, r.clone());
                }
                Batch::Fills(r) => {
                    pass.set_pipeline(&self.fills);
                    pass.set_vertex_buffer(0, self.fill_buffer.buffer.slice(..));
                    pass.draw(r.clone(), 0..1);
                }
            }
        }
        if !self.glyph_data.is_empty() {
            pass.set_pipeline(&self.text);
            pass.set_bind_group(1, &self.atlas_group, &[]);
            pass.set_vertex_buffer(0, self.glyph_buffer.buffer.slice(..));
            pass.draw(0..4, 0..self.glyph_data.len() as u32);
        }
    }
}

/// The clear colour for a scene's background, linear.
pub fn clear_color(scene: &Scene) -> wgpu::Color {
    match scene.background {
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

/// A colour texture the renderer draws scenes into (with its MSAA
/// companion where the renderer multisamples): the window's view and the
/// exporter's [`Offscreen`] both draw through it.
pub struct Target {
    size: [u32; 2],
    msaa: Option<wgpu::TextureView>,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl std::fmt::Debug for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Target").field("size", &self.size).finish()
    }
}

/// Largest side of a target, px.
pub const MAX_SIDE: u32 = 8192;

/// The same texels as [`OFFSCREEN_FORMAT`] without the sRGB decode, for a
/// UI that samples textures as sRGB-encoded values (egui on a non-sRGB
/// framebuffer).
pub const UNORM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

impl Target {
    /// A target of `size_px` for `renderer`, usable as `usage` besides a
    /// render attachment (COPY_SRC for read-back, TEXTURE_BINDING to show
    /// it in a UI).
    pub fn new(
        gpu: &Gpu,
        renderer: &Renderer,
        size_px: [u32; 2],
        usage: wgpu::TextureUsages,
    ) -> Result<Target, RenderError> {
        let [width, height] = size_px;
        let max = MAX_SIDE.min(gpu.device.limits().max_texture_dimension_2d);
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadSize {
                width,
                height,
                rule: format!("each side must be between 1 and {max} px"),
            });
        }
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str,
                       samples: u32,
                       usage: wgpu::TextureUsages,
                       views: &[wgpu::TextureFormat]| {
            gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format: renderer.format(),
                usage,
                view_formats: views,
            })
        };
        let unorm = if renderer.format() == OFFSCREEN_FORMAT {
            &[UNORM_FORMAT][..]
        } else {
            &[]
        };
        let colour = texture(
            "handarm target",
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
            unorm,
        );
        let msaa = (renderer.sample_count() > 1).then(|| {
            texture(
                "handarm target msaa",
                renderer.sample_count(),
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                &[],
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        Ok(Target {
            size: size_px,
            view: colour.create_view(&wgpu::TextureViewDescriptor::default()),
            msaa,
            texture: colour,
        })
    }

    /// Size, px.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The colour texture.
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    /// A view of the colour texture as [`UNORM_FORMAT`] (the stored sRGB
    /// bytes, undecoded), for showing it in a UI.
    pub fn unorm_view(&self) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("handarm target (unorm view)"),
            format: Some(UNORM_FORMAT),
            ..Default::default()
        })
    }

    /// Prepares `scene` and records its drawing into `encoder`.
    pub fn encode(
        &self,
        gpu: &Gpu,
        renderer: &mut Renderer,
        encoder: &mut wgpu::CommandEncoder,
        scene: &Scene,
    ) {
        renderer.prepare(&gpu.device, &gpu.queue, scene, self.size);
        let (view, resolve_target) = match &self.msaa {
            Some(m) => (m, Some(&self.view)),
            None => (&self.view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("handarm scene pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear_color(scene)),
                    store: if self.msaa.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        renderer.draw(&mut pass);
    }
}

/// An offscreen target with read-back: what the exporter renders into.
pub struct Offscreen {
    target: Target,
    readback: wgpu::Buffer,
    padded_bytes_per_row: u32,
}

impl std::fmt::Debug for Offscreen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Offscreen")
            .field("size", &self.target.size)
            .finish()
    }
}

impl Offscreen {
    /// A target of `size_px` for `renderer`'s sample count.
    pub fn new(
        gpu: &Gpu,
        renderer: &Renderer,
        size_px: [u32; 2],
    ) -> Result<Offscreen, RenderError> {
        let target = Target::new(gpu, renderer, size_px, wgpu::TextureUsages::COPY_SRC)?;
        let [width, height] = size_px;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_bytes_per_row = (width * 4).div_ceil(align) * align;
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("handarm readback"),
            size: padded_bytes_per_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Offscreen {
            target,
            readback,
            padded_bytes_per_row,
        })
    }

    /// Size, px.
    pub fn size(&self) -> [u32; 2] {
        self.target.size
    }

    /// Renders `scene` and reads it back as RGBA8, sRGB, straight alpha,
    /// rows top to bottom, into `pixels` (resized to width·height·4).
    pub fn render(
        &self,
        gpu: &Gpu,
        renderer: &mut Renderer,
        scene: &Scene,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("handarm offscreen frame"),
            });
        self.target.encode(gpu, renderer, &mut encoder, scene);
        let [width, height] = self.target.size;
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.target.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_bytes_per_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        let submission = gpu.queue.submit(std::iter::once(encoder.finish()));
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: None,
            })
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            let row = (width * 4) as usize;
            pixels.clear();
            pixels.reserve(row * height as usize);
            for y in 0..height as usize {
                let start = y * self.padded_bytes_per_row as usize;
                pixels.extend_from_slice(&data[start..start + row]);
            }
        }
        self.readback.unmap();
        if scene.background.is_none() {
            unpremultiply(pixels);
        }
        Ok(())
    }
}

/// The target holds sRGB-encoded linear premultiplied colour; PNG wants
/// straight alpha. Divide by alpha in linear light, then encode again.
fn unpremultiply(pixels: &mut [u8]) {
    let to_linear: Vec<f32> = (0..=255).map(|i| linear(i as f32 / 255.0)).collect();
    let encode = |l: f32| -> u8 {
        let l = l.clamp(0.0, 1.0);
        let s = if l <= 0.0031308 {
            l * 12.92
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    for px in pixels.chunks_exact_mut(4) {
        let a = px[3] as f32 / 255.0;
        if a > 0.0 && a < 1.0 {
            for c in &mut px[..3] {
                *c = encode(to_linear[*c as usize] / a);
            }
        }
    }
}
