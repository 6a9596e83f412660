//! Baseline: PD feedback in task space, through the transposed Jacobian (no dynamics, no learning).
//!
//! ```text
//! τ   = Jᵀ (K_p e + K_d ė) + (I − J⁺ J) τ_0,     e = y_d − y
//! τ_0 = K_p⁰ (q_p − q) − K_d⁰ q̇                   (the posture, per joint)
//! ```
//!
//! `J(q)` is the tracked frame's Jacobian from the model's kinematics ([`ArmDynamics::tracked_jacobian`]);
//! `J⁺ J v` is taken damped, `Jᵀ (J Jᵀ + λ² I)⁻¹ J v` with `λ` = [`PROJECTION_DAMPING`], which stays bounded
//! through a singularity. With no gravity compensation the arm settles where the task stiffness balances
//! gravity: the model-free reference. In joint space (`J = I`) it is [`Pd`](crate::Pd).
//!
//! [`ArmDynamics::tracked_jacobian`]: ilnn_core::ArmDynamics::tracked_jacobian

use serde::{Deserialize, Serialize};

use super::task_frame::{NULL_SPACE_SEPARATION, TaskFrame, TaskSettings};
use crate::common::{derive, gains_text};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::ilnn::law::DampedSolver;
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner};
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// `λ` of the damped null-space projection, m (rad in joint space).
pub const PROJECTION_DAMPING: f64 = 1e-4;

/// Task-space PD settings (`[baselines.task_pd]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskPdConfig {
    /// `K_p` per tracked coordinate (or one broadcast), N/m (N·m/rad in joint space). Default `[400]`; in an
    /// experiment, derived unless given (`ω² Λ̄`, `Λ̄` the task inertia at the initial posture).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// `K_d` per tracked coordinate, N·s/m. Default `[40]`; derived unless given (`2ω Λ̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
    /// `K_p⁰` of the null-space posture per joint (or one broadcast), N·m/rad. Default `[4]`; derived unless
    /// given (`(ω/10)² M̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub null_kp: Vec<f64>,
    /// `K_d⁰` per joint, N·m·s/rad. Default `[4]`; derived unless given (`2(ω/10) M̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub null_kd: Vec<f64>,
    /// The posture `q_p` held in the null space, rad per joint. Default `[]`: the posture at the start of
    /// each trial.
    pub posture: Vec<f64>,
}

impl Default for TaskPdConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], null_kp: vec![4.0], null_kd: vec![4.0], posture: Vec::new() }
    }
}

/// Checked settings: [`TaskSettings`] in this baseline's units.
pub type TaskPdSettings = TaskSettings;

impl TaskPdConfig {
    /// Config → checked settings for `tracked` coordinates.
    pub fn check(&self, tracked: usize) -> Result<TaskPdSettings, ConfigError> {
        let gains = [&self.kp[..], &self.kd, &self.null_kp, &self.null_kd];
        TaskSettings::check("task_pd", gains, &self.posture, tracked)
    }
}

/// PD feedback in task space.
///
/// ```
/// use ilnn_baselines::{TaskPd, TaskPdConfig};
/// use ilnn_core::{Controller, Reference, TwoLinkArm, TwoLinkParams};
/// let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
/// let r = Reference::from_positions(0.01, 2, vec![0.0, 0.0, 0.1, 0.0, 0.2, 0.0]).unwrap();
/// let cfg = TaskPdConfig { kp: vec![100.0], kd: vec![0.0], ..Default::default() };
/// let mut pd = TaskPd::new(&cfg, &r, Box::new(arm)).unwrap();
/// let mut u = [0.0; 2];
/// pd.control(1, &[0.05, 0.0, 0.0, 0.0], &mut u).unwrap(); // joint space, J = I: τ = K_p e
/// assert!((u[0] - 5.0).abs() < 1e-12 && u[1] == 0.0);
/// ```
pub struct TaskPd {
    frame: TaskFrame,
    s: TaskPdSettings,
    reference: Reference,
    force: Vec<f64>,
    posture_torque: Vec<f64>,
    jt0: Vec<f64>,
    projected: Vec<f64>,
    solver: DampedSolver,
}

impl TaskPd {
    /// Check `cfg` and build around a kinematic model of the plant.
    pub fn new(
        cfg: &TaskPdConfig,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        Self::from_settings(cfg.check(reference.tracked)?, reference, model)
    }

    /// Build from checked settings around a model of the plant that tracks the reference's coordinates.
    pub fn from_settings(
        settings: TaskPdSettings,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        let frame = TaskFrame::new(model, reference, &settings.posture, "baselines.task_pd.posture")?;
        let (n, m) = (frame.n, frame.m);
        let settings = settings.for_joints("task_pd", m)?;
        Ok(Self {
            frame,
            s: settings,
            reference: reference.clone(),
            force: vec![0.0; n],
            posture_torque: vec![0.0; m],
            jt0: vec![0.0; n],
            projected: vec![0.0; m],
            solver: DampedSolver::new(n, m, PROJECTION_DAMPING),
        })
    }
}

