//! The plant's own loop model (a linearisation of one control period, `ilnn_core::analysis::linearise`) against the
//! hand model (`A = T G Ĝ⁺` held over the period): they agree on the demo arm, which has no damping, and part
//! on dm_control's reacher, whose joint damping is 0.5–1.1 times `M/T` at its 20 ms step.

use std::path::Path;

use ilnn::core::analysis::linearise::linearise_period;
use ilnn::core::{IlnnConfig, NominalG, Plant, Reference, ReferenceSpec};
use ilnn::mujoco::{ActuatorMode, ModelSource, MujocoPlant, MujocoPlantOptions};

/// `(hand, plant)` margins of the default ILNN with the automatic gains' family at `ωT = 0.135` (the choice
/// on an undamped arm) and the exact nominal at `start`.
fn both(model: &Path, joints: &[&str], actuators: ActuatorMode, start: Vec<f64>) -> (f64, f64, f64, f64) {
    let opts = MujocoPlantOptions {
        actuators,
        joints: Some(joints.iter().map(|j| j.to_string()).collect()),
        ..Default::default()
    };
    let mut plant = MujocoPlant::load(&ModelSource::Path(model.to_path_buf()), &opts).unwrap();
    let (n, t) = (plant.input_dim(), plant.sample_period());
    let goal: Vec<f64> = start.iter().map(|q| q + 0.3).collect();
    let reference: Reference =
        ReferenceSpec::RestToRest { duration: 1.0, start: start.clone(), goal }.build(t, Path::new(".")).unwrap();
    let rows = plant.input_matrix(&start, false).unwrap();
    let w = 0.135 / t;
    let mut cfg = IlnnConfig { nominal: NominalG::Matrix { rows: rows.clone() }, ..IlnnConfig::default() };
    cfg.formulation =
        ilnn::core::Formulation::Composite { lambda: vec![w; n], kp: vec![w * w; n], kd: vec![2.0 * w; n] };
    cfg.gamma = vec![2.5 * w; n];
    cfg.gamma_f = vec![2.5 * w; n];
    // The projection band around the nominal, as an experiment sets it when the file gives none.
    if let Some(band) = cfg.validate(n, n).unwrap().band_around_nominal() {
        cfg.sv_band = band;
    }
    let settings = cfg.validate(n, n).unwrap();
    let hand = settings.sample_rate_margin_with(&reference, &rows, t, plant.velocity_weight()).unwrap().unwrap();
    let mut x0 = vec![0.0; 2 * n];
    reference.state_at(0, &mut x0);
    let (f, b) = linearise_period(&mut plant, &x0, &vec![0.0; n]).unwrap();
    let sampled = settings.sampled_margin(&reference, f, &b).unwrap().unwrap();
    assert_eq!(sampled.model, ilnn::core::LoopModel::Plant);
    (hand.contraction, sampled.contraction, hand.pole_radius, sampled.pole_radius)
}

#[test]
fn on_the_undamped_demo_arm_the_plant_model_is_the_hand_model() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (hc, pc, hr, pr) =
        both(&root.join("models/two_link_arm.xml"), &["shoulder", "elbow"], ActuatorMode::Model, vec![0.0, 0.0]);
    assert!((pc / hc - 1.0).abs() < 0.02, "contraction: plant {pc} vs hand {hc}");
    assert!((pr / hr - 1.0).abs() < 0.02, "pole radius: plant {pr} vs hand {hr}");
}

#[test]
fn on_the_damped_reacher_the_plant_model_sees_the_slower_loop() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reacher = root.join(".deps/dm_control-1.0.50/dm_control/suite/reacher.xml");
    assert!(reacher.is_file(), "run `make peers` (part of `make test`) to provision the peer models");
    let (hc, pc, _, pr) = both(&reacher, &["shoulder", "wrist"], ActuatorMode::Motors, vec![0.0, 0.0]);
    // The hand model predicts the undamped 0.28; with the damping the loop contracts by about 0.87 a trial
    // (tests/peers.rs holds the measured 0.74 of a run within 2x of the run's prediction).
    assert!(hc < 0.3 && pc > 0.8 && pc < 0.95, "plant {pc} vs hand {hc}");
    assert!(pr < 1.0, "the feedback is still stable: {pr}");
}

