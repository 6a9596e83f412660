//! What every baseline gives the experiment runner: its name, its config, the check of that config, how it
//! is built, and how its feedback gains follow from a bandwidth. The built-in baselines (crate
//! `ilnn-baselines`) and a user's own implement it; it needs nothing but this crate.

use std::fmt::Debug;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{ConfigError, CoreError};
use crate::problem::plant::ArmDynamics;
use crate::problem::reference::Reference;
use crate::trial::controller::{Controller, Learner};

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
    /// [`ArmDynamics::tracked_jacobian`]; `false` (the default): it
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
