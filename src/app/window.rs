//! The window loop: winit 0.30 events, one wgpu surface, egui on top.
//!
//! **How it works.** [`run`] starts a winit event loop with an
//! [`ApplicationHandler`]. On `resumed` it opens the window, makes a wgpu
//! surface and picks an adapter that can present to it, then builds the
//! device ([`Gpu::from_adapter`], the exporter's device set-up), egui's
//! winit and wgpu halves, and the [`LinkView`]. Each `RedrawRequested`
//! is one frame:
//!
//! 1. the app's clock advances the animation by the wall time since the
//!    last frame (the only clock; the scene step is given the time);
//! 2. egui runs the panels ([`ui::draw`]), which edit the [`AppState`]
//!    (a parameter change re-solves inside that call);
//! 3. exports asked for are carried out (a PNG, SVG or PDF of the view's
//!    scene at once, a GIF on a thread with its own renderer on the same
//!    device);
//! 4. the linkage view is rendered into its texture at the size egui laid
//!    it out at, in physical pixels (HiDPI), then egui paints the window
//!    into the surface texture, which is presented (vsync: `AutoVsync`).
//!
//! No busy loop: a frame asks for the next one only while something moves
//! (playing, a simulation or export running) or egui wants a repaint
//! (its `repaint_delay`, via `ControlFlow::WaitUntil`); otherwise the loop
//! sleeps in `ControlFlow::Wait` until an input event.
//!
//! With `--screenshot FILE --frames N` the loop runs N frames (after any
//! simulation started from the command line has finished), paints the last
//! one a second time into a texture it reads back, writes it as a PNG and
//! exits. `--frame-times` (or `HANDARM_FRAME_TIMES=1`) logs frame times;
//! `HANDARM_PROFILE=1` splits each frame into its phases (UI, view, paint,
//! and the wait for the GPU at present).

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use super::state::{AppState, Level, Source, panic_message};
use super::ui::{self, Chrome, StillFormat};
use super::view::LinkView;
use handarm::draw::export::write_png;
use handarm::draw::movie::{Exporter, write_scene_png};
use handarm::draw::render::Gpu;
use handarm::draw::scene::{self, Frame, Layout, Scene};
use handarm::draw::{pdf, svg};
use handarm::physics::params::ParamKey;

/// How the app is started.
#[derive(Debug, Clone)]
pub struct Options {
    /// Initial window size, physical px.
    pub size: [u32; 2],
    /// Write the window to this PNG after `frames` frames and exit.
    pub screenshot: Option<PathBuf>,
    /// Frames to run before the screenshot.
    pub frames: usize,
    /// Log frame times to stderr.
    pub frame_times: bool,
    /// Start a simulation of the trajectory inputs at once.
    pub simulate: bool,
    /// A parameter moved every frame around its starting value (`--drag`).
    pub drag: Option<(ParamKey, f64)>,
}

/// Runs the app until its window closes. The error is for the terminal:
/// what could go wrong before a window exists (no display, no GPU).
pub fn run(state: AppState, chrome: Chrome, opts: Options) -> Result<(), String> {
    let event_loop = EventLoop::new().map_err(|e| {
        format!(
            "cannot open a window ({e}); is a display available (DISPLAY, or run under xvfb-run)?"
        )
    })?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App {
        state,
        chrome,
        opts,
        gfx: None,
        fatal: None,
        last_frame: None,
        frames: 0,
        log: FrameLog::default(),
        gif: None,
        wake_at: None,
    };
    if app.opts.simulate {
        app.state.start_simulation();
    }
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("the window's event loop failed: {e}"))?;
    if let Some(e) = app.fatal {
        return Err(e);
    }
    if app.opts.frame_times || app.opts.screenshot.is_some() {
        app.log.summary();
    }
    Ok(())
}

/// Everything tied to the window and the GPU.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Arc<Gpu>,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_rend: egui_wgpu::Renderer,
    view: LinkView,
    /// The last full UI frame, when the surface can be copied into.
    ui_cache: Option<UiCache>,
    /// Whether the surface takes copies (COPY_DST), which the cache needs.
    can_cache: bool,
}

