//! The set-up of a [`crate::MujocoPlant`] from its options: the simulation options and torque limits written
//! into the model, the payload, the disturbances and the control period checked, and the task frame's site,
//! axes and orientation origin.

use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::error::MujocoError;
use crate::model::ControlledJoint;
use crate::options::{Integrator, MujocoPlantOptions};
use crate::probe::probe_at;
use crate::task_coordinates::{TaskCoordinates, axis_indices};

impl Integrator {
    fn mj(self) -> MjtIntegrator {
        match self {
            Integrator::Euler => MjtIntegrator::mjINT_EULER,
            Integrator::Rk4 => MjtIntegrator::mjINT_RK4,
            Integrator::Implicit => MjtIntegrator::mjINT_IMPLICIT,
            Integrator::Implicitfast => MjtIntegrator::mjINT_IMPLICITFAST,
        }
    }
}

/// `plant.gravity`, `timestep`, `integrator` and `disable_contacts` into the model's options.
pub(crate) fn apply_simulation_options(model: &mut MjModel, opts: &MujocoPlantOptions) -> Result<(), MujocoError> {
    if let Some(g) = opts.gravity {
        if g.iter().any(|v| !v.is_finite()) {
            return Err(MujocoError::Invalid { key: "plant.gravity".into(), reason: "must be finite".into() });
        }
        model.opt_mut().gravity = g;
    }
    if let Some(dt) = opts.timestep {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(MujocoError::Invalid { key: "plant.timestep".into(), reason: "must be positive".into() });
        }
        model.opt_mut().timestep = dt;
    }
    if let Some(i) = opts.integrator {
        model.opt_mut().integrator = i.mj() as i32;
    }
    if opts.disable_contacts {
        model.opt_mut().disableflags |= MjtDisableBit::mjDSBL_CONTACT as i32;
    }
    Ok(())
}

/// `plant.torque_limits` (one value, or one per controlled joint, N·m) as the actuators' control ranges.
pub(crate) fn apply_torque_limits(
    model: &mut MjModel,
    joints: &[ControlledJoint],
    lim: &[f64],
) -> Result<(), MujocoError> {
    let lim = match lim.len() {
        1 => vec![lim[0]; joints.len()],
        n if n == joints.len() => lim.to_vec(),
        n => {
            return Err(MujocoError::Invalid {
                key: "plant.torque_limits".into(),
                reason: format!("has {n} values, expected 1 or {} (one per controlled joint)", joints.len()),
            });
        }
    };
    if lim.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(MujocoError::Invalid { key: "plant.torque_limits".into(), reason: "must be positive N·m".into() });
    }
    for (cj, l) in joints.iter().zip(&lim) {
        model.actuator_ctrlrange_mut()[cj.actuator] = [-l / cj.torque_per_ctrl.abs(), l / cj.torque_per_ctrl.abs()];
        model.actuator_ctrllimited_mut()[cj.actuator] = true;
    }
    Ok(())
}

/// `plant.payload` as (body id, added mass, from trial).
pub(crate) fn payload_of(
    model: &MjModel,
    opts: &MujocoPlantOptions,
) -> Result<Option<(usize, f64, usize)>, MujocoError> {
    let Some(p) = &opts.payload else { return Ok(None) };
    let id = model
        .name_to_id(MjtObjBase::mjOBJ_BODY, &p.body)
        .ok_or_else(|| MujocoError::UnknownBody { body: p.body.clone() })?;
    if !p.mass.is_finite() || model.body_mass()[id] + p.mass <= 0.0 {
        return Err(MujocoError::Invalid {
            key: "plant.payload.mass".into(),
            reason: format!("must be finite and leave body `{}` a positive mass", p.body),
        });
    }
    Ok(Some((id, p.mass, p.from_trial)))
}

