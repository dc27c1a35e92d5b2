//! Tables, JSON and CSV of the analyses. The JSON shapes are documented in
//! docs/cli.md; field names carry their units.

use std::f64::consts::TAU;
use std::io::Write;

use anyhow::Result;
use handarm::hav::exposure::DAMPER_NAMES;
use handarm::physics::modal::DampedMode;
use handarm::physics::model::coord::NAMES;
use handarm::physics::response::{Point, PowerBasis};
use handarm::physics::simulate::{SimOptions, Trajectory};
use handarm::{Linear, Modes, Params};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix5, OVector};
use num_complex::Complex64;
use serde::Serialize;

/// Writes `value` as compact JSON and a newline (pipe through `jq` to read it).
pub fn write_json(out: &mut Vec<u8>, value: &impl Serialize) -> Result<()> {
    serde_json::to_writer(&mut *out, value)?;
    out.push(b'\n');
    Ok(())
}

pub use handarm::draw::number::{
    Digits, cell, fixed, hours_minutes, number, places, sci, sig, six_digits,
};

fn rows(m: &Matrix5<f64>) -> Vec<[f64; 5]> {
    (0..5).map(|i| std::array::from_fn(|j| m[(i, j)])).collect()
}

#[derive(Serialize)]
pub struct ModesJson {
    params: Params,
    /// The coordinates, in the shapes' order.
    coordinates: [&'static str; 5],
    matrices: Matrices,
    undamped: Vec<UndampedJson>,
    damped: Vec<DampedJson>,
    /// MAC, rows undamped modes, columns damped entries.
    mac: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct Matrices {
    m: Vec<[f64; 5]>,
    c: Vec<[f64; 5]>,
    k: Vec<[f64; 5]>,
}

/// One undamped mode in `modes --json`, of the seed arm or a network.
#[derive(Serialize)]
pub struct UndampedJson {
    omega_rad_s: f64,
    freq_hz: f64,
    rigid_body: bool,
    shape: Vec<f64>,
}

/// One damped mode in `modes --json`, of the seed arm or a network.
#[derive(Serialize)]
pub struct DampedJson {
    re: f64,
    im: f64,
    /// σ = Re λ (the name of the figures' modes table).
    sigma_1_s: f64,
    /// ω_d = Im λ.
    omega_d_rad_s: f64,
    /// |λ|: the natural frequency of the damped mode (not the undamped ω).
    omega_n_rad_s: f64,
    zeta: Option<f64>,
    overdamped: bool,
    rigid_body: bool,
    shape_re: Vec<f64>,
    shape_im: Vec<f64>,
}

/// The modes of `modes --json` (shapes in the coordinates' order).
pub fn modes_json<D: Dim>(
    modes: &handarm::physics::modal::Modes<OVector<f64, D>, OVector<Complex64, D>>,
) -> (Vec<UndampedJson>, Vec<DampedJson>)
where
    DefaultAllocator: Allocator<D>,
{
    let undamped = (modes.undamped.iter())
        .map(|m| UndampedJson {
            omega_rad_s: m.omega_rad_s,
            freq_hz: m.freq_hz,
            rigid_body: m.rigid_body,
            shape: m.shape.iter().copied().collect(),
        })
        .collect();
    let damped = (modes.damped.iter())
        .map(|d| DampedJson {
            re: d.lambda.re,
            im: d.lambda.im,
            sigma_1_s: d.lambda.re,
            omega_d_rad_s: d.lambda.im,
            omega_n_rad_s: d.omega_n_rad_s,
            zeta: d.zeta,
            overdamped: d.overdamped,
            rigid_body: d.rigid_body,
            shape_re: d.shape.iter().map(|z| z.re).collect(),
            shape_im: d.shape.iter().map(|z| z.im).collect(),
        })
        .collect();
    (undamped, damped)
}

impl ModesJson {
    pub fn new(params: &Params, lin: &Linear, modes: &Modes) -> ModesJson {
        let mac = modes.mac(&lin.m);
        let (undamped, damped) = modes_json(modes);
        ModesJson {
            params: *params,
            coordinates: NAMES,
            matrices: Matrices {
                m: rows(&lin.m),
                c: rows(&lin.c),
                k: rows(&lin.k),
            },
            undamped,
            damped,
            mac: (0..mac.nrows())
                .map(|i| mac.row(i).iter().copied().collect())
                .collect(),
        }
    }
}

/// Shape components below this fraction of the shape's largest are shown
/// as 0 in the tables: at θ̃ = π/2, cos θ̃ is 6e-17 in f64, not 0, and
/// couples y3 by that much; the JSON keeps every value.
pub const SHAPE_FLOOR: f64 = 1e-14;

/// The readable modes report.
pub fn modes_table(
    out: &mut Vec<u8>,
    origin: &str,
    params: &Params,
    lin: &Linear,
    modes: &Modes,
) -> Result<()> {
    writeln!(
        out,
        "handarm modes of {origin} (upper arm at theta_eq = {} deg)\n",
        fixed(params.theta_eq.to_degrees(), 2)
    )?;
    undamped_table(out, modes)?;
    damped_table(out, &modes.damped)?;
    damped_shapes(out, modes)?;
    mac_table(out, lin, modes)
}

fn undamped_table(out: &mut Vec<u8>, modes: &Modes) -> Result<()> {
    writeln!(
        out,
        "Undamped modes: det(K - w^2 M) = 0; shapes mass-normalised (phi^T M phi = 1)"
    )?;
    writeln!(
        out,
        "{:>4} {:>11} {:>10}  {:>9} {:>9} {:>9} {:>9} {:>9}",
        "mode", "w rad/s", "f Hz", NAMES[0], NAMES[1], NAMES[2], NAMES[3], NAMES[4]
    )?;
    for (r, m) in modes.undamped.iter().enumerate() {
        let floor = SHAPE_FLOOR * m.shape.amax();
        let shape: Vec<String> = m
            .shape
            .iter()
            .map(|x| cell(if x.abs() < floor { 0.0 } else { *x }, 9, Digits::Places(4)))
            .collect();
        let note = if m.rigid_body { "  rigid-body" } else { "" };
        writeln!(
            out,
            "{:>4} {} {}  {}{note}",
            r + 1,
            cell(m.omega_rad_s, 11, Digits::Places(2)),
            cell(m.freq_hz, 10, Digits::Places(3)),
            shape.join(" ")
        )?;
    }
    writeln!(out, "{:>38}(x in m, theta3 in rad, per sqrt(kg))\n", "")?;

    Ok(())
}

/// The damped eigenvalues' table, of any model.
pub fn damped_table<S>(out: &mut Vec<u8>, damped: &[DampedMode<S>]) -> Result<()> {
    writeln!(
        out,
        "Damped modes: det(l^2 M + l C + K) = 0, l = sigma +- i w_d; w_n = |l| (natural frequency of the damped mode); zeta = -sigma/|l|"
    )?;
    writeln!(
        out,
        "{:>4} {:>11} {:>11} {:>11} {:>10} {:>8}",
        "mode", "sigma 1/s", "w_d rad/s", "w_n rad/s", "f_n Hz", "zeta"
    )?;
    for (r, d) in damped.iter().enumerate() {
        let zeta = match d.zeta {
            Some(z) => cell(z, 8, Digits::Places(4)),
            None if d.rigid_body => "rigid-body".to_owned(),
            None => "overdamped".to_owned(),
        };
        writeln!(
            out,
            "{:>4} {} {} {} {} {zeta}",
            r + 1,
            cell(d.lambda.re, 11, Digits::Places(2)),
            cell(d.lambda.im, 11, Digits::Places(2)),
            cell(d.omega_n_rad_s, 11, Digits::Places(2)),
            cell(d.omega_n_rad_s / TAU, 10, Digits::Places(3)),
        )?;
    }
    Ok(())
}

fn damped_shapes(out: &mut Vec<u8>, modes: &Modes) -> Result<()> {
    writeln!(
        out,
        "\nDamped shapes, magnitude and phase in degrees (unit 2-norm, largest component real):"
    )?;
    writeln!(
        out,
        "{:>4}  {:>15} {:>15} {:>15} {:>15} {:>15}",
        "mode", NAMES[0], NAMES[1], NAMES[2], NAMES[3], NAMES[4]
    )?;
    for (r, d) in modes.damped.iter().enumerate() {
        let floor = SHAPE_FLOOR * d.shape.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let cells: Vec<String> = d
            .shape
            .iter()
            .map(|z| {
                if z.norm() <= floor {
                    format!("{:>15}", "0")
                } else {
                    format!(
                        "{:>15}",
                        format!(
                            "{} {:>6}",
                            cell(z.norm(), 8, Digits::Places(4)),
                            fixed(z.arg().to_degrees(), 1)
                        )
                    )
                }
            })
            .collect();
        writeln!(out, "{:>4}  {}", r + 1, cells.join(" "))?;
    }
    Ok(())
}

fn mac_table(out: &mut Vec<u8>, lin: &Linear, modes: &Modes) -> Result<()> {
    let mac = modes.mac(&lin.m);
    writeln!(
        out,
        "\nMass-weighted MAC |phi^H M psi|^2 / ((phi^H M phi)(psi^H M psi)), undamped modes (rows) against damped modes (columns):"
    )?;
    write!(out, "{:>4}", "")?;
    for j in 0..mac.ncols() {
        write!(out, " {:>6}", j + 1)?;
    }
    writeln!(out)?;
    for i in 0..mac.nrows() {
        write!(out, "{:>4}", i + 1)?;
        for j in 0..mac.ncols() {
            write!(out, " {:>6}", fixed(mac[(i, j)], 3))?;
        }
        writeln!(out)?;
    }
    Ok(())
}

#[derive(Serialize)]
struct ComplexSeries {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl ComplexSeries {
    fn of(points: &[Point], f: impl Fn(&Point) -> num_complex::Complex64) -> ComplexSeries {
        ComplexSeries {
            re: points.iter().map(|p| f(p).re).collect(),
            im: points.iter().map(|p| f(p).im).collect(),
        }
    }
}

#[derive(Serialize)]
struct Response {
    x1: ComplexSeries,
    x2: ComplexSeries,
    x3: ComplexSeries,
    y3: ComplexSeries,
    theta3: ComplexSeries,
}

#[derive(Serialize)]
struct Shoulder {
    x: ComplexSeries,
    y: ComplexSeries,
}

#[derive(Serialize)]
struct Power {
    c1: Vec<f64>,
    c2: Vec<f64>,
    c3: Vec<f64>,
    c4: Vec<f64>,
    c5: Vec<f64>,
    ct3: Vec<f64>,
    total: Vec<f64>,
    /// Per group of the seed arm as a network (`Network::seed`): palm
    /// (c1, c2), forearm (c3), upper-arm (c4, c5, ct3).
    groups: SeedGroups,
}

#[derive(Serialize)]
struct SeedGroups {
    palm: Vec<f64>,
    forearm: Vec<f64>,
    #[serde(rename = "upper-arm")]
    upper_arm: Vec<f64>,
}

/// The seed arm's impedance share: only the palm touches the handle.
#[derive(Serialize)]
struct SeedShare {
    palm: ComplexSeries,
}

/// What `frf`'s damper power is reckoned per: a unit handle acceleration
/// or velocity amplitude, or a given displacement amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerSpec {
    basis: PowerBasis,
    /// The displacement amplitude, m, for [`PowerBasis::Displacement`].
    amplitude_m: Option<f64>,
}

impl PowerSpec {
    /// Power per unit amplitude of `basis` (acceleration or velocity).
    pub fn per_unit(basis: PowerBasis) -> PowerSpec {
        PowerSpec {
            basis,
            amplitude_m: None,
        }
    }

    /// Power for a handle displacement amplitude of `amplitude_m`, W.
    pub fn for_displacement(amplitude_m: f64) -> PowerSpec {
        PowerSpec {
            basis: PowerBasis::Displacement,
            amplitude_m: Some(amplitude_m),
        }
    }

    /// The power in each damper at `p`.
    fn dampers(&self, p: &Point) -> [f64; 6] {
        match self.amplitude_m {
            Some(a) => p.damper_power_w(a),
            None => p.damper_power_per(self.basis),
        }
    }

    /// The power in each element of a network's point.
    pub fn elements(&self, p: &handarm::physics::network::response::NetPoint) -> Vec<f64> {
        match self.amplitude_m {
            Some(a) => p.element_power_w(a),
            None => p.element_power_per(self.basis),
        }
    }

    /// `accel`, `velocity` or `displacement`, and the displacement amplitude.
    pub fn basis(&self) -> (&'static str, Option<f64>) {
        (self.basis.name(), self.amplitude_m)
    }

    /// The unit of the figures, plain ASCII.
    pub fn unit(&self) -> &'static str {
        match self.amplitude_m {
            Some(_) => "W",
            None => self.basis.unit(),
        }
    }

    /// The unit as JSON and CSV names write it.
    pub fn key_unit(&self) -> &'static str {
        match (self.amplitude_m, self.basis) {
            (Some(_), _) => "w",
            (None, PowerBasis::Acceleration) => "w_per_ms2_sq",
            (None, PowerBasis::Velocity) => "w_per_ms_sq",
            (None, PowerBasis::Displacement) => "w_per_m_sq",
        }
    }