/// The window's last fully painted UI and the egui shapes it came from.
///
/// While a mode plays and nobody touches the UI, egui's shapes stay the
/// same from frame to frame: only the view's texture changes. Repainting
/// the whole window is then wasted work (on a software rasteriser, most of
/// the frame), so the cached picture is copied onto the surface and only
/// the view's image is drawn again on top.
struct UiCache {
    texture: wgpu::Texture,
    shapes: Vec<egui::epaint::ClippedShape>,
    pixels_per_point: f32,
    size: [u32; 2],
    /// The tessellated view image, drawn over the copy.
    view_jobs: Vec<egui::ClippedPrimitive>,
}

/// A GIF export on its own thread. The channel alone says how it ended:
/// a result, or, when the worker dropped the sender without sending (it
/// panicked), a failure; so a dead worker can never leave the app polling.
struct GifJob {
    done: Arc<AtomicUsize>,
    total: usize,
    result: mpsc::Receiver<Result<PathBuf, String>>,
    worker: Option<JoinHandle<()>>,
}

impl GifJob {
    /// Runs `work` on a thread; it counts frames in the counter it is given.
    fn spawn(
        total: usize,
        work: impl FnOnce(&AtomicUsize) -> Result<PathBuf, String> + Send + 'static,
    ) -> GifJob {
        let done = Arc::new(AtomicUsize::new(0));
        let (tx, rx) = mpsc::channel();
        let counter = done.clone();
        let worker = std::thread::spawn(move || {
            // The receiver is gone only if the app dropped the job.
            let _ = tx.send(work(&counter));
        });
        GifJob {
            done,
            total,
            result: rx,
            worker: Some(worker),
        }
    }

    /// The outcome, once there is one; `None` while the export runs.
    fn poll(&mut self) -> Option<Result<PathBuf, String>> {
        match self.result.try_recv() {
            Ok(result) => Some(result),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => {
                // The sender is dropped while the thread unwinds: join it
                // for the panic's message.
                let why = match self.worker.take().map(JoinHandle::join) {
                    Some(Err(payload)) => format!(": {}", panic_message(payload)),
                    _ => String::new(),
                };
                Some(Err(format!(
                    "the GIF export failed: the worker thread panicked{why}"
                )))
            }
        }
    }
}

