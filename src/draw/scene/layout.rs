//! The scene step for any network: a layout from the topology, then a pose
//! of the network drawn as the seed arm is drawn ([`crate::draw::scene`]).
//!
//! The layout ([`Layout::of`]) is a layered drawing of the network as a
//! tree grown from the handle:
//!
//! - the handle's grip sits at the left, as the seed's, tall enough for
//!   every element that starts on it;
//! - each body and each link's elbow stands in the column of its distance
//!   from the handle (in elements, breadth first);
//! - rows come from a depth-first walk of that tree: a node sits in its
//!   first child's row, and every further branch takes the next free row
//!   below, so a side branch (the fingers beside the palm) lies in a row of
//!   its own and no two tree elements cross. The branch holding the link
//!   comes first, so the upper arm rises from the top row;
//! - an element to a child in a lower row leaves its parent along a rigid
//!   bar down the parent's side, so every tree element is drawn along the
//!   handle's axis; an element between two nodes of one column is drawn
//!   upright between them;
//! - an element to the ground ends on a hatched wall of its own in the
//!   next column; a link's shoulder has the seed's wall, ceiling and
//!   spiral anchor;
//! - rigid masses (the skin under a contact) are drawn on the grip, in the
//!   row of the first contact of their group;
//! - a body's block grows with the cube root of its mass, within limits;
//!   bodies of a group that the top row does not hold (the fingers) are
//!   filled in [`crate::draw::scene::Palette::branch`];
//! - gaps between columns widen to fit the labels of the elements in them.
//!
//! As in the seed's scene, displacements are multiplied by one display
//! scale; bodies move along x, a link's elbow in the plane, and it turns
//! about its elbow.

use glam::{DVec2, Vec2};

use crate::draw::font;
use crate::draw::scene::{
    self, Overlay, PALETTE, Pens, Primitive, Rect, Scene, Style, ViewOptions, block, hatch, label,
    polyline,
};
use crate::physics::network::{Network, Node};

/// A configuration of a network: its coordinates in
/// [`crate::physics::network::linear::Linear::coordinates`] order (a
/// link's θ absolute, rad), and the handle's displacement x0.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Coordinates, m and rad.
    pub q: Vec<f64>,
    /// Handle displacement, m.
    pub x0: f64,
}

impl Pose {
    /// The reference configuration of `network`: every body at rest, each
    /// link at its rest angle.
    pub fn reference(network: &Network) -> Pose {
        let nb = network.bodies().len();
        let mut q = vec![0.0; nb + 3 * network.links().len()];
        for (i, l) in network.links().iter().enumerate() {
            q[nb + 3 * i + 2] = l.values.rest_angle;
        }
        Pose { q, x0: 0.0 }
    }
}

/// Everything one picture of a network depends on.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The model.
    pub network: &'a Network,
    /// Its layout ([`Layout::of`] of the same network).
    pub layout: &'a Layout,
    /// The configuration to draw.
    pub pose: &'a Pose,
    /// Drawn displacement per physical displacement.
    pub scale: f64,
    /// Faint configurations behind the main one.
    pub overlays: &'a [Overlay<Pose>],
    /// Caption lines, top-left.
    pub caption: &'a [String],
    /// What else to show.
    pub view: &'a ViewOptions,
    /// Width / height of the target.
    pub aspect: f64,
}

/// What a point of the drawing moves with.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mover {
    Handle,
    Body(usize),
    Elbow(usize),
    Fixed,
}

/// A point of the drawing: where it is at rest, and what carries it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Anchor {
    mover: Mover,
    rest: DVec2,
}

/// One element as drawn: its ends, the bar that carries one end off its
/// node, and its label.
#[derive(Debug, Clone, PartialEq)]
struct Placed {
    element: usize,
    ends: [Anchor; 2],
    /// A rigid bar from the node's face to `ends[0]`, if the element does
    /// not start on the face itself.
    bar: Option<Anchor>,
    upright: bool,
    label_at: DVec2,
    label_anchor: [f32; 2],
}

/// The drawing's layout of one network, at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Each body's block centre and half size, m.
    bodies: Vec<(DVec2, [f64; 2])>,
    /// Whether each body is filled in the branch colour.
    branch: Vec<bool>,
    /// Whether each body's label goes below it (an upright element
    /// arrives on its top).
    label_below: Vec<bool>,
    /// Each link's elbow.
    elbows: Vec<DVec2>,
    /// The grip's centre and half size.
    grip: (DVec2, [f64; 2]),
    /// Each rigid mass's centre and half size (moving with the handle).
    rigids: Vec<(DVec2, [f64; 2])>,
    /// Hatched walls: the wall's two ends, at rest.
    walls: Vec<[DVec2; 2]>,
    elements: Vec<Placed>,
}

/// Column pitch's least gap between blocks, m.
const MIN_GAP: f64 = 0.075;
/// How far the grip reaches above its top row, m: the housing's room.
const HOUSING_ROOM: f64 = 0.12;
/// Distance between rows, m.
const ROW_PITCH: f64 = 0.13;
/// How far a bar stands off its node's face, m.
const BAR_STANDOFF: f64 = 0.012;
/// Label size the layout leaves room for, m (the print labels of a
/// figure some 80 mm wide; the screen's are 0.017).
const LABEL_ROOM: f64 = 0.022;
/// A spring and its damper sit this far either side of their axis, m.
const ELEMENT_OFFSET: f64 = 0.018;
/// The gap from an element's axis to its label, m.
const LABEL_CLEARANCE: f64 = ELEMENT_OFFSET + 0.008 + 0.006;

