//! The explorer's work off the UI thread: simulation runs and fits,
//! started, polled, cancelled, accepted and undone, each routed to the
//! model shown.

use std::path::Path;
use std::time::Instant;

use crate::app::calibration::{FitJob, misfit};
use crate::app::session::SimRun;
use crate::app::shared::SimJob;
use handarm::draw::number::fixed;
use handarm::draw::scene::animate::ModeMotion;
use handarm::draw::scene::shown::Run;
use handarm::physics::excitation::Excitation;
use handarm::physics::fit::{FitModel, FitReport};
use handarm::physics::network::dynamics::simulate_with_progress;
use handarm::physics::simulate::SimOptions;

use super::{AppState, ExcitationKind, Level, PlotTab, Source};

impl AppState {
    /// The excitation spec of the trajectory inputs.
    pub fn excitation_spec(&self) -> String {
        let s = &self.sim;
        let amp = s.amp_mm * 1e-3;
        match s.kind {
            ExcitationKind::Sine => format!("sine:amp={amp},hz={}", s.hz),
            ExcitationKind::Chirp => {
                format!("chirp:amp={amp},from={},to={}", s.from_hz, s.to_hz)
            }
            ExcitationKind::Step => format!("step:amp={amp},rise={}", s.rise_ms * 1e-3),
            ExcitationKind::Csv => format!("csv:path={},scale={}", s.csv_path, s.csv_scale),
            ExcitationKind::Free => {
                // The spec numbers modes in frequency order; the panel by track.
                let mode = self
                    .sorted_mode(s.free_mode.saturating_sub(1), ModeMotion::Undamped)
                    .unwrap_or(s.free_mode);
                format!("free:mode={mode},amp={amp}")
            }
        }
    }

    /// The excitation of the trajectory inputs, built from their values
    /// (a recording's path is taken as it is, commas and all).
    pub fn excitation(&self) -> Result<Excitation, String> {
        let s = &self.sim;
        let amp = s.amp_mm * 1e-3;
        match s.kind {
            ExcitationKind::Sine => Excitation::sine(amp, s.hz, 0.0),
            ExcitationKind::Chirp => Excitation::chirp(amp, s.from_hz, s.to_hz, s.duration_s),
            ExcitationKind::Step => Excitation::step(amp, s.rise_ms * 1e-3, 0.0),
            ExcitationKind::Csv => Excitation::recording(Path::new(&s.csv_path), s.csv_scale),
            ExcitationKind::Free => {
                let mode = self
                    .sorted_mode(s.free_mode.saturating_sub(1), ModeMotion::Undamped)
                    .unwrap_or(s.free_mode);
                Excitation::free(mode, amp, self.session.solution.lin.dof())
            }
        }
        .map_err(|e| e.to_string())
    }

    /// Starts a simulation of the trajectory inputs on a thread (a running
    /// one is cancelled). Errors in the inputs become a message.
    pub fn start_simulation(&mut self) {
        if let Some(job) = self.session.job.take() {
            job.cancel();
        }
        let spec = self.excitation_spec();
        let excitation = match self.excitation() {
            Ok(e) => e,
            Err(e) => {
                self.message(Level::Error, e);
                return;
            }
        };
        let opts = SimOptions {
            duration_s: self.sim.duration_s,
            sample_hz: self.sim.sample_hz,
            linear: self.sim.linear,
            ..SimOptions::default()
        };
        let lin = self.session.solution.lin.clone();
        let run = lin.clone();
        self.session.job = Some(SimJob::spawn(spec, lin, opts.linear, move |progress| {
            simulate_with_progress(&run, &excitation, &opts, progress)
        }));
    }

    /// Cancels the running simulation.
    pub fn cancel_simulation(&mut self) {
        let spec = self.session.job.take().map(|job| {
            job.cancel();
            job.spec
        });
        if let Some(spec) = spec {
            self.message(Level::Info, format!("cancelled the run of {spec}"));
        }
    }

    /// Whether a simulation is running, and how far it is.
    pub fn sim_progress(&self) -> Option<f64> {
        self.session.job.as_ref().map(SimJob::progress)
    }

    /// Whether a fit is running, and how far it is.
    pub fn fit_progress(&self) -> Option<f64> {
        self.session.fit_job.as_ref().map(FitJob::fraction)
    }

    /// Asks the running fit to stop.
    pub fn cancel_fit(&self) {
        if let Some(job) = &self.session.fit_job {
            job.cancel();
        }
    }

    /// Starts fitting the Fit panel's free parameters (one fit at a time).
    pub fn start_fit(&mut self) {
        if self.fit_progress().is_some() {
            return;
        }
        let free = self.fit.free();
        let started = match (free.is_empty(), self.fit.target()) {
            (true, _) => Err("tick at least one parameter to fit".to_owned()),
            (false, Ok((target, what))) => {
                let start = self.session.network().clone();
                self.session.fit_job =
                    Some(FitJob::spawn(start, target, free, self.fit.starts, what));
                Ok(())
            }
            (false, Err(e)) => Err(e),
        };
        if let Err(e) = started {
            self.message(Level::Error, format!("fit: {e}"));
        }
    }

    /// Collects a finished fit. Returns whether the state changed.
    pub fn poll_fit(&mut self) -> bool {
        let net = &mut self.session;
        let done = finished(&mut net.fit_job).map(|(job, outcome)| {
            let line = outcome
                .as_ref()
                .map(|r| fit_summary(&job.what, r))
                .map_err(String::clone);
            if let Ok(report) = outcome {
                net.fit_result = Some((report, job.what));
            }
            line
        });
        match done {
            None => false,
            Some(line) => {
                match line {
                    Ok(line) => self.message(Level::Info, line),
                    Err(e) => self.message(Level::Error, format!("fit: {e}")),
                }
                true
            }
        }
    }

