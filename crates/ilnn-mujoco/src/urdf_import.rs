//! URDF robot descriptions as ROS packages ship them: `package://` meshes, COLLADA and upper-case file
//! names, which MuJoCo's own URDF import cannot read.
//!
//! The URDF is read with urdf-rs, its links' inertials are checked, and every mesh (visual and collision)
//! is taken out of it before MuJoCo compiles the rest (joints, limits, `<dynamics damping friction>` as
//! damping and `frictionloss`, `<mimic>` as an equality, `<limit effort>` as the force range, primitive
//! collision shapes); Gazebo tags and `<transmission>` blocks are dropped with it. The meshes are then read
//! with mesh-loader (STL, COLLADA, OBJ, in any case of extension), scaled by the URDF's `scale`, and handed
//! to MuJoCo through `MjSpec` as vertex and face data: nothing is written next to the user's files. Visual
//! meshes take no part in contacts; no mesh adds mass (the dynamics come from `<inertial>`).
//!
//! The links' collision geometry takes part in contacts with the rest of a scene but not with the other
//! links (`contype` [`ROBOT_CONTYPE`], `conaffinity` 1): a URDF does not say which pairs of links may touch
//! (ROS keeps that in an SRDF), and collision meshes of neighbouring links often overlap at the joints,
//! which as contacts would hold the arm.
//!
//! MuJoCo fuses each link fixed to its parent into that parent (and the root into the world); a mesh of
//! such a link goes to the body it was fused into, at the fixed joints' composed pose.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtGeomBase;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::error::MujocoError;
use crate::options::{MeshSelect, UrdfOptions};
use crate::ros_packages::PackageSearch;

/// What happened to one mesh of the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshNote {
    /// The link.
    pub link: String,
    /// `visual` or `collision`.
    pub role: &'static str,
    /// The URI as the URDF gives it.
    pub uri: String,
    /// `Some((vertices, triangles))` when converted; `None` when dropped (`[plant] meshes`).
    pub converted: Option<(usize, usize)>,
}

/// The result of importing a URDF: MuJoCo's spec of it and what was done with each mesh.
pub struct UrdfImport {
    /// The spec, meshes added, motors not yet.
    pub spec: MjSpec,
    /// The robot as urdf-rs read it.
    pub robot: urdf_rs::Robot,
    /// One note per mesh in the URDF.
    pub meshes: Vec<MeshNote>,
}

/// Import the URDF at `path` (see the module docs).
pub fn import_urdf(path: &Path, opts: &UrdfOptions) -> Result<UrdfImport, MujocoError> {
    let shown = path.display().to_string();
    let urdf_err = |m: String| MujocoError::Urdf { path: shown.clone(), message: m };
    let text = std::fs::read_to_string(path).map_err(|e| urdf_err(e.to_string()))?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| urdf_err(e.to_string()))?;
    check_tree(&robot).map_err(urdf_err)?;
    check_inertials(&robot, &shown)?;
    let search = PackageSearch::new(path.parent().unwrap_or(Path::new(".")), &opts.packages);
    // Every mesh out, the primitive collision shapes kept unless no geometry is wanted.
    let mut stripped = robot.clone();
    for link in &mut stripped.links {
        link.visual.clear();
        if opts.meshes == MeshSelect::None {
            link.collision.clear();
        } else {
            link.collision.retain(|c| !matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }));
        }
    }
    let xml = urdf_rs::write_to_string(&stripped).map_err(|e| urdf_err(e.to_string()))?;
    let mut spec = MjSpec::from_xml_string(&xml)
        .map_err(|e| MujocoError::ModelLoad { path: shown.clone(), message: e.to_string() })?;
    // MuJoCo's URDF import discards visual geoms when it compiles; the visuals added here are wanted.
    spec.compiler_mut().set_discardvisual(false);
    let mut notes = Vec::new();
    let fused = fused_bodies(&robot);
    for link in &robot.links {
        let (body, to_body) = fused.get(&link.name).cloned().unwrap_or((None, Isometry3::identity()));
        let placed = Placed { body: body.as_deref(), to_body };
        add_link_geometry(&mut spec, &robot, link, &placed, opts.meshes, &search, &mut notes)?;
    }
    // The robot's links do not touch each other (a URDF has no SRDF to say which pairs may), but they
    // still touch whatever else is in the scene: geoms of `contype` 2 and `conaffinity` 1 collide with
    // MuJoCo's default geoms (1, 1) and not with one another.
    for geom in spec.geom_iter_mut() {
        if geom.contype() != 0 || geom.conaffinity() != 0 {
            geom.set_contype(ROBOT_CONTYPE);
            geom.set_conaffinity(1);
        }
    }
    Ok(UrdfImport { spec, robot, meshes: notes })
}

