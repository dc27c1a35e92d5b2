//! `handarm-headless render`: modes and trajectories as GIFs and PNGs,
//! through the library's scene step and GPU renderer.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use handarm::draw::export::AtomicFile;
use handarm::draw::export::movie::{Exporter, write_scene_png};
use handarm::draw::render::Gpu;
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion};
use handarm::draw::scene::drawing::ModelDrawing;
use handarm::draw::scene::shown::{Extras, Motion, Reading, Run};
use handarm::draw::scene::{Scene, ViewOptions};
use handarm::draw::vector::{pdf, svg};
use handarm::physics::excitation::Excitation;
use handarm::physics::modal::network_modes;
use handarm::physics::network::Network;
use handarm::physics::network::dynamics::simulate;
use handarm::physics::network::linear::Linear;
use handarm::physics::simulate::SimOptions;
use indicatif::{ProgressBar, ProgressStyle};

/// Options of `render`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("motion").required(true).args(["mode", "excitation"]))]
#[command(group = clap::ArgGroup::new("output").required(true).multiple(true).args(["out", "png_dir", "png", "svg", "pdf"]))]
pub struct RenderArgs {
    /// Animate mode N (from 1, ascending in frequency).
    #[arg(long, value_name = "N")]
    mode: Option<usize>,
    /// Use the damped complex mode instead of the undamped one.
    #[arg(long, requires = "mode")]
    damped: bool,
    /// With --damped: show the true decaying motion, not the steady phase loop.
    #[arg(long, requires = "damped")]
    decay: bool,
    /// Animate a nonlinear simulation under this handle motion (see `simulate --help`).
    #[arg(long, value_name = "SPEC", requires = "duration")]
    excitation: Option<String>,
    /// Length of the simulation, s.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Number of frames.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 48,
        conflicts_with = "slow_motion",
        value_parser = crate::args::up_to_1e5
    )]
    frames: usize,
    /// With --excitation: play the run this many times slower than real
    /// time (sets the frame count: duration × fps × factor).
    #[arg(long, value_name = "FACTOR", requires = "excitation", value_parser = crate::args::positive)]
    slow_motion: Option<f64>,
    /// Playback frame rate of the GIF, frames per second.
    #[arg(long, value_name = "F", default_value_t = 24.0, value_parser = crate::args::fps)]
    fps: f64,
    /// Image size, WIDTHxHEIGHT px.
    #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = parse_size)]
    size: [u32; 2],
    /// Largest displacement drawn, m on the drawing's scale (the upper arm
    /// is 0.33 m long); the whole mode or trajectory is scaled by one factor.
    #[arg(long, value_name = "A", default_value_t = 0.035, value_parser = crate::args::drawn_amplitude)]
    amplitude: f64,
    /// Write a looping GIF.
    #[arg(long, value_name = "FILE.gif", conflicts_with = "png_dir")]
    out: Option<PathBuf>,
    /// Write every frame as a PNG into this directory (frame_0000.png …),
    /// created whole when the export is complete; an existing directory is
    /// replaced only if it holds nothing but such frames.
    #[arg(long, value_name = "DIR")]
    png_dir: Option<PathBuf>,
    /// Write one still PNG with the extremes of the motion overlaid.
    #[arg(long, value_name = "FILE.png", conflicts_with_all = ["out", "png_dir"])]
    png: Option<PathBuf>,
    /// Write the same still as SVG (true vector, text as text), as large as
    /// the PNG at 96 px per inch.
    #[arg(long, value_name = "FILE.svg", conflicts_with_all = ["out", "png_dir"])]
    svg: Option<PathBuf>,
    /// Write the same still as PDF (vector, DejaVu Sans embedded).
    #[arg(long, value_name = "FILE.pdf", conflicts_with_all = ["out", "png_dir"])]
    pdf: Option<PathBuf>,
    /// Transparent background (PNG output only).
    #[arg(long)]
    transparent: bool,
    /// No labels on bodies and elements.
    #[arg(long)]
    no_labels: bool,
    /// No ghost of the undeformed configuration.
    #[arg(long)]
    no_ghost: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Checks an output file's extension and directory before any work.
