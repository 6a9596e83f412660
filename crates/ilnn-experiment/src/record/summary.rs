//! `summary.json`: the schema shared by `ilnn run` and every controller of `ilnn compare`.

use std::collections::BTreeMap;

use ilnn_core::trial::metrics::ContractionPairs;
use ilnn_core::{BELOW_THRESHOLDS, CoreError, SampleRateMargin, SegmentalConfig, TrialStats};
use serde::Serialize;

/// Where and why an experiment diverged.
#[derive(Debug, Serialize)]
pub struct FailureInfo {
    /// Trial index, if known.
    pub trial: Option<usize>,
    /// Sample index, if known.
    pub sample: Option<usize>,
    /// The message.
    pub message: String,
}

impl From<&CoreError> for FailureInfo {
    fn from(e: &CoreError) -> Self {
        let (trial, sample) = match e {
            CoreError::Diverged { trial, sample, .. } | CoreError::Plant { trial, sample, .. } => {
                (Some(*trial), Some(*sample))
            }
            _ => (None, None),
        };
        Self { trial, sample, message: e.to_string() }
    }
}

/// Segmental settings echoed in the summary, with the progress of training.
#[derive(Debug, Serialize)]
pub struct SegmentalInfo {
    /// Bound `B`, rad.
    pub bound: f64,
    /// Precision `P`, rad.
    pub precision: f64,
    /// The longest horizon a trial completed, samples (`samples` when the whole trajectory is trained).
    pub horizon_reached: usize,
    /// Completed whole-trajectory trials.
    pub full_trials: usize,
}

/// What was run: the first fields of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    /// Controller name.
    pub controller: String,
    /// Model file.
    pub model: String,
    /// Experiment file.
    pub experiment: String,
    /// Controlled joints.
    pub joints: Vec<String>,
    /// The tracked coordinates: the joints, or the task's axes.
    pub coordinates: Vec<String>,
    /// What the errors are of: `joints` or `task` (a site's position).
    pub tracked: crate::Tracked,
    /// The unit of every error in this summary and in `trials.csv`: `rad` (joints) or `m` (task space).
    pub unit: &'static str,
    /// Control intervals per trial `N`.
    pub samples: usize,
    /// Sample period `T`, s.
    pub sample_period: f64,
    /// Learned parameters.
    pub parameter_count: usize,
}

/// The trial and sample a stop within a trial reached ([`Summary::stopped_in`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StopPoint {
    /// The trial under way (0-based).
    pub trial: usize,
    /// The sample it had reached.
    pub sample: usize,
}

