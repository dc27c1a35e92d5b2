//! The ISO 10068 reference band of the hand-arm system's driving-point
//! impedance, and the model held against it.
//!
//! ISO 10068 gives, per one-third-octave band from 10 to 500 Hz and for
//! each of the basicentric directions xh, yh and zh, the mean and the lower
//! and upper limits of the modulus |Z| (N s/m) and the phase (°) of
//! Z = F/v measured at the handle. The table ships as
//! `assets/iso10068/impedance.csv` (its header names the source).
//!
//! **Axis mapping.** The model's x runs along the forearm, which in the
//! standard posture (wrist straight, forearm along the tool's axis) is
//! ISO 5349-1's zh, so [`Axis::Zh`] is the default; comparing with xh or
//! yh treats the model's x as that direction instead.

use std::sync::OnceLock;

use num_complex::Complex64;

use crate::physics::network::linear::Linear;
use crate::physics::network::response::Harmonic;
use crate::physics::response::ResponseError;

/// The table, as shipped.
const TABLE: &str = include_str!("../../assets/iso10068/impedance.csv");

/// A basicentric direction of ISO 5349-1 (defined with the model file,
/// which names the axis a model's handle moves along).
pub use crate::physics::network::Axis;

impl Axis {
    fn column(self) -> usize {
        match self {
            Axis::Xh => 0,
            Axis::Yh => 1,
            Axis::Zh => 2,
        }
    }
}

/// One band of the reference: mean and limits of |Z| and of its phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Band centre frequency, Hz.
    pub hz: f64,
    /// Mean modulus, N s/m.
    pub abs_mean: f64,
    /// Lower limit of the modulus, N s/m.
    pub abs_lower: f64,
    /// Upper limit of the modulus, N s/m.
    pub abs_upper: f64,
    /// Mean phase, degrees.
    pub deg_mean: f64,
    /// Lower limit of the phase, degrees.
    pub deg_lower: f64,
    /// Upper limit of the phase, degrees.
    pub deg_upper: f64,
}

fn parse_table() -> [Vec<Band>; 3] {
    let mut axes: [Vec<Band>; 3] = Default::default();
    let rows = TABLE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1);
    for row in rows {
        let v: Vec<f64> = row
            .split(',')
            .map(|c| {
                c.trim()
                    .parse()
                    .expect("the shipped ISO 10068 table is numeric")
            })
            .collect();
        assert_eq!(v.len(), 19, "the shipped ISO 10068 table has 19 columns");
        for (a, bands) in axes.iter_mut().enumerate() {
            let c = 1 + 6 * a;
            bands.push(Band {
                hz: v[0],
                abs_mean: v[c],
                abs_lower: v[c + 1],
                abs_upper: v[c + 2],
                deg_mean: v[c + 3],
                deg_lower: v[c + 4],
                deg_upper: v[c + 5],
            });
        }
    }
    axes
}

/// The reference bands of `axis`, ascending in frequency.
pub fn reference(axis: Axis) -> &'static [Band] {
    static TABLES: OnceLock<[Vec<Band>; 3]> = OnceLock::new();
    &TABLES.get_or_init(parse_table)[axis.column()]
}

/// The model beside the reference in one band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandComparison {
    /// The reference band.
    pub band: Band,
    /// The model's |Z| at the band centre, N s/m.
    pub model_abs: f64,
    /// The model's phase of Z, degrees (−180, 180].
    pub model_deg: f64,
    /// Whether |Z| lies within the band's limits.
    pub inside_abs: bool,
    /// Whether the phase lies within the band's limits.
    pub inside_deg: bool,
}

/// The model's driving-point impedance against the ISO 10068 band of one
/// axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The axis compared with.
    pub axis: Axis,
    /// Band by band.
    pub bands: Vec<BandComparison>,
    /// Fraction of the bands whose |Z| lies inside the limits.
    pub inside_fraction_abs: f64,
    /// Fraction of the bands whose phase lies inside the limits.
    pub inside_fraction_deg: f64,
    /// Root mean square of ln(|Z_model| / |Z_mean|) over the bands.
    pub rms_ln_abs: f64,
    /// Root mean square of the phase difference from the mean, degrees.
    pub rms_phase_deg: f64,
}

impl Comparison {
    /// How many bands hold the model's |Z| and how many its phase inside
    /// the reference's limits.
    pub fn inside(&self) -> (usize, usize) {
        let count = |f: fn(&BandComparison) -> bool| self.bands.iter().filter(|b| f(b)).count();
        (count(|b| b.inside_abs), count(|b| b.inside_deg))
    }

    /// What a figure's caption says of the comparison: the axis, how many
    /// bands hold |Z| inside the limits, and how many bands there are.
    pub fn magnitude_count(&self) -> (&'static str, usize, usize) {
        (self.axis.name(), self.inside().0, self.bands.len())
    }
}

/// Compares a network with the reference of `axis`.
pub fn compare(lin: &Linear, axis: Axis) -> Result<Comparison, ResponseError> {
    let harmonic = Harmonic::new(lin);
    compare_impedance(axis, |hz| Ok(harmonic.at(hz)?.impedance()[0]))
}

