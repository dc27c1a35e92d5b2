//! The model's matrices are tridiagonal, and a fast solver for them.
//!
//! The elements connect the coordinates in a chain: handle–x1–x2–x3–θ3–y3
//! (x3 and y3 couple only through θ3). Ordered `[x1, x2, x3, θ3, y3]`, M, C,
//! K, and so the dynamic stiffness `K − Ω²M + iΩC` and the quadratic pencil
//! `λ²M + λC + K`, are tridiagonal for every θ̃. The frequency sweep and
//! the damped eigenvectors solve with them thousands of times, and a
//! pivoted tridiagonal elimination (LAPACK's `zgtsv`) does that in a tenth
//! of the time of a dense 5x5 LU, with the same stability: it interchanges
//! rows where the diagonal is smaller than the subdiagonal, so a pivot that
//! vanishes at some frequency (a palm-only resonance, say) is no breakdown.

use nalgebra::{Matrix5, Vector5};
use num_complex::Complex64;

use crate::physics::model::coord;

/// Coordinate index (into q) of each position of the chain order.
pub const CHAIN: [usize; 5] = [coord::X1, coord::X2, coord::X3, coord::THETA3, coord::Y3];

/// M, C and K in chain order, real: diagonals and subdiagonals. What a
/// frequency sweep reads at every point, gathered once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainMatrices {
    m: ([f64; 5], [f64; 4]),
    c: ([f64; 5], [f64; 4]),
    k: ([f64; 5], [f64; 4]),
}

impl ChainMatrices {
    /// The tridiagonal parts of `m`, `c` and `k` (q order) in chain order.
    pub fn new(m: &Matrix5<f64>, c: &Matrix5<f64>, k: &Matrix5<f64>) -> ChainMatrices {
        let parts = |a: &Matrix5<f64>| {
            (
                std::array::from_fn(|i| a[(CHAIN[i], CHAIN[i])]),
                std::array::from_fn(|i| a[(CHAIN[i + 1], CHAIN[i])]),
            )
        };
        ChainMatrices {
            m: parts(m),
            c: parts(c),
            k: parts(k),
        }
    }

    /// The dynamic stiffness `K − Ω²M + iΩC`: the pencil at s = iΩ, formed
    /// in real arithmetic (the same values as [`Tridiagonal::pencil`]).
    #[inline]
    pub fn dynamic(&self, omega_rad_s: f64) -> Tridiagonal {
        let w = omega_rad_s;
        let w2 = w * w;
        let at = |m: f64, c: f64, k: f64| Complex64::new(k - w2 * m, w * c);
        Tridiagonal {
            off: std::array::from_fn(|i| at(self.m.1[i], self.c.1[i], self.k.1[i])),
            diag: std::array::from_fn(|i| at(self.m.0[i], self.c.0[i], self.k.0[i])),
        }
    }
}

/// A complex tridiagonal 5x5 matrix in chain order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tridiagonal {
    /// Subdiagonal (= superdiagonal: the matrices are symmetric).
    pub off: [Complex64; 4],
    /// Diagonal.
    pub diag: [Complex64; 5],
}

impl Tridiagonal {
    /// `s² M + s C + K` in chain order.
    #[inline]
    pub fn pencil(
        m: &Matrix5<f64>,
        c: &Matrix5<f64>,
        k: &Matrix5<f64>,
        s: Complex64,
    ) -> Tridiagonal {
        let s2 = s * s;
        let at = |i: usize, j: usize| {
            let (a, b) = (CHAIN[i], CHAIN[j]);
            s2 * m[(a, b)] + s * c[(a, b)] + k[(a, b)]
        };
        Tridiagonal {
            off: std::array::from_fn(|i| at(i + 1, i)),
            diag: std::array::from_fn(|i| at(i, i)),
        }
    }

