//! Parameter identification: the model's driving-point impedance fitted to
//! measured data or to the ISO 10068 mean by weighted nonlinear least
//! squares on log-modulus and phase.
//!
//! **Residuals.** For each point i with weight wᵢ the two residuals are
//! √wᵢ·(ln|Z_model| − ln|Z_data|) and √wᵢ·(arg Z_model − arg Z_data) in
//! radians, wrapped to (−π, π]. Log-modulus and phase are the same for
//! impedance and apparent mass (M = Z/(iΩ) divides by the same iΩ), so one
//! fit serves both kinds of data. A glove's measured transmissibility has
//! no phase ([`Target::modulus`]): its residuals are the ln-moduli alone,
//! and the same machinery fits the glove's k and c
//! ([`crate::physics::iso10819::GloveFit`]).
//!
//! **Levenberg–Marquardt in log-parameters.** The free parameters enter as
//! x = ln p, so every trial value stays positive, and a factor error counts
//! the same at any size. Bounds are a box in x; each step is projected onto
//! it (projected LM). The damping follows Nielsen's rule. The Jacobian is
//! by central differences in x (step 1e-6, error ~1e-12 relative), one-sided
//! where a neighbour would leave the valid parameter set. Each start is
//! bounded at [`FitOptions::max_iterations`] iterations; the report says
//! whether the projected gradient and the step vanished before the bound.
//! Several starts (the given values, then a Kronecker sequence over the
//! box) guard against local minima; the best is kept.
//!
//! **Uncertainty.** At the optimum, cov(x) = s²(JᵀJ)⁺ with
//! s² = ‖r‖²/(m − n) (m residuals, n free parameters), and the standard
//! error of p is p·σₓ (first order). A parameter is *not identifiable*
//! from the data when its σₓ exceeds 1 (the data do not fix it to within a
//! factor e) or when it lies along a direction of J whose singular value is
//! below 1e-8 of the largest (the data cannot tell it from the others).
//! Neither says anything useful of a parameter stopped at a bound, which is
//! flagged instead.
//!
//! The code is written here rather than taken from the
//! `levenberg-marquardt` crate because the bounds, the invalid-set
//! rejection (lg ≤ l), the cancel and progress hooks of the app, and the
//! identifiability report all sit inside the iteration.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::physics::iso10068::{Axis, reference};
use crate::physics::measured::DrivingPointData;
use crate::physics::network::linear::Linear;
use crate::physics::network::response::Harmonic;
use crate::physics::network::{Key, Network};
use crate::physics::params::{ParamRange, readable_number};

/// A model the fit can change: its values by key, their ranges, and its
/// driving-point impedance: a [`Network`] (keys `PART.FIELD`), or a
/// glove on one ([`crate::physics::iso10819::GloveFit`]).
pub trait FitModel: Sized {
    /// What names one value.
    type Key: Copy + PartialEq + std::fmt::Debug;
    /// The value of `key`.
    fn value(&self, key: Self::Key) -> f64;
    /// The key's name as the user writes it.
    fn key_name(&self, key: Self::Key) -> String;
    /// The values `key` may take.
    fn key_range(&self, key: Self::Key) -> ParamRange;
    /// The key's SI unit.
    fn key_unit(&self, key: Self::Key) -> &'static str;
    /// The model with `values` set, checked against every rule.
    fn with_values(&self, values: &[(Self::Key, f64)]) -> Result<Self, String>;
    /// The complex quantity the fit matches at each of `hz`: the
    /// driving-point impedance (N s/m) of an arm, a glove's transmissibility
    /// ([`crate::physics::iso10819::GloveFit`]); `None` where it cannot be
    /// computed (a singular response).
    fn response(&self, hz: &[f64]) -> Option<Vec<Complex64>>;
}

impl FitModel for Network {
    type Key = Key;
    fn value(&self, key: Key) -> f64 {
        self.get(key)
    }
    fn key_name(&self, key: Key) -> String {
        Network::key_name(self, key)
    }
    fn key_range(&self, key: Key) -> ParamRange {
        key.field.range()
    }
    fn key_unit(&self, key: Key) -> &'static str {
        key.field.unit()
    }
    fn with_values(&self, values: &[(Key, f64)]) -> Result<Network, String> {
        self.with_all(values).map_err(|e| e.to_string())
    }
    fn response(&self, hz: &[f64]) -> Option<Vec<Complex64>> {
        let frf = Harmonic::new(&Linear::new(self)).sweep(hz).ok()?;
        Some(frf.impedance().to_vec())
    }
}

/// What the fit matches: per frequency, the log-modulus and the phase of
/// the impedance, and a weight.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Frequencies, Hz, ascending.
    pub hz: Vec<f64>,
    /// ln |Z| (Z in N s/m).
    pub ln_abs: Vec<f64>,
    /// arg Z, rad.
    pub phase_rad: Vec<f64>,
    /// Weights (> 0).
    pub weight: Vec<f64>,
    /// Whether the phase is matched (a transmissibility measured as a
    /// modulus only is not: the residuals are then the ln-moduli alone,
    /// and the phase's r.m.s. and residuals read 0).
    pub match_phase: bool,
}

