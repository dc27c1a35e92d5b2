//! The network solvers across the model space: every network the rules
//! accept (`Network::new`: values inside `Field::range`, a tree of free
//! nodes, at most 8 bodies and 1 link) must solve, with each eigenvalue
//! accurate relative to itself, and its frequency response must be finite
//! (or a clear error) and balance its energy.
//!
//! `random_networks_solve` draws `HANDARM_NET_ROBUST_SETS` networks
//! (default 3000; the full 100 000 with
//! `cargo test --release --test network_robustness -- --ignored`): 1 to 8
//! bodies in a random tree (each new body joined to a random earlier free
//! node, a body or the elbow; now and then a new tree held by the handle
//! or the ground), the seed's rotating link on one network in three (its
//! elbow joined to a body), extra elements from the bodies to the handle
//! or the ground, elements in parallel, 0 to 3 rigid masses, random
//! groups and random node order in `between`. Values are drawn as
//! `tests/robustness.rs` draws the seed arm's: log-uniformly over each
//! field's range, one in five at an end of it (or 0 where 0 is allowed),
//! the rest angle uniformly. A failure prints the network as a model file
//! (`Network::to_toml`); add it to `REGRESSIONS` once it passes.
//!
//! `HANDARM_NET_ROBUST_TRACE=1` prints each network before it is checked;
//! `HANDARM_NET_ROBUST_KEEP_GOING=1` goes on past failures and counts them.
//! Run with `--nocapture` to see the run's statistics (sizes, rigid-body
//! modes, the checks' largest errors against their tolerances).
//!
//! The checks, and why their tolerances (those of `tests/robustness.rs`
//! unless said otherwise):
//!
//! - the model file reads back to the same network;
//! - undamped: `dof` modes, ascending, finite; residual
//!   ‖Kφ − ω²Mφ‖ ≤ 1e-10 (|K||φ| + ω²|M||φ|); φᵀMφ = δ to 1e-7 of
//!   |φ_r|ᵀ|M||φ_s| plus 1e-10;
//! - damped: `2 dof` eigenvalues (a real one counts once, a pair twice),
//!   none right of the imaginary axis (1e-12 of |λ|), pencil residual
//!   ‖(λ²M + λC + K)ψ‖ ≤ 1e-9 (|λ|²|M||ψ| + |λ||C||ψ| + |K||ψ|);
//! - rigid-body modes: as many undamped ones as the parts of the free
//!   coordinates that no spring holds, and damped roots at 0 as many as
//!   those plus the parts that no spring and no damper holds, both counted
//!   here by a union-find over the network's own elements (not over the
//!   solver's stretches); their residual is the one above at ω = 0, so
//!   Kφ ≈ 0 to 1e-10 of |K||φ|;
//! - with every damper removed, the damped roots are ±iω of the undamped
//!   modes: two independent solvers (Sturm bisection on (K, M), Aberth on
//!   det(λ²M + K)) agree to 1e-9 of each frequency;
//! - where a link's block of M is well conditioned (κ ≤ 1e6; the bodies'
//!   diagonal entries cost nothing), the undamped ω² agree with
//!   nalgebra's symmetric eigensolver on L⁻¹KL⁻ᵀ (M = LLᵀ) to
//!   1e-6 ω² + 1e-12 ‖L⁻¹KL⁻ᵀ‖_F: the second term is the dense solver's
//!   own error (a backward error of a few n ε ‖A‖, n ≤ 11, and the f64
//!   assembly of K); it is no relative check of modes far below the
//!   largest (the residual and the two-solver check above are), but it
//!   catches a mode lost or found twice at any scale the dense solver
//!   resolves;
//! - harmonic response at 1 Hz, 100 Hz and 10 kHz: finite, or an error
//!   with a message; and the energy balance Σ ½cΩ²|Δ|² = ½ Re(F v̄)
//!   (`element_power_per` summed against `absorbed_power_per`). The
//!   balance is an identity of the exact solution; for a computed H with
//!   residual r = AH − b it is off by exactly ½Ω Im(Hᴴr), and LU with
//!   partial pivoting gives |r| ≤ (a few n ε)(|A||H| + |b|). So the
//!   tolerance is 1e-10 (as the undamped residual's, about 1e5 times the
//!   rounding) of ½Ω [Σ_s |k_s + iΩc_s| a_s² + Ω² |H|ᵀ|M||H|], a_s =
//!   |h_s| + Σ|g||H| the stretch's size: the energies whose difference the
//!   balance is. A tolerance relative to the dampers' power alone is not
//!   one rounding can meet: a lightly damped arm's power is many decades
//!   below its stored energy (the statistics print how far).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use handarm::physics::modal::{Modes, network_modes};
use handarm::physics::network::builtin::{Preset, all_presets, load};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::Harmonic;
use handarm::physics::network::{
    Body, Element, Field, Link, LinkValues, Network, NetworkParts, Node, Rigid,
};
use handarm::physics::response::PowerBasis;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// Networks the random test once failed on, fixed since (model files).
const REGRESSIONS: &[&str] = &[
    // b3 (1000 kg) held by a damper alone: its root λ = −c/m is exact in
    // f64 (c's mantissa a multiple of 125), so the pencil's diagonal entry
    // m λ² + c λ is exactly 0 in a row that is all 0; the inverse
    // iteration's step off an eigenvalue (d + 1e-28 |d|) left it 0, and
    // the f64 SVD's null vector carried 1e-13 of the stiff coordinates
    // (residual 2e-8 of its scale). Network 77291 of seed 2, reduced.
    r#"[[body]]
name = "b0"
mass = 13.452609336140348
group = "arm"
[[body]]
name = "b2"
mass = 0.0002805908657833087
group = "fingers"
[[body]]
name = "b3"
mass = 1000.0
group = "palm"
[[body]]
name = "b4"
mass = 3.231054335022617
group = "palm"
[[link]]
name = "arm"
mass = 2.142138386294689
inertia = 1.6066148680772642e-8
length = 0.1624755934766823
com = 0.001362025801475483
rest_angle = 0.001
kx = 0.10697740919535921
cx = 64.3608215983141
ky = 333610307225.5025
cy = 557.16671670628
kt = 500.8916713686113
ct = 0.8874864578109496
group = "fingers"
[[element]]
name = "e3"
between = ["handle", "b3"]
k = 0.0
c = 20.750720879954
group = "fingers"
[[element]]
name = "e4"
between = ["b2", "arm"]
k = 705886266.5045991
c = 10911.029906903532
group = "fingers"
[[element]]
name = "e5"
between = ["b0", "b4"]
k = 0.0
c = 768182.7874141104
group = "fingers"
"#,
];

