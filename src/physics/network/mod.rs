//! Models as data: any lumped hand-arm network read from a model file.
//!
//! A [`Network`] is bodies moving along the handle's axis, elements (a
//! spring and a damper in parallel) between two nodes, rigid masses that
//! move with the handle, and at most one rotating [`Link`] (the seed arm's
//! upper arm: a rigid bar with its own three shoulder pairs, whose elbow is
//! a node elements can join). `handle` (the prescribed motion x0) and
//! `ground` (the body, fixed) are reserved node names.
//!
//! A `Network` obeys every rule once built ([`Network::new`],
//! [`Network::from_toml_str`], [`Network::from_file`]): every value finite
//! and inside its key's documented range ([`Field::range`]), every name
//! unique, no element joining a node to itself or the handle to the
//! ground, every body touched by an element, and the free coordinates
//! forming a tree (see [`NetworkError`]). The file format is documented in
//! `docs/models.md` and [`file`](mod@file); the built-in models in [`builtin`].
//!
//! The seed arm of `model.md` is one network among them
//! ([`Network::seed`]); [`Network::as_seed`] recognises it again, so the
//! modes and the harmonic response of a model of that topology take the
//! seed's chain solver as their fast path (`network_modes`,
//! `Harmonic`), to the seed's digits.

pub mod builtin;
pub mod dynamics;
pub mod file;
pub mod glove;
pub mod linear;
pub mod response;

use crate::physics::params::{ParamKey, ParamRange, ParamValues, Params, THETA_MARGIN};

/// The ISO 5349-1 hand axes a handle may move along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// Across the palm (along the knuckles' normal).
    Xh,
    /// Along the handle.
    Yh,
    /// Along the forearm (the seed arm's x in the standard posture).
    Zh,
}

impl Axis {
    /// Every axis.
    pub const ALL: [Axis; 3] = [Axis::Xh, Axis::Yh, Axis::Zh];

    /// `xh`, `yh` or `zh`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Xh => "xh",
            Axis::Yh => "yh",
            Axis::Zh => "zh",
        }
    }

    /// The axis named `name` (`xh`, `yh`, `zh`).
    pub fn from_name(name: &str) -> Option<Axis> {
        Axis::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// Most free bodies a model may have: the solvers' accuracy is tested on
/// random networks up to this size (`tests/network_robustness.rs`).
pub const MAX_BODIES: usize = 8;
/// Most rotating links a model may have.
pub const MAX_LINKS: usize = 1;
/// Most coordinates a model may have: a body has one, a link three.
pub const MAX_DOF: usize = MAX_BODIES + 3 * MAX_LINKS;

/// A mass moving along the handle's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Unique name; a node elements join.
    pub name: String,
    /// kg.
    pub mass: f64,
    /// The group its share and power count towards.
    pub group: String,
}

/// A mass moving with the handle (the skin under a contact): no degree of
/// freedom, only inertia at the handle.
#[derive(Debug, Clone, PartialEq)]
pub struct Rigid {
    /// Unique name.
    pub name: String,
    /// kg; 0 removes it.
    pub mass: f64,
    /// The group its inertial force counts towards.
    pub group: String,
}

/// A point an element joins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// The tool's handle: prescribed motion x0.
    Handle,
    /// The body: fixed.
    Ground,
    /// A free body, by index into [`Network::bodies`].
    Body(usize),
    /// The elbow of a link, by index into [`Network::links`].
    Elbow(usize),
}

/// A spring and a damper in parallel between two nodes, acting along the
/// handle's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Unique name.
    pub name: String,
    /// The two nodes; never the same, never handle and ground.
    pub between: [Node; 2],
    /// Stiffness, N/m (0: no spring).
    pub k: f64,
    /// Damping, N s/m (0: no damper).
    pub c: f64,
    /// The group its share and power count towards.
    pub group: String,
}

/// A rotating rigid link (the seed arm's upper arm): a bar from the elbow
/// to the shoulder, free in the plane (elbow x and y, angle θ), held at the
/// shoulder by a spring–damper pair along x, one along y and a rotational
/// pair about its rest angle. Its elbow is a node (the link's name) that
/// elements join along x. Its motion is geometrically nonlinear
/// (`model.md`).
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Unique name; as a node, the elbow.
    pub name: String,
    /// The group of its shoulder pairs, and of an element between the
    /// handle or the ground and its elbow (an element from a body to the
    /// elbow takes the body's group).
    pub group: String,
    /// The link's values, by field.
    pub values: LinkValues,
}

