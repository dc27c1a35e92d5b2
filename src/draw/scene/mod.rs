//! The scene step: a pose of the hand-arm (and what to show around it) in,
//! a plain list of drawing primitives in world coordinates out.
//!
//! Pure and GPU-free: no clock, no device, no window. Time or phase enters
//! only through the pose the caller passes, so the same inputs always give
//! the same primitives, which the renderer (`render`) turns into pixels for
//! a window or a file alike.
//!
//! World units are metres, y up, with the elbow's reference position at the
//! origin. The drawing is the kinematic picture of the pose: the physical
//! displacement from q_eq is multiplied by one display scale (so a mode shape
//! stays exact), then every body, spring and damper is placed where that
//! configuration puts it; springs stretch and compress between their real end
//! points, and the shoulder's rotational spring winds with θ3 − θ̃.

use glam::{DVec2, Vec2};

/// A colour in sRGB, straight (not premultiplied) alpha, components 0..1.
pub type Rgba = [f32; 4];

/// Largest side of a picture, px: of a render target, and so of a printed
/// figure at its dpi.
pub const MAX_SIDE: u32 = 8192;

const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0]
}

/// The drawing's colours. Every primitive uses one of these (ghosts and
/// overlays with reduced alpha), which is what lets the GIF exporter use a
/// fixed palette.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Palette {
    /// Background.
    pub background: Rgba,
    /// Outlines, ground, rods, joints' rims.
    pub ink: Rgba,
    /// Springs.
    pub spring: Rgba,
    /// Dampers.
    pub damper: Rgba,
    /// Palm and forearm blocks (a network's bodies of the top row's
    /// groups).
    pub mass: Rgba,
    /// A network's bodies of the other groups (the fingers beside the
    /// palm): the spring colour at half opacity, so not a colour of its
    /// own but one of the blends the GIF palette holds already.
    pub branch: Rgba,
    /// The upper-arm link.
    pub arm: Rgba,
    /// The tool handle.
    pub handle: Rgba,
    /// Joint and centre-of-mass discs.
    pub joint: Rgba,
    /// The undeformed configuration.
    pub ghost: Rgba,
    /// One extreme of the motion.
    pub extreme_a: Rgba,
    /// The other extreme.
    pub extreme_b: Rgba,
    /// Labels and caption.
    pub text: Rgba,
}

/// The palette every picture uses.
pub const PALETTE: Palette = Palette {
    background: rgb(255, 255, 255),
    ink: rgb(34, 34, 34),
    spring: rgb(31, 119, 180),
    damper: rgb(90, 90, 90),
    mass: rgb(242, 193, 78),
    branch: {
        let c = rgb(31, 119, 180);
        [c[0], c[1], c[2], 0.5]
    },
    arm: rgb(214, 96, 40),
    handle: rgb(70, 70, 78),
    joint: rgb(255, 255, 255),
    ghost: rgb(180, 180, 188),
    extreme_a: rgb(200, 40, 60),
    extreme_b: rgb(40, 140, 80),
    text: rgb(20, 20, 20),
};

impl Palette {
    /// Every colour of the palette, background first.
    pub fn colours(&self) -> [Rgba; 12] {
        [
            self.background,
            self.ink,
            self.spring,
            self.damper,
            self.mass,
            self.arm,
            self.handle,
            self.joint,
            self.ghost,
            self.extreme_a,
            self.extreme_b,
            self.text,
        ]
    }

    /// The fills drawn with an `ink` outline around them.
    pub fn outlined(&self) -> [Rgba; 3] {
        [self.mass, self.arm, self.handle]
    }
}

/// An axis-aligned rectangle in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Rect {
    /// Width and height.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }
}

/// One thing to draw. Lengths are world units (m) unless named otherwise.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// A thick line segment with round caps.
    Segment {
        /// One end.
        a: Vec2,
        /// The other end.
        b: Vec2,
        /// Full width.
        width: f32,
        /// Colour.
        color: Rgba,
    },
    /// A filled disc with an optional outline.
    Disc {
        /// Centre.
        center: Vec2,
        /// Radius.
        radius: f32,
        /// Fill colour.
        fill: Rgba,
        /// Outline colour.
        stroke: Rgba,
        /// Outline width (0 for none), drawn inside the radius.
        stroke_width: f32,
    },
    /// A rotated box with rounded corners and an optional outline.
    RoundedBox {
        /// Centre.
        center: Vec2,
        /// Half width and half height before rotation.
        half: Vec2,
        /// Rotation, rad, counter-clockwise.
        angle: f32,
        /// Corner radius.
        corner: f32,
        /// Fill colour.
        fill: Rgba,
        /// Outline colour.
        stroke: Rgba,
        /// Outline width (0 for none), drawn inside the box.
        stroke_width: f32,
    },
    /// A line of text.
    Text {
        /// Anchor point.
        pos: Vec2,
        /// The text.
        text: String,
        /// Height of the font's em, world units.
        size: f32,
        /// Colour.
        color: Rgba,
        /// Which point of the text's box sits at `pos`: (0, 0) its top-left,
        /// (0.5, 0.5) its centre, (1, 1) its bottom-right.
        anchor: [f32; 2],
    },
}

