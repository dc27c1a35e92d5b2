//! `models`, `model show`, and `modes`, `frf` and `simulate` of every
//! model (the seed arm's as a network), as tables, JSON and CSV. The JSON
//! shapes are documented in docs/cli.md.

use std::collections::BTreeMap;
use std::io::Write;

use anyhow::Result;
use handarm::physics::modal::{Modes, network_modes};
use handarm::physics::network::Network;
use handarm::physics::network::builtin::{self, MODELS};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::{Frf, Harmonic, Point};
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::Serialize;

use crate::output::{
    DampedJson, EnergyJson, PowerSpec, SHAPE_FLOOR, UndampedJson, damped_table, displacement_head,
    displacement_row, energy_summary, mac_table, modes_json, undamped_row, write_json,
};
use handarm::draw::number::{Digits, cell, fixed, sci};
use handarm::physics::excitation::Excitation;
use handarm::physics::network::dynamics::{self, Trajectory};
use handarm::physics::simulate::SimOptions;

/// `models`: the built-in models and their presets.
pub fn models(out: &mut Vec<u8>, json: bool) -> Result<()> {
    if json {
        #[derive(Serialize)]
        struct ModelJson {
            name: &'static str,
            description: &'static str,
            presets: &'static [&'static str],
            coordinates: Vec<String>,
            groups: Vec<String>,
        }
        let list: Vec<ModelJson> = MODELS
            .iter()
            .map(|m| {
                let lin = Linear::new(&builtin::load(m.name)?.network(m.presets[0]));
                Ok(ModelJson {
                    name: m.name,
                    description: m.description,
                    presets: m.presets,
                    coordinates: lin.coordinates.iter().map(|c| c.name.clone()).collect(),
                    groups: lin.groups.clone(),
                })
            })
            .collect::<Result<_>>()?;
        return write_json(out, &list);
    }
    writeln!(
        out,
        "handarm built-in models (--model NAME or --preset PRESET):\n"
    )?;
    for m in &MODELS {
        let network = builtin::load(m.name)?.network(m.presets[0]);
        let lin = Linear::new(&network);
        writeln!(out, "{}: {}", m.name, m.description)?;
        writeln!(out, "  presets:     {}", m.presets.join(", "))?;
        let coords: Vec<&str> = lin.coordinates.iter().map(|c| c.name.as_str()).collect();
        writeln!(out, "  coordinates: {}", coords.join(", "))?;
        writeln!(out, "  groups:      {}\n", lin.groups.join(", "))?;
    }
    writeln!(
        out,
        "`model show NAME` prints one as a model file; `--model FILE` reads a file of your own."
    )?;
    Ok(())
}

