//! Whether the arm can do the motion at all, before anything runs: the reference against the joints' ranges
//! and the torque the motion needs against the motors' limits.
//!
//! In joint space the torque is the rigid-body inverse dynamics along the reference,
//!
//! ```text
//! τ_d(k) = M(q_d(k)) q̈_d(k) + b(q_d(k), q̇_d(k)),   q̈_d(k) = (q̇_d(k+1) − q̇_d(k)) / T
//! ```
//!
//! (`b`: Coriolis, gravity and the passive forces of damping and springs; dry friction, MuJoCo's
//! `frictionloss`, is named beside it, as it adds up to its value with the sign of the motion). A joint
//! the reference takes past its range is an error of the experiment; a motion that needs more torque than
//! a motor gives is a warning (a study of saturation is a fair experiment), naming the joint, the time and
//! both figures. In task space the joints' motion is that of the IK of the path
//! ([`crate::plant::task_path`]), so a joint it takes past its range is a warning: the law's own joint
//! motion may differ.

use ilnn_core::Reference;

use crate::plant::experiment_plant::ExperimentPlant;
use crate::plant::task_path::PathCheck;

/// A joint the reference (or its IK) takes past its range.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeExceeded {
    /// The joint.
    pub joint: String,
    /// Its range `(low, high)`, rad (m for a slide joint).
    pub range: (f64, f64),
    /// The farthest value past it, and the time, s, where it is.
    pub value: f64,
    /// Time, s.
    pub time: f64,
}

impl RangeExceeded {
    /// The one-line description.
    pub fn describe(&self) -> String {
        format!(
            "joint `{}` reaches {:.4} at t = {:.3} s, past its range [{:.4}, {:.4}]",
            self.joint, self.value, self.time, self.range.0, self.range.1
        )
    }
}

/// A motor the motion needs more of than it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueNeeded {
    /// The joint the motor drives.
    pub joint: String,
    /// The torque the motion needs there, N·m (N for a slide joint), signed.
    pub needed: f64,
    /// The motor's limit on that side, N·m.
    pub limit: f64,
    /// Time, s.
    pub time: f64,
    /// The joint's dry friction, N·m, which the needed torque leaves out.
    pub friction: f64,
}

/// Each joint (of `names`, its range in `ranges`, `None` for none) that some sample `(time, q)` takes
/// past its range, at the sample farthest past it, in joint order.
fn past_ranges<'a>(
    names: &[String],
    ranges: &[Option<(f64, f64)>],
    samples: impl Iterator<Item = (f64, &'a [f64])>,
) -> Vec<RangeExceeded> {
    let mut worst: Vec<Option<(f64, RangeExceeded)>> = vec![None; names.len()];
    for (time, q) in samples {
        for (j, (v, range)) in q.iter().zip(ranges).enumerate() {
            let Some((lo, hi)) = *range else { continue };
            let by = (lo - v).max(v - hi);
            if by > 0.0 && worst[j].as_ref().is_none_or(|(w, _)| by > *w) {
                let e = RangeExceeded { joint: names[j].clone(), range: (lo, hi), value: *v, time };
                worst[j] = Some((by, e));
            }
        }
    }
    worst.into_iter().flatten().map(|(_, e)| e).collect()
}

/// Every joint a joint-space `reference` takes past its range (MuJoCo's `range` of a limited joint; the
/// plant's [`ExperimentPlant::joint_ranges`]), each at its farthest.
pub fn joint_reference_past_ranges(plant: &dyn ExperimentPlant, reference: &Reference) -> Vec<RangeExceeded> {
    let ranges = plant.joint_ranges();
    if ranges.iter().all(Option::is_none) || ranges.len() != reference.tracked {
        return Vec::new();
    }
    let samples = (0..=reference.intervals()).map(|k| (k as f64 * reference.period, reference.q_at(k)));
    past_ranges(&plant.joint_names(), &ranges, samples)
}

/// Every joint the IK `postures` of a task-space path (`(sample, q)`) take past its range.
pub fn path_past_ranges(
    plant: &dyn ExperimentPlant,
    postures: &[(usize, Vec<f64>)],
    period: f64,
) -> Vec<RangeExceeded> {
    let ranges = plant.joint_ranges();
    if ranges.iter().all(Option::is_none) {
        return Vec::new();
    }
    let samples = postures.iter().map(|(k, q)| (*k as f64 * period, q.as_slice()));
    past_ranges(&plant.joint_names(), &ranges, samples)
}

