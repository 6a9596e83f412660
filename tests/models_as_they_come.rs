//! `[plant] actuators = "motors"`, `integrator` and friends on models written as public packages write them:
//! position servos replaced by torque motors (limits from the joint's `actuatorfrcrange` or the servo's
//! `forcerange`), joints without actuators given one, other actuators left alone, ball joints refused by name.

use ilnn::core::Plant;
use ilnn::mujoco::{ActuatorMode, Integrator, ModelSource, MujocoError, MujocoPlant, MujocoPlantOptions};

/// A Menagerie-style arm: a position servo with a force range on `a`, a joint force range and a position
/// servo on `b`, nothing on `c`, a free-swinging ball joint `d`, and a velocity actuator on a tendon.
const ARM: &str = r#"<mujoco><option timestep="0.002"/><worldbody>
  <body><joint name="a" type="hinge" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/>
  <body pos="0.3 0 0"><joint name="b" type="hinge" axis="0 1 0" actuatorfrcrange="-7 7"/>
    <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/>
  <body pos="0.3 0 0"><joint name="c" type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02" mass="0.5"/>
  <body pos="0.2 0 0"><joint name="d" type="ball"/><geom size="0.03" mass="0.1"/></body></body></body></body>
</worldbody>
<tendon><fixed name="t"><joint joint="c" coef="1"/></fixed></tendon>
<actuator>
  <position name="servo_a" joint="a" kp="100" forcerange="-20 20" forcelimited="true" ctrlrange="-3 3"/>
  <position name="servo_b" joint="b" kp="50" ctrlrange="-2 2"/>
  <velocity name="tendon_v" tendon="t" kv="1"/>
</actuator></mujoco>"#;

fn opts(joints: &[&str], actuators: ActuatorMode) -> MujocoPlantOptions {
    MujocoPlantOptions { joints: Some(joints.iter().map(|s| s.to_string()).collect()), actuators, ..Default::default() }
}

#[test]
fn servos_become_torque_motors_with_their_limits_and_bare_joints_get_one() {
    let src = ModelSource::Xml(ARM.into());
    // As the model comes, the servos are not motors: a clear error that names the fix.
    let Err(e) = MujocoPlant::load(&src, &opts(&["a", "b", "c"], ActuatorMode::Model)) else { panic!("loads") };
    assert!(matches!(e, MujocoError::NotMotor { .. }) && e.to_string().contains("actuators = \"motors\""), "{e}");
    let mut plant = MujocoPlant::load(&src, &opts(&["a", "b", "c"], ActuatorMode::Motors)).unwrap();
    let j = plant.joints();
    assert_eq!(j.iter().map(|j| j.torque_per_ctrl).collect::<Vec<_>>(), vec![1.0, 1.0, 1.0]);
    // a: the servo's forcerange; b: the joint's actuatorfrcrange; c: a new, unlimited motor.
    assert_eq!(j[0].torque_limits(), Some((-20.0, 20.0)));
    assert_eq!(j[1].torque_limits(), Some((-7.0, 7.0)));
    assert_eq!(j[2].torque_limits(), None);
    assert_eq!(j[2].actuator_name, "c_motor");
    // The tendon's velocity actuator is still there, untouched, and the model keeps its bias-free motors:
    // a torque of 1 N·m on `a` from rest accelerates it by M⁻¹ (no servo pulling back).
    let m = plant.model();
    assert_eq!(m.ffi().nu, 4);
    plant.reset(&[0.0; 6]).unwrap();
    plant.step(&[1.0, 0.0, 0.0]).unwrap();
    let mut x = [0.0; 6];
    plant.state(&mut x);
    assert!(x[3] > 0.0, "a torque motor turns joint a: {x:?}");
}

#[test]
fn a_ball_joint_cannot_take_a_torque_motor_and_is_named() {
    let src = ModelSource::Xml(ARM.into());
    let Err(e) = MujocoPlant::load(&src, &opts(&["a", "d"], ActuatorMode::Motors)) else { panic!("loads") };
    assert!(matches!(&e, MujocoError::UnsupportedJoint { joint, kind } if joint == "d" && kind == "ball"), "{e}");
}

#[test]
fn the_integrator_override_changes_the_sampled_kinematics() {
    let src = ModelSource::Xml(ARM.into());
    let euler = MujocoPlant::load(&src, &opts(&["a"], ActuatorMode::Motors)).unwrap();
    assert_eq!(euler.velocity_weight(), 1.0);
    let rk4 = MujocoPlant::load(
        &src,
        &MujocoPlantOptions { integrator: Some(Integrator::Rk4), ..opts(&["a"], ActuatorMode::Motors) },
    )
    .unwrap();
    assert_eq!(rk4.velocity_weight(), 0.5);
    // Euler with 4 steps per sample: (1 + 1/4)/2.
    let sub = MujocoPlant::load(
        &src,
        &MujocoPlantOptions { control_period: Some(0.008), ..opts(&["a"], ActuatorMode::Motors) },
    )
    .unwrap();
    assert_eq!(sub.velocity_weight(), 0.625);
}

#[test]
fn a_singular_mass_matrix_is_an_error_not_the_identity() {
    // Two hinges on one body about the same axis: M = [[I, I], [I, I]] is singular.
    let xml = r#"<mujoco><worldbody><body><joint name="a" type="hinge" axis="0 0 1"/><joint name="b" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/></body></worldbody></mujoco>"#;
    let mut plant = MujocoPlant::load(&ModelSource::Xml(xml.into()), &opts(&["a", "b"], ActuatorMode::Motors)).unwrap();
    let Err(e) = plant.input_matrix(&[0.0, 0.0], false) else { panic!("a singular M was inverted") };
    assert!(matches!(e, MujocoError::SingularMass { .. }), "{e}");
    assert!(e.to_string().contains("controller.nominal"), "{e}");
    // The diagonal form is invertible and stays available.
    assert!(plant.input_matrix(&[0.0, 0.0], true).is_ok());
}
