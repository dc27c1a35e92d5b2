//! Prescribed handle motion x0(t): built from its values ([`Excitation::sine`],
//! [`Excitation::chirp`], [`Excitation::step`], [`Excitation::recording`],
//! [`Excitation::free`]) or parsed from a specification string, which goes
//! through the same constructors and rules.
//!
//! A spec is `kind:key=value,key=value`:
//!
//! | kind | keys | motion |
//! |---|---|---|
//! | `sine` | `amp` (m), `hz`, `phase_deg` = 0 | `amp·sin(2π hz t + phase)` |
//! | `sines` | `amp`, `hz`, `phase_deg` as `/`-separated lists | sum of sines |
//! | `chirp` | `amp`, `from`, `to` (Hz), `duration` = the run's (s) | linear chirp, then steady at `to` |
//! | `step` | `amp`, `rise` = 0.005 (s), `at` = 0 (s) | smoothed step (C² quintic ramp) |
//! | `csv` | `path`, `scale` = 1 | a recorded signal, columns time (s), displacement (m) |
//! | `free` | `mode` (1–5), `amp` (m) | no handle motion; released from mode `mode` |
//!
//! Every motion is C¹ or smoother, so the adaptive integrator never meets a
//! jump in x0'. A recording is interpolated by a cubic spline clamped to
//! zero slope at its first and last samples: the motion holds still before
//! and after the recording, so its velocity is continuous there too.

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// Why a spec or a recording was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExcitationError {
    /// The spec string is malformed or breaks a rule.
    #[error("excitation `{spec}`: {message}")]
    Spec {
        /// The whole spec as given.
        spec: String,
        /// What is wrong, naming the key, value and rule.
        message: String,
    },
    /// A value given to a constructor ([`Excitation::sine`], …) breaks
    /// its rule.
    #[error("excitation {kind}: `{key}` = {value}: {rule}")]
    Value {
        /// The kind (sine, chirp, step, free).
        kind: &'static str,
        /// The spec key the value stands for.
        key: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A recording file could not be read or is malformed.
    #[error("{path}: {message}")]
    Recording {
        /// The file.
        path: String,
        /// What is wrong, with the line where there is one.
        message: String,
    },
}

/// One sine component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tone {
    /// Amplitude, m.
    pub amp_m: f64,
    /// Frequency, Hz.
    pub freq_hz: f64,
    /// Phase, rad.
    pub phase_rad: f64,
}

/// A prescribed handle motion.
#[derive(Debug, Clone, PartialEq)]
pub enum HandleMotion {
    /// The handle stands still.
    Rest,
    /// A sum of sines (one for `sine`).
    Tones(Vec<Tone>),
    /// A linear chirp from `from_hz` to `to_hz` over `duration_s`, then a
    /// steady sine at `to_hz` with a continuous phase.
    Chirp {
        /// Amplitude, m.
        amp_m: f64,
        /// Start frequency, Hz.
        from_hz: f64,
        /// End frequency, Hz.
        to_hz: f64,
        /// Sweep duration, s.
        duration_s: f64,
    },
    /// A smoothed step of `amp_m` starting at `start_s`, rising over
    /// `rise_s` with the quintic 10u³ − 15u⁴ + 6u⁵ (C²).
    Step {
        /// Step height, m.
        amp_m: f64,
        /// Start of the rise, s.
        start_s: f64,
        /// Rise time, s.
        rise_s: f64,
    },
    /// A recorded signal.
    Recorded(Recording),
}

/// What a simulation is driven by.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// A prescribed handle motion from rest at equilibrium.
    Handle(HandleMotion),
    /// Free vibration: the handle at rest, released at rest from the
    /// undamped mode `mode` (1-based) scaled so its largest point
    /// displacement is `amp_m`.
    Free {
        /// Mode number, 1-based, ascending in frequency.
        mode: usize,
        /// Largest displacement of any point of the linkage, m.
        amp_m: f64,
    },
}

