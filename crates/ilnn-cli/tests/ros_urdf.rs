//! URDFs as ROS description packages ship them, on a package these tests write themselves (a folder with
//! `package.xml`, `urdf/` and `meshes/` holding a COLLADA `.dae`, an upper-case `.STL` and an `.obj`):
//! `package://` resolution in every documented way, meshes MuJoCo cannot read handed to it as vertices and
//! faces, what the URDF carries (damping, friction, limits, effort, mimic, inertials) and clear errors.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use ilnn_experiment::mujoco::mujoco_rs::prelude::*;
use ilnn_experiment::mujoco::{MeshSelect, ModelSource, MujocoPlantOptions, load_model_for};

/// A cube of half-size 1 as COLLADA: 8 vertices, 12 triangles.
fn cube_dae() -> String {
    let v: Vec<String> =
        (0..8).map(|i| format!("{} {} {}", [-1, 1][i >> 2], [-1, 1][(i >> 1) & 1], [-1, 1][i & 1])).collect();
    let f = "0 1 3 0 3 2 4 6 7 4 7 5 0 4 5 0 5 1 2 3 7 2 7 6 0 2 6 0 6 4 1 5 7 1 7 3";
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="cube"><mesh>
    <source id="p"><float_array id="pa" count="24">{}</float_array>
      <technique_common><accessor source="#pa" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>{f}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##,
        v.join(" ")
    )
}

/// A tetrahedron as an ASCII STL (4 triangles).
fn tetra_stl() -> String {
    let p = ["0 0 0", "0.2 0 0", "0 0.2 0", "0 0 0.2"];
    let mut s = String::from("solid t\n");
    for t in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        s += "facet normal 0 0 0\nouter loop\n";
        for i in t {
            s += &format!("vertex {}\n", p[i]);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid t\n"
}

/// The same tetrahedron as OBJ.
const TETRA_OBJ: &str = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

/// The URDF: a base fixed to the world (an upper-case STL visual), a shoulder link (COLLADA visual at half
/// scale, OBJ collision; damping, friction, limits, effort), an elbow link with a box collision, a tool
/// frame fixed to the elbow (a mesh on a fused link), Gazebo and transmission blocks; `extra` more XML.
fn urdf(extra: &str) -> String {
    let inertial = |m: f64| {
        format!(
            r#"<inertial><origin xyz="0 0 0.1"/><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"#
        )
    };
    format!(
        r#"<?xml version="1.0"?>
<robot name="my_arm">
  <material name="blue"><color rgba="0.1 0.2 0.9 1"/></material>
  <link name="base_link">{base}
    <visual><geometry><mesh filename="package://my_arm_description/meshes/Base.STL"/></geometry></visual></link>
  <link name="shoulder">{shoulder}
    <visual><origin xyz="0 0 0.1"/><geometry><mesh filename="package://my_arm_description/meshes/link.dae" scale="0.5 0.5 0.5"/></geometry><material name="blue"/></visual>
    <collision><geometry><mesh filename="package://my_arm_description/meshes/tool.obj"/></geometry></collision></link>
  <link name="elbow">{elbow}
    <collision><origin xyz="0 0 0.2"/><geometry><box size="0.04 0.04 0.4"/></geometry></collision></link>
  <link name="tool"><visual><geometry><mesh filename="file://{dir}/meshes/tool.obj"/></geometry></visual></link>
  <joint name="shoulder_joint" type="revolute"><parent link="base_link"/><child link="shoulder"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="40" velocity="3"/><dynamics damping="0.5" friction="0.2"/></joint>
  <joint name="elbow_joint" type="revolute"><parent link="shoulder"/><child link="elbow"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="20" velocity="3"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="elbow"/><child link="tool"/><origin xyz="0 0 0.4" rpy="0 0 1.5707963267948966"/></joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type><joint name="shoulder_joint"/></transmission>
  <gazebo reference="shoulder"><material>Gazebo/Blue</material></gazebo>
  {extra}
</robot>
"#,
        base = inertial(2.0),
        shoulder = inertial(1.0),
        elbow = inertial(0.5),
        dir = "{DIR}",
    )
}

/// Write the package `my_arm_description` into `root` (with `extra` in its URDF); its folder.
fn package(root: &Path, extra: &str) -> PathBuf {
    let p = root.join("my_arm_description");
    std::fs::create_dir_all(p.join("urdf")).unwrap();
    std::fs::create_dir_all(p.join("meshes")).unwrap();
    std::fs::write(p.join("package.xml"), "<package format=\"3\"><name>my_arm_description</name></package>\n").unwrap();
    std::fs::write(p.join("meshes/link.dae"), cube_dae()).unwrap();
    std::fs::write(p.join("meshes/Base.STL"), tetra_stl()).unwrap();
    std::fs::write(p.join("meshes/tool.obj"), TETRA_OBJ).unwrap();
    let text = urdf(extra).replace("{DIR}", &p.canonicalize().unwrap().display().to_string());
    std::fs::write(p.join("urdf/my_arm.urdf"), text).unwrap();
    p
}

/// Every file below `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    files(dir)
}

