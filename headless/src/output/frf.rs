//! `frf`: the harmonic response as a table, CSV and JSON, and the power
//! columns every response table shares.

use std::io::Write;

use anyhow::Result;
use handarm::hav::exposure::DAMPER_NAMES;
use handarm::physics::model::coord::NAMES;
use handarm::physics::response::{Point, PowerBasis};
use serde::Serialize;

use handarm::draw::number::{Digits, cell, fixed, sci};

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
