//! Quick look at learning on the analytic arm: `cargo run -p ilnn-core --release --example tune -- [trials]`.
use std::path::Path;

use ilnn_core::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let trials: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(60);
    let cfg_json = args.get(2).cloned().unwrap_or_else(|| "{}".into());
    let cfg: IlnnConfig = serde_json::from_str(&cfg_json).expect("config json");
    let spec = ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] };
    let reference = spec.build(1e-3, Path::new(".")).unwrap();
    let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
    let settings = cfg.validate(2, 2).unwrap();
    let mut ctrl = Ilnn::new(settings, &reference).unwrap();
    let mut x0 = vec![0.0; 4];
    reference.state_at(0, &mut x0);
    let opts = ExperimentOptions { trials, traces: TraceSelect::None, ..ExperimentOptions::default() };
    let mut progress = Progress { next_trial: 0, schedule: Schedule::new(None, reference.intervals()) };
    let log = run_experiment(&mut arm, &mut ctrl, &reference, &x0, &opts, &mut progress, |t, _, _| {
        let s = &t.summary;
        println!(
            "{:4} max {:.3e} rms {:.3e} tau {:.2} learned {}",
            s.trial, s.max_abs_error, s.rms_error, s.max_abs_torque, s.notes.learned_samples
        );
        std::ops::ControlFlow::Continue(())
    });
    if let Some(f) = log.failure {
        println!("failure: {f}");
    }
}
