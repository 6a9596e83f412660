//! What an experiment tracks, and so the unit and the symbol of its errors in every message, summary,
//! trace column and plot axis.

use serde::{Deserialize, Serialize};

/// The tracked coordinates: the controlled joints, the position of a site (`[task]`), or its pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracked {
    /// The controlled joints `q` (hinges), in rad.
    Joints,
    /// The world position `p` of a site, in m.
    Task,
    /// Its pose: position in m and orientation (`rx`, `ry`, `rz`: a rotation vector from the initial
    /// orientation) in rad; one error figure is the largest of either, `m/rad`.
    Pose,
}

impl Tracked {
    /// Task space when the experiment has a `[task]`, else the joints.
    pub fn of(task_space: bool) -> Self {
        if task_space { Tracked::Task } else { Tracked::Joints }
    }

    /// What a `[task]` with these `axes` tracks: a pose when any is an orientation (`rx`, `ry`, `rz`).
    ///
    /// ```
    /// use ilnn_experiment::Tracked;
    /// assert_eq!(Tracked::of_axes(&["x".into(), "rz".into()]), Tracked::Pose);
    /// assert_eq!(Tracked::Pose.unit(), "m/rad");
    /// ```
    pub fn of_axes(axes: &[String]) -> Self {
        if axes.iter().any(|a| a.starts_with('r')) { Tracked::Pose } else { Tracked::Task }
    }

    /// The unit of tracked coordinate `axis` (`x` … `rz`) of a task.
    pub fn axis_unit(axis: &str) -> &'static str {
        if axis.starts_with('r') { "rad" } else { "m" }
    }

    /// The unit of a tracked position and of its error: `rad` or `m`.
    ///
    /// ```
    /// use ilnn_experiment::Tracked;
    /// assert_eq!(Tracked::Task.unit(), "m");
    /// assert_eq!(Tracked::Joints.symbol(), "q");
    /// ```
    pub fn unit(self) -> &'static str {
        match self {
            Tracked::Joints => "rad",
            Tracked::Task => "m",
            Tracked::Pose => "m/rad",
        }
    }

    /// The symbol of a tracked position: `q` (joints) or `p` (a site's position); trace columns are
    /// `q0..`/`q_des0..` or `p0..`/`p_des0..`.
    pub fn symbol(self) -> &'static str {
        match self {
            Tracked::Joints => "q",
            Tracked::Task | Tracked::Pose => "p",
        }
    }

    /// What one coordinate is called in a plot: `joint 0` or `p_x`-like `axis 0`.
    pub fn coordinate(self, j: usize) -> String {
        match self {
            Tracked::Joints => format!("joint {j}"),
            Tracked::Task | Tracked::Pose => format!("axis {j}"),
        }
    }
}
