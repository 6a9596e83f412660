//! The plant an experiment drives, whatever simulates it: MuJoCo (`[plant] backend = "mujoco"`, the
//! default), the analytic two-link arm (`backend = "analytic"`), or a plant of the user's own
//! ([`crate::Experiment::with_plant`]): a simulator of another kind, a hardware-in-the-loop rig.
//!
//! Besides stepping ([`Plant`]) and its rigid-body model ([`ArmDynamics`], for model-based baselines and the
//! derived feedback), the experiment asks of a plant what its tracked coordinates are, its joints' names,
//! its input matrix `G(q) = ∂q̈/∂τ` at a posture (the ILNN's nominal and its margin), and its state at rest at
//! a posture. State layout: `[q; q̇]` of the tracked joints in joint space; a task-space plant puts the site's
//! `[p; ṗ]` before them.

use std::sync::Arc;

use ilnn_core::{ArmDynamics, Plant, StateLayout, TwoLinkArm};

/// Why a plant could not answer (its message is shown as it is).
pub type PlantQueryError = Box<dyn std::error::Error + Send + Sync>;

/// A plant as an experiment drives it.
pub trait ExperimentPlant: Plant + ArmDynamics + Send {
    /// The controlled joints' names, in state order.
    fn joint_names(&self) -> Vec<String>;
    /// The tracked coordinates `n`: the joints, or the task axes.
    fn tracked(&self) -> usize;
    /// The input matrix at joint posture `q`, as `n` rows of `m`: `M(q)⁻¹` in joint space, `J M⁻¹` in task
    /// space; with `diagonal`, `M` replaced by its diagonal.
    fn input_matrix(&mut self, q: &[f64], diagonal: bool) -> Result<Vec<Vec<f64>>, PlantQueryError>;
    /// The state at rest at joint posture `q`.
    fn state_at_posture(&mut self, q: &[f64]) -> Vec<f64>;
    /// Where its state keeps the tracked coordinates and the joints: the layout it declares
    /// ([`Plant::layout`]), else the arm layout its dimensions imply ([`StateLayout::arm`]: `[q; q̇]`, or
    /// `[p; ṗ; q; q̇]` in task space).
    fn state_layout(&self) -> Result<StateLayout, PlantQueryError> {
        match self.layout() {
            Some(l) => Ok(l),
            None => Ok(StateLayout::arm(self.tracked(), self.input_dim(), self.state_dim())?),
        }
    }
    /// Integrator steps per control period (what bounds the cost of linearising the plant). Default 1.
    fn substeps(&self) -> usize {
        1
    }
    /// The simulator's messages since the last call (written as `mujoco.log` when there are any). Default:
    /// none.
    fn take_log(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// Each controlled joint's dry friction, in joint order (N·m, or N for a slide joint: MuJoCo's
    /// `frictionloss`), what the linear loop model holds only linearised. Default: none known (empty).
    fn dry_friction(&self) -> Vec<f64> {
        Vec::new()
    }
    /// Each controlled joint's range `(low, high)`, in joint order (rad, or m for a slide joint; `None` for a
    /// joint without one: MuJoCo's `range` of a `limited` joint). Default: none known (empty).
    fn joint_ranges(&self) -> Vec<Option<(f64, f64)>> {
        Vec::new()
    }
}

/// Makes a new instance of a plant: an experiment builds one to run and more as models (the ILNN's nominal
/// along a task-space path, the exact model of computed torque, the gain choice a baseline's feedback
/// follows).
pub type PlantFactory = Arc<dyn Fn() -> Result<Box<dyn ExperimentPlant>, PlantQueryError> + Send + Sync>;

/// A [`PlantFactory`] that an experiment uses instead of its file's `[plant]` (debug-printed by name).
#[derive(Clone)]
pub struct PlantSource {
    /// What the plant is, for messages.
    pub name: String,
    /// Makes an instance.
    pub make: PlantFactory,
}

impl std::fmt::Debug for PlantSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PlantSource({})", self.name)
    }
}

/// `M⁻¹` (or `diag(M)⁻¹`) of a plant's rigid-body model at `q`, as rows; an error when `M` is not invertible.
pub fn inverse_mass(model: &mut dyn ArmDynamics, q: &[f64], diagonal: bool) -> Result<Vec<Vec<f64>>, PlantQueryError> {
    inverse_inertia(model, q, diagonal, None)
}

