//! # ilnn-mujoco
//!
//! MuJoCo plants for `ilnn-core`: MJCF and URDF arms driven by torque through motor actuators. MuJoCo only
//! implements the core's [`ilnn_core::Plant`] (and [`ilnn_core::ArmDynamics`] for model-based baselines);
//! the controller and the trial loop stay in the core.

pub mod error;
#[cfg(feature = "sim")]
pub mod kinematic_tree;
#[cfg(feature = "sim")]
pub mod log;
#[cfg(feature = "sim")]
pub mod model;
pub mod options;
#[cfg(feature = "sim")]
pub mod plant;
#[cfg(feature = "sim")]
mod plant_setup;
#[cfg(feature = "sim")]
mod probe;
#[cfg(feature = "sim")]
pub mod ros_packages;
#[cfg(feature = "sim")]
mod task_coordinates;
#[cfg(feature = "sim")]
pub mod urdf_import;

pub use error::MujocoError;
#[cfg(feature = "sim")]
pub use kinematic_tree::{joints_moving_body, joints_moving_site};
#[cfg(feature = "sim")]
pub use log::{capture_mujoco_log, take_mujoco_log};
#[cfg(feature = "sim")]
pub use model::{
    ControlledJoint, ModelSource, UrdfJoint, controlled_joints, joint_names, load_model, load_model_for,
    load_model_with, load_scene, urdf_joints,
};
pub use options::{
    ActuatorMode, Integrator, MeshSelect, MujocoPlantOptions, Payload, SinusoidalTorque, TASK_SITE, TaskSpace,
    UrdfOptions, is_urdf,
};
#[cfg(feature = "sim")]
pub use plant::MujocoPlant;
#[cfg(feature = "sim")]
pub use ros_packages::PackageSearch;
#[cfg(feature = "sim")]
pub use urdf_import::{MeshNote, UrdfImport, import_urdf};

/// mujoco-rs, re-exported so that users never mix versions.
#[cfg(feature = "sim")]
pub use mujoco_rs;
