//! Which metric a redundant task law's least-norm step takes (`controller.input_weight`, when the file gives
//! none): the paper's least torque, or the least joint acceleration where the least torque would spend the
//! motion on light joints. Measured once, at the initial posture `q_0`, from the plant's own `Ĝ = J M⁻¹`
//! and `M`:
//!
//! ```text
//! r = ‖M⁻¹ Ĝ⁺‖_F / ‖J⁺‖_F ≥ 1,     J = Ĝ M
//! ```
//!
//! Both `M⁻¹ Ĝ⁺ v` (the joint acceleration of the least-norm torque) and `J⁺ v` (the least joint acceleration)
//! give the task acceleration `v`; `J⁺ v` is the smallest that does, so `r` is how many times faster, over
//! the task's directions, the least-norm torque moves the joints than the task needs. On an arm whose links
//! are of one scale it is near 1; on a wrist far lighter than the links it carries it grows with the
//! inertia ratio, and the joint motion the least-norm torque asks for in the null space outruns the posture
//! term and the joint limits (Franka's Panda, docs/task-space.md). Above [`LEAST_ACCELERATION_AUTO`] the
//! default weights are `w_j = M_jj(q_0)²`, the diagonal form of the least joint acceleration
//! (`u = S (Ĝ S)⁺ v`, `S = diag(√w)`: with a diagonal `M` exactly `u = M J⁺ v`).

use ilnn_core::nalgebra::DMatrix;

use crate::plant::experiment_plant::ExperimentPlant;

/// Above this `r` the default weights take the least joint acceleration. The task-space arms that learn
/// with the least norm have `r` up to 5.7 (docs/task-space.md lists each); the ROS Panda's is 44.
pub const LEAST_ACCELERATION_AUTO: f64 = 10.0;

/// Relative singular-value threshold of the pseudo-inverses here (a rank-deficient `Ĝ` or `J` keeps the
/// least norm: the path check warns about the singularity itself).
const RANK_TOLERANCE: f64 = 1e-9;

/// The task law's metric and why (for `validate`, the summary and the saved `experiment.toml`).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskLaw {
    /// The weights taken (`w_j = M_jj(q_0)²`), or `None` for the least norm.
    pub weights: Option<Vec<f64>>,
    /// `r` at `q_0`; `None` where it could not be measured (a singular `Ĝ` or `J`, a mass matrix that is not
    /// finite and positive on its diagonal).
    pub ratio: Option<f64>,
    /// Whether the default nominal is taken along the path for the weights (`setup::ilnn_setup`: a file that
    /// gives no nominal, and weights taken).
    pub along_path: bool,
}

impl TaskLaw {
    /// `"least_acceleration"` or `"least_norm"`: what the summary records.
    pub fn name(&self) -> &'static str {
        if self.weights.is_some() { "least_acceleration" } else { "least_norm" }
    }

    /// One line for `validate`: which law and why.
    pub fn describe(&self) -> String {
        let along =
            if self.along_path { "; the nominal is taken along the path, where each network first acts" } else { "" };
        let law = match (&self.weights, self.ratio) {
            (Some(_), Some(r)) => format!(
                "least joint acceleration, w_j = M_jj(q_0)² (auto: the least-norm torque moves the joints {r:.3} times \
                 faster than the task needs, above {LEAST_ACCELERATION_AUTO}; light joints would take the motion)"
            ),
            (None, Some(r)) => format!(
                "least norm, the paper's u = Ĝ⁺ v (auto: the least-norm torque moves the joints {r:.3} times faster than \
                 the task needs, within {LEAST_ACCELERATION_AUTO})"
            ),
            _ => "least norm, the paper's u = Ĝ⁺ v (auto: Ĝ or J is singular at the initial posture)".to_owned(),
        };
        format!("{law}{along}")
    }
}

/// The default task law for a plant whose `n` tracked task coordinates are driven by `m > n` joint torques,
/// at posture `q0`, on the rigid body's `M` (the joint accelerations a torque gives at the motion's time
/// scale; a nominal on the control period's inertia keeps these weights). `None` where there is no choice to
/// make (joint space, `m ≤ n`, not one input per joint).
pub fn default_task_law(plant: &mut dyn ExperimentPlant, q0: &[f64], task_space: bool) -> Option<TaskLaw> {
    let (n, m) = (plant.tracked(), plant.input_dim());
    if !task_space || m <= n || plant.dof() != m {
        return None;
    }
    let Ok(rows) = plant.input_matrix(q0, false) else {
        return Some(TaskLaw { weights: None, ratio: None, along_path: false });
    };
    let mut mass = vec![0.0; m * m];
    plant.mass_matrix(q0, &mut mass);
    let g = DMatrix::from_fn(rows.len(), m, |i, j| rows[i][j]);
    let mass = DMatrix::from_row_slice(m, m, &mass);
    let diag: Vec<f64> = (0..m).map(|j| mass[(j, j)]).collect();
    let ratio = acceleration_ratio(&g, &mass).filter(|_| diag.iter().all(|d| d.is_finite() && *d > 0.0));
    let weights = ratio.filter(|r| *r > LEAST_ACCELERATION_AUTO).map(|_| diag.iter().map(|d| d * d).collect());
    Some(TaskLaw { weights, ratio, along_path: false })
}

