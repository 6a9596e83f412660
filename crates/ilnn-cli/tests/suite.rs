//! `ilnn suite`: every controller on every arm of `examples/suite.toml` with defaults, the table
//! docs/baselines.md holds; a suite killed and run again, or run in shards and collected, ends as one never
//! stopped.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use common::*;

/// `suite.csv` as rows keyed by column, with the two wall-clock columns left out.
fn table(dir: &Path) -> Vec<BTreeMap<String, String>> {
    let mut rdr = csv::Reader::from_path(dir.join("suite.csv")).unwrap();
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
/// wall-clock columns of `suite.csv`.
fn assert_same_suite(a: &Path, b: &Path) {
    let (mut fa, mut fb) = (files(a), files(b));
    assert_eq!(table(a), table(b), "suite.csv");
    fa.remove(Path::new("suite.csv"));
    fb.remove(Path::new("suite.csv"));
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
fn documented() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("docs/baselines.md")).unwrap();
    let (start, end) = (text.find("<!-- suite -->").unwrap(), text.find("<!-- /suite -->").unwrap());
    text[start..end]
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| arm "))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().trim_matches('`').to_string()).collect())
        .collect()
}

/// The arms of `examples/suite.toml` whose rows `make test` holds: one from each source, and the ones whose
/// lifted ILCs are quick (the 7-joint arms' and the 1 ms manipulator's take minutes). `make suite-check` (`ILNN_FULL_SUITE=1`) holds
/// every row.
const CI_ARMS: [&str; 4] = ["two_link.toml", "peers/reacher.toml", "peers/so100.toml", "seven_dof_task_space.toml"];

/// `ilnn suite examples/suite.toml`, defaults, 20 trials: the table of docs/baselines.md is its output, each
/// row held (trials to 1e-3 and 1e-4 within 2 trials, or `never` both; final error and peak torque within
/// 2×). With `ILNN_FULL_SUITE=1` (`make suite-check`, about 4 minutes on 2 cores) the whole suite, on at
/// least 6 arms from 3 sources; otherwise the rows of [`CI_ARMS`] (3 sources) from a suite of those alone.
#[test]
fn the_suite_gives_the_table_of_docs_baselines_md() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("suite");
    let full = std::env::var_os("ILNN_FULL_SUITE").is_some_and(|v| v == "1");
    let file = if full {
        root().join("examples/suite.toml")
    } else {
        let listed: Vec<String> = CI_ARMS.iter().map(|a| format!("{:?}", root().join("examples").join(a))).collect();
        let file = dir.path().join("ci_suite.toml");
        std::fs::write(&file, format!("trials = 20\nexperiments = [{}]\n", listed.join(", "))).unwrap();
        file
    };
    let o = ilnn(&["suite", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    // Exit 3 if a cell diverged (the table says which); never bad input.
    assert!(o.status.success() || o.status.code() == Some(3), "{}", stderr(&o));
    let rows = table(&out);
    let arm_of = |a: &str| Path::new(a).file_stem().unwrap().to_string_lossy().into_owned();
    let ci: BTreeSet<String> = CI_ARMS.iter().map(|a| arm_of(a)).collect();
    let docs: Vec<Vec<String>> = documented().into_iter().filter(|d| full || ci.contains(&d[0])).collect();
    assert_eq!(docs.len(), rows.len(), "one documented row per cell");
    for (doc, row) in docs.iter().zip(&rows) {
        let what = format!("{} on {}: docs {doc:?}, measured {row:?}", row["controller"], row["arm"]);
        assert_eq!((doc[0].as_str(), doc[1].as_str()), (row["arm"].as_str(), row["controller"].as_str()), "{what}");
        for (d, key) in [(&doc[2], "trials_to_1e-3"), (&doc[3], "trials_to_1e-4")] {
            match (d.as_str(), row[key].as_str()) {
                ("never", "") => {}
                ("never", _) | (_, "") => panic!("{key}: {what}"),
                (d, m) => assert!(d.parse::<i64>().unwrap().abs_diff(m.parse().unwrap()) <= 2, "{key}: {what}"),
            }
        }
        let within = |d: f64, m: f64| m > d / 2.0 && m < d * 2.0;
        match doc[4].as_str() {
            "diverged" => assert_eq!(row["status"], "diverged", "{what}"),
            e => {
                let d: f64 = e.split_whitespace().next().unwrap().parse().unwrap();
                assert!(within(d, row["final_error"].parse().unwrap()), "final error: {what}");
                assert_eq!(e.split_whitespace().nth(1), Some(row["unit"].as_str()), "{what}");
            }
        }
        if doc[5] != "-" {
            let d: f64 = doc[5].parse().unwrap();
            assert!(within(d, row["peak_torque"].parse().unwrap()), "peak torque: {what}");
        }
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
