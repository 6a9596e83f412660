//! The plant's own loop model (a linearisation of one control period, `ilnn_core::linearise`) against the
//! hand model (`A = T G Ĝ⁺` held over the period): they agree on the demo arm, which has no damping, and part
//! on dm_control's reacher, whose joint damping is 0.5–1.1 times `M/T` at its 20 ms step.

use std::path::Path;

use ilnn::core::linearise::linearise_period;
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
