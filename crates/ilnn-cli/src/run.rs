//! `ilnn run <experiment.toml> --out <dir>`: a MuJoCo arm learning to track.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::anyhow;
use ilnn_core::{ExperimentOptions, Ilnn, Plant, Progress, Schedule, TrialSummary, run_experiment};

use crate::Failure;
use crate::config::LoadedExperiment;
use crate::output::{OutDir, trace_csv, trials_csv};
use crate::summary::{Summary, SummaryContext};

/// Arguments of `ilnn run`.
pub struct RunArgs {
    /// Experiment file.
    pub experiment: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// Replace an existing folder.
    pub force: bool,
    /// Override `trials`.
    pub trials: Option<usize>,
    /// No table.
    pub quiet: bool,
    /// `key=value` overrides.
    pub set: Vec<String>,
}

/// Print the header of the per-trial table.
pub fn print_header() {
    println!(
        "{:>5} {:>7} {:>12} {:>12} {:>12} {:>8}",
        "trial", "horizon", "max|e| rad", "rms rad", "peak τ N·m", "sat %"
    );
}

/// Print one row of the per-trial table.
pub fn print_row(t: &TrialSummary) {
    let stop = t.stopped_at.map(|k| format!("  stopped at {k}")).unwrap_or_default();
    println!(
        "{:>5} {:>7} {:>12.4e} {:>12.4e} {:>12.3} {:>8.2}{stop}",
        t.trial,
        t.horizon,
        t.max_abs_error,
        t.rms_error,
        t.max_abs_torque,
        100.0 * t.saturated_fraction
    );
}

/// Run the experiment and write its outputs.
pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let mut le = LoadedExperiment::read_with(&args.experiment, &args.set)?;
    if let Some(n) = args.trials {
        le.exp.trials = n;
    }
    le.validate_top()?;
    let mut plant = le.plant()?;
    let dof = plant.input_dim();
    let reference = le.reference(plant.sample_period(), dof)?;
    let settings = le.exp.controller.validate(dof, dof).map_err(|e| anyhow!("{}: {e}", args.experiment.display()))?;
    let out = OutDir::create(&args.out, args.force)?;
    let mut ctrl = Ilnn::new(settings, &reference).map_err(|e| anyhow!("{}: {e}", args.experiment.display()))?;
    let mut x0 = vec![0.0; 2 * dof];
    reference.state_at(0, &mut x0);
    let opts = ExperimentOptions {
        trials: le.exp.trials,
        divergence_limit: le.exp.divergence_limit,
        traces: le.exp.output.traces,
    };
    let mut progress =
        Progress { next_trial: 0, schedule: Schedule::new(le.exp.segmental.clone(), reference.intervals()) };
    let joints: Vec<String> = plant.joints().iter().map(|j| j.name.clone()).collect();
    if !args.quiet {
        println!(
            "{}: {} joints ({}), {} samples of {} s, {} trials",
            le.path.display(),
            dof,
            joints.join(", "),
            reference.intervals(),
            reference.period,
            le.exp.trials
        );
        print_header();
    }
    let start = Instant::now();
    let log = run_experiment(&mut plant, &mut ctrl, &reference, &x0, &opts, &mut progress, |t, _, _| {
        if !args.quiet {
            print_row(&t.summary);
        }
        ControlFlow::Continue(())
    });
    let elapsed = start.elapsed().as_secs_f64();
    let ctx = SummaryContext {
        controller: "ilnn",
        model: le.exp.plant.model.clone(),
        experiment: args.experiment.display().to_string(),
        joints,
        samples: reference.intervals(),
        sample_period: reference.period,
        parameter_count: ilnn_core::Controller::parameter_count(&ctrl),
        segmental: progress.schedule.segmental.as_ref(),
        elapsed_seconds: elapsed,
    };
    let summary = Summary::new(ctx, log.trials.clone(), log.failure.as_ref());
    let write = || -> anyhow::Result<()> {
        out.write_json("summary.json", &summary)?;
        out.write("trials.csv", &trials_csv(&log.trials)?)?;
        for (i, (trial, trace)) in log.traces.iter().enumerate() {
            let name = if i == 0 && *trial == 0 { "trace_first.csv".to_string() } else { format!("trace_{trial}.csv") };
            let name = if i + 1 == log.traces.len() && i > 0 && opts.traces == ilnn_core::TraceSelect::FirstLast {
                "trace_last.csv".to_string()
            } else {
                name
            };
            out.write(&name, &trace_csv(trace)?)?;
        }
        if le.exp.output.save_state {
            out.write_json("state.json", ctrl.state())?;
        }
        out.write("experiment.toml", toml::to_string(&le.exp)?.as_bytes())?;
        let curve = crate::plot::Curve {
            label: "ilnn".into(),
            error: log.trials.iter().map(|t| (t.trial, t.max_abs_error)).collect(),
            horizon: log.trials.iter().map(|t| (t.trial, t.horizon)).collect(),
        };
        let title = format!("{}: max error per trial", le.path.display());
        crate::plot::learning_curves(
            &[curve],
            progress.schedule.segmental.is_some(),
            &title,
            &out.file("learning_curve.svg"),
        )?;
        Ok(())
    };
    write().map_err(Failure::Other)?;
    let dir = out.commit().map_err(Failure::Other)?;
    let fmt = |v: Option<usize>| v.map_or("never".to_string(), |i| i.to_string());
    println!(
        "final max error {} rad, peak {:.4e} rad, below 1e-4 from trial {}; {:.2} s ({:.0} ns/sample) -> {}",
        summary.final_max_abs_error.map_or("n/a".into(), |v| format!("{v:.4e}")),
        summary.peak_error,
        fmt(summary.first_trial_below["1e-4"]),
        elapsed,
        summary.seconds_per_sample * 1e9,
        dir.display()
    );
    if let Some(f) = &log.failure {
        return Err(Failure::Diverged(format!(
            "{}: {f}; outputs written to {}",
            args.experiment.display(),
            dir.display()
        )));
    }
    Ok(())
}
