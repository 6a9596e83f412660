//! The baselines the ILNN is compared with, one file each: adaptive RBF network control, PD feedback, PD-type
//! ILC and computed torque in joint space; operational-space control and PD through `Jᵀ`, which also track a
//! task frame (`task_frame.rs` holds what those two share). Each has a config with units and defaults, a config → checked-settings step, and
//! a [`Baseline`] implementation through which the experiment runner builds it by name.

mod baseline;
mod computed_torque;
mod gradient_ilc;
mod inversion_ilc;
mod lifted_ilc;
mod model_free_ilc;
mod norm_optimal;
mod osc;
mod pd;
mod pd_ilc;
mod rbf;
mod task_frame;
mod task_pd;

pub use baseline::{Baseline, ExactModel, FeedbackScale};
pub use computed_torque::{ComputedTorque, ComputedTorqueConfig, ComputedTorqueSettings};
pub use gradient_ilc::{GRADIENT_POWER_ITERATIONS, GradientIlc, GradientIlcConfig, GradientIlcSettings};
pub use inversion_ilc::{InversionIlc, InversionIlcConfig, InversionIlcSettings};
pub use lifted_ilc::{FeedforwardState, LiftedIlc, LiftedStep};
pub use model_free_ilc::{ModelFreeIlc, ModelFreeIlcConfig, ModelFreeIlcSettings, ModelFreeIlcState, PROBE_SHRINK};
pub use norm_optimal::{NORM_OPTIMAL_RHO, NormOptimalConfig, NormOptimalIlc, NormOptimalSettings};
pub use osc::{Osc, OscConfig, OscSettings};
pub use pd::{Pd, PdConfig, PdSettings};
pub use pd_ilc::{PdIlc, PdIlcConfig, PdIlcSettings, PdIlcState};
pub use rbf::{Rbf, RbfCentres, RbfConfig, RbfInput, RbfModification, RbfRobust, RbfSettings, RbfState};
pub use task_frame::{NULL_SPACE_SEPARATION, TaskSettings};
pub use task_pd::{PROJECTION_DAMPING, TaskPd, TaskPdConfig, TaskPdSettings};
