//! What the explorer shows at a moment: the display scale, the frame of
//! a mode or a run (the pose, its overlays and caption) for the view, and
//! the movie its GIF export renders.

use handarm::draw::scene::Overlay;
use handarm::draw::scene::Scene;
use handarm::draw::scene::animate::UNIT_PEAK_M;
use handarm::draw::scene::layout::{Frame, Pose, build};
use handarm::draw::scene::shown::{Reading, Shown, mode_shown};
use handarm::physics::network::linear::Linear;

use super::{AppState, Movie, Source};

/// The caption's line under a run made with other values than those shown.
const EARLIER_RUN: &str = "(run with earlier parameters: run again to update)";

impl AppState {
    /// Display scale (drawn per physical displacement) of what is shown.
    pub fn scale(&self) -> f64 {
        let peak = self.session.run.as_ref().map(|r| r.drawn.peak_m());
        match (self.source, peak) {
            (Source::Trajectory, Some(peak_m)) if peak_m > 0.0 => self.anim.amplitude_m / peak_m,
            _ => self.anim.amplitude_m / UNIT_PEAK_M,
        }
    }

    /// What to draw now: the pose, faint extras, the caption.
    #[cfg(test)]
    pub fn frame_content(&self) -> (Pose, Vec<Overlay<Pose>>, Vec<String>) {
        self.frame_at(self.anim.t_s)
    }

    /// How the captions read now.
    fn reading(&self) -> Reading<'_> {
        Reading {
            origin: &self.origin,
            amplitude_m: self.anim.amplitude_m,
            slower: self.effective_slow_factor(),
            scale: self.scale(),
        }
    }

    /// The scene the view shows now, `aspect` its width over its height
    /// (and what a Save click writes).
    pub fn view_scene(&self, aspect: f64) -> Scene {
        self.scene_at(self.anim.t_s, aspect)
    }

    /// The scene at animation time `t_s`.
    pub fn scene_at(&self, t_s: f64, aspect: f64) -> Scene {
        let (pose, overlays, caption) = self.frame_at(t_s);
        build(&Frame {
            network: self.session.network(),
            layout: &self.session.solution.layout,
            pose: &pose,
            scale: self.scale(),
            overlays: &overlays,
            caption: &caption,
            view: &self.anim.view,
            aspect,
        })
    }

    /// What to draw at animation time `t_s`: the pose, its overlays and
    /// the caption.
    pub fn frame_at(&self, t_s: f64) -> (Pose, Vec<Overlay<Pose>>, Vec<String>) {
        let lin = &self.session.solution.lin;
        let extras = self.anim.extras;
        let shown = match (self.source, &self.session.run) {
            (Source::Trajectory, Some(run)) => {
                let mut shown = run.drawn.shown(t_s, extras, &self.reading());
                if run.lin.network != lin.network {
                    shown.caption.push(EARLIER_RUN.to_string());
                }
                shown
            }
            _ => match self.animation() {
                Ok(a) => mode_shown(a, t_s, extras, &self.reading()),
                Err(e) => Shown::plain(rest_pose(lin), vec![self.origin.clone(), e]),
            },
        };
        (shown.pose, shown.overlays, shown.caption)
    }

    /// What a GIF of what is shown holds: the drawing and `count` frames
    /// of one loop (a mode's cycle or the whole run), each as the window
    /// shows it (pose, overlays, caption).
    pub fn export_movie(&self, count: usize) -> Movie {
        let frames = (self.export_times(count).into_iter())
            .map(|t| {
                let (pose, overlays, caption) = self.frame_at(t);
                Shown {
                    pose,
                    overlays,
                    caption,
                }
            })
            .collect();
        Movie {
            network: self.session.network().clone(),
            frames,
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
fn rest_pose(lin: &Linear) -> Pose {
    let mut q = vec![0.0; lin.dof()];
    for (i, a) in lin.rest_angles() {
        q[i] = a;
    }
    Pose { q, x0: 0.0 }
}
