//! The `handarm` command line (clap): what the window starts with.

use std::path::PathBuf;

use clap::{Parser, ValueEnum};

use super::state::{AppState, ExcitationKind, Extras, PlotTab};
use super::ui::{Chrome, RightTab};
use super::window::Options;
use handarm::draw::scene::animate::ModeMotion;
use handarm::physics::network::Network;
use handarm::physics::network::builtin;
use handarm::physics::network::glove::Glove;
use handarm::physics::params::Params;

/// The desktop explorer of the hand-arm vibration model.
#[derive(Debug, Parser)]
#[command(
    name = "handarm",
    version,
    about,
    after_help = "Keys: 1-5 select a mode, space plays or pauses; the wheel zooms the view, dragging pans."
)]
pub struct Args {
    /// Start from a built-in preset or model (`handarm-headless models`
    /// lists them): report, undamped, iso10068-zh, iso10068-c2-zh,
    /// report-fingers, … (default report).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["params", "model"])]
    preset: Option<String>,
    /// Start from a TOML parameter file of the seed arm.
    #[arg(long, value_name = "FILE", conflicts_with = "model")]
    params: Option<PathBuf>,
    /// Start from a model file (docs/models.md).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Wear a glove from a glove file (docs/gloves.md) from the start.
    #[arg(long, value_name = "FILE")]
    glove: Option<PathBuf>,
    /// Window size in physical pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x800", value_parser = parse_size)]
    size: [u32; 2],
    /// Select mode N (1 to the model's number of modes).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..))]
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
    /// frame-time measurements; the model's keys PART.FIELD, or the seed
    /// arm's flat names m1 …).
    #[arg(long, value_name = "KEY")]
    drag: Option<String>,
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
    Glove,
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
        let (network, origin) = match (&self.preset, &self.params, &self.model) {
            (_, Some(path), _) => {
                let params = Params::from_file(path).map_err(|e| e.to_string())?;
                (Network::seed(&params, None), path.display().to_string())
            }
            (_, _, Some(path)) => (
                Network::from_file(path).map_err(|e| e.to_string())?,
                path.display().to_string(),
            ),
            (Some(name), _, _) => {
                let preset = builtin::load(name).map_err(|e| e.to_string())?;
                (preset.network(name), format!("preset `{name}`"))
            }
            (None, None, None) => {
                let report = Params::preset("report").map_err(|e| e.to_string())?;
                (
                    Network::seed(&report, Some("report")),
                    "preset `report`".to_owned(),
                )
            }
        };
        // A model the analysis cannot solve is the one error that stops the
        // explorer from the command line (the window would show `report`).
        let mut state = AppState::new(&network, &origin);
        if state.origin != origin {
            let why = state
                .messages
                .last()
                .map_or(String::new(), |m| m.text.clone());
            return Err(why);
        }
        if let Some(path) = &self.glove {
            let glove = Glove::from_file(path).map_err(|e| e.to_string())?;
            state.glove.set(&glove);
            state.glove.file_path = path.display().to_string();
            state.wear_glove();
            if state.glove.worn.is_none() {
                let why = state
                    .messages
                    .last()
                    .map_or(String::new(), |m| m.text.clone());
                return Err(format!("--glove {}: {why}", path.display()));
            }
        }
        state.set_motion(match self.motion {
            MotionArg::Undamped => ModeMotion::Undamped,
            MotionArg::Steady => ModeMotion::DampedSteady,
            MotionArg::Decaying => ModeMotion::DampedDecaying,
        });
        if let Some(n) = self.mode {
            let count = state.track_count();
            if n as usize > count {
                return Err(format!(
                    "--mode {n}: {} has {count} modes of this motion",
                    state.origin
                ));
            }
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
                PanelArg::Glove => RightTab::Glove,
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
            drag: match &self.drag {
                Some(name) => {
                    let key = state.key_named(name).ok_or_else(|| {
                        format!("--drag: `{name}` is not a key of {}", state.origin)
                    })?;
                    Some((key, state.value_of(key)))
                }
                None => None,
            },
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
                .contains("unknown model or preset `strong`")
        );
        assert!(start(&["--duration", "-1"]).is_err());
        assert!(
            start(&["--drag", "hand.mass"])
                .expect_err("a network's key on the seed arm")
                .contains("not a key of preset `report`")
        );
    }

    #[test]
    fn a_model_starts_the_explorer_on_it() {
        let (state, _, opts) = start(&[
            "--preset",
            "iso10068-c2-zh",
            "--mode",
            "2",
            "--drag",
            "fingers.mass",
        ])
        .expect("valid");
        assert_eq!(state.session.network().name(), Some("iso10068-c2-zh"));
        assert_eq!(state.selected, 1);
        let (key, base) = opts.drag.expect("drag");
        assert_eq!(state.value_of(key), base);
        assert!(base > 0.0);
        // Model 2 has two free bodies: a third mode is refused.
        assert!(
            start(&["--preset", "iso10068-c2-zh", "--mode", "3"])
                .expect_err("two modes")
                .contains("has 2 modes")
        );
        // A model file of the seed arm opens as any model file, the seed
        // arm's values in it.
        let dir = std::env::temp_dir().join(format!("handarm-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("seed.toml");
        let text = handarm::physics::network::builtin::show("report").expect("report");
        std::fs::write(&file, text).expect("write");
        let (state, _, _) = start(&["--model", file.to_str().expect("utf-8")]).expect("valid");
        assert_eq!(
            state.session.network().as_seed(),
            Some(Params::preset("report").expect("report"))
        );
        // A glove from the start; a glove file that breaks a rule is the
        // error, naming the file.
        let glove = dir.join("glove.toml");
        std::fs::write(&glove, "k = 30000.0\nc = 20.0\n").expect("write");
        let g = glove.to_str().expect("utf-8");
        let (state, chrome, _) = start(&[
            "--preset",
            "iso10068-c2-zh",
            "--glove",
            g,
            "--panel",
            "glove",
        ])
        .expect("valid");
        assert!(state.glove.worn.is_some());
        assert_eq!(chrome.right_tab, RightTab::Glove);
        std::fs::write(&glove, "k = -3.0\nc = 20.0\n").expect("write");
        let e = start(&["--glove", g]).expect_err("a bad glove");
        assert!(e.contains("glove.toml:1: k = -3"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
