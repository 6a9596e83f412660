//! Baseline: model-free gradient ILC (Huo et al., "Model-free gradient iterative learning control for
//! non-linear systems"; IterativeLearningControl2.jl's `ModelFreeILC`), with PD feedback. It takes the
//! gradient step of [`crate::GradientIlc`] without a model: the adjoint `Gᵀ` is measured by one extra,
//! perturbed trial fed the time-reversed error.
//!
//! Each iteration is two trials. The main trial runs the feedforward `u_ff`; the probe trial runs
//! `u_ff + α 𝒯(Q e)`, with `e` the main trial's position errors and `𝒯` time reversal
//! (`(𝒯v)(k) = v(N − 1 − k)`). Its change of the positions `δq = G α 𝒯(Q e)`, reversed again, is the gradient:
//!
//! ```text
//! GᵀQ e ≈ 𝒯(q_probe − q_main) / α,        u_ff ← u_ff + β GᵀQ e
//! α = perturbation · min K_p / max Q,      β = step · (min K_p)² / max Q
//! ```
//!
//! `𝒯 G 𝒯 = Gᵀ` holds exactly for a loop that is time-invariant with a symmetric transfer matrix (one
//! joint; a linear mechanical system `M q̈ + D q̇ + K q = τ` with symmetric `M`, `D`, `K` and diagonal PD);
//! along an arm's moving trajectory it is the method's approximation. `1 / min K_p` stands for `σ_max(G)`:
//! it is the static gain of the critically damped PD loop `M̄ s² + 2ωM̄ s + ω²M̄`, whose gain is largest at
//! zero frequency, so `0 < step < 2` converges where that holds (the model-based `gradient-ilc` computes
//! `σ_max(G)` instead). `perturbation` bounds the probe's extra error relative to the main trial's. The
//! probe's trial counts as a trial: the learning curve shows both, and trials to a tolerance count both.

use serde::{Deserialize, Serialize};

use crate::common::{derive_pd, joint_errors, pd_text};
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner, restore_vector};
use ilnn_core::trial::log::TrialNotes;
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// How much a probe trial that stopped early (segmental training) shrinks the next probe's `α`.
pub const PROBE_SHRINK: f64 = 0.1;

/// Model-free ILC settings (`[baselines.model_free_ilc]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelFreeIlcConfig {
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
    /// The step as a fraction of `(min K_p)² / max Q`, in `(0, 2)`. Default `1`.
    pub step: f64,
    /// The probe's size: its extra error is at most about this fraction of the main trial's, in `(0, 1]`.
    /// Default `0.1`.
    pub perturbation: f64,
}

impl Default for ModelFreeIlcConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], q: vec![1.0], step: 1.0, perturbation: 0.1 }
    }
}

/// Checked model-free ILC settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelFreeIlcSettings {
    /// `K_p`, N·m/rad.
    pub kp: Vec<f64>,
    /// `K_d`, N·m·s/rad.
    pub kd: Vec<f64>,
    /// `Q`, 1/rad².
    pub q: Vec<f64>,
    /// The step fraction.
    pub step: f64,
    /// The probe's relative size.
    pub perturbation: f64,
}

impl ModelFreeIlcConfig {
    /// Config → checked settings for `dof` joints.
    pub fn check(&self, dof: usize) -> Result<ModelFreeIlcSettings, ConfigError> {
        let key = |k: &str| format!("baselines.model_free_ilc.{k}");
        let kp = per_coordinate(&key("kp"), &self.kp, dof, Sign::Positive)?;
        let kd = per_coordinate(&key("kd"), &self.kd, dof, Sign::NonNegative)?;
        let q = per_coordinate(&key("q"), &self.q, dof, Sign::NonNegative)?;
        if !(self.step > 0.0 && self.step < 2.0) {
            return Err(ConfigError::new(key("step"), "must be in (0, 2) (2 and above diverge)"));
        }
        if !(self.perturbation > 0.0 && self.perturbation <= 1.0) {
            return Err(ConfigError::new(key("perturbation"), "must be in (0, 1] (a fraction of the trial's error)"));
        }
        if !q.iter().any(|&v| v > 0.0) {
            return Err(ConfigError::new(key("q"), "must weigh at least one joint above 0"));
        }
        Ok(ModelFreeIlcSettings { kp, kd, q, step: self.step, perturbation: self.perturbation })
    }
}

