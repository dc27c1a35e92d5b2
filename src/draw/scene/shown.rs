//! What a frame shows, decided in one place for the explorer's window,
//! its GIF export and `handarm-headless render`: a [`Motion`] (one mode's
//! animation, or a run's poses) at a time, with the faint configurations
//! behind it ([`Extras`]) and its caption ([`captions`]), as a [`Shown`].

use crate::draw::figure::captions;
use crate::draw::scene::animate::{ModeAnimation, Playback, UNIT_PEAK_M};
use crate::draw::scene::layout::Pose;
use crate::draw::scene::{Overlay, PALETTE, Rgba};
use crate::physics::network::dynamics::Trajectory;
use crate::physics::network::linear::Linear;

/// What one frame shows: the pose, the faint configurations behind it
/// (a motion's extremes, a trail) and the caption. The explorer's window
/// and its GIF export draw the same `Shown`, so they show the same thing.
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    /// The configuration.
    pub pose: Pose,
    /// The faint configurations behind it.
    pub overlays: Vec<Overlay<Pose>>,
    /// The caption lines.
    pub caption: Vec<String>,
}

impl Shown {
    /// `pose` with `caption` and nothing behind it.
    pub fn plain(pose: Pose, caption: Vec<String>) -> Shown {
        Shown {
            pose,
            overlays: Vec::new(),
            caption,
        }
    }
}

/// What the faint configurations behind the pose show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extras {
    /// Nothing.
    None,
    /// The two extremes of the motion.
    Extremes,
    /// A fading trail of the last moments.
    Trail,
}

/// What is animated: one mode, or the poses of a run.
#[derive(Debug, Clone)]
pub enum Motion {
    /// One mode.
    Mode(ModeAnimation),
    /// A run.
    Run(Run),
}

/// A run's poses, as drawn: at least one sample.
#[derive(Debug, Clone)]
pub struct Run {
    what: String,
    poses: Vec<Pose>,
    t: Vec<f64>,
    peak_m: f64,
    extremes: [usize; 2],
}

impl Run {
    /// What ran, in words (`what`: "nonlinear simulation, sine:…"), a
    /// pose per sample at the times `t` (s, increasing), its largest point
    /// displacement `peak_m` (m) and the samples of its two extremes;
    /// `None` without samples, with as many poses as times, or with an
    /// extreme that is no sample.
    pub fn new(
        what: String,
        poses: Vec<Pose>,
        t: Vec<f64>,
        peak_m: f64,
        extremes: [usize; 2],
    ) -> Option<Run> {
        let ok =
            !poses.is_empty() && poses.len() == t.len() && extremes.iter().all(|&i| i < t.len());
        ok.then_some(Run {
            what,
            poses,
            t,
            peak_m,
            extremes,
        })
    }

    /// A run of the network `lin` (`what`: in words) as drawn; `None`
    /// without samples.
    pub fn of_trajectory(what: String, lin: &Linear, trajectory: &Trajectory) -> Option<Run> {
        let p = Playback::new(lin, trajectory);
        let poses = (0..p.len()).map(|i| p.pose(i)).collect();
        Run::new(what, poses, trajectory.t.clone(), p.peak_m(), p.extremes())
    }

    /// The largest point displacement, m.
    pub fn peak_m(&self) -> f64 {
        self.peak_m
    }

    /// The sample shown at `t_s`: the first at or after it.
    pub fn sample_at(&self, t_s: f64) -> usize {
        let i = self.t.partition_point(|&ti| ti < t_s);
        i.min(self.t.len() - 1)
    }

    /// The run's duration, s.
    pub fn duration_s(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// What the frame at `t_s` shows ([`Motion::shown`]).
    pub fn shown(&self, t_s: f64, extras: Extras, reading: &Reading<'_>) -> Shown {
        let i = self.sample_at(t_s);
        Shown {
            pose: self.poses[i].clone(),
            overlays: run_overlays(extras, self, i),
            caption: captions::run_frame(
                reading.origin,
                &self.what,
                (self.t[i], self.duration_s()),
                reading.slower,
                reading.scale,
            ),
        }
    }
}

/// What the frame of mode animation `a` at `t_s` shows
/// ([`Motion::shown`]).
pub fn mode_shown(a: &ModeAnimation, t_s: f64, extras: Extras, reading: &Reading<'_>) -> Shown {
    Shown {
        pose: a.pose_at(t_s),
        overlays: mode_overlays(extras, a, t_s),
        caption: captions::mode_frame(reading.origin, a, reading.amplitude_m, t_s, reading.slower),
    }
}

/// How the caption reads: who is shown (`origin`), the mode's drawn peak
/// (`amplitude_m`, m), how much slower than real time it plays
/// (`slower`), and the run's display scale (`scale`).
#[derive(Debug, Clone, Copy)]
pub struct Reading<'a> {
    /// The model and where it came from.
    pub origin: &'a str,
    /// A mode's largest drawn displacement, m.
    pub amplitude_m: f64,
    /// Wall seconds per model second.
    pub slower: f64,
    /// Drawn displacement per physical displacement.
    pub scale: f64,
}

