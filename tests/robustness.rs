//! The solvers across the whole parameter space: every parameter set inside
//! the documented ranges (`ParamKey::range`) must solve, with each
//! eigenvalue accurate relative to itself, and a short frequency response
//! and simulation must return finite numbers or a clear error.
//!
//! `random_parameter_sets_solve` draws `HANDARM_ROBUST_SETS` sets (default
//! 3000, a few seconds in a debug build; the full 100 000 with
//! `cargo test --release --test robustness -- --ignored`), log-uniformly over
//! each range, with one key in five at an end of its range (or 0 where an
//! element may be removed). A failure prints the set as a parameter file;
//! add it to `REGRESSIONS` when it is fixed. `HANDARM_ROBUST_TRACE=1`
//! prints each set before it is checked (to find one that runs long).

use handarm::physics::excitation::Excitation;
use handarm::physics::modal::ChainModes;
use handarm::physics::model::{ChainLinear, Model};
use handarm::physics::network::Network;
use handarm::physics::network::dynamics::simulate;
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::params::{ParamKey, ParamValues, Params};
use handarm::physics::simulate::SimOptions;
use nalgebra::{Matrix5, Vector5};
use num_complex::Complex64;

/// Parameter sets the random test once failed on, fixed since.
const REGRESSIONS: &[&str] = &[
    // the undamped variant's Aberth iteration stalled at 9e-13 (stiffnesses 1e12 and 1e-2, L = 10 m, theta_eq = 0.001)
    "m1 = 0.00025230029142146515\nm2 = 10.492805665467657\nm3 = 0.8895408286619005\nj3g = 7.109128191764783e-6\nl = 10.0\nlg = 0.09267691718016342\nk1 = 19888.786243709612\nk2 = 63233254.3883523\nk3 = 196629795842.06442\nk4 = 0.01\nk5 = 1000000000000.0\nkt3 = 0.0\nc1 = 0.001\nc2 = 1000000.0\nc3 = 28.522522558900672\nc4 = 1000000.0\nc5 = 38.965884310453895\nct3 = 1.4808669226289788\ntheta_eq = 0.001",
    // an exactly zero pivot (k1 + k2 = sigma m1) made the Sturm count overflow into NaN and lost mode 4
    "m1 = 1000.0\nm2 = 1000.0\nm3 = 4.424929351597364\nj3g = 1e-9\nl = 0.07187388038200282\nlg = 0.01008359122585418\nk1 = 1000000000000.0\nk2 = 1000000000000.0\nk3 = 26.651063709347756\nk4 = 184.21890578304536\nk5 = 2651380.868199328\nkt3 = 184455.32793924844\nc1 = 0.0019310635026106363\nc2 = 1.4739890790940355\nc3 = 0.1338335852277674\nc4 = 924.9521786231254\nc5 = 0.001\nct3 = 12.264558099603923\ntheta_eq = 1.026478580473247",
    // a damper-held free rotation gives a real root 1e23 below the largest (Aberth stalls near 1e-9)
    "m1 = 17.79781613447136\nm2 = 0.0001\nm3 = 0.41171036908941316\nj3g = 3.19262881316618\nl = 0.006147996073068751\nlg = 0.001032782209733665\nk1 = 107823.46096271808\nk2 = 0.0\nk3 = 767711434.6729358\nk4 = 8006.147138914003\nk5 = 10.402284923445782\nkt3 = 0.0\nc1 = 0.24000199188413518\nc2 = 0.012760246558155518\nc3 = 1000000.0\nc4 = 3626.7698442804535\nc5 = 1.5505072483729057\nct3 = 0.0\ntheta_eq = 0.001",
    // two frequencies 1e-10 apart: the f64 SVD of the cluster's pencil lost
    // the soft springs' residual (now: double-double inverse iteration)
    "m1 = 0.433710682296686\nm2 = 0.033014591170508256\nm3 = 0.0001\nj3g = 1e-9\nl = 0.1673601792002709\nlg = 0.017158593878022703\nk1 = 1000000000000.0\nk2 = 13.441664292346099\nk3 = 0.0\nk4 = 0.01\nk5 = 0.01\nkt3 = 1000000.0\nc1 = 0.0014990956230578293\nc2 = 143889.7565500881\nc3 = 235.44296157082155\nc4 = 86.41853170468698\nc5 = 282090.18807043554\nct3 = 0.180894317692853\ntheta_eq = 0.017538260146871324",
    // Gram-Schmidt of a stiff mode against softer ones put their forces
    // into its residual (now: only shapes of nearby frequencies)
    "m1 = 912.4097699915187\nm2 = 1000.0\nm3 = 0.0001\nj3g = 2.8354627586476916e-8\nl = 0.33771107783973076\nlg = 0.001\nk1 = 1000000000000.0\nk2 = 1000000000000.0\nk3 = 153551.9330651842\nk4 = 3.306006014584717\nk5 = 4811.551517337722\nkt3 = 1423.9194028115514\nc1 = 0.0\nc2 = 0.007146866982885978\nc3 = 111.28335375709545\nc4 = 154.01584513512032\nc5 = 0.005170422939254166\nct3 = 1.4595784862990636e-5\ntheta_eq = 2.037161517631128",
    // orthogonality of two modes 1.4 % apart: 1.8e-8 of its scale
    "m1 = 1000.0\nm2 = 0.003970468377230581\nm3 = 85.10849264775652\nj3g = 5.397562344734178e-9\nl = 2.8451391089565337\nlg = 0.001\nk1 = 120244549915.65257\nk2 = 7.396588862663198\nk3 = 5873646.546449028\nk4 = 0.06298442850723018\nk5 = 0.01\nkt3 = 0.5996870198477264\nc1 = 358.9022863735102\nc2 = 24.662179969714284\nc3 = 61321.79615301047\nc4 = 378197.40721633204\nc5 = 0.21950028677071223\nct3 = 765.66474557504\ntheta_eq = 2.774165254055534",
    // a damper-held slow root 3e17 below the largest: Aberth stalls at 1.4e-8
    "m1 = 0.00019390300740172042\nm2 = 57.75569149180876\nm3 = 163.92079083661602\nj3g = 2.216643022850934e-6\nl = 3.319204569434206\nlg = 2.22846858649248\nk1 = 0.0\nk2 = 1000000000000.0\nk3 = 1683.5388771462428\nk4 = 63532.58187664912\nk5 = 100741054.29895747\nkt3 = 0.0\nc1 = 0.0\nc2 = 2.1109928663591786\nc3 = 4039.6583917788325\nc4 = 17.863693262967875\nc5 = 0.0\nct3 = 1e-5\ntheta_eq = 2.272532980251727",
    // without dampers, a root came out 2e-9 right of the imaginary axis
    "m1 = 413.7178531478121\nm2 = 11.690963421946611\nm3 = 0.10895560486863286\nj3g = 2.4061755955313462e-5\nl = 0.042867040647086456\nlg = 0.00991406048141529\nk1 = 0.21200940314967856\nk2 = 26258592813.431694\nk3 = 0.0\nk4 = 0.01\nk5 = 0.01\nkt3 = 88.11757330325224\nc1 = 0.7409891557149666\nc2 = 455.5056301165749\nc3 = 0.003650457221529898\nc4 = 57934.04620315879\nc5 = 12658.340664188096\nct3 = 95.53051158548467\ntheta_eq = 0.8447582298124057",
    // a damper-held slow root 6e25 below the largest (Aberth stalls at 6e-5)
    "m1 = 0.0035805792947087856\nm2 = 0.01409916952238481\nm3 = 550.952067012492\nj3g = 1e-9\nl = 6.303228320622818\nlg = 0.010740356779532254\nk1 = 1938298.280043308\nk2 = 0.0\nk3 = 1000000000000.0\nk4 = 66.3036592041813\nk5 = 10705258288.132343\nkt3 = 0.0\nc1 = 626769.386985195\nc2 = 0.0\nc3 = 24738.052298081144\nc4 = 1000000.0\nc5 = 0.001\nct3 = 1e-5\ntheta_eq = 1.007532969925606",
];

