//! Bad input is an error that says where it is: its kind, file, key and line, beside the one-line message
//! the CLI prints. (The analytic arm throughout: this file runs without MuJoCo.)

use std::path::Path;

use ilnn_experiment::{Experiment, InputKind, LoadedExperiment, validate};

const PLANT: &str = "[plant]\nbackend = \"analytic\"\n";
const REFERENCE: &str = "[reference]\nkind = \"rest_to_rest\"\nduration = 0.2\nstart = [0.0, 0.0]\ngoal = [0.1, 0.1]\n";

fn file_with(dir: &Path, extra: &str) -> std::path::PathBuf {
    let path = dir.join("arm.toml");
    std::fs::write(&path, format!("trials = 2\n{PLANT}{REFERENCE}{extra}")).unwrap();
    path
}

#[test]
fn a_bad_key_in_the_file_carries_its_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "[controller]\ndeadzon = [0.001]\n");
    let text = std::fs::read_to_string(&path).unwrap();
    let line = text.lines().position(|l| l.starts_with("deadzon =")).unwrap() + 1;
    let e = Experiment::from_file(&path).unwrap_err();
    let input = e.input().expect("bad input");
    assert_eq!(input.kind, InputKind::Config);
    assert_eq!(input.file.as_deref(), Some(path.as_path()));
    assert_eq!(input.line, Some(line), "{e}");
    assert_eq!(e.key(), Some("controller.deadzon"), "{e}");
    assert!(e.to_string().starts_with(&format!("{}:{line}: invalid `controller.deadzon`", path.display())), "{e}");
}

#[test]
fn validate_lists_every_problem_each_with_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(
        dir.path(),
        "[controller]\ndeadzone = [-1.0]\n[baselines.pd]\nkp = [-1.0]\n[baselines.pid]\nkp = [1.0]\n",
    );
    let le = LoadedExperiment::read_with(&path, &[]).unwrap();
    let problems = validate(&le).err().expect("three problems");
    let keys: Vec<Option<&str>> = problems.iter().map(|e| e.key()).collect();
    assert_eq!(keys, [Some("baselines.pid"), Some("controller.deadzone"), Some("baselines.pd.kp")], "{problems:?}");
    for e in &problems {
        let input = e.input().unwrap();
        assert_eq!((input.kind, input.file.as_deref()), (InputKind::Config, Some(path.as_path())), "{e}");
        assert!(e.to_string().starts_with(&format!("{}: invalid `{}`", path.display(), e.key().unwrap())), "{e}");
    }
}

#[test]
fn a_key_that_does_not_apply_to_the_plant_is_named() {
    let text = format!("{PLANT}gravity = [0.0, 0.0, -9.8]\n{REFERENCE}");
    let e = Experiment::from_toml(&text, ".").unwrap().run().unwrap_err();
    assert_eq!(e.key(), Some("plant.gravity"), "{e}");
    assert_eq!(e.input().unwrap().kind, InputKind::Config);
}

#[test]
fn an_existing_output_folder_and_a_damaged_checkpoint_say_which() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let text = format!("trials = 1\n{PLANT}{REFERENCE}");
    let exp = Experiment::from_toml(&text, ".").unwrap();
    let e = exp.run_saving(&out, false, &mut ilnn_experiment::Silent).unwrap_err();
    let input = e.input().unwrap();
    assert_eq!((input.kind, input.file.as_deref()), (InputKind::Folder, Some(out.as_path())), "{e}");
    assert_eq!(std::fs::read_to_string(out.join("keep.txt")).unwrap(), "mine", "nothing on disk was touched");
    let e = ilnn_experiment::plumbing::parse_checkpoint(b"{\"controller\":\"ilnn\"}", Path::new("run/checkpoint.json"))
        .unwrap_err();
    assert_eq!(e.input().unwrap().kind, InputKind::Checkpoint, "{e}");
}

/// Each kind of bad input says its kind, and its key where it has one: the preset, the initial state, the
/// reference, the trial count, the plant backend, a folder and a checkpoint.
#[test]
fn errors_of_every_kind_carry_their_kind_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let load = |extra: &str| Experiment::from_file(file_with(dir.path(), extra)).and_then(|e| e.run()).unwrap_err();
    let cases = [
        ("[controller]\npreset = \"fast\"\n", InputKind::Config, Some("controller.preset")),
        ("[initial]\nq = [0.0]\n", InputKind::Config, Some("initial")),
        ("[plant.analytic]\n[task]\nsite = \"hand\"\naxes = [\"x\"]\n", InputKind::Config, Some("plant.backend")),
    ];
    for (extra, kind, key) in cases {
        let e = load(extra);
        assert_eq!((e.input().map(|i| i.kind), e.key()), (Some(kind), key), "{extra}: {e}");
    }
    // A key the core checks keeps its key through the experiment's prefix.
    let path = dir.path().join("zero.toml");
    std::fs::write(&path, format!("trials = 0\n{PLANT}{REFERENCE}")).unwrap();
    let e = Experiment::from_file(&path).and_then(|e| e.run()).unwrap_err();
    assert_eq!((e.input().map(|i| i.kind), e.key()), (Some(InputKind::Config), Some("trials")), "{e}");
    // A reference of another joint count than the plant's: the first field of another length is named.
    let three = dir.path().join("three.toml");
    std::fs::write(
        &three,
        format!("{PLANT}[reference]\nkind = \"rest_to_rest\"\nduration = 0.2\nstart = [0, 0, 0]\ngoal = [0, 0, 1]\n"),
    )
    .unwrap();
    let e = Experiment::from_file(&three).and_then(|e| e.run()).unwrap_err();
    assert_eq!(e.key(), Some("reference.start"), "{e}");
    assert!(e.to_string().contains("has 3 values, expected one per joint (2)"), "{e}");
    // A folder that is not a run: resuming it is a checkpoint error; saving over a file is a folder error.
    let not_a_run = dir.path().join("empty");
    std::fs::create_dir(&not_a_run).unwrap();
    let e = ilnn_experiment::resume(&not_a_run, None, &mut ilnn_experiment::Silent, None).unwrap_err();
    assert_eq!(e.input().map(|i| i.kind), Some(InputKind::Checkpoint), "{e}");
    let a_file = dir.path().join("a_file");
    std::fs::write(&a_file, "x").unwrap();
    let exp = Experiment::from_file(file_with(dir.path(), "")).unwrap();
    let e = exp.run_saving(&a_file, true, &mut ilnn_experiment::Silent).unwrap_err();
    assert_eq!(e.input().map(|i| i.kind), Some(InputKind::Folder), "{e}");
}

#[test]
fn an_unknown_key_given_by_an_override_is_named_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = file_with(dir.path(), "");
    let e = Experiment::from_file_with(&path, &["plant.nope=1".to_string()]).unwrap_err();
    assert_eq!(e.input().map(|i| i.kind), Some(InputKind::Config), "{e}");
    assert_eq!(e.key(), Some("plant.nope"), "{e}");
    assert!(e.to_string().contains("(with --set): invalid `plant.nope`: unknown field `nope`"), "{e}");
}
