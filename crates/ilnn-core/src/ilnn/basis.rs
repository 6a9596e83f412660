//! Basis functions `φ_k(x) ∈ R^L` of the local networks, one network per sample `k`, local to the reference
//! point `x_d(t_k)`.
//!
//! `f̂_k(x) = Ŵ_f[k] φ_k(x)` and row `l` of `Ĝ_k(x)` is `φ_k(x)ᵀ Ŵ_l[k]` (paper eq. (4)).

use serde::{Deserialize, Serialize};

use crate::coordinates::{Sign, per_coordinate};
use crate::error::ConfigError;

/// A basis of a local network. Implement it to bring your own approximator; it must be deterministic and
/// must not allocate in [`Basis::eval`].
pub trait Basis: Send + Sync {
    /// Number of basis functions `L`.
    fn len(&self) -> usize;
    /// Whether `L == 0` (never, for a usable basis).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Evaluate `φ_k(x)` into `out` (length `L`), given the reference point `x_ref = x_d(t_k)`.
    fn eval(&self, x: &[f64], x_ref: &[f64], out: &mut [f64]);
    /// True when `φ_k(x)` does not depend on `x`; then `Ĝ_k` is constant within a trial and its
    /// pseudo-inverse can be cached.
    fn is_state_independent(&self) -> bool {
        false
    }
    /// Index of a basis function that is identically 1, if there is one. The nominal `Ĝ_0` (and every
    /// projection correction) is then put on that function alone, so `Ĝ_k(x) = Ĝ_0` for every `x` at the
    /// start; without one, on the least-norm weights that give `Ĝ_0` at `x = x_d(t_k)`.
    fn constant_index(&self) -> Option<usize> {
        None
    }
}

/// `φ = [1]`, `L = 1`: each local network is a constant per sample.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConstantBasis;

