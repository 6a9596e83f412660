//! The lifted ILC baselines' (and model-free ILC's) between-trial steps, worked by hand on a small LTI plant: one joint whose
//! sampled model is exactly `x(k+1) = A x(k) + B u(k)`, one trial under each baseline, and the feedforward it
//! learns against the dense lifted solution built from `A − B K` (`K` its PD gains) and `C = [1 0]`.

use ilnn_baselines::{
    GradientIlc, GradientIlcConfig, InversionIlc, InversionIlcConfig, ModelFreeIlc, ModelFreeIlcConfig,
    NORM_OPTIMAL_RHO, NormOptimalConfig, NormOptimalIlc,
};
use ilnn_core::nalgebra::{DMatrix, DVector};
use ilnn_core::{ArmDynamics, Controller, Learner, Plant, PlantError, Reference, Runner, StepInfo, TrialOptions};

const T: f64 = 0.01;

/// A damped unit inertia held by a spring, sampled exactly enough (its model is the linear map below).
#[derive(Clone)]
struct LinearJoint {
    x: [f64; 2],
}

fn a() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[1.0, T, -2.0 * T, 1.0 - 0.5 * T])
}

fn b() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 1, &[0.5 * T * T, T])
}

impl Plant for LinearJoint {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn sample_period(&self) -> f64 {
        T
    }
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        self.x.copy_from_slice(x0);
        Ok(())
    }
    fn state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        let next = a() * DVector::from_column_slice(&self.x) + b() * u[0];
        self.x = [next[0], next[1]];
        Ok(StepInfo::default())
    }
}

impl ArmDynamics for LinearJoint {
    fn dof(&self) -> usize {
        1
    }
    fn mass_matrix(&mut self, _: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    fn bias_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out[0] = 2.0 * q[0] + 0.5 * qd[0];
    }
    fn as_plant(&mut self) -> Option<&mut dyn Plant> {
        Some(self)
    }
}

const N: usize = 12;
const KP: f64 = 30.0;
const KD: f64 = 4.0;

fn reference() -> Reference {
    Reference::from_positions(T, 1, (0..=N).map(|k| 0.1 * (1.0 - (0.3 * k as f64).cos())).collect()).unwrap()
}

/// Dense `G` (`N × N`) of the PD loop, and the errors `e(k)`, `k = 1 … N`, of one trial under `ctrl`.
fn one_trial(ctrl: &mut dyn Controller) -> (DMatrix<f64>, DVector<f64>) {
    let r = reference();
    let mut plant = LinearJoint { x: [0.0; 2] };
    let mut x0 = [0.0; 2];
    r.state_at(0, &mut x0);
    let opts = TrialOptions { trial: 0, horizon: N, bound: None, divergence_limit: 10.0, trace: true };
    let log = Runner::new(2, 1).run_trial(&mut plant, ctrl, &r, &x0, opts).unwrap();
    let trace = log.trace.unwrap();
    let e = DVector::from_iterator(N, (1..=N).map(|k| r.q_at(k)[0] - trace.q[k]));
    let acl = a() - b() * DMatrix::from_row_slice(1, 2, &[KP, KD]);
    let mut g = DMatrix::zeros(N, N);
    for j in 0..N {
        let mut x = b();
        for k in j..N {
            if k > j {
                x = &acl * x;
            }
            g[(k, j)] = x[(0, 0)];
        }
    }
    (g, e)
}

fn close(a: &[f64], b: &DVector<f64>, tol: f64) {
    let scale = b.amax().max(1e-12);
    for (x, y) in a.iter().zip(b.iter()) {
        assert!((x - y).abs() < tol * scale, "{a:?}\nvs {b}");
    }
}

#[test]
fn norm_optimal_ilc_learns_the_dense_normal_equations_solution() {
    let (q, r) = (2.0, 1e-7);
    let cfg = NormOptimalConfig { kp: vec![KP], kd: vec![KD], q: vec![q], r: vec![r], ..NormOptimalConfig::default() };
    let mut ilc = NormOptimalIlc::new(&cfg, &reference(), Box::new(LinearJoint { x: [0.0; 2] })).unwrap();
    let (g, e) = one_trial(&mut ilc);
    let want = (g.transpose() * &g * q + DMatrix::identity(N, N) * r).lu().solve(&(g.transpose() * &e * q)).unwrap();
    close(ilc.feedforward(), &want, 1e-6);
}

/// The dense `argmin |e − G Δu|²_Q + |Δu|²_R`, by an SVD of `[Q^½ G; R^½ I]` (accurate where the normal
/// equations are too ill-conditioned to form).
fn dense_norm_optimal(g: &DMatrix<f64>, q: f64, r: f64, e: &DVector<f64>) -> DVector<f64> {
    let mut stacked = DMatrix::zeros(2 * N, N);
    stacked.view_mut((0, 0), (N, N)).copy_from(&(g * q.sqrt()));
    for i in 0..N {
        stacked[(N + i, i)] = r.sqrt();
    }
    let mut rhs = DVector::zeros(2 * N);
    rhs.rows_mut(0, N).copy_from(&(e * q.sqrt()));
    stacked.svd(true, true).solve(&rhs, 0.0).unwrap()
}

