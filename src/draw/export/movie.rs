//! Frames to files: the loop shared by every export (the headless command,
//! the benchmark, the desktop app's export). One [`Exporter`] holds what
//! stays fixed over an export (device, target, parameters, view, display
//! scale; the pipelines are the device's shared ones); each frame is what it shows ([`Shown`]: a pose, the overlays behind it,
//! its caption), turned into pixels
//! by the scene step and the renderer, then streamed to a GIF or a PNG.
//! Animations keep two frames in flight, in two targets: the GPU draws
//! frame k + 1 while frame k is read back and written.

use std::path::Path;

use crate::draw::export::{AtomicDir, ExportError, GifWriter, check_replaceable_dir, write_png};
use crate::draw::render::target::SubmittedFrame;
use crate::draw::render::{Gpu, Offscreen, RenderError};
use crate::draw::scene::drawing::ModelDrawing;
use crate::draw::scene::layout::Pose;
use crate::draw::scene::shown::Shown;
use crate::draw::scene::{self, Overlay, ViewOptions};

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Writing failed.
    #[error(transparent)]
    Export(#[from] ExportError),
}

/// Renders any scene (a plot, say) to a PNG of `size_px`.
pub fn write_scene_png(
    gpu: &Gpu,
    scene: &scene::Scene,
    size_px: [u32; 2],
    path: &Path,
) -> Result<(), MovieError> {
    let target = Offscreen::new(gpu, size_px)?;
    let mut pixels = Vec::new();
    target.render(gpu, scene, &mut pixels)?;
    write_png(path, &pixels, size_px)?;
    Ok(())
}

/// Renders frames of one export.
pub struct Exporter<'a> {
    gpu: &'a Gpu,
    target: Offscreen,
    /// A second target for animations, made on first use: one frame is
    /// drawn into it while the other's pixels are read and written.
    second: Option<Offscreen>,
    drawing: ModelDrawing,
    view: ViewOptions,
    scale: f64,
    pixels: Vec<u8>,
}

impl std::fmt::Debug for Exporter<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Exporter")
            .field("size", &self.target.size())
            .finish()
    }
}

