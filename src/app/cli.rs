//! The `handarm` command line (clap): what the window starts with.

use std::path::PathBuf;

use clap::{Parser, ValueEnum};

use super::state::{AppState, ExcitationKind, Extras, PlotTab};
use super::ui::{Chrome, RightTab};
use super::window::Options;
use handarm::draw::animate::ModeMotion;
use handarm::physics::params::{ParamKey, Params};

/// The desktop explorer of the hand-arm vibration model.
#[derive(Debug, Parser)]
#[command(
    name = "handarm",
    version,
    about,
    after_help = "Keys: 1-5 select a mode, space plays or pauses; the wheel zooms the view, dragging pans."
)]
pub struct Args {
    /// Start from a preset: report, undamped or iso10068-zh (default report).
    #[arg(long, value_name = "NAME", conflicts_with = "params")]
    preset: Option<String>,
    /// Start from a TOML parameter file.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Window size in physical pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x800", value_parser = parse_size)]
    size: [u32; 2],
    /// Select mode N (1-5).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=5))]
    mode: Option<u8>,
    /// The motion of the selected mode.
    #[arg(long, value_enum, default_value_t = MotionArg::Undamped)]
    motion: MotionArg,
    /// What to draw behind the arm.
    #[arg(long, value_enum, default_value_t = ExtrasArg::None)]
    extras: ExtrasArg,
    /// Start paused.
    #[arg(long)]
    pause: bool,
    /// The plot tab (kept when the --simulate run finishes; without it,
    /// Bode, and a finished run shows its trajectory).
    #[arg(long, value_enum)]
    tab: Option<TabArg>,
    /// The right panel.
    #[arg(long, value_enum, default_value_t = PanelArg::Modes)]
    panel: PanelArg,
    /// Run a simulation at start.
    #[arg(long, value_enum, value_name = "KIND")]
    simulate: Option<SimArg>,
    /// Its duration, s.
    #[arg(long, value_name = "S", value_parser = positive)]
    duration: Option<f64>,
    /// Run --frames frames, save the window as a PNG and exit.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// Frames before the screenshot.
    #[arg(long, value_name = "N", default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Log frame times to stderr (also HANDARM_FRAME_TIMES=1).
    #[arg(long)]
    frame_times: bool,
    /// Move this parameter through ±20 % of its value every frame, one
    /// cycle per 60 frames, as a slider drag does (a scripted session for
    /// frame-time measurements; the parameter file's keys).
    #[arg(long, value_name = "KEY", value_parser = param_key)]
    drag: Option<ParamKey>,
}

fn param_key(name: &str) -> Result<ParamKey, String> {
    ParamKey::from_name(name).ok_or_else(|| format!("`{name}` is not a parameter key"))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MotionArg {
    Undamped,
    Steady,
    Decaying,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExtrasArg {
    None,
    Extremes,
    Trail,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TabArg {
    Bode,
    Impedance,
    Power,
    Q,
    Energy,
    Sweep,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PanelArg {
    Modes,
    Trajectory,
    Exposure,
    Fit,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SimArg {
    Sine,
    Chirp,
    Step,
    Free,
}

fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT, e.g. 1280x800"))?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (200..=8192).contains(v))
            .ok_or_else(|| format!("`{text}`: each side must be 200 to 8192 px"))
    };
    Ok([side(w)?, side(h)?])
}

fn positive(text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .ok()
        .filter(|d| d.is_finite() && *d > 0.0)
        .ok_or_else(|| format!("`{text}` must be a number > 0"))
}

impl Args {
    /// The app's starting state; the error (an unreadable parameter file,
    /// an unknown preset) is one line for the terminal.
    pub fn into_start(self) -> Result<(AppState, Chrome, Options), String> {
        let (params, origin) = match (&self.preset, &self.params) {
            (_, Some(path)) => (
                Params::from_file(path).map_err(|e| e.to_string())?,
                path.display().to_string(),
            ),
            (Some(name), None) => (
                Params::preset(name).map_err(|e| e.to_string())?,
                format!("preset `{name}`"),
            ),
            (None, None) => (
                Params::preset("report").map_err(|e| e.to_string())?,
                "preset `report`".to_owned(),
            ),
        };
        let mut state = AppState::new(params, &origin);
        state.set_motion(match self.motion {
            MotionArg::Undamped => ModeMotion::Undamped,
            MotionArg::Steady => ModeMotion::DampedSteady,
            MotionArg::Decaying => ModeMotion::DampedDecaying,
        });
        if let Some(n) = self.mode {
            state.select_mode(n as usize - 1);
        }
        state.anim.extras = match self.extras {
            ExtrasArg::None => Extras::None,
            ExtrasArg::Extremes => Extras::Extremes,
            ExtrasArg::Trail => Extras::Trail,
        };
        state.anim.playing = !self.pause;
        state.keep_plot_tab = self.tab.is_some();
        state.plot = match self.tab.unwrap_or(TabArg::Bode) {
            TabArg::Bode => PlotTab::Bode,
            TabArg::Impedance => PlotTab::Impedance,
            TabArg::Power => PlotTab::Power,
            TabArg::Q => PlotTab::Coordinates,
            TabArg::Energy => PlotTab::Energy,
            TabArg::Sweep => PlotTab::Sweep,
        };
        let chrome = Chrome {
            right_tab: match self.panel {
                PanelArg::Modes => RightTab::Modes,
                PanelArg::Trajectory => RightTab::Trajectory,
                PanelArg::Exposure => RightTab::Exposure,
                PanelArg::Fit => RightTab::Fit,
            },
            ..Chrome::default()
        };
        if let Some(kind) = self.simulate {
            state.sim.kind = match kind {
                SimArg::Sine => ExcitationKind::Sine,
                SimArg::Chirp => ExcitationKind::Chirp,
                SimArg::Step => ExcitationKind::Step,
                SimArg::Free => ExcitationKind::Free,
            };
        }
        if let Some(d) = self.duration {
            state.sim.duration_s = d;
        }
        let opts = Options {
            size: self.size,
            screenshot: self.screenshot,
            frames: self.frames as usize,
            frame_times: self.frame_times
                || std::env::var_os("HANDARM_FRAME_TIMES").is_some_and(|v| v != "0"),
            simulate: self.simulate.is_some(),
            drag: self.drag.map(|key| (key, state.params().get(key))),
        };
        Ok((state, chrome, opts))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start(args: &[&str]) -> Result<(AppState, Chrome, Options), String> {
        let args = Args::try_parse_from(std::iter::once("handarm").chain(args.iter().copied()))
            .map_err(|e| e.to_string())?;
        args.into_start()
    }

    #[test]
    fn flags_set_the_starting_state() {
        let (state, chrome, opts) = start(&[
            "--mode", "3", "--tab", "sweep", "--panel", "exposure", "--pause", "--size", "800x600",
        ])
        .expect("valid");
        assert_eq!(state.selected, 2);
        assert_eq!(state.plot, PlotTab::Sweep);
        assert_eq!(chrome.right_tab, RightTab::Exposure);
        assert!(!state.anim.playing);
        assert_eq!(opts.size, [800, 600]);
        assert_eq!(opts.frames, 30);
    }

    #[test]
    fn bad_flags_are_errors() {
        assert!(start(&["--mode", "7"]).is_err());
        assert!(
            start(&["--size", "10x10"])
                .expect_err("too small")
                .contains("200 to 8192")
        );
        assert!(
            start(&["--preset", "strong"])
                .expect_err("no such preset")
                .contains("unknown preset")
        );
        assert!(start(&["--duration", "-1"]).is_err());
    }
}
