//! The files of a run folder ([`crate::record::run_folder`]): `summary.json`, `trials.csv`, traces, the learned
//! state, plots; and the whole set at the end of a run, in its order.

use ilnn_core::{Trace, TraceSelect};

use crate::config::loaded::LoadedExperiment;
use crate::error::{Result, input};
use crate::record::curve::{Curve, CurveBuilder};
use crate::record::journal::{for_each_trial, trials_csv};
use crate::record::out_dir::OutDir;
use crate::record::run_folder as names;
use crate::record::trace_csv::trace_csv;
use crate::run::execute::Executed;

/// Write one controller's files under `prefix` (`""` or `"<controller>/"`) of `out`.
pub fn write_outputs(out: &OutDir, prefix: &str, le: &LoadedExperiment, ex: &Executed) -> Result<()> {
    let log = &ex.log;
    out.write_json(&format!("{prefix}{}", names::SUMMARY), &ex.summary)?;
    // A saving run's trials are already in its `trials.csv`, appended as they ran.
    let trials = format!("{prefix}{}", names::TRIALS);
    match &ex.journal {
        Some(journal) if *journal == out.file(&trials) => {}
        Some(journal) => {
            let bytes =
                std::fs::read(journal).map_err(|e| input!(Folder; "cannot read `{}`: {e}", journal.display()))?;
            out.write(&trials, &bytes)?
        }
        None => out.write(&trials, &trials_csv(&log.trials)?)?,
    }
    if !ex.mujoco_log.is_empty() {
        out.write(&format!("{prefix}{}", names::MUJOCO_LOG), (ex.mujoco_log.join("\n") + "\n").as_bytes())?;
    }
    let n = log.traces.len();
    for (i, (trial, trace)) in log.traces.iter().enumerate() {
        let name = match le.exp.output.traces {
            TraceSelect::FirstLast if i == 0 && *trial == 0 => names::TRACE_FIRST.to_string(),
            TraceSelect::FirstLast if i + 1 == n => names::TRACE_LAST.to_string(),
            _ => names::trace(*trial),
        };
        out.write(&format!("{prefix}{name}"), &trace_csv(trace, le.tracked())?)?;
    }
    if le.exp.output.save_state
        && let Some(state) = &ex.state
    {
        out.write_json(&format!("{prefix}{}", names::STATE), state)?;
    }
    let curve = learning_curve(ex, le)?;
    let title = format!("{} [{}]: max error per trial", le.path.display(), ex.summary.run.controller);
    let with_horizon = ex.summary.segmental.is_some();
    crate::record::plot::learning_curves(
        &[curve],
        with_horizon,
        &title,
        &out.file(&format!("{prefix}{}", names::LEARNING_CURVE)),
    )?;
    // Tracking, error and torque over time for the first and the last kept trial.
    let mut shown: Vec<(String, &Trace)> = Vec::new();
    if let Some((i, t)) = log.traces.first() {
        shown.push((format!("trial {i}"), t));
    }
    if let Some((i, t)) = log.traces.last().filter(|_| log.traces.len() > 1) {
        shown.push((format!("trial {i}"), t));
    }
    let name = le.path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let title = format!("{name} [{}]", ex.summary.run.controller);
    crate::record::plot::trace_plots(&shown, &title, le.tracked(), |f| out.file(&format!("{prefix}{f}")))?;
    if let Some(task) = &le.exp.task
        && task.axes.len() == 2
    {
        let axes = [task.axes[0].as_str(), task.axes[1].as_str()];
        crate::record::plot::path_plot(&shown, &title, axes, &out.file(&format!("{prefix}{}", names::PATH_PLOT)))?;
    }
    Ok(())
}

/// Write the whole run folder at the end of a run, in its one order: the outputs, the experiment as run,
/// then `checkpoint` (with its timing).
pub fn write_run(
    out: &OutDir,
    le: &LoadedExperiment,
    ex: &Executed,
    checkpoint: &crate::record::checkpoint::Checkpoint,
) -> Result<()> {
    write_outputs(out, "", le, ex)?;
    crate::record::report::write_report(&out.file(""))?;
    out.write(names::EXPERIMENT, toml::to_string(&le.exp)?.as_bytes())?;
    crate::record::checkpoint::write_checkpoint(out, checkpoint, &ex.timing)
}

/// The learning curve of a run: from its trials in memory, or read back from its `trials.csv` in bounded
/// memory.
fn learning_curve(ex: &Executed, le: &LoadedExperiment) -> Result<Curve> {
    let mut b = CurveBuilder::new(ex.summary.run.controller.clone(), le.tracked(), ex.summary.trials_run);
    match &ex.journal {
        Some(path) => {
            for_each_trial(path, |t| b.push(t.trial, t.max_abs_error, t.horizon))?;
        }
        None => ex.log.trials.iter().for_each(|t| b.push(t.trial, t.max_abs_error, t.horizon)),
    }
    Ok(b.finish())
}
