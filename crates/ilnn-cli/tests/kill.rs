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
        // SIGTERM: the trial under way is discarded, the outputs and the checkpoint are written, exit 128 + 15.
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

/// Ctrl-C in the middle of a long trial (60 s at 1 ms, about a second of wall time): the run stops at the next
/// sample, not at the trial's end, discards the trial with its learning, says where it stopped, exits 130, and
/// resumes to the files of a run never stopped.
#[test]
fn ctrl_c_within_a_long_trial_discards_it_and_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let exp = slow_experiment(dir.path(), 2);
    let text = std::fs::read_to_string(&exp).unwrap().replace("duration = 10.0", "duration = 60.0");
    std::fs::write(&exp, text.replace("traces = \"all\"", "traces = \"none\"")).unwrap();
    let (whole, victim) = (dir.path().join("whole"), dir.path().join("victim"));
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", whole.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .args(["run", exp.to_str().unwrap(), "--out", victim.to_str().unwrap(), "-q"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while next_trial(&victim).is_none_or(|t| t < 1) {
        assert!(child.try_wait().unwrap().is_none(), "finished before trial 1");
        assert!(start.elapsed().as_secs() < 120, "no checkpoint at trial 1");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let sent = std::time::Instant::now();
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    let took = sent.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted in trial 1 at sample ") && err.contains("(that trial discarded)"), "{err}");
    let sample: usize = err.split("at sample ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(sample < 60_000, "stopped at sample {sample} of 60000: {err}");
    // The trial's end is about a second away; the stop, with every output written, is not.
    assert!(took < 1.0, "{took:.2} s from SIGINT to exit: {err}");
    eprintln!("stopped at sample {sample} of trial 1, {took:.3} s from SIGINT to exit");
    assert_eq!(trials(&victim).len(), 1, "the stopped trial is in no file");
    assert_eq!(next_trial(&victim), Some(1));
    let o = ilnn(&["resume", victim.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_files(&whole, &victim);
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
