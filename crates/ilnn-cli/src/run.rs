//! `ilnn run <experiment.toml> --out <dir>`: a MuJoCo arm learning to track; and the execution of one
//! controller's experiment that `run` and `compare` share.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::anyhow;
use ilnn_core::{
    Controller, CoreError, ExperimentLog, ExperimentOptions, Plant, Progress, Reference, Schedule, TraceSelect,
    TrialNotes, TrialSummary, run_experiment,
};
use ilnn_mujoco::MujocoPlant;

use crate::Failure;
use crate::config::LoadedExperiment;
use crate::controllers;
use crate::output::{OutDir, trace_csv, trials_csv};
use crate::summary::{Summary, SummaryContext};

/// Arguments of `ilnn run`.
pub struct RunArgs {
    /// Experiment file.
    pub experiment: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// Replace an existing folder.
    pub force: bool,
    /// Override `trials`.
    pub trials: Option<usize>,
    /// No table.
    pub quiet: bool,
    /// `key=value` overrides.
    pub set: Vec<String>,
}

/// Print the header of the per-trial table.
pub fn print_header() {
    println!(
        "{:>5} {:>7} {:>12} {:>12} {:>12} {:>8}",
        "trial", "horizon", "max|e| rad", "rms rad", "peak τ N·m", "sat %"
    );
}

/// Print one row of the per-trial table.
pub fn print_row(t: &TrialSummary) {
    let stop = t.stopped_at.map(|k| format!("  stopped at {k}")).unwrap_or_default();
    println!(
        "{:>5} {:>7} {:>12.4e} {:>12.4e} {:>12.3} {:>8.2}{stop}",
        t.trial,
        t.horizon,
        t.max_abs_error,
        t.rms_error,
        t.max_abs_torque,
        100.0 * t.saturated_fraction
    );
}

/// A controller wrapper that measures the time spent computing controls.
pub struct Timed<'a> {
    inner: &'a mut dyn Controller,
    spent: Duration,
    calls: u64,
}

impl<'a> Timed<'a> {
    /// Wrap a controller.
    pub fn new(inner: &'a mut dyn Controller) -> Self {
        Self { inner, spent: Duration::ZERO, calls: 0 }
    }
    /// Mean seconds per `control` call.
    pub fn seconds_per_sample(&self) -> f64 {
        if self.calls == 0 { 0.0 } else { self.spent.as_secs_f64() / self.calls as f64 }
    }
}

impl Controller for Timed<'_> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn begin_trial(&mut self, trial: usize) -> Result<(), CoreError> {
        self.inner.begin_trial(trial)
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let t = Instant::now();
        let r = self.inner.control(k, x, u);
        self.spent += t.elapsed();
        self.calls += 1;
        r
    }
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        let t = Instant::now();
        let r = self.inner.end_trial(k_end, x_end);
        self.spent += t.elapsed();
        r
    }
    fn parameter_count(&self) -> usize {
        self.inner.parameter_count()
    }
    fn horizon_extended(&mut self, ext: ilnn_core::Extension, init_from_last: bool) {
        self.inner.horizon_extended(ext, init_from_last)
    }
    fn learned_state(&self) -> Option<serde_json::Value> {
        self.inner.learned_state()
    }
}

/// The result of one controller's experiment.
pub struct Executed {
    /// The summary (schema of `summary.json`).
    pub summary: Summary,
    /// The log.
    pub log: ExperimentLog,
    /// The learned state at the end.
    pub state: Option<serde_json::Value>,
    /// Controller compute time per sample, s.
    pub control_seconds_per_sample: f64,
}

/// Everything one controller's experiment needs.
pub struct Setup {
    /// The plant.
    pub plant: MujocoPlant,
    /// The reference.
    pub reference: Reference,
    /// The initial state.
    pub x0: Vec<f64>,
}

/// Load the plant, reference and initial state of an experiment (validating all of it).
pub fn setup(le: &LoadedExperiment) -> anyhow::Result<Setup> {
    le.validate_top()?;
    let plant = le.plant()?;
    let reference = le.reference(plant.sample_period(), plant.input_dim())?;
    let x0 = le.initial_state(&reference)?;
    Ok(Setup { plant, reference, x0 })
}

