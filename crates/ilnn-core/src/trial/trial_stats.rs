//! Running statistics of an experiment's trials: every figure of the summary that can be kept in constant
//! memory, updated one trial at a time, so a run of any number of trials holds no per-trial list.

use serde::{Deserialize, Serialize};

use crate::trial::log::{ErrorsBy, LimitHit, TrialSummary};

/// The error thresholds of [`TrialStats::first_below`], rad (or m in task space): 1e-3, 1e-4, 1e-5.
pub const BELOW_THRESHOLDS: [f64; 3] = [1e-3, 1e-4, 1e-5];

/// The summary figures of the trials so far, in constant memory. After pushing every trial of `trials` in
/// order, each field equals its batch counterpart in [`crate::trial::metrics`]:
///
/// ```
/// use std::ops::ControlFlow;
/// use std::path::Path;
/// use ilnn_core::*;
/// let reference = ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
///     .build(1e-3, Path::new("."))
///     .unwrap();
/// let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
/// let mut ilnn = Ilnn::new(IlnnConfig::default().validate(2, 2).unwrap(), &reference).unwrap();
/// let mut x0 = vec![0.0; 4];
/// reference.state_at(0, &mut x0);
/// let opts = ExperimentOptions { trials: 4, keep_trials: true, ..ExperimentOptions::default() };
/// let mut progress = Progress { next_trial: 0, schedule: Schedule::new(None, reference.intervals()) };
/// let log = run_experiment(&mut arm, &mut ilnn, &reference, &x0, &opts, &mut progress, |_, _, _| {
///     ControlFlow::Continue(())
/// });
/// let n = reference.intervals();
/// // The log's running statistics are those of its trials.
/// assert_eq!(log.stats, TrialStats::from_trials(&log.trials, n));
/// assert_eq!(log.stats.final_max_abs_error, trial::metrics::final_max_abs_error(&log.trials, n));
/// assert_eq!(log.stats.simulated_samples, 4 * n);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialStats {
    /// Control intervals per trial `N` (a trial is whole when its horizon is `N`).
    pub samples: usize,
    /// Trials pushed.
    pub trials: usize,
    /// Samples simulated over every trial (a stopped trial counts up to where it stopped).
    pub simulated_samples: usize,
    /// Largest `max_abs_error` of any trial, stopped or not; 0 before the first, rad.
    pub peak_error: f64,
    /// Largest `max_abs_torque` of any trial; 0 before the first, N·m.
    pub peak_torque: f64,
    /// `max_abs_error` of the last completed whole-trajectory trial, rad.
    pub final_max_abs_error: Option<f64>,
    /// Its `max_abs_error_by`: the last completed whole-trajectory trial's largest error of each tracked
    /// coordinate (empty before the first), rad or m.
    #[serde(default)]
    pub final_error_by: ErrorsBy,
    /// The lowest `max_abs_error` of a completed whole-trajectory trial (the settled level
    /// [`crate::trial::metrics::ContractionPairs`] measures from), rad.
    pub lowest_error: Option<f64>,
    /// The lowest `max_abs_error_by` of each tracked coordinate over the completed whole-trajectory trials
    /// (empty before the first), rad.
    #[serde(default)]
    pub lowest_error_by: ErrorsBy,
    /// First completed whole-trajectory trial below each of [`BELOW_THRESHOLDS`].
    pub first_below: [Option<usize>; 3],
    /// The longest horizon a trial completed, samples.
    pub horizon_reached: usize,
    /// Completed whole-trajectory trials.
    pub full_trials: usize,
    /// The first trial in which an input was clipped to its limit, with where ([`TrialSummary::first_saturation`]).
    #[serde(default)]
    pub first_saturation: Option<(usize, LimitHit)>,
    /// The first trial in which a joint reached its range's limit, with where.
    #[serde(default)]
    pub first_joint_limit: Option<(usize, LimitHit)>,
    /// Trials in which some input was clipped.
    #[serde(default)]
    pub saturated_trials: usize,
    /// Trials in which some joint reached its range's limit.
    #[serde(default)]
    pub joint_limit_trials: usize,
    /// The largest `saturated_fraction` of a trial.
    #[serde(default)]
    pub peak_saturated_fraction: f64,
}

impl TrialStats {
    /// No trials yet, of a trajectory of `samples` intervals.
    pub fn new(samples: usize) -> Self {
        Self {
            samples,
            trials: 0,
            simulated_samples: 0,
            peak_error: 0.0,
            peak_torque: 0.0,
            final_max_abs_error: None,
            final_error_by: ErrorsBy::new(),
            lowest_error: None,
            lowest_error_by: ErrorsBy::new(),
            first_below: [None; 3],
            horizon_reached: 0,
            full_trials: 0,
            first_saturation: None,
            first_joint_limit: None,
            saturated_trials: 0,
            joint_limit_trials: 0,
            peak_saturated_fraction: 0.0,
        }
    }

