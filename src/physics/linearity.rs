//! How linear is the arm? Free vibration of the nonlinear model started in
//! one damped mode, against that mode's eigenvalue.
//!
//! **Start.** With ψ the mode's complex shape and λ its eigenvalue, the arm
//! is released from `q(0) = q_eq + a Re ψ`, `q'(0) = a Re(λψ)`: the real
//! motion `a Re(ψ e^{λt})` of the linear model at t = 0 (for a real,
//! overdamped λ the shape is real and this is `a ψ e^{λt}`). `a` is chosen so
//! that the initial deviation moves some point of the arm by the amplitude
//! asked for ([`peak_point_displacement`]).
//!
//! **Measure.** The nonlinear equations are integrated from there
//! ([`simulate_free`]), and the motion is projected on
//! the mode. For symmetric M, C, K the first-order form `A y' + B y = 0`,
//! `A = [[C, M], [M, 0]]`, `y = [q − q_eq; q']`, is symmetric, so its left
//! eigenvectors are the right ones `u = [ψ; λψ]`, transposed without
//! conjugation, and `uᵀ A u_s = 0` for every other eigenvector u_s. The
//! modal coordinate
//!
//! `z(t) = uᵀ A y(t) / (uᵀ A u)`
//!
//! is therefore exactly `(a/2) e^{λt}` for the linear motion (the conjugate
//! half of Re ψ projects to zero), from t = 0 on. A straight-line least
//! squares fit of ln|z| gives σ, and of the unwrapped arg z gives ω_d, over
//! a window of a few periods, cut short where the mode has decayed by a few
//! nepers (a heavily damped mode is gone within one period). What the
//! nonlinear terms change shows as a different λ and as the residual of the
//! fits.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use crate::physics::modal::{DampedMode, ModalError, network_modes};
use crate::physics::network::dynamics::{peak_point_displacement, simulate_free};
use crate::physics::network::linear::Linear;
use crate::physics::simulate::{SimError, SimOptions};

/// Why a linearity check could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearityError {
    /// A mode number out of range.
    #[error("mode {mode}: the model has {count} damped modes; give 1 to {count}")]
    BadMode {
        /// The number given, 1-based.
        mode: usize,
        /// How many damped entries there are.
        count: usize,
    },
    /// A mode that does not move (λ = 0) or has no usable shape.
    #[error("mode {mode}: {reason}")]
    Unusable {
        /// The mode, 1-based.
        mode: usize,
        /// Why.
        reason: &'static str,
    },
    /// An option breaks its rule.
    #[error("{what} = {value}: {rule}")]
    BadOption {
        /// The option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule, in words.
        rule: &'static str,
    },
    /// The simulation failed.
    #[error(transparent)]
    Simulation(#[from] SimError),
    /// The modal analysis failed.
    #[error(transparent)]
    Modal(#[from] ModalError),
}

/// How to run a check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckOptions {
    /// Length of the fitting window in damped periods (at most).
    pub periods: f64,
    /// The window ends sooner where the mode has decayed by this many
    /// nepers (e^−4 ≈ 2 % of its initial amplitude by default).
    pub decay_nepers: f64,
    /// Samples in the window.
    pub samples: usize,
    /// The integrator's relative tolerance.
    pub rtol: f64,
    /// Integrate the linearised equations instead: a check of the method
    /// itself, which must then find the eigenvalue to rounding.
    pub linear: bool,
}

impl Default for CheckOptions {
    fn default() -> CheckOptions {
        CheckOptions {
            periods: 3.0,
            decay_nepers: 4.0,
            samples: 400,
            rtol: 1e-10,
            linear: false,
        }
    }
}

/// The result of a check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinearityCheck {
    /// The mode, 1-based, in [`crate::physics::modal::Modes::damped`] order.
    pub mode: usize,
    /// The largest point displacement at release, m.
    pub amplitude_m: f64,
    /// Whether the mode is a real (overdamped) eigenvalue.
    pub overdamped: bool,
    /// The linear model's eigenvalue.
    pub linear: Eigen,
    /// The eigenvalue the free motion shows.
    pub measured: Eigen,
    /// The fitting window, s.
    pub window_s: f64,
    /// Samples in the window (t = 0 included).
    pub samples: usize,
    /// R.m.s. residual of the straight-line fit of ln|z| (nepers): 0 for
    /// one exponential.
    pub fit_rms_ln_abs: f64,
    /// R.m.s. residual of the straight-line fit of arg z, rad.
    pub fit_rms_arg_rad: f64,
    /// Whether the nonlinear equations were integrated (false: linearised).
    pub nonlinear: bool,
}

