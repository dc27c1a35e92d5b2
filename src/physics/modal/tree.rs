//! Modal analysis of any network ([`crate::physics::network`]) with the
//! seed's guarantees: every eigenvalue accurate relative to itself,
//! rigid-body modes from the structure, every iteration bounded.
//!
//! A network's free coordinates form a forest (the model's rules refuse
//! loops): two coordinates are coupled in M, C or K only where an element
//! joins their nodes or a link couples its own coordinates. Eliminated
//! leaves first (a post-order of each tree), the pencil's LDLᵀ has no
//! fill-in, exactly as the seed's tridiagonal chain (a path) has none, so
//! the seed's methods carry over unchanged:
//!
//! - M, C and K are assembled in double-double from the element values;
//! - undamped: Sturm-count bisection, the count the negative pivots of
//!   `K − σM` eliminated leaves first, each pivot `d_v = a_v − Σ b_c²/d_c`
//!   over v's children c;
//! - damped: Ehrlich–Aberth on `det(λ²M + λC + K)`, the determinant and
//!   its derivative by the tree's continuant (for each subtree, its
//!   determinant P and the product Q of its children's; no division,
//!   rescaled by powers of two), started on the Newton polygon's circles;
//! - rigid-body modes from the springs' structure, one per part of the
//!   forest that no spring ties to the handle or the body;
//! - shapes by inverse iteration in double-double (dense LU with partial
//!   pivoting, which on a chain is the seed's pivoted chain solve), an SVD
//!   null space where it fails.
//!
//! As for the seed, the eigenvalues are first *found* in f64 and then
//! made good in double-double: each σ from a symmetric f64 eigensolver,
//! refined by Newton steps on det(K − σM) and proven by two Sturm counts
//! bracketing it to the bisection's own width (the seed's
//! `fast::prove_sigmas`; bisection where the proof fails); the damped
//! roots by Aberth in complex f64 (first on the determinant's f64
//! coefficients by Horner's rule, then through the tree's continuant in
//! f64), proven to disjoint discs (p in double-double, p' in f64, each
//! with a bound on its rounding), else polished by the double-double
//! iteration from there to the same stopping rule as from the Newton
//! polygon (which is the start where the f64 iteration does not settle).

use nalgebra::{DMatrix, DVector};
use num_complex::{Complex, Complex64};

use super::fast::{Bounded, aberth_f64, prove_roots, prove_sigmas};
use super::{
    Cdd, DampedMode, Dd, ModalError, Modes, NULL_REL, Scalar, UndampedMode, aberth_from,
    aberth_roots, binade, bisect_eigenvalues, cdiv, cnorm, damped_modes_at, dd, ddiv,
    distinct_roots, inverse_binade, m_orthonormal, to_c64, undamped_modes_at,
};
use crate::physics::network::MAX_DOF;
use crate::physics::network::linear::{Linear, post_order};

/// Both analyses of a linearised network: the one modal entry point.
/// The seed arm ([`Network::as_seed`](crate::physics::network::Network::as_seed):
/// two bodies and a link in a path) runs on its own chain solver, which
/// is faster there and gives the seed's digits; every other network on
/// the tree's.
pub fn network_modes(lin: &Linear) -> Result<Modes, ModalError> {
    match lin.network.as_seed_at() {
        Some((p, at)) => chain_modes(&p, at),
        None => tree_modes(lin),
    }
}

/// The seed arm's modes by its chain solver, each shape's entries moved
/// to the network's coordinates (`at[i]`: where seed coordinate i sits).
fn chain_modes(p: &crate::physics::params::Params, at: [usize; 5]) -> Result<Modes, ModalError> {
    let seed = super::ChainModes::of(&crate::physics::model::Model::new(*p).linearise())?;
    // Seed coordinate i's entry at the network's coordinate at[i].
    fn moved<T: nalgebra::Scalar + Copy>(shape: &[T], at: [usize; 5]) -> DVector<T> {
        DVector::from_fn(5, |j, _| {
            shape[at.iter().position(|&k| k == j).unwrap_or(j)]
        })
    }
    Ok(Modes {
        undamped: (seed.undamped.iter())
            .map(|m| UndampedMode {
                omega_rad_s: m.omega_rad_s,
                freq_hz: m.freq_hz,
                shape: moved(m.shape.as_slice(), at),
                rigid_body: m.rigid_body,
            })
            .collect(),
        damped: (seed.damped.iter())
            .map(|m| DampedMode {
                lambda: m.lambda,
                omega_n_rad_s: m.omega_n_rad_s,
                zeta: m.zeta,
                overdamped: m.overdamped,
                rigid_body: m.rigid_body,
                shape: moved(m.shape.as_slice(), at),
            })
            .collect(),
    })
}

/// Both analyses of a linearised network by the tree's solvers.
fn tree_modes(lin: &Linear) -> Result<Modes, ModalError> {
    let tree = Tree::of(lin);
    let free = free_parts(lin);
    Ok(Modes {
        undamped: undamped(lin, &tree, &free)?,
        damped: damped(lin, &tree, &free)?,
    })
}

/// The mass-weighted MAC of two complex shapes of a network,
/// |aᴴMb|² / ((aᴴMa)(bᴴMb)).
pub fn mass_mac(m: &DMatrix<f64>, a: &DVector<Complex64>, b: &DVector<Complex64>) -> f64 {
    mass_mac_complex(&complex_mass(m), a, b)
}

/// M as a complex matrix, for [`mass_mac_complex`]: made once where
/// many pairs are weighed with one M.
pub fn complex_mass(m: &DMatrix<f64>) -> DMatrix<Complex64> {
    m.map(|x| Complex64::new(x, 0.0))
}

