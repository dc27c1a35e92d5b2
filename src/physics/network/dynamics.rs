//! Time simulation of any model under a prescribed handle motion, with the
//! energy account of [`crate::physics::simulate`].
//!
//! The equations are the network's own: every element is linear in its
//! nodes' displacements; a link's shoulder pairs stretch by
//! `x + L(cos θ − cos θ̃)`, `y + L(sin θ − sin θ̃)` and `θ − θ̃`, and its
//! kinetic energy is the seed's upper arm's (`model.md`), so a network with
//! a link is geometrically nonlinear and one without is linear. With
//! `linear` the link's stretches and mass matrix are taken at θ̃ (the
//! linearisation of [`super::linear`]). Each body's acceleration is its
//! force over its mass; each link's block of M(θ) is solved in closed
//! form (eliminating x'' and y'' leaves J θ''), so the right-hand side
//! needs no factorisation.
//!
//! The integrator is Dormand–Prince 5(4) with dense output
//! ([`crate::physics::integrate`]), over a state padded to a fixed size;
//! where the run would need more than
//! [`crate::physics::simulate::MAX_STEPS`] explicit steps, Radau IIA takes
//! over ([`crate::physics::stiff`]). Rigid masses move with the handle: their kinetic
//! energy ½ m x0'² is neither the arm's nor the handle's work on it, so the
//! account `T + V + E_diss − W_in = T(0) + V(0)` is over the free
//! coordinates, with W_in the work of the elements' forces on the handle.

use crate::physics::excitation::{Excitation, HandleMotion};
use crate::physics::modal::{Modes, network_modes};
use crate::physics::simulate::{
    EnergyAccount, SimError, SimOptions, SolverStats, Vect, check_options, integrate_with,
    max_step_s, needs_implicit,
};

use super::MAX_DOF;
use super::linear::Linear;

/// The padded state: q, q', dissipated energy, input work.
const D: usize = 2 * MAX_DOF + 2;

/// A simulated motion of a network, sampled.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// The coordinates' names, the order of `q` and `qd`.
    pub coordinates: Vec<String>,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Coordinates at each sample (a link's θ absolute, rad).
    pub q: Vec<Vec<f64>>,
    /// Velocities at each sample.
    pub qd: Vec<Vec<f64>>,
    /// Handle displacement x0 at each sample, m.
    pub x0: Vec<f64>,
    /// The energy account.
    pub energy: EnergyAccount,
    /// What the integrator did.
    pub stats: SolverStats,
}

/// A link's constants, by coordinate.
#[derive(Debug, Clone, Copy)]
struct LinkDyn {
    x: usize,
    mass: f64,
    /// m Lg, and J.
    ma: f64,
    com: f64,
    inertia: f64,
    length: f64,
    rest: f64,
    pairs: [(f64, f64); 3],
}

/// The equations of one network.
struct Dynamics<'a> {
    lin: &'a Linear,
    n: usize,
    /// Elements' stretches (linear) are `lin.stretches[..elements]`.
    elements: usize,
    masses: Vec<f64>,
    links: Vec<LinkDyn>,
    linear: bool,
}

