//! A task-space reference against the arm: a damped least-squares inverse kinematics of the path from the
//! initial posture, which finds where the path leaves the arm's reach and where it passes near a
//! singularity (`σ_min(J)` small against `σ_max(J)`: the least-norm law's gain `J⁺` is large there).
//!
//! Each checked sample starts from the last one's joints and takes at most [`IK_ITERATIONS`] steps
//! `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ (p_d − p(q))`, λ from [`IK_DAMPING`] up (ten times larger after a step that does
//! not bring the frame closer, halved after one that does: Levenberg–Marquardt); [`IK_SAMPLES`] samples of
//! the path are checked. `J = G M`, with `G = J M⁻¹` the plant's input matrix and `M` its mass matrix, and `p(q)` from the
//! state at a posture: nothing but the experiment plant's own queries.

use ilnn_core::nalgebra::{DMatrix, DVector};
use ilnn_core::{Reference, StateLayout};

use crate::plant::experiment_plant::{ExperimentPlant, PlantQueryError};

/// Samples of the path checked (evenly spaced, the last one included).
pub const IK_SAMPLES: usize = 100;
/// Most damped least-squares steps per sample.
pub const IK_ITERATIONS: usize = 50;
/// The least damping `λ` of the steps, m.
pub const IK_DAMPING: f64 = 1e-3;
/// The distance, m, beyond which a sample counts as out of reach.
pub const REACH_TOLERANCE: f64 = 1e-3;
/// `σ_min(J) / σ_max(J)` below which a posture counts as near a singularity.
pub const SINGULAR_RATIO: f64 = 0.02;

/// What the inverse kinematics of a path found: its worst sample for reach and for conditioning.
#[derive(Debug, Clone, PartialEq)]
pub struct PathCheck {
    /// The largest distance, m, between a checked sample and the closest the IK brings the frame to it.
    pub worst_distance: f64,
    /// The sample where it is.
    pub worst_distance_at: usize,
    /// The smallest `σ_min(J) / σ_max(J)` at the IK's postures.
    pub least_ratio: f64,
    /// `σ_min(J)` there, m/rad.
    pub least_sigma: f64,
    /// The sample where it is.
    pub least_ratio_at: usize,
    /// The reference's sample period, s.
    pub period: f64,
    /// The IK's joint posture at each checked sample `k` (rad), in the order of the samples: the postures
    /// the automatic gains are checked at in task space.
    pub postures: Vec<(usize, Vec<f64>)>,
}

impl PathCheck {
    /// `count − 1` of the IK's postures evenly spaced along the path, its last included (its first, the
    /// initial posture, left out): where the automatic gains are checked besides the start. Empty when the
    /// IK solved fewer than two samples.
    pub fn postures_along(&self, count: usize) -> Vec<Vec<f64>> {
        if self.postures.len() < 2 || count < 2 {
            return Vec::new();
        }
        let last = self.postures.len() - 1;
        (1..count).map(|p| self.postures[p * last / (count - 1)].1.clone()).collect()
    }
}

/// The damped least-squares IK on `plant` (its state laid out as `layout`) of `reference` (tracked
/// positions) from the initial state `x0`'s posture.
pub fn check_path(
    plant: &mut dyn ExperimentPlant,
    layout: StateLayout,
    reference: &Reference,
    x0: &[f64],
) -> Result<PathCheck, PlantQueryError> {
    let mut q = DVector::from_column_slice(layout.joint_positions(x0));
    let last = reference.intervals();
    let step = last.div_ceil(IK_SAMPLES).max(1);
    let mut samples: Vec<usize> = (0..=last).step_by(step).collect();
    if samples.last() != Some(&last) {
        samples.push(last);
    }
    let mut out = PathCheck {
        worst_distance: 0.0,
        worst_distance_at: 0,
        least_ratio: f64::INFINITY,
        least_sigma: f64::INFINITY,
        least_ratio_at: 0,
        period: reference.period,
        postures: Vec::with_capacity(samples.len()),
    };
    for k in samples {
        let target = DVector::from_column_slice(reference.q_at(k));
        let distance = solve(plant, &layout, &mut q, &target)?;
        if distance > out.worst_distance {
            (out.worst_distance, out.worst_distance_at) = (distance, k);
        }
        let sv = jacobian(plant, q.as_slice())?.singular_values();
        let (lo, hi) = (sv.min(), sv.max());
        let ratio = if hi > 0.0 { lo / hi } else { 0.0 };
        if ratio < out.least_ratio {
            (out.least_ratio, out.least_sigma, out.least_ratio_at) = (ratio, lo, k);
        }
        out.postures.push((k, q.as_slice().to_vec()));
    }
    Ok(out)
}

