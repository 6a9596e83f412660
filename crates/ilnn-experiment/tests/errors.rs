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
