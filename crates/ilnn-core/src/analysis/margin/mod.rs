//! The sample-rate margin of the composite ILNN: a linearised check, before any simulation, of whether the
//! chosen gains are small enough for the sample period.
//!
//! The `j = i` terms of the learning laws act as feedback, and the sums over past trials act as a P-type
//! iterative learning law with a one-sample lead, so both the loop within a trial and the loop from trial
//! to trial are bounded by the sample rate (method.md, "Causality"). Around the reference, with a constant
//! basis, each sample sees the plant
//!
//! ```text
//! v(k+1) = v(k) + A w(k),    q(k+1) = q(k) + T v(k) + (T/2) A w(k),    A = T G Ĝ⁺   (n × n)
//! ```
//!
//! (exact for an acceleration held over the sample), driven by the bracket `w` of (5):
//!
//! ```text
//! w = ff + K_v e_v + K_q e_q,   K_v = K_d + C_0,   K_q = K_p + Λ C_0,   C_0 = Γ F(0) + Γ_f F_f(0) ‖φ‖²
//! ff_{i+1}(k) = ff_i(k) + L ẽ_i(k + lead),   L = Γ F(1) + Γ_f F_f(1) ‖φ‖²,   ẽ = e_v + Λ e_q
//! ```
//!
//! With `h(z) = T (z+1) / (2 (z−1))` (position per velocity), the error of trial `i+1` is `Q(z)` times the
//! error of trial `i`:
//!
//! ```text
//! Q(z) = I − (I + Λ h) [ (z−1) I + A (K_v + h K_q) ]⁻¹ A L z^lead
//! ```
//!
//! [`SampleRateMargin::contraction`] is `sup_θ ρ(Q(e^{jθ}))`, the spectral radius: below 1 every mode of the
//! error contracts from trial to trial at every frequency (for scalar gains, the modes are those of `A`);
//! above 1 a mode grows at the reported frequency — typically the Nyquist frequency, where the error falls
//! for a few trials and then climbs back in a sample-to-sample oscillation. (The stricter `σ_max` bound of
//! monotone convergence in the 2-norm is not used: with the coupled inertia of an arm, `A` is far from normal
//! and `σ_max` exceeds 1 at low frequencies for gains that converge well.)
//! [`SampleRateMargin::pole_radius`] is the largest closed-loop pole of the feedback within a trial
//! (`≥ 1`: the trial itself is unstable). For scalar gains and `Λ = K_p = 0`, lead 1, at the Nyquist frequency
//! `|Q| = |2 − 2b − d| / |2 − b − d|` with `b = aL`, `d = a(K_v − L)`: the bound is `a (3L + 2K_d) < 4` for the
//! accumulation kernel (`C_0 = L`), `a` the eigenvalue of `A`.
//!
//! The model ignores the deadzone (which stops learning inside `ε`, so a contraction slightly above 1 can
//! hold at the floor), the change of `G` along the path, friction and saturation.

mod frequency;
mod hand;
mod loop_gains;
mod sampled;
#[cfg(test)]
mod tests;

pub(crate) use hand::{hand_contraction_exceeds, hand_margin_down_to};
pub use hand::{margin_on_grid, pole_radius, sample_rate_margin};
pub(crate) use loop_gains::feedback_matrix;
pub use loop_gains::{CONTRACTION_WARNING, GRID, LoopGains, LoopModel, SampleRateMargin};
pub(crate) use sampled::loop_contraction_reaches;
pub use sampled::{SampledLoop, loop_band_contraction, loop_margin, loop_pole_radius, loop_slower_from};
