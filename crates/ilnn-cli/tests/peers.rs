//! Public peer models (`examples/peers/`, dm_control's models from the pinned `dm-control` wheel, provisioned
//! by `make peers`), each run exactly as a new user would: only the model, the joints and a reference, no
//! `[controller]` section. Each validates within 5 s (the gain search is bounded), learns below 1e-4 rad
//! within 10 trials, and neither diverges nor drifts back above 1e-4 over 100 trials. The ROS description
//! packages of `example-robot-data` (URDFs with `package://` meshes) load in under 2 s and learn the same way.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn ilnn(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ilnn")).args(args).output().expect("ilnn runs")
}

/// The peer's summary after 100 trials, with the validation time; asserts the shared claims and the figures
/// of docs/own-arm.md's table: trial 0's error, the first trial below 1e-4 rad and trial 99's error (2x slack
/// on errors, ±2 trials).
fn peer(name: &str, (t0, first_doc, last_doc): (f64, usize, f64)) -> serde_json::Value {
    let file = root().join(format!("examples/peers/{name}.toml"));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(!text.contains("[controller"), "{name}: a peer file gives no controller settings");
    let (o, took) = common::ilnn_cpu_seconds(&["validate", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{name}: {err}");
    assert!(!err.contains("warning"), "{name}: validate warns: {err}");
    assert!(took < 5.0, "{name}: validate took {took:.1} s");
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "100", "-q"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{name}: {err}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    // Predicted (by the plant's own loop model) and measured contraction side by side: the measured one within
    // the predicted range, from the motion's band to every frequency, and within 2x of the loop model's own
    // trials from trial 0 (docs/own-arm.md).
    let (band, sup, measured) = contractions(&s);
    assert_eq!(s["sample_rate_margin"]["model"], "plant", "{name}");
    assert!(measured < 2.0 * sup && measured > band / 2.0, "{name}: {measured} vs {band}..{sup}");
    // `validate` says where the loop turns slow above the band exactly where it is much slower there.
    let slow = said.contains("above the motion's frequencies the loop contracts more slowly");
    assert_eq!(slow, sup > 0.5f64.max(2.0 * band), "{name}: {band}..{sup}: {said}");
    let modelled = s["modelled_contraction"].as_f64().expect("a modelled contraction");
    assert!(measured < 2.0 * modelled && measured > modelled / 2.0, "{name}: {measured} vs modelled {modelled}");
    assert!(!err.contains("warning"), "{name}: run warns: {err}");
    let errors = common::errors(&out);
    assert_eq!(errors.len(), 100);
    let first = errors.iter().position(|e| *e < 1e-4).unwrap_or_else(|| panic!("{name} never learns: {errors:?}"));
    assert!(first < 10, "{name}: below 1e-4 rad only from trial {first}: {errors:?}");
    assert!(errors[first..].iter().all(|e| *e < 1e-4), "{name}: drifts back above 1e-4: {errors:?}");
    assert_eq!(s["diverged"], false);
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(errors[0], t0), "{name}: trial 0 {:e} vs documented {t0:e}", errors[0]);
    assert!(first.abs_diff(first_doc) <= 2, "{name}: below 1e-4 from trial {first}, documented {first_doc}");
    assert!(near(errors[99], last_doc), "{name}: trial 99 {:e} vs documented {last_doc:e}", errors[99]);
    // The chosen gains are in the summary and in the saved experiment file, so a rerun uses the same.
    let saved = std::fs::read_to_string(out.join("experiment.toml")).unwrap();
    let gamma = s["gains"]["gamma"][0].as_f64().unwrap();
    assert!(saved.contains(&format!("gamma = [{gamma:?}")), "{name}: {saved}");
    println!("{name}: below 1e-4 from trial {first}, final {:.2e}, ω = {}", errors[99], s["gains"]["omega"]);
    s
}

/// `ilnn validate <file>`'s output and the number that follows `after` in it (a choice's measured figure).
fn validated_figure(file: &Path, after: &str) -> (String, f64) {
    let o = ilnn(&["validate", file.to_str().unwrap()]);
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let figure = said
        .split(after)
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("validate says `{after}…`: {said}"));
    (said, figure)
}

/// The loop's slowest contraction above the motion's band, as `validate` says it (`said`) where the loop
/// there is slower than 0.5 a trial.
fn slowest_above_band(said: &str) -> f64 {
    let note = said.split("above the motion's frequencies the loop contracts more slowly").nth(1);
    let slowest = note.and_then(|n| n.split(" at its slowest").next()).and_then(|r| r.rsplit(' ').next());
    slowest.and_then(|v| v.parse().ok()).unwrap_or_else(|| panic!("validate says where the loop is slow: {said}"))
}

/// Run `file` for 100 trials into `out` with defaults: no warning, below 1e-4 from some trial and never above
/// it after; every trial's error, that first trial and the summary.
fn run_and_hold(name: &str, file: &Path, out: &Path) -> (Vec<f64>, usize, serde_json::Value) {
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "100", "-q"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("warning"), "{name}: {err}");
    let e = common::errors(out);
    let first = e.iter().position(|v| *v < 1e-4).unwrap_or_else(|| panic!("{name} never below 1e-4: {e:?}"));
    assert!(e[first..].iter().all(|v| *v < 1e-4), "{name}: back above 1e-4: {e:?}");
    let s = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    (e, first, s)
}

