//! Modes as one parameter varies, each followed as one physical mode.
//!
//! A parameter sweep solves the modes ([`crate::physics::modal`]) at each value of
//! one key of a model. Sorting by frequency at each step would swap two modes
//! where their frequencies cross; instead each *curve* follows a shape. From
//! one step to the next, every curve is matched to one of the new modes by
//! the mass-weighted modal assurance criterion
//!
//! `MAC_M(a, b) = |aᴴ M b|² / ((aᴴ M a)(bᴴ M b))`, M the mass matrix of the
//! new step,
//!
//! and the matching is the assignment that maximises the total MAC, found
//! exactly (a dynamic programme over subsets: the optimum of all 5! = 120
//! permutations for five modes, and of the partial matchings where the
//! number of damped entries changes). Weighting by M makes distinct modes of
//! one step exactly orthogonal (MAC 0) and puts metres and radians on one
//! footing (kinetic energy). Damped modes are tracked the same way by their
//! complex shapes; a complex pair that turns into two real (overdamped)
//! eigenvalues adds a curve, which starts where the new entry appears.
//!
//! Every step's parameters are validated before any mode is solved, so a bad
//! value anywhere along the range is one error naming its step.
//!
//! A sweep ([`sweep_modes`], keys `PART.FIELD`, shapes over
//! [`Linear::coordinates`]) tracks by the assignment on the MAC,
//! weighted by each step's own mass matrix; [`retrack`] is the same
//! tracking for the explorer's edits.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rayon::prelude::*;

use crate::physics::modal::{
    DampedMode, ModalError, Modes, UndampedMode, complex_mass, mass_mac_complex, network_modes,
};
use crate::physics::network::linear::Linear;
use crate::physics::network::{Key, Network, NetworkError};

/// Largest number of steps one sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// Why a sweep could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The range or the number of points breaks a rule.
    #[error("sweep of `{key}` from {from} to {to} in {points} points: {rule}")]
    BadRange {
        /// The parameter swept.
        key: String,
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of steps.
        points: usize,
        /// The rule, in words.
        rule: String,
    },
    /// A step's model breaks a rule of the model file.
    #[error("sweep step {step} of {count}: {error}")]
    Step {
        /// The step, 1-based.
        step: usize,
        /// Number of steps.
        count: usize,
        /// The rule it breaks (naming key and value); part of the message
        /// (boxed: it is large).
        error: Box<NetworkError>,
    },
    /// A step's modal analysis failed.
    #[error("sweep step {step} of {count} ({key} = {value}): {error}")]
    Modal {
        /// The step, 1-based.
        step: usize,
        /// Number of steps.
        count: usize,
        /// The parameter swept.
        key: String,
        /// Its value at this step.
        value: f64,
        /// The failure; part of the message.
        error: ModalError,
    },
}

/// The values of a sweep: `points` values from `from` to `to` (both
/// included, exactly), evenly spaced, or evenly in log with `log`; the
/// values between are rounded to 15 significant digits.
pub fn sweep_values(
    key: impl std::fmt::Display,
    from: f64,
    to: f64,
    points: usize,
    log: bool,
) -> Result<Vec<f64>, SweepError> {
    let bad = |rule: &str| SweepError::BadRange {
        key: key.to_string(),
        from,
        to,
        points,
        rule: rule.to_owned(),
    };
    if !(from.is_finite() && to.is_finite()) {
        return Err(bad("both ends must be finite"));
    }
    if from == to {
        return Err(bad("the ends must differ"));
    }
    if points < 2 {
        return Err(bad("a sweep needs at least 2 points"));
    }
    if points > MAX_POINTS {
        return Err(bad(&format!("a sweep has at most {MAX_POINTS} points")));
    }
    if log && !(from > 0.0 && to > 0.0) {
        return Err(bad("a log sweep needs both ends > 0"));
    }
    let last = (points - 1) as f64;
    let at = |i: usize| -> f64 {
        let u = i as f64 / last;
        let x = if log {
            (from.ln() + (to.ln() - from.ln()) * u).exp()
        } else {
            from + (to - from) * u
        };
        // Rounded to 15 significant digits, so that 0.1 → 0.4 in 7 steps
        // gives 0.35 rather than 0.35000000000000003 in tables and messages
        // (a change below 1e-15 relative).
        format!("{x:.14e}").parse().unwrap_or(x)
    };
    Ok((0..points)
        .map(|i| match i {
            0 => from,
            _ if i == points - 1 => to,
            _ => at(i),
        })
        .collect())
}

