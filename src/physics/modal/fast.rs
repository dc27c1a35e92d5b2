//! The modal solver's fast path: eigenvalues found in f64 and then proven
//! in double-double, or refused (the caller then runs the double-double
//! bisection and Aberth iteration of [`super`]).
//!
//! Finding an eigenvalue is the expensive part of the double-double
//! solvers (some 70 Sturm counts per undamped σ, some ten Aberth sweeps
//! over all damped roots); checking one is cheap. So:
//!
//! - **Undamped.** f64 estimates of σ = ω² from nalgebra's symmetric
//!   eigensolver on `L⁻¹KL⁻ᵀ` (M = LLᵀ), each refined by Newton steps on
//!   `det(K − σM)` in double-double (the continuant and its derivative),
//!   then *proven* by two Sturm counts in double-double: the j-th
//!   eigenvalue lies in `[σ(1 − h), σ(1 + h))` exactly where
//!   `count_below(σ(1 − h)) ≤ j < count_below(σ(1 + h))`, with
//!   h = [`super::BISECTION_REL`]/2, the bracket the bisection itself ends
//!   on. The guarantee is the bisection's; only the way to the bracket is
//!   shorter.
//! - **Damped.** f64 roots of `q(λ) = det(λ²M + λC + K)/λ^r` (r rigid-body
//!   zeros) by the Ehrlich–Aberth iteration in complex f64, then, at each
//!   root z on or above the real axis, q and q' in complex double-double
//!   (q is real: the roots below are the mirror images, and so are their
//!   discs). For any z the disc
//!   `|w − z| ≤ n|q(z)/q'(z)|` holds a root of q (n its degree): were
//!   every root r_k farther, `|q'/q| = |Σ 1/(z − r_k)|` would be less than
//!   `|q'/q|`. The radius is computed from |q| plus and |q'| less a bound
//!   on their rounding ([`ROUNDING`] times a running bound on the
//!   magnitudes of the continuant's terms), so it holds for the exact q.
//!   The root is returned after a Newton step in double-double, with its
//!   disc grown by the step; where that is wider than [`DISC_REL`] of |λ|
//!   the disc is computed again around the Newton point. Where the n discs
//!   are pairwise disjoint each holds exactly one root (there are n in
//!   all), so every root is simple and proven to its disc. A disc that
//!   meets the real axis, and whose mirror image meets no other disc, holds
//!   a real root (the root's conjugate is a root in the mirror disc, so in
//!   this one), and is returned with Im λ = 0.
//!
//! Repeated roots (critical damping, equal frequencies), roots closer than
//! their discs, ill-conditioned roots of extreme arms and an f64 iteration
//! that does not settle all fail the proof, and the double-double solvers
//! run instead.

use nalgebra::{Cholesky, Matrix5};
use num_complex::Complex64;

use super::{
    BISECTION_REL, Cdd, Chain, Dd, cdiv, cnorm, continuant, dd, ddiv, newton_polygon_start, to_c64,
};
use crate::physics::model::{ChainLinear, DOF};

/// Newton steps on `det(K − σM)` from the f64 estimate: quadratic from
/// about 1e-14, so two reach double-double's resolution; the third is
/// spare.
const NEWTON_STEPS: usize = 3;

/// A Newton step below this, relative, leaves an error near its square
/// times σ/gap: below the bracket's 1e-17 for eigenvalues more than 1e-4
/// apart, so the proof is tried at once (most often after one step).
const NEWTON_SMALL: f64 = 1e-12;

/// The largest relative disc radius a damped root is accepted with. The
/// double-double Aberth iteration accepts corrections that stall below
/// 1e-6; a root of the fast path is proven to this.
pub(super) const DISC_REL: f64 = 1e-12;

/// Bound on the rounding error of the double-double continuant, relative
/// to the magnitudes of its terms: a step is about ten double-double
/// operations, each within a few 2^-104 (5e-32), and there are five steps
/// and the entries' own assembly; 1e-28 leaves a factor of 100 over that.
const ROUNDING: f64 = 1e-28;

/// Factor on the disc radius for the f64 rounding of the magnitudes and
/// of the quotient it is computed from (about 1e-15 of it).
const RADIUS_MARGIN: f64 = 1.0 + 1e-9;

/// Relative size of Im z under which an approximation counts as near the
/// real axis, to be proven by itself rather than as a mirror image (any
/// value keeps the proof sound: it only decides which discs are evaluated).
const MIRROR_REL: f64 = 1e-10;

/// Bound on the f64 Aberth sweeps: simple roots settle in 5–15; what takes
/// longer is left to the double-double iteration.
const SWEEPS_F64: usize = 60;

