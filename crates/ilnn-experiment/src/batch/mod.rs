//! Many runs: sweeps over a grid of settings and suites of controllers on arms (each controller also over its tuning
//! grid), with their spec folders.

pub mod spec_folder;
pub mod suite;
pub mod sweep;
pub mod tune;
