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

use crate::bounded::{spectral_radius, spectral_radius_complex};
use crate::error::CoreError;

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
    /// `c` of the plant's sampled kinematics `q(k+1) − q(k) = T [(1 − c) v(k) + c v(k+1)]`: 1/2 for exact
    /// integration of the held acceleration (RK4), `(1 + 1/s)/2` for MuJoCo's Euler with `s` steps per sample
    /// ([`crate::Plant::velocity_weight`]).
    pub velocity_weight: f64,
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
    /// The loop model these figures are of.
    #[serde(default)]
    pub model: LoopModel,
}

/// Which model of the plant over one control period a margin is computed with.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopModel {
    /// The hand model: an acceleration `G u` held over the period ([`SampledLoop::double_integrator`]).
    #[default]
    Hand,
    /// The plant's own one-period map, linearised ([`SampledLoop::from_linearisation`]).
    Plant,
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
pub const GRID: usize = 2048;

/// The sample-rate margin of the loop with `a = T G Ĝ⁺` (`n × n`), sample period `period` (s) and `gains`,
/// on the full frequency grid ([`GRID`] points).
///
/// Every eigenvalue computation is bounded ([`crate::bounded::spectral_radius`]), so this returns for any
/// input. Errors: `a` not square, a gain vector without one value per row of `a`, or a non-finite entry
/// in `a`, `period` or the gains.
///
/// ```
/// use ilnn_core::analysis::margin::{LoopGains, sample_rate_margin};
/// use ilnn_core::nalgebra::DMatrix;
/// // One joint at 1 ms with an exact nominal (A = T): the default gains of the demo contract well.
/// let g = LoopGains { lambda: vec![20.0], kp: vec![400.0], kd: vec![40.0], current: vec![300.0],
///                     learning: vec![300.0], lead: 1, velocity_weight: 0.5 };
/// let m = sample_rate_margin(&DMatrix::from_element(1, 1, 1e-3), 1e-3, &g).unwrap();
/// assert!(m.contraction < 0.9 && m.pole_radius < 1.0);
/// ```
pub fn sample_rate_margin(a: &DMatrix<f64>, period: f64, gains: &LoopGains) -> Result<SampleRateMargin, CoreError> {
    margin_on_grid(a, period, gains, GRID)
}

/// [`sample_rate_margin`] on `grid` uniform frequencies (plus the logarithmic set near 0): a coarser grid
/// for searches (the automatic gains), the full [`GRID`] for the reported figure. This is the fast path of
/// the hand model ([`SampledLoop::double_integrator`] through [`loop_margin`] gives the same figures, a
/// test holds them together): `n × n` solves instead of `2n × 2n`.
pub fn margin_on_grid(
    a: &DMatrix<f64>,
    period: f64,
    gains: &LoopGains,
    grid: usize,
) -> Result<SampleRateMargin, CoreError> {
    hand_margin_over(a, period, gains, frequency_grid(grid), f64::INFINITY)
}

/// Whether [`margin_on_grid`]'s contraction exceeds `bound`: the same decision, the frequencies taken from
/// Nyquist down (where the supremum usually is) and stopping at the first above `bound`.
pub(crate) fn hand_contraction_exceeds(
    a: &DMatrix<f64>,
    period: f64,
    gains: &LoopGains,
    grid: usize,
    bound: f64,
) -> Result<bool, CoreError> {
    Ok(hand_margin_down_to(a, period, gains, grid, bound)?.contraction > bound)
}

/// [`margin_on_grid`] with the frequencies taken from Nyquist down, the sweep stopping at the first
/// contraction above `stop_above`: the full margin (the same supremum) when it stays at or below it.
pub(crate) fn hand_margin_down_to(
    a: &DMatrix<f64>,
    period: f64,
    gains: &LoopGains,
    grid: usize,
    stop_above: f64,
) -> Result<SampleRateMargin, CoreError> {
    hand_margin_over(a, period, gains, frequency_grid_down(grid), stop_above)
}