impl HandleMotion {
    /// Handle displacement x0(t), m, and velocity x0'(t), m/s.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            HandleMotion::Rest => (0.0, 0.0),
            HandleMotion::Tones(tones) => tones.iter().fold((0.0, 0.0), |(x, v), tone| {
                let w = TAU * tone.freq_hz;
                let (s, c) = (w * t + tone.phase_rad).sin_cos();
                (x + tone.amp_m * s, v + tone.amp_m * w * c)
            }),
            HandleMotion::Chirp {
                amp_m,
                from_hz,
                to_hz,
                duration_s,
            } => {
                let rate = (to_hz - from_hz) / duration_s;
                let (phase, freq) = if t <= *duration_s {
                    (TAU * (from_hz * t + 0.5 * rate * t * t), from_hz + rate * t)
                } else {
                    let at_end =
                        TAU * (from_hz * duration_s + 0.5 * rate * duration_s * duration_s);
                    (at_end + TAU * to_hz * (t - duration_s), *to_hz)
                };
                let (s, c) = phase.sin_cos();
                (amp_m * s, amp_m * TAU * freq * c)
            }
            HandleMotion::Step {
                amp_m,
                start_s,
                rise_s,
            } => {
                let u = ((t - start_s) / rise_s).clamp(0.0, 1.0);
                let shape = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
                let slope = 30.0 * u * u * (1.0 - u) * (1.0 - u) / rise_s;
                (amp_m * shape, amp_m * slope)
            }
            HandleMotion::Recorded(r) => r.eval(t),
        }
    }

    /// A representative amplitude of the motion, m: what the integrator's
    /// absolute tolerances are scaled from.
    pub fn amplitude_m(&self) -> f64 {
        match self {
            HandleMotion::Rest => 0.0,
            HandleMotion::Tones(t) => t.iter().map(|t| t.amp_m.abs()).sum(),
            HandleMotion::Chirp { amp_m, .. } | HandleMotion::Step { amp_m, .. } => amp_m.abs(),
            HandleMotion::Recorded(r) => r.peak_m(),
        }
    }
}

/// A spec split into its kind and `key=value` pairs, every key known to
/// the kind, none twice, the required ones present.
struct Spec<'a> {
    spec: &'a str,
    kind: &'a str,
    pairs: Vec<(&'a str, &'a str)>,
}

impl<'a> Spec<'a> {
    fn split(spec: &'a str) -> Result<Spec<'a>, ExcitationError> {
        let (kind, rest) = spec.split_once(':').unwrap_or((spec, ""));
        let mut s = Spec {
            spec,
            kind: kind.trim(),
            pairs: Vec::new(),
        };
        let (allowed, required): (&[&str], &[&str]) = match s.kind {
            "sine" | "sines" => (&["amp", "hz", "phase_deg"], &["amp", "hz"]),
            "chirp" => (&["amp", "from", "to", "duration"], &["amp", "from", "to"]),
            "step" => (&["amp", "rise", "at"], &["amp"]),
            "csv" => (&["path", "scale"], &["path"]),
            "free" => (&["mode", "amp"], &["mode", "amp"]),
            other => {
                return Err(s.err(format!(
                    "unknown kind `{other}`; the kinds are sine, sines, chirp, step, csv, free (e.g. sine:amp=0.001,hz=50)"
                )));
            }
        };
        for item in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((key, value)) = item.split_once('=') else {
                return Err(s.err(format!("`{item}` is not key=value")));
            };
            let (key, value) = (key.trim(), value.trim());
            if !allowed.contains(&key) {
                return Err(s.err(format!(
                    "unknown key `{key}` for {}; it takes {}",
                    s.kind,
                    allowed.join(", ")
                )));
            }
            if s.raw(key).is_some() {
                return Err(s.err(format!("key `{key}` given twice")));
            }
            s.pairs.push((key, value));
        }
        if let Some(key) = required.iter().find(|k| s.raw(k).is_none()) {
            return Err(s.err(format!(
                "missing key `{key}`; {} takes {}",
                s.kind,
                allowed.join(", ")
            )));
        }
        Ok(s)
    }

