//! Figures of merit computed from trial summaries (never from live controllers).

use crate::trial::log::TrialSummary;

/// Largest `max_abs_error` over every trial, stopped or not (rad); 0 for no trials.
pub fn peak_error(trials: &[TrialSummary]) -> f64 {
    trials.iter().map(|t| t.max_abs_error).fold(0.0, f64::max)
}

/// `max_abs_error` of the last completed trial over the whole trajectory (`horizon == samples`): a trial
/// of a shorter segmental horizon never counts, so a run stuck on a short segment has no final error.
pub fn final_max_abs_error(trials: &[TrialSummary], samples: usize) -> Option<f64> {
    trials.iter().rev().find(|t| t.completed && t.horizon == samples).map(|t| t.max_abs_error)
}

/// Segmental progress: the longest horizon a trial completed (samples) and the number of completed
/// whole-trajectory trials.
pub fn progress(trials: &[TrialSummary], samples: usize) -> (usize, usize) {
    let reached = trials.iter().filter(|t| t.completed).map(|t| t.horizon).max().unwrap_or(0);
    (reached, trials.iter().filter(|t| t.completed && t.horizon == samples).count())
}

/// 0-based index of the first completed trial over the whole trajectory (`horizon == samples`) whose
/// `max_abs_error` is below `threshold`.
pub fn first_trial_below(trials: &[TrialSummary], samples: usize, threshold: f64) -> Option<usize> {
    trials.iter().find(|t| t.completed && t.horizon == samples && t.max_abs_error < threshold).map(|t| t.trial)
}

/// How far above the lowest error a pair of trials must be to count in [`measured_contraction`]: near the
/// settled level the error no longer contracts (the deadzone floor).
pub const CONTRACTION_ABOVE_SETTLED: f64 = 10.0;

/// The measured per-trial contraction: the median of `e_{i+1}/e_i` over consecutive completed
/// whole-trajectory trials whose errors are both above [`CONTRACTION_ABOVE_SETTLED`] times the lowest error
/// of the run (the settled level, the deadzone floor once learning has converged), with the number of
/// pairs; `None` when no pair is that far above it (the run settled at once, or too few trials).
pub fn measured_contraction(trials: &[TrialSummary], samples: usize) -> Option<(f64, usize)> {
    measured_pairs(trials, samples).median()
}

/// The pairs of trials [`measured_contraction`] takes the median of (their ratios and which trials they are).
pub fn measured_pairs(trials: &[TrialSummary], samples: usize) -> ContractionPairs {
    let whole = || trials.iter().filter(|t| t.completed && t.horizon == samples);
    let settled = whole().map(|t| t.max_abs_error).fold(f64::INFINITY, f64::min);
    let mut pairs = ContractionPairs::new(settled);
    whole().for_each(|t| pairs.push(t.trial, t.max_abs_error));
    pairs
}

/// [`measured_contraction`] of each tracked coordinate alone (from `max_abs_error_by`, each against its own
/// settled level), in coordinate order: which coordinate learns slowest.
pub fn measured_contraction_by(trials: &[TrialSummary], samples: usize) -> Vec<Option<(f64, usize)>> {
    let whole = || trials.iter().filter(|t| t.completed && t.horizon == samples);
    let n = whole().map(|t| t.max_abs_error_by.len()).max().unwrap_or(0);
    (0..n)
        .map(|j| {
            let e = |t: &TrialSummary| t.max_abs_error_by.get(j).copied().unwrap_or(f64::NAN);
            let settled = whole().map(e).fold(f64::INFINITY, f64::min);
            let mut pairs = ContractionPairs::new(settled);
            whole().for_each(|t| pairs.push(t.trial, e(t)));
            pairs.median()
        })
        .collect()
}

/// The ratios [`measured_contraction`] takes the median of, gathered one completed whole-trajectory trial
/// at a time (in trial order) once the settled error is known, e.g. while reading a run's trials back from
/// disk: only the pairs above [`CONTRACTION_ABOVE_SETTLED`] times it are kept.
#[derive(Debug, Clone)]
pub struct ContractionPairs {
    above: f64,
    last: Option<(usize, f64)>,
    ratios: Vec<f64>,
    from: Vec<usize>,
}

impl ContractionPairs {
    /// Pairs above [`CONTRACTION_ABOVE_SETTLED`] times `settled`, the lowest error of the run's whole trials.
    pub fn new(settled: f64) -> Self {
        Self { above: CONTRACTION_ABOVE_SETTLED * settled, last: None, ratios: vec![], from: vec![] }
    }

    /// The next completed whole-trajectory trial: a pair with the one before when they are consecutive and
    /// both above the threshold.
    pub fn push(&mut self, trial: usize, error: f64) {
        let above = |e: f64| e.is_finite() && e > self.above;
        if let Some((i, e)) = self.last
            && trial == i + 1
            && above(e)
            && above(error)
        {
            self.ratios.push(error / e);
            self.from.push(i);
        }
        self.last = Some((trial, error));
    }

