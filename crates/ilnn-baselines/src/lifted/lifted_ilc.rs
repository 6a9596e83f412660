//! What the model-based ILC baselines share (norm-optimal, gradient and Q-filtered inversion ILC): PD
//! feedback around a learned feedforward,
//!
//! ```text
//! τ(k, i) = u_ff(k, i) + K_p e(k, i) + K_d ė(k, i),       u_ff(·, i+1) = u_ff(·, i) + Δu(e_i)
//! ```
//!
//! the trial's states and torques recorded per sample (into preallocated storage), and after a whole trial
//! the exact model linearised along it ([`TrialModel::along`], the PD loop closed inside) for the method's
//! step `Δu` from the position errors `e_i(k) = q_d(k) − q_i(k)`, `k = 1 … N`. A trial that stops early
//! (segmental training) leaves the feedforward as it is.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::lifted::trial_model::TrialModel;
use ilnn_core::error::CoreError;
use ilnn_core::problem::plant::ArmDynamics;
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner};
use ilnn_core::trial::log::TrialNotes;

/// The learned state of a lifted ILC baseline: its feedforward.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeedforwardState {
    /// `u_ff(k)`, sample-major `N × dof`, N·m.
    pub feedforward: Vec<f64>,
}

/// The shared loop of a lifted ILC baseline.
pub(crate) struct LiftedLoop {
    reference: Reference,
    kp: Vec<f64>,
    kd: Vec<f64>,
    model: Box<dyn ArmDynamics + Send>,
    /// `u_ff`, `N × dof`.
    pub uff: Vec<f64>,
    /// The trial's states `(N + 1) × 2 dof` and torques `N × dof`.
    xs: Vec<f64>,
    us: Vec<f64>,
}

impl LiftedLoop {
    /// Around the exact `model` (which must step: [`ArmDynamics::as_plant`]), with PD gains `kp`, `kd` per
    /// joint; `name` names the baseline in errors.
    pub fn new(
        name: &str,
        reference: &Reference,
        kp: Vec<f64>,
        kd: Vec<f64>,
        mut model: Box<dyn ArmDynamics + Send>,
    ) -> Result<Self, CoreError> {
        let (dof, n) = (reference.tracked, reference.intervals());
        let steps = model.as_plant().map(|p| (p.state_dim(), p.input_dim()));
        if steps != Some((2 * dof, dof)) || model.dof() != dof {
            return Err(CoreError::Dimension(format!(
                "`{name}` linearises the exact model along each trial: it needs a model that steps, with {dof} \
                 joints and the state [q; q̇] (joint space)"
            )));
        }
        Ok(Self {
            reference: reference.clone(),
            kp,
            kd,
            model,
            uff: vec![0.0; n * dof],
            xs: vec![0.0; (n + 1) * 2 * dof],
            us: vec![0.0; n * dof],
        })
    }

    /// `τ = u_ff(k) + K_p e + K_d ė`, recording `x(k)` and `τ`. Allocation-free.
    pub fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) {
        let dof = self.reference.tracked;
        let n = self.reference.intervals();
        for (j, uj) in u.iter_mut().enumerate() {
            let (e, ed) = crate::common::joint_errors(&self.reference, k, x, j);
            let ff = if k < n { self.uff[k * dof + j] } else { 0.0 };
            *uj = ff + self.kp[j] * e + self.kd[j] * ed;
        }
        if k < n {
            self.xs[k * 2 * dof..(k + 1) * 2 * dof].copy_from_slice(x);
            self.us[k * dof..(k + 1) * dof].copy_from_slice(u);
        }
    }

    /// After a whole trial (`k_end = N`): the position errors `e(k)`, `k = 1 … N`, and the model linearised
    /// along the trial; `None` for a trial that stopped early.
    pub fn trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<Option<(Vec<f64>, TrialModel)>, CoreError> {
        let (dof, n) = (self.reference.tracked, self.reference.intervals());
        if k_end < n {
            return Ok(None);
        }
        self.xs[n * 2 * dof..(n + 1) * 2 * dof].copy_from_slice(&x_end[..2 * dof]);
        let e: Vec<f64> = (1..=n)
            .flat_map(|k| (0..dof).map(move |j| (k, j)))
            .map(|(k, j)| self.reference.q_at(k)[j] - self.xs[k * 2 * dof + j])
            .collect();
        let feedback = DMatrix::from_fn(dof, 2 * dof, |r, c| match c {
            c if c == r => self.kp[r],
            c if c == dof + r => self.kd[r],
            _ => 0.0,
        });
        let plant = self.model.as_plant().expect("checked when built");
        let model = TrialModel::along(plant, &self.xs, &self.us, &feedback, dof).map_err(CoreError::PlantSetup)?;
        Ok(Some((e, model)))
    }

    /// The learned state.
    pub fn state(&self) -> FeedforwardState {
        FeedforwardState { feedforward: self.uff.clone() }
    }

    /// Restore a learned state of the same shape.
    pub fn restore(&mut self, state: FeedforwardState) -> Result<(), CoreError> {
        ilnn_core::trial::controller::restore_vector("feedforward", state.feedforward, &mut self.uff)
    }
}

/// A lifted ILC's between-trial step: the method, with its settings.
pub trait LiftedStep: Send + 'static {
    /// The controller's name (its [`ilnn_core::Baseline::NAME`]).
    const NAME: &'static str;
    /// Its PD feedback gains `(K_p, K_d)` per joint.
    fn feedback(&self) -> (Vec<f64>, Vec<f64>);
    /// Update the feedforward `uff` (`N × dof`) from the trial's position errors `e` (`N × dof`, samples
    /// `1 … N`) and the loop linearised along the trial.
    fn update(&self, uff: &mut [f64], e: &[f64], model: &TrialModel) -> Result<(), CoreError>;
}

/// A lifted ILC baseline: the PD loop around a learned feedforward and its method `S`
/// ([`crate::NormOptimalIlc`], [`crate::GradientIlc`], [`crate::InversionIlc`]).
pub struct LiftedIlc<S> {
    inner: LiftedLoop,
    step: S,
}

impl<S: LiftedStep> LiftedIlc<S> {
    /// The method `step` with zero feedforward, around the exact model (one that steps).
    pub fn from_step(step: S, reference: &Reference, model: Box<dyn ArmDynamics + Send>) -> Result<Self, CoreError> {
        let (kp, kd) = step.feedback();
        Ok(Self { inner: LiftedLoop::new(S::NAME, reference, kp, kd, model)?, step })
    }

    /// The learned feedforward, `N × dof`, N·m.
    pub fn feedforward(&self) -> &[f64] {
        &self.inner.uff
    }
}

impl<S: LiftedStep> Controller for LiftedIlc<S> {
    fn name(&self) -> &str {
        S::NAME
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        self.inner.control(k, x, u);
        Ok(())
    }
    /// The method's step on the model linearised along the trial (a whole trial only).
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        let Some((e, model)) = self.inner.trial(k_end, x_end)? else { return Ok(TrialNotes::default()) };
        self.step.update(&mut self.inner.uff, &e, &model)?;
        Ok(TrialNotes { learned_samples: model.samples(), ..TrialNotes::default() })
    }
    fn parameter_count(&self) -> usize {
        self.inner.uff.len()
    }
}

impl<S: LiftedStep> Learner for LiftedIlc<S> {
    type State = FeedforwardState;
    fn learned_state(&self) -> Option<FeedforwardState> {
        Some(self.inner.state())
    }
    fn restore_state(&mut self, state: FeedforwardState) -> Result<(), CoreError> {
        self.inner.restore(state)
    }
}
