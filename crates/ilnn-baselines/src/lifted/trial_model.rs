//! The plant linearised along one trial, as the lifted map of the model-based ILC baselines: with the
//! closed loop's one-period linearisations `δx(k+1) = A_k δx(k) + B_k δu(k)` about the trial's states and
//! inputs (`A_k = F_k − B_k K` for a feedback `δu = −K δx` inside the loop) and the output `y = C x`,
//!
//! ```text
//! δy = G δu,   δy = [δy(1); …; δy(N)],   δu = [δu(0); …; δu(N−1)],   G_kj = C A_{k−1} ⋯ A_{j+1} B_j  (j < k)
//! ```
//!
//! a block lower-triangular `N p × N m` matrix that is never formed: [`TrialModel::apply`] (`G v`, a forward
//! sweep), [`TrialModel::adjoint`] (`Gᵀ w`, a backward sweep), [`TrialModel::norm_optimal`]
//! (`(GᵀQG + R)⁻¹ GᵀQ e` by a square-root Riccati sweep) and [`TrialModel::invert`] (`G⁻¹ e` by forward substitution)
//! each cost `O(N)` small-matrix operations.

use nalgebra::{DMatrix, DVector};

use ilnn_core::analysis::linearise::linearise_period;
use ilnn_core::error::{CoreError, PlantError};
use ilnn_core::problem::plant::Plant;

/// The lifted LTV model of one trial: `A_k`, `B_k` for `k = 0 … N−1`, and `C = [I_p 0]` (the first `p`
/// state components are the output).
#[derive(Debug, Clone)]
pub struct TrialModel {
    a: Vec<DMatrix<f64>>,
    b: Vec<DMatrix<f64>>,
    p: usize,
}

impl TrialModel {
    /// From the matrices (`A_k`: `n_x × n_x`, `B_k`: `n_x × m`, one pair per sample) and the output size
    /// `p ≤ n_x`.
    ///
    /// # Panics
    /// If the lengths or shapes disagree.
    pub fn new(a: Vec<DMatrix<f64>>, b: Vec<DMatrix<f64>>, p: usize) -> Self {
        assert_eq!(a.len(), b.len(), "one A_k and one B_k per sample");
        assert!(a.iter().zip(&b).all(|(a, b)| a.is_square() && a.nrows() == b.nrows() && a.nrows() >= p));
        Self { a, b, p }
    }

    /// `plant` linearised along a trial: at each sample `k < N` about the state `xs[k]` and input `us[k]`
    /// (row-major, `n_x` and `m` per sample), through [`linearise_period`], with the feedback `δu = −K δx`
    /// (`feedback`, `m × n_x`) closed inside: `A_k = F_k − B_k K`. `2 (n_x + m)` plant steps per sample.
    pub fn along(
        plant: &mut dyn Plant,
        xs: &[f64],
        us: &[f64],
        feedback: &DMatrix<f64>,
        p: usize,
    ) -> Result<Self, PlantError> {
        let (nx, m) = (plant.state_dim(), plant.input_dim());
        let n = us.len() / m;
        let (mut a, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let (f, bk) = linearise_period(plant, &xs[k * nx..(k + 1) * nx], &us[k * m..(k + 1) * m])?;
            a.push(f - &bk * feedback);
            b.push(bk);
        }
        Ok(Self::new(a, b, p))
    }

    /// Samples `N`.
    pub fn samples(&self) -> usize {
        self.a.len()
    }

    fn dims(&self) -> (usize, usize) {
        (self.a.first().map_or(0, |a| a.nrows()), self.b.first().map_or(0, |b| b.ncols()))
    }

    /// `y = G v` (`v`: `N × m`, `y`: `N × p`, sample-major).
    pub fn apply(&self, v: &[f64]) -> Vec<f64> {
        let (nx, m) = self.dims();
        let p = self.p;
        let mut x = DVector::zeros(nx);
        let mut y = vec![0.0; self.samples() * p];
        for k in 0..self.samples() {
            x = &self.a[k] * &x + &self.b[k] * DVector::from_column_slice(&v[k * m..(k + 1) * m]);
            y[k * p..(k + 1) * p].copy_from_slice(&x.as_slice()[..p]);
        }
        y
    }

