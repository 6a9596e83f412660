//! The baselines' learned state on the analytic arm: saved, restored, and continued bit for bit. No
//! simulator.

use std::path::Path;

use ilnn_baselines::{PdIlc, PdIlcConfig};
use ilnn_core::*;

fn reference() -> Reference {
    ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap()
}

fn arm() -> TwoLinkArm {
    TwoLinkArm::new(TwoLinkParams::default()).unwrap()
}

fn x0(r: &Reference) -> Vec<f64> {
    let mut x = vec![0.0; 2 * r.tracked];
    r.state_at(0, &mut x);
    x
}

#[test]
fn baseline_learned_state_round_trips_exactly() {
    let r = reference();
    let mut runner = Runner::new(4, 2);
    let opts = |trial| TrialOptions { trial, horizon: 2000, bound: None, divergence_limit: 10.0, trace: false };
    let mut a = PdIlc::new(&PdIlcConfig { q_cutoff: Some(20.0), ..Default::default() }, &r).unwrap();
    for t in 0..3 {
        runner.run_trial(&mut arm(), &mut a, &r, &x0(&r), opts(t)).unwrap();
    }
    let saved = serde_json::to_string(&a.learned_state().unwrap()).unwrap();
    let mut b = PdIlc::new(&PdIlcConfig { q_cutoff: Some(20.0), ..Default::default() }, &r).unwrap();
    b.restore_state(serde_json::from_str(&saved).unwrap()).unwrap();
    let (ta, tb) = (
        runner.run_trial(&mut arm(), &mut a, &r, &x0(&r), opts(3)).unwrap(),
        runner.run_trial(&mut arm(), &mut b, &r, &x0(&r), opts(3)).unwrap(),
    );
    assert_eq!(ta.summary, tb.summary);
    let mut short = PdIlc::new(
        &PdIlcConfig::default(),
        &ReferenceSpec::Sin4 { duration: 0.5, start: vec![0.0, 0.0], amplitude: vec![0.1, 0.1] }
            .build(1e-3, Path::new("."))
            .unwrap(),
    )
    .unwrap();
    let e = short.restore_state(serde_json::from_str(&saved).unwrap()).unwrap_err().to_string();
    assert!(e.contains("feedforward") && e.contains("expected"), "{e}");
}