impl<'a> Dynamics<'a> {
    fn new(lin: &'a Linear, linear: bool) -> Dynamics<'a> {
        let nb = lin.network.bodies().len();
        Dynamics {
            lin,
            n: lin.dof(),
            elements: lin.network.elements().len(),
            masses: lin.network.bodies().iter().map(|b| b.mass).collect(),
            links: lin
                .network
                .links()
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let v = &l.values;
                    LinkDyn {
                        x: nb + 3 * i,
                        mass: v.mass,
                        ma: v.mass * v.com,
                        com: v.com,
                        inertia: v.inertia,
                        length: v.length,
                        rest: v.rest_angle,
                        pairs: [(v.kx, v.cx), (v.ky, v.cy), (v.kt, v.ct)],
                    }
                })
                .collect(),
            linear,
        }
    }

    /// Each stretch, its rate and its gradient in q, with the handle at
    /// (x0, x0'), calling `each(k, c, handle, Δ, Δ', gradient)`.
    fn stretches(
        &self,
        q: &[f64],
        qd: &[f64],
        (x0, x0d): (f64, f64),
        mut each: impl FnMut(f64, f64, f64, f64, f64, &[(usize, f64)]),
    ) {
        let linear_part = if self.linear {
            &self.lin.stretches[..]
        } else {
            &self.lin.stretches[..self.elements]
        };
        for s in linear_part {
            let mut d = s.handle * x0;
            let mut r = s.handle * x0d;
            for &(j, g) in &s.terms {
                d += g * q[j];
                r += g * qd[j];
            }
            each(s.k, s.c, s.handle, d, r, &s.terms);
        }
        if self.linear {
            return;
        }
        for l in &self.links {
            let (x, y, t) = (l.x, l.x + 1, l.x + 2);
            let theta = l.rest + q[t];
            let (s, c) = theta.sin_cos();
            let (s0, c0) = l.rest.sin_cos();
            let big = l.length;
            let [(kx, cx), (ky, cy), (kt, ct)] = l.pairs;
            each(
                kx,
                cx,
                0.0,
                q[x] + big * (c - c0),
                qd[x] - big * s * qd[t],
                &[(x, 1.0), (t, -big * s)],
            );
            each(
                ky,
                cy,
                0.0,
                q[y] + big * (s - s0),
                qd[y] + big * c * qd[t],
                &[(y, 1.0), (t, big * c)],
            );
            each(kt, ct, 0.0, q[t], qd[t], &[(t, 1.0)]);
        }
    }

    /// dy/dt; q holds each link's θ − θ̃.
    fn rhs(&self, y: &Vect<D>, handle: (f64, f64)) -> Vect<D> {
        let n = self.n;
        let (q, qd) = (&y.as_slice()[..n], &y.as_slice()[n..2 * n]);
        let mut force = [0.0; MAX_DOF];
        let (mut p_diss, mut f_handle) = (0.0, 0.0);
        self.stretches(q, qd, handle, |k, c, h, d, r, grad| {
            let tension = k * d + c * r;
            for &(j, g) in grad {
                force[j] -= tension * g;
            }
            p_diss += c * r * r;
            f_handle += h * tension;
        });
        let mut dy = Vect::<D>::zeros();
        for i in 0..n {
            dy[i] = qd[i];
        }
        for (i, m) in self.masses.iter().enumerate() {
            dy[n + i] = force[i] / m;
        }
        for l in &self.links {
            let (x, yc, t) = (l.x, l.x + 1, l.x + 2);
            let theta = if self.linear { l.rest } else { l.rest + q[t] };
            let (s, c) = theta.sin_cos();
            // M(θ) a = force − h; h = [−m Lg θ'² cos θ, −m Lg θ'² sin θ, 0]
            // (none in the linearisation).
            let w2 = if self.linear { 0.0 } else { qd[t] * qd[t] };
            let r0 = force[x] + l.ma * w2 * c;
            let r1 = force[yc] + l.ma * w2 * s;
            let r2 = force[t];
            let tdd = (r2 + l.com * (s * r0 - c * r1)) / l.inertia;
            dy[n + x] = (r0 + l.ma * s * tdd) / l.mass;
            dy[n + yc] = (r1 - l.ma * c * tdd) / l.mass;
            dy[n + t] = tdd;
        }
        dy[2 * n] = p_diss;
        dy[2 * n + 1] = f_handle * handle.1;
        dy
    }

    /// (T, V) at a state.
    fn energies(&self, q: &[f64], qd: &[f64], x0: f64) -> (f64, f64) {
        let mut kin: f64 = self
            .masses
            .iter()
            .enumerate()
            .map(|(i, m)| 0.5 * m * qd[i] * qd[i])
            .sum();
        for l in &self.links {
            let (x, y, t) = (l.x, l.x + 1, l.x + 2);
            let theta = if self.linear { l.rest } else { l.rest + q[t] };
            let (s, c) = theta.sin_cos();
            let vx = qd[x] - l.com * qd[t] * s;
            let vy = qd[y] + l.com * qd[t] * c;
            kin += 0.5 * l.mass * (vx * vx + vy * vy) + 0.5 * l.inertia * qd[t] * qd[t];
        }
        let mut pot = 0.0;
        let zero = [0.0; MAX_DOF];
        self.stretches(q, &zero[..self.n], (x0, 0.0), |k, _, _, d, _, _| {
            pot += 0.5 * k * d * d;
        });
        (kin, pot)
    }

    /// The largest displacement of any point: a body, a link's elbow or
    /// shoulder.
    fn peak_point(&self, q: &[f64]) -> f64 {
        let mut peak = (0..self.masses.len())
            .map(|i| q[i].abs())
            .fold(0.0, f64::max);
        for l in &self.links {
            let (x, y, t) = (q[l.x], q[l.x + 1], q[l.x + 2]);
            let (s, c) = l.rest.sin_cos();
            let shoulder = (x - l.length * s * t).hypot(y + l.length * c * t);
            peak = peak.max(x.hypot(y)).max(shoulder);
        }
        peak
    }
}

