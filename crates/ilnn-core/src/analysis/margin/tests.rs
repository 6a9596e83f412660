//! The margin's tests: hand-derived values against the sweeps, and the general sampled loop against the
//! hand model.

use nalgebra::{Complex, DMatrix};

use super::*;

#[test]
fn the_spectral_mapping_path_is_the_matrix_path() {
    // A coupled, non-normal 3 × 3 loop matrix with uniform gains (eigenvalues of Q from those of A),
    // against the same gains with one coordinate's Λ moved by 1e-13 relative (the n × n path).
    let a = DMatrix::from_row_slice(3, 3, &[1.0e-3, 4.0e-4, 0.0, -2.0e-4, 8.0e-4, 3.0e-4, 1.0e-4, 0.0, 1.2e-3]);
    let uniform = LoopGains { velocity_weight: 1.0, ..uniform_gains(3, 60.0, 3600.0, 120.0, 150.0) };
    let mut nudged = uniform.clone();
    nudged.lambda[2] *= 1.0 + 1e-13;
    for grid in [64, 2048] {
        let (fast, full) =
            (margin_on_grid(&a, 1e-3, &uniform, grid).unwrap(), margin_on_grid(&a, 1e-3, &nudged, grid).unwrap());
        assert!((fast.contraction - full.contraction).abs() < 1e-9, "{fast:?} vs {full:?}");
        assert_eq!(fast.at_nyquist_fraction, full.at_nyquist_fraction);
        assert!((fast.pole_radius - full.pole_radius).abs() < 1e-12);
    }
    // The early-stopping decision is the full sweep's.
    let m = margin_on_grid(&a, 1e-3, &uniform, 256).unwrap().contraction;
    assert!(hand_contraction_exceeds(&a, 1e-3, &uniform, 256, 0.99 * m).unwrap());
    assert!(!hand_contraction_exceeds(&a, 1e-3, &uniform, 256, m).unwrap());
}

/// The same gains on `n` coordinates (accumulation kernel: `C_0 = L = γ`), lead 1, velocity weight 1/2.
fn uniform_gains(n: usize, lambda: f64, kp: f64, kd: f64, gamma: f64) -> LoopGains {
    LoopGains {
        lambda: vec![lambda; n],
        kp: vec![kp; n],
        kd: vec![kd; n],
        current: vec![gamma; n],
        learning: vec![gamma; n],
        lead: 1,
        velocity_weight: 0.5,
    }
}

fn scalar(lambda: f64, kp: f64, kd: f64, gamma: f64) -> LoopGains {
    uniform_gains(1, lambda, kp, kd, gamma)
}

#[test]
fn velocity_loop_matches_the_hand_derived_nyquist_value() {
    // Λ = K_p = 0: |Q(−1)| = |2 − 2b − d| / |2 − b − d|, b = aL, d = aK_d; the pole is 1 − a(K_d + L).
    let (t, g, kd, l) = (1e-3, 5.0, 40.0, 300.0);
    let a = t * g;
    let m = sample_rate_margin(&DMatrix::from_element(1, 1, a), t, &scalar(0.0, 0.0, kd, l)).unwrap();
    let (b, d) = (a * l, a * kd);
    let hand = (2.0 - 2.0 * b - d).abs() / (2.0 - b - d).abs();
    assert!((hand - 4.0).abs() < 1e-12);
    assert!((m.contraction - hand).abs() < 1e-9, "{} vs {hand}", m.contraction);
    assert_eq!(m.at_nyquist_fraction, 1.0);
    // Poles: the velocity pole 1 − a(K_d + L) = −0.7 and the undamped position integrator at 1.
    assert!((m.pole_radius - 1.0).abs() < 1e-9);
    assert!((m.input_gain - a).abs() < 1e-15);
}

#[test]
fn the_bound_a_3l_2kd_below_4_separates_contraction_from_growth() {
    let (t, kd, l) = (1e-3, 40.0, 300.0);
    let edge = 4.0 / (3.0 * l + 2.0 * kd) / t; // the input gain g at which a(3L + 2K_d) = 4
    let at = |g: f64| sample_rate_margin(&DMatrix::from_element(1, 1, t * g), t, &scalar(0.0, 0.0, kd, l)).unwrap();
    assert!(at(0.95 * edge).contraction < 1.0);
    assert!((at(edge).contraction - 1.0).abs() < 1e-9);
    assert!(at(1.05 * edge).contraction > 1.0);
}

