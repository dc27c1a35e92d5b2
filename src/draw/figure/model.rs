//! The frequency-domain figures of any network
//! ([`crate::physics::network`]), as [`crate::draw::figure`] draws the
//! seed arm's: a Bode plot per moving coordinate, the impedance (with the
//! ISO 10068 band of the model's axis and measured data), the impedance
//! carried by each group, the apparent mass, the transmissibility to each
//! body, the power per damper and the power per group. Same band, grid,
//! resonance markers and printed sizes; the captions come from
//! [`captions`].
//!
//! The mode stills and strobes of a network are drawn as the seed arm's,
//! on the layout of [`crate::draw::scene::layout`].

use crate::draw::figure::captions;
use crate::draw::figure::plot::{self, Panel, Plot, SERIES_COLOURS, Series, Style};
use crate::draw::figure::{
    BAND_HZ, Figure, FigureError, FigureKind, ImpedanceReference, PrintSize, RESPONSE_POINTS,
    Resonance, Trace, curve, figure, frequency_plot, line, log_plot, magnitude_phase, moves,
    resonances, with_reference,
};
use crate::draw::figure::{MODE_PEAK_DRAWN_M, STROBE_PHASES, power_label, print_scene};
use crate::draw::scene::animate::{ModeAnimation, ModeMotion, UNIT_PEAK_M};
use crate::draw::scene::drawing::ModelDrawing;
use crate::draw::scene::layout::Pose;
use crate::draw::scene::shown::{second_extreme, strobe_overlays};
use crate::hav::iso10068::compare;
use crate::physics::modal::{DampedMode, Modes, UndampedMode};
use crate::physics::network::dynamics::Trajectory;
use crate::physics::network::linear::Linear;
use crate::physics::network::response::{Frf, Harmonic, Point};
use crate::physics::response::{PowerBasis, log_spaced};
use crate::physics::sweep::best_assignment;
use nalgebra::DVector;
use num_complex::Complex64;

/// The harmonic response of `lin` on the figures' grid ([`BAND_HZ`],
/// [`RESPONSE_POINTS`]); a point exactly on an undamped resonance (a
/// singular system) is skipped.
pub fn response_points(lin: &Linear) -> Result<Frf, FigureError> {
    let hz = log_spaced(BAND_HZ[0], BAND_HZ[1], RESPONSE_POINTS)?;
    Ok(Harmonic::new(lin).sweep_regular(&hz))
}

fn colour(i: usize) -> crate::draw::scene::Rgba {
    SERIES_COLOURS[i % SERIES_COLOURS.len()]
}

/// The coordinates that move more than rounding noise beside the largest
/// of their unit (a coordinate no element reaches at this posture has no
/// figure).
pub fn moving_coords(lin: &Linear, pts: &Frf) -> Vec<usize> {
    let peak = |c: usize| pts.points().map(|p| p.h[c].norm()).fold(0.0, f64::max);
    let largest = |unit: &str| {
        (0..lin.dof())
            .filter(|&c| lin.coordinates[c].unit == unit)
            .map(peak)
            .fold(0.0, f64::max)
    };
    (0..lin.dof())
        .filter(|&c| {
            moves(pts.points(), largest(lin.coordinates[c].unit), |p| {
                p.h[c].norm()
            })
        })
        .collect()
}

/// The unit of coordinate `c`'s response per handle displacement.
pub fn ratio_unit(lin: &Linear, c: usize) -> &'static str {
    if lin.coordinates[c].unit == "rad" {
        "rad/m"
    } else {
        "m/m"
    }
}

