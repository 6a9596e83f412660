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
//! (`(GᵀQG + R)⁻¹ GᵀQ e` by a Riccati sweep) and [`TrialModel::invert`] (`G⁻¹ e` by forward substitution)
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
    /// `min Σ_k |e(k+1) − C δx(k+1)|²_Q + |Δu(k)|²_R`, `δx(0) = 0`: backward
    /// `K_k = (R + B_kᵀP_{k+1}B_k)⁻¹B_kᵀP_{k+1}A_k`, `P_k = CᵀQC + A_kᵀP_{k+1}(A_k − B_kK_k)`,
    /// `s_k = CᵀQ e(k) + (A_k − B_kK_k)ᵀ s_{k+1}`, then forward `Δu(k) = −K_k δx(k) + (R + B_kᵀP_{k+1}B_k)⁻¹B_kᵀ s_{k+1}`.
    ///
    /// # Errors
    /// [`CoreError::State`] when `R + BᵀPB` is not positive definite (a weight of zero on an input the
    /// model cannot move).
    pub fn norm_optimal(&self, q: &[f64], r: &[f64], e: &[f64]) -> Result<Vec<f64>, CoreError> {
        let (nx, m) = self.dims();
        let (p, n) = (self.p, self.samples());
        let qc = |s: &mut DMatrix<f64>| (0..p).for_each(|i| s[(i, i)] += q[i]);
        let mut big_p = DMatrix::zeros(nx, nx);
        qc(&mut big_p);
        let mut s = DVector::zeros(nx);
        (0..p).for_each(|i| s[i] = q[i] * e[(n - 1) * p + i]);
        let r_mat = DMatrix::from_diagonal(&DVector::from_column_slice(r));
        let mut gains = Vec::with_capacity(n);
        for k in (0..n).rev() {
            let (a, b) = (&self.a[k], &self.b[k]);
            let h = &r_mat + b.transpose() * &big_p * b;
            let chol = h.cholesky().ok_or_else(|| {
                CoreError::State(format!("norm-optimal ILC: R + BᵀPB is not positive definite at sample {k}"))
            })?;
            let gain = chol.solve(&(b.transpose() * &big_p * a));
            let feed = chol.solve(&(b.transpose() * &s));
            let closed = a - b * &gain;
            // The stage cost on δx(k) (its output e(k)) exists for k ≥ 1.
            let mut next_p = a.transpose() * &big_p * &closed;
            let mut next_s = closed.transpose() * &s;
            if k >= 1 {
                qc(&mut next_p);
                (0..p).for_each(|i| next_s[i] += q[i] * e[(k - 1) * p + i]);
            }
            gains.push((gain, feed));
            (big_p, s) = (next_p, next_s);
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
}
