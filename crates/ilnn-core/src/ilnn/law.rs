//! The least-norm control law, paper eq. (5):
//!
//! ```text
//! u(k,i) = Ĝ_k(x)⁺ ( x̂̇_d(k,i) − f̂_k(x) + K1 e + K2 e )
//! ```
//!
//! `Ĝ⁺` is the Moore–Penrose pseudo-inverse: for `m > n` (more inputs than tracked coordinates) `Ĝ⁺ v` is the
//! input of least norm among all `u` with `Ĝ u = v`; for `n > m` it is the least-squares solution. It is
//! computed in two ways:
//! - [`pseudo_inverse`]: nalgebra's SVD, singular values below `threshold · σ_max` treated as zero; used where
//!   `Ĝ_k` is constant within a trial (state-independent basis) and cached per sample;
//! - [`DampedSolver`]: the damped form `Ĝᵀ(ĜĜᵀ + λ²I)⁻¹ v` (or `(ĜᵀĜ + λ²I)⁻¹Ĝᵀ v` when `n > m`) through
//!   nalgebra's Cholesky on preallocated storage, for state-dependent bases: it allocates nothing.
//!
//! The projection that keeps `Ĝ` solvable is [`clamp_singular_values`]: `Ĝ = U Σ Vᵀ → U clamp(Σ) Vᵀ`.

use nalgebra::{DMatrix, DVector};

use crate::error::ConfigError;

/// `K2` of eq. (5): fixed, or from eq. (11).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum K2Mode {
    /// A fixed gain `K2 ≥ 0` (1/s).
    Fixed {
        /// The gain.
        value: f64,
    },
    /// Eq. (11): `K2 = ‖E‖ / (ε_min − ‖E‖ ε_max) · ‖u'‖`, `u' = x̂̇_d − f̂ + K1 e`, capped at `cap`. Needs
    /// `‖E‖ < ε_min / ε_max`; when that premise fails, `cap` is used and the trial log says so.
    Eq11 {
        /// `‖E‖`: bound on the relative error of `Ĝ` (dimensionless).
        relative_error: f64,
        /// Largest `K2` ever used (1/s).
        cap: f64,
    },
}

impl Default for K2Mode {
    fn default() -> Self {
        K2Mode::Fixed { value: 0.0 }
    }
}