/// The summary of one controller's experiment.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// What was run.
    #[serde(flatten)]
    pub run: RunInfo,
    /// Trials run (every trial's figures are a row of `trials.csv`).
    pub trials_run: usize,
    /// Max of `max_abs_error` over all trials, stopped or not, rad.
    pub peak_error: f64,
    /// Max of `max_abs_torque` over all trials, N·m.
    pub peak_torque: f64,
    /// `max_abs_error` of the last completed trial, rad (m in task space; a pose's is the largest of its
    /// positions' m and orientations' rad, which `final_error_by_unit` tells apart).
    pub final_max_abs_error: Option<f64>,
    /// In a pose task: the last completed trial's largest position error (`"m"`) and orientation error
    /// (`"rad"`); empty otherwise.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub final_error_by_unit: BTreeMap<String, f64>,
    /// First completed whole-trajectory trial below 1e-3, 1e-4, 1e-5 rad.
    pub first_trial_below: BTreeMap<String, Option<usize>>,
    /// Whether the experiment diverged.
    pub diverged: bool,
    /// The divergence, if any.
    pub failure: Option<FailureInfo>,
    /// Segmental training settings, or null.
    pub segmental: Option<SegmentalInfo>,
    /// Warnings about the set-up (e.g. initial-state errors outside the deadzone).
    pub warnings: Vec<String>,
    /// The ILNN's linearised sample-rate margin (docs/robustness.md), or null: its `contraction`, the
    /// supremum over every frequency, is the stability figure (below 1 every mode contracts).
    pub sample_rate_margin: Option<SampleRateMargin>,
    /// The margin at the slowest of the postures along the reference the plant's loop is linearised at
    /// ([`crate::plumbing::LOOP_POSTURES`], the start among them), or null (the hand model's loop): the upper end
    /// of the predicted range.
    #[serde(default)]
    pub margin_along_path: Option<SampleRateMargin>,
    /// The predicted per-trial contraction of the error: the loop's contraction over the motion's own
    /// frequencies, `0 < θ ≤ H · 2π/N` ([`ilnn_core::analysis::plant_gains::band_contraction`]), at the slowest of those
    /// postures, or null.
    pub predicted_contraction: Option<f64>,
    /// The measured per-trial contraction beside it: the median ratio of successive whole trials' errors
    /// while above 10 times the run's lowest error (`ilnn_core::trial::metrics::measured_contraction`), or null.
    pub measured_contraction: Option<f64>,
    /// How many pairs of trials [`Summary::measured_contraction`] is the median of.
    pub measured_contraction_pairs: usize,
    /// The modelled per-trial contraction beside it: the loop model's own trials run over the trial's `N`
    /// samples from trial 0's measured error, with the deadzone, and their median ratio over the same pairs of
    /// trials as the measured one (over the model's own pairs where there is no measured figure;
    /// [`ilnn_core::analysis::lifted::modelled_contraction`]), or null (task space, no whole trial 0, or no loop
    /// model).
    pub modelled_contraction: Option<f64>,
    /// The measured contraction of each tracked coordinate alone (in the order of `coordinates`; null where
    /// no pair of its trials is above ten times its settled error).
    pub measured_contraction_by: Vec<Option<f64>>,
    /// The ILNN gains chosen from the model and the sample period (absent when every gain was given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<ilnn_core::GainChoice>,
    /// A baseline's settings as run, when its feedback gains were derived from the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline_settings: Option<serde_json::Value>,
    /// Whether a stop (Ctrl-C, SIGTERM) ended the run before all trials (resume it with `ilnn resume`).
    pub interrupted: bool,
    /// Where a stop within a trial ended the run: that trial (discarded: the learned state is the one after
    /// the trial before, and `ilnn resume` runs it again) and the sample it had reached; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_in: Option<StopPoint>,
    /// The limits the run reached: the first motor clipped and the first joint at its range, each with its
    /// trial, sample and joint, and in how many trials (absent where none was reached).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<crate::record::limits_record::LimitsReached>,
    /// Each response of the run's safeguard (`[safeguard]`, docs/algorithm.md "Departures"): after which
    /// trial, for which coordinate, its error and best, the trial whose learned state was restored, and the
    /// coordinate's learning step after it (the first and the latest, at most
    /// [`ilnn_core::trial::safeguard::EVENTS_KEPT`]); absent when it never responded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub safeguard: Vec<ilnn_core::trial::safeguard::SafeguardEvent>,
    /// How many times the safeguard responded in all.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub safeguard_responses: usize,
    /// How many of `warnings` are the set-up's (the rest came from the run's end: the contraction's and the
    /// not-learning warning); not written.
    #[serde(skip)]
    pub setup_warnings: usize,
}

/// Wall-clock figures of a run (`timing.json`, apart from the summary so that every other file of a run is
/// the same bit for bit whenever it is run). Machine-dependent.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Timing {
    /// Wall-clock time of the experiment (over every resume), s.
    pub elapsed_seconds: f64,
    /// Wall-clock time per simulated sample (physics + controller + bookkeeping), s.
    pub seconds_per_sample: f64,
    /// Controller compute time per sample (`control`), s.
    pub control_seconds_per_sample: f64,
    /// Controller compute time per trial between trials (`end_trial`: a learning controller's update), s.
    #[serde(default)]
    pub between_trial_seconds: f64,
}

