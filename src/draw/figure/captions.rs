//! Captions, built once here and used by the window, every export and the
//! figures manifest, so all three say the same thing; and the sentences
//! the CLI and the explorer's Fit tab share (a fit's misfit, an ISO band's
//! summary).
//!
//! A caption says what is plotted, in which units, and for which parameter
//! set (`set`: a preset name or a file name, as the caller names it). The
//! numbers are the analyses' own (a still's frequencies to 0.01 Hz and ζ
//! to three places; a frame's f to 0.001 Hz and ζ to four). Plain UTF-8
//! text, one or two sentences, no markup.

use std::f64::consts::TAU;

use crate::draw::number::{fixed, sig, trimmed};
use crate::draw::scene::animate::{ModeAnimation, ModeMotion};
use crate::physics::iso10068::Comparison;
use crate::physics::modal::{DampedMode, UndampedMode};

fn set_sentence(set: &str) -> String {
    format!("Parameter set: {set}.")
}

/// A mode's numbers: "16.60 Hz undamped (ζ = 0.210, damped f_n 17.12 Hz)",
/// or "(overdamped)" where its damped twin does not oscillate.
pub fn mode_numbers<S, T>(mode: &UndampedMode<S>, damped: Option<&DampedMode<T>>) -> String {
    let mut s = format!("{} Hz undamped", fixed(mode.freq_hz, 2));
    match damped {
        Some(d) if d.overdamped => s += " (its damped twin is overdamped)",
        Some(d) => {
            if let Some(z) = d.zeta {
                s += &format!(
                    " (ζ = {}, damped f_n {} Hz)",
                    fixed(z, 3),
                    fixed(d.omega_n_rad_s / TAU, 2)
                );
            }
        }
        None => {}
    }
    s
}

fn scale_phrase(scale: f64) -> String {
    format!(
        "displacements drawn ×{} (the largest point displacement drawn {} mm on the arm's scale)",
        trimmed(scale, 6),
        trimmed(scale * crate::draw::scene::animate::UNIT_PEAK_M * 1e3, 6)
    )
}

/// A mode still: the two extremes of undamped mode `n`.
pub fn mode_still<S, T>(
    set: &str,
    n: usize,
    mode: &UndampedMode<S>,
    damped: Option<&DampedMode<T>>,
    scale: f64,
) -> String {
    format!(
        "Mode {n} of the arm: {}; the two extremes of the motion, the second in green, over the undeformed arm in grey; {}. {}",
        mode_numbers(mode, damped),
        scale_phrase(scale),
        set_sentence(set)
    )
}

/// A mode GIF: undamped mode `n` looping over one period.
pub fn mode_gif<S, T>(
    set: &str,
    n: usize,
    mode: &UndampedMode<S>,
    damped: Option<&DampedMode<T>>,
    scale: f64,
) -> String {
    format!(
        "Mode {n} of the arm: {}; one period of the motion, looping, over the undeformed arm in grey; {}. {}",
        mode_numbers(mode, damped),
        scale_phrase(scale),
        set_sentence(set)
    )
}

/// A strobe still: `phases` phases of undamped mode `n` overlaid.
pub fn mode_strobe<S, T>(
    set: &str,
    n: usize,
    mode: &UndampedMode<S>,
    damped: Option<&DampedMode<T>>,
    phases: usize,
    scale: f64,
) -> String {
    format!(
        "Mode {n} of the arm: {}; {phases} phases of half a cycle, from one extreme (red) to the other (green) in steps of {}°, behind the undeformed arm in full colour; {}. {}",
        mode_numbers(mode, damped),
        trimmed(180.0 / (phases.max(2) - 1) as f64, 6),
        scale_phrase(scale),
        set_sentence(set)
    )
}

