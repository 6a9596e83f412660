//! The files of a run folder: `summary.json`, `trials.csv`, traces, the learned state, plots.

use ilnn_core::{Trace, TraceSelect, TrialSummary};

use crate::execute::Executed;
use crate::loaded::LoadedExperiment;
use serde::Serialize;

use crate::error::Result;
use crate::out_dir::OutDir;
use crate::tracked::Tracked;

/// One row of `trials.csv`.
#[derive(Debug, Serialize)]
pub struct TrialRow {
    trial: usize,
    horizon: usize,
    completed: bool,
    stopped_at: Option<usize>,
    max_abs_error: f64,
    rms_error: f64,
    max_abs_torque: f64,
    saturated_fraction: f64,
}

impl From<&TrialSummary> for TrialRow {
    fn from(t: &TrialSummary) -> Self {
        Self {
            trial: t.trial,
            horizon: t.horizon,
            completed: t.completed,
            stopped_at: t.stopped_at,
            max_abs_error: t.max_abs_error,
            rms_error: t.rms_error,
            max_abs_torque: t.max_abs_torque,
            saturated_fraction: t.saturated_fraction,
        }
    }
}

/// `trials.csv` content.
pub fn trials_csv(trials: &[TrialSummary]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for t in trials {
        w.serialize(TrialRow::from(t))?;
    }
    Ok(w.into_inner()?)
}

/// A trace as CSV: `t, q_des0.., q0.., qd_des0.., qd0.., u0.., state0..` in joint space and
/// `t, p_des0.., p0.., pd_des0.., pd0.., u0.., state0..` in task space ([`Tracked::symbol`]; `state*`: the
/// state after the tracked `[p; ṗ]`, i.e. the joints `[q; q̇]` of a task-space plant) per sample (the last
/// sample has no `u`).
pub fn trace_csv(trace: &Trace, tracked: Tracked) -> Result<Vec<u8>> {
    let (dof, m, s) = (trace.dof, trace.m, tracked.symbol());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["t".to_string()];
    header.extend((0..dof).map(|j| format!("{s}_des{j}")));
    header.extend((0..dof).map(|j| format!("{s}{j}")));
    header.extend((0..dof).map(|j| format!("{s}d_des{j}")));
    header.extend((0..dof).map(|j| format!("{s}d{j}")));
    header.extend((0..m).map(|j| format!("u{j}")));
    header.extend((0..trace.extra_dim).map(|j| format!("state{j}")));
    w.write_record(&header)?;
    for k in 0..trace.samples() {
        let mut row = vec![format!("{}", k as f64 * trace.period)];
        row.extend(trace.q_des[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        row.extend(trace.q[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        row.extend(trace.qd_des[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        row.extend(trace.qd[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        if (k + 1) * m <= trace.u.len() {
            row.extend(trace.u[k * m..(k + 1) * m].iter().map(|v| v.to_string()));
        } else {
            row.extend((0..m).map(|_| String::new()));
        }
        let e = trace.extra_dim;
        row.extend(trace.extra[k * e..(k + 1) * e].iter().map(|v| v.to_string()));
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}

/// Write one controller's files under `prefix` (`""` or `"<controller>/"`) of `out`.
pub fn write_outputs(out: &OutDir, prefix: &str, le: &LoadedExperiment, ex: &Executed) -> Result<()> {
    let log = &ex.log;
    out.write_json(&format!("{prefix}summary.json"), &ex.summary)?;
    out.write(&format!("{prefix}trials.csv"), &trials_csv(&log.trials)?)?;
    if !ex.mujoco_log.is_empty() {
        out.write(&format!("{prefix}mujoco.log"), (ex.mujoco_log.join("\n") + "\n").as_bytes())?;
    }
    let n = log.traces.len();
    for (i, (trial, trace)) in log.traces.iter().enumerate() {
        let name = match le.exp.output.traces {
            TraceSelect::FirstLast if i == 0 && *trial == 0 => "trace_first.csv".to_string(),
            TraceSelect::FirstLast if i + 1 == n => "trace_last.csv".to_string(),
            _ => format!("trace_{trial}.csv"),
        };
        out.write(&format!("{prefix}{name}"), &trace_csv(trace, le.tracked())?)?;
    }
    if le.exp.output.save_state
        && let Some(state) = &ex.state
    {
        out.write_json(&format!("{prefix}state.json"), state)?;
    }
    let curve = crate::plot::Curve {
        label: ex.summary.run.controller.clone(),
        error: log.trials.iter().map(|t| (t.trial, t.max_abs_error)).collect(),
        horizon: log.trials.iter().map(|t| (t.trial, t.horizon)).collect(),
        tracked: le.tracked(),
    };
    let title = format!("{} [{}]: max error per trial", le.path.display(), ex.summary.run.controller);
    let with_horizon = ex.summary.segmental.is_some();
    crate::plot::learning_curves(&[curve], with_horizon, &title, &out.file(&format!("{prefix}learning_curve.svg")))?;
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
    crate::plot::trace_plots(&shown, &title, le.tracked(), |f| out.file(&format!("{prefix}{f}")))?;
    if let Some(task) = &le.exp.task
        && task.axes.len() == 2
    {
        let axes = [task.axes[0].as_str(), task.axes[1].as_str()];
        crate::plot::path_plot(&shown, &title, axes, &out.file(&format!("{prefix}path.svg")))?;
    }
    Ok(())
}
