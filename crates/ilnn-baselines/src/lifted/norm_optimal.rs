//! Baseline: norm-optimal ILC (Amann, Owens and Rogers 1996) on the lifted trial, with PD feedback.
//!
//! ```text
//! u_ff(i+1) = u_ff(i) + (GᵀQG + R)⁻¹ GᵀQ e_i
//! ```
//!
//! with `G` the lifted map from feedforward to joint positions of the PD loop linearised along trial `i`
//! (the exact model's one-period linearisations, as `NonlinearILCProblem` of IterativeLearningControl2.jl
//! linearises about the last trial), solved by a square-root Riccati sweep in `O(N)` ([`TrialModel::norm_optimal`]), sound for any `R > 0`.
//! Each trial minimises `|e_{i+1}|²_Q + |u_ff(i+1) − u_ff(i)|²_R` on that model: a mode of `G` with gain `σ`
//! shrinks by `r / (q σ² + r)` per trial.

use serde::{Deserialize, Serialize};

use super::lifted_ilc::{LiftedIlc, LiftedStep};
use crate::common::{derive, derive_pd, pd_text};
use crate::lifted::trial_model::TrialModel;
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// `ρ` of the derived input weight `r = ρ q / K_p²`: at low frequencies the PD loop's lifted gain is
/// `σ ≈ 1/K_p`, so a slow mode of the error shrinks by `ρ / (1 + ρ)` per trial.
pub const NORM_OPTIMAL_RHO: f64 = 1e-2;

/// Norm-optimal ILC settings (`[baselines.noilc]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NormOptimalConfig {
    /// Feedback `K_p` per joint (or one broadcast), N·m/rad. Default `[400]`; in an experiment, derived
    /// unless given (`ω² M̄`, as PD's).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// Feedback `K_d` per joint, N·m·s/rad. Default `[40]`; derived unless given (`2ω M̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
    /// `Q`: weight of each joint's position error, 1/rad². Default `[1]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub q: Vec<f64>,
    /// `R`: weight of each joint's feedforward change, 1/(N·m)², > 0. Default `[6.25e-8]` (`ρ q / K_p²` of the
    /// default gains); in an experiment, derived unless given (`ρ q / K_p²`, with `rho`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub r: Vec<f64>,
    /// `ρ` of the derived `R = ρ Q / K_p²`, > 0: a slow mode of the error shrinks by `ρ / (1 + ρ)` per trial, and
    /// as `ρ → 0` the step tends to inversion ILC's `G⁻¹ e`. Default [`NORM_OPTIMAL_RHO`] (0.01). Used where `R` is
    /// derived (in an experiment, unless `r` is given); a controller built from its settings alone takes `r` as
    /// given.
    pub rho: f64,
}

impl Default for NormOptimalConfig {
    fn default() -> Self {
        Self {
            kp: vec![400.0],
            kd: vec![40.0],
            q: vec![1.0],
            r: vec![NORM_OPTIMAL_RHO / (400.0 * 400.0)],
            rho: NORM_OPTIMAL_RHO,
        }
    }
}

/// Checked norm-optimal ILC settings: one value per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct NormOptimalSettings {
    /// `K_p`, N·m/rad.
    pub kp: Vec<f64>,
    /// `K_d`, N·m·s/rad.
    pub kd: Vec<f64>,
    /// `Q`, 1/rad².
    pub q: Vec<f64>,
    /// `R`, 1/(N·m)².
    pub r: Vec<f64>,
}

impl NormOptimalConfig {
    /// Config → checked settings for `dof` joints.
    pub fn check(&self, dof: usize) -> Result<NormOptimalSettings, ConfigError> {
        let gain = |key: &str, v: &[f64], sign| per_coordinate(&format!("baselines.noilc.{key}"), v, dof, sign);
        if !(self.rho.is_finite() && self.rho > 0.0) {
            return Err(ConfigError::new("baselines.noilc.rho", "must be a positive number (ρ of R = ρ Q / K_p²)"));
        }
        Ok(NormOptimalSettings {
            kp: gain("kp", &self.kp, Sign::NonNegative)?,
            kd: gain("kd", &self.kd, Sign::NonNegative)?,
            q: gain("q", &self.q, Sign::NonNegative)?,
            r: gain("r", &self.r, Sign::Positive)?,
        })
    }
}

