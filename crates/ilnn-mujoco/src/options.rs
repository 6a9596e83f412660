//! The options of a MuJoCo plant as plain serde data: joints, sample period, physics overrides,
//! disturbances, payloads, actuators, integrator.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Options of a [`MujocoPlant`](crate::MujocoPlant) (plain data; the keys of an experiment file's `[plant]` besides `model`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MujocoPlantOptions {
    /// Controlled joints by name, in order. Default: every joint driven by a motor actuator.
    pub joints: Option<Vec<String>>,
    /// Control (sample) period `T`, s; a whole multiple of the timestep. Default: the model timestep.
    pub control_period: Option<f64>,
    /// Override the model's gravity, m/s². Default: the model's.
    pub gravity: Option<[f64; 3]>,
    /// Override the model's timestep, s. Default: the model's.
    pub timestep: Option<f64>,
    /// Disable contacts. Default false.
    pub disable_contacts: bool,
    /// Torque disturbances `a sin(2π f t + φ)` added on the controlled joints (`qfrc_applied`) at every
    /// MuJoCo step. Default none.
    pub disturbance: Vec<SinusoidalTorque>,
    /// Task space: track a site's position instead of the joints (an experiment's `[task]`, not a `[plant]`
    /// key). Default: joint space.
    #[serde(skip)]
    pub task: Option<TaskSpace>,
    /// Torque limits per controlled joint (or one broadcast), N·m: `ctrlrange = ±limit / gear`, replacing
    /// the model's. Default: the model's ctrlrange.
    pub torque_limits: Option<Vec<f64>>,
    /// Mass added to a body from a given trial on. Default none.
    pub payload: Option<Payload>,
    /// `model`: the controlled joints need the model's own `<motor>`s; `motors`: torque motors are added to
    /// joints without one and replace position/velocity/general actuators on them. Default `model`.
    pub actuators: ActuatorMode,
    /// Override the model's integrator (`euler`, `rk4`, `implicit`, `implicitfast`). Default: the model's.
    pub integrator: Option<Integrator>,
    /// URDF only: the folders of ROS packages for `package://` URIs, by name (relative to the experiment
    /// file). Default none: `ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH` and the URDF's own ancestors are searched
    /// (`docs/own-arm.md`, "From ROS").
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub packages: BTreeMap<String, PathBuf>,
    /// URDF only: which geometry is loaded. Default `all`.
    #[serde(skip_serializing_if = "MeshSelect::is_default")]
    pub meshes: MeshSelect,
}

/// Which geometry of a URDF is loaded (`[plant] meshes`). The dynamics come from `<inertial>` either way.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshSelect {
    /// Visual and collision geometry.
    #[default]
    All,
    /// Collision geometry only (no visual meshes to read).
    Collision,
    /// No geometry at all: for broken or missing mesh files.
    None,
}

impl MeshSelect {
    fn is_default(&self) -> bool {
        *self == MeshSelect::All
    }
}

impl MujocoPlantOptions {
    /// The URDF import options of these plant options.
    pub fn urdf(&self) -> UrdfOptions {
        UrdfOptions { packages: self.packages.clone(), meshes: self.meshes }
    }
}

/// MuJoCo's integrators (`[plant] integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Semi-implicit Euler (MuJoCo's default).
    Euler,
    /// Fourth-order Runge-Kutta.
    Rk4,
    /// Implicit in velocity.
    Implicit,
    /// Implicit in velocity, without the Coriolis derivatives.
    Implicitfast,
}

/// A payload: `mass` kg added to body `body` (at its centre of mass) from trial `from_trial` on, by
/// editing the compiled model (no file is changed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// The body.
    pub body: String,
    /// Added mass, kg (may be negative, not below zero in all).
    pub mass: f64,
    /// First trial (0-based) with the payload.
    pub from_trial: usize,
}

