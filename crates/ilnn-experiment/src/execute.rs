//! The execution of one controller's experiment: the trial loop with its observer, stop flag, checkpoints
//! and timing, and the summary of what ran.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use ilnn_core::metrics::{ContractionPairs, measured_contraction, measured_contraction_by};
use ilnn_core::{
    Controller, ExperimentLog, ExperimentOptions, GainChoice, Progress, Schedule, Trace, TraceSelect, TrialLog,
    TrialStats, TrialSummary, run_experiment,
};

use crate::checkpoint::{Checkpoint, CheckpointSink, write_checkpoint};
use crate::error::{Result, input};
use crate::journal::{JournalMark, TrialJournal, for_each_trial, trials_csv};
use crate::loaded::LoadedExperiment;
use crate::registry::ControllerKind;
use crate::runnable::{Runnable, Timed};
use crate::setup::Setup;
use crate::summary::{MeasuredContraction, RunInfo, Summary, SummaryContext, Timing};
use crate::trace_csv::trace_csv;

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
    /// The log: every trial of a run in memory; none of a saving run, whose trials are in [`Executed::journal`].
    pub log: ExperimentLog,
    /// A saving run's `trials.csv`, holding every trial (including those before a resume).
    pub journal: Option<PathBuf>,
    /// The learned state at the end.
    pub state: Option<serde_json::Value>,
    /// Wall-clock figures.
    pub timing: Timing,
    /// The final checkpoint.
    pub checkpoint: Checkpoint,
    /// MuJoCo's messages during the run (written as `mujoco.log` when there are any).
    pub mujoco_log: Vec<String>,
}

/// Where an experiment starts: the progress, the statistics of the trials before it, the first trace, the
/// wall-clock time so far and how much of `trials.csv` those trials fill.
struct StartPoint {
    progress: Progress,
    stats: TrialStats,
    first_trace: Option<Trace>,
    elapsed: f64,
    journal: Option<JournalMark>,
}

impl StartPoint {
    /// From the checkpoint of a resume (restoring the learned state into `ctrl`), or from the first trial.
    fn new(
        le: &LoadedExperiment,
        samples: usize,
        ctrl: &mut dyn Runnable,
        resume: Option<(Checkpoint, f64)>,
    ) -> Result<Self> {
        let Some((cp, elapsed)) = resume else {
            return Ok(Self {
                progress: Progress { next_trial: 0, schedule: Schedule::new(le.exp.segmental.clone(), samples) },
                stats: TrialStats::new(samples),
                first_trace: None,
                elapsed: 0.0,
                journal: None,
            });
        };
        if let Some(state) = cp.state {
            ctrl.load_state(state).map_err(|e| input!("cannot restore the checkpoint: {e}"))?;
        }
        Ok(Self {
            progress: cp.progress,
            stats: cp.stats,
            first_trace: cp.first_trace,
            elapsed,
            journal: Some(cp.journal),
        })
    }
}

/// What stays the same in every checkpoint of a run.
struct CheckpointFrame {
    controller: String,
    base_dir: PathBuf,
    model_sha256: Option<String>,
    experiment: String,
    gains: Option<GainChoice>,
}

impl CheckpointFrame {
    fn new(controller: &str, le: &LoadedExperiment, setup: &Setup, sink: Option<&CheckpointSink<'_>>) -> Self {
        Self {
            controller: controller.to_string(),
            base_dir: sink.map(|s| s.base_dir.clone()).unwrap_or_else(|| le.base.clone()),
            model_sha256: sink.and_then(|s| s.model_sha256.clone()),
            experiment: le.path.display().to_string(),
            gains: setup.gains.clone(),
        }
    }

    /// The checkpoint after `progress`, with the learned `state`, the trials' `stats` filling `journal` of
    /// `trials.csv`, and the first trace.
    fn at(
        &self,
        progress: &Progress,
        state: Option<serde_json::Value>,
        stats: &TrialStats,
        journal: JournalMark,
        first_trace: &Option<Trace>,
    ) -> Checkpoint {
        Checkpoint {
            controller: self.controller.clone(),
            base_dir: self.base_dir.clone(),
            model_sha256: self.model_sha256.clone(),
            progress: progress.clone(),
            state,
            stats: stats.clone(),
            journal,
            first_trace: first_trace.clone(),
            experiment: Some(self.experiment.clone()),
            gains: self.gains.clone(),
        }
    }
}

