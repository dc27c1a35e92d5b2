//! The implicit integrator that takes over where the explicit one cannot
//! finish: the 3-stage Radau IIA collocation method (order 5, stage order
//! 3, L-stable: a mode far faster than the step is damped out, never
//! amplified), for the same state, samples and energy account as
//! [`crate::physics::integrate`]'s Dormand–Prince.
//!
//! **A step.** The stages `Z_i = h Σ_j a_ij f(t + c_j h, y + Z_j)` are
//! solved by simplified Newton iterations on the whole 3N-dimensional
//! system, `(I − h A ⊗ J) ΔZ = −Z + h (A ⊗ I) F(Z)`, with the Jacobian J
//! of the right-hand side by central differences once per step and one
//! dense LU per step size; at most [`NEWTON_ITERATIONS`] iterations, the
//! step halved where they do not converge. The method is stiffly accurate:
//! `y(t + h) = y + Z_3`.
//!
//! **Error control** by step doubling: each step is taken once with h and
//! twice with h/2, the two-half-steps result kept; the local error is
//! bounded by their difference (no division by 2^p − 1: under stiffness
//! the order falls to the stage order, and the bound stays honest), in the
//! same scaled r.m.s. norm and tolerances as the explicit method.
//!
//! **Samples** are step ends: a step never passes the next sample time,
//! so every sample has the step's full accuracy (the collocation
//! polynomial between steps is only of the stage order).
//!
//! Why not a crate: diffsol (the maintained Rust stiff solver) brings faer
//! and its own vector and matrix traits for what here are systems of at
//! most 24 states on nalgebra; Radau IIA is a short, fixed tableau, and
//! the tests check it against closed forms.

use nalgebra::{DMatrix, DVector};

use crate::physics::integrate::{MAX_STEPS, SimError, SolverStats, Vect, error_scale};

/// The most simplified-Newton iterations of one stage solve.
pub const NEWTON_ITERATIONS: usize = 12;

/// Radau IIA's nodes and matrix (Hairer & Wanner, IV.5, Table 5.6).
struct Tableau {
    c: [f64; 3],
    a: [[f64; 3]; 3],
}

fn tableau() -> Tableau {
    let s6 = 6.0_f64.sqrt();
    Tableau {
        c: [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0],
        a: [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ],
    }
}

/// One solved step: where it started and its stages.
struct Step<const D: usize> {
    y: Vect<D>,
    z: [Vect<D>; 3],
}

impl<const D: usize> Step<D> {
    /// The end of the step.
    fn end(&self) -> Vect<D> {
        self.y + self.z[2]
    }
}

/// The Jacobian of `f` at (t, y) over the first `dim` components, by
/// central differences.
fn jacobian<const D: usize>(
    f: &impl Fn(f64, &Vect<D>) -> Vect<D>,
    (t, y): (f64, &Vect<D>),
    (rtol, atol): (f64, &Vect<D>),
    dim: usize,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(dim, dim);
    for col in 0..dim {
        // A millionth of the component's size, or of the size its
        // tolerance stands for (atol / rtol): far above rounding, far
        // below any curvature of the motion.
        let d = 1e-6 * y[col].abs().max(atol[col] / rtol).max(1e-300);
        let (mut up, mut down) = (*y, *y);
        up[col] += d;
        down[col] -= d;
        let width = up[col] - down[col];
        let diff = (f(t, &up) - f(t, &down)) / width;
        for row in 0..dim {
            j[(row, col)] = diff[row];
        }
    }
    j
}