/// SplitMix64: a small, fixed, seedable generator (the networks must be
/// the same on every machine), as `tests/robustness.rs`.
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

    /// Uniform in 0..n.
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A value of `field`: log-uniform over its range, one in five at an end
/// of it or 0 where 0 is allowed; the rest angle uniform.
fn value(rng: &mut Rng, field: Field) -> f64 {
    let r = field.range();
    if rng.chance(0.2) {
        match rng.next() % 3 {
            0 => r.min,
            1 => r.max,
            _ if r.zero_allowed => 0.0,
            _ => r.min,
        }
    } else if field == Field::RestAngle {
        r.min + (r.max - r.min) * rng.unit()
    } else {
        (r.min.ln() + (r.max.ln() - r.min.ln()) * rng.unit()).exp()
    }
}

const GROUPS: [&str; 4] = ["palm", "fingers", "arm", "wrist"];

fn group(rng: &mut Rng) -> String {
    GROUPS[rng.below(GROUPS.len())].to_owned()
}

/// An element between `a` and `b` (in random order), with drawn values.
fn element(rng: &mut Rng, elements: &mut Vec<Element>, a: Node, b: Node) {
    let between = if rng.chance(0.5) { [a, b] } else { [b, a] };
    elements.push(Element {
        name: format!("e{}", elements.len()),
        between,
        k: value(rng, Field::K),
        c: value(rng, Field::C),
        group: group(rng),
    });
}

fn handle_or_ground(rng: &mut Rng) -> Node {
    if rng.chance(0.6) {
        Node::Handle
    } else {
        Node::Ground
    }
}

/// A random network inside the rules (module doc).
fn draw_model(rng: &mut Rng) -> Network {
    let nb = 1 + rng.below(8);
    let has_link = rng.below(3) == 0;
    let bodies: Vec<Body> = (0..nb)
        .map(|i| Body {
            name: format!("b{i}"),
            mass: value(rng, Field::Mass),
            group: group(rng),
        })
        .collect();
    // The free nodes in the order they join the tree; the elbow anywhere.
    let mut order: Vec<Node> = (0..nb).map(Node::Body).collect();
    if has_link {
        let at = rng.below(nb + 1);
        order.insert(at, Node::Elbow(0));
    }
    let mut elements = Vec::new();
    for i in 0..order.len() {
        let node = order[i];
        // A body may start a tree of its own (not the one right after an
        // elbow at the root, which must join it: the elbow joins a body).
        let elbow_root_child = i == 1 && order[0] == Node::Elbow(0);
        let new_tree =
            i == 0 || (matches!(node, Node::Body(_)) && !elbow_root_child && rng.chance(0.1));
        if new_tree {
            if i > 0 || rng.chance(0.85) {
                let to = if i == 0 {
                    Node::Handle
                } else {
                    handle_or_ground(rng)
                };
                element(rng, &mut elements, node, to);
            }
            continue;
        }
        let parent = order[rng.below(i)];
        element(rng, &mut elements, node, parent);
        if rng.chance(0.1) {
            // In parallel: the same two nodes, its own values.
            element(rng, &mut elements, node, parent);
        }
    }
    for i in 0..nb {
        if rng.chance(0.25) {
            let to = handle_or_ground(rng);
            element(rng, &mut elements, Node::Body(i), to);
        }
    }
    if has_link && rng.chance(0.1) {
        let to = handle_or_ground(rng);
        element(rng, &mut elements, Node::Elbow(0), to);
    }
    // Every body touched by an element (a lone root without its handle
    // element).
    for i in 0..nb {
        if !elements.iter().any(|e| e.between.contains(&Node::Body(i))) {
            let to = handle_or_ground(rng);
            element(rng, &mut elements, Node::Body(i), to);
        }
    }
    let rigids: Vec<Rigid> = (0..rng.below(4))
        .map(|i| Rigid {
            name: format!("r{i}"),
            mass: value(rng, Field::RigidMass),
            group: group(rng),
        })
        .collect();
    let links = if has_link {
        let mut v = [0.0; 11];
        for (x, field) in v.iter_mut().zip(Field::LINK) {
            *x = value(rng, field);
        }
        let [
            mass,
            inertia,
            length,
            com,
            rest_angle,
            kx,
            cx,
            ky,
            cy,
            kt,
            ct,
        ] = v;
        // The centre of mass lies on the link: the smaller of the two
        // lengths drawn (as the seed test's lg and l).
        let (com, length) = (com.min(length), com.max(length));
        vec![Link {
            name: "arm".into(),
            group: group(rng),
            values: LinkValues {
                mass,
                inertia,
                length,
                com,
                rest_angle,
                kx,
                cx,
                ky,
                cy,
                kt,
                ct,
            },
        }]
    } else {
        Vec::new()
    };
    Network::new(NetworkParts {
        name: None,
        axis: None,
        bodies,
        links,
        elements,
        rigids,
    })
    .unwrap_or_else(|e| panic!("drawn by the rules, refused: {e}"))
}

