//! Time simulation of the hand-arm under a prescribed handle motion, with an
//! energy account.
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
//! θ3 is integrated as its deviation from θ̃ so that relative error control
//! sees the vibration, not the rest angle.

use nalgebra::{Matrix5, SVector, Vector5};

use crate::physics::excitation::{Excitation, HandleMotion};
pub use crate::physics::integrate::Vect;
use crate::physics::integrate::integrate;
pub use crate::physics::integrate::{MAX_STEPS, SimError, SolverStats};
use crate::physics::modal::{ModalError, Modes, UndampedMode, undamped_modes};
use crate::physics::model::{Linear, Model, coord};
use crate::physics::stiff::integrate_radau;

/// Length of the integrated state: q, q', dissipated energy, input work.
const N: usize = 12;
type State = SVector<f64, N>;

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

/// A simulated motion, sampled.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Coordinates `[x1, x2, x3, y3, θ3]` at each sample, θ3 absolute.
    pub q: Vec<[f64; 5]>,
    /// Velocities at each sample.
    pub qd: Vec<[f64; 5]>,
    /// Handle displacement x0 at each sample, m.
    pub x0: Vec<f64>,
    /// The energy account.
    pub energy: EnergyAccount,
    /// What the integrator did.
    pub stats: SolverStats,
}

/// The equations being integrated, with their energy functions.
#[allow(
    clippy::large_enum_variant,
    reason = "one value per simulation, on the stack"
)]
enum Equations {
    Nonlinear(Model),
    Linear {
        lin: Linear,
        minv_k: Matrix5<f64>,
        minv_c: Matrix5<f64>,
        minv_col0: Vector5<f64>,
    },
}

impl Equations {
    fn new(model: &Model, linear: bool) -> Equations {
        if !linear {
            return Equations::Nonlinear(*model);
        }
        let lin = model.linearise();
        let chol = lin
            .m
            .cholesky()
            .expect("M is positive definite: masses and J3g are validated > 0");
        let mut e0 = Vector5::zeros();
        e0[0] = 1.0;
        Equations::Linear {
            minv_k: chol.solve(&lin.k),
            minv_c: chol.solve(&lin.c),
            minv_col0: chol.solve(&e0),
            lin,
        }
    }

    /// dy/dt with the handle at (x0, x0'); q holds θ3 − θ̃.
    fn rhs(&self, theta_eq: f64, y: &State, x0: f64, x0d: f64) -> State {
        let q = y.fixed_rows::<5>(0).into_owned();
        let qd = y.fixed_rows::<5>(5).into_owned();
        let (qdd, power_diss, power_in) = match self {
            Equations::Nonlinear(model) => {
                let mut qa = q;
                qa[coord::THETA3] += theta_eq;
                (
                    model.acceleration(&qa, &qd, x0, x0d),
                    model.dissipated_power(&qa, &qd, x0d),
                    model.handle_force(&qa, &qd, x0, x0d) * x0d,
                )
            }
            Equations::Linear {
                lin,
                minv_k,
                minv_c,
                minv_col0,
            } => {
                let drive = lin.k1 * x0 + lin.c1 * x0d;
                let qdd = minv_col0 * drive - minv_k * q - minv_c * qd;
                let x1d = qd[coord::X1];
                let p_diss = qd.dot(&(lin.c * qd)) - 2.0 * lin.c1 * x0d * x1d + lin.c1 * x0d * x0d;
                let force = lin.k1 * (x0 - q[coord::X1]) + lin.c1 * (x0d - x1d);
                (qdd, p_diss, force * x0d)
            }
        };
        let mut dy = State::zeros();
        dy.fixed_rows_mut::<5>(0).copy_from(&qd);
        dy.fixed_rows_mut::<5>(5).copy_from(&qdd);
        dy[10] = power_diss;
        dy[11] = power_in;
        dy
    }

    /// (T, V) at a state; q holds θ3 − θ̃.
    fn energies(&self, theta_eq: f64, q: &Vector5<f64>, qd: &Vector5<f64>, x0: f64) -> (f64, f64) {
        match self {
            Equations::Nonlinear(model) => {
                let mut qa = *q;
                qa[coord::THETA3] += theta_eq;
                (
                    model.kinetic_energy(&qa, qd),
                    model.potential_energy(&qa, x0),
                )
            }
            Equations::Linear { lin, .. } => (
                0.5 * qd.dot(&(lin.m * qd)),
                0.5 * q.dot(&(lin.k * q)) - lin.k1 * x0 * q[coord::X1] + 0.5 * lin.k1 * x0 * x0,
            ),
        }
    }
}