/// Relative correction at which an f64 root has settled.
const SETTLED_F64: f64 = 1e-14;

/// A correction below this that no longer halves is f64's noise: the root
/// is as good as f64 evaluation makes it.
const STALL_F64: f64 = 1e-9;

/// The positive undamped eigenvalues σ, ascending, `DOF − rigid` of them,
/// each proven by the Sturm count to a bracket of relative width
/// [`BISECTION_REL`]; `None` where an estimate cannot be proven.
pub(super) fn undamped_eigenvalues(
    chain: &Chain,
    lin: &ChainLinear,
    rigid: usize,
) -> Option<Vec<f64>> {
    let chol = Cholesky::new(lin.m)?;
    let l = chol.l();
    let lk = l.solve_lower_triangular(&lin.k)?;
    let a: Matrix5<f64> = l.solve_lower_triangular(&lk.transpose())?;
    let a = (a + a.transpose()) * 0.5;
    let mut est: Vec<f64> = a.symmetric_eigenvalues().iter().copied().collect();
    est.sort_by(f64::total_cmp);
    prove_sigmas(
        |sigma| chain.det_newton_step(sigma),
        |sigma| chain.count_below(sigma),
        &est,
        rigid,
    )
}

/// The estimates `est` (one per coordinate, ascending) refined by the
/// Newton steps `newton_step` (f/f' of det(K − σM)) and proven by the
/// Sturm count `count_below`, the first `rigid` (the rigid-body zeros)
/// skipped.
pub(super) fn prove_sigmas(
    newton_step: impl Fn(Dd) -> Option<Dd>,
    count_below: impl Fn(Dd) -> usize,
    est: &[f64],
    rigid: usize,
) -> Option<Vec<f64>> {
    let h = dd(0.5 * BISECTION_REL);
    let one = dd(1.0);
    let mut out = Vec::with_capacity(est.len().saturating_sub(rigid));
    for (j, &guess) in est.iter().enumerate().skip(rigid) {
        if !(guess.is_finite() && guess > 0.0) {
            return None;
        }
        let mut sigma = dd(guess);
        let mut proven = None;
        for n in 1..=NEWTON_STEPS {
            let step = newton_step(sigma)?;
            let next = sigma - step;
            // A step that leaves (σ/2, 2σ) has not found this eigenvalue.
            if !(next.hi() > 0.5 * sigma.hi() && next.hi() < 2.0 * sigma.hi()) {
                return None;
            }
            sigma = next;
            // After a step below NEWTON_SMALL the next would be far below
            // the bracket: try the proof now, and step on where it fails.
            if n == NEWTON_STEPS || step.hi().abs() <= NEWTON_SMALL * sigma.hi() {
                let below = sigma * (one - h);
                let above = sigma * (one + h);
                if count_below(below) <= j && count_below(above) > j {
                    proven = Some(((below + above) * 0.5).hi());
                    break;
                }
            }
        }
        out.push(proven?);
    }
    Some(out)
}

/// The nonzero damped roots, `2·DOF − zeros` of them, each proven to a
/// disc of relative radius [`DISC_REL`] holding exactly that root, real
/// roots with Im λ exactly 0; `None` where the proof fails.
pub(super) fn damped_roots(chain: &Chain, zeros: usize) -> Option<Vec<Complex64>> {
    let n = 2 * DOF - zeros;
    if n == 0 {
        return Some(Vec::new());
    }
    let c = Chain64::of(chain);
    let approx = aberth_f64(|z| c.log_derivative(z), &chain.det_coefficients(), zeros)?;
    prove_roots(|z| chain.continuant_bounded(z), zeros, &approx)
}

/// p(z), p'(z) and bounds on their rounding, on one scale (see
/// `Chain::continuant_bounded`).
pub(super) type Bounded = Option<(Cdd, Cdd, f64, f64)>;

