//! Steady-state harmonic response of a linearised network: the response of
//! every coordinate, the driving-point impedance and its share through
//! each group, and the power each element absorbs.
//!
//! For handle motion `x0 = X0 e^{iΩt}`, `q = H X0` with
//! `(K − Ω²M + iΩC) H = −Σ (k + iΩc) h g` (see [`super::linear`]), solved
//! directly at each frequency, with no modal truncation. The couplings of
//! a network's coordinates form a forest (loops are refused), so the
//! solve eliminates from the leaves: each coordinate's pivot and
//! right-hand side take in its children's, then the coordinates are found
//! from the roots down, O(n) work per frequency as the chain's continued
//! fraction is (`physics::tridiagonal`); the seed arm runs on that chain
//! itself (`ChainResponse`), faster there and to its digits. Where a pivot cancels to below
//! [`PIVOT_FLOOR`] of its row (a subtree at the frequency it resonates at
//! with its parent held, lightly damped), that frequency is solved by LU
//! with partial pivoting instead. Each element's stretch is `Δ = (h + g·H) X0`; the handle
//! force is `F = Σ h (k + iΩc) Δ − Ω² Σ m_rigid X0`, and the share of a
//! group is the part of `Z = F / (iΩX0)` that its handle elements and rigid
//! masses carry, so the shares sum to Z. Each damper absorbs
//! `½ c Ω² |Δ|²` on average; their sum is `½ Re(F v̄)`, the power the
//! handle puts in.

use std::f64::consts::TAU;

use std::sync::Arc;

use num_complex::Complex64;

use super::MAX_DOF;
use super::linear::{Linear, Stretch, post_order};
use crate::physics::model::Model;
use crate::physics::response::{ChainResponse, PowerBasis, ResponseError};

/// What every point of a sweep reads to give its stretches and powers:
/// each stretch's terms, damping and group.
#[derive(Debug)]
struct Terms {
    stretches: Vec<Stretch>,
    group_of: Vec<usize>,
    groups: usize,
}

/// The harmonic response of a network on a grid of frequencies, per unit
/// handle displacement, stored field by field (each field's values of
/// every point in one allocation).
#[derive(Debug, Clone)]
pub struct Frf {
    hz: Vec<f64>,
    dof: usize,
    /// Point-major: point i's coordinates at `i * dof..`.
    h: Vec<Complex64>,
    impedance: Vec<Complex64>,
    /// Point-major: point i's groups at `i * groups..`.
    share: Vec<Complex64>,
    terms: Arc<Terms>,
}

impl Frf {
    /// Frequencies, Hz.
    pub fn hz(&self) -> &[f64] {
        &self.hz
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.hz.len()
    }

    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.hz.is_empty()
    }

    /// Driving-point impedance F/(iΩX0) at each point, N s/m.
    pub fn impedance(&self) -> &[Complex64] {
        &self.impedance
    }

    /// Point `i` (< [`Frf::len`]).
    pub fn point(&self, i: usize) -> Point<'_> {
        let (n, g) = (self.dof, self.terms.groups);
        Point {
            hz: self.hz[i],
            h: &self.h[i * n..(i + 1) * n],
            impedance: self.impedance[i],
            share: &self.share[i * g..(i + 1) * g],
            terms: &self.terms,
        }
    }

    /// Every point, in frequency order.
    pub fn points(&self) -> impl DoubleEndedIterator<Item = Point<'_>> + ExactSizeIterator + Clone {
        (0..self.len()).map(|i| self.point(i))
    }
}

/// The response of a network at one frequency, per unit handle
/// displacement: a view of one point of an [`Frf`].
#[derive(Debug, Clone, Copy)]
pub struct Point<'a> {
    /// Frequency, Hz.
    pub hz: f64,
    /// Response of each coordinate, per unit X0 (m/m; rad/m for an angle).
    pub h: &'a [Complex64],
    /// Driving-point impedance F/(iΩX0), N s/m.
    pub impedance: Complex64,
    /// The part of the impedance each group carries (its handle elements
    /// and rigid masses), in [`Linear::groups`] order; they sum to
    /// `impedance`.
    pub share: &'a [Complex64],
    terms: &'a Terms,
}

