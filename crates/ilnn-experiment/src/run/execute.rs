//! The execution of one controller's experiment: the trial loop with its observer, stop flag, checkpoints
//! and timing, and the summary of what ran.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use ilnn_core::trial::metrics::{measured_contraction_by, measured_pairs};
use ilnn_core::{
    Controller, ExperimentLog, ExperimentOptions, GainChoice, Progress, Schedule, StopFlag, Trace, TrialLog,
    TrialStats, run_experiment,
};

use crate::config::loaded::LoadedExperiment;
use crate::controllers::built::Built;
use crate::controllers::runnable::{Runnable, Timed};
use crate::error::{Result, input};
use crate::kind::ControllerKind;
use crate::record::checkpoint::{Checkpoint, CheckpointSink};
use crate::record::journal::{JournalMark, trials_csv};
use crate::record::safeguard_record::GuardCheckpoint;
use crate::record::saving::{Saving, TrialsKept, start_saving};
use crate::record::summary::{MeasuredContraction, RunInfo, Summary, SummaryContext, Timing};
use crate::run::guard::Guard;
use crate::run::observer::{Observer, Started};
use crate::setup::experiment_setup::Setup;
use crate::setup::report::SetupReport;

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
    guard: Option<GuardCheckpoint>,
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
                guard: None,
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
            guard: cp.guard,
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
    baseline_settings: Option<serde_json::Value>,
}

impl CheckpointFrame {
    fn new(controller: &str, le: &LoadedExperiment, report: &SetupReport, sink: Option<&CheckpointSink<'_>>) -> Self {
        Self {
            controller: controller.to_string(),
            base_dir: sink.map(|s| s.base_dir.clone()).unwrap_or_else(|| le.base.clone()),
            model_sha256: sink.and_then(|s| s.model_sha256.clone()),
            experiment: le.path.display().to_string(),
            gains: report.gains.clone(),
            baseline_settings: report.baseline_settings().cloned(),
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
        guard: Option<GuardCheckpoint>,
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
            baseline_settings: self.baseline_settings.clone(),
            guard,
        }
    }
}

/// One controller's experiment, ready to execute: the experiment, its set-up, the controller built for it
/// (with what its build derived), a stop flag, the checkpoint to resume from and where to save checkpoints.
pub struct Execution<'a> {
    /// The experiment.
    pub le: &'a LoadedExperiment,
    /// Its plant, reference and initial state.
    pub setup: &'a mut Setup,
    /// The controller, its kind and its set-up report.
    pub built: &'a mut Built,
    /// Setting it stops the run within one sample (the outcome is then `interrupted`): the trial under way
    /// is discarded, its learning with it, and the run ends as after the last trial that completed.
    pub stop: Option<&'static AtomicBool>,
    /// The checkpoint a resume continues from, with the wall-clock seconds spent before it.
    pub resume: Option<(Checkpoint, f64)>,
    /// Where to save checkpoints (a saving run); `None`: in memory.
    pub sink: Option<&'a CheckpointSink<'a>>,
}

/// Run one controller through the experiment, telling `observer` of its start (with the set-up warnings)
/// and of every trial, from `run.resume` if given, saving checkpoints into `run.sink` if given.
///
/// A run with a `sink` keeps no trial in memory: each is appended to the folder's `trials.csv` as it ends,
/// and only their running statistics ([`TrialStats`]) are held, so memory and checkpoints stay the same
/// size over any number of trials. A `resume` needs the `sink` of the folder it continues.
pub fn execute(run: Execution<'_>, observer: &mut dyn Observer) -> Result<Executed> {
    let Execution { le, setup, built, stop, resume, sink } = run;
    if resume.is_some() && sink.is_none() {
        return Err(input!("a resumed experiment continues its run folder: give the folder's checkpoint sink"));
    }
    let Built { kind, controller, report } = built;
    let start = StartPoint::new(le, setup.reference.intervals(), controller.as_mut(), resume)?;
    let begun = Begun::new(le, setup, *kind, &start, report, sink);
    observer.started(&begun.started(le, report));
    let mut timed = Timed::new(controller.as_mut());
    // Messages from the set-up belong to no run.
    setup.plant.take_log();
    let opts = begun.options(le, sink.is_none(), stop);
    let mut progress = start.progress.clone();
    let guard = guard_for(le, setup, *kind, report, start.guard.clone());
    let mut trials = TrialSink::new(&begun, start, &mut timed, sink, le, observer, stop, guard)?;
    let log = run_experiment(
        setup.plant.as_mut(),
        &mut timed,
        &setup.reference,
        &setup.x0,
        &opts,
        &mut progress,
        |t, p, c| trials.after(t, p, c),
    );
    trials.observer.finished();
    let TrialSink { saving, sink_error, last_good, stats, first_trace, guard, .. } = trials;
    if let Some(e) = sink_error {
        return Err(e);
    }
    let ended = Ended { log, progress, last_good, stats, first_trace, saving, guard };
    summarise(&begun, ended, &timed, report, setup.plant.take_log())
}

