//! `handarm-headless figures`: every figure and table of one model for a
//! report, in one directory: the mode stills and strobes, the
//! harmonic-response plots, the mode sweep (and, with `--simulate`, a
//! trajectory and its energy account) in each format asked for, the mode
//! GIFs, the tables as CSV, Markdown and LaTeX, `index.md` (a report draft
//! embedding all of it) and `figures.json` (the manifest).
//!
//! Everything is computed and drawn before the directory is committed: it
//! appears complete, or not at all.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use handarm::draw::export::movie::{Exporter, write_scene_png};
use handarm::draw::export::{AtomicDir, check_replaceable_dir};
use handarm::draw::figure::captions;
use handarm::draw::figure::glove::{glove_figure, glove_table};
use handarm::draw::figure::model::{mode_figures, oscillating_modes, response_figures};
use handarm::draw::figure::table::{Table, modes_table, params_table};
use handarm::draw::figure::{self, Figure, FigureKind, ImpedanceReference, PrintSize};
use handarm::draw::number::trimmed;
use handarm::draw::render::Gpu;
use handarm::draw::scene::ViewOptions;
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion, UNIT_PEAK_M};
use handarm::draw::scene::drawing::ModelDrawing;
use handarm::draw::vector::{pdf, svg};
use handarm::hav::iso10068::Axis;
use handarm::physics::excitation::Excitation;
use handarm::physics::iso10819;
use handarm::physics::measured::DrivingPointData;
use handarm::physics::modal::{Modes, network_modes};
use handarm::physics::network::Network;
use handarm::physics::network::dynamics::simulate;
use handarm::physics::network::glove::{Glove, Gloved};
use handarm::physics::network::linear::Linear;
use handarm::physics::simulate::SimOptions;
use handarm::physics::sweep::{sweep_modes, sweep_values};
use serde::Serialize;

use crate::args::{self, IsoAxisArg, KeyRange};
use crate::render::{reading, write_bytes};
use handarm::draw::scene::shown::{Extras, Motion};

/// Options of `figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// The directory to write. It is created whole when everything is
    /// written; an existing one is replaced only if it holds nothing but
    /// files a `figures` run writes.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Formats of the figures, comma-separated: png, svg, pdf.
    #[arg(
        long,
        value_name = "LIST",
        value_enum,
        value_delimiter = ',',
        ignore_case = true,
        default_value = "png,svg,pdf"
    )]
    formats: Vec<Format>,
    /// Printed width of every figure, mm (85: one column of a journal
    /// page; 170: the full width).
    #[arg(long, value_name = "W", default_value_t = PrintSize::DEFAULT_WIDTH_MM)]
    width_mm: f64,
    /// Printed height, mm [default: 2/3 of the width; figures with two
    /// stacked panels are drawn 1.5 times as high].
    #[arg(long, value_name = "H")]
    height_mm: Option<f64>,
    /// Resolution of the PNGs, pixels per inch.
    #[arg(long, value_name = "D", default_value_t = PrintSize::DEFAULT_DPI)]
    dpi: f64,
    /// No mode GIFs.
    #[arg(long)]
    no_gif: bool,
    /// Also simulate the nonlinear arm under this handle motion (see
    /// `simulate --help`) and add its q(t) and energy figures.
    #[arg(long, value_name = "SPEC", requires = "duration")]
    simulate: Option<String>,
    /// Length of the simulation, s.
    #[arg(long, value_name = "S", requires = "simulate")]
    duration: Option<f64>,
    /// The ISO 10068 band behind the impedance figure: zh (along the
    /// forearm, the seed arm's x in the standard posture), xh, yh or none
    /// [default: the model file's axis, else zh].
    #[arg(long, value_name = "AXIS", value_enum)]
    iso_axis: Option<IsoAxisArg>,
    /// Measured driving-point data (the CSV of `fit --data`) drawn over the
    /// impedance figure: with `--model FITTED.toml` from `fit --out`, the
    /// data beside the fit.
    #[arg(long, value_name = "FILE.csv")]
    data: Option<PathBuf>,
    /// The mode sweep's parameter and range, KEY=FROM..TO (SI units; any
    /// model's keys as `model show` writes them, or the seed arm's flat
    /// names) [default: a model's first link's rest angle over 0.3..2.8;
    /// without a link, no sweep unless asked].
    #[arg(long, value_name = "KEY=A..B", value_parser = args::sweep_range)]
    sweep: Option<KeyRange>,
}

