//! Building a controller by name from an experiment's sections.

use ilnn_core::{ComputedTorque, Controller, Ilnn, Pd, PdIlc, Plant, Rbf};
use ilnn_mujoco::{ModelSource, MujocoPlant};

use crate::config::LoadedExperiment;
use crate::run::{Setup, in_file};

/// The controllers `ilnn compare` knows, in their default order.
pub const NAMES: [&str; 5] = ["ilnn", "rbf", "pd", "pd-ilc", "ct"];

/// Build controller `name` (`ilnn`, `rbf`, `pd`, `pd-ilc`, `ct`) for the experiment.
pub fn build(name: &str, le: &LoadedExperiment, setup: &Setup) -> anyhow::Result<Box<dyn Controller>> {
    let r = &setup.reference;
    let dof = setup.plant.input_dim();
    let b = &le.exp.baselines;
    Ok(match name {
        "ilnn" => {
            let settings = le.exp.controller.validate(dof, dof).map_err(|e| in_file(le, e))?;
            Box::new(Ilnn::new(settings, r).map_err(|e| in_file(le, e))?)
        }
        "rbf" => Box::new(Rbf::new(&b.rbf, r).map_err(|e| in_file(le, e))?),
        "pd" => Box::new(Pd::new(&b.pd, r).map_err(|e| in_file(le, e))?),
        "pd-ilc" => Box::new(PdIlc::new(&b.pd_ilc, r).map_err(|e| in_file(le, e))?),
        "ct" => {
            // The exact model: a second instance of the same MuJoCo model and options.
            let model = MujocoPlant::load(&ModelSource::Path(le.model_path()), &le.plant_options())
                .map_err(|e| in_file(le, e))?;
            Box::new(ComputedTorque::new(&b.ct, r, Box::new(model)).map_err(|e| in_file(le, e))?)
        }
        other => anyhow::bail!("unknown controller `{other}`; choose from {}", NAMES.join(", ")),
    })
}
