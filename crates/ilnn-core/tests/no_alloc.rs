//! The per-sample control loop allocates nothing in steady state: a counting global allocator watches whole
//! trials (plant step, error, deadzone, basis, control law, learning) after the first ones have filled the
//! caches. (Every controller of the registry, the baselines included, is held to the same in
//! `crates/ilnn-experiment/tests/registry.rs`; this file covers the ILNN's bases and its learning of `Ĝ`.)

use std::path::Path;

use ilnn_core::plants::testing::{CountingAllocator, count_allocations};
use ilnn_core::*;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn reference() -> Reference {
    ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap()
}

/// Allocations during one trial of `ctrl` after `warm` trials, and the number of samples that learned in it.
fn steady_trial(ctrl: &mut dyn Controller, warm: usize) -> (usize, usize) {
    let r = reference();
    let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
    let mut runner = Runner::new(4, 2);
    let mut x0 = vec![0.0; 4];
    r.state_at(0, &mut x0);
    let opts = |trial| TrialOptions { trial, horizon: 1000, bound: None, divergence_limit: 10.0, trace: false };
    for t in 0..warm {
        runner.run_trial(&mut arm, ctrl, &r, &x0, opts(t)).unwrap();
    }
    let (log, n) = count_allocations(|| runner.run_trial(&mut arm, ctrl, &r, &x0, opts(warm)));
    let summary = log.unwrap().summary;
    assert!(summary.max_abs_error.is_finite());
    (n, summary.notes.learned_samples)
}

/// Allocations during one trial of `ctrl` after `warm` trials.
fn allocations_in_steady_trial(ctrl: &mut dyn Controller, warm: usize) -> usize {
    steady_trial(ctrl, warm).0
}

#[test]
fn ilnn_steady_state_trials_allocate_nothing() {
    let r = reference();
    let bases = [
        BasisSpec::Constant,
        BasisSpec::Taylor { scale: vec![0.01, 0.01, 0.1, 0.1] },
        BasisSpec::Gaussian { scale: vec![0.01, 0.01, 0.1, 0.1], centres: vec![], width: 1.0, bias: true },
    ];
    for basis in bases {
        let cfg = IlnnConfig { basis: basis.clone(), gamma_f: vec![30.0], ..Default::default() };
        let mut c = Ilnn::new(cfg.validate(2, 2).unwrap(), &r).unwrap();
        // Learning is still active in trial 2 (errors outside the deadzone), so this covers the updates too.
        let n = allocations_in_steady_trial(&mut c, 2);
        assert_eq!(n, 0, "{basis:?}: {n} allocations in one 1000-sample trial");
    }
}

#[test]
fn the_counter_counts() {
    let (v, n) = count_allocations(|| Vec::<u8>::with_capacity(10));
    assert!(n >= 1 && v.capacity() >= 10);
}

#[test]
fn learning_g_allocates_only_in_its_projection_and_pseudo_inverse_refresh() {
    // With γ_g > 0 each learning update of network k reprojects Ĝ_k (an SVD of an n × m matrix and its
    // copies) and the next control at k refreshes the cached pseudo-inverse (another SVD): a bounded number
    // of allocations per learned sample, and none in a sample that does not learn (docs/algorithm.md).
    let r = reference();
    let cfg = IlnnConfig { gamma_g: vec![0.05], ..Default::default() };
    let mut c = Ilnn::new(cfg.validate(2, 2).unwrap(), &r).unwrap();
    let (n, learned) = steady_trial(&mut c, 2);
    assert!(learned > 0, "this trial still learns");
    assert!(n > 0, "learning Ĝ does allocate (the claim in the docs is about γ_g = 0)");
    assert!(n <= 40 * learned, "{n} allocations for {learned} learned samples");
}

/// The analytic arm behind motors that clip at `±limit` N·m (what a MuJoCo motor's `ctrlrange` does).
struct Clipped {
    arm: TwoLinkArm,
    limit: f64,
    u: [f64; 2],
}

impl Plant for Clipped {
    fn state_dim(&self) -> usize {
        self.arm.state_dim()
    }
    fn input_dim(&self) -> usize {
        2
    }
    fn sample_period(&self) -> f64 {
        self.arm.sample_period()
    }
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        self.arm.reset(x0)
    }
    fn state(&self, x: &mut [f64]) {
        self.arm.state(x)
    }
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        let mut info = StepInfo::default();
        for (j, (c, u)) in self.u.iter_mut().zip(u).enumerate() {
            *c = u.clamp(-self.limit, self.limit);
            if *c != *u {
                info.saturated += 1;
                info.first_saturated.get_or_insert(j);
            }
        }
        self.arm.step(&self.u).map(|_| info)
    }
    fn input_limits(&self) -> Option<Vec<(f64, f64)>> {
        Some(vec![(-self.limit, self.limit); 2])
    }
}

#[test]
fn the_anti_windup_allocates_nothing_where_it_holds_the_learning() {
    // Motors of ±10 N·m that the 1 s reach's law passes at many samples, trial after trial, on the cached
    // pseudo-inverse (constant basis) and on the damped solve (Taylor).
    let r = reference();
    for basis in [BasisSpec::Constant, BasisSpec::Taylor { scale: vec![0.01, 0.01, 0.1, 0.1] }] {
        let cfg = IlnnConfig { basis: basis.clone(), ..Default::default() };
        let mut c = Ilnn::new(cfg.validate(2, 2).unwrap(), &r).unwrap();
        let mut arm = Clipped { arm: TwoLinkArm::new(TwoLinkParams::default()).unwrap(), limit: 10.0, u: [0.0; 2] };
        c.set_input_limits(&arm.input_limits().unwrap());
        let mut runner = Runner::new(4, 2);
        let mut x0 = vec![0.0; 4];
        r.state_at(0, &mut x0);
        let opts = |trial| TrialOptions { trial, horizon: 1000, bound: None, divergence_limit: 10.0, trace: false };
        for t in 0..3 {
            runner.run_trial(&mut arm, &mut c, &r, &x0, opts(t)).unwrap();
        }
        let (log, n) = count_allocations(|| runner.run_trial(&mut arm, &mut c, &r, &x0, opts(3)));
        let summary = log.unwrap().summary;
        let held = summary.notes.windup_held;
        assert!(summary.first_saturation.is_some() && held > 0, "{basis:?}: the anti-windup held nothing");
        assert_eq!(n, 0, "{basis:?}: {n} allocations in one 1000-sample trial ({held} held)");
    }
}
