//! Modal analysis of the linearised model: undamped modes, damped complex
//! modes, and the mass-weighted MAC between them.
//!
//! Every eigenvalue is computed accurately relative to *itself*, not to the
//! largest one: inside the parameter ranges one arm may hold stiffnesses
//! 1e14 apart and masses 1e7 apart, so its frequencies span ten decades and
//! more, and a solver whose error is ε times the largest eigenvalue (QR on
//! the state matrix, a Cholesky-reduced symmetric eigensolver) returns the
//! small ones as noise or zero. How it is done:
//!
//! - **The structure.** Ordered `[x1, x2, x3, θ3, y3]` (the chain order of
//!   [`crate::physics::tridiagonal`]), M, C and K are tridiagonal. They are
//!   assembled again from the element values in double-double arithmetic
//!   (about 32 significant digits, the `twofloat` crate), so a spring of
//!   1e-2 N/m beside one of 1e12 N/m is not rounded away in the sum
//!   `k3 + k4` of a diagonal entry.
//! - **Rigid-body modes** are found from the structure, not from a
//!   threshold: the springs k2, k3, k4 and k5 link the path
//!   x1 – x2 – x3 – θ3 – y3, k1 holds x1 to the handle and kt3 holds θ3 to
//!   the body, so a part of the chain that no spring ties to the handle or
//!   the body moves freely. Each such part is one mode with ω = 0 (its shape
//!   follows from the links exactly); in the damped analysis it is a root
//!   λ = 0, twice where no damper holds it either.
//! - **Undamped** frequencies come from Sturm-sequence bisection on the
//!   tridiagonal pencil `K − σM` (σ = ω²): the signs of the pivots of its
//!   LDLᵀ count the eigenvalues below σ (Sylvester's law of inertia, M being
//!   positive definite). The count is a guarantee that no mode is lost or
//!   found twice; evaluated in double-double, each pivot's rounding is
//!   1e-32 of its terms, which bounds the error of every σ relative to
//!   itself by about 1e-32 times the ratio of the largest to the smallest
//!   eigenvalue: far below f64's resolution across the ranges. The shapes
//!   follow by inverse iteration on `K − ω²M` at the accurate ω (the pencil
//!   factored once, three solves; an M-orthonormal basis for repeated
//!   frequencies).
//! - **Damped** eigenvalues are the roots of `p(λ) = det(λ²M + λC + K)`, a
//!   real polynomial of degree 10 (less the rigid-body zeros, divided out
//!   exactly). They are found all at once by the Ehrlich–Aberth iteration
//!   in complex double-double: `p'/p` is the sum of `d_k'/d_k` over the
//!   pivots of the tridiagonal pencil, so no determinant is ever formed
//!   (no overflow at |λ| = 1e11, no cancellation at 1e-8), and the starting
//!   points lie on circles whose radii come from the Newton polygon of p's
//!   coefficients, one circle per scale of roots (Bini, *Numerical
//!   computation of polynomial zeros by means of Aberth's method*, Numer.
//!   Algorithms 13, 1996). Aberth's iteration converges cubically to simple
//!   roots and keeps its approximations apart; a double root (critical
//!   damping, two equal frequencies) still comes out to √(1e-32) = 1e-16.
//!   A root is done when its correction falls below 1e-29 of itself, or
//!   stops shrinking below 1e-6: the evaluation's noise, near 1e-16 for a
//!   double root; at the sweep bound, corrections below 1e-3 are taken. The one case that reaches far above that is the slow
//!   real root of a part of the arm that only a damper holds (no spring to
//!   the handle or the body), when it lies 1e17 to 1e26 below the largest
//!   root: p is evaluated there as a difference of terms 1e20 times larger
//!   than itself, and the root comes out to 1e-7 … 1e-4 of itself. About
//!   one random parameter set in 10 000 has it (`tests/robustness.rs`); an
//!   exact deflation of that part would remove it.
//!   The shapes are null vectors of the pencil at each λ by inverse
//!   iteration (an SVD null space for repeated λ).
//!
//! - **The fast path** (`fast`) comes first and the above is its
//!   fallback: the eigenvalues are *found* in f64 (a symmetric eigensolver
//!   for σ, Aberth in complex f64 for λ) and *proven* in double-double: each
//!   σ, after Newton steps on det(K − σM), by two Sturm counts bracketing
//!   it to the bisection's own relative width 2e-17; each λ by a disc
//!   `n|q/q'|` around it, evaluated with a bound on its rounding, that holds
//!   at least one root, the n discs pairwise disjoint (so exactly one each)
//!   and at most 1e-12 of |λ| wide (only those on and above the real axis
//!   evaluated: p is real, the others are their mirror images). Where any proof fails (a double root, an
//!   ill-conditioned root of an extreme arm, an f64 iteration that does not
//!   settle) that analysis runs the double-double solver instead, so the
//!   guarantees are the same on both paths and the fast one is an exact
//!   shortcut, about eight times cheaper for the report arm; the shapes
//!   are computed the same way on both (double-double inverse iteration:
//!   an f64 shape has its backward error small but, for a stiff arm, not
//!   its M-orthogonality, and a proof of the angle from the residual in
//!   f64 is too coarse to pass even for the report arm).
//!
//! Every iteration has a bound; hitting it is a [`ModalError`].

use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, Matrix5, OMatrix, OVector, Vector5};
use num_complex::Complex;
use num_complex::Complex64;
use twofloat::TwoFloat;

use crate::physics::model::{ChainLinear, DOF};
use crate::physics::params::Params;
use crate::physics::tridiagonal::{CHAIN, ChainLu, Scalar};

mod chain;
mod fast;
mod tree;

pub use chain::{damped_modes, undamped_modes};
pub use tree::{complex_mass, mass_mac, mass_mac_complex, network_modes};

/// One undamped normal mode; `S` is the shape's vector (five coordinates
/// for the seed arm, any number for a network).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UndampedMode<S = Vector5<f64>> {
    /// Natural frequency, rad/s (0 for a rigid-body mode).
    pub omega_rad_s: f64,
    /// Natural frequency, Hz.
    pub freq_hz: f64,
    /// Mass-normalised shape (φᵀMφ = 1), largest component positive.
    pub shape: S,
    /// True where ω = 0: a part of the chain that no spring ties to the
    /// handle or the body moves this way without deforming a spring.
    pub rigid_body: bool,
}

/// One damped mode: a complex-conjugate pair (given once, ω_d > 0), one
/// real eigenvalue of an overdamped motion, or a rigid-body root λ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedMode<S = Vector5<Complex64>> {
    /// The eigenvalue λ = σ + iω_d, 1/s.
    pub lambda: Complex64,
    /// Natural frequency of the damped mode |λ|, rad/s.
    pub omega_n_rad_s: f64,
    /// Damping ratio −σ/|λ|; `None` for a real eigenvalue.
    pub zeta: Option<f64>,
    /// True for a real, nonzero eigenvalue (a decay without oscillation).
    pub overdamped: bool,
    /// True for λ = 0: a part of the chain that no spring holds (see
    /// [`UndampedMode::rigid_body`]).
    pub rigid_body: bool,
    /// Shape with unit 2-norm, its largest component real and positive.
    pub shape: S,
}

impl<S> DampedMode<S> {
    /// Damped frequency ω_d = Im λ, rad/s (0 for a real eigenvalue).
    pub fn omega_d_rad_s(&self) -> f64 {
        self.lambda.im
    }

    /// Whether λ is real (overdamped or rigid-body): an entry of its own
    /// rather than one of a conjugate pair.
    pub fn is_real(&self) -> bool {
        self.overdamped || self.rigid_body
    }
}

