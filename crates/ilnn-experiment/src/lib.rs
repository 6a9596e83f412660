//! # ilnn-experiment
//!
//! Experiments of the ILNN controller (and the baselines it is compared with) on MuJoCo arms, as a Rust
//! API: load an experiment file (TOML, `docs/config.md`) or build one in code, run it in memory or saving
//! its outputs, compare controllers, check it without simulating, resume it from a checkpoint. The `ilnn`
//! command is a thin layer over this crate.
//!
//! An integration test of your arm:
//!
//! ```no_run
//! use ilnn_experiment::Experiment;
//!
//! #[test]
//! fn my_arm_tracks_the_motion_after_20_trials() -> Result<(), ilnn_experiment::ExperimentError> {
//!     let outcome = Experiment::from_file("tests/my_arm.toml")?.with_trials(20).run()?;
//!     assert!(!outcome.diverged());
//!     assert!(outcome.final_error().unwrap() < 1e-4, "errors per trial: {:?}", outcome.errors());
//!     Ok(())
//! }
//! ```
//!
//! Nothing is written to disk unless asked ([`Experiment::run_saving`], [`Outcome::write`],
//! [`Comparison::write`]). Divergence is not an error: the outcome says [`Outcome::diverged`], with the trial
//! and sample in its log.

/// The README's Rust examples, compiled as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

mod baseline_entry;
mod baseline_setup;
mod baselines_config;
mod builtin;
mod checkpoint;
mod comparison;
mod controllers;
mod curve;
mod error;
mod execute;
mod experiment;
mod experiment_plant;
mod file;
mod folder_lock;
mod given;
mod ilnn_entry;
mod ilnn_setup;
mod input_detail;
mod journal;
mod kind;
mod loaded;
#[cfg(feature = "mujoco")]
mod model_cache;
mod model_nominal;
mod observer;
mod out_dir;
mod outcome;
mod output;
mod paths;
mod plain_terms;
mod plant_loop;
mod plot;
mod registry;
pub mod run_folder;
mod runnable;
mod saving;
mod setup;
mod spec_folder;
mod suite;
mod summary;
mod sweep;
mod table_edits;
pub mod task_path;
mod toml_keys;
mod trace_csv;
mod tracked;
mod validate;

// The experiment API: what a user's test, tool or controller crate needs. The building blocks the `ilnn`
// command and the Python package assemble it from are in [`plumbing`]; the common few in [`prelude`].
pub use baseline_entry::BaselineEntry;
pub use baselines_config::BaselinesConfig;
pub use comparison::Comparison;
pub use curve::{Curve, read_curve};
pub use error::{ExperimentError, InputError, InputKind, Result};
pub use experiment::{Experiment, resume, resume_with};
pub use experiment_plant::{ExperimentPlant, PlantFactory, PlantQueryError, PlantSource, inverse_mass};
pub use file::{ExperimentConfig, InitialState, OutputConfig, PlantBackend, PlantConfig, TaskConfig};
pub use given::Given;
pub use kind::ControllerKind;
pub use loaded::LoadedExperiment;
pub use observer::{Observer, Silent, Started};
pub use outcome::Outcome;
pub use registry::{BuildContext, ControllerEntry, Registry};
pub use runnable::{Runnable, Timed};
pub use setup::{Built, Setup, SetupReport};
pub use suite::{CellRecord, SUITE_COLUMNS, Suite, SuiteArm, SuiteCell, SuiteFile, SuiteSpec};
pub use summary::{
    CONTRACTION_MIN_PAIRS, CONTRACTION_TOLERANCE, FailureInfo, MeasuredContraction, NOT_LEARNING_ABOVE_FLOOR,
    NOT_LEARNING_TRIALS, RunInfo, SegmentalInfo, Summary, Timing,
};
pub use sweep::{Grid, PointRecord, PointStatus, Sweep, SweepSpec};
pub use tracked::Tracked;
pub use validate::{validate, validate_with};

/// The few names most uses need: `use ilnn_experiment::prelude::*;`.
///
/// ```
/// use ilnn_experiment::prelude::*;
/// let text = "[plant]\nbackend = \"analytic\"\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.2\n\
///             start = [0.0, 0.0]\ngoal = [0.05, 0.0]";
/// let outcome: Outcome = Experiment::from_toml(text, ".").unwrap().with_trials(2).run().unwrap();
/// assert_eq!(outcome.errors().unwrap().len(), 2);
/// ```
pub mod prelude {
    pub use crate::{
        BaselineEntry, Comparison, ControllerEntry, ControllerKind, Experiment, ExperimentConfig, ExperimentError,
        ExperimentPlant, GainOverrides, Observer, Outcome, Registry, Silent,
    };
}

/// The building blocks the `ilnn` command and the Python package assemble experiments from: set-up steps,
/// the run loop, checkpoints, the trial journal, output writers and plots. Stable enough to build tools on,
/// but most uses need only the crate root.
pub mod plumbing {
    pub use crate::baseline_setup::{derive_baselines, ilnn_gain_choice};
    pub use crate::checkpoint::{
        Checkpoint, CheckpointSink, check_against, checkpoint_bytes, file_sha256, parse_checkpoint, read_checkpoint,
        relative_base, write_checkpoint,
    };
    pub use crate::controllers::build;
    pub use crate::curve::{CURVE_POINTS, CurveBuilder};
    pub use crate::execute::{Executed, Execution, execute};
    pub use crate::folder_lock::FolderLock;
    pub use crate::ilnn_setup::{
        GAIN_POSTURES, IlnnDerived, NULL_SPACE_SEPARATION, build_ilnn, ilnn_settings, record_gains,
    };
    pub use crate::input_detail::InputDetail;
    pub use crate::journal::{JournalMark, TrialJournal, for_each_trial, read_trials, trials_csv};
    #[cfg(feature = "mujoco")]
    pub use crate::model_cache::ModelCache;
    pub use crate::out_dir::{OutDir, write_atomic};
    pub use crate::output::{write_outputs, write_run};
    pub use crate::plain_terms::plain_terms;
    pub use crate::plant_loop::{HAND_MODEL_AGREES, LINEARISE_STEPS, LOOP_POSTURES};
    pub use crate::plot::{Panel, learning_curve_grid, learning_curves, path_plot, trace_plots};
    pub use crate::setup::{BaselineDerivation, RunLoopModel, in_file, setup, setup_with};
    pub use crate::summary::SummaryContext;
    pub use crate::sweep::{shard_points, sorted, split_values};
    pub use crate::table_edits::apply_override;
    pub use crate::trace_csv::trace_csv;
}

/// ilnn-baselines, re-exported: every built-in baseline, its config and its learned state.
pub use ilnn_baselines as baselines;
pub use ilnn_baselines::{PdIlcState, RbfState};
/// ilnn-core, re-exported: one dependency gives the whole API.
pub use ilnn_core as core;
pub use ilnn_core::{GainOverrides, Gains, IlnnConfig, IlnnState, ReferenceSpec};
/// ilnn-mujoco, re-exported.
pub use ilnn_mujoco as mujoco;
