//! The ILNN's learned state: the running kernel sums of every local network, plain serde data.

use serde::{Deserialize, Serialize};

use crate::error::CoreError;
use crate::ilnn::basis::Basis;
use crate::problem::reference::Reference;

use super::settings::IlnnSettings;

/// Learned state of every local network: running kernel sums, mode-major per sample.
///
/// Shapes (`N` networks, `n` tracked coordinates, `L` basis functions, `m` inputs, `M·` modes per kernel):
/// `xdot: N × M × n`, `wf: N × M_f × n × L`, `wg: N × M_g × n × L × m`, `g_offset: N × n × L × m`
/// (`Ŵ_l(init)` plus projection corrections), `updates: N`. Memory per sample, in `f64`s:
/// `M n + M_f n L + (M_g + 1) n L m` (+ one `u32`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IlnnState {
    /// Tracked coordinates `n`.
    pub n: usize,
    /// Inputs `m`.
    pub m: usize,
    /// Basis functions `L`.
    pub basis_len: usize,
    /// Networks `N`.
    pub samples: usize,
    /// Modes of `F`, `F_f`, `F_g`.
    pub modes: [usize; 3],
    /// Running sums of (7).
    pub xdot: Vec<f64>,
    /// Running sums of (9).
    pub wf: Vec<f64>,
    /// Running sums of (10).
    pub wg: Vec<f64>,
    /// `Ŵ_l(init)` plus projection corrections.
    pub g_offset: Vec<f64>,
    /// Number of learning updates each network received.
    pub updates: Vec<u32>,
    /// Networks whose `Ĝ_0` was set from the plant model along the path (`nominal.along_path`).
    #[serde(default)]
    pub nominal_set: Vec<bool>,
    /// `f̂_0[k]` of each network from the plant model (`nominal.f = "model"`), `N × n`; empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub f_offset: Vec<f64>,
    /// Networks whose `f̂_0` was set from the model; empty unless `nominal.f = "model"`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub f_set: Vec<bool>,
    /// Each coordinate's learning step as a factor on the configured `Γ`, `Γ_f`, `Γ_g` (the dead-zoned error
    /// of (7), (9), (10) is multiplied by it), as the run's safeguard set it
    /// ([`crate::trial::safeguard`]); empty: 1 for every coordinate.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub learn_step: Vec<f64>,
    /// Per network, `‖ẽ_Δ‖` in the first trial of the latest run of trials in which its update would have
    /// pushed a clipped input further past its limit, 0 where the last update did not (the anti-windup's
    /// evidence, [`crate::Ilnn::set_input_limits`]); empty without limits.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub windup_error: Vec<f64>,
}

impl IlnnState {
    /// Bytes of learned state per sample for the given sizes (the formula in `docs/performance.md`).
    pub fn bytes_per_sample(n: usize, l: usize, m: usize, modes: [usize; 3]) -> usize {
        8 * (modes[0] * n + modes[1] * n * l + (modes[2] + 1) * n * l * m) + 4
    }

    fn sizes(&self) -> (usize, usize, usize, usize) {
        let (n, l, m) = (self.n, self.basis_len, self.m);
        (self.modes[0] * n, self.modes[1] * n * l, self.modes[2] * n * l * m, n * l * m)
    }

    /// Copy network `src`'s learned state to network `dst` (used to start never-trained samples from the
    /// last trained one).
    pub fn copy_network(&mut self, src: usize, dst: usize) {
        let (a, b, c, d) = self.sizes();
        self.xdot.copy_within(src * a..(src + 1) * a, dst * a);
        self.wf.copy_within(src * b..(src + 1) * b, dst * b);
        self.wg.copy_within(src * c..(src + 1) * c, dst * c);
        self.g_offset.copy_within(src * d..(src + 1) * d, dst * d);
    }
}

/// The weight direction `d` (length `L`) along which `Ĝ_0` and projection corrections are put, with
/// `φ_k(x_d)·d = 1`: the constant basis function if there is one, else `φ_k(x_d)/‖φ_k(x_d)‖²` (least norm).
/// `phi` is scratch. Returns false if `φ_k(x_d) = 0`.
pub(crate) fn g_direction(basis: &dyn Basis, x_ref: &[f64], phi: &mut [f64], dir: &mut [f64]) -> bool {
    dir.fill(0.0);
    if let Some(c) = basis.constant_index() {
        dir[c] = 1.0;
        return true;
    }
    basis.eval(x_ref, x_ref, phi);
    let p2: f64 = phi.iter().map(|p| p * p).sum();
    if p2.is_nan() || p2 <= 0.0 {
        return false;
    }
    for (d, p) in dir.iter_mut().zip(phi.iter()) {
        *d = p / p2;
    }
    true
}

/// Check that saved `state` fits `settings`, the `reference`'s samples and a basis of `basis_len` functions:
/// its sizes, its modes and the lengths of its arrays.
pub(super) fn check_shape(
    settings: &IlnnSettings,
    reference: &Reference,
    basis_len: usize,
    state: &IlnnState,
) -> Result<(), CoreError> {
    let (n, m, l, samples) = (settings.n, settings.m, basis_len, reference.intervals());
    let modes = [settings.kernel.modes(), settings.kernel_f.modes(), settings.kernel_g.modes()];
    if (state.n, state.m, state.basis_len, state.samples, state.modes) != (n, m, l, samples, modes) {
        return Err(CoreError::State(format!(
            "saved state has n={}, m={}, L={}, N={}, modes={:?}; this experiment needs n={n}, m={m}, L={l}, \
             N={samples}, modes={modes:?}",
            state.n, state.m, state.basis_len, state.samples, state.modes
        )));
    }
    let (a, b, c, d) = state.sizes();
    if state.xdot.len() != samples * a
        || state.wf.len() != samples * b
        || state.wg.len() != samples * c
        || state.g_offset.len() != samples * d
        || state.updates.len() != samples
        || (state.nominal_set.len() != samples && !state.nominal_set.is_empty())
        || (state.f_offset.len() != samples * n && !state.f_offset.is_empty())
        || state.f_set.len() != if state.f_offset.is_empty() { 0 } else { samples }
        || (state.learn_step.len() != n && !state.learn_step.is_empty())
        || (state.windup_error.len() != samples && !state.windup_error.is_empty())
    {
        return Err(CoreError::State("saved state arrays have the wrong lengths".into()));
    }
    Ok(())
}
