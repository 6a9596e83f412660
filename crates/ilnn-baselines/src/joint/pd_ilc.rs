//! Baseline: PD-type iterative learning control (Arimoto) with PD feedback, no model.

use serde::{Deserialize, Serialize};

use crate::common::{derive, derive_pd, filtfilt, joint_errors, pd_text};
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner, restore_vector};
use ilnn_core::trial::log::TrialNotes;
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// PD-type ILC settings (`[baselines.pd_ilc]`).
///
/// `τ(k,i) = u_ff(k,i) + Kp e(k,i) + Kd ė(k,i)`, and after each trial
/// `u_ff(k,i+1) = Q[ u_ff(k,i) + Γ_p e(k+1,i) + Γ_d ė(k+1,i) ]` (Arimoto's update from the error one sample
/// ahead), with `Q` an optional zero-phase low-pass over `k` (first order, run forward then backward).
/// In an experiment, the four gains not given are derived from the model and the sample period
/// (`K_p = Γ_p = ω² M̄`, `K_d = Γ_d = 2ω M̄`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdIlcConfig {
    /// Feedback `Kp` per joint (or one broadcast), N·m/rad. Default `[400]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// Feedback `Kd` per joint (or one broadcast), N·m·s/rad. Default `[40]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kd: Vec<f64>,
    /// Learning gain `Γ_p` on `e(k+1)`, N·m/rad. Default `[400]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub learn_p: Vec<f64>,
    /// Learning gain `Γ_d` on `ė(k+1)`, N·m·s/rad. Default `[40]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub learn_d: Vec<f64>,
    /// Cut-off of the zero-phase Q filter, Hz; absent: no filter. Default none.
    pub q_cutoff: Option<f64>,
}

impl Default for PdIlcConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], learn_p: vec![400.0], learn_d: vec![40.0], q_cutoff: None }
    }
}

/// Checked PD-type ILC settings: one gain per joint, the Q filter's pole.
#[derive(Debug, Clone, PartialEq)]
pub struct PdIlcSettings {
    /// `Kp_j`, N·m/rad.
    pub kp: Vec<f64>,
    /// `Kd_j`, N·m·s/rad.
    pub kd: Vec<f64>,
    /// `Γ_p,j`, N·m/rad.
    pub learn_p: Vec<f64>,
    /// `Γ_d,j`, N·m·s/rad.
    pub learn_d: Vec<f64>,
    /// `exp(−2π f_c T)` of the Q filter, if any.
    pub q_pole: Option<f64>,
}

impl PdIlcConfig {
    /// Config → checked settings for `dof` joints at sample period `period` (s).
    pub fn check(&self, dof: usize, period: f64) -> Result<PdIlcSettings, ConfigError> {
        let gain = |key: &str, v: &[f64]| per_coordinate(key, v, dof, Sign::NonNegative);
        let q_pole = match self.q_cutoff {
            None => None,
            Some(fc) if fc.is_finite() && fc > 0.0 => Some((-2.0 * std::f64::consts::PI * fc * period).exp()),
            Some(_) => return Err(ConfigError::new("baselines.pd_ilc.q_cutoff", "must be a positive frequency in Hz")),
        };
        Ok(PdIlcSettings {
            kp: gain("baselines.pd_ilc.kp", &self.kp)?,
            kd: gain("baselines.pd_ilc.kd", &self.kd)?,
            learn_p: gain("baselines.pd_ilc.learn_p", &self.learn_p)?,
            learn_d: gain("baselines.pd_ilc.learn_d", &self.learn_d)?,
            q_pole,
        })
    }
}

/// The learned state of a PD-type ILC: its feedforward.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PdIlcState {
    /// `u_ff(k)`, sample-major `N × dof`, N·m.
    pub feedforward: Vec<f64>,
}

/// PD-type ILC with PD feedback.
///
/// ```
/// use ilnn_baselines::{PdIlc, PdIlcConfig};
/// use ilnn_core::{Controller, Reference};
/// let r = Reference::from_positions(0.01, 1, vec![0.0, 0.1, 0.2]).unwrap();
/// let cfg = PdIlcConfig { kp: vec![0.0], kd: vec![0.0], learn_p: vec![10.0], learn_d: vec![0.0], q_cutoff: None };
/// let mut ilc = PdIlc::new(&cfg, &r).unwrap();
/// let mut u = [0.0];
/// ilc.begin_trial(0).unwrap();
/// ilc.control(0, &[0.0, 0.0], &mut u).unwrap();
/// ilc.end_trial(1, &[0.05, 0.0]).unwrap(); // e(1) = 0.1 − 0.05
/// assert!((ilc.feedforward()[0] - 0.5).abs() < 1e-12); // u_ff(0) = Γ_p e(1)
/// ```
#[derive(Debug, Clone)]
pub struct PdIlc {
    s: PdIlcSettings,
    reference: Reference,
    /// Feedforward `u_ff`, `N × dof`.
    uff: Vec<f64>,
    /// Errors of the current trial, `(N + 1) × dof` each.
    e: Vec<f64>,
    ed: Vec<f64>,
}

