//! Loading MJCF and URDF models, and mapping controlled joints to their motor actuators.

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;

use crate::error::MujocoError;

/// Where a model comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelSource {
    /// An MJCF (`.xml`) or URDF (`.urdf`) file.
    Path(PathBuf),
    /// MJCF text.
    Xml(String),
}

/// Load a model. URDF files get one torque motor per movable joint (MuJoCo adds none), with
/// `ctrlrange = ±effort` from the URDF's `<limit effort>` where it is positive.
pub fn load_model(source: &ModelSource) -> Result<MjModel, MujocoError> {
    match source {
        ModelSource::Xml(xml) => MjModel::from_xml_string(xml)
            .map_err(|e| MujocoError::ModelLoad { path: "<string>".into(), message: error_text(&e.to_string()) }),
        ModelSource::Path(path) => {
            let shown = path.display().to_string();
            if !path.is_file() {
                return Err(MujocoError::ModelNotFound { path: shown });
            }
            if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf")) {
                load_urdf(path)
            } else {
                MjModel::from_xml(path)
                    .map_err(|e| MujocoError::ModelLoad { path: shown, message: error_text(&e.to_string()) })
            }
        }
    }
}

/// MuJoCo's messages span lines; keep them on one.
fn error_text(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A movable URDF joint and its effort limit.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// Joint name.
    pub name: String,
    /// Effort limit, N·m (0 when not given).
    pub effort: f64,
    /// Position limits, if the joint is not continuous.
    pub range: Option<(f64, f64)>,
}

/// Read the movable joints of a URDF with urdf-rs.
pub fn urdf_joints(path: &Path) -> Result<Vec<UrdfJoint>, MujocoError> {
    let robot = urdf_rs::read_file(path)
        .map_err(|e| MujocoError::Urdf { path: path.display().to_string(), message: error_text(&e.to_string()) })?;
    Ok(robot
        .joints
        .iter()
        .filter(|j| {
            matches!(
                j.joint_type,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic
            )
        })
        .map(|j| UrdfJoint {
            name: j.name.clone(),
            effort: j.limit.effort,
            range: (!matches!(j.joint_type, urdf_rs::JointType::Continuous) && j.limit.upper > j.limit.lower)
                .then_some((j.limit.lower, j.limit.upper)),
        })
        .collect())
}

fn load_urdf(path: &Path) -> Result<MjModel, MujocoError> {
    let shown = path.display().to_string();
    let joints = urdf_joints(path)?;
    let load_err = |e: String| MujocoError::ModelLoad { path: shown.clone(), message: error_text(&e) };
    // MuJoCo converts the URDF to MJCF; add the motors to that MJCF and compile it.
    let mut spec = MjSpec::from_xml(path).map_err(|e| load_err(e.to_string()))?;
    spec.compile().map_err(|e| load_err(e.to_string()))?;
    let mjcf = spec.save_xml_string(1 << 22).map_err(|e| load_err(e.to_string()))?;
    let mut motors = String::from("  <actuator>\n");
    for j in &joints {
        let range = if j.effort > 0.0 {
            format!(" ctrllimited=\"true\" ctrlrange=\"{} {}\"", -j.effort, j.effort)
        } else {
            String::new()
        };
        motors.push_str(&format!("    <motor name=\"{0}_motor\" joint=\"{0}\" gear=\"1\"{range}/>\n", j.name));
    }
    motors.push_str("  </actuator>\n");
    let end = mjcf.rfind("</mujoco>").ok_or_else(|| load_err("MuJoCo's MJCF of the URDF has no </mujoco>".into()))?;
    let xml = format!("{}{}{}", &mjcf[..end], motors, &mjcf[end..]);
    MjModel::from_xml_string(&xml).map_err(|e| load_err(e.to_string()))
}

