//! Figures for reports: a picture at a printed size with its caption and
//! a file stem, built from the analyses of one parameter set.
//!
//! A [`Figure`] holds a [`Scene`] (the linkage in metres with its pens set
//! in points for the printed width, or a plot in points), so the GPU
//! renderer, the SVG and the PDF writer draw the same figure. The builders
//! here decide what each figure shows; [`captions`] says it in words.
//!
//! Frequency plots span [`BAND_HZ`] on a log axis, [`RESPONSE_POINTS`]
//! frequencies, with dashed lines at the damped natural frequencies
//! f_n = |λ|/2π of the oscillating damped modes inside the band (the
//! undamped ω can sit where a damped response has no peak).

use crate::draw::figure::table::damped_twins;
use crate::draw::scene::animate::{AnimationError, ModeAnimation, ModeMotion, UNIT_PEAK_M};
use crate::draw::scene::drawing::{Drawing, SeedDrawing};
use crate::draw::scene::shown::{second_extreme, strobe_overlays};
use crate::draw::scene::{self, Layout, MAX_SIDE, Overlay, Scene, ViewOptions};
use crate::physics::modal::{DampedMode, Modes, UndampedMode};
use crate::physics::model::Model;
use crate::physics::params::ParamsError;
use crate::physics::response::ResponseError;
use crate::physics::sweep::SweepError;

/// The frequency band of every response figure, Hz.
pub const BAND_HZ: [f64; 2] = [1.0, 1000.0];
/// Frequencies per response figure, log-spaced over [`BAND_HZ`].
pub const RESPONSE_POINTS: usize = 400;
/// Largest displacement drawn in a mode still or strobe, m on the drawing's
/// scale (as `handarm-headless render`'s default `--amplitude`).
pub const MODE_PEAK_DRAWN_M: f64 = 0.035;
/// Phases overlaid in a strobe still.
pub const STROBE_PHASES: usize = 7;

