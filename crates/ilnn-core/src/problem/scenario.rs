//! Seeded, deterministic perturbations of what the controller sees and where each trial starts.
//!
//! - measurement noise: the controller sees `x + n`, `n ~ N(0, σ²)` per component (`σ_q` on positions,
//!   `σ_q̇` on velocities); the trial's figures (errors) are of the true state;
//! - initial-state error: every trial starts at `x_0 + δ`, `δ ~ U(−b, b)` per component.
//!
//! Each trial draws from its own generator, seeded by `(seed, trial)`, so a run is bit-identical to itself
//! and a resumed run to an uninterrupted one.

use rand::{RngExt, SeedableRng};

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::problem::state_layout::StateLayout;

/// Scenario settings (`[scenario]` in an experiment file). Joint-space experiments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Seed of every random draw. Default 0.
    pub seed: u64,
    /// Measurement noise `σ` on positions, rad. Default 0.
    pub noise_q: f64,
    /// Measurement noise `σ` on velocities, rad/s. Default 0.
    pub noise_qd: f64,
    /// Bound of the initial position error per trial, rad. Default 0.
    pub initial_error_q: f64,
    /// Bound of the initial velocity error per trial, rad/s. Default 0.
    pub initial_error_qd: f64,
}

/// The generator of trial `trial` for `seed`.
pub fn trial_rng(seed: u64, trial: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ (trial as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// A phase drawn uniformly in `[0, 2π)` for trial `trial` (per-trial disturbances).
pub fn trial_phase(seed: u64, trial: usize) -> f64 {
    trial_rng(seed, trial).random_range(0.0..2.0 * std::f64::consts::PI)
}

impl Scenario {
    /// Check that every value is finite and ≥ 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (k, v) in [
            ("scenario.noise_q", self.noise_q),
            ("scenario.noise_qd", self.noise_qd),
            ("scenario.initial_error_q", self.initial_error_q),
            ("scenario.initial_error_qd", self.initial_error_qd),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ConfigError::new(k, "must be a finite number ≥ 0"));
            }
        }
        Ok(())
    }

    /// Whether anything is perturbed.
    pub fn is_active(&self) -> bool {
        self.noise_q > 0.0 || self.noise_qd > 0.0 || self.initial_error_q > 0.0 || self.initial_error_qd > 0.0
    }

    /// The generator of trial `trial`.
    pub fn rng(&self, trial: usize) -> ChaCha8Rng {
        trial_rng(self.seed, trial)
    }

    /// Perturb the initial state's tracked coordinates `y` and rates `ẏ` in place (`layout`).
    pub fn perturb_initial(&self, rng: &mut ChaCha8Rng, layout: &StateLayout, x0: &mut [f64]) {
        let n = layout.tracked();
        for (i, v) in layout.tracked_pair_mut(x0).iter_mut().enumerate() {
            let b = if i < n { self.initial_error_q } else { self.initial_error_qd };
            if b > 0.0 {
                *v += rng.random_range(-b..=b);
            }
        }
    }

    /// Add measurement noise to the tracked coordinates `y` and rates `ẏ` of `x` in place (`layout`).
    #[inline]
    pub fn add_noise(&self, rng: &mut ChaCha8Rng, layout: &StateLayout, x: &mut [f64]) {
        let n = layout.tracked();
        for (i, v) in layout.tracked_pair_mut(x).iter_mut().enumerate() {
            let s = if i < n { self.noise_q } else { self.noise_qd };
            if s > 0.0 {
                let n: f64 = StandardNormal.sample(rng);
                *v += s * n;
            }
        }
    }
}
