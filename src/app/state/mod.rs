//! The desktop explorer's state, free of any window or GPU: the parameters
//! being edited, the solved model, mode tracking, the animation settings
//! and clock value, the trajectory runs, and the messages to show.
//!
//! Every accepted parameter change re-solves at once ([`Solution::solve`]:
//! linearisation, undamped and damped modes, the harmonic sweep for the
//! plots). A rejected value stays in its text field with the error next to
//! it, and the model keeps the last valid set.
//!
//! **The model shown** is the seed arm (its `Params`, solved by the seed's
//! own solvers) or, when [`AppState::net`] holds one, a network
//! ([`super::net_state`]); every panel asks the state, and the state
//! routes to the model shown. A seed-arm model file is recognised and runs
//! as the seed arm.
//!
//! **Mode tracking.** Modes are solved sorted by frequency, but the mode
//! numbers shown are *tracks*: after each change every track is matched to
//! one new mode by the mass-weighted MAC with the optimal assignment
//! ([`handarm::physics::sweep::mass_mac`], [`handarm::physics::sweep::best_assignment`]), so a
//! track follows the same physical mode when two frequencies cross and the
//! selected mode does not jump. Loading a preset or a file starts the
//! tracks afresh in frequency order.
//!
//! The app owns the clock: [`AppState::advance`] is told how much wall time
//! passed; everything else takes the animation time as a value.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::calibration::{FitInputs, FitJob};

use super::net_state::{NetSession, NetSolution};
use super::shared::{ParamField, SimJob, Tracks, format_value, plot_hz};
use handarm::draw::export::write_file;
use handarm::draw::figure::Resonance;
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion, NetModeAnimation};
use handarm::draw::scene::net::NetPose;
use handarm::draw::scene::shown::{Run, Shown};
use handarm::draw::scene::{Pose, ViewOptions};
use handarm::physics::fit::FitReport;
use handarm::physics::modal::{ModalError, Modes};
use handarm::physics::model::{Model, coord};
use handarm::physics::network::builtin::{self, Preset};
use handarm::physics::network::{Key, Network};
use handarm::physics::params::{ParamKey, ParamValues, Params};
use handarm::physics::response::{Harmonic, Point, PowerBasis};
use handarm::physics::simulate::{EnergyAccount, Trajectory};
use handarm::physics::sweep::mass_mac;

mod frames;
mod jobs;

/// A parameter's slider range: (low, high, logarithmic).
pub fn param_range(key: ParamKey) -> (f64, f64, bool) {
    // The slider spans the whole documented range (ParamKey::range), on a
    // log scale but for the angle; 0 is its left end where the element may
    // be removed. A typed value is checked by the same rules.
    let r = key.range();
    let lo = if r.zero_allowed { 0.0 } else { r.min };
    (lo, r.max, key != ParamKey::ThetaEq)
}

/// Everything solved from one parameter set.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The model.
    pub model: Model,
    /// Undamped and damped modes, sorted as `modal` sorts them.
    pub modes: Modes,
    /// The mode numbers shown.
    pub tracks: Tracks,
    /// The harmonic response on the plots' frequencies ([`plot_hz`]).
    pub response: Vec<Point>,
    /// Wall time the solve took, s.
    pub solve_s: f64,
}

impl Solution {
    /// Solves `params`; with `previous`, tracks its modes by the mass MAC.
    pub fn solve(params: Params, previous: Option<&Solution>) -> Result<Solution, ModalError> {
        let start = Instant::now();
        let model = Model::new(params);
        let lin = model.linearise();
        let modes = Modes::of(&lin)?;
        let previous = previous.map(|p| (&p.tracks, &p.modes));
        let tracks = Tracks::of(&modes, previous, |a, b| mass_mac(&lin.m, a, b));
        let harmonic = Harmonic::new(&model);
        // Frequencies are positive and finite, and the pencil is singular
        // only on an undamped resonance hit exactly: skip such a point.
        let response = plot_hz()
            .iter()
            .filter_map(|&hz| harmonic.at(hz).ok())
            .collect();
        Ok(Solution {
            model,
            modes,
            tracks,
            response,
            solve_s: start.elapsed().as_secs_f64(),
        })
    }

    /// The parameters solved.
    pub fn params(&self) -> &Params {
        self.model.params()
    }
}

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