/// The hand model's margin over `thetas`, the sweep stopping at the first contraction above `stop_above`.
fn hand_margin_over(
    a: &DMatrix<f64>,
    period: f64,
    gains: &LoopGains,
    thetas: impl Iterator<Item = f64>,
    stop_above: f64,
) -> Result<SampleRateMargin, CoreError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(CoreError::Dimension(format!("the margin needs a square A, got {n} × {}", a.ncols())));
    }
    check_gains(gains, n)?;
    if !(period.is_finite() && period > 0.0 && all_finite(a.as_slice())) {
        return Err(not_finite_input());
    }
    let non_finite = || CoreError::Dimension("the margin of these gains is not finite".into());
    let kv: Vec<f64> = (0..n).map(|r| gains.kd[r] + gains.current[r]).collect();
    let kq: Vec<f64> = (0..n).map(|r| gains.kp[r] + gains.lambda[r] * gains.current[r]).collect();
    let input_gain = spectral_radius(a).ok_or_else(non_finite)?;
    let t = period;
    let c = gains.velocity_weight;
    if !(c.is_finite() && (0.0..=1.0).contains(&c)) {
        return Err(CoreError::Dimension(format!("the margin's velocity weight {c} is not in [0, 1]")));
    }
    let pole_radius = closed_loop_radius(a, t, c, &kv, &kq).ok_or_else(non_finite)?;
    let one = Complex::new(1.0, 0.0);
    // Position per velocity of the sampled kinematics: h = T ((1 − c) + c z) / (z − 1).
    let h_at = |z: Complex<f64>| (one * (1.0 - c) + z * c) / (z - one) * t;
    // The same gain on every coordinate: Q is a rational function of A alone, so its eigenvalues are that
    // function at A's eigenvalues (the spectral mapping theorem), n numbers per frequency instead of an
    // n × n eigenvalue problem.
    let uniform = [&gains.lambda, &gains.learning, &kv, &kq].iter().all(|v| v.iter().all(|x| *x == v[0]));
    let worst = if let Some(eigs) = uniform.then(|| crate::bounded::eigenvalues(a)).flatten() {
        let (lambda, learning, kv, kq) = (gains.lambda[0], gains.learning[0], kv[0], kq[0]);
        let zl = |z: Complex<f64>| if gains.lead == 1 { z } else { one };
        sweep(thetas, stop_above, |z| {
            let (h, mut s) = (h_at(z), 0.0f64);
            for &a in &eigs {
                // ρ(Q) = max_i |1 − (1 + hΛ) z^lead L a_i / ((z − 1) + (K_v + h K_q) a_i)|; a singular
                // system skips the frequency, as the matrix path does.
                let den = (z - one) + (h * kq + kv) * a;
                if den == Complex::new(0.0, 0.0) {
                    return Some(None);
                }
                s = s.max((one - (one + h * lambda) * zl(z) * learning * a / den).norm());
            }
            s.is_finite().then_some(Some(s))
        })
    } else {
        matrix_sweep(a, gains, (&kv, &kq), h_at, thetas, stop_above)
    }
    .ok_or_else(non_finite)?;
    Ok(SampleRateMargin {
        contraction: worst.0,
        at_nyquist_fraction: worst.1,
        pole_radius,
        input_gain,
        model: LoopModel::Hand,
    })
}

/// The hand model's `sup ρ(Q)` over `thetas` from the `n × n` matrix `Q(z)` at each frequency (any gains),
/// `h_at` the position per velocity of the sampled kinematics; [`sweep`]'s result.
fn matrix_sweep(
    a: &DMatrix<f64>,
    gains: &LoopGains,
    (kv, kq): (&[f64], &[f64]),
    h_at: impl Fn(Complex<f64>) -> Complex<f64>,
    thetas: impl Iterator<Item = f64>,
    stop_above: f64,
) -> Option<(f64, f64)> {
    let n = a.nrows();
    let one = Complex::new(1.0, 0.0);
    let ac = a.map(|v| Complex::new(v, 0.0));
    let mut inner = DMatrix::<Complex<f64>>::zeros(n, n);
    worst_over(n, thetas, stop_above, |z, q| {
        let h = h_at(z);
        // inner = (z−1) I + A diag(K_v + h K_q)
        for c in 0..n {
            let kz = Complex::new(kv[c], 0.0) + h * kq[c];
            for r in 0..n {
                inner[(r, c)] = kz * a[(r, c)] + if r == c { z - one } else { 0.0.into() };
            }
        }
        let Some(inv) = inner.clone().try_inverse() else { return false };
        let zl = if gains.lead == 1 { z } else { one };
        // Q = I − diag(1 + hΛ) inv A diag(z^lead L)
        let ia = inv * &ac;
        for r in 0..n {
            let left = one + h * gains.lambda[r];
            for c in 0..n {
                q[(r, c)] = if r == c { one } else { 0.0.into() } - left * ia[(r, c)] * zl * gains.learning[c];
            }
        }
        true
    })
}

