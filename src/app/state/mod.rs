//! The desktop explorer's state, free of any window or GPU: the parameters
//! being edited, the solved model, mode tracking, the animation settings
//! and clock value, the trajectory runs, and the messages to show.
//!
//! Every accepted parameter change re-solves at once
//! ([`super::session::Solution::solve`]:
//! linearisation, undamped and damped modes, the harmonic sweep for the
//! plots). A rejected value stays in its text field with the error next to
//! it, and the model keeps the last valid set.
//!
//! **The model shown** is one network ([`super::session`]), whatever it
//! is: the seed arm (a seed preset or parameter file, as
//! [`Network::seed`]), a built-in model or a model file. Every panel asks
//! the state of it; loading another model replaces the whole session, so
//! nothing of the last one stays alive.
//!
//! **Mode tracking.** Modes are solved sorted by frequency, but the mode
//! numbers shown are *tracks*: after each change every track is matched to
//! one new mode by the mass-weighted MAC with the optimal assignment
//! ([`handarm::physics::modal::mass_mac_complex`],
//! [`handarm::physics::sweep::best_assignment`]), so a
//! track follows the same physical mode when two frequencies cross and the
//! selected mode does not jump. Loading a preset or a file starts the
//! tracks afresh in frequency order.
//!
//! The app owns the clock: [`AppState::advance`] is told how much wall time
//! passed; everything else takes the animation time as a value.

use std::path::{Path, PathBuf};

use super::calibration::FitInputs;
use super::session::{Session, Solution};
use handarm::draw::export::write_file;
use handarm::draw::figure::Resonance;
use handarm::draw::scene::ViewOptions;
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion};
use handarm::draw::scene::shown::Shown;
use handarm::physics::network::builtin;
use handarm::physics::network::{Key, Network};
use handarm::physics::params::Params;
use handarm::physics::response::PowerBasis;
use handarm::physics::simulate::EnergyAccount;

mod frames;
mod jobs;

pub use handarm::draw::scene::shown::Extras;

/// The animation's settings and its clock value.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// Playing or paused.
    pub playing: bool,
    /// Model time shown, s.
    pub t_s: f64,
    /// Slow motion: wall seconds per model second.
    pub slow_factor: f64,
    /// Pick the slow-motion factor so one mode cycle lasts [`AUTO_CYCLE_S`].
    pub auto_slow: bool,
    /// Largest drawn displacement of a mode, m on the drawing's scale.
    pub amplitude_m: f64,
    /// Extremes or trail.
    pub extras: Extras,
    /// Ghost, labels, zoom, pan.
    pub view: ViewOptions,
}

/// Wall time of one mode cycle with automatic slow motion, s.
pub const AUTO_CYCLE_S: f64 = 1.5;

impl Default for Animation {
    fn default() -> Animation {
        Animation {
            playing: true,
            t_s: 0.0,
            slow_factor: 50.0,
            auto_slow: true,
            amplitude_m: 0.035,
            extras: Extras::None,
            view: ViewOptions::default(),
        }
    }
}

/// What the view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The selected mode.
    Mode,
    /// The latest trajectory.
    Trajectory,
}

/// The kinds of excitation the trajectory panel offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitationKind {
    /// A sine.
    Sine,
    /// A linear chirp over the run.
    Chirp,
    /// A smoothed step.
    Step,
    /// A CSV recording.
    Csv,
    /// Free vibration from a mode.
    Free,
}

impl ExcitationKind {
    /// All kinds, in menu order.
    pub const ALL: [ExcitationKind; 5] = [
        ExcitationKind::Sine,
        ExcitationKind::Chirp,
        ExcitationKind::Step,
        ExcitationKind::Csv,
        ExcitationKind::Free,
    ];

    /// Menu label.
    pub fn label(self) -> &'static str {
        match self {
            ExcitationKind::Sine => "sine",
            ExcitationKind::Chirp => "chirp",
            ExcitationKind::Step => "step",
            ExcitationKind::Csv => "CSV file",
            ExcitationKind::Free => "free vibration from a mode",
        }
    }
}