    /// Whether there is a fit to accept or discard.
    pub fn has_fit_result(&self) -> bool {
        self.session.fit_result.is_some()
    }

    /// Discards the last fit.
    pub fn discard_fit(&mut self) {
        self.session.fit_result = None;
    }

    /// Whether an accepted fit can be undone.
    pub fn can_undo_fit(&self) -> bool {
        !self.session.undo.is_empty()
    }

    /// Applies the last fit's parameters (the current ones go on the undo
    /// stack); they animate at once like any other edit.
    pub fn accept_fit(&mut self) {
        let net = &mut self.session;
        let Some((report, what)) = net.fit_result.take() else {
            return;
        };
        let before = (net.network().clone(), self.origin.clone());
        let applied = net.apply(&report.params);
        if applied.is_ok() {
            net.refresh_fields();
            net.undo.push(before.clone());
            self.origin = format!("{} fitted to {what}", before.1);
        }
        match applied {
            Ok(()) => self.message(Level::Info, format!("applied the fit to {what}")),
            Err(e) => self.message(Level::Error, format!("fit: {e}")),
        }
    }

    /// Restores the parameters an accepted fit replaced.
    pub fn undo_fit(&mut self) {
        let net = &mut self.session;
        let Some((network, origin)) = net.undo.pop() else {
            return;
        };
        let applied = net.apply(&network);
        if applied.is_ok() {
            net.refresh_fields();
            self.origin = origin;
        }
        match applied {
            Ok(()) => self.message(Level::Info, "restored the model before the fit"),
            Err(e) => self.message(Level::Error, e),
        }
    }

    /// Collects a finished simulation. Returns whether the state changed.
    pub fn poll_job(&mut self) -> bool {
        let net = &mut self.session;
        let Some((job, outcome)) = finished_run(&mut net.job) else {
            return false;
        };
        let line = match outcome {
            Ok(trajectory) => 'run: {
                let what = format!("{} simulation, {}", run_kind(job.linear), job.spec);
                let Some(drawn) = Run::of_trajectory(what, &job.params, &trajectory) else {
                    break 'run Err(format!("{}: the run gave no samples", job.spec));
                };
                let line = run_summary(
                    &job.spec,
                    trajectory.t.len(),
                    trajectory.stats.steps,
                    &job.started,
                );
                net.run = Some(SimRun {
                    spec: job.spec,
                    lin: job.params,
                    trajectory,
                    drawn,
                    wall_s: job.started.elapsed().as_secs_f64(),
                });
                Ok(line)
            }
            Err(e) => Err(e),
        };
        match line {
            Ok(line) => {
                self.message(Level::Info, line);
                self.show_new_run();
            }
            Err(e) => self.message(Level::Error, e),
        }
        true
    }

    /// A finished run is shown: the view plays it, the plots show q(t)
    /// unless the command line chose a tab.
    fn show_new_run(&mut self) {
        self.source = Source::Trajectory;
        self.anim.t_s = 0.0;
        if self.plot != PlotTab::Energy && !self.keep_plot_tab {
            self.plot = PlotTab::Coordinates;
        }
        self.keep_plot_tab = false;
    }

    /// Waits for the running simulation.
    #[cfg(test)]
    pub fn wait_for_job(&mut self) {
        while self.sim_progress().is_some() {
            if !self.poll_job() {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
    }
}

/// A finished fit and its outcome.
type FitOutcome<M> = (FitJob<M>, Result<FitReport<M>, String>);

/// The job and its outcome, once it finished.
fn finished<M>(slot: &mut Option<FitJob<M>>) -> Option<FitOutcome<M>>
where
    M: FitModel + Send + 'static,
    M::Key: Send,
{
    let outcome = slot.as_mut()?.poll()?;
    slot.take().map(|job| (job, outcome))
}

/// A finished run and its outcome in words: the trajectory, or why not.
fn finished_run<P, T: Send + 'static>(
    slot: &mut Option<SimJob<P, T>>,
) -> Option<(SimJob<P, T>, Result<T, String>)> {
    let outcome = slot.as_mut()?.worker.poll()?;
    let job = slot.take()?;
    let outcome = match outcome {
        Ok(Ok(t)) => Ok(t),
        Ok(Err(e)) => Err(format!("{}: {e}", job.spec)),
        Err(why) => Err(format!(
            "the simulation of {} failed unexpectedly: {why}",
            job.spec
        )),
    };
    Some((job, outcome))
}

/// The message of a finished run.
fn run_summary(spec: &str, samples: usize, steps: usize, started: &Instant) -> String {
    format!(
        "simulated {spec} ({samples} samples, {steps} steps) in {} ms",
        fixed(started.elapsed().as_secs_f64() * 1e3, 0)
    )
}

/// The message of a finished fit.
fn fit_summary<M: FitModel>(what: &str, report: &FitReport<M>) -> String {
    format!(
        "fit to {what}: r.m.s. {}{}",
        misfit(report),
        if report.converged {
            ""
        } else {
            " (not converged)"
        }
    )
}

/// A run's equations in words.
fn run_kind(linear: bool) -> &'static str {
    if linear { "linearised" } else { "nonlinear" }
}