fn load(urdf: &Path, meshes: MeshSelect, packages: &[(&str, &Path)]) -> Result<MjModel, String> {
    let opts = MujocoPlantOptions {
        meshes,
        packages: packages.iter().map(|(n, p)| (n.to_string(), p.to_path_buf())).collect(),
        ..Default::default()
    };
    load_model_for(&ModelSource::Path(urdf.to_path_buf()), &opts).map_err(|e| e.to_string())
}

fn id(m: &MjModel, kind: MjtObjBase, name: &str) -> usize {
    m.name_to_id(kind, name).unwrap_or_else(|| panic!("no {kind:?} `{name}`"))
}

#[test]
fn a_ros_package_loads_with_its_collada_upper_case_stl_and_obj_meshes() {
    let tmp = tempfile::tempdir().unwrap();
    let pkg = package(tmp.path(), "");
    let urdf = pkg.join("urdf/my_arm.urdf");
    let before = snapshot(&pkg);
    let m = load(&urdf, MeshSelect::All, &[]).unwrap();
    // Four meshes: the base's STL, the shoulder's COLLADA and OBJ, the tool's OBJ.
    assert_eq!(m.ffi().nmesh, 4);
    let verts = |name: &str| m.mesh_vertnum()[id(&m, MjtObjBase::mjOBJ_MESH, name)];
    assert_eq!((verts("shoulder_visual_0"), verts("base_link_visual_0")), (8, 4));
    // The COLLADA cube (half-size 1) at the URDF's scale 0.5: a bounding sphere of radius √3/2.
    let dae_geom = (0..m.ffi().ngeom as usize)
        .find(|&g| m.geom_dataid()[g] == id(&m, MjtObjBase::mjOBJ_MESH, "shoulder_visual_0") as i32)
        .unwrap();
    assert!((m.geom_rbound()[dae_geom] - 3f64.sqrt() / 2.0).abs() < 1e-6, "{}", m.geom_rbound()[dae_geom]);
    // Its material's colour; visual geoms take no part in contacts, collision geoms only with the scene.
    assert_eq!(m.geom_rgba()[dae_geom], [0.1, 0.2, 0.9, 1.0]);
    assert_eq!((m.geom_contype()[dae_geom], m.geom_conaffinity()[dae_geom]), (0, 0));
    let box_geom = (0..m.ffi().ngeom as usize).find(|&g| m.geom_type()[g] == MjtGeomBase::mjGEOM_BOX).unwrap();
    assert_eq!((m.geom_contype()[box_geom], m.geom_conaffinity()[box_geom]), (2, 1));
    // The dynamics come from the inertials alone (meshes add no mass).
    let mass = |b: &str| m.body_mass()[id(&m, MjtObjBase::mjOBJ_BODY, b)];
    assert_eq!((mass("shoulder"), mass("elbow")), (1.0, 0.5));
    // The tool's mesh sits on the elbow (the tool is fused into it) 0.4 m along its z.
    let tool_geom = (0..m.ffi().ngeom as usize)
        .find(|&g| m.geom_dataid()[g] == id(&m, MjtObjBase::mjOBJ_MESH, "tool_visual_0") as i32)
        .unwrap();
    assert_eq!(m.geom_bodyid()[tool_geom] as usize, id(&m, MjtObjBase::mjOBJ_BODY, "elbow"));
    // What the URDF carries: damping and friction loss, the range, the effort as the motor's limit.
    let j = id(&m, MjtObjBase::mjOBJ_JOINT, "shoulder_joint");
    let dof = m.jnt_dofadr()[j] as usize;
    assert_eq!((m.dof_damping()[dof], m.dof_frictionloss()[dof]), (0.5, 0.2));
    assert_eq!(m.jnt_range()[j], [-1.5, 1.5]);
    let a = id(&m, MjtObjBase::mjOBJ_ACTUATOR, "shoulder_joint_motor");
    assert_eq!(m.actuator_ctrlrange()[a], [-40.0, 40.0]);
    // Nothing was written into the package.
    assert_eq!(snapshot(&pkg), before);
    // `meshes = "collision"`: the OBJ collision only; `"none"`: no geometry at all, the same masses.
    let c = load(&urdf, MeshSelect::Collision, &[]).unwrap();
    assert_eq!(c.ffi().nmesh, 1);
    assert!((0..c.ffi().ngeom as usize).all(|g| c.geom_contype()[g] == 2));
    let n = load(&urdf, MeshSelect::None, &[]).unwrap();
    assert_eq!((n.ffi().nmesh, n.ffi().ngeom), (0, 0));
    assert_eq!(n.body_mass(), m.body_mass());
}

