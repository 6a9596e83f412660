//! Baseline: computed torque with an exact model, the ideal reference.
//!
//! ```text
//! τ = M(q) (q̈_d + Kd ė + Kp e) + b(q, q̇)
//! ```
//!
//! with `M` and `b = C q̇ + g` from an [`ArmDynamics`] (for MuJoCo arms: MuJoCo's own mass matrix and bias
//! forces of the same model), and `q̈_d` by central differences of the sampled `q̇_d`.

use serde::{Deserialize, Serialize};

use crate::common::{derive, gains_text};
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::plant::ArmDynamics;
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner};
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// Computed-torque settings (`[baselines.ct]`): the outer-loop gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComputedTorqueConfig {
    /// `Kp` per joint, 1/s². Default `[400]`; in an experiment, derived unless given (`ω_e²`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// `Kd` per joint, 1/s. Default `[40]`; in an experiment, derived unless given (`2ω_e`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
}

impl Default for ComputedTorqueConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0] }
    }
}

/// Checked computed-torque settings: one gain pair per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct ComputedTorqueSettings {
    /// `Kp_j`, 1/s².
    pub kp: Vec<f64>,
    /// `Kd_j`, 1/s.
    pub kd: Vec<f64>,
}

impl ComputedTorqueConfig {
    /// Config → checked settings for `dof` joints.
    pub fn check(&self, dof: usize) -> Result<ComputedTorqueSettings, ConfigError> {
        Ok(ComputedTorqueSettings {
            kp: per_coordinate("baselines.ct.kp", &self.kp, dof, Sign::NonNegative)?,
            kd: per_coordinate("baselines.ct.kd", &self.kd, dof, Sign::NonNegative)?,
        })
    }
}

/// Computed torque.
///
/// ```
/// use ilnn_baselines::{ComputedTorque, ComputedTorqueConfig};
/// use ilnn_core::{ArmDynamics, Controller, Reference, TwoLinkArm, TwoLinkParams};
/// let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
/// let r = Reference::from_positions(0.01, 2, vec![0.0; 6]).unwrap(); // hold q = 0
/// let mut ct = ComputedTorque::new(&ComputedTorqueConfig::default(), &r, Box::new(arm.clone())).unwrap();
/// let mut u = [0.0; 2];
/// ct.control(0, &[0.0; 4], &mut u).unwrap(); // on the reference: τ = b(q, q̇), gravity only
/// let (mut m, mut b) = ([0.0; 4], [0.0; 2]);
/// let mut model = arm;
/// model.dynamics(&[0.0; 2], &[0.0; 2], &mut m, &mut b);
/// assert!((u[0] - b[0]).abs() < 1e-12 && (u[1] - b[1]).abs() < 1e-12);
/// ```
pub struct ComputedTorque {
    model: Box<dyn ArmDynamics + Send>,
    s: ComputedTorqueSettings,
    reference: Reference,
    m: Vec<f64>,
    b: Vec<f64>,
    a: Vec<f64>,
    qdd: Vec<f64>,
}

impl ComputedTorque {
    /// Check `cfg` and build around a dynamics model of the plant.
    pub fn new(
        cfg: &ComputedTorqueConfig,
        reference: &Reference,
        model: Box<dyn ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        Self::from_settings(cfg.check(reference.tracked)?, reference, model)
    }

    /// Build from checked settings around a dynamics model of the plant (of the reference's joint count).
    pub fn from_settings(
        settings: ComputedTorqueSettings,
        reference: &Reference,
        model: Box<dyn ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        let dof = reference.tracked;
        if model.dof() != dof {
            return Err(CoreError::Dimension(format!("the model has {} joints, the reference {dof}", model.dof())));
        }
        Ok(Self {
            model,
            s: settings,
            reference: reference.clone(),
            m: vec![0.0; dof * dof],
            b: vec![0.0; dof],
            a: vec![0.0; dof],
            qdd: vec![0.0; dof],
        })
    }
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        "ct"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let dof = self.reference.tracked;
        let (q, qd) = (&x[..dof], &x[dof..2 * dof]);
        self.reference.qdd_at(k, &mut self.qdd);
        for j in 0..dof {
            let e = self.reference.q_at(k)[j] - q[j];
            let ed = self.reference.qd_at(k)[j] - qd[j];
            self.a[j] = self.qdd[j] + self.s.kd[j] * ed + self.s.kp[j] * e;
        }
        self.model.dynamics(q, qd, &mut self.m, &mut self.b);
        for (j, uj) in u.iter_mut().enumerate() {
            *uj = self.b[j] + (0..dof).map(|c| self.m[j * dof + c] * self.a[c]).sum::<f64>();
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

impl Learner for ComputedTorque {
    type State = ();
    fn learned_state(&self) -> Option<()> {
        None
    }
    fn restore_state(&mut self, _: ()) -> Result<(), CoreError> {
        Ok(())
    }
}

impl Baseline for ComputedTorque {
    const NAME: &'static str = "ct";
    const SUMMARY: &'static str = "computed torque with the simulator's exact model";
    type Config = ComputedTorqueConfig;
    type Settings = ComputedTorqueSettings;
    fn check(config: &ComputedTorqueConfig, reference: &Reference) -> Result<ComputedTorqueSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(
        settings: ComputedTorqueSettings,
        reference: &Reference,
        model: ExactModel<'_>,
    ) -> Result<Self, CoreError> {
        Self::from_settings(settings, reference, model()?)
    }
    /// `K_p = ω_e²`, `K_d = 2ω_e` (the loop is `ë = −K_d ė − K_p e` through the exact model).
    fn derive_feedback(
        c: &mut ComputedTorqueConfig,
        s: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> Vec<&'static str> {
        let mut set = Vec::new();
        derive("kp", &mut c.kp, vec![s.omega_exact * s.omega_exact], given, &mut set);
        derive("kd", &mut c.kd, vec![2.0 * s.omega_exact], given, &mut set);
        set
    }
    fn describe_feedback(c: &ComputedTorqueConfig) -> String {
        format!("{} {} (1/s², 1/s)", gains_text("kp", &c.kp), gains_text("kd", &c.kd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ilnn_core::plants::analytic::{TwoLinkArm, TwoLinkParams};

    #[test]
    fn one_step_by_hand() {
        let r = Reference {
            period: 0.1,
            tracked: 2,
            q: vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            qd: vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0],
        };
        let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        let cfg = ComputedTorqueConfig { kp: vec![100.0], kd: vec![10.0] };
        let mut c = ComputedTorque::new(&cfg, &r, Box::new(arm.clone())).unwrap();
        let mut u = [0.0; 2];
        // At k = 1, x = [q; q̇] = [0.1, 0, 0.5, 0]: q̈_d = (2 − 0)/0.2 = [10, 0], e = [−0.1, 0], ė = [0.5, 0],
        // a = [10 + 5 − 10, 0] = [5, 0]; τ = M(q) a + b(q, q̇).
        let x = [0.1, 0.0, 0.5, 0.0];
        c.control(1, &x, &mut u).unwrap();
        let m = arm.mass(&x[..2]);
        let b = arm.bias(&x[..2], &x[2..]);
        assert!((u[0] - (m[0] * 5.0 + b[0])).abs() < 1e-9 && (u[1] - (m[2] * 5.0 + b[1])).abs() < 1e-9);
    }
}
