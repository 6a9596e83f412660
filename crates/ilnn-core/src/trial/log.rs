//! Plain-data trial logs. Metrics and plots are functions of these, never of live controllers.

use serde::{Deserialize, Serialize};

/// What a controller reports about one trial besides the trace (plain data, part of the trial log).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrialNotes {
    /// Largest `K2` used in the trial (ILNN), 1/s.
    pub k2_max: Option<f64>,
    /// Whether eq. (11)'s premise `‖E‖ < ε_min/ε_max` failed, so the cap was used instead.
    pub k2_premise_failed: bool,
    /// Samples at which the singular-value clamp of `Ĝ` was active.
    pub sv_clamped: usize,
    /// Samples whose learning error lay outside the deadzone (so their weights changed).
    pub learned_samples: usize,
    /// Samples whose learning was held because the input applied there was past a limit and the update
    /// would have pushed it further (the ILNN's `anti_windup`).
    #[serde(default)]
    pub windup_held: usize,
}

/// Where a trial first reached a limit: its sample and the input (motor) or joint that reached it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LimitHit {
    /// The sample `k` (the input held over `[k, k+1)`, or the state at `k + 1` for a joint).
    pub sample: usize,
    /// The input's (or joint's) index.
    pub index: usize,
}

/// One value per tracked coordinate, inline up to 8 coordinates.
pub type ErrorsBy = smallvec::SmallVec<[f64; 8]>;

/// Why a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every sample of the horizon was run.
    Completed,
    /// The tracking error exceeded the segmental bound `B`.
    BoundExceeded,
}

/// Per-trial figures (one row of `trials.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    /// 0-based trial index.
    pub trial: usize,
    /// Horizon `H`: controls `u(0) .. u(H−1)` were scheduled.
    pub horizon: usize,
    /// Whether the whole horizon was run.
    pub completed: bool,
    /// The sample at which the trial was stopped, if it was.
    pub stopped_at: Option<usize>,
    /// Why it ended.
    pub end: EndReason,
    /// `max_k max_j |q_d,j(t_k) − q_j(t_k)|` over the measured samples, rad.
    pub max_abs_error: f64,
    /// `max_k |q_d,j(t_k) − q_j(t_k)|` of each tracked coordinate `j`, rad (inline up to 8 coordinates, so a
    /// trial allocates nothing).
    #[serde(default)]
    pub max_abs_error_by: ErrorsBy,
    /// The sample of that maximum.
    pub max_error_sample: usize,
    /// Root mean square of `q_d − q` over measured samples and joints, rad.
    pub rms_error: f64,
    /// `max |u|` over samples and inputs, N·m.
    pub max_abs_torque: f64,
    /// Fraction of (sample, input) pairs clipped to actuator limits.
    pub saturated_fraction: f64,
    /// The first input clipped to its limit, and its sample.
    #[serde(default)]
    pub first_saturation: Option<LimitHit>,
    /// The first joint at its range's limit, and its sample.
    #[serde(default)]
    pub first_joint_limit: Option<LimitHit>,
    /// Controller notes (`K2`, clamp activity, learning activity).
    pub notes: TrialNotes,
}

/// A full trace of one trial, kept only where asked for. Row-major per sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Trace {
    /// Tracked coordinates `n` (`q`, `qd` hold them; the joints, or the task axes). Written `dof` in files.
    #[serde(rename = "dof")]
    pub tracked: usize,
    /// Inputs.
    pub m: usize,
    /// Sample period `T`, s.
    pub period: f64,
    /// Measured `q` at `k = 0 ..= K`, rad.
    pub q: Vec<f64>,
    /// Measured `q̇` at `k = 0 ..= K`, rad/s.
    pub qd: Vec<f64>,
    /// Desired `q_d` at the same samples, rad.
    pub q_des: Vec<f64>,
    /// Desired `q̇_d` at the same samples, rad/s.
    pub qd_des: Vec<f64>,
    /// Applied `u` at `k = 0 .. K−1`, N·m.
    pub u: Vec<f64>,
    /// State components after `[q; q̇]` (e.g. the joints of a task-space plant), `extra_dim` per sample.
    #[serde(default)]
    pub extra: Vec<f64>,
    /// Components per sample in `extra`.
    #[serde(default)]
    pub extra_dim: usize,
}

impl Trace {
    /// Measured samples.
    pub fn samples(&self) -> usize {
        self.q.len() / self.tracked.max(1)
    }
}

/// One trial: its summary and, optionally, its trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialLog {
    /// The summary.
    pub summary: TrialSummary,
    /// The trace, where requested.
    pub trace: Option<Trace>,
}

#[cfg(test)]
impl TrialSummary {
    /// A trial of `horizon` samples with error `e`, completed or stopped at its horizon (for tests).
    pub(crate) fn of(trial: usize, horizon: usize, completed: bool, e: f64) -> Self {
        Self {
            trial,
            horizon,
            completed,
            stopped_at: (!completed).then_some(horizon),
            end: if completed { EndReason::Completed } else { EndReason::BoundExceeded },
            max_abs_error: e,
            max_abs_error_by: ErrorsBy::from_slice(&[e]),
            max_error_sample: 0,
            rms_error: e,
            max_abs_torque: 0.0,
            saturated_fraction: 0.0,
            first_saturation: None,
            first_joint_limit: None,
            notes: TrialNotes::default(),
        }
    }
}
