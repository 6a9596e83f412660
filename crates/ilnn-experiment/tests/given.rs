//! What an experiment gives, and what is derived: a gain written in a file is given whatever its value; a
//! gain left at its default in code is chosen from the model, unless pinned with `with_given_gains`; a
//! baseline's key given in its section is kept while the others are derived. On the analytic arm (no MuJoCo).

use ilnn_experiment::{ControllerKind, Experiment, ExperimentConfig, GainOverrides, Silent};

const ARM: &str = "[plant]\nbackend = \"analytic\"\ncontrol_period = 0.001\n[reference]\nkind = \"rest_to_rest\"\n\
                   duration = 0.5\nstart = [0.0, 0.0]\ngoal = [0.3, -0.2]\n";

fn bits(o: &ilnn_experiment::Outcome) -> Vec<u64> {
    o.errors().unwrap().iter().map(|e| e.to_bits()).collect()
}

#[test]
fn a_gain_at_its_default_is_chosen_in_code_unless_pinned_and_pinned_is_as_in_a_file() -> ilnn_experiment::Result<()> {
    let config: ExperimentConfig = toml::from_str(ARM).unwrap();
    // K_p at its default, 400, in code: not given, so chosen with the other four.
    let free = Experiment::from_config(&config, ".")?.with_trials(3).run()?;
    let chosen = free.summary().gains.clone().expect("gains chosen");
    assert_eq!(chosen.chosen.len(), 5, "{:?}", chosen.chosen);
    assert_ne!(chosen.gains.kp, vec![400.0]);
    // Pinned at 400: kept, and the four others chosen around it.
    let pinned = GainOverrides { kp: Some(vec![400.0]), ..Default::default() };
    let kept = Experiment::from_config(&config, ".")?.with_given_gains(&pinned)?.with_trials(3).run()?;
    let g = kept.summary().gains.clone().expect("gains chosen");
    assert_eq!(g.gains.kp, vec![400.0; 2]);
    assert!(!g.chosen.iter().any(|k| k == "controller.formulation.kp"), "{:?}", g.chosen);
    assert_eq!(g.chosen.len(), 4);
    // The file that writes `kp = [400]` runs the same experiment, to the bit.
    let text = format!("{ARM}[controller.formulation]\nkind = \"composite\"\nkp = [400.0]\n");
    let file = Experiment::from_toml(&text, ".")?.with_trials(3).run()?;
    assert_eq!(bits(&file), bits(&kept));
    assert_eq!(file.summary().gains, kept.summary().gains);
    assert_ne!(bits(&file), bits(&free));
    Ok(())
}

#[test]
fn pinning_a_feedback_gain_of_the_literal_formulation_is_refused_by_key() {
    let text = format!("{ARM}[controller.formulation]\nkind = \"literal\"\n");
    let exp = Experiment::from_toml(&text, ".").unwrap();
    let Err(e) = exp.with_given_gains(&GainOverrides { lambda: Some(vec![5.0]), ..Default::default() }) else {
        panic!("a feedback gain of the literal formulation is refused")
    };
    let e = e.to_string();
    assert!(e.contains("`controller.formulation.lambda`") && e.contains("composite"), "{e}");
}

#[test]
fn a_baseline_key_given_is_kept_and_the_others_derived() -> ilnn_experiment::Result<()> {
    let pd = |extra: &str| -> ilnn_experiment::Result<serde_json::Value> {
        let exp = Experiment::from_toml(&format!("{ARM}{extra}"), ".")?.with_trials(1);
        let cmp = exp.compare(&[ControllerKind::PD], &mut Silent)?;
        Ok(cmp.get(ControllerKind::PD).unwrap().summary().baseline_settings.clone().expect("derived"))
    };
    let derived = pd("")?;
    let with_kp = pd("[baselines.pd]\nkp = [123.0]\n")?;
    assert_eq!(with_kp["kp"], serde_json::json!([123.0]));
    // K_d is derived in both, from the same bandwidth and inertia, and is not the default 40.
    assert_eq!(with_kp["kd"], derived["kd"]);
    assert_ne!(derived["kd"], serde_json::json!([40.0]));
    assert_ne!(derived["kp"], serde_json::json!([123.0]));
    Ok(())
}

#[test]
fn a_gain_written_as_one_number_is_that_number_for_every_coordinate() -> ilnn_experiment::Result<()> {
    let run = |extra: &str| -> ilnn_experiment::Result<Vec<u64>> {
        let exp = Experiment::from_toml(&format!("{ARM}{extra}"), ".")?.with_trials(2);
        let cmp = exp.compare(&[ControllerKind::ILNN, ControllerKind::PD], &mut Silent)?;
        Ok(cmp.outcomes().iter().flat_map(bits).collect())
    };
    let lists = run("[controller]\ngamma = [60.0]\ndeadzone = [2e-4]\n[baselines.pd]\nkp = [123.0]\n")?;
    let scalars = run("[controller]\ngamma = 60\ndeadzone = 2e-4\n[baselines.pd]\nkp = 123\n")?;
    assert_eq!(scalars, lists);
    let Err(e) = Experiment::from_toml(&format!("{ARM}[baselines.pd]\nkp = \"high\"\n"), ".") else {
        panic!("a gain that is not a number is refused")
    };
    assert!(e.to_string().contains("a number or a list of numbers"), "{e}");
    Ok(())
}
