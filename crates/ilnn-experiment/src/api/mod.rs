//! The experiment API: [`Experiment`](experiment::Experiment) (load, run, compare, resume), the comparison of
//! controllers and `validate`.

pub mod comparison;
pub mod experiment;
pub mod validate;