impl Point<'_> {
    /// Angular frequency Ω, rad/s.
    pub fn omega_rad_s(&self) -> f64 {
        TAU * self.hz
    }

    /// Apparent mass at the handle, Z/(iΩ), kg.
    pub fn apparent_mass(&self) -> Complex64 {
        self.impedance / Complex64::new(0.0, self.omega_rad_s())
    }

    /// Stretch `i` of [`Linear::stretches`], per unit X0: `(h + g·H)`.
    pub fn stretch(&self, i: usize) -> Complex64 {
        stretch_of(&self.terms.stretches[i], self.h)
    }

    /// Every stretch of [`Linear::stretches`], per unit X0.
    pub fn stretches(&self) -> impl ExactSizeIterator<Item = Complex64> + '_ {
        self.terms.stretches.iter().map(|s| stretch_of(s, self.h))
    }

    /// Time-averaged power each element absorbs for a handle displacement
    /// amplitude `amplitude_m`: ½ c Ω² |Δ|², W.
    pub fn element_power_w(&self, amplitude_m: f64) -> Vec<f64> {
        let w = self.omega_rad_s();
        self.terms
            .stretches
            .iter()
            .map(|s| {
                let d = stretch_of(s, self.h);
                0.5 * s.c * w * w * d.norm_sqr() * amplitude_m * amplitude_m
            })
            .collect()
    }

    /// [`Point::element_power_w`] per unit handle amplitude of `basis`.
    pub fn element_power_per(&self, basis: PowerBasis) -> Vec<f64> {
        self.element_power_w(basis.displacement_per_unit_m(self.omega_rad_s()))
    }

    /// The power per group, from [`Point::element_power_per`].
    pub fn group_power_per(&self, basis: PowerBasis) -> Vec<f64> {
        self.group_power_w(basis.displacement_per_unit_m(self.omega_rad_s()))
    }

    /// The power per group for a handle displacement amplitude
    /// `amplitude_m`, W: its elements' [`Point::element_power_w`] summed.
    pub fn group_power_w(&self, amplitude_m: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.terms.groups];
        for (p, g) in self
            .element_power_w(amplitude_m)
            .into_iter()
            .zip(&self.terms.group_of)
        {
            out[*g] += p;
        }
        out
    }

    /// Time-averaged power put in at the handle for a displacement
    /// amplitude `amplitude_m`, ½ |V|² Re Z, W.
    pub fn absorbed_power_w(&self, amplitude_m: f64) -> f64 {
        let v = self.omega_rad_s() * amplitude_m;
        0.5 * v * v * self.impedance.re
    }

    /// Time-averaged power put in at the handle per unit amplitude of
    /// `basis`, ½ |V|² Re Z.
    pub fn absorbed_power_per(&self, basis: PowerBasis) -> f64 {
        self.absorbed_power_w(basis.displacement_per_unit_m(self.omega_rad_s()))
    }
}

/// A stretch's value for the coordinates' response `h`: `handle + Σ g h_j`.
fn stretch_of(s: &Stretch, h: &[Complex64]) -> Complex64 {
    s.terms
        .iter()
        .fold(Complex64::new(s.handle, 0.0), |acc, &(j, g)| acc + h[j] * g)
}

/// The harmonic-response calculator of one linearised network.
#[derive(Debug, Clone)]
pub struct Harmonic {
    lin: Linear,
    /// The elimination order, where the couplings form a forest.
    forest: Option<Forest>,
    terms: Arc<Terms>,
    /// The stretches touching the handle, by index.
    handle: Vec<usize>,
    rigid_of: Vec<(usize, f64)>,
    /// The seed arm's chain and where its coordinates sit among the
    /// network's, where the network is the seed arm: its continued
    /// fraction is faster there and gives the seed's digits.
    chain: Option<(ChainResponse, [usize; 5])>,
}