/// The body-block half size for a mass: its cube root, within limits.
fn body_half(mass: f64) -> [f64; 2] {
    let h = (0.036 * mass.max(0.0).cbrt()).clamp(0.026, 0.042);
    [0.72 * h, h]
}

fn rigid_half(mass: f64) -> [f64; 2] {
    [0.007, (0.09 * mass.max(0.0).cbrt()).clamp(0.012, 0.026)]
}

/// Width of `text` in labels of [`LABEL_ROOM`], m.
fn label_width(font: &ab_glyph::FontRef<'_>, text: &str) -> f64 {
    f64::from(font::measure(font, text, LABEL_ROOM as f32)[0])
}

/// Each column's gap to the next: room for the names of the elements in
/// it between the body names that overhang it, and for the body names.
fn column_gaps(
    network: &Network,
    tree: &Tree,
    half_w: &[f64],
    font: &ab_glyph::FontRef<'_>,
) -> Vec<f64> {
    let columns = half_w.len();
    // A body's name overhangs its block into the gaps either side, by
    // up to `overhang[d]` in column d.
    let mut overhang = vec![0.0f64; columns + 1];
    let mut named = vec![false; columns];
    for (i, b) in network.bodies().iter().enumerate() {
        let d = tree.depth[1 + i];
        let over = (label_width(font, &b.name) / 2.0 - half_w[d]).max(0.0);
        overhang[d] = overhang[d].max(over);
        named[d] = true;
    }
    let mut gap = vec![MIN_GAP; columns];
    for e in network.elements() {
        let d = e
            .between
            .iter()
            .filter_map(|&n| slot_of(tree, n))
            .map(|v| tree.depth[v])
            .min()
            .unwrap_or(0);
        // The element's name between the names overhanging its gap.
        let width = label_width(font, &e.name) + 0.02 + overhang[d] + overhang[d + 1];
        gap[d] = gap[d].max(width);
    }
    for d in (0..columns).filter(|&d| named[d]) {
        let over = overhang[d] + 0.01;
        gap[d] = gap[d].max(MIN_GAP + 2.0 * over);
        if d > 0 {
            gap[d - 1] = gap[d - 1].max(MIN_GAP + 2.0 * over);
        }
    }
    gap
}

/// A node of the layout's tree: the handle, a body, an elbow, or a ground
/// element's wall (by element).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Handle,
    Body(usize),
    Elbow(usize),
    Wall(usize),
}

/// The layout's tree: each slot's column, parent and children.
struct Tree {
    slots: Vec<Slot>,
    depth: Vec<usize>,
    children: Vec<Vec<usize>>,
    row: Vec<usize>,
}

impl Tree {
    fn index(&self, s: Slot) -> usize {
        self.slots.iter().position(|&x| x == s).unwrap_or(0)
    }

    fn of(network: &Network) -> Tree {
        let mut slots = vec![Slot::Handle];
        slots.extend((0..network.bodies().len()).map(Slot::Body));
        slots.extend((0..network.links().len()).map(Slot::Elbow));
        let node_slot = |n: Node| match n {
            Node::Handle => Some(0),
            Node::Body(i) => Some(1 + i),
            Node::Elbow(l) => Some(1 + network.bodies().len() + l),
            Node::Ground => None,
        };
        let nodes = slots.len();
        let mut adjacent = vec![Vec::new(); nodes];
        for e in network.elements() {
            if let (Some(a), Some(b)) = (node_slot(e.between[0]), node_slot(e.between[1])) {
                adjacent[a].push(b);
                adjacent[b].push(a);
            }
        }
        // Breadth first from the handle, then from any node it does not
        // reach (joined to the rest only through the ground), one column on.
        let mut depth = vec![usize::MAX; nodes];
        let mut parent = vec![usize::MAX; nodes];
        let mut order = Vec::with_capacity(nodes);
        for start in 0..nodes {
            if depth[start] != usize::MAX {
                continue;
            }
            depth[start] = if start == 0 {
                0
            } else {
                parent[start] = 0;
                1
            };
            let mut queue = std::collections::VecDeque::from([start]);
            while let Some(v) = queue.pop_front() {
                order.push(v);
                for &w in &adjacent[v] {
                    if depth[w] == usize::MAX {
                        depth[w] = depth[v] + 1;
                        parent[w] = v;
                        queue.push_back(w);
                    }
                }
            }
        }
        let mut children = vec![Vec::new(); nodes];
        for &v in &order[1..] {
            children[parent[v]].push(v);
        }
        for (i, e) in network.elements().iter().enumerate() {
            let ends = e.between.map(node_slot);
            if let [Some(v), None] | [None, Some(v)] = ends {
                slots.push(Slot::Wall(i));
                depth.push(depth[v] + 1);
                children.push(Vec::new());
                children[v].push(slots.len() - 1);
            }
        }
        // The branch holding a link first, then the larger branches, so
        // the main chain runs along the top row.
        let mut size = vec![1usize; slots.len()];
        let mut holds_link = vec![false; slots.len()];
        for &v in order.iter().rev() {
            holds_link[v] |= matches!(slots[v], Slot::Elbow(_));
            for &c in &children[v] {
                size[v] += size[c];
                holds_link[v] |= holds_link[c];
            }
        }
        for list in &mut children {
            list.sort_by_key(|&c| (!holds_link[c], std::cmp::Reverse(size[c])));
        }
        let mut tree = Tree {
            row: vec![0; slots.len()],
            slots,
            depth,
            children,
        };
        let mut next = 0;
        tree.assign_rows(0, &mut next);
        tree
    }

