//! Baseline: adaptive RBF neural-network control with global approximation (Lewis et al.; Ge, Lee & Harris;
//! J. Liu), adapting along time and carried over from trial to trial.
//!
//! ```text
//! e = q_d − q,  r = ė + Λ e
//! τ = Ŵᵀ h(z) + K_v r + (ε_N + b_d) sgn(r)            (robust term optional)
//! dŴ/dt = Γ h rᵀ − κ Γ ‖r‖ Ŵ     (e-modification)    or   Γ h rᵀ − σ Γ Ŵ   (σ-modification)
//! h_j(z) = exp(−‖z − c_j‖² / b²)
//! ```
//!
//! The weight law is integrated by explicit Euler at the sample period, after `τ` is computed. Inputs `z`:
//! `per_joint` (J. Liu's design: one network per joint `i` on `[e_i, ė_i, q_d,i, q̇_d,i, q̈_d,i]`, the desired
//! acceleration by central differences of the sampled `q̇_d`), the measured state `[q; q̇]`, or the desired
//! state `[q_d; q̇_d]` (one network with one output per joint).

use serde::{Deserialize, Serialize};

use crate::common::{derive, gains_text};
use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::reference::Reference;
use ilnn_core::trial::controller::{Controller, Learner, restore_vector};
use ilnn_core::{Baseline, ExactModel, FeedbackScale};

/// What the network sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RbfInput {
    /// One network per joint on `[e_i, ė_i, q_d,i, q̇_d,i, q̈_d,i]` (J. Liu).
    #[default]
    PerJoint,
    /// One network on the measured state `[q; q̇]`.
    MeasuredState,
    /// One network on the desired state `[q_d; q̇_d]`.
    DesiredState,
}

/// Where the Gaussian centres are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RbfCentres {
    /// Node `j` at `c_j · [1, .., 1]` (J. Liu's layout): as many nodes as values.
    Diagonal {
        /// The values `c_j`.
        values: Vec<f64>,
    },
    /// The tensor grid of `values` in every input dimension (`len^dim` nodes).
    Grid {
        /// Values per dimension.
        values: Vec<f64>,
    },
    /// An explicit list of centres, each of the input dimension.
    List {
        /// The centres.
        points: Vec<Vec<f64>>,
    },
}

/// Weight-law modification against drift.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RbfModification {
    /// `− κ Γ ‖r‖ Ŵ`.
    EModification {
        /// `κ ≥ 0`.
        kappa: f64,
    },
    /// `− σ Γ Ŵ`.
    SigmaModification {
        /// `σ ≥ 0`.
        sigma: f64,
    },
}

/// The robust term `(ε_N + b_d) sgn(r)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RbfRobust {
    /// Bound of the approximation error `ε_N`, N·m.
    pub eps_n: f64,
    /// Bound of the disturbance `b_d`, N·m.
    pub b_d: f64,
}

/// Adaptive RBF settings (`[baselines.rbf]`). Defaults are J. Liu's example values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RbfConfig {
    /// Network input. Default `per_joint`.
    pub input: RbfInput,
    /// Centres. Default diagonal `0.1 · [−1.5, −1, −0.5, 0, 0.5, 1, 1.5]` (7 nodes).
    pub centres: RbfCentres,
    /// Width `b` (units of `z`). Default 10.
    pub width: f64,
    /// `Λ` per joint, 1/s. Default `[5]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub lambda: Vec<f64>,
    /// `K_v` per joint, N·m·s/rad. Default `[20]`.
    #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
    pub kv: Vec<f64>,
    /// Adaptation gain `Γ` (scalar). Default 15.
    pub gamma: f64,
    /// Modification. Default e-modification with `κ = 0.001`.
    pub modification: RbfModification,
    /// Robust term; absent: none. Default none.
    pub robust: Option<RbfRobust>,
}

impl Default for RbfConfig {
    fn default() -> Self {
        Self {
            input: RbfInput::PerJoint,
            centres: RbfCentres::Diagonal {
                values: [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5].iter().map(|v| 0.1 * v).collect(),
            },
            width: 10.0,
            lambda: vec![5.0],
            kv: vec![20.0],
            gamma: 15.0,
            modification: RbfModification::EModification { kappa: 0.001 },
            robust: None,
        }
    }
}

