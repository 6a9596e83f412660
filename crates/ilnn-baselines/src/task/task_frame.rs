//! What the task-space baselines share: the exact model's tracked frame at the measured state (`M`, `b`,
//! `J`, `J̇ q̇`) on preallocated storage, the dynamically consistent solves through `M` and
//! `Λ⁻¹ = J M⁻¹ Jᵀ`, and the posture a redundant arm's null-space term holds.
//!
//! In joint space (a model whose [`ArmDynamics::tracked_layout`] tracks the joints) `J = I`, `J̇ q̇ = 0`,
//! `Λ = M`, and there is no null space.

use nalgebra::linalg::Cholesky;
use nalgebra::{DMatrix, DVector};

use ilnn_core::coordinates::{Sign, per_coordinate};
use ilnn_core::error::{ConfigError, CoreError};
use ilnn_core::problem::plant::ArmDynamics;
use ilnn_core::problem::reference::Reference;
use ilnn_core::problem::state_layout::StateLayout;

/// How far below a baseline's task bandwidth `ω` its default null-space posture loop acts:
/// `ω_ns = ω / NULL_SPACE_SEPARATION`, a decade, so that it settles the redundant joints on a slower time
/// scale than the task's feedback (the ILNN's default null-space term uses the same separation).
pub const NULL_SPACE_SEPARATION: f64 = 10.0;

/// Checked settings of a task-space baseline ([`crate::Osc`], [`crate::TaskPd`]): one task gain pair per
/// tracked coordinate, the posture's gains one per joint (as given until the baseline is built on a model,
/// whose joints they are then checked against), in the units of the baseline's config.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSettings {
    /// `K_p` per tracked coordinate.
    pub kp: Vec<f64>,
    /// `K_d` per tracked coordinate.
    pub kd: Vec<f64>,
    /// `K_p⁰` of the posture, one or one per joint.
    pub null_kp: Vec<f64>,
    /// `K_d⁰` of the posture, one or one per joint.
    pub null_kd: Vec<f64>,
    /// `q_p`, rad (empty: the trial's start).
    pub posture: Vec<f64>,
}

impl TaskSettings {
    /// Check the gains of section `baselines.<section>` for `tracked` coordinates (every gain ≥ 0).
    pub(crate) fn check(
        section: &str,
        [kp, kd, null_kp, null_kd]: [&[f64]; 4],
        posture: &[f64],
        tracked: usize,
    ) -> Result<Self, ConfigError> {
        let key = |k: &str| format!("baselines.{section}.{k}");
        let joints = |k: &str, v: &[f64]| per_coordinate(&key(k), v, v.len().max(1), Sign::NonNegative);
        Ok(Self {
            kp: per_coordinate(&key("kp"), kp, tracked, Sign::NonNegative)?,
            kd: per_coordinate(&key("kd"), kd, tracked, Sign::NonNegative)?,
            null_kp: joints("null_kp", null_kp)?,
            null_kd: joints("null_kd", null_kd)?,
            posture: posture.to_vec(),
        })
    }

    /// The posture's gains as one per joint of a model of `m` joints.
    pub(crate) fn for_joints(mut self, section: &str, m: usize) -> Result<Self, ConfigError> {
        let key = |k: &str| format!("baselines.{section}.{k}");
        self.null_kp = per_coordinate(&key("null_kp"), &self.null_kp, m, Sign::NonNegative)?;
        self.null_kd = per_coordinate(&key("null_kd"), &self.null_kd, m, Sign::NonNegative)?;
        Ok(self)
    }
}

/// The exact model's tracked frame at the measured state, with its storage.
pub(crate) struct TaskFrame {
    model: Box<dyn ArmDynamics + Send>,
    /// The plant state's layout the model describes.
    pub layout: StateLayout,
    /// Tracked coordinates `n`.
    pub n: usize,
    /// Joints `m`.
    pub m: usize,
    /// `M(q)`, row-major `m × m`.
    pub mass: Vec<f64>,
    /// `b(q, q̇)`, N·m.
    pub bias: Vec<f64>,
    /// `J(q)`, row-major `n × m`.
    pub jac: Vec<f64>,
    /// `J̇ q̇`, m/s² (rad/s² in joint space).
    pub drift: Vec<f64>,
    /// The posture the null-space term holds, rad (taken at sample 0 of each trial unless given).
    pub posture: Vec<f64>,
    posture_given: bool,
    chol_m: Option<DMatrix<f64>>,
    chol_l: Option<DMatrix<f64>>,
    /// `M⁻¹ Jᵀ`, `m × n`.
    minv_jt: DMatrix<f64>,
    rhs_n: DVector<f64>,
}

impl TaskFrame {
    /// Around `model` for `reference` (its tracked coordinates are the model's), holding `posture` (rad per
    /// joint; empty: the posture at sample 0 of each trial). `key` names the posture's config key.
    pub fn new(
        model: Box<dyn ArmDynamics + Send>,
        reference: &Reference,
        posture: &[f64],
        key: &str,
    ) -> Result<Self, CoreError> {
        let layout = model.tracked_layout();
        let (n, m) = (layout.tracked(), model.dof());
        if n != reference.tracked {
            return Err(CoreError::Dimension(format!(
                "the model tracks {n} coordinates, the reference {}",
                reference.tracked
            )));
        }
        if !posture.is_empty() && (posture.len() != m || posture.iter().any(|v| !v.is_finite())) {
            return Err(ConfigError::new(key, format!("needs one finite angle per joint ({m}), rad, or none")).into());
        }
        Ok(Self {
            model,
            layout,
            n,
            m,
            mass: vec![0.0; m * m],
            bias: vec![0.0; m],
            jac: vec![0.0; n * m],
            drift: vec![0.0; n],
            posture: if posture.is_empty() { vec![0.0; m] } else { posture.to_vec() },
            posture_given: !posture.is_empty(),
            chol_m: Some(DMatrix::zeros(m, m)),
            chol_l: Some(DMatrix::zeros(n, n)),
            minv_jt: DMatrix::zeros(m, n),
            rhs_n: DVector::zeros(n),
        })
    }

