//! Line plots as scenes, in points: the figures of a report (Bode plots,
//! impedance, transmissibility, damper power, the mode sweep, a
//! trajectory's q(t) and energy account) and the exporter's PNGs.
//!
//! A plot is one or more panels stacked over one shared x axis (a Bode
//! plot: magnitude over phase), each with its own y axis, linear (1-2-5
//! ticks) or logarithmic (decade labels, minor ticks at 2…9). Series are
//! polylines, dashed lines or markers; vertical markers (a resonance, the
//! current value of a swept parameter) cross every panel, labelled above
//! it. The legend goes in a corner of a panel that no data or marker
//! touches, or right of the axes when every corner is taken.
//!
//! The world is the printed figure in points (1 unit = 1 pt = 1/72 in),
//! origin bottom-left, so the sizes below are what a reader sees on paper:
//! 7 pt tick labels, 8 pt axis labels, 1 pt data lines. A raster at 96 dpi
//! shows them at their screen size (1 pt = 4/3 px).
//!
//! Like the arm's scene step, it is pure: data in, `Scene` out. There are
//! no fills (the scene has no polygon primitive): a band is two lines.

use ab_glyph::FontRef;
use glam::Vec2;

use crate::draw::font;
use crate::draw::number::{fixed, without_trailing_zeros};
use crate::draw::scene::{Primitive, Rect, Rgba, Scene};

/// Distinct colours for up to eight series (Tableau 10), sRGB.
pub const SERIES_COLOURS: [Rgba; 8] = [
    [0.122, 0.467, 0.706, 1.0],
    [1.000, 0.498, 0.055, 1.0],
    [0.173, 0.627, 0.173, 1.0],
    [0.839, 0.153, 0.157, 1.0],
    [0.580, 0.404, 0.741, 1.0],
    [0.549, 0.337, 0.294, 1.0],
    [0.890, 0.467, 0.761, 1.0],
    [0.498, 0.498, 0.498, 1.0],
];

/// Axis lines, ticks and text.
pub const INK: Rgba = [0.13, 0.13, 0.13, 1.0];
/// Vertical markers (resonances).
pub const MARKER_GREY: Rgba = [0.45, 0.45, 0.47, 1.0];
const GRID: Rgba = [0.86, 0.86, 0.88, 1.0];
const MINOR_GRID: Rgba = [0.93, 0.93, 0.94, 1.0];

/// Tick labels and legend text, pt.
pub const TICK_PT: f32 = 7.0;
/// Axis labels and title lines, pt.
pub const LABEL_PT: f32 = 8.0;
/// Marker labels, pt.
pub const MARKER_LABEL_PT: f32 = 6.5;
/// Data lines, pt.
pub const DATA_LINE_PT: f32 = 1.0;
/// The axes' frame and ticks, pt.
pub const FRAME_PT: f32 = 0.6;
/// Grid lines, pt.
pub const GRID_PT: f32 = 0.4;
const TICK_LEN: f32 = 3.0;
const MARKER_RADIUS: f32 = 1.6;
const PAD: f32 = 3.0;
/// Line spacing, in text sizes.
const LEADING: f32 = 1.3;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line (a band's edge, a reference).
    Dashed,
    /// A marker at each point.
    Markers,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// (x, y) points; non-finite points break the line.
    pub points: Vec<[f64; 2]>,
    /// Colour.
    pub color: Rgba,
    /// Line, dashes or markers.
    pub style: Style,
}

/// One y axis and what is drawn against it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// y axis label, written above the panel.
    pub y_label: String,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Tick step of a linear y axis (90 for a phase in degrees); `None`
    /// picks a 1-2-5 step.
    pub y_step: Option<f64>,
    /// The series, drawn in order.
    pub series: Vec<Series>,
}

/// A vertical line across every panel, labelled at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Where, in x data units.
    pub x: f64,
    /// Label at the top of the line (empty: none).
    pub label: String,
    /// Colour.
    pub color: Rgba,
}

/// A legend entry with no series of its own (what the markers mean).
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// Text.
    pub label: String,
    /// Colour of the sample.
    pub color: Rgba,
    /// Sample style.
    pub style: Style,
}

/// A plot: panels stacked top to bottom over one x axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plot {
    /// Title lines above the plot (a report's figures leave this empty:
    /// their caption goes under the figure).
    pub title: Vec<String>,
    /// x axis label, under the bottom panel.
    pub x_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<[f64; 2]>,
    /// The panels, top first.
    pub panels: Vec<Panel>,
    /// Vertical markers.
    pub markers: Vec<Marker>,
    /// Legend entries after the series'.
    pub legend_extra: Vec<LegendEntry>,
}

/// One tick of an axis.
#[derive(Debug, Clone, PartialEq)]
struct Tick {
    value: f64,
    /// Text, for labelled ticks.
    label: Option<String>,
    /// Major ticks get a grid line of full strength.
    major: bool,
}

/// An axis mapping data to [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    step: Option<f64>,
}

