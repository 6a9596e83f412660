//! Anti-windup of the learning at the inputs' limits: conditional integration (not in the paper).
//!
//! The paper's laws accumulate the dead-zoned error whatever the plant did with the input. Where a motor
//! clips the law's torque and the error it leaves cannot be removed (a joint at its range, a motion the
//! motors cannot do, a loop that has lost the path), accumulating it winds `x̂̇_d` and `f̂` up without end: a
//! task near a joint limit commanded 10³–10⁵ times the motor's limit. Where the other inputs can still remove
//! it, learning through the clip is what removes it (the kitchen Franka's tip clips one motor at twice its
//! limit for a few samples of every trial and learns to its floor). So the measured trials decide: the update
//! of network `k` loses the part that would move an input further past the limit it was clipped at when
//! applied at `k`, and keeps the rest, only where that sample's error has not fallen since the first of the
//! trials in a row in which its update did so (that first trial learns as the paper does):
//!
//! ```text
//! Δv   = c ⊙ ẽ_Δ,   c_r = s_r (F(1) Γ_r + F_f(1) Γ_f,r ‖φ_k‖²)   (the next trial's change of v at k)
//! Δu   = P Δv,      P = S (Ĝ_k S)⁺                               (and of u)
//! W    = {j : (u_j > u_hi,j ∧ Δu_j > 0) ∨ (u_j < u_lo,j ∧ Δu_j < 0)}
//! hold ⇔ W ≠ ∅  ∧  ‖ẽ_Δ(k)‖ ≥ ‖ẽ_Δ(k)‖ in the first of the trials in a row with W ≠ ∅ at k
//! Δv  ← Δv − Π_W Δv,   Π_W the projection onto the span of P's rows j ∈ W   (so Δu_j = 0 there)
//! ```
//!
//! The projection is repeated (at most `m` times) while the projected update winds another clipped input,
//! and learned as `ẽ_Δ,r = Δv_r / c_r`. `s_r` is the safeguard's step, `F(1)`, `F_f(1)` the kernels' weight of
//! one trial back. A run that never reaches a limit, or whose clipped samples keep improving, is the paper's
//! bit for bit. The limits are the plant's ([`Ilnn::set_input_limits`]); `controller.anti_windup = false`
//! turns this off.

use super::controller::{Ilnn, InputLimits};

impl Ilnn {
    /// Hold the part of the learning that would push an input further past these limits (`(low, high)` per
    /// input, as [`crate::Plant::input_limits`] gives them) where the error it leaves does not fall from trial
    /// to trial (`controller.anti_windup`, on by default; the module doc). Without limits nothing is held.
    ///
    /// ```
    /// use ilnn_core::{Controller, Ilnn, IlnnConfig, Reference};
    /// // One joint, a reference far ahead: the law asks for more than the ±0.5 N·m motor gives, and the
    /// // joint (held by its limit) does not move whatever it is given.
    /// let r = Reference::from_positions(1e-3, 1, vec![0.0, 1.0, 2.0]).unwrap();
    /// let mut ilnn = Ilnn::new(IlnnConfig::default().validate(1, 1).unwrap(), &r).unwrap();
    /// ilnn.set_input_limits(&[(-0.5, 0.5)]);
    /// let mut trial = |i: usize, ilnn: &mut Ilnn| {
    ///     let mut u = [0.0];
    ///     ilnn.begin_trial(i).unwrap();
    ///     ilnn.control(0, &[0.0, 0.0], &mut u).unwrap();
    ///     ilnn.control(1, &[0.0, 0.0], &mut u).unwrap();
    ///     assert!(u[0] > 0.5);
    ///     ilnn.end_trial(2, &[0.0, 0.0]).unwrap()
    /// };
    /// assert_eq!(trial(0, &mut ilnn).windup_held, 0); // the first clipped trial learns as the paper does
    /// let learned = ilnn.state().xdot.clone();
    /// assert_eq!(trial(1, &mut ilnn).windup_held, 2); // its error did not fall: nothing more is accumulated
    /// assert_eq!(ilnn.state().xdot, learned);
    /// ```
    ///
    /// # Panics
    /// If `limits` does not have one pair per input.
    pub fn set_input_limits(&mut self, limits: &[(f64, f64)]) {
        assert_eq!(limits.len(), self.s.m, "one (low, high) pair per input");
        self.limits =
            Some(InputLimits { lo: limits.iter().map(|l| l.0).collect(), hi: limits.iter().map(|l| l.1).collect() });
        self.keep_windup_evidence();
    }