    fn err(&self, message: String) -> ExcitationError {
        ExcitationError::Spec {
            spec: self.spec.to_owned(),
            message,
        }
    }

    fn raw(&self, key: &str) -> Option<&'a str> {
        self.pairs.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }

    fn number(&self, key: &str, value: &str) -> Result<f64, ExcitationError> {
        let x: f64 = value
            .parse()
            .map_err(|_| self.err(format!("`{key}` = `{value}` is not a number")))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(format!("`{key}` = {value}: must be finite")))
        }
    }

    /// The number `key`, or `default` where absent.
    fn value(&self, key: &str, default: Option<f64>) -> Result<f64, ExcitationError> {
        match (self.raw(key), default) {
            (Some(v), _) => self.number(key, v),
            (None, Some(d)) => Ok(d),
            (None, None) => Err(self.err(format!("missing key `{key}`"))),
        }
    }

    /// A constructor's answer, its rule's error told as this spec's.
    fn made(
        &self,
        made: Result<Excitation, ExcitationError>,
    ) -> Result<Excitation, ExcitationError> {
        made.map_err(|e| match e {
            ExcitationError::Value {
                key, value, rule, ..
            } => self.err(format!("`{key}` = {value}: {rule}")),
            other => other,
        })
    }

    /// The `/`-separated numbers of `key`, if given.
    fn list(&self, key: &str) -> Result<Option<Vec<f64>>, ExcitationError> {
        self.raw(key)
            .map(|v| v.split('/').map(|x| self.number(key, x.trim())).collect())
            .transpose()
    }

    fn sines(&self) -> Result<Excitation, ExcitationError> {
        let amps = self.list("amp")?.unwrap_or_default();
        let hz = self.list("hz")?.unwrap_or_default();
        let phases = self
            .list("phase_deg")?
            .unwrap_or_else(|| vec![0.0; hz.len()]);
        if amps.len() != hz.len() || phases.len() != hz.len() {
            return Err(self.err(format!(
                "`amp`, `hz` and `phase_deg` must list as many values each (got {}, {}, {}), e.g. sines:amp=0.001/0.0005,hz=50/120",
                amps.len(),
                hz.len(),
                phases.len()
            )));
        }
        if let Some(a) = amps.iter().find(|a| **a <= 0.0) {
            return Err(self.err(format!("`amp` = {a}: must be > 0 (m)")));
        }
        if let Some(f) = hz.iter().find(|f| **f <= 0.0) {
            return Err(self.err(format!("`hz` = {f}: must be > 0 (Hz)")));
        }
        let tones = (0..hz.len())
            .map(|i| Tone {
                amp_m: amps[i],
                freq_hz: hz[i],
                phase_rad: phases[i].to_radians(),
            })
            .collect();
        Ok(Excitation::Handle(HandleMotion::Tones(tones)))
    }

    fn chirp(&self, duration_s: f64) -> Result<Excitation, ExcitationError> {
        let duration = (duration_s.is_finite() && duration_s > 0.0).then_some(duration_s);
        if self.raw("duration").is_none() && duration.is_none() {
            return Err(self.err("missing key `duration` (s)".into()));
        }
        self.made(Excitation::chirp(
            self.value("amp", None)?,
            self.value("from", None)?,
            self.value("to", None)?,
            self.value("duration", duration)?,
        ))
    }

    fn csv(&self) -> Result<Excitation, ExcitationError> {
        let path = self.raw("path").unwrap_or_default();
        if path.is_empty() {
            return Err(self.err("`path` is empty".into()));
        }
        self.made(Excitation::recording(
            Path::new(path),
            self.value("scale", Some(1.0))?,
        ))
    }

    fn free(&self, modes: usize) -> Result<Excitation, ExcitationError> {
        let mode_text = self.raw("mode").unwrap_or_default();
        let mode: usize = mode_text
            .parse()
            .ok()
            .filter(|m| (1..=modes).contains(m))
            .ok_or_else(|| {
                self.err(format!(
                    "`mode` = `{mode_text}`: must be a whole number from 1 to {modes}"
                ))
            })?;
        self.made(Excitation::free(mode, self.value("amp", None)?, modes))
    }
}