/// [`mass_mac`] with M already complex ([`complex_mass`]).
pub fn mass_mac_complex(
    mc: &DMatrix<Complex64>,
    a: &DVector<Complex64>,
    b: &DVector<Complex64>,
) -> f64 {
    let ab = a.dotc(&(mc * b)).norm_sqr();
    let aa = a.dotc(&(mc * a)).re;
    let bb = b.dotc(&(mc * b)).re;
    if aa > 0.0 && bb > 0.0 {
        (ab / (aa * bb)).min(1.0)
    } else {
        0.0
    }
}

impl Modes {
    /// The mass-weighted MAC matrix, rows undamped modes, columns damped.
    pub fn mac(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let mc = complex_mass(m);
        DMatrix::from_fn(self.undamped.len(), self.damped.len(), |i, j| {
            let u = self.undamped[i].shape.map(|x| Complex64::new(x, 0.0));
            mass_mac_complex(&mc, &u, &self.damped[j].shape)
        })
    }
}

/// M, C and K in double-double, dense (coordinate order) and as a forest:
/// positions in elimination order (children before parents), each
/// position's diagonal entries and the entries that couple it to its
/// parent. Held in fixed arrays ([`MAX_DOF`]): a modal analysis makes one.
struct Tree {
    n: usize,
    /// Position → coordinate.
    order: [usize; MAX_DOF],
    /// Position v's children are `kids[kid_start[v]..kid_start[v + 1]]`.
    kid_start: [usize; MAX_DOF + 1],
    kids: [usize; MAX_DOF],
    /// Positions of the roots: the first `root_count`.
    roots: [usize; MAX_DOF],
    root_count: usize,
    /// Dense M, C, K (row-major, coordinate order).
    dense: [[Dd; MAX_DOF * MAX_DOF]; 3],
    /// The same rounded to f64, for the f64 iteration.
    dense64: [[f64; MAX_DOF * MAX_DOF]; 3],
}

impl Tree {
    fn of(lin: &Linear) -> Tree {
        let n = lin.dof();
        let mut dense = [[dd(0.0); MAX_DOF * MAX_DOF]; 3];
        let mut adjacent = [[false; MAX_DOF]; MAX_DOF];
        for (i, b) in lin.network.bodies().iter().enumerate() {
            dense[0][i * n + i] = dd(b.mass);
        }
        let nb = lin.network.bodies().len();
        for (i, l) in lin.network.links().iter().enumerate() {
            let v = &l.values;
            let (x, y, t) = (nb + 3 * i, nb + 3 * i + 1, nb + 3 * i + 2);
            let (s, c) = v.rest_angle.sin_cos();
            // The seed's link block (`Chain::of`), in double-double.
            let a = dd(v.mass) * dd(v.com);
            let m = &mut dense[0];
            m[x * n + x] = dd(v.mass);
            m[y * n + y] = dd(v.mass);
            m[t * n + t] = a * dd(v.com) + dd(v.inertia);
            m[x * n + t] = -(a * dd(s));
            m[t * n + x] = m[x * n + t];
            m[y * n + t] = a * dd(c);
            m[t * n + y] = m[y * n + t];
            for (p, q) in [(x, t), (y, t)] {
                adjacent[p][q] = true;
                adjacent[q][p] = true;
            }
        }
        // Σ k g gᵀ over the stretches (`Linear::stretches`), the gains
        // in double-double: ±1 for an element, the link's ∓L sin θ̃ and
        // L cos θ̃ as exact products.
        let mut add = |k: f64, c: f64, terms: &[(usize, Dd)]| {
            for &(i, gi) in terms {
                for &(j, gj) in terms {
                    let g = gi * gj;
                    dense[1][i * n + j] += dd(c) * g;
                    dense[2][i * n + j] += dd(k) * g;
                    if i != j {
                        adjacent[i][j] = true;
                    }
                }
            }
        };
        for (e, st) in lin.network.elements().iter().zip(&lin.stretches) {
            debug_assert_eq!(e.name, st.name);
            let mut terms = [(0, dd(0.0)); 2];
            for (t, &(j, g)) in terms.iter_mut().zip(&st.terms) {
                *t = (j, dd(g));
            }
            add(st.k, st.c, &terms[..st.terms.len()]);
        }
        for (i, l) in lin.network.links().iter().enumerate() {
            let v = &l.values;
            let (x, y, t) = (nb + 3 * i, nb + 3 * i + 1, nb + 3 * i + 2);
            let (s, c) = v.rest_angle.sin_cos();
            let lever_x = -(dd(v.length) * dd(s));
            let lever_y = dd(v.length) * dd(c);
            add(v.kx, v.cx, &[(x, dd(1.0)), (t, lever_x)]);
            add(v.ky, v.cy, &[(y, dd(1.0)), (t, lever_y)]);
            add(v.kt, v.ct, &[(t, dd(1.0))]);
        }
        let (order, parent_coord, root_coords, root_count) = post_order(n, &adjacent);
        let mut position = [0; MAX_DOF];
        for (p, &v) in order[..n].iter().enumerate() {
            position[v] = p;
        }
        // Children grouped by parent, each group in elimination order.
        let mut kid_start = [0; MAX_DOF + 1];
        for &v in &order[..n] {
            if parent_coord[v] != usize::MAX {
                kid_start[position[parent_coord[v]] + 1] += 1;
            }
        }
        for p in 0..n {
            kid_start[p + 1] += kid_start[p];
        }
        let mut filled = kid_start;
        let mut kids = [0; MAX_DOF];
        for (p, &v) in order[..n].iter().enumerate() {
            if parent_coord[v] != usize::MAX {
                let parent = position[parent_coord[v]];
                kids[filled[parent]] = p;
                filled[parent] += 1;
            }
        }
        let mut roots = [0; MAX_DOF];
        for (r, &c) in roots.iter_mut().zip(&root_coords[..root_count]) {
            *r = position[c];
        }
        let dense64 = dense.map(|m| m.map(|x| x.hi()));
        Tree {
            n,
            order,
            kid_start,
            kids,
            roots,
            root_count,
            dense,
            dense64,
        }
    }