/// The trajectory panel's inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimInputs {
    /// Kind of excitation.
    pub kind: ExcitationKind,
    /// Amplitude, mm (handle motion, or the mode's peak point displacement).
    pub amp_mm: f64,
    /// Sine frequency, Hz.
    pub hz: f64,
    /// Chirp start, Hz.
    pub from_hz: f64,
    /// Chirp end, Hz.
    pub to_hz: f64,
    /// Step rise time, ms.
    pub rise_ms: f64,
    /// CSV recording path.
    pub csv_path: String,
    /// CSV scale factor.
    pub csv_scale: f64,
    /// Mode track (1-based) to release for free vibration.
    pub free_mode: usize,
    /// Duration, s.
    pub duration_s: f64,
    /// Output samples per second.
    pub sample_hz: f64,
    /// Integrate the linearised equations instead.
    pub linear: bool,
}

impl Default for SimInputs {
    fn default() -> SimInputs {
        SimInputs {
            kind: ExcitationKind::Sine,
            amp_mm: 1.0,
            hz: 50.0,
            from_hz: 5.0,
            to_hz: 250.0,
            rise_ms: 5.0,
            csv_path: String::new(),
            csv_scale: 1.0,
            free_mode: 1,
            duration_s: 0.5,
            sample_hz: 2000.0,
            linear: false,
        }
    }
}

/// How serious a message is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Something done.
    Info,
    /// Something failed.
    Error,
}

/// A line for the message bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Severity.
    pub level: Level,
    /// The text.
    pub text: String,
}

/// The plots the bottom panel can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotTab {
    /// Bode magnitude and phase per coordinate.
    Bode,
    /// Driving-point impedance.
    Impedance,
    /// Power per damper.
    Power,
    /// q(t) of the trajectory.
    Coordinates,
    /// Energy account of the trajectory.
    Energy,
    /// Modes against one parameter.
    Sweep,
}

impl PlotTab {
    /// All tabs, in order.
    pub const ALL: [PlotTab; 6] = [
        PlotTab::Bode,
        PlotTab::Impedance,
        PlotTab::Power,
        PlotTab::Coordinates,
        PlotTab::Energy,
        PlotTab::Sweep,
    ];

    /// Tab label.
    pub fn label(self) -> &'static str {
        match self {
            PlotTab::Bode => "Bode",
            PlotTab::Impedance => "Impedance",
            PlotTab::Power => "Damper power",
            PlotTab::Coordinates => "q(t)",
            PlotTab::Energy => "Energy",
            PlotTab::Sweep => "Mode sweep",
        }
    }
}

/// The whole state of the explorer.
#[derive(Debug)]
pub struct AppState {
    /// Where the model came from (a preset name or a file).
    pub origin: String,
    /// The model shown: its solution, fields, runs, sweep and fit.
    pub session: Session,
    /// The selected mode track, 0-based.
    pub selected: usize,
    /// Undamped, damped steady or damped decaying.
    pub motion: ModeMotion,
    /// Animation settings.
    pub anim: Animation,
    /// What the view shows.
    pub source: Source,
    /// Trajectory inputs.
    pub sim: SimInputs,
    /// Path in the load/save field.
    pub file_path: String,
    /// The plot tab shown.
    pub plot: PlotTab,
    /// The next finished simulation leaves the plot tab as it is (the
    /// command line chose one); otherwise it shows the trajectory.
    pub keep_plot_tab: bool,
    /// What the damper power plot is per: a unit handle acceleration or
    /// velocity amplitude, or the displacement amplitude `power_amp_mm`.
    pub power_basis: PowerBasis,
    /// Handle displacement amplitude for the damper power plot with
    /// [`PowerBasis::Displacement`], mm.
    pub power_amp_mm: f64,
    /// Messages, newest last.
    pub messages: Vec<Message>,
    /// The exposure tab's inputs.
    pub exposure: super::analyses::ExposureInputs,
    /// The Glove tab's last evaluation, redone when the glove, the model
    /// or the Exposure tab's tone changes.
    pub glove_cache: Option<super::analyses::GloveCache>,
    /// The Fit panel's inputs and the ISO band's axis.
    pub fit: FitInputs,
    /// The Glove tab's inputs, and the bare model while a glove is worn.
    pub glove: super::analyses::GloveInputs,
}

