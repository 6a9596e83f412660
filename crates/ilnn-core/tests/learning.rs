//! Learning on the analytic arm: convergence, independence of the local networks, determinism, state
//! round trips, the one-sample lead, the least-norm law, and divergence detection. No simulator.

use std::ops::ControlFlow;
use std::path::Path;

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

fn ilnn(cfg: &IlnnConfig, r: &Reference) -> Ilnn {
    Ilnn::new(cfg.validate(2, 2).unwrap(), r).unwrap()
}

fn run(cfg: &IlnnConfig, trials: usize) -> ExperimentLog {
    let r = reference();
    let mut c = ilnn(cfg, &r);
    let opts = ExperimentOptions { trials, traces: TraceSelect::None, ..ExperimentOptions::default() };
    let mut p = Progress { next_trial: 0, schedule: Schedule::new(None, r.intervals()) };
    run_experiment(&mut arm(), &mut c, &r, &x0(&r), &opts, &mut p, |_, _, _| ControlFlow::Continue(()))
}

fn errors(log: &ExperimentLog) -> Vec<f64> {
    log.trials.iter().map(|t| t.max_abs_error).collect()
}

#[test]
fn converges_below_1e4_within_20_trials_and_stays_at_the_floor() {
    let log = run(&IlnnConfig::default(), 200);
    assert!(log.failure.is_none(), "{:?}", log.failure);
    let e = errors(&log);
    let first = e.iter().position(|v| *v < 1e-4).expect("reaches 1e-4");
    assert!(first <= 20, "first trial below 1e-4: {first}; errors {:?}", &e[..25]);
    // The floor is set by the deadzone: |e_q| ≤ ε/Λ = 5e-5/20 = 2.5e-6 (and not far below it).
    let floor = 5e-5 / 20.0;
    let reached = e.iter().position(|v| *v < 1.1 * floor).expect("reaches the deadzone floor");
    let mut best = e[reached];
    for (i, v) in e.iter().enumerate().skip(reached) {
        best = best.min(*v);
        assert!(*v <= 1.05 * best, "trial {i}: {v:e} grew more than 5% above its best {best:e}");
    }
    assert!(e[199] < 1.01 * floor && e[199] > 0.5 * floor, "floor {:e}", e[199]);
}

#[test]
fn training_a_segment_leaves_every_later_weight_untouched() {
    // With Ĝ fixed (γ_g = 0) and with Ĝ learned (γ_g > 0): every weight of a network at k ≥ H keeps its
    // bits, and every kind of weight inside the segment learns.
    for gamma_g in [0.0, 0.1] {
        let r = reference();
        let mut c = ilnn(&IlnnConfig { gamma_g: vec![gamma_g], ..IlnnConfig::default() }, &r);
        let before = c.state().clone();
        let h = 700;
        let mut runner = Runner::new(4, 2);
        for trial in 0..5 {
            let opts = TrialOptions { trial, horizon: h, bound: None, divergence_limit: 10.0, trace: false };
            runner.run_trial(&mut arm(), &mut c, &r, &x0(&r), opts).unwrap();
        }
        let after = c.state();
        let (n, l) = (after.n, after.basis_len);
        let per = |v: &[f64]| v.len() / after.samples;
        let mut weights = vec![("xdot", &before.xdot, &after.xdot), ("wf", &before.wf, &after.wf)];
        if gamma_g > 0.0 {
            weights.push(("wg", &before.wg, &after.wg));
        }
        for (name, a, b) in weights {
            let s = per(a);
            let untouched = a[h * s..].iter().zip(&b[h * s..]).all(|(p, q)| p.to_bits() == q.to_bits());
            assert!(untouched, "γ_g = {gamma_g}, {name}: a weight at k ≥ {h} changed");
            assert!(a[..h * s] != b[..h * s], "γ_g = {gamma_g}, {name}: nothing inside the segment learned");
        }
        let s = per(&after.g_offset);
        assert_eq!(&before.g_offset[h * s..], &after.g_offset[h * s..], "γ_g = {gamma_g}: Ŵ_l(init) beyond H");
        if gamma_g == 0.0 {
            assert!(after.wg.iter().all(|w| *w == 0.0), "γ_g = 0 learns no Ĝ");
        }
        assert!(after.updates[h..].iter().all(|u| *u == 0) && after.updates[h - 1] > 0);
        assert_eq!(n * l, per(&after.wf));
    }
}