impl Axis {
    /// The axis through `values` (ends rounded to ticks), or over `range`.
    fn new(
        values: impl Iterator<Item = f64>,
        log: bool,
        range: Option<[f64; 2]>,
        step: Option<f64>,
    ) -> Axis {
        if let Some([lo, hi]) = range
            .filter(|[lo, hi]| lo.is_finite() && hi.is_finite() && hi > lo && (!log || *lo > 0.0))
        {
            return Axis { lo, hi, log, step };
        }
        let (mut lo, mut hi) = values
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (lo, hi) = if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            if hi / lo < 1.0 + 1e-9 {
                (lo, hi) = (lo / 2.0, hi * 2.0);
            }
            return Axis {
                lo: log_end(lo, false),
                hi: log_end(hi, true),
                log,
                step,
            };
        }
        if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
            lo -= 0.5 * lo.abs().max(1.0);
            hi += 0.5 * hi.abs().max(1.0);
        }
        let s = step.unwrap_or_else(|| nice_step((hi - lo) / 5.0));
        Axis {
            lo: (lo / s).floor() * s,
            hi: (hi / s).ceil() * s,
            log,
            step: Some(s),
        }
    }

    fn map(&self, v: f64) -> f64 {
        if self.log {
            (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    fn contains(&self, v: f64) -> bool {
        let eps = 1e-9;
        if self.log {
            v >= self.lo * (1.0 - eps) && v <= self.hi * (1.0 + eps)
        } else {
            let tol = eps * (self.hi - self.lo);
            v >= self.lo - tol && v <= self.hi + tol
        }
    }

    fn ticks(&self) -> Vec<Tick> {
        if self.log {
            self.log_ticks()
        } else {
            let step = self
                .step
                .unwrap_or_else(|| nice_step((self.hi - self.lo) / 5.0));
            let first = (self.lo / step - 1e-9).ceil() as i64;
            let last = (self.hi / step + 1e-9).floor() as i64;
            (first..=last)
                .map(|i| {
                    let v = step * i as f64;
                    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
                    Tick {
                        value: v,
                        label: Some(tick_text(v)),
                        major: true,
                    }
                })
                .collect()
        }
    }

    /// Decades labelled (every second or third one where there are many),
    /// minor ticks at 2…9 where the axis spans up to five decades; up to
    /// about two decades the 2 and 5 of each are labelled too, within one
    /// decade the 3 and 7 as well.
    fn log_ticks(&self) -> Vec<Tick> {
        let span = (self.hi / self.lo).log10();
        let l = (self.lo.log10() + 1e-9).floor() as i32;
        let h = (self.hi.log10() - 1e-9).ceil() as i32;
        let every = match span.round() as i32 {
            ..=7 => 1,
            8..=14 => 2,
            n => (n + 6) / 7,
        };
        let mut out = Vec::new();
        for e in l..=h {
            for m in 1..=9u32 {
                let v = m as f64 * 10f64.powi(e);
                if !self.contains(v) || (m > 1 && span > 5.5) {
                    continue;
                }
                let labelled = match m {
                    1 => e.rem_euclid(every) == 0,
                    2 | 5 => span <= 2.2,
                    // Not 4, 6, 8, 9: their labels would crowd their
                    // neighbours' (90 sits 0.046 decade below 100).
                    3 | 7 => span <= 1.05,
                    _ => false,
                };
                out.push(Tick {
                    value: v,
                    label: labelled.then(|| decade_text(m, e)),
                    major: m == 1,
                });
            }
        }
        out
    }
}

/// The nearest m·10ⁿ (m = 1…10) below (or, with `up`, above) a positive
/// `v`: a log axis ends close to its data.
fn log_end(v: f64, up: bool) -> f64 {
    let e = v.log10().floor();
    let base = 10f64.powf(e);
    let m = v / base;
    let m = if up {
        (m - 1e-9).ceil()
    } else {
        (m + 1e-9).floor()
    };
    m.clamp(1.0, 10.0) * base
}

/// The 1-2-5 step nearest above `raw`.
fn nice_step(raw: f64) -> f64 {
    let raw = raw.abs().max(f64::MIN_POSITIVE);
    let e = raw.log10().floor();
    let f = raw / 10f64.powf(e);
    let n = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    n * 10f64.powf(e)
}

/// A linear tick's label: plain from 0.001 to 10⁵, else m×10ⁿ; a true
/// minus sign.
fn tick_text(v: f64) -> String {
    let a = v.abs();
    let s = if v == 0.0 {
        "0".to_owned()
    } else if !(1e-3..1e5).contains(&a) {
        let e = a.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        let m = fixed(m, 2);
        let m = without_trailing_zeros(&m);
        let mut out = if m == "1" || m == "-1" {
            format!("{}10", if v < 0.0 { "-" } else { "" })
        } else {
            format!("{m}×10")
        };
        out.push_str(&superscript(e));
        out
    } else {
        without_trailing_zeros(&fixed(v, 4)).to_owned()
    };
    s.replace('-', "−")
}

/// An exponent in superscript digits.
fn superscript(e: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for d in e.unsigned_abs().to_string().bytes() {
        s.push(SUP[(d - b'0') as usize]);
    }
    s
}

/// `m·10^e` as a log tick label: plain from 0.01 to 10 000, else 10ⁿ.
fn decade_text(m: u32, e: i32) -> String {
    if (-2..=4).contains(&e) {
        return tick_text(m as f64 * 10f64.powi(e));
    }
    let mut s = if m == 1 {
        "10".to_owned()
    } else {
        format!("{m}×10")
    };
    s.push_str(&superscript(e));
    s
}

fn text(at: Vec2, s: &str, anchor: [f32; 2], size: f32) -> Primitive {
    Primitive::Text {
        pos: at,
        text: s.to_owned(),
        size,
        color: INK,
        anchor,
    }
}

fn seg(a: Vec2, b: Vec2, width: f32, color: Rgba) -> Primitive {
    Primitive::Segment { a, b, width, color }
}

/// A rectangle in points, y up.
fn rect(min: Vec2, max: Vec2) -> Rect {
    Rect { min, max }
}

fn overlaps(a: &Rect, b: &Rect) -> bool {
    a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y
}

/// Where the plot's parts go, pt.
#[derive(Debug, Clone)]
struct Layout {
    /// Each panel's axes rectangle, top first.
    panels: Vec<Rect>,
    /// The y axes.
    ys: Vec<Axis>,
    /// The shared x axis.
    xs: Axis,
}

/// Text measurement in points: the bundled font's metrics, as every
/// backend lays text out ([`font::measure`]), with no glyph atlas.
struct Measure(FontRef<'static>);

impl Measure {
    fn width(&self, s: &str, size: f32) -> f32 {
        font::measure(&self.0, s, size)[0]
    }
}

/// The panels' rectangles for a plot of `size` pt, with `right` pt kept
/// free right of the axes and `above` pt more above the top panel (for
/// rows of marker labels).
fn layout(plot: &Plot, size: Vec2, right: f32, above: f32, measure: &Measure) -> Layout {
    let all = || plot.panels.iter().flat_map(|p| p.series.iter());
    let xs = Axis::new(
        all().flat_map(|s| s.points.iter().map(|p| p[0])),
        plot.x_log,
        plot.x_range,
        None,
    );
    let ys: Vec<Axis> = plot
        .panels
        .iter()
        .map(|p| {
            let values = p.series.iter().flat_map(|s| {
                s.points
                    .iter()
                    .filter(|q| xs.contains(q[0]) || plot.x_range.is_none())
                    .map(|q| q[1])
            });
            Axis::new(values, p.y_log, None, p.y_step)
        })
        .collect();
    let label_w = ys
        .iter()
        .flat_map(|a| a.ticks())
        .filter_map(|t| t.label.map(|l| measure.width(&l, TICK_PT)))
        .fold(0.0, f32::max);
    let left = 2.0 + label_w + PAD + TICK_LEN;
    let bottom = 2.0 + TICK_LEN + PAD + TICK_PT * LEADING + LABEL_PT * LEADING;
    let title_h = plot.title.len() as f32 * LABEL_PT * LEADING;
    let y_label_h = LABEL_PT * LEADING + 1.0;
    let top = 2.0 + title_h + y_label_h + above;
    let gap = y_label_h + PAD;
    let n = plot.panels.len().max(1) as f32;
    let right_edge = size.x - right.max(0.6 * measure.width("1000", TICK_PT) + 2.0);
    let panel_h = ((size.y - top - bottom - gap * (n - 1.0)) / n).max(10.0);
    let panels = (0..plot.panels.len())
        .map(|i| {
            let max_y = size.y - top - i as f32 * (panel_h + gap);
            rect(
                Vec2::new(left, max_y - panel_h),
                Vec2::new(right_edge, max_y),
            )
        })
        .collect();
    Layout { panels, ys, xs }
}

impl Layout {
    fn px(&self, r: &Rect, x: f64) -> f32 {
        r.min.x + self.xs.map(x) as f32 * (r.max.x - r.min.x)
    }

    fn py(&self, r: &Rect, y_axis: &Axis, y: f64) -> f32 {
        r.min.y + y_axis.map(y) as f32 * (r.max.y - r.min.y)
    }

    /// A series' points in pt (`None` where the data cannot be drawn).
    fn points(&self, i: usize, s: &Series) -> Vec<Option<Vec2>> {
        let (r, ya) = (&self.panels[i], &self.ys[i]);
        s.points
            .iter()
            .map(|p| {
                let ok = p[0].is_finite()
                    && p[1].is_finite()
                    && (!self.xs.log || p[0] > 0.0)
                    && (!ya.log || p[1] > 0.0);
                ok.then(|| Vec2::new(self.px(r, p[0]), self.py(r, ya, p[1])))
            })
            .collect()
    }
}

/// Clips the segment a–b to `r` (Liang–Barsky).
fn clip(a: Vec2, b: Vec2, r: &Rect) -> Option<(Vec2, Vec2)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-d.x, a.x - r.min.x),
        (d.x, r.max.x - a.x),
        (-d.y, a.y - r.min.y),
        (d.y, r.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then(|| (a + d * t0, a + d * t1))
}

/// A dashed polyline: 3 pt dashes, 2 pt gaps, the pattern running on
/// across vertices.
fn dashed(prims: &mut Vec<Primitive>, pts: &[Vec2], width: f32, color: Rgba) {
    const ON: f32 = 3.0;
    const PERIOD: f32 = 5.0;
    let mut phase = 0.0f32;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b - a).length();
        let mut s = 0.0;
        while s < len {
            let in_period = phase.rem_euclid(PERIOD);
            let run = if in_period < ON {
                ON - in_period
            } else {
                PERIOD - in_period
            };
            let e = (s + run).min(len);
            if in_period < ON {
                prims.push(seg(a.lerp(b, s / len), a.lerp(b, e / len), width, color));
            }
            phase += e - s;
            s = e;
        }
    }
}

