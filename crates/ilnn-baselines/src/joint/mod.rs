//! Joint-space baselines: PD feedback, PD-type ILC, the adaptive RBF network and computed torque.

pub mod computed_torque;
pub mod pd;
pub mod pd_ilc;
pub mod rbf;

pub use computed_torque::{ComputedTorque, ComputedTorqueConfig, ComputedTorqueSettings};
pub use pd::{Pd, PdConfig, PdSettings};
pub use pd_ilc::{PdIlc, PdIlcConfig, PdIlcSettings, PdIlcState};
pub use rbf::{Rbf, RbfCentres, RbfConfig, RbfInput, RbfModification, RbfRobust, RbfSettings, RbfState};
