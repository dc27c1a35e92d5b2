//! Figures for reports: a picture at a printed size with its caption and
//! a file stem, built from the analyses of one model.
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

use crate::draw::scene::animate::{AnimationError, UNIT_PEAK_M};
use crate::draw::scene::drawing::ModelDrawing;
use crate::draw::scene::layout::Pose;
use crate::draw::scene::{MAX_SIDE, Overlay, Scene, ViewOptions};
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
    /// File name without extension, e.g. "mode-1", "strobe-1", "bode-palm".
    pub stem: String,
    /// From [`captions`], plain UTF-8.
    pub caption: String,
    /// The printed size the scene is drawn for.
    pub size: PrintSize,
    /// The picture.
    pub scene: Scene,
}

/// `drawing` at `size` with `overlays` behind
/// `pose`, displacements drawn ×[`MODE_PEAK_DRAWN_M`]/[`UNIT_PEAK_M`]: the
/// picture of a mode still or strobe.
pub(crate) fn print_scene(
    drawing: &ModelDrawing,
    pose: &Pose,
    overlays: &[Overlay<Pose>],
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

pub mod captions;
pub mod glove;
pub mod model;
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
    use crate::draw::figure::model::{mode_figures, response_figures};
    use crate::draw::figure::sweep::sweep_figure;
    use crate::draw::scene::Primitive;
    use crate::physics::modal::{Modes, network_modes};
    use crate::physics::network::Network;
    use crate::physics::network::linear::Linear;
    use crate::physics::params::Params;
    use crate::physics::sweep::sweep_values;

    /// The report arm as a network: its linearisation and modes.
    fn report() -> (Linear, Modes) {
        let p = Params::preset("report").expect("report");
        let lin = Linear::new(&Network::seed(&p, Some("report")));
        let modes = network_modes(&lin).expect("solves");
        (lin, modes)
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
        let (lin, modes) = report();
        let size = PrintSize::default();
        let figs =
            response_figures(&lin, &modes, "report", &size, &Default::default()).expect("figures");
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        // The elbow's y does not move at θ̃ = π/2: no Bode plot of rounding
        // noise.
        assert_eq!(
            stems,
            [
                "bode-palm",
                "bode-forearm",
                "bode-upper-arm.x",
                "bode-upper-arm.theta",
                "impedance",
                "impedance-shares",
                "apparent-mass",
                "transmissibility",
                "damper-power",
                "group-power"
            ]
        );
        assert_eq!(figs[0].kind.name(), "bode");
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
        // The resonance markers are labelled by damped mode number.
        let labels: Vec<String> = texts(&figs[0].scene).into_iter().map(|t| t.0).collect();
        for n in ["1", "2", "3", "4", "5"] {
            assert!(labels.iter().any(|l| l == n), "marker {n}: {labels:?}");
        }
        let power: Vec<String> = texts(&figs[8].scene).into_iter().map(|t| t.0).collect();
        for name in [
            "handle-palm",
            "palm-forearm",
            "forearm-elbow",
            "upper-arm.shoulder-x",
            "upper-arm.shoulder-rotation",
        ] {
            assert!(power.iter().any(|l| l == name), "{name}: {power:?}");
        }
        assert!(
            !power.iter().any(|l| l == "upper-arm.shoulder-y"),
            "the shoulder's y damper does no work at θ̃ = π/2: {power:?}"
        );
    }

    #[test]
    fn mode_figures_and_their_errors() {
        let (lin, modes) = report();
        let size = PrintSize::default();
        let figs = mode_figures(&lin, &modes, "report", &size).expect("figures");
        let still = &figs[0];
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
            .find(|t| t.0 == "palm")
            .expect("labelled");
        assert!(
            (label.1 / m_per_pt - 7.0).abs() < 1e-3,
            "{}",
            label.1 / m_per_pt
        );
        let aspect = still.scene.view.size().x / still.scene.view.size().y;
        assert!((aspect as f64 - size.width_mm / size.height_mm).abs() < 1e-4);
        // A still and a strobe per mode.
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(stems.len(), 10, "{stems:?}");
        let strobe = figs
            .iter()
            .find(|f| f.stem == "strobe-5")
            .expect("strobe 5");
        assert!(strobe.caption.contains("7 phases"), "{}", strobe.caption);
    }

    #[test]
    fn sweep_legend_names_modes() {
        let p = Params::preset("report").expect("report");
        let n = Network::seed(&p, Some("report"));
        let key = n.key("k1").expect("the seed's alias");
        let values = sweep_values("handle-palm.k", 1e5, 4e5, 12, true).expect("values");
        let sweep = crate::physics::sweep::sweep_modes(&n, key, &values).expect("sweep");
        let fig = sweep_figure(&sweep, &n, "report", &PrintSize::default()).expect("figure");
        assert_eq!(fig.stem, "sweep-handle-palm.k");
        let labels: Vec<String> = texts(&fig.scene).into_iter().map(|t| t.0).collect();
        for n in 1..=5 {
            assert!(
                labels.iter().any(|l| *l == format!("mode {n}")),
                "mode {n}: {labels:?}"
            );
        }
        assert!(!labels.iter().any(|l| l.contains("curve")), "{labels:?}");
        assert!(
            labels.iter().any(|l| l == "handle-palm.k = 195810"),
            "{labels:?}"
        );
        assert!(log_spaced_values(&values));
        assert!(!log_spaced_values(&[1.0, 2.0, 3.0]));
    }

    #[test]
    fn trajectory_figures_plot_the_run() {
        use crate::physics::excitation::Excitation;
        use crate::physics::network::Network;
        use crate::physics::network::dynamics::simulate;
        use crate::physics::network::linear::Linear;
        use crate::physics::simulate::SimOptions;
        let p = Params::preset("report").expect("report");
        let lin = Linear::new(&Network::seed(&p, Some("report")));
        let ex = Excitation::parse("sine:amp=1e-3,hz=20", 0.2).expect("spec");
        let opts = SimOptions {
            duration_s: 0.2,
            sample_hz: 500.0,
            linear: false,
            rtol: 1e-8,
        };
        let traj = simulate(&lin, &ex, &opts).expect("runs");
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

    #[test]
    fn sweep_curves_are_numbered_as_the_sets_own_modes() {
        // Along theta_eq the report arm's modes 3 and 4 cross: the curve
        // that is mode 3 (105.47 Hz, the palm) at π/2 is mode 4 at 0.3 rad.
        let p = Params::preset("report").expect("report");
        let n = Network::seed(&p, Some("report"));
        let key = n.key("theta_eq").expect("the seed's alias");
        let values = sweep_values("upper-arm.rest_angle", 0.3, 2.8, 26, false).expect("values");
        let sweep = crate::physics::sweep::sweep_modes(&n, key, &values).expect("sweep");
        let plot = crate::draw::figure::sweep::sweep_plot(&sweep, &n).expect("plot");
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