/// A finished simulation.
#[derive(Debug, Clone)]
pub struct SimRun {
    /// The excitation spec it ran.
    pub spec: String,
    /// The parameters it ran with.
    pub params: Params,
    /// The result.
    pub trajectory: Trajectory,
    /// Its poses as drawn.
    pub drawn: Run<Pose>,
    /// Wall time, s.
    pub wall_s: f64,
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
    /// Where the parameters came from (a preset name or a file).
    pub origin: String,
    fields: Vec<ParamField>,
    /// The current solution (of the last valid parameters).
    pub solution: Solution,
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
    /// The latest finished run.
    pub run: Option<SimRun>,
    /// The running job.
    pub job: Option<SimJob>,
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
    /// The sweep plot's inputs.
    pub sweep: super::analyses::SweepInputs,
    /// The last sweep, redone when its inputs or the parameters change.
    pub sweep_cache: Option<super::analyses::SweepCache>,
    /// The Glove tab's last evaluation, redone when the glove, the model
    /// or the Exposure tab's tone changes.
    pub glove_cache: Option<super::analyses::GloveCache>,
    /// The Fit panel's inputs and the ISO band's axis.
    pub fit: FitInputs,
    /// The running fit.
    pub fit_job: Option<FitJob>,
    /// The last fit, until accepted or discarded: its report and what it
    /// matched.
    pub fit_result: Option<(FitReport, String)>,
    /// Parameter sets replaced by accepted fits, newest last, with their
    /// origins.
    pub undo: Vec<(Params, String)>,
    /// The Glove tab's inputs, and the bare model while a glove is worn.
    pub glove: super::analyses::GloveInputs,
    /// The network shown, when it is not the seed arm: every panel then
    /// shows it, and the seed's fields above wait for the next seed
    /// preset.
    pub net: Option<NetSession>,
}

impl AppState {
    /// The explorer on `params`, from `origin`.
    pub fn new(params: Params, origin: &str) -> AppState {
        // A file the analysis cannot solve still opens the explorer, on the
        // reference arm, with the reason in the message bar.
        let (solution, origin, failure) = match Solution::solve(params, None) {
            Ok(s) => (s, origin.to_string(), None),
            Err(e) => {
                let report = Params::preset("report").expect("the report preset is valid");
                (
                    Solution::solve(report, None)
                        .expect("the report preset solves (tests/reference.rs)"),
                    "preset `report`".to_string(),
                    Some(format!("{origin}: {e}; showing preset `report` instead")),
                )
            }
        };
        let params = *solution.params();
        let mut state = AppState {
            origin,
            fields: fields_of(&params.values()),
            solution,
            selected: 0,
            motion: ModeMotion::Undamped,
            anim: Animation::default(),
            source: Source::Mode,
            sim: SimInputs::default(),
            run: None,
            job: None,
            file_path: "handarm.toml".to_string(),
            plot: PlotTab::Bode,
            keep_plot_tab: false,
            power_basis: PowerBasis::default(),
            power_amp_mm: 1.0,
            messages: Vec::new(),
            exposure: super::analyses::ExposureInputs::default(),
            sweep: super::analyses::SweepInputs::default(),
            sweep_cache: None,
            glove_cache: None,
            fit: FitInputs::new(&params),
            fit_job: None,
            fit_result: None,
            undo: Vec::new(),
            glove: super::analyses::GloveInputs::default(),
            net: None,
        };
        if let Some(text) = failure {
            state.message(Level::Error, text);
        }
        state
    }

    /// The parameters in use.
    pub fn params(&self) -> &Params {
        self.solution.params()
    }

