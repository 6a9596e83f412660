//! What a controller's build derived from the model and the sample period, for the outputs: what every
//! controller's set-up reports, and apart from it what only the ILNN's ([`IlnnReport`]) or only a
//! baseline's ([`BaselineReport`]) does.

use ilnn_core::{GainChoice, NullSpaceConfig, SampleRateMargin};

use crate::plant::task_path::PathCheck;
use crate::setup::experiment_setup::{BaselineDerivation, RunLoopModel};

/// What building a controller derived from the model and the sample period, for the outputs.
#[derive(Debug, Clone, Default)]
pub struct SetupReport {
    /// The ILNN gains chosen from the model and the sample period (when some gain was not given): the
    /// ILNN's own, or for a baseline those its feedback was derived from.
    pub gains: Option<GainChoice>,
    /// In task space, the damped least-squares IK of the reference: its reach and conditioning
    /// ([`crate::task_path`]; `None` in joint space or where the plant could not answer).
    pub task_path: Option<PathCheck>,
    /// The controller's warnings about the set-up ([`crate::ControllerEntry::warnings`]).
    pub warnings: Vec<String>,
    /// What the motion asks beyond the arm's limits, as warnings: a motor it needs more torque of than it
    /// gives, a joint the task's IK takes past its range (the set-up's `feasibility` module).
    pub limits: Vec<String>,
    /// What only the ILNN's set-up derives (`None` for every other controller).
    pub ilnn: Option<IlnnReport>,
    /// What only a baseline's set-up derives (`None` for the ILNN).
    pub baseline: Option<BaselineReport>,
}

/// What the ILNN's set-up derived: its margins, predicted contraction and loop model, and the settings it
/// set from the model.
#[derive(Debug, Clone, Default)]
pub struct IlnnReport {
    /// The sample-rate margin against the plant's true input matrix at the initial posture (`None` where the
    /// linear model does not apply).
    pub margin: Option<SampleRateMargin>,
    /// The margin at the slowest of the postures along the reference its plant's loop is linearised at
    /// ([`crate::plumbing::LOOP_POSTURES`]; `None` on the hand model's loop).
    pub margin_along_path: Option<SampleRateMargin>,
    /// The predicted per-trial contraction of a run's error: that of its loop over the motion's own
    /// frequencies ([`ilnn_core::analysis::plant_gains::band_contraction`]) at the slowest of those postures
    /// (with `margin`).
    pub predicted_contraction: Option<f64>,
    /// Where, above the motion's band, the loop contracts more slowly than
    /// [`crate::plumbing::SLOW_CONTRACTION`] a trial, on an arm whose slowest contraction is more than twice
    /// `predicted_contraction` (with the margins; [`IlnnReport::slower_above_band_note`]).
    pub slower_above_band: Option<SlowerAboveBand>,
    /// The linear loop model as run, kept to model the trials after trial 0 (joint space; with `margin`).
    pub loop_model: Option<RunLoopModel>,
    /// The projection band set around the nominal (when the file gives none).
    pub sv_band: Option<[f64; 2]>,
    /// The deadzone floor `max ε/Λ` (tracked unit), for the summary's not-learning warning.
    pub error_floor: Option<f64>,
    /// Which inertia the `model` nominal inverts, the rigid body's or the control period's, and why
    /// (`setup::period_inertia`; `None` for a nominal of another kind).
    pub nominal: Option<crate::setup::period_inertia::NominalInertia>,
    /// The null-space posture term derived from the model (a task with more joints than tracked
    /// coordinates, when the file gives none; [`crate::plumbing::NULL_SPACE_SEPARATION`]).
    pub null_space: Option<NullSpaceConfig>,
    /// The redundant task law's metric chosen from the model (least norm or least joint acceleration, when
    /// the file gives no `controller.input_weight`; `setup::task_law`).
    pub task_law: Option<crate::setup::task_law::TaskLaw>,
    /// The controlled joints with dry friction (`frictionloss`, N·m) and its force, in joint order: what the
    /// linear loop model, and so the predicted and modelled contraction, holds only linearised
    /// ([`IlnnReport::dry_friction_note`]).
    pub dry_friction: Vec<(String, f64)>,
}

