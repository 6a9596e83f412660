//! The loop model's own trials: the trial-to-trial learning of [`crate::analysis::margin`]'s linear loop, run in the
//! time domain over a trial of `N` samples from a measured first trial's error.
//!
//! The margin's `Q(e^{jθ})` is the learning operator of an endless trial. A trial of `N` samples also has a
//! start: with the one-sample lead the error front near `k = 0` is learned last, at the rate of the lifted
//! operator's diagonal rather than of the motion's band, and on short trials (the reacher's 150 samples) that
//! front is what is left once the band has converged. Run over the trial itself, the same linear model
//! shows it. With the error state `ξ = [e_q; e_v]` (`2n`), the closed feedback `A_c = Φ − ΨK` and the learning
//! error `ẽ = Λ e_q + e_v` (module documentation of [`crate::analysis::margin`]), each trial's learned change of the
//! feed-forward moves the next trial's error by the loop's response `s`:
//!
//! ```text
//! s_i(0) = 0,   s_i(k+1) = A_c s_i(k) + Ψ L dz(ẽ_i(k + lead)),   ξ_{i+1}(k) = ξ_i(k) − s_i(k)
//! ```
//!
//! with `dz` the deadzone of width `ε` (paper eq. 3), so the modelled error settles where the run's does.
//! [`modelled_errors`] returns each modelled trial's `max_k ‖e_q(k)‖_∞`, the figure a run's `max_abs_error`
//! is, and [`modelled_contraction`] their median ratio over the pairs of trials the measured one was taken
//! over ([`crate::trial::metrics::ContractionPairs`]). The loop may change along the trial: given the plant's loops at
//! evenly spaced postures, each sample steps with its nearest one's `A_c` and `Ψ` (a time-varying lifted
//! operator). What changes between those postures, friction and saturation stay outside it.

use nalgebra::{DMatrix, DVector};

use crate::analysis::margin::{LoopGains, SampledLoop, feedback_matrix};
use crate::ilnn::deadzone::deadzone_scalar;
use crate::trial::metrics::{ContractionPairs, median_ratio};

/// Most trials modelled.
pub const MAX_MODELLED_TRIALS: usize = 500;
/// Most multiply-adds one modelling may take (`trials · N · (2n)²` and its like); beyond it there is no
/// modelled figure.
pub const MODEL_BUDGET: f64 = 2e9;

/// The first trial's error states, `ξ(k) = [e_q(k); e_v(k)]` at `k = 0 ..= N`, row-major `(N + 1) × 2n`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialError {
    /// Tracked coordinates `n`.
    pub n: usize,
    /// `ξ`, row-major.
    pub xi: Vec<f64>,
}

impl TrialError {
    /// From desired and measured positions and velocities, each row-major `(N + 1) × n`; `None` when their
    /// lengths differ or are not a whole number of rows.
    pub fn from_states(n: usize, q_des: &[f64], qd_des: &[f64], q: &[f64], qd: &[f64]) -> Option<Self> {
        let len = q_des.len();
        if n == 0 || !len.is_multiple_of(n) || [qd_des.len(), q.len(), qd.len()].iter().any(|l| *l != len) {
            return None;
        }
        let mut xi = Vec::with_capacity(2 * len);
        for k in 0..len / n {
            let row = k * n..(k + 1) * n;
            xi.extend(row.clone().map(|j| q_des[j] - q[j]));
            xi.extend(row.map(|j| qd_des[j] - qd[j]));
        }
        Some(Self { n, xi })
    }

    /// Samples `N + 1`.
    pub fn samples(&self) -> usize {
        self.xi.len() / (2 * self.n)
    }
}

/// The loop of sample `k` (`0 ..= intervals`) among `postures` loops taken at evenly spaced samples
/// `p · intervals / (postures − 1)`: the nearest one (the only one when `postures = 1`).
///
/// ```
/// use ilnn_core::analysis::lifted::posture_of;
/// assert_eq!(posture_of(0, 100, 4), 0);
/// assert_eq!(posture_of(16, 100, 4), 0);
/// assert_eq!(posture_of(17, 100, 4), 1);
/// assert_eq!(posture_of(100, 100, 4), 3);
/// assert_eq!(posture_of(70, 100, 1), 0);
/// ```
pub fn posture_of(k: usize, intervals: usize, postures: usize) -> usize {
    if postures <= 1 || intervals == 0 {
        return 0;
    }
    ((k * (postures - 1) + intervals / 2) / intervals).min(postures - 1)
}

