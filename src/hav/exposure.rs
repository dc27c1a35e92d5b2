//! Daily hand-arm vibration exposure, and what a tool's vibration does to
//! the model arm.
//!
//! **The standards' arithmetic** (ISO 5349-1, ISO 5349-2, Directive
//! 2002/44/EC, UK HSE): the vibration total value a_hv is the root sum of
//! squares of the three frequency-weighted axes; the daily exposure is
//! `A(8) = a_hv √(T / 8 h)`, and several tasks combine as `√(Σ A_i(8)²)`.
//! HSE's exposure points `2 a_hv² T[h]` add across tasks (100 points is the
//! exposure action value 2.5 m/s², 400 the limit value 5 m/s²), and the time
//! to reach a value V is `8 h (V / a_hv)²`. ISO 5349-1 Annex C (informative)
//! puts the years of exposure to 10 % prevalence of vibration white finger
//! at `D_y = 31.8 A(8)^−1.06`.
//!
//! **The arm.** A tool is described by its weighted value a_hw at its
//! dominant frequency f. Treated as one tone, the handle's unweighted r.m.s.
//! acceleration is `a_hw / |Wh(f)|` ([`crate::hav::weighting`]) and its peak
//! displacement `√2 a / (2πf)²`. [`ArmResponse`] drives the linearised model
//! with that motion ([`crate::physics::response`]) and reports the weighted
//! acceleration reaching palm, forearm, elbow and shoulder and the power the
//! arm absorbs, both from the impedance and damper by damper.

use std::f64::consts::{SQRT_2, TAU};

use num_complex::Complex64;
use serde::Serialize;

use crate::hav::weighting::wh_magnitude;
use crate::physics::network::Node;
use crate::physics::network::linear::Linear;
use crate::physics::network::response::Harmonic;
use crate::physics::params::readable_number;
use crate::physics::response::ResponseError;

/// Exposure action value for hand-arm vibration, A(8), m/s²
/// (Directive 2002/44/EC, art. 3).
pub const ACTION_VALUE_MS2: f64 = 2.5;
/// Exposure limit value for hand-arm vibration, A(8), m/s²
/// (Directive 2002/44/EC, art. 3).
pub const LIMIT_VALUE_MS2: f64 = 5.0;
/// The reference duration of a daily exposure, h.
pub const REFERENCE_HOURS: f64 = 8.0;
/// HSE exposure points at the exposure action value.
pub const ACTION_POINTS: f64 = 100.0;
/// HSE exposure points at the exposure limit value.
pub const LIMIT_POINTS: f64 = 400.0;
/// Longest day the tasks may add up to, h.
pub const MAX_DAY_HOURS: f64 = 24.0;
/// Largest vibration value accepted, m/s²: far above any hand-held tool
/// (the HSE's highest typical values are about 40 m/s²), low enough that
/// every figure derived from it stays finite.
pub const MAX_ACCEL_MS2: f64 = 1000.0;
/// Dominant frequencies accepted, Hz: the hand-arm band (6.3 to 1250 Hz)
/// with room either side; outside it Wh is so small that the unweighted
/// motion it implies means nothing.
pub const FREQ_RANGE_HZ: [f64; 2] = [1.0, 10_000.0];

/// Why an exposure could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExposureError {
    /// A value breaks its rule.
    #[error("{what} = {}: {rule}", readable_number(*value))]
    BadValue {
        /// The quantity, with its unit and the task it belongs to.
        what: String,
        /// The value given.
        value: f64,
        /// The rule, in words.
        rule: &'static str,
    },
    /// No task was given.
    #[error("no task: give at least one tool and its daily duration")]
    NoTasks,
    /// The tasks are longer than a day.
    #[error("the tasks add up to {hours} h: a day has at most 24 h")]
    DayTooLong {
        /// Their total duration, h.
        hours: f64,
    },
}

