//! The `ilnn` command as a library: [`run_cli`] runs it on a command line, for the `ilnn` binary and for the
//! Python package's `python -m ilnn`. Exit codes, and no others: 0 success; 2 bad input or a problem the user
//! fixes; 3 the experiment diverged; 130 / 143 stopped by SIGINT / SIGTERM after saving (`docs/cli.md`).

mod bench;
mod cli;
mod compare_cmd;
mod console;
mod inspect;
mod parallel;
#[cfg(feature = "render")]
mod render;
mod run_cmd;
mod suite_cmd;
mod sweep;
mod validate_cmd;

pub(crate) use cli::Failure;
pub use cli::run_cli;