    /// Rows by a depth-first walk: a node in its first child's row, a
    /// leaf in the next free one.
    fn assign_rows(&mut self, v: usize, next: &mut usize) {
        let kids = self.children[v].clone();
        if kids.is_empty() {
            self.row[v] = *next;
            *next += 1;
            return;
        }
        for (k, &c) in kids.iter().enumerate() {
            self.assign_rows(c, next);
            if k == 0 {
                self.row[v] = self.row[c];
            }
        }
    }
}

impl Layout {
    /// Link `link`'s elbow at rest, m.
    #[cfg(test)]
    pub(crate) fn elbow(&self, link: usize) -> DVec2 {
        self.elbows[link]
    }

    /// The layout of `network` (see the module's description).
    pub fn of(network: &Network) -> Layout {
        let tree = Tree::of(network);
        let font = font::font();
        let nb = network.bodies().len();
        let columns = tree.depth.iter().copied().max().unwrap_or(0) + 1;
        // Each column's widest half block, and the room its gaps need.
        let mut half_w = vec![0.0f64; columns];
        half_w[0] = 0.016;
        for (i, b) in network.bodies().iter().enumerate() {
            let d = tree.depth[1 + i];
            half_w[d] = half_w[d].max(body_half(b.mass)[0]);
        }
        for (v, s) in tree.slots.iter().enumerate() {
            if matches!(s, Slot::Elbow(_)) {
                half_w[tree.depth[v]] = half_w[tree.depth[v]].max(0.012);
            }
        }
        let gap = column_gaps(network, &tree, &half_w, &font);
        let mut column_x = vec![-0.43; columns];
        for d in 1..columns {
            column_x[d] = column_x[d - 1] + half_w[d - 1] + gap[d - 1] + half_w[d];
        }
        let y_of = |v: usize| -(tree.row[v] as f64) * ROW_PITCH;
        let x_of = |v: usize| column_x[tree.depth[v]];

        let bodies: Vec<(DVec2, [f64; 2])> = network
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| (DVec2::new(x_of(1 + i), y_of(1 + i)), body_half(b.mass)))
            .collect();
        let top_groups: Vec<&str> = network
            .bodies()
            .iter()
            .enumerate()
            .filter(|(i, _)| tree.row[1 + i] == 0)
            .map(|(_, b)| b.group.as_str())
            .collect();
        let branch = network
            .bodies()
            .iter()
            .map(|b| !top_groups.contains(&b.group.as_str()))
            .collect();
        let elbows: Vec<DVec2> = (0..network.links().len())
            .map(|l| {
                let v = 1 + nb + l;
                DVec2::new(x_of(v), y_of(v))
            })
            .collect();
        // The grip spans the rows of the elements that start on it.
        let handle_rows: Vec<f64> = network
            .elements()
            .iter()
            .filter_map(|e| {
                let other = match e.between {
                    [Node::Handle, n] | [n, Node::Handle] => n,
                    _ => return None,
                };
                slot_of(&tree, other).map(&y_of)
            })
            .collect();
        let top = handle_rows.iter().copied().fold(0.0, f64::max);
        let bottom = handle_rows.iter().copied().fold(0.0, f64::min);
        let rigid_y = rigid_rows(network, &tree, &y_of, bottom);
        let bottom = rigid_y.iter().copied().fold(bottom, f64::min);
        // Room above the top row for the tool's housing.
        let (top, bottom) = (top + HOUSING_ROOM, bottom - 0.06);
        let grip_half = [0.016, (top - bottom) / 2.0];
        let grip = (DVec2::new(column_x[0], (top + bottom) / 2.0), grip_half);