/// The learned state of model-free ILC: its feedforward and, between a main trial and its probe, what the
/// probe needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFreeIlcState {
    /// `u_ff(k)`, sample-major `N × dof`, N·m.
    pub feedforward: Vec<f64>,
    /// The probe's extra input `α 𝒯(Q e)` and the main trial's positions `q(1 … N)` (each `N × dof`), when
    /// the next trial is a probe.
    pub pending_probe: Option<(Vec<f64>, Vec<f64>)>,
    /// The factor on `α` left by probes that stopped early (1 unless one did).
    pub probe_scale: f64,
}

/// Model-free gradient ILC with PD feedback.
pub struct ModelFreeIlc {
    reference: Reference,
    settings: ModelFreeIlcSettings,
    /// `u_ff`, `N × dof`.
    uff: Vec<f64>,
    /// The probe's input `α 𝒯(Q e)`, `N × dof`; applied when `probing`.
    probe: Vec<f64>,
    probing: bool,
    probe_scale: f64,
    /// The main trial's positions `q(1 … N)` and this trial's, each `N × dof`.
    main_q: Vec<f64>,
    this_q: Vec<f64>,
}

impl ModelFreeIlc {
    /// Check `cfg` and build with zero feedforward; the first trial is a main trial.
    pub fn new(cfg: &ModelFreeIlcConfig, reference: &Reference) -> Result<Self, CoreError> {
        Ok(Self::from_settings(cfg.check(reference.tracked)?, reference))
    }

    fn from_settings(settings: ModelFreeIlcSettings, reference: &Reference) -> Self {
        let size = reference.intervals() * reference.tracked;
        Self {
            reference: reference.clone(),
            settings,
            uff: vec![0.0; size],
            probe: vec![0.0; size],
            probing: false,
            probe_scale: 1.0,
            main_q: vec![0.0; size],
            this_q: vec![0.0; size],
        }
    }

    /// The learned feedforward, `N × dof`, N·m.
    pub fn feedforward(&self) -> &[f64] {
        &self.uff
    }

    /// Whether the next trial is a probe.
    pub fn probing(&self) -> bool {
        self.probing
    }

    /// `α = perturbation · min K_p / max Q` (times the shrink left by early-stopped probes), N·m·rad.
    pub fn alpha(&self) -> f64 {
        self.settings.perturbation * self.probe_scale * min(&self.settings.kp) / max(&self.settings.q)
    }

    /// `β = step · (min K_p)² / max Q`, N²·m²·rad.
    pub fn beta(&self) -> f64 {
        self.settings.step * min(&self.settings.kp).powi(2) / max(&self.settings.q)
    }

    /// After a whole main trial: the probe input `α 𝒯(Q e)`, `e(k) = q_d(k) − q(k)`, `k = 1 … N`.
    fn prepare_probe(&mut self) {
        let (dof, n) = (self.reference.tracked, self.reference.intervals());
        let alpha = self.alpha();
        for m in 0..n {
            // Input sample m carries the weighted error of output sample N − m.
            let k = n - m;
            for j in 0..dof {
                let e = self.reference.q_at(k)[j] - self.this_q[(k - 1) * dof + j];
                self.probe[m * dof + j] = alpha * self.settings.q[j] * e;
            }
        }
        self.main_q.copy_from_slice(&self.this_q);
        self.probing = true;
    }