    /// Solves `A x = e_x1 · b0`, the frequency response's system (the
    /// handle drives x1 alone), from the trailing principal minors of A:
    /// `P5 = 1`, `P4 = d4`, `P_k = d_k P_{k+1} − e_k² P_{k+2}` (the
    /// continuant), which give the first column of A⁻¹ in closed form,
    /// `x_k = (−1)^k (e_0 ⋯ e_{k−1}) P_{k+1} / P_0 · b0`. That is elimination
    /// without pivoting written with a single division, a third of the work
    /// of [`Tridiagonal::solve`]. Where a minor cancels against its terms (a
    /// subchain at resonance, where unpivoted elimination would lose digits
    /// or divide by zero) it falls back to the pivoted solve.
    #[inline]
    pub fn solve_first(&self, b0: Complex64) -> Option<Vector5<Complex64>> {
        let (d, e) = (&self.diag, &self.off);
        let l1 = |z: Complex64| z.re.abs() + z.im.abs();
        // p[k] = P_k, k = 0..=5, with P_5 = 1.
        let mut p = [Complex64::new(1.0, 0.0); 6];
        p[4] = d[4];
        let mut ok = l1(p[4]) > GUARD * l1(d[4]) && l1(d[4]) > 0.0;
        for k in (0..4).rev() {
            let a = d[k] * p[k + 1];
            let c = e[k] * e[k] * p[k + 2];
            p[k] = a - c;
            ok &= l1(p[k]) > GUARD * (l1(a) + l1(c));
        }
        if !ok {
            let mut b = Vector5::zeros();
            b[CHAIN[0]] = b0;
            return self.solve(&b);
        }
        // The signed products of the off-diagonal do not wait for the
        // minors: formed beside them, only the last two products wait for
        // the division (the sweep is bound by this chain's latency).
        let mut prefix = [Complex64::new(1.0, 0.0); 5];
        for k in 0..4 {
            prefix[k + 1] = -(prefix[k] * e[k]);
        }
        let terms: [Complex64; 5] = std::array::from_fn(|k| prefix[k] * p[k + 1]);
        let scale = b0 * inv(p[0]);
        let mut out = Vector5::zeros();
        for k in 0..5 {
            out[CHAIN[k]] = scale * terms[k];
        }
        out.iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
            .then_some(out)
    }

    /// Solves `A x = b` (b and x in q's coordinate order) by Gaussian
    /// elimination with partial pivoting; `None` where a pivot is exactly
    /// zero (A singular) or the result is not finite.
    pub fn solve(&self, b: &Vector5<Complex64>) -> Option<Vector5<Complex64>> {
        let x = ChainLu::new(self.diag, self.off)?.solve(std::array::from_fn(|i| b[CHAIN[i]]));
        let mut out = Vector5::zeros();
        for i in 0..5 {
            out[CHAIN[i]] = x[i];
        }
        out.iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
            .then_some(out)
    }
}

/// Relative size under which a minor of [`Tridiagonal::solve_first`]
/// counts as cancelled: the digits lost are at most log10(1/GUARD) = 3, far
/// inside the 1e-10 agreement the tests ask of it.
const GUARD: f64 = 1e-3;

/// 1/z with one division. The pivots are bounded away from under- and
/// overflow (they are sums of stiffnesses and masses times Ω²), so the
/// scaling of num-complex's careful division buys nothing here.
#[inline]
fn inv(z: Complex64) -> Complex64 {
    let r = 1.0 / z.norm_sqr();
    Complex64::new(z.re * r, -z.im * r)
}

/// The arithmetic the chain's pivoted solve runs in, and the modal
/// solvers' continuants and inverse iterations: real or complex
/// double-double (their impls are in [`crate::physics::modal`]), f64 and
/// complex f64. Pivoting and rescaling look at the leading (f64) parts
/// only.
pub(crate) trait Scalar:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::SubAssign
{
    /// Relative size of the nudge that steps a pencil off an exact
    /// eigenvalue: a few units of the arithmetic's last place.
    const NUDGE: f64;
    fn real(x: f64) -> Self;
    /// `self / rhs` to the arithmetic's accuracy.
    fn quot(self, rhs: Self) -> Self;
    /// `|re| + |im|` of the leading parts: 0 exactly where the value is 0.
    fn size(self) -> f64;
    /// The value times `f` (a power of two: exact).
    fn scaled(self, f: f64) -> Self;
}

