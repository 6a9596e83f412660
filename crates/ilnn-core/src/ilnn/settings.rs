//! Config → checked settings: every value of an [`IlnnConfig`] against the plant's dimensions.

use crate::coordinates::{Sign, per_coordinate};
use crate::error::{ConfigError, CoreError};
use crate::ilnn::kernel::{Kernel, KernelSpec};

use super::config::{Formulation, IlnnConfig, NominalG};

/// Validated ILNN settings for a plant with `tracked` joints and `m` inputs.
#[derive(Debug, Clone)]
pub struct IlnnSettings {
    /// The config it came from.
    pub config: IlnnConfig,
    /// Tracked coordinates (the tracked pair `[y; ẏ]` has `2·tracked` components).
    pub tracked: usize,
    /// Inputs `m`.
    pub m: usize,
    /// Rows the networks learn `n`: `tracked` (composite formulation), `2·tracked` (literal).
    pub n: usize,
    pub(crate) composite: bool,
    pub(crate) lambda: Vec<f64>,
    /// Feedback: literal `K1` (n_x); composite `[Kp; Kd]` (2·tracked).
    pub(crate) fb: Vec<f64>,
    pub(crate) eps: Vec<f64>,
    pub(crate) gamma: Vec<f64>,
    pub(crate) gamma_f: Vec<f64>,
    pub(crate) gamma_g: Vec<f64>,
    pub(crate) g0: Vec<f64>,
    pub(crate) zero_rows: Vec<bool>,
    /// `S = diag(√w)` of `input_weight` (empty: the identity, the paper's least norm).
    pub(crate) input_scale: Vec<f64>,
    pub(crate) kernel: Kernel,
    pub(crate) kernel_f: Kernel,
    pub(crate) kernel_g: Kernel,
    /// `(q_0, K_p, K_d)` of the null-space term (`q_0` empty: the state's posture at `k = 0` of trial 0).
    pub(crate) null_space: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

impl IlnnConfig {
    /// Replace a `model` nominal by the matrix the plant derived (`n × m` rows, before `scale`).
    pub fn resolve_nominal(&mut self, derived: impl FnOnce(bool) -> Vec<Vec<f64>>) {
        if let NominalG::Model { scale, diagonal, .. } = self.nominal {
            let rows = derived(diagonal).into_iter().map(|r| r.into_iter().map(|v| v * scale).collect()).collect();
            self.nominal = NominalG::Matrix { rows };
        }
    }

    /// Check every value against the plant's dimensions; the first error, naming its key.
    pub fn validate(&self, tracked: usize, m: usize) -> Result<IlnnSettings, CoreError> {
        let mut problems = Vec::new();
        match self.check(tracked, m, &mut problems) {
            Some(s) if problems.is_empty() => Ok(s),
            _ => Err(problems.remove(0)),
        }
    }

    /// Every problem of the settings (each naming its key), not only the first.
    pub fn problems(&self, tracked: usize, m: usize) -> Vec<CoreError> {
        let mut problems = Vec::new();
        self.check(tracked, m, &mut problems);
        problems
    }

