#![doc = include_str!("model.md")]

use nalgebra::{Matrix5, Vector5};

use crate::physics::params::Params;

/// Index of each coordinate in `q`.
pub mod coord {
    /// Palm displacement along x, m.
    pub const X1: usize = 0;
    /// Forearm displacement along x, m.
    pub const X2: usize = 1;
    /// Elbow displacement along x, m.
    pub const X3: usize = 2;
    /// Elbow displacement along y, m.
    pub const Y3: usize = 3;
    /// Upper-arm angle from the x axis, rad (absolute).
    pub const THETA3: usize = 4;
    /// The coordinates' names, in order, as used in tables and JSON.
    pub const NAMES: [&str; 5] = ["x1", "x2", "x3", "y3", "theta3"];
    /// The coordinates' units, in order.
    pub const UNITS: [&str; 5] = ["m", "m", "m", "m", "rad"];
}

/// Number of degrees of freedom.
pub const DOF: usize = 5;

/// The nonlinear model for one validated parameter set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    p: Params,
}

impl Model {
    /// The model of these parameters.
    pub fn new(p: Params) -> Model {
        Model { p }
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.p
    }

    /// The reference configuration `[0, 0, 0, 0, θ̃]`.
    pub fn q_eq(&self) -> Vector5<f64> {
        Vector5::new(0.0, 0.0, 0.0, 0.0, self.p.theta_eq)
    }

    /// The configuration-dependent mass matrix M(q); only θ3 matters.
    pub fn mass_matrix(&self, theta3: f64) -> Matrix5<f64> {
        let p = &self.p;
        let (s, c) = theta3.sin_cos();
        let a = p.m3 * p.lg;
        #[rustfmt::skip]
        let m = Matrix5::new(
            p.m1, 0.0,  0.0,    0.0,   0.0,
            0.0,  p.m2, 0.0,    0.0,   0.0,
            0.0,  0.0,  p.m3,   0.0,   -a * s,
            0.0,  0.0,  0.0,    p.m3,  a * c,
            0.0,  0.0,  -a * s, a * c, p.m3 * p.lg * p.lg + p.j3g,
        );
        m
    }

    /// Displacements of the linkage's points (palm, forearm, elbow,
    /// shoulder) for a small deviation `dq` from q_eq, to first order, m.
    pub fn point_displacements(&self, dq: &Vector5<f64>) -> [f64; 4] {
        let (s, c) = self.p.theta_eq.sin_cos();
        let l = self.p.l;
        let sx = dq[coord::X3] - l * s * dq[coord::THETA3];
        let sy = dq[coord::Y3] + l * c * dq[coord::THETA3];
        [
            dq[coord::X1].abs(),
            dq[coord::X2].abs(),
            dq[coord::X3].hypot(dq[coord::Y3]),
            sx.hypot(sy),
        ]
    }

    /// The largest of [`Model::point_displacements`]: how far a mode shape
    /// moves the arm, the quantity an amplitude in metres refers to.
    pub fn peak_point_displacement(&self, dq: &Vector5<f64>) -> f64 {
        self.point_displacements(dq).into_iter().fold(0.0, f64::max)
    }

    /// The model linearised about q_eq.
    pub fn linearise(&self) -> ChainLinear {
        ChainLinear::new(&self.p)
    }
}

/// The linearised model `M q̈ + C q̇ + K q = Q(t)` about q_eq, with
/// `Q = [k1 x0 + c1 x0', 0, 0, 0, 0]` ([errata](crate::physics::model#errata-in-the-report),
/// 3) and q measured from q_eq.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainLinear {
    /// Mass matrix, kg (and kg m, kg m²).
    pub m: Matrix5<f64>,
    /// Damping matrix, N s/m (and N s, N m s).
    pub c: Matrix5<f64>,
    /// Stiffness matrix, N/m (and N, N m).
    pub k: Matrix5<f64>,
    /// Handle–palm stiffness k1, N/m, for the excitation.
    pub k1: f64,
    /// Handle–palm damping c1, N s/m, for the excitation.
    pub c1: f64,
    /// The parameters the matrices come from: the modal solver assembles
    /// the matrices again from the element values in double-double, so that
    /// no small stiffness is lost in a sum with a large one.
    pub params: Params,
}

