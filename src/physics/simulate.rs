//! What every time simulation shares ([`crate::physics::network::dynamics`]
//! integrates a model's equations with it): the options and their rules,
//! the energy account, the choice of integrator and its longest step.
//!
//! **Method.** The nonlinear equations of motion (or, as an option, the
//! linearised ones) are integrated by the Dormand–Prince 5(4) embedded
//! Runge–Kutta pair with local error control and its 4th-order continuous
//! extension (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.5–6), so that
//! samples fall exactly at the requested times whatever the step. The
//! system is only mildly stiff (|λ| ≈ 1.3e3 1/s for the report case): an
//! explicit method at the accuracy users ask for takes steps well inside its
//! stability region, and costs no Jacobian.
//!
//! The state carries, besides q and q', the dissipated energy ∫2D dt and the
//! handle's work ∫F x0' dt, integrated with the same error control, so the
//! account `T + V + E_diss − W_in = T(0) + V(0)` closes to the tolerance.
//! A link's θ is integrated as its deviation from θ̃ so that relative error
//! control sees the vibration, not the rest angle.

use crate::physics::excitation::HandleMotion;
pub use crate::physics::integrate::Vect;
use crate::physics::integrate::integrate;
pub use crate::physics::integrate::{MAX_STEPS, SimError, SolverStats};
use crate::physics::stiff::integrate_radau;

/// How to run a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Length of the run, s.
    pub duration_s: f64,
    /// Output sample rate, Hz; samples at t = k / sample_hz, 0 ≤ t ≤ duration.
    pub sample_hz: f64,
    /// Integrate the linearised equations instead of the nonlinear ones.
    pub linear: bool,
    /// Relative error tolerance per step.
    pub rtol: f64,
}

impl Default for SimOptions {
    fn default() -> SimOptions {
        SimOptions {
            duration_s: 1.0,
            sample_hz: 1000.0,
            linear: false,
            rtol: 1e-9,
        }
    }
}

/// Largest number of output samples one run may produce.
pub const MAX_SAMPLES: usize = 20_000_000;

/// The energies at each sample, J.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EnergyAccount {
    /// Kinetic energy T.
    pub kinetic: Vec<f64>,
    /// Potential energy V of the springs.
    pub potential: Vec<f64>,
    /// Energy dissipated by the dampers since t = 0, ∫2D dt.
    pub dissipated: Vec<f64>,
    /// Work done by the handle on the arm since t = 0, ∫F x0' dt.
    pub input: Vec<f64>,
}

impl EnergyAccount {
    /// `T + V + E_diss − W_in − (T + V)(0)` at sample `i`: zero for an exact
    /// solution.
    pub fn imbalance(&self, i: usize) -> f64 {
        self.kinetic[i] + self.potential[i] + self.dissipated[i]
            - self.input[i]
            - (self.kinetic[0] + self.potential[0])
    }
}

pub(crate) fn check_options(opts: &SimOptions) -> Result<usize, SimError> {
    let bad = |what, value, rule: &str| SimError::BadOption {
        what,
        value,
        rule: rule.to_owned(),
    };
    if !(opts.duration_s.is_finite() && opts.duration_s > 0.0) {
        return Err(bad(
            "duration (s)",
            opts.duration_s,
            "must be a finite number > 0",
        ));
    }
    if !(opts.sample_hz.is_finite() && opts.sample_hz > 0.0) {
        return Err(bad(
            "sample rate (Hz)",
            opts.sample_hz,
            "must be a finite number > 0",
        ));
    }
    if !(opts.rtol.is_finite() && opts.rtol >= 1e-13 && opts.rtol <= 1e-2) {
        return Err(bad(
            "relative tolerance",
            opts.rtol,
            "must lie between 1e-13 and 1e-2",
        ));
    }
    // The small slack keeps t = duration when duration·rate is a whole
    // number that rounding left just below it.
    let count = (opts.duration_s * opts.sample_hz * (1.0 + 1e-12)).floor() + 1.0;
    if count > MAX_SAMPLES as f64 {
        return Err(bad(
            "samples (duration × rate)",
            count,
            &format!("must be at most {MAX_SAMPLES}: lower the sample rate or the duration"),
        ));
    }
    Ok(count as usize)
}

/// Stable step of Dormand–Prince 5(4) on a mode of rate |λ|: its stability
/// region reaches about 3.3 along the negative real axis and 3 along the
/// imaginary one; the error control keeps the step near that bound.
const STABLE_STEP: f64 = 3.0;