/// The values of a [`Link`], SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkValues {
    /// Mass m3, kg.
    pub mass: f64,
    /// Moment of inertia about the centre of mass J3g, kg m².
    pub inertia: f64,
    /// Length L, elbow to shoulder, m.
    pub length: f64,
    /// Distance Lg of the centre of mass from the elbow, m (≤ length).
    pub com: f64,
    /// Rest angle θ̃ from the handle's axis, rad.
    pub rest_angle: f64,
    /// Shoulder stiffness along x (k4), N/m.
    pub kx: f64,
    /// Shoulder damping along x (c4), N s/m.
    pub cx: f64,
    /// Shoulder stiffness along y (k5), N/m.
    pub ky: f64,
    /// Shoulder damping along y (c5), N s/m.
    pub cy: f64,
    /// Shoulder rotational stiffness (kt3), N m/rad.
    pub kt: f64,
    /// Shoulder rotational damping (ct3), N m s/rad.
    pub ct: f64,
}

/// A value's field: what a key of the model sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(
    missing_docs,
    reason = "each variant is documented by name(), unit() and description()"
)]
pub enum Field {
    Mass,
    K,
    C,
    RigidMass,
    LinkMass,
    Inertia,
    Length,
    Com,
    RestAngle,
    Kx,
    Cx,
    Ky,
    Cy,
    Kt,
    Ct,
}

impl Field {
    /// The link's fields, in file order.
    pub const LINK: [Field; 11] = [
        Field::LinkMass,
        Field::Inertia,
        Field::Length,
        Field::Com,
        Field::RestAngle,
        Field::Kx,
        Field::Cx,
        Field::Ky,
        Field::Cy,
        Field::Kt,
        Field::Ct,
    ];

    /// The field's name in a key and in the file.
    pub fn name(self) -> &'static str {
        match self {
            Field::Mass | Field::RigidMass | Field::LinkMass => "mass",
            Field::K => "k",
            Field::C => "c",
            Field::Inertia => "inertia",
            Field::Length => "length",
            Field::Com => "com",
            Field::RestAngle => "rest_angle",
            Field::Kx => "kx",
            Field::Cx => "cx",
            Field::Ky => "ky",
            Field::Cy => "cy",
            Field::Kt => "kt",
            Field::Ct => "ct",
        }
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Field::Mass | Field::RigidMass | Field::LinkMass => "kg",
            Field::K | Field::Kx | Field::Ky => "N/m",
            Field::C | Field::Cx | Field::Cy => "N s/m",
            Field::Inertia => "kg m²",
            Field::Length | Field::Com => "m",
            Field::RestAngle => "rad",
            Field::Kt => "N m/rad",
            Field::Ct => "N m s/rad",
        }
    }

    /// What the value is, in a few words.
    pub fn description(self) -> &'static str {
        match self {
            Field::Mass => "body mass",
            Field::RigidMass => "mass moving with the handle",
            Field::K => "stiffness",
            Field::C => "damping",
            Field::LinkMass => "link mass",
            Field::Inertia => "link inertia about its centre of mass",
            Field::Length => "link length, elbow to shoulder",
            Field::Com => "elbow to the link's centre of mass",
            Field::RestAngle => "link rest angle from the handle's axis",
            Field::Kx => "shoulder stiffness along x",
            Field::Cx => "shoulder damping along x",
            Field::Ky => "shoulder stiffness along y",
            Field::Cy => "shoulder damping along y",
            Field::Kt => "shoulder rotational stiffness",
            Field::Ct => "shoulder rotational damping",
        }
    }

    /// The values the field may take: those of the seed arm's matching
    /// parameter (`ParamKey::range`), the set the solvers are tested on.
    /// A rigid mass may be 0 (none).
    pub fn range(self) -> ParamRange {
        let seed = |key: ParamKey| key.range();
        match self {
            Field::Mass | Field::LinkMass => seed(ParamKey::M1),
            Field::RigidMass => ParamRange {
                zero_allowed: true,
                ..seed(ParamKey::M1)
            },
            Field::K | Field::Kx | Field::Ky => seed(ParamKey::K1),
            Field::C | Field::Cx | Field::Cy => seed(ParamKey::C1),
            Field::Inertia => seed(ParamKey::J3g),
            Field::Length | Field::Com => seed(ParamKey::L),
            Field::RestAngle => seed(ParamKey::ThetaEq),
            Field::Kt => seed(ParamKey::Kt3),
            Field::Ct => seed(ParamKey::Ct3),
        }
    }

    /// What is wrong with `v` as a value of this field, if anything.
    pub fn problem(self, v: f64) -> Option<String> {
        if !v.is_finite() {
            Some("must be a finite number".into())
        } else if !self.range().contains(v) {
            Some(self.rule())
        } else {
            None
        }
    }

    /// The rule of [`Field::range`] in words.
    pub fn rule(self) -> String {
        let r = self.range();
        let n = crate::physics::params::readable_number;
        if self == Field::RestAngle {
            return format!(
                "must lie between {} and pi - {} = {} rad",
                n(r.min),
                n(THETA_MARGIN),
                r.max
            );
        }
        let zero = if r.zero_allowed {
            if matches!(self, Field::RigidMass) {
                "0 (none) or "
            } else {
                "0 (no element) or "
            }
        } else {
            ""
        };
        format!(
            "must be {zero}between {} and {} {}",
            n(r.min),
            n(r.max),
            self.unit()
        )
    }
}

