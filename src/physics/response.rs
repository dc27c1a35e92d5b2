//! Steady-state harmonic response: the seed arm's chain, and what every
//! model's response shares.
//!
//! For handle motion `x0 = X0 e^{iΩt}` the seed arm's response is
//! `q = H(Ω) X0` with `H(Ω) = (K − Ω²M + iΩC)⁻¹ [k1 + iΩc1, 0, 0, 0, 0]ᵀ`,
//! solved directly at each frequency by a pivoted tridiagonal elimination
//! ([`crate::physics::tridiagonal`]; no modal truncation, so it stays
//! exact for defective and rigid-body cases), with the driving-point
//! impedance at the handle: [`ChainResponse`], the fast path
//! [`crate::physics::network::response::Harmonic`] takes on the seed arm,
//! which gives every model's stretches, shares and power. What they
//! share: the frequency grid ([`log_spaced`]), [`ResponseError`], and
//! [`PowerBasis`], the amplitude a power is reckoned per (a displacement,
//! or a unit handle velocity or acceleration: a fixed displacement means
//! ever larger accelerations as the frequency rises, about 4000 g at
//! 1 kHz for 1 mm).

use std::f64::consts::TAU;

use nalgebra::Vector5;
use num_complex::Complex64;

use crate::physics::model::{ChainLinear, Model};
use crate::physics::tridiagonal::ChainMatrices;

/// Why a frequency response could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResponseError {
    /// A frequency that is zero, negative or not finite.
    #[error("frequency {hz} Hz: must be a finite number > 0")]
    BadFrequency {
        /// The frequency given.
        hz: f64,
    },
    /// A sweep that is not a range.
    #[error("sweep from {from_hz} Hz to {to_hz} Hz: {rule}")]
    BadSweep {
        /// Start, Hz.
        from_hz: f64,
        /// End, Hz.
        to_hz: f64,
        /// The rule broken.
        rule: &'static str,
    },
    /// The dynamic stiffness is singular: an undamped system driven exactly
    /// at a resonance (or an anti-resonance of a decoupled part).
    #[error(
        "at {hz} Hz the dynamic stiffness K − Ω²M + iΩC is singular (an undamped resonance): the response is unbounded"
    )]
    Singular {
        /// The frequency, Hz.
        hz: f64,
    },
}

/// `n` frequencies spaced evenly in log between `from_hz` and `to_hz`
/// (both included).
pub fn log_spaced(from_hz: f64, to_hz: f64, n: usize) -> Result<Vec<f64>, ResponseError> {
    let bad = |rule| ResponseError::BadSweep {
        from_hz,
        to_hz,
        rule,
    };
    if !(from_hz.is_finite() && to_hz.is_finite() && from_hz > 0.0) {
        return Err(bad("both ends must be finite and > 0"));
    }
    if to_hz <= from_hz {
        return Err(bad("the end must be above the start"));
    }
    if n < 2 {
        return Err(bad("a sweep needs at least 2 points"));
    }
    let (a, b) = (from_hz.ln(), to_hz.ln());
    let last = (n - 1) as f64;
    Ok((0..n)
        .map(|i| match i {
            0 => from_hz,
            _ if i == n - 1 => to_hz,
            _ => (a + (b - a) * i as f64 / last).exp(),
        })
        .collect())
}

/// What a damper power is reckoned per: the handle's amplitude as an
/// acceleration, a velocity or a displacement. Power goes with the square
/// of the amplitude, so a power per unit amplitude is in W per unit².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PowerBasis {
    /// Per unit handle acceleration amplitude, W/(m/s²)²: the displacement
    /// amplitude of 1 m/s² at Ω is X0 = 1/Ω² m. What a tool's vibration is
    /// specified in.
    #[default]
    Acceleration,
    /// Per unit handle velocity amplitude, W/(m/s)²: X0 = 1/Ω m.
    Velocity,
    /// Per unit handle displacement amplitude, W/m²: X0 = 1 m (multiply by
    /// A² for an amplitude of A m).
    Displacement,
}

impl PowerBasis {
    /// Every basis, the default first.
    pub const ALL: [PowerBasis; 3] = [
        PowerBasis::Acceleration,
        PowerBasis::Velocity,
        PowerBasis::Displacement,
    ];

