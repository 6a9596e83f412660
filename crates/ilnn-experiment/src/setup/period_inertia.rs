//! The inertia the plant's own control period adds to its rigid body, for the ILNN's nominal
//! (`controller.nominal.from`): measured once, at the start posture moving at the reference's peak velocity,
//! from the one-period linearisation ([`ilnn_core::analysis::linearise::linearise_period`]):
//!
//! ```text
//! G_T = B_v / T,     D_T = G_T⁻¹ − M(q_0)      (symmetrised, negative directions dropped)
//! ```
//!
//! with `B_v` the joint-rate rows of the period's input matrix. The nominal is then `(M(q) + D_T)⁻¹` at every
//! posture, in task space `J(q) (M(q) + D_T)⁻¹` (measured at the joint rates `J⁺ ṗ_d` of the path's peak
//! velocity; `auto` takes it there above the lower [`PERIOD_INERTIA_AUTO_TASK`]). `D_T` holds what a
//! rigid-body `M⁻¹` does not: joint damping integrated implicitly over the period (`T·b`), armature, and
//! MuJoCo's dry friction (`frictionloss`), a soft constraint that below the friction force holds a light
//! joint's velocity with a time constant of its own and so acts as a large inertia: on
//! the xArm7's 1.3e-4 kg·m² wrist with damping 2 N·m·s/rad and friction 1 N·m at 2 ms, `M M⁻¹` would say
//! 7.2e3 rad/s² per N·m and the period gives 24 (docs/own-arm.md, "Damped light links with friction").

use ilnn_core::ilnn::{PERIOD_INERTIA_AUTO, PERIOD_INERTIA_AUTO_TASK};
use ilnn_core::nalgebra::{DMatrix, SymmetricEigen};
use ilnn_core::{NominalFrom, NominalG};

use crate::config::loaded::LoadedExperiment;
use crate::error::Result;
use crate::setup::experiment_setup::{Setup, in_file};

/// Sweeps the symmetric eigen-decompositions here may take (a few for any finite matrix; a matrix that
/// needs more leaves the nominal on the rigid body's `M`).
pub const EIGEN_ITERATIONS: usize = 200;

/// Which inertia the nominal inverts, and why (for `validate` and the summary).
#[derive(Debug, Clone, PartialEq)]
pub struct NominalInertia {
    /// `D_T` (`m × m`, symmetric positive semi-definite) when the nominal is `(M + D_T)⁻¹`; `None`: `M⁻¹`.
    pub extra: Option<DMatrix<f64>>,
    /// The largest generalised eigenvalue of `(M(q_0) + D_T, M(q_0))`: how many times lower the period
    /// makes the input gain of the slowest direction (1 on a rigid body); `None` where it was not measured.
    pub ratio: Option<f64>,
    /// Why this one.
    pub why: InertiaReason,
    /// The ratio above which `auto` takes the period's: [`PERIOD_INERTIA_AUTO`] in joint space,
    /// [`PERIOD_INERTIA_AUTO_TASK`] in task space.
    pub auto_above: f64,
}

/// Why a nominal inverts the inertia it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertiaReason {
    /// `controller.nominal.from` names it.
    Asked,
    /// `auto` measured the ratio and compared it with [`PERIOD_INERTIA_AUTO`].
    Auto,
    /// Not one input per joint (or a state without the joints): the rigid body's.
    NotPerJoint,
    /// The period could not be linearised, or its gain is not invertible: the rigid body's.
    NotMeasured,
}

impl NominalInertia {
    fn mass(why: InertiaReason) -> Self {
        Self { extra: None, ratio: None, why, auto_above: PERIOD_INERTIA_AUTO }
    }