/// Which part of the model a key belongs to, by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// [`Network::bodies`].
    Body(usize),
    /// [`Network::elements`].
    Element(usize),
    /// [`Network::rigids`].
    Rigid(usize),
    /// [`Network::links`].
    Link(usize),
}

/// One value of a model: `PART.FIELD` (`hand.mass`, `tie.k`,
/// `upper-arm.kt`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Key {
    /// The part.
    pub part: Part,
    /// The field.
    pub field: Field,
}

/// A model file or value that breaks a rule: one line naming the file, the
/// line, the key or name, the value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NetworkError {
    /// The file could not be read.
    #[error("{source_name}: cannot read the file: {message}")]
    Io {
        /// The file.
        source_name: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not valid TOML, or not of the model file's shape.
    #[error("{source_name}: line {line}, column {column}: {message}")]
    Syntax {
        /// File or built-in model.
        source_name: String,
        /// 1-based line.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A rule broken.
    #[error("{}{subject}{}: {rule}", place(source_name, *line), if value.is_empty() { String::new() } else { format!(" = {value}") })]
    Rule {
        /// File or built-in model; empty for values not read from a file.
        source_name: String,
        /// 1-based line where known.
        line: Option<usize>,
        /// The key or name (`hand.mass`, `element \`tie\``).
        subject: String,
        /// The value as read, or empty.
        value: String,
        /// The rule, in words.
        rule: String,
    },
}

fn place(source_name: &str, line: Option<usize>) -> String {
    match (source_name.is_empty(), line) {
        (true, _) => String::new(),
        (false, Some(l)) => format!("{source_name}:{l}: "),
        (false, None) => format!("{source_name}: "),
    }
}

/// A model that obeys every rule (module doc). Read-only; a changed value
/// makes a new model through [`Network::with`], which checks the key's rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    name: Option<String>,
    axis: Option<Axis>,
    bodies: Vec<Body>,
    links: Vec<Link>,
    elements: Vec<Element>,
    rigids: Vec<Rigid>,
}

/// The parts of a model before its rules are checked: what
/// [`Network::new`] takes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NetworkParts {
    /// Optional name.
    pub name: Option<String>,
    /// Optional axis.
    pub axis: Option<Axis>,
    /// Free bodies.
    pub bodies: Vec<Body>,
    /// Rotating links (at most one).
    pub links: Vec<Link>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Rigid masses.
    pub rigids: Vec<Rigid>,
}

/// Where each part was written, for messages: 1-based lines (0 unknown).
#[derive(Debug, Clone, Default)]
pub(crate) struct Lines {
    pub bodies: Vec<usize>,
    pub links: Vec<usize>,
    pub elements: Vec<usize>,
    pub rigids: Vec<usize>,
}

/// Reserved node names.
pub const HANDLE: &str = "handle";
/// Reserved node names.
pub const GROUND: &str = "ground";

impl Network {
    /// Checks every rule; the first broken one is the error.
    pub fn new(parts: NetworkParts) -> Result<Network, NetworkError> {
        Network::check(parts, "", &Lines::default())
    }

    pub(crate) fn check(
        parts: NetworkParts,
        source_name: &str,
        lines: &Lines,
    ) -> Result<Network, NetworkError> {
        let rules = Rules { source_name, lines };
        rules.counts(&parts)?;
        rules.names(&parts)?;
        rules.values(&parts)?;
        rules.elements(&parts)?;
        rules.touched(&parts)?;
        let network = Network {
            name: parts.name,
            axis: parts.axis,
            bodies: parts.bodies,
            links: parts.links,
            elements: parts.elements,
            rigids: parts.rigids,
        };
        rules.no_loop(&network)?;
        Ok(network)
    }

    /// The optional name.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The axis the handle moves along, where the file gives it.
    pub fn axis(&self) -> Option<Axis> {
        self.axis
    }

    /// Free bodies, in file order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Rotating links.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Elements, in file order.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Rigid masses.
    pub fn rigids(&self) -> &[Rigid] {
        &self.rigids
    }

    /// The parts, to edit and check again.
    pub fn parts(&self) -> NetworkParts {
        NetworkParts {
            name: self.name.clone(),
            axis: self.axis,
            bodies: self.bodies.clone(),
            links: self.links.clone(),
            elements: self.elements.clone(),
            rigids: self.rigids.clone(),
        }
    }

