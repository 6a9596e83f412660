//! Any controller of the experiment's registry, built for the experiment.

use crate::error::{Result, input};
use crate::loaded::LoadedExperiment;
use crate::registry::ControllerKind;
use crate::runnable::Runnable;
use crate::setup::Setup;

/// Build controller `kind` of the experiment's registry ([`LoadedExperiment::registry`]) for the experiment.
pub fn build(kind: ControllerKind, le: &LoadedExperiment, setup: &mut Setup) -> Result<Box<dyn Runnable>> {
    let entry = le.registry.get(kind).ok_or_else(|| {
        input!("{}: unknown controller `{kind}`; choose from {}", le.path.display(), le.registry.names())
    })?;
    if !entry.task_space() && le.exp.task.is_some() {
        return Err(input!(
            "{}: controller `{kind}` tracks joints only; task space (`[task]`) runs with `ilnn`",
            le.path.display()
        ));
    }
    entry.build(le, setup)
}