/// Arm 13 of `crates/ilnn-cli/tests/random_arms.rs`'s damped arms: four joints at 1 ms, links from 1.55 kg to
/// 0.11 kg (1:14), joint damping 0.07 I/T, friction loss 0.024 N·m, no gravity.
const LIGHT_LINKED: &str = r#"<mujoco model="damped"><option timestep="0.001" gravity="0 0 0"><flag contact="disable"/></option><worldbody>
<body name="link0" pos="0 0 0"><joint name="j0" type="hinge" axis="0 0 1" damping="11.533434063018507" frictionloss="0.02441402467416406"/><geom type="capsule" fromto="0 0 0 0.5709895747701996 0 0" size="0.02" mass="1.552428505743201"/>
<body name="link1" pos="0.5709895747701996 0 0"><joint name="j1" type="hinge" axis="0 1 0" damping="0.33623219792068826" frictionloss="0.02441402467416406"/><geom type="capsule" fromto="0 0 0 0.15186555014258715 0 0" size="0.02" mass="0.6397791659672291"/>
<body name="link2" pos="0.15186555014258715 0 0"><joint name="j2" type="hinge" axis="0 0 1" damping="0.9956580501444994" frictionloss="0.02441402467416406"/><geom type="capsule" fromto="0 0 0 0.4070853564197029 0 0" size="0.02" mass="0.26366262903022963"/>
<body name="link3" pos="0.4070853564197029 0 0"><joint name="j3" type="hinge" axis="0 1 0" damping="0.775288904471596" frictionloss="0.02441402467416406"/><geom type="capsule" fromto="0 0 0 0.5595680605156492 0 0" size="0.02" mass="0.10865934004280056"/>
</body></body></body></body></worldbody></mujoco>"#;

/// The plant's loop is linearised at postures along the reference and the modelled trials step through
/// them (`MODEL_POSTURES`, a time-varying lifted loop). On the light-linked arm with the gains chosen at every
/// posture, the start posture's loop alone models a contraction of 0.28 per trial over the run's own pairs of
/// trials, 2.1 times faster than the run's 0.59 (0.02 over its own pairs, 28 times); through the postures the
/// model gives 0.48 over the run's pairs (0.35 over its own), within 2x.
#[test]
fn along_the_path_the_time_varying_loop_model_sees_what_the_start_posture_misses() {
    use ilnn_experiment::plumbing::{MODEL_POSTURES, ilnn_settings, setup};
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("light.xml");
    std::fs::write(&model, LIGHT_LINKED).unwrap();
    let text = format!(
        "trials = 30\n[plant]\nmodel = {model:?}\nactuators = \"motors\"\n[reference]\nkind = \"rest_to_rest\"\n\
         duration = 1.0\nstart = [-0.0007118223082747122, -0.3201984019280406, -0.2563419907878912, 0.1941185830902874]\n\
         goal = [0.21396326290499923, 0.15530592765692208, -0.4689259730248406, 0.5255394164276138]\n"
    );
    let exp = ilnn_experiment::Experiment::from_toml(&text, dir.path()).unwrap();
    let le = exp.loaded();
    let mut s = setup(le).unwrap();
    let report = ilnn_settings(le, &mut s).unwrap().report;
    let lm = report.ilnn.and_then(|i| i.loop_model).expect("a loop model");
    assert_eq!(lm.loops.len(), MODEL_POSTURES);
    // The postures' loops differ (the feedback's gains are the same; the plant is not).
    assert!((&lm.loops[0].phi - &lm.loops[2].phi).norm() > 1e-6 * lm.loops[0].phi.norm());

    let outcome = exp.run().unwrap();
    let summary = outcome.summary();
    let measured = summary.measured_contraction.expect("a measured contraction");
    let (_, first) = outcome.log().traces.iter().find(|(i, _)| *i == 0).expect("trial 0's trace");
    // Over the same pairs of trials as the measured figure.
    let trials = outcome.trials().unwrap();
    let pairs = ilnn_core::trial::metrics::measured_pairs(&trials, s.reference.intervals());
    let over = pairs.paired_trials();
    assert!(!over.is_empty() && over.len() == summary.measured_contraction_pairs, "{over:?}");
    let along = lm.modelled_contraction(first, 30, over).expect("modelled").0;
    assert_eq!(Some(along), summary.modelled_contraction, "the run reports the time-varying figure");
    let mut start_only = lm.clone();
    start_only.loops.truncate(1);
    let start = start_only.modelled_contraction(first, 30, over).expect("modelled").0;
    // Each model's trials over their own pairs (above ten times their own lowest error): the start posture's
    // loop alone settles within a few trials at a rate far from the run's.
    let (along_own, start_own) = (
        lm.modelled_contraction(first, 30, &[]).expect("modelled").0,
        start_only.modelled_contraction(first, 30, &[]).expect("modelled").0,
    );
    eprintln!(
        "measured {measured:.3}; over the same pairs modelled along the path {along:.3}, at the start posture \
         alone {start:.3}; over their own pairs {along_own:.3} and {start_own:.3}"
    );
    assert!(measured < 2.0 * along && measured > along / 2.0, "{measured} vs {along}");
    assert!(start < along && measured > 2.0 * start, "the start posture alone: {start} vs {measured}");
    assert!(measured < 2.0 * along_own && measured > 10.0 * start_own, "{along_own} {start_own} vs {measured}");
    // The run's figures: below 1e-4 rad from trial 1, the supremum along the path just below 1.
    assert_eq!(outcome.first_trial_below(1e-4).unwrap(), Some(1));
    let along_path = summary.margin_along_path.expect("a margin along the path").contraction;
    assert!(along_path < 1.0 && along_path > summary.sample_rate_margin.unwrap().contraction);
}
