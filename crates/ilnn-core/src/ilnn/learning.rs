//! The accumulation laws (7), (9), (10), the `Ĝ` projection and the null-space term of one local network.

use nalgebra::DMatrix;

use crate::error::CoreError;
use crate::ilnn::law::{clamp_singular_values, weighted_pseudo_inverse};

use super::controller::Ilnn;
use super::state::g_direction;

impl Ilnn {
    /// `ẽ = C e` for the formulation.
    pub(super) fn tracked_error(&mut self) {
        let dof = self.s.tracked;
        if self.s.composite {
            for j in 0..dof {
                self.et[j] = self.e[dof + j] + self.s.lambda[j] * self.e[j];
            }
        } else {
            self.et.copy_from_slice(&self.e);
        }
    }

    /// `Ĝ_k(x)` (row-major `n × m`) into `self.gmat` from the weights and `phi`.
    pub(super) fn eval_g(&mut self, k: usize) {
        let (n, m, l) = (self.s.n, self.s.m, self.state.basis_len);
        let size = n * l * m;
        let w = &mut self.wpast[..size];
        self.s.kernel_g.output(
            &self.state.wg[k * self.state.modes[2] * size..(k + 1) * self.state.modes[2] * size],
            None,
            |_| 1.0,
            w,
        );
        let off = &self.state.g_offset[k * size..(k + 1) * size];
        for r in 0..n {
            let gr = self.s.gamma_g[r];
            for b in 0..m {
                let mut s = 0.0;
                for a in 0..l {
                    let idx = (r * l + a) * m + b;
                    s += self.phi[a] * (off[idx] - gr * w[idx]);
                }
                self.gmat[r * m + b] = s;
            }
        }
    }

    /// Recompute the cached pseudo-inverse of network `k` (state-independent basis).
    pub(super) fn refresh_pinv(&mut self, k: usize) {
        let (n, m) = (self.s.n, self.s.m);
        self.eval_g(k);
        let g = DMatrix::from_row_slice(n, m, &self.gmat);
        let p = weighted_pseudo_inverse(&g, &self.s.input_scale, self.s.config.pinv_threshold);
        if let Some(c) = &mut self.cache {
            for b in 0..m {
                for r in 0..n {
                    c.pinv[k * m * n + b * n + r] = p[(b, r)];
                }
            }
            c.valid[k] = true;
        }
    }

    /// Learning update of network `k` with dead-zoned error `etd` (at `k + lead`), and the `φ`, `u` of
    /// the control at `k`.
    pub(super) fn learn(&mut self, k: usize, use_prev: bool) {
        let decays = self.s.kernel.decays() || self.s.kernel_f.decays() || self.s.kernel_g.decays();
        if !decays && self.etd.iter().all(|v| *v == 0.0) {
            return;
        }
        let held = self.hold_windup(k, use_prev);
        self.notes.windup_held += usize::from(held);
        self.notes.learned_samples += 1;
        let (n, m, l) = (self.s.n, self.s.m, self.state.basis_len);
        let modes = self.state.modes;
        let (phi, u) = if use_prev { (&self.prev_phi, &self.prev_u) } else { (&self.phi, &self.prev_u) };
        // The safeguard's step of each coordinate (empty: the configured step), on its dead-zoned error.
        let (etd, step) = (if held { &self.etd_held } else { &self.etd }, &self.state.learn_step);
        let etd = |r: usize| if step.is_empty() { etd[r] } else { step[r] * etd[r] };
        self.s.kernel.update(&mut self.state.xdot[k * modes[0] * n..(k + 1) * modes[0] * n], n, etd);
        self.s.kernel_f.update(&mut self.state.wf[k * modes[1] * n * l..(k + 1) * modes[1] * n * l], n * l, |i| {
            etd(i / l) * phi[i % l]
        });
        let learn_g = self.s.gamma_g.iter().any(|g| *g > 0.0);
        if learn_g {
            let zero_rows = &self.s.zero_rows;
            let size = n * l * m;
            self.s.kernel_g.update(&mut self.state.wg[k * modes[2] * size..(k + 1) * modes[2] * size], size, |i| {
                let r = i / (l * m);
                if zero_rows[r] { 0.0 } else { etd(r) * phi[(i / m) % l] * u[i % m] }
            });
            self.project_g(k);
        }
        self.state.updates[k] += 1;
    }

    /// `u += (I − Ĝ⁺Ĝ)(K_p ⊙ (q_0 − q) − K_d ⊙ q̇)`, with `q`, `q̇` after the tracked state in `x`.
    pub(super) fn null_space_term(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let (n, m) = (self.s.n, self.s.m);
        let off = 2 * self.s.tracked;
        if x.len() < off + 2 * m {
            return Err(CoreError::Dimension(format!(
                "controller.null_space needs the joint state after the tracked state ({} values), the plant gives {}; use a task-space plant",
                off + 2 * m,
                x.len()
            )));
        }
        let Some((posture, kp, kd)) = self.s.null_space.as_mut() else { return Ok(()) };
        if posture.is_empty() {
            // The rest posture defaults to the first measured one (every trial starts there).
            posture.extend_from_slice(&x[off..off + m]);
        }
        for j in 0..m {
            self.u0[j] = kp[j] * (posture[j] - x[off + j]) - kd[j] * x[off + m + j];
        }
        // Ĝ u0, then u0 − Ĝ⁺ Ĝ u0.
        self.eval_g(k);
        for r in 0..n {
            self.w[r] = (0..m).map(|b| self.gmat[r * m + b] * self.u0[b]).sum();
        }
        self.apply_input_map(k);
        for j in 0..m {
            u[j] += self.u0[j] - self.du[j];
        }
        Ok(())
    }

    /// Projection: clamp the singular values of `Ĝ_k(x_d)` into the band, correcting `Ŵ_l(init)`.
    pub(super) fn project_g(&mut self, k: usize) {
        let (n, m, l) = (self.s.n, self.s.m, self.state.basis_len);
        self.reference.state_at(k, &mut self.xr);
        self.basis.eval(&self.xr, &self.xr, &mut self.phi);
        self.eval_g(k);
        let before = DMatrix::from_row_slice(n, m, &self.gmat);
        let mut after = before.clone();
        let [lo, hi] = self.s.config.sv_band;
        if clamp_singular_values(&mut after, lo, hi, &self.s.zero_rows) {
            self.notes.sv_clamped += 1;
            // wpast is free here: it holds the direction d with φ_k(x_d)·d = 1.
            let dir = &mut self.wpast[..l];
            g_direction(self.basis.as_ref(), &self.xr, &mut self.phi, dir);
            let off = &mut self.state.g_offset[k * n * l * m..(k + 1) * n * l * m];
            for r in 0..n {
                for b in 0..m {
                    let d = after[(r, b)] - before[(r, b)];
                    for a in 0..l {
                        off[(r * l + a) * m + b] += d * dir[a];
                    }
                }
            }
        }
        if let Some(c) = &mut self.cache {
            c.valid[k] = false;
        }
    }
}
