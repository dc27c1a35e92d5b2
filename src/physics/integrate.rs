//! The explicit integrator every simulation starts with: Dormand–Prince
//! 5(4), an embedded Runge–Kutta pair with local error control and its
//! 4th-order continuous extension (Hairer, Nørsett & Wanner, *Solving ODEs
//! I*, II.5–6), over a state of fixed size (padding beyond `dim` is zero),
//! with the bounds and errors every integrator here shares. The implicit
//! one ([`crate::physics::stiff`]) keeps the same contract;
//! [`crate::physics::simulate`] picks between them.

use nalgebra::SVector;

use crate::physics::modal::ModalError;

/// A state vector of `D` components.
pub type Vect<const D: usize> = SVector<f64, D>;

/// Largest number of integrator steps one run may take.
pub const MAX_STEPS: usize = 10_000_000;

/// Why a simulation could not run or did not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// An option breaks its rule.
    #[error("{what} = {value}: {rule}")]
    BadOption {
        /// The option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule, in words.
        rule: String,
    },
    /// The state became non-finite (the motion diverged).
    #[error(
        "the simulation diverged: the state became non-finite at t = {t_s} s (check the parameters and the excitation amplitude)"
    )]
    NonFinite {
        /// Time reached, s.
        t_s: f64,
    },
    /// The step count limit was reached: the problem is too stiff for the
    /// explicit method at this tolerance.
    #[error(
        "the integrator took {steps} steps and reached only t = {t_s} s: the model is too stiff for this duration (lower the stiffnesses, shorten the run, or loosen the tolerance)"
    )]
    TooManySteps {
        /// Steps taken.
        steps: usize,
        /// Time reached, s.
        t_s: f64,
    },
    /// The step size collapsed: the error control could not take a step
    /// of more than 1e-14 of the time reached.
    #[error(
        "the integrator's step size collapsed to {h_s:e} s at t = {t_s} s: the motion changes faster than the error control can follow (check the parameters and the excitation)"
    )]
    StepCollapsed {
        /// Time reached, s.
        t_s: f64,
        /// The step size, s.
        h_s: f64,
    },
    /// The modal analysis behind a free vibration or the tolerances failed.
    #[error(transparent)]
    Modal(#[from] ModalError),
    /// The caller's progress callback asked to stop.
    #[error("the simulation was cancelled at t = {t_s} s")]
    Cancelled {
        /// Time reached, s.
        t_s: f64,
    },
}

/// Integrator work counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// Whether the implicit Radau IIA method ran ([`crate::physics::stiff`]):
    /// the explicit one would have needed more than [`MAX_STEPS`] steps.
    pub implicit: bool,
}

impl SolverStats {
    /// The method that ran, as the summaries name it.
    pub fn method(&self) -> &'static str {
        if self.implicit {
            "Radau IIA (implicit, order 5; the explicit method would have needed more than 10 million steps)"
        } else {
            "Dormand-Prince 5(4)"
        }
    }
}

/// The Butcher tableau of Dormand–Prince 5(4): nodes C, stages A, the
/// error weights E (5th minus 4th order), the dense-output weights D.
mod dp5 {
    pub const C2: f64 = 1.0 / 5.0;
    pub const C3: f64 = 3.0 / 10.0;
    pub const C4: f64 = 4.0 / 5.0;
    pub const C5: f64 = 8.0 / 9.0;
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    pub const A71: f64 = 35.0 / 384.0;
    pub const A73: f64 = 500.0 / 1113.0;
    pub const A74: f64 = 125.0 / 192.0;
    pub const A75: f64 = -2187.0 / 6784.0;
    pub const A76: f64 = 11.0 / 84.0;
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
    pub const D1: f64 = -12715105075.0 / 11282082432.0;
    pub const D3: f64 = 87487479700.0 / 32700410799.0;
    pub const D4: f64 = -10690763975.0 / 1880347072.0;
    pub const D5: f64 = 701980252875.0 / 199316789632.0;
    pub const D6: f64 = -1453857185.0 / 822651844.0;
    pub const D7: f64 = 69997945.0 / 29380423.0;
}

/// The error scale of each component between `y0` and `y1`.
pub(crate) fn error_scale<const D: usize>(
    y0: &Vect<D>,
    y1: &Vect<D>,
    rtol: f64,
    atol: &Vect<D>,
) -> Vect<D> {
    Vect::<D>::from_fn(|i, _| atol[i] + rtol * y0[i].abs().max(y1[i].abs()))
}

/// The r.m.s. of the first `dim` components of `v` in units of `sc` (the
/// rest are padding, zero).
fn scaled_rms<const D: usize>(v: &Vect<D>, sc: &Vect<D>, dim: usize) -> f64 {
    (v.component_div(sc).norm_squared() / dim as f64).sqrt()
}

/// The first step (Hairer's heuristic, II.4); one evaluation of `f`.
fn initial_step<const D: usize>(
    f: &impl Fn(f64, &Vect<D>) -> Vect<D>,
    y: &Vect<D>,
    k1: &Vect<D>,
    (rtol, atol, dim): (f64, &Vect<D>, usize),
    max_step: f64,
) -> f64 {
    let sc = error_scale(y, y, rtol, atol);
    let d0 = scaled_rms(y, &sc, dim);
    let d1 = scaled_rms(k1, &sc, dim);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(max_step);
    let k2 = f(h0, &(y + k1 * h0));
    let d2 = scaled_rms(&(k2 - k1), &sc, dim) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(max_step)
}

