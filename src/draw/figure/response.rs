//! The frequency-response figures: resonances and their markers, Bode
//! plots per coordinate, impedance (with the ISO 10068 band and measured
//! data), apparent mass, transmissibility and damper power, for the seed
//! arm, and the plot helpers a network's figures share.

use std::f64::consts::TAU;

use num_complex::Complex64;

use crate::draw::figure::captions::{self, COORD_SYMBOLS};
use crate::draw::figure::plot::{
    self, MARKER_GREY, Marker, Panel, Plot, SERIES_COLOURS, Series, Style,
};
use crate::draw::number::trimmed;
use crate::draw::scene::Rgba;
use crate::hav::iso10068::{Axis, Band, compare, reference};
use crate::physics::measured::DrivingPointData;
use crate::physics::modal::Modes;
use crate::physics::model::Model;
use crate::physics::params::ParamKey;
use crate::physics::response::{Harmonic, Point, PowerBasis, log_spaced};

use super::{BAND_HZ, Figure, FigureError, FigureKind, PrintSize, RESPONSE_POINTS};

/// A resonance marked on the frequency plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonance {
    /// The damped mode's number (1-based, ascending in |λ|).
    pub mode: usize,
    /// Its natural frequency f_n = |λ|/2π, Hz.
    pub freq_hz: f64,
    /// Its damping ratio.
    pub zeta: f64,
}

/// The resonances inside [`BAND_HZ`]: every oscillating damped mode
/// (overdamped and rigid-body ones have none), in mode order.
pub fn resonances<R, C>(modes: &Modes<R, C>) -> Vec<Resonance> {
    modes
        .damped
        .iter()
        .enumerate()
        .filter(|(_, d)| !d.overdamped && !d.rigid_body)
        .filter_map(|(i, d)| {
            Some(Resonance {
                mode: i + 1,
                freq_hz: d.omega_n_rad_s / TAU,
                zeta: d.zeta?,
            })
        })
        .filter(|r| (BAND_HZ[0]..=BAND_HZ[1]).contains(&r.freq_hz))
        .collect()
}

/// The harmonic response on the figures' grid ([`BAND_HZ`],
/// [`RESPONSE_POINTS`]).
pub fn response_points(model: &Model) -> Result<Vec<Point>, FigureError> {
    let hz = log_spaced(BAND_HZ[0], BAND_HZ[1], RESPONSE_POINTS)?;
    let harmonic = Harmonic::new(model);
    // Only an undamped resonance hit exactly is singular: skip that point.
    Ok(hz.iter().filter_map(|&f| harmonic.at(f).ok()).collect())
}

/// A response point's frequency, for the curves drawn from either
/// model's points.
pub(crate) trait AtHz {
    /// Frequency, Hz.
    fn at_hz(&self) -> f64;
}

impl AtHz for Point {
    fn at_hz(&self) -> f64 {
        self.hz
    }
}

impl AtHz for crate::physics::network::response::NetPoint {
    fn at_hz(&self) -> f64 {
        self.hz
    }
}

pub(super) fn resonance_markers(res: &[Resonance]) -> Vec<Marker> {
    res.iter()
        .map(|r| Marker {
            x: r.freq_hz,
            label: r.mode.to_string(),
            color: MARKER_GREY,
        })
        .collect()
}

/// Phase in degrees, unwrapped along the sweep (no ±180° jumps).
pub(super) fn unwrapped_deg<P: AtHz>(points: &[P], f: impl Fn(&P) -> f64) -> Vec<[f64; 2]> {
    let mut prev: Option<f64> = None;
    points
        .iter()
        .map(|p| {
            let mut a = f(p).to_degrees();
            if let Some(q) = prev {
                a -= 360.0 * ((a - q) / 360.0).round();
            }
            prev = Some(a);
            [p.at_hz(), a]
        })
        .collect()
}

pub(crate) fn curve<P: AtHz>(points: &[P], f: impl Fn(&P) -> f64) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.at_hz(), f(p)]).collect()
}

/// Whether a response `f` is more than rounding noise beside `largest`
/// (y3 at θ̃ = π/2, c5's power there).
pub(crate) fn moves<P>(points: &[P], largest: f64, f: impl Fn(&P) -> f64) -> bool {
    let peak = points.iter().map(f).fold(0.0, f64::max);
    peak > 1e-9 * largest.max(f64::MIN_POSITIVE)
}