    /// The children of position v, in elimination order.
    fn children(&self, v: usize) -> &[usize] {
        &self.kids[self.kid_start[v]..self.kid_start[v + 1]]
    }

    /// The positions of the forest's roots.
    fn roots(&self) -> &[usize] {
        &self.roots[..self.root_count]
    }

    /// Entry (i, j) of M, C, K by positions.
    fn entries(&self, i: usize, j: usize) -> (Dd, Dd, Dd) {
        let at = self.order[i] * self.n + self.order[j];
        (self.dense[0][at], self.dense[1][at], self.dense[2][at])
    }

    /// The number of eigenvalues of (K, M) below σ: the negative pivots of
    /// K − σM eliminated leaves first (as the seed's `count_below`).
    fn count_below(&self, sigma: Dd) -> usize {
        let mut count = 0;
        let mut d = [dd(1.0); MAX_DOF];
        for v in 0..self.n {
            let (m, _, k) = self.entries(v, v);
            let mut a = k - sigma * m;
            let mut scale = k.hi().abs() + (sigma * m).hi().abs();
            for &c in self.children(v) {
                let (mo, _, ko) = self.entries(c, v);
                let b = ko - sigma * mo;
                scale += b.hi().abs();
                a -= ddiv(b * b, d[c]);
            }
            if a.hi() == 0.0 || !a.hi().is_finite() {
                a = dd(-1e-30 * scale.max(1e-250));
            }
            if a.hi() < 0.0 {
                count += 1;
            }
            d[v] = a;
        }
        count
    }

    /// `p(z)`, `p'(z)` (both times `2^shift`) for p = det(z²M + zC + K).
    fn continuant(&self, z: Cdd) -> (Cdd, Cdd, i32) {
        let two = dd(2.0);
        let entry = |i: usize, j: usize| {
            let (m, c, k) = self.entries(i, j);
            Dual {
                v: (z * m + c) * z + k,
                d: z * (m * two) + c,
            }
        };
        let (p, shift) = tree_det(self, entry);
        (p.v, p.d, shift)
    }

    fn log_derivative(&self, z: Cdd) -> Option<Cdd> {
        let (p, pp, _) = self.continuant(z);
        (p.re.hi() != 0.0 || p.im.hi() != 0.0).then(|| cdiv(pp, p))
    }

    /// `p(z)` in double-double and `p'(z)` in f64 (from the entries
    /// rounded to f64: the proof needs p' only to bound the disc and for
    /// a Newton step that is itself about 1e-16 of z), both on p's scale
    /// (times `2^shift`), with bounds on their rounding on the same scale:
    /// [`TREE_ROUNDING`] (for p) and [`TREE_ROUNDING64`] (for p') times
    /// the same recurrence run on the magnitudes (each entry bounded by
    /// `|z|²|m| + |z||c| + |k|`, every difference by the sum), in f64.
    fn continuant_bounded(&self, z: Cdd) -> Bounded {
        let r = cnorm(z);
        let entry = |i: usize, j: usize| {
            let (m, c, k) = self.entries(i, j);
            let (m, c, k) = (m.hi().abs(), c.hi().abs(), k.hi().abs());
            Magnitude {
                v: (r * m + c) * r + k,
                d: 2.0 * r * m + c,
            }
        };
        let (bound, bound_shift) = tree_det(self, entry);
        let value = |i: usize, j: usize| {
            let (m, c, k) = self.entries(i, j);
            Value((z * m + c) * z + k)
        };
        let (Value(p), p_shift) = tree_det(self, value);
        let (dual, dual_shift) = self.continuant64(to_c64(z));
        let to_values = 2f64.powi(p_shift - bound_shift);
        let to_p = 2f64.powi(p_shift - dual_shift);
        let pp = Cdd::new(dd(dual.d.re * to_p), dd(dual.d.im * to_p));
        let (e, ep) = (
            TREE_ROUNDING * bound.v * to_values,
            TREE_ROUNDING64 * bound.d * to_values,
        );
        (e.is_finite() && ep.is_finite() && cnorm(p).is_finite() && cnorm(pp).is_finite())
            .then_some((p, pp, e, ep))
    }

    /// `p(z)` and `p'(z)` (times `2^shift`) in f64, from the entries
    /// rounded to f64.
    fn continuant64(&self, z: Complex64) -> (Dual<Complex64>, i32) {
        let entry = |i: usize, j: usize| {
            let at = self.order[i] * self.n + self.order[j];
            let (m, c, k) = (
                self.dense64[0][at],
                self.dense64[1][at],
                self.dense64[2][at],
            );
            Dual {
                v: (z * m + c) * z + k,
                d: z * (2.0 * m) + c,
            }
        };
        tree_det(self, entry)
    }

    /// [`Tree::log_derivative`] in f64, from the rounded entries.
    fn log_derivative64(&self, z: Complex64) -> Option<Complex64> {
        let (p, _) = self.continuant64(z);
        let ld = p.d / p.v;
        (ld.re.is_finite() && ld.im.is_finite() && ld != Complex64::new(0.0, 0.0)).then_some(ld)
    }

    /// The Newton step f/f' for f(σ) = det(K − σM), in double-double;
    /// `None` where f' = 0.
    fn det_newton_step(&self, sigma: Dd) -> Option<Dd> {
        let entry = |i: usize, j: usize| {
            let (m, _, k) = self.entries(i, j);
            Dual {
                v: k - sigma * m,
                d: -m,
            }
        };
        let (f, _) = tree_det(self, entry);
        if f.d.hi() == 0.0 || !f.d.hi().is_finite() {
            return None;
        }
        let step = ddiv(f.v, f.d);
        step.hi().is_finite().then_some(step)
    }