impl<'a> Exporter<'a> {
    /// An exporter of `size_px` images of `drawing`, with `view`,
    /// displacements multiplied by `scale`, through `gpu`'s shared
    /// renderer.
    pub fn of(
        gpu: &'a Gpu,
        drawing: ModelDrawing,
        view: ViewOptions,
        scale: f64,
        size_px: [u32; 2],
    ) -> Result<Exporter<'a>, RenderError> {
        let target = Offscreen::new(gpu, size_px)?;
        Ok(Exporter {
            gpu,
            target,
            second: None,
            drawing,
            view,
            scale,
            pixels: Vec::new(),
        })
    }

    /// Image size, px.
    pub fn size(&self) -> [u32; 2] {
        self.target.size()
    }

    /// Renders one picture; returns its RGBA8 pixels (sRGB, straight alpha).
    pub fn frame(
        &mut self,
        pose: Pose,
        overlays: &[Overlay<Pose>],
        caption: &[String],
    ) -> Result<&[u8], RenderError> {
        let scene = self.scene(&pose, overlays, caption);
        self.target.render(self.gpu, &scene, &mut self.pixels)?;
        Ok(&self.pixels)
    }

    fn scene(&self, pose: &Pose, overlays: &[Overlay<Pose>], caption: &[String]) -> scene::Scene {
        let [w, h] = self.target.size();
        let aspect = w as f64 / h as f64;
        self.drawing
            .scene(pose, overlays, caption, (&self.view, self.scale, aspect))
    }

    /// Renders `count` frames (`frame_of(k)`: what frame k shows)
    /// and hands each one's pixels to `each`, in order. Two frames are in
    /// flight: frame k + 1 is drawn on the GPU while frame k's pixels are
    /// read back and written. `each` may swap the buffer for another.
    fn frames(
        &mut self,
        count: usize,
        mut frame_of: impl FnMut(usize) -> Shown,
        mut each: impl FnMut(usize, &mut Vec<u8>) -> Result<(), MovieError>,
    ) -> Result<(), MovieError> {
        if self.second.is_none() && count > 1 {
            self.second = Some(Offscreen::new(self.gpu, self.size())?);
        }
        let targets = [&self.target, self.second.as_ref().unwrap_or(&self.target)];
        let mut pixels = std::mem::take(&mut self.pixels);
        let mut pending: Option<SubmittedFrame> = None;
        for k in 0..=count {
            let next = (k < count).then(|| {
                let shown = frame_of(k);
                let scene = self.scene(&shown.pose, &shown.overlays, &shown.caption);
                targets[k % 2].submit(self.gpu, &scene)
            });
            if let Some(frame) = pending.take() {
                targets[(k - 1) % 2].read_frame(self.gpu, frame, &mut pixels)?;
                each(k - 1, &mut pixels)?;
            }
            pending = next;
        }
        self.pixels = pixels;
        Ok(())
    }

    /// Writes one still PNG.
    pub fn write_png(
        &mut self,
        path: &Path,
        pose: Pose,
        overlays: &[Overlay<Pose>],
        caption: &[String],
    ) -> Result<(), MovieError> {
        let size = self.size();
        let pixels = self.frame(pose, overlays, caption)?;
        write_png(path, pixels, size)?;
        Ok(())
    }

    /// Writes `count` frames as a looping GIF at `fps`; `frame_of(k)` gives
    /// what frame k shows, `on_frame` is called after each frame.
    pub fn write_gif(
        &mut self,
        path: &Path,
        count: usize,
        fps: f64,
        frame_of: impl FnMut(usize) -> Shown,
        mut on_frame: impl FnMut(),
    ) -> Result<(), MovieError> {
        let mut gif = GifWriter::create(path, self.size(), fps)?;
        self.frames(count, frame_of, |_, pixels| {
            // The pixels go to the writer's thread; a free buffer comes back.
            *pixels = gif.push_vec(std::mem::take(pixels))?;
            on_frame();
            Ok(())
        })?;
        gif.finish()?;
        Ok(())
    }

    /// Writes `count` frames as `frame_0000.png`, … into the directory
    /// `dir`, atomically: into a temporary directory beside it, renamed to
    /// `dir` once every frame is written. `dir`'s parent must exist. An
    /// existing `dir` is replaced only if it holds nothing but such frames
    /// (an earlier export), else refused ([`check_frame_dir`]). A failed
    /// export leaves no new directory, and an existing `dir` as it was.
    pub fn write_png_frames(
        &mut self,
        dir: &Path,
        count: usize,
        frame_of: impl FnMut(usize) -> Shown,
        mut on_frame: impl FnMut(),
    ) -> Result<(), MovieError> {
        let out = AtomicDir::create(dir, is_frame_name)?;
        let size = self.size();
        self.frames(count, frame_of, |k, pixels| {
            write_png(&out.path().join(frame_name(k)), pixels, size)?;
            on_frame();
            Ok(())
        })?;
        out.commit()?;
        Ok(())
    }
}

/// The file name of frame `k` in a directory of PNG frames.
pub fn frame_name(k: usize) -> String {
    format!("frame_{k:04}.png")
}

/// Whether `name` is one of [`frame_name`]'s names.
fn is_frame_name(name: &str) -> bool {
    name.strip_prefix("frame_")
        .and_then(|rest| rest.strip_suffix(".png"))
        .is_some_and(|digits| digits.len() >= 4 && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// Checks, before any work, that [`Exporter::write_png_frames`] may write
/// `dir`: its parent exists, and it is absent or holds only frames.
pub fn check_frame_dir(dir: &Path) -> Result<(), ExportError> {
    check_replaceable_dir(dir, is_frame_name)
}
