//! The MuJoCo plant against the plant contract and against independent computations: the conformance check,
//! the state layouts, the input matrix `M⁻¹` against the mass matrix, and in task space `J M⁻¹` against a
//! finite-difference Jacobian of the site's position; and a joint the model lacks refused by name.

use std::path::PathBuf;

use ilnn_core::nalgebra::DMatrix;
use ilnn_core::plants::testing::check_plant;
use ilnn_core::{ArmDynamics, Plant, StateLayout};
use ilnn_mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions, TaskSpace};

fn model(name: &str) -> ModelSource {
    ModelSource::Path(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models").join(name))
}

fn mass(plant: &mut MujocoPlant, q: &[f64]) -> DMatrix<f64> {
    let m = q.len();
    let mut out = vec![0.0; m * m];
    plant.mass_matrix(q, &mut out);
    DMatrix::from_row_slice(m, m, &out)
}

fn rows(g: Vec<Vec<f64>>) -> DMatrix<f64> {
    let (r, c) = (g.len(), g[0].len());
    DMatrix::from_row_iterator(r, c, g.into_iter().flatten())
}

#[test]
fn the_two_link_arm_keeps_the_plant_contract_and_its_input_matrix_inverts_its_mass_matrix() {
    let mut plant = MujocoPlant::load(&model("two_link_arm.xml"), &MujocoPlantOptions::default()).unwrap();
    assert_eq!(plant.state_layout(), StateLayout::joint_space(2));
    assert_eq!(Plant::layout(&plant), Some(StateLayout::joint_space(2)));
    let x0 = plant.state_at_posture(&[0.3, -0.5]);
    assert_eq!(x0, [0.3, -0.5, 0.0, 0.0]);
    check_plant(&mut plant, &x0, 1.0, 50).unwrap();
    for q in [[0.0, 0.0], [0.7, -1.2], [-1.5, 2.0]] {
        let g = rows(plant.input_matrix(&q, false).unwrap());
        let err = (g * mass(&mut plant, &q) - DMatrix::identity(2, 2)).amax();
        assert!(err < 1e-9, "M⁻¹ M − I = {err:e} at {q:?}");
        // The diagonal form inverts the diagonal of M.
        let d = rows(plant.input_matrix(&q, true).unwrap());
        let mm = mass(&mut plant, &q);
        for j in 0..2 {
            assert!((d[(j, j)] * mm[(j, j)] - 1.0).abs() < 1e-12);
        }
        assert_eq!(d[(0, 1)], 0.0);
    }
}

#[test]
fn in_task_space_the_state_is_the_sites_position_then_the_joints_and_the_input_matrix_is_j_m_inverse() {
    let opts = MujocoPlantOptions { task: Some(TaskSpace::at_site("tip", &["x", "z"])), ..Default::default() };
    let mut plant = MujocoPlant::load(&model("three_link_planar.xml"), &opts).unwrap();
    let layout = plant.state_layout();
    assert_eq!(layout, StateLayout::task_space(2, 3));
    assert_eq!((plant.tracked(), plant.state_dim()), (2, 10));
    let q = [0.4, -0.6, 0.9];
    let x0 = plant.state_at_posture(&q);
    assert_eq!(layout.joint_positions(&x0), q);
    // After a reset at x0, the measured state agrees: the site's position where the posture puts it.
    plant.reset(&x0).unwrap();
    let mut x = vec![0.0; 10];
    plant.state(&mut x);
    for i in 0..2 {
        assert!((x[i] - x0[i]).abs() < 1e-12, "{x:?} vs {x0:?}");
    }
    // The planar arm's tip: links 0.6, 0.5, 0.4 m, angles raising it (axes −y), from the shoulder.
    let (c, s) = (|a: f64| a.cos(), |a: f64| a.sin());
    let (a1, a2, a3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let reach_x = 0.6 * c(a1) + 0.5 * c(a2) + 0.4 * c(a3);
    let reach_z = 0.6 * s(a1) + 0.5 * s(a2) + 0.4 * s(a3);
    let x_rest = plant.state_at_posture(&[0.0, 0.0, 0.0]);
    assert!((x0[0] - (x_rest[0] - 1.5 + reach_x)).abs() < 1e-9, "x {} vs {}", x0[0], reach_x);
    assert!((x0[1] - (x_rest[1] + reach_z)).abs() < 1e-9, "z {} vs {}", x0[1], reach_z);
    // J by central differences of the site's position, against J M⁻¹ · M.
    let h = 1e-6;
    let mut jac = DMatrix::zeros(2, 3);
    for j in 0..3 {
        let (mut up, mut down) = (q, q);
        up[j] += h;
        down[j] -= h;
        let (pu, pd) = (plant.state_at_posture(&up), plant.state_at_posture(&down));
        for i in 0..2 {
            jac[(i, j)] = (pu[i] - pd[i]) / (2.0 * h);
        }
    }
    let jm = rows(plant.input_matrix(&q, false).unwrap()) * mass(&mut plant, &q);
    let err = (&jm - &jac).amax();
    assert!(err < 1e-6, "J M⁻¹ M − J = {err:e}\n{jm}\n{jac}");
}

#[test]
fn the_tracked_jacobian_and_its_drift_are_the_sites_by_finite_differences() {
    // The 7-joint arm's flange in x, y, z: J against central differences of the site's position, and
    // J̇ q̇ against the change of J q̇ along q̇ (d/dt (J q̇) at fixed q̇ = J̇ q̇).
    let opts = MujocoPlantOptions { task: Some(TaskSpace::at_site("tip", &["x", "y", "z"])), ..Default::default() };
    let mut plant = MujocoPlant::load(&model("seven_dof_arm.xml"), &opts).unwrap();
    assert_eq!(plant.tracked_layout(), StateLayout::task_space(3, 7));
    let q = [0.3, -0.5, 0.2, -1.6, 0.4, 1.2, -0.3];
    let qd = [0.7, -0.4, 0.9, 0.5, -1.1, 0.6, 0.8];
    let (mut jac, mut drift) = (vec![0.0; 21], vec![0.0; 3]);
    plant.tracked_jacobian(&q, &qd, &mut jac, &mut drift);
    let h = 1e-6;
    let at = |plant: &mut MujocoPlant, q: &[f64]| plant.state_at_posture(q)[..3].to_vec();
    for c in 0..7 {
        let (mut up, mut down) = (q, q);
        up[c] += h;
        down[c] -= h;
        let (pu, pd) = (at(&mut plant, &up), at(&mut plant, &down));
        for r in 0..3 {
            let fd = (pu[r] - pd[r]) / (2.0 * h);
            assert!((jac[r * 7 + c] - fd).abs() < 1e-7, "J[{r},{c}] {} vs {fd}", jac[r * 7 + c]);
        }
    }
    let jq = |plant: &mut MujocoPlant, q: &[f64]| {
        let (mut j, mut d) = (vec![0.0; 21], vec![0.0; 3]);
        plant.tracked_jacobian(q, &qd, &mut j, &mut d);
        (0..3).map(|r| (0..7).map(|c| j[r * 7 + c] * qd[c]).sum::<f64>()).collect::<Vec<f64>>()
    };
    let (mut up, mut down) = (q, q);
    for c in 0..7 {
        up[c] += h * qd[c];
        down[c] -= h * qd[c];
    }
    let (vu, vd) = (jq(&mut plant, &up), jq(&mut plant, &down));
    for r in 0..3 {
        let fd = (vu[r] - vd[r]) / (2.0 * h);
        assert!((drift[r] - fd).abs() < 1e-6 * (1.0 + fd.abs()), "J̇q̇[{r}] {} vs {fd}", drift[r]);
    }
    assert!(drift.iter().map(|d| d.abs()).sum::<f64>() > 0.1, "a moving arm has a drift: {drift:?}");
    // In joint space the tracked coordinates are the joints: J = I, no drift.
    let mut joints = MujocoPlant::load(&model("seven_dof_arm.xml"), &MujocoPlantOptions::default()).unwrap();
    let mut eye = vec![0.0; 49];
    joints.tracked_jacobian(&q, &qd, &mut eye, &mut [0.0; 7]);
    assert!((0..49).all(|i| eye[i] == if i % 8 == 0 { 1.0 } else { 0.0 }));
}

/// The 7-joint arm's flange pose: the orientation coordinates are the rotation vector of `R R_0ᵀ` (against
/// nalgebra's quaternion of it), their rates the derivative of that along the joints' motion, their
/// Jacobian rows and drift those of the rotation vector by central and second differences of positions
/// alone, and the input matrix's rows `J M⁻¹`.
#[test]
fn orientation_coordinates_are_the_rotation_vector_from_the_initial_orientation() {
    use ilnn_core::nalgebra::{Matrix3, Rotation3, UnitQuaternion};
    let q0 = [0.0, 0.3, 0.0, -1.2, 0.0, 1.0, 0.0];
    let axes = ["x", "y", "z", "rx", "ry", "rz"];
    let task = TaskSpace { origin: Some(q0.to_vec()), ..TaskSpace::at_site("tip", &axes) };
    let opts = MujocoPlantOptions { task: Some(task), ..Default::default() };
    let mut plant = MujocoPlant::load(&model("seven_dof_arm.xml"), &opts).unwrap();
    let layout = plant.state_layout();
    assert!((0..6).all(|j| layout.is_rotation(j) == (j >= 3)) && layout.unit() == "m/rad");
    let x0 = plant.state_at_posture(&q0);
    assert!(x0[3..6].iter().all(|v| v.abs() < 1e-12), "zero at the origin: {:?}", &x0[3..6]);
    let orientation = |plant: &mut MujocoPlant, q: &[f64]| {
        let x = plant.state_at_posture(q);
        plant.reset(&x).unwrap();
        let site = plant.model().name_to_id(mujoco_rs::prelude::MjtObjBase::mjOBJ_SITE, "tip").unwrap();
        Matrix3::from_row_slice(&plant.data().site_xmat()[site])
    };
    let r0 = orientation(&mut plant, &q0);
    let q1 = [0.2, 0.2, 0.3, -1.0, -0.4, 1.1, 0.5];
    let r1 = orientation(&mut plant, &q1);
    let want =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r1 * r0.transpose())).scaled_axis();
    let chart = |plant: &mut MujocoPlant, q: &[f64]| plant.state_at_posture(q)[..6].to_vec();
    let y1 = chart(&mut plant, &q1);
    assert!((0..3).all(|i| (y1[3 + i] - want[i]).abs() < 1e-12), "{:?} vs {want}", &y1[3..]);
    // The rates at q̇: the measured state against differences of the chart along q̇.
    let qd = [0.7, -0.4, 0.9, 0.5, -1.1, 0.6, 0.8];
    let mut x = plant.state_at_posture(&q1);
    x[19..26].copy_from_slice(&qd);
    plant.reset(&x).unwrap();
    plant.state(&mut x);
    let h = 1e-6;
    let along = |s: f64| -> Vec<f64> { q1.iter().zip(&qd).map(|(q, v)| q + s * v).collect() };
    let (ahead, behind) = (chart(&mut plant, &along(h)), chart(&mut plant, &along(-h)));
    for i in 0..6 {
        let fd = (ahead[i] - behind[i]) / (2.0 * h);
        assert!((x[6 + i] - fd).abs() < 1e-7, "rate {i}: {} vs {fd}", x[6 + i]);
    }
    // J by central differences per joint; J̇ q̇ by the second difference along q̇ (q̈ = 0 there).
    let (mut jac, mut drift) = (vec![0.0; 42], vec![0.0; 6]);
    plant.tracked_jacobian(&q1, &qd, &mut jac, &mut drift);
    for c in 0..7 {
        let (mut up, mut down) = (q1, q1);
        up[c] += h;
        down[c] -= h;
        let (pu, pd) = (chart(&mut plant, &up), chart(&mut plant, &down));
        for r in 0..6 {
            let fd = (pu[r] - pd[r]) / (2.0 * h);
            assert!((jac[r * 7 + c] - fd).abs() < 1e-7, "J[{r},{c}] {} vs {fd}", jac[r * 7 + c]);
        }
    }
    let g = 1e-4;
    let (ahead, behind) = (chart(&mut plant, &along(g)), chart(&mut plant, &along(-g)));
    for r in 0..6 {
        let fd = (ahead[r] - 2.0 * y1[r] + behind[r]) / (g * g);
        assert!((drift[r] - fd).abs() < 1e-5 * (1.0 + fd.abs()), "J̇q̇[{r}] {} vs {fd}", drift[r]);
    }
    let jm = rows(plant.input_matrix(&q1, false).unwrap()) * mass(&mut plant, &q1);
    let j = DMatrix::from_row_slice(6, 7, &jac);
    assert!((&jm - &j).amax() < 1e-9, "J M⁻¹ M − J = {:e}", (&jm - &j).amax());
}