        let mut layout = Layout {
            label_below: vec![false; bodies.len()],
            bodies,
            branch,
            elbows,
            grip,
            rigids: Vec::new(),
            walls: Vec::new(),
            elements: Vec::new(),
        };
        layout.rigids = network
            .rigids()
            .iter()
            .zip(rigid_y)
            .map(|(r, y)| {
                let half = rigid_half(r.mass);
                (DVec2::new(grip.0.x + grip_half[0] + half[0], y), half)
            })
            .collect();
        layout.place_elements(network, &tree, &column_x, &half_w, &gap);
        layout
    }

    /// The right face of what a node's elements start from, at row `y`.
    fn face(&self, node: Node, y: f64, right: bool) -> Anchor {
        let side = if right { 1.0 } else { -1.0 };
        match node {
            Node::Handle => {
                let (gc, gh) = self.grip;
                // Over a rigid mass in that row, from its face.
                let x = self
                    .rigids
                    .iter()
                    .find(|(c, _)| (c.y - y).abs() < 1e-9)
                    .map_or(gc.x + gh[0], |(c, h)| c.x + h[0]);
                Anchor {
                    mover: Mover::Handle,
                    rest: DVec2::new(x, y),
                }
            }
            Node::Body(i) => {
                let (c, h) = self.bodies[i];
                Anchor {
                    mover: Mover::Body(i),
                    rest: DVec2::new(c.x + side * h[0], y),
                }
            }
            Node::Elbow(l) => Anchor {
                mover: Mover::Elbow(l),
                rest: DVec2::new(self.elbows[l].x + side * 0.012, y),
            },
            Node::Ground => Anchor {
                mover: Mover::Fixed,
                rest: DVec2::new(0.0, y),
            },
        }
    }

    fn centre(&self, node: Node) -> DVec2 {
        match node {
            Node::Handle => self.grip.0,
            Node::Body(i) => self.bodies[i].0,
            Node::Elbow(l) => self.elbows[l],
            Node::Ground => DVec2::ZERO,
        }
    }

    fn place_elements(
        &mut self,
        network: &Network,
        tree: &Tree,
        column_x: &[f64],
        half_w: &[f64],
        gap: &[f64],
    ) {
        for (i, e) in network.elements().iter().enumerate() {
            let [a, b] = e.between;
            let placed = if a == Node::Ground || b == Node::Ground {
                let node = if a == Node::Ground { b } else { a };
                let v = slot_of(tree, node).unwrap_or(0);
                let wall = tree.index(Slot::Wall(i));
                let y = -(tree.row[wall] as f64) * ROW_PITCH;
                let d = tree.depth[v];
                let wall_x = column_x[d] + half_w[d] + gap[d].min(MIN_GAP + 0.03);
                self.walls
                    .push([DVec2::new(wall_x, y - 0.045), DVec2::new(wall_x, y + 0.045)]);
                self.along(node, y, wall_x, i)
            } else {
                let (ca, cb) = (self.centre(a), self.centre(b));
                let (va, vb) = (slot_of(tree, a).unwrap_or(0), slot_of(tree, b).unwrap_or(0));
                if tree.depth[va] == tree.depth[vb] && a != Node::Handle {
                    // Same column: upright, from the upper block down.
                    let (up, down) = if ca.y >= cb.y { (a, b) } else { (b, a) };
                    self.upright(up, down, i)
                } else {
                    let (left, right) = if tree.depth[va] < tree.depth[vb] {
                        ((a, va), (b, vb))
                    } else {
                        ((b, vb), (a, va))
                    };
                    self.between(left, right, i)
                }
            };
            if placed.upright
                && let Mover::Body(i) = placed.ends[1].mover
            {
                self.label_below[i] = true;
            }
            self.elements.push(placed);
        }
    }

    /// An element from `node` along the axis at row `y` to a wall at
    /// `wall_x`, off a bar where the row is not the node's.
    fn along(&self, node: Node, y: f64, wall_x: f64, element: usize) -> Placed {
        let centre = self.centre(node);
        let face = self.face(node, centre.y, true);
        let off_row = centre.y != y;
        let start = Anchor {
            mover: face.mover,
            rest: DVec2::new(face.rest.x + if off_row { BAR_STANDOFF } else { 0.0 }, y),
        };
        let end = Anchor {
            mover: Mover::Fixed,
            rest: DVec2::new(wall_x, y),
        };
        Placed {
            element,
            ends: [start, end],
            bar: off_row.then_some(face),
            upright: false,
            label_at: DVec2::new((start.rest.x + wall_x) / 2.0, y + LABEL_CLEARANCE),
            label_anchor: [0.5, 1.0],
        }
    }

    /// An element between two nodes of one column, the upper first.
    fn upright(&self, up: Node, down: Node, element: usize) -> Placed {
        let bottom_of = |n: Node| match n {
            Node::Body(i) => self.bodies[i].0 - DVec2::new(0.0, self.bodies[i].1[1]),
            other => self.centre(other),
        };
        let top_of = |n: Node| match n {
            Node::Body(i) => self.bodies[i].0 + DVec2::new(0.0, self.bodies[i].1[1]),
            other => self.centre(other),
        };
        let mover = |n: Node| match n {
            Node::Handle => Mover::Handle,
            Node::Body(i) => Mover::Body(i),
            Node::Elbow(l) => Mover::Elbow(l),
            Node::Ground => Mover::Fixed,
        };
        let (a, b) = (bottom_of(up), top_of(down));
        Placed {
            element,
            ends: [
                Anchor {
                    mover: mover(up),
                    rest: a,
                },
                Anchor {
                    mover: mover(down),
                    rest: b,
                },
            ],
            bar: None,
            upright: true,
            label_at: (a + b) / 2.0 + DVec2::new(LABEL_CLEARANCE, 0.0),
            label_anchor: [0.0, 0.5],
        }
    }

    /// An element from `left` (a column before) to `right`: along the
    /// axis at the right node's row, off a bar where the rows differ.
    fn between(
        &self,
        (left, _): (Node, usize),
        (right, _): (Node, usize),
        element: usize,
    ) -> Placed {
        let y = self.centre(right).y;
        let end = self.face(right, y, false);
        let (start, bar) = if left == Node::Handle || self.centre(left).y == y {
            (self.face(left, y, true), None)
        } else {
            let face = self.face(left, self.centre(left).y, true);
            let start = Anchor {
                mover: face.mover,
                rest: DVec2::new(face.rest.x + BAR_STANDOFF, y),
            };
            (start, Some(face))
        };
        Placed {
            element,
            ends: [start, end],
            bar,
            upright: false,
            label_at: DVec2::new((start.rest.x + end.rest.x) / 2.0, y + LABEL_CLEARANCE),
            label_anchor: [0.5, 1.0],
        }
    }
}

/// The height of each rigid mass on the grip: the row of the first
/// contact of its group, else (none, or taken) a slot of its own below the
/// grip's lowest row `bottom`.
fn rigid_rows(
    network: &Network,
    tree: &Tree,
    y_of: &dyn Fn(usize) -> f64,
    bottom: f64,
) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    let mut spare = bottom - ROW_PITCH / 2.0;
    for r in network.rigids() {
        let row = network.elements().iter().find_map(|e| {
            let other = match e.between {
                [Node::Handle, n] | [n, Node::Handle] => n,
                _ => return None,
            };
            (e.group == r.group).then(|| slot_of(tree, other)).flatten()
        });
        let y = match row.map(y_of) {
            Some(y) if !out.iter().any(|o| (o - y).abs() < 1e-9) => y,
            _ => {
                spare -= RIGID_PITCH;
                spare + RIGID_PITCH
            }
        };
        out.push(y);
    }
    out
}