/// The contact type bit of a URDF robot's collision geoms: no contacts among them (see [`import_urdf`]).
pub const ROBOT_CONTYPE: i32 = 2;

/// Where a link's geometry goes: the body MuJoCo made of it or fused it into (`None`: the world), and the
/// link's pose in that body's frame.
struct Placed<'a> {
    body: Option<&'a str>,
    to_body: Isometry3<f64>,
}

/// Add link `link`'s visual and collision geometry that `meshes` keeps (its meshes read from their files,
/// its primitive visuals; primitive collisions are MuJoCo's), noting what became of every mesh.
fn add_link_geometry(
    spec: &mut MjSpec,
    robot: &urdf_rs::Robot,
    link: &urdf_rs::Link,
    placed: &Placed<'_>,
    meshes: MeshSelect,
    search: &PackageSearch,
    notes: &mut Vec<MeshNote>,
) -> Result<(), MujocoError> {
    let items = link
        .visual
        .iter()
        .map(|v| ("visual", &v.origin, &v.geometry, visual_rgba(robot, v)))
        .chain(link.collision.iter().map(|c| ("collision", &c.origin, &c.geometry, None)));
    for (i, (role, origin, geometry, rgba)) in items.enumerate() {
        let keep = match meshes {
            MeshSelect::All => true,
            MeshSelect::Collision => role == "collision",
            MeshSelect::None => false,
        };
        let pose = placed.to_body * isometry(origin);
        match geometry {
            urdf_rs::Geometry::Mesh { filename, scale } => {
                if !keep {
                    notes.push(MeshNote { link: link.name.clone(), role, uri: filename.clone(), converted: None });
                    continue;
                }
                let file = search.resolve(filename, &link.name)?;
                let scale = scale.map_or([1.0; 3], |s| s.0);
                let mesh_name = format!("{}_{role}_{i}", link.name);
                let (nv, nf) = add_mesh(spec, &mesh_name, &file, scale).map_err(|message| MujocoError::Mesh {
                    uri: filename.clone(),
                    link: link.name.clone(),
                    message,
                })?;
                notes.push(MeshNote {
                    link: link.name.clone(),
                    role,
                    uri: filename.clone(),
                    converted: Some((nv, nf)),
                });
                let geom = add_geom(spec, placed.body, role, &pose, rgba);
                geom.set_type(MjtGeomBase::mjGEOM_MESH);
                geom.set_meshname(&mesh_name);
            }
            // Primitive collision shapes are MuJoCo's; primitive visuals are added here.
            other if role == "visual" && keep => {
                let Some((kind, size, local)) = primitive(other) else { continue };
                let geom = add_geom(spec, placed.body, role, &(pose * local), rgba);
                geom.set_type(kind);
                *geom.size_mut() = size;
            }
            _ => {}
        }
    }
    Ok(())
}

