//! The plant, reference and initial state of one controller's experiment, loaded and checked.

use ilnn_core::{Reference, StateLayout};
use serde::Serialize;

use crate::config::baselines_config::BaselinesConfig;
use crate::config::input_detail::InputDetail;
use crate::config::input_detail::at_path;
use crate::config::loaded::LoadedExperiment;
use crate::error::{ExperimentError, Result};
use crate::plant::experiment_plant::ExperimentPlant;

/// Everything one controller's experiment starts from: the plant, the reference and the initial state. The
/// builders query the plant (which is why they borrow it mutably) but write nothing into it: what they
/// derive comes back in their [`SetupReport`](crate::SetupReport).
pub struct Setup {
    /// The plant.
    pub plant: Box<dyn ExperimentPlant>,
    /// The reference.
    pub reference: Reference,
    /// The initial state.
    pub x0: Vec<f64>,
    /// Where the plant's state keeps the tracked coordinates and the joints.
    pub layout: StateLayout,
}

/// The ILNN's loop as its figures are computed: the plant's sampled loop, the loop gains and the deadzone.
#[derive(Debug, Clone)]
pub struct RunLoopModel {
    /// The plant's own loops at evenly spaced postures along the reference, the first at the start
    /// ([`ilnn_core::analysis::lifted::posture_of`]), or the hand model's one loop where it could not be linearised.
    pub loops: Vec<ilnn_core::SampledLoop>,
    /// The loop gains of the settings as run.
    pub gains: ilnn_core::LoopGains,
    /// The deadzone widths `ε`, one per tracked coordinate.
    pub deadzone: Vec<f64>,
}

impl RunLoopModel {
    /// The modelled per-trial contraction of a run of `trials` trials from its trial 0 (`first`, a whole
    /// trial of the tracked joints; [`ilnn_core::analysis::lifted`]) over the measured figure's pairs of trials
    /// `over` (the first trial of each), with its number of pairs.
    pub fn modelled_contraction(
        &self,
        first: &ilnn_core::Trace,
        trials: usize,
        over: &[usize],
    ) -> Option<(f64, usize)> {
        let e = ilnn_core::analysis::lifted::TrialError::from_states(
            first.tracked,
            &first.q_des,
            &first.qd_des,
            &first.q,
            &first.qd,
        )?;
        let errors =
            ilnn_core::analysis::lifted::modelled_errors(&self.loops, &self.gains, &self.deadzone, &e, trials)?;
        ilnn_core::analysis::lifted::modelled_contraction(&errors, over)
    }
}

/// Load the plant, reference and initial state of an experiment (validating all of it).
pub fn setup(le: &LoadedExperiment) -> Result<Setup> {
    le.validate_top()?;
    let plant = le.plant()?;
    let reference = le.reference(plant.sample_period(), plant.tracked())?;
    setup_with(le, plant, reference)
}