impl Scalar for f64 {
    const NUDGE: f64 = 1e-15;
    fn real(x: f64) -> f64 {
        x
    }
    fn quot(self, rhs: f64) -> f64 {
        self / rhs
    }
    fn size(self) -> f64 {
        self.abs()
    }
    fn scaled(self, f: f64) -> f64 {
        self * f
    }
}

impl Scalar for Complex64 {
    const NUDGE: f64 = 1e-15;
    fn real(x: f64) -> Complex64 {
        Complex64::new(x, 0.0)
    }
    /// `self` times [`inv`]`(rhs)`: one division, as the frequency
    /// response needs it (its pivots are sums of stiffnesses and masses
    /// times Ω², far from under- and overflow).
    fn quot(self, rhs: Complex64) -> Complex64 {
        self * inv(rhs)
    }
    fn size(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn scaled(self, f: f64) -> Complex64 {
        self * f
    }
}

/// The pivoted LU factors of a symmetric tridiagonal matrix in chain
/// order, by Gaussian elimination with partial pivoting (LAPACK's
/// zgttrf): what [`Tridiagonal::solve`] and the modal solvers' inverse
/// iterations (which factor once and solve at every step) both solve
/// with, the divisions done once, as reciprocals of the pivots.
pub(crate) struct ChainLu<T> {
    /// The multiplier of each elimination step (0 where there was nothing
    /// to eliminate), and whether its rows were interchanged first.
    mult: [T; 4],
    swap: [bool; 4],
    /// The reciprocals of U's diagonal, its first and second
    /// superdiagonals.
    inv_d: [T; 5],
    du: [T; 4],
    du2: [T; 3],
}

impl<T: Scalar> ChainLu<T> {
    /// The factors of the matrix of diagonal `diag` and sub-diagonal `off`;
    /// `None` where a pivot is exactly zero.
    pub(crate) fn new(diag: [T; 5], off: [T; 4]) -> Option<ChainLu<T>> {
        let zero = T::real(0.0);
        let (mut d, mut du, dl) = (diag, off, off);
        let mut du2 = [zero; 3];
        let mut mult = [zero; 4];
        let mut swap = [false; 4];
        for k in 0..4 {
            if dl[k].size() == 0.0 {
                if d[k].size() == 0.0 {
                    return None;
                }
            } else if d[k].size() >= dl[k].size() {
                mult[k] = dl[k].quot(d[k]);
                d[k + 1] -= mult[k] * du[k];
            } else {
                mult[k] = d[k].quot(dl[k]);
                swap[k] = true;
                d[k] = dl[k];
                let temp = d[k + 1];
                d[k + 1] = du[k] - mult[k] * temp;
                if k < 3 {
                    du2[k] = du[k + 1];
                    du[k + 1] = -(mult[k] * du2[k]);
                }
                du[k] = temp;
            }
        }
        if d[4].size() == 0.0 {
            return None;
        }
        let one = T::real(1.0);
        Some(ChainLu {
            mult,
            swap,
            inv_d: d.map(|p| one.quot(p)),
            du,
            du2,
        })
    }