/// Undamped and damped modes of one linearised model; `R` and `C` are the
/// real and complex shape vectors.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes<R = DVector<f64>, C = DVector<Complex64>> {
    /// The undamped modes (one per coordinate), ascending in ω.
    pub undamped: Vec<UndampedMode<R>>,
    /// The damped modes, ascending in |λ|: one per complex pair, one per
    /// real eigenvalue.
    pub damped: Vec<DampedMode<C>>,
}

/// Why a modal analysis failed: an iteration reached its bound. Inside the
/// parameter ranges this is not expected; it names what failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// The bisection could not bracket the undamped eigenvalues.
    #[error(
        "modal analysis: the Sturm count found {found} of {expected} undamped eigenvalues up to {sigma:e} rad²/s²; the stiffness and mass values are too far apart to solve"
    )]
    Bracket {
        /// Eigenvalues counted.
        found: usize,
        /// Eigenvalues expected.
        expected: usize,
        /// The bound reached, (rad/s)².
        sigma: f64,
    },
    /// The damped eigenvalue iteration did not converge.
    #[error(
        "modal analysis: the damped eigenvalue iteration did not converge in {iterations} iterations (largest relative correction left {correction:e})"
    )]
    NotConverged {
        /// Iterations run.
        iterations: usize,
        /// Largest |Δλ|/|λ| of the last iteration.
        correction: f64,
    },
    /// The damped eigenvalues did not come out in conjugate pairs.
    #[error(
        "modal analysis: the damped eigenvalues came out as {upper} in the upper and {lower} in the lower half plane, not in conjugate pairs"
    )]
    Pairing {
        /// Roots with Im λ > 0.
        upper: usize,
        /// Roots with Im λ < 0.
        lower: usize,
    },
    /// No mode shape could be found for an eigenvalue.
    #[error("modal analysis: no mode shape found for λ = {lambda} 1/s")]
    Shape {
        /// The eigenvalue.
        lambda: Complex64,
    },
}

/// The seed arm's modes as its chain solves them, shapes in the chain's
/// five coordinates: the fast path [`crate::physics::modal::network_modes`]
/// takes for a model of the seed's topology.
pub type ChainModes = Modes<Vector5<f64>, Vector5<Complex64>>;

/// The mass-weighted MAC of two complex shapes,
/// |aᴴMb|² / ((aᴴMa)(bᴴMb)): 1 for the same shape, 0 for M-orthogonal ones.
pub fn chain_mass_mac(m: &Matrix5<f64>, a: &Vector5<Complex64>, b: &Vector5<Complex64>) -> f64 {
    let mc = m.map(|x| Complex64::new(x, 0.0));
    let ab = a.dotc(&(mc * b)).norm_sqr();
    let aa = a.dotc(&(mc * a)).re;
    let bb = b.dotc(&(mc * b)).re;
    if aa > 0.0 && bb > 0.0 {
        (ab / (aa * bb)).min(1.0)
    } else {
        0.0
    }
}

/// The mass-weighted MAC of two real shapes.
pub fn chain_mass_mac_real(m: &Matrix5<f64>, a: &Vector5<f64>, b: &Vector5<f64>) -> f64 {
    let cast = |v: &Vector5<f64>| v.map(|x| Complex64::new(x, 0.0));
    chain_mass_mac(m, &cast(a), &cast(b))
}

type Dd = TwoFloat;
type Cdd = Complex<Dd>;

fn dd(x: f64) -> Dd {
    Dd::from(x)
}

/// `a / b` to double-double accuracy, by long division with two
/// correction terms (as in Bailey's QD library). twofloat 0.8's own
/// division forms the residual `1 − b·(1/b)` without a fused multiply-add,
/// which leaves its quotient no better than f64 (1e-16): not enough where
/// a pivot cancels eleven digits.
fn ddiv(a: Dd, b: Dd) -> Dd {
    let q1 = a.hi() / b.hi();
    let r = a - b * q1;
    let q2 = r.hi() / b.hi();
    let r = r - b * q2;
    let q3 = r.hi() / b.hi();
    Dd::new_add(q1, q2) + q3
}

/// Complex `a / b` with [`ddiv`], `b` first scaled by a power of two
/// (exactly) so that |b|² neither overflows nor underflows.
fn cdiv(a: Cdd, b: Cdd) -> Cdd {
    let big = b.re.hi().abs().max(b.im.hi().abs());
    let f = if big > 0.0 && big.is_finite() {
        inverse_binade(big)
    } else {
        1.0
    };
    let (br, bi) = (b.re * f, b.im * f);
    let d = br * br + bi * bi;
    let re = a.re * br + a.im * bi;
    let im = a.im * br - a.re * bi;
    Cdd::new(ddiv(re, d) * f, ddiv(im, d) * f)
}

/// 2^−e for the binary exponent e of `x` (finite, > 0), built from its
/// bits: a power of two near 1/x, to scale by exactly, without the
/// logarithm and power a division would otherwise cost.
fn inverse_binade(x: f64) -> f64 {
    f64::from_bits(((1023 - binade(x)) as u64) << 52)
}

/// The binary exponent of `x` (finite, > 0), clamped to ±1022.
fn binade(x: f64) -> i32 {
    (((x.to_bits() >> 52) & 0x7ff) as i32 - 1023).clamp(-1022, 1022)
}

/// M, C and K in chain order, assembled in double-double from the element
/// values: diagonals and sub-diagonals.
#[derive(Debug, Clone, Copy)]
struct Chain {
    m: ([Dd; 5], [Dd; 4]),
    c: ([Dd; 5], [Dd; 4]),
    k: ([Dd; 5], [Dd; 4]),
}

impl Chain {
    fn of(p: &Params) -> Chain {
        let (s, c) = p.theta_eq.sin_cos();
        let (s, c, l) = (dd(s), dd(c), dd(p.l));
        // The element pattern shared by C and K (model.rs, `ChainLinear::new`).
        let pattern = |e: [f64; 6]| -> ([Dd; 5], [Dd; 4]) {
            let e = e.map(dd);
            (
                [
                    e[0] + e[1],
                    e[1] + e[2],
                    e[2] + e[3],
                    e[5] + e[3] * l * l * s * s + e[4] * l * l * c * c,
                    e[4],
                ],
                [-e[1], -e[2], -(e[3] * l * s), e[4] * l * c],
            )
        };
        let a = dd(p.m3) * dd(p.lg);
        Chain {
            m: (
                [
                    dd(p.m1),
                    dd(p.m2),
                    dd(p.m3),
                    a * dd(p.lg) + dd(p.j3g),
                    dd(p.m3),
                ],
                [dd(0.0), dd(0.0), -(a * s), a * c],
            ),
            c: pattern(p.dampings()),
            k: pattern(p.stiffnesses()),
        }
    }

    /// The number of eigenvalues of (K, M) below σ: the negative pivots of
    /// the LDLᵀ factorisation of K − σM.
    fn count_below(&self, sigma: Dd) -> usize {
        let mut count = 0;
        let mut d = dd(1.0);
        for i in 0..5 {
            let a = self.k.0[i] - sigma * self.m.0[i];
            let mut scale = self.k.0[i].hi().abs() + (sigma * self.m.0[i]).hi().abs();
            d = if i == 0 {
                a
            } else {
                let b = self.k.1[i - 1] - sigma * self.m.1[i - 1];
                scale += b.hi().abs();
                a - ddiv(b * b, d)
            };
            if d.hi() == 0.0 || !d.hi().is_finite() {
                // An exactly zero pivot: step to its negative side by a
                // hair of the row's scale, as LAPACK's dstebz does (small
                // enough to keep the count, large enough that the next
                // pivot b²/d stays finite).
                d = dd(-1e-30 * scale.max(1e-250));
            }
            if d.hi() < 0.0 {
                count += 1;
            }
        }
        count
    }

