//! The explorer's Save buttons: the view as a PNG, SVG or PDF at once, and
//! a GIF of the mode or run shown on its own [`Worker`] thread, each frame
//! what the window shows at that time.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::state::{AppState, Level, Source};
use super::ui::{Chrome, StillFormat};
use super::worker::Worker;
use handarm::draw::export::movie::{Exporter, write_scene_png};
use handarm::draw::render::Gpu;
use handarm::draw::scene::drawing::ModelDrawing;
use handarm::draw::scene::shown::Shown;
use handarm::draw::scene::{Scene, ViewOptions};
use handarm::draw::vector::{pdf, svg};

/// A GIF export on its own [`Worker`] thread, counting frames.
pub(super) struct GifJob {
    done: Arc<AtomicUsize>,
    total: usize,
    worker: Worker<Result<PathBuf, String>>,
}

impl GifJob {
    /// Runs `work` on a thread; it counts frames in the counter it is given.
    fn spawn(
        total: usize,
        work: impl FnOnce(&AtomicUsize) -> Result<PathBuf, String> + Send + 'static,
    ) -> GifJob {
        let done = Arc::new(AtomicUsize::new(0));
        let counter = done.clone();
        GifJob {
            done,
            total,
            worker: Worker::spawn(move || work(&counter)),
        }
    }

    /// The share of the frames written, 0..1.
    pub(super) fn progress(&self) -> f64 {
        self.done.load(Ordering::Relaxed) as f64 / self.total.max(1) as f64
    }

    /// The outcome, once there is one; `None` while the export runs.
    pub(super) fn poll(&mut self) -> Option<Result<PathBuf, String>> {
        let outcome = self.worker.poll()?;
        Some(outcome.unwrap_or_else(|why| Err(format!("the GIF export failed: {why}"))))
    }
}

/// The scene the view shows now (and a Save click writes).
pub(super) fn view_scene(state: &AppState, [w, h]: [u32; 2]) -> Scene {
    state.view_scene(f64::from(w) / f64::from(h.max(1)))
}

/// The current view as a still file in `format`: the scene the view shows,
/// at the view's size (a vector file as large as that at 96 px per inch),
/// the path's extension set to the format's.
pub(super) fn export_still(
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
pub(super) fn start_gif(state: &mut AppState, chrome: &Chrome, gpu: Arc<Gpu>) -> Option<GifJob> {
    let path = PathBuf::from(chrome.gif_path.trim());
    if state.source == Source::Mode
        && let Err(e) = state.mode_playable()
    {
        state.message(Level::Error, e);
        return None;
    }
    let movie = state.export_movie(chrome.gif_frames.max(1));
    let view = state.anim.view;
    let scale = state.scale();
    let size = chrome.export_size;
    let total = movie.frames.len();
    Some(GifJob::spawn(total, move |done| {
        let tick = || {
            done.fetch_add(1, Ordering::Relaxed);
        };
        let drawing = ModelDrawing::new(movie.network);
        let written = write_gif(
            &gpu,
            drawing,
            (view, scale, size),
            &path,
            &movie.frames,
            tick,
        );
        written
            .map(|()| path.clone())
            .map_err(|e| format!("{}: {e}", path.display()))
    }))
}

/// Writes `frames` of `drawing` as a GIF at 24 frames per second.
fn write_gif(
    gpu: &Gpu,
    drawing: ModelDrawing,
    (view, scale, size): (ViewOptions, f64, [u32; 2]),
    path: &std::path::Path,
    frames: &[Shown],
    tick: impl FnMut(),
) -> Result<(), String> {
    let mut ex = Exporter::of(gpu, drawing, view, scale, size).map_err(|e| e.to_string())?;
    ex.write_gif(path, frames.len(), 24.0, |k| frames[k].clone(), tick)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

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
        let mut state =
            AppState::of_params(Params::preset("report").expect("report"), "preset `report`");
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
