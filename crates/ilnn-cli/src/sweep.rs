//! `ilnn sweep <experiment.toml> --set key=v1,v2,... [--set ...] --out <dir> [--threads N] [--shard I/N]`:
//! the grid of settings, run in parallel (rayon), one resumable run folder per point, a table sorted by
//! final error; `ilnn sweep --collect <dir>` merges the shards' points into `sweep.csv`.
//!
//! Exit codes: 0 every point ok; 3 some point diverged; 2 some point's settings are bad (or bad input);
//! 130/143 a signal stopped the sweep (run it again to continue).

use std::path::PathBuf;

use ilnn_experiment::plumbing::sorted;
use ilnn_experiment::{Grid, PointRecord, PointStatus, Sweep, SweepSpec};

use crate::Failure;
use crate::console::{INTERRUPTED, install_interrupt_handler};
use crate::parallel::{ParallelArgs, exit_for};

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
    /// Run even when the given gains break the sample-rate margin (they are refused otherwise).
    #[arg(long)]
    pub allow_unstable: bool,
    /// `--threads`, `--shard` (of the points).
    #[command(flatten)]
    pub parallel: ParallelArgs,
    /// Merge the points of a sweep folder (every shard's) into its `sweep.csv`, and print the table.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["experiment", "set", "out", "shard"])]
    pub collect: Option<PathBuf>,
}

/// Run the sweep (or collect one).
pub fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    if let Some(dir) = &args.collect {
        let sweep = Sweep::open(dir)?;
        let records = sweep.records()?;
        let csv = sweep.write_csv()?;
        print_table(&sweep, &records.iter().collect::<Vec<_>>());
        println!("-> {}", csv.display());
        return exit_for_points(&records, dir);
    }
    let (experiment, out) = (args.experiment.clone().expect("required"), args.out.clone().expect("required"));
    let grid = Grid::parse(&args.set)?;
    // The file itself must be readable; each point's values are checked on their own.
    ilnn_experiment::LoadedExperiment::read_with(&experiment, &[])?;
    let all = grid.points.len();
    let plan = args.parallel.plan(all)?;
    let spec =
        SweepSpec { experiment: experiment.clone(), grid, trials: args.trials, allow_unstable: args.allow_unstable };
    let sweep = Sweep::prepare(spec, &out, args.force)?.stop_on(&INTERRUPTED);
    install_interrupt_handler();
    println!(
        "{}: {} of {all} points{} on {} threads",
        experiment.display(),
        plan.mine.len(),
        plan.which(),
        plan.threads
    );
    let results = plan.run(|point| sweep.run_point(point));
    let records = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let shard = plan.shard;
    print_table(&sweep, &sorted(&records));
    if shard.is_none() && records.iter().all(|r| r.status != PointStatus::Interrupted) {
        println!("-> {}", sweep.write_csv()?.display());
    } else if shard.is_some() {
        println!("-> {} (merge the shards with `ilnn sweep --collect {}`)", out.display(), out.display());
    }
    exit_for_points(&records, &out)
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

/// The exit of a sweep ([`exit_for`]).
fn exit_for_points(records: &[PointRecord], dir: &std::path::Path) -> Result<(), Failure> {
    let statuses: Vec<(PointStatus, String)> = records.iter().map(|r| (r.status, r.point.clone())).collect();
    exit_for(&statuses, "points", "sweep", &format!("{}/sweep.csv", dir.display()))
}
