//! The trial runner and the experiment loop: the only place that drives plant and controller together.

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, CoreError};
use crate::problem::plant::Plant;
use crate::problem::reference::Reference;
use crate::problem::scenario::Scenario;
use crate::problem::state_layout::StateLayout;
use crate::trial::controller::{Controller, Learner};
use crate::trial::log::{EndReason, ErrorsBy, LimitHit, Trace, TrialLog, TrialSummary};
use crate::trial::schedule::Schedule;
use crate::trial::stop_flag::StopFlag;
use crate::trial::trial_stats::TrialStats;

/// What the controller sees: the state `x`, plus the scenario's measurement noise (written into `xm`) if
/// there is one.
fn measured<'a>(
    scenario: &Option<Scenario>,
    x: &'a [f64],
    xm: &'a mut [f64],
    rng: Option<&mut rand_chacha::ChaCha8Rng>,
    layout: &StateLayout,
) -> &'a [f64] {
    match (scenario, rng) {
        (Some(s), Some(r)) => {
            xm.copy_from_slice(x);
            s.add_noise(r, layout, xm);
            xm
        }
        _ => x,
    }
}

/// The plant's declared state layout, or `[y; ẏ; rest]` with the reference's `tracked` coordinates; a
/// declared layout must track as many coordinates as the reference and match the plant's state.
fn plant_layout<P: Plant + ?Sized>(plant: &P, tracked: usize) -> Result<StateLayout, CoreError> {
    let layout = match plant.layout() {
        Some(l) => l,
        None => StateLayout::tracking(tracked, plant.state_dim())?,
    };
    if layout.tracked() != tracked || layout.state_dim() != plant.state_dim() {
        return Err(CoreError::Dimension(format!(
            "the plant's state layout tracks {} coordinates in {} states, the reference {tracked} in {}",
            layout.tracked(),
            layout.state_dim(),
            plant.state_dim()
        )));
    }
    Ok(layout)
}

/// Options of one trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialOptions {
    /// 0-based trial index (for messages and the controller).
    pub trial: usize,
    /// Horizon `H ≤ N`.
    pub horizon: usize,
    /// Stop at the first sample `k ≥ 1` whose error exceeds this bound (segmental training).
    pub bound: Option<f64>,
    /// An error above this (rad, m in task space) is divergence.
    pub divergence_limit: f64,
    /// Keep the full trace.
    pub trace: bool,
}

/// Scratch space of the runner, allocated once per experiment.
#[derive(Debug, Clone)]
pub struct Runner {
    x: Vec<f64>,
    xm: Vec<f64>,
    x0: Vec<f64>,
    u: Vec<f64>,
    scenario: Option<Scenario>,
    stop: Option<StopFlag>,
}

impl Runner {
    /// For a plant with `n_x` states and `m` inputs.
    pub fn new(n_x: usize, m: usize) -> Self {
        Self { x: vec![0.0; n_x], xm: vec![0.0; n_x], x0: vec![0.0; n_x], u: vec![0.0; m], scenario: None, stop: None }
    }

    /// Perturb the trials by `scenario` (measurement noise, initial-state error).
    pub fn with_scenario(mut self, scenario: Option<Scenario>) -> Self {
        self.scenario = scenario.filter(Scenario::is_active);
        self
    }

    /// End a trial with [`CoreError::Stopped`] at the first sample at which `stop` is set.
    pub fn with_stop(mut self, stop: Option<StopFlag>) -> Self {
        self.stop = stop;
        self
    }

