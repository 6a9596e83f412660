//! The execution of one controller's experiment: the trial loop with its observer, stop flag, checkpoints
//! and timing, and the summary of what ran.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use ilnn_core::{
    Controller, ExperimentLog, ExperimentOptions, GainChoice, Progress, Schedule, TraceSelect, TrialSummary,
    run_experiment,
};

use crate::checkpoint::{Checkpoint, CheckpointSink, write_checkpoint};
use crate::error::{Result, input};
use crate::loaded::LoadedExperiment;
use crate::output::trace_csv;
use crate::registry::ControllerKind;
use crate::runnable::{Runnable, Timed};
use crate::setup::Setup;
use crate::summary::{RunInfo, Summary, SummaryContext, Timing};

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

/// The result of one controller's experiment.
#[derive(Debug)]
pub struct Executed {
    /// The summary (schema of `summary.json`).
    pub summary: Summary,
    /// The log (every trial, including those before a resume).
    pub log: ExperimentLog,
    /// The learned state at the end.
    pub state: Option<serde_json::Value>,
    /// Wall-clock figures.
    pub timing: Timing,
    /// The final checkpoint.
    pub checkpoint: Checkpoint,
    /// MuJoCo's messages during the run (written as `mujoco.log` when there are any).
    pub mujoco_log: Vec<String>,
}