    /// What the figures are, for a table's heading.
    pub fn describe(&self) -> String {
        match self.amplitude_m {
            Some(a) => format!("power in W for a handle displacement amplitude of {a} m"),
            None => format!(
                "power in {} per unit handle {} amplitude",
                self.basis.unit(),
                self.basis.quantity()
            ),
        }
    }
}

#[derive(Serialize)]
pub struct FrfJson {
    hz: Vec<f64>,
    /// `accel`, `velocity` or `displacement`.
    power_basis: &'static str,
    /// The displacement amplitude of `power_w` (displacement basis only).
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude_m: Option<f64>,
    response: Response,
    shoulder: Shoulder,
    impedance: ComplexSeries,
    apparent_mass: ComplexSeries,
    /// The impedance's share per group (the seed arm's palm carries all).
    impedance_share: SeedShare,
    /// Power per unit handle acceleration amplitude, W/(m/s²)².
    #[serde(skip_serializing_if = "Option::is_none")]
    power_w_per_ms2_sq: Option<Power>,
    /// Power per unit handle velocity amplitude, W/(m/s)².
    #[serde(skip_serializing_if = "Option::is_none")]
    power_w_per_ms_sq: Option<Power>,
    /// Power for the displacement amplitude `amplitude_m`, W.
    #[serde(skip_serializing_if = "Option::is_none")]
    power_w: Option<Power>,
}

