//! The probe: a second `mjData` of the plant's model, put at a posture to answer queries (mass matrix, bias
//! forces, Jacobians, a site's pose) without touching the simulation.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::model::ControlledJoint;

/// Put `q` and `q̇` (zero when `None`) of the controlled joints into `probe`, the others at `qpos0` and at
/// rest, and compute the position- and velocity-dependent quantities (`mj_fwdPosition`, `mj_fwdVelocity`:
/// mass matrix and bias forces, no actuation or constraint solve).
pub(crate) fn probe_at(probe: &mut MjData<Arc<MjModel>>, joints: &[ControlledJoint], q: &[f64], qd: Option<&[f64]>) {
    let model = probe.model_clone();
    probe.qpos_mut().copy_from_slice(model.qpos0());
    probe.qvel_mut().fill(0.0);
    for (j, cj) in joints.iter().enumerate() {
        probe.qpos_mut()[cj.qpos_adr] = q[j];
        probe.qvel_mut()[cj.dof_adr] = qd.map_or(0.0, |v| v[j]);
    }
    probe.fwd_position();
    probe.fwd_velocity();
}
