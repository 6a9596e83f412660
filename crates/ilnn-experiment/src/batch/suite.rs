//! Suites: every chosen controller on a list of experiment files ("arms"), each with its defaults, one
//! resumable run folder per cell (arm × controller), shardable over processes like a sweep, and the merged
//! table `suite.csv` and figure `suite.svg`.
//!
//! A suite folder holds `suite.json` (the arms and the cells) and one folder per arm holding one run folder
//! per controller, `<arm>/<controller>/`, which once it has ended holds `cell.json` with its status and
//! figures. Running the same suite again skips the cells that ended and resumes the others from their
//! checkpoints. `suite.csv` and `suite.svg` are made from the `cell.json` files alone.
//!
//! Fair footing: on one arm every controller runs the same file (sample period, torque limits, reference,
//! initial state, trials), and every baseline's feedback is derived from the same bandwidth as the ILNN's
//! ([`crate::Experiment::compare`]); a suite's `trials` overrides every file's, the same for all.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use crate::api::experiment::{Experiment, resume};
use crate::batch::spec_folder::{prepare_folder, read_spec};
use crate::batch::sweep::PointStatus;
use crate::batch::tune::{TunePoint, tune_edges, tune_grid, tune_overrides};
use crate::error::{ExperimentError, Result, input};
use crate::record::curve::Curve;
use crate::record::out_dir::write_atomic;
use crate::record::plot::{Panel, learning_curve_grid};
use crate::record::run_folder;
use crate::record::summary::Timing;
use crate::record::tracked::Tracked;
use crate::run::observer::Silent;
use crate::run::outcome::Outcome;

/// A suite file (`examples/suite.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// The experiment files, relative to the suite file's folder; each is an arm, named by its file stem.
    pub experiments: Vec<PathBuf>,
    /// The controllers, each run on every arm it fits (joint-space controllers skip task-space files).
    /// Default: every controller of the registry that fits each arm.
    #[serde(default)]
    pub controllers: Option<Vec<String>>,
    /// Trials of every cell, the same for every controller. Default: each experiment's own `trials`.
    #[serde(default)]
    pub trials: Option<usize>,
}

/// One arm of a suite.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SuiteArm {
    /// Its name: the experiment's file stem (`jaco`).
    pub name: String,
    /// The experiment file (absolute).
    pub experiment: PathBuf,
    /// `--set` overrides of the file, applied to every cell before a tuning point's (`ilnn compare --tune`
    /// with `--set`); none from a suite file.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
}

/// One cell of a suite: a controller on an arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuiteCell {
    /// The arm's index in [`SuiteSpec::arms`].
    pub arm: usize,
    /// The controller's name.
    pub controller: String,
    /// A point of the controller's tuning grid (`ilnn suite --tune`); `None`: its defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<TunePoint>,
}

/// `suite.json`: what a suite folder is a suite of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuiteSpec {
    /// The suite file (absolute: the same suite whatever the folder it is run from).
    pub suite: PathBuf,
    /// The arms, in the file's order.
    pub arms: Vec<SuiteArm>,
    /// The cells, arm by arm, controllers in order.
    pub cells: Vec<SuiteCell>,
    /// Trials of every cell, if overridden.
    pub trials: Option<usize>,
    /// Whether every controller is also run over its tuning grid ([`crate::tune_grid`]), and the suite's
    /// table gains a tuned row per controller and arm.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub tune: bool,
}

