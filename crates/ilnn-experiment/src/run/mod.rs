//! One controller's run: the trial loop over a set-up with checkpoints (`execute`), what a caller sees of it
//! (`observer`), the safeguard's side of it (`guard`), its outcome and its outputs.

pub mod execute;
pub mod guard;
pub mod observer;
pub mod outcome;
pub mod output;
