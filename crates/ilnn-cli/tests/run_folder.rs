//! What a user does by accident to a run folder: names the experiment any way a shell allows, moves the
//! folder, starts a second writer, fills the disk, damages the checkpoint. Each resumes bit-identically or
//! is refused with exit 2 and one clear line; nothing completed is lost.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::*;
use sha2::{Digest, Sha256};

/// `ilnn args...` run in `cwd`.
fn ilnn_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ilnn")).current_dir(cwd).args(args).output().expect("ilnn runs")
}

/// A folder holding `ok.toml` and its model beside it (`model = "two_link_arm.xml"`, a bare name).
fn project(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::copy(root().join("models/two_link_arm.xml"), dir.join("two_link_arm.xml")).unwrap();
    std::fs::write(
        dir.join("ok.toml"),
        "trials = 4\n[plant]\nmodel = \"two_link_arm.xml\"\n\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.3\n\
         start = [0.0, 0.0]\ngoal = [0.3, -0.2]\n\n[output]\ncheckpoint_every = 1\ntraces = \"all\"\n",
    )
    .unwrap();
    dir.to_path_buf()
}

fn ok(o: &Output, what: &str) {
    assert!(o.status.success(), "{what}: {}", stderr(o));
}

/// In `cwd`: `run <exp> --out <whole>` for all 4 trials, and `run <exp> --out <split> --trials 2` then
/// `resume <resume_as> --trials 4`; the two folders must be the same, file for file.
fn split_equals_whole(cwd: &Path, exp: &str, whole: &str, split: &str, resume_as: &str) {
    eprintln!("in {}: run {exp} --out {split}, resume {resume_as}", cwd.display());
    ok(&ilnn_in(cwd, &["run", exp, "--out", whole, "-q"]), "whole run");
    ok(&ilnn_in(cwd, &["run", exp, "--out", split, "-q", "--trials", "2"]), "first 2 trials");
    ok(&ilnn_in(cwd, &["resume", resume_as, "--trials", "4", "-q"]), &format!("resume {resume_as}"));
    assert_same_files(&cwd.join(whole), &cwd.join(split));
}

#[test]
fn a_run_resumes_however_its_experiment_and_folder_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path().canonicalize().unwrap();
    // A bare file name in the working directory (its folder is "", not "..").
    let p = project(&t.join("bare"));
    split_equals_whole(&p, "ok.toml", "whole", "good", "good");
    // ./ names.
    let p = project(&t.join("dot"));
    split_equals_whole(&p, "./ok.toml", "./whole", "./good", "./good");
    // ../ names, from a folder beside the experiment.
    let p = project(&t.join("up"));
    std::fs::create_dir_all(p.join("work")).unwrap();
    split_equals_whole(&p.join("work"), "../ok.toml", "../whole", "../good", "../good");
    // Absolute paths, from an unrelated working directory.
    let p = project(&t.join("abs"));
    let (e, w, g) = (p.join("ok.toml"), p.join("whole"), p.join("good"));
    let (e, w, g) = (e.to_str().unwrap(), w.to_str().unwrap(), g.to_str().unwrap());
    split_equals_whole(&t, e, w, g, g);
    // The run folder given with a trailing slash.
    let p = project(&t.join("slash"));
    split_equals_whole(&p, "ok.toml", "whole", "good", "good/");
    // Through a symbolic link to the project's folder; resumed through the link and through the real path.
    let p = project(&t.join("real"));
    std::os::unix::fs::symlink(&p, t.join("link")).unwrap();
    split_equals_whole(&t, "link/ok.toml", "link/whole", "link/good", "link/good");
    ok(&ilnn_in(&t, &["run", "link/ok.toml", "--out", "link/good2", "-q", "--trials", "2"]), "via the link");
    ok(&ilnn_in(&t, &["resume", "real/good2", "--trials", "4", "-q"]), "resumed through the real path");
    assert_same_files(&t.join("real/whole"), &t.join("real/good2"));
    // An output folder reached through a link elsewhere than the experiment.
    std::fs::create_dir_all(t.join("store")).unwrap();
    std::os::unix::fs::symlink(t.join("store"), p.join("outputs")).unwrap();
    ok(&ilnn_in(&p, &["run", "ok.toml", "--out", "outputs/whole", "-q"]), "whole run through a link");
    ok(&ilnn_in(&p, &["run", "ok.toml", "--out", "outputs/good", "-q", "--trials", "2"]), "out through a link");
    ok(&ilnn_in(&t, &["resume", "store/good", "--trials", "4", "-q"]), "resumed where the link points");
    assert_same_files(&t.join("store/whole"), &t.join("store/good"));
    // The run folder moved together with its experiment.
    let p = project(&t.join("before"));
    ok(&ilnn_in(&p, &["run", "ok.toml", "--out", "whole", "-q"]), "whole run");
    ok(&ilnn_in(&p, &["run", "ok.toml", "--out", "good", "-q", "--trials", "2"]), "first 2 trials");
    std::fs::rename(&p, t.join("after")).unwrap();
    ok(&ilnn_in(&t, &["resume", "after/good", "--trials", "4", "-q"]), "resume after the move");
    assert_same_files(&t.join("after/whole"), &t.join("after/good"));
}