/// Compares the driving-point impedance `impedance(hz)` (N s/m) with the
/// reference of `axis`.
pub fn compare_impedance(
    axis: Axis,
    impedance: impl Fn(f64) -> Result<Complex64, ResponseError>,
) -> Result<Comparison, ResponseError> {
    let bands = reference(axis)
        .iter()
        .map(|band| {
            let z = impedance(band.hz)?;
            let model_abs = z.norm();
            let model_deg = z.arg().to_degrees();
            Ok(BandComparison {
                band: *band,
                model_abs,
                model_deg,
                inside_abs: (band.abs_lower..=band.abs_upper).contains(&model_abs),
                inside_deg: (band.deg_lower..=band.deg_upper).contains(&model_deg),
            })
        })
        .collect::<Result<Vec<_>, ResponseError>>()?;
    let n = bands.len() as f64;
    let fraction =
        |f: fn(&BandComparison) -> bool| bands.iter().filter(|b| f(b)).count() as f64 / n;
    let rms = |f: fn(&BandComparison) -> f64| {
        (bands.iter().map(|b| f(b).powi(2)).sum::<f64>() / n).sqrt()
    };
    Ok(Comparison {
        axis,
        inside_fraction_abs: fraction(|b| b.inside_abs),
        inside_fraction_deg: fraction(|b| b.inside_deg),
        rms_ln_abs: rms(|b| (b.model_abs / b.band.abs_mean).ln()),
        rms_phase_deg: rms(|b| b.model_deg - b.band.deg_mean),
        bands,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::Params;

    #[test]
    fn the_table_has_18_bands_per_axis_within_their_limits() {
        let thirds = [
            10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0,
            250.0, 315.0, 400.0, 500.0,
        ];
        for axis in Axis::ALL {
            let bands = reference(axis);
            assert_eq!(bands.iter().map(|b| b.hz).collect::<Vec<_>>(), thirds);
            for b in bands {
                assert!(
                    b.abs_lower <= b.abs_mean && b.abs_mean <= b.abs_upper,
                    "{axis:?} {b:?}"
                );
                assert!(
                    b.deg_lower <= b.deg_mean && b.deg_mean <= b.deg_upper,
                    "{axis:?} {b:?}"
                );
            }
        }
        // Spot values of the shipped table (zh at 40 Hz, xh at 500 Hz).
        let z40 = reference(Axis::Zh)[6];
        assert_eq!(
            (z40.abs_mean, z40.abs_lower, z40.abs_upper),
            (315.0, 240.0, 358.0)
        );
        assert_eq!(
            (z40.deg_mean, z40.deg_lower, z40.deg_upper),
            (-1.0, -13.0, 6.0)
        );
        let x500 = reference(Axis::Xh)[17];
        assert_eq!((x500.abs_mean, x500.deg_upper), (292.0, 47.0));
    }

    #[test]
    fn the_report_arm_misses_the_zh_band_as_the_issue_measured() {
        // The report arm's modulus lies inside the zh band in 6 of 18
        // bands, its r.m.s. log-misfit is ln-factor 0.68, and above
        // 100 Hz its phase has the wrong sign (spring-like, where the
        // hand-arm is mass-damper-like).
        let model = Linear::new(&crate::physics::network::Network::seed(
            &Params::preset("report").expect("report"),
            None,
        ));
        let c = compare(&model, Axis::Zh).expect("compares");
        let inside = c.bands.iter().filter(|b| b.inside_abs).count();
        assert_eq!(inside, 6);
        assert!((c.inside_fraction_abs - 6.0 / 18.0).abs() < 1e-15);
        assert!((c.rms_ln_abs - 0.68).abs() < 0.005, "{}", c.rms_ln_abs);
        for b in c.bands.iter().filter(|b| b.band.hz > 100.0) {
            assert!(b.model_deg < 0.0, "{} Hz: {}°", b.band.hz, b.model_deg);
        }
    }

    #[test]
    fn the_calibrated_preset_lies_in_the_zh_band() {
        // |Z| and phase inside the limits in every one of the 18 bands, and
        // the misfit its file states (after rounding to 6 digits).
        let model = Linear::new(&crate::physics::network::Network::seed(
            &Params::preset("iso10068-zh").expect("preset"),
            None,
        ));
        let c = compare(&model, Axis::Zh).expect("compares");
        assert_eq!(c.bands.len(), 18);
        assert_eq!(c.bands.iter().filter(|b| b.inside_abs).count(), 18);
        assert_eq!(c.bands.iter().filter(|b| b.inside_deg).count(), 18);
        assert_eq!((c.inside_fraction_abs, c.inside_fraction_deg), (1.0, 1.0));
        assert!((c.rms_ln_abs - 0.0412).abs() < 5e-4, "{}", c.rms_ln_abs);
        assert!((c.rms_phase_deg - 1.95).abs() < 0.01, "{}", c.rms_phase_deg);
    }

    #[test]
    fn axes_are_named_as_on_the_command_line() {
        for axis in Axis::ALL {
            assert_eq!(Axis::from_name(axis.name()), Some(axis));
        }
        assert_eq!(Axis::from_name("z"), None);
    }
}