/// SplitMix64: a small, fixed, seedable generator (the sets must be the
/// same on every machine).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn draw(rng: &mut Rng) -> Params {
    let mut v: ParamValues = Params::preset("report").expect("report").values();
    for key in ParamKey::ALL {
        let r = key.range();
        let x = if rng.unit() < 0.2 {
            match rng.next() % 3 {
                0 => r.min,
                1 => r.max,
                _ if r.zero_allowed => 0.0,
                _ => r.min,
            }
        } else if key == ParamKey::ThetaEq {
            r.min + (r.max - r.min) * rng.unit()
        } else {
            (r.min.ln() + (r.max.ln() - r.min.ln()) * rng.unit()).exp()
        };
        v.set(key, x);
    }
    if v.lg > v.l {
        std::mem::swap(&mut v.lg, &mut v.l);
    }
    Params::new(v).expect("drawn inside the ranges")
}

fn cz(m: &Matrix5<f64>) -> Matrix5<Complex64> {
    m.map(|x| Complex64::new(x, 0.0))
}

/// The entrywise |A| |x|: the scale a residual of A x is measured against.
fn abs_times(a: &Matrix5<f64>, x: &Vector5<Complex64>) -> f64 {
    (a.abs() * x.map(|z| z.norm())).norm()
}