    /// The (m, c, k) entries at diagonal position `i` (`diag`) or
    /// sub-diagonal position `i`.
    fn entries(&self, i: usize, diag: bool) -> (Dd, Dd, Dd) {
        let pick = |mat: &([Dd; 5], [Dd; 4])| if diag { mat.0[i] } else { mat.1[i] };
        (pick(&self.m), pick(&self.c), pick(&self.k))
    }

    /// `p'(z)/p(z)` for `p = det(z²M + zC + K)`, from [`Chain::continuant`];
    /// `None` where z is an exact root.
    fn log_derivative(&self, z: Cdd) -> Option<Cdd> {
        let (p, pp, _) = self.continuant(z);
        (p.re.hi() != 0.0 || p.im.hi() != 0.0).then(|| cdiv(pp, p))
    }

    /// `p(z)` and `p'(z)` for `p = det(z²M + zC + K)`, both times
    /// `2^shift`, by the [`continuant`] in complex double-double.
    fn continuant(&self, z: Cdd) -> (Cdd, Cdd, i32) {
        let two = dd(2.0);
        continuant(|i, diag| {
            let (m, c, k) = self.entries(i, diag);
            ((z * m + c) * z + k, z * (m * two) + c)
        })
    }

    /// The coefficients of `det(λ²M + λC + K)`, lowest power first, by the
    /// continuant of the leading principal minors (for the starting points
    /// only: their accuracy does not limit the roots').
    fn det_coefficients(&self) -> [f64; 11] {
        // Polynomials of degree ≤ 10, on the stack.
        let mul = |a: &[Dd], b: &[Dd]| -> [Dd; 11] {
            let mut out = [dd(0.0); 11];
            for (i, x) in a.iter().enumerate() {
                for (j, y) in b.iter().enumerate().take(11 - i) {
                    out[i + j] += *x * *y;
                }
            }
            out
        };
        let quad = |i: usize, diag: bool| -> [Dd; 3] {
            let (m, c, k) = self.entries(i, diag);
            [k, c, m]
        };
        // P_{k−2} and P_{k−1}, of degrees 2k − 4 and 2k − 2.
        let mut before = mul(&[dd(1.0)], &[dd(1.0)]);
        let mut current = mul(&quad(0, true), &[dd(1.0)]);
        for i in 1..5 {
            let b = quad(i - 1, false);
            let b2 = mul(&b, &b);
            let mut next = mul(&quad(i, true), &current[..2 * i + 1]);
            let sub = mul(&b2[..5], &before[..2 * i - 1]);
            for (v, w) in next.iter_mut().zip(&sub) {
                *v -= *w;
            }
            before = current;
            current = next;
        }
        current.map(|v| v.hi())
    }

    /// The pencil `z²M + zC + K` in chain order: diagonal and sub-diagonal.
    fn pencil_at(&self, z: Cdd) -> ([Cdd; 5], [Cdd; 4]) {
        let at = |i: usize, diag: bool| {
            let (m, c, k) = self.entries(i, diag);
            (z * m + c) * z + k
        };
        (
            std::array::from_fn(|i| at(i, true)),
            std::array::from_fn(|i| at(i, false)),
        )
    }
}

impl Scalar for Dd {
    const NUDGE: f64 = 1e-28;
    fn real(x: f64) -> Dd {
        dd(x)
    }
    fn quot(self, rhs: Dd) -> Dd {
        ddiv(self, rhs)
    }
    fn size(self) -> f64 {
        self.hi().abs()
    }
    fn scaled(self, f: f64) -> Dd {
        self * f
    }
}

impl Scalar for Cdd {
    const NUDGE: f64 = 1e-28;
    fn real(x: f64) -> Cdd {
        Cdd::new(dd(x), dd(0.0))
    }
    fn quot(self, rhs: Cdd) -> Cdd {
        cdiv(self, rhs)
    }
    fn size(self) -> f64 {
        self.re.hi().abs() + self.im.hi().abs()
    }
    fn scaled(self, f: f64) -> Cdd {
        Cdd::new(self.re * f, self.im * f)
    }
}

/// The continuant of a symmetric tridiagonal matrix whose entries are
/// functions of one variable: its determinant and the derivative, both
/// times `2^shift`. `entry(i, diag)` gives diagonal entry i (or
/// sub-diagonal entry i) and its derivative. The leading principal minors
/// follow `P_k = a_k P_{k−1} − b_{k−1}² P_{k−2}`; minors are never divided
/// by (a vanishing sub-chain minor costs nothing), and the recurrence,
/// homogeneous in (P, P'), is rescaled by powers of two so no minor
/// overflows or underflows.
fn continuant<T: Scalar>(entry: impl Fn(usize, bool) -> (T, T)) -> (T, T, i32) {
    // (P_{k−2}, P'_{k−2}) and (P_{k−1}, P'_{k−1}), starting from P_{−1} = 1.
    let mut before = (T::real(1.0), T::real(0.0));
    let mut current = entry(0, true);
    let mut shift = 0;
    for i in 1..5 {
        let (a, ap) = entry(i, true);
        let (b, bp) = entry(i - 1, false);
        let b2 = b * b;
        let next = (
            a * current.0 - b2 * before.0,
            ap * current.0 + a * current.1 - (b * bp * before.0).scaled(2.0) - b2 * before.1,
        );
        before = current;
        current = next;
        // Rescale all four by the same power of two (exact).
        let size = current.0.size().max(current.1.size());
        if size > 1e100 || (size < 1e-100 && size > 0.0) {
            let e = binade(size);
            shift -= e;
            let f = inverse_binade(size);
            before = (before.0.scaled(f), before.1.scaled(f));
            current = (current.0.scaled(f), current.1.scaled(f));
        }
    }
    (current.0, current.1, shift)
}

/// The null vector of the tridiagonal pencil (diagonal, sub-diagonal; chain
/// order) by inverse iteration: three solves from `start`, rescaled by
/// powers of two, still in chain order.
fn inverse_iteration<T: Scalar>(diag: [T; 5], off: [T; 4], start: &[f64; 5]) -> Option<[T; 5]> {
    let lu = ChainLu::new(diag, off).or_else(|| {
        // Exactly an eigenvalue in this arithmetic: step off it. A diagonal
        // entry that is exactly 0 (a decoupled part exactly at its own
        // root) is stepped off by its neighbours' size, or by 1 where they
        // are 0 too (as the network solver's `tree::inverse_iteration`).
        let mut shifted = diag;
        for (i, d) in shifted.iter_mut().enumerate() {
            let near = [i.checked_sub(1).map(|j| off[j]), off.get(i).copied()]
                .into_iter()
                .flatten()
                .map(|b| b.size())
                .fold(0.0, f64::max);
            let size = if d.size() > 0.0 {
                d.size()
            } else if near > 0.0 {
                near
            } else {
                1.0
            };
            *d = *d + T::real(T::NUDGE * size);
        }
        ChainLu::new(shifted, off)
    })?;
    let mut v: [T; 5] = start.map(T::real);
    for _ in 0..3 {
        let x = lu.solve(v);
        let big = x.iter().map(|w| w.size()).fold(0.0, f64::max);
        if !(big.is_finite() && big > 0.0) {
            return None;
        }
        let f = inverse_binade(big);
        v = x.map(|w| w.scaled(f));
    }
    Some(v)
}

/// The null vector of the chain's pencil `z²M + zC + K` at z by inverse
/// iteration in complex double-double, in q order. Assembled and solved in
/// double-double, the pencil keeps a soft spring's 1e-2 N/m beside a stiff
/// one's 1e12, which an f64 matrix rounds away: the shape of the soft mode
/// would be lost.
fn chain_null_vector(chain: &Chain, z: Cdd, start: &[f64; 5]) -> Option<Vector5<Complex64>> {
    let (diag, off) = chain.pencil_at(z);
    let v = inverse_iteration(diag, off, start)?;
    let mut out = Vector5::zeros();
    for i in 0..5 {
        out[CHAIN[i]] = to_c64(v[i]);
    }
    Some(out)
}