#[test]
fn position_terms_vanish_at_nyquist_and_damp_the_integrator() {
    // With K_p, Λ > 0 the position pole moves inside the unit circle; Q(−1) is unchanged (h(−1) = 0).
    let t = 1e-3;
    let a = DMatrix::from_element(1, 1, 5e-3);
    let with = sample_rate_margin(&a, t, &scalar(20.0, 400.0, 40.0, 300.0)).unwrap();
    assert!((with.contraction - 4.0).abs() < 1e-6);
    assert!(with.pole_radius < 1.0);
    // The demo's gains with the true G Ĝ⁺ = I (T·1): a contraction well below 1, a stable loop.
    let exact = sample_rate_margin(&DMatrix::from_element(1, 1, t), t, &scalar(20.0, 400.0, 40.0, 300.0)).unwrap();
    assert!(exact.contraction < 0.9 && exact.pole_radius < 1.0, "{exact:?}");
    assert!(exact.verdict().is_none());
    assert!(with.verdict().unwrap().contains("sample-rate bound"));
}

#[test]
fn at_low_frequency_the_contraction_is_one_minus_lambda_l_over_kq() {
    // z → 1: h → ∞ and Q → 1 − Λ L / (K_p + Λ C_0), whatever the input gain. With the shipped ×0.2 gains
    // (Λ = 10, K_p = 1600, C_0 = L = 150) that is the supremum: 1 − 1500/3100.
    let t = 1e-3;
    let m = sample_rate_margin(&DMatrix::from_element(1, 1, 5e-3), t, &scalar(10.0, 1600.0, 40.0, 150.0)).unwrap();
    assert!((m.contraction - (1.0 - 1500.0 / 3100.0)).abs() < 1e-6, "{m:?}");
    assert!(m.at_nyquist_fraction < 1e-3);
}

#[test]
fn a_diagonal_plant_gives_the_worst_of_its_modes() {
    let t = 1e-3;
    let g = scalar(20.0, 400.0, 40.0, 150.0);
    let two = uniform_gains(2, 20.0, 400.0, 40.0, 150.0);
    let m1 = sample_rate_margin(&DMatrix::from_element(1, 1, 1e-3), t, &g).unwrap();
    let m2 = sample_rate_margin(&DMatrix::from_element(1, 1, 6e-3), t, &g).unwrap();
    let both = sample_rate_margin(&DMatrix::from_diagonal(&nalgebra::dvector![1e-3, 6e-3]), t, &two).unwrap();
    assert!((both.contraction - m1.contraction.max(m2.contraction)).abs() < 1e-9);
    assert!((both.pole_radius - m1.pole_radius.max(m2.pole_radius)).abs() < 1e-9);
}

#[test]
fn the_general_sampled_loop_of_the_double_integrator_is_the_hand_model() {
    // Coupled 2 × 2 input matrices, both leads, both velocity weights, gains from slow to unstable.
    let t = 2e-3;
    for (i, scale) in [0.2, 1.0, 3.0, 12.0].iter().enumerate() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.3, -0.2, 0.7]) * (t * scale);
        let g = LoopGains {
            lambda: vec![20.0, 15.0],
            kp: vec![400.0, 225.0],
            kd: vec![40.0, 30.0],
            current: vec![150.0, 120.0],
            learning: vec![150.0, 100.0],
            lead: i % 2,
            velocity_weight: if i < 2 { 0.5 } else { 0.75 },
        };
        let hand = margin_on_grid(&a, t, &g, 256).unwrap();
        let general = loop_margin(&SampledLoop::double_integrator(&a, t, g.velocity_weight), &g, 256).unwrap();
        assert!(
            (hand.contraction - general.contraction).abs() < 1e-9 * hand.contraction.max(1.0),
            "{hand:?} {general:?}"
        );
        assert_eq!(hand.at_nyquist_fraction, general.at_nyquist_fraction);
        assert!((hand.pole_radius - general.pole_radius).abs() < 1e-9, "{hand:?} {general:?}");
        assert!((hand.input_gain - general.input_gain).abs() < 1e-12);
    }
}

