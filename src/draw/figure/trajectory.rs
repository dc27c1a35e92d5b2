//! A run's figures: q(t) and the energy account.

use crate::draw::figure::captions::{self, COORD_SYMBOLS};
use crate::draw::figure::plot::{self, Panel, Plot, SERIES_COLOURS};
use crate::physics::params::Params;
use crate::physics::simulate::{EnergyAccount, Trajectory};

use super::net::net_trajectory_plot;
use super::response::{figure, line};
use super::{Figure, FigureKind, PrintSize};
use crate::physics::network::dynamics::NetTrajectory;
use crate::physics::network::linear::NetLinear;

/// q(t) of a run: x0 and the moving ones of x1, x2, x3, y3 in mm, over
/// θ3 − θ̃ in mrad (`params` gives θ̃).
pub fn trajectory_plot(traj: &Trajectory, params: &Params) -> Plot {
    let t = &traj.t;
    let of = |f: &dyn Fn(usize) -> f64| -> Vec<[f64; 2]> {
        (0..t.len()).map(|i| [t[i], f(i)]).collect()
    };
    let mut q_series = vec![line("x0 handle", of(&|i| traj.x0[i] * 1e3), plot::INK)];
    let peak = |c: usize| traj.q.iter().map(|q| q[c].abs()).fold(0.0, f64::max);
    let largest = (0..4).map(peak).fold(0.0, f64::max);
    // A coordinate that does not move (y3 at θ̃ = π/2) is left out.
    for c in (0..4).filter(|&c| peak(c) > 1e-9 * largest) {
        let name = format!(
            "{} {}",
            COORD_SYMBOLS[c],
            ["palm", "forearm", "elbow", "elbow"][c]
        );
        q_series.push(line(&name, of(&|i| traj.q[i][c] * 1e3), SERIES_COLOURS[c]));
    }
    let theta = of(&|i| (traj.q[i][4] - params.theta_eq) * 1e3);
    Plot {
        x_label: "time, s".to_owned(),
        panels: vec![
            Panel {
                y_label: "displacement, mm".to_owned(),
                series: q_series,
                ..Panel::default()
            },
            Panel {
                y_label: "θ3 − θ̃, mrad".to_owned(),
                series: vec![line("", theta, SERIES_COLOURS[4])],
                ..Panel::default()
            },
        ],
        ..Plot::default()
    }
}

/// The energy account of a run: T, V, dissipated and handle work over
/// the balance error, J.
pub fn energy_plot(traj: &Trajectory) -> Plot {
    energy_account_plot(&traj.t, &traj.energy)
}

/// [`energy_plot`] of any run: its sample times and energy account.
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

/// A simulated run's figures: `trajectory` ([`net_trajectory_plot`]) and
/// `energy` ([`energy_account_plot`]), both 1.5 times `size`'s height.
/// `excitation` gives the run's handle motion in words.
pub fn trajectory_figures(
    lin: &NetLinear,
    traj: &NetTrajectory,
    set: &str,
    excitation: &str,
    size: &PrintSize,
) -> Vec<Figure> {
    let stacked = size.taller(1.5);
    vec![
        figure(
            FigureKind::Trajectory,
            "trajectory".into(),
            captions::trajectory(set, excitation),
            &net_trajectory_plot(lin, traj),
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
