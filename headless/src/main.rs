//! `handarm-headless`: the hand-arm model's analyses on the command line.
//!
//! Every subcommand but `models` reads one model (`--preset NAME`,
//! `--model NAME|FILE` or the seed arm's `--params FILE`, default preset
//! `report`; `--set KEY=VALUE` overrides a value) and runs one analysis of
//! the library: it writes a readable table, JSON or CSV to stdout, or, for
//! `render` and `figures`, image files. Any error in the user's
//! input is one line on stderr and exit code 2, with nothing on stdout.

mod args;
mod calibrate;
mod check_linear;
mod exposure;
mod figures;
mod glove;
mod network;
mod output;
mod render;
mod sweep;

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use handarm::Params;
use handarm::physics::network::Network;
use handarm::physics::network::builtin::{self, Preset};
use handarm::physics::network::glove::Glove;
use handarm::physics::response::{PowerBasis, log_spaced};
use handarm::physics::simulate::SimOptions;

/// Vibration of the human hand-arm system holding a power tool.
#[derive(Debug, Parser)]
#[command(name = "handarm-headless", version, about, long_about = None)]
struct Cli {
    #[command(flatten)]
    source: ParamSource,
    #[command(subcommand)]
    command: Command,
}

/// Where the model comes from.
#[derive(Debug, Args)]
struct ParamSource {
    /// A built-in preset (`models` lists them): report (the reference
    /// arm), undamped, iso10068-zh, iso10068-c2-xh, -yh, -zh (ISO 10068
    /// Annex C model 2), report-fingers.
    #[arg(long, global = true, value_name = "NAME", conflicts_with_all = ["params", "model"])]
    preset: Option<String>,
    /// A seed-arm parameter file (flat keys m1 … theta_eq, SI units; may
    /// start with `preset = "report"` and override keys).
    #[arg(long, global = true, value_name = "FILE", conflicts_with = "model")]
    params: Option<PathBuf>,
    /// A model file (TOML: bodies, elements, rigid masses, a link; see
    /// docs/models.md), or a built-in model or preset by name.
    #[arg(long, global = true, value_name = "NAME|FILE")]
    model: Option<String>,
    /// Override one value, KEY=VALUE (repeatable): keys as `model show`
    /// writes them (BODY.mass, ELEMENT.k, ELEMENT.c, RIGID.mass, LINK.kt,
    /// …), or on the seed arm its flat names m1 … theta_eq.
    #[arg(long = "set", global = true, value_name = "KEY=VALUE", value_parser = args::setting)]
    set: Vec<args::Setting>,
    /// Wear a glove (a glove file: `k`, `c`, `adapter_kg`, `[groups.NAME]
    /// k, c`; docs/gloves.md): every command runs on the gloved model, and
    /// `glove` evaluates this glove on the bare one.
    #[arg(long, global = true, value_name = "FILE")]
    glove: Option<PathBuf>,
}

/// Output format of a table-producing command.
#[derive(Debug, Args)]
#[group(multiple = false)]
struct Format {
    /// Write JSON (documented in docs/cli.md).
    #[arg(long)]
    json: bool,
    /// Write CSV with a header row.
    #[arg(long)]
    csv: bool,
}

impl Format {
    /// Which writer the flags ask for.
    fn kind(&self) -> network::FrfFormat {
        if self.json {
            network::FrfFormat::Json
        } else if self.csv {
            network::FrfFormat::Csv
        } else {
            network::FrfFormat::Table
        }
    }
}

/// `frf`'s frequencies: the list given, or the log-spaced sweep.
fn frequencies(
    hz: Option<Vec<f64>>,
    (from_hz, to_hz, points): (f64, f64, usize),
) -> Result<Vec<f64>> {
    Ok(match hz {
        Some(list) if list.is_empty() => bail!("--hz: give at least one frequency"),
        Some(list) => list,
        None => log_spaced(from_hz, to_hz, points).context("--from-hz/--to-hz/--points")?,
    })
}