    /// The statistics of `trials`, pushed in order.
    pub fn from_trials(trials: &[TrialSummary], samples: usize) -> Self {
        let mut s = Self::new(samples);
        trials.iter().for_each(|t| s.push(t));
        s
    }

    /// Whether `t` ran the whole trajectory to its end (the trials [`TrialStats::final_max_abs_error`],
    /// [`TrialStats::first_below`] and the measured contraction are of).
    pub fn is_whole(&self, t: &TrialSummary) -> bool {
        t.completed && t.horizon == self.samples
    }

    /// Add the next trial.
    pub fn push(&mut self, t: &TrialSummary) {
        self.trials += 1;
        self.simulated_samples += t.stopped_at.unwrap_or(t.horizon);
        self.peak_error = self.peak_error.max(t.max_abs_error);
        self.peak_torque = self.peak_torque.max(t.max_abs_torque);
        self.peak_saturated_fraction = self.peak_saturated_fraction.max(t.saturated_fraction);
        if let Some(hit) = t.first_saturation {
            self.saturated_trials += 1;
            self.first_saturation.get_or_insert((t.trial, hit));
        }
        if let Some(hit) = t.first_joint_limit {
            self.joint_limit_trials += 1;
            self.first_joint_limit.get_or_insert((t.trial, hit));
        }
        if t.completed {
            self.horizon_reached = self.horizon_reached.max(t.horizon);
        }
        if self.is_whole(t) {
            self.full_trials += 1;
            self.final_max_abs_error = Some(t.max_abs_error);
            self.final_error_by.clear();
            self.final_error_by.extend_from_slice(&t.max_abs_error_by);
            self.lowest_error = Some(self.lowest_error.map_or(t.max_abs_error, |e| e.min(t.max_abs_error)));
            if self.lowest_error_by.is_empty() {
                self.lowest_error_by.extend_from_slice(&t.max_abs_error_by);
            }
            for (low, e) in self.lowest_error_by.iter_mut().zip(&t.max_abs_error_by) {
                *low = low.min(*e);
            }
            for (first, threshold) in self.first_below.iter_mut().zip(BELOW_THRESHOLDS) {
                if first.is_none() && t.max_abs_error < threshold {
                    *first = Some(t.trial);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::metrics;

    #[test]
    fn running_figures_equal_the_batch_ones_after_every_trial() {
        // A segmental run: short horizons that stop or complete, then whole trials that learn and settle.
        let mut trials = Vec::new();
        let mut e = 0.4;
        for i in 0..60 {
            let (horizon, completed) = match i {
                0..=5 => (4 + i, i % 2 == 0),
                6..=8 => (20, false),
                _ => (20, true),
            };
            e = if i < 40 { e * 0.6 } else { e * 1.01 };
            let mut t = TrialSummary::of(i, horizon, completed, e);
            t.max_abs_torque = 50.0 + 10.0 * ((i * 37) % 11) as f64;
            trials.push(t);
        }
        let mut s = TrialStats::new(20);
        for (i, t) in trials.iter().enumerate() {
            s.push(t);
            let so_far = &trials[..=i];
            assert_eq!(s, TrialStats::from_trials(so_far, 20));
            assert_eq!(s.trials, i + 1);
            assert_eq!(s.peak_error, metrics::peak_error(so_far));
            assert_eq!(s.peak_torque, so_far.iter().map(|t| t.max_abs_torque).fold(0.0, f64::max));
            assert_eq!(s.final_max_abs_error, metrics::final_max_abs_error(so_far, 20));
            let whole = so_far.iter().filter(|t| t.completed && t.horizon == 20).map(|t| t.max_abs_error);
            assert_eq!(s.lowest_error, whole.reduce(f64::min));
            assert_eq!((s.horizon_reached, s.full_trials), metrics::progress(so_far, 20));
            for (k, th) in BELOW_THRESHOLDS.iter().enumerate() {
                assert_eq!(s.first_below[k], metrics::first_trial_below(so_far, 20, *th), "threshold {th}");
            }
            let simulated: usize = so_far.iter().map(|t| t.stopped_at.unwrap_or(t.horizon)).sum();
            assert_eq!(s.simulated_samples, simulated);
        }
        assert!(s.first_below.iter().all(Option::is_some), "{s:?}");
    }
}
