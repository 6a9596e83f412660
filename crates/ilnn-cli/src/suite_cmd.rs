//! `ilnn suite <suite.toml> --out <dir> [--threads N] [--shard I/N] [--trials N] [--tune]`: every chosen
//! controller on every experiment file of a suite, with defaults (and with `--tune` over its tuning grid,
//! [`ilnn_experiment::tune_grid`]), in parallel (rayon), one resumable run folder per cell; writes `suite.csv`
//! (with `--tune` a tuned row beside each defaults row, and `tune.csv`) and `suite.svg` and prints the table. `ilnn suite --collect <dir>` merges the shards'
//! cells; `--markdown` prints the table as docs/baselines.md holds it.
//!
//! Exit codes as for sweeps: 0 every cell ok; 3 some cell diverged; 2 some cell's settings are bad (or bad
//! input); 130/143 a signal stopped the suite (run it again to continue).

use std::path::PathBuf;

use ilnn_experiment::{CellRecord, PointStatus, Suite, SuiteSpec, tune_edges};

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
    /// Also run every controller over its tuning grid (its main knobs, docs/baselines.md) and add its tuned
    /// row (the grid point with the lowest final error) beside its defaults row.
    #[arg(long)]
    pub tune: bool,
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
        print_table(&suite, &table_rows(&suite, &records), args.markdown);
        println!("-> {}", dir.join(ilnn_experiment::run_folder::SUITE_CSV).display());
        return exit_for_cells(&records);
    }
    let (file, out) = (args.suite.clone().expect("required"), args.out.clone().expect("required"));
    let spec = SuiteSpec::read(&file, args.trials, args.tune)?;
    run_spec(spec, &file, &out, args.force, &args.parallel, args.markdown)
}

/// Run (or continue) the suite `spec` of `file` in `out`, print its table and exit as a suite does; also
/// `ilnn compare --tune`'s, a suite of one experiment.
pub(crate) fn run_spec(
    spec: SuiteSpec,
    file: &std::path::Path,
    out: &std::path::Path,
    force: bool,
    parallel: &ParallelArgs,
    markdown: bool,
) -> Result<(), Failure> {
    let plan = parallel.plan(spec.cells.len())?;
    let suite = Suite::prepare(spec, out, force)?.stop_on(&INTERRUPTED);
    let all = suite.spec().cells.len();
    install_interrupt_handler();
    let arms = suite.spec().arms.len();
    let (mine, which, threads) = (plan.mine.len(), plan.which(), plan.threads);
    let s = if arms == 1 { "" } else { "s" };
    println!("{}: {mine} of {all} cells on {arms} arm{s}{which}, {threads} threads", file.display());
    let results = plan.run(|cell| suite.run_cell(cell));
    let records = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let shard = plan.shard;
    let interrupted = records.iter().any(|r| r.status == PointStatus::Interrupted);
    if shard.is_none() && !interrupted {
        let records = suite.write_outputs()?;
        print_table(&suite, &table_rows(&suite, &records), markdown);
        println!("-> {}", out.join(ilnn_experiment::run_folder::SUITE_CSV).display());
    } else {
        // A shard's (or a stopped suite's) defaults cells: the tuned rows need every point.
        let rows: Vec<Row> = plan
            .mine
            .iter()
            .zip(&records)
            .filter(|(c, _)| suite.spec().cells[**c].tune.is_none())
            .map(|(&cell, record)| Row { cell, record, tuned: false })
            .collect();
        print_table(&suite, &rows, markdown);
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

/// One row of the printed table: the cell it shows, its record, and whether it is a tuned row.
struct Row<'a> {
    cell: usize,
    record: &'a CellRecord,
    tuned: bool,
}

/// The rows of a whole suite's table (`records` every cell's): each controller's defaults, and in a tuned
/// suite its tuned row after it.
fn table_rows<'a>(suite: &Suite, records: &'a [CellRecord]) -> Vec<Row<'a>> {
    let tuned = suite.spec().tune;
    let row = |cell: usize, tuned| Row { cell, record: &records[cell], tuned };
    suite
        .tuned_choices(records)
        .into_iter()
        .flat_map(|(i, best)| std::iter::once(row(i, false)).chain(tuned.then(|| row(best, true))))
        .collect()
}

/// A row's controller: its name, and for a tuned row the grid point it picked (`pd tuned: bandwidth=2`, or
/// `pd tuned: defaults` where no point ended lower).
fn controller_label(r: &CellRecord, tuned: bool) -> String {
    match (&r.tune, tuned) {
        (Some(label), _) => format!("{} tuned: {label}", r.controller),
        (None, true) => format!("{} tuned: defaults", r.controller),
        (None, false) => r.controller.clone(),
    }
}

/// The table of `rows` (a whole suite's, [`table_rows`], or a shard's defaults cells): wall-clock figures
/// from each cell's `timing.json`. In a whole tuned suite every controller has two rows, its defaults and its
/// tuned row.
fn print_table(suite: &Suite, rows: &[Row<'_>], markdown: bool) {
    let opt = |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |v| format!("{v:.digits$}"));
    if markdown && suite.spec().tune {
        // The tuned rows, as docs/baselines.md holds them (the defaults rows are the untuned table's).
        println!(
            "| arm | controller | tuned setting | first trial < 1e-3 | first trial < 1e-4 | final error | peak τ (N·m) |"
        );
        println!("|---|---|---|---|---|---|---|");
        for r in rows.iter().filter(|r| r.tuned).map(|r| r.record) {
            println!(
                "| {} | `{}` | {} | {} | {} | {} | {} |",
                r.arm,
                r.controller,
                r.tune.as_deref().map_or("defaults".to_string(), |l| {
                    let edge = if tune_edges(&r.controller, l).is_empty() { "" } else { " (edge)" };
                    format!("`{l}`{edge}")
                }),
                count(r.first_trial_below_1e3),
                count(r.first_trial_below_1e4),
                error(r),
                r.peak_torque.map_or("-".to_string(), sig3)
            );
        }
        return;
    }
    if markdown {
        println!("| arm | controller | first trial < 1e-3 | first trial < 1e-4 | final error | peak τ (N·m) |");
        println!("|---|---|---|---|---|---|");
        for r in rows.iter().map(|r| r.record) {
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
    let w = rows.iter().map(|r| r.record.arm.len()).fold(4, usize::max);
    let c = rows.iter().map(|r| controller_label(r.record, r.tuned).len()).fold(10, usize::max);
    println!(
        "{:<w$} {:<c$} {:>7} {:>7} {:>16} {:>10} {:>10} {:>10}",
        "arm", "controller", "<1e-3", "<1e-4", "final", "peak τ", "µs/sample", "update ms"
    );
    for &Row { cell, record: r, tuned } in rows {
        let timing = suite.timing(cell).filter(|_| r.status != PointStatus::Failed);
        println!(
            "{:<w$} {:<c$} {:>7} {:>7} {:>16} {:>10} {:>10} {:>10}{}",
            r.arm,
            controller_label(r, tuned),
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

/// The exit of a suite ([`exit_for`]), from its controllers' defaults cells: a grid point that failed or
/// diverged is a result of the search (in `tune.csv`), an interrupted one is not.
fn exit_for_cells(records: &[CellRecord]) -> Result<(), Failure> {
    let statuses: Vec<(PointStatus, String)> = records
        .iter()
        .filter(|r| r.tune.is_none() || r.status == PointStatus::Interrupted)
        .map(|r| (r.status, format!("{} on {}", r.controller, r.arm)))
        .collect();
    exit_for(&statuses, "cells", "suite", "suite.csv")
}