/// Every `plant.disturbance` has one finite amplitude per controlled joint and a finite frequency and phase.
pub(crate) fn check_disturbances(opts: &MujocoPlantOptions, joints: usize) -> Result<(), MujocoError> {
    for (i, d) in opts.disturbance.iter().enumerate() {
        let ok =
            d.amplitude.len() == joints && d.amplitude.iter().chain([&d.frequency, &d.phase]).all(|v| v.is_finite());
        if !ok {
            return Err(MujocoError::Invalid {
                key: format!("plant.disturbance[{i}]"),
                reason: format!("needs one finite amplitude per controlled joint ({joints}) and a finite frequency"),
            });
        }
    }
    Ok(())
}

/// The control period `T` (`plant.control_period`, default the model's timestep), s, and the MuJoCo steps
/// per period (`T` must be a whole number of timesteps).
pub(crate) fn control_period(model: &MjModel, opts: &MujocoPlantOptions) -> Result<(f64, usize), MujocoError> {
    let timestep = model.opt().timestep;
    let period = opts.control_period.unwrap_or(timestep);
    if !(period.is_finite() && period > 0.0) {
        return Err(MujocoError::Invalid {
            key: "plant.control_period".into(),
            reason: format!("{period} is not a positive number of seconds"),
        });
    }
    let ratio = period / timestep;
    let substeps = ratio.round();
    if substeps < 1.0 || (ratio - substeps).abs() > 1e-9 * ratio.max(1.0) {
        return Err(MujocoError::ControlPeriod { period, timestep });
    }
    Ok((period, substeps as usize))
}

/// `[task]`: the site's id and the indices of its tracked axes ([`axis_indices`]).
pub(crate) fn task_site(
    model: &MjModel,
    t: &crate::options::TaskSpace,
    controlled: &[usize],
) -> Result<(usize, Vec<usize>), MujocoError> {
    let joints = controlled.len();
    let name = t.site_name()?;
    let site = model.name_to_id(MjtObjBase::mjOBJ_SITE, name).ok_or_else(|| match &t.body {
        Some(body) => MujocoError::Invalid {
            key: "task.body".into(),
            reason: format!("the model was not loaded for `[task] body = \"{body}\"` (load it with `load_model_for`)"),
        },
        None => MujocoError::Invalid {
            key: "task.site".into(),
            reason: format!("site `{name}` is not in the model (`ilnn inspect` lists its sites)"),
        },
    })?;
    let moving = crate::kinematic_tree::joints_moving_site(model, site);
    if !controlled.iter().any(|j| moving.contains(j)) {
        let (key, what) = match &t.body {
            Some(body) => ("task.body", format!("body `{body}`")),
            None => ("task.site", format!("`{name}`")),
        };
        return Err(MujocoError::Invalid {
            key: key.into(),
            reason: format!(
                "{what} does not move with any of the controlled joints; name a frame on the arm's last link \
                 (`ilnn inspect` lists each site and body with the joints that move it)"
            ),
        });
    }
    let axes = axis_indices(&t.axes, joints)?;
    Ok((site, axes))
}

/// The task's coordinates with `R_0` the site's orientation at posture `origin` of the controlled joints
/// (default: the model's `qpos0`).
pub(crate) fn task_origin(
    probe: &mut MjData<Arc<MjModel>>,
    joints: &[ControlledJoint],
    site: usize,
    axes: Vec<usize>,
    origin: Option<&[f64]>,
) -> Result<TaskCoordinates, MujocoError> {
    let qpos0: Vec<f64> = joints.iter().map(|j| probe.model_clone().qpos0()[j.qpos_adr]).collect();
    let q = match origin {
        None => qpos0,
        Some(q) if q.len() == joints.len() && q.iter().all(|v| v.is_finite()) => q.to_vec(),
        Some(q) => {
            return Err(MujocoError::Invalid {
                key: "task.origin".into(),
                reason: format!("has {} values, expected {} finite joint angles", q.len(), joints.len()),
            });
        }
    };
    probe_at(probe, joints, &q, None);
    let origin = ilnn_core::nalgebra::Matrix3::from_row_slice(&probe.site_xmat()[site]);
    Ok(TaskCoordinates { site, axes, origin })
}
