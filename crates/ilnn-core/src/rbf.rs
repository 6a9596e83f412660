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

use crate::controller::{Controller, restore_vector};
use crate::error::{ConfigError, CoreError};
use crate::ilnn::broadcast;
use crate::reference::Reference;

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
    pub lambda: Vec<f64>,
    /// `K_v` per joint, N·m·s/rad. Default `[20]`.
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

/// The adaptive RBF controller.
#[derive(Debug, Clone)]
pub struct Rbf {
    input: RbfInput,
    /// Centres, `nodes × dim`.
    centres: Vec<f64>,
    dim: usize,
    nodes: usize,
    inv_b2: f64,
    lambda: Vec<f64>,
    kv: Vec<f64>,
    gamma: f64,
    modification: RbfModification,
    robust: f64,
    reference: Reference,
    /// Weights: per joint `nodes` (per-joint input), or `nodes × dof` (one network).
    w: Vec<f64>,
    z: Vec<f64>,
    h: Vec<f64>,
    r: Vec<f64>,
    qdd: Vec<f64>,
}

impl Rbf {
    /// Validate and build with zero weights.
    pub fn new(cfg: &RbfConfig, reference: &Reference) -> Result<Self, CoreError> {
        let dof = reference.dof;
        let dim = match cfg.input {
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
        let centres: Vec<f64> = match &cfg.centres {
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
                    )
                    .into());
                }
                points.iter().flatten().copied().collect()
            }
        };
        if centres.is_empty() || centres.iter().any(|c| !c.is_finite()) {
            return Err(ConfigError::new("baselines.rbf.centres", "needs at least one finite centre").into());
        }
        if !(cfg.width.is_finite() && cfg.width > 0.0) {
            return Err(ConfigError::new("baselines.rbf.width", "must be a positive finite number").into());
        }
        let width = cfg.width;
        let nodes = centres.len() / dim;
        let robust = match cfg.robust {
            Some(r) => {
                finite("baselines.rbf.robust.eps_n", r.eps_n, 0.0)? + finite("baselines.rbf.robust.b_d", r.b_d, 0.0)?
            }
            None => 0.0,
        };
        match cfg.modification {
            RbfModification::EModification { kappa } => finite("baselines.rbf.modification.kappa", kappa, 0.0)?,
            RbfModification::SigmaModification { sigma } => finite("baselines.rbf.modification.sigma", sigma, 0.0)?,
        };
        let pos = |key: &str, v: &[f64]| -> Result<Vec<f64>, ConfigError> {
            let g = broadcast(key, v, dof)?;
            if g.iter().any(|x| *x < 0.0) { Err(ConfigError::new(key, "must be ≥ 0")) } else { Ok(g) }
        };
        Ok(Self {
            input: cfg.input,
            dim,
            nodes,
            inv_b2: 1.0 / (width * width),
            lambda: pos("baselines.rbf.lambda", &cfg.lambda)?,
            kv: pos("baselines.rbf.kv", &cfg.kv)?,
            gamma: finite("baselines.rbf.gamma", cfg.gamma, 0.0)?,
            modification: cfg.modification,
            robust,
            w: vec![0.0; nodes * dof],
            z: vec![0.0; dim],
            h: vec![0.0; nodes],
            r: vec![0.0; dof],
            qdd: vec![0.0; dof],
            centres,
            reference: reference.clone(),
        })
    }

    /// Number of Gaussian nodes per network.
    pub fn nodes(&self) -> usize {
        self.nodes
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
        for j in 0..self.nodes {
            let c = &self.centres[j * self.dim..(j + 1) * self.dim];
            let d2: f64 = self.z.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum();
            self.h[j] = (-d2 * self.inv_b2).exp();
        }
    }

    /// Euler step of the weight law for output `i` with filtered error `ri` and `‖r‖`.
    fn adapt(&mut self, i: usize, ri: f64, rnorm: f64, dt: f64) {
        let w = &mut self.w[i * self.nodes..(i + 1) * self.nodes];
        let leak = match self.modification {
            RbfModification::EModification { kappa } => kappa * rnorm,
            RbfModification::SigmaModification { sigma } => sigma,
        };
        for (wj, hj) in w.iter_mut().zip(&self.h) {
            *wj += dt * self.gamma * (hj * ri - leak * *wj);
        }
    }
}

impl Controller for Rbf {
    fn name(&self) -> &str {
        "rbf"
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let dof = self.reference.dof;
        let dt = self.reference.period;
        let (qd, vd) = (self.reference.q_at(k), self.reference.qd_at(k));
        for j in 0..dof {
            self.r[j] = (vd[j] - x[dof + j]) + self.lambda[j] * (qd[j] - x[j]);
        }
        let rnorm = self.r.iter().map(|v| v * v).sum::<f64>().sqrt();
        match self.input {
            RbfInput::PerJoint => {
                self.reference.qdd_at(k, &mut self.qdd);
                for i in 0..dof {
                    let (qd, vd) = (self.reference.q_at(k)[i], self.reference.qd_at(k)[i]);
                    self.z.copy_from_slice(&[qd - x[i], vd - x[dof + i], qd, vd, self.qdd[i]]);
                    self.eval_h();
                    let f: f64 =
                        self.w[i * self.nodes..(i + 1) * self.nodes].iter().zip(&self.h).map(|(w, h)| w * h).sum();
                    u[i] = f + self.kv[i] * self.r[i] + self.robust * self.r[i].signum() * f64::from(self.r[i] != 0.0);
                    self.adapt(i, self.r[i], rnorm, dt);
                }
            }
            RbfInput::MeasuredState | RbfInput::DesiredState => {
                if self.input == RbfInput::MeasuredState {
                    self.z.copy_from_slice(&x[..2 * dof]);
                } else {
                    self.reference.state_at(k, &mut self.z);
                }
                self.eval_h();
                for i in 0..dof {
                    let f: f64 =
                        self.w[i * self.nodes..(i + 1) * self.nodes].iter().zip(&self.h).map(|(w, h)| w * h).sum();
                    u[i] = f + self.kv[i] * self.r[i] + self.robust * self.r[i].signum() * f64::from(self.r[i] != 0.0);
                }
                for i in 0..dof {
                    self.adapt(i, self.r[i], rnorm, dt);
                }
            }
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        self.w.len()
    }
    fn learned_state(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "weights": self.w }))
    }
    fn restore_state(&mut self, state: serde_json::Value) -> Result<(), CoreError> {
        restore_vector(&state, "weights", &mut self.w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> Reference {
        Reference { period: 0.01, dof: 1, q: vec![0.1, 0.2, 0.3], qd: vec![1.0, 1.0, 1.0] }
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
        assert!(Rbf::new(&too_many, &Reference { dof: 3, q: vec![0.0; 6], qd: vec![0.0; 6], period: 0.01 }).is_err());
    }
}
