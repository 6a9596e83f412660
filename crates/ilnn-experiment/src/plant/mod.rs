//! The plant layer: the plant interface an experiment runs ([`ExperimentPlant`](experiment_plant::ExperimentPlant): MuJoCo, the
//! analytic arm or a plant of the user's own), the compiled-model cache, and the reference's IK path in task
//! space.

pub mod experiment_plant;
#[cfg(feature = "mujoco")]
pub mod model_cache;
pub mod task_path;