#[test]
fn identical_runs_are_bit_identical_and_saved_state_continues_exactly() {
    let r = reference();
    let cfg = IlnnConfig { basis: BasisSpec::Taylor { scale: vec![0.01, 0.01, 0.1, 0.1] }, ..Default::default() };
    let mut runner = Runner::new(4, 2);
    let mut trial = |c: &mut Ilnn, i: usize| {
        let opts = TrialOptions { trial: i, horizon: 2000, bound: None, divergence_limit: 10.0, trace: true };
        runner.run_trial(&mut arm(), c, &r, &x0(&r), opts).unwrap()
    };
    let mut a = ilnn(&cfg, &r);
    let mut b = ilnn(&cfg, &r);
    for i in 0..5 {
        let (ta, tb) = (trial(&mut a, i), trial(&mut b, i));
        assert_eq!(ta, tb, "trial {i} differs between identical runs");
    }
    // Save, restore through JSON, and continue: the next trial is the same to the bit.
    let json = serde_json::to_string(a.state()).unwrap();
    let restored: IlnnState = serde_json::from_str(&json).unwrap();
    assert_eq!(&restored, a.state());
    let mut c = Ilnn::with_state(cfg.validate(2, 2).unwrap(), &r, restored).unwrap();
    let (ta, tc) = (trial(&mut a, 5), trial(&mut c, 5));
    let bits = |t: &TrialLog| t.trace.as_ref().unwrap().q.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&ta), bits(&tc));
    assert_eq!(ta.summary, tc.summary);
}

#[test]
fn lead_one_stays_at_its_floor_where_lead_zero_does_not() {
    let lead1 = run(&IlnnConfig::default(), 80);
    let lead0 = run(&IlnnConfig { lead: 0, ..Default::default() }, 80);
    assert!(lead1.failure.is_none());
    let e1 = errors(&lead1);
    assert!(e1[79] < 1e-4);
    // Lead 0 learns at first, then diverges (or at least blows far above lead 1's floor).
    let e0 = errors(&lead0);
    assert!(e0[1] < e0[0], "lead 0 learns in its first trials");
    let blew_up = lead0.failure.is_some() || e0.last().unwrap() > &(100.0 * e1[79]);
    assert!(blew_up, "lead 0 stayed at its floor: {:?}", e0.last());
    if let Some(CoreError::Diverged { trial, sample, .. }) = &lead0.failure {
        assert!(*trial > 3 && *sample < 2001);
    }
}

#[test]
fn other_bases_and_g_learning_converge() {
    let taylor = IlnnConfig { basis: BasisSpec::Taylor { scale: vec![0.01, 0.01, 0.1, 0.1] }, ..Default::default() };
    let gauss = IlnnConfig {
        basis: BasisSpec::Gaussian { scale: vec![0.01, 0.01, 0.1, 0.1], centres: vec![], width: 1.0, bias: true },
        gamma_f: vec![30.0],
        ..Default::default()
    };
    let learn_g = IlnnConfig { gamma_g: vec![0.01], ..Default::default() };
    for (name, cfg) in [("taylor", taylor), ("gaussian", gauss), ("learn Ĝ", learn_g)] {
        let log = run(&cfg, 40);
        assert!(log.failure.is_none(), "{name}: {:?}", log.failure);
        let e = errors(&log);
        assert!(e[39] < 1e-4, "{name}: final {:e}", e[39]);
    }
}

