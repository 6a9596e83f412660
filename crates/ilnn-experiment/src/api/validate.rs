//! Everything `run` and `compare` would check, without simulating, and every problem found, not only the
//! first.

use ilnn_core::ConfigError;

use crate::config::loaded::LoadedExperiment;
use crate::controllers::registry::Registry;
use crate::error::ExperimentError;
use crate::setup::experiment_setup::{Setup, in_file, setup_with};
use crate::setup::ilnn_setup::ilnn_settings;
use crate::setup::report::SetupReport;

/// Check the experiment as `run` and `compare` would: its files, joints, ranges, kernels, control period and
/// every controller's settings. `Ok`: the set-up `run` would use, with what the ILNN's build derives (its
/// gains and margin); `Err`: every problem, each naming its file and key (and carrying them: [`ExperimentError::key`]).
pub fn validate(le: &LoadedExperiment) -> Result<(Setup, SetupReport), Vec<ExperimentError>> {
    validate_with(le, &Registry::builtin())
}

/// [`validate`] for the controllers of `registry` (a controller of your own crate included).
pub fn validate_with(le: &LoadedExperiment, registry: &Registry) -> Result<(Setup, SetupReport), Vec<ExperimentError>> {
    let mut problems: Vec<ExperimentError> = Vec::new();
    let file = |e: ConfigError| in_file(le, e);
    if let Err(e) = le.validate_top() {
        problems.push(e);
    }
    problems.extend(registry.unknown_sections(&le.exp.baselines).into_iter().map(file));
    // The plant; when it cannot be loaded, go on with the joints and period the file names.
    let plant = le.plant().map_err(|e| problems.push(e)).ok();
    let (mut dof, period) = match &plant {
        Some(p) => (Some(p.tracked()), p.sample_period()),
        None => {
            let p = &le.exp.plant.options;
            (p.joints.as_ref().map(Vec::len), p.control_period.filter(|t| t.is_finite() && *t > 0.0).unwrap_or(1e-3))
        }
    };
    // Each per-coordinate field against the plant's count first, so that the field that is off is the one named.
    let counted = dof.map(|d| le.exp.reference.check_coordinates("reference", d, le.coordinate_name()));
    let reference = match counted {
        Some(Err(e)) => Err(e.into()),
        _ => le.exp.reference.build(period, &le.base),
    };
    match &reference {
        Err(e) => problems.push(in_file(le, e.clone())),
        Ok(r) => match dof {
            Some(d) if d != r.tracked => problems.push(file(ConfigError::new(
                "reference",
                format!("it describes {} joints, the plant controls {d}", r.tracked),
            ))),
            None => dof = Some(r.tracked),
            _ => {}
        },
    }
    let joints = plant.as_ref().map(|p| p.input_dim()).or(dof);
    if let (Some(d), Some(m)) = (dof, joints) {
        let mut cfg = le.exp.controller.clone();
        // A model-derived nominal is checked for its shape only (the plant derives it at run time).
        cfg.resolve_nominal(|_| vec![vec![1.0; m]; d]);
        for e in cfg.problems(d, m) {
            problems.push(in_file(le, e));
        }
    }
    if let Ok(r) = &reference
        && dof == Some(r.tracked)
        && le.exp.task.is_none()
    {
        if let Err(e) = le.initial_state(r) {
            problems.push(e);
        }
        problems.extend(registry.problems(&le.exp.baselines, r).into_iter().map(file));
    }
    if problems.is_empty() {
        // The plant and reference loaded above, set up as `run` does; the ILNN's settings as `run` derives them,
        // for its sample-rate margin (a warning, not a problem).
        let (Some(plant), Ok(reference)) = (plant, reference) else { unreachable!("no problems") };
        match setup_with(le, plant, reference).and_then(|mut s| ilnn_settings(le, &mut s).map(|d| (s, d.report))) {
            Ok((s, mut report)) => {
                // The warnings a run of the ILNN gives.
                if let Some(entry) = registry.get(crate::ControllerKind::ILNN) {
                    report.warnings = entry.warnings(le, &report);
                }
                return Ok((s, report));
            }
            Err(e) => problems.push(e),
        }
    }
    Err(problems)
}