    /// `Gᵀ w` (`w`: `N × p`, the result `N × m`): `λ(N) = 0`, `λ(k) = A_kᵀ λ(k+1) + Cᵀ w(k)` going back,
    /// and `(Gᵀ w)(k) = B_kᵀ (λ(k+1) + Cᵀ w(k+1))`, where `w(k+1)` is the output after input `k`.
    pub fn adjoint(&self, w: &[f64]) -> Vec<f64> {
        let (nx, m) = self.dims();
        let p = self.p;
        let mut out = vec![0.0; self.samples() * m];
        // mu = the co-state at x(k+1): Σ over later outputs of their sensitivity to x(k+1).
        let mut mu = DVector::<f64>::zeros(nx);
        for k in (0..self.samples()).rev() {
            for i in 0..p {
                mu[i] += w[k * p + i];
            }
            let g = self.b[k].transpose() * &mu;
            out[k * m..(k + 1) * m].copy_from_slice(g.as_slice());
            mu = self.a[k].transpose() * &mu;
        }
        out
    }

    /// Norm-optimal ILC's step `Δu = (GᵀQG + R)⁻¹ GᵀQ e` (`q` per output, `r` per input, diagonal; `e`:
    /// `N × p`), by the Riccati sweep of the equivalent finite-horizon tracking problem
    /// `min Σ_k |e(k+1) − C δx(k+1)|²_Q + |Δu(k)|²_R`, `δx(0) = 0`, in square-root form: with
    /// `P_{k+1} = S_{k+1}ᵀ S_{k+1}`, one QR factorisation per sample
    ///
    /// ```text
    /// [ R^½      0     ]       [ T₁₁  T₁₂ ]     T₁₁ᵀT₁₁ = R + BᵀPB,   K_k = T₁₁⁻¹ T₁₂,
    /// [ S B_k   S A_k  ] = Q₁  [  0   T₂₂ ]     T₂₂ᵀT₂₂ = A_kᵀP(A_k − B_kK_k),
    /// [ T₂₂ ; Q^½ C ] = Q₂ S_k                  P_k = CᵀQC + T₂₂ᵀT₂₂,
    /// ```
    ///
    /// `s_k = CᵀQ e(k) + (A_k − B_kK_k)ᵀ s_{k+1}`, then forward `Δu(k) = −K_k δx(k) + (R + B_kᵀP_{k+1}B_k)⁻¹B_kᵀ s_{k+1}`.
    /// `P` is never formed, so it stays symmetric and positive semi-definite to rounding, and `R + BᵀPB` is
    /// never factored from a difference: the step holds for `R` many decades below `BᵀPB` (where the
    /// plain sweep `P_k = AᵀP(A − BK)` loses definiteness), tending to [`TrialModel::invert`]'s `G⁻¹ e` as
    /// `R → 0`.
    ///
    /// # Errors
    /// [`CoreError::State`] when `R + BᵀPB` is singular to working precision (a weight of zero on an input
    /// the model cannot move) or the step is not finite.
    pub fn norm_optimal(&self, q: &[f64], r: &[f64], e: &[f64]) -> Result<Vec<f64>, CoreError> {
        let (nx, m) = self.dims();
        let (p, n) = (self.p, self.samples());
        // S_N = [Q^½ C; 0] (padded to n_x rows), s_N = CᵀQ e(N).
        let mut sq = DMatrix::zeros(nx, nx);
        (0..p).for_each(|i| sq[(i, i)] = q[i].sqrt());
        let mut s = DVector::zeros(nx);
        (0..p).for_each(|i| s[i] = q[i] * e[(n - 1) * p + i]);
        let mut stack = DMatrix::zeros(m + nx, m + nx);
        let mut gains = Vec::with_capacity(n);
        for k in (0..n).rev() {
            let (a, b) = (&self.a[k], &self.b[k]);
            stack.fill(0.0);
            (0..m).for_each(|i| stack[(i, i)] = r[i].sqrt());
            stack.view_mut((m, 0), (nx, m)).copy_from(&(&sq * b));
            stack.view_mut((m, m), (nx, nx)).copy_from(&(&sq * a));
            let t = stack.clone().qr().r();
            let t11 = t.view((0, 0), (m, m)).clone_owned();
            let singular = || CoreError::State(format!("norm-optimal ILC: R + BᵀPB is singular at sample {k}"));
            if (0..m).any(|i| !(t11[(i, i)].abs() > 0.0 && t11[(i, i)].is_finite())) {
                return Err(singular());
            }
            let gain = t11.solve_upper_triangular(&t.view((0, m), (m, nx)).clone_owned()).ok_or_else(singular)?;
            let bts = b.transpose() * &s;
            let feed = t11
                .tr_solve_upper_triangular(&bts)
                .and_then(|y| t11.solve_upper_triangular(&y))
                .ok_or_else(singular)?;
            if gain.iter().chain(feed.iter()).any(|v| !v.is_finite()) {
                return Err(CoreError::State(format!("norm-optimal ILC: the step is not finite at sample {k}")));
            }
            let closed = a - b * &gain;
            let mut next_s = closed.transpose() * &s;
            // The stage cost on δx(k) (its output e(k)) exists for k ≥ 1.
            if k >= 1 {
                (0..p).for_each(|i| next_s[i] += q[i] * e[(k - 1) * p + i]);
                let mut tall = DMatrix::zeros(nx + p, nx);
                tall.view_mut((0, 0), (nx, nx)).copy_from(&t.view((m, m), (nx, nx)));
                (0..p).for_each(|i| tall[(nx + i, i)] = q[i].sqrt());
                sq = tall.qr().r();
            }
            gains.push((gain, feed));
            s = next_s;
        }
        gains.reverse();
        let mut x = DVector::zeros(nx);
        let mut du = vec![0.0; n * m];
        for (k, (gain, feed)) in gains.iter().enumerate() {
            let u = feed - gain * &x;
            du[k * m..(k + 1) * m].copy_from_slice(u.as_slice());
            x = &self.a[k] * &x + &self.b[k] * u;
        }
        Ok(du)
    }