/// Checked RBF settings: the centres laid out, one gain per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct RbfSettings {
    /// Network input.
    pub input: RbfInput,
    /// Centres, `nodes × dim`, row-major.
    pub centres: Vec<f64>,
    /// Input dimension of a network.
    pub dim: usize,
    /// Gaussian nodes per network.
    pub nodes: usize,
    /// Width `b`.
    pub width: f64,
    /// `Λ_j`, 1/s.
    pub lambda: Vec<f64>,
    /// `K_v,j`, N·m·s/rad.
    pub kv: Vec<f64>,
    /// Adaptation gain `Γ`.
    pub gamma: f64,
    /// Modification.
    pub modification: RbfModification,
    /// `ε_N + b_d` of the robust term (0: none), N·m.
    pub robust: f64,
}

impl RbfConfig {
    /// Config → checked settings for `dof` joints.
    pub fn check(&self, dof: usize) -> Result<RbfSettings, ConfigError> {
        let dim = match self.input {
            RbfInput::PerJoint => 5,
            RbfInput::MeasuredState | RbfInput::DesiredState => 2 * dof,
        };
        let finite = |key: &str, v: f64, min: f64| {
            if v.is_finite() && v >= min {
                Ok(v)
            } else {
                Err(ConfigError::new(key, format!("must be a finite number ≥ {min}")))
            }
        };
        let centres: Vec<f64> = match &self.centres {
            RbfCentres::Diagonal { values } => values.iter().flat_map(|c| std::iter::repeat_n(*c, dim)).collect(),
            RbfCentres::Grid { values } => {
                let per = values.len();
                let nodes = per.checked_pow(dim as u32).filter(|n| *n <= 100_000).ok_or_else(|| {
                    ConfigError::new(
                        "baselines.rbf.centres.values",
                        format!("{per}^{dim} nodes is too many (max 100000)"),
                    )
                })?;
                (0..nodes).flat_map(|i| (0..dim).map(move |d| values[(i / per.pow(d as u32)) % per])).collect()
            }
            RbfCentres::List { points } => {
                if points.iter().any(|p| p.len() != dim) {
                    return Err(ConfigError::new(
                        "baselines.rbf.centres.points",
                        format!("every centre needs {dim} values"),
                    ));
                }
                points.iter().flatten().copied().collect()
            }
        };
        if centres.is_empty() || centres.iter().any(|c| !c.is_finite()) {
            return Err(ConfigError::new("baselines.rbf.centres", "needs at least one finite centre"));
        }
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(ConfigError::new("baselines.rbf.width", "must be a positive finite number"));
        }
        let robust = match self.robust {
            Some(r) => {
                finite("baselines.rbf.robust.eps_n", r.eps_n, 0.0)? + finite("baselines.rbf.robust.b_d", r.b_d, 0.0)?
            }
            None => 0.0,
        };
        match self.modification {
            RbfModification::EModification { kappa } => finite("baselines.rbf.modification.kappa", kappa, 0.0)?,
            RbfModification::SigmaModification { sigma } => finite("baselines.rbf.modification.sigma", sigma, 0.0)?,
        };
        Ok(RbfSettings {
            input: self.input,
            nodes: centres.len() / dim,
            centres,
            dim,
            width: self.width,
            lambda: per_coordinate("baselines.rbf.lambda", &self.lambda, dof, Sign::NonNegative)?,
            kv: per_coordinate("baselines.rbf.kv", &self.kv, dof, Sign::NonNegative)?,
            gamma: finite("baselines.rbf.gamma", self.gamma, 0.0)?,
            modification: self.modification,
            robust,
        })
    }
}

/// The learned state of the adaptive RBF controller: its weights, carried from trial to trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RbfState {
    /// Joint-major `dof × nodes`.
    pub weights: Vec<f64>,
}

/// The adaptive RBF controller.
///
/// ```
/// use ilnn_baselines::{Rbf, RbfConfig};
/// use ilnn_core::{Controller, Reference};
/// let r = Reference::from_positions(0.01, 1, vec![0.0, 0.1, 0.2]).unwrap();
/// let mut rbf = Rbf::new(&RbfConfig::default(), &r).unwrap();
/// let mut u = [0.0];
/// rbf.control(0, &[0.0, 0.0], &mut u).unwrap();
/// assert!(u[0] > 0.0 && rbf.weights().iter().any(|w| *w != 0.0)); // it adapts along time
/// ```
#[derive(Debug, Clone)]
pub struct Rbf {
    s: RbfSettings,
    inv_b2: f64,
    reference: Reference,
    /// Weights: per joint `nodes` (per-joint input), or `nodes × dof` (one network).
    w: Vec<f64>,
    z: Vec<f64>,
    h: Vec<f64>,
    r: Vec<f64>,
    qdd: Vec<f64>,
}