/// Grid, frame, ticks and tick labels of panel `i`; x tick labels only
/// on the bottom panel.
fn draw_axes(prims: &mut Vec<Primitive>, plot: &Plot, lay: &Layout, i: usize) {
    let r = lay.panels[i];
    let ya = lay.ys[i];
    let bottom = i + 1 == lay.panels.len();
    for t in lay.xs.ticks() {
        let x = lay.px(&r, t.value);
        let grid = if t.major { GRID } else { MINOR_GRID };
        prims.push(seg(
            Vec2::new(x, r.min.y),
            Vec2::new(x, r.max.y),
            GRID_PT,
            grid,
        ));
        let len = if t.major { TICK_LEN } else { TICK_LEN * 0.6 };
        prims.push(seg(
            Vec2::new(x, r.min.y),
            Vec2::new(x, r.min.y - len),
            FRAME_PT,
            INK,
        ));
        if let (true, Some(l)) = (bottom, &t.label) {
            let at = Vec2::new(x, r.min.y - TICK_LEN - 1.5);
            prims.push(text(at, l, [0.5, 0.0], TICK_PT));
        }
    }
    for t in ya.ticks() {
        let y = lay.py(&r, &ya, t.value);
        let grid = if t.major { GRID } else { MINOR_GRID };
        prims.push(seg(
            Vec2::new(r.min.x, y),
            Vec2::new(r.max.x, y),
            GRID_PT,
            grid,
        ));
        let len = if t.major { TICK_LEN } else { TICK_LEN * 0.6 };
        prims.push(seg(
            Vec2::new(r.min.x, y),
            Vec2::new(r.min.x - len, y),
            FRAME_PT,
            INK,
        ));
        if let Some(l) = &t.label {
            let at = Vec2::new(r.min.x - TICK_LEN - 1.5, y);
            prims.push(text(at, l, [1.0, 0.5], TICK_PT));
        }
    }
    let corners = [
        r.min,
        Vec2::new(r.max.x, r.min.y),
        r.max,
        Vec2::new(r.min.x, r.max.y),
        r.min,
    ];
    for w in corners.windows(2) {
        prims.push(seg(w[0], w[1], FRAME_PT, INK));
    }
    let label_at = Vec2::new(2.0, r.max.y + 2.0);
    prims.push(text(
        label_at,
        &plot.panels[i].y_label,
        [0.0, 1.0],
        LABEL_PT,
    ));
    if bottom {
        let at = Vec2::new(
            (r.min.x + r.max.x) / 2.0,
            r.min.y - TICK_LEN - 1.5 - TICK_PT * LEADING - 1.0,
        );
        prims.push(text(at, &plot.x_label, [0.5, 0.0], LABEL_PT));
    }
}

