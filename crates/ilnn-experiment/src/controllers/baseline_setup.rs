//! The baselines' settings for an experiment's plant: the feedback gains a file does not give derived from
//! the ILNN's bandwidth and the model; and their build by name.

use crate::plant::experiment_plant::PlantQueryError;
use ilnn_core::nalgebra::{DMatrix, DVector};
use ilnn_core::{ArmDynamics, CoreError, ExactModel, FeedbackScale, GainChoice, Reference, Safety, feedback_bandwidth};

use crate::config::baselines_config::BaselinesConfig;
use crate::config::loaded::LoadedExperiment;
use crate::controllers::built::Built;
use crate::controllers::registry::BuildContext;
use crate::controllers::runnable::Runnable;
use crate::error::Result;
use crate::kind::ControllerKind;
use crate::setup::experiment_setup::{BaselineDerivation, Setup, in_file};
use crate::setup::ilnn_setup::{GAIN_POSTURES, ilnn_settings_from};
use crate::setup::report::{BaselineReport, SetupReport};

/// The baselines' settings as they run: the file's, with every feedback gain it does not give derived from
/// the ILNN's chosen bandwidth `ω` (the same sample-rate limit), scaled into torque by the model's inertia
/// `M̄ = diag M(q_0)` (in task space into force by the frame's `Λ̄ = diag (J M⁻¹ Jᵀ)⁻¹` at `q_0`), and
/// lowered until the PD loop on `A_p = T M(q_p)⁻¹ M̄` (task space: `A_p = T J M⁻¹ Jᵀ Λ̄` at `q_p`; computed
/// torque and operational-space control: `A = T`) is stable with the gain margin of [`Safety`] at every
/// posture checked: the reference's in joint space, the damped least-squares IK's of the path in task space.
/// Each baseline's rule is its [`ilnn_core::Baseline::derive_feedback`], through the experiment's registry.
pub fn derive_baselines(cx: &BuildContext<'_>, setup: &mut Setup) -> Result<BaselineDerivation> {
    let le = cx.le;
    let mut config = le.exp.baselines.clone();
    let Some(omega_ref) = cx.ilnn_gains.map(|g| g.omega) else {
        return Ok(BaselineDerivation { omega: None, config, derived: vec![] });
    };
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let period = setup.plant.sample_period();
    let vw = setup.plant.velocity_weight();
    let q0 = setup.q0();
    let mut mass = vec![0.0; m * m];
    setup.plant.mass_matrix(&q0, &mut mass);
    let inertia: Vec<f64> = (0..m).map(|j| mass[j * m + j]).collect();
    let (a_list, task_inertia) = if setup.layout.is_task_space() {
        task_loops(setup, &q0, period).map_err(|e| in_file(le, e))?
    } else {
        let r = &setup.reference;
        let last = r.intervals();
        let a_list = (0..GAIN_POSTURES)
            .map(|p| {
                let g = setup.plant.input_matrix(r.q_at(p * last / (GAIN_POSTURES - 1)), false)?;
                Ok(DMatrix::from_fn(m, m, |i, j| period * g[i][j] * inertia[j]))
            })
            .collect::<Result<_, PlantQueryError>>()
            .map_err(|e| in_file(le, e))?;
        (a_list, inertia.clone())
    };
    let safety = Safety::default();
    let omega = feedback_bandwidth(&a_list, period, vw, omega_ref, safety.gain_margin);
    let omega_exact =
        feedback_bandwidth(&[DMatrix::identity(n, n) * period], period, vw, omega_ref, safety.gain_margin);
    let scale = FeedbackScale { omega, omega_exact, inertia, task_inertia };
    let derived = cx.registry.derive_feedback(&mut config, &scale, &le.given).map_err(|e| in_file(le, e))?;
    Ok(BaselineDerivation { omega: Some([omega, omega_exact]), config, derived })
}