    /// After a whole probe: `u_ff += β 𝒯(q_probe − q_main) / α`.
    fn take_gradient_step(&mut self) {
        let (dof, n) = (self.reference.tracked, self.reference.intervals());
        let step = self.beta() / self.alpha();
        for l in 0..n {
            let k = n - l;
            for j in 0..dof {
                let i = (k - 1) * dof + j;
                self.uff[l * dof + j] += step * (self.this_q[i] - self.main_q[i]);
            }
        }
        self.probing = false;
    }
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

impl Controller for ModelFreeIlc {
    fn name(&self) -> &str {
        <Self as Baseline>::NAME
    }
    /// `τ = u_ff(k) [+ α 𝒯(Q e)(k) in a probe] + K_p e + K_d ė`, recording `q(k)`. Allocation-free.
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let (dof, n) = (self.reference.tracked, self.reference.intervals());
        if (1..=n).contains(&k) {
            self.this_q[(k - 1) * dof..k * dof].copy_from_slice(&x[..dof]);
        }
        for (j, uj) in u.iter_mut().enumerate() {
            let (e, ed) = joint_errors(&self.reference, k, x, j);
            let ff = match k < n {
                true if self.probing => self.uff[k * dof + j] + self.probe[k * dof + j],
                true => self.uff[k * dof + j],
                false => 0.0,
            };
            *uj = ff + self.settings.kp[j] * e + self.settings.kd[j] * ed;
        }
        Ok(())
    }
    /// A whole main trial prepares its probe; a whole probe takes the gradient step. A main trial that stopped
    /// early changes nothing; a probe that did is run again, [`PROBE_SHRINK`] times smaller.
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        let (dof, n) = (self.reference.tracked, self.reference.intervals());
        if k_end < n {
            if self.probing {
                self.probe.iter_mut().for_each(|v| *v *= PROBE_SHRINK);
                self.probe_scale *= PROBE_SHRINK;
            }
            return Ok(TrialNotes::default());
        }
        self.this_q[(n - 1) * dof..n * dof].copy_from_slice(&x_end[..dof]);
        if self.probing {
            self.take_gradient_step();
            Ok(TrialNotes { learned_samples: n, ..TrialNotes::default() })
        } else {
            self.prepare_probe();
            Ok(TrialNotes::default())
        }
    }
    fn parameter_count(&self) -> usize {
        self.uff.len()
    }
}

impl Learner for ModelFreeIlc {
    type State = ModelFreeIlcState;
    fn learned_state(&self) -> Option<ModelFreeIlcState> {
        Some(ModelFreeIlcState {
            feedforward: self.uff.clone(),
            pending_probe: self.probing.then(|| (self.probe.clone(), self.main_q.clone())),
            probe_scale: self.probe_scale,
        })
    }
    fn restore_state(&mut self, state: ModelFreeIlcState) -> Result<(), CoreError> {
        restore_vector("feedforward", state.feedforward, &mut self.uff)?;
        if !(state.probe_scale > 0.0 && state.probe_scale <= 1.0) {
            return Err(CoreError::State(format!("`probe_scale` {} saved, expected in (0, 1]", state.probe_scale)));
        }
        self.probe_scale = state.probe_scale;
        self.probing = state.pending_probe.is_some();
        if let Some((probe, main_q)) = state.pending_probe {
            restore_vector("pending_probe.0", probe, &mut self.probe)?;
            restore_vector("pending_probe.1", main_q, &mut self.main_q)?;
        }
        Ok(())
    }
}