struct App {
    state: AppState,
    chrome: Chrome,
    opts: Options,
    gfx: Option<Gfx>,
    fatal: Option<String>,
    last_frame: Option<Instant>,
    frames: usize,
    log: FrameLog,
    gif: Option<GifJob>,
    wake_at: Option<Instant>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(event_loop, self.opts.size) {
            Ok(g) => {
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            Err(e) => {
                self.fatal = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else {
            return;
        };
        let response = gfx.egui_state.on_window_event(&gfx.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                gfx.resize(size.width, size.height);
                gfx.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            _ => {}
        }
        if response.repaint
            && let Some(g) = &self.gfx
        {
            g.window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        match self.wake_at {
            Some(t) if t <= Instant::now() => {
                self.wake_at = None;
                if let Some(g) = &self.gfx {
                    g.window.request_redraw();
                }
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            Some(t) => event_loop.set_control_flow(ControlFlow::WaitUntil(t)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

impl Gfx {
    fn new(event_loop: &ActiveEventLoop, [w, h]: [u32; 2]) -> Result<Gfx, String> {
        let attrs = Window::default_attributes()
            .with_title("handarm: hand-arm vibration explorer")
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| format!("cannot create the window: {e}"))?,
        );
        let backends =
            wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY | wgpu::Backends::GL);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
                event_loop.owned_display_handle(),
            ))
        });
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| {
            format!("no GPU adapter can draw into the window ({e}); install a Vulkan driver, e.g. on Debian/Ubuntu Mesa's software renderer: apt-get install mesa-vulkan-drivers")
        })?;
        let gpu = Arc::new(Gpu::from_adapter(&adapter).map_err(|e| e.to_string())?);
        let caps = surface.get_capabilities(&adapter);
        let format = egui_wgpu::preferred_framebuffer_format(&caps.formats)
            .ok()
            .or_else(|| caps.formats.first().copied())
            .ok_or("the window's surface offers no colour format")?;
        let size = window.inner_size();
        let can_cache = caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        let config = wgpu::SurfaceConfiguration {
            usage: if can_cache {
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST
            } else {
                wgpu::TextureUsages::RENDER_ATTACHMENT
            },
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        surface.configure(&gpu.device, &config);
        gpu.device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
            eprintln!("handarm: GPU error: {e}")
        }));
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let mut egui_rend = egui_wgpu::Renderer::new(
            &gpu.device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: false,
                predictable_texture_filtering: false,
            },
        );
        let view = LinkView::new(&gpu, &mut egui_rend).map_err(|e| e.to_string())?;
        Ok(Gfx {
            window,
            surface,
            config,
            gpu,
            egui_ctx,
            egui_state,
            egui_rend,
            view,
            ui_cache: None,
            can_cache,
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.gpu.device, &self.config);
    }

    /// Runs the panels on this frame's input.
    fn run_ui(
        &mut self,
        state: &mut AppState,
        chrome: &mut Chrome,
    ) -> (egui::FullOutput, ui::UiActions) {
        let raw_input = self.egui_state.take_egui_input(&self.window);
        let texture = self.view.texture_id;
        let mut actions = ui::UiActions::default();
        let mut output = self.egui_ctx.run_ui(raw_input, |ui| {
            actions = ui::draw(ui, state, chrome, texture);
        });
        self.egui_state
            .handle_platform_output(&self.window, std::mem::take(&mut output.platform_output));
        (output, actions)
    }

    /// Tessellates egui's shapes, or reuses the cached UI when they are
    /// what it drew last time (see [`UiCache`]); uploads textures and
    /// buffers. The jobs are empty on a cache hit.
    fn prepare_ui(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        output: &mut egui::FullOutput,
    ) -> PreparedUi {
        let ppp = output.pixels_per_point;
        let size_px = [self.config.width, self.config.height];
        let shapes = std::mem::take(&mut output.shapes);
        let textures_changed =
            !output.textures_delta.set.is_empty() || !output.textures_delta.free.is_empty();
        let hit = self.can_cache
            && !textures_changed
            && self.ui_cache.as_ref().is_some_and(|c| {
                c.size == size_px && c.pixels_per_point == ppp && c.shapes == shapes
            });
        let (jobs, fresh_shapes) = if hit {
            (Vec::new(), None)
        } else {
            (self.egui_ctx.tessellate(shapes.clone(), ppp), Some(shapes))
        };
        let t_tess = Instant::now();
        // Drained, not just read: egui debug-asserts that every delta is
        // applied.
        for (id, deltas) in std::mem::take(&mut output.textures_delta.set) {
            for delta in deltas {
                self.egui_rend
                    .update_texture(&self.gpu.device, &self.gpu.queue, id, &delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size_px,
            pixels_per_point: ppp,
        };
        let draw_jobs: &[egui::ClippedPrimitive] = match (&self.ui_cache, hit) {
            (Some(c), true) => &c.view_jobs,
            _ => &jobs,
        };
        let extra = self.egui_rend.update_buffers(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            draw_jobs,
            &screen,
        );
        PreparedUi {
            jobs,
            fresh_shapes,
            hit,
            screen,
            extra,
            t_tess,
        }
    }

    /// The surface texture to paint, reconfiguring a lost or outdated
    /// surface (that frame is skipped).
    fn acquire(&mut self) -> Option<wgpu::SurfaceTexture> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                let size = self.window.inner_size();
                self.resize(size.width, size.height);
                None
            }
            _ => None,
        }
    }

    /// Paints egui into the surface (through the cache when it can), and
    /// into a capture texture too when `capture`; submits and presents.
    fn paint_window(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        output: &mut egui::FullOutput,
        view_rect: Option<egui::Rect>,
        capture: bool,
    ) -> Painted {
        let ui = self.prepare_ui(&mut encoder, output);
        let t_upd = Instant::now();
        let size_px = ui.screen.size_in_pixels;
        let frame = self.acquire();
        let capture = capture.then(|| Capture::new(&self.gpu, self.config.format, size_px));
        if let Some(frame) = &frame {
            self.paint_surface(&mut encoder, &frame.texture, &ui, view_rect);
        }
        if let Some(c) = &capture {
            self.paint_capture(&mut encoder, c, &ui);
        }
        self.gpu.queue.submit(
            ui.extra
                .into_iter()
                .chain(std::iter::once(encoder.finish())),
        );
        let t_submit = Instant::now();
        if let Some(frame) = frame {
            self.window.pre_present_notify();
            self.gpu.queue.present(frame);
        }
        for id in std::mem::take(&mut output.textures_delta.free) {
            self.egui_rend.free_texture(&id);
        }
        Painted {
            capture,
            size_px,
            hit: ui.hit,
            t_tess: ui.t_tess,
            t_upd,
            t_submit,
        }
    }

    /// Paints the window's surface: the cached UI with the view on top, or
    /// the whole UI (refilling the cache when the view is on top).
    fn paint_surface(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        surface: &wgpu::Texture,
        ui: &PreparedUi,
        view_rect: Option<egui::Rect>,
    ) {
        let size_px = ui.screen.size_in_pixels;
        let target = surface.create_view(&wgpu::TextureViewDescriptor::default());
        if let (Some(cache), true) = (&self.ui_cache, ui.hit) {
            copy_whole(encoder, &cache.texture, surface, size_px);
            paint(
                encoder,
                &self.egui_rend,
                &target,
                &cache.view_jobs,
                &ui.screen,
                true,
            );
            return;
        }
        let view_jobs =
            view_rect.and_then(|rect| view_on_top(&ui.jobs, self.view.texture_id, rect));
        match (&ui.fresh_shapes, view_jobs) {
            (Some(shapes), Some(view_jobs)) if self.can_cache => {
                let texture = match self.ui_cache.take() {
                    Some(c) if c.size == size_px => c.texture,
                    _ => cache_texture(&self.gpu, self.config.format, size_px),
                };
                let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
                paint(encoder, &self.egui_rend, &view, &ui.jobs, &ui.screen, false);
                copy_whole(encoder, &texture, surface, size_px);
                self.ui_cache = Some(UiCache {
                    texture,
                    shapes: shapes.clone(),
                    pixels_per_point: ui.screen.pixels_per_point,
                    size: size_px,
                    view_jobs,
                });
            }
            _ => {
                self.ui_cache = None;
                paint(
                    encoder,
                    &self.egui_rend,
                    &target,
                    &ui.jobs,
                    &ui.screen,
                    false,
                );
            }
        }
    }

    /// Paints the same picture into the screenshot texture.
    fn paint_capture(&self, encoder: &mut wgpu::CommandEncoder, c: &Capture, ui: &PreparedUi) {
        match (&self.ui_cache, ui.hit) {
            (Some(cache), true) => {
                copy_whole(
                    encoder,
                    &cache.texture,
                    &c.texture,
                    ui.screen.size_in_pixels,
                );
                paint(
                    encoder,
                    &self.egui_rend,
                    &c.view,
                    &cache.view_jobs,
                    &ui.screen,
                    true,
                );
            }
            _ => paint(
                encoder,
                &self.egui_rend,
                &c.view,
                &ui.jobs,
                &ui.screen,
                false,
            ),
        }
        c.copy(encoder);
    }
}

