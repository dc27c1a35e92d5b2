//! The GPU renderer: a [`Scene`](crate::draw::scene::Scene) into pixels of
//! any texture it is given.
//!
//! **How it works.** It comes in two halves, like rerun's re_renderer
//! (renderers in a context, per-frame draw data apart). The long-lived
//! [`Renderer`] ([`pipelines`]) holds what is built once per device: shader
//! modules, pipelines, bind group layouts, the sampler and the glyph atlas;
//! [`Gpu::renderer`] builds it on first use and every caller shares it. Each
//! frame, [`Renderer::prepare`] ([`prepare`]) maps the scene's world
//! coordinates to target pixels on the CPU, converts colours to linear
//! premultiplied ([`crate::draw::colour`]) and uploads them into a [`PreparedScene`] that
//! owns its buffers; [`Renderer::render`] records a pass into a
//! `&TextureView` the caller gives (or [`Renderer::draw`] into a pass the
//! caller owns). Any number of prepared scenes can be drawn in one
//! submission.
//!
//! Shapes are instanced signed distance fields with a one-pixel coverage
//! ramp: they carry their own anti-aliasing, so targets have one sample per
//! pixel (4x MSAA changed at most 16 of 600 000 opaque pixels, each by one
//! level). The target is sRGB, so blending happens in linear light and the
//! stored bytes are sRGB. Text is drawn on top of all shapes.
//!
//! The renderer knows nothing of windows, egui or the physics: the window
//! and the headless exporter are two callers of the same code
//! ([`Offscreen`] is the exporter's target).

mod instances;
pub mod pipelines;
pub mod prepare;
pub mod target;
pub mod text;

use std::sync::OnceLock;

pub use pipelines::{Renderer, SHADERS};
pub use prepare::PreparedScene;
pub use prepare::clear_color;
pub use target::{Offscreen, Readback, Target};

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
    /// The pipelines for [`OFFSCREEN_FORMAT`], built on first use.
    renderer: OnceLock<Renderer>,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu")
            .field("adapter", &self.info.name)
            .finish()
    }
}

/// Whether the offscreen target can be made on `adapter`: it views its
/// texture in a second format (wgpu's downlevel `VIEW_FORMATS`), which GL
/// adapters may lack.
fn offscreen_capable(adapter: &wgpu::Adapter) -> Result<(), RenderError> {
    let downlevel = adapter.get_downlevel_capabilities();
    if downlevel.flags.contains(wgpu::DownlevelFlags::VIEW_FORMATS) {
        return Ok(());
    }
    let info = adapter.get_info();
    Err(RenderError::Device {
        adapter: format!("{} ({:?})", info.name, info.backend),
        message: "it cannot view a texture in a second format (downlevel VIEW_FORMATS)".to_owned(),
    })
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
                // An adapter the offscreen target cannot use (GL without
                // view formats) is a reason, and the next backends are
                // tried.
                Ok(adapter) => match offscreen_capable(&adapter) {
                    Ok(()) => return Gpu::from_adapter(&adapter),
                    Err(e) => reasons.push(e.to_string()),
                },
                Err(e) => reasons.push(e.to_string()),
            }
        }
        Err(RenderError::NoAdapter(reasons.join("; ")))
    }

    /// A device on a given adapter (the window's, for instance).
    /// (An export from it needs [`offscreen_capable`] too.)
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
        Ok(Gpu {
            device,
            queue,
            info,
            renderer: OnceLock::new(),
        })
    }

    /// The device's renderer for [`OFFSCREEN_FORMAT`] targets, built on
    /// first use and shared by every caller (the window's view, every
    /// export, every Save click) from then on.
    pub fn renderer(&self) -> &Renderer {
        self.renderer
            .get_or_init(|| Renderer::new(&self.device, OFFSCREEN_FORMAT))
    }
}

pub use crate::draw::scene::MAX_SIDE;

/// The same texels as [`OFFSCREEN_FORMAT`] without the sRGB decode, for a
/// UI that samples textures as sRGB-encoded values (egui on a non-sRGB
/// framebuffer).
pub const UNORM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