/// The approximations `approx` of the nonzero damped roots proven (and
/// refined by one Newton step), or `None`.
///
/// q is real, so a disc proven to hold a root holds, mirrored in the real
/// axis, the conjugate root: only the approximations above the real axis
/// and those near it are evaluated, and those below take the mirror images
/// of those above (as many, or the proof fails).
pub(super) fn prove_roots(
    bounded: impl Fn(Cdd) -> Bounded,
    zeros: usize,
    approx: &[Complex64],
) -> Option<Vec<Complex64>> {
    let n = approx.len();
    let near_real = |z: &Complex64| z.im.abs() <= MIRROR_REL * z.norm();
    let upper = approx
        .iter()
        .filter(|z| z.im > 0.0 && !near_real(z))
        .count();
    let lower = approx
        .iter()
        .filter(|z| z.im < 0.0 && !near_real(z))
        .count();
    if upper != lower {
        return None;
    }
    let mut centre = Vec::with_capacity(n);
    let mut radius = Vec::with_capacity(n);
    for &z in approx.iter().filter(|z| z.im >= 0.0 || near_real(z)) {
        let z = Cdd::new(dd(z.re), dd(z.im));
        let (step, rho) = disc(&bounded, zeros, n, z)?;
        let next = z - step;
        // Proven around z, the Newton point is within rho + |step| of the
        // root; where that is not small enough, the proof is tried again
        // around the Newton point (its disc is about the square smaller).
        let (point, rho) = if rho + cnorm(step) <= DISC_REL * cnorm(z) {
            (next, rho + cnorm(step))
        } else {
            let (_, rho) = disc(&bounded, zeros, n, next)?;
            (next, rho)
        };
        let point = to_c64(point);
        // Rounding to f64 moves the point by at most 1.2e-16 of itself.
        let rho = rho + 2.3e-16 * point.norm();
        if rho.is_nan() || rho > DISC_REL * point.norm() {
            return None;
        }
        centre.push(point);
        radius.push(rho);
    }
    for k in 0..centre.len() {
        if centre[k].im > 0.0 && !near_real(&centre[k]) {
            centre.push(centre[k].conj());
            radius.push(radius[k]);
        }
    }
    if centre.len() != n {
        return None;
    }
    let mut refined = centre.clone();
    let apart = |a: Complex64, ra: f64, b: Complex64, rb: f64| (a - b).norm() > ra + rb;
    for i in 0..n {
        for j in i + 1..n {
            if !apart(centre[i], radius[i], centre[j], radius[j]) {
                return None;
            }
        }
    }
    for i in 0..n {
        let z = centre[i];
        if z.im.abs() <= radius[i] {
            // The disc meets the real axis: its root is real if the mirror
            // disc meets no other.
            let mirror = z.conj();
            if (0..n).any(|j| j != i && !apart(mirror, radius[i], centre[j], radius[j])) {
                return None;
            }
            refined[i].im = 0.0;
        } else if refined[i].im.abs() <= super::REAL_REL * refined[i].norm() {
            // Proven complex but closer to the axis than the tables tell
            // apart from real: the double-double path decides.
            return None;
        }
    }
    Some(refined)
}

/// The Newton step `q/q'` at z and the radius of a disc around z proven
/// to hold a root of q (`q = p/z^zeros`, degree n): `n |q/q'|`, from the
/// computed p and p' less and plus their rounding bounds.
fn disc(bounded: &impl Fn(Cdd) -> Bounded, zeros: usize, n: usize, z: Cdd) -> Option<(Cdd, f64)> {
    let (p, pp, e, ep) = bounded(z)?;
    // q/q' = p / (p' − r p/z).
    let (dq, lost) = if zeros > 0 {
        let r = Cdd::new(dd(zeros as f64), dd(0.0));
        (pp - cdiv(r * p, z), zeros as f64 * e / cnorm(z))
    } else {
        (pp, 0.0)
    };
    let below = cnorm(dq) - ep - lost;
    if below.is_nan() || below <= 0.0 {
        return None;
    }
    let rho = RADIUS_MARGIN * n as f64 * (cnorm(p) + e) / below;
    rho.is_finite().then(|| (cdiv(p, dq), rho))
}

/// The nonzero roots of a polynomial with the coefficients `coeffs`
/// (lowest power first) and the logarithmic derivative `log_derivative`
/// (of the whole polynomial, the `zeros` roots at 0 included), by the
/// Ehrlich–Aberth iteration in complex f64 from the Newton-polygon start;
/// `None` where they do not settle.
pub(super) fn aberth_f64(
    log_derivative: impl Fn(Complex64) -> Option<Complex64>,
    coeffs: &[f64],
    zeros: usize,
) -> Option<Vec<Complex64>> {
    let degree = coeffs.len() - 1;
    let n = degree - zeros;
    let mut z = newton_polygon_start(&coeffs[zeros..=degree]);
    let mut done = vec![false; n];
    let mut last = vec![f64::INFINITY; n];
    for _ in 0..SWEEPS_F64 {
        for i in 0..n {
            if done[i] {
                continue;
            }
            let zi = z[i];
            let mut ld = log_derivative(zi)?;
            if zeros > 0 {
                ld -= zeros as f64 / zi;
            }
            let newton = 1.0 / ld;
            let repel: Complex64 = z
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, zj)| 1.0 / (zi - zj))
                .sum();
            let w = newton / (1.0 - newton * repel);
            let next = zi - w;
            if !(next.re.is_finite() && next.im.is_finite()) {
                return None;
            }
            z[i] = next;
            // Settled, or stalled at f64's noise (what is left of the
            // accuracy the proof decides).
            // From the squared moduli (no hypot): the roots lie far inside
            // the range where squares neither overflow nor underflow, and
            // where one did not, the proof still decides.
            let rel = (w.norm_sqr() / next.norm_sqr()).sqrt();
            if rel <= SETTLED_F64 || (rel < STALL_F64 && rel > 0.5 * last[i]) {
                done[i] = true;
            }
            last[i] = rel;
        }
        if done.iter().all(|d| *d) {
            return Some(z);
        }
    }
    None
}

