//! Orientations as tracked coordinates: the rotation vector `φ` of a frame's orientation `R` relative to a
//! fixed origin `R_0`, in world axes,
//!
//! ```text
//! R = exp(φ^) R_0,    φ = log(R R_0ᵀ),    ω = J_l(φ) φ̇,    φ̇ = J_l(φ)⁻¹ ω
//! ```
//!
//! (`ω` the frame's angular velocity in world axes, `J_l` the left Jacobian of SO(3)), and the geodesic
//! between two orientations, `R(s) = exp(s ω_ab^) R_a` with `ω_ab = log(R_b R_aᵀ)`, which
//! [`ReferenceSpec::MinimumJerk`](crate::ReferenceSpec::MinimumJerk) follows with the minimum-jerk
//! profile `s(τ)` for the rotation coordinates of a task ([`minimum_jerk_on_so3`]).
//!
//! The chart is valid for `|φ| < π` (the origin is the frame's orientation at the initial posture, so a
//! task's rotations stay well inside it).

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::problem::reference::Reference;

/// `R = exp(φ^)`.
pub fn exp(phi: &Vector3<f64>) -> Matrix3<f64> {
    *Rotation3::new(*phi).matrix()
}

/// `φ = log(R)` for a rotation matrix `R` (`|φ| ≤ π`): `θ = atan2(|v|, (tr R − 1)/2)` with
/// `v = vee(R − Rᵀ)/2 = sin θ · axis`, and `φ = θ v / |v|` (`φ = v` below `θ = 1e-8`), precise at small
/// angles, where the tracked errors are; within 1e-6 rad of `π`, where `v` vanishes, nalgebra's axis from
/// the symmetric part.
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
    let s = v.norm();
    let theta = s.atan2((r.trace() - 1.0) * 0.5);
    if theta < 1e-8 {
        v
    } else if theta < std::f64::consts::PI - 1e-6 {
        v * (theta / s)
    } else {
        Rotation3::from_matrix_eps(r, 1e-12, 100, Rotation3::identity()).scaled_axis() // at most 100 iterations
    }
}

/// `φ^`, the cross-product matrix.
fn hat(p: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -p[2], p[1], p[2], 0.0, -p[0], -p[1], p[0], 0.0)
}

/// The left Jacobian `J_l(φ) = I + (1 − cos θ)/θ² φ^ + (θ − sin θ)/θ³ (φ^)²`, `θ = |φ|`: `ω = J_l(φ) φ̇`.
pub fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t = phi.norm();
    let h = hat(phi);
    let (a, b) = if t < 1e-4 {
        (0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0)
    } else {
        ((1.0 - t.cos()) / (t * t), (t - t.sin()) / (t * t * t))
    };
    Matrix3::identity() + h * a + h * h * b
}

/// `J_l(φ)⁻¹ = I − ½ φ^ + (1/θ² − (1 + cos θ)/(2θ sin θ)) (φ^)²`: `φ̇ = J_l(φ)⁻¹ ω`.
pub fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let t = phi.norm();
    let h = hat(phi);
    let c = if t < 1e-4 { 1.0 / 12.0 + t * t / 720.0 } else { 1.0 / (t * t) - (1.0 + t.cos()) / (2.0 * t * t.sin()) };
    Matrix3::identity() - h * 0.5 + h * h * c
}

/// The geodesic from `φ_a` to `φ_b` (rotation vectors about the same origin) at `s ∈ [0, 1]` moving at
/// `ṡ` (1/s): the rotation vector `φ(s) = log(exp(s ω_ab^) exp(φ_a^))` and its rate
/// `φ̇ = J_l(φ)⁻¹ ṡ ω_ab`, `ω_ab = log(exp(φ_b^) exp(φ_a^)ᵀ)`.
pub fn geodesic(phi_a: &Vector3<f64>, phi_b: &Vector3<f64>, s: f64, ds: f64) -> (Vector3<f64>, Vector3<f64>) {
    let ra = exp(phi_a);
    let w = log(&(exp(phi_b) * ra.transpose()));
    let phi = log(&(exp(&(w * s)) * ra));
    (phi, left_jacobian_inverse(&phi) * (w * ds))
}

