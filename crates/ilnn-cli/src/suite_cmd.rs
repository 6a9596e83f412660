//! `ilnn suite <suite.toml> --out <dir> [--threads N] [--shard I/N] [--trials N]`: every chosen controller on
//! every experiment file of a suite, with defaults, in parallel (rayon), one resumable run folder per cell;
//! writes `suite.csv` and `suite.svg` and prints the table. `ilnn suite --collect <dir>` merges the shards'
//! cells; `--markdown` prints the table as docs/baselines.md holds it.
//!
//! Exit codes as for sweeps: 0 every cell ok; 3 some cell diverged; 2 some cell's settings are bad (or bad
//! input); 130/143 a signal stopped the suite (run it again to continue).

use std::path::PathBuf;

use ilnn_experiment::{CellRecord, PointStatus, Suite, SuiteSpec};

use crate::Failure;
use crate::console::{INTERRUPTED, install_interrupt_handler};
use crate::parallel::{ParallelArgs, exit_for};

/// Arguments of `ilnn suite`.
#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// The suite file (TOML: `experiments`, and optionally `controllers` and `trials`).
    #[arg(required_unless_present = "collect")]
    pub suite: Option<PathBuf>,
    /// Output folder (run again with the same suite to continue: finished cells are kept).
    #[arg(long, required_unless_present = "collect")]
    pub out: Option<PathBuf>,
    /// Replace an output folder that holds something else (another suite).
    #[arg(long)]
    pub force: bool,
    /// Override the number of trials of every cell.
    #[arg(long)]
    pub trials: Option<usize>,
    /// `--threads`, `--shard` (of the cells).
    #[command(flatten)]
    pub parallel: ParallelArgs,
    /// Merge the cells of a suite folder (every shard's) into its `suite.csv` and `suite.svg`, and print the
    /// table.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["suite", "out", "shard", "trials"])]
    pub collect: Option<PathBuf>,
    /// Print the table as Markdown (the form of docs/baselines.md).
    #[arg(long)]
    pub markdown: bool,
}

/// Run the suite (or collect one).
pub fn suite(args: &SuiteArgs) -> Result<(), Failure> {
    if let Some(dir) = &args.collect {
        let suite = Suite::open(dir)?;
        let records = suite.write_outputs()?;
        print_table(&suite, &(0..records.len()).collect::<Vec<_>>(), &records, args.markdown);
        println!("-> {}", dir.join(ilnn_experiment::run_folder::SUITE_CSV).display());
        return exit_for_cells(&records);
    }
    let (file, out) = (args.suite.clone().expect("required"), args.out.clone().expect("required"));
    let spec = SuiteSpec::read(&file, args.trials)?;
    let plan = args.parallel.plan(spec.cells.len())?;
    let suite = Suite::prepare(spec, &out, args.force)?.stop_on(&INTERRUPTED);
    let all = suite.spec().cells.len();
    install_interrupt_handler();
    let arms = suite.spec().arms.len();
    let (mine, which, threads) = (plan.mine.len(), plan.which(), plan.threads);
    println!("{}: {mine} of {all} cells on {arms} arms{which}, {threads} threads", file.display());
    let results = plan.run(|cell| suite.run_cell(cell));
    let records = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let shard = plan.shard;
    let interrupted = records.iter().any(|r| r.status == PointStatus::Interrupted);
    if shard.is_none() && !interrupted {
        let records = suite.write_outputs()?;
        print_table(&suite, &(0..all).collect::<Vec<_>>(), &records, args.markdown);
        println!("-> {}", out.join(ilnn_experiment::run_folder::SUITE_CSV).display());
    } else {
        print_table(&suite, &plan.mine, &records, args.markdown);
        if shard.is_some() {
            println!("-> {} (merge the shards with `ilnn suite --collect {}`)", out.display(), out.display());
        }
    }
    exit_for_cells(&records)
}

/// `v` to three significant figures (`45.2`, `0.0104`).
fn sig3(v: f64) -> String {
    let digits = if v.abs() > 0.0 { (2 - v.abs().log10().floor() as i32).max(0) as usize } else { 1 };
    format!("{v:.digits$}")
}

fn count(v: Option<usize>) -> String {
    v.map_or("never".to_string(), |v| v.to_string())
}

fn error(r: &CellRecord) -> String {
    match (r.status, r.final_error) {
        (PointStatus::Ok, Some(e)) => format!("{e:.1e} {}", r.unit),
        (PointStatus::Diverged, _) => "diverged".into(),
        (PointStatus::Failed, _) => "failed".into(),
        (PointStatus::Interrupted, _) => "interrupted".into(),
        (PointStatus::Ok, None) => "-".into(),
    }
}

/// The table of `records`, those of the suite's cells `cells` (every cell, or a shard's): wall-clock figures
/// from each cell's `timing.json`.
fn print_table(suite: &Suite, cells: &[usize], records: &[CellRecord], markdown: bool) {
    let opt = |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |v| format!("{v:.digits$}"));
    if markdown {
        println!("| arm | controller | first trial < 1e-3 | first trial < 1e-4 | final error | peak τ (N·m) |");
        println!("|---|---|---|---|---|---|");
        for r in records {
            println!(
                "| {} | `{}` | {} | {} | {} | {} |",
                r.arm,
                r.controller,
                count(r.first_trial_below_1e3),
                count(r.first_trial_below_1e4),
                error(r),
                r.peak_torque.map_or("-".to_string(), sig3)
            );
        }
        return;
    }
    let w = records.iter().map(|r| r.arm.len()).fold(4, usize::max);
    let c = records.iter().map(|r| r.controller.len()).fold(10, usize::max);
    println!(
        "{:<w$} {:<c$} {:>7} {:>7} {:>16} {:>10} {:>10} {:>10}",
        "arm", "controller", "<1e-3", "<1e-4", "final", "peak τ", "µs/sample", "update ms"
    );
    for (&cell, r) in cells.iter().zip(records) {
        let timing = suite.timing(cell).filter(|_| r.status != PointStatus::Failed);
        println!(
            "{:<w$} {:<c$} {:>7} {:>7} {:>16} {:>10} {:>10} {:>10}{}",
            r.arm,
            r.controller,
            count(r.first_trial_below_1e3),
            count(r.first_trial_below_1e4),
            error(r),
            opt(r.peak_torque, 2),
            opt(timing.map(|t| t.control_seconds_per_sample * 1e6), 3),
            opt(timing.map(|t| t.between_trial_seconds * 1e3), 3),
            r.message.as_ref().map(|m| format!("  {m}")).unwrap_or_default()
        );
    }
}

/// The exit of a suite ([`exit_for`]).
fn exit_for_cells(records: &[CellRecord]) -> Result<(), Failure> {
    let statuses: Vec<(PointStatus, String)> =
        records.iter().map(|r| (r.status, format!("{} on {}", r.controller, r.arm))).collect();
    exit_for(&statuses, "cells", "suite", "suite.csv")
}
