//! `handarm-headless iso10068` and `fit`: the model's driving-point
//! impedance against the ISO 10068 reference band, and its parameters
//! identified from measured data or the ISO mean
//! ([`handarm::hav::iso10068`], [`handarm::physics::fit`]).

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use handarm::draw::figure::captions;
use handarm::hav::iso10068::{Axis, Comparison, compare};
use handarm::physics::fit::{FitModel, FitOptions, FitReport, FreeParam, Target, fit};
use handarm::physics::iso10819::{self, GloveFit, GloveKey};
use handarm::physics::measured::{DrivingPointData, TransmissibilityData};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::{Key, Network};
use handarm::physics::params::readable_number;
use serde::Serialize;

use crate::args::{self, AxisArg, KeyRange};
use crate::output::write_json;
use crate::render::{progress_bar, write_bytes};
use handarm::draw::number::{Digits, cell, fixed, sig};

/// Options of `iso10068`.
#[derive(Debug, Args)]
pub struct IsoArgs {
    /// The ISO 5349-1 direction to compare with: zh (along the forearm, the
    /// seed arm's x in the standard posture), xh or yh [default: the model
    /// file's `axis`, else zh].
    #[arg(long, value_name = "AXIS", value_enum)]
    axis: Option<AxisArg>,
    /// Write JSON instead of the table.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct BandJson {
    hz: f64,
    model_abs: f64,
    model_deg: f64,
    iso_mean_abs: f64,
    iso_lower_abs: f64,
    iso_upper_abs: f64,
    iso_mean_deg: f64,
    iso_lower_deg: f64,
    iso_upper_deg: f64,
    inside_abs: bool,
    inside_deg: bool,
}

#[derive(Serialize)]
struct IsoJson {
    axis: &'static str,
    bands: Vec<BandJson>,
    inside_fraction_abs: f64,
    inside_fraction_deg: f64,
    rms_ln_abs: f64,
    rms_phase_deg: f64,
}

fn iso_json(c: &Comparison) -> IsoJson {
    IsoJson {
        axis: c.axis.name(),
        bands: c
            .bands
            .iter()
            .map(|b| BandJson {
                hz: b.band.hz,
                model_abs: b.model_abs,
                model_deg: b.model_deg,
                iso_mean_abs: b.band.abs_mean,
                iso_lower_abs: b.band.abs_lower,
                iso_upper_abs: b.band.abs_upper,
                iso_mean_deg: b.band.deg_mean,
                iso_lower_deg: b.band.deg_lower,
                iso_upper_deg: b.band.deg_upper,
                inside_abs: b.inside_abs,
                inside_deg: b.inside_deg,
            })
            .collect(),
        inside_fraction_abs: c.inside_fraction_abs,
        inside_fraction_deg: c.inside_fraction_deg,
        rms_ln_abs: c.rms_ln_abs,
        rms_phase_deg: c.rms_phase_deg,
    }
}

fn mark(inside: bool) -> &'static str {
    if inside { "in " } else { "OUT" }
}

/// `iso10068` of a network: its own axis unless `--axis` says otherwise.
pub fn run_iso(args: IsoArgs, network: &Network, origin: &str, out: &mut Vec<u8>) -> Result<()> {
    let (axis, note) = match (&args.axis, network.axis()) {
        (Some(axis), own) => {
            let axis = Axis::from(*axis);
            let own = own.map_or("gives no axis".to_owned(), |a| format!("says {}", a.name()));
            (
                axis,
                format!(
                    "the handle's axis taken as ISO's {}; the model file {own}",
                    axis.name()
                ),
            )
        }
        (None, Some(axis)) => (axis, format!("the model file's axis, {}", axis.name())),
        (None, None) => (
            Axis::Zh,
            "the model file gives no axis: taken as zh".to_owned(),
        ),
    };
    let c = compare(&Linear::new(network), axis)?;
    write_iso(&c, args.json, origin, &note, out)
}