impl Harmonic {
    /// The calculator of `lin`.
    pub fn new(lin: &Linear) -> Harmonic {
        let group_of: Vec<usize> = lin
            .stretches
            .iter()
            .map(|s| lin.group_index(&s.group))
            .collect();
        Harmonic {
            handle: (0..lin.stretches.len())
                .filter(|&i| lin.stretches[i].handle != 0.0)
                .collect(),
            terms: Arc::new(Terms {
                stretches: lin.stretches.clone(),
                group_of,
                groups: lin.groups.len(),
            }),
            rigid_of: lin
                .rigid
                .iter()
                .map(|(g, m)| (lin.group_index(g), *m))
                .collect(),
            forest: Forest::of(lin),
            chain: (lin.network.as_seed_at())
                .map(|(p, at)| (ChainResponse::new(&Model::new(p)), at)),
            lin: lin.clone(),
        }
    }

    /// The linearised model.
    pub fn linear(&self) -> &Linear {
        &self.lin
    }

    /// The response at `hz` (> 0), as a sweep of one point.
    pub fn at(&self, hz: f64) -> Result<Frf, ResponseError> {
        self.sweep(&[hz])
    }

    /// The response at every frequency of `hz` (each > 0).
    pub fn sweep(&self, hz: &[f64]) -> Result<Frf, ResponseError> {
        let mut out = self.empty(hz.len());
        for &f in hz {
            self.push(&mut out, f)?;
        }
        Ok(out)
    }

    /// The response at every frequency of `hz` the system is regular at: a
    /// frequency exactly on an undamped resonance (a singular system) or
    /// not > 0 is left out.
    pub fn sweep_regular(&self, hz: &[f64]) -> Frf {
        let mut out = self.empty(hz.len());
        for &f in hz {
            // A point that fails leaves `out` as it was.
            let _ = self.push(&mut out, f);
        }
        out
    }

    fn empty(&self, points: usize) -> Frf {
        let n = self.lin.dof();
        Frf {
            hz: Vec::with_capacity(points),
            dof: n,
            h: Vec::with_capacity(points * n),
            impedance: Vec::with_capacity(points),
            share: Vec::with_capacity(points * self.terms.groups),
            terms: Arc::clone(&self.terms),
        }
    }