pub fn check_output_path(flag: &str, p: &std::path::Path, ext: &str) -> Result<()> {
    let ok = p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !ok {
        bail!("{flag} {}: the file name must end in .{ext}", p.display());
    }
    if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        bail!(
            "{flag} {}: the directory {} does not exist",
            p.display(),
            dir.display()
        );
    }
    Ok(())
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT, e.g. 800x600"))?;
    let side = |s: &str| -> Result<u32, String> {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
            .ok_or_else(|| {
                format!("`{s}` in `{text}`: each side must be a whole number from 16 to 8192 px")
            })
    };
    Ok([side(w)?, side(h)?])
}

/// The frame count: `--frames`, or what `--slow-motion` makes of the
/// run (each option's own range checked by its parser).
fn checked_frames(args: &RenderArgs) -> Result<usize> {
    let mut frames = args.frames;
    if let (Some(slow), Some(duration)) = (args.slow_motion, args.duration) {
        let n = (duration * args.fps * slow).round();
        if !(1.0..=100_000.0).contains(&n) {
            bail!(
                "--slow-motion {slow}: {duration} s × {} fps × {slow} = {n} frames; it must come to 1 to 100000",
                args.fps
            );
        }
        frames = n as usize;
    }
    Ok(frames)
}

/// Checks every output path before any work.
fn check_outputs(args: &RenderArgs) -> Result<()> {
    if args.transparent && args.out.is_some() {
        bail!("--transparent applies to PNG output (--png, --png-dir), not to GIFs");
    }
    for (flag, path, ext) in [
        ("--out", &args.out, "gif"),
        ("--png", &args.png, "png"),
        ("--svg", &args.svg, "svg"),
        ("--pdf", &args.pdf, "pdf"),
    ] {
        if let Some(p) = path {
            check_output_path(flag, p, ext)?;
        }
    }
    if let Some(dir) = &args.png_dir {
        handarm::draw::export::movie::check_frame_dir(dir).context("--png-dir")?;
    }
    Ok(())
}

/// The mode motion `--mode N [--damped [--decay]]` asks for.
fn mode_motion(args: &RenderArgs) -> ModeMotion {
    match (args.damped, args.decay) {
        (false, _) => ModeMotion::Undamped,
        (true, false) => ModeMotion::DampedSteady,
        (true, true) => ModeMotion::DampedDecaying,
    }
}

/// The run's options and handle motion for `--excitation` over `frames`.
fn run_spec(args: &RenderArgs, spec: &str, frames: usize) -> Result<(Excitation, SimOptions)> {
    let duration = args.duration.context("--excitation needs --duration")?;
    let excitation = Excitation::parse(spec, duration)?;
    let sample_hz = if frames > 1 {
        (frames - 1) as f64 / duration
    } else {
        1.0 / duration
    };
    let opts = SimOptions {
        duration_s: duration,
        sample_hz,
        linear: false,
        rtol: 1e-9,
    };
    Ok((excitation, opts))
}

/// The motion `args` asks of the model: a mode, or a run as poses.
fn motion(
    args: &RenderArgs,
    lin: &Linear,
    modes: &handarm::physics::modal::Modes,
    frames: usize,
) -> Result<Motion> {
    Ok(match (&args.mode, &args.excitation) {
        (Some(n), _) => Motion::Mode(ModeAnimation::of_mode(lin, modes, *n, mode_motion(args))?),
        (None, Some(spec)) => {
            let (excitation, opts) = run_spec(args, spec, frames)?;
            let trajectory = simulate(lin, &excitation, &opts)?;
            Motion::Run(drawn(
                spec,
                Run::of_trajectory(what(spec), lin, &trajectory),
            )?)
        }
        (None, None) => bail!("give --mode N or --excitation SPEC"),
    })
}

/// What a run of `spec` is, in words.
fn what(spec: &str) -> String {
    format!("nonlinear simulation, {spec}")
}

/// The run of `spec` as drawn, or why there is none.
fn drawn(spec: &str, run: Option<Run>) -> Result<Run> {
    run.with_context(|| format!("the run of {spec} gave no samples"))
}

/// How the captions of `motion` read: over `playback_s` of wall time.
pub(crate) fn reading<'a>(
    motion: &Motion,
    origin: &'a str,
    amplitude_m: f64,
    playback_s: f64,
) -> Reading<'a> {
    Reading {
        origin,
        amplitude_m,
        slower: playback_s / motion.loop_s().max(f64::MIN_POSITIVE),
        scale: motion.scale(amplitude_m),
    }
}