    /// `"period"` or `"mass"`: what the summary records.
    pub fn name(&self) -> &'static str {
        if self.extra.is_some() { "period" } else { "mass" }
    }

    /// One line for the console: which inertia the nominal inverts and why.
    pub fn describe(&self) -> String {
        let ratio =
            self.ratio.map_or(String::new(), |r| format!("; the period lowers the input gain up to {r:.3} times"));
        let why = match self.why {
            InertiaReason::Asked => format!("as `controller.nominal.from` asks{ratio}"),
            InertiaReason::Auto if self.extra.is_some() => format!(
                "auto: the control period lowers the input gain up to {:.3} times below M⁻¹'s, above {} (joint \
                 damping, armature, dry friction)",
                self.ratio.unwrap_or(f64::NAN),
                self.auto_above
            ),
            InertiaReason::Auto => {
                format!("auto: the period's input gain is within {} times of M⁻¹'s{ratio}", self.auto_above)
            }
            InertiaReason::NotPerJoint => "the period's inertia is measured with one input per joint only".to_string(),
            InertiaReason::NotMeasured => "the control period could not be linearised at the start".to_string(),
        };
        let what = if self.extra.is_some() {
            "(M(q) + D_T)⁻¹, the control period's inertia"
        } else {
            "M(q)⁻¹, the rigid body's"
        };
        format!("nominal Ĝ_0: {what} ({why})")
    }
}

/// Which inertia the file's `model` nominal inverts (`controller.nominal.from`), measuring `D_T` on the
/// plant where it is needed: joint space with one input per joint and a state `[q; q̇]`. Elsewhere (task
/// space, a plant that cannot be linearised) the rigid body's; `None` for a nominal of another kind. With
/// `rigid`, `auto` is the rigid body's too.
pub(crate) fn nominal_inertia(le: &LoadedExperiment, setup: &mut Setup, rigid: bool) -> Result<Option<NominalInertia>> {
    let NominalG::Model { from, .. } = le.exp.controller.nominal else { return Ok(None) };
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    if from == NominalFrom::Mass || (rigid && from == NominalFrom::Auto) {
        return Ok(Some(NominalInertia::mass(InertiaReason::Asked)));
    }
    let per_joint = if setup.layout.is_task_space() {
        setup.plant.dof() == m && setup.layout.state_dim() == 2 * (n + m)
    } else {
        n == m && setup.layout.state_dim() == 2 * n
    };
    if !per_joint {
        return Ok(Some(NominalInertia::mass(InertiaReason::NotPerJoint)));
    }
    let Some((extra, ratio)) = measure(setup).map_err(|e| in_file(le, e))? else {
        return Ok(Some(NominalInertia::mass(InertiaReason::NotMeasured)));
    };
    let auto_above = if setup.layout.is_task_space() { PERIOD_INERTIA_AUTO_TASK } else { PERIOD_INERTIA_AUTO };
    let (take, why) = match from {
        NominalFrom::Period => (true, InertiaReason::Asked),
        _ => (ratio > auto_above, InertiaReason::Auto),
    };
    Ok(Some(NominalInertia { extra: take.then_some(extra), ratio: Some(ratio), why, auto_above }))
}

/// `(D_T, ratio)` at the start posture moving at the reference's peak velocity; `None` where the period
/// cannot be linearised or its gain is not invertible.
fn measure(setup: &mut Setup) -> std::result::Result<Option<(DMatrix<f64>, f64)>, String> {
    let m = setup.plant.input_dim();
    let r = &setup.reference;
    let q0 = setup.layout.joint_positions(&setup.x0).to_vec();
    let mut mass = vec![0.0; m * m];
    setup.plant.mass_matrix(&q0, &mut mass);
    let mass = DMatrix::from_row_slice(m, m, &mass);
    let rates = if setup.layout.is_task_space() {
        let Ok(rows) = setup.plant.input_matrix(&q0, false) else { return Ok(None) };
        let jacobian = DMatrix::from_fn(rows.len(), m, |i, j| rows[i][j]) * &mass;
        let Ok(pinv) = jacobian.pseudo_inverse(1e-12) else { return Ok(None) };
        (pinv * ilnn_core::nalgebra::DVector::from_column_slice(r.peak_velocity())).as_slice().to_vec()
    } else {
        r.peak_velocity().to_vec()
    };
    let mut x = setup.x0.clone();
    setup.layout.joint_rates_mut(&mut x).copy_from_slice(&rates);
    let Ok((_, b)) = ilnn_core::analysis::linearise::linearise_period(setup.plant.as_mut(), &x, &vec![0.0; m]) else {
        return Ok(None);
    };
    let period = setup.plant.sample_period();
    let g_t = b.rows(setup.layout.joint_rate_rows().start, m).into_owned() / period;
    let Some(inertia_t) = g_t.try_inverse().filter(|i| i.iter().all(|v| v.is_finite())) else { return Ok(None) };
    Ok(extra_inertia(&mass, &inertia_t))
}

