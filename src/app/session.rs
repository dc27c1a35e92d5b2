//! The explorer's session of the model shown (the seed arm, a built-in
//! model or a model file): its solution, the parameter fields of its keys,
//! its runs, its sweep and its fit. GUI-free, as [`super::state`], which
//! holds one and routes every panel to it.
//!
//! A network's keys are `PART.FIELD` ([`Network::keys`]); every edit is
//! checked by the model file's rules ([`Network::with`]) and re-solved at
//! once ([`Solution::solve`]: linearisation, modes over the forest, the
//! harmonic response on the plots' frequencies). Mode tracks follow each
//! mode by the mass-weighted MAC.

use std::sync::OnceLock;
use std::time::Instant;

use super::analyses::{SweepCache, SweepInputs};
use super::calibration::FitJob;
use super::shared::{ParamField, SimJob, Tracks, format_value, plot_hz};
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion};
use handarm::draw::scene::layout::Layout;
use handarm::draw::scene::shown::Run;
use handarm::physics::fit::FitReport;
use handarm::physics::modal::{Modes, complex_mass, mass_mac_complex, network_modes};
use handarm::physics::network::dynamics::Trajectory;
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::{Frf, Harmonic};
use handarm::physics::network::{Key, Network};

/// Everything solved from one network.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The linearised equations (the network inside).
    pub lin: Linear,
    /// Undamped and damped modes, sorted as `modal` sorts them.
    pub modes: Modes,
    /// The mode numbers shown.
    pub tracks: Tracks,
    /// The harmonic response on the plots' frequencies ([`plot_hz`]).
    pub response: Frf,
    /// Its drawing's layout (body sizes follow the masses).
    pub layout: Layout,
    /// Wall time the solve took, s.
    pub solve_s: f64,
    /// Each mode's animation for each motion ([`ModeMotion`] order), built
    /// on first use: every frame asks for the selected one several times.
    animations: Vec<[OnceLock<Result<ModeAnimation, String>>; 3]>,
}

impl Solution {
    /// Solves `network`; with `previous` (the same topology), tracks its
    /// modes by the mass MAC.
    pub fn solve(network: &Network, previous: Option<&Solution>) -> Result<Solution, String> {
        let start = Instant::now();
        let lin = Linear::new(network);
        let modes = network_modes(&lin).map_err(|e| e.to_string())?;
        let previous =
            (previous.filter(|p| p.lin.dof() == lin.dof())).map(|p| (&p.tracks, &p.modes));
        let mc = complex_mass(&lin.m);
        let tracks = Tracks::of(&modes, previous, |a, b| mass_mac_complex(&mc, a, b));
        // A point on an undamped resonance hit exactly is skipped.
        let response = Harmonic::new(&lin).sweep_regular(&plot_hz());
        let count = modes.undamped.len().max(modes.damped.len());
        Ok(Solution {
            layout: Layout::of(network),
            lin,
            modes,
            tracks,
            response,
            animations: (0..count).map(|_| Default::default()).collect(),
            solve_s: start.elapsed().as_secs_f64(),
        })
    }

    /// The animation of mode `mode` (1-based, in the modes' sorted order)
    /// for `motion`, or why there is none.
    pub fn animation(&self, mode: usize, motion: ModeMotion) -> Result<&ModeAnimation, String> {
        let build = || {
            ModeAnimation::of_mode(&self.lin, &self.modes, mode, motion).map_err(|e| e.to_string())
        };
        let index = match motion {
            ModeMotion::Undamped => 0,
            ModeMotion::DampedSteady => 1,
            ModeMotion::DampedDecaying => 2,
        };
        match self.animations.get(mode.wrapping_sub(1)) {
            Some(slots) => slots[index]
                .get_or_init(build)
                .as_ref()
                .map_err(Clone::clone),
            // No such mode: the builder says so.
            None => Err(build().err().unwrap_or_default()),
        }
    }

    /// The network solved.
    pub fn network(&self) -> &Network {
        &self.lin.network
    }
}