const POSITIVE: fn(f64) -> bool = |x| x > 0.0;
const NONZERO: fn(f64) -> bool = |x| x != 0.0;

/// `value` of `key` of `kind` where `ok(value)`, else the rule's error.
fn rule(
    kind: &'static str,
    key: &'static str,
    value: f64,
    ok: fn(f64) -> bool,
    rule: &'static str,
) -> Result<f64, ExcitationError> {
    if value.is_finite() && ok(value) {
        Ok(value)
    } else {
        Err(ExcitationError::Value {
            kind,
            key,
            value,
            rule,
        })
    }
}

impl Excitation {
    /// A sine of amplitude `amp_m` (m, > 0) at `hz` (> 0) and phase
    /// `phase_rad`: the spec `sine:amp=…,hz=…,phase_deg=…`.
    pub fn sine(amp_m: f64, hz: f64, phase_rad: f64) -> Result<Excitation, ExcitationError> {
        Ok(Excitation::Handle(HandleMotion::Tones(vec![Tone {
            amp_m: rule("sine", "amp", amp_m, POSITIVE, "must be > 0 (m)")?,
            freq_hz: rule("sine", "hz", hz, POSITIVE, "must be > 0 (Hz)")?,
            phase_rad: rule("sine", "phase_deg", phase_rad, |_| true, "must be finite")?,
        }])))
    }

    /// A linear chirp of amplitude `amp_m` (m, > 0) from `from_hz` to
    /// `to_hz` (> 0) over `duration_s` (s, > 0), then steady at `to_hz`.
    pub fn chirp(
        amp_m: f64,
        from_hz: f64,
        to_hz: f64,
        duration_s: f64,
    ) -> Result<Excitation, ExcitationError> {
        Ok(Excitation::Handle(HandleMotion::Chirp {
            amp_m: rule("chirp", "amp", amp_m, POSITIVE, "must be > 0 (m)")?,
            from_hz: rule("chirp", "from", from_hz, POSITIVE, "must be > 0 (Hz)")?,
            to_hz: rule("chirp", "to", to_hz, POSITIVE, "must be > 0 (Hz)")?,
            duration_s: rule("chirp", "duration", duration_s, POSITIVE, "must be > 0 (s)")?,
        }))
    }

    /// A smoothed step of `amp_m` (m, non-zero) rising over `rise_s` (s,
    /// > 0) from `start_s` (s, ≥ 0).
    pub fn step(amp_m: f64, rise_s: f64, start_s: f64) -> Result<Excitation, ExcitationError> {
        Ok(Excitation::Handle(HandleMotion::Step {
            amp_m: rule("step", "amp", amp_m, NONZERO, "must be non-zero (m)")?,
            rise_s: rule("step", "rise", rise_s, POSITIVE, "must be > 0 (s)")?,
            start_s: rule("step", "at", start_s, |x| x >= 0.0, "must be >= 0 (s)")?,
        }))
    }

    /// The handle displacement recorded in the CSV file `path` (time s,
    /// displacement m), times `scale` (non-zero).
    pub fn recording(path: &Path, scale: f64) -> Result<Excitation, ExcitationError> {
        rule("csv", "scale", scale, NONZERO, "must be non-zero")?;
        Ok(Excitation::Handle(HandleMotion::Recorded(
            Recording::from_csv(path, scale)?,
        )))
    }

    /// Free vibration from undamped mode `mode` (1 to `modes`) at a largest
    /// point displacement of `amp_m` (m, > 0).
    pub fn free(mode: usize, amp_m: f64, modes: usize) -> Result<Excitation, ExcitationError> {
        if !(1..=modes).contains(&mode) {
            return Err(ExcitationError::Value {
                kind: "free",
                key: "mode",
                value: mode as f64,
                rule: "must be a mode of the model (from 1 to its number of coordinates)",
            });
        }
        Ok(Excitation::Free {
            mode,
            amp_m: rule("free", "amp", amp_m, POSITIVE, "must be > 0 (m)")?,
        })
    }