/// `D = sym(I_T) − M` with its negative directions dropped, and the largest generalised eigenvalue of
/// `(M + D, M)`; `None` when `M` is not positive definite or a decomposition does not converge.
///
/// ```text
/// ratio = λ_max(L⁻¹ (M + D) L⁻ᵀ),   M = L Lᵀ
/// ```
pub fn extra_inertia(mass: &DMatrix<f64>, inertia_t: &DMatrix<f64>) -> Option<(DMatrix<f64>, f64)> {
    let sym = (inertia_t + inertia_t.transpose()) * 0.5 - mass;
    let eig = SymmetricEigen::try_new(sym, f64::EPSILON, EIGEN_ITERATIONS)?;
    let kept = eig.eigenvalues.map(|v| v.max(0.0));
    let d = &eig.eigenvectors * DMatrix::from_diagonal(&kept) * eig.eigenvectors.transpose();
    let l = mass.clone().cholesky()?.l();
    let l_inv = l.clone().try_inverse()?;
    let whitened = &l_inv * (mass + &d) * l_inv.transpose();
    let ratio = SymmetricEigen::try_new((&whitened + whitened.transpose()) * 0.5, f64::EPSILON, EIGEN_ITERATIONS)?
        .eigenvalues
        .max();
    ratio.is_finite().then_some((d, ratio))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_damped_joint_adds_its_damping_over_the_period_and_a_rigid_body_adds_nothing() {
        // Two uncoupled joints, M = diag(2, 1e-4); MuJoCo's implicit damping b = (0, 2) at T = 2 ms gives the
        // period's gain (M + T b)⁻¹, so D_T = diag(0, T b) = diag(0, 4e-3) and the ratio is 1 + 4e-3/1e-4 = 41.
        let mass = DMatrix::from_diagonal(&ilnn_core::nalgebra::DVector::from_vec(vec![2.0, 1e-4]));
        let period = DMatrix::from_diagonal(&ilnn_core::nalgebra::DVector::from_vec(vec![2.0, 1e-4 + 0.002 * 2.0]));
        let (d, ratio) = extra_inertia(&mass, &period).unwrap();
        assert!((d[(1, 1)] - 4e-3).abs() < 1e-15 && d[(0, 0)].abs() < 1e-15 && d[(0, 1)].abs() < 1e-15, "{d}");
        assert!((ratio - 41.0).abs() < 1e-9, "{ratio}");
        // A rigid body: the period's inertia is M itself (to rounding), nothing added, ratio 1.
        let (d, ratio) = extra_inertia(&mass, &mass).unwrap();
        assert!(d.iter().all(|v| v.abs() < 1e-15) && (ratio - 1.0).abs() < 1e-12, "{d} {ratio}");
        // A period that seems lighter than M (an actuator's own dynamics, say) adds nothing either.
        let lighter = &mass * 0.5;
        let (d, ratio) = extra_inertia(&mass, &lighter).unwrap();
        assert!(d.iter().all(|v| v.abs() < 1e-15) && (ratio - 1.0).abs() < 1e-12, "{d} {ratio}");
    }
}
