//! `ilnn render` (only with `--features render`; needs EGL, e.g. Mesa's software renderer):
//! `cargo test --release -p ilnn-cli --features render --test render`.
#![cfg(feature = "render")]

use std::path::Path;
use std::process::Command;

#[test]
fn render_writes_png_frames_and_a_gif() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap();
    let exp = dir.path().join("e.toml");
    let model = root.join("models/two_link_arm.xml");
    std::fs::write(
        &exp,
        format!(
            "trials = 2\n[plant]\nmodel = {model:?}\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.4\nstart = [0.0, 0.0]\ngoal = [0.5, -0.5]\n"
        ),
    )
    .unwrap();
    let out = dir.path().join("run");
    let bin = env!("CARGO_BIN_EXE_ilnn");
    let o =
        Command::new(bin).args(["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(bin)
        .args(["render", out.to_str().unwrap(), "--trial", "1", "--width", "160", "--height", "120"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let frames = out.join("frames_1");
    let pngs: Vec<_> = std::fs::read_dir(&frames)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .collect();
    assert_eq!(pngs.len(), 11, "0.4 s at 25 fps, both ends");
    let png = std::fs::read(pngs[0].path()).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let gif = std::fs::read(frames.join("trial.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    // A trial whose trace was not kept is a clear error.
    let o = Command::new(bin).args(["render", out.to_str().unwrap(), "--trial", "7"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("trial 7 has no trace"));
}