#[test]
fn literal_formulation_learns() {
    let cfg = IlnnConfig {
        formulation: Formulation::Literal { k1: vec![50.0] },
        deadzone: vec![1e-4, 1e-4, 1e-3, 1e-3],
        ..Default::default()
    };
    let log = run(&cfg, 40);
    assert!(log.failure.is_none());
    let e = errors(&log);
    assert!(e[39] < e[0] / 50.0, "literal: {:e} → {:e}", e[0], e[39]);
}

#[test]
fn rough_nominal_inertia_still_converges() {
    // Off by up to 8x from the true M⁻¹ diagonal; the larger modelling error wants a wider deadzone (with the
    // default 2e-4 this nominal drifts away after converging).
    let cfg = IlnnConfig {
        nominal: NominalG::DiagonalInertia { inertia: vec![8.0, 0.1] },
        deadzone: vec![1e-3],
        ..Default::default()
    };
    let e = errors(&run(&cfg, 60));
    assert!(e[59] < 1e-4, "{:e}", e[59]);
}

/// A unit mass on a rail pushed by two thrusters with gains 1 and 2: `q̈ = u1 + 2 u2`.
struct TwoThrusters {
    x: [f64; 2],
}

impl Plant for TwoThrusters {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        2
    }
    fn sample_period(&self) -> f64 {
        1e-3
    }
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        self.x.copy_from_slice(x0);
        Ok(())
    }
    fn state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        problem::plant::check_len("input", u.len(), 2)?;
        problem::plant::check_finite_input(u)?;
        let a = u[0] + 2.0 * u[1] - 3.0 * self.x[0].sin();
        self.x[0] += 1e-3 * self.x[1] + 0.5e-6 * a;
        self.x[1] += 1e-3 * a;
        Ok(StepInfo::default())
    }
}

#[test]
fn more_inputs_than_tracked_coordinates_gives_the_least_norm_input() {
    let r = ReferenceSpec::Sin4 { duration: 1.0, start: vec![0.0], amplitude: vec![0.5] }
        .build(1e-3, Path::new("."))
        .unwrap();
    let cfg = IlnnConfig { nominal: NominalG::Matrix { rows: vec![vec![0.8, 1.5]] }, ..Default::default() };
    let mut c = Ilnn::new(cfg.validate(1, 2).unwrap(), &r).unwrap();
    let mut plant = TwoThrusters { x: [0.0; 2] };
    plants::testing::check_plant(&mut plant, &[0.1, 0.0], 1.0, 100).unwrap();
    let mut runner = Runner::new(2, 2);
    let mut last = f64::INFINITY;
    for trial in 0..40 {
        let opts = TrialOptions { trial, horizon: 1000, bound: None, divergence_limit: 10.0, trace: true };
        let t = runner.run_trial(&mut plant, &mut c, &r, &[0.0, 0.0], opts).unwrap();
        // Least norm: u ∥ Ĝᵀ = [0.8, 1.5], i.e. u2 = 1.875 u1 at every sample.
        for u in t.trace.as_ref().unwrap().u.chunks(2) {
            assert!((u[1] - 1.875 * u[0]).abs() <= 1e-9 * (1.0 + u[0].abs()), "{u:?}");
        }
        last = t.summary.max_abs_error;
    }
    assert!(last < 1e-4, "final {last:e}");
}

