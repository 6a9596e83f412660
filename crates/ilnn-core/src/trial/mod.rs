//! The trial: the [`Controller`](controller::Controller) and [`Learner`](controller::Learner) interface every
//! controller implements, the [`Baseline`](baseline::Baseline) interface a compared controller adds, the
//! runner that drives plant and controller together ([`runner`]), the segmental [`schedule`] of which part of
//! a trial runs, the [`safeguard`] of a learning run, the [`stop_flag`] that stops it from another thread, and the plain-data logs and figures of merit of trials ([`log`], [`trial_stats`],
//! [`metrics`]).

pub mod baseline;
pub mod controller;
pub mod log;
pub mod metrics;
pub mod runner;
pub mod safeguard;
pub mod schedule;
pub mod stop_flag;
pub mod trial_stats;
