//! The sample-rate margin of validated ILNN settings on a plant: the inputs of the linearised margin
//! (`A = T G Ĝ_0⁺` and the loop gains) and the margin itself, on the hand model or on the plant's own sampled
//! loop about the initial posture.

use nalgebra::DMatrix;

use crate::analysis::margin::{GRID, LoopGains, SampleRateMargin, SampledLoop, loop_margin, sample_rate_margin};
use crate::error::CoreError;
use crate::ilnn::IlnnSettings;
use crate::ilnn::law::{clamp_singular_values, weighted_pseudo_inverse};
use crate::problem::reference::Reference;

impl IlnnSettings {
    /// The linearised sample-rate margin (see [`crate::analysis::margin`]) of the composite loop at sample 0 of
    /// `reference`, for the true input matrix `g_true` (`n` rows of `m`, as the plant gives them) and the
    /// sample period `period` (s), with `Ĝ = Ĝ_0` after its projection into `sv_band` (as a fresh [`crate::Ilnn`]
    /// starts). `None` for the literal formulation, for kernels with decaying modes (where that model does not
    /// apply) and when `g_true` has the wrong shape.
    pub fn sample_rate_margin(
        &self,
        reference: &Reference,
        g_true: &[Vec<f64>],
        period: f64,
    ) -> Result<Option<SampleRateMargin>, CoreError> {
        self.sample_rate_margin_with(reference, g_true, period, 0.5)
    }

    /// [`IlnnSettings::sample_rate_margin`] for a plant whose sampled kinematics have the velocity weight
    /// `velocity_weight` ([`crate::Plant::velocity_weight`]; 1/2 is exact integration).
    pub fn sample_rate_margin_with(
        &self,
        reference: &Reference,
        g_true: &[Vec<f64>],
        period: f64,
        velocity_weight: f64,
    ) -> Result<Option<SampleRateMargin>, CoreError> {
        let (Some(mut gains), Some(a)) = (self.loop_gains(reference)?, self.loop_input(g_true, period)) else {
            return Ok(None);
        };
        gains.velocity_weight = velocity_weight;
        Ok(Some(sample_rate_margin(&a, period, &gains)?))
    }

    /// The sample-rate margin of the composite loop at sample 0 of `reference` on the plant's own sampled
    /// model `x(k+1) = F x(k) + B u(k)` of one control period about the initial posture
    /// ([`crate::analysis::linearise::linearise_period`]; `x = [q; q̇]`, `2n`), closed through `u = Ĝ_0⁺ w` with `Ĝ_0`
    /// projected as a fresh [`crate::Ilnn`] starts ([`crate::analysis::margin::SampledLoop::from_linearisation`]).
    /// `None` where the margin does not apply, or `F`, `B` have the wrong shape.
    pub fn sampled_margin(
        &self,
        reference: &Reference,
        f: DMatrix<f64>,
        b: &DMatrix<f64>,
    ) -> Result<Option<SampleRateMargin>, CoreError> {
        let (n, m) = (self.n, self.m);
        if f.shape() != (2 * n, 2 * n) || b.shape() != (2 * n, m) {
            return Ok(None);
        }
        let (Some(gains), Some(plant)) = (self.loop_gains(reference)?, self.sampled_loop(f, b)) else {
            return Ok(None);
        };
        Ok(Some(loop_margin(&plant, &gains, GRID)?))
    }

    /// The loop of [`IlnnSettings::sampled_margin`]: the plant's `F`, `B` closed through `Ĝ_0⁺`; `None` where
    /// the margin does not apply or the shapes are wrong.
    pub fn sampled_loop(&self, f: DMatrix<f64>, b: &DMatrix<f64>) -> Option<SampledLoop> {
        self.sampled_loop_with_nominal(f, b, &self.g0)
    }

    /// The loop of [`IlnnSettings::sampled_loop`] with the nominal `g0` (row-major `n × m`) in place of the
    /// settings' own: a network whose `Ĝ_0` is taken at another posture (`nominal.along_path`). `None` where
    /// the margin does not apply or the shapes are wrong.
    pub fn sampled_loop_with_nominal(&self, f: DMatrix<f64>, b: &DMatrix<f64>, g0: &[f64]) -> Option<SampledLoop> {
        let (n, m) = (self.n, self.m);
        if f.shape() != (2 * n, 2 * n) || b.shape() != (2 * n, m) {
            return None;
        }
        Some(SampledLoop::from_linearisation(f, b, &self.nominal_pinv(g0)?))
    }

    /// `Ĝ_0⁺` (`m × n`) of the nominal `g0` (row-major `n × m`) projected into `sv_band` as a fresh
    /// [`crate::Ilnn`] starts; `None` when the margin does not apply.
    fn nominal_pinv(&self, g0: &[f64]) -> Option<DMatrix<f64>> {
        let (n, m) = (self.n, self.m);
        if !self.margin_applies() || g0.len() != n * m {
            return None;
        }
        // Ĝ_k(x_d) = Ĝ_0 for every basis (Ŵ_l(init) is built so), then projected as in `Ilnn::new`.
        let mut ghat = DMatrix::from_row_slice(n, m, g0);
        let [lo, hi] = self.config.sv_band;
        clamp_singular_values(&mut ghat, lo, hi, &self.zero_rows);
        Some(weighted_pseudo_inverse(&ghat, &self.input_scale, self.config.pinv_threshold))
    }

    /// Whether the linearised margin applies: the composite formulation with kernels that keep every past
    /// trial (no decaying modes).
    pub fn margin_applies(&self) -> bool {
        self.composite && !self.kernel.decays() && !self.kernel_f.decays()
    }

    /// `A = T G Ĝ_0⁺` of the margin for the true input matrix `g_true` (`n` rows of `m`), with `Ĝ_0` projected
    /// into `sv_band` as a fresh [`crate::Ilnn`] starts; `None` when `g_true` has the wrong shape or the margin does
    /// not apply.
    pub fn loop_input(&self, g_true: &[Vec<f64>], period: f64) -> Option<DMatrix<f64>> {
        self.loop_input_with(g_true, &self.g0, period)
    }

    /// [`IlnnSettings::loop_input`] for a network whose own nominal is `g0` (row-major `n × m`; a nominal
    /// along the path, [`crate::Ilnn::set_nominal_at`]).
    pub fn loop_input_with(&self, g_true: &[Vec<f64>], g0: &[f64], period: f64) -> Option<DMatrix<f64>> {
        let (n, m) = (self.n, self.m);
        if g_true.len() != n || g_true.iter().any(|r| r.len() != m) {
            return None;
        }
        let g = DMatrix::from_fn(n, m, |r, b| g_true[r][b]);
        Some((g * self.nominal_pinv(g0)?) * period)
    }

    /// The loop gains of the margin: `Λ`, `K_p`, `K_d`, and `C_0`, `L` from `Γ`, `Γ_f`, the kernels and
    /// `‖φ_0(x_d(0))‖²`; `None` when the margin does not apply.
    pub fn loop_gains(&self, reference: &Reference) -> Result<Option<LoopGains>, CoreError> {
        if !self.margin_applies() {
            return Ok(None);
        }
        let n = self.n;
        let p2 = self.basis_norm2(reference)?;
        let gains = crate::ilnn::gains::Gains {
            lambda: self.lambda.clone(),
            kp: self.fb[..n].to_vec(),
            kd: self.fb[n..].to_vec(),
            gamma: self.gamma.clone(),
            gamma_f: self.gamma_f.clone(),
        };
        Ok(Some(crate::analysis::auto_gains::loop_gains(&gains, self.kernel_values(), p2, self.config.lead, 0.5)))
    }
}