/// The values of every key, by key name (sorted).
fn keys(network: &Network) -> BTreeMap<String, f64> {
    network
        .keys()
        .into_iter()
        .map(|k| (network.key_name(k), network.get(k)))
        .collect()
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

#[derive(Serialize)]
struct ModesJson {
    model: Option<String>,
    coordinates: Vec<String>,
    units: Vec<&'static str>,
    keys: BTreeMap<String, f64>,
    matrices: BTreeMap<&'static str, Vec<Vec<f64>>>,
    undamped: Vec<UndampedJson>,
    damped: Vec<DampedJson>,
    mac: Vec<Vec<f64>>,
}

/// `modes` of a network.
pub fn modes(out: &mut Vec<u8>, origin: &str, network: &Network, json: bool) -> Result<()> {
    let lin = Linear::new(network);
    let modes = network_modes(&lin)?;
    if json {
        let mac = modes.mac(&lin.m);
        let (undamped, damped) = modes_json(&modes);
        let value = ModesJson {
            model: network.name().map(str::to_owned),
            coordinates: lin.coordinates.iter().map(|c| c.name.clone()).collect(),
            units: lin.coordinates.iter().map(|c| c.unit).collect(),
            keys: keys(network),
            matrices: BTreeMap::from([
                ("m", rows(&lin.m)),
                ("c", rows(&lin.c)),
                ("k", rows(&lin.k)),
            ]),
            undamped,
            damped,
            mac: rows(&mac),
        };
        return write_json(out, &value);
    }
    modes_table(out, origin, &lin, &modes)
}

fn modes_table(out: &mut Vec<u8>, origin: &str, lin: &Linear, modes: &Modes) -> Result<()> {
    let names: Vec<&str> = lin.coordinates.iter().map(|c| c.name.as_str()).collect();
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0).max(9);
    let rest: Vec<String> = (lin.network.links().iter())
        .map(|l| {
            let deg = fixed(l.values.rest_angle.to_degrees(), 2);
            format!("; {} at rest angle {deg} deg", l.name)
        })
        .collect();
    writeln!(
        out,
        "handarm modes of {origin} ({} coordinates: {}{})\n",
        names.len(),
        names.join(", "),
        rest.concat()
    )?;
    writeln!(
        out,
        "Undamped modes: det(K - w^2 M) = 0; shapes mass-normalised (phi^T M phi = 1)"
    )?;
    let header: Vec<String> = names.iter().map(|n| format!("{n:>width$}")).collect();
    writeln!(
        out,
        "{:>4} {:>11} {:>10}  {}",
        "mode",
        "w rad/s",
        "f Hz",
        header.join(" ")
    )?;
    for (r, m) in modes.undamped.iter().enumerate() {
        undamped_row(out, r + 1, m, m.shape.as_slice(), width)?;
    }
    let units: Vec<&str> = lin.coordinates.iter().map(|c| c.unit).collect();
    writeln!(
        out,
        "{:>28}(per sqrt(kg); units {})\n",
        "",
        units.join(", ")
    )?;
    damped_table(out, &modes.damped)?;
    let w = width.max(15);
    writeln!(
        out,
        "\nDamped shapes, magnitude and phase in degrees (unit 2-norm, largest component real):"
    )?;
    let header: Vec<String> = names.iter().map(|n| format!("{n:>w$}")).collect();
    writeln!(out, "{:>4}  {}", "mode", header.join(" "))?;
    for (r, d) in modes.damped.iter().enumerate() {
        let floor = SHAPE_FLOOR * d.shape.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let cells: Vec<String> = d
            .shape
            .iter()
            .map(|z: &Complex64| {
                let text = if z.norm() <= floor {
                    "0".to_owned()
                } else {
                    format!(
                        "{} {:>6}",
                        cell(z.norm(), 8, Digits::Places(4)),
                        fixed(z.arg().to_degrees(), 1)
                    )
                };
                format!("{text:>w$}")
            })
            .collect();
        writeln!(out, "{:>4}  {}", r + 1, cells.join(" "))?;
    }
    mac_table(out, &modes.mac(&lin.m))
}