/// [`chain_null_vector`] for the undamped pencil `K − σM`, in real
/// double-double (a quarter of the complex work).
fn real_null_vector(chain: &Chain, sigma: Dd, start: &[f64; 5]) -> Option<Vector5<f64>> {
    let diag: [Dd; 5] = std::array::from_fn(|i| chain.k.0[i] - sigma * chain.m.0[i]);
    let off: [Dd; 4] = std::array::from_fn(|i| chain.k.1[i] - sigma * chain.m.1[i]);
    let v = inverse_iteration(diag, off, start)?;
    let mut out = Vector5::zeros();
    for i in 0..5 {
        out[CHAIN[i]] = v[i].hi() + v[i].lo();
    }
    Some(out)
}

/// An orthonormal basis of the pencil's null space at a cluster of `size`
/// (numerically) equal eigenvalues z, at most `size` vectors: inverse
/// iteration from independent start vectors lands each in the cluster's
/// invariant subspace, and Gram–Schmidt keeps what is new. A defective
/// eigenvalue (critical damping) gives fewer vectors than its size.
fn cluster_vectors(chain: &Chain, z: Cdd, size: usize) -> Vec<Vector5<Complex64>> {
    let mut basis: Vec<Vector5<Complex64>> = Vec::with_capacity(size);
    for start in &START_VECTORS {
        if basis.len() == size {
            break;
        }
        let Some(x) = chain_null_vector(chain, z, start) else {
            continue;
        };
        let mut w = x / Complex64::new(x.norm(), 0.0);
        for _ in 0..2 {
            for b in &basis {
                w -= b * b.dotc(&w);
            }
        }
        let n = w.norm();
        if n > 1e-6 && n.is_finite() {
            basis.push(w / Complex64::new(n, 0.0));
        }
    }
    basis
}

/// How the chain falls apart into parts that no spring (or no spring and
/// no damper) ties to the handle or the body.
///
/// The elements' stretches at q_eq are `x1` (k1), `x1 − x2` (k2),
/// `x2 − x3` (k3), `x3 − L sin θ̃ · θ3` (k4), `y3 + L cos θ̃ · θ3` (k5) and
/// `θ3` (kt3): k2 … k5 link neighbours on the path x1 – x2 – x3 – θ3 – y3
/// with nonzero gains (sin θ̃ > 0 in the ranges; cos θ̃ of an f64 angle is
/// never exactly 0), k1 grounds x1 and kt3 grounds θ3. The path has no
/// cycles, so each part without a ground moves in exactly one way, and
/// `K` has one null vector per such part.
#[derive(Debug, Clone, PartialEq)]
struct FreeParts {
    /// Null vectors of K, one per part no spring holds (q order).
    springs: Vec<Vector5<f64>>,
    /// Null vectors of both K and C: the parts no spring and no damper
    /// holds.
    both: Vec<Vector5<f64>>,
}

impl FreeParts {
    fn of(p: &Params) -> FreeParts {
        let k = p.stiffnesses();
        let c = p.dampings();
        FreeParts {
            springs: free_parts(p, |e| k[e] > 0.0),
            both: free_parts(p, |e| k[e] > 0.0 || c[e] > 0.0),
        }
    }
}

/// The null vectors of the stretches of the elements for which `present`
/// holds: one per ungrounded part of the path, in path order.
fn free_parts(p: &Params, present: impl Fn(usize) -> bool) -> Vec<Vector5<f64>> {
    use crate::physics::model::coord::{THETA3, X1, X2, X3, Y3};
    let (s, c) = p.theta_eq.sin_cos();
    // The path's nodes, and for each link (element k2..k5) the gain g with
    // which a unit motion of the left node moves the right one.
    let nodes = [X1, X2, X3, THETA3, Y3];
    let gains = [1.0, 1.0, 1.0 / (p.l * s), -p.l * c];
    let grounded = [present(0), false, false, present(5), false];
    let mut out = Vec::new();
    let mut start = 0;
    while start < nodes.len() {
        let mut end = start;
        while end + 1 < nodes.len() && present(end + 1) {
            end += 1;
        }
        if !(start..=end).any(|i| grounded[i]) {
            let mut v = Vector5::zeros();
            let mut value = 1.0;
            for i in start..=end {
                if i > start {
                    value *= gains[i - 1];
                }
                v[nodes[i]] = value;
            }
            out.push(v);
        }
        start = end + 1;
    }
    out
}

/// Bound on the bracketing steps (each a factor 1e3).
const BRACKET_STEPS: usize = 250;
/// Bound on the bisection steps per eigenvalue: geometric halvings of the
/// exponent (about 10) and then of the value (about 60) to 1e-17.
const BISECTION_STEPS: usize = 400;
/// Relative width at which a bisection stops: below f64's resolution.
const BISECTION_REL: f64 = 2e-17;

/// The positive eigenvalues σ = ω² of (K, M), ascending, `5 − rigid` of
/// them, each to about 1e-17 of itself.
fn undamped_eigenvalues(chain: &Chain, rigid: usize) -> Result<Vec<f64>, ModalError> {
    // A first guess of the top: the largest diagonal ratio.
    let guess = (0..5)
        .map(|i| chain.k.0[i].hi() / chain.m.0[i].hi())
        .fold(1.0, f64::max);
    bisect_eigenvalues(|sigma| chain.count_below(sigma), DOF, guess, rigid)
}

/// The positive eigenvalues σ = ω² of a pencil of `dof` coordinates whose
/// Sturm count (eigenvalues below σ) is `count_below`, ascending,
/// `dof − rigid` of them, each to about 1e-17 of itself, by bisection from
/// `guess` (an estimate of the largest).
fn bisect_eigenvalues(
    count_below: impl Fn(Dd) -> usize,
    dof: usize,
    guess: f64,
    rigid: usize,
) -> Result<Vec<f64>, ModalError> {
    // Evaluated points (σ, count below σ), to bracket each eigenvalue.
    let mut seen: Vec<(Dd, usize)> = Vec::new();
    let eval = |sigma: Dd, seen: &mut Vec<(Dd, usize)>| -> usize {
        let n = count_below(sigma);
        seen.push((sigma, n));
        n
    };
    let mut hi = dd(guess);
    let mut steps = 0;
    while eval(hi, &mut seen) < dof {
        hi *= dd(1e3);
        steps += 1;
        if steps > BRACKET_STEPS || !hi.hi().is_finite() {
            return Err(ModalError::Bracket {
                found: count_below(hi),
                expected: dof,
                sigma: hi.hi(),
            });
        }
    }
    let mut lo = hi;
    steps = 0;
    while eval(lo, &mut seen) > rigid {
        lo /= dd(1e3);
        steps += 1;
        if steps > BRACKET_STEPS || lo.hi() < 1e-290 {
            return Err(ModalError::Bracket {
                found: dof - count_below(lo),
                expected: dof - rigid,
                sigma: lo.hi(),
            });
        }
    }
    let mut out = Vec::with_capacity(dof - rigid);
    for j in rigid..dof {
        // The j-th eigenvalue (0-based) is the smallest σ with count > j.
        let mut a = seen
            .iter()
            .filter(|(_, n)| *n <= j)
            .map(|(s, _)| *s)
            .fold(lo, |x, y| if y > x { y } else { x });
        let mut b = seen
            .iter()
            .filter(|(_, n)| *n > j)
            .map(|(s, _)| *s)
            .fold(hi, |x, y| if y < x { y } else { x });
        let mut steps = 0;
        while (b - a).hi() > BISECTION_REL * b.hi() {
            steps += 1;
            if steps > BISECTION_STEPS {
                return Err(ModalError::Bracket {
                    found: j,
                    expected: dof,
                    sigma: b.hi(),
                });
            }
            let ratio = (b / a).hi();
            let mid = if ratio > 4.0 {
                // Geometric: halve the exponent range.
                dd((a.hi().ln() + b.hi().ln()).mul_add(0.5, 0.0).exp())
            } else {
                (a + b) * 0.5
            };
            let mid = if mid > a && mid < b {
                mid
            } else {
                (a + b) * 0.5
            };
            if eval(mid, &mut seen) > j {
                b = mid;
            } else {
                a = mid;
            }
        }
        out.push(((a + b) * 0.5).hi());
    }
    Ok(out)
}