/// What stays the same through an experiment's trials: what ran, where it started, the checkpoints' frame
/// and the clock.
struct Begun {
    kind: ControllerKind,
    samples: usize,
    run: RunInfo,
    /// The first trial run here (after a resume, the next one).
    first_trial: usize,
    /// Wall-clock seconds before a resume.
    earlier_elapsed: f64,
    frame: CheckpointFrame,
    started_at: Instant,
}

impl Begun {
    fn new(
        le: &LoadedExperiment,
        setup: &Setup,
        kind: ControllerKind,
        start: &StartPoint,
        report: &SetupReport,
        sink: Option<&CheckpointSink<'_>>,
    ) -> Self {
        Self {
            kind,
            samples: setup.reference.intervals(),
            run: run_info(le, setup, kind.name()),
            first_trial: start.progress.next_trial,
            earlier_elapsed: start.elapsed,
            frame: CheckpointFrame::new(kind.name(), le, report, sink),
            started_at: Instant::now(),
        }
    }

    /// The ILNN's gain choice, which only the ILNN's outputs report.
    fn own_gains<'r>(&self, report: &'r SetupReport) -> Option<&'r GainChoice> {
        report.gains.as_ref().filter(|_| self.kind == ControllerKind::ILNN)
    }

    fn started<'a>(&'a self, le: &'a LoadedExperiment, report: &'a SetupReport) -> Started<'a> {
        Started {
            experiment: &le.path,
            controller: self.kind.name(),
            joints: &self.run.joints,
            tracked: self.run.tracked,
            samples: self.samples,
            period: self.run.sample_period,
            first_trial: self.first_trial,
            trials: le.exp.trials,
            gains: self.own_gains(report),
            baseline_settings: report.baseline_settings(),
            warnings: &report.warnings,
        }
    }

    fn options(
        &self,
        le: &LoadedExperiment,
        keep_trials: bool,
        stop: Option<&'static AtomicBool>,
    ) -> ExperimentOptions {
        ExperimentOptions {
            trials: le.exp.trials,
            divergence_limit: le.exp.divergence_limit,
            traces: le.exp.output.traces,
            scenario: le.exp.scenario.clone(),
            keep_trials,
            stop: stop.map(StopFlag::new),
        }
    }

    /// Wall-clock seconds so far, the time before a resume included.
    fn elapsed(&self) -> f64 {
        self.earlier_elapsed + self.started_at.elapsed().as_secs_f64()
    }
}

/// What hears every trial as it ends: the observer, the statistics, the first trace, the last good state,
/// a saving run's files and checkpoints, and the stop flag.
struct TrialSink<'a> {
    observer: &'a mut dyn Observer,
    begun: &'a Begun,
    stop: Option<&'static AtomicBool>,
    stats: TrialStats,
    first_trace: Option<Trace>,
    /// The state after the last good trial (the starting state until one completes): what a divergence keeps.
    last_good: (Progress, Option<serde_json::Value>),
    saving: Option<Saving<'a>>,
    sink_error: Option<crate::error::ExperimentError>,
    /// The safeguard of a learning run (`None`: off, or a controller it does not watch).
    guard: Option<Guard>,
}

