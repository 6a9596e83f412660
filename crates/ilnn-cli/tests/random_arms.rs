//! Random serial arms with default settings, so that no default is tuned to a few files: a seeded generator
//! writes MJCF arms (2 to 7 hinge joints, link masses 0.2 to 5 kg, lengths 0.1 to 1 m, time steps 1 to
//! 10 ms, gravity on or off, Euler or RK4) with no actuators, and each is run as a new user would: the model,
//! `actuators = "motors"` and a rest-to-rest reference, nothing else. None may hang or diverge, every one must
//! learn below 1e-4 rad within 10 trials, and the measured contraction must be within 2x of the modelled one
//! on at least 90 %. A second set draws damped, light-linked arms with friction and other actuators. A
//! failure lists every arm with its figures.

mod common;

use std::path::Path;
use std::process::Command;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ARMS: usize = 20;
const TRIALS: usize = 30;

/// One arm: its MJCF text, joint count and time step.
struct Arm {
    xml: String,
    dof: usize,
    timestep: f64,
    gravity: bool,
    rk4: bool,
}

/// A serial arm: link `i` is a capsule of length `l_i` and mass `m_i` along the local x axis; joint `i` turns
/// about z (even `i`) or y (odd `i`), so the arm is spatial from three joints on.
fn arm(rng: &mut ChaCha8Rng) -> Arm {
    let dof = rng.random_range(2..=7);
    let timestep = [0.001, 0.002, 0.005, 0.01][rng.random_range(0..4)];
    let gravity = rng.random_bool(0.5);
    let rk4 = rng.random_bool(0.5);
    let mut body = String::new();
    let mut close = String::new();
    let mut pos = 0.0;
    for i in 0..dof {
        let length: f64 = rng.random_range(0.1..1.0);
        let mass: f64 = rng.random_range(0.2..5.0);
        let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
        body.push_str(&format!(
            "<body name=\"link{i}\" pos=\"{pos} 0 0\"><joint name=\"j{i}\" type=\"hinge\" axis=\"{axis}\"/>\
             <geom type=\"capsule\" fromto=\"0 0 0 {length} 0 0\" size=\"0.03\" mass=\"{mass}\"/>"
        ));
        close.push_str("</body>");
        pos = length;
    }
    let g = if gravity { "0 0 -9.81" } else { "0 0 0" };
    let integrator = if rk4 { "RK4" } else { "Euler" };
    let xml = format!(
        "<mujoco model=\"random\"><option timestep=\"{timestep}\" gravity=\"{g}\" integrator=\"{integrator}\">\
         <flag contact=\"disable\"/></option><worldbody>{body}{close}</worldbody></mujoco>"
    );
    Arm { xml, dof, timestep, gravity, rk4 }
}

#[test]
fn random_arms_learn_with_default_settings() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut rows = Vec::new();
    let (mut learned, mut modelled_within) = (0, 0);
    for a in 0..ARMS {
        let arm = arm(&mut rng);
        let (o, summary) = run_arm(dir.path(), &format!("arm{a}"), &arm.xml, arm.dof, &mut rng);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let (first, margin, omega) = match &summary {
            Some(s) => (
                s["first_trial_below"]["1e-4"].as_u64(),
                s["gains"]["margin"]["contraction"].as_f64().unwrap_or(f64::NAN),
                s["gains"]["omega"].as_f64().unwrap_or(f64::NAN),
            ),
            None => (None, f64::NAN, f64::NAN),
        };
        // The loop model's own trials from trial 0 against the measured contraction.
        let pair = summary.as_ref().map(|s| (s["modelled_contraction"].as_f64(), s["measured_contraction"].as_f64()));
        // An arm with no measured (or no modelled) contraction is not counted as agreeing.
        let agrees = match pair {
            Some((Some(p), Some(m))) => m < 2.0 * p && m > p / 2.0,
            _ => false,
        };
        modelled_within += usize::from(agrees);
        let diverged = o.status.code() != Some(0) || summary.as_ref().is_none_or(|s| s["diverged"] == true);
        let ok = !diverged && first.is_some_and(|f| f < 10);
        // docs/own-arm.md: the nominal along the path makes ωT depend on the integrator only.
        let omega_t = omega * arm.timestep;
        let expected = if arm.rk4 { 0.143 } else { 0.135 };
        assert!((omega_t - expected).abs() < 0.002, "arm {a}: ωT = {omega_t}, expected {expected}");
        learned += usize::from(ok);
        rows.push(format!(
            "arm {a}: {} joints, T = {} s, gravity {}, {}: exit {:?}, below 1e-4 from trial {first:?}, ω = {omega:.3}, \
             contraction {margin:.3}, modelled and measured {pair:.3?}{}{}",
            arm.dof,
            arm.timestep,
            if arm.gravity { "on" } else { "off" },
            if arm.rk4 { "RK4" } else { "Euler" },
            o.status.code(),
            if agrees { "" } else { "  <- not within 2x" },
            if ok { String::new() } else { format!("  <- FAILED: {}", err.trim()) }
        ));
        assert!(!diverged || o.status.code() != Some(3), "arm {a} diverged:\n{}", rows.join("\n"));
    }
    let table = rows.join("\n");
    println!("{table}");
    assert!(rows.iter().all(|r| !r.contains("exit Some(3)")), "an arm diverged:\n{table}");
    assert_eq!(learned, ARMS, "{learned} of {ARMS} arms learned below 1e-4 rad within 10 trials:\n{table}");
    assert!(modelled_within * 10 >= ARMS * 9, "{modelled_within} of {ARMS} within 2x of the modelled:\n{table}");
}