/// Refuse joints that do not form a tree, naming them: a link that is the child of two joints, a joint whose
/// parent or child is not a link, or a chain of joints that comes back to its start (a closed loop; MuJoCo
/// builds a tree of bodies, and a loop there is closed by an equality constraint of an MJCF model).
fn check_tree(robot: &urdf_rs::Robot) -> Result<(), String> {
    let links: BTreeSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let mut parent_of: BTreeMap<&str, &urdf_rs::Joint> = BTreeMap::new();
    for j in &robot.joints {
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains(link.as_str()) {
                return Err(format!("joint `{}` names {role} link `{link}`, which the URDF does not define", j.name));
            }
        }
        if let Some(other) = parent_of.insert(j.child.link.as_str(), j) {
            return Err(format!(
                "link `{}` is the child of two joints, `{}` and `{}`: the joints form a closed loop, and a URDF must be \
                 a tree; cut the loop at one joint (an MJCF model can close it with an equality constraint)",
                j.child.link, other.name, j.name
            ));
        }
    }
    for start in parent_of.keys() {
        let (mut at, mut chain) = (*start, Vec::new());
        // At most one step per joint: a longer walk has come back to a link it passed.
        while let Some(j) = parent_of.get(at) {
            chain.push(j.name.as_str());
            at = j.parent.link.as_str();
            if at == *start || chain.len() > parent_of.len() {
                return Err(format!(
                    "the joints {} form a loop (each link's parent leads back to link `{start}`): a URDF must be a tree \
                     with one root link",
                    chain.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(" → ")
                ));
            }
        }
    }
    Ok(())
}

/// Refuse a link that moves (the child of a movable joint) without a positive mass and a positive-definite
/// inertia, and any negative mass, naming the link (MuJoCo's message names neither the cause nor the fix).
fn check_inertials(robot: &urdf_rs::Robot, shown: &str) -> Result<(), MujocoError> {
    for link in &robot.links {
        let parent = robot.joints.iter().find(|j| j.child.link == link.name);
        let moves = parent.is_some_and(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed));
        let mass = link.inertial.mass.value;
        let i = &link.inertial.inertia;
        // Sylvester's criterion on the symmetric inertia matrix.
        let minors = [
            i.ixx,
            i.ixx * i.iyy - i.ixy * i.ixy,
            i.ixx * (i.iyy * i.izz - i.iyz * i.iyz) - i.ixy * (i.ixy * i.izz - i.iyz * i.ixz)
                + i.ixz * (i.ixy * i.iyz - i.iyy * i.ixz),
        ];
        let positive_definite = minors.iter().all(|m| m.is_finite() && *m > 0.0);
        let why = if !mass.is_finite() || mass < 0.0 {
            Some(format!("mass {mass} kg"))
        } else if moves && mass == 0.0 {
            Some("no mass (no `<inertial>`, or mass 0)".to_string())
        } else if moves && !positive_definite {
            Some(format!(
                "an inertia that is not positive definite (ixx {}, iyy {}, izz {}, ixy {}, ixz {}, iyz {})",
                i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz
            ))
        } else {
            None
        };
        if let Some(why) = why {
            let joint = parent.map_or(String::new(), |j| format!(", the child of joint `{}`,", j.name));
            return Err(MujocoError::Inertial {
                path: shown.to_string(),
                link: link.name.clone(),
                message: format!(
                    "link `{}`{joint} has {why}; a link that moves needs a positive `<inertial><mass>` and a positive-definite `<inertia>`",
                    link.name
                ),
            });
        }
    }
    Ok(())
}

/// For each link, the body MuJoCo puts it in (`None`: the world) and its pose in that body's frame: a
/// link fixed to its parent is fused into the parent, up to the first link that moves or to the root.
fn fused_bodies(robot: &urdf_rs::Robot) -> BTreeMap<String, (Option<String>, Isometry3<f64>)> {
    let parent_of: BTreeMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let mut out = BTreeMap::new();
    for link in &robot.links {
        let mut pose = Isometry3::identity();
        let mut at = link.name.as_str();
        // A chain is at most as long as the robot has joints (a cycle in a bad URDF cannot loop forever).
        let mut body = None;
        for _ in 0..=robot.joints.len() {
            match parent_of.get(at) {
                Some(j) if matches!(j.joint_type, urdf_rs::JointType::Fixed) => {
                    pose = isometry(&j.origin) * pose;
                    at = j.parent.link.as_str();
                }
                Some(_) => {
                    body = Some(at.to_string());
                    break;
                }
                None => break,
            }
        }
        out.insert(link.name.clone(), (body, pose));
    }
    out
}