/// For each motor whose limit the joint-space `reference`'s inverse dynamics passes, the sample where it
/// needs most beyond its limit. Empty without limits.
pub fn torque_needed(plant: &mut dyn ExperimentPlant, reference: &Reference) -> Vec<TorqueNeeded> {
    let Some(limits) = plant.input_limits() else { return Vec::new() };
    let m = reference.tracked;
    if limits.len() != m || plant.dof() != m {
        return Vec::new();
    }
    let (names, friction) = (plant.joint_names(), plant.dry_friction());
    let (mut mass, mut bias, mut qdd) = (vec![0.0; m * m], vec![0.0; m], vec![0.0; m]);
    let mut worst: Vec<Option<(f64, TorqueNeeded)>> = vec![None; m];
    let last = reference.intervals();
    for k in 0..=last {
        let (a, b) = if k < last { (k, k + 1) } else { (k.saturating_sub(1), k) };
        for (j, v) in qdd.iter_mut().enumerate() {
            *v = (reference.qd_at(b)[j] - reference.qd_at(a)[j]) / reference.period;
        }
        plant.dynamics(reference.q_at(k), reference.qd_at(k), &mut mass, &mut bias);
        for j in 0..m {
            let tau = (0..m).map(|c| mass[j * m + c] * qdd[c]).sum::<f64>() + bias[j];
            let (lo, hi) = limits[j];
            let (by, limit) = if tau > hi { (tau - hi, hi) } else { (lo - tau, lo) };
            if by > 0.0 && worst[j].as_ref().is_none_or(|(w, _)| by > *w) {
                let e = TorqueNeeded {
                    joint: names[j].clone(),
                    needed: tau,
                    limit,
                    time: k as f64 * reference.period,
                    friction: friction.get(j).copied().unwrap_or(0.0),
                };
                worst[j] = Some((by, e));
            }
        }
    }
    worst.into_iter().flatten().map(|(_, e)| e).collect()
}

/// The warning of a motion that needs more than the motors give.
pub fn torque_warning(needed: &[TorqueNeeded]) -> Option<String> {
    let worst = needed.iter().max_by(|a, b| (a.needed / a.limit).abs().total_cmp(&(b.needed / b.limit).abs()))?;
    let all: Vec<String> = needed
        .iter()
        .map(|t| format!("`{}` {:.1} N·m at t = {:.3} s (limit {:.1})", t.joint, t.needed, t.time, t.limit))
        .collect();
    let friction = if needed.iter().any(|t| t.friction > 0.0) { ", before dry friction" } else { "" };
    Some(format!(
        "the motion needs more torque than the motors give (inverse dynamics along the reference{friction}): {}; \
         no controller can track it within the limits, and every one saturates (`saturated_fraction` in trials.csv) \
        : up to {:.1} times `{}`'s limit; slow it down (`reference.duration`), shorten the move, or raise \
         `plant.torque_limits`",
        all.join(", "),
        (worst.needed / worst.limit).abs(),
        worst.joint
    ))
}

/// The warnings of what the motion asks beyond the arm's limits: in joint space (no IK `path`, `task`
/// false) the torque `reference` needs against the motors' limits, in task space the joints its IK `path`
/// takes past their ranges.
pub fn limit_warnings(
    plant: &mut dyn ExperimentPlant,
    reference: &Reference,
    task: bool,
    path: Option<&PathCheck>,
) -> Vec<String> {
    if !task {
        return torque_warning(&torque_needed(plant, reference)).into_iter().collect();
    }
    let Some(path) = path else { return Vec::new() };
    let past = path_past_ranges(plant, &path.postures, path.period);
    if past.is_empty() {
        return Vec::new();
    }
    let all: Vec<String> = past.iter().map(RangeExceeded::describe).collect();
    vec![format!(
        "the task's path takes the arm past its joints' ranges (damped least-squares IK from `[initial] q`): {}; the \
         joint stops at its limit and the task cannot be tracked there: move `[initial] q` away from the limit \
         or the path (`reference`) inside the arm's reach from it",
        all.join("; ")
    )]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_farthest_sample_past_each_range_is_named_once() {
        let names = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        let ranges = vec![Some((-1.0, 1.0)), None, Some((0.0, 2.0))];
        let q: Vec<Vec<f64>> =
            vec![vec![0.0, 9.0, 1.0], vec![1.2, 9.0, -0.1], vec![1.5, 9.0, 1.0], vec![1.1, 9.0, -0.3]];
        let past = past_ranges(&names, &ranges, q.iter().enumerate().map(|(k, q)| (k as f64 * 0.5, q.as_slice())));
        assert_eq!(past.len(), 2);
        assert_eq!((past[0].joint.as_str(), past[0].value, past[0].time), ("a", 1.5, 1.0));
        assert_eq!((past[1].joint.as_str(), past[1].value, past[1].time), ("c", -0.3, 1.5));
        assert_eq!(past[1].describe(), "joint `c` reaches -0.3000 at t = 1.500 s, past its range [0.0000, 2.0000]");
    }
}
