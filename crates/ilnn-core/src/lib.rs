//! # ilnn-core
//!
//! The iterative learning neural network (ILNN) controller of "Iterative Learning Neural Network Control for
//! Nonlinear System Trajectory Tracking": one small linear-in-parameters network per trajectory sample,
//! trained across repeated trials by accumulation with positive-real kernels, a deadzone on the error, and
//! a least-norm pseudo-inverse control law; plus segmental training, the trial runner, the linear analysis
//! of the learning loop and an analytic two-link arm. No simulator: plants implement [`Plant`]. The
//! baselines the ILNN is compared with are the crate `ilnn-baselines`; the [`Baseline`] trait they (and a
//! user's own) implement is here. `docs/algorithm.md` maps the paper's symbols to the names here.
//!
//! ## Layers
//!
//! One folder a layer; a layer imports only those before it (`scripts/check_layers.py`, in CI):
//!
//! | module | holds |
//! |---|---|
//! | [`error`], [`coordinates`], [`bounded`] | errors, per-coordinate settings, bounded eigenvalue/SVD routines |
//! | [`problem`] | the plant interface, state layout, references, perturbations |
//! | [`plants`] | the analytic two-link arm and the plant conformance check |
//! | [`trial`] | the controller and baseline interfaces, the runner, the segmental schedule, logs |
//! | [`ilnn`] | the paper's method: kernels, bases, deadzone, least-norm law, gains, the controller |
//! | [`analysis`] | the sample-rate margin, automatic gains, linearisation, the loop model's trials |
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

pub mod analysis;
pub mod bounded;
pub mod coordinates;
pub mod error;
pub mod ilnn;
pub mod plants;
pub mod problem;
pub mod trial;

pub use analysis::auto_gains::{GainChoice, Safety, choose_gains, feedback_bandwidth};
pub use analysis::margin::{
    LoopGains, LoopModel, SampleRateMargin, SampledLoop, loop_margin, margin_on_grid, sample_rate_margin,
};
pub use error::{ConfigError, CoreError, KernelError, PlantError};
pub use ilnn::basis::{Basis, BasisSpec, ConstantBasis, GaussianBasis, TaylorBasis};
pub use ilnn::deadzone::{deadzone, deadzone_scalar};
pub use ilnn::gains::{GAIN_KEYS, GainOverrides, Gains};
pub use ilnn::kernel::{Kernel, KernelSpec};
pub use ilnn::law::{DampedSolver, K2Mode, clamp_singular_values, pseudo_inverse, weighted_pseudo_inverse};
pub use ilnn::{
    Formulation, Ilnn, IlnnConfig, IlnnSettings, IlnnState, NominalF, NominalFrom, NominalG, NominalModel,
    NullSpaceConfig, SV_BAND_FACTOR,
};
pub use plants::analytic::{TwoLinkArm, TwoLinkParams};
pub use problem::plant::{ArmDynamics, Plant, StepInfo};
pub use problem::reference::Reference;
pub use problem::reference_spec::{ReferenceSpec, Sinusoid};
pub use problem::scenario::Scenario;
pub use problem::state_layout::StateLayout;
pub use trial::baseline::{Baseline, ExactModel, FeedbackScale};
pub use trial::controller::{Controller, Learner};
pub use trial::log::{EndReason, ErrorsBy, LimitHit, Trace, TrialLog, TrialNotes, TrialSummary};
pub use trial::runner::{
    ExperimentLog, ExperimentOptions, Progress, Runner, TraceSelect, TrialOptions, run_experiment,
};
pub use trial::schedule::{Extension, Growth, Schedule, SegmentalConfig};
pub use trial::stop_flag::StopFlag;
pub use trial::trial_stats::{BELOW_THRESHOLDS, TrialStats};

/// nalgebra, re-exported so that users never mix versions.
pub use nalgebra;
