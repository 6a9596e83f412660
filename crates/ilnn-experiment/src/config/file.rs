//! Experiment files (TOML): plain data, every key documented in `docs/config.md`, unknown keys rejected.

use ilnn_core::trial::safeguard::SafeguardConfig;
use ilnn_core::{IlnnConfig, ReferenceSpec, SegmentalConfig, TraceSelect};
use ilnn_mujoco::MujocoPlantOptions;
use serde::{Deserialize, Serialize};

use crate::config::baselines_config::BaselinesConfig;

/// Which simulator runs the plant (`[plant] backend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantBackend {
    /// MuJoCo, on the MJCF or URDF file `model` (the default).
    #[default]
    Mujoco,
    /// The analytic two-link arm of `ilnn_core::plants::analytic` (joints `shoulder`, `elbow`), with the parameters
    /// of `[plant.analytic]`; no model file, no MuJoCo.
    Analytic,
    /// A plant given in code ([`crate::Experiment::with_plant`]): no model file.
    External,
}

impl PlantBackend {
    fn is_mujoco(&self) -> bool {
        *self == PlantBackend::Mujoco
    }
}

/// The plant section (`[plant]`): the backend, the model file, the plant's options, and whether the
/// reference's velocities are made consistent with the integrator.
///
/// In a file the options are keys of `[plant]` itself (`[plant] model = "arm.xml"`, `control_period = 0.002`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantConfig {
    /// The simulator (`"mujoco"` or `"analytic"`). Default `"mujoco"`.
    #[serde(skip_serializing_if = "PlantBackend::is_mujoco")]
    pub backend: PlantBackend,
    /// MJCF (`.xml`) or URDF (`.urdf`) file, relative to the experiment file. Required with the MuJoCo
    /// backend; none with the analytic one.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub model: String,
    /// Give the reference velocity samples that the integrator's sampled kinematics can follow
    /// (`Reference::make_velocity_consistent`; no change with RK4). Joint space only. Default true.
    pub consistent_velocity: bool,
    /// Every other key: joints, control period, physics overrides, disturbances, torque limits, payload,
    /// actuators, integrator (units and defaults in [`MujocoPlantOptions`]).
    #[serde(flatten)]
    pub options: MujocoPlantOptions,
    /// `[plant.analytic]`: the analytic arm's parameters (backend `"analytic"`; defaults as
    /// [`ilnn_core::TwoLinkParams`]). `control_period`, when given, is its sample period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub analytic: Option<ilnn_core::TwoLinkParams>,
}

impl<'de> Deserialize<'de> for PlantConfig {
    /// `model` and `consistent_velocity`, then the remaining keys as [`MujocoPlantOptions`] (which rejects
    /// unknown keys).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut t = toml::Table::deserialize(d)?;
        let backend = match t.remove("backend") {
            None => PlantBackend::Mujoco,
            Some(v) => {
                PlantBackend::deserialize(v).map_err(|e| D::Error::custom(format!("`backend`: {}", e.message())))?
            }
        };
        let analytic = match t.remove("analytic") {
            None => None,
            Some(v) => Some(
                ilnn_core::TwoLinkParams::deserialize(v)
                    .map_err(|e| D::Error::custom(format!("`analytic`: {}", e.message())))?,
            ),
        };
        let model = match t.remove("model") {
            Some(toml::Value::String(s)) => s,
            Some(v) => return Err(D::Error::custom(format!("invalid type: {}, expected a string", v.type_str()))),
            None if backend != PlantBackend::Mujoco => String::new(),
            None => return Err(D::Error::missing_field("model")),
        };
        let consistent_velocity = match t.remove("consistent_velocity") {
            None => true,
            Some(toml::Value::Boolean(b)) => b,
            Some(v) => return Err(D::Error::custom(format!("invalid type: {}, expected a boolean", v.type_str()))),
        };
        let options =
            MujocoPlantOptions::deserialize(toml::Value::Table(t)).map_err(|e| {
                // The keys of `[plant]` are the options' and these two.
                D::Error::custom(e.message().replace(
                    "expected one of ",
                    "expected one of `backend`, `model`, `consistent_velocity`, `analytic`, ",
                ))
            })?;
        Ok(Self { backend, model, consistent_velocity, options, analytic })
    }
}

/// The initial state (`[initial]`); default: the reference's first sample, at its velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// Joint positions, rad. Default: `q_d(0)` (joint space); required in task space.
    #[serde(default)]
    pub q: Vec<f64>,
    /// Joint velocities, rad/s. Default zero.
    #[serde(default)]
    pub qd: Vec<f64>,
}

