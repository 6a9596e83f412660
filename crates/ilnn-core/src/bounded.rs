//! Bounded numerical routines: every iterative decomposition applied to matrices derived from a user's model
//! or settings has an iteration limit and a defined fallback, so no input can make a computation loop.
//!
//! nalgebra's `schur()`, `complex_eigenvalues()` and `svd()` iterate until convergence without a limit
//! (`max_niter = 0`); on some matrices (seen on 7-joint arms) the Francis iteration never converges. The
//! routines here call the `try_new(.., eps, max_niter)` forms and fall back to a direct bound:
//!
//! - [`spectral_radius`]: the largest `|λ|` from a bounded Schur form; if that does not converge, the
//!   Gelfand bound `ρ(A) ≤ ‖A^{2^p}‖^{1/2^p}` after `p` = [`GELFAND_SQUARINGS`] squarings (scaled at every
//!   step, so it neither overflows nor underflows). It is an upper bound that tightens with `p`, never an
//!   underestimate, which is the safe side for a stability margin.
//! - [`svd`]: a bounded SVD, `None` when it does not converge.

use nalgebra::{Complex, ComplexField, DMatrix, SVD, Schur};

/// Francis-QR sweeps allowed per row of the matrix (LAPACK allows 30; the extra room costs nothing when
/// the iteration converges, as it does on all but pathological inputs).
pub const SWEEPS_PER_ROW: usize = 60;

/// Squarings of the Gelfand fallback: the exponent `1/2^p` with `p = 40` makes a constant factor `C` in
/// `‖A^k‖ ≤ C ρ^k` contribute `C^{1e-12}`.
pub const GELFAND_SQUARINGS: u32 = 40;

/// Relative Gershgorin radius below which [`eigenvalues`] takes a matrix's diagonal as its eigenvalues.
pub const NEARLY_DIAGONAL: f64 = 1e-12;

/// The spectral radius `max |λ_i(A)|` of a square matrix (real or complex), with a bounded iteration.
///
/// Returns `None` when `a` has a non-finite entry. Otherwise the Schur form's eigenvalues, or, when the
/// bounded Schur iteration fails, the Gelfand upper bound (see the module documentation).
///
/// ```
/// use ilnn_core::bounded::spectral_radius;
/// use nalgebra::DMatrix;
/// // A rotation by 90° scaled by 2: eigenvalues ±2i.
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
/// assert!((spectral_radius(&a).unwrap() - 2.0).abs() < 1e-12);
/// ```
pub fn spectral_radius(a: &DMatrix<f64>) -> Option<f64> {
    radius_with(a, |s| s.complex_eigenvalues().iter().map(|c| c.norm()).fold(0.0, f64::max))
}

/// The eigenvalues of a real square matrix from a bounded Schur form (the diagonal of a triangular one);
/// `None` when an entry is not finite or the iteration does not converge (callers fall back to a computation
/// that does not need them).
///
/// ```
/// use ilnn_core::bounded::eigenvalues;
/// use nalgebra::DMatrix;
/// let mut ev = eigenvalues(&DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0])).unwrap();
/// ev.sort_by(|a, b| a.re.total_cmp(&b.re));
/// assert!((ev[0].re - 1.0).abs() < 1e-12 && (ev[1].re - 3.0).abs() < 1e-12);
/// assert_eq!(eigenvalues(&DMatrix::from_diagonal_element(7, 7, 0.002)).unwrap().len(), 7);
/// ```
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    if n != a.ncols() || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    // A triangular matrix has its eigenvalues on the diagonal, and so, to within its Gershgorin radii, has a
    // nearly diagonal one (the loop matrix `T G Ĝ⁺ ≈ T·I` of an exact nominal, on which nalgebra's bounded
    // Schur iteration does not converge): within [`NEARLY_DIAGONAL`] of the largest diagonal entry.
    let lower = (0..n).all(|r| (r + 1..n).all(|c| a[(r, c)] == 0.0));
    let upper = (0..n).all(|r| (0..r).all(|c| a[(r, c)] == 0.0));
    let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
    let radius = (0..n).map(|r| (0..n).filter(|c| *c != r).map(|c| a[(r, c)].abs()).sum::<f64>()).fold(0.0, f64::max);
    if lower || upper || radius <= NEARLY_DIAGONAL * scale {
        return Some((0..n).map(|i| Complex::new(a[(i, i)], 0.0)).collect());
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, SWEEPS_PER_ROW * n + 100)?;
    let ev: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    ev.iter().all(|c| c.re.is_finite() && c.im.is_finite()).then_some(ev)
}

