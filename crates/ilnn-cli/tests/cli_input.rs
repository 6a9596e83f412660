//! End-to-end runs of the `ilnn` binary on bad input: one-line errors naming the key, exit codes, nothing on disk damaged.

mod common;

use std::path::{Path, PathBuf};

use common::*;

#[test]
fn bad_experiments_exit_2_name_the_problem_and_leave_outputs_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let no_motor = d.join("no_motor.xml");
    std::fs::write(
        &no_motor,
        r#"<mujoco><worldbody><body><joint name="a" type="hinge"/><geom size="0.1" mass="1"/>
           <body pos="1 0 0"><joint name="b" type="hinge"/><geom size="0.1" mass="1"/></body></body></worldbody>
           <actuator><motor joint="a"/></actuator></mujoco>"#,
    )
    .unwrap();
    let malformed = d.join("malformed.xml");
    std::fs::write(&malformed, "<mujoco><worldbody>").unwrap();
    let cases: Vec<(PathBuf, Vec<String>)> = vec![
        (experiment(d, "missing_model.toml", "", "").with_file_name("missing_model.toml"), vec![]),
        (experiment(d, "unknown_joint.toml", "joints = [\"shoulder\", \"wrist\"]", ""), vec!["`wrist`".into()]),
        (experiment(d, "period.toml", "control_period = 0.0015", ""), vec!["0.0015".into(), "multiple".into()]),
        (experiment(d, "deadzone.toml", "", "[controller]\ndeadzone = [-1e-3]\n"), vec!["controller.deadzone".into()]),
        (
            experiment(d, "kernel.toml", "", "[controller.kernel]\nkind = \"previous_trial\"\n"),
            vec!["controller.kernel".into(), "positive real".into()],
        ),
        (experiment(d, "nan.toml", "", "[controller]\ngamma = [nan]\n"), vec!["controller.gamma".into()]),
        (experiment(d, "unknown_key.toml", "", "speed = 3\n"), vec!["speed".into(), "unknown_key.toml:".into()]),
    ];
    // The missing model case: point the model somewhere that does not exist.
    let text = std::fs::read_to_string(&cases[0].0).unwrap().replace("two_link_arm.xml", "gone.xml");
    std::fs::write(&cases[0].0, text).unwrap();
    let mut all = cases;
    all[0].1 = vec!["gone.xml".into(), "not found".into()];
    for (model, needle) in [(&malformed, "malformed.xml"), (&no_motor, "`b` has no motor")] {
        let p = experiment(d, &format!("{needle}.toml").replace(['`', ' '], "_"), "joints = [\"a\", \"b\"]", "");
        let text = std::fs::read_to_string(&p).unwrap();
        let text = text.replace(&format!("{:?}", root().join("models/two_link_arm.xml")), &format!("{model:?}"));
        let text = if needle == "malformed.xml" { text.replace("joints = [\"a\", \"b\"]", "") } else { text };
        std::fs::write(&p, text).unwrap();
        all.push((p, vec![needle.to_string()]));
    }
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "precious").unwrap();
    for (exp, needles) in &all {
        let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--force", "--quiet"]);
        let mut n: Vec<&str> = needles.iter().map(String::as_str).collect();
        let file = exp.file_name().unwrap().to_str().unwrap().to_string();
        if !n.iter().any(|s| s.contains(".xml")) {
            n.push(&file);
        }
        assert_clean_failure(&o, 2, &n);
        assert_eq!(std::fs::read_to_string(out.join("keep.txt")).unwrap(), "precious", "{file} touched the output");
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
    }
    // No --force on a non-empty folder.
    let ok = experiment(d, "ok.toml", "", "");
    let o = ilnn(&["run", ok.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_clean_failure(&o, 2, &["not empty", "--force"]);
    // No stray temporary folders.
    let stray: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(stray.is_empty());
}

#[test]
fn divergence_exits_3_and_writes_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(
        dir.path(),
        "unstable.toml",
        "",
        "trials = 20\ndivergence_limit = 0.01\n[controller]\ngamma = [1e6]\ngamma_f = [1e6]\n",
    );
    let text = std::fs::read_to_string(&exp).unwrap().replacen("trials = 3\n", "", 1);
    std::fs::write(&exp, text).unwrap();
    let out = dir.path().join("out");
    // Refused before anything runs or is written: exit 2, naming the keys.
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_clean_failure(&o, 2, &["`controller.gamma` ≤ ", "--allow-unstable"]);
    assert!(!out.exists());
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--allow-unstable"]);
    assert_clean_failure(&o, 3, &["diverged at trial", "sample"]);
    // Predicted before the run: the gains are far beyond the sample-rate bound.
    assert!(stderr(&o).starts_with("warning: the feedback within a trial is unstable"), "{}", stderr(&o));
    let s = summary(&out);
    assert_eq!(s["diverged"], true);
    assert!(s["failure"]["trial"].is_u64() && s["failure"]["sample"].is_u64());
    assert!(trials(&out).iter().all(|t| t["max_abs_error"].is_f64()));
}