/// The predicted per-trial contraction of a summary over the motion's band (`predicted_contraction`) and over
/// every frequency at the slowest posture along the path (`margin_along_path.contraction`, at least the start's
/// `sample_rate_margin.contraction`), and the measured one.
fn contractions(s: &serde_json::Value) -> (f64, f64, f64) {
    let band = s["predicted_contraction"].as_f64().expect("a predicted contraction");
    let start = s["sample_rate_margin"]["contraction"].as_f64().expect("a margin");
    let sup = s["margin_along_path"]["contraction"].as_f64().expect("a margin along the path").max(start);
    (band, sup.max(band), s["measured_contraction"].as_f64().expect("a measured contraction"))
}

#[test]
fn dm_control_reacher_learns_at_its_20_ms_time_step() {
    let s = peer("reacher", (6.7e-2, 5, 6.1e-7));
    assert_eq!(s["sample_period"], 0.02);
}

#[test]
fn dm_control_manipulator_learns_with_the_gripper_left_alone() {
    let s = peer("manipulator", (2.0e-3, 1, 5.8e-8));
    assert_eq!(s["joints"].as_array().unwrap().len(), 4);
}

#[test]
fn kinova_jaco_learns_with_motors_added_to_a_model_without_actuators() {
    let s = peer("jaco", (5.1e-5, 0, 7.4e-7));
    assert_eq!(s["joints"].as_array().unwrap().len(), 6);
    assert_eq!(s["sample_period"], 0.002);
}

#[test]
fn the_reacher_needs_consistent_velocities() {
    // docs/own-arm.md: with MuJoCo's Euler at 20 ms the analytic q̇_d cannot be followed; the floor is then
    // near T q̈_d/(2Λ) (8.6e-5 rad after 100 trials) instead of ε/Λ (6.1e-7 rad).
    let file = root().join("examples/peers/reacher.toml");
    let dir = tempfile::tempdir().unwrap();
    let last = |extra: &[&str]| {
        let out = dir.path().join(format!("r{}", extra.len()));
        let args =
            [&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "100", "-q"], extra].concat();
        let o = ilnn(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        s["final_max_abs_error"].as_f64().unwrap()
    };
    let (with, without) = (last(&[]), last(&["--set", "plant.consistent_velocity=false"]));
    assert!((3.0e-7..1.2e-6).contains(&with), "with: {with:e}");
    assert!((4.2e-5..1.7e-4).contains(&without), "without: {without:e}");
}

