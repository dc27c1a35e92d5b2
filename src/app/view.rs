//! The linkage view: the library's scene step and renderer drawing into a
//! texture that egui shows as an image.
//!
//! The texture is a [`Target`] of the offscreen format, drawn by the
//! device's shared [`Renderer`](handarm::draw::render::Renderer), the one
//! the exports use, so the window shows the picture an export writes. egui
//! samples it through an undecoded (`Rgba8Unorm`) view: egui-wgpu on a
//! non-sRGB framebuffer expects sRGB-encoded texels, and the sRGB view would
//! hand it linear values (a darker picture). It is registered once as a
//! native texture; when the view's size in physical pixels changes, a new
//! target replaces it under the same egui id. One sample per pixel: the
//! shapes carry their own anti-aliasing.

use handarm::draw::render::{Gpu, Target};
use handarm::draw::scene::Scene;

/// The view's GPU side.
pub struct LinkView {
    target: Target,
    /// The egui texture id the UI shows.
    pub texture_id: egui::TextureId,
}

impl std::fmt::Debug for LinkView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkView")
            .field("size", &self.target.size())
            .finish()
    }
}

/// Largest side of the view texture, px.
const MAX_VIEW_SIDE: u32 = 4096;

fn usage() -> wgpu::TextureUsages {
    wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC
}

impl LinkView {
    /// A view registered with `egui_rend`.
    pub fn new(
        gpu: &Gpu,
        egui_rend: &mut egui_wgpu::Renderer,
    ) -> Result<LinkView, handarm::draw::render::RenderError> {
        let target = Target::new(gpu, [16, 16], usage())?;
        let texture_id = egui_rend.register_native_texture(
            &gpu.device,
            &target.unorm_view(),
            wgpu::FilterMode::Linear,
        );
        Ok(LinkView { target, texture_id })
    }

    /// Size of the texture, px.
    pub fn size(&self) -> [u32; 2] {
        self.target.size()
    }

    /// Resizes the texture to `size_px` (clamped) if it differs.
    pub fn resize(&mut self, gpu: &Gpu, egui_rend: &mut egui_wgpu::Renderer, size_px: [u32; 2]) {
        let size = size_px.map(|s| s.clamp(1, MAX_VIEW_SIDE));
        if size == self.target.size() {
            return;
        }
        // Within the device's limits by the clamp, so this cannot fail; keep
        // the old target if it somehow does.
        if let Ok(target) = Target::new(gpu, size, usage()) {
            egui_rend.update_egui_texture_from_wgpu_texture(
                &gpu.device,
                &target.unorm_view(),
                wgpu::FilterMode::Linear,
                self.texture_id,
            );
            self.target = target;
        }
    }

    /// Records `scene` into the texture.
    pub fn draw(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, scene: &Scene) {
        self.target.encode(gpu, encoder, scene);
    }
}
