//! Baseline: computed torque with an exact model, the ideal reference.
//!
//! ```text
//! τ = M(q) (q̈_d + Kd ė + Kp e) + b(q, q̇)
//! ```
//!
//! with `M` and `b = C q̇ + g` from an [`ArmDynamics`] (for MuJoCo arms: MuJoCo's own mass matrix and bias
//! forces of the same model), and `q̈_d` by central differences of the sampled `q̇_d`.

use serde::{Deserialize, Serialize};

use crate::controller::Controller;
use crate::error::{ConfigError, CoreError};
use crate::ilnn::broadcast;
use crate::plant::ArmDynamics;
use crate::reference::Reference;

/// Computed-torque settings (`[baselines.ct]`): the outer-loop gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComputedTorqueConfig {
    /// `Kp` per joint, 1/s². Default `[400]`.
    pub kp: Vec<f64>,
    /// `Kd` per joint, 1/s. Default `[40]`.
    pub kd: Vec<f64>,
}

impl Default for ComputedTorqueConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0] }
    }
}

impl ComputedTorqueConfig {
    /// The validated `(Kp, Kd)` for `dof` joints.
    pub fn gains(&self, dof: usize) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
        let pos = |key: &str, v: &[f64]| -> Result<Vec<f64>, ConfigError> {
            let g = broadcast(key, v, dof)?;
            if g.iter().any(|x| *x < 0.0) { Err(ConfigError::new(key, "must be ≥ 0")) } else { Ok(g) }
        };
        Ok((pos("baselines.ct.kp", &self.kp)?, pos("baselines.ct.kd", &self.kd)?))
    }
}

/// Computed torque.
pub struct ComputedTorque {
    model: Box<dyn ArmDynamics + Send>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    reference: Reference,
    m: Vec<f64>,
    b: Vec<f64>,
    a: Vec<f64>,
    qdd: Vec<f64>,
}

impl ComputedTorque {
    /// Validate and build around a dynamics model of the plant.
    pub fn new(
        cfg: &ComputedTorqueConfig,
        reference: &Reference,
        model: Box<dyn ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        let dof = reference.dof;
        if model.dof() != dof {
            return Err(CoreError::Dimension(format!("the model has {} joints, the reference {dof}", model.dof())));
        }
        let (kp, kd) = cfg.gains(dof)?;
        Ok(Self {
            model,
            kp,
            kd,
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
        let dof = self.reference.dof;
        let (q, v) = (&x[..dof], &x[dof..2 * dof]);
        self.reference.qdd_at(k, &mut self.qdd);
        for j in 0..dof {
            let e = self.reference.q_at(k)[j] - q[j];
            let ed = self.reference.qd_at(k)[j] - v[j];
            self.a[j] = self.qdd[j] + self.kd[j] * ed + self.kp[j] * e;
        }
        self.model.dynamics(q, v, &mut self.m, &mut self.b);
        for (r, ur) in u.iter_mut().enumerate() {
            *ur = self.b[r] + (0..dof).map(|c| self.m[r * dof + c] * self.a[c]).sum::<f64>();
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::{TwoLinkArm, TwoLinkParams};

    #[test]
    fn one_step_by_hand() {
        let r = Reference {
            period: 0.1,
            dof: 2,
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