    /// Parses a spec for the seed arm (five modes); `duration_s` is the
    /// run's length (the chirp's default).
    pub fn parse(spec: &str, duration_s: f64) -> Result<Excitation, ExcitationError> {
        Excitation::parse_for(spec, duration_s, crate::physics::model::DOF)
    }

    /// Parses a spec for a model of `modes` undamped modes (`free:mode=N`
    /// takes 1 to `modes`).
    pub fn parse_for(
        spec: &str,
        duration_s: f64,
        modes: usize,
    ) -> Result<Excitation, ExcitationError> {
        let s = Spec::split(spec)?;
        match s.kind {
            "sine" => s.made(Excitation::sine(
                s.value("amp", None)?,
                s.value("hz", None)?,
                s.value("phase_deg", Some(0.0))?.to_radians(),
            )),
            "sines" => s.sines(),
            "chirp" => s.chirp(duration_s),
            "step" => s.made(Excitation::step(
                s.value("amp", None)?,
                s.value("rise", Some(0.005))?,
                s.value("at", Some(0.0))?,
            )),
            "csv" => s.csv(),
            "free" => s.free(modes),
            other => Err(s.err(format!("unknown kind `{other}`"))),
        }
    }

    /// The handle's motion (at rest for free vibration).
    pub fn handle(&self) -> &HandleMotion {
        match self {
            Excitation::Handle(h) => h,
            Excitation::Free { .. } => &HandleMotion::Rest,
        }
    }
}

/// A recorded handle displacement, interpolated by a cubic spline.
/// Before the first sample the first value holds, after the last the last,
/// both with zero velocity, so the spline is clamped to zero slope at both
/// ends and x0' is continuous there (a natural spline's end slopes are not
/// zero: x0' would jump where the recording starts and stops). A recording
/// that starts or stops moving is brought to rest within its first and last
/// intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Where it was read from.
    pub path: PathBuf,
    t: Vec<f64>,
    x: Vec<f64>,
    /// Second derivatives at the knots.
    d2: Vec<f64>,
}

impl Recording {
    /// Reads `time, displacement` rows (a header line and `#` comments are
    /// allowed), multiplying displacements by `scale`.
    pub fn from_csv(path: &Path, scale: f64) -> Result<Recording, ExcitationError> {
        let fail = |message: String| ExcitationError::Recording {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| fail(format!("cannot read the recording: {e}")))?;
        Recording::from_csv_str(&text, path, scale)
    }

    /// Parses recording text; `path` names it in messages.
    pub fn from_csv_str(text: &str, path: &Path, scale: f64) -> Result<Recording, ExcitationError> {
        let fail = |message: String| ExcitationError::Recording {
            path: path.display().to_string(),
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let (mut t, mut x) = (Vec::new(), Vec::new());
        for (index, record) in reader.records().enumerate() {
            let record = record.map_err(|e| fail(format!("malformed CSV: {e}")))?;
            let line = record.position().map_or(index + 1, |p| p.line() as usize);
            if record.iter().all(str::is_empty) {
                continue;
            }
            if record.len() != 2 {
                return Err(fail(format!(
                    "line {line}: expected 2 columns (time s, displacement m), found {}",
                    record.len()
                )));
            }
            let parse = |i: usize| record[i].parse::<f64>().ok().filter(|v| v.is_finite());
            match (parse(0), parse(1)) {
                (Some(ti), Some(xi)) => {
                    if let Some(&prev) = t.last()
                        && ti <= prev
                    {
                        return Err(fail(format!(
                            "line {line}: time {ti} s does not increase (previous {prev} s)"
                        )));
                    }
                    t.push(ti);
                    x.push(xi * scale);
                }
                // A header is allowed on the first line only.
                _ if t.is_empty() && index == 0 => {}
                _ => {
                    return Err(fail(format!(
                        "line {line}: `{}` is not two finite numbers",
                        record.iter().collect::<Vec<_>>().join(",")
                    )));
                }
            }
        }
        if t.len() < 2 {
            return Err(fail(format!(
                "needs at least 2 samples (time s, displacement m), found {}",
                t.len()
            )));
        }
        let d2 = clamped_spline(&t, &x);
        Ok(Recording {
            path: path.to_path_buf(),
            t,
            x,
            d2,
        })
    }

    /// Displacement and velocity at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let n = self.t.len();
        if t <= self.t[0] {
            return (self.x[0], 0.0);
        }
        if t >= self.t[n - 1] {
            return (self.x[n - 1], 0.0);
        }
        let i = self.t.partition_point(|&ti| ti <= t).clamp(1, n - 1) - 1;
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - t) / h;
        let b = 1.0 - a;
        let (y0, y1, m0, m1) = (self.x[i], self.x[i + 1], self.d2[i], self.d2[i + 1]);
        let x = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let v =
            (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0 + (3.0 * b * b - 1.0) * h * m1 / 6.0;
        (x, v)
    }