#[test]
fn singular_value_clamp_and_eq11_premise_are_reported() {
    let r = reference();
    let cfg = IlnnConfig {
        gamma_g: vec![0.01],
        sv_band: [0.5, 2.0],
        nominal: NominalG::DiagonalInertia { inertia: vec![8.0, 1.0] }, // σ = 1/8 < 0.5: clamped
        deadzone: vec![1e-3, 4e-3],
        k2: K2Mode::Eq11 { relative_error: 0.5, cap: 5.0 }, // ε_min/ε_max = 0.25 < ‖E‖ = 0.5
        ..Default::default()
    };
    let mut c = ilnn(&cfg, &r);
    let mut runner = Runner::new(4, 2);
    let opts = TrialOptions { trial: 0, horizon: 2000, bound: None, divergence_limit: 10.0, trace: false };
    let t = runner.run_trial(&mut arm(), &mut c, &r, &x0(&r), opts).unwrap();
    assert!(t.summary.notes.sv_clamped > 0);
    assert!(t.summary.notes.k2_premise_failed);
    assert_eq!(t.summary.notes.k2_max, Some(5.0));
    // Premise holds (equal widths); eq. (11) asks for 0.5/(ε − 0.5ε)·‖u'‖ = 1000‖u'‖, far above the cap.
    let ok =
        IlnnConfig { deadzone: vec![1e-3], k2: K2Mode::Eq11 { relative_error: 0.5, cap: 20.0 }, ..Default::default() };
    let mut c = ilnn(&ok, &r);
    let t = runner.run_trial(&mut arm(), &mut c, &r, &x0(&r), opts).unwrap();
    assert!(!t.summary.notes.k2_premise_failed);
    assert_eq!(t.summary.notes.k2_max, Some(20.0));
}