/// Write the arm `xml` as `<name>.xml` in `dir`, with a rest-to-rest reference from a start drawn in
/// `[-0.5, 0.5)` to a goal within 0.6 rad of it (from `rng`), `actuators = "motors"` and nothing else, and run
/// it into `<name>_out`: the output and the summary.
fn run_arm(
    dir: &Path,
    name: &str,
    xml: &str,
    dof: usize,
    rng: &mut ChaCha8Rng,
) -> (std::process::Output, Option<serde_json::Value>) {
    let model = dir.join(format!("{name}.xml"));
    std::fs::write(&model, xml).unwrap();
    let start: Vec<f64> = (0..dof).map(|_| rng.random_range(-0.5..0.5)).collect();
    let goal: Vec<f64> = start.iter().map(|s| s + rng.random_range(-0.6..0.6)).collect();
    let exp = dir.join(format!("{name}.toml"));
    std::fs::write(
        &exp,
        format!(
            "trials = {TRIALS}\n[plant]\nmodel = {model:?}\nactuators = \"motors\"\n\n[reference]\n\
             kind = \"rest_to_rest\"\nduration = 1.0\nstart = {start:?}\ngoal = {goal:?}\n"
        ),
    )
    .unwrap();
    let out = dir.join(format!("{name}_out"));
    let o = Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .args(["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .expect("ilnn runs");
    let summary = read(&out.join("summary.json"));
    (o, summary)
}

fn read(p: &Path) -> Option<serde_json::Value> {
    serde_json::from_slice(&std::fs::read(p).ok()?).ok()
}

/// A harder arm: joint damping of `damping` times `I/T` (`I` the link's own inertia about its joint), links
/// lighter along the chain (mass ratios to 1:20), friction loss on a share `with_friction` of them, gravity on
/// or off, 1 to 10 ms, MuJoCo's Euler; the joints with no actuator, position servos or general (affine-bias) actuators,
/// drawn from `kinds`, all turned into motors by `actuators = "motors"`.
fn damped_arm(
    rng: &mut ChaCha8Rng,
    kinds: &mut ChaCha8Rng,
    damping: std::ops::Range<f64>,
    with_friction: f64,
) -> (String, usize, String) {
    let dof: usize = rng.random_range(2..=6);
    let timestep = [0.001, 0.002, 0.005, 0.01][rng.random_range(0..4)];
    let ratio: f64 = rng.random_range(1.0..20.0);
    let damp: f64 = rng.random_range(damping);
    let friction: f64 = if rng.random_bool(with_friction) { rng.random_range(0.0..0.05) } else { 0.0 };
    let gravity = rng.random_bool(0.5);
    let m0: f64 = rng.random_range(0.5..5.0);
    let (mut body, mut close, mut pos) = (String::new(), String::new(), 0.0);
    for i in 0..dof {
        let length: f64 = rng.random_range(0.1..0.8);
        let mass = m0 / ratio.powf(i as f64 / (dof - 1) as f64);
        let damping = damp * mass * length * length / 3.0 / timestep;
        let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
        body.push_str(&format!(
            "<body name=\"link{i}\" pos=\"{pos} 0 0\"><joint name=\"j{i}\" type=\"hinge\" axis=\"{axis}\" \
             damping=\"{damping}\" frictionloss=\"{friction}\"/><geom type=\"capsule\" fromto=\"0 0 0 {length} 0 0\" \
             size=\"0.02\" mass=\"{mass}\"/>"
        ));
        close.push_str("</body>");
        pos = length;
    }
    let g = if gravity { "0 0 -9.81" } else { "0 0 0" };
    let (kind, actuators) = match kinds.random_range(0..3) {
        0 => ("none", String::new()),
        1 => ("position", (0..dof).map(|i| format!("<position joint=\"j{i}\" kp=\"50\"/>")).collect()),
        _ => (
            "general",
            (0..dof)
                .map(|i| format!("<general joint=\"j{i}\" gainprm=\"20\" biastype=\"affine\" biasprm=\"0 -20 -2\"/>"))
                .collect(),
        ),
    };
    let xml = format!(
        "<mujoco model=\"damped\"><option timestep=\"{timestep}\" gravity=\"{g}\"><flag contact=\"disable\"/></option>\
         <worldbody>{body}{close}</worldbody><actuator>{actuators}</actuator></mujoco>"
    );
    let what = format!(
        "{dof} joints, T = {timestep} s, mass ratio 1:{ratio:.1}, damping {damp:.2} I/T, friction {friction:.3}, gravity {}, \
         actuators {kind}",
        if gravity { "on" } else { "off" }
    );
    (xml, dof, what)
}

/// On damped and light-linked arms the measured per-trial contraction is within 2x of the range the plant's
/// own loop model predicts (from the motion's band, `predicted_contraction`, to every frequency at every
/// posture it is linearised at, `margin_along_path.contraction`) on every one, within 2x of the loop model's own trials from trial 0
/// (`modelled_contraction`) on at least 90 % of them, each learns below 1e-4 rad within 10 trials
/// (trials 0 to 9), and none diverges. docs/own-arm.md quotes the table this prints.
#[test]
fn on_damped_random_arms_the_predicted_contraction_is_the_measured_one() {
    let dir = tempfile::tempdir().unwrap();
    let (mut rng, mut kinds) = (ChaCha8Rng::seed_from_u64(24), ChaCha8Rng::seed_from_u64(2024));
    let (mut rows, mut within, mut fast) = (Vec::new(), 0, 0);
    for a in 0..ARMS {
        let (xml, dof, what) = damped_arm(&mut rng, &mut kinds, 0.0..3.0, 0.5);
        let (o, s) = run_arm(dir.path(), &format!("damped{a}"), &xml, dof, &mut rng);
        assert_eq!(o.status.code(), Some(0), "arm {a} ({what}): {}", String::from_utf8_lossy(&o.stderr));
        let s = s.unwrap();
        let band = s["predicted_contraction"].as_f64().expect("a prediction");
        let along = s["margin_along_path"]["contraction"].as_f64().expect("a margin along the path");
        let sup = s["sample_rate_margin"]["contraction"].as_f64().expect("a margin").max(along).max(band);
        let measured = s["measured_contraction"].as_f64();
        let modelled = s["modelled_contraction"].as_f64();
        let first = s["first_trial_below"]["1e-4"].as_u64();
        let in_range = measured.is_some_and(|m| m < 2.0 * sup && m > band / 2.0);
        assert!(in_range, "arm {a} ({what}): measured {measured:?} outside {band}..{sup}");
        let agrees = match (measured, modelled) {
            (Some(m), Some(p)) => m < 2.0 * p && m > p / 2.0,
            _ => false,
        };
        within += usize::from(agrees);
        fast += usize::from(first.is_some_and(|f| f < 10));
        rows.push(format!(
            "arm {a}: {what}: predicted {band:.3} to {sup:.3}, modelled {modelled:.3?}, measured {measured:.3?}, \
             below 1e-4 from trial {first:?}{}",
            if agrees { "" } else { "  <- not within 2x" }
        ));
    }
    let table = rows.join("\n");
    println!("{table}\nwithin 2x: {within} of {ARMS}; below 1e-4 within 10 trials: {fast} of {ARMS}");
    assert!(within * 10 >= ARMS * 9, "{within} of {ARMS} arms within 2x:\n{table}");
    assert_eq!(fast, ARMS, "{fast} of {ARMS} arms below 1e-4 within 10 trials:\n{table}");
}

/// Issue 24's bound on the gain search: on a 7-joint arm under gravity with joint damping twice each link's
/// `I/T` (so the gains are chosen on the plant's own loop model, the largest search), `validate` takes under
/// 5 s, and the run learns below 1e-4 rad within 10 trials.
#[test]
fn a_damped_seven_joint_arm_validates_within_5_s_and_learns_within_10_trials() {
    let dir = tempfile::tempdir().unwrap();
    let (mut body, mut close, mut pos) = (String::new(), String::new(), 0.0);
    for i in 0..7 {
        let (length, mass) = (0.4, 3.0 / (1.0 + 2.0 * i as f64));
        let damping = 2.0 * mass * length * length / 3.0 / 0.002;
        let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
        body.push_str(&format!(
            "<body name=\"l{i}\" pos=\"{pos} 0 0\"><joint name=\"j{i}\" type=\"hinge\" axis=\"{axis}\" \
             damping=\"{damping}\"/><geom type=\"capsule\" fromto=\"0 0 0 {length} 0 0\" size=\"0.02\" mass=\"{mass}\"/>"
        ));
        close.push_str("</body>");
        pos = length;
    }
    let model = dir.path().join("d7.xml");
    std::fs::write(
        &model,
        format!(
            "<mujoco><option timestep=\"0.002\" gravity=\"0 0 -9.81\"><flag contact=\"disable\"/></option>\
             <worldbody>{body}{close}</worldbody></mujoco>"
        ),
    )
    .unwrap();
    let exp = dir.path().join("d7.toml");
    std::fs::write(
        &exp,
        format!(
            "trials = 10\n[plant]\nmodel = {model:?}\nactuators = \"motors\"\n[reference]\nkind = \"rest_to_rest\"\n\
             duration = 2.0\nstart = [0, 0, 0, 0, 0, 0, 0]\ngoal = [0.5, -0.4, 0.3, 0.5, -0.3, 0.4, 0.2]\n"
        ),
    )
    .unwrap();
    // The validation's own CPU time: the other tests of this file run arms on the same cores meanwhile.
    let (o, took) = common::ilnn_cpu_seconds(&["validate", exp.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("Λ =") || String::from_utf8_lossy(&o.stdout).contains("Λ ="), "the gains are reported");
    println!("validate: {took:.2} s of CPU time");
    assert!(took > 0.0 && took < 5.0, "validate took {took:.1} s of CPU time");
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_ilnn"))
        .args(["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read(&out.join("summary.json")).unwrap();
    assert_eq!(s["sample_rate_margin"]["model"], "plant");
    let first = s["first_trial_below"]["1e-4"].as_u64().expect("below 1e-4 rad within 10 trials");
    assert!(first < 10, "below 1e-4 from trial {first}");
}

/// Issue 38's heavily damped arms: joint damping 10 to 100 times each link's `I/T`, friction loss on every
/// one, otherwise drawn as above. Every arm learns below 1e-4 rad within 10 trials and is never above it
/// after, over 30 trials, none diverges, and the measured contraction is within 2x of the modelled one on at
/// least 90 % (all 10 when written). docs/own-arm.md quotes the table this prints.
#[test]
fn heavily_damped_random_arms_with_friction_learn_and_hold() {
    let dir = tempfile::tempdir().unwrap();
    let (mut rng, mut kinds) = (ChaCha8Rng::seed_from_u64(38), ChaCha8Rng::seed_from_u64(3838));
    let (mut rows, mut held, mut within) = (Vec::new(), 0, 0);
    for a in 0..HEAVY_ARMS {
        let (xml, dof, what) = damped_arm(&mut rng, &mut kinds, 10.0..100.0, 1.0);
        let (o, s) = run_arm(dir.path(), &format!("heavy{a}"), &xml, dof, &mut rng);
        assert_eq!(o.status.code(), Some(0), "arm {a} ({what}): {}", String::from_utf8_lossy(&o.stderr));
        let s = s.unwrap();
        let e = common::errors(&dir.path().join(format!("heavy{a}_out")));
        let first = e.iter().position(|v| *v < 1e-4);
        let holds = first.is_some_and(|f| f < 10 && e[f..].iter().all(|v| *v < 1e-4));
        held += usize::from(holds);
        let agrees = match (s["measured_contraction"].as_f64(), s["modelled_contraction"].as_f64()) {
            (Some(m), Some(p)) => m < 2.0 * p && m > p / 2.0,
            _ => false,
        };
        within += usize::from(agrees);
        rows.push(format!(
            "arm {a}: {what}: below 1e-4 from trial {first:?}, trial {} {:.2e}, measured {:.3?}, modelled {:.3?}, \
             safeguard responses {}{}",
            e.len() - 1,
            e[e.len() - 1],
            s["measured_contraction"].as_f64(),
            s["modelled_contraction"].as_f64(),
            s["safeguard"].as_array().map_or(0, Vec::len),
            if holds { "" } else { "  <- does not learn and hold" }
        ));
    }
    let table = rows.join("\n");
    println!("{table}\nlearn within 10 trials and hold: {held} of {HEAVY_ARMS}; within 2x of the modelled: {within}");
    assert_eq!(held, HEAVY_ARMS, "{held} of {HEAVY_ARMS}:\n{table}");
    assert!(within * 10 >= HEAVY_ARMS * 9, "{within} of {HEAVY_ARMS} within 2x of the modelled:\n{table}");
}

/// Arms of [`heavily_damped_random_arms_with_friction_learn_and_hold`].
const HEAVY_ARMS: usize = 10;