/// Where a run's trials ended up: a saving run's `trials.csv` (`None`: in memory), the mark of their
/// `trials.csv`, and the measured contraction with its number of pairs, of the worst coordinate and of each.
struct TrialsKept {
    journal: Option<PathBuf>,
    mark: JournalMark,
    measured: MeasuredContraction,
}

/// A saving run's files as trials end: every trial appended to `trials.csv`, every trace of
/// `traces = "all"` written, and a checkpoint every `sink.every` trials.
struct Saving<'a> {
    sink: &'a CheckpointSink<'a>,
    journal: TrialJournal,
    tracked: crate::Tracked,
    all_traces: bool,
}

impl Saving<'_> {
    fn trial(&mut self, t: &TrialLog) -> Result<()> {
        self.journal.append(&t.summary)?;
        if let (Some(trace), true) = (&t.trace, self.all_traces) {
            self.sink.out.write(&format!("trace_{}.csv", t.summary.trial), &trace_csv(trace, self.tracked)?)?;
        }
        Ok(())
    }

    /// After trial `t`: its row and trace, then the checkpoint when one is due before `next_trial`.
    fn after_trial(
        &mut self,
        t: &TrialLog,
        next_trial: usize,
        cp: impl FnOnce(JournalMark) -> Checkpoint,
        timing: impl FnOnce() -> Timing,
    ) -> Result<()> {
        self.trial(t)?;
        if self.sink.every > 0 && next_trial.is_multiple_of(self.sink.every) {
            self.checkpoint(cp, &timing())?;
        }
        Ok(())
    }

    /// Sync `trials.csv` for the last time: where the trials are, the mark of what it holds and the measured
    /// contraction read back from it.
    fn finish(mut self, stats: &TrialStats) -> Result<TrialsKept> {
        let mark = self.journal.sync()?;
        let measured = journal_contraction(self.journal.path(), stats)?;
        Ok(TrialsKept { journal: Some(self.journal.path().to_path_buf()), mark, measured })
    }

    /// Sync `trials.csv`, then write the checkpoint of what it holds.
    fn checkpoint(&mut self, cp: impl FnOnce(JournalMark) -> Checkpoint, timing: &Timing) -> Result<()> {
        let mark = self.journal.sync()?;
        write_checkpoint(self.sink.out, &cp(mark), timing)
    }
}

