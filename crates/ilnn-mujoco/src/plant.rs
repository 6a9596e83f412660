//! [`MujocoPlant`]: a MuJoCo model driven by torque, as an `ilnn_core::Plant`.
//!
//! State `x = [q; q̇]` of the controlled joints, input `u = τ` (N·m or N). Per sample the torque becomes
//! `ctrl = τ / (gear · gainprm[0])`, clipped to `ctrlrange` (counted as saturation), and is held over
//! `control_period / timestep` MuJoCo steps. Every `reset` starts from exactly the same `mjData`
//! (`mj_resetData`: qpos0, zero qvel, act, ctrl, applied forces, warm-start, time and warning counters),
//! then sets the controlled joints, so identical trials are bit-identical. A MuJoCo warning or a non-finite
//! state is an error.

use std::sync::Arc;

use ilnn_core::problem::plant::{check_finite_input, check_len};
use ilnn_core::{ArmDynamics, Plant, PlantError, StateLayout, StepInfo};
use mujoco_rs::prelude::*;

use crate::error::MujocoError;
use crate::model::{ControlledJoint, ModelSource, controlled_joints, load_model_for};
use crate::options::{MujocoPlantOptions, SinusoidalTorque};
use crate::plant_setup::{
    apply_simulation_options, apply_torque_limits, check_disturbances, control_period, payload_of, task_origin,
    task_site,
};
use crate::probe::probe_at;
use crate::task_coordinates::TaskCoordinates;

const WARNING_NAMES: [&str; 8] = [
    "inertia matrix too close to singular",
    "contact buffer full",
    "constraint buffer full",
    "visual geom buffer full",
    "bad qpos",
    "bad qvel",
    "bad qacc (MuJoCo reset the simulation)",
    "bad ctrl",
];

/// A MuJoCo arm as a plant.
///
/// ```
/// use ilnn_core::Plant;
/// use ilnn_mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions};
/// // (doc tests run in crates/ilnn-mujoco)
/// let source = ModelSource::Path("../../models/two_link_arm.xml".into());
/// let opts = MujocoPlantOptions { control_period: Some(0.002), ..Default::default() };
/// let mut arm = MujocoPlant::load(&source, &opts).unwrap();
/// assert_eq!((arm.state_dim(), arm.input_dim(), arm.sample_period()), (4, 2, 0.002));
/// arm.reset(&[0.3, -0.2, 0.0, 0.0]).unwrap();
/// arm.step(&[0.0, 0.0]).unwrap(); // one sample with zero torque: gravity starts to move the arm
/// let mut x = vec![0.0; 4];
/// arm.state(&mut x);
/// assert!(x[2] != 0.0 || x[3] != 0.0);
/// ```
pub struct MujocoPlant {
    model: Arc<MjModel>,
    data: MjData<Arc<MjModel>>,
    probe: MjData<Arc<MjModel>>,
    joints: Vec<ControlledJoint>,
    substeps: usize,
    period: f64,
    full_m: Vec<f64>,
    /// The task site's translational and rotational Jacobians and the translational one's time derivative
    /// over every dof, `3 × nv` each; the tracked rows at two postures and a shifted posture, for the
    /// rotation rows' drift.
    site_jac: Vec<f64>,
    site_jac_r: Vec<f64>,
    site_jac_dot: Vec<f64>,
    rows_ahead: Vec<f64>,
    rows_behind: Vec<f64>,
    q_shift: Vec<f64>,
    disturbance: Vec<SinusoidalTorque>,
    /// Task space: the site's tracked coordinates.
    task: Option<TaskCoordinates>,
    /// The state's layout (its orientation coordinates marked).
    layout: StateLayout,
    /// Per-trial phases of the disturbances.
    phases: Vec<f64>,
    /// Payload: (body id, mass, from trial), and whether it is applied.
    payload: Option<(usize, f64, usize)>,
    payload_applied: bool,
    /// Each controlled joint's range, `None` where it is not limited.
    ranges: Vec<Option<(f64, f64)>>,
}

impl MujocoPlant {
    /// The state's layout: `[q; q̇]` in joint space, `[p; ṗ; q; q̇]` in task space.
    pub fn state_layout(&self) -> StateLayout {
        self.layout
    }

