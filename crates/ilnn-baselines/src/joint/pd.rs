//! Baseline: PD feedback, `τ = K_p e + K_d ė` with `e = q_des − q` (no model, no learning).

use serde::{Deserialize, Serialize};

use crate::common::{derive_pd, joint_errors, pd_text};
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner};
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// PD settings (`[baselines.pd]`): `τ = Kp e + Kd ė`, `e = q_des − q`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdConfig {
    /// `Kp` per joint (or one broadcast), N·m/rad. Default `[400]`; in an experiment, derived from the
    /// model and the sample period unless given (`ω² M̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// `Kd` per joint (or one broadcast), N·m·s/rad. Default `[40]`; in an experiment, derived unless given
    /// (`2ω M̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
}

impl Default for PdConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0] }
    }
}

/// Checked PD settings: one gain per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct PdSettings {
    /// `Kp_j`, N·m/rad.
    pub kp: Vec<f64>,
    /// `Kd_j`, N·m·s/rad.
    pub kd: Vec<f64>,
}

impl PdConfig {
    /// Config → checked settings for `dof` joints.
    pub fn check(&self, dof: usize) -> Result<PdSettings, ConfigError> {
        Ok(PdSettings {
            kp: per_coordinate("baselines.pd.kp", &self.kp, dof, Sign::NonNegative)?,
            kd: per_coordinate("baselines.pd.kd", &self.kd, dof, Sign::NonNegative)?,
        })
    }
}

/// PD feedback.
///
/// ```
/// use ilnn_baselines::{Pd, PdConfig};
/// use ilnn_core::{Controller, Reference};
/// let r = Reference::from_positions(0.01, 1, vec![0.0, 0.1, 0.2]).unwrap();
/// let mut pd = Pd::new(&PdConfig { kp: vec![100.0], kd: vec![0.0] }, &r).unwrap();
/// let mut u = [0.0];
/// pd.control(1, &[0.05, 0.0], &mut u).unwrap(); // e = 0.1 − 0.05
/// assert!((u[0] - 5.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct Pd {
    s: PdSettings,
    reference: Reference,
}

impl Pd {
    /// Check `cfg` and build.
    pub fn new(cfg: &PdConfig, reference: &Reference) -> Result<Self, CoreError> {
        Ok(Self::from_settings(cfg.check(reference.tracked)?, reference))
    }

    /// Build from checked settings.
    pub fn from_settings(settings: PdSettings, reference: &Reference) -> Self {
        Self { s: settings, reference: reference.clone() }
    }
}

impl Controller for Pd {
    fn name(&self) -> &str {
        "pd"
    }
    /// `τ_j = Kp_j e_j + Kd_j ė_j`.
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        for (j, uj) in u.iter_mut().enumerate() {
            let (e, ed) = joint_errors(&self.reference, k, x, j);
            *uj = self.s.kp[j] * e + self.s.kd[j] * ed;
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

impl Learner for Pd {
    type State = ();
    fn learned_state(&self) -> Option<()> {
        None
    }
    fn restore_state(&mut self, _: ()) -> Result<(), CoreError> {
        Ok(())
    }
}

impl Baseline for Pd {
    const NAME: &'static str = "pd";
    const SUMMARY: &'static str = "PD feedback";
    type Config = PdConfig;
    type Settings = PdSettings;
    fn check(config: &PdConfig, reference: &Reference) -> Result<PdSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(settings: PdSettings, reference: &Reference, _: ExactModel<'_>) -> Result<Self, CoreError> {
        Ok(Self::from_settings(settings, reference))
    }
    /// `K_p = ω² M̄`, `K_d = 2ω M̄`.
    fn derive_feedback(c: &mut PdConfig, s: &FeedbackScale, given: &dyn Fn(&str) -> bool) -> Vec<&'static str> {
        derive_pd(&mut c.kp, &mut c.kd, s, given)
    }
    fn describe_feedback(c: &PdConfig) -> String {
        pd_text(&c.kp, &c.kd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::two_sample_reference as reference;

    #[test]
    fn pd_step_by_hand() {
        let mut c = Pd::new(&PdConfig { kp: vec![10.0, 20.0], kd: vec![1.0] }, &reference()).unwrap();
        let mut u = [0.0; 2];
        c.control(0, &[0.0, 0.1, 0.5, 1.0], &mut u).unwrap();
        // τ1 = 10·0.1 + 1·(1 − 0.5) = 1.5; τ2 = 20·0.1 + 1·(2 − 1) = 3.
        assert!((u[0] - 1.5).abs() < 1e-12 && (u[1] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn derived_gains_keep_the_given_ones() {
        let s = FeedbackScale { omega: 10.0, omega_exact: 20.0, inertia: vec![2.0, 0.5], task_inertia: vec![2.0, 0.5] };
        let mut c = PdConfig { kp: vec![7.0], kd: vec![40.0] };
        let set = Pd::derive_feedback(&mut c, &s, &|k| k == "kp");
        assert_eq!(set, ["kd"]);
        assert_eq!(c.kp, [7.0]);
        assert_eq!(c.kd, [40.0, 10.0], "2ω M̄ = 2·10·[2, 0.5]");
        let e = PdConfig { kp: vec![1.0, -1.0], ..c }.check(2).unwrap_err();
        assert_eq!(e.key, "baselines.pd.kp");
    }
}
