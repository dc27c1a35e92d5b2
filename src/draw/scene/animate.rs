//! Motions to draw: a mode's oscillation, or a simulated trajectory played
//! back. Time is always an argument; nothing here reads a clock.
//!
//! A mode is drawn as `q(t) = q_eq + a φ_r sin(ω_r t)` (undamped), or
//! `q_eq + a Re(ψ_r e^{λ_r t})` (damped, decaying), or
//! `q_eq + a Re(ψ_r e^{iω_d t})` (damped, a steady loop of its phase
//! pattern). `a` is fixed so the motion's largest point displacement is
//! [`UNIT_PEAK_M`]; the picture's display scale then sets how large that is
//! drawn, one factor for the whole mode vector so the shape stays exact.

use std::f64::consts::TAU;

use num_complex::Complex64;

use crate::draw::scene::layout::Pose;
use crate::physics::modal::Modes;
use crate::physics::network::dynamics::{Trajectory, point_peak};
use crate::physics::network::linear::Linear;

/// Peak point displacement of an animated mode, m (before display scaling).
pub const UNIT_PEAK_M: f64 = 1e-3;

/// Why an animation cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnimationError {
    /// A mode number out of range.
    #[error("mode {mode}: the model has modes 1 to {count}")]
    NoSuchMode {
        /// The number asked for.
        mode: usize,
        /// How many there are.
        count: usize,
    },
    /// A steady loop of a mode that does not oscillate.
    #[error(
        "damped mode {mode} is overdamped (λ = {} 1/s is real): it does not oscillate; animate its decay instead",
        crate::draw::number::fixed(*.lambda, 4)
    )]
    DoesNotOscillate {
        /// The mode.
        mode: usize,
        /// Its eigenvalue.
        lambda: f64,
    },
    /// A rigid-body mode (ω = 0).
    #[error("undamped mode {mode} is a rigid-body mode (ω = 0): it does not oscillate")]
    RigidBody {
        /// The mode.
        mode: usize,
    },
}

/// Which motion of a mode to show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeMotion {
    /// The undamped mode φ sin(ωt).
    Undamped,
    /// The damped mode's phase pattern, looping without decay.
    DampedSteady,
    /// The damped mode's true, decaying motion.
    DampedDecaying,
}

/// A network at rest: each link's θ at its rest angle (coordinate, angle).
#[derive(Debug, Clone, PartialEq)]
pub struct RestAngles {
    angles: Vec<(usize, f64)>,
}

impl RestAngles {
    /// The pose of the displacement `q` from rest.
    pub fn pose(&self, mut q: Vec<f64>) -> Pose {
        for &(i, a) in &self.angles {
            q[i] += a;
        }
        Pose { q, x0: 0.0 }
    }
}

/// One mode of a network, ready to be sampled at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeAnimation {
    /// Mode number, 1-based.
    pub mode: usize,
    /// Which motion.
    pub motion: ModeMotion,
    /// The eigenvalue (iω for an undamped mode), 1/s.
    pub lambda: Complex64,
    /// ζ of a damped mode.
    pub zeta: Option<f64>,
    /// Shape scaled so the motion's peak point displacement is UNIT_PEAK_M.
    shape: Vec<Complex64>,
    /// The phase φ at which Re(shape e^{iφ}) moves the arm furthest.
    extreme_phase_rad: f64,
    rest: RestAngles,
}

/// The phase φ in [0, 2π) at which `Re(shape e^{iφ})` moves the arm
/// furthest, and how far: its largest point displacement
/// ([`Model::point_displacements`], all in metres, so θ3 counts through
/// the shoulder's motion, not as radians beside metres).
///
/// Each point's displacement is smooth in φ, their maximum is not (where
/// two points tie), so a scan of 720 phases brackets the peak and golden
/// section search narrows it to rounding.
fn furthest_phase(peak: impl Fn(&[f64]) -> f64, shape: &[Complex64]) -> (f64, f64) {
    let reach = |phi: f64| {
        let rot = Complex64::from_polar(1.0, phi);
        let q: Vec<f64> = shape.iter().map(|z| (z * rot).re).collect();
        peak(&q)
    };
    const SCAN: usize = 720;
    let step = TAU / SCAN as f64;
    let (mut best_phi, mut best) = (0.0, reach(0.0));
    for k in 1..SCAN {
        let phi = k as f64 * step;
        let r = reach(phi);
        if r > best {
            (best_phi, best) = (phi, r);
        }
    }
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (best_phi - step, best_phi + step);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut rc, mut rd) = (reach(c), reach(d));
    // 0.618^80 of a 1° bracket is far below rounding.
    for _ in 0..80 {
        if rc > rd {
            (b, d, rd) = (d, c, rc);
            c = b - ratio * (b - a);
            rc = reach(c);
        } else {
            (a, c, rc) = (c, d, rd);
            d = a + ratio * (b - a);
            rd = reach(d);
        }
    }
    let phi = 0.5 * (a + b);
    let r = reach(phi);
    if r >= best {
        (phi.rem_euclid(TAU), r)
    } else {
        (best_phi, best)
    }
}

