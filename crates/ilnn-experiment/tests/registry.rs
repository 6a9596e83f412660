//! Every controller of the registry, from its default settings, on the analytic two-link arm: named as its
//! entry, allocation-free per sample in a steady trial (its between-trial step aside), and resumable (its learned state, saved and
//! restored into a new instance, continues bit-identically). A controller added to the registry is held to
//! all of it without touching this file.

use std::path::Path;

use ilnn_core::plants::testing::{CountingAllocator, count_allocations, uncounted};
use ilnn_core::{
    ArmDynamics, Controller, CoreError, Reference, ReferenceSpec, Runner, TrialNotes, TrialOptions, TwoLinkArm,
    TwoLinkParams,
};
use ilnn_experiment::{BaselinesConfig, ControllerEntry, Registry, Runnable};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn reference() -> Reference {
    ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap()
}

fn arm() -> TwoLinkArm {
    TwoLinkArm::new(TwoLinkParams::default()).unwrap()
}

fn build(entry: &dyn ControllerEntry, r: &Reference) -> Box<dyn Runnable> {
    let mut exact = || -> Result<Box<dyn ArmDynamics + Send>, CoreError> { Ok(Box::new(arm())) };
    entry.build_default(r, &mut exact).unwrap_or_else(|e| panic!("{}: {e}", entry.kind()))
}

/// What the per-sample loop allocates: a controller's between-trial step (a lifted ILC's linearisation and
/// sweep allocate by design; `ilnn bench` times them) is left out of the count.
struct PerSample<'a>(&'a mut dyn Runnable);

impl Controller for PerSample<'_> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn begin_trial(&mut self, trial: usize) -> Result<(), CoreError> {
        self.0.begin_trial(trial)
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        self.0.control(k, x, u)
    }
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        uncounted(|| self.0.end_trial(k_end, x_end))
    }
    fn parameter_count(&self) -> usize {
        self.0.parameter_count()
    }
}

fn opts(trial: usize) -> TrialOptions {
    TrialOptions { trial, horizon: 1000, bound: None, divergence_limit: 10.0, trace: false }
}

fn x0(r: &Reference) -> Vec<f64> {
    let mut x = vec![0.0; 4];
    r.state_at(0, &mut x);
    x
}

#[test]
fn every_controller_of_the_registry_is_named_allocation_free_and_resumable() {
    let r = reference();
    let registry = Registry::builtin();
    assert_eq!(registry.kinds().count(), 11);
    for entry in registry.entries() {
        let kind = entry.kind();
        let mut ctrl = build(entry, &r);
        assert_eq!(ctrl.name(), kind.name(), "the controller names itself as its entry");
        let mut runner = Runner::new(4, 2);
        let (mut plant, x0) = (arm(), x0(&r));
        for t in 0..2 {
            runner.run_trial(&mut plant, ctrl.as_mut(), &r, &x0, opts(t)).unwrap();
        }
        let saved = ctrl.save_state();
        let (log, allocations) =
            count_allocations(|| runner.run_trial(&mut plant, &mut PerSample(ctrl.as_mut()), &r, &x0, opts(2)));
        let continued = log.unwrap().summary;
        assert!(continued.max_abs_error.is_finite(), "{kind}");
        assert_eq!(allocations, 0, "{kind}: {allocations} allocations in one 1000-sample steady trial");
        // A new instance with the saved state runs trial 2 exactly as the first did.
        let mut restored = build(entry, &r);
        if let Some(state) = saved {
            restored.load_state(state).unwrap();
        }
        let again = runner.run_trial(&mut arm(), restored.as_mut(), &r, &x0, opts(2)).unwrap().summary;
        assert_eq!(again.max_abs_error.to_bits(), continued.max_abs_error.to_bits(), "{kind}");
        assert_eq!(again, continued, "{kind}");
    }
}

#[test]
fn every_baseline_owns_one_section_and_the_ilnn_none() {
    let registry = Registry::builtin();
    let defaults = serde_json::to_value(BaselinesConfig::default()).unwrap();
    let mut sections = Vec::new();
    for entry in registry.entries() {
        match entry.section() {
            None => assert!(entry.task_space(), "only the ILNN, configured by [controller], tracks task space"),
            Some(s) => {
                assert_eq!(entry.section_json(&BaselinesConfig::default()).as_ref(), defaults.get(s), "{s}");
                sections.push(s.to_string());
            }
        }
    }
    let mut fields: Vec<String> = defaults.as_object().unwrap().keys().cloned().collect();
    fields.sort();
    sections.sort();
    assert_eq!(fields, sections, "every section of [baselines] has its entry, and no more");
}