/// Spacing of the rigid masses without a contact row of their own, m.
const RIGID_PITCH: f64 = 0.07;

/// The layout slot of a node (none for the ground).
fn slot_of(tree: &Tree, n: Node) -> Option<usize> {
    match n {
        Node::Handle => Some(0),
        Node::Body(i) => Some(tree.index(Slot::Body(i))),
        Node::Elbow(l) => Some(tree.index(Slot::Elbow(l))),
        Node::Ground => None,
    }
}

/// The drawn positions of one configuration.
struct Moved<'a> {
    layout: &'a Layout,
    network: &'a Network,
    pose: &'a Pose,
    scale: f64,
}

impl Moved<'_> {
    fn shift(&self, mover: Mover) -> DVec2 {
        let s = self.scale;
        let nb = self.network.bodies().len();
        match mover {
            Mover::Handle => DVec2::new(s * self.pose.x0, 0.0),
            Mover::Body(i) => DVec2::new(s * self.pose.q[i], 0.0),
            Mover::Elbow(l) => {
                DVec2::new(s * self.pose.q[nb + 3 * l], s * self.pose.q[nb + 3 * l + 1])
            }
            Mover::Fixed => DVec2::ZERO,
        }
    }

    fn at(&self, a: Anchor) -> DVec2 {
        a.rest + self.shift(a.mover)
    }

    /// A link's drawn angle.
    fn theta(&self, l: usize) -> f64 {
        let nb = self.network.bodies().len();
        let rest = self.network.links()[l].values.rest_angle;
        rest + self.scale * (self.pose.q[nb + 3 * l + 2] - rest)
    }
}

/// The scene step for a network.
pub fn build(frame: &Frame) -> Scene {
    let mut prims = Vec::with_capacity(512);
    let rest_pose = Pose::reference(frame.network);
    let (min, mut max) = extent(frame.network, frame.layout);
    if frame.view.print_width_pt.is_none() {
        // On screen the caption's size is fixed in metres: the view is at
        // least as wide as its longest line.
        let font = font::font();
        let size = Pens::SCREEN.caption;
        let widest = frame
            .caption
            .iter()
            .map(|l| f64::from(font::measure(&font, l, size)[0]))
            .fold(0.0, f64::max);
        max.x = max.x.max(min.x + widest + 1.2 * f64::from(size));
    }
    let (view, pens) =
        scene::view_and_pens_for(min, max, frame.caption.len(), frame.view, frame.aspect);
    draw_ground(&mut prims, frame.network, frame.layout, pens);
    let draw = |prims: &mut Vec<Primitive>, pose: &Pose, scale: f64, style: Style| {
        let moved = Moved {
            layout: frame.layout,
            network: frame.network,
            pose,
            scale,
        };
        draw_model(prims, &moved, style);
    };
    if frame.view.ghost {
        let ghost = Style {
            tint: Some(PALETTE.ghost),
            alpha: 0.9,
            pens,
        };
        draw(&mut prims, &rest_pose, 1.0, ghost);
    }
    for o in frame.overlays {
        let style = Style {
            tint: Some(o.color),
            alpha: o.alpha,
            pens,
        };
        draw(&mut prims, &o.pose, frame.scale, style);
    }
    let full = Style {
        tint: None,
        alpha: 1.0,
        pens,
    };
    draw(&mut prims, frame.pose, frame.scale, full);
    if frame.view.labels {
        let moved = |pose| Moved {
            layout: frame.layout,
            network: frame.network,
            pose,
            scale: frame.scale,
        };
        // Where labels at this size would touch at rest (a printed
        // figure's labels are larger beside the drawing than the
        // screen's), each is moved clear of those before it: by the same
        // offset in every frame, so that none jumps as the arm moves.
        let mut at_rest = Vec::new();
        draw_labels(&mut at_rest, &moved(&rest_pose), pens.label);
        let offsets = clear_offsets(&anchored_boxes(&at_rest));
        let start = prims.len();
        draw_labels(&mut prims, &moved(frame.pose), pens.label);
        let texts = prims[start..].iter_mut().filter_map(|p| match p {
            Primitive::Text { pos, .. } => Some(pos),
            _ => None,
        });
        for (pos, offset) in texts.zip(offsets) {
            *pos += offset;
        }
    }
    scene::push_caption(&mut prims, view, frame.caption, pens.caption);
    Scene {
        view,
        background: (!frame.view.transparent).then_some(PALETTE.background),
        primitives: prims,
    }
}

/// The rectangle the drawing at rest covers, with the seed's margins.
fn extent(network: &Network, layout: &Layout) -> (DVec2, DVec2) {
    let mut min = DVec2::splat(f64::INFINITY);
    let mut max = DVec2::splat(f64::NEG_INFINITY);
    let mut take = |p: DVec2| {
        min = min.min(p);
        max = max.max(p);
    };
    let (gc, gh) = layout.grip;
    // The tool's housing behind the grip's top.
    take(gc - DVec2::new(gh[0] + 0.09 + 0.03, gh[1] + 0.05));
    take(gc + DVec2::new(gh[0], gh[1] + 0.02));
    for (c, h) in &layout.bodies {
        take(*c - DVec2::new(h[0], h[1]) - DVec2::new(0.0, 0.03));
        take(*c + DVec2::new(h[0], h[1] + 0.045));
    }
    for w in &layout.walls {
        take(w[0] - DVec2::new(0.0, 0.01));
        take(w[1] + DVec2::new(0.03, 0.01));
    }
    for p in &layout.elements {
        take(p.ends[0].rest - DVec2::new(0.0, 0.04));
        take(p.ends[1].rest + DVec2::new(0.0, 0.04));
        take(p.label_at + DVec2::new(0.0, LABEL_ROOM));
    }
    for (l, link) in network.links().iter().enumerate() {
        let e = layout.elbows[l];
        let v = &link.values;
        let s = e + DVec2::new(v.rest_angle.cos(), v.rest_angle.sin()) * v.length;
        let gap = scene::LinkLayout::default().anchor_gap;
        take(e - DVec2::new(0.04, 0.08));
        take(s + DVec2::new(gap + 0.04, gap + 0.035));
        take(s - DVec2::new(0.12, 0.08));
    }
    (min, max)
}

