//! The frequency-response figures' parts: resonances and their markers,
//! the curves of a response over frequency, magnitude-and-phase panels,
//! the ISO 10068 band and measured data behind and over an impedance
//! plot ([`super::model`] draws the figures of a model from them).

use std::f64::consts::TAU;

use num_complex::Complex64;

use crate::draw::figure::plot::{
    self, MARKER_GREY, Marker, Panel, Plot, SERIES_COLOURS, Series, Style,
};
use crate::draw::number::trimmed;
use crate::draw::scene::Rgba;
use crate::hav::iso10068::{Axis, Band, reference};
use crate::physics::measured::DrivingPointData;
use crate::physics::modal::Modes;
use crate::physics::network::response::{Frf, Point};
use crate::physics::response::PowerBasis;

use super::{BAND_HZ, Figure, FigureKind, PrintSize};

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
pub(super) fn unwrapped_deg(points: &Frf, f: impl Fn(&Point) -> f64) -> Vec<[f64; 2]> {
    let mut prev: Option<f64> = None;
    points
        .points()
        .map(|p| {
            let mut a = f(&p).to_degrees();
            if let Some(q) = prev {
                a -= 360.0 * ((a - q) / 360.0).round();
            }
            prev = Some(a);
            [p.hz, a]
        })
        .collect()
}

pub(crate) fn curve(points: &Frf, f: impl Fn(&Point) -> f64) -> Vec<[f64; 2]> {
    points.points().map(|p| [p.hz, f(&p)]).collect()
}

/// Whether a response `f` is more than rounding noise beside `largest`
/// (y3 at θ̃ = π/2, c5's power there).
pub(crate) fn moves<T>(
    values: impl Iterator<Item = T>,
    largest: f64,
    f: impl Fn(T) -> f64,
) -> bool {
    let peak = values.map(f).fold(0.0, f64::max);
    peak > 1e-9 * largest.max(f64::MIN_POSITIVE)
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
    pub(crate) fn of(
        name: &str,
        points: &Frf,
        f: impl Fn(&Point) -> Complex64,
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