/// Whether a run of `duration_s` needs the implicit method: the explicit
/// one's stable step is about [`STABLE_STEP`] / `rate` (the stiffest mode's
/// |λ|), and a run that would need more than [`MAX_STEPS`] of them goes to
/// Radau IIA ([`crate::physics::stiff`]), whose step the motion alone sets.
pub(crate) fn needs_implicit(duration_s: f64, rate: f64) -> bool {
    #[cfg(test)]
    if FORCE_IMPLICIT.with(std::cell::Cell::get) {
        return true;
    }
    duration_s * rate / STABLE_STEP > MAX_STEPS as f64
}

#[cfg(test)]
thread_local! {
    /// Tests set this to run the implicit method where the explicit one
    /// could, to compare the two on one run.
    pub(crate) static FORCE_IMPLICIT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// [`integrate`], or [`integrate_radau`] where `implicit`: the same
/// contract.
#[allow(
    clippy::too_many_arguments,
    reason = "the integrators' own signature, passed through"
)]
pub(crate) fn integrate_with<const D: usize>(
    implicit: bool,
    f: impl Fn(f64, &Vect<D>) -> Vect<D>,
    y: Vect<D>,
    t_end: f64,
    count: usize,
    rate: f64,
    tolerances: (f64, &Vect<D>, usize),
    max_step: f64,
    record: &mut impl FnMut(f64, &Vect<D>),
    progress: &mut impl FnMut(f64) -> bool,
) -> Result<SolverStats, SimError> {
    if implicit {
        integrate_radau(
            f, y, t_end, count, rate, tolerances, max_step, record, progress,
        )
    } else {
        integrate(
            f, y, t_end, count, rate, tolerances, max_step, record, progress,
        )
    }
}