/// The undamped modes of either solver, ascending: ω = 0 once per part no
/// spring holds (`rigid`, their shapes, M-orthonormalised in turn), then
/// one per σ of `sigmas` (nonzero, ascending) with the shape
/// `shape_at(ω², cluster, against)` finds: the null vector of K − ω²M
/// from the start vector after the `cluster` ones that gave the equal σ
/// before it, M-orthonormalised against `against`.
fn undamped_modes_at<D: Dim>(
    m: &OMatrix<f64, D, D>,
    rigid: &[OVector<f64, D>],
    sigmas: &[f64],
    mut shape_at: impl FnMut(Dd, usize, &[OVector<f64, D>]) -> Option<OVector<f64, D>>,
) -> Result<Vec<UndampedMode<OVector<f64, D>>>, ModalError>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let mut shapes: Vec<OVector<f64, D>> = Vec::with_capacity(rigid.len());
    for v in rigid {
        shapes.push(
            m_orthonormal(m, v.clone(), &shapes).ok_or(ModalError::Shape {
                lambda: Complex64::new(0.0, 0.0),
            })?,
        );
    }
    let mut modes: Vec<UndampedMode<OVector<f64, D>>> = shapes
        .into_iter()
        .map(|v| UndampedMode {
            omega_rad_s: 0.0,
            freq_hz: 0.0,
            shape: sign_fixed(v),
            rigid_body: true,
        })
        .collect();
    // Each shape is M-orthogonalised against those of nearby frequencies
    // (within NEAR_REL): a cluster (repeated frequency) needs it to be a
    // basis at all, and close frequencies leave their computed shapes
    // ε/gap apart from orthogonal. Well separated shapes are left alone:
    // projecting a stiff mode out of a soft one in f64 would put ε times
    // the stiff mode's forces into the soft one's residual.
    let mut cluster = 0;
    let mut near: Vec<(f64, OVector<f64, D>)> = Vec::new();
    for (j, &sigma) in sigmas.iter().enumerate() {
        let omega = sigma.sqrt();
        let repeated = j > 0 && (sigma - sigmas[j - 1]).abs() <= CLUSTER_REL * sigma;
        if !repeated {
            cluster = 0;
        }
        near.retain(|(s, _)| (sigma - s).abs() <= NEAR_REL * sigma);
        let against: Vec<OVector<f64, D>> = near.iter().map(|(_, v)| v.clone()).collect();
        // The shift ω² of the f64 ω, exact in double-double.
        let shift = dd(omega) * dd(omega);
        let shape = shape_at(shift, cluster, &against).ok_or(ModalError::Shape {
            lambda: Complex64::new(0.0, omega),
        })?;
        cluster += 1;
        near.push((sigma, shape.clone()));
        modes.push(UndampedMode {
            omega_rad_s: omega,
            freq_hz: omega / std::f64::consts::TAU,
            shape: sign_fixed(shape),
            rigid_body: false,
        });
    }
    Ok(modes)
}

/// Frequencies (σ = ω²) closer than this, relative, have their shapes
/// M-orthogonalised against each other.
const NEAR_REL: f64 = 1e-4;

/// Eigenvalues closer than this (relative) are one repeated eigenvalue for
/// the shapes: far above the 1e-16 that a double root comes out to, far
/// below any frequency separation an analysis can mean.
const CLUSTER_REL: f64 = 1e-9;

/// Start vectors for inverse iteration: generic (not orthogonal to any
/// mode of this model), and independent, for the shapes of a cluster.
const START_VECTORS: [[f64; 5]; 5] = [
    [1.0, 0.87, 0.74, 0.61, 0.48],
    [0.3, -0.9, 0.45, 0.8, -0.6],
    [-0.7, 0.2, 0.9, -0.4, 0.65],
    [0.5, 0.6, -0.8, 0.35, 0.9],
    [0.9, -0.3, -0.2, -0.95, 0.4],
];

/// `v` less its M-projection on the (M-orthonormal) `basis`.
fn project_out<D: Dim>(
    m: &OMatrix<f64, D, D>,
    mut v: OVector<f64, D>,
    basis: &[OVector<f64, D>],
) -> OVector<f64, D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    for b in basis {
        let c = b.dot(&(m * &v));
        v -= b * c;
    }
    v
}

/// `v` M-orthogonalised against `basis` and M-normalised; `None` where
/// little of it is left (it lay in the span of `basis`).
fn m_orthonormal<D: Dim>(
    m: &OMatrix<f64, D, D>,
    v: OVector<f64, D>,
    basis: &[OVector<f64, D>],
) -> Option<OVector<f64, D>>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let before = v.dot(&(m * &v)).sqrt();
    let mut w = project_out(m, v, basis);
    w = project_out(m, w, basis);
    let n2 = w.dot(&(m * &w));
    if !(n2.is_finite() && n2 > 0.0) || n2.sqrt() < 1e-6 * before {
        return None;
    }
    Some(w / n2.sqrt())
}

/// Shape components below this fraction of the largest are rounding noise
/// of the double-double inverse iteration and are set to zero. It must
/// stay far below 1e-12: where stiffnesses are 1e12 apart a component of
/// 1e-12 of the largest carries as much force as the largest one.
const NOISE_REL: f64 = 1e-28;

/// Largest component positive; rounding noise set to zero.
fn sign_fixed<D: Dim>(mut shape: OVector<f64, D>) -> OVector<f64, D>
where
    DefaultAllocator: Allocator<D>,
{
    let k = dominant(shape.iter().map(|x| x.abs()));
    let noise = NOISE_REL * shape[k].abs();
    shape
        .iter_mut()
        .filter(|x| x.abs() < noise)
        .for_each(|x| *x = 0.0);
    if shape[k] < 0.0 {
        shape = -shape;
    }
    shape
}

/// Index of the largest magnitude, the first one among near-equals so that
/// ties (symmetric shapes) are broken the same way every run.
fn dominant(mags: impl Iterator<Item = f64> + Clone) -> usize {
    let max = mags.clone().fold(0.0, f64::max);
    mags.into_iter()
        .position(|m| m >= max * (1.0 - 1e-9))
        .unwrap_or(0)
}

/// Bound on the Aberth sweeps. Simple roots converge in 5–15 from the
/// Newton-polygon start, a double root in about 60.
const ABERTH_SWEEPS: usize = 400;
/// Relative correction at which a root has converged (double-double
/// resolution is about 1e-32).
const ABERTH_DONE: f64 = 1e-29;
/// A root whose correction no longer shrinks, below this, has reached the
/// accuracy that its multiplicity and conditioning allow (a double root
/// stalls near 1e-16; an ill-conditioned simple root of an arm with
/// stiffnesses 1e14 apart near 1e-12; the slow root of a damper-held free
/// part 1e17 below the largest near 1e-8).
const ABERTH_STALL: f64 = 1e-6;
/// Roots still moving by less than this when the sweeps run out are taken
/// as the evaluation lets them be: the slow root of a damper-held free
/// part 1e25 below the largest wanders near 1e-4 (see the module doc).
const ABERTH_ACCEPT: f64 = 1e-3;
/// Relative size of Im λ under which a root is real: a double real root
/// (critical damping) splits by about 1e-16 relative; a pair this close to
/// the real axis (ζ > 1 − 5e-25) is critically damped.
const REAL_REL: f64 = 1e-12;