/// Everything `modes` promises, checked for one set; `Err` says what broke.
fn check_modes(lin: &ChainLinear) -> Result<ChainModes, String> {
    let modes = ChainModes::of(lin).map_err(|e| e.to_string())?;
    if modes.undamped.len() != 5 {
        return Err(format!("{} undamped modes", modes.undamped.len()));
    }
    for (r, m) in modes.undamped.iter().enumerate() {
        let w2 = m.omega_rad_s * m.omega_rad_s;
        if !(w2.is_finite() && w2 >= 0.0) || m.shape.iter().any(|x| !x.is_finite()) {
            return Err(format!("undamped mode {}: not finite", r + 1));
        }
        if r > 0 && m.omega_rad_s < modes.undamped[r - 1].omega_rad_s {
            return Err("undamped modes not ascending".into());
        }
        // ‖Kφ − ω²Mφ‖ against |K||φ| + ω²|M||φ|: 1e-10 leaves room for
        // the f64 inverse iteration's rounding (about 1e-15 measured).
        let phi = m.shape.map(|x| Complex64::new(x, 0.0));
        let res = (lin.k * m.shape - lin.m * m.shape * w2).norm();
        let scale = abs_times(&lin.k, &phi) + w2 * abs_times(&lin.m, &phi);
        if res > 1e-10 * scale {
            return Err(format!(
                "undamped mode {}: residual {res:e} of scale {scale:e}",
                r + 1
            ));
        }
        // M-orthonormal, to 1e-7 of |φ_r|ᵀ|M||φ_s| plus 1e-10: modes a few
        // per cent apart in an arm whose masses span 1e7 come out
        // orthogonal to about 2e-8 of that scale (seed 2, set 1831).
        for (s, n) in modes.undamped.iter().enumerate() {
            let g = m.shape.dot(&(lin.m * n.shape));
            let scale = m.shape.abs().dot(&(lin.m.abs() * n.shape.abs()));
            let want = if r == s { 1.0 } else { 0.0 };
            if (g - want).abs() > 1e-7 * scale + 1e-10 {
                return Err(format!("phi^T M phi [{r},{s}] = {g} of scale {scale:e}"));
            }
        }
    }
    let count: usize = modes
        .damped
        .iter()
        .map(|d| if d.is_real() { 1 } else { 2 })
        .sum();
    if count != 10 {
        return Err(format!("{count} damped eigenvalues"));
    }
    let rigid_u = modes.undamped.iter().filter(|m| m.rigid_body).count();
    let rigid_d = modes.damped.iter().filter(|d| d.rigid_body).count();
    if rigid_d < rigid_u || rigid_d > 2 * rigid_u {
        return Err(format!(
            "{rigid_u} undamped rigid-body modes but {rigid_d} damped roots at 0"
        ));
    }
    for d in &modes.damped {
        let l = d.lambda;
        if !(l.re.is_finite() && l.im.is_finite()) || d.shape.iter().any(|z| !z.norm().is_finite())
        {
            return Err(format!("damped λ {l}: not finite"));
        }
        if l.re > 1e-12 * l.norm() {
            return Err(format!("damped λ {l}: unstable"));
        }
        // ‖(λ²M + λC + K)ψ‖ against |λ|²|M||ψ| + |λ||C||ψ| + |K||ψ|.
        let p = cz(&lin.m) * (l * l) + cz(&lin.c) * l + cz(&lin.k);
        let res = (p * d.shape).norm();
        let scale = l.norm_sqr() * abs_times(&lin.m, &d.shape)
            + l.norm() * abs_times(&lin.c, &d.shape)
            + abs_times(&lin.k, &d.shape);
        if res > 1e-9 * scale {
            return Err(format!("damped λ {l}: residual {res:e} of scale {scale:e}"));
        }
    }
    Ok(modes)
}