    /// The name on the command line (`frf --power-per NAME`).
    pub fn name(self) -> &'static str {
        match self {
            PowerBasis::Acceleration => "accel",
            PowerBasis::Velocity => "velocity",
            PowerBasis::Displacement => "displacement",
        }
    }

    /// The amplitude's quantity, in words.
    pub fn quantity(self) -> &'static str {
        match self {
            PowerBasis::Acceleration => "acceleration",
            PowerBasis::Velocity => "velocity",
            PowerBasis::Displacement => "displacement",
        }
    }

    /// The unit of a power per unit amplitude, plain ASCII.
    pub fn unit(self) -> &'static str {
        match self {
            PowerBasis::Acceleration => "W/(m/s2)^2",
            PowerBasis::Velocity => "W/(m/s)^2",
            PowerBasis::Displacement => "W/m^2",
        }
    }

    /// The handle displacement amplitude, m, of a unit amplitude of this
    /// basis at `omega_rad_s`: 1/Ω², 1/Ω or 1.
    pub fn displacement_per_unit_m(self, omega_rad_s: f64) -> f64 {
        match self {
            PowerBasis::Acceleration => 1.0 / (omega_rad_s * omega_rad_s),
            PowerBasis::Velocity => 1.0 / omega_rad_s,
            PowerBasis::Displacement => 1.0,
        }
    }
}

/// The harmonic-response calculator of one model.
#[derive(Debug, Clone, Copy)]
pub struct ChainResponse {
    lin: ChainLinear,
    /// M, C and K in chain order: the part of the dynamic stiffness that
    /// does not depend on the frequency.
    chain: ChainMatrices,
}

/// The response at one frequency, per unit handle displacement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainPoint {
    /// Frequency, Hz.
    pub hz: f64,
    /// Transmissibility of each coordinate (m/m; θ3 in rad/m).
    pub h: Vector5<Complex64>,
    /// Driving-point impedance at the handle, F/(iΩX0), N s/m.
    pub impedance: Complex64,
}

impl ChainResponse {
    /// The calculator of `model`, linearised about its reference configuration.
    pub fn new(model: &Model) -> ChainResponse {
        let lin = model.linearise();
        ChainResponse {
            lin,
            chain: ChainMatrices::new(&lin.m, &lin.c, &lin.k),
        }
    }