/// The series of panel `i`, clipped to its axes.
fn draw_series(prims: &mut Vec<Primitive>, plot: &Plot, lay: &Layout, i: usize) {
    let r = lay.panels[i];
    for s in &plot.panels[i].series {
        let pts = lay.points(i, s);
        match s.style {
            Style::Line | Style::Dashed => {
                // Runs of drawable points, each clipped piece by piece.
                let mut run: Vec<Vec2> = Vec::new();
                let mut flush = |run: &mut Vec<Vec2>| {
                    if s.style == Style::Line {
                        for w in run.windows(2) {
                            prims.push(seg(w[0], w[1], DATA_LINE_PT, s.color));
                        }
                    } else {
                        dashed(prims, run, DATA_LINE_PT, s.color);
                    }
                    run.clear();
                };
                for w in pts.windows(2) {
                    match w[0].zip(w[1]).and_then(|(a, b)| clip(a, b, &r)) {
                        Some((a, b)) => {
                            if run.last().is_none_or(|l| (*l - a).length() > 1e-4) {
                                flush(&mut run);
                                run.push(a);
                            }
                            run.push(b);
                        }
                        None => flush(&mut run),
                    }
                }
                flush(&mut run);
            }
            Style::Markers => {
                for p in pts.into_iter().flatten().filter(|p| {
                    p.x >= r.min.x - 0.01
                        && p.x <= r.max.x + 0.01
                        && p.y >= r.min.y - 0.01
                        && p.y <= r.max.y + 0.01
                }) {
                    prims.push(marker_disc(p, s.color));
                }
            }
        }
    }
}