/// Replace the three coordinates `cols` of a minimum-jerk reference through `waypoints` (rotation vectors in
/// those columns) by the geodesics between the waypoints' orientations at the same profile `s(τ)`: each
/// segment turns about one fixed axis, at rest at every waypoint.
pub fn minimum_jerk_on_so3(reference: &mut Reference, waypoints: &[Vec<f64>], durations: &[f64], cols: [usize; 3]) {
    let n = reference.tracked;
    for k in 0..=reference.intervals() {
        let t = k as f64 * reference.period;
        let (seg, s, ds) = crate::problem::reference_spec::minimum_jerk_phase(durations, t);
        let at = |w: &Vec<f64>| Vector3::new(w[cols[0]], w[cols[1]], w[cols[2]]);
        let (phi, rate) = geodesic(&at(&waypoints[seg]), &at(&waypoints[seg + 1]), s, ds);
        for (i, c) in cols.iter().enumerate() {
            reference.q[k * n + c] = phi[i];
            reference.qd[k * n + c] = rate[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_jacobians_invert_each_other_and_match_finite_differences() {
        for phi in [Vector3::new(0.3, -0.7, 1.1), Vector3::new(1e-6, 0.0, 2e-6), Vector3::new(0.0, 2.9, 0.1)] {
            let err = (left_jacobian(&phi) * left_jacobian_inverse(&phi) - Matrix3::identity()).amax();
            assert!(err < 1e-12, "{phi}: {err:e}");
            // ω = J_l(φ) φ̇: the angular velocity of exp(φ(t)) for φ(t) = φ + t v, by differences.
            let v = Vector3::new(0.2, 0.5, -0.4);
            let h = 1e-6;
            let rd = (exp(&(phi + v * h)) - exp(&(phi - v * h))) / (2.0 * h);
            let w_hat = rd * exp(&phi).transpose();
            let w = Vector3::new(w_hat[(2, 1)], w_hat[(0, 2)], w_hat[(1, 0)]);
            assert!((w - left_jacobian(&phi) * v).amax() < 1e-8, "{phi}: {w} vs {}", left_jacobian(&phi) * v);
        }
    }

    #[test]
    fn log_inverts_exp_from_tiny_angles_to_near_pi() {
        for phi in [
            Vector3::new(3e-12, -1e-12, 2e-12),
            Vector3::new(1e-7, 2e-7, -3e-7),
            Vector3::new(0.3, -0.7, 1.1),
            Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-7),
        ] {
            let back = log(&exp(&phi));
            assert!(
                (back - phi).amax() < 1e-9 * (1.0 + phi.norm()) && back.iter().all(|v| v.is_finite()),
                "{phi} → {back}"
            );
            // Relative precision at small angles (what the tracked errors are made of).
            if phi.norm() < 1e-6 {
                assert!((back - phi).norm() < 1e-9 * phi.norm(), "{phi} → {back}");
            }
        }
        // A matrix a hair off orthonormal (as a simulator's is) at the identity: finite, tiny.
        let r = Matrix3::identity() * (1.0 + 1e-15);
        assert!(log(&r).norm() < 1e-14);
    }

    #[test]
    fn a_small_chart_error_is_the_geodesic_rotation_error_within_one_percent_up_to_a_third_of_a_radian() {
        // log(R_d Rᵀ) ≈ J_l(φ) (φ_d − φ), and J_l's singular values lie within 0.6 % of 1 for |φ| ≤ 0.35.
        for phi in [Vector3::new(0.3, 0.0, 0.1), Vector3::new(-0.1, 0.2, -0.25), Vector3::new(0.0, 0.0, 0.35)] {
            for d in [Vector3::new(1e-5, 0.0, 0.0), Vector3::new(0.0, -2e-5, 1e-5), Vector3::new(3e-6, 3e-6, 3e-6)] {
                let geodesic = log(&(exp(&(phi + d)) * exp(&phi).transpose())).norm();
                let ratio = geodesic / d.norm();
                assert!((ratio - 1.0).abs() < 0.01, "{phi}, {d}: {ratio}");
            }
            let sv = left_jacobian(&phi).singular_values();
            assert!(sv.iter().all(|s| (s - 1.0).abs() < 0.006), "{sv}");
        }
    }

    #[test]
    fn the_geodesic_turns_about_one_axis_from_a_to_b() {
        let (a, b) = (Vector3::new(0.2, -0.1, 0.4), Vector3::new(-0.3, 0.6, 0.1));
        let (start, _) = geodesic(&a, &b, 0.0, 1.0);
        let (end, _) = geodesic(&a, &b, 1.0, 1.0);
        assert!((start - a).amax() < 1e-12 && (end - b).amax() < 1e-12);
        let ra = exp(&a);
        let axis = log(&(exp(&b) * ra.transpose()));
        for s in [0.25, 0.5, 0.8] {
            let (phi, rate) = geodesic(&a, &b, s, 2.0);
            // R(s) R_aᵀ is a rotation by s·ω_ab.
            assert!((log(&(exp(&phi) * ra.transpose())) - axis * s).amax() < 1e-12);
            // φ̇ against differences of φ(s(t)) with ṡ = 2.
            let h = 1e-6;
            let fd = (geodesic(&a, &b, s + 2.0 * h, 0.0).0 - geodesic(&a, &b, s - 2.0 * h, 0.0).0) / (2.0 * h);
            assert!((rate - fd).amax() < 1e-7, "{rate} vs {fd}");
        }
    }
}