/// Why a figure could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    /// A print size outside its range.
    #[error("{what} {value}: {rule}")]
    Size {
        /// What was given, e.g. "print width".
        what: &'static str,
        /// The value given.
        value: f64,
        /// The rule broken.
        rule: String,
    },
    /// A mode that cannot be drawn (out of range, rigid-body).
    #[error(transparent)]
    Mode(#[from] AnimationError),
    /// The frequency response failed.
    #[error(transparent)]
    Response(#[from] ResponseError),
    /// The sweep's modes could not be paired.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A parameter set that is not valid.
    #[error(transparent)]
    Params(#[from] ParamsError),
}

/// The printed size of a figure and the resolution of its rasters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintSize {
    /// Width, mm.
    pub width_mm: f64,
    /// Height, mm.
    pub height_mm: f64,
    /// Raster resolution, dots per inch.
    pub dpi: f64,
}

const MM_PER_IN: f64 = 25.4;
const PT_PER_IN: f64 = 72.0;

impl PrintSize {
    /// One journal column.
    pub const DEFAULT_WIDTH_MM: f64 = 85.0;
    /// Raster resolution for print.
    pub const DEFAULT_DPI: f64 = 300.0;
    /// Height of a one-panel figure per unit width.
    pub const DEFAULT_ASPECT: f64 = 2.0 / 3.0;

    /// A validated size: width 20..=500 mm, height 10..=500 mm, dpi
    /// 50..=1200, and at most [`MAX_SIDE`] px a side; the error names the
    /// value and the rule.
    pub fn new(width_mm: f64, height_mm: f64, dpi: f64) -> Result<PrintSize, FigureError> {
        let check = |what, value: f64, lo: f64, hi: f64, unit: &str| {
            if value.is_finite() && (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(FigureError::Size {
                    what,
                    value,
                    rule: format!("must be from {lo} to {hi} {unit}"),
                })
            }
        };
        check("print width", width_mm, 20.0, 500.0, "mm")?;
        check("print height", height_mm, 10.0, 500.0, "mm")?;
        check("resolution", dpi, 50.0, 1200.0, "dpi")?;
        let size = PrintSize {
            width_mm,
            height_mm,
            dpi,
        };
        let [w, h] = size.pixels();
        if w.max(h) > MAX_SIDE {
            return Err(FigureError::Size {
                what: "resolution",
                value: dpi,
                rule: format!(
                    "{width_mm} x {height_mm} mm at {dpi} dpi is {w} x {h} px; each side must be at most {MAX_SIDE} px"
                ),
            });
        }
        Ok(size)
    }

    /// `width_mm` wide, [`PrintSize::DEFAULT_ASPECT`] of that high.
    pub fn with_width(width_mm: f64, dpi: f64) -> Result<PrintSize, FigureError> {
        PrintSize::new(width_mm, width_mm * Self::DEFAULT_ASPECT, dpi)
    }

    /// The raster size, px: round(mm / 25.4 · dpi), at least 1.
    pub fn pixels(&self) -> [u32; 2] {
        let px = |mm: f64| (mm / MM_PER_IN * self.dpi).round().max(1.0) as u32;
        [px(self.width_mm), px(self.height_mm)]
    }

    /// The size in points (1/72 in): the world size of a plot scene.
    pub fn points(&self) -> [f64; 2] {
        let pt = |mm: f64| mm / MM_PER_IN * PT_PER_IN;
        [pt(self.width_mm), pt(self.height_mm)]
    }

    /// Width and height, mm.
    pub fn size_mm(&self) -> [f64; 2] {
        [self.width_mm, self.height_mm]
    }

    /// The same width and dpi, `factor` times as high, within the limits
    /// of [`PrintSize::new`] (for stacked panels).
    pub(crate) fn taller(&self, factor: f64) -> PrintSize {
        let max_px_mm = MAX_SIDE as f64 / self.dpi * MM_PER_IN;
        PrintSize {
            height_mm: (self.height_mm * factor).min(500.0).min(max_px_mm),
            ..*self
        }
    }
}

impl Default for PrintSize {
    /// 85 x 56.7 mm at 300 dpi.
    fn default() -> PrintSize {
        PrintSize {
            width_mm: Self::DEFAULT_WIDTH_MM,
            height_mm: Self::DEFAULT_WIDTH_MM * Self::DEFAULT_ASPECT,
            dpi: Self::DEFAULT_DPI,
        }
    }
}

/// What a figure shows (the manifest's `kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FigureKind {
    /// A mode's two extremes.
    ModeStill,
    /// A mode's animation.
    ModeGif,
    /// Several phases of a mode overlaid.
    ModeStrobe,
    /// Magnitude and phase of one coordinate.
    Bode,
    /// Driving-point impedance.
    Impedance,
    /// Apparent mass.
    ApparentMass,
    /// Segment transmissibility.
    Transmissibility,
    /// Power per damper.
    DamperPower,
    /// A network's impedance by group.
    ImpedanceShares,
    /// A network's absorbed power by group.
    GroupPower,
    /// The mode sweep.
    Sweep,
    /// q(t) of a simulation.
    Trajectory,
    /// The energy account of a simulation.
    Energy,
    /// The modes table.
    TableModes,
    /// The parameter table.
    TableParams,
    /// A glove's band transmissibility (ISO 10819).
    GloveTr,
    /// Its band values.
    TableGlove,
}

impl FigureKind {
    /// The manifest's name of the kind.
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::ModeStill => "mode-still",
            FigureKind::ModeGif => "mode-gif",
            FigureKind::ModeStrobe => "mode-strobe",
            FigureKind::Bode => "bode",
            FigureKind::Impedance => "impedance",
            FigureKind::ApparentMass => "apparent-mass",
            FigureKind::Transmissibility => "transmissibility",
            FigureKind::DamperPower => "damper-power",
            FigureKind::ImpedanceShares => "impedance-shares",
            FigureKind::GroupPower => "group-power",
            FigureKind::Sweep => "sweep",
            FigureKind::Trajectory => "trajectory",
            FigureKind::Energy => "energy",
            FigureKind::TableModes => "table-modes",
            FigureKind::TableParams => "table-params",
            FigureKind::GloveTr => "glove-tr",
            FigureKind::TableGlove => "table-glove",
        }
    }
}

/// One figure: its picture at a printed size, its caption and file stem.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// What it shows.
    pub kind: FigureKind,
    /// File name without extension, e.g. "mode-1", "strobe-1", "bode-x1".
    pub stem: String,
    /// From [`captions`], plain UTF-8.
    pub caption: String,
    /// The printed size the scene is drawn for.
    pub size: PrintSize,
    /// The picture.
    pub scene: Scene,
}

