//! Umbrella crate: re-exports the core, the baselines and the MuJoCo plants; hosts the cross-crate tests and
//! examples.
pub use ilnn_baselines as baselines;
pub use ilnn_core as core;
pub use ilnn_mujoco as mujoco;