/// With every damper removed the damped roots are ±iω of the undamped
/// modes: two independent solvers (Sturm bisection on (K, M), Aberth on
/// det(λ²M + K)) must agree to 1e-9 of each frequency.
fn check_undamped_agreement(params: &Params) -> Result<(), String> {
    let mut v = params.values();
    for key in ParamKey::DAMPINGS {
        v.set(key, 0.0);
    }
    let lin = Model::new(Params::new(v).expect("dampers removed")).linearise();
    let modes = check_modes(&lin).map_err(|e| format!("undamped variant: {e}"))?;
    let mut damped: Vec<Complex64> = modes
        .damped
        .iter()
        .filter(|d| !d.rigid_body)
        .map(|d| d.lambda)
        .collect();
    for m in modes.undamped.iter().filter(|m| !m.rigid_body) {
        let w = m.omega_rad_s;
        let Some(k) = (0..damped.len()).min_by(|&a, &b| {
            (damped[a].im - w)
                .abs()
                .total_cmp(&(damped[b].im - w).abs())
        }) else {
            return Err(format!("undamped ω {w} has no damped partner"));
        };
        let l = damped.swap_remove(k);
        if (l.im - w).abs() > 1e-9 * w || l.re.abs() > 1e-9 * w {
            return Err(format!("undamped ω = {w:e} but damped λ = {l:e}"));
        }
    }
    Ok(())
}

/// A short response and simulation: finite, or a clear error. The run is
/// 2 ms, or shorter for a stiff arm (at most about 2000 steps, so the
/// debug build in CI keeps to seconds).
fn check_response_and_simulation(params: &Params, modes: &ChainModes) -> Result<(), String> {
    let lin = Linear::new(&Network::seed(params, None));
    let harm = Harmonic::new(&lin);
    for hz in [1.0, 100.0, 1e4] {
        if let Ok(frf) = harm.at(hz) {
            let p = frf.point(0);
            let values = p.h.iter().chain([&p.impedance]);
            if values
                .clone()
                .any(|z| !(z.re.is_finite() && z.im.is_finite()))
            {
                return Err(format!("frf at {hz} Hz: not finite"));
            }
        }
    }
    let rate = modes
        .damped
        .iter()
        .map(|d| d.omega_n_rad_s)
        .fold(1.0, f64::max);
    let duration_s = 0.002f64.min(6e3 / rate);
    let excitation = Excitation::parse("sine:amp=0.001,hz=50", duration_s).expect("spec");
    let opts = SimOptions {
        duration_s,
        sample_hz: 10.0 / duration_s,
        ..SimOptions::default()
    };
    match simulate(&lin, &excitation, &opts) {
        Ok(t) => {
            if t.q.iter().flatten().any(|x| !x.is_finite()) {
                return Err("simulation: not finite".into());
            }
        }
        Err(e) => {
            let text = e.to_string();
            if text.is_empty() || text.contains("NaN") {
                return Err(format!("simulation: unclear error {text:?}"));
            }
        }
    }
    Ok(())
}

