//! An analytic two-link arm in a vertical plane, for the core's own tests and as the reference model that
//! the MuJoCo arm is checked against.
//!
//! With the widely used parameterisation (Slotine & Li; J. Liu's RBF examples)
//!
//! ```text
//! M(q) = [ p1 + p2 + 2 p3 cos q2    p2 + p3 cos q2 ]
//!        [ p2 + p3 cos q2           p2             ]
//! C(q, q̇) q̇ = [ -p3 sin q2 (2 q̇1 q̇2 + q̇2²) ]
//!              [  p3 sin q2 q̇1²              ]
//! g(q) = [ p4 g cos q1 + p5 g cos(q1 + q2) ]
//!        [ p5 g cos(q1 + q2)               ]
//! M q̈ + C q̇ + g + D q̇ + F_c sgn(q̇) = τ
//! ```
//!
//! `q = 0` is the arm stretched out horizontally; positive angles raise it. For links of length `l_i`, mass
//! `m_i`, centre of mass `c_i` from the joint and inertia `I_i` about it:
//! `p1 = m1 c1² + m2 l1² + I1`, `p2 = m2 c2² + I2`, `p3 = m2 l1 c2`, `p4 = m1 c1 + m2 l1`, `p5 = m2 c2`.
//! The input is held over each sample period and integrated by `substeps` classic RK4 steps.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, PlantError};
use crate::problem::plant::{ArmDynamics, Plant, StepInfo, check_finite_input, check_finite_state, check_len};
use crate::problem::state_layout::StateLayout;

/// Parameters of [`TwoLinkArm`]. Units: SI (kg·m², kg·m, m/s², N·m·s/rad, N·m, s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TwoLinkParams {
    /// Inertial parameters `p = [p1 .. p5]`. Default `[2.9, 0.76, 0.87, 3.04, 0.87]`.
    pub p: [f64; 5],
    /// Gravitational acceleration `g`, m/s². Default 9.8.
    pub gravity: f64,
    /// Viscous friction per joint `D`, N·m·s/rad. Default 0.
    pub viscous: [f64; 2],
    /// Coulomb friction per joint `F_c`, N·m. Default 0.
    pub coulomb: [f64; 2],
    /// Sample period `T`, s. Default 0.001.
    pub sample_period: f64,
    /// RK4 sub-steps per sample. Default 1.
    pub substeps: usize,
}

impl Default for TwoLinkParams {
    fn default() -> Self {
        Self {
            p: [2.9, 0.76, 0.87, 3.04, 0.87],
            gravity: 9.8,
            viscous: [0.0; 2],
            coulomb: [0.0; 2],
            sample_period: 1e-3,
            substeps: 1,
        }
    }
}

impl TwoLinkParams {
    /// Check that every value is finite and physically meaningful.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let all = self.p.iter().chain(&self.viscous).chain(&self.coulomb).chain([&self.gravity]);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(ConfigError::new("plant", "every arm parameter must be finite"));
        }
        if !(self.sample_period.is_finite() && self.sample_period > 0.0) {
            return Err(ConfigError::new("plant.sample_period", "must be a positive number of seconds"));
        }
        if self.substeps == 0 {
            return Err(ConfigError::new("plant.substeps", "must be at least 1"));
        }
        let [p1, p2, p3, ..] = self.p;
        if !(p2 > 0.0 && p1 - p3.abs() * 2.0 > 0.0 && p1 * p2 - p3 * p3 > 0.0) {
            return Err(ConfigError::new("plant.p", "the mass matrix must be positive definite for every q2"));
        }
        Ok(())
    }
}

/// The analytic two-link arm as a [`Plant`] with state `[q1, q2, q̇1, q̇2]` and input `[τ1, τ2]`.
#[derive(Debug, Clone)]
pub struct TwoLinkArm {
    params: TwoLinkParams,
    x: [f64; 4],
}

impl TwoLinkArm {
    /// Build the arm; the state starts at zero.
    pub fn new(params: TwoLinkParams) -> Result<Self, ConfigError> {
        params.validate()?;
        Ok(Self { params, x: [0.0; 4] })
    }

    /// `M(q)` as a 2×2 row-major array.
    pub fn mass(&self, q: &[f64]) -> [f64; 4] {
        let [p1, p2, p3, ..] = self.params.p;
        let c2 = q[1].cos();
        let m12 = p2 + p3 * c2;
        [p1 + p2 + 2.0 * p3 * c2, m12, m12, p2]
    }