fn marker_disc(at: Vec2, color: Rgba) -> Primitive {
    Primitive::Disc {
        center: at,
        radius: MARKER_RADIUS,
        fill: [1.0, 1.0, 1.0, 1.0],
        stroke: color,
        stroke_width: FRAME_PT,
    }
}

/// Height of a row of marker labels, pt.
const MARKER_ROW: f32 = MARKER_LABEL_PT * 1.25;

/// Where each marker's label goes: its box centred over the line, above
/// the top panel, in the lowest row where it overlaps neither the labels
/// placed before nor the top panel's y label.
fn marker_labels(plot: &Plot, lay: &Layout, measure: &Measure) -> Vec<(String, Rect)> {
    let mut out: Vec<(String, Rect)> = Vec::new();
    let (Some(top), Some(panel)) = (lay.panels.first(), plot.panels.first()) else {
        return out;
    };
    let y_label = rect(
        Vec2::new(0.0, top.max.y),
        Vec2::new(
            4.0 + measure.width(&panel.y_label, LABEL_PT),
            top.max.y + LABEL_PT * LEADING,
        ),
    );
    for m in plot
        .markers
        .iter()
        .filter(|m| lay.xs.contains(m.x) && !m.label.is_empty())
    {
        let x = lay.px(top, m.x);
        let w = measure.width(&m.label, MARKER_LABEL_PT);
        for row in 0..8 {
            let y = top.max.y + 1.0 + row as f32 * MARKER_ROW;
            let b = rect(
                Vec2::new(x - w / 2.0 - 0.8, y),
                Vec2::new(x + w / 2.0 + 0.8, y + MARKER_ROW),
            );
            let clash = out.iter().any(|(_, o)| overlaps(o, &b)) || overlaps(&y_label, &b);
            if !clash || row == 7 {
                out.push((m.label.clone(), b));
                break;
            }
        }
    }
    out
}

/// The room marker labels need above the top panel beyond the y label's
/// row, pt.
fn marker_room(labels: &[(String, Rect)], lay: &Layout) -> f32 {
    let top = lay.panels.first().map_or(0.0, |r| r.max.y);
    let highest = labels
        .iter()
        .map(|(_, b)| b.max.y - top)
        .fold(0.0, f32::max);
    (highest - (LABEL_PT * LEADING + 1.0)).max(0.0)
}

/// The vertical markers across every panel, labelled above the top one.
fn draw_markers(prims: &mut Vec<Primitive>, plot: &Plot, lay: &Layout, measure: &Measure) {
    let Some(top) = lay.panels.first() else {
        return;
    };
    for m in plot.markers.iter().filter(|m| lay.xs.contains(m.x)) {
        let x = lay.px(top, m.x);
        for r in &lay.panels {
            let line = [Vec2::new(x, r.min.y), Vec2::new(x, r.max.y)];
            dashed(prims, &line, FRAME_PT, m.color);
        }
    }
    for (label, b) in marker_labels(plot, lay, measure) {
        let at = Vec2::new((b.min.x + b.max.x) / 2.0, b.min.y);
        prims.push(text(at, &label, [0.5, 1.0], MARKER_LABEL_PT));
    }
}

/// The legend's entries: labelled series, then the extras.
fn legend_entries(plot: &Plot) -> Vec<LegendEntry> {
    plot.panels
        .iter()
        .flat_map(|p| p.series.iter())
        .filter(|s| !s.label.is_empty())
        .map(|s| LegendEntry {
            label: s.label.clone(),
            color: s.color,
            style: s.style,
        })
        .chain(plot.legend_extra.iter().cloned())
        .collect()
}

const SAMPLE_W: f32 = 12.0;

/// Width and height of the legend box, pt.
fn legend_size(entries: &[LegendEntry], measure: &Measure) -> Vec2 {
    let w = entries
        .iter()
        .map(|e| measure.width(&e.label, TICK_PT))
        .fold(0.0, f32::max);
    Vec2::new(
        2.0 * PAD + SAMPLE_W + PAD + w,
        2.0 * PAD + entries.len() as f32 * TICK_PT * LEADING,
    )
}

