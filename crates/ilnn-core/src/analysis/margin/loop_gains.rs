//! The loop gains of the margin, the margin's figures ([`SampleRateMargin`]) and the checks of its inputs.

use nalgebra::DMatrix;

use crate::error::CoreError;

/// Gains of the linearised loop, one value per tracked coordinate (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopGains {
    /// `Λ` (1/s).
    pub lambda: Vec<f64>,
    /// `K_p` (1/s²).
    pub kp: Vec<f64>,
    /// `K_d` (1/s).
    pub kd: Vec<f64>,
    /// `C_0`: the gain of the current trial's term of the learning laws (1/s).
    pub current: Vec<f64>,
    /// `L`: the gain with which one past trial's error enters (1/s per trial).
    pub learning: Vec<f64>,
    /// Lead of the past trials' error (0 or 1).
    pub lead: usize,
    /// `c` of the plant's sampled kinematics `q(k+1) − q(k) = T [(1 − c) v(k) + c v(k+1)]`: 1/2 for exact
    /// integration of the held acceleration (RK4), `(1 + 1/s)/2` for MuJoCo's Euler with `s` steps per sample
    /// ([`crate::Plant::velocity_weight`]).
    pub velocity_weight: f64,
}

/// The result of [`sample_rate_margin`](crate::analysis::margin::sample_rate_margin).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleRateMargin {
    /// `sup_θ ρ(Q(e^{jθ}))`: below 1 every mode of the trial-to-trial learning contracts at every frequency.
    pub contraction: f64,
    /// The frequency of that supremum, as a fraction of the Nyquist frequency (1 = alternating samples).
    pub at_nyquist_fraction: f64,
    /// The largest modulus of the closed-loop poles within a trial: below 1 the feedback is stable.
    pub pole_radius: f64,
    /// The largest modulus of the eigenvalues of `A = T G Ĝ⁺` (`T` times the effective input gain).
    pub input_gain: f64,
    /// The loop model these figures are of.
    #[serde(default)]
    pub model: LoopModel,
}

/// Which model of the plant over one control period a margin is computed with.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopModel {
    /// The hand model: an acceleration `G u` held over the period ([`SampledLoop::double_integrator`](crate::analysis::margin::SampledLoop::double_integrator)).
    #[default]
    Hand,
    /// The plant's own one-period map, linearised ([`SampledLoop::from_linearisation`](crate::analysis::margin::SampledLoop::from_linearisation)).
    Plant,
}

impl SampleRateMargin {
    /// A one-line verdict with the numbers, and what to change when the margin is gone.
    pub fn verdict(&self) -> Option<String> {
        if self.pole_radius >= 1.0 {
            Some(format!(
                "the feedback within a trial is unstable at this sample rate (closed-loop pole radius {:.3} ≥ 1 with \
                 T·|eig(G Ĝ⁺)| up to {:.2e}): lower `controller.formulation.kp`/`kd`, `gamma` and `gamma_f`, or the \
                 control period, or give a larger nominal Ĝ_0",
                self.pole_radius, self.input_gain
            ))
        } else if self.contraction > CONTRACTION_WARNING {
            Some(format!(
                "the learning gains exceed the sample-rate bound: the trial-to-trial contraction is {:.2} > 1 at {:.2} of \
                 the Nyquist frequency (T·|eig(G Ĝ⁺)| up to {:.2e}), so the error will fall and then grow back; lower \
                 `controller.gamma`, `gamma_f` or `formulation.kd`, or give a larger nominal Ĝ_0 (docs/robustness.md)",
                self.contraction, self.at_nyquist_fraction, self.input_gain
            ))
        } else {
            None
        }
    }
}

/// Contractions up to this value are not reported: the linear model ignores the deadzone, which holds a
/// loop at its floor when the contraction is barely above 1 (the demo's is 1.01).
pub const CONTRACTION_WARNING: f64 = 1.05;

/// Frequencies checked between 0 and the Nyquist frequency (uniform, plus a logarithmic set near 0).
pub const GRID: usize = 2048;

pub(super) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

pub(super) fn not_finite_input() -> CoreError {
    CoreError::Dimension(
        "the margin's input matrix, period and gains must be finite (is the model's mass matrix singular?)".into(),
    )
}

/// One finite gain per tracked coordinate (`n`) in every vector of `gains`.
pub(super) fn check_gains(gains: &LoopGains, n: usize) -> Result<(), CoreError> {
    let vectors = [&gains.lambda, &gains.kp, &gains.kd, &gains.current, &gains.learning];
    if vectors.iter().any(|v| v.len() != n) {
        return Err(CoreError::Dimension(format!("the margin needs one gain per tracked coordinate ({n})")));
    }
    if !vectors.iter().all(|v| all_finite(v)) {
        return Err(not_finite_input());
    }
    Ok(())
}

/// `K = [K_q K_v]` (`n × 2n`, diagonal blocks): `K_q = K_p + Λ C_0`, `K_v = K_d + C_0`.
pub(crate) fn feedback_matrix(gains: &LoopGains, n: usize) -> DMatrix<f64> {
    let mut k = DMatrix::<f64>::zeros(n, 2 * n);
    for r in 0..n {
        k[(r, r)] = gains.kp[r] + gains.lambda[r] * gains.current[r];
        k[(r, n + r)] = gains.kd[r] + gains.current[r];
    }
    k
}