impl AppState {
    /// The explorer on `network`, from `origin`. A model the analysis
    /// cannot solve still opens the explorer, on the reference arm, with
    /// the reason in the message bar.
    pub fn new(network: &Network, origin: &str) -> AppState {
        let (solution, origin, failure) = match Solution::solve(network, None) {
            Ok(s) => (s, origin.to_string(), None),
            Err(e) => {
                let report = Params::preset("report").expect("the report preset is valid");
                (
                    Solution::solve(&Network::seed(&report, Some("report")), None)
                        .expect("the report preset solves (tests/reference.rs)"),
                    "preset `report`".to_string(),
                    Some(format!("{origin}: {e}; showing preset `report` instead")),
                )
            }
        };
        let fit = FitInputs::new(solution.network());
        let mut state = AppState {
            origin,
            session: Session::new(solution),
            selected: 0,
            motion: ModeMotion::Undamped,
            anim: Animation::default(),
            source: Source::Mode,
            sim: SimInputs::default(),
            file_path: "handarm.toml".to_string(),
            plot: PlotTab::Bode,
            keep_plot_tab: false,
            power_basis: PowerBasis::default(),
            power_amp_mm: 1.0,
            messages: Vec::new(),
            exposure: super::analyses::ExposureInputs::default(),
            glove_cache: None,
            fit,
            glove: super::analyses::GloveInputs::default(),
        };
        if let Some(text) = failure {
            state.message(Level::Error, text);
        }
        state
    }

    /// The explorer on the seed arm of `params` (tests).
    #[cfg(test)]
    pub fn of_params(params: Params, origin: &str) -> AppState {
        AppState::new(&Network::seed(&params, None), origin)
    }

    /// Adds a message.
    pub fn message(&mut self, level: Level, text: impl Into<String>) {
        self.messages.push(Message {
            level,
            text: text.into(),
        });
        if self.messages.len() > 50 {
            self.messages.remove(0);
        }
    }

    /// The key `name` of the model shown (`PART.FIELD`, or on the seed
    /// arm its flat alias).
    pub fn key_named(&self, name: &str) -> Option<Key> {
        self.session.network().key(name)
    }

    /// The value of `key`.
    pub fn value_of(&self, key: Key) -> f64 {
        self.session.network().get(key)
    }

    /// Sets `key` to `value`: applied and re-solved if the model stays
    /// valid, else the error is kept beside the field. Returns whether it
    /// was applied.
    pub fn set_value(&mut self, key: Key, value: f64) -> bool {
        let applied = self.session.set_value(key, value);
        self.clamp_selection();
        applied
    }

    /// Applies the text of `key`'s field if valid (Enter or leaving the
    /// field). Returns whether it was applied.
    pub fn commit_text(&mut self, key: Key) -> bool {
        let applied = self.session.commit_text(key);
        self.clamp_selection();
        applied
    }

    /// Replaces the model by `network` (the seed arm, a built-in model or
    /// a model file): a new session, the tracks afresh. An analysis that
    /// fails leaves everything as it was and returns its message.
    pub fn load_model(&mut self, network: &Network, origin: &str) -> Result<(), String> {
        let solution = Solution::solve(network, None).map_err(|e| format!("{origin}: {e}"))?;
        self.leave_model();
        self.origin = origin.to_string();
        self.fit.set_model(network);
        // The band drawn and fitted is the model's own axis.
        if let Some(axis) = network.axis() {
            self.fit.axis = axis;
        }
        self.session = Session::new(solution);
        self.clamp_selection();
        Ok(())
    }

