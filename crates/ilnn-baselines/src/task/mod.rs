//! Baselines that also track a task frame: operational-space control with the exact model and PD through
//! `Jᵀ` (`task_frame` holds what the two share).

pub mod osc;
pub mod task_frame;
pub mod task_pd;

pub use osc::{Osc, OscConfig, OscSettings};
pub use task_frame::{NULL_SPACE_SEPARATION, TaskSettings};
pub use task_pd::{PROJECTION_DAMPING, TaskPd, TaskPdConfig, TaskPdSettings};
