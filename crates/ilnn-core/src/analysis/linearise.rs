//! The plant's own sampled model: a central-difference linearisation of one control period,
//! `x(k+1) ≈ F x(k) + B u(k)` about `(x, u)`, taken through [`Plant::reset`] and [`Plant::step`] alone.
//!
//! It is the one-period map the plant really applies, so it carries whatever the simulator does within a
//! period: joint damping (MuJoCo integrates it implicitly), armature, the integrator and its substeps,
//! actuator gear and dynamics. [`crate::analysis::margin::SampledLoop::from_linearisation`] closes it with the
//! controller's law. The cost is `2 (n_x + m)` plant steps; nothing iterates.

use nalgebra::DMatrix;

use crate::error::PlantError;
use crate::problem::plant::Plant;

/// Relative size of the central differences: the step of a component `v` is `DELTA · max(1, |v|)` (of the
/// input's range where it is limited).
pub const DELTA: f64 = 1e-6;

/// `(F, B)` of one control period about state `x` and input `u` (`n_x × n_x` and `n_x × m`). The input is
/// moved inside the plant's limits first (by two steps of its difference), so no difference is clipped.
/// The plant is left reset to `x`. Errors: the plant's (a state it refuses, a step that fails).
///
/// ```
/// use ilnn_core::analysis::linearise::linearise_period;
/// use ilnn_core::{Plant, TwoLinkArm, TwoLinkParams};
/// let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
/// let (f, b) = linearise_period(&mut arm, &[0.3, -0.2, 0.0, 0.0], &[0.0, 0.0]).unwrap();
/// // Positions integrate velocities over the period T.
/// let t = arm.sample_period();
/// assert!((f[(0, 2)] / t - 1.0).abs() < 1e-3 && (f[(0, 0)] - 1.0).abs() < 1e-3, "{f}");
/// assert!(b[(2, 0)] > 0.0, "a shoulder torque speeds the shoulder up");
/// ```
pub fn linearise_period<P: Plant + ?Sized>(
    plant: &mut P,
    x: &[f64],
    u: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>), PlantError> {
    let (nx, m) = (plant.state_dim(), plant.input_dim());
    crate::problem::plant::check_len("state", x.len(), nx)?;
    crate::problem::plant::check_len("input", u.len(), m)?;
    let limits = plant.input_limits();
    let du: Vec<f64> = (0..m)
        .map(|b| match &limits {
            Some(l) if l[b].1 > l[b].0 => DELTA * 0.5 * (l[b].1 - l[b].0),
            _ => DELTA * u[b].abs().max(1.0),
        })
        .collect();
    let u0: Vec<f64> = (0..m)
        .map(|b| match &limits {
            Some(l) if l[b].1 > l[b].0 => u[b].clamp(l[b].0 + 2.0 * du[b], l[b].1 - 2.0 * du[b]),
            _ => u[b],
        })
        .collect();
    let mut after = vec![0.0; nx];
    let step_from = |plant: &mut P, x: &[f64], u: &[f64], out: &mut [f64]| -> Result<(), PlantError> {
        plant.reset(x)?;
        plant.step(u)?;
        plant.state(out);
        Ok(())
    };
    let mut f = DMatrix::<f64>::zeros(nx, nx);
    let mut xs = x.to_vec();
    let mut plus = vec![0.0; nx];
    for i in 0..nx {
        let d = DELTA * x[i].abs().max(1.0);
        xs[i] = x[i] + d;
        step_from(plant, &xs, &u0, &mut plus)?;
        xs[i] = x[i] - d;
        step_from(plant, &xs, &u0, &mut after)?;
        xs[i] = x[i];
        for r in 0..nx {
            f[(r, i)] = (plus[r] - after[r]) / (2.0 * d);
        }
    }
    let mut b = DMatrix::<f64>::zeros(nx, m);
    let mut us = u0.clone();
    for c in 0..m {
        us[c] = u0[c] + du[c];
        step_from(plant, x, &us, &mut plus)?;
        us[c] = u0[c] - du[c];
        step_from(plant, x, &us, &mut after)?;
        us[c] = u0[c];
        for r in 0..nx {
            b[(r, c)] = (plus[r] - after[r]) / (2.0 * du[c]);
        }
    }
    plant.reset(x)?;
    Ok((f, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::plant::StepInfo;

    /// One joint with implicit damping (MuJoCo's Euler): `v' = (M v + T u)/(M + T b)`, `q' = q + T v'`.
    struct Damped {
        x: [f64; 2],
        m: f64,
        b: f64,
        t: f64,
    }

    impl Plant for Damped {
        fn state_dim(&self) -> usize {
            2
        }
        fn input_dim(&self) -> usize {
            1
        }
        fn sample_period(&self) -> f64 {
            self.t
        }
        fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
            self.x = [x0[0], x0[1]];
            Ok(())
        }
        fn state(&self, x: &mut [f64]) {
            x.copy_from_slice(&self.x);
        }
        fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
            let v = (self.m * self.x[1] + self.t * u[0]) / (self.m + self.t * self.b);
            self.x = [self.x[0] + self.t * v, v];
            Ok(StepInfo::default())
        }
        fn input_limits(&self) -> Option<Vec<(f64, f64)>> {
            Some(vec![(-1.0, 1.0)])
        }
    }

    #[test]
    fn a_damped_joint_linearises_to_its_exact_map_even_at_its_input_limit() {
        let (m, b, t) = (1e-4, 0.01, 0.02);
        let mut p = Damped { x: [0.0; 2], m, b, t };
        let (f, bu) = linearise_period(&mut p, &[0.4, 0.3], &[1.0]).unwrap();
        let s = m / (m + t * b);
        let want_f = [1.0, t * s, 0.0, s];
        let want_b = [t * t / (m + t * b), t / (m + t * b)];
        for (got, want) in f.transpose().iter().zip(want_f) {
            assert!((got - want).abs() < 1e-8, "F {f} vs {want_f:?}");
        }
        for (got, want) in bu.iter().zip(want_b) {
            assert!((got - want).abs() < 1e-8 * want.abs().max(1.0), "B {bu} vs {want_b:?}");
        }
        assert_eq!(p.x, [0.4, 0.3], "left reset to x");
    }
}