    /// Whether an element joins the handle: without one the handle drives
    /// nothing, and the impedance is that of the rigid masses alone.
    pub fn touches_handle(&self) -> bool {
        self.elements
            .iter()
            .any(|e| e.between.contains(&Node::Handle))
    }

    /// The name of a node.
    pub fn node_name(&self, node: Node) -> &str {
        match node {
            Node::Handle => HANDLE,
            Node::Ground => GROUND,
            Node::Body(i) => &self.bodies[i].name,
            Node::Elbow(i) => &self.links[i].name,
        }
    }

    /// The groups, in order of first appearance: bodies, links, elements,
    /// rigid masses.
    pub fn groups(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let all = self
            .bodies
            .iter()
            .map(|b| &b.group)
            .chain(self.links.iter().map(|l| &l.group))
            .chain(self.elements.iter().map(|e| &e.group))
            .chain(self.rigids.iter().map(|r| &r.group));
        for g in all {
            if !out.contains(g) {
                out.push(g.clone());
            }
        }
        out
    }

    /// Every key of the model, in file order.
    pub fn keys(&self) -> Vec<Key> {
        let mut out = Vec::new();
        for i in 0..self.bodies.len() {
            out.push(Key {
                part: Part::Body(i),
                field: Field::Mass,
            });
        }
        for i in 0..self.links.len() {
            for field in Field::LINK {
                out.push(Key {
                    part: Part::Link(i),
                    field,
                });
            }
        }
        for i in 0..self.elements.len() {
            for field in [Field::K, Field::C] {
                out.push(Key {
                    part: Part::Element(i),
                    field,
                });
            }
        }
        for i in 0..self.rigids.len() {
            out.push(Key {
                part: Part::Rigid(i),
                field: Field::RigidMass,
            });
        }
        out
    }

    /// The key's name: `PART.FIELD`.
    pub fn key_name(&self, key: Key) -> String {
        let part = match key.part {
            Part::Body(i) => &self.bodies[i].name,
            Part::Element(i) => &self.elements[i].name,
            Part::Rigid(i) => &self.rigids[i].name,
            Part::Link(i) => &self.links[i].name,
        };
        format!("{part}.{}", key.field.name())
    }

    /// The key named `name`: `PART.FIELD`, or, on the seed arm, one of the
    /// seed's flat names (`m1` … `theta_eq`).
    pub fn key(&self, name: &str) -> Option<Key> {
        if let Some(k) = self.keys().into_iter().find(|k| self.key_name(*k) == name) {
            return Some(k);
        }
        let seed = ParamKey::from_name(name)?;
        self.seed_layout()?.key_of(seed)
    }

    /// The value of a key.
    pub fn get(&self, key: Key) -> f64 {
        match key.part {
            Part::Body(i) => self.bodies[i].mass,
            Part::Rigid(i) => self.rigids[i].mass,
            Part::Element(i) => match key.field {
                Field::K => self.elements[i].k,
                _ => self.elements[i].c,
            },
            Part::Link(i) => link_value(&self.links[i].values, key.field),
        }
    }

    /// The model with one value changed, checked against every rule.
    pub fn with(&self, key: Key, value: f64) -> Result<Network, NetworkError> {
        self.with_all(&[(key, value)])
    }

    /// The model with several values changed, checked against every rule.
    pub fn with_all(&self, values: &[(Key, f64)]) -> Result<Network, NetworkError> {
        let mut parts = self.parts();
        for &(key, value) in values {
            match key.part {
                Part::Body(i) => parts.bodies[i].mass = value,
                Part::Rigid(i) => parts.rigids[i].mass = value,
                Part::Element(i) => match key.field {
                    Field::K => parts.elements[i].k = value,
                    _ => parts.elements[i].c = value,
                },
                Part::Link(i) => *link_value_mut(&mut parts.links[i].values, key.field) = value,
            }
        }
        Network::new(parts)
    }

    /// The model with `name = value` applied (`--set`); `source_name`
    /// names where the setting came from in messages.
    pub fn with_setting(
        &self,
        name: &str,
        value: f64,
        source_name: &str,
    ) -> Result<Network, NetworkError> {
        let Some(key) = self.key(name) else {
            let keys: Vec<String> = self.keys().into_iter().map(|k| self.key_name(k)).collect();
            return Err(NetworkError::Rule {
                source_name: source_name.to_owned(),
                line: None,
                subject: format!("key `{name}`"),
                value: String::new(),
                rule: format!(
                    "not a key of this model; its keys are {}{}",
                    keys.join(", "),
                    if self.seed_layout().is_some() {
                        " and the seed arm's m1 … theta_eq"
                    } else {
                        ""
                    }
                ),
            });
        };
        let canonical = self.key_name(key);
        self.with(key, value).map_err(|e| match e {
            NetworkError::Rule {
                subject,
                value,
                rule,
                ..
            } => NetworkError::Rule {
                source_name: source_name.to_owned(),
                line: None,
                // An alias is named as the user wrote it.
                subject: if subject == canonical && name != canonical {
                    format!("{name} ({canonical})")
                } else {
                    subject
                },
                value,
                rule,
            },
            other => other,
        })
    }

