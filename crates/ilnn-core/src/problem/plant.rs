//! The plant interface: anything that can be reset, read, and driven one sample at a time.
//!
//! The core never knows what simulates the plant. An arm has state `x = [q; q̇]` (`n_x = 2·dof`) and input
//! `u = τ` (`m = dof`); a general plant may have any `n_x` and `m`.

use crate::error::PlantError;
use crate::problem::state_layout::StateLayout;

/// What one call to [`Plant::step`] reports besides the new state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepInfo {
    /// How many input components were clipped to the actuator limits during this sample.
    pub saturated: usize,
    /// The first input component clipped during this sample, if any.
    pub first_saturated: Option<usize>,
    /// The first joint at (or past) its range's limit after this sample, if any (as the plant's joints are
    /// numbered; `None` for a plant that does not know its joints' ranges).
    pub joint_at_limit: Option<usize>,
}

/// A plant driven by a zero-order-hold input over a fixed sample period `T`.
///
/// Implementations must be deterministic: the same `reset` followed by the same inputs gives bit-identical
/// states. [`crate::plants::testing::check_plant`] checks this and the rest of the contract.
pub trait Plant {
    /// Dimension `n_x` of the state `x`.
    fn state_dim(&self) -> usize;
    /// Dimension `m` of the input `u`.
    fn input_dim(&self) -> usize;
    /// Sample period `T` in seconds: the input is held for this long by [`Plant::step`].
    fn sample_period(&self) -> f64;
    /// Reset to the state `x0` (length `n_x`), clearing every other internal state (time, forces, caches).
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError>;
    /// Copy the current state into `x` (length `n_x`).
    fn state(&self, x: &mut [f64]);
    /// Hold `u` (length `m`) for one sample period and advance. Non-finite `u` is an error, as is a state
    /// that becomes non-finite.
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError>;
    /// Called before the reset of trial `trial` (0-based): trial-dependent changes (a payload from a given
    /// trial on, a disturbance drawn per trial) happen here. Default: nothing.
    fn begin_trial(&mut self, _trial: usize) -> Result<(), PlantError> {
        Ok(())
    }
    /// The weight `c` of the plant's sampled kinematics `q(k+1) − q(k) = T [(1 − c) q̇(k) + c q̇(k+1)]`:
    /// 1/2 (the default) for exact integration of an acceleration held over the sample; `(1 + 1/s)/2` for
    /// semi-implicit Euler with `s` steps per sample. [`crate::Reference::make_velocity_consistent`] uses it.
    fn velocity_weight(&self) -> f64 {
        0.5
    }
    /// Where the state keeps the tracked coordinates and the joints ([`StateLayout`]); `None` (the default)
    /// reads it as `x = [y; ẏ; rest]` with `y` as many as the reference tracks.
    fn layout(&self) -> Option<StateLayout> {
        None
    }
    /// Actuator limits per input component, `(low, high)`, if any.
    fn input_limits(&self) -> Option<Vec<(f64, f64)>> {
        None
    }
}

/// Rigid-body dynamics of an arm, `M(q) q̈ + b(q, q̇) = τ`, for model-based baselines and nominal models.
pub trait ArmDynamics {
    /// Number of joints `m` (its degrees of freedom; `dof` means joints throughout, the tracked coordinates
    /// are `tracked`).
    fn dof(&self) -> usize;
    /// Joint-space mass matrix `M(q)`, row-major `m × m` (`m` = [`ArmDynamics::dof`] joints), into `out`.
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]);
    /// Bias forces `b(q, q̇) = C(q, q̇) q̇ + g(q) − τ_passive(q, q̇)` (Coriolis, centrifugal, gravity, less
    /// passive joint forces such as damping and springs) into `out`.
    fn bias_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]);
    /// `M(q)` and `b(q, q̇)` together (implementations may share the work).
    fn dynamics(&mut self, q: &[f64], qd: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        self.mass_matrix(q, mass);
        self.bias_forces(q, qd, bias);
    }
    /// The model as a plant that steps, for the baselines that linearise it along a trial
    /// (`ilnn_baselines::lifted::TrialModel::along`); `None` (the default) when it only gives dynamics.
    fn as_plant(&mut self) -> Option<&mut dyn Plant> {
        None
    }
    /// The layout of the plant state this model describes: `[q; q̇]` (the default, the joints are tracked),
    /// or `[y; ẏ; q; q̇]` when it tracks `n` coordinates `y(q)` of a frame (task space).
    fn tracked_layout(&self) -> StateLayout {
        StateLayout::joint_space(self.dof())
    }
    /// At `(q, q̇)`: the Jacobian `J(q) = ∂y/∂q` of the tracked coordinates, row-major `n × m` (`n` of
    /// [`ArmDynamics::tracked_layout`]), into `jac`, and the drift `J̇(q, q̇) q̇` (length `n`) into `drift`, so
    /// that `ÿ = J q̈ + J̇ q̇`. The default (joint space): `J = I`, `J̇ q̇ = 0`.
    fn tracked_jacobian(&mut self, _q: &[f64], _qd: &[f64], jac: &mut [f64], drift: &mut [f64]) {
        joint_jacobian(self.dof(), jac, drift);
    }
}

/// The tracked Jacobian of joint space for `m` joints: `J = I` (row-major `m × m`) into `jac`, `J̇ q̇ = 0` into
/// `drift` ([`ArmDynamics::tracked_jacobian`]'s default).
pub fn joint_jacobian(m: usize, jac: &mut [f64], drift: &mut [f64]) {
    jac.fill(0.0);
    (0..m).for_each(|j| jac[j * m + j] = 1.0);
    drift.fill(0.0);
}

/// Check a state for NaN and infinity, naming the first offending component.
pub fn check_finite_state(x: &[f64]) -> Result<(), PlantError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(PlantError::NonFiniteState { index, value: x[index] }),
        None => Ok(()),
    }
}

/// Check an input for NaN and infinity, naming the first offending component.
pub fn check_finite_input(u: &[f64]) -> Result<(), PlantError> {
    match u.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(PlantError::NonFiniteInput { index, value: u[index] }),
        None => Ok(()),
    }
}

/// Check a slice length.
pub fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), PlantError> {
    if got == expected { Ok(()) } else { Err(PlantError::Dimension { what, expected, got }) }
}
