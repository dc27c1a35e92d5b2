//! Textures the renderer draws into: a [`Target`] (the window's view draws
//! through one) and an [`Offscreen`] target with read-back (what every
//! export renders into); [`Readback`], the one copy-and-map of a texture's
//! pixels (the offscreen target's and the window's screenshot).

use super::prepare::PreparedScene;
use super::{Gpu, MAX_SIDE, OFFSCREEN_FORMAT, RenderError, UNORM_FORMAT};
use crate::draw::colour::{linear_from_srgb, srgb_from_linear, to_u8};
use crate::draw::scene::Scene;

/// A colour texture of the renderer's format.
pub struct Target {
    size: [u32; 2],
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl std::fmt::Debug for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Target").field("size", &self.size).finish()
    }
}

impl Target {
    /// A target of `size_px` for `gpu`'s renderer, usable as `usage`
    /// besides a render attachment (COPY_SRC for read-back,
    /// TEXTURE_BINDING to show it in a UI).
    pub fn new(
        gpu: &Gpu,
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
        let format = gpu.renderer().format();
        let unorm = if format == OFFSCREEN_FORMAT {
            &[UNORM_FORMAT][..]
        } else {
            &[]
        };
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("handarm target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
            view_formats: unorm,
        });
        Ok(Target {
            size: size_px,
            view: texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("handarm offscreen target view"),
                ..Default::default()
            }),
            texture,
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

    /// The view the renderer draws into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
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

    /// Prepares `scene` with `gpu`'s renderer and records its drawing into
    /// `encoder`.
    pub fn encode(&self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, scene: &Scene) {
        let renderer = gpu.renderer();
        let prepared = renderer.prepare(gpu, scene, self.size);
        renderer.render(encoder, &self.view, &prepared);
    }
}

/// An offscreen target with read-back: what the exporter renders into.
pub struct Offscreen {
    target: Target,
    readback: Readback,
}

impl std::fmt::Debug for Offscreen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Offscreen")
            .field("size", &self.target.size)
            .finish()
    }
}

impl Offscreen {
    /// A target of `size_px`.
    pub fn new(gpu: &Gpu, size_px: [u32; 2]) -> Result<Offscreen, RenderError> {
        let target = Target::new(gpu, size_px, wgpu::TextureUsages::COPY_SRC)?;
        let readback = Readback::new(gpu, size_px, "handarm readback");
        Ok(Offscreen { target, readback })
    }

    /// Size, px.
    pub fn size(&self) -> [u32; 2] {
        self.target.size
    }

    /// The view the renderer draws into.
    pub fn view(&self) -> &wgpu::TextureView {
        self.target.view()
    }

    /// Renders `scene` and reads it back as RGBA8, sRGB, straight alpha,
    /// rows top to bottom, into `pixels` (resized to width·height·4).
    pub fn render(
        &self,
        gpu: &Gpu,
        scene: &Scene,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        let frame = self.submit(gpu, scene);
        self.read_frame(gpu, frame, pixels)
    }

