//! What the built-in baselines share: their feedback gains derived from a bandwidth, the gains' table text,
//! and the joint error of a sample.

use ilnn_core::{FeedbackScale, Reference};

/// `key=[v0 v1 ..]` with four decimals.
pub(crate) fn gains_text(key: &str, v: &[f64]) -> String {
    format!("{key}=[{}]", v.iter().map(|g| format!("{g:.4}")).collect::<Vec<_>>().join(" "))
}

/// PD feedback derived from `s` into `kp`, `kd` (`K_p = ω² M̄`, `K_d = 2ω M̄`), each unless given; returns the
/// keys set.
pub(crate) fn derive_pd(
    kp: &mut Vec<f64>,
    kd: &mut Vec<f64>,
    s: &FeedbackScale,
    given: &dyn Fn(&str) -> bool,
) -> Vec<&'static str> {
    let mut set = Vec::new();
    derive("kp", kp, s.stiffness(), given, &mut set);
    derive("kd", kd, s.damping(), given, &mut set);
    set
}

/// `kp=[..] kd=[..] (N·m/rad, N·m·s/rad)`: joint-space PD gains for comparison tables.
pub(crate) fn pd_text(kp: &[f64], kd: &[f64]) -> String {
    format!("{} {} (N·m/rad, N·m·s/rad)", gains_text("kp", kp), gains_text("kd", kd))
}

/// Set `slot` to `value` unless `key` is given, recording the key.
pub(crate) fn derive(
    key: &'static str,
    slot: &mut Vec<f64>,
    value: Vec<f64>,
    given: &dyn Fn(&str) -> bool,
    set: &mut Vec<&'static str>,
) {
    if !given(key) {
        *slot = value;
        set.push(key);
    }
}

/// Error and its rate of joint `j` at sample `k`: `e = q_des − q`, `ė = qd_des − qd`.
#[inline]
pub(crate) fn joint_errors(reference: &Reference, k: usize, x: &[f64], j: usize) -> (f64, f64) {
    let dof = reference.tracked;
    (reference.q_at(k)[j] - x[j], reference.qd_at(k)[j] - x[dof + j])
}

/// Zero-phase first-order low-pass over the sample axis of `v` (`len × dof`, row-major), samples `0..len`.
pub(crate) fn filtfilt(v: &mut [f64], dof: usize, len: usize, alpha: f64) {
    for j in 0..dof {
        for k in 1..len {
            v[k * dof + j] = alpha * v[(k - 1) * dof + j] + (1.0 - alpha) * v[k * dof + j];
        }
        for k in (0..len.saturating_sub(1)).rev() {
            v[k * dof + j] = alpha * v[(k + 1) * dof + j] + (1.0 - alpha) * v[k * dof + j];
        }
    }
}

/// Two samples of two joints: `q_des = [0.1, 0.2] → [0.3, 0.4]`, `qd_des = [1, 2] → [3, 4]` (the baselines'
/// hand-worked tests).
#[cfg(test)]
pub(crate) fn two_sample_reference() -> Reference {
    Reference { period: 0.01, tracked: 2, q: vec![0.1, 0.2, 0.3, 0.4], qd: vec![1.0, 2.0, 3.0, 4.0] }
}
