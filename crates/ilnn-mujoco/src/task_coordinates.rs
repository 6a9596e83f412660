//! The tracked coordinates of a task frame (a site): world axes of its position (`x`, `y`, `z`, indices
//! 0–2) and components of its orientation (`rx`, `ry`, `rz`, indices 3–5) as the rotation vector
//!
//! ```text
//! φ = log(R R_0ᵀ),   φ̇ = J_l(φ)⁻¹ ω,   ∂φ/∂q = J_l(φ)⁻¹ J_ω
//! ```
//!
//! (`R` the site's orientation, `R_0` its orientation at the origin posture, `ω` its angular velocity and
//! `J_ω` its rotational Jacobian, both in world axes; [`ilnn_core::problem::so3`]).

use std::sync::Arc;

use ilnn_core::nalgebra::{Matrix3, Vector3};
use ilnn_core::problem::so3;
use mujoco_rs::prelude::*;

use crate::error::MujocoError;
use crate::model::ControlledJoint;

/// A site's tracked coordinates.
#[derive(Debug, Clone)]
pub(crate) struct TaskCoordinates {
    /// The site's id.
    pub site: usize,
    /// The tracked axes: 0–2 position, 3–5 rotation vector.
    pub axes: Vec<usize>,
    /// `R_0`, the site's orientation at the origin posture.
    pub origin: Matrix3<f64>,
}

impl TaskCoordinates {
    /// Whether any orientation coordinate is tracked.
    pub fn has_rotation(&self) -> bool {
        self.axes.iter().any(|a| *a >= 3)
    }

    /// `φ = log(R R_0ᵀ)` of the site in `data` (positions computed).
    fn rotation_vector(&self, data: &MjData<Arc<MjModel>>) -> Vector3<f64> {
        let r = Matrix3::from_row_slice(&data.site_xmat()[self.site]);
        so3::log(&(r * self.origin.transpose()))
    }

    /// The tracked positions into `y` and, with `yd`, their rates, of the site in `data` (positions and
    /// velocities computed).
    pub fn read(&self, data: &MjData<Arc<MjModel>>, y: &mut [f64], yd: Option<&mut [f64]>) {
        let p = data.site_xpos()[self.site];
        let phi = if self.has_rotation() { self.rotation_vector(data) } else { Vector3::zeros() };
        for (i, a) in self.axes.iter().enumerate() {
            y[i] = if *a < 3 { p[*a] } else { phi[*a - 3] };
        }
        if let Some(yd) = yd {
            let v = data.object_velocity(MjtObjBase::mjOBJ_SITE, self.site, false); // [ω; v], world axes
            let rate = if self.has_rotation() {
                so3::left_jacobian_inverse(&phi) * Vector3::new(v[0], v[1], v[2])
            } else {
                Vector3::zeros()
            };
            for (i, a) in self.axes.iter().enumerate() {
                yd[i] = if *a < 3 { v[3 + *a] } else { rate[*a - 3] };
            }
        }
    }

    /// `J = ∂y/∂q` over the controlled `joints` (row-major `n × m`) into `jac`, from the site's
    /// translational and rotational Jacobians `jacp`, `jacr` (`3 × nv`, world axes) at the posture in
    /// `data`.
    pub fn rows(
        &self,
        data: &MjData<Arc<MjModel>>,
        (jacp, jacr, nv): (&[f64], &[f64], usize),
        joints: &[ControlledJoint],
        jac: &mut [f64],
    ) {
        let m = joints.len();
        let inv = if self.has_rotation() {
            so3::left_jacobian_inverse(&self.rotation_vector(data))
        } else {
            Matrix3::identity()
        };
        for (r, a) in self.axes.iter().enumerate() {
            for (c, cj) in joints.iter().enumerate() {
                let d = cj.dof_adr;
                jac[r * m + c] = match *a {
                    a if a < 3 => jacp[a * nv + d],
                    a => (0..3).map(|i| inv[(a - 3, i)] * jacr[i * nv + d]).sum(),
                };
            }
        }
    }
}

/// `[task] axes` as axis indices: `x`, `y`, `z` (0–2), `rx`, `ry`, `rz` (3–5), each at most once, 1 to 6 of
/// them and no more than the controlled joints.
pub(crate) fn axis_indices(axes: &[String], joints: usize) -> Result<Vec<usize>, MujocoError> {
    let invalid = |reason: String| MujocoError::Invalid { key: "task.axes".into(), reason };
    let mut out: Vec<usize> = Vec::with_capacity(axes.len());
    for a in axes {
        let i = ["x", "y", "z", "rx", "ry", "rz"]
            .iter()
            .position(|n| n == a)
            .ok_or_else(|| invalid(format!("`{a}` is not x, y, z (position) or rx, ry, rz (orientation)")))?;
        if out.contains(&i) {
            return Err(invalid(format!("`{a}` is given twice")));
        }
        out.push(i);
    }
    if out.is_empty() || out.len() > joints {
        return Err(invalid(format!(
            "needs 1 to {} axes (no more than the {joints} controlled joints)",
            joints.min(6)
        )));
    }
    Ok(out)
}