/// The vibration total value a_hv = √(a_hwx² + a_hwy² + a_hwz²), m/s², of
/// the three frequency-weighted r.m.s. axis values.
pub fn vibration_total_value(axes_ms2: [f64; 3]) -> f64 {
    axes_ms2.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// The daily exposure A(8) = a_hv √(T / 8 h), m/s², of `a_hv_ms2` for
/// `hours` a day.
pub fn daily_exposure(a_hv_ms2: f64, hours: f64) -> f64 {
    a_hv_ms2 * (hours / REFERENCE_HOURS).sqrt()
}

/// Several partial exposures A_i(8) combined: √(Σ A_i(8)²), m/s².
pub fn combined_exposure(partials_ms2: impl IntoIterator<Item = f64>) -> f64 {
    partials_ms2.into_iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// HSE exposure points, `2 a_hv² T[h]` (100 at the action value, 400 at the
/// limit value).
pub fn exposure_points(a_hv_ms2: f64, hours: f64) -> f64 {
    2.0 * a_hv_ms2 * a_hv_ms2 * hours
}

/// Hours of use at `a_hv_ms2` that bring A(8) to `a8_ms2`: 8 h (V/a_hv)²
/// (infinite for a_hv = 0).
pub fn hours_to_reach(a_hv_ms2: f64, a8_ms2: f64) -> f64 {
    REFERENCE_HOURS * (a8_ms2 / a_hv_ms2).powi(2)
}

/// Years of daily exposure at `a8_ms2` to 10 % prevalence of vibration
/// white finger, D_y = 31.8 A(8)^−1.06 (ISO 5349-1 Annex C, informative);
/// `None` for no exposure.
pub fn vwf_years(a8_ms2: f64) -> Option<f64> {
    (a8_ms2 > 0.0 && a8_ms2.is_finite()).then(|| 31.8 * a8_ms2.powf(-1.06))
}

/// Where a daily exposure stands against the Directive's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// A(8) < 2.5 m/s².
    BelowActionValue,
    /// 2.5 ≤ A(8) ≤ 5 m/s²: the employer must act to reduce exposure.
    ActionValueReached,
    /// A(8) > 5 m/s²: the limit value is exceeded.
    LimitValueExceeded,
}

impl Verdict {
    /// The verdict on a daily exposure A(8), m/s².
    pub fn of(a8_ms2: f64) -> Verdict {
        if a8_ms2 > LIMIT_VALUE_MS2 {
            Verdict::LimitValueExceeded
        } else if a8_ms2 >= ACTION_VALUE_MS2 {
            Verdict::ActionValueReached
        } else {
            Verdict::BelowActionValue
        }
    }

    /// The verdict in words.
    pub fn describe(self) -> &'static str {
        match self {
            Verdict::BelowActionValue => "below the exposure action value 2.5 m/s²",
            Verdict::ActionValueReached => {
                "at or above the exposure action value 2.5 m/s², within the limit value 5 m/s²: reduce the exposure"
            }
            Verdict::LimitValueExceeded => {
                "above the exposure limit value 5 m/s²: this day's exposure is not allowed"
            }
        }
    }
}

/// One task of a working day: a tool (or a measured value) used for some
/// hours.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Task {
    /// What the task is (a tool preset's name, or the value as given).
    pub label: String,
    /// The vibration total value a_hv, m/s² (frequency-weighted r.m.s.).
    pub accel_ms2: f64,
    /// Daily duration of the task, h.
    pub hours: f64,
    /// The dominant frequency, Hz, where known: it lets the model say what
    /// the vibration does to the arm.
    pub freq_hz: Option<f64>,
    /// Where the vibration value comes from, where known.
    pub source: Option<String>,
}

impl Task {
    /// A task of `accel_ms2` (0 < a ≤ [`MAX_ACCEL_MS2`]) for `hours`
    /// (0 < hours ≤ 24).
    pub fn new(
        label: impl Into<String>,
        accel_ms2: f64,
        hours: f64,
    ) -> Result<Task, ExposureError> {
        let label = label.into();
        check_accel(accel_ms2, &format!("vibration value (m/s²) of `{label}`"))?;
        if !(hours.is_finite() && hours > 0.0 && hours <= MAX_DAY_HOURS) {
            return Err(ExposureError::BadValue {
                what: format!("daily duration (h) of `{label}`"),
                value: hours,
                rule: "must be > 0 and at most 24",
            });
        }
        Ok(Task {
            label,
            accel_ms2,
            hours,
            freq_hz: None,
            source: None,
        })
    }