/// The walls of the ground elements and each link's body anchors.
fn draw_ground(prims: &mut Vec<Primitive>, network: &Network, layout: &Layout, pens: Pens) {
    for w in &layout.walls {
        hatch(prims, w[0], w[1], DVec2::X, pens);
    }
    for (l, link) in network.links().iter().enumerate() {
        let g = link_geometry(network, l, layout.elbows[l], link.values.rest_angle);
        scene::draw_link_ground(prims, &g, &scene::LinkLayout::default(), pens);
    }
}

/// The seed's geometry of link `l` with its elbow at `elbow`, turned to
/// `theta`.
fn link_geometry(network: &Network, l: usize, elbow: DVec2, theta: f64) -> scene::Geometry {
    let v = &network.links()[l].values;
    let dir = DVec2::new(theta.cos(), theta.sin());
    scene::Geometry {
        elbow,
        shoulder: elbow + dir * v.length,
        com: elbow + dir * v.com,
        theta,
    }
}

fn draw_model(prims: &mut Vec<Primitive>, m: &Moved, style: Style) {
    let layout = m.layout;
    let network = m.network;
    // The tool: the grip and its housing, as the seed's.
    let (gc, gh) = layout.grip;
    let handle = gc + m.shift(Mover::Handle);
    let housing = [0.045, 0.026];
    let housing_at = handle + DVec2::new(-gh[0] - housing[0], gh[1] - housing[1] - 0.012);
    block(prims, housing_at, housing, PALETTE.handle, style);
    block(prims, handle, gh, PALETTE.handle, style);
    for (c, h) in &layout.rigids {
        block(
            prims,
            *c + m.shift(Mover::Handle),
            *h,
            PALETTE.handle,
            style,
        );
    }
    for p in &layout.elements {
        let e = &network.elements()[p.element];
        let a = m.at(p.ends[0]);
        let b = m.at(p.ends[1]);
        let rest_len = (p.ends[1].rest - p.ends[0].rest).length();
        if let Some(bar) = p.bar {
            let from = m.at(bar);
            let corner = DVec2::new(a.x, from.y);
            polyline(
                prims,
                &[from, corner, a],
                style.line(),
                style.c(PALETTE.ink),
            );
        }
        scene::element(prims, a, b, rest_len, (e.k > 0.0, e.c > 0.0), style);
    }
    for (i, (c, h)) in layout.bodies.iter().enumerate() {
        let fill = if layout.branch[i] {
            PALETTE.branch
        } else {
            PALETTE.mass
        };
        block(prims, *c + m.shift(Mover::Body(i)), *h, fill, style);
    }
    for l in 0..network.links().len() {
        let rest = network.links()[l].values.rest_angle;
        let rest_g = link_geometry(network, l, layout.elbows[l], rest);
        let elbow = layout.elbows[l] + m.shift(Mover::Elbow(l));
        let g = link_geometry(network, l, elbow, m.theta(l));
        scene::draw_link(
            prims,
            &scene::LinkLayout::default(),
            rest,
            &rest_g,
            &g,
            style,
        );
    }
}

fn draw_labels(prims: &mut Vec<Primitive>, m: &Moved, size: f32) {
    let layout = m.layout;
    let network = m.network;
    let pad = 0.006;
    for (i, (c, h)) in layout.bodies.iter().enumerate() {
        let (side, anchor) = if layout.label_below[i] {
            (-1.0, [0.5, 0.0])
        } else {
            (1.0, [0.5, 1.0])
        };
        let at = *c + m.shift(Mover::Body(i)) + DVec2::new(0.0, side * (h[1] + pad));
        label(prims, at, &network.bodies()[i].name, anchor, size);
    }
    for (r, (c, h)) in network.rigids().iter().zip(&layout.rigids) {
        // Left of the grip, level with the rigid mass.
        let (gc, gh) = layout.grip;
        let at = DVec2::new(gc.x - gh[0] - pad, c.y) + m.shift(Mover::Handle);
        let _ = h;
        label(prims, at, &r.name, [1.0, 0.5], size);
    }
    for p in &layout.elements {
        let shift = (m.shift(p.ends[0].mover) + m.shift(p.ends[1].mover)) / 2.0;
        let name = &network.elements()[p.element].name;
        label(prims, p.label_at + shift, name, p.label_anchor, size);
    }
    let (gc, gh) = layout.grip;
    let below = gc - DVec2::new(0.0, gh[1] + pad) + m.shift(Mover::Handle);
    label(prims, below, "x0(t)", [0.5, 0.0], size);
    for (l, link) in network.links().iter().enumerate() {
        let elbow = layout.elbows[l] + m.shift(Mover::Elbow(l));
        let g = link_geometry(network, l, elbow, m.theta(l));
        scene::draw_link_labels(
            prims,
            &scene::LinkLayout::default(),
            &g,
            [&link.name, "kx", "cx", "ky", "cy", "kt", "ct"],
            size,
        );
    }
}

