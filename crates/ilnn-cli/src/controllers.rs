//! Building a controller by name from an experiment's sections.

use ilnn_core::{ComputedTorque, Controller, Ilnn, IlnnSettings, NominalG, NominalModel, Pd, PdIlc, Plant, Rbf};
use ilnn_mujoco::{ModelSource, MujocoPlant};

use crate::config::LoadedExperiment;
use crate::run::{Setup, in_file};

/// The controllers `ilnn compare` knows, in their default order.
pub const NAMES: [&str; 5] = ["ilnn", "rbf", "pd", "pd-ilc", "ct"];

/// Build controller `name` (`ilnn`, `rbf`, `pd`, `pd-ilc`, `ct`) for the experiment.
pub fn build(name: &str, le: &LoadedExperiment, setup: &mut Setup) -> anyhow::Result<Box<dyn Controller>> {
    if name != "ilnn" && le.exp.task.is_some() {
        anyhow::bail!(
            "{}: controller `{name}` tracks joints only; task space (`[task]`) runs with `ilnn`",
            le.path.display()
        );
    }
    Ok(match name {
        "ilnn" => {
            let (settings, along) = ilnn_settings(le, setup)?;
            let mut ilnn = Ilnn::new(settings, &setup.reference).map_err(|e| in_file(le, e))?;
            if let Some((diagonal, scale)) = along {
                let model = MujocoPlant::load(&ModelSource::Path(le.model_path()), &le.plant_options())
                    .map_err(|e| in_file(le, e))?;
                ilnn.set_nominal_model(Box::new(ModelNominal { plant: model, diagonal }), scale);
            }
            Box::new(ilnn)
        }
        _ => baseline(name, le, &setup.reference)?,
    })
}

/// A baseline controller by name.
fn baseline(name: &str, le: &LoadedExperiment, r: &ilnn_core::Reference) -> anyhow::Result<Box<dyn Controller>> {
    let b = &le.exp.baselines;
    Ok(match name {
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

/// The ILNN's validated settings for the experiment's plant (a `model` nominal derived from it at the
/// initial posture), with `(diagonal, scale)` when `nominal.along_path` asks for the model along the path;
/// sets `setup.margin`, the sample-rate margin against the plant's true input matrix there.
pub fn ilnn_settings(le: &LoadedExperiment, setup: &mut Setup) -> anyhow::Result<(IlnnSettings, Option<(bool, f64)>)> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let mut cfg = le.exp.controller.clone();
    let q0: Vec<f64> = setup.x0[setup.x0.len() - 2 * m..setup.x0.len() - m].to_vec();
    let along = match cfg.nominal {
        NominalG::Model { along_path: true, diagonal, scale } => Some((diagonal, scale)),
        _ => None,
    };
    let plant = &mut setup.plant;
    cfg.resolve_nominal(|diagonal| plant.input_matrix(&q0, diagonal));
    let settings = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    let g_true = setup.plant.input_matrix(&q0, false);
    setup.margin = settings
        .sample_rate_margin(&setup.reference, &g_true, setup.plant.sample_period())
        .map_err(|e| in_file(le, e))?;
    Ok((settings, along))
}

/// `nominal.along_path`: the model's input matrix at the measured posture (a separate model instance).
struct ModelNominal {
    plant: MujocoPlant,
    diagonal: bool,
}

impl NominalModel for ModelNominal {
    fn input_matrix(&mut self, x: &[f64], out: &mut [f64]) {
        let m = self.plant.input_dim();
        let q = &x[x.len() - 2 * m..x.len() - m];
        for (o, v) in out.iter_mut().zip(self.plant.input_matrix(q, self.diagonal).into_iter().flatten()) {
            *o = v;
        }
    }
}