fn write_iso(
    c: &Comparison,
    json: bool,
    origin: &str,
    note: &str,
    out: &mut Vec<u8>,
) -> Result<()> {
    if json {
        return write_json(out, &iso_json(c));
    }
    writeln!(
        out,
        "ISO 10068 {}: driving-point impedance Z = F/v of {origin} against the reference band",
        c.axis.name()
    )?;
    writeln!(out, "({note})\n")?;
    writeln!(
        out,
        "{:>6}  {:>9} {:>7} {:>7} {:>7}     {:>8} {:>6} {:>6} {:>6}",
        "f Hz", "|Z| N s/m", "mean", "lower", "upper", "phase °", "mean", "lower", "upper"
    )?;
    for b in &c.bands {
        let r = &b.band;
        writeln!(
            out,
            "{:>6}  {} {:>7} {:>7} {:>7} {} {:>8} {:>6} {:>6} {:>6} {}",
            readable_number(r.hz),
            cell(b.model_abs, 9, Digits::Places(1)),
            r.abs_mean,
            r.abs_lower,
            r.abs_upper,
            mark(b.inside_abs),
            fixed(b.model_deg, 1),
            r.deg_mean,
            r.deg_lower,
            r.deg_upper,
            mark(b.inside_deg),
        )?;
    }
    writeln!(
        out,
        "\ninside the band: {}\nr.m.s. misfit against the mean: {}",
        captions::band_inside(c),
        captions::band_misfit(c)
    )?;
    Ok(())
}

/// Options of `fit`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("target").required(true).args(["data", "iso", "glove_data"]))]
pub struct FitArgs {
    /// Measured driving-point data: a CSV with hz and z_abs,z_deg or
    /// z_re,z_im or m_abs,m_deg or m_re,m_im, and optionally weight (see
    /// fit in docs/cli.md).
    #[arg(long, value_name = "FILE.csv")]
    data: Option<PathBuf>,
    /// Fit the ISO 10068 mean of this axis instead: zh, xh or yh.
    #[arg(long, value_name = "AXIS", value_enum, conflicts_with = "data")]
    iso: Option<AxisArg>,
    /// Fit a glove instead (ISO 10819): a rig's palm transmissibility, a
    /// CSV of hz,tr and optionally weight; the keys glove.k, glove.c
    /// (the default --free) and glove.adapter_kg, starting from --glove
    /// FILE where given (docs/gloves.md).
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["data", "iso"])]
    pub glove_data: Option<PathBuf>,
    /// The palm adapter's mass, kg, with --glove-data (fixed unless
    /// glove.adapter_kg is in --free; default the glove file's, or 0.015).
    #[arg(long, value_name = "KG", requires = "glove_data")]
    pub adapter_kg: Option<f64>,
    /// The parameters to fit, comma-separated keys (e.g. k1,c1,m1;
    /// glove.k,glove.c by default with --glove-data).
    #[arg(long, value_name = "KEY,KEY,…", value_delimiter = ',')]
    free: Vec<String>,
    /// Bounds of a free parameter, KEY=LO..HI in its SI unit (default: a
    /// factor 100 either way of its starting value, within its range).
    #[arg(long, value_name = "KEY=LO..HI", value_parser = args::bounds)]
    bounds: Vec<KeyRange>,
    /// Write the fitted model as a model file (`--model FILE` loads it).
    #[arg(long, value_name = "FITTED.toml")]
    out: Option<PathBuf>,
    /// Starts of the iteration (the given values, then points spread over
    /// the bounds).
    #[arg(long, value_name = "N", default_value_t = FitOptions::default().starts, value_parser = args::starts)]
    starts: usize,
    /// Iterations of one start at most.
    #[arg(long, value_name = "N", default_value_t = FitOptions::default().max_iterations, value_parser = args::up_to_1e5)]
    max_iterations: usize,
    /// Write JSON instead of the report.
    #[arg(long)]
    json: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// What `fit` needs of a model beyond the fit itself: its keys by name,
/// its values as JSON, and its file.
pub trait FitOutput: FitModel {
    /// The key named `name`.
    fn parse_key(&self, name: &str) -> Option<Self::Key>;
    /// The key names, for messages.
    fn key_names(&self) -> String;
    /// Every value, for the JSON.
    type Values: Serialize;
    /// Every value, for the JSON.
    fn values_json(&self) -> Self::Values;
    /// The model as a file `--params` or `--model` reads back.
    fn file_text(&self) -> String;
    /// The log of the quantity matched: `ln|Z|`, or a glove's `ln TR`.
    fn ln_quantity(&self) -> &'static str {
        "ln|Z|"
    }
    /// Whether its phase is matched.
    fn phase(&self) -> bool {
        true
    }
}