/// The chain's entries rounded to f64, for the f64 iteration.
struct Chain64 {
    m: ([f64; 5], [f64; 4]),
    c: ([f64; 5], [f64; 4]),
    k: ([f64; 5], [f64; 4]),
}

impl Chain64 {
    fn of(chain: &Chain) -> Chain64 {
        let round = |(d, o): &([Dd; 5], [Dd; 4])| (d.map(|x| x.hi()), o.map(|x| x.hi()));
        Chain64 {
            m: round(&chain.m),
            c: round(&chain.c),
            k: round(&chain.k),
        }
    }

    /// `p'(z)/p(z)`, as [`Chain::log_derivative`] in f64.
    fn log_derivative(&self, z: Complex64) -> Option<Complex64> {
        let (p, pp, _) = continuant(|i, diag| {
            let pick = |(d, o): &([f64; 5], [f64; 4])| if diag { d[i] } else { o[i] };
            let (m, c, k) = (pick(&self.m), pick(&self.c), pick(&self.k));
            ((z * m + c) * z + k, z * (2.0 * m) + c)
        });
        let ld = pp / p;
        (ld.re.is_finite() && ld.im.is_finite() && ld != Complex64::new(0.0, 0.0)).then_some(ld)
    }
}

impl Chain {
    /// The Newton step `f/f'` for `f(σ) = det(K − σM)`, by the
    /// [`continuant`] in double-double; `None` where f' = 0.
    fn det_newton_step(&self, sigma: Dd) -> Option<Dd> {
        let (f, fp, _) = continuant(|i, diag| {
            let (m, _, k) = self.entries(i, diag);
            (k - sigma * m, -m)
        });
        if fp.hi() == 0.0 || !fp.hi().is_finite() {
            return None;
        }
        let step = ddiv(f, fp);
        step.hi().is_finite().then_some(step)
    }

    /// `p(z)` and `p'(z)` from [`Chain::continuant`] (both times the same
    /// power of two), with bounds on their rounding errors on that scale:
    /// [`ROUNDING`] times a running bound on the magnitudes of the
    /// continuant's terms (entries bounded by `|z|²|m| + |z||c| + |k|`),
    /// computed in f64. `None` where a magnitude leaves f64's range.
    fn continuant_bounded(&self, z: Cdd) -> Option<(Cdd, Cdd, f64, f64)> {
        let r = cnorm(z);
        let bound = |i: usize, diag: bool| {
            let (m, c, k) = self.entries(i, diag);
            let (m, c, k) = (m.hi().abs(), c.hi().abs(), k.hi().abs());
            ((r * m + c) * r + k, 2.0 * r * m + c)
        };
        // Magnitudes of (P_{k−2}, P'_{k−2}) and (P_{k−1}, P'_{k−1}), times
        // 2^shift (their own power of two, as the values have theirs).
        let mut before = (1.0, 0.0);
        let mut current = bound(0, true);
        let mut shift = 0;
        for i in 1..5 {
            let (a, ap) = bound(i, true);
            let (b, bp) = bound(i - 1, false);
            let next = (
                a * current.0 + b * b * before.0,
                ap * current.0 + a * current.1 + 2.0 * b * bp * before.0 + b * b * before.1,
            );
            before = current;
            current = next;
            let size = current.0.max(current.1);
            if size > 1e100 {
                let e = -size.log2().round() as i32;
                shift += e;
                let f = 2f64.powi(e);
                before = (before.0 * f, before.1 * f);
                current = (current.0 * f, current.1 * f);
            }
        }
        let (p, pp, p_shift) = self.continuant(z);
        let to_values = 2f64.powi(p_shift - shift);
        let (e, ep) = (
            ROUNDING * current.0 * to_values,
            ROUNDING * current.1 * to_values,
        );
        (e.is_finite() && ep.is_finite() && cnorm(p).is_finite() && cnorm(pp).is_finite())
            .then_some((p, pp, e, ep))
    }
}

