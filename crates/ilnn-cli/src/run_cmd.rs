//! `ilnn run <experiment.toml> --out <dir>` and `ilnn resume <dir>`: the ILNN learning to track, saved with
//! its checkpoints.

use std::path::{Path, PathBuf};

use ilnn_experiment::{Experiment, Outcome, resume as resume_run};

use crate::Failure;
use crate::console::{Console, INTERRUPTED, install_interrupt_handler};

/// Arguments of `ilnn run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The experiment file (TOML).
    pub experiment: PathBuf,
    /// Output folder (summary.json, trials.csv, traces, learned state).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing non-empty output folder.
    #[arg(long)]
    pub force: bool,
    /// Override the number of trials.
    #[arg(long)]
    pub trials: Option<usize>,
    /// Do not print the per-trial table(s).
    #[arg(long, short)]
    pub quiet: bool,
    /// Override a key of the experiment file: `--set controller.lead=0` (repeatable).
    #[arg(long, value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Run even when the given gains break the sample-rate margin (they are refused otherwise).
    #[arg(long)]
    pub allow_unstable: bool,
}

impl RunArgs {
    /// The experiment as these arguments give it (file, overrides, trials, margin refusal), stopped by Ctrl-C.
    pub fn experiment(&self) -> Result<Experiment, Failure> {
        let mut exp = Experiment::from_file_with(&self.experiment, &self.set)?
            .allow_unstable(self.allow_unstable)
            .stop_on(&INTERRUPTED);
        if let Some(n) = self.trials {
            exp = exp.with_trials(n);
        }
        Ok(exp)
    }
}

/// Run the ILNN experiment and write its outputs.
pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let exp = args.experiment()?;
    install_interrupt_handler();
    let outcome = exp.run_saving(&args.out, args.force, &mut Console::new(args.quiet))?;
    report(&outcome, &args.experiment)
}

/// `ilnn resume <dir> [--trials M]`: continue a run from its checkpoint up to `M` trials in all.
pub fn resume(dir: &Path, trials: Option<usize>, quiet: bool) -> Result<(), Failure> {
    install_interrupt_handler();
    let outcome = resume_run(dir, trials, &mut Console::new(quiet), Some(&INTERRUPTED))?;
    report(&outcome, dir)
}

/// The last line of a run, and its exit: divergence 3, interruption 130.
fn report(outcome: &Outcome, shown: &Path) -> Result<(), Failure> {
    let s = outcome.summary();
    let dir = outcome.saved_to().expect("a saved run").to_path_buf();
    let below =
        s.first_trial_below["1e-4"].map_or("never below 1e-4".to_string(), |i| format!("below 1e-4 from trial {i}"));
    let unit = s.run.unit;
    let final_error = s.final_max_abs_error.map_or("n/a".into(), crate::console::plain);
    let by_unit = (s.final_error_by_unit.get("m"), s.final_error_by_unit.get("rad"));
    let last = match by_unit {
        (Some(m), Some(rad)) => {
            let plain = crate::console::plain;
            format!("{final_error} {unit} (position {} m, orientation {} rad)", plain(*m), plain(*rad))
        }
        _ => format!("{final_error} {unit}"),
    };
    println!(
        "final max error {last}, peak {} {unit}, {below}; {:.2} s ({:.0} ns/sample) -> {}",
        crate::console::plain(s.peak_error),
        outcome.timing().elapsed_seconds,
        outcome.timing().seconds_per_sample * 1e9,
        dir.display()
    );
    for w in s.run_warnings() {
        eprintln!("warning: {w}");
    }
    if let Some(f) = &outcome.log().failure {
        return Err(Failure::Diverged(format!("{}: {f}; outputs written to {}", shown.display(), dir.display())));
    }
    if outcome.interrupted() {
        let when = match outcome.log().stopped_in {
            Some((trial, sample)) => format!("interrupted in trial {trial} at sample {sample} (that trial discarded)"),
            None => format!("interrupted after trial {}", s.trials_run.saturating_sub(1)),
        };
        return Err(Failure::Interrupted(format!(
            "{when}; outputs and checkpoint saved; continue with `ilnn resume {}`",
            dir.display()
        )));
    }
    Ok(())
}
