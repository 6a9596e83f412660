//! `ilnn validate <experiment.toml>`: everything `run` and `compare` would check, without simulating, and
//! every problem found, not only the first.

use std::path::Path;

use ilnn_experiment::{LoadedExperiment, Setup, SetupReport, validate as check};

use crate::Failure;

/// Check the experiment and print every problem; `Err` (exit 2) when there is any.
pub fn validate(path: &Path, set: &[String], allow_unstable: bool) -> Result<(), Failure> {
    let mut le = LoadedExperiment::read_with(path, set)?;
    le.allow_unstable = allow_unstable;
    match check(&le) {
        Ok((s, report)) => {
            print_ok(path, &s, &report, le.exp.trials);
            if report.ilnn.is_some() {
                println!("{}", le.exp.safeguard.describe());
            }
            Ok(())
        }
        Err(problems) => {
            for p in &problems {
                eprintln!("error: {p}");
            }
            Err(Failure::Reported(format!("{} problem(s) in {}", problems.len(), path.display())))
        }
    }
}

/// The `ok` line, the gains, the sample-rate margin (at the start and along the reference) and the predicted
/// contraction, and the warnings a run of the ILNN gives.
fn print_ok(path: &Path, s: &Setup, report: &SetupReport, trials: usize) {
    let joints = s.plant.joint_names();
    println!(
        "{}: ok: {} joints ({}), {} samples of {} s, {trials} trials",
        path.display(),
        joints.len(),
        joints.join(", "),
        s.reference.intervals(),
        s.reference.period,
    );
    if let Some(g) = &report.gains {
        println!("{}", g.report(s.reference.period));
    }
    let ilnn = report.ilnn.clone().unwrap_or_default();
    if let Some(n) = &ilnn.nominal {
        println!("{}", n.describe());
    }
    if let Some(t) = &ilnn.task_law {
        println!("task law: {}", t.describe());
    }
    if let Some(m) = ilnn.margin {
        println!(
            "sample-rate margin: contraction {:.3}, pole radius {:.3}, T·|eig(G Ĝ⁺)| up to {:.3e}",
            m.contraction, m.pole_radius, m.input_gain
        );
    }
    if let Some(m) = ilnn.margin_along_path {
        println!(
            "along the reference (the slowest of {} postures): contraction {:.3}, pole radius {:.3}",
            ilnn_experiment::plumbing::LOOP_POSTURES,
            m.contraction,
            m.pole_radius
        );
    }
    if let Some(ns) = &ilnn.null_space {
        let list = |v: &[f64]| v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", ");
        println!(
            "null-space posture term for {} joints, from diag M(q_0): kp = [{}] N·m/rad, kd = [{}] N·m·s/rad",
            ns.kp.len(),
            list(&ns.kp),
            list(&ns.kd)
        );
    }
    if let Some(p) = ilnn.predicted_contraction {
        println!("predicted per-trial contraction over the motion's frequencies: {p:.3}");
    }
    if let Some(note) = ilnn.slower_above_band_note() {
        println!("{note}");
    }
    if let Some(note) = ilnn.dry_friction_note() {
        println!("{note}");
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
}
