//! Baseline: operational-space control (Khatib 1987) with the exact model, the task-space counterpart of
//! computed torque (robosuite's `OSC_POSITION` controller is the form users know).
//!
//! ```text
//! F   = Λ(q) (ÿ_d + K_d ė + K_p e − J̇ q̇),          Λ = (J M⁻¹ Jᵀ)⁻¹,  e = y_d − y
//! τ_0 = M(q) (K_p⁰ (q_p − q) − K_d⁰ q̇)                (the posture, per joint)
//! τ   = Jᵀ F + (I − Jᵀ J̄ᵀ) τ_0 + b(q, q̇),            J̄ = M⁻¹ Jᵀ Λ
//! ```
//!
//! with `M`, `b` and `J`, `J̇ q̇` of the tracked frame from an [`ArmDynamics`](ilnn_core::ArmDynamics) (for MuJoCo arms the same
//! model's `mj_fullM`, `qfrc_bias`, `mj_jacSite`, `mj_jacDot`), and `ÿ_d` by central differences of the
//! sampled `ẏ_d`. Through the exact model the task obeys `ë + K_d ė + K_p e = 0`, and the dynamically
//! consistent projection keeps the posture torque out of the task. In joint space (`J = I`) it is
//! [`ComputedTorque`](crate::ComputedTorque).

use serde::{Deserialize, Serialize};

use super::task_frame::{NULL_SPACE_SEPARATION, TaskFrame, TaskSettings};
use crate::common::{derive, gains_text};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner};
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// Operational-space settings (`[baselines.osc]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OscConfig {
    /// `K_p` per tracked coordinate (or one broadcast), 1/s². Default `[400]`; in an experiment, derived
    /// unless given (`ω_e²`, as computed torque's).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// `K_d` per tracked coordinate, 1/s. Default `[40]`; in an experiment, derived unless given (`2ω_e`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
    /// `K_p⁰` of the null-space posture per joint (or one broadcast), 1/s² (it acts through `M`). Default
    /// `[4]`; in an experiment, derived unless given (`(ω_e / 10)²`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub null_kp: Vec<f64>,
    /// `K_d⁰` of the null-space posture per joint, 1/s. Default `[4]`; derived unless given (`2ω_e / 10`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub null_kd: Vec<f64>,
    /// The posture `q_p` held in the null space, rad per joint. Default `[]`: the posture at the start of
    /// each trial.
    pub posture: Vec<f64>,
}

impl Default for OscConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], null_kp: vec![4.0], null_kd: vec![4.0], posture: Vec::new() }
    }
}

/// Checked settings: [`TaskSettings`] in this baseline's units.
pub type OscSettings = TaskSettings;

impl OscConfig {
    /// Config → checked settings for `tracked` coordinates.
    pub fn check(&self, tracked: usize) -> Result<OscSettings, ConfigError> {
        let gains = [&self.kp[..], &self.kd, &self.null_kp, &self.null_kd];
        TaskSettings::check("osc", gains, &self.posture, tracked)
    }
}

/// Operational-space control.
///
/// ```
/// use ilnn_baselines::{Osc, OscConfig};
/// use ilnn_core::{ArmDynamics, Controller, Reference, TwoLinkArm, TwoLinkParams};
/// let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
/// let r = Reference::from_positions(0.01, 2, vec![0.0; 6]).unwrap(); // hold q = 0 (joint space: J = I)
/// let mut osc = Osc::new(&OscConfig::default(), &r, Box::new(arm.clone())).unwrap();
/// let mut u = [0.0; 2];
/// osc.control(0, &[0.0; 4], &mut u).unwrap(); // on the reference: τ = b(q, q̇), gravity only
/// let mut b = [0.0; 2];
/// arm.clone().bias_forces(&[0.0; 2], &[0.0; 2], &mut b);
/// assert!((u[0] - b[0]).abs() < 1e-12 && (u[1] - b[1]).abs() < 1e-12);
/// ```
pub struct Osc {
    frame: TaskFrame,
    s: OscSettings,
    reference: Reference,
    ydd: Vec<f64>,
    force: Vec<f64>,
    posture_torque: Vec<f64>,
    w: Vec<f64>,
}

impl Osc {
    /// Check `cfg` and build around a dynamics model of the plant.
    pub fn new(
        cfg: &OscConfig,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        Self::from_settings(cfg.check(reference.tracked)?, reference, model)
    }