/// An eigenvalue λ = σ + iω_d and what follows from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Eigen {
    /// Decay rate σ = Re λ, 1/s.
    pub sigma_1_s: f64,
    /// Damped angular frequency ω_d = Im λ, rad/s.
    pub omega_d_rad_s: f64,
    /// Damped frequency ω_d / 2π, Hz.
    pub freq_d_hz: f64,
    /// Natural frequency |λ|, rad/s.
    pub omega_n_rad_s: f64,
    /// Damping ratio −σ/|λ| (for a complex λ).
    pub zeta: Option<f64>,
}

impl Eigen {
    /// The figures of λ; `complex` says whether λ stands for an oscillating
    /// pair (then ζ is given).
    pub fn of(lambda: Complex64, complex: bool) -> Eigen {
        let omega_n = lambda.norm();
        Eigen {
            sigma_1_s: lambda.re,
            omega_d_rad_s: lambda.im,
            freq_d_hz: lambda.im / TAU,
            omega_n_rad_s: omega_n,
            zeta: (complex && omega_n > 0.0).then(|| -lambda.re / omega_n),
        }
    }

    /// λ itself.
    pub fn lambda(&self) -> Complex64 {
        Complex64::new(self.sigma_1_s, self.omega_d_rad_s)
    }
}

impl LinearityCheck {
    /// measured − linear for σ, ω_d, ω_n and ζ.
    pub fn difference(&self) -> Difference {
        let (m, l) = (&self.measured, &self.linear);
        Difference {
            sigma_1_s: m.sigma_1_s - l.sigma_1_s,
            omega_d_rad_s: m.omega_d_rad_s - l.omega_d_rad_s,
            omega_n_rad_s: m.omega_n_rad_s - l.omega_n_rad_s,
            zeta: m.zeta.zip(l.zeta).map(|(a, b)| a - b),
        }
    }

    /// The differences relative to the linear values, %; `None` where the
    /// linear value is zero up to rounding, below 1e-9 |λ| (ω_d of a real
    /// eigenvalue, σ and ζ of an undamped mode), where a ratio means
    /// nothing.
    pub fn difference_pct(&self) -> DifferencePct {
        let d = self.difference();
        let l = &self.linear;
        let floor = 1e-9 * l.omega_n_rad_s;
        let pct = |diff: f64, base: f64| (base.abs() > floor).then(|| 100.0 * diff / base.abs());
        DifferencePct {
            sigma_1_s: pct(d.sigma_1_s, l.sigma_1_s),
            omega_d_rad_s: pct(d.omega_d_rad_s, l.omega_d_rad_s),
            omega_n_rad_s: pct(d.omega_n_rad_s, l.omega_n_rad_s),
            // ζ is σ/|λ|: it vanishes where σ does.
            zeta: d
                .zeta
                .zip(l.zeta)
                .and_then(|(dz, z)| pct(dz * l.omega_n_rad_s, z * l.omega_n_rad_s)),
        }
    }

    /// |λ_measured − λ_linear| / |λ_linear|: one number for how far apart
    /// they are.
    pub fn relative_distance(&self) -> f64 {
        (self.measured.lambda() - self.linear.lambda()).norm() / self.linear.lambda().norm()
    }
}

/// measured − linear.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Difference {
    /// Of σ, 1/s.
    pub sigma_1_s: f64,
    /// Of ω_d, rad/s.
    pub omega_d_rad_s: f64,
    /// Of ω_n, rad/s.
    pub omega_n_rad_s: f64,
    /// Of ζ.
    pub zeta: Option<f64>,
}

