//! MuJoCo's two-link arm against the core's analytic model, the plant conformance check, determinism, and
//! the plant's errors for bad models and settings.

use std::path::PathBuf;

use ilnn::core::plants::testing::check_plant;
use ilnn::core::{ArmDynamics, Plant, PlantError, TwoLinkArm, TwoLinkParams};
use ilnn::mujoco::{ModelSource, MujocoError, MujocoPlant, MujocoPlantOptions};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn model(name: &str) -> ModelSource {
    ModelSource::Path(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models").join(name))
}

fn urdf_opts() -> MujocoPlantOptions {
    MujocoPlantOptions {
        gravity: Some([0.0, 0.0, -9.8]),
        timestep: Some(1e-3),
        disable_contacts: true,
        ..Default::default()
    }
}

fn agrees_with_analytic(plant: &mut MujocoPlant) {
    let mut analytic = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (mut ma, mut mm, mut ba, mut bm) = ([0.0; 4], [0.0; 4], [0.0; 2], [0.0; 2]);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let q = [rng.random_range(-3.1..3.1), rng.random_range(-3.1..3.1)];
        let qd = [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)];
        analytic.mass_matrix(&q, &mut ma);
        plant.mass_matrix(&q, &mut mm);
        analytic.bias_forces(&q, &qd, &mut ba);
        plant.bias_forces(&q, &qd, &mut bm);
        for i in 0..4 {
            worst.0 = worst.0.max((ma[i] - mm[i]).abs());
        }
        for i in 0..2 {
            worst.1 = worst.1.max((ba[i] - bm[i]).abs());
        }
    }
    assert!(worst.0 < 1e-9 && worst.1 < 1e-9, "max |ΔM| = {:e}, max |Δb| = {:e}", worst.0, worst.1);
}

#[test]
fn mjcf_arm_matches_the_analytic_model() {
    let mut plant = MujocoPlant::load(&model("two_link_arm.xml"), &MujocoPlantOptions::default()).unwrap();
    assert_eq!(plant.joints().iter().map(|j| j.name.as_str()).collect::<Vec<_>>(), ["shoulder", "elbow"]);
    agrees_with_analytic(&mut plant);
}

#[test]
fn urdf_arm_matches_the_analytic_model() {
    let mut plant = MujocoPlant::load(&model("two_link_arm.urdf"), &urdf_opts()).unwrap();
    assert_eq!(plant.joints().len(), 2);
    assert_eq!(plant.input_limits(), Some(vec![(-300.0, 300.0); 2]), "effort limits from the URDF");
    agrees_with_analytic(&mut plant);
}

#[test]
fn mujoco_plant_passes_the_conformance_check() {
    for (name, opts) in [("two_link_arm.xml", MujocoPlantOptions::default()), ("two_link_arm.urdf", urdf_opts())] {
        let mut plant = MujocoPlant::load(&model(name), &opts).unwrap();
        check_plant(&mut plant, &[0.2, -0.3, 0.1, 0.0], 20.0, 300).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn free_motion_follows_the_analytic_arm_closely() {
    // Not exact (MuJoCo integrates semi-implicit Euler at 1 ms, the analytic arm RK4), but close over 0.2 s.
    let mut plant = MujocoPlant::load(&model("two_link_arm.xml"), &MujocoPlantOptions::default()).unwrap();
    let mut arm = TwoLinkArm::new(TwoLinkParams { substeps: 4, ..Default::default() }).unwrap();
    let x0 = [0.3, -0.2, 0.0, 0.0];
    plant.reset(&x0).unwrap();
    arm.reset(&x0).unwrap();
    for _ in 0..200 {
        plant.step(&[10.0, 2.0]).unwrap();
        arm.step(&[10.0, 2.0]).unwrap();
    }
    let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
    plant.state(&mut a);
    arm.state(&mut b);
    assert!((a[0] - b[0]).abs() < 2e-3 && (a[1] - b[1]).abs() < 2e-3, "{a:?} vs {b:?}");
}

#[test]
fn control_period_substeps_and_saturation() {
    let opts = MujocoPlantOptions { control_period: Some(0.005), ..Default::default() };
    let mut plant = MujocoPlant::load(&model("two_link_arm.xml"), &opts).unwrap();
    assert_eq!(plant.substeps(), 5);
    plant.reset(&[0.0; 4]).unwrap();
    let info = plant.step(&[500.0, -10.0]).unwrap();
    assert_eq!(info.saturated, 1, "500 N·m exceeds ctrlrange ±300");
    assert_eq!(plant.data().ctrl(), &[300.0, -10.0]);
    assert!((plant.data().time() - 0.005).abs() < 1e-12);
    let bad = MujocoPlantOptions { control_period: Some(0.0015), ..Default::default() };
    let e = MujocoPlant::load(&model("two_link_arm.xml"), &bad).err().unwrap();
    assert!(matches!(e, MujocoError::ControlPeriod { .. }), "{e}");
}

#[test]
fn divergence_is_an_error_not_nan() {
    let mut plant = MujocoPlant::load(&model("two_link_arm.xml"), &MujocoPlantOptions::default()).unwrap();
    plant.reset(&[0.0; 4]).unwrap();
    assert!(matches!(plant.step(&[f64::NAN, 0.0]), Err(PlantError::NonFiniteInput { index: 0, .. })));
    // An absurd velocity makes MuJoCo warn (bad qacc/qvel): reported, never silent.
    let e = plant.reset(&[0.0, 0.0, 1e300, 0.0]).and_then(|_| {
        for _ in 0..10 {
            plant.step(&[0.0, 0.0])?;
        }
        Ok(())
    });
    assert!(e.is_err(), "expected a simulator error");
}

#[test]
fn bad_models_and_joints_give_clear_errors() {
    let opts = MujocoPlantOptions::default();
    let e = MujocoPlant::load(&model("missing.xml"), &opts).err().unwrap().to_string();
    assert!(e.contains("missing.xml") && e.contains("not found"), "{e}");
    let e = MujocoPlant::load(&ModelSource::Xml("<mujoco><worldbody><body></mujoco>".into()), &opts).err().unwrap();
    assert!(matches!(e, MujocoError::ModelLoad { .. }), "{e}");
    assert!(!e.to_string().contains('\n'));
    let named = MujocoPlantOptions { joints: Some(vec!["wrist".into()]), ..Default::default() };
    let e = MujocoPlant::load(&model("two_link_arm.xml"), &named).err().unwrap().to_string();
    assert!(e.contains("`wrist`") && e.contains("shoulder, elbow"), "{e}");
    let no_motor =
        r#"<mujoco><worldbody><body><joint name="j" type="hinge"/><geom size="0.1"/></body></worldbody></mujoco>"#;
    let e = MujocoPlant::load(
        &ModelSource::Xml(no_motor.into()),
        &MujocoPlantOptions { joints: Some(vec!["j".into()]), ..Default::default() },
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("`j` has no motor actuator"), "{e}");
    let e = MujocoPlant::load(&ModelSource::Xml(no_motor.into()), &opts).err().unwrap();
    assert_eq!(e, MujocoError::NoControlledJoints);
}
