//! Many runs: sweeps over a grid of settings and suites of controllers on arms, with their spec folders.

pub mod spec_folder;
pub mod suite;
pub mod sweep;