/// The modes at one step of a sweep, and which of them each curve follows.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStep {
    /// The parameter's value.
    pub value: f64,
    /// The modes at this value, in their usual order (ascending).
    pub modes: Modes,
    /// For each undamped curve, the index of its mode in `modes.undamped`.
    pub undamped_order: Vec<usize>,
    /// For each undamped curve, the mass-weighted MAC with its shape at the
    /// previous step (`None` at the first step).
    pub undamped_mac: Vec<Option<f64>>,
    /// For each damped curve, the index of its entry in `modes.damped`, or
    /// `None` where the curve has no entry at this step.
    pub damped_order: Vec<Option<usize>>,
    /// For each damped curve, the mass-weighted MAC with its last shape
    /// (`None` at its first step or where it has no entry).
    pub damped_mac: Vec<Option<f64>>,
}

impl SweepStep {
    /// The undamped mode curve `curve` follows at this step.
    pub fn undamped(&self, curve: usize) -> &UndampedMode<DVector<f64>> {
        &self.modes.undamped[self.undamped_order[curve]]
    }

    /// The damped entry curve `curve` follows at this step, if any.
    pub fn damped(&self, curve: usize) -> Option<&DampedMode<DVector<Complex64>>> {
        self.damped_order[curve].map(|i| &self.modes.damped[i])
    }
}

/// A network's key in a sweep, with its name in that network.
#[derive(Debug, Clone, PartialEq)]
pub struct SweptName {
    /// The key.
    pub key: Key,
    /// `PART.FIELD`.
    pub name: String,
}

impl SweptName {
    /// The key's SI unit.
    pub fn unit(&self) -> &'static str {
        self.key.field.unit()
    }
}

/// A whole sweep of a model's modes along one of its keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The key swept.
    pub key: SweptName,
    /// The steps, in sweep order.
    pub steps: Vec<SweepStep>,
}

impl Sweep {
    /// Number of undamped curves (the degrees of freedom).
    pub fn undamped_curves(&self) -> usize {
        self.steps.first().map_or(0, |s| s.undamped_order.len())
    }

    /// Number of damped curves: the most damped entries any step has.
    pub fn damped_curves(&self) -> usize {
        self.steps.first().map_or(0, |s| s.damped_order.len())
    }

    /// For each damped curve, the undamped curve of the same physical mode:
    /// the assignment maximising the mass-weighted MAC of their shapes at
    /// the first step (`base` is the model the sweep varied). A plot gives
    /// a pair one colour; an extra (overdamped) curve gets none.
    pub fn damped_pairing(&self, base: &Network) -> Result<Vec<Option<usize>>, SweepError> {
        let Some(first) = self.steps.first() else {
            return Ok(Vec::new());
        };
        let net = base
            .with(self.key.key, first.value)
            .map_err(|error| SweepError::Step {
                step: 1,
                count: self.steps.len(),
                error: Box::new(error),
            })?;
        let mc = complex_mass(&Linear::new(&net).m);
        let weights = DMatrix::from_fn(self.damped_curves(), self.undamped_curves(), |d, u| {
            first.damped(d).map_or(0.0, |dm| {
                mass_mac_complex(&mc, &complex(&first.undamped(u).shape), &dm.shape)
            })
        });
        Ok(best_assignment(&weights))
    }
}

