//! What hears an experiment's progress: the start (with the set-up), every trial, the end.

use std::path::Path;

use ilnn_core::{GainChoice, TrialSummary};

/// What an [`Observer`] hears when a controller's experiment starts.
#[derive(Debug)]
pub struct Started<'a> {
    /// The experiment file.
    pub experiment: &'a Path,
    /// The controller's name.
    pub controller: &'a str,
    /// The controlled joints.
    pub joints: &'a [String],
    /// What the errors are of (their unit: rad or m).
    pub tracked: crate::Tracked,
    /// Control intervals per trial `N`.
    pub samples: usize,
    /// Sample period `T`, s.
    pub period: f64,
    /// The first trial to run (after a resume, the next one).
    pub first_trial: usize,
    /// Trials in all.
    pub trials: usize,
    /// The ILNN gains chosen from the model and the sample period, if any were.
    pub gains: Option<&'a GainChoice>,
    /// A baseline's settings, when its feedback was derived from the model.
    pub baseline_settings: Option<&'a serde_json::Value>,
    /// Warnings about the set-up.
    pub warnings: &'a [String],
}

/// Told of an experiment's progress (a console table, a progress bar, a log). Every method does nothing by
/// default.
pub trait Observer {
    /// Before the first trial.
    fn started(&mut self, _start: &Started<'_>) {}
    /// After every trial.
    fn trial(&mut self, _trial: &TrialSummary) {}
    /// After the last trial.
    fn finished(&mut self) {}
}

/// The observer that observes nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}