/// What the renderer draws: the visible world rectangle, the background, and
/// the primitives in painter's order (text is drawn on top of all shapes).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The part of the world that maps onto the whole target.
    pub view: Rect,
    /// Background colour, or `None` for a transparent background.
    pub background: Option<Rgba>,
    /// The primitives.
    pub primitives: Vec<Primitive>,
}

/// Where the bodies sit in the reference configuration, and how the
/// elements are drawn. The model has no forearm length; this is drawing
/// only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkLayout {
    /// Handle centre on the x axis, m.
    pub handle_x: f64,
    /// Palm block centre, m.
    pub palm_x: f64,
    /// Forearm block centre, m.
    pub forearm_x: f64,
    /// Palm block half size, m.
    pub palm_half: [f64; 2],
    /// Forearm block half size, m.
    pub forearm_half: [f64; 2],
    /// Handle grip half size, m.
    pub handle_half: [f64; 2],
    /// Distance of a spring (above) and its damper (below) from their
    /// common axis, m.
    pub element_offset: f64,
    /// Distance from the shoulder to the body's wall (k4) and ceiling (k5), m.
    pub anchor_gap: f64,
    /// Zig-zag points of k1, k2, k3, k4, k5.
    pub coils: [u32; 5],
    /// Turns of the shoulder's spiral spring at rest.
    pub spiral_turns: f64,
}

impl Default for LinkLayout {
    fn default() -> LinkLayout {
        LinkLayout {
            handle_x: -0.43,
            palm_x: -0.30,
            forearm_x: -0.15,
            palm_half: [0.028, 0.040],
            forearm_half: [0.045, 0.036],
            handle_half: [0.016, 0.060],
            element_offset: 0.018,
            anchor_gap: 0.12,
            coils: [8, 8, 8, 8, 8],
            spiral_turns: 2.5,
        }
    }
}

/// A faint extra configuration drawn behind the main one (an extreme of
/// the motion, a trail sample).
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay<P> {
    /// The configuration.
    pub pose: P,
    /// Colour every part of it is drawn in.
    pub color: Rgba,
    /// Opacity, 0..1.
    pub alpha: f32,
}

/// What to show besides the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewOptions {
    /// Draw the undeformed configuration as a faint ghost.
    pub ghost: bool,
    /// Label the bodies and elements.
    pub labels: bool,
    /// Zoom factor about the view's centre (1 = fit the arm).
    pub zoom: f64,
    /// Pan of the view centre, in fractions of the fitted view's size.
    pub pan: [f64; 2],
    /// Leave the background transparent.
    pub transparent: bool,
    /// The printed width of the picture, pt: labels, caption and line
    /// widths are then sized in points for that width (7 pt labels, 8 pt
    /// caption, 0.8 pt lines). `None` keeps the screen sizes, fixed in
    /// metres of the drawing.
    pub print_width_pt: Option<f64>,
}

impl Default for ViewOptions {
    fn default() -> ViewOptions {
        ViewOptions {
            ghost: true,
            labels: true,
            zoom: 1.0,
            pan: [0.0, 0.0],
            transparent: false,
            print_width_pt: None,
        }
    }
}

/// The world positions of a link in one drawn configuration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Geometry {
    pub(crate) elbow: DVec2,
    pub(crate) shoulder: DVec2,
    pub(crate) com: DVec2,
    pub(crate) theta: f64,
}

fn v(p: DVec2) -> Vec2 {
    p.as_vec2()
}

fn with_alpha(c: Rgba, a: f32) -> Rgba {
    [c[0], c[1], c[2], c[3] * a]
}

/// Line widths and text sizes of one picture, m of the drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pens {
    pub(crate) line: f32,
    pub(crate) thin: f32,
    pub(crate) label: f32,
    pub(crate) caption: f32,
}

impl Pens {
    /// The screen sizes: fixed in metres, so they scale with the window.
    pub(crate) const SCREEN: Pens = Pens {
        line: 0.0022,
        thin: 0.0014,
        label: 0.017,
        caption: 0.019,
    };

    /// Sizes in points, for `m_per_pt` metres of drawing per printed point.
    fn print(m_per_pt: f32) -> Pens {
        Pens {
            line: 0.8 * m_per_pt,
            thin: 0.5 * m_per_pt,
            label: 7.0 * m_per_pt,
            caption: 8.0 * m_per_pt,
        }
    }
}

