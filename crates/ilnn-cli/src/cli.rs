//! The `ilnn` command's arguments, their dispatch to the commands, and each failure's exit code (the codes:
//! the crate's doc, `docs/cli.md`).

#[cfg(feature = "render")]
use crate::render;
use crate::{bench, compare_cmd, console, inspect, run_cmd, suite_cmd, sweep, validate_cmd};

use std::path::PathBuf;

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
    Run(run_cmd::RunArgs),
    /// Run a grid of settings in parallel: one output folder per point, a table sorted by final error.
    Sweep(sweep::SweepArgs),
    /// Run every chosen controller on every experiment of a suite file, with defaults, in parallel: one
    /// output folder per cell, suite.csv and suite.svg.
    Suite(suite_cmd::SuiteArgs),
    /// Check an experiment file as `run` would (files, joints, ranges, kernels, control period) without
    /// simulating; lists every problem.
    Validate {
        /// The experiment file (TOML).
        experiment: PathBuf,
        /// Override a key of the experiment file (repeatable).
        #[arg(long, value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Accept given gains that break the sample-rate margin (as `run --allow-unstable` would).
        #[arg(long)]
        allow_unstable: bool,
    },
    /// Continue a run from its checkpoint (bit-identical to never stopping).
    Resume {
        /// The output folder of an `ilnn run`.
        dir: PathBuf,
        /// Trials in all (default: the experiment's).
        #[arg(long)]
        trials: Option<usize>,
        /// Do not print the per-trial table.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run several controllers (the registry's) through the same experiment and compare them.
    Compare(compare_cmd::CompareArgs),
    /// Measure the testbed against the bare physics (ratios), and peak memory; writes bench.json.
    Bench {
        /// Shorter runs (10 trials, fewer memory points).
        #[arg(long)]
        quick: bool,
        /// Folder for bench.json.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Internal: one memory point of `ilnn bench`, in its own process.
    #[command(hide = true)]
    BenchChild {
        #[arg(long)]
        samples: usize,
        #[arg(long)]
        trials: usize,
    },
    /// Internal: the sweep point of `ilnn bench`, in its own process.
    #[command(hide = true)]
    BenchSweepChild {
        #[arg(long)]
        points: usize,
        #[arg(long)]
        threads: usize,
    },
    /// Render a trial of a run folder as PNG frames and an animated GIF (needs the `render` feature).
    Render {
        /// The output folder of an `ilnn run`.
        dir: PathBuf,
        /// The trial (its trace must have been kept: first, last, or all with `[output] traces = "all"`).
        #[arg(long)]
        trial: usize,
        /// Frames folder (default: `<dir>/frames_<trial>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Frames per second of simulated time.
        #[arg(long, default_value_t = 25.0)]
        fps: f64,
        /// Image width.
        #[arg(long, default_value_t = 480)]
        width: u32,
        /// Image height.
        #[arg(long, default_value_t = 360)]
        height: u32,
    },
    /// Write `report.html` into a run, comparison or suite folder (one self-contained page: the summary, the
    /// warnings, the learning curves and the plots; `run`, `compare` and `suite` write it themselves).
    Report {
        /// The folder `ilnn run`, `compare` or `suite` wrote.
        dir: PathBuf,
    },
    /// Overlay the learning curves (and horizons) of finished run folders in one SVG.
    Plot {
        /// Run folders (each with a trials.csv).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// The SVG to write.
        #[arg(long)]
        out: PathBuf,
        /// Add a panel with the horizon against the trial.
        #[arg(long)]
        horizon: bool,
        /// Figure title.
        #[arg(long, default_value = "Learning curves")]
        title: String,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// How a command failed, which decides the exit code.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: exit 2.
    Input(anyhow::Error),
    /// The experiment diverged: exit 3.
    Diverged(String),
    /// Bad input whose problems were already printed: exit 2.
    Reported(String),
    /// SIGINT (Ctrl-C) or SIGTERM stopped the run after saving: exit 130 or 143.
    Interrupted(String),
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Input(e)
    }
}

impl From<ilnn_experiment::ExperimentError> for Failure {
    fn from(e: ilnn_experiment::ExperimentError) -> Self {
        // Bad input, an output that cannot be written and a folder in use are all for the user to fix.
        Failure::Input(e.into())
    }
}

/// The command line, with what lists controllers (`compare`'s summary) taken from the registry.
/// The command line `args` (the program's name first), or the exit code after clap printed the help, the
/// version or the error.
fn parse_cli<I, T>(args: I) -> Result<Cli, u8>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let names = ilnn_experiment::Registry::builtin().names();
    let cmd = <Cli as clap::CommandFactory>::command().mut_subcommand("compare", |c| {
        c.about(format!("Run several controllers ({names}) through the same experiment and compare them"))
    });
    let parsed = cmd.try_get_matches_from(args).and_then(|m| <Cli as clap::FromArgMatches>::from_arg_matches(&m));
    parsed.map_err(|e| {
        let _ = e.print();
        u8::try_from(e.exit_code()).unwrap_or(2)
    })
}

