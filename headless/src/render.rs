//! `handarm-headless render`: modes and trajectories as GIFs and PNGs,
//! through the library's scene step and GPU renderer.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use handarm::draw::animate::{ModeAnimation, ModeMotion, Playback, UNIT_PEAK_M};
use handarm::draw::movie::Exporter;
use handarm::draw::render::Gpu;
use handarm::draw::scene::{Layout, Overlay, PALETTE, Pose, ViewOptions};
use handarm::physics::excitation::Excitation;
use handarm::physics::simulate::{SimOptions, Trajectory, simulate};
use handarm::{Model, Modes, Params};
use indicatif::{ProgressBar, ProgressStyle};

/// Options of `render`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("motion").required(true).args(["mode", "excitation"]))]
#[command(group = clap::ArgGroup::new("output").required(true).args(["out", "png_dir", "png"]))]
pub struct RenderArgs {
    /// Animate mode N (1-5, ascending in frequency).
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
        conflicts_with = "slow_motion"
    )]
    frames: usize,
    /// With --excitation: play the run this many times slower than real
    /// time (sets the frame count: duration × fps × factor).
    #[arg(long, value_name = "FACTOR", requires = "excitation")]
    slow_motion: Option<f64>,
    /// Playback frame rate of the GIF, frames per second.
    #[arg(long, value_name = "F", default_value_t = 24.0)]
    fps: f64,
    /// Image size, WIDTHxHEIGHT px.
    #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = parse_size)]
    size: [u32; 2],
    /// Largest displacement drawn, m on the drawing's scale (the upper arm
    /// is 0.33 m long); the whole mode or trajectory is scaled by one factor.
    #[arg(long, value_name = "A", default_value_t = 0.035)]
    amplitude: f64,
    /// Write a looping GIF.
    #[arg(long, value_name = "FILE.gif")]
    out: Option<PathBuf>,
    /// Write every frame as a PNG into this directory (frame_0000.png …),
    /// created whole when the export is complete; an existing directory is
    /// replaced only if it holds nothing but such frames.
    #[arg(long, value_name = "DIR")]
    png_dir: Option<PathBuf>,
    /// Write one still PNG with the extremes of the motion overlaid.
    #[arg(long, value_name = "FILE.png")]
    png: Option<PathBuf>,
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

/// What is animated: frame poses and caption lines.
enum Motion {
    Mode(ModeAnimation),
    Trajectory {
        spec: String,
        trajectory: Trajectory,
        linear: bool,
    },
}

fn fmt(x: f64, digits: usize) -> String {
    format!("{x:.digits$}")
}