/// How one configuration is coloured (the full palette, or everything in
/// one faint colour) and the pens it is drawn with.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Style {
    pub(crate) tint: Option<Rgba>,
    pub(crate) alpha: f32,
    pub(crate) pens: Pens,
}

impl Style {
    pub(crate) fn c(&self, c: Rgba) -> Rgba {
        with_alpha(self.tint.unwrap_or(c), self.alpha)
    }
    pub(crate) fn fill(&self, c: Rgba) -> Rgba {
        match self.tint {
            // Ghost bodies: a light wash of the tint, outlines carry the shape.
            Some(t) => with_alpha(t, self.alpha * 0.25),
            None => with_alpha(c, self.alpha),
        }
    }
    pub(crate) fn line(&self) -> f32 {
        self.pens.line
    }
    pub(crate) fn thin(&self) -> f32 {
        self.pens.thin
    }
}

/// Sizes of the drawing's elements, m.
const SPRING_HALF_WIDTH: f64 = 0.008;
const DAMPER_HALF_WIDTH: f64 = 0.007;

/// The view and the pens of a drawing covering `min`..`max` at rest, with
/// `caption_lines` of caption, for `view` at `aspect`.
pub(crate) fn view_and_pens_for(
    min: DVec2,
    max: DVec2,
    caption_lines: usize,
    view: &ViewOptions,
    aspect: f64,
) -> (Rect, Pens) {
    let mut pens = Pens::SCREEN;
    let fit = |caption_size: f32| fit_rect(min, max, caption_lines, view, aspect, caption_size);
    let mut rect = fit(pens.caption);
    if let Some(w_pt) = view.print_width_pt.filter(|w| w.is_finite() && *w > 0.0) {
        for _ in 0..4 {
            pens = Pens::print(rect.size().x / w_pt as f32);
            rect = fit(pens.caption);
        }
    }
    (rect, pens)
}

/// The caption's lines in text of `size`, top-left in `view`.
pub(crate) fn push_caption(prims: &mut Vec<Primitive>, view: Rect, caption: &[String], size: f32) {
    let mut y = view.max.y - 0.6 * size;
    for line in caption {
        prims.push(Primitive::Text {
            pos: Vec2::new(view.min.x + 0.6 * size, y),
            text: line.clone(),
            size,
            color: PALETTE.text,
            anchor: [0.0, 0.0],
        });
        y -= 1.35 * size;
    }
}

/// The world rectangle showing `min`..`max` (and a band for
/// `caption_lines` of caption in text of `caption_size` m) at `aspect`,
/// then zoomed and panned as `view` asks.
fn fit_rect(
    mut min: DVec2,
    mut max: DVec2,
    caption_lines: usize,
    view: &ViewOptions,
    aspect: f64,
    caption_size: f32,
) -> Rect {
    // Room for the caption above everything.
    if caption_lines > 0 || view.print_width_pt.is_none() {
        max.y += (caption_lines as f64 * 1.35 + 0.6) * caption_size as f64;
    }
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let mut size = max - min;
    if size.x / size.y < aspect {
        let grow = size.y * aspect - size.x;
        min.x -= grow / 2.0;
        max.x += grow / 2.0;
    } else {
        let grow = size.x / aspect - size.y;
        // Extra height goes below, so the caption stays at the top.
        min.y -= grow;
    }
    size = max - min;
    let zoom = if view.zoom.is_finite() && view.zoom > 0.0 {
        view.zoom
    } else {
        1.0
    };
    let centre = (min + max) / 2.0 + DVec2::new(view.pan[0] * size.x, view.pan[1] * size.y);
    let half = size / (2.0 * zoom);
    Rect {
        min: v(centre - half),
        max: v(centre + half),
    }
}

/// Hatched ground: a line from `a` to `b` with ticks on the side `side`
/// points to.
pub(crate) fn hatch(prims: &mut Vec<Primitive>, a: DVec2, b: DVec2, side: DVec2, pens: Pens) {
    let color = PALETTE.ink;
    prims.push(Primitive::Segment {
        a: v(a),
        b: v(b),
        width: pens.line * 1.3,
        color,
    });
    let len = (b - a).length();
    let n = (len / 0.012).floor().max(2.0) as usize;
    let along = (b - a) / len;
    let tick = (side.normalize() + along * 0.8).normalize() * 0.011;
    for i in 0..=n {
        let p = a + (b - a) * (i as f64 / n as f64);
        prims.push(Primitive::Segment {
            a: v(p),
            b: v(p + tick),
            width: pens.thin,
            color,
        });
    }
}

