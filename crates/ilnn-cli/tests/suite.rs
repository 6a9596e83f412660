//! `ilnn suite`: every controller on every arm of `examples/suite.toml` with defaults, the table
//! docs/baselines.md holds; a suite killed and run again, or run in shards and collected, ends as one never
//! stopped.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use common::*;

/// `suite.csv` as rows keyed by column, with the two wall-clock columns left out.
fn table(dir: &Path) -> Vec<BTreeMap<String, String>> {
    table_of(&dir.join("suite.csv"))
}

/// A table of a suite folder (`suite.csv`, `tune.csv`) as rows keyed by column, without the wall clock.
fn table_of(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    rdr.records()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .filter(|(k, _)| k != "control_us_per_sample" && k != "between_trial_ms")
                .collect()
        })
        .collect()
}

/// Every file of the suite folder but the wall clock: `timing.json` (skipped by `files`) and the two
/// wall-clock columns of `suite.csv` and of a tuned suite's `tune.csv`.
fn assert_same_suite(a: &Path, b: &Path) {
    let (mut fa, mut fb) = (files(a), files(b));
    for name in ["suite.csv", "tune.csv"] {
        if a.join(name).exists() || b.join(name).exists() {
            assert_eq!(table_of(&a.join(name)), table_of(&b.join(name)), "{name}");
        }
        fa.remove(Path::new(name));
        fb.remove(Path::new(name));
    }
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>(), "the same files");
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{} differs between {} and {}", name.display(), a.display(), b.display());
    }
}