/// The first trial below 1e-4 rad of peer `name` with extra settings, over `trials` trials.
fn first_below(name: &str, trials: &str, extra: &[&str]) -> Option<u64> {
    let file = root().join(format!("examples/peers/{name}.toml"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let args =
        [&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", trials, "-q"], extra].concat();
    let o = ilnn(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    s["first_trial_below"]["1e-4"].as_u64()
}

#[test]
fn the_nominal_along_the_path_and_the_gain_ratio_are_measured_choices() {
    // docs/own-arm.md: with M(q_0)⁻¹ at the start only, the reacher needs 34 trials (5 along the path) and
    // the manipulator 20 (2); with the old ratio Γ/ω = 7.5 (the ω it chose then, 57.27 1/s) the manipulator
    // needs 36 trials.
    // Both on the rigid body's M (`from = "mass"`): the control period's inertia makes the manipulator learn
    // by trial 1 either way.
    let start_only = [
        "--set",
        "controller.nominal.kind=model",
        "--set",
        "controller.nominal.along_path=false",
        "--set",
        "controller.nominal.from=mass",
    ];
    let r = first_below("reacher", "45", &start_only).expect("learns");
    let m = first_below("manipulator", "30", &start_only).expect("learns");
    assert!(r.abs_diff(34) <= 2 && m.abs_diff(20) <= 2, "start only: reacher {r}, manipulator {m}");
    let w: f64 = 57.27;
    let old = [
        format!("controller.gamma=[{}]", 7.5 * w),
        format!("controller.gamma_f=[{}]", 7.5 * w),
        format!("controller.formulation.lambda=[{w}]"),
        format!("controller.formulation.kp=[{}]", w * w),
        format!("controller.formulation.kd=[{}]", 2.0 * w),
    ];
    // The nominal of then: M along the path.
    let mut extra = vec![
        "--set",
        "controller.nominal.kind=model",
        "--set",
        "controller.nominal.along_path=true",
        "--set",
        "controller.nominal.from=mass",
    ];
    for o in &old {
        extra.push("--set");
        extra.push(o.as_str());
    }
    let m_old = first_below("manipulator", "45", &extra).expect("learns");
    assert!(m_old.abs_diff(36) <= 2, "ratio 7.5: manipulator below 1e-4 from trial {m_old}");
}

/// A ROS description package as published (`example-robot-data`, provisioned by `make peers`): it loads in
/// under 2 s with its `package://` COLLADA and STL meshes, and, given only the model, the joints and a
/// reference, learns below 1e-4 rad within 30 trials; the figures of docs/own-arm.md's "From ROS" table
/// (trial 0's error, the first trial below 1e-4 rad, trial 29's error; 2x slack, ±2 trials).
fn ros_peer(name: &str, joints: usize, mesh: &str, (t0, first_doc, last_doc): (f64, usize, f64)) {
    let file = root().join(format!("examples/peers/{name}.toml"));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(!text.contains("[controller") && text.contains(".urdf\""), "{name}: a URDF peer without settings");
    let model = text.lines().find_map(|l| l.strip_prefix("model = \"")).unwrap().trim_end_matches('"');
    let (o, took) = common::ilnn_cpu_seconds(&["inspect", file.parent().unwrap().join(model).to_str().unwrap()]);
    assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
    assert!(took < 2.0, "{name}: loading took {took:.2} s");
    let inspected = String::from_utf8_lossy(&o.stdout);
    // Every mesh converted, those of kind `mesh` (COLLADA, which MuJoCo cannot read) among them.
    assert!(inspected.contains(" 0 dropped") && inspected.contains(mesh), "{name}: {inspected}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{name}: {err}");
    assert!(!err.contains("warning"), "{name}: run warns: {err}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["joints"].as_array().unwrap().len(), joints);
    let (predicted, _, measured) = contractions(&s);
    assert!(measured < 2.0 * predicted && measured > predicted / 2.0, "{name}: {measured} vs {predicted}");
    let modelled = s["modelled_contraction"].as_f64().expect("a modelled contraction");
    assert!(measured < 2.0 * modelled && measured > modelled / 2.0, "{name}: {measured} vs modelled {modelled}");
    let errors = common::errors(&out);
    assert_eq!(errors.len(), 30);
    let first = errors.iter().position(|e| *e < 1e-4).unwrap_or_else(|| panic!("{name} never learns: {errors:?}"));
    assert!(errors[first..].iter().all(|e| *e < 1e-4), "{name}: drifts back above 1e-4: {errors:?}");
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(errors[0], t0), "{name}: trial 0 {:e} vs documented {t0:e}", errors[0]);
    assert!(first.abs_diff(first_doc) <= 2, "{name}: below 1e-4 from trial {first}, documented {first_doc}");
    assert!(near(errors[29], last_doc), "{name}: trial 29 {:e} vs documented {last_doc:e}", errors[29]);
    println!("{name}: {:.2e} in trial 0, below 1e-4 from trial {first}, {:.2e} in trial 29", errors[0], errors[29]);
}

#[test]
fn universal_robots_ur5_from_its_ros_package_learns() {
    ros_peer("ur5", 6, ".dae: ", (8.9e-4, 2, 7.4e-7));
}

#[test]
fn franka_panda_from_its_ros_package_learns_with_the_fingers_left_alone() {
    ros_peer("panda", 7, ".dae: ", (1.5e-3, 2, 7.4e-7));
}

#[test]
fn the_so100_hobby_arm_from_its_ros_package_learns() {
    ros_peer("so100", 5, ".stl: ", (4.6e-3, 3, 7.4e-7));
}

#[test]
fn kinova_j2s6s200_from_its_ros_package_learns() {
    ros_peer("kinova_j2s6s200", 6, ".dae: ", (3.4e-3, 2, 7.4e-7));
}

/// Issue 27's public 6-joint arm in task space (`examples/peers/jaco_task_space.toml`): only the model, the
/// wrist site, the axes, the posture and a 10 cm loop in 3D. `validate` does not warn (the path is inside
/// the arm's reach and away from singularities), the site is below 1e-4 m from trial 0 (4.8e-5 m) and holds
/// 9.9e-6 m from trial 1 (where the motion comes to rest and the joints' friction loss holds it), and over
/// 100 trials the joints follow trial 0's path within 1e-3 rad.
#[test]
fn kinova_jaco_tracks_its_wrist_site_in_task_space_with_defaults() {
    let file = root().join("examples/peers/jaco_task_space.toml");
    let o = ilnn(&["validate", file.to_str().unwrap()]);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success() && !err.contains("warning"), "{err}");
    assert!(out.contains("null-space posture term for 6 joints"), "{out}");
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", run.to_str().unwrap(), "--trials", "100", "-q"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("warning"), "{err}");
    let errors = common::errors(&run);
    assert!(errors[0] < 1e-4 && errors[0] > 1e-5, "trial 0: {:e}", errors[0]);
    assert!(errors[1..].iter().all(|e| (4e-6..1.7e-5).contains(e)), "holds its floor: {errors:?}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["unit"], "m");
    assert_eq!(s["diverged"], false);
    let (first, last) =
        (common::joint_paths(&run.join("trace_first.csv"), 6), common::joint_paths(&run.join("trace_last.csv"), 6));
    for (j, (a, b)) in first.iter().zip(&last).enumerate() {
        let drift = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-3, "joint {j}: trial 99 is {drift:e} rad from trial 0");
    }
    // docs/task-space.md's comparison (2x): operational-space control 9.3e-5 m, PD through Jᵀ 8.4e-4 m.
    let cmp = dir.path().join("compare");
    let args = ["compare", file.to_str().unwrap(), "--out", cmp.to_str().unwrap(), "--controllers", "osc,task-pd"];
    let o = ilnn(&[&args[..], &["--trials", "2", "-q"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (osc, pd) = (common::errors(&cmp.join("osc"))[1], common::errors(&cmp.join("task-pd"))[1]);
    assert!(osc > 4.6e-5 && osc < 1.9e-4 && pd > 4.2e-4 && pd < 1.7e-3, "osc {osc:e}, task-pd {pd:e}");
}

/// Issue 27's 6-coordinate task on a 6-joint arm (`examples/peers/jaco_pose.toml`): the Jaco's wrist site
/// follows the loop while turning 0.3 rad about z and 0.2 rad about x, from a posture away from its wrist
/// singularity (the position task's posture, with joints 4 to 6 at zero, has `σ_min(J) = 0` for the pose,
/// which `validate` reports). From defaults: below 1e-4 m and 1e-3 rad from trial 0 (3.3e-5 m, 5.6e-5 rad),
/// holding 8.7e-6 m and 2.5e-5 rad (its joints' friction loss), joints on trial 0's path over 100 trials.
#[test]
fn kinova_jaco_tracks_its_wrist_pose_with_defaults() {
    let file = root().join("examples/peers/jaco_pose.toml");
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", run.to_str().unwrap(), "--trials", "100", "-q"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("warning"), "{err}");
    let within = |v: f64, want: f64| v > want / 2.0 && v < want * 2.0;
    let ((p0, r0), (p99, r99)) = (common::pose_errors(&run, 0), common::pose_errors(&run, 99));
    assert!(within(p0, 3.3e-5) && within(r0, 5.6e-5), "trial 0: {p0:e} m, {r0:e} rad");
    assert!(within(p99, 8.7e-6) && within(r99, 2.5e-5), "trial 99: {p99:e} m, {r99:e} rad");
    let drift = common::path_drift(&run, 6);
    assert!(drift < 1e-3, "trial 99's joints are {drift:e} rad from trial 0's");
    // docs/task-space.md's comparison (2x): osc 6.6e-5 m, 2.3e-4 rad; task-pd 4.8e-3 m, 1.6e-2 rad.
    let cmp = dir.path().join("compare");
    let args = ["compare", file.to_str().unwrap(), "--out", cmp.to_str().unwrap(), "--controllers", "osc,task-pd"];
    let o = ilnn(&[&args[..], &["--trials", "1", "-q"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (c, want_m, want_rad) in [("osc", 6.6e-5, 2.3e-4), ("task-pd", 4.8e-3, 1.6e-2)] {
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(cmp.join(c).join("summary.json")).unwrap()).unwrap();
        let (m, rad) =
            (s["final_error_by_unit"]["m"].as_f64().unwrap(), s["final_error_by_unit"]["rad"].as_f64().unwrap());
        assert!(within(m, want_m) && within(rad, want_rad), "{c}: {m:e} m, {rad:e} rad");
    }
    // At the position task's posture the 6 × 6 Jacobian is singular, and validate says where.
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("q = [0.0, 3.5, 2.0, 0.5, 1.5, 0.0]", "q = [0.0, 3.5, 2.0, 0.0, 0.0, 0.0]");
    let singular = file.with_file_name("jaco_pose_singular.toml");
    std::fs::write(&singular, text).unwrap();
    let o = ilnn(&["validate", singular.to_str().unwrap()]);
    std::fs::remove_file(&singular).unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("near a singularity: at sample 0"), "{err}");
}

/// Franka's Panda from its ROS description with its tip in task space (`examples/peers/panda_task_space.toml`:
/// only the model, the frame, the axes, the posture and a 10 cm loop), issue 38's redundant arm with a light
/// wrist. `validate` finds the least-norm torque would move the joints 44 times faster than the task needs and
/// takes the least joint acceleration (`w_j = M_jj(q_0)²`) with the nominal along the path (both saved in
/// `experiment.toml`); the tip is below 1e-4 m from trial 1 and holds 9.0e-6 m over 100 trials with no
/// safeguard response, the first trials falling at the predicted rate. The paper's least norm
/// (`input_weight = [1]`) and the dynamically consistent `w_j = M_jj` lose the path in trial 0; with the
/// nominal taken at `q_0` only the weighted law's error grows back (docs/task-space.md).
#[test]
fn franka_pandas_tip_in_task_space_learns_with_defaults() {
    let file = root().join("examples/peers/panda_task_space.toml");
    let (said, ratio) = validated_figure(&file, "moves the joints ");
    assert!(said.contains("task law: least joint acceleration") && ratio > 10.0, "{said}");
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"];
        let o = ilnn(&[&args[..], extra].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (out, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (plain, err) = run("defaults", &["--trials", "100"]);
    let e = common::errors(&plain);
    let first = e.iter().position(|v| *v < 1e-4).unwrap_or_else(|| panic!("never below 1e-4 m: {e:?}"));
    assert!(first < 10 && first.abs_diff(1) <= 1, "below 1e-4 m from trial {first}: {e:?}");
    assert!(e[first..].iter().all(|v| *v < 1e-4), "back above 1e-4 m: {e:?}");
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(e[0], 3.9e-4) && near(e[99], 9.0e-6), "trial 0 {:e}, trial 99 {:e}", e[0], e[99]);
    // The error falls to its floor by trial 3, too soon for the summary's rule (pairs above 10 times the
    // settled error); trial 0 to 1 is the measured contraction, beside the predicted one.
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(plain.join("summary.json")).unwrap()).unwrap();
    let predicted = s["predicted_contraction"].as_f64().unwrap();
    let measured = e[1] / e[0];
    assert!(measured < 2.0 * predicted && measured > predicted / 2.0, "{measured} vs predicted {predicted}");
    assert!(!err.contains("did not fall") && !err.contains("grew"), "{err}");
    assert!(s["safeguard"].as_array().is_none_or(|r| r.is_empty()), "no safeguard response: {}", s["safeguard"]);
    // The weights saved are M_jj(q_0)² (the derived posture term's K_p is ω_ns² M_jj(q_0)).
    let saved: toml::Table = std::fs::read_to_string(plain.join("experiment.toml")).unwrap().parse().unwrap();
    let omega_ns = s["gains"]["omega"].as_f64().unwrap() / 10.0;
    let inertia: Vec<f64> = saved["controller"]["null_space"]["kp"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k.as_float().unwrap() / (omega_ns * omega_ns))
        .collect();
    let weights: Vec<f64> =
        saved["controller"]["input_weight"].as_array().unwrap().iter().map(|w| w.as_float().unwrap()).collect();
    assert_eq!(weights.len(), 7);
    for (w, m) in weights.iter().zip(&inertia) {
        assert!((w - m * m).abs() <= 1e-9 * w, "w = {w} vs M_jj² = {}", m * m);
    }
    let with = |power: i32| -> String {
        let w: Vec<String> = inertia.iter().map(|m| format!("{:e}", m.powi(power))).collect();
        format!("controller.input_weight=[{}]", w.join(", "))
    };
    // The paper's least norm and the dynamically consistent metric, w = M_jj, lose the path in trial 0.
    let (least_norm, err) = run("least_norm", &["--trials", "6", "--set", &with(0)]);
    assert!(err.contains("this run is not learning") && common::errors(&least_norm)[5] > 0.1, "{err}");
    // Its wrist's motor clips from trial 0 on, and the warning says so.
    assert!(err.contains("the motor of `panda_joint7` was clipped to its limit first in trial 0"), "{err}");
    let (consistent, _) = run("consistent", &["--trials", "6", "--set", &with(1)]);
    assert!(common::errors(&consistent)[5] > 0.1, "{:?}", common::errors(&consistent));
    // The default nominal is taken along the path for the weighted law (saved so); with it taken at q_0 only
    // the weighted law's error grows back after about trial 30 (here without the safeguard, which would hold it).
    assert_eq!(saved["controller"]["nominal"]["along_path"].as_bool(), Some(true));
    let at_start =
        ["controller.nominal.kind=\"model\"", "controller.nominal.along_path=false", "safeguard.enabled=false"];
    let (at_q0, err) =
        run("at_q0", &["--trials", "100", "--set", at_start[0], "--set", at_start[1], "--set", at_start[2]]);
    let u = common::errors(&at_q0);
    // As it grows back its motors clip, and the anti-windup holds it near 3.7e-4 m; without it, it winds on to
    // 1.5e-3 m by trial 99.
    assert!(u[3] < 2.6e-5 && u[99] > 2e-4 && u[99] < 7.5e-4, "trial 3 {:e}, trial 99 {:e}", u[3], u[99]);
    assert!(err.contains("grew back"), "{err}");
    let wound = ["--trials", "100", "--set", at_start[0], "--set", at_start[1], "--set", at_start[2]];
    let (wound, _) = run("at_q0_wound", &[&wound[..], &["--set", "controller.anti_windup=false"]].concat());
    let w = common::errors(&wound);
    assert!(w[99] > 7.5e-4 && w[99] < 3e-3, "without the anti-windup: trial 99 {:e}", w[99]);
}

/// The same Panda tracking its whole pose (`examples/peers/panda_pose.toml`: the 10 cm loop while turning
/// 0.3 rad about z and 0.2 rad about x, 6 coordinates on 7 joints), issue 38's pose task on a Franka. With
/// defaults `validate` keeps the least norm (the least-norm torque moves the joints 5.4 times faster than the
/// task needs, within 10); below 1e-4 m/rad from trial 1 and never above over 100 trials (2.6e-5 rad, 8.0e-6 m
/// at trial 99), no sample saturated, no safeguard response, and trial 0 to 1 falls at the predicted rate.
#[test]
fn franka_pandas_pose_learns_with_defaults() {
    let file = root().join("examples/peers/panda_pose.toml");
    let (said, ratio) = validated_figure(&file, "moves the joints ");
    assert!(said.contains("task law: least norm") && (4.0..10.0).contains(&ratio), "{said}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pose");
    let (e, first, s) = run_and_hold("panda_pose", &file, &out);
    assert_eq!(first, 1, "below 1e-4 m/rad from trial {first}: {e:?}");
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(e[0], 4.1e-4) && near(e[99], 2.6e-5), "trial 0 {:e}, trial 99 {:e}", e[0], e[99]);
    let predicted = s["predicted_contraction"].as_f64().unwrap();
    let measured = e[1] / e[0];
    assert!(measured < 2.0 * predicted && measured > predicted / 2.0, "{measured} vs predicted {predicted}");
    assert!(s["safeguard"].as_array().is_none_or(|r| r.is_empty()), "no safeguard response: {}", s["safeguard"]);
    let saturated: Vec<f64> = common::trials(&out).iter().map(|t| t["saturated_fraction"].as_f64().unwrap()).collect();
    assert!(saturated.iter().all(|f| *f == 0.0), "{saturated:?}");
    let (position, orientation) = common::pose_errors(&out, 99);
    assert!(near(position, 8.0e-6) && near(orientation, 2.6e-5), "{position:e} m, {orientation:e} rad");
}

/// The damped light arm of the issue "hard arms": UFactory's xArm7 as published (`examples/peers/xarm7.toml`),
/// damping and 1 N·m of dry friction on every joint, a 1.3e-4 kg·m² wrist. With defaults `validate` takes
/// the control period's inertia for the nominal (the period lowers the wrist's input gain some 300 times
/// below `M⁻¹`'s); the run is below 1e-4 rad within 10 trials and never above it after, over 100 trials,
/// with the safeguard going back to the best trial where the error grows. The rigid body's nominal does not
/// learn (above 1e-3 rad after 10 trials), and without the safeguard the error grows back above 1e-4
/// (docs/own-arm.md, "Damped light links with friction").
#[test]
fn the_damped_light_xarm7_learns_with_defaults_and_holds() {
    let file = root().join("examples/peers/xarm7.toml");
    let (said, ratio) = validated_figure(&file, "lowers the input gain up to ");
    assert!(said.contains("nominal Ĝ_0: (M(q) + D_T)⁻¹") && ratio > 100.0, "{said}");
    assert!(said.contains("safeguard: on (the default): where one coordinate's error grows 2 trials"), "{said}");
    // Its dry friction is named as what the prediction does not cover.
    assert!(
        said.contains("dry friction on 7 joints (`joint1` 1 N·m,") && said.contains("which neither covers"),
        "{said}"
    );
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, trials: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", trials, "-q"];
        let o = ilnn(&[&args[..], extra].concat());
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        (out, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (out, err) = run("defaults", "100", &[]);
    let e = common::errors(&out);
    let first = e.iter().position(|v| *v < 1e-4).unwrap_or_else(|| panic!("never below 1e-4: {e:?}"));
    assert!(first < 10 && first.abs_diff(2) <= 2, "below 1e-4 from trial {first}: {e:?}");
    assert!(e[first..].iter().all(|v| *v < 1e-4), "back above 1e-4: {e:?}");
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(e[0], 3.1e-3) && near(e[99], 2.8e-5), "trial 0 {:e}, trial 99 {:e}", e[0], e[99]);
    // The safeguard said so once and recorded each response; its first went back to the best trial so far.
    assert_eq!(err.matches("grew trial after trial").count(), 1, "{err}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let events = s["safeguard"].as_array().expect("safeguard responses");
    let best = events[0]["restored_trial"].as_u64().unwrap() as usize;
    let lowest = e[..=events[0]["trial"].as_u64().unwrap() as usize].iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(e[best], lowest, "restored the best trial so far: {events:?}");
    // The rigid body's nominal, all else default, and no safeguard: what the defaults replace.
    let nominal = ["controller.nominal.kind=\"model\"", "controller.nominal.along_path=true"];
    let mass = ["--set", nominal[0], "--set", nominal[1], "--set", "controller.nominal.from=\"mass\""];
    let (mass, _) = run("mass", "10", &mass);
    assert!(common::errors(&mass)[9] > 1e-3, "{:?}", common::errors(&mass));
    let (free, _) = run("unguarded", "30", &["--set", "safeguard.enabled=false"]);
    let f = common::errors(&free);
    assert!(f[..30].iter().any(|v| *v < 1e-4) && f[29] > 1e-4, "{f:?}");
}

/// Issue 38's gripper on mimic joints: the repository's Robotiq 2F-85 (`models/robotiq_2f85.urdf`, one
/// knuckle joint and five that follow it by `<mimic>`) in place of the Panda's hand, attached by URDF
/// (`make peers`), the gripper left out of `joints`. MuJoCo makes the five mimics joint equalities; the
/// six gripper joints stay passive. With defaults it learns as the Panda alone does (below 1e-4 rad from
/// trial 2, 7.4e-7 at trial 99, never back above), the measured contraction beside the predicted one
/// (`peer` holds both within 2x), and the joints of the gripper follow the knuckle.
#[test]
fn franka_panda_with_a_robotiq_gripper_on_mimic_joints_learns_and_holds() {
    let model = root().join(
        ".deps/example-robot-data-6.0.0/share/example-robot-data/robots/panda_description/urdf/panda_robotiq85.urdf",
    );
    let o = ilnn(&["inspect", model.to_str().unwrap()]);
    let inspected = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(inspected.matches("mimics finger_joint").count(), 5, "{inspected}");
    assert!(!inspected.contains("panda_finger_joint"), "the Panda's own hand is replaced: {inspected}");
    let s = peer("panda_robotiq85", (1.5e-3, 2, 7.4e-7));
    let (predicted, _, measured) = contractions(&s);
    assert!(measured < 2.0 * predicted && measured > predicted / 2.0, "{measured} vs predicted {predicted}");
    assert!(s["safeguard"].as_array().is_none_or(|e| e.is_empty()), "no safeguard response: {}", s["safeguard"]);
}

/// The same gripper on the damped light xArm7 (`examples/peers/xarm7_robotiq85.toml`): with defaults below
/// 1e-4 rad from trial 2 and never back above it over 100 trials, as the xArm7 alone (its dry friction makes
/// the error grow back without the safeguard, with the gripper or without).
#[test]
fn the_xarm7_with_a_robotiq_gripper_on_mimic_joints_learns_and_holds() {
    let file = root().join("examples/peers/xarm7_robotiq85.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = ilnn(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "100", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = common::errors(&out);
    let first = e.iter().position(|v| *v < 1e-4).unwrap_or_else(|| panic!("never below 1e-4: {e:?}"));
    assert!(first < 10 && first.abs_diff(2) <= 2, "below 1e-4 from trial {first}: {e:?}");
    assert!(e[first..].iter().all(|v| *v < 1e-4), "back above 1e-4: {e:?}");
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(e[0], 2.5e-3) && near(e[99], 3.9e-5), "trial 0 {:e}, trial 99 {:e}", e[0], e[99]);
}

/// The kitchen Franka in task space, its tip (`franka_kitchen_task_space.toml`, the 10 cm loop) and its whole
/// pose (`franka_kitchen_pose.toml`, a 5 cm loop turning 0.1 rad about z and x). `validate` takes the control
/// period's inertia (`J (M + D_T)⁻¹`, the damping lowers the input gain 8.9 times) and chooses the gains on
/// the plant's own loop reduced to the task (`setup::task_loop`), which the hand model's double integrator
/// finds too slow; the tip with the least joint acceleration, the pose with the least norm. Each: below 1e-4
/// (m, m/rad) from trial 1, never above over 100 trials, no safeguard response, no warning; the measured
/// contraction within 2x of the modelled one (the reduced loop's own trials), trial 0 to 1 within 2x of the
/// predicted rate. A run resumed half-way ends bit-identical to one never stopped (its gains read back as given
/// keep the reduced loop's figures). The hand model's own gains for the pose are refused by the reduced loop
/// (5.11 at Nyquist) and, allowed, grow back. With the rigid body's `J M⁻¹` the tip loses the path in trial 0
/// (docs/task-space.md).
#[test]
fn the_kitchen_franka_learns_its_tip_and_pose_in_task_space_with_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    for (name, law, (t0, t99)) in [
        ("franka_kitchen_task_space", "task law: least joint acceleration", (5.0e-4, 1.1e-6)),
        ("franka_kitchen_pose", "task law: least norm", (1.9e-3, 1.2e-6)),
    ] {
        let file = root().join(format!("examples/peers/{name}.toml"));
        let (said, ratio) = validated_figure(&file, "lowers the input gain up to ");
        assert!(said.contains("nominal Ĝ_0: (M(q) + D_T)⁻¹") && (4.0..20.0).contains(&ratio), "{said}");
        assert!(said.contains(law) && said.contains("worst over 4 postures"), "{name}: {said}");
        let (e, first, s) = run_and_hold(name, &file, &dir.path().join(name));
        assert_eq!(first, 1, "{name}: below 1e-4 from trial {first}: {e:?}");
        assert!(near(e[0], t0) && near(e[99], t99), "{name}: trial 0 {:e}, trial 99 {:e}", e[0], e[99]);
        assert_eq!(s["sample_rate_margin"]["model"], "plant", "{name}");
        let (measured, modelled) =
            (s["measured_contraction"].as_f64().unwrap(), s["modelled_contraction"].as_f64().unwrap());
        assert!(measured < 2.0 * modelled && measured > modelled / 2.0, "{name}: {measured} vs modelled {modelled}");
        let (predicted, first_ratio) = (s["predicted_contraction"].as_f64().unwrap(), e[1] / e[0]);
        assert!(first_ratio < 2.0 * predicted, "{name}: trial 0 to 1 {first_ratio} vs predicted {predicted}");
        // The band figure is the first trials'; the later ones fall between it and the loop's slowest.
        let slowest = slowest_above_band(&said);
        assert!((predicted..slowest).contains(&measured), "{name}: {predicted} < {measured} < {slowest}");
        assert!(s["safeguard"].as_array().is_none_or(|r| r.is_empty()), "{name}: {}", s["safeguard"]);
    }
    // A resumed run reads the gains chosen on the reduced loop back as given, and keeps that loop's figures:
    // it ends as one never stopped (summary.json and every file).
    let pose = root().join("examples/peers/franka_kitchen_pose.toml");
    let (whole, part) = (dir.path().join("whole"), dir.path().join("part"));
    for (out, trials) in [(&whole, "6"), (&part, "3")] {
        assert!(
            ilnn(&["run", pose.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", trials, "-q"])
                .status
                .success()
        );
    }
    assert!(ilnn(&["resume", part.to_str().unwrap(), "--trials", "6", "-q"]).status.success());
    common::assert_same_files(&whole, &part);
    // The pose with the hand model's gains (its double integrator's choice, given; no safeguard): it learns,
    // then a torque alternating from sample to sample on the damped wrist grows the error back.
    let out = dir.path().join("hand");
    let hand = [
        "controller.formulation.lambda=67.5117",
        "controller.formulation.kp=4557.8356",
        "controller.formulation.kd=135.0235",
        "controller.gamma=168.7794",
        "controller.gamma_f=168.7794",
        "safeguard.enabled=false",
    ];
    let mut args = vec!["run", pose.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "7", "-q"];
    hand.iter().for_each(|h| args.extend(["--set", h]));
    // The reduced loop refuses them, naming the growth at Nyquist; allowed, the run shows it.
    let refused = ilnn(&args);
    let said = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{said}");
    assert!(
        said.contains("break the sample-rate margin") && said.contains("at 1.00 of the Nyquist frequency"),
        "{said}"
    );
    args.push("--allow-unstable");
    assert!(ilnn(&args).status.success());
    let h = common::errors(&out);
    assert!(h[3] < 1e-4 && h[6] > 1e-3, "the hand model's gains: {h:?}");
    // The ROS Panda's larger pose loop (panda_pose.toml's 10 cm turning 0.3 rad) on this arm: neither the ILNN
    // nor `osc` follows it (the motors saturate).
    let text = std::fs::read_to_string(&pose).unwrap();
    let big = text.replace("../../.deps", root().join(".deps").to_str().unwrap()).replace(
        "[0.05, 0.0, 0.0, 0.0, 0.0, 0.1], [0.05, 0.05, 0.0, 0.1, 0.0, 0.1]",
        "[0.1, 0.0, 0.0, 0.0, 0.0, 0.3], [0.1, 0.1, 0.0, 0.2, 0.0, 0.3]",
    );
    assert_ne!(big, text);
    let big_file = dir.path().join("big_pose.toml");
    std::fs::write(&big_file, big).unwrap();
    let out = dir.path().join("big");
    let o = ilnn(&[
        "compare",
        big_file.to_str().unwrap(),
        "--controllers",
        "ilnn,osc",
        "--trials",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for c in ["ilnn", "osc"] {
        let e = common::errors(&out.join(c));
        assert!(e.iter().all(|v| *v > 0.1), "{c} on the larger pose loop: {e:?}");
    }
    // The rigid body's nominal, all else default: trial 0 loses the path.
    let file = root().join("examples/peers/franka_kitchen_task_space.toml");
    let out = dir.path().join("rigid");
    let mass =
        ["controller.nominal.kind=\"model\"", "controller.nominal.along_path=true", "controller.nominal.from=\"mass\""];
    let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "6", "-q"];
    let o = ilnn(&[&args[..], &["--set", mass[0], "--set", mass[1], "--set", mass[2]]].concat());
    let (err, r) = (String::from_utf8_lossy(&o.stderr), common::errors(&out));
    assert!(err.contains("the error did not fall") && r[0] > 0.1 && r[5] > 0.1, "{r:?}: {err}");
}

/// Issue 38's second Franka: the Franka Kitchen's Panda from gymnasium-robotics (`make peers`), its position
/// servos turned into motors (forcerange ±87/±12 N·m kept as limits), joint damping 100 and 10 N·m·s/rad.
/// In joint space (`examples/peers/franka_kitchen.toml`) it learns with defaults: below 1e-4 rad from trial 2
/// and never above over 100 trials, at 0.40 per trial measured beside 0.40 modelled (the loop model's trials
/// over the same pairs of trials, through the 23 postures its 1000 samples allow; 0.55 through 4), where the
/// motion's band alone says 0.17.
#[test]
fn the_kitchen_franka_learns_in_joint_space_with_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, trials: &str, extra: &[&str]| {
        let file = root().join(format!("examples/peers/{name}.toml"));
        let out = dir.path().join(format!("{name}{}", extra.len()));
        let args = ["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", trials, "-q"];
        let o = ilnn(&[&args[..], extra].concat());
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        (out, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    let learns = |e: &[f64], from: usize, (t0, t99): (f64, f64)| {
        let first = e.iter().position(|v| *v < 1e-4).unwrap_or_else(|| panic!("never below 1e-4: {e:?}"));
        assert!(first < 10 && first.abs_diff(from) <= 2, "below 1e-4 from trial {first}: {e:?}");
        assert!(e[first..].iter().all(|v| *v < 1e-4), "back above 1e-4: {e:?}");
        assert!(near(e[0], t0) && near(e[99], t99), "trial 0 {:e}, trial 99 {:e}", e[0], e[99]);
    };
    let summary = |out: &Path| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap()
    };
    let (joints, err) = run("franka_kitchen", "100", &[]);
    learns(&common::errors(&joints), 2, (5.8e-3, 4.2e-8));
    let s = summary(&joints);
    let (measured, modelled) =
        (s["measured_contraction"].as_f64().unwrap(), s["modelled_contraction"].as_f64().unwrap());
    assert!(
        near(measured, 0.40) && (modelled / measured - 1.0).abs() < 0.1,
        "measured {measured}, modelled {modelled}"
    );
    assert!(measured < 2.0 * modelled && measured > modelled / 2.0, "{measured} vs modelled {modelled}");
    assert!(!err.contains("warning"), "{err}");
    // The band figure is the first trials' rate only: the error moves up out of the motion's band, and the
    // ratios slow from 0.04 to above 0.5 (docs/own-arm.md). `validate` says where the loop is slower than 0.5
    // a trial (from harmonic 4, just above the band's 3) and its slowest (0.968); the measured rate lies
    // between the band's and that.
    let band = s["predicted_contraction"].as_f64().unwrap();
    assert!(near(band, 0.17) && measured > 2.0 * band, "band {band}, measured {measured}");
    let e = common::errors(&joints);
    assert!(near(e[1] / e[0], 0.04) && e[7] / e[6] > 0.5, "{e:?}");
    let file = root().join("examples/peers/franka_kitchen.toml");
    let (said, harmonic) = validated_figure(&file, "per trial from 2.0 Hz (harmonic ");
    let slowest = slowest_above_band(&said);
    assert_eq!(harmonic, 4.0, "{said}");
    assert!((band..slowest).contains(&measured) && near(slowest, 0.968), "{band} < {measured} < {slowest}: {said}");
}