impl SuiteSpec {
    /// Read the suite file `path`: its arms (each experiment must load) and its cells; `trials` overrides the
    /// file's; `tune` adds every controller's tuning grid after its default cell.
    pub fn read(path: &Path, trials: Option<usize>, tune: bool) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| input!("cannot read `{}`: {e}", path.display()))?;
        let file: SuiteFile = toml::from_str(&text)
            .map_err(|e| input!("{}: {}", path.display(), e.message().lines().next().unwrap_or("not a suite file")))?;
        if file.experiments.is_empty() {
            return Err(input!("{}: `experiments` is empty; list the experiment files to run", path.display()));
        }
        let trials = trials.or(file.trials);
        if trials == Some(0) {
            return Err(input!("{}: `trials` must be at least 1", path.display()));
        }
        let path = &std::fs::canonicalize(path).map_err(|e| input!("cannot read `{}`: {e}", path.display()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let (mut arms, mut cells, mut names) = (Vec::new(), Vec::new(), BTreeSet::new());
        for (i, rel) in file.experiments.iter().enumerate() {
            let key = format!("{}: experiments[{i}] `{}`", path.display(), rel.display());
            let experiment = std::fs::canonicalize(base.join(rel)).map_err(|e| input!("{key}: cannot read it: {e}"))?;
            let name = experiment.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            if !names.insert(name.clone()) {
                return Err(input!("{key}: another arm is already named `{name}`; give each file its own name"));
            }
            let exp = Experiment::from_file(&experiment).map_err(|e| input!("{key}: {e}"))?;
            let fitting = exp.fitting_controllers();
            let chosen: Vec<String> = match &file.controllers {
                None => fitting.iter().map(|k| k.name().to_string()).collect(),
                Some(list) => {
                    for n in list {
                        exp.registry().parse(n).map_err(|e| input!("{}: controllers: {e}", path.display()))?;
                    }
                    list.iter().filter(|n| fitting.iter().any(|k| k.name() == n.as_str())).cloned().collect()
                }
            };
            if chosen.is_empty() {
                return Err(input!(
                    "{key}: none of the suite's controllers fits it (a task-space file needs one that tracks a task frame)"
                ));
            }
            push_cells(&mut cells, arms.len(), chosen, tune);
            arms.push(SuiteArm { name, experiment, overrides: Vec::new() });
        }
        Ok(Self { suite: path.to_path_buf(), arms, cells, trials, tune })
    }

    /// A suite of one experiment file with `overrides` (`ilnn compare --tune`): the arm `name`, the
    /// controllers `controllers` as given (one that does not fit the file, [`Experiment::fitting_controllers`],
    /// fails in its cells, as it does in `compare`).
    pub fn of_experiment(
        experiment: &Path,
        overrides: &[String],
        name: &str,
        controllers: &[String],
        trials: Option<usize>,
        tune: bool,
    ) -> Result<Self> {
        let experiment =
            std::fs::canonicalize(experiment).map_err(|e| input!("cannot read `{}`: {e}", experiment.display()))?;
        let mut cells = Vec::new();
        push_cells(&mut cells, 0, controllers.to_vec(), tune);
        let arm = SuiteArm { name: name.to_string(), experiment: experiment.clone(), overrides: overrides.to_vec() };
        Ok(Self { suite: experiment, arms: vec![arm], cells, trials, tune })
    }

    /// Every controller of the suite, in order of first appearance.
    pub fn controllers(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for c in &self.cells {
            if !out.contains(&c.controller.as_str()) {
                out.push(&c.controller);
            }
        }
        out
    }
}

/// The cells of controllers `chosen` on arm `arm`: each controller's defaults, then (`tune`) its grid.
fn push_cells(cells: &mut Vec<SuiteCell>, arm: usize, chosen: Vec<String>, tune: bool) {
    for controller in chosen {
        let grid = if tune { tune_grid(&controller) } else { Vec::new() };
        cells.push(SuiteCell { arm, controller: controller.clone(), tune: None });
        cells.extend(grid.into_iter().map(|p| SuiteCell { arm, controller: controller.clone(), tune: Some(p) }));
    }
}

/// `cell.json`: how a cell ended and what it measured (the same bytes whenever it is run, resumed or
/// sharded: the wall-clock figures stay in the cell's `timing.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// The arm's name.
    pub arm: String,
    /// The controller's name.
    pub controller: String,
    /// How it ended.
    pub status: PointStatus,
    /// The unit of its errors (`rad`, `m`, `m/rad`).
    pub unit: String,
    /// Trials run.
    pub trials_run: usize,
    /// First whole-trajectory trial below 1e-3 (in `unit`).
    pub first_trial_below_1e3: Option<usize>,
    /// First whole-trajectory trial below 1e-4.
    pub first_trial_below_1e4: Option<usize>,
    /// `max_abs_error` of the last whole-trajectory trial.
    pub final_error: Option<f64>,
    /// The largest commanded torque over every trial, N·m.
    pub peak_torque: Option<f64>,
    /// `max_abs_error` of every trial (the learning curve).
    pub errors: Vec<f64>,
    /// Why it failed or diverged.
    pub message: Option<String>,
    /// The tuning point it ran (`omega=0.5,ratio=2`); `None`: the controller's defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<String>,
    /// The `--set` overrides of its tuning point, as run (`baselines.pd.kp=[100.0]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub settings: Vec<String>,
}

