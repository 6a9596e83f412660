//! What the run's safeguard leaves in the outputs: its part of a checkpoint, and the one warning a run whose
//! safeguard responded gives ([`crate::run::guard`], [`ilnn_core::trial::safeguard`]).

use serde::{Deserialize, Serialize};

use ilnn_core::trial::safeguard::{Safeguard, SafeguardEvent};

/// What a checkpoint keeps of the safeguard: its running state and the learned state the best whole trial
/// started from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuardCheckpoint {
    /// The safeguard's running state.
    pub watch: Safeguard,
    /// The learned state the best whole trial started from (`None` before the first whole trial).
    pub best_state: Option<serde_json::Value>,
}

/// The one warning of a run whose safeguard responded: the first response and how many there were, in the
/// run's coordinate names and unit.
pub fn safeguard_warning(
    events: &[SafeguardEvent],
    responses: usize,
    coordinates: &[String],
    unit: &str,
) -> Option<String> {
    let first = events.first()?;
    let name = coordinates.get(first.coordinate).map_or("?", String::as_str);
    let every = events.iter().find(|e| e.every).map_or(String::new(), |e| {
        format!("; after trial {} it grew again and every coordinate's step was lowered", e.trial)
    });
    let more = match (responses, events.last()) {
        (0 | 1, _) | (_, None) => String::new(),
        (k, Some(last)) => format!(" ({k} responses in all, the last after trial {})", last.trial),
    };
    Some(format!(
        "the error of `{name}` grew trial after trial to {:.3e} {unit} in trial {}, {:.1} times its best \
         ({:.3e} {unit}): the run went back to the learned state of trial {} and lowered that coordinate's \
         learning step to {} of its own{every}{more}; summary.json `safeguard` lists each response, and \
         `[safeguard] enabled = false` turns this off (docs/algorithm.md, \"Departures\")",
        first.error,
        first.trial,
        first.error / first.best,
        first.best,
        first.restored_trial,
        first.step
    ))
}
