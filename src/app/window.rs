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
//!    scene at once, a GIF on a thread through the device's one shared
//!    renderer: [`super::export`]);
//! 4. the linkage view is rendered into its texture at the size egui laid
//!    it out at, in physical pixels (HiDPI), then egui paints the window
//!    into its [`Canvas`], where its shapes changed and where the view
//!    lies, and the canvas is copied into the surface texture, which is
//!    presented (vsync: `AutoVsync`). A surface that takes no copies is
//!    painted whole each frame instead.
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
//! and the wait for the GPU at present) and says how much was repainted;
//! `HANDARM_WHOLE_REPAINTS=1` repaints the whole canvas every frame (to
//! measure what the partial repaint saves).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use super::canvas::{Canvas, Capture, Redrawn, Repaint, Reuse, copy_whole, paint};
use super::export::{GifJob, export_still, start_gif, view_scene};
use super::frame_log::FrameLog;
use super::state::{AppState, Level};
use super::ui::{self, Chrome};
use super::view::LinkView;
use handarm::draw::number::fixed;
use handarm::draw::render::Gpu;
use handarm::physics::network::Key;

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
    pub drag: Option<(Key, f64)>,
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
    /// The window's UI picture, when the surface can be copied into.
    canvas: Option<Canvas>,
    /// Whether the surface takes copies (COPY_DST), which the canvas needs.
    can_cache: bool,
    /// `HANDARM_WHOLE_REPAINTS`: repaint the whole canvas every frame (to
    /// measure what the partial repaint saves).
    whole_repaints: bool,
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
    fn new(event_loop: &ActiveEventLoop, size: [u32; 2]) -> Result<Gfx, String> {
        let (window, surface, adapter) = open_window(event_loop, size)?;
        let gpu = Arc::new(Gpu::from_adapter(&adapter).map_err(|e| e.to_string())?);
        let (config, can_cache) = surface_config(&surface, &adapter, window.inner_size())?;
        let format = config.format;
        surface.configure(&gpu.device, &config);
        gpu.device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
            eprintln!("handarm: GPU error: {e}")
        }));
        let egui_ctx = egui::Context::default();
        egui_ctx.set_fonts(super::fonts::definitions());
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
            canvas: None,
            can_cache,
            whole_repaints: std::env::var("HANDARM_WHOLE_REPAINTS")
                .is_ok_and(|v| !v.is_empty() && v != "0"),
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

    /// Tessellates what this frame repaints (the window's [`Canvas`] where
    /// egui's shapes changed and the view, or everything where the surface
    /// cannot take copies); uploads textures and buffers.
    fn prepare_ui(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        output: &mut egui::FullOutput,
        view: Redrawn,
    ) -> PreparedUi {
        let ppp = output.pixels_per_point;
        let size_px = [self.config.width, self.config.height];
        let shapes = std::mem::take(&mut output.shapes);
        // A texture replaced whole can change the pixels of shapes that
        // did not change; one added to (new glyphs) cannot.
        let replaced = output.textures_delta.set.iter().any(|(id, d)| {
            d.iter().any(|d| d.pos.is_none()) && self.egui_rend.texture(id).is_some()
        });
        let repaint = if self.can_cache {
            let reuse = if replaced || self.whole_repaints {
                Reuse::Nothing
            } else {
                Reuse::Unchanged {
                    redrawn: Some(view),
                }
            };
            let frame = (&self.egui_ctx, shapes, ppp);
            Canvas::prepare(
                &mut self.canvas,
                &self.gpu,
                self.config.format,
                frame,
                size_px,
                reuse,
            )
        } else {
            Repaint {
                jobs: self.egui_ctx.tessellate(shapes, ppp),
                whole: true,
                pixels: u64::from(size_px[0]) * u64::from(size_px[1]),
                rects: 1,
            }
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
        let extra = self.egui_rend.update_buffers(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            &repaint.jobs,
            &screen,
        );
        PreparedUi {
            repaint,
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

    /// Paints egui: into the canvas, copied onto the surface (and into a
    /// capture texture too when `capture`), or straight into the surface
    /// where it cannot take copies; submits and presents.
    fn paint_window(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
        output: &mut egui::FullOutput,
        view: Redrawn,
        capture: bool,
    ) -> Painted {
        let ui = self.prepare_ui(&mut encoder, output, view);
        let t_upd = Instant::now();
        let size_px = ui.screen.size_in_pixels;
        let frame = self.acquire();
        let capture = capture.then(|| Capture::new(&self.gpu, self.config.format, size_px));
        let jobs = &ui.repaint.jobs;
        let over = !ui.repaint.whole;
        match &self.canvas {
            Some(canvas) if self.can_cache => {
                paint(
                    &mut encoder,
                    &self.egui_rend,
                    canvas.view(),
                    jobs,
                    &ui.screen,
                    over,
                );
                if let Some(frame) = &frame {
                    copy_whole(&mut encoder, canvas.texture(), &frame.texture, size_px);
                }
                if let Some(c) = &capture {
                    copy_whole(&mut encoder, canvas.texture(), &c.texture, size_px);
                }
            }
            _ => {
                if let Some(frame) = &frame {
                    let target = frame.texture.create_view(&wgpu::TextureViewDescriptor {
                        label: Some("handarm surface view"),
                        ..Default::default()
                    });
                    paint(
                        &mut encoder,
                        &self.egui_rend,
                        &target,
                        jobs,
                        &ui.screen,
                        false,
                    );
                }
                if let Some(c) = &capture {
                    paint(
                        &mut encoder,
                        &self.egui_rend,
                        &c.view,
                        jobs,
                        &ui.screen,
                        false,
                    );
                }
            }
        }
        if let Some(c) = &capture {
            c.copy(&mut encoder);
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
            repainted: (ui.repaint.pixels, ui.repaint.rects),
            t_tess: ui.t_tess,
            t_upd,
            t_submit,
        }
    }
}

/// The window, a wgpu surface on it, and an adapter that can present to it.
fn open_window(
    event_loop: &ActiveEventLoop,
    [w, h]: [u32; 2],
) -> Result<(Arc<Window>, wgpu::Surface<'static>, wgpu::Adapter), String> {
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
    Ok((window, surface, adapter))
}

/// The surface's configuration for `size` (egui's preferred format, vsync),
/// and whether it takes copies (which the [`Canvas`] needs).
fn surface_config(
    surface: &wgpu::Surface<'static>,
    adapter: &wgpu::Adapter,
    size: winit::dpi::PhysicalSize<u32>,
) -> Result<(wgpu::SurfaceConfiguration, bool), String> {
    let caps = surface.get_capabilities(adapter);
    let format = egui_wgpu::preferred_framebuffer_format(&caps.formats)
        .ok()
        .or_else(|| caps.formats.first().copied())
        .ok_or("the window's surface offers no colour format")?;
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
    Ok((config, can_cache))
}

/// egui's output of one frame, ready to paint.
struct PreparedUi {
    repaint: Repaint,
    screen: egui_wgpu::ScreenDescriptor,
    extra: Vec<wgpu::CommandBuffer>,
    t_tess: Instant,
}

/// What painting a frame left: the screenshot capture and the phase times.
struct Painted {
    capture: Option<Capture>,
    size_px: [u32; 2],
    /// Pixels and rectangles of the window repainted.
    repainted: (u64, usize),
    t_tess: Instant,
    t_upd: Instant,
    t_submit: Instant,
}

impl Painted {
    /// `HANDARM_PROFILE`: the frame's phases, ms since its start.
    fn print_profile(&self, t_ui: Duration, t_view: Duration, start: Instant) {
        let ms = |t: Instant| (t - start).as_secs_f64() * 1e3;
        let (pixels, rects) = self.repainted;
        let screen = f64::from(self.size_px[0]) * f64::from(self.size_px[1]);
        eprintln!(
            "ui {} view {} tess {} upd {} submit {} present {} ms; repainted {} % in {rects} rectangle(s)",
            fixed(t_ui.as_secs_f64() * 1e3, 1),
            fixed(t_view.as_secs_f64() * 1e3, 1),
            fixed(ms(self.t_tess), 1),
            fixed(ms(self.t_upd), 1),
            fixed(ms(self.t_submit), 1),
            fixed(start.elapsed().as_secs_f64() * 1e3, 1),
            fixed(100.0 * pixels as f64 / screen, 1),
        );
    }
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
            && self.state.sim_progress().is_none()
            && self.frames + 1 >= self.opts.frames;
        // The view's texture was drawn again; the scene's background is
        // opaque unless it was made transparent.
        let view = Redrawn {
            texture: gfx.view.texture_id,
            opaque: !self.state.anim.view.transparent,
        };
        let painted = gfx.paint_window(encoder, &mut output, view, last);
        if std::env::var_os("HANDARM_PROFILE").is_some() {
            painted.print_profile(t_ui, t_view, start);
        }
        let work = start.elapsed();
        if self.state.sim_progress().is_none() || self.opts.screenshot.is_none() {
            self.frames += 1;
        }
        self.log.record(
            interval,
            work,
            (painted.size_px, painted.repainted.0),
            self.opts.frame_times,
        );

        if let Some(c) = painted.capture {
            self.save_screenshot(&c, painted.size_px);
            event_loop.exit();
            return;
        }
        moving |= self.state.anim.playing
            || self.state.sim_progress().is_some()
            || self.state.fit_progress().is_some()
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
                "handarm: wrote {} ({w}x{h}) after {} frames: {}, {} tab",
                path.display(),
                self.frames,
                self.state.origin,
                self.state.plot.label()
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
        self.chrome.gif_progress = Some(job.progress());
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