impl Target {
    /// The points of measured data.
    pub fn from_data(data: &DrivingPointData) -> Target {
        let p = &data.points;
        Target {
            hz: p.iter().map(|d| d.hz).collect(),
            ln_abs: p.iter().map(|d| d.impedance.norm().ln()).collect(),
            phase_rad: p.iter().map(|d| d.impedance.arg()).collect(),
            weight: p.iter().map(|d| d.weight).collect(),
            match_phase: true,
        }
    }

    /// A measured modulus (a glove's transmissibility) at `hz`, with
    /// weights; no phase.
    pub fn modulus(hz: Vec<f64>, modulus: &[f64], weight: Vec<f64>) -> Target {
        Target {
            phase_rad: vec![0.0; hz.len()],
            ln_abs: modulus.iter().map(|m| m.ln()).collect(),
            hz,
            weight,
            match_phase: false,
        }
    }

    /// The ISO 10068 mean of `axis`, every band weighted alike.
    pub fn iso(axis: Axis) -> Target {
        let b = reference(axis);
        Target {
            hz: b.iter().map(|b| b.hz).collect(),
            ln_abs: b.iter().map(|b| b.abs_mean.ln()).collect(),
            phase_rad: b.iter().map(|b| b.deg_mean.to_radians()).collect(),
            weight: vec![1.0; b.len()],
            match_phase: true,
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.hz.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.hz.is_empty()
    }
}

/// One free parameter and its bounds (0 < lower < upper, in the key's
/// documented range).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeParam<K = Key> {
    /// The parameter.
    pub key: K,
    /// Lower bound, in the key's unit.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

impl FreeParam {
    /// `key` with the default bounds around `value`: a factor 100 either
    /// way, within the key's documented range.
    pub fn around(key: Key, value: f64) -> FreeParam {
        FreeParam::around_in(key, value, key.field.range())
    }
}

impl<K> FreeParam<K> {
    /// `key` with the default bounds around `value` within `r`: a factor
    /// 100 either way.
    pub fn around_in(key: K, value: f64, r: ParamRange) -> FreeParam<K> {
        let v = if value > 0.0 { value } else { r.min };
        FreeParam {
            key,
            lower: (v / 100.0).max(r.min),
            upper: (v * 100.0).min(r.max),
        }
    }
}

/// Knobs of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Iterations of one start at most.
    pub max_iterations: usize,
    /// Starts (1: only the given values).
    pub starts: usize,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            max_iterations: 200,
            starts: 6,
        }
    }
}

/// A fitted parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedParam<K = Key> {
    /// The parameter.
    pub key: K,
    /// The fitted value.
    pub value: f64,
    /// Its standard error (first order, from the Jacobian at the optimum).
    pub std_error: f64,
    /// The value the fit started from.
    pub initial: f64,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Whether the optimum sits on a bound (within 1e-9 in ln).
    pub at_bound: bool,
    /// Whether the data fix it (see the module doc).
    pub identifiable: bool,
}

/// The fit's residual at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual {
    /// Frequency, Hz.
    pub hz: f64,
    /// ln |Z_model| − ln |Z_data|.
    pub ln_abs: f64,
    /// arg Z_model − arg Z_data, degrees, wrapped to (−180, 180].
    pub phase_deg: f64,
}

/// What a fit found.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport<M: FitModel = Network> {
    /// The fitted parameter set (the fixed ones as given).
    pub params: M,
    /// The free parameters.
    pub free: Vec<FittedParam<M::Key>>,
    /// Correlation of the free parameters' estimates (n × n).
    pub correlation: DMatrix<f64>,
    /// Weighted r.m.s. of the log-modulus residuals at the optimum.
    pub rms_ln_abs: f64,
    /// Weighted r.m.s. of the phase residuals, degrees.
    pub rms_phase_deg: f64,
    /// The same of the starting values.
    pub rms_ln_abs_before: f64,
    /// The same, degrees.
    pub rms_phase_deg_before: f64,
    /// Iterations of the best start.
    pub iterations: usize,
    /// Whether the best start converged before its iteration bound.
    pub converged: bool,
    /// Starts run.
    pub starts: usize,
    /// Singular values of the Jacobian's largest over smallest.
    pub condition: f64,
    /// Residuals per point.
    pub residuals: Vec<Residual>,
}

/// Progress of a running fit, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The start running (0-based) of `starts`.
    pub start: usize,
    /// Starts in all.
    pub starts: usize,
    /// Iteration of this start.
    pub iteration: usize,
    /// Best cost ½‖r‖² so far.
    pub best_cost: f64,
}

