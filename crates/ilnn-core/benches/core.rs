//! Per-sample costs of the core: one control-and-learn step of the ILNN for each basis and one kernel
//! update. `cargo bench -p ilnn-core` (the baselines' steps: `cargo bench -p ilnn-baselines`).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use ilnn_core::*;

fn reference() -> Reference {
    ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
        .build(1e-3, Path::new("."))
        .unwrap()
}

/// States of one trial of the analytic arm under PD feedback (`K_p = 400`, `K_d = 40`), so benchmarked steps
/// see real data.
fn states(r: &Reference) -> Vec<[f64; 4]> {
    let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
    let mut x = [0.0; 4];
    r.state_at(0, &mut x);
    arm.reset(&x).unwrap();
    let mut u = [0.0; 2];
    (0..r.intervals())
        .map(|k| {
            arm.state(&mut x);
            for j in 0..2 {
                u[j] = 400.0 * (r.q_at(k)[j] - x[j]) + 40.0 * (r.qd_at(k)[j] - x[2 + j]);
            }
            arm.step(&u).unwrap();
            x
        })
        .collect()
}

/// Benchmark one `control` call, cycling through the samples of a trial.
fn step(c: &mut Criterion, name: &str, ctrl: &mut dyn Controller, xs: &[[f64; 4]]) {
    let mut u = [0.0; 2];
    let mut k = 0;
    ctrl.begin_trial(0).unwrap();
    c.bench_function(name, |b| {
        b.iter(|| {
            if k == xs.len() {
                ctrl.end_trial(k, &xs[k - 1]).unwrap();
                ctrl.begin_trial(0).unwrap();
                k = 0;
            }
            ctrl.control(k, black_box(&xs[k]), &mut u).unwrap();
            k += 1;
            black_box(u)
        })
    });
}

fn benches(c: &mut Criterion) {
    let r = reference();
    let xs = states(&r);
    let bases = [
        ("ilnn_step/constant", BasisSpec::Constant),
        ("ilnn_step/taylor", BasisSpec::Taylor { scale: vec![0.01, 0.01, 0.1, 0.1] }),
        (
            "ilnn_step/gaussian",
            BasisSpec::Gaussian { scale: vec![0.01, 0.01, 0.1, 0.1], centres: vec![], width: 1.0, bias: true },
        ),
    ];
    for (name, basis) in bases {
        let cfg = IlnnConfig { basis, gamma_f: vec![30.0], ..Default::default() };
        let mut ilnn = Ilnn::new(cfg.validate(2, 2).unwrap(), &r).unwrap();
        step(c, name, &mut ilnn, &xs);
    }
    let kernel = Kernel::new(&KernelSpec::Pi { proportional: 0.5 }).unwrap();
    let mut memory = vec![0.0; 16];
    c.bench_function("kernel_update/16_values", |b| {
        b.iter(|| {
            kernel.update(&mut memory, 16, |e| black_box(e as f64 * 1e-3));
            black_box(&memory);
        })
    });
}

criterion_group!(core, benches);
criterion_main!(core);
