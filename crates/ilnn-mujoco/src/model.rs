//! Loading MJCF and URDF models, and mapping controlled joints to their motor actuators.

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::{MjsActuator, MjtBuiltin, MjtLimited};
use mujoco_rs::wrappers::mj_model::{MjtGeomBase, MjtLightType, MjtTexture};

use crate::error::MujocoError;
use crate::options::{MujocoPlantOptions, UrdfOptions, is_urdf};
use crate::urdf_import::{UrdfImport, import_urdf};

/// Where a model comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelSource {
    /// An MJCF (`.xml`) or URDF (`.urdf`) file.
    Path(PathBuf),
    /// MJCF text.
    Xml(String),
}

pub use crate::options::ActuatorMode;

/// Load a model. URDF files are imported as ROS packages ship them ([`crate::urdf_import`]: `package://`
/// meshes, COLLADA, upper-case extensions) and get one torque motor per movable joint (MuJoCo adds none),
/// with `ctrlrange = ±effort` from the URDF's `<limit effort>` where it is positive. Meshes and
/// `<include>`d files of an MJCF load relative to the model's folder.
pub fn load_model(source: &ModelSource) -> Result<MjModel, MujocoError> {
    load_model_with(source, ActuatorMode::Model, None)
}

/// [`load_model`], with torque motors added to or replacing the actuators on `joints` (every hinge and
/// slide joint when `None`) under [`ActuatorMode::Motors`]. Every change is made through `MjSpec`.
pub fn load_model_with(
    source: &ModelSource,
    mode: ActuatorMode,
    joints: Option<&[String]>,
) -> Result<MjModel, MujocoError> {
    let (mut spec, shown) = edited_spec(source, mode, joints, &UrdfOptions::default())?;
    spec.compile().map_err(|e| MujocoError::ModelLoad { path: shown, message: error_text(&e.to_string()) })
}

/// [`load_model_with`] as a plant's options ask: their actuators, joints and URDF import options
/// (`packages`, `meshes`).
pub fn load_model_for(source: &ModelSource, opts: &MujocoPlantOptions) -> Result<MjModel, MujocoError> {
    let (mut spec, shown) = edited_spec(source, opts.actuators, opts.joints.as_deref(), &opts.urdf())?;
    if let Some(task) = &opts.task {
        add_task_site(&mut spec, task)?;
    }
    spec.compile().map_err(|e| MujocoError::ModelLoad { path: shown, message: error_text(&e.to_string()) })
}

/// `[task] body` (+ `offset`): the site [`crate::TASK_SITE`] added to that body at the offset, so that the
/// plant tracks it as it tracks a site of the model. A body the model lacks is refused by name.
fn add_task_site(spec: &mut MjSpec, task: &crate::TaskSpace) -> Result<(), MujocoError> {
    task.site_name()?;
    let Some(body) = &task.body else { return Ok(()) };
    let Some(target) = spec.body_mut(body) else {
        return Err(MujocoError::Invalid {
            key: "task.body".into(),
            reason: format!("body `{body}` is not in the model (`ilnn inspect` lists its bodies)"),
        });
    };
    let site = target.add_site();
    site.set_name(crate::TASK_SITE)
        .map_err(|e| MujocoError::Invalid { key: "task.body".into(), reason: e.to_string() })?;
    *site.pos_mut() = task.offset.unwrap_or([0.0; 3]);
    Ok(())
}