/// Solves and tracks the modes of `base` with `key` set to each of
/// `values`: every step's model checked against the model file's rules
/// before any is solved.
pub fn sweep_modes(base: &Network, key: Key, values: &[f64]) -> Result<Sweep, SweepError> {
    let count = values.len();
    let nets: Vec<Network> = values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            base.with(key, v).map_err(|error| SweepError::Step {
                step: i + 1,
                count,
                error: Box::new(error),
            })
        })
        .collect::<Result<_, _>>()?;
    let name = base.key_name(key);
    // M made complex once per step: the tracker weighs every curve
    // against every entry with it.
    type Solved = (DMatrix<Complex64>, Modes);
    let solved: Vec<Result<Solved, SweepError>> = nets
        .par_iter()
        .enumerate()
        .map(|(i, n)| {
            let lin = Linear::new(n);
            let modes = network_modes(&lin).map_err(|error| SweepError::Modal {
                step: i + 1,
                count,
                key: name.clone(),
                value: values[i],
                error,
            })?;
            Ok((complex_mass(&lin.m), modes))
        })
        .collect();
    let solved: Vec<Solved> = solved.into_iter().collect::<Result<_, _>>()?;
    let steps = tracked(values, solved);
    Ok(Sweep {
        key: SweptName { key, name },
        steps,
    })
}

/// A real shape as a complex one, component by component.
pub fn complex(shape: &DVector<f64>) -> DVector<Complex64> {
    shape.map(|x| Complex64::new(x, 0.0))
}

/// The steps of a sweep from each step's (complex) mass matrix and
/// modes: every curve followed by the assignment of largest total
/// mass-weighted MAC (weighted by that step's mass matrix).
fn tracked(values: &[f64], solved: Vec<(DMatrix<Complex64>, Modes)>) -> Vec<SweepStep> {
    let undamped_curves = solved.first().map_or(0, |(_, m)| m.undamped.len());
    let damped_curves = solved
        .iter()
        .map(|(_, m)| m.damped.len())
        .max()
        .unwrap_or(0);
    let mut steps = Vec::with_capacity(values.len());
    let mut last_real: Vec<Option<DVector<Complex64>>> = vec![None; undamped_curves];
    let mut last_complex: Vec<Option<DVector<Complex64>>> = vec![None; damped_curves];
    for (&value, (m, modes)) in values.iter().zip(solved) {
        let real: Vec<_> = modes.undamped.iter().map(|u| complex(&u.shape)).collect();
        let shapes: Vec<_> = modes.damped.iter().map(|d| d.shape.clone()).collect();
        let mac = |a: &DVector<Complex64>, b: &DVector<Complex64>| mass_mac_complex(&m, a, b);
        let (undamped_order, undamped_mac) = track(&mut last_real, &real, mac);
        let (damped_order, damped_mac) = track(&mut last_complex, &shapes, mac);
        steps.push(SweepStep {
            value,
            modes,
            undamped_order: undamped_order
                .into_iter()
                .map(|o| o.expect("every step has as many undamped modes as curves"))
                .collect(),
            undamped_mac,
            damped_order,
            damped_mac,
        });
    }
    steps
}