/// Longest step the integrator may take: short enough that it cannot step
/// over a feature of the handle motion it has not yet seen (a step that
/// starts late, a recording's samples) while the arm is still at rest.
pub(crate) fn max_step_s(motion: &HandleMotion, duration_s: f64) -> f64 {
    let feature = match motion {
        HandleMotion::Rest => f64::INFINITY,
        HandleMotion::Tones(tones) => tones
            .iter()
            .map(|t| 0.25 / t.freq_hz)
            .fold(f64::INFINITY, f64::min),
        HandleMotion::Chirp { from_hz, to_hz, .. } => 0.25 / from_hz.max(*to_hz),
        HandleMotion::Step { rise_s, .. } => 0.25 * rise_s,
        HandleMotion::Recorded(r) => r.min_spacing_s(),
    };
    feature.min(0.1 * duration_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::excitation::Excitation;
    use crate::physics::model::Model;
    use crate::physics::network::Network;
    use crate::physics::network::dynamics::{Trajectory, simulate};
    use crate::physics::network::linear::Linear;
    use crate::physics::params::Params;
    use nalgebra::SVector;

    /// A 12-state system, as the seed arm's q, q', energy and work.
    const N: usize = 12;
    type State = SVector<f64, N>;

    /// The run of the seed arm `model` (as a network).
    fn run_seed(model: &Model, e: &Excitation, opts: &SimOptions) -> Result<Trajectory, SimError> {
        simulate(&Linear::new(&Network::seed(model.params(), None)), e, opts)
    }

    #[test]
    fn integrator_reproduces_an_oscillator_to_tolerance() {
        // y'' = −ω² y as a 12-state system with only the first pair active.
        let w = 300.0;
        let f = |_t: f64, y: &State| {
            let mut d = State::zeros();
            d[0] = y[5];
            d[5] = -w * w * y[0];
            d
        };
        let mut y0 = State::zeros();
        y0[0] = 1e-3;
        let atol = State::repeat(1e-14);
        let mut samples = Vec::new();
        let stats = integrate(
            f,
            y0,
            0.5,
            501,
            1000.0,
            (1e-10, &atol, N),
            f64::INFINITY,
            &mut |t, y: &State| samples.push((t, y[0])),
            &mut |_| true,
        )
        .expect("integrates");
        assert_eq!(samples.len(), 501);
        assert_eq!(samples[500].0, 0.5);
        // Dense output is 4th order: its error sits a little above the
        // step error, ~1e-9 relative at this tolerance.
        for (t, x) in samples {
            assert!((x - 1e-3 * (w * t).cos()).abs() < 1e-11, "t {t}");
        }
        assert!(stats.steps > 10);
    }

    #[test]
    fn options_are_checked() {
        let model = Model::new(Params::preset("report").expect("report"));
        let e = Excitation::parse("sine:amp=0.001,hz=50", 1.0).expect("spec");
        let bad = |opts: SimOptions| run_seed(&model, &e, &opts).expect_err("bad").to_string();
        assert_eq!(
            bad(SimOptions {
                duration_s: -1.0,
                ..SimOptions::default()
            }),
            "duration (s) = -1: must be a finite number > 0"
        );
        assert!(
            bad(SimOptions {
                sample_hz: 1e9,
                duration_s: 100.0,
                ..SimOptions::default()
            })
            .contains("at most")
        );
    }

    #[test]
    fn samples_land_on_the_requested_times() {
        let model = Model::new(Params::preset("report").expect("report"));
        let e = Excitation::parse("sine:amp=0.001,hz=50", 0.1).expect("spec");
        let opts = SimOptions {
            duration_s: 0.1,
            sample_hz: 1000.0,
            ..SimOptions::default()
        };
        let tr = run_seed(&model, &e, &opts).expect("runs");
        assert_eq!(tr.t.len(), 101);
        for (k, t) in tr.t.iter().enumerate() {
            assert!((t - k as f64 / 1000.0).abs() < 1e-15);
        }
        assert_eq!(tr.q[0], [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        assert_eq!(tr.coordinates[4], "upper-arm.theta");
    }

    #[test]
    fn divergence_is_reported_with_the_time() {
        let model = Model::new(Params::preset("report").expect("report"));
        let e = Excitation::parse("sine:amp=1e200,hz=50", 0.1).expect("spec");
        let opts = SimOptions {
            duration_s: 0.1,
            ..SimOptions::default()
        };
        match run_seed(&model, &e, &opts) {
            Err(SimError::NonFinite { t_s }) => assert!((0.0..0.1).contains(&t_s)),
            other => panic!("expected divergence, got {other:?}"),
        }
    }

    /// `run` once by each integrator.
    fn both<T>(run: impl Fn() -> T) -> (T, T) {
        let explicit = run();
        FORCE_IMPLICIT.with(|f| f.set(true));
        let implicit = run();
        FORCE_IMPLICIT.with(|f| f.set(false));
        (explicit, implicit)
    }

    #[test]
    fn the_implicit_method_reproduces_the_explicit_run() {
        // The report arm under a 50 Hz sine (nonlinear equations): both
        // integrators at rtol 1e-9 agree to well under a thousandth of the
        // motion at every sample, and the implicit run balances its energy
        // as tightly.
        let model = Model::new(Params::preset("report").expect("report"));
        let spec = Excitation::parse("sine:amp=0.001,hz=50", 0.2).expect("spec");
        let opts = SimOptions {
            duration_s: 0.2,
            sample_hz: 2000.0,
            linear: false,
            rtol: 1e-9,
        };
        let (ex, im) = both(|| run_seed(&model, &spec, &opts).expect("runs"));
        assert!(!ex.stats.implicit && im.stats.implicit);
        assert_eq!(ex.t, im.t);
        let peak = ex.q.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
        for (i, (a, b)) in ex.q.iter().zip(&im.q).enumerate() {
            for c in 0..4 {
                assert!(
                    (a[c] - b[c]).abs() < 1e-6 * peak,
                    "t = {}, coordinate {c}: {} vs {}",
                    ex.t[i],
                    a[c],
                    b[c]
                );
            }
        }
        let input = im.energy.input.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for i in 0..im.t.len() {
            assert!(
                im.energy.imbalance(i).abs() < 1e-7 * input,
                "t = {}",
                im.t[i]
            );
        }
    }

    #[test]
    fn a_run_too_stiff_for_the_explicit_method_runs_implicitly() {
        // j3g = 1e-8 puts a real root at -2.7e9 1/s: 9e8 explicit steps for
        // one second, refused before this method existed. The implicit run
        // finishes in a few thousand steps and balances its energy.
        let mut p = Params::preset("report").expect("report").values();
        p.set(crate::physics::params::ParamKey::J3g, 1e-8);
        let stiff = Model::new(Params::new(p).expect("valid"));
        let spec = Excitation::parse("sine:amp=0.001,hz=50", 0.5).expect("spec");
        let opts = SimOptions {
            duration_s: 0.5,
            sample_hz: 1000.0,
            linear: false,
            rtol: 1e-9,
        };
        let tr = run_seed(&stiff, &spec, &opts).expect("runs implicitly");
        assert!(tr.stats.implicit, "{:?}", tr.stats);
        assert!(tr.stats.steps < 20_000, "{:?}", tr.stats);
        let input = tr.energy.input.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for i in 0..tr.t.len() {
            assert!(
                tr.energy.imbalance(i).abs() < 1e-7 * input,
                "t = {}",
                tr.t[i]
            );
        }
        assert!(tr.q.iter().flatten().all(|v| v.is_finite()));
    }
}