/// The eigenvalue, ζ and complex shape of mode `mode` (1-based) of
/// `modes` for `motion` (an undamped shape φ as −iφ: φ sin ωt).
fn pick<R, C>(
    modes: &Modes<R, C>,
    mode: usize,
    motion: ModeMotion,
    real: impl Fn(&R) -> Vec<f64>,
    complex: impl Fn(&C) -> Vec<Complex64>,
) -> Result<(Complex64, Option<f64>, Vec<Complex64>), AnimationError> {
    Ok(match motion {
        ModeMotion::Undamped => {
            let m = modes
                .undamped
                .get(mode.wrapping_sub(1))
                .ok_or(AnimationError::NoSuchMode {
                    mode,
                    count: modes.undamped.len(),
                })?;
            if m.rigid_body {
                return Err(AnimationError::RigidBody { mode });
            }
            // φ sin(ωt) = Re(−iφ e^{iωt}).
            let shape = real(&m.shape)
                .into_iter()
                .map(|x| Complex64::new(0.0, -x))
                .collect();
            (Complex64::new(0.0, m.omega_rad_s), None, shape)
        }
        ModeMotion::DampedSteady | ModeMotion::DampedDecaying => {
            let d = modes
                .damped
                .get(mode.wrapping_sub(1))
                .ok_or(AnimationError::NoSuchMode {
                    mode,
                    count: modes.damped.len(),
                })?;
            if d.overdamped && motion == ModeMotion::DampedSteady {
                return Err(AnimationError::DoesNotOscillate {
                    mode,
                    lambda: d.lambda.re,
                });
            }
            (d.lambda, d.zeta, complex(&d.shape))
        }
    })
}

impl ModeAnimation {
    /// Mode `mode` (1-based) of `modes`, for the network `lin`.
    pub fn of_mode(
        lin: &Linear,
        modes: &Modes,
        mode: usize,
        motion: ModeMotion,
    ) -> Result<ModeAnimation, AnimationError> {
        let picked = pick(
            modes,
            mode,
            motion,
            |v| v.as_slice().to_vec(),
            |v| v.as_slice().to_vec(),
        )?;
        let peak = point_peak(lin);
        let rest = RestAngles {
            angles: lin.rest_angles(),
        };
        Ok(ModeAnimation::of(mode, motion, picked, peak, rest))
    }
}

impl ModeAnimation {
    /// The animation of a picked mode, scaled on `peak`, the largest point
    /// displacement of a displacement.
    fn of(
        mode: usize,
        motion: ModeMotion,
        (lambda, zeta, shape): (Complex64, Option<f64>, Vec<Complex64>),
        peak: impl Fn(&[f64]) -> f64,
        rest: RestAngles,
    ) -> ModeAnimation {
        // The largest point displacement over one cycle of the phase pattern.
        let (extreme_phase_rad, reach) = furthest_phase(peak, &shape);
        let scale = if reach > 0.0 {
            UNIT_PEAK_M / reach
        } else {
            UNIT_PEAK_M
        };
        let scale = Complex64::new(scale, 0.0);
        ModeAnimation {
            mode,
            motion,
            lambda,
            zeta,
            shape: shape.into_iter().map(|z| z * scale).collect(),
            extreme_phase_rad,
            rest,
        }
    }

