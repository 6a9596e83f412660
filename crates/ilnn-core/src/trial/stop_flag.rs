//! A request to stop an experiment, set from another thread (a signal handler, a Python `KeyboardInterrupt`,
//! a GUI) and read by the runner at every sample.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

/// A flag that stops an experiment within one sample of being set: [`run_experiment`] ends the trial under
/// way with [`CoreError::Stopped`] and reports the experiment as interrupted.
///
/// Two flags are equal when they are the same flag.
///
/// ```
/// use std::sync::atomic::{AtomicBool, Ordering};
/// use ilnn_core::StopFlag;
/// static STOP: AtomicBool = AtomicBool::new(false);
/// let flag = StopFlag::new(&STOP);
/// assert!(!flag.is_set());
/// STOP.store(true, Ordering::SeqCst);
/// assert!(flag.is_set());
/// assert_eq!(flag, StopFlag::new(&STOP));
/// ```
///
/// [`run_experiment`]: crate::run_experiment
/// [`CoreError::Stopped`]: crate::CoreError::Stopped
#[derive(Clone, Copy)]
pub struct StopFlag(&'static AtomicBool);

impl StopFlag {
    /// Stop when `flag` is set.
    pub fn new(flag: &'static AtomicBool) -> Self {
        Self(flag)
    }

    /// Whether a stop was asked for (a relaxed load: one instruction, read at every sample).
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl PartialEq for StopFlag {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.0, other.0)
    }
}

impl fmt::Debug for StopFlag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "StopFlag({})", self.is_set())
    }
}
