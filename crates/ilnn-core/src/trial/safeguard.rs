//! The safeguard of a learning run (`[safeguard]`; not in the paper): when one tracked coordinate's error
//! grows trial after trial well above its best, the run goes back to the learned state of its best trial
//! and lowers that coordinate's learning step, so that a run that learned never ends far above its best.
//!
//! It watches whole trials only (a segmental run's shorter ones are not comparable). Coordinate `j`
//! responds after trial `i` when
//!
//! ```text
//! e_j(i) > e_j(i−1) > … > e_j(i−G)        (G = growth_trials growths in a row)
//! e_j(i) > above_best · min_{t ≤ i} e_j(t)
//! e_j(i) > ABOVE_FLOOR · ε/Λ               (the deadzone lets it settle there)
//! ```
//!
//! and the response is: restore the learned state the best whole trial (lowest `max_j e_j`) started from,
//! and multiply coordinate `j`'s learning step by `step_factor`; when `j`'s step was lowered before and it
//! grows again (the growth comes through the other coordinates' learning), every coordinate's step. Robust ILC lowers the learning gain where the loop does not contract for the same
//! reason (docs/algorithm.md, "Departures"). Each response halves steps, so the responses end or the
//! learning freezes at the best trial's state: the error stays within `above_best` of its best.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::trial::log::TrialSummary;

/// How many times the deadzone's floor `ε/Λ` an error must be above before the safeguard acts on it.
pub const ABOVE_FLOOR: f64 = 10.0;

/// Responses [`Safeguard::events`] keeps: the first and the latest ones (a checkpoint stays the same size
/// over any number of trials); [`Safeguard::responses`] counts them all.
pub const EVENTS_KEPT: usize = 64;

/// "No error seen yet" in [`Safeguard::best_by`] and [`Safeguard::last_by`]: the largest finite `f64`, so
/// that a checkpoint's JSON holds it (an infinity would be written as null).
pub const NONE_YET: f64 = f64::MAX;

/// The safeguard's settings (`[safeguard]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafeguardConfig {
    /// Whether a learning controller's run watches for growth at all. Default true.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Growths in a row, trial to trial, of one coordinate's error before the run responds. Default 2.
    #[serde(default = "default_growth_trials")]
    pub growth_trials: usize,
    /// Factor above the coordinate's best error it must also be. Default 2.
    #[serde(default = "default_above_best")]
    pub above_best: f64,
    /// Factor on that coordinate's learning step at each response, in (0, 1). Default 0.5.
    #[serde(default = "default_step_factor")]
    pub step_factor: f64,
}

fn yes() -> bool {
    true
}
fn default_growth_trials() -> usize {
    2
}
fn default_above_best() -> f64 {
    2.0
}
fn default_step_factor() -> f64 {
    0.5
}

impl Default for SafeguardConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            growth_trials: default_growth_trials(),
            above_best: default_above_best(),
            step_factor: default_step_factor(),
        }
    }
}

impl SafeguardConfig {
    /// One line for `validate`: whether a learning run responds to an error that grows back, when, how, and
    /// why (the default, or the file's `[safeguard]`).
    ///
    /// ```
    /// use ilnn_core::trial::safeguard::SafeguardConfig;
    /// assert!(SafeguardConfig::default().describe().starts_with("safeguard: on (the default):"));
    /// let off = SafeguardConfig { enabled: false, ..SafeguardConfig::default() };
    /// assert!(off.describe().starts_with("safeguard: off"));
    /// ```
    pub fn describe(&self) -> String {
        if !self.enabled {
            return "safeguard: off, as `[safeguard] enabled = false` asks: the laws run every trial as they are \
                    (the paper)"
                .to_owned();
        }
        let why = if self.is_default() { "the default" } else { "as `[safeguard]` sets" };
        format!(
            "safeguard: on ({why}): where one coordinate's error grows {} trials in a row to more than {} times its \
             best (and {ABOVE_FLOOR} times its deadzone floor), the run goes back to the best trial's learned state and \
             multiplies that coordinate's learning step by {} (not in the paper; `[safeguard] enabled = false` turns \
             it off)",
            self.growth_trials, self.above_best, self.step_factor
        )
    }