impl ChainLinear {
    fn new(p: &Params) -> ChainLinear {
        let (s, c) = p.theta_eq.sin_cos();
        let m = Model::new(*p).mass_matrix(p.theta_eq);
        // C and K share one pattern: the Hessian of a sum of squared
        // stretches whose Jacobian at q_eq is constant.
        let pattern = |e: [f64; 6]| -> Matrix5<f64> {
            let l = p.l;
            #[rustfmt::skip]
            let a = Matrix5::new(
                e[0] + e[1], -e[1],       0.0,         0.0,         0.0,
                -e[1],       e[1] + e[2], -e[2],       0.0,         0.0,
                0.0,         -e[2],       e[2] + e[3], 0.0,         -e[3] * l * s,
                0.0,         0.0,         0.0,         e[4],        e[4] * l * c,
                0.0,         0.0,         -e[3] * l * s, e[4] * l * c,
                e[5] + e[3] * l * l * s * s + e[4] * l * l * c * c,
            );
            a
        };
        ChainLinear {
            m,
            c: pattern(p.dampings()),
            k: pattern(p.stiffnesses()),
            k1: p.k1,
            c1: p.c1,
            params: *p,
        }
    }

    /// The generalised excitation force Q(t) for handle motion (x0, x0').
    pub fn excitation(&self, x0: f64, x0d: f64) -> Vector5<f64> {
        Vector5::new(self.k1 * x0 + self.c1 * x0d, 0.0, 0.0, 0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::{ParamKey, Params};

    /// Linear stretches (or rotation) of the six elements, in the order of
    /// the [element table](crate::physics::model#elements) and of
    /// [`ParamKey::DAMPINGS`](crate::physics::params::ParamKey::DAMPINGS): handle–palm, palm–forearm, forearm–elbow,
    /// shoulder x, shoulder y (all m), shoulder rotation (rad).
    type Stretches = [f64; 6];

    /// The nonlinear model's energies and forces, against which the
    /// linearisation is checked (the seed arm's equations of motion are
    /// the network's, `network::dynamics`).
    impl Model {
        /// Spring deflections at configuration q and handle position x0.
        fn deflections(&self, q: &Vector5<f64>, x0: f64) -> Stretches {
            let p = &self.p;
            let (s, c) = q[coord::THETA3].sin_cos();
            let (s0, c0) = p.theta_eq.sin_cos();
            [
                x0 - q[coord::X1],
                q[coord::X1] - q[coord::X2],
                q[coord::X2] - q[coord::X3],
                q[coord::X3] + p.l * (c - c0),
                q[coord::Y3] + p.l * (s - s0),
                q[coord::THETA3] - p.theta_eq,
            ]
        }

        /// Damper stretch rates at (q, q') and handle velocity x0'.
        fn stretch_rates(&self, q: &Vector5<f64>, qd: &Vector5<f64>, x0d: f64) -> Stretches {
            let l = self.p.l;
            let (s, c) = q[coord::THETA3].sin_cos();
            let w = qd[coord::THETA3];
            [
                x0d - qd[coord::X1],
                qd[coord::X1] - qd[coord::X2],
                qd[coord::X2] - qd[coord::X3],
                qd[coord::X3] - l * w * s,
                qd[coord::Y3] + l * w * c,
                w,
            ]
        }

        /// Kinetic energy T, J.
        fn kinetic_energy(&self, q: &Vector5<f64>, qd: &Vector5<f64>) -> f64 {
            0.5 * qd.dot(&(self.mass_matrix(q[coord::THETA3]) * qd))
        }

        /// Potential energy V of the springs, J.
        fn potential_energy(&self, q: &Vector5<f64>, x0: f64) -> f64 {
            let e = self.deflections(q, x0);
            let k = self.p.stiffnesses();
            0.5 * (0..6).map(|i| k[i] * e[i] * e[i]).sum::<f64>()
        }

        /// Rayleigh's dissipation function D, W/2 (the dissipated power is 2D).
        fn dissipation_function(&self, q: &Vector5<f64>, qd: &Vector5<f64>, x0d: f64) -> f64 {
            0.5 * self.dissipated_power(q, qd, x0d)
        }

        /// Power dissipated in all dampers, 2D, W.
        fn dissipated_power(&self, q: &Vector5<f64>, qd: &Vector5<f64>, x0d: f64) -> f64 {
            let v = self.stretch_rates(q, qd, x0d);
            let c = self.p.dampings();
            (0..6).map(|i| c[i] * v[i] * v[i]).sum()
        }

        /// ∂V/∂q: the generalised spring forces (zero at q_eq with x0 = 0).
        fn grad_potential(&self, q: &Vector5<f64>, x0: f64) -> Vector5<f64> {
            let k = self.p.stiffnesses();
            let e = self.deflections(q, x0);
            let f: [f64; 6] = std::array::from_fn(|i| k[i] * e[i]);
            self.generalised(q, f)
        }

        /// ∂D/∂q': the generalised damper forces.
        fn grad_dissipation(&self, q: &Vector5<f64>, qd: &Vector5<f64>, x0d: f64) -> Vector5<f64> {
            let c = self.p.dampings();
            let v = self.stretch_rates(q, qd, x0d);
            let f: [f64; 6] = std::array::from_fn(|i| c[i] * v[i]);
            self.generalised(q, f)
        }

        /// Maps element forces (tension positive) to generalised forces through
        /// the Jacobian of the stretches; springs and dampers share the
        /// geometry, so ∂V/∂q and ∂D/∂q' both come from here.
        fn generalised(&self, q: &Vector5<f64>, f: [f64; 6]) -> Vector5<f64> {
            let l = self.p.l;
            let (s, c) = q[coord::THETA3].sin_cos();
            Vector5::new(
                -f[0] + f[1],
                -f[1] + f[2],
                -f[2] + f[3],
                f[4],
                f[5] - f[3] * l * s + f[4] * l * c,
            )
        }
    }

    fn report_at(theta: f64) -> Model {
        let mut v = Params::preset("report").expect("report").values();
        v.set(ParamKey::ThetaEq, theta);
        Model::new(Params::new(v).expect("valid"))
    }

    /// A state away from equilibrium, to exercise every term.
    fn state() -> (Vector5<f64>, Vector5<f64>) {
        (
            Vector5::new(1e-3, -2e-3, 3e-3, -1e-3, 1.2),
            Vector5::new(0.3, -0.2, 0.1, 0.4, -2.0),
        )
    }

    #[test]
    fn reference_configuration_is_an_equilibrium() {
        for theta in [0.3, 1.0, std::f64::consts::FRAC_PI_2, 2.5] {
            let m = report_at(theta);
            let r = m.grad_potential(&m.q_eq(), 0.0);
            // Forces are k·L·(cos θ − cos θ̃) ~ 5e5 · 0.3 · 1e-16.
            assert!(r.norm() < 1e-9, "theta {theta}: {r}");
        }
    }

    #[test]
    fn gradients_match_finite_differences_of_the_energies() {
        let model = report_at(1.1);
        let (q, qd) = state();
        let (x0, x0d) = (2e-4, 0.05);
        let h = 1e-7;
        let g = model.grad_potential(&q, x0);
        let gd = model.grad_dissipation(&q, &qd, x0d);
        for i in 0..DOF {
            let mut dq = Vector5::zeros();
            dq[i] = h;
            let fd_v = (model.potential_energy(&(q + dq), x0)
                - model.potential_energy(&(q - dq), x0))
                / (2.0 * h);
            let fd_d = (model.dissipation_function(&q, &(qd + dq), x0d)
                - model.dissipation_function(&q, &(qd - dq), x0d))
                / (2.0 * h);
            // Central differences: error ~ h² f''' ≈ 1e-14 · 1e6, plus rounding.
            assert!((fd_v - g[i]).abs() < 1e-5 * (1.0 + g[i].abs()), "dV/dq{i}");
            assert!(
                (fd_d - gd[i]).abs() < 1e-5 * (1.0 + gd[i].abs()),
                "dD/dq'{i}"
            );
        }
    }

    /// Central-difference Hessian of a scalar function of q.
    fn hessian(f: impl Fn(&Vector5<f64>) -> f64, at: &Vector5<f64>, h: f64) -> Matrix5<f64> {
        Matrix5::from_fn(|i, j| {
            let mut ei = Vector5::zeros();
            let mut ej = Vector5::zeros();
            ei[i] = h;
            ej[j] = h;
            (f(&(at + ei + ej)) - f(&(at + ei - ej)) - f(&(at - ei + ej)) + f(&(at - ei - ej)))
                / (4.0 * h * h)
        })
    }

    #[test]
    fn linear_matrices_are_the_hessians_of_t_d_v() {
        for theta in [0.35, 1.0, std::f64::consts::FRAC_PI_2, 2.2, 2.9] {
            let model = report_at(theta);
            let lin = model.linearise();
            let q_eq = model.q_eq();
            let zero = Vector5::zeros();
            let h = 1e-5;
            let k = hessian(|q| model.potential_energy(q, 0.0), &q_eq, h);
            let m = hessian(|qd| model.kinetic_energy(&q_eq, qd), &zero, 1e-3);
            let c = hessian(|qd| model.dissipation_function(&q_eq, qd, 0.0), &zero, 1e-3);
            // Second differences of V ~ 1e6 · h²: rounding ~ 1e-16·V/h² and
            // truncation ~ h² V'''' give ~1e-3 absolute on entries up to 7e5.
            assert!(
                (k - lin.k).abs().max() < 1e-3 * (1.0 + lin.k.abs().max() * 1e-3),
                "K at {theta}"
            );
            // T and D are exactly quadratic in q': differences are exact up to rounding.
            assert!((m - lin.m).abs().max() < 1e-8, "M at {theta}");
            assert!((c - lin.c).abs().max() < 1e-6, "C at {theta}");
            assert_eq!(lin.m, lin.m.transpose());
            assert_eq!(lin.k, lin.k.transpose());
            assert_eq!(lin.c, lin.c.transpose());
        }
    }

    #[test]
    fn excitation_enters_only_the_palm() {
        let lin = report_at(1.0).linearise();
        let q = lin.excitation(1e-3, 0.2);
        assert_eq!(
            q,
            Vector5::new(195810.0 * 1e-3 + 32.49 * 0.2, 0.0, 0.0, 0.0, 0.0)
        );
    }

    #[test]
    fn report_k_at_vertical_arm() {
        // model.md: K[θ3,θ3] = kt3 + k4 L² s² + k5 L² c² (errata 1); at π/2
        // that is kt3 + k4 L², and x3–θ3 couples through −k4 L.
        let lin = report_at(std::f64::consts::FRAC_PI_2).linearise();
        let l: f64 = 0.328;
        assert!((lin.k[(4, 4)] - (4.8 + 515320.0 * l * l)).abs() < 1e-6);
        assert!((lin.k[(2, 4)] + 515320.0 * l).abs() < 1e-6);
        assert!(lin.k[(3, 4)].abs() < 1e-6);
        assert!((lin.c[(2, 4)] + 134.68 * l).abs() < 1e-9);
    }
}