/// egui's output of one frame, ready to paint.
struct PreparedUi {
    /// Tessellated shapes (empty on a cache hit).
    jobs: Vec<egui::ClippedPrimitive>,
    /// The shapes `jobs` came from, to cache (none on a hit).
    fresh_shapes: Option<Vec<egui::epaint::ClippedShape>>,
    hit: bool,
    screen: egui_wgpu::ScreenDescriptor,
    extra: Vec<wgpu::CommandBuffer>,
    t_tess: Instant,
}

/// What painting a frame left: the screenshot capture and the phase times.
struct Painted {
    capture: Option<Capture>,
    size_px: [u32; 2],
    hit: bool,
    t_tess: Instant,
    t_upd: Instant,
    t_submit: Instant,
}

impl Painted {
    /// `HANDARM_PROFILE`: the frame's phases, ms since its start.
    fn print_profile(&self, t_ui: Duration, t_view: Duration, start: Instant) {
        let ms = |t: Instant| (t - start).as_secs_f64() * 1e3;
        eprintln!(
            "ui {:.1} view {:.1} tess {:.1} upd {:.1} submit {:.1} present {:.1} ms{}",
            t_ui.as_secs_f64() * 1e3,
            t_view.as_secs_f64() * 1e3,
            ms(self.t_tess),
            ms(self.t_upd),
            ms(self.t_submit),
            start.elapsed().as_secs_f64() * 1e3,
            if self.hit { " (cached UI)" } else { "" }
        );
    }
}

