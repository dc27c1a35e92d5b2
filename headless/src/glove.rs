//! `glove`: ISO 10819 on a model — each branch's band transmissibility,
//! TR_M, TR_H and the verdict, the power absorbed by the glove and by each
//! group with and without it, and (with `--tool`) the palm's informative
//! share of a tool's vibration.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;

use handarm::draw::number::{fixed, sig, trimmed};
use handarm::hav::exposure::ToneMotion;
use handarm::hav::tools::Tool;
use handarm::physics::iso10819::{self, BANDS_HZ, TR_H_LIMIT, TR_M_LIMIT, Transmissibility};
use handarm::physics::network::Network;
use handarm::physics::network::glove::{Glove, Gloved};
use handarm::physics::network::linear::Linear;
use handarm::physics::network::response::{Harmonic, Point};
use handarm::physics::response::PowerBasis;

use crate::output::write_json;

/// `glove`'s options.
#[derive(Debug, Args)]
pub struct GloveArgs {
    /// The glove material's stiffness, N/m (instead of `--glove FILE`).
    #[arg(
        long,
        value_name = "N/m",
        requires = "c",
        allow_negative_numbers = true
    )]
    k: Option<f64>,
    /// Its damping, N s/m.
    #[arg(
        long,
        value_name = "N s/m",
        requires = "k",
        allow_negative_numbers = true
    )]
    c: Option<f64>,
    /// The ISO 10819 palm adapter's mass, kg (default 0.015, an
    /// assumption: see docs/gloves.md; overrides a glove file's).
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    adapter_kg: Option<f64>,
    /// A tool preset: the palm's share of its vibration (informative).
    #[arg(long, value_name = "NAME")]
    tool: Option<String>,
    /// Write JSON (documented in docs/cli.md).
    #[arg(long)]
    json: bool,
}

impl GloveArgs {
    /// The glove: `--k`/`--c`, or the file of `--glove`, with
    /// `--adapter-kg` over either.
    pub fn glove(&self, file: Option<&PathBuf>) -> Result<Glove> {
        let mut glove = match (file, self.k, self.c) {
            (Some(_), Some(_), _) => {
                bail!("give the glove as --glove FILE or as --k and --c, not both")
            }
            (Some(path), None, _) => Glove::from_file(path)?,
            (None, Some(k), Some(c)) => {
                Glove::new(k, c, handarm::physics::network::glove::DEFAULT_ADAPTER_KG)?
            }
            _ => bail!("glove: give the glove as --glove FILE, or as --k K --c C"),
        };
        if let Some(kg) = self.adapter_kg {
            glove = Glove::new(glove.material.k, glove.material.c, kg).map(|g| Glove {
                groups: glove.groups.clone(),
                skin_kg: glove.skin_kg,
                ..g
            })?;
        }
        Ok(glove)
    }
}

#[derive(Serialize)]
struct GloveJson {
    model: String,
    glove: MaterialJson,
    bands: Vec<BandJson>,
    tr_m: f64,
    tr_h: f64,
    passes: bool,
    criteria: Criteria,
    branches: BTreeMap<String, BranchJson>,
    power_basis: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    exposure: Option<ExposureJson>,
}

#[derive(Serialize)]
struct MaterialJson {
    k: f64,
    c: f64,
    adapter_kg: f64,
    skin_kg: f64,
    groups: BTreeMap<String, [f64; 2]>,
}

#[derive(Serialize)]
struct Criteria {
    tr_m_max: f64,
    tr_h_max: f64,
    tr_m_hz: [f64; 2],
    tr_h_hz: [f64; 2],
}

#[derive(Serialize)]
struct BandJson {
    hz: f64,
    tr: BTreeMap<String, f64>,
    power: PowerJson,
}

#[derive(Serialize, Clone)]
struct PowerJson {
    bare: BTreeMap<String, f64>,
    gloved: BTreeMap<String, f64>,
}

#[derive(Serialize)]
struct BranchJson {
    element: String,
    tr_m: f64,
    tr_h: f64,
}

#[derive(Serialize)]
struct ExposureJson {
    tool: String,
    hz: f64,
    handle_a_hv_ms2: f64,
    palm_ratio: f64,
    palm_a_hw_ms2: f64,
    power_w: PowerJson,
    informative: &'static str,
}

/// Why the palm's weighted value is informative.
const INFORMATIVE: &str = "informative: ISO 5349-1 assesses the exposure at the handle; the palm's value is the tool's a_hv times the palm's TR at the tool's dominant frequency (one tone, so the Wh weighting is the same at both ends)";

