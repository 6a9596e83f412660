//! `ilnn inspect <model>`: what MuJoCo makes of a model file.

use std::path::Path;

use ilnn_mujoco::mujoco_rs::prelude::*;
use ilnn_mujoco::{
    ModelSource, UrdfOptions, import_urdf, is_urdf, joint_names, joints_moving_body, joints_moving_site, load_model,
};

/// Print joints, actuators, timestep, sizes and the mass matrix at the initial pose; for a URDF first what
/// it gives of each movable joint and what became of each mesh.
pub fn inspect(path: &Path) -> anyhow::Result<()> {
    let model = load_model(&ModelSource::Path(path.to_path_buf()))?;
    if is_urdf(path) {
        print_urdf(path)?;
    }
    let f = model.ffi();
    println!("model: {}", path.display());
    println!("timestep: {} s   nq = {}   nv = {}   nu = {}", model.opt().timestep, f.nq, f.nv, f.nu);
    println!("gravity: {:?} m/s^2", model.opt().gravity);
    println!("joints:");
    let names = joint_names(&model);
    for (j, name) in names.iter().enumerate() {
        let kind = format!("{:?}", model.jnt_type()[j]).trim_start_matches("mjJNT_").to_lowercase();
        let range = if model.jnt_limited()[j] {
            let [lo, hi] = model.jnt_range()[j];
            format!("range [{lo}, {hi}]")
        } else {
            "unlimited".into()
        };
        println!(
            "  {j}: {name:<16} {kind:<6} qpos[{}] qvel[{}] {range}",
            model.jnt_qposadr()[j],
            model.jnt_dofadr()[j]
        );
    }
    println!("actuators:");
    if f.nu == 0 {
        println!("  (none)");
    }
    for a in 0..f.nu as usize {
        let name = model.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a).unwrap_or("");
        let target = match model.actuator_trntype()[a] {
            MjtTrn::mjTRN_JOINT => {
                format!("joint {}", names.get(model.actuator_trnid()[a][0] as usize).map_or("?", |s| s.as_str()))
            }
            other => format!("{other:?}").trim_start_matches("mjTRN_").to_lowercase(),
        };
        let range = if model.actuator_ctrllimited()[a] {
            let [lo, hi] = model.actuator_ctrlrange()[a];
            format!("ctrlrange [{lo}, {hi}]")
        } else {
            "ctrl unlimited".into()
        };
        println!("  {a}: {name:<16} {target:<20} gear {:<6} {range}", model.actuator_gear()[a][0]);
    }
    print_frames(&model, &names);
    let mut data = MjData::new(&model);
    data.forward();
    let nv = f.nv as usize;
    let mut m = vec![0.0; nv * nv];
    data.full_m(&mut m)?;
    println!("mass matrix at qpos0 (kg m^2):");
    for r in 0..nv {
        let row: Vec<String> = (0..nv).map(|c| format!("{:>10.6}", m[r * nv + c])).collect();
        println!("  [{}]", row.join(" "));
    }
    Ok(())
}

/// Each site and body with the joints that move it (the frames `[task] site` or `[task] body` can name):
/// a frame no joint moves cannot be an end effector.
fn print_frames(model: &MjModel, joints: &[String]) {
    let moved_by = |ids: Vec<usize>| -> String {
        let movable: Vec<&str> = ids
            .into_iter()
            .filter(|&j| matches!(model.jnt_type()[j], MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE))
            .map(|j| joints[j].as_str())
            .collect();
        if movable.is_empty() { "moved by no joint".into() } else { format!("moved by {}", movable.join(", ")) }
    };
    let body_name = |b: usize| model.id_to_name(MjtObjBase::mjOBJ_BODY, b).unwrap_or("").to_string();
    println!("sites (`[task] site`):");
    if model.ffi().nsite == 0 {
        println!("  (none: name a body with `[task] body`)");
    }
    for s in 0..model.ffi().nsite as usize {
        let name = model.id_to_name(MjtObjBase::mjOBJ_SITE, s).unwrap_or("");
        let body = body_name(model.site_bodyid()[s] as usize);
        println!("  {name:<20} on {body:<20} {}", moved_by(joints_moving_site(model, s)));
    }
    println!("bodies (`[task] body`, with an optional `offset` in its frame):");
    for b in 1..model.ffi().nbody as usize {
        println!("  {:<20} {}", body_name(b), moved_by(joints_moving_body(model, b)));
    }
}

/// A URDF's movable joints (type, range, effort and velocity limits, damping, friction, mimic, the child
/// link's mass and inertia) and its meshes (converted, with their sizes, or dropped).
fn print_urdf(path: &Path) -> anyhow::Result<()> {
    let import = import_urdf(path, &UrdfOptions::default())?;
    println!("URDF joints:");
    for j in &import.robot.joints {
        let kind = format!("{:?}", j.joint_type).to_lowercase();
        if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
            continue;
        }
        let range = match j.joint_type {
            urdf_rs::JointType::Continuous => "unlimited".to_string(),
            _ => format!("range [{}, {}]", j.limit.lower, j.limit.upper),
        };
        let dynamics = j
            .dynamics
            .as_ref()
            .map_or("damping 0 friction 0".to_string(), |d| format!("damping {} friction {}", d.damping, d.friction));
        let child = import.robot.links.iter().find(|l| l.name == j.child.link);
        let inertia = child.map_or(String::new(), |l| {
            let i = &l.inertial.inertia;
            format!(
                "; child `{}` {} kg, inertia [{}, {}, {}, {}, {}, {}] kg·m²",
                l.name, l.inertial.mass.value, i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz
            )
        });
        let mimic = j.mimic.as_ref().map_or(String::new(), |m| {
            format!(
                "; mimics {} (multiplier {}, offset {})",
                m.joint,
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0)
            )
        });
        println!(
            "  {} {kind} {range} effort {} N·m velocity {} {dynamics}{inertia}{mimic}",
            j.name, j.limit.effort, j.limit.velocity
        );
    }
    let converted = import.meshes.iter().filter(|m| m.converted.is_some()).count();
    println!("meshes: {converted} converted, {} dropped", import.meshes.len() - converted);
    for m in &import.meshes {
        match m.converted {
            Some((v, f)) => println!("  {} {} {}: {v} vertices, {f} triangles", m.link, m.role, m.uri),
            None => println!("  {} {} {}: dropped (`[plant] meshes`)", m.link, m.role, m.uri),
        }
    }
    Ok(())
}