    /// Run one trial from `x0`. Divergence (non-finite state or control, error above the limit, a
    /// simulator warning) is an error naming the trial and sample; so is a stop asked for through
    /// [`Runner::with_stop`] ([`CoreError::Stopped`]), after which the controller holds a part of the
    /// trial's learning.
    pub fn run_trial<P: Plant + ?Sized, C: Controller + ?Sized>(
        &mut self,
        plant: &mut P,
        ctrl: &mut C,
        reference: &Reference,
        x0: &[f64],
        opts: TrialOptions,
    ) -> Result<TrialLog, CoreError> {
        let dof = reference.tracked;
        let layout = plant_layout(plant, dof)?;
        let m = plant.input_dim();
        let horizon = opts.horizon.min(reference.intervals());
        let trial = opts.trial;
        let mut rng = self.start(plant, ctrl, trial, x0, &layout)?;
        let mut trace = opts.trace.then(|| new_trace(reference, &layout, m, horizon, layout.rest(&self.x).len()));
        let mut acc = Accumulated::new(dof);
        let mut stopped_at = None;
        let mut k = 0;
        loop {
            plant.state(&mut self.x);
            if let Some(s) = self.x.iter().position(|v| !v.is_finite()) {
                return Err(diverged(trial, k, format!("state component {s} is not finite")));
            }
            let ek = acc.measure(k, reference.q_at(k), layout.tracked_positions(&self.x));
            if let Some(t) = trace.as_mut() {
                record_state(t, &layout, &self.x, reference, k);
            }
            if ek > opts.divergence_limit {
                let (limit, unit) = (opts.divergence_limit, layout.unit());
                let what = format!("tracking error {ek:.3e} {unit} exceeds the divergence limit {limit:.3e} {unit}");
                return Err(diverged(trial, k, what));
            }
            if let Some(b) = opts.bound
                && k >= 1
                && ek > b
            {
                stopped_at = Some(k);
                break;
            }
            if k == horizon {
                break;
            }
            if self.stop.is_some_and(|s| s.is_set()) {
                return Err(CoreError::Stopped { trial, sample: k });
            }
            ctrl.control(k, measured(&self.scenario, &self.x, &mut self.xm, rng.as_mut(), &layout), &mut self.u)?;
            if let Some(b) = self.u.iter().position(|v| !v.is_finite()) {
                return Err(diverged(trial, k, format!("control component {b} is not finite")));
            }
            acc.torque(&self.u);
            if let Some(t) = trace.as_mut() {
                t.u.extend_from_slice(&self.u);
            }
            let info = plant.step(&self.u).map_err(|source| CoreError::Plant { trial, sample: k, source })?;
            acc.limits(k, &info);
            k += 1;
        }
        let notes = ctrl.end_trial(k, measured(&self.scenario, &self.x, &mut self.xm, rng.as_mut(), &layout))?;
        let summary = acc.summary(trial, horizon, stopped_at, k, m, notes);
        Ok(TrialLog { summary, trace })
    }

    /// Begin trial `trial` from `x0` (perturbed by the scenario's initial-state error): the plant's and the
    /// controller's `begin_trial`, the plant reset; the scenario's random stream of the trial.
    fn start<P: Plant + ?Sized, C: Controller + ?Sized>(
        &mut self,
        plant: &mut P,
        ctrl: &mut C,
        trial: usize,
        x0: &[f64],
        layout: &StateLayout,
    ) -> Result<Option<rand_chacha::ChaCha8Rng>, CoreError> {
        plant.begin_trial(trial).map_err(|source| CoreError::Plant { trial, sample: 0, source })?;
        self.x0.copy_from_slice(x0);
        let mut rng = self.scenario.as_ref().map(|s| s.rng(trial));
        if let (Some(s), Some(r)) = (&self.scenario, rng.as_mut()) {
            s.perturb_initial(r, layout, &mut self.x0);
        }
        plant.reset(&self.x0).map_err(CoreError::PlantSetup)?;
        ctrl.begin_trial(trial)?;
        Ok(rng)
    }
}

/// Divergence at sample `sample` of trial `trial`.
fn diverged(trial: usize, sample: usize, what: String) -> CoreError {
    CoreError::Diverged { trial, sample, what }
}

/// An empty trace of a trial of `horizon` samples, its storage reserved (`extra_dim` untracked states).
fn new_trace(reference: &Reference, layout: &StateLayout, m: usize, horizon: usize, extra_dim: usize) -> Trace {
    let dof = layout.tracked();
    Trace {
        tracked: dof,
        m,
        period: reference.period,
        q: Vec::with_capacity((horizon + 1) * dof),
        qd: Vec::with_capacity((horizon + 1) * dof),
        q_des: Vec::with_capacity((horizon + 1) * dof),
        qd_des: Vec::with_capacity((horizon + 1) * dof),
        u: Vec::with_capacity(horizon * m),
        extra: Vec::with_capacity((horizon + 1) * extra_dim),
        extra_dim,
    }
}

/// Append the state `x` at sample `k` (and the reference there) to the trace.
fn record_state(t: &mut Trace, layout: &StateLayout, x: &[f64], reference: &Reference, k: usize) {
    t.q.extend_from_slice(layout.tracked_positions(x));
    t.qd.extend_from_slice(layout.tracked_rates(x));
    t.q_des.extend_from_slice(reference.q_at(k));
    t.qd_des.extend_from_slice(reference.qd_at(k));
    t.extra.extend_from_slice(layout.rest(x));
}