/// The scene the view shows now (and a Save click writes).
fn view_scene(state: &AppState, [w, h]: [u32; 2]) -> Scene {
    let (pose, overlays, caption) = state.frame_content();
    scene::build(&Frame {
        params: state.params(),
        layout: &Layout::default(),
        pose,
        scale: state.scale(),
        overlays: &overlays,
        caption: &caption,
        view: &state.anim.view,
        aspect: f64::from(w) / f64::from(h.max(1)),
    })
}

impl App {
    /// One frame: advance the clock, run the panels, carry out what they
    /// asked for, draw the view and paint the window (module doc).
    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let start = Instant::now();
        let interval = self.last_frame.map(|t| start - t);
        self.last_frame = Some(start);
        // A long pause (the loop slept) must not jump the animation.
        let dt = interval.map_or(0.0, |d| d.as_secs_f64().min(0.1));
        if let Some((key, base)) = self.opts.drag {
            let phase = std::f64::consts::TAU * self.frames as f64 / 60.0;
            self.state.set_value(key, base * (1.0 + 0.2 * phase.sin()));
        }
        let mut moving = self.state.poll_job();
        moving |= self.state.poll_fit();
        moving |= self.state.advance(dt);
        self.poll_gif();
        let Some(gfx) = self.gfx.as_mut() else {
            return;
        };

        let (mut output, actions) = gfx.run_ui(&mut self.state, &mut self.chrome);
        let t_ui = start.elapsed();
        let ppp = output.pixels_per_point;
        if let Some(rect) = actions.view_rect {
            // The view at its laid-out size in physical pixels.
            let px = [
                (rect.width() * ppp).round().max(1.0) as u32,
                (rect.height() * ppp).round().max(1.0) as u32,
            ];
            gfx.view.resize(&gfx.gpu, &mut gfx.egui_rend, px);
        }
        if let Some(format) = actions.export_still {
            export_still(
                &mut self.state,
                &self.chrome,
                &gfx.gpu,
                gfx.view.size(),
                format,
            );
        }
        if actions.export_gif && self.gif.is_none() {
            self.gif = start_gif(&mut self.state, &self.chrome, gfx.gpu.clone());
        }

