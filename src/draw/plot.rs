//! Line plots as scenes, for figures the renderer exports (the mode sweep's
//! PNG): axes with "nice" ticks (1-2-5 on linear axes, decades on log ones),
//! a light grid, series as polylines and/or markers, a legend, and an
//! optional vertical marker (the current value of a swept parameter).
//!
//! Like the arm's scene step, it is pure: data in, `Scene` out. The world
//! is the unit square of the plot area, with margins outside it for the
//! tick labels and the caption.

use glam::Vec2;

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

const INK: Rgba = [0.13, 0.13, 0.13, 1.0];
const GRID: Rgba = [0.88, 0.88, 0.90, 1.0];
const TEXT_SIZE: f32 = 0.032;
const LINE: f32 = 0.004;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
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
    /// Line or markers.
    pub style: Style,
}

/// A plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// Caption lines above the plot.
    pub title: Vec<String>,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// A vertical marker at this x, with its label.
    pub marker: Option<(f64, String)>,
    /// Extra legend entries (text, colour, style) after the series'.
    pub legend_extra: Vec<(String, Rgba, Style)>,
}

/// An axis mapping data to [0, 1].
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Axis {
    fn new(values: impl Iterator<Item = f64>, log: bool) -> Axis {
        let (mut lo, mut hi) = values
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (lo, hi) = if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            // Ends on the 1-2-5 values around the data.
            Axis {
                lo: step_125(lo, false),
                hi: step_125(hi, true),
                log,
            }
        } else {
            if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
                lo -= 0.5 * lo.abs().max(1.0);
                hi += 0.5 * hi.abs().max(1.0);
            }
            let step = nice_step((hi - lo) / 5.0);
            Axis {
                lo: (lo / step).floor() * step,
                hi: (hi / step).ceil() * step,
                log,
            }
        }
    }

    fn map(&self, v: f64) -> f64 {
        if self.log {
            (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// Tick values with their labels.
    fn ticks(&self) -> Vec<(f64, String)> {
        if self.log {
            let (l, h) = (
                self.lo.log10().floor() as i32,
                self.hi.log10().ceil() as i32,
            );
            // 1-2-5 ticks over up to three decades, decades beyond.
            let mults: &[f64] = if h - l <= 3 { &[1.0, 2.0, 5.0] } else { &[1.0] };
            let mut out = Vec::new();
            for e in l..=h {
                for m in mults {
                    let v = m * 10f64.powi(e);
                    if v >= self.lo * (1.0 - 1e-9) && v <= self.hi * (1.0 + 1e-9) {
                        out.push((v, tick_text(v)));
                    }
                }
            }
            out
        } else {
            let step = nice_step((self.hi - self.lo) / 5.0);
            let n = ((self.hi - self.lo) / step).round() as i64;
            (0..=n)
                .map(|i| {
                    let v = self.lo + step * i as f64;
                    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
                    (v, tick_text(v))
                })
                .collect()
        }
    }
}

/// The nearest 1-2-5 value below (or, with `up`, above) a positive `v`.
fn step_125(v: f64, up: bool) -> f64 {
    let e = v.log10().floor();
    let base = 10f64.powf(e);
    let candidates = [base, 2.0 * base, 5.0 * base, 10.0 * base];
    if up {
        candidates
            .into_iter()
            .find(|c| *c >= v * (1.0 - 1e-12))
            .unwrap_or(10.0 * base)
    } else {
        candidates
            .into_iter()
            .rev()
            .find(|c| *c <= v * (1.0 + 1e-12))
            .unwrap_or(base)
    }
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

fn tick_text(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_owned()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_owned()
    }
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

/// The plot as a scene for a target of `aspect` = width / height.
pub fn build(plot: &Plot, aspect: f64) -> Scene {
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect as f32
    } else {
        1.5
    };
    let xs = Axis::new(
        plot.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p[0])),
        plot.x_log,
    );
    let ys = Axis::new(
        plot.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p[1])),
        plot.y_log,
    );
    // The plot area is [0, aspect·k] × [0, 1] scaled so margins fit.
    let width = aspect * 1.0;
    let left = 0.13;
    let right = 0.24 * width.max(1.0);
    let bottom = 0.11;
    let top = 0.06 + plot.title.len() as f32 * TEXT_SIZE * 1.35;
    let view = Rect {
        min: Vec2::new(-left, -bottom),
        max: Vec2::new(width - left, 1.0 + top),
    };
    let area_w = view.max.x - right;
    let px = |x: f64| (xs.map(x) as f32) * area_w;
    let py = |y: f64| ys.map(y) as f32;
    let mut prims = Vec::new();

    for (v, label) in xs.ticks() {
        let x = px(v);
        prims.push(seg(Vec2::new(x, 0.0), Vec2::new(x, 1.0), LINE * 0.5, GRID));
        prims.push(seg(
            Vec2::new(x, 0.0),
            Vec2::new(x, -0.012),
            LINE * 0.6,
            INK,
        ));
        prims.push(text(Vec2::new(x, -0.02), &label, [0.5, 0.0], TEXT_SIZE));
    }
    for (v, label) in ys.ticks() {
        let y = py(v);
        prims.push(seg(
            Vec2::new(0.0, y),
            Vec2::new(area_w, y),
            LINE * 0.5,
            GRID,
        ));
        prims.push(seg(
            Vec2::new(0.0, y),
            Vec2::new(-0.012, y),
            LINE * 0.6,
            INK,
        ));
        prims.push(text(Vec2::new(-0.02, y), &label, [1.0, 0.5], TEXT_SIZE));
    }
    // Frame.
    let corners = [
        Vec2::new(0.0, 0.0),
        Vec2::new(area_w, 0.0),
        Vec2::new(area_w, 1.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(0.0, 0.0),
    ];
    for w in corners.windows(2) {
        prims.push(seg(w[0], w[1], LINE * 0.7, INK));
    }
    prims.push(text(
        Vec2::new(area_w / 2.0, -0.065),
        &plot.x_label,
        [0.5, 0.0],
        TEXT_SIZE * 1.05,
    ));
    prims.push(text(
        Vec2::new(-left + 0.01, 1.0 + 0.015),
        &plot.y_label,
        [0.0, 1.0],
        TEXT_SIZE * 1.05,
    ));

    if let Some((x, label)) = &plot.marker
        && x.is_finite()
    {
        let mx = px(*x);
        if (0.0..=area_w).contains(&mx) {
            let dash = 0.025;
            let mut y = 0.0;
            while y < 1.0 {
                prims.push(seg(
                    Vec2::new(mx, y),
                    Vec2::new(mx, (y + dash * 0.6).min(1.0)),
                    LINE * 0.7,
                    INK,
                ));
                y += dash;
            }
            prims.push(text(
                Vec2::new(mx + 0.008, 0.985),
                label,
                [0.0, 0.0],
                TEXT_SIZE * 0.9,
            ));
        }
    }

    for s in &plot.series {
        let pts: Vec<Option<Vec2>> = s
            .points
            .iter()
            .map(|p| {
                let ok = p[0].is_finite()
                    && p[1].is_finite()
                    && (!plot.x_log || p[0] > 0.0)
                    && (!plot.y_log || p[1] > 0.0);
                ok.then(|| Vec2::new(px(p[0]), py(p[1])))
            })
            .collect();
        match s.style {
            Style::Line => {
                for w in pts.windows(2) {
                    if let (Some(a), Some(b)) = (w[0], w[1]) {
                        prims.push(seg(a, b, LINE * 1.1, s.color));
                    }
                }
            }
            Style::Markers => {
                for p in pts.into_iter().flatten() {
                    prims.push(Primitive::Disc {
                        center: p,
                        radius: 0.007,
                        fill: [1.0, 1.0, 1.0, 1.0],
                        stroke: s.color,
                        stroke_width: LINE * 0.7,
                    });
                }
            }
        }
    }

    // Legend, right of the plot area.
    let mut y = 1.0 - 0.01;
    let lx = area_w + 0.03;
    let entries = plot
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| (s.label.clone(), s.color, s.style))
        .chain(plot.legend_extra.iter().cloned());
    for (label, color, style) in entries {
        let mid = y - TEXT_SIZE * 0.55;
        match style {
            Style::Line => prims.push(seg(
                Vec2::new(lx, mid),
                Vec2::new(lx + 0.05, mid),
                LINE * 1.1,
                color,
            )),
            Style::Markers => prims.push(Primitive::Disc {
                center: Vec2::new(lx + 0.025, mid),
                radius: 0.007,
                fill: [1.0, 1.0, 1.0, 1.0],
                stroke: color,
                stroke_width: LINE * 0.7,
            }),
        }
        prims.push(text(
            Vec2::new(lx + 0.065, y),
            &label,
            [0.0, 0.0],
            TEXT_SIZE,
        ));
        y -= TEXT_SIZE * 1.45;
    }

    let mut ty = view.max.y - 0.015;
    for line in &plot.title {
        prims.push(text(
            Vec2::new(view.min.x + 0.015, ty),
            line,
            [0.0, 0.0],
            TEXT_SIZE * 1.05,
        ));
        ty -= TEXT_SIZE * 1.35;
    }
    Scene {
        view,
        background: Some([1.0, 1.0, 1.0, 1.0]),
        primitives: prims,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(1.7), 2.0);
        assert_eq!(nice_step(42.0), 50.0);
    }

    #[test]
    fn axes_cover_the_data_with_round_ends() {
        let a = Axis::new([0.5, 2.5].into_iter(), false);
        assert_eq!((a.lo, a.hi), (0.5, 2.5));
        let l = Axis::new([11.0, 221.0].into_iter(), true);
        assert_eq!((l.lo, l.hi), (10.0, 500.0));
        assert!((l.map(10.0)).abs() < 1e-12);
        let ticks: Vec<String> = l.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(ticks, ["10", "20", "50", "100", "200", "500"]);
    }

    #[test]
    fn points_land_inside_the_plot_area() {
        let plot = Plot {
            title: vec!["t".into()],
            x_label: "x".into(),
            y_label: "y".into(),
            x_log: false,
            y_log: true,
            series: vec![Series {
                label: "a".into(),
                points: vec![[0.5, 11.0], [1.0, 20.0], [2.5, 221.0]],
                color: SERIES_COLOURS[0],
                style: Style::Line,
            }],
            marker: Some((1.57, "now".into())),
            legend_extra: vec![],
        };
        let s = build(&plot, 1.5);
        let segs: Vec<_> = s
            .primitives
            .iter()
            .filter_map(|p| match p {
                Primitive::Segment { a, b, color, .. } if *color == SERIES_COLOURS[0] => {
                    Some((*a, *b))
                }
                _ => None,
            })
            .collect();
        // Two data segments plus the legend's sample line.
        assert_eq!(segs.len(), 3);
        assert_eq!(segs[0].0.x, 0.0, "x = 0.5 is the axis start");
        // y from 10 to 500 on a log axis.
        let expect = (11f32.log10() - 1.0) / (500f32.log10() - 1.0);
        assert!((segs[0].0.y - expect).abs() < 1e-5);
    }
}