impl CellRecord {
    fn without_run(arm: &str, controller: &str, status: PointStatus, message: Option<String>) -> Self {
        Self {
            arm: arm.to_string(),
            controller: controller.to_string(),
            status,
            unit: String::new(),
            trials_run: 0,
            first_trial_below_1e3: None,
            first_trial_below_1e4: None,
            final_error: None,
            peak_torque: None,
            errors: Vec::new(),
            message,
            tune: None,
            settings: Vec::new(),
        }
    }

    fn of(arm: &str, controller: &str, o: &Outcome) -> Result<Self> {
        let s = o.summary();
        let status = if o.interrupted() {
            PointStatus::Interrupted
        } else if s.diverged {
            PointStatus::Diverged
        } else {
            PointStatus::Ok
        };
        Ok(Self {
            unit: s.run.unit.to_string(),
            trials_run: s.trials_run,
            first_trial_below_1e3: s.first_trial_below.get("1e-3").copied().flatten(),
            first_trial_below_1e4: s.first_trial_below.get("1e-4").copied().flatten(),
            final_error: s.final_max_abs_error,
            peak_torque: Some(s.peak_torque),
            errors: o.errors()?,
            ..Self::without_run(arm, controller, status, s.failure.as_ref().map(|f| f.message.clone()))
        })
    }
}

/// The columns of `suite.csv`.
pub const SUITE_COLUMNS: [&str; 15] = [
    "arm",
    "controller",
    "row",
    "setting",
    "edge",
    "status",
    "unit",
    "trials",
    "trials_to_1e-3",
    "trials_to_1e-4",
    "final_error",
    "peak_torque",
    run_folder::SUITE_WALL_CLOCK_COLUMNS[0],
    run_folder::SUITE_WALL_CLOCK_COLUMNS[1],
    "message",
];

/// A suite in its folder.
#[derive(Debug, Clone)]
pub struct Suite {
    spec: SuiteSpec,
    out: PathBuf,
    stop: Option<&'static AtomicBool>,
}

impl Suite {
    /// Open or start the suite `spec` in `out` (a folder of the same suite continues; another needs `force`).
    pub fn prepare(spec: SuiteSpec, out: &Path, force: bool) -> Result<Self> {
        prepare_folder(out, run_folder::SUITE_SPEC, &spec, force, "suite")?;
        Ok(Self { spec, out: out.to_path_buf(), stop: None })
    }

    /// Open the suite in `out` as `suite.json` describes it (for `--collect`).
    pub fn open(out: &Path) -> Result<Self> {
        let path = out.join(run_folder::SUITE_SPEC);
        let spec = read_spec(&path)
            .ok_or_else(|| input!(Folder; "cannot read `{}`; is it a suite folder?", path.display()))?;
        Ok(Self { spec, out: out.to_path_buf(), stop: None })
    }

    /// Stop every running cell at its next sample once `flag` is set (the trial under way discarded).
    pub fn stop_on(mut self, flag: &'static AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// What it runs.
    pub fn spec(&self) -> &SuiteSpec {
        &self.spec
    }

    fn cell_dir(&self, cell: usize) -> PathBuf {
        let c = &self.spec.cells[cell];
        let name = match &c.tune {
            Some(p) => format!("{}@{}", c.controller, p.label()),
            None => c.controller.clone(),
        };
        self.out.join(&self.spec.arms[c.arm].name).join(name)
    }

    /// Run cell `cell`: skipped if it has ended, resumed from its checkpoint if it has one, else run afresh.
    /// Bad settings make it `failed`; only an error writing its files is an error.
    pub fn run_cell(&self, cell: usize) -> Result<CellRecord> {
        let c = &self.spec.cells[cell];
        let arm = &self.spec.arms[c.arm];
        let dir = self.cell_dir(cell);
        let record_path = dir.join(run_folder::CELL);
        if let Some(r) = read_spec::<CellRecord>(&record_path) {
            return Ok(r);
        }
        if self.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            return Ok(CellRecord::without_run(&arm.name, &c.controller, PointStatus::Interrupted, None));
        }
        let settings = match &c.tune {
            Some(p) => Experiment::from_file_with(&arm.experiment, &arm.overrides)
                .and_then(|e| tune_overrides(&e, &c.controller, p)),
            None => Ok(Vec::new()),
        };
        let ran = match &settings {
            Err(e) => Err(input!("{e}")),
            Ok(_) if dir.join(run_folder::CHECKPOINT).is_file() => {
                resume(&dir, self.spec.trials, &mut Silent, self.stop)
            }
            Ok(tuned) => self.fresh(arm, &c.controller, &[arm.overrides.clone(), tuned.clone()].concat(), &dir),
        };
        let mut record = match ran {
            Ok(o) => CellRecord::of(&arm.name, &c.controller, &o)?,
            Err(ExperimentError::Input(msg)) => {
                CellRecord::without_run(&arm.name, &c.controller, PointStatus::Failed, Some(msg.to_string()))
            }
            Err(e) => return Err(e),
        };
        record.tune = c.tune.as_ref().map(TunePoint::label);
        record.settings = settings.unwrap_or_default();
        if record.status != PointStatus::Interrupted {
            write_atomic(&record_path, &serde_json::to_vec_pretty(&record)?)?;
        }
        Ok(record)
    }