#[test]
fn joint_damping_slows_the_loop_the_hand_model_does_not_see() {
    // One joint, M = 1e-4 kg·m², damping b = 0.01 N·m·s/rad, T = 20 ms (bT/M = 2), implicit damping as
    // MuJoCo's Euler: v(k+1) = (M v + T u) / (M + T b). The exact nominal Ĝ = 1/M makes A = T for the hand
    // model. The automatic family at ωT = 0.135 (Γ = Γ_f = 2.5 ω, so C_0 = L = 5 ω with a constant basis).
    let (t, m, b) = (0.02, 1e-4, 0.01);
    let w = 0.135 / t;
    let g = scalar(w, w * w, 2.0 * w, 5.0 * w);
    let hand = sample_rate_margin(&DMatrix::from_element(1, 1, t), t, &g).unwrap();
    let s = m / (m + t * b);
    let f = DMatrix::from_row_slice(2, 2, &[1.0, t * s, 0.0, s]);
    let bu = DMatrix::from_row_slice(2, 1, &[t * t / (m + t * b), t / (m + t * b)]);
    let plant = SampledLoop::from_linearisation(f.clone(), &bu, &DMatrix::from_element(1, 1, m));
    let damped = loop_margin(&plant, &g, GRID).unwrap();
    assert!((damped.input_gain - t * s).abs() < 1e-12, "the damped input gain is T M/(M + T b)");
    assert!(hand.contraction < 0.4 && damped.contraction > 2.0 * hand.contraction, "{damped:?} vs {hand:?}");
    // Independently: P = (zI − Φ)⁻¹ Ψ, Q = 1 − (Λ P_q + P_v) L z / (1 + K_q P_q + K_v P_v), max |Q| on the grid.
    let (kq, kv) = (g.kp[0] + g.lambda[0] * g.current[0], g.kd[0] + g.current[0]);
    let psi = &bu * m;
    let worst = (1..=GRID)
        .map(|j| {
            let z = Complex::from_polar(1.0, std::f64::consts::PI * j as f64 / GRID as f64);
            let (a11, a12, a22) = (z - f[(0, 0)], -f[(0, 1)] + Complex::new(0.0, 0.0), z - f[(1, 1)]);
            let (pq, pv) = ((psi[(0, 0)] * a22 - a12 * psi[(1, 0)]) / (a11 * a22), psi[(1, 0)] / a22);
            (1.0 - (pq * g.lambda[0] + pv) * g.learning[0] * z / (1.0 + pq * kq + pv * kv)).norm()
        })
        .fold(0.0, f64::max);
    assert!((worst - damped.contraction).abs() < 1e-9, "{worst} vs {}", damped.contraction);
}

#[test]
fn too_much_feedback_is_reported_as_an_unstable_trial() {
    let t = 1e-3;
    let m = sample_rate_margin(&DMatrix::from_element(1, 1, 0.03), t, &scalar(20.0, 400.0, 40.0, 300.0)).unwrap();
    assert!(m.pole_radius > 1.0);
    assert!(m.verdict().unwrap().contains("unstable"));
}

#[test]
fn the_slow_frequencies_above_the_band_are_the_first_where_the_hand_derived_q_exceeds_the_bound() {
    // The damped joint of `joint_damping_slows_the_loop_the_hand_model_does_not_see`, its |Q(e^{jθ})| written
    // out independently (P = (zI − Φ)⁻¹ Ψ, Q = 1 − (Λ P_q + P_v) L z / (1 + K_q P_q + K_v P_v)) at the same
    // frequencies: the first above the bound past θ_from is the one found.
    let (t, m, b) = (0.02, 1e-4, 0.01);
    let w = 0.135 / t;
    let g = scalar(w, w * w, 2.0 * w, 5.0 * w);
    let s = m / (m + t * b);
    let f = DMatrix::from_row_slice(2, 2, &[1.0, t * s, 0.0, s]);
    let bu = DMatrix::from_row_slice(2, 1, &[t * t / (m + t * b), t / (m + t * b)]);
    let plant = SampledLoop::from_linearisation(f.clone(), &bu, &DMatrix::from_element(1, 1, m));
    let (kq, kv) = (g.kp[0] + g.lambda[0] * g.current[0], g.kd[0] + g.current[0]);
    let psi = &bu * m;
    let q_at = |theta: f64| {
        let z = Complex::from_polar(1.0, theta);
        let (a11, a12, a22) = (z - f[(0, 0)], Complex::new(-f[(0, 1)], 0.0), z - f[(1, 1)]);
        let (pq, pv) = ((psi[(0, 0)] * a22 - a12 * psi[(1, 0)]) / (a11 * a22), psi[(1, 0)] / a22);
        (1.0 - (pq * g.lambda[0] + pv) * g.learning[0] * z / (1.0 + pq * kq + pv * kv)).norm()
    };
    let (from, points) = (0.05, 400);
    let pi = std::f64::consts::PI;
    let thetas: Vec<f64> = (1..=points).map(|j| from + (pi - from) * j as f64 / points as f64).collect();
    let sup = thetas.iter().map(|th| q_at(*th)).fold(0.0, f64::max);
    let low = q_at(thetas[0]);
    assert!(sup > low + 0.1, "|Q| rises above the band: {low} to {sup}");
    for bound in [low + 0.25 * (sup - low), low + 0.75 * (sup - low)] {
        let first = thetas.iter().find(|th| q_at(**th) > bound).unwrap() / pi;
        let got = loop_slower_from(&plant, &g, from, bound, points).unwrap();
        assert!((got - first).abs() < 1e-12, "bound {bound}: {got} vs {first}");
    }
    assert_eq!(loop_slower_from(&plant, &g, from, sup + 1e-9, points), None);
}
