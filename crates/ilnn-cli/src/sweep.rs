//! `ilnn sweep <experiment.toml> --set key=v1,v2,... [--set ...] --out <dir> [--threads N] [--shard I/N]`:
//! the grid of settings, run in parallel (rayon), one resumable run folder per point, a table sorted by
//! final error; `ilnn sweep --collect <dir>` merges the shards' points into `sweep.csv`.
//!
//! Exit codes: 0 every point ok; 3 some point diverged; 2 some point's settings are bad (or bad input);
//! 130/143 a signal stopped the sweep (run it again to continue).

use std::path::PathBuf;

use ilnn_experiment::plumbing::{shard_points, sorted};
use ilnn_experiment::{Grid, PointRecord, PointStatus, Sweep, SweepSpec};
use rayon::prelude::*;

use crate::Failure;
use crate::console::{INTERRUPTED, install_interrupt_handler};

/// Arguments of `ilnn sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The experiment file (TOML).
    #[arg(required_unless_present = "collect")]
    pub experiment: Option<PathBuf>,
    /// An axis of the grid: `--set controller.gamma=[100],[150]` (repeatable; commas inside brackets,
    /// braces or quotes do not split).
    #[arg(long, value_name = "KEY=V1,V2,...", required_unless_present = "collect")]
    pub set: Vec<String>,
    /// Output folder (run again with the same grid to continue: finished points are kept).
    #[arg(long, required_unless_present = "collect")]
    pub out: Option<PathBuf>,
    /// Replace an output folder that holds something else (another sweep).
    #[arg(long)]
    pub force: bool,
    /// Override the number of trials of every point.
    #[arg(long)]
    pub trials: Option<usize>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run even when the given gains break the sample-rate margin (they are refused otherwise).
    #[arg(long)]
    pub allow_unstable: bool,
    /// Run only shard I of N (0-based: every N-th point from I). Default: from `SLURM_ARRAY_TASK_ID` and
    /// `SLURM_ARRAY_TASK_COUNT` (a Slurm job array), or `JOB_COMPLETION_INDEX` and `ILNN_SHARDS` (a
    /// Kubernetes Indexed Job); else the whole grid.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Merge the points of a sweep folder (every shard's) into its `sweep.csv`, and print the table.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["experiment", "set", "out", "shard"])]
    pub collect: Option<PathBuf>,
}

/// `I/N` with `I < N`.
fn parse_shard(s: &str) -> Result<(usize, usize), Failure> {
    let bad = || anyhow::anyhow!("--shard {s}: expected I/N with 0 ≤ I < N, e.g. --shard 0/4");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad().into());
    }
    Ok((i, n))
}

/// The shard the scheduler gives this process, from its environment: Slurm's job array
/// (`SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`) or a Kubernetes Indexed Job
/// (`JOB_COMPLETION_INDEX` of `ILNN_SHARDS`).
pub fn shard_from_env(get: impl Fn(&str) -> Option<String>) -> Result<Option<(usize, usize)>, Failure> {
    let num = |k: &str| -> Result<Option<usize>, Failure> {
        match get(k) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| anyhow::anyhow!("`{k}={v}` is not a number").into()),
        }
    };
    let (index, count) = match (num("SLURM_ARRAY_TASK_ID")?, num("SLURM_ARRAY_TASK_COUNT")?) {
        (Some(id), Some(count)) => (id.saturating_sub(num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0)), count),
        _ => match (num("JOB_COMPLETION_INDEX")?, num("ILNN_SHARDS")?) {
            (Some(i), Some(n)) => (i, n),
            (Some(_), None) => {
                return Err(anyhow::anyhow!(
                    "JOB_COMPLETION_INDEX is set but ILNN_SHARDS is not: set it to the job's `completions`"
                )
                .into());
            }
            _ => return Ok(None),
        },
    };
    if count == 0 || index >= count {
        return Err(anyhow::anyhow!("shard {index} of {count} from the environment is out of range").into());
    }
    Ok(Some((index, count)))
}