/// Simulates `lin` under `excitation`: from rest at equilibrium, or
/// released from a mode (`free:`).
pub fn simulate(
    lin: &Linear,
    excitation: &Excitation,
    opts: &SimOptions,
) -> Result<Trajectory, SimError> {
    simulate_with_progress(lin, excitation, opts, |_| true)
}

/// [`simulate`], calling `progress` with the fraction done (0..1)
/// now and then; the run stops with [`SimError::Cancelled`] once it
/// returns false (the explorer's cancel button).
pub fn simulate_with_progress(
    lin: &Linear,
    excitation: &Excitation,
    opts: &SimOptions,
    mut progress: impl FnMut(f64) -> bool,
) -> Result<Trajectory, SimError> {
    let (count, modes, omega, implicit) = time_scales(lin, opts)?;
    let dynamics = Dynamics::new(lin, opts.linear);
    let n = lin.dof();
    let mut y = Vect::<D>::zeros();
    let amp = match excitation {
        Excitation::Handle(h) => h.amplitude_m(),
        Excitation::Free { mode, amp_m } => {
            let Some(m) = mode.checked_sub(1).and_then(|i| modes.undamped.get(i)) else {
                return Err(SimError::BadOption {
                    what: "free vibration mode",
                    value: *mode as f64,
                    rule: format!("must be from 1 to {n}, the model's number of modes"),
                });
            };
            let shape = &m.shape;
            let peak = dynamics.peak_point(shape.as_slice());
            let scale = if peak > 0.0 { amp_m / peak } else { *amp_m };
            for i in 0..n {
                y[i] = shape[i] * scale;
            }
            *amp_m
        }
    };
    let motion: &HandleMotion = excitation.handle();
    simulate_from(
        lin,
        &dynamics,
        motion,
        (y, amp),
        (omega, count, implicit),
        opts,
        &mut progress,
    )
}

/// The samples a run takes, the model's modes, its stiffest undamped
/// frequency (the velocity tolerances' time scale, at least 1 rad/s), and
/// whether its stiffest |λ| needs the implicit method.
fn time_scales(lin: &Linear, opts: &SimOptions) -> Result<(usize, Modes, f64, bool), SimError> {
    let count = check_options(opts)?;
    let modes = network_modes(lin)?;
    let omega = modes
        .undamped
        .last()
        .map_or(0.0, |m| m.omega_rad_s)
        .max(1.0);
    let rate = modes
        .damped
        .iter()
        .map(|d| d.omega_n_rad_s)
        .fold(omega, f64::max);
    Ok((count, modes, omega, needs_implicit(opts.duration_s, rate)))
}

