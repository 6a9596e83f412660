//! The sample-rate margin of the composite ILNN: a linearised check, before any simulation, of whether the
//! chosen gains are small enough for the sample period.
//!
//! The `j = i` terms of the learning laws act as feedback, and the sums over past trials act as a P-type
//! iterative learning law with a one-sample lead, so both the loop within a trial and the loop from trial
//! to trial are bounded by the sample rate (method.md, "Causality"). Around the reference, with a constant
//! basis, each sample sees the plant
//!
//! ```text
//! v(k+1) = v(k) + A w(k),    q(k+1) = q(k) + T v(k) + (T/2) A w(k),    A = T G Ĝ⁺   (n × n)
//! ```
//!
//! (exact for an acceleration held over the sample), driven by the bracket `w` of (5):
//!
//! ```text
//! w = ff + K_v e_v + K_q e_q,   K_v = K_d + C_0,   K_q = K_p + Λ C_0,   C_0 = Γ F(0) + Γ_f F_f(0) ‖φ‖²
//! ff_{i+1}(k) = ff_i(k) + L ẽ_i(k + lead),   L = Γ F(1) + Γ_f F_f(1) ‖φ‖²,   ẽ = e_v + Λ e_q
//! ```
//!
//! With `h(z) = T (z+1) / (2 (z−1))` (position per velocity), the error of trial `i+1` is `Q(z)` times the
//! error of trial `i`:
//!
//! ```text
//! Q(z) = I − (I + Λ h) [ (z−1) I + A (K_v + h K_q) ]⁻¹ A L z^lead
//! ```
//!
//! [`SampleRateMargin::contraction`] is `sup_θ ρ(Q(e^{jθ}))`, the spectral radius: below 1 every mode of the
//! error contracts from trial to trial at every frequency (for scalar gains, the modes are those of `A`);
//! above 1 a mode grows at the reported frequency — typically the Nyquist frequency, where the error falls
//! for a few trials and then climbs back in a sample-to-sample oscillation. (The stricter `σ_max` bound of
//! monotone convergence in the 2-norm is not used: with the coupled inertia of an arm, `A` is far from normal
//! and `σ_max` exceeds 1 at low frequencies for gains that converge well.)
//! [`SampleRateMargin::pole_radius`] is the largest closed-loop pole of the feedback within a trial
//! (`≥ 1`: the trial itself is unstable). For scalar gains and `Λ = K_p = 0`, lead 1, at the Nyquist frequency
//! `|Q| = |2 − 2b − d| / |2 − b − d|` with `b = aL`, `d = a(K_v − L)`: the bound is `a (3L + 2K_d) < 4` for the
//! accumulation kernel (`C_0 = L`), `a` the eigenvalue of `A`.
//!
//! The model ignores the deadzone (which stops learning inside `ε`, so a contraction slightly above 1 can
//! hold at the floor), the change of `G` along the path, friction and saturation.

use nalgebra::{Complex, DMatrix};

/// Gains of the linearised loop, one value per tracked coordinate (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopGains {
    /// `Λ` (1/s).
    pub lambda: Vec<f64>,
    /// `K_p` (1/s²).
    pub kp: Vec<f64>,
    /// `K_d` (1/s).
    pub kd: Vec<f64>,
    /// `C_0`: the gain of the current trial's term of the learning laws (1/s).
    pub current: Vec<f64>,
    /// `L`: the gain with which one past trial's error enters (1/s per trial).
    pub learning: Vec<f64>,
    /// Lead of the past trials' error (0 or 1).
    pub lead: usize,
}

/// The result of [`sample_rate_margin`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleRateMargin {
    /// `sup_θ ρ(Q(e^{jθ}))`: below 1 every mode of the trial-to-trial learning contracts at every frequency.
    pub contraction: f64,
    /// The frequency of that supremum, as a fraction of the Nyquist frequency (1 = alternating samples).
    pub at_nyquist_fraction: f64,
    /// The largest modulus of the closed-loop poles within a trial: below 1 the feedback is stable.
    pub pole_radius: f64,
    /// The largest modulus of the eigenvalues of `A = T G Ĝ⁺` (`T` times the effective input gain).
    pub input_gain: f64,
}