/// measured − linear relative to |linear|, %.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DifferencePct {
    /// Of σ.
    pub sigma_1_s: Option<f64>,
    /// Of ω_d.
    pub omega_d_rad_s: Option<f64>,
    /// Of ω_n.
    pub omega_n_rad_s: Option<f64>,
    /// Of ζ.
    pub zeta: Option<f64>,
}

/// Slope, intercept and r.m.s. residual of the least-squares line through
/// (t, v).
fn fit_line(t: &[f64], v: &[f64]) -> (f64, f64, f64) {
    let n = t.len() as f64;
    let t_mean = t.iter().sum::<f64>() / n;
    let v_mean = v.iter().sum::<f64>() / n;
    let stt: f64 = t.iter().map(|x| (x - t_mean).powi(2)).sum();
    let stv: f64 = t
        .iter()
        .zip(v)
        .map(|(x, y)| (x - t_mean) * (y - v_mean))
        .sum();
    let slope = if stt > 0.0 { stv / stt } else { 0.0 };
    let intercept = v_mean - slope * t_mean;
    let rms = (t
        .iter()
        .zip(v)
        .map(|(x, y)| (y - intercept - slope * x).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    (slope, intercept, rms)
}

/// Phases with the 2π jumps of `arg` removed.
fn unwrap(phases: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for p in phases {
        let next = match out.last() {
            None => p,
            Some(&prev) => {
                let mut d = p - prev;
                d -= TAU * (d / TAU).round();
                prev + d
            }
        };
        out.push(next);
    }
    out
}

/// Runs the check of damped mode `mode` (1-based, [`crate::physics::modal::Modes::damped`]
/// order) of the model `lin` at `amplitude_m`: its link (if any) is the
/// nonlinear element, its coordinates the model's (a link's θ as a
/// deviation from θ̃).
pub fn check_linearity(
    lin: &Linear,
    mode: usize,
    amplitude_m: f64,
    opts: &CheckOptions,
) -> Result<LinearityCheck, LinearityError> {
    check_options(amplitude_m, opts)?;
    let modes = network_modes(lin)?;
    let dm = pick(&modes.damped, mode)?.clone();
    let window_s = window(&dm, mode, opts)?;
    let unusable = |reason| LinearityError::Unusable { mode, reason };
    let re: Vec<f64> = dm.shape.iter().map(|z| z.re).collect();
    let peak = peak_point_displacement(lin, &re);
    if !(peak > 0.0 && peak.is_finite()) {
        return Err(unusable("its shape moves no point of the model"));
    }
    let a = amplitude_m / peak;
    let dq0: Vec<f64> = re.iter().map(|x| x * a).collect();
    let qd0: Vec<f64> = dm.shape.iter().map(|z| (dm.lambda * z).re * a).collect();
    let z_of = |dq: &[f64], qd: &[f64]| modal_coordinate(lin, &dm, dq, qd);
    if z_of(&dq0, &qd0).is_none() {
        return Err(unusable(
            "a defective (critically damped) eigenvalue: its modal coordinate is undefined",
        ));
    }
    let tr = simulate_free(lin, (&dq0, &qd0), &sim_options(window_s, opts))?;
    // θ comes back absolute: the deviation is q − θ̃ there.
    let nb = lin.network.bodies().len();
    let rests: Vec<(usize, f64)> = lin
        .network
        .links()
        .iter()
        .enumerate()
        .map(|(i, l)| (nb + 3 * i + 2, l.values.rest_angle))
        .collect();
    let z: Vec<Complex64> =
        tr.q.iter()
            .zip(&tr.qd)
            .map(|(q, qd)| {
                let mut dq = q.clone();
                for &(i, rest) in &rests {
                    dq[i] -= rest;
                }
                z_of(&dq, qd).unwrap_or(Complex64::new(0.0, 0.0))
            })
            .collect();
    Ok(measure(
        (mode, &dm, amplitude_m),
        (window_s, opts),
        &tr.t,
        &z,
    ))
}

/// The modal coordinate z = uᵀ A y / (uᵀ A u) of the state (deviation `dq`,
/// velocity `qd`) on `mode`; `None` for a defective (critically damped)
/// eigenvalue, where uᵀ A u = 0.
pub fn modal_coordinate(
    lin: &Linear,
    mode: &DampedMode<DVector<Complex64>>,
    dq: &[f64],
    qd: &[f64],
) -> Option<Complex64> {
    let (psi, lambda) = (&mode.shape, mode.lambda);
    let n = lin.dof();
    // ψᵀ X v for a real matrix X, no conjugation.
    let form = |x: &DMatrix<f64>, v: &dyn Fn(usize) -> Complex64| -> Complex64 {
        (0..n)
            .map(|i| psi[i] * (0..n).map(|j| v(j) * x[(i, j)]).sum::<Complex64>())
            .sum()
    };
    let of_psi = |j: usize| psi[j];
    let real = |v: &[f64]| {
        let v = v.to_vec();
        move |j: usize| Complex64::new(v[j], 0.0)
    };
    let norm = form(&lin.c, &of_psi) + form(&lin.m, &of_psi) * (lambda * 2.0);
    let scale =
        form(&lin.m, &of_psi).norm() * lambda.norm().max(1.0) + form(&lin.c, &of_psi).norm();
    if norm.norm() <= 1e-9 * scale {
        return None;
    }
    let (dq, qd) = (real(dq), real(qd));
    let y = form(&lin.c, &dq) + form(&lin.m, &qd) + form(&lin.m, &dq) * lambda;
    Some(y / norm)
}

/// The rules of the amplitude and the options.
fn check_options(amplitude_m: f64, opts: &CheckOptions) -> Result<(), LinearityError> {
    let bad = |what, value, rule| LinearityError::BadOption { what, value, rule };
    if !(amplitude_m.is_finite() && amplitude_m > 0.0) {
        return Err(bad(
            "amplitude (m)",
            amplitude_m,
            "must be a finite number > 0",
        ));
    }
    if !(opts.periods.is_finite() && opts.periods > 0.0) {
        return Err(bad(
            "window (periods)",
            opts.periods,
            "must be a finite number > 0",
        ));
    }
    if !(opts.decay_nepers.is_finite() && opts.decay_nepers > 0.0) {
        return Err(bad(
            "decay (nepers)",
            opts.decay_nepers,
            "must be a finite number > 0",
        ));
    }
    if opts.samples < 8 {
        return Err(bad("samples", opts.samples as f64, "must be at least 8"));
    }
    Ok(())
}

/// Damped mode `mode` (1-based) of `damped`.
fn pick<S>(damped: &[DampedMode<S>], mode: usize) -> Result<&DampedMode<S>, LinearityError> {
    mode.checked_sub(1)
        .and_then(|i| damped.get(i))
        .ok_or(LinearityError::BadMode {
            mode,
            count: damped.len(),
        })
}

/// The fitting window of `dm`: `opts.periods` damped periods, cut where it
/// has decayed by `opts.decay_nepers`.
fn window<S>(dm: &DampedMode<S>, mode: usize, opts: &CheckOptions) -> Result<f64, LinearityError> {
    let unusable = |reason| LinearityError::Unusable { mode, reason };
    let lambda = dm.lambda;
    if lambda.norm() == 0.0 {
        return Err(unusable(
            "a rigid-body mode (λ = 0): there is no vibration to check",
        ));
    }
    let mut window_s = f64::INFINITY;
    if !dm.overdamped {
        window_s = opts.periods * TAU / lambda.im;
    }
    if lambda.re < 0.0 {
        window_s = window_s.min(opts.decay_nepers / -lambda.re);
    }
    if !window_s.is_finite() {
        return Err(unusable(
            "a real eigenvalue without decay: no window to fit over",
        ));
    }
    Ok(window_s)
}

/// The free run over the window.
fn sim_options(window_s: f64, opts: &CheckOptions) -> SimOptions {
    SimOptions {
        duration_s: window_s,
        sample_hz: opts.samples as f64 / window_s,
        linear: opts.linear,
        rtol: opts.rtol,
    }
}

/// The eigenvalue the modal history `z` at times `t` shows, against the
/// mode's.
fn measure<S>(
    (mode, dm, amplitude_m): (usize, &DampedMode<S>, f64),
    (window_s, opts): (f64, &CheckOptions),
    t: &[f64],
    z: &[Complex64],
) -> LinearityCheck {
    let (sigma, _, rms_abs) = fit_line(t, &z.iter().map(|z| z.norm().ln()).collect::<Vec<_>>());
    let phases = unwrap(z.iter().map(|z| z.arg()));
    let (omega_d, _, rms_arg) = fit_line(t, &phases);
    let complex = !dm.overdamped;
    LinearityCheck {
        mode,
        amplitude_m,
        overdamped: dm.overdamped,
        linear: Eigen::of(dm.lambda, complex),
        measured: Eigen::of(Complex64::new(sigma, omega_d), complex),
        window_s,
        samples: t.len(),
        fit_rms_ln_abs: rms_abs,
        fit_rms_arg_rad: rms_arg,
        nonlinear: !opts.linear,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::Params;

    fn seed(preset: &str) -> Linear {
        let p = Params::preset(preset).expect("preset");
        Linear::new(&crate::physics::network::Network::seed(&p, Some(preset)))
    }

    fn report() -> Linear {
        seed("report")
    }

    #[test]
    fn the_modal_coordinate_of_the_start_is_half_the_scale() {
        // y(0) = a Re u = (a/2)(u + ū), and ū (the eigenvector of λ̄) is
        // A-orthogonal to u: z picks out a/2 exactly (a for a real mode).
        let lin = report();
        for dm in network_modes(&lin).expect("solves").damped {
            let re: Vec<f64> = dm.shape.iter().map(|z| z.re).collect();
            let a = 1e-3 / peak_point_displacement(&lin, &re);
            let dq: Vec<f64> = re.iter().map(|x| x * a).collect();
            let qd: Vec<f64> = dm.shape.iter().map(|z| (dm.lambda * z).re * a).collect();
            let z = modal_coordinate(&lin, &dm, &dq, &qd).expect("simple");
            let want = if dm.overdamped { a } else { a / 2.0 };
            // Rounding in sums of terms ~ |ψ|·1e6: 1e-9 relative is slack.
            assert!(
                (z - Complex64::new(want, 0.0)).norm() < 1e-9 * a,
                "{z} vs {want}"
            );
        }
    }

    #[test]
    fn the_linearised_motion_gives_the_eigenvalue_to_rounding() {
        // The method's own error: the linear motion is one exponential, so
        // what remains is the integrator's (rtol 1e-10) and the fit's
        // rounding, far below 1e-6 relative.
        let model = report();
        let opts = CheckOptions {
            linear: true,
            ..CheckOptions::default()
        };
        for mode in 1..=5 {
            let c = check_linearity(&model, mode, 1e-3, &opts).expect("runs");
            assert!(c.relative_distance() < 1e-6, "mode {mode}: {c:?}");
            assert!(c.fit_rms_ln_abs < 1e-6 && c.fit_rms_arg_rad < 1e-6, "{c:?}");
        }
    }

    #[test]
    fn the_shift_grows_as_the_amplitude_squared_and_vanishes_when_small() {
        // The arm's nonlinearity is geometric (sin θ3, cos θ3, centripetal
        // terms): second order in the motion, so doubling the amplitude
        // quadruples the shift of λ (a first-order error would double it,
        // a missing one leave it at the method's floor). At 10 µm every
        // mode is linear to the method's floor (~1e-10). Mode 2 (y3 at
        // θ̃ = π/2) does not move the upper arm and stays at the floor.
        let model = report();
        let opts = CheckOptions::default();
        let shift = |mode: usize, a: f64| {
            check_linearity(&model, mode, a, &opts)
                .expect("runs")
                .relative_distance()
        };
        for mode in 1..=5 {
            let small = shift(mode, 1e-5);
            assert!(small < 1e-9, "mode {mode} at 10 µm: {small:e}");
        }
        for mode in [1, 3, 4, 5] {
            let (a, b) = (shift(mode, 5e-3), shift(mode, 1e-2));
            assert!(a > 1e-8, "mode {mode}: a shift to measure ({a:e})");
            let ratio = b / a;
            assert!((3.8..4.2).contains(&ratio), "mode {mode}: ratio {ratio}");
        }
        assert!(shift(2, 1e-2) < 1e-9);
    }

    #[test]
    fn large_amplitude_parts_measurably_from_the_linear_mode() {
        // Mode 1 swings the upper arm (θ3 dominates its shape): at 2 cm the
        // geometric nonlinearity (sin θ3, cos θ3, the centripetal terms)
        // moves λ, by about 1e-4 relative (0.03 % in σ). At 1e-5 m the
        // difference is at the method's own floor (~1e-10). The effects grow
        // with the amplitude or its square, a factor 2e3 to 4e6 here:
        // asserting 1000 times more, and ten times the 1e-6 bound the
        // linearised run above keeps, is "measurably larger" with margin.
        let model = report();
        let opts = CheckOptions::default();
        let small = check_linearity(&model, 1, 1e-5, &opts).expect("runs");
        let large = check_linearity(&model, 1, 2e-2, &opts).expect("runs");
        assert!(
            large.relative_distance() > 1000.0 * small.relative_distance(),
            "small {} large {}",
            small.relative_distance(),
            large.relative_distance()
        );
        assert!(large.relative_distance() > 1e-5, "{large:?}");
    }

    #[test]
    fn the_decoupled_y3_mode_is_linear_at_any_amplitude() {
        // At theta_eq = pi/2 mode 2 is pure y3: θ3 stays at π/2, and
        // m3 y'' + c5 y' + k5 y = 0 holds at any size. At 2 cm the
        // difference stays at the method's floor (the 1e-6 bound above).
        let c = check_linearity(&report(), 2, 2e-2, &CheckOptions::default()).expect("runs");
        assert!(c.relative_distance() < 1e-6, "{c:?}");
    }

    #[test]
    fn an_undamped_mode_has_no_percentage_of_its_zero_decay() {
        // σ of the undamped arm is 0 up to rounding (~1e-14): a percentage
        // of it would be noise; ω_d still compares.
        let model = seed("undamped");
        let c = check_linearity(&model, 2, 1e-3, &CheckOptions::default()).expect("runs");
        let pct = c.difference_pct();
        assert_eq!((pct.sigma_1_s, pct.zeta), (None, None));
        assert!(pct.omega_d_rad_s.expect("oscillates").abs() < 1e-6);
    }

    #[test]
    fn bad_requests_say_why() {
        let model = report();
        let opts = CheckOptions::default();
        let e = |mode, amp| {
            check_linearity(&model, mode, amp, &opts)
                .expect_err("bad")
                .to_string()
        };
        assert_eq!(
            e(0, 1e-3),
            "mode 0: the model has 5 damped modes; give 1 to 5"
        );
        assert_eq!(
            e(6, 1e-3),
            "mode 6: the model has 5 damped modes; give 1 to 5"
        );
        assert_eq!(
            e(1, -1.0),
            "amplitude (m) = -1: must be a finite number > 0"
        );
    }

    #[test]
    fn unwrap_and_fit_recover_a_line() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.01).collect();
        let wrapped = t.iter().map(|t| {
            let p = 1.0 + 40.0 * t;
            p - TAU * (p / TAU).round()
        });
        let (slope, intercept, rms) = fit_line(&t, &unwrap(wrapped));
        assert!((slope - 40.0).abs() < 1e-9 && rms < 1e-9);
        assert!((intercept - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_linear_network_shows_its_eigenvalues_and_a_bad_mode_is_named() {
        // Model 2 has no link: its free motion is linear, so the measured λ
        // is the eigenvalue to the integrator's accuracy, for every mode.
        let net = crate::physics::network::builtin::load("iso10068-c2-zh")
            .expect("built in")
            .network("iso10068-c2-zh");
        let lin = Linear::new(&net);
        let count = network_modes(&lin).expect("solves").damped.len();
        for mode in 1..=count {
            let c = check_linearity(&lin, mode, 1e-3, &CheckOptions::default()).expect("runs");
            assert!(c.relative_distance() < 1e-8, "mode {mode}: {c:?}");
        }
        let e = check_linearity(&lin, count + 1, 1e-3, &CheckOptions::default())
            .expect_err("no such mode");
        assert_eq!(
            e.to_string(),
            format!(
                "mode {}: the model has {count} damped modes; give 1 to {count}",
                count + 1
            )
        );
    }
}