/// q(t) of a network's run: x0 and every moving displacement coordinate
/// in mm over the links' θ − θ̃ in mrad (the second panel only with a
/// link).
pub fn trajectory_plot(lin: &Linear, traj: &Trajectory) -> Plot {
    let t = &traj.t;
    let of = |f: &dyn Fn(usize) -> f64| -> Vec<[f64; 2]> {
        (0..t.len()).map(|i| [t[i], f(i)]).collect()
    };
    let rests = lin.rest_angles();
    let rest = |c: usize| rests.iter().find(|r| r.0 == c).map_or(0.0, |r| r.1);
    let peak = |c: usize| {
        traj.q
            .iter()
            .map(|q| (q[c] - rest(c)).abs())
            .fold(0.0, f64::max)
    };
    let of_unit = |unit: &str| -> Vec<usize> {
        (0..lin.dof())
            .filter(|&c| lin.coordinates[c].unit == unit)
            .collect()
    };
    let moving = |cs: Vec<usize>| -> Vec<usize> {
        let largest = cs.iter().map(|&c| peak(c)).fold(0.0, f64::max);
        cs.into_iter()
            .filter(|&c| peak(c) > 1e-9 * largest)
            .collect()
    };
    let mut metres = vec![line("x0 handle", of(&|i| traj.x0[i] * 1e3), plot::INK)];
    for c in moving(of_unit("m")) {
        let name = &lin.coordinates[c].name;
        metres.push(line(name, of(&|i| traj.q[i][c] * 1e3), colour(c)));
    }
    let mut panels = vec![Panel {
        y_label: "displacement, mm".to_owned(),
        series: metres,
        ..Panel::default()
    }];
    let angles: Vec<Series> = moving(of_unit("rad"))
        .into_iter()
        .map(|c| {
            let name = format!("{} − θ̃", lin.coordinates[c].name);
            line(&name, of(&|i| (traj.q[i][c] - rest(c)) * 1e3), colour(c))
        })
        .collect();
    if !angles.is_empty() {
        panels.push(Panel {
            y_label: "θ − θ̃, mrad".to_owned(),
            series: angles,
            ..Panel::default()
        });
    }
    Plot {
        x_label: "time, s".to_owned(),
        panels,
        ..Plot::default()
    }
}

/// The Bode plot of coordinate `c`: |q_c/x0| over its phase.
pub fn bode_plot(lin: &Linear, pts: &Frf, c: usize, res: &[Resonance]) -> Plot {
    let label = format!("|{}/x0|, {}", lin.coordinates[c].name, ratio_unit(lin, c));
    let traces = vec![Trace::of("", pts, |p| p.h[c], SERIES_COLOURS[0])];
    frequency_plot(magnitude_phase(&label, traces), res)
}

/// The impedance plot with `reference` (the band behind, data over).
pub fn impedance_plot(pts: &Frf, res: &[Resonance], reference: &ImpedanceReference) -> Plot {
    let traces = vec![Trace::of("", pts, |p| p.impedance, SERIES_COLOURS[0])];
    with_reference(
        frequency_plot(magnitude_phase("|Z|, N s/m", traces), res),
        reference,
    )
}

/// The groups that carry part of the impedance (a group with no element
/// at the handle and no rigid mass carries none).
fn carrying_groups(lin: &Linear, pts: &Frf) -> Vec<usize> {
    let total = pts.points().map(|p| p.impedance.norm()).fold(0.0, f64::max);
    (0..lin.groups.len())
        .filter(|&g| moves(pts.points(), total, |p| p.share[g].norm()))
        .collect()
}

/// The names of the groups that carry part of the impedance.
pub fn carrying_group_names(lin: &Linear, pts: &Frf) -> Vec<String> {
    (carrying_groups(lin, pts).into_iter())
        .map(|g| lin.groups[g].clone())
        .collect()
}

/// The impedance each group carries (those that carry any), magnitude
/// over phase, and their sum Z dashed in ink.
pub fn impedance_shares_plot(lin: &Linear, pts: &Frf, res: &[Resonance]) -> Plot {
    let mut traces: Vec<Trace> = carrying_groups(lin, pts)
        .into_iter()
        .map(|g| Trace::of(&lin.groups[g], pts, |p| p.share[g], colour(g)))
        .collect();
    traces.push(Trace::of("Z", pts, |p| p.impedance, plot::INK));
    let mut panels = magnitude_phase("|Z_group|, N s/m", traces);
    for panel in &mut panels {
        if let Some(last) = panel.series.last_mut() {
            last.style = Style::Dashed;
        }
    }
    frequency_plot(panels, res)
}

/// The apparent mass |M| (kg) over its phase.
pub fn apparent_mass_plot(pts: &Frf, res: &[Resonance]) -> Plot {
    let traces = vec![Trace::of("", pts, |p| p.apparent_mass(), SERIES_COLOURS[1])];
    frequency_plot(magnitude_phase("|M|, kg", traces), res)
}

/// The translational coordinates that move, by name.
fn moving_bodies(lin: &Linear, pts: &Frf) -> Vec<usize> {
    moving_coords(lin, pts)
        .into_iter()
        .filter(|&c| lin.coordinates[c].unit == "m")
        .collect()
}