/// The figures of a trial, accumulated sample by sample (nothing allocated per sample).
struct Accumulated {
    /// `max_k max_j |e_j(k)|` and the sample where it is.
    max_e: f64,
    max_k: usize,
    /// `Σ_k Σ_j e_j(k)²`.
    sum_e2: f64,
    /// `max_k max_b |u_b(k)|`.
    max_u: f64,
    /// Input components that saturated, summed over the samples.
    saturated: usize,
    /// The first input that saturated and the first joint that reached its range's limit.
    first_saturation: Option<LimitHit>,
    first_joint_limit: Option<LimitHit>,
    /// `max_k |e_j(k)|` per tracked coordinate `j`.
    max_by: ErrorsBy,
}

impl Accumulated {
    fn new(dof: usize) -> Self {
        Self {
            max_e: 0.0,
            max_k: 0,
            sum_e2: 0.0,
            max_u: 0.0,
            saturated: 0,
            first_saturation: None,
            first_joint_limit: None,
            max_by: ErrorsBy::from_elem(0.0, dof),
        }
    }

    /// Take what sample `k`'s step reports of the limits.
    fn limits(&mut self, k: usize, info: &crate::problem::plant::StepInfo) {
        self.saturated += info.saturated;
        if self.first_saturation.is_none() {
            self.first_saturation = info.first_saturated.map(|index| LimitHit { sample: k, index });
        }
        if self.first_joint_limit.is_none() {
            self.first_joint_limit = info.joint_at_limit.map(|index| LimitHit { sample: k, index });
        }
    }

    /// Take the tracking error at sample `k` (`q_des − y`); returns its largest magnitude.
    fn measure(&mut self, k: usize, q_des: &[f64], y: &[f64]) -> f64 {
        let mut ek = 0.0f64;
        for (j, y) in y.iter().enumerate() {
            let e = (q_des[j] - y).abs();
            ek = ek.max(e);
            self.max_by[j] = self.max_by[j].max(e);
            self.sum_e2 += e * e;
        }
        if ek > self.max_e {
            self.max_e = ek;
            self.max_k = k;
        }
        ek
    }

    /// Take the control `u`'s largest magnitude.
    fn torque(&mut self, u: &[f64]) {
        for v in u {
            self.max_u = self.max_u.max(v.abs());
        }
    }

    /// The trial's summary after `k` steps of `m` inputs (`k + 1` measured samples).
    fn summary(
        self,
        trial: usize,
        horizon: usize,
        stopped_at: Option<usize>,
        k: usize,
        m: usize,
        notes: crate::trial::log::TrialNotes,
    ) -> TrialSummary {
        let (measured, dof) = (k + 1, self.max_by.len());
        TrialSummary {
            trial,
            horizon,
            completed: stopped_at.is_none(),
            stopped_at,
            end: if stopped_at.is_some() { EndReason::BoundExceeded } else { EndReason::Completed },
            max_abs_error: self.max_e,
            max_abs_error_by: self.max_by,
            max_error_sample: self.max_k,
            rms_error: (self.sum_e2 / (measured * dof) as f64).sqrt(),
            max_abs_torque: self.max_u,
            saturated_fraction: if k == 0 { 0.0 } else { self.saturated as f64 / (k * m) as f64 },
            first_saturation: self.first_saturation,
            first_joint_limit: self.first_joint_limit,
            notes,
        }
    }
}

/// Which trials keep a full trace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TraceSelect {
    /// None.
    None,
    /// The first and the last trial.
    #[default]
    FirstLast,
    /// Every trial (memory grows with the number of trials).
    All,
}

/// Options of an experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentOptions {
    /// Trials in all (including those already run when resuming). Default 60.
    pub trials: usize,
    /// An error above this is divergence, rad (m in task space). Default 10.
    pub divergence_limit: f64,
    /// Traces to keep. Default the first and the last.
    pub traces: TraceSelect,
    /// Measurement noise and initial-state errors, if any. Default none.
    pub scenario: Option<Scenario>,
    /// Keep every trial's summary in [`ExperimentLog::trials`] (default); when false only their running
    /// statistics [`ExperimentLog::stats`] are kept, so memory stays flat over any number of trials (the
    /// caller sees each trial in `on_trial`, e.g. to append it to a file).
    pub keep_trials: bool,
    /// Stop within one sample of this flag being set (default none). The trial under way is then not
    /// finished and not counted; see [`ExperimentLog::stopped_in`].
    pub stop: Option<StopFlag>,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        Self {
            trials: 60,
            divergence_limit: 10.0,
            traces: TraceSelect::default(),
            scenario: None,
            keep_trials: true,
            stop: None,
        }
    }
}

