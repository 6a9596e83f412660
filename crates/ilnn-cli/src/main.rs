//! The `ilnn` command (`docs/cli.md`): [`ilnn_cli::run_cli`] on the process's command line.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(ilnn_cli::run_cli(std::env::args_os()))
}