/// What a run saw, for the report (`--nocapture`).
#[derive(Default)]
struct Stats {
    networks: usize,
    by_dof: [usize; 12],
    with_link: usize,
    with_parallel: usize,
    rigid_undamped: usize,
    rigid_damped: usize,
    overdamped: usize,
    /// Largest undamped residual / its scale.
    undamped_residual: f64,
    /// Largest |φᵀMφ − δ| / its tolerance (below 1 passes).
    orthogonality: f64,
    /// Largest damped residual / its scale.
    damped_residual: f64,
    /// Largest |Im λ − ω| / ω of the undamped variant.
    agreement: f64,
    dense_checked: usize,
    dense_skipped: usize,
    /// Dense checks whose tolerance is 1e-6 relative for every mode.
    dense_relative: usize,
    /// Largest |ω² − σ_dense| / (1e-6 ω² + 1e-12 ‖A‖): below 1 passes.
    dense_ratio: f64,
    responses: usize,
    singular: usize,
    /// Largest |Σ element power − absorbed| / the energy scale.
    balance: f64,
    /// Largest |Σ element power − absorbed| / Σ element power.
    balance_of_power: f64,
    /// Points where that exceeds 1e-8.
    balance_of_power_over: usize,
    /// Points where the handle's power ½|V|² Re Z came out negative
    /// (rounding: the dampers' power is below the reactive power's noise).
    absorbed_negative: usize,
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{} networks; by dof {:?}", self.networks, self.by_dof)?;
        writeln!(
            f,
            "  with the link {}, with parallel elements {}",
            self.with_link, self.with_parallel
        )?;
        writeln!(
            f,
            "  rigid-body modes: {} undamped, {} damped roots at 0; {} overdamped roots",
            self.rigid_undamped, self.rigid_damped, self.overdamped
        )?;
        writeln!(
            f,
            "  largest undamped residual {:.2e} (tol 1e-10), orthogonality error / tolerance {:.2e}, damped residual {:.2e} (tol 1e-9), undamped-variant agreement {:.2e} (tol 1e-9)",
            self.undamped_residual, self.orthogonality, self.damped_residual, self.agreement
        )?;
        writeln!(
            f,
            "  dense eigensolver: {} checked ({} to 1e-6 relative in every mode), {} skipped (a link block's kappa > 1e6); largest error / tolerance {:.2e}",
            self.dense_checked, self.dense_relative, self.dense_skipped, self.dense_ratio
        )?;
        write!(
            f,
            "  responses {} ({} singular); energy balance: largest error {:.2e} of the energy scale (tol 1e-10), {:.2e} of the dampers' power ({} points over 1e-8 of it, {} with Re Z < 0)",
            self.responses,
            self.singular,
            self.balance,
            self.balance_of_power,
            self.balance_of_power_over,
            self.absorbed_negative
        )
    }
}

/// `error <= tolerance`, false where either is NaN (so a NaN fails).
fn within(error: f64, tolerance: f64) -> bool {
    error <= tolerance
}

fn cz(m: &DMatrix<f64>) -> DMatrix<Complex64> {
    m.map(|x| Complex64::new(x, 0.0))
}

/// The entrywise |A| |x|: the scale a residual of A x is measured against.
fn abs_times(a: &DMatrix<f64>, x: &DVector<f64>) -> f64 {
    (a.abs() * x.abs()).norm()
}

fn abs_times_c(a: &DMatrix<f64>, x: &DVector<Complex64>) -> f64 {
    (a.abs() * x.map(|z| z.norm())).norm()
}

/// The parts of the free coordinates that no present element (`present`
/// of its k and c) ties to the handle or the body, by a union-find over
/// the network's elements and the link's shoulder pairs (x and y each
/// couple the elbow's coordinate to θ, with a lever L sin θ̃ or L cos θ̃
/// that is never 0 inside the rest angle's range; the rotation holds θ).
fn free_parts(net: &Network, present: impl Fn(f64, f64) -> bool) -> usize {
    let nb = net.bodies().len();
    let n = nb + 3 * net.links().len();
    let mut parent: Vec<usize> = (0..n).collect();
    let mut held = vec![false; n];
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            i = parent[i];
        }
        i
    }
    fn join(parent: &mut [usize], a: usize, b: usize) {
        let (ra, rb) = (root(parent, a), root(parent, b));
        parent[ra] = rb;
    }
    let coordinate = |node: Node| match node {
        Node::Body(i) => Some(i),
        Node::Elbow(i) => Some(nb + 3 * i),
        Node::Handle | Node::Ground => None,
    };
    for e in net.elements().iter().filter(|e| present(e.k, e.c)) {
        match (coordinate(e.between[0]), coordinate(e.between[1])) {
            (Some(a), Some(b)) => join(&mut parent, a, b),
            (Some(a), None) | (None, Some(a)) => held[a] = true,
            (None, None) => unreachable!("handle to ground is refused"),
        }
    }
    for (i, l) in net.links().iter().enumerate() {
        let v = &l.values;
        let (x, y, t) = (nb + 3 * i, nb + 3 * i + 1, nb + 3 * i + 2);
        if present(v.kx, v.cx) {
            join(&mut parent, x, t);
        }
        if present(v.ky, v.cy) {
            join(&mut parent, y, t);
        }
        if present(v.kt, v.ct) {
            held[t] = true;
        }
    }
    let mut root_held = vec![false; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        root_held[r] |= held[i];
    }
    (0..n)
        .filter(|&i| root(&mut parent, i) == i && !root_held[i])
        .count()
}

