//! # ilnn-baselines
//!
//! The controllers the ILNN ([`ilnn_core`]) is compared with, one file each, grouped by kind:
//!
//! | module | baselines |
//! |---|---|
//! | [`joint`] | PD feedback, PD-type ILC, the adaptive RBF network, computed torque |
//! | [`task`] | operational-space control, PD through `Jᵀ` (both also track a task frame) |
//! | [`lifted`] | norm-optimal, gradient, Q-filtered inversion and model-free ILC on the lifted trial |
//!
//! Each has a config with units and defaults, a config → checked-settings step, and an
//! [`ilnn_core::Baseline`] implementation through which the experiment runner builds it by name. The
//! `Baseline` trait, [`ilnn_core::ExactModel`] and [`ilnn_core::FeedbackScale`] are in `ilnn-core`, so a
//! baseline of a user's crate needs only that crate.
//!
//! ```
//! use std::path::Path;
//! use ilnn_baselines::{Pd, PdConfig};
//! use ilnn_core::{Controller, ReferenceSpec};
//! let reference = ReferenceSpec::RestToRest { duration: 0.1, start: vec![0.0], goal: vec![0.1] }
//!     .build(1e-2, Path::new("."))
//!     .unwrap();
//! let mut pd = Pd::new(&PdConfig { kp: vec![100.0], kd: vec![20.0] }, &reference).unwrap();
//! let mut u = [0.0];
//! pd.control(0, &[-0.01, 0.0], &mut u).unwrap();
//! assert!((u[0] - 100.0 * 0.01).abs() < 1e-12);
//! ```

mod common;
pub mod joint;
pub mod lifted;
pub mod task;

pub use joint::{
    ComputedTorque, ComputedTorqueConfig, ComputedTorqueSettings, Pd, PdConfig, PdIlc, PdIlcConfig, PdIlcSettings,
    PdIlcState, PdSettings, Rbf, RbfCentres, RbfConfig, RbfInput, RbfModification, RbfRobust, RbfSettings, RbfState,
};
pub use lifted::{
    FeedforwardState, GRADIENT_POWER_ITERATIONS, GradientIlc, GradientIlcConfig, GradientIlcSettings, InversionIlc,
    InversionIlcConfig, InversionIlcSettings, LiftedIlc, LiftedStep, ModelFreeIlc, ModelFreeIlcConfig,
    ModelFreeIlcSettings, ModelFreeIlcState, NORM_OPTIMAL_RHO, NormOptimalConfig, NormOptimalIlc, NormOptimalSettings,
    PROBE_SHRINK, TrialModel,
};
pub use task::{
    NULL_SPACE_SEPARATION, Osc, OscConfig, OscSettings, PROJECTION_DAMPING, TaskPd, TaskPdConfig, TaskPdSettings,
    TaskSettings,
};