/// The nonzero roots of `det(λ²M + λC + K)`, `10 − zeros` of them, by the
/// Ehrlich–Aberth iteration in complex double-double.
fn damped_roots(chain: &Chain, zeros: usize) -> Result<Vec<Complex64>, ModalError> {
    aberth_roots(
        |z| chain.log_derivative(z),
        &chain.det_coefficients(),
        zeros,
    )
}

/// The nonzero roots of a real polynomial whose coefficients (lowest power
/// first, for the starting points) are `coeffs` and whose logarithmic
/// derivative is `log_derivative`, with a root of multiplicity `zeros` at
/// 0, by the Ehrlich–Aberth iteration in complex double-double.
fn aberth_roots(
    log_derivative: impl Fn(Cdd) -> Option<Cdd>,
    coeffs: &[f64],
    zeros: usize,
) -> Result<Vec<Complex64>, ModalError> {
    let degree = coeffs.len() - 1;
    if degree == zeros {
        return Ok(Vec::new());
    }
    let start = newton_polygon_start(&coeffs[zeros..=degree]);
    aberth_from(log_derivative, &start, zeros)
}

/// [`aberth_roots`] from the approximations `start` (one per nonzero
/// root, pairwise distinct): the same iteration and stopping rule.
fn aberth_from(
    log_derivative: impl Fn(Cdd) -> Option<Cdd>,
    start: &[Complex64],
    zeros: usize,
) -> Result<Vec<Complex64>, ModalError> {
    let n = start.len();
    let mut z: Vec<Cdd> = start.iter().map(|w| Cdd::new(dd(w.re), dd(w.im))).collect();
    let mut done = vec![false; n];
    let mut last = vec![f64::INFINITY; n];
    let one = Cdd::new(dd(1.0), dd(0.0));
    let r = dd(zeros as f64);
    let mut worst = f64::INFINITY;
    for sweep in 0..ABERTH_SWEEPS {
        worst = 0.0;
        for i in 0..n {
            if done[i] {
                continue;
            }
            let zi = z[i];
            let Some(mut ld) = log_derivative(zi) else {
                done[i] = true;
                continue;
            };
            if zeros > 0 {
                ld -= cdiv(Cdd::new(r, dd(0.0)), zi);
            }
            if ld.re.hi() == 0.0 && ld.im.hi() == 0.0 {
                // A critical point of p: nudge the approximation.
                z[i] = zi * Cdd::new(dd(1.0 + 1e-9), dd(1e-9));
                continue;
            }
            let newton = cdiv(one, ld);
            let mut repel = Cdd::new(dd(0.0), dd(0.0));
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    repel += cdiv(one, zi - *zj);
                }
            }
            let w = cdiv(newton, one - newton * repel);
            let next = zi - w;
            if !(next.re.hi().is_finite() && next.im.hi().is_finite()) {
                z[i] = zi * Cdd::new(dd(1.0 + 1e-6), dd(1e-6));
                worst = f64::INFINITY;
                continue;
            }
            z[i] = next;
            let rel = cnorm(w) / cnorm(next).max(f64::MIN_POSITIVE);
            // Linear convergence (a double root halves its error each
            // sweep) is progress; a correction that no longer shrinks is
            // the evaluation's noise.
            let stalled = sweep > 3 && rel < ABERTH_STALL && rel > 0.9 * last[i];
            if rel < ABERTH_DONE || stalled {
                done[i] = true;
            } else {
                worst = worst.max(rel);
            }
            last[i] = rel;
        }
        if done.iter().all(|d| *d) {
            return Ok(z.iter().map(|w| to_c64(*w)).collect());
        }
    }
    // Roots still moving at the bound, but by little, are as good as the
    // evaluation lets them be.
    if worst < ABERTH_ACCEPT {
        return Ok(z.iter().map(|w| to_c64(*w)).collect());
    }
    Err(ModalError::NotConverged {
        iterations: ABERTH_SWEEPS,
        correction: worst,
    })
}

/// The nearest complex f64.
fn to_c64(z: Cdd) -> Complex64 {
    Complex64::new(z.re.hi() + z.re.lo(), z.im.hi() + z.im.lo())
}

fn cnorm(z: Cdd) -> f64 {
    z.re.hi().hypot(z.im.hi())
}

/// Aberth's starting points (Bini 1996): for each edge of the upper convex
/// hull of the points (j, log |a_j|), as many points as the edge is long, on
/// a circle whose radius is the geometric mean of the roots that edge
/// stands for; rotated off the real axis so that no start is real or
/// symmetric with another.
fn newton_polygon_start(coeffs: &[f64]) -> Vec<Complex64> {
    let n = coeffs.len() - 1;
    let pts: Vec<(usize, f64)> = coeffs
        .iter()
        .enumerate()
        .filter(|(_, a)| a.abs() > 0.0 && a.is_finite())
        .map(|(j, a)| (j, a.abs().ln()))
        .collect();
    // Upper hull by Andrew's monotone chain.
    let mut hull: Vec<(usize, f64)> = Vec::new();
    for &p in &pts {
        while hull.len() >= 2 {
            let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            let cross =
                (b.0 as f64 - a.0 as f64) * (p.1 - a.1) - (b.1 - a.1) * (p.0 as f64 - a.0 as f64);
            if cross >= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(p);
    }
    let mut out = Vec::with_capacity(n);
    for w in hull.windows(2) {
        let ((j0, l0), (j1, l1)) = (w[0], w[1]);
        let m = j1 - j0;
        let radius = ((l0 - l1) / m as f64).exp();
        for k in 0..m {
            let angle = std::f64::consts::TAU * (k as f64 / m as f64 + j0 as f64 / n as f64) + 0.4;
            out.push(Complex64::from_polar(radius, angle));
        }
    }
    // Coefficients lost to rounding at either end (never for a valid
    // model: det M > 0 and the lowest kept coefficient is nonzero) still
    // leave n starts.
    while out.len() < n {
        let k = out.len();
        out.push(Complex64::from_polar(1.0, 0.4 + k as f64));
    }
    out
}

/// The damped modes of either solver, ascending in |λ|: λ = 0 once per
/// part no spring holds and a second time (a double root, defective: the
/// same shape) per part no damper holds either (`rigid`, their real
/// shapes), then the distinct nonzero roots `lambdas`, each cluster of
/// equal ones with the shapes of its null space that `vectors_at(centre,
/// size)` finds (a defective eigenvalue, critical damping, has fewer
/// shapes than its multiplicity: its entries share the shape it has).
fn damped_modes_at<'a, D: Dim>(
    rigid: impl Iterator<Item = &'a OVector<f64, D>>,
    lambdas: &[Complex64],
    mut vectors_at: impl FnMut(Complex64, usize) -> Vec<OVector<Complex64, D>>,
) -> Result<Vec<DampedMode<OVector<Complex64, D>>>, ModalError>
where
    DefaultAllocator: Allocator<D>,
{
    let mut modes = Vec::with_capacity(2 * lambdas.len());
    for v in rigid {
        modes.push(DampedMode {
            lambda: Complex64::new(0.0, 0.0),
            omega_n_rad_s: 0.0,
            zeta: None,
            overdamped: false,
            rigid_body: true,
            shape: phase_fixed(v.map(|x| Complex64::new(x, 0.0))),
        });
    }
    let mut i = 0;
    while i < lambdas.len() {
        // A cluster of equal eigenvalues shares a null space.
        let near = |a: Complex64, b: Complex64| (a - b).norm() <= CLUSTER_REL * a.norm();
        let mut j = i + 1;
        while j < lambdas.len() && near(lambdas[i], lambdas[j]) {
            j += 1;
        }
        let size = j - i;
        let centre = lambdas[i..j].iter().sum::<Complex64>() / size as f64;
        let vectors = vectors_at(centre, size);
        if vectors.is_empty() {
            return Err(ModalError::Shape { lambda: centre });
        }
        for k in 0..size {
            let v = vectors[k.min(vectors.len() - 1)].clone();
            modes.push(damped_mode(lambdas[i + k], v));
        }
        i = j;
    }
    modes.sort_by(|a, b| {
        a.omega_n_rad_s
            .total_cmp(&b.omega_n_rad_s)
            .then(a.lambda.re.total_cmp(&b.lambda.re))
    });
    Ok(modes)
}

