//! `simulate`'s summary parts (its displacements and energy account) and
//! the energy account's JSON.

use std::io::Write;

use anyhow::Result;
use handarm::physics::simulate::SimOptions;
use serde::Serialize;

use handarm::draw::number::sci;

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