/// The resonance markers of a frequency plot, in words.
fn markers_phrase(resonances: &[usize]) -> String {
    match resonances {
        [] => "no damped mode resonates inside the band".to_owned(),
        [one] => format!("dashed line: the damped natural frequency f_n = |λ|/2π of mode {one}"),
        many => {
            let (last, rest) = many.split_last().unwrap_or((&0, &[]));
            let list: Vec<String> = rest.iter().map(|n| n.to_string()).collect();
            format!(
                "dashed lines: the damped natural frequencies f_n = |λ|/2π of modes {} and {last}",
                list.join(", ")
            )
        }
    }
}

fn band(from_hz: f64, to_hz: f64) -> String {
    format!("{}–{} Hz", trimmed(from_hz, 6), trimmed(to_hz, 6))
}

/// [`impedance_with`] of a network, whose handle moves along the axis
/// compared.
pub fn impedance_with(
    set: &str,
    band_hz: [f64; 2],
    resonances: &[usize],
    iso: Option<(&str, usize, usize)>,
    data: Option<&str>,
) -> String {
    impedance_against(
        set,
        band_hz,
        resonances,
        iso,
        data,
        "the handle's motion taken along",
    )
}

fn impedance_against(
    set: &str,
    band_hz: [f64; 2],
    resonances: &[usize],
    iso: Option<(&str, usize, usize)>,
    data: Option<&str>,
    axis_phrase: &str,
) -> String {
    let mut extra = String::new();
    if let Some((axis, inside, of)) = iso {
        extra += &format!(
            "; grey: the ISO 10068 {axis} reference (mean solid, limits dashed; {axis_phrase} {axis}), the model's |Z| inside it in {inside} of {of} one-third-octave bands"
        );
    }
    if let Some(name) = data {
        extra += &format!("; markers: the measured data of {name}");
    }
    format!(
        "Driving-point impedance at the handle, Z = F/(iΩX0): magnitude |Z| in N s/m and phase in degrees, {}; {}{extra}. {}",
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// A network's Bode plot of coordinate `name` (`unit`: m/m, or rad/m for
/// an angle).
pub fn bode(set: &str, name: &str, unit: &str, band_hz: [f64; 2], resonances: &[usize]) -> String {
    format!(
        "Frequency response of {name} to handle displacement x0: magnitude |{name}/x0| in {unit} and phase in degrees, {}; {}. {}",
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// A list in words: "a", "a and b", "a, b and c".
fn listed(items: &[String]) -> String {
    match items.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// A network's impedance shares: the part of Z each of `groups` carries.
pub fn impedance_shares(
    set: &str,
    groups: &[String],
    band_hz: [f64; 2],
    resonances: &[usize],
) -> String {
    format!(
        "Driving-point impedance by group: the part of Z = F/(iΩX0) that the elements joining the handle and the rigid masses of each group carry ({}), magnitude in N s/m and phase in degrees, and their sum Z (dashed), {}; {}. {}",
        listed(groups),
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// A network's transmissibility to each of its `bodies`.
pub fn transmissibility(
    set: &str,
    bodies: &[String],
    band_hz: [f64; 2],
    resonances: &[usize],
) -> String {
    let ratios: Vec<String> = bodies.iter().map(|b| format!("|{b}/x0|")).collect();
    format!(
        "Transmissibility from the handle to each body: {} per handle displacement, m/m, {}; {}. {}",
        listed(&ratios),
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// A network's absorbed power by group (per unit handle acceleration).
pub fn group_power(
    set: &str,
    groups: &[String],
    band_hz: [f64; 2],
    resonances: &[usize],
) -> String {
    format!(
        "Time-averaged power dissipated in each group's dampers ({}) per unit handle acceleration amplitude, W/(m/s²)², and their total (the power absorbed at the handle, dashed), {}; {}. {}",
        listed(groups),
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// The apparent-mass plot.
pub fn apparent_mass(set: &str, band_hz: [f64; 2], resonances: &[usize]) -> String {
    format!(
        "Apparent mass at the handle, M = F/(−Ω²X0) = Z/(iΩ): magnitude |M| in kg and phase in degrees, {}; {}. {}",
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// The damper power plot (per unit handle acceleration).
pub fn damper_power(set: &str, band_hz: [f64; 2], resonances: &[usize]) -> String {
    format!(
        "Time-averaged power dissipated in each damper per unit handle acceleration amplitude, W/(m/s²)², and their total (the power absorbed at the handle), {}; {}. {}",
        band(band_hz[0], band_hz[1]),
        markers_phrase(resonances),
        set_sentence(set)
    )
}

/// [`sweep`] of any model's key: its name, description and unit.
pub fn sweep(
    set: &str,
    (name, description, unit): (&str, &str, &str),
    from: f64,
    to: f64,
    current: f64,
) -> String {
    format!(
        "Natural frequencies as {name} ({description}) varies from {} to {} {unit}: undamped f (lines) and damped f_n = |λ|/2π (markers) of each mode, Hz, each curve following one mode by the mass-weighted MAC and numbered as the modes of the set's own value; dashed: the set's own value {name} = {} {unit}. {}",
        trimmed(from, 6),
        trimmed(to, 6),
        trimmed(current, 6),
        set_sentence(set)
    )
}

/// The q(t) plot of a network's run under `excitation`; `angles`: it has
/// a link, whose rotation is plotted below.
pub fn trajectory(set: &str, excitation: &str, angles: bool) -> String {
    let below = if angles {
        " (top), each link's rotation θ − θ̃ in mrad (bottom)"
    } else {
        ""
    };
    format!(
        "Simulated motion under the handle excitation {excitation}: handle x0 and each moving coordinate's displacement in mm{below}, against time in s. {}",
        set_sentence(set)
    )
}

/// A glove's band transmissibility figure (ISO 10819): `glove` the
/// material in words, the palm's TR_M, TR_H and verdict, the `others`
/// branches.
pub fn glove_tr(
    set: &str,
    glove: &str,
    (tr_m, tr_h, passes): (f64, f64, bool),
    others: &[String],
) -> String {
    let beside = if others.is_empty() {
        String::new()
    } else {
        format!(" beside it the {}'s", listed(others))
    };
    format!(
        "Glove transmissibility TR = |X_node/X0| to the hand's side of the glove ({glove}) in the one-third-octave bands 25–1250 Hz (ISO 10819:2013): the palm's (at the adapter){beside}; red dashed: the criteria TR_M ≤ 0.90 over 25–200 Hz and TR_H ≤ 0.60 over 200–1250 Hz; black: the palm's averages TR_M = {} and TR_H = {} ({}). {}",
        fixed(tr_m, 3),
        fixed(tr_h, 3),
        if passes {
            "an anti-vibration glove"
        } else {
            "not an anti-vibration glove"
        },
        set_sentence(set)
    )
}

/// The table of a glove's band values.
pub fn table_glove(set: &str) -> String {
    format!(
        "Glove transmissibility TR = |X_node/X0| of each branch at the one-third-octave band centres of ISO 10819:2013, and its averages TR_M (25–200 Hz) and TR_H (200–1250 Hz); the palm's are the ISO quantities. {}",
        set_sentence(set)
    )
}

/// The energy account of a simulated run.
pub fn energy(set: &str, excitation: &str) -> String {
    format!(
        "Energy account of the simulated run under {excitation}: kinetic energy T, potential energy V, energy dissipated by the dampers and work done by the handle, J (top), and the balance error T + V + E_diss − W − E0, J (bottom), against time in s. {}",
        set_sentence(set)
    )
}

/// The modes table.
pub fn table_modes(set: &str) -> String {
    format!(
        "Undamped natural frequencies ω (rad/s) and f (Hz), and the damped modes' σ (1/s), ω_d, ω_n = |λ| (rad/s) and damping ratio ζ. {}",
        set_sentence(set)
    )
}

/// A network's table of values.
pub fn table_params(set: &str) -> String {
    format!(
        "Model values, by key (PART.FIELD): each body's and rigid mass's mass, each element's stiffness and damping, and the link's values, in SI units. {}",
        set_sentence(set)
    )
}

/// How a model's impedance meets an ISO 10068 band: "|Z| in 14 of 18
/// bands (78 %), phase in 9 of 18 (50 %)".
pub fn band_inside(c: &Comparison) -> String {
    let (abs, deg) = c.inside();
    let n = c.bands.len();
    let percent = |k: usize| fixed(100.0 * k as f64 / n.max(1) as f64, 0);
    format!(
        "|Z| in {abs} of {n} bands ({} %), phase in {deg} of {n} ({} %)",
        percent(abs),
        percent(deg)
    )
}

/// Its r.m.s. misfit against the band's mean: "ln|Z| 0.123 (a factor
/// 1.13), phase 8.2°".
pub fn band_misfit(c: &Comparison) -> String {
    format!(
        "ln|Z| {} (a factor {}), phase {}°",
        sig(c.rms_ln_abs, 3),
        sig(c.rms_ln_abs.exp(), 3),
        fixed(c.rms_phase_deg, 1)
    )
}

/// A fit's r.m.s. misfit before and after: "ln|Z| 0.2345 → 0.08231,
/// phase 12.00° → 3.21°", `quantity` the logarithm fitted, `phase_deg` the
/// phase misfit where the phase was fitted too.
pub fn fit_misfit(quantity: &str, ln: (f64, f64), phase_deg: Option<(f64, f64)>) -> String {
    let mut s = format!("{quantity} {} → {}", sig(ln.0, 4), sig(ln.1, 4));
    if let Some((before, after)) = phase_deg {
        s += &format!(", phase {}° → {}°", fixed(before, 2), fixed(after, 2));
    }
    s
}

/// How many times slower than real time a motion plays, as "25× slower"
/// (two significant digits: "0.5× slower" plays faster).
fn slower_phrase(slower: f64) -> String {
    format!("{}× slower", trimmed(slower, 2))
}

/// The first two lines of a mode's frame: which mode of which model, and
/// its numbers (ω, f; ζ and ω_d of a damped one; λ of an overdamped one).
fn mode_head(origin: &str, a: &ModeAnimation) -> Vec<String> {
    let kind = match a.motion {
        ModeMotion::Undamped => "undamped mode",
        ModeMotion::DampedSteady => "damped mode (steady phase loop)",
        ModeMotion::DampedDecaying => "damped mode (decaying)",
    };
    let w = a.lambda.norm();
    let mut numbers = format!("ω = {} rad/s, f = {} Hz", fixed(w, 2), fixed(w / TAU, 3));
    if let Some(z) = a.zeta {
        numbers += &format!(
            ", ζ = {}, ω_d = {} rad/s",
            fixed(z, 4),
            fixed(a.lambda.im, 2)
        );
    } else if a.motion != ModeMotion::Undamped {
        numbers += &format!(", overdamped, λ = {} 1/s", fixed(a.lambda.re, 2));
    }
    vec![format!("{origin}: {kind} {}", a.mode), numbers]
}

/// The caption of a mode's frame at time `t_s`, the shape scaled to
/// `amplitude_m` and played `slower` times slower than real time: the
/// window, its GIF export and `render` all say this.
pub fn mode_frame(
    origin: &str,
    a: &ModeAnimation,
    amplitude_m: f64,
    t_s: f64,
    slower: f64,
) -> Vec<String> {
    let phase = if a.lambda.im > 0.0 {
        format!(
            ", phase {}°",
            fixed((a.lambda.im * t_s).to_degrees().rem_euclid(360.0), 0)
        )
    } else {
        String::new()
    };
    let mut lines = mode_head(origin, a);
    lines.push(format!(
        "shape scaled to {} mm peak{phase}, t = {} ms, {}",
        fixed(amplitude_m * 1e3, 0),
        fixed(t_s * 1e3, 2),
        slower_phrase(slower)
    ));
    lines
}

/// The caption of a mode's still: both extremes of its cycle.
pub fn mode_extremes(origin: &str, a: &ModeAnimation, amplitude_m: f64) -> Vec<String> {
    let mut lines = mode_head(origin, a);
    lines.push(format!(
        "shape scaled to {} mm peak; both extremes of the cycle (the second in green)",
        fixed(amplitude_m * 1e3, 0)
    ));
    lines
}

/// The caption of a simulated run's frame: `what` ran (`nonlinear
/// simulation, SPEC`), at `t_s` of `duration_s`, played `slower` times
/// slower, displacements drawn ×`scale`.
pub fn run_frame(
    origin: &str,
    what: &str,
    (t_s, duration_s): (f64, f64),
    slower: f64,
    scale: f64,
) -> Vec<String> {
    vec![
        format!("{origin}: {what}"),
        format!(
            "t = {} s of {} s, {}, displacements drawn ×{}",
            fixed(t_s, 4),
            fixed(duration_s, 3),
            slower_phrase(slower),
            fixed(scale, 0)
        ),
    ]
}

/// The caption of a run's still: its two extremes.
pub fn run_extremes(origin: &str, what: &str, scale: f64) -> Vec<String> {
    vec![
        format!("{origin}: {what}"),
        format!(
            "the two extremes of the run (the second in green), displacements drawn ×{}",
            fixed(scale, 0)
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::modal::{Modes, network_modes};
    use crate::physics::network::Network;
    use crate::physics::network::linear::Linear;
    use crate::physics::params::Params;

    fn report() -> (Linear, Modes) {
        let p = Params::preset("report").expect("report");
        let lin = Linear::new(&Network::seed(&p, Some("report")));
        let modes = network_modes(&lin).expect("solves");
        (lin, modes)
    }

    #[test]
    fn mode_captions_carry_the_analysis_numbers() {
        let (_, modes) = report();
        let u = &modes.undamped[0];
        let d = &modes.damped[0];
        let c = mode_still("report", 1, u, Some(d), 35.0);
        assert!(c.starts_with("Mode 1 of the arm: "), "{c}");
        assert!(c.contains(&format!("{:.2} Hz undamped", u.freq_hz)), "{c}");
        let zeta = d.zeta.expect("oscillates");
        assert!(c.contains(&format!("ζ = {zeta:.3}")), "{c}");
        assert!(
            c.contains(&format!("damped f_n {:.2} Hz", d.omega_n_rad_s / TAU)),
            "{c}"
        );
        assert!(c.contains("×35"), "{c}");
        assert!(c.contains("35 mm"), "{c}");
        assert!(c.ends_with("Parameter set: report."), "{c}");
        // `handarm-headless modes`: 16.600 Hz, f_n 17.117 Hz.
        assert!(c.contains("16.60 Hz undamped"), "{c}");
        assert!(c.contains("17.12 Hz"), "{c}");
    }

    #[test]
    fn plot_captions_name_quantity_units_and_set() {
        let b = bode("my.toml", "palm", "m/m", [1.0, 1000.0], &[1, 2, 3]);
        assert!(b.contains("|palm/x0| in m/m"), "{b}");
        assert!(b.contains("1–1000 Hz"), "{b}");
        assert!(b.contains("modes 1, 2 and 3"), "{b}");
        assert!(b.ends_with("Parameter set: my.toml."), "{b}");
        let z = impedance_with("r", [1.0, 1000.0], &[], None, None);
        assert!(z.contains("N s/m"), "{z}");
        assert!(apparent_mass("r", [1.0, 1000.0], &[]).contains("in kg"));
        assert!(damper_power("r", [1.0, 1000.0], &[]).contains("W/(m/s²)²"));
        let s = sweep(
            "report",
            ("handle-palm.k", "stiffness", "N/m"),
            1e5,
            4e5,
            195810.0,
        );
        assert!(s.contains("handle-palm.k (stiffness)"), "{s}");
        assert!(s.contains("195810"), "{s}");
        assert!(s.contains("N/m"), "{s}");
    }
}