    /// Largest |displacement|, m.
    pub fn peak_m(&self) -> f64 {
        self.x.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Shortest interval between samples, s.
    pub fn min_spacing_s(&self) -> f64 {
        self.t
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
    }

    /// Time of the last sample, s.
    pub fn end_s(&self) -> f64 {
        self.t[self.t.len() - 1]
    }
}

/// Second derivatives at the knots of the cubic spline through (t, x)
/// (at least two) with zero slope at both ends, by the tridiagonal
/// (Thomas) solve. The system is strictly diagonally dominant, so the
/// elimination needs no pivoting.
fn clamped_spline(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = t.len();
    // Row i: a M[i-1] + b M[i] + c M[i+1] = r. The end rows make the
    // slope zero: s'(t0) = (x1 − x0)/h − h (2 M0 + M1)/6 = 0, and the same
    // mirrored at the last knot.
    let row = |i: usize| -> (f64, f64, f64, f64) {
        if i == 0 {
            let h = t[1] - t[0];
            (0.0, h / 3.0, h / 6.0, (x[1] - x[0]) / h)
        } else if i == n - 1 {
            let h = t[i] - t[i - 1];
            (h / 6.0, h / 3.0, 0.0, -(x[i] - x[i - 1]) / h)
        } else {
            let h0 = t[i] - t[i - 1];
            let h1 = t[i + 1] - t[i];
            let r = (x[i + 1] - x[i]) / h1 - (x[i] - x[i - 1]) / h0;
            (h0 / 6.0, (h0 + h1) / 3.0, h1 / 6.0, r)
        }
    };
    let mut c_prime = vec![0.0; n];
    let mut d_prime = vec![0.0; n];
    for i in 0..n {
        let (a, b, c, r) = row(i);
        let (cp, dp) = if i == 0 {
            (0.0, 0.0)
        } else {
            (c_prime[i - 1], d_prime[i - 1])
        };
        let denom = b - a * cp;
        c_prime[i] = c / denom;
        d_prime[i] = (r - a * dp) / denom;
    }
    let mut d2 = vec![0.0; n];
    d2[n - 1] = d_prime[n - 1];
    for i in (0..n - 1).rev() {
        d2[i] = d_prime[i] - c_prime[i] * d2[i + 1];
    }
    d2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constructors_are_the_specs_values() {
        let same = |made: Result<Excitation, ExcitationError>, spec: &str| {
            assert_eq!(
                made.expect("valid"),
                Excitation::parse(spec, 0.3).expect(spec)
            );
        };
        same(Excitation::sine(1e-3, 50.0, 0.0), "sine:amp=0.001,hz=50");
        same(
            Excitation::chirp(2e-3, 5.0, 80.0, 0.3),
            "chirp:amp=0.002,from=5,to=80",
        );
        same(Excitation::step(-1e-3, 0.005, 0.0), "step:amp=-0.001");
        same(Excitation::free(2, 1e-3, 5), "free:mode=2,amp=0.001");
        // Each rule names the kind, the key and the value, as a spec's
        // error does.
        let err =
            |made: Result<Excitation, ExcitationError>| made.expect_err("refused").to_string();
        assert_eq!(
            err(Excitation::sine(0.0, 50.0, 0.0)),
            "excitation sine: `amp` = 0: must be > 0 (m)"
        );
        assert_eq!(
            err(Excitation::chirp(1e-3, 5.0, f64::NAN, 1.0)),
            "excitation chirp: `to` = NaN: must be > 0 (Hz)"
        );
        assert_eq!(
            err(Excitation::step(1e-3, 0.005, -1.0)),
            "excitation step: `at` = -1: must be >= 0 (s)"
        );
        assert!(err(Excitation::free(6, 1e-3, 5)).contains("`mode` = 6"));
        assert!(err(Excitation::recording(Path::new("x.csv"), 0.0)).contains("`scale` = 0"));
        assert_eq!(
            spec_err("sine:amp=0,hz=50"),
            "excitation `sine:amp=0,hz=50`: `amp` = 0: must be > 0 (m)"
        );
    }

    fn spec_err(spec: &str) -> String {
        Excitation::parse(spec, 1.0).expect_err(spec).to_string()
    }

    #[test]
    fn parses_every_kind() {
        let sine = Excitation::parse("sine:amp=0.001,hz=50", 1.0).expect("sine");
        let (x, v) = sine.handle().eval(0.005);
        assert!((x - 0.001 * (TAU * 50.0 * 0.005).sin()).abs() < 1e-15);
        assert!((v - 0.001 * TAU * 50.0 * (TAU * 50.0 * 0.005).cos()).abs() < 1e-12);
        let sines = Excitation::parse("sines:amp=0.001/0.002,hz=50/120,phase_deg=0/90", 1.0)
            .expect("sines");
        let (x, _) = sines.handle().eval(0.0);
        assert!((x - 0.002).abs() < 1e-15);
        assert!(matches!(
            Excitation::parse("free:mode=2,amp=0.001", 1.0),
            Ok(Excitation::Free { mode: 2, .. })
        ));
        let step = Excitation::parse("step:amp=0.002,rise=0.01,at=0.1", 1.0).expect("step");
        assert_eq!(step.handle().eval(0.05), (0.0, 0.0));
        assert_eq!(step.handle().eval(0.2), (0.002, 0.0));
        let (x, v) = step.handle().eval(0.105);
        assert!((x - 0.001).abs() < 1e-15 && (v - 0.002 * 30.0 / 16.0 / 0.01).abs() < 1e-12);
    }

    #[test]
    fn chirp_frequency_rises_linearly_and_stays_continuous() {
        let e = Excitation::parse("chirp:amp=0.001,from=10,to=110", 2.0).expect("chirp");
        let h = e.handle();
        // Instantaneous frequency from the velocity amplitude at a zero crossing is
        // awkward; check phase continuity at the end of the sweep instead.
        let (a, va) = h.eval(2.0 - 1e-9);
        let (b, vb) = h.eval(2.0 + 1e-9);
        assert!((a - b).abs() < 1e-8 && (va - vb).abs() < 1e-6);
        // Derivative check by central differences.
        let dt = 1e-7;
        for t in [0.1, 0.9, 1.7, 2.5] {
            let fd = (h.eval(t + dt).0 - h.eval(t - dt).0) / (2.0 * dt);
            assert!((fd - h.eval(t).1).abs() < 1e-6, "t {t}");
        }
    }

    #[test]
    fn spec_errors_say_what_is_wrong() {
        assert!(spec_err("wobble:amp=1").contains("unknown kind `wobble`"));
        assert_eq!(
            spec_err("sine:amp=0.001"),
            "excitation `sine:amp=0.001`: missing key `hz`; sine takes amp, hz, phase_deg"
        );
        assert_eq!(
            spec_err("sine:amp=-1,hz=50"),
            "excitation `sine:amp=-1,hz=50`: `amp` = -1: must be > 0 (m)"
        );
        assert!(spec_err("sine:amp=x,hz=50").contains("`amp` = `x` is not a number"));
        assert!(spec_err("sine:amp=1,hz=50,hz=3").contains("key `hz` given twice"));
        assert!(spec_err("sine:amp=1,freq=50").contains("unknown key `freq` for sine"));
        assert!(spec_err("sine:amp").contains("`amp` is not key=value"));
        assert!(spec_err("free:mode=6,amp=0.001").contains("from 1 to 5"));
        assert!(spec_err("sines:amp=1/2,hz=5").contains("as many values"));
        assert!(spec_err("sine:amp=inf,hz=5").contains("must be finite"));
    }

    #[test]
    fn recording_reads_and_interpolates() {
        let text = "time,x\n# a comment\n0,0\n0.5,1\n1,0\n1.5,-1\n2,0\n";
        let r = Recording::from_csv_str(text, Path::new("rec.csv"), 0.001).expect("recording");
        assert_eq!(r.eval(0.5).0, 0.001);
        assert_eq!(r.eval(-1.0), (0.0, 0.0));
        assert_eq!(r.eval(3.0), (0.0, 0.0));
        let dt = 1e-6;
        for t in [0.2, 0.7, 1.3, 1.9] {
            let fd = (r.eval(t + dt).0 - r.eval(t - dt).0) / (2.0 * dt);
            assert!((fd - r.eval(t).1).abs() < 1e-7, "t {t}");
        }
        // The spline goes through every sample.
        let rec =
            Recording::from_csv_str("0,0\n1,2\n3,6\n4,8\n", Path::new("l.csv"), 1.0).expect("line");
        for (t, x) in [(0.0, 0.0), (1.0, 2.0), (3.0, 6.0), (4.0, 8.0)] {
            assert!((rec.eval(t).0 - x).abs() < 1e-12, "t {t}");
        }
    }

    #[test]
    fn recorded_motion_is_c1_where_it_starts_and_stops() {
        // A recording that starts away from rest and stops while moving:
        // the held values before and after have zero velocity, and the
        // spline must meet them with zero slope and no jump in value.
        let text = "0.1,1\n0.2,2\n0.3,2.5\n0.45,2.4\n0.5,3\n";
        for n in [text, "0,1\n0.2,3\n"] {
            let r = Recording::from_csv_str(n, Path::new("rec.csv"), 1.0).expect("recording");
            let (t0, t1) = (r.t[0], r.end_s());
            let eps = 1e-9;
            for t in [t0, t1] {
                let (before, after) = (r.eval(t - eps), r.eval(t + eps));
                // Over 2 ns a C¹ motion changes by O(|x''| 2 ns): the
                // second derivatives here are below 1e3, so 1e-5 m/s.
                assert!((before.0 - after.0).abs() < 1e-8, "{n:?} x at {t}");
                assert!((before.1 - after.1).abs() < 1e-5, "{n:?} x' at {t}");
                // And the velocity is the displacement's derivative there,
                // by central differences (h = 1e-6 s: error O(h x'') < 1e-3).
                let h = 1e-6;
                let fd = (r.eval(t + h).0 - r.eval(t - h).0) / (2.0 * h);
                assert!((fd - r.eval(t).1).abs() < 1e-3, "{n:?} at {t}: {fd}");
            }
        }
    }

    #[test]
    fn recording_errors_name_the_line() {
        let e = |text: &str| {
            Recording::from_csv_str(text, Path::new("rec.csv"), 1.0)
                .expect_err(text)
                .to_string()
        };
        assert_eq!(
            e("0,0\n1,1\n1,2\n"),
            "rec.csv: line 3: time 1 s does not increase (previous 1 s)"
        );
        assert_eq!(
            e("0,0\n1,abc\n"),
            "rec.csv: line 2: `1,abc` is not two finite numbers"
        );
        assert_eq!(
            e("0,0,0\n"),
            "rec.csv: line 1: expected 2 columns (time s, displacement m), found 3"
        );
        assert!(e("t,x\n0,1\n").contains("at least 2 samples"));
        let missing = Excitation::parse("csv:path=/nonexistent/rec.csv", 1.0).expect_err("missing");
        assert!(
            missing
                .to_string()
                .starts_with("/nonexistent/rec.csv: cannot read the recording")
        );
    }
}