pub fn run(mut args: RenderArgs, params: Params, origin: &str) -> Result<()> {
    if let (Some(slow), Some(duration)) = (args.slow_motion, args.duration) {
        if !(slow.is_finite() && slow > 0.0) {
            bail!("--slow-motion {slow}: must be a number > 0");
        }
        let frames = (duration * args.fps * slow).round();
        if !(1.0..=100_000.0).contains(&frames) {
            bail!(
                "--slow-motion {slow}: {duration} s × {} fps × {slow} = {frames} frames; it must come to 1 to 100000",
                args.fps
            );
        }
        args.frames = frames as usize;
    }
    if args.frames == 0 || args.frames > 100_000 {
        bail!("--frames {}: must be from 1 to 100000", args.frames);
    }
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 100.0) {
        bail!("--fps {}: must be a number > 0 and at most 100", args.fps);
    }
    if !(args.amplitude.is_finite() && args.amplitude > 0.0 && args.amplitude <= 0.2) {
        bail!(
            "--amplitude {}: must be a number > 0 and at most 0.2 (m, on the drawing's scale)",
            args.amplitude
        );
    }
    if args.transparent && args.out.is_some() {
        bail!("--transparent applies to PNG output (--png, --png-dir), not to GIFs");
    }
    for (flag, path, ext) in [("--out", &args.out, "gif"), ("--png", &args.png, "png")] {
        if let Some(p) = path {
            check_output_path(flag, p, ext)?;
        }
    }
    if let Some(dir) = &args.png_dir {
        handarm::draw::movie::check_frame_dir(dir).context("--png-dir")?;
    }

    let model = Model::new(params);
    let modes = Modes::of(&model.linearise())?;
    let motion = match (&args.mode, &args.excitation) {
        (Some(n), _) => {
            let kind = match (args.damped, args.decay) {
                (false, _) => ModeMotion::Undamped,
                (true, false) => ModeMotion::DampedSteady,
                (true, true) => ModeMotion::DampedDecaying,
            };
            Motion::Mode(ModeAnimation::new(&model, &modes, *n, kind)?)
        }
        (None, Some(spec)) => {
            let duration = args.duration.context("--excitation needs --duration")?;
            let excitation = Excitation::parse(spec, duration)?;
            let sample_hz = if args.frames > 1 {
                (args.frames - 1) as f64 / duration
            } else {
                1.0 / duration
            };
            let opts = SimOptions {
                duration_s: duration,
                sample_hz,
                linear: false,
                rtol: 1e-9,
            };
            let trajectory = simulate(&model, &excitation, &opts)?;
            Motion::Trajectory {
                spec: spec.clone(),
                trajectory,
                linear: false,
            }
        }
        (None, None) => bail!("give --mode N or --excitation SPEC"),
    };

    let gpu = Gpu::headless()?;
    let layout = Layout::default();
    let view = ViewOptions {
        ghost: !args.no_ghost,
        labels: !args.no_labels,
        transparent: args.transparent,
        ..ViewOptions::default()
    };

    let (scale, title) = match &motion {
        Motion::Mode(a) => {
            let kind = match a.motion {
                ModeMotion::Undamped => "undamped mode",
                ModeMotion::DampedSteady => "damped mode (steady phase loop)",
                ModeMotion::DampedDecaying => "damped mode (decaying)",
            };
            (
                args.amplitude / UNIT_PEAK_M,
                format!("{origin}: {kind} {}", a.mode),
            )
        }
        Motion::Trajectory {
            spec,
            trajectory,
            linear,
        } => {
            let peak = Playback::new(trajectory).peak_m(&model);
            let kind = if *linear { "linearised" } else { "nonlinear" };
            let scale = if peak > 0.0 {
                args.amplitude / peak
            } else {
                1.0
            };
            (scale, format!("{origin}: {kind} simulation, {spec}"))
        }
    };
    let describe = |motion: &Motion| -> String {
        match motion {
            Motion::Mode(a) => {
                let w = a.lambda.norm();
                let mut s = format!(
                    "ω = {} rad/s, f = {} Hz",
                    fmt(w, 2),
                    fmt(w / std::f64::consts::TAU, 3)
                );
                if let Some(z) = a.zeta {
                    s += &format!(", ζ = {}, ω_d = {} rad/s", fmt(z, 4), fmt(a.lambda.im, 2));
                } else if a.motion != ModeMotion::Undamped {
                    s += &format!(", overdamped, λ = {} 1/s", fmt(a.lambda.re, 2));
                }
                s
            }
            Motion::Trajectory { .. } => String::new(),
        }
    };
    let line2 = describe(&motion);
    let playback_s = args.frames as f64 / args.fps;
    let frame_caption = |k: usize, t_s: f64| -> Vec<String> {
        let mut lines = vec![title.clone()];
        match &motion {
            Motion::Mode(a) => {
                lines.push(line2.clone());
                let phase = if a.lambda.im > 0.0 {
                    format!(
                        ", phase {}°",
                        fmt((a.lambda.im * t_s).to_degrees().rem_euclid(360.0), 0)
                    )
                } else {
                    String::new()
                };
                lines.push(format!(
                    "shape scaled to {} mm peak{phase}, t = {} ms",
                    fmt(args.amplitude * 1e3, 0),
                    fmt(t_s * 1e3, 2)
                ));
            }
            Motion::Trajectory { trajectory, .. } => {
                let duration = trajectory.t.last().copied().unwrap_or(0.0);
                lines.push(format!(
                    "t = {} s of {} s, played {}× slower, displacements drawn ×{}",
                    fmt(t_s, 3),
                    fmt(duration, 3),
                    fmt(playback_s / duration.max(f64::MIN_POSITIVE), 1),
                    fmt(scale, 0)
                ));
            }
        }
        let _ = k;
        lines
    };
    let frame_pose = |k: usize| -> (Pose, f64) {
        match &motion {
            Motion::Mode(a) => {
                let t = a.loop_s() * k as f64 / args.frames as f64;
                (a.pose_at(t), t)
            }
            Motion::Trajectory { trajectory, .. } => {
                let p = Playback::new(trajectory);
                let i = k.min(p.len() - 1);
                (p.pose(i), p.time_s(i))
            }
        }
    };

    let mut exporter = Exporter::new(&gpu, params, layout, view, scale, args.size)?;

    if let Some(path) = &args.png {
        // One still: the motion at one extreme, the other extreme overlaid.
        let ([a, b], t) = match &motion {
            Motion::Mode(m) => (m.extremes(), 0.0),
            Motion::Trajectory { trajectory, .. } => {
                let p = Playback::new(trajectory);
                let [i, j] = p.extremes();
                ([p.pose(i), p.pose(j)], p.time_s(i))
            }
        };
        let overlay = [Overlay {
            pose: b,
            color: PALETTE.extreme_b,
            alpha: 0.7,
        }];
        let mut caption = frame_caption(0, t);
        if let Some(last) = caption.last_mut() {
            *last = match &motion {
                Motion::Mode(_) => format!(
                    "shape scaled to {} mm peak; both extremes of the cycle (the second in green)",
                    fmt(args.amplitude * 1e3, 0)
                ),
                Motion::Trajectory { .. } => format!(
                    "the two extremes of the run (the second in green), displacements drawn ×{}",
                    fmt(scale, 0)
                ),
            };
        }
        exporter.write_png(path, a, &overlay, &caption)?;
        return Ok(());
    }

    let bar = if !args.quiet && std::io::stderr().is_terminal() && args.frames >= 24 {
        let bar = ProgressBar::new(args.frames as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message("rendering");
        bar
    } else {
        ProgressBar::hidden()
    };
    let frame_of = |k: usize| {
        let (pose, t) = frame_pose(k);
        (pose, frame_caption(k, t))
    };
    if let Some(dir) = &args.png_dir {
        exporter.write_png_frames(dir, args.frames, frame_of, || bar.inc(1))?;
    } else if let Some(path) = &args.out {
        exporter.write_gif(path, args.frames, args.fps, frame_of, || bar.inc(1))?;
    }
    bar.finish_and_clear();
    Ok(())
}