impl ExperimentOptions {
    /// Validate.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.trials == 0 {
            return Err(ConfigError::new("trials", "must be at least 1"));
        }
        if !(self.divergence_limit.is_finite() && self.divergence_limit > 0.0) {
            return Err(ConfigError::new(
                "divergence_limit",
                "must be a positive number (rad, or m for a task's position coordinates)",
            ));
        }
        if let Some(s) = &self.scenario {
            s.validate()?;
        }
        Ok(())
    }
}

/// Where an experiment stands: the next trial and the horizon schedule (saved in checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Index of the next trial to run.
    pub next_trial: usize,
    /// The schedule.
    pub schedule: Schedule,
}

/// What an experiment produced: per-trial summaries, the kept traces, and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentLog {
    /// One summary per trial run (empty unless [`ExperimentOptions::keep_trials`]).
    pub trials: Vec<TrialSummary>,
    /// The running statistics of the trials run in this call.
    pub stats: TrialStats,
    /// Kept traces, by trial index.
    pub traces: Vec<(usize, Trace)>,
    /// The divergence (or plant failure) that ended it early, if any.
    pub failure: Option<CoreError>,
    /// Whether the experiment stopped early: the callback asked for it, or the stop flag was set.
    pub interrupted: bool,
    /// `(trial, sample)` when the stop flag ended a trial before its end. That trial is in no log and
    /// `progress` still points at it, but the controller holds the part of its learning done before the
    /// stop: restore the learned state saved after the previous trial (or at the start) before going on, as
    /// a resumed run does from its checkpoint.
    pub stopped_in: Option<(usize, usize)>,
}

/// Run trials until `opts.trials` have been run in all, from `progress`. After each trial `on_trial` sees
/// its log, the progress and the controller (for checkpoints and progress bars, and for the run's
/// [`crate::trial::safeguard`], which may restore a learned state into it); returning
/// `ControlFlow::Break` stops after that trial; [`ExperimentOptions::stop`] stops within the trial
/// ([`ExperimentLog::stopped_in`]). Divergence ends the experiment and is reported in
/// [`ExperimentLog::failure`], with every trial before it kept.
pub fn run_experiment<P: Plant + ?Sized, C: Controller + Learner + ?Sized>(
    plant: &mut P,
    ctrl: &mut C,
    reference: &Reference,
    x0: &[f64],
    opts: &ExperimentOptions,
    progress: &mut Progress,
    mut on_trial: impl FnMut(&TrialLog, &Progress, &mut C) -> ControlFlow<()>,
) -> ExperimentLog {
    let mut runner =
        Runner::new(plant.state_dim(), plant.input_dim()).with_scenario(opts.scenario.clone()).with_stop(opts.stop);
    let mut log = ExperimentLog {
        trials: vec![],
        stats: TrialStats::new(reference.intervals()),
        traces: vec![],
        failure: None,
        interrupted: false,
        stopped_in: None,
    };
    while progress.next_trial < opts.trials {
        let trial = progress.next_trial;
        let trace = match opts.traces {
            TraceSelect::None => false,
            TraceSelect::FirstLast => trial == 0 || trial + 1 == opts.trials,
            TraceSelect::All => true,
        };
        let topts = TrialOptions {
            trial,
            horizon: progress.schedule.horizon,
            bound: progress.schedule.bound(),
            divergence_limit: opts.divergence_limit,
            trace,
        };
        match runner.run_trial(plant, ctrl, reference, x0, topts) {
            Ok(mut tl) => {
                if let Some(ext) = progress.schedule.after_trial(&tl.summary) {
                    let init = progress.schedule.segmental.as_ref().is_some_and(|s| s.init_from_last);
                    ctrl.horizon_extended(ext, init);
                }
                progress.next_trial += 1;
                let flow = on_trial(&tl, progress, ctrl);
                if let Some(t) = tl.trace.take() {
                    log.traces.push((trial, t));
                }
                log.stats.push(&tl.summary);
                if opts.keep_trials {
                    log.trials.push(tl.summary);
                }
                if flow.is_break() {
                    log.interrupted = progress.next_trial < opts.trials;
                    break;
                }
            }
            Err(CoreError::Stopped { trial, sample }) => {
                log.interrupted = true;
                log.stopped_in = Some((trial, sample));
                break;
            }
            Err(e) => {
                log.failure = Some(e);
                break;
            }
        }
    }
    log
}
