//! Sweeps: a grid of settings, each point an atomic, resumable run folder, shardable over processes and
//! machines (Slurm job arrays, Kubernetes Indexed Jobs), and the merged table `sweep.csv`.
//!
//! A sweep folder holds `sweep.json` (the experiment and the axes) and one folder per point, `p000`, `p001`,
//! ... Each point is an `ilnn run` folder (resumable from its first checkpoint on) and, once it has ended,
//! `point.json` with its status and figures. Running the same sweep again skips the points that ended and
//! resumes the others from their checkpoints. `sweep.csv` is made from the `point.json` files alone, so a
//! sweep run in one process and one run in shards give the same bytes.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use crate::api::experiment::{Experiment, resume};
use crate::batch::spec_folder::prepare_folder;
use crate::error::{ExperimentError, Result, input};
use crate::record::out_dir::write_atomic;
use crate::record::run_folder;
use crate::run::observer::Silent;
use crate::run::outcome::Outcome;

/// Split `v1,v2,...` at the commas that are not inside brackets, braces or quotes.
///
/// ```
/// use ilnn_experiment::plumbing::split_values;
/// assert_eq!(split_values("[1,2],[3]"), ["[1,2]", "[3]"]);
/// ```
pub fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, false);
    for c in s.chars() {
        match c {
            '"' => quote = !quote,
            '[' | '{' if !quote => depth += 1,
            ']' | '}' if !quote => depth -= 1,
            ',' if !quote && depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur);
    out.into_iter().map(|v| v.trim().to_string()).collect()
}

/// The grid of a sweep: the swept keys and every combination of their values (the last key varies fastest).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Grid {
    /// The swept keys (`controller.gamma`).
    pub keys: Vec<String>,
    /// Each point's values, one per key, as TOML text.
    pub points: Vec<Vec<String>>,
}

impl Grid {
    /// The grid of `key=v1,v2,...` axes.
    pub fn parse(axes: &[String]) -> Result<Self> {
        if axes.is_empty() {
            return Err(input!("give at least one axis: --set key=v1,v2,..."));
        }
        let mut keys = Vec::new();
        let mut points: Vec<Vec<String>> = vec![vec![]];
        for axis in axes {
            let (key, values) = axis.split_once('=').ok_or_else(|| input!("--set {axis}: expected key=v1,v2,..."))?;
            let values = split_values(values);
            if values.iter().any(String::is_empty) {
                return Err(input!("--set {axis}: an empty value"));
            }
            keys.push(key.trim().to_string());
            points = points
                .into_iter()
                .flat_map(|p| values.iter().map(move |v| [p.clone(), vec![v.clone()]].concat()))
                .collect();
        }
        Ok(Self { keys, points })
    }

    /// Point `point`'s settings as `key=value` overrides.
    pub fn assignments(&self, point: usize) -> Vec<String> {
        self.keys.iter().zip(&self.points[point]).map(|(k, v)| format!("{k}={v}")).collect()
    }

    /// Point `point`'s folder name.
    pub fn name(point: usize) -> String {
        format!("p{point:03}")
    }
}

/// The points of shard `index` of `count` (0-based): every `count`-th point from `index`, a deterministic
/// split whatever the number of points.
///
/// ```
/// assert_eq!(ilnn_experiment::plumbing::shard_points(10, 1, 4), [1, 5, 9]);
/// ```
pub fn shard_points(points: usize, index: usize, count: usize) -> Vec<usize> {
    (0..points).filter(|p| p % count.max(1) == index).collect()
}

/// How a point ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointStatus {
    /// Every trial ran.
    Ok,
    /// The experiment diverged (trial and sample in its summary).
    Diverged,
    /// Its settings are bad input; nothing ran.
    Failed,
    /// A stop (SIGINT, SIGTERM) ended it early; its checkpoint resumes it when the sweep runs again.
    Interrupted,
}

/// `point.json`: a point's settings, status and figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// Its folder name.
    pub point: String,
    /// Its value of each swept key.
    pub values: Vec<String>,
    /// How it ended.
    pub status: PointStatus,
    /// `final_max_abs_error` (whole-trajectory trials), rad.
    pub final_max_abs_error: Option<f64>,
    /// `peak_error`, rad.
    pub peak_error: Option<f64>,
    /// First whole-trajectory trial below 1e-4 rad.
    pub first_trial_below_1e4: Option<usize>,
    /// The sample-rate margin's contraction, where it applies.
    pub contraction: Option<f64>,
    /// Why it failed or diverged.
    pub message: Option<String>,
}

