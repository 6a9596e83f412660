//! The runner reads the state through the layout a plant declares: the tracked pair for the error and the
//! trace, the rest as the trace's extra columns; a layout that does not fit the reference is refused by
//! dimension, before the trial starts.

use std::path::Path;

use ilnn_core::*;

/// A unit mass driven by force through a first-order actuator lag: `x = [y; ẏ; f]`, its own third state
/// after the tracked pair (explicit Euler, exact enough for the test's tolerance).
struct LaggedMass {
    x: [f64; 3],
    period: f64,
    declared: Option<StateLayout>,
}

impl Plant for LaggedMass {
    fn state_dim(&self) -> usize {
        3
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn sample_period(&self) -> f64 {
        self.period
    }
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        self.x.copy_from_slice(x0);
        Ok(())
    }
    fn state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        let t = self.period;
        let [y, v, f] = self.x;
        // Actuator time constant 5 ms.
        self.x = [y + t * v, v + t * f, f + t * (u[0] - f) / 5e-3];
        Ok(StepInfo::default())
    }
    fn layout(&self) -> Option<StateLayout> {
        self.declared
    }
}

/// A PD in the tracked coordinate, read through the standard `[y; ẏ]` (what every controller reads).
struct Pd1(Reference);

impl Controller for Pd1 {
    fn name(&self) -> &str {
        "pd1"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        u[0] = 400.0 * (self.0.q_at(k)[0] - x[0]) + 40.0 * (self.0.qd_at(k)[0] - x[1]);
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

fn run(declared: Option<StateLayout>) -> Result<TrialLog, CoreError> {
    let r = ReferenceSpec::RestToRest { duration: 0.5, start: vec![0.0], goal: vec![0.2] }
        .build(1e-3, Path::new("."))
        .unwrap();
    let mut plant = LaggedMass { x: [0.0; 3], period: 1e-3, declared };
    let mut ctrl = Pd1(r.clone());
    let opts = TrialOptions { trial: 0, horizon: r.intervals(), bound: None, divergence_limit: 10.0, trace: true };
    Runner::new(3, 1).run_trial(&mut plant, &mut ctrl, &r, &[0.0; 3], opts)
}

#[test]
fn a_declared_layout_is_read_for_the_error_and_the_trace() {
    let declared = run(Some(StateLayout::tracking(1, 3).unwrap())).unwrap();
    let default = run(None).unwrap();
    // The same layout declared or implied: the same trial, bit for bit.
    assert_eq!(declared.summary.max_abs_error.to_bits(), default.summary.max_abs_error.to_bits());
    let t = declared.trace.expect("traced");
    assert_eq!((t.tracked, t.extra_dim), (1, 1));
    // The error is |q_d − y| from the tracked column, recomputed from the trace.
    let worst = t.q.iter().zip(&t.q_des).map(|(y, d)| (d - y).abs()).fold(0.0, f64::max);
    assert_eq!(worst, declared.summary.max_abs_error);
    assert!(worst > 1e-4 && worst < 0.05, "{worst}");
    // The extra column is the actuator force, one per sample, which drives the mass (above 1 N somewhere).
    assert_eq!(t.extra.len(), t.q.len());
    assert!(t.extra.iter().any(|f| f.abs() > 1.0));
}

#[test]
fn a_layout_that_does_not_fit_the_reference_is_refused_before_the_trial() {
    // Declared as a 1-joint arm in task space with 1 axis: 4 states, the plant has 3.
    let e = run(Some(StateLayout::task_space(1, 1))).unwrap_err();
    assert!(matches!(e, CoreError::Dimension(_)), "{e:?}");
    assert!(e.to_string().contains("state layout"), "{e}");
}