    /// Load a model and configure the plant.
    pub fn load(source: &ModelSource, opts: &MujocoPlantOptions) -> Result<Self, MujocoError> {
        let model = load_model_for(source, opts)?;
        Self::from_model(model, opts)
    }

    /// Configure the plant on a loaded model.
    pub fn from_model(mut model: MjModel, opts: &MujocoPlantOptions) -> Result<Self, MujocoError> {
        apply_simulation_options(&mut model, opts)?;
        let joints = controlled_joints(&model, opts.joints.as_deref())?;
        if let Some(lim) = &opts.torque_limits {
            apply_torque_limits(&mut model, &joints, lim)?;
        }
        let joints = controlled_joints(&model, opts.joints.as_deref())?;
        let payload = payload_of(&model, opts)?;
        check_disturbances(opts, joints.len())?;
        let (period, substeps) = control_period(&model, opts)?;
        let task = match &opts.task {
            None => None,
            Some(t) => {
                let ids: Vec<usize> = joints.iter().map(|j| j.joint_id).collect();
                Some(task_site(&model, t, &ids)?)
            }
        };
        let nv = model.ffi().nv as usize;
        let (limited, range) = (model.jnt_limited(), model.jnt_range());
        let ranges =
            joints.iter().map(|j| limited[j.joint_id].then(|| (range[j.joint_id][0], range[j.joint_id][1]))).collect();
        let model = Arc::new(model);
        let data = MjData::new(model.clone());
        let mut probe = MjData::new(model.clone());
        let task = match (task, &opts.task) {
            (Some((site, axes)), Some(t)) => Some(task_origin(&mut probe, &joints, site, axes, t.origin.as_deref())?),
            _ => None,
        };
        let (m, n) = (joints.len(), task.as_ref().map_or(0, |t| t.axes.len()));
        let layout = match &task {
            None => StateLayout::joint_space(m),
            Some(t) => {
                let rotations: Vec<usize> = (0..n).filter(|i| t.axes[*i] >= 3).collect();
                StateLayout::task_space(n, m).with_rotations(&rotations)
            }
        };
        Ok(Self {
            model,
            data,
            probe,
            joints,
            substeps,
            period,
            full_m: vec![0.0; nv * nv],
            site_jac: vec![0.0; 3 * nv],
            site_jac_r: vec![0.0; 3 * nv],
            site_jac_dot: vec![0.0; 3 * nv],
            rows_ahead: vec![0.0; n * m],
            rows_behind: vec![0.0; n * m],
            q_shift: vec![0.0; m],
            phases: opts.disturbance.iter().map(|d| d.phase).collect(),
            disturbance: opts.disturbance.clone(),
            task,
            layout,
            payload,
            payload_applied: false,
            ranges,
        })
    }

    /// Each controlled joint's range `(low, high)` (rad, m for a slide joint), `None` where the joint is
    /// not `limited`; [`StepInfo::joint_at_limit`] names the first joint at one.
    pub fn joint_ranges(&self) -> &[Option<(f64, f64)>] {
        &self.ranges
    }

    /// The model.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// The controlled joints, in state order.
    pub fn joints(&self) -> &[ControlledJoint] {
        &self.joints
    }

    /// MuJoCo steps per sample.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Tracked coordinates: the task axes, or the joints.
    pub fn tracked(&self) -> usize {
        self.task.as_ref().map_or(self.joints.len(), |t| t.axes.len())
    }

    /// The state `x` of the plant at rest at posture `q` (joint space `[q; 0]`, task space `[p(q); 0; q; 0]`).
    pub fn state_at_posture(&mut self, q: &[f64]) -> Vec<f64> {
        let m = self.joints.len();
        match &self.task {
            None => [q, &vec![0.0; m][..]].concat(),
            Some(t) => {
                probe_at(&mut self.probe, &self.joints, q, None);
                let layout = self.layout;
                let mut x = vec![0.0; layout.state_dim()];
                t.read(&self.probe, &mut x, None);
                layout.joint_positions_mut(&mut x).copy_from_slice(q);
                x
            }
        }
    }