/// [`load_model_with`] dressed for pictures: where the model has no light, a directional light from above
/// its extent; where it has no skybox, a gradient sky; where it has no plane, a floor (visual only: no contacts) just below its lowest geom at
/// `qpos0`; collision geoms of bodies that have visual ones are hidden. The dynamics are untouched.
pub fn load_scene(source: &ModelSource, opts: &MujocoPlantOptions) -> Result<MjModel, MujocoError> {
    let (mut spec, shown) = edited_spec(source, opts.actuators, opts.joints.as_deref(), &opts.urdf())?;
    let load_err = |e: String| MujocoError::ModelLoad { path: shown.clone(), message: error_text(&e) };
    let model = spec.compile().map_err(|e| load_err(e.to_string()))?;
    let stat = &model.ffi().stat;
    let (center, extent) = (stat.center, stat.extent.max(1e-3));
    if model.ffi().nlight == 0 {
        let light = spec.world_body_mut().add_light();
        light.set_type(MjtLightType::mjLIGHT_DIRECTIONAL);
        *light.pos_mut() = [center[0], center[1], center[2] + 3.0 * extent];
        *light.dir_mut() = [0.3, 0.3, -1.0];
        *light.diffuse_mut() = [0.8, 0.8, 0.8];
        *light.ambient_mut() = [0.3, 0.3, 0.3];
    }
    if !model.tex_type().contains(&MjtTexture::mjTEXTURE_SKYBOX) {
        let sky = spec.add_texture();
        sky.set_type(MjtTexture::mjTEXTURE_SKYBOX);
        sky.set_builtin(MjtBuiltin::mjBUILTIN_GRADIENT);
        *sky.rgb1_mut() = [0.55, 0.65, 0.8];
        *sky.rgb2_mut() = [0.1, 0.12, 0.15];
        sky.set_width(256);
        sky.set_height(256);
    }
    let has_plane = model.geom_type().contains(&MjtGeomBase::mjGEOM_PLANE);
    if !has_plane {
        let mut data = MjData::new(&model);
        data.forward();
        let lowest = (0..model.ffi().ngeom as usize)
            .map(|g| data.geom_xpos()[g][2] - model.geom_rbound()[g])
            .fold(f64::INFINITY, f64::min);
        let lowest = if lowest.is_finite() { lowest } else { center[2] - extent };
        drop(data);
        let floor = spec.world_body_mut().add_geom();
        floor.set_type(MjtGeomBase::mjGEOM_PLANE);
        *floor.size_mut() = [4.0 * extent, 4.0 * extent, 0.1];
        *floor.pos_mut() = [center[0], center[1], lowest];
        *floor.rgba_mut() = [0.55, 0.6, 0.65, 1.0];
        floor.set_contype(0);
        floor.set_conaffinity(0);
    }
    let mut model = spec.compile().map_err(|e| load_err(e.to_string()))?;
    hide_collision_geoms(&mut model);
    Ok(model)
}

/// MuJoCo's geom group that its default visual options hide.
const HIDDEN_GROUP: i32 = 3;

/// Move the collision geoms (those that take part in contacts) of every body that also has a visual geom
/// (no contacts) into a hidden group, so pictures show the visual meshes, not the coarse collision shapes
/// drawn over them. Bodies with collision geoms only keep them visible.
fn hide_collision_geoms(model: &mut MjModel) {
    let ngeom = model.ffi().ngeom as usize;
    let collides = |m: &MjModel, g: usize| m.geom_contype()[g] != 0 || m.geom_conaffinity()[g] != 0;
    let mut has_visual = vec![false; model.ffi().nbody as usize];
    for g in 0..ngeom {
        if !collides(model, g) {
            has_visual[model.geom_bodyid()[g] as usize] = true;
        }
    }
    for g in 0..ngeom {
        let body = model.geom_bodyid()[g] as usize;
        if body != 0 && has_visual[body] && collides(model, g) {
            model.geom_group_mut()[g] = HIDDEN_GROUP;
        }
    }
}