    /// `G⁻¹ e` by forward substitution: `Δu(k) = (C B_k)⁻¹ (e(k+1) − C A_k δx(k))` (needs `p = m` and each
    /// `C B_k` invertible: an input moves every output within one period); `None` otherwise.
    pub fn invert(&self, e: &[f64]) -> Option<Vec<f64>> {
        let (nx, m) = self.dims();
        let p = self.p;
        if p != m {
            return None;
        }
        let mut x = DVector::zeros(nx);
        let mut du = vec![0.0; self.samples() * m];
        for k in 0..self.samples() {
            let free = &self.a[k] * &x;
            let cb = self.b[k].rows(0, p).clone_owned();
            let rhs = DVector::from_iterator(p, (0..p).map(|i| e[k * p + i] - free[i]));
            let u = cb.lu().solve(&rhs).filter(|u| u.iter().all(|v| v.is_finite()))?;
            du[k * m..(k + 1) * m].copy_from_slice(u.as_slice());
            x = free + &self.b[k] * u;
        }
        Some(du)
    }

    /// `σ_max(G)²` by power iteration on `GᵀG` (at most `iterations`, from a constant start; stops when it
    /// changes by less than 1e-6 relatively).
    pub fn gain_squared(&self, iterations: usize) -> f64 {
        let (_, m) = self.dims();
        let mut v = vec![1.0; self.samples() * m];
        let mut est = 0.0;
        for _ in 0..iterations {
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                return est;
            }
            v.iter_mut().for_each(|x| *x /= norm);
            let w = self.adjoint(&self.apply(&v));
            let next = v.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>();
            v = w;
            if (next - est).abs() <= 1e-6 * next.abs() {
                return next;
            }
            est = next;
        }
        est
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A varying damped oscillator (`n_x = 2`, `m = p = 1`) over `n` samples, and its dense `G`.
    fn model(n: usize) -> (TrialModel, DMatrix<f64>) {
        let a: Vec<DMatrix<f64>> =
            (0..n).map(|k| DMatrix::from_row_slice(2, 2, &[1.0, 0.1, -0.3 - 0.02 * k as f64, 0.9])).collect();
        let b: Vec<DMatrix<f64>> =
            (0..n).map(|k| DMatrix::from_row_slice(2, 1, &[0.005, 0.1 + 0.01 * k as f64])).collect();
        // G[k][j] = C A_k ⋯ A_{j+1} B_j for output k+1 after input j ≤ k (C = [1 0]).
        let mut g = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut x = b[j].clone();
            g[(j, j)] = x[(0, 0)];
            for k in j + 1..n {
                x = &a[k] * x;
                g[(k, j)] = x[(0, 0)];
            }
        }
        (TrialModel::new(a, b, 1), g)
    }

    #[test]
    fn the_sweeps_are_the_dense_lifted_matrix() {
        let n = 7;
        let (m, g) = model(n);
        let v: Vec<f64> = (0..n).map(|k| (k as f64 * 0.7).sin()).collect();
        let dense = &g * DVector::from_column_slice(&v);
        assert!(m.apply(&v).iter().zip(dense.iter()).all(|(a, b)| (a - b).abs() < 1e-14));
        let dense_t = g.transpose() * DVector::from_column_slice(&v);
        assert!(m.adjoint(&v).iter().zip(dense_t.iter()).all(|(a, b)| (a - b).abs() < 1e-14));
        let inv = m.invert(&v).unwrap();
        let back = &g * DVector::from_column_slice(&inv);
        assert!(back.iter().zip(&v).all(|(a, b)| (a - b).abs() < 1e-9), "{back} vs {v:?}");
        let sv = g.singular_values().max();
        assert!((m.gain_squared(200) / (sv * sv) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn the_riccati_sweep_solves_the_norm_optimal_normal_equations() {
        // (GᵀQG + R) Δu = GᵀQ e with the dense G, for a weight that inverts almost fully and one that damps.
        let n = 9;
        let (m, g) = model(n);
        let e: Vec<f64> = (0..n).map(|k| 0.01 * (1.0 + k as f64).ln()).collect();
        for (q, r) in [(1.0, 1e-6), (3.0, 0.2)] {
            let du = m.norm_optimal(&[q], &[r], &e).unwrap();
            let lhs = (g.transpose() * &g * q + DMatrix::identity(n, n) * r) * DVector::from_column_slice(&du);
            let rhs = g.transpose() * DVector::from_column_slice(&e) * q;
            assert!((&lhs - &rhs).amax() < 1e-12 * (1.0 + rhs.amax()), "q {q}, r {r}: {lhs} vs {rhs}");
        }
    }

    /// `Δu = argmin |e − G Δu|²_Q + |Δu|²_R` by an SVD of the stacked `[Q^½ G; R^½ I]`: the dense reference that
    /// stays accurate where the normal equations `(GᵀQG + R)` are too ill-conditioned to form.
    fn dense_norm_optimal(g: &DMatrix<f64>, q: f64, r: f64, e: &[f64]) -> DVector<f64> {
        let n = g.ncols();
        let mut stacked = DMatrix::zeros(2 * n, n);
        stacked.view_mut((0, 0), (n, n)).copy_from(&(g * q.sqrt()));
        for i in 0..n {
            stacked[(n + i, i)] = r.sqrt();
        }
        let mut rhs = DVector::zeros(2 * n);
        rhs.rows_mut(0, n).copy_from(&(DVector::from_column_slice(e) * q.sqrt()));
        stacked.svd(true, true).solve(&rhs, 0.0).unwrap()
    }

    #[test]
    fn the_square_root_sweep_holds_at_any_weight_and_tends_to_the_inverse() {
        // R from σ_max(G)² (which damps every mode) down to 1e-8 σ_min(G)² (which inverts every one): the dense
        // solution throughout, and G⁻¹e as R → 0.
        let n = 12;
        let (m, g) = model(n);
        let e: Vec<f64> = (0..n).map(|k| 0.01 * (0.2 * k as f64).sin()).collect();
        let inverse = DVector::from_column_slice(&m.invert(&e).unwrap());
        let sv = g.singular_values();
        let (top, bottom) = (sv.max().powi(2), sv.min().powi(2));
        let (mut r, mut last) = (top, f64::INFINITY);
        while r >= 1e-8 * bottom {
            let du = DVector::from_column_slice(&m.norm_optimal(&[1.0], &[r], &e).unwrap());
            let dense = dense_norm_optimal(&g, 1.0, r, &e);
            assert!((&du - &dense).amax() <= 1e-7 * dense.amax(), "r {r:e}: {du} vs {dense}");
            let to_inverse = (&du - &inverse).amax() / inverse.amax();
            assert!(to_inverse <= last + 1e-6, "r {r:e}: {to_inverse:e} after {last:e}");
            (r, last) = (r / 10.0, to_inverse);
        }
        assert!(last < 1e-6, "R → 0 gives G⁻¹e: {last:e}");
    }
}