/// The coordinates (0..5) that move more than rounding noise: θ3 always,
/// y3 not at θ̃ = π/2.
pub fn moving_coords(points: &[Point]) -> Vec<usize> {
    let largest = (0..4)
        .map(|c| points.iter().map(|p| p.h[c].norm()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    (0..5)
        .filter(|&c| c == 4 || moves(points, largest, |p| p.h[c].norm()))
        .collect()
}

pub(crate) fn line(label: &str, points: Vec<[f64; 2]>, color: Rgba) -> Series {
    Series {
        label: label.to_owned(),
        points,
        color,
        style: Style::Line,
    }
}

/// A frequency plot: log x over the band, resonances marked.
pub(crate) fn frequency_plot(panels: Vec<Panel>, res: &[Resonance]) -> Plot {
    Plot {
        x_label: "frequency, Hz".to_owned(),
        x_log: true,
        x_range: Some(BAND_HZ),
        panels,
        markers: resonance_markers(res),
        ..Plot::default()
    }
}

/// One response on a magnitude-and-phase plot.
pub(crate) struct Trace {
    name: String,
    magnitude: Vec<[f64; 2]>,
    phase: Vec<[f64; 2]>,
    color: Rgba,
}

impl Trace {
    pub(crate) fn of<P: AtHz>(
        name: &str,
        points: &[P],
        f: impl Fn(&P) -> Complex64,
        color: Rgba,
    ) -> Trace {
        Trace {
            name: name.to_owned(),
            magnitude: curve(points, |p| f(p).norm()),
            phase: unwrapped_deg(points, |p| f(p).arg()),
            color,
        }
    }
}

/// Magnitude (log) over phase (degrees, ticks every 90°) of `traces`.
pub(crate) fn magnitude_phase(label: &str, traces: Vec<Trace>) -> Vec<Panel> {
    let (mut mag, mut phase) = (Vec::new(), Vec::new());
    for t in traces {
        mag.push(line(&t.name, t.magnitude, t.color));
        phase.push(line("", t.phase, t.color));
    }
    vec![
        Panel {
            y_label: label.to_owned(),
            y_log: true,
            series: mag,
            ..Panel::default()
        },
        Panel {
            y_label: "phase, °".to_owned(),
            y_step: Some(90.0),
            series: phase,
            ..Panel::default()
        },
    ]
}

/// The magnitude label of coordinate `c`'s response: "|x1/x0|, m/m".
pub(super) fn bode_label(c: usize) -> String {
    let unit = if c == 4 { "rad/m" } else { "m/m" };
    format!("|{}/x0|, {unit}", COORD_SYMBOLS[c])
}

/// The Bode plot of coordinate `c` (0..5): |q_c/x0| over its phase.
pub fn bode_plot(points: &[Point], c: usize, res: &[Resonance]) -> Plot {
    let c = c.min(4);
    let traces = vec![Trace::of("", points, |p| p.h[c], SERIES_COLOURS[0])];
    frequency_plot(magnitude_phase(&bode_label(c), traces), res)
}

/// Every moving coordinate's Bode plot in one (the explorer's overview),
/// legend by coordinate.
pub fn bode_overview_plot(points: &[Point], res: &[Resonance]) -> Plot {
    let series = moving_coords(points)
        .into_iter()
        .map(|c| Trace::of(COORD_SYMBOLS[c], points, |p| p.h[c], SERIES_COLOURS[c]))
        .collect();
    let label = "|q/x0|, m/m (θ3: rad/m)";
    frequency_plot(magnitude_phase(label, series), res)
}

/// The driving-point impedance |Z| (N s/m) over its phase.
pub fn impedance_plot(points: &[Point], res: &[Resonance]) -> Plot {
    let traces = vec![Trace::of("", points, |p| p.impedance, SERIES_COLOURS[0])];
    frequency_plot(magnitude_phase("|Z|, N s/m", traces), res)
}

/// What the impedance figure shows behind and over the model: the
/// ISO 10068 band of an axis, and measured data (with the file's name).
#[derive(Debug, Clone, Copy, Default)]
pub struct ImpedanceReference<'a> {
    /// The reference band drawn behind the model.
    pub band: Option<Axis>,
    /// Measured points drawn over it, and what to call them.
    pub data: Option<(&'a str, &'a DrivingPointData)>,
}

/// The ISO 10068 band's lines.
pub const BAND_GREY: Rgba = [0.45, 0.45, 0.48, 1.0];

/// The ISO 10068 band of `axis`: the mean solid and the limits dashed, for
/// the magnitude and the phase panels.
pub(super) fn band_series(axis: Axis) -> [Vec<Series>; 2] {
    let b = reference(axis);
    let pts = |f: fn(&Band) -> f64| b.iter().map(|b| [b.hz, f(b)]).collect::<Vec<_>>();
    let name = format!("ISO 10068 {}", axis.name());
    let set = |mean: fn(&Band) -> f64, lo: fn(&Band) -> f64, hi: fn(&Band) -> f64, legend: bool| {
        let label = |s: String| if legend { s } else { String::new() };
        vec![
            Series {
                label: label(format!("{name} mean")),
                points: pts(mean),
                color: BAND_GREY,
                style: Style::Line,
            },
            Series {
                label: label(format!("{name} limits")),
                points: pts(lo),
                color: BAND_GREY,
                style: Style::Dashed,
            },
            Series {
                label: String::new(),
                points: pts(hi),
                color: BAND_GREY,
                style: Style::Dashed,
            },
        ]
    };
    [
        set(|b| b.abs_mean, |b| b.abs_lower, |b| b.abs_upper, true),
        set(|b| b.deg_mean, |b| b.deg_lower, |b| b.deg_upper, false),
    ]
}

/// The impedance plot with `reference` behind (the band) and over (the
/// data) the model's curve, which is then named in the legend.
pub fn impedance_plot_with(
    points: &[Point],
    res: &[Resonance],
    reference: &ImpedanceReference,
) -> Plot {
    with_reference(impedance_plot(points, res), reference)
}

/// An impedance plot (magnitude over phase, the model's curve first) with
/// `reference` added: the band behind, the data over.
pub(crate) fn with_reference(mut plot: Plot, reference: &ImpedanceReference) -> Plot {
    if reference.band.is_none() && reference.data.is_none() {
        return plot;
    }
    if let Some(first) = plot.panels[0].series.first_mut() {
        first.label = "model".to_owned();
    }
    if let Some(axis) = reference.band {
        for (panel, band) in plot.panels.iter_mut().zip(band_series(axis)) {
            panel.series.splice(0..0, band);
        }
    }
    if let Some((name, data)) = reference.data {
        let abs = data
            .points
            .iter()
            .map(|d| [d.hz, d.impedance.norm()])
            .collect();
        let deg = data
            .points
            .iter()
            .map(|d| [d.hz, d.impedance.arg().to_degrees()])
            .collect();
        let colour = SERIES_COLOURS[3];
        plot.panels[0].series.push(Series {
            label: name.to_owned(),
            points: abs,
            color: colour,
            style: Style::Markers,
        });
        plot.panels[1].series.push(Series {
            label: String::new(),
            points: deg,
            color: colour,
            style: Style::Markers,
        });
    }
    plot
}

/// The apparent mass |M| (kg) over its phase.
pub fn apparent_mass_plot(points: &[Point], res: &[Resonance]) -> Plot {
    let traces = vec![Trace::of(
        "",
        points,
        |p| p.apparent_mass(),
        SERIES_COLOURS[1],
    )];
    frequency_plot(magnitude_phase("|M|, kg", traces), res)
}

/// Every moving coordinate's figure, then impedance, apparent mass,
/// transmissibility and damper power: see [`response_figures`].
pub(super) fn frequency_figures(
    pts: &[Point],
    res: &[Resonance],
    (set, reference, model): (&str, &ImpedanceReference, &Model),
    size: &PrintSize,
) -> Result<Vec<Figure>, FigureError> {
    let numbers: Vec<usize> = res.iter().map(|r| r.mode).collect();
    let stacked = size.taller(1.5);
    let mut out = Vec::new();
    for c in moving_coords(pts) {
        let stem = format!("bode-{}", crate::physics::model::coord::NAMES[c]);
        let caption = captions::bode(set, c, BAND_HZ, &numbers);
        let plot = bode_plot(pts, c, res);
        out.push(figure(FigureKind::Bode, stem, caption, &plot, stacked));
    }
    let band = match reference.band {
        Some(axis) => Some(compare(model, axis)?.magnitude_count()),
        None => None,
    };
    let data = reference.data.map(|(name, _)| name);
    let rest = [
        (
            FigureKind::Impedance,
            "impedance",
            captions::impedance_with(set, BAND_HZ, &numbers, band, data),
            impedance_plot_with(pts, res, reference),
            stacked,
        ),
        (
            FigureKind::ApparentMass,
            "apparent-mass",
            captions::apparent_mass(set, BAND_HZ, &numbers),
            apparent_mass_plot(pts, res),
            stacked,
        ),
        (
            FigureKind::Transmissibility,
            "transmissibility",
            captions::transmissibility(set, BAND_HZ, &numbers),
            transmissibility_plot(pts, res),
            *size,
        ),
        (
            FigureKind::DamperPower,
            "damper-power",
            captions::damper_power(set, BAND_HZ, &numbers),
            damper_power_plot(pts, PowerBasis::Acceleration, None, res),
            *size,
        ),
    ];
    for (kind, stem, caption, plot, size) in rest {
        out.push(figure(kind, stem.into(), caption, &plot, size));
    }
    Ok(out)
}

pub(crate) fn figure(
    kind: FigureKind,
    stem: String,
    caption: String,
    plot: &Plot,
    size: PrintSize,
) -> Figure {
    Figure {
        kind,
        stem,
        caption,
        size,
        scene: plot::build(plot, size.points()),
    }
}

/// Every frequency-response figure of `model`: a Bode plot per moving
/// coordinate (stems `bode-x1`, `bode-x2`, `bode-x3`, `bode-y3`,
/// `bode-theta3`; a coordinate that does not move, y3 at θ̃ = π/2, has
/// none), `impedance` (with the ISO 10068 zh band behind it),
/// `apparent-mass` (magnitude and phase panels, drawn 1.5 times `size`'s
/// height), `transmissibility` and `damper-power` (per unit handle
/// acceleration).
pub fn response_figures(
    model: &Model,
    modes: &Modes,
    set: &str,
    size: &PrintSize,
) -> Result<Vec<Figure>, FigureError> {
    let reference = ImpedanceReference {
        band: Some(Axis::Zh),
        data: None,
    };
    response_figures_with(model, modes, set, size, &reference)
}

/// [`response_figures`] with the impedance figure's band and data chosen.
pub fn response_figures_with(
    model: &Model,
    modes: &Modes,
    set: &str,
    size: &PrintSize,
    reference: &ImpedanceReference,
) -> Result<Vec<Figure>, FigureError> {
    let pts = response_points(model)?;
    frequency_figures(&pts, &resonances(modes), (set, reference, model), size)
}

/// |x1/x0|, |x2/x0|, |x3/x0| and the shoulder's two directions (those
/// that move), legend by segment.
pub fn transmissibility_plot(pts: &[Point], res: &[Resonance]) -> Plot {
    type Of = fn(&Point) -> f64;
    let all: [(&str, Of); 5] = [
        ("x1 palm", |p| p.h[0].norm()),
        ("x2 forearm", |p| p.h[1].norm()),
        ("x3 elbow", |p| p.h[2].norm()),
        ("shoulder x", |p| p.shoulder()[0].norm()),
        ("shoulder y", |p| p.shoulder()[1].norm()),
    ];
    let largest = pts.iter().map(|p| p.h[0].norm()).fold(0.0, f64::max);
    let series = all
        .iter()
        .enumerate()
        .filter(|(_, (_, f))| moves(pts, largest, f))
        .map(|(i, (name, f))| line(name, curve(pts, f), SERIES_COLOURS[i]))
        .collect();
    log_plot("transmissibility, m/m", series, res)
}

/// A frequency plot of one log-scaled panel.
pub(crate) fn log_plot(y_label: &str, series: Vec<Series>, res: &[Resonance]) -> Plot {
    let panel = Panel {
        y_label: y_label.to_owned(),
        y_log: true,
        series,
        ..Panel::default()
    };
    frequency_plot(vec![panel], res)
}

/// The y label of a power plot per unit amplitude of `basis`, or at the
/// handle displacement amplitude `amplitude_m`.
pub(crate) fn power_label(basis: PowerBasis, amplitude_m: Option<f64>) -> String {
    match (amplitude_m, basis) {
        (Some(a), _) => format!("power at {} mm handle amplitude, W", trimmed(a * 1e3, 6)),
        (None, PowerBasis::Acceleration) => "power per unit acceleration, W/(m/s²)²".to_owned(),
        (None, PowerBasis::Velocity) => "power per unit velocity, W/(m/s)²".to_owned(),
        (None, PowerBasis::Displacement) => "power per unit displacement, W/m²".to_owned(),
    }
}

/// Power per damper (those that work) and the total, per unit amplitude
/// of `basis`, or in W for a handle displacement amplitude `amplitude_m`
/// where given; legend by element name (c1 … ct3).
pub fn damper_power_plot(
    pts: &[Point],
    basis: PowerBasis,
    amplitude_m: Option<f64>,
    res: &[Resonance],
) -> Plot {
    let dampers = |p: &Point| match amplitude_m {
        Some(a) => p.damper_power_w(a),
        None => p.damper_power_per(basis),
    };
    let absorbed = |p: &Point| match amplitude_m {
        Some(a) => p.absorbed_power_w(a),
        None => p.absorbed_power_per(basis),
    };
    let total = pts.iter().map(absorbed).fold(0.0, f64::max);
    let mut series: Vec<Series> = (0..6)
        .filter(|&e| moves(pts, total, |p| dampers(p)[e]))
        .map(|e| {
            let name = ParamKey::DAMPINGS[e].name();
            line(name, curve(pts, |p| dampers(p)[e]), SERIES_COLOURS[e])
        })
        .collect();
    series.push(Series {
        style: Style::Dashed,
        ..line("total", curve(pts, absorbed), plot::INK)
    });
    let panel = Panel {
        y_label: power_label(basis, amplitude_m),
        y_log: true,
        series,
        ..Panel::default()
    };
    frequency_plot(vec![panel], res)
}
