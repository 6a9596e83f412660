//! Errors of the MuJoCo plant. Each names the file, joint or value at fault and how to fix it.

use thiserror::Error;

impl MujocoError {
    /// The experiment-file key the error is about, where there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            MujocoError::ModelNotFound { .. }
            | MujocoError::ModelLoad { .. }
            | MujocoError::Urdf { .. }
            | MujocoError::Inertial { .. } => Some("plant.model"),
            MujocoError::PackageNotFound { .. } => Some("plant.packages"),
            MujocoError::Mesh { .. } => Some("plant.meshes"),
            MujocoError::UnknownJoint { .. }
            | MujocoError::DuplicateJoint { .. }
            | MujocoError::UnsupportedJoint { .. }
            | MujocoError::NoActuator { .. }
            | MujocoError::NotMotor { .. }
            | MujocoError::NoControlledJoints => Some("plant.joints"),
            MujocoError::ControlPeriod { .. } => Some("plant.control_period"),
            MujocoError::UnknownBody { .. } => Some("plant.payload.body"),
            MujocoError::Invalid { key, .. } => Some(key),
            MujocoError::SingularMass { .. } => None,
        }
    }
}

/// An error while loading or configuring a MuJoCo plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MujocoError {
    /// The model file does not exist.
    #[error(
        "model file `{path}` not found; check the `model` path (relative paths are taken from the experiment file's folder)"
    )]
    ModelNotFound {
        /// The path as given.
        path: String,
    },
    /// MuJoCo could not load the model.
    #[error("MuJoCo could not load `{path}`: {message}")]
    ModelLoad {
        /// The file (or `<string>`).
        path: String,
        /// MuJoCo's message.
        message: String,
    },
    /// The URDF could not be read.
    #[error("could not read URDF `{path}`: {message}")]
    Urdf {
        /// The file.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A link of a URDF that moves has no mass, a negative mass or an inertia that is not positive definite.
    #[error("`{path}`: {message}")]
    Inertial {
        /// The URDF.
        path: String,
        /// The link.
        link: String,
        /// What is wrong and what is needed.
        message: String,
    },
    /// A `package://` URI of a URDF resolves nowhere.
    #[error(
        "mesh `{uri}` of link `{link}`: package `{package}` not found; looked in: {searched}; name its folder with `[plant] packages = {{ {package} = \"path/to/{package}\" }}` (relative to the experiment file), or set `meshes = \"none\"` to run on the `<inertial>`s alone"
    )]
    PackageNotFound {
        /// The URI.
        uri: String,
        /// The link whose mesh it is.
        link: String,
        /// The package name.
        package: String,
        /// Every place looked at, in order.
        searched: String,
    },
    /// A mesh file of a URDF cannot be read.
    #[error(
        "mesh `{uri}` of link `{link}`: {message}; fix or replace the file, or set `[plant] meshes = \"collision\"` (no visual meshes) or `\"none\"` (no geometry: the dynamics come from the `<inertial>`s)"
    )]
    Mesh {
        /// The URI as the URDF gives it.
        uri: String,
        /// The link whose mesh it is.
        link: String,
        /// Why it cannot be read.
        message: String,
    },
    /// A controlled joint is not in the model.
    #[error("joint `{joint}` is not in the model; its joints are: {available}")]
    UnknownJoint {
        /// The name given.
        joint: String,
        /// Joints the model has.
        available: String,
    },
    /// A controlled joint is named more than once.
    #[error("joint `{joint}` is named twice in `joints`; list each controlled joint once")]
    DuplicateJoint {
        /// The joint.
        joint: String,
    },
    /// A controlled joint is not a hinge or slide joint.
    #[error("joint `{joint}` is a {kind} joint; only hinge and slide joints can be controlled")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A controlled joint has no motor actuator.
    #[error(
        "joint `{joint}` has no motor actuator; set `[plant] actuators = \"motors\"` to add one, or add `<motor joint=\"{joint}\" gear=\"1\"/>` to the model"
    )]
    NoActuator {
        /// The joint.
        joint: String,
    },
    /// The actuator of a controlled joint is not a plain torque motor.
    #[error(
        "actuator `{actuator}` of joint `{joint}` is not a torque motor (it has gain, bias or dynamics); set `[plant] actuators = \"motors\"` to replace it by one"
    )]
    NotMotor {
        /// The joint.
        joint: String,
        /// The actuator.
        actuator: String,
    },
    /// The mass matrix of the controlled joints is singular, so the model gives no input matrix `M⁻¹`.
    #[error(
        "the mass matrix of the controlled joints is singular at q = {posture}: give every controlled joint's \
         subtree mass or `armature`, or give `controller.nominal` explicitly"
    )]
    SingularMass {
        /// The posture, rad.
        posture: String,
    },
    /// Nothing to control.
    #[error("the model has no joint driven by a motor actuator; name the controlled joints or add <motor> actuators")]
    NoControlledJoints,
    /// The control period is not a whole multiple of the timestep.
    #[error(
        "control period {period} s is not a whole multiple of the model timestep {timestep} s; choose k·{timestep} s"
    )]
    ControlPeriod {
        /// Requested period.
        period: f64,
        /// Model timestep.
        timestep: f64,
    },
    /// A named body is not in the model.
    #[error("body `{body}` is not in the model")]
    UnknownBody {
        /// The name given.
        body: String,
    },
    /// An option value is out of range.
    #[error("invalid `{key}`: {reason}")]
    Invalid {
        /// The key.
        key: String,
        /// Why.
        reason: String,
    },
}
