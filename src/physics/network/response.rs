//! Steady-state harmonic response of a linearised network: the response of
//! every coordinate, the driving-point impedance and its share through
//! each group, and the power each element absorbs.
//!
//! For handle motion `x0 = X0 e^{iΩt}`, `q = H X0` with
//! `(K − Ω²M + iΩC) H = −Σ (k + iΩc) h g` (see [`super::linear`]), solved
//! directly at each frequency (LU with partial pivoting; no modal
//! truncation). Each element's stretch is `Δ = (h + g·H) X0`; the handle
//! force is `F = Σ h (k + iΩc) Δ − Ω² Σ m_rigid X0`, and the share of a
//! group is the part of `Z = F / (iΩX0)` that its handle elements and rigid
//! masses carry, so the shares sum to Z. Each damper absorbs
//! `½ c Ω² |Δ|²` on average; their sum is `½ Re(F v̄)`, the power the
//! handle puts in.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::linear::NetLinear;
use crate::physics::response::{PowerBasis, ResponseError};

/// The response of a network at one frequency, per unit handle
/// displacement.
#[derive(Debug, Clone, PartialEq)]
pub struct NetPoint {
    /// Frequency, Hz.
    pub hz: f64,
    /// Response of each coordinate, per unit X0 (m/m; rad/m for an angle).
    pub h: DVector<Complex64>,
    /// Stretch of each of [`NetLinear::stretches`], per unit X0.
    pub stretch: Vec<Complex64>,
    /// Driving-point impedance F/(iΩX0), N s/m.
    pub impedance: Complex64,
    /// The part of the impedance each group carries (its handle elements
    /// and rigid masses), in [`NetLinear::groups`] order; they sum to
    /// `impedance`.
    pub share: Vec<Complex64>,
    /// Each stretch's damping, for its power.
    damping: Vec<f64>,
    /// Each stretch's group index.
    group_of: Vec<usize>,
    groups: usize,
}

impl NetPoint {
    /// Angular frequency Ω, rad/s.
    pub fn omega_rad_s(&self) -> f64 {
        TAU * self.hz
    }

    /// Apparent mass at the handle, Z/(iΩ), kg.
    pub fn apparent_mass(&self) -> Complex64 {
        self.impedance / Complex64::new(0.0, self.omega_rad_s())
    }

    /// Time-averaged power each element absorbs for a handle displacement
    /// amplitude `amplitude_m`: ½ c Ω² |Δ|², W.
    pub fn element_power_w(&self, amplitude_m: f64) -> Vec<f64> {
        let w = self.omega_rad_s();
        self.stretch
            .iter()
            .zip(&self.damping)
            .map(|(d, c)| 0.5 * c * w * w * d.norm_sqr() * amplitude_m * amplitude_m)
            .collect()
    }

    /// [`NetPoint::element_power_w`] per unit handle amplitude of `basis`.
    pub fn element_power_per(&self, basis: PowerBasis) -> Vec<f64> {
        self.element_power_w(basis.displacement_per_unit_m(self.omega_rad_s()))
    }

    /// The power per group, from [`NetPoint::element_power_per`].
    pub fn group_power_per(&self, basis: PowerBasis) -> Vec<f64> {
        let mut out = vec![0.0; self.groups];
        for (p, g) in self
            .element_power_per(basis)
            .into_iter()
            .zip(&self.group_of)
        {
            out[*g] += p;
        }
        out
    }

    /// Time-averaged power put in at the handle per unit amplitude of
    /// `basis`, ½ |V|² Re Z.
    pub fn absorbed_power_per(&self, basis: PowerBasis) -> f64 {
        let v = self.omega_rad_s() * basis.displacement_per_unit_m(self.omega_rad_s());
        0.5 * v * v * self.impedance.re
    }
}

/// The harmonic-response calculator of one linearised network.
#[derive(Debug, Clone)]
pub struct NetHarmonic {
    lin: NetLinear,
    group_of: Vec<usize>,
    rigid_of: Vec<(usize, f64)>,
}

impl NetHarmonic {
    /// The calculator of `lin`.
    pub fn new(lin: &NetLinear) -> NetHarmonic {
        NetHarmonic {
            group_of: lin
                .stretches
                .iter()
                .map(|s| lin.group_index(&s.group))
                .collect(),
            rigid_of: lin
                .rigid
                .iter()
                .map(|(g, m)| (lin.group_index(g), *m))
                .collect(),
            lin: lin.clone(),
        }
    }

    /// The linearised model.
    pub fn linear(&self) -> &NetLinear {
        &self.lin
    }

    /// The response at `hz` (> 0).
    pub fn at(&self, hz: f64) -> Result<NetPoint, ResponseError> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(ResponseError::BadFrequency { hz });
        }
        let w = TAU * hz;
        let lin = &self.lin;
        let n = lin.dof();
        let a = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(lin.k[(i, j)] - w * w * lin.m[(i, j)], w * lin.c[(i, j)])
        });
        let mut b = DVector::from_element(n, Complex64::new(0.0, 0.0));
        for s in lin.stretches.iter().filter(|s| s.handle != 0.0) {
            let drive = Complex64::new(s.k, w * s.c) * s.handle;
            for &(j, g) in &s.terms {
                b[j] -= drive * g;
            }
        }
        let h = if n == 0 {
            b
        } else {
            a.lu()
                .solve(&b)
                .filter(|h| h.iter().all(|z| z.re.is_finite() && z.im.is_finite()))
                .ok_or(ResponseError::Singular { hz })?
        };
        let stretch: Vec<Complex64> = lin
            .stretches
            .iter()
            .map(|s| {
                s.terms
                    .iter()
                    .fold(Complex64::new(s.handle, 0.0), |acc, &(j, g)| acc + h[j] * g)
            })
            .collect();
        // F/(iΩ) = −iF/Ω.
        let per_velocity = Complex64::new(0.0, -1.0 / w);
        let mut share = vec![Complex64::new(0.0, 0.0); lin.groups.len()];
        for ((s, d), g) in lin.stretches.iter().zip(&stretch).zip(&self.group_of) {
            if s.handle != 0.0 {
                share[*g] += Complex64::new(s.k, w * s.c) * *d * s.handle * per_velocity;
            }
        }
        for &(g, m) in &self.rigid_of {
            // −Ω² m / (iΩ) = iΩ m.
            share[g] += Complex64::new(0.0, w * m);
        }
        Ok(NetPoint {
            hz,
            h,
            stretch,
            impedance: share.iter().sum(),
            share,
            damping: lin.stretches.iter().map(|s| s.c).collect(),
            group_of: self.group_of.clone(),
            groups: lin.groups.len(),
        })
    }

    /// The response at every frequency of `hz`.
    pub fn sweep(&self, hz: &[f64]) -> Result<Vec<NetPoint>, ResponseError> {
        hz.iter().map(|&f| self.at(f)).collect()
    }
}