/// A corner box of some panel that no data or marker line touches: top-right, top-left, bottom-right, bottom-left of each panel.
fn free_corner(plot: &Plot, lay: &Layout, size: Vec2) -> Option<Rect> {
    let inset = 2.0;
    for (i, r) in lay.panels.iter().enumerate() {
        let mut obstacles: Vec<Vec2> = Vec::new();
        for s in &plot.panels[i].series {
            let pts = lay.points(i, s);
            for w in pts.windows(2) {
                if let (Some(a), Some(b)) = (w[0], w[1]) {
                    // Enough samples along each piece that no 2 pt of line
                    // passes between two of them.
                    let n = ((b - a).length() / 2.0).ceil().clamp(1.0, 200.0) as usize;
                    obstacles.extend((0..=n).map(|k| a.lerp(b, k as f32 / n as f32)));
                }
            }
            obstacles.extend(pts.iter().flatten());
        }
        let marker_x: Vec<f32> = plot
            .markers
            .iter()
            .filter(|m| lay.xs.contains(m.x))
            .map(|m| lay.px(r, m.x))
            .collect();
        let corners = [
            Vec2::new(r.max.x - inset - size.x, r.max.y - inset - size.y),
            Vec2::new(r.min.x + inset, r.max.y - inset - size.y),
            Vec2::new(r.max.x - inset - size.x, r.min.y + inset),
            Vec2::new(r.min.x + inset, r.min.y + inset),
        ];
        for c in corners {
            let b = rect(c, c + size);
            let grown = rect(b.min - Vec2::splat(1.5), b.max + Vec2::splat(1.5));
            let hit = obstacles.iter().any(|p| {
                p.x >= grown.min.x && p.x <= grown.max.x && p.y >= grown.min.y && p.y <= grown.max.y
            }) || marker_x
                .iter()
                .any(|&x| x >= grown.min.x && x <= grown.max.x);
            if !hit && b.min.x >= r.min.x && b.min.y >= r.min.y {
                return Some(b);
            }
        }
    }
    None
}

fn draw_legend(prims: &mut Vec<Primitive>, entries: &[LegendEntry], at: Rect) {
    // A white card under the entries, in case a line passes near.
    let centre = (at.min + at.max) / 2.0;
    prims.push(Primitive::RoundedBox {
        center: centre,
        half: at.size() / 2.0,
        angle: 0.0,
        corner: 1.5,
        fill: [1.0, 1.0, 1.0, 0.92],
        stroke: GRID,
        stroke_width: GRID_PT,
    });
    let mut y = at.max.y - PAD;
    for e in entries {
        let mid = y - TICK_PT * LEADING / 2.0;
        let (a, b) = (
            Vec2::new(at.min.x + PAD, mid),
            Vec2::new(at.min.x + PAD + SAMPLE_W, mid),
        );
        match e.style {
            Style::Line => prims.push(seg(a, b, DATA_LINE_PT, e.color)),
            Style::Dashed => dashed(prims, &[a, b], DATA_LINE_PT, e.color),
            Style::Markers => prims.push(marker_disc((a + b) / 2.0, e.color)),
        }
        let at_text = Vec2::new(b.x + PAD, mid);
        prims.push(text(at_text, &e.label, [0.0, 0.5], TICK_PT));
        y -= TICK_PT * LEADING;
    }
}

fn draw_title(prims: &mut Vec<Primitive>, plot: &Plot, size: Vec2) {
    let mut y = size.y - 2.0;
    for line in &plot.title {
        prims.push(text(Vec2::new(2.0, y), line, [0.0, 0.0], LABEL_PT));
        y -= LABEL_PT * LEADING;
    }
}

/// The layout and the legend's box: in a free corner if there is one,
/// else right of the axes; the top margin grown for rows of marker labels.
fn arrange(
    plot: &Plot,
    size: Vec2,
    entries: &[LegendEntry],
    measure: &Measure,
) -> (Layout, Option<Rect>) {
    let legend = legend_size(entries, measure);
    let mut outside = false;
    loop {
        let right = if outside { legend.x + 2.0 * PAD } else { 0.0 };
        let mut lay = layout(plot, size, right, 0.0, measure);
        // Rows depend on the markers' x only, which the top margin keeps.
        let above = marker_room(&marker_labels(plot, &lay, measure), &lay);
        if above > 0.0 {
            lay = layout(plot, size, right, above, measure);
        }
        if entries.is_empty() {
            return (lay, None);
        }
        if outside {
            let top = lay.panels.first().map_or(size.y, |r| r.max.y);
            let min = Vec2::new(size.x - legend.x - 2.0, top - legend.y);
            return (lay, Some(rect(min, min + legend)));
        }
        if let Some(spot) = free_corner(plot, &lay, legend) {
            return (lay, Some(spot));
        }
        outside = true;
    }
}

