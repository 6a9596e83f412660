//! End-to-end runs of the `ilnn` binary: inspect, the demo and its determinism, resume, plots, sweep, MuJoCo's log.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;

#[test]
fn inspect_prints_joints_actuators_and_mass_matrix() {
    let model = root().join("models/two_link_arm.xml");
    let o = ilnn(&["inspect", model.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    for n in ["shoulder", "elbow", "shoulder_motor", "ctrlrange [-300, 300]", "nq = 2", "0.001 s"] {
        assert!(out.contains(n), "`{n}` missing:\n{out}");
    }
    // M(0) = [p1 + p2 + 2 p3, p2 + p3; p2 + p3, p2] = [5.4, 1.63; 1.63, 0.76].
    assert!(out.contains("5.400000") && out.contains("1.630000") && out.contains("0.760000"), "{out}");
}

#[test]
fn inspect_lists_each_site_and_body_with_the_joints_that_move_it() {
    let model = root().join("models/three_link_planar.xml");
    let o = ilnn(&["inspect", model.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = |start: &str| out.lines().find(|l| l.trim_start().starts_with(start)).unwrap_or_default().to_string();
    assert!(line("tip ").contains("on link3") && line("tip ").ends_with("moved by j1, j2, j3"), "{out}");
    assert!(line("link1 ").ends_with("moved by j1") && line("link2 ").ends_with("moved by j1, j2"), "{out}");
}

#[test]
fn inspect_bad_files_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.xml");
    assert_clean_failure(&ilnn(&["inspect", missing.to_str().unwrap()]), 2, &["nope.xml", "not found"]);
    let bad = dir.path().join("bad.xml");
    std::fs::write(&bad, "<mujoco><worldbody><body></worldbody>").unwrap();
    assert_clean_failure(&ilnn(&["inspect", bad.to_str().unwrap()]), 2, &["bad.xml"]);
}

#[test]
fn demo_learns_and_is_byte_identical_twice() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for out in [&a, &b] {
        let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let s = summary(&a);
    assert_eq!(s["controller"], "ilnn");
    assert_eq!(s["diverged"], false);
    assert_eq!(s["trials_run"], 60);
    let rows = trials(&a);
    assert_eq!(rows.len(), 60);
    // The README's figures, with the automatic gains: 1.0e-4 rad in trial 0, below 1e-4 from trial 1
    // (1.7e-5 rad), settling at the deadzone floor ε/Λ = 5e-5/Λ ≈ 3.6e-7 rad (2x slack on errors, ±2 trials).
    let e = errors(&a);
    assert!((0.5e-4..2e-4).contains(&e[0]), "trial 0: {}", e[0]);
    assert!(s["first_trial_below"]["1e-4"].as_u64().unwrap() <= 3, "{}", s["first_trial_below"]);
    assert!(e[1] < 2.0 * 1.74e-5, "trial 1: {}", e[1]);
    let lambda = s["gains"]["lambda"][0].as_f64().unwrap();
    let floor = 5e-5 / lambda;
    let last = s["final_max_abs_error"].as_f64().unwrap();
    assert!((floor / 2.0..2.0 * floor).contains(&last) && last < 2.0 * 3.6e-7, "final {last} vs ε/Λ = {floor}");
    assert!(e[10..].iter().all(|v| *v < 2.0 * floor), "holds its floor: {e:?}");
    // Predicted and measured contraction side by side (README: 0.167 and 0.17), and computed as documented:
    // e[1]/e[0], the one pair above ten times the settled error. The prediction over the motion's band is, on
    // this undamped arm, the hand model's low-frequency value 1/(1 + 2Γ/ω) = 1/6 (docs/algorithm.md); the
    // stability margin's supremum over every frequency is 0.29.
    let (predicted, measured) =
        (s["predicted_contraction"].as_f64().unwrap(), s["measured_contraction"].as_f64().unwrap());
    assert!((predicted - 1.0 / 6.0).abs() < 0.005, "predicted {predicted}");
    assert!((measured / predicted - 1.0).abs() < 0.1, "{measured} vs {predicted}");
    let sup = s["sample_rate_margin"]["contraction"].as_f64().unwrap();
    assert!((sup - 0.29).abs() < 0.01, "the margin's supremum {sup}");
    let settled = e.iter().copied().fold(f64::INFINITY, f64::min);
    let pairs: Vec<f64> = e.windows(2).filter(|w| w[1] > 10.0 * settled).map(|w| w[1] / w[0]).collect();
    assert_eq!(s["measured_contraction_pairs"].as_u64().unwrap() as usize, pairs.len());
    assert_eq!(pairs.len(), 1);
    assert_eq!(measured, pairs[0]);
    // Each joint's own contraction, from trials.csv's `max_abs_error_by` (`;`-separated), computed the same way.
    let by: Vec<Vec<f64>> = rows
        .iter()
        .map(|t| t["max_abs_error_by"].as_str().unwrap().split(';').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(by.iter().zip(&e).all(|(b, e)| b.len() == 2 && b.iter().copied().fold(0.0, f64::max) == *e));
    for j in 0..2 {
        let ej: Vec<f64> = by.iter().map(|b| b[j]).collect();
        let settled = ej.iter().copied().fold(f64::INFINITY, f64::min);
        let mut r: Vec<f64> =
            ej.windows(2).filter(|w| w[0] > 10.0 * settled && w[1] > 10.0 * settled).map(|w| w[1] / w[0]).collect();
        r.sort_by(f64::total_cmp);
        let median = match r.len() {
            0 => None,
            n if n % 2 == 1 => Some(r[n / 2]),
            n => Some(0.5 * (r[n / 2 - 1] + r[n / 2])),
        };
        assert_eq!(s["measured_contraction_by"][j].as_f64(), median, "joint {j}: {r:?}");
    }
    assert_eq!(s["coordinates"], serde_json::json!(["shoulder", "elbow"]));
    let t0 = &rows[0];
    for key in [
        "trial",
        "horizon",
        "completed",
        "stopped_at",
        "max_abs_error",
        "rms_error",
        "max_abs_torque",
        "saturated_fraction",
        "end",
        "max_error_sample",
        "k2_max",
        "k2_premise_failed",
        "sv_clamped",
        "learned_samples",
        "max_abs_error_by",
    ] {
        assert!(t0.get(key).is_some(), "trials.csv lacks `{key}`");
    }
    assert!(s["peak_error"].as_f64().unwrap() >= t0["max_abs_error"].as_f64().unwrap());
    assert_eq!(std::fs::read(a.join("trials.csv")).unwrap(), std::fs::read(b.join("trials.csv")).unwrap());
    for f in ["trace_first.csv", "trace_last.csv", "state.json", "experiment.toml"] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn resumed_run_equals_the_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", a.to_str().unwrap(), "--trials", "10", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(a.join("checkpoint.json").is_file());
    let o = ilnn(&["resume", a.to_str().unwrap(), "--trials", "20", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", b.to_str().unwrap(), "--trials", "20", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["trials.csv", "trace_first.csv", "trace_last.csv", "state.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    assert_eq!(summary(&a)["trials_run"], 20);
    assert_eq!(trials(&a).len(), 20);
    let o = ilnn(&["resume", dir.path().to_str().unwrap()]);
    assert_clean_failure(&o, 2, &["checkpoint.json"]);
}

#[test]
fn plots_are_svg_with_labelled_axes_and_the_plotted_series() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path(), "short.toml", "", "");
    let out = dir.path().join("out");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let checks: [(&str, &[&str], usize); 4] = [
        ("learning_curve.svg", &["trial", "max |q_d − q| (rad)", "\nilnn\n"], 1),
        (
            "tracking.svg",
            &["time (s)", "joint 0 (rad)", "joint 1 (rad)", "\nq_d\n", "\nq, trial 0\n", "\nq, trial 2\n"],
            6,
        ),
        ("error.svg", &["time (s)", "max_j |q_d − q| (rad)", "\ntrial 0\n", "\ntrial 2\n"], 2),
        ("torque.svg", &["time (s)", "τ0 (N·m)", "τ1 (N·m)"], 4),
    ];
    for (file, labels, series) in checks {
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "{file} is not an SVG document");
        for l in labels {
            assert!(text.contains(l), "{file}: `{l}` missing");
        }
        // Data polylines have many points (legend swatches have two).
        let data = text
            .split("<polyline")
            .skip(1)
            .filter(|p| p.split("points=\"").nth(1).is_some_and(|pts| pts.split(' ').count() > 20))
            .count();
        assert!(data >= series, "{file}: {data} data series, expected {series}");
    }
}

#[test]
fn sweep_runs_the_grid_and_a_bad_point_fails_alone() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path(), "sweep.toml", "", "");
    let out = dir.path().join("sw");
    let o = ilnn(&[
        "sweep",
        exp.to_str().unwrap(),
        "--set",
        "controller.gamma=[100],[150],[-1]",
        "--set",
        "controller.deadzone=[5e-5],[1e-4]",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 of 6 points failed"));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("failed: ") && table.contains("`controller.gamma`: -1 (at index 0) must not be negative"),
        "{table}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("point,controller.gamma,controller.deadzone,status,final_max_abs_error,"), "{header}");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 6);
    // Sorted by final error: the four good points first, ascending.
    let finals: Vec<f64> = rows.iter().take(4).map(|r| r.split(',').nth(4).unwrap().parse().unwrap()).collect();
    assert!(finals.windows(2).all(|w| w[0] <= w[1]), "{finals:?}");
    assert!(rows[4].contains("failed") && rows[5].contains("failed"));
    let good: Vec<&str> = rows.iter().take(4).map(|r| r.split(',').next().unwrap()).collect();
    for (p, row) in good.iter().zip(&rows) {
        assert!(out.join(p).join("summary.json").is_file(), "{p} has no summary");
        // The margin column is the summary's contraction.
        let c: f64 = row.split(',').nth(7).unwrap().parse().unwrap();
        assert_eq!(c, summary(&out.join(p))["sample_rate_margin"]["contraction"].as_f64().unwrap());
    }
}

#[test]
fn mujoco_messages_go_into_the_runs_own_log_not_the_working_directory() {
    let dir = tempfile::tempdir().unwrap();
    // An absurd initial velocity makes MuJoCo warn in trial 0.
    let exp = experiment(dir.path(), "warn.toml", "", "[initial]\nqd = [1e300, 0.0]\n");
    let cwd = dir.path().join("cwd");
    std::fs::create_dir(&cwd).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .current_dir(&cwd)
        .args(["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let log = std::fs::read_to_string(out.join("mujoco.log")).expect("mujoco.log in the output folder");
    assert!(log.contains("QVEL"), "{log}");
    assert_eq!(std::fs::read_dir(&cwd).unwrap().count(), 0, "nothing written into the working directory");
}

#[test]
fn a_resumed_task_space_run_keeps_its_nominal_along_the_path() {
    // Segmental task-space training with `nominal.along_path`: networks beyond the horizon are not visited
    // before the checkpoint, and must still get their Ĝ_0[k] from the model after `resume` (they lost it).
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/three_link_task_space.toml");
    let seg = ["--set", "segmental.bound=3e-5", "--set", "segmental.precision=1e-5"];
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let run = |out: &Path, trials: &str| {
        let args =
            [&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--trials", trials], &seg[..]]
                .concat();
        let o = ilnn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(&a, "8");
    run(&b, "2");
    let o = ilnn(&["resume", b.to_str().unwrap(), "--trials", "8", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(a.join("trials.csv")).unwrap(), std::fs::read(b.join("trials.csv")).unwrap());
}