/// `frf --power-per`: the handle amplitude the damper power is reckoned per.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PowerPer {
    /// Per unit handle acceleration amplitude, W/(m/s²)².
    Accel,
    /// Per unit handle velocity amplitude, W/(m/s)².
    Velocity,
    /// For a handle displacement amplitude (--amplitude-m), W.
    Displacement,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The built-in models and their presets.
    Models {
        /// Write JSON instead of the list.
        #[arg(long)]
        json: bool,
    },
    /// One model as a model file that `--model FILE` reads back.
    Model {
        #[command(subcommand)]
        action: ModelAction,
    },
    /// Undamped and damped modes: frequencies, damping ratios, shapes, MAC.
    #[command(allow_negative_numbers = true)]
    Modes {
        /// Write JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Harmonic response to handle motion: transmissibilities, shoulder
    /// motion, impedance, apparent mass and power per damper.
    #[command(allow_negative_numbers = true)]
    Frf {
        /// Start of a log-spaced sweep, Hz.
        #[arg(long, value_name = "F", default_value_t = 1.0, conflicts_with = "hz")]
        from_hz: f64,
        /// End of the sweep, Hz.
        #[arg(
            long,
            value_name = "F",
            default_value_t = 1000.0,
            conflicts_with = "hz"
        )]
        to_hz: f64,
        /// Number of sweep points.
        #[arg(long, value_name = "N", default_value_t = 100, conflicts_with = "hz")]
        points: usize,
        /// Explicit frequencies instead of a sweep, Hz, comma-separated.
        #[arg(long, value_name = "F1,F2,…", value_delimiter = ',')]
        hz: Option<Vec<f64>>,
        /// What the damper power is per: accel (W per (m/s²)² of handle
        /// acceleration amplitude), velocity (W per (m/s)²) or displacement
        /// (W for the displacement amplitude --amplitude-m).
        #[arg(long, value_name = "BASIS", value_enum, default_value_t = PowerPer::Accel)]
        power_per: PowerPer,
        /// With --power-per displacement: the handle displacement amplitude,
        /// m [default: 0.001].
        #[arg(long, value_name = "A", value_parser = args::positive)]
        amplitude_m: Option<f64>,
        #[command(flatten)]
        format: Format,
    },
    /// Nonlinear time simulation under a prescribed handle motion.
    #[command(allow_negative_numbers = true)]
    Simulate {
        /// Handle motion: sine:amp=0.001,hz=50 · sines:amp=A1/A2,hz=F1/F2 ·
        /// chirp:amp=0.001,from=10,to=500 · step:amp=0.001[,rise=0.005,at=0] ·
        /// csv:path=FILE[,scale=1] · free:mode=1,amp=0.001
        #[arg(long, value_name = "SPEC")]
        excitation: String,
        /// Length of the run, s.
        #[arg(long, value_name = "S")]
        duration: f64,
        /// Output sample rate, Hz.
        #[arg(long, value_name = "F", default_value_t = 1000.0)]
        sample_hz: f64,
        /// Integrate the linearised equations instead (for comparison).
        #[arg(long)]
        linear: bool,
        /// Relative error tolerance of the integrator.
        #[arg(long, value_name = "TOL", default_value_t = 1e-9)]
        rtol: f64,
        #[command(flatten)]
        format: Format,
    },
    /// Every figure and table of the parameter set for a report, in one
    /// directory: PNG, SVG and PDF figures, mode GIFs, CSV/Markdown/LaTeX
    /// tables, index.md and the figures.json manifest.
    #[command(allow_negative_numbers = true)]
    Figures(figures::FiguresArgs),
    /// Animate a mode or a simulated trajectory as a GIF, PNG frames, or a still.
    #[command(allow_negative_numbers = true)]
    Render(render::RenderArgs),
    /// Daily hand-arm vibration exposure of a tool or a day's tasks: A(8),
    /// HSE points, time to the action and limit values, and what the
    /// vibration does to the arm.
    #[command(allow_negative_numbers = true)]
    Exposure(exposure::ExposureArgs),
    /// Modes as one parameter varies, each curve following one physical
    /// mode by the mass-weighted MAC.
    #[command(allow_negative_numbers = true)]
    Sweep(sweep::SweepArgs),
    /// The driving-point impedance against the ISO 10068 reference band, band
    /// by band: inside or outside the limits, the fraction inside, the
    /// r.m.s. misfit.
    Iso10068(calibrate::IsoArgs),
    /// Identify parameters from measured driving-point data or the ISO
    /// 10068 mean: fitted values, standard errors, correlation,
    /// identifiability, residuals.
    #[command(allow_negative_numbers = true)]
    Fit(calibrate::FitArgs),
    /// Release the nonlinear arm in one damped mode and compare its measured
    /// decay rate and frequency with the eigenvalue.
    #[command(allow_negative_numbers = true)]
    CheckLinear(check_linear::CheckLinearArgs),
    /// ISO 10819 glove transmissibility: each branch's TR in the 18 bands
    /// 25-1250 Hz, TR_M, TR_H and the verdict, the power absorbed by the
    /// glove and each group with and without it, a tool's vibration at
    /// the palm.
    Glove(glove::GloveArgs),
}

