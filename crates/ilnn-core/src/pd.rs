//! Baselines without a model: PD feedback and PD-type iterative learning control (Arimoto).

use serde::{Deserialize, Serialize};

use crate::controller::{Controller, TrialNotes, restore_vector};
use crate::error::{ConfigError, CoreError};
use crate::ilnn::broadcast;
use crate::reference::Reference;

fn gains(key: &str, v: &[f64], dof: usize) -> Result<Vec<f64>, ConfigError> {
    let g = broadcast(key, v, dof)?;
    if g.iter().any(|x| *x < 0.0) {
        return Err(ConfigError::new(key, "gains must be ≥ 0"));
    }
    Ok(g)
}

/// PD settings (`[baselines.pd]`): `τ = Kp e + Kd ė`, `e = q_d − q`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdConfig {
    /// `Kp` per joint (or one broadcast), N·m/rad. Default `[400]`.
    pub kp: Vec<f64>,
    /// `Kd` per joint (or one broadcast), N·m·s/rad. Default `[40]`.
    pub kd: Vec<f64>,
}

impl Default for PdConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0] }
    }
}

/// Error and its rate at sample `k`: `e = q_d − q`, `ė = q̇_d − q̇`, per joint `j`.
#[inline]
fn errors(reference: &Reference, k: usize, x: &[f64], j: usize) -> (f64, f64) {
    let dof = reference.dof;
    (reference.q_at(k)[j] - x[j], reference.qd_at(k)[j] - x[dof + j])
}

/// PD feedback.
#[derive(Debug, Clone)]
pub struct Pd {
    kp: Vec<f64>,
    kd: Vec<f64>,
    reference: Reference,
}

impl Pd {
    /// Validate and build.
    pub fn new(cfg: &PdConfig, reference: &Reference) -> Result<Self, CoreError> {
        let dof = reference.dof;
        Ok(Self {
            kp: gains("baselines.pd.kp", &cfg.kp, dof)?,
            kd: gains("baselines.pd.kd", &cfg.kd, dof)?,
            reference: reference.clone(),
        })
    }
}

impl Controller for Pd {
    fn name(&self) -> &str {
        "pd"
    }
    /// `τ_j = Kp_j e_j + Kd_j ė_j`.
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        for (j, uj) in u.iter_mut().enumerate() {
            let (e, ed) = errors(&self.reference, k, x, j);
            *uj = self.kp[j] * e + self.kd[j] * ed;
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

/// PD-type ILC settings (`[baselines.pd_ilc]`).
///
/// `τ(k,i) = u_ff(k,i) + Kp e(k,i) + Kd ė(k,i)`, and after each trial
/// `u_ff(k,i+1) = Q[ u_ff(k,i) + Γ_p e(k+1,i) + Γ_d ė(k+1,i) ]` (Arimoto's update from the error one sample
/// ahead), with `Q` an optional zero-phase low-pass over `k` (first order, run forward then backward).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdIlcConfig {
    /// Feedback `Kp`, N·m/rad. Default `[400]`.
    pub kp: Vec<f64>,
    /// Feedback `Kd`, N·m·s/rad. Default `[40]`.
    pub kd: Vec<f64>,
    /// Learning gain `Γ_p` on `e(k+1)`, N·m/rad. Default `[400]`.
    pub learn_p: Vec<f64>,
    /// Learning gain `Γ_d` on `ė(k+1)`, N·m·s/rad. Default `[40]`.
    pub learn_d: Vec<f64>,
    /// Cut-off of the zero-phase Q filter, Hz; absent: no filter. Default none.
    pub q_cutoff: Option<f64>,
}

impl Default for PdIlcConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], learn_p: vec![400.0], learn_d: vec![40.0], q_cutoff: None }
    }
}

/// PD-type ILC with PD feedback.
#[derive(Debug, Clone)]
pub struct PdIlc {
    kp: Vec<f64>,
    kd: Vec<f64>,
    lp: Vec<f64>,
    ld: Vec<f64>,
    /// `exp(−2π f_c T)` of the Q filter.
    alpha: Option<f64>,
    reference: Reference,
    /// Feedforward `u_ff`, `N × dof`.
    uff: Vec<f64>,
    /// Errors of the current trial, `(N + 1) × dof` each.
    e: Vec<f64>,
    ed: Vec<f64>,
}

impl PdIlc {
    /// Validate and build.
    pub fn new(cfg: &PdIlcConfig, reference: &Reference) -> Result<Self, CoreError> {
        let dof = reference.dof;
        let n = reference.intervals();
        let alpha = match cfg.q_cutoff {
            None => None,
            Some(fc) if fc.is_finite() && fc > 0.0 => Some((-2.0 * std::f64::consts::PI * fc * reference.period).exp()),
            Some(_) => {
                return Err(ConfigError::new("baselines.pd_ilc.q_cutoff", "must be a positive frequency in Hz").into());
            }
        };
        Ok(Self {
            kp: gains("baselines.pd_ilc.kp", &cfg.kp, dof)?,
            kd: gains("baselines.pd_ilc.kd", &cfg.kd, dof)?,
            lp: gains("baselines.pd_ilc.learn_p", &cfg.learn_p, dof)?,
            ld: gains("baselines.pd_ilc.learn_d", &cfg.learn_d, dof)?,
            alpha,
            reference: reference.clone(),
            uff: vec![0.0; n * dof],
            e: vec![0.0; (n + 1) * dof],
            ed: vec![0.0; (n + 1) * dof],
        })
    }

