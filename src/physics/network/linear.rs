//! A network linearised about its reference configuration: coordinates,
//! M, C and K, and each element's stretch.
//!
//! Every body has one coordinate (its displacement along the handle's
//! axis); a link has three, in the seed arm's order: its elbow's x and y
//! and its angle θ (as a deviation from the rest angle θ̃). Every element
//! stretches by `Δ = h x0 + Σ g_j q_j`, linear in the coordinates and the
//! handle's motion x0:
//!
//! - an element between nodes A and B: `Δ = x_A − x_B`, where the handle's
//!   x is x0, the ground's 0 and an elbow's the link's x;
//! - a link's shoulder along x: `x − L sin θ̃ · θ`; along y:
//!   `y + L cos θ̃ · θ`; its rotation: `θ` (`model.md`, Linearisation).
//!
//! Then `K = Σ k g gᵀ`, `C = Σ c g gᵀ`, the excitation is
//! `Q = −Σ (k x0 + c x0') h g`, the force the handle exerts on the arm is
//! `F = Σ h (k Δ + c Δ') + Σ m_rigid x0''`, and each damper absorbs
//! `½ c Ω² |Δ|²` on average in a harmonic motion. M holds the bodies'
//! masses and each link's block (as the seed's upper arm).

use nalgebra::DMatrix;

use super::{Field, MAX_DOF, Network, Node, link_value};

/// One coordinate of a network.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// A body's name, or a link's `NAME.x`, `NAME.y`, `NAME.theta`.
    pub name: String,
    /// `m` or `rad`.
    pub unit: &'static str,
}

/// What an element or a link's shoulder pair does: its stiffness, damping
/// and linearised stretch.
#[derive(Debug, Clone, PartialEq)]
pub struct Stretch {
    /// The element's name, or a link's `NAME.shoulder-x`, `NAME.shoulder-y`,
    /// `NAME.shoulder-rotation`.
    pub name: String,
    /// The group its power and share count towards.
    pub group: String,
    /// Stiffness (N/m, or N m/rad for a rotation).
    pub k: f64,
    /// Damping (N s/m, or N m s/rad).
    pub c: f64,
    /// The gain of the handle's motion x0 in the stretch: ±1 for an element
    /// touching the handle, else 0.
    pub handle: f64,
    /// The coordinates in the stretch and their gains (at most two).
    pub terms: Vec<(usize, f64)>,
}

/// A network's linearised equations `M q'' + C q' + K q = Q(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    /// The model.
    pub network: Network,
    /// The coordinates, in the order of every vector and matrix.
    pub coordinates: Vec<Coordinate>,
    /// Mass matrix.
    pub m: DMatrix<f64>,
    /// Damping matrix.
    pub c: DMatrix<f64>,
    /// Stiffness matrix.
    pub k: DMatrix<f64>,
    /// Every element (file order), then each link's shoulder x, y and
    /// rotation pairs.
    pub stretches: Vec<Stretch>,
    /// Rigid masses moving with the handle: (group, kg).
    pub rigid: Vec<(String, f64)>,
    /// The groups, in [`Network::groups`] order.
    pub groups: Vec<String>,
}

/// The values of one link block of M: `(m, m Lg sin θ̃, m Lg cos θ̃,
/// m Lg² + J)`, the seed's `M` entries (`model.md`).
pub(crate) fn link_mass(v: &super::LinkValues) -> (f64, f64, f64, f64) {
    let (s, c) = v.rest_angle.sin_cos();
    let a = v.mass * v.com;
    (v.mass, a * s, a * c, a * v.com + v.inertia)
}