/// Task-space tracking (`[task]`): the reference is the path of the end effector, a site or a point of a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// The end effector's site (e.g. `tip`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site: Option<String>,
    /// Or the body it is on, for models with no site at the hand (`ilnn inspect` lists the bodies).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// With `body`: the point tracked, in the body's frame, m. Default `[0, 0, 0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// The tracked coordinates: world axes of its position, `["x", "z"]` for an arm in the x-z plane,
    /// `["x", "y", "z"]`; and of its orientation, `"rx"`, `"ry"`, `"rz"`: the components (world axes, rad) of
    /// the rotation vector `φ` that turns the frame from its orientation at `[initial] q` to its orientation
    /// now, `R = exp(φ^) R_0` (`["x", "y", "z", "rx", "ry", "rz"]` is the whole pose).
    pub axes: Vec<String>,
    /// The reference gives displacements from the site's initial position (so every trial starts on the
    /// path). Default true. (Orientations are always rotation vectors from the initial orientation.)
    #[serde(default = "yes")]
    pub relative: bool,
}

fn yes() -> bool {
    true
}

/// The output section (`[output]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Which trials keep full traces (`none`, `first_last`, `all`). Default `first_last`.
    pub traces: TraceSelect,
    /// Write the learned state (`state.json`). Default true.
    pub save_state: bool,
    /// Save a checkpoint (`checkpoint.json`: learned state, schedule, trials so far) before the first trial,
    /// every this many trials and at the end; 0: only before the first and at the end. Default 10.
    pub checkpoint_every: usize,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self { traces: TraceSelect::FirstLast, save_state: true, checkpoint_every: 10 }
    }
}

fn default_trials() -> usize {
    60
}

fn default_divergence_limit() -> f64 {
    10.0
}

/// An experiment: the content of an experiment file (TOML), every key documented in `docs/config.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Trials to run. Default 60.
    #[serde(default = "default_trials")]
    pub trials: usize,
    /// A tracking error above this is divergence, rad. Default 10.
    #[serde(default = "default_divergence_limit")]
    pub divergence_limit: f64,
    /// The plant.
    pub plant: PlantConfig,
    /// The desired trajectory.
    pub reference: ReferenceSpec,
    /// The ILNN controller. Default: every ILNN default.
    #[serde(default)]
    pub controller: IlnnConfig,
    /// Segmental training. Default: off.
    #[serde(default)]
    pub segmental: Option<SegmentalConfig>,
    /// Initial state of every trial. Default: `x_d(0)`.
    #[serde(default)]
    pub initial: Option<InitialState>,
    /// Task-space tracking of a site; absent: joint space.
    #[serde(default)]
    pub task: Option<TaskConfig>,
    /// Measurement noise and initial-state errors (seeded). Default: none.
    #[serde(default)]
    pub scenario: Option<ilnn_core::Scenario>,
    /// Baselines for `ilnn compare`.
    #[serde(default)]
    pub baselines: BaselinesConfig,
    /// Outputs.
    #[serde(default)]
    pub output: OutputConfig,
    /// The learning run's safeguard against an error that grows back (not in the paper). Default: on.
    #[serde(default, skip_serializing_if = "SafeguardConfig::is_default")]
    pub safeguard: SafeguardConfig,
}

impl PlantConfig {
    /// The plant of `model` (MJCF `.xml` or URDF `.urdf`, relative to the experiment's folder) with every
    /// other key at its default.
    pub fn new(model: impl Into<String>) -> Self {
        Self {
            backend: PlantBackend::Mujoco,
            model: model.into(),
            consistent_velocity: true,
            options: MujocoPlantOptions::default(),
            analytic: None,
        }
    }
}

impl PlantConfig {
    /// The analytic two-link arm with `params` (`[plant] backend = "analytic"`), every other key at its
    /// default.
    pub fn analytic(params: ilnn_core::TwoLinkParams) -> Self {
        Self { backend: PlantBackend::Analytic, model: String::new(), analytic: Some(params), ..Self::new("") }
    }
}

impl ExperimentConfig {
    /// An experiment of `plant` tracking `reference` with every other key at its default (as a file with
    /// only `[plant]` and `[reference]`).
    pub fn new(plant: PlantConfig, reference: ReferenceSpec) -> Self {
        Self {
            trials: default_trials(),
            divergence_limit: default_divergence_limit(),
            plant,
            reference,
            controller: IlnnConfig::default(),
            segmental: None,
            initial: None,
            task: None,
            scenario: None,
            baselines: BaselinesConfig::default(),
            output: OutputConfig::default(),
            safeguard: SafeguardConfig::default(),
        }
    }
}
