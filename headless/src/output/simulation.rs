//! `simulate`: a run's summary (its displacements and energy account),
//! CSV and JSON.

use std::io::Write;

use anyhow::Result;
use handarm::physics::model::coord::NAMES;
use handarm::physics::simulate::{SimOptions, Trajectory};
use serde::Serialize;

use handarm::draw::number::{fixed, sci};

#[derive(Serialize)]
pub struct EnergyJson<'a> {
    kinetic: &'a [f64],
    potential: &'a [f64],
    dissipated: &'a [f64],
    input: &'a [f64],
}

impl<'a> EnergyJson<'a> {
    /// The account's four series.
    pub fn of(e: &'a handarm::physics::simulate::EnergyAccount) -> EnergyJson<'a> {
        EnergyJson {
            kinetic: &e.kinetic,
            potential: &e.potential,
            dissipated: &e.dissipated,
            input: &e.input,
        }
    }
}

#[derive(Serialize)]
pub struct TrajectoryJson<'a> {
    t: &'a [f64],
    q: &'a [[f64; 5]],
    qd: &'a [[f64; 5]],
    x0: &'a [f64],
    energy: EnergyJson<'a>,
}

impl<'a> TrajectoryJson<'a> {
    pub fn new(tr: &'a Trajectory) -> TrajectoryJson<'a> {
        TrajectoryJson {
            t: &tr.t,
            q: &tr.q,
            qd: &tr.qd,
            x0: &tr.x0,
            energy: EnergyJson::of(&tr.energy),
        }
    }
}

/// CSV of a trajectory: one row per sample.
pub fn trajectory_csv(out: &mut Vec<u8>, tr: &Trajectory) -> Result<()> {
    writeln!(
        out,
        "t_s,x0_m,x1_m,x2_m,x3_m,y3_m,theta3_rad,kinetic_j,potential_j,dissipated_j,input_j"
    )?;
    let e = &tr.energy;
    for i in 0..tr.t.len() {
        let q = tr.q[i];
        writeln!(
            out,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            tr.t[i],
            tr.x0[i],
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            e.kinetic[i],
            e.potential[i],
            e.dissipated[i],
            e.input[i]
        )?;
    }
    Ok(())
}

/// The readable summary of a simulation: peaks, the energy account, the
/// integrator's work.
pub fn trajectory_summary(
    out: &mut Vec<u8>,
    origin: &str,
    spec: &str,
    opts: &SimOptions,
    theta_eq: f64,
    tr: &Trajectory,
) -> Result<()> {
    let model = if opts.linear {
        "linearised"
    } else {
        "nonlinear"
    };
    writeln!(
        out,
        "handarm {model} simulation of {origin}: {spec}, {} s, {} samples at {} Hz\n",
        opts.duration_s,
        tr.t.len(),
        opts.sample_hz
    )?;
    writeln!(out, "Displacement from the reference configuration q_eq:")?;
    displacement_head(out, 8)?;
    let rest = [0.0, 0.0, 0.0, 0.0, theta_eq];
    for (i, name) in NAMES.iter().enumerate() {
        let moved: Vec<f64> = tr.q.iter().map(|q| q[i] - rest[i]).collect();
        let unit = if i == 4 { "rad" } else { "m" };
        displacement_row(out, 8, name, &moved, unit)?;
    }
    writeln!(
        out,
        "{:>8} (theta3 relative to theta_eq = {} rad)",
        "",
        fixed(theta_eq, 6)
    )?;
    energy_summary(out, &tr.t, &tr.energy, &tr.stats, opts)
}

/// The head of a simulation's displacement table, its names `width` wide.
pub fn displacement_head(out: &mut Vec<u8>, width: usize) -> Result<()> {
    writeln!(
        out,
        "{:>width$} {:>13} {:>13} {:>13}",
        "coord", "min", "max", "final"
    )?;
    Ok(())
}

/// One coordinate's row of that table: the least, greatest and last of its
/// displacements `moved` over the run.
pub fn displacement_row(
    out: &mut Vec<u8>,
    width: usize,
    name: &str,
    moved: &[f64],
    unit: &str,
) -> Result<()> {
    let min = moved.iter().copied().fold(f64::INFINITY, f64::min);
    let max = moved.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let last = moved.last().copied().unwrap_or(0.0);
    writeln!(
        out,
        "{name:>width$} {:>13} {:>13} {:>13}  {unit}",
        sci(min, 5),
        sci(max, 5),
        sci(last, 5)
    )?;
    Ok(())
}

/// The energy account and the integrator's work, closing a simulation's
/// summary.
pub fn energy_summary(
    out: &mut Vec<u8>,
    t: &[f64],
    e: &handarm::physics::simulate::EnergyAccount,
    stats: &handarm::physics::simulate::SolverStats,
    opts: &SimOptions,
) -> Result<()> {
    let n = t.len() - 1;
    writeln!(out, "\nEnergy at t = {} s (J):", t[n])?;
    let rows = [
        ("kinetic", e.kinetic[n]),
        ("potential", e.potential[n]),
        ("dissipated", e.dissipated[n]),
        ("handle work", e.input[n]),
        ("initial", e.kinetic[0] + e.potential[0]),
    ];
    for (name, joules) in rows {
        writeln!(out, "  {name:<12} {:>13}", sci(joules, 6))?;
    }
    let worst = (0..t.len())
        .map(|i| e.imbalance(i).abs())
        .fold(0.0, f64::max);
    writeln!(
        out,
        "  largest |T + V + E_diss - W_in - E_0| over the run: {}",
        sci(worst, 3)
    )?;
    writeln!(
        out,
        "\nIntegrator: {}, rtol {:e}: {} steps, {} rejected, {} evaluations",
        stats.method(),
        opts.rtol,
        stats.steps,
        stats.rejected,
        stats.evaluations
    )?;
    Ok(())
}