        let scene = view_scene(&self.state, gfx.view.size());
        let mut encoder = gfx
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("handarm window frame"),
            });
        gfx.view.draw(&gfx.gpu, &mut encoder, &scene);
        let t_view = start.elapsed();

        let last = self.opts.screenshot.is_some()
            && self.state.job.is_none()
            && self.frames + 1 >= self.opts.frames;
        let painted = gfx.paint_window(encoder, &mut output, actions.view_rect, last);
        if std::env::var_os("HANDARM_PROFILE").is_some() {
            painted.print_profile(t_ui, t_view, start);
        }
        let work = start.elapsed();
        if self.state.job.is_none() || self.opts.screenshot.is_none() {
            self.frames += 1;
        }
        self.log.record(interval, work, self.opts.frame_times);

        if let Some(c) = painted.capture {
            self.save_screenshot(&c, painted.size_px);
            event_loop.exit();
            return;
        }
        moving |= self.state.anim.playing
            || self.state.job.is_some()
            || self.state.fit_job.is_some()
            || self.opts.drag.is_some()
            || self.gif.is_some()
            || actions.changed
            || self.opts.screenshot.is_some();
        self.schedule(&output, moving);
    }

    /// Writes the `--screenshot` capture, or records why it failed.
    fn save_screenshot(&mut self, capture: &Capture, [w, h]: [u32; 2]) {
        let Some(gfx) = &self.gfx else {
            return;
        };
        let path = self.opts.screenshot.clone().unwrap_or_default();
        match capture.save(&gfx.gpu, &path) {
            Ok(()) => eprintln!(
                "handarm: wrote {} ({w}x{h}) after {} frames",
                path.display(),
                self.frames
            ),
            Err(e) => self.fatal = Some(format!("--screenshot {}: {e}", path.display())),
        }
    }

    /// The next frame: at once while anything moves, else when egui asks.
    fn schedule(&mut self, output: &egui::FullOutput, moving: bool) {
        let Some(gfx) = &self.gfx else {
            return;
        };
        let delay = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(Duration::MAX, |v| v.repaint_delay);
        if moving || delay.is_zero() {
            gfx.window.request_redraw();
            self.wake_at = None;
        } else if delay < Duration::from_secs(3600) {
            self.wake_at = Some(Instant::now() + delay);
        } else {
            self.wake_at = None;
        }
    }

    fn poll_gif(&mut self) {
        let Some(job) = &mut self.gif else {
            return;
        };
        self.chrome.gif_progress =
            Some(job.done.load(Ordering::Relaxed) as f64 / job.total.max(1) as f64);
        let Some(result) = job.poll() else {
            return;
        };
        self.gif = None;
        self.chrome.gif_progress = None;
        match result {
            Ok(path) => self
                .state
                .message(Level::Info, format!("wrote {}", path.display())),
            Err(e) => self.state.message(Level::Error, e),
        }
    }
}

/// The tessellated view image, if nothing egui draws after it overlaps the
/// view (a popup over the view would be painted over by a cached frame).
fn view_on_top(
    jobs: &[egui::ClippedPrimitive],
    view_texture: egui::TextureId,
    view_rect: egui::Rect,
) -> Option<Vec<egui::ClippedPrimitive>> {
    let is_view = |j: &egui::ClippedPrimitive| matches!(&j.primitive, egui::epaint::Primitive::Mesh(m) if m.texture_id == view_texture);
    let last = jobs.iter().rposition(is_view)?;
    if jobs[last + 1..]
        .iter()
        .any(|j| j.clip_rect.intersects(view_rect))
    {
        return None;
    }
    Some(jobs.iter().filter(|j| is_view(j)).cloned().collect())
}

