//! What the explorer shows at a moment: the display scale, the frame of
//! a mode or a run (the pose, its overlays and caption) for the view, and
//! the movie its GIF export renders.

use crate::app::net_state::NetSession;
use handarm::draw::animate::{ModeAnimation, NetPlayback, Playback, UNIT_PEAK_M};
use handarm::draw::captions;
use handarm::draw::net_scene::{NetFrame, NetOverlay, NetPose, build_network};
use handarm::draw::scene::{self, Frame, Layout, Overlay, PALETTE, Pose, Rgba, Scene};
use handarm::draw::shown::Shown;
use handarm::physics::network::linear::NetLinear;

use super::{AppState, Extras, Movie, SimRun, Source};

impl AppState {
    /// Display scale (drawn per physical displacement) of what is shown.
    pub fn scale(&self) -> f64 {
        let peak = match &self.net {
            Some(net) => net.run.as_ref().map(|r| r.peak_m),
            None => self.run.as_ref().map(|r| r.peak_m),
        };
        match (self.source, peak) {
            (Source::Trajectory, Some(peak_m)) if peak_m > 0.0 => self.anim.amplitude_m / peak_m,
            _ => self.anim.amplitude_m / UNIT_PEAK_M,
        }
    }

    /// What to draw now: the pose, faint extras, the caption.
    #[cfg(test)]
    pub fn frame_content(&self) -> (Pose, Vec<Overlay>, Vec<String>) {
        self.frame_at(self.anim.t_s)
    }

    /// What to draw at animation time `t_s`.
    pub fn frame_at(&self, t_s: f64) -> (Pose, Vec<Overlay>, Vec<String>) {
        let rest = Pose::reference(self.params());
        match (self.source, &self.run) {
            (Source::Trajectory, Some(run)) => self.trajectory_content(run, t_s),
            _ => match self.animation() {
                Ok(a) => self.mode_content(&a, t_s),
                Err(e) => (rest, Vec::new(), vec![self.origin.clone(), e]),
            },
        }
    }

    fn mode_content(&self, a: &ModeAnimation, t: f64) -> (Pose, Vec<Overlay>, Vec<String>) {
        let slower = self.effective_slow_factor();
        let caption = captions::mode_frame(&self.origin, a, self.anim.amplitude_m, t, slower);
        let overlays = mode_overlays(
            self.anim.extras,
            || a.extremes(),
            |t| a.pose_at(t),
            a.period_s(),
            t,
        )
        .into_iter()
        .map(|(pose, color, alpha)| Overlay { pose, color, alpha })
        .collect();
        (a.pose_at(t), overlays, caption)
    }

    fn trajectory_content(&self, run: &SimRun, t_s: f64) -> (Pose, Vec<Overlay>, Vec<String>) {
        let p = Playback::new(&run.trajectory);
        let i = self.run_index_at(t_s).unwrap_or(0);
        let duration = self.run_duration_s().unwrap_or(0.0);
        let mut caption = captions::run_frame(
            &self.origin,
            &format!("{} simulation, {}", run_kind(run.linear), run.spec),
            (p.time_s(i), duration),
            self.effective_slow_factor(),
            self.scale(),
        );
        if run.params != *self.params() {
            caption.push("(run with earlier parameters: run again to update)".to_string());
        }
        let overlays = run_overlays(self.anim.extras, || p.extremes(), |k| p.pose(k), p.len(), i)
            .into_iter()
            .map(|(pose, color, alpha)| Overlay { pose, color, alpha })
            .collect();
        let pose = if p.is_empty() {
            Pose::reference(self.params())
        } else {
            p.pose(i)
        };
        (pose, overlays, caption)
    }

    /// The scene the view shows now, `aspect` its width over its height
    /// (and what a Save click writes).
    pub fn view_scene(&self, aspect: f64) -> Scene {
        self.scene_at(self.anim.t_s, aspect)
    }

    /// The scene at animation time `t_s`.
    pub fn scene_at(&self, t_s: f64, aspect: f64) -> Scene {
        match &self.net {
            Some(net) => {
                let (pose, overlays, caption) = self.net_frame_at(net, t_s);
                build_network(&NetFrame {
                    network: net.network(),
                    layout: &net.solution.layout,
                    pose: &pose,
                    scale: self.scale(),
                    overlays: &overlays,
                    caption: &caption,
                    view: &self.anim.view,
                    aspect,
                })
            }
            None => {
                let (pose, overlays, caption) = self.frame_at(t_s);
                scene::build(&Frame {
                    params: self.params(),
                    layout: &Layout::default(),
                    pose,
                    scale: self.scale(),
                    overlays: &overlays,
                    caption: &caption,
                    view: &self.anim.view,
                    aspect,
                })
            }
        }
    }