impl FrfJson {
    pub fn new(points: &[Point], spec: PowerSpec) -> FrfJson {
        let h = |i: usize| ComplexSeries::of(points, |p| p.h[i]);
        let power: Vec<[f64; 6]> = points.iter().map(|p| spec.dampers(p)).collect();
        let col = |i: usize| power.iter().map(|p| p[i]).collect();
        let power = Power {
            c1: col(0),
            c2: col(1),
            c3: col(2),
            c4: col(3),
            c5: col(4),
            ct3: col(5),
            total: power.iter().map(|p| p.iter().sum()).collect(),
            groups: SeedGroups {
                palm: power.iter().map(|p| p[0] + p[1]).collect(),
                forearm: col(2),
                upper_arm: power.iter().map(|p| p[3] + p[4] + p[5]).collect(),
            },
        };
        let (mut per_accel, mut per_velocity, mut watts) = (None, None, None);
        match (spec.amplitude_m, spec.basis) {
            (None, PowerBasis::Acceleration) => per_accel = Some(power),
            (None, PowerBasis::Velocity) => per_velocity = Some(power),
            _ => watts = Some(power),
        }
        FrfJson {
            hz: points.iter().map(|p| p.hz).collect(),
            power_basis: spec.basis.name(),
            amplitude_m: spec.amplitude_m,
            response: Response {
                x1: h(0),
                x2: h(1),
                x3: h(2),
                y3: h(3),
                theta3: h(4),
            },
            shoulder: Shoulder {
                x: ComplexSeries::of(points, |p| p.shoulder()[0]),
                y: ComplexSeries::of(points, |p| p.shoulder()[1]),
            },
            impedance: ComplexSeries::of(points, |p| p.impedance),
            apparent_mass: ComplexSeries::of(points, Point::apparent_mass),
            impedance_share: SeedShare {
                palm: ComplexSeries::of(points, |p| p.impedance),
            },
            power_w_per_ms2_sq: per_accel,
            power_w_per_ms_sq: per_velocity,
            power_w: watts,
        }
    }
}

