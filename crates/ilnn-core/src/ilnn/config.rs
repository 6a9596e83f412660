//! The ILNN's settings as plain serde data (`[controller]`), with units and defaults in every field doc.

use serde::{Deserialize, Serialize};

use crate::error::CoreError;
use crate::ilnn::basis::BasisSpec;
use crate::ilnn::kernel::KernelSpec;
use crate::ilnn::law::K2Mode;

/// How the arm's state is mapped to the coordinates the networks learn (`controller.formulation`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Formulation {
    /// The paper as written: the full state `x = [q; q̇]` is tracked (`n = n_x`), the deadzone acts on the
    /// full error, the feedback is `K1 ⊙ e`, and rows of `Ĝ_0` that are zero (the position rows of an arm)
    /// are structural zeros: never learned, so `Ĝ⁺` drops the position rows of the bracket.
    Literal {
        /// `K1` per state component (or one value broadcast), 1/s. Default `[50]`.
        #[serde(default = "default_k1")]
        #[serde(deserialize_with = "crate::coordinates::one_or_many")]
        k1: Vec<f64>,
    },
    /// Recommended: the learning error in the actuated rows is the filtered error `ẽ = e_v + Λ e_q`
    /// (`n = dof`), and the feedback acts through the velocity channel as `Kp e_q + Kd e_v`.
    Composite {
        /// `Λ` per joint (or one broadcast), 1/s. Default `[20]`.
        #[serde(default = "default_lambda")]
        #[serde(deserialize_with = "crate::coordinates::one_or_many")]
        lambda: Vec<f64>,
        /// `Kp` per joint (or one broadcast), 1/s². Default `[400]`.
        #[serde(default = "default_kp")]
        #[serde(deserialize_with = "crate::coordinates::one_or_many")]
        kp: Vec<f64>,
        /// `Kd` per joint (or one broadcast), 1/s. Default `[40]`.
        #[serde(default = "default_kd")]
        #[serde(deserialize_with = "crate::coordinates::one_or_many")]
        kd: Vec<f64>,
    },
}

fn default_k1() -> Vec<f64> {
    vec![50.0]
}
fn default_lambda() -> Vec<f64> {
    vec![20.0]
}
fn default_kp() -> Vec<f64> {
    vec![400.0]
}
fn default_kd() -> Vec<f64> {
    vec![40.0]
}

impl Default for Formulation {
    fn default() -> Self {
        Formulation::Composite { lambda: default_lambda(), kp: default_kp(), kd: default_kd() }
    }
}

/// The nominal input matrix `Ĝ_0` that `Ĝ` starts from (`controller.nominal`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum NominalG {
    /// A rough diagonal inertia guess `Î` per joint (kg·m²): the actuated rows of `Ĝ_0` are `diag(1/Î)`
    /// (the nominal `M⁻¹`), the position rows (literal form) are zero. Needs `m = dof`.
    DiagonalInertia {
        /// `Î` per joint (or one broadcast), kg·m². Default `[1]`.
        inertia: Vec<f64>,
    },
    /// An explicit `n × m` matrix, one row per tracked coordinate.
    Matrix {
        /// Rows of `Ĝ_0`.
        rows: Vec<Vec<f64>>,
    },
    /// Derived from the plant's model at the initial posture, deliberately inexact: `diag(M)⁻¹` (joint
    /// space) or `J diag(M)⁻¹` (task space) when `diagonal`, `M⁻¹` or `J M⁻¹` otherwise, times `scale`.
    /// The experiment runner replaces it by the matrix (see [`IlnnConfig::resolve_nominal`]).
    Model {
        /// Factor on the derived matrix. Default 1.
        #[serde(default = "unit_scale")]
        scale: f64,
        /// Keep only the diagonal of `M` (a rough nominal). Default false: the full matrix.
        #[serde(default)]
        diagonal: bool,
        /// Give each local network its own `Ĝ_0[k]`, from the model at the posture measured at sample `k`
        /// when that network first acts (for task space, where `J M⁻¹` changes along the path). Default false:
        /// one matrix at the initial posture for every sample.
        #[serde(default)]
        along_path: bool,
        /// Where each network's `f̂` starts: `zero` (default, the paper) or `model`, the model's drift
        /// `f = J̇ q̇ − J M⁻¹ b(q, q̇)` (joint space `−M⁻¹ b`) at the state measured when the network first
        /// acts (a departure from the paper: `f̂` then learns only the model's error). Composite only.
        #[serde(default, skip_serializing_if = "NominalF::is_zero")]
        f: NominalF,
        /// Which inertia `M` stands for: `mass` (the rigid-body `M(q)`, the paper's nominal), `period`
        /// (`M(q) + D_T`, with the inertia `D_T` the plant's own control period adds: joint damping
        /// integrated over the period, armature, MuJoCo's regularised dry friction; measured once at the
        /// start) or `auto` (default: `period` where `D_T` changes the input gain of some direction of `M`
        /// more than [`PERIOD_INERTIA_AUTO`] times, else `mass`; in task space, where it is `J (M + D_T)⁻¹`,
        /// more than [`PERIOD_INERTIA_AUTO_TASK`] times).
        #[serde(default, skip_serializing_if = "NominalFrom::is_auto")]
        from: NominalFrom,
    },
}

