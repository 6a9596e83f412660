//! `ilnn compare <experiment.toml> [--controllers ilnn,rbf,...] --out <dir>`: every listed controller
//! on the same plant, reference, resets and trials.

use ilnn_experiment::core::TrialSummary;
use ilnn_experiment::plumbing::OutDir;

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
}

fn at(trials: &[TrialSummary], trial: usize) -> String {
    trials.get(trial).map_or("-".into(), |t| format!("{:.2e}", t.max_abs_error))
}

/// Run the comparison and write `<dir>/<controller>/...`, `comparison.csv`, `controllers.csv`,
/// `comparison.svg`.
pub fn compare(args: &CompareArgs) -> Result<(), Failure> {
    let exp = args.run.experiment()?;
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
    // The output folder is checked before anything runs (and replaced only at the end).
    let out = OutDir::create(&args.run.out, args.run.force)?;
    install_interrupt_handler();
    let cmp = exp.compare(&kinds, &mut Console::new(args.run.quiet))?;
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
