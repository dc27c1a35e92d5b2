//! `handarm-headless exposure`: a working day's hand-arm vibration exposure
//! (A(8), HSE points, time to the action and limit values, the verdict, the
//! informative years to vibration white finger) and what each tool's
//! vibration does to the model arm (weighted acceleration and
//! transmissibility at palm, forearm, elbow and shoulder; absorbed power,
//! damper by damper).

use std::io::Write;

use anyhow::{Result, bail};
use clap::Args;
use handarm::hav::exposure::{
    ACTION_VALUE_MS2, ArmResponse, DailyExposure, LIMIT_VALUE_MS2, PointMotion, Task, ToneMotion,
    Verdict,
};
use handarm::hav::tools::{Tool, parse_task};
use handarm::physics::network::Network;
use handarm::physics::network::linear::Linear;
use handarm::physics::params::readable_number;
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::output::write_json;
use handarm::draw::number::{Digits, cell, fixed, hours_minutes, places, sig};

/// Options of `exposure`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("vibration").required(true).args(["tool", "accel_ms2", "task"]))]
pub struct ExposureArgs {
    /// A tool preset: angle-grinder-125, angle-grinder-230, chipping-hammer
    /// or hammer-drill (its UK HSE typical vibration value and dominant
    /// frequency; the source is printed).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["accel_ms2", "task"])]
    tool: Option<String>,
    /// Instead of --tool: the frequency-weighted vibration total value
    /// a_hv, m/s² r.m.s. (needs --hz).
    #[arg(long, value_name = "A", requires = "hz", conflicts_with = "task")]
    accel_ms2: Option<f64>,
    /// The dominant frequency of --accel-ms2, Hz.
    #[arg(long, value_name = "F", requires = "accel_ms2")]
    hz: Option<f64>,
    /// Hours a day the tool is used (with --tool or --accel-ms2).
    #[arg(long, value_name = "T", conflicts_with = "task")]
    hours: Option<f64>,
    /// One task of the day: TOOL:HOURS (a tool preset), A:HOURS (a_hv in
    /// m/s², no frequency: exposure only) or A@F:HOURS (a_hv at F Hz).
    /// Repeat for several tasks.
    #[arg(long, value_name = "TOOL:HOURS")]
    task: Vec<String>,
    /// Write JSON (documented in docs/cli.md) instead of the report.
    #[arg(long)]
    json: bool,
}

/// Runs `exposure` for a model: the tool's vibration along the
/// handle's axis, the transmissibility to every body and link point, and
/// the power per element.
pub fn run(args: ExposureArgs, network: &Network, origin: &str, out: &mut Vec<u8>) -> Result<()> {
    let lin = Linear::new(network);
    let tasks = tasks(&args)?;
    let day = DailyExposure::of(tasks)?;
    let mut responses = Vec::new();
    for task in &day.tasks {
        if let Some(freq_hz) = task.freq_hz {
            let motion = ToneMotion::from_weighted(task.accel_ms2, freq_hz)?;
            responses.push((task.label.clone(), ArmResponse::of(&lin, &motion)?));
        }
    }
    if args.json {
        write_json(out, &ExposureJson::new(&day, &responses))
    } else {
        report(out, (origin, network), &day, &responses)
    }
}

fn tasks(args: &ExposureArgs) -> Result<Vec<Task>> {
    if !args.task.is_empty() {
        return args.task.iter().map(|spec| Ok(parse_task(spec)?)).collect();
    }
    let Some(hours) = args.hours else {
        bail!("--hours: give the hours a day the tool is used (or --task TOOL:HOURS)");
    };
    let task = match (&args.tool, args.accel_ms2, args.hz) {
        (Some(name), _, _) => Tool::preset(name)?.task(hours)?,
        (None, Some(accel), Some(hz)) => {
            let label = format!(
                "{} m/s² at {} Hz",
                readable_number(accel),
                readable_number(hz)
            );
            Task::new(label, accel, hours)?.with_freq_hz(hz)?
        }
        // clap's groups leave no other case; say so rather than panic.
        _ => bail!("give --tool NAME, --accel-ms2 A --hz F, or --task TOOL:HOURS"),
    };
    Ok(vec![task])
}