/// A URDF pose (`xyz`, fixed-axis `rpy`) as an isometry.
fn isometry(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}

/// A visual's colour: its own material's, or the robot's material of that name.
fn visual_rgba(robot: &urdf_rs::Robot, v: &urdf_rs::Visual) -> Option<[f32; 4]> {
    let m = v.material.as_ref()?;
    let color = m.color.as_ref().or_else(|| robot.materials.iter().find(|r| r.name == m.name)?.color.as_ref())?;
    let [r, g, b, a] = color.rgba.0;
    Some([r as f32, g as f32, b as f32, a as f32])
}

/// A primitive URDF shape as a MuJoCo geom type, size and local pose (URDF cylinders and capsules are
/// given by length, MuJoCo's by half-length).
fn primitive(g: &urdf_rs::Geometry) -> Option<(MjtGeomBase, [f64; 3], Isometry3<f64>)> {
    let id = Isometry3::identity();
    match g {
        urdf_rs::Geometry::Box { size } => {
            let [x, y, z] = size.0;
            Some((MjtGeomBase::mjGEOM_BOX, [x / 2.0, y / 2.0, z / 2.0], id))
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            Some((MjtGeomBase::mjGEOM_CYLINDER, [*radius, length / 2.0, 0.0], id))
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            Some((MjtGeomBase::mjGEOM_CAPSULE, [*radius, length / 2.0, 0.0], id))
        }
        urdf_rs::Geometry::Sphere { radius } => Some((MjtGeomBase::mjGEOM_SPHERE, [*radius, 0.0, 0.0], id)),
        urdf_rs::Geometry::Mesh { .. } => None,
    }
}

/// A geom of `role` in `body` (the world when `None`) at `pose`, adding no mass; visual geoms take no
/// part in contacts.
fn add_geom<'a>(
    spec: &'a mut MjSpec,
    body: Option<&str>,
    role: &str,
    pose: &Isometry3<f64>,
    rgba: Option<[f32; 4]>,
) -> &'a mut mujoco_rs::wrappers::mj_editing::MjsGeom {
    let target = match body {
        Some(name) => spec.body_mut(name).expect("MuJoCo keeps a body for every link that moves"),
        None => spec.world_body_mut(),
    };
    let geom = target.add_geom();
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    *geom.pos_mut() = [t.x, t.y, t.z];
    *geom.quat_mut() = [q.w, q.i, q.j, q.k];
    geom.set_density(0.0);
    if role == "visual" {
        geom.set_contype(0);
        geom.set_conaffinity(0);
        geom.set_group(1);
    }
    if let Some(c) = rgba {
        *geom.rgba_mut() = c;
    }
    geom
}

/// Read the mesh file (STL, COLLADA or OBJ, by content or extension in any case), merge its parts, scale
/// it, and add it to the spec as `name`; the number of vertices and triangles, or why it cannot be read.
fn add_mesh(spec: &mut MjSpec, name: &str, file: &Path, scale: [f64; 3]) -> Result<(usize, usize), String> {
    let (vertices, faces) = read_mesh(file, scale)?;
    let mesh = spec.add_mesh();
    mesh.set_name(name).map_err(|e| e.to_string())?;
    mesh.set_uservert(&vertices);
    mesh.set_userface(&faces);
    Ok((vertices.len() / 3, faces.len() / 3))
}