/// The body: the wall k4 pushes against and the ceiling k5 hangs from, with
/// the anchor of the shoulder's spiral.
pub(crate) fn draw_link_ground(
    prims: &mut Vec<Primitive>,
    rest: &Geometry,
    layout: &LinkLayout,
    pens: Pens,
) {
    let s0 = rest.shoulder;
    let g = layout.anchor_gap;
    let wall = s0.x + g;
    let ceiling = s0.y + g;
    hatch(
        prims,
        DVec2::new(wall, s0.y - 0.05),
        DVec2::new(wall, s0.y + 0.05),
        DVec2::X,
        pens,
    );
    hatch(
        prims,
        DVec2::new(s0.x - 0.05, ceiling),
        DVec2::new(s0.x + 0.05, ceiling),
        DVec2::Y,
        pens,
    );
    // The spiral's outer end and the rotary damper's cylinder are fixed to
    // the body: a short hatched stub left of the shoulder.
    let anchor = spiral_anchor(s0);
    hatch(
        prims,
        anchor + DVec2::new(0.0, -0.014),
        anchor + DVec2::new(0.0, 0.014),
        -DVec2::X,
        pens,
    );
}

/// Where the shoulder's spiral spring and rotary damper meet the body.
fn spiral_anchor(s0: DVec2) -> DVec2 {
    s0 + DVec2::new(-0.085, 0.0)
}

/// Length of the bars that carry k4 and k5 clear of the shoulder's spiral, m.
const SHOULDER_YOKE: f64 = 0.036;

/// A zig-zag spring from `a` to `b` with `points` zig-zag points.
fn spring(prims: &mut Vec<Primitive>, a: DVec2, b: DVec2, points: u32, width: f32, color: Rgba) {
    let len = (b - a).length().max(1e-9);
    let dir = (b - a) / len;
    let nrm = dir.perp();
    let lead = 0.14 * len;
    let (p0, p1) = (a + dir * lead, b - dir * lead);
    let mut pts = vec![a, p0];
    let n = points.max(1);
    for i in 0..n {
        let t = (i as f64 + 0.5) / n as f64;
        let side = if i % 2 == 0 { 1.0 } else { -1.0 };
        pts.push(p0 + (p1 - p0) * t + nrm * (SPRING_HALF_WIDTH * side));
    }
    pts.extend([p1, b]);
    polyline(prims, &pts, width, color);
}

pub(crate) fn polyline(prims: &mut Vec<Primitive>, pts: &[DVec2], width: f32, color: Rgba) {
    for w in pts.windows(2) {
        prims.push(Primitive::Segment {
            a: v(w[0]),
            b: v(w[1]),
            width,
            color,
        });
    }
}

/// A dashpot from `a` (cylinder end) to `b` (piston end). `rest_len` fixes
/// the cylinder's and the rod's lengths, so the piston visibly slides in
/// the cylinder as the ends move.
fn dashpot(prims: &mut Vec<Primitive>, a: DVec2, b: DVec2, rest_len: f64, width: f32, color: Rgba) {
    let len = (b - a).length().max(1e-9);
    let dir = (b - a) / len;
    let nrm = dir.perp();
    let h = DAMPER_HALF_WIDTH;
    let base = a + dir * (0.18 * rest_len);
    let open = a + dir * (0.68 * rest_len);
    let plate = b - dir * (0.56 * rest_len);
    polyline(prims, &[a, base], width, color);
    polyline(
        prims,
        &[
            open + nrm * h,
            base + nrm * h,
            base - nrm * h,
            open - nrm * h,
        ],
        width,
        color,
    );
    polyline(prims, &[plate, b], width, color);
    polyline(
        prims,
        &[plate + nrm * (h * 0.72), plate - nrm * (h * 0.72)],
        width * 1.4,
        color,
    );
}

/// A spring above and a damper below the axis from `a` to `b`, with the
/// yokes at both ends that hold them in parallel.
fn spring_damper(
    prims: &mut Vec<Primitive>,
    a: DVec2,
    b: DVec2,
    rest_len: f64,
    offset: f64,
    coils: u32,
    style: Style,
) {
    let len = (b - a).length().max(1e-9);
    let nrm = ((b - a) / len).perp();
    let o = nrm * offset;
    let w = style.line();
    spring(prims, a + o, b + o, coils, w, style.c(PALETTE.spring));
    dashpot(prims, a - o, b - o, rest_len, w, style.c(PALETTE.damper));
    for end in [a, b] {
        polyline(prims, &[end + o, end - o], w, style.c(PALETTE.ink));
    }
}

pub(crate) fn block(
    prims: &mut Vec<Primitive>,
    center: DVec2,
    half: [f64; 2],
    fill: Rgba,
    style: Style,
) {
    prims.push(Primitive::RoundedBox {
        center: v(center),
        half: Vec2::new(half[0] as f32, half[1] as f32),
        angle: 0.0,
        corner: 0.006,
        fill: style.fill(fill),
        stroke: style.c(PALETTE.ink),
        stroke_width: style.line(),
    });
}