/// Where `auto` takes the period's inertia: the largest generalised eigenvalue of `(M + D_T, M)`, i.e. the
/// factor by which the control period lowers the input gain of the slowest direction, above this.
pub const PERIOD_INERTIA_AUTO: f64 = 10.0;

/// [`PERIOD_INERTIA_AUTO`] in task space, lower: there the gains are chosen on the hand model only (joint space
/// chooses them again on the plant's own loop model, which absorbs a period gain off by less than ten
/// times), and a rigid `J M⁻¹` off by a direction-dependent factor turns the task directions of `G Ĝ⁺`
/// rather than scaling them (the Franka Kitchen's Panda, damping 100 N·m·s/rad, factor 8.9: lost in trial 0
/// with `J M⁻¹`, below 1e-4 m from trial 1 with `J (M + D_T)⁻¹` and the gains chosen on the plant's loop
/// reduced to the task; docs/task-space.md).
pub const PERIOD_INERTIA_AUTO_TASK: f64 = 2.0;

/// Which inertia a `model` nominal inverts (`controller.nominal.from`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NominalFrom {
    /// The period's where it differs from the rigid body's by more than [`PERIOD_INERTIA_AUTO`], else the
    /// rigid body's.
    #[default]
    Auto,
    /// The rigid-body mass matrix `M(q)`.
    Mass,
    /// `M(q) + D_T`, the inertia the plant shows over one control period.
    Period,
}

impl NominalFrom {
    /// Whether it is the default `auto`.
    pub fn is_auto(&self) -> bool {
        *self == NominalFrom::Auto
    }
}

/// Where the networks' `f̂` starts (`controller.nominal.f`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NominalF {
    /// `f̂_0 = 0`, as the paper.
    #[default]
    Zero,
    /// `f̂_0[k] = f(x)`, the model's drift at the state `x` measured at sample `k` when network `k` first acts.
    Model,
}

impl NominalF {
    /// Whether it is the paper's zero start.
    pub fn is_zero(&self) -> bool {
        *self == NominalF::Zero
    }
}

/// A plant model that gives the nominal input matrix at a measured state, for `nominal.along_path`.
pub trait NominalModel: Send {
    /// `Ĝ_0` (row-major `n × m`) at the plant state `x` into `out`; an error (a singular model at `x`) ends the
    /// trial with it.
    fn input_matrix(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), CoreError>;
    /// The drift `f(x)` (length `n`) of the tracked coordinates' acceleration, `ÿ = f(x) + G(x) u`, into
    /// `out`, for `nominal.f = "model"`: `J̇ q̇ − J M⁻¹ b(q, q̇)` for an arm.
    fn drift(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), CoreError>;
}

fn unit_scale() -> f64 {
    1.0
}

/// A posture term acting only in the null space of `Ĝ` (`controller.null_space`), for tasks with more
/// joints than tracked coordinates: `u += (I − Ĝ⁺Ĝ)(K_p ⊙ (q_0 − q) − K_d ⊙ q̇)`. Needs the joint state after
/// the tracked state (`x = [p; ṗ; q; q̇]`, as the task-space MuJoCo plant gives it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NullSpaceConfig {
    /// Rest posture `q_0` per joint, rad. Default: the initial posture (filled in by the runner).
    #[serde(default)]
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub posture: Vec<f64>,
    /// `K_p` per joint (or one broadcast), N·m/rad.
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub kp: Vec<f64>,
    /// `K_d` per joint (or one broadcast), N·m·s/rad.
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub kd: Vec<f64>,
}

impl Default for NominalG {
    fn default() -> Self {
        NominalG::DiagonalInertia { inertia: vec![1.0] }
    }
}