impl Motion {
    /// Drawn displacement per physical displacement, so that the largest
    /// drawn displacement is `amplitude_m`.
    pub fn scale(&self, amplitude_m: f64) -> f64 {
        match self {
            Motion::Mode(_) => amplitude_m / UNIT_PEAK_M,
            Motion::Run(run) if run.peak_m > 0.0 => amplitude_m / run.peak_m,
            Motion::Run(_) => 1.0,
        }
    }

    /// What one loop lasts, s: a mode's loop, or the whole run.
    pub fn loop_s(&self) -> f64 {
        match self {
            Motion::Mode(a) => a.loop_s(),
            Motion::Run(run) => run.duration_s(),
        }
    }

    /// The time of frame `k` of `frames` over one loop: a mode's loop
    /// divided evenly, a run's samples in turn.
    pub fn frame_time(&self, k: usize, frames: usize) -> f64 {
        match self {
            Motion::Mode(a) => a.loop_s() * k as f64 / frames.max(1) as f64,
            Motion::Run(run) => run.t[k.min(run.t.len() - 1)],
        }
    }

    /// What the frame at `t_s` shows, with the faint configurations of
    /// `extras` behind it.
    pub fn shown(&self, t_s: f64, extras: Extras, reading: &Reading<'_>) -> Shown {
        match self {
            Motion::Mode(a) => mode_shown(a, t_s, extras, reading),
            Motion::Run(run) => run.shown(t_s, extras, reading),
        }
    }

    /// The still of the motion: one extreme, the other behind it.
    pub fn still(&self, reading: &Reading<'_>) -> Shown {
        let ([a, b], caption) = match self {
            Motion::Mode(m) => (
                m.extremes(),
                captions::mode_extremes(reading.origin, m, reading.amplitude_m),
            ),
            Motion::Run(run) => {
                let [i, j] = run.extremes;
                (
                    [run.poses[i].clone(), run.poses[j].clone()],
                    captions::run_extremes(reading.origin, &run.what, reading.scale),
                )
            }
        };
        Shown {
            pose: a,
            overlays: vec![second_extreme(b)],
            caption,
        }
    }
}

/// `pose` drawn faint behind the main one in `color` at opacity `alpha`.
fn faint<P>(pose: P, color: Rgba, alpha: f32) -> Overlay<P> {
    Overlay { pose, color, alpha }
}

/// A still's second extreme, drawn over the first in green.
pub fn second_extreme<P>(pose: P) -> Overlay<P> {
    faint(pose, PALETTE.extreme_b, 0.7)
}

/// A strobe's phases as overlays, graded in sRGB from red (the first, one
/// extreme) to green (the last, the other).
pub fn strobe_overlays<P>(phases: Vec<P>) -> Vec<Overlay<P>> {
    let last = phases.len().saturating_sub(1).max(1) as f32;
    let [a, b] = [PALETTE.extreme_a, PALETTE.extreme_b];
    (phases.into_iter().enumerate())
        .map(|(k, pose)| {
            let t = k as f32 / last;
            faint(pose, std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t), 0.8)
        })
        .collect()
}

/// The faint configurations behind a mode's pose at `t`: its two extremes,
/// or a trail of the last quarter period.
fn mode_overlays(extras: Extras, a: &ModeAnimation, t: f64) -> Vec<Overlay<Pose>> {
    match extras {
        Extras::None => Vec::new(),
        Extras::Extremes => {
            let [hi, lo] = a.extremes();
            vec![
                faint(hi, PALETTE.extreme_a, 0.55),
                faint(lo, PALETTE.extreme_b, 0.55),
            ]
        }
        Extras::Trail => {
            let step = a.period_s() / 24.0;
            (1..=6)
                .rev()
                .map(|k| {
                    let alpha = 0.5 * (1.0 - k as f32 / 7.0);
                    faint(a.pose_at(t - step * k as f64), PALETTE.extreme_a, alpha)
                })
                .collect()
        }
    }
}

/// The faint configurations behind sample `i` of a run: its two extreme
/// samples, or a trail of earlier ones.
fn run_overlays(extras: Extras, run: &Run, i: usize) -> Vec<Overlay<Pose>> {
    match extras {
        Extras::None => Vec::new(),
        Extras::Extremes => {
            let [a, b] = run.extremes;
            vec![
                faint(run.poses[a].clone(), PALETTE.extreme_a, 0.55),
                faint(run.poses[b].clone(), PALETTE.extreme_b, 0.55),
            ]
        }
        Extras::Trail => {
            let stride = (run.poses.len() / 200).max(1);
            (1..=6)
                .rev()
                .filter(|k| i >= k * stride)
                .map(|k| {
                    let alpha = 0.5 * (1.0 - k as f32 / 7.0);
                    faint(run.poses[i - k * stride].clone(), PALETTE.extreme_a, alpha)
                })
                .collect()
        }
    }
}