impl Controller for TaskPd {
    fn name(&self) -> &str {
        "task-pd"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let f = &mut self.frame;
        f.update(k, x, false);
        let (y, yd) = (f.layout.tracked_positions(x), f.layout.tracked_rates(x));
        for r in 0..f.n {
            let e = self.reference.q_at(k)[r] - y[r];
            let ed = self.reference.qd_at(k)[r] - yd[r];
            self.force[r] = self.s.kp[r] * e + self.s.kd[r] * ed;
        }
        u.fill(0.0);
        f.add_jt(&self.force, u);
        if f.redundant() {
            let (q, qd) = (f.layout.joint_positions(x), f.layout.joint_rates(x));
            for (c, t) in self.posture_torque.iter_mut().enumerate() {
                *t = self.s.null_kp[c] * (f.posture[c] - q[c]) - self.s.null_kd[c] * qd[c];
            }
            for (r, v) in self.jt0.iter_mut().enumerate() {
                *v = (0..f.m).map(|c| f.jac[r * f.m + c] * self.posture_torque[c]).sum();
            }
            // (I − J⁺J) τ_0 = τ_0 − Jᵀ (J Jᵀ + λ²I)⁻¹ J τ_0.
            self.solver.solve(&f.jac, &self.jt0, &mut self.projected);
            for ((uc, t), p) in u.iter_mut().zip(&self.posture_torque).zip(&self.projected) {
                *uc += t - p;
            }
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

impl Learner for TaskPd {
    type State = ();
    fn learned_state(&self) -> Option<()> {
        None
    }
    fn restore_state(&mut self, _: ()) -> Result<(), CoreError> {
        Ok(())
    }
}

impl Baseline for TaskPd {
    const NAME: &'static str = "task-pd";
    const SUMMARY: &'static str = "PD feedback through the transposed Jacobian (tracks task space)";
    const TASK_SPACE: bool = true;
    type Config = TaskPdConfig;
    type Settings = TaskPdSettings;
    fn check(config: &TaskPdConfig, reference: &Reference) -> Result<TaskPdSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(settings: TaskPdSettings, reference: &Reference, model: ExactModel<'_>) -> Result<Self, CoreError> {
        Self::from_settings(settings, reference, model()?)
    }
    /// `K_p = ω² Λ̄`, `K_d = 2ω Λ̄` per tracked coordinate (the loop `Λ̄ ë = −K_p e − K_d ė` at `ω`); the
    /// posture at `ω / 10` through `M̄`: `K_p⁰ = (ω/10)² M̄`, `K_d⁰ = 2(ω/10) M̄`.
    fn derive_feedback(c: &mut TaskPdConfig, s: &FeedbackScale, given: &dyn Fn(&str) -> bool) -> Vec<&'static str> {
        let mut set = Vec::new();
        let (w, w0) = (s.omega, s.omega / NULL_SPACE_SEPARATION);
        derive("kp", &mut c.kp, s.task_inertia.iter().map(|l| w * w * l).collect(), given, &mut set);
        derive("kd", &mut c.kd, s.task_inertia.iter().map(|l| 2.0 * w * l).collect(), given, &mut set);
        derive("null_kp", &mut c.null_kp, s.inertia.iter().map(|i| w0 * w0 * i).collect(), given, &mut set);
        derive("null_kd", &mut c.null_kd, s.inertia.iter().map(|i| 2.0 * w0 * i).collect(), given, &mut set);
        set
    }
    fn describe_feedback(c: &TaskPdConfig) -> String {
        format!(
            "{} {} (N/m, N·s/m) {} {} (N·m/rad, N·m·s/rad)",
            gains_text("kp", &c.kp),
            gains_text("kd", &c.kd),
            gains_text("null_kp", &c.null_kp),
            gains_text("null_kd", &c.null_kd)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::task_frame::tests::TipX;
    use ilnn_core::plants::analytic::{TwoLinkArm, TwoLinkParams};

    #[test]
    fn one_step_by_hand_with_the_posture_projected_out_of_the_task() {
        let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        let r = Reference { period: 0.1, tracked: 1, q: vec![1.0, 1.1], qd: vec![0.0, 2.0] };
        let cfg = TaskPdConfig {
            kp: vec![50.0],
            kd: vec![3.0],
            null_kp: vec![10.0],
            null_kd: vec![1.0],
            posture: vec![0.5, 0.5],
        };
        let mut pd = TaskPd::new(&cfg, &r, Box::new(TipX(arm))).unwrap();
        let x = [1.05, 1.5, 0.3, 0.4, 0.2, -0.1]; // y, ẏ, q, q̇
        let mut u = [0.0; 2];
        pd.control(1, &x, &mut u).unwrap();
        let j = [-(0.3f64).sin() - (0.7f64).sin(), -(0.7f64).sin()];
        // F = 50·0.05 + 3·0.5 = 4; τ_0 = 10·([0.5, 0.5] − q) − q̇ = [1.8, 1.1].
        let force = 4.0;
        let t0 = [1.8, 1.1];
        let jj = j[0] * j[0] + j[1] * j[1];
        let jt0 = j[0] * t0[0] + j[1] * t0[1];
        let lam2 = PROJECTION_DAMPING * PROJECTION_DAMPING;
        for c in 0..2 {
            let want = j[c] * force + t0[c] - j[c] * jt0 / (jj + lam2);
            assert!((u[c] - want).abs() < 1e-12, "τ{c} {} vs {want}", u[c]);
        }
        // The posture part is (almost) orthogonal to the task: J (τ − Jᵀ F) ≈ 0.
        let leak = j[0] * (u[0] - j[0] * force) + j[1] * (u[1] - j[1] * force);
        assert!(leak.abs() < 1e-6, "{leak}");
    }

    #[test]
    fn derived_gains_scale_by_the_task_and_the_joint_inertia() {
        let s = FeedbackScale { omega: 20.0, omega_exact: 30.0, inertia: vec![2.0, 0.5], task_inertia: vec![3.0] };
        let mut c = TaskPdConfig::default();
        let set = TaskPd::derive_feedback(&mut c, &s, &|_| false);
        assert_eq!(set, ["kp", "kd", "null_kp", "null_kd"]);
        assert_eq!((c.kp.clone(), c.kd.clone()), (vec![1200.0], vec![120.0]));
        assert_eq!((c.null_kp.clone(), c.null_kd.clone()), (vec![8.0, 2.0], vec![8.0, 2.0]));
    }
}