/// Everything `network_modes` promises, checked for one network (as
/// `tests/robustness.rs`'s `check_modes`); `Err` says what broke.
fn check_modes(lin: &Linear, stats: &mut Stats) -> Result<Modes, String> {
    let n = lin.dof();
    let modes = network_modes(lin).map_err(|e| e.to_string())?;
    if modes.undamped.len() != n {
        return Err(format!("{} undamped modes of {n}", modes.undamped.len()));
    }
    for (r, m) in modes.undamped.iter().enumerate() {
        let w2 = m.omega_rad_s * m.omega_rad_s;
        if !(w2.is_finite() && w2 >= 0.0) || m.shape.iter().any(|x| !x.is_finite()) {
            return Err(format!("undamped mode {}: not finite", r + 1));
        }
        if m.shape.len() != n {
            return Err(format!(
                "undamped mode {}: {} components",
                r + 1,
                m.shape.len()
            ));
        }
        if r > 0 && m.omega_rad_s < modes.undamped[r - 1].omega_rad_s {
            return Err("undamped modes not ascending".into());
        }
        if m.rigid_body != (m.omega_rad_s == 0.0) {
            return Err(format!(
                "undamped mode {}: rigid_body {} at omega {}",
                r + 1,
                m.rigid_body,
                m.omega_rad_s
            ));
        }
        // ‖Kφ − ω²Mφ‖ against |K||φ| + ω²|M||φ|; at ω = 0 (a rigid-body
        // mode) this is Kφ ≈ 0.
        let res = (&lin.k * &m.shape - &lin.m * &m.shape * w2).norm();
        let scale = abs_times(&lin.k, &m.shape) + w2 * abs_times(&lin.m, &m.shape);
        stats.undamped_residual = stats.undamped_residual.max(res / scale);
        if !within(res, 1e-10 * scale) {
            return Err(format!(
                "undamped mode {} (omega {:e}): residual {res:e} of scale {scale:e}",
                r + 1,
                m.omega_rad_s
            ));
        }
        // M-orthonormal, to 1e-7 of |φ_r|ᵀ|M||φ_s| plus 1e-10.
        for (s, o) in modes.undamped.iter().enumerate() {
            let g = m.shape.dot(&(&lin.m * &o.shape));
            let scale = m.shape.abs().dot(&(lin.m.abs() * o.shape.abs()));
            let want = if r == s { 1.0 } else { 0.0 };
            let tol = 1e-7 * scale + 1e-10;
            stats.orthogonality = stats.orthogonality.max((g - want).abs() / tol);
            if !within((g - want).abs(), tol) {
                return Err(format!("phi^T M phi [{r},{s}] = {g} of scale {scale:e}"));
            }
        }
    }
    let count: usize = modes
        .damped
        .iter()
        .map(|d| if d.is_real() { 1 } else { 2 })
        .sum();
    if count != 2 * n {
        return Err(format!("{count} damped eigenvalues of {}", 2 * n));
    }
    for d in &modes.damped {
        let l = d.lambda;
        if !(l.re.is_finite() && l.im.is_finite()) || d.shape.iter().any(|z| !z.norm().is_finite())
        {
            return Err(format!("damped λ {l}: not finite"));
        }
        if d.shape.len() != n {
            return Err(format!("damped λ {l}: {} components", d.shape.len()));
        }
        if l.re > 1e-12 * l.norm() {
            return Err(format!("damped λ {l}: unstable"));
        }
        if d.rigid_body && l != Complex64::new(0.0, 0.0) {
            return Err(format!("damped λ {l}: rigid-body but not 0"));
        }
        // ‖(λ²M + λC + K)ψ‖ against |λ|²|M||ψ| + |λ||C||ψ| + |K||ψ|.
        let p = cz(&lin.m) * (l * l) + cz(&lin.c) * l + cz(&lin.k);
        let res = (p * &d.shape).norm();
        let scale = l.norm_sqr() * abs_times_c(&lin.m, &d.shape)
            + l.norm() * abs_times_c(&lin.c, &d.shape)
            + abs_times_c(&lin.k, &d.shape);
        stats.damped_residual = stats.damped_residual.max(res / scale);
        if !within(res, 1e-9 * scale) {
            return Err(format!(
                "damped λ {l:e}: residual {res:e} of scale {scale:e}"
            ));
        }
    }
    Ok(modes)
}

/// The rigid-body modes are the free parts the structure has (counted
/// here independently of the solver).
fn check_rigid_count(net: &Network, lin: &Linear, modes: &Modes) -> Result<(), String> {
    let springs = free_parts(net, |k, _| k > 0.0);
    let both = free_parts(net, |k, c| k > 0.0 || c > 0.0);
    let rigid_u = modes.undamped.iter().filter(|m| m.rigid_body).count();
    let rigid_d = modes.damped.iter().filter(|d| d.rigid_body).count();
    if rigid_u != springs || rigid_d != springs + both {
        return Err(format!(
            "{rigid_u} undamped rigid-body modes and {rigid_d} damped roots at 0; the structure has {springs} parts no spring holds, {both} that nothing holds"
        ));
    }
    // Of the roots at 0, those of parts nothing holds have Cψ = 0 too.
    let still = modes
        .damped
        .iter()
        .filter(|d| d.rigid_body)
        .filter(|d| (&cz(&lin.c) * &d.shape).norm() <= 1e-9 * abs_times_c(&lin.c, &d.shape))
        .count();
    if still < both {
        return Err(format!(
            "{still} roots at 0 have Cψ = 0, but {both} parts are held by nothing"
        ));
    }
    Ok(())
}

/// The network with every damper removed.
fn without_dampers(net: &Network) -> Network {
    let mut parts = net.parts();
    for e in &mut parts.elements {
        e.c = 0.0;
    }
    for l in &mut parts.links {
        l.values.cx = 0.0;
        l.values.cy = 0.0;
        l.values.ct = 0.0;
    }
    Network::new(parts).expect("dampers removed")
}

/// With every damper removed the damped roots are ±iω of the undamped
/// modes: Sturm bisection and Aberth must agree to 1e-9 of each frequency.
fn check_undamped_agreement(net: &Network, stats: &mut Stats) -> Result<(), String> {
    let bare = without_dampers(net);
    let lin = Linear::new(&bare);
    let modes = check_modes(&lin, stats).map_err(|e| format!("undamped variant: {e}"))?;
    check_rigid_count(&bare, &lin, &modes).map_err(|e| format!("undamped variant: {e}"))?;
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
        let err = (l.im - w).abs().max(l.re.abs()) / w;
        stats.agreement = stats.agreement.max(err);
        if !within(err, 1e-9) {
            return Err(format!(
                "undamped variant: undamped ω = {w:e} but damped λ = {l:e}"
            ));
        }
    }
    Ok(())
}

/// The undamped ω² against nalgebra's dense symmetric eigensolver, where
/// M is well conditioned (module doc).
fn check_dense(lin: &Linear, modes: &Modes, stats: &mut Stats) -> Result<(), String> {
    // M is diagonal but for each link's 3 × 3 block: a diagonal entry's
    // square root and reciprocal are exact to rounding, so the reduction
    // below perturbs each ω² by a few ε relative to itself, whatever the
    // masses' ratio; a link's block (ill-conditioned where J ≪ m Lg²)
    // perturbs them by about ε κ(block), kept below 1e-10 here.
    let nb = lin.network.bodies().len();
    for i in 0..lin.network.links().len() {
        let block = lin.m.view((nb + 3 * i, nb + 3 * i), (3, 3)).clone_owned();
        let e = block.symmetric_eigen().eigenvalues;
        if !(e.min() > 0.0 && e.max() <= 1e6 * e.min()) {
            stats.dense_skipped += 1;
            return Ok(());
        }
    }
    let l = lin
        .m
        .clone()
        .cholesky()
        .ok_or("M is not positive definite")?
        .unpack();
    let x = l
        .solve_lower_triangular(&lin.k)
        .ok_or("dense: L is singular")?;
    let a = l
        .solve_lower_triangular(&x.transpose())
        .ok_or("dense: L is singular")?;
    let a = (&a + a.transpose()) * 0.5;
    let norm = a.norm();
    let mut sigma: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    sigma.sort_by(f64::total_cmp);
    stats.dense_checked += 1;
    let smallest = modes
        .undamped
        .iter()
        .find(|m| !m.rigid_body)
        .map_or(f64::INFINITY, |m| m.omega_rad_s.powi(2));
    if 1e-12 * norm <= 1e-6 * smallest {
        stats.dense_relative += 1;
    }
    for (m, d) in modes.undamped.iter().zip(&sigma) {
        let s = m.omega_rad_s.powi(2);
        let tol = 1e-6 * s + 1e-12 * norm;
        stats.dense_ratio = stats.dense_ratio.max((s - d).abs() / tol);
        if !within((s - d).abs(), tol) {
            return Err(format!(
                "undamped omega^2 = {s:e} but the dense eigensolver's {d:e} (|A|_F = {norm:e}); all dense: {sigma:?}"
            ));
        }
    }
    Ok(())
}