    /// Prepares `scene`, and submits its drawing and read-back without
    /// waiting for them: the GPU works while the caller does something
    /// else (prepares the next frame for another target, say). Read the
    /// pixels with [`Offscreen::read_frame`] before submitting to this
    /// target again.
    pub fn submit(&self, gpu: &Gpu, scene: &Scene) -> SubmittedFrame {
        let prepared = gpu.renderer().prepare(gpu, scene, self.size());
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("handarm offscreen frame"),
            });
        self.encode(gpu, &mut encoder, &prepared);
        let index = gpu.queue.submit(std::iter::once(encoder.finish()));
        SubmittedFrame { prepared, index }
    }

    /// Waits for `frame` (this target's last [`Offscreen::submit`]) and
    /// reads its pixels as [`Offscreen::render`] returns them. Later
    /// submissions (to other targets) are not waited for.
    pub fn read_frame(
        &self,
        gpu: &Gpu,
        frame: SubmittedFrame,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        self.read_after(gpu, &frame.prepared, Some(frame.index), pixels)
    }

    /// Records drawing `prepared` (of this target's size) and copying the
    /// result to the read-back buffer.
    pub fn encode(&self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, prepared: &PreparedScene) {
        debug_assert_eq!(prepared.size_px(), self.size(), "prepared for this size");
        gpu.renderer().render(encoder, self.view(), prepared);
        self.readback.copy_from(encoder, &self.target.texture);
    }

    /// Waits for the submitted [`Offscreen::encode`] of `prepared` and
    /// reads its pixels as [`Offscreen::render`] returns them.
    pub fn read(
        &self,
        gpu: &Gpu,
        prepared: &PreparedScene,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        self.read_after(gpu, prepared, None, pixels)
    }

    /// [`Offscreen::read`], waiting for submission `index` only (`None`:
    /// for the latest).
    fn read_after(
        &self,
        gpu: &Gpu,
        prepared: &PreparedScene,
        index: Option<wgpu::SubmissionIndex>,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        self.readback.read(gpu, index, pixels)?;
        if prepared.is_transparent() {
            unpremultiply(pixels);
        }
        Ok(())
    }
}

/// A read-back buffer for a texture of one size: rows padded to wgpu's
/// copy alignment, read back as tight RGBA8 rows, top to bottom, in the
/// texture's own channel order.
pub struct Readback {
    buffer: wgpu::Buffer,
    size: [u32; 2],
    padded_row: u32,
}

impl std::fmt::Debug for Readback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Readback")
            .field("size", &self.size)
            .finish()
    }
}

impl Readback {
    /// A buffer for a 4-byte-per-pixel texture of `size_px`.
    pub fn new(gpu: &Gpu, size_px: [u32; 2], label: &str) -> Readback {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (size_px[0] * 4).div_ceil(align) * align;
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: padded_row as u64 * size_px[1] as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Readback {
            buffer,
            size: size_px,
            padded_row,
        }
    }

    /// Records copying `texture` (of this buffer's size) into the buffer.
    pub fn copy_from(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        let [width, height] = self.size;
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for submission `index` (`None`: the latest) and reads the
    /// copied pixels into `pixels` (resized to width·height·4).
    pub fn read(
        &self,
        gpu: &Gpu,
        index: Option<wgpu::SubmissionIndex>,
        pixels: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        let slice = self.buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let failed = |e: &dyn std::fmt::Display| RenderError::Readback(e.to_string());
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: index,
                timeout: None,
            })
            .map_err(|e| failed(&e))?;
        rx.recv().map_err(|e| failed(&e))?.map_err(|e| failed(&e))?;
        {
            let data = slice.get_mapped_range().map_err(|e| failed(&e))?;
            let [width, height] = self.size;
            let row = (width * 4) as usize;
            pixels.clear();
            pixels.reserve(row * height as usize);
            for y in 0..height as usize {
                let start = y * self.padded_row as usize;
                pixels.extend_from_slice(&data[start..start + row]);
            }
        }
        self.buffer.unmap();
        Ok(())
    }
}

/// A frame submitted to an [`Offscreen`] target and not read yet.
pub struct SubmittedFrame {
    prepared: PreparedScene,
    index: wgpu::SubmissionIndex,
}

impl std::fmt::Debug for SubmittedFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SubmittedFrame")
            .field("size", &self.prepared.size_px())
            .finish()
    }
}

/// The target holds sRGB-encoded linear premultiplied colour; PNG wants
/// straight alpha. Divide by alpha in linear light, then encode again.
fn unpremultiply(pixels: &mut [u8]) {
    let to_linear: Vec<f32> = (0..=255)
        .map(|i| linear_from_srgb(i as f32 / 255.0))
        .collect();
    for px in pixels.chunks_exact_mut(4) {
        let a = px[3] as f32 / 255.0;
        if a > 0.0 && a < 1.0 {
            for c in &mut px[..3] {
                *c = to_u8(srgb_from_linear(to_linear[*c as usize] / a));
            }
        }
    }
}