#[test]
fn a_suite_killed_and_run_again_or_sharded_ends_as_one_never_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let exp = slow_experiment(dir.path(), 4);
    let file = dir.path().join("suite.toml");
    std::fs::write(
        &file,
        format!(
            "experiments = [{:?}, {:?}]\ncontrollers = [\"ilnn\", \"pd\"]\ntrials = 4\n",
            exp,
            root().join("examples/analytic_two_link.toml")
        ),
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let suite = |out: &Path, extra: &[&str]| {
        let mut args = vec!["suite", f, "--out", out.to_str().unwrap(), "--threads", "2"];
        args.extend_from_slice(extra);
        ilnn(&args)
    };
    let whole = dir.path().join("whole");
    let o = suite(&whole, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = table(&whole);
    let cells: Vec<(&str, &str)> = rows.iter().map(|r| (r["arm"].as_str(), r["controller"].as_str())).collect();
    assert_eq!(cells, [("slow", "ilnn"), ("slow", "pd"), ("analytic_two_link", "ilnn"), ("analytic_two_link", "pd")]);
    assert!(rows.iter().all(|r| r["status"] == "ok" && r["trials"] == "4"), "{rows:?}");
    let svg = std::fs::read_to_string(whole.join("suite.svg")).unwrap();
    assert!(["slow", "analytic_two_link"].iter().all(|a| svg.lines().any(|l| l.trim() == *a)), "one panel per arm");
    // Killed while the slow arm's ILNN is at trial 2, then run again.
    let killed = dir.path().join("killed");
    let mut child = kill_at(&["suite", f, "--out", killed.to_str().unwrap()], &killed.join("slow/ilnn"), 2, "KILL");
    child.wait().unwrap();
    assert!(!killed.join("suite.csv").exists());
    let o = suite(&killed, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_suite(&whole, &killed);
    // SIGTERM: the running cells save and are interrupted, exit 143; run again, the same result.
    let termed = dir.path().join("termed");
    let mut child = kill_at(&["suite", f, "--out", termed.to_str().unwrap()], &termed.join("slow/ilnn"), 1, "TERM");
    assert_eq!(child.wait().unwrap().code(), Some(143));
    let o = suite(&termed, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_suite(&whole, &termed);
    // Two shards, then --collect.
    let sharded = dir.path().join("sharded");
    for s in ["1/2", "0/2"] {
        let o = suite(&sharded, &["--shard", s]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert!(!sharded.join("suite.csv").exists(), "a shard does not write the table");
    let o = ilnn(&["suite", "--collect", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_suite(&whole, &sharded);
    // Collecting an incomplete suite names the missing cells; another suite in the folder needs --force.
    std::fs::remove_file(sharded.join("slow/pd/cell.json")).unwrap();
    assert_clean_failure(&ilnn(&["suite", "--collect", sharded.to_str().unwrap()]), 2, &["slow/pd"]);
    let other = dir.path().join("other.toml");
    std::fs::write(&other, format!("experiments = [{exp:?}]\ncontrollers = [\"pd\"]\ntrials = 2\n")).unwrap();
    assert_clean_failure(&ilnn(&["suite", other.to_str().unwrap(), "--out", whole.to_str().unwrap()]), 2, &["--force"]);
}

#[test]
fn bad_suite_files_fail_cleanly_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let demo = root().join("examples/two_link.toml");
    let cases = [
        (write("empty.toml", "experiments = []\n"), "`experiments` is empty"),
        (write("typo.toml", &format!("experiment = [{demo:?}]\n")), "experiment"),
        (write("missing.toml", "experiments = [\"nope.toml\"]\n"), "experiments[0]"),
        (write("unknown.toml", &format!("experiments = [{demo:?}]\ncontrollers = [\"pid\"]\n")), "controllers"),
        (write("twice.toml", &format!("experiments = [{demo:?}, {demo:?}]\n")), "already named `two_link`"),
        (
            write(
                "nofit.toml",
                &format!(
                    "experiments = [{:?}]\ncontrollers = [\"pd\"]\n",
                    root().join("examples/three_link_task_space.toml")
                ),
            ),
            "none of the suite's controllers fits it",
        ),
    ];
    // The suite file run as an experiment says what it is.
    let suite = root().join("examples/suite.toml");
    assert_clean_failure(&ilnn(&["run", suite.to_str().unwrap(), "--out", out.to_str().unwrap()]), 2, &["ilnn suite"]);
    for (file, needle) in cases {
        let o = ilnn(&["suite", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_clean_failure(&o, 2, &[needle]);
        assert!(!out.exists(), "nothing written for {}", file.display());
    }
}

/// The rows of the table between `<!-- suite -->` and `<!-- /suite -->` in docs/baselines.md.
fn documented(table: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("docs/baselines.md")).unwrap();
    let (start, end) =
        (text.find(&format!("<!-- {table} -->")).unwrap(), text.find(&format!("<!-- /{table} -->")).unwrap());
    text[start..end]
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| arm "))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().trim_matches('`').to_string()).collect())
        .collect()
}

/// A documented row's figures `doc` (trials to 1e-3 and to 1e-4, final error with its unit, peak torque)
/// against the measured `row` of `suite.csv`: the trials within 2 (or `never` both), the error and the
/// torque within 2× (or `diverged` both).
fn assert_figures_as_documented(doc: &[String], row: &BTreeMap<String, String>, what: &str) {
    for (d, key) in [(&doc[0], "trials_to_1e-3"), (&doc[1], "trials_to_1e-4")] {
        match (d.as_str(), row[key].as_str()) {
            ("never", "") => {}
            ("never", _) | (_, "") => panic!("{key}: {what}"),
            (d, m) => assert!(d.parse::<i64>().unwrap().abs_diff(m.parse().unwrap()) <= 2, "{key}: {what}"),
        }
    }
    let within = |d: f64, m: f64| m > d / 2.0 && m < d * 2.0;
    match doc[2].as_str() {
        "diverged" => assert_eq!(row["status"], "diverged", "{what}"),
        e => {
            let d: f64 = e.split_whitespace().next().unwrap().parse().unwrap();
            assert!(within(d, row["final_error"].parse().unwrap()), "final error: {what}");
            assert_eq!(e.split_whitespace().nth(1), Some(row["unit"].as_str()), "{what}");
        }
    }
    if doc[3] != "-" {
        assert!(within(doc[3].parse().unwrap(), row["peak_torque"].parse().unwrap()), "peak torque: {what}");
    }
}

/// The arms of `examples/suite.toml` whose rows `make test` holds: one from each source, and the ones whose
/// lifted ILCs are quick (the 7-joint arms' and the 1 ms manipulator's take minutes). `make suite-check` (`ILNN_FULL_SUITE=1`) holds
/// every row.
const CI_ARMS: [&str; 4] = ["two_link.toml", "peers/reacher.toml", "peers/so100.toml", "seven_dof_task_space.toml"];

/// Whether `ILNN_FULL_SUITE=1` asks for the whole suite, and the suite file to run: `examples/suite.toml`
/// then, else one in `dir` of the experiments `arms` (under `examples/`), 20 trials.
fn suite_file(dir: &Path, arms: &[&str]) -> (bool, std::path::PathBuf) {
    if std::env::var_os("ILNN_FULL_SUITE").is_some_and(|v| v == "1") {
        return (true, root().join("examples/suite.toml"));
    }
    let listed: Vec<String> = arms.iter().map(|a| format!("{:?}", root().join("examples").join(a))).collect();
    let file = dir.join("ci_suite.toml");
    std::fs::write(&file, format!("trials = 20\nexperiments = [{}]\n", listed.join(", "))).unwrap();
    (false, file)
}

/// `ilnn suite examples/suite.toml`, defaults, 20 trials: the table of docs/baselines.md is its output, each
/// row held (trials to 1e-3 and 1e-4 within 2 trials, or `never` both; final error and peak torque within
/// 2×). With `ILNN_FULL_SUITE=1` (`make suite-check`, about 4 minutes on 2 cores) the whole suite, on at
/// least 6 arms from 3 sources; otherwise the rows of [`CI_ARMS`] (3 sources) from a suite of those alone.
#[test]
fn the_suite_gives_the_table_of_docs_baselines_md() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("suite");
    let (full, file) = suite_file(dir.path(), &CI_ARMS);
    let o = ilnn(&["suite", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    // Exit 3 if a cell diverged (the table says which); never bad input.
    assert!(o.status.success() || o.status.code() == Some(3), "{}", stderr(&o));
    let rows = table(&out);
    let arm_of = |a: &str| Path::new(a).file_stem().unwrap().to_string_lossy().into_owned();
    let ci: BTreeSet<String> = CI_ARMS.iter().map(|a| arm_of(a)).collect();
    let docs: Vec<Vec<String>> = documented("suite").into_iter().filter(|d| full || ci.contains(&d[0])).collect();
    assert_eq!(docs.len(), rows.len(), "one documented row per cell");
    for (doc, row) in docs.iter().zip(&rows) {
        let what = format!("{} on {}: docs {doc:?}, measured {row:?}", row["controller"], row["arm"]);
        assert_eq!((doc[0].as_str(), doc[1].as_str()), (row["arm"].as_str(), row["controller"].as_str()), "{what}");
        assert_figures_as_documented(&doc[2..], row, &what);
    }
    let arms: BTreeSet<&str> = rows.iter().map(|r| r["arm"].as_str()).collect();
    assert!(arms.len() >= if full { 6 } else { CI_ARMS.len() }, "{arms:?}");
    let spec: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("suite.json")).unwrap()).unwrap();
    let sources: BTreeSet<&str> = spec["arms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            let text = std::fs::read_to_string(a["experiment"].as_str().unwrap()).unwrap();
            ["dm_control", "example-robot-data", "../models/"].into_iter().find(|s| text.contains(s)).unwrap_or("?")
        })
        .collect();
    assert_eq!(sources.len(), 3, "{sources:?}");
    let svg = std::fs::read_to_string(out.join("suite.svg")).unwrap();
    assert!(arms.iter().all(|a| svg.lines().any(|l| l.trim() == *a)), "a panel per arm");
}

/// `ilnn suite --tune` on the demo and the reacher, 20 trials: each tuned row is the grid point with the
/// lowest final error among `tune.csv`'s (an independent minimum over every point), never above the
/// defaults row; the chosen settings, run again on their own with `--set`, give the same errors to the bit;
/// and the tuned rows of docs/baselines.md for these arms are its output (the chosen point the same, the
/// trials within 2, the errors and torques within 2×). With `ILNN_FULL_SUITE=1` (`make suite-tune`, opt-in)
/// every arm of `examples/suite.toml` and every tuned row.
#[test]
fn the_tuned_suite_picks_the_best_point_of_each_grid_as_docs_baselines_md_says() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tuned");
    let arms = ["two_link.toml", "peers/reacher.toml"];
    let (full, file) = suite_file(dir.path(), &arms);
    let o = ilnn(&["suite", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--tune"]);
    // Exit 3 if a defaults cell diverged (the table says which); never bad input.
    assert!(o.status.success() || o.status.code() == Some(3), "{}", stderr(&o));
    let rows = table(&out);
    let grid = table_of(&out.join("tune.csv"));
    let fe = |r: &BTreeMap<String, String>| r["final_error"].parse::<f64>().ok().filter(|_| r["status"] == "ok");
    let tuned: Vec<&BTreeMap<String, String>> = rows.iter().filter(|r| r["row"] == "tuned").collect();
    assert_eq!(tuned.len(), rows.len() / 2, "a tuned row after every defaults row");
    for pair in rows.chunks(2) {
        let (d, t) = (&pair[0], &pair[1]);
        let what = format!("{} on {}", d["controller"], d["arm"]);
        assert_eq!((d["row"].as_str(), t["row"].as_str()), ("defaults", "tuned"), "{what}");
        let points: Vec<f64> =
            grid.iter().filter(|g| g["arm"] == d["arm"] && g["controller"] == d["controller"]).filter_map(fe).collect();
        assert!(full || points.len() >= 3, "{what}: {} points ended ok", points.len());
        let best = points.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(fe(t).unwrap_or(f64::INFINITY), best, "{what}: the tuned row is the grid's minimum");
        assert!(fe(d).is_none_or(|d| fe(t).is_some_and(|t| t <= d)), "{what}: tuned above defaults");
    }
    // The chosen settings on their own: the ILNN's on the demo by `run`, norm-optimal ILC's on the reacher by
    // `compare`, each the tuned row's errors to the bit.
    let again = |arm: &str, controller: &str| {
        let t = tuned.iter().find(|r| r["arm"] == arm && r["controller"] == controller).unwrap();
        let sets: Vec<String> = match t["setting"].split_once(" (") {
            Some((_, s)) => s.trim_end_matches(')').split("; ").map(String::from).collect(),
            None => Vec::new(),
        };
        assert!(!sets.is_empty(), "{controller} on {arm}: tuned at its defaults, nothing to run again");
        let exp = root().join("examples").join(arms.iter().find(|a| a.contains(arm)).unwrap());
        let o_dir = dir.path().join(format!("again-{controller}"));
        let mut args = vec![
            if controller == "ilnn" { "run" } else { "compare" }.to_string(),
            exp.to_str().unwrap().to_string(),
            "--out".into(),
            o_dir.to_str().unwrap().into(),
            "--trials".into(),
            "20".into(),
            "-q".into(),
        ];
        if controller != "ilnn" {
            args.extend(["--controllers".to_string(), controller.to_string()]);
        }
        for s in &sets {
            args.extend(["--set".to_string(), s.clone()]);
        }
        let o = ilnn(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", stderr(&o));
        let run_dir = if controller == "ilnn" { o_dir.clone() } else { o_dir.join(controller) };
        let last = trials(&run_dir).last().unwrap()["max_abs_error"].as_f64().unwrap();
        assert_eq!(last.to_bits(), t["final_error"].parse::<f64>().unwrap().to_bits(), "{controller} on {arm}");
    };
    again("two_link", "ilnn");
    again("reacher", "noilc");
    let docs: Vec<Vec<String>> =
        documented("tuned").into_iter().filter(|d| full || d[0] == "two_link" || d[0] == "reacher").collect();
    assert_eq!(docs.len(), tuned.len(), "one documented tuned row per controller and arm");
    for (doc, row) in docs.iter().zip(&tuned) {
        let what = format!("{} on {}: docs {doc:?}, measured {row:?}", row["controller"], row["arm"]);
        assert_eq!((doc[0].as_str(), doc[1].as_str()), (row["arm"].as_str(), row["controller"].as_str()), "{what}");
        // `bandwidth=2.0` (edge): the point, and whether it is at an end of its grid.
        let point = doc[2].split(['`', ' ']).next().unwrap();
        assert!(row["setting"].starts_with(point), "the chosen point: {what}");
        assert_eq!(doc[2].ends_with("(edge)"), !row["edge"].is_empty(), "at the grid's edge: {what}");
        assert_figures_as_documented(&doc[3..], row, &what);
    }
}

/// `ilnn compare --tune`: a suite of the one experiment, its `--set` overrides in every point (here a 0.5 s
/// reference: 500 samples in every cell's summary), a defaults and a tuned row per controller, and the folder
/// continued, not redone, when run again.
#[test]
fn compare_tune_is_a_tuned_suite_of_the_one_experiment_with_its_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tuned");
    let exp = root().join("examples/analytic_two_link.toml");
    let args = [
        "compare",
        exp.to_str().unwrap(),
        "--controllers",
        "pd,noilc",
        "--trials",
        "3",
        "--set",
        "reference.duration=0.5",
        "--tune",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = ilnn(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = table(&out);
    let shown: Vec<(&str, &str)> = rows.iter().map(|r| (r["controller"].as_str(), r["row"].as_str())).collect();
    assert_eq!(shown, [("pd", "defaults"), ("pd", "tuned"), ("noilc", "defaults"), ("noilc", "tuned")]);
    let cells: Vec<_> = std::fs::read_dir(out.join("analytic_two_link")).unwrap().flatten().collect();
    assert_eq!(cells.len(), 3 + 5, "pd's 3 points and noilc's 5");
    for c in &cells {
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(c.path().join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["samples"], 500, "{}", c.path().display());
    }
    let before = std::fs::read(out.join("suite.csv")).unwrap();
    let o = ilnn(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("suite.csv")).unwrap(), before, "run again: the same table");
    let o =
        ilnn(&["compare", exp.to_str().unwrap(), "--threads", "2", "--out", dir.path().join("x").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "--threads without --tune: {}", stderr(&o));
}

/// A tuned suite killed (SIGKILL) while a point of a grid runs, then run again, ends as one never stopped:
/// the point resumes from its checkpoint with the settings it started with (its run folder's
/// `experiment.toml`), and the tuned rows are the same.
#[test]
fn a_tuned_suite_killed_in_a_grid_point_and_run_again_ends_as_one_never_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let exp = slow_experiment(dir.path(), 4);
    let file = dir.path().join("suite.toml");
    std::fs::write(&file, format!("experiments = [{exp:?}]\ncontrollers = [\"pd\"]\ntrials = 4\n")).unwrap();
    let f = file.to_str().unwrap();
    let whole = dir.path().join("whole");
    let o = ilnn(&["suite", f, "--out", whole.to_str().unwrap(), "--tune", "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = table(&whole);
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[1]["setting"].split(' ').next(), Some("bandwidth=2.0"), "{rows:?}");
    let killed = dir.path().join("killed");
    let point = killed.join("slow/pd@bandwidth=2.0");
    let args = ["suite", f, "--out", killed.to_str().unwrap(), "--tune", "--threads", "1"];
    let mut child = kill_at(&args, &point, 2, "KILL");
    child.wait().unwrap();
    assert!(!point.join("cell.json").exists(), "killed before the point ended");
    let toml = std::fs::read_to_string(point.join("experiment.toml")).unwrap();
    assert!(toml.contains("[baselines.pd]") && toml.contains("kp = ["), "the point's settings are in its folder");
    let o = ilnn(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_suite(&whole, &killed);
}
