//! The controller interface shared by the ILNN and every baseline.

use serde::{Deserialize, Serialize};

use crate::error::CoreError;
use crate::schedule::Extension;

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
}

/// A feedback/learning controller driven by the trial runner.
///
/// Call order for one trial: [`Controller::begin_trial`], then [`Controller::control`] for
/// `k = 0, 1, .., K−1` with the state measured at `k`, then [`Controller::end_trial`] with the state measured
/// at `K` (the sample after the last control, or the sample at which the trial was stopped).
pub trait Controller {
    /// Short name (`ilnn`, `rbf`, `pd`, ...).
    fn name(&self) -> &str;
    /// Prepare trial `trial` (0-based). Default: nothing to do.
    fn begin_trial(&mut self, _trial: usize) -> Result<(), CoreError> {
        Ok(())
    }
    /// Compute `u(k)` from the state `x(k)` measured now. Must not allocate in steady state.
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError>;
    /// Finish the trial with the last measured sample `k_end` and its state. Default: nothing to learn,
    /// empty notes.
    fn end_trial(&mut self, _k_end: usize, _x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        Ok(TrialNotes::default())
    }
    /// Number of learned parameters (weights, feedforward values), for comparisons.
    fn parameter_count(&self) -> usize;
    /// The segmental schedule grew the horizon; `init_from_last` asks to start never-trained samples from
    /// the last trained one. Default: nothing to do.
    fn horizon_extended(&mut self, _ext: Extension, _init_from_last: bool) {}
    /// The learned state as plain JSON data (weights, feedforward), if the controller learns.
    fn learned_state(&self) -> Option<serde_json::Value> {
        None
    }
    /// Restore what [`Controller::learned_state`] gave, so that the next trial is the same as if the
    /// controller had never stopped.
    fn restore_state(&mut self, _state: serde_json::Value) -> Result<(), CoreError> {
        Err(CoreError::State(format!("controller `{}` has no learned state to restore", self.name())))
    }
}

/// Restore a learned vector saved as `{ key: [...] }` into `into`, checking its length (for controllers whose
/// learned state is one vector).
pub fn restore_vector(state: &serde_json::Value, key: &str, into: &mut Vec<f64>) -> Result<(), CoreError> {
    let v: Vec<f64> =
        serde_json::from_value(state[key].clone()).map_err(|e| CoreError::State(format!("`{key}`: {e}")))?;
    if v.len() != into.len() {
        return Err(CoreError::State(format!("{} values of `{key}` saved, {} expected", v.len(), into.len())));
    }
    *into = v;
    Ok(())
}
