//! Checkpoints: everything needed to continue an experiment exactly where it stopped, written atomically,
//! with only relative paths, the model's hash and a checksum of their own content.
//!
//! The checksum is the sha256 of the checkpoint's content as it is written (compact JSON, without the
//! `checksum` key that ends the file), so a file truncated at any byte or with any byte changed is refused
//! on reading, never resumed as a different run.

use std::path::{Path, PathBuf};

use ilnn_core::{Progress, Trace, TrialStats};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::config::loaded::LoadedExperiment;
use crate::error::{InputKind, Result, bad_input, input};
use crate::record::journal::JournalMark;
use crate::record::out_dir::OutDir;
use crate::record::run_folder;
use crate::record::summary::Timing;
use crate::setup::experiment_setup::Setup;

/// `checkpoint.json`: everything needed to continue an experiment exactly where it stopped.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Controller name.
    pub controller: String,
    /// Folder the experiment's relative paths resolve against, relative to the run folder (so the run
    /// folder can move with its experiment; an absolute path is kept as it is).
    pub base_dir: PathBuf,
    /// sha256 of the model file when the run started; a resume refuses a changed model.
    #[serde(default)]
    pub model_sha256: Option<String>,
    /// Next trial and schedule.
    pub progress: Progress,
    /// The controller's learned state.
    pub state: Option<serde_json::Value>,
    /// The running statistics of every trial so far (the trials themselves are in `trials.csv`).
    pub stats: TrialStats,
    /// How many bytes of `trials.csv` hold the trials so far, and their sha256: a resume checks them and
    /// cuts the file back to this length.
    pub journal: JournalMark,
    /// Trace of trial 0, when kept.
    pub first_trace: Option<Trace>,
    /// The experiment file as the run named it (so that a resumed run's summary is the uninterrupted one's).
    #[serde(default)]
    pub experiment: Option<String>,
    /// The gains chosen from the model when the run started (`experiment.toml` gives them explicitly; the
    /// summary still reports how they were chosen).
    #[serde(default)]
    pub gains: Option<ilnn_core::GainChoice>,
    /// A baseline's settings as run when its feedback was derived (`experiment.toml` gives them explicitly;
    /// the summary still reports them as derived).
    #[serde(default)]
    pub baseline_settings: Option<serde_json::Value>,
    /// The run's safeguard and the learned state it would go back to (a learning run with `[safeguard]` on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guard: Option<crate::record::safeguard_record::GuardCheckpoint>,
}

/// Where and how often `execute` saves checkpoints.
pub struct CheckpointSink<'a> {
    /// The output folder.
    pub out: &'a OutDir,
    /// Every this many trials (0: only at the end).
    pub every: usize,
    /// [`Checkpoint::base_dir`].
    pub base_dir: PathBuf,
    /// [`Checkpoint::model_sha256`].
    pub model_sha256: Option<String>,
}

/// What ends `checkpoint.json` after its content's closing brace is taken off: `,"checksum":"<hex>"}`.
const CHECKSUM_OPEN: &[u8] = b",\"checksum\":\"";
/// Hex digits of a sha256.
const HEX_LEN: usize = 64;

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// `checkpoint.json`'s bytes: the checkpoint as compact JSON (`content`), with `"checksum"`, the sha256 of
/// exactly those bytes, added as its last key.
pub fn checkpoint_bytes(cp: &Checkpoint) -> Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec(cp)?;
    let sum = sha256_hex(&bytes);
    debug_assert_eq!(bytes.last(), Some(&b'}'));
    bytes.pop();
    bytes.extend_from_slice(CHECKSUM_OPEN);
    bytes.extend_from_slice(sum.as_bytes());
    bytes.extend_from_slice(b"\"}");
    Ok(bytes)
}

/// Parse `checkpoint.json`'s bytes (shown as `path` in messages), refusing a torn or altered file: the
/// content must hash to the checksum it ends with.
pub fn parse_checkpoint(bytes: &[u8], path: &Path) -> Result<Checkpoint> {
    let bad = |why: &str| {
        let message = format!(
            "`{}` is damaged ({why}); it cannot be resumed: rerun with `ilnn run`, or restore the folder from a copy",
            path.display()
        );
        bad_input(InputKind::Checkpoint, path, None, message)
    };
    let tail = CHECKSUM_OPEN.len() + HEX_LEN + 2;
    if bytes.len() < tail + 2 || !bytes.ends_with(b"\"}") {
        return Err(bad("it is cut short, or has no checksum at its end"));
    }
    let (body, end) = bytes.split_at(bytes.len() - tail);
    let want = &end[CHECKSUM_OPEN.len()..CHECKSUM_OPEN.len() + HEX_LEN];
    if !end.starts_with(CHECKSUM_OPEN) || !want.iter().all(u8::is_ascii_hexdigit) {
        return Err(bad("it is cut short, or has no checksum at its end"));
    }
    let mut content = body.to_vec();
    content.push(b'}');
    if sha256_hex(&content).as_bytes() != want {
        return Err(bad("its content does not match its checksum"));
    }
    serde_json::from_slice(&content).map_err(|e| bad(&format!("not a checkpoint: {e}")))
}

