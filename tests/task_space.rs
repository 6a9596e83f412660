//! The task-space MuJoCo plant: its state, and the model-derived input matrix `J M⁻¹` against the plant's
//! actual response to a torque.

use std::path::PathBuf;

use ilnn::core::{ArmDynamics, Plant};
use ilnn::mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions, TaskSpace};

fn plant(task: bool) -> MujocoPlant {
    let model = ModelSource::Path(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/three_link_planar.xml"));
    let opts = MujocoPlantOptions { task: task.then(|| TaskSpace::at_site("tip", &["x", "z"])), ..Default::default() };
    MujocoPlant::load(&model, &opts).unwrap()
}

#[test]
fn input_matrix_predicts_the_tip_acceleration() {
    let q = [0.3, 0.9, 0.7];
    let mut joint = plant(false);
    let mut bias = [0.0; 3];
    joint.bias_forces(&q, &[0.0; 3], &mut bias);
    let mut p = plant(true);
    let g = p.input_matrix(&q, false).unwrap();
    assert_eq!((g.len(), g[0].len()), (2, 3));
    let x0 = p.state_at_posture(&q);
    assert_eq!(x0.len(), 10);
    // Hold gravity, add a small torque δ: after one 1 ms step ṗ ≈ T · J M⁻¹ δ (from rest).
    let delta = [0.5, -0.3, 0.2];
    p.reset(&x0).unwrap();
    let tau: Vec<f64> = bias.iter().zip(delta).map(|(b, d)| b + d).collect();
    p.step(&tau).unwrap();
    let mut x = vec![0.0; 10];
    p.state(&mut x);
    for r in 0..2 {
        let predicted: f64 = 1e-3 * (0..3).map(|c| g[r][c] * delta[c]).sum::<f64>();
        // Joint damping acts within the step; allow 5%.
        assert!(
            (x[2 + r] - predicted).abs() < 0.05 * predicted.abs() + 1e-9,
            "axis {r}: ṗ = {} vs {predicted}",
            x[2 + r]
        );
    }
    // The task part of the state is the tip; the joint part the joints.
    assert!((x0[0] - (0.6 * 0.3f64.cos() + 0.5 * 1.2f64.cos() + 0.4 * 1.9f64.cos())).abs() < 1e-12);
    assert!((x0[1] - (0.6 * 0.3f64.sin() + 0.5 * 1.2f64.sin() + 0.4 * 1.9f64.sin())).abs() < 1e-12);
    assert_eq!(&x0[4..7], &q);
}

/// A model with no site at the hand: `[task] body` with an `offset` in the body's frame names the same point
/// as the site there, and the experiment runs to the same errors, bit for bit.
#[test]
fn the_end_effector_named_by_body_and_offset_runs_as_the_site_there() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let text = std::fs::read_to_string(format!("{dir}/three_link_task_space.toml")).unwrap();
    let run = |text: &str| ilnn_experiment::Experiment::from_toml(text, dir).unwrap().with_trials(3).run().unwrap();
    let by_site = run(&text);
    assert!(text.contains("site = \"tip\"\n"));
    let by_body = run(&text.replace("site = \"tip\"\n", "body = \"link3\"\noffset = [0.4, 0.0, 0.0]\n"));
    let bits = |o: &ilnn_experiment::Outcome| o.errors().unwrap().iter().map(|e| e.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&by_body), bits(&by_site));
    assert!(by_site.final_error().unwrap() < by_site.errors().unwrap()[0], "it learns: {:?}", by_site.errors());
}

/// The reference against the arm's reach and its singularities (damped least-squares IK of the path,
/// `ilnn_experiment::task_path`): the example's path is inside both; a path past the 1.5 m reach is out of
/// it by what it asks beyond, and one that ends stretched out is near a singularity; each warning names
/// the sample, its time and the margin.
#[test]
fn validate_warns_of_a_path_out_of_reach_or_through_a_singularity_naming_the_sample() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let text = std::fs::read_to_string(format!("{dir}/three_link_task_space.toml")).unwrap();
    let check = |text: &str| {
        let exp = ilnn_experiment::Experiment::from_toml(text, dir).unwrap();
        let (_, report) = ilnn_experiment::validate(exp.loaded()).unwrap();
        (report.task_path.expect("task space is checked"), report.warnings)
    };
    let (path, warnings) = check(&text);
    assert!(path.worst_distance < 1e-6, "{path:?}");
    assert!(path.least_ratio > ilnn_experiment::task_path::SINGULAR_RATIO, "{path:?}");
    assert!(!warnings.iter().any(|w| w.contains("reach") || w.contains("singularity")), "{warnings:?}");
    // The shoulder: the tip at q = 0 is 1.5 m out along x (links 0.6 + 0.5 + 0.4 m).
    let mut p = plant(true);
    let (rest, start) = (p.state_at_posture(&[0.0; 3]), p.state_at_posture(&[0.3, 0.9, 0.7]));
    let shoulder = [rest[0] - 1.5, rest[1]];
    let to = |d: f64| {
        let end = [shoulder[0] + d, shoulder[1]];
        text.replace("relative = true", "")
            .replace("axes = [\"x\", \"z\"]", "axes = [\"x\", \"z\"]\nrelative = false")
            .replace(
                "waypoints = [[0.0, 0.0], [0.15, -0.05], [0.2, -0.25], [0.0, -0.3]]\ndurations = [0.7, 0.7, 0.6]",
                &format!("waypoints = [[{}, {}], [{}, {}]]\ndurations = [2.0]", start[0], start[1], end[0], end[1]),
            )
    };
    let (far, warnings) = check(&to(1.7));
    assert!((far.worst_distance - 0.2).abs() < 1e-3, "0.2 m past the reach: {far:?}");
    let w = warnings.iter().find(|w| w.contains("leaves the arm's reach")).expect("warned");
    assert!(w.contains(&format!("sample {}", far.worst_distance_at)) && w.contains(" m away"), "{w}");
    assert_eq!(far.worst_distance_at, 2000, "the last sample is the farthest");
    let (stretched, warnings) = check(&to(1.4999));
    assert!(stretched.worst_distance < REACH, "reachable: {stretched:?}");
    assert!(stretched.least_ratio < ilnn_experiment::task_path::SINGULAR_RATIO, "{stretched:?}");
    let w = warnings.iter().find(|w| w.contains("near a singularity")).expect("warned");
    assert!(w.contains(&format!("sample {}", stretched.least_ratio_at)) && w.contains("m/rad"), "{w}");
}

const REACH: f64 = ilnn_experiment::task_path::REACH_TOLERANCE;