/// Undamped mode `n` (1-based) and the damped mode of the same shape (the
/// assignment maximising the mass-weighted MAC over all modes), for a
/// caption ([`captions::mode_still`], [`captions::mode_gif`]); an error
/// for a mode number out of range.
pub fn mode_pair<'a>(
    model: &Model,
    modes: &'a Modes,
    n: usize,
) -> Result<(&'a UndampedMode, Option<&'a DampedMode>), FigureError> {
    let u = modes
        .undamped
        .get(n.wrapping_sub(1))
        .ok_or(AnimationError::NoSuchMode {
            mode: n,
            count: modes.undamped.len(),
        })?;
    let d = damped_twins(&model.linearise(), modes)
        .get(n - 1)
        .copied()
        .flatten()
        .and_then(|j| modes.damped.get(j));
    Ok((u, d))
}

/// `drawing` (the seed arm or a network) at `size` with `overlays` behind
/// `pose`, displacements drawn ×[`MODE_PEAK_DRAWN_M`]/[`UNIT_PEAK_M`]: the
/// picture of a mode still or strobe.
pub(crate) fn print_scene<D: Drawing>(
    drawing: &D,
    pose: &D::Pose,
    overlays: &[Overlay<D::Pose>],
    ghost: bool,
    size: &PrintSize,
) -> Scene {
    let [w_pt, h_pt] = size.points();
    let view = ViewOptions {
        ghost,
        print_width_pt: Some(w_pt),
        ..ViewOptions::default()
    };
    let scale = MODE_PEAK_DRAWN_M / UNIT_PEAK_M;
    drawing.scene(pose, overlays, &[], (&view, scale, w_pt / h_pt))
}

/// The seed arm of `model` as drawn in its figures.
fn seed_drawing(model: &Model) -> SeedDrawing {
    SeedDrawing {
        params: *model.params(),
        layout: Layout::default(),
    }
}

/// Undamped mode `n` (1-based) at its two extremes, the second in green,
/// over the undeformed arm: `handarm-headless render --mode N --png`'s
/// picture, sized for print. Stem `mode-N`.
pub fn mode_still(
    model: &Model,
    modes: &Modes,
    n: usize,
    set: &str,
    size: &PrintSize,
) -> Result<Figure, FigureError> {
    let (u, d) = mode_pair(model, modes, n)?;
    let anim = ModeAnimation::new(model, modes, n, ModeMotion::Undamped)?;
    let [a, b] = anim.extremes();
    let scale = MODE_PEAK_DRAWN_M / UNIT_PEAK_M;
    Ok(Figure {
        kind: FigureKind::ModeStill,
        stem: format!("mode-{n}"),
        caption: captions::mode_still(set, n, u, d, scale),
        size: *size,
        scene: print_scene(&seed_drawing(model), &a, &[second_extreme(b)], true, size),
    })
}

/// Undamped mode `n` (1-based) as [`STROBE_PHASES`] phases of half a cycle
/// overlaid, graded from red (one extreme) to green (the other), over the
/// undeformed arm in full colour: the print stand-in for the GIF. Stem
/// `strobe-N`.
pub fn mode_strobe(
    model: &Model,
    modes: &Modes,
    n: usize,
    set: &str,
    size: &PrintSize,
) -> Result<Figure, FigureError> {
    let (u, d) = mode_pair(model, modes, n)?;
    let anim = ModeAnimation::new(model, modes, n, ModeMotion::Undamped)?;
    let overlays = strobe_overlays(anim.strobe(STROBE_PHASES));
    let rest = scene::Pose::reference(model.params());
    let scale = MODE_PEAK_DRAWN_M / UNIT_PEAK_M;
    Ok(Figure {
        kind: FigureKind::ModeStrobe,
        stem: format!("strobe-{n}"),
        caption: captions::mode_strobe(set, n, u, d, STROBE_PHASES, scale),
        size: *size,
        scene: print_scene(&seed_drawing(model), &rest, &overlays, false, size),
    })
}

pub mod captions;
pub mod glove;
pub mod net;
pub mod plot;
mod response;
mod sweep;
pub mod table;
mod trajectory;