/// The roots within `rel` of the real axis (made real), those above it,
/// and the number below.
fn split_real(roots: &[Complex64], rel: f64) -> (Vec<Complex64>, Vec<Complex64>, usize) {
    let mut upper = Vec::new();
    let mut lower = 0;
    let mut real = Vec::new();
    for &z in roots {
        if z.im.abs() <= rel * z.norm() {
            real.push(Complex64::new(z.re, 0.0));
        } else if z.im > 0.0 {
            upper.push(z);
        } else {
            lower += 1;
        }
    }
    (real, upper, lower)
}

/// The damped eigenvalues of the roots of `det(λ²M + λC + K)`: each real
/// root and one of each conjugate pair (Im λ > 0), ascending in |λ|.
/// `undamped` where the model has no damper.
fn distinct_roots(roots: Vec<Complex64>, undamped: bool) -> Result<Vec<Complex64>, ModalError> {
    // C is positive semidefinite, so no root lies right of the imaginary
    // axis, and without any damper every root lies on it: a real part that
    // the iteration's noise put on the wrong side is moved back.
    let roots: Vec<Complex64> = roots
        .into_iter()
        .map(|z| {
            let re = if undamped { 0.0 } else { z.re.min(0.0) };
            Complex64::new(re, z.im)
        })
        .collect();
    // Real roots, and one of each conjugate pair. A cluster of m nearly
    // equal real roots (identical overdamped branches of a network)
    // converges only to about (1e-32)^(1/m) of itself, and the iteration
    // accepts such roots once their corrections stall below ABERTH_STALL:
    // where the roots within REAL_REL of the axis leave the others
    // unpaired, those within ABERTH_STALL are taken as real instead.
    let (mut lambdas, mut upper, mut lower) = split_real(&roots, REAL_REL);
    if upper.len() != lower {
        (lambdas, upper, lower) = split_real(&roots, ABERTH_STALL);
    }
    if upper.len() != lower {
        return Err(ModalError::Pairing {
            upper: upper.len(),
            lower,
        });
    }
    lambdas.extend(upper);
    lambdas.sort_by(|a, b| {
        a.norm_sqr()
            .total_cmp(&b.norm_sqr())
            .then(a.re.total_cmp(&b.re))
    });
    Ok(lambdas)
}

fn pencil(lin: &ChainLinear, lambda: Complex64) -> Matrix5<Complex64> {
    let cast = |m: &Matrix5<f64>| m.map(|x| Complex64::new(x, 0.0));
    cast(&lin.m) * (lambda * lambda) + cast(&lin.c) * lambda + cast(&lin.k)
}

/// Relative singular value under which a direction counts as part of the
/// pencil's null space: above the error that a λ good to ~1e-16 leaves, far
/// below any genuine singular value of a 5x5 pencil of this model.
const NULL_REL: f64 = 1e-8;

/// A basis of P(λ)'s (near) null space: the right singular vectors with the
/// smallest singular values, at least one and at most `count`.
fn null_vectors(lin: &ChainLinear, lambda: Complex64, count: usize) -> Vec<Vector5<Complex64>> {
    let p = pencil(lin, lambda);
    let svd = p.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return Vec::new();
    };
    let sv = &svd.singular_values;
    let mut order: Vec<usize> = (0..DOF).collect();
    order.sort_by(|&a, &b| sv[a].total_cmp(&sv[b]));
    let tol = NULL_REL * sv.max();
    let dim = order.iter().filter(|&&k| sv[k] <= tol).count();
    order
        .into_iter()
        .take(dim.clamp(1, count.clamp(1, DOF)))
        .map(|k| v_t.row(k).adjoint())
        .filter(|v: &Vector5<Complex64>| v.iter().all(|z| z.re.is_finite() && z.im.is_finite()))
        .collect()
}

fn damped_mode<D: Dim>(
    lambda: Complex64,
    shape: OVector<Complex64, D>,
) -> DampedMode<OVector<Complex64, D>>
where
    DefaultAllocator: Allocator<D>,
{
    let overdamped = lambda.im == 0.0;
    let omega_n = lambda.norm();
    DampedMode {
        lambda,
        omega_n_rad_s: omega_n,
        zeta: (!overdamped).then(|| -lambda.re / omega_n),
        overdamped,
        rigid_body: false,
        shape: phase_fixed(shape),
    }
}

/// Unit 2-norm, largest component rotated onto the positive real axis.
fn phase_fixed<D: Dim>(v: OVector<Complex64, D>) -> OVector<Complex64, D>
where
    DefaultAllocator: Allocator<D>,
{
    let norm = v.norm();
    if norm == 0.0 {
        return v;
    }
    let v = v / Complex64::new(norm, 0.0);
    // Squared magnitudes rank the same and need no square root.
    let k = dominant(v.iter().map(|z| z.norm_sqr()));
    let phase = v[k] / v[k].norm();
    let noise = NOISE_REL * v[k].norm();
    let clean = |x: f64| if x.abs() < noise { 0.0 } else { x };
    let mut out = v.map(|z| {
        let z = z / phase;
        Complex64::new(clean(z.re), clean(z.im))
    });
    out[k] = Complex64::new(out[k].norm(), 0.0);
    out
}

/// Modal assurance criterion between a real and a complex shape,
/// unweighted: |φᵀψ̄|² / (φᵀφ · ψᴴψ). Tables use [`chain_mass_mac`]; this one
/// is for shapes of the same coordinate scaling (tests).
pub fn mac_real_complex(phi: &Vector5<f64>, psi: &Vector5<Complex64>) -> f64 {
    let phi_c = phi.map(|x| Complex64::new(x, 0.0));
    mac_complex(&phi_c, psi)
}

