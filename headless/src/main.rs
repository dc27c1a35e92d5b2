//! `handarm-headless`: the hand-arm model's analyses on the command line.
//!
//! Every subcommand reads one parameter set (`--preset NAME` or
//! `--params FILE`, default preset `report`), runs one analysis of the
//! library, and writes a readable table, JSON or CSV to stdout. Any error in
//! the user's input is one line on stderr and exit code 2, with nothing on
//! stdout.

mod calibrate;
mod check_linear;
mod exposure;
mod figures;

mod output;
mod render;
mod runtime_dir;
mod sweep;

use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use handarm::physics::excitation::Excitation;
use handarm::physics::response::{Harmonic, PowerBasis, log_spaced};
use handarm::physics::simulate::{SimOptions, simulate};
use handarm::{Model, Modes, Params};

/// Vibration of the human hand-arm system holding a power tool.
#[derive(Debug, Parser)]
#[command(name = "handarm-headless", version, about, long_about = None)]
struct Cli {
    #[command(flatten)]
    source: ParamSource,
    #[command(subcommand)]
    command: Command,
}

/// Where the parameters come from.
#[derive(Debug, Args)]
struct ParamSource {
    /// A shipped parameter set: report (the reference arm), undamped, or
    /// iso10068-zh (the report arm calibrated to the ISO 10068 zh mean).
    #[arg(long, global = true, value_name = "NAME", conflicts_with = "params")]
    preset: Option<String>,
    /// A TOML parameter file (flat keys m1 … theta_eq, SI units; may start
    /// with `preset = "report"` and override keys).
    #[arg(long, global = true, value_name = "FILE")]
    params: Option<PathBuf>,
}

/// Output format of a table-producing command.
#[derive(Debug, Args)]
#[group(multiple = false)]
struct Format {
    /// Write JSON (documented in the README).
    #[arg(long)]
    json: bool,
    /// Write CSV with a header row.
    #[arg(long)]
    csv: bool,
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
        #[arg(long, value_name = "A")]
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if draws(&cli.command)
        && let Some(code) = runtime_dir::rerun_with_private_dir()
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
/// loader's start-up noise, see [`runtime_dir`]).
fn draws(command: &Command) -> bool {
    match command {
        Command::Render(_) => true,
        Command::Figures(args) => args.draws(),

        Command::Sweep(args) => args.draws(),
        _ => false,
    }
}

/// The parameters and a phrase naming where they came from.
fn load_params(source: &ParamSource) -> Result<(Params, String)> {
    Ok(match (&source.preset, &source.params) {
        (_, Some(path)) => (Params::from_file(path)?, format!("file {}", path.display())),
        (Some(name), None) => (Params::preset(name)?, format!("preset `{name}`")),
        (None, None) => (Params::preset("report")?, "preset `report`".to_owned()),
    })
}

/// What `frf --power-per` and `--amplitude-m` ask the damper power per.
fn power_spec(per: PowerPer, amplitude_m: Option<f64>) -> Result<output::PowerSpec> {
    Ok(match (per, amplitude_m) {
        (PowerPer::Displacement, a) => {
            let a = a.unwrap_or(0.001);
            if !(a.is_finite() && a > 0.0) {
                bail!("--amplitude-m {a}: must be a finite number > 0 (m)");
            }
            output::PowerSpec::for_displacement(a)
        }
        (_, Some(_)) => bail!(
            "--amplitude-m sets the displacement of --power-per displacement; with --power-per accel (the default) or velocity the power is per unit amplitude"
        ),
        (PowerPer::Accel, None) => output::PowerSpec::per_unit(PowerBasis::Acceleration),
        (PowerPer::Velocity, None) => output::PowerSpec::per_unit(PowerBasis::Velocity),
    })
}

/// `frf` at the frequencies `hz`, as a table, JSON or CSV.
fn frf(
    model: &Model,
    hz: &[f64],
    power: output::PowerSpec,
    format: &Format,
    origin: &str,
    out: &mut Vec<u8>,
) -> Result<()> {
    let points = Harmonic::new(model).sweep(hz)?;
    if format.json {
        output::write_json(out, &output::FrfJson::new(&points, power))
    } else if format.csv {
        output::frf_csv(out, &points, power)
    } else {
        output::frf_table(out, origin, &points, power)
    }
}

/// The parameter set's name in figure captions: the preset's name, or the
/// file's path.
fn set_name(source: &ParamSource) -> String {
    match (&source.preset, &source.params) {
        (_, Some(path)) => path.display().to_string(),
        (Some(name), None) => name.clone(),
        (None, None) => "report".to_owned(),
    }
}

fn run(cli: Cli, out: &mut Vec<u8>) -> Result<()> {
    let (params, origin) = load_params(&cli.source)?;
    let model = Model::new(params);
    match cli.command {
        Command::Modes { json } => {
            let lin = model.linearise();
            let modes = Modes::of(&lin)?;
            if json {
                output::write_json(out, &output::ModesJson::new(&params, &lin, &modes))?;
            } else {
                output::modes_table(out, &origin, &params, &lin, &modes)?;
            }
        }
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
            let hz = match hz {
                Some(list) if list.is_empty() => bail!("--hz: give at least one frequency"),
                Some(list) => list,
                None => log_spaced(from_hz, to_hz, points).context("--from-hz/--to-hz/--points")?,
            };
            frf(&model, &hz, power, &format, &origin, out)?;
        }
        Command::Render(args) => render::run(args, params, &origin)?,
        Command::Figures(args) => {
            figures::run(args, params, (&set_name(&cli.source), &origin), out)?
        }

        Command::Simulate {
            excitation,
            duration,
            sample_hz,
            linear,
            rtol,
            format,
        } => {
            let spec = Excitation::parse(&excitation, duration)?;
            let opts = SimOptions {
                duration_s: duration,
                sample_hz,
                linear,
                rtol,
            };
            let tr = simulate(&model, &spec, &opts)?;
            if format.json {
                output::write_json(out, &output::TrajectoryJson::new(&tr))?;
            } else if format.csv {
                output::trajectory_csv(out, &tr)?;
            } else {
                output::trajectory_summary(out, &origin, &excitation, &opts, params.theta_eq, &tr)?;
            }
        }
        Command::Exposure(args) => exposure::run(args, &model, &origin, out)?,
        Command::Sweep(args) => sweep::run(args, &params, &origin, out)?,
        Command::CheckLinear(args) => check_linear::run(args, &model, &origin, out)?,
        Command::Iso10068(args) => calibrate::run_iso(args, &model, &origin, out)?,
        Command::Fit(args) => calibrate::run_fit(args, params, &origin, out)?,
    }
    Ok(())
}