/// The model's spec with the actuator edits of [`load_model_with`], and its name for messages.
fn edited_spec(
    source: &ModelSource,
    mode: ActuatorMode,
    joints: Option<&[String]>,
    urdf_opts: &UrdfOptions,
) -> Result<(MjSpec, String), MujocoError> {
    let (shown, urdf) = match source {
        ModelSource::Xml(_) => ("<string>".to_string(), false),
        ModelSource::Path(path) => {
            if !path.is_file() {
                return Err(MujocoError::ModelNotFound { path: path.display().to_string() });
            }
            (path.display().to_string(), is_urdf(path))
        }
    };
    let load_err = |e: String| MujocoError::ModelLoad { path: shown.clone(), message: error_text(&e) };
    if urdf {
        let ModelSource::Path(path) = source else { unreachable!("URDF comes from a file") };
        return Ok((urdf_spec(path, urdf_opts)?, shown));
    }
    let mut spec = match source {
        ModelSource::Xml(xml) => MjSpec::from_xml_string(xml),
        ModelSource::Path(path) => MjSpec::from_xml(path),
    }
    .map_err(|e| load_err(e.to_string()))?;
    if mode == ActuatorMode::Model {
        return Ok((spec, shown));
    }
    // Inspect the compiled model for the joints, their actuators and limits, then edit the spec.
    let model = spec.compile().map_err(|e| load_err(e.to_string()))?;
    check_unique(joints)?;
    let ids = match joints {
        Some(names) => names.iter().map(|n| joint_id(&model, n)).collect::<Result<Vec<_>, _>>()?,
        None => (0..model.ffi().njnt as usize)
            .filter(|&j| matches!(model.jnt_type()[j], MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE))
            .collect(),
    };
    let nu = model.ffi().nu as usize;
    let mut replace: Vec<(usize, Option<(f64, f64)>)> = Vec::new();
    let mut add: Vec<(String, Option<(f64, f64)>)> = Vec::new();
    for &jid in &ids {
        let name = model.id_to_name(MjtObjBase::mjOBJ_JOINT, jid).unwrap_or("").to_string();
        check_joint_kind(&model, jid, &name)?;
        let joint_limit = (model.jnt_actfrclimited()[jid]).then(|| {
            let [lo, hi] = model.jnt_actfrcrange()[jid];
            (lo, hi)
        });
        let on_joint: Vec<usize> = (0..nu)
            .filter(|&a| {
                model.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT && model.actuator_trnid()[a][0] as usize == jid
            })
            .collect();
        if on_joint.is_empty() {
            add.push((name, joint_limit));
        }
        for a in on_joint.into_iter().filter(|&a| !is_motor(&model, a)) {
            let force = model.actuator_forcelimited()[a].then(|| {
                let [lo, hi] = model.actuator_forcerange()[a];
                (lo, hi)
            });
            replace.push((a, joint_limit.or(force)));
        }
    }
    // Actuators compile in the spec's order: the n-th spec actuator is compiled actuator n.
    for (i, act) in spec.actuator_iter_mut().enumerate() {
        if let Some((_, limit)) = replace.iter().find(|(a, _)| *a == i) {
            act.set_to_motor();
            *act.gear_mut() = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            set_limits(act, *limit);
        }
    }
    for (name, limit) in &add {
        add_motor(&mut spec, name, *limit);
    }
    Ok((spec, shown))
}

/// A URDF's spec ([`import_urdf`]) with one torque motor per movable joint, limited by its effort.
fn urdf_spec(path: &Path, opts: &UrdfOptions) -> Result<MjSpec, MujocoError> {
    let UrdfImport { mut spec, robot, .. } = import_urdf(path, opts)?;
    for j in movable_joints(&robot) {
        add_motor(&mut spec, &j.name, (j.effort > 0.0).then_some((-j.effort, j.effort)));
    }
    Ok(spec)
}

/// Add a torque motor (gear 1) named `<joint>_motor` on `joint`, with `limit` as its control range.
fn add_motor(spec: &mut MjSpec, joint: &str, limit: Option<(f64, f64)>) {
    let taken: Vec<String> = spec.actuator_iter().map(|a| a.name().to_string()).collect();
    let mut name = format!("{joint}_motor");
    while taken.contains(&name) {
        name.push('_');
    }
    let act = spec.add_actuator().with_trntype(MjtTrn::mjTRN_JOINT);
    act.set_target(joint);
    act.set_to_motor();
    *act.gear_mut() = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let _ = act.set_name(&name);
    set_limits(act, limit);
}

fn set_limits<C>(act: &mut MjsActuator<C>, limit: Option<(f64, f64)>) {
    match limit {
        Some((lo, hi)) => {
            *act.ctrlrange_mut() = [lo, hi];
            act.set_ctrllimited(MjtLimited::mjLIMITED_TRUE);
        }
        None => act.set_ctrllimited(MjtLimited::mjLIMITED_FALSE),
    }
}