    fn fresh(&self, arm: &SuiteArm, controller: &str, overrides: &[String], dir: &Path) -> Result<Outcome> {
        let mut e = Experiment::from_file_with(&arm.experiment, overrides)?;
        if let Some(n) = self.spec.trials {
            e = e.with_trials(n);
        }
        if let Some(flag) = self.stop {
            e = e.stop_on(flag);
        }
        let kind = e.registry().parse(controller).map_err(|m| input!("{}: {m}", arm.experiment.display()))?;
        e.run_controller_saving(kind, dir, true, &mut Silent)
    }

    /// Every cell's record, in the spec's order; `Err` names the cells that have not ended.
    pub fn records(&self) -> Result<Vec<CellRecord>> {
        let (mut out, mut missing) = (Vec::new(), Vec::new());
        for cell in 0..self.spec.cells.len() {
            match read_spec::<CellRecord>(&self.cell_dir(cell).join(run_folder::CELL)) {
                Some(r) => out.push(r),
                None => missing.push(self.cell_dir(cell).strip_prefix(&self.out).unwrap_or(Path::new("")).to_owned()),
            }
        }
        if !missing.is_empty() {
            let names: Vec<String> = missing.iter().map(|p| p.display().to_string()).collect();
            return Err(input!(
                "{} of {} cells of `{}` have not ended: {}; run the suite (or its shards) again",
                missing.len(),
                self.spec.cells.len(),
                self.out.display(),
                names.join(", ")
            ));
        }
        Ok(out)
    }

    /// Cell `cell`'s wall-clock figures (its `timing.json`), if it ran.
    pub fn timing(&self, cell: usize) -> Option<Timing> {
        read_spec(&self.cell_dir(cell).join(run_folder::TIMING))
    }

    /// For each cell of a controller's defaults (in the spec's order), the cell of the same controller on the
    /// same arm with the lowest final error among those that ended ok: the tuned row's. Itself unless a point
    /// of its grid ends lower (ties keep the defaults, then the grid's order); without `--tune`, itself.
    pub fn tuned_choices(&self, records: &[CellRecord]) -> Vec<(usize, usize)> {
        let cells = &self.spec.cells;
        let lower = |a: &CellRecord, b: &CellRecord| match (a.status, a.final_error, b.status, b.final_error) {
            (PointStatus::Ok, Some(x), PointStatus::Ok, Some(y)) => x < y,
            (PointStatus::Ok, Some(_), _, _) => true,
            _ => false,
        };
        let mut out = Vec::new();
        for (i, c) in cells.iter().enumerate().filter(|(_, c)| c.tune.is_none()) {
            let mut best = i;
            for (j, d) in cells.iter().enumerate() {
                if d.arm == c.arm
                    && d.controller == c.controller
                    && d.tune.is_some()
                    && lower(&records[j], &records[best])
                {
                    best = j;
                }
            }
            out.push((i, best));
        }
        out
    }