/// Every world rectangle a label of `scene` covers, with its text.
pub fn label_boxes(scene: &Scene) -> Vec<(String, Rect)> {
    (anchored_boxes(&scene.primitives).into_iter())
        .map(|(text, r, _)| (text, r))
        .collect()
}

/// The gap [`clear_offsets`] leaves between two labels, as a fraction of
/// the lower one's height.
const LABEL_GAP: f32 = 0.15;

/// The most labels one label is moved past before it stays where it is.
const LABEL_MOVES: usize = 8;

/// An offset for each of `boxes` (in order) that moves it clear of every
/// box before it that it overlaps, or until [`LABEL_MOVES`] moves are
/// spent: the labels of a small printed figure, which touch where the
/// screen's do not. A label moves away from what it names: up where it
/// stands above its point (anchor 1), down where below (0), and off the
/// side of the other label's centre where it stands beside it.
fn clear_offsets(boxes: &[(String, Rect, f32)]) -> Vec<Vec2> {
    let mut placed: Vec<Rect> = Vec::with_capacity(boxes.len());
    let mut out = Vec::with_capacity(boxes.len());
    for (_, b, anchor_y) in boxes {
        let mut r = *b;
        for _ in 0..LABEL_MOVES {
            let Some(o) = placed.iter().find(|o| {
                r.min.x < o.max.x && o.min.x < r.max.x && r.min.y < o.max.y && o.min.y < r.max.y
            }) else {
                break;
            };
            let gap = LABEL_GAP * (r.max.y - r.min.y);
            let up = match *anchor_y {
                a if a > 0.75 => true,
                a if a < 0.25 => false,
                _ => r.min.y + r.max.y >= o.min.y + o.max.y,
            };
            let dy = if up {
                o.max.y + gap - r.min.y
            } else {
                o.min.y - gap - r.max.y
            };
            r.min.y += dy;
            r.max.y += dy;
        }
        out.push(r.min - b.min);
        placed.push(r);
    }
    out
}

