//! # ilnn-core
//!
//! The iterative learning neural network (ILNN) controller of "Iterative Learning Neural Network Control for
//! Nonlinear System Trajectory Tracking": one small linear-in-parameters network per trajectory sample,
//! trained across repeated trials by accumulation with positive-real kernels, a deadzone on the error, and
//! a least-norm pseudo-inverse control law; plus segmental training, the trial runner, an analytic
//! two-link arm, and the baselines it is compared with ([`baselines`]: adaptive RBF, PD, PD-type ILC,
//! computed torque). No simulator: plants implement [`Plant`]. `docs/algorithm.md` maps the paper's
//! symbols to the names here.
//!
//! ## Index and naming convention
//!
//! | index | runs over | example |
//! |---|---|---|
//! | `i` | trials | `begin_trial(i)` |
//! | `k` | samples of a trial (and the local network of sample `k`) | `control(k, x, u)` |
//! | `j` | joints | `q_des[j] − q[j]` |
//! | `a` | basis functions (Gaussian nodes) | `φ_a` |
//! | `r` | tracked coordinates of the learning error (`n` of them; `= j` in the composite formulation) | `ẽ_r` |
//! | `b` | inputs | `u[b]` |
//! | `s` | state components | `x[s]` |
//!
//! `q`, `qd`, `qdd` are a position, its velocity `q̇` and its acceleration `q̈`; `_des` marks the desired
//! value (`q_des`, `qd_des`) where a measured one is near. A [`Reference`] holds only desired values, so its
//! fields are `q` and `qd`.
//!
//! ```
//! use std::ops::ControlFlow;
//! use std::path::Path;
//! use ilnn_core::*;
//! // The analytic two-link arm learns a 2 s rest-to-rest motion at 1 kHz with the default settings.
//! let reference = ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.8] }
//!     .build(1e-3, Path::new("."))
//!     .unwrap();
//! let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
//! let mut ilnn = Ilnn::new(IlnnConfig::default().validate(2, 2).unwrap(), &reference).unwrap();
//! let mut x0 = vec![0.0; 4];
//! reference.state_at(0, &mut x0);
//! let opts = ExperimentOptions { trials: 20, traces: TraceSelect::None, ..ExperimentOptions::default() };
//! let mut progress = Progress { next_trial: 0, schedule: Schedule::new(None, reference.intervals()) };
//! let log = run_experiment(&mut arm, &mut ilnn, &reference, &x0, &opts, &mut progress, |_, _, _| {
//!     ControlFlow::Continue(())
//! });
//! assert!(log.trials[19].max_abs_error < 1e-4, "{:e}", log.trials[19].max_abs_error);
//! ```

pub mod analytic;
pub mod auto_gains;
pub mod baselines;
pub mod basis;
pub mod bounded;
pub mod controller;
pub mod coordinates;
pub mod deadzone;
pub mod error;
pub mod gains;
pub mod ilnn;
pub mod kernel;
pub mod law;
pub mod lifted;
pub mod linearise;
pub mod log;
pub mod margin;
pub mod metrics;
pub mod motion_band;
pub mod plant;
pub mod plant_gains;
pub mod reference;
pub mod reference_spec;
pub mod runner;
pub mod scenario;
pub mod schedule;
pub mod so3;
pub mod state_layout;
pub mod testing;
pub mod trial_model;
pub mod trial_stats;

pub use analytic::{TwoLinkArm, TwoLinkParams};
pub use auto_gains::{GainChoice, Safety, choose_gains, feedback_bandwidth};
pub use baselines::{
    Baseline, ComputedTorque, ComputedTorqueConfig, ComputedTorqueSettings, ExactModel, FeedbackScale,
    FeedforwardState, GRADIENT_POWER_ITERATIONS, GradientIlc, GradientIlcConfig, GradientIlcSettings, InversionIlc,
    InversionIlcConfig, InversionIlcSettings, ModelFreeIlc, ModelFreeIlcConfig, ModelFreeIlcSettings,
    ModelFreeIlcState, NORM_OPTIMAL_RHO, NULL_SPACE_SEPARATION, NormOptimalConfig, NormOptimalIlc, NormOptimalSettings,
    Osc, OscConfig, OscSettings, PROBE_SHRINK, PROJECTION_DAMPING, Pd, PdConfig, PdIlc, PdIlcConfig, PdIlcSettings,
    PdIlcState, PdSettings, Rbf, RbfCentres, RbfConfig, RbfInput, RbfModification, RbfRobust, RbfSettings, RbfState,
    TaskPd, TaskPdConfig, TaskPdSettings, TaskSettings,
};
pub use basis::{Basis, BasisSpec, ConstantBasis, GaussianBasis, TaylorBasis};
pub use controller::{Controller, Learner};
pub use deadzone::{deadzone, deadzone_scalar};
pub use error::{ConfigError, CoreError, KernelError, PlantError};
pub use gains::{GAIN_KEYS, GainOverrides, Gains};
pub use ilnn::{
    Formulation, Ilnn, IlnnConfig, IlnnSettings, IlnnState, NominalF, NominalG, NominalModel, NullSpaceConfig,
    SV_BAND_FACTOR,
};
pub use kernel::{Kernel, KernelSpec};
pub use law::{DampedSolver, K2Mode, clamp_singular_values, pseudo_inverse, weighted_pseudo_inverse};
pub use log::{EndReason, ErrorsBy, Trace, TrialLog, TrialNotes, TrialSummary};
pub use margin::{
    LoopGains, LoopModel, SampleRateMargin, SampledLoop, loop_margin, margin_on_grid, sample_rate_margin,
};
pub use plant::{ArmDynamics, Plant, StepInfo};
pub use reference::Reference;
pub use reference_spec::{ReferenceSpec, Sinusoid};
pub use runner::{ExperimentLog, ExperimentOptions, Progress, Runner, TraceSelect, TrialOptions, run_experiment};
pub use scenario::Scenario;
pub use schedule::{Extension, Growth, Schedule, SegmentalConfig};
pub use state_layout::StateLayout;
pub use trial_stats::{BELOW_THRESHOLDS, TrialStats};

/// nalgebra, re-exported so that users never mix versions.
pub use nalgebra;