    /// The coefficients of det(λ²M + λC + K) from the entries rounded to
    /// f64, lowest power first: where the f64 iteration starts.
    fn det_coefficients64(&self) -> Vec<f64> {
        let entry = |i: usize, j: usize| {
            let at = self.order[i] * self.n + self.order[j];
            Poly::of(&[
                self.dense64[2][at],
                self.dense64[1][at],
                self.dense64[0][at],
            ])
        };
        let (p, _) = tree_det(self, entry);
        let mut out = p.c[..p.len].to_vec();
        out.resize(2 * self.n + 1, 0.0);
        out
    }

    /// The coefficients of det(λ²M + λC + K), lowest power first.
    fn det_coefficients(&self) -> Vec<f64> {
        let entry = |i: usize, j: usize| {
            let (m, c, k) = self.entries(i, j);
            Poly::of(&[k, c, m])
        };
        let (p, _) = tree_det(self, entry);
        let mut out: Vec<f64> = p.c[..p.len].iter().map(|v| v.hi()).collect();
        out.resize(2 * self.n + 1, 0.0);
        out
    }

    /// The dense pencil z²M + zC + K in position order.
    fn pencil_at<T: Scalar>(&self, at: impl Fn(Dd, Dd, Dd) -> T) -> Vec<T> {
        let n = self.n;
        let mut out = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let (m, c, k) = self.entries(i, j);
                out.push(at(m, c, k));
            }
        }
        out
    }
}

/// What the tree's continuant runs over: a value with its derivative, or a
/// polynomial.
trait Ring: Copy {
    fn one() -> Self;
    fn times(&self, o: &Self) -> Self;
    fn minus(&self, o: &Self) -> Self;
    /// Rescale both by one power of two, returning the exponent removed.
    fn rescale(_a: &mut Self, _b: &mut Self) -> i32 {
        0
    }
}

/// The values `xs` of one recurrence step rescaled by one power of two
/// where their largest size leaves [1e-20, 1e20]; the exponent removed.
fn rescaled<T: Scalar, const N: usize>(xs: [&mut T; N]) -> i32 {
    let size = xs.iter().map(|x| x.size()).fold(0.0, f64::max);
    if size > 1e20 || (size < 1e-20 && size > 0.0) {
        let f = inverse_binade(size);
        for x in xs {
            *x = x.scaled(f);
        }
        binade(size)
    } else {
        0
    }
}

/// A value and its derivative.
#[derive(Debug, Clone, Copy)]
struct Dual<T> {
    v: T,
    d: T,
}

