//! Segmental training: the recorded error never exceeds the bound by more than one sample's growth, the
//! horizon follows the schedule, and training ends with the whole trajectory tracked within the precision.

use std::ops::ControlFlow;
use std::path::Path;

use ilnn_core::*;
use proptest::prelude::*;

fn run(reference: &Reference, seg: SegmentalConfig, trials: usize) -> ExperimentLog {
    let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
    let mut c = Ilnn::new(IlnnConfig::default().validate(2, 2).unwrap(), reference).unwrap();
    let mut x0 = vec![0.0; 4];
    reference.state_at(0, &mut x0);
    let opts = ExperimentOptions { trials, traces: TraceSelect::All, ..ExperimentOptions::default() };
    let mut p = Progress { next_trial: 0, schedule: Schedule::new(Some(seg), reference.intervals()) };
    run_experiment(&mut arm, &mut c, reference, &x0, &opts, &mut p, |_, _, _| ControlFlow::Continue(()))
}

/// Check every trial of a segmental log against the bound `b`.
fn check_bounded(log: &ExperimentLog, b: f64, period: f64) -> Result<(), TestCaseError> {
    prop_assert!(log.failure.is_none(), "{:?}", log.failure);
    for (summary, (_, trace)) in log.trials.iter().zip(&log.traces) {
        let dof = trace.tracked;
        let err =
            |k: usize| (0..dof).map(|j| (trace.q_des[k * dof + j] - trace.q[k * dof + j]).abs()).fold(0.0, f64::max);
        let last = trace.samples() - 1;
        for k in 0..last {
            prop_assert!(
                err(k) <= b,
                "trial {}: sample {k} has {:e} > B = {b:e} before the stop",
                summary.trial,
                err(k)
            );
        }
        match summary.stopped_at {
            Some(k) => {
                prop_assert_eq!(k, last);
                // One sample's growth: |e(k) − e(k−1)| ≤ T · max |q̇_d − q̇| over the step (25% slack for the
                // velocity error between the samples).
                let ev = |k: usize| {
                    (0..dof).map(|j| (trace.qd_des[k * dof + j] - trace.qd[k * dof + j]).abs()).fold(0.0, f64::max)
                };
                let growth = 1.25 * period * ev(k).max(ev(k - 1)) + 1e-12;
                prop_assert!(
                    err(k) <= b + growth,
                    "trial {}: stop sample {k}: {:e} > B + {growth:e}",
                    summary.trial,
                    err(k)
                );
            }
            None => prop_assert!(err(last) <= b),
        }
        prop_assert!(summary.max_abs_error <= b + 1e-3 * b + 1e-9 || summary.stopped_at.is_some());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    #[test]
    fn no_recorded_error_exceeds_the_bound_by_more_than_one_sample(
        b in 5e-4f64..4e-3,
        p_frac in 0.1f64..0.6,
        g1 in -1.0f64..1.0,
        g2 in -1.0f64..1.0,
        duration in 0.2f64..0.6,
        init in any::<bool>(),
    ) {
        let r = ReferenceSpec::RestToRest { duration, start: vec![0.0, 0.0], goal: vec![g1, g2] }
            .build(1e-3, Path::new("."))
            .unwrap();
        let seg = SegmentalConfig { enabled: true, bound: b, precision: p_frac * b, growth: Growth::ToEnd, init_from_last: init };
        let log = run(&r, seg, 15);
        check_bounded(&log, b, 1e-3)?;
    }
}

#[test]
fn whole_trajectory_ends_within_the_precision_and_peak_stays_near_the_bound() {
    let r = ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap();
    let (b, p) = (2e-3, 2e-4);
    let seg = SegmentalConfig { enabled: true, bound: b, precision: p, growth: Growth::ToEnd, init_from_last: true };
    let log = run(&r, seg, 40);
    check_bounded(&log, b, 1e-3).unwrap();
    assert!(trial::metrics::peak_error(&log.trials) <= 1.05 * b);
    let last = log.trials.last().unwrap();
    assert!(last.completed && last.horizon == 2000 && last.max_abs_error < p, "{last:?}");
    // The horizon only shrinks to a stop sample or grows to the end.
    for w in log.trials.windows(2) {
        let next = w[0].stopped_at.unwrap_or(if w[0].max_abs_error < p { 2000 } else { w[0].horizon });
        assert_eq!(w[1].horizon, next.max(1), "after trial {}", w[0].trial);
    }
    // Step growth: the horizon grows by at most the step.
    let seg = SegmentalConfig {
        enabled: true,
        bound: b,
        precision: p,
        growth: Growth::Step { samples: 100 },
        init_from_last: true,
    };
    let log = run(&r, seg, 30);
    for w in log.trials.windows(2) {
        assert!(w[1].horizon <= w[0].horizon.max(w[0].stopped_at.unwrap_or(0)) + 100);
    }
}
