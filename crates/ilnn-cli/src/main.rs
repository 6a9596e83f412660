//! The `ilnn` command. Exit codes: 0 success, 2 bad input (missing or malformed files, bad values, an
//! output folder that exists), 3 the experiment diverged (outputs are written with `diverged: true`),
//! 1 anything else.

mod config;
mod inspect;
mod output;
mod run;
mod summary;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Iterative learning neural network control of MuJoCo arms.
#[derive(Debug, Parser)]
#[command(name = "ilnn", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load an MJCF or URDF model with MuJoCo and print its joints, actuators and mass matrix.
    Inspect {
        /// The model file.
        model: PathBuf,
    },
    /// Run a learning experiment from an experiment file.
    Run {
        /// The experiment file (TOML).
        experiment: PathBuf,
        /// Output folder (summary.json, trials.csv, traces, learned state).
        #[arg(long)]
        out: PathBuf,
        /// Replace an existing non-empty output folder.
        #[arg(long)]
        force: bool,
        /// Override the number of trials.
        #[arg(long)]
        trials: Option<usize>,
        /// Do not print the per-trial table.
        #[arg(long, short)]
        quiet: bool,
    },
}

/// How a command failed, which decides the exit code.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: exit 2.
    Input(anyhow::Error),
    /// The experiment diverged: exit 3.
    Diverged(String),
    /// Anything else: exit 1.
    Other(anyhow::Error),
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Input(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect { model } => inspect::inspect(&model).map_err(Failure::Input),
        Command::Run { experiment, out, force, trials, quiet } => {
            run::run(&run::RunArgs { experiment, out, force, trials, quiet })
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
        Err(Failure::Diverged(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(3)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(1)
        }
    }
}

/// The error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    e.chain().map(|c| c.to_string()).collect::<Vec<_>>().join(": ").replace('\n', " ")
}