    /// Whether every key is at its default (the saved experiment then leaves the section out).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The first key out of range, by name.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.growth_trials == 0 {
            return Err(ConfigError::new("safeguard.growth_trials", "must be at least 1 (growths in a row)"));
        }
        if !(self.above_best.is_finite() && self.above_best >= 1.0) {
            return Err(ConfigError::new("safeguard.above_best", format!("{} must be at least 1", self.above_best)));
        }
        if !(self.step_factor > 0.0 && self.step_factor < 1.0) {
            return Err(ConfigError::new(
                "safeguard.step_factor",
                format!("{} must be in (0, 1): the factor that lowers the learning step", self.step_factor),
            ));
        }
        Ok(())
    }
}

/// One response: after which trial, for which coordinate, the error then and at its best, the trial whose
/// learned state the run went back to, and the coordinate's learning step after it (a factor on the
/// configured one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SafeguardEvent {
    /// The trial after which it responded (0-based).
    pub trial: usize,
    /// The coordinate (index into the tracked coordinates).
    pub coordinate: usize,
    /// That coordinate's error in `trial`.
    pub error: f64,
    /// Its best (lowest) whole-trial error so far.
    pub best: f64,
    /// The best whole trial, whose starting learned state was restored.
    pub restored_trial: usize,
    /// The coordinate's learning step after the response, as a factor on the configured one.
    pub step: f64,
    /// Whether every coordinate's step was lowered (this coordinate's had been before), not only its own.
    #[serde(default)]
    pub every: bool,
}

/// What the safeguard asks of the run after a trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Nothing to do.
    Carry,
    /// This trial is the best so far: keep the learned state it started from.
    Best,
    /// Restore the best trial's learned state and lower `coordinate`'s step by the factor (the event is
    /// recorded).
    Respond {
        /// The coordinate whose error grew.
        coordinate: usize,
    },
}

/// The safeguard's running state: what it has seen of the whole trials (plain serde data, in a checkpoint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Safeguard {
    /// Its settings.
    pub config: SafeguardConfig,
    /// The deadzone's floor `ε/Λ` of each coordinate (tracked unit).
    pub floor: Vec<f64>,
    /// The best whole trial so far and its largest error.
    pub best: Option<(usize, f64)>,
    /// Each coordinate's lowest whole-trial error ([`NONE_YET`] before the first).
    pub best_by: Vec<f64>,
    /// Each coordinate's error in the last whole trial ([`NONE_YET`] before the first and after a response).
    pub last_by: Vec<f64>,
    /// Each coordinate's growths in a row up to the last whole trial.
    pub growing: Vec<usize>,
    /// Each coordinate's learning step, as a factor on the configured one.
    pub step: Vec<f64>,
    /// The first response and the latest ones, at most [`EVENTS_KEPT`].
    pub events: Vec<SafeguardEvent>,
    /// Every response so far, counted.
    #[serde(default)]
    pub responses: usize,
}

impl Safeguard {
    /// A safeguard for `floor.len()` coordinates whose deadzone lets them settle at `floor`.
    ///
    /// ```
    /// use ilnn_core::trial::safeguard::{Safeguard, SafeguardConfig, Verdict};
    /// let mut g = Safeguard::new(SafeguardConfig::default(), vec![1e-7]);
    /// let mut verdicts = Vec::new();
    /// for e in [1e-2, 1e-4, 2e-5, 3e-5, 5e-5] {
    ///     verdicts.push(g.observe_errors(verdicts.len(), &[e]));
    /// }
    /// // Best at 2e-5 (trial 2); two growths in a row to 5e-5, 2.5 times it (above 2): respond.
    /// assert_eq!(verdicts[2], Verdict::Best);
    /// assert_eq!(verdicts[4], Verdict::Respond { coordinate: 0 });
    /// assert_eq!((g.events[0].restored_trial, g.step[0]), (2, 0.5));
    /// ```
    pub fn new(config: SafeguardConfig, floor: Vec<f64>) -> Self {
        let n = floor.len();
        Self {
            config,
            floor,
            best: None,
            best_by: vec![NONE_YET; n],
            last_by: vec![NONE_YET; n],
            growing: vec![0; n],
            step: vec![1.0; n],
            events: Vec::new(),
            responses: 0,
        }
    }