/// [`setup`] from a plant and a reference already loaded (at the plant's period, with its joint count): the
/// initial state, and the reference moved to the site for a relative task.
pub fn setup_with(
    le: &LoadedExperiment,
    mut plant: Box<dyn ExperimentPlant>,
    mut reference: Reference,
) -> Result<Setup> {
    if le.exp.task.is_none() && le.exp.plant.consistent_velocity {
        reference.make_velocity_consistent(plant.velocity_weight());
    }
    let x0 = match &le.exp.task {
        None => {
            let past = crate::setup::feasibility::joint_reference_past_ranges(plant.as_ref(), &reference);
            if !past.is_empty() {
                let all: Vec<String> = past.iter().map(|p| p.describe()).collect();
                return Err(in_file(
                    le,
                    format!(
                        "invalid `reference`: it takes the arm past its joints' ranges: {}; keep the reference's \
                         positions (`start`, `goal`, waypoints) inside the ranges (`ilnn inspect` lists them)",
                        all.join("; ")
                    ),
                ));
            }
            le.initial_state(&reference)?
        }
        Some(task) => {
            let m = plant.input_dim();
            let init = le.exp.initial.as_ref().ok_or_else(|| {
                in_file(
                    le,
                    "task space needs the initial joint posture: add `[initial] q = [...]` (one value per joint)",
                )
            })?;
            if init.q.len() != m || init.q.iter().any(|v| !v.is_finite()) {
                return Err(in_file(le, format!("invalid `initial.q`: needs {m} finite joint angles")));
            }
            let x0 = plant.state_at_posture(&init.q);
            let n = plant.tracked();
            orientation_geodesics(le, task, &mut reference);
            let p0 = plant.state_layout().map_err(|e| in_file(le, e))?.tracked_positions(&x0).to_vec();
            if task.relative {
                for k in 0..=reference.intervals() {
                    for i in 0..n {
                        reference.q[k * n + i] += p0[i];
                    }
                }
            } else {
                let d = (0..n).map(|i| (reference.q[i] - p0[i]).abs()).fold(0.0, f64::max);
                if d > 1e-9 {
                    eprintln!("warning: the reference starts {d:.3e} m from the site's initial position");
                }
            }
            x0
        }
    };
    Setup::new(plant, reference, x0).map_err(|e| in_file(le, e))
}

/// With all three orientation coordinates tracked (`rx`, `ry`, `rz`) and a minimum-jerk reference, its
/// rotation columns follow the geodesics between the waypoints' orientations ([`ilnn_core::problem::so3`]) instead
/// of straight lines between their rotation vectors: each segment turns about one axis, at the same
/// minimum-jerk profile. (Other reference kinds give the rotation vectors as they are.)
fn orientation_geodesics(le: &LoadedExperiment, task: &crate::config::file::TaskConfig, reference: &mut Reference) {
    let col = |a: &str| task.axes.iter().position(|x| x == a);
    if let (Some(x), Some(y), Some(z)) = (col("rx"), col("ry"), col("rz"))
        && let ilnn_core::ReferenceSpec::MinimumJerk { waypoints, durations } = &le.exp.reference
    {
        ilnn_core::problem::so3::minimum_jerk_on_so3(reference, waypoints, durations, [x, y, z]);
    }
}

impl Setup {
    /// The plant, reference and initial state, before any controller is built; an error when the plant's
    /// state has no layout ([`ExperimentPlant::state_layout`]) or `x0` does not fit it.
    pub fn new(
        plant: Box<dyn ExperimentPlant>,
        reference: Reference,
        x0: Vec<f64>,
    ) -> std::result::Result<Self, crate::PlantQueryError> {
        let layout = plant.state_layout()?;
        if x0.len() != layout.state_dim() {
            return Err(format!(
                "the initial state has {} components, the plant's state {}",
                x0.len(),
                layout.state_dim()
            )
            .into());
        }
        Ok(Self { plant, reference, x0, layout })
    }

    /// The initial joint posture `q(0)`.
    pub fn q0(&self) -> Vec<f64> {
        self.layout.joint_positions(&self.x0).to_vec()
    }
}

/// The baselines' settings as derived by [`crate::plumbing::derive_baselines`].
#[derive(Debug, Clone, Serialize)]
pub struct BaselineDerivation {
    /// The feedback bandwidths `[ω` of PD, PD-type ILC and RBF`, ω` of computed torque`]`, 1/s; `None` when
    /// nothing was derived (the file's values, or defaults, are used as they are).
    pub omega: Option<[f64; 2]>,
    /// The settings used.
    pub config: BaselinesConfig,
    /// The keys derived (as `pd.kp`); the others are the file's or the defaults.
    pub derived: Vec<String>,
}

/// Prefix an error with the experiment file.
pub fn in_file(le: &LoadedExperiment, e: impl InputDetail) -> ExperimentError {
    at_path(&le.path, e)
}