    /// Stops what belongs to the model being left: its runs and fits.
    fn leave_model(&mut self) {
        if let Some(job) = self.session.job.take() {
            job.cancel();
        }
        if let Some(job) = self.session.fit_job.take() {
            job.cancel();
        }
        self.glove.worn = None;
        self.source = Source::Mode;
        self.anim.t_s = 0.0;
    }

    /// Loads the built-in preset or model `name`.
    pub fn load_preset(&mut self, name: &str) {
        let origin = format!("preset `{name}`");
        let loaded = match builtin::load(name) {
            Ok(preset) => self.load_model(&preset.network(name), &origin),
            Err(e) => Err(e.to_string()),
        };
        match loaded {
            Ok(()) => self.message(Level::Info, format!("loaded preset `{name}`")),
            Err(e) => self.message(Level::Error, e),
        }
    }

    /// Loads the model file at `path`.
    pub fn load_model_file(&mut self, path: &Path) {
        let loaded = Network::from_file(path)
            .map_err(|e| e.to_string())
            .and_then(|n| self.load_model(&n, &path.display().to_string()));
        match loaded {
            Ok(()) => self.message(Level::Info, format!("loaded model {}", path.display())),
            Err(e) => self.message(Level::Error, e),
        }
    }

    /// The model in use.
    pub fn network(&self) -> Network {
        self.session.network().clone()
    }

    /// The model without its glove: the bare one while a glove is worn,
    /// else the model in use.
    pub fn bare_model(&self) -> Network {
        match &self.glove.worn {
            Some((bare, _)) => bare.clone(),
            None => self.network(),
        }
    }

    /// Puts the Glove tab's glove on the model (taking off one already
    /// worn): the gloved network becomes the model shown, its glove
    /// elements editable as any element. A glove the model refuses is a
    /// message and changes nothing.
    pub fn wear_glove(&mut self) {
        let (bare, origin) = match self.glove.worn.clone() {
            Some(worn) => worn,
            None => (self.network(), self.origin.clone()),
        };
        let worn = self
            .glove
            .glove()
            .and_then(|g| g.apply(&bare).map_err(|e| e.to_string()));
        let gloved = match worn {
            Ok(g) => g,
            Err(e) => return self.message(Level::Error, format!("glove: {e}")),
        };
        let with = format!("{origin} with a glove");
        match self.load_model(&gloved.network, &with) {
            Ok(()) => {
                self.glove.worn = Some((bare, origin));
                self.message(Level::Info, "the glove is on");
            }
            Err(e) => self.message(Level::Error, format!("glove: {e}")),
        }
    }

    /// Takes the glove off: the bare model again, with the values edited
    /// while the glove was on (by key name) kept.
    pub fn take_off_glove(&mut self) {
        let Some((mut bare, origin)) = self.glove.worn.take() else {
            return;
        };
        let gloved = self.session.network();
        let values: Vec<_> = (bare.keys().into_iter())
            .filter_map(|k| {
                let same = gloved.key(&bare.key_name(k))?;
                Some((k, gloved.get(same)))
            })
            .collect();
        if let Ok(edited) = bare.with_all(&values) {
            bare = edited;
        }
        match self.load_model(&bare, &origin) {
            Ok(()) => self.message(Level::Info, "the glove is off"),
            Err(e) => self.message(Level::Error, e),
        }
    }

    /// Saves the model in use to `path` as a model file, atomically (a
    /// failed write leaves no file and any old one as it was).
    pub fn save_model_file(&mut self, path: &Path) {
        let text = self.network().to_toml();
        let written = write_file(path, text.as_bytes());
        match written {
            Ok(()) => self.message(Level::Info, format!("saved model {}", path.display())),
            Err(e) => self.message(Level::Error, e.to_string()),
        }
    }

    pub fn load_file(&mut self, path: &Path) {
        let origin = path.display().to_string();
        let loaded = (Params::from_file(path).map_err(|e| e.to_string()))
            .and_then(|p| self.load_model(&Network::seed(&p, None), &origin));
        match loaded {
            Ok(()) => self.message(Level::Info, format!("loaded {}", path.display())),
            Err(e) => self.message(Level::Error, e),
        }
    }