    /// The first trial `i` of each pair `(i, i + 1)` kept, in trial order: the pairs a modelled figure is
    /// taken over to compare like with like ([`crate::analysis::lifted::modelled_contraction`]).
    pub fn paired_trials(&self) -> &[usize] {
        &self.from
    }

    /// The median ratio and the number of pairs; `None` without a pair.
    pub fn median(self) -> Option<(f64, usize)> {
        median_ratio(self.ratios)
    }
}

/// The median of `ratios` and their number; `None` for none.
pub fn median_ratio(mut ratios: Vec<f64>) -> Option<(f64, usize)> {
    if ratios.is_empty() {
        return None;
    }
    ratios.sort_by(f64::total_cmp);
    let n = ratios.len();
    Some((if n % 2 == 1 { ratios[n / 2] } else { 0.5 * (ratios[n / 2 - 1] + ratios[n / 2]) }, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(trial: usize, horizon: usize, completed: bool, e: f64) -> TrialSummary {
        TrialSummary::of(trial, horizon, completed, e)
    }

    #[test]
    fn figures_by_hand() {
        let ts = [
            t(0, 10, false, 0.2),
            t(1, 5, true, 1e-4),
            t(2, 10, true, 5e-4),
            t(3, 10, true, 5e-5),
            t(4, 10, false, 0.3),
        ];
        assert_eq!(peak_error(&ts), 0.3);
        assert_eq!(final_max_abs_error(&ts, 10), Some(5e-5));
        // A run that has only completed a short segment has no final error, whatever that segment's error.
        assert_eq!(final_max_abs_error(&ts[..2], 10), None);
        assert_eq!(progress(&ts[..2], 10), (5, 0));
        assert_eq!(progress(&ts, 10), (10, 2));
        assert_eq!(first_trial_below(&ts, 10, 1e-3), Some(2), "trial 1 covered only part of the trajectory");
        assert_eq!(first_trial_below(&ts, 10, 1e-4), Some(3));
        assert_eq!(first_trial_below(&ts, 10, 1e-5), None);
    }

    #[test]
    fn the_measured_contraction_is_the_median_ratio_above_ten_times_the_settled_error() {
        // 1, 0.5, 0.2, 0.1, then settled at 1e-3: the pairs above 1e-2 are 0.5, 0.4, 0.5; the median 0.5.
        let es = [1.0, 0.5, 0.2, 0.1, 1e-3, 1e-3, 1.1e-3];
        let ts: Vec<TrialSummary> = es.iter().enumerate().map(|(i, &e)| t(i, 10, true, e)).collect();
        assert_eq!(measured_contraction(&ts, 10), Some((0.5, 3)));
        assert_eq!(measured_pairs(&ts, 10).paired_trials(), [0, 1, 2], "the pairs (0, 1), (1, 2), (2, 3)");
        // An even number of pairs: the mean of the middle two (0.5 and 0.4; 0.2 -> 1e-3 ends above 1e-2).
        let even: Vec<TrialSummary> =
            [1.0, 0.5, 0.2, 1e-3].iter().enumerate().map(|(i, &e)| t(i, 10, true, e)).collect();
        assert_eq!(measured_contraction(&even, 10), Some((0.45, 2)));
        // Trials that are not whole (segmental) or not consecutive do not pair; settled at once: none.
        // Per coordinate: the second falls by 0.9 a trial before it settles, the first as above; each against
        // its own settled level.
        let slow = [1.0, 0.9, 0.81, 0.729, 1e-3, 1e-3, 1e-3];
        let mut by: Vec<TrialSummary> = es.iter().enumerate().map(|(i, &e)| t(i, 10, true, e)).collect();
        for (i, t) in by.iter_mut().enumerate() {
            t.max_abs_error_by = crate::ErrorsBy::from_slice(&[es[i], slow[i]]);
        }
        let per = measured_contraction_by(&by, 10);
        assert_eq!(per[0], Some((0.5, 3)));
        let (c, pairs) = per[1].unwrap();
        assert!((c - 0.9).abs() < 1e-12 && pairs == 3, "{per:?}");
        let gap =
            [t(0, 10, true, 1.0), t(1, 5, true, 0.1), t(2, 10, true, 0.01), t(3, 10, true, 1e-3), t(4, 10, true, 1e-5)];
        assert_eq!(measured_contraction(&gap, 10), Some((0.1, 1)), "only trials 2 and 3 pair");
        assert_eq!(measured_contraction(&[t(0, 10, true, 1e-3), t(1, 10, true, 1e-3)], 10), None);
    }
}
