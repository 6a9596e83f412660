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

/// A PNG's width, height and number of distinct RGB colours.
fn png_colours(path: &Path) -> (u32, u32, usize) {
    let mut r = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap())).read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{}: {:?}", path.display(), info.color_type);
    let colours: std::collections::HashSet<&[u8]> =
        buf[..info.buffer_size()].chunks(channels).map(|c| &c[..3]).collect();
    (info.width, info.height, colours.len())
}

/// The pixels of the first frame of a rendered GIF, as RGBA.
fn first_gif_frame(path: &Path) -> (usize, usize, Vec<u8>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let f = d.read_next_frame().unwrap().unwrap();
    (f.width as usize, f.height as usize, f.buffer.to_vec())
}

#[test]
fn a_meshed_arm_without_lights_or_floor_is_framed_lit_and_on_a_floor() {
    // The Jaco of the peer models: STL meshes, no light, no floor, no camera.
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap();
    let exp = root.join("examples/peers/jaco.toml");
    let out = dir.path().join("run");
    let bin = env!("CARGO_BIN_EXE_ilnn");
    let o = Command::new(bin)
        .args(["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--trials", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(bin)
        .args(["render", out.to_str().unwrap(), "--trial", "1", "--width", "240", "--height", "180"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Every PNG frame has the asked size and is a picture, not one flat colour.
    let frames = out.join("frames_1");
    let mut pngs: Vec<_> = std::fs::read_dir(&frames)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    pngs.sort();
    assert!(pngs.len() > 10, "{} frames", pngs.len());
    for p in [&pngs[0], &pngs[pngs.len() / 2], &pngs[pngs.len() - 1]] {
        let (pw, ph, colours) = png_colours(p);
        assert_eq!((pw, ph), (240, 180), "{}", p.display());
        assert!(colours > 50, "{}: only {colours} colours", p.display());
    }
    let (w, h, px) = first_gif_frame(&out.join("frames_1/trial.gif"));
    let lum = |i: usize| (px[4 * i] as u32 + px[4 * i + 1] as u32 + px[4 * i + 2] as u32) / 3;
    let black = (0..w * h).filter(|&i| lum(i) < 8).count();
    assert!(black * 10 < w * h, "{black} of {} pixels black: no sky or floor", w * h);
    // The arm is dark against the sky and floor: its pixels sit in the middle of the picture.
    let arm: Vec<(usize, usize)> = (0..w * h).filter(|&i| lum(i) < 40).map(|i| (i % w, i / w)).collect();
    assert!(arm.len() > w * h / 200, "the arm is hardly visible: {} pixels", arm.len());
    let cx = arm.iter().map(|p| p.0).sum::<usize>() as f64 / arm.len() as f64;
    let cy = arm.iter().map(|p| p.1).sum::<usize>() as f64 / arm.len() as f64;
    assert!((cx / w as f64 - 0.5).abs() < 0.2 && (cy / h as f64 - 0.5).abs() < 0.25, "arm centred at ({cx}, {cy})");
    // Nothing of the arm is cut off at the top or the bottom edge.
    assert!(arm.iter().all(|p| p.1 > 0 && p.1 + 1 < h), "the arm touches the frame's edge");
}