/// |q/x0| of every translational coordinate that moves, legend by name.
pub fn transmissibility_plot(lin: &Linear, pts: &Frf, res: &[Resonance]) -> Plot {
    let series = moving_bodies(lin, pts)
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let name = &lin.coordinates[c].name;
            line(name, curve(pts, |p| p.h[c].norm()), colour(i))
        })
        .collect();
    log_plot("transmissibility, m/m", series, res)
}

/// What a power plot is per: a unit handle amplitude of a basis, or a
/// handle displacement amplitude (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerUnit {
    /// The basis.
    pub basis: PowerBasis,
    /// A displacement amplitude instead, m.
    pub amplitude_m: Option<f64>,
}

impl PowerUnit {
    /// Per unit handle acceleration, as the figures are.
    pub const ACCELERATION: PowerUnit = PowerUnit {
        basis: PowerBasis::Acceleration,
        amplitude_m: None,
    };

    /// The handle displacement amplitude at `p`, m.
    fn amplitude(self, p: &Point) -> f64 {
        self.amplitude_m
            .unwrap_or_else(|| self.basis.displacement_per_unit_m(p.omega_rad_s()))
    }
}

/// One power plot: each part that works (its name, and its power at each
/// point of `pts`), and the total dashed.
fn power_plot(
    pts: &Frf,
    parts: Vec<(String, Vec<f64>)>,
    unit: PowerUnit,
    res: &[Resonance],
) -> Plot {
    let absorbed = |p: &Point| p.absorbed_power_w(unit.amplitude(p));
    let total = pts.points().map(|p| absorbed(&p)).fold(0.0, f64::max);
    let mut series: Vec<Series> = parts
        .iter()
        .enumerate()
        .filter(|(_, (_, power))| moves(power.iter(), total, |w| *w))
        .map(|(i, (name, power))| {
            let points = pts.points().zip(power).map(|(p, w)| [p.hz, *w]).collect();
            line(name, points, colour(i))
        })
        .collect();
    series.push(Series {
        style: Style::Dashed,
        ..line("total", curve(pts, absorbed), plot::INK)
    });
    log_plot(&power_label(unit.basis, unit.amplitude_m), series, res)
}

/// `per_point(p)[i]` at every point p, for each (i, name) of `names`.
fn columns(
    pts: &Frf,
    per_point: impl Fn(&Point) -> Vec<f64>,
    names: impl Iterator<Item = (usize, String)>,
) -> Vec<(String, Vec<f64>)> {
    let rows: Vec<Vec<f64>> = pts.points().map(|p| per_point(&p)).collect();
    names
        .map(|(i, name)| (name, rows.iter().map(|r| r[i]).collect()))
        .collect()
}

/// The power each damper absorbs (elements and the link's shoulder pairs
/// with c > 0), legend by name, and the total.
pub fn damper_power_plot(lin: &Linear, pts: &Frf, res: &[Resonance]) -> Plot {
    damper_power_plot_in(lin, pts, PowerUnit::ACCELERATION, res)
}

/// [`damper_power_plot`] per `unit`.
pub fn damper_power_plot_in(lin: &Linear, pts: &Frf, unit: PowerUnit, res: &[Resonance]) -> Plot {
    let names = (0..lin.stretches.len())
        .filter(|&e| lin.stretches[e].c > 0.0)
        .map(|e| (e, lin.stretches[e].name.clone()));
    let per = |p: &Point| p.element_power_w(unit.amplitude(p));
    power_plot(pts, columns(pts, per, names), unit, res)
}

/// The power each group's dampers absorb, and the total.
pub fn group_power_plot(lin: &Linear, pts: &Frf, res: &[Resonance]) -> Plot {
    group_power_plot_in(lin, pts, PowerUnit::ACCELERATION, res)
}

/// [`group_power_plot`] per `unit`.
pub fn group_power_plot_in(lin: &Linear, pts: &Frf, unit: PowerUnit, res: &[Resonance]) -> Plot {
    let names = lin.groups.iter().cloned().enumerate();
    let per = |p: &Point| p.group_power_w(unit.amplitude(p));
    power_plot(pts, columns(pts, per, names), unit, res)
}

