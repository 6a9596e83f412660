//! The robustness scenarios of `examples/robustness/`, and the config loader against random and malformed
//! experiment files.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use proptest::prelude::*;

fn ilnn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ilnn")).args(args).output().expect("ilnn runs")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn run(name: &str, dir: &Path) -> (Output, serde_json::Value) {
    run_with(name, dir, &[])
}

/// Run `examples/robustness/<name>.toml` into `<dir>/<name>` with extra arguments; the output and summary,
/// with the rows of `trials.csv` beside it as its `trials`.
fn run_with(name: &str, dir: &Path, extra: &[&str]) -> (Output, serde_json::Value) {
    let exp = root().join("examples/robustness").join(format!("{name}.toml"));
    let out = dir.join(name);
    let args = [&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"], extra].concat();
    let o = ilnn(&args);
    let mut s: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    s["trials"] = common::trials(&out).into();
    (o, s)
}

/// Within a factor 2 of the figure docs/robustness.md gives.
fn near(v: f64, doc: f64) -> bool {
    (doc / 2.0..2.0 * doc).contains(&v)
}

fn errors(s: &serde_json::Value) -> Vec<f64> {
    s["trials"].as_array().unwrap().iter().map(|t| t["max_abs_error"].as_f64().unwrap()).collect()
}

#[test]
fn noise_300_trials_stay_near_their_best() {
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run("noise", dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = errors(&s);
    assert_eq!(e.len(), 300);
    assert_eq!(s["diverged"], false);
    let best = e.iter().copied().fold(f64::INFINITY, f64::min);
    let worst_late = e[50..].iter().copied().fold(0.0, f64::max);
    assert!(worst_late <= 3.0 * best, "after trial 50: {worst_late:e} vs best {best:e}");
    assert!(near(best, 1.91e-4) && near(worst_late, 3.48e-4), "documented: best 1.91e-4, worst late 3.48e-4");
}

#[test]
fn payload_is_learned_again_within_15_trials() {
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run("payload", dir.path());
    assert!(o.status.success());
    let e = errors(&s);
    assert!(e[29] < 1e-4 && e[30] > 1e-4, "the payload shows at trial 30: {:e} → {:e}", e[29], e[30]);
    let back = (31..e.len()).find(|&i| e[i] < 1e-4).expect("back below 1e-4");
    assert!(back <= 45, "back below 1e-4 at trial {back}");
    // Documented: 1.0e-5 before, 2.3e-3 in trial 30, below 1e-4 again in trial 35.
    assert!(near(e[29], 1.0e-5) && near(e[30], 2.3e-3) && back.abs_diff(35) <= 2, "{:e} {:e} {back}", e[29], e[30]);
}

/// The first trial below 1e-4 rad, checking that the error stays below it from there on.
fn below_1e4_for_good(s: &serde_json::Value) -> usize {
    let e = errors(s);
    let first = s["first_trial_below"]["1e-4"].as_u64().expect("converges") as usize;
    assert!(e[first..].iter().all(|v| *v < 1e-4), "grows back after trial {first}: {e:?}");
    first
}

#[test]
fn a_nominal_five_times_too_large_or_too_small_converges_with_one_gain_set() {
    let dir = tempfile::tempdir().unwrap();
    let (o, large) = run_with("nominal_x5", dir.path(), &["--trials", "300"]);
    assert!(o.status.success());
    let (o, small) = run_with("nominal_x0.2", dir.path(), &["--trials", "300"]);
    assert!(o.status.success());
    // Documented: ×5 below 1e-4 rad from trial 18, 1.2e-5 at trial 59, 5.0e-6 at 299, contraction 0.985;
    // ×0.2 from trial 4, 5.16e-6 at 299, contraction 0.52.
    let (fl, fs) = (below_1e4_for_good(&large), below_1e4_for_good(&small));
    assert!(fl.abs_diff(18) <= 2 && fs.abs_diff(4) <= 2, "first below 1e-4: ×5 {fl}, ×0.2 {fs}");
    let (el, es) = (errors(&large), errors(&small));
    assert!(
        near(el[59], 1.2e-5) && near(el[299], 5.0e-6) && near(es[299], 5.16e-6),
        "{:e} {:e} {:e}",
        el[59],
        el[299],
        es[299]
    );
    let c = |s: &serde_json::Value| s["sample_rate_margin"]["contraction"].as_f64().unwrap();
    assert!((c(&large) - 0.985).abs() < 0.01 && (c(&small) - 0.52).abs() < 0.01);
    // Both inside the sample-rate bound, no warning; the input gains T·|eig(G Ĝ⁺)| are 5T and T/5.
    for (s, gain) in [(&small, 5e-3), (&large, 2e-4)] {
        let m = &s["sample_rate_margin"];
        assert!(m["contraction"].as_f64().unwrap() < 1.0 && m["pole_radius"].as_f64().unwrap() < 1.0, "{m}");
        // The plant's own loop model (central differences of MuJoCo's step) gives them to 1e-8.
        assert_eq!(m["model"], "plant");
        assert!((m["input_gain"].as_f64().unwrap() - gain).abs() < 1e-8 * gain, "{m}");
        assert_eq!(s["warnings"], serde_json::json!([]));
    }
    // The same two files differ only in the factor.
    let text = |n: &str| std::fs::read_to_string(root().join(format!("examples/robustness/{n}.toml"))).unwrap();
    let strip =
        |t: String| t.lines().filter(|l| !l.starts_with('#') && !l.starts_with("scale")).collect::<Vec<_>>().join("\n");
    assert_eq!(strip(text("nominal_x5")), strip(text("nominal_x0.2")));
}

#[test]
fn gains_beyond_the_sample_rate_bound_are_reported_before_the_run() {
    // The default gains with the ×0.2 nominal: converges, then grows back, as the warning says.
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run_with(
        "nominal_x0.2",
        dir.path(),
        &[
            "--trials",
            "30",
            "--set",
            "controller.gamma=[150]",
            "--set",
            "controller.gamma_f=[150]",
            "--set",
            "controller.formulation.lambda=[20]",
            "--set",
            "controller.formulation.kp=[400]",
            "--allow-unstable",
            // What the margin predicts, without the safeguard that would go back to the best trial.
            "--set",
            "safeguard.enabled=false",
        ],
    );
    assert!(o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("warning: the learning gains exceed the sample-rate bound"), "{stderr}");
    let c = s["sample_rate_margin"]["contraction"].as_f64().unwrap();
    // The hand-derived bound, on the plant's own loop model (central differences: to 1e-5).
    assert!((c - 4.0).abs() < 1e-5, "a(3(Γ + Γ_f) + 2K_d) = 5e-3 · 980: contraction {c}");
    assert!(s["warnings"][0].as_str().unwrap().contains("4.00 > 1 at 1.00 of the Nyquist frequency"));
    let e = errors(&s);
    let best = e.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(best < 1e-5 && e[29] > 100.0 * best, "falls, then grows: {e:?}");
}

#[test]
fn torque_limits_saturate_then_the_feedforward_fits() {
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run("torque_limits", dir.path());
    assert!(o.status.success());
    let t = s["trials"].as_array().unwrap();
    assert!(t[0]["saturated_fraction"].as_f64().unwrap() > 0.0, "the first trial saturates");
    // `max_abs_torque` is the commanded torque: above the limit while saturated.
    assert!(t[0]["max_abs_torque"].as_f64().unwrap() > 45.2);
    let last = t.last().unwrap();
    assert_eq!(last["saturated_fraction"].as_f64().unwrap(), 0.0);
    assert!(last["max_abs_error"].as_f64().unwrap() < 1e-4);
    // Documented: 0.8% saturated in trial 0, below 1e-4 rad from trial 10, 3.1e-6 rad at the end.
    assert!(near(t[0]["saturated_fraction"].as_f64().unwrap(), 0.008));
    assert!(s["first_trial_below"]["1e-4"].as_u64().unwrap().abs_diff(10) <= 2);
    assert!(near(last["max_abs_error"].as_f64().unwrap(), 3.1e-6));
    assert_eq!(s["diverged"], false);
}

#[test]
fn initial_errors_inside_converge_outside_warn_and_stay_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run("initial_inside", dir.path());
    assert!(o.status.success());
    assert!(s["warnings"].as_array().unwrap().is_empty());
    assert!(s["final_max_abs_error"].as_f64().unwrap() < 1e-4);
    // Documented: below 1e-4 from trial 7, 2.5e-6 rad at the end.
    assert!(s["first_trial_below"]["1e-4"].as_u64().unwrap().abs_diff(7) <= 2);
    assert!(near(s["final_max_abs_error"].as_f64().unwrap(), 2.5e-6));
    let (o, s) = run("initial_outside", dir.path());
    assert!(o.status.success());
    assert!(s["warnings"][0].as_str().unwrap().contains("exceed the deadzone"));
    let e = errors(&s);
    assert!(e[10..].iter().all(|v| *v < 2e-3), "bounded: {:?}", &e[10..]);
    // Documented: 2e-4 … 1e-3 rad after trial 1.
    assert!(e[1..].iter().all(|v| (1e-4..2e-3).contains(v)), "{:?}", &e[1..]);
}

#[test]
fn disturbances_differ_per_trial_and_runs_repeat_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run("disturbance", dir.path());
    assert!(o.status.success());
    let e = errors(&s);
    assert!(e[59] < e[0] && e[59] > 1e-5, "learned what repeats, not what does not: {:e}", e[59]);
    // Documented: best 1.1e-4 rad, 1.4e-4 rad at trial 59, the safeguard responding to the phase's swings
    // (which do not repeat) 7 times; without it best 6.7e-5 rad, 5.9e-4 rad at trial 59.
    let best = |e: &[f64]| e.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(near(best(&e), 1.1e-4) && near(e[59], 1.4e-4), "{:e} {:e}", best(&e), e[59]);
    assert_eq!(s["safeguard"].as_array().map(Vec::len), Some(7));
    let (_, free) = run_with("disturbance", &dir.path().join("free"), &["--set", "safeguard.enabled=false"]);
    let f = errors(&free);
    assert!(near(best(&f), 6.7e-5) && near(f[59], 5.9e-4), "{:e} {:e}", best(&f), f[59]);
    let again = dir.path().join("again");
    assert!(run("disturbance", &again).0.status.success());
    assert_eq!(
        std::fs::read(again.join("disturbance/trials.csv")).unwrap(),
        std::fs::read(dir.path().join("disturbance/trials.csv")).unwrap()
    );
}