    /// Appends the response at `hz` to `out`; `out` unchanged on an error.
    fn push(&self, out: &mut Frf, hz: f64) -> Result<(), ResponseError> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(ResponseError::BadFrequency { hz });
        }
        let w = TAU * hz;
        let n = self.lin.dof();
        let mut h = [Complex64::new(0.0, 0.0); MAX_DOF];
        match &self.chain {
            Some((chain, at)) => {
                let seed = chain.at(hz)?.h;
                for (i, &j) in at.iter().enumerate() {
                    h[j] = seed[i];
                }
            }
            None => self.solve(hz, w, &mut h[..n])?,
        }
        // F/(iΩ) = −iF/Ω.
        let per_velocity = Complex64::new(0.0, -1.0 / w);
        let start = out.share.len();
        out.share
            .resize(start + self.terms.groups, Complex64::new(0.0, 0.0));
        let share = &mut out.share[start..];
        for &i in &self.handle {
            let s = &self.terms.stretches[i];
            let d = stretch_of(s, &h[..n]);
            share[self.terms.group_of[i]] +=
                Complex64::new(s.k, w * s.c) * d * s.handle * per_velocity;
        }
        for &(g, m) in &self.rigid_of {
            // −Ω² m / (iΩ) = iΩ m.
            share[g] += Complex64::new(0.0, w * m);
        }
        out.impedance.push(share.iter().sum());
        out.h.extend_from_slice(&h[..n]);
        out.hz.push(hz);
        Ok(())
    }

    /// Each coordinate's response at Ω = `w` (`hz`) into `x`, by
    /// elimination from the leaves, or LU where a pivot cancels or the
    /// couplings hold a loop.
    fn solve(&self, hz: f64, w: f64, x: &mut [Complex64]) -> Result<(), ResponseError> {
        x.fill(Complex64::new(0.0, 0.0));
        for s in self.handle.iter().map(|&i| &self.terms.stretches[i]) {
            let drive = Complex64::new(s.k, w * s.c) * s.handle;
            for &(j, g) in &s.terms {
                x[j] -= drive * g;
            }
        }
        let eliminated = self.forest.as_ref().is_some_and(|f| f.solve(w, x));
        if !eliminated && !self.solve_dense(w, x) {
            return Err(ResponseError::Singular { hz });
        }
        Ok(())
    }

    /// Solves `(K − Ω²M + iΩC) x = b` at Ω = `w` by LU with partial
    /// pivoting, x into `b`; false where it is singular.
    fn solve_dense(&self, w: f64, b: &mut [Complex64]) -> bool {
        let lin = &self.lin;
        let n = b.len();
        let mut a = [Complex64::new(0.0, 0.0); MAX_DOF * MAX_DOF];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] =
                    Complex64::new(lin.k[(i, j)] - w * w * lin.m[(i, j)], w * lin.c[(i, j)]);
            }
        }
        solve_in_place(&mut a[..n * n], b)
    }
}

/// A pivot of the elimination below this fraction of its row's 1-norm
/// sends the frequency to the pivoted LU: the elimination's error grows
/// by at most the inverse, 1e3, in the worst case, which keeps the
/// response within 1e-13 relative of the LU's.
pub const PIVOT_FLOOR: f64 = 1e-3;

/// (m, c, k) of one entry of M, C, K.
type Entry = (f64, f64, f64);

/// The entry of `K − Ω²M + iΩC` at Ω = `w`.
fn dynamic(e: Entry, w: f64) -> Complex64 {
    Complex64::new(e.2 - w * w * e.0, w * e.1)
}

/// The coordinates in elimination order, children before parents, with
/// each one's parent in the forest the couplings of M, C and K form, and
/// the entries the elimination reads.
#[derive(Debug, Clone)]
struct Forest {
    n: usize,
    /// Position → coordinate.
    order: [usize; MAX_DOF],
    /// Position → its parent's position (`usize::MAX` for a root).
    parent: [usize; MAX_DOF],
    /// Each position's diagonal entry.
    diagonal: [Entry; MAX_DOF],
    /// The entry coupling each position to its parent.
    coupling: [Entry; MAX_DOF],
}

impl Forest {
    /// The forest of `lin`'s couplings; `None` where they hold a loop.
    fn of(lin: &Linear) -> Option<Forest> {
        let n = lin.dof();
        let entry = |i: usize, j: usize| (lin.m[(i, j)], lin.c[(i, j)], lin.k[(i, j)]);
        let mut adjacent = [[false; MAX_DOF]; MAX_DOF];
        let mut edges = 0;
        for i in 0..n {
            for j in 0..n {
                if i != j && entry(i, j) != (0.0, 0.0, 0.0) {
                    adjacent[i][j] = true;
                    edges += usize::from(i < j);
                }
            }
        }
        let (order, parent_coord, _, roots) = post_order(n, &adjacent);
        // A forest of n nodes and r trees has n − r edges; more is a loop.
        if edges + roots != n {
            return None;
        }
        let mut position = [0; MAX_DOF];
        for (p, &v) in order[..n].iter().enumerate() {
            position[v] = p;
        }
        let mut forest = Forest {
            n,
            order,
            parent: [usize::MAX; MAX_DOF],
            diagonal: [(0.0, 0.0, 0.0); MAX_DOF],
            coupling: [(0.0, 0.0, 0.0); MAX_DOF],
        };
        for (p, &v) in order[..n].iter().enumerate() {
            forest.diagonal[p] = entry(v, v);
            if parent_coord[v] != usize::MAX {
                forest.parent[p] = position[parent_coord[v]];
                forest.coupling[p] = entry(v, parent_coord[v]);
            }
        }
        Some(forest)
    }