    /// Period of the oscillation shown, s (for an overdamped decay: the time
    /// to decay to 5 %).
    pub fn period_s(&self) -> f64 {
        if self.lambda.im > 0.0 {
            TAU / self.lambda.im
        } else {
            20f64.ln() / self.lambda.re.abs().max(f64::MIN_POSITIVE)
        }
    }

    /// How long one loop of the animation lasts, s: one period, or for the
    /// decaying motion the time to decay to 5 % (at most 12 periods, at
    /// least one).
    pub fn loop_s(&self) -> f64 {
        match self.motion {
            ModeMotion::DampedDecaying if self.lambda.re < 0.0 => {
                let decay = 20f64.ln() / -self.lambda.re;
                if self.lambda.im > 0.0 {
                    decay.clamp(self.period_s(), 12.0 * self.period_s())
                } else {
                    decay
                }
            }
            _ => self.period_s(),
        }
    }

    /// The pose at time `t_s`.
    pub fn pose_at(&self, t_s: f64) -> Pose {
        let factor = match self.motion {
            ModeMotion::Undamped | ModeMotion::DampedSteady => {
                Complex64::from_polar(1.0, self.lambda.im * t_s)
            }
            ModeMotion::DampedDecaying => (self.lambda * t_s).exp(),
        };
        self.rest
            .pose(self.shape.iter().map(|z| (z * factor).re).collect())
    }

    /// The two extremes of the motion: the poses where the arm moves
    /// furthest (its largest point displacement, in metres), one each way
    /// half a cycle apart. An overdamped decay: its start and its end.
    pub fn extremes(&self) -> [Pose; 2] {
        // The pose at t has the phase pattern Re(shape e^{iω t}).
        let w = self.lambda.im.max(f64::MIN_POSITIVE);
        let t_max = self.extreme_phase_rad / w;
        let t_min = t_max + std::f64::consts::PI / w;
        let steady = ModeAnimation {
            motion: match self.motion {
                ModeMotion::DampedDecaying => ModeMotion::DampedSteady,
                m => m,
            },
            ..self.clone()
        };
        if self.lambda.im > 0.0 {
            [steady.pose_at(t_max), steady.pose_at(t_min)]
        } else {
            [self.pose_at(0.0), self.pose_at(self.loop_s())]
        }
    }
}

impl ModeAnimation {
    /// `phases` poses (at least 2) evenly spaced over the half cycle from
    /// one extreme ([`ModeAnimation::extremes`]' first) to the other, for a
    /// strobe picture. An overdamped decay: from its start to its end.
    pub fn strobe(&self, phases: usize) -> Vec<Pose> {
        let n = phases.max(2);
        let steady = ModeAnimation {
            motion: match self.motion {
                ModeMotion::DampedDecaying => ModeMotion::DampedSteady,
                m => m,
            },
            ..self.clone()
        };
        let last = (n - 1) as f64;
        if self.lambda.im > 0.0 {
            let w = self.lambda.im;
            let t_max = self.extreme_phase_rad / w;
            let half = std::f64::consts::PI / w;
            (0..n)
                .map(|k| steady.pose_at(t_max + half * k as f64 / last))
                .collect()
        } else {
            (0..n)
                .map(|k| self.pose_at(self.loop_s() * k as f64 / last))
                .collect()
        }
    }
}

/// The samples of `q` where the coordinate of `coords` with the largest
/// range is at its highest and at its lowest.
fn extreme_samples<Q: AsRef<[f64]>>(q: &[Q], coords: impl Iterator<Item = usize>) -> [usize; 2] {
    let at = |i: usize, c: usize| q[i].as_ref()[c];
    let range = |c: usize| {
        let (lo, hi) = (0..q.len()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
            (lo.min(at(i, c)), hi.max(at(i, c)))
        });
        hi - lo
    };
    let c = coords
        .max_by(|&a, &b| range(a).total_cmp(&range(b)))
        .unwrap_or(0);
    let arg = |better: fn(f64, f64) -> bool| {
        (0..q.len()).fold(0, |best, i| {
            if better(at(i, c), at(best, c)) {
                i
            } else {
                best
            }
        })
    };
    [arg(|a, b| a > b), arg(|a, b| a < b)]
}

/// A simulated run of a network as poses.
#[derive(Debug, Clone, PartialEq)]
pub struct Playback<'a> {
    trajectory: &'a Trajectory,
    lin: &'a Linear,
}

