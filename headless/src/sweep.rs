//! `handarm-headless sweep`: the modes as one parameter varies, each curve
//! following one physical mode by the mass-weighted MAC
//! ([`handarm::physics::sweep`]).

use std::f64::consts::TAU;
use std::io::Write;

use anyhow::{Result, anyhow};
use clap::Args;
use handarm::physics::network::Network;
use handarm::physics::params::readable_number;
use handarm::physics::sweep::{Sweep, SweepStep, sweep_modes, sweep_values};
use serde::Serialize;

use crate::output::write_json;
use handarm::draw::number::six_digits as value_text;
use handarm::draw::number::{Digits, cell, fixed, number};

/// Options of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The parameter to vary: on the seed arm theta_eq, m1, m2, m3, j3g, l,
    /// lg, k1, k2, k3, k4, k5, kt3, c1, c2, c3, c4, c5 or ct3 (the keys of
    /// a parameter file); on any model a key as `model show` writes it
    /// (BODY.mass, ELEMENT.k, ELEMENT.c, RIGID.mass, LINK.kt, …).
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value, in the parameter's SI unit (rad for theta_eq).
    #[arg(long, value_name = "A")]
    from: f64,
    /// Last value, in the same unit.
    #[arg(long, value_name = "B")]
    to: f64,
    /// Number of values, both ends included (2 to 100000).
    #[arg(long, value_name = "N")]
    points: usize,
    /// Space the values evenly in log instead (both ends > 0).
    #[arg(long)]
    log: bool,
    /// Write JSON (documented in docs/cli.md) instead of the tables.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Write CSV, one row per step, kind and curve, with a header.
    #[arg(long)]
    csv: bool,
    /// Also plot the frequencies against the parameter as a PNG (through
    /// the GPU renderer).
    #[arg(long, value_name = "FILE.png")]
    png: Option<std::path::PathBuf>,
    /// Size of the plot, WIDTHxHEIGHT px.
    #[arg(long, value_name = "WxH", default_value = "900x600", value_parser = crate::render::parse_size)]
    size: [u32; 2],
}

impl SweepArgs {
    /// Whether the sweep is also drawn (`--png`), through the GPU.
    pub fn draws(&self) -> bool {
        self.png.is_some()
    }
}

/// Runs `sweep` around the model `n` (named by `origin`), over one of its
/// keys.
pub fn run(args: SweepArgs, n: &Network, origin: &str, out: &mut Vec<u8>) -> Result<()> {
    let key = n.key(&args.param).ok_or_else(|| {
        let keys: Vec<String> = n.keys().into_iter().map(|k| n.key_name(k)).collect();
        let aliases = if n.as_seed().is_some() {
            " (or the seed arm's flat names m1 ... theta_eq)"
        } else {
            ""
        };
        anyhow!(
            "--param {}: {origin} has no such key; its keys are {}{aliases}",
            args.param,
            keys.join(", ")
        )
    })?;
    if let Some(p) = &args.png {
        crate::render::check_output_path("--png", p, "png")?;
    }
    let name = n.key_name(key);
    let values = sweep_values(&name, args.from, args.to, args.points, args.log)?;
    let sweep = sweep_modes(n, key, &values)?;
    if let Some(path) = &args.png {
        let plot = handarm::draw::figure::sweep_plot(&sweep, n)?;
        write_png(
            path,
            args.size,
            origin,
            &name,
            key.field.description(),
            plot,
        )?;
    }
    write(out, origin, &args, &sweep)
}

/// The sweep as the flags ask: JSON, CSV or the tables.
fn write(out: &mut Vec<u8>, origin: &str, args: &SweepArgs, sweep: &Sweep) -> Result<()> {
    if args.json {
        write_json(out, &SweepJson::new(sweep))
    } else if args.csv {
        csv(out, sweep)
    } else {
        table(out, origin, args, sweep)
    }
}