/// Task-space tracking: the state is `x = [p; ṗ; q; q̇]`, with `p` the chosen world axes of the end
/// effector's position, followed by the controlled joints' positions and velocities. The end effector is a
/// site of the model, or a point of a body (`body`, at `offset` in the body's frame: for models with no
/// site at the hand; [`TASK_SITE`] is added there when the model loads).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpace {
    /// The end effector's site, when the model has one (e.g. `tip`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site: Option<String>,
    /// Or the body the end effector is on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    /// With `body`: the point tracked, in the body's frame, m. Default `[0, 0, 0]` (the body's origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// The tracked coordinates: world axes of its position, `x`, `y`, `z`, and components of its orientation
    /// `rx`, `ry`, `rz`: the rotation vector `φ` (world axes, rad) with `R = exp(φ^) R_0`, `R_0` the frame's
    /// orientation at `origin`.
    pub axes: Vec<String>,
    /// The joint posture (rad per controlled joint) whose frame orientation `R_0` is the origin of the
    /// rotation coordinates. Default: the model's `qpos0`. (An experiment sets it to `[initial] q`.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<Vec<f64>>,
}

/// The name of the site added at `[task] body` + `offset` when the model loads.
pub const TASK_SITE: &str = "ilnn_task_frame";

impl TaskSpace {
    /// Track site `site` along `axes`.
    pub fn at_site(site: &str, axes: &[&str]) -> Self {
        Self {
            site: Some(site.into()),
            body: None,
            offset: None,
            axes: axes.iter().map(|a| a.to_string()).collect(),
            origin: None,
        }
    }

    /// Track the point `offset` (m, in the body's frame) of body `body` along `axes`.
    pub fn at_body(body: &str, offset: [f64; 3], axes: &[&str]) -> Self {
        Self {
            site: None,
            body: Some(body.into()),
            offset: Some(offset),
            axes: axes.iter().map(|a| a.to_string()).collect(),
            origin: None,
        }
    }

    /// The site the plant tracks (the model's, or [`TASK_SITE`] for a body), or the error naming the keys:
    /// exactly one of `site` and `body`, `offset` only with `body`, every offset finite.
    pub fn site_name(&self) -> Result<&str, crate::MujocoError> {
        let invalid = |key: &str, reason: &str| crate::MujocoError::Invalid { key: key.into(), reason: reason.into() };
        match (&self.site, &self.body) {
            (Some(_), Some(_)) => Err(invalid("task.body", "give the end effector as `site` or as `body`, not both")),
            (None, None) => Err(invalid(
                "task.site",
                "name the end effector: `site = \"...\"`, or `body = \"...\"` with an optional `offset` in its frame \
                 (`ilnn inspect` lists the model's sites and bodies)",
            )),
            (Some(_), None) if self.offset.is_some() => {
                Err(invalid("task.offset", "`offset` applies to `body`; a site is its own point"))
            }
            (Some(site), None) => Ok(site),
            (None, Some(_)) if self.offset.is_some_and(|o| o.iter().any(|v| !v.is_finite())) => {
                Err(invalid("task.offset", "needs three finite values, m"))
            }
            (None, Some(_)) => Ok(TASK_SITE),
        }
    }
}

/// A torque disturbance `d_j(t) = a_j sin(2π f t + φ)` on each controlled joint (N·m, Hz, rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidalTorque {
    /// Amplitude per controlled joint, N·m.
    pub amplitude: Vec<f64>,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Phase, rad. Default 0.
    #[serde(default)]
    pub phase: f64,
    /// Draw the phase anew for every trial (uniform in [0, 2π), seeded by `seed` and the trial), so the
    /// disturbance differs from trial to trial. Default false.
    #[serde(default)]
    pub random_phase: bool,
    /// Seed of the per-trial phases. Default 0.
    #[serde(default)]
    pub seed: u64,
}

/// Which actuators drive the controlled joints (`[plant] actuators`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorMode {
    /// The model's own motors: every controlled joint needs a `<motor>` (gain fixed, no bias, no dynamics).
    #[default]
    Model,
    /// Torque motors on the controlled joints: joints without an actuator get one, and position, velocity
    /// or general actuators on them become motors (gear 1). Limits: the joint's `actuatorfrcrange`, else
    /// the replaced actuator's `forcerange`, else none (`plant.torque_limits` overrides all). Motors that
    /// are already there, and actuators on other joints or tendons, are left as they are.
    Motors,
}

/// How a URDF is imported: where its packages are and which geometry to keep.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UrdfOptions {
    /// `package://` folders by name (absolute, or relative to the working directory).
    pub packages: BTreeMap<String, PathBuf>,
    /// Which geometry is kept.
    pub meshes: MeshSelect,
}

/// Whether `path` names a URDF (by its extension, in any case).
pub fn is_urdf(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}
