//! The MuJoCo plant's step and a whole ILNN trial on it allocate nothing in steady state.

use std::path::{Path, PathBuf};

use ilnn::core::plants::testing::{CountingAllocator, count_allocations};
use ilnn::core::{Ilnn, IlnnConfig, ReferenceSpec, Runner, TrialOptions};
use ilnn::mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn an_ilnn_trial_on_mujoco_allocates_nothing_in_steady_state() {
    let model = ModelSource::Path(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/two_link_arm.xml"));
    let mut plant = MujocoPlant::load(&model, &MujocoPlantOptions::default()).unwrap();
    let r = ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap();
    let mut c = Ilnn::new(IlnnConfig::default().validate(2, 2).unwrap(), &r).unwrap();
    let mut runner = Runner::new(4, 2);
    let mut x0 = vec![0.0; 4];
    r.state_at(0, &mut x0);
    let opts = |trial| TrialOptions { trial, horizon: 1000, bound: None, divergence_limit: 10.0, trace: false };
    for t in 0..2 {
        runner.run_trial(&mut plant, &mut c, &r, &x0, opts(t)).unwrap();
    }
    let (log, n) = count_allocations(|| runner.run_trial(&mut plant, &mut c, &r, &x0, opts(2)));
    assert!(log.unwrap().summary.max_abs_error < 1e-2);
    assert_eq!(n, 0, "{n} allocations in one 1000-sample trial on MuJoCo");
}