/// Every frequency-domain figure of a network: `bode-NAME` per moving
/// coordinate, `impedance` (with `reference`), `impedance-shares`,
/// `apparent-mass` (the magnitude-and-phase figures drawn 1.5 times
/// `size`'s height), `transmissibility`, `damper-power` and `group-power`
/// (per unit handle acceleration).
pub fn response_figures(
    lin: &Linear,
    modes: &Modes,
    set: &str,
    size: &PrintSize,
    reference: &ImpedanceReference,
) -> Result<Vec<Figure>, FigureError> {
    let pts = response_points(lin)?;
    let res = resonances(modes);
    let numbers: Vec<usize> = res.iter().map(|r| r.mode).collect();
    let stacked = size.taller(1.5);
    let mut out = Vec::new();
    for c in moving_coords(lin, &pts) {
        let name = &lin.coordinates[c].name;
        let caption = captions::bode(set, name, ratio_unit(lin, c), BAND_HZ, &numbers);
        let plot = bode_plot(lin, &pts, c, &res);
        out.push(figure(
            FigureKind::Bode,
            format!("bode-{name}"),
            caption,
            &plot,
            stacked,
        ));
    }
    let band = match reference.band {
        Some(axis) => Some(compare(lin, axis)?.magnitude_count()),
        None => None,
    };
    let data = reference.data.map(|(name, _)| name);
    let carrying = carrying_group_names(lin, &pts);
    let bodies: Vec<String> = moving_bodies(lin, &pts)
        .into_iter()
        .map(|c| lin.coordinates[c].name.clone())
        .collect();
    let rest = [
        (
            FigureKind::Impedance,
            "impedance",
            captions::impedance_with(set, BAND_HZ, &numbers, band, data),
            impedance_plot(&pts, &res, reference),
            stacked,
        ),
        (
            FigureKind::ImpedanceShares,
            "impedance-shares",
            captions::impedance_shares(set, &carrying, BAND_HZ, &numbers),
            impedance_shares_plot(lin, &pts, &res),
            stacked,
        ),
        (
            FigureKind::ApparentMass,
            "apparent-mass",
            captions::apparent_mass(set, BAND_HZ, &numbers),
            apparent_mass_plot(&pts, &res),
            stacked,
        ),
        (
            FigureKind::Transmissibility,
            "transmissibility",
            captions::transmissibility(set, &bodies, BAND_HZ, &numbers),
            transmissibility_plot(lin, &pts, &res),
            *size,
        ),
        (
            FigureKind::DamperPower,
            "damper-power",
            captions::damper_power(set, BAND_HZ, &numbers),
            damper_power_plot(lin, &pts, &res),
            *size,
        ),
        (
            FigureKind::GroupPower,
            "group-power",
            captions::group_power(set, &lin.groups, BAND_HZ, &numbers),
            group_power_plot(lin, &pts, &res),
            *size,
        ),
    ];
    for (kind, stem, caption, plot, size) in rest {
        out.push(figure(kind, stem.into(), caption, &plot, size));
    }
    Ok(out)
}

/// A network's undamped mode by its 1-based number, with its damped twin.
pub type NumberedMode<'a> = (
    usize,
    &'a UndampedMode<DVector<f64>>,
    Option<&'a DampedMode<DVector<Complex64>>>,
);

/// The oscillating undamped modes of `lin` (1-based numbers), each with its
/// damped twin (the best match by the mass-weighted MAC), where it has
/// one; rigid-body modes left out.
pub fn oscillating_modes<'a>(lin: &Linear, modes: &'a Modes) -> Vec<NumberedMode<'a>> {
    let twins = best_assignment(&modes.mac(&lin.m));
    (modes.undamped.iter().enumerate())
        .filter(|(_, u)| !u.rigid_body)
        .map(|(i, u)| {
            let twin = twins.get(i).copied().flatten();
            (i + 1, u, twin.and_then(|j| modes.damped.get(j)))
        })
        .collect()
}