    /// Whether there is a null space to hold a posture in (`m > n`).
    pub fn redundant(&self) -> bool {
        self.m > self.n
    }

    /// `J` and `J̇ q̇` at the joints of state `x`, and `M`, `b` `with_dynamics`; at sample `k = 0` the
    /// posture, unless given.
    pub fn update(&mut self, k: usize, x: &[f64], with_dynamics: bool) {
        let (q, qd) = (self.layout.joint_positions(x), self.layout.joint_rates(x));
        if k == 0 && !self.posture_given {
            self.posture.copy_from_slice(q);
        }
        if with_dynamics {
            self.model.dynamics(q, qd, &mut self.mass, &mut self.bias);
        }
        self.model.tracked_jacobian(q, qd, &mut self.jac, &mut self.drift);
    }

    /// Factor `M` and `Λ⁻¹ = J M⁻¹ Jᵀ` (Cholesky, in place); `false` when either is not positive definite.
    pub fn factor(&mut self) -> bool {
        let (n, m) = (self.n, self.m);
        let mut mm = self.chol_m.take().unwrap_or_else(|| DMatrix::zeros(m, m));
        mm.copy_from_slice(&self.mass); // symmetric: row- and column-major agree
        let Some(ch) = Cholesky::new(mm) else {
            self.chol_m = Some(DMatrix::zeros(m, m));
            return false;
        };
        for r in 0..n {
            for c in 0..m {
                self.minv_jt[(c, r)] = self.jac[r * m + c];
            }
        }
        ch.solve_mut(&mut self.minv_jt);
        self.chol_m = Some(ch.unpack());
        let mut l = self.chol_l.take().unwrap_or_else(|| DMatrix::zeros(n, n));
        for a in 0..n {
            for b in 0..n {
                l[(a, b)] = (0..m).map(|c| self.jac[a * m + c] * self.minv_jt[(c, b)]).sum();
            }
        }
        match Cholesky::new(l) {
            Some(ch) => {
                self.chol_l = Some(ch.unpack()); // L, lower triangle
                true
            }
            None => {
                self.chol_l = Some(DMatrix::zeros(n, n));
                false
            }
        }
    }

    /// `v ← Λ v` (after [`TaskFrame::factor`]): solve `Λ⁻¹ F = v` by the factor `L Lᵀ` of `Λ⁻¹`.
    pub fn apply_lambda(&mut self, v: &mut [f64]) {
        let l = self.chol_l.as_ref().expect("factored");
        self.rhs_n.copy_from_slice(v);
        l.solve_lower_triangular_mut(&mut self.rhs_n);
        l.tr_solve_lower_triangular_mut(&mut self.rhs_n);
        v.copy_from_slice(self.rhs_n.as_slice());
    }

    /// `w ← (M⁻¹ Jᵀ)ᵀ t = J M⁻¹ t` for a joint torque `t`, into `w` (length `n`).
    pub fn j_minv(&self, t: &[f64], w: &mut [f64]) {
        for (r, wr) in w.iter_mut().enumerate() {
            *wr = (0..self.m).map(|c| self.minv_jt[(c, r)] * t[c]).sum();
        }
    }

    /// `τ += Jᵀ f` for a task force `f`.
    pub fn add_jt(&self, f: &[f64], tau: &mut [f64]) {
        for (c, t) in tau.iter_mut().enumerate() {
            *t += (0..self.n).map(|r| self.jac[r * self.m + c] * f[r]).sum::<f64>();
        }
    }
}

/// The task-space baselines' hand-worked test arm.
#[cfg(test)]
pub(crate) mod tests {
    use ilnn_core::plants::analytic::TwoLinkArm;
    use ilnn_core::problem::plant::ArmDynamics;
    use ilnn_core::problem::state_layout::StateLayout;

    /// A planar arm of two unit links tracked at its tip's `x` only (`n = 1 < m = 2`), with the analytic
    /// arm's dynamics: `y = cos q1 + cos(q1 + q2)`.
    pub(crate) struct TipX(pub(crate) TwoLinkArm);
    impl ArmDynamics for TipX {
        fn dof(&self) -> usize {
            2
        }
        fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
            self.0.mass_matrix(q, out)
        }
        fn bias_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
            self.0.bias_forces(q, qd, out)
        }
        fn tracked_layout(&self) -> StateLayout {
            StateLayout::task_space(1, 2)
        }
        fn tracked_jacobian(&mut self, q: &[f64], qd: &[f64], jac: &mut [f64], drift: &mut [f64]) {
            let (s1, s12, c1, c12) = (q[0].sin(), (q[0] + q[1]).sin(), q[0].cos(), (q[0] + q[1]).cos());
            jac.copy_from_slice(&[-s1 - s12, -s12]);
            let w12 = qd[0] + qd[1];
            drift[0] = -c1 * qd[0] * qd[0] - c12 * w12 * w12;
        }
    }
}
