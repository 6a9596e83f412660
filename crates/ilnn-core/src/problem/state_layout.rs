//! Where a plant's state keeps what the runner and the set-up read: the `n` tracked coordinates `y` and
//! their rates `ẏ`, and the `m` joints `q`, `q̇` when the plant is an arm.
//!
//! The two layouts of an arm:
//!
//! ```text
//! joint space:  x = [q; q̇]            (y = q, n = m, n_x = 2m)
//! task space:   x = [p; ṗ; q; q̇]      (y = p, n axes of a frame, n_x = 2n + 2m)
//! ```
//!
//! A plant declares its layout with [`crate::Plant::layout`]; one that does not is read as
//! `x = [y; ẏ; rest]` with `y` as many as the reference tracks ([`StateLayout::tracking`]).

use crate::error::CoreError;

/// The layout of a plant's state `x` (length [`StateLayout::state_dim`]).
///
/// ```
/// use ilnn_core::StateLayout;
/// // A 3-joint arm tracking 2 task axes: x = [p; ṗ; q; q̇].
/// let l = StateLayout::task_space(2, 3);
/// let x = [0.1, 0.2, 1.0, 2.0, 7.0, 8.0, 9.0, -7.0, -8.0, -9.0];
/// assert_eq!((l.tracked_positions(&x), l.tracked_rates(&x)), (&[0.1, 0.2][..], &[1.0, 2.0][..]));
/// assert_eq!((l.joint_positions(&x), l.joint_rates(&x)), (&[7.0, 8.0, 9.0][..], &[-7.0, -8.0, -9.0][..]));
/// assert_eq!(l.rest(&x), &x[4..]);
/// assert_eq!(StateLayout::joint_space(3).joint_positions(&x[4..]), &[7.0, 8.0, 9.0][..]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    state_dim: usize,
    tracked: usize,
    joints: usize,
    /// Index of `q` in `x` (`q̇` follows it).
    joints_at: usize,
    /// Bit `j` set: tracked coordinate `j` is an orientation (a rotation vector's component, rad).
    rotations: u16,
}

impl StateLayout {
    /// An arm of `joints` joints tracked in joint space: `x = [q; q̇]`.
    pub fn joint_space(joints: usize) -> Self {
        Self { state_dim: 2 * joints, tracked: joints, joints, joints_at: 0, rotations: 0 }
    }

    /// An arm of `joints` joints tracking `tracked` coordinates of a frame: `x = [p; ṗ; q; q̇]`.
    pub fn task_space(tracked: usize, joints: usize) -> Self {
        Self { state_dim: 2 * tracked + 2 * joints, tracked, joints, joints_at: 2 * tracked, rotations: 0 }
    }

    /// This layout with the tracked coordinates `rotations` (indices) marked as orientations: components
    /// of a rotation vector, in rad, beside positions in m (a pose task).
    ///
    /// ```
    /// use ilnn_core::StateLayout;
    /// let pose = StateLayout::task_space(6, 7).with_rotations(&[3, 4, 5]);
    /// assert_eq!((pose.coordinate_unit(0), pose.coordinate_unit(4), pose.unit()), ("m", "rad", "m/rad"));
    /// assert!(pose.is_rotation(5) && !pose.is_rotation(2));
    /// ```
    pub fn with_rotations(mut self, rotations: &[usize]) -> Self {
        for &j in rotations.iter().filter(|j| **j < self.tracked.min(16)) {
            self.rotations |= 1 << j;
        }
        self
    }

    /// Whether tracked coordinate `j` is an orientation.
    pub fn is_rotation(&self, j: usize) -> bool {
        j < 16 && self.rotations & (1 << j) != 0
    }