/// Solves one Radau IIA step of length `h` from (t, y); `None` where the
/// Newton iteration does not converge within its bound.
#[allow(
    clippy::too_many_arguments,
    reason = "one private caller; the parts are the step's own"
)]
fn radau_step<const D: usize>(
    f: &impl Fn(f64, &Vect<D>) -> Vect<D>,
    tab: &Tableau,
    (t, y): (f64, &Vect<D>),
    h: f64,
    jac: &DMatrix<f64>,
    scale: &Vect<D>,
    dim: usize,
    evaluations: &mut usize,
) -> Option<Step<D>> {
    let n = dim;
    // I − h A ⊗ J.
    let mut m = DMatrix::<f64>::identity(3 * n, 3 * n);
    for (i, row) in tab.a.iter().enumerate() {
        for (j, a) in row.iter().enumerate() {
            for r in 0..n {
                for c in 0..n {
                    m[(i * n + r, j * n + c)] -= h * a * jac[(r, c)];
                }
            }
        }
    }
    let lu = m.lu();
    let mut z = [Vect::<D>::zeros(); 3];
    let mut last_norm = f64::INFINITY;
    for _ in 0..NEWTON_ITERATIONS {
        let fz: Vec<Vect<D>> = (0..3).map(|j| f(t + tab.c[j] * h, &(y + z[j]))).collect();
        *evaluations += 3;
        let mut rhs = DVector::<f64>::zeros(3 * n);
        for i in 0..3 {
            let mut g = -z[i];
            for (j, fj) in fz.iter().enumerate() {
                g += fj * (h * tab.a[i][j]);
            }
            for r in 0..n {
                rhs[i * n + r] = g[r];
            }
        }
        let dz = lu.solve(&rhs)?;
        if !dz.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut norm2 = 0.0;
        for i in 0..3 {
            for r in 0..n {
                z[i][r] += dz[i * n + r];
                norm2 += (dz[i * n + r] / scale[r]).powi(2);
            }
        }
        let norm = (norm2 / (3 * n) as f64).sqrt();
        // Converged to a hundredth of the tolerance; diverging: give up.
        if norm <= 1e-2 {
            return Some(Step { y: *y, z });
        }
        if norm > 2.0 * last_norm {
            return None;
        }
        last_norm = norm;
    }
    None
}

