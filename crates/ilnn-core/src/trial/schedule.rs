//! Segmental training: the horizon schedule that keeps the deviation bounded while learning.
//!
//! With a bound `B` on the tracking error and a target precision `P < B`:
//! 1. run a trial over the current horizon `[0, H)` (initially the whole trajectory, `H = N`);
//! 2. if the error exceeds `B` at sample `k*`, the trial stops there and `H = k*`;
//! 3. trials repeat over `[0, H)` until their maximum error over `[0, H]` is below `P`; then the horizon
//!    grows (to the end, or by a step) and training goes on;
//! 4. the error never exceeds `B` but for the one sample at which a trial stops.
//!
//! Because the local networks are independent, training `[0, H)` leaves every network at `k ≥ H` untouched.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::trial::log::TrialSummary;

/// How the horizon grows once a segment is precise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Growth {
    /// To the end of the trajectory.
    #[default]
    ToEnd,
    /// By a fixed number of samples.
    Step {
        /// Samples added.
        samples: usize,
    },
}

/// Settings of segmental training (`[segmental]` in an experiment file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentalConfig {
    /// Whether segmental training is on (so `--set segmental.enabled=false` turns it off). Default true.
    #[serde(default = "enabled")]
    pub enabled: bool,
    /// Bound `B` on `max_j |q_d,j − q_j|`, rad. Required.
    pub bound: f64,
    /// Target precision `P < B`, rad. Required.
    pub precision: f64,
    /// Growth of the horizon. Default: to the end.
    #[serde(default)]
    pub growth: Growth,
    /// Start never-trained networks from the last trained one when the horizon grows (not in the paper).
    /// Default false.
    #[serde(default)]
    pub init_from_last: bool,
}

fn enabled() -> bool {
    true
}

impl SegmentalConfig {
    /// Check `0 < P < B`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.bound.is_finite() && self.bound > 0.0) {
            return Err(ConfigError::new("segmental.bound", "must be a positive number of radians"));
        }
        if !(self.precision.is_finite() && self.precision > 0.0 && self.precision < self.bound) {
            return Err(ConfigError::new("segmental.precision", "must be positive and below segmental.bound"));
        }
        if let Growth::Step { samples: 0 } = self.growth {
            return Err(ConfigError::new("segmental.growth.samples", "must be at least 1"));
        }
        Ok(())
    }
}

/// The horizon state of an experiment (plain data, saved in checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// Segmental settings, or `None` for whole-trajectory training.
    pub segmental: Option<SegmentalConfig>,
    /// Current horizon `H`.
    pub horizon: usize,
    /// Trajectory length `N`.
    pub samples: usize,
}

/// A horizon extension decided after a trial: networks in `from..to` enter training.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Extension {
    /// Old horizon.
    pub from: usize,
    /// New horizon.
    pub to: usize,
}

impl Schedule {
    /// Start with the whole trajectory; a disabled segmental config counts as none.
    pub fn new(segmental: Option<SegmentalConfig>, samples: usize) -> Self {
        Self { segmental: segmental.filter(|s| s.enabled), horizon: samples, samples }
    }

    /// The bound `B` a trial is stopped at, if segmental.
    pub fn bound(&self) -> Option<f64> {
        self.segmental.as_ref().map(|s| s.bound)
    }

    /// Update the horizon from a finished trial; returns an extension when the horizon grew.
    pub fn after_trial(&mut self, t: &TrialSummary) -> Option<Extension> {
        let seg = self.segmental.as_ref()?;
        if let Some(k) = t.stopped_at {
            // (max then min: never panics, even for a schedule of zero samples from a hand-edited checkpoint)
            self.horizon = k.max(1).min(self.samples);
            return None;
        }
        if t.max_abs_error < seg.precision && self.horizon < self.samples {
            let from = self.horizon;
            self.horizon = match seg.growth {
                Growth::ToEnd => self.samples,
                Growth::Step { samples } => (from + samples).min(self.samples),
            };
            return Some(Extension { from, to: self.horizon });
        }
        None
    }
}