/// A finished run of a network.
#[derive(Debug, Clone)]
pub struct SimRun {
    /// The excitation spec it ran.
    pub spec: String,
    /// The equations it ran (the network as it was).
    pub lin: Linear,
    /// The result.
    pub trajectory: Trajectory,
    /// Its poses as drawn.
    pub drawn: Run,
    /// Wall time, s.
    pub wall_s: f64,
}

/// The explorer's state of the network shown.
#[derive(Debug)]
pub struct Session {
    /// The current solution (of the last valid values).
    pub solution: Solution,
    keys: Vec<Key>,
    fields: Vec<ParamField>,
    /// The latest finished run.
    pub run: Option<SimRun>,
    /// The running simulation.
    pub job: Option<SimJob>,
    /// The sweep plot's inputs.
    pub sweep: SweepInputs,
    /// The last sweep.
    pub sweep_cache: Option<SweepCache>,
    /// The running fit.
    pub fit_job: Option<FitJob<Network>>,
    /// The last fit, until accepted or discarded, and what it matched.
    pub fit_result: Option<(FitReport<Network>, String)>,
    /// Models replaced by accepted fits, newest last, with their origins.
    pub undo: Vec<(Network, String)>,
}

impl Session {
    /// The explorer's state on `solution`.
    pub fn new(solution: Solution) -> Session {
        let network = solution.network();
        let keys = network.keys();
        let sweep = SweepInputs::around(network, keys[0]);
        let mut session = Session {
            fields: Vec::new(),
            keys,
            solution,
            run: None,
            job: None,
            sweep,
            sweep_cache: None,
            fit_job: None,
            fit_result: None,
            undo: Vec::new(),
        };
        session.refresh_fields();
        session
    }

    /// The network in use.
    pub fn network(&self) -> &Network {
        self.solution.network()
    }

    /// Its keys, in file order.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }

    fn index(&self, key: Key) -> usize {
        self.keys.iter().position(|&k| k == key).unwrap_or(0)
    }

    /// The text field of `key`.
    pub fn field(&self, key: Key) -> &ParamField {
        &self.fields[self.index(key)]
    }

    /// Every field shows its key's value, none an error.
    pub fn refresh_fields(&mut self) {
        let network = self.solution.network();
        self.fields = (self.keys.iter())
            .map(|&k| ParamField {
                text: format_value(network.get(k)),
                error: None,
            })
            .collect();
    }

    /// Sets `key` to `value`: applied and re-solved if the model stays
    /// valid, else the error is kept beside the field. Returns whether it
    /// was applied.
    pub fn set_value(&mut self, key: Key, value: f64) -> bool {
        let i = self.index(key);
        let error = match self.network().with(key, value) {
            Ok(network) => self.apply(&network).err(),
            Err(e) => Some(e.to_string()),
        };
        let applied = error.is_none();
        self.fields[i] = ParamField {
            text: format_value(value),
            error,
        };
        applied
    }

    /// The user typed `text` into `key`'s field: checked, not applied.
    pub fn edit_text(&mut self, key: Key, text: &str) {
        let i = self.index(key);
        self.fields[i] = ParamField::typed(text, |v| self.admits(key, v));
    }

    /// Applies the text of `key`'s field if it is valid and not the value
    /// as shown. Returns whether it was applied.
    pub fn commit_text(&mut self, key: Key) -> bool {
        let i = self.index(key);
        let mut field = self.fields[i].clone();
        let proposed = field.proposed(self.network().get(key), |v| self.admits(key, v));
        self.fields[i] = field;
        proposed.is_some_and(|v| self.set_value(key, v))
    }

    /// Whether the network takes `value` for `key`, and if not, why.
    fn admits(&self, key: Key, value: f64) -> Result<(), String> {
        (self.network().with(key, value))
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    /// Re-solves with `network` (the same topology); an analysis that
    /// fails leaves the last solution in place and returns its message.
    pub fn apply(&mut self, network: &Network) -> Result<(), String> {
        self.solution = Solution::solve(network, Some(&self.solution))?;
        Ok(())
    }
}