/// One Dormand–Prince step of `h` from (t, y) with k1 = f(t, y): the stages
/// k1 … k7 (k7 = f(t + h, y_new), first same as last) and y_new.
fn dp5_step<const D: usize>(
    f: &impl Fn(f64, &Vect<D>) -> Vect<D>,
    t: f64,
    y: &Vect<D>,
    k1: Vect<D>,
    h: f64,
) -> ([Vect<D>; 7], Vect<D>) {
    use dp5::*;
    let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)));
    let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
    let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
    let k5 = f(
        t + C5 * h,
        &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
    );
    let k6 = f(
        t + h,
        &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
    );
    let y_new = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
    let k7 = f(t + h, &y_new);
    ([k1, k2, k3, k4, k5, k6, k7], y_new)
}

/// The 5th-minus-4th-order error estimate of a step.
fn dp5_error<const D: usize>(k: &[Vect<D>; 7], h: f64) -> Vect<D> {
    use dp5::*;
    (k[0] * E1 + k[2] * E3 + k[3] * E4 + k[4] * E5 + k[5] * E6 + k[6] * E7) * h
}

/// The dense-output polynomial of an accepted step from (t, y) to y_new:
/// y(t + s h) for s in [0, 1] (Hairer's contd5).
struct Dense<const D: usize> {
    t: f64,
    h: f64,
    y: Vect<D>,
    ydiff: Vect<D>,
    bspl: Vect<D>,
    r4: Vect<D>,
    r5: Vect<D>,
}

impl<const D: usize> Dense<D> {
    fn new(t: f64, h: f64, y: &Vect<D>, y_new: &Vect<D>, k: &[Vect<D>; 7]) -> Dense<D> {
        use dp5::*;
        let ydiff = y_new - y;
        let bspl = k[0] * h - ydiff;
        Dense {
            t,
            h,
            y: *y,
            ydiff,
            bspl,
            r4: ydiff - k[6] * h - bspl,
            r5: (k[0] * D1 + k[2] * D3 + k[3] * D4 + k[4] * D5 + k[5] * D6 + k[6] * D7) * h,
        }
    }

    fn at(&self, ts: f64) -> Vect<D> {
        let s = ((ts - self.t) / self.h).clamp(0.0, 1.0);
        let s1 = 1.0 - s;
        self.y + (self.ydiff + (self.bspl + (self.r4 + self.r5 * s1) * s) * s1) * s
    }
}

/// Dormand–Prince 5(4) with dense output at `count` samples k / rate, over
/// a state of `D` components whose first `dim` are integrated (the rest
/// padding: zero, with positive `atol`), error control by (rtol, atol).
#[allow(
    clippy::too_many_arguments,
    reason = "the integrators' shared contract; a struct would only rename it"
)]
pub(crate) fn integrate<const D: usize>(
    f: impl Fn(f64, &Vect<D>) -> Vect<D>,
    mut y: Vect<D>,
    t_end: f64,
    count: usize,
    rate: f64,
    (rtol, atol, dim): (f64, &Vect<D>, usize),
    max_step: f64,
    record: &mut impl FnMut(f64, &Vect<D>),
    progress: &mut impl FnMut(f64) -> bool,
) -> Result<SolverStats, SimError> {
    let mut stats = SolverStats {
        evaluations: 2,
        ..SolverStats::default()
    };
    let mut t = 0.0;
    let mut k1 = f(t, &y);
    let mut h = initial_step(&f, &y, &k1, (rtol, atol, dim), max_step);
    record(0.0, &y);
    let mut next_sample = 1usize;
    let mut last_rejected = false;
    let mut last_nonfinite = false;
    let mut reported = 0.0;
    while next_sample < count {
        if stats.steps + stats.rejected >= MAX_STEPS {
            return Err(SimError::TooManySteps {
                steps: stats.steps + stats.rejected,
                t_s: t,
            });
        }
        if h < 1e-14 * t.abs().max(1e-3) {
            return Err(if last_nonfinite {
                SimError::NonFinite { t_s: t }
            } else {
                SimError::StepCollapsed { t_s: t, h_s: h }
            });
        }
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        let (k, y_new) = dp5_step(&f, t, &y, k1, h);
        stats.evaluations += 6;
        let err = scaled_rms(&dp5_error(&k, h), &error_scale(&y, &y_new, rtol, atol), dim);
        last_nonfinite = !err.is_finite() || !y_new.iter().all(|v| v.is_finite());
        if last_nonfinite || err > 1.0 {
            stats.rejected += 1;
            h *= if last_nonfinite {
                0.2
            } else {
                (0.9 * err.powf(-0.2)).max(0.2)
            };
            last_rejected = true;
            continue;
        }
        // Accepted: dense output for the samples inside (t, t + h].
        let t_new = if last { t_end } else { t + h };
        let dense = Dense::new(t, h, &y, &y_new, &k);
        while next_sample < count {
            let ts = (next_sample as f64 / rate).min(t_end);
            if ts > t_new {
                break;
            }
            record(ts, &dense.at(ts));
            next_sample += 1;
        }
        stats.steps += 1;
        (t, y, k1) = (t_new, y_new, k[6]);
        if t - reported >= 0.01 * t_end {
            reported = t;
            if !progress(t / t_end) {
                return Err(SimError::Cancelled { t_s: t });
            }
        }
        if last {
            break;
        }
        let grow = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h = (h * if last_rejected { grow.min(1.0) } else { grow }).min(max_step);
        last_rejected = false;
    }
    // Samples that rounding put a hair past t_end.
    while next_sample < count {
        record(t_end, &y);
        next_sample += 1;
    }
    Ok(stats)
}