fn joint_id(model: &MjModel, name: &str) -> Result<usize, MujocoError> {
    model
        .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
        .ok_or_else(|| MujocoError::UnknownJoint { joint: name.to_string(), available: joint_names(model).join(", ") })
}

/// Only hinge and slide joints take a torque (or force) motor.
fn check_joint_kind(model: &MjModel, jid: usize, name: &str) -> Result<(), MujocoError> {
    let kind = model.jnt_type()[jid];
    if kind != MjtJoint::mjJNT_HINGE && kind != MjtJoint::mjJNT_SLIDE {
        let kind = format!("{kind:?}").trim_start_matches("mjJNT_").to_lowercase();
        return Err(MujocoError::UnsupportedJoint { joint: name.to_string(), kind });
    }
    Ok(())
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
    Ok(movable_joints(&robot))
}

/// The movable (revolute, continuous, prismatic) joints of a URDF robot.
fn movable_joints(robot: &urdf_rs::Robot) -> Vec<UrdfJoint> {
    robot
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
        .collect()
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
    /// Torque per unit of control, N·m (N on a slide joint): `gear · gainprm[0]`, as a fixed-gain motor
    /// applies `τ = gear · gainprm[0] · ctrl` (`gainprm[0]` is 1 for `<motor>`).
    pub torque_per_ctrl: f64,
    /// `ctrlrange`, if the control is limited.
    pub ctrl_range: Option<(f64, f64)>,
}

impl ControlledJoint {
    /// Torque limits `(low, high)` in N·m implied by the control range and gear.
    pub fn torque_limits(&self) -> Option<(f64, f64)> {
        self.ctrl_range.map(|(lo, hi)| {
            let (a, b) = (lo * self.torque_per_ctrl, hi * self.torque_per_ctrl);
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

/// Each controlled joint named once.
fn check_unique(names: Option<&[String]>) -> Result<(), MujocoError> {
    let names = names.unwrap_or_default();
    match names.iter().enumerate().find_map(|(i, n)| names[..i].contains(n).then_some(n)) {
        Some(dup) => Err(MujocoError::DuplicateJoint { joint: dup.clone() }),
        None => Ok(()),
    }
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
    check_unique(names)?;
    let ids: Vec<usize> = match names {
        Some(names) => names.iter().map(|n| joint_id(model, n)).collect::<Result<_, _>>()?,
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
            check_joint_kind(model, jid, &name)?;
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
                torque_per_ctrl: model.actuator_gear()[a][0] * model.actuator_gainprm()[a][0],
                ctrl_range: limited.then_some((lo, hi)),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pictures_hide_collision_geoms_only_where_a_body_has_visual_ones() {
        // Link `a` has a visual mesh stand-in (no contacts) over its collision capsule; link `b` only a
        // collision box, which must stay visible.
        let xml = r#"<mujoco><worldbody>
            <body name="a"><joint name="ja" type="hinge"/>
              <geom name="a_visual" type="box" size="0.1 0.1 0.1" contype="0" conaffinity="0"/>
              <geom name="a_collision" type="capsule" size="0.05 0.1"/>
              <body name="b" pos="0 0 0.3"><joint name="jb" type="hinge"/>
                <geom name="b_collision" type="box" size="0.05 0.05 0.05"/>
              </body>
            </body></worldbody>
            <actuator><motor joint="ja"/><motor joint="jb"/></actuator></mujoco>"#;
        let model = load_scene(&ModelSource::Xml(xml.into()), &MujocoPlantOptions::default()).unwrap();
        let group = |name: &str| model.geom_group()[model.name_to_id(MjtObjBase::mjOBJ_GEOM, name).unwrap()];
        assert_eq!(group("a_visual"), 0);
        assert_eq!(group("a_collision"), HIDDEN_GROUP);
        assert_eq!(group("b_collision"), 0);
        // The dynamics are those of the plain model.
        let plain = load_model(&ModelSource::Xml(xml.into())).unwrap();
        assert_eq!(model.body_mass(), plain.body_mass());
    }
}