/// Every world rectangle a text of `prims` covers, with its text and its
/// vertical anchor.
fn anchored_boxes(prims: &[Primitive]) -> Vec<(String, Rect, f32)> {
    let font = font::font();
    prims
        .iter()
        .filter_map(|p| match p {
            Primitive::Text {
                pos,
                text,
                size,
                anchor,
                ..
            } => {
                let [w, h] = font::measure(&font, text, *size);
                let min = *pos - Vec2::new(anchor[0] * w, (1.0 - anchor[1]) * h);
                Some((
                    text.clone(),
                    Rect {
                        min,
                        max: min + Vec2::new(w, h),
                    },
                    anchor[1],
                ))
            }
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::network::builtin;
    use crate::physics::network::{Body, Element, Link, NetworkParts, Rigid};

    fn scene_of(n: &Network, layout: &Layout) -> Scene {
        build(&Frame {
            network: n,
            layout,
            pose: &Pose::reference(n),
            scale: 1.0,
            overlays: &[],
            caption: &["caption".to_owned()],
            view: &ViewOptions::default(),
            aspect: 4.0 / 3.0,
        })
    }

    fn rect(min: DVec2, max: DVec2) -> Rect {
        Rect {
            min: min.min(max).as_vec2(),
            max: min.max(max).as_vec2(),
        }
    }

    fn centred(c: DVec2, h: [f64; 2]) -> Rect {
        rect(c - DVec2::new(h[0], h[1]), c + DVec2::new(h[0], h[1]))
    }

    /// Whether two rectangles overlap by more than `slack` m each way.
    fn overlap(a: &Rect, b: &Rect, slack: f32) -> bool {
        a.min.x + slack < b.max.x
            && b.min.x + slack < a.max.x
            && a.min.y + slack < b.max.y
            && b.min.y + slack < a.max.y
    }

    /// The box an element's spring, damper and yokes cover.
    fn element_box(p: &Placed) -> Rect {
        let (a, b) = (p.ends[0].rest, p.ends[1].rest);
        let w = ELEMENT_OFFSET + 0.009;
        if p.upright {
            rect(a - DVec2::new(w, 0.0), b + DVec2::new(w, 0.0))
        } else {
            rect(a - DVec2::new(0.0, w), b + DVec2::new(0.0, w))
        }
    }

    /// The drawing's boxes at rest: (what, box, the nodes it joins).
    fn boxes(n: &Network, layout: &Layout) -> Vec<(String, Rect, Vec<Mover>)> {
        let mut out = Vec::new();
        let (gc, gh) = layout.grip;
        out.push(("grip".to_owned(), centred(gc, gh), vec![Mover::Handle]));
        for (i, (c, h)) in layout.bodies.iter().enumerate() {
            out.push((
                n.bodies()[i].name.clone(),
                centred(*c, *h),
                vec![Mover::Body(i)],
            ));
        }
        for (r, (c, h)) in layout.rigids.iter().enumerate() {
            out.push((
                n.rigids()[r].name.clone(),
                centred(*c, *h),
                vec![Mover::Handle],
            ));
        }
        for p in &layout.elements {
            let movers = vec![p.ends[0].mover, p.ends[1].mover];
            out.push((n.elements()[p.element].name.clone(), element_box(p), movers));
        }
        out
    }

    /// Nothing overlaps: labels neither each other nor any part; parts
    /// only where they join (an element and its end nodes, the grip and
    /// what rides on it).
    fn assert_nothing_overlaps(what: &str, n: &Network) {
        let layout = Layout::of(n);
        let scene = scene_of(n, &layout);
        let labels = label_boxes(&scene);
        let parts = boxes(n, &layout);
        for (i, (a, ra)) in labels.iter().enumerate() {
            for (b, rb) in &labels[i + 1..] {
                assert!(!overlap(ra, rb, 0.0), "{what}: labels {a} and {b} overlap");
            }
            for (b, rb, _) in &parts {
                assert!(!overlap(ra, rb, 0.0), "{what}: label {a} overlaps {b}");
            }
        }
        for (i, (a, ra, ma)) in parts.iter().enumerate() {
            for (b, rb, mb) in &parts[i + 1..] {
                let joined = ma.iter().any(|m| mb.contains(m) && *m != Mover::Fixed);
                assert!(
                    joined || !overlap(ra, rb, 1e-4),
                    "{what}: {a} and {b} overlap ({ra:?}, {rb:?})"
                );
            }
        }
    }

    #[test]
    fn nothing_overlaps_in_the_built_in_models() {
        let glove = crate::physics::network::glove::Glove::new(30000.0, 20.0, 0.015)
            .expect("a valid glove");
        for name in builtin::all_presets() {
            let n = builtin::load(name).expect("built-in").network(name);
            assert_nothing_overlaps(name, &n);
            // With a glove on: a node and an element more at every contact.
            let gloved = glove.apply(&n).expect("gloved").network;
            assert_nothing_overlaps(&format!("{name} with a glove"), &gloved);
        }
    }

    #[test]
    fn printed_labels_keep_apart() {
        // At a journal's column (85 mm) and page width, 7 pt labels are
        // larger beside the drawing than the screen's: the seed arm's
        // `handle-palm` met `palm`, and its `cy` covered `ct`. Each frame,
        // not only the rest pose, keeps them apart.
        for name in builtin::all_presets() {
            let n = builtin::load(name).expect("built-in").network(name);
            let layout = Layout::of(&n);
            let mut moved = Pose::reference(&n);
            for q in moved.q.iter_mut().take(n.bodies().len()) {
                *q += 0.004;
            }
            for width_mm in [85.0, 170.0] {
                for pose in [Pose::reference(&n), moved.clone()] {
                    let scene = build(&Frame {
                        network: &n,
                        layout: &layout,
                        pose: &pose,
                        scale: 1.0,
                        overlays: &[],
                        caption: &[],
                        view: &ViewOptions {
                            print_width_pt: Some(width_mm / 25.4 * 72.0),
                            ..ViewOptions::default()
                        },
                        aspect: 4.0 / 3.0,
                    });
                    let labels = label_boxes(&scene);
                    for (i, (a, ra)) in labels.iter().enumerate() {
                        for (b, rb) in &labels[i + 1..] {
                            assert!(
                                !overlap(ra, rb, 0.0),
                                "{name} at {width_mm} mm: labels {a} and {b} overlap"
                            );
                        }
                    }
                }
            }
        }
    }

    /// SplitMix64, fixed and seedable.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random tree of 1–8 bodies grown from the handle, ground ties on
    /// some, rigid masses in the contacts' groups, on a third the seed's
    /// upper arm hung off one body; names as long as the built-ins'.
    fn random_tree(rng: &mut Rng) -> Network {
        let nb = 1 + rng.below(8);
        let groups = ["palm", "fingers", "thumb"];
        let bodies: Vec<Body> = (0..nb)
            .map(|i| Body {
                name: format!("body-{i}"),
                mass: (rng.unit() * 8.0 - 6.0).exp(),
                group: groups[rng.below(3)].to_owned(),
            })
            .collect();
        let node = |j: usize| {
            if j == 0 {
                Node::Handle
            } else {
                Node::Body(j - 1)
            }
        };
        let mut elements = Vec::new();
        let push = |elements: &mut Vec<Element>, between: [Node; 2], rng: &mut Rng| {
            elements.push(Element {
                name: format!("element-{}", elements.len()),
                between,
                k: if rng.below(4) == 0 { 0.0 } else { 1e4 },
                c: if rng.below(4) == 0 { 0.0 } else { 50.0 },
                group: groups[rng.below(3)].to_owned(),
            });
            if elements.last().is_some_and(|e| e.k == 0.0 && e.c == 0.0) {
                elements.last_mut().expect("pushed").k = 1e4;
            }
        };
        for i in 0..nb {
            let parent = node(rng.below(i + 1));
            push(&mut elements, [parent, Node::Body(i)], rng);
            if rng.below(4) == 0 {
                push(&mut elements, [Node::Body(i), Node::Ground], rng);
            }
        }
        let links = if rng.below(3) == 0 {
            let p = crate::physics::params::Params::preset("report").expect("report");
            let seed = Network::seed(&p, None);
            push(
                &mut elements,
                [Node::Body(rng.below(nb)), Node::Elbow(0)],
                rng,
            );
            vec![Link {
                name: "upper-arm".into(),
                ..seed.links()[0].clone()
            }]
        } else {
            Vec::new()
        };
        let rigids = (0..rng.below(3))
            .map(|i| Rigid {
                name: format!("skin-{i}"),
                mass: 0.01,
                group: groups[rng.below(3)].to_owned(),
            })
            .collect();
        Network::new(NetworkParts {
            bodies,
            links,
            elements,
            rigids,
            ..NetworkParts::default()
        })
        .expect("a tree inside the rules")
    }

    #[test]
    fn nothing_overlaps_in_random_trees() {
        let mut rng = Rng(17);
        for k in 0..300 {
            let n = random_tree(&mut rng);
            assert_nothing_overlaps(&format!("tree {k}: {}", n.to_toml()), &n);
        }
    }
}