/// One control period of the loop's plant, linear in the error state `e = [e_q; e_v]` (`2n`) and driven by the
/// bracket `w` of (5): `e(k+1) = Φ e(k) − Ψ w(k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLoop {
    /// `Φ` (`2n × 2n`).
    pub phi: DMatrix<f64>,
    /// `Ψ` (`2n × n`).
    pub psi: DMatrix<f64>,
    /// Where `Φ` and `Ψ` come from.
    pub model: LoopModel,
}

impl SampledLoop {
    /// The hand model of the module documentation: an acceleration `A w / T` held over the sample,
    /// `Φ = [[I, T I], [0, I]]`, `Ψ = [[c T A], [A]]`, `c` the velocity weight.
    pub fn double_integrator(a: &DMatrix<f64>, period: f64, velocity_weight: f64) -> Self {
        let n = a.nrows();
        let mut phi = DMatrix::<f64>::identity(2 * n, 2 * n);
        let mut psi = DMatrix::<f64>::zeros(2 * n, n);
        for r in 0..n {
            phi[(r, n + r)] = period;
            for j in 0..n {
                psi[(r, j)] = velocity_weight * period * a[(r, j)];
                psi[(n + r, j)] = a[(r, j)];
            }
        }
        Self { phi, psi, model: LoopModel::Hand }
    }

    /// The plant's own sampled model: `x(k+1) = F x(k) + B u(k)` about a posture (`x = [q; q̇]`, `2n`; `m`
    /// inputs; [`crate::analysis::linearise::linearise_period`]), driven through the control law's `u = Ĝ⁺ w`:
    /// `Φ = F`, `Ψ = B Ĝ⁺`. Unlike the hand model it carries whatever the plant does within a period:
    /// damping, armature, the integrator and its substeps, actuator gear and dynamics.
    pub fn from_linearisation(f: DMatrix<f64>, b: &DMatrix<f64>, ghat_pinv: &DMatrix<f64>) -> Self {
        Self { phi: f, psi: b * ghat_pinv, model: LoopModel::Plant }
    }

    /// Tracked coordinates `n`.
    pub fn n(&self) -> usize {
        self.psi.ncols()
    }
}

/// The margin of `plant` with `gains` on `grid` uniform frequencies plus a logarithmic set near 0:
/// `Q(z) = I − [Λ I] (zI − Φ + Ψ K)⁻¹ Ψ L z^lead`, `K = [K_q K_v]`, its spectral radius over frequency, and the
/// pole radius `ρ(Φ − Ψ K)` (the double integrator gives the module documentation's `Q`). The input gain is
/// that of `Ψ`'s velocity rows (`A` of the hand model). Bounded like [`sample_rate_margin`].
pub fn loop_margin(plant: &SampledLoop, gains: &LoopGains, grid: usize) -> Result<SampleRateMargin, CoreError> {
    loop_margin_over(plant, gains, frequency_grid(grid), f64::INFINITY)
}

/// Whether [`loop_margin`]'s contraction is at least `bound`: the same decision, the frequencies taken from
/// Nyquist down and stopping at the first above `bound`.
pub(crate) fn loop_contraction_reaches(
    plant: &SampledLoop,
    gains: &LoopGains,
    grid: usize,
    bound: f64,
) -> Result<bool, CoreError> {
    Ok(loop_margin_over(plant, gains, frequency_grid_down(grid), bound)?.contraction >= bound)
}

/// [`loop_margin`] over `thetas`, the sweep stopping at the first contraction above `stop_above`.
fn loop_margin_over(
    plant: &SampledLoop,
    gains: &LoopGains,
    thetas: impl Iterator<Item = f64>,
    stop_above: f64,
) -> Result<SampleRateMargin, CoreError> {
    let n = plant.n();
    if plant.psi.nrows() != 2 * n || plant.phi.shape() != (2 * n, 2 * n) {
        return Err(CoreError::Dimension(format!(
            "the sampled loop needs Φ 2n × 2n and Ψ 2n × n, got {:?} and {:?}",
            plant.phi.shape(),
            plant.psi.shape()
        )));
    }
    check_gains(gains, n)?;
    if !(all_finite(plant.phi.as_slice()) && all_finite(plant.psi.as_slice())) {
        return Err(not_finite_input());
    }
    let non_finite = || CoreError::Dimension("the margin of these gains is not finite".into());
    let k = feedback_matrix(gains, n);
    let closed = &plant.phi - &plant.psi * &k;
    let pole_radius = spectral_radius(&closed).ok_or_else(non_finite)?;
    let input_gain = spectral_radius(&plant.psi.rows(n, n).into_owned()).ok_or_else(non_finite)?;
    let fill = sampled_q(plant, &closed, gains);
    let worst = worst_over(n, thetas, stop_above, fill).ok_or_else(non_finite)?;
    Ok(SampleRateMargin {
        contraction: worst.0,
        at_nyquist_fraction: worst.1,
        pole_radius,
        input_gain,
        model: plant.model,
    })
}