/// Why the weighted acceleration at a point the handle does not touch is
/// starred.
const INFORMATIVE_NOTE: &str = "* informative: Wh (ISO 5349-1, ISO 8041-1) is defined for the hand only; at a point the handle does not touch a_hw is the hand weighting applied to arm motion, not an exposure";

/// The readable report: the day, its verdict, the tools' sources, and
/// what each tool's vibration does to the arm.
fn report(
    out: &mut Vec<u8>,
    (origin, network): (&str, &Network),
    day: &DailyExposure,
    responses: &[(String, ArmResponse)],
) -> Result<()> {
    write_day(out, day)?;
    write_verdict(out, day)?;
    write_sources(out, day)?;
    for (label, r) in responses {
        write_arm(out, (origin, network), label, r)?;
    }
    Ok(())
}

/// The tasks' table and the day's sum.
fn write_day(out: &mut Vec<u8>, day: &DailyExposure) -> Result<()> {
    let what: Vec<String> = day
        .tasks
        .iter()
        .map(|t| format!("{} for {} h", t.label, t.hours))
        .collect();
    writeln!(out, "handarm exposure: {}\n", what.join(", "))?;
    writeln!(
        out,
        "Daily exposure A(8) = a_hv sqrt(T / 8 h) (ISO 5349-1); HSE points = 2 a_hv^2 T[h]"
    )?;
    writeln!(
        out,
        "{:<22} {:>10} {:>7} {:>10} {:>7} {:>16} {:>16}",
        "task", "a_hv m/s2", "hours", "A(8) m/s2", "points", "to EAV 2.5 m/s2", "to ELV 5 m/s2"
    )?;
    for (task, part) in day.tasks.iter().zip(&day.partials) {
        writeln!(
            out,
            "{:<22} {} {} {} {} {:>16} {:>16}",
            task.label,
            cell(task.accel_ms2, 10, Digits::Places(2)),
            cell(task.hours, 7, Digits::Places(2)),
            cell(part.a8_ms2, 10, Digits::Places(2)),
            cell(part.points, 7, Digits::Places(0)),
            hours_minutes(part.hours_to_action),
            hours_minutes(part.hours_to_limit)
        )?;
    }
    if day.tasks.len() > 1 {
        writeln!(
            out,
            "{:<22} {:>10} {} {} {}   (A(8) = sqrt(sum A_i(8)^2); points add)",
            "day",
            "",
            cell(
                day.tasks.iter().map(|t| t.hours).sum::<f64>(),
                7,
                Digits::Places(2)
            ),
            cell(day.a8_ms2, 10, Digits::Places(2)),
            cell(day.points, 7, Digits::Places(0))
        )?;
    }
    Ok(())
}

/// The verdict and the informative VWF years.
fn write_verdict(out: &mut Vec<u8>, day: &DailyExposure) -> Result<()> {
    writeln!(
        out,
        "\nVerdict (Directive 2002/44/EC): A(8) = {} m/s², {} points: {}",
        places(day.a8_ms2, 2),
        places(day.points, 0),
        day.verdict.describe()
    )?;
    if let Some(years) = day.vwf_years {
        writeln!(
            out,
            "Informative (ISO 5349-1 Annex C): {} years of such days to 10 % prevalence of vibration white finger (D_y = 31.8 A(8)^-1.06)",
            places(years, 1)
        )?;
    }
    Ok(())
}