/// Why a fit could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Nothing to fit.
    #[error("no free parameters: name at least one")]
    NoFreeParams,
    /// A key twice.
    #[error("free parameter `{0}` is named twice")]
    Duplicate(String),
    /// Fewer points than parameters.
    #[error(
        "{points} data points for {free} free parameters: a fit needs at least as many points as free parameters"
    )]
    TooFewPoints {
        /// Points.
        points: usize,
        /// Free parameters.
        free: usize,
    },
    /// Bounds that are not a positive interval in the key's range.
    #[error("bounds of `{key}` {lower}..{upper}: {rule}")]
    BadBounds {
        /// The key.
        key: String,
        /// Lower bound given.
        lower: String,
        /// Upper bound given.
        upper: String,
        /// The rule broken.
        rule: String,
    },
    /// The response could not be computed at the starting values.
    #[error("the starting parameters: {0}")]
    Start(String),
    /// The caller cancelled.
    #[error("the fit was cancelled")]
    Cancelled,
}

/// The evaluation of one parameter vector.
struct Problem<'a, M: FitModel> {
    base: &'a M,
    target: &'a Target,
    free: &'a [FreeParam<M::Key>],
    sqrt_w: Vec<f64>,
}

fn wrap(rad: f64) -> f64 {
    let w = rad.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

impl<M: FitModel> Problem<'_, M> {
    fn params(&self, x: &DVector<f64>) -> Result<M, String> {
        let values: Vec<(M::Key, f64)> = self
            .free
            .iter()
            .zip(x.iter())
            .map(|(f, xi)| (f.key, xi.exp()))
            .collect();
        self.base.with_values(&values)
    }

    /// The residual vector at `x`, or `None` where x is no valid
    /// parameter set or the response is singular.
    fn residuals(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        let params = self.params(x).ok()?;
        let t = self.target;
        let z = params.response(&t.hz)?;
        // ln-modulus and phase interleaved; the modulus alone where the
        // phase is not matched (so the residual variance counts only the
        // data there are).
        let per = if t.match_phase { 2 } else { 1 };
        let mut r = DVector::zeros(per * t.len());
        for i in 0..t.len() {
            let z: Complex64 = z[i];
            r[per * i] = self.sqrt_w[i] * (z.norm().ln() - t.ln_abs[i]);
            if t.match_phase {
                r[2 * i + 1] = self.sqrt_w[i] * wrap(z.arg() - t.phase_rad[i]);
            }
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    /// The Jacobian at `x` (whose residuals are `r`) by central
    /// differences, one-sided where a neighbour is invalid.
    fn jacobian(&self, x: &DVector<f64>, r: &DVector<f64>) -> Option<DMatrix<f64>> {
        const H: f64 = 1e-6;
        let mut j = DMatrix::zeros(r.len(), x.len());
        for k in 0..x.len() {
            let mut up = x.clone();
            up[k] += H;
            let mut down = x.clone();
            down[k] -= H;
            let col = match (self.residuals(&up), self.residuals(&down)) {
                (Some(a), Some(b)) => (a - b) / (2.0 * H),
                (Some(a), None) => (a - r) / H,
                (None, Some(b)) => (r - b) / H,
                (None, None) => return None,
            };
            j.set_column(k, &col);
        }
        Some(j)
    }

    /// Weighted r.m.s. of the log-modulus and phase (degrees) residuals.
    fn rms(&self, r: &DVector<f64>) -> (f64, f64) {
        let w: f64 = self.target.weight.iter().sum();
        let n = self.target.len();
        if !self.target.match_phase {
            return ((r.norm_squared() / w).sqrt(), 0.0);
        }
        let abs = (0..n).map(|i| r[2 * i].powi(2)).sum::<f64>() / w;
        let deg = (0..n).map(|i| r[2 * i + 1].powi(2)).sum::<f64>() / w;
        (abs.sqrt(), deg.sqrt().to_degrees())
    }
}

/// The end of one Levenberg–Marquardt run: the optimum, its residuals,
/// iterations and whether it converged.
struct Run {
    x: DVector<f64>,
    r: DVector<f64>,
    cost: f64,
    iterations: usize,
    converged: bool,
}

fn clamp(x: &DVector<f64>, lo: &DVector<f64>, hi: &DVector<f64>) -> DVector<f64> {
    DVector::from_fn(x.len(), |i, _| x[i].clamp(lo[i], hi[i]))
}

/// The projected gradient's largest component: zero at a stationary point
/// of the box-constrained problem.
fn projected_gradient(
    x: &DVector<f64>,
    g: &DVector<f64>,
    lo: &DVector<f64>,
    hi: &DVector<f64>,
) -> f64 {
    (clamp(&(x - g), lo, hi) - x).amax()
}

/// The variables held at a bound this iteration: on it, with the gradient
/// pushing outwards.
fn active(x: &DVector<f64>, g: &DVector<f64>, lo: &DVector<f64>, hi: &DVector<f64>) -> Vec<bool> {
    (0..x.len())
        .map(|i| (x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0))
        .collect()
}

/// The Levenberg–Marquardt step (JᵀJ + λ diag(JᵀJ)) δ = −g over the
/// variables not held at a bound (theirs is 0).
fn damped_step(a: &DMatrix<f64>, g: &DVector<f64>, lambda: f64, held: Vec<bool>) -> DVector<f64> {
    let idx: Vec<usize> = (0..g.len()).filter(|&i| !held[i]).collect();
    let mut step = DVector::zeros(g.len());
    if idx.is_empty() {
        return step;
    }
    let dmax = a.diagonal().max();
    let m = DMatrix::from_fn(idx.len(), idx.len(), |r, c| {
        let v = a[(idx[r], idx[c])];
        if r == c {
            v + lambda * v.max(1e-12 * dmax).max(1e-300)
        } else {
            v
        }
    });
    let rhs = DVector::from_fn(idx.len(), |r, _| -g[idx[r]]);
    if let Some(sol) = m.cholesky().map(|c| c.solve(&rhs)) {
        for (r, &i) in idx.iter().enumerate() {
            step[i] = sol[r];
        }
    }
    step
}

/// Where one Levenberg–Marquardt run stands.
struct State {
    x: DVector<f64>,
    r: DVector<f64>,
    cost: f64,
    j: DMatrix<f64>,
    /// Nielsen's damping λ and its growth factor ν.
    lambda: f64,
    nu: f64,
}

/// What one iteration did.
enum Step {
    /// Moved, or grew λ: go on.
    Going,
    /// Stationary: the step or the projected gradient vanished, or no step
    /// lowers the cost at any λ.
    Converged,
    /// No Jacobian at the new point.
    Stuck,
}

impl State {
    fn at<M: FitModel>(p: &Problem<M>, x: DVector<f64>) -> Option<State> {
        let r = p.residuals(&x)?;
        let j = p.jacobian(&x, &r)?;
        Some(State {
            cost: 0.5 * r.norm_squared(),
            x,
            r,
            j,
            lambda: 1e-3,
            nu: 2.0,
        })
    }

    /// One projected, damped Gauss–Newton step, accepted if it lowers the
    /// cost (λ shrinks by Nielsen's rule), else refused (λ grows).
    fn step<M: FitModel>(
        &mut self,
        p: &Problem<M>,
        (lo, hi): (&DVector<f64>, &DVector<f64>),
    ) -> Step {
        let g = self.j.transpose() * &self.r;
        let a = self.j.transpose() * &self.j;
        let step = damped_step(&a, &g, self.lambda, active(&self.x, &g, lo, hi));
        let x_new = clamp(&(&self.x + &step), lo, hi);
        let dx = &x_new - &self.x;
        if dx.amax() < 1e-12 || projected_gradient(&self.x, &g, lo, hi) < 1e-10 * (1.0 + self.cost)
        {
            return Step::Converged;
        }
        let predicted = -(g.dot(&dx) + 0.5 * dx.dot(&(&a * &dx)));
        let Some(r_new) = p
            .residuals(&x_new)
            .filter(|r| 0.5 * r.norm_squared() < self.cost)
        else {
            if self.lambda > 1e20 {
                // A (local) minimum to the precision of the residuals.
                return Step::Converged;
            }
            self.lambda *= self.nu;
            self.nu *= 2.0;
            return Step::Going;
        };
        let cost_new = 0.5 * r_new.norm_squared();
        let rho = (self.cost - cost_new) / predicted.max(f64::MIN_POSITIVE);
        self.lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
        self.nu = 2.0;
        let small = self.cost - cost_new < 1e-14 * self.cost;
        let Some(j) = p.jacobian(&x_new, &r_new) else {
            return Step::Stuck;
        };
        (self.x, self.r, self.cost, self.j) = (x_new, r_new, cost_new, j);
        if small && dx.amax() < 1e-9 {
            Step::Converged
        } else {
            Step::Going
        }
    }

    fn finish(self, iterations: usize, converged: bool) -> Run {
        Run {
            x: self.x,
            r: self.r,
            cost: self.cost,
            iterations,
            converged,
        }
    }
}

/// One Levenberg–Marquardt run from `x0`, at most `max_iterations`
/// iterations; `None` where `x0` gives no residuals.
fn lm_run<M: FitModel>(
    p: &Problem<M>,
    x0: DVector<f64>,
    bounds: (&DVector<f64>, &DVector<f64>),
    max_iterations: usize,
    mut on_iteration: impl FnMut(usize, f64) -> bool,
) -> Result<Option<Run>, FitError> {
    let Some(mut state) = State::at(p, x0) else {
        return Ok(None);
    };
    for it in 1..=max_iterations {
        if !on_iteration(it, state.cost) {
            return Err(FitError::Cancelled);
        }
        match state.step(p, bounds) {
            Step::Going => {}
            Step::Converged => return Ok(Some(state.finish(it, true))),
            Step::Stuck => return Ok(Some(state.finish(it, false))),
        }
    }
    Ok(Some(state.finish(max_iterations, false)))
}

/// The start points: the given values, then a Kronecker sequence over the
/// box (deterministic).
fn starts(
    x0: &DVector<f64>,
    lo: &DVector<f64>,
    hi: &DVector<f64>,
    count: usize,
) -> Vec<DVector<f64>> {
    // Fractional parts of ½ + k·αᵢ, with αᵢ = φ⁻ⁱ and φ the generalised
    // golden ratio of n dimensions, the root of φⁿ⁺¹ = φ + 1 (Roberts'
    // R-sequence); the fixed-point iteration contracts, 64 steps reach
    // f64 precision.
    let n = x0.len();
    let mut phi = 2.0f64;
    for _ in 0..64 {
        phi = (1.0 + phi).powf(1.0 / (n as f64 + 1.0));
    }
    let alpha: Vec<f64> = (1..=n).map(|i| phi.powi(-(i as i32)).fract()).collect();
    let mut out = vec![x0.clone()];
    for k in 1..count {
        out.push(DVector::from_fn(n, |i, _| {
            let u = (0.5 + k as f64 * alpha[i]).fract();
            lo[i] + u * (hi[i] - lo[i])
        }));
    }
    out
}

fn check_free<M: FitModel>(
    model: &M,
    target: &Target,
    free: &[FreeParam<M::Key>],
) -> Result<(), FitError> {
    if free.is_empty() {
        return Err(FitError::NoFreeParams);
    }
    for (i, f) in free.iter().enumerate() {
        if free[..i].iter().any(|g| g.key == f.key) {
            return Err(FitError::Duplicate(model.key_name(f.key)));
        }
        let r = model.key_range(f.key);
        let bad = |rule: String| FitError::BadBounds {
            key: model.key_name(f.key),
            lower: readable_number(f.lower),
            upper: readable_number(f.upper),
            rule,
        };
        if !(f.lower.is_finite() && f.upper.is_finite() && f.lower > 0.0 && f.lower < f.upper) {
            return Err(bad("must be finite with 0 < lower < upper".to_owned()));
        }
        if f.lower < r.min || f.upper > r.max {
            return Err(bad(format!(
                "must lie in the key's range {} to {}",
                readable_number(r.min),
                readable_number(r.max)
            )));
        }
    }
    if target.len() < free.len() {
        return Err(FitError::TooFewPoints {
            points: target.len(),
            free: free.len(),
        });
    }
    Ok(())
}

/// Fits the free parameters of `initial` to `target`. `progress` is called
/// every iteration; returning `false` cancels.
pub fn fit<M: FitModel>(
    initial: &M,
    target: &Target,
    free: &[FreeParam<M::Key>],
    opts: &FitOptions,
    mut progress: impl FnMut(&Progress) -> bool,
) -> Result<FitReport<M>, FitError> {
    check_free(initial, target, free)?;
    let problem = Problem {
        base: initial,
        target,
        free,
        sqrt_w: target.weight.iter().map(|w| w.sqrt()).collect(),
    };
    let lo = DVector::from_iterator(free.len(), free.iter().map(|f| f.lower.ln()));
    let hi = DVector::from_iterator(free.len(), free.iter().map(|f| f.upper.ln()));
    let given = DVector::from_iterator(
        free.len(),
        free.iter()
            .map(|f| initial.value(f.key).max(f64::MIN_POSITIVE).ln()),
    );
    let r_before = problem
        .residuals(&given)
        .ok_or_else(|| FitError::Start("the impedance cannot be computed".to_owned()))?;
    let x0 = clamp(&given, &lo, &hi);
    let points = starts(&x0, &lo, &hi, opts.starts.max(1));
    let mut best: Option<Run> = None;
    let count = points.len();
    for (s, start) in points.into_iter().enumerate() {
        let best_cost = best.as_ref().map_or(f64::INFINITY, |b| b.cost);
        let run = lm_run(
            &problem,
            start,
            (&lo, &hi),
            opts.max_iterations,
            |it, cost| {
                progress(&Progress {
                    start: s,
                    starts: count,
                    iteration: it,
                    best_cost: best_cost.min(cost),
                })
            },
        )?;
        if let Some(run) = run
            && best.as_ref().is_none_or(|b| run.cost < b.cost)
        {
            best = Some(run);
        }
    }
    let best =
        best.ok_or_else(|| FitError::Start("no start gives a valid parameter set".to_owned()))?;
    report(&problem, initial, &best, &r_before, (&lo, &hi), count)
}

fn report<M: FitModel>(
    p: &Problem<M>,
    initial: &M,
    best: &Run,
    r_before: &DVector<f64>,
    (lo, hi): (&DVector<f64>, &DVector<f64>),
    starts: usize,
) -> Result<FitReport<M>, FitError> {
    let params = p.params(&best.x).map_err(FitError::Start)?;
    let j = p
        .jacobian(&best.x, &best.r)
        .ok_or_else(|| FitError::Start("no Jacobian at the optimum".to_owned()))?;
    let Uncertainty {
        cov,
        weak,
        condition,
    } = uncertainty(&j, &best.r);
    let n = weak.len();
    let free: Vec<FittedParam<M::Key>> = p
        .free
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let value = best.x[i].exp();
            let sx = cov[(i, i)].max(0.0).sqrt();
            let at_bound = (best.x[i] - lo[i]).abs() < 1e-9 || (hi[i] - best.x[i]).abs() < 1e-9;
            FittedParam {
                key: f.key,
                value,
                std_error: if weak[i] { f64::INFINITY } else { value * sx },
                initial: initial.value(f.key),
                lower: f.lower,
                upper: f.upper,
                at_bound,
                identifiable: !weak[i] && sx <= 1.0,
            }
        })
        .collect();
    let sd: Vec<f64> = (0..n).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
    let correlation = DMatrix::from_fn(n, n, |i, k| {
        if i == k {
            1.0
        } else if sd[i] > 0.0 && sd[k] > 0.0 && !weak[i] && !weak[k] {
            cov[(i, k)] / (sd[i] * sd[k])
        } else {
            f64::NAN
        }
    });
    let (rms_ln_abs, rms_phase_deg) = p.rms(&best.r);
    let (rms_ln_abs_before, rms_phase_deg_before) = p.rms(r_before);
    let per = if p.target.match_phase { 2 } else { 1 };
    let residuals = (0..p.target.len())
        .map(|i| Residual {
            hz: p.target.hz[i],
            ln_abs: best.r[per * i] / p.sqrt_w[i],
            phase_deg: match p.target.match_phase {
                true => (best.r[2 * i + 1] / p.sqrt_w[i]).to_degrees(),
                false => 0.0,
            },
        })
        .collect();
    Ok(FitReport {
        params,
        free,
        correlation,
        rms_ln_abs,
        rms_phase_deg,
        rms_ln_abs_before,
        rms_phase_deg_before,
        iterations: best.iterations,
        converged: best.converged,
        starts,
        condition,
        residuals,
    })
}