    /// The model's input matrix at posture `q`, row-major: `M⁻¹` (`m × m`) in joint space, `J M⁻¹`
    /// (`n × m`, `J` the tracked coordinates' Jacobian over the controlled joints: the site Jacobian's
    /// position rows, `J_l(φ)⁻¹ J_ω` for orientation) in task space. With
    /// `diagonal`, `M` is replaced by its diagonal.
    ///
    /// # Errors
    /// [`MujocoError::SingularMass`] when the controlled joints' mass matrix cannot be inverted at `q`.
    pub fn input_matrix(&mut self, q: &[f64], diagonal: bool) -> Result<Vec<Vec<f64>>, MujocoError> {
        use ilnn_core::nalgebra::DMatrix;
        let m = self.joints.len();
        probe_at(&mut self.probe, &self.joints, q, None);
        let mut mass = vec![0.0; m * m];
        self.copy_mass(&mut mass);
        let mut mm = DMatrix::from_row_slice(m, m, &mass);
        if diagonal {
            mm = DMatrix::from_diagonal(&mm.diagonal());
        }
        let singular = || MujocoError::SingularMass { posture: format!("{q:.4?}") };
        if mm.iter().any(|v| !v.is_finite()) {
            return Err(singular());
        }
        let minv = mm.try_inverse().filter(|i| i.iter().all(|v| v.is_finite())).ok_or_else(singular)?;
        let g = match &self.task {
            None => minv,
            Some(t) => {
                let nv = self.model.ffi().nv as usize;
                let (jacp, jacr) = self.probe.jac_site(true, true, t.site);
                let mut rows = vec![0.0; t.axes.len() * m];
                t.rows(&self.probe, (&jacp, &jacr, nv), &self.joints, &mut rows);
                DMatrix::from_row_slice(t.axes.len(), m, &rows) * minv
            }
        };
        Ok((0..g.nrows()).map(|r| g.row(r).iter().copied().collect()).collect())
    }

    /// The simulation data (read-only).
    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }

    fn check_warnings(&self) -> Result<(), PlantError> {
        for (i, w) in self.data.warning().iter().enumerate() {
            if w.number > 0 {
                let what = WARNING_NAMES.get(i).copied().unwrap_or("unknown warning");
                return Err(PlantError::Simulator(format!("MuJoCo warning: {what} (info {})", w.lastinfo)));
            }
        }
        Ok(())
    }
}

impl MujocoPlant {
    /// The tracked rows `J` of task `t` at posture `q` into `jac` (and, with `qd`, the site's `J̇_p` into
    /// `site_jac_dot`), through the probe; allocation-free.
    fn site_rows(&mut self, t: &TaskCoordinates, q: &[f64], qd: Option<&[f64]>, jac: &mut [f64]) {
        probe_at(&mut self.probe, &self.joints, q, qd);
        let nv = self.model.ffi().nv as usize;
        // SAFETY: the buffers hold 3·nv entries each, as mj_jacSite and mj_jacDot write; the site and its
        // body are ids of this model; the probe's positions (and velocities) were computed by probe_at.
        unsafe {
            use mujoco_rs::mujoco_c::{mj_jacDot, mj_jacSite};
            let (m, d) = (self.model.ffi() as *const _, self.probe.ffi() as *const _);
            mj_jacSite(m, d, self.site_jac.as_mut_ptr(), self.site_jac_r.as_mut_ptr(), t.site as i32);
            if qd.is_some() {
                let point = self.probe.site_xpos()[t.site];
                let body = self.model.site_bodyid()[t.site];
                mj_jacDot(m, d, self.site_jac_dot.as_mut_ptr(), std::ptr::null_mut(), &point, body);
            }
        }
        t.rows(&self.probe, (&self.site_jac, &self.site_jac_r, nv), &self.joints, jac);
    }

    /// The controlled joints' block of `mj_fullM` of the probe data into `out`.
    fn copy_mass(&mut self, out: &mut [f64]) {
        let n = self.joints.len();
        let nv = self.model.ffi().nv as usize;
        self.probe.full_m(&mut self.full_m).expect("full_m buffer has nv² entries");
        for (a, ja) in self.joints.iter().enumerate() {
            for (b, jb) in self.joints.iter().enumerate() {
                out[a * n + b] = self.full_m[ja.dof_adr * nv + jb.dof_adr];
            }
        }
    }

    /// The probe's `qfrc_bias − qfrc_passive` of the controlled joints into `out`.
    fn copy_bias(&self, out: &mut [f64]) {
        let (bias, passive) = (self.probe.qfrc_bias(), self.probe.qfrc_passive());
        for (j, cj) in self.joints.iter().enumerate() {
            out[j] = bias[cj.dof_adr] - passive[cj.dof_adr];
        }
    }
}