    /// Saves the seed arm's parameters in use to `path` (whole or not at
    /// all); a model that is not the seed arm has no parameter file, and
    /// the message says to save it as a model file.
    pub fn save_file(&mut self, path: &Path) {
        let Some(params) = self.session.network().as_seed() else {
            return self.message(
                Level::Error,
                "not the seed arm: it has no parameter file; save it as a model file",
            );
        };
        match write_file(path, params.values().to_toml().as_bytes()) {
            Ok(()) => self.message(Level::Info, format!("saved {}", path.display())),
            Err(e) => self.message(Level::Error, e.to_string()),
        }
    }

    /// Number of mode tracks of the current motion in the model shown.
    pub fn track_count(&self) -> usize {
        self.session.solution.tracks.count(self.motion)
    }

    /// The 1-based index into the sorted modes of `track` (0-based).
    pub fn sorted_mode(&self, track: usize, motion: ModeMotion) -> Option<usize> {
        self.session.solution.tracks.sorted_mode(track, motion)
    }

    /// Wall time of the last solve, s.
    pub fn solve_s(&self) -> f64 {
        self.session.solution.solve_s
    }

    /// The damped modes' resonances, numbered by track: the modes that
    /// oscillate, with f_n = |λ|/2π inside `band_hz`.
    pub fn resonances(&self, band_hz: [f64; 2]) -> Vec<Resonance> {
        (self.mode_rows().into_iter().enumerate())
            .filter_map(|(n, row)| {
                let (omega_n, zeta, overdamped) = row.damped?;
                let zeta = zeta.filter(|_| !overdamped)?;
                let freq_hz = omega_n / std::f64::consts::TAU;
                (band_hz[0]..=band_hz[1])
                    .contains(&freq_hz)
                    .then_some(Resonance {
                        mode: n + 1,
                        freq_hz,
                        zeta,
                    })
            })
            .collect()
    }

    /// The modes table's rows, one per track: undamped ω and f, damped
    /// ω_n, ζ and whether it is overdamped.
    pub fn mode_rows(&self) -> Vec<ModeRow> {
        let s = &self.session.solution;
        let (u, d) = (&s.tracks.undamped, &s.tracks.damped);
        (0..u.len().max(d.len()))
            .map(|n| ModeRow {
                undamped: u.get(n).map(|&i| {
                    let m = &s.modes.undamped[i];
                    (m.omega_rad_s, m.freq_hz)
                }),
                damped: d.get(n).map(|&i| {
                    let m = &s.modes.damped[i];
                    (m.omega_n_rad_s, m.zeta, m.overdamped)
                }),
            })
            .collect()
    }

    /// The selected track's undamped shape: each coordinate's name and
    /// its entry (m or rad per √kg).
    pub fn selected_shape(&self) -> Vec<(String, f64)> {
        let s = &self.session.solution;
        let Some(&i) = s.tracks.undamped.get(self.selected) else {
            return Vec::new();
        };
        (s.lin.coordinates.iter())
            .zip(s.modes.undamped[i].shape.iter())
            .map(|(c, &v)| (c.name.clone(), v))
            .collect()
    }

    /// The latest run of the model shown, in figures.
    pub fn run_info(&self) -> Option<RunInfo> {
        let info =
            |spec: &str, t: &[f64], energy: &EnergyAccount, steps: usize, wall_s: f64| RunInfo {
                spec: spec.to_owned(),
                samples: t.len(),
                duration_s: t.last().copied().unwrap_or(0.0),
                steps,
                wall_s,
                imbalance_j: (0..t.len())
                    .map(|i| energy.imbalance(i).abs())
                    .fold(0.0, f64::max),
            };
        self.session.run.as_ref().map(|r| {
            let tr = &r.trajectory;
            info(&r.spec, &tr.t, &tr.energy, tr.stats.steps, r.wall_s)
        })
    }