/// `sweep.json`: what a sweep folder is a sweep of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// The experiment file, as given.
    pub experiment: PathBuf,
    /// The grid.
    pub grid: Grid,
    /// Trials of every point, if overridden.
    pub trials: Option<usize>,
    /// Whether given gains that break the margin run anyway.
    pub allow_unstable: bool,
}

/// A sweep in its folder.
#[derive(Debug, Clone)]
pub struct Sweep {
    spec: SweepSpec,
    out: PathBuf,
    stop: Option<&'static AtomicBool>,
}

impl Sweep {
    /// Open or start the sweep `spec` in `out`: a new folder gets `sweep.json`; a folder of the same sweep is
    /// continued (finished points are kept); a folder of another sweep, or any other non-empty folder, needs
    /// `force`, which empties it.
    pub fn prepare(spec: SweepSpec, out: &Path, force: bool) -> Result<Self> {
        prepare_folder(out, run_folder::SWEEP_SPEC, &spec, force, "sweep")?;
        Ok(Self { spec, out: out.to_path_buf(), stop: None })
    }

    /// Open the sweep in `out` as `sweep.json` describes it (for `--collect`).
    pub fn open(out: &Path) -> Result<Self> {
        let path = out.join(run_folder::SWEEP_SPEC);
        let bytes = std::fs::read(&path)
            .map_err(|e| input!(Folder; "cannot read `{}`: {e}; is it a sweep folder?", path.display()))?;
        let spec =
            serde_json::from_slice(&bytes).map_err(|e| input!(Folder; "`{}` is not a sweep: {e}", path.display()))?;
        Ok(Self { spec, out: out.to_path_buf(), stop: None })
    }

    /// Stop every running point at its next sample once `flag` is set (the trial under way discarded).
    pub fn stop_on(mut self, flag: &'static AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// What it sweeps.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// Run point `point`: skipped if it has ended, resumed from its checkpoint if it has one, else run afresh.
    /// Bad settings make it `failed`; only an error writing its files is an error.
    pub fn run_point(&self, point: usize) -> Result<PointRecord> {
        let name = Grid::name(point);
        let dir = self.out.join(&name);
        let record_path = dir.join(run_folder::POINT);
        if let Some(r) = std::fs::read(&record_path).ok().and_then(|b| serde_json::from_slice::<PointRecord>(&b).ok()) {
            return Ok(r);
        }
        let values = self.spec.grid.points[point].clone();
        if self.stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::SeqCst)) {
            // Stopped before it began: nothing to save, it runs when the sweep runs again.
            return Ok(PointRecord {
                point: name,
                values,
                status: PointStatus::Interrupted,
                final_max_abs_error: None,
                peak_error: None,
                first_trial_below_1e4: None,
                contraction: None,
                message: None,
            });
        }
        let ran = if dir.join(run_folder::CHECKPOINT).is_file() {
            resume(&dir, self.spec.trials, &mut Silent, self.stop)
        } else {
            self.experiment(point).and_then(|e| e.run_saving(&dir, true, &mut Silent))
        };
        let record = match ran {
            Ok(o) => record_of(name, values, &o),
            Err(ExperimentError::Input(msg)) => PointRecord {
                point: name,
                values,
                status: PointStatus::Failed,
                final_max_abs_error: None,
                peak_error: None,
                first_trial_below_1e4: None,
                contraction: None,
                message: Some(msg.to_string()),
            },
            Err(e) => return Err(e),
        };
        if record.status != PointStatus::Interrupted {
            write_atomic(&record_path, &serde_json::to_vec_pretty(&record)?)?;
        }
        Ok(record)
    }

    /// Point `point`'s experiment.
    fn experiment(&self, point: usize) -> Result<Experiment> {
        let mut e = Experiment::from_file_with(&self.spec.experiment, &self.spec.grid.assignments(point))?
            .allow_unstable(self.spec.allow_unstable);
        if let Some(n) = self.spec.trials {
            e = e.with_trials(n);
        }
        if let Some(flag) = self.stop {
            e = e.stop_on(flag);
        }
        Ok(e)
    }

    /// Every point's record, in grid order; `Err` names the points that have not ended.
    pub fn records(&self) -> Result<Vec<PointRecord>> {
        let mut out = Vec::new();
        let mut missing = Vec::new();
        for point in 0..self.spec.grid.points.len() {
            let p = self.out.join(Grid::name(point)).join(run_folder::POINT);
            match std::fs::read(&p).ok().and_then(|b| serde_json::from_slice::<PointRecord>(&b).ok()) {
                Some(r) => out.push(r),
                None => missing.push(Grid::name(point)),
            }
        }
        if !missing.is_empty() {
            return Err(input!(
                "{} of {} points of `{}` have not ended: {}; run the sweep (or its shards) again",
                missing.len(),
                self.spec.grid.points.len(),
                self.out.display(),
                missing.join(", ")
            ));
        }
        Ok(out)
    }

    /// `sweep.csv`: one row per point, sorted by final error (points that did not end well last, by name);
    /// one column per swept key, then the status and the figures.
    pub fn csv(&self, records: &[PointRecord]) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["point".to_string()];
        header.extend(self.spec.grid.keys.iter().cloned());
        header.extend(
            ["status", "final_max_abs_error", "peak_error", "first_trial_below_1e-4", "contraction", "message"]
                .map(String::from),
        );
        w.write_record(&header)?;
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        for r in sorted(records) {
            let mut row = vec![r.point.clone()];
            row.extend(r.values.iter().cloned());
            row.extend([
                serde_json::to_value(r.status)?.as_str().unwrap_or_default().to_string(),
                opt(r.final_max_abs_error),
                opt(r.peak_error),
                r.first_trial_below_1e4.map_or(String::new(), |v| v.to_string()),
                opt(r.contraction),
                r.message.clone().unwrap_or_default(),
            ]);
            w.write_record(&row)?;
        }
        Ok(w.into_inner()?)
    }

    /// Write `sweep.csv` from every point's record (all must have ended).
    pub fn write_csv(&self) -> Result<PathBuf> {
        let records = self.records()?;
        write_atomic(&self.out.join(run_folder::SWEEP_CSV), &self.csv(&records)?)?;
        Ok(self.out.join(run_folder::SWEEP_CSV))
    }
}

