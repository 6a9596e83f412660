//! `scripts/fetch_mujoco.py` and `scripts/fetch_peers.py`: idempotent, offline once the wheel is cached, and a tampered library is
//! detected and replaced. Runs the script on a temporary folder seeded with the cached wheel (no download).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fetch(deps: &Path) -> std::process::Output {
    Command::new("python3")
        .arg(root().join("scripts/fetch_mujoco.py"))
        .env("ILNN_DEPS_DIR", deps)
        .env("PIP_NO_INDEX", "1") // a download attempt would fail: the test proves there is none
        .output()
        .expect("python3 runs")
}

#[test]
fn provisioning_is_idempotent_and_replaces_a_tampered_library() {
    let wheel = std::fs::read_dir(root().join(".deps/wheels"))
        .expect("`make mujoco` has cached the wheel")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| {
            p.extension().is_some_and(|x| x == "whl")
                && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("mujoco-"))
        })
        .expect("a cached MuJoCo wheel");
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("wheels")).unwrap();
    std::fs::copy(&wheel, dir.path().join("wheels").join(wheel.file_name().unwrap())).unwrap();
    let o = fetch(dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lib = dir.path().join("mujoco-3.17.0/lib/libmujoco.so.3.17.0");
    let good = std::fs::read(&lib).unwrap();
    assert_eq!(
        std::fs::read_link(dir.path().join("mujoco-3.17.0/lib/libmujoco.so")).unwrap(),
        Path::new("libmujoco.so.3.17.0")
    );
    // Again: nothing to do, nothing printed.
    let o = fetch(dir.path());
    assert!(o.status.success() && o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    // Tamper: detected and replaced from the cached wheel.
    let mut bad = good.clone();
    bad[1000] ^= 0xff;
    std::fs::write(&lib, &bad).unwrap();
    let o = fetch(dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("replacing it"), "{err}");
    assert_eq!(std::fs::read(&lib).unwrap(), good);
    // No temporary files left.
    let left: Vec<_> =
        std::fs::read_dir(lib.parent().unwrap()).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn peer_models_are_provisioned_offline_from_the_cached_wheel_and_only_once() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("wheels")).unwrap();
    let wheels = [
        "dm_control-1.0.50-py3-none-any.whl",
        "example_robot_data-6.0.0-0-py3-none-any.whl",
        "gymnasium_robotics-1.4.2-py3-none-any.whl",
    ];
    for name in wheels {
        let wheel = root().join(".deps/wheels").join(name);
        assert!(wheel.is_file(), "`make peers` has cached {name}");
        let to = dir.path().join("wheels").join(name);
        std::fs::hard_link(&wheel, &to).or_else(|_| std::fs::copy(&wheel, &to).map(drop)).unwrap();
    }
    let peers = |deps: &Path| {
        Command::new("python3")
            .arg(root().join("scripts/fetch_peers.py"))
            .env("ILNN_DEPS_DIR", deps)
            .env("PIP_NO_INDEX", "1")
            .output()
            .expect("python3 runs")
    };
    let o = peers(dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let models = dir.path().join("dm_control-1.0.50/dm_control");
    for m in
        ["suite/reacher.xml", "suite/manipulator.xml", "suite/common/materials.xml", "third_party/kinova/jaco_arm.xml"]
    {
        assert!(models.join(m).is_file(), "{m} missing");
    }
    assert!(models.join("third_party/kinova/meshes_decimated/arm.stl").is_file());
    // The ROS description packages, in their layout: package.xml, the four URDFs and the meshes they name.
    let erd = dir.path().join("example-robot-data-6.0.0/share/example-robot-data");
    // (Its package.xml names it `example_robot_descriptions`; the URIs say `example-robot-data`, the folder.)
    assert!(
        std::fs::read_to_string(erd.join("package.xml")).unwrap().contains("<name>example_robot_descriptions</name>")
    );
    for urdf in [
        "robots/ur_description/urdf/ur5_robot.urdf",
        "robots/panda_description/urdf/panda.urdf",
        "robots/so_arm_description/urdf/so100.urdf",
        "robots/kinova_description/robots/kinova.urdf",
    ] {
        let text = std::fs::read_to_string(erd.join(urdf)).unwrap();
        for uri in text.split("filename=\"package://example-robot-data/").skip(1) {
            let file = &uri[..uri.find('"').unwrap()];
            assert!(erd.join(file).is_file(), "{urdf} names {file}, which is missing");
        }
    }
    assert!(!erd.join("robots/ur_description/urdf/ur10_robot.urdf").exists(), "only what is needed is extracted");
    // The arms with the repository's gripper attached: its five mimics, the Panda's own hand replaced.
    let composed = std::fs::read_to_string(erd.join("robots/panda_description/urdf/panda_robotiq85.urdf")).unwrap();
    assert_eq!(composed.matches("<mimic ").count(), 5, "{composed}");
    assert!(composed.contains("gripper_mount") && !composed.contains("panda_finger_joint1"));
    assert!(erd.join("robots/xarm_description/urdf/xarm7_robotiq85.urdf").is_file());
    // The kitchen Franka's assets as published, with the scene that includes them.
    let kitchen = dir.path().join("gymnasium-robotics-1.4.2/gymnasium_robotics/envs/assets/kitchen_franka");
    let scene = std::fs::read_to_string(kitchen.join("franka_panda.xml")).unwrap();
    assert!(
        scene.contains("franka_assets/chain.xml") && kitchen.join("franka_assets/meshes/collision/link7.stl").is_file()
    );
    assert!(
        !dir.path()
            .join("gymnasium-robotics-1.4.2/gymnasium_robotics/envs/assets/kitchen_franka/kitchen_assets")
            .exists()
    );
    // Again: nothing to do, nothing printed; no temporary folder left.
    let o = peers(dir.path());
    assert!(o.status.success() && o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    let hidden: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
    // Without the cached wheel and without an index: a clear error, exit 2.
    let empty = tempfile::tempdir().unwrap();
    let o = peers(empty.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("fetch_peers: error: `pip download dm-control==1.0.50` failed"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