impl IlnnReport {
    /// What `validate` says where the loop learns slowly above the motion's band
    /// ([`IlnnReport::slower_above_band`]): the predicted contraction is the first trials' rate, and later ones,
    /// whose error has moved up there, fall more slowly.
    pub fn slower_above_band_note(&self) -> Option<String> {
        let s = self.slower_above_band?;
        Some(format!(
            "above the motion's frequencies the loop contracts more slowly: slower than {} per trial from {:.1} Hz \
             (harmonic {:.0} of the trial) up, {:.3} at its slowest. The predicted contraction is the first trials' \
             rate; as the error left moves up in frequency, later trials fall more slowly (the run reports the \
             loop model's own trials from trial 0 as the modelled contraction; docs/own-arm.md)",
            crate::plumbing::SLOW_CONTRACTION,
            s.from_hz,
            s.from_harmonic,
            s.slowest
        ))
    }

    /// What `validate` says of the joints' dry friction, when any has some: the loop model (the predicted and
    /// the modelled contraction) holds it linearised, as the soft constraint MuJoCo makes of it acts over a
    /// control period; where a joint sticks or breaks away, at the motion's start and end, the error can settle
    /// on a level of the friction's own, which neither figure covers (the xArm7, docs/own-arm.md).
    ///
    /// ```
    /// let mut r = ilnn_experiment::IlnnReport::default();
    /// assert_eq!(r.dry_friction_note(), None);
    /// r.dry_friction = vec![("wrist".into(), 1.0), ("elbow".into(), 0.5)];
    /// assert!(r.dry_friction_note().unwrap().starts_with("dry friction on 2 joints (`wrist` 1 N·m, `elbow` 0.5 N·m, `frictionloss`)"));
    /// ```
    pub fn dry_friction_note(&self) -> Option<String> {
        if self.dry_friction.is_empty() {
            return None;
        }
        let list = self.dry_friction.iter().map(|(j, f)| format!("`{j}` {f} N·m")).collect::<Vec<_>>().join(", ");
        Some(format!(
            "dry friction on {} joint{} ({list}, `frictionloss`): the predicted and modelled contractions hold it \
             linearised; where a joint sticks or breaks away (the motion's start and end) the error can settle on a \
             level of the friction's own, above the deadzone's floor, which neither covers (docs/own-arm.md, \
             \"Damped light links with friction\")",
            self.dry_friction.len(),
            if self.dry_friction.len() == 1 { "" } else { "s" }
        ))
    }
}

/// The lowest frequency above the motion's band at which the loop contracts more slowly than
/// [`crate::plumbing::SLOW_CONTRACTION`] per trial, and the slowest contraction over every frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlowerAboveBand {
    /// That frequency, as a fraction of the Nyquist frequency.
    pub from_nyquist_fraction: f64,
    /// That frequency, Hz.
    pub from_hz: f64,
    /// That frequency in harmonics of the trial (`θ N / 2π`).
    pub from_harmonic: f64,
    /// The slowest contraction over every frequency (the margin's, at the slowest posture).
    pub slowest: f64,
}

impl SlowerAboveBand {
    /// From the frequency `θ/π` (`from_nyquist_fraction`) on the reference `r`'s samples (period `T`, `N`
    /// intervals): `θ/(2πT)` Hz, harmonic `θ N / 2π`.
    ///
    /// ```
    /// use std::path::Path;
    /// let r = ilnn_core::ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0], goal: vec![1.0] }
    ///     .build(0.002, Path::new(".")).unwrap();
    /// let s = ilnn_experiment::SlowerAboveBand::new(0.1, 0.9, &r);
    /// assert!((s.from_hz - 25.0).abs() < 1e-9 && (s.from_harmonic - 50.0).abs() < 1e-9);
    /// ```
    pub fn new(from_nyquist_fraction: f64, slowest: f64, r: &ilnn_core::Reference) -> Self {
        Self {
            from_nyquist_fraction,
            from_hz: from_nyquist_fraction / (2.0 * r.period),
            from_harmonic: from_nyquist_fraction * r.intervals() as f64 / 2.0,
            slowest,
        }
    }
}

/// What a baseline's set-up derived: the baselines' settings with their derived feedback gains.
#[derive(Debug, Clone)]
pub struct BaselineReport {
    /// The baselines' settings with their derived feedback gains.
    pub derivation: BaselineDerivation,
    /// This baseline's own section as JSON, when some of its feedback gains were derived (for the summary
    /// and the console).
    pub settings: Option<serde_json::Value>,
}

impl SetupReport {
    /// The ILNN's figure `f` of its report; `None` for other controllers.
    pub fn ilnn_figure<T>(&self, f: impl FnOnce(&IlnnReport) -> Option<T>) -> Option<T> {
        self.ilnn.as_ref().and_then(f)
    }

    /// A baseline's own section as JSON, when some of its feedback gains were derived.
    pub fn baseline_settings(&self) -> Option<&serde_json::Value> {
        self.baseline.as_ref().and_then(|b| b.settings.as_ref())
    }
}