impl FitOutput for GloveFit {
    fn parse_key(&self, name: &str) -> Option<GloveKey> {
        GloveKey::from_name(name)
    }
    fn key_names(&self) -> String {
        GloveKey::ALL.map(GloveKey::name).join(", ")
    }
    type Values = std::collections::BTreeMap<String, f64>;
    fn values_json(&self) -> Self::Values {
        GloveKey::ALL
            .into_iter()
            .map(|k| (k.name().to_owned(), self.value(k)))
            .collect()
    }
    fn file_text(&self) -> String {
        self.glove.to_toml()
    }
    fn ln_quantity(&self) -> &'static str {
        "ln TR"
    }
    fn phase(&self) -> bool {
        false
    }
}

impl FitOutput for Network {
    fn parse_key(&self, name: &str) -> Option<Key> {
        self.key(name)
    }
    fn key_names(&self) -> String {
        let names: Vec<String> = self.keys().into_iter().map(|k| self.key_name(k)).collect();
        let aliases = match self.as_seed() {
            Some(_) => " (or the seed arm's flat names m1 ... theta_eq)",
            None => "",
        };
        format!("{}{aliases}", names.join(", "))
    }
    type Values = std::collections::BTreeMap<String, f64>;
    fn values_json(&self) -> Self::Values {
        self.keys()
            .into_iter()
            .map(|k| (self.key_name(k), self.get(k)))
            .collect()
    }
    fn file_text(&self) -> String {
        self.to_toml()
    }
}

impl FitArgs {
    /// The glove fit's model: `bare` with the glove of `file` (or a
    /// default start, k = 30000 N/m and c = 30 N s/m, a soft glove
    /// material), `--adapter-kg` over its adapter.
    pub fn glove_start(&self, bare: Network, file: Option<&PathBuf>) -> Result<GloveFit> {
        use handarm::physics::network::glove::{DEFAULT_ADAPTER_KG, Glove};
        let mut glove = match file {
            Some(path) => Glove::from_file(path)?,
            None => Glove::new(30000.0, 30.0, DEFAULT_ADAPTER_KG)?,
        };
        if let Some(kg) = self.adapter_kg {
            let checked = Glove::new(glove.material.k, glove.material.c, kg)?;
            glove.adapter_kg = checked.adapter_kg;
        }
        glove.apply(&bare)?;
        Ok(GloveFit { bare, glove })
    }
}

/// The key of `--bounds`, checked against the model.
fn bound_key<M: FitOutput>(model: &M, bound: &KeyRange) -> Result<M::Key> {
    model.parse_key(&bound.key).with_context(|| {
        format!(
            "--bounds {}: unknown parameter `{}`; the keys are {}",
            bound.text,
            bound.key,
            model.key_names()
        )
    })
}

/// The free parameters with their bounds.
fn free_params<M: FitOutput>(args: &FitArgs, params: &M) -> Result<Vec<FreeParam<M::Key>>> {
    let mut free = Vec::new();
    let glove_default = ["glove.k".to_owned(), "glove.c".to_owned()];
    let names = match (args.free.is_empty(), args.glove_data.is_some()) {
        (true, true) => &glove_default[..],
        (true, false) => bail!("--free: give the parameters to fit, e.g. --free k1,c1,m1"),
        (false, _) => &args.free[..],
    };
    for name in names {
        let key = params.parse_key(name.trim()).with_context(|| {
            format!(
                "--free {name}: unknown parameter; the keys are {}",
                params.key_names()
            )
        })?;
        free.push(FreeParam::around_in(
            key,
            params.value(key),
            params.key_range(key),
        ));
    }
    for bound in &args.bounds {
        let key = bound_key(params, bound)?;
        let Some(f) = free.iter_mut().find(|f| f.key == key) else {
            bail!(
                "--bounds {}: `{}` is not a free parameter (--free)",
                bound.text,
                params.key_name(key)
            );
        };
        (f.lower, f.upper) = (bound.from, bound.to);
    }
    Ok(free)
}

