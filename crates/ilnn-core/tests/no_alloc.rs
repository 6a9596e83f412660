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