/// Unweighted modal assurance criterion between two complex shapes.
pub fn mac_complex(a: &Vector5<Complex64>, b: &Vector5<Complex64>) -> f64 {
    let num = a.dotc(b).norm_sqr();
    let den = a.norm_squared() * b.norm_squared();
    if den == 0.0 { 0.0 } else { num / den }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::model::Model;
    use crate::physics::params::{ParamKey, Params};

    fn lin_of(edit: impl FnOnce(&mut crate::physics::params::ParamValues)) -> ChainLinear {
        let mut v = Params::preset("report").expect("report").values();
        edit(&mut v);
        Model::new(Params::new(v).expect("valid")).linearise()
    }

    fn assert_modes_sound(lin: &ChainLinear) {
        let modes = ChainModes::of(lin).expect("solves");
        assert_eq!(modes.undamped.len(), 5);
        for (r, m) in modes.undamped.iter().enumerate() {
            assert!(m.omega_rad_s.is_finite() && m.omega_rad_s >= 0.0);
            let res = lin.k * m.shape - lin.m * m.shape * m.omega_rad_s.powi(2);
            assert!(res.norm() < 1e-8 * (1.0 + lin.k.norm()), "mode {r}: {res}");
            for (s, n) in modes.undamped.iter().enumerate() {
                let g = m.shape.dot(&(lin.m * n.shape));
                let expect = if r == s { 1.0 } else { 0.0 };
                assert!((g - expect).abs() < 1e-10, "phiᵀMphi [{r},{s}] = {g}");
            }
        }
        let count: usize = modes
            .damped
            .iter()
            .map(|d| if d.is_real() { 1 } else { 2 })
            .sum();
        assert_eq!(count, 10, "{:?}", modes.damped);
        for d in &modes.damped {
            assert!(d.lambda.re.is_finite() && d.lambda.im.is_finite());
            assert!(d.omega_n_rad_s.is_finite());
            if let Some(z) = d.zeta {
                assert!(z.is_finite());
            }
            assert!((d.shape.norm() - 1.0).abs() < 1e-12);
            let res = pencil(lin, d.lambda) * d.shape;
            let scale = pencil(lin, d.lambda).norm().max(lin.k.norm());
            assert!(
                res.norm() < 1e-9 * scale,
                "λ {}: residual {}",
                d.lambda,
                res.norm()
            );
        }
    }

    #[test]
    fn inverse_binade_is_the_power_of_two_below_one_over_x() {
        for x in [
            1.0,
            1.5,
            3.0,
            1e-300,
            7e250,
            f64::MIN_POSITIVE / 8.0,
            f64::MAX,
        ] {
            let f = inverse_binade(x);
            assert_eq!(f.to_bits() & ((1 << 52) - 1), 0, "{x}: a power of two");
            // x·f in [1, 2); below 4 for f64::MAX (the exponent clamped so
            // that f stays normal), unchecked for a subnormal x.
            let y = x * f;
            assert!((1.0..4.0).contains(&y) || x < f64::MIN_POSITIVE, "{x}: {y}");
        }
    }

    #[test]
    fn a_part_exactly_at_its_own_frequency_gets_its_shape() {
        // The palm cut off from the forearm (k2 = c2 = 0) on k1 = 1 N/m at
        // 1 kg: ω = 1 exactly, so K − σM has a row that is exactly 0 at the
        // computed σ; the inverse iteration steps off it by 1e-28 (it once
        // stepped by 1e-28 of the zero entry, and found no shape).
        let lin = lin_of(|v| {
            v.set(ParamKey::M1, 1.0);
            v.set(ParamKey::K1, 1.0);
            v.set(ParamKey::K2, 0.0);
            v.set(ParamKey::C2, 0.0);
        });
        assert_modes_sound(&lin);
        let modes = ChainModes::of(&lin).expect("solves");
        assert!(
            modes
                .undamped
                .iter()
                .any(|m| (m.omega_rad_s - 1.0).abs() < 1e-15)
        );
    }

    #[test]
    fn rigid_body_modes_have_zero_frequency() {
        let lin = lin_of(|v| {
            v.set(ParamKey::K4, 0.0);
            v.set(ParamKey::K5, 0.0);
            v.set(ParamKey::Kt3, 0.0);
        });
        let modes = ChainModes::of(&lin).expect("solves");
        assert!(modes.undamped[0].rigid_body && modes.undamped[1].rigid_body);
        assert_eq!(modes.undamped[0].omega_rad_s, 0.0);
        assert!(!modes.undamped[2].rigid_body);
        assert_modes_sound(&lin);
    }

    #[test]
    fn rigid_body_without_damping_is_a_double_zero() {
        let lin = lin_of(|v| {
            for k in [ParamKey::K4, ParamKey::K5, ParamKey::Kt3] {
                v.set(k, 0.0);
            }
            for k in ParamKey::DAMPINGS {
                v.set(k, 0.0);
            }
        });
        assert_modes_sound(&lin);
        let zeros = ChainModes::of(&lin)
            .expect("solves")
            .damped
            .iter()
            .filter(|d| d.lambda.norm() < 1e-6)
            .count();
        assert_eq!(zeros, 4, "two rigid-body modes, each a double zero");
    }

    #[test]
    fn zero_damping_gives_imaginary_eigenvalues() {
        let lin = lin_of(|v| {
            for k in ParamKey::DAMPINGS {
                v.set(k, 0.0);
            }
        });
        assert_modes_sound(&lin);
        let modes = ChainModes::of(&lin).expect("solves");
        for (d, u) in modes.damped.iter().zip(&modes.undamped) {
            assert!(d.lambda.re.abs() < 1e-9 * u.omega_rad_s);
            assert!((d.lambda.im - u.omega_rad_s).abs() < 1e-9 * u.omega_rad_s);
            assert_eq!(d.zeta.map(|z| z.abs() < 1e-12), Some(true));
        }
    }

    #[test]
    fn heavy_damping_gives_real_eigenvalues() {
        let lin = lin_of(|v| {
            v.set(ParamKey::C3, 2.0e5);
            v.set(ParamKey::C5, 5.0e4);
        });
        assert_modes_sound(&lin);
        let modes = ChainModes::of(&lin).expect("solves");
        assert!(modes.damped.iter().any(|d| d.overdamped));
        for d in modes.damped.iter().filter(|d| d.overdamped) {
            assert_eq!(d.zeta, None);
            assert_eq!(d.lambda.im, 0.0);
            assert!(d.lambda.re < 0.0);
        }
    }

    #[test]
    fn critical_damping_gives_a_double_real_root() {
        // y3 decouples at θ̃ = π/2: m3 y'' + c5 y' + k5 y = 0, critical at
        // c5 = 2√(k5 m3), with the double root λ = −√(k5/m3).
        let lin = lin_of(|v| v.set(ParamKey::C5, 2.0 * (40225.0f64 * 2.1).sqrt()));
        assert_modes_sound(&lin);
        let root = -(40225.0f64 / 2.1).sqrt();
        let hits: Vec<_> = ChainModes::of(&lin)
            .expect("solves")
            .damped
            .into_iter()
            .filter(|d| (d.lambda.re - root).abs() < 1e-5 * root.abs())
            .collect();
        assert_eq!(hits.len(), 2, "{hits:?}");
        assert!(hits.iter().all(|d| d.overdamped && d.zeta.is_none()));
    }

    #[test]
    fn repeated_frequencies_get_independent_shapes() {
        // y3 decouples at θ̃ = π/2 with ω² = k5/m3; tune k5 onto another mode.
        let base = ChainModes::of(&lin_of(|_| {})).expect("solves");
        let target = base.undamped[2].omega_rad_s;
        for damped in [false, true] {
            let lin = lin_of(|v| {
                v.set(ParamKey::K5, target * target * 2.1);
                if !damped {
                    for k in ParamKey::DAMPINGS {
                        v.set(k, 0.0);
                    }
                }
            });
            assert_modes_sound(&lin);
            let modes = ChainModes::of(&lin).expect("solves");
            let (a, b) = (modes.undamped[1], modes.undamped[2]);
            assert!((a.omega_rad_s - b.omega_rad_s).abs() < 1e-6 * b.omega_rad_s);
            if !damped {
                let (x, y) = (modes.damped[1], modes.damped[2]);
                assert!((x.lambda - y.lambda).norm() < 1e-6 * b.omega_rad_s);
                assert!(
                    mac_complex(&x.shape, &y.shape) < 1e-6,
                    "shapes must be independent"
                );
            }
        }
    }

    #[test]
    fn mac_is_one_on_itself_and_symmetric_bounds() {
        let lin = lin_of(|_| {});
        let modes = ChainModes::of(&lin).expect("solves");
        let mac = modes.mac(&lin.m);
        for v in mac.iter() {
            assert!((-1e-12..=1.0 + 1e-12).contains(v));
        }
        // The y3 mode is pure y3 in both analyses.
        assert!((mac[(1, 1)] - 1.0).abs() < 1e-12);
        let u = &modes.undamped[0].shape;
        assert!(
            (mac_real_complex(u, &u.map(|x| Complex64::new(0.0, 2.0 * x))) - 1.0).abs() < 1e-12
        );
    }
}