/// [`iso10819::power_by_group`] as a map.
fn power_at(lin: &Linear, p: &Point, glove: &[usize], a: f64) -> BTreeMap<String, f64> {
    iso10819::power_by_group(lin, p, glove, a)
        .into_iter()
        .collect()
}

/// Both models' power at `hz` for amplitude `a(ω)`.
fn powers(
    (bare, gloved): (&Harmonic, &Harmonic),
    glove_elements: &[usize],
    hz: f64,
    a: impl Fn(f64) -> f64,
) -> Result<PowerJson> {
    let (bare_frf, gloved_frf) = (bare.at(hz)?, gloved.at(hz)?);
    let (pb, pg) = (bare_frf.point(0), gloved_frf.point(0));
    let amp = a(pb.omega_rad_s());
    Ok(PowerJson {
        bare: power_at(bare.linear(), &pb, &[], amp),
        gloved: power_at(gloved.linear(), &pg, glove_elements, amp),
    })
}

/// A branch's key in the JSON: its group, or `GROUP:ELEMENT` where the
/// group has several contacts.
fn branch_key(t: &Transmissibility, b: &iso10819::Branch) -> String {
    let shared = t.branches.iter().filter(|o| o.group == b.group).count() > 1;
    if shared {
        format!("{}:{}", b.group, b.element)
    } else {
        b.group.clone()
    }
}

/// `glove` on `network` (named `origin`).
pub fn run(
    args: &GloveArgs,
    glove: &Glove,
    network: &Network,
    origin: &str,
    out: &mut Vec<u8>,
) -> Result<()> {
    let gloved = glove.apply(network)?;
    let t = iso10819::transmissibility(&gloved)?;
    let harmonics = (
        Harmonic::new(&Linear::new(network)),
        Harmonic::new(&Linear::new(&gloved.network)),
    );
    let elements: Vec<usize> = gloved.contacts.iter().map(|c| c.glove).collect();
    let per_accel = |w: f64| PowerBasis::Acceleration.displacement_per_unit_m(w);
    let mut bands = Vec::new();
    for (i, &hz) in BANDS_HZ.iter().enumerate() {
        bands.push(BandJson {
            hz,
            tr: t
                .branches
                .iter()
                .map(|b| (branch_key(&t, b), b.tr[i]))
                .collect(),
            power: powers((&harmonics.0, &harmonics.1), &elements, hz, per_accel)?,
        });
    }
    let exposure = match &args.tool {
        Some(name) => Some(exposure(
            name,
            &gloved,
            (&harmonics.0, &harmonics.1),
            &elements,
        )?),
        None => None,
    };
    let json = GloveJson {
        model: origin.to_owned(),
        glove: MaterialJson {
            k: glove.material.k,
            c: glove.material.c,
            adapter_kg: glove.adapter_kg,
            skin_kg: glove.skin_kg,
            groups: glove
                .groups
                .iter()
                .map(|(g, m)| (g.clone(), [m.k, m.c]))
                .collect(),
        },
        tr_m: t.tr_m,
        tr_h: t.tr_h,
        passes: t.passes,
        criteria: Criteria {
            tr_m_max: TR_M_LIMIT,
            tr_h_max: TR_H_LIMIT,
            tr_m_hz: [25.0, 200.0],
            tr_h_hz: [200.0, 1250.0],
        },
        branches: t
            .branches
            .iter()
            .map(|b| {
                let j = BranchJson {
                    element: b.element.clone(),
                    tr_m: b.tr_m,
                    tr_h: b.tr_h,
                };
                (branch_key(&t, b), j)
            })
            .collect(),
        power_basis: "per unit handle acceleration amplitude, W/(m/s^2)^2",
        bands,
        exposure,
    };
    if args.json {
        return write_json(out, &json);
    }
    table(out, &json, &t)
}

fn exposure(
    name: &str,
    gloved: &Gloved,
    harmonics: (&Harmonic, &Harmonic),
    elements: &[usize],
) -> Result<ExposureJson> {
    let tool = Tool::preset(name)?;
    let motion = ToneMotion::from_weighted(tool.accel_ms2, tool.freq_hz)
        .with_context(|| format!("--tool {name}"))?;
    let frf = harmonics.1.at(tool.freq_hz)?;
    let ratio = frf.point(0).h[gloved.palm().node].norm();
    Ok(ExposureJson {
        tool: name.to_owned(),
        hz: tool.freq_hz,
        handle_a_hv_ms2: tool.accel_ms2,
        palm_ratio: ratio,
        palm_a_hw_ms2: ratio * tool.accel_ms2,
        power_w: powers(harmonics, elements, tool.freq_hz, |_| motion.amplitude_m)?,
        informative: INFORMATIVE,
    })
}

