//! The controller interface shared by the ILNN and every baseline.

use std::fmt::Debug;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::CoreError;
use crate::trial::log::TrialNotes;
use crate::trial::schedule::Extension;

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
}

/// A controller's learned state, typed: what a checkpoint saves and a resume restores.
///
/// Controllers that learn nothing have `State = ()` and [`Learner::learned_state`] `None`.
pub trait Learner {
    /// The learned state (weights, feedforward), plain serde data.
    type State: Debug + Clone + Serialize + DeserializeOwned;
    /// The learned state now; `None` if the controller learns nothing.
    fn learned_state(&self) -> Option<Self::State>;
    /// Restore what [`Learner::learned_state`] gave, so that the next trial is the same as if the controller
    /// had never stopped. A state of the wrong shape is an error ([`CoreError::State`]).
    fn restore_state(&mut self, state: Self::State) -> Result<(), CoreError>;
    /// Segmental training grew the horizon: samples `ext.from..ext.to` enter training; `init_from_last` asks
    /// to start their never-trained state from the last trained sample's. Default: nothing to do.
    fn horizon_extended(&mut self, _ext: Extension, _init_from_last: bool) {}
    /// Set each tracked coordinate's learning step to `steps[j]` times the configured one (the run's
    /// safeguard, [`crate::trial::safeguard`]); the step is part of the learned state. Returns false when the
    /// controller has no such step (the default), and then changes nothing.
    fn set_learning_steps(&mut self, _steps: &[f64]) -> bool {
        false
    }
}

/// Replace `into` by a saved vector `saved` of the learned state field `key`, which must have its length: the
/// check of [`Learner::restore_state`] for a controller whose learned state is plain vectors.
///
/// ```
/// use ilnn_core::trial::controller::restore_vector;
/// let mut uff = vec![0.0; 3];
/// restore_vector("feedforward", vec![1.0, 2.0, 3.0], &mut uff).unwrap();
/// assert_eq!(uff, [1.0, 2.0, 3.0]);
/// let e = restore_vector("feedforward", vec![1.0], &mut uff).unwrap_err().to_string();
/// assert!(e.contains("1 values of `feedforward` saved, 3 expected"), "{e}");
/// ```
pub fn restore_vector(key: &str, saved: Vec<f64>, into: &mut Vec<f64>) -> Result<(), CoreError> {
    if saved.len() != into.len() {
        return Err(CoreError::State(format!("{} values of `{key}` saved, {} expected", saved.len(), into.len())));
    }
    *into = saved;
    Ok(())
}