    /// Build from checked settings around a dynamics model of the plant that tracks the reference's
    /// coordinates.
    pub fn from_settings(
        settings: OscSettings,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        let frame = TaskFrame::new(model, reference, &settings.posture, "baselines.osc.posture")?;
        let (n, m) = (frame.n, frame.m);
        let settings = settings.for_joints("osc", m)?;
        Ok(Self {
            frame,
            s: settings,
            reference: reference.clone(),
            ydd: vec![0.0; n],
            force: vec![0.0; n],
            posture_torque: vec![0.0; m],
            w: vec![0.0; n],
        })
    }
}

impl Controller for Osc {
    fn name(&self) -> &str {
        "osc"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let f = &mut self.frame;
        f.update(k, x, true);
        if !f.factor() {
            // M or Λ⁻¹ not positive definite (a non-finite state or a singular frame): the runner reports it.
            u.fill(f64::NAN);
            return Ok(());
        }
        self.reference.qdd_at(k, &mut self.ydd);
        let (y, yd) = (f.layout.tracked_positions(x), f.layout.tracked_rates(x));
        for r in 0..f.n {
            let e = self.reference.q_at(k)[r] - y[r];
            let ed = self.reference.qd_at(k)[r] - yd[r];
            self.force[r] = self.ydd[r] + self.s.kd[r] * ed + self.s.kp[r] * e - f.drift[r];
        }
        f.apply_lambda(&mut self.force);
        u.copy_from_slice(&f.bias);
        f.add_jt(&self.force, u);
        if f.redundant() {
            let (q, qd) = (f.layout.joint_positions(x), f.layout.joint_rates(x));
            let m = f.m;
            for (c, t) in self.posture_torque.iter_mut().enumerate() {
                *t = (0..m)
                    .map(|d| {
                        f.mass[c * m + d] * (self.s.null_kp[d] * (f.posture[d] - q[d]) - self.s.null_kd[d] * qd[d])
                    })
                    .sum();
            }
            // (I − Jᵀ J̄ᵀ) τ_0 = τ_0 − Jᵀ Λ J M⁻¹ τ_0.
            f.j_minv(&self.posture_torque, &mut self.w);
            f.apply_lambda(&mut self.w);
            self.w.iter_mut().for_each(|v| *v = -*v);
            f.add_jt(&self.w, u);
            u.iter_mut().zip(&self.posture_torque).for_each(|(a, b)| *a += b);
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

impl Learner for Osc {
    type State = ();
    fn learned_state(&self) -> Option<()> {
        None
    }
    fn restore_state(&mut self, _: ()) -> Result<(), CoreError> {
        Ok(())
    }
}

impl Baseline for Osc {
    const NAME: &'static str = "osc";
    const SUMMARY: &'static str = "operational-space control with the simulator's exact model (tracks task space)";
    const TASK_SPACE: bool = true;
    type Config = OscConfig;
    type Settings = OscSettings;
    fn check(config: &OscConfig, reference: &Reference) -> Result<OscSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(settings: OscSettings, reference: &Reference, model: ExactModel<'_>) -> Result<Self, CoreError> {
        Self::from_settings(settings, reference, model()?)
    }
    /// `K_p = ω_e²`, `K_d = 2ω_e` (the task loop `ë = −K_d ė − K_p e` through the exact model); the posture
    /// at `ω_e / 10`: `K_p⁰ = (ω_e/10)²`, `K_d⁰ = 2ω_e/10`.
    fn derive_feedback(c: &mut OscConfig, s: &FeedbackScale, given: &dyn Fn(&str) -> bool) -> Vec<&'static str> {
        let mut set = Vec::new();
        let w = s.omega_exact;
        let w0 = w / NULL_SPACE_SEPARATION;
        derive("kp", &mut c.kp, vec![w * w], given, &mut set);
        derive("kd", &mut c.kd, vec![2.0 * w], given, &mut set);
        derive("null_kp", &mut c.null_kp, vec![w0 * w0], given, &mut set);
        derive("null_kd", &mut c.null_kd, vec![2.0 * w0], given, &mut set);
        set
    }
    fn describe_feedback(c: &OscConfig) -> String {
        format!(
            "{} {} (1/s², 1/s) {} {} (1/s², 1/s)",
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
    use crate::joint::computed_torque::{ComputedTorque, ComputedTorqueConfig};
    use crate::task::task_frame::tests::TipX;
    use ilnn_core::plants::analytic::{TwoLinkArm, TwoLinkParams};
    use ilnn_core::problem::plant::ArmDynamics;

    #[test]
    fn in_joint_space_it_is_computed_torque() {
        let r = Reference { period: 0.1, tracked: 2, q: vec![0.0; 6], qd: vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0] };
        let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        let ct_cfg = ComputedTorqueConfig { kp: vec![100.0], kd: vec![10.0] };
        let mut ct = ComputedTorque::new(&ct_cfg, &r, Box::new(arm.clone())).unwrap();
        let cfg = OscConfig { kp: vec![100.0], kd: vec![10.0], ..Default::default() };
        let mut osc = Osc::new(&cfg, &r, Box::new(arm)).unwrap();
        let x = [0.1, -0.2, 0.5, 0.3];
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        ct.control(1, &x, &mut a).unwrap();
        osc.control(1, &x, &mut b).unwrap();
        assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9, "{a:?} vs {b:?}");
    }

    #[test]
    fn a_redundant_arm_gets_the_commanded_task_acceleration_and_the_posture_stays_out_of_the_task() {
        // Through the model itself, q̈ = M⁻¹ (τ − b): the tip's acceleration J q̈ + J̇ q̇ must be exactly
        // ÿ_d + K_d ė + K_p e, whatever the posture torque (which only moves the null space).
        let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        let r = Reference { period: 0.1, tracked: 1, q: vec![1.2, 1.3, 1.5], qd: vec![0.0, 1.0, 3.0] };
        let x = [1.25, 0.4, 0.3, -0.2, 0.6, -0.8]; // [y; ẏ; q; q̇]; y, ẏ as measured (need not match q)
        let cfg = OscConfig { kp: vec![50.0], kd: vec![7.0], null_kp: vec![30.0], null_kd: vec![5.0], posture: vec![] };
        let mut osc = Osc::new(&cfg, &r, Box::new(TipX(arm.clone()))).unwrap();
        // Posture from sample 0, then the law at sample 1 with the arm elsewhere.
        osc.control(0, &[1.0, 0.0, 0.9, 0.1, 0.0, 0.0], &mut [0.0; 2]).unwrap();
        let mut u = [0.0; 2];
        osc.control(1, &x, &mut u).unwrap();
        let (q, qd) = ([0.3, -0.2], [0.6, -0.8]);
        let (mm, bb) = (arm.mass(&q), arm.bias(&q, &qd));
        let det = mm[0] * mm[3] - mm[1] * mm[2];
        let (t0, t1) = (u[0] - bb[0], u[1] - bb[1]);
        let qdd = [(mm[3] * t0 - mm[1] * t1) / det, (-mm[2] * t0 + mm[0] * t1) / det];
        let mut tip = TipX(arm.clone());
        let (mut jac, mut drift) = ([0.0; 2], [0.0; 1]);
        tip.tracked_jacobian(&q, &qd, &mut jac, &mut drift);
        let ydd = jac[0] * qdd[0] + jac[1] * qdd[1] + drift[0];
        // ÿ_d(1) = (3 − 0) / 0.2 = 15; e = 1.3 − 1.25; ė = 1 − 0.4.
        let want = 15.0 + 7.0 * 0.6 + 50.0 * 0.05;
        assert!((ydd - want).abs() < 1e-9, "ÿ = {ydd}, commanded {want}");
        // Without the posture term the torque differs (it acts), yet the tip's acceleration is the same.
        let cfg0 = OscConfig { null_kp: vec![0.0], null_kd: vec![0.0], ..cfg };
        let mut bare = Osc::new(&cfg0, &r, Box::new(TipX(arm))).unwrap();
        let mut u0 = [0.0; 2];
        bare.control(1, &x, &mut u0).unwrap();
        assert!((u[0] - u0[0]).abs() > 1e-3, "the posture torque acts: {u:?} vs {u0:?}");
    }

    #[test]
    fn derived_gains_follow_the_exact_bandwidth() {
        let s = FeedbackScale { omega: 10.0, omega_exact: 30.0, inertia: vec![2.0], task_inertia: vec![3.0] };
        let mut c = OscConfig::default();
        let set = Osc::derive_feedback(&mut c, &s, &|k| k == "kd");
        assert_eq!(set, ["kp", "null_kp", "null_kd"]);
        // ω_e = 30: K_p = 900, K_d kept, the posture at 3 1/s: 9 and 6.
        assert_eq!((c.kp[0], c.kd[0], c.null_kp[0], c.null_kd[0]), (900.0, 40.0, 9.0, 6.0));
        let e = OscConfig { null_kd: vec![-1.0], ..c }.check(1).unwrap_err();
        assert_eq!(e.key, "baselines.osc.null_kd");
    }
}