    /// What to draw of the network at animation time `t_s`.
    pub fn net_frame_at(
        &self,
        net: &NetSession,
        t_s: f64,
    ) -> (NetPose, Vec<NetOverlay>, Vec<String>) {
        let overlay = |(pose, color, alpha)| NetOverlay { pose, color, alpha };
        let lin = &net.solution.lin;
        if let (Source::Trajectory, Some(run)) = (self.source, &net.run) {
            let p = NetPlayback::new(&run.lin, &run.trajectory);
            let i = self.run_index_at(t_s).unwrap_or(0);
            let mut caption = captions::run_frame(
                &self.origin,
                &format!("{} simulation, {}", run_kind(run.linear), run.spec),
                (p.time_s(i), self.run_duration_s().unwrap_or(0.0)),
                self.effective_slow_factor(),
                self.scale(),
            );
            if run.lin.network != lin.network {
                caption.push("(run with earlier parameters: run again to update)".to_string());
            }
            let overlays =
                run_overlays(self.anim.extras, || p.extremes(), |k| p.pose(k), p.len(), i);
            let pose = if p.is_empty() {
                rest_pose(lin)
            } else {
                p.pose(i)
            };
            return (pose, overlays.into_iter().map(overlay).collect(), caption);
        }
        match self.net_animation(net) {
            Ok(a) => {
                let slower = self.effective_slow_factor();
                let caption =
                    captions::mode_frame(&self.origin, &a, self.anim.amplitude_m, t_s, slower);
                let overlays = mode_overlays(
                    self.anim.extras,
                    || a.extremes(),
                    |t| a.pose_at(t),
                    a.period_s(),
                    t_s,
                );
                (
                    a.pose_at(t_s),
                    overlays.into_iter().map(overlay).collect(),
                    caption,
                )
            }
            Err(e) => (rest_pose(lin), Vec::new(), vec![self.origin.clone(), e]),
        }
    }

    /// What a GIF of what is shown holds: the drawing and `count` frames
    /// of one loop (a mode's cycle or the whole run), each as the window
    /// shows it (pose, overlays, caption).
    pub fn export_movie(&self, count: usize) -> Movie {
        let times = self.export_times(count);
        match &self.net {
            Some(net) => Movie::Net(
                net.network().clone(),
                (times.iter())
                    .map(|&t| {
                        let (pose, overlays, caption) = self.net_frame_at(net, t);
                        Shown {
                            pose,
                            overlays,
                            caption,
                        }
                    })
                    .collect(),
            ),
            None => Movie::Seed(
                *self.params(),
                (times.iter())
                    .map(|&t| {
                        let (pose, overlays, caption) = self.frame_at(t);
                        Shown {
                            pose,
                            overlays,
                            caption,
                        }
                    })
                    .collect(),
            ),
        }
    }

    /// The animation times of [`AppState::export_movie`]'s frames.
    fn export_times(&self, count: usize) -> Vec<f64> {
        let run = self.source == Source::Trajectory && self.has_run();
        let span = if run {
            self.run_duration_s().unwrap_or(0.0)
        } else {
            self.mode_times().map_or(0.0, |(_, l)| l)
        };
        (0..count)
            .map(|k| match run {
                true => span * k as f64 / (count.max(2) - 1) as f64,
                false => span * k as f64 / count.max(1) as f64,
            })
            .collect()
    }
}

/// A network at rest.
fn rest_pose(lin: &NetLinear) -> NetPose {
    let mut q = vec![0.0; lin.dof()];
    for (i, a) in lin.rest_angles() {
        q[i] = a;
    }
    NetPose { q, x0: 0.0 }
}

/// The faint configurations behind a mode's pose at `t`: its two extremes
/// (`extremes`), or a trail of the last quarter period (`at`).
fn mode_overlays<P>(
    extras: Extras,
    extremes: impl FnOnce() -> [P; 2],
    at: impl Fn(f64) -> P,
    period_s: f64,
    t: f64,
) -> Vec<(P, Rgba, f32)> {
    match extras {
        Extras::None => Vec::new(),
        Extras::Extremes => {
            let [hi, lo] = extremes();
            vec![(hi, PALETTE.extreme_a, 0.55), (lo, PALETTE.extreme_b, 0.55)]
        }
        Extras::Trail => {
            let step = period_s / 24.0;
            (1..=6)
                .rev()
                .map(|k| {
                    let alpha = 0.5 * (1.0 - k as f32 / 7.0);
                    (at(t - step * k as f64), PALETTE.extreme_a, alpha)
                })
                .collect()
        }
    }
}

/// The faint configurations behind sample `i` of a run of `len` samples:
/// its two extreme samples, or a trail of earlier ones.
fn run_overlays<P>(
    extras: Extras,
    extremes: impl FnOnce() -> [usize; 2],
    pose: impl Fn(usize) -> P,
    len: usize,
    i: usize,
) -> Vec<(P, Rgba, f32)> {
    match extras {
        Extras::None => Vec::new(),
        Extras::Extremes => {
            let [a, b] = extremes();
            vec![
                (pose(a), PALETTE.extreme_a, 0.55),
                (pose(b), PALETTE.extreme_b, 0.55),
            ]
        }
        Extras::Trail => {
            let stride = (len / 200).max(1);
            (1..=6)
                .rev()
                .filter(|k| i >= k * stride)
                .map(|k| {
                    let alpha = 0.5 * (1.0 - k as f32 / 7.0);
                    (pose(i - k * stride), PALETTE.extreme_a, alpha)
                })
                .collect()
        }
    }
}

/// A run's equations in words.
fn run_kind(linear: bool) -> &'static str {
    if linear { "linearised" } else { "nonlinear" }
}