/// A frequency response at a few frequencies: finite, or a clear error;
/// the dampers' power is the power put in (module doc).
fn check_response(lin: &Linear, stats: &mut Stats) -> Result<(), String> {
    let harm = Harmonic::new(lin);
    for hz in [1.0, 100.0, 1e4] {
        stats.responses += 1;
        let frf = match harm.at(hz) {
            Ok(frf) => frf,
            Err(e) => {
                let text = e.to_string();
                if text.is_empty() || text.contains("NaN") {
                    return Err(format!("frf at {hz} Hz: unclear error {text:?}"));
                }
                stats.singular += 1;
                continue;
            }
        };
        let p = frf.point(0);
        let finite = |z: &Complex64| z.re.is_finite() && z.im.is_finite();
        if !(p.h.iter().all(finite)
            && (0..lin.stretches.len()).all(|i| finite(&p.stretch(i)))
            && p.share.iter().all(finite)
            && finite(&p.impedance))
        {
            return Err(format!("frf at {hz} Hz: not finite"));
        }
        let basis = PowerBasis::Displacement;
        let powers = p.element_power_per(basis);
        if powers.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(format!("frf at {hz} Hz: element powers {powers:?}"));
        }
        let dampers: f64 = powers.iter().sum();
        let absorbed = p.absorbed_power_per(basis);
        let w = p.omega_rad_s();
        let h = DVector::from_iterator(p.h.len(), p.h.iter().map(|z| z.norm()));
        let mut energy = w * w * h.dot(&(lin.m.abs() * &h));
        for s in &lin.stretches {
            let a = s.handle.abs() + s.terms.iter().map(|&(j, g)| g.abs() * h[j]).sum::<f64>();
            energy += Complex64::new(s.k, w * s.c).norm() * a * a;
        }
        // Per unit displacement X0 = 1 m: power ½Ω² × (energy / Ω).
        let scale = 0.5 * w * energy;
        let err = (dampers - absorbed).abs();
        if scale > 0.0 {
            stats.balance = stats.balance.max(err / scale);
        }
        stats.absorbed_negative += usize::from(absorbed < 0.0);
        if dampers > 0.0 {
            stats.balance_of_power = stats.balance_of_power.max(err / dampers);
            if err > 1e-8 * dampers {
                stats.balance_of_power_over += 1;
            }
        }
        if !within(err, 1e-10 * scale) {
            return Err(format!(
                "frf at {hz} Hz: the dampers absorb {dampers:e} W/m² but the handle puts in {absorbed:e} (energy scale {scale:e})"
            ));
        }
    }
    Ok(())
}

fn check_network(net: &Network, stats: &mut Stats) -> Result<(), String> {
    let text = net.to_toml();
    let back = Network::from_toml_str(&text, "to_toml")
        .map_err(|e| format!("the model file does not read back: {e}"))?;
    if &back != net {
        return Err("the model file reads back to another network".into());
    }
    let lin = Linear::new(net);
    stats.networks += 1;
    stats.by_dof[lin.dof()] += 1;
    stats.with_link += usize::from(!net.links().is_empty());
    let elements = net.elements();
    let parallel = elements.iter().enumerate().any(|(i, e)| {
        elements[..i]
            .iter()
            .any(|o| o.between == e.between || o.between == [e.between[1], e.between[0]])
    });
    stats.with_parallel += usize::from(parallel);
    let modes = check_modes(&lin, stats)?;
    check_rigid_count(net, &lin, &modes)?;
    stats.rigid_undamped += modes.undamped.iter().filter(|m| m.rigid_body).count();
    stats.rigid_damped += modes.damped.iter().filter(|d| d.rigid_body).count();
    stats.overdamped += modes.damped.iter().filter(|d| d.overdamped).count();
    check_undamped_agreement(net, stats)?;
    check_dense(&lin, &modes, stats)?;
    check_response(&lin, stats)
}

/// `check_network`, a panic inside it turned into an error (so that the
/// failing network is printed).
fn checked(net: &Network, stats: &mut Stats) -> Result<(), String> {
    catch_unwind(AssertUnwindSafe(|| check_network(net, stats))).unwrap_or_else(|e| {
        let why = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        Err(format!("panicked: {why}"))
    })
}

fn run_random(count: usize, seed: u64) {
    let trace = std::env::var_os("HANDARM_NET_ROBUST_TRACE").is_some();
    let keep_going = std::env::var_os("HANDARM_NET_ROBUST_KEEP_GOING").is_some();
    let mut rng = Rng(seed);
    let mut stats = Stats::default();
    let mut failures = Vec::new();
    let start = Instant::now();
    for i in 0..count {
        let net = draw_model(&mut rng);
        if trace {
            eprintln!("network {i}\n{}", net.to_toml());
        }
        if let Err(e) = checked(&net, &mut stats) {
            let message = format!(
                "network {i} of seed {seed}: {e}\nthe model file:\n{}",
                net.to_toml()
            );
            if !keep_going {
                panic!("{message}");
            }
            eprintln!("{message}");
            failures.push(i);
        }
    }
    eprintln!(
        "seed {seed}: {stats}\n  {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} of {count} networks failed: {failures:?}",
        failures.len()
    );
}

