//! Baseline: gradient ILC (the steepest descent of `|e|²_Q` on the lifted trial, IterativeLearningControl2.jl's
//! `GradientILC`), with PD feedback.
//!
//! ```text
//! u_ff(i+1) = u_ff(i) + β GᵀQ e_i,      β = step / (max Q · σ_max(G)²)
//! ```
//!
//! with `G` the PD loop linearised along trial `i` ([`TrialModel`]): `Gᵀ` is its adjoint, a backward sweep,
//! and `σ_max(G)²` comes from at most [`GRADIENT_POWER_ITERATIONS`] power iterations on `GᵀG`. A mode with
//! gain `σ` shrinks by `1 − β q σ²` per trial: `0 < step < 2` converges on the model, the slow modes last.

use serde::{Deserialize, Serialize};

use super::lifted_ilc::{LiftedIlc, LiftedStep};
use crate::common::{derive_pd, pd_text};
use crate::lifted::trial_model::TrialModel;
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// Power iterations for `σ_max(G)²` per trial.
pub const GRADIENT_POWER_ITERATIONS: usize = 50;

/// Gradient ILC settings (`[baselines.gradient_ilc]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GradientIlcConfig {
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
    /// The step as a fraction of `1 / (max Q σ_max(G)²)`, in `(0, 2)`. Default `1`.
    pub step: f64,
}

impl Default for GradientIlcConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], q: vec![1.0], step: 1.0 }
    }
}

/// Checked gradient ILC settings.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientIlcSettings {
    /// `K_p`, N·m/rad.
    pub kp: Vec<f64>,
    /// `K_d`, N·m·s/rad.
    pub kd: Vec<f64>,
    /// `Q`, 1/rad².
    pub q: Vec<f64>,
    /// The step fraction.
    pub step: f64,
}

impl GradientIlcConfig {
    /// Config → checked settings for `dof` joints.
    pub fn check(&self, dof: usize) -> Result<GradientIlcSettings, ConfigError> {
        let gain =
            |key: &str, v: &[f64]| per_coordinate(&format!("baselines.gradient_ilc.{key}"), v, dof, Sign::NonNegative);
        if !(self.step > 0.0 && self.step < 2.0) {
            return Err(ConfigError::new("baselines.gradient_ilc.step", "must be in (0, 2) (2 and above diverge)"));
        }
        Ok(GradientIlcSettings {
            kp: gain("kp", &self.kp)?,
            kd: gain("kd", &self.kd)?,
            q: gain("q", &self.q)?,
            step: self.step,
        })
    }
}

/// Gradient ILC with PD feedback.
pub type GradientIlc = LiftedIlc<GradientIlcSettings>;

impl GradientIlc {
    /// Check `cfg` and build around the exact model (one that steps).
    pub fn new(
        cfg: &GradientIlcConfig,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        Self::from_step(cfg.check(reference.tracked)?, reference, model)
    }
}

impl LiftedStep for GradientIlcSettings {
    const NAME: &'static str = "gradient-ilc";
    fn feedback(&self) -> (Vec<f64>, Vec<f64>) {
        (self.kp.clone(), self.kd.clone())
    }
    /// `u_ff += β GᵀQ e` by the adjoint sweep.
    fn update(&self, uff: &mut [f64], e: &[f64], model: &TrialModel) -> Result<(), CoreError> {
        let p = self.q.len();
        let qe: Vec<f64> = e.iter().enumerate().map(|(i, v)| v * self.q[i % p]).collect();
        let q_max = self.q.iter().copied().fold(0.0, f64::max);
        let sigma2 = model.gain_squared(GRADIENT_POWER_ITERATIONS);
        if !(sigma2 > 0.0 && q_max > 0.0) {
            return Ok(());
        }
        let beta = self.step / (q_max * sigma2);
        uff.iter_mut().zip(model.adjoint(&qe)).for_each(|(u, g)| *u += beta * g);
        Ok(())
    }
}

impl Baseline for GradientIlc {
    const NAME: &'static str = <GradientIlcSettings as LiftedStep>::NAME;
    const SUMMARY: &'static str = "gradient ILC: steepest descent on the lifted trial, linearised along the last one";
    type Config = GradientIlcConfig;
    type Settings = GradientIlcSettings;
    fn check(config: &GradientIlcConfig, reference: &Reference) -> Result<GradientIlcSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(settings: GradientIlcSettings, reference: &Reference, model: ExactModel<'_>) -> Result<Self, CoreError> {
        Self::from_step(settings, reference, model()?)
    }
    /// `K_p = ω² M̄`, `K_d = 2ω M̄` (PD's).
    fn derive_feedback(
        c: &mut GradientIlcConfig,
        s: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> Vec<&'static str> {
        derive_pd(&mut c.kp, &mut c.kd, s, given)
    }
    fn describe_feedback(c: &GradientIlcConfig) -> String {
        pd_text(&c.kp, &c.kd)
    }
}
