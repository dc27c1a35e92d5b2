//! `handarm-headless check-linear`: the nonlinear arm released in one damped
//! mode, its measured decay rate and frequency against the eigenvalue
//! ([`handarm::physics::linearity`]).

use std::io::Write;

use anyhow::Result;
use clap::Args;
use handarm::physics::linearity::{CheckOptions, LinearityCheck, check_linearity};
use handarm::physics::network::Network;
use handarm::physics::network::linear::Linear;
use handarm::physics::params::readable_number;
use serde::Serialize;

use crate::output::write_json;
use handarm::draw::number::{Digits, cell, fixed, sci, six_digits};

/// Options of `check-linear`.
#[derive(Debug, Args)]
pub struct CheckLinearArgs {
    /// The damped mode, 1-based, in the order of `modes` (ascending |lambda|).
    #[arg(long, value_name = "N")]
    mode: usize,
    /// Largest displacement of any point of the arm at release, m.
    #[arg(long, value_name = "A")]
    amplitude: f64,
    /// Fit over at most this many damped periods (the window also ends
    /// where the mode has decayed by 4 nepers).
    #[arg(long, value_name = "P", default_value_t = 3.0)]
    periods: f64,
    /// Relative error tolerance of the integrator.
    #[arg(long, value_name = "TOL", default_value = "1e-10")]
    rtol: f64,
    /// Integrate the linearised equations instead: checks the method itself
    /// (the difference must then be at rounding level).
    #[arg(long)]
    linear: bool,
    /// Write JSON (documented in docs/cli.md) instead of the table.
    #[arg(long)]
    json: bool,
}

impl CheckLinearArgs {
    fn options(&self) -> CheckOptions {
        CheckOptions {
            periods: self.periods,
            rtol: self.rtol,
            linear: self.linear,
            ..CheckOptions::default()
        }
    }
}

/// Runs `check-linear` on a network: its link is the nonlinear element; a
/// network without one is linear, and is refused unless `--linear` asks
/// for the method's own check.
pub fn run(args: CheckLinearArgs, n: &Network, origin: &str, out: &mut Vec<u8>) -> Result<()> {
    if n.links().is_empty() && !args.linear {
        anyhow::bail!(
            "{origin} has no nonlinear element (no [[link]]): its equations are linear, so its free motion is its eigenvalues' exactly; `check-linear --linear` checks the integrator alone"
        );
    }
    let lin = Linear::new(n);
    let check = check_linearity(&lin, args.mode, args.amplitude, &args.options())?;
    write(args, origin, &check, out)
}

/// The check as JSON or the table.
fn write(
    args: CheckLinearArgs,
    origin: &str,
    check: &LinearityCheck,
    out: &mut Vec<u8>,
) -> Result<()> {
    if args.json {
        write_json(out, &CheckJson::new(check))
    } else {
        table(out, origin, check)
    }
}

fn table(out: &mut Vec<u8>, origin: &str, c: &LinearityCheck) -> Result<()> {
    let equations = if c.nonlinear {
        "nonlinear"
    } else {
        "linearised"
    };
    writeln!(
        out,
        "handarm linearity check of {origin}: damped mode {} released at {} m ({equations} equations)",
        c.mode,
        readable_number(c.amplitude_m)
    )?;
    writeln!(
        out,
        "q(0) = q_eq + a Re(psi), q'(0) = a Re(lambda psi), a so that the largest point displacement is {} m;",
        readable_number(c.amplitude_m)
    )?;
    let periods = if c.linear.omega_d_rad_s > 0.0 {
        format!(
            " ({} damped periods)",
            fixed(
                c.window_s * c.linear.omega_d_rad_s / std::f64::consts::TAU,
                2
            )
        )
    } else {
        String::new()
    };
    writeln!(
        out,
        "measured: least-squares lines through ln|z| and arg z, z = u^T A y / (u^T A u), over {} s{periods}, {} samples\n",
        six_digits(c.window_s),
        c.samples
    )?;
    writeln!(
        out,
        "{:<12} {:>14} {:>14} {:>13} {:>10}",
        "", "eigenvalue", "measured", "difference", "diff %"
    )?;
    let d = c.difference();
    let pct = c.difference_pct();
    // Tiny differences in exponent form, so that they do not read -0.0000.
    let pct_text = |p: Option<f64>| match p {
        None => format!("{:>10}", "-"),
        Some(p) => cell(p, 10, Digits::Places(4)),
    };
    let sig = |v: f64| cell(v, 14, Digits::Significant(6));
    let rows = [
        (
            "sigma 1/s",
            c.linear.sigma_1_s,
            c.measured.sigma_1_s,
            d.sigma_1_s,
            pct.sigma_1_s,
        ),
        (
            "w_d rad/s",
            c.linear.omega_d_rad_s,
            c.measured.omega_d_rad_s,
            d.omega_d_rad_s,
            pct.omega_d_rad_s,
        ),
        (
            "f_d Hz",
            c.linear.freq_d_hz,
            c.measured.freq_d_hz,
            c.measured.freq_d_hz - c.linear.freq_d_hz,
            pct.omega_d_rad_s,
        ),
        (
            "w_n rad/s",
            c.linear.omega_n_rad_s,
            c.measured.omega_n_rad_s,
            d.omega_n_rad_s,
            pct.omega_n_rad_s,
        ),
    ];
    for (name, lin, meas, diff, p) in rows {
        writeln!(
            out,
            "{name:<12} {} {} {:>13} {}",
            sig(lin),
            sig(meas),
            sci(diff, 4),
            pct_text(p)
        )?;
    }
    if let (Some(zl), Some(zm), Some(dz)) = (c.linear.zeta, c.measured.zeta, d.zeta) {
        writeln!(
            out,
            "{:<12} {} {} {:>13} {}",
            "zeta",
            sig(zl),
            sig(zm),
            sci(dz, 4),
            pct_text(pct.zeta)
        )?;
    }
    writeln!(
        out,
        "\n|lambda_measured - lambda| / |lambda| = {}; fit residuals (r.m.s.): ln|z| {}, arg z {} rad",
        sci(c.relative_distance(), 4),
        sci(c.fit_rms_ln_abs, 3),
        sci(c.fit_rms_arg_rad, 3)
    )?;
    Ok(())
}

#[derive(Serialize)]
struct CheckJson<'a> {
    #[serde(flatten)]
    check: &'a LinearityCheck,
    difference: handarm::physics::linearity::Difference,
    difference_pct: handarm::physics::linearity::DifferencePct,
    relative_distance: f64,
}

impl<'a> CheckJson<'a> {
    fn new(check: &'a LinearityCheck) -> CheckJson<'a> {
        CheckJson {
            check,
            difference: check.difference(),
            difference_pct: check.difference_pct(),
            relative_distance: check.relative_distance(),
        }
    }
}