impl Baseline for ModelFreeIlc {
    const NAME: &'static str = "model-free-ilc";
    const SUMMARY: &'static str =
        "model-free gradient ILC: the adjoint measured by an extra trial fed the time-reversed error";
    type Config = ModelFreeIlcConfig;
    type Settings = ModelFreeIlcSettings;
    fn check(config: &ModelFreeIlcConfig, reference: &Reference) -> Result<ModelFreeIlcSettings, ConfigError> {
        config.check(reference.tracked)
    }
    /// Model-free: `model` is not called.
    fn build(settings: ModelFreeIlcSettings, reference: &Reference, _model: ExactModel<'_>) -> Result<Self, CoreError> {
        Ok(Self::from_settings(settings, reference))
    }
    /// `K_p = ω² M̄`, `K_d = 2ω M̄` (PD's).
    fn derive_feedback(
        c: &mut ModelFreeIlcConfig,
        s: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> Vec<&'static str> {
        derive_pd(&mut c.kp, &mut c.kd, s, given)
    }
    fn describe_feedback(c: &ModelFreeIlcConfig) -> String {
        pd_text(&c.kp, &c.kd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::two_sample_reference;

    #[test]
    fn a_main_trial_feeds_its_probe_the_time_reversed_weighted_error() {
        let cfg = ModelFreeIlcConfig { kp: vec![100.0, 50.0], kd: vec![0.0], q: vec![2.0, 1.0], ..Default::default() };
        let r = two_sample_reference(); // N = 1, q_d(1) = [0.3, 0.4]
        let mut c = ModelFreeIlc::new(&cfg, &r).unwrap();
        let mut u = [0.0; 2];
        c.control(0, &[0.1, 0.2, 1.0, 2.0], &mut u).unwrap();
        assert_eq!(u, [0.0, 0.0], "no error at k = 0, no feedforward yet");
        c.end_trial(1, &[0.25, 0.3, 0.0, 0.0]).unwrap();
        assert!(c.probing());
        // α = 0.1 · 50 / 2 = 2.5; e(1) = [0.05, 0.1]; probe = α Q e = [0.25, 0.25].
        assert!((c.alpha() - 2.5).abs() < 1e-12);
        c.control(0, &[0.1, 0.2, 1.0, 2.0], &mut u).unwrap();
        assert!((u[0] - 0.25).abs() < 1e-12 && (u[1] - 0.25).abs() < 1e-12, "{u:?}");
        // The probe moved q(1) by [0.01, 0.02]: u_ff = β/α · δq, β = 1 · 50² / 2 = 1250.
        c.end_trial(1, &[0.26, 0.32, 0.0, 0.0]).unwrap();
        assert!(!c.probing());
        let want = [1250.0 / 2.5 * 0.01, 1250.0 / 2.5 * 0.02];
        assert!((c.feedforward()[0] - want[0]).abs() < 1e-9 && (c.feedforward()[1] - want[1]).abs() < 1e-9);
    }

    #[test]
    fn a_probe_that_stops_early_is_run_again_smaller_and_the_state_round_trips() {
        let r = two_sample_reference();
        let mut c = ModelFreeIlc::new(&ModelFreeIlcConfig::default(), &r).unwrap();
        c.end_trial(1, &[0.25, 0.3, 0.0, 0.0]).unwrap();
        let alpha = c.alpha();
        c.end_trial(0, &[0.0; 4]).unwrap();
        assert!(c.probing() && (c.alpha() - alpha * PROBE_SHRINK).abs() < 1e-15);
        let saved = c.learned_state().unwrap();
        let mut d = ModelFreeIlc::new(&ModelFreeIlcConfig::default(), &r).unwrap();
        d.restore_state(saved.clone()).unwrap();
        assert_eq!(d.learned_state().unwrap(), saved);
        let mut bad = saved;
        bad.feedforward.push(0.0);
        assert!(d.restore_state(bad).is_err());
    }

    #[test]
    fn bad_settings_name_their_key() {
        let bad = ModelFreeIlcConfig { perturbation: 0.0, ..Default::default() };
        assert!(bad.check(2).unwrap_err().to_string().contains("baselines.model_free_ilc.perturbation"));
        let bad = ModelFreeIlcConfig { kp: vec![0.0], ..Default::default() };
        assert!(bad.check(2).unwrap_err().to_string().contains("baselines.model_free_ilc.kp"));
        let bad = ModelFreeIlcConfig { q: vec![0.0], ..Default::default() };
        assert!(bad.check(2).unwrap_err().to_string().contains("baselines.model_free_ilc.q"));
    }
}