#[derive(Debug, Subcommand)]
enum ModelAction {
    /// Print a built-in model or preset as a model file; without NAME, the
    /// model that --preset, --model or --params and --set give.
    Show {
        /// A built-in model or preset.
        name: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match args::one_line(&e) {
            // A value the parsers refuse: one line, as every input error.
            Some(line) => {
                eprintln!("error: {line}");
                return ExitCode::from(2);
            }
            // Usage, help and version: clap's own report and exit code.
            None => e.exit(),
        },
    };
    if draws(&cli.command)
        && let Some(code) = handarm::runtime_dir::rerun_with_private_dir()
    {
        return code;
    }
    let mut out = Vec::new();
    match run(cli, &mut out) {
        Ok(()) => {
            // Output is built whole before any of it is written, so an
            // error never leaves half a table on stdout.
            let mut stdout = io::stdout().lock();
            match stdout.write_all(&out).and_then(|()| stdout.flush()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: cannot write the output: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// Whether `command` creates a GPU instance (and so meets the Vulkan
/// loader's start-up noise, see [`handarm::runtime_dir`]).
fn draws(command: &Command) -> bool {
    match command {
        Command::Render(_) => true,
        Command::Figures(args) => args.draws(),

        Command::Sweep(args) => args.draws(),
        _ => false,
    }
}

/// The model and a phrase naming where it came from, `--set` applied,
/// and `--glove` put on where `wear`.
fn load_model(source: &ParamSource, wear: bool) -> Result<(Network, String)> {
    let (network, origin) = load_bare(source)?;
    let Some(path) = source.glove.as_ref().filter(|_| wear) else {
        return Ok((network, origin));
    };
    let glove = Glove::from_file(path)?;
    let gloved = glove.apply(&network)?;
    Ok((
        gloved.network,
        format!("{origin} with the glove {}", path.display()),
    ))
}

/// The model of [`load_model`] without the glove. The seed arm from a
/// parameter file or a seed preset is [`Network::seed`], named after the
/// preset.
fn load_bare(source: &ParamSource) -> Result<(Network, String)> {
    let of = |preset: Preset, name: Option<&str>| match preset {
        Preset::Seed(p) => Network::seed(&p, name),
        Preset::Network(n) => n,
    };
    let (mut network, origin) = match (&source.preset, &source.params, &source.model) {
        (_, Some(path), _) => (
            Network::seed(&Params::from_file(path)?, None),
            format!("file {}", path.display()),
        ),
        (_, _, Some(model)) => {
            let path = std::path::Path::new(model);
            if path.is_file() || builtin::load(model).is_err() && model.ends_with(".toml") {
                (
                    Network::from_file(path)?,
                    format!("file {}", path.display()),
                )
            } else {
                let preset = builtin::load(model)
                    .map_err(|e| anyhow::anyhow!("--model {model}: no such file, and {e}"))?;
                (of(preset, Some(model)), format!("model `{model}`"))
            }
        }
        (Some(name), None, None) => (
            of(
                builtin::load(name).map_err(|e| anyhow::anyhow!("--preset: {e}"))?,
                Some(name),
            ),
            format!("preset `{name}`"),
        ),
        (None, None, None) => (
            Network::seed(&Params::preset("report")?, Some("report")),
            "preset `report`".to_owned(),
        ),
    };
    if source.set.is_empty() {
        return Ok((network, origin));
    }
    let mut said = Vec::new();
    for setting in &source.set {
        network = network.with_setting(&setting.key, setting.value, "--set")?;
        said.push(format!("{} = {}", setting.key, setting.text));
    }
    Ok((network, format!("{origin} with {}", said.join(", "))))
}

/// What `frf --power-per` and `--amplitude-m` ask the damper power per.
fn power_spec(per: PowerPer, amplitude_m: Option<f64>) -> Result<output::PowerSpec> {
    Ok(match (per, amplitude_m) {
        (PowerPer::Displacement, a) => output::PowerSpec::for_displacement(a.unwrap_or(0.001)),
        (_, Some(_)) => bail!(
            "--amplitude-m sets the displacement of --power-per displacement; with --power-per accel (the default) or velocity the power is per unit amplitude"
        ),
        (PowerPer::Accel, None) => output::PowerSpec::per_unit(PowerBasis::Acceleration),
        (PowerPer::Velocity, None) => output::PowerSpec::per_unit(PowerBasis::Velocity),
    })
}

/// The parameter set's name in figure captions: the preset's name, or the
/// file's path.
fn set_name(source: &ParamSource) -> String {
    let base = match (&source.preset, &source.params, &source.model) {
        (_, Some(path), _) => path.display().to_string(),
        (_, _, Some(model)) => model.clone(),
        (Some(name), None, None) => name.clone(),
        (None, None, None) => "report".to_owned(),
    };
    let base = if source.set.is_empty() {
        base
    } else {
        let set: Vec<_> = source
            .set
            .iter()
            .map(|s| format!("{}={}", s.key, s.text))
            .collect();
        format!("{base} ({})", set.join(", "))
    };
    match &source.glove {
        Some(path) => format!("{base} with the glove {}", path.display()),
        None => base,
    }
}

fn run(cli: Cli, out: &mut Vec<u8>) -> Result<()> {
    if let Command::Models { json } = cli.command {
        return network::models(out, json);
    }
    if let Command::Model {
        action: ModelAction::Show { name: Some(name) },
    } = &cli.command
    {
        return network::show(out, &builtin::show(name)?);
    }
    if on_a_glove(&cli) {
        return run_on_glove(cli, out);
    }
    let (network, origin) = load_model(&cli.source, true)?;
    let set = set_name(&cli.source);
    analyse(cli.command, &network, (&set, &origin), out)
}

/// Whether the command works on a glove rather than wearing one:
/// `glove`, `figures --glove FILE` (the glove's figures beside the gloved
/// model's), `fit --glove-data`.
fn on_a_glove(cli: &Cli) -> bool {
    match &cli.command {
        Command::Glove(_) => true,
        Command::Figures(_) => cli.source.glove.is_some(),
        Command::Fit(args) => args.glove_data.is_some(),
        _ => false,
    }
}

/// The commands of [`on_a_glove`], each on the bare model.
fn run_on_glove(cli: Cli, out: &mut Vec<u8>) -> Result<()> {
    let (bare, origin) = load_model(&cli.source, false)?;
    match cli.command {
        Command::Glove(args) => {
            let glove = args.glove(cli.source.glove.as_ref())?;
            glove::run(&args, &glove, &bare, &origin, out)
        }
        Command::Figures(args) => {
            let path = cli.source.glove.as_ref().context("figures --glove")?;
            let glove = Glove::from_file(path)?;
            let gloved = glove.apply(&bare)?;
            let origin = format!("{origin} with the glove {}", path.display());
            let set = set_name(&cli.source);
            figures::run_gloved(args, (&glove, &gloved), (&set, &origin), out)
        }
        Command::Fit(args) => {
            // The glove is what is fitted: on the bare model.
            let start = args.glove_start(bare, cli.source.glove.as_ref())?;
            calibrate::run_fit(args, start, &origin, out)
        }
        _ => bail!("{}: not a glove command", command_name(&cli.command)),
    }
}

/// Each command's one run, on any model: `set` names it in figure
/// captions, `origin` in tables.
fn analyse(
    command: Command,
    n: &Network,
    (set, origin): (&str, &str),
    out: &mut Vec<u8>,
) -> Result<()> {
    if matches!(
        command,
        Command::Iso10068(_) | Command::Fit(_) | Command::Exposure(_)
    ) && !n.touches_handle()
    {
        bail!(
            "{origin}: no element joins the handle, so the handle drives nothing and the driving-point impedance is that of the rigid masses alone; `{}` needs a handle contact",
            command_name(&command)
        );
    }
    match command {
        Command::Model { .. } => {
            // The seed arm, wherever it came from, takes the flat keys too.
            let note = match n.as_seed() {
                Some(_) => format!(
                    "# The seed arm from {origin} as a model file; the flat keys m1 ... theta_eq\n# work on it as aliases.\n"
                ),
                None => String::new(),
            };
            network::show(out, &format!("{note}{}", n.to_toml()))
        }
        Command::Modes { json } => network::modes(out, origin, n, json),
        Command::Frf {
            from_hz,
            to_hz,
            points,
            hz,
            power_per,
            amplitude_m,
            format,
        } => {
            let power = power_spec(power_per, amplitude_m)?;
            let hz = frequencies(hz, (from_hz, to_hz, points))?;
            network::frf(out, origin, n, &hz, power, format.kind())
        }
        Command::Iso10068(args) => calibrate::run_iso(args, n, origin, out),
        Command::Exposure(args) => exposure::run(args, n, origin, out),
        Command::Simulate {
            excitation,
            duration,
            sample_hz,
            linear,
            rtol,
            format,
        } => {
            let opts = SimOptions {
                duration_s: duration,
                sample_hz,
                linear,
                rtol,
            };
            network::simulate(out, (origin, &excitation), n, &opts, format.kind())
        }
        Command::Fit(args) => calibrate::run_fit(args, n.clone(), origin, out),
        Command::Sweep(args) => sweep::run(args, n, origin, out),
        Command::Figures(args) => figures::run(args, n, (set, origin), out),
        Command::CheckLinear(args) => check_linear::run(args, n, origin, out),
        Command::Render(args) => render::run(args, n, origin),
        Command::Models { .. } | Command::Glove(_) => unreachable!("handled in main"),
    }
}

/// The subcommand's name as typed.
fn command_name(command: &Command) -> &'static str {
    match command {
        Command::Models { .. } => "models",
        Command::Model { .. } => "model",
        Command::Modes { .. } => "modes",
        Command::Frf { .. } => "frf",
        Command::Simulate { .. } => "simulate",
        Command::Figures(_) => "figures",
        Command::Render(_) => "render",
        Command::Exposure(_) => "exposure",
        Command::Sweep(_) => "sweep",
        Command::Iso10068(_) => "iso10068",
        Command::Fit(_) => "fit",
        Command::CheckLinear(_) => "check-linear",
        Command::Glove(_) => "glove",
    }
}