/// New track orders after a re-solve (the explorer's mode numbers):
/// `order.0[t]` (`order.1[t]`) is the index in `prev.undamped`
/// (`prev.damped`) of track t; each track is matched to a mode of `modes`
/// as a sweep's curves are (by the largest total `mac`), the
/// modes no track took are appended in sorted order, and a track that
/// lost its mode drops.
pub fn retrack(
    prev: &Modes,
    order: (&[usize], &[usize]),
    modes: &Modes,
    mac: impl Fn(&DVector<Complex64>, &DVector<Complex64>) -> f64,
) -> (Vec<usize>, Vec<usize>) {
    let follow = |last: Vec<DVector<Complex64>>, shapes: Vec<DVector<Complex64>>| {
        let mut last: Vec<Option<_>> = last.into_iter().map(Some).collect();
        let (taken, _) = track(&mut last, &shapes, &mac);
        let mut out: Vec<usize> = taken.into_iter().flatten().collect();
        for j in 0..shapes.len() {
            if !out.contains(&j) {
                out.push(j);
            }
        }
        out
    };
    let real = |m: &Modes, i: usize| complex(&m.undamped[i].shape);
    let undamped = follow(
        order.0.iter().map(|&i| real(prev, i)).collect(),
        (0..modes.undamped.len()).map(|i| real(modes, i)).collect(),
    );
    let damped = follow(
        order
            .1
            .iter()
            .map(|&i| prev.damped[i].shape.clone())
            .collect(),
        modes.damped.iter().map(|d| d.shape.clone()).collect(),
    );
    (undamped, damped)
}

/// Matches the curves (their last shapes, `None` before a curve's first
/// entry) to the new `shapes` by `mac`, updates the last shapes, and
/// returns each curve's entry and MAC.
fn track<C: Clone>(
    last: &mut [Option<C>],
    shapes: &[C],
    mac: impl Fn(&C, &C) -> f64,
) -> (Vec<Option<usize>>, Vec<Option<f64>>) {
    let first = last.iter().all(Option::is_none);
    let order: Vec<Option<usize>> = if first {
        // The first step defines the curves: curve c is entry c.
        (0..last.len())
            .map(|c| (c < shapes.len()).then_some(c))
            .collect()
    } else {
        let weights = DMatrix::from_fn(last.len(), shapes.len(), |c, j| {
            last[c].as_ref().map_or(0.0, |a| mac(a, &shapes[j]))
        });
        best_assignment(&weights)
    };
    let macs = order
        .iter()
        .enumerate()
        .map(|(c, o)| match (o, &last[c]) {
            (Some(j), Some(a)) => Some(mac(a, &shapes[*j])),
            _ => None,
        })
        .collect();
    for (c, o) in order.iter().enumerate() {
        if let Some(j) = o {
            last[c] = Some(shapes[*j].clone());
        }
    }
    (order, macs)
}

/// The assignment of rows (curves) to distinct columns (entries) with the
/// largest total weight, among those that assign min(rows, columns) pairs:
/// `result[row]` is its column or `None`. Exact either way: up to
/// [`SUBSET_COLUMNS`] columns (every assignment of the seed arm, whose
/// modes have at most 10 damped entries) by dynamic programming over the
/// subsets of columns used (rows · 2^columns states), ties going to the
/// first row taking the lowest column, so the result is deterministic;
/// beyond (a network's up to 22 entries), by the Hungarian method
/// ([`hungarian`], O(n³)).
pub fn best_assignment(weights: &DMatrix<f64>) -> Vec<Option<usize>> {
    let (rows, cols) = weights.shape();
    if cols > SUBSET_COLUMNS {
        return hungarian(weights);
    }
    let states = 1usize << cols;
    let target = rows.min(cols);
    // best[mask] after the rows so far; choice[row][mask] the column row took
    // (cols for none) on the best way to mask.
    let mut best = vec![f64::NEG_INFINITY; states];
    best[0] = 0.0;
    let mut choice = vec![vec![usize::MAX; states]; rows];
    for row in 0..rows {
        let mut next = vec![f64::NEG_INFINITY; states];
        for mask in 0..states {
            let here = best[mask];
            if here == f64::NEG_INFINITY {
                continue;
            }
            // Leave this row without a column.
            if here > next[mask] {
                next[mask] = here;
                choice[row][mask] = cols;
            }
            for col in 0..cols {
                let bit = 1 << col;
                if mask & bit != 0 {
                    continue;
                }
                let value = here + weights[(row, col)];
                if value > next[mask | bit] {
                    next[mask | bit] = value;
                    choice[row][mask | bit] = col;
                }
            }
        }
        best = next;
    }
    let mut mask = (0..states)
        .filter(|m| m.count_ones() as usize == target)
        .fold(None, |acc: Option<usize>, m| match acc {
            Some(a) if best[a] >= best[m] => Some(a),
            _ => Some(m),
        })
        .unwrap_or(0);
    let mut result = vec![None; rows];
    for row in (0..rows).rev() {
        let col = choice[row][mask];
        if col < cols {
            result[row] = Some(col);
            mask &= !(1 << col);
        }
    }
    result
}

