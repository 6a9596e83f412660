//! Positive-real learning kernels over trials, implemented as finite recursions.
//!
//! A kernel is a scalar sequence `F(l)`, `l = 0, 1, 2, ...` (trials back), written as a direct term plus a
//! sum of geometric modes:
//!
//! ```text
//! F(l) = d δ(l) + Σ_m c_m ρ_m^l        H(z) = Σ_l F(l) z^{-l} = d + Σ_m c_m z / (z − ρ_m)
//! ```
//!
//! The learning laws (7), (9), (10) need `Y(i) = Σ_{j≤i} F(i−j) X(j)` at every sample. Instead of a stored
//! history, each mode keeps a running sum `S_m(i) = ρ_m S_m(i−1) + X(i)`, so that
//!
//! ```text
//! Y(i) = F(0) X(i) + Σ_m c_m ρ_m S_m(i−1)
//! ```
//!
//! which also lets the current trial's term `X(i)` differ from what is stored for later trials (the
//! one-sample lead of the method). Memory: one running sum per mode.
//!
//! **Positive realness.** The laws' stability argument needs `H(z)` positive real with a pole at `z = 1`:
//! exactly one mode with `ρ = 1` and `c > 0`, every other `|ρ_m| < 1`, `F(0) > 0`, and
//! `Re H(e^{jω}) ≥ 0` for all `ω`. On the unit circle `Re z/(z − 1) = 1/2` and
//! `Re z/(z − ρ) = (1 − ρ cos ω) / (1 − 2ρ cos ω + ρ²)`, a monotone function of `cos ω`; the check evaluates
//! `Re H` on a dense grid of `cos ω ∈ [−1, 1]`. Pure accumulation (`F(l) = 1`) and PI-type kernels
//! (`F(0) = 1 + p`, `F(l>0) = 1`, `p ≥ −1/2`) pass; previous-trial-only kernels (`Γ/(z−1)`) fail, and so
//! does accumulation followed by a low-pass over trials with pole `a > 1/3` (`Re H → 1/2 − a/(1−a)` as
//! `ω → 0`; a weaker low-pass stays positive real and is accepted).

use serde::{Deserialize, Serialize};

use crate::error::KernelError;

/// Kernel choice in a configuration file. The gain `Γ` is configured separately (per state component);
/// the kernel is the normalised shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum KernelSpec {
    /// `F(l) = 1` for all `l`: `H(z) = z/(z−1)`.
    #[default]
    Accumulation,
    /// PI type: `F(0) = 1 + proportional`, `F(l>0) = 1`: `H(z) = p + z/(z−1)`; positive real for `p ≥ −1/2`.
    Pi {
        /// Proportional part `Γ_P / Γ_I`.
        proportional: f64,
    },
    /// General: direct term `d` plus modes `[c_m, ρ_m]`.
    Modes {
        /// Direct term `d`.
        #[serde(default)]
        direct: f64,
        /// Modes as `[c, ρ]` pairs.
        modes: Vec<[f64; 2]>,
    },
    /// Learns from previous trials only: `F(0) = 0`, `F(l>0) = 1`, `H(z) = 1/(z−1)`. Not positive real;
    /// present so that choosing it gives a clear error.
    PreviousTrial,
    /// Accumulation followed by a first-order low-pass over trials with pole `a`:
    /// `H(z) = z/(z−1) · (1−a) z/(z−a)`. Not positive real for the poles that make it a low-pass.
    LowPassAccumulation {
        /// Low-pass pole `a`, `0 < a < 1`.
        pole: f64,
    },
}

/// A validated positive-real kernel.
///
/// ```
/// use ilnn_core::{Kernel, KernelSpec};
/// let acc = Kernel::new(&KernelSpec::Accumulation).unwrap();
/// assert_eq!((acc.f(0), acc.f(7)), (1.0, 1.0)); // F(l) = 1: every past trial weighs the same
/// let pi = Kernel::new(&KernelSpec::Pi { proportional: 0.5 }).unwrap();
/// assert_eq!((pi.f(0), pi.f(1)), (1.5, 1.0));
/// // Learning from previous trials only is not positive real: refused with the reason.
/// assert!(Kernel::new(&KernelSpec::PreviousTrial).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Kernel {
    direct: f64,
    /// `(c_m, ρ_m)`.
    modes: Vec<(f64, f64)>,
}