    /// The seed arm of `model.md` with these parameters: bodies `palm`
    /// (m1) and `forearm` (m2), the link `upper-arm` (m3, J3g, L, Lg, θ̃
    /// and the shoulder's k4, c4, k5, c5, kt3, ct3), and the elements
    /// `handle-palm` (k1, c1), `palm-forearm` (k2, c2) and
    /// `forearm-elbow` (k3, c3). Its coordinates are in the seed's order
    /// x1, x2, x3, y3, θ3.
    pub fn seed(p: &Params, name: Option<&str>) -> Network {
        let body = |name: &str, mass: f64| Body {
            name: name.into(),
            mass,
            group: name.into(),
        };
        let element = |name: &str, between: [Node; 2], k: f64, c: f64, group: &str| Element {
            name: name.into(),
            between,
            k,
            c,
            group: group.into(),
        };
        Network {
            name: name.map(str::to_owned),
            axis: Some(Axis::Zh),
            bodies: vec![body("palm", p.m1), body("forearm", p.m2)],
            links: vec![Link {
                name: "upper-arm".into(),
                group: "upper-arm".into(),
                values: LinkValues {
                    mass: p.m3,
                    inertia: p.j3g,
                    length: p.l,
                    com: p.lg,
                    rest_angle: p.theta_eq,
                    kx: p.k4,
                    cx: p.c4,
                    ky: p.k5,
                    cy: p.c5,
                    kt: p.kt3,
                    ct: p.ct3,
                },
            }],
            elements: vec![
                element(
                    "handle-palm",
                    [Node::Handle, Node::Body(0)],
                    p.k1,
                    p.c1,
                    "palm",
                ),
                element(
                    "palm-forearm",
                    [Node::Body(0), Node::Body(1)],
                    p.k2,
                    p.c2,
                    "palm",
                ),
                element(
                    "forearm-elbow",
                    [Node::Body(1), Node::Elbow(0)],
                    p.k3,
                    p.c3,
                    "forearm",
                ),
            ],
            rigids: Vec::new(),
        }
    }

    /// The seed arm's parameters, where this network is the seed arm: two
    /// bodies and one link joined handle – A – B – elbow by three elements,
    /// nothing else (names, groups and the order of `between` do not
    /// matter). Its modes and response take the seed's chain solver as
    /// their fast path, to the seed's digits; its flat keys m1 … theta_eq
    /// are aliases of its keys.
    pub fn as_seed(&self) -> Option<Params> {
        self.seed_params(&self.seed_layout()?)
    }

    /// The seed arm's parameters of a network laid out as `s`.
    fn seed_params(&self, s: &SeedLayout) -> Option<Params> {
        let l = &self.links[0].values;
        let e = &self.elements;
        let values = ParamValues {
            m1: self.bodies[s.palm].mass,
            m2: self.bodies[s.forearm].mass,
            m3: l.mass,
            j3g: l.inertia,
            l: l.length,
            lg: l.com,
            k1: e[s.handle_palm].k,
            k2: e[s.palm_forearm].k,
            k3: e[s.forearm_elbow].k,
            k4: l.kx,
            k5: l.ky,
            kt3: l.kt,
            c1: e[s.handle_palm].c,
            c2: e[s.palm_forearm].c,
            c3: e[s.forearm_elbow].c,
            c4: l.cx,
            c5: l.cy,
            ct3: l.ct,
            theta_eq: l.rest_angle,
        };
        Params::new(values).ok()
    }

    /// [`Network::as_seed`], with where the seed arm's coordinates
    /// `[x1, x2, x3, y3, θ3]` sit among this network's
    /// ([`linear::Linear::coordinates`]: the bodies in file order, then
    /// the link's x, y, θ).
    pub(crate) fn as_seed_at(&self) -> Option<(Params, [usize; 5])> {
        let s = self.seed_layout()?;
        Some((self.seed_params(&s)?, [s.palm, s.forearm, 2, 3, 4]))
    }

