//! The law's options for redundant tasks against hand computations: `controller.input_weight` (the input of
//! least `Σ u_j²/w_j`, `u = S (Ĝ S)⁺ v`, its null-space projector still inside `ker Ĝ`, the cached and the
//! damped solve agreeing) and `nominal.f = "model"` (the drift's torque added, kept in the learned state).

use ilnn_core::{
    BasisSpec, Controller, CoreError, Ilnn, IlnnConfig, Learner, NominalG, NominalModel, NullSpaceConfig, Reference,
};

/// One tracked coordinate driven by two inputs: `Ĝ_0 = [1, 1]`; the state `[y; ẏ; q1, q2; q̇1, q̇2]`.
fn config(weight: &[f64], null_space: bool, basis: BasisSpec) -> IlnnConfig {
    IlnnConfig {
        nominal: NominalG::Matrix { rows: vec![vec![1.0, 1.0]] },
        input_weight: weight.to_vec(),
        null_space: null_space.then(|| NullSpaceConfig { posture: vec![0.5, -0.5], kp: vec![2.0], kd: vec![0.0] }),
        basis,
        ..Default::default()
    }
}

fn reference() -> Reference {
    Reference::from_positions(0.01, 1, vec![0.0; 3]).unwrap()
}

fn control(cfg: IlnnConfig, x: &[f64]) -> [f64; 2] {
    let mut c = Ilnn::new(cfg.validate(1, 2).unwrap(), &reference()).unwrap();
    let mut u = [0.0; 2];
    c.control(0, x, &mut u).unwrap();
    u
}

const X: [f64; 6] = [-0.01, 0.02, 0.1, 0.2, 0.0, 0.0];

#[test]
fn the_weighted_law_shares_the_command_in_proportion_to_the_weights() {
    // The cached pseudo-inverse (constant basis) and the damped solve (a state-dependent basis, damping 1e-6).
    for basis in [BasisSpec::Constant, BasisSpec::Taylor { scale: vec![1.0, 1.0] }] {
        let plain = control(config(&[], false, basis.clone()), &X);
        let weighted = control(config(&[9.0, 1.0], false, basis.clone()), &X);
        // Least norm: equal shares; least Σ u²/w with w = [9, 1]: u ∝ w, and the same Ĝ u = v.
        assert!((plain[0] - plain[1]).abs() < 1e-9 && plain[0].abs() > 1e-3, "{basis:?}: {plain:?}");
        assert!((weighted[0] / weighted[1] - 9.0).abs() < 1e-9, "{basis:?}: {weighted:?}");
        assert!((weighted[0] + weighted[1] - (plain[0] + plain[1])).abs() < 1e-9 * plain[0].abs(), "{basis:?}");
    }
}

#[test]
fn the_weighted_null_space_term_moves_only_the_null_space() {
    for weight in [vec![], vec![9.0, 1.0]] {
        let without = control(config(&weight, false, BasisSpec::Constant), &X);
        let with = control(config(&weight, true, BasisSpec::Constant), &X);
        let du = [with[0] - without[0], with[1] - without[1]];
        // Ĝ du = 0 with Ĝ = [1, 1], and the posture term acts.
        assert!((du[0] + du[1]).abs() < 1e-12 && du[0].abs() > 0.1, "{weight:?}: {du:?}");
        // τ_0 = 2 · ([0.5, −0.5] − [0.1, 0.2]) = [0.8, −1.4]; its projection I − S(ĜS)⁺Ĝ with
        // w = [9, 1] is [[0.1, −0.9], [−0.1, 0.9]], with w = 1 it is ½[[1, −1], [−1, 1]].
        let want = if weight.is_empty() { 0.5 * (0.8 + 1.4) } else { 0.1 * 0.8 + 0.9 * 1.4 };
        assert!((du[0] - want).abs() < 1e-12, "{weight:?}: {du:?} vs {want}");
    }
}

#[test]
fn a_bad_weight_names_its_key() {
    let e = config(&[1.0, -1.0], false, BasisSpec::Constant).validate(1, 2).unwrap_err().to_string();
    assert!(e.contains("controller.input_weight"), "{e}");
}

/// `ÿ = d + u_1 + u_2` with a known drift `d`.
struct Drift(f64);
impl NominalModel for Drift {
    fn input_matrix(&mut self, _: &[f64], out: &mut [f64]) -> Result<(), CoreError> {
        out.copy_from_slice(&[1.0, 1.0]);
        Ok(())
    }
    fn drift(&mut self, _: &[f64], out: &mut [f64]) -> Result<(), CoreError> {
        out[0] = self.0;
        Ok(())
    }
}

#[test]
fn the_models_drift_seeds_f_hat_once_and_travels_with_the_learned_state() {
    let settings = config(&[], false, BasisSpec::Constant).validate(1, 2).unwrap();
    let r = reference();
    let mut plain = Ilnn::new(settings.clone(), &r).unwrap();
    let mut seeded = Ilnn::new(settings.clone(), &r).unwrap();
    seeded.set_drift_model(Box::new(Drift(-4.0)));
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    plain.control(0, &X, &mut a).unwrap();
    seeded.control(0, &X, &mut b).unwrap();
    // −f̂ = +4 more in v, shared equally by the least-norm law.
    assert!((b[0] - a[0] - 2.0).abs() < 1e-12 && (b[1] - a[1] - 2.0).abs() < 1e-12, "{a:?} {b:?}");
    // Set at the first visit of network 0 only; restored into a controller without a drift model, the
    // seeded f̂_0 is kept.
    let state = seeded.learned_state().unwrap();
    assert_eq!((state.f_offset.as_slice(), state.f_set.as_slice()), (&[-4.0, 0.0][..], &[true, false][..]));
    let mut restored = Ilnn::with_state(settings, &r, state).unwrap();
    let mut u = [0.0; 2];
    restored.control(0, &X, &mut u).unwrap();
    assert_eq!(u, b);
}
