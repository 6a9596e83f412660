//! # ilnn-mujoco
//!
//! MuJoCo plants for `ilnn-core`: MJCF and URDF arms driven by torque through motor actuators. MuJoCo only
//! implements the core's [`ilnn_core::Plant`] (and [`ilnn_core::ArmDynamics`] for model-based baselines);
//! the controller and the trial loop stay in the core.

pub mod error;
pub mod log;
pub mod model;
pub mod options;
pub mod plant;
pub mod ros_packages;
pub mod urdf_import;

pub use error::MujocoError;
pub use log::{capture_mujoco_log, take_mujoco_log};
pub use model::{
    ActuatorMode, ControlledJoint, ModelSource, UrdfJoint, controlled_joints, is_urdf, joint_names, load_model,
    load_model_for, load_model_with, load_scene, urdf_joints,
};
pub use options::{Integrator, MeshSelect, MujocoPlantOptions, Payload, SinusoidalTorque, TaskSpace, UrdfOptions};
pub use plant::MujocoPlant;
pub use ros_packages::PackageSearch;
pub use urdf_import::{MeshNote, UrdfImport, import_urdf};

/// mujoco-rs, re-exported so that users never mix versions.
pub use mujoco_rs;