impl Basis for ConstantBasis {
    fn len(&self) -> usize {
        1
    }
    fn eval(&self, _x: &[f64], _x_ref: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    fn is_state_independent(&self) -> bool {
        true
    }
    fn constant_index(&self) -> Option<usize> {
        Some(0)
    }
}

/// First-order Taylor basis `φ = [1; (x − x_d(t_k)) ⊘ s]`, `L = n_x + 1`, with a per-state scale `s`.
#[derive(Debug, Clone)]
pub struct TaylorBasis {
    inv_scale: Vec<f64>,
}

impl TaylorBasis {
    /// `scale` has one positive entry per state component.
    pub fn new(scale: &[f64]) -> Self {
        Self { inv_scale: scale.iter().map(|s| 1.0 / s).collect() }
    }
}

impl Basis for TaylorBasis {
    fn len(&self) -> usize {
        self.inv_scale.len() + 1
    }
    fn eval(&self, x: &[f64], x_ref: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        for s in 0..self.inv_scale.len() {
            out[s + 1] = (x[s] - x_ref[s]) * self.inv_scale[s];
        }
    }
    fn constant_index(&self) -> Option<usize> {
        Some(0)
    }
}

/// Gaussian RBFs centred near the reference point, after an optional bias function `φ_0 = 1`:
/// `φ_j = exp(−‖(x − x_d(t_k)) ⊘ s − c_j‖² / (2 σ²))`, `L` = number of centres (+ 1 with the bias).
#[derive(Debug, Clone)]
pub struct GaussianBasis {
    inv_scale: Vec<f64>,
    centres: Vec<f64>,
    inv_two_sigma2: f64,
    bias: bool,
}

impl GaussianBasis {
    /// `centres`: offsets `c_j` in scaled units, one vector of length `n_x` each; `width` is `σ`.
    /// `bias` prepends the constant function `φ_0 = 1`.
    pub fn new(scale: &[f64], centres: &[Vec<f64>], width: f64, bias: bool) -> Self {
        Self {
            inv_scale: scale.iter().map(|s| 1.0 / s).collect(),
            centres: centres.iter().flatten().copied().collect(),
            inv_two_sigma2: 1.0 / (2.0 * width * width),
            bias,
        }
    }
}

impl Basis for GaussianBasis {
    fn len(&self) -> usize {
        self.centres.len() / self.inv_scale.len() + usize::from(self.bias)
    }
    fn eval(&self, x: &[f64], x_ref: &[f64], out: &mut [f64]) {
        let n = self.inv_scale.len();
        let out = if self.bias {
            out[0] = 1.0;
            &mut out[1..]
        } else {
            out
        };
        for (a, o) in out.iter_mut().enumerate() {
            let c = &self.centres[a * n..(a + 1) * n];
            let mut d2 = 0.0;
            for s in 0..n {
                let d = (x[s] - x_ref[s]) * self.inv_scale[s] - c[s];
                d2 += d * d;
            }
            *o = (-d2 * self.inv_two_sigma2).exp();
        }
    }
    fn constant_index(&self) -> Option<usize> {
        self.bias.then_some(0)
    }
}

/// Choice of basis in a configuration file (`controller.basis`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BasisSpec {
    /// [`ConstantBasis`].
    #[default]
    Constant,
    /// [`TaylorBasis`] with `scale` per state component (rad, rad/s for an arm).
    Taylor {
        /// Per-state scale `s`; one entry per state component, or one to broadcast.
        scale: Vec<f64>,
    },
    /// [`GaussianBasis`].
    Gaussian {
        /// Per-state scale `s`; one entry per state component, or one to broadcast.
        scale: Vec<f64>,
        /// Centre offsets in scaled units, each of length `n_x`. Default: the origin and `±1` along each
        /// state axis (`2 n_x + 1` centres).
        #[serde(default)]
        centres: Vec<Vec<f64>>,
        /// Width `σ` in scaled units. Default 1.
        #[serde(default = "one")]
        width: f64,
        /// Prepend a bias function `φ_0 = 1`. Default true.
        #[serde(default = "yes")]
        bias: bool,
    },
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

impl BasisSpec {
    /// Validate against a state dimension and build the basis.
    pub fn build(&self, n_x: usize) -> Result<Box<dyn Basis>, ConfigError> {
        Ok(match self {
            BasisSpec::Constant => Box::new(ConstantBasis),
            BasisSpec::Taylor { scale } => {
                Box::new(TaylorBasis::new(&per_coordinate("controller.basis.scale", scale, n_x, Sign::Positive)?))
            }
            BasisSpec::Gaussian { scale, centres, width, bias } => {
                let scale = per_coordinate("controller.basis.scale", scale, n_x, Sign::Positive)?;
                if !(width.is_finite() && *width > 0.0) {
                    return Err(ConfigError::new("controller.basis.width", "must be a positive number"));
                }
                let centres = if centres.is_empty() {
                    let mut c = vec![vec![0.0; n_x]];
                    for i in 0..n_x {
                        for s in [-1.0, 1.0] {
                            let mut v = vec![0.0; n_x];
                            v[i] = s;
                            c.push(v);
                        }
                    }
                    c
                } else {
                    centres.clone()
                };
                if centres.iter().any(|c| c.len() != n_x || c.iter().any(|v| !v.is_finite())) {
                    return Err(ConfigError::new(
                        "controller.basis.centres",
                        format!("every centre needs {n_x} finite values"),
                    ));
                }
                Box::new(GaussianBasis::new(&scale, &centres, *width, *bias))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_values_by_hand() {
        let b = TaylorBasis::new(&[0.1, 2.0]);
        let mut out = [0.0; 3];
        b.eval(&[0.3, 1.0], &[0.1, 0.0], &mut out);
        assert_eq!(b.len(), 3);
        assert!((out[0] - 1.0).abs() < 1e-15 && (out[1] - 2.0).abs() < 1e-12 && (out[2] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn gaussian_values_by_hand() {
        let b = BasisSpec::Gaussian { scale: vec![1.0], centres: vec![], width: 1.0, bias: true }.build(2).unwrap();
        assert_eq!(b.len(), 6);
        assert_eq!(b.constant_index(), Some(0));
        let mut out = [0.0; 6];
        b.eval(&[1.0, 0.0], &[0.0, 0.0], &mut out);
        // Bias, then centres 0, (−1,0), (1,0), (0,−1), (0,1); distances² 1, 4, 0, 2, 2.
        let want = [1.0, (-0.5f64).exp(), (-2.0f64).exp(), 1.0, (-1.0f64).exp(), (-1.0f64).exp()];
        for (a, b) in out.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn bad_scale_is_rejected() {
        let e = BasisSpec::Taylor { scale: vec![1.0, -1.0] }.build(2).err().unwrap();
        assert_eq!(e.key, "controller.basis.scale");
        let e = BasisSpec::Taylor { scale: vec![1.0, 1.0, 1.0] }.build(2).err().unwrap();
        assert_eq!(e.reason, "has 3 values, expected 1 (broadcast) or 2");
    }
}