    /// Check each setting independently, pushing every problem; the settings when all are valid.
    fn check(&self, tracked: usize, m: usize, problems: &mut Vec<CoreError>) -> Option<IlnnSettings> {
        let n_x = 2 * tracked;
        let formulation = self.check_formulation(tracked, problems);
        // The number of tracked coordinates is known even when a gain above was bad.
        let n = match self.formulation {
            Formulation::Literal { .. } => n_x,
            Formulation::Composite { .. } => tracked,
        };
        let eps = self.check_deadzone(n, problems);
        let gain = |key: &str, v: &[f64], problems: &mut Vec<CoreError>| {
            keep(per_coordinate(key, v, n, Sign::NonNegative), problems)
        };
        let gamma = gain("controller.gamma", &self.gamma, problems);
        let gamma_f = gain("controller.gamma_f", &self.gamma_f, problems);
        let gamma_g = gain("controller.gamma_g", &self.gamma_g, problems);
        let kernel = |key: &str, spec: &KernelSpec, problems: &mut Vec<CoreError>| {
            keep(Kernel::new(spec).map_err(|source| CoreError::Kernel { key: key.into(), source }), problems)
        };
        let k = kernel("controller.kernel", &self.kernel, problems);
        let kf = kernel("controller.kernel_f", &self.kernel_f, problems);
        let kg = kernel("controller.kernel_g", &self.kernel_g, problems);
        let g0 = keep(self.nominal_matrix(tracked, m, n), problems);
        self.check_law(problems);
        keep(self.basis.build(n_x), problems);
        let (null_space, input_scale) = self.redundancy_terms(m, problems);
        let (composite, n, lambda, fb) = formulation?;
        let g0 = g0?;
        let (null_space, input_scale) = (null_space?, input_scale?);
        let zero_rows: Vec<bool> = (0..n).map(|r| g0[r * m..(r + 1) * m].iter().all(|v| *v == 0.0)).collect();
        Some(IlnnSettings {
            input_scale,
            null_space,
            config: self.clone(),
            tracked,
            m,
            n,
            composite,
            lambda,
            fb,
            eps: eps?,
            gamma: gamma?,
            gamma_f: gamma_f?,
            gamma_g: gamma_g?,
            g0,
            zero_rows,
            kernel: k?,
            kernel_f: kf?,
            kernel_g: kg?,
        })
    }

    /// The formulation's gains: `(composite, n, Λ, feedback)`, the feedback `K1` (literal, `2·tracked`) or
    /// `[K_p; K_d]` (composite); `None` with a problem pushed.
    #[allow(clippy::type_complexity)]
    fn check_formulation(
        &self,
        tracked: usize,
        problems: &mut Vec<CoreError>,
    ) -> Option<(bool, usize, Vec<f64>, Vec<f64>)> {
        let n_x = 2 * tracked;
        match &self.formulation {
            Formulation::Literal { k1 } => {
                keep(per_coordinate("controller.formulation.k1", k1, n_x, Sign::NonNegative), problems)
                    .map(|k1| (false, n_x, vec![], k1))
            }
            Formulation::Composite { lambda, kp, kd } => {
                let l =
                    keep(per_coordinate("controller.formulation.lambda", lambda, tracked, Sign::NonNegative), problems);
                let p = keep(per_coordinate("controller.formulation.kp", kp, tracked, Sign::NonNegative), problems);
                let d = keep(per_coordinate("controller.formulation.kd", kd, tracked, Sign::NonNegative), problems);
                match (l, p, d) {
                    (Some(l), Some(mut p), Some(d)) => {
                        p.extend(d);
                        Some((true, tracked, l, p))
                    }
                    _ => None,
                }
            }
        }
    }

    /// The deadzone's widths `ε`, one per tracked coordinate of the learning error (`n`).
    fn check_deadzone(&self, n: usize, problems: &mut Vec<CoreError>) -> Option<Vec<f64>> {
        keep(
            per_coordinate("controller.deadzone", &self.deadzone, n, Sign::NonNegative).map_err(|e| {
                if e.reason.contains("negative") {
                    ConfigError::new(
                        "controller.deadzone",
                        "widths must be ≥ 0 (the band |e| ≤ ε inside which learning stops); use 0 to disable it",
                    )
                } else {
                    e
                }
            }),
            problems,
        )
    }

    /// The least-norm law's settings: the projection band, the pseudo-inverse threshold, the damping, `K2`
    /// and the lead.
    fn check_law(&self, problems: &mut Vec<CoreError>) {
        let [lo, hi] = self.sv_band;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) {
            problems
                .push(ConfigError::new("controller.sv_band", "must be [σ_min, σ_max] with 0 < σ_min ≤ σ_max").into());
        }
        if !(self.pinv_threshold.is_finite() && self.pinv_threshold >= 0.0 && self.pinv_threshold < 1.0) {
            problems.push(ConfigError::new("controller.pinv_threshold", "must be in [0, 1)").into());
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            problems.push(ConfigError::new("controller.damping", "must be a finite number ≥ 0").into());
        }
        keep(self.k2.validate(), problems);
        if self.lead > 1 {
            problems.push(ConfigError::new("controller.lead", "must be 0 or 1").into());
        }
    }