/// The modelled `max_k ‖e_q(k)‖_∞` of trials `0 .. trials` (trial 0 is `first`'s own), on the plant's loop
/// with `gains` and the deadzone widths `eps` (one per coordinate). `loops` are the plant's loops at evenly
/// spaced postures along the trial (one is a time-invariant loop): the step from sample `k` to `k + 1` uses
/// [`posture_of`]`(k, N, loops.len())`'s, `s_i(k+1) = A_c(k) s_i(k) + Ψ(k) L dz(ẽ_i(k + lead))`. `None` when
/// there is no loop, the shapes disagree, a figure is not finite, or the modelling would exceed
/// [`MODEL_BUDGET`]; at most [`MAX_MODELLED_TRIALS`] trials.
///
/// ```
/// use ilnn_core::analysis::lifted::{TrialError, modelled_errors};
/// use ilnn_core::{LoopGains, SampledLoop};
/// use nalgebra::DMatrix;
/// // One joint, the hand model at T = 1 ms with A = T: no feedback, learning L = 100 with lead 1.
/// let t = 1e-3;
/// let lp = SampledLoop::double_integrator(&DMatrix::from_element(1, 1, t), t, 0.5);
/// let g = LoopGains { lambda: vec![10.0], kp: vec![0.0], kd: vec![0.0], current: vec![0.0], learning: vec![100.0],
///     lead: 1, velocity_weight: 0.5 };
/// let first = TrialError { n: 1, xi: (0..=50).flat_map(|k| [1e-3 * k as f64, 1e-3]).collect() };
/// let e = modelled_errors(std::slice::from_ref(&lp), &g, &[0.0], &first, 10).unwrap();
/// assert_eq!(e.len(), 10);
/// assert!((e[0] - 0.05).abs() < 1e-15);
/// assert!(e[9] < e[0]);
/// ```
pub fn modelled_errors(
    loops: &[SampledLoop],
    gains: &LoopGains,
    eps: &[f64],
    first: &TrialError,
    trials: usize,
) -> Option<Vec<f64>> {
    let n = loops.first()?.n();
    let (samples, trials) = (first.samples(), trials.min(MAX_MODELLED_TRIALS));
    let shapes = [gains.lambda.len(), gains.learning.len(), eps.len(), first.n];
    if n == 0 || samples < 2 || shapes.iter().any(|l| *l != n) || loops.iter().any(|l| l.phi.nrows() != 2 * n) {
        return None;
    }
    if (trials * samples) as f64 * (4.0 * n as f64 * n as f64 + 2.0 * n as f64 * n as f64) > MODEL_BUDGET {
        return None;
    }
    let k_fb = feedback_matrix(gains, n);
    let closed: Vec<DMatrix<f64>> = loops.iter().map(|l| &l.phi - &l.psi * &k_fb).collect();
    let psi_l: Vec<DMatrix<f64>> =
        loops.iter().map(|l| DMatrix::from_fn(2 * n, n, |r, c| l.psi[(r, c)] * gains.learning[c])).collect();
    let (mut xi, mut prev) = (first.xi.clone(), first.xi.clone());
    let (mut s, mut next, mut dz) = (DVector::zeros(2 * n), DVector::zeros(2 * n), DVector::zeros(n));
    let max_eq =
        |xi: &[f64]| xi.chunks_exact(2 * n).flat_map(|row| row[..n].iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    let mut out = Vec::with_capacity(trials);
    for _ in 0..trials {
        let e = max_eq(&xi);
        if !e.is_finite() {
            return None;
        }
        out.push(e);
        prev.copy_from_slice(&xi);
        // The response to this trial's learning, subtracted sample by sample from the next trial's error.
        s.fill(0.0);
        for k in 0..samples - 1 {
            let src = k + gains.lead.min(1);
            if src < samples {
                let row = &prev[src * 2 * n..(src + 1) * 2 * n];
                for r in 0..n {
                    dz[r] = deadzone_scalar(gains.lambda[r] * row[r] + row[n + r], eps[r]);
                }
            } else {
                dz.fill(0.0);
            }
            let p = posture_of(k, samples - 1, loops.len());
            next.gemv(1.0, &closed[p], &s, 0.0);
            next.gemv(1.0, &psi_l[p], &dz, 1.0);
            std::mem::swap(&mut s, &mut next);
            let row = &mut xi[(k + 1) * 2 * n..(k + 2) * 2 * n];
            for (x, v) in row.iter_mut().zip(s.iter()) {
                *x -= v;
            }
        }
    }
    Some(out)
}

/// The median ratio `e_{i+1}/e_i` of the modelled trials' errors over the pairs `(i, i + 1)` the measured
/// contraction was taken over (`over`, [`ContractionPairs::paired_trials`]), so that the two figures are medians
/// over the same trials; without such pairs (none given, or none the model reaches), over the model's own pairs
/// above [`crate::trial::metrics::CONTRACTION_ABOVE_SETTLED`] times the lowest of its errors, as the measured
/// figure is taken. With the number of pairs; `None` without a pair.
///
/// The pairs matter where the loop's contraction changes with frequency: the error moves up the band trial by
/// trial (the low harmonics are learned first), and a model whose floor lies lower than the plant's would
/// otherwise take its median over later, slower trials than the run could show.
///
/// ```
/// use ilnn_core::analysis::lifted::modelled_contraction;
/// let e = [1.0, 0.5, 0.05, 0.04, 0.035];
/// // Over the measured pairs (0, 1) and (1, 2): the ratios 0.5 and 0.1, their median 0.3.
/// let (c, n) = modelled_contraction(&e, &[0, 1]).unwrap();
/// assert!((c - 0.3).abs() < 1e-12 && n == 2);
/// // Over its own pairs above 10 times its lowest error (0.35): only (0, 1).
/// assert_eq!(modelled_contraction(&e, &[]), Some((0.5, 1)));
/// ```
pub fn modelled_contraction(errors: &[f64], over: &[usize]) -> Option<(f64, usize)> {
    let ratio = |i: usize| Some(errors.get(i + 1)? / errors.get(i)?).filter(|r| r.is_finite() && *r > 0.0);
    let same: Vec<f64> = over.iter().filter_map(|i| ratio(*i)).collect();
    if !same.is_empty() {
        return median_ratio(same);
    }
    let settled = errors.iter().copied().fold(f64::INFINITY, f64::min);
    let mut pairs = ContractionPairs::new(settled);
    errors.iter().enumerate().for_each(|(i, e)| pairs.push(i, *e));
    pairs.median()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One coordinate's loop gains, lead 1, velocity weight 1/2.
    fn gains(lambda: f64, kp: f64, kd: f64, current: f64, learning: f64) -> LoopGains {
        LoopGains {
            lambda: vec![lambda],
            kp: vec![kp],
            kd: vec![kd],
            current: vec![current],
            learning: vec![learning],
            lead: 1,
            velocity_weight: 0.5,
        }
    }

    /// The lifted operator written out densely for a scalar plant: an independent computation of the same
    /// trials.
    #[test]
    fn the_time_domain_trials_are_the_dense_lifted_operator() {
        // One joint, hand model, T = 10 ms, feedback K_p = 20, K_d = 5, C_0 = 2, L = 30, Λ = 4, lead 1.
        let t = 0.01;
        let lp = SampledLoop::double_integrator(&DMatrix::from_element(1, 1, t), t, 0.5);
        let g = gains(4.0, 20.0, 5.0, 2.0, 30.0);
        let samples = 40;
        let first = TrialError {
            n: 1,
            xi: (0..samples).flat_map(|k| [(0.1 * k as f64).sin() * 1e-2, (0.1 * k as f64).cos() * 1e-3]).collect(),
        };
        let got = modelled_errors(std::slice::from_ref(&lp), &g, &[0.0], &first, 6).unwrap();
        // Dense: ξ_{i+1} = ξ_i − M ξ_i with M[(k, src)] = Σ A_c^{k−1−j} Ψ L [Λ 1] for src = j + 1.
        let closed = &lp.phi - &lp.psi * feedback_matrix(&g, 1);
        let big = 2 * samples;
        let mut m = DMatrix::<f64>::zeros(big, big);
        for k in 1..samples {
            for j in 0..k {
                let src = j + 1;
                let mut p = DMatrix::<f64>::identity(2, 2);
                for _ in 0..(k - 1 - j) {
                    p = &closed * p;
                }
                let col = &p * &lp.psi * g.learning[0];
                for r in 0..2 {
                    m[(2 * k + r, 2 * src)] += col[(r, 0)] * g.lambda[0];
                    m[(2 * k + r, 2 * src + 1)] += col[(r, 0)];
                }
            }
        }
        let mut xi = DVector::from_vec(first.xi.clone());
        for (i, e) in got.iter().enumerate() {
            let want = (0..samples).map(|k| xi[2 * k].abs()).fold(0.0, f64::max);
            assert!((e - want).abs() <= 1e-12 * want.max(1e-30), "trial {i}: {e} vs dense {want}");
            xi = &xi - &m * &xi;
        }
        assert!(got[5] < got[0]);
    }

    /// Loops that change along the trial: the dense lifted operator of the time-varying loop, each step
    /// `j → j + 1` with its posture's `A_c(j)` and `Ψ(j)`.
    #[test]
    fn the_time_varying_trials_are_the_dense_lifted_operator() {
        let t = 0.01;
        let loops: Vec<SampledLoop> = [1.0, 0.5, 1.6]
            .iter()
            .map(|a| SampledLoop::double_integrator(&DMatrix::from_element(1, 1, a * t), t, 0.5))
            .collect();
        let g = gains(4.0, 20.0, 5.0, 2.0, 30.0);
        let samples = 41;
        let first = TrialError {
            n: 1,
            xi: (0..samples).flat_map(|k| [(0.1 * k as f64).sin() * 1e-2, (0.1 * k as f64).cos() * 1e-3]).collect(),
        };
        let got = modelled_errors(&loops, &g, &[0.0], &first, 6).unwrap();
        let at = |j: usize| posture_of(j, samples - 1, loops.len());
        assert_eq!((at(0), at(10), at(11), at(30), at(31), at(40)), (0, 1, 1, 2, 2, 2));
        let closed: Vec<DMatrix<f64>> = loops.iter().map(|l| &l.phi - &l.psi * feedback_matrix(&g, 1)).collect();
        let big = 2 * samples;
        let mut m = DMatrix::<f64>::zeros(big, big);
        for k in 1..samples {
            for j in 0..k {
                let mut p = DMatrix::<f64>::identity(2, 2);
                for step in j + 1..k {
                    p = &closed[at(step)] * p;
                }
                let col = &p * &loops[at(j)].psi * g.learning[0];
                for r in 0..2 {
                    m[(2 * k + r, 2 * (j + 1))] += col[(r, 0)] * g.lambda[0];
                    m[(2 * k + r, 2 * (j + 1) + 1)] += col[(r, 0)];
                }
            }
        }
        let mut xi = DVector::from_vec(first.xi.clone());
        for (i, e) in got.iter().enumerate() {
            let want = (0..samples).map(|k| xi[2 * k].abs()).fold(0.0, f64::max);
            assert!((e - want).abs() <= 1e-12 * want.max(1e-30), "trial {i}: {e} vs dense {want}");
            xi = &xi - &m * &xi;
        }
        // And differs from the start posture's loop alone.
        let one = modelled_errors(&loops[..1], &g, &[0.0], &first, 6).unwrap();
        assert!((one[5] - got[5]).abs() > 1e-3 * got[5], "{} vs {}", one[5], got[5]);
    }

    #[test]
    fn the_deadzone_holds_the_modelled_error_at_a_floor() {
        let t = 0.01;
        let lp = SampledLoop::double_integrator(&DMatrix::from_element(1, 1, t), t, 0.5);
        let g = gains(4.0, 16.0, 8.0, 4.0, 50.0);
        // A first trial the loop itself produces: the closed feedback driven through Ψ by a smooth
        // disturbance, from zero error (as a run's trial 0 is).
        let closed = &lp.phi - &lp.psi * feedback_matrix(&g, 1);
        let mut x = DVector::<f64>::zeros(2);
        let mut xi = vec![0.0, 0.0];
        for k in 0..99 {
            let d = (std::f64::consts::PI * k as f64 / 99.0).sin();
            x = &closed * &x + lp.psi.column(0) * d;
            xi.extend(x.iter());
        }
        let first = TrialError { n: 1, xi };
        let free = modelled_errors(std::slice::from_ref(&lp), &g, &[0.0], &first, 200).unwrap();
        let held = modelled_errors(std::slice::from_ref(&lp), &g, &[1e-3], &first, 200).unwrap();
        assert!(free[199] < 1e-4 * free[0], "{:e}", free[199]);
        assert!(held[199] > 10.0 * free[199] && held[199] < held[0], "{:e} {:e}", held[199], held[0]);
        assert!((held[198] - held[199]).abs() < 1e-3 * held[199], "settled");
        let (c, pairs) = modelled_contraction(&free, &[]).unwrap();
        assert!(c < 1.0 && pairs > 0);
    }

    #[test]
    fn shapes_that_disagree_give_no_figure() {
        let lp = SampledLoop::double_integrator(&DMatrix::from_element(1, 1, 0.01), 0.01, 0.5);
        let g = gains(1.0, 1.0, 1.0, 0.0, 1.0);
        let first = TrialError { n: 1, xi: vec![0.0; 20] };
        assert!(modelled_errors(std::slice::from_ref(&lp), &g, &[0.0, 0.0], &first, 3).is_none());
        assert!(TrialError::from_states(2, &[0.0; 4], &[0.0; 4], &[0.0; 3], &[0.0; 4]).is_none());
    }
}