    /// The unit of tracked coordinate `j`: `"rad"` for joints and orientations, `"m"` for a position.
    pub fn coordinate_unit(&self, j: usize) -> &'static str {
        if self.is_task_space() && !self.is_rotation(j) { "m" } else { "rad" }
    }

    /// A plant of `state_dim` states whose first `2·tracked` are `[y; ẏ]` and whose rest is its own (no
    /// joints known): the layout the runner reads when a plant declares none.
    pub fn tracking(tracked: usize, state_dim: usize) -> Result<Self, CoreError> {
        if 2 * tracked > state_dim {
            return Err(CoreError::Dimension(format!(
                "the plant's state has {state_dim} components, too few for {tracked} tracked coordinates and \
                 their rates"
            )));
        }
        Ok(Self { state_dim, tracked, joints: 0, joints_at: 2 * tracked, rotations: 0 })
    }

    /// The arm layout of a plant with `tracked` coordinates, `joints` joints and `state_dim` states:
    /// joint space when `state_dim = 2·joints` and the joints are tracked, task space when
    /// `state_dim = 2·tracked + 2·joints`.
    pub fn arm(tracked: usize, joints: usize, state_dim: usize) -> Result<Self, CoreError> {
        if tracked == joints && state_dim == 2 * joints {
            Ok(Self::joint_space(joints))
        } else if state_dim == 2 * tracked + 2 * joints {
            Ok(Self::task_space(tracked, joints))
        } else {
            Err(CoreError::Dimension(format!(
                "a state of {state_dim} components is neither [q; q̇] of {joints} joints nor [p; ṗ; q; q̇] of \
                 {tracked} tracked coordinates"
            )))
        }
    }

    /// Length `n_x` of the state.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// The tracked coordinates `n`.
    pub fn tracked(&self) -> usize {
        self.tracked
    }

    /// The joints `m` (0 for a plant that is not an arm).
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Whether the tracked coordinates are not the joints (a task-space layout).
    pub fn is_task_space(&self) -> bool {
        self.joints_at > 0 && self.joints > 0
    }

    /// The unit of the tracked positions in messages: `"m"` in task space (a point's coordinates), `"m/rad"`
    /// for a pose (positions in m, orientations in rad, [`StateLayout::coordinate_unit`]), `"rad"` for
    /// joints (a prismatic joint's metres are not told apart) and for orientations alone.
    ///
    /// ```
    /// use ilnn_core::StateLayout;
    /// assert_eq!(StateLayout::task_space(3, 7).unit(), "m");
    /// assert_eq!(StateLayout::joint_space(2).unit(), "rad");
    /// ```
    pub fn unit(&self) -> &'static str {
        let rotations = (0..self.tracked).filter(|j| self.is_rotation(*j)).count();
        match (self.is_task_space(), rotations) {
            (false, _) => "rad",
            (true, 0) => "m",
            (true, r) if r == self.tracked => "rad",
            _ => "m/rad",
        }
    }

    /// `y`: the tracked coordinates' positions.
    pub fn tracked_positions<'a>(&self, x: &'a [f64]) -> &'a [f64] {
        &x[..self.tracked]
    }

    /// `ẏ`: the tracked coordinates' rates.
    pub fn tracked_rates<'a>(&self, x: &'a [f64]) -> &'a [f64] {
        &x[self.tracked..2 * self.tracked]
    }

    /// `[y; ẏ]`, mutable (where a scenario perturbs the start or adds noise).
    pub fn tracked_pair_mut<'a>(&self, x: &'a mut [f64]) -> &'a mut [f64] {
        &mut x[..2 * self.tracked]
    }

    /// What follows `[y; ẏ]`: nothing in joint space, `[q; q̇]` in task space, a plant's own states.
    pub fn rest<'a>(&self, x: &'a [f64]) -> &'a [f64] {
        &x[2 * self.tracked..]
    }

    /// `q`: the joint positions.
    pub fn joint_positions<'a>(&self, x: &'a [f64]) -> &'a [f64] {
        &x[self.joints_at..self.joints_at + self.joints]
    }

    /// `q̇`: the joint rates.
    pub fn joint_rates<'a>(&self, x: &'a [f64]) -> &'a [f64] {
        &x[self.joints_at + self.joints..self.joints_at + 2 * self.joints]
    }

    /// Where `q̇` sits in the state: the rows of a linearisation's `F`, `B` that hold the joint rates.
    ///
    /// ```
    /// use ilnn_core::StateLayout;
    /// assert_eq!(StateLayout::joint_space(2).joint_rate_rows(), 2..4);
    /// assert_eq!(StateLayout::task_space(3, 7).joint_rate_rows(), 13..20); // x = [p; ṗ; q; q̇]
    /// ```
    pub fn joint_rate_rows(&self) -> std::ops::Range<usize> {
        self.joints_at + self.joints..self.joints_at + 2 * self.joints
    }

    /// `q`, mutable.
    pub fn joint_positions_mut<'a>(&self, x: &'a mut [f64]) -> &'a mut [f64] {
        &mut x[self.joints_at..self.joints_at + self.joints]
    }

    /// `q̇`, mutable.
    pub fn joint_rates_mut<'a>(&self, x: &'a mut [f64]) -> &'a mut [f64] {
        &mut x[self.joints_at + self.joints..self.joints_at + 2 * self.joints]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arm_layout_is_read_from_the_dimensions_and_odd_ones_are_refused() {
        assert_eq!(StateLayout::arm(3, 3, 6).unwrap(), StateLayout::joint_space(3));
        assert_eq!(StateLayout::arm(3, 7, 20).unwrap(), StateLayout::task_space(3, 7));
        // A planar 2-link arm tracking x, y: n = m, but the state says task space.
        let l = StateLayout::arm(2, 2, 8).unwrap();
        assert!(l.is_task_space() && !StateLayout::joint_space(2).is_task_space());
        assert!(StateLayout::arm(2, 3, 7).unwrap_err().to_string().contains("neither"));
        assert!(StateLayout::tracking(4, 7).is_err());
        let t = StateLayout::tracking(1, 5).unwrap();
        assert_eq!((t.rest(&[0.0, 1.0, 2.0, 3.0, 4.0]), t.joints()), (&[2.0, 3.0, 4.0][..], 0));
    }
}