    /// The response at `hz` (> 0).
    #[inline]
    pub fn at(&self, hz: f64) -> Result<ChainPoint, ResponseError> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(ResponseError::BadFrequency { hz });
        }
        let w = TAU * hz;
        let lin = &self.lin;
        let dynamic = self.chain.dynamic(w);
        let drive = Complex64::new(lin.k1, w * lin.c1);
        let h = dynamic
            .solve_first(drive)
            .ok_or(ResponseError::Singular { hz })?;
        let force = drive * (Complex64::new(1.0, 0.0) - h[0]);
        Ok(ChainPoint {
            hz,
            h,
            // F/(iΩ) = −iF/Ω.
            impedance: force * Complex64::new(0.0, -1.0 / w),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::{ParamKey, Params};
    use nalgebra::Matrix5;

    fn model(preset: &str) -> Model {
        Model::new(Params::preset(preset).expect("preset"))
    }

    #[test]
    fn response_solves_the_linear_equations() {
        let m = model("report");
        let lin = m.linearise();
        let harm = ChainResponse::new(&m);
        for hz in [3.0, 22.0, 110.0, 480.0] {
            let p = harm.at(hz).expect("damped: never singular");
            let w = TAU * hz;
            let cz = |a: &Matrix5<f64>| a.map(|x| Complex64::new(x, 0.0));
            let lhs = (cz(&lin.k) - cz(&lin.m) * Complex64::new(w * w, 0.0)
                + cz(&lin.c) * Complex64::new(0.0, w))
                * p.h;
            let rhs = lin.excitation(1.0, 0.0).map(|x| Complex64::new(x, 0.0))
                + lin.excitation(0.0, 1.0).map(|x| Complex64::new(0.0, w * x));
            assert!((lhs - rhs).norm() < 1e-9 * rhs.norm(), "{hz} Hz");
        }
    }

    #[test]
    fn the_low_frequency_limit_is_the_static_deflection() {
        // At 0.01 Hz the inertia (ω² M, 4e-3 of M) and damping (ω C) terms
        // are tiny beside K: H is K⁻¹ b, the static deflection of the chain
        // pushed by the handle against the shoulder springs, to 1e-3. The
        // palm follows the handle nearly one to one, the shoulder far less.
        let m = model("report");
        let lin = m.linearise();
        let p = ChainResponse::new(&m).at(0.01).expect("response");
        let statics = lin
            .k
            .lu()
            .solve(&lin.excitation(1.0, 0.0))
            .expect("K invertible");
        for c in 0..5 {
            let want = statics[c];
            assert!(
                (p.h[c] - want).norm() < 1e-3 * want.abs().max(1e-6),
                "coordinate {c}: {} vs static {want}",
                p.h[c]
            );
        }
        assert!(statics[0] > 0.9 && statics[0] < 1.0, "palm {}", statics[0]);
    }

    #[test]
    fn impedance_of_the_palm_alone() {
        // With k2 = c2 = 0 the palm hangs on k1–c1 alone:
        // x1 = z1 X0 / (z1 − Ω² m1), F = z1 (X0 − x1), Z = F/(iΩX0).
        let mut v = Params::preset("report").expect("report").values();
        v.set(ParamKey::K2, 0.0);
        v.set(ParamKey::C2, 0.0);
        let p = ChainResponse::new(&Model::new(Params::new(v).expect("valid")))
            .at(50.0)
            .expect("response");
        let w = TAU * 50.0;
        let z1 = Complex64::new(195810.0, w * 32.49);
        let x1 = z1 / (z1 - w * w * 0.5);
        let z = z1 * (1.0 - x1) / Complex64::new(0.0, w);
        assert!(
            (p.impedance - z).norm() < 1e-12 * z.norm(),
            "{} vs {z}",
            p.impedance
        );
    }

    #[test]
    fn an_undamped_resonance_is_solved_not_a_nan() {
        // The undamped arm driven at its y3 mode, ω² = k5/m3: K − ω²M is
        // singular but for the rounding of cos θ̃ (6e-17 at θ̃ = π/2), so
        // the elimination meets a pivot of rounding size. The answer must
        // still be finite and solve the equations to rounding in the
        // system's own scale (a NaN or a wrong pivot fails both).
        let m = model("undamped");
        let lin = m.linearise();
        let w = crate::physics::modal::undamped_modes(&lin).expect("solves")[1].omega_rad_s;
        assert!(
            (w - (40225.0f64 / 2.1).sqrt()).abs() < 1e-12 * w,
            "the y3 mode"
        );
        let p = ChainResponse::new(&m).at(w / TAU).expect("finite");
        assert!(p.h.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
        let a = (lin.k - lin.m * (w * w)).map(|x| Complex64::new(x, 0.0));
        let b = lin.excitation(1.0, 0.0).map(|x| Complex64::new(x, 0.0));
        let residual = (a * p.h - b).norm();
        let scale = a.norm() * p.h.norm() + b.norm();
        assert!(residual < 1e-12 * scale, "{residual:e} of {scale:e}");
        // The handle's own chain (x1, x2, x3, θ3) does not see y3: its
        // response is the undamped arm's just off the y3 mode.
        let off = ChainResponse::new(&m)
            .at(w * (1.0 + 1e-9) / TAU)
            .expect("off");
        for c in [0, 1, 2, 4] {
            assert!(
                (p.h[c] - off.h[c]).norm() < 1e-6 * off.h[c].norm().max(1e-3),
                "coordinate {c}: {} vs {}",
                p.h[c],
                off.h[c]
            );
        }
    }

    #[test]
    fn grids_and_bad_frequencies() {
        let g = log_spaced(10.0, 1000.0, 3).expect("grid");
        assert_eq!(g[0], 10.0);
        assert!((g[1] - 100.0).abs() < 1e-9);
        assert_eq!(g[2], 1000.0);
        assert!(log_spaced(0.0, 10.0, 5).is_err());
        assert!(log_spaced(10.0, 10.0, 5).is_err());
        assert!(log_spaced(1.0, 10.0, 1).is_err());
        let harm = ChainResponse::new(&model("report"));
        assert_eq!(
            harm.at(-1.0).expect_err("negative").to_string(),
            "frequency -1 Hz: must be a finite number > 0"
        );
    }
}
