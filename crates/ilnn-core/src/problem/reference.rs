//! Desired trajectories `x_d(t_k)`, sampled at `t_k = k T`.
//!
//! For an arm the desired state is `x_d = [q_d; q̇_d]`. The ILNN uses only these samples: it never needs the
//! derivative of the desired velocity (the desired acceleration), which it learns as `x̂̇_d` instead.

use serde::{Deserialize, Serialize};

use crate::error::CoreError;

/// A sampled desired trajectory of an arm: `N + 1` samples of `q_d` and `q̇_d` (`k = 0 ..= N`), with
/// `N` control intervals of `T` seconds. The trial applies `u(0) .. u(N-1)` and measures `x(0) .. x(N)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Sample period `T`, s.
    pub period: f64,
    /// Number of tracked coordinates `n` (the joints in joint space, the task axes in task space). Written
    /// `dof` in files (checkpoints keep that name).
    #[serde(rename = "dof")]
    pub tracked: usize,
    /// `q_d(t_k)`, row-major `(N + 1) × tracked`, rad (or m for slide joints).
    pub q: Vec<f64>,
    /// `q̇_d(t_k)`, row-major `(N + 1) × tracked`, rad/s.
    pub qd: Vec<f64>,
}

impl Reference {
    /// Number of control intervals `N` (one local network per interval).
    pub fn intervals(&self) -> usize {
        self.q.len() / self.tracked - 1
    }
    /// `q_d(t_k)`.
    pub fn q_at(&self, k: usize) -> &[f64] {
        &self.q[k * self.tracked..(k + 1) * self.tracked]
    }
    /// `q̇_d(t_k)`.
    pub fn qd_at(&self, k: usize) -> &[f64] {
        &self.qd[k * self.tracked..(k + 1) * self.tracked]
    }
    /// `q̇_d` at the reference's fastest sample (the largest `‖q̇_d(t_k)‖`, the first of equals): the rates a
    /// linearisation of the plant moves at, so that joint friction slides.
    ///
    /// ```
    /// use ilnn_core::Reference;
    /// let r = Reference { period: 0.1, tracked: 2, q: vec![0.0; 6], qd: vec![0.0, 0.0, 1.0, -2.0, 0.5, 0.5] };
    /// assert_eq!(r.peak_velocity(), [1.0, -2.0]);
    /// ```
    pub fn peak_velocity(&self) -> &[f64] {
        let speed = |k: usize| self.qd_at(k).iter().map(|v| v * v).sum::<f64>();
        let fastest = (0..=self.intervals()).max_by(|a, b| speed(*a).total_cmp(&speed(*b))).unwrap_or(0);
        self.qd_at(fastest)
    }
    /// The desired state `x_d(t_k) = [q_d; q̇_d]` written into `out` (length `2·tracked`).
    pub fn state_at(&self, k: usize, out: &mut [f64]) {
        out[..self.tracked].copy_from_slice(self.q_at(k));
        out[self.tracked..].copy_from_slice(self.qd_at(k));
    }
    /// Make the velocity samples consistent with a plant whose sampled kinematics are
    /// `q(k+1) − q(k) = T [(1 − c) q̇(k) + c q̇(k+1)]` (see [`crate::Plant::velocity_weight`]): keeping
    /// `q̇_d(0)`, `q̇_d(k+1) = ((q_d(k+1) − q_d(k))/T − (1 − c) q̇_d(k)) / c`. With `c = 1/2` (exact integration
    /// of a held acceleration, as RK4 gives) the analytic velocities already satisfy this to `O(T³)` and
    /// nothing changes; for `c ∈ (1/2, 1]` (MuJoCo's Euler-family integrators) the recursion is stable and
    /// removes the `O(T q̈_d)` mismatch that would hold the composite error near `T q̈_d/(2Λ)`.
    ///
    /// ```
    /// use ilnn_core::Reference;
    /// // q_d = t² sampled at T = 0.1: with c = 1 (backward differences) q̇_d(k) = (q_d(k) − q_d(k−1))/T.
    /// let t = 0.1;
    /// let q: Vec<f64> = (0..5).map(|k| (k as f64 * t).powi(2)).collect();
    /// let qd: Vec<f64> = (0..5).map(|k| 2.0 * k as f64 * t).collect();
    /// let mut r = Reference { period: t, tracked: 1, q: q.clone(), qd };
    /// r.make_velocity_consistent(1.0);
    /// for k in 1..5 {
    ///     assert!((r.qd[k] - (q[k] - q[k - 1]) / t).abs() < 1e-12);
    /// }
    /// ```
    pub fn make_velocity_consistent(&mut self, c: f64) {
        if !(c > 0.5 && c <= 1.0) {
            return;
        }
        let (n, t) = (self.tracked, self.period);
        for k in 0..self.intervals() {
            for j in 0..n {
                let dq = (self.q[(k + 1) * n + j] - self.q[k * n + j]) / t;
                self.qd[(k + 1) * n + j] = (dq - (1.0 - c) * self.qd[k * n + j]) / c;
            }
        }
    }

    /// `q̈_d(t_k)` by central differences of `q̇_d` (one-sided at the ends) into `out`. Only model-based and
    /// time-domain baselines use it; the ILNN never does.
    pub fn qdd_at(&self, k: usize, out: &mut [f64]) {
        central_difference(&self.qd, self.tracked, self.period, k, out);
    }

    /// Build from position samples only: velocities by central differences (one-sided at the ends).
    pub fn from_positions(period: f64, dof: usize, q: Vec<f64>) -> Result<Self, CoreError> {
        let rows = q.len() / dof.max(1);
        if dof == 0 || rows < 2 || rows * dof != q.len() {
            return Err(CoreError::Reference(format!(
                "need at least 2 samples of {dof} joints, got {} values",
                q.len()
            )));
        }
        let mut qd = vec![0.0; q.len()];
        for (k, out) in qd.chunks_exact_mut(dof).enumerate() {
            central_difference(&q, dof, period, k, out);
        }
        let r = Self { period, tracked: dof, q, qd };
        r.validate()?;
        Ok(r)
    }

    /// Check finiteness and shapes.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(CoreError::Reference("the sample period must be positive".into()));
        }
        if self.tracked == 0
            || self.q.len() != self.qd.len()
            || !self.q.len().is_multiple_of(self.tracked)
            || self.q.len() < 2 * self.tracked
        {
            return Err(CoreError::Reference("q and q̇ must hold the same number (≥ 2) of full samples".into()));
        }
        if let Some(i) = self.q.iter().chain(&self.qd).position(|v| !v.is_finite()) {
            return Err(CoreError::Reference(format!("value {i} of the reference is not finite")));
        }
        Ok(())
    }
}

/// The derivative at sample `k` of `v` (row-major samples of `dof` values, sample period `period`) into `out`:
/// central differences `(v_{k+1} − v_{k−1}) / 2T`, one-sided at the ends. Needs at least two samples.
fn central_difference(v: &[f64], dof: usize, period: f64, k: usize, out: &mut [f64]) {
    let last = v.len() / dof - 1;
    let (a, b, h) = match k {
        0 => (0, 1, period),
        _ if k >= last => (last - 1, last, period),
        _ => (k - 1, k + 1, 2.0 * period),
    };
    for j in 0..dof {
        out[j] = (v[b * dof + j] - v[a * dof + j]) / h;
    }
}