    /// The verdict on a trial: [`Verdict::Carry`] for a trial that was not whole (its errors are not
    /// comparable) or a safeguard that is off.
    pub fn observe(&mut self, t: &TrialSummary, samples: usize) -> Verdict {
        if !self.config.enabled || !t.completed || t.horizon < samples || t.max_abs_error_by.len() != self.floor.len() {
            return Verdict::Carry;
        }
        self.observe_errors(t.trial, &t.max_abs_error_by)
    }

    /// [`Safeguard::observe`] on a whole trial's errors `by` (one per coordinate).
    pub fn observe_errors(&mut self, trial: usize, by: &[f64]) -> Verdict {
        let worst = by.iter().fold(0.0f64, |a, e| a.max(*e));
        let mut respond: Option<usize> = None;
        for (j, &e) in by.iter().enumerate() {
            self.growing[j] = if e > self.last_by[j] { self.growing[j] + 1 } else { 0 };
            self.last_by[j] = e;
            self.best_by[j] = self.best_by[j].min(e);
            let grew = self.growing[j] >= self.config.growth_trials
                && e > self.config.above_best * self.best_by[j]
                && e > ABOVE_FLOOR * self.floor[j];
            // The coordinate furthest above its best responds first.
            if grew && respond.is_none_or(|r| e / self.best_by[j] > by[r] / self.best_by[r]) {
                respond = Some(j);
            }
        }
        let is_best = self.best.is_none_or(|(_, b)| worst < b);
        if is_best {
            self.best = Some((trial, worst));
            return Verdict::Best;
        }
        let Some(j) = respond else { return Verdict::Carry };
        let restored_trial = self.best.map_or(trial, |(t, _)| t);
        let every = self.step[j] < 1.0;
        if every {
            self.step.iter_mut().for_each(|s| *s *= self.config.step_factor);
        } else {
            self.step[j] *= self.config.step_factor;
        }
        if self.events.len() == EVENTS_KEPT {
            self.events.remove(1);
        }
        self.responses += 1;
        self.events.push(SafeguardEvent {
            trial,
            coordinate: j,
            error: by[j],
            best: self.best_by[j],
            restored_trial,
            step: self.step[j],
            every,
        });
        // After going back, the next trial is the best one again: count growths from it afresh.
        self.growing.iter_mut().for_each(|g| *g = 0);
        self.last_by.iter_mut().for_each(|v| *v = NONE_YET);
        Verdict::Respond { coordinate: j }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_that_keeps_falling_or_sits_on_its_floor_is_left_alone() {
        let mut g = Safeguard::new(SafeguardConfig::default(), vec![1e-6, 1e-6]);
        // Falling on both coordinates: every trial is the best.
        for (i, e) in [1e-1, 1e-2, 1e-3, 1e-4].iter().enumerate() {
            assert_eq!(g.observe_errors(i, &[*e, e / 2.0]), Verdict::Best);
        }
        // Fluctuating within 2 times its best: carried.
        for (i, e) in [1.2e-4, 1.4e-4, 1.45e-4].iter().enumerate() {
            assert_eq!(g.observe_errors(4 + i, &[*e, 5e-5]), Verdict::Carry);
        }
        // Growing, but below ten times the deadzone's floor: carried.
        let mut g = Safeguard::new(SafeguardConfig::default(), vec![1e-4]);
        for (i, e) in [1e-4, 2e-4, 4e-4, 8e-4].iter().enumerate() {
            let v = g.observe_errors(i, &[*e]);
            assert!(v != (Verdict::Respond { coordinate: 0 }), "trial {i}");
        }
        // Switched off: nothing.
        let config = SafeguardConfig { enabled: false, ..SafeguardConfig::default() };
        let mut g = Safeguard::new(config, vec![1e-7]);
        let t = TrialSummary {
            trial: 0,
            horizon: 10,
            completed: true,
            stopped_at: None,
            end: crate::trial::log::EndReason::Completed,
            max_abs_error: 1.0,
            max_abs_error_by: crate::ErrorsBy::from_slice(&[1.0]),
            max_error_sample: 0,
            rms_error: 0.0,
            max_abs_torque: 0.0,
            saturated_fraction: 0.0,
            first_saturation: None,
            first_joint_limit: None,
            notes: Default::default(),
        };
        assert_eq!(g.observe(&t, 10), Verdict::Carry);
    }

    #[test]
    fn the_coordinate_that_grows_responds_and_counts_afresh_from_the_restored_trial() {
        let mut g = Safeguard::new(SafeguardConfig::default(), vec![1e-7, 1e-7]);
        let errors = [[1e-3, 1e-3], [1e-5, 2e-5], [1e-5, 3e-5], [1e-5, 4.5e-5], [1e-5, 5e-5], [1e-5, 6e-5]];
        let v: Vec<Verdict> = errors.iter().enumerate().map(|(i, e)| g.observe_errors(i, e)).collect();
        assert_eq!(v[..3], [Verdict::Best, Verdict::Best, Verdict::Carry]);
        // Trial 3: coordinate 1 grew twice in a row to 2.25 times its best.
        assert_eq!(v[3], Verdict::Respond { coordinate: 1 });
        let first = SafeguardEvent {
            trial: 3,
            coordinate: 1,
            error: 4.5e-5,
            best: 2e-5,
            restored_trial: 1,
            step: 0.5,
            every: false,
        };
        assert_eq!(g.events[0], first);
        assert_eq!(g.step, [1.0, 0.5]);
        // Counted afresh: trial 4 is a first trial again, trial 5 one growth: no second response yet.
        assert_eq!(v[4..], [Verdict::Carry, Verdict::Carry]);
        // The same coordinate again: its own step did not stop it, so every coordinate's is lowered.
        assert_eq!(g.observe_errors(6, &[1e-5, 7e-5]), Verdict::Respond { coordinate: 1 });
        assert_eq!(g.step, [0.5, 0.25]);
        assert!(g.events[1].every);
    }

    #[test]
    fn its_state_comes_back_from_json_before_and_after_a_response() {
        let mut g = Safeguard::new(SafeguardConfig::default(), vec![1e-7]);
        let back = |g: &Safeguard| serde_json::from_str::<Safeguard>(&serde_json::to_string(g).unwrap()).unwrap();
        assert_eq!(back(&g), g, "before any trial");
        for (i, e) in [1e-3, 2e-5, 3e-5, 5e-5].iter().enumerate() {
            g.observe_errors(i, &[*e]);
        }
        assert_eq!(g.events.len(), 1);
        assert_eq!(back(&g), g, "after a response");
    }

    #[test]
    fn out_of_range_keys_are_named() {
        let bad = |c: SafeguardConfig| c.check().unwrap_err().key;
        let d = SafeguardConfig::default();
        assert_eq!(bad(SafeguardConfig { growth_trials: 0, ..d }), "safeguard.growth_trials");
        assert_eq!(bad(SafeguardConfig { above_best: 0.5, ..d }), "safeguard.above_best");
        assert_eq!(bad(SafeguardConfig { step_factor: 1.0, ..d }), "safeguard.step_factor");
        assert!(d.check().is_ok() && d.is_default());
    }
}