/// Writes a sweep's plot, titled with the key's name and description.
fn write_png(
    path: &std::path::Path,
    size: [u32; 2],
    origin: &str,
    name: &str,
    description: &str,
    mut plot: handarm::draw::figure::plot::Plot,
) -> Result<()> {
    plot.title = vec![format!(
        "handarm mode sweep of {origin}: {name} ({description}); curves follow one mode each by the mass-weighted MAC"
    )];
    let size_pt = [size[0] as f64 * 0.75, size[1] as f64 * 0.75];
    let scene = handarm::draw::figure::plot::build(&plot, size_pt);
    let gpu = handarm::draw::render::Gpu::headless()?;
    handarm::draw::export::movie::write_scene_png(&gpu, &scene, size, path)?;
    Ok(())
}

/// Mode numbers of each curve at a step, 1-based ("-" where none).
fn order_text(order: impl Iterator<Item = Option<usize>>) -> String {
    order
        .map(|o| o.map_or("-".to_owned(), |i| (i + 1).to_string()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The smallest MAC of a step's assignment ("-" at the first step).
fn min_mac(macs: &[Option<f64>]) -> String {
    let min = macs.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    if min.is_finite() {
        fixed(min, 4)
    } else {
        "-".to_owned()
    }
}

fn table(out: &mut Vec<u8>, origin: &str, args: &SweepArgs, sweep: &Sweep) -> Result<()> {
    let key = &sweep.key;
    let spacing = if args.log { "log" } else { "linear" };
    writeln!(
        out,
        "handarm mode sweep of {origin}: {} ({}) from {} to {}, {} values, {spacing} spacing",
        key.name,
        key.unit(),
        readable_number(args.from),
        readable_number(args.to),
        sweep.steps.len()
    )?;
    writeln!(
        out,
        "Each curve follows one mode from step to step by the mass-weighted MAC |a^H M b|^2 / (a^H M a  b^H M b)"
    )?;
    writeln!(
        out,
        "(optimal assignment); `order` gives each curve's mode number at that step, ascending in frequency.\n"
    )?;

    // The value column fits the key's name; the order column, mode numbers
    // of two digits.
    let kw = key.name.len().max(12);
    let n = sweep.undamped_curves();
    let undamped_orders: Vec<String> = sweep
        .steps
        .iter()
        .map(|s| order_text(s.undamped_order.iter().map(|&i| Some(i))))
        .collect();
    let width = undamped_orders
        .iter()
        .map(String::len)
        .fold(2 * n, usize::max);
    writeln!(out, "Undamped modes, f Hz per curve")?;
    write!(out, "{:>kw$}  {:<width$}", key.name, "order")?;
    for c in 0..n {
        write!(out, " {:>9}", format!("curve {}", c + 1))?;
    }
    writeln!(out, " {:>8}", "min MAC")?;
    for (step, order) in sweep.steps.iter().zip(&undamped_orders) {
        write!(out, "{:>kw$}  {order:<width$}", value_text(step.value))?;
        for c in 0..n {
            write!(
                out,
                " {}",
                cell(step.undamped(c).freq_hz, 9, Digits::Places(3))
            )?;
        }
        writeln!(out, " {:>8}", min_mac(&step.undamped_mac))?;
    }

    let n = sweep.damped_curves();
    writeln!(
        out,
        "\nDamped modes, f_n = |lambda|/2pi Hz and zeta = -sigma/|lambda| per curve (\"over\": overdamped, real lambda)"
    )?;
    let damped_orders: Vec<String> = sweep
        .steps
        .iter()
        .map(|s| order_text(s.damped_order.iter().copied()))
        .collect();
    let width = damped_orders
        .iter()
        .map(String::len)
        .fold(2 * n, usize::max);
    write!(out, "{:>kw$}  {:<width$}", key.name, "order")?;
    for c in 0..n {
        write!(out, " {:>16}", format!("curve {}", c + 1))?;
    }
    writeln!(out, " {:>8}", "min MAC")?;
    for (step, order) in sweep.steps.iter().zip(&damped_orders) {
        write!(out, "{:>kw$}  {order:<width$}", value_text(step.value))?;
        for c in 0..n {
            match step.damped(c) {
                Some(d) => {
                    let zeta = d
                        .zeta
                        .map_or("over".to_owned(), |z| number(z, 6, Digits::Places(4)));
                    write!(
                        out,
                        " {} {zeta:>6}",
                        cell(d.omega_n_rad_s / TAU, 9, Digits::Places(3))
                    )?;
                }
                None => write!(out, " {:>16}", "-")?,
            }
        }
        writeln!(out, " {:>8}", min_mac(&step.damped_mac))?;
    }
    Ok(())
}

fn csv(out: &mut Vec<u8>, sweep: &Sweep) -> Result<()> {
    writeln!(
        out,
        "step,{},kind,curve,mode,omega_rad_s,freq_hz,sigma_1_s,omega_d_rad_s,zeta,mac",
        sweep.key.name
    )?;
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
    for (s, step) in sweep.steps.iter().enumerate() {
        for c in 0..step.undamped_order.len() {
            let u = step.undamped(c);
            writeln!(
                out,
                "{},{:e},undamped,{},{},{:e},{:e},,,,{}",
                s + 1,
                step.value,
                c + 1,
                step.undamped_order[c] + 1,
                u.omega_rad_s,
                u.freq_hz,
                opt(step.undamped_mac[c])
            )?;
        }
        for c in 0..step.damped_order.len() {
            let (Some(d), Some(i)) = (step.damped(c), step.damped_order[c]) else {
                continue;
            };
            writeln!(
                out,
                "{},{:e},damped,{},{},{:e},{:e},{:e},{:e},{},{}",
                s + 1,
                step.value,
                c + 1,
                i + 1,
                d.omega_n_rad_s,
                d.omega_n_rad_s / TAU,
                d.lambda.re,
                d.lambda.im,
                opt(d.zeta),
                opt(step.damped_mac[c])
            )?;
        }
    }
    Ok(())
}

#[derive(Serialize)]
struct SweepJson {
    param: String,
    unit: &'static str,
    values: Vec<f64>,
    steps: Vec<StepJson>,
}

#[derive(Serialize)]
struct StepJson {
    value: f64,
    undamped: Vec<UndampedJson>,
    damped: Vec<Option<DampedJson>>,
}

#[derive(Serialize)]
struct UndampedJson {
    mode: usize,
    omega_rad_s: f64,
    freq_hz: f64,
    rigid_body: bool,
    mac: Option<f64>,
}

#[derive(Serialize)]
struct DampedJson {
    mode: usize,
    re: f64,
    im: f64,
    /// |λ|: the natural frequency of the damped mode (not the undamped ω).
    omega_n_rad_s: f64,
    /// |λ|/2π, Hz.
    freq_n_hz: f64,
    zeta: Option<f64>,
    overdamped: bool,
    mac: Option<f64>,
}

impl StepJson {
    fn new(step: &SweepStep) -> StepJson {
        StepJson {
            value: step.value,
            undamped: (0..step.undamped_order.len())
                .map(|c| {
                    let u = step.undamped(c);
                    UndampedJson {
                        mode: step.undamped_order[c] + 1,
                        omega_rad_s: u.omega_rad_s,
                        freq_hz: u.freq_hz,
                        rigid_body: u.rigid_body,
                        mac: step.undamped_mac[c],
                    }
                })
                .collect(),
            damped: (0..step.damped_order.len())
                .map(|c| {
                    let (d, i) = (step.damped(c)?, step.damped_order[c]?);
                    Some(DampedJson {
                        mode: i + 1,
                        re: d.lambda.re,
                        im: d.lambda.im,
                        omega_n_rad_s: d.omega_n_rad_s,
                        freq_n_hz: d.omega_n_rad_s / TAU,
                        zeta: d.zeta,
                        overdamped: d.overdamped,
                        mac: step.damped_mac[c],
                    })
                })
                .collect(),
        }
    }
}

impl SweepJson {
    fn new(sweep: &Sweep) -> SweepJson {
        SweepJson {
            param: sweep.key.name.to_owned(),
            unit: sweep.key.unit(),
            values: sweep.steps.iter().map(|s| s.value).collect(),
            steps: sweep.steps.iter().map(StepJson::new).collect(),
        }
    }
}