fn joint(prims: &mut Vec<Primitive>, at: DVec2, radius: f64, style: Style) {
    prims.push(Primitive::Disc {
        center: v(at),
        radius: radius as f32,
        fill: style.fill(PALETTE.joint),
        stroke: style.c(PALETTE.ink),
        stroke_width: style.line(),
    });
}

/// The upper arm: its shoulder's springs and dampers, the spiral and the
/// rotary damper, and the link itself; `rest` the link at rest (its angle
/// `theta_eq`), `g` as drawn.
pub(crate) fn draw_link(
    prims: &mut Vec<Primitive>,
    layout: &LinkLayout,
    theta_eq: f64,
    rest: &Geometry,
    g: &Geometry,
    style: Style,
) {
    draw_shoulder_springs(prims, layout, rest, g, style);
    let twist = g.theta - theta_eq;
    let anchor = spiral_anchor(rest.shoulder);
    draw_spiral(prims, layout, g, twist, anchor, style);
    draw_rotary_damper(prims, theta_eq, g.shoulder, twist, anchor, style);
    draw_upper_arm(prims, g, style);
}

/// A network's element from `a` to `b`: a spring and a damper in parallel
/// (as the seed's), or whichever of the two it has, on the axis.
pub(crate) fn element(
    prims: &mut Vec<Primitive>,
    a: DVec2,
    b: DVec2,
    rest_len: f64,
    (has_spring, has_damper): (bool, bool),
    style: Style,
) {
    let layout = LinkLayout::default();
    let w = style.line();
    match (has_spring, has_damper) {
        (true, true) => spring_damper(
            prims,
            a,
            b,
            rest_len,
            layout.element_offset,
            layout.coils[0],
            style,
        ),
        (true, false) => spring(prims, a, b, layout.coils[0], w, style.c(PALETTE.spring)),
        _ => dashpot(prims, a, b, rest_len, w, style.c(PALETTE.damper)),
    }
}

/// Shoulder to body: k4 along x to the wall, k5 along y to the ceiling.
/// Their body ends slide along wall and ceiling (the springs act along one
/// axis each), so they stay straight.
fn draw_shoulder_springs(
    prims: &mut Vec<Primitive>,
    layout: &LinkLayout,
    rest: &Geometry,
    g: &Geometry,
    style: Style,
) {
    let (s, s0) = (g.shoulder, rest.shoulder);
    let (gap, off) = (layout.anchor_gap, layout.element_offset);
    let wall = DVec2::new(s0.x + gap, s.y);
    let ceiling = DVec2::new(s.x, s0.y + gap);
    let k4_from = s + DVec2::new(SHOULDER_YOKE, 0.0);
    let k5_from = s + DVec2::new(0.0, SHOULDER_YOKE);
    let len = gap - SHOULDER_YOKE;
    spring_damper(prims, k4_from, wall, len, off, layout.coils[3], style);
    // k5: spring on the right of the shoulder, damper on the left.
    spring_damper(prims, ceiling, k5_from, len, off, layout.coils[4], style);
    let ink = style.c(PALETTE.ink);
    polyline(prims, &[s, k4_from], style.line(), ink);
    polyline(prims, &[s, k5_from], style.line(), ink);
}

/// kt3: a spiral whose inner end turns with the arm and whose outer end is
/// fixed to the body at `anchor`, so it winds up by `twist` = θ3 − θ̃.
fn draw_spiral(
    prims: &mut Vec<Primitive>,
    layout: &LinkLayout,
    g: &Geometry,
    twist: f64,
    anchor: DVec2,
    style: Style,
) {
    let s = g.shoulder;
    let turns = layout.spiral_turns * std::f64::consts::TAU;
    let (r_in, r_out) = (0.006, 0.026);
    let n = 90;
    let spiral: Vec<DVec2> = (0..=n)
        .map(|i| {
            let u = i as f64 / n as f64;
            let angle = g.theta + u * (turns - twist);
            s + DVec2::new(angle.cos(), angle.sin()) * (r_in + (r_out - r_in) * u)
        })
        .collect();
    let w = style.thin() * 1.2;
    polyline(prims, &spiral, w, style.c(PALETTE.spring));
    let outer = *spiral.last().unwrap_or(&s);
    polyline(prims, &[outer, anchor], w, style.c(PALETTE.ink));
}