/// A mesh file's vertices (`x y z` each, scaled) and triangles (three vertex indices each), its parts
/// merged and each distinct vertex kept once (STL and COLLADA repeat a vertex for every triangle it is in).
fn read_mesh(file: &Path, scale: [f64; 3]) -> Result<(Vec<f32>, Vec<i32>), String> {
    let bytes = std::fs::read(file).map_err(|e| format!("cannot read `{}`: {e}", file.display()))?;
    // mesh-loader picks the format from the extension; a lower-case copy of the name lets `.STL`, `.DAE`
    // and `.Obj` through (the bytes are the file's own). The parts are merged here, not by mesh-loader (its
    // merge offsets each part's indices by the last index of the one before, which is not its vertex count
    // in an indexed mesh such as COLLADA's).
    let lower = PathBuf::from(file.to_string_lossy().to_lowercase());
    let scene = mesh_loader::Loader::default()
        .load_from_slice(&bytes, &lower)
        .map_err(|e| format!("cannot read `{}`: {e}", file.display()))?;
    let mut vertices: Vec<f32> = Vec::new();
    let mut index: std::collections::HashMap<[u32; 3], i32> = std::collections::HashMap::new();
    let mut faces: Vec<i32> = Vec::new();
    for m in &scene.meshes {
        let ids: Vec<i32> = m
            .vertices
            .iter()
            .map(|v| {
                let p: [f32; 3] = std::array::from_fn(|k| (f64::from(v[k]) * scale[k]) as f32);
                *index.entry(p.map(f32::to_bits)).or_insert_with(|| {
                    vertices.extend(p);
                    (vertices.len() / 3 - 1) as i32
                })
            })
            .collect();
        for f in &m.faces {
            let tri = f.map(|i| ids.get(i as usize).copied());
            match tri {
                [Some(a), Some(b), Some(c)] => faces.extend([a, b, c]),
                _ => return Err(format!("`{}` has a triangle with a vertex it does not define", file.display())),
            }
        }
    }
    if faces.is_empty() || vertices.iter().any(|v| !v.is_finite()) {
        return Err(format!("`{}` holds no triangles with finite vertices", file.display()));
    }
    Ok((vertices, faces))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn a_fixed_chain_composes_into_the_first_moving_ancestor() {
        let urdf = r#"<robot name="r">
          <link name="base"/>
          <link name="arm"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
          <link name="flange"/><link name="tool"/>
          <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><limit effort="1" velocity="1"/></joint>
          <joint name="f1" type="fixed"><parent link="arm"/><child link="flange"/><origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/></joint>
          <joint name="f2" type="fixed"><parent link="flange"/><child link="tool"/><origin xyz="1 0 0"/></joint>
        </robot>"#;
        let robot = urdf_rs::read_from_string(urdf).unwrap();
        let f = fused_bodies(&robot);
        assert_eq!(f["arm"].0.as_deref(), Some("arm"));
        assert_eq!(f["base"].0, None, "the root goes to the world");
        let (body, pose) = &f["tool"];
        assert_eq!(body.as_deref(), Some("arm"));
        // 1 m along the flange's x, which is the arm's y after the quarter turn, then 1 m up.
        let p = pose.translation.vector;
        assert!((p - Vector3::new(0.0, 1.0, 1.0)).norm() < 1e-12, "{p}");
    }

    #[test]
    fn the_parts_of_a_collada_file_keep_their_own_triangles() {
        // Two cubes of half-size 1, the second 3 m along x: every triangle lies within one of them.
        let cube = |id: &str, dx: i32| {
            let v: Vec<String> = (0..8)
                .map(|i| format!("{} {} {}", [-1, 1][i >> 2] + dx, [-1, 1][(i >> 1) & 1], [-1, 1][i & 1]))
                .collect();
            format!(
                r##"<geometry id="{id}"><mesh><source id="{id}p"><float_array id="{id}a" count="24">{}</float_array>
                <technique_common><accessor source="#{id}a" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
                <vertices id="{id}v"><input semantic="POSITION" source="#{id}p"/></vertices>
                <triangles count="12"><input semantic="VERTEX" source="#{id}v" offset="0"/><p>0 1 3 0 3 2 4 6 7 4 7 5 0 4 5 0 5 1 2 3 7 2 7 6 0 2 6 0 6 4 1 5 7 1 7 3</p></triangles></mesh></geometry>"##,
                v.join(" ")
            )
        };
        let dae = format!(
            r##"<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
            <asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset><library_geometries>{}{}</library_geometries>
            <library_visual_scenes><visual_scene id="s"><node id="a"><instance_geometry url="#a"/></node><node id="b"><instance_geometry url="#b"/></node></visual_scene></library_visual_scenes>
            <scene><instance_visual_scene url="#s"/></scene></COLLADA>"##,
            cube("a", 0),
            cube("b", 3)
        );
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("Two.DAE");
        std::fs::write(&file, dae).unwrap();
        let (v, f) = read_mesh(&file, [0.5, 0.5, 0.5]).unwrap();
        assert_eq!((v.len() / 3, f.len() / 3), (16, 24));
        for t in f.chunks(3) {
            let xs: Vec<f32> = t.iter().map(|&i| v[3 * i as usize]).collect();
            let first = xs.iter().all(|x| (-0.5..=0.5).contains(x));
            let second = xs.iter().all(|x| (1.0..=2.0).contains(x));
            assert!(first || second, "a triangle joins the two parts: x = {xs:?}");
        }
    }

    #[test]
    fn links_that_move_need_mass_and_a_positive_definite_inertia() {
        let with = |mass: &str, inertia: &str| {
            let urdf = format!(
                r#"<robot name="r"><link name="base"/>
                <link name="arm"><inertial><mass value="{mass}"/><inertia {inertia}/></inertial></link>
                <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><limit effort="1" velocity="1"/></joint></robot>"#
            );
            check_inertials(&urdf_rs::read_from_string(&urdf).unwrap(), "r.urdf")
        };
        let pd = r#"ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0""#;
        assert!(with("1", pd).is_ok());
        for (mass, inertia, needle) in [
            ("0", pd, "has no mass"),
            ("-1", pd, "mass -1 kg"),
            ("1", r#"ixx="1" iyy="1" izz="-1" ixy="0" ixz="0" iyz="0""#, "not positive definite"),
            ("1", r#"ixx="1" iyy="1" izz="1" ixy="2" ixz="0" iyz="0""#, "not positive definite"),
        ] {
            let e = with(mass, inertia).unwrap_err().to_string();
            assert!(e.contains("link `arm`, the child of joint `j`,") && e.contains(needle), "{e}");
        }
        // A massless link fixed to its parent is fine (MuJoCo fuses it).
        let fixed = r#"<robot name="r"><link name="base"/><link name="frame"/>
            <joint name="f" type="fixed"><parent link="base"/><child link="frame"/></joint></robot>"#;
        assert!(check_inertials(&urdf_rs::read_from_string(fixed).unwrap(), "r.urdf").is_ok());
    }

    #[test]
    fn joints_that_do_not_form_a_tree_are_named_as_a_loop() {
        let link = |n: &str| {
            format!(
                r#"<link name="{n}"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
            )
        };
        let joint = |n: &str, p: &str, c: &str| {
            format!(
                r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><limit effort="1" velocity="1"/></joint>"#
            )
        };
        let robot = |body: String| urdf_rs::read_from_string(&format!(r#"<robot name="r">{body}</robot>"#)).unwrap();
        let (a, b, c) = (link("a"), link("b"), link("c"));
        let tree = robot(format!("{a}{b}{c}{}{}", joint("j1", "a", "b"), joint("j2", "b", "c")));
        assert_eq!(check_tree(&tree), Ok(()));
        // A four-bar-like closure: c hangs from b and from a.
        let closed =
            robot(format!("{a}{b}{c}{}{}{}", joint("j1", "a", "b"), joint("j2", "b", "c"), joint("j3", "a", "c")));
        let e = check_tree(&closed).unwrap_err();
        assert!(e.contains("link `c` is the child of two joints, `j2` and `j3`") && e.contains("closed loop"), "{e}");
        // A cycle with no root: a → b → c → a.
        let cycle =
            robot(format!("{a}{b}{c}{}{}{}", joint("j1", "a", "b"), joint("j2", "b", "c"), joint("j3", "c", "a")));
        let e = check_tree(&cycle).unwrap_err();
        assert!(e.contains("form a loop") && e.contains("`j"), "{e}");
        let dangling = robot(format!("{a}{}", joint("j1", "a", "nowhere")));
        assert!(check_tree(&dangling).unwrap_err().contains("child link `nowhere`"));
    }
}
