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

mod api;
mod batch;
mod config;
mod controllers;
mod error;
mod kind;
mod paths;
mod plant;
mod record;
mod run;
mod setup;

// The experiment API: what a user's test, tool or controller crate needs. The building blocks the `ilnn`
// command and the Python package assemble it from are in [`plumbing`]; the common few in [`prelude`].
pub use api::comparison::Comparison;
pub use api::experiment::{BuiltController, Experiment, resume, resume_with};
pub use api::validate::{validate, validate_with};
pub use batch::suite::{CellRecord, SUITE_COLUMNS, Suite, SuiteArm, SuiteCell, SuiteFile, SuiteSpec};
pub use batch::sweep::{Grid, PointRecord, PointStatus, Sweep, SweepSpec};
pub use batch::tune::{TunePoint, tune_edges, tune_grid, tune_overrides};
pub use config::baselines_config::BaselinesConfig;
pub use config::file::{ExperimentConfig, InitialState, OutputConfig, PlantBackend, PlantConfig, TaskConfig};
pub use config::given::Given;
pub use config::loaded::LoadedExperiment;
pub use controllers::baseline_entry::BaselineEntry;
pub use controllers::built::Built;
pub use controllers::registry::{BuildContext, ControllerEntry, Registry};
pub use controllers::runnable::{Runnable, Timed};
pub use error::{ExperimentError, InputError, InputKind, Result};
pub use kind::ControllerKind;
pub use plant::experiment_plant::{ExperimentPlant, PlantFactory, PlantQueryError, PlantSource, inverse_mass};
pub use plant::task_path;
pub use record::curve::{Curve, read_curve};
pub use record::report::write_report;
pub use record::run_folder;
pub use record::safeguard_record::{GuardCheckpoint, safeguard_warning};
pub use record::summary::{
    CONTRACTION_MIN_PAIRS, CONTRACTION_TOLERANCE, FailureInfo, MeasuredContraction, NOT_LEARNING_ABOVE_FLOOR,
    NOT_LEARNING_TRIALS, RunInfo, SegmentalInfo, Summary, Timing,
};
pub use record::tracked::Tracked;
pub use run::observer::{Observer, Silent, Started};
pub use run::outcome::Outcome;
pub use setup::experiment_setup::Setup;
pub use setup::period_inertia::{InertiaReason, NominalInertia};
pub use setup::report::{BaselineReport, IlnnReport, SetupReport, SlowerAboveBand};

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
    pub use crate::batch::sweep::{shard_points, sorted, split_values};
    pub use crate::config::input_detail::InputDetail;
    pub use crate::config::plain_terms::plain_terms;
    pub use crate::config::table_edits::apply_override;
    pub use crate::controllers::baseline_setup::{derive_baselines, ilnn_gain_choice};
    pub use crate::controllers::build::build;
    #[cfg(feature = "mujoco")]
    pub use crate::plant::model_cache::ModelCache;
    pub use crate::record::checkpoint::{
        Checkpoint, CheckpointSink, check_against, checkpoint_bytes, file_sha256, model_sha256, parse_checkpoint,
        read_checkpoint, relative_base, write_checkpoint,
    };
    pub use crate::record::curve::{CURVE_POINTS, CurveBuilder};
    pub use crate::record::folder_lock::FolderLock;
    pub use crate::record::journal::{JournalMark, TrialJournal, for_each_trial, read_trials, trials_csv};
    pub use crate::record::out_dir::{OutDir, write_atomic};
    pub use crate::record::plot::{Panel, learning_curve_grid, learning_curves, path_plot, trace_plots};
    pub use crate::record::summary::SummaryContext;
    pub use crate::record::trace_csv::trace_csv;
    pub use crate::run::execute::{Executed, Execution, execute};
    pub use crate::run::output::{write_outputs, write_run};
    pub use crate::setup::experiment_setup::{BaselineDerivation, RunLoopModel, in_file, setup, setup_with};
    pub use crate::setup::ilnn_setup::{
        GAIN_POSTURES, IlnnDerived, NULL_SPACE_SEPARATION, build_ilnn, ilnn_settings, record_gains,
    };
    pub use crate::setup::plant_loop::{
        HAND_MODEL_AGREES, LINEARISE_STEPS, LOOP_POSTURES, MODEL_POSTURES, SLOW_CONTRACTION,
    };
}

/// ilnn-baselines, re-exported: every built-in baseline, its config and its learned state.
pub use ilnn_baselines as baselines;
pub use ilnn_baselines::{PdIlcState, RbfState};
/// ilnn-core, re-exported: one dependency gives the whole API.
pub use ilnn_core as core;
pub use ilnn_core::{GainOverrides, Gains, IlnnConfig, IlnnState, ReferenceSpec};
/// ilnn-mujoco, re-exported.
pub use ilnn_mujoco as mujoco;