/// The plot as a scene of `size_pt` (width, height) points: view
/// [0, w] × [0, h], text and lines sized in points.
pub fn build(plot: &Plot, size_pt: [f64; 2]) -> Scene {
    let ok = |v: f64, d: f64| if v.is_finite() && v > 10.0 { v } else { d };
    let size = Vec2::new(ok(size_pt[0], 360.0) as f32, ok(size_pt[1], 240.0) as f32);
    let measure = Measure(font::font());
    let entries = legend_entries(plot);
    let (lay, spot) = arrange(plot, size, &entries, &measure);
    let mut prims = Vec::new();
    for i in 0..lay.panels.len() {
        draw_axes(&mut prims, plot, &lay, i);
    }
    draw_markers(&mut prims, plot, &lay, &measure);
    for i in 0..lay.panels.len() {
        draw_series(&mut prims, plot, &lay, i);
    }
    if let Some(at) = spot {
        draw_legend(&mut prims, &entries, at);
    }
    draw_title(&mut prims, plot, size);
    Scene {
        view: rect(Vec2::ZERO, size),
        background: Some([1.0, 1.0, 1.0, 1.0]),
        primitives: prims,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(label: &str, points: Vec<[f64; 2]>, c: usize) -> Series {
        Series {
            label: label.into(),
            points,
            color: SERIES_COLOURS[c],
            style: Style::Line,
        }
    }

    fn segments(s: &Scene, color: Rgba) -> Vec<(Vec2, Vec2)> {
        s.primitives
            .iter()
            .filter_map(|p| match p {
                Primitive::Segment { a, b, color: c, .. } if *c == color => Some((*a, *b)),
                _ => None,
            })
            .collect()
    }

    fn texts(s: &Scene) -> Vec<(String, Vec2, f32)> {
        s.primitives
            .iter()
            .filter_map(|p| match p {
                Primitive::Text {
                    text, pos, size, ..
                } => Some((text.clone(), *pos, *size)),
                _ => None,
            })
            .collect()
    }

    fn legend_box(s: &Scene) -> Option<Rect> {
        s.primitives.iter().find_map(|p| match p {
            Primitive::RoundedBox { center, half, .. } => Some(rect(center - half, center + half)),
            _ => None,
        })
    }

    /// A resonance-like curve over 1–1000 Hz.
    fn peak(hz0: f64) -> Vec<[f64; 2]> {
        (0..200)
            .map(|i| {
                let f = 10f64.powf(3.0 * i as f64 / 199.0);
                let r = f / hz0;
                [f, 1.0 / ((1.0 - r * r).powi(2) + (0.4 * r).powi(2)).sqrt()]
            })
            .collect()
    }

    fn bode_like() -> Plot {
        Plot {
            x_label: "frequency, Hz".into(),
            x_log: true,
            x_range: Some([1.0, 1000.0]),
            panels: vec![
                Panel {
                    y_label: "|H|".into(),
                    y_log: true,
                    series: vec![series("a", peak(20.0), 0), series("b", peak(100.0), 1)],
                    ..Panel::default()
                },
                Panel {
                    y_label: "phase, °".into(),
                    y_step: Some(90.0),
                    series: vec![series("", vec![[1.0, 0.0], [1000.0, -180.0]], 0)],
                    ..Panel::default()
                },
            ],
            markers: vec![
                Marker {
                    x: 20.0,
                    label: "1".into(),
                    color: MARKER_GREY,
                },
                Marker {
                    x: 21.0,
                    label: "2".into(),
                    color: MARKER_GREY,
                },
            ],
            ..Plot::default()
        }
    }

    #[test]
    fn nice_steps_and_log_ends() {
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(1.7), 2.0);
        assert_eq!(nice_step(42.0), 50.0);
        assert_eq!(log_end(221.0, true), 300.0);
        assert_eq!(log_end(16.6, false), 10.0);
        assert_eq!(log_end(0.0145, true), 0.02);
        assert_eq!(log_end(100.0, true), 100.0);
    }

    #[test]
    fn log_axes_label_decades() {
        let a = Axis::new(std::iter::empty(), true, Some([1.0, 1000.0]), None);
        let labels: Vec<String> = a.ticks().into_iter().filter_map(|t| t.label).collect();
        assert_eq!(labels, ["1", "10", "100", "1000"]);
        // Minor ticks at 2…9 of each decade, unlabelled.
        assert_eq!(a.ticks().len(), 3 * 9 + 1);
        let wide = Axis::new([1e-15, 1.0].into_iter(), true, None, None);
        let labels: Vec<String> = wide.ticks().into_iter().filter_map(|t| t.label).collect();
        // Fifteen decades: every third labelled.
        assert_eq!(labels, ["10⁻¹⁵", "10⁻¹²", "10⁻⁹", "10⁻⁶", "10⁻³", "1"]);
        let narrow = Axis::new([16.0, 221.0].into_iter(), true, None, None);
        let labels: Vec<String> = narrow.ticks().into_iter().filter_map(|t| t.label).collect();
        assert_eq!(labels, ["10", "20", "50", "100", "200"]);
        let phase = Axis::new([0.0, -170.0].into_iter(), false, None, Some(90.0));
        let labels: Vec<String> = phase.ticks().into_iter().filter_map(|t| t.label).collect();
        assert_eq!(labels, ["−180", "−90", "0"]);
        assert_eq!(tick_text(-2e-10), "−2×10⁻¹⁰");
        assert_eq!(tick_text(-1e-10), "−10⁻¹⁰");
        assert_eq!(tick_text(2.5e6), "2.5×10⁶");
        assert_eq!(tick_text(0.25), "0.25");
    }

    #[test]
    fn scenes_are_in_points() {
        let s = build(&bode_like(), [240.94, 255.12]);
        assert_eq!(s.view.min, Vec2::ZERO);
        assert!((s.view.max - Vec2::new(240.94, 255.12)).length() < 1e-3);
        for (t, pos, size) in texts(&s) {
            assert!((6.0..=8.5).contains(&size), "{t}: {size} pt");
            assert!(pos.x >= 0.0 && pos.x <= s.view.max.x, "{t} at {pos}");
            assert!(pos.y >= 0.0 && pos.y <= s.view.max.y, "{t} at {pos}");
        }
        for p in &s.primitives {
            if let Primitive::Segment { width, .. } = p {
                assert!((0.3..=1.2).contains(width), "line {width} pt");
            }
        }
    }

    #[test]
    fn stacked_panels_share_the_x_axis() {
        let s = build(&bode_like(), [240.0, 260.0]);
        // The vertical grid lines, per panel, at the same x.
        let grid = segments(&s, GRID);
        let verticals: Vec<(Vec2, Vec2)> = grid
            .into_iter()
            .filter(|(a, b)| (a.x - b.x).abs() < 1e-4)
            .collect();
        let mut xs_top: Vec<f32> = Vec::new();
        let mut xs_bottom: Vec<f32> = Vec::new();
        let split = s.view.max.y / 2.0;
        for (a, _) in &verticals {
            if a.y > split {
                xs_top.push(a.x)
            } else {
                xs_bottom.push(a.x)
            }
        }
        assert_eq!(xs_top.len(), 4, "decades 1 to 1000");
        assert_eq!(xs_top, xs_bottom);
        // x tick labels only under the bottom panel.
        let t = texts(&s);
        let ones: Vec<&(String, Vec2, f32)> = t.iter().filter(|x| x.0 == "1000").collect();
        assert_eq!(ones.len(), 1);
        // The two close markers' labels do not overlap: one row up.
        let m1 = t.iter().find(|x| x.0 == "1").expect("marker 1");
        let m2 = t.iter().find(|x| x.0 == "2").expect("marker 2");
        assert!((m1.1.y - m2.1.y).abs() > 5.0, "{:?} {:?}", m1.1, m2.1);
    }

    #[test]
    fn legend_sits_where_no_data_is() {
        let s = build(&bode_like(), [240.0, 260.0]);
        let b = legend_box(&s).expect("a legend");
        for c in [SERIES_COLOURS[0], SERIES_COLOURS[1]] {
            for (p, q) in segments(&s, c) {
                // Skip the legend's own samples.
                if (p.y - q.y).abs() < 1e-4 && (q.x - p.x - SAMPLE_W).abs() < 1e-3 {
                    continue;
                }
                for pt in [p, q] {
                    let inside =
                        pt.x > b.min.x && pt.x < b.max.x && pt.y > b.min.y && pt.y < b.max.y;
                    assert!(!inside, "data at {pt} under the legend {b:?}");
                }
            }
        }
        // A panel filled with data in every corner sends it outside.
        let full: Vec<Series> = (0..8)
            .map(|k| {
                let y = k as f64;
                series(&format!("s{k}"), vec![[0.0, y], [1.0, y]], k)
            })
            .collect();
        let plot = Plot {
            panels: vec![Panel {
                series: full,
                ..Panel::default()
            }],
            ..Plot::default()
        };
        let s = build(&plot, [300.0, 200.0]);
        let b = legend_box(&s).expect("a legend");
        let frame_right = segments(&s, INK)
            .iter()
            .map(|(a, b)| a.x.max(b.x))
            .filter(|x| *x < 280.0)
            .fold(0.0, f32::max);
        assert!(
            b.min.x > frame_right - 1e-3,
            "legend {b:?} right of {frame_right}"
        );
    }

    #[test]
    fn data_outside_a_fixed_range_is_clipped() {
        let plot = Plot {
            x_range: Some([0.0, 1.0]),
            panels: vec![Panel {
                series: vec![series(
                    "",
                    vec![[-1.0, 0.0], [0.0, 0.0], [0.5, 1.0], [1.0, 0.0], [2.0, 5.0]],
                    0,
                )],
                ..Panel::default()
            }],
            ..Plot::default()
        };
        let s = build(&plot, [200.0, 150.0]);
        let segs = segments(&s, SERIES_COLOURS[0]);
        // The pieces outside x = 0…1 go; y = 5 at x = 2 does not stretch
        // the y axis.
        assert_eq!(segs.len(), 2);
        let xs: Vec<f32> = s
            .primitives
            .iter()
            .filter_map(|p| match p {
                Primitive::Segment { a, b, color, .. } if *color == GRID => {
                    ((a.x - b.x).abs() < 1e-4).then_some(a.x)
                }
                _ => None,
            })
            .collect();
        let (left, right) = (xs[0], *xs.last().expect("ticks"));
        assert!((segs[0].0.x - left).abs() < 1e-3, "{segs:?}");
        assert!((segs[1].1.x - right).abs() < 1e-3, "{segs:?}");
    }
}
