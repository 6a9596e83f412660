//! What every baseline gives the experiment runner: its name, its config, the check of that config, how it
//! is built, and how its feedback gains follow from a bandwidth.

use std::fmt::Debug;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::controller::{Controller, Learner};
use crate::error::{ConfigError, CoreError};
use crate::plant::ArmDynamics;
use crate::reference::Reference;

/// Where a model-based baseline gets its exact model of the plant (called at most once, when it is built).
pub type ExactModel<'a> = &'a mut dyn FnMut() -> Result<Box<dyn ArmDynamics + Send>, CoreError>;

/// The scale the baselines' feedback gains are derived from: one bandwidth for loops through the plant,
/// one for loops through an exact model, and the inertia that turns them into torque.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackScale {
    /// Bandwidth `ω` of a PD loop through the plant's own dynamics, 1/s.
    pub omega: f64,
    /// Bandwidth `ω_e` of a loop through an exact model (computed torque: `q̈ = v`), 1/s.
    pub omega_exact: f64,
    /// `M̄_j = M_jj(q_0)`, the diagonal of the mass matrix at the initial posture, per joint `j`, kg·m².
    pub inertia: Vec<f64>,
    /// `Λ̄_r = [(J M⁻¹ Jᵀ)⁻¹]_rr` at the initial posture, per tracked coordinate `r`: the inertia the task
    /// frame presents, kg (in joint space, where `J = I`, it is `M̄`).
    pub task_inertia: Vec<f64>,
}

impl FeedbackScale {
    /// `ω² M̄_j` per joint `j`: a stiffness in N·m/rad.
    pub fn stiffness(&self) -> Vec<f64> {
        self.inertia.iter().map(|i| self.omega * self.omega * i).collect()
    }

    /// `2ω M̄_j` per joint `j`: a damping in N·m·s/rad (critical damping of `M̄ q̈ = −K_p e − K_d ė`).
    pub fn damping(&self) -> Vec<f64> {
        self.inertia.iter().map(|i| 2.0 * self.omega * i).collect()
    }
}

/// A baseline controller as the experiment runner builds it by name.
///
/// Config → checked settings → controller, as for the ILNN: [`Baseline::check`] finds every bad value
/// without building anything, so `ilnn validate` checks a baseline without running it.
pub trait Baseline: Controller + Learner + Send + Sized + 'static {
    /// Its name on the command line and in outputs (`pd-ilc`).
    const NAME: &'static str;
    /// One line on what it is, for help texts.
    const SUMMARY: &'static str;
    /// Whether it also tracks a task frame (`[task]`), through the exact model's
    /// [`ArmDynamics::tracked_jacobian`](crate::ArmDynamics::tracked_jacobian); `false` (the default): it
    /// reads the state as `[q; q̇]` and tracks joints only.
    const TASK_SPACE: bool = false;
    /// Its settings as plain serde data, `[baselines.<section>]` of an experiment file.
    type Config: Debug + Clone + PartialEq + Default + Serialize + DeserializeOwned + Send + Sync;
    /// Its checked settings.
    type Settings;
    /// Check `config` for `reference` (its joints and sample period); the error names the key.
    fn check(config: &Self::Config, reference: &Reference) -> Result<Self::Settings, ConfigError>;
    /// Build it for `reference` from checked settings. `model` gives an exact model of the plant; only
    /// model-based baselines call it.
    fn build(settings: Self::Settings, reference: &Reference, model: ExactModel<'_>) -> Result<Self, CoreError>;
    /// Set the feedback gains of `config` that are not `given` (a key of the section, as `kp`) from `scale`;
    /// returns the keys set.
    fn derive_feedback(
        config: &mut Self::Config,
        scale: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> Vec<&'static str>;
    /// Its feedback gains as `key=[values] (units)`, for comparison tables.
    fn describe_feedback(config: &Self::Config) -> String;
}

/// `key=[v0 v1 ..]` with four decimals.
pub(crate) fn gains_text(key: &str, v: &[f64]) -> String {
    format!("{key}=[{}]", v.iter().map(|g| format!("{g:.4}")).collect::<Vec<_>>().join(" "))
}

/// PD feedback derived from `s` into `kp`, `kd` (`K_p = ω² M̄`, `K_d = 2ω M̄`), each unless given; returns the
/// keys set.
pub(crate) fn derive_pd(
    kp: &mut Vec<f64>,
    kd: &mut Vec<f64>,
    s: &FeedbackScale,
    given: &dyn Fn(&str) -> bool,
) -> Vec<&'static str> {
    let mut set = Vec::new();
    derive("kp", kp, s.stiffness(), given, &mut set);
    derive("kd", kd, s.damping(), given, &mut set);
    set
}

/// `kp=[..] kd=[..] (N·m/rad, N·m·s/rad)`: joint-space PD gains for comparison tables.
pub(crate) fn pd_text(kp: &[f64], kd: &[f64]) -> String {
    format!("{} {} (N·m/rad, N·m·s/rad)", gains_text("kp", kp), gains_text("kd", kd))
}

/// Set `slot` to `value` unless `key` is given, recording the key.
pub(crate) fn derive(
    key: &'static str,
    slot: &mut Vec<f64>,
    value: Vec<f64>,
    given: &dyn Fn(&str) -> bool,
    set: &mut Vec<&'static str>,
) {
    if !given(key) {
        *slot = value;
        set.push(key);
    }
}

/// Error and its rate of joint `j` at sample `k`: `e = q_des − q`, `ė = qd_des − qd`.
#[inline]
pub(crate) fn joint_errors(reference: &Reference, k: usize, x: &[f64], j: usize) -> (f64, f64) {
    let dof = reference.tracked;
    (reference.q_at(k)[j] - x[j], reference.qd_at(k)[j] - x[dof + j])
}

/// Two samples of two joints: `q_des = [0.1, 0.2] → [0.3, 0.4]`, `qd_des = [1, 2] → [3, 4]` (the baselines'
/// hand-worked tests).
#[cfg(test)]
pub(crate) fn two_sample_reference() -> Reference {
    Reference { period: 0.01, tracked: 2, q: vec![0.1, 0.2, 0.3, 0.4], qd: vec![1.0, 2.0, 3.0, 4.0] }
}
