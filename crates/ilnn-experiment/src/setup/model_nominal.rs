//! The nominal `Ĝ_0` from the plant's model at a posture: the rows a network starts from, and the model
//! behind `nominal.along_path` in task space (asked at the posture measured when a network first acts).

use ilnn_core::nalgebra::DMatrix;
use ilnn_core::{Formulation, NominalModel};

use crate::config::loaded::LoadedExperiment;
use crate::plant::experiment_plant::{ExperimentPlant, PlantQueryError};

/// What a `model` nominal is taken from: the diagonal of the inertia only, the factor on it, and the
/// period's inertia `D_T` added to `M` ([`crate::setup::period_inertia`]; `None`: the rigid body's `M`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NominalSource {
    pub(crate) diagonal: bool,
    pub(crate) scale: f64,
    pub(crate) extra: Option<DMatrix<f64>>,
}

/// `scale · (M(q) + D_T)⁻¹` (or its diagonal form) at posture `q`, row-major, as `n` tracked rows: the
/// literal formulation tracks `[q; q̇]`, whose position rows of `G` are structural zeros above it.
pub(crate) fn nominal_at(
    plant: &mut dyn ExperimentPlant,
    q: &[f64],
    source: &NominalSource,
    n: usize,
) -> Result<Vec<f64>, PlantQueryError> {
    let rows = with_position_rows(input_matrix_with(plant, q, source.diagonal, source.extra.as_ref())?, n);
    Ok(rows.into_iter().flatten().map(|v| v * source.scale).collect())
}

/// The plant's input matrix at `q` ([`ExperimentPlant::input_matrix`]), with the inertia `extra` added to
/// `M` when given (joint space): `(M(q) + D_T)⁻¹`, or `diag(M(q) + D_T)⁻¹` when `diagonal`.
pub(crate) fn input_matrix_with(
    plant: &mut dyn ExperimentPlant,
    q: &[f64],
    diagonal: bool,
    extra: Option<&DMatrix<f64>>,
) -> Result<Vec<Vec<f64>>, PlantQueryError> {
    let Some(extra) = extra else { return plant.input_matrix(q, diagonal) };
    let inverse = crate::plant::experiment_plant::inverse_inertia(plant, q, diagonal, Some(extra))?;
    if !plant.state_layout()?.is_task_space() {
        return Ok(inverse);
    }
    let m = plant.dof();
    let rows = plant.input_matrix(q, false)?;
    let mut mass = vec![0.0; m * m];
    plant.mass_matrix(q, &mut mass);
    let jacobian = DMatrix::from_fn(rows.len(), m, |i, j| rows[i][j]) * DMatrix::from_row_slice(m, m, &mass);
    let g = jacobian * DMatrix::from_fn(m, m, |i, j| inverse[i][j]);
    Ok((0..g.nrows()).map(|r| g.row(r).iter().copied().collect()).collect())
}

/// Rows of `Ĝ` for `dof` tracked plant coordinates: `2·dof` in the literal formulation, `dof` in the composite.
pub(crate) fn tracked_rows(le: &LoadedExperiment, dof: usize) -> usize {
    if matches!(le.exp.controller.formulation, Formulation::Literal { .. }) { 2 * dof } else { dof }
}

/// Zero rows prepended up to `n` rows (the literal formulation's position rows).
pub(crate) fn with_position_rows(rows: Vec<Vec<f64>>, n: usize) -> Vec<Vec<f64>> {
    let m = rows.first().map_or(0, Vec::len);
    let zeros = n.saturating_sub(rows.len());
    std::iter::repeat_n(vec![0.0; m], zeros).chain(rows).collect()
}

/// `nominal.along_path`: the model's input matrix at the measured posture (a separate model instance).
pub(crate) struct ModelNominal {
    pub(crate) plant: Box<dyn ExperimentPlant>,
    pub(crate) layout: ilnn_core::StateLayout,
    pub(crate) diagonal: bool,
    /// The control period's inertia `D_T` added to `M` ([`input_matrix_with`]); `None`: the rigid body's.
    pub(crate) extra: Option<DMatrix<f64>>,
}

impl NominalModel for ModelNominal {
    fn input_matrix(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), ilnn_core::CoreError> {
        let q = self.layout.joint_positions(x);
        let g = input_matrix_with(self.plant.as_mut(), q, self.diagonal, self.extra.as_ref())
            .map_err(|e| ilnn_core::CoreError::PlantSetup(ilnn_core::PlantError::Simulator(e.to_string())))?;
        for (o, v) in out.iter_mut().zip(g.into_iter().flatten()) {
            *o = v;
        }
        Ok(())
    }

    /// `J̇ q̇ − J M⁻¹ b(q, q̇)` at the measured joints (`−M⁻¹ b` in joint space, `J = I`), from the model's
    /// `M`, `b`, `J` and `J̇ q̇` (`diagonal` does not apply: the drift is the model's own).
    fn drift(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), ilnn_core::CoreError> {
        use ilnn_core::nalgebra::{DMatrix, DVector};
        let (q, qd) = (self.layout.joint_positions(x), self.layout.joint_rates(x));
        let (m, n) = (q.len(), out.len());
        let (mut mass, mut bias) = (vec![0.0; m * m], vec![0.0; m]);
        self.plant.dynamics(q, qd, &mut mass, &mut bias);
        let (mut jac, mut jdqd) = (vec![0.0; n * m], vec![0.0; n]);
        self.plant.tracked_jacobian(q, qd, &mut jac, &mut jdqd);
        let minv_b =
            DMatrix::from_row_slice(m, m, &mass).lu().solve(&DVector::from_column_slice(&bias)).ok_or_else(|| {
                ilnn_core::CoreError::PlantSetup(ilnn_core::PlantError::Simulator(format!(
                    "the mass matrix is singular at q = {q:.4?} (nominal.f = \"model\")"
                )))
            })?;
        let drift = DVector::from_column_slice(&jdqd) - DMatrix::from_row_slice(n, m, &jac) * minv_b;
        out.copy_from_slice(drift.as_slice());
        Ok(())
    }
}