/// Everything [`Summary::new`] needs besides the trials.
pub struct SummaryContext<'a> {
    /// What was run.
    pub run: RunInfo,
    /// Segmental settings.
    pub segmental: Option<&'a SegmentalConfig>,
    /// Warnings about the set-up ([`Summary::new`] adds the contraction's).
    pub warnings: Vec<String>,
    /// The predicted sample-rate margin, if any.
    pub sample_rate_margin: Option<SampleRateMargin>,
    /// The floor the deadzone lets the error settle at (`max ε/Λ`, in the tracked unit), for a learning
    /// controller that has one.
    pub error_floor: Option<f64>,
    /// The margin at the slowest posture along the reference, if any.
    pub margin_along_path: Option<SampleRateMargin>,
    /// The predicted per-trial contraction of the error, if any.
    pub predicted_contraction: Option<f64>,
    /// The modelled per-trial contraction from trial 0, with its number of pairs, if any.
    pub modelled_contraction: Option<(f64, usize)>,
    /// The ILNN gains chosen from the model, if any.
    pub gains: Option<ilnn_core::GainChoice>,
    /// A baseline's settings as run, when derived from the model.
    pub baseline_settings: Option<serde_json::Value>,
    /// Whether a stop ended the run before all trials.
    pub interrupted: bool,
    /// Where a stop within a trial ended it: `(trial, sample)`.
    pub stopped_in: Option<(usize, usize)>,
    /// The safeguard's responses kept (`run::guard`), and how many there were in all.
    pub safeguard: (Vec<ilnn_core::trial::safeguard::SafeguardEvent>, usize),
}

impl Timing {
    /// The figures of `elapsed_seconds` over `simulated` samples, with the controller's share per sample and
    /// per between-trial update.
    pub fn new(
        elapsed_seconds: f64,
        simulated: usize,
        control_seconds_per_sample: f64,
        between_trial_seconds: f64,
    ) -> Self {
        Self {
            elapsed_seconds,
            seconds_per_sample: if simulated > 0 { elapsed_seconds / simulated as f64 } else { 0.0 },
            control_seconds_per_sample,
            between_trial_seconds,
        }
    }
}

/// How far apart (as a factor, either way) the predicted and the measured contraction may be before a run
/// warns.
pub const CONTRACTION_TOLERANCE: f64 = 2.0;

/// Fewest pairs of trials a measured contraction needs before a run warns about it (one pair is one ratio:
/// a run whose trials differ, as with a disturbance drawn anew every trial, can give a single pair far from
/// any model).
pub const CONTRACTION_MIN_PAIRS: usize = 3;

/// Fewest whole trials before a run that does not learn is warned about.
pub const NOT_LEARNING_TRIALS: usize = 4;

/// How far above the deadzone's floor the last trial's error must stay, with no fall below half the largest
/// error, for a run to count as not learning.
pub const NOT_LEARNING_ABOVE_FLOOR: f64 = 10.0;

/// The measured per-trial contraction of a run ([`ilnn_core::trial::metrics::measured_contraction`]) with its number
/// of pairs, and that of each tracked coordinate ([`ilnn_core::trial::metrics::measured_contraction_by`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeasuredContraction {
    /// Of the max error over every coordinate.
    pub all: Option<(f64, usize)>,
    /// Of each coordinate's own error, in coordinate order.
    pub by: Vec<Option<(f64, usize)>>,
    /// The first trial `i` of each pair `(i, i + 1)` of [`MeasuredContraction::all`], in trial order: the
    /// modelled contraction is taken over the same pairs.
    pub pairs: Vec<usize>,
}

impl MeasuredContraction {
    /// The figures of the pairs of every coordinate's error `all` and of each coordinate's own (`by`).
    pub fn new(all: ContractionPairs, by: Vec<Option<(f64, usize)>>) -> Self {
        Self { pairs: all.paired_trials().to_vec(), all: all.median(), by }
    }
}

