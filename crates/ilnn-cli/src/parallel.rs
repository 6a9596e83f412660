//! What `ilnn sweep` and `ilnn suite` share: the worker threads, the shard of the items this process runs
//! (from `--shard` or the scheduler's environment), and the exit of a set of items that each ended `ok`,
//! `diverged`, `failed` or `interrupted`.

use ilnn_experiment::PointStatus;
use ilnn_experiment::plumbing::shard_points;
use rayon::prelude::*;

use crate::Failure;

/// `--threads` and `--shard` of a command that runs items in parallel.
#[derive(Debug, clap::Args)]
pub struct ParallelArgs {
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only shard I of N (0-based: every N-th item from I). Default: from `SLURM_ARRAY_TASK_ID` and
    /// `SLURM_ARRAY_TASK_COUNT` (a Slurm job array), or `JOB_COMPLETION_INDEX` and `ILNN_SHARDS` (a
    /// Kubernetes Indexed Job); else every item.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

/// Which items this process runs, and the threads it runs them on.
pub struct Plan {
    /// The shard `(I, N)`, if any.
    pub shard: Option<(usize, usize)>,
    /// This process's items (indices into all of them).
    pub mine: Vec<usize>,
    /// Worker threads.
    pub threads: usize,
    pool: rayon::ThreadPool,
}

impl ParallelArgs {
    /// The plan for `all` items.
    pub fn plan(&self, all: usize) -> Result<Plan, Failure> {
        let shard = match &self.shard {
            Some(s) => Some(parse_shard(s)?),
            None => shard_from_env(|k| std::env::var(k).ok())?,
        };
        let mine = match shard {
            Some((i, n)) => shard_points(all, i, n),
            None => (0..all).collect(),
        };
        let threads =
            self.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Failure::Input(anyhow::anyhow!("cannot start {threads} threads: {e}")))?;
        Ok(Plan { shard, mine, threads, pool })
    }
}

impl Plan {
    /// `f` of each of this process's items, in parallel, in their order.
    pub fn run<T: Send>(&self, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
        self.pool.install(|| self.mine.par_iter().map(|&i| f(i)).collect())
    }

    /// ` (shard I/N)`, or nothing.
    pub fn which(&self) -> String {
        self.shard.map_or(String::new(), |(i, n)| format!(" (shard {i}/{n})"))
    }
}

/// `I/N` with `I < N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), Failure> {
    let bad = || anyhow::anyhow!("--shard {s}: expected I/N with 0 ≤ I < N, e.g. --shard 0/4");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad().into());
    }
    Ok((i, n))
}

/// The shard the scheduler gives this process, from its environment: Slurm's job array
/// (`SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`) or a Kubernetes Indexed Job
/// (`JOB_COMPLETION_INDEX` of `ILNN_SHARDS`).
pub fn shard_from_env(get: impl Fn(&str) -> Option<String>) -> Result<Option<(usize, usize)>, Failure> {
    let num = |k: &str| -> Result<Option<usize>, Failure> {
        match get(k) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| anyhow::anyhow!("`{k}={v}` is not a number").into()),
        }
    };
    let (index, count) = match (num("SLURM_ARRAY_TASK_ID")?, num("SLURM_ARRAY_TASK_COUNT")?) {
        (Some(id), Some(count)) => (id.saturating_sub(num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0)), count),
        _ => match (num("JOB_COMPLETION_INDEX")?, num("ILNN_SHARDS")?) {
            (Some(i), Some(n)) => (i, n),
            (Some(_), None) => {
                return Err(anyhow::anyhow!(
                    "JOB_COMPLETION_INDEX is set but ILNN_SHARDS is not: set it to the job's `completions`"
                )
                .into());
            }
            _ => return Ok(None),
        },
    };
    if count == 0 || index >= count {
        return Err(anyhow::anyhow!("shard {index} of {count} from the environment is out of range").into());
    }
    Ok(Some((index, count)))
}

/// The exit of `statuses` (of `noun`s: `points`, `cells`) of a `command` (`sweep`, `suite`), whose table is
/// `table`: interrupted (130/143) before failed (2) before diverged (3, the diverged ones named).
pub fn exit_for(statuses: &[(PointStatus, String)], noun: &str, command: &str, table: &str) -> Result<(), Failure> {
    let count = |s: PointStatus| statuses.iter().filter(|r| r.0 == s).count();
    let n = statuses.len();
    if count(PointStatus::Interrupted) > 0 {
        return Err(Failure::Interrupted(format!(
            "interrupted: {} of {n} {noun} unfinished (checkpoints kept); run the same {command} again to continue",
            count(PointStatus::Interrupted)
        )));
    }
    if count(PointStatus::Failed) > 0 {
        return Err(Failure::Reported(format!("{} of {n} {noun} failed (see {table})", count(PointStatus::Failed))));
    }
    let diverged: Vec<&str> = statuses.iter().filter(|r| r.0 == PointStatus::Diverged).map(|r| r.1.as_str()).collect();
    if !diverged.is_empty() {
        return Err(Failure::Diverged(format!("{} of {n} {noun} diverged: {}", diverged.len(), diverged.join(", "))));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_come_from_slurm_or_kubernetes() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        const SLURM: &[(&str, &str)] =
            &[("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_MIN", "2")];
        assert_eq!(shard_from_env(env(SLURM)).unwrap(), Some((3, 4)));
        const K8S: &[(&str, &str)] = &[("JOB_COMPLETION_INDEX", "1"), ("ILNN_SHARDS", "3")];
        assert_eq!(shard_from_env(env(K8S)).unwrap(), Some((1, 3)));
        assert_eq!(shard_from_env(env(&[])).unwrap(), None);
        assert!(shard_from_env(env(&[("JOB_COMPLETION_INDEX", "1")])).is_err());
        assert!(shard_from_env(env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4")])).is_err());
        assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
        assert!(parse_shard("4/4").is_err() && parse_shard("x").is_err());
    }
}
