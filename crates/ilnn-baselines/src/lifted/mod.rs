//! The ILC field's methods on the lifted trial: the exact model linearised along the last trial with the PD
//! loop closed inside ([`trial_model`]), what the model-based ones share ([`lifted_ilc`]), norm-optimal,
//! gradient and Q-filtered inversion ILC, and model-free gradient ILC (the adjoint measured by a probe trial).

pub mod gradient_ilc;
pub mod inversion_ilc;
pub mod lifted_ilc;
pub mod model_free_ilc;
pub mod norm_optimal;
pub mod trial_model;

pub use gradient_ilc::{GRADIENT_POWER_ITERATIONS, GradientIlc, GradientIlcConfig, GradientIlcSettings};
pub use inversion_ilc::{InversionIlc, InversionIlcConfig, InversionIlcSettings};
pub use lifted_ilc::{FeedforwardState, LiftedIlc, LiftedStep};
pub use model_free_ilc::{ModelFreeIlc, ModelFreeIlcConfig, ModelFreeIlcSettings, ModelFreeIlcState, PROBE_SHRINK};
pub use norm_optimal::{NORM_OPTIMAL_RHO, NormOptimalConfig, NormOptimalIlc, NormOptimalSettings};
pub use trial_model::TrialModel;