#[derive(Serialize)]
struct Series {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Series {
    fn of(points: &Frf, f: impl Fn(&Point) -> Complex64) -> Series {
        Series {
            re: points.points().map(|p| f(&p).re).collect(),
            im: points.points().map(|p| f(&p).im).collect(),
        }
    }
}

#[derive(Serialize)]
struct ShoulderJson {
    x: Series,
    y: Series,
}

#[derive(Serialize)]
struct PowerJson {
    elements: BTreeMap<String, Vec<f64>>,
    groups: BTreeMap<String, Vec<f64>>,
    total: Vec<f64>,
}

#[derive(Serialize)]
struct FrfJson {
    hz: Vec<f64>,
    power_basis: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude_m: Option<f64>,
    coordinates: Vec<String>,
    groups: Vec<String>,
    response: BTreeMap<String, Series>,
    /// Each link's shoulder (its far end) motion, x and y.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    shoulder: BTreeMap<String, ShoulderJson>,
    impedance: Series,
    apparent_mass: Series,
    impedance_share: BTreeMap<String, Series>,
    #[serde(skip_serializing_if = "Option::is_none")]
    power_w_per_ms2_sq: Option<PowerJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    power_w_per_ms_sq: Option<PowerJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    power_w: Option<PowerJson>,
}

/// Power per element and per group at each point.
fn power_tables(lin: &Linear, points: &Frf, spec: PowerSpec) -> PowerJson {
    let per_point: Vec<Vec<f64>> = points.points().map(|p| spec.elements(&p)).collect();
    let mut elements = BTreeMap::new();
    let mut groups: BTreeMap<String, Vec<f64>> = lin
        .groups
        .iter()
        .map(|g| (g.clone(), vec![0.0; points.len()]))
        .collect();
    for (i, s) in lin.stretches.iter().enumerate() {
        let column: Vec<f64> = per_point.iter().map(|row| row[i]).collect();
        if let Some(g) = groups.get_mut(&s.group) {
            for (acc, v) in g.iter_mut().zip(&column) {
                *acc += v;
            }
        }
        elements.insert(s.name.clone(), column);
    }
    PowerJson {
        elements,
        groups,
        total: per_point.iter().map(|row| row.iter().sum()).collect(),
    }
}

/// Which of `frf`'s formats to write.
pub enum FrfFormat {
    /// The readable table.
    Table,
    /// JSON.
    Json,
    /// CSV, one row per frequency.
    Csv,
}

/// `frf` of a network.
pub fn frf(
    out: &mut Vec<u8>,
    origin: &str,
    network: &Network,
    hz: &[f64],
    spec: PowerSpec,
    format: FrfFormat,
) -> Result<()> {
    let lin = Linear::new(network);
    let points = Harmonic::new(&lin).sweep(hz)?;
    match format {
        FrfFormat::Json => {
            let power = power_tables(&lin, &points, spec);
            let (basis, amplitude_m) = spec.basis();
            let (mut per_accel, mut per_velocity, mut watts) = (None, None, None);
            match (amplitude_m, basis) {
                (None, "accel") => per_accel = Some(power),
                (None, _) => per_velocity = Some(power),
                _ => watts = Some(power),
            }
            let value = FrfJson {
                hz: points.points().map(|p| p.hz).collect(),
                power_basis: basis,
                amplitude_m,
                coordinates: lin.coordinates.iter().map(|c| c.name.clone()).collect(),
                groups: lin.groups.clone(),
                response: lin
                    .coordinates
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (c.name.clone(), Series::of(&points, |p| p.h[i])))
                    .collect(),
                shoulder: (lin.shoulders().into_iter())
                    .map(|(name, [x, y])| {
                        let json = ShoulderJson {
                            x: Series::of(&points, |p| p.stretch(x)),
                            y: Series::of(&points, |p| p.stretch(y)),
                        };
                        (name.to_owned(), json)
                    })
                    .collect(),
                impedance: Series::of(&points, |p| p.impedance),
                apparent_mass: Series::of(&points, |p| p.apparent_mass()),
                impedance_share: lin
                    .groups
                    .iter()
                    .enumerate()
                    .map(|(g, name)| (name.clone(), Series::of(&points, |p| p.share[g])))
                    .collect(),
                power_w_per_ms2_sq: per_accel,
                power_w_per_ms_sq: per_velocity,
                power_w: watts,
            };
            write_json(out, &value)
        }
        FrfFormat::Csv => frf_csv(out, &lin, &points, spec),
        FrfFormat::Table => frf_table(out, origin, &lin, &points, spec),
    }
}

fn frf_csv(out: &mut Vec<u8>, lin: &Linear, points: &Frf, spec: PowerSpec) -> Result<()> {
    let mut header = vec!["hz".to_owned()];
    let shoulders = lin.shoulders();
    let complex = lin
        .coordinates
        .iter()
        .map(|c| c.name.clone())
        .chain(
            (shoulders.iter())
                .flat_map(|(l, _)| [format!("{l}.shoulder_x"), format!("{l}.shoulder_y")]),
        )
        .chain(["impedance_n_s_per_m".into(), "apparent_mass_kg".into()])
        .chain(lin.groups.iter().map(|g| format!("impedance_share_{g}")));
    for name in complex {
        header.push(format!("{name}_re"));
        header.push(format!("{name}_im"));
    }
    let unit = spec.key_unit();
    let power = power_tables(lin, points, spec);
    for name in power.elements.keys() {
        header.push(format!("power_{name}_{unit}"));
    }
    for name in power.groups.keys() {
        header.push(format!("power_group_{name}_{unit}"));
    }
    header.push(format!("power_total_{unit}"));
    writeln!(out, "{}", header.join(","))?;
    for (i, p) in points.points().enumerate() {
        let mut row = vec![p.hz];
        for z in
            p.h.iter()
                .copied()
                .chain(shoulders.iter().flat_map(|(_, s)| s.map(|i| p.stretch(i))))
                .chain([p.impedance, p.apparent_mass()])
                .chain(p.share.iter().copied())
        {
            row.push(z.re);
            row.push(z.im);
        }
        row.extend(power.elements.values().map(|v| v[i]));
        row.extend(power.groups.values().map(|v| v[i]));
        row.push(power.total[i]);
        let text: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        writeln!(out, "{}", text.join(","))?;
    }
    Ok(())
}