/// In task space: the PD loops `A_p = T J M⁻¹ Jᵀ Λ̄` at the initial posture and at [`GAIN_POSTURES`] − 1
/// postures of the path's damped least-squares IK ([`crate::plant::task_path`]), and `Λ̄ = diag (J M⁻¹ Jᵀ)⁻¹` at
/// `q0`.
fn task_loops(setup: &mut Setup, q0: &[f64], period: f64) -> Result<(Vec<DMatrix<f64>>, Vec<f64>), PlantQueryError> {
    let mut postures = vec![q0.to_vec()];
    if let Ok(path) =
        crate::plant::task_path::check_path(setup.plant.as_mut(), setup.layout, &setup.reference, &setup.x0)
    {
        postures.extend(path.postures_along(GAIN_POSTURES));
    }
    // J M⁻¹ Jᵀ at a posture, from the input matrix G = J M⁻¹ and J = G M.
    let mut task_mobility = |q: &[f64]| -> Result<DMatrix<f64>, PlantQueryError> {
        let g = setup.plant.input_matrix(q, false)?;
        let g = DMatrix::from_row_iterator(g.len(), q.len(), g.into_iter().flatten());
        let j = crate::plant::task_path::jacobian(setup.plant.as_mut(), q)?;
        Ok(g * j.transpose())
    };
    let mobility0 = task_mobility(q0)?;
    let singular =
        || -> PlantQueryError { format!("the task frame is singular at the initial posture q = {q0:.4?}").into() };
    let lambda0 = mobility0.try_inverse().ok_or_else(singular)?;
    let task_inertia: Vec<f64> = lambda0.diagonal().iter().copied().collect();
    if task_inertia.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
        return Err(singular());
    }
    let a_list = postures
        .iter()
        .map(|q| Ok(task_mobility(q)? * DMatrix::from_diagonal(&DVector::from_column_slice(&task_inertia)) * period))
        .collect::<Result<_, PlantQueryError>>()?;
    Ok((a_list, task_inertia))
}

/// How a registry entry builds its baseline from the derived settings (`[baselines]` with the feedback
/// derived), the reference and the exact model.
pub(crate) type BuildFrom<'a> =
    dyn FnOnce(&BaselinesConfig, &Reference, ExactModel<'_>) -> Result<Box<dyn Runnable>, CoreError> + 'a;

/// The ILNN's gain choice for the experiment (what the baselines' feedback derives from), as its build would
/// make it on the rigid body's nominal (an `auto` nominal's period inertia is the ILNN's own, not the
/// arm's: `setup::period_inertia`): on a plant of its own, so that `setup` is left as it is; `None`
/// when the file gives every gain or the ILNN's settings cannot be derived.
pub fn ilnn_gain_choice(le: &LoadedExperiment, setup: &Setup) -> Option<GainChoice> {
    let plant = le.plant().ok()?;
    let mut scratch = Setup::new(plant, setup.reference.clone(), setup.x0.clone()).ok()?;
    ilnn_settings_from(le, &mut scratch, true).ok().and_then(|d| d.report.gains)
}

/// Build baseline `kind` for the experiment by `build`, with its feedback derived from the ILNN's gain choice
/// `cx.ilnn_gains` ([`derive_baselines`]); the derivation and those gains are its report. The exact model
/// is a second instance of the experiment's plant, so in task space it tracks the same frame.
pub(crate) fn build_baseline(
    kind: ControllerKind,
    cx: &BuildContext<'_>,
    setup: &mut Setup,
    build: Box<BuildFrom<'_>>,
) -> Result<Built> {
    let le = cx.le;
    let derived = derive_baselines(cx, setup)?;
    // The exact model, for the model-based baselines: a second instance of the same plant.
    let mut model = || -> Result<Box<dyn ArmDynamics + Send>, CoreError> {
        le.plant()
            .map(|p| p as Box<dyn ArmDynamics + Send>)
            .map_err(|e| CoreError::PlantSetup(ilnn_core::PlantError::Simulator(e.to_string())))
    };
    let controller = build(&derived.config, &setup.reference, &mut model).map_err(|e| in_file(le, e))?;
    let report = SetupReport {
        gains: cx.ilnn_gains.cloned(),
        baseline: Some(BaselineReport { derivation: derived, settings: None }),
        ..SetupReport::default()
    };
    Ok(Built { kind, controller, report })
}
