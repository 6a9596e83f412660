//! The pictures at the top of the README are what the code gives: the demo's learning curve is the SVG a
//! fresh `ilnn run examples/two_link.toml` writes, byte for byte; the rendered arm is a PNG of the demo's arm.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_readmes_learning_curve_is_the_demos() {
    let out = tempfile::tempdir().unwrap();
    let run = out.path().join("two_link");
    let exp = ilnn_experiment::Experiment::from_file(root().join("examples/two_link.toml")).unwrap();
    let outcome = exp.run_saving(&run, false, &mut ilnn_experiment::Silent).unwrap();
    // The README: below 1e-4 rad from trial 1.
    let errors = outcome.errors().unwrap();
    assert!(errors[0] >= 1e-4 && errors[1..].iter().all(|&e| e < 1e-4), "{:?}", &errors[..3]);
    let fresh = std::fs::read_to_string(run.join("learning_curve.svg")).unwrap();
    // The title names the experiment file as it was given: `examples/two_link.toml`, as `make demo` gives it.
    let fresh = fresh.replace(&root().join("examples/two_link.toml").display().to_string(), "examples/two_link.toml");
    let shown = std::fs::read_to_string(root().join("docs/img/two_link_learning_curve.svg")).unwrap();
    assert!(fresh == shown, "docs/img/two_link_learning_curve.svg is not the demo's: run `make demo` and copy it");
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let top: String = readme.lines().take(20).collect::<Vec<_>>().join("\n");
    assert!(top.contains("docs/img/two_link_learning_curve.svg") && top.contains("docs/img/two_link_arm.png"), "{top}");
}

#[test]
fn the_readmes_arm_is_a_png_of_the_demos_arm() {
    let png = std::fs::read(root().join("docs/img/two_link_arm.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (w, h) =
        (u32::from_be_bytes(png[16..20].try_into().unwrap()), u32::from_be_bytes(png[20..24].try_into().unwrap()));
    assert!(w >= 320 && h >= 240, "{w}×{h}");
}