#[cfg(test)]
mod tests {
    fn prove_chain(chain: &Chain, est: &[f64], rigid: usize) -> Option<Vec<f64>> {
        prove_sigmas(
            |s| chain.det_newton_step(s),
            |s| chain.count_below(s),
            est,
            rigid,
        )
    }

    use super::*;
    use crate::physics::model::Model;
    use crate::physics::params::{ParamKey, ParamValues, Params};

    fn lin_of(edit: impl FnOnce(&mut ParamValues)) -> ChainLinear {
        let mut v = Params::preset("report").expect("report").values();
        edit(&mut v);
        Model::new(Params::new(v).expect("valid")).linearise()
    }

    /// Arms the fast path must prove: the report arm, others of ordinary
    /// spread, and one with stiffnesses 1e8 apart.
    fn ordinary() -> Vec<ChainLinear> {
        vec![
            lin_of(|_| {}),
            lin_of(|v| v.set(ParamKey::ThetaEq, 1.2)),
            lin_of(|v| {
                v.set(ParamKey::K3, 5e7);
                v.set(ParamKey::M2, 0.05);
            }),
            lin_of(|v| {
                v.set(ParamKey::K1, 1e10);
                v.set(ParamKey::K4, 100.0);
            }),
        ]
    }

    #[test]
    fn the_fast_path_proves_ordinary_arms_and_agrees_with_the_slow_one() {
        for lin in ordinary() {
            let chain = Chain::of(&lin.params);
            let fast = undamped_eigenvalues(&chain, &lin, 0).expect("proven");
            let slow = super::super::undamped_eigenvalues(&chain, 0).expect("bisection");
            for (a, b) in fast.iter().zip(&slow) {
                // Both lie within 1e-17 of the same eigenvalue, each
                // rounded to f64 (1.1e-16): 2.5e-16 apart at most.
                assert!((a - b).abs() <= 2.5e-16 * b, "{a:e} vs {b:e}");
            }
            let fast = damped_roots(&chain, 0).expect("proven");
            let slow = super::super::damped_roots(&chain, 0).expect("aberth");
            assert_eq!(fast.len(), 10);
            for z in &fast {
                let near = slow
                    .iter()
                    .map(|w| (w - z).norm())
                    .fold(f64::INFINITY, f64::min);
                // The proven disc (DISC_REL) and the slow path's own
                // rounding; measured far below, near 1e-16.
                assert!(near <= 2.0 * DISC_REL * z.norm(), "{z}: {near:e}");
            }
        }
    }

    #[test]
    fn a_wrong_estimate_fails_the_proof() {
        let lin = lin_of(|_| {});
        let chain = Chain::of(&lin.params);
        let slow = super::super::undamped_eigenvalues(&chain, 0).expect("bisection");
        assert!(prove_chain(&chain, &slow, 0).is_some());
        // The first eigenvalue given twice: Newton finds it again for the
        // second slot, where the count says it is the first.
        let mut twice = slow.clone();
        twice[1] = twice[0];
        assert_eq!(prove_chain(&chain, &twice, 0), None);
        let roots = super::super::damped_roots(&chain, 0).expect("aberth");
        assert!(prove_roots(|z| chain.continuant_bounded(z), 0, &roots).is_some());
        // One root off by 1e-6 of itself: its disc is 1e-5 wide. (One
        // above the real axis: one below is not evaluated but mirrored.)
        let mut off = roots.clone();
        let above = (0..off.len()).find(|&k| off[k].im > 0.0).expect("a pair");
        off[above] *= 1.0 + 1e-6;
        assert_eq!(prove_roots(|z| chain.continuant_bounded(z), 0, &off), None);
        // Two approximations of one root: the discs overlap.
        let mut same = roots;
        let ups: Vec<usize> = (0..same.len()).filter(|&k| same[k].im > 0.0).collect();
        same[ups[0]] = same[ups[1]];
        assert_eq!(prove_roots(|z| chain.continuant_bounded(z), 0, &same), None);
    }

    #[test]
    fn a_double_root_is_left_to_the_slow_path() {
        // Critical damping of the decoupled y3 (see the modal tests).
        let lin = lin_of(|v| v.set(ParamKey::C5, 2.0 * (40225.0f64 * 2.1).sqrt()));
        let chain = Chain::of(&lin.params);
        assert_eq!(damped_roots(&chain, 0), None);
    }
}
