//! What an experiment starts from and what a controller's build derives from the model and the sample
//! period: the plant, reference and initial state ([`Setup`](experiment_setup::Setup)), whether the arm can do
//! the motion (`feasibility`), the set-up report, the
//! ILNN's gains, nominal, task law and loop model (`ilnn_setup`, `model_nominal`, `period_inertia`,
//! `task_law`, `plant_loop`).

pub mod experiment_setup;
pub mod feasibility;
pub mod ilnn_setup;
pub mod model_nominal;
pub mod period_inertia;
pub mod plant_loop;
pub mod report;
pub mod task_law;
pub mod task_loop;
