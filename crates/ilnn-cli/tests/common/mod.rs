//! Helpers shared by the CLI's end-to-end tests.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

pub fn ilnn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ilnn")).args(args).output().expect("ilnn runs")
}

/// Run `ilnn` with `args` and return its output with the CPU time (user + system, s) the process itself used:
/// a figure that the other tests running at the same time on the machine's cores do not inflate, as they do
/// the wall-clock time.
// The child is reaped by `wait4` (which also gives its resource usage), not by `Child::wait`.
#[allow(clippy::zombie_processes)]
pub fn ilnn_cpu_seconds(args: &[&str]) -> (Output, f64) {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("ilnn runs");
    // Read both pipes on threads, so a full pipe cannot stall the child while it is waited for.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut v = Vec::new();
        out.read_to_end(&mut v).map(|_| v)
    });
    let err = std::thread::spawn(move || {
        let mut v = Vec::new();
        err.read_to_end(&mut v).map(|_| v)
    });
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data that wait4 fills; `pid` is our own child, not yet reaped (std's `Child`
    // is never waited on after this).
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(reaped, pid, "wait4: {}", std::io::Error::last_os_error());
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    let cpu = secs(usage.ru_utime) + secs(usage.ru_stime);
    let output = Output {
        status: std::process::ExitStatus::from_raw(status),
        stdout: out.join().unwrap().unwrap(),
        stderr: err.join().unwrap().unwrap(),
    };
    (output, cpu)
}

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn assert_clean_failure(o: &Output, code: i32, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    // One error line (after any warnings about the set-up).
    assert_eq!(err.trim_end().lines().filter(|l| !l.starts_with("warning: ")).count(), 1, "one line expected: {err}");
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
}

/// An experiment file in `dir` with the two-link model and `extra` TOML appended to the defaults.
pub fn experiment(dir: &Path, name: &str, plant: &str, extra: &str) -> PathBuf {
    let model = root().join("models/two_link_arm.xml");
    let text = format!(
        "trials = 3\n{extra}\n[plant]\nmodel = {model:?}\n{plant}\n\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.3\nstart = [0.0, 0.0]\ngoal = [0.3, -0.2]\n"
    );
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

pub fn final_error(dir: &Path) -> f64 {
    summary(dir)["final_max_abs_error"].as_f64().unwrap()
}

pub fn column_range(path: &Path, name: &str) -> (f64, f64) {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let i = rdr.headers().unwrap().iter().position(|h| h == name).unwrap();
    rdr.records()
        .map(|r| r.unwrap()[i].parse::<f64>().unwrap())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

/// An experiment whose trials take long enough to be killed in the middle: a 10 s reach at 1 ms with RK4
/// (about 40 ms a trial), a checkpoint after every trial, every trial's trace kept.
pub fn slow_experiment(dir: &Path, trials: usize) -> PathBuf {
    let model = root().join("models/two_link_arm.xml");
    let text = format!(
        "trials = {trials}\n[plant]\nmodel = {model:?}\ncontrol_period = 0.001\nintegrator = \"rk4\"\n\n[reference]\n\
         kind = \"rest_to_rest\"\nduration = 10.0\nstart = [0.0, 0.0]\ngoal = [0.6, -0.4]\n\n[output]\ncheckpoint_every = 1\n\
         traces = \"all\"\n"
    );
    let p = dir.join("slow.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Every file of a folder (recursively) but `timing.json` and the hidden temporary files a killed process
/// leaves, by relative path.
pub fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if e.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "timing.json" {
                out.insert(p.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

pub fn assert_same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>(), "the same files");
    for (name, bytes) in &fa {
        let other = &fb[name];
        if let Some(at) =
            bytes.iter().zip(other).position(|(x, y)| x != y).or((bytes.len() != other.len()).then_some(0))
        {
            let around =
                |b: &[u8]| String::from_utf8_lossy(&b[at.saturating_sub(80)..(at + 80).min(b.len())]).into_owned();
            panic!(
                "{} differs at byte {at} between {} and {}:\n{}\n{}",
                name.display(),
                a.display(),
                b.display(),
                around(bytes),
                around(other)
            );
        }
    }
}

/// The next trial of the checkpoint in `dir`, if there is one yet.
pub fn next_trial(dir: &Path) -> Option<u64> {
    let cp: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("checkpoint.json")).ok()?).ok()?;
    cp["progress"]["next_trial"].as_u64()
}

/// Start `ilnn args...`, wait until the checkpoint of `watch` reaches trial `at`, and send `signal`.
pub fn kill_at(args: &[&str], watch: &Path, at: u64, signal: &str) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while next_trial(watch).is_none_or(|t| t < at) {
        assert!(child.try_wait().unwrap().is_none(), "finished before trial {at}: make the trials longer");
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint at trial {at}");
        std::thread::sleep(Duration::from_millis(2));
    }
    let ok = Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status().unwrap();
    assert!(ok.success());
    child
}

/// The rows of a run folder's `trials.csv`, one JSON object per trial keyed by column: integers, floats and
/// booleans parsed, an empty field null, anything else a string.
pub fn trials(dir: &Path) -> Vec<serde_json::Value> {
    let mut rdr = csv::Reader::from_path(dir.join("trials.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let cell = |v: &str| -> serde_json::Value {
        if v.is_empty() {
            serde_json::Value::Null
        } else if let Ok(i) = v.parse::<u64>() {
            i.into()
        } else if let Ok(x) = v.parse::<f64>() {
            x.into()
        } else if let Ok(b) = v.parse::<bool>() {
            b.into()
        } else {
            v.into()
        }
    };
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            header.iter().cloned().zip(r.iter().map(cell)).collect::<serde_json::Map<_, _>>().into()
        })
        .collect()
}

/// `max_abs_error` of every trial of a run folder (from its `trials.csv`).
pub fn errors(dir: &Path) -> Vec<f64> {
    trials(dir).iter().map(|t| t["max_abs_error"].as_f64().unwrap()).collect()
}

/// A pose task's trial `t` of a run folder: its largest position error (the first three coordinates, m)
/// and orientation error (the last three, rad), from `trials.csv`'s `max_abs_error_by`.
#[allow(dead_code)]
pub fn pose_errors(dir: &Path, t: usize) -> (f64, f64) {
    let rows = trials(dir);
    let v: Vec<f64> = rows[t]["max_abs_error_by"].as_str().unwrap().split(';').map(|x| x.parse().unwrap()).collect();
    (v[..3].iter().copied().fold(0.0, f64::max), v[3..].iter().copied().fold(0.0, f64::max))
}

/// How far, rad, the last kept trial's joints (`trace_last.csv`) come from the first's (`trace_first.csv`)
/// at any sample, over the first `joints` joints of the state.
#[allow(dead_code)]
pub fn path_drift(dir: &Path, joints: usize) -> f64 {
    let (first, last) =
        (joint_paths(&dir.join("trace_first.csv"), joints), joint_paths(&dir.join("trace_last.csv"), joints));
    first.iter().zip(&last).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max)
}

/// The joint columns (`state0 ..`) of a trace CSV, one vector per joint.
pub fn joint_paths(path: &Path, joints: usize) -> Vec<Vec<f64>> {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let cols: Vec<usize> =
        (0..joints).map(|j| header.iter().position(|h| *h == format!("state{j}")).expect("a joint column")).collect();
    let rows: Vec<csv::StringRecord> = rdr.records().map(Result::unwrap).collect();
    cols.iter().map(|c| rows.iter().map(|r| r[*c].parse::<f64>().unwrap()).collect()).collect()
}