    fn clamp_selection(&mut self) {
        let n = self.track_count();
        if self.selected >= n {
            self.selected = n.saturating_sub(1);
        }
    }

    /// Selects mode track `track` (0-based) if it exists, shows modes.
    pub fn select_mode(&mut self, track: usize) {
        if track < self.track_count() {
            self.selected = track;
            self.source = Source::Mode;
        }
    }

    /// Chooses the motion kind.
    pub fn set_motion(&mut self, motion: ModeMotion) {
        self.motion = motion;
        self.anim.t_s = 0.0;
        self.clamp_selection();
    }

    /// The selected mode's animation.
    pub fn animation(&self) -> Result<&ModeAnimation, String> {
        let s = &self.session.solution;
        let mode = s
            .tracks
            .sorted_mode(self.selected, self.motion)
            .ok_or_else(|| "no mode selected".to_string())?;
        s.animation(mode, self.motion)
    }

    /// The selected mode's period and loop (wall time of one animation
    /// loop in model time), s.
    fn mode_times(&self) -> Result<(f64, f64), String> {
        self.animation().map(|a| (a.period_s(), a.loop_s()))
    }

    /// Whether the selected mode can be animated (and why not).
    pub fn mode_playable(&self) -> Result<(), String> {
        self.mode_times().map(|_| ())
    }

    /// Model seconds per wall second.
    pub fn speed(&self) -> f64 {
        if self.anim.auto_slow
            && self.source == Source::Mode
            && let Ok((period, _)) = self.mode_times()
        {
            return period / AUTO_CYCLE_S;
        }
        1.0 / self.anim.slow_factor.max(1e-9)
    }

    /// The slow-motion factor in effect (wall s per model s).
    pub fn effective_slow_factor(&self) -> f64 {
        1.0 / self.speed()
    }

    /// Advances the animation by `wall_s` of wall time if playing. Returns
    /// whether anything moved.
    pub fn advance(&mut self, wall_s: f64) -> bool {
        if !(self.anim.playing && wall_s.is_finite() && wall_s > 0.0) {
            return false;
        }
        let dt = wall_s * self.speed();
        let span = match self.source {
            Source::Mode => self.mode_times().map_or(1.0, |(_, l)| l),
            Source::Trajectory => self.run_duration_s().unwrap_or(1.0),
        };
        self.anim.t_s += dt;
        if span > 0.0 && self.anim.t_s > span {
            self.anim.t_s = self.anim.t_s.rem_euclid(span);
        }
        true
    }

    /// Length of the latest run, s.
    pub fn run_duration_s(&self) -> Option<f64> {
        self.run_times().and_then(|t| t.last().copied())
    }

    /// Whether there is a run of the model shown.
    pub fn has_run(&self) -> bool {
        self.run_times().is_some()
    }

    /// The sample times of the model's latest run.
    fn run_times(&self) -> Option<&[f64]> {
        self.session.run.as_ref().map(|r| r.trajectory.t.as_slice())
    }

    /// The load/save path as a path.
    pub fn file_path(&self) -> PathBuf {
        PathBuf::from(self.file_path.trim())
    }
}

/// One row of the modes table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeRow {
    /// The undamped mode's ω (rad/s) and f (Hz).
    pub undamped: Option<(f64, f64)>,
    /// The damped mode's ω_n = |λ| (rad/s), ζ, and whether it is
    /// overdamped.
    pub damped: Option<(f64, Option<f64>, bool)>,
}

/// A finished run in figures.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Its excitation spec.
    pub spec: String,
    /// Samples.
    pub samples: usize,
    /// Its length, s.
    pub duration_s: f64,
    /// Integrator steps.
    pub steps: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// The largest energy balance error, J.
    pub imbalance_j: f64,
}

/// A GIF's drawing and frames: the network drawn, and its poses.
#[derive(Debug, Clone)]
pub struct Movie {
    /// The model drawn.
    pub network: Network,
    /// Its frames.
    pub frames: Vec<Shown>,
}