    /// The solution of `A x = b`, chain order.
    pub(crate) fn solve(&self, mut x: [T; 5]) -> [T; 5] {
        for k in 0..4 {
            if self.swap[k] {
                x.swap(k, k + 1);
            }
            let xk = x[k];
            x[k + 1] -= self.mult[k] * xk;
        }
        x[4] = x[4] * self.inv_d[4];
        x[3] = (x[3] - self.du[3] * x[4]) * self.inv_d[3];
        for k in (0..3).rev() {
            x[k] = (x[k] - self.du[k] * x[k + 1] - self.du2[k] * x[k + 2]) * self.inv_d[k];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::model::Model;
    use crate::physics::params::{ParamKey, Params};

    fn dense(lin: &crate::physics::model::ChainLinear, s: Complex64) -> Matrix5<Complex64> {
        let cz = |a: &Matrix5<f64>| a.map(|x| Complex64::new(x, 0.0));
        cz(&lin.m) * (s * s) + cz(&lin.c) * s + cz(&lin.k)
    }

    #[test]
    fn the_matrices_are_tridiagonal_in_chain_order_for_any_posture() {
        for theta in [0.2, 1.0, 1.7, 3.0] {
            let mut v = Params::preset("report").expect("report").values();
            v.set(ParamKey::ThetaEq, theta);
            let lin = Model::new(Params::new(v).expect("valid")).linearise();
            for m in [lin.m, lin.c, lin.k] {
                for i in 0..5 {
                    for j in 0..5 {
                        if (i as i32 - j as i32).abs() > 1 {
                            assert_eq!(m[(CHAIN[i], CHAIN[j])], 0.0, "theta {theta} ({i},{j})");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn solve_equals_dense_lu() {
        let mut v = Params::preset("report").expect("report").values();
        v.set(ParamKey::ThetaEq, 1.2);
        let lin = Model::new(Params::new(v).expect("valid")).linearise();
        let b = Vector5::from_fn(|i, _| Complex64::new(i as f64 - 1.5, 0.3 * i as f64));
        for s in [
            Complex64::new(0.0, 1.0),
            Complex64::new(0.0, 700.0),
            Complex64::new(-40.0, 97.0),
            Complex64::new(-3000.0, 0.0),
        ] {
            let a = dense(&lin, s);
            let want = a.lu().solve(&b).expect("regular");
            let got = Tridiagonal::pencil(&lin.m, &lin.c, &lin.k, s)
                .solve(&b)
                .expect("regular");
            assert!((got - want).norm() < 1e-10 * want.norm(), "s = {s}");
        }
    }

    #[test]
    fn solve_first_equals_dense_lu_across_resonances() {
        // Undamped and damped, on a fine grid through every resonance and
        // through the y3 mode, where the far-end complement vanishes.
        for preset in ["report", "undamped"] {
            let lin = Model::new(Params::preset(preset).expect("preset")).linearise();
            let w_y3 = (40225.0f64 / 2.1).sqrt();
            let grid = (1..4000)
                .map(|i| i as f64 * 0.5)
                .chain([w_y3, w_y3 * (1.0 + 1e-12)]);
            let mut b = Vector5::zeros();
            b[0] = Complex64::new(1.0, 0.0);
            for w in grid {
                let s = Complex64::new(0.0, w);
                let t = Tridiagonal::pencil(&lin.m, &lin.c, &lin.k, s);
                let Some(want) = dense(&lin, s).lu().solve(&b) else {
                    continue;
                };
                if !want.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                    continue;
                }
                let got = t.solve_first(b[0]).expect("regular");
                assert!(
                    (got - want).norm() <= 1e-10 * want.norm(),
                    "{preset} w {w}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn pivoting_survives_a_vanishing_leading_pivot() {
        // Undamped, at Ω² = (k1 + k2)/m1 the first diagonal entry is zero
        // though the whole matrix is regular.
        let lin = Model::new(Params::preset("undamped").expect("undamped")).linearise();
        let w = ((195810.0f64 + 23602.0) / 0.5).sqrt();
        let s = Complex64::new(0.0, w);
        let t = Tridiagonal::pencil(&lin.m, &lin.c, &lin.k, s);
        assert!(t.diag[0].norm() < 1e-9 * lin.k[(0, 0)]);
        let mut b = Vector5::zeros();
        b[0] = Complex64::new(1.0, 0.0);
        let got = t.solve(&b).expect("regular");
        let want = dense(&lin, s).lu().solve(&b).expect("regular");
        assert!((got - want).norm() < 1e-9 * want.norm());
    }

    #[test]
    fn a_singular_matrix_is_none() {
        let t = Tridiagonal {
            off: [Complex64::new(0.0, 0.0); 4],
            diag: [
                Complex64::new(1.0, 0.0),
                Complex64::new(0.0, 0.0),
                Complex64::new(1.0, 0.0),
                Complex64::new(1.0, 0.0),
                Complex64::new(1.0, 0.0),
            ],
        };
        assert_eq!(t.solve(&Vector5::repeat(Complex64::new(1.0, 0.0))), None);
    }
}
