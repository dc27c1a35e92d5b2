//! What the explorer's state ([`super::state`], [`super::session`])
//! is made of: a value's text field and its digits, the plots'
//! frequencies, the mode numbers shown ([`Tracks`]) and a simulation on
//! its own thread.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use super::worker::Worker;
use handarm::draw::number::trimmed;
use handarm::draw::scene::animate::ModeMotion;
use handarm::physics::modal::Modes;
use handarm::physics::network::dynamics::Trajectory;
use handarm::physics::network::linear::Linear;
use handarm::physics::response::log_spaced;
use handarm::physics::simulate::SimError;
use handarm::physics::sweep::retrack;
use nalgebra::DVector;
use num_complex::Complex64;

/// Frequency range of the plots, Hz.
pub const PLOT_FROM_HZ: f64 = 1.0;
/// Upper end of the plots, Hz.
pub const PLOT_TO_HZ: f64 = 1000.0;
/// Points of the harmonic sweep behind the plots.
pub const PLOT_POINTS: usize = 400;

/// The text a value's field shows: six significant digits, trailing zeros
/// dropped (`1000`, `0.062331`, `1.5e-8`); the value itself keeps every
/// digit.
pub fn format_value(v: f64) -> String {
    trimmed(v, 6)
}

/// One parameter's text field: what the user typed, and why it was
/// rejected (if it was).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamField {
    /// The text in the field.
    pub text: String,
    /// The error of the text, when it is not applied.
    pub error: Option<String>,
}

impl ParamField {
    /// The field as the user typed `text`: checked by `admit` (its error
    /// shown while typing), not applied.
    pub fn typed(text: &str, admit: impl FnOnce(f64) -> Result<(), String>) -> Self {
        ParamField {
            text: text.to_owned(),
            error: checked(text, admit).err(),
        }
    }

    /// The value the field's text asks for on Enter or leaving it: `None`
    /// where the text is the value `now` as shown (so an untouched field
    /// keeps the value's full precision), reads as `now` itself, or is
    /// refused (the error kept in the field).
    pub fn proposed(
        &mut self,
        now: f64,
        admit: impl FnOnce(f64) -> Result<(), String>,
    ) -> Option<f64> {
        if self.text == format_value(now) {
            self.error = None;
            return None;
        }
        match checked(&self.text, admit) {
            Ok(v) if v == now => {
                self.error = None;
                None
            }
            Ok(v) => Some(v),
            Err(e) => {
                self.error = Some(e);
                None
            }
        }
    }
}

/// `text` as a number that `admit` takes.
fn checked(text: &str, admit: impl FnOnce(f64) -> Result<(), String>) -> Result<f64, String> {
    let text = text.trim();
    let value: f64 = (text.parse()).map_err(|_| format!("`{text}` is not a number"))?;
    admit(value)?;
    Ok(value)
}

/// The plot frequencies, Hz.
pub fn plot_hz() -> Vec<f64> {
    // The constants are a valid range, so this cannot fail; an empty grid
    // would only leave the plots blank.
    log_spaced(PLOT_FROM_HZ, PLOT_TO_HZ, PLOT_POINTS).unwrap_or_default()
}

/// The mode numbers shown: `undamped[n]` is the index in the modes'
/// undamped list (sorted as `modal` sorts them) of the mode shown as
/// number n + 1, `damped[n]` the same for the damped list. After each
/// re-solve every track follows its mode by the mass MAC
/// ([`retrack`]), so a number stays on one physical mode when two
/// frequencies cross.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tracks {
    /// Into the undamped modes.
    pub undamped: Vec<usize>,
    /// Into the damped modes.
    pub damped: Vec<usize>,
}

impl Tracks {
    /// The tracks of `modes` solved afresh (`previous` `None`: in sorted
    /// order), else each of `previous`'s tracks (over `previous_modes`)
    /// followed to `modes` by `mac`.
    pub fn of(
        modes: &Modes,
        previous: Option<(&Tracks, &Modes)>,
        mac: impl Fn(&DVector<Complex64>, &DVector<Complex64>) -> f64,
    ) -> Tracks {
        match previous {
            Some((tracks, prev)) => {
                let order = (&tracks.undamped[..], &tracks.damped[..]);
                let (undamped, damped) = retrack(prev, order, modes, mac);
                Tracks { undamped, damped }
            }
            None => Tracks {
                undamped: (0..modes.undamped.len()).collect(),
                damped: (0..modes.damped.len()).collect(),
            },
        }
    }

    /// Number of tracks of `motion`.
    pub fn count(&self, motion: ModeMotion) -> usize {
        self.order(motion).len()
    }

    /// The 1-based index into the sorted modes of track `track` (0-based).
    pub fn sorted_mode(&self, track: usize, motion: ModeMotion) -> Option<usize> {
        self.order(motion).get(track).map(|i| i + 1)
    }

    /// The tracks of `motion`'s list.
    pub fn order(&self, motion: ModeMotion) -> &[usize] {
        match motion {
            ModeMotion::Undamped => &self.undamped,
            _ => &self.damped,
        }
    }
}

/// A simulation running on its own [`Worker`] thread, with progress and
/// cancel.
/// `P` is what the run was made with (the model's linearisation), `T`
/// what it gives.
#[derive(Debug)]
pub struct SimJob<P = Linear, T = Trajectory> {
    /// The spec.
    pub spec: String,
    /// What the run was made with.
    pub params: P,
    /// Linearised equations?
    pub linear: bool,
    progress: Arc<AtomicU64>,
    cancel: Arc<AtomicBool>,
    /// The run.
    pub worker: Worker<Result<T, SimError>>,
    /// When it started.
    pub started: Instant,
}

impl<P, T: Send + 'static> SimJob<P, T> {
    /// Runs `work` on a thread as the run of `spec` with `params`: `work`
    /// is given a progress callback (the fraction done, 0..1) that returns
    /// false once the job is cancelled.
    pub fn spawn(
        spec: String,
        params: P,
        linear: bool,
        work: impl FnOnce(&mut dyn FnMut(f64) -> bool) -> Result<T, SimError> + Send + 'static,
    ) -> SimJob<P, T> {
        let progress = Arc::new(AtomicU64::new(0f64.to_bits()));
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c) = (progress.clone(), cancel.clone());
        let worker = Worker::spawn(move || {
            work(&mut |f| {
                p.store(f.to_bits(), Ordering::Relaxed);
                !c.load(Ordering::Relaxed)
            })
        });
        SimJob {
            spec,
            params,
            linear,
            progress,
            cancel,
            worker,
            started: Instant::now(),
        }
    }

    /// Fraction done, 0..1.
    pub fn progress(&self) -> f64 {
        f64::from_bits(self.progress.load(Ordering::Relaxed))
    }

    /// Asks the thread to stop at its next progress report.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}
