//! `trials.csv` as the run's trial journal: one row per trial, appended as each trial ends, so a run of any
//! number of trials keeps none of them in memory. A checkpoint records how many bytes of the journal it
//! covers; a resume cuts the journal back to that length (dropping the rows of trials after the checkpoint,
//! and a row half-written by a kill) and checks what is left against the checkpoint's statistics.

use std::fs::{File, OpenOptions};
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use ilnn_core::{EndReason, LimitHit, TrialNotes, TrialStats, TrialSummary};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::{Result, input, write_error};

/// One row of `trials.csv`: every field of a [`TrialSummary`], the controller's notes flattened.
#[derive(Debug, Serialize, Deserialize)]
struct TrialRow {
    trial: usize,
    horizon: usize,
    completed: bool,
    stopped_at: Option<usize>,
    max_abs_error: f64,
    rms_error: f64,
    max_abs_torque: f64,
    saturated_fraction: f64,
    /// `first_saturation` as `sample:input`, empty for none.
    #[serde(default)]
    first_saturation: String,
    /// `first_joint_limit` as `sample:joint`, empty for none.
    #[serde(default)]
    first_joint_limit: String,
    end: EndReason,
    max_error_sample: usize,
    k2_max: Option<f64>,
    k2_premise_failed: bool,
    sv_clamped: usize,
    learned_samples: usize,
    #[serde(default)]
    windup_held: usize,
    /// `max_abs_error_by`, one value per tracked coordinate joined by `;`.
    max_abs_error_by: String,
}

impl From<&TrialSummary> for TrialRow {
    fn from(t: &TrialSummary) -> Self {
        Self {
            trial: t.trial,
            horizon: t.horizon,
            completed: t.completed,
            stopped_at: t.stopped_at,
            max_abs_error: t.max_abs_error,
            rms_error: t.rms_error,
            max_abs_torque: t.max_abs_torque,
            saturated_fraction: t.saturated_fraction,
            first_saturation: hit_text(t.first_saturation),
            first_joint_limit: hit_text(t.first_joint_limit),
            end: t.end,
            max_error_sample: t.max_error_sample,
            k2_max: t.notes.k2_max,
            k2_premise_failed: t.notes.k2_premise_failed,
            sv_clamped: t.notes.sv_clamped,
            learned_samples: t.notes.learned_samples,
            windup_held: t.notes.windup_held,
            max_abs_error_by: t.max_abs_error_by.iter().map(f64::to_string).collect::<Vec<_>>().join(";"),
        }
    }
}

impl TryFrom<TrialRow> for TrialSummary {
    type Error = std::num::ParseFloatError;

    fn try_from(r: TrialRow) -> Result<Self, Self::Error> {
        let by = r.max_abs_error_by.split(';').filter(|v| !v.is_empty()).map(str::parse).collect::<Result<_, _>>()?;
        Ok(Self {
            trial: r.trial,
            horizon: r.horizon,
            completed: r.completed,
            stopped_at: r.stopped_at,
            end: r.end,
            max_abs_error: r.max_abs_error,
            max_abs_error_by: by,
            max_error_sample: r.max_error_sample,
            rms_error: r.rms_error,
            max_abs_torque: r.max_abs_torque,
            saturated_fraction: r.saturated_fraction,
            first_saturation: hit_of(&r.first_saturation)?,
            first_joint_limit: hit_of(&r.first_joint_limit)?,
            notes: TrialNotes {
                k2_max: r.k2_max,
                k2_premise_failed: r.k2_premise_failed,
                sv_clamped: r.sv_clamped,
                learned_samples: r.learned_samples,
                windup_held: r.windup_held,
            },
        })
    }
}

/// A [`LimitHit`] as `sample:index` (empty for none).
fn hit_text(hit: Option<LimitHit>) -> String {
    hit.map(|h| format!("{}:{}", h.sample, h.index)).unwrap_or_default()
}

/// [`hit_text`] read back.
fn hit_of(text: &str) -> Result<Option<LimitHit>, std::num::ParseFloatError> {
    let Some((k, i)) = text.split_once(':') else { return Ok(None) };
    // Written as integers; read through f64's parser so that a damaged row is the same error as a bad float.
    let (k, i): (f64, f64) = (k.parse()?, i.parse()?);
    Ok(Some(LimitHit { sample: k as usize, index: i as usize }))
}

/// The header line of `trials.csv`.
fn header() -> &'static [u8] {
    b"trial,horizon,completed,stopped_at,max_abs_error,rms_error,max_abs_torque,saturated_fraction,\
first_saturation,first_joint_limit,end,\
max_error_sample,k2_max,k2_premise_failed,sv_clamped,learned_samples,windup_held,max_abs_error_by\n"
}