    /// The learned feedforward, `N × dof`, N·m.
    pub fn feedforward(&self) -> &[f64] {
        &self.uff
    }

    fn record(&mut self, k: usize, x: &[f64]) {
        let dof = self.reference.dof;
        for j in 0..dof {
            let (e, ed) = errors(&self.reference, k, x, j);
            self.e[k * dof + j] = e;
            self.ed[k * dof + j] = ed;
        }
    }
}

/// Zero-phase first-order low-pass over the sample axis of `v` (`len × dof`, row-major), samples `0..len`.
fn filtfilt(v: &mut [f64], dof: usize, len: usize, alpha: f64) {
    for j in 0..dof {
        for k in 1..len {
            v[k * dof + j] = alpha * v[(k - 1) * dof + j] + (1.0 - alpha) * v[k * dof + j];
        }
        for k in (0..len.saturating_sub(1)).rev() {
            v[k * dof + j] = alpha * v[(k + 1) * dof + j] + (1.0 - alpha) * v[k * dof + j];
        }
    }
}

impl Controller for PdIlc {
    fn name(&self) -> &str {
        "pd-ilc"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        self.record(k, x);
        let dof = self.reference.dof;
        for (j, uj) in u.iter_mut().enumerate() {
            *uj = self.uff[k * dof + j] + self.kp[j] * self.e[k * dof + j] + self.kd[j] * self.ed[k * dof + j];
        }
        Ok(())
    }
    /// `u_ff(k) += Γ_p e(k+1) + Γ_d ė(k+1)` for the samples run, then the Q filter.
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        self.record(k_end, x_end);
        let dof = self.reference.dof;
        for k in 0..k_end {
            for j in 0..dof {
                self.uff[k * dof + j] +=
                    self.lp[j] * self.e[(k + 1) * dof + j] + self.ld[j] * self.ed[(k + 1) * dof + j];
            }
        }
        if let Some(a) = self.alpha {
            filtfilt(&mut self.uff, dof, k_end, a);
        }
        Ok(TrialNotes::default())
    }
    fn parameter_count(&self) -> usize {
        self.uff.len()
    }
    fn learned_state(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "feedforward": self.uff }))
    }
    fn restore_state(&mut self, state: serde_json::Value) -> Result<(), CoreError> {
        restore_vector(&state, "feedforward", &mut self.uff)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> Reference {
        // Two samples of two joints: q_d = [0.1, 0.2] → [0.3, 0.4], q̇_d = [1, 2] → [3, 4].
        Reference { period: 0.01, dof: 2, q: vec![0.1, 0.2, 0.3, 0.4], qd: vec![1.0, 2.0, 3.0, 4.0] }
    }

    #[test]
    fn pd_step_by_hand() {
        let mut c = Pd::new(&PdConfig { kp: vec![10.0, 20.0], kd: vec![1.0] }, &reference()).unwrap();
        let mut u = [0.0; 2];
        c.control(0, &[0.0, 0.1, 0.5, 1.0], &mut u).unwrap();
        // τ1 = 10·0.1 + 1·(1 − 0.5) = 1.5; τ2 = 20·0.1 + 1·(2 − 1) = 3.
        assert!((u[0] - 1.5).abs() < 1e-12 && (u[1] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn pd_ilc_update_by_hand() {
        let cfg = PdIlcConfig { kp: vec![0.0], kd: vec![0.0], learn_p: vec![2.0], learn_d: vec![0.5], q_cutoff: None };
        let mut c = PdIlc::new(&cfg, &reference()).unwrap();
        let mut u = [0.0; 2];
        c.control(0, &[0.1, 0.2, 1.0, 2.0], &mut u).unwrap();
        assert_eq!(u, [0.0, 0.0]);
        // At k = 1: e = [0.3 − 0.2, 0.4 − 0.4] = [0.1, 0], ė = [3 − 2, 4 − 3] = [1, 1].
        c.end_trial(1, &[0.2, 0.4, 2.0, 3.0]).unwrap();
        // u_ff(0) = 2·e(1) + 0.5·ė(1) = [0.2 + 0.5, 0 + 0.5].
        assert!((c.feedforward()[0] - 0.7).abs() < 1e-12 && (c.feedforward()[1] - 0.5).abs() < 1e-12);
        c.control(0, &[0.1, 0.2, 1.0, 2.0], &mut u).unwrap();
        assert!((u[0] - 0.7).abs() < 1e-12, "the feedforward is applied in the next trial");
    }

    #[test]
    fn zero_phase_filter_keeps_constants_and_symmetry() {
        let mut v = vec![1.0; 10];
        filtfilt(&mut v, 1, 10, 0.7);
        assert!(v.iter().all(|x| (x - 1.0).abs() < 1e-12));
        let mut p = vec![0.0; 21];
        p[10] = 1.0;
        filtfilt(&mut p, 1, 21, 0.5);
        let m = p.iter().copied().fold(0.0, f64::max);
        assert_eq!(p.iter().position(|x| *x == m), Some(10), "no phase shift");
    }
}