/// CSV of the frequency response: one row per frequency.
pub fn frf_csv(out: &mut Vec<u8>, points: &[Point], power: PowerSpec) -> Result<()> {
    let mut header = vec!["hz".to_owned()];
    for name in NAMES {
        header.push(format!("{name}_re"));
        header.push(format!("{name}_im"));
    }
    for name in [
        "shoulder_x",
        "shoulder_y",
        "impedance_n_s_per_m",
        "apparent_mass_kg",
    ] {
        header.push(format!("{name}_re"));
        header.push(format!("{name}_im"));
    }
    let unit = power.key_unit();
    for name in DAMPER_NAMES {
        header.push(format!("power_{name}_{unit}"));
    }
    header.push(format!("power_total_{unit}"));
    writeln!(out, "{}", header.join(","))?;
    for p in points {
        let mut row = vec![p.hz];
        for z in
            p.h.iter()
                .chain(&p.shoulder())
                .copied()
                .chain([p.impedance, p.apparent_mass()])
        {
            row.push(z.re);
            row.push(z.im);
        }
        let dampers = power.dampers(p);
        row.extend(dampers);
        row.push(dampers.iter().sum());
        let text: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        writeln!(out, "{}", text.join(","))?;
    }
    Ok(())
}

/// The readable frequency-response table: magnitudes and the impedance.
pub fn frf_table(
    out: &mut Vec<u8>,
    origin: &str,
    points: &[Point],
    power: PowerSpec,
) -> Result<()> {
    writeln!(
        out,
        "handarm harmonic response of {origin}: |H| per unit handle displacement; {}",
        power.describe()
    )?;
    writeln!(
        out,
        "The model's x, along the forearm, is ISO 5349-1's z_h axis in the standard posture; the handle moves along it.\n"
    )?;
    writeln!(
        out,
        "{:>10} {:>8} {:>8} {:>8} {:>8} {:>9} {:>10} {:>10} {:>7} {:>11}",
        "f Hz",
        "|x1|",
        "|x2|",
        "|x3|",
        "|y3|",
        "|theta3|",
        "|shoulder|",
        "|Z| N s/m",
        "arg Z",
        "power"
    )?;
    writeln!(
        out,
        "{:>10} {:>8} {:>8} {:>8} {:>8} {:>9} {:>10} {:>10} {:>7} {:>11}",
        "",
        "m/m",
        "m/m",
        "m/m",
        "m/m",
        "rad/m",
        "m/m",
        "",
        "",
        power.unit()
    )?;
    for p in points {
        let shoulder = {
            let [sx, sy] = p.shoulder();
            sx.norm().hypot(sy.norm())
        };
        // A coordinate that does not move (y3 at theta_eq = pi/2) shows
        // rounding noise, ~1e-16 of the others: print it as zero.
        let floor = 1e-12 * (0..4).map(|i| p.h[i].norm()).fold(0.0, f64::max);
        let h = |i: usize| {
            let v = p.h[i].norm();
            if i < 4 && v < floor { 0.0 } else { v }
        };
        let total: f64 = power.dampers(p).iter().sum();
        writeln!(
            out,
            "{} {} {} {} {} {} {} {} {:>6}° {:>11}",
            cell(p.hz, 10, Digits::Places(3)),
            cell(h(0), 8, Digits::Places(4)),
            cell(h(1), 8, Digits::Places(4)),
            cell(h(2), 8, Digits::Places(4)),
            cell(h(3), 8, Digits::Places(4)),
            cell(h(4), 9, Digits::Places(4)),
            cell(shoulder, 10, Digits::Places(4)),
            cell(p.impedance.norm(), 10, Digits::Places(2)),
            fixed(p.impedance.arg().to_degrees(), 1),
            sci(total, 4)
        )?;
    }
    Ok(())
}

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