/// Run the sweep (or collect one).
pub fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    if let Some(dir) = &args.collect {
        let sweep = Sweep::open(dir)?;
        let records = sweep.records()?;
        let csv = sweep.write_csv()?;
        print_table(&sweep, &records.iter().collect::<Vec<_>>());
        println!("-> {}", csv.display());
        return exit_for(&records, dir);
    }
    let (experiment, out) = (args.experiment.clone().expect("required"), args.out.clone().expect("required"));
    let grid = Grid::parse(&args.set)?;
    // The file itself must be readable; each point's values are checked on their own.
    ilnn_experiment::LoadedExperiment::read_with(&experiment, &[])?;
    let shard = match &args.shard {
        Some(s) => Some(parse_shard(s)?),
        None => shard_from_env(|k| std::env::var(k).ok())?,
    };
    let spec =
        SweepSpec { experiment: experiment.clone(), grid, trials: args.trials, allow_unstable: args.allow_unstable };
    let sweep = Sweep::prepare(spec, &out, args.force)?.stop_on(&INTERRUPTED);
    let all = sweep.spec().grid.points.len();
    let mine = match shard {
        Some((i, n)) => shard_points(all, i, n),
        None => (0..all).collect(),
    };
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Failure::Input(anyhow::anyhow!("cannot start {threads} threads: {e}")))?;
    install_interrupt_handler();
    let which = shard.map_or(String::new(), |(i, n)| format!(" (shard {i}/{n})"));
    println!("{}: {} of {all} points{which} on {threads} threads", experiment.display(), mine.len());
    let results: Vec<Result<PointRecord, ilnn_experiment::ExperimentError>> =
        pool.install(|| mine.par_iter().map(|&point| sweep.run_point(point)).collect());
    let records = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    print_table(&sweep, &sorted(&records));
    if shard.is_none() && records.iter().all(|r| r.status != PointStatus::Interrupted) {
        println!("-> {}", sweep.write_csv()?.display());
    } else if shard.is_some() {
        println!("-> {} (merge the shards with `ilnn sweep --collect {}`)", out.display(), out.display());
    }
    exit_for(&records, &out)
}

fn print_table(sweep: &Sweep, records: &[&PointRecord]) {
    let keys = &sweep.spec().grid.keys;
    // The errors' unit: that of the experiment's tracked coordinates (rad, or m in task space).
    let unit = ilnn_experiment::LoadedExperiment::read_with(&sweep.spec().experiment, &[])
        .map_or("rad", |le| le.tracked().unit());
    println!(
        "{:<6} {:>12} {:>12} {:>8} {:>8}  settings",
        "point",
        format!("final {unit}"),
        format!("peak {unit}"),
        "<1e-4",
        "margin"
    );
    for r in records {
        let settings: Vec<String> = keys.iter().zip(&r.values).map(|(k, v)| format!("{k}={v}")).collect();
        let settings = settings.join(" ");
        let fin = r.final_max_abs_error.map_or("n/a".to_string(), |v| format!("{v:.4e}"));
        let peak = r.peak_error.map_or("-".to_string(), |v| format!("{v:.4e}"));
        let below = r.first_trial_below_1e4.map_or("never".to_string(), |v| v.to_string());
        let margin = r.contraction.map_or("-".to_string(), |v| format!("{v:.3}"));
        let note = match r.status {
            PointStatus::Ok => String::new(),
            PointStatus::Diverged => "  (diverged)".into(),
            PointStatus::Interrupted => "  (interrupted: run the sweep again to continue)".into(),
            PointStatus::Failed => format!("  failed: {}", r.message.as_deref().unwrap_or_default()),
        };
        println!("{:<6} {fin:>12} {peak:>12} {below:>8} {margin:>8}  {settings}{note}", r.point);
    }
}

/// The exit of a sweep: interrupted (130/143) before failed (2) before diverged (3).
fn exit_for(records: &[PointRecord], dir: &std::path::Path) -> Result<(), Failure> {
    let count = |s: PointStatus| records.iter().filter(|r| r.status == s).count();
    let n = records.len();
    if count(PointStatus::Interrupted) > 0 {
        return Err(Failure::Interrupted(format!(
            "interrupted: {} of {n} points unfinished (checkpoints kept); run the same sweep again to continue",
            count(PointStatus::Interrupted)
        )));
    }
    if count(PointStatus::Failed) > 0 {
        return Err(Failure::Reported(format!(
            "{} of {n} points failed (see {}/sweep.csv)",
            count(PointStatus::Failed),
            dir.display()
        )));
    }
    if count(PointStatus::Diverged) > 0 {
        return Err(Failure::Diverged(format!("{} of {n} points diverged", count(PointStatus::Diverged))));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_come_from_slurm_or_kubernetes() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        const SLURM: &[(&str, &str)] =
            &[("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_MIN", "2")];
        assert_eq!(shard_from_env(env(SLURM)).unwrap(), Some((3, 4)));
        const K8S: &[(&str, &str)] = &[("JOB_COMPLETION_INDEX", "1"), ("ILNN_SHARDS", "3")];
        assert_eq!(shard_from_env(env(K8S)).unwrap(), Some((1, 3)));
        assert_eq!(shard_from_env(env(&[])).unwrap(), None);
        assert!(shard_from_env(env(&[("JOB_COMPLETION_INDEX", "1")])).is_err());
        assert!(shard_from_env(env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4")])).is_err());
        assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
        assert!(parse_shard("4/4").is_err() && parse_shard("x").is_err());
    }
}