    /// The same task with its dominant frequency (within
    /// [`FREQ_RANGE_HZ`]), Hz.
    pub fn with_freq_hz(mut self, freq_hz: f64) -> Result<Task, ExposureError> {
        check_freq(freq_hz, &self.label)?;
        self.freq_hz = Some(freq_hz);
        Ok(self)
    }

    /// The same task with the source of its value.
    pub fn with_source(mut self, source: impl Into<String>) -> Task {
        self.source = Some(source.into());
        self
    }
}

fn check_accel(accel_ms2: f64, what: &str) -> Result<(), ExposureError> {
    if accel_ms2 > 0.0 && accel_ms2 <= MAX_ACCEL_MS2 {
        Ok(())
    } else {
        Err(ExposureError::BadValue {
            what: what.to_owned(),
            value: accel_ms2,
            rule: "must be > 0 and at most 1000",
        })
    }
}

fn check_freq(freq_hz: f64, label: &str) -> Result<(), ExposureError> {
    let [low, high] = FREQ_RANGE_HZ;
    if (low..=high).contains(&freq_hz) {
        Ok(())
    } else {
        Err(ExposureError::BadValue {
            what: format!("dominant frequency (Hz) of `{label}`"),
            value: freq_hz,
            rule: "must lie between 1 and 10000 (the hand-arm band is 6.3 to 1250 Hz)",
        })
    }
}

/// One task's share of the day.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TaskExposure {
    /// Partial daily exposure A_i(8), m/s².
    pub a8_ms2: f64,
    /// HSE exposure points of the task.
    pub points: f64,
    /// Hours of this task alone that reach the action value, h.
    pub hours_to_action: f64,
    /// Hours of this task alone that reach the limit value, h.
    pub hours_to_limit: f64,
}

impl TaskExposure {
    /// The figures of one task.
    pub fn of(task: &Task) -> TaskExposure {
        TaskExposure {
            a8_ms2: daily_exposure(task.accel_ms2, task.hours),
            points: exposure_points(task.accel_ms2, task.hours),
            hours_to_action: hours_to_reach(task.accel_ms2, ACTION_VALUE_MS2),
            hours_to_limit: hours_to_reach(task.accel_ms2, LIMIT_VALUE_MS2),
        }
    }
}

/// A working day's exposure.
#[derive(Debug, Clone, PartialEq)]
pub struct DailyExposure {
    /// The tasks, as given.
    pub tasks: Vec<Task>,
    /// Each task's figures, in the same order.
    pub partials: Vec<TaskExposure>,
    /// The day's A(8), m/s².
    pub a8_ms2: f64,
    /// The day's HSE exposure points (the tasks' sum).
    pub points: f64,
    /// Against the action and limit values.
    pub verdict: Verdict,
    /// Years to 10 % vibration white finger at this A(8) every day
    /// (ISO 5349-1 Annex C, informative).
    pub vwf_years: Option<f64>,
}

impl DailyExposure {
    /// The day made of `tasks` (at least one, at most 24 h together).
    pub fn of(tasks: Vec<Task>) -> Result<DailyExposure, ExposureError> {
        if tasks.is_empty() {
            return Err(ExposureError::NoTasks);
        }
        let hours: f64 = tasks.iter().map(|t| t.hours).sum();
        if hours > MAX_DAY_HOURS {
            return Err(ExposureError::DayTooLong { hours });
        }
        let partials: Vec<TaskExposure> = tasks.iter().map(TaskExposure::of).collect();
        let a8_ms2 = combined_exposure(partials.iter().map(|p| p.a8_ms2));
        Ok(DailyExposure {
            points: partials.iter().map(|p| p.points).sum(),
            verdict: Verdict::of(a8_ms2),
            vwf_years: vwf_years(a8_ms2),
            a8_ms2,
            partials,
            tasks,
        })
    }
}