#[test]
fn packages_resolve_from_the_file_the_environment_or_beside_the_urdf_and_a_miss_says_where_it_looked() {
    let tmp = tempfile::tempdir().unwrap();
    let pkg = package(&tmp.path().join("ws/src"), "");
    // The URDF alone, away from its package: found only when told where the package is.
    let lone = tmp.path().join("elsewhere/my_arm.urdf");
    std::fs::create_dir_all(lone.parent().unwrap()).unwrap();
    std::fs::copy(pkg.join("urdf/my_arm.urdf"), &lone).unwrap();
    let e = load(&lone, MeshSelect::All, &[]).unwrap_err();
    for needle in [
        "package://my_arm_description/meshes/Base.STL",
        "link `base_link`",
        "[plant] packages (not given)",
        "ROS_PACKAGE_PATH",
        "AMENT_PREFIX_PATH",
        "ancestors",
        "meshes = \"none\"",
    ] {
        assert!(e.contains(needle), "`{needle}` missing from: {e}");
    }
    assert!(load(&lone, MeshSelect::All, &[("my_arm_description", &pkg)]).is_ok());
    // From an experiment file: `[plant] packages`, relative to the file; and the CLI's one-line error.
    let exp = tmp.path().join("elsewhere/e.toml");
    let text = |packages: &str| {
        format!(
            "trials = 2\n[plant]\nmodel = \"my_arm.urdf\"\n{packages}\n[reference]\nkind = \"rest_to_rest\"\n\
             duration = 0.3\nstart = [0.0, 0.0]\ngoal = [0.2, -0.2]\n"
        )
    };
    std::fs::write(&exp, text("")).unwrap();
    let o = ilnn(&["validate", exp.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid `plant.packages`") && stderr(&o).contains("my_arm_description"),
        "{}",
        stderr(&o)
    );
    std::fs::write(&exp, text("packages = { my_arm_description = \"../ws/src/my_arm_description\" }")).unwrap();
    let out = tmp.path().join("run");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Its Gazebo and transmission blocks are dropped without a word.
    assert!(!stderr(&o).contains("gazebo") && !stderr(&o).contains("transmission"), "{}", stderr(&o));
    // ROS_PACKAGE_PATH (the package two levels below an entry) and AMENT_PREFIX_PATH (`share/<name>`).
    let with_env = |var: &str, value: &Path| {
        Command::new(env!("CARGO_BIN_EXE_ilnn"))
            .args(["inspect", lone.to_str().unwrap()])
            .env_remove("ROS_PACKAGE_PATH")
            .env_remove("AMENT_PREFIX_PATH")
            .env(var, value)
            .output()
            .unwrap()
    };
    let o = with_env("ROS_PACKAGE_PATH", &tmp.path().join("ws"));
    assert!(o.status.success(), "{}", stderr(&o));
    let prefix = tmp.path().join("install");
    std::fs::create_dir_all(prefix.join("share")).unwrap();
    std::os::unix::fs::symlink(&pkg, prefix.join("share/my_arm_description")).unwrap();
    let o = with_env("AMENT_PREFIX_PATH", &prefix);
    assert!(o.status.success(), "{}", stderr(&o));
    // Beside an ancestor, as a wheel unpacks: <prefix>/share/<name>/... holds a URDF naming its own package.
    let beside = tmp.path().join("wheel/share");
    std::fs::create_dir_all(&beside).unwrap();
    let unpacked = package(&beside, "");
    std::fs::remove_file(unpacked.join("package.xml")).unwrap();
    assert!(load(&unpacked.join("urdf/my_arm.urdf"), MeshSelect::All, &[]).is_ok());
}

#[test]
fn broken_meshes_and_bad_inertials_are_one_clear_line_and_none_still_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let pkg = package(tmp.path(), "");
    std::fs::write(pkg.join("meshes/link.dae"), "<COLLADA>not a mesh").unwrap();
    let exp = tmp.path().join("e.toml");
    let write = |plant: &str| {
        std::fs::write(
            &exp,
            format!(
                "trials = 3\n[plant]\nmodel = \"my_arm_description/urdf/my_arm.urdf\"\n{plant}\n[reference]\nkind = \"rest_to_rest\"\n\
                 duration = 0.3\nstart = [0.0, 0.0]\ngoal = [0.2, -0.2]\n"
            ),
        )
        .unwrap()
    };
    write("");
    let out = tmp.path().join("run");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert_clean_failure(&o, 2, &["invalid `plant.meshes`", "link.dae", "link `shoulder`", "meshes = \"collision\""]);
    // Without visual meshes the broken COLLADA is not read; with none, no mesh is, and the run says so once.
    write("meshes = \"collision\"");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(pkg.join("meshes/tool.obj")).unwrap();
    write("meshes = \"none\"");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).matches("drops every visual and collision geometry").count(), 1, "{}", stderr(&o));
    // A link that moves without mass: named, exit 2.
    let massless = package(&tmp.path().join("b"), "");
    let text = std::fs::read_to_string(massless.join("urdf/my_arm.urdf")).unwrap();
    let text = text.replacen(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#, 1);
    std::fs::write(massless.join("urdf/my_arm.urdf"), text).unwrap();
    let o = ilnn(&["inspect", massless.join("urdf/my_arm.urdf").to_str().unwrap()]);
    assert_clean_failure(&o, 2, &["link `elbow`, the child of joint `elbow_joint`, has no mass"]);
}