#[test]
fn a_joint_the_model_lacks_is_refused_by_name() {
    let opts = MujocoPlantOptions { joints: Some(vec!["shoulder".into(), "wrist".into()]), ..Default::default() };
    let e = MujocoPlant::load(&model("two_link_arm.xml"), &opts).err().expect("refused").to_string();
    assert!(e.contains("wrist"), "{e}");
}

#[test]
fn a_point_of_a_body_is_tracked_as_the_site_there_is() {
    // `tip` sits on link3 at (0.4, 0, 0) in its frame: the body and that offset name the same point.
    let at = |task: TaskSpace| {
        let opts = MujocoPlantOptions { task: Some(task), ..Default::default() };
        let source = model("three_link_planar.xml");
        MujocoPlant::from_model(ilnn_mujoco::load_model_for(&source, &opts).unwrap(), &opts).unwrap()
    };
    let mut site = at(TaskSpace::at_site("tip", &["x", "z"]));
    let mut body = at(TaskSpace::at_body("link3", [0.4, 0.0, 0.0], &["x", "z"]));
    let q = [0.4, -0.6, 0.9];
    assert_eq!(site.state_at_posture(&q), body.state_at_posture(&q));
    assert_eq!(site.input_matrix(&q, false).unwrap(), body.input_matrix(&q, false).unwrap());
    let x0 = site.state_at_posture(&q);
    site.reset(&x0).unwrap();
    body.reset(&x0).unwrap();
    let (mut xs, mut xb) = (vec![0.0; 10], vec![0.0; 10]);
    for _ in 0..20 {
        site.step(&[1.0, -0.5, 0.2]).unwrap();
        body.step(&[1.0, -0.5, 0.2]).unwrap();
    }
    site.state(&mut xs);
    body.state(&mut xb);
    assert_eq!(xs, xb, "the added site moves as the model's own");
    // The body's origin is another point: 0.4 m back along the link.
    let origin = at(TaskSpace::at_body("link3", [0.0; 3], &["x", "z"])).state_at_posture(&q);
    let d = ((origin[0] - x0[0]).powi(2) + (origin[1] - x0[1]).powi(2)).sqrt();
    assert!((d - 0.4).abs() < 1e-12, "{d}");
}