impl SampleRateMargin {
    /// A one-line verdict with the numbers, and what to change when the margin is gone.
    pub fn verdict(&self) -> Option<String> {
        if self.pole_radius >= 1.0 {
            Some(format!(
                "the feedback within a trial is unstable at this sample rate (closed-loop pole radius {:.3} ≥ 1 with \
                 T·|eig(G Ĝ⁺)| up to {:.2e}): lower `controller.formulation.kp`/`kd`, `gamma` and `gamma_f`, or the \
                 control period, or give a larger nominal Ĝ_0",
                self.pole_radius, self.input_gain
            ))
        } else if self.contraction > CONTRACTION_WARNING {
            Some(format!(
                "the learning gains exceed the sample-rate bound: the trial-to-trial contraction is {:.2} > 1 at {:.2} of \
                 the Nyquist frequency (T·|eig(G Ĝ⁺)| up to {:.2e}), so the error will fall and then grow back; lower \
                 `controller.gamma`, `gamma_f` or `formulation.kd`, or give a larger nominal Ĝ_0 (docs/robustness.md)",
                self.contraction, self.at_nyquist_fraction, self.input_gain
            ))
        } else {
            None
        }
    }
}

/// Contractions up to this value are not reported: the linear model ignores the deadzone, which holds a
/// loop at its floor when the contraction is barely above 1 (the demo's is 1.01).
pub const CONTRACTION_WARNING: f64 = 1.05;

/// Frequencies checked between 0 and the Nyquist frequency (uniform, plus a logarithmic set near 0).
const GRID: usize = 2048;

