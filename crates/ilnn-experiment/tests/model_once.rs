//! An experiment compiles its MuJoCo model once: every plant instance it makes (the one that runs, the gain
//! choice a baseline's feedback follows, computed torque's exact model, the ILNN's nominal along a task-space
//! path) is a copy of it, and a copy simulates bit-identically to a fresh parse.
#![cfg(feature = "mujoco")]

use ilnn_experiment::{ControllerKind, Experiment, Silent};

const DEMO: &str = "../../examples/two_link.toml";

#[test]
fn a_comparison_of_every_kind_of_controller_compiles_the_model_once() -> ilnn_experiment::Result<()> {
    let exp = Experiment::from_file(DEMO)?.with_trials(2);
    assert_eq!(exp.loaded().model_cache.loads(), 0, "nothing is compiled before it runs");
    // The ILNN, a baseline whose feedback follows its gain choice, and computed torque with its exact model:
    // three plants, a scratch plant and an exact model, from one compiled model.
    let cmp = exp.compare(&[ControllerKind::PD, ControllerKind::ILNN, ControllerKind::CT], &mut Silent)?;
    assert_eq!(exp.loaded().model_cache.loads(), 1);
    // Copies simulate as a fresh parse does: the same errors as an experiment of its own.
    let alone = Experiment::from_file(DEMO)?.with_trials(2).run_controller(ControllerKind::CT, &mut Silent)?;
    let bits = |o: &ilnn_experiment::Outcome| o.errors().unwrap().iter().map(|e| e.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(cmp.get(ControllerKind::CT).unwrap()), bits(&alone));
    Ok(())
}

#[test]
fn a_task_space_run_compiles_the_model_once() -> ilnn_experiment::Result<()> {
    let exp = Experiment::from_file("../../examples/three_link_task_space.toml")?.with_trials(1);
    exp.run()?;
    assert_eq!(exp.loaded().model_cache.loads(), 1);
    Ok(())
}
