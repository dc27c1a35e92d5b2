//! The GUI-free side of the explorer's hand-arm vibration views: what the
//! exposure tab and the mode sweep evaluate, and the evaluation itself,
//! computed by the library (`exposure`, `tools`, `sweep`), the same code as
//! `handarm-headless exposure` and `sweep`. Plain data, tested without a
//! window; [`super::hav`] and [`super::plots`] draw it.

use handarm::hav::exposure::{ArmResponse, DailyExposure, Task, ToneMotion};
use handarm::hav::tools::Tool;
use handarm::physics::model::Model;
use handarm::physics::params::{ParamKey, Params};
use handarm::physics::sweep::{ModeSweep, sweep_modes, sweep_values};

/// What the exposure tab evaluates.
#[derive(Debug, Clone, PartialEq)]
pub struct ExposureInputs {
    /// A tool preset, or `None` for the values below.
    pub tool: Option<String>,
    /// Frequency-weighted vibration total value a_hv, m/s² (custom tool).
    pub accel_ms2: f64,
    /// Dominant frequency, Hz (custom tool).
    pub freq_hz: f64,
    /// Daily exposure time, h.
    pub hours: f64,
}

impl Default for ExposureInputs {
    fn default() -> ExposureInputs {
        ExposureInputs {
            tool: Some("hammer-drill".to_owned()),
            accel_ms2: 9.0,
            freq_hz: 72.0,
            hours: 2.0,
        }
    }
}

/// The exposure figures and the arm's response.
#[derive(Debug, Clone)]
pub struct ExposureView {
    /// The tool preset, if one is picked.
    pub tool: Option<Tool>,
    /// A(8), points, verdict.
    pub day: DailyExposure,
    /// What the tone does to the linearised arm.
    pub arm: ArmResponse,
}

/// Evaluates `inputs` on `model`; the error is the library's message.
pub fn evaluate(inputs: &ExposureInputs, model: &Model) -> Result<ExposureView, String> {
    let (tool, task) = match &inputs.tool {
        Some(name) => {
            let tool = Tool::preset(name).map_err(|e| e.to_string())?;
            let task = tool.task(inputs.hours).map_err(|e| e.to_string())?;
            (Some(tool), task)
        }
        None => {
            let task = Task::new("custom tool", inputs.accel_ms2, inputs.hours)
                .and_then(|t| t.with_freq_hz(inputs.freq_hz))
                .map_err(|e| e.to_string())?;
            (None, task)
        }
    };
    let freq_hz = task.freq_hz.unwrap_or(inputs.freq_hz);
    let motion = ToneMotion::from_weighted(task.accel_ms2, freq_hz).map_err(|e| e.to_string())?;
    let arm = ArmResponse::of(model, &motion).map_err(|e| e.to_string())?;
    let day = DailyExposure::of(vec![task]).map_err(|e| e.to_string())?;
    Ok(ExposureView { tool, day, arm })
}

/// What the sweep plot varies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepInputs {
    /// The parameter.
    pub key: ParamKey,
    /// First value, SI.
    pub from: f64,
    /// Last value, SI.
    pub to: f64,
    /// Number of values.
    pub points: usize,
    /// Log spacing.
    pub log: bool,
}

impl Default for SweepInputs {
    fn default() -> SweepInputs {
        SweepInputs {
            key: ParamKey::ThetaEq,
            from: 0.3,
            to: 2.8,
            points: 41,
            log: false,
        }
    }
}

/// A sweep and what it was computed from, so it is redone only when the
/// inputs or the parameters change.
#[derive(Debug, Clone)]
pub struct SweepCache {
    inputs: SweepInputs,
    params: Params,
    /// The curves, or why there are none.
    pub result: Result<ModeSweep, String>,
}

/// The sweep of `inputs` around `params`, from `cache` when it is current.
pub fn sweep<'a>(
    cache: &'a mut Option<SweepCache>,
    inputs: &SweepInputs,
    params: &Params,
) -> &'a Result<ModeSweep, String> {
    let stale = cache
        .as_ref()
        .is_none_or(|c| c.inputs != *inputs || c.params != *params);
    if stale {
        let result = sweep_values(
            inputs.key,
            inputs.from,
            inputs.to,
            inputs.points,
            inputs.log,
        )
        .map_err(|e| e.to_string())
        .and_then(|values| {
            sweep_modes(&params.values(), inputs.key, &values).map_err(|e| e.to_string())
        });
        *cache = Some(SweepCache {
            inputs: *inputs,
            params: *params,
            result,
        });
    }
    &cache.as_ref().expect("filled just above").result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> Model {
        Model::new(Params::preset("report").expect("report"))
    }

    #[test]
    fn a_tool_preset_gives_the_commands_figures() {
        // `handarm-headless exposure --tool hammer-drill --hours 2`: A(8) 4.50, 324 points.
        let v = evaluate(&ExposureInputs::default(), &report()).expect("evaluates");
        assert!((v.day.a8_ms2 - 4.5).abs() < 1e-12);
        assert!((v.day.points - 324.0).abs() < 1e-9);
        assert!(
            (v.arm.absorbed_power_w - v.arm.damper_power_sum_w()).abs()
                < 1e-9 * v.arm.absorbed_power_w
        );
    }

    #[test]
    fn bad_custom_values_are_messages() {
        let inputs = ExposureInputs {
            tool: None,
            accel_ms2: -1.0,
            ..ExposureInputs::default()
        };
        assert!(evaluate(&inputs, &report()).is_err());
    }

    #[test]
    fn the_sweep_is_cached_until_something_changes() {
        let params = Params::preset("report").expect("report");
        let mut cache = None;
        let inputs = SweepInputs::default();
        let n = sweep(&mut cache, &inputs, &params)
            .as_ref()
            .expect("sweeps")
            .steps
            .len();
        assert_eq!(n, 41);
        let again = SweepInputs {
            points: 11,
            ..inputs
        };
        assert_eq!(
            sweep(&mut cache, &again, &params)
                .as_ref()
                .expect("sweeps")
                .steps
                .len(),
            11
        );
        let bad = SweepInputs {
            key: ParamKey::Lg,
            from: 0.1,
            to: 0.5,
            ..inputs
        };
        assert!(
            sweep(&mut cache, &bad, &params)
                .as_ref()
                .expect_err("lg > l")
                .contains("must be <= l")
        );
    }
}
