//! The margin on a general sampled loop `e(k+1) = Φ e(k) − Ψ w(k)`: the hand model's, or the plant's own
//! one-period linearisation ([`crate::analysis::linearise`]).

use nalgebra::{Complex, DMatrix};

use super::frequency::{frequency_grid, frequency_grid_down, worst_over};
use super::loop_gains::{
    LoopGains, LoopModel, SampleRateMargin, all_finite, check_gains, feedback_matrix, not_finite_input,
};
use crate::bounded::spectral_radius;
use crate::error::CoreError;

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
/// that of `Ψ`'s velocity rows (`A` of the hand model). Bounded like [`sample_rate_margin`](crate::analysis::margin::sample_rate_margin).
pub fn loop_margin(plant: &SampledLoop, gains: &LoopGains, grid: usize) -> Result<SampleRateMargin, CoreError> {
    loop_margin_over(plant, gains, frequency_grid(grid), f64::INFINITY)
}

/// Whether [`loop_margin`](crate::analysis::margin::loop_margin)'s contraction is at least `bound`: the same decision, the frequencies taken from
/// Nyquist down and stopping at the first above `bound`.
pub(crate) fn loop_contraction_reaches(
    plant: &SampledLoop,
    gains: &LoopGains,
    grid: usize,
    bound: f64,
) -> Result<bool, CoreError> {
    Ok(loop_margin_over(plant, gains, frequency_grid_down(grid), bound)?.contraction >= bound)
}

/// [`loop_margin`](crate::analysis::margin::loop_margin) over `thetas`, the sweep stopping at the first contraction above `stop_above`.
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

/// The lowest of `points` uniform frequencies in `theta_from < θ ≤ π` at which `plant`'s loop with `gains`
/// contracts more slowly than `bound`, `ρ(Q(e^{jθ})) > bound`, as `θ/π`: where an error component left
/// above the motion's band is learned at less than `1/bound` per trial. `None` where no frequency there
/// does, or an eigenvalue computation fails.
///
/// ```
/// use ilnn_core::analysis::margin::loop_slower_from;
/// use ilnn_core::{LoopGains, SampledLoop};
/// use nalgebra::DMatrix;
/// // One joint, the hand model at T = 1 ms: ρ(Q) rises with frequency from its value at the band.
/// let t = 1e-3;
/// let lp = SampledLoop::double_integrator(&DMatrix::from_element(1, 1, t), t, 0.5);
/// let g = LoopGains { lambda: vec![135.0], kp: vec![18225.0], kd: vec![270.0], current: vec![0.0],
///     learning: vec![337.5], lead: 1, velocity_weight: 0.5 };
/// let from = loop_slower_from(&lp, &g, 0.01, 0.25, 512).expect("slower than 0.25 somewhere");
/// assert!(from > 0.01 / std::f64::consts::PI && from <= 1.0);
/// // Nowhere slower than the whole loop's supremum.
/// let sup = ilnn_core::loop_margin(&lp, &g, 2048).unwrap().contraction;
/// assert_eq!(loop_slower_from(&lp, &g, 0.01, sup + 1e-9, 512), None);
/// ```
pub fn loop_slower_from(
    plant: &SampledLoop,
    gains: &LoopGains,
    theta_from: f64,
    bound: f64,
    points: usize,
) -> Option<f64> {
    let closed = &plant.phi - &plant.psi * feedback_matrix(gains, plant.n());
    let pi = std::f64::consts::PI;
    let span = (pi - theta_from).max(0.0);
    let thetas = (1..=points).map(|j| theta_from + span * j as f64 / points as f64);
    let (rho, at) = worst_over(plant.n(), thetas, bound, sampled_q(plant, &closed, gains))?;
    (rho > bound).then_some(at)
}