/// One trial's row of `trials.csv`, with its line end (floats written in their shortest exact form, so a
/// row read back is the trial bit for bit).
fn row(t: &TrialSummary) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    w.serialize(TrialRow::from(t))?;
    Ok(w.into_inner()?)
}

/// `trials.csv` of `trials`: the header and a row per trial, the bytes the journal of the same trials holds.
pub fn trials_csv(trials: &[TrialSummary]) -> Result<Vec<u8>> {
    let mut bytes = header().to_vec();
    for t in trials {
        bytes.extend(row(t)?);
    }
    Ok(bytes)
}

/// Read `trials.csv` one trial at a time (in constant memory), giving each to `f`; the number of trials.
pub fn for_each_trial(path: &Path, f: impl FnMut(TrialSummary)) -> Result<usize> {
    let file = File::open(path).map_err(|e| input!(Folder; "cannot read `{}`: {e}", path.display()))?;
    for_each_in(file, path, f)
}

/// [`for_each_trial`] of what `from` reads (shown as `path` in messages).
fn for_each_in(from: impl Read, path: &Path, mut f: impl FnMut(TrialSummary)) -> Result<usize> {
    let bad = |e: &dyn std::fmt::Display| input!(Folder; "cannot read `{}`: {e}", path.display());
    let mut rdr = csv::Reader::from_reader(BufReader::new(from));
    let mut n = 0;
    for rec in rdr.deserialize::<TrialRow>() {
        f(TrialSummary::try_from(rec.map_err(|e| bad(&e))?).map_err(|e| bad(&e))?);
        n += 1;
    }
    Ok(n)
}

/// Every trial of `trials.csv`.
pub fn read_trials(path: &Path) -> Result<Vec<TrialSummary>> {
    let mut trials = Vec::new();
    for_each_trial(path, |t| trials.push(t))?;
    Ok(trials)
}

/// How much of `trials.csv` a checkpoint covers: its first `bytes` bytes, whose sha256 is `sha256`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct JournalMark {
    /// Length, bytes.
    pub bytes: u64,
    /// sha256 of those bytes, hex.
    pub sha256: String,
}

impl JournalMark {
    /// The mark of `content` (all of a `trials.csv`).
    pub fn of(content: &[u8]) -> Self {
        Self { bytes: content.len() as u64, sha256: hex(Sha256::digest(content).as_slice()) }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// `trials.csv` being appended to, a row per trial, with the running sha256 of what it holds.
pub struct TrialJournal {
    file: BufWriter<File>,
    path: PathBuf,
    bytes: u64,
    hash: Sha256,
}

impl TrialJournal {
    /// A new journal at `path` (replacing any file there), holding only the header.
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path).map_err(|e| write_error(path, &e))?;
        let mut j = Self { file: BufWriter::new(file), path: path.to_path_buf(), bytes: 0, hash: Sha256::new() };
        j.write(header())?;
        Ok(j)
    }

    /// The journal at `path` as a checkpoint left it: its first `mark.bytes` bytes checked against the
    /// mark's sha256 and to hold exactly the trials the checkpoint's `stats` are of (the same statistics
    /// recomputed from them), then the rest cut off. A journal that does not match is refused and left as it
    /// is.
    pub fn resume(path: &Path, mark: &JournalMark, stats: &TrialStats) -> Result<Self> {
        let bytes = mark.bytes;
        let damaged = |why: String| {
            input!(
                "`{}` does not match the checkpoint beside it ({why}); it cannot be resumed: rerun with `ilnn run`, \
                 or restore the folder from a copy",
                path.display()
            )
        };
        let file = OpenOptions::new().read(true).write(true).open(path).map_err(|e| damaged(e.to_string()))?;
        let len = file.metadata().map_err(|e| damaged(e.to_string()))?.len();
        if len < bytes {
            return Err(damaged(format!("{len} bytes, the checkpoint covers {bytes}")));
        }
        let mut hash = Sha256::new();
        std::io::copy(&mut (&file).take(bytes), &mut hash).map_err(|e| damaged(e.to_string()))?;
        if hex(hash.clone().finalize().as_slice()) != mark.sha256 {
            return Err(damaged("its rows differ from those the checkpoint was written after".into()));
        }
        (&file).seek(SeekFrom::Start(0)).map_err(|e| damaged(e.to_string()))?;
        let mut found = TrialStats::new(stats.samples);
        for_each_in((&file).take(bytes), path, |t| found.push(&t)).map_err(|e| damaged(e.to_string()))?;
        if &found != stats {
            return Err(damaged(format!(
                "{} trials whose figures differ from the checkpoint's {} trials",
                found.trials, stats.trials
            )));
        }
        file.set_len(bytes).map_err(|e| write_error(path, &e))?;
        file.sync_data().map_err(|e| write_error(path, &e))?;
        let mut file = file;
        file.seek(SeekFrom::End(0)).map_err(|e| write_error(path, &e))?;
        Ok(Self { file: BufWriter::new(file), path: path.to_path_buf(), bytes, hash })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.file.write_all(bytes).map_err(|e| write_error(&self.path, &e))?;
        self.bytes += bytes.len() as u64;
        self.hash.update(bytes);
        Ok(())
    }

