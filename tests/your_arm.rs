//! Integration tests of an arm written the way a user of the library writes them: an experiment file, a
//! number of trials, an assertion on the error. (`ilnn-experiment` is the only import.)

use ilnn_experiment::{ControllerKind, Experiment, ExperimentConfig, IlnnState, PlantConfig, ReferenceSpec, Silent};

/// The README's example: the demo arm tracks its 2 s reach within 1e-4 rad after 20 trials.
#[test]
fn the_two_link_arm_tracks_its_reach_within_1e4_rad_after_20_trials() -> ilnn_experiment::Result<()> {
    let outcome = Experiment::from_file("examples/two_link.toml")?.with_trials(20).run()?;
    assert!(!outcome.diverged());
    assert!(outcome.final_error().unwrap() < 1e-4, "errors per trial: {:?}", outcome.errors());
    Ok(())
}

/// An experiment built in code runs exactly as the same experiment written as a file: a key left at its
/// default counts as not given in both (so the gains are chosen from the model in both).
#[test]
fn an_experiment_built_in_code_is_the_same_as_its_file() {
    let mut plant = PlantConfig::new("../models/two_link_arm.xml");
    plant.options.control_period = Some(0.002);
    let reference = ilnn_experiment::ExperimentConfig::new(
        plant,
        ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![0.5, -0.4] },
    );
    let config = ExperimentConfig { trials: 4, ..reference };
    let in_code = Experiment::from_config(&config, "examples").unwrap().run().unwrap();
    let text = r#"
        trials = 4
        [plant]
        model = "../models/two_link_arm.xml"
        control_period = 0.002
        [reference]
        kind = "rest_to_rest"
        duration = 1.0
        start = [0.0, 0.0]
        goal = [0.5, -0.4]
    "#;
    let from_text = Experiment::from_toml(text, "examples").unwrap().run().unwrap();
    let bits = |o: &ilnn_experiment::Outcome| o.errors().unwrap().iter().map(|e| e.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&in_code), bits(&from_text));
    assert_eq!(in_code.summary().gains.as_ref().map(|g| g.omega), from_text.summary().gains.as_ref().map(|g| g.omega));
    assert!(in_code.summary().gains.is_some(), "the gains were chosen from the model");
    // The learned state comes back typed.
    let state: IlnnState = in_code.learned_state().unwrap();
    assert_eq!(state.samples, 500);
}

/// A comparison in a test: the ILNN learns, PD feedback does not, on the same arm and trials.
#[test]
fn the_ilnn_ends_far_below_pd_feedback() {
    let exp = Experiment::from_file("examples/two_link.toml").unwrap().with_trials(5);
    let cmp = exp.compare(&[ControllerKind::ILNN, ControllerKind::PD], &mut Silent).unwrap();
    let ilnn = cmp.get(ControllerKind::ILNN).unwrap().final_error().unwrap();
    let pd = cmp.get(ControllerKind::PD).unwrap();
    let pd_errors = pd.errors().unwrap();
    assert!(pd_errors.windows(2).all(|w| w[0] == w[1]), "PD does not learn: {pd_errors:?}");
    assert!(ilnn < 0.1 * pd.final_error().unwrap(), "ilnn {ilnn:e}, pd {pd_errors:?}");
    assert!(pd.state_json().is_none());
}

/// Nothing is written unless asked; asked, the folder holds what `ilnn run` writes.
#[test]
fn outputs_are_written_only_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let outcome = Experiment::from_file("examples/two_link.toml").unwrap().with_trials(2).run().unwrap();
    assert!(outcome.saved_to().is_none());
    let out = outcome.write(&dir.path().join("run"), false).unwrap();
    for f in ["summary.json", "trials.csv", "state.json", "checkpoint.json", "experiment.toml", "learning_curve.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let e = outcome.write(&out, false).unwrap_err();
    assert!(e.is_input() && e.to_string().contains("pass --force"), "{e}");
}