/// Where the tool presets' values come from.
fn write_sources(out: &mut Vec<u8>, day: &DailyExposure) -> Result<()> {
    let sourced: Vec<&Task> = day.tasks.iter().filter(|t| t.source.is_some()).collect();
    if !sourced.is_empty() {
        writeln!(out, "\nSources:")?;
        for task in sourced {
            let tool = Tool::preset(&task.label).ok();
            writeln!(
                out,
                "  {}: {}",
                task.label,
                task.source.as_deref().unwrap_or_default()
            )?;
            if let Some(tool) = tool {
                writeln!(
                    out,
                    "  {}: {} Hz, {}",
                    task.label, tool.freq_hz, tool.freq_source
                )?;
            }
        }
    }
    Ok(())
}

/// What one tool's vibration does to the arm: transmissibility, weighted
/// acceleration at each point, power per damper.
fn write_arm(
    out: &mut Vec<u8>,
    (origin, network): (&str, &Network),
    label: &str,
    r: &ArmResponse,
) -> Result<()> {
    let m = &r.motion;
    writeln!(
        out,
        "\nArm of {origin} under {label}: one tone at {} Hz; |Wh| = {}, so the handle moves with {} m/s² r.m.s. unweighted, {} mm peak",
        readable_number(m.freq_hz),
        sig(m.wh_magnitude, 4),
        sig(m.accel_ms2, 4),
        sig(m.amplitude_m * 1e3, 4)
    )?;
    match network.axis() {
        Some(a) => writeln!(
            out,
            "The whole vibration value is applied along the model's axis, ISO 5349-1's {}.",
            a.name()
        )?,
        None => writeln!(
            out,
            "The whole vibration value is applied along the handle's axis (the model file names none)."
        )?,
    }
    let w = r
        .points
        .iter()
        .map(|p| p.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(10);
    writeln!(
        out,
        "{:<w$} {:>16} {:>14} {:>15}",
        "point", "transmissibility", "a m/s2 rms", "a_hw m/s2 rms"
    )?;
    let row = |name: &str, t: f64, a: f64, a_hw: f64, mark: &str| {
        format!(
            "{name:<w$} {} {} {}{mark}",
            cell(t, 16, Digits::Places(4)),
            cell(a, 14, Digits::Places(3)),
            cell(a_hw, 15, Digits::Places(3))
        )
    };
    let handle = row("handle", 1.0, m.accel_ms2, m.weighted_accel_ms2, "");
    writeln!(out, "{handle}")?;
    for point in &r.points {
        let mark = if point.informative { "*" } else { "" };
        let p = &point.motion;
        let line = row(
            &point.name,
            p.transmissibility,
            p.accel_ms2,
            p.weighted_accel_ms2,
            mark,
        );
        writeln!(out, "{line}")?;
    }
    if r.points.iter().any(|p| p.informative) {
        writeln!(out, "{INFORMATIVE_NOTE}")?;
    }
    writeln!(
        out,
        "Absorbed power 1/2 |V|^2 Re Z = {} W (Z = {} N s/m at {}°); per damper:",
        sig(r.absorbed_power_w, 6),
        sig(r.impedance.norm(), 4),
        fixed(r.impedance.arg().to_degrees(), 1)
    )?;
    let total = r.damper_power_sum_w();
    // A damper that does not work (c5 at theta_eq = pi/2) shows
    // rounding noise, far below 1e-12 of the total: print it as zero.
    let parts: Vec<String> = r
        .damper_power_w
        .iter()
        .map(|(name, w)| {
            let w = if *w < 1e-12 * total { 0.0 } else { *w };
            if total == 0.0 {
                // No damper at all (the `undamped` preset): no shares.
                return format!("{name} 0 W");
            }
            format!("{name} {} W ({} %)", sig(w, 4), fixed(100.0 * w / total, 1))
        })
        .collect();
    // A line per few dampers, each line under 100 characters.
    let mut line = String::new();
    for part in parts {
        if !line.is_empty() && line.len() + part.len() + 4 > 100 {
            writeln!(out, "  {line},")?;
            line.clear();
        }
        if !line.is_empty() {
            line += ", ";
        }
        line += &part;
    }
    writeln!(out, "  {line}")?;
    writeln!(out, "  sum over the dampers {} W", sig(total, 6))?;
    Ok(())
}

#[derive(Serialize)]
struct ExposureJson<'a> {
    action_value_ms2: f64,
    limit_value_ms2: f64,
    tasks: Vec<TaskJson<'a>>,
    a8_ms2: f64,
    points: f64,
    verdict: Verdict,
    vwf_years: Option<f64>,
    response: Vec<ResponseJson<'a>>,
}