fn cache_texture(
    gpu: &Gpu,
    format: wgpu::TextureFormat,
    [width, height]: [u32; 2],
) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("handarm cached UI"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

fn copy_whole(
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

/// Draws `jobs` into `target`: cleared first, or (`over`) on top of what it
/// holds.
fn paint(
    encoder: &mut wgpu::CommandEncoder,
    rend: &egui_wgpu::Renderer,
    target: &wgpu::TextureView,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
    over: bool,
) {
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
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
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

/// The current view as a still file in `format`: the scene the view shows,
/// at the view's size (a vector file as large as that at 96 px per inch),
/// the path's extension set to the format's.
fn export_still(
    state: &mut AppState,
    chrome: &Chrome,
    gpu: &Gpu,
    size: [u32; 2],
    format: StillFormat,
) {
    let path = PathBuf::from(chrome.still_path.trim()).with_extension(format.extension());
    let scene = view_scene(state, size);
    let size_mm = size.map(|px| f64::from(px) * 25.4 / 96.0);
    let result = match format {
        StillFormat::Png => write_scene_png(gpu, &scene, size, &path).map_err(|e| e.to_string()),
        StillFormat::Svg => svg::write_svg(&path, &scene, size_mm).map_err(|e| e.to_string()),
        StillFormat::Pdf => pdf::write_pdf(&path, &scene, size_mm).map_err(|e| e.to_string()),
    };
    match result {
        Ok(()) => state.message(
            Level::Info,
            format!("wrote {} ({}x{} px)", path.display(), size[0], size[1]),
        ),
        Err(e) => state.message(Level::Error, format!("{}: {e}", path.display())),
    }
}

/// Starts a GIF of the current mode or trajectory on a thread.
fn start_gif(state: &mut AppState, chrome: &Chrome, gpu: Arc<Gpu>) -> Option<GifJob> {
    let path = PathBuf::from(chrome.gif_path.trim());
    if state.source == Source::Mode
        && let Err(e) = state.animation()
    {
        state.message(Level::Error, e);
        return None;
    }
    let frames = state.export_frames(chrome.gif_frames.max(1));
    let total = frames.len();
    let params = *state.params();
    let view = state.anim.view;
    let scale = state.scale();
    let size = chrome.export_size;
    Some(GifJob::spawn(total, move |done| {
        Exporter::new(&gpu, params, Layout::default(), view, scale, size)
            .map_err(|e| e.to_string())
            .and_then(|mut ex| {
                ex.write_gif(
                    &path,
                    frames.len(),
                    24.0,
                    |k| frames[k].clone(),
                    || {
                        done.fetch_add(1, Ordering::Relaxed);
                    },
                )
                .map_err(|e| e.to_string())
            })
            .map(|()| path.clone())
            .map_err(|e| format!("{}: {e}", path.display()))
    }))
}

/// The window painted once more into a texture that can be read back.
struct Capture {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    buffer: wgpu::Buffer,
    size: [u32; 2],
    padded_row: u32,
    bgra: bool,
}

impl Capture {
    fn new(gpu: &Gpu, format: wgpu::TextureFormat, size: [u32; 2]) -> Capture {
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("handarm screenshot"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (size[0] * 4).div_ceil(align) * align;
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("handarm screenshot readback"),
            size: padded_row as u64 * size[1] as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Capture {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            texture,
            buffer,
            size,
            padded_row,
            bgra: matches!(
                format,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
            ),
        }
    }

    fn copy(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size[1]),
                },
            },
            wgpu::Extent3d {
                width: self.size[0],
                height: self.size[1],
                depth_or_array_layers: 1,
            },
        );
    }

    fn save(&self, gpu: &Gpu, path: &std::path::Path) -> Result<(), String> {
        let slice = self.buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| e.to_string())?;
        rx.recv()
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?;
        let mut pixels = Vec::with_capacity((self.size[0] * self.size[1] * 4) as usize);
        {
            let data = slice.get_mapped_range().map_err(|e| e.to_string())?;
            let row = (self.size[0] * 4) as usize;
            for y in 0..self.size[1] as usize {
                let start = y * self.padded_row as usize;
                pixels.extend_from_slice(&data[start..start + row]);
            }
        }
        self.buffer.unmap();
        for px in pixels.chunks_exact_mut(4) {
            if self.bgra {
                px.swap(0, 2);
            }
            px[3] = 255;
        }
        write_png(path, &pixels, self.size).map_err(|e| e.to_string())
    }
}

/// Frame times: the interval between frames (what sets the frame rate) and
/// the work inside one (UI, solve, scene, render, present).
#[derive(Debug, Default)]
struct FrameLog {
    intervals_ms: Vec<f64>,
    work_ms: Vec<f64>,
}

impl FrameLog {
    fn record(&mut self, interval: Option<Duration>, work: Duration, print: bool) {
        let work_ms = work.as_secs_f64() * 1e3;
        self.work_ms.push(work_ms);
        if let Some(i) = interval {
            let i_ms = i.as_secs_f64() * 1e3;
            self.intervals_ms.push(i_ms);
            if print {
                eprintln!(
                    "frame {}: interval {i_ms:.2} ms, work {work_ms:.2} ms",
                    self.work_ms.len()
                );
            }
        }
    }