impl K2Mode {
    /// Validate.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            K2Mode::Fixed { value } if !(value.is_finite() && *value >= 0.0) => {
                Err(ConfigError::new("controller.k2.value", "must be a finite number ≥ 0"))
            }
            K2Mode::Eq11 { relative_error, cap } => {
                if !(relative_error.is_finite() && *relative_error >= 0.0) {
                    return Err(ConfigError::new("controller.k2.relative_error", "must be a finite number ≥ 0"));
                }
                if !(cap.is_finite() && *cap >= 0.0) {
                    return Err(ConfigError::new("controller.k2.cap", "must be a finite number ≥ 0"));
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// The `K2` to use, and whether eq. (11)'s premise `‖E‖ < ε_min/ε_max` held.
    ///
    /// `u_prime_norm` is `‖u'‖`; `eps_min`, `eps_max` are the smallest and largest deadzone widths.
    #[inline]
    pub fn gain(&self, u_prime_norm: f64, eps_min: f64, eps_max: f64) -> (f64, bool) {
        match *self {
            K2Mode::Fixed { value } => (value, true),
            K2Mode::Eq11 { relative_error: e, cap } => {
                let denom = eps_min - e * eps_max;
                if denom > 0.0 { ((e / denom * u_prime_norm).min(cap), true) } else { (cap, false) }
            }
        }
    }
}

/// Moore–Penrose pseudo-inverse by SVD; singular values `≤ threshold · σ_max` count as zero.
///
/// The SVD is bounded ([`crate::bounded::svd`]); should it not converge (or `g` hold a non-finite entry), the
/// fallback is the damped least-norm form `Ĝᵀ(ĜĜᵀ + λ²I)⁻¹` (`n ≤ m`) or `(ĜᵀĜ + λ²I)⁻¹Ĝᵀ` with
/// `λ = threshold · ‖Ĝ‖_F`, a direct solve, and zero when even that fails.
pub fn pseudo_inverse(g: &DMatrix<f64>, threshold: f64) -> DMatrix<f64> {
    let zero = || DMatrix::zeros(g.ncols(), g.nrows());
    let Some(svd) = crate::bounded::svd(g) else {
        if g.iter().any(|v| !v.is_finite()) {
            return zero();
        }
        let l2 = (threshold * g.norm()).powi(2).max(f64::MIN_POSITIVE);
        let gt = g.transpose();
        return if g.nrows() <= g.ncols() {
            (g * &gt + DMatrix::identity(g.nrows(), g.nrows()) * l2).try_inverse().map_or_else(zero, |i| gt * i)
        } else {
            (&gt * g + DMatrix::identity(g.ncols(), g.ncols()) * l2).try_inverse().map_or_else(zero, |i| i * gt)
        };
    };
    let smax = svd.singular_values.max();
    let eps = (threshold * smax).max(f64::MIN_POSITIVE);
    svd.pseudo_inverse(eps).unwrap_or_else(|_| zero())
}

/// Clamp the singular values of `g` into `[lo, hi]` in place; rows listed as structural zeros stay zero.
/// Returns whether any value was changed. When the bounded SVD does not converge, `g` is left as it is
/// (and `false` returned): the projection is skipped for that update rather than iterated without end.
pub fn clamp_singular_values(g: &mut DMatrix<f64>, lo: f64, hi: f64, zero_rows: &[bool]) -> bool {
    let Some(mut svd) = crate::bounded::svd(g) else { return false };
    let mut changed = false;
    for s in svd.singular_values.iter_mut() {
        let c = s.clamp(lo, hi);
        if c != *s {
            *s = c;
            changed = true;
        }
    }
    if changed && let Ok(m) = svd.recompose() {
        *g = m;
        for (r, &z) in zero_rows.iter().enumerate() {
            if z {
                g.row_mut(r).fill(0.0);
            }
        }
    }
    changed
}

/// `S (Ĝ S)⁺` (`m × n`) for `S = diag(scale)` (`scale` empty: `Ĝ⁺`): among the inputs with `Ĝ u = v` the one of
/// least `Σ u_j² / s_j²` (`controller.input_weight`, `w = s²`), with [`pseudo_inverse`]'s threshold.
///
/// ```
/// use ilnn_core::ilnn::law::weighted_pseudo_inverse;
/// use ilnn_core::nalgebra::DMatrix;
/// let g = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]); // one coordinate, two equal inputs
/// let even = weighted_pseudo_inverse(&g, &[], 1e-12);
/// assert!((even[(0, 0)] - 0.5).abs() < 1e-12 && (even[(1, 0)] - 0.5).abs() < 1e-12);
/// let heavy_first = weighted_pseudo_inverse(&g, &[3.0, 1.0], 1e-12); // w = [9, 1]: u ∝ w
/// assert!((heavy_first[(0, 0)] - 0.9).abs() < 1e-12 && (heavy_first[(1, 0)] - 0.1).abs() < 1e-12);
/// ```
pub fn weighted_pseudo_inverse(g: &DMatrix<f64>, scale: &[f64], threshold: f64) -> DMatrix<f64> {
    if scale.is_empty() {
        return pseudo_inverse(g, threshold);
    }
    let s = DMatrix::from_diagonal(&DVector::from_column_slice(scale));
    &s * pseudo_inverse(&(g * &s), threshold)
}

/// Damped least-norm solver with preallocated storage: `u = Ĝᵀ(ĜĜᵀ + λ²I)⁻¹ v` when `m ≥ n`,
/// `u = (ĜᵀĜ + λ²I)⁻¹Ĝᵀ v` when `n > m`. Both tend to `Ĝ⁺ v` as `λ → 0`.
#[derive(Debug, Clone)]
pub struct DampedSolver {
    n: usize,
    m: usize,
    lambda2: f64,
    gram: Option<DMatrix<f64>>,
    rhs: DVector<f64>,
}

impl DampedSolver {
    /// For `Ĝ` of shape `n × m` and damping `λ`.
    pub fn new(n: usize, m: usize, lambda: f64) -> Self {
        let k = n.min(m);
        Self { n, m, lambda2: lambda * lambda, gram: Some(DMatrix::zeros(k, k)), rhs: DVector::zeros(k) }
    }

    /// Solve for `u` given `Ĝ` (row-major `n × m`) and `v` (length `n`). Allocation-free unless the Gram
    /// matrix is not positive definite (non-finite input), in which case `u` is set to NaN.
    pub fn solve(&mut self, g: &[f64], v: &[f64], u: &mut [f64]) {
        let (n, m) = (self.n, self.m);
        let mut gram = self.gram.take().unwrap_or_else(|| DMatrix::zeros(n.min(m), n.min(m)));
        let wide = m >= n;
        let k = n.min(m);
        for a in 0..k {
            for b in 0..=a {
                let mut s = 0.0;
                if wide {
                    for c in 0..m {
                        s += g[a * m + c] * g[b * m + c];
                    }
                } else {
                    for r in 0..n {
                        s += g[r * m + a] * g[r * m + b];
                    }
                }
                if a == b {
                    s += self.lambda2;
                }
                gram[(a, b)] = s;
                gram[(b, a)] = s;
            }
            self.rhs[a] = if wide { v[a] } else { (0..n).map(|r| g[r * m + a] * v[r]).sum() };
        }
        match nalgebra::linalg::Cholesky::new(gram) {
            Some(ch) => {
                ch.solve_mut(&mut self.rhs);
                if wide {
                    for (c, uc) in u.iter_mut().enumerate() {
                        *uc = (0..n).map(|r| g[r * m + c] * self.rhs[r]).sum();
                    }
                } else {
                    u.copy_from_slice(self.rhs.as_slice());
                }
                self.gram = Some(ch.unpack_dirty());
            }
            None => u.fill(f64::NAN),
        }
    }
}

/// `u = S (Ĝ S)⁺ v` by the damped solver (`S = diag(scale)`, empty: `u = Ĝ⁺ v`), with `scratch` (`n × m`) for
/// `Ĝ S`; allocation-free.
pub fn damped_weighted(
    damped: &mut DampedSolver,
    g: &[f64],
    scale: &[f64],
    scratch: &mut [f64],
    v: &[f64],
    u: &mut [f64],
) {
    if scale.is_empty() {
        damped.solve(g, v, u);
        return;
    }
    let m = scale.len();
    for (i, (s, g)) in scratch.iter_mut().zip(g).enumerate() {
        *s = g * scale[i % m];
    }
    damped.solve(scratch, v, u);
    u.iter_mut().zip(scale).for_each(|(u, s)| *u *= s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_norm_for_more_inputs_than_states() {
        // One tracked coordinate, three inputs: Ĝ = [1 2 2]; least-norm u for Ĝu = 9 is Ĝᵀ 9/‖Ĝ‖² = [1 2 2].
        let g = DMatrix::from_row_slice(1, 3, &[1.0, 2.0, 2.0]);
        let pinv = pseudo_inverse(&g, 1e-12);
        let u = &pinv * DVector::from_element(1, 9.0);
        for (a, b) in u.iter().zip([1.0, 2.0, 2.0]) {
            assert!((a - b).abs() < 1e-12);
        }
        // Any other solution u + z with Ĝz = 0 has a larger norm.
        let z = DVector::from_row_slice(&[2.0, -1.0, 0.0]);
        assert!((&g * &z)[0].abs() < 1e-15);
        assert!((&u + 0.1 * &z).norm() > u.norm());
        // The damped solver agrees.
        let mut d = DampedSolver::new(1, 3, 1e-9);
        let mut ud = [0.0; 3];
        d.solve(&[1.0, 2.0, 2.0], &[9.0], &mut ud);
        for (a, b) in ud.iter().zip([1.0, 2.0, 2.0]) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn structural_zero_rows_drop_out() {
        // Ĝ = [0; B] (literal arm): Ĝ⁺ = [0, B⁻¹].
        let g = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 4.0]);
        let p = pseudo_inverse(&g, 1e-12);
        let binv = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 4.0]).try_inverse().unwrap();
        assert!((p.columns(0, 2).norm()) < 1e-15);
        assert!((p.columns(2, 2) - &binv).norm() < 1e-12);
        let mut d = DampedSolver::new(4, 2, 1e-9);
        let mut u = [0.0; 2];
        let v = [5.0, -3.0, 1.0, 2.0];
        d.solve(g.transpose().as_slice(), &v, &mut u); // row-major Ĝ is the column-major Ĝᵀ
        let want = &binv * DVector::from_row_slice(&[1.0, 2.0]);
        assert!((u[0] - want[0]).abs() < 1e-9 && (u[1] - want[1]).abs() < 1e-9);
    }

    #[test]
    fn clamp_keeps_zero_rows_and_bounds() {
        let mut g = DMatrix::from_row_slice(3, 2, &[0.0, 0.0, 100.0, 0.0, 0.0, 1e-6]);
        assert!(clamp_singular_values(&mut g, 0.01, 10.0, &[true, false, false]));
        let s = g.clone().svd(false, false).singular_values;
        assert!((s.max() - 10.0).abs() < 1e-9 && (s.min() - 0.01).abs() < 1e-9);
        assert_eq!(g.row(0).norm(), 0.0);
        let mut h = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
        assert!(!clamp_singular_values(&mut h, 0.5, 3.0, &[false, false]));
    }

    #[test]
    fn eq11_gain_and_premise() {
        let k2 = K2Mode::Eq11 { relative_error: 0.5, cap: 100.0 };
        // ‖E‖/(ε_min − ‖E‖ ε_max) ‖u'‖ = 0.5/(1 − 0.5) · 3 = 3.
        assert_eq!(k2.gain(3.0, 1.0, 1.0), (3.0, true));
        assert_eq!(k2.gain(1e6, 1.0, 1.0), (100.0, true));
        // ε_min/ε_max = 0.25 < ‖E‖: the premise fails, the cap is used and flagged.
        assert_eq!(k2.gain(3.0, 1.0, 4.0), (100.0, false));
    }
}
