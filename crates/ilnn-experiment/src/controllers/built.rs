//! A controller built for an experiment, with what its build derived.

use crate::controllers::runnable::Runnable;
use crate::kind::ControllerKind;
use crate::setup::report::SetupReport;

/// A controller built for an experiment, and what its build derived.
pub struct Built {
    /// Which controller it is.
    pub kind: ControllerKind,
    /// The controller.
    pub controller: Box<dyn Runnable>,
    /// What was derived.
    pub report: SetupReport,
}