    /// `b(q, q̇) = C(q, q̇) q̇ + g(q)`.
    pub fn bias(&self, q: &[f64], qd: &[f64]) -> [f64; 2] {
        let [_, _, p3, p4, p5] = self.params.p;
        let g = self.params.gravity;
        let s2 = q[1].sin();
        let c12 = (q[0] + q[1]).cos();
        [
            -p3 * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) + p4 * g * q[0].cos() + p5 * g * c12,
            p3 * s2 * qd[0] * qd[0] + p5 * g * c12,
        ]
    }

    /// `ẋ = [q̇; M⁻¹ (τ − b − D q̇ − F_c sgn q̇)]`.
    fn derivative(&self, x: &[f64; 4], tau: &[f64]) -> [f64; 4] {
        let q = &x[0..2];
        let qd = &x[2..4];
        let m = self.mass(q);
        let b = self.bias(q, qd);
        let p = &self.params;
        let mut rhs = [0.0; 2];
        for j in 0..2 {
            rhs[j] = tau[j] - b[j] - p.viscous[j] * qd[j] - p.coulomb[j] * sign(qd[j]);
        }
        // Exact inverse of the symmetric positive-definite 2×2 mass matrix.
        let det = m[0] * m[3] - m[1] * m[2];
        let qdd0 = (m[3] * rhs[0] - m[1] * rhs[1]) / det;
        let qdd1 = (-m[2] * rhs[0] + m[0] * rhs[1]) / det;
        [qd[0], qd[1], qdd0, qdd1]
    }
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Plant for TwoLinkArm {
    fn state_dim(&self) -> usize {
        4
    }
    fn layout(&self) -> Option<StateLayout> {
        Some(StateLayout::joint_space(2))
    }

    fn input_dim(&self) -> usize {
        2
    }
    fn sample_period(&self) -> f64 {
        self.params.sample_period
    }
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        check_len("initial state", x0.len(), 4)?;
        check_finite_state(x0)?;
        self.x.copy_from_slice(x0);
        Ok(())
    }
    fn state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        check_len("input", u.len(), 2)?;
        check_finite_input(u)?;
        let h = self.params.sample_period / self.params.substeps as f64;
        for _ in 0..self.params.substeps {
            let x = self.x;
            let k1 = self.derivative(&x, u);
            let k2 = self.derivative(&axpy(&x, 0.5 * h, &k1), u);
            let k3 = self.derivative(&axpy(&x, 0.5 * h, &k2), u);
            let k4 = self.derivative(&axpy(&x, h, &k3), u);
            for i in 0..4 {
                self.x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        check_finite_state(&self.x)?;
        Ok(StepInfo::default())
    }
}

fn axpy(x: &[f64; 4], a: f64, d: &[f64; 4]) -> [f64; 4] {
    [x[0] + a * d[0], x[1] + a * d[1], x[2] + a * d[2], x[3] + a * d[3]]
}

impl ArmDynamics for TwoLinkArm {
    fn dof(&self) -> usize {
        2
    }
    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.mass(q));
    }
    fn bias_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.bias(q, qd));
    }
    fn as_plant(&mut self) -> Option<&mut dyn Plant> {
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_from_link_properties() {
        // Link 1: l = 1, m = 2.6, c = 0.5, I = 0.51; link 2: m = 1.74, c = 0.5, I = 0.325.
        let (l1, m1, c1, i1, m2, c2, i2) = (1.0, 2.6, 0.5, 0.51, 1.74, 0.5, 0.325);
        let p = [m1 * c1 * c1 + m2 * l1 * l1 + i1, m2 * c2 * c2 + i2, m2 * l1 * c2, m1 * c1 + m2 * l1, m2 * c2];
        let expect = TwoLinkParams::default().p;
        for (a, b) in p.iter().zip(expect) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn static_torque_holds_the_arm() {
        let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        let q = [0.3, -0.2];
        arm.reset(&[q[0], q[1], 0.0, 0.0]).unwrap();
        let tau = arm.bias(&q, &[0.0, 0.0]);
        // Hand value: g1 = 3.04·9.8·cos 0.3 + 0.87·9.8·cos 0.1.
        let g1 = 3.04 * 9.8 * 0.3f64.cos() + 0.87 * 9.8 * 0.1f64.cos();
        assert!((tau[0] - g1).abs() < 1e-12);
        for _ in 0..100 {
            arm.step(&tau).unwrap();
        }
        let mut x = [0.0; 4];
        arm.state(&mut x);
        assert!((x[0] - 0.3).abs() < 1e-12 && (x[1] + 0.2).abs() < 1e-12);
    }

    #[test]
    fn free_fall_energy_is_conserved() {
        let params = TwoLinkParams { substeps: 4, ..Default::default() };
        let mut arm = TwoLinkArm::new(params).unwrap();
        arm.reset(&[0.0, 0.0, 0.0, 0.0]).unwrap();
        let energy = |arm: &TwoLinkArm, x: &[f64; 4]| {
            let m = arm.mass(&x[0..2]);
            let [_, _, _, p4, p5] = arm.params.p;
            let kin = 0.5 * (m[0] * x[2] * x[2] + 2.0 * m[1] * x[2] * x[3] + m[3] * x[3] * x[3]);
            kin + 9.8 * (p4 * x[0].sin() + p5 * (x[0] + x[1]).sin())
        };
        let mut x = [0.0; 4];
        arm.state(&mut x);
        let e0 = energy(&arm, &x);
        for _ in 0..1000 {
            arm.step(&[0.0, 0.0]).unwrap();
        }
        arm.state(&mut x);
        assert!((energy(&arm, &x) - e0).abs() < 1e-6);
        assert!(x[0] < -0.5, "the arm falls under gravity");
    }
}