/// A tool's vibration as one tone of handle motion along the forearm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ToneMotion {
    /// The dominant frequency, Hz.
    pub freq_hz: f64,
    /// Frequency-weighted r.m.s. acceleration a_hw, m/s².
    pub weighted_accel_ms2: f64,
    /// |Wh| at the frequency.
    pub wh_magnitude: f64,
    /// Unweighted r.m.s. acceleration a_hw / |Wh(f)|, m/s².
    pub accel_ms2: f64,
    /// Peak handle displacement √2 a / (2πf)², m.
    pub amplitude_m: f64,
}

impl ToneMotion {
    /// The handle motion whose weighted value is `weighted_accel_ms2` at
    /// `freq_hz`.
    pub fn from_weighted(
        weighted_accel_ms2: f64,
        freq_hz: f64,
    ) -> Result<ToneMotion, ExposureError> {
        check_accel(weighted_accel_ms2, "weighted acceleration (m/s²)")?;
        check_freq(freq_hz, "the tool")?;
        let wh = wh_magnitude(freq_hz);
        let accel_ms2 = weighted_accel_ms2 / wh;
        let omega = TAU * freq_hz;
        Ok(ToneMotion {
            freq_hz,
            weighted_accel_ms2,
            wh_magnitude: wh,
            accel_ms2,
            amplitude_m: SQRT_2 * accel_ms2 / (omega * omega),
        })
    }

    /// Peak handle velocity, m/s.
    pub fn velocity_amplitude_m_s(&self) -> f64 {
        TAU * self.freq_hz * self.amplitude_m
    }
}

/// The motion of one point of the arm under a tone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointMotion {
    /// Acceleration amplitude relative to the handle's (for the elbow and
    /// shoulder, which move in the plane, the root sum of squares of the x
    /// and y components).
    pub transmissibility: f64,
    /// Unweighted r.m.s. acceleration, m/s².
    pub accel_ms2: f64,
    /// Frequency-weighted r.m.s. acceleration, m/s².
    pub weighted_accel_ms2: f64,
}

/// One point of the arm and its motion under a tone.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    /// The point's name: a body, or a link's elbow or shoulder.
    pub name: String,
    /// Whether its weighted acceleration is informative only: Wh (ISO
    /// 5349-1, ISO 8041-1) is defined for vibration entering the hand, so
    /// at a point the handle does not touch it is the hand's weighting
    /// applied to arm motion, for comparison, not an exposure.
    pub informative: bool,
    /// Its motion.
    pub motion: PointMotion,
}

/// What a tool's tone does to the linearised arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmResponse {
    /// The handle motion.
    pub motion: ToneMotion,
    /// The arm's points: each body, then each link's elbow and shoulder.
    pub points: Vec<NamedPoint>,
    /// Driving-point impedance at the handle, N s/m.
    pub impedance: Complex64,
    /// Time-averaged power absorbed at the handle, ½ |V|² Re Z, W.
    pub absorbed_power_w: f64,
    /// Time-averaged power dissipated in each damper, ½ c Ω² |Δ|², W, by
    /// name (the model's elements and link pairs).
    pub damper_power_w: Vec<(String, f64)>,
}