/// Records sorted by final error, those without one (failed, diverged, interrupted) last; ties by name.
pub fn sorted(records: &[PointRecord]) -> Vec<&PointRecord> {
    let key = |r: &PointRecord| match (r.status, r.final_max_abs_error) {
        (PointStatus::Ok, Some(e)) => e,
        _ => f64::INFINITY,
    };
    let mut v: Vec<&PointRecord> = records.iter().collect();
    v.sort_by(|a, b| key(a).total_cmp(&key(b)).then_with(|| a.point.cmp(&b.point)));
    v
}

fn record_of(point: String, values: Vec<String>, o: &Outcome) -> PointRecord {
    let s = o.summary();
    let status = if o.interrupted() {
        PointStatus::Interrupted
    } else if s.diverged {
        PointStatus::Diverged
    } else {
        PointStatus::Ok
    };
    PointRecord {
        point,
        values,
        status,
        final_max_abs_error: s.final_max_abs_error,
        peak_error: Some(s.peak_error),
        first_trial_below_1e4: s.first_trial_below["1e-4"],
        contraction: s.sample_rate_margin.map(|m| m.contraction),
        message: s.failure.as_ref().map(|f| f.message.clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_outside_brackets() {
        assert_eq!(split_values("1,2, 3"), ["1", "2", "3"]);
        assert_eq!(split_values("[1,2],[3]"), ["[1,2]", "[3]"]);
        assert_eq!(
            split_values(r#"{kind="pi",proportional=0.5},"a,b""#),
            [r#"{kind="pi",proportional=0.5}"#, r#""a,b""#]
        );
    }

    #[test]
    fn grid_is_the_cartesian_product() {
        let g = Grid::parse(&["a=1,2".into(), "b.c=[x],[y],[z]".into()]).unwrap();
        assert_eq!(g.points.len(), 6);
        assert_eq!(g.assignments(0), ["a=1", "b.c=[x]"]);
        assert_eq!(g.assignments(5), ["a=2", "b.c=[z]"]);
        assert!(Grid::parse(&["novalue".into()]).is_err());
    }

    #[test]
    fn shards_cover_the_grid_once() {
        let mut all: Vec<usize> = (0..4).flat_map(|shard| shard_points(17, shard, 4)).collect();
        all.sort();
        assert_eq!(all, (0..17).collect::<Vec<_>>());
    }
}
