//! `ilnn compare <experiment.toml> [--controllers ilnn,rbf,...] --out <dir> [--tune]`: every listed controller
//! on the same plant, reference, resets and trials; with `--tune` also over its tuning grid, as a suite of this
//! one experiment.

use ilnn_experiment::core::TrialSummary;
use ilnn_experiment::plumbing::OutDir;
use ilnn_experiment::{ControllerKind, Experiment, SuiteSpec};

use crate::Failure;
use crate::console::{Console, install_interrupt_handler};
use crate::run_cmd::RunArgs;

/// Arguments of `ilnn compare`: those of `ilnn run`, and the controllers.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The experiment, output folder and overrides (`[baselines.*]` configure the baselines).
    #[command(flatten)]
    pub run: RunArgs,
    /// Comma-separated controllers [default: every controller of the registry that fits the experiment;
    /// under `[task]`, those that track a task frame]
    #[arg(long, value_delimiter = ',')]
    pub controllers: Option<Vec<String>>,
    /// Also run every controller over its tuning grid (docs/baselines.md) and show its tuned row (the grid
    /// point with the lowest final error) beside its defaults row: `--out` is then a suite folder of this one
    /// experiment (`suite.csv`, `tune.csv`, a run folder per point), run again to continue.
    #[arg(long, conflicts_with = "allow_unstable")]
    pub tune: bool,
    /// `--threads`, `--shard` (of the tuning grid's points; with `--tune`).
    #[command(flatten)]
    pub parallel: crate::parallel::ParallelArgs,
}

fn at(trials: &[TrialSummary], trial: usize) -> String {
    trials.get(trial).map_or("-".into(), |t| format!("{:.2e}", t.max_abs_error))
}

/// Run the comparison and write `<dir>/<controller>/...`, `comparison.csv`, `controllers.csv`,
/// `comparison.svg`.
pub fn compare(args: &CompareArgs) -> Result<(), Failure> {
    let exp = args.run.experiment()?;
    let kinds = chosen(args, &exp)?;
    if args.tune {
        return compare_tuned(args, &kinds);
    }
    compare_plain(args, &exp, &kinds)
}

/// The controllers `--controllers` names (default: every one that fits the experiment).
fn chosen(args: &CompareArgs, exp: &Experiment) -> Result<Vec<ControllerKind>, Failure> {
    let kinds = match &args.controllers {
        None => exp.fitting_controllers(),
        Some(list) => {
            let names: Vec<&str> = list.iter().map(|s| s.trim()).filter(|s| !s.is_empty()).collect();
            if names.is_empty() {
                return Err(anyhow::anyhow!("--controllers is empty; choose from {}", exp.registry().names()).into());
            }
            names
                .iter()
                .map(|n| exp.registry().parse(n))
                .collect::<Result<Vec<_>, String>>()
                .map_err(|e| anyhow::anyhow!("{}: {e}", args.run.experiment.display()))?
        }
    };
    Ok(kinds)
}

/// `--tune`: the controllers `kinds` over their tuning grids, as a suite of this one experiment (its `--set`
/// overrides applied to every point) in `--out`.
fn compare_tuned(args: &CompareArgs, kinds: &[ControllerKind]) -> Result<(), Failure> {
    let names: Vec<String> = kinds.iter().map(|k| k.name().to_string()).collect();
    let file = &args.run.experiment;
    let name = file.file_stem().map_or("experiment".into(), |s| s.to_string_lossy().to_string());
    let spec = SuiteSpec::of_experiment(file, &args.run.set, &name, &names, args.run.trials, true)?;
    crate::suite_cmd::run_spec(spec, file, &args.run.out, args.run.force, &args.parallel, false)
}

/// Run the comparison of `kinds` on `exp` and print its table.
fn compare_plain(args: &CompareArgs, exp: &Experiment, kinds: &[ControllerKind]) -> Result<(), Failure> {
    if args.parallel.threads.is_some() || args.parallel.shard.is_some() {
        return Err(anyhow::anyhow!("--threads and --shard split a tuning grid: give them with --tune").into());
    }
    // The output folder is checked before anything runs (and replaced only at the end).
    let out = OutDir::create(&args.run.out, args.run.force)?;
    install_interrupt_handler();
    let cmp = exp.compare(kinds, &mut Console::new(args.run.quiet))?;
    let dir = cmp.write_into(out)?;
    // The first column as wide as the longest controller's name (8 at least).
    let w = cmp.outcomes().iter().map(|o| o.summary().run.controller.len()).fold(8, usize::max);
    println!(
        "{:<w$} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>9} {:>11} {:>10}",
        "control",
        "trial 0",
        "1",
        "5",
        "10",
        "20",
        "last",
        "<1e-3",
        "<1e-4",
        "params",
        "peak τ",
        "µs/sample",
        "update ms"
    );
    let fmt = |v: Option<usize>| v.map_or("never".to_string(), |i| i.to_string());
    for o in cmp.outcomes() {
        let s = o.summary();
        let t = o.trials()?;
        let last = s.trials_run.saturating_sub(1);
        println!(
            "{:<w$} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>9.2} {:>11.3} {:>10.3}{}",
            s.run.controller,
            at(&t, 0),
            at(&t, 1),
            at(&t, 5),
            at(&t, 10),
            at(&t, 20),
            at(&t, last),
            fmt(s.first_trial_below["1e-3"]),
            fmt(s.first_trial_below["1e-4"]),
            s.run.parameter_count,
            o.summary().peak_torque,
            o.control_seconds_per_sample() * 1e6,
            o.between_trial_seconds() * 1e3,
            s.failure.as_ref().map(|f| format!("  diverged: {}", f.message)).unwrap_or_default()
        );
    }
    println!("-> {}", dir.display());
    let diverged = cmp.diverged();
    if !diverged.is_empty() {
        return Err(Failure::Diverged(format!(
            "{} diverged; outputs written to {}",
            diverged.join(", "),
            dir.display()
        )));
    }
    Ok(())
}