/// A controlled joint: its model addresses and its motor.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlledJoint {
    /// Joint name.
    pub name: String,
    /// Joint id.
    pub joint_id: usize,
    /// Address in `qpos`.
    pub qpos_adr: usize,
    /// Address in `qvel`.
    pub dof_adr: usize,
    /// Actuator id (`ctrl` index).
    pub actuator: usize,
    /// Actuator name.
    pub actuator_name: String,
    /// Gear: `τ = gear · ctrl`.
    pub gear: f64,
    /// `ctrlrange`, if the control is limited.
    pub ctrl_range: Option<(f64, f64)>,
}

impl ControlledJoint {
    /// Torque limits `(low, high)` in N·m implied by the control range and gear.
    pub fn torque_limits(&self) -> Option<(f64, f64)> {
        self.ctrl_range.map(|(lo, hi)| {
            let (a, b) = (lo * self.gear, hi * self.gear);
            (a.min(b), a.max(b))
        })
    }
}

/// Names of every joint of the model.
pub fn joint_names(model: &MjModel) -> Vec<String> {
    (0..model.ffi().njnt as usize)
        .map(|j| model.id_to_name(MjtObjBase::mjOBJ_JOINT, j).unwrap_or("").to_string())
        .collect()
}

fn is_motor(model: &MjModel, a: usize) -> bool {
    model.actuator_gaintype()[a] == MjtGain::mjGAIN_FIXED
        && model.actuator_biastype()[a] == MjtBias::mjBIAS_NONE
        && model.actuator_dyntype()[a] == MjtDyn::mjDYN_NONE
}

/// Resolve the controlled joints: the names given, or by default every joint driven by a motor actuator,
/// in actuator order.
pub fn controlled_joints(model: &MjModel, names: Option<&[String]>) -> Result<Vec<ControlledJoint>, MujocoError> {
    let nu = model.ffi().nu as usize;
    let joint_actuator = |jid: usize| {
        (0..nu).find(|&a| {
            model.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT && model.actuator_trnid()[a][0] as usize == jid
        })
    };
    let ids: Vec<usize> = match names {
        Some(names) => names
            .iter()
            .map(|n| {
                model.name_to_id(MjtObjBase::mjOBJ_JOINT, n).ok_or_else(|| MujocoError::UnknownJoint {
                    joint: n.clone(),
                    available: joint_names(model).join(", "),
                })
            })
            .collect::<Result<_, _>>()?,
        None => {
            let mut ids = Vec::new();
            for a in 0..nu {
                if model.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT && is_motor(model, a) {
                    let j = model.actuator_trnid()[a][0] as usize;
                    if !ids.contains(&j) {
                        ids.push(j);
                    }
                }
            }
            ids
        }
    };
    if ids.is_empty() {
        return Err(MujocoError::NoControlledJoints);
    }
    ids.into_iter()
        .map(|jid| {
            let name = model.id_to_name(MjtObjBase::mjOBJ_JOINT, jid).unwrap_or("").to_string();
            let kind = model.jnt_type()[jid];
            if kind != MjtJoint::mjJNT_HINGE && kind != MjtJoint::mjJNT_SLIDE {
                let kind = format!("{kind:?}").trim_start_matches("mjJNT_").to_lowercase();
                return Err(MujocoError::UnsupportedJoint { joint: name, kind });
            }
            let a = joint_actuator(jid).ok_or_else(|| MujocoError::NoActuator { joint: name.clone() })?;
            let actuator_name = model.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a).unwrap_or("").to_string();
            if !is_motor(model, a) {
                return Err(MujocoError::NotMotor { joint: name, actuator: actuator_name });
            }
            let limited = model.actuator_ctrllimited()[a];
            let [lo, hi] = model.actuator_ctrlrange()[a];
            Ok(ControlledJoint {
                name,
                joint_id: jid,
                qpos_adr: model.jnt_qposadr()[jid] as usize,
                dof_adr: model.jnt_dofadr()[jid] as usize,
                actuator: a,
                actuator_name,
                gear: model.actuator_gear()[a][0],
                ctrl_range: limited.then_some((lo, hi)),
            })
        })
        .collect()
}