impl Linear {
    /// The linearisation of `network`.
    pub fn new(network: &Network) -> Linear {
        let nb = network.bodies().len();
        let mut coordinates: Vec<Coordinate> = network
            .bodies()
            .iter()
            .map(|b| Coordinate {
                name: b.name.clone(),
                unit: "m",
            })
            .collect();
        for l in network.links() {
            for (suffix, unit) in [("x", "m"), ("y", "m"), ("theta", "rad")] {
                coordinates.push(Coordinate {
                    name: format!("{}.{suffix}", l.name),
                    unit,
                });
            }
        }
        let n = coordinates.len();
        let link_base = |i: usize| nb + 3 * i;
        // The coordinate of a node's x, or the handle / ground.
        let x_of = |node: Node| match node {
            Node::Body(i) => Some(i),
            Node::Elbow(i) => Some(link_base(i)),
            _ => None,
        };
        let mut stretches = Vec::new();
        for e in network.elements() {
            let mut terms = Vec::new();
            let mut handle = 0.0;
            for (node, sign) in [(e.between[0], 1.0), (e.between[1], -1.0)] {
                match (node, x_of(node)) {
                    (_, Some(j)) => terms.push((j, sign)),
                    (Node::Handle, None) => handle = sign,
                    _ => {}
                }
            }
            stretches.push(Stretch {
                name: e.name.clone(),
                group: e.group.clone(),
                k: e.k,
                c: e.c,
                handle,
                terms,
            });
        }
        let mut m = DMatrix::zeros(n, n);
        for (i, b) in network.bodies().iter().enumerate() {
            m[(i, i)] = b.mass;
        }
        for (i, l) in network.links().iter().enumerate() {
            let v = &l.values;
            let (x, y, t) = (link_base(i), link_base(i) + 1, link_base(i) + 2);
            let (s, c) = v.rest_angle.sin_cos();
            let pair = |suffix: &str, field_k: Field, field_c: Field, terms| Stretch {
                name: format!("{}.{suffix}", l.name),
                group: l.group.clone(),
                k: link_value(v, field_k),
                c: link_value(v, field_c),
                handle: 0.0,
                terms,
            };
            stretches.push(pair(
                "shoulder-x",
                Field::Kx,
                Field::Cx,
                vec![(x, 1.0), (t, -v.length * s)],
            ));
            stretches.push(pair(
                "shoulder-y",
                Field::Ky,
                Field::Cy,
                vec![(y, 1.0), (t, v.length * c)],
            ));
            stretches.push(pair(
                "shoulder-rotation",
                Field::Kt,
                Field::Ct,
                vec![(t, 1.0)],
            ));
            let (mass, ms, mc, mt) = link_mass(v);
            m[(x, x)] = mass;
            m[(y, y)] = mass;
            m[(t, t)] = mt;
            m[(x, t)] = -ms;
            m[(t, x)] = -ms;
            m[(y, t)] = mc;
            m[(t, y)] = mc;
        }
        let mut k = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        for s in &stretches {
            for &(i, gi) in &s.terms {
                for &(j, gj) in &s.terms {
                    k[(i, j)] += s.k * gi * gj;
                    c[(i, j)] += s.c * gi * gj;
                }
            }
        }
        Linear {
            network: network.clone(),
            coordinates,
            m,
            c,
            k,
            stretches,
            rigid: network
                .rigids()
                .iter()
                .map(|r| (r.group.clone(), r.mass))
                .collect(),
            groups: network.groups(),
        }
    }

    /// Each link's angle coordinate and its rest angle θ̃, rad (the
    /// coordinates are the bodies, then x, y, θ per link).
    pub fn rest_angles(&self) -> Vec<(usize, f64)> {
        let nb = self.network.bodies().len();
        (self.network.links().iter().enumerate())
            .map(|(i, l)| (nb + 3 * i + 2, l.values.rest_angle))
            .collect()
    }

    /// The number of coordinates.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Each link's name and the indices in [`Linear::stretches`] of
    /// its shoulder x and y: the shoulder's motion, the link's far end
    /// against the ground.
    pub fn shoulders(&self) -> Vec<(&str, [usize; 2])> {
        let base = self.network.elements().len();
        (self.network.links().iter().enumerate())
            .map(|(i, l)| (l.name.as_str(), [base + 3 * i, base + 3 * i + 1]))
            .collect()
    }

    /// The index of each group in [`Linear::groups`].
    pub fn group_index(&self, group: &str) -> usize {
        self.groups
            .iter()
            .position(|g| g == group)
            .unwrap_or_default()
    }
}

/// A post-order of each tree of the forest `adjacent` over n coordinates,
/// rooted at its first coordinate: the order, each coordinate's parent
/// (`usize::MAX` for a root), the roots and their number.
pub(crate) fn post_order(
    n: usize,
    adjacent: &[[bool; MAX_DOF]; MAX_DOF],
) -> ([usize; MAX_DOF], [usize; MAX_DOF], [usize; MAX_DOF], usize) {
    let mut order = [0; MAX_DOF];
    let mut placed = 0;
    let mut parent = [usize::MAX; MAX_DOF];
    let mut visited = [false; MAX_DOF];
    let mut roots = [0; MAX_DOF];
    let mut root_count = 0;
    // (coordinate, next neighbour to look at); a path is at most n long.
    let mut stack = [(0usize, 0usize); MAX_DOF];
    for start in 0..n {
        if visited[start] {
            continue;
        }
        roots[root_count] = start;
        root_count += 1;
        visited[start] = true;
        stack[0] = (start, 0);
        let mut depth = 1;
        while depth > 0 {
            let (v, next) = stack[depth - 1];
            if let Some(w) = (next..n).find(|&w| adjacent[v][w] && !visited[w]) {
                stack[depth - 1].1 = w + 1;
                visited[w] = true;
                parent[w] = v;
                stack[depth] = (w, 0);
                depth += 1;
            } else {
                order[placed] = v;
                placed += 1;
                depth -= 1;
            }
        }
    }
    (order, parent, roots, root_count)
}
