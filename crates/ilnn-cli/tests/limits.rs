//! The arm's limits in the experiment (docs/own-arm.md, "What the arm can do"): a reference past a joint's
//! range is refused before anything runs, a motion that needs more torque than the motors give is named with
//! its joints, times and figures, a run whose motors clip says where, and the ILNN's learning does not wind
//! up against a clipped motor (`controller.anti_windup`). On public arms from `make peers`.

mod common;

use std::path::{Path, PathBuf};

use common::{assert_clean_failure, ilnn, root, stderr, trials};

/// A peer file of `examples/peers/` written into `dir` with its `.deps` path made absolute and `edit` applied.
fn peer_variant(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join(format!("examples/peers/{name}.toml"))).unwrap();
    let deps = format!("\"{}/.deps", root().display());
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, edit(text.replace("\"../../.deps", &deps))).unwrap();
    path
}

#[test]
fn a_reference_past_a_joints_range_is_refused_naming_the_joint() {
    let dir = tempfile::tempdir().unwrap();
    // panda_joint1's range is ±2.8973 rad; the goal asks for 3.2.
    let file = peer_variant(dir.path(), "panda", |t| t.replace("goal = [0.4, 0.1", "goal = [3.2, 0.1"));
    for command in ["validate", "run"] {
        let out = dir.path().join("out");
        let o = match command {
            "run" => ilnn(&[command, file.to_str().unwrap(), "--out", out.to_str().unwrap()]),
            _ => ilnn(&[command, file.to_str().unwrap()]),
        };
        let needles = [
            "invalid `reference`",
            "joint `panda_joint1` reaches 3.2000 at t = 2.000 s, past its range [-2.8973, 2.8973]",
            "`goal`",
        ];
        if command == "run" {
            assert_clean_failure(&o, 2, &needles);
            assert!(!dir.path().join("out").exists(), "nothing is written for a refused experiment");
        } else {
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            needles.iter().for_each(|n| assert!(stderr(&o).contains(n), "{n}: {}", stderr(&o)));
        }
    }
}