#[test]
fn an_end_effector_no_controlled_joint_moves_or_the_model_lacks_is_refused_by_name() {
    let xml = r#"<mujoco><worldbody><site name="base_site"/>
        <body name="link"><joint name="j" type="hinge" axis="0 1 0"/><geom size="0.1" mass="1"/>
        <site name="hand" pos="0.3 0 0"/></body></worldbody>
        <actuator><motor joint="j"/></actuator></mujoco>"#;
    let load = |task: TaskSpace| {
        let opts = MujocoPlantOptions { task: Some(task), ..Default::default() };
        let source = ModelSource::Xml(xml.into());
        ilnn_mujoco::load_model_for(&source, &opts)
            .and_then(|m| MujocoPlant::from_model(m, &opts))
            .err()
            .map(|e| (e.to_string(), e.key().map(str::to_string)))
    };
    assert_eq!(load(TaskSpace::at_site("hand", &["x"])), None);
    let (e, key) = load(TaskSpace::at_site("base_site", &["x"])).expect("refused");
    assert!(e.contains("`base_site` does not move with any of the controlled joints"), "{e}");
    assert_eq!(key.as_deref(), Some("task.site"));
    let (e, key) = load(TaskSpace::at_body("world", [0.0; 3], &["x"])).expect("refused");
    assert!(e.contains("does not move with any of the controlled joints"), "{e}");
    assert_eq!(key.as_deref(), Some("task.body"));
    let (e, key) = load(TaskSpace::at_body("hand_link", [0.0; 3], &["x"])).expect("refused");
    assert!(e.contains("body `hand_link` is not in the model"), "{e}");
    assert_eq!(key.as_deref(), Some("task.body"));
    let both = TaskSpace { body: Some("link".into()), ..TaskSpace::at_site("hand", &["x"]) };
    assert_eq!(load(both).expect("refused").1.as_deref(), Some("task.body"));
    let neither = TaskSpace { site: None, ..TaskSpace::at_site("hand", &["x"]) };
    assert!(load(neither).expect("refused").0.contains("name the end effector"));
}