/// `grid` uniform frequencies in `(0, π]` and 63 logarithmic ones near 0.
fn frequency_grid(grid: usize) -> impl Iterator<Item = f64> {
    (1..=grid)
        .map(move |j| std::f64::consts::PI * j as f64 / grid as f64)
        .chain((1..64).map(move |j| std::f64::consts::PI / grid as f64 * 10f64.powf(-3.0 * j as f64 / 64.0)))
}

/// The frequencies of [`frequency_grid`] from Nyquist down (where the supremum usually is), for sweeps that
/// stop at the first value above a bound.
fn frequency_grid_down(grid: usize) -> impl Iterator<Item = f64> {
    (1..=grid)
        .rev()
        .map(move |j| std::f64::consts::PI * j as f64 / grid as f64)
        .chain((1..64).map(move |j| std::f64::consts::PI / grid as f64 * 10f64.powf(-3.0 * j as f64 / 64.0)))
}

/// `(sup ρ(Q), θ/π of it)` over the frequencies `thetas`, or the first `ρ(Q)` above `stop_above` with its
/// frequency; `fill` writes `Q(z)` (`n × n`) at `z = e^{jθ}`, or returns false to skip a frequency (a
/// singular system). `None` when an eigenvalue computation fails.
fn worst_over(
    n: usize,
    thetas: impl Iterator<Item = f64>,
    stop_above: f64,
    mut fill: impl FnMut(Complex<f64>, &mut DMatrix<Complex<f64>>) -> bool,
) -> Option<(f64, f64)> {
    let mut q = DMatrix::<Complex<f64>>::zeros(n, n);
    sweep(thetas, stop_above, |z| if fill(z, &mut q) { spectral_radius_complex(&q).map(Some) } else { Some(None) })
}

/// `(sup ρ, θ/π of it)` of `rho` over the frequencies `thetas`, or the first value above `stop_above` with its
/// frequency; `rho(z)` gives `Some(None)` to skip a frequency, `None` when it cannot be computed (then the
/// sweep's result is `None`).
fn sweep(
    thetas: impl Iterator<Item = f64>,
    stop_above: f64,
    mut rho: impl FnMut(Complex<f64>) -> Option<Option<f64>>,
) -> Option<(f64, f64)> {
    let mut worst = (0.0, 0.0);
    for theta in thetas {
        let Some(s) = rho(Complex::from_polar(1.0, theta))? else { continue };
        if s > worst.0 {
            worst = (s, theta / std::f64::consts::PI);
            if s > stop_above {
                break;
            }
        }
    }
    Some(worst)
}

/// The writer of `Q(z) = I − [Λ I] (zI − closed)⁻¹ Ψ L z^lead` for [`worst_over`], `closed = Φ − Ψ K`.
fn sampled_q<'a>(
    plant: &'a SampledLoop,
    closed: &DMatrix<f64>,
    gains: &'a LoopGains,
) -> impl FnMut(Complex<f64>, &mut DMatrix<Complex<f64>>) -> bool + 'a {
    let n = plant.n();
    let one = Complex::new(1.0, 0.0);
    let closed_c = closed.map(|v| Complex::new(-v, 0.0));
    let psi_c = plant.psi.map(|v| Complex::new(v, 0.0));
    move |z, q| {
        // X = (zI − Φ + ΨK)⁻¹ Ψ
        let mut m = closed_c.clone();
        for d in 0..2 * n {
            m[(d, d)] += z;
        }
        let Some(x) = m.lu().solve(&psi_c) else { return false };
        let zl = if gains.lead == 1 { z } else { one };
        // Q = I − (Λ X_q + X_v) diag(z^lead L)
        for r in 0..n {
            for c in 0..n {
                let cx = x[(r, c)] * gains.lambda[r] + x[(n + r, c)];
                q[(r, c)] = if r == c { one } else { 0.0.into() } - cx * zl * gains.learning[c];
            }
        }
        true
    }
}