impl FiguresArgs {
    /// Whether the GPU is needed (PNGs or GIFs).
    pub fn draws(&self) -> bool {
        !self.no_gif || self.formats.contains(&Format::Png)
    }
}

/// A figure file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, ValueEnum)]
enum Format {
    /// Raster, at --dpi.
    Png,
    /// Vector, text as text.
    Svg,
    /// Vector, DejaVu Sans embedded.
    Pdf,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
            Format::Pdf => "pdf",
        }
    }
}

/// The formats asked for, each once, in the order png, svg, pdf.
fn formats(args: &FiguresArgs) -> Vec<Format> {
    let set: BTreeSet<Format> = args.formats.iter().copied().collect();
    set.into_iter().collect()
}

/// The sweep when none is asked for, on a model with a link: its rest
/// angle over 0.3..2.8 rad (the seed arm's theta_eq).
const REST_ANGLE_SWEEP: (f64, f64) = (0.3, 2.8);

/// The key of `--sweep`, by `key` (`None`: no such key).
fn sweep_key<K>(range: &KeyRange, key: impl Fn(&str) -> Option<K>) -> Result<(K, f64, f64)> {
    let k = key(&range.key)
        .with_context(|| format!("--sweep {}: unknown parameter `{}`", range.text, range.key))?;
    Ok((k, range.from, range.to))
}

/// Points of the mode sweep.
const SWEEP_POINTS: usize = 26;
/// Frames of a mode GIF (one cycle), and its size.
const GIF_FRAMES: usize = 48;
const GIF_SIZE: [u32; 2] = [640, 480];
/// Largest drawn displacement of a GIF, m on the drawing's scale.
const GIF_AMPLITUDE_M: f64 = 0.035;

/// One manifest entry.
#[derive(Debug, Serialize)]
struct Entry {
    file: String,
    kind: &'static str,
    format: &'static str,
    caption: String,
}

/// The stems of the plots a `figures` run writes (besides `mode-N`,
/// `strobe-N`, `sweep-KEY` and a network's `bode-NAME`).
const PLOT_STEMS: [&str; 13] = [
    "bode-x1",
    "bode-x2",
    "bode-x3",
    "bode-y3",
    "bode-theta3",
    "impedance",
    "apparent-mass",
    "transmissibility",
    "damper-power",
    "impedance-shares",
    "group-power",
    "trajectory",
    "energy",
];

/// Whether `name` is a file a `figures` run writes, for the check that an
/// existing directory is a figure set (and may be replaced).
fn is_figure_file(name: &str) -> bool {
    let Some((stem, ext)) = name.rsplit_once('.') else {
        return false;
    };
    let numbered = |prefix: &str| {
        stem.strip_prefix(prefix)
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    };
    match ext {
        "png" | "svg" | "pdf" => {
            numbered("mode-")
                || numbered("strobe-")
                || PLOT_STEMS.contains(&stem)
                || ["sweep-", "bode-"].iter().any(|prefix| {
                    stem.strip_prefix(prefix)
                        .is_some_and(|k| !k.is_empty() && k.bytes().all(key_byte))
                })
        }
        "gif" => numbered("mode-"),
        "csv" | "md" | "tex" => ["modes", "params"].contains(&stem) || name == "index.md",
        "json" => stem == "figures",
        _ => false,
    }
}

/// A byte of a key or coordinate name (`palm-contact.k`, `upper-arm.x`).
fn key_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b"-_.".contains(&b)
}