/// A joint driven by a fixed-gain `<general>` actuator with gear 2 and gain 3 (6 N·m per unit of ctrl) moves
/// exactly as the same joint under a plain `<motor>` given the same torque: the plant divides by gear · gain,
/// and MuJoCo's own actuator force on the joint is the torque asked for.
#[test]
fn a_fixed_gain_actuator_gets_the_torque_asked_for_through_its_gear_and_gain() {
    let arm = |actuator: &str| {
        format!(
            r#"<mujoco><option gravity="0 0 0" timestep="0.001"/><worldbody><body>
              <joint name="j" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="1"/>
              </body></worldbody><actuator>{actuator}</actuator></mujoco>"#
        )
    };
    let load = |xml: String| MujocoPlant::load(&ModelSource::Xml(xml), &MujocoPlantOptions::default()).unwrap();
    let mut general = load(arm(r#"<general joint="j" gear="2" gainprm="3"/>"#));
    let mut motor = load(arm(r#"<motor joint="j"/>"#));
    assert_eq!(general.joints()[0].torque_per_ctrl, 6.0);
    let x0 = [0.1, 0.0];
    general.reset(&x0).unwrap();
    motor.reset(&x0).unwrap();
    for k in 0..200 {
        let tau = [0.5 * (k as f64 * 0.05).sin()];
        general.step(&tau).unwrap();
        motor.step(&tau).unwrap();
        assert!((general.data().qfrc_actuator()[0] - tau[0]).abs() < 1e-12, "sample {k}");
    }
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    general.state(&mut a);
    motor.state(&mut b);
    assert!(a[0] != x0[0], "the joint moved");
    assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12, "{a:?} against {b:?}");
}

/// The loop model's linearisation of one control period (`ilnn_core::analysis::linearise::linearise_period`: central
/// differences through `Plant::reset` and `Plant::step` alone) is MuJoCo's own `mjd_transitionFD` where a
/// control period is one time step: a two-joint arm under gravity with joint damping (which MuJoCo's Euler
/// integrates implicitly), armature and motors of gear 2, moving, linearised about a posture away from zero.
#[test]
fn the_loop_linearisation_is_mujocos_own_transition_derivative() {
    use ilnn_core::analysis::linearise::linearise_period;
    use mujoco_rs::mujoco_c::{mj_forward, mjd_transitionFD};
    use mujoco_rs::prelude::MjModel;
    let xml = r#"<mujoco><option timestep="0.002" gravity="0 0 -9.81"><flag contact="disable"/></option>
      <worldbody><body><joint name="a" axis="0 1 0" damping="3" armature="0.02"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="1.5"/>
        <body pos="0.4 0 0"><joint name="b" axis="0 1 0" damping="0.5" armature="0.01"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.4"/></body></body></worldbody>
      <actuator><motor joint="a" gear="2"/><motor joint="b" gear="2"/></actuator></mujoco>"#;
    let (x, u) = ([0.4, -0.7, 1.2, -0.8], [0.3, -0.2]);
    let mut plant = MujocoPlant::load(&ModelSource::Xml(xml.into()), &MujocoPlantOptions::default()).unwrap();
    assert_eq!(plant.substeps(), 1, "one control period is one time step");
    let (f, b) = linearise_period(&mut plant, &x, &u).unwrap();

    let model = MjModel::from_xml_string(xml).unwrap();
    let mut data = model.make_data();
    data.qpos_mut().copy_from_slice(&x[..2]);
    data.qvel_mut().copy_from_slice(&x[2..]);
    // The plant's input is joint torque: ctrl = τ / gear.
    data.ctrl_mut().copy_from_slice(&[u[0] / 2.0, u[1] / 2.0]);
    let (mut a, mut bc) = ([0.0; 16], [0.0; 8]);
    // SAFETY: the model and data are alive and consistent; A is nx × nx and B nx × nu (nx = 2nv = 4, nu = 2),
    // row-major, as mjd_transitionFD writes them; C and D are not asked for.
    unsafe {
        let (m, d) = (model.ffi() as *const _, data.ffi_mut() as *mut _);
        mj_forward(m, d);
        mjd_transitionFD(m, d, 1e-6, true, a.as_mut_ptr(), bc.as_mut_ptr(), std::ptr::null_mut(), std::ptr::null_mut());
    }
    let a = DMatrix::from_row_slice(4, 4, &a);
    // B per unit torque: MuJoCo's per unit ctrl, divided by the gear.
    let b_mj = DMatrix::from_row_slice(4, 2, &bc) / 2.0;
    assert!((&f - &a).amax() < 1e-6 * a.amax(), "F:\n{f}\nagainst mjd_transitionFD's A:\n{a}");
    assert!((&b - &b_mj).amax() < 1e-6 * b_mj.amax(), "B:\n{b}\nagainst mjd_transitionFD's B / gear:\n{b_mj}");
    // Not the hand model: the damping slows the velocities within the period.
    assert!(f[(2, 2)] < 1.0 - 1e-3 && f[(3, 3)] < 1.0 - 1e-3, "{f}");
}

/// The exact model the model-based baselines use is MuJoCo's equation of motion: at a moving posture of a
/// two-joint arm under gravity with joint damping, a joint spring and armature, `M q̈ + b = τ` holds for the
/// `q̈` of MuJoCo's own `mj_forward` (so `b` includes the passive forces, `qfrc_bias − qfrc_passive`).
#[test]
fn the_mass_matrix_and_bias_forces_give_mujocos_own_acceleration_with_damping_and_springs() {
    use ilnn_core::ArmDynamics;
    use mujoco_rs::mujoco_c::mj_forward;
    use mujoco_rs::prelude::MjModel;
    let xml = r#"<mujoco><option timestep="0.002" gravity="0 0 -9.81"><flag contact="disable"/></option>
      <worldbody><body><joint name="a" axis="0 1 0" damping="3" stiffness="2" armature="0.02"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="1.5"/>
        <body pos="0.4 0 0"><joint name="b" axis="0 1 0" damping="0.5" armature="0.01"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" mass="0.4"/></body></body></worldbody>
      <actuator><motor joint="a" gear="2"/><motor joint="b" gear="2"/></actuator></mujoco>"#;
    let (q, qd, tau) = ([0.4, -0.7], [1.2, -0.8], [0.3, -0.2]);
    let mut plant = MujocoPlant::load(&ModelSource::Xml(xml.into()), &MujocoPlantOptions::default()).unwrap();
    let (mut m, mut b) = ([0.0; 4], [0.0; 2]);
    plant.dynamics(&q, &qd, &mut m, &mut b);
    let mut alone = [0.0; 2];
    plant.bias_forces(&q, &qd, &mut alone);
    assert_eq!(alone, b, "bias_forces is dynamics' b");

    let model = MjModel::from_xml_string(xml).unwrap();
    let mut data = model.make_data();
    data.qpos_mut().copy_from_slice(&q);
    data.qvel_mut().copy_from_slice(&qd);
    data.ctrl_mut().copy_from_slice(&[tau[0] / 2.0, tau[1] / 2.0]);
    // SAFETY: the model and data are alive and consistent.
    unsafe { mj_forward(model.ffi() as *const _, data.ffi_mut() as *mut _) };
    let qacc = data.qacc();
    assert!(data.qfrc_passive().iter().all(|f| f.abs() > 0.1), "the passive forces matter here");
    for j in 0..2 {
        let lhs = m[j * 2] * qacc[0] + m[j * 2 + 1] * qacc[1] + b[j];
        assert!((lhs - tau[j]).abs() < 1e-9, "joint {j}: M q̈ + b = {lhs}, τ = {}", tau[j]);
    }
}