impl PdIlc {
    /// Check `cfg` and build with zero feedforward.
    pub fn new(cfg: &PdIlcConfig, reference: &Reference) -> Result<Self, CoreError> {
        Ok(Self::from_settings(cfg.check(reference.tracked, reference.period)?, reference))
    }

    /// Build from checked settings with zero feedforward.
    pub fn from_settings(settings: PdIlcSettings, reference: &Reference) -> Self {
        let (dof, n) = (reference.tracked, reference.intervals());
        Self {
            s: settings,
            reference: reference.clone(),
            uff: vec![0.0; n * dof],
            e: vec![0.0; (n + 1) * dof],
            ed: vec![0.0; (n + 1) * dof],
        }
    }

    /// The learned feedforward, `N × dof`, N·m.
    pub fn feedforward(&self) -> &[f64] {
        &self.uff
    }

    fn record(&mut self, k: usize, x: &[f64]) {
        let dof = self.reference.tracked;
        for j in 0..dof {
            let (e, ed) = joint_errors(&self.reference, k, x, j);
            self.e[k * dof + j] = e;
            self.ed[k * dof + j] = ed;
        }
    }
}

impl Controller for PdIlc {
    fn name(&self) -> &str {
        "pd-ilc"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        self.record(k, x);
        let dof = self.reference.tracked;
        for (j, uj) in u.iter_mut().enumerate() {
            *uj = self.uff[k * dof + j] + self.s.kp[j] * self.e[k * dof + j] + self.s.kd[j] * self.ed[k * dof + j];
        }
        Ok(())
    }
    /// `u_ff(k) += Γ_p e(k+1) + Γ_d ė(k+1)` for the samples run, then the Q filter.
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        self.record(k_end, x_end);
        let dof = self.reference.tracked;
        for k in 0..k_end {
            for j in 0..dof {
                self.uff[k * dof + j] +=
                    self.s.learn_p[j] * self.e[(k + 1) * dof + j] + self.s.learn_d[j] * self.ed[(k + 1) * dof + j];
            }
        }
        if let Some(a) = self.s.q_pole {
            filtfilt(&mut self.uff, dof, k_end, a);
        }
        Ok(TrialNotes::default())
    }
    fn parameter_count(&self) -> usize {
        self.uff.len()
    }
}

impl Learner for PdIlc {
    type State = PdIlcState;
    fn learned_state(&self) -> Option<PdIlcState> {
        Some(PdIlcState { feedforward: self.uff.clone() })
    }
    fn restore_state(&mut self, state: PdIlcState) -> Result<(), CoreError> {
        restore_vector("feedforward", state.feedforward, &mut self.uff)
    }
}

impl Baseline for PdIlc {
    const NAME: &'static str = "pd-ilc";
    const SUMMARY: &'static str = "PD-type iterative learning control with PD feedback";
    type Config = PdIlcConfig;
    type Settings = PdIlcSettings;
    fn check(config: &PdIlcConfig, reference: &Reference) -> Result<PdIlcSettings, ConfigError> {
        config.check(reference.tracked, reference.period)
    }
    fn build(settings: PdIlcSettings, reference: &Reference, _: ExactModel<'_>) -> Result<Self, CoreError> {
        Ok(Self::from_settings(settings, reference))
    }
    /// `K_p = Γ_p = ω² M̄`, `K_d = Γ_d = 2ω M̄` (the learning gains equal to the feedback, the old defaults'
    /// ratio).
    fn derive_feedback(c: &mut PdIlcConfig, s: &FeedbackScale, given: &dyn Fn(&str) -> bool) -> Vec<&'static str> {
        let mut set = derive_pd(&mut c.kp, &mut c.kd, s, given);
        derive("learn_p", &mut c.learn_p, s.stiffness(), given, &mut set);
        derive("learn_d", &mut c.learn_d, s.damping(), given, &mut set);
        set
    }
    fn describe_feedback(c: &PdIlcConfig) -> String {
        pd_text(&c.kp, &c.kd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::two_sample_reference as reference;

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