impl Rbf {
    /// Check `cfg` and build with zero weights.
    pub fn new(cfg: &RbfConfig, reference: &Reference) -> Result<Self, CoreError> {
        Ok(Self::from_settings(cfg.check(reference.tracked)?, reference))
    }

    /// Build from checked settings with zero weights.
    pub fn from_settings(settings: RbfSettings, reference: &Reference) -> Self {
        let dof = reference.tracked;
        Self {
            inv_b2: 1.0 / (settings.width * settings.width),
            w: vec![0.0; settings.nodes * dof],
            z: vec![0.0; settings.dim],
            h: vec![0.0; settings.nodes],
            r: vec![0.0; dof],
            qdd: vec![0.0; dof],
            s: settings,
            reference: reference.clone(),
        }
    }

    /// Number of Gaussian nodes per network.
    pub fn nodes(&self) -> usize {
        self.s.nodes
    }

    /// The weights (carried from trial to trial): joint-major `dof × nodes`.
    pub fn weights(&self) -> &[f64] {
        &self.w
    }

    /// Set the weights (e.g. to replay a saved state).
    pub fn set_weights(&mut self, w: &[f64]) {
        self.w.copy_from_slice(w);
    }

    fn eval_h(&mut self) {
        for a in 0..self.s.nodes {
            let c = &self.s.centres[a * self.s.dim..(a + 1) * self.s.dim];
            let d2: f64 = self.z.iter().zip(c).map(|(z, c)| (z - c) * (z - c)).sum();
            self.h[a] = (-d2 * self.inv_b2).exp();
        }
    }

    /// Euler step of the weight law for joint `j` with filtered error `rj` and `‖r‖`.
    fn adapt(&mut self, j: usize, rj: f64, rnorm: f64, dt: f64) {
        let w = &mut self.w[j * self.s.nodes..(j + 1) * self.s.nodes];
        let leak = match self.s.modification {
            RbfModification::EModification { kappa } => kappa * rnorm,
            RbfModification::SigmaModification { sigma } => sigma,
        };
        for (wa, ha) in w.iter_mut().zip(&self.h) {
            *wa += dt * self.s.gamma * (ha * rj - leak * *wa);
        }
    }
}

