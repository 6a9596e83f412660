//! `docs/library.md`'s three walk-throughs, kept honest: "add a controller" (every registered controller is
//! in the docs' tables and the CLI's help comes from the registry), "add a reference kind" (every kind the
//! file format accepts is documented and builds), "add a plant backend" (every backend is documented).
//! Each walk-through names the test that runs it end to end (`tests/own_controller.rs`,
//! `tests/analytic_backend.rs`); this file checks what a new entry must not forget.

use std::path::Path;

use ilnn_core::ReferenceSpec;
use ilnn_experiment::{PlantConfig, Registry};

fn doc(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The variants serde accepts for a tagged value, read from its error for an unknown one.
fn accepted(error: &str) -> Vec<String> {
    let list = error.split("expected one of ").nth(1).or_else(|| error.split("expected ").nth(1)).unwrap_or("");
    list.split(',').filter_map(|v| v.split('`').nth(1)).map(str::to_string).collect()
}

#[test]
fn every_reference_kind_is_documented_and_builds_from_its_documented_keys() {
    let e = toml::from_str::<ReferenceSpec>("kind = \"no_such_kind\"").unwrap_err().to_string();
    let kinds = accepted(&e);
    assert!(kinds.len() >= 5, "the kinds from the error: {kinds:?} ({e})");
    let config = doc("config.md");
    let table = config.split("## `[reference]`").nth(1).unwrap().split("\n## ").next().unwrap();
    for k in &kinds {
        assert!(table.contains(&format!("| `{k}` |")), "reference kind `{k}` is not in docs/config.md's table");
    }
    // Each built-in kind (but the file-backed one) builds from a minimal table of its documented keys.
    let minimal = [
        ("rest_to_rest", "duration = 0.1\nstart = [0.0]\ngoal = [0.2]"),
        ("sin4", "duration = 0.1\nstart = [0.0]\namplitude = [0.2]"),
        ("sinusoids", "duration = 0.1\noffset = [0.0]\ncomponents = [{amplitude = [0.1], frequency = 1.0}]"),
        ("minimum_jerk", "waypoints = [[0.0], [0.2]]\ndurations = [0.1]"),
    ];
    for (k, keys) in minimal {
        let spec: ReferenceSpec = toml::from_str(&format!("kind = \"{k}\"\n{keys}")).unwrap();
        let r = spec.build(1e-3, Path::new(".")).unwrap_or_else(|e| panic!("{k}: {e}"));
        assert_eq!((r.intervals(), r.tracked), (100, 1), "{k}");
    }
    let covered: Vec<&str> = minimal.iter().map(|(k, _)| *k).chain(["csv"]).collect();
    for k in &kinds {
        assert!(covered.contains(&k.as_str()), "reference kind `{k}` has no minimal example in this test");
    }
}

#[test]
fn every_plant_backend_is_documented() {
    let e = toml::from_str::<PlantConfig>("backend = \"no_such_backend\"").unwrap_err().to_string();
    let backends = accepted(&e);
    assert_eq!(backends, ["mujoco", "analytic", "external"], "{e}");
    let row = doc("config.md").lines().find(|l| l.starts_with("| `backend` |")).unwrap().to_string();
    for b in &backends {
        assert!(row.contains(&format!("`{b}`")), "backend `{b}` is not in docs/config.md: {row}");
    }
}

#[test]
fn every_registered_controller_is_documented() {
    let baselines = doc("baselines.md");
    let config = doc("config.md");
    for entry in Registry::builtin().entries() {
        let name = entry.kind().name();
        // The ILNN is documented in algorithm.md; every baseline in baselines.md and its section in config.md.
        if let Some(section) = entry.section() {
            assert!(baselines.contains(&format!("(`{name}`")), "controller `{name}` is not in docs/baselines.md");
            assert!(
                config.contains(&format!("| `{section}.")),
                "section `[baselines.{section}]` is not in docs/config.md"
            );
        }
    }
    let library = doc("library.md");
    for walk in [
        "### Adding a baseline to ilnn",
        "### A controller of your own crate",
        "## A plant of your own",
        "### Adding a reference kind",
    ] {
        assert!(library.contains(walk), "docs/library.md lost its walk-through `{walk}`");
    }
}