/// Bring `q` towards `target` by at most [`IK_ITERATIONS`] damped steps; the distance left, m.
fn solve(
    plant: &mut dyn ExperimentPlant,
    layout: &StateLayout,
    q: &mut DVector<f64>,
    target: &DVector<f64>,
) -> Result<f64, PlantQueryError> {
    let position = |plant: &mut dyn ExperimentPlant, q: &DVector<f64>| {
        DVector::from_column_slice(layout.tracked_positions(&plant.state_at_posture(q.as_slice())))
    };
    let mut e = target - position(plant, q);
    let mut lambda = IK_DAMPING;
    for _ in 0..IK_ITERATIONS {
        if e.amax() < 1e-9 {
            break;
        }
        let j = jacobian(plant, q.as_slice())?;
        let n = j.nrows();
        let jjt = &j * j.transpose() + DMatrix::identity(n, n) * (lambda * lambda);
        let Some(y) = jjt.lu().solve(&e) else { break };
        let next = &*q + j.transpose() * y;
        let e_next = target - position(plant, &next);
        if e_next.norm() < e.norm() {
            (*q, e) = (next, e_next);
            lambda = (lambda * 0.5).max(IK_DAMPING);
        } else {
            // Near a singularity the step overshoots: damp it more (Levenberg–Marquardt).
            lambda *= 10.0;
        }
    }
    Ok(e.norm())
}

/// `J(q) = G(q) M(q)` (`n × m`), from the plant's input matrix and mass matrix.
pub(crate) fn jacobian(plant: &mut dyn ExperimentPlant, q: &[f64]) -> Result<DMatrix<f64>, PlantQueryError> {
    let g = plant.input_matrix(q, false)?;
    let m = q.len();
    let mut mass = vec![0.0; m * m];
    plant.mass_matrix(q, &mut mass);
    let g = DMatrix::from_row_iterator(g.len(), m, g.into_iter().flatten());
    Ok(g * DMatrix::from_row_slice(m, m, &mass))
}

/// The warnings of a path check: out of reach beyond [`REACH_TOLERANCE`], near a singularity below
/// [`SINGULAR_RATIO`]; each names the sample, its time and the margin.
pub fn path_warnings(check: &PathCheck) -> Vec<String> {
    let period = check.period;
    let mut out = Vec::new();
    if check.worst_distance > REACH_TOLERANCE {
        let k = check.worst_distance_at;
        out.push(format!(
            "the reference leaves the arm's reach: at sample {k} (t = {:.3} s) the closest the end effector gets \
             (damped least-squares IK from the initial posture) is {:.3e} m away; bring the path in, or start from \
             another `[initial] q`",
            k as f64 * period,
            check.worst_distance
        ));
    }
    if check.least_ratio < SINGULAR_RATIO {
        let k = check.least_ratio_at;
        out.push(format!(
            "the reference passes near a singularity: at sample {k} (t = {:.3} s) σ_min(J) = {:.3e} m/rad, {:.2} % \
             of σ_max(J) (below {} %), where the least-norm law's gain J⁺ is large; keep the path away from \
             stretched or folded postures",
            k as f64 * period,
            check.least_sigma,
            100.0 * check.least_ratio,
            100.0 * SINGULAR_RATIO
        ));
    }
    out
}
