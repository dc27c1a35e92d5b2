//! A run's figures: q(t) and the energy account.

use crate::draw::figure::captions::{self};
use crate::draw::figure::plot::{self, Panel, Plot, SERIES_COLOURS};
use crate::physics::simulate::EnergyAccount;

use super::model::trajectory_plot;
use super::response::{figure, line};
use super::{Figure, FigureKind, PrintSize};
use crate::physics::network::dynamics::Trajectory;
use crate::physics::network::linear::Linear;

/// The energy account of a run: T, V, dissipated and handle work over
/// the balance error, J, from its sample times and energy account.
pub fn energy_account_plot(t: &[f64], e: &EnergyAccount) -> Plot {
    let at = |v: &[f64]| -> Vec<[f64; 2]> { t.iter().zip(v).map(|(&t, &y)| [t, y]).collect() };
    let balance = (0..t.len()).map(|i| [t[i], e.imbalance(i)]).collect();
    Plot {
        x_label: "time, s".to_owned(),
        panels: vec![
            Panel {
                y_label: "energy, J".to_owned(),
                series: vec![
                    line("kinetic T", at(&e.kinetic), SERIES_COLOURS[0]),
                    line("potential V", at(&e.potential), SERIES_COLOURS[1]),
                    line("dissipated", at(&e.dissipated), SERIES_COLOURS[2]),
                    line("handle work", at(&e.input), SERIES_COLOURS[3]),
                ],
                ..Panel::default()
            },
            Panel {
                y_label: "balance error T + V + E_diss − W − E0, J".to_owned(),
                series: vec![line("", balance, plot::INK)],
                ..Panel::default()
            },
        ],
        ..Plot::default()
    }
}

/// A simulated run's figures: `trajectory` ([`trajectory_plot`]) and
/// `energy` ([`energy_account_plot`]), both 1.5 times `size`'s height.
/// `excitation` gives the run's handle motion in words.
pub fn trajectory_figures(
    lin: &Linear,
    traj: &Trajectory,
    set: &str,
    excitation: &str,
    size: &PrintSize,
) -> Vec<Figure> {
    let stacked = size.taller(1.5);
    let q = trajectory_plot(lin, traj);
    let angles = q.panels.len() > 1;
    vec![
        figure(
            FigureKind::Trajectory,
            "trajectory".into(),
            captions::trajectory(set, excitation, angles),
            &q,
            stacked,
        ),
        figure(
            FigureKind::Energy,
            "energy".into(),
            captions::energy(set, excitation),
            &energy_account_plot(&traj.t, &traj.energy),
            stacked,
        ),
    ]
}
