//! The hand model of [`crate::analysis::margin`]: the loop `A = T G Ĝ⁺` with an acceleration held over the
//! sample, its margin and its closed-loop pole radius.

use nalgebra::{Complex, DMatrix};

use super::frequency::{frequency_grid, frequency_grid_down, sweep, worst_over};
use super::loop_gains::{GRID, LoopGains, LoopModel, SampleRateMargin, all_finite, check_gains, not_finite_input};
use crate::bounded::spectral_radius;
use crate::error::CoreError;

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

/// [`sample_rate_margin`](crate::analysis::margin::sample_rate_margin) on `grid` uniform frequencies (plus the logarithmic set near 0): a coarser grid
/// for searches (the automatic gains), the full [`GRID`] for the reported figure. This is the fast path of
/// the hand model ([`SampledLoop::double_integrator`](crate::analysis::margin::SampledLoop::double_integrator) through [`loop_margin`](crate::analysis::margin::loop_margin) gives the same figures, a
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