    /// `suite.csv`: one row per controller and arm with its defaults (`row` = `defaults`), and in a tuned
    /// suite after each its tuned row (`tuned`: the cell [`Suite::tuned_choices`] picks, its `setting` the
    /// grid point or `defaults`) ([`SUITE_COLUMNS`]), in the spec's order; `records` are those of
    /// [`Suite::records`]. Two figures are wall clock (machine-dependent), from each cell's `timing.json`;
    /// every other column is the same whenever the suite is run.
    pub fn csv(&self, records: &[CellRecord]) -> Result<Vec<u8>> {
        let mut rows = Vec::new();
        for (i, best) in self.tuned_choices(records) {
            rows.push(("defaults", i));
            if self.spec.tune {
                rows.push(("tuned", best));
            }
        }
        self.csv_of(records, &rows)
    }

    /// `tune.csv`: every cell, each point of every grid (`row` = `grid`, and `defaults` for the defaults).
    pub fn tune_csv(&self, records: &[CellRecord]) -> Result<Vec<u8>> {
        let rows: Vec<(&str, usize)> = self
            .spec
            .cells
            .iter()
            .enumerate()
            .map(|(i, c)| (if c.tune.is_some() { "grid" } else { "defaults" }, i))
            .collect();
        self.csv_of(records, &rows)
    }

    /// The rows `(row, cell)` of `records` with [`SUITE_COLUMNS`].
    fn csv_of(&self, records: &[CellRecord], rows: &[(&str, usize)]) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(SUITE_COLUMNS)?;
        let num = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        let count = |v: Option<usize>| v.map_or(String::new(), |v| v.to_string());
        for &(row, cell) in rows {
            let r = &records[cell];
            let timing = self.timing(cell).filter(|_| r.status != PointStatus::Failed);
            let setting = match &r.tune {
                Some(label) => format!("{label} ({})", r.settings.join("; ")),
                None => "defaults".to_string(),
            };
            w.write_record([
                r.arm.clone(),
                r.controller.clone(),
                row.to_string(),
                setting,
                r.tune.as_deref().map_or(Vec::new(), |l| tune_edges(&r.controller, l)).join(" "),
                serde_json::to_value(r.status)?.as_str().unwrap_or_default().to_string(),
                r.unit.clone(),
                r.trials_run.to_string(),
                count(r.first_trial_below_1e3),
                count(r.first_trial_below_1e4),
                num(r.final_error),
                num(r.peak_torque),
                num(timing.map(|t| t.control_seconds_per_sample * 1e6)),
                num(timing.map(|t| t.between_trial_seconds * 1e3)),
                r.message.clone().unwrap_or_default(),
            ])?;
        }
        Ok(w.into_inner()?)
    }

    /// Write `suite.csv` and `suite.svg` (one panel per arm, every controller's learning curve on it, each
    /// controller in one colour throughout) from every cell's record (all must have ended); returns the
    /// records.
    pub fn write_outputs(&self) -> Result<Vec<CellRecord>> {
        let records = self.records()?;
        write_atomic(&self.out.join(run_folder::SUITE_CSV), &self.csv(&records)?)?;
        if self.spec.tune {
            write_atomic(&self.out.join(run_folder::TUNE_CSV), &self.tune_csv(&records)?)?;
        }
        let controllers = self.spec.controllers();
        let panels: Vec<Panel> = self
            .spec
            .arms
            .iter()
            .map(|arm| Panel {
                title: arm.name.clone(),
                curves: records
                    .iter()
                    .filter(|r| r.arm == arm.name && r.tune.is_none() && !r.errors.is_empty())
                    .map(|r| {
                        let colour = controllers.iter().position(|c| *c == r.controller).unwrap_or(0);
                        (colour, curve_of(r))
                    })
                    .collect(),
            })
            .collect();
        let tmp = self.out.join(format!(".{}.tmp-{}", run_folder::SUITE_SVG, std::process::id()));
        learning_curve_grid(&panels, &tmp)?;
        std::fs::rename(&tmp, self.out.join(run_folder::SUITE_SVG))?;
        crate::record::report::write_report(&self.out)?;
        Ok(records)
    }
}

fn curve_of(r: &CellRecord) -> Curve {
    let tracked = match r.unit.as_str() {
        "m" => Tracked::Task,
        "m/rad" => Tracked::Pose,
        _ => Tracked::Joints,
    };
    Curve {
        label: r.controller.clone(),
        error: r.errors.iter().copied().enumerate().collect(),
        horizon: Vec::new(),
        tracked,
    }
}
