//! The console: the per-trial table (or a progress bar on a terminal), set-up warnings, and Ctrl-C.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

use ilnn_core::TrialSummary;
use ilnn_experiment::{Observer, Started};

/// Set by SIGINT (Ctrl-C) or SIGTERM (a scheduler's time limit): stop at the next sample, discard the trial under
/// way, save, and stop.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The signal that set [`INTERRUPTED`] (2 or 15), for the exit code `128 + signal`.
pub static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// Install the handler of SIGINT and SIGTERM (once): the first sets [`INTERRUPTED`] and [`SIGNAL`], a second
/// exits at once with `128 + signal`. The handler runs on its own thread (signal-hook's iterator), so it
/// may print.
pub fn install_interrupt_handler() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else { return };
        std::thread::spawn(move || {
            for sig in signals.forever() {
                SIGNAL.store(sig, Ordering::SeqCst);
                if INTERRUPTED.swap(true, Ordering::SeqCst) {
                    std::process::exit(128 + sig);
                }
                let name = if sig == SIGTERM { "SIGTERM" } else { "interrupted" };
                eprintln!("\n{name}: stopping, discarding the trial under way and saving (again to abort)");
            }
        });
    });
}

/// The exit code of a run stopped by a signal: `128 + signal` (130 for SIGINT, 143 for SIGTERM).
pub fn interrupted_exit_code() -> u8 {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => 130,
        sig => (128 + sig) as u8,
    }
}

/// `v` to four significant figures in the shorter notation: plain from 0.01 to 10⁴ (`1.418`, `0.01234`),
/// scientific elsewhere (`3.606e-7`).
pub fn plain(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".to_string()
    } else if (1e-2..1e4).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.3e}")
    }
}

/// Print set-up warnings on stderr.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// Print the header of the per-trial table, errors in `unit` (rad, or m in task space).
fn print_header(unit: &str) {
    println!(
        "{:>5} {:>7} {:>12} {:>12} {:>12} {:>8}",
        "trial",
        "horizon",
        format!("max|e| {unit}"),
        format!("rms {unit}"),
        "peak τ N·m",
        "sat %"
    );
}

/// Print one row of the per-trial table.
fn print_row(t: &TrialSummary) {
    let stop = t.stopped_at.map(|k| format!("  stopped at {k}")).unwrap_or_default();
    println!(
        "{:>5} {:>7} {:>12.4e} {:>12.4e} {:>12.3} {:>8.2}{stop}",
        t.trial,
        t.horizon,
        t.max_abs_error,
        t.rms_error,
        t.max_abs_torque,
        100.0 * t.saturated_fraction
    );
}

/// The console observer: the run's header, chosen gains and warnings, then a table row per trial (a
/// progress bar when stderr is a terminal). Quiet: only the warnings, at the end.
pub struct Console {
    quiet: bool,
    bar: Option<indicatif::ProgressBar>,
    warnings: Vec<String>,
    unit: &'static str,
}

impl Console {
    /// A console observer.
    pub fn new(quiet: bool) -> Self {
        Self { quiet, bar: None, warnings: vec![], unit: "rad" }
    }
}

impl Observer for Console {
    fn started(&mut self, s: &Started<'_>) {
        self.unit = s.tracked.unit();
        if self.quiet {
            self.warnings = s.warnings.to_vec();
            return;
        }
        self.bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::new(s.trials as u64);
            pb.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} trials {msg} [{elapsed_precise} < {eta_precise}]",
                )
                .expect("valid template"),
            );
            pb.set_position(s.first_trial as u64);
            pb
        });
        println!(
            "{} [{}]: {} joints ({}), {} samples of {} s, trials {}..{}",
            s.experiment.display(),
            s.controller,
            s.joints.len(),
            s.joints.join(", "),
            s.samples,
            s.period,
            s.first_trial,
            s.trials
        );
        print_header(self.unit);
        if let Some(g) = s.gains {
            println!("{}", g.report(s.period));
        }
        if let Some(v) = s.baseline_settings {
            println!("{} settings for T = {} s (feedback derived from the model): {v}", s.controller, s.period);
        }
        print_warnings(s.warnings);
    }

    fn trial(&mut self, t: &TrialSummary) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(pb) => {
                pb.set_message(format!("max error {:.3e} {}", t.max_abs_error, self.unit));
                pb.inc(1);
            }
            None => print_row(t),
        }
    }

    fn finished(&mut self) {
        if let Some(pb) = self.bar.take() {
            pb.finish_and_clear();
        }
        if self.quiet {
            print_warnings(&std::mem::take(&mut self.warnings));
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_are_plain_where_that_is_shorter() {
        let got: Vec<String> = [1.418, 45.25, 3.6061e-7, 0.01234, 0.0, -2.5e5, 9999.4].map(super::plain).to_vec();
        assert_eq!(got, ["1.418", "45.25", "3.606e-7", "0.01234", "0", "-2.500e5", "9999"]);
    }
}