#[test]
fn random_networks_solve() {
    let count = std::env::var("HANDARM_NET_ROBUST_SETS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    run_random(count, 1);
}

#[test]
#[ignore = "the full 100 000 networks: run with --release -- --ignored"]
fn hundred_thousand_networks_solve() {
    run_random(100_000, 2);
}

#[test]
fn regressions_solve() {
    let mut stats = Stats::default();
    for (i, text) in REGRESSIONS.iter().enumerate() {
        let net = Network::from_toml_str(text, "regression").expect("valid");
        if let Err(e) = checked(&net, &mut stats) {
            panic!("regression {i}: {e}\nthe model file:\n{text}");
        }
    }
}

/// The built-in models pass the same checks.
#[test]
fn builtin_models_solve() {
    let mut stats = Stats::default();
    for name in all_presets() {
        let net = match load(name).expect("built in") {
            Preset::Seed(p) => Network::seed(&p, Some(name)),
            Preset::Network(n) => n,
        };
        if let Err(e) = checked(&net, &mut stats) {
            panic!("{name}: {e}\nthe model file:\n{}", net.to_toml());
        }
    }
}

/// The generator reaches what it is meant to: every size, the link in
/// about one network in three, parallel elements, rigid masses, networks
/// without any element to the handle, free parts.
#[test]
fn the_generator_covers_the_model_space() {
    let mut rng = Rng(1);
    let (mut sizes, mut links, mut parallel, mut rigids, mut no_handle, mut free) =
        ([0usize; 9], 0, 0, 0, 0, 0);
    let count = 3000;
    for _ in 0..count {
        let net = draw_model(&mut rng);
        sizes[net.bodies().len()] += 1;
        links += usize::from(!net.links().is_empty());
        let e = net.elements();
        parallel += usize::from(e.iter().enumerate().any(|(i, a)| {
            e[..i]
                .iter()
                .any(|b| b.between == a.between || b.between == [a.between[1], a.between[0]])
        }));
        rigids += usize::from(!net.rigids().is_empty());
        no_handle += usize::from(!e.iter().any(|x| x.between.contains(&Node::Handle)));
        free += usize::from(free_parts(&net, |k, _| k > 0.0) > 0);
    }
    assert!(sizes[1..].iter().all(|&s| s > count / 12), "{sizes:?}");
    assert!(links > count / 4 && links < count * 2 / 5, "{links}");
    assert!(parallel > count / 20, "{parallel}");
    assert!(rigids > count / 2, "{rigids}");
    assert!(no_handle > count / 50, "{no_handle}");
    assert!(free > count / 20, "{free}");
}

/// With C = βK (every damper β times its spring, the link's shoulder pairs
/// too) each undamped mode ω gives exactly the roots of
/// λ² + βω²λ + ω² = 0: every damped root checked against the undamped
/// solver relative to itself (1e-10, as `tests/robustness.rs`), across
/// frequencies many decades apart. β is drawn log-uniformly where every
/// βk lies in the damping's range (a network with no such β is skipped).
/// Returns the networks compared and the failures (model files).
fn proportional(count: usize, seed: u64) -> (usize, Vec<String>) {
    let mut rng = Rng(seed);
    let mut compared = 0;
    let mut failures = Vec::new();
    for _ in 0..count {
        let net = draw_model(&mut rng);
        let mut pairs: Vec<(f64, Field)> = Vec::new();
        for e in net.elements() {
            pairs.push((e.k, Field::C));
        }
        for l in net.links() {
            let v = &l.values;
            pairs.extend([(v.kx, Field::Cx), (v.ky, Field::Cy), (v.kt, Field::Ct)]);
        }
        let (mut lo, mut hi) = (0f64, f64::INFINITY);
        for &(k, cf) in pairs.iter().filter(|(k, _)| *k > 0.0) {
            lo = lo.max(cf.range().min / k);
            hi = hi.min(cf.range().max / k);
        }
        let u = rng.unit();
        if !(lo > 0.0 && lo <= hi && hi.is_finite()) {
            continue;
        }
        let beta = (lo.ln() + (hi.ln() - lo.ln()) * u).exp();
        let c = |k: f64, cf: Field| {
            let r = cf.range();
            (beta * k).clamp(r.min, r.max) * f64::from(k > 0.0)
        };
        let mut parts = net.parts();
        for e in &mut parts.elements {
            e.c = c(e.k, Field::C);
        }
        for l in &mut parts.links {
            let v = &mut l.values;
            (v.cx, v.cy, v.ct) = (c(v.kx, Field::Cx), c(v.ky, Field::Cy), c(v.kt, Field::Ct));
        }
        let net = Network::new(parts).expect("inside the ranges");
        compared += 1;
        let lin = Linear::new(&net);
        let modes = match network_modes(&lin) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("beta {beta:e}: {e}\n{}", net.to_toml()));
                continue;
            }
        };
        let mut roots = Vec::new();
        for u in modes.undamped.iter().filter(|u| !u.rigid_body) {
            let w = u.omega_rad_s;
            let b = beta * w * w;
            let disc = Complex64::new(b * b - 4.0 * w * w, 0.0).sqrt();
            // The smaller real root by Vieta's rule, without cancellation.
            let big = (-b - disc) / 2.0;
            roots.extend([big, Complex64::new(w * w, 0.0) / big]);
        }
        for root in roots {
            let hit = modes.damped.iter().any(|d| {
                (d.lambda - root).norm() < 1e-10 * root.norm()
                    || (d.lambda.conj() - root).norm() < 1e-10 * root.norm()
            });
            if !hit {
                failures.push(format!(
                    "beta {beta:e}: root {root:e} not among {:?}\n{}",
                    modes.damped.iter().map(|d| d.lambda).collect::<Vec<_>>(),
                    net.to_toml()
                ));
                break;
            }
        }
    }
    (compared, failures)
}

#[test]
fn proportional_damping_matches_the_undamped_modes() {
    let (compared, failures) = proportional(1000, 7);
    eprintln!(
        "proportional damping: {compared} compared, {} failed",
        failures.len()
    );
    for f in &failures {
        eprintln!("{f}");
    }
    assert!(compared > 250, "only {compared} networks had a beta");
    assert!(
        failures.is_empty(),
        "{} failed: {}",
        failures.len(),
        failures[0]
    );
}