/// Run the `ilnn` command on the command line `args` (the program's name first, as `std::env::args_os`
/// gives them); its exit code. The `ilnn` binary and `python -m ilnn` both call this. Call it before any
/// other thread uses MuJoCo: it routes MuJoCo's messages into each run's `mujoco.log`.
pub fn run_cli<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    // SAFETY: called before any other thread uses MuJoCo (see above). MuJoCo's messages go into each run's
    // `mujoco.log`, not the working directory's MUJOCO_LOG.TXT.
    unsafe { ilnn_mujoco::capture_mujoco_log() };
    let cli = match parse_cli(args) {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    let result = match cli.command {
        Command::Inspect { model } => inspect::inspect(&model).map_err(Failure::Input),
        Command::Sweep(args) => sweep::sweep(&args),
        Command::Suite(args) => suite_cmd::suite(&args),
        Command::Validate { experiment, set, allow_unstable } => {
            validate_cmd::validate(&experiment, &set, allow_unstable)
        }
        Command::Resume { dir, trials, quiet } => run_cmd::resume(&dir, trials, quiet),
        Command::Compare(args) => compare_cmd::compare(&args),
        Command::Bench { quick, out } => bench::bench(quick, out.as_deref()).map_err(Failure::Input),
        Command::BenchChild { samples, trials } => bench::child(samples, trials).map_err(Failure::Input),
        Command::BenchSweepChild { points, threads } => bench::sweep_child(points, threads).map_err(Failure::Input),
        Command::Render { dir, trial, out, fps, width, height } => render_cmd(dir, trial, out, fps, width, height),
        Command::Report { dir } => report(&dir),
        Command::Plot { runs, out, horizon, title, force } => plot_runs(&runs, &out, horizon, &title, force),
        Command::Run(args) => run_cmd::run(&args),
    };
    match result {
        Ok(()) => 0,
        Err(Failure::Input(e)) => {
            eprintln!("error: {}", one_line(&e));
            2
        }
        Err(Failure::Diverged(msg)) => {
            eprintln!("error: {msg}");
            3
        }
        Err(Failure::Reported(msg)) => {
            eprintln!("{msg}");
            2
        }
        Err(Failure::Interrupted(msg)) => {
            eprintln!("{msg}");
            console::interrupted_exit_code()
        }
    }
}

#[cfg(feature = "render")]
fn render_cmd(
    dir: PathBuf,
    trial: usize,
    out: Option<PathBuf>,
    fps: f64,
    width: u32,
    height: u32,
) -> Result<(), Failure> {
    if !(fps.is_finite() && fps > 0.0) || width == 0 || height == 0 {
        return Err(anyhow::anyhow!("--fps, --width and --height must be positive").into());
    }
    render::render(&render::RenderArgs { dir, trial, out, fps, width, height }).map_err(Failure::Input)
}

#[cfg(not(feature = "render"))]
fn render_cmd(_: PathBuf, _: usize, _: Option<PathBuf>, _: f64, _: u32, _: u32) -> Result<(), Failure> {
    Err(anyhow::anyhow!(
        "this ilnn was built without rendering; rebuild with `cargo build --release -p ilnn-cli --features render` (needs EGL: Debian libegl1 libegl-mesa0 libgl1-mesa-dri)"
    )
    .into())
}

fn plot_runs(runs: &[PathBuf], out: &std::path::Path, horizon: bool, title: &str, force: bool) -> Result<(), Failure> {
    if out.exists() && !force {
        return Err(Failure::Input(anyhow::anyhow!(
            "`{}` exists; pass --force to replace it or choose another --out",
            out.display()
        )));
    }
    let curves = runs.iter().map(|d| ilnn_experiment::read_curve(d)).collect::<Result<Vec<_>, _>>()?;
    let tmp = out.with_extension("svg.tmp");
    ilnn_experiment::plumbing::learning_curves(&curves, horizon, title, &tmp)?;
    std::fs::rename(&tmp, out).map_err(|e| anyhow::anyhow!("cannot write `{}`: {e}", out.display()))?;
    println!("wrote {}", out.display());
    Ok(())
}

/// The error and its causes on one line.
fn report(dir: &std::path::Path) -> Result<(), Failure> {
    let path = ilnn_experiment::write_report(dir)?;
    println!("wrote {}", path.display());
    Ok(())
}

pub fn one_line(e: &anyhow::Error) -> String {
    e.chain().map(|c| c.to_string()).collect::<Vec<_>>().join(": ").replace('\n', " ")
}