impl<'a> TrialSink<'a> {
    /// From where the experiment starts (`start`, taken over: its statistics and first trace), with a saving
    /// run's folder made resumable from its first checkpoint.
    #[allow(clippy::too_many_arguments)]
    fn new(
        begun: &'a Begun,
        start: StartPoint,
        ctrl: &mut Timed<'_>,
        sink: Option<&'a CheckpointSink<'a>>,
        le: &LoadedExperiment,
        observer: &'a mut dyn Observer,
        stop: Option<&'static AtomicBool>,
        guard: Option<Guard>,
    ) -> Result<Self> {
        let last_good = (start.progress, ctrl.save_state());
        let saving = match sink {
            Some(sink) => {
                let g = guard.as_ref().map(Guard::checkpoint);
                let cp = |mark| {
                    begun.frame.at(&last_good.0, last_good.1.clone(), &start.stats, mark, &start.first_trace, g.clone())
                };
                let timing = Timing::new(start.elapsed, start.stats.simulated_samples, 0.0, 0.0);
                Some(start_saving(sink, start.journal.as_ref(), &start.stats, le, cp, &timing)?)
            }
            None => None,
        };
        Ok(Self {
            observer,
            begun,
            stop,
            stats: start.stats,
            first_trace: start.first_trace,
            last_good,
            saving,
            sink_error: None,
            guard,
        })
    }