impl Summary {
    /// The tracked coordinate whose measured contraction is the slowest, with it.
    pub fn slowest_coordinate(&self) -> Option<(&str, f64)> {
        let (j, c) = self
            .measured_contraction_by
            .iter()
            .enumerate()
            .filter_map(|(j, c)| c.map(|c| (j, c)))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        Some((self.run.coordinates.get(j)?.as_str(), c))
    }

    /// The warning when the measured per-trial contraction is more than [`CONTRACTION_TOLERANCE`] times from
    /// the modelled one ([`Summary::modelled_contraction`]) either way, or, without a modelled figure, outside
    /// the predicted range: from [`Summary::predicted_contraction`] (the motion's band) to
    /// `sample_rate_margin.contraction` or `margin_along_path.contraction`, whichever is larger (every
    /// frequency). It names the coordinate that learns slowest when
    /// each coordinate's contraction is known; none below [`CONTRACTION_MIN_PAIRS`] pairs of trials.
    pub fn contraction_warning(&self) -> Option<String> {
        let band = self.predicted_contraction?;
        let measured = self.measured_contraction?;
        if self.measured_contraction_pairs < CONTRACTION_MIN_PAIRS {
            return None;
        }
        let slowest = || {
            self.slowest_coordinate()
                .map_or(String::new(), |(name, c)| format!("; slowest: `{name}`, {c:.3} per trial"))
        };
        if let Some(modelled) = self.modelled_contraction.filter(|m| *m > 0.0) {
            let factor = (measured / modelled).max(modelled / measured);
            let how = if measured > modelled { "slower" } else { "faster" };
            return (factor > CONTRACTION_TOLERANCE).then(|| {
                format!(
                    "the error fell by a median factor of {measured:.3} per trial (over {} pairs of trials), {factor:.1}x \
                     from the modelled contraction {modelled:.3} (the loop model's own trials from trial 0; {band:.3} \
                     over the motion's frequencies): this arm learns {how} than its linear loop model{} \
                     (docs/own-arm.md)",
                    self.measured_contraction_pairs,
                    slowest()
                )
            });
        }
        // The slowest the loop can contract: every frequency's mode (an error with broadband content, e.g.
        // from initial-state errors, meets the supremum once the motion's band has converged).
        let sup = [self.sample_rate_margin, self.margin_along_path]
            .iter()
            .flatten()
            .map(|m| m.contraction)
            .fold(band, f64::max);
        let (factor, how, bound) = if measured > CONTRACTION_TOLERANCE * sup {
            (measured / sup, "slower", sup)
        } else if measured * CONTRACTION_TOLERANCE < band {
            (band / measured, "faster", band)
        } else {
            return None;
        };
        (bound > 0.0).then(|| {
            format!(
                "the error fell by a median factor of {measured:.3} per trial (over {} pairs of trials), {factor:.1}x \
                 from the predicted contraction {bound:.3} (between {band:.3} over the motion's frequencies and \
                 {sup:.3} over every frequency): this arm learns {how} than the loop model predicts{} \
                 (docs/own-arm.md)",
                self.measured_contraction_pairs,
                slowest()
            )
        })
    }