impl Controller for Rbf {
    fn name(&self) -> &str {
        "rbf"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let dof = self.reference.tracked;
        let dt = self.reference.period;
        let (q_des, qd_des) = (self.reference.q_at(k), self.reference.qd_at(k));
        for j in 0..dof {
            self.r[j] = (qd_des[j] - x[dof + j]) + self.s.lambda[j] * (q_des[j] - x[j]);
        }
        let rnorm = self.r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let nodes = self.s.nodes;
        match self.s.input {
            RbfInput::PerJoint => {
                self.reference.qdd_at(k, &mut self.qdd);
                for j in 0..dof {
                    let (q_des, qd_des) = (self.reference.q_at(k)[j], self.reference.qd_at(k)[j]);
                    self.z.copy_from_slice(&[q_des - x[j], qd_des - x[dof + j], q_des, qd_des, self.qdd[j]]);
                    self.eval_h();
                    let f: f64 = self.w[j * nodes..(j + 1) * nodes].iter().zip(&self.h).map(|(w, h)| w * h).sum();
                    u[j] =
                        f + self.s.kv[j] * self.r[j] + self.s.robust * self.r[j].signum() * f64::from(self.r[j] != 0.0);
                    self.adapt(j, self.r[j], rnorm, dt);
                }
            }
            RbfInput::MeasuredState | RbfInput::DesiredState => {
                if self.s.input == RbfInput::MeasuredState {
                    self.z.copy_from_slice(&x[..2 * dof]);
                } else {
                    self.reference.state_at(k, &mut self.z);
                }
                self.eval_h();
                for j in 0..dof {
                    let f: f64 = self.w[j * nodes..(j + 1) * nodes].iter().zip(&self.h).map(|(w, h)| w * h).sum();
                    u[j] =
                        f + self.s.kv[j] * self.r[j] + self.s.robust * self.r[j].signum() * f64::from(self.r[j] != 0.0);
                }
                for j in 0..dof {
                    self.adapt(j, self.r[j], rnorm, dt);
                }
            }
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        self.w.len()
    }
}

impl Learner for Rbf {
    type State = RbfState;
    fn learned_state(&self) -> Option<RbfState> {
        Some(RbfState { weights: self.w.clone() })
    }
    fn restore_state(&mut self, state: RbfState) -> Result<(), CoreError> {
        restore_vector("weights", state.weights, &mut self.w)
    }
}

impl Baseline for Rbf {
    const NAME: &'static str = "rbf";
    const SUMMARY: &'static str = "adaptive RBF neural-network control (J. Liu's design)";
    type Config = RbfConfig;
    type Settings = RbfSettings;
    fn check(config: &RbfConfig, reference: &Reference) -> Result<RbfSettings, ConfigError> {
        config.check(reference.tracked)
    }
    fn build(settings: RbfSettings, reference: &Reference, _: ExactModel<'_>) -> Result<Self, CoreError> {
        Ok(Self::from_settings(settings, reference))
    }
    /// `Λ = ω/2`, `K_v = 2ω M̄` (so that `K_v r = K_v ė + K_v Λ e` is the PD's `2ω M̄ ė + ω² M̄ e`); the
    /// adaptation gain keeps its default.
    fn derive_feedback(c: &mut RbfConfig, s: &FeedbackScale, given: &dyn Fn(&str) -> bool) -> Vec<&'static str> {
        let mut set = Vec::new();
        derive("lambda", &mut c.lambda, vec![0.5 * s.omega], given, &mut set);
        derive("kv", &mut c.kv, s.damping(), given, &mut set);
        set
    }
    fn describe_feedback(c: &RbfConfig) -> String {
        format!("{} {} (1/s, N·m·s/rad)", gains_text("lambda", &c.lambda), gains_text("kv", &c.kv))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> Reference {
        Reference { period: 0.01, tracked: 1, q: vec![0.1, 0.2, 0.3], qd: vec![1.0, 1.0, 1.0] }
    }

    #[test]
    fn one_control_value_and_weight_step_by_hand() {
        let cfg = RbfConfig {
            input: RbfInput::MeasuredState,
            centres: RbfCentres::List { points: vec![vec![0.0, 0.0], vec![1.0, 0.0]] },
            width: 1.0,
            lambda: vec![2.0],
            kv: vec![10.0],
            gamma: 4.0,
            modification: RbfModification::SigmaModification { sigma: 0.5 },
            robust: Some(RbfRobust { eps_n: 0.2, b_d: 0.1 }),
        };
        let mut c = Rbf::new(&cfg, &reference()).unwrap();
        c.set_weights(&[1.0, 2.0]);
        let mut u = [0.0];
        // x = [q, q̇] = [0, 0.5]: e = 0.1, ė = 0.5, r = 0.5 + 2·0.1 = 0.7.
        c.control(0, &[0.0, 0.5], &mut u).unwrap();
        let (h1, h2) = ((-0.25f64).exp(), (-1.25f64).exp()); // ‖z − c‖² = 0.25 and 1.25
        let want = 1.0 * h1 + 2.0 * h2 + 10.0 * 0.7 + 0.3;
        assert!((u[0] - want).abs() < 1e-12, "{} vs {want}", u[0]);
        // Ŵ += T Γ (h r − σ Ŵ).
        let w = c.weights();
        assert!((w[0] - (1.0 + 0.01 * 4.0 * (h1 * 0.7 - 0.5 * 1.0))).abs() < 1e-12);
        assert!((w[1] - (2.0 + 0.01 * 4.0 * (h2 * 0.7 - 0.5 * 2.0))).abs() < 1e-12);
    }

    #[test]
    fn weights_carry_over_between_trials() {
        let mut c = Rbf::new(&RbfConfig::default(), &reference()).unwrap();
        let mut u = [0.0];
        c.begin_trial(0).unwrap();
        c.control(0, &[0.0, 0.0], &mut u).unwrap();
        c.end_trial(1, &[0.0, 0.0]).unwrap();
        let after_first = c.weights().to_vec();
        assert!(after_first.iter().any(|w| *w != 0.0));
        c.begin_trial(1).unwrap();
        assert_eq!(c.weights(), &after_first[..], "a new trial keeps the weights");
        assert_eq!(c.nodes(), 7);
        assert_eq!(c.parameter_count(), 7);
    }

    #[test]
    fn grid_centres_cover_the_tensor_product() {
        let cfg = RbfConfig {
            input: RbfInput::DesiredState,
            centres: RbfCentres::Grid { values: vec![-1.0, 0.0, 1.0] },
            ..Default::default()
        };
        let c = Rbf::new(&cfg, &reference()).unwrap();
        assert_eq!(c.nodes(), 9);
        let too_many = RbfConfig { centres: RbfCentres::Grid { values: vec![0.0; 11] }, ..cfg };
        assert!(
            Rbf::new(&too_many, &Reference { tracked: 3, q: vec![0.0; 6], qd: vec![0.0; 6], period: 0.01 }).is_err()
        );
    }
}
