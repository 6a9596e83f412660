//! The run folder's format: the name of every file an experiment writes, and the order they are written in.
//!
//! A run folder (`ilnn run`, [`crate::Experiment::run_saving`], [`crate::Outcome::write`]) holds:
//!
//! | file | format | written |
//! |---|---|---|
//! | [`EXPERIMENT`] | the experiment as run, every derived gain explicit (TOML) | before the first trial, and at the end |
//! | [`TRIALS`] | one row per trial ([`crate::plumbing::trials_csv`]) | appended as each trial ends |
//! | [`CHECKPOINT`], [`TIMING`] | what a resume needs, with its checksum ([`crate::plumbing::checkpoint_bytes`]); wall-clock figures | every `checkpoint_every` trials, and at the end |
//! | [`trace`] files | samples of kept trials ([`crate::plumbing::trace_csv`]) | at the end (`traces = "all"`: as each trial ends) |
//! | [`SUMMARY`], [`STATE`], [`MUJOCO_LOG`], the plots | the summary ([`crate::Summary`]), the learned state, MuJoCo's messages, SVG | at the end |
//! | [`REPORT`] | one self-contained page of all of it ([`crate::write_report`]; also beside a comparison's and a suite's table) | at the end, after the plots |
//!
//! At the end the files are written in one order ([`crate::plumbing::write_run`]: the outputs, the experiment, then the
//! checkpoint with its timing, so that a folder with a checkpoint has everything before it) into the
//! folder's temporary twin, which then replaces the folder ([`crate::plumbing::OutDir::commit`]). A comparison writes one such set per controller
//! under `<controller>/`, beside [`COMPARISON_CSV`], [`CONTROLLERS_CSV`], [`COMPARISON_SVG`] and its
//! [`EXPERIMENT`]; a sweep writes [`SWEEP_SPEC`], one run folder per point with its [`POINT`] record, and
//! [`SWEEP_CSV`]; a suite writes [`SUITE_SPEC`], one run folder per cell (`<arm>/<controller>/`) with its
//! [`CELL`] record, [`SUITE_CSV`] and [`SUITE_SVG`].

/// The experiment as run (TOML).
pub const EXPERIMENT: &str = "experiment.toml";
/// One row per trial (CSV).
pub const TRIALS: &str = "trials.csv";
/// What a resume needs (JSON with its checksum).
pub const CHECKPOINT: &str = "checkpoint.json";
/// Wall-clock figures (JSON; the only file that differs between two identical runs).
pub const TIMING: &str = "timing.json";
/// The summary (JSON).
pub const SUMMARY: &str = "summary.json";
/// The learned state (JSON; `output.save_state`).
pub const STATE: &str = "state.json";
/// MuJoCo's messages, when there are any.
pub const MUJOCO_LOG: &str = "mujoco.log";
/// The first kept trial's samples (`traces = "first_last"`).
pub const TRACE_FIRST: &str = "trace_first.csv";
/// The last kept trial's samples (`traces = "first_last"`).
pub const TRACE_LAST: &str = "trace_last.csv";
/// The maximum error per trial (SVG).
pub const LEARNING_CURVE: &str = "learning_curve.svg";
/// `q_d` and `q` over time (SVG).
pub const TRACKING_PLOT: &str = "tracking.svg";
/// The error over time (SVG).
pub const ERROR_PLOT: &str = "error.svg";
/// The input over time (SVG).
pub const TORQUE_PLOT: &str = "torque.svg";
/// The columns of [`SUITE_CSV`] that hold wall-clock figures: the only ones that differ between two runs of
/// the same suite ([`REPORT`] leaves them out, so that it is the same page every time).
pub const SUITE_WALL_CLOCK_COLUMNS: [&str; 2] = ["control_us_per_sample", "between_trial_ms"];
/// One self-contained page of the folder: summary, warnings, plots (HTML; [`crate::write_report`]).
pub const REPORT: &str = "report.html";
/// The tracked 2D path (SVG; task space on two axes).
pub const PATH_PLOT: &str = "path.svg";
/// A comparison's table, one row per controller and trial (CSV).
pub const COMPARISON_CSV: &str = "comparison.csv";
/// A comparison's table, one row per controller (CSV).
pub const CONTROLLERS_CSV: &str = "controllers.csv";
/// A comparison's learning curves (SVG).
pub const COMPARISON_SVG: &str = "comparison.svg";
/// A sweep's grid (JSON).
pub const SWEEP_SPEC: &str = "sweep.json";
/// A sweep's table, sorted by final error (CSV).
pub const SWEEP_CSV: &str = "sweep.csv";
/// A sweep point's record (JSON).
pub const POINT: &str = "point.json";
/// A suite's arms and cells (JSON).
pub const SUITE_SPEC: &str = "suite.json";
/// A suite's table, one row per cell (CSV).
pub const SUITE_CSV: &str = "suite.csv";
/// Every cell of a tuned suite (every point of every grid), with the columns of [`SUITE_CSV`].
pub const TUNE_CSV: &str = "tune.csv";
/// A suite's learning curves, one panel per arm (SVG).
pub const SUITE_SVG: &str = "suite.svg";
/// A suite cell's record (JSON).
pub const CELL: &str = "cell.json";

/// The samples of trial `trial` (`traces = "all"`, `"every:K"`).
pub fn trace(trial: usize) -> String {
    format!("trace_{trial}.csv")
}