    /// Solves `(K − Ω²M + iΩC) x = b` at Ω = `w` by elimination from the
    /// leaves, x into `b` (coordinate order); false, with `b` untouched,
    /// where a pivot falls below [`PIVOT_FLOOR`] of its row or the
    /// solution is not finite.
    fn solve(&self, w: f64, b: &mut [Complex64]) -> bool {
        let n = self.n;
        let zero = Complex64::new(0.0, 0.0);
        let mut pivot = [zero; MAX_DOF];
        let mut rhs = [zero; MAX_DOF];
        let mut row = [0.0; MAX_DOF];
        let mut up = [zero; MAX_DOF];
        for p in 0..n {
            pivot[p] = dynamic(self.diagonal[p], w);
            rhs[p] = b[self.order[p]];
            row[p] += pivot[p].norm();
            if self.parent[p] != usize::MAX {
                up[p] = dynamic(self.coupling[p], w);
                row[p] += up[p].norm();
                row[self.parent[p]] += up[p].norm();
            }
        }
        // Leaves first: every child is eliminated before its parent.
        for p in 0..n {
            let size = pivot[p].norm();
            if size < PIVOT_FLOOR * row[p] || size.is_nan() {
                return false;
            }
            let parent = self.parent[p];
            if parent != usize::MAX {
                let f = up[p] / pivot[p];
                pivot[parent] -= f * up[p];
                rhs[parent] -= f * rhs[p];
            }
        }
        // Roots first: every parent is known before its children.
        let mut x = [zero; MAX_DOF];
        for p in (0..n).rev() {
            let parent = self.parent[p];
            let known = if parent == usize::MAX {
                zero
            } else {
                up[p] * x[parent]
            };
            x[p] = (rhs[p] - known) / pivot[p];
        }
        if !x[..n].iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            return false;
        }
        for p in 0..n {
            b[self.order[p]] = x[p];
        }
        true
    }
}

