//! What an experiment tracks, and so the unit and the symbol of its errors in every message, summary,
//! trace column and plot axis.

use serde::{Deserialize, Serialize};

/// The tracked coordinates: the controlled joints, or the position of a site (`[task]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tracked {
    /// The controlled joints `q` (hinges), in rad.
    Joints,
    /// The world position `p` of a site, in m.
    Task,
}

impl Tracked {
    /// Task space when the experiment has a `[task]`, else the joints.
    pub fn of(task_space: bool) -> Self {
        if task_space { Tracked::Task } else { Tracked::Joints }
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
        }
    }

    /// The symbol of a tracked position: `q` (joints) or `p` (a site's position); trace columns are
    /// `q0..`/`q_des0..` or `p0..`/`p_des0..`.
    pub fn symbol(self) -> &'static str {
        match self {
            Tracked::Joints => "q",
            Tracked::Task => "p",
        }
    }

    /// What one coordinate is called in a plot: `joint 0` or `p_x`-like `axis 0`.
    pub fn coordinate(self, j: usize) -> String {
        match self {
            Tracked::Joints => format!("joint {j}"),
            Tracked::Task => format!("axis {j}"),
        }
    }
}