impl Kernel {
    /// Build and check a kernel from its spec.
    pub fn new(spec: &KernelSpec) -> Result<Self, KernelError> {
        let (direct, modes): (f64, Vec<(f64, f64)>) = match spec {
            KernelSpec::Accumulation => (0.0, vec![(1.0, 1.0)]),
            KernelSpec::Pi { proportional } => (*proportional, vec![(1.0, 1.0)]),
            KernelSpec::Modes { direct, modes } => (*direct, modes.iter().map(|m| (m[0], m[1])).collect()),
            KernelSpec::PreviousTrial => (-1.0, vec![(1.0, 1.0)]),
            KernelSpec::LowPassAccumulation { pole } => {
                // (1−a) z² / ((z−1)(z−a)) = z/(z−1) − a z/(z−a).
                (0.0, vec![(1.0, 1.0), (-*pole, *pole)])
            }
        };
        Self::from_modes(direct, modes).map_err(|e| match (spec, e) {
            (KernelSpec::PreviousTrial, KernelError::NotPositiveReal { reason }) => KernelError::NotPositiveReal {
                reason: format!("it uses only previous trials (F(0) = 0), so Re H = −1/2 on the unit circle; {reason}"),
            },
            (_, e) => e,
        })
    }

    /// Build and check a kernel from `d` and `(c_m, ρ_m)`.
    pub fn from_modes(direct: f64, modes: Vec<(f64, f64)>) -> Result<Self, KernelError> {
        if !direct.is_finite() {
            return Err(KernelError::NonFinite { name: "direct" });
        }
        if modes.iter().any(|(c, r)| !c.is_finite() || !r.is_finite()) {
            return Err(KernelError::NonFinite { name: "modes" });
        }
        let unit: Vec<_> = modes.iter().filter(|(_, r)| *r == 1.0).collect();
        if unit.len() != 1 {
            return Err(KernelError::NotPositiveReal {
                reason: format!("it needs exactly one mode with ρ = 1 (the pole at z = 1), found {}", unit.len()),
            });
        }
        if unit[0].0 <= 0.0 {
            return Err(KernelError::NotPositiveReal {
                reason: format!("the mode at z = 1 has c = {} but needs c > 0", unit[0].0),
            });
        }
        if let Some((_, r)) = modes.iter().find(|(_, r)| *r != 1.0 && r.abs() >= 1.0) {
            return Err(KernelError::NotPositiveReal {
                reason: format!("mode with ρ = {r} lies on or outside the unit circle"),
            });
        }
        let k = Self { direct, modes };
        if k.f(0) <= 0.0 {
            return Err(KernelError::NotPositiveReal {
                reason: format!("F(0) = {} must be positive (a positive-definite kernel)", k.f(0)),
            });
        }
        let (min_re, at) = k.min_real_part();
        if min_re < -1e-12 {
            return Err(KernelError::NotPositiveReal {
                reason: format!("Re H(e^jω) reaches {min_re:.4} < 0 at ω = {at:.4} rad"),
            });
        }
        Ok(k)
    }

    /// `Re H(e^{jω})` for `ω ∈ (0, π]`.
    pub fn real_part(&self, omega: f64) -> f64 {
        let x = omega.cos();
        self.direct
            + self
                .modes
                .iter()
                .map(|&(c, r)| if r == 1.0 { 0.5 * c } else { c * (1.0 - r * x) / (1.0 - 2.0 * r * x + r * r) })
                .sum::<f64>()
    }

