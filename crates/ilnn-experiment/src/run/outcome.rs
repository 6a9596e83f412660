//! What an experiment gave: its summary, every trial, the kept traces and the learned state.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use ilnn_core::TrialSummary;

use serde::de::DeserializeOwned;

use crate::config::file::ExperimentConfig;
use crate::config::loaded::LoadedExperiment;
use crate::error::{Result, input};
use crate::record::checkpoint::{Checkpoint, relative_base};
use crate::record::journal::read_trials;
use crate::record::out_dir::OutDir;
use crate::run::execute::Executed;
use crate::run::output::write_run;

/// What an experiment gave: its summary, every trial, the kept traces and the learned state.
#[derive(Debug)]
pub struct Outcome {
    ex: Executed,
    le: LoadedExperiment,
    saved_to: Option<PathBuf>,
}

impl Outcome {
    pub(crate) fn new(ex: Executed, le: LoadedExperiment, saved_to: Option<PathBuf>) -> Self {
        Self { ex, le, saved_to }
    }

    /// The summary (the schema of `summary.json`).
    pub fn summary(&self) -> &crate::Summary {
        &self.ex.summary
    }

    /// Every trial's figures (`trials.csv`), including those run before a resume: from memory for a run in
    /// memory; read back from the folder's `trials.csv` for a saving run ([`crate::Experiment::run_saving`],
    /// [`crate::resume`]), which keeps no trial in memory.
    pub fn trials(&self) -> Result<Cow<'_, [TrialSummary]>> {
        match &self.ex.journal {
            Some(path) => Ok(Cow::Owned(read_trials(path)?)),
            None => Ok(Cow::Borrowed(&self.ex.log.trials)),
        }
    }

    /// The trials kept in memory (every trial of a run in memory).
    pub(crate) fn kept_trials(&self) -> &[TrialSummary] {
        &self.ex.log.trials
    }

    /// `max_abs_error` of every trial, rad ([`Outcome::trials`]).
    pub fn errors(&self) -> Result<Vec<f64>> {
        Ok(self.trials()?.iter().map(|t| t.max_abs_error).collect())
    }

    /// `max_abs_error` of the last trial that ran the whole trajectory, rad.
    pub fn final_error(&self) -> Option<f64> {
        self.ex.summary.final_max_abs_error
    }

    /// The first whole-trajectory trial whose error is below `threshold` rad ([`Outcome::trials`]).
    pub fn first_trial_below(&self, threshold: f64) -> Result<Option<usize>> {
        Ok(ilnn_core::trial::metrics::first_trial_below(&self.trials()?, self.ex.summary.run.samples, threshold))
    }

    /// Whether the experiment diverged (see [`Outcome::log`]'s `failure` for the trial and sample).
    pub fn diverged(&self) -> bool {
        self.ex.summary.diverged
    }

    /// Whether the stop flag ended the experiment early.
    pub fn interrupted(&self) -> bool {
        self.ex.log.interrupted
    }

    /// The trial log: the trials of a run in memory, the kept traces, the failure if any.
    pub fn log(&self) -> &ilnn_core::ExperimentLog {
        &self.ex.log
    }

    /// The learned state as saved in `state.json` (JSON); `None` if the controller learns nothing.
    pub fn state_json(&self) -> Option<&serde_json::Value> {
        self.ex.state.as_ref()
    }

    /// The learned state, typed: [`ilnn_core::IlnnState`] for the ILNN, [`ilnn_baselines::RbfState`],
    /// [`ilnn_baselines::PdIlcState`].
    pub fn learned_state<S: DeserializeOwned>(&self) -> Result<S> {
        let v = self.ex.state.clone().ok_or_else(|| input!("`{}` learns nothing", self.ex.summary.run.controller))?;
        serde_json::from_value(v).map_err(|e| input!("the learned state is not of that type: {e}"))
    }

    /// Wall-clock figures (machine-dependent; `timing.json`).
    pub fn timing(&self) -> &crate::Timing {
        &self.ex.timing
    }

    /// Controller compute time per sample, s.
    pub fn control_seconds_per_sample(&self) -> f64 {
        self.ex.timing.control_seconds_per_sample
    }

    /// Controller compute time per between-trial update (`end_trial`), s.
    pub fn between_trial_seconds(&self) -> f64 {
        self.ex.timing.between_trial_seconds
    }

    /// The experiment as it ran, with the derived gains written in (what `experiment.toml` saves).
    pub fn config(&self) -> &ExperimentConfig {
        &self.le.exp
    }

    /// The folder the outcome was saved to, if it was.
    pub fn saved_to(&self) -> Option<&Path> {
        self.saved_to.as_deref()
    }

    /// MuJoCo's messages during the run.
    pub fn mujoco_log(&self) -> &[String] {
        &self.ex.mujoco_log
    }

    /// Write every output of `ilnn run` (summary, trials, traces, state, plots, checkpoint, experiment) into
    /// `dir` (an existing non-empty folder needs `force`), atomically.
    pub fn write(&self, dir: &Path, force: bool) -> Result<PathBuf> {
        let out = OutDir::create(dir, force)?;
        // Only relative paths in a run folder: the experiment's folder as seen from it.
        let cp = Checkpoint { base_dir: relative_base(&self.le.base, dir), ..self.ex.checkpoint.clone() };
        write_run(&out, &self.le, &self.ex, &cp)?;
        out.commit()
    }

    pub(crate) fn executed(&self) -> &Executed {
        &self.ex
    }
}
