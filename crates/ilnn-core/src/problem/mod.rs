//! The problem: what is tracked and by what. The [`Plant`](plant::Plant) interface (and the rigid-body
//! [`ArmDynamics`](plant::ArmDynamics) a model-based controller asks of it), where its state keeps the
//! tracked coordinates ([`state_layout`]), the desired trajectory ([`reference`](mod@reference), [`reference_spec`],
//! orientations in [`so3`]) and the seeded perturbations of a trial ([`scenario`]). Nothing here knows a
//! controller.

pub mod plant;
pub mod reference;
pub mod reference_spec;
pub mod scenario;
pub mod so3;
pub mod state_layout;