/// ct3: a rotary dashpot on an arc about the shoulder `s`: the cylinder is
/// fixed to the body, the piston rides on a lever that turns with the arm.
fn draw_rotary_damper(
    prims: &mut Vec<Primitive>,
    theta_eq: f64,
    s: DVec2,
    twist: f64,
    anchor: DVec2,
    style: Style,
) {
    let r = 0.048;
    let at = |a: f64, radius: f64| s + DVec2::new(a.cos(), a.sin()) * radius;
    let arc = |from: f64, to: f64, radius: f64| -> Vec<DVec2> {
        (0..=16)
            .map(|i| at(from + (to - from) * i as f64 / 16.0, radius))
            .collect()
    };
    // Left of the shoulder for the vertical arm: clear of k4 (right), k5
    // (up) and the arm itself (down).
    let base = theta_eq + 0.55;
    let (line, damper_c) = (style.line(), style.c(PALETTE.damper));
    let h = DAMPER_HALF_WIDTH;
    polyline(prims, &arc(base, base + 0.55, r + h), line, damper_c);
    polyline(prims, &arc(base, base + 0.55, r - h), line, damper_c);
    let cap = |a: f64, half: f64| [at(a, r - half), at(a, r + half)];
    polyline(prims, &cap(base, h), line, damper_c);
    polyline(prims, &arc(base - 0.25, base, r), line, damper_c);
    let fixed_end = at(base - 0.25, r);
    let thin = style.thin() * 1.2;
    let ink = style.c(PALETTE.ink);
    let to_anchor = [fixed_end, anchor + DVec2::new(0.0, 0.01)];
    polyline(prims, &to_anchor, thin, ink);
    let plate = base + 0.3 + twist;
    polyline(prims, &cap(plate, h * 0.7), line * 1.4, damper_c);
    let lever = base + 0.85 + twist;
    polyline(prims, &arc(plate, lever, r), line, damper_c);
    polyline(prims, &[at(lever, r), s], thin, ink);
}

/// m3: the upper arm from elbow to shoulder, its centre of mass marked.
fn draw_upper_arm(prims: &mut Vec<Primitive>, g: &Geometry, style: Style) {
    prims.push(Primitive::Segment {
        a: v(g.elbow),
        b: v(g.shoulder),
        width: 0.020,
        color: style.fill(PALETTE.arm),
    });
    let (thin, ink) = (style.thin(), style.c(PALETTE.ink));
    let dir = (g.shoulder - g.elbow).normalize_or_zero();
    let nrm = dir.perp() * 0.010;
    polyline(prims, &[g.elbow + nrm, g.shoulder + nrm], thin, ink);
    polyline(prims, &[g.elbow - nrm, g.shoulder - nrm], thin, ink);
    joint(prims, g.com, 0.0075, style);
    let d = dir * 0.0075;
    let e = dir.perp() * 0.0075;
    polyline(prims, &[g.com - d, g.com + d], thin, ink);
    polyline(prims, &[g.com - e, g.com + e], thin, ink);
    joint(prims, g.elbow, 0.0065, style);
    joint(prims, g.shoulder, 0.0065, style);
}

pub(crate) fn label(
    prims: &mut Vec<Primitive>,
    at: DVec2,
    text: &str,
    anchor: [f32; 2],
    size: f32,
) {
    prims.push(Primitive::Text {
        pos: v(at),
        text: text.to_owned(),
        size,
        color: PALETTE.text,
        anchor,
    });
}

/// The labels of the upper arm `g`: `names` of the link, its shoulder's
/// x spring and damper, its y pair, its rotational pair.
pub(crate) fn draw_link_labels(
    prims: &mut Vec<Primitive>,
    layout: &LinkLayout,
    g: &Geometry,
    names: [&str; 7],
    size: f32,
) {
    let [link, kx, cx, ky, cy, kt, ct] = names;
    let off = layout.element_offset;
    let above = [0.5, 1.0];
    let below = [0.5, 0.0];
    let pad = 0.006;
    let spring_top = off + SPRING_HALF_WIDTH + pad;
    let damper_bottom = off + DAMPER_HALF_WIDTH + pad;
    let mut put = |at: DVec2, text: &str, anchor: [f32; 2]| label(prims, at, text, anchor, size);
    let s = g.shoulder;
    let gap = layout.anchor_gap;
    let k4x = s.x + SHOULDER_YOKE + (gap - SHOULDER_YOKE) / 2.0;
    put(DVec2::new(k4x, s.y + spring_top), kx, above);
    put(DVec2::new(k4x, s.y - damper_bottom), cx, below);
    let k5y = s.y + SHOULDER_YOKE + (gap - SHOULDER_YOKE) / 2.0;
    put(DVec2::new(s.x + spring_top, k5y), ky, [0.0, 0.5]);
    put(DVec2::new(s.x - damper_bottom, k5y), cy, [1.0, 0.5]);
    let dir = (g.shoulder - g.elbow).normalize_or_zero();
    put(g.com + dir.perp() * -0.016, link, [0.0, 0.5]);
    put(s + DVec2::new(-0.03, -0.03), kt, [1.0, 0.0]);
    put(s + DVec2::new(-0.045, 0.05), ct, [1.0, 1.0]);
}

