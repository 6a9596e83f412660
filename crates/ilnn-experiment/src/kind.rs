//! A controller's kind: its name, a handle into a registry.

use std::fmt;

/// A controller an experiment can run, by its name on the command line and in outputs: a handle into a
/// [`crate::Registry`] (`Registry::parse` finds one by name).
///
/// ```
/// use ilnn_experiment::{ControllerKind, Registry};
/// assert_eq!(Registry::builtin().parse("pd-ilc"), Ok(ControllerKind::PD_ILC));
/// assert_eq!(ControllerKind::of::<ilnn_experiment::baselines::Pd>(), ControllerKind::PD);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ControllerKind(&'static str);

impl ControllerKind {
    /// The iterative learning neural network controller.
    pub const ILNN: ControllerKind = ControllerKind("ilnn");

    /// The kind named `name` (the built-in constants).
    pub(crate) const fn named(name: &'static str) -> Self {
        ControllerKind(name)
    }

    /// The kind of baseline `B` (its [`ilnn_core::Baseline::NAME`]).
    pub fn of<B: ilnn_core::Baseline>() -> Self {
        ControllerKind(B::NAME)
    }

    /// Its name on the command line and in outputs.
    pub fn name(self) -> &'static str {
        self.0
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}
