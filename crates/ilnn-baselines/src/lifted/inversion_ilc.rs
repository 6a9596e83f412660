//! Baseline: Q-filtered model-inversion ILC (Bristow, Tharayil and Alleyne 2006), with PD feedback.
//!
//! ```text
//! u_ff(i+1) = Q[ u_ff(i) + γ L e_i ],      L = G⁻¹
//! ```
//!
//! with `G` the PD loop linearised along trial `i` ([`TrialModel`]), inverted by forward substitution in
//! `O(N)` ([`TrialModel::invert`]: each `C B_k` is invertible, a torque moves its joint within a period),
//! and `Q` a zero-phase low-pass over the samples (first order, forward then backward, cut-off `q_cutoff`).
//! The sampled arm's inverse rings at the Nyquist frequency (the sampling zero near −1); `Q` keeps the
//! update below its cut-off, where the inverse is accurate, and the error above it is left to the feedback.

use serde::{Deserialize, Serialize};

use super::lifted_ilc::{LiftedIlc, LiftedStep};
use crate::common::filtfilt;
use crate::common::{derive_pd, pd_text};
use crate::lifted::trial_model::TrialModel;
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// Q-filtered inversion ILC settings (`[baselines.inversion_ilc]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InversionIlcConfig {
    /// Feedback `K_p` per joint (or one broadcast), N·m/rad. Default `[400]`; in an experiment, derived
    /// unless given (`ω² M̄`, as PD's).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// Feedback `K_d` per joint, N·m·s/rad. Default `[40]`; derived unless given (`2ω M̄`).
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
    /// `γ`, the fraction of the inverse applied, in `(0, 1]`. Default `1`.
    pub gain: f64,
    /// Cut-off of the zero-phase Q filter, Hz. Default `20`; in an experiment, derived unless given (the
    /// feedback bandwidth `ω / 2π`).
    pub q_cutoff: f64,
}

impl Default for InversionIlcConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], gain: 1.0, q_cutoff: 20.0 }
    }
}

/// Checked inversion ILC settings.
#[derive(Debug, Clone, PartialEq)]
pub struct InversionIlcSettings {
    /// `K_p`, N·m/rad.
    pub kp: Vec<f64>,
    /// `K_d`, N·m·s/rad.
    pub kd: Vec<f64>,
    /// `γ`.
    pub gain: f64,
    /// `exp(−2π f_c T)` of the Q filter.
    pub q_pole: f64,
}

impl InversionIlcConfig {
    /// Config → checked settings for `dof` joints at sample period `period` (s).
    pub fn check(&self, dof: usize, period: f64) -> Result<InversionIlcSettings, ConfigError> {
        let gain =
            |key: &str, v: &[f64]| per_coordinate(&format!("baselines.inversion_ilc.{key}"), v, dof, Sign::NonNegative);
        if !(self.gain > 0.0 && self.gain <= 1.0) {
            return Err(ConfigError::new("baselines.inversion_ilc.gain", "must be in (0, 1]"));
        }
        if !(self.q_cutoff.is_finite() && self.q_cutoff > 0.0) {
            return Err(ConfigError::new("baselines.inversion_ilc.q_cutoff", "must be a positive frequency in Hz"));
        }
        Ok(InversionIlcSettings {
            kp: gain("kp", &self.kp)?,
            kd: gain("kd", &self.kd)?,
            gain: self.gain,
            q_pole: (-2.0 * std::f64::consts::PI * self.q_cutoff * period).exp(),
        })
    }
}

/// Q-filtered inversion ILC with PD feedback.
pub type InversionIlc = LiftedIlc<InversionIlcSettings>;

impl InversionIlc {
    /// Check `cfg` and build around the exact model (one that steps).
    pub fn new(
        cfg: &InversionIlcConfig,
        reference: &Reference,
        model: Box<dyn ilnn_core::ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        Self::from_step(cfg.check(reference.tracked, reference.period)?, reference, model)
    }
}

impl LiftedStep for InversionIlcSettings {
    const NAME: &'static str = "inversion-ilc";
    fn feedback(&self) -> (Vec<f64>, Vec<f64>) {
        (self.kp.clone(), self.kd.clone())
    }
    /// `u_ff ← Q(u_ff + γ G⁻¹ e)` by forward substitution and the zero-phase filter.
    fn update(&self, uff: &mut [f64], e: &[f64], model: &TrialModel) -> Result<(), CoreError> {
        let du = model.invert(e).ok_or_else(|| {
            CoreError::State("inversion-ilc: the linearised trial cannot be inverted (a C B_k is singular)".into())
        })?;
        uff.iter_mut().zip(du).for_each(|(u, d)| *u += self.gain * d);
        filtfilt(uff, self.kp.len(), model.samples(), self.q_pole);
        Ok(())
    }
}

impl Baseline for InversionIlc {
    const NAME: &'static str = <InversionIlcSettings as LiftedStep>::NAME;
    const SUMMARY: &'static str = "Q-filtered model-inversion ILC, linearised along the last trial";
    type Config = InversionIlcConfig;
    type Settings = InversionIlcSettings;
    fn check(config: &InversionIlcConfig, reference: &Reference) -> Result<InversionIlcSettings, ConfigError> {
        config.check(reference.tracked, reference.period)
    }
    fn build(settings: InversionIlcSettings, reference: &Reference, model: ExactModel<'_>) -> Result<Self, CoreError> {
        Self::from_step(settings, reference, model()?)
    }
    /// `K_p = ω² M̄`, `K_d = 2ω M̄` (PD's); the Q filter at the feedback bandwidth, `ω / 2π` Hz.
    fn derive_feedback(
        c: &mut InversionIlcConfig,
        s: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> Vec<&'static str> {
        let mut set = derive_pd(&mut c.kp, &mut c.kd, s, given);
        if !given("q_cutoff") {
            c.q_cutoff = s.omega / (2.0 * std::f64::consts::PI);
            set.push("q_cutoff");
        }
        set
    }
    fn describe_feedback(c: &InversionIlcConfig) -> String {
        pd_text(&c.kp, &c.kd)
    }
}
