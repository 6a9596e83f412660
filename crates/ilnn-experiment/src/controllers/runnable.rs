//! A controller the experiment runner drives: any [`Controller`] with a typed [`Learner`] state, seen
//! through one object type whose state is saved as JSON in checkpoints; and the timing wrapper.

use std::time::{Duration, Instant};

use ilnn_core::{Controller, CoreError, Extension, Learner, TrialNotes};

/// A controller as the runner holds it: its learned state as JSON (for checkpoints and `state.json`).
/// Every [`Controller`] + [`Learner`] that can move between threads is one (a sweep's points run on
/// threads, the Python package's controllers may be stepped from any).
pub trait Runnable: Controller + Send {
    /// The learned state as JSON; `None` if it learns nothing.
    fn save_state(&self) -> Option<serde_json::Value>;
    /// Restore a state [`Runnable::save_state`] gave.
    fn load_state(&mut self, state: serde_json::Value) -> Result<(), CoreError>;
    /// [`Learner::horizon_extended`].
    fn grow_horizon(&mut self, ext: Extension, init_from_last: bool);
    /// [`Learner::set_learning_steps`].
    fn set_steps(&mut self, steps: &[f64]) -> bool;
}

impl<T: Controller + Learner + Send> Runnable for T {
    fn save_state(&self) -> Option<serde_json::Value> {
        self.learned_state().and_then(|s| serde_json::to_value(s).ok())
    }
    fn load_state(&mut self, state: serde_json::Value) -> Result<(), CoreError> {
        let s: T::State = serde_json::from_value(state).map_err(|e| CoreError::State(e.to_string()))?;
        self.restore_state(s)
    }
    fn grow_horizon(&mut self, ext: Extension, init_from_last: bool) {
        self.horizon_extended(ext, init_from_last)
    }
    fn set_steps(&mut self, steps: &[f64]) -> bool {
        self.set_learning_steps(steps)
    }
}

/// A controller wrapper that measures the time spent computing controls, and apart from it the time spent
/// between trials (`end_trial`: a learning controller's update).
pub struct Timed<'a> {
    inner: &'a mut dyn Runnable,
    spent: Duration,
    calls: u64,
    between: Duration,
    trials: u64,
}

impl<'a> Timed<'a> {
    /// Wrap a controller.
    pub fn new(inner: &'a mut dyn Runnable) -> Self {
        Self { inner, spent: Duration::ZERO, calls: 0, between: Duration::ZERO, trials: 0 }
    }
    /// Mean seconds per `control` call.
    pub fn seconds_per_sample(&self) -> f64 {
        if self.calls == 0 { 0.0 } else { self.spent.as_secs_f64() / self.calls as f64 }
    }
    /// Mean seconds per `end_trial` call (the between-trial update).
    pub fn seconds_between_trials(&self) -> f64 {
        if self.trials == 0 { 0.0 } else { self.between.as_secs_f64() / self.trials as f64 }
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
        self.between += t.elapsed();
        self.trials += 1;
        r
    }
    fn parameter_count(&self) -> usize {
        self.inner.parameter_count()
    }
}

impl Learner for Timed<'_> {
    type State = serde_json::Value;
    fn learned_state(&self) -> Option<serde_json::Value> {
        self.inner.save_state()
    }
    fn restore_state(&mut self, state: serde_json::Value) -> Result<(), CoreError> {
        self.inner.load_state(state)
    }
    fn horizon_extended(&mut self, ext: Extension, init_from_last: bool) {
        self.inner.grow_horizon(ext, init_from_last)
    }
    fn set_learning_steps(&mut self, steps: &[f64]) -> bool {
        self.inner.set_steps(steps)
    }
}