/// The sample-rate margin of the loop with `a = T G Ĝ⁺` (`n × n`), sample period `period` (s) and `gains`.
///
/// # Panics
/// If `a` is not square or a gain vector does not have one value per row of `a`.
pub fn sample_rate_margin(a: &DMatrix<f64>, period: f64, gains: &LoopGains) -> SampleRateMargin {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "A must be square");
    for v in [&gains.lambda, &gains.kp, &gains.kd, &gains.current, &gains.learning] {
        assert_eq!(v.len(), n, "one gain per tracked coordinate");
    }
    let kv: Vec<f64> = (0..n).map(|r| gains.kd[r] + gains.current[r]).collect();
    let kq: Vec<f64> = (0..n).map(|r| gains.kp[r] + gains.lambda[r] * gains.current[r]).collect();
    let input_gain = a.complex_eigenvalues().iter().map(|c| c.norm()).fold(0.0, f64::max);
    let t = period;
    // Closed loop of the error state [q; v] within a trial (w = −K_q q − K_v v).
    let mut acl = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for r in 0..n {
        acl[(r, r)] += 1.0;
        acl[(r, n + r)] += t;
        acl[(n + r, n + r)] += 1.0;
        for c in 0..n {
            acl[(r, c)] -= 0.5 * t * a[(r, c)] * kq[c];
            acl[(r, n + c)] -= 0.5 * t * a[(r, c)] * kv[c];
            acl[(n + r, c)] -= a[(r, c)] * kq[c];
            acl[(n + r, n + c)] -= a[(r, c)] * kv[c];
        }
    }
    let pole_radius = acl.complex_eigenvalues().iter().map(|c| c.norm()).fold(0.0, f64::max);
    let ac = a.map(|v| Complex::new(v, 0.0));
    let one = Complex::new(1.0, 0.0);
    let mut worst = (0.0, 0.0);
    let thetas = (1..=GRID)
        .map(|j| std::f64::consts::PI * j as f64 / GRID as f64)
        .chain((1..64).map(|j| std::f64::consts::PI / GRID as f64 * 10f64.powf(-3.0 * j as f64 / 64.0)));
    for theta in thetas {
        let z = Complex::from_polar(1.0, theta);
        let h = (z + one) / (z - one) * (0.5 * t);
        let kz = DMatrix::from_fn(n, n, |r, c| if r == c { Complex::new(kv[r], 0.0) + h * kq[r] } else { 0.0.into() });
        let inner = DMatrix::from_diagonal_element(n, n, z - one) + &ac * kz;
        let Some(inv) = inner.try_inverse() else { continue };
        let zl = if gains.lead == 1 { z } else { one };
        let left = DMatrix::from_fn(n, n, |r, c| if r == c { one + h * gains.lambda[r] } else { 0.0.into() });
        let learn = DMatrix::from_fn(n, n, |r, c| if r == c { zl * gains.learning[r] } else { 0.0.into() });
        let q = DMatrix::identity(n, n) - left * inv * &ac * learn;
        // The spectral radius (the growth of the worst mode); σ_max if the Schur form does not give it.
        let s = match q.clone().schur().eigenvalues() {
            Some(ev) => ev.iter().map(|c| c.norm()).fold(0.0, f64::max),
            None => q.singular_values().max(),
        };
        if s > worst.0 {
            worst = (s, theta / std::f64::consts::PI);
        }
    }
    SampleRateMargin { contraction: worst.0, at_nyquist_fraction: worst.1, pole_radius, input_gain }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(lambda: f64, kp: f64, kd: f64, gamma: f64) -> LoopGains {
        LoopGains {
            lambda: vec![lambda],
            kp: vec![kp],
            kd: vec![kd],
            current: vec![gamma],
            learning: vec![gamma],
            lead: 1,
        }
    }

    #[test]
    fn velocity_loop_matches_the_hand_derived_nyquist_value() {
        // Λ = K_p = 0: |Q(−1)| = |2 − 2b − d| / |2 − b − d|, b = aL, d = aK_d; the pole is 1 − a(K_d + L).
        let (t, g, kd, l) = (1e-3, 5.0, 40.0, 300.0);
        let a = t * g;
        let m = sample_rate_margin(&DMatrix::from_element(1, 1, a), t, &scalar(0.0, 0.0, kd, l));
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
        let at = |g: f64| sample_rate_margin(&DMatrix::from_element(1, 1, t * g), t, &scalar(0.0, 0.0, kd, l));
        assert!(at(0.95 * edge).contraction < 1.0);
        assert!((at(edge).contraction - 1.0).abs() < 1e-9);
        assert!(at(1.05 * edge).contraction > 1.0);
    }

    #[test]
    fn position_terms_vanish_at_nyquist_and_damp_the_integrator() {
        // With K_p, Λ > 0 the position pole moves inside the unit circle; Q(−1) is unchanged (h(−1) = 0).
        let t = 1e-3;
        let a = DMatrix::from_element(1, 1, 5e-3);
        let with = sample_rate_margin(&a, t, &scalar(20.0, 400.0, 40.0, 300.0));
        assert!((with.contraction - 4.0).abs() < 1e-6);
        assert!(with.pole_radius < 1.0);
        // The demo's gains with the true G Ĝ⁺ = I (T·1): a contraction well below 1, a stable loop.
        let exact = sample_rate_margin(&DMatrix::from_element(1, 1, t), t, &scalar(20.0, 400.0, 40.0, 300.0));
        assert!(exact.contraction < 0.9 && exact.pole_radius < 1.0, "{exact:?}");
        assert!(exact.verdict().is_none());
        assert!(with.verdict().unwrap().contains("sample-rate bound"));
    }

    #[test]
    fn at_low_frequency_the_contraction_is_one_minus_lambda_l_over_kq() {
        // z → 1: h → ∞ and Q → 1 − Λ L / (K_p + Λ C_0), whatever the input gain. With the shipped ×0.2 gains
        // (Λ = 10, K_p = 1600, C_0 = L = 150) that is the supremum: 1 − 1500/3100.
        let t = 1e-3;
        let m = sample_rate_margin(&DMatrix::from_element(1, 1, 5e-3), t, &scalar(10.0, 1600.0, 40.0, 150.0));
        assert!((m.contraction - (1.0 - 1500.0 / 3100.0)).abs() < 1e-6, "{m:?}");
        assert!(m.at_nyquist_fraction < 1e-3);
    }

    #[test]
    fn a_diagonal_plant_gives_the_worst_of_its_modes() {
        let t = 1e-3;
        let g = scalar(20.0, 400.0, 40.0, 150.0);
        let two = LoopGains {
            lambda: vec![20.0; 2],
            kp: vec![400.0; 2],
            kd: vec![40.0; 2],
            current: vec![150.0; 2],
            learning: vec![150.0; 2],
            lead: 1,
        };
        let m1 = sample_rate_margin(&DMatrix::from_element(1, 1, 1e-3), t, &g);
        let m2 = sample_rate_margin(&DMatrix::from_element(1, 1, 6e-3), t, &g);
        let both = sample_rate_margin(&DMatrix::from_diagonal(&nalgebra::dvector![1e-3, 6e-3]), t, &two);
        assert!((both.contraction - m1.contraction.max(m2.contraction)).abs() < 1e-9);
        assert!((both.pole_radius - m1.pole_radius.max(m2.pole_radius)).abs() < 1e-9);
    }

    #[test]
    fn too_much_feedback_is_reported_as_an_unstable_trial() {
        let t = 1e-3;
        let m = sample_rate_margin(&DMatrix::from_element(1, 1, 0.03), t, &scalar(20.0, 400.0, 40.0, 300.0));
        assert!(m.pole_radius > 1.0);
        assert!(m.verdict().unwrap().contains("unstable"));
    }
}