/// Everything of one set, computed before anything is written.
struct Set {
    figures: Vec<Figure>,
    /// The linearised model and its modes, for the mode GIFs.
    linkage: (Linear, Modes),
    /// The modes, the values (and a glove's band values): stem, kind,
    /// table, caption.
    tables: Vec<(&'static str, FigureKind, Table, String)>,
    /// `index.md`'s sentence on what the model is.
    about: String,
}

/// The ISO band behind the impedance figure: `--iso-axis`, else the
/// model's own axis, else zh.
fn iso_band(args: &FiguresArgs, model_axis: Option<Axis>) -> Option<Axis> {
    match args.iso_axis {
        None => Some(model_axis.unwrap_or(Axis::Zh)),
        Some(a) => a.axis(),
    }
}

/// The measured data of `--data`, with its file's name.
fn measured(args: &FiguresArgs) -> Result<Option<(String, DrivingPointData)>> {
    Ok(match &args.data {
        Some(path) => Some((
            path.display().to_string(),
            DrivingPointData::from_file(path)?,
        )),
        None => None,
    })
}

/// What `index.md` says a network is: its bodies, rigid masses, elements,
/// link and groups.
fn about_model(n: &Network) -> String {
    let names = |v: Vec<&str>| v.join(", ");
    let mut parts = vec![format!(
        "bodies {}",
        names(n.bodies().iter().map(|b| b.name.as_str()).collect())
    )];
    if !n.links().is_empty() {
        parts.push(format!(
            "the rotating link {}",
            names(n.links().iter().map(|l| l.name.as_str()).collect())
        ));
    }
    if !n.rigids().is_empty() {
        parts.push(format!(
            "rigid masses {} (moving with the handle)",
            names(n.rigids().iter().map(|r| r.name.as_str()).collect())
        ));
    }
    parts.push(format!(
        "elements {}",
        names(n.elements().iter().map(|e| e.name.as_str()).collect())
    ));
    format!(
        "the model is the lumped network {}: {}; groups {}, driven by the handle's motion x0{}",
        n.name().unwrap_or("of the model file"),
        parts.join("; "),
        n.groups().join(", "),
        n.axis().map_or(String::new(), |a| format!(
            " along ISO 5349-1's {}",
            a.name()
        ))
    )
}

/// Every figure and table of the model `n`, named `set` in captions.
fn build_set(args: &FiguresArgs, n: &Network, set: &str, size: &PrintSize) -> Result<Set> {
    let lin = Linear::new(n);
    let modes = network_modes(&lin)?;
    let data = measured(args)?;
    let reference = ImpedanceReference {
        band: iso_band(args, n.axis()),
        data: data.as_ref().map(|(name, d)| (name.as_str(), d)),
    };
    let mut figures = mode_figures(&lin, &modes, set, size)?;
    figures.extend(response_figures(&lin, &modes, set, size, &reference)?);
    let swept = match (&args.sweep, n.links().first()) {
        (Some(range), _) => Some(sweep_key(range, |k| n.key(k))?),
        (None, Some(link)) => {
            let rest = n.key(&format!("{}.rest_angle", link.name));
            rest.map(|k| (k, REST_ANGLE_SWEEP.0, REST_ANGLE_SWEEP.1))
        }
        (None, None) => None,
    };
    if let Some((key, from, to)) = swept {
        let name = n.key_name(key);
        let values = sweep_values(&name, from, to, SWEEP_POINTS, false)?;
        let sweep = sweep_modes(n, key, &values)?;
        figures.push(figure::sweep_figure(&sweep, n, set, size)?);
    }
    if let (Some(spec), Some(duration)) = (&args.simulate, args.duration) {
        let excitation = Excitation::parse_for(spec, duration, lin.dof())?;
        let opts = SimOptions {
            duration_s: duration,
            sample_hz: 2000.0_f64.min(20_000.0 / duration),
            linear: false,
            rtol: 1e-9,
        };
        let trajectory = simulate(&lin, &excitation, &opts)?;
        figures.extend(figure::trajectory_figures(
            &lin,
            &trajectory,
            set,
            spec,
            size,
        ));
    }
    let tables = vec![
        (
            "modes",
            FigureKind::TableModes,
            modes_table(&lin, &modes),
            captions::table_modes(set),
        ),
        (
            "params",
            FigureKind::TableParams,
            params_table(n),
            captions::table_params(set),
        ),
    ];
    Ok(Set {
        figures,
        linkage: (lin, modes),
        tables,
        about: about_model(n),
    })
}

/// Writes one figure in `format` into `dir`.
fn write_figure(dir: &Path, fig: &Figure, format: Format, gpu: Option<&Gpu>) -> Result<String> {
    let file = format!("{}.{}", fig.stem, format.extension());
    let path = dir.join(&file);
    let size_mm = fig.size.size_mm();
    match format {
        Format::Png => {
            let gpu = gpu.context("PNG output needs the GPU renderer")?;
            write_scene_png(gpu, &fig.scene, fig.size.pixels(), &path)?;
        }
        Format::Svg => svg::write_svg(&path, &fig.scene, size_mm)?,
        Format::Pdf => write_bytes(&path, &pdf::to_pdf(&fig.scene, size_mm)?)?,
    }
    Ok(file)
}

/// Writes mode `n`'s GIF (one cycle of `anim`, its undamped mode, drawn
/// as `drawing`, captioned `caption` in the manifest) into `dir`.
fn write_gif(
    dir: &Path,
    (anim, drawing): (ModeAnimation, ModelDrawing),
    (n, caption): (usize, String),
    origin: &str,
    gpu: &Gpu,
) -> Result<Entry> {
    let motion = Motion::Mode(anim);
    let reading = reading(&motion, origin, GIF_AMPLITUDE_M, GIF_FRAMES as f64 / 24.0);
    let scale = reading.scale;
    let mut exporter = Exporter::of(gpu, drawing, ViewOptions::default(), scale, GIF_SIZE)?;
    let file = format!("mode-{n}.gif");
    exporter.write_gif(
        &dir.join(&file),
        GIF_FRAMES,
        24.0,
        |k| {
            let t = motion.frame_time(k, GIF_FRAMES);
            motion.shown(t, Extras::None, &reading)
        },
        || {},
    )?;
    Ok(Entry {
        file,
        kind: FigureKind::ModeGif.name(),
        format: "gif",
        caption,
    })
}

/// Every oscillating mode's GIF of `lin` into `dir`.
fn write_gifs(
    dir: &Path,
    (lin, modes): &(Linear, Modes),
    (name, origin): (&str, &str),
    gpu: &Gpu,
) -> Result<Vec<Entry>> {
    let scale = GIF_AMPLITUDE_M / UNIT_PEAK_M;
    let drawing = ModelDrawing::new(lin.network.clone());
    let mut entries = Vec::new();
    for (n, u, d) in oscillating_modes(lin, modes) {
        let anim = ModeAnimation::of_mode(lin, modes, n, ModeMotion::Undamped)?;
        let caption = captions::mode_gif(name, n, u, d, scale);
        let pair = (anim, drawing.clone());
        entries.push(write_gif(dir, pair, (n, caption), origin, gpu)?);
    }
    Ok(entries)
}

/// Writes the modes and parameter tables into `dir`; returns their
/// entries and the Markdown of both for `index.md`.
fn write_tables(dir: &Path, set: &Set) -> Result<(Vec<Entry>, Vec<String>)> {
    let mut entries = Vec::new();
    let mut markdown = vec![String::new(); set.tables.len()];
    for (i, (stem, kind, table, caption)) in set.tables.iter().enumerate() {
        let md = table.to_markdown();
        let texts = [
            ("csv", table.to_csv()),
            ("md", md.clone()),
            ("tex", table.to_latex(caption, &format!("tab:{stem}"))),
        ];
        for (ext, text) in texts {
            let file = format!("{stem}.{ext}");
            write_bytes(&dir.join(&file), text.as_bytes())?;
            entries.push(Entry {
                file,
                kind: kind.name(),
                format: ext,
                caption: caption.clone(),
            });
        }
        markdown[i] = md;
    }
    Ok((entries, markdown))
}

/// `index.md`: a report draft embedding every figure (its PNG, else its
/// SVG) with its caption, and the tables.
fn index_markdown(name: &str, set: &Set, entries: &[Entry], tables: &[String]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# The hand-arm vibration model: parameter set {name}\n");
    let _ = writeln!(
        md,
        "Figures and tables written by `handarm-headless figures` (handarm {}). \
         Every number comes from the same analysis as `handarm-headless modes` and `frf`; \
         {}.\n",
        env!("CARGO_PKG_VERSION"),
        set.about
    );
    let _ = writeln!(
        md,
        "## Parameters\n\n*Table 1.* {}\n\n{}",
        set.tables[1].3, tables[1]
    );
    let _ = writeln!(
        md,
        "## Modes\n\n*Table 2.* {}\n\n{}",
        set.tables[0].3, tables[0]
    );
    if let (Some(t), Some(text)) = (set.tables.get(2), tables.get(2)) {
        let _ = writeln!(md, "## The glove\n\n*Table 3.* {}\n\n{text}", t.3);
    }
    let mut section = "";
    let mut number = 0;
    let mut shown = BTreeSet::new();
    for e in entries {
        let Some(stem) = e.file.rsplit_once('.').map(|(s, _)| s.to_owned()) else {
            continue;
        };
        let embeddable = matches!(e.format, "png" | "svg" | "gif");
        if !embeddable || e.kind.starts_with("table") || !shown.insert((stem.clone(), e.kind)) {
            continue;
        }
        // Each figure once, as PNG where there is one.
        let file = entries
            .iter()
            .find(|o| o.file == format!("{stem}.png"))
            .map_or(&e.file, |o| &o.file);
        let heading = match e.kind {
            "mode-still" | "mode-strobe" | "mode-gif" => "Mode shapes",
            "sweep" => "Modes against a parameter",
            "trajectory" | "energy" => "A simulated trajectory",
            "glove-tr" => "The glove",
            _ => "Harmonic response",
        };
        if heading != section {
            let _ = writeln!(md, "## {heading}\n");
            section = heading;
        }
        number += 1;
        let _ = writeln!(
            md,
            "![Figure {number}]({file})\n\n*Figure {number}.* {}\n",
            e.caption
        );
    }
    md
}

/// Runs `figures` on the model `n`: the mode stills, strobes and GIFs,
/// the frequency-domain figures, the sweep, the run asked for and the
/// tables; named `names.0` in captions (a preset's name or a file's path)
/// and `names.1` in the GIFs' titles; the summary line goes to `out`.
pub fn run(args: FiguresArgs, n: &Network, names: (&str, &str), out: &mut Vec<u8>) -> Result<()> {
    let size = print_size(&args)?;
    check_replaceable_dir(&args.out, is_figure_file).context("--out")?;
    let set = build_set(&args, n, names.0, &size)?;
    write_set(&args, &set, names, out)
}

/// `figures --glove FILE`: the gloved model's set, with the glove's TR
/// figure (`glove-tr`) and its band values (`glove.csv`, `.md`, `.tex`).
pub fn run_gloved(
    args: FiguresArgs,
    (glove, gloved): (&Glove, &Gloved),
    names: (&str, &str),
    out: &mut Vec<u8>,
) -> Result<()> {
    let size = print_size(&args)?;
    check_replaceable_dir(&args.out, is_figure_file).context("--out")?;
    let mut set = build_set(&args, &gloved.network, names.0, &size)?;
    let t = iso10819::transmissibility(gloved)?;
    let words = format!(
        "k = {} N/m, c = {} N s/m{}",
        trimmed(glove.material.k, 6),
        trimmed(glove.material.c, 6),
        if glove.groups.is_empty() {
            ""
        } else {
            ", other materials under some groups"
        }
    );
    set.figures.push(glove_figure(&t, names.0, &words, &size));
    set.tables.push((
        "glove",
        FigureKind::TableGlove,
        glove_table(&t),
        captions::table_glove(names.0),
    ));
    write_set(&args, &set, names, out)
}

fn print_size(args: &FiguresArgs) -> Result<PrintSize> {
    match args.height_mm {
        Some(h) => PrintSize::new(args.width_mm, h, args.dpi),
        None => PrintSize::with_width(args.width_mm, args.dpi),
    }
    .map_err(|e| anyhow::anyhow!("--width-mm/--height-mm/--dpi: {e}"))
}

/// Writes every file of `set` into a new directory, committed whole.
fn write_set(
    args: &FiguresArgs,
    set: &Set,
    (name, origin): (&str, &str),
    out: &mut Vec<u8>,
) -> Result<()> {
    let formats = formats(args);
    let gifs = !args.no_gif;
    let gpu = if gifs || formats.contains(&Format::Png) {
        Some(Gpu::headless()?)
    } else {
        None
    };
    let dir = AtomicDir::create(&args.out, is_figure_file).context("--out")?;
    let mut entries = Vec::new();
    for fig in &set.figures {
        for &format in &formats {
            entries.push(Entry {
                file: write_figure(dir.path(), fig, format, gpu.as_ref())?,
                kind: fig.kind.name(),
                format: format.extension(),
                caption: fig.caption.clone(),
            });
        }
    }
    if let (true, Some(gpu)) = (gifs, &gpu) {
        entries.extend(write_gifs(dir.path(), &set.linkage, (name, origin), gpu)?);
    }
    let (table_entries, tables) = write_tables(dir.path(), set)?;
    entries.extend(table_entries);
    write_bytes(
        &dir.path().join("index.md"),
        index_markdown(name, set, &entries, &tables).as_bytes(),
    )?;
    let manifest = serde_json::to_string_pretty(&serde_json::json!({ "figures": entries }))?;
    write_bytes(&dir.path().join("figures.json"), manifest.as_bytes())?;
    let count = entries.len() + 2;
    dir.commit()?;
    writeln!(
        out,
        "wrote {count} files to {} ({} figures; index.md, figures.json)",
        args.out.display(),
        set.figures.len()
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_figure_files_count_as_a_figure_set() {
        for ok in [
            "mode-1.png",
            "strobe-5.pdf",
            "mode-3.gif",
            "modes.tex",
            "index.md",
            "figures.json",
        ] {
            assert!(is_figure_file(ok), "{ok}");
        }
        for not in [
            "notes.md",
            "mode-.png",
            "mode-1.jpg",
            "thesis.tex",
            "figures.csv",
        ] {
            assert!(!is_figure_file(not), "{not}");
        }
    }
}