/// Each oscillating undamped mode of `lin` as a still (both extremes, the
/// second in green, over the network at rest: stem `mode-N`) and a strobe
/// ([`STROBE_PHASES`] phases of half a cycle: stem `strobe-N`). Rigid-body
/// modes have none.
pub fn mode_figures(
    lin: &Linear,
    modes: &Modes,
    set: &str,
    size: &PrintSize,
) -> Result<Vec<Figure>, FigureError> {
    let scale = MODE_PEAK_DRAWN_M / UNIT_PEAK_M;
    let drawing = ModelDrawing::new(lin.network.clone());
    let mut out = Vec::new();
    for (n, u, d) in oscillating_modes(lin, modes) {
        let anim = ModeAnimation::of_mode(lin, modes, n, ModeMotion::Undamped)?;
        let [a, b] = anim.extremes();
        let overlay = [second_extreme(b)];
        out.push(Figure {
            kind: FigureKind::ModeStill,
            stem: format!("mode-{n}"),
            caption: captions::mode_still(set, n, u, d, scale),
            size: *size,
            scene: print_scene(&drawing, &a, &overlay, true, size),
        });
        let overlays = strobe_overlays(anim.strobe(STROBE_PHASES));
        let rest = Pose::reference(&lin.network);
        out.push(Figure {
            kind: FigureKind::ModeStrobe,
            stem: format!("strobe-{n}"),
            caption: captions::mode_strobe(set, n, u, d, STROBE_PHASES, scale),
            size: *size,
            scene: print_scene(&drawing, &rest, &overlays, false, size),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::figure::plot::Panel;
    use crate::physics::modal::network_modes;
    use crate::physics::network::builtin;

    fn model2() -> (Linear, Modes) {
        let n = builtin::load("iso10068-c2-zh")
            .expect("built in")
            .network("iso10068-c2-zh");
        let lin = Linear::new(&n);
        let modes = network_modes(&lin).expect("solves");
        (lin, modes)
    }

    fn labels(panel: &Panel) -> Vec<&str> {
        panel.series.iter().map(|s| s.label.as_str()).collect()
    }

    #[test]
    fn model_2_has_every_figure_by_its_names() {
        let (lin, modes) = model2();
        let size = PrintSize::with_width(85.0, 150.0).expect("size");
        let reference = ImpedanceReference {
            band: lin.network.axis(),
            data: None,
        };
        let figs =
            response_figures(&lin, &modes, "iso10068-c2-zh", &size, &reference).expect("figures");
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(
            stems,
            [
                "bode-hand",
                "bode-fingers",
                "impedance",
                "impedance-shares",
                "apparent-mass",
                "transmissibility",
                "damper-power",
                "group-power"
            ]
        );
        let imp = &figs[2].caption;
        // The preset's own band count, as `iso10068` prints it.
        let inside = compare(&lin, crate::hav::iso10068::Axis::Zh)
            .expect("compares")
            .bands
            .iter()
            .filter(|b| b.inside_abs)
            .count();
        assert!(
            imp.contains(&format!("inside it in {inside} of 18")),
            "{imp}"
        );
        assert!(imp.contains("the handle's motion taken along zh"), "{imp}");
        assert!(
            figs[3].caption.contains("(fingers and palm)"),
            "{}",
            figs[3].caption
        );
    }

    #[test]
    fn the_share_plot_draws_each_group_and_their_sum() {
        let (lin, modes) = model2();
        let pts = response_points(&lin).expect("points");
        let plot = impedance_shares_plot(&lin, &pts, &resonances(&modes));
        // The tie to the body joins no handle: the arm carries nothing.
        assert_eq!(labels(&plot.panels[0]), ["fingers", "palm", "Z"]);
        assert_eq!(plot.panels[0].series[2].style, Style::Dashed);
        // The drawn shares add up to the drawn Z, point by point: the
        // magnitudes bound it (|a + b| <= |a| + |b|) and the complex sum
        // is Z itself.
        for (i, p) in pts.points().enumerate() {
            let sum: num_complex::Complex64 = p.share.iter().sum();
            assert!((sum - p.impedance).norm() <= 1e-9 * p.impedance.norm());
            let [f, m, z] = [0, 1, 2].map(|s| plot.panels[0].series[s].points[i][1]);
            assert!(z <= f + m + 1e-9 * z, "{}", p.hz);
        }
        let power = group_power_plot(&lin, &pts, &resonances(&modes));
        assert_eq!(
            labels(&power.panels[0]),
            ["arm", "fingers", "palm", "total"]
        );
        // The groups' power sums to the total at every point.
        for i in 0..pts.len() {
            let parts: f64 = (0..3).map(|s| power.panels[0].series[s].points[i][1]).sum();
            let total = power.panels[0].series[3].points[i][1];
            assert!((parts - total).abs() <= 1e-9 * total, "{}", pts.hz()[i]);
        }
        let dampers = damper_power_plot(&lin, &pts, &resonances(&modes));
        assert_eq!(
            labels(&dampers.panels[0]),
            [
                "tie",
                "palm-contact",
                "finger-link",
                "finger-contact",
                "total"
            ]
        );
    }
}
