//! What a controller's build derived from the model and the sample period, for the outputs: what every
//! controller's set-up reports, and apart from it what only the ILNN's ([`IlnnReport`]) or only a
//! baseline's ([`BaselineReport`]) does.

use ilnn_core::{GainChoice, NullSpaceConfig, SampleRateMargin};

use crate::plant::task_path::PathCheck;
use crate::setup::experiment_setup::{BaselineDerivation, RunLoopModel};

/// What building a controller derived from the model and the sample period, for the outputs.
#[derive(Debug, Clone, Default)]
pub struct SetupReport {
    /// The ILNN gains chosen from the model and the sample period (when some gain was not given): the
    /// ILNN's own, or for a baseline those its feedback was derived from.
    pub gains: Option<GainChoice>,
    /// In task space, the damped least-squares IK of the reference: its reach and conditioning
    /// ([`crate::task_path`]; `None` in joint space or where the plant could not answer).
    pub task_path: Option<PathCheck>,
    /// The controller's warnings about the set-up ([`crate::ControllerEntry::warnings`]).
    pub warnings: Vec<String>,
    /// What only the ILNN's set-up derives (`None` for every other controller).
    pub ilnn: Option<IlnnReport>,
    /// What only a baseline's set-up derives (`None` for the ILNN).
    pub baseline: Option<BaselineReport>,
}

/// What the ILNN's set-up derived: its margins, predicted contraction and loop model, and the settings it
/// set from the model.
#[derive(Debug, Clone, Default)]
pub struct IlnnReport {
    /// The sample-rate margin against the plant's true input matrix at the initial posture (`None` where the
    /// linear model does not apply).
    pub margin: Option<SampleRateMargin>,
    /// The margin at the slowest of the postures along the reference its plant's loop is linearised at
    /// ([`crate::plumbing::LOOP_POSTURES`]; `None` on the hand model's loop).
    pub margin_along_path: Option<SampleRateMargin>,
    /// The predicted per-trial contraction of a run's error: that of its loop over the motion's own
    /// frequencies ([`ilnn_core::analysis::plant_gains::band_contraction`]) at the slowest of those postures
    /// (with `margin`).
    pub predicted_contraction: Option<f64>,
    /// The linear loop model as run, kept to model the trials after trial 0 (joint space; with `margin`).
    pub loop_model: Option<RunLoopModel>,
    /// The projection band set around the nominal (when the file gives none).
    pub sv_band: Option<[f64; 2]>,
    /// The deadzone floor `max ε/Λ` (tracked unit), for the summary's not-learning warning.
    pub error_floor: Option<f64>,
    /// Which inertia the `model` nominal inverts, the rigid body's or the control period's, and why
    /// (`setup::period_inertia`; `None` for a nominal of another kind).
    pub nominal: Option<crate::setup::period_inertia::NominalInertia>,
    /// The null-space posture term derived from the model (a task with more joints than tracked
    /// coordinates, when the file gives none; [`crate::plumbing::NULL_SPACE_SEPARATION`]).
    pub null_space: Option<NullSpaceConfig>,
    /// The redundant task law's metric chosen from the model (least norm or least joint acceleration, when
    /// the file gives no `controller.input_weight`; `setup::task_law`).
    pub task_law: Option<crate::setup::task_law::TaskLaw>,
}

/// What a baseline's set-up derived: the baselines' settings with their derived feedback gains.
#[derive(Debug, Clone)]
pub struct BaselineReport {
    /// The baselines' settings with their derived feedback gains.
    pub derivation: BaselineDerivation,
    /// This baseline's own section as JSON, when some of its feedback gains were derived (for the summary
    /// and the console).
    pub settings: Option<serde_json::Value>,
}

impl SetupReport {
    /// The ILNN's figure `f` of its report; `None` for other controllers.
    pub fn ilnn_figure<T>(&self, f: impl FnOnce(&IlnnReport) -> Option<T>) -> Option<T> {
        self.ilnn.as_ref().and_then(f)
    }

    /// A baseline's own section as JSON, when some of its feedback gains were derived.
    pub fn baseline_settings(&self) -> Option<&serde_json::Value> {
        self.baseline.as_ref().and_then(|b| b.settings.as_ref())
    }
}