impl<'a> Playback<'a> {
    /// Plays `trajectory`, a run of `lin`.
    pub fn new(lin: &'a Linear, trajectory: &'a Trajectory) -> Playback<'a> {
        Playback { trajectory, lin }
    }

    /// Sample count.
    pub fn len(&self) -> usize {
        self.trajectory.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.trajectory.t.is_empty()
    }

    /// The pose at sample `i`.
    pub fn pose(&self, i: usize) -> Pose {
        Pose {
            q: self.trajectory.q[i].clone(),
            x0: self.trajectory.x0[i],
        }
    }

    /// Time of sample `i`, s.
    pub fn time_s(&self, i: usize) -> f64 {
        self.trajectory.t[i]
    }

    /// The coordinates of the links' angles, and the angles at rest.
    fn angles(&self) -> Vec<(usize, f64)> {
        let nb = self.lin.network.bodies().len();
        (self.lin.network.links().iter().enumerate())
            .map(|(i, l)| (nb + 3 * i + 2, l.values.rest_angle))
            .collect()
    }

    /// The largest point displacement (a body, an elbow or shoulder, or
    /// the handle) over the run, m.
    pub fn peak_m(&self) -> f64 {
        let angles = self.angles();
        let peak = point_peak(self.lin);
        (0..self.len())
            .map(|i| {
                let mut dq = self.trajectory.q[i].clone();
                for &(c, rest) in &angles {
                    dq[c] -= rest;
                }
                peak(&dq).max(self.trajectory.x0[i].abs())
            })
            .fold(0.0, f64::max)
    }

    /// The samples where the coordinate moving most (a body's x, an
    /// elbow's x or y) is furthest out each way.
    pub fn extremes(&self) -> [usize; 2] {
        let angles = self.angles();
        let n = self.lin.coordinates.len();
        extreme_samples(
            &self.trajectory.q,
            (0..n).filter(|c| !angles.iter().any(|(a, _)| a == c)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::modal::network_modes;
    use crate::physics::network::Network;
    use crate::physics::network::dynamics::peak_point_displacement;
    use crate::physics::params::Params;
    use nalgebra::Vector5;

    /// The seed arm of a preset as a network, and its rest angle.
    struct Seed {
        lin: Linear,
        theta_eq: f64,
    }

    impl Seed {
        fn peak_point_displacement(&self, v: &Vector5<f64>) -> f64 {
            peak_point_displacement(&self.lin, v.as_slice())
        }
    }

    fn setup(preset: &str) -> (Seed, Modes) {
        let p = Params::preset(preset).expect("preset");
        let lin = Linear::new(&Network::seed(&p, Some(preset)));
        let modes = network_modes(&lin).expect("solves");
        let theta_eq = p.theta_eq;
        (Seed { lin, theta_eq }, modes)
    }

    fn dq(model: &Seed, pose: &Pose) -> Vector5<f64> {
        let q = &pose.q;
        Vector5::new(q[0], q[1], q[2], q[3], q[4] - model.theta_eq)
    }

    fn real(v: &nalgebra::DVector<f64>) -> Vector5<f64> {
        Vector5::from_column_slice(v.as_slice())
    }

    #[test]
    fn undamped_mode_is_phi_sin_omega_t() {
        let (model, modes) = setup("report");
        for r in 1..=5 {
            let a =
                ModeAnimation::of_mode(&model.lin, &modes, r, ModeMotion::Undamped).expect("mode");
            let m = &modes.undamped[r - 1];
            let t = 0.3 * a.period_s();
            let got = dq(&model, &a.pose_at(t));
            // Peak point displacement of φ, to scale it to UNIT_PEAK_M.
            let shape = real(&m.shape);
            let phi = shape * (UNIT_PEAK_M / model.peak_point_displacement(&shape));
            let want = phi * (m.omega_rad_s * t).sin();
            assert!((got - want).norm() < 1e-15, "mode {r}");
            assert_eq!(a.pose_at(0.0).q[4], model.theta_eq);
            let [hi, lo] = a.extremes();
            let peak = model.peak_point_displacement(&dq(&model, &hi));
            assert!((peak - UNIT_PEAK_M).abs() < 1e-12, "mode {r}: peak {peak}");
            assert!((dq(&model, &hi) + dq(&model, &lo)).norm() < 1e-12);
        }
    }

    #[test]
    fn damped_modes_decay_or_loop() {
        let (model, modes) = setup("report");
        let decay = ModeAnimation::of_mode(&model.lin, &modes, 1, ModeMotion::DampedDecaying)
            .expect("mode");
        let steady =
            ModeAnimation::of_mode(&model.lin, &modes, 1, ModeMotion::DampedSteady).expect("mode");
        let p = decay.period_s();
        let t = 2.0 * p;
        let ratio = dq(&model, &decay.pose_at(t)).norm() / dq(&model, &steady.pose_at(t)).norm();
        // e^{σ·2T} with σ = −46.6, ω_d = 96.93: e^{−6.04}.
        assert!(
            (ratio - (modes.damped[0].lambda.re * t).exp()).abs() < 1e-12,
            "{ratio}"
        );
        let a0 = dq(&model, &steady.pose_at(0.1 * p));
        let a1 = dq(&model, &steady.pose_at(1.1 * p));
        assert!(
            (a0 - a1).norm() < 1e-15,
            "the steady loop repeats every period"
        );
    }

    #[test]
    fn extremes_are_where_the_arm_moves_furthest() {
        // The extreme phase is where the largest point displacement peaks,
        // found in metres, not where the largest shape component peaks
        // (that compares θ3 in rad with x in m). Damped shapes are complex,
        // their components peak at different phases, so the two differ.
        let (model, modes) = setup("report");
        for (motion, count) in [
            (ModeMotion::Undamped, modes.undamped.len()),
            (ModeMotion::DampedSteady, modes.damped.len()),
        ] {
            for r in 1..=count {
                let Ok(a) = ModeAnimation::of_mode(&model.lin, &modes, r, motion) else {
                    continue;
                };
                let [hi, lo] = a.extremes();
                let peak = |p: &Pose| model.peak_point_displacement(&dq(&model, p));
                // A fine scan of one cycle: nothing moves further.
                let scan = (0..3600)
                    .map(|k| peak(&a.pose_at(a.period_s() * k as f64 / 3600.0)))
                    .fold(0.0, f64::max);
                // A scan can only fall short of the true peak, so the
                // extreme reaches at least its best (to rounding, 1e-12;
                // the old choice fell 1.1e-4 short on damped mode 1).
                assert!(
                    peak(&hi) >= scan * (1.0 - 1e-12),
                    "{motion:?} {r}: extreme {} below the scan's {scan}",
                    peak(&hi)
                );
                // And the shape is scaled on that peak.
                assert!((peak(&hi) - UNIT_PEAK_M).abs() < 1e-15, "{motion:?} {r}");
                assert!((dq(&model, &hi) + dq(&model, &lo)).norm() < 1e-12 * scan.max(1.0));
            }
        }
    }

    #[test]
    fn strobe_runs_from_one_extreme_to_the_other() {
        let (model, modes) = setup("report");
        for r in 1..=5 {
            let a =
                ModeAnimation::of_mode(&model.lin, &modes, r, ModeMotion::Undamped).expect("mode");
            let poses = a.strobe(7);
            assert_eq!(poses.len(), 7);
            let [hi, lo] = a.extremes();
            assert!(
                (dq(&model, &poses[0]) - dq(&model, &hi)).norm() < 1e-15,
                "mode {r}"
            );
            assert!(
                (dq(&model, &poses[6]) - dq(&model, &lo)).norm() < 1e-15,
                "mode {r}"
            );
            // The middle phase is a quarter cycle on: the undamped mode
            // passes through the undeformed arm.
            assert!(dq(&model, &poses[3]).norm() < 1e-15, "mode {r}");
        }
    }

    #[test]
    fn bad_requests_are_errors() {
        let (model, modes) = setup("report");
        assert_eq!(
            ModeAnimation::of_mode(&model.lin, &modes, 6, ModeMotion::Undamped)
                .expect_err("no mode 6")
                .to_string(),
            "mode 6: the model has modes 1 to 5"
        );
        assert!(ModeAnimation::of_mode(&model.lin, &modes, 0, ModeMotion::Undamped).is_err());
    }
}
