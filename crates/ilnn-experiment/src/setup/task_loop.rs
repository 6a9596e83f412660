//! The ILNN's loop on the plant's own model in task space: the one-period linearisation of the joint state
//! ([`ilnn_core::analysis::linearise::linearise_period`]) reduced to the tracked coordinates, so that what the
//! period does to the joints (MuJoCo's implicit joint damping, armature, the integrator) reaches the task
//! loop's margin and gains as it does in joint space ([`crate::setup::plant_loop`]).
//!
//! With `x = [p; ṗ; q; q̇]`, the rows of `p(k+1)`, `ṗ(k+1)` of the period's `(F, B)` over the joint state
//! `[q; q̇]` give the task's response to a joint perturbation and to the input. A tracked error is lifted into
//! the joints along the law's own joint motion: `u = S (Ĝ S)⁺ v` moves the joints by `A⁻¹ u` (`A = M + D_T`, the
//! nominal's inertia), so a task acceleration `v` comes with the joint acceleration `P v`,
//!
//! ```text
//! P = A⁻¹ S (Ĝ S)⁺      (J P = Ĝ S (Ĝ S)⁺ = I where Ĝ = J A⁻¹ has full row rank)
//! Φ = [F_pq F_pq̇; F_ṗq F_ṗq̇] · blockdiag(P, P),     B_y = [B_p; B_ṗ]
//! ```
//!
//! and `(Φ, B_y)` is closed through the law as in joint space
//! ([`ilnn_core::IlnnSettings::sampled_loop_with_nominal`]). The null-space motion the lift leaves out, and
//! the posture term acting on it, stay outside this model; it is built only where the nominal takes the
//! period's inertia and no controlled joint has dry friction ([`crate::setup::plant_loop::plant_loops`]).
//! On an undamped arm `Φ` would be the task's double integrator, the hand model's; on a damped light wrist the
//! joint rates decay within the period, which raises the loop's gain near Nyquist above the double
//! integrator's (the Franka Kitchen's Panda tracking its pose, docs/task-space.md).

use ilnn_core::IlnnSettings;
use ilnn_core::analysis::linearise::linearise_period;
use ilnn_core::nalgebra::{DMatrix, DVector};

use crate::plant::experiment_plant::inverse_inertia;
use crate::plant::task_path::PathCheck;
use crate::setup::experiment_setup::Setup;
use crate::setup::model_nominal::{NominalSource, nominal_at};

/// Relative singular-value threshold of the lift's pseudo-inverse (a rank-deficient `Ĝ` ends the postures).
const RANK_TOLERANCE: f64 = 1e-9;

/// The plant's own task-space loops at the start and at the IK's postures along the path (`path`, up to
/// `postures` in all), each moving at the joint rates `P ṗ_d` of the path's peak velocity, closed through the
/// nominal the networks there start from (`along`: the model at that posture; else the settings' own `Ĝ_0`),
/// `extra` the nominal's period inertia `D_T` (built only where the nominal takes it:
/// [`crate::setup::plant_loop::plant_loops`]). Empty where the start cannot be linearised or lifted; a
/// later posture that cannot be ends the list there.
pub(crate) fn task_plant_loops(
    setup: &mut Setup,
    settings: &IlnnSettings,
    along: Option<&NominalSource>,
    extra: &DMatrix<f64>,
    path: Option<&PathCheck>,
    postures: usize,
) -> Vec<ilnn_core::SampledLoop> {
    let n = setup.plant.tracked();
    let peak = DVector::from_column_slice(setup.reference.peak_velocity());
    let q0 = setup.layout.joint_positions(&setup.x0).to_vec();
    let mut at = vec![q0];
    at.extend(path.map(|p| p.postures_along(postures)).unwrap_or_default());
    let mut loops = Vec::with_capacity(at.len());
    for (i, q) in at.iter().enumerate() {
        let g0 = match along {
            Some(source) if i > 0 => match nominal_at(setup.plant.as_mut(), q, source, n) {
                Ok(g) => g,
                Err(_) => break,
            },
            _ => settings.g0().to_vec(),
        };
        let Some(lp) = task_loop_at(setup, settings, q, &g0, extra, &peak) else { break };
        loops.push(lp);
    }
    loops
}

/// The reduced loop at joint posture `q` with the network's nominal `g0` (row-major `n × m`); `None` where the
/// period cannot be linearised or `Ĝ` lifted.
fn task_loop_at(
    setup: &mut Setup,
    settings: &IlnnSettings,
    q: &[f64],
    g0: &[f64],
    extra: &DMatrix<f64>,
    peak: &DVector<f64>,
) -> Option<ilnn_core::SampledLoop> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let inverse = inverse_inertia(setup.plant.as_mut(), q, false, Some(extra)).ok()?;
    let a_inv = DMatrix::from_fn(m, m, |i, j| inverse[i][j]);
    let ghat = DMatrix::from_row_slice(n, m, g0);
    let pinv = ilnn_core::weighted_pseudo_inverse(&ghat, settings.input_scale(), RANK_TOLERANCE);
    let lift = &a_inv * &pinv;
    // A right inverse of the task's Jacobian only where `Ĝ` has full row rank.
    if !lift.iter().all(|v| v.is_finite()) || (&ghat * &pinv - DMatrix::identity(n, n)).norm() > 1e-6 {
        return None;
    }
    let mut x = setup.x0.clone();
    setup.layout.joint_positions_mut(&mut x).copy_from_slice(q);
    setup.layout.joint_rates_mut(&mut x).copy_from_slice((&lift * peak).as_slice());
    let (f, b) = linearise_period(setup.plant.as_mut(), &x, &vec![0.0; m]).ok()?;
    let joints = setup.layout.joint_rate_rows().start - m;
    let mut up = DMatrix::zeros(2 * m, 2 * n);
    up.view_mut((0, 0), (m, n)).copy_from(&lift);
    up.view_mut((m, n), (m, n)).copy_from(&lift);
    let phi = f.view((0, joints), (2 * n, 2 * m)) * up;
    let b_y = b.rows(0, 2 * n).into_owned();
    settings.sampled_loop_with_nominal(phi, &b_y, g0)
}