/// The report: the bands, the averages and the verdict, the power, the
/// tool.
fn table(out: &mut Vec<u8>, j: &GloveJson, t: &Transmissibility) -> Result<()> {
    let mut s = String::new();
    let g = &j.glove;
    writeln!(
        s,
        "ISO 10819 glove transmissibility on {}: glove k = {} N/m, c = {} N s/m, palm adapter {} kg",
        j.model,
        trimmed(g.k, 6),
        trimmed(g.c, 6),
        trimmed(g.adapter_kg, 6)
    )?;
    for (name, [k, c]) in &g.groups {
        let (k, c) = (trimmed(*k, 6), trimmed(*c, 6));
        writeln!(s, "  under the {name}: k = {k} N/m, c = {c} N s/m")?;
    }
    let names: Vec<&str> = t.branches.iter().map(|b| b.group.as_str()).collect();
    write!(s, "\n{:>8}", "Hz")?;
    for n in &names {
        write!(s, " {:>10}", format!("TR {n}"))?;
    }
    writeln!(s)?;
    for (i, band) in j.bands.iter().enumerate() {
        write!(s, "{:>8}", band.hz)?;
        for b in &t.branches {
            write!(s, " {:>10}", fixed(b.tr[i], 4))?;
        }
        writeln!(s)?;
    }
    writeln!(s)?;
    for (i, b) in t.branches.iter().enumerate() {
        // The palm's branch comes first.
        let palm = if i == 0 { " (the ISO quantity)" } else { "" };
        writeln!(
            s,
            "{:<10} TR_M {} (25-200 Hz), TR_H {} (200-1250 Hz){palm}",
            b.group,
            fixed(b.tr_m, 3),
            fixed(b.tr_h, 3)
        )?;
    }
    let verdict = if t.passes {
        "passes: an anti-vibration glove by ISO 10819 (TR_M <= 0.90 and TR_H <= 0.60)"
    } else {
        "fails: not an anti-vibration glove by ISO 10819 (needs TR_M <= 0.90 and TR_H <= 0.60)"
    };
    writeln!(s, "verdict: {verdict}")?;
    power_table(&mut s, j)?;
    if let Some(e) = &j.exposure {
        writeln!(
            s,
            "\n{} at {} Hz: handle a_hv {} m/s², palm a_hw {} m/s² (TR {}; {})",
            e.tool,
            e.hz,
            sig(e.handle_a_hv_ms2, 3),
            sig(e.palm_a_hw_ms2, 3),
            fixed(e.palm_ratio, 3),
            e.informative
        )?;
        let line = |m: &BTreeMap<String, f64>| {
            columns(m)
                .into_iter()
                .map(|k| format!("{k} {}", sig(m[k], 3)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(s, "  power without the glove, W: {}", line(&e.power_w.bare))?;
        writeln!(
            s,
            "  power with the glove, W:    {}",
            line(&e.power_w.gloved)
        )?;
    }
    out.extend_from_slice(s.as_bytes());
    Ok(())
}

/// A power map's keys in table order: the groups, the glove, the total.
fn columns(m: &BTreeMap<String, f64>) -> Vec<&String> {
    let rank = |k: &str| match k {
        "total" => 2,
        "glove" => 1,
        _ => 0,
    };
    let mut keys: Vec<&String> = m.keys().collect();
    keys.sort_by_key(|k| rank(k));
    keys
}

/// The power per band, per unit handle acceleration: without the glove by
/// group, with it the glove's and each group's.
fn power_table(s: &mut String, j: &GloveJson) -> Result<()> {
    let Some(first) = j.bands.first() else {
        return Ok(());
    };
    writeln!(
        s,
        "\ntime-averaged power {}: without the glove | with the glove",
        j.power_basis
    )?;
    let bare = columns(&first.power.bare);
    let gloved = columns(&first.power.gloved);
    write!(s, "{:>8}", "Hz")?;
    for k in &bare {
        write!(s, " {:>10}", k)?;
    }
    write!(s, " |")?;
    for k in &gloved {
        write!(s, " {:>10}", k)?;
    }
    writeln!(s)?;
    for band in &j.bands {
        write!(s, "{:>8}", band.hz)?;
        for k in &bare {
            write!(s, " {:>10}", sig(band.power.bare[*k], 3))?;
        }
        write!(s, " |")?;
        for k in &gloved {
            write!(s, " {:>10}", sig(band.power.gloved[*k], 3))?;
        }
        writeln!(s)?;
    }
    Ok(())
}