/// Run one controller through the experiment, telling `observer` of its start (with the set-up warnings)
/// and of every trial, from `resume` if given, saving checkpoints into `sink` if given. Setting `stop`
/// stops after the current trial (the outcome is then `interrupted`).
///
/// A run with a `sink` keeps no trial in memory: each is appended to the folder's `trials.csv` as it ends,
/// and only their running statistics ([`TrialStats`]) are held, so memory and checkpoints stay the same
/// size over any number of trials. A `resume` needs the `sink` of the folder it continues.
pub fn execute(
    le: &LoadedExperiment,
    setup: &mut Setup,
    ctrl: &mut dyn Runnable,
    observer: &mut dyn Observer,
    stop: Option<&AtomicBool>,
    resume: Option<(Checkpoint, f64)>,
    sink: Option<&CheckpointSink<'_>>,
) -> Result<Executed> {
    if resume.is_some() && sink.is_none() {
        return Err(input!("a resumed experiment continues its run folder: give the folder's checkpoint sink"));
    }
    let samples = setup.reference.intervals();
    let opts = ExperimentOptions {
        trials: le.exp.trials,
        divergence_limit: le.exp.divergence_limit,
        traces: le.exp.output.traces,
        scenario: le.exp.scenario.clone(),
        keep_trials: sink.is_none(),
    };
    let name = ctrl.name().to_string();
    let mut run = run_info(le, setup, &name);
    let StartPoint { mut progress, mut stats, mut first_trace, elapsed: earlier_elapsed, journal: mark } =
        StartPoint::new(le, samples, ctrl, resume)?;
    let warnings = setup_warnings(le, setup);
    let kind = le.registry.parse(&name).map_err(|e: String| input!("{e}"))?;
    let entry = le.registry.get(kind).ok_or_else(|| input!("controller `{kind}` is not registered"))?;
    let baseline_gains = setup.baselines.as_ref().and_then(|b| b.section(entry));
    observer.started(&Started {
        experiment: &le.path,
        controller: &name,
        joints: &run.joints,
        tracked: run.tracked,
        samples,
        period: run.sample_period,
        first_trial: progress.next_trial,
        trials: le.exp.trials,
        gains: setup.gains.as_ref().filter(|_| kind == ControllerKind::ILNN),
        baseline_settings: baseline_gains.as_ref(),
        warnings: &warnings,
    });
    let mut timed = Timed::new(ctrl);
    let start = Instant::now();
    // Messages from the set-up belong to no run.
    ilnn_mujoco::take_mujoco_log();
    let frame = CheckpointFrame::new(&name, le, setup, sink);
    // The state after the last good trial (the starting state until one completes): what a divergence keeps.
    let mut last_good = (progress.clone(), timed.save_state());
    let mut saving = match sink {
        Some(sink) => Some(start_saving(
            sink,
            mark.as_ref(),
            &stats,
            le,
            |mark| frame.at(&last_good.0, last_good.1.clone(), &stats, mark, &first_trace),
            &Timing::new(earlier_elapsed, stats.simulated_samples, 0.0),
        )?),
        None => None,
    };
    let mut sink_error = None;
    let reference = &setup.reference;
    let log = run_experiment(&mut setup.plant, &mut timed, reference, &setup.x0, &opts, &mut progress, |t, p, c| {
        observer.trial(&t.summary);
        if t.summary.trial == 0 {
            first_trace.clone_from(&t.trace);
        }
        stats.push(&t.summary);
        last_good = (p.clone(), c.save_state());
        if let Some(s) = saving.as_mut() {
            let timing = || {
                let elapsed = earlier_elapsed + start.elapsed().as_secs_f64();
                Timing::new(elapsed, stats.simulated_samples, c.seconds_per_sample())
            };
            let cp = |mark| frame.at(p, last_good.1.clone(), &stats, mark, &first_trace);
            if let Err(e) = s.after_trial(t, p.next_trial, cp, timing) {
                sink_error = Some(e);
                return ControlFlow::Break(());
            }
        }
        if stop.is_some_and(|s| s.load(Ordering::SeqCst)) { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    });
    observer.finished();
    if let Some(e) = sink_error {
        return Err(e);
    }
    let elapsed = earlier_elapsed + start.elapsed().as_secs_f64();
    let mut log = log;
    // A resumed run's first trace is the checkpoint's.
    if let Some(t) = &first_trace
        && !log.traces.iter().any(|(i, _)| *i == 0)
    {
        log.traces.insert(0, (0, t.clone()));
    }
    // After a divergence the learned state of the failed trial is not kept: the checkpoint is the last good
    // one (the failed trial is in no statistics and no file).
    let (end_progress, end_state) = if log.failure.is_some() { last_good } else { (progress, timed.save_state()) };
    let TrialsKept { journal, mark, measured } = match saving {
        Some(s) => s.finish(&stats)?,
        None => TrialsKept {
            journal: None,
            mark: JournalMark::of(&trials_csv(&log.trials)?),
            measured: MeasuredContraction {
                all: measured_contraction(&log.trials, samples),
                by: measured_contraction_by(&log.trials, samples),
            },
        },
    };
    let checkpoint = frame.at(&end_progress, end_state, &stats, mark, &first_trace);
    run.parameter_count = timed.parameter_count();
    let ctx = SummaryContext {
        run,
        segmental: checkpoint.progress.schedule.segmental.as_ref(),
        warnings,
        sample_rate_margin: setup.margin,
        predicted_contraction: setup.predicted_contraction,
        modelled_contraction: modelled_contraction(setup, &log, samples, stats.trials),
        gains: setup.gains.clone().filter(|_| kind == ControllerKind::ILNN),
        baseline_settings: baseline_gains,
        interrupted: log.interrupted,
    };
    let summary = Summary::new(ctx, &stats, &measured, log.failure.as_ref());
    Ok(Executed {
        summary,
        state: checkpoint.state.clone(),
        timing: Timing::new(elapsed, stats.simulated_samples, timed.seconds_per_sample()),
        mujoco_log: ilnn_mujoco::take_mujoco_log(),
        log,
        journal,
        checkpoint,
    })
}

/// The loop model's contraction over `trials` trials from the run's whole trial 0 (its first trace), when
/// the set-up kept a loop model.
fn modelled_contraction(setup: &Setup, log: &ExperimentLog, samples: usize, trials: usize) -> Option<(f64, usize)> {
    let model = setup.loop_model.as_ref()?;
    let (_, first) = log.traces.iter().find(|(i, _)| *i == 0)?;
    (first.q.len() == (samples + 1) * first.dof && first.dof == model.deadzone.len())
        .then(|| model.modelled_contraction(first, trials))?
}

/// What was run, as the summary names it (its parameter count is set once the run has ended).
fn run_info(le: &LoadedExperiment, setup: &Setup, name: &str) -> RunInfo {
    RunInfo {
        controller: name.to_string(),
        model: le.exp.plant.model.clone(),
        experiment: le.path.display().to_string(),
        joints: setup.plant.joints().iter().map(|j| j.name.clone()).collect(),
        coordinates: match &le.exp.task {
            Some(task) => task.axes.clone(),
            None => setup.plant.joints().iter().map(|j| j.name.clone()).collect(),
        },
        tracked: le.tracked(),
        unit: le.tracked().unit(),
        samples: setup.reference.intervals(),
        sample_period: setup.reference.period,
        parameter_count: 0,
    }
}

/// Open a saving run's `trials.csv` (new, or as the resumed checkpoint left it) and make the folder
/// resumable from the start: the checkpoint before the first trial (`checkpoint`, given the journal's
/// length), then the folder goes live.
fn start_saving<'a>(
    sink: &'a CheckpointSink<'a>,
    journal: Option<&JournalMark>,
    stats: &TrialStats,
    le: &LoadedExperiment,
    checkpoint: impl FnOnce(JournalMark) -> Checkpoint,
    timing: &Timing,
) -> Result<Saving<'a>> {
    let path = sink.out.file("trials.csv");
    let journal = match journal {
        Some(mark) => TrialJournal::resume(&path, mark, stats)?,
        None => TrialJournal::create(&path)?,
    };
    let mut saving =
        Saving { sink, journal, tracked: le.tracked(), all_traces: le.exp.output.traces == TraceSelect::All };
    saving.checkpoint(checkpoint, timing)?;
    sink.out.commit()?;
    // The open file moved with its folder.
    saving.journal.moved_to(sink.out.file("trials.csv"));
    Ok(saving)
}

/// The measured contraction of a saving run, of the worst coordinate and of each, reading its whole-trajectory
/// trials back from `trials.csv` (only the pairs above the settled levels are held).
fn journal_contraction(path: &Path, stats: &TrialStats) -> Result<MeasuredContraction> {
    let Some(settled) = stats.lowest_error else { return Ok(MeasuredContraction::default()) };
    let mut pairs = ContractionPairs::new(settled);
    let mut by: Vec<ContractionPairs> = stats.lowest_error_by.iter().map(|s| ContractionPairs::new(*s)).collect();
    for_each_trial(path, |t| {
        if stats.is_whole(&t) {
            pairs.push(t.trial, t.max_abs_error);
            for (p, e) in by.iter_mut().zip(&t.max_abs_error_by) {
                p.push(t.trial, *e);
            }
        }
    })?;
    Ok(MeasuredContraction { all: pairs.median(), by: by.into_iter().map(ContractionPairs::median).collect() })
}

/// Every warning about the set-up: the scenario against the deadzone, the plant's, the margin's verdict,
/// and gains that miss the safety factor.
fn setup_warnings(le: &LoadedExperiment, setup: &Setup) -> Vec<String> {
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
    warnings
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