impl ArmResponse {
    /// The response of the model `lin` to `motion`: the transmissibility to
    /// every body (a body joined to the handle by an element is where the
    /// vibration enters the hand; the others are informative), a link's
    /// elbow and shoulder (informative), and the power per element.
    pub fn of(lin: &Linear, motion: &ToneMotion) -> Result<ArmResponse, ResponseError> {
        let frf = Harmonic::new(lin).at(motion.freq_hz)?;
        let p = frf.point(0);
        let network = &lin.network;
        let point = |name: String, informative: bool, t: f64| NamedPoint {
            name,
            informative,
            motion: PointMotion {
                transmissibility: t,
                accel_ms2: t * motion.accel_ms2,
                weighted_accel_ms2: t * motion.weighted_accel_ms2,
            },
        };
        let mut points: Vec<NamedPoint> = network
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let at_handle = network.elements().iter().any(|e| {
                    e.between.contains(&Node::Handle) && e.between.contains(&Node::Body(i))
                });
                point(b.name.clone(), !at_handle, p.h[i].norm())
            })
            .collect();
        let nb = network.bodies().len();
        for (i, l) in network.links().iter().enumerate() {
            let (x, y, t) = (p.h[nb + 3 * i], p.h[nb + 3 * i + 1], p.h[nb + 3 * i + 2]);
            let (s, c) = l.values.rest_angle.sin_cos();
            let big = l.values.length;
            let shoulder = (x - t * (big * s)).norm().hypot((y + t * (big * c)).norm());
            points.push(point(
                format!("{}.elbow", l.name),
                true,
                x.norm().hypot(y.norm()),
            ));
            points.push(point(format!("{}.shoulder", l.name), true, shoulder));
        }
        let a = motion.amplitude_m;
        Ok(ArmResponse {
            motion: *motion,
            points,
            impedance: p.impedance,
            absorbed_power_w: 0.5 * (TAU * motion.freq_hz * a).powi(2) * p.impedance.re,
            damper_power_w: lin
                .stretches
                .iter()
                .map(|s| s.name.clone())
                .zip(p.element_power_w(a))
                .collect(),
        })
    }

    /// The sum of [`ArmResponse::damper_power_w`], W: equal to the absorbed
    /// power, since the dampers are where the energy goes.
    pub fn damper_power_sum_w(&self) -> f64 {
        self.damper_power_w.iter().map(|(_, w)| w).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::params::Params;

    /// Rounds to `decimals` places, as a worked example prints its result.
    fn rounded(x: f64, decimals: i32) -> f64 {
        let s = 10f64.powi(decimals);
        (x * s).round() / s
    }

    #[test]
    fn iso_5349_2_e_2_1_single_tool() {
        // 7.4 m/s² for 2.5 h: A(8) = 7.4 √(2.5/8) = 4.137, printed 4.1.
        let a8 = daily_exposure(7.4, 2.5);
        assert_eq!(rounded(a8, 1), 4.1);
        assert!((a8 - 4.136_725_758).abs() < 1e-9, "{a8}");
    }

    #[test]
    fn iso_5349_2_e_3_three_tasks() {
        // Brush saw 4.6 m/s² × 2 h, chain saw 6.0 × 1 h, branch stripping
        // 3.6 × 2 h: partials 2.30, 2.12, 1.80 and A(8) = 3.6 (printed to
        // those digits).
        let day = DailyExposure::of(vec![
            Task::new("brush saw", 4.6, 2.0).expect("valid"),
            Task::new("chain saw", 6.0, 1.0).expect("valid"),
            Task::new("branch stripping", 3.6, 2.0).expect("valid"),
        ])
        .expect("valid day");
        let partials: Vec<f64> = day.partials.iter().map(|p| rounded(p.a8_ms2, 2)).collect();
        assert_eq!(partials, [2.30, 2.12, 1.80]);
        assert_eq!(rounded(day.a8_ms2, 1), 3.6);
        // √(2.3² + 4.5 + 1.8²) = √13.03, exactly.
        assert!((day.a8_ms2 - 13.03f64.sqrt()).abs() < 1e-12);
        assert_eq!(day.verdict, Verdict::ActionValueReached);
    }

    #[test]
    fn hse_points_and_times() {
        // HSE ready-reckoner: 5 m/s² for 3 h is 150 points.
        assert!((exposure_points(5.0, 3.0) - 150.0).abs() < 1e-12);
        // The points scale: 100 at the action value, 400 at the limit value
        // (for 8 h at those values).
        assert!((exposure_points(ACTION_VALUE_MS2, 8.0) - ACTION_POINTS).abs() < 1e-12);
        assert!((exposure_points(LIMIT_VALUE_MS2, 8.0) - LIMIT_POINTS).abs() < 1e-12);
        // 10 m/s² reaches 2.5 m/s² after 8 (2.5/10)² h = 30 min, 5 after 2 h.
        assert!((hours_to_reach(10.0, ACTION_VALUE_MS2) - 0.5).abs() < 1e-12);
        assert!((hours_to_reach(10.0, LIMIT_VALUE_MS2) - 2.0).abs() < 1e-12);
        // The time to a value gives that value back.
        let t = hours_to_reach(7.3, LIMIT_VALUE_MS2);
        assert!((daily_exposure(7.3, t) - LIMIT_VALUE_MS2).abs() < 1e-12);
    }

    #[test]
    fn points_add_like_squared_exposures() {
        let day = DailyExposure::of(vec![
            Task::new("a", 9.0, 1.5).expect("valid"),
            Task::new("b", 3.0, 4.0).expect("valid"),
        ])
        .expect("valid");
        // points = 2 a² T = 16 A(8)²: the day's sum is 16 × the day's A(8)².
        assert!((day.points - 16.0 * day.a8_ms2 * day.a8_ms2).abs() < 1e-9);
    }

    #[test]
    fn verdict_boundaries() {
        assert_eq!(Verdict::of(2.49), Verdict::BelowActionValue);
        assert_eq!(Verdict::of(2.5), Verdict::ActionValueReached);
        assert_eq!(Verdict::of(5.0), Verdict::ActionValueReached);
        assert_eq!(Verdict::of(5.01), Verdict::LimitValueExceeded);
        // 5 m/s² for 2 h is exactly A(8) = 2.5 (√(1/4) is exact).
        assert_eq!(
            Verdict::of(daily_exposure(5.0, 2.0)),
            Verdict::ActionValueReached
        );
    }

    #[test]
    fn vwf_years_of_annex_c() {
        // D_y = 31.8 A(8)^-1.06: 31.8 years at 1 m/s², 31.8 · 2.5^-1.06 =
        // 12.0396 at the action value (Python: 12.039562644).
        assert_eq!(vwf_years(1.0), Some(31.8));
        let at_eav = vwf_years(2.5).expect("positive");
        assert!((at_eav - 12.039_562_644).abs() < 1e-8, "{at_eav}");
        assert_eq!(vwf_years(0.0), None);
    }

    #[test]
    fn total_value_of_three_axes() {
        assert!((vibration_total_value([3.0, 4.0, 12.0]) - 13.0).abs() < 1e-12);
    }

    #[test]
    fn bad_values_name_the_task_and_rule() {
        assert_eq!(
            Task::new("drill", -1.0, 2.0)
                .expect_err("negative")
                .to_string(),
            "vibration value (m/s²) of `drill` = -1: must be > 0 and at most 1000"
        );
        assert_eq!(
            Task::new("drill", 5.0, 25.0).expect_err("long").to_string(),
            "daily duration (h) of `drill` = 25: must be > 0 and at most 24"
        );
        let long = vec![
            Task::new("a", 5.0, 20.0).expect("valid"),
            Task::new("b", 5.0, 10.0).expect("valid"),
        ];
        assert_eq!(
            DailyExposure::of(long).expect_err("long day").to_string(),
            "the tasks add up to 30 h: a day has at most 24 h"
        );
        assert_eq!(DailyExposure::of(Vec::new()), Err(ExposureError::NoTasks));
        assert_eq!(
            ToneMotion::from_weighted(5.0, 1e300)
                .expect_err("far too high")
                .to_string(),
            "dominant frequency (Hz) of `the tool` = 1e300: must lie between 1 and 10000 (the hand-arm band is 6.3 to 1250 Hz)"
        );
        assert!(ToneMotion::from_weighted(f64::NAN, 50.0).is_err());
        assert!(Task::new("x", 1e308, 1.0).is_err());
    }

    #[test]
    fn handle_motion_of_a_rotary_hammer() {
        // A rotary hammer's blow rate (assets/tools/hammer-drill.toml):
        // 10 m/s² weighted at 72 Hz is about 0.31 mm peak. |Wh(72 Hz)|
        // = 0.22371, so a = 44.70 m/s² and x0 = √2 · 44.70 / (2π 72)².
        let m = ToneMotion::from_weighted(10.0, 72.0).expect("valid");
        assert!(
            (m.wh_magnitude - 0.22371).abs() < 5e-6,
            "{}",
            m.wh_magnitude
        );
        assert!((m.accel_ms2 - 44.700).abs() < 5e-3, "{}", m.accel_ms2);
        assert_eq!(rounded(m.amplitude_m * 1e3, 2), 0.31);
        assert!(
            (m.amplitude_m - 3.0889e-4).abs() < 5e-8,
            "{}",
            m.amplitude_m
        );
    }

    #[test]
    fn absorbed_power_from_the_impedance_equals_the_dampers_sum() {
        let p = Params::preset("report").expect("report");
        let model = Linear::new(&crate::physics::network::Network::seed(&p, None));
        for (a, f) in [
            (9.0, 72.0),
            (6.0, 203.0),
            (6.0, 111.0),
            (18.0, 35.0),
            (2.0, 8.0),
        ] {
            let r = ArmResponse::of(&model, &ToneMotion::from_weighted(a, f).expect("valid"))
                .expect("damped: never singular");
            // Two routes to the same energy: they differ by rounding only
            // (relative 1e-12 of sums of six positive terms; 1e-9 is slack).
            assert!(
                (r.absorbed_power_w - r.damper_power_sum_w()).abs() < 1e-9 * r.absorbed_power_w,
                "{f} Hz: {} vs {}",
                r.absorbed_power_w,
                r.damper_power_sum_w()
            );
            assert!(r.absorbed_power_w > 0.0);
            // The weighted value at a point is its transmissibility times the
            // handle's.
            for p in r.points.iter().map(|p| p.motion) {
                assert!((p.weighted_accel_ms2 - p.transmissibility * a).abs() < 1e-12 * a);
            }
        }
    }

    #[test]
    fn the_seed_arms_response_is_its_chains_and_model_2_balances() {
        use crate::physics::model::Model;
        use crate::physics::network::Network;
        use crate::physics::network::builtin;
        use crate::physics::response::ChainResponse;
        let p = Params::preset("report").expect("report");
        let lin = Linear::new(&Network::seed(&p, None));
        for (a, f) in [(9.0, 72.0), (2.0, 8.0), (6.0, 203.0)] {
            let motion = ToneMotion::from_weighted(a, f).expect("valid");
            let net = ArmResponse::of(&lin, &motion).expect("network");
            // The seed's own transmissibilities from its chain: palm and
            // forearm, the elbow's x and y, the shoulder's lever on θ3.
            let h = ChainResponse::new(&Model::new(p)).at(f).expect("chain");
            // The shoulder: the elbow and the lever L on θ3.
            let (s, c) = p.theta_eq.sin_cos();
            let (sx, sy) = (h.h[2] - h.h[4] * p.l * s, h.h[3] + h.h[4] * p.l * c);
            let chain = [
                h.h[0].norm(),
                h.h[1].norm(),
                h.h[2].norm().hypot(h.h[3].norm()),
                sx.norm().hypot(sy.norm()),
            ];
            // palm, forearm: bodies; elbow, shoulder: the link's points.
            let names: Vec<&str> = net.points.iter().map(|p| p.name.as_str()).collect();
            assert_eq!(
                names,
                ["palm", "forearm", "upper-arm.elbow", "upper-arm.shoulder"]
            );
            for (s, n) in chain.iter().zip(&net.points) {
                let n = n.motion.transmissibility;
                assert!((s - n).abs() < 1e-12 * s.max(1e-9), "{s} vs {n}");
            }
            // Only the palm touches the handle: every other point's
            // weighted value is informative.
            assert_eq!(
                net.points.iter().map(|p| p.informative).collect::<Vec<_>>(),
                [false, true, true, true]
            );
            // ½ |V|² Re Z at the handle.
            let v = TAU * f * motion.amplitude_m;
            let seed_w = 0.5 * v * v * h.impedance.re;
            let rel = (seed_w - net.absorbed_power_w).abs() / seed_w;
            assert!(rel < 1e-12);
        }
        let model2 = builtin::load("iso10068-c2-zh")
            .expect("built-in")
            .network("iso10068-c2-zh");
        let motion = ToneMotion::from_weighted(5.0, 125.0).expect("valid");
        let r = ArmResponse::of(&Linear::new(&model2), &motion).expect("solves");
        let sum = r.damper_power_sum_w();
        assert!(
            (sum - r.absorbed_power_w).abs() < 1e-10 * sum,
            "{sum} vs {}",
            r.absorbed_power_w
        );
        // Both bodies touch the handle: neither is informative.
        assert!(r.points.iter().all(|p| !p.informative));
    }
}