/// Run one controller through the experiment, printing the table unless `quiet`.
pub fn execute(le: &LoadedExperiment, setup: &mut Setup, ctrl: &mut dyn Controller, quiet: bool) -> Executed {
    let opts = ExperimentOptions {
        trials: le.exp.trials,
        divergence_limit: le.exp.divergence_limit,
        traces: le.exp.output.traces,
    };
    let reference = &setup.reference;
    let mut progress =
        Progress { next_trial: 0, schedule: Schedule::new(le.exp.segmental.clone(), reference.intervals()) };
    let joints: Vec<String> = setup.plant.joints().iter().map(|j| j.name.clone()).collect();
    let name = ctrl.name().to_string();
    if !quiet {
        println!(
            "{} [{}]: {} joints ({}), {} samples of {} s, {} trials",
            le.path.display(),
            name,
            joints.len(),
            joints.join(", "),
            reference.intervals(),
            reference.period,
            le.exp.trials
        );
        print_header();
    }
    let mut timed = Timed::new(ctrl);
    let start = Instant::now();
    let log = run_experiment(&mut setup.plant, &mut timed, reference, &setup.x0, &opts, &mut progress, |t, _, _| {
        if !quiet {
            print_row(&t.summary);
        }
        ControlFlow::Continue(())
    });
    let elapsed = start.elapsed().as_secs_f64();
    let ctx = SummaryContext {
        controller: &name,
        model: le.exp.plant.model.clone(),
        experiment: le.path.display().to_string(),
        joints,
        samples: reference.intervals(),
        sample_period: reference.period,
        parameter_count: timed.parameter_count(),
        segmental: progress.schedule.segmental.as_ref(),
        elapsed_seconds: elapsed,
    };
    let summary = Summary::new(ctx, log.trials.clone(), log.failure.as_ref());
    Executed { summary, state: timed.learned_state(), control_seconds_per_sample: timed.seconds_per_sample(), log }
}

/// Write one controller's files under `prefix` (`""` or `"<controller>/"`) of `out`.
pub fn write_outputs(out: &OutDir, prefix: &str, le: &LoadedExperiment, ex: &Executed) -> anyhow::Result<()> {
    let log = &ex.log;
    out.write_json(&format!("{prefix}summary.json"), &ex.summary)?;
    out.write(&format!("{prefix}trials.csv"), &trials_csv(&log.trials)?)?;
    let n = log.traces.len();
    for (i, (trial, trace)) in log.traces.iter().enumerate() {
        let name = match le.exp.output.traces {
            TraceSelect::FirstLast if i == 0 && *trial == 0 => "trace_first.csv".to_string(),
            TraceSelect::FirstLast if i + 1 == n => "trace_last.csv".to_string(),
            _ => format!("trace_{trial}.csv"),
        };
        out.write(&format!("{prefix}{name}"), &trace_csv(trace)?)?;
    }
    if le.exp.output.save_state
        && let Some(state) = &ex.state
    {
        out.write_json(&format!("{prefix}state.json"), state)?;
    }
    let curve = crate::plot::Curve {
        label: ex.summary.controller.clone(),
        error: log.trials.iter().map(|t| (t.trial, t.max_abs_error)).collect(),
        horizon: log.trials.iter().map(|t| (t.trial, t.horizon)).collect(),
    };
    let title = format!("{} [{}]: max error per trial", le.path.display(), ex.summary.controller);
    crate::plot::learning_curves(
        &[curve],
        ex.summary.segmental.is_some(),
        &title,
        &out.file(&format!("{prefix}learning_curve.svg")),
    )?;
    Ok(())
}

/// Run the ILNN experiment and write its outputs.
pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let mut le = LoadedExperiment::read_with(&args.experiment, &args.set)?;
    if let Some(n) = args.trials {
        le.exp.trials = n;
    }
    let mut setup = setup(&le)?;
    let mut ctrl = controllers::build("ilnn", &le, &setup)?;
    let out = OutDir::create(&args.out, args.force)?;
    let ex = execute(&le, &mut setup, ctrl.as_mut(), args.quiet);
    let write = || -> anyhow::Result<()> {
        write_outputs(&out, "", &le, &ex)?;
        out.write("experiment.toml", toml::to_string(&le.exp)?.as_bytes())?;
        Ok(())
    };
    write().map_err(Failure::Other)?;
    let dir = out.commit().map_err(Failure::Other)?;
    let s = &ex.summary;
    let fmt = |v: Option<usize>| v.map_or("never".to_string(), |i| i.to_string());
    println!(
        "final max error {} rad, peak {:.4e} rad, below 1e-4 from trial {}; {:.2} s ({:.0} ns/sample) -> {}",
        s.final_max_abs_error.map_or("n/a".into(), |v| format!("{v:.4e}")),
        s.peak_error,
        fmt(s.first_trial_below["1e-4"]),
        s.elapsed_seconds,
        s.seconds_per_sample * 1e9,
        dir.display()
    );
    if let Some(f) = &ex.log.failure {
        return Err(Failure::Diverged(format!(
            "{}: {f}; outputs written to {}",
            args.experiment.display(),
            dir.display()
        )));
    }
    Ok(())
}

/// Prefix an error with the experiment file.
pub fn in_file(le: &LoadedExperiment, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("{}: {e}", le.path.display())
}