/// The initial deviation from q_eq for an excitation: zero, or the scaled
/// mode shape of a free vibration.
pub fn initial_deviation(
    model: &Model,
    excitation: &Excitation,
) -> Result<Vector5<f64>, ModalError> {
    Ok(deviation_from(
        model,
        &undamped_modes(&model.linearise())?,
        excitation,
    ))
}

/// [`initial_deviation`] with the undamped modes already solved.
fn deviation_from(model: &Model, modes: &[UndampedMode], excitation: &Excitation) -> Vector5<f64> {
    match excitation {
        Excitation::Handle(_) => Vector5::zeros(),
        Excitation::Free { mode, amp_m } => {
            let shape = modes[mode.saturating_sub(1).min(modes.len() - 1)].shape;
            let peak = model.peak_point_displacement(&shape);
            if peak > 0.0 {
                shape * (amp_m / peak)
            } else {
                shape * *amp_m
            }
        }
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

/// Runs a simulation.
pub fn simulate(
    model: &Model,
    excitation: &Excitation,
    opts: &SimOptions,
) -> Result<Trajectory, SimError> {
    simulate_with_progress(model, excitation, opts, |_| true)
}

/// Runs a simulation, calling `progress` with the fraction done (0..1) now
/// and then; it returns false to cancel.
pub fn simulate_with_progress(
    model: &Model,
    excitation: &Excitation,
    opts: &SimOptions,
    progress: impl FnMut(f64) -> bool,
) -> Result<Trajectory, SimError> {
    let modes = Modes::of(&model.linearise())?;
    let q0 = deviation_from(model, &modes.undamped, excitation);
    let amp = match excitation {
        Excitation::Free { amp_m, .. } => *amp_m,
        Excitation::Handle(h) => h.amplitude_m(),
    };
    let qd0 = Vector5::zeros();
    let scales = Scales::of(&modes);
    simulate_from(
        model,
        excitation.handle(),
        &q0,
        &qd0,
        amp,
        scales,
        opts,
        progress,
    )
}

/// Free motion (the handle at rest) from any initial state: the deviation
/// `dq0` from q_eq (θ3 as θ3 − θ̃) and the velocity `qd0`. The trajectory's
/// θ3 is absolute, as for [`simulate`].
pub fn simulate_free_from(
    model: &Model,
    dq0: &Vector5<f64>,
    qd0: &Vector5<f64>,
    opts: &SimOptions,
) -> Result<Trajectory, SimError> {
    // The motion's size for the tolerances: the larger of the initial
    // displacement and the displacement the initial velocity carries
    // within 1/ω of the stiffest mode.
    let scales = Scales::of(&Modes::of(&model.linearise())?);
    let amp = model
        .peak_point_displacement(dq0)
        .max(model.peak_point_displacement(qd0) / scales.omega_rad_s);
    simulate_from(
        model,
        &HandleMotion::Rest,
        dq0,
        qd0,
        amp,
        scales,
        opts,
        |_| true,
    )
}

/// The model's time scales, from one modal analysis.
#[derive(Debug, Clone, Copy)]
struct Scales {
    /// The largest undamped frequency, rad/s (at least 1): the time scale
    /// of the velocity tolerances.
    omega_rad_s: f64,
    /// The stiffest mode's |λ|, rad/s (at least 1): the largest of the
    /// undamped ω and the damped |λ| (a heavy damper gives a fast real root
    /// −c/m that the undamped modes do not show).
    rate: f64,
}

impl Scales {
    fn of(modes: &Modes) -> Scales {
        let undamped = modes.undamped.last().map_or(0.0, |m| m.omega_rad_s);
        let damped = modes
            .damped
            .iter()
            .map(|d| d.omega_n_rad_s)
            .fold(0.0, f64::max);
        Scales {
            omega_rad_s: undamped.max(1.0),
            rate: undamped.max(damped).max(1.0),
        }
    }
}

/// Stable step of Dormand–Prince 5(4) on a mode of rate |λ|: its stability
/// region reaches about 3.3 along the negative real axis and 3 along the
/// imaginary one; the error control keeps the step near that bound.
const STABLE_STEP: f64 = 3.0;

/// The integration behind [`simulate_with_progress`] and
/// [`simulate_free_from`]: `motion` from the state (`q0`, `qd0`), with
/// tolerances scaled from the amplitude `amp` (m) and the model's `scales`.
#[allow(
    clippy::too_many_arguments,
    reason = "two private call sites; a struct would only rename them"
)]
fn simulate_from(
    model: &Model,
    motion: &HandleMotion,
    q0: &Vector5<f64>,
    qd0: &Vector5<f64>,
    amp: f64,
    scales: Scales,
    opts: &SimOptions,
    mut progress: impl FnMut(f64) -> bool,
) -> Result<Trajectory, SimError> {
    let count = check_options(opts)?;
    let implicit = needs_implicit(opts.duration_s, scales.rate);
    let p = *model.params();
    let theta_eq = p.theta_eq;
    let eq = Equations::new(model, opts.linear);

    // Absolute tolerances scaled from the motion's size, so that error
    // control means the same at 1 µm and at 1 cm.
    let amp = if amp > 0.0 { amp } else { 1e-3 };
    let omega_scale = scales.omega_rad_s;
    let atol_pos = 1e-2 * opts.rtol * amp;
    let mut atol = State::zeros();
    for i in 0..5 {
        let per = if i == coord::THETA3 { 1.0 / p.l } else { 1.0 };
        atol[i] = atol_pos * per;
        atol[5 + i] = atol_pos * per * omega_scale;
    }
    let energy_scale = 0.5 * p.k1.max(p.k2).max(p.k3).max(1.0) * amp * amp;
    atol[10] = 1e-2 * opts.rtol * energy_scale;
    atol[11] = atol[10];

    let mut y = State::zeros();
    y.fixed_rows_mut::<5>(0).copy_from(q0);
    y.fixed_rows_mut::<5>(5).copy_from(qd0);

    let mut out = Trajectory {
        t: Vec::with_capacity(count),
        q: Vec::with_capacity(count),
        qd: Vec::with_capacity(count),
        x0: Vec::with_capacity(count),
        ..Trajectory::default()
    };
    let mut record = |t: f64, y: &State| {
        let (x0, _) = motion.eval(t);
        let q = y.fixed_rows::<5>(0).into_owned();
        let qd = y.fixed_rows::<5>(5).into_owned();
        let (kin, pot) = eq.energies(theta_eq, &q, &qd, x0);
        let mut qa: [f64; 5] = q.into();
        qa[coord::THETA3] += theta_eq;
        out.t.push(t);
        out.q.push(qa);
        out.qd.push(qd.into());
        out.x0.push(x0);
        out.energy.kinetic.push(kin);
        out.energy.potential.push(pot);
        out.energy.dissipated.push(y[10]);
        out.energy.input.push(y[11]);
    };

    let f = |t: f64, y: &State| {
        let (x0, x0d) = motion.eval(t);
        eq.rhs(theta_eq, y, x0, x0d)
    };
    let max_step = max_step_s(motion, opts.duration_s);
    let stats = integrate_with(
        implicit,
        f,
        y,
        opts.duration_s,
        count,
        opts.sample_hz,
        (opts.rtol, &atol, N),
        max_step,
        &mut record,
        &mut progress,
    )?;
    out.stats = stats;
    Ok(out)
}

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
    use crate::physics::params::Params;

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
        let bad = |opts: SimOptions| simulate(&model, &e, &opts).expect_err("bad").to_string();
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
        let tr = simulate(&model, &e, &opts).expect("runs");
        assert_eq!(tr.t.len(), 101);
        for (k, t) in tr.t.iter().enumerate() {
            assert!((t - k as f64 / 1000.0).abs() < 1e-15);
        }
        assert_eq!(tr.q[0], [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    }

    #[test]
    fn divergence_is_reported_with_the_time() {
        let model = Model::new(Params::preset("report").expect("report"));
        let e = Excitation::parse("sine:amp=1e200,hz=50", 0.1).expect("spec");
        let opts = SimOptions {
            duration_s: 0.1,
            ..SimOptions::default()
        };
        match simulate(&model, &e, &opts) {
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
        let (ex, im) = both(|| simulate(&model, &spec, &opts).expect("runs"));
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
        let tr = simulate(&stiff, &spec, &opts).expect("runs implicitly");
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