impl Plant for MujocoPlant {
    fn state_dim(&self) -> usize {
        self.state_layout().state_dim()
    }

    fn layout(&self) -> Option<StateLayout> {
        Some(self.state_layout())
    }

    fn input_dim(&self) -> usize {
        self.joints.len()
    }

    fn sample_period(&self) -> f64 {
        self.period
    }

    /// In task space the joint part of `x0` sets the state; its task part is the consequence (pass
    /// [`MujocoPlant::state_at_posture`] for a consistent `x0`).
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        check_len("initial state", x0.len(), self.state_dim())?;
        ilnn_core::problem::plant::check_finite_state(x0)?;
        let layout = self.state_layout();
        let (q, qd) = (layout.joint_positions(x0), layout.joint_rates(x0));
        self.data.reset();
        for (j, cj) in self.joints.iter().enumerate() {
            self.data.qpos_mut()[cj.qpos_adr] = q[j];
            self.data.qvel_mut()[cj.dof_adr] = qd[j];
        }
        self.data.forward();
        self.check_warnings()
    }

    fn state(&self, x: &mut [f64]) {
        let layout = self.state_layout();
        if let Some(t) = &self.task {
            let (y, rest) = x.split_at_mut(t.axes.len());
            t.read(&self.data, y, Some(rest));
        }
        let (qpos, qvel) = (self.data.qpos(), self.data.qvel());
        for (j, cj) in self.joints.iter().enumerate() {
            layout.joint_positions_mut(x)[j] = qpos[cj.qpos_adr];
            layout.joint_rates_mut(x)[j] = qvel[cj.dof_adr];
        }
    }

    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        check_len("input", u.len(), self.joints.len())?;
        check_finite_input(u)?;
        let (mut saturated, mut first_saturated) = (0, None);
        let ctrl = self.data.ctrl_mut();
        for (j, (cj, &tau)) in self.joints.iter().zip(u).enumerate() {
            let mut c = tau / cj.torque_per_ctrl;
            if let Some((lo, hi)) = cj.ctrl_range
                && (c < lo || c > hi)
            {
                saturated += 1;
                first_saturated.get_or_insert(j);
                c = c.clamp(lo, hi);
            }
            ctrl[cj.actuator] = c;
        }
        for _ in 0..self.substeps {
            if !self.disturbance.is_empty() {
                let t = self.data.time();
                let applied = self.data.qfrc_applied_mut();
                for (j, cj) in self.joints.iter().enumerate() {
                    applied[cj.dof_adr] = self
                        .disturbance
                        .iter()
                        .zip(&self.phases)
                        .map(|(d, ph)| d.amplitude[j] * (2.0 * std::f64::consts::PI * d.frequency * t + ph).sin())
                        .sum();
                }
            }
            self.data.step();
        }
        if self.task.is_some() {
            // mj_step leaves positions of the previous state; the site's position and velocity of the new one.
            self.data.kinematics();
            self.data.com_pos();
            self.data.com_vel();
        }
        self.check_warnings()?;
        for (i, v) in self.data.qpos().iter().chain(self.data.qvel()).enumerate() {
            if !v.is_finite() {
                return Err(PlantError::NonFiniteState { index: i, value: *v });
            }
        }
        let qpos = self.data.qpos();
        let joint_at_limit =
            self.joints.iter().zip(&self.ranges).position(|(cj, range)| {
                range.is_some_and(|(lo, hi)| qpos[cj.qpos_adr] <= lo || qpos[cj.qpos_adr] >= hi)
            });
        Ok(StepInfo { saturated, first_saturated, joint_at_limit })
    }

    /// Draws the per-trial disturbance phases, and adds the payload from its trial on.
    fn begin_trial(&mut self, trial: usize) -> Result<(), PlantError> {
        for (d, ph) in self.disturbance.iter().zip(self.phases.iter_mut()) {
            if d.random_phase {
                *ph = ilnn_core::problem::scenario::trial_phase(d.seed, trial);
            }
        }
        if let Some((body, mass, from)) = self.payload
            && trial >= from
            && !self.payload_applied
        {
            let mut model = (*self.model).clone();
            model.body_mass_mut()[body] += mass;
            {
                let mut d = MjData::new(&mut model);
                d.set_const();
            }
            let model = Arc::new(model);
            self.data = MjData::new(model.clone());
            self.probe = MjData::new(model.clone());
            self.model = model;
            self.payload_applied = true;
        }
        Ok(())
    }

    /// 1/2 for RK4; `(1 + 1/s)/2` for Euler, implicit and implicitfast, whose position update uses the new
    /// velocity (`q ← q + h q̇_new`, `s` MuJoCo steps per sample).
    fn velocity_weight(&self) -> f64 {
        if self.model.opt().integrator == MjtIntegrator::mjINT_RK4 as i32 {
            0.5
        } else {
            0.5 * (1.0 + 1.0 / self.substeps as f64)
        }
    }

    fn input_limits(&self) -> Option<Vec<(f64, f64)>> {
        self.joints.iter().map(|j| j.torque_limits()).collect::<Option<Vec<_>>>()
    }
}

