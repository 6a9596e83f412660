//! A saving run's files as its trials end: `trials.csv` appended, traces written, checkpoints made, and the
//! measured contraction read back from `trials.csv` at the end.

use std::path::{Path, PathBuf};

use ilnn_core::trial::metrics::ContractionPairs;
use ilnn_core::{TraceSelect, TrialLog, TrialStats};

use crate::config::loaded::LoadedExperiment;
use crate::error::Result;
use crate::record::checkpoint::{Checkpoint, CheckpointSink, write_checkpoint};
use crate::record::journal::{JournalMark, TrialJournal, for_each_trial};
use crate::record::run_folder;
use crate::record::summary::{MeasuredContraction, Timing};
use crate::record::trace_csv::trace_csv;

/// Where a run's trials ended up: a saving run's `trials.csv` (`None`: in memory), the mark of their
/// `trials.csv`, and the measured contraction with its number of pairs, of the worst coordinate and of each.
pub(crate) struct TrialsKept {
    pub(crate) journal: Option<PathBuf>,
    pub(crate) mark: JournalMark,
    pub(crate) measured: MeasuredContraction,
}

/// A saving run's files as trials end: every trial appended to `trials.csv`, every trace of
/// `traces = "all"` written, and a checkpoint every `sink.every` trials.
pub(crate) struct Saving<'a> {
    sink: &'a CheckpointSink<'a>,
    journal: TrialJournal,
    tracked: crate::Tracked,
    all_traces: bool,
}

impl Saving<'_> {
    fn trial(&mut self, t: &TrialLog) -> Result<()> {
        self.journal.append(&t.summary)?;
        if let (Some(trace), true) = (&t.trace, self.all_traces) {
            self.sink.out.write(&run_folder::trace(t.summary.trial), &trace_csv(trace, self.tracked)?)?;
        }
        Ok(())
    }

    /// After trial `t`: its row and trace, then the checkpoint when one is due before `next_trial`.
    pub(crate) fn after_trial(
        &mut self,
        t: &TrialLog,
        next_trial: usize,
        cp: impl FnOnce(JournalMark) -> Checkpoint,
        timing: impl FnOnce() -> Timing,
    ) -> Result<()> {
        self.trial(t)?;
        if self.sink.every > 0 && next_trial.is_multiple_of(self.sink.every) {
            self.checkpoint(cp, &timing())?;
        }
        Ok(())
    }

    /// Sync `trials.csv` for the last time: where the trials are, the mark of what it holds and the measured
    /// contraction read back from it.
    pub(crate) fn finish(mut self, stats: &TrialStats) -> Result<TrialsKept> {
        let mark = self.journal.sync()?;
        let measured = journal_contraction(self.journal.path(), stats)?;
        Ok(TrialsKept { journal: Some(self.journal.path().to_path_buf()), mark, measured })
    }

    /// Sync `trials.csv`, then write the checkpoint of what it holds.
    fn checkpoint(&mut self, cp: impl FnOnce(JournalMark) -> Checkpoint, timing: &Timing) -> Result<()> {
        let mark = self.journal.sync()?;
        write_checkpoint(self.sink.out, &cp(mark), timing)
    }
}

/// Open a saving run's `trials.csv` (new, or as the resumed checkpoint left it) and make the folder
/// resumable from the start: the checkpoint before the first trial (`checkpoint`, given the journal's
/// length), then the folder goes live.
pub(crate) fn start_saving<'a>(
    sink: &'a CheckpointSink<'a>,
    journal: Option<&JournalMark>,
    stats: &TrialStats,
    le: &LoadedExperiment,
    checkpoint: impl FnOnce(JournalMark) -> Checkpoint,
    timing: &Timing,
) -> Result<Saving<'a>> {
    let path = sink.out.file(run_folder::TRIALS);
    let journal = match journal {
        Some(mark) => TrialJournal::resume(&path, mark, stats)?,
        None => TrialJournal::create(&path)?,
    };
    let mut saving =
        Saving { sink, journal, tracked: le.tracked(), all_traces: le.exp.output.traces == TraceSelect::All };
    saving.checkpoint(checkpoint, timing)?;
    sink.out.commit()?;
    // The open file moved with its folder.
    saving.journal.moved_to(sink.out.file(run_folder::TRIALS));
    Ok(saving)
}

/// The measured contraction of a saving run, of the worst coordinate and of each, reading its whole-trajectory
/// trials back from `trials.csv` (only the pairs above the settled levels are held).
fn journal_contraction(path: &Path, stats: &TrialStats) -> Result<MeasuredContraction> {
    let Some(settled) = stats.lowest_error else { return Ok(MeasuredContraction::default()) };
    let mut pairs = ContractionPairs::new(settled);
    let mut by: Vec<ContractionPairs> = stats.lowest_error_by.iter().map(|s| ContractionPairs::new(*s)).collect();
    for_each_trial(path, |t| {
        if stats.is_whole(&t) {
            pairs.push(t.trial, t.max_abs_error);
            for (p, e) in by.iter_mut().zip(&t.max_abs_error_by) {
                p.push(t.trial, *e);
            }
        }
    })?;
    Ok(MeasuredContraction::new(pairs, by.into_iter().map(ContractionPairs::median).collect()))
}