impl<T: Scalar> Ring for Dual<T> {
    fn one() -> Self {
        Dual {
            v: T::real(1.0),
            d: T::real(0.0),
        }
    }
    fn times(&self, o: &Self) -> Self {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
    fn minus(&self, o: &Self) -> Self {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
    fn rescale(a: &mut Self, b: &mut Self) -> i32 {
        rescaled([&mut a.v, &mut a.d, &mut b.v, &mut b.d])
    }
}

/// Bounds on the magnitudes of a value and its derivative: products of
/// bounds, and the sum for a difference.
#[derive(Debug, Clone, Copy)]
struct Magnitude {
    v: f64,
    d: f64,
}

impl Ring for Magnitude {
    fn one() -> Self {
        Magnitude { v: 1.0, d: 0.0 }
    }
    fn times(&self, o: &Self) -> Self {
        Magnitude {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
    fn minus(&self, o: &Self) -> Self {
        Magnitude {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
    fn rescale(a: &mut Self, b: &mut Self) -> i32 {
        rescaled([&mut a.v, &mut a.d, &mut b.v, &mut b.d])
    }
}

/// Bound on the rounding error of the tree's double-double continuant,
/// relative to the magnitudes of its terms: a node's term is a product of
/// at most [`MAX_DOF`] + 2 dual factors (each three double-double
/// products and a sum, within a few 2^-104 = 5e-32 each), and the errors
/// of at most [`MAX_DOF`] levels add up: about 11 · 50 · 5e-32 ≈ 3e-29
/// at worst; 1e-27 leaves a factor 30 over that (the seed's chain, with
/// fewer operations a step, uses 1e-28).
const TREE_ROUNDING: f64 = 1e-27;

/// The same bound for the recurrence in f64 (unit roundoff 1.1e-16
/// against double-double's 5e-32, the entries and z rounded to f64 once
/// more): about 11 · 50 · 1.1e-16 ≈ 6e-14; 2e-12 leaves the same factor
/// 30.
const TREE_ROUNDING64: f64 = 2e-12;

/// A value alone.
#[derive(Debug, Clone, Copy)]
struct Value<T>(T);

impl<T: Scalar> Ring for Value<T> {
    fn one() -> Self {
        Value(T::real(1.0))
    }
    fn times(&self, o: &Self) -> Self {
        Value(self.0 * o.0)
    }
    fn minus(&self, o: &Self) -> Self {
        Value(self.0 - o.0)
    }
    fn rescale(a: &mut Self, b: &mut Self) -> i32 {
        rescaled([&mut a.0, &mut b.0])
    }
}

/// A polynomial of degree below [`POLY_LEN`] in double-double (or f64,
/// for the f64 iteration's start), lowest power first: `len`
/// coefficients are in use.
#[derive(Debug, Clone, Copy)]
struct Poly<T> {
    c: [T; POLY_LEN],
    len: usize,
}

/// Coefficients of det(λ²M + λC + K) at most: degree 2 · [`MAX_DOF`].
const POLY_LEN: usize = 2 * MAX_DOF + 1;

impl<T: Scalar> Poly<T> {
    fn of(c: &[T]) -> Poly<T> {
        let mut out = Poly {
            c: [T::real(0.0); POLY_LEN],
            len: c.len(),
        };
        out.c[..c.len()].copy_from_slice(c);
        out
    }
}

impl<T: Scalar> Ring for Poly<T> {
    fn one() -> Self {
        Poly::of(&[T::real(1.0)])
    }
    fn times(&self, o: &Self) -> Self {
        let len = (self.len + o.len - 1).min(POLY_LEN);
        let mut out = Poly {
            c: [T::real(0.0); POLY_LEN],
            len,
        };
        for (i, x) in self.c[..self.len].iter().enumerate() {
            for (j, y) in o.c[..o.len].iter().enumerate().take(len - i) {
                out.c[i + j] = out.c[i + j] + *x * *y;
            }
        }
        out
    }
    fn minus(&self, o: &Self) -> Self {
        let mut out = *self;
        out.len = self.len.max(o.len);
        for i in 0..o.len {
            out.c[i] -= o.c[i];
        }
        out
    }
}

/// The determinant of a forest-structured symmetric matrix whose entry
/// (i, j) by positions is `entry(i, j)`, times `2^shift`: for each
/// subtree rooted at v, `Q_v = Π P_c` over v's children and
/// `P_v = a_v Q_v − Σ_c b_c² Q_c Π_{c'≠c} P_{c'}`, with no division; each
/// subtree's pair rescaled by a power of two (the shifts add up, since
/// every term of P_v carries the shifts of all of v's children).
fn tree_det<R: Ring>(tree: &Tree, entry: impl Fn(usize, usize) -> R) -> (R, i32) {
    let n = tree.n;
    let mut p = [R::one(); MAX_DOF];
    let mut q = [R::one(); MAX_DOF];
    let mut shift = [0i32; MAX_DOF];
    for v in 0..n {
        let kids = tree.children(v);
        let mut qv = R::one();
        let mut s = 0;
        for &c in kids {
            qv = qv.times(&p[c]);
            s += shift[c];
        }
        let mut pv = entry(v, v).times(&qv);
        for (ci, &c) in kids.iter().enumerate() {
            let b = entry(c, v);
            let mut term = b.times(&b).times(&q[c]);
            for (cj, &other) in kids.iter().enumerate() {
                if cj != ci {
                    term = term.times(&p[other]);
                }
            }
            pv = pv.minus(&term);
        }
        s -= R::rescale(&mut pv, &mut qv);
        p[v] = pv;
        q[v] = qv;
        shift[v] = s;
    }
    let mut det = R::one();
    let mut total = 0;
    for &r in tree.roots() {
        det = det.times(&p[r]);
        total += shift[r];
        let mut copy = det;
        total -= R::rescale(&mut det, &mut copy);
    }
    (det, total)
}

/// Dense LU with partial pivoting (by the leading parts' size), the
/// reciprocals of the pivots kept.
struct DenseLu<T> {
    n: usize,
    a: Vec<T>,
    perm: Vec<usize>,
    inv_d: Vec<T>,
}

impl<T: Scalar> DenseLu<T> {
    fn new(mut a: Vec<T>, n: usize) -> Option<DenseLu<T>> {
        let mut perm: Vec<usize> = (0..n).collect();
        let one = T::real(1.0);
        let mut inv_d = Vec::with_capacity(n);
        for k in 0..n {
            let p = (k..n).max_by(|&i, &j| a[i * n + k].size().total_cmp(&a[j * n + k].size()))?;
            if a[p * n + k].size() == 0.0 {
                return None;
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                perm.swap(k, p);
            }
            let inv = one.quot(a[k * n + k]);
            inv_d.push(inv);
            for i in k + 1..n {
                let f = a[i * n + k] * inv;
                a[i * n + k] = f;
                for j in k + 1..n {
                    let u = a[k * n + j];
                    a[i * n + j] -= f * u;
                }
            }
        }
        Some(DenseLu { n, a, perm, inv_d })
    }

    fn solve(&self, b: &[T]) -> Vec<T> {
        let n = self.n;
        let mut x: Vec<T> = self.perm.iter().map(|&i| b[i]).collect();
        for i in 0..n {
            for j in 0..i {
                let xj = x[j];
                x[i] -= self.a[i * n + j] * xj;
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let xj = x[j];
                x[i] -= self.a[i * n + j] * xj;
            }
            x[i] = x[i] * self.inv_d[i];
        }
        x
    }
}

/// The null vector of a dense pencil (position order) by inverse
/// iteration: three solves from `start`, rescaled by powers of two.
fn inverse_iteration<T: Scalar>(a: Vec<T>, n: usize, start: &[f64]) -> Option<Vec<T>> {
    let lu = DenseLu::new(a.clone(), n).or_else(|| {
        // Exactly an eigenvalue in this arithmetic: step off it. A diagonal
        // entry that is exactly 0 (a decoupled body exactly at its own
        // root, m λ² + c λ = 0 with c/m exact) is stepped off by its row's
        // size, or by 1 where the whole row is 0.
        let mut shifted = a;
        for i in 0..n {
            let d = shifted[i * n + i];
            let row = (0..n)
                .map(|j| shifted[i * n + j].size())
                .fold(0.0, f64::max);
            let size = if d.size() > 0.0 {
                d.size()
            } else if row > 0.0 {
                row
            } else {
                1.0
            };
            shifted[i * n + i] = d + T::real(T::NUDGE * size);
        }
        DenseLu::new(shifted, n)
    })?;
    let mut v: Vec<T> = start.iter().map(|&x| T::real(x)).collect();
    for _ in 0..3 {
        let x = lu.solve(&v);
        let big = x.iter().map(|w| w.size()).fold(0.0, f64::max);
        if !(big.is_finite() && big > 0.0) {
            return None;
        }
        let f = inverse_binade(big);
        v = x.into_iter().map(|w| w.scaled(f)).collect();
    }
    Some(v)
}

/// Start vectors for inverse iteration over `n` coordinates: generic (no
/// simple ratios, so orthogonal to no mode of a model built from round
/// values) and independent.
fn start_vector(n: usize, which: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let x = (i as f64 + 1.0) * (0.7548776662466927 + which as f64 * 0.5698402909980532);
            0.3 + (x - x.floor()) + 0.1 * which as f64
        })
        .map(|x| if x > 1.0 { 1.3 - x } else { x })
        .collect()
}

/// The tree's null vector at z, in coordinate order.
fn complex_null_vector(tree: &Tree, z: Cdd, start: &[f64]) -> Option<DVector<Complex64>> {
    let a = tree.pencil_at(|m, c, k| (z * m + c) * z + k);
    let v = inverse_iteration(a, tree.n, start)?;
    let mut out = DVector::from_element(tree.n, Complex64::new(0.0, 0.0));
    for (p, w) in v.into_iter().enumerate() {
        out[tree.order[p]] = to_c64(w);
    }
    Some(out)
}

fn real_null_vector(tree: &Tree, sigma: Dd, start: &[f64]) -> Option<DVector<f64>> {
    let a = tree.pencil_at(|m, _, k| k - sigma * m);
    let v = inverse_iteration(a, tree.n, start)?;
    let mut out = DVector::zeros(tree.n);
    for (p, w) in v.into_iter().enumerate() {
        out[tree.order[p]] = w.hi() + w.lo();
    }
    Some(out)
}

/// The parts of the forest no spring (or no spring and no damper) holds.
struct Free {
    springs: Vec<DVector<f64>>,
    both: Vec<DVector<f64>>,
}

/// The null vectors of the stretches of the present elements: one per part
/// of the coordinates that the present elements link to one another but
/// to neither the handle nor the body (a stretch of one coordinate, or one
/// with the handle's motion in it, grounds it).
fn free_parts(lin: &Linear) -> Free {
    let parts = |present: &dyn Fn(f64, f64) -> bool| {
        let n = lin.dof();
        let mut links: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let mut grounded = vec![false; n];
        for s in lin.stretches.iter().filter(|s| present(s.k, s.c)) {
            match (s.terms.as_slice(), s.handle != 0.0) {
                ([(i, _)], _) | ([(i, _), ..], true) => grounded[*i] = true,
                ([(i, gi), (j, gj)], false) => {
                    // A unit motion of i moves j by −g_i/g_j.
                    links[*i].push((*j, -gi / gj));
                    links[*j].push((*i, -gj / gi));
                }
                _ => {}
            }
        }
        let mut seen = vec![false; n];
        let mut out = Vec::new();
        for start in 0..n {
            if seen[start] {
                continue;
            }
            let mut v = DVector::zeros(n);
            v[start] = 1.0;
            seen[start] = true;
            let mut stack = vec![start];
            let mut held = grounded[start];
            while let Some(i) = stack.pop() {
                for &(j, g) in &links[i] {
                    if !seen[j] {
                        seen[j] = true;
                        v[j] = v[i] * g;
                        held |= grounded[j];
                        stack.push(j);
                    }
                }
            }
            if !held {
                out.push(v);
            }
        }
        out
    };
    Free {
        springs: parts(&|k, _| k > 0.0),
        both: parts(&|k, c| k > 0.0 || c > 0.0),
    }
}

/// Estimates of every σ = ω² of (K, M) in f64: the eigenvalues of
/// L⁻¹ K L⁻ᵀ (M = L Lᵀ), ascending.
fn f64_sigmas(lin: &Linear) -> Option<Vec<f64>> {
    let chol = nalgebra::Cholesky::new(lin.m.clone())?;
    let l = chol.l();
    let lk = l.solve_lower_triangular(&lin.k)?;
    let a = l.solve_lower_triangular(&lk.transpose())?;
    let a = (&a + a.transpose()) * 0.5;
    let mut est: Vec<f64> = a.symmetric_eigenvalues().iter().copied().collect();
    est.sort_by(f64::total_cmp);
    Some(est)
}

fn undamped(
    lin: &Linear,
    tree: &Tree,
    free: &Free,
) -> Result<Vec<UndampedMode<DVector<f64>>>, ModalError> {
    let n = lin.dof();
    let rigid = free.springs.len();
    let guess = (0..n)
        .map(|i| {
            let (m, _, k) = tree.entries(i, i);
            k.hi() / m.hi()
        })
        .fold(1.0, f64::max);
    // Found in f64 and proven by two Sturm counts (the seed's fast path),
    // else bisected.
    let proven = f64_sigmas(lin).and_then(|est| {
        prove_sigmas(
            |s| tree.det_newton_step(s),
            |s| tree.count_below(s),
            &est,
            rigid,
        )
    });
    let sigmas = match proven {
        Some(s) => s,
        None => bisect_eigenvalues(|s| tree.count_below(s), n, guess, rigid)?,
    };
    undamped_modes_at(&lin.m, &free.springs, &sigmas, |shift, cluster, against| {
        (cluster..cluster + n + 1).find_map(|w| {
            real_null_vector(tree, shift, &start_vector(n, w))
                .and_then(|x| m_orthonormal(&lin.m, x, against))
        })
    })
}

fn damped(
    lin: &Linear,
    tree: &Tree,
    free: &Free,
) -> Result<Vec<DampedMode<DVector<Complex64>>>, ModalError> {
    let zeros = free.springs.len() + free.both.len();
    // Found in f64 and proven to disjoint discs (the seed's fast path):
    // first by Horner's rule on the coefficients (cheap, and enough where
    // they are well conditioned), then through the tree's continuant;
    // else polished by the double-double iteration to its own stopping
    // rule; from the Newton polygon where the f64 iteration fails.
    let undamped = lin.stretches.iter().all(|s| s.c == 0.0);
    let prove = |a: &[Complex64]| prove_roots(|z| tree.continuant_bounded(z), zeros, a);
    let coeffs64 = tree.det_coefficients64();
    let cheap = aberth_f64(|z| horner_log_derivative(&coeffs64, z), &coeffs64, zeros);
    if let Some(roots) = cheap.as_deref().and_then(prove) {
        return damped_modes_of(lin, tree, free, distinct_roots(roots, undamped)?);
    }
    let coeffs = tree.det_coefficients();
    let approx = aberth_f64(|z| tree.log_derivative64(z), &coeffs, zeros);
    let proven = approx.as_deref().and_then(prove);
    // Not without dampers: there every root is ±iω, and an f64 iteration
    // that put a slow pair on the real axis (a 1000 kg body on 0.01 N/m
    // beside a free part) is polished into a wrong real root rather than
    // back to the axis; the Newton-polygon start finds it.
    let polished = || {
        approx
            .as_deref()
            .filter(|_| !undamped)
            .and_then(|a| aberth_from(|z| tree.log_derivative(z), a, zeros).ok())
    };
    let roots = match proven.or_else(polished) {
        Some(r) => r,
        None => aberth_roots(|z| tree.log_derivative(z), &coeffs, zeros)?,
    };
    damped_modes_of(lin, tree, free, distinct_roots(roots, undamped)?)
}

/// The damped modes at the distinct nonzero roots `lambdas`, with the
/// rigid-body ones, ascending in |λ|.
fn damped_modes_of(
    lin: &Linear,
    tree: &Tree,
    free: &Free,
    lambdas: Vec<Complex64>,
) -> Result<Vec<DampedMode<DVector<Complex64>>>, ModalError> {
    damped_modes_at(
        free.springs.iter().chain(&free.both),
        &lambdas,
        |centre, size| {
            let z = Complex::new(dd(centre.re), dd(centre.im));
            let vectors = cluster_vectors(tree, z, size);
            if vectors.is_empty() {
                null_vectors(lin, centre, size)
            } else {
                vectors
            }
        },
    )
}

/// p'(z)/p(z) for the polynomial with the coefficients `coeffs` (lowest
/// power first), by Horner's rule in f64.
fn horner_log_derivative(coeffs: &[f64], z: Complex64) -> Option<Complex64> {
    let mut p = Complex64::new(0.0, 0.0);
    let mut d = Complex64::new(0.0, 0.0);
    for &a in coeffs.iter().rev() {
        d = d * z + p;
        p = p * z + a;
    }
    let ld = d / p;
    (ld.re.is_finite() && ld.im.is_finite() && ld != Complex64::new(0.0, 0.0)).then_some(ld)
}

fn cluster_vectors(tree: &Tree, z: Cdd, size: usize) -> Vec<DVector<Complex64>> {
    let n = tree.n;
    let mut basis: Vec<DVector<Complex64>> = Vec::with_capacity(size);
    for which in 0..n + 1 {
        if basis.len() == size {
            break;
        }
        let Some(x) = complex_null_vector(tree, z, &start_vector(n, which)) else {
            continue;
        };
        let mut w = &x / Complex64::new(x.norm(), 0.0);
        for _ in 0..2 {
            for b in &basis {
                w -= b * b.dotc(&w);
            }
        }
        let norm = w.norm();
        if norm > 1e-6 && norm.is_finite() {
            basis.push(w / Complex64::new(norm, 0.0));
        }
    }
    basis
}

fn null_vectors(lin: &Linear, lambda: Complex64, count: usize) -> Vec<DVector<Complex64>> {
    let n = lin.dof();
    let cast = |m: &DMatrix<f64>| m.map(|x| Complex64::new(x, 0.0));
    let p = cast(&lin.m) * (lambda * lambda) + cast(&lin.c) * lambda + cast(&lin.k);
    let svd = p.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return Vec::new();
    };
    let sv = &svd.singular_values;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| sv[a].total_cmp(&sv[b]));
    let tol = NULL_REL * sv.max();
    let dim = order.iter().filter(|&&k| sv[k] <= tol).count();
    order
        .into_iter()
        .take(dim.clamp(1, count.clamp(1, n)))
        .map(|k| v_t.row(k).adjoint())
        .filter(|v: &DVector<Complex64>| v.iter().all(|z| z.re.is_finite() && z.im.is_finite()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::modal::ChainModes as SeedModes;
    use crate::physics::model::Model;
    use crate::physics::network::Network;
    use crate::physics::params::Params;

    #[test]
    fn the_seed_arm_as_a_network_has_the_seeds_modes() {
        for preset in ["report", "undamped", "iso10068-zh"] {
            let p = Params::preset(preset).expect("preset");
            let seed = SeedModes::of(&Model::new(p).linearise()).expect("seed solves");
            let lin = Linear::new(&Network::seed(&p, None));
            // The tree's own solvers: network_modes takes the chain here.
            let net = tree_modes(&lin).expect("network solves");
            assert_eq!(net.undamped.len(), 5);
            for (a, b) in seed.undamped.iter().zip(&net.undamped) {
                let rel = (a.omega_rad_s - b.omega_rad_s).abs() / a.omega_rad_s;
                assert!(
                    rel < 1e-14,
                    "{preset}: ω {} vs {}",
                    a.omega_rad_s,
                    b.omega_rad_s
                );
                for i in 0..5 {
                    assert!((a.shape[i] - b.shape[i]).abs() < 1e-10, "{preset}: shape");
                }
            }
            assert_eq!(seed.damped.len(), net.damped.len());
            for (a, b) in seed.damped.iter().zip(&net.damped) {
                let rel = (a.lambda - b.lambda).norm() / a.lambda.norm();
                assert!(rel < 1e-14, "{preset}: λ {} vs {}", a.lambda, b.lambda);
                for i in 0..5 {
                    assert!(
                        (a.shape[i] - b.shape[i]).norm() < 1e-9,
                        "{preset}: damped shape"
                    );
                }
            }
        }
    }

    #[test]
    fn the_one_entry_point_solves_the_seed_arm_by_its_chain_in_the_files_order() {
        let p = Params::preset("report").expect("preset");
        let seed = SeedModes::of(&Model::new(p).linearise()).expect("seed solves");
        // The forearm's body first: the network's coordinates are then
        // forearm, palm, x, y, θ.
        let text = Network::seed(&p, None).to_toml();
        let (palm, rest) = text.split_at(text.find("[[body]]").expect("a body"));
        let second = rest[8..].find("[[body]]").expect("two bodies") + 8;
        let end = rest.find("[[link]]").expect("a link");
        let swapped = format!(
            "{palm}{}{}{}",
            &rest[second..end],
            &rest[..second],
            &rest[end..]
        );
        let network = Network::from_toml_str(&swapped, "swapped").expect("a seed-arm file");
        assert_eq!(network.bodies()[0].name, "forearm");
        let net = network_modes(&Linear::new(&network)).expect("solves");
        let at = [1, 0, 2, 3, 4];
        for (a, b) in seed.undamped.iter().zip(&net.undamped) {
            assert_eq!(a.omega_rad_s, b.omega_rad_s, "the chain's digits");
            for (i, &j) in at.iter().enumerate() {
                assert_eq!(a.shape[i], b.shape[j]);
            }
        }
        assert_eq!(seed.damped.len(), net.damped.len());
        for (a, b) in seed.damped.iter().zip(&net.damped) {
            assert_eq!(a.lambda, b.lambda);
            for (i, &j) in at.iter().enumerate() {
                assert_eq!(a.shape[i], b.shape[j]);
            }
        }
        // The tree's solvers agree with it, in the file's order.
        let tree = tree_modes(&Linear::new(&network)).expect("solves");
        for (a, b) in net.undamped.iter().zip(&tree.undamped) {
            assert!((a.omega_rad_s - b.omega_rad_s).abs() < 1e-14 * a.omega_rad_s);
            assert!((&a.shape - &b.shape).amax() < 1e-10);
        }
    }

    #[test]
    fn the_tree_determinant_is_the_dense_determinant() {
        let p = Params::preset("report").expect("preset");
        let lin = Linear::new(&Network::seed(&p, None));
        let tree = Tree::of(&lin);
        let z = Complex64::new(-40.0, 300.0);
        let (v, _, shift) = tree.continuant(Complex::new(dd(z.re), dd(z.im)));
        let cast = |m: &DMatrix<f64>| m.map(|x| Complex64::new(x, 0.0));
        let dense = (cast(&lin.m) * (z * z) + cast(&lin.c) * z + cast(&lin.k)).determinant();
        let tree_det = to_c64(v) * 2f64.powi(-shift);
        assert!(
            (tree_det - dense).norm() < 1e-9 * dense.norm(),
            "{tree_det} vs {dense}"
        );
        let coeffs = tree.det_coefficients();
        let from_coeffs = coeffs
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, c| acc * z + c);
        assert!((from_coeffs - dense).norm() < 1e-9 * dense.norm());
    }

    /// The proof's f64 p' is within its stated bound of the
    /// double-double one, and a root moved by 1e-3 of itself is not
    /// proven as it was (so the bound is not so loose that anything
    /// passes), while one moved by 1e-9 is brought back by the Newton step.
    #[test]
    fn the_proofs_f64_derivative_is_within_its_bound_and_a_wrong_root_fails() {
        for name in ["iso10068-c2-zh", "report-fingers", "report"] {
            let network = crate::physics::network::builtin::load(name)
                .expect("built-in")
                .network(name);
            let lin = Linear::new(&network);
            let tree = Tree::of(&lin);
            let free = free_parts(&lin);
            let zeros = free.springs.len() + free.both.len();
            let modes = network_modes(&lin).expect("solves");
            let mut roots = Vec::new();
            for m in modes.damped.iter().filter(|m| !m.rigid_body) {
                roots.push(m.lambda);
                if m.lambda.im != 0.0 {
                    roots.push(m.lambda.conj());
                }
            }
            for &z in &roots {
                let zz = Complex::new(dd(z.re), dd(z.im));
                let (p, pp, e, ep) = tree.continuant_bounded(zz).expect("finite");
                let (p_dd, pp_dd, shift) = tree.continuant(zz);
                // Both on p's scale: the double-double pair has its own.
                let (_, p_shift) = tree_det(&tree, |i, j| {
                    let (m, c, k) = tree.entries(i, j);
                    Value((zz * m + c) * zz + k)
                });
                let to_p = 2f64.powi(p_shift - shift);
                let pp_dd = to_c64(pp_dd) * to_p;
                let gap = (to_c64(pp) - pp_dd).norm();
                assert!(
                    gap <= ep,
                    "{name} at {z}: |p' f64 − p' dd| {gap:e} > bound {ep:e}"
                );
                assert!(
                    ep < 1e-6 * pp_dd.norm(),
                    "{name} at {z}: bound {ep:e} too loose"
                );
                let p_gap = (to_c64(p) - to_c64(p_dd) * to_p).norm();
                assert!(p_gap <= e, "{name} at {z}: p {p_gap:e} > {e:e}");
            }
            let prove = |a: &[Complex64]| prove_roots(|z| tree.continuant_bounded(z), zeros, a);
            let moved = |by: f64| {
                let mut a = roots.clone();
                a[0] *= 1.0 + by;
                if a[0].im != 0.0 {
                    a[1] = a[0].conj();
                }
                a
            };
            // 1e-9 off: the Newton step (with the f64 p') brings it back.
            let back = prove(&moved(1e-9)).expect("proven after a Newton step");
            let near = |a: Complex64, b: Complex64| (a - b).norm() <= 1e-14 * b.norm();
            assert!(back.iter().any(|&b| near(b, roots[0])), "{name}: {back:?}");
            // 1e-3 off: out of the proof's reach.
            assert!(
                prove(&moved(1e-3)).is_none(),
                "{name}: a root moved by 1e-3 of itself was proven"
            );
        }
    }
}