#[test]
fn a_mimic_joint_becomes_an_equality_and_inspect_lists_what_the_urdf_gives() {
    let tmp = tempfile::tempdir().unwrap();
    let extra = r#"<link name="finger"><inertial><mass value="0.1"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="finger_joint" type="revolute"><parent link="elbow"/><child link="finger"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="2" velocity="1"/><mimic joint="elbow_joint" multiplier="0.5" offset="0.1"/></joint>"#;
    let pkg = package(tmp.path(), extra);
    let m = load(&pkg.join("urdf/my_arm.urdf"), MeshSelect::All, &[]).unwrap();
    assert_eq!(m.ffi().neq, 1, "the mimic is an equality");
    assert_eq!(m.eq_data()[0][..2], [0.1, 0.5], "offset and multiplier");
    let o = ilnn(&["inspect", pkg.join("urdf/my_arm.urdf").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "URDF joints:",
        "shoulder_joint revolute range [-1.5, 1.5] effort 40 N·m velocity 3 damping 0.5 friction 0.2; child `shoulder` 1 kg",
        "finger_joint revolute",
        "mimics elbow_joint",
        "meshes: 4 converted, 0 dropped",
        "shoulder visual package://my_arm_description/meshes/link.dae: 8 vertices, 12 triangles",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from:\n{text}");
    }
}

#[test]
fn a_packages_folder_that_does_not_exist_and_a_urdf_loop_are_named_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    package(tmp.path(), "");
    // The URDF's ancestors hold `my_arm_description` too, so the typo could load that copy unnoticed.
    let exp = tmp.path().join("e.toml");
    std::fs::write(
        &exp,
        "trials = 2\n[plant]\nmodel = \"my_arm_description/urdf/my_arm.urdf\"\n\
         packages = { my_arm_description = \"no/such/dir\" }\n[reference]\nkind = \"rest_to_rest\"\n\
         duration = 0.3\nstart = [0.0, 0.0]\ngoal = [0.2, -0.2]\n",
    )
    .unwrap();
    let before = snapshot(tmp.path());
    let needles = ["invalid `plant.packages.my_arm_description`", "`no/such/dir` does not exist"];
    let out = tmp.path().join("run");
    let o = ilnn(&["run", exp.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert_clean_failure(&o, 2, &needles);
    // `validate` lists every problem: this one, and the meshes it leaves unresolved.
    let o = ilnn(&["validate", exp.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(needles.iter().all(|n| stderr(&o).contains(n)), "{}", stderr(&o));
    assert_eq!(snapshot(tmp.path()), before, "nothing written");
    // A joint that closes a loop: the elbow hangs from the shoulder and from the base.
    let looped = package(
        &tmp.path().join("b"),
        r#"<joint name="closing" type="revolute"><parent link="base_link"/><child link="elbow"/><limit effort="1" velocity="1"/></joint>"#,
    );
    let o = ilnn(&["inspect", looped.join("urdf/my_arm.urdf").to_str().unwrap()]);
    assert_clean_failure(
        &o,
        2,
        &["link `elbow` is the child of two joints, `elbow_joint` and `closing`", "closed loop"],
    );
}
