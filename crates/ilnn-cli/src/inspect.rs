//! `ilnn inspect <model>`: what MuJoCo makes of a model file.

use std::path::Path;

use ilnn_mujoco::mujoco_rs::prelude::*;
use ilnn_mujoco::{ModelSource, joint_names, load_model};

/// Print joints, actuators, timestep, sizes and the mass matrix at the initial pose.
pub fn inspect(path: &Path) -> anyhow::Result<()> {
    let model = load_model(&ModelSource::Path(path.to_path_buf()))?;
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
