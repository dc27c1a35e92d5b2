//! The GUI-free side of the explorer's Fit panel and ISO band: what to fit
//! (the ISO 10068 mean of an axis, or a CSV of measured data), which
//! parameters with which bounds, and the fit itself on its own thread with
//! progress and cancel ([`handarm::physics::fit`], the code of
//! `handarm-headless fit`).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use handarm::draw::figure::captions;
use handarm::hav::iso10068::Axis;
use handarm::physics::fit::{FitModel, FitOptions, FitReport, FreeParam, Progress, Target, fit};
use handarm::physics::measured::DrivingPointData;
use handarm::physics::network::{Field, Key, Network, Node, Part};

use super::worker::Worker;

/// What the fit matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitSource {
    /// The ISO 10068 mean of [`FitInputs::axis`].
    Iso,
    /// The loaded CSV.
    Data,
}

/// One row of the free-parameter table: a key of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeRow {
    /// The parameter.
    pub key: Key,
    /// Whether it is fitted.
    pub on: bool,
    /// Lower bound, SI unit.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

/// The Fit panel's inputs.
#[derive(Debug, Clone)]
pub struct FitInputs {
    /// What to fit.
    pub source: FitSource,
    /// The ISO axis fitted and drawn behind the impedance plot.
    pub axis: Axis,
    /// Draw the ISO band behind the impedance plot.
    pub show_band: bool,
    /// Path in the data field.
    pub data_path: String,
    /// The loaded data and the file they came from.
    pub data: Option<(String, DrivingPointData)>,
    /// Every key of the model but a rest angle, with its bounds.
    pub rows: Vec<FreeRow>,
    /// Starts of the iteration.
    pub starts: usize,
}

impl FitInputs {
    /// The defaults around `network` ([`FitInputs::set_model`]).
    pub fn new(network: &Network) -> FitInputs {
        let mut inputs = FitInputs {
            source: FitSource::Iso,
            axis: network.axis().unwrap_or(Axis::Zh),
            show_band: true,
            data_path: "measured.csv".to_owned(),
            data: None,
            rows: Vec::new(),
            starts: FitOptions::default().starts,
        };
        inputs.set_model(network);
        inputs
    }

    /// The rows of `network`'s keys, bounds around its values: its
    /// contacts with the handle free (the elements the impedance sees
    /// first), as k1 and c1 are on the seed arm, and its first body's
    /// mass.
    pub fn set_model(&mut self, network: &Network) {
        let handle = |key: Key| match key.part {
            Part::Element(i) => {
                let [a, b] = network.elements()[i].between;
                a == Node::Handle || b == Node::Handle
            }
            Part::Body(0) => true,
            _ => false,
        };
        self.rows = network
            .keys()
            .into_iter()
            .filter(|k| k.field != Field::RestAngle)
            .map(|key| {
                let f = FreeParam::around_in(key, network.get(key), key.field.range());
                FreeRow {
                    key,
                    on: handle(key) && network.get(key) > 0.0,
                    lower: f.lower,
                    upper: f.upper,
                }
            })
            .collect();
    }

    /// Resets every row's bounds around `network`'s values (after they
    /// changed under them).
    pub fn rebound(&mut self, network: &Network) {
        for row in &mut self.rows {
            let f = FreeParam::around_in(row.key, network.get(row.key), row.key.field.range());
            (row.lower, row.upper) = (f.lower, f.upper);
        }
    }

    /// Loads the CSV at `path`; the error is the parser's message.
    pub fn load_data(&mut self, path: &Path) -> Result<usize, String> {
        let data = DrivingPointData::from_file(path).map_err(|e| e.to_string())?;
        let n = data.points.len();
        self.data = Some((path.display().to_string(), data));
        self.source = FitSource::Data;
        Ok(n)
    }

    /// What the fit matches now, and a phrase naming it.
    pub fn target(&self) -> Result<(Target, String), String> {
        match (self.source, &self.data) {
            (FitSource::Iso, _) => Ok((
                Target::iso(self.axis),
                format!("the ISO 10068 {} mean", self.axis.name()),
            )),
            (FitSource::Data, Some((file, data))) => {
                Ok((Target::from_data(data), format!("the data of {file}")))
            }
            (FitSource::Data, None) => Err("load a data file first".to_owned()),
        }
    }

    /// The free parameters.
    pub fn free(&self) -> Vec<FreeParam<Key>> {
        (self.rows.iter())
            .filter(|r| r.on)
            .map(|r| FreeParam {
                key: r.key,
                lower: r.lower,
                upper: r.upper,
            })
            .collect()
    }
}

/// A fit's r.m.s. misfit before and after, as the Fit tab and the status
/// line say it (the explorer fits the impedance, magnitude and phase).
pub fn misfit<M: FitModel>(report: &FitReport<M>) -> String {
    captions::fit_misfit(
        "ln|Z|",
        (report.rms_ln_abs_before, report.rms_ln_abs),
        Some((report.rms_phase_deg_before, report.rms_phase_deg)),
    )
}

/// A fit running on its own [`Worker`] thread, with progress and cancel.
#[derive(Debug)]
pub struct FitJob<M: FitModel = Network> {
    /// What it fits, for messages.
    pub what: String,
    progress: Arc<Mutex<Option<Progress>>>,
    cancel: Arc<AtomicBool>,
    worker: Worker<Result<FitReport<M>, String>>,
}

impl<M> FitJob<M>
where
    M: FitModel + Send + 'static,
    M::Key: Send,
{
    /// Starts fitting `free` of `start` to `target`.
    pub fn spawn(
        start: M,
        target: Target,
        free: Vec<FreeParam<M::Key>>,
        starts: usize,
        what: String,
    ) -> FitJob<M> {
        let progress = Arc::new(Mutex::new(None));
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c) = (progress.clone(), cancel.clone());
        let worker = Worker::spawn(move || {
            let opts = FitOptions {
                starts: starts.max(1),
                ..FitOptions::default()
            };
            fit(&start, &target, &free, &opts, |now| {
                if let Ok(mut slot) = p.lock() {
                    *slot = Some(*now);
                }
                !c.load(Ordering::Relaxed)
            })
            .map_err(|e| e.to_string())
        });
        FitJob {
            what,
            progress,
            cancel,
            worker,
        }
    }

    /// The latest progress report.
    pub fn progress(&self) -> Option<Progress> {
        self.progress.lock().ok().and_then(|p| *p)
    }

    /// The fraction done, 0..1, by starts.
    pub fn fraction(&self) -> f64 {
        self.progress().map_or(0.0, |p| {
            (p.start as f64 + (p.iteration as f64 / 50.0).min(0.95)) / p.starts.max(1) as f64
        })
    }

    /// Asks the worker to stop.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The outcome, once there is one.
    pub fn poll(&mut self) -> Option<Result<FitReport<M>, String>> {
        let outcome = self.worker.poll()?;
        Some(outcome.unwrap_or_else(|why| Err(format!("the fit failed: {why}"))))
    }
}
