//! The mode-sweep figure: each tracked mode's frequency and damping as one
//! key of a model varies.

use std::f64::consts::TAU;

use crate::draw::figure::captions;
use crate::draw::figure::plot::{
    self, LegendEntry, MARKER_GREY, Marker, Panel, Plot, SERIES_COLOURS, Series, Style,
};
use crate::draw::number::trimmed;
use crate::physics::network::Network;
use crate::physics::sweep::{Sweep, SweepStep};

use super::response::{figure, line};
use super::{Figure, FigureError, FigureKind, PrintSize};

/// Whether the sweep's values are evenly spaced in log rather than linearly.
pub(super) fn log_spaced_values(values: &[f64]) -> bool {
    if values.len() < 3 || values.iter().any(|v| *v <= 0.0) {
        return false;
    }
    let (a, b, c) = (values[0], values[1], values[2]);
    let linear = ((c - b) - (b - a)).abs() <= 1e-9 * (c - a).abs();
    !linear && ((c / b) - (b / a)).abs() <= 1e-9 * (c / a)
}

/// The mode-sweep figure of a sweep; `base` is the model it varied.
/// Stem `sweep-PART.FIELD`.
pub fn sweep_figure(
    sweep: &Sweep,
    base: &Network,
    set: &str,
    size: &PrintSize,
) -> Result<Figure, FigureError> {
    let key = &sweep.key;
    let current = base.get(key.key);
    let (from, to) = (
        sweep.steps.first().map_or(current, |s| s.value),
        sweep.steps.last().map_or(current, |s| s.value),
    );
    let words = (
        key.name.as_str(),
        key.key.field.description(),
        key.key.field.unit(),
    );
    Ok(figure(
        FigureKind::Sweep,
        format!("sweep-{}", key.name),
        captions::sweep(set, words, from, to, current),
        &sweep_plot(sweep, base)?,
        *size,
    ))
}

/// The mode-sweep plot of a sweep; `base` is the model it varied.
pub fn sweep_plot(sweep: &Sweep, base: &Network) -> Result<Plot, FigureError> {
    let pairing = sweep.damped_pairing(base)?;
    Ok(sweep_plot_of(sweep, base.get(sweep.key.key), &pairing))
}

/// The sweep plot of any model: `current` is the model's own value of the
/// key, `pairing` each damped curve's undamped twin.
pub(super) fn sweep_plot_of(sweep: &Sweep, current: f64, pairing: &[Option<usize>]) -> Plot {
    let key = &sweep.key;
    let colour = |c: usize| SERIES_COLOURS[c % SERIES_COLOURS.len()];
    let mut series = Vec::new();
    let numbers = numbers_at(sweep, current);
    for c in 0..sweep.undamped_curves() {
        // A curve follows one mode: its number at the set's own value, as
        // in the set's modes table.
        let label = format!("mode {}", numbers[c]);
        let pts = sweep.steps.iter().map(|s| [s.value, s.undamped(c).freq_hz]);
        series.push(line(&label, pts.collect(), colour(c)));
    }
    // A damped curve takes the colour of the undamped curve whose shape it
    // matches at the first step, so a colour is one physical mode.
    for c in 0..sweep.damped_curves() {
        let twin = pairing.get(c).copied().flatten();
        let f_n = |s: &SweepStep| s.damped(c).map_or(f64::NAN, |d| d.omega_n_rad_s / TAU);
        series.push(Series {
            label: String::new(),
            points: sweep.steps.iter().map(|s| [s.value, f_n(s)]).collect(),
            color: colour(twin.unwrap_or(sweep.undamped_curves() + c)),
            style: Style::Markers,
        });
    }
    let values: Vec<f64> = sweep.steps.iter().map(|s| s.value).collect();
    let ends = values.first().zip(values.last()).map(|(a, b)| [*a, *b]);
    Plot {
        x_label: format!("{}, {}", key.name, key.unit()),
        x_log: log_spaced_values(&values),
        // The swept range itself, not rounded out to ticks.
        x_range: ends,
        panels: vec![Panel {
            y_label: "natural frequency, Hz".to_owned(),
            y_log: true,
            series,
            ..Panel::default()
        }],
        markers: vec![Marker {
            x: current,
            label: format!("{} = {}", key.name, trimmed(current, 6)),
            color: MARKER_GREY,
        }],
        legend_extra: vec![
            LegendEntry {
                label: "undamped f".to_owned(),
                color: plot::INK,
                style: Style::Line,
            },
            LegendEntry {
                label: "damped f_n".to_owned(),
                color: plot::INK,
                style: Style::Markers,
            },
        ],
        ..Plot::default()
    }
}

/// The mode number of each undamped curve of `sweep` at the step nearest
/// `value`: 1 + the curves below it in frequency there.
pub(super) fn numbers_at(sweep: &Sweep, value: f64) -> Vec<usize> {
    let n = sweep.undamped_curves();
    let Some(step) = sweep
        .steps
        .iter()
        .min_by(|a, b| (a.value - value).abs().total_cmp(&(b.value - value).abs()))
    else {
        return (1..=n).collect();
    };
    let f: Vec<f64> = (0..n).map(|c| step.undamped(c).freq_hz).collect();
    (0..n)
        .map(|c| {
            1 + (0..n)
                .filter(|&d| f[d] < f[c] || (f[d] == f[c] && d < c))
                .count()
        })
        .collect()
}