/// Write `checkpoint.json` (with its checksum) and the wall-clock figures so far (`timing.json`) into
/// `out`, each atomically.
pub fn write_checkpoint(out: &OutDir, cp: &Checkpoint, timing: &Timing) -> Result<()> {
    out.write(run_folder::TIMING, &serde_json::to_vec_pretty(timing)?)?;
    out.write(run_folder::CHECKPOINT, &checkpoint_bytes(cp)?)
}

/// sha256 of a file, hex.
pub fn file_sha256(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| input!(Checkpoint; "cannot read `{}`: {e}", path.display()))?;
    Ok(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect())
}

/// The sha256 of the experiment's model file, which a resume checks (`None`: its plant has no model file:
/// the analytic backend, or a plant of the user's own).
pub fn model_sha256(le: &LoadedExperiment) -> Result<Option<String>> {
    if le.plant_source.is_some() || le.exp.plant.backend != crate::config::file::PlantBackend::Mujoco {
        return Ok(None);
    }
    Ok(Some(file_sha256(&le.model_path())?))
}

/// `base` as seen from the run folder `target` (which need not exist yet): relative when both are on the
/// same file system tree, else absolute. Both are resolved as the file system resolves them (symbolic links
/// followed), so `..` from the run folder leads where it should; an empty `base` (a bare file name's
/// folder) is the working directory.
pub fn relative_base(base: &Path, target: &Path) -> PathBuf {
    let base = if base.as_os_str().is_empty() { Path::new(".") } else { base };
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| std::path::absolute(p).unwrap_or(p.to_path_buf()));
    let base = abs(base);
    let parent = crate::paths::parent_dir(target);
    let target = abs(parent).join(target.file_name().unwrap_or_default());
    pathdiff::diff_paths(&base, &target).unwrap_or(base)
}

/// A run folder's checkpoint, experiment and wall-clock time so far, checked against each other: the
/// experiment's relative paths resolve against the checkpoint's `base_dir` (relative to `dir`), the model
/// must be the one the run started with, and `trials` (if given) replaces the number of trials.
pub fn read_checkpoint(dir: &Path, trials: Option<usize>) -> Result<(Checkpoint, LoadedExperiment, f64)> {
    let cp_path = dir.join(run_folder::CHECKPOINT);
    let text = std::fs::read(&cp_path).map_err(|e| {
        input!(Checkpoint; "cannot read `{}`: {e}; only folders written by `ilnn run` can be resumed", cp_path.display())
    })?;
    let cp = parse_checkpoint(&text, &cp_path)?;
    let base = dir.join(&cp.base_dir);
    let mut le = LoadedExperiment::read_in(&dir.join(run_folder::EXPERIMENT), &base)?;
    if let Some(shown) = &cp.experiment {
        le.path = PathBuf::from(shown);
    }
    if let Some(want) = &cp.model_sha256 {
        let now = file_sha256(&le.model_path())?;
        if &now != want {
            return Err(input!(
                Checkpoint;
                "the model `{}` changed since the run in `{}` started (sha256 {want}, now {now}); rerun with `ilnn run`",
                le.model_path().display(),
                dir.display()
            ));
        }
    }
    // A resumed run keeps the settings it started with, whatever their margin.
    le.allow_unstable = true;
    if let Some(n) = trials {
        le.exp.trials = n;
    }
    if le.exp.trials < cp.progress.next_trial {
        return Err(input!(
            Checkpoint;
            "`{}` already has {} trials; ask for more with --trials",
            dir.display(),
            cp.progress.next_trial
        ));
    }
    let elapsed = std::fs::read(dir.join(run_folder::TIMING))
        .ok()
        .and_then(|t| serde_json::from_slice::<Timing>(&t).ok())
        .map_or(0.0, |t| t.elapsed_seconds);
    Ok((cp, le, elapsed))
}

/// Check that a checkpoint matches the experiment set up from its folder (a hand-edited checkpoint, or one
/// from another run, is bad input).
pub fn check_against(cp: &Checkpoint, setup: &Setup, dir: &Path) -> Result<()> {
    let (samples, horizon) = (cp.progress.schedule.samples, cp.progress.schedule.horizon);
    if samples != setup.reference.intervals()
        || horizon == 0
        || horizon > samples
        || cp.stats.trials != cp.progress.next_trial
        || cp.stats.samples != samples
    {
        return Err(input!(
            Checkpoint;
            "`{}` does not match `experiment.toml`: its schedule has {samples} samples and horizon {horizon}, and {} \
             trials for next trial {}; the reference has {} samples; rerun with `ilnn run` instead",
            dir.join(run_folder::CHECKPOINT).display(),
            cp.stats.trials,
            cp.progress.next_trial,
            setup.reference.intervals()
        ));
    }
    Ok(())
}