    fn summary(&self) {
        // The first frames build pipelines and fonts: leave out the first 5.
        let stats = |v: &[f64]| -> String {
            let mut s: Vec<f64> = v.iter().skip(5).copied().collect();
            if s.is_empty() {
                return "no frames".to_string();
            }
            s.sort_by(f64::total_cmp);
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            let pct = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
            format!(
                "mean {mean:.2} ms, median {:.2}, p95 {:.2}, max {:.2} ({} frames)",
                pct(0.5),
                pct(0.95),
                pct(1.0),
                s.len()
            )
        };
        let fps = {
            let s: Vec<f64> = self.intervals_ms.iter().skip(5).copied().collect();
            if s.is_empty() {
                0.0
            } else {
                1e3 * s.len() as f64 / s.iter().sum::<f64>()
            }
        };
        eprintln!(
            "handarm frame times: interval {}; {fps:.1} fps",
            stats(&self.intervals_ms)
        );
        eprintln!("handarm frame times: work {}", stats(&self.work_ms));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use handarm::physics::params::Params;

    /// A headless device; in CI a missing adapter fails the test.
    fn gpu() -> Option<Arc<Gpu>> {
        match Gpu::headless() {
            Ok(g) => Some(Arc::new(g)),
            Err(e) if std::env::var_os("CI").is_some() => panic!("GPU tests must run in CI: {e}"),
            Err(e) => {
                eprintln!("SKIPPED: no GPU adapter ({e})");
                None
            }
        }
    }

    /// Polls `job` as the frame loop does until it has an outcome.
    fn wait(job: &mut GifJob) -> Result<PathBuf, String> {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            if let Some(result) = job.poll() {
                return result;
            }
            assert!(Instant::now() < deadline, "the GIF export did not finish");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    #[test]
    fn a_gif_worker_that_panics_is_reported_and_the_job_ends() {
        let mut job = GifJob::spawn(3, |done| {
            done.fetch_add(1, Ordering::Relaxed);
            panic!("frame 2 broke");
        });
        let e = wait(&mut job).expect_err("a panic is a failure");
        assert_eq!(
            e,
            "the GIF export failed: the worker thread panicked: frame 2 broke"
        );
    }

    #[test]
    fn the_export_buttons_write_png_svg_pdf_and_a_gif() {
        let Some(gpu) = gpu() else { return };
        let dir = std::env::temp_dir().join(format!("handarm-app-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let mut state = AppState::new(Params::preset("report").expect("report"), "preset `report`");
        let chrome = Chrome {
            still_path: dir.join("view.png").display().to_string(),
            gif_path: dir.join("mode.gif").display().to_string(),
            gif_frames: 5,
            export_size: [240, 180],
            ..Chrome::default()
        };
        // What the Save PNG, SVG and PDF buttons do.
        for format in [StillFormat::Png, StillFormat::Svg, StillFormat::Pdf] {
            export_still(&mut state, &chrome, &gpu, [320, 240], format);
        }
        let png = image::open(dir.join("view.png"))
            .expect("the PNG")
            .to_rgba8();
        assert_eq!(png.dimensions(), (320, 240));
        let svg = std::fs::read_to_string(dir.join("view.svg")).expect("the SVG");
        assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{svg}");
        assert!(
            svg.contains("width=\"84.667mm\""),
            "320 px at 96 px/in: {svg}"
        );
        let pdf = std::fs::read(dir.join("view.pdf")).expect("the PDF");
        assert!(pdf.starts_with(b"%PDF"));
        // What the Save GIF button does, on its thread.
        let mut job = start_gif(&mut state, &chrome, gpu.clone()).expect("a job");
        let path = wait(&mut job).expect("written");
        let mut decoder = gif::DecodeOptions::new()
            .read_info(std::fs::File::open(&path).expect("open"))
            .expect("a GIF");
        assert_eq!((decoder.width(), decoder.height()), (240, 180));
        let mut frames = 0;
        while decoder.read_next_frame().expect("frame").is_some() {
            frames += 1;
        }
        assert_eq!(frames, 5);
        assert_eq!(job.done.load(Ordering::Relaxed), 5);
        std::fs::remove_dir_all(&dir).ok();
    }
}