#[test]
fn an_unstable_gain_is_caught_and_the_last_good_checkpoint_kept() {
    let dir = tempfile::tempdir().unwrap();
    let (o, s) = run_with("unstable_gain", dir.path(), &["--allow-unstable"]);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(s["diverged"], true);
    let (trial, sample) = (s["failure"]["trial"].as_u64().unwrap(), s["failure"]["sample"].as_u64().unwrap());
    assert!(String::from_utf8_lossy(&o.stderr).contains(&format!("trial {trial}, sample {sample}")));
    let out = dir.path().join("unstable_gain");
    for f in ["summary.json", "trials.csv", "checkpoint.json", "experiment.toml"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let cp: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(cp["progress"]["next_trial"].as_u64().unwrap(), trial, "the checkpoint is the last good trial");
    assert_eq!(cp["stats"]["trials"].as_u64().unwrap(), trial);
    assert_eq!(common::trials(&out).len() as u64, trial, "trials.csv holds the good trials");
}

/// The demo experiment with an absolute model path, one `key = value` per line.
fn base_text() -> String {
    std::fs::read_to_string(root().join("examples/two_link.toml"))
        .unwrap()
        .replace("\"../models/two_link_arm.xml\"", &format!("{:?}", root().join("models/two_link_arm.xml")))
}

fn validate_text(text: &str) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("e.toml");
    std::fs::write(&p, text).unwrap();
    // Validation never simulates: it must answer quickly, whatever the file.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .args(["validate", p.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("`ilnn validate` did not finish within 20 s on:\n{text}");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    /// Replacing one value by anything: accepted, or rejected naming that key; never a panic.
    #[test]
    fn a_bad_value_is_rejected_naming_its_key(line_pick in any::<prop::sample::Index>(), token in prop_oneof![
        Just("nan".to_string()), Just("-1.0".to_string()), Just("\"text\"".to_string()), Just("[1.0, nan]".to_string()),
        Just("{ kind = \"bogus\" }".to_string()), Just("[]".to_string()), Just("1e400".to_string()), Just("true".to_string()),
        any::<i64>().prop_map(|v| v.to_string()), any::<f64>().prop_map(|v| format!("{v:?}")),
    ]) {
        let text = base_text();
        let lines: Vec<&str> = text.lines().collect();
        let values: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains(" = ") && !lines[i].starts_with('#')).collect();
        let i = values[line_pick.index(values.len())];
        let key = lines[i].split(" = ").next().unwrap().trim().to_string();
        let mutated: Vec<String> = lines.iter().enumerate().map(|(j, l)| if j == i { format!("{key} = {token}") } else { l.to_string() }).collect();
        let o = validate_text(&mutated.join("\n"));
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        prop_assert!(!err.contains("panicked"), "{err}");
        prop_assert!(o.status.code() == Some(0) || o.status.code() == Some(2), "exit {:?}: {err}", o.status.code());
        if o.status.code() == Some(2) {
            prop_assert!(err.contains(&key), "`{key} = {token}` rejected without naming `{key}`: {err}");
        }
    }

    /// Truncated files, random bytes and unknown keys: a clean rejection, never a panic.
    #[test]
    fn malformed_files_never_panic(cut in 0usize..2000, junk in "[ -~\\n]{0,60}", unknown in "[a-z_]{1,12}") {
        let text = base_text();
        let cut = cut.min(text.len());
        for candidate in [text[..cut].to_string(), format!("{}\n{junk}", &text[..cut]), format!("{unknown}_x = 1\n{text}")] {
            let o = validate_text(&candidate);
            let err = String::from_utf8_lossy(&o.stderr).to_string();
            prop_assert!(!err.contains("panicked"), "{err}");
            prop_assert!(o.status.code() == Some(0) || o.status.code() == Some(2), "exit {:?}: {err}", o.status.code());
        }
        let o = validate_text(&format!("{unknown}_x = 1\n{text}"));
        prop_assert_eq!(o.status.code(), Some(2));
        let name = format!("{unknown}_x");
        prop_assert!(String::from_utf8_lossy(&o.stderr).contains(&name), "unknown key not named");
    }
}

/// The plant's loop model steps the plant, within a bound: a control period of 7e18 s (an integer number of
/// MuJoCo steps, so accepted) validates at once, on the hand model.
#[test]
fn an_absurd_control_period_validates_without_simulating_it() {
    let text = base_text().replace("control_period = 0.001", "control_period = 7447654293990062919");
    assert!(text.contains("7447654293990062919"), "the demo sets control_period");
    let t = std::time::Instant::now();
    let o = validate_text(&text);
    assert!(t.elapsed().as_secs_f64() < 5.0, "{:?}", t.elapsed());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
}