    /// Size the anti-windup's per-network evidence (`IlnnState::windup_error`) where limits are set, so that
    /// the per-sample path never allocates.
    pub(super) fn keep_windup_evidence(&mut self) {
        if self.limits.is_some() && self.s.config.anti_windup && self.state.windup_error.is_empty() {
            self.state.windup_error = vec![0.0; self.state.samples];
        }
    }

    /// Where the update of network `k` would wind an input up past the limit it was clipped at, its dead-zoned
    /// error with that part projected out, into `etd_held` (see the module doc); `false` (and nothing
    /// written) where no input winds up. Reads `etd`, `prev_u` (the input applied at `k`) and `prev_phi`
    /// (when `use_prev`) or `phi`; uses `w`, `du`, `gmat`, `g_scratch` and `windup_rows` as scratch;
    /// allocation-free.
    pub(super) fn hold_windup(&mut self, k: usize, use_prev: bool) -> bool {
        let Some(lim) = self.limits.as_ref().filter(|_| self.s.config.anti_windup) else { return false };
        let past = |(j, u): (usize, &f64)| *u > lim.hi[j] || *u < lim.lo[j];
        if !self.prev_u.iter().enumerate().any(past) {
            return false;
        }
        let (n, m) = (self.s.n, self.s.m);
        let phi = if use_prev { &self.prev_phi } else { &self.phi };
        let p2: f64 = phi.iter().map(|p| p * p).sum();
        let (f1, ff1) = (self.s.kernel.f(1), self.s.kernel_f.f(1));
        let step = &self.state.learn_step;
        // `c` in `etd_held` until the projected error replaces it.
        for r in 0..n {
            let s = if step.is_empty() { 1.0 } else { step[r] };
            self.etd_held[r] = s * (f1 * self.s.gamma[r] + ff1 * self.s.gamma_f[r] * p2);
            self.w[r] = self.etd_held[r] * self.etd[r];
        }
        self.input_map(k);
        if !self.winds_up_and_stalls(k) {
            return false;
        }
        self.windup_taken.fill(false);
        // Orthonormal rows of P for the inputs that wind up, Gram–Schmidt in `windup_rows`.
        let mut rows = 0;
        for _ in 0..m {
            self.apply_input_map(k);
            let Some(j) = (0..m).find(|&j| !self.windup_taken[j] && self.winds(j)) else { break };
            self.windup_taken[j] = true;
            if !self.add_row(k, j, rows) {
                continue;
            }
            rows += 1;
            let d = &self.windup_rows[(rows - 1) * n..rows * n];
            let dot: f64 = d.iter().zip(&self.w).map(|(a, b)| a * b).sum();
            self.w.iter_mut().zip(d).for_each(|(w, d)| *w -= dot * d);
        }
        if rows == 0 {
            return false;
        }
        for r in 0..n {
            let c = self.etd_held[r];
            self.etd_held[r] = if c > 0.0 { self.w[r] / c } else { self.etd[r] };
        }
        true
    }

    /// Whether input `j`, applied past its limit at the sample being learned (`prev_u`), would be pushed
    /// further past it by the update's `du`.
    fn winds(&self, j: usize) -> bool {
        let (u, du) = (self.prev_u[j], self.du[j]);
        self.limits.as_ref().is_some_and(|l| (u > l.hi[j] && du > 0.0) || (u < l.lo[j] && du < 0.0))
    }