/// Run one controller through the experiment, telling `observer` of its start (with the set-up warnings)
/// and of every trial, from `resume` if given, saving checkpoints into `sink` if given. Setting `stop`
/// stops after the current trial (the outcome is then `interrupted`).
pub fn execute(
    le: &LoadedExperiment,
    setup: &mut Setup,
    ctrl: &mut dyn Runnable,
    observer: &mut dyn Observer,
    stop: Option<&AtomicBool>,
    resume: Option<(Checkpoint, f64)>,
    sink: Option<&CheckpointSink<'_>>,
) -> Result<Executed> {
    let opts = ExperimentOptions {
        trials: le.exp.trials,
        divergence_limit: le.exp.divergence_limit,
        traces: le.exp.output.traces,
        scenario: le.exp.scenario.clone(),
    };
    let reference = &setup.reference;
    let joints: Vec<String> = setup.plant.joints().iter().map(|j| j.name.clone()).collect();
    let name = ctrl.name().to_string();
    let (mut progress, mut earlier, mut first_trace, earlier_elapsed) = match resume {
        Some((cp, elapsed)) => {
            if let Some(state) = cp.state {
                ctrl.load_state(state).map_err(|e| input!("cannot restore the checkpoint: {e}"))?;
            }
            (cp.progress, cp.trials, cp.first_trace, elapsed)
        }
        None => (
            Progress { next_trial: 0, schedule: Schedule::new(le.exp.segmental.clone(), reference.intervals()) },
            vec![],
            None,
            0.0,
        ),
    };
    let mut warnings = scenario_warnings(le);
    warnings.extend(le.plant_warnings());
    warnings.extend(setup.margin.and_then(|m| m.verdict()));
    if let Some(g) = setup.gains.as_ref().filter(|g| !g.within_safety) {
        warnings.push(format!(
            "no gains of the automatic family keep the safety factor (contraction ≤ {}, gain margin {}) at every \
             posture checked; using the least bad: {}; give a closer nominal (`controller.nominal`) or a shorter \
             `plant.control_period`",
            g.safety.contraction,
            g.safety.gain_margin,
            g.describe()
        ));
    }
    let kind: ControllerKind = name.parse().map_err(|e: String| input!("{e}"))?;
    let baseline_gains = setup.baselines.as_ref().and_then(|b| b.section(kind));
    observer.started(&Started {
        experiment: &le.path,
        controller: &name,
        joints: &joints,
        tracked: le.tracked(),
        samples: reference.intervals(),
        period: reference.period,
        first_trial: progress.next_trial,
        trials: le.exp.trials,
        gains: setup.gains.as_ref().filter(|_| kind == ControllerKind::Ilnn),
        baseline_settings: baseline_gains.as_ref(),
        warnings: &warnings,
    });
    let mut timed = Timed::new(ctrl);
    let start = Instant::now();
    // Messages from the set-up belong to no run.
    ilnn_mujoco::take_mujoco_log();
    let mut so_far = earlier.clone();
    let mut sink_error = None;
    let base_dir = sink.map(|s| s.base_dir.clone()).unwrap_or_else(|| le.base.clone());
    let model_sha256 = sink.and_then(|s| s.model_sha256.clone());
    // Every checkpoint of this run: what changes from one to the next is the progress, the learned state, the
    // trials so far and the first trace.
    let checkpoint_of = |progress: &Progress,
                         state: Option<serde_json::Value>,
                         trials: &[TrialSummary],
                         first_trace: &Option<ilnn_core::Trace>| Checkpoint {
        controller: name.clone(),
        base_dir: base_dir.clone(),
        model_sha256: model_sha256.clone(),
        progress: progress.clone(),
        state,
        trials: trials.to_vec(),
        first_trace: first_trace.clone(),
        experiment: Some(le.path.display().to_string()),
        gains: setup.gains.clone(),
    };
    // The state after the last good trial (the starting state until one completes): what a divergence keeps.
    // Only its progress, state and number of trials are kept per trial; the checkpoint is made when needed.
    let mut last_good = (progress.clone(), timed.save_state(), so_far.len());
    // Resumable from the start: the checkpoint before the first trial, then the folder goes live.
    if let Some(sink) = sink {
        let cp = checkpoint_of(&last_good.0, last_good.1.clone(), &so_far, &first_trace);
        write_checkpoint(sink.out, &cp, &Timing::new(earlier_elapsed, &so_far, 0.0))?;
        sink.out.commit()?;
    }
    let tracked = le.tracked();
    let log = run_experiment(&mut setup.plant, &mut timed, reference, &setup.x0, &opts, &mut progress, |t, p, c| {
        observer.trial(&t.summary);
        if t.summary.trial == 0 {
            first_trace.clone_from(&t.trace);
        }
        so_far.push(t.summary.clone());
        last_good = (p.clone(), c.save_state(), so_far.len());
        // Every trace of `traces = "all"` goes to disk as its trial ends: a resumed run has them all.
        if let (Some(sink), Some(trace), TraceSelect::All) = (sink, &t.trace, le.exp.output.traces)
            && let Err(e) =
                trace_csv(trace, tracked).and_then(|b| sink.out.write(&format!("trace_{}.csv", t.summary.trial), &b))
        {
            sink_error = Some(e);
            return ControlFlow::Break(());
        }
        if let Some(sink) = sink
            && sink.every > 0
            && p.next_trial.is_multiple_of(sink.every)
            && let Err(e) = write_checkpoint(
                sink.out,
                &checkpoint_of(p, last_good.1.clone(), &so_far, &first_trace),
                &Timing::new(earlier_elapsed + start.elapsed().as_secs_f64(), &so_far, c.seconds_per_sample()),
            )
        {
            sink_error = Some(e);
            return ControlFlow::Break(());
        }
        if stop.is_some_and(|s| s.load(Ordering::SeqCst)) { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    });
    observer.finished();
    if let Some(e) = sink_error {
        return Err(e);
    }
    let elapsed = earlier_elapsed + start.elapsed().as_secs_f64();
    // Prepend the trials (and the first trace) from before a resume.
    let mut log = log;
    earlier.append(&mut log.trials);
    log.trials = earlier;
    if let Some(t) = &first_trace
        && !log.traces.iter().any(|(i, _)| *i == 0)
    {
        log.traces.insert(0, (0, t.clone()));
    }
    // After a divergence the learned state of the failed trial is not kept: the checkpoint is the last good one.
    let checkpoint = if log.failure.is_some() {
        let (p, state, n) = last_good;
        checkpoint_of(&p, state, &so_far[..n], &first_trace)
    } else {
        checkpoint_of(&progress, timed.save_state(), &log.trials, &first_trace)
    };
    let ctx = SummaryContext {
        run: RunInfo {
            controller: name.clone(),
            model: le.exp.plant.model.clone(),
            experiment: le.path.display().to_string(),
            joints,
            tracked: le.tracked(),
            unit: le.tracked().unit(),
            samples: reference.intervals(),
            sample_period: reference.period,
            parameter_count: timed.parameter_count(),
        },
        segmental: progress.schedule.segmental.as_ref(),
    };
    let mut summary = Summary::new(ctx, log.trials.clone(), log.failure.as_ref());
    summary.interrupted = log.interrupted;
    summary.warnings = warnings;
    summary.sample_rate_margin = setup.margin;
    summary.warnings.extend(summary.contraction_warning());
    if kind == ControllerKind::Ilnn {
        summary.gains.clone_from(&setup.gains);
    }
    summary.baseline_settings = baseline_gains;
    Ok(Executed {
        summary,
        state: checkpoint.state.clone(),
        timing: Timing::new(elapsed, &log.trials, timed.seconds_per_sample()),
        mujoco_log: ilnn_mujoco::take_mujoco_log(),
        log,
        checkpoint,
    })
}

/// Warnings about the scenario against the controller's deadzone (the theory needs every trial to start
/// inside the deadzone).
fn scenario_warnings(le: &LoadedExperiment) -> Vec<String> {
    let Some(sc) = &le.exp.scenario else { return vec![] };
    let c = &le.exp.controller;
    let eps = c.deadzone.iter().copied().fold(f64::INFINITY, f64::min);
    let bound = match &c.formulation {
        ilnn_core::Formulation::Composite { lambda, .. } => {
            sc.initial_error_qd + lambda.iter().copied().fold(0.0, f64::max) * sc.initial_error_q
        }
        ilnn_core::Formulation::Literal { .. } => sc.initial_error_q.max(sc.initial_error_qd),
    };
    if bound > eps {
        vec![format!(
            "initial-state errors up to {bound:.3e} (in the units of the learning error) exceed the deadzone ε = {eps:.3e}: \
             trials do not start inside the deadzone, so the error cannot settle at the deadzone floor"
        )]
    } else {
        vec![]
    }
}