/// Norm-optimal ILC with PD feedback.
///
/// ```
/// use ilnn_baselines::{NormOptimalConfig, NormOptimalIlc};
/// use ilnn_core::{Plant, ReferenceSpec, Runner, TrialOptions, TwoLinkArm, TwoLinkParams};
/// let arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
/// let spec = ReferenceSpec::RestToRest { duration: 0.5, start: vec![0.0, 0.0], goal: vec![0.5, -0.4] };
/// let r = spec.build(arm.sample_period(), std::path::Path::new(".")).unwrap();
/// let mut ilc = NormOptimalIlc::new(&NormOptimalConfig::default(), &r, Box::new(arm.clone())).unwrap();
/// let (mut plant, mut runner) = (arm, Runner::new(4, 2));
/// let mut x0 = [0.0; 4];
/// r.state_at(0, &mut x0);
/// let opts = |trial| TrialOptions { trial, horizon: r.intervals(), bound: None, divergence_limit: 10.0, trace: false };
/// let first = runner.run_trial(&mut plant, &mut ilc, &r, &x0, opts(0)).unwrap().summary.max_abs_error;
/// let second = runner.run_trial(&mut plant, &mut ilc, &r, &x0, opts(1)).unwrap().summary.max_abs_error;
/// assert!(second < 0.1 * first, "{first:e} → {second:e}");
/// ```
pub type NormOptimalIlc = LiftedIlc<NormOptimalSettings>;

impl NormOptimalIlc {
    /// Check `cfg` and build around the exact model (one that steps).
    pub fn new(
        cfg: &NormOptimalConfig,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        Self::from_step(cfg.check(reference.tracked)?, reference, model)
    }
}

impl LiftedStep for NormOptimalSettings {
    const NAME: &'static str = "noilc";
    fn feedback(&self) -> (Vec<f64>, Vec<f64>) {
        (self.kp.clone(), self.kd.clone())
    }
    /// `u_ff += (GᵀQG + R)⁻¹ GᵀQ e` by the Riccati sweep.
    fn update(&self, uff: &mut [f64], e: &[f64], model: &TrialModel) -> Result<(), CoreError> {
        let du = model.norm_optimal(&self.q, &self.r, e)?;
        uff.iter_mut().zip(du).for_each(|(u, d)| *u += d);
        Ok(())
    }
}

impl Baseline for NormOptimalIlc {
    const NAME: &'static str = <NormOptimalSettings as LiftedStep>::NAME;
    const SUMMARY: &'static str = "norm-optimal ILC on the lifted trial, linearised along the last one (Riccati sweep)";
    type Config = NormOptimalConfig;
    type Settings = NormOptimalSettings;
    fn check(config: &NormOptimalConfig, reference: &Reference) -> Result<NormOptimalSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(settings: NormOptimalSettings, reference: &Reference, model: ExactModel<'_>) -> Result<Self, CoreError> {
        Self::from_step(settings, reference, model()?)
    }
    /// `K_p = ω² M̄`, `K_d = 2ω M̄` (PD's); `R = ρ Q / K_p²` per joint (`rho`; a bad one is refused by `check`).
    fn derive_feedback(
        c: &mut NormOptimalConfig,
        s: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> Vec<&'static str> {
        let mut set = derive_pd(&mut c.kp, &mut c.kd, s, given);
        let q = per_coordinate("", &c.q, s.inertia.len(), Sign::Any).unwrap_or_else(|_| vec![1.0; s.inertia.len()]);
        let kp = per_coordinate("", &c.kp, s.inertia.len(), Sign::Any).unwrap_or_else(|_| s.stiffness());
        let rho = if c.rho.is_finite() && c.rho > 0.0 { c.rho } else { NORM_OPTIMAL_RHO };
        let r = q.iter().zip(&kp).map(|(q, k)| rho * q / (k * k).max(f64::MIN_POSITIVE)).collect();
        derive("r", &mut c.r, r, given, &mut set);
        set
    }
    fn describe_feedback(c: &NormOptimalConfig) -> String {
        pd_text(&c.kp, &c.kd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derived_input_weight_follows_the_feedback_stiffness() {
        let s = FeedbackScale { omega: 10.0, omega_exact: 20.0, inertia: vec![2.0, 0.5], task_inertia: vec![2.0, 0.5] };
        let mut c = NormOptimalConfig::default();
        let set = NormOptimalIlc::derive_feedback(&mut c, &s, &|_| false);
        assert_eq!(set, ["kp", "kd", "r"]);
        // K_p = ω² M̄ = [200, 50]; R = 0.01 / K_p².
        assert_eq!(c.kp, [200.0, 50.0]);
        assert!((c.r[0] - 0.01 / 40_000.0).abs() < 1e-18 && (c.r[1] - 0.01 / 2_500.0).abs() < 1e-18);
        let e = NormOptimalConfig { r: vec![0.0], ..c.clone() }.check(2).unwrap_err();
        assert_eq!(e.key, "baselines.noilc.r");
        // ρ sets the derived R: 1e-8 of the default's at ρ = 1e-10.
        let mut small = NormOptimalConfig { rho: 1e-10, ..NormOptimalConfig::default() };
        NormOptimalIlc::derive_feedback(&mut small, &s, &|_| false);
        assert!((small.r[0] / c.r[0] - 1e-8).abs() < 1e-20 && (small.r[1] / c.r[1] - 1e-8).abs() < 1e-20);
        for rho in [0.0, -1.0, f64::NAN] {
            let e = NormOptimalConfig { rho, ..NormOptimalConfig::default() }.check(2).unwrap_err();
            assert_eq!(e.key, "baselines.noilc.rho");
        }
    }
}