fn frf_table(
    out: &mut Vec<u8>,
    origin: &str,
    lin: &Linear,
    points: &Frf,
    spec: PowerSpec,
) -> Result<()> {
    writeln!(
        out,
        "handarm harmonic response of {origin}: |H| per unit handle displacement; {}",
        spec.describe()
    )?;
    let axis = lin
        .network
        .axis()
        .map_or("the model's axis".to_owned(), |a| a.name().to_owned());
    writeln!(
        out,
        "The handle moves along {axis}; the impedance's share through each group sums to Z.\n"
    )?;
    let names: Vec<&str> = lin.coordinates.iter().map(|c| c.name.as_str()).collect();
    let w = names.iter().map(|n| n.len() + 2).max().unwrap_or(0).max(8);
    // The groups that touch the handle (the others carry no share).
    let touching: Vec<usize> = (0..lin.groups.len())
        .filter(|&g| {
            lin.stretches
                .iter()
                .any(|s| s.handle != 0.0 && lin.group_index(&s.group) == g)
                || lin.rigid.iter().any(|(r, _)| lin.group_index(r) == g)
        })
        .collect();
    let gw = lin
        .groups
        .iter()
        .map(|g| g.len() + 8)
        .max()
        .unwrap_or(0)
        .max(12);
    let mut head = format!("{:>10}", "f Hz");
    let mut units = format!("{:>10}", "");
    for (n, c) in names.iter().zip(&lin.coordinates) {
        head += &format!(" {:>w$}", format!("|{n}|"));
        units += &format!(" {:>w$}", format!("{}/m", c.unit));
    }
    let shoulders = lin.shoulders();
    let sw = |l: &str| (l.len() + 11).max(10);
    for (l, _) in &shoulders {
        head += &format!(" {:>w$}", format!("|{l} shoulder|"), w = sw(l));
        units += &format!(" {:>w$}", "m/m", w = sw(l));
    }
    head += &format!(" {:>10} {:>7}", "|Z| N s/m", "arg Z");
    units += &format!(" {:>10} {:>7}", "", "");
    for g in touching.iter().map(|&g| &lin.groups[g]) {
        head += &format!(" {:>gw$}", format!("|Z_{g}|"));
        units += &format!(" {:>gw$}", "N s/m");
    }
    head += &format!(" {:>11}", "power");
    units += &format!(" {:>11}", spec.unit());
    writeln!(out, "{head}\n{units}")?;
    for p in points.points() {
        let mut line = cell(p.hz, 10, Digits::Places(3));
        // A coordinate that does not move (the seed's elbow y at
        // theta_eq = pi/2) shows rounding noise, ~1e-16 of the others:
        // a translation below 1e-12 of the row's largest prints as zero.
        let moves = |i: usize| lin.coordinates[i].unit == "m";
        let floor = 1e-12
            * (0..lin.dof())
                .filter(|&i| moves(i))
                .map(|i| p.h[i].norm())
                .fold(0.0, f64::max);
        for (i, h) in p.h.iter().enumerate() {
            let v = if moves(i) && h.norm() < floor {
                0.0
            } else {
                h.norm()
            };
            line += &format!(" {}", cell(v, w, Digits::Places(4)));
        }
        for (l, [x, y]) in &shoulders {
            let v = p.stretch(*x).norm().hypot(p.stretch(*y).norm());
            line += &format!(" {}", cell(v, sw(l), Digits::Places(4)));
        }
        line += &format!(
            " {} {:>6}°",
            cell(p.impedance.norm(), 10, Digits::Places(2)),
            fixed(p.impedance.arg().to_degrees(), 1)
        );
        for s in touching.iter().map(|&g| p.share[g]) {
            line += &format!(" {}", cell(s.norm(), gw, Digits::Places(2)));
        }
        let total: f64 = spec.elements(&p).iter().sum();
        line += &format!(" {:>11}", sci(total, 4));
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// `model show`: a model file, with a note of where it came from.
pub fn show(out: &mut Vec<u8>, text: &str) -> Result<()> {
    out.extend_from_slice(text.as_bytes());
    if !text.ends_with('\n') {
        out.push(b'\n');
    }
    Ok(())
}

#[derive(Serialize)]
struct TrajectoryJson<'a> {
    coordinates: &'a [String],
    t: &'a [f64],
    q: &'a [Vec<f64>],
    qd: &'a [Vec<f64>],
    x0: &'a [f64],
    energy: EnergyJson<'a>,
}

/// `simulate` of a network: the summary, JSON or CSV.
pub fn simulate(
    out: &mut Vec<u8>,
    (origin, spec): (&str, &str),
    network: &Network,
    opts: &SimOptions,
    format: FrfFormat,
) -> Result<()> {
    let lin = Linear::new(network);
    let excitation = Excitation::parse_for(spec, opts.duration_s, lin.dof())?;
    let tr = dynamics::simulate(&lin, &excitation, opts)?;
    match format {
        FrfFormat::Json => write_json(
            out,
            &TrajectoryJson {
                coordinates: &tr.coordinates,
                t: &tr.t,
                q: &tr.q,
                qd: &tr.qd,
                x0: &tr.x0,
                energy: EnergyJson::of(&tr.energy),
            },
        ),
        FrfFormat::Csv => trajectory_csv(out, &lin, &tr),
        FrfFormat::Table => trajectory_summary(out, (origin, spec), &lin, opts, &tr),
    }
}

fn trajectory_csv(out: &mut Vec<u8>, lin: &Linear, tr: &Trajectory) -> Result<()> {
    let mut header = vec!["t_s".to_owned(), "x0_m".to_owned()];
    for c in &lin.coordinates {
        header.push(format!("{}_{}", c.name, c.unit));
    }
    for e in ["kinetic_j", "potential_j", "dissipated_j", "input_j"] {
        header.push(e.to_owned());
    }
    writeln!(out, "{}", header.join(","))?;
    let e = &tr.energy;
    for i in 0..tr.t.len() {
        let row: Vec<String> = [tr.t[i], tr.x0[i]]
            .into_iter()
            .chain(tr.q[i].iter().copied())
            .chain([e.kinetic[i], e.potential[i], e.dissipated[i], e.input[i]])
            .map(|v| format!("{v:e}"))
            .collect();
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

fn trajectory_summary(
    out: &mut Vec<u8>,
    (origin, spec): (&str, &str),
    lin: &Linear,
    opts: &SimOptions,
    tr: &Trajectory,
) -> Result<()> {
    let kind = if opts.linear {
        "linearised"
    } else if lin.network.links().is_empty() {
        "linear (no link)"
    } else {
        "nonlinear"
    };
    writeln!(
        out,
        "handarm {kind} simulation of {origin}: {spec}, {} s, {} samples at {} Hz\n",
        opts.duration_s,
        tr.t.len(),
        opts.sample_hz
    )?;
    let w = lin
        .coordinates
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(0)
        .max(8);
    writeln!(out, "Displacement from the reference configuration:")?;
    displacement_head(out, w)?;
    // A link's θ relative to its rest angle.
    let rest: Vec<f64> = (0..lin.dof())
        .map(|i| {
            lin.network
                .links()
                .iter()
                .enumerate()
                .find(|(l, _)| i == lin.network.bodies().len() + 3 * l + 2)
                .map_or(0.0, |(_, l)| l.values.rest_angle)
        })
        .collect();
    for (i, c) in lin.coordinates.iter().enumerate() {
        let moved: Vec<f64> = tr.q.iter().map(|q| q[i] - rest[i]).collect();
        displacement_row(out, w, &c.name, &moved, c.unit)?;
    }
    for l in lin.network.links() {
        writeln!(
            out,
            "{:>w$} ({}.theta relative to its rest angle, {} rad)",
            "",
            l.name,
            fixed(l.values.rest_angle, 6)
        )?;
    }
    energy_summary(out, &tr.t, &tr.energy, &tr.stats, opts)
}