/// The most columns [`best_assignment`] solves over subsets.
pub const SUBSET_COLUMNS: usize = 10;

/// The assignment of largest total weight by the Hungarian method
/// (shortest augmenting paths with potentials, on cost −weight): every
/// row of the smaller side is assigned, as in [`best_assignment`].
pub fn hungarian(weights: &DMatrix<f64>) -> Vec<Option<usize>> {
    let (rows, cols) = weights.shape();
    if rows > cols {
        // Assign each column a row, then read it back by row.
        let by_col = hungarian(&weights.transpose());
        let mut out = vec![None; rows];
        for (c, r) in by_col.iter().enumerate() {
            if let Some(r) = r {
                out[*r] = Some(c);
            }
        }
        return out;
    }
    // 1-based potentials u (rows), v (columns); way[j] the previous column
    // on the augmenting path; owner[j] the row holding column j (0: none).
    let (n, m) = (rows, cols);
    // A non-finite weight counts as no match (MACs are in [0, 1]), so a
    // free column is always reachable below.
    let cost = |i: usize, j: usize| {
        let w = weights[(i - 1, j - 1)];
        if w.is_finite() { -w } else { 0.0 }
    };
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut owner = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        owner[0] = i;
        let mut j0 = 0;
        let mut min_to = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        // Each pass marks one more column used, so at most m + 1 passes
        // reach a free column.
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let reduced = cost(i0, j) - u[i0] - v[j];
                if reduced < min_to[j] {
                    min_to[j] = reduced;
                    way[j] = j0;
                }
                if min_to[j] < delta {
                    delta = min_to[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        // Flip the path back to column 0.
        while j0 != 0 {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
        }
    }
    let mut out = vec![None; n];
    for j in 1..=m {
        if owner[j] != 0 {
            out[owner[j] - 1] = Some(j - 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::model::coord;
    use crate::physics::params::{ParamKey, Params};

    /// The report arm as a network, and its key named `name` (a flat
    /// alias).
    fn report(name: &str) -> (Network, Key) {
        let n = Network::seed(&Params::preset("report").expect("report"), Some("report"));
        let key = n.key(name).expect("a key of the seed arm");
        (n, key)
    }

    #[test]
    fn the_parallel_sweep_equals_serial_solves() {
        // Each step's modes must be exactly (bit for bit) what a serial
        // solve gives, whatever thread solved it, run after run.
        let (base, key) = report("k1");
        let values = sweep_values("handle-palm.k", 1e4, 1e6, 40, true).expect("range");
        let sweep = sweep_modes(&base, key, &values).expect("solves");
        for (step, &value) in sweep.steps.iter().zip(&values) {
            let lin = Linear::new(&base.with(key, value).expect("valid"));
            assert_eq!(
                step.modes,
                network_modes(&lin).expect("solves"),
                "k1 = {value}"
            );
        }
        let again = sweep_modes(&base, key, &values).expect("solves");
        assert_eq!(sweep, again);
    }

    /// All permutations of 0..n, for checking the assignment against brute
    /// force.
    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![Vec::new()];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for i in 0..n {
                let mut q = p.clone();
                q.insert(i, n - 1);
                out.push(q);
            }
        }
        out
    }

    #[test]
    fn retracking_keeps_each_track_on_its_mode() {
        // Tracks in any order over the same modes come back in that order;
        // a mode no track held is appended, and a track whose mode is gone
        // drops.
        let (n, _) = report("k1");
        let lin = Linear::new(&n);
        let modes = network_modes(&lin).expect("solves");
        let mc = complex_mass(&lin.m);
        let mac = |a: &DVector<Complex64>, b: &DVector<Complex64>| mass_mac_complex(&mc, a, b);
        let order = ([3, 0, 4, 1, 2], [1, 0, 2, 3, 4]);
        let (u, d) = retrack(&modes, (&order.0, &order.1), &modes, mac);
        assert_eq!((u, d), (order.0.to_vec(), order.1.to_vec()));
        let (u, _) = retrack(&modes, (&[4, 2], &[]), &modes, mac);
        assert_eq!(u, vec![4, 2, 0, 1, 3]);
        let mut fewer = modes.clone();
        fewer.undamped.truncate(2);
        let (u, _) = retrack(&modes, (&[3, 1, 0], &[]), &fewer, mac);
        assert_eq!(u, vec![1, 0]);
    }

    #[test]
    fn assignment_equals_the_best_of_all_120_permutations() {
        // A fixed pseudo-random sequence (LCG): deterministic and varied.
        let mut seed: u64 = 12345;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let perms = permutations(5);
        assert_eq!(perms.len(), 120);
        for _ in 0..200 {
            let w = DMatrix::from_fn(5, 5, |_, _| next());
            let total = |p: &[usize]| (0..5).map(|r| w[(r, p[r])]).sum::<f64>();
            let brute = perms.iter().map(|p| total(p)).fold(f64::MIN, f64::max);
            let got: Vec<usize> = best_assignment(&w)
                .into_iter()
                .map(|c| c.expect("square: every row assigned"))
                .collect();
            // Same optimum; the sums differ by rounding only.
            assert!((total(&got) - brute).abs() < 1e-12);
        }
    }

    #[test]
    fn the_hungarian_method_reaches_the_subset_optimum() {
        // Every shape up to 10 columns, the subset programme's optimum as
        // reference; a 22 x 22 one against a planted optimum.
        let mut seed: u64 = 777;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let total = |w: &DMatrix<f64>, a: &[Option<usize>]| -> f64 {
            a.iter()
                .enumerate()
                .filter_map(|(r, c)| c.map(|c| w[(r, c)]))
                .sum()
        };
        for rows in 1..=10 {
            for cols in 1..=10 {
                let w = DMatrix::from_fn(rows, cols, |_, _| next());
                let h = hungarian(&w);
                let d = best_assignment(&w);
                assert_eq!(h.iter().flatten().count(), rows.min(cols));
                let mut used: Vec<usize> = h.iter().flatten().copied().collect();
                used.sort_unstable();
                used.dedup();
                assert_eq!(used.len(), rows.min(cols), "{rows} x {cols}: distinct");
                assert!(
                    (total(&w, &h) - total(&w, &d)).abs() < 1e-12,
                    "{rows} x {cols}"
                );
            }
        }
        // A permutation whose entries are 1 among weights below 0.5 is the
        // unique optimum; best_assignment finds it past the subset limit.
        let perm: Vec<usize> = (0..22).map(|i| (i * 7 + 3) % 22).collect();
        let w = DMatrix::from_fn(22, 22, |r, c| if perm[r] == c { 1.0 } else { 0.5 * next() });
        let got = best_assignment(&w);
        assert_eq!(got, perm.iter().map(|&c| Some(c)).collect::<Vec<_>>());
        // With rows beyond columns, every column is placed once.
        let w = DMatrix::from_fn(24, 12, |r, c| if r == 2 * c { 1.0 } else { 0.1 * next() });
        let got = best_assignment(&w);
        for (r, c) in got.iter().enumerate() {
            assert_eq!(*c, (r % 2 == 0).then_some(r / 2), "row {r}");
        }
    }

    #[test]
    fn a_network_sweep_follows_its_modes_and_names_a_broken_step() {
        use crate::physics::network::builtin;
        // Model 2 zh: sweeping the palm contact's stiffness k3 leaves the
        // curve count fixed; each step equals its own modal solve.
        let base = builtin::load("iso10068-c2-zh")
            .expect("built in")
            .network("iso10068-c2-zh");
        let key = base.key("palm-contact.k").expect("palm-contact.k");
        let values = sweep_values("palm-contact.k", 1e3, 1e6, 9, true).expect("range");
        let sweep = sweep_modes(&base, key, &values).expect("solves");
        assert_eq!(sweep.key.name, "palm-contact.k");
        assert_eq!(sweep.key.unit(), "N/m");
        assert_eq!(sweep.undamped_curves(), 2);
        for (step, &v) in sweep.steps.iter().zip(&values) {
            let lin = Linear::new(&base.with(key, v).expect("valid"));
            assert_eq!(step.modes, network_modes(&lin).expect("solves"));
            for mac in step.undamped_mac.iter().flatten() {
                assert!(*mac > 0.5, "{v}: {mac}");
            }
        }
        assert_eq!(
            sweep.damped_pairing(&base).expect("valid").len(),
            sweep.damped_curves()
        );
        let e = sweep_modes(&base, key, &[1e4, -1.0]).expect_err("negative k");
        assert!(
            e.to_string()
                .starts_with("sweep step 2 of 2: palm-contact.k = -1"),
            "{e}"
        );
    }

    #[test]
    fn assignment_with_more_curves_than_entries() {
        // Three curves, two entries: both entries are placed, on the curves
        // that match them best.
        let w = DMatrix::from_row_slice(3, 2, &[0.1, 0.0, 0.0, 0.0, 0.2, 0.9]);
        assert_eq!(best_assignment(&w), vec![Some(0), None, Some(1)]);
        // Zero weight still places every entry.
        let w = DMatrix::from_row_slice(2, 1, &[0.0, 0.0]);
        assert_eq!(
            best_assignment(&w).iter().filter(|c| c.is_some()).count(),
            1
        );
    }

    #[test]
    fn values_are_spaced_with_exact_ends() {
        let v = sweep_values(ParamKey::ThetaEq, 0.5, 2.5, 5, false).expect("valid");
        assert_eq!(v, [0.5, 1.0, 1.5, 2.0, 2.5]);
        let v = sweep_values(ParamKey::K5, 1e4, 1e6, 3, true).expect("valid");
        assert_eq!(v[0], 1e4);
        assert!((v[1] - 1e5).abs() < 1e-6);
        assert_eq!(v[2], 1e6);
        let e = |from, to, n, log| {
            sweep_values(ParamKey::K5, from, to, n, log)
                .expect_err("bad")
                .to_string()
        };
        assert_eq!(
            e(0.0, 10.0, 5, true),
            "sweep of `k5` from 0 to 10 in 5 points: a log sweep needs both ends > 0"
        );
        assert!(e(1.0, 10.0, 1, false).ends_with("a sweep needs at least 2 points"));
        assert!(e(1.0, 1.0, 3, false).ends_with("the ends must differ"));
        assert!(e(1.0, f64::NAN, 3, false).ends_with("both ends must be finite"));
    }

    #[test]
    fn an_invalid_step_is_named_before_anything_is_solved() {
        let (base, key) = report("lg");
        let values = sweep_values("upper-arm.com", 0.1, 0.4, 7, false).expect("valid");
        let e = sweep_modes(&base, key, &values).expect_err("lg > l");
        assert_eq!(
            e.to_string(),
            "sweep step 6 of 7: upper-arm.com = 0.35: must be <= upper-arm.length = 0.328 (the centre of mass lies on the link)"
        );
    }

    #[test]
    fn a_decoupled_mode_is_followed_through_three_crossings() {
        // At theta_eq = pi/2 the y3 mode decouples: ω² = k5/m3 exactly, and
        // the other four modes do not depend on k5. Sweeping k5 from 1e3 to
        // 2e6 N/m moves it from 3.5 Hz to 155 Hz, across the 16.6, 105.5 and
        // 122.6 Hz modes (true crossings, no veering).
        let (base, key) = report("k5");
        let values = sweep_values("upper-arm.ky", 1e3, 2e6, 41, true).expect("valid");
        let sweep = sweep_modes(&base, key, &values).expect("valid");
        assert_eq!(sweep.undamped_curves(), 5);
        let coupled: Vec<f64> = network_modes(&Linear::new(&base))
            .expect("solves")
            .undamped
            .iter()
            .filter(|m| m.shape[coord::Y3].abs() < 1e-6 * m.shape.amax())
            .map(|m| m.omega_rad_s)
            .collect();
        assert_eq!(coupled.len(), 4);
        // At k5 = 1e3 the y3 mode is the lowest: curve 0.
        assert_eq!(sweep.steps[0].undamped_order, [0, 1, 2, 3, 4]);
        let mut y3_mode_number = Vec::new();
        for step in &sweep.steps {
            for curve in 0..5 {
                let mode = step.undamped(curve);
                if let Some(mac) = step.undamped_mac[curve] {
                    // k5 changes none of the shapes (the y3 coupling is
                    // k5 L cos(pi/2) ~ 1e-12): the MAC stays 1 to rounding.
                    assert!(mac > 1.0 - 1e-9, "curve {curve} at {}: {mac}", step.value);
                }
                let want = if curve == 0 {
                    (step.value / 2.1).sqrt()
                } else {
                    coupled[curve - 1]
                };
                // Eigenvalues good to rounding: 1e-9 relative is slack.
                assert!(
                    (mode.omega_rad_s - want).abs() < 1e-9 * want,
                    "curve {curve} at k5 = {}: {} vs {want}",
                    step.value,
                    mode.omega_rad_s
                );
            }
            y3_mode_number.push(step.undamped_order[0]);
        }
        // Sorted by frequency, the y3 mode is the 1st, then the 2nd, 3rd and
        // 4th mode: three crossings, each one step in the order.
        let mut seen = y3_mode_number.clone();
        seen.dedup();
        assert_eq!(seen, [0, 1, 2, 3]);
    }

    #[test]
    fn damped_curves_follow_the_y3_mode_across_critical_damping() {
        // The y3 mode alone: m3 y'' + c5 y' + k5 y = 0, critical at
        // c5 = 2 √(k5 m3) = 581.3 N s/m. Beyond it the pair becomes two real
        // eigenvalues, one damped entry more: a sixth curve starts.
        let (base, key) = report("c5");
        let values = sweep_values("upper-arm.cy", 50.0, 1500.0, 30, false).expect("valid");
        let sweep = sweep_modes(&base, key, &values).expect("valid");
        assert_eq!(sweep.damped_curves(), 6);
        for step in &sweep.steps {
            // Every entry belongs to exactly one curve.
            let mut taken: Vec<usize> = step.damped_order.iter().flatten().copied().collect();
            taken.sort_unstable();
            assert_eq!(taken, (0..step.modes.damped.len()).collect::<Vec<_>>());
            // The y3 curve (curve 1 at c5 = 50: 22 Hz, second by |λ|) keeps
            // the pure-y3 shape, and its eigenvalue solves the scalar
            // equation m3 λ² + c5 λ + k5 = 0.
            let d = step.damped(1).expect("the y3 curve always has an entry");
            assert!(d.shape[coord::Y3].norm() > 1.0 - 1e-9);
            let l = d.lambda;
            let residual = l * l * 2.1 + l * step.value + 40225.0;
            assert!(residual.norm() < 1e-6 * 40225.0, "c5 = {}", step.value);
        }
    }
}
