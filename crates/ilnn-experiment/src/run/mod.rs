//! One controller's run: the trial loop over a set-up with checkpoints (`execute`), what a caller sees of it
//! (`observer`), its outcome and its outputs.

pub mod execute;
pub mod observer;
pub mod outcome;
pub mod output;