/// [`spectral_radius`] of a complex matrix (its Schur form is triangular: the eigenvalues are its diagonal).
pub fn spectral_radius_complex(a: &DMatrix<Complex<f64>>) -> Option<f64> {
    radius_with(a, |s| s.eigenvalues().map_or(f64::NAN, |ev| ev.iter().map(|c| c.norm()).fold(0.0, f64::max)))
}

/// The bounded Schur form's radius by `from_schur`, else the Gelfand bound.
fn radius_with<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    from_schur: impl Fn(&Schur<T, nalgebra::Dyn>) -> f64,
) -> Option<f64> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "spectral radius of a non-square matrix");
    if n == 0 {
        return Some(0.0);
    }
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let max_niter = SWEEPS_PER_ROW * n + 100;
    if let Some(schur) = Schur::try_new(a.clone(), f64::EPSILON, max_niter) {
        let rho = from_schur(&schur);
        if rho.is_finite() {
            return Some(rho);
        }
    }
    Some(gelfand_bound(a))
}

/// `‖A^{2^p}‖_F^{1/2^p}` by repeated squaring with rescaling: an upper bound of the spectral radius.
fn gelfand_bound<T: ComplexField<RealField = f64> + Copy>(a: &DMatrix<T>) -> f64 {
    // Keep B = A^{2^j} / s_j with log s_j tracked: ‖A^{2^j}‖ = ‖B‖ · s_j.
    let mut b = a.clone();
    let mut log_scale = 0.0f64;
    for j in 0..GELFAND_SQUARINGS {
        let norm = b.norm();
        if norm == 0.0 {
            return 0.0;
        }
        b /= T::from_real(norm);
        log_scale += norm.ln() / 2f64.powi(j as i32);
        b = &b * &b;
    }
    let norm = b.norm();
    if norm == 0.0 {
        return 0.0;
    }
    (log_scale + norm.ln() / 2f64.powi(GELFAND_SQUARINGS as i32)).exp()
}

/// A bounded SVD (`u` and `v` computed); `None` when an entry is not finite or the iteration does not
/// converge within `SWEEPS_PER_ROW · min(rows, cols) + 100` sweeps.
pub fn svd(g: &DMatrix<f64>) -> Option<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    if g.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let max_niter = SWEEPS_PER_ROW * g.nrows().min(g.ncols()) + 100;
    SVD::try_new(g.clone(), true, true, f64::EPSILON, max_niter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schur_radius_matches_known_eigenvalues() {
        // Upper triangular: eigenvalues on the diagonal.
        let a = DMatrix::from_row_slice(3, 3, &[0.5, 3.0, -1.0, 0.0, -1.5, 2.0, 0.0, 0.0, 0.25]);
        assert!((spectral_radius(&a).unwrap() - 1.5).abs() < 1e-12);
        // A complex matrix diag(1 + i, 0.2) rotated by a unitary similarity keeps |λ| = √2.
        let d = DMatrix::from_diagonal(&nalgebra::dvector![Complex::new(1.0, 1.0), Complex::new(0.2, 0.0)]);
        let (c, s) = (0.6, 0.8);
        let u = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]).map(|v| Complex::new(v, 0.0));
        let m = &u * d * u.adjoint();
        assert!((spectral_radius_complex(&m).unwrap() - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn gelfand_bound_is_an_upper_bound_close_to_the_radius() {
        // A non-normal matrix (a Jordan-like block): ‖A‖ = 100 ≫ ρ = 0.9.
        let a = DMatrix::from_row_slice(2, 2, &[0.9, 100.0, 0.0, 0.9]);
        let g = gelfand_bound(&a);
        assert!((0.9 - 1e-12..0.9 * 1.0001).contains(&g), "{g}");
        assert_eq!(gelfand_bound(&DMatrix::<f64>::zeros(3, 3)), 0.0);
        // Nilpotent: the bound collapses to 0.
        let n = DMatrix::from_row_slice(2, 2, &[0.0, 5.0, 0.0, 0.0]);
        assert_eq!(gelfand_bound(&n), 0.0);
    }

    #[test]
    fn non_finite_input_is_refused_not_iterated() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, 0.0, 1.0]);
        assert_eq!(spectral_radius(&a), None);
        assert!(svd(&a).is_none());
    }
}
