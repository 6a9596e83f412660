//! The run's side of the safeguard ([`ilnn_core::trial::safeguard`]): the learned state the best whole
//! trial started from, kept as the trials go; a response puts it back into the controller with the lowered
//! learning steps (what a checkpoint saves of it and the run's warning are in `record::safeguard_record`).

use ilnn_core::trial::safeguard::{Safeguard, SafeguardConfig, SafeguardEvent, Verdict};
use ilnn_core::{CoreError, Learner, TrialSummary};

use crate::record::safeguard_record::GuardCheckpoint;

/// The safeguard of a run, with the learned state it would go back to.
#[derive(Debug, Clone)]
pub(crate) struct Guard {
    watch: Safeguard,
    best_state: Option<serde_json::Value>,
    samples: usize,
}

impl Guard {
    /// A guard over `n` coordinates settling at `floor` (the deadzone's, `ε/Λ`), continuing `resumed` when
    /// given; `None` when `config` is off.
    pub(crate) fn new(
        config: SafeguardConfig,
        floor: f64,
        n: usize,
        samples: usize,
        resumed: Option<GuardCheckpoint>,
    ) -> Option<Self> {
        if !config.enabled {
            return None;
        }
        let (watch, best_state) = match resumed {
            Some(g) => (g.watch, g.best_state),
            None => (Safeguard::new(config, vec![floor; n]), None),
        };
        Some(Self { watch, best_state, samples })
    }

    /// After trial `t`, which started from the learned state `started`: keep that state when `t` is the best
    /// whole trial so far, or respond by restoring the best one into `ctrl` with the lowered steps. The
    /// response's event, if any.
    pub(crate) fn after<C: Learner<State = serde_json::Value> + ?Sized>(
        &mut self,
        t: &TrialSummary,
        started: &Option<serde_json::Value>,
        ctrl: &mut C,
    ) -> Result<Option<SafeguardEvent>, CoreError> {
        match self.watch.observe(t, self.samples) {
            Verdict::Carry => Ok(None),
            Verdict::Best => {
                self.best_state.clone_from(started);
                Ok(None)
            }
            Verdict::Respond { .. } => {
                if let Some(state) = self.best_state.clone() {
                    ctrl.restore_state(state)?;
                }
                ctrl.set_learning_steps(&self.watch.step);
                Ok(self.watch.events.last().cloned())
            }
        }
    }

    /// What a checkpoint saves.
    pub(crate) fn checkpoint(&self) -> GuardCheckpoint {
        GuardCheckpoint { watch: self.watch.clone(), best_state: self.best_state.clone() }
    }

    /// The responses kept (the first and the latest, [`ilnn_core::trial::safeguard::EVENTS_KEPT`]) and how
    /// many there were in all.
    pub(crate) fn events(&self) -> (&[SafeguardEvent], usize) {
        (&self.watch.events, self.watch.responses)
    }
}