pub mod animate;
pub mod drawing;
pub mod layout;
pub mod shown;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::scene::layout::{Frame, Layout, Pose, build};
    use crate::physics::network::Network;
    use crate::physics::params::Params;

    /// The report arm as a network: the seed arm's drawing.
    fn seed() -> (Params, Network) {
        let p = Params::preset("report").expect("report");
        (p, Network::seed(&p, Some("report")))
    }

    fn rest_pose() -> Pose {
        let (p, _) = seed();
        Pose {
            q: vec![0.0, 0.0, 0.0, 0.0, p.theta_eq],
            x0: 0.0,
        }
    }

    fn scene_of(pose: &Pose, scale: f64, view: &ViewOptions, aspect: f64) -> Scene {
        let (_, n) = seed();
        let caption = vec!["Mode 1".to_owned()];
        build(&Frame {
            network: &n,
            layout: &Layout::of(&n),
            pose,
            scale,
            overlays: &[],
            caption: &caption,
            view,
            aspect,
        })
    }

    fn frame_scene(pose: Pose, scale: f64, labels: bool) -> Scene {
        let view = ViewOptions {
            labels,
            ..ViewOptions::default()
        };
        scene_of(&pose, scale, &view, 4.0 / 3.0)
    }

    fn texts(s: &Scene) -> Vec<String> {
        s.primitives
            .iter()
            .filter_map(|p| match p {
                Primitive::Text { text, .. } => Some(text.clone()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn every_element_is_labelled() {
        let s = frame_scene(rest_pose(), 1.0, true);
        let t = texts(&s);
        for name in [
            "palm",
            "forearm",
            "upper-arm",
            "handle-palm",
            "palm-forearm",
            "forearm-elbow",
            "kx",
            "ky",
            "kt",
            "cx",
            "cy",
            "ct",
            "Mode 1",
        ] {
            assert!(t.iter().any(|x| x == name), "missing label {name}: {t:?}");
        }
        assert_eq!(
            texts(&frame_scene(rest_pose(), 1.0, false)),
            vec!["Mode 1".to_owned()]
        );
    }

    #[test]
    fn print_width_sets_text_and_lines_in_points() {
        let scene = |print_width_pt| {
            let view = ViewOptions {
                print_width_pt,
                ..ViewOptions::default()
            };
            scene_of(&rest_pose(), 1.0, &view, 1.5)
        };
        let size_of = |s: &Scene, what: &str| {
            s.primitives.iter().find_map(|prim| match prim {
                Primitive::Text { text, size, .. } if text == what => Some(*size),
                _ => None,
            })
        };
        // The screen look: sizes fixed in metres.
        let screen = scene(None);
        assert_eq!(size_of(&screen, "palm"), Some(Pens::SCREEN.label));
        assert_eq!(size_of(&screen, "Mode 1"), Some(Pens::SCREEN.caption));
        // 85 mm = 240.9 pt wide: 7 pt labels, 8 pt caption, 0.8 pt lines.
        let print = scene(Some(240.9));
        let m_per_pt = print.view.size().x / 240.9;
        let label = size_of(&print, "palm").expect("labelled") / m_per_pt;
        let caption = size_of(&print, "Mode 1").expect("captioned") / m_per_pt;
        assert!(
            (label - 7.0).abs() < 1e-3 && (caption - 8.0).abs() < 1e-3,
            "{label} {caption}"
        );
        let widest = print
            .primitives
            .iter()
            .filter_map(|prim| match prim {
                Primitive::Segment { width, color, .. } if *color == PALETTE.spring => Some(*width),
                _ => None,
            })
            .fold(0.0, f32::max);
        assert!(
            (widest / m_per_pt - 0.8).abs() < 1e-3,
            "{}",
            widest / m_per_pt
        );
        let size = print.view.size();
        assert!((size.x / size.y - 1.5).abs() < 1e-4);
    }

    #[test]
    fn view_has_the_target_aspect_and_contains_the_drawing() {
        let s = frame_scene(rest_pose(), 1.0, true);
        let size = s.view.size();
        assert!((size.x / size.y - 4.0 / 3.0).abs() < 1e-5);
        for prim in &s.primitives {
            if let Primitive::Segment { a, b, .. } = prim {
                for pt in [a, b] {
                    assert!(pt.x >= s.view.min.x && pt.x <= s.view.max.x, "{pt}");
                    assert!(pt.y >= s.view.min.y && pt.y <= s.view.max.y, "{pt}");
                }
            }
        }
    }

    /// The springs drawn (spring-colour segments chained end to start),
    /// each as its first and last point.
    fn spring_ends(s: &Scene) -> Vec<(Vec2, Vec2)> {
        let mut out: Vec<(Vec2, Vec2)> = Vec::new();
        let mut last_b: Option<Vec2> = None;
        for prim in &s.primitives {
            if let Primitive::Segment { a, b, color, .. } = prim
                && *color == PALETTE.spring
            {
                match (last_b, out.last_mut()) {
                    (Some(prev), Some(chain)) if prev == *a => chain.1 = *b,
                    _ => out.push((*a, *b)),
                }
                last_b = Some(*b);
            } else {
                last_b = None;
            }
        }
        out
    }

    #[test]
    fn springs_follow_their_end_points() {
        // Moving the palm by 1 cm (drawn) moves exactly two springs: k1's
        // palm end and k2's palm end, each by (1 cm, 0); their other ends
        // and every other spring's stay where they were.
        let rest = frame_scene(rest_pose(), 1.0, false);
        let mut pose = rest_pose();
        pose.q[0] = 0.01;
        let moved = frame_scene(pose, 1.0, false);
        let (a, b) = (spring_ends(&rest), spring_ends(&moved));
        assert_eq!(a.len(), b.len());
        assert!(a.len() >= 5, "k1 … k5 drawn: {}", a.len());
        let shift = Vec2::new(0.01, 0.0);
        let same = |x: Vec2, y: Vec2| (x - y).length() < 1e-7;
        let moved_by = |x: Vec2, y: Vec2| (y - x - shift).length() < 1e-6;
        let mut k1 = 0;
        let mut k2 = 0;
        for (i, ((r0, r1), (m0, m1))) in a.iter().zip(&b).enumerate() {
            if same(*r0, *m0) && moved_by(*r1, *m1) {
                k1 += 1;
            } else if moved_by(*r0, *m0) && same(*r1, *m1) {
                k2 += 1;
            } else {
                assert!(
                    same(*r0, *m0) && same(*r1, *m1),
                    "spring {i}: {r0}–{r1} became {m0}–{m1}"
                );
            }
        }
        assert_eq!((k1, k2), (1, 1), "one spring into the palm, one out of it");
    }

    #[test]
    fn one_scale_factor_multiplies_the_whole_pose() {
        // Drawing q with scale 2 is drawing 2q with scale 1.
        let (p, _) = seed();
        let mut pose = rest_pose();
        pose.q = vec![1e-3, 2e-3, -1e-3, 5e-4, p.theta_eq + 0.01];
        pose.x0 = 4e-4;
        let a = frame_scene(pose.clone(), 2.0, true);
        let mut doubled = pose;
        for i in 0..4 {
            doubled.q[i] *= 2.0;
        }
        doubled.q[4] = p.theta_eq + 0.02;
        doubled.x0 *= 2.0;
        let b = frame_scene(doubled, 1.0, true);
        assert_eq!(a.primitives.len(), b.primitives.len());
        for (x, y) in a.primitives.iter().zip(&b.primitives) {
            if let (
                Primitive::Segment { a: a1, b: b1, .. },
                Primitive::Segment { a: a2, b: b2, .. },
            ) = (x, y)
            {
                assert!((a1 - a2).length() < 1e-6 && (b1 - b2).length() < 1e-6);
            }
        }
    }

    #[test]
    fn spiral_winds_with_the_rotation() {
        // The spiral's outer end is fixed to the body: rotating the arm
        // moves the inner end only.
        let (p, n) = seed();
        let rest = frame_scene(rest_pose(), 1.0, false);
        let mut pose = rest_pose();
        pose.q[4] += 0.2;
        let turned = frame_scene(pose, 1.0, false);
        let spiral = |s: &Scene| -> Vec<(Vec2, Vec2)> {
            s.primitives
                .iter()
                .filter_map(|p| match p {
                    Primitive::Segment { a, b, color, width }
                        if *color == PALETTE.spring
                            && (*width - Pens::SCREEN.thin * 1.2).abs() < 1e-9 =>
                    {
                        Some((*a, *b))
                    }
                    _ => None,
                })
                .collect()
        };
        let (r, t) = (spiral(&rest), spiral(&turned));
        assert_eq!(r.len(), 90);
        let elbow = Layout::of(&n).elbow(0);
        let shoulder = |theta: f64| (elbow + DVec2::new(theta.cos(), theta.sin()) * p.l).as_vec2();
        let (s0, s1) = (shoulder(p.theta_eq), shoulder(p.theta_eq + 0.2));
        assert!(
            ((r[89].1 - s0) - (t[89].1 - s1)).length() < 1e-6,
            "outer end keeps its angle"
        );
        let inner = |seg: &(Vec2, Vec2), s: Vec2| (seg.0 - s).to_angle();
        let turned_by = inner(&t[0], s1) - inner(&r[0], s0);
        assert!(
            (turned_by - 0.2).abs() < 1e-5,
            "inner end turns with the arm: {turned_by}"
        );
    }
}