    /// The redundant task's terms for `m` inputs: the null-space posture `(q_0, K_p, K_d)` and `S = diag(√w)`
    /// of `input_weight` (empty: the identity); `None` in a slot with a problem (pushed to `problems`).
    #[allow(clippy::type_complexity)]
    fn redundancy_terms(
        &self,
        m: usize,
        problems: &mut Vec<CoreError>,
    ) -> (Option<Option<(Vec<f64>, Vec<f64>, Vec<f64>)>>, Option<Vec<f64>>) {
        let mut keep = |r: Result<Vec<f64>, ConfigError>| r.map_err(|e| problems.push(e.into())).ok();
        let null_space = match &self.null_space {
            None => Some(None),
            Some(ns) => {
                let posture = if ns.posture.is_empty() {
                    Ok(vec![])
                } else {
                    per_coordinate("controller.null_space.posture", &ns.posture, m, Sign::Any)
                };
                let kp = per_coordinate("controller.null_space.kp", &ns.kp, m, Sign::NonNegative);
                let kd = per_coordinate("controller.null_space.kd", &ns.kd, m, Sign::NonNegative);
                match (keep(posture), keep(kp), keep(kd)) {
                    (Some(p), Some(kp), Some(kd)) => Some(Some((p, kp, kd))),
                    _ => None,
                }
            }
        };
        let input_scale = if self.input_weight.is_empty() {
            Some(Vec::new())
        } else {
            keep(per_coordinate("controller.input_weight", &self.input_weight, m, Sign::Positive))
                .map(|w| w.iter().map(|w| w.sqrt()).collect())
        };
        (null_space, input_scale)
    }

    /// `Ĝ_0` as a row-major `n × m` matrix.
    fn nominal_matrix(&self, tracked: usize, m: usize, n: usize) -> Result<Vec<f64>, CoreError> {
        let g0 = match &self.nominal {
            NominalG::DiagonalInertia { inertia } => {
                if m != tracked {
                    return Err(ConfigError::new(
                        "controller.nominal",
                        format!("diagonal_inertia needs one input per joint ({tracked}), the plant has {m}; give `kind = \"matrix\"`"),
                    )
                    .into());
                }
                let inertia = per_coordinate("controller.nominal.inertia", inertia, tracked, Sign::Positive)?;
                let mut g = vec![0.0; n * m];
                let off = n - tracked; // literal: velocity rows follow the position rows
                for j in 0..tracked {
                    g[(off + j) * m + j] = 1.0 / inertia[j];
                }
                g
            }
            NominalG::Model { .. } => {
                return Err(ConfigError::new(
                    "controller.nominal",
                    "`kind = \"model\"` is derived from the plant by the experiment runner; give `diagonal_inertia` or `matrix` here",
                )
                .into());
            }
            NominalG::Matrix { rows } => {
                if rows.len() != n || rows.iter().any(|r| r.len() != m) {
                    return Err(ConfigError::new(
                        "controller.nominal.rows",
                        format!("must be {n} rows (tracked coordinates) of {m} values (inputs)"),
                    )
                    .into());
                }
                let g: Vec<f64> = rows.iter().flatten().copied().collect();
                if g.iter().any(|v| !v.is_finite()) {
                    return Err(ConfigError::new("controller.nominal.rows", "contains NaN or infinity").into());
                }
                g
            }
        };
        if g0.iter().all(|v| *v == 0.0) {
            return Err(ConfigError::new("controller.nominal", "Ĝ_0 is zero: no input acts on the plant").into());
        }
        Ok(g0)
    }
}

/// `r`'s value, or `None` with its error pushed to `problems`.
fn keep<T>(r: Result<T, impl Into<CoreError>>, problems: &mut Vec<CoreError>) -> Option<T> {
    r.map_err(|e| problems.push(e.into())).ok()
}