#[test]
fn validate_lists_every_problem() {
    let dir = tempfile::tempdir().unwrap();
    let ok = experiment(dir.path(), "ok.toml", "", "");
    let o = ilnn(&["validate", ok.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("ok: 2 joints") && out.contains("sample-rate margin: contraction"), "{out}");
    assert!(out.contains("along the reference (the slowest of 4 postures): contraction 0.2"), "{out}");
    assert!(out.contains("predicted per-trial contraction over the motion's frequencies: 0.167"), "{out}");
    // Undamped, the loop is nowhere much slower than over the motion's band (0.29 at its slowest).
    assert!(!out.contains("above the motion's frequencies the loop contracts more slowly"), "{out}");
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // Given gains beyond the sample-rate bound are a problem naming each key and its largest safe value
    // (exit 2); with --allow-unstable a warning.
    let fast = experiment(
        dir.path(),
        "fast.toml",
        "",
        "[controller]\ngamma = [3000]\ngamma_f = [3000]\nformulation = { kind = \"composite\", lambda = [20], kp = [400], kd = [40] }\n",
    );
    let o = ilnn(&["validate", fast.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    for needle in
        ["break the sample-rate margin", "`controller.gamma` ≤ ", "`controller.gamma_f` ≤ ", "--allow-unstable"]
    {
        assert!(stderr(&o).contains(needle), "`{needle}` missing: {}", stderr(&o));
    }
    let o = ilnn(&["validate", fast.to_str().unwrap(), "--allow-unstable"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: the feedback within a trial is unstable"), "{}", stderr(&o));
    let bad = experiment(
        dir.path(),
        "bad.toml",
        "joints = [\"shoulder\", \"wrist\"]\ncontrol_period = 0.0015",
        "trials = 0\n[controller]\ndeadzone = [-1.0]\nlead = 2\n[controller.kernel_f]\nkind = \"previous_trial\"\n",
    );
    let text = std::fs::read_to_string(&bad).unwrap().replacen("trials = 3\n", "", 1);
    std::fs::write(&bad, text).unwrap();
    let o = ilnn(&["validate", bad.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for needle in
        ["`trials`", "`wrist`", "`controller.deadzone`", "`controller.lead`", "`controller.kernel_f`", "5 problem(s)"]
    {
        assert!(err.contains(needle), "`{needle}` missing from:\n{err}");
    }
    assert!(!err.contains("panicked"));
}

#[test]
fn small_mismatches_found_by_trying_it_are_fixed() {
    let dir = tempfile::tempdir().unwrap();
    // `[initial] q` is optional (default q_d(0)): a file giving only `qd` runs.
    let only_qd = experiment(dir.path(), "qd.toml", "", "[initial]\nqd = [0.0, 0.0]\n");
    let o = ilnn(&["validate", only_qd.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // `--set controller.formulation.kp=[...]` on a file without a formulation defaults to composite.
    let plain = experiment(dir.path(), "plain.toml", "", "");
    let o = ilnn(&["validate", plain.to_str().unwrap(), "--set", "controller.formulation.kp=[100.0]"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("K_p = 100.0000"), "{}", String::from_utf8_lossy(&o.stdout));
    // A hand-edited checkpoint with zero samples is bad input (exit 2), not a panic; the folder is untouched.
    let out = dir.path().join("run");
    let o = ilnn(&["run", plain.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cp_path = out.join("checkpoint.json");
    let mut cp = ilnn_experiment::plumbing::parse_checkpoint(&std::fs::read(&cp_path).unwrap(), &cp_path).unwrap();
    cp.progress.schedule.samples = 0;
    // Edited with its checksum made anew (else the checksum refuses it first), so the schedule check speaks.
    std::fs::write(&cp_path, ilnn_experiment::plumbing::checkpoint_bytes(&cp).unwrap()).unwrap();
    let before = std::fs::read(out.join("trials.csv")).unwrap();
    let o = ilnn(&["resume", out.to_str().unwrap(), "--trials", "5"]);
    assert_clean_failure(&o, 2, &["does not match `experiment.toml`", "0 samples"]);
    assert_eq!(std::fs::read(out.join("trials.csv")).unwrap(), before);
}

#[test]
fn summaries_count_only_whole_trajectory_trials_and_an_unreachable_precision_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // A bound the first trial exceeds, so early trials cover only a segment: until a whole-trajectory trial
    // completes, there is no final error, and the segmental progress says how far training got.
    let seg = experiment(dir.path(), "seg.toml", "", "trials = 6\n[segmental]\nbound = 3e-6\nprecision = 2e-7\n");
    let text = std::fs::read_to_string(&seg).unwrap().replacen("trials = 3\n", "", 1);
    std::fs::write(&seg, text).unwrap();
    // P = 2e-7 rad is below the floor ε/Λ = 5e-5/143 = 3.5e-7 rad of the automatic gains: refused, naming the key.
    let out = dir.path().join("seg");
    let o = ilnn(&["run", seg.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_clean_failure(&o, 2, &["`segmental.precision`", "below the floor"]);
    let o = ilnn(&["validate", seg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // With a reachable precision the run goes, completing only short segments in its six trials.
    let o = ilnn(&[
        "run",
        seg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "segmental.precision=2.9e-6",
        "--set",
        "controller.deadzone=[1e-5]",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out);
    let samples = s["samples"].as_u64().unwrap();
    let trials = trials(&out);
    let short: Vec<f64> = trials
        .iter()
        .filter(|t| t["completed"] == true && t["horizon"].as_u64().unwrap() < samples)
        .map(|t| t["max_abs_error"].as_f64().unwrap())
        .collect();
    // Those segments end with small errors, which the summary used to report as the final error.
    assert!(!short.is_empty() && short.iter().all(|e| *e < 3e-6), "{trials:?}");
    assert!(trials.iter().all(|t| !(t["completed"] == true && t["horizon"].as_u64().unwrap() == samples)));
    assert!(s["final_max_abs_error"].is_null(), "{}", s["final_max_abs_error"]);
    assert!(s["first_trial_below"]["1e-3"].is_null());
    assert_eq!(s["segmental"]["full_trials"], 0);
    assert!(s["segmental"]["horizon_reached"].as_u64().unwrap() < s["samples"].as_u64().unwrap());
}

#[test]
fn configuration_errors_of_the_first_trial_are_found_before_it() {
    let dir = tempfile::tempdir().unwrap();
    // A null-space term on a joint-space plant used to fail in trial 0 as divergence (exit 3).
    let ns = experiment(dir.path(), "ns.toml", "", "[controller.null_space]\nkp = [1.0]\nkd = [1.0]\n");
    let out = dir.path().join("ns");
    let o = ilnn(&["run", ns.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_clean_failure(&o, 2, &["`controller.null_space`", "[task]"]);
    assert!(!out.exists());
    let validated = |p: &Path, needles: &[&str]| {
        let o = ilnn(&["validate", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        for n in needles {
            assert!(stderr(&o).contains(n), "`{n}` missing: {}", stderr(&o));
        }
    };
    validated(&ns, &["`controller.null_space`", "1 problem(s)"]);
    // A Gaussian basis without bias whose functions vanish at the reference (centres far away, narrow).
    let g = experiment(
        dir.path(),
        "g.toml",
        "",
        "[controller.basis]\nkind = \"gaussian\"\nscale = [1.0]\ncentres = [[1e3, 1e3, 1e3, 1e3]]\nwidth = 1e-3\nbias = false\n",
    );
    validated(&g, &["`controller.basis`", "φ_k(x_d) is zero at sample 0"]);
}

#[test]
fn an_error_inside_an_inline_table_names_the_key_and_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(
        dir.path(),
        "inline.toml",
        "",
        "[controller]\nformulation = { kind = \"composite\",\n  kp = \"fast\" }\n",
    );
    let text = std::fs::read_to_string(&exp).unwrap();
    let line = text.lines().position(|l| l.contains("kp = \"fast\"")).unwrap() + 1;
    let o = ilnn(&["validate", exp.to_str().unwrap()]);
    assert_clean_failure(&o, 2, &[&format!("inline.toml:{line}: invalid `controller.formulation.kp`")]);
}

#[test]
fn messages_name_what_is_wrong_and_partial_tables_take_their_defaults() {
    let dir = tempfile::tempdir().unwrap();
    // A joint named twice is named as such (not reported as a singular mass matrix).
    let dup = experiment(dir.path(), "dup.toml", "joints = [\"shoulder\", \"shoulder\"]", "");
    let out = dir.path().join("dup");
    let o = ilnn(&["run", dup.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_clean_failure(&o, 2, &["`plant.joints`", "joint `shoulder` is named twice"]);
    // `validate` lists it among its problems.
    let o = ilnn(&["validate", dup.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("joint `shoulder` is named twice") && !stderr(&o).contains("singular"),
        "{}",
        stderr(&o)
    );
    // `[controller.nominal]` with only `along_path` is the model's nominal (before, ``missing field `kind` ``);
    // with only `inertia`, a diagonal inertia, whose margin is not the model nominal's.
    let margin = |name: &str, table: &str| {
        let e = experiment(dir.path(), name, "", "");
        std::fs::write(&e, std::fs::read_to_string(&e).unwrap() + "\n" + table).unwrap();
        let o = ilnn(&["validate", e.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        out.lines().find(|l| l.starts_with("sample-rate margin")).unwrap().to_string()
    };
    let model = margin("default.toml", "");
    assert_eq!(margin("path.toml", "[controller.nominal]\nalong_path = true\n"), model);
    assert_ne!(margin("inertia.toml", "[controller.nominal]\ninertia = [0.05]\n"), model);
}

/// Every reference and controller key given a wrong length, a typo and a wrong type: the error names that key
/// (the file's own line for a file, `--set` for an override), exit 2, one line.
#[test]
fn every_wrong_reference_and_controller_key_is_the_key_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = experiment(dir.path(), "keys.toml", "", "");
    // (override, the key the error must name, a word it must say)
    let cases: &[(&str, &str, &str)] = &[
        ("reference.start=[0.0]", "reference.start", "expected one per joint (2)"),
        ("reference.goal=[0.1, 0.2, 0.3]", "reference.goal", "expected one per joint (2)"),
        ("reference.duration=\"long\"", "reference.duration", "number"),
        ("reference.start=\"zero\"", "reference.start", "list"),
        ("reference.duraton=2.0", "reference.duraton", "did you mean `duration`?"),
        ("reference.gaol=[0.1, 0.2]", "reference.gaol", "did you mean `goal`?"),
        ("controller.gamma=[1.0, 2.0, 3.0]", "controller.gamma", "3"),
        ("controller.gamma=\"fast\"", "controller.gamma", "number"),
        ("controller.gama=[100.0]", "controller.gama", "did you mean `gamma`?"),
        ("controller.deadzone=[1e-5, 1e-5, 1e-5]", "controller.deadzone", "3"),
        ("controller.deadzone=true", "controller.deadzone", "number"),
        ("controller.deadzon=[1e-5]", "controller.deadzon", "did you mean `deadzone`?"),
        ("controller.lead=\"one\"", "controller.lead", "whole number"),
        ("controller.anti_windup=3", "controller.anti_windup", "bool"),
        ("controller.formulation.kp=[1.0, 2.0, 3.0]", "controller.formulation.kp", "3"),
        ("controller.formulation.kpp=[1.0]", "controller.formulation.kpp", "did you mean `kp`?"),
    ];
    for (set, key, word) in cases {
        let o = ilnn(&["validate", file.to_str().unwrap(), "--set", set]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "--set {set}: {err}");
        let first = err.lines().next().unwrap_or_default();
        assert!(first.contains(&format!("invalid `{key}`")), "--set {set}: names another key: {first}");
        assert!(first.contains(word), "--set {set}: `{word}` missing: {first}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // The same typo written in the file: its own line and key.
    let text = std::fs::read_to_string(&file).unwrap().replace("duration = 0.3", "duraton = 0.3");
    std::fs::write(&file, &text).unwrap();
    let line = text.lines().position(|l| l.starts_with("duraton")).unwrap() + 1;
    let o = ilnn(&["validate", file.to_str().unwrap()]);
    let needle = format!("keys.toml:{line}: invalid `reference.duraton`: unknown field `duraton`");
    assert!(stderr(&o).contains(&needle) && stderr(&o).contains("did you mean `duration`?"), "{}", stderr(&o));
}