/// The explicit integrator's contract (`physics::integrate::integrate`) by Radau IIA: the
/// same state, samples (`count` at `rate` Hz from 0 to `t_end`), tolerances,
/// longest step, recording and progress; the same bounds (at most
/// [`MAX_STEPS`] steps, a step that collapses is an error).
#[allow(
    clippy::too_many_arguments,
    reason = "the explicit integrator's signature, so the two are interchangeable"
)]
pub(crate) fn integrate_radau<const D: usize>(
    f: impl Fn(f64, &Vect<D>) -> Vect<D>,
    mut y: Vect<D>,
    t_end: f64,
    count: usize,
    rate: f64,
    (rtol, atol, dim): (f64, &Vect<D>, usize),
    max_step: f64,
    record: &mut impl FnMut(f64, &Vect<D>),
    progress: &mut impl FnMut(f64) -> bool,
) -> Result<SolverStats, SimError> {
    let tab = tableau();
    let mut stats = SolverStats {
        implicit: true,
        ..SolverStats::default()
    };
    let mut t = 0.0;
    let sample_at = |i: usize| (i as f64 / rate).min(t_end);
    // A first step of a hundredth of the run (or less), cut by the error
    // control from there.
    let mut h = (t_end / 100.0).min(max_step);
    record(0.0, &y);
    let mut next_sample = 1usize;
    let mut reported = 0.0;
    while next_sample < count {
        let target = sample_at(next_sample);
        if target - t <= 1e-15 * t_end {
            // Rounding put the sample on the step just ended.
            record(target, &y);
            next_sample += 1;
            continue;
        }
        if stats.steps + stats.rejected >= MAX_STEPS {
            return Err(SimError::TooManySteps {
                steps: stats.steps + stats.rejected,
                t_s: t,
            });
        }
        if h < 1e-14 * t.abs().max(1e-3) {
            return Err(SimError::StepCollapsed { t_s: t, h_s: h });
        }
        let hits = t + h >= target;
        let h_try = if hits { target - t } else { h };
        let scale = error_scale(&y, &y, rtol, atol);
        let jac = jacobian(&f, (t, &y), (rtol, atol), dim);
        stats.evaluations += 2 * dim;
        let ev = &mut stats.evaluations;
        let half = h_try / 2.0;
        let full = radau_step(&f, &tab, (t, &y), h_try, &jac, &scale, dim, ev);
        let first = radau_step(&f, &tab, (t, &y), half, &jac, &scale, dim, ev);
        let second = first.as_ref().and_then(|s| {
            let mid = s.end();
            let jac = jacobian(&f, (t + half, &mid), (rtol, atol), dim);
            *ev += 2 * dim;
            radau_step(&f, &tab, (t + half, &mid), half, &jac, &scale, dim, ev)
        });
        let (Some(full), Some(second)) = (full, second) else {
            stats.rejected += 1;
            h = h_try * 0.5;
            continue;
        };
        let y_new = second.end();
        let sc = error_scale(&y, &y_new, rtol, atol);
        let diff = y_new - full.end();
        let err = ((0..dim).map(|i| (diff[i] / sc[i]).powi(2)).sum::<f64>() / dim as f64).sqrt();
        if !err.is_finite() || !y_new.iter().all(|v| v.is_finite()) || err > 1.0 {
            stats.rejected += 1;
            h = h_try
                * if err.is_finite() {
                    (0.9 * err.powf(-1.0 / 6.0)).max(0.2)
                } else {
                    0.2
                };
            continue;
        }
        stats.steps += 1;
        (t, y) = (if hits { target } else { t + h_try }, y_new);
        if hits {
            record(target, &y);
            next_sample += 1;
        }
        if t - reported >= 0.01 * t_end {
            reported = t;
            if !progress(t / t_end) {
                return Err(SimError::Cancelled { t_s: t });
            }
        }
        // The next step from the error of this one (a step cut short to
        // meet a sample does not shrink the next).
        let grow = if err == 0.0 {
            4.0
        } else {
            (0.9 * err.powf(-1.0 / 6.0)).clamp(0.2, 4.0)
        };
        h = (h_try * grow)
            .max(if hits { h.min(h_try * 4.0) } else { 0.0 })
            .min(max_step);
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    type S = Vect<4>;

    fn run(
        f: impl Fn(f64, &S) -> S,
        y0: S,
        t_end: f64,
        count: usize,
        rtol: f64,
        atol: f64,
    ) -> (Vec<(f64, S)>, SolverStats) {
        let mut out = Vec::new();
        let stats = integrate_radau(
            f,
            y0,
            t_end,
            count,
            (count - 1) as f64 / t_end,
            (rtol, &S::repeat(atol), 4),
            t_end,
            &mut |t, y| out.push((t, *y)),
            &mut |_| true,
        )
        .expect("integrates");
        (out, stats)
    }

    #[test]
    fn the_tableau_is_radau_iia() {
        // Row sums are the nodes; the last row is the weights b, which
        // integrate polynomials up to degree 4 exactly on [0, 1].
        let tab = tableau();
        for (row, c) in tab.a.iter().zip(tab.c) {
            assert!((row.iter().sum::<f64>() - c).abs() < 1e-15);
        }
        for k in 0..5 {
            let q: f64 = (0..3).map(|j| tab.a[2][j] * tab.c[j].powi(k)).sum();
            assert!((q - 1.0 / (k + 1) as f64).abs() < 1e-15, "degree {k}");
        }
        // Stage order 3: Σ_j a_ij c_j^(k−1) = c_i^k / k for k = 1, 2, 3.
        for (i, row) in tab.a.iter().enumerate() {
            for k in 1..=3 {
                let s: f64 = (0..3).map(|j| row[j] * tab.c[j].powi(k - 1)).sum();
                assert!((s - tab.c[i].powi(k) / k as f64).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn an_oscillator_and_a_decay_match_their_closed_forms() {
        // x'' = −ω² x (ω = 300) and z' = −50 z, sampled.
        let w = 300.0;
        let f = |_t: f64, y: &S| S::new(y[1], -w * w * y[0], -50.0 * y[2], 0.0);
        let (out, _) = run(f, S::new(1e-3, 0.0, 1.0, 0.0), 0.1, 201, 1e-9, 1e-15);
        for (t, y) in &out {
            let x = 1e-3 * (w * t).cos();
            assert!((y[0] - x).abs() < 1e-10, "t = {t}: {} vs {x}", y[0]);
            let z = (-50.0 * t).exp();
            assert!((y[2] - z).abs() < 1e-7, "t = {t}");
        }
    }

    #[test]
    fn a_mode_far_faster_than_the_step_is_damped_not_amplified() {
        // Stiff: z' = −1e9 (z − cos t) with a slow forcing; the explicit
        // method needs a billion steps, this one a few hundred, and z
        // follows cos t (plus its O(1e-9) lag).
        let f = |t: f64, y: &S| S::new(-1e9 * (y[0] - t.cos()), 0.0, 0.0, 0.0);
        let (out, stats) = run(f, S::new(0.0, 0.0, 0.0, 0.0), 2.0, 41, 1e-8, 1e-12);
        assert!(stats.steps < 10_000, "{stats:?}");
        for (t, y) in out.iter().skip(1) {
            assert!((y[0] - t.cos()).abs() < 1e-7, "t = {t}: {}", y[0]);
        }
    }
}