    /// Build from the trials' running statistics, the measured contraction and the failure; the warnings are
    /// the set-up's and, when the measured contraction is outside the predicted range, that one (naming the
    /// slowest coordinate).
    pub fn new(
        ctx: SummaryContext<'_>,
        stats: &TrialStats,
        measured: &MeasuredContraction,
        failure: Option<&CoreError>,
    ) -> Self {
        let by = measured.by.iter().map(|m| m.map(|m| m.0)).collect();
        let measured = measured.all;
        // Keyed "1e-3", "1e-4", "1e-5".
        let first = BELOW_THRESHOLDS.iter().map(|t| format!("{t:e}")).zip(stats.first_below).collect();
        let final_error_by_unit = by_unit(&ctx.run, &stats.final_error_by);
        let mut s = Self {
            run: ctx.run,
            trials_run: stats.trials,
            peak_error: stats.peak_error,
            peak_torque: stats.peak_torque,
            final_max_abs_error: stats.final_max_abs_error,
            final_error_by_unit,
            first_trial_below: first,
            diverged: failure.is_some(),
            failure: failure.map(FailureInfo::from),
            segmental: ctx.segmental.map(|s| SegmentalInfo {
                bound: s.bound,
                precision: s.precision,
                horizon_reached: stats.horizon_reached,
                full_trials: stats.full_trials,
            }),
            interrupted: ctx.interrupted,
            stopped_in: ctx.stopped_in.map(|(trial, sample)| StopPoint { trial, sample }),
            limits: None,
            safeguard: ctx.safeguard.0,
            safeguard_responses: ctx.safeguard.1,
            setup_warnings: 0,
            warnings: ctx.warnings,
            sample_rate_margin: ctx.sample_rate_margin,
            margin_along_path: ctx.margin_along_path,
            predicted_contraction: ctx.predicted_contraction,
            modelled_contraction: ctx.modelled_contraction.map(|m| m.0),
            measured_contraction: measured.map(|m| m.0),
            measured_contraction_pairs: measured.map_or(0, |m| m.1),
            measured_contraction_by: by,
            gains: ctx.gains,
            baseline_settings: ctx.baseline_settings,
        };
        s.setup_warnings = s.warnings.len();
        s.warnings.extend(s.contraction_warning());
        s.warnings.extend(crate::record::safeguard_record::safeguard_warning(
            &s.safeguard,
            s.safeguard_responses,
            &s.run.coordinates,
            s.run.unit,
        ));
        s.limits = crate::record::limits_record::LimitsReached::of(stats, &s.run.joints);
        let limits = crate::record::limits_record::limits_text(stats, &s.run.joints, s.run.sample_period);
        s.warnings.extend(s.not_learning_warning(ctx.error_floor, stats.lowest_error, stats.full_trials, limits));
        s
    }

    /// The warnings of the run's end (after the set-up's): what the console prints after the last trial.
    pub fn run_warnings(&self) -> &[String] {
        &self.warnings[self.setup_warnings.min(self.warnings.len())..]
    }

    /// The warning when a learning controller's error did not fall: after at least [`NOT_LEARNING_TRIALS`]
    /// whole trials the last one's error is above half the largest of any trial and more than
    /// [`NOT_LEARNING_ABOVE_FLOOR`] times the deadzone's floor `floor` (a run that starts at its floor has
    /// nothing to learn): either no whole trial (`lowest`, the lowest whole-trial error) ever came below half
    /// the largest (it did not fall), or one did (it fell and grew back). A run that fell and holds a level of
    /// the plant's own (friction) above the deadzone's floor ends below half its largest and is not warned.
    /// No contraction can be measured then, so without it such a run would end quietly. Where a motor was
    /// clipped or a joint reached its range, `limits` (the run's limits as `record::limits_record` words them) says
    /// which first, where and how often.
    pub fn not_learning_warning(
        &self,
        floor: Option<f64>,
        lowest: Option<f64>,
        whole_trials: usize,
        limits: Option<String>,
    ) -> Option<String> {
        let (floor, last, lowest) = (floor?, self.final_max_abs_error?, lowest?);
        let high = whole_trials >= NOT_LEARNING_TRIALS
            && last > 0.5 * self.peak_error
            && last > NOT_LEARNING_ABOVE_FLOOR * floor;
        let what = if !high {
            return None;
        } else if lowest > 0.5 * self.peak_error {
            "the error did not fall".to_string()
        } else {
            format!("the error fell to {lowest:.3e} {unit} and grew back", unit = self.run.unit)
        };
        let limits = limits.map_or(String::new(), |l| format!("; {l}"));
        Some(format!(
            "{what}: {last:.3e} {unit} in the last trial against {:.3e} {unit} at its largest, over \
             {whole_trials} trials, where the deadzone lets it settle at {floor:.1e} {unit}: this run is not \
             learning; check `ilnn validate`'s warnings, an initial state off the reference (`[initial]`: the \
             error a trial starts with is not learnable), the torque limits (`peak_torque`, \
             `saturated_fraction` in trials.csv), and in task space the arm's posture (docs/task-space.md){limits}",
            self.peak_error,
            unit = self.run.unit
        ))
    }
}