    fn seed_layout(&self) -> Option<SeedLayout> {
        if self.bodies.len() != 2
            || self.links.len() != 1
            || self.elements.len() != 3
            || !self.rigids.is_empty()
        {
            return None;
        }
        let joins = |i: usize, a: Node, b: Node| {
            let [x, y] = self.elements[i].between;
            (x, y) == (a, b) || (x, y) == (b, a)
        };
        for palm in 0..2 {
            let forearm = 1 - palm;
            let find = |a: Node, b: Node| (0..3).find(|&i| joins(i, a, b));
            let (Some(hp), Some(pf), Some(fe)) = (
                find(Node::Handle, Node::Body(palm)),
                find(Node::Body(palm), Node::Body(forearm)),
                find(Node::Body(forearm), Node::Elbow(0)),
            ) else {
                continue;
            };
            return Some(SeedLayout {
                palm,
                forearm,
                handle_palm: hp,
                palm_forearm: pf,
                forearm_elbow: fe,
            });
        }
        None
    }

    /// The first element (in file order) that closes a loop of free
    /// coordinates, and the nodes of that loop.
    fn first_loop(&self) -> Option<(usize, Vec<String>)> {
        // Union-find over the free nodes (bodies, elbows); an element
        // between two free nodes already connected closes a loop. Elements
        // in parallel (the same two nodes) share one matrix entry and close
        // none.
        let n = self.bodies.len() + self.links.len();
        let index = |node: Node| match node {
            Node::Body(i) => Some(i),
            Node::Elbow(i) => Some(self.bodies.len() + i),
            _ => None,
        };
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut edges: Vec<(usize, usize)> = Vec::new();
        for (i, e) in self.elements.iter().enumerate() {
            let (Some(a), Some(b)) = (index(e.between[0]), index(e.between[1])) else {
                continue;
            };
            let pair = (a.min(b), a.max(b));
            if edges.contains(&pair) {
                continue;
            }
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra == rb {
                let names = self.path(&edges, a, b);
                return Some((i, names));
            }
            parent[ra] = rb;
            edges.push(pair);
        }
        None
    }

    /// Node names on the path from `a` to `b` over `edges` (a forest).
    fn path(&self, edges: &[(usize, usize)], a: usize, b: usize) -> Vec<String> {
        let name = |i: usize| {
            if i < self.bodies.len() {
                self.bodies[i].name.clone()
            } else {
                self.links[i - self.bodies.len()].name.clone()
            }
        };
        // Depth-first search; the forest is small (≤ 9 nodes).
        let mut stack = vec![(a, vec![a])];
        let mut visited = vec![a];
        while let Some((v, path)) = stack.pop() {
            if v == b {
                return path.into_iter().map(name).collect();
            }
            for &(x, y) in edges {
                let w = if x == v {
                    y
                } else if y == v {
                    x
                } else {
                    continue;
                };
                if !visited.contains(&w) {
                    visited.push(w);
                    let mut p = path.clone();
                    p.push(w);
                    stack.push((w, p));
                }
            }
        }
        vec![name(a), name(b)]
    }
}

/// Which parts of a network play the seed arm's roles.
#[derive(Debug, Clone, Copy)]
struct SeedLayout {
    palm: usize,
    forearm: usize,
    handle_palm: usize,
    palm_forearm: usize,
    forearm_elbow: usize,
}

impl SeedLayout {
    fn key_of(&self, p: ParamKey) -> Option<Key> {
        let body = |i: usize| Key {
            part: Part::Body(i),
            field: Field::Mass,
        };
        let element = |i: usize, field: Field| Key {
            part: Part::Element(i),
            field,
        };
        let link = |field: Field| Key {
            part: Part::Link(0),
            field,
        };
        Some(match p {
            ParamKey::M1 => body(self.palm),
            ParamKey::M2 => body(self.forearm),
            ParamKey::M3 => link(Field::LinkMass),
            ParamKey::J3g => link(Field::Inertia),
            ParamKey::L => link(Field::Length),
            ParamKey::Lg => link(Field::Com),
            ParamKey::ThetaEq => link(Field::RestAngle),
            ParamKey::K1 => element(self.handle_palm, Field::K),
            ParamKey::K2 => element(self.palm_forearm, Field::K),
            ParamKey::K3 => element(self.forearm_elbow, Field::K),
            ParamKey::C1 => element(self.handle_palm, Field::C),
            ParamKey::C2 => element(self.palm_forearm, Field::C),
            ParamKey::C3 => element(self.forearm_elbow, Field::C),
            ParamKey::K4 => link(Field::Kx),
            ParamKey::C4 => link(Field::Cx),
            ParamKey::K5 => link(Field::Ky),
            ParamKey::C5 => link(Field::Cy),
            ParamKey::Kt3 => link(Field::Kt),
            ParamKey::Ct3 => link(Field::Ct),
        })
    }
}

/// The rules of [`Network::check`], one group each, with where a part
/// was written for the messages.
struct Rules<'a> {
    source_name: &'a str,
    lines: &'a Lines,
}