    /// After trial `t`, which left `p` and the controller `c`: tell, keep, save; break on a stop or a failed
    /// write.
    fn after(&mut self, t: &TrialLog, p: &Progress, c: &mut Timed<'_>) -> ControlFlow<()> {
        self.observer.trial(&t.summary);
        if t.summary.trial == 0 {
            self.first_trace.clone_from(&t.trace);
        }
        self.stats.push(&t.summary);
        if let Some(g) = self.guard.as_mut()
            && let Err(e) = g.after(&t.summary, &self.last_good.1, c)
        {
            self.sink_error = Some(input!("the safeguard could not restore the best trial's learned state: {e}"));
            return ControlFlow::Break(());
        }
        self.last_good = (p.clone(), c.save_state());
        if let Some(s) = self.saving.as_mut() {
            let (begun, stats, first_trace, state) = (self.begun, &self.stats, &self.first_trace, &self.last_good.1);
            let guard = self.guard.as_ref().map(Guard::checkpoint);
            let timing = || {
                Timing::new(
                    begun.elapsed(),
                    stats.simulated_samples,
                    c.seconds_per_sample(),
                    c.seconds_between_trials(),
                )
            };
            let cp = |mark| begun.frame.at(p, state.clone(), stats, mark, first_trace, guard.clone());
            if let Err(e) = s.after_trial(t, p.next_trial, cp, timing) {
                self.sink_error = Some(e);
                return ControlFlow::Break(());
            }
        }
        if self.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Where the trial loop left things.
struct Ended<'a> {
    log: ExperimentLog,
    progress: Progress,
    last_good: (Progress, Option<serde_json::Value>),
    stats: TrialStats,
    first_trace: Option<Trace>,
    saving: Option<Saving<'a>>,
    guard: Option<Guard>,
}

/// The summary, the final checkpoint and the timing of an experiment that ended, with the simulator's
/// messages during its trials.
fn summarise(
    begun: &Begun,
    ended: Ended<'_>,
    timed: &Timed<'_>,
    report: &SetupReport,
    mujoco_log: Vec<String>,
) -> Result<Executed> {
    let Ended { mut log, progress, last_good, stats, first_trace, saving, guard } = ended;
    let elapsed = begun.elapsed();
    let samples = begun.samples;
    // A resumed run's first trace is the checkpoint's.
    if let Some(t) = &first_trace
        && !log.traces.iter().any(|(i, _)| *i == 0)
    {
        log.traces.insert(0, (0, t.clone()));
    }
    // After a divergence, or a stop within a trial, the learned state of that trial is not kept: the
    // checkpoint is the last good one (the trial is in no statistics and no file).
    let rolled_back = log.failure.is_some() || log.stopped_in.is_some();
    let (end_progress, end_state) = if rolled_back { last_good } else { (progress, timed.save_state()) };
    let TrialsKept { journal, mark, measured } = match saving {
        Some(s) => s.finish(&stats)?,
        None => TrialsKept {
            journal: None,
            mark: JournalMark::of(&trials_csv(&log.trials)?),
            measured: MeasuredContraction::new(
                measured_pairs(&log.trials, samples),
                measured_contraction_by(&log.trials, samples),
            ),
        },
    };
    let checkpoint =
        begun.frame.at(&end_progress, end_state, &stats, mark, &first_trace, guard.as_ref().map(Guard::checkpoint));
    let mut run = begun.run.clone();
    run.parameter_count = timed.parameter_count();
    let ctx = SummaryContext {
        run,
        segmental: checkpoint.progress.schedule.segmental.as_ref(),
        warnings: report.warnings.clone(),
        sample_rate_margin: report.ilnn_figure(|i| i.margin),
        error_floor: report.ilnn_figure(|i| i.error_floor),
        margin_along_path: report.ilnn_figure(|i| i.margin_along_path),
        predicted_contraction: report.ilnn_figure(|i| i.predicted_contraction),
        modelled_contraction: modelled_contraction(report, &log, samples, stats.trials, &measured.pairs),
        gains: begun.own_gains(report).cloned(),
        baseline_settings: report.baseline_settings().cloned(),
        interrupted: log.interrupted,
        stopped_in: log.stopped_in,
        safeguard: guard.as_ref().map_or((Vec::new(), 0), |g| (g.events().0.to_vec(), g.events().1)),
    };
    let summary = Summary::new(ctx, &stats, &measured, log.failure.as_ref());
    Ok(Executed {
        summary,
        state: checkpoint.state.clone(),
        timing: Timing::new(
            elapsed,
            stats.simulated_samples,
            timed.seconds_per_sample(),
            timed.seconds_between_trials(),
        ),
        mujoco_log,
        log,
        journal,
        checkpoint,
    })
}

/// The loop model's contraction over `trials` trials from the run's whole trial 0 (its first trace), over the
/// measured figure's pairs of trials `over`, when the set-up kept a loop model.
fn modelled_contraction(
    report: &SetupReport,
    log: &ExperimentLog,
    samples: usize,
    trials: usize,
    over: &[usize],
) -> Option<(f64, usize)> {
    let model = report.ilnn.as_ref()?.loop_model.as_ref()?;
    let (_, first) = log.traces.iter().find(|(i, _)| *i == 0)?;
    (first.q.len() == (samples + 1) * first.tracked && first.tracked == model.deadzone.len())
        .then(|| model.modelled_contraction(first, trials, over))?
}

/// The safeguard of the ILNN's run when `[safeguard]` is on (the baselines are run as they are), over its
/// tracked coordinates with the deadzone's floor, continuing `resumed` when given.
fn guard_for(
    le: &LoadedExperiment,
    setup: &Setup,
    kind: ControllerKind,
    report: &SetupReport,
    resumed: Option<GuardCheckpoint>,
) -> Option<Guard> {
    if kind != ControllerKind::ILNN {
        return None;
    }
    let floor = report.ilnn_figure(|i| i.error_floor).unwrap_or(0.0);
    Guard::new(le.exp.safeguard, floor, setup.reference.tracked, setup.reference.intervals(), resumed)
}

/// What was run, as the summary names it (its parameter count is set once the run has ended).
fn run_info(le: &LoadedExperiment, setup: &Setup, name: &str) -> RunInfo {
    RunInfo {
        controller: name.to_string(),
        model: match (&le.plant_source, le.exp.plant.backend) {
            (Some(source), _) => source.name.clone(),
            (None, crate::config::file::PlantBackend::Analytic) => "analytic two-link arm".to_string(),
            (None, _) => le.exp.plant.model.clone(),
        },
        experiment: le.path.display().to_string(),
        joints: setup.plant.joint_names(),
        coordinates: match &le.exp.task {
            Some(task) => task.axes.clone(),
            None => setup.plant.joint_names(),
        },
        tracked: le.tracked(),
        unit: le.tracked().unit(),
        samples: setup.reference.intervals(),
        sample_period: setup.reference.period,
        parameter_count: 0,
    }
}