/// The torque the warning names is the motion's inverse dynamics: on the demo arm (MuJoCo) against the
/// analytic model of the same arm (`ilnn_core::TwoLinkArm`, independent of MuJoCo), `M(q) q̈ + b(q, q̇)` with
/// `q̇`, `q̈` the central differences of the reference's positions, at each joint's peak.
#[test]
fn the_torque_a_motion_needs_is_its_inverse_dynamics() {
    use ilnn_core::{ArmDynamics, ReferenceSpec, TwoLinkArm, TwoLinkParams};
    let dir = tempfile::tempdir().unwrap();
    let model = root().join("models/two_link_arm.xml");
    let file = dir.path().join("fast.toml");
    std::fs::write(
        &file,
        format!(
            "[plant]\nmodel = \"{}\"\ncontrol_period = 0.001\ntorque_limits = [40.0, 15.0]\n\n[reference]\n\
             kind = \"rest_to_rest\"\nduration = 0.5\nstart = [0.0, 0.0]\ngoal = [1.0, -0.8]\n",
            model.display()
        ),
    )
    .unwrap();
    let o = ilnn(&["validate", file.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let warning = err.lines().find(|l| l.contains("needs more torque than the motors give")).expect(&err);
    let said = |joint: &str| -> (f64, f64) {
        let rest = warning.split(&format!("`{joint}` ")).nth(1).unwrap_or_else(|| panic!("{joint}: {warning}"));
        let torque: f64 = rest.split(' ').next().unwrap().parse().unwrap();
        let time: f64 = rest.split("at t = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        (torque, time)
    };
    let reference = ReferenceSpec::RestToRest { duration: 0.5, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap();
    let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
    let (t, n) = (reference.period, reference.intervals());
    let mut peak = [(0.0f64, 0.0f64); 2];
    for k in 1..n {
        let q = |k: usize| reference.q_at(k).to_vec();
        let qd: Vec<f64> = (0..2).map(|j| (q(k + 1)[j] - q(k - 1)[j]) / (2.0 * t)).collect();
        let qdd: Vec<f64> = (0..2).map(|j| (q(k + 1)[j] - 2.0 * q(k)[j] + q(k - 1)[j]) / (t * t)).collect();
        let (mut mass, mut bias) = ([0.0; 4], [0.0; 2]);
        arm.dynamics(&q(k), &qd, &mut mass, &mut bias);
        for j in 0..2 {
            let tau = mass[2 * j] * qdd[0] + mass[2 * j + 1] * qdd[1] + bias[j];
            if tau.abs() > peak[j].0.abs() {
                peak[j] = (tau, k as f64 * t);
            }
        }
    }
    for (j, joint) in ["shoulder", "elbow"].iter().enumerate() {
        let (torque, time) = said(joint);
        // One decimal in the message; the two models and the two differences agree within 1 %.
        assert!((torque - peak[j].0).abs() < 0.01 * peak[j].0.abs() + 0.05, "{joint}: {torque} vs {:?}", peak[j]);
        assert!((time - peak[j].1).abs() <= 2e-3, "{joint}: at {time} s vs {:?}", peak[j]);
    }
}

#[test]
fn a_motion_too_fast_for_the_motors_is_named_with_each_joint_its_time_and_torque() {
    let dir = tempfile::tempdir().unwrap();
    // The ROS Panda's peer reach in 0.25 s instead of 2 s.
    let file = peer_variant(dir.path(), "panda", |t| t.replace("duration = 2.0", "duration = 0.25"));
    let o = ilnn(&["validate", file.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let warning = err.lines().find(|l| l.contains("needs more torque than the motors give")).expect(&err);
    for needle in
        ["`panda_joint1` -94.9 N·m at t = 0.192 s (limit -87.0)", "`panda_joint3` 88.9 N·m at t = 0.072 s (limit 87.0)"]
    {
        assert!(warning.contains(needle), "{needle}: {warning}");
    }
    // The peer's own 2 s reach is within the limits, and validate says nothing of them.
    let o = ilnn(&["validate", root().join("examples/peers/panda.toml").to_str().unwrap()]);
    assert!(o.status.success() && !stderr(&o).contains("torque than the motors"), "{}", stderr(&o));
    // The run: its motors clip in trial 0, and summary.json names the first one with its trial and sample.
    let out = dir.path().join("fast");
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "3", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = trials(&out);
    let first = t[0]["first_saturation"].as_str().expect("trial 0 clips a motor").to_string();
    let (sample, motor) = first.split_once(':').unwrap();
    let joints = [
        "panda_joint1",
        "panda_joint2",
        "panda_joint3",
        "panda_joint4",
        "panda_joint5",
        "panda_joint6",
        "panda_joint7",
    ];
    let limits = &common::summary(&out)["limits"];
    assert_eq!(limits["first_saturation"]["trial"], 0, "{limits}");
    assert_eq!(limits["first_saturation"]["sample"].to_string(), sample, "{limits}");
    assert_eq!(limits["first_saturation"]["joint"], joints[motor.parse::<usize>().unwrap()], "{limits}");
    let clipped = t.iter().filter(|t| !t["first_saturation"].is_null()).count();
    assert_eq!(limits["saturated_trials"].as_u64(), Some(clipped as u64), "{limits}");
}

#[test]
fn the_learning_does_not_wind_up_against_a_clipped_motor() {
    let dir = tempfile::tempdir().unwrap();
    // The kitchen Franka's pose near joint 6's upper limit (2.1127 rad, from 2.0): 5 cm and 0.2 rad about z in
    // 2 s. Trial 0's feedback already clips the ±12 N·m wrist motors.
    let file = peer_variant(dir.path(), "franka_kitchen_pose", |t| {
        let waypoints = "waypoints = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.05, 0.0, 0.0, 0.0, 0.0, 0.2], \
                         [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]";
        let start = t.find("waypoints = ").unwrap();
        let end = start + t[start..].find('\n').unwrap();
        let t = format!("{}{waypoints}{}", &t[..start], &t[end..]);
        t.replace("durations = [1.0, 1.0, 1.0]", "durations = [1.0, 1.0]")
    });
    let run = |anti_windup: bool| {
        let out = dir.path().join(format!("windup_{anti_windup}"));
        let set = format!("controller.anti_windup={anti_windup}");
        let o = ilnn(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--set", &set]);
        assert!(o.status.success(), "{}", stderr(&o));
        (trials(&out), format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o)))
    };
    let torque = |t: &serde_json::Value| t["max_abs_torque"].as_f64().unwrap();
    let held_samples = |t: &[serde_json::Value]| t.iter().map(|t| t["windup_held"].as_u64().unwrap()).sum::<u64>();
    let ((held, said), (wound, _)) = (run(true), run(false));
    assert_eq!((held.len(), wound.len()), (30, 30));
    // Trials 0 and 1 are the same (the first clipped trial learns as the paper does): 877 N·m commanded.
    assert_eq!((torque(&held[0]), torque(&held[1])), (torque(&wound[0]), torque(&wound[1])));
    assert!((torque(&held[0]) - 877.3).abs() < 1.0, "trial 0: {}", torque(&held[0]));
    // Held: it levels off at about 3.3e3 N·m over the last ten trials (never above its first twenty's 8.4e3);
    // wound up: 2.5e4 N·m by trial 29, still growing (over 20 times trial 0's).
    let max = |t: &[serde_json::Value]| t.iter().map(torque).fold(0.0, f64::max);
    let late = max(&held[20..]);
    assert!(late <= max(&held[..20]) && late < torque(&wound[29]) / 5.0, "held: {late} N·m late");
    assert!(torque(&wound[29]) > 20.0 * torque(&wound[0]), "wound up: {} N·m", torque(&wound[29]));
    assert!(torque(&wound[29]) > max(&wound[..29]), "the wound-up torque grows to the last trial");
    assert!(held_samples(&held) > 0 && held_samples(&wound) == 0);
    // The run does not learn (a joint near its range, the wrist's motors clipped by trial 0's feedback), and
    // its warning names the motor clipped first, with its trial and sample.
    // The last line in plain numbers where they are shorter, and `never` written out.
    let last = said.lines().find(|l| l.starts_with("final max error")).expect(&said);
    assert!(
        last.contains("never below 1e-4") && last.contains(" m, orientation 0.") && !last.contains("e-1 "),
        "{last}"
    );
    assert!(said.contains("this run is not learning") && said.contains("the motor of `robot:panda0_joint5` was clipped to its limit first in trial 0 at sample 131 (t = 0.262 s)"), "{said}");
}
