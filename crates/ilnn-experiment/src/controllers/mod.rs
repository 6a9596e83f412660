//! The controllers an experiment can run: the [`Registry`](registry::Registry) of entries, the built
//! controller ([`Built`](built::Built)) and what a run needs of it ([`Runnable`](runnable::Runnable)), the
//! ILNN's and the baselines' entries, and the baselines' derived feedback (`baseline_setup`).

pub mod baseline_entry;
pub mod baseline_setup;
pub mod build;
pub mod built;
pub mod builtin;
pub mod ilnn_entry;
pub mod registry;
pub mod runnable;
