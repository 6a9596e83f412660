//! The only exit codes of `ilnn` (docs/cli.md): 0 success, 2 bad input or a problem the user fixes, 3
//! divergence, 130 / 143 after SIGINT / SIGTERM. Each is driven here; nothing exits 1.

mod common;

use std::process::Command;

use common::*;

#[test]
fn every_exit_code_is_one_of_0_2_3_130_143_and_each_is_reached() {
    let dir = tempfile::tempdir().unwrap();
    let ok = experiment(dir.path(), "ok.toml", "", "");
    let out = dir.path().join("out");
    let (e, o) = (ok.to_str().unwrap(), out.to_str().unwrap());
    // 0: a run.
    assert_eq!(ilnn(&["run", e, "--out", o, "-q"]).status.code(), Some(0));
    // 2: bad input, an existing folder, a plot over an existing file, an unknown command, a folder that is
    // not a run folder, a folder that cannot be written.
    let bad = experiment(dir.path(), "bad.toml", "", "[controller]\nnot_a_key = 1\n");
    assert_clean_failure(&ilnn(&["run", bad.to_str().unwrap(), "--out", o]), 2, &["not_a_key"]);
    assert_clean_failure(&ilnn(&["run", e, "--out", o]), 2, &["pass --force"]);
    std::fs::write(dir.path().join("plot.svg"), "x").unwrap();
    assert_clean_failure(
        &ilnn(&["plot", o, "--out", dir.path().join("plot.svg").to_str().unwrap()]),
        2,
        &["exists; pass --force"],
    );
    assert_eq!(ilnn(&["no-such-command"]).status.code(), Some(2));
    assert_clean_failure(&ilnn(&["resume", dir.path().to_str().unwrap()]), 2, &["only folders written by `ilnn run`"]);
    // A folder that cannot be written (a file where its parent should be).
    std::fs::write(dir.path().join("file"), "").unwrap();
    let under_a_file = dir.path().join("file/run");
    assert_clean_failure(&ilnn(&["run", e, "--out", under_a_file.to_str().unwrap()]), 2, &["cannot"]);
    // 3: divergence.
    let diverging = experiment(dir.path(), "div.toml", "", "[initial]\nqd = [1e300, 0.0]\n");
    let d = dir.path().join("div");
    let r = ilnn(&["run", diverging.to_str().unwrap(), "--out", d.to_str().unwrap(), "-q"]);
    assert_eq!(r.status.code(), Some(3), "{}", stderr(&r));
    assert!(stderr(&r).contains("trial 0"), "names the trial: {}", stderr(&r));
    // 130 and 143: SIGINT and SIGTERM save and say how to continue.
    let slow = slow_experiment(dir.path(), 8);
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let run = dir.path().join(format!("sig{signal}"));
        let mut child =
            kill_at(&["run", slow.to_str().unwrap(), "--out", run.to_str().unwrap(), "-q"], &run, 1, signal);
        assert_eq!(child.wait().unwrap().code(), Some(code), "SIG{signal}");
        let resumed =
            Command::new(env!("CARGO_BIN_EXE_ilnn")).args(["resume", run.to_str().unwrap(), "-q"]).output().unwrap();
        assert_eq!(resumed.status.code(), Some(0), "{}", stderr(&resumed));
    }
}
