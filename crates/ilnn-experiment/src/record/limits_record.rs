//! What a run that is not learning says of the arm's limits: which motor was clipped and which joint reached
//! its range first, in which trial and at which sample, and in how many trials (from
//! [`ilnn_core::TrialStats`], kept in constant memory as the trials end). A run that learns while a motor
//! clips (the kitchen Franka's tip clips one at twice its limit for a few samples of every trial and ends at
//! the same error as with the limits raised) is not warned; trials.csv records each trial's.

use ilnn_core::TrialStats;
use serde::Serialize;

/// The limits a run reached, for `summary.json` (`limits`; absent where no trial reached one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitsReached {
    /// The first motor clipped: its trial, sample and joint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_saturation: Option<LimitAt>,
    /// The first joint at its range's limit: its trial, the sample after which, and the joint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_joint_limit: Option<LimitAt>,
    /// Trials in which some motor was clipped.
    pub saturated_trials: usize,
    /// Trials in which some joint reached its range's limit.
    pub joint_limit_trials: usize,
    /// The largest `saturated_fraction` of a trial.
    pub peak_saturated_fraction: f64,
}

/// Where a limit was first reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitAt {
    /// The trial.
    pub trial: usize,
    /// The sample.
    pub sample: usize,
    /// The joint (or the joint its motor drives).
    pub joint: String,
}

impl LimitsReached {
    /// From the run's statistics and its controlled `joints`; `None` where no trial reached a limit.
    pub fn of(stats: &TrialStats, joints: &[String]) -> Option<Self> {
        let at = |(trial, hit): (usize, ilnn_core::LimitHit)| LimitAt {
            trial,
            sample: hit.sample,
            joint: joints.get(hit.index).cloned().unwrap_or_default(),
        };
        (stats.first_saturation.is_some() || stats.first_joint_limit.is_some()).then(|| Self {
            first_saturation: stats.first_saturation.map(at),
            first_joint_limit: stats.first_joint_limit.map(at),
            saturated_trials: stats.saturated_trials,
            joint_limit_trials: stats.joint_limit_trials,
            peak_saturated_fraction: stats.peak_saturated_fraction,
        })
    }
}

/// The limits some trial reached, as the not-learning warning's last clause: each first one named by the
/// run's `joints` (controlled joints, input order) with its trial, sample and time (`period` s a sample);
/// `None` when no trial reached a limit.
pub fn limits_text(stats: &TrialStats, joints: &[String], period: f64) -> Option<String> {
    let name = |i: usize| joints.get(i).map_or("?", String::as_str);
    let mut parts = Vec::new();
    if let Some((trial, hit)) = stats.first_saturation {
        parts.push(format!(
            "the motor of `{}` was clipped to its limit first in trial {trial} at sample {} (t = {:.3} s), and some \
             motor in {} of {} trials, at most on {:.1} % of a trial's samples",
            name(hit.index),
            hit.sample,
            hit.sample as f64 * period,
            stats.saturated_trials,
            stats.trials,
            100.0 * stats.peak_saturated_fraction
        ));
    }
    if let Some((trial, hit)) = stats.first_joint_limit {
        parts.push(format!(
            "joint `{}` reached its range's limit first in trial {trial} at t = {:.3} s (after sample {}), and some \
             joint in {} of {} trials",
            name(hit.index),
            (hit.sample + 1) as f64 * period,
            hit.sample,
            stats.joint_limit_trials,
            stats.trials
        ));
    }
    if parts.is_empty() {
        return None;
    }
    Some(format!(
        "{}: where a limit holds the arm, the error there is not the controller's to remove (the ILNN holds the \
         learning that would wind a clipped motor up further, `windup_held` in trials.csv); `ilnn validate` says \
         whether the motion itself needs more than the motors give; `first_saturation` and `first_joint_limit` in \
         trials.csv give each trial's",
        parts.join("; ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ilnn_core::LimitHit;

    #[test]
    fn each_first_limit_is_named_with_its_trial_sample_and_time() {
        let mut stats = TrialStats::new(1000);
        stats.trials = 30;
        assert_eq!(limits_text(&stats, &[], 1e-3), None);
        (stats.first_saturation, stats.saturated_trials, stats.peak_saturated_fraction) =
            (Some((2, LimitHit { sample: 400, index: 1 })), 3, 0.05);
        let joints = ["shoulder".to_string(), "elbow".to_string()];
        let w = limits_text(&stats, &joints, 1e-3).unwrap();
        assert!(
            w.starts_with("the motor of `elbow` was clipped to its limit first in trial 2 at sample 400 (t = 0.400 s)"),
            "{w}"
        );
        assert!(w.contains("some motor in 3 of 30 trials, at most on 5.0 % of a trial's samples"), "{w}");
        assert!(!w.contains("range's limit"), "{w}");
        (stats.first_joint_limit, stats.joint_limit_trials) = (Some((0, LimitHit { sample: 799, index: 0 })), 30);
        let w = limits_text(&stats, &joints, 1e-3).unwrap();
        assert!(w.contains("; joint `shoulder` reached its range's limit first in trial 0 at t = 0.800 s (after sample 799), and some joint in 30 of 30 trials"), "{w}");
    }
}
