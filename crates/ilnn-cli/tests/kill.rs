//! Runs and sweeps killed at a random trial (SIGKILL, SIGTERM) and continued: the result is the same, bit
//! for bit, as never stopping (every file but `timing.json`, the wall clock).

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use rand::RngExt;

fn killed_run_resumes_to_the_same_result(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let exp = slow_experiment(dir.path(), 12);
    let (whole, victim) = (dir.path().join("whole"), dir.path().join("victim"));
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", whole.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let at = rand::rng().random_range(2..9);
    let mut child =
        kill_at(&["run", exp.to_str().unwrap(), "--out", victim.to_str().unwrap(), "-q"], &victim, at, signal);
    let status = child.wait().unwrap();
    match signal {
        // SIGTERM: the current trial ends, the outputs and the checkpoint are written, exit 128 + 15.
        "TERM" => assert_eq!(status.code(), Some(143), "{status:?}"),
        _ => assert_eq!(status.code(), None, "killed by a signal"),
    }
    let stopped = next_trial(&victim).unwrap();
    assert!(stopped >= at && stopped < 12, "stopped at trial {stopped}, killed after {at}");
    let o = ilnn(&["resume", victim.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "resume after SIG{signal} at trial {at}: {}", stderr(&o));
    assert_same_files(&whole, &victim);
}

#[test]
fn a_run_killed_with_sigkill_at_a_random_trial_resumes_bit_identically() {
    killed_run_resumes_to_the_same_result("KILL");
}

#[test]
fn a_run_stopped_with_sigterm_saves_exits_143_and_resumes_bit_identically() {
    killed_run_resumes_to_the_same_result("TERM");
}

/// A sweep killed in the middle and run again ends as one never stopped; so does one split into shards
/// and collected, and its `sweep.csv` is the same bytes.
#[test]
fn sweeps_survive_sigkill_and_shards_collect_to_the_single_process_result() {
    let dir = tempfile::tempdir().unwrap();
    let exp = slow_experiment(dir.path(), 4);
    let e = exp.to_str().unwrap();
    let axis = ["--set", "controller.deadzone=[5e-5],[1e-4],[2e-4],[4e-4]", "--threads", "2", "-q"];
    let sweep = |out: &Path, extra: &[&str]| {
        let mut args = vec!["sweep", e, "--out", out.to_str().unwrap()];
        args.extend_from_slice(&axis[..4]);
        args.extend_from_slice(extra);
        ilnn(&args)
    };
    // One process, never stopped.
    let whole = dir.path().join("whole");
    let o = sweep(&whole, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Killed while a point is at trial 2, then run again: the finished points are kept, the rest resumed.
    let killed = dir.path().join("killed");
    let mut args = vec!["sweep", e, "--out", killed.to_str().unwrap()];
    args.extend_from_slice(&axis[..4]);
    let mut child = kill_at(&args, &killed.join("p000"), 2, "KILL");
    child.wait().unwrap();
    assert!(!killed.join("sweep.csv").exists());
    let o = sweep(&killed, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_files(&whole, &killed);
    // SIGTERM: the running points save and are `interrupted`, exit 143; run again, the same result.
    let termed = dir.path().join("termed");
    let mut args = vec!["sweep", e, "--out", termed.to_str().unwrap()];
    args.extend_from_slice(&axis[..4]);
    let mut child = kill_at(&args, &termed.join("p000"), 1, "TERM");
    assert_eq!(child.wait().unwrap().code(), Some(143));
    let o = sweep(&termed, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_files(&whole, &termed);
    // Two shards, then --collect.
    let sharded = dir.path().join("sharded");
    for s in ["1/2", "0/2"] {
        let o = sweep(&sharded, &["--shard", s]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert!(!sharded.join("sweep.csv").exists(), "a shard does not write the table");
    let o = ilnn(&["sweep", "--collect", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_files(&whole, &sharded);
    // A shard from the scheduler's environment (a Slurm job array of 2, ids 1..2).
    let slurm = dir.path().join("slurm");
    for id in ["1", "2"] {
        let mut args = vec!["sweep", e, "--out", slurm.to_str().unwrap()];
        args.extend_from_slice(&axis[..4]);
        let o = Command::new(env!("CARGO_BIN_EXE_ilnn"))
            .args(&args)
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("(shard {}/2)", id.parse::<u32>().unwrap() - 1)));
    }
    let o = ilnn(&["sweep", "--collect", slurm.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_files(&whole, &slurm);
    // Collecting an incomplete sweep names the missing points.
    std::fs::remove_file(slurm.join("p002/point.json")).unwrap();
    let o = ilnn(&["sweep", "--collect", slurm.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("p002"), "{}", stderr(&o));
}
