//! What a controller's build derived from the model and the sample period, for the outputs.

use ilnn_core::SampleRateMargin;

use crate::setup::experiment_setup::{BaselineDerivation, RunLoopModel};

/// What building a controller derived from the model and the sample period, for the outputs.
#[derive(Debug, Clone, Default)]
pub struct SetupReport {
    /// The ILNN's sample-rate margin against the plant's true input matrix at the initial posture (`None`
    /// for other controllers and where the linear model does not apply).
    pub margin: Option<SampleRateMargin>,
    /// The ILNN's margin at the slowest of the postures along the reference its plant's loop is linearised at
    /// ([`crate::plumbing::LOOP_POSTURES`]; `None` on the hand model's loop).
    pub margin_along_path: Option<SampleRateMargin>,
    /// The ILNN's predicted per-trial contraction of a run's error: that of its loop over the motion's own
    /// frequencies ([`ilnn_core::analysis::plant_gains::band_contraction`]) at the slowest of those postures (with
    /// `margin`).
    pub predicted_contraction: Option<f64>,
    /// The ILNN's linear loop model as run, kept to model the trials after trial 0 (joint space; with
    /// `margin`).
    pub loop_model: Option<RunLoopModel>,
    /// The ILNN gains chosen from the model and the sample period (when some gain was not given): the
    /// ILNN's own, or for a baseline those its feedback was derived from.
    pub gains: Option<ilnn_core::GainChoice>,
    /// The projection band set around the nominal (when the file gives none).
    pub sv_band: Option<[f64; 2]>,
    /// The ILNN's deadzone floor `max ε/Λ` (tracked unit), for the summary's not-learning warning.
    pub error_floor: Option<f64>,
    /// The null-space posture term derived from the model (a task with more joints than tracked
    /// coordinates, when the file gives none; [`crate::plumbing::NULL_SPACE_SEPARATION`]).
    pub null_space: Option<ilnn_core::NullSpaceConfig>,
    /// The baselines' settings with their derived feedback gains (a baseline's build).
    pub baselines: Option<BaselineDerivation>,
    /// A baseline's own section as JSON, when some of its feedback gains were derived (for the summary and
    /// the console).
    pub baseline_settings: Option<serde_json::Value>,
    /// In task space, the damped least-squares IK of the reference: its reach and conditioning
    /// ([`crate::plant::task_path`]; `None` in joint space or where the plant could not answer).
    pub task_path: Option<crate::plant::task_path::PathCheck>,
    /// The controller's warnings about the set-up ([`crate::ControllerEntry::warnings`]).
    pub warnings: Vec<String>,
}