/// A network from masses, elements (a, b, k, c) and an optional link
/// (its elbow is `Node::Elbow(0)`).
fn build(masses: &[f64], elements: &[(Node, Node, f64, f64)], link: Option<LinkValues>) -> Network {
    Network::new(NetworkParts {
        name: None,
        axis: None,
        bodies: masses
            .iter()
            .enumerate()
            .map(|(i, &mass)| Body {
                name: format!("b{i}"),
                mass,
                group: "arm".into(),
            })
            .collect(),
        links: link
            .into_iter()
            .map(|values| Link {
                name: "link".into(),
                group: "link".into(),
                values,
            })
            .collect(),
        elements: elements
            .iter()
            .enumerate()
            .map(|(i, &(a, b, k, c))| Element {
                name: format!("e{i}"),
                between: [a, b],
                k,
                c,
                group: if i.is_multiple_of(2) { "palm" } else { "arm" }.into(),
            })
            .collect(),
        rigids: vec![Rigid {
            name: "skin".into(),
            mass: 0.02,
            group: "palm".into(),
        }],
    })
    .expect("inside the rules")
}

/// The corners of the model space the random draw reaches rarely: chains
/// of eight bodies alternating between the ranges' ends, eight equal
/// frequencies (decoupled, and coupled through a hub), eight bodies held by
/// dampers alone at an exact root (λ = −1e6/1e3), a star on the elbow of an
/// extreme link, a link with no shoulder at all, the rest angle at π/2.
#[test]
fn the_corners_of_the_model_space_solve() {
    use Node::{Body as B, Elbow, Ground, Handle};
    let alt = |i: usize, a: f64, b: f64| if i.is_multiple_of(2) { a } else { b };
    let chain = |k0: f64, k1: f64, c0: f64, c1: f64| -> Vec<(Node, Node, f64, f64)> {
        (0..8)
            .map(|i| {
                let from = if i == 0 { Handle } else { B(i - 1) };
                (from, B(i), alt(i, k0, k1), alt(i, c0, c1))
            })
            .collect()
    };
    let heavy_light: Vec<f64> = (0..8).map(|i| alt(i, 1e3, 1e-4)).collect();
    let light_heavy: Vec<f64> = (0..8).map(|i| alt(i, 1e-4, 1e3)).collect();
    let link = |kx: f64, ky: f64, kt: f64, c: f64, rest_angle: f64| LinkValues {
        mass: 1e3,
        inertia: 1e-9,
        length: 10.0,
        com: 10.0,
        rest_angle,
        kx,
        cx: c,
        ky,
        cy: c,
        kt,
        ct: c.min(1e4),
    };
    let mut cases: Vec<(&str, Network)> = vec![
        (
            "chain, heavy-light, stiff-soft",
            build(&heavy_light, &chain(1e12, 1e-2, 1e6, 1e-3), None),
        ),
        (
            "chain, heavy-light, soft-stiff, undamped",
            build(&heavy_light, &chain(1e-2, 1e12, 0.0, 0.0), None),
        ),
        (
            "chain, springs only every other one",
            build(&heavy_light, &chain(0.0, 1e12, 1e6, 1e-3), None),
        ),
    ];
    let same = vec![2.0; 8];
    let decoupled: Vec<_> = (0..8).map(|i| (B(i), Ground, 1e4, 10.0)).collect();
    cases.push(("eight equal frequencies", build(&same, &decoupled, None)));
    let dampers: Vec<_> = (0..8).map(|i| (Handle, B(i), 0.0, 1e6)).collect();
    cases.push((
        "eight damper-held bodies at an exact root",
        build(&[1e3; 8], &dampers, None),
    ));
    let mut hub = vec![(Handle, B(0), 1e5, 50.0)];
    hub.extend((1..8).map(|i| (B(0), B(i), 1e6, 1.0)));
    cases.push(("a hub with seven equal bodies", build(&same, &hub, None)));
    let mut star = vec![(Handle, B(0), 1e12, 1e6)];
    star.extend((0..8).map(|i| (Elbow(0), B(i), alt(i, 1e12, 1e-2), alt(i, 0.0, 1e6))));
    cases.push((
        "a star on an extreme link's elbow",
        build(
            &light_heavy,
            &star,
            Some(link(1e12, 1e12, 0.0, 0.0, std::f64::consts::PI - 1e-3)),
        ),
    ));
    cases.push((
        "a link with no shoulder",
        build(
            &[1.0],
            &[(Handle, B(0), 1e5, 10.0), (B(0), Elbow(0), 1e4, 1.0)],
            Some(link(0.0, 0.0, 0.0, 0.0, 1.0)),
        ),
    ));
    cases.push((
        "the rest angle at pi/2",
        build(
            &[1.0, 0.5],
            &[
                (Handle, B(0), 1e5, 10.0),
                (B(0), B(1), 1e3, 1.0),
                (B(1), Elbow(0), 1e4, 1.0),
            ],
            Some(link(1e4, 1e4, 1.0, 1.0, std::f64::consts::FRAC_PI_2)),
        ),
    ));
    // Round values: ω² = k/m exact, so K − ω²M has a row that is exactly
    // 0 at the computed ω (the inverse iteration once found no shape, in
    // the undamped and the damped analysis both), alone and beside a free
    // part.
    for (m, k, c) in [
        (1.0, 1.0, 0.0),
        (1.0, 4.0, 1.0),
        (0.25, 1.0, 0.0),
        (2.0, 8.0, 0.5),
    ] {
        cases.push(("a round body", build(&[m], &[(Handle, B(0), k, c)], None)));
        cases.push((
            "a round body beside a free part",
            build(
                &[m, 1.0, 1.0],
                &[(Ground, B(0), k, c), (B(1), B(2), 1.0, c)],
                None,
            ),
        ));
    }
    let mut stats = Stats::default();
    let mut failed = Vec::new();
    for (what, net) in &cases {
        if let Err(e) = checked(net, &mut stats) {
            eprintln!("{what}: {e}\nthe model file:\n{}", net.to_toml());
            failed.push(*what);
        }
    }
    assert!(failed.is_empty(), "failed: {failed:?}");
}