#[derive(Serialize)]
struct TaskJson<'a> {
    label: &'a str,
    accel_ms2: f64,
    hours: f64,
    freq_hz: Option<f64>,
    source: Option<&'a str>,
    a8_ms2: f64,
    points: f64,
    hours_to_action: f64,
    hours_to_limit: f64,
}

#[derive(Serialize)]
struct ResponseJson<'a> {
    task: &'a str,
    freq_hz: f64,
    wh_magnitude: f64,
    accel_ms2: f64,
    weighted_accel_ms2: f64,
    handle_amplitude_m: f64,
    points: Ordered<PointJson>,
    impedance: ComplexJson,
    absorbed_power_w: f64,
    damper_power_w: Ordered<f64>,
    damper_power_sum_w: f64,
}

/// A JSON object with its keys in the given order.
struct Ordered<T>(Vec<(String, T)>);

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

#[derive(Serialize)]
struct PointJson {
    transmissibility: f64,
    accel_ms2: f64,
    weighted_accel_ms2: f64,
    /// True at the elbow and shoulder: Wh is defined for the hand only.
    weighted_accel_informative: bool,
}

impl PointJson {
    fn new(p: &PointMotion, informative: bool) -> PointJson {
        PointJson {
            transmissibility: p.transmissibility,
            accel_ms2: p.accel_ms2,
            weighted_accel_ms2: p.weighted_accel_ms2,
            weighted_accel_informative: informative,
        }
    }
}

#[derive(Serialize)]
struct ComplexJson {
    re: f64,
    im: f64,
}

impl<'a> ExposureJson<'a> {
    fn new(day: &'a DailyExposure, responses: &'a [(String, ArmResponse)]) -> ExposureJson<'a> {
        ExposureJson {
            action_value_ms2: ACTION_VALUE_MS2,
            limit_value_ms2: LIMIT_VALUE_MS2,
            tasks: day
                .tasks
                .iter()
                .zip(&day.partials)
                .map(|(t, p)| TaskJson {
                    label: &t.label,
                    accel_ms2: t.accel_ms2,
                    hours: t.hours,
                    freq_hz: t.freq_hz,
                    source: t.source.as_deref(),
                    a8_ms2: p.a8_ms2,
                    points: p.points,
                    hours_to_action: p.hours_to_action,
                    hours_to_limit: p.hours_to_limit,
                })
                .collect(),
            a8_ms2: day.a8_ms2,
            points: day.points,
            verdict: day.verdict,
            vwf_years: day.vwf_years,
            response: responses
                .iter()
                .map(|(label, r)| ResponseJson {
                    task: label,
                    freq_hz: r.motion.freq_hz,
                    wh_magnitude: r.motion.wh_magnitude,
                    accel_ms2: r.motion.accel_ms2,
                    weighted_accel_ms2: r.motion.weighted_accel_ms2,
                    handle_amplitude_m: r.motion.amplitude_m,
                    points: Ordered(
                        r.points
                            .iter()
                            .map(|p| (p.name.clone(), PointJson::new(&p.motion, p.informative)))
                            .collect(),
                    ),
                    impedance: ComplexJson {
                        re: r.impedance.re,
                        im: r.impedance.im,
                    },
                    absorbed_power_w: r.absorbed_power_w,
                    damper_power_w: Ordered(r.damper_power_w.clone()),
                    damper_power_sum_w: r.damper_power_sum_w(),
                })
                .collect(),
        }
    }
}