/// `‖M⁻¹ Ĝ⁺‖_F / ‖J⁺‖_F` with `J = Ĝ M`; `None` when `M` is not invertible or either pseudo-inverse is
/// rank-deficient or not finite.
pub fn acceleration_ratio(g: &DMatrix<f64>, mass: &DMatrix<f64>) -> Option<f64> {
    let inverse = mass.clone().try_inverse()?;
    let full_rank = |a: &DMatrix<f64>| {
        let s = a.singular_values();
        let max = s.max();
        max.is_finite() && max > 0.0 && s.min() > RANK_TOLERANCE * max
    };
    let j = g * mass;
    if !full_rank(g) || !full_rank(&j) {
        return None;
    }
    let g_pinv = g.clone().pseudo_inverse(0.0).ok()?;
    let j_pinv = j.pseudo_inverse(0.0).ok()?;
    let r = (inverse * g_pinv).norm() / j_pinv.norm();
    r.is_finite().then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two uncoupled joints (inertias 1 and `μ`) driving one task coordinate `x = q_1 + q_2`: the ratio is
    /// the closed form, 1 for equal inertias and `√2` as `μ → 0` (the least torque then moves the light joint
    /// alone, by the whole task's acceleration, where the least acceleration shares it).
    #[test]
    fn the_ratio_is_the_closed_form_of_two_uncoupled_joints() {
        for mu in [1.0f64, 0.1, 0.01] {
            let mass = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, mu]);
            let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
            let g = &j * mass.clone().try_inverse().unwrap();
            // Ĝ = [1, 1/μ]; Ĝ⁺ = Ĝᵀ/(1 + 1/μ²); M⁻¹Ĝ⁺ = [1, 1/μ²]ᵀ/(1 + 1/μ²); J⁺ = [1, 1]ᵀ/2.
            let s = 1.0 + 1.0 / (mu * mu);
            let expected = ((1.0 + 1.0 / mu.powi(4)).sqrt() / s) / (2f64.sqrt() / 2.0);
            let r = acceleration_ratio(&g, &mass).unwrap();
            assert!((r - expected).abs() < 1e-12 * expected, "μ = {mu}: {r} vs {expected}");
            assert!(r >= 1.0 - 1e-12);
        }
        // Equal inertias: the least torque is the least acceleration.
        let mass = DMatrix::identity(2, 2);
        let g = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        assert!((acceleration_ratio(&g, &mass).unwrap() - 1.0).abs() < 1e-12);
    }

    /// A light joint with a short lever on the task, `x = q_1 + ℓ q_2`: the least torque accelerates it as
    /// `ℓ/μ²` where the least acceleration needs `ℓ`, so the ratio grows without bound as `μ` falls.
    #[test]
    fn a_light_joint_on_a_short_lever_makes_the_ratio_large() {
        let (l, mu): (f64, f64) = (0.1, 0.005);
        let mass = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, mu]);
        let j = DMatrix::from_row_slice(1, 2, &[1.0, l]);
        let g = &j * mass.clone().try_inverse().unwrap();
        // Ĝ = [1, ℓ/μ]; M⁻¹Ĝ⁺ = [1, ℓ/μ²]ᵀ/(1 + ℓ²/μ²); J⁺ = [1, ℓ]ᵀ/(1 + ℓ²).
        let a = (1.0 + (l / (mu * mu)).powi(2)).sqrt() / (1.0 + (l / mu).powi(2));
        let b = (1.0 + l * l).sqrt() / (1.0 + l * l);
        let r = acceleration_ratio(&g, &mass).unwrap();
        assert!((r - a / b).abs() < 1e-9 * r && r > LEAST_ACCELERATION_AUTO, "{r} vs {}", a / b);
    }

    #[test]
    fn a_singular_task_or_mass_has_no_ratio() {
        let mass = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(acceleration_ratio(&DMatrix::from_row_slice(1, 2, &[1.0, 1.0]), &mass), None);
        let g = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
        assert_eq!(acceleration_ratio(&g, &DMatrix::identity(3, 3)), None);
    }
}