/// A pose task's largest error of each unit over the coordinates of `by` (the run's coordinate names give
/// the units, [`crate::Tracked::axis_unit`]); empty unless `run` tracks a pose.
fn by_unit(run: &RunInfo, by: &[f64]) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    if run.tracked != crate::Tracked::Pose {
        return out;
    }
    for (axis, e) in run.coordinates.iter().zip(by) {
        let slot = out.entry(crate::Tracked::axis_unit(axis).to_string()).or_insert(0.0f64);
        *slot = slot.max(*e);
    }
    out
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use ilnn_core::LoopModel;

    #[test]
    fn a_run_that_learns_slower_than_predicted_names_its_slowest_coordinate() {
        let run = RunInfo {
            controller: "ilnn".into(),
            model: "arm.xml".into(),
            experiment: "arm.toml".into(),
            joints: vec!["shoulder".into(), "wrist".into()],
            coordinates: vec!["shoulder".into(), "wrist".into()],
            tracked: crate::Tracked::Joints,
            unit: "rad",
            samples: 10,
            sample_period: 0.01,
            parameter_count: 0,
        };
        let margin = SampleRateMargin {
            contraction: 0.3,
            at_nyquist_fraction: 1.0,
            pole_radius: 0.9,
            input_gain: 0.01,
            model: LoopModel::Plant,
        };
        let ctx = SummaryContext {
            run,
            segmental: None,
            warnings: vec!["a set-up warning".into()],
            sample_rate_margin: Some(margin),
            error_floor: None,
            margin_along_path: None,
            predicted_contraction: Some(0.3),
            modelled_contraction: None,
            gains: None,
            baseline_settings: None,
            interrupted: false,
            stopped_in: None,
            safeguard: (Vec::new(), 0),
        };
        let mut stats = TrialStats::new(10);
        stats.trials = 6;
        let measured = MeasuredContraction {
            all: Some((0.9, 5)),
            by: vec![Some((0.5, 4)), Some((0.9, 5))],
            pairs: vec![0, 1, 2, 3, 4],
        };
        let s = Summary::new(ctx, &stats, &measured, None);
        assert_eq!(s.slowest_coordinate(), Some(("wrist", 0.9)));
        assert_eq!(s.warnings.len(), 2, "{:?}", s.warnings);
        assert_eq!(s.warnings[0], "a set-up warning");
        assert!(s.warnings[1].contains("3.0x from the predicted contraction 0.300"), "{}", s.warnings[1]);
        assert!(s.warnings[1].contains("learns slower") && s.warnings[1].contains("slowest: `wrist`, 0.900"));
        assert_eq!(s.measured_contraction_by, vec![Some(0.5), Some(0.9)]);
        // With a modelled figure the measured one is held to it: 0.9 against 0.5 is within 2x, 0.9 against
        // 0.3 is not.
        let (mut s, measured) = (s, 0.9);
        s.warnings.clear();
        s.modelled_contraction = Some(0.5);
        assert_eq!(s.contraction_warning(), None);
        s.modelled_contraction = Some(0.3);
        let w = s.contraction_warning().unwrap();
        assert!(w.contains(&format!("{:.1}x from the modelled contraction 0.300", measured / 0.3)), "{w}");
        assert!(w.contains("learns slower than its linear loop model") && w.contains("slowest: `wrist`"), "{w}");
        // One pair of trials is not enough to warn on.
        s.measured_contraction_pairs = 1;
        assert_eq!(s.contraction_warning(), None);
    }
}