fn check_set(params: &Params, what: &str) {
    let lin = Model::new(*params).linearise();
    let result = check_modes(&lin).and_then(|modes| {
        check_undamped_agreement(params)?;
        check_response_and_simulation(params, &modes)
    });
    if let Err(e) = result {
        panic!(
            "{what}: {e}\nthe parameter file:\n{}",
            params.values().to_toml()
        );
    }
}

fn run_random(count: usize, seed: u64) {
    let mut rng = Rng(seed);
    for i in 0..count {
        let p = draw(&mut rng);
        if std::env::var_os("HANDARM_ROBUST_TRACE").is_some() {
            eprintln!("set {i}\n{}", p.values().to_toml());
        }
        check_set(&p, &format!("set {i} of seed {seed}"));
    }
}

#[test]
fn random_parameter_sets_solve() {
    let count = std::env::var("HANDARM_ROBUST_SETS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    run_random(count, 1);
}

#[test]
#[ignore = "the full 100 000 sets: run with --release -- --ignored"]
fn hundred_thousand_parameter_sets_solve() {
    run_random(100_000, 2);
}

#[test]
fn regressions_solve() {
    for text in REGRESSIONS {
        let p = Params::from_toml_str(text, "regression").expect("valid");
        check_set(&p, "regression");
    }
}

fn with(edits: &[(ParamKey, f64)]) -> Params {
    let mut v = Params::preset("report").expect("report").values();
    for (k, x) in edits {
        v.set(*k, *x);
    }
    Params::new(v).expect("inside the ranges")
}

#[test]
fn the_files_that_broke_the_old_solvers() {
    // j3g = 1e-8: four complex pairs and two real roots.
    let p = with(&[(ParamKey::J3g, 1e-8)]);
    check_set(&p, "j3g = 1e-8");
    let modes = ChainModes::of(&Model::new(p).linearise()).expect("solves");
    assert_eq!(modes.damped.iter().filter(|d| !d.is_real()).count(), 4);
    assert_eq!(modes.damped.iter().filter(|d| d.overdamped).count(), 2);

    // k2 = 1e12 (palm and forearm locked): no rigid-body mode.
    let p = with(&[(ParamKey::K2, 1e12)]);
    check_set(&p, "k2 = 1e12");
    let modes = ChainModes::of(&Model::new(p).linearise()).expect("solves");
    assert!(
        modes
            .undamped
            .iter()
            .all(|m| !m.rigid_body && m.omega_rad_s > 100.0)
    );
    assert!(modes.damped.iter().all(|d| !d.rigid_body));

    // k1 = 1e12: x1 follows the handle, and four modes approach those of
    // the arm with the palm clamped (x1 = 0: m1 and k1 drop out, k2 holds
    // the forearm to ground); with k1 = 1e12 the palm's own mode is at
    // √(k1/m1) = 1.4e6 rad/s and the others differ from the clamped arm's
    // by O(k2/k1) = 1e-7.
    let p = with(&[(ParamKey::K1, 1e12)]);
    check_set(&p, "k1 = 1e12");
    let modes = ChainModes::of(&Model::new(p).linearise()).expect("solves");
    let clamped = with(&[(ParamKey::K1, 1e12), (ParamKey::M1, 1e-4)]);
    let cm = ChainModes::of(&Model::new(clamped).linearise()).expect("solves");
    for r in 0..4 {
        let (a, b) = (modes.undamped[r].omega_rad_s, cm.undamped[r].omega_rad_s);
        assert!((a - b).abs() < 1e-5 * b, "mode {r}: {a} vs clamped {b}");
    }
    let lin = Linear::new(&Network::seed(&p, None));
    let x1 = Harmonic::new(&lin).at(100.0).expect("response").point(0).h[0];
    assert!((x1 - 1.0).norm() < 1e-5, "|x1| = {}", x1.norm());
}

/// A decoupled coordinate has a closed form however extreme the rest: at
/// θ̃ = π/2 (cos θ̃ = 6e-17) y3 obeys m3 y'' + c5 y' + k5 y = 0, and with
/// k2 = c2 = 0 the palm obeys m1 x'' + c1 x' + k1 x = 0.
#[test]
fn decoupled_modes_match_their_closed_form_at_the_range_edges() {
    use ParamKey::*;
    let extreme = [
        (K3, 1e12),
        (K4, 1e12),
        (Kt3, 1e-4),
        (M2, 1e-4),
        (J3g, 1e-9),
        (C3, 1e6),
        (C4, 1e-3),
    ];
    for (m, k, c) in [
        (1e3, 1e-2, 1e-3),
        (1e-4, 1e12, 1e6),
        (1e3, 1e12, 1e-3),
        (1e-4, 1e-2, 1e6),
        (2.1, 40225.0, 49.98),
    ] {
        for (mk, kk, ck) in [(M3, K5, C5), (M1, K1, C1)] {
            let mut edits = extreme.to_vec();
            edits.extend([(mk, m), (kk, k), (ck, c)]);
            if mk == M1 {
                edits.extend([(K2, 0.0), (C2, 0.0)]);
            }
            let p = with(&edits);
            check_set(&p, &format!("{mk} = {m}, {kk} = {k}, {ck} = {c}"));
            let lin = Model::new(p).linearise();
            let modes = ChainModes::of(&lin).expect("solves");
            let w = (k / m).sqrt();
            let u = modes
                .undamped
                .iter()
                .find(|u| (u.omega_rad_s - w).abs() < 1e-12 * w);
            assert!(u.is_some(), "{mk}: ω = {w} not among {:?}", modes.undamped);
            // Roots of m λ² + c λ + k, each to 1e-12 of itself (the
            // smaller by Vieta's rule, without cancellation).
            let disc = Complex64::new(c * c - 4.0 * m * k, 0.0).sqrt();
            let big = (-c - disc) / (2.0 * m);
            for root in [big, Complex64::new(k / m, 0.0) / big] {
                let hit = modes.damped.iter().any(|d| {
                    (d.lambda - root).norm() < 1e-12 * root.norm()
                        || (d.lambda.conj() - root).norm() < 1e-12 * root.norm()
                });
                assert!(hit, "{mk}: root {root:e} not among {:?}", modes.damped);
            }
        }
    }
}

/// With C = βK (every damper β times its spring) each undamped mode ω
/// gives exactly the roots of λ² + βω²λ + ω² = 0: a check of every damped
/// root against the undamped solver, relative to each root, across
/// frequencies ten decades apart.
#[test]
fn proportional_damping_matches_the_undamped_modes() {
    let mut rng = Rng(7);
    for _ in 0..200 {
        let mut v = draw(&mut rng).values();
        let beta = 10f64.powf(-9.0 + 6.0 * rng.unit());
        let mut inside = true;
        for (k, c) in ParamKey::STIFFNESSES.into_iter().zip(ParamKey::DAMPINGS) {
            let value = beta * v.get(k);
            v.set(c, value);
            inside &= c.range().contains(value);
        }
        if !inside {
            continue;
        }
        let p = Params::new(v).expect("inside");
        let modes = ChainModes::of(&Model::new(p).linearise()).expect("solves");
        let mut roots = Vec::new();
        for u in modes.undamped.iter().filter(|u| !u.rigid_body) {
            let w = u.omega_rad_s;
            let b = beta * w * w;
            let disc = Complex64::new(b * b - 4.0 * w * w, 0.0).sqrt();
            // The smaller real root by Vieta's rule, without cancellation.
            let big = (-b - if b >= 0.0 { disc } else { -disc }) / 2.0;
            roots.extend([big, Complex64::new(w * w, 0.0) / big]);
        }
        for root in roots {
            let hit = modes.damped.iter().any(|d| {
                (d.lambda - root).norm() < 1e-10 * root.norm()
                    || (d.lambda.conj() - root).norm() < 1e-10 * root.norm()
            });
            assert!(
                hit,
                "beta {beta:e}: root {root:e} not among {:?}\n{}",
                modes.damped.iter().map(|d| d.lambda).collect::<Vec<_>>(),
                p.values().to_toml()
            );
        }
    }
}