/// [`inverse_mass`] of `M(q) + extra` when `extra` is given (the control period's inertia `D_T`,
/// `controller.nominal.from`): `(M + D_T)⁻¹`, or `diag(M + D_T)⁻¹` when `diagonal`.
pub(crate) fn inverse_inertia(
    model: &mut dyn ArmDynamics,
    q: &[f64],
    diagonal: bool,
    extra: Option<&ilnn_core::nalgebra::DMatrix<f64>>,
) -> Result<Vec<Vec<f64>>, PlantQueryError> {
    use ilnn_core::nalgebra::DMatrix;
    let m = model.dof();
    let mut mass = vec![0.0; m * m];
    model.mass_matrix(q, &mut mass);
    let mut mm = DMatrix::from_row_slice(m, m, &mass);
    if let Some(extra) = extra {
        mm += extra;
    }
    if diagonal {
        mm = DMatrix::from_diagonal(&mm.diagonal());
    }
    let what = if extra.is_some() { "the period's inertia M + D_T" } else { "the mass matrix" };
    let inv = mm
        .try_inverse()
        .filter(|i| i.iter().all(|v| v.is_finite()))
        .ok_or_else(|| format!("{what} is singular at q = {q:.4?}"))?;
    Ok((0..m).map(|r| inv.row(r).iter().copied().collect()).collect())
}

/// The analytic two-link arm: joints `shoulder` and `elbow`, state `[q; q̇]`.
impl ExperimentPlant for TwoLinkArm {
    fn joint_names(&self) -> Vec<String> {
        vec!["shoulder".into(), "elbow".into()]
    }

    fn tracked(&self) -> usize {
        2
    }

    fn input_matrix(&mut self, q: &[f64], diagonal: bool) -> Result<Vec<Vec<f64>>, PlantQueryError> {
        inverse_mass(self, q, diagonal)
    }

    fn state_at_posture(&mut self, q: &[f64]) -> Vec<f64> {
        vec![q[0], q[1], 0.0, 0.0]
    }
}

#[cfg(feature = "mujoco")]
impl ExperimentPlant for ilnn_mujoco::MujocoPlant {
    fn joint_names(&self) -> Vec<String> {
        self.joints().iter().map(|j| j.name.clone()).collect()
    }

    fn tracked(&self) -> usize {
        ilnn_mujoco::MujocoPlant::tracked(self)
    }

    fn input_matrix(&mut self, q: &[f64], diagonal: bool) -> Result<Vec<Vec<f64>>, PlantQueryError> {
        Ok(ilnn_mujoco::MujocoPlant::input_matrix(self, q, diagonal)?)
    }

    fn state_at_posture(&mut self, q: &[f64]) -> Vec<f64> {
        ilnn_mujoco::MujocoPlant::state_at_posture(self, q)
    }

    fn substeps(&self) -> usize {
        ilnn_mujoco::MujocoPlant::substeps(self)
    }

    fn take_log(&mut self) -> Vec<String> {
        ilnn_mujoco::take_mujoco_log()
    }

    fn dry_friction(&self) -> Vec<f64> {
        let friction = self.model().dof_frictionloss();
        self.joints().iter().map(|j| friction[j.dof_adr]).collect()
    }

    fn joint_ranges(&self) -> Vec<Option<(f64, f64)>> {
        ilnn_mujoco::MujocoPlant::joint_ranges(self).to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ilnn_core::TwoLinkParams;

    #[test]
    fn the_analytic_arms_input_matrix_is_its_inverse_mass() {
        let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        let q = [0.3, -0.7];
        let g = ExperimentPlant::input_matrix(&mut arm, &q, false).unwrap();
        let m = arm.mass(&q);
        // G M = I.
        for i in 0..2 {
            for j in 0..2 {
                let v = g[i][0] * m[j] + g[i][1] * m[2 + j];
                assert!((v - f64::from(u8::from(i == j))).abs() < 1e-12, "(G M)[{i}][{j}] = {v}");
            }
        }
        let d = ExperimentPlant::input_matrix(&mut arm, &q, true).unwrap();
        assert_eq!(d, vec![vec![1.0 / m[0], 0.0], vec![0.0, 1.0 / m[3]]]);
    }
}