/// Settings of the ILNN (`[controller]` in an experiment file). Plain data; see `docs/config.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IlnnConfig {
    /// Tracked coordinates, the dead-zoned error and the feedback. Default: composite.
    pub formulation: Formulation,
    /// Deadzone width `ε` per tracked coordinate (or one broadcast), in units of `ẽ`. Default `[5e-5]`.
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub deadzone: Vec<f64>,
    /// Basis `φ_k` of every local network. Default: constant.
    pub basis: BasisSpec,
    /// Kernel `F` of the desired-velocity law (7). Default: accumulation.
    pub kernel: KernelSpec,
    /// Kernel `F_f` of the `f̂` law (9). Default: accumulation.
    pub kernel_f: KernelSpec,
    /// Kernel `F_g` of the `Ĝ` law (10). Default: accumulation.
    pub kernel_g: KernelSpec,
    /// Gain `Γ` of (7) per tracked coordinate (or one broadcast), 1/s per trial. Default `[150]`.
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub gamma: Vec<f64>,
    /// Gain `Γ_f` of (9) per tracked coordinate (or one broadcast). Default `[150]`.
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub gamma_f: Vec<f64>,
    /// Gain `Γ_g` of (10) per tracked coordinate (or one broadcast); 0 disables learning `Ĝ`. Default `[0]`.
    #[serde(deserialize_with = "crate::coordinates::one_or_many")]
    pub gamma_g: Vec<f64>,
    /// Nominal `Ĝ_0`. Default: diagonal inertia 1 kg·m².
    pub nominal: NominalG,
    /// Band `[σ_min, σ_max]` the singular values of `Ĝ` are clamped into, at the start (`Ĝ_0`) and after every
    /// update: the projection that keeps `Ĝ` solvable, from rough knowledge of its bounds. Default `[1e-3, 1e3]`.
    pub sv_band: [f64; 2],
    /// Relative SVD threshold of the pseudo-inverse (singular values `≤ threshold · σ_max` are dropped).
    /// Default `1e-9`.
    pub pinv_threshold: f64,
    /// Damping `λ` of the damped least-norm solve used with state-dependent bases. Default `1e-6`.
    pub damping: f64,
    /// `K2`: fixed or eq. (11). Default: fixed 0.
    pub k2: K2Mode,
    /// Lead between a stored control and its error: past trials pair `u(k)` with `e(k + lead)`; 0 or 1.
    /// Default 1.
    pub lead: usize,
    /// Null-space posture term (task space with redundant joints). Default none.
    pub null_space: Option<NullSpaceConfig>,
    /// Weights `w_j > 0` of the inputs in the law's metric (one per input, or one broadcast): the law takes,
    /// among the inputs with `Ĝ u = v`, the one of least `Σ u_j² / w_j`, `u = S (Ĝ S)⁺ v` with
    /// `S = diag(√w)`, and the null-space term projects with `I − S (Ĝ S)⁺ Ĝ`. Default `[]`: every weight 1,
    /// the paper's least-norm `u = Ĝ⁺ v` (an experiment derives it in a redundant task, where the least
    /// norm would move the joints more than 10 times faster than the task needs: `w_j = M_jj(q_0)²`,
    /// `ilnn_experiment::setup::task_law`). Only a redundant task (`m > n`) has a choice to weigh (not in
    /// the paper): with `Ĝ = J M⁻¹`, `w_j = M_jj` approaches the dynamically consistent `u = Jᵀ Λ v` of
    /// operational-space control and `w_j = M_jj²` the least joint acceleration, which keep light wrist
    /// joints from taking the motion (docs/task-space.md measures both on Franka's Panda).
    #[serde(default, deserialize_with = "crate::coordinates::one_or_many", skip_serializing_if = "Vec::is_empty")]
    pub input_weight: Vec<f64>,
    /// Where the input applied at a sample was past the plant's limit, the update would push it further past
    /// and the sample's error has not fallen since the first trial this happened, project the part that
    /// pushes the clipped input out of the update (conditional integration, not in the paper; the module
    /// `anti_windup` of `ilnn`, [`crate::Ilnn::set_input_limits`]): what is learned does not wind up against a
    /// clipped motor. No effect on a run that never reaches a limit, or on a plant without limits. Default
    /// `true`.
    pub anti_windup: bool,
}

impl Default for IlnnConfig {
    fn default() -> Self {
        Self {
            formulation: Formulation::default(),
            deadzone: vec![5e-5],
            basis: BasisSpec::Constant,
            kernel: KernelSpec::Accumulation,
            kernel_f: KernelSpec::Accumulation,
            kernel_g: KernelSpec::Accumulation,
            gamma: vec![150.0],
            gamma_f: vec![150.0],
            gamma_g: vec![0.0],
            nominal: NominalG::default(),
            sv_band: [1e-3, 1e3],
            pinv_threshold: 1e-9,
            damping: 1e-6,
            k2: K2Mode::default(),
            lead: 1,
            null_space: None,
            input_weight: Vec::new(),
            anti_windup: true,
        }
    }
}