    /// The text field of `key`.
    pub fn field(&self, key: ParamKey) -> &ParamField {
        &self.fields[key_index(key)]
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

    /// The key `name` of the model shown: `PART.FIELD` on a network, the
    /// flat names on the seed arm.
    pub fn key_named(&self, name: &str) -> Option<AnyKey> {
        match &self.net {
            Some(net) => net.network().key(name).map(AnyKey::Net),
            None => ParamKey::from_name(name).map(AnyKey::Seed),
        }
    }

    /// The value of `key` (0 for a key of another model).
    pub fn value_of(&self, key: AnyKey) -> f64 {
        match (key, &self.net) {
            (AnyKey::Seed(k), None) => self.params().get(k),
            (AnyKey::Net(k), Some(net)) => net.network().get(k),
            _ => 0.0,
        }
    }

    /// [`AppState::set_value`] or [`AppState::set_net_value`].
    pub fn set_any(&mut self, key: AnyKey, value: f64) -> bool {
        match key {
            AnyKey::Seed(k) => self.net.is_none() && self.set_value(k, value),
            AnyKey::Net(k) => self.set_net_value(k, value),
        }
    }

    /// Sets the network's `key` to `value` (as [`AppState::set_value`]).
    pub fn set_net_value(&mut self, key: Key, value: f64) -> bool {
        let applied = self.net.as_mut().is_some_and(|n| n.set_value(key, value));
        self.clamp_selection();
        applied
    }

    /// Applies the text of the network's `key` field if valid.
    pub fn commit_net_text(&mut self, key: Key) -> bool {
        let applied = self.net.as_mut().is_some_and(|n| n.commit_text(key));
        self.clamp_selection();
        applied
    }

    /// Sets `key` to `value`: applied and re-solved if the parameters stay
    /// valid, else the error is kept beside the field. Returns whether it
    /// was applied.
    pub fn set_value(&mut self, key: ParamKey, value: f64) -> bool {
        let mut values = self.params().values();
        values.set(key, value);
        let i = key_index(key);
        match Params::new(values) {
            Ok(params) => {
                let error = self.apply(params).err();
                let applied = error.is_none();
                self.fields[i] = ParamField {
                    text: format_value(value),
                    error,
                };
                applied
            }
            Err(e) => {
                self.fields[i] = ParamField {
                    text: format_value(value),
                    error: Some(e.to_string()),
                };
                false
            }
        }
    }

    /// The user typed `text` into `key`'s field: it is checked (the error
    /// shown while typing) but not applied until [`AppState::commit_text`].
    pub fn edit_text(&mut self, key: ParamKey, text: &str) {
        self.fields[key_index(key)] = ParamField::typed(text, |v| self.admits(key, v));
    }

    /// Applies the text of `key`'s field if it is valid (Enter or leaving
    /// the field). Returns whether it was applied.
    pub fn commit_text(&mut self, key: ParamKey) -> bool {
        let i = key_index(key);
        let mut field = self.fields[i].clone();
        let proposed = field.proposed(self.params().get(key), |v| self.admits(key, v));
        self.fields[i] = field;
        proposed.is_some_and(|v| self.set_value(key, v))
    }

    /// Whether the parameter set takes `value` for `key`, and if not, why.
    fn admits(&self, key: ParamKey, value: f64) -> Result<(), String> {
        let mut values = self.params().values();
        values.set(key, value);
        Params::new(values).map(|_| ()).map_err(|e| e.to_string())
    }

    /// Re-solves with `params`; an analysis that fails leaves the last
    /// solution in place and returns its message.
    fn apply(&mut self, params: Params) -> Result<(), String> {
        let solution = Solution::solve(params, Some(&self.solution)).map_err(|e| e.to_string())?;
        self.solution = solution;
        self.clamp_selection();
        Ok(())
    }

    /// Replaces every parameter (a preset or a file): the tracks start
    /// afresh. An analysis that fails leaves everything as it was and
    /// returns its message.
    pub fn load(&mut self, params: Params, origin: &str) -> Result<(), String> {
        let solution = Solution::solve(params, None).map_err(|e| format!("{origin}: {e}"))?;
        self.leave_model();
        self.origin = origin.to_string();
        self.fields = fields_of(&params.values());
        self.solution = solution;
        self.net = None;
        self.clamp_selection();
        Ok(())
    }

    /// Replaces the model by `network` (a built-in model or a model file):
    /// the seed arm's solvers where it is the seed arm (the same digits as
    /// its presets), the network's otherwise. An analysis that fails leaves
    /// everything as it was and returns its message.
    pub fn load_network(&mut self, network: &Network, origin: &str) -> Result<(), String> {
        if let Some(params) = network.as_seed() {
            return self.load(params, origin);
        }
        let solution = NetSolution::solve(network, None).map_err(|e| format!("{origin}: {e}"))?;
        self.leave_model();
        self.origin = origin.to_string();
        self.fit.set_network(network);
        // The band drawn and fitted is the model's own axis.
        if let Some(axis) = network.axis() {
            self.fit.axis = axis;
        }
        self.net = Some(NetSession::new(solution));
        self.clamp_selection();
        Ok(())
    }

    /// Stops what belongs to the model being left: its runs and fits.
    fn leave_model(&mut self) {
        if let Some(job) = self.job.take() {
            job.cancel();
        }
        if let Some(job) = self.fit_job.take() {
            job.cancel();
        }
        if let Some(net) = &mut self.net {
            if let Some(job) = net.job.take() {
                job.cancel();
            }
            if let Some(job) = net.fit_job.take() {
                job.cancel();
            }
        }
        self.run = None;
        self.fit_result = None;
        self.undo.clear();
        self.glove.worn = None;
        self.source = Source::Mode;
        self.anim.t_s = 0.0;
    }

    /// Loads the built-in preset or model `name`.
    pub fn load_preset(&mut self, name: &str) {
        let origin = format!("preset `{name}`");
        let loaded = match builtin::load(name) {
            Ok(Preset::Seed(p)) => self.load(p, &origin),
            Ok(Preset::Network(n)) => self.load_network(&n, &origin),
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
            .and_then(|n| self.load_network(&n, &path.display().to_string()));
        match loaded {
            Ok(()) => self.message(Level::Info, format!("loaded model {}", path.display())),
            Err(e) => self.message(Level::Error, e),
        }
    }

    /// The model in use as a network (the seed arm's as [`Network::seed`]).
    pub fn network(&self) -> Network {
        match &self.net {
            Some(net) => net.network().clone(),
            None => Network::seed(self.params(), None),
        }
    }

    /// The model without its glove: the bare one while a glove is worn,
    /// else the model in use.
    pub fn bare_network(&self) -> Network {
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
        match self.load_network(&gloved.network, &with) {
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
        if let Some(net) = &self.net {
            let gloved = net.network();
            let values: Vec<_> = (bare.keys().into_iter())
                .filter_map(|k| {
                    let same = gloved.key(&bare.key_name(k))?;
                    Some((k, gloved.get(same)))
                })
                .collect();
            if let Ok(edited) = bare.with_all(&values) {
                bare = edited;
            }
        }
        match self.load_network(&bare, &origin) {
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

    /// Loads the parameter file at `path`.
    pub fn load_file(&mut self, path: &Path) {
        match Params::from_file(path) {
            Ok(p) => match self.load(p, &path.display().to_string()) {
                Ok(()) => self.message(Level::Info, format!("loaded {}", path.display())),
                Err(e) => self.message(Level::Error, e),
            },
            Err(e) => self.message(Level::Error, e.to_string()),
        }
    }

    /// Saves the parameters in use to `path` (whole or not at all).
    pub fn save_file(&mut self, path: &Path) {
        match write_file(path, self.params().values().to_toml().as_bytes()) {
            Ok(()) => self.message(Level::Info, format!("saved {}", path.display())),
            Err(e) => self.message(Level::Error, e.to_string()),
        }
    }

    /// Number of mode tracks of the current motion in the model shown.
    pub fn track_count(&self) -> usize {
        match &self.net {
            Some(net) => net.solution.tracks.count(self.motion),
            None => self.solution.tracks.count(self.motion),
        }
    }

    /// The 1-based index into the sorted modes of `track` (0-based).
    pub fn sorted_mode(&self, track: usize, motion: ModeMotion) -> Option<usize> {
        match &self.net {
            Some(net) => net.solution.tracks.sorted_mode(track, motion),
            None => self.solution.tracks.sorted_mode(track, motion),
        }
    }

    /// Wall time of the last solve, s.
    pub fn solve_s(&self) -> f64 {
        self.net
            .as_ref()
            .map_or(self.solution.solve_s, |n| n.solution.solve_s)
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
        fn rows<R, C>(modes: &Modes<R, C>, u: &[usize], d: &[usize]) -> Vec<ModeRow> {
            (0..u.len().max(d.len()))
                .map(|n| ModeRow {
                    undamped: u.get(n).map(|&i| {
                        let m = &modes.undamped[i];
                        (m.omega_rad_s, m.freq_hz)
                    }),
                    damped: d.get(n).map(|&i| {
                        let m = &modes.damped[i];
                        (m.omega_n_rad_s, m.zeta, m.overdamped)
                    }),
                })
                .collect()
        }
        match &self.net {
            Some(net) => {
                let s = &net.solution;
                rows(&s.modes, &s.tracks.undamped, &s.tracks.damped)
            }
            None => {
                let s = &self.solution;
                rows(&s.modes, &s.tracks.undamped, &s.tracks.damped)
            }
        }
    }

    /// The selected track's undamped shape: each coordinate's name and
    /// its entry (m or rad per √kg).
    pub fn selected_shape(&self) -> Vec<(String, f64)> {
        match &self.net {
            Some(net) => {
                let s = &net.solution;
                let Some(&i) = s.tracks.undamped.get(self.selected) else {
                    return Vec::new();
                };
                (s.lin.coordinates.iter())
                    .zip(s.modes.undamped[i].shape.iter())
                    .map(|(c, &v)| (c.name.clone(), v))
                    .collect()
            }
            None => {
                let s = &self.solution;
                let Some(&i) = s.tracks.undamped.get(self.selected) else {
                    return Vec::new();
                };
                (0..5)
                    .map(|c| (coord::NAMES[c].to_owned(), s.modes.undamped[i].shape[c]))
                    .collect()
            }
        }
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
        match &self.net {
            Some(net) => net.run.as_ref().map(|r| {
                let tr = &r.trajectory;
                info(&r.spec, &tr.t, &tr.energy, tr.stats.steps, r.wall_s)
            }),
            None => self.run.as_ref().map(|r| {
                let tr = &r.trajectory;
                info(&r.spec, &tr.t, &tr.energy, tr.stats.steps, r.wall_s)
            }),
        }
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

    /// The selected mode's animation on the network shown.
    pub fn net_animation(&self, net: &NetSession) -> Result<NetModeAnimation, String> {
        let s = &net.solution;
        let mode = s
            .tracks
            .sorted_mode(self.selected, self.motion)
            .ok_or_else(|| "no mode selected".to_string())?;
        NetModeAnimation::of_network(&s.lin, &s.modes, mode, self.motion).map_err(|e| e.to_string())
    }

    /// The selected mode's period and loop (wall time of one animation
    /// loop in model time), s.
    fn mode_times(&self) -> Result<(f64, f64), String> {
        match &self.net {
            Some(net) => self.net_animation(net).map(|a| (a.period_s(), a.loop_s())),
            None => self.animation().map(|a| (a.period_s(), a.loop_s())),
        }
    }

    /// Whether the selected mode can be animated (and why not).
    pub fn mode_playable(&self) -> Result<(), String> {
        self.mode_times().map(|_| ())
    }

    /// The seed arm's selected mode's animation.
    pub fn animation(&self) -> Result<ModeAnimation, String> {
        let s = &self.solution;
        let mode = s
            .tracks
            .sorted_mode(self.selected, self.motion)
            .ok_or_else(|| "no mode selected".to_string())?;
        ModeAnimation::new(&s.model, &s.modes, mode, self.motion).map_err(|e| e.to_string())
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
        match &self.net {
            Some(net) => net.run.as_ref().map(|r| r.trajectory.t.as_slice()),
            None => self.run.as_ref().map(|r| r.trajectory.t.as_slice()),
        }
    }

    /// The load/save path as a path.
    pub fn file_path(&self) -> PathBuf {
        PathBuf::from(self.file_path.trim())
    }
}

fn key_index(key: ParamKey) -> usize {
    ParamKey::ALL.iter().position(|&k| k == key).unwrap_or(0)
}

fn fields_of(values: &ParamValues) -> Vec<ParamField> {
    ParamKey::ALL
        .iter()
        .map(|&k| ParamField {
            text: format_value(values.get(k)),
            error: None,
        })
        .collect()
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

/// A value of the model shown: a seed-arm key or a network's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyKey {
    /// The seed arm's.
    Seed(ParamKey),
    /// A network's.
    Net(Key),
}

/// A GIF's drawing and frames: the seed arm's or a network's.
#[derive(Debug, Clone)]
pub enum Movie {
    /// The seed arm with these parameters.
    Seed(Params, Vec<Shown<Pose>>),
    /// A network.
    Net(Network, Vec<Shown<NetPose>>),
}
