//! The long-lived half of the renderer: shader modules, pipelines, bind
//! group layouts, the sampler and the glyph atlas, built once per device
//! ([`crate::draw::render::Gpu::renderer`]) and shared by the window view,
//! every export and every Save click.
//!
//! A [`Renderer`] is `Sync`: [`Renderer::prepare`] takes `&self`, and the
//! one piece of state it changes, the glyph atlas, sits behind a mutex.
//! When the atlas fills up it starts over on a fresh texture (an
//! [`AtlasPage`], twice the side if one scene's glyphs alone overfilled
//! it); scenes prepared against the old page keep it alive through their
//! `Arc`, so no prepared scene ever samples a glyph another scene
//! overwrote.

use std::sync::{Arc, Mutex, PoisonError};

use super::MAX_SIDE;
use super::instances::{Globals, ShapeInstance};
use super::text::{AtlasUpdate, GlyphAtlas, GlyphInstance};

/// The WGSL sources, by file name, for the pipelines and the validation test.
pub const SHADERS: &[(&str, &str)] = &[
    ("shapes.wgsl", include_str!("../../../shaders/shapes.wgsl")),
    ("text.wgsl", include_str!("../../../shaders/text.wgsl")),
];

/// Pipelines for one device and one target format.
pub struct Renderer {
    format: wgpu::TextureFormat,
    pub(super) shapes: wgpu::RenderPipeline,
    pub(super) text: wgpu::RenderPipeline,
    pub(super) globals_layout: wgpu::BindGroupLayout,
    atlas_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    atlas: Mutex<Atlas>,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("format", &self.format)
            .finish()
    }
}

/// The glyph cache and the texture its glyphs live in now.
struct Atlas {
    glyphs: GlyphAtlas,
    page: Arc<AtlasPage>,
}

/// One atlas texture and its bind group. Replaced, not overwritten, when
/// the atlas starts over.
#[derive(Debug)]
pub struct AtlasPage {
    texture: wgpu::Texture,
    pub(super) group: wgpu::BindGroup,
    /// The [`GlyphAtlas::generation`] whose glyphs it holds.
    generation: u64,
}

/// Shape instances: the u32 padding after `kind` is skipped by the
/// offsets (kind sits at 40, fill at 48).
const SHAPE_ATTRS: [wgpu::VertexAttribute; 9] = {
    let mut a = wgpu::vertex_attr_array![
        0 => Float32x2, 1 => Float32x2, 2 => Float32x2, 3 => Float32, 4 => Float32,
        5 => Float32x2, 6 => Uint32, 7 => Float32x4, 8 => Float32x4
    ];
    // vertex_attr_array packs attributes back to back; skip the padding.
    a[7].offset = std::mem::offset_of!(ShapeInstance, fill) as u64;
    a[8].offset = std::mem::offset_of!(ShapeInstance, stroke) as u64;
    a
};
const _: () = assert!(std::mem::offset_of!(ShapeInstance, fill) == 48);

const GLYPH_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];

impl Renderer {
    /// Builds the pipelines for targets of `format` (one sample per pixel:
    /// the shapes carry their own anti-aliasing).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Renderer {
        let globals_layout = globals_layout(device);
        let atlas_layout = atlas_layout(device);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("handarm glyph atlas"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        let shapes = pipeline(
            device,
            format,
            "shapes.wgsl",
            &[Some(&globals_layout)],
            instances::<ShapeInstance>(&SHAPE_ATTRS),
        );
        let text = pipeline(
            device,
            format,
            "text.wgsl",
            &[Some(&globals_layout), Some(&atlas_layout)],
            instances::<GlyphInstance>(&GLYPH_ATTRS),
        );
        let glyphs = GlyphAtlas::new();
        let page = AtlasPage::new(device, &atlas_layout, &sampler, 0, glyphs.side());
        Renderer {
            format,
            shapes,
            text,
            globals_layout,
            atlas_layout,
            sampler,
            atlas: Mutex::new(Atlas {
                glyphs,
                page: Arc::new(page),
            }),
        }
    }

    /// The colour format it draws.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// How many times the glyph atlas has started over (a diagnostic).
    pub fn atlas_generation(&self) -> u64 {
        self.atlas
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .glyphs
            .generation
    }

    /// Runs `lay_out` (a scene's text layout) against the atlas until one
    /// run fits, uploads what was rasterised, and returns the page the
    /// glyphs sample.
    pub(super) fn layout_text(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mut lay_out: impl FnMut(&mut GlyphAtlas),
    ) -> Arc<AtlasPage> {
        let mut atlas = self.atlas.lock().unwrap_or_else(PoisonError::into_inner);
        let max_side = MAX_SIDE.min(device.limits().max_texture_dimension_2d);
        // Whether the atlas held only this scene's glyphs when the run began.
        let mut only_ours = false;
        loop {
            let generation = atlas.glyphs.generation;
            lay_out(&mut atlas.glyphs);
            if atlas.glyphs.generation == generation {
                break;
            }
            // It filled up and started over mid-run: run again. If it was
            // already this scene's alone, the scene needs a bigger one.
            if only_ours {
                let side = 2 * atlas.glyphs.side();
                if side > max_side {
                    // Some glyphs will be wrong: the device holds no
                    // bigger texture (8192² holds 64 times what the first
                    // 1024² does).
                    break;
                }
                atlas.glyphs.start_over(side);
            }
            only_ours = true;
        }
        let generation = atlas.glyphs.generation;
        if atlas.page.generation != generation {
            let side = atlas.glyphs.side();
            let page = AtlasPage::new(device, &self.atlas_layout, &self.sampler, generation, side);
            atlas.page = Arc::new(page);
        }
        for u in atlas.glyphs.take_updates() {
            atlas.page.upload(queue, &u);
        }
        atlas.page.clone()
    }
}

impl AtlasPage {
    fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        generation: u64,
        side: u32,
    ) -> AtlasPage {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("handarm glyph atlas"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("handarm glyph atlas view"),
            ..Default::default()
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("handarm glyph atlas"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        });
        AtlasPage {
            texture,
            group,
            generation,
        }
    }

    fn upload(&self, queue: &wgpu::Queue, u: &AtlasUpdate) {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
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
}

fn globals_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
    })
}

fn atlas_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
    })
}

/// One instance of `T` per quad.
fn instances<T>(attributes: &[wgpu::VertexAttribute]) -> wgpu::VertexBufferLayout<'_> {
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<T>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes,
    }
}

/// An instanced-quad pipeline (four-vertex triangle strips) from the shader
/// `name` in [`SHADERS`], blending premultiplied colour.
fn pipeline(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    name: &str,
    layouts: &[Option<&wgpu::BindGroupLayout>],
    buffer: wgpu::VertexBufferLayout,
) -> wgpu::RenderPipeline {
    let source = SHADERS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
        .expect("every pipeline's shader is in SHADERS");
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: layouts,
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(name),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(buffer)],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