#[test]
fn an_unstable_gain_is_caught_as_divergence_with_trial_and_sample() {
    let log = run(&IlnnConfig { gamma: vec![5e4], gamma_f: vec![5e4], ..Default::default() }, 30);
    match log.failure {
        Some(CoreError::Diverged { trial, sample, ref what }) => {
            assert!(sample <= 2000 && !what.is_empty());
            assert_eq!(log.trials.len(), trial, "every trial before the divergence is kept");
            assert!(log.trials.iter().all(|t| t.max_abs_error.is_finite()));
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn bad_settings_name_their_key() {
    let cases: Vec<(IlnnConfig, &str)> = vec![
        (IlnnConfig { deadzone: vec![-1e-3], ..Default::default() }, "controller.deadzone"),
        (IlnnConfig { deadzone: vec![f64::NAN], ..Default::default() }, "controller.deadzone"),
        (IlnnConfig { kernel: KernelSpec::PreviousTrial, ..Default::default() }, "controller.kernel"),
        (IlnnConfig { kernel_f: KernelSpec::Pi { proportional: -0.9 }, ..Default::default() }, "controller.kernel_f"),
        (IlnnConfig { gamma: vec![1.0, 2.0, 3.0], ..Default::default() }, "controller.gamma"),
        (IlnnConfig { lead: 2, ..Default::default() }, "controller.lead"),
        (IlnnConfig { sv_band: [0.0, 1.0], ..Default::default() }, "controller.sv_band"),
    ];
    for (cfg, key) in cases {
        let e = cfg.validate(2, 2).expect_err("rejected").to_string();
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
    }
}

#[test]
fn problems_lists_every_bad_setting() {
    let cfg = IlnnConfig {
        deadzone: vec![-1.0],
        gamma: vec![f64::NAN],
        kernel_g: KernelSpec::PreviousTrial,
        lead: 3,
        ..Default::default()
    };
    let keys: Vec<String> = cfg.problems(2, 2).iter().map(|e| e.to_string()).collect();
    for key in ["controller.deadzone", "controller.gamma", "controller.kernel_g", "controller.lead"] {
        assert!(keys.iter().any(|e| e.contains(&format!("`{key}`"))), "{key} missing from {keys:?}");
    }
    assert_eq!(keys.len(), 4);
    assert!(IlnnConfig::default().problems(2, 2).is_empty());
}

/// `Ĝ_0 = 0.2 M(q_0)⁻¹` (torques five times too strong), as rows for `nominal.kind = "matrix"`.
fn five_times_too_strong() -> (NominalG, Vec<Vec<f64>>) {
    let m = arm().mass(&[0.0, 0.0]);
    let det = m[0] * m[3] - m[1] * m[2];
    let g = vec![vec![m[3] / det, -m[1] / det], vec![-m[2] / det, m[0] / det]];
    let rows = g.iter().map(|r| r.iter().map(|v| 0.2 * v).collect()).collect();
    (NominalG::Matrix { rows }, g)
}

#[test]
fn the_sample_rate_margin_predicts_the_late_growth_and_its_remedy() {
    let r = reference();
    let (nominal, g_true) = five_times_too_strong();
    // The default gains with torques five times too strong: a(3(Γ + Γ_f) + 2K_d) = 5e-3 · 980 > 4.
    let fast = IlnnConfig { nominal: nominal.clone(), ..IlnnConfig::default() };
    let margin = fast.validate(2, 2).unwrap().sample_rate_margin(&r, &g_true, 1e-3).unwrap().unwrap();
    assert!((margin.input_gain - 5e-3).abs() < 1e-12, "{margin:?}");
    assert!((margin.contraction - 4.0).abs() < 1e-6 && margin.pole_radius < 1.0, "{margin:?}");
    let log = run(&fast, 60);
    let e = errors(&log);
    // It converges first (the low frequencies contract), then the Nyquist mode grows by about the predicted
    // factor per trial until the divergence check stops the run.
    let best = e.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(best < 1e-5, "converges first: {e:?}");
    assert!(matches!(log.failure, Some(CoreError::Diverged { .. })), "{:?}", log.failure);
    let tail = &e[e.len() - 6..];
    let growth = (tail[5] / tail[0]).powf(0.2);
    assert!(growth > 2.0 && growth < margin.contraction, "growth per trial {growth} vs contraction 4: {e:?}");
    // Gains inside the bound: Γ = Γ_f = 75, K_d = 40 (a · 530 = 2.65 < 4), K_p and Λ for the weak case.
    let robust = IlnnConfig {
        nominal,
        gamma: vec![75.0],
        gamma_f: vec![75.0],
        formulation: Formulation::Composite { lambda: vec![10.0], kp: vec![1600.0], kd: vec![40.0] },
        ..IlnnConfig::default()
    };
    let margin = robust.validate(2, 2).unwrap().sample_rate_margin(&r, &g_true, 1e-3).unwrap().unwrap();
    assert!(margin.contraction < 1.0 && margin.verdict().is_none(), "{margin:?}");
    let e = errors(&run(&robust, 60));
    let first = e.iter().position(|v| *v < 1e-4).expect("converges");
    assert!(first <= 10 && e[first..].iter().all(|v| *v < 1e-4), "first below 1e-4: {first}; {e:?}");
    assert!(e[59] < 1.1 * 5e-5 / 10.0, "at the floor ε/Λ: {:e}", e[59]);
}

/// A user's own basis, written here as a user would: `φ = [1, (q_0 − q_d,0)/s, (q_1 − q_d,1)/s]`.
struct PositionBasis {
    scale: f64,
}

impl ilnn_core::Basis for PositionBasis {
    fn len(&self) -> usize {
        3
    }
    fn eval(&self, x: &[f64], x_ref: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        out[1] = (x[0] - x_ref[0]) / self.scale;
        out[2] = (x[1] - x_ref[1]) / self.scale;
    }
    fn constant_index(&self) -> Option<usize> {
        Some(0)
    }
}

#[test]
fn a_users_own_basis_learns_and_survives_a_restore() {
    let r = reference();
    let settings = IlnnConfig { gamma_f: vec![30.0], ..IlnnConfig::default() }.validate(2, 2).unwrap();
    let mut c = Ilnn::with_basis(settings.clone(), &r, Box::new(PositionBasis { scale: 0.01 })).unwrap();
    let mut runner = Runner::new(4, 2);
    let mut e = Vec::new();
    for i in 0..8 {
        let opts = TrialOptions { trial: i, horizon: 2000, bound: None, divergence_limit: 10.0, trace: false };
        e.push(runner.run_trial(&mut arm(), &mut c, &r, &x0(&r), opts).unwrap().summary.max_abs_error);
    }
    assert_eq!(c.state().basis_len, 3);
    // It learns: the error falls in every trial, by more than 20 times over eight (9.7e-3 to 3.0e-4 rad).
    assert!(e.windows(2).all(|w| w[1] < w[0]) && e[7] < e[0] / 20.0, "{e:?}");
    // The weights of the position features learned (they are not the constant basis' alone).
    let wf = &c.state().wf;
    assert!(wf.chunks(3).any(|w| w[1] != 0.0 || w[2] != 0.0));
    // Restoring saved state keeps the user's basis: the next trial equals one without the round trip.
    let mut twin = Ilnn::with_basis(settings, &r, Box::new(PositionBasis { scale: 0.01 })).unwrap();
    twin.restore_state(c.learned_state().unwrap()).unwrap();
    let opts = TrialOptions { trial: 8, horizon: 2000, bound: None, divergence_limit: 10.0, trace: false };
    let next = runner.run_trial(&mut arm(), &mut c, &r, &x0(&r), opts).unwrap().summary;
    let next_twin = runner.run_trial(&mut arm(), &mut twin, &r, &x0(&r), opts).unwrap().summary;
    assert_eq!(next, next_twin);
}

/// The ILNN with a stop asked for (by another thread, in a real run) at sample `at.1` of trial `at.0`.
struct StoppedAt {
    inner: Ilnn,
    at: (usize, usize),
    trial: usize,
    flag: &'static std::sync::atomic::AtomicBool,
}

impl Controller for StoppedAt {
    fn name(&self) -> &str {
        "stopped-at"
    }
    fn begin_trial(&mut self, trial: usize) -> Result<(), CoreError> {
        self.trial = trial;
        self.inner.begin_trial(trial)
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        if (self.trial, k) == self.at {
            self.flag.store(true, std::sync::atomic::Ordering::SeqCst);
        }
        self.inner.control(k, x, u)
    }
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        self.inner.end_trial(k_end, x_end)
    }
    fn parameter_count(&self) -> usize {
        self.inner.parameter_count()
    }
}

impl Learner for StoppedAt {
    type State = <Ilnn as Learner>::State;
    fn learned_state(&self) -> Option<Self::State> {
        self.inner.learned_state()
    }
    fn restore_state(&mut self, state: Self::State) -> Result<(), CoreError> {
        self.inner.restore_state(state)
    }
}

#[test]
fn a_stop_ends_the_trial_at_the_next_sample_and_the_saved_state_continues_as_if_never_stopped() {
    static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let r = reference();
    let cfg = IlnnConfig::default();
    let uninterrupted = errors(&run(&cfg, 5));
    let mut c = StoppedAt { inner: ilnn(&cfg, &r), at: (2, 700), trial: 0, flag: &STOP };
    let opts = ExperimentOptions {
        trials: 5,
        traces: TraceSelect::None,
        stop: Some(StopFlag::new(&STOP)),
        ..ExperimentOptions::default()
    };
    let mut p = Progress { next_trial: 0, schedule: Schedule::new(None, r.intervals()) };
    let mut saved = c.learned_state();
    let log = run_experiment(&mut arm(), &mut c, &r, &x0(&r), &opts, &mut p, |_, _, c| {
        saved = c.learned_state();
        ControlFlow::Continue(())
    });
    // The flag set during sample 700's control is seen before sample 701's: trial 2 is in no log.
    assert!(log.interrupted && log.failure.is_none());
    assert_eq!(log.stopped_in, Some((2, 701)));
    assert_eq!(errors(&log), uninterrupted[..2]);
    assert_eq!(p.next_trial, 2);
    // The controller learned part of trial 2; the state saved after trial 1 is what continues.
    assert_ne!(c.learned_state(), saved);
    c.restore_state(saved.unwrap()).unwrap();
    STOP.store(false, std::sync::atomic::Ordering::SeqCst);
    c.at = (usize::MAX, 0);
    let rest = run_experiment(&mut arm(), &mut c, &r, &x0(&r), &opts, &mut p, |_, _, _| ControlFlow::Continue(()));
    assert!(!rest.interrupted && rest.stopped_in.is_none());
    assert_eq!(errors(&rest), uninterrupted[2..], "the continued trials are the uninterrupted ones, to the bit");
}
