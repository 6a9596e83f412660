//! The physics against the testbed: a raw `mj_step` of the two-link model beside one `MujocoPlant` step,
//! and a whole 2000-sample ILNN trial on MuJoCo. `cargo bench --bench mujoco` (after `make mujoco`).

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use ilnn::core::{Ilnn, IlnnConfig, Plant, ReferenceSpec, Runner, TrialOptions};
use ilnn::mujoco::mujoco_rs::prelude::MjModel;
use ilnn::mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions};

fn model() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/two_link_arm.xml")
}

fn benches(c: &mut Criterion) {
    let m = MjModel::from_xml(model()).unwrap();
    let mut data = m.make_data();
    let mut i = 0u32;
    c.bench_function("mj_step/two_link_raw", |b| {
        b.iter(|| {
            if i.is_multiple_of(2000) {
                data.reset();
            }
            i += 1;
            data.ctrl_mut().fill(1.0);
            data.step();
            black_box(data.qpos()[0])
        })
    });
    let mut plant = MujocoPlant::load(&ModelSource::Path(model()), &MujocoPlantOptions::default()).unwrap();
    plant.reset(&[0.0; 4]).unwrap();
    let mut j = 0u32;
    c.bench_function("mujoco_plant/step", |b| {
        b.iter(|| {
            if j.is_multiple_of(2000) {
                plant.reset(&[0.0; 4]).unwrap();
            }
            j += 1;
            black_box(plant.step(black_box(&[1.0, 1.0])).unwrap())
        })
    });
    let r = ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap();
    let mut ctrl = Ilnn::new(IlnnConfig::default().validate(2, 2).unwrap(), &r).unwrap();
    let mut runner = Runner::new(4, 2);
    let mut x0 = vec![0.0; 4];
    r.state_at(0, &mut x0);
    let mut trial = 0;
    let mut group = c.benchmark_group("trial");
    group.sample_size(20);
    group.bench_function("ilnn_2000_samples_on_mujoco", |b| {
        b.iter(|| {
            let opts = TrialOptions { trial, horizon: 2000, bound: None, divergence_limit: 10.0, trace: false };
            trial += 1;
            black_box(runner.run_trial(&mut plant, &mut ctrl, &r, &x0, opts).unwrap().summary.max_abs_error)
        })
    });
    group.finish();
}

criterion_group!(mujoco, benches);
criterion_main!(mujoco);