/// Solves `a x = b` (a row-major, n × n) by Gaussian elimination with
/// partial pivoting, x into `b`; false where a pivot is exactly zero or
/// the solution is not finite.
fn solve_in_place(a: &mut [Complex64], b: &mut [Complex64]) -> bool {
    let n = b.len();
    for k in 0..n {
        let Some(p) =
            (k..n).max_by(|&i, &j| a[i * n + k].norm_sqr().total_cmp(&a[j * n + k].norm_sqr()))
        else {
            return false;
        };
        if a[p * n + k].norm_sqr() == 0.0 {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] * inv;
            if f.norm_sqr() == 0.0 {
                continue;
            }
            for j in k + 1..n {
                let u = a[k * n + j];
                a[i * n + j] -= f * u;
            }
            let bk = b[k];
            b[i] -= f * bk;
        }
    }
    for i in (0..n).rev() {
        let mut x = b[i];
        for j in i + 1..n {
            x -= a[i * n + j] * b[j];
        }
        b[i] = x / a[i * n + i];
    }
    b.iter().all(|z| z.re.is_finite() && z.im.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::network::{Network, builtin};

    /// The handle's drive at `hz`, the right-hand side of the solve.
    fn rhs(h: &Harmonic, hz: f64) -> Vec<Complex64> {
        let w = TAU * hz;
        let mut b = vec![Complex64::new(0.0, 0.0); h.lin.dof()];
        for s in h.lin.stretches.iter().filter(|s| s.handle != 0.0) {
            for &(j, g) in &s.terms {
                b[j] -= Complex64::new(s.k, w * s.c) * s.handle * g;
            }
        }
        b
    }

    /// The response by elimination and by the pivoted LU, at `hz`.
    fn both(h: &Harmonic, hz: f64) -> (Option<Vec<Complex64>>, Vec<Complex64>) {
        let w = TAU * hz;
        let mut b = rhs(h, hz);
        let mut lu = b.clone();
        assert!(h.solve_dense(w, &mut lu));
        let forest = h
            .forest
            .as_ref()
            .expect("a network's couplings form a forest");
        (forest.solve(w, &mut b).then_some(b), lu)
    }

    /// Model 2 without its dampers.
    fn undamped_model2() -> Network {
        let mut n = builtin::load("iso10068-c2-zh")
            .expect("built-in")
            .network("iso10068-c2-zh");
        for key in [
            "tie.c",
            "palm-contact.c",
            "finger-link.c",
            "finger-contact.c",
        ] {
            n = n.with_setting(key, 0.0, "test").expect("c = 0 is allowed");
        }
        n
    }

    /// ‖(K − Ω²M + iΩC) x − b‖∞ against ‖A‖∞ ‖x‖∞ + ‖b‖∞ at `hz`.
    fn relative_residual(lin: &Linear, hz: f64, x: &[Complex64], b: &[Complex64]) -> f64 {
        let w = TAU * hz;
        let n = lin.dof();
        let (mut r, mut a) = (0.0f64, 0.0f64);
        for i in 0..n {
            let (mut sum, mut row) = (-b[i], 0.0);
            for j in 0..n {
                let e = Complex64::new(lin.k[(i, j)] - w * w * lin.m[(i, j)], w * lin.c[(i, j)]);
                sum += e * x[j];
                row += e.norm();
            }
            r = r.max(sum.norm());
            a = a.max(row);
        }
        let norm = |v: &[Complex64]| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        r / (a * norm(x) + norm(b))
    }

    #[test]
    fn elimination_from_the_leaves_is_the_pivoted_solve() {
        let mut models: Vec<(String, Network)> =
            ["report", "undamped", "iso10068-c2-zh", "report-fingers"]
                .iter()
                .map(|&n| (n.to_owned(), builtin::load(n).expect("built-in").network(n)))
                .collect();
        models.push(("model 2 undamped".to_owned(), undamped_model2()));
        for (name, network) in &models {
            let lin = Linear::new(network);
            let h = Harmonic::new(&lin);
            let mut eliminated = 0;
            for i in 0..400 {
                let hz = 0.5 * 1.02f64.powi(i);
                let (tree, lu) = both(&h, hz);
                let Some(tree) = tree else { continue };
                eliminated += 1;
                // Backward stable, as the LU is: the residual is the
                // rounding of a few operations on the matrix's scale.
                let b = rhs(&h, hz);
                let r = relative_residual(&lin, hz, &tree, &b);
                assert!(r < 1e-15, "{name} at {hz} Hz: residual {r:e}");
                // So they agree as far as the conditioning lets them: far
                // from a resonance of the undamped models, to 1e-12.
                let scale = lu.iter().map(|z| z.norm()).fold(0.0, f64::max);
                if !name.contains("undamped") {
                    for (a, b) in tree.iter().zip(&lu) {
                        assert!(
                            (a - b).norm() <= 1e-12 * scale,
                            "{name} at {hz} Hz: {a} vs {b}"
                        );
                    }
                }
            }
            // The LU takes over only next to a subtree's own resonance.
            assert!(eliminated >= 390, "{name}: {eliminated} of 400 eliminated");
        }
    }

    #[test]
    fn the_seed_arm_by_elimination_is_its_chain() {
        // The seed arm is answered by its chain; the elimination, which
        // every other network takes, must give the same response on it.
        for name in ["report", "undamped", "iso10068-zh"] {
            let network = builtin::load(name).expect("built-in").network(name);
            let h = Harmonic::new(&Linear::new(&network));
            assert!(h.chain.is_some(), "{name}: the seed arm is recognised");
            for hz in [3.0, 22.0, 110.0, 480.0, 1000.0] {
                let frf = h.at(hz).expect("chain");
                let by_chain = frf.point(0).h;
                let mut by_tree = vec![Complex64::new(0.0, 0.0); by_chain.len()];
                h.solve(hz, TAU * hz, &mut by_tree).expect("tree");
                let scale = by_chain.iter().map(|z| z.norm()).fold(0.0, f64::max);
                for (a, b) in by_chain.iter().zip(by_tree.iter()) {
                    assert!(
                        (a - b).norm() <= 1e-12 * scale,
                        "{name} {hz} Hz: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn power_per_unit_acceleration_velocity_and_displacement_agree() {
        for name in ["report", "iso10068-c2-zh"] {
            let network = builtin::load(name).expect("built-in").network(name);
            let h = Harmonic::new(&Linear::new(&network));
            let frf = h.sweep(&[5.0, 63.0, 1000.0]).expect("solves");
            for p in frf.points() {
                let w = p.omega_rad_s();
                let x0 = 1e-3;
                let watts = p.element_power_w(x0);
                // The same motion as an acceleration and a velocity
                // amplitude: power scales with the amplitude squared.
                let (a, v) = (w * w * x0, w * x0);
                let per = |b| p.element_power_per(b);
                let (per_a, per_v, per_x) = (
                    per(PowerBasis::Acceleration),
                    per(PowerBasis::Velocity),
                    per(PowerBasis::Displacement),
                );
                for i in 0..watts.len() {
                    let tol = 1e-12 * watts[i].max(1e-30);
                    assert!((per_a[i] * a * a - watts[i]).abs() < tol, "{name} {}", p.hz);
                    assert!((per_v[i] * v * v - watts[i]).abs() < tol, "{name} {}", p.hz);
                    assert!(
                        (per_x[i] * x0 * x0 - watts[i]).abs() < tol,
                        "{name} {}",
                        p.hz
                    );
                }
                let total: f64 = per_a.iter().sum();
                let absorbed = p.absorbed_power_per(PowerBasis::Acceleration);
                assert!(
                    (total - absorbed).abs() < 1e-9 * absorbed,
                    "{name} {}",
                    p.hz
                );
            }
            // 1 mm at 1 kHz is (2π 1000)² 1e-3 = 39478 m/s², about 4000 g.
            let p = frf.point(2);
            let ratio = p.absorbed_power_w(1e-3) / p.absorbed_power_per(PowerBasis::Acceleration);
            assert!((ratio.sqrt() - 39478.4176).abs() < 1e-3, "{}", ratio.sqrt());
        }
    }

    #[test]
    fn a_cancelled_pivot_goes_to_the_pivoted_solve() {
        // Model 2 rooted at the hand: the fingers are a leaf, pivot
        // k2 + k4 − Ω² m2 against its coupling k2, zero at Ω² = (k2 +
        // k4) / m2 without damping.
        let network = undamped_model2();
        let lin = Linear::new(&network);
        let value = |key: &str| network.get(network.key(key).expect("a key"));
        let hz = ((value("finger-link.k") + value("finger-contact.k")) / value("fingers.mass"))
            .sqrt()
            / TAU;
        let h = Harmonic::new(&lin);
        let (tree, lu) = both(&h, hz);
        assert!(
            tree.is_none(),
            "the elimination must refuse the cancelled pivot"
        );
        let frf = h.at(hz).expect("the LU solves it");
        for (a, b) in frf.point(0).h.iter().zip(&lu) {
            assert_eq!(a, b);
        }
        assert!(relative_residual(&lin, hz, &lu, &rhs(&h, hz)) < 1e-15);
        // A little off it the elimination runs again.
        assert!(both(&h, hz * 1.01).0.is_some());
    }
}
