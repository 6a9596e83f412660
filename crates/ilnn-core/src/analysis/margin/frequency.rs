//! The frequency grids the margin is swept over, and the sweep for the supremum of a spectral radius.

use nalgebra::{Complex, DMatrix};

use crate::bounded::spectral_radius_complex;

/// `grid` uniform frequencies in `(0, π]` and 63 logarithmic ones near 0.
pub(super) fn frequency_grid(grid: usize) -> impl Iterator<Item = f64> {
    (1..=grid)
        .map(move |j| std::f64::consts::PI * j as f64 / grid as f64)
        .chain((1..64).map(move |j| std::f64::consts::PI / grid as f64 * 10f64.powf(-3.0 * j as f64 / 64.0)))
}

/// The frequencies of [`frequency_grid`] from Nyquist down (where the supremum usually is), for sweeps that
/// stop at the first value above a bound.
pub(super) fn frequency_grid_down(grid: usize) -> impl Iterator<Item = f64> {
    (1..=grid)
        .rev()
        .map(move |j| std::f64::consts::PI * j as f64 / grid as f64)
        .chain((1..64).map(move |j| std::f64::consts::PI / grid as f64 * 10f64.powf(-3.0 * j as f64 / 64.0)))
}

/// `(sup ρ(Q), θ/π of it)` over the frequencies `thetas`, or the first `ρ(Q)` above `stop_above` with its
/// frequency; `fill` writes `Q(z)` (`n × n`) at `z = e^{jθ}`, or returns false to skip a frequency (a
/// singular system). `None` when an eigenvalue computation fails.
pub(super) fn worst_over(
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
pub(super) fn sweep(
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
