//! What validated ILNN settings imply for a plant and a reference, before anything runs: the error floor
//! `ε/Λ`, a projection band around the nominal, and the checks against the reference and the plant's state
//! size. The sample-rate margin of the same settings is analysis ([`crate::analysis::ilnn_margin`]).

use nalgebra::DMatrix;

use crate::error::{ConfigError, CoreError};
use crate::ilnn::{IlnnSettings, g_direction};
use crate::problem::reference::Reference;

/// How far (a factor) the singular values of `Ĝ` may move from the nominal's before the projection clamps
/// them, for a band derived from the nominal ([`IlnnSettings::band_around_nominal`]).
pub const SV_BAND_FACTOR: f64 = 100.0;

impl IlnnSettings {
    /// `‖φ_0(x_d(0))‖²`, the basis' weight in the `f̂` law's gain.
    pub fn basis_norm2(&self, reference: &Reference) -> Result<f64, CoreError> {
        let basis = self.config.basis.build(2 * self.tracked)?;
        let mut xr = vec![0.0; 2 * self.tracked];
        let mut phi = vec![0.0; basis.len()];
        reference.state_at(0, &mut xr);
        basis.eval(&xr, &xr, &mut phi);
        Ok(phi.iter().map(|p| p * p).sum())
    }

    /// The projection band `[σ_min/f, σ_max·f]` around the nominal's nonzero singular values: what
    /// `sv_band` defaults to for a plant's own nominal (`f` = [`SV_BAND_FACTOR`]), so that the projection
    /// never alters the nominal itself, whatever the arm's inertia. `None` when the SVD does not converge.
    pub fn band_around_nominal(&self) -> Option<[f64; 2]> {
        let g = DMatrix::from_row_slice(self.n, self.m, &self.g0);
        let sv = crate::bounded::svd(&g)?.singular_values;
        let hi = sv.max();
        let lo = sv.iter().copied().filter(|s| *s > hi * 1e-12).fold(hi, f64::min);
        (hi > 0.0).then(|| [lo / SV_BAND_FACTOR, hi * SV_BAND_FACTOR])
    }

    /// Check the settings against the reference and the plant's state size before anything runs: the basis
    /// must represent `Ĝ_0` at every reference sample (`φ_k(x_d(t_k)) ≠ 0`), and the null-space term needs the
    /// joint state after the tracked state (`state_dim ≥ 2·tracked + 2m`, a task-space plant). The errors name
    /// the key and the sample.
    pub fn check_against(&self, reference: &Reference, state_dim: usize) -> Result<(), CoreError> {
        if self.null_space.is_some() && state_dim < 2 * self.tracked + 2 * self.m {
            return Err(ConfigError::new(
                "controller.null_space",
                format!(
                    "needs the joint state after the tracked state ({} values), the plant gives {state_dim}; it acts \
                     in the null space of a task (`[task]`), remove it for joint-space tracking",
                    2 * self.tracked + 2 * self.m
                ),
            )
            .into());
        }
        let basis = self.config.basis.build(2 * self.tracked)?;
        let (mut xr, mut phi, mut dir) = (vec![0.0; 2 * self.tracked], vec![0.0; basis.len()], vec![0.0; basis.len()]);
        for k in 0..reference.intervals() {
            reference.state_at(k, &mut xr);
            if !g_direction(basis.as_ref(), &xr, &mut phi, &mut dir) {
                return Err(ConfigError::new(
                    "controller.basis",
                    format!("φ_k(x_d) is zero at sample {k}: the basis cannot represent Ĝ_0 there; add a bias function or widen it"),
                )
                .into());
            }
        }
        Ok(())
    }

    /// The deadzone's widths `ε`, one per tracked coordinate of the learning error.
    pub fn deadzone(&self) -> &[f64] {
        &self.eps
    }

    /// The nominal `Ĝ_0` the networks start from, row-major `n × m` (before the projection into `sv_band`).
    pub fn g0(&self) -> &[f64] {
        &self.g0
    }

    /// `S = diag(√w)` of `controller.input_weight` (empty: the identity, the paper's least norm): the law's
    /// step is `u = S (Ĝ S)⁺ v` ([`crate::weighted_pseudo_inverse`]).
    pub fn input_scale(&self) -> &[f64] {
        &self.input_scale
    }

    /// The position error the deadzone lets the learning settle at, rad: `max_j ε_j/Λ_j` (composite; `None`
    /// if some `Λ_j = 0`, where the position error is not learned) or the largest position width `ε_j`
    /// (literal, whose first `tracked` coordinates are the positions).
    pub fn error_floor(&self) -> Option<f64> {
        if self.composite {
            (0..self.tracked)
                .map(|j| (self.lambda[j] > 0.0).then(|| self.eps[j] / self.lambda[j]))
                .try_fold(0.0f64, |a, f| f.map(|f| a.max(f)))
        } else {
            Some(self.eps[..self.tracked].iter().copied().fold(0.0, f64::max))
        }
    }

    /// `(F(0), F(1), F_f(0), F_f(1))` of the kernels of (7) and (9).
    pub fn kernel_values(&self) -> [f64; 4] {
        [self.kernel.f(0), self.kernel.f(1), self.kernel_f.f(0), self.kernel_f.f(1)]
    }
}
