//! End-to-end learning results of the `ilnn` binary that the docs quote: segmental training, comparisons,
//! task space, seven joints, the paper preset, learning `Ĝ`.

mod common;

use std::path::Path;

use common::*;

#[test]
fn segmental_example_keeps_the_bound_and_ends_precise() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link_segmental.toml");
    let (seg, whole) = (dir.path().join("seg"), dir.path().join("whole"));
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", seg.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&seg);
    let (b, p) = (s["segmental"]["bound"].as_f64().unwrap(), s["segmental"]["precision"].as_f64().unwrap());
    assert!(s["peak_error"].as_f64().unwrap() <= 1.05 * b, "peak {} vs B {b}", s["peak_error"]);
    let rows = trials(&seg);
    assert!(rows.iter().any(|t| t["stopped_at"].is_u64()), "some trial was stopped at the bound");
    let last = rows.last().unwrap();
    assert_eq!(last["completed"], true);
    assert_eq!(last["horizon"], 2000);
    assert!(last["max_abs_error"].as_f64().unwrap() < p);
    let o = ilnn(&[
        "run",
        exp.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
        "--quiet",
        "--set",
        "segmental.enabled=false",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let w = summary(&whole);
    assert!(w["segmental"].is_null());
    assert!(w["peak_error"].as_f64().unwrap() > b, "without segmentation the first trial exceeds B");
    // docs/segmental.md's table (2x on errors and sample counts, ±2 trials): segmental peak 2.036e-3 rad
    // (1.02 B), first whole trial below P at 8 after 6,878 simulated samples; whole trajectory peak 6.972e-3
    // rad, below P at trial 4 after 10,000; both end at 2.5e-6 rad.
    let below_p = |dir: &Path| {
        let t = trials(dir);
        let i = t
            .iter()
            .position(|t| t["completed"] == true && t["horizon"] == 2000 && t["max_abs_error"].as_f64().unwrap() < p)
            .unwrap();
        let simulated: u64 =
            t[..=i].iter().map(|t| t["stopped_at"].as_u64().unwrap_or(t["horizon"].as_u64().unwrap())).sum();
        (i, simulated)
    };
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    for (name, run, peak, first, simulated) in
        [("segmental", (&s, &seg), 2.036e-3, 8, 6878.0), ("whole", (&w, &whole), 6.972e-3, 4, 10_000.0)]
    {
        let (run, dir) = run;
        let (i, n) = below_p(dir);
        assert!(near(run["peak_error"].as_f64().unwrap(), peak), "{name}: peak {}", run["peak_error"]);
        assert!(i.abs_diff(first) <= 2 && near(n as f64, simulated), "{name}: below P at trial {i} after {n} samples");
        assert!(
            near(run["final_max_abs_error"].as_f64().unwrap(), 2.5e-6),
            "{name}: final {}",
            run["final_max_abs_error"]
        );
    }
    assert!(s["peak_error"].as_f64().unwrap() / b < 1.03, "peak within 2% of B (plus rounding)");
    // The paper's form (no init_from_last) over 200 trials: never a whole trial below P, the stops reach
    // sample 1354, peak 2.092e-3 rad (1.05 B).
    let paper = dir.path().join("paper");
    let o = ilnn(&[
        "run",
        exp.to_str().unwrap(),
        "--out",
        paper.to_str().unwrap(),
        "--quiet",
        "--trials",
        "200",
        "--set",
        "segmental.init_from_last=false",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ps = summary(&paper);
    assert!(ps["first_trial_below"]["1e-3"].is_null() && ps["final_max_abs_error"].is_null());
    let reach = trials(&paper).iter().filter_map(|t| t["stopped_at"].as_u64()).max().unwrap();
    assert!(near(reach as f64, 1354.0), "stops reached sample {reach}");
    assert!(near(ps["peak_error"].as_f64().unwrap(), 2.092e-3) && ps["peak_error"].as_f64().unwrap() / b < 1.06);
    // The plot of both runs parses as SVG and carries both series.
    let svg = dir.path().join("seg.svg");
    let o =
        ilnn(&["plot", seg.to_str().unwrap(), whole.to_str().unwrap(), "--horizon", "--out", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(text.contains("\nseg\n") && text.contains("\nwhole\n") && text.contains("horizon H (samples)"));
    assert!(text.matches("<polyline").count() >= 4, "two curves in each of two panels");
}

#[test]
fn compare_ranks_the_ilnn_against_the_baselines() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let out = dir.path().join("cmp");
    let o = ilnn(&[
        "compare",
        exp.to_str().unwrap(),
        "--controllers",
        "ilnn,rbf,pd,pd-ilc,ct",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    for c in ["ilnn", "rbf", "pd", "pd-ilc", "ct", "µs/sample", "params"] {
        assert!(table.contains(c), "{c} missing from the table:\n{table}");
    }
    let (ilnn_e, rbf_e, ilc_e) =
        (final_error(&out.join("ilnn")), final_error(&out.join("rbf")), final_error(&out.join("pd-ilc")));
    // docs/baselines.md's table: ILNN 3.6e-7, RBF 3.4e-5, PD-ILC 6.2e-5, computed torque 4.6e-7, PD 1.5e-3 rad
    // (2x slack each way), and the ratios quoted there.
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    let (ct_e, pd_e) = (final_error(&out.join("ct")), final_error(&out.join("pd")));
    for (name, v, doc) in [
        ("ilnn", ilnn_e, 3.62e-7),
        ("rbf", rbf_e, 3.42e-5),
        ("pd-ilc", ilc_e, 6.23e-5),
        ("ct", ct_e, 4.59e-7),
        ("pd", pd_e, 1.47e-3),
    ] {
        assert!(near(v, doc), "{name}: {v:e} vs documented {doc:e}");
    }
    assert!(ilnn_e <= rbf_e / 50.0, "ILNN {ilnn_e:e} vs RBF {rbf_e:e}");
    assert!(ilnn_e <= ilc_e / 50.0, "ILNN {ilnn_e:e} vs PD-ILC {ilc_e:e}");
    assert!(ilnn_e < ct_e, "ILNN {ilnn_e:e} vs computed torque {ct_e:e}");
    // The derived feedback is in the baselines' summaries and the saved experiment file.
    assert!(summary(&out.join("pd"))["baseline_settings"]["kp"].is_array());
    assert!(summary(&out.join("rbf")).get("baseline_settings").is_none(), "the RBF's feedback is given");
    for c in ["ilnn", "rbf", "pd", "pd-ilc", "ct"] {
        let s = summary(&out.join(c));
        assert_eq!(s["controller"], c);
        assert_eq!(s["trials_run"], 60);
        assert_eq!(trials(&out.join(c)).len(), 60);
    }
    assert_eq!(summary(&out.join("rbf"))["parameter_count"], 14, "7 nodes per joint");
    let csv = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "trial,ilnn,rbf,pd,pd-ilc,ct");
    assert_eq!(lines.len(), 61);
    let svg = std::fs::read_to_string(out.join("comparison.svg")).unwrap();
    assert!(svg.contains("\nrbf\n") && svg.contains("\npd-ilc\n") && svg.matches("<polyline").count() >= 5);
    let o = ilnn(&[
        "compare",
        exp.to_str().unwrap(),
        "--controllers",
        "ilnn,lqr",
        "--out",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_clean_failure(&o, 2, &["unknown controller `lqr`"]);
}

#[test]
fn liu_rbf_example_reproduces_the_published_errors() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/liu_rbf.toml");
    let out = dir.path().join("liu");
    let o =
        ilnn(&["compare", exp.to_str().unwrap(), "--controllers", "rbf", "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut rdr = csv::Reader::from_path(out.join("rbf/trace_first.csv")).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    let t_end: f64 = rows.last().unwrap()[0].parse().unwrap();
    assert!((t_end - 40.0).abs() < 1e-9);
    for (j, published) in [(0, 2.3e-3), (1, 8.9e-4)] {
        let e = rows
            .iter()
            .filter(|r| r[0].parse::<f64>().unwrap() >= t_end - 2.0 * std::f64::consts::PI)
            .map(|r| {
                (r[col(&format!("q_des{j}"))].parse::<f64>().unwrap()
                    - r[col(&format!("q{j}"))].parse::<f64>().unwrap())
                .abs()
            })
            .fold(0.0, f64::max);
        assert!(e < 1.5 * published && e > published / 1.5, "joint {j}: {e:e} vs published {published:e}");
    }
}

#[test]
fn three_link_arm_tracks_its_tip_path_and_the_joints_stay_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/three_link_task_space.toml");
    let out = dir.path().join("task");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "100", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out);
    // docs/task-space.md: 4.2e-4 m in trial 0, below 1e-4 m from trial 2, below 1e-5 m from trial 8, 1.1e-6 m
    // at the end (2x slack, ±2 trials), and the warning about the rough nominal.
    let first = s["first_trial_below"]["1e-4"].as_u64().expect("reaches 1e-4 m") as usize;
    assert!(first <= 4, "first trial below 1e-4 m: {first}");
    assert!(s["first_trial_below"]["1e-5"].as_u64().unwrap().abs_diff(8) <= 2, "{}", s["first_trial_below"]);
    let rows = trials(&out);
    let e = |i: usize| rows[i]["max_abs_error"].as_f64().unwrap();
    assert!((2.1e-4..8.4e-4).contains(&e(0)) && (0.55e-6..2.2e-6).contains(&e(99)), "{} {}", e(0), e(99));
    assert!(rows[first..].iter().all(|t| t["max_abs_error"].as_f64().unwrap() < 1e-4), "stays below 1e-4 m");
    assert!(stderr(&o).contains("no gains of the automatic family keep the safety factor"), "{}", stderr(&o));
    // Joint motion (state0..2 are the joints of the task-space plant) is the same in trial 0 and trial 99.
    for j in 0..3 {
        let (a, b) = (
            column_range(&out.join("trace_first.csv"), &format!("state{j}")),
            column_range(&out.join("trace_last.csv"), &format!("state{j}")),
        );
        assert!((a.0 - b.0).abs() < 0.001 && (a.1 - b.1).abs() < 0.001, "joint {j}: {a:?} then {b:?}");
        assert!(b.0 > -std::f64::consts::PI && b.1 < std::f64::consts::PI);
    }
    let svg = std::fs::read_to_string(out.join("path.svg")).unwrap();
    assert!(svg.contains("x (m)") && svg.contains("z (m)") && svg.contains("\ndesired\n"));
    // Errors in metres everywhere: the last line, the summary, the trace columns, the plot axes.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains(" m, peak ") && !stdout.contains(" rad"), "{stdout}");
    assert_eq!((s["tracked"].as_str(), s["unit"].as_str()), (Some("task"), Some("m")));
    let header = std::fs::read_to_string(out.join("trace_last.csv")).unwrap().lines().next().unwrap().to_string();
    assert!(header.starts_with("t,p_des0,p_des1,p0,p1,pd_des0,pd_des1,pd0,pd1,u0,"), "{header}");
    for (f, axis) in [("learning_curve.svg", "max |p_d − p| (m)"), ("error.svg", "(m)"), ("tracking.svg", "axis 0 (m)")]
    {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.contains(axis) && !svg.contains("(rad)"), "{f}: no `{axis}`");
    }
    // Without the nominal along the path, the single rough matrix at the start grows back (even with the gains
    // checked at 16 postures of the path's IK) until its motors clip: the anti-windup holds it there (6.8e-3 m
    // at trial 30), where without it the clipped motors wind the learning up to about 2 m by trial 24.
    let single = |anti_windup: bool| {
        let out = dir.path().join(format!("single_{anti_windup}"));
        let windup = format!("controller.anti_windup={anti_windup}");
        let o = ilnn(&[
            "run",
            exp.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--trials",
            "31",
            "--quiet",
            "--set",
            "controller.nominal.along_path=false",
            "--set",
            "safeguard.enabled=false",
            "--set",
            &windup,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        trials(&out)
    };
    let (held, wound) = (single(true), single(false));
    let e = |t: &[serde_json::Value], k: usize| t[k]["max_abs_error"].as_f64().unwrap();
    let windup_held: u64 = held.iter().map(|t| t["windup_held"].as_u64().unwrap()).sum();
    assert!(e(&held, 0) < 1e-3 && e(&held, 3) < 1e-4, "single matrix: {:e} then {:e}", e(&held, 0), e(&held, 3));
    assert!((2e-3..1e-2).contains(&e(&held, 30)) && windup_held > 0, "held: {:e}, {windup_held}", e(&held, 30));
    assert!(e(&wound, 30) > 0.5, "without the anti-windup: {:e}", e(&wound, 30));
    assert_eq!(wound.iter().map(|t| t["windup_held"].as_u64().unwrap()).sum::<u64>(), 0);
    // Baselines are joint-space controllers: a clear error.
    let o = ilnn(&[
        "compare",
        exp.to_str().unwrap(),
        "--controllers",
        "pd",
        "--out",
        dir.path().join("c").to_str().unwrap(),
    ]);
    assert_clean_failure(&o, 2, &["tracks joints only"]);
    // Divergence in task space is told in metres (exit 3, trial and sample named).
    let o = ilnn(&[
        "run",
        exp.to_str().unwrap(),
        "--out",
        dir.path().join("d").to_str().unwrap(),
        "--quiet",
        "--set",
        "divergence_limit=1e-5",
    ]);
    assert_clean_failure(&o, 3, &["diverged at trial 0, sample", "m exceeds the divergence limit 1.000e-5 m"]);
    let error_line = stderr(&o).lines().rfind(|l| l.starts_with("error: ")).unwrap_or_default().to_string();
    assert!(!error_line.contains("rad"), "{error_line}");
}

#[test]
fn seven_joint_arm_tracks_below_1e4_within_30_trials() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/seven_dof.toml");
    let out = dir.path().join("seven");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&out);
    assert_eq!(s["joints"].as_array().unwrap().len(), 7);
    // docs/task-space.md: below 1e-4 rad from trial 2, 1.2e-6 rad at the end, and a warning that the rough
    // diagonal nominal leaves no gains inside the safety factor at every posture.
    assert!(s["first_trial_below"]["1e-4"].as_u64().expect("reaches 1e-4 rad") <= 4, "{}", s["first_trial_below"]);
    assert!(s["final_max_abs_error"].as_f64().unwrap() < 2.0 * 1.17e-6, "{}", s["final_max_abs_error"]);
    assert_eq!(s["gains"]["within_safety"], false);
    assert!(stderr(&o).contains("no gains of the automatic family keep the safety factor"), "{}", stderr(&o));
}

#[test]
fn learning_g_changes_it_and_helps_on_a_wrong_nominal() {
    // The demo with Ĝ_0 = 3 M⁻¹ (torques three times too weak): γ_g = 0.1 learns Ĝ and lowers the error of
    // trials 1 to 3 against γ_g = 0 (docs/algorithm.md); γ_g = 1 is too much and diverges.
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let run = |gamma_g: &str| {
        let out = dir.path().join(format!("g{gamma_g}"));
        let o = ilnn(&[
            "run",
            exp.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--trials",
            "6",
            "--set",
            "controller.nominal.kind=model",
            "--set",
            "controller.nominal.scale=3",
            "--set",
            &format!("controller.gamma_g=[{gamma_g}]"),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let e = errors(&out);
        let state: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("state.json")).unwrap()).unwrap();
        let wg_nonzero = state["wg"].as_array().unwrap().iter().any(|w| w.as_f64().unwrap() != 0.0);
        (e, wg_nonzero)
    };
    let (fixed, fixed_learned) = run("0.0");
    let (learned, g_learned) = run("0.1");
    assert!(!fixed_learned && g_learned, "Ĝ changes only with γ_g > 0");
    for i in 1..=3 {
        assert!(learned[i] < 0.75 * fixed[i], "trial {i}: γ_g = 0.1 {:e} vs γ_g = 0 {:e}", learned[i], fixed[i]);
    }
}

#[test]
fn the_paper_preset_converges_then_grows_back_without_the_lead() {
    // docs/algorithm.md, "Departures from the paper": the laws as written (literal formulation, lead 0, exact
    // pseudo-inverse) on the demo reach 5.7e-5 rad by trial 17 and then grow back (1.5e-3 rad at trial 40);
    // the same with lead 1 stays at its floor (6.1e-5 rad).
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let errors = |extra: &[&str]| {
        let out = dir.path().join(format!("p{}", extra.len()));
        let args = [
            &[
                "run",
                exp.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "-q",
                "--trials",
                "41",
                "--set",
                "controller.preset=paper",
                // The paper's laws as they run, without the run's safeguard (which would hold the best).
                "--set",
                "safeguard.enabled=false",
            ],
            extra,
        ]
        .concat();
        let o = ilnn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        common::errors(&out)
    };
    let paper = errors(&[]);
    let best = (0..paper.len()).min_by(|a, b| paper[*a].total_cmp(&paper[*b])).unwrap();
    assert!((15..=19).contains(&best) && paper[best] < 2.0 * 5.7e-5, "best {:e} at {best}", paper[best]);
    assert!(paper[40] > 0.75e-3 && paper[40] < 3e-3, "trial 40: {:e}", paper[40]);
    let led = errors(&["--set", "controller.lead=1"]);
    assert!(led[20..].iter().all(|e| *e < 2.0 * 6.1e-5), "lead 1 holds: {led:?}");
}

#[test]
fn the_rbf_at_the_ilnns_feedback_uses_more_torque_and_ends_higher() {
    // docs/baselines.md, "At equal feedback": the demo with the RBF's Λ and K_v left to the derivation (the
    // same feedback as the PD baseline) and Γ = 1e4: 1.2e-4 rad at the end, 55.7 N·m peak, against the
    // ILNN's 3.6e-7 rad and 44.6 N·m. controllers.csv holds both, with the feedback.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("examples/two_link.toml")).unwrap();
    let text = text
        .replace("kv = [800.0]\nlambda = [20.0]\n", "")
        .replace("\"../models/two_link_arm.xml\"", &format!("{:?}", root().join("models/two_link_arm.xml")));
    let exp = dir.path().join("equal.toml");
    std::fs::write(&exp, text).unwrap();
    let out = dir.path().join("cmp");
    let o = ilnn(&[
        "compare",
        exp.to_str().unwrap(),
        "--controllers",
        "ilnn,rbf",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "baselines.rbf.gamma=1e4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<csv::StringRecord> =
        csv::Reader::from_path(out.join("controllers.csv")).unwrap().records().map(|r| r.unwrap()).collect();
    let get = |name: &str| rows.iter().find(|r| &r[0] == name).unwrap().clone();
    let (ilnn_row, rbf_row) = (get("ilnn"), get("rbf"));
    let num = |r: &csv::StringRecord, i: usize| r[i].parse::<f64>().unwrap();
    let near = |v: f64, doc: f64| (doc / 2.0..2.0 * doc).contains(&v);
    assert!(near(num(&rbf_row, 1), 1.16e-4) && near(num(&rbf_row, 2), 55.7), "{rbf_row:?}");
    assert!(near(num(&ilnn_row, 1), 3.62e-7) && near(num(&ilnn_row, 2), 44.6), "{ilnn_row:?}");
    assert!(num(&rbf_row, 2) > num(&ilnn_row, 2) && num(&rbf_row, 1) > 100.0 * num(&ilnn_row, 1));
    assert!(rbf_row[3].contains("kv=[1028.0230 144.6847]"), "the derived feedback: {}", &rbf_row[3]);
}

/// Issue 24's bar on every shipped example (`examples/*.toml`, the peers have `peers.rs`), 30 trials with
/// its own settings: where the run measures a contraction over at least 3 pairs of trials, it is within 2x
/// of the loop model's own trials from trial 0 (`modelled_contraction`) where there is one (joint space),
/// and within 2x of the predicted range (the motion's band to every frequency at the slowest posture)
/// always. Measured: `seven_dof.toml` 0.706 against 0.706 modelled; the task-space 3-link arm 0.752 in
/// 0.195..0.913 (the hand model, no modelled figure). `validate` says the loop turns slow above the band on
/// those two and the segmental example.
#[test]
fn every_shipped_example_learns_at_the_rate_its_loop_model_predicts() {
    let dir = tempfile::tempdir().unwrap();
    let (mut checked, mut slow) = (Vec::new(), Vec::new());
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if name == "suite" {
            continue; // a suite file (`ilnn suite`), not an experiment
        }
        let said = ilnn(&["validate", path.to_str().unwrap()]);
        if String::from_utf8_lossy(&said.stdout)
            .contains("above the motion's frequencies the loop contracts more slowly")
        {
            slow.push(name.clone());
        }
        let out = dir.path().join(&name);
        let o = ilnn(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--set", "trials=30"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let s = summary(&out);
        let (Some(measured), true) =
            (s["measured_contraction"].as_f64(), s["measured_contraction_pairs"].as_u64() >= Some(3))
        else {
            continue;
        };
        let band = s["predicted_contraction"].as_f64().expect("a prediction");
        let sup = [&s["sample_rate_margin"], &s["margin_along_path"]]
            .iter()
            .filter_map(|m| m["contraction"].as_f64())
            .fold(band, f64::max);
        assert!(measured < 2.0 * sup && measured > band / 2.0, "{name}: measured {measured} outside {band}..{sup}");
        if let Some(modelled) = s["modelled_contraction"].as_f64() {
            assert!(
                measured < 2.0 * modelled && measured > modelled / 2.0,
                "{name}: {measured} vs modelled {modelled}"
            );
        }
        checked.push(name);
    }
    checked.sort();
    assert_eq!(checked, ["seven_dof", "three_link_task_space"], "the examples that measure a contraction");
    // `validate` says where the loop turns slow above the motion's band on the damped arms, and the segmental
    // example's (its loop is above 1 at its slowest), not on the undamped ones (docs/own-arm.md).
    slow.sort();
    assert_eq!(slow, ["seven_dof", "three_link_task_space", "two_link_segmental"], "the examples slow above the band");
}

/// Issue 27's redundant arm under gravity, given only the site, the axes, the posture and a 10 cm loop in 3D
/// (`examples/seven_dof_task_space.toml`): with the null-space posture term derived from the model it tracks
/// below 1e-4 m from trial 0 (7.2e-5 m) and settles at 3.7e-7 m; over 100 trials the joints follow the same
/// path (trial 99's within 1e-3 rad of trial 0's); without the posture term the arm folds in trial 0 (1.6 m).
#[test]
fn a_seven_joint_arm_under_gravity_tracks_its_tip_with_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/seven_dof_task_space.toml");
    let out = dir.path().join("defaults");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--set", "trials=100"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = errors(&out);
    assert!(e[0] < 1e-4 && e[0] > 3e-5, "trial 0: {:e}", e[0]);
    assert!(e[99] < 1e-6, "trial 99: {:e}", e[99]);
    assert!(e.iter().all(|v| *v < 1e-4), "stays below 1e-4 m: {e:?}");
    let s = summary(&out);
    assert_eq!(s["unit"], "m");
    // The derived posture gains are saved with the run: ω_ns² M_jj with ω_ns = ω / 10.
    let saved: toml::Table = std::fs::read_to_string(out.join("experiment.toml")).unwrap().parse().unwrap();
    let kp = saved["controller"]["null_space"]["kp"].as_array().expect("null-space gains saved").clone();
    let omega = s["gains"]["omega"].as_f64().unwrap();
    assert_eq!(kp.len(), 7);
    let kd = saved["controller"]["null_space"]["kd"].as_array().unwrap().clone();
    for (p, d) in kp.iter().zip(&kd) {
        let (p, d) = (p.as_float().unwrap(), d.as_float().unwrap());
        // K_p / K_d = ω_ns / 2 for every joint.
        assert!((p / d / (omega / 20.0) - 1.0).abs() < 1e-12, "kp {p}, kd {d}, ω {omega}");
    }
    let (first, last) = (joint_paths(&out.join("trace_first.csv"), 7), joint_paths(&out.join("trace_last.csv"), 7));
    for (j, (a, b)) in first.iter().zip(&last).enumerate() {
        let drift = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-3, "joint {j}: trial 99 is {drift:e} rad from trial 0");
    }
    let off = dir.path().join("off");
    let o = ilnn(&[
        "run",
        exp.to_str().unwrap(),
        "--out",
        off.to_str().unwrap(),
        "--quiet",
        "--set",
        "trials=1",
        "--set",
        "controller.null_space.kp=[0]",
        "--set",
        "controller.null_space.kd=[0]",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(errors(&off)[0] > 0.1, "without the posture term: {:e}", errors(&off)[0]);
}

/// A learning controller whose error does not fall is told so at the end of the run (it measures no
/// contraction, so nothing else would warn): the demo with its learning gains set to zero holds 5.0e-5 rad,
/// 500 times its deadzone floor, over 6 trials; the demo itself does not warn.
#[test]
fn a_run_that_does_not_learn_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--trials", "6"];
        args.extend_from_slice(extra);
        let o = ilnn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        (stderr(&o), summary(&out))
    };
    let (err, s) = run("stuck", &["--set", "controller.gamma=[0]", "--set", "controller.gamma_f=[0]"]);
    let line = err.lines().find(|l| l.contains("the error did not fall")).unwrap_or_else(|| panic!("{err}"));
    assert!(line.starts_with("warning: ") && line.contains("over 6 trials") && line.contains("rad"), "{line}");
    assert!(s["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("did not fall")));
    let (err, _) = run("learns", &[]);
    assert!(!err.contains("did not fall"), "{err}");
}

/// Issue 27's comparison: `ilnn compare` on the 7-joint arm's task-space loop runs, by default, the
/// controllers that track a task frame (docs/task-space.md's table, 2x): operational-space control with
/// the exact model (joint damping included) holds 3.4e-7 m in every trial, PD through `Jᵀ` 5.1e-4 m, the
/// ILNN ends at 3.7e-7 m. OSC's error is the sampling's: a 5x shorter period shrinks it 131x (2.6e-9 m).
#[test]
fn compare_runs_operational_space_control_beside_the_ilnn_on_the_seven_joint_arms_tip() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/seven_dof_task_space.toml");
    let compare = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["compare", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
        args.extend_from_slice(extra);
        let o = ilnn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        out
    };
    let out = compare("defaults", &[]);
    let text = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(text.lines().next().unwrap(), "trial,ilnn,osc,task-pd");
    assert_eq!(rows.len(), 30);
    let last = &rows[29];
    let within = |v: f64, want: f64| v > want / 2.0 && v < want * 2.0;
    assert!(within(last[1], 3.4e-7) && within(last[2], 5.1e-4), "osc {:e}, task-pd {:e}", last[1], last[2]);
    assert!(rows.iter().all(|r| r[1] == last[1] && r[2] == last[2]), "the baselines do not learn");
    assert!(within(last[0], 3.7e-7), "ilnn {:e}", last[0]);
    // Every joint of every controller stays within 1 rad of its start: the null space is held.
    for c in ["ilnn", "osc", "task-pd"] {
        for (j, path) in joint_paths(&out.join(c).join("trace_last.csv"), 7).iter().enumerate() {
            let moved = path.iter().map(|q| (q - path[0]).abs()).fold(0.0, f64::max);
            assert!(moved < 1.0, "{c}, joint {j}: {moved} rad");
        }
    }
    let fine = compare("fine", &["--controllers", "osc", "--trials", "1", "--set", "plant.timestep=0.0002"]);
    let fine_error = errors(&fine.join("osc"))[0];
    let ratio = last[1] / fine_error;
    assert!(ratio > 65.0 && ratio < 260.0, "1 ms {:e} / 0.2 ms {fine_error:e} = {ratio}", last[1]);
    // The planar 3-link arm's row: ILNN 4.2e-4 → 9.7e-7 m, osc 3.1e-6 m, task-pd 2.2e-3 m.
    let three = root().join("examples/three_link_task_space.toml");
    let out = dir.path().join("three");
    let o = ilnn(&["compare", three.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = |c: &str| errors(&out.join(c));
    let (ilnn_errors, osc, pd) = (e("ilnn"), e("osc")[29], e("task-pd")[29]);
    assert!(within(ilnn_errors[0], 4.2e-4) && within(ilnn_errors[29], 9.7e-7), "ilnn {ilnn_errors:?}");
    assert!(within(osc, 3.1e-6) && within(pd, 2.2e-3), "osc {osc:e}, task-pd {pd:e}");
}

/// Issue 27's pose task (`examples/seven_dof_pose.toml`): the 7-joint arm's flange follows the 10 cm loop
/// while turning 0.3 rad about z and 0.2 rad about x, from defaults. docs/task-space.md's figures (2x):
/// trial 0 6.9e-5 m and 2.2e-4 rad, both below 1e-4 from trial 1, 3.5e-7 m and 3.9e-7 rad at trial 99,
/// the measured contraction 0.171 against 0.168 predicted, and the joints on trial 0's path (3.6e-4 rad);
/// operational-space control holds 2.0e-7 m and 1.6e-6 rad, PD through `Jᵀ` 1.4e-2 m and 9.3e-2 rad.
#[test]
fn a_seven_joint_arm_tracks_its_flange_pose_with_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/seven_dof_pose.toml");
    let out = dir.path().join("pose");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--trials", "100"]);
    assert!(o.status.success() && !stderr(&o).contains("warning"), "{}", stderr(&o));
    let within = |v: f64, want: f64| v > want / 2.0 && v < want * 2.0;
    let ((p0, r0), (p1, r1), (p99, r99)) = (pose_errors(&out, 0), pose_errors(&out, 1), pose_errors(&out, 99));
    assert!(within(p0, 6.9e-5) && within(r0, 2.2e-4), "trial 0: {p0:e} m, {r0:e} rad");
    assert!(p1 < 1e-4 && r1 < 1e-4, "trial 1: {p1:e} m, {r1:e} rad");
    assert!(within(p99, 3.5e-7) && within(r99, 3.9e-7), "trial 99: {p99:e} m, {r99:e} rad");
    let s = summary(&out);
    assert_eq!((s["unit"].as_str(), s["tracked"].as_str()), (Some("m/rad"), Some("pose")));
    assert_eq!(s["final_error_by_unit"]["m"].as_f64(), Some(p99));
    assert_eq!(s["final_error_by_unit"]["rad"].as_f64(), Some(r99));
    let (measured, predicted) =
        (s["measured_contraction"].as_f64().unwrap(), s["predicted_contraction"].as_f64().unwrap());
    assert!((measured / predicted - 1.0).abs() < 0.25, "measured {measured}, predicted {predicted}");
    let drift = path_drift(&out, 7);
    assert!(drift < 1e-3, "trial 99's joints are {drift:e} rad from trial 0's");
    // The reference turns along geodesics: at t = 1 s the flange is 0.3 rad about z from the start.
    let trace = std::fs::read_to_string(out.join("trace_last.csv")).unwrap();
    let row: Vec<f64> = trace.lines().nth(1001).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert!((row[4] - 0.0).abs() < 1e-12 && (row[5] - 0.0).abs() < 1e-12 && (row[6] - 0.3).abs() < 1e-12, "{row:?}");
    let cmp = dir.path().join("osc");
    let args = ["compare", exp.to_str().unwrap(), "--out", cmp.to_str().unwrap(), "--trials", "1", "--quiet"];
    let o = ilnn(&[&args[..], &["--controllers", "osc,task-pd"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    for (c, want_m, want_rad) in [("osc", 2.0e-7, 1.6e-6), ("task-pd", 1.4e-2, 9.3e-2)] {
        let s = summary(&cmp.join(c));
        let (m, rad) =
            (s["final_error_by_unit"]["m"].as_f64().unwrap(), s["final_error_by_unit"]["rad"].as_f64().unwrap());
        assert!(within(m, want_m) && within(rad, want_rad), "{c}: {m:e} m, {rad:e} rad");
    }
}

/// `nominal.f = "model"` (docs/algorithm.md's departures): each network's `f̂` starts at the model's drift,
/// so trial 0 starts closer, 1.3e-5 instead of 1.0e-4 rad on the demo and 4.3e-5 instead of 7.2e-5 m on the
/// 7-joint arm's tip (2x), and both end at the floor they reach without it (within 5 %); the literal
/// formulation, whose rows are not an arm's acceleration, is refused naming the key (exit 2).
#[test]
fn nominal_f_model_starts_closer_and_ends_at_the_same_floor() {
    let dir = tempfile::tempdir().unwrap();
    let run = |file: &str, name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let exp = root().join(file);
        let mut args = vec!["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--trials", "20"];
        args.extend_from_slice(extra);
        let o = ilnn(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        errors(&out)
    };
    let seeded = ["--set", "controller.nominal.kind=model", "--set", "controller.nominal.f=model"];
    let within = |v: f64, want: f64| v > want / 2.0 && v < want * 2.0;
    for (file, along, want0) in
        [("examples/two_link.toml", "true", 1.3e-5), ("examples/seven_dof_task_space.toml", "false", 4.3e-5)]
    {
        let name = file.trim_start_matches("examples/").trim_end_matches(".toml");
        let plain = run(file, &format!("{name}_plain"), &[]);
        let along = format!("controller.nominal.along_path={along}");
        let f = run(file, &format!("{name}_seeded"), &[&seeded[..], &["--set", &along]].concat());
        assert!(within(f[0], want0) && f[0] < plain[0] / 1.5, "{file}: trial 0 {:e} vs {:e}", f[0], plain[0]);
        assert!((f[19] / plain[19] - 1.0).abs() < 0.05, "{file}: {:e} vs {:e}", f[19], plain[19]);
    }
    let exp = root().join("examples/two_link.toml");
    let out = dir.path().join("literal");
    let o = ilnn(
        &[
            &["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"][..],
            &seeded[..],
            &["--set", "controller.formulation.kind=literal"],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("controller.nominal.f"), "{}", stderr(&o));
}

/// The ILC field's model-based baselines on the demo, 20 trials, defaults (docs/baselines.md's table, 2x):
/// trial 0 is their PD loop alone (1.47e-3 rad); Q-filtered inversion is at 1.1e-6 rad from trial 1,
/// norm-optimal ILC falls to 8.6e-5 at trial 1 and 1.0e-5 by trial 19, gradient ILC to 6.2e-4 by trial 19;
/// the ILNN (3.6e-7) ends below all three. Model-free ILC, two trials per step (a main trial and its probe),
/// reaches 7.6e-4 by trial 19, its main trials 2i within 1% of gradient ILC's trials i.
#[test]
fn the_lifted_ilc_baselines_learn_on_the_demo_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let exp = root().join("examples/two_link.toml");
    let out = dir.path().join("ilc");
    let args = ["compare", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--trials", "20"];
    let o = ilnn(&[&args[..], &["--controllers", "noilc,gradient-ilc,inversion-ilc,model-free-ilc"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let within = |v: f64, want: f64| v > want / 2.0 && v < want * 2.0;
    let (noilc, gradient, inversion) =
        (errors(&out.join("noilc")), errors(&out.join("gradient-ilc")), errors(&out.join("inversion-ilc")));
    for e in [&noilc, &gradient, &inversion] {
        assert!(within(e[0], 1.47e-3), "trial 0 is the PD loop: {e:?}");
    }
    assert!(within(inversion[1], 1.13e-6) && within(inversion[19], 1.13e-6), "{inversion:?}");
    assert!(within(noilc[1], 8.6e-5) && within(noilc[19], 1.03e-5), "{noilc:?}");
    assert!(within(gradient[1], 8.9e-4) && within(gradient[19], 6.2e-4), "{gradient:?}");
    assert!(noilc.windows(2).all(|w| w[1] <= w[0] * 1.01), "norm-optimal ILC descends: {noilc:?}");
    let model_free = errors(&out.join("model-free-ilc"));
    assert!(within(model_free[0], 1.47e-3) && within(model_free[19], 7.6e-4), "{model_free:?}");
    for i in 1..10 {
        let ratio = model_free[2 * i] / gradient[i];
        assert!(
            (ratio - 1.0).abs() < 0.01,
            "main trial {}: {} against gradient ILC's {}",
            2 * i,
            model_free[2 * i],
            gradient[i]
        );
    }
}

/// Norm-optimal ILC at `R` = 1e-8 of its derived default (`ρ Q / K_p²`): the square-root Riccati sweep holds
/// there (the plain sweep lost `R + BᵀPB`'s definiteness at `R = 1e-13` on the 7-joint arm), and the step,
/// now near Newton's on the lifted trial, reaches inversion ILC's floor within 2 trials on the demo and the
/// 7-joint arm.
#[test]
fn norm_optimal_ilc_at_a_small_weight_reaches_inversion_ilcs_floor_within_two_trials() {
    let dir = tempfile::tempdir().unwrap();
    // docs/baselines.md's table: inversion ILC's floor, and norm-optimal ILC's trials 1 and 2.
    for (file, trials, want) in
        [("two_link.toml", "3", [1.1e-6, 3.7e-9, 2.1e-11]), ("seven_dof.toml", "3", [2.0e-5, 7.2e-6, 1.0e-9])]
    {
        let exp = root().join("examples").join(file);
        let base = dir.path().join(file);
        let args = ["compare", exp.to_str().unwrap(), "--out", base.to_str().unwrap(), "--quiet", "--trials", trials];
        let o = ilnn(&[&args[..], &["--controllers", "inversion-ilc"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let inversion = errors(&base.join("inversion-ilc"));
        // ρ = 1e-10: R = ρ Q / K_p² is 1e-8 of the default's, per joint.
        let small = dir.path().join(format!("{file}-small"));
        let args = ["compare", exp.to_str().unwrap(), "--out", small.to_str().unwrap(), "--quiet", "--trials", trials];
        let o = ilnn(&[&args[..], &["--controllers", "noilc", "--set", "baselines.noilc.rho=1e-10"]].concat());
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        // The derived R is 1e-8 of the default ρ Q / K_p² on the same derived K_p as inversion ILC's.
        let kp = summary(&base.join("inversion-ilc"))["baseline_settings"]["kp"].clone();
        let r = summary(&small.join("noilc"))["baseline_settings"]["r"].clone();
        for (k, r) in kp.as_array().unwrap().iter().zip(r.as_array().unwrap()) {
            let want = 1e-8 * 0.01 / k.as_f64().unwrap().powi(2);
            assert!((r.as_f64().unwrap() / want - 1.0).abs() < 1e-12, "{file}: R {r} against {want:e}");
        }
        let noilc = errors(&small.join("noilc"));
        let floor = inversion[1..].iter().copied().fold(f64::INFINITY, f64::min);
        assert!(noilc[2] <= floor, "{file}: noilc {noilc:?} against inversion ILC's floor {floor:e} ({inversion:?})");
        let within = |v: f64, w: f64| v > w / 2.0 && v < w * 2.0;
        assert!(within(floor, want[0]) && within(noilc[1], want[1]) && within(noilc[2], want[2]), "{file}: {noilc:?}");
    }
}
