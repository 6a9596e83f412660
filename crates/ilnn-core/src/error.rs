//! Typed errors of the core. Every message says what is wrong, where (key, trial, sample) and how to fix it.

use thiserror::Error;

/// An error raised by a [`Plant`](crate::Plant).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    /// A slice passed to the plant has the wrong length.
    #[error("{what} has length {got}, the plant expects {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An input component is NaN or infinite.
    #[error("input component {index} is not finite ({value}); the controller produced an invalid torque")]
    NonFiniteInput {
        /// Component index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The simulated state became NaN or infinite.
    #[error("state component {index} became non-finite ({value}): the simulation diverged")]
    NonFiniteState {
        /// Component index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The simulator itself reported a problem (e.g. a MuJoCo warning).
    #[error("simulator warning: {0}")]
    Simulator(String),
}

/// A configuration value that fails validation.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid `{key}`: {reason}")]
pub struct ConfigError {
    /// Dotted key of the offending value, as in the experiment file (e.g. `controller.deadzone`).
    pub key: String,
    /// What is wrong and how to fix it.
    pub reason: String,
}

impl ConfigError {
    /// Build a config error for `key`.
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { key: key.into(), reason: reason.into() }
    }
}

/// A kernel that cannot be used by the learning laws.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KernelError {
    /// The kernel's z-transform is not positive real.
    #[error(
        "kernel is not positive real: {reason}. The learning laws (7), (9), (10) need a positive-real kernel \
         with a pole at z = 1, e.g. `accumulation` or `pi` with proportional >= -1/2"
    )]
    NotPositiveReal {
        /// Why the check failed.
        reason: String,
    },
    /// A kernel parameter is NaN or infinite.
    #[error("kernel parameter `{name}` is not finite")]
    NonFinite {
        /// Which parameter.
        name: &'static str,
    },
}

/// Any error of the core: configuration, plant, controller or experiment.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// Invalid configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Invalid kernel.
    #[error("invalid `{key}`: {source}")]
    Kernel {
        /// Which kernel (config key).
        key: String,
        /// Why.
        #[source]
        source: KernelError,
    },
    /// The plant failed during a trial.
    #[error("trial {trial}, sample {sample}: {source}")]
    Plant {
        /// 0-based trial index.
        trial: usize,
        /// Sample index at which it failed.
        sample: usize,
        /// The plant's error.
        #[source]
        source: PlantError,
    },
    /// The plant failed outside a trial (reset, construction).
    #[error("plant: {0}")]
    PlantSetup(#[source] PlantError),
    /// The experiment diverged: the error or the control grew without bound.
    #[error("diverged at trial {trial}, sample {sample}: {what}")]
    Diverged {
        /// 0-based trial index.
        trial: usize,
        /// Sample index.
        sample: usize,
        /// What exploded.
        what: String,
    },
    /// Dimensions of the plant, reference and controller do not agree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A reference could not be built or loaded.
    #[error("reference: {0}")]
    Reference(String),
    /// Learned state could not be restored.
    #[error("learned state: {0}")]
    State(String),
    /// The trial was stopped on request ([`crate::StopFlag`]) before its end: not a failure, and the
    /// controller holds a part of the trial's learning (see [`crate::run_experiment`]).
    #[error("stopped on request at trial {trial}, sample {sample}")]
    Stopped {
        /// 0-based trial index.
        trial: usize,
        /// The sample at which the flag was seen.
        sample: usize,
    },
}

impl CoreError {
    /// The dotted key of the setting at fault (`controller.deadzone`), for a configuration error; `None` for
    /// every other error.
    ///
    /// ```
    /// use ilnn_core::{ConfigError, CoreError};
    /// let e = CoreError::from(ConfigError::new("controller.gamma", "must not be negative"));
    /// assert_eq!(e.key(), Some("controller.gamma"));
    /// assert_eq!(CoreError::Dimension("2 against 3".into()).key(), None);
    /// ```
    pub fn key(&self) -> Option<&str> {
        match self {
            CoreError::Config(c) => Some(&c.key),
            CoreError::Kernel { key, .. } => Some(key),
            _ => None,
        }
    }
}
