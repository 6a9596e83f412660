//! Several controllers' outcomes on one experiment, and the comparison files: `comparison.csv` (the error
//! per trial), `controllers.csv` (what each reached, the torque it took, its feedback), `comparison.svg`.

use std::path::{Path, PathBuf};

use crate::config::loaded::LoadedExperiment;
use crate::controllers::registry::Registry;
use crate::error::Result;
use crate::kind::ControllerKind;
use crate::record::curve::Curve;
use crate::record::out_dir::OutDir;
use crate::record::plot::learning_curves;
use crate::record::run_folder;
use crate::run::outcome::Outcome;
use crate::run::output::write_outputs;

/// The outcomes of [`crate::Experiment::compare`], in the order asked for.
#[derive(Debug)]
pub struct Comparison {
    outcomes: Vec<Outcome>,
    le: LoadedExperiment,
    registry: Registry,
}

impl Comparison {
    pub(crate) fn new(outcomes: Vec<Outcome>, le: LoadedExperiment, registry: Registry) -> Self {
        Self { outcomes, le, registry }
    }

    /// Every controller's outcome.
    pub fn outcomes(&self) -> &[Outcome] {
        &self.outcomes
    }

    /// The outcome of controller `kind`, if it ran.
    pub fn get(&self, kind: ControllerKind) -> Option<&Outcome> {
        self.outcomes.iter().find(|o| o.summary().run.controller == kind.name())
    }

    /// The controllers that diverged.
    pub fn diverged(&self) -> Vec<&str> {
        self.outcomes.iter().filter(|o| o.diverged()).map(|o| o.summary().run.controller.as_str()).collect()
    }

    /// `comparison.csv`: `trial` and each controller's `max_abs_error` per trial.
    pub fn comparison_csv(&self) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["trial".to_string()];
        header.extend(self.outcomes.iter().map(|o| o.summary().run.controller.clone()));
        w.write_record(&header)?;
        for t in 0..self.le.exp.trials {
            let mut row = vec![t.to_string()];
            row.extend(
                self.outcomes
                    .iter()
                    .map(|o| o.kept_trials().get(t).map_or(String::new(), |s| s.max_abs_error.to_string())),
            );
            w.write_record(&row)?;
        }
        Ok(w.into_inner()?)
    }

    /// `controllers.csv`: one row per controller with what it reached, the torque it took, and the
    /// feedback it ran with.
    pub fn controllers_csv(&self) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["controller", "final_max_abs_error", "peak_torque", "feedback"])?;
        for o in &self.outcomes {
            let s = o.summary();
            w.write_record([
                s.run.controller.clone(),
                s.final_max_abs_error.map_or(String::new(), |v| v.to_string()),
                s.peak_torque.to_string(),
                feedback(&self.registry, &self.le, &s.run.controller),
            ])?;
        }
        Ok(w.into_inner()?)
    }

    /// Write `<dir>/<controller>/...` for every controller, `comparison.csv`, `controllers.csv`,
    /// `comparison.svg` and `experiment.toml` (an existing non-empty `dir` needs `force`), atomically.
    pub fn write(&self, dir: &Path, force: bool) -> Result<PathBuf> {
        self.write_into(OutDir::create(dir, force)?)
    }

    /// [`Comparison::write`] into a folder already created (so that a bad `--out` fails before anything
    /// runs).
    pub fn write_into(&self, out: OutDir) -> Result<PathBuf> {
        for o in &self.outcomes {
            write_outputs(&out, &format!("{}/", o.summary().run.controller), &self.le, o.executed())?;
        }
        out.write(run_folder::COMPARISON_CSV, &self.comparison_csv()?)?;
        out.write(run_folder::CONTROLLERS_CSV, &self.controllers_csv()?)?;
        let curves: Vec<Curve> = self
            .outcomes
            .iter()
            .map(|o| Curve {
                label: o.summary().run.controller.clone(),
                error: o.kept_trials().iter().map(|t| (t.trial, t.max_abs_error)).collect(),
                horizon: o.kept_trials().iter().map(|t| (t.trial, t.horizon)).collect(),
                tracked: self.le.tracked(),
            })
            .collect();
        let title = format!("{}: max error per trial", self.le.path.display());
        let segmental = self.le.exp.segmental.as_ref().is_some_and(|s| s.enabled);
        learning_curves(&curves, segmental, &title, &out.file(run_folder::COMPARISON_SVG))?;
        out.write(run_folder::EXPERIMENT, toml::to_string(&self.le.exp)?.as_bytes())?;
        crate::record::report::write_report(&out.file(""))?;
        out.commit()
    }
}

/// The feedback gains controller `name` ran with, as `key=[values]` pairs (units in docs/config.md).
fn feedback(registry: &Registry, le: &LoadedExperiment, name: &str) -> String {
    let entry = registry.parse(name).ok().and_then(|k| registry.get(k));
    entry.map(|e| e.describe_feedback(le)).unwrap_or_default()
}