pub use response::*;
pub use sweep::*;
pub use trajectory::*;

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use super::*;
    use crate::draw::scene::Primitive;
    use crate::physics::params::ParamKey;
    use crate::physics::params::Params;
    use crate::physics::sweep::{sweep_modes, sweep_values};

    fn report() -> (Model, Modes) {
        let model = Model::new(Params::preset("report").expect("report"));
        let modes = Modes::of(&model.linearise()).expect("solves");
        (model, modes)
    }

    fn texts(s: &Scene) -> Vec<(String, f32)> {
        s.primitives
            .iter()
            .filter_map(|p| match p {
                Primitive::Text { text, size, .. } => Some((text.clone(), *size)),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn print_sizes_are_validated_with_the_rule() {
        let s = PrintSize::new(85.0, 60.0, 300.0).expect("valid");
        assert_eq!(s.pixels(), [1004, 709]);
        let [w, h] = s.points();
        assert!(
            (w - 240.94).abs() < 0.01 && (h - 170.08).abs() < 0.01,
            "{w} {h}"
        );
        assert_eq!(s.size_mm(), [85.0, 60.0]);
        let err = |w, h, d| PrintSize::new(w, h, d).expect_err("invalid").to_string();
        assert_eq!(
            err(10.0, 60.0, 300.0),
            "print width 10: must be from 20 to 500 mm"
        );
        assert_eq!(
            err(85.0, 600.0, 300.0),
            "print height 600: must be from 10 to 500 mm"
        );
        assert_eq!(
            err(85.0, 60.0, 20.0),
            "resolution 20: must be from 50 to 1200 dpi"
        );
        assert_eq!(
            err(85.0, f64::NAN, 300.0),
            "print height NaN: must be from 10 to 500 mm"
        );
        assert_eq!(
            err(500.0, 400.0, 1200.0),
            "resolution 1200: 500 x 400 mm at 1200 dpi is 23622 x 18898 px; each side must be at most 8192 px"
        );
        let d = PrintSize::default();
        assert_eq!((d.width_mm, d.dpi), (85.0, 300.0));
        assert!(PrintSize::new(d.width_mm, d.height_mm, d.dpi).is_ok());
    }

    #[test]
    fn kinds_have_the_manifest_names() {
        assert_eq!(FigureKind::ApparentMass.name(), "apparent-mass");
        assert_eq!(FigureKind::DamperPower.name(), "damper-power");
        assert_eq!(FigureKind::TableModes.name(), "table-modes");
        assert_eq!(FigureKind::ModeStrobe.name(), "mode-strobe");
    }

    #[test]
    fn response_figures_of_the_report_arm() {
        let (model, modes) = report();
        let size = PrintSize::default();
        let figs = response_figures(&model, &modes, "report", &size).expect("figures");
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        // y3 does not move at θ̃ = π/2: no Bode plot of rounding noise.
        assert_eq!(
            stems,
            [
                "bode-x1",
                "bode-x2",
                "bode-x3",
                "bode-theta3",
                "impedance",
                "apparent-mass",
                "transmissibility",
                "damper-power"
            ]
        );
        let kinds: Vec<&str> = figs.iter().map(|f| f.kind.name()).collect();
        assert_eq!(kinds[0], "bode");
        assert_eq!(
            &kinds[4..],
            [
                "impedance",
                "apparent-mass",
                "transmissibility",
                "damper-power"
            ]
        );
        for f in &figs {
            // Plot scenes are in points: the view is the printed size.
            let [w, h] = f.size.points();
            assert!((f.scene.view.max.x as f64 - w).abs() < 1e-3, "{}", f.stem);
            assert!((f.scene.view.max.y as f64 - h).abs() < 1e-3, "{}", f.stem);
            assert_eq!(f.scene.view.min, glam::Vec2::ZERO);
            for (t, size) in texts(&f.scene) {
                assert!((6.0..=8.5).contains(&size), "{}: {t} at {size} pt", f.stem);
            }
            assert!(
                f.caption.ends_with("Parameter set: report."),
                "{}",
                f.caption
            );
        }
        // Two-panel figures are drawn taller.
        assert!((figs[0].size.height_mm - 1.5 * size.height_mm).abs() < 1e-9);
        assert_eq!(figs[6].size, size);
        // The resonance markers are labelled by damped mode number.
        let labels: Vec<String> = texts(&figs[0].scene).into_iter().map(|t| t.0).collect();
        for n in ["1", "2", "3", "4", "5"] {
            assert!(labels.iter().any(|l| l == n), "marker {n}: {labels:?}");
        }
        let power: Vec<String> = texts(&figs[7].scene).into_iter().map(|t| t.0).collect();
        for name in ["c1", "c2", "c3", "c4", "ct3", "total"] {
            assert!(power.iter().any(|l| l == name), "{name}: {power:?}");
        }
        assert!(
            !power.iter().any(|l| l == "c5"),
            "c5 does no work at θ̃ = π/2"
        );
    }

    #[test]
    fn mode_figures_and_their_errors() {
        let (model, modes) = report();
        let size = PrintSize::default();
        let still = mode_still(&model, &modes, 1, "report", &size).expect("mode 1");
        assert_eq!(
            (still.stem.as_str(), still.kind),
            ("mode-1", FigureKind::ModeStill)
        );
        let f = modes.undamped[0].freq_hz;
        assert!(
            still.caption.contains(&format!("{f:.2} Hz undamped")),
            "{}",
            still.caption
        );
        let f_n = modes.damped[0].omega_n_rad_s / TAU;
        assert!(
            still.caption.contains(&format!("{f_n:.2} Hz")),
            "{}",
            still.caption
        );
        // The linkage in metres, its labels 7 pt of the printed width.
        let m_per_pt = still.scene.view.size().x / size.points()[0] as f32;
        let label = texts(&still.scene)
            .into_iter()
            .find(|t| t.0 == "m1")
            .expect("labelled");
        assert!(
            (label.1 / m_per_pt - 7.0).abs() < 1e-3,
            "{}",
            label.1 / m_per_pt
        );
        let aspect = still.scene.view.size().x / still.scene.view.size().y;
        assert!((aspect as f64 - size.width_mm / size.height_mm).abs() < 1e-4);
        let strobe = mode_strobe(&model, &modes, 5, "report", &size).expect("mode 5");
        assert_eq!(strobe.stem, "strobe-5");
        assert!(strobe.caption.contains("7 phases"), "{}", strobe.caption);
        for bad in [0, 6] {
            let e = mode_still(&model, &modes, bad, "report", &size).expect_err("no such mode");
            assert_eq!(
                e.to_string(),
                format!("mode {bad}: the model has modes 1 to 5")
            );
            assert!(mode_strobe(&model, &modes, bad, "report", &size).is_err());
        }
    }

    #[test]
    fn sweep_legend_names_modes() {
        let p = Params::preset("report").expect("report");
        let values = sweep_values(ParamKey::K1, 1e5, 4e5, 12, true).expect("values");
        let sweep = sweep_modes(&p.values(), ParamKey::K1, &values).expect("sweep");
        let fig = sweep_figure(&sweep, &p, "report", &PrintSize::default()).expect("figure");
        assert_eq!(fig.stem, "sweep-k1");
        let labels: Vec<String> = texts(&fig.scene).into_iter().map(|t| t.0).collect();
        for n in 1..=5 {
            assert!(
                labels.iter().any(|l| *l == format!("mode {n}")),
                "mode {n}: {labels:?}"
            );
        }
        assert!(!labels.iter().any(|l| l.contains("curve")), "{labels:?}");
        assert!(labels.iter().any(|l| l == "k1 = 195810"), "{labels:?}");
        assert!(log_spaced_values(&values));
        assert!(!log_spaced_values(&[1.0, 2.0, 3.0]));
    }

    #[test]
    fn trajectory_figures_plot_the_run() {
        use crate::physics::excitation::Excitation;
        use crate::physics::network::Network;
        use crate::physics::network::dynamics::simulate_network;
        use crate::physics::network::linear::NetLinear;
        use crate::physics::simulate::SimOptions;
        let p = Params::preset("report").expect("report");
        let lin = NetLinear::new(&Network::seed(&p, Some("report")));
        let ex = Excitation::parse("sine:amp=1e-3,hz=20", 0.2).expect("spec");
        let opts = SimOptions {
            duration_s: 0.2,
            sample_hz: 500.0,
            linear: false,
            rtol: 1e-8,
        };
        let traj = simulate_network(&lin, &ex, &opts).expect("runs");
        let figs = trajectory_figures(
            &lin,
            &traj,
            "report",
            "sine 1 mm 20 Hz",
            &PrintSize::default(),
        );
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(stems, ["trajectory", "energy"]);
        assert_eq!(figs[1].kind, FigureKind::Energy);
        let labels: Vec<String> = texts(&figs[1].scene).into_iter().map(|t| t.0).collect();
        assert!(labels.iter().any(|l| l == "kinetic T"), "{labels:?}");
        // q(t) names the moving coordinates, the link's angle on its own
        // panel.
        let q: Vec<String> = texts(&figs[0].scene).into_iter().map(|t| t.0).collect();
        for name in [
            "x0 handle",
            "palm",
            "forearm",
            "upper-arm.x",
            "upper-arm.theta − θ̃",
        ] {
            assert!(q.iter().any(|l| l == name), "{name} in {q:?}");
        }
    }

    /// Renders the report figures to PNG for a look:
    /// `HANDARM_FIGURE_DIR=/tmp/figs cargo test --lib figure::tests::render -- --ignored`.
    #[test]
    #[ignore = "writes PNGs for inspection; needs a GPU adapter"]
    fn render_for_inspection() {
        let dir = std::path::PathBuf::from(
            std::env::var("HANDARM_FIGURE_DIR").unwrap_or_else(|_| "/tmp/handarm-figures".into()),
        );
        std::fs::create_dir_all(&dir).expect("dir");
        let gpu = crate::draw::render::Gpu::headless().expect("a GPU adapter (lavapipe)");
        let (model, modes) = report();
        let size = PrintSize::default();
        let mut figs = response_figures(&model, &modes, "report", &size).expect("figures");
        figs.push(mode_still(&model, &modes, 1, "report", &size).expect("still"));
        figs.push(mode_strobe(&model, &modes, 1, "report", &size).expect("strobe"));
        figs.push(mode_strobe(&model, &modes, 3, "report", &size).expect("strobe"));
        let p = *model.params();
        let values = sweep_values(ParamKey::K1, 1e5, 4e5, 24, true).expect("values");
        let sweep = sweep_modes(&p.values(), ParamKey::K1, &values).expect("sweep");
        figs.push(sweep_figure(&sweep, &p, "report", &size).expect("sweep"));
        let ex = crate::physics::excitation::Excitation::parse("sine:amp=1e-3,hz=20", 0.5)
            .expect("spec");
        let opts = crate::physics::simulate::SimOptions {
            duration_s: 0.5,
            sample_hz: 2000.0,
            linear: false,
            rtol: 1e-9,
        };
        let lin = crate::physics::network::linear::NetLinear::new(
            &crate::physics::network::Network::seed(&p, Some("report")),
        );
        let traj =
            crate::physics::network::dynamics::simulate_network(&lin, &ex, &opts).expect("runs");
        figs.extend(trajectory_figures(
            &lin,
            &traj,
            "report",
            "sine 1 mm 20 Hz",
            &size,
        ));
        for f in &figs {
            let path = dir.join(format!("{}.png", f.stem));
            crate::draw::export::movie::write_scene_png(&gpu, &f.scene, f.size.pixels(), &path)
                .expect("png");
            println!("{}: {}", path.display(), f.caption);
        }
    }

    #[test]
    fn sweep_curves_are_numbered_as_the_sets_own_modes() {
        // Along theta_eq the report arm's modes 3 and 4 cross: the curve
        // that is mode 3 (105.47 Hz, the palm) at π/2 is mode 4 at 0.3 rad.
        let p = Params::preset("report").expect("report");
        let values = sweep_values(ParamKey::ThetaEq, 0.3, 2.8, 26, false).expect("values");
        let sweep = sweep_modes(&p.values(), ParamKey::ThetaEq, &values).expect("sweep");
        let plot = sweep_plot(&sweep, &p).expect("plot");
        let step = sweep
            .steps
            .iter()
            .min_by(|a, b| {
                (a.value - p.theta_eq)
                    .abs()
                    .total_cmp(&(b.value - p.theta_eq).abs())
            })
            .expect("a step");
        for (c, s) in plot.panels[0].series.iter().take(5).enumerate() {
            let rank = 1
                + (0..5)
                    .filter(|&d| step.undamped(d).freq_hz < step.undamped(c).freq_hz)
                    .count();
            assert_eq!(s.label, format!("mode {rank}"));
        }
        let palm = (0..5)
            .find(|&c| (step.undamped(c).freq_hz - 105.47).abs() < 0.5)
            .expect("the palm mode");
        assert_eq!(plot.panels[0].series[palm].label, "mode 3");
        let first = &sweep.steps[0];
        let below = (0..5)
            .filter(|&d| first.undamped(d).freq_hz < first.undamped(palm).freq_hz)
            .count();
        assert_eq!(
            below + 1,
            4,
            "mode 4 at 0.3 rad: the numbering is not the first step's"
        );
    }
}