#[derive(Serialize)]
struct FreeJson {
    key: String,
    value: f64,
    std_error: Option<f64>,
    initial: f64,
    lower: f64,
    upper: f64,
    at_bound: bool,
    identifiable: bool,
}

#[derive(Serialize)]
struct ResidualJson {
    hz: f64,
    ln_abs: f64,
    phase_deg: f64,
}

#[derive(Serialize)]
struct FitJson<P> {
    params: P,
    free: Vec<FreeJson>,
    correlation: Vec<Vec<Option<f64>>>,
    rms_ln_abs: f64,
    rms_phase_deg: f64,
    rms_ln_abs_before: f64,
    rms_phase_deg_before: f64,
    iterations: usize,
    converged: bool,
    condition: f64,
    residuals: Vec<ResidualJson>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn fit_json<M: FitOutput>(r: &FitReport<M>) -> FitJson<M::Values> {
    let n = r.free.len();
    FitJson {
        params: r.params.values_json(),
        free: r
            .free
            .iter()
            .map(|f| FreeJson {
                key: r.params.key_name(f.key),
                value: f.value,
                std_error: finite(f.std_error),
                initial: f.initial,
                lower: f.lower,
                upper: f.upper,
                at_bound: f.at_bound,
                identifiable: f.identifiable,
            })
            .collect(),
        correlation: (0..n)
            .map(|i| (0..n).map(|k| finite(r.correlation[(i, k)])).collect())
            .collect(),
        rms_ln_abs: r.rms_ln_abs,
        rms_phase_deg: r.rms_phase_deg,
        rms_ln_abs_before: r.rms_ln_abs_before,
        rms_phase_deg_before: r.rms_phase_deg_before,
        iterations: r.iterations,
        converged: r.converged,
        condition: r.condition,
        residuals: r
            .residuals
            .iter()
            .map(|x| ResidualJson {
                hz: x.hz,
                ln_abs: x.ln_abs,
                phase_deg: x.phase_deg,
            })
            .collect(),
    }
}

/// The correlation matrix of the estimates, "–" where undefined.
fn write_correlation<M: FitOutput>(out: &mut Vec<u8>, r: &FitReport<M>, w: usize) -> Result<()> {
    writeln!(out, "\ncorrelation of the estimates:")?;
    write!(out, "{:<w$}", "")?;
    let cw = r
        .free
        .iter()
        .map(|f| r.params.key_name(f.key).chars().count())
        .max()
        .unwrap_or(0)
        .max(7);
    for f in &r.free {
        let name = r.params.key_name(f.key);
        write!(out, " {:>cw$}", name)?;
    }
    writeln!(out)?;
    for (i, f) in r.free.iter().enumerate() {
        write!(out, "{:<w$}", r.params.key_name(f.key))?;
        for k in 0..r.free.len() {
            let c = r.correlation[(i, k)];
            if c.is_finite() {
                write!(out, " {:>cw$}", fixed(c, 3))?;
            } else {
                write!(out, " {:>cw$}", "–")?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}

fn write_report<M: FitOutput>(
    out: &mut Vec<u8>,
    r: &FitReport<M>,
    what: &str,
    origin: &str,
) -> Result<()> {
    let q = r.params.ln_quantity();
    let matched = if r.params.phase() {
        format!("{q} and phase")
    } else {
        format!("{q} (a modulus: no phase)")
    };
    writeln!(
        out,
        "Fit of {origin} to {what}: {matched}, Levenberg-Marquardt in log-parameters\n"
    )?;
    // Key column: the seed's 9, or the longest network key.
    let w = r
        .free
        .iter()
        .map(|f| r.params.key_name(f.key).chars().count())
        .max()
        .unwrap_or(0)
        .max(9);
    writeln!(
        out,
        "{:<w$} {:>11} {:>11} {:>11} {:>7}  {:>11} {:>11}  note",
        "key", "initial", "fitted", "std error", "rel", "lower", "upper"
    )?;
    for f in &r.free {
        let note = match (f.identifiable, f.at_bound) {
            (_, true) => "at a bound: the data push it further; widen --bounds or fix it",
            (false, false) => "NOT IDENTIFIABLE from these data: do not trust this value",
            (true, false) => "",
        };
        let (se, rel) = if f.std_error.is_finite() {
            (
                cell(f.std_error, 11, Digits::Significant(3)),
                format!("{:>6}%", fixed(100.0 * f.std_error / f.value, 1)),
            )
        } else {
            (format!("{:>11}", "∞"), format!("{:>7}", "–"))
        };
        writeln!(
            out,
            "{:<w$} {} {} {se} {rel}  {} {}  {note}",
            r.params.key_name(f.key),
            cell(f.initial, 11, Digits::Significant(5)),
            cell(f.value, 11, Digits::Significant(5)),
            cell(f.lower, 11, Digits::Significant(3)),
            cell(f.upper, 11, Digits::Significant(3)),
        )?;
    }
    write_correlation(out, r, w)?;
    let phase = (r.params.phase()).then_some((r.rms_phase_deg_before, r.rms_phase_deg));
    writeln!(
        out,
        "\nr.m.s. misfit: {}",
        captions::fit_misfit(q, (r.rms_ln_abs_before, r.rms_ln_abs), phase)
    )?;
    writeln!(
        out,
        "{} after {} iterations (best of {} starts); Jacobian condition {}",
        if r.converged {
            "converged"
        } else {
            "NOT converged (iteration bound)"
        },
        r.iterations,
        r.starts,
        sig(r.condition, 4)
    )?;
    let phase_head = if r.params.phase() { "phase °" } else { "" };
    writeln!(
        out,
        "\nresiduals (model − data):\n{:>9} {:>9} {:>9}",
        "f Hz", q, phase_head
    )?;
    for x in &r.residuals {
        let phase = if r.params.phase() {
            cell(x.phase_deg, 9, Digits::Places(2))
        } else {
            String::new()
        };
        writeln!(
            out,
            "{} {} {phase}",
            cell(x.hz, 9, Digits::Significant(4)),
            cell(x.ln_abs, 9, Digits::Places(4)),
        )?;
    }
    Ok(())
}

/// Runs `fit`.
pub fn run_fit<M: FitOutput>(
    args: FitArgs,
    params: M,
    origin: &str,
    out: &mut Vec<u8>,
) -> Result<()> {
    if let Some(p) = &args.out {
        crate::render::check_output_path("--out", p, "toml")?;
    }
    let free = free_params(&args, &params)?;
    let (target, what) = match (&args.data, &args.iso) {
        _ if args.glove_data.is_some() => {
            let path = args.glove_data.as_ref().expect("checked");
            let data = TransmissibilityData::from_file(path)?;
            (
                iso10819::target(&data),
                format!("the glove transmissibility of {}", path.display()),
            )
        }
        (Some(path), _) => (
            Target::from_data(&DrivingPointData::from_file(path)?),
            format!("the data of {}", path.display()),
        ),
        (None, Some(axis)) => {
            let axis = Axis::from(*axis);
            (
                Target::iso(axis),
                format!("the ISO 10068 {} mean", axis.name()),
            )
        }
        (None, None) => bail!("give --data FILE, --iso AXIS or --glove-data FILE"),
    };
    let opts = FitOptions {
        max_iterations: args.max_iterations,
        starts: args.starts,
    };
    let bar = progress_bar(args.quiet, opts.starts, "starts");
    bar.set_message("fitting");
    let report = fit(&params, &target, &free, &opts, |p| {
        bar.set_position(p.start as u64);
        true
    })?;
    bar.finish_and_clear();
    if let Some(path) = &args.out {
        let phase = if report.params.phase() {
            format!(", phase {} deg", fixed(report.rms_phase_deg, 2))
        } else {
            String::new()
        };
        let mut text = format!(
            "# fitted by handarm-headless fit to {what} from {origin}: r.m.s. {} {}{phase}\n",
            report.params.ln_quantity(),
            sig(report.rms_ln_abs, 4),
        );
        text += &report.params.file_text();
        write_bytes(path, text.as_bytes())?;
    }
    if args.json {
        write_json(out, &fit_json(&report))
    } else {
        write_report(out, &report, &what, origin)
    }
}