/// Every named part: kind, name, group and line.
fn named_parts<'p>(
    parts: &'p NetworkParts,
    lines: &'p Lines,
) -> impl Iterator<Item = (&'static str, &'p str, &'p str, Option<usize>)> {
    let at = |v: &Vec<usize>, i: usize| v.get(i).copied();
    let bodies = parts.bodies.iter().enumerate();
    let links = parts.links.iter().enumerate();
    let elements = parts.elements.iter().enumerate();
    let rigids = parts.rigids.iter().enumerate();
    bodies
        .map(move |(i, b)| {
            (
                "body",
                b.name.as_str(),
                b.group.as_str(),
                at(&lines.bodies, i),
            )
        })
        .chain(links.map(move |(i, l)| {
            (
                "link",
                l.name.as_str(),
                l.group.as_str(),
                at(&lines.links, i),
            )
        }))
        .chain(elements.map(move |(i, e)| {
            let line = at(&lines.elements, i);
            ("element", e.name.as_str(), e.group.as_str(), line)
        }))
        .chain(rigids.map(move |(i, r)| {
            (
                "rigid",
                r.name.as_str(),
                r.group.as_str(),
                at(&lines.rigids, i),
            )
        }))
}

impl Rules<'_> {
    /// The error: `subject` (= `value`) breaks `rule`, at `line`.
    fn broken(
        &self,
        line: Option<usize>,
        subject: String,
        value: String,
        rule: String,
    ) -> NetworkError {
        NetworkError::Rule {
            source_name: self.source_name.to_owned(),
            line: line.filter(|l| *l > 0),
            subject,
            value,
            rule,
        }
    }

    fn at(v: &[usize], i: usize) -> Option<usize> {
        v.get(i).copied()
    }

    /// At least one body or link; at most [`MAX_BODIES`] and [`MAX_LINKS`].
    fn counts(&self, parts: &NetworkParts) -> Result<(), NetworkError> {
        if parts.bodies.is_empty() && parts.links.is_empty() {
            return Err(self.broken(
                None,
                "[[body]]".into(),
                String::new(),
                "a model needs at least one body or link".into(),
            ));
        }
        if parts.bodies.len() > MAX_BODIES {
            return Err(self.broken(
                Self::at(&self.lines.bodies, MAX_BODIES),
                "[[body]]".into(),
                String::new(),
                format!(
                    "a model has at most {MAX_BODIES} bodies (the solvers' accuracy is tested up to there); this one has {}",
                    parts.bodies.len()
                ),
            ));
        }
        if parts.links.len() > MAX_LINKS {
            return Err(self.broken(
                Self::at(&self.lines.links, MAX_LINKS),
                "[[link]]".into(),
                String::new(),
                format!("a model has at most {MAX_LINKS} rotating link"),
            ));
        }
        Ok(())
    }

    /// Names unique across every part, not reserved, plain; groups plain.
    fn names(&self, parts: &NetworkParts) -> Result<(), NetworkError> {
        let mut seen: Vec<(&str, &str)> = Vec::new();
        for (kind, name, _, line) in named_parts(parts, self.lines) {
            let subject = format!("{kind} name");
            let quoted = format!("\"{name}\"");
            if let Some(why) = name_problem(name) {
                return Err(self.broken(line, subject, quoted, why));
            }
            if kind != "element" && kind != "rigid" && (name == HANDLE || name == GROUND) {
                let why = "`handle` and `ground` are reserved node names".into();
                return Err(self.broken(line, subject, quoted, why));
            }
            if let Some((other, _)) = seen.iter().find(|(_, n)| *n == name) {
                let article = if other.starts_with('e') { "an" } else { "a" };
                let why = format!("names must be unique; {article} {other} already has this name");
                return Err(self.broken(line, subject, quoted, why));
            }
            seen.push((kind, name));
        }
        for (_, _, group, line) in named_parts(parts, self.lines) {
            if let Some(why) = name_problem(group) {
                return Err(self.broken(line, "group".into(), format!("\"{group}\""), why));
            }
        }
        Ok(())
    }

    /// Every body's, rigid mass's and link's value inside its range; a
    /// link's centre of mass on the link.
    fn values(&self, parts: &NetworkParts) -> Result<(), NetworkError> {
        let value = |line: Option<usize>, key: String, field: Field, v: f64| match field.problem(v)
        {
            Some(why) => Err(self.broken(line, key, readable(v), why)),
            None => Ok(()),
        };
        for (i, b) in parts.bodies.iter().enumerate() {
            let line = Self::at(&self.lines.bodies, i);
            value(line, format!("{}.mass", b.name), Field::Mass, b.mass)?;
        }
        for (i, r) in parts.rigids.iter().enumerate() {
            let line = Self::at(&self.lines.rigids, i);
            value(line, format!("{}.mass", r.name), Field::RigidMass, r.mass)?;
        }
        for (i, l) in parts.links.iter().enumerate() {
            let line = Self::at(&self.lines.links, i);
            for field in Field::LINK {
                let key = format!("{}.{}", l.name, field.name());
                value(line, key, field, link_value(&l.values, field))?;
            }
            if l.values.com > l.values.length {
                return Err(self.broken(
                    line,
                    format!("{}.com", l.name),
                    readable(l.values.com),
                    format!(
                        "must be <= {}.length = {} (the centre of mass lies on the link)",
                        l.name,
                        readable(l.values.length)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Each element's values inside their ranges, and it joins two known,
    /// different nodes, not the handle to the ground.
    fn elements(&self, parts: &NetworkParts) -> Result<(), NetworkError> {
        for (i, e) in parts.elements.iter().enumerate() {
            let line = Self::at(&self.lines.elements, i);
            for (field, v) in [(Field::K, e.k), (Field::C, e.c)] {
                if let Some(why) = field.problem(v) {
                    let key = format!("{}.{}", e.name, field.name());
                    return Err(self.broken(line, key, readable(v), why));
                }
            }
            let [a, b] = e.between;
            let bad = |why: &str| {
                Err(self.broken(
                    line,
                    format!("element `{}`", e.name),
                    String::new(),
                    why.to_owned(),
                ))
            };
            let known = |n: Node| match n {
                Node::Body(j) => j < parts.bodies.len(),
                Node::Elbow(j) => j < parts.links.len(),
                _ => true,
            };
            if !known(a) || !known(b) {
                return bad("joins a node that does not exist");
            }
            if a == b {
                return bad("joins a node to itself");
            }
            if matches!(
                (a, b),
                (Node::Handle, Node::Ground) | (Node::Ground, Node::Handle)
            ) {
                return bad(
                    "joins the handle to the ground: it carries no motion of the arm (the handle's motion is prescribed)",
                );
            }
        }
        Ok(())
    }

    /// Every body touched by some element.
    fn touched(&self, parts: &NetworkParts) -> Result<(), NetworkError> {
        for (i, body) in parts.bodies.iter().enumerate() {
            if !parts
                .elements
                .iter()
                .any(|e| e.between.contains(&Node::Body(i)))
            {
                return Err(self.broken(
                    Self::at(&self.lines.bodies, i),
                    format!("body `{}`", body.name),
                    String::new(),
                    "no element touches it: join it to the handle, the ground or another body"
                        .into(),
                ));
            }
        }
        Ok(())
    }

    /// No loop of free bodies.
    fn no_loop(&self, network: &Network) -> Result<(), NetworkError> {
        if let Some((i, cycle)) = network.first_loop() {
            return Err(self.broken(
                Self::at(&self.lines.elements, i),
                format!("element `{}`", network.elements[i].name),
                String::new(),
                format!(
                    "closes a loop of free bodies ({}); the solvers' accuracy guarantees hold for tree-shaped networks, so loops are refused: join one of them to the handle or the ground instead",
                    cycle.join(" - ")
                ),
            ));
        }
        Ok(())
    }
}

/// Why a name is refused, if it is.
fn name_problem(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("must not be empty".into());
    }
    if name.len() > 64 {
        return Some("must be at most 64 characters".into());
    }
    if !name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Some(
            "may hold only letters, digits, `-` and `_` (a key is NAME.FIELD, so no `.`)".into(),
        );
    }
    None
}

fn readable(v: f64) -> String {
    crate::physics::params::readable_number(v)
}

/// A link's value by field.
pub fn link_value(v: &LinkValues, field: Field) -> f64 {
    match field {
        Field::LinkMass | Field::Mass | Field::RigidMass => v.mass,
        Field::Inertia => v.inertia,
        Field::Length => v.length,
        Field::Com => v.com,
        Field::RestAngle => v.rest_angle,
        Field::Kx | Field::K => v.kx,
        Field::Cx | Field::C => v.cx,
        Field::Ky => v.ky,
        Field::Cy => v.cy,
        Field::Kt => v.kt,
        Field::Ct => v.ct,
    }
}

pub(crate) fn link_value_mut(v: &mut LinkValues, field: Field) -> &mut f64 {
    match field {
        Field::LinkMass | Field::Mass | Field::RigidMass => &mut v.mass,
        Field::Inertia => &mut v.inertia,
        Field::Length => &mut v.length,
        Field::Com => &mut v.com,
        Field::RestAngle => &mut v.rest_angle,
        Field::Kx | Field::K => &mut v.kx,
        Field::Cx | Field::C => &mut v.cx,
        Field::Ky => &mut v.ky,
        Field::Cy => &mut v.cy,
        Field::Kt => &mut v.kt,
        Field::Ct => &mut v.ct,
    }
}