/// Everything one render draws from.
struct Job<'a> {
    args: &'a RenderArgs,
    drawing: ModelDrawing,
    motion: &'a Motion,
    reading: Reading<'a>,
    view: ViewOptions,
    scale: f64,
    frames: usize,
}

/// Runs `render` on the model `network`, drawn on the layout of its
/// topology (the seed arm's as its linkage).
pub fn run(args: RenderArgs, network: &Network, origin: &str) -> Result<()> {
    let frames = checked_frames(&args)?;
    check_outputs(&args)?;
    let lin = Linear::new(network);
    let modes = network_modes(&lin)?;
    let motion = motion(&args, &lin, &modes, frames)?;
    draw(
        &args,
        ModelDrawing::new(network.clone()),
        &motion,
        origin,
        frames,
    )
}

/// Draws `motion` of `drawing` as `args` asks.
fn draw(
    args: &RenderArgs,
    drawing: ModelDrawing,
    motion: &Motion,
    origin: &str,
    frames: usize,
) -> Result<()> {
    let scale = motion.scale(args.amplitude);
    let reading = reading(motion, origin, args.amplitude, frames as f64 / args.fps);
    let job = Job {
        args,
        drawing,
        motion,
        reading,
        view: ViewOptions {
            ghost: !args.no_ghost,
            labels: !args.no_labels,
            transparent: args.transparent,
            ..ViewOptions::default()
        },
        scale,
        frames,
    };
    if args.png.is_some() || args.svg.is_some() || args.pdf.is_some() {
        job.write_still()
    } else {
        job.write_animation()
    }
}

impl Job<'_> {
    /// The still: the motion at one extreme, the other extreme overlaid.
    fn still_scene(&self) -> Scene {
        let still = self.motion.still(&self.reading);
        let [w, h] = self.args.size;
        let aspect = f64::from(w) / f64::from(h);
        self.drawing.scene(
            &still.pose,
            &still.overlays,
            &still.caption,
            (&self.view, self.scale, aspect),
        )
    }

    /// Writes the still in each format asked for. What can fail without
    /// touching a file (the PDF's conversion, the GPU) comes first, so a
    /// failure leaves no file written.
    fn write_still(&self) -> Result<()> {
        let scene = self.still_scene();
        // The vector files are as large as the PNG at 96 px per inch.
        let size_mm = self.args.size.map(|px| f64::from(px) * 25.4 / 96.0);
        let pdf_bytes = match &self.args.pdf {
            Some(_) => Some(pdf::to_pdf(&scene, size_mm)?),
            None => None,
        };
        if let Some(path) = &self.args.png {
            let gpu = Gpu::headless()?;
            write_scene_png(&gpu, &scene, self.args.size, path)?;
        }
        if let Some(path) = &self.args.svg {
            svg::write_svg(path, &scene, size_mm)?;
        }
        if let (Some(path), Some(bytes)) = (&self.args.pdf, pdf_bytes) {
            write_bytes(path, &bytes)?;
        }
        Ok(())
    }

    fn write_animation(self) -> Result<()> {
        let args = self.args;
        let gpu = Gpu::headless()?;
        let mut exporter = Exporter::of(&gpu, self.drawing, self.view, self.scale, args.size)?;
        let bar = progress_bar(args.quiet || self.frames < 24, self.frames, "frames");
        bar.set_message("rendering");
        let (motion, reading, frames) = (self.motion, &self.reading, self.frames);
        let frame_of = |k: usize| {
            let t = motion.frame_time(k, frames);
            motion.shown(t, Extras::None, reading)
        };
        if let Some(dir) = &args.png_dir {
            exporter.write_png_frames(dir, frames, frame_of, || bar.inc(1))?;
        } else if let Some(path) = &args.out {
            exporter.write_gif(path, frames, args.fps, frame_of, || bar.inc(1))?;
        }
        bar.finish_and_clear();
        Ok(())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write as _;
    let (file, mut f) = AtomicFile::create(path)?;
    f.write_all(bytes)
        .with_context(|| format!("cannot write {}", path.display()))?;
    drop(f);
    file.commit()?;
    Ok(())
}

/// A progress bar on a terminal, else a hidden one.
pub fn progress_bar(hidden: bool, len: usize, unit: &str) -> ProgressBar {
    if hidden || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}})"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}