    /// Whether the update in `w` winds a clipped input up (after [`Ilnn::input_map`]) and network `k`'s error
    /// has not fallen since the first of the trials in a row in which it did (whose `‖ẽ_Δ‖` it records in
    /// `IlnnState::windup_error`, and clears in a trial in which it does not).
    fn winds_up_and_stalls(&mut self, k: usize) -> bool {
        self.apply_input_map(k);
        if !(0..self.s.m).any(|j| self.winds(j)) {
            if let Some(e) = self.state.windup_error.get_mut(k) {
                *e = 0.0;
            }
            return false;
        }
        let now = self.etd.iter().map(|e| e * e).sum::<f64>().sqrt();
        let Some(first) = self.state.windup_error.get_mut(k) else { return false };
        if *first == 0.0 {
            *first = now;
            return false;
        }
        now >= *first
    }

    /// Make network `k`'s input map `P = S (Ĝ_k S)⁺` available: the cached pseudo-inverse (refreshed when
    /// stale), or `Ĝ_k` in `gmat` for the damped solve.
    fn input_map(&mut self, k: usize) {
        if self.cache.is_some() {
            if !self.cache.as_ref().is_some_and(|c| c.valid[k]) {
                self.refresh_pinv(k);
            }
        } else {
            self.eval_g(k);
        }
    }

    /// `du = P w`, `P = S (Ĝ_k S)⁺` of network `k`: its cached pseudo-inverse (valid: after
    /// [`Ilnn::input_map`] or the control at `k`), or the damped solve on `Ĝ_k` in `gmat`. Allocation-free.
    pub(super) fn apply_input_map(&mut self, k: usize) {
        let (n, m) = (self.s.n, self.s.m);
        match &self.cache {
            Some(c) => {
                let p = &c.pinv[k * m * n..(k + 1) * m * n];
                for b in 0..m {
                    self.du[b] = (0..n).map(|r| p[b * n + r] * self.w[r]).sum();
                }
            }
            None => {
                let scale = &self.s.input_scale;
                let (g, scratch, w, du) = (&self.gmat, &mut self.g_scratch, &self.w, &mut self.du);
                crate::ilnn::law::damped_weighted(&mut self.damped, g, scale, scratch, w, du);
            }
        }
    }

    /// Row `j` of network `k`'s input map, orthogonalised against the `rows` rows already in `windup_rows`
    /// and normalised into the next slot; `false` when nothing of it is left (a row those span already).
    fn add_row(&mut self, k: usize, j: usize, rows: usize) -> bool {
        let (n, m) = (self.s.n, self.s.m);
        let (done, next) = self.windup_rows.split_at_mut(rows * n);
        let row = &mut next[..n];
        match &self.cache {
            Some(c) => row.copy_from_slice(&c.pinv[k * m * n + j * n..k * m * n + (j + 1) * n]),
            None => {
                // Row j of the damped P: Pᵀ e_j = (column r of P) read off as P e_r for each r.
                for r in 0..n {
                    self.w_unit.fill(0.0);
                    self.w_unit[r] = 1.0;
                    let scale = &self.s.input_scale;
                    let (g, scratch) = (&self.gmat, &mut self.g_scratch);
                    crate::ilnn::law::damped_weighted(
                        &mut self.damped,
                        g,
                        scale,
                        scratch,
                        &self.w_unit,
                        &mut self.du_unit,
                    );
                    row[r] = self.du_unit[j];
                }
            }
        }
        let size = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        for d in done.chunks(n) {
            let dot: f64 = d.iter().zip(row.iter()).map(|(a, b)| a * b).sum();
            row.iter_mut().zip(d).for_each(|(r, d)| *r -= dot * d);
        }
        let left = row.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(left > 1e-12 * size && left > 0.0) {
            return false;
        }
        row.iter_mut().for_each(|r| *r /= left);
        true
    }
}