/// `ilnn args...` started in the background (output discarded).
fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_ilnn")).args(args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap()
}

#[test]
fn a_second_writer_is_refused_at_once_and_a_killed_ones_lock_never_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let exp = slow_experiment(dir.path(), 6);
    let e = exp.to_str().unwrap();
    let out = dir.path().join("same");
    let o = out.to_str().unwrap();
    // Two runs started together: the second is refused while the first runs, naming the first's pid.
    let mut first = spawn(&["run", e, "--out", o, "-q"]);
    let start = std::time::Instant::now();
    while next_trial(&out).is_none_or(|t| t < 1) {
        assert!(first.try_wait().unwrap().is_none(), "the first run ended early");
        assert!(start.elapsed().as_secs() < 120);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let pid = format!("pid {}", first.id());
    let msg = format!("output folder `{o}` is in use by another ilnn process ({pid})");
    assert_clean_failure(&ilnn(&["run", e, "--out", o, "-q"]), 2, &[&msg]);
    assert_clean_failure(&ilnn(&["run", e, "--out", o, "-q", "--force"]), 2, &[&msg]);
    assert_clean_failure(&ilnn(&["resume", o, "-q"]), 2, &[&msg]);
    // SIGKILL leaves the lock file but no lock: the resume goes ahead and ends as one whole run.
    Command::new("kill").args(["-KILL", &first.id().to_string()]).status().unwrap();
    first.wait().unwrap();
    ok(&ilnn(&["resume", o, "-q"]), "resume after the holder was killed");
    let whole = dir.path().join("whole");
    ok(&ilnn(&["run", e, "--out", whole.to_str().unwrap(), "-q"]), "whole run");
    assert_same_files(&whole, &out);
    assert!(!dir.path().join(".same.lock").exists(), "a run that ends removes its lock file");
    // A sweep point being run is a folder in use too.
    let sweep = dir.path().join("sweep");
    let mut s = spawn(&["sweep", e, "--out", sweep.to_str().unwrap(), "--set", "trials=6,7", "--threads", "1"]);
    let point = sweep.join("p000");
    let start = std::time::Instant::now();
    while next_trial(&point).is_none_or(|t| t < 1) {
        assert!(s.try_wait().unwrap().is_none(), "the sweep ended early");
        assert!(start.elapsed().as_secs() < 120);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert_clean_failure(&ilnn(&["resume", point.to_str().unwrap(), "-q"]), 2, &["is in use by another ilnn process"]);
    Command::new("kill").args(["-KILL", &s.id().to_string()]).status().unwrap();
    s.wait().unwrap();
}

/// Mount a tmpfs of `size` at `dir` (tests run as root can); `false` where that is not allowed.
fn mount_tmpfs(dir: &Path, size: &str) -> bool {
    std::fs::create_dir_all(dir).unwrap();
    Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", dir.to_str().unwrap()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

struct Unmount(PathBuf);
impl Drop for Unmount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_ends_with_exit_2_naming_the_file_and_loses_no_completed_trial() {
    let dir = tempfile::tempdir().unwrap();
    // 2 s at 1 ms, every trace kept (about 250 kB each): a 2 MB disk fills after a few trials.
    let exp = dir.path().join("e.toml");
    let model = root().join("models/two_link_arm.xml");
    std::fs::write(
        &exp,
        format!(
            "trials = 10\n[plant]\nmodel = {model:?}\n\n[reference]\nkind = \"rest_to_rest\"\nduration = 2.0\n\
             start = [0.0, 0.0]\ngoal = [0.5, -0.4]\n\n[output]\ncheckpoint_every = 1\ntraces = \"all\"\n"
        ),
    )
    .unwrap();
    let disk = dir.path().join("disk");
    if !mount_tmpfs(&disk, "2000k") {
        eprintln!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    }
    let _unmount = Unmount(disk.clone());
    let full = disk.join("run");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", full.to_str().unwrap(), "-q"]);
    assert_clean_failure(&o, 2, &["ENOSPC", "cannot write `", "ilnn resume"]);
    let named = stderr(&o);
    assert!(named.contains(&full.display().to_string()), "names the file in the folder: {named}");
    // The last checkpoint is whole (its checksum holds) and no torn temporary file is left.
    let done = next_trial(&full).expect("a checkpoint survives");
    assert!((1..10).contains(&done), "stopped after {done} trials");
    let bytes = std::fs::read(full.join("checkpoint.json")).unwrap();
    ilnn_experiment::plumbing::parse_checkpoint(&bytes, Path::new("checkpoint.json")).unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(&full)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .map(|e| e.file_name())
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Space freed: the resumed run is the uninterrupted one, bit for bit.
    let grown = Command::new("mount").args(["-o", "remount,size=64m", disk.to_str().unwrap()]).status().unwrap();
    assert!(grown.success());
    ok(&ilnn(&["resume", full.to_str().unwrap(), "-q"]), "resume after freeing space");
    // (at the same depth below the experiment's folder, so the relative paths in the checkpoint agree).
    let whole = dir.path().join("ondisk/run");
    ok(&ilnn(&["run", exp.to_str().unwrap(), "--out", whole.to_str().unwrap(), "-q"]), "whole run");
    assert_same_files(&whole, &full);
}

#[test]
fn a_torn_or_altered_checkpoint_is_refused_with_exit_2_and_the_folder_is_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let p = project(tmp.path());
    ok(&ilnn_in(&p, &["run", "ok.toml", "--out", "good", "-q", "--trials", "2"]), "run");
    let cp = p.join("good/checkpoint.json");
    let bytes = std::fs::read(&cp).unwrap();
    let trials = std::fs::read(p.join("good/trials.csv")).unwrap();
    let damaged = [bytes[..bytes.len() / 2].to_vec(), {
        // One digit of a number changed: still valid JSON, and a different run if it were accepted.
        let mut b = bytes.clone();
        let at = b.iter().rposition(|c| c.is_ascii_digit() && *c != b'9').unwrap();
        b[at] += 1;
        b
    }];
    for d in damaged {
        std::fs::write(&cp, &d).unwrap();
        let o = ilnn_in(&p, &["resume", "good", "--trials", "4", "-q"]);
        assert_clean_failure(&o, 2, &["checkpoint.json` is damaged", "rerun with `ilnn run`"]);
        assert_eq!(std::fs::read(&cp).unwrap(), d, "the checkpoint is left as it was");
        assert_eq!(std::fs::read(p.join("good/trials.csv")).unwrap(), trials);
    }
}

/// A run keeps no trial in its checkpoint: after 5 and after 60 trials `checkpoint.json` besides the learned
/// state (whose digits change as it learns) differs by a few digits of its statistics only, while `trials.csv` holds every trial and is cut back by a resume to what
/// the checkpoint covers (a half row a kill left is dropped).
#[test]
fn checkpoints_stay_the_same_size_and_trials_csv_is_the_journal() {
    let dir = tempfile::tempdir().unwrap();
    let exp = experiment(dir.path(), "e.toml", "", "[output]\ncheckpoint_every = 5\ntraces = \"first_last\"");
    let size = |out: &Path| {
        let mut cp: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
        cp.as_object_mut().unwrap().remove("state").expect("a learned state");
        // The safeguard's copy of the best trial's learned state, likewise.
        if let Some(g) = cp.get_mut("guard") {
            g.as_object_mut().unwrap().remove("best_state");
        }
        serde_json::to_vec(&cp).unwrap().len() as i64
    };
    let (short, long) = (dir.path().join("short"), dir.path().join("long"));
    for (out, n) in [(&short, "5"), (&long, "60")] {
        ok(&ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--trials", n]), "run");
    }
    assert!((size(&long) - size(&short)).abs() < 100, "checkpoint {} vs {} bytes", size(&long), size(&short));
    assert_eq!(trials(&long).len(), 60);
    assert_eq!(summary(&long)["trials_run"], 60);
    let cp: serde_json::Value = serde_json::from_slice(&std::fs::read(long.join("checkpoint.json")).unwrap()).unwrap();
    let csv = std::fs::read(long.join("trials.csv")).unwrap();
    assert_eq!(cp["journal"]["bytes"].as_u64().unwrap(), csv.len() as u64);
    let sha: String = Sha256::digest(&csv).iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(cp["journal"]["sha256"], sha.as_str());
    assert_eq!(cp["stats"]["trials"], 60);
    // A killed run's rows after its checkpoint, and half a row, go on resume; the result is the whole run's.
    let whole = std::fs::read(long.join("trials.csv")).unwrap();
    ok(
        &ilnn(&["run", exp.to_str().unwrap(), "--out", short.to_str().unwrap(), "-q", "--force", "--trials", "40"]),
        "40",
    );
    let mut torn = std::fs::read(short.join("trials.csv")).unwrap();
    torn.extend_from_slice(&whole[torn.len()..torn.len() + 150]);
    std::fs::write(short.join("trials.csv"), &torn).unwrap();
    ok(&ilnn(&["resume", short.to_str().unwrap(), "--trials", "60", "-q"]), "resume");
    assert_eq!(std::fs::read(short.join("trials.csv")).unwrap(), whole);
    // Rows that do not match the checkpoint (a digit changed in a trial's notes) are refused, and left as
    // they are.
    let mut bad = whole.clone();
    let at = bad.len() / 2 + bad[bad.len() / 2..].iter().position(|b| b.is_ascii_digit()).unwrap();
    bad[at] = if bad[at] == b'1' { b'2' } else { b'1' };
    let before_last = String::from_utf8_lossy(&bad).to_string();
    std::fs::write(long.join("trials.csv"), &bad).unwrap();
    let o = ilnn(&["resume", long.to_str().unwrap(), "--trials", "61", "-q"]);
    assert_clean_failure(&o, 2, &["trials.csv", "does not match the checkpoint"]);
    assert_eq!(std::fs::read_to_string(long.join("trials.csv")).unwrap(), before_last);
}