/// The estimates' covariance in log-parameters, which of them lie along a
/// direction the Jacobian cannot see, and its condition number.
struct Uncertainty {
    cov: DMatrix<f64>,
    weak: Vec<bool>,
    condition: f64,
}

/// cov = s² V Σ⁻² Vᵀ from the SVD J = U Σ Vᵀ, s² = ‖r‖²/(m − n); the
/// directions with σ below 1e-8 σ_max are left out, and the parameters
/// they involve flagged.
fn uncertainty(j: &DMatrix<f64>, r: &DVector<f64>) -> Uncertainty {
    let (m, n) = j.shape();
    let s2 = r.norm_squared() / (m - n).max(1) as f64;
    let svd = j.clone().svd(false, true);
    let sv = &svd.singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    let v_t = svd.v_t.as_ref().expect("asked for V");
    let mut cov = DMatrix::zeros(n, n);
    let mut weak = vec![false; n];
    for k in 0..n {
        let vk = v_t.row(k).transpose();
        if sv[k] > 1e-8 * smax {
            cov += (&vk * vk.transpose()) * (s2 / (sv[k] * sv[k]));
        } else {
            for i in 0..n {
                weak[i] |= vk[i].abs() > 1e-3;
            }
        }
    }
    Uncertainty {
        cov,
        weak,
        condition: if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::measured::DataPoint;
    use crate::physics::model::Model;
    use crate::physics::params::{ParamKey, Params};
    use crate::physics::response::{ChainResponse, log_spaced};

    /// The seed arm by its flat keys and its chain's response: the test
    /// model of the fit's own properties (the model the product fits is a
    /// [`Network`], whose seed arm answers by the same chain).
    impl FitModel for Params {
        type Key = ParamKey;
        fn value(&self, key: ParamKey) -> f64 {
            self.get(key)
        }
        fn key_name(&self, key: ParamKey) -> String {
            key.name().to_owned()
        }
        fn key_range(&self, key: ParamKey) -> ParamRange {
            key.range()
        }
        fn key_unit(&self, key: ParamKey) -> &'static str {
            key.unit()
        }
        fn with_values(&self, values: &[(ParamKey, f64)]) -> Result<Params, String> {
            let mut v = self.values();
            for &(k, x) in values {
                v.set(k, x);
            }
            Params::new(v).map_err(|e| e.to_string())
        }
        fn response(&self, hz: &[f64]) -> Option<Vec<Complex64>> {
            let harmonic = ChainResponse::new(&Model::new(*self));
            hz.iter()
                .map(|&f| harmonic.at(f).ok().map(|p| p.impedance))
                .collect()
        }
    }

    /// `key` free around `value` in its range.
    fn around(key: ParamKey, value: f64) -> FreeParam<ParamKey> {
        FreeParam::around_in(key, value, key.range())
    }

    /// SplitMix64, then Box–Muller: a fixed stream of standard normals.
    struct Normal(u64);

    impl Normal {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn next(&mut self) -> f64 {
            let (u, v) = (self.uniform().max(1e-300), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    fn report() -> Params {
        Params::preset("report").expect("report")
    }

    /// The hidden arm: the report arm with four values changed.
    fn hidden() -> Params {
        let mut v = report().values();
        v.set(ParamKey::K1, 1.4e5);
        v.set(ParamKey::C1, 55.0);
        v.set(ParamKey::M1, 0.32);
        v.set(ParamKey::C2, 240.0);
        Params::new(v).expect("valid")
    }

    /// Impedance of `p` at 40 log-spaced frequencies, 10 to 500 Hz, with 1 %
    /// modulus and 0.5° phase noise.
    fn synthetic(p: &Params, seed: u64) -> DrivingPointData {
        let h = ChainResponse::new(&Model::new(*p));
        let mut noise = Normal(seed);
        let points = log_spaced(10.0, 500.0, 40)
            .expect("sweep")
            .into_iter()
            .map(|hz| {
                let z = h.at(hz).expect("response").impedance;
                let abs = z.norm() * (1.0 + 0.01 * noise.next());
                let arg = z.arg() + 0.5f64.to_radians() * noise.next();
                DataPoint {
                    hz,
                    impedance: Complex64::from_polar(abs, arg),
                    weight: 1.0,
                }
            })
            .collect();
        DrivingPointData {
            quantity: crate::physics::measured::Quantity::Impedance,
            points,
        }
    }

    fn free4() -> Vec<FreeParam<ParamKey>> {
        [ParamKey::K1, ParamKey::C1, ParamKey::M1, ParamKey::C2]
            .into_iter()
            .map(|k| around(k, report().get(k)))
            .collect()
    }

    fn check_recovery(data: &DrivingPointData) {
        let truth = hidden();
        let fit = fit(
            &report(),
            &Target::from_data(data),
            &free4(),
            &FitOptions::default(),
            |_| true,
        )
        .expect("fits");
        assert!(fit.converged);
        assert!(fit.rms_ln_abs_before > 0.1, "{}", fit.rms_ln_abs_before);
        // The noise itself: 1 % in modulus, 0.5° in phase.
        assert!(fit.rms_ln_abs < 0.015, "{}", fit.rms_ln_abs);
        assert!(fit.rms_phase_deg < 0.8, "{}", fit.rms_phase_deg);
        for f in &fit.free {
            let t = truth.get(f.key);
            assert!(f.identifiable && !f.at_bound, "{f:?}");
            // Recovered to a few per cent, and the standard error covers
            // the truth (3σ).
            assert!(
                (f.value - t).abs() < 0.05 * t,
                "{}: {} vs {t}",
                f.key.name(),
                f.value
            );
            assert!(
                (f.value - t).abs() < 3.0 * f.std_error,
                "{}: {} ± {} vs {t}",
                f.key.name(),
                f.value,
                f.std_error
            );
            assert!(f.std_error < 0.05 * t, "{f:?}");
        }
        for i in 0..4 {
            assert!((fit.correlation[(i, i)] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_fit_recovers_hidden_parameters_from_noisy_impedance() {
        check_recovery(&synthetic(&hidden(), 7));
    }

    #[test]
    fn a_fit_recovers_them_from_apparent_mass_too() {
        // The same data written as apparent mass M = Z/(iΩ) and read back.
        let z = synthetic(&hidden(), 11);
        let mut csv = String::from("hz,m_abs,m_deg\n");
        for p in &z.points {
            let m = p.impedance / Complex64::new(0.0, std::f64::consts::TAU * p.hz);
            csv += &format!("{},{},{}\n", p.hz, m.norm(), m.arg().to_degrees());
        }
        let data = DrivingPointData::parse("m.csv", &csv).expect("parses");
        check_recovery(&data);
    }

    #[test]
    fn a_parameter_the_data_cannot_see_is_reported_not_identifiable() {
        // At θ̃ = π/2 the shoulder's vertical spring k5 moves y3 alone, which
        // the handle's x motion does not excite: |Z| does not depend on it.
        let data = synthetic(&hidden(), 3);
        let mut free = free4();
        free.push(around(ParamKey::K5, report().k5));
        let fit = fit(
            &report(),
            &Target::from_data(&data),
            &free,
            &FitOptions::default(),
            |_| true,
        )
        .expect("fits");
        let k5 = fit.free.iter().find(|f| f.key == ParamKey::K5).expect("k5");
        assert!(!k5.identifiable, "{k5:?}");
        assert!(k5.std_error.is_infinite());
        assert!(fit.condition > 1e8, "{}", fit.condition);
        // The others are still fixed by the data.
        assert!(
            fit.free
                .iter()
                .filter(|f| f.key != ParamKey::K5)
                .all(|f| f.identifiable)
        );
    }

    #[test]
    fn bad_requests_are_refused_with_the_rule() {
        let t = Target::iso(Axis::Zh);
        let p = report();
        let e = |free: &[FreeParam<ParamKey>]| {
            fit(&p, &t, free, &FitOptions::default(), |_| true)
                .expect_err("refused")
                .to_string()
        };
        assert_eq!(e(&[]), "no free parameters: name at least one");
        let k1 = around(ParamKey::K1, p.k1);
        assert!(e(&[k1, k1]).contains("named twice"));
        let bad = FreeParam {
            lower: 5.0,
            upper: 1.0,
            ..k1
        };
        assert!(e(&[bad]).contains("0 < lower < upper"), "{}", e(&[bad]));
        let wide = FreeParam {
            lower: 1e-9,
            upper: 1.0,
            ..k1
        };
        assert!(e(&[wide]).contains("range"));
        let two = Target {
            hz: vec![10.0, 20.0],
            ln_abs: vec![5.0, 5.0],
            phase_rad: vec![0.0, 0.0],
            weight: vec![1.0, 1.0],
            match_phase: true,
        };
        let free: Vec<_> = [ParamKey::K1, ParamKey::C1, ParamKey::M1]
            .into_iter()
            .map(|k| around(k, p.get(k)))
            .collect();
        let e = fit(&p, &two, &free, &FitOptions::default(), |_| true)
            .expect_err("too few")
            .to_string();
        assert!(e.contains("2 data points for 3 free parameters"), "{e}");
    }

    #[test]
    fn the_iso10068_zh_preset_is_what_its_command_makes() {
        // The command in assets/presets/iso10068-zh.toml, run again: twelve
        // free keys, the shoulder's kt3, ct3, k4 and c4 among them, with the
        // default six starts.
        let bounds = [
            (ParamKey::M1, 0.3, 0.6),
            (ParamKey::K1, 19581.0, 1958100.0),
            (ParamKey::C1, 3.249, 324.9),
            (ParamKey::M2, 0.8, 1.6),
            (ParamKey::K2, 2360.2, 236020.0),
            (ParamKey::C2, 16.075, 1607.5),
            (ParamKey::K3, 48459.0, 4845900.0),
            (ParamKey::C3, 59.373, 5937.3),
            (ParamKey::Kt3, 0.48, 48.0),
            (ParamKey::Ct3, 0.4716, 47.16),
            (ParamKey::K4, 51532.0, 5153200.0),
            (ParamKey::C4, 13.468, 1346.8),
        ];
        let free: Vec<FreeParam<ParamKey>> = bounds
            .iter()
            .map(|&(key, lower, upper)| FreeParam { key, lower, upper })
            .collect();
        let f = fit(
            &report(),
            &Target::iso(Axis::Zh),
            &free,
            &FitOptions::default(),
            |_| true,
        )
        .expect("fits");
        assert!(f.converged);
        let preset = Params::preset("iso10068-zh").expect("preset");
        for key in ParamKey::ALL {
            let (a, b) = (f.params.get(key), preset.get(key));
            // The file's values are rounded to 6 significant digits.
            assert!(
                (a - b).abs() <= 1e-5 * b.abs(),
                "{}: {a} vs {b}",
                key.name()
            );
        }
        // The misfit the file states: 0.677 -> 0.0412, 54.3 -> 1.95 deg.
        assert!((f.rms_ln_abs_before - 0.6767).abs() < 5e-4);
        assert!((f.rms_ln_abs - 0.04124).abs() < 5e-5, "{}", f.rms_ln_abs);
        assert!(
            (f.rms_phase_deg - 1.953).abs() < 5e-3,
            "{}",
            f.rms_phase_deg
        );
        // Only the palm and forearm masses end on a bound (their lower).
        let at_bound: Vec<ParamKey> = f
            .free
            .iter()
            .filter(|p| p.at_bound)
            .map(|p| p.key)
            .collect();
        assert_eq!(at_bound, [ParamKey::M1, ParamKey::M2]);
        // c3 and kt3 are the ones the zh mean does not fix.
        let unidentified: Vec<ParamKey> = f
            .free
            .iter()
            .filter(|p| !p.at_bound && !p.identifiable)
            .map(|p| p.key)
            .collect();
        assert_eq!(unidentified, [ParamKey::C3, ParamKey::Kt3]);
    }

    #[test]
    fn a_cancelled_fit_says_so() {
        let e = fit(
            &report(),
            &Target::iso(Axis::Zh),
            &free4(),
            &FitOptions::default(),
            |p| p.iteration < 3,
        );
        assert_eq!(e, Err(FitError::Cancelled));
    }
}