    /// Append a trial's row.
    pub fn append(&mut self, t: &TrialSummary) -> Result<()> {
        self.write(&row(t)?)
    }

    /// Flush and sync every row to disk; the mark of what the journal holds (what a checkpoint records).
    pub fn sync(&mut self) -> Result<JournalMark> {
        self.file.flush().map_err(|e| write_error(&self.path, &e))?;
        self.file.get_ref().sync_data().map_err(|e| write_error(&self.path, &e))?;
        Ok(JournalMark { bytes: self.bytes, sha256: hex(self.hash.clone().finalize().as_slice()) })
    }

    /// The folder holding the open file was moved (renamed): the file is now at `path`.
    pub fn moved_to(&mut self, path: PathBuf) {
        self.path = path;
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(i: usize) -> TrialSummary {
        TrialSummary {
            trial: i,
            horizon: 100,
            completed: i != 1,
            stopped_at: (i == 1).then_some(37),
            end: if i == 1 { EndReason::BoundExceeded } else { EndReason::Completed },
            max_abs_error: 0.1 / 3f64.powi(i as i32),
            max_abs_error_by: ilnn_core::ErrorsBy::from_slice(&[0.1 / 3f64.powi(i as i32), 1.0 / 7.0, 1e-300]),
            max_error_sample: 7 * i,
            rms_error: 1.0 / 7.0 * 0.3f64.powi(i as i32),
            max_abs_torque: 12.345_678_901_234_567 + i as f64,
            saturated_fraction: 1.0 / 3.0,
            first_saturation: (i == 2).then_some(LimitHit { sample: 17, index: 3 }),
            first_joint_limit: (i == 3).then_some(LimitHit { sample: 0, index: 6 }),
            notes: TrialNotes {
                k2_max: i.is_multiple_of(2).then_some(std::f64::consts::PI * i as f64),
                k2_premise_failed: i == 2,
                sv_clamped: i,
                learned_samples: 100 - i,
                windup_held: 3 * i,
            },
        }
    }

    #[test]
    fn rows_read_back_bit_for_bit_and_the_journal_equals_the_batch_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trials.csv");
        let trials: Vec<TrialSummary> = (0..5).map(trial).collect();
        let mut j = TrialJournal::create(&path).unwrap();
        trials.iter().for_each(|t| j.append(t).unwrap());
        let mark = j.sync().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), trials_csv(&trials).unwrap());
        assert_eq!(mark, JournalMark::of(&std::fs::read(&path).unwrap()));
        assert_eq!(read_trials(&path).unwrap(), trials);
    }

    #[test]
    fn a_resume_cuts_the_journal_back_to_its_checkpoint_and_refuses_one_that_differs() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trials.csv");
        let trials: Vec<TrialSummary> = (0..6).map(trial).collect();
        let mut j = TrialJournal::create(&path).unwrap();
        trials[..3].iter().for_each(|t| j.append(t).unwrap());
        let at = j.sync().unwrap();
        let stats = TrialStats::from_trials(&trials[..3], 100);
        // Two more trials after the checkpoint, and half a row from a kill.
        trials[3..5].iter().for_each(|t| j.append(t).unwrap());
        j.sync().unwrap();
        drop(j);
        std::fs::OpenOptions::new().append(true).open(&path).unwrap().write_all(b"5,100,tr").unwrap();
        let mut j = TrialJournal::resume(&path, &at, &stats).unwrap();
        assert_eq!(std::fs::metadata(&path).unwrap().len(), at.bytes);
        trials[3..].iter().for_each(|t| j.append(t).unwrap());
        j.sync().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), trials_csv(&trials).unwrap(), "as if never stopped");
        // A journal shorter than its checkpoint, with other bytes, or holding other trials, is refused.
        let long = JournalMark { bytes: 1 << 20, ..at.clone() };
        let err = TrialJournal::resume(&path, &long, &stats).err().unwrap().to_string();
        assert!(err.contains("does not match the checkpoint") && err.contains("bytes"), "{err}");
        let other_bytes = JournalMark { sha256: "0".repeat(64), ..at.clone() };
        let err = TrialJournal::resume(&path, &other_bytes, &stats).err().unwrap().to_string();
        assert!(err.contains("rows differ"), "{err}");
        let other = TrialStats::from_trials(&trials[..2], 100);
        let err = TrialJournal::resume(&path, &at, &other).err().unwrap().to_string();
        assert!(err.contains("3 trials whose figures differ from the checkpoint's 2"), "{err}");
        assert_eq!(read_trials(&path).unwrap(), trials, "a refused journal is left as it was");
    }
}