/// Simulates `lin` free (the handle at rest) from the deviation `dq` and
/// velocity `qd` (coordinate order; a link's θ as a deviation from θ̃).
pub fn simulate_free(
    lin: &Linear,
    (dq, qd): (&[f64], &[f64]),
    opts: &SimOptions,
) -> Result<Trajectory, SimError> {
    let (count, _, omega, implicit) = time_scales(lin, opts)?;
    let dynamics = Dynamics::new(lin, opts.linear);
    let n = lin.dof();
    let mut y = Vect::<D>::zeros();
    for i in 0..n {
        y[i] = dq[i];
        y[n + i] = qd[i];
    }
    // The motion's size: the initial displacement, or what the initial
    // velocity carries within 1/ω of the stiffest mode (as the seed's).
    let amp = dynamics.peak_point(dq).max(dynamics.peak_point(qd) / omega);
    simulate_from(
        lin,
        &dynamics,
        &HandleMotion::Rest,
        (y, amp),
        (omega, count, implicit),
        opts,
        &mut |_| true,
    )
}

/// The largest displacement of any point of `lin` (a body, a link's elbow
/// or shoulder) for the deviation `q`, linearised about the rest angle.
pub fn peak_point_displacement(lin: &Linear, q: &[f64]) -> f64 {
    point_peak(lin)(q)
}

/// [`peak_point_displacement`] of `lin` as a function of `q`, the model's
/// geometry read once: for a search that asks it many times.
pub fn point_peak(lin: &Linear) -> impl Fn(&[f64]) -> f64 + '_ {
    let dynamics = Dynamics::new(lin, true);
    move |q| dynamics.peak_point(q)
}

/// The integration of [`simulate`] from the state `y` (motion
/// size `amp` for the tolerances), `omega` the stiffest undamped
/// frequency, `count` the samples, by the implicit method where
/// `implicit`.
fn simulate_from(
    lin: &Linear,
    dynamics: &Dynamics,
    motion: &HandleMotion,
    (y, amp): (Vect<D>, f64),
    (omega, count, implicit): (f64, usize, bool),
    opts: &SimOptions,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Trajectory, SimError> {
    let n = lin.dof();
    // Tolerances as the seed's: positions from the motion's size, angles
    // per link length, velocities per the stiffest frequency, energies per
    // the stiffest element's energy at that size.
    let amp = if amp > 0.0 { amp } else { 1e-3 };
    let atol_pos = 1e-2 * opts.rtol * amp;
    let mut atol = Vect::<D>::from_element(1.0);
    for i in 0..n {
        let per = dynamics
            .links
            .iter()
            .find(|l| i == l.x + 2)
            .map_or(1.0, |l| 1.0 / l.length);
        atol[i] = atol_pos * per;
        atol[n + i] = atol_pos * per * omega;
    }
    let k_max = lin
        .stretches
        .iter()
        .take(dynamics.elements)
        .map(|s| s.k)
        .fold(1.0, f64::max);
    atol[2 * n] = 1e-2 * opts.rtol * 0.5 * k_max * amp * amp;
    atol[2 * n + 1] = atol[2 * n];

    let rests: Vec<(usize, f64)> = dynamics.links.iter().map(|l| (l.x + 2, l.rest)).collect();
    let mut out = Trajectory {
        coordinates: lin.coordinates.iter().map(|c| c.name.clone()).collect(),
        ..Trajectory::default()
    };
    let mut record = |t: f64, y: &Vect<D>| {
        let (x0, _) = motion.eval(t);
        let (q, qd) = (&y.as_slice()[..n], &y.as_slice()[n..2 * n]);
        let (kin, pot) = dynamics.energies(q, qd, x0);
        let mut qa = q.to_vec();
        for &(i, rest) in &rests {
            qa[i] += rest;
        }
        out.t.push(t);
        out.q.push(qa);
        out.qd.push(qd.to_vec());
        out.x0.push(x0);
        out.energy.kinetic.push(kin);
        out.energy.potential.push(pot);
        out.energy.dissipated.push(y[2 * n]);
        out.energy.input.push(y[2 * n + 1]);
    };
    let f = |t: f64, y: &Vect<D>| dynamics.rhs(y, motion.eval(t));
    let stats = integrate_with(
        implicit,
        f,
        y,
        opts.duration_s,
        count,
        opts.sample_hz,
        (opts.rtol, &atol, 2 * n + 2),
        max_step_s(motion, opts.duration_s),
        &mut record,
        &mut |f| progress(f),
    )?;
    out.stats = stats;
    Ok(out)
}