/// Networks that once failed, by construction rather than by draw: most
/// gave `ModalError::Pairing`. Several identical (or nearly identical)
/// strongly overdamped cells, each a light body between a stiff spring and
/// a strong damper (c² ≫ mk), give clusters of nearly equal real roots at
/// −c/m and −k/c; the Aberth iterates of such a cluster come out off the
/// real axis by more than `REAL_REL` (1e-12 of |λ|) and not in conjugate
/// pairs (now: taken as real within the iteration's stall threshold where
/// the tighter split leaves roots unpaired). Two lost a slow undamped root
/// beside a free part (now: the polish from the f64 roots must converge,
/// not stall, or the Newton-polygon start runs). Random draws (log-uniform
/// values) almost never repeat a cell: none of the 100 000 failed this way.
fn hard_cases() -> Vec<(String, Network)> {
    use Node::{Body as B, Handle};
    let alt = |i: usize, a: f64, b: f64| if i.is_multiple_of(2) { a } else { b };
    let light_heavy: Vec<f64> = (0..8).map(|i| alt(i, 1e-4, 1e3)).collect();
    let chain = |k0: f64, k1: f64, c0: f64, c1: f64| -> Vec<(Node, Node, f64, f64)> {
        (0..8)
            .map(|i| {
                let from = if i == 0 { Handle } else { B(i - 1) };
                (from, B(i), alt(i, k0, k1), alt(i, c0, c1))
            })
            .collect()
    };
    let mut cases: Vec<(String, Network)> = vec![
        (
            "chain, light-heavy, stiff-soft".into(),
            build(&light_heavy, &chain(1e12, 1e-2, 1e-3, 1e6), None),
        ),
        (
            "chain, light-heavy, springs only every other one".into(),
            build(&light_heavy, &chain(1e12, 0.0, 1e-3, 1e6), None),
        ),
    ];
    // A hub held by the handle, with equal overdamped branches.
    for (branches, m, k, c) in [
        (5, 1e-4, 1e9, 1e6),
        (6, 1e-3, 1e5, 1e4),
        (7, 1e-4, 1e8, 1e5),
        (7, 1e-4, 1e9, 1e6),
    ] {
        let mut masses = vec![1.0];
        masses.extend(std::iter::repeat_n(m, branches));
        let mut elements = vec![(Handle, B(0), 1e4, 10.0)];
        elements.extend((1..=branches).map(|i| (B(0), B(i), k, c)));
        cases.push((
            format!("{branches} branches of m {m:e}, k {k:e}, c {c:e}"),
            build(&masses, &elements, None),
        ));
    }
    // Stiffness-proportional damping with c clamped at the top of its
    // range: four elements share k/c, four real roots near -k/c = -2663.
    let text = r#"[[body]]
name = "b0"
mass = 0.0001
group = "palm"
[[body]]
name = "b1"
mass = 0.17874180445246884
group = "palm"
[[body]]
name = "b2"
mass = 0.0001
group = "fingers"
[[body]]
name = "b4"
mass = 313.3571525456728
group = "palm"
[[body]]
name = "b5"
mass = 0.0001
group = "wrist"
[[body]]
name = "b7"
mass = 0.02100557622683501
group = "fingers"
[[element]]
name = "e1"
between = ["b1", "b0"]
k = 1672622468.1230862
c = 628049.6688803028
group = "wrist"
[[element]]
name = "e2"
between = ["b0", "b2"]
k = 2663200939.3541512
c = 999999.9999999999
group = "wrist"
[[element]]
name = "e4"
between = ["b0", "b4"]
k = 2663200939.3541512
c = 999999.9999999999
group = "wrist"
[[element]]
name = "e5"
between = ["b2", "b5"]
k = 1528046448.7404313
c = 573763.1082057952
group = "fingers"
[[element]]
name = "e7"
between = ["b5", "b7"]
k = 2663200939.3541512
c = 999999.9999999999
group = "fingers"
[[element]]
name = "e9"
between = ["b5", "ground"]
k = 2.6632009393541516
c = 0.001
group = "wrist""#;
    cases.push((
        "proportional damping, clamped".into(),
        Network::from_toml_str(text, "known failure").expect("valid"),
    ));
    // Another failure, of the f64 fast path (4076ed7; f94186c solves it):
    // undamped, a slow mode (1000 kg on 0.01 N/m, ω = 3.2e-3) beside a
    // free part (the double root at 0): the f64 Aberth puts the pair ±iω
    // on the real axis (±ω), the double-double polish from there stalls
    // and is accepted, and the damped analysis returns a root near 0 in
    // place of ±iω (its shape the free part's, so only the comparison with
    // the undamped modes sees it). Network 61976 of seed 2, reduced.
    cases.push((
        "undamped: a slow mode beside a free part".into(),
        build(
            &[1000.0, 0.0006038288411275896, 0.0036559835049177355],
            &[
                (Handle, B(0), 0.01, 0.0),
                (B(2), B(1), 596838284.7415237, 0.0),
            ],
            None,
        ),
    ));
    cases.push((
        "undamped: a slow mode beside a free part, round values".into(),
        build(
            &[1000.0, 1e-3, 1e-3],
            &[(Handle, B(0), 0.01, 0.0), (B(1), B(2), 1e9, 0.0)],
            None,
        ),
    ));
    cases
}

/// Known failures of the solver, run with `--ignored`: four elements of
/// stiffness-proportional damping with c clamped at the top of its range
/// share k/c, so four real roots coincide near −k/c = −2663; they come out
/// 1e-7 apart, each its own entry, and their shapes' residuals are 1e-8 of
/// the scale (the tests hold 1e-9). Grouping such roots as one cluster
/// would give the null space at their mean.
const KNOWN_FAILURES: &[&str] = &["proportional damping, clamped"];

fn check_cases(keep: impl Fn(&str) -> bool) {
    let cases: Vec<(String, Network)> = hard_cases()
        .into_iter()
        .filter(|(what, _)| keep(what))
        .collect();
    let mut stats = Stats::default();
    let mut failed = Vec::new();
    for (what, net) in &cases {
        if let Err(e) = checked(net, &mut stats) {
            eprintln!("{what}: {e}\nthe model file:\n{}", net.to_toml());
            failed.push(what.clone());
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {} failed: {failed:?}",
        failed.len(),
        cases.len()
    );
}

#[test]
fn hard_cases_solve() {
    check_cases(|what| !KNOWN_FAILURES.contains(&what));
}

#[test]
#[ignore = "a known solver failure: four coinciding real roots of proportional damping"]
fn known_failures_solve() {
    check_cases(|what| KNOWN_FAILURES.contains(&what));
}