/// The contraction of `plant`'s loop with `gains` over the band `0 < θ ≤ theta_max` alone (`points` uniform
/// frequencies): the motion's own frequencies, which set how fast a run's error falls
/// ([`crate::analysis::plant_gains`]); `None` when an eigenvalue computation fails.
pub fn loop_band_contraction(plant: &SampledLoop, gains: &LoopGains, theta_max: f64, points: usize) -> Option<f64> {
    let closed = &plant.phi - &plant.psi * feedback_matrix(gains, plant.n());
    let thetas = (1..=points).map(|j| theta_max * j as f64 / points as f64);
    worst_over(plant.n(), thetas, f64::INFINITY, sampled_q(plant, &closed, gains)).map(|w| w.0)
}

/// The pole radius `ρ(Φ − s Ψ K)` of `plant` with the feedback of `gains` scaled by `s` (a gain margin);
/// `None` for a non-finite result.
pub fn loop_pole_radius(plant: &SampledLoop, gains: &LoopGains, s: f64) -> Option<f64> {
    spectral_radius(&(&plant.phi - &plant.psi * (feedback_matrix(gains, plant.n()) * s)))
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn not_finite_input() -> CoreError {
    CoreError::Dimension(
        "the margin's input matrix, period and gains must be finite (is the model's mass matrix singular?)".into(),
    )
}

/// One finite gain per tracked coordinate (`n`) in every vector of `gains`.
fn check_gains(gains: &LoopGains, n: usize) -> Result<(), CoreError> {
    let vectors = [&gains.lambda, &gains.kp, &gains.kd, &gains.current, &gains.learning];
    if vectors.iter().any(|v| v.len() != n) {
        return Err(CoreError::Dimension(format!("the margin needs one gain per tracked coordinate ({n})")));
    }
    if !vectors.iter().all(|v| all_finite(v)) {
        return Err(not_finite_input());
    }
    Ok(())
}

/// `K = [K_q K_v]` (`n × 2n`, diagonal blocks): `K_q = K_p + Λ C_0`, `K_v = K_d + C_0`.
pub(crate) fn feedback_matrix(gains: &LoopGains, n: usize) -> DMatrix<f64> {
    let mut k = DMatrix::<f64>::zeros(n, 2 * n);
    for r in 0..n {
        k[(r, r)] = gains.kp[r] + gains.lambda[r] * gains.current[r];
        k[(r, n + r)] = gains.kd[r] + gains.current[r];
    }
    k
}

/// The largest closed-loop pole modulus of the feedback within a trial, `w = −K_q e_q − K_v e_v` with
/// `K_v = K_d + C_0`, `K_q = K_p + Λ C_0` (the [`SampleRateMargin::pole_radius`] alone, without the frequency
/// sweep); `None` for non-finite input.
pub fn pole_radius(a: &DMatrix<f64>, period: f64, gains: &LoopGains) -> Option<f64> {
    let n = a.nrows();
    let kv: Vec<f64> = (0..n).map(|r| gains.kd[r] + gains.current[r]).collect();
    let kq: Vec<f64> = (0..n).map(|r| gains.kp[r] + gains.lambda[r] * gains.current[r]).collect();
    closed_loop_radius(a, period, gains.velocity_weight, &kv, &kq)
}

/// Spectral radius of the error state `[q; v]`'s transition within a trial.
fn closed_loop_radius(a: &DMatrix<f64>, t: f64, c: f64, kv: &[f64], kq: &[f64]) -> Option<f64> {
    let n = a.nrows();
    let mut acl = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for r in 0..n {
        acl[(r, r)] += 1.0;
        acl[(r, n + r)] += t;
        acl[(n + r, n + r)] += 1.0;
        for j in 0..n {
            acl[(r, j)] -= c * t * a[(r, j)] * kq[j];
            acl[(r, n + j)] -= c * t * a[(r, j)] * kv[j];
            acl[(n + r, j)] -= a[(r, j)] * kq[j];
            acl[(n + r, n + j)] -= a[(r, j)] * kv[j];
        }
    }
    spectral_radius(&acl)
}

#[cfg(test)]
mod tests {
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
}