impl ArmDynamics for MujocoPlant {
    fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The controlled joints' block of MuJoCo's mass matrix (`mj_fullM`) at `q` (others at `qpos0`).
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
        probe_at(&mut self.probe, &self.joints, q, None);
        self.copy_mass(out);
    }

    /// Both from one `mj_forward`.
    fn dynamics(&mut self, q: &[f64], qd: &[f64], mass: &mut [f64], bias: &mut [f64]) {
        probe_at(&mut self.probe, &self.joints, q, Some(qd));
        self.copy_mass(mass);
        self.copy_bias(bias);
    }

    fn tracked_layout(&self) -> StateLayout {
        self.state_layout()
    }

    fn as_plant(&mut self) -> Option<&mut dyn Plant> {
        Some(self)
    }

    /// In task space the tracked rows of the site's Jacobian over the controlled joints (`mj_jacSite`;
    /// `J_l(φ)⁻¹ J_ω` for orientation) and the drift `J̇ q̇`: `mj_jacDot` for position, central differences
    /// of `J q̇` along `q̇` (a step of at most 1e-5 rad) for orientation; the other joints at `qpos0` and at
    /// rest. In joint space `J = I`. Allocation-free.
    fn tracked_jacobian(&mut self, q: &[f64], qd: &[f64], jac: &mut [f64], drift: &mut [f64]) {
        let m = self.joints.len();
        let Some(t) = self.task.take() else {
            ilnn_core::problem::plant::joint_jacobian(m, jac, drift);
            return;
        };
        self.site_rows(&t, q, Some(qd), jac);
        let nv = self.model.ffi().nv as usize;
        for (r, a) in t.axes.iter().enumerate() {
            drift[r] = if *a < 3 {
                self.joints.iter().zip(qd).map(|(cj, v)| self.site_jac_dot[a * nv + cj.dof_adr] * v).sum()
            } else {
                0.0
            };
        }
        let speed = qd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if t.has_rotation() && speed > 0.0 {
            let h = 1e-5 / speed;
            let (mut ahead, mut behind) = (std::mem::take(&mut self.rows_ahead), std::mem::take(&mut self.rows_behind));
            let mut shifted = std::mem::take(&mut self.q_shift);
            for (sign, rows) in [(1.0, &mut ahead), (-1.0, &mut behind)] {
                shifted.iter_mut().zip(q.iter().zip(qd)).for_each(|(s, (q, v))| *s = q + sign * h * v);
                self.site_rows(&t, &shifted, None, rows);
            }
            for (r, a) in t.axes.iter().enumerate() {
                if *a >= 3 {
                    drift[r] = (0..m).map(|c| (ahead[r * m + c] - behind[r * m + c]) * qd[c]).sum::<f64>() / (2.0 * h);
                }
            }
            (self.rows_ahead, self.rows_behind, self.q_shift) = (ahead, behind, shifted);
        }
        self.task = Some(t);
    }

    /// `qfrc_bias − qfrc_passive` of the controlled joints at `(q, q̇)`: Coriolis, centrifugal and gravity
    /// forces less MuJoCo's passive forces (joint damping and springs, gravity compensation, fluid forces),
    /// so that `M q̈ + b = τ` away from contacts, joint limits and dry friction (`frictionloss`, a constraint
    /// force, which no model of this form holds).
    fn bias_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        probe_at(&mut self.probe, &self.joints, q, Some(qd));
        self.copy_bias(out);
    }
}