#[test]
fn norm_optimal_ilc_is_the_dense_solution_from_its_default_weight_to_1e8_of_it_and_tends_to_inversion() {
    // The derived R = ρ Q / K_p² (ρ = 0.01), then each decade down to 1e-8 of it: one trial's step is the
    // dense solution every time, and it approaches Newton's step on the lifted trial, G⁻¹e.
    let q = 2.0;
    let default = NORM_OPTIMAL_RHO * q / (KP * KP);
    let (mut first, mut last) = (None, f64::INFINITY);
    for decade in 0..=8 {
        let r = default * 10f64.powi(-decade);
        let cfg =
            NormOptimalConfig { kp: vec![KP], kd: vec![KD], q: vec![q], r: vec![r], ..NormOptimalConfig::default() };
        let mut ilc = NormOptimalIlc::new(&cfg, &reference(), Box::new(LinearJoint { x: [0.0; 2] })).unwrap();
        let (g, e) = one_trial(&mut ilc);
        close(ilc.feedforward(), &dense_norm_optimal(&g, q, r, &e), 1e-7);
        let inverse = g.lu().solve(&e).unwrap();
        let to_inverse = (DVector::from_column_slice(ilc.feedforward()) - &inverse).amax() / inverse.amax();
        assert!(to_inverse < last, "R = {r:e}: {to_inverse:e} from the inverse, after {last:e}");
        first.get_or_insert(to_inverse);
        last = to_inverse;
    }
    // Measured 2.1e-2 at 1e-8 of the default: the slowest mode of G still has q σ² of only about 50 R there.
    let first = first.unwrap();
    assert!(last < 0.05 && last < 0.05 * first, "from {first:e} to {last:e} of G⁻¹e");
}

#[test]
fn gradient_ilc_takes_the_adjoint_step_scaled_by_the_largest_gain() {
    let cfg = GradientIlcConfig { kp: vec![KP], kd: vec![KD], q: vec![1.5], step: 0.8 };
    let mut ilc = GradientIlc::new(&cfg, &reference(), Box::new(LinearJoint { x: [0.0; 2] })).unwrap();
    let (g, e) = one_trial(&mut ilc);
    let sigma = g.singular_values().max();
    let want = g.transpose() * &e * (1.5 * 0.8 / (1.5 * sigma * sigma));
    close(&ilc.learned_state().unwrap().feedforward, &want, 1e-4);
}

#[test]
fn inversion_ilc_filters_the_dense_inverse() {
    let cfg = InversionIlcConfig { kp: vec![KP], kd: vec![KD], gain: 0.7, q_cutoff: 5.0 };
    let mut ilc = InversionIlc::new(&cfg, &reference(), Box::new(LinearJoint { x: [0.0; 2] })).unwrap();
    let (g, e) = one_trial(&mut ilc);
    let mut want = g.lu().solve(&e).unwrap() * 0.7;
    // Q: first order forward then backward, pole exp(−2π f_c T).
    let alpha = (-2.0 * std::f64::consts::PI * 5.0 * T).exp();
    for k in 1..N {
        want[k] = alpha * want[k - 1] + (1.0 - alpha) * want[k];
    }
    for k in (0..N - 1).rev() {
        want[k] = alpha * want[k + 1] + (1.0 - alpha) * want[k];
    }
    close(&ilc.learned_state().unwrap().feedforward, &want, 1e-6);
}

/// Model-free ILC: a main trial, then its probe fed `α 𝒯(Q e)`; on one LTI joint `𝒯G𝒯 = Gᵀ` exactly, so the
/// step is the dense gradient `β GᵀQ e`, `β = step · K_p² / Q`; and `σ_max(G) ≤ 1/K_p`, the static gain the
/// step stands on.
#[test]
fn model_free_ilc_measures_the_dense_gradient_with_one_probe_trial() {
    let cfg = ModelFreeIlcConfig { kp: vec![KP], kd: vec![KD], q: vec![1.5], step: 0.8, perturbation: 0.1 };
    let mut ilc = ModelFreeIlc::new(&cfg, &reference()).unwrap();
    let (g, e) = one_trial(&mut ilc);
    assert!(ilc.probing() && ilc.feedforward().iter().all(|&u| u == 0.0), "the main trial only prepares the probe");
    let (_, e_probe) = one_trial(&mut ilc);
    assert!(!ilc.probing());
    let extra = (&e_probe - &e).norm() / e.norm();
    assert!(extra > 0.0 && extra <= 0.1, "the probe's extra error is within `perturbation`: {extra}");
    let want = g.transpose() * &e * (1.5 * 0.8 * KP * KP / 1.5);
    close(ilc.feedforward(), &want, 1e-8);
    assert!(g.singular_values().max() <= 1.0 / KP, "σ_max(G) = {} > 1/K_p", g.singular_values().max());
}