    fn min_real_part(&self) -> (f64, f64) {
        const GRID: usize = 8192;
        (0..=GRID)
            .map(|i| {
                // Uniform in cos ω from 1 (ω → 0⁺) to −1 (ω = π).
                let x = 1.0 - 2.0 * i as f64 / GRID as f64;
                let w = x.clamp(-1.0, 1.0).acos().max(1e-9);
                (self.real_part(w), w)
            })
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// The explicit kernel value `F(l)`.
    pub fn f(&self, l: usize) -> f64 {
        let d = if l == 0 { self.direct } else { 0.0 };
        d + self.modes.iter().map(|&(c, r)| c * r.powi(l as i32)).sum::<f64>()
    }

    /// Whether any mode decays (`ρ ≠ 1`), so that a zero input still changes the running sums.
    pub fn decays(&self) -> bool {
        self.modes.iter().any(|&(_, r)| r != 1.0)
    }

    /// Number of modes (running sums kept per learned quantity).
    pub fn modes(&self) -> usize {
        self.modes.len()
    }

    /// `Y = g · (F(0) X_now + Σ_m c_m ρ_m S_m)`, elementwise over a learned quantity of length `len`:
    /// `memory` holds the running sums `S_m(i−1)`, mode-major (`modes × len`). `x_now` may be `None` when
    /// the current trial's term is not applied (the `Ĝ` law). `gain` scales element `e` by `gain(e)`.
    #[inline]
    pub fn output(&self, memory: &[f64], x_now: Option<&[f64]>, gain: impl Fn(usize) -> f64, out: &mut [f64]) {
        let len = out.len();
        out.fill(0.0);
        for (m, &(c, r)) in self.modes.iter().enumerate() {
            let s = &memory[m * len..(m + 1) * len];
            let w = c * r;
            for (o, v) in out.iter_mut().zip(s) {
                *o += w * v;
            }
        }
        if let Some(x) = x_now {
            let f0 = self.f(0);
            for (o, v) in out.iter_mut().zip(x) {
                *o += f0 * v;
            }
        }
        for (e, o) in out.iter_mut().enumerate() {
            *o *= gain(e);
        }
    }

    /// Advance the running sums by one trial: `S_m ← ρ_m S_m + X`, where `x(e)` gives element `e` of `X`.
    #[inline]
    pub fn update(&self, memory: &mut [f64], len: usize, x: impl Fn(usize) -> f64) {
        for (m, &(_, r)) in self.modes.iter().enumerate() {
            let s = &mut memory[m * len..(m + 1) * len];
            for (e, v) in s.iter_mut().enumerate() {
                *v = r * *v + x(e);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn recursion_equals_sum(k: &Kernel) {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let xs: Vec<f64> = (0..40).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut mem = vec![0.0; k.modes()];
        for i in 0..xs.len() {
            let mut y = [0.0];
            k.output(&mem, Some(&xs[i..=i]), |_| 1.0, &mut y);
            let explicit: f64 = (0..=i).map(|j| k.f(i - j) * xs[j]).sum();
            assert!((y[0] - explicit).abs() < 1e-10, "trial {i}: {} vs {explicit}", y[0]);
            k.update(&mut mem, 1, |_| xs[i]);
        }
    }

    #[test]
    fn recursions_equal_explicit_sums() {
        recursion_equals_sum(&Kernel::new(&KernelSpec::Accumulation).unwrap());
        recursion_equals_sum(&Kernel::new(&KernelSpec::Pi { proportional: 0.8 }).unwrap());
        recursion_equals_sum(&Kernel::new(&KernelSpec::Pi { proportional: -0.5 }).unwrap());
        let modes = KernelSpec::Modes { direct: 0.1, modes: vec![[1.0, 1.0], [0.5, 0.6], [0.3, -0.4]] };
        recursion_equals_sum(&Kernel::new(&modes).unwrap());
    }

    #[test]
    fn accepts_the_positive_real_cases() {
        assert!(Kernel::new(&KernelSpec::Accumulation).is_ok());
        assert!(Kernel::new(&KernelSpec::Pi { proportional: 2.0 }).is_ok());
        assert!(Kernel::new(&KernelSpec::Pi { proportional: -0.5 }).is_ok()); // the boundary Γ_P = −Γ_I/2
        // A decaying positive mode adds a positive real part.
        assert!(Kernel::new(&KernelSpec::Modes { direct: 0.0, modes: vec![[1.0, 1.0], [2.0, 0.5]] }).is_ok());
    }

    #[test]
    fn rejects_the_others_and_says_why() {
        let e = Kernel::new(&KernelSpec::Pi { proportional: -0.51 }).unwrap_err().to_string();
        assert!(e.contains("not positive real") && e.contains("Re H"), "{e}");
        let e = Kernel::new(&KernelSpec::PreviousTrial).unwrap_err().to_string();
        assert!(e.contains("only previous trials"), "{e}");
        // Low-pass poles a > 1/3: Re H → 1/2 − a/(1−a) < 0 as ω → 0.
        for pole in [0.5, 0.9] {
            let e = Kernel::new(&KernelSpec::LowPassAccumulation { pole }).unwrap_err().to_string();
            assert!(e.contains("Re H") && e.contains("ω = 0.0"), "{e}");
        }
        let e = Kernel::new(&KernelSpec::Modes { direct: 0.0, modes: vec![[1.0, 0.9]] }).unwrap_err().to_string();
        assert!(e.contains("pole at z = 1"), "{e}");
        let e = Kernel::new(&KernelSpec::Modes { direct: 0.0, modes: vec![[1.0, 1.0], [1.0, 1.2]] }).unwrap_err();
        assert!(e.to_string().contains("outside the unit circle"));
        let e = Kernel::new(&KernelSpec::Pi { proportional: f64::NAN }).unwrap_err();
        assert_eq!(e, KernelError::NonFinite { name: "direct" });
    }

    #[test]
    fn real_part_by_hand() {
        // PI: Re H = p + 1/2 at every ω.
        let k = Kernel::new(&KernelSpec::Pi { proportional: 0.25 }).unwrap();
        for w in [0.1, 1.0, 3.0] {
            assert!((k.real_part(w) - 0.75).abs() < 1e-15);
        }
        // Low-pass with a = 0.5 at ω = π: 1/2 − 0.5·(1 + 0.5)/(1 + 1 + 0.25) = 1/2 − 1/3.
        let lp = Kernel { direct: 0.0, modes: vec![(1.0, 1.0), (-0.5, 0.5)] };
        assert!((lp.real_part(std::f64::consts::PI) - (0.5 - 1.0 / 3.0)).abs() < 1e-15);
        // A weak low-pass (a = 0.2 < 1/3) keeps Re H ≥ 1/2 − 0.2/0.8 > 0 and is accepted.
        assert!(Kernel::new(&KernelSpec::LowPassAccumulation { pole: 0.2 }).is_ok());
    }
}
