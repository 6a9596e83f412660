//! `ilnn bench [--quick] [--out <dir>]`: the testbed's cost against the bare physics, measured in one run,
//! side by side, printed as ratios and written to `bench.json`.
//!
//! 1. a 100-trial ILNN experiment on `models/two_link_arm.xml` (2000 samples per trial) against 200,000 raw
//!    `mj_step` calls of the same model (`overhead_ratio`);
//! 2. the per-sample cost of each controller against one raw `mj_step` (`per_sample_ratio`), and its
//!    between-trial update (`between_trial_seconds`: the lifted ILC baselines linearise and sweep there);
//! 3. peak memory for references of 2,000, 20,000 and 200,000 samples, and the learned state's bytes per
//!    sample against the formula (`peak_rss_bytes`, `state_bytes_per_sample`);
//! 4. peak memory after 10 and after 1,000 trials (`peak_rss_after_trials`);
//! 5. a sweep of 4 points on 2 threads against the same 4 runs one after the other (`sweep_speedup`);
//! 6. a sweep through `ilnn sweep`'s own path (every point a run folder): points per second per thread on 1
//!    thread and on all, and peak memory of one thread after 100 and after 1,000 points (`sweep_points_per_second_per_thread`,
//!    `sweep_peak_rss_after_points`).
//!
//! Peak memory is the process's high-water mark (`VmHWM`), so each memory point runs in a child process
//! (`ilnn bench-child`).

use std::collections::BTreeMap;
use std::hint::black_box;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use ilnn_core::{
    ArmDynamics, Controller, CoreError, ExperimentOptions, Ilnn, IlnnConfig, IlnnState, Plant, Progress, Reference,
    ReferenceSpec, Schedule, TraceSelect, run_experiment,
};
use ilnn_experiment::Registry;
use ilnn_experiment::baselines::{Pd, PdConfig, Rbf, RbfConfig};
use ilnn_mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions};
use serde::Serialize;

/// The repository's models folder (the binary is run from the repository, or `ILNN_MODELS` points at it).
fn model_path(name: &str) -> anyhow::Result<PathBuf> {
    let dirs = [
        std::env::var_os("ILNN_MODELS").map(PathBuf::from),
        Some(PathBuf::from("models")),
        Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")),
    ];
    dirs.into_iter()
        .flatten()
        .map(|d| d.join(name))
        .find(|p| p.is_file())
        .with_context(|| format!("cannot find models/{name}; run from the repository or set ILNN_MODELS"))
}

fn plant(model: &Path) -> anyhow::Result<MujocoPlant> {
    Ok(MujocoPlant::load(&ModelSource::Path(model.to_path_buf()), &MujocoPlantOptions::default())?)
}

fn reference(samples: usize, dof: usize) -> anyhow::Result<Reference> {
    let goal: Vec<f64> = (0..dof).map(|j| if j % 2 == 0 { 1.0 } else { -0.8 }).collect();
    let spec = ReferenceSpec::RestToRest { duration: samples as f64 * 1e-3, start: vec![0.0; dof], goal };
    Ok(spec.build(1e-3, Path::new("."))?)
}

/// Seconds per raw `mj_step` of `model` over `steps` steps, like for like with the experiment: the arm
/// driven along the benchmark's 2000-sample reference by the torques PD tracking gives it there (recorded
/// once beforehand), from the reference's start, again every 2000 steps.
pub fn raw_mj_step(model: &Path, steps: usize) -> anyhow::Result<f64> {
    let p = plant(model)?;
    let m = ilnn_mujoco::mujoco_rs::prelude::MjModel::from_xml(model).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut data = m.make_data();
    let nu = p.joints().len();
    let r = reference(2000, nu)?;
    let (_, torques) = recorded_trial(model, &r)?;
    let ctrl: Vec<Vec<f64>> =
        torques.iter().map(|u| u.iter().zip(p.joints()).map(|(u, j)| u / j.torque_per_ctrl).collect()).collect();
    let start = Instant::now();
    for i in 0..steps {
        let k = i % ctrl.len();
        if k == 0 {
            data.reset();
            for (j, cj) in p.joints().iter().enumerate() {
                data.qpos_mut()[cj.qpos_adr] = r.q_at(0)[j];
            }
        }
        for (j, cj) in p.joints().iter().enumerate() {
            data.ctrl_mut()[cj.actuator] = ctrl[k][j];
        }
        data.step();
    }
    black_box(data.qpos());
    Ok(start.elapsed().as_secs_f64() / steps as f64)
}

fn ilnn_for(r: &Reference, dof: usize) -> anyhow::Result<Ilnn> {
    Ok(Ilnn::new(IlnnConfig::default().validate(dof, dof)?, r)?)
}

/// Wall seconds of a whole `trials`-trial ILNN experiment (`N` samples each) on `model`.
fn experiment_seconds(model: &Path, samples: usize, trials: usize) -> anyhow::Result<f64> {
    let mut plant = plant(model)?;
    let dof = plant.input_dim();
    let r = reference(samples, dof)?;
    let mut c = ilnn_for(&r, dof)?;
    let mut x0 = vec![0.0; 2 * dof];
    r.state_at(0, &mut x0);
    let opts = ExperimentOptions { trials, traces: TraceSelect::None, ..ExperimentOptions::default() };
    let mut progress = Progress { next_trial: 0, schedule: Schedule::new(None, r.intervals()) };
    let start = Instant::now();
    let log = run_experiment(&mut plant, &mut c, &r, &x0, &opts, &mut progress, |_, _, _| ControlFlow::Continue(()));
    let t = start.elapsed().as_secs_f64();
    if let Some(f) = log.failure {
        bail!("the benchmark experiment diverged: {f}");
    }
    Ok(t)
}

/// Seconds per `control` call of `ctrl` over `trials` trials of recorded states (no physics in the loop).
/// Seconds per sample of `ctrl`'s control over `trials` trials of `states`, and seconds per between-trial
/// update (`end_trial`).
fn controller_seconds(
    ctrl: &mut dyn Controller,
    states: &[Vec<f64>],
    trials: usize,
    m: usize,
) -> anyhow::Result<(f64, f64)> {
    let mut u = vec![0.0; m];
    let n = states.len() - 1;
    let (mut per_sample, mut between) = (0.0, 0.0);
    for trial in 0..trials {
        ctrl.begin_trial(trial)?;
        let start = Instant::now();
        for (k, x) in states.iter().enumerate().take(n) {
            ctrl.control(k, x, &mut u)?;
            black_box(&u);
        }
        per_sample += start.elapsed().as_secs_f64();
        let start = Instant::now();
        ctrl.end_trial(n, &states[n])?;
        between += start.elapsed().as_secs_f64();
    }
    Ok((per_sample / (trials * n) as f64, between / trials as f64))
}

/// One vector a sample.
type Samples = Vec<Vec<f64>>;

/// States of one trial of PD tracking of `r` on the plant (to feed controllers without physics), and the
/// torques PD gave at each sample (to drive the bare physics along the same motion).
fn recorded_trial(model: &Path, r: &Reference) -> anyhow::Result<(Samples, Samples)> {
    let mut plant = plant(model)?;
    let dof = plant.input_dim();
    let mut pd = Pd::new(&PdConfig::default(), r)?;
    let mut x = vec![0.0; 2 * dof];
    r.state_at(0, &mut x);
    plant.reset(&x)?;
    let (mut states, mut torques) = (Vec::with_capacity(r.intervals() + 1), Vec::with_capacity(r.intervals()));
    let mut u = vec![0.0; dof];
    for k in 0..r.intervals() {
        plant.state(&mut x);
        states.push(x.clone());
        pd.control(k, &x, &mut u)?;
        plant.step(&u)?;
        torques.push(u.clone());
    }
    plant.state(&mut x);
    states.push(x);
    Ok((states, torques))
}

/// `VmHWM` of this process, bytes.
fn peak_rss() -> anyhow::Result<u64> {
    let status = std::fs::read_to_string("/proc/self/status")?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).context("no VmHWM in /proc/self/status")?;
    let kb: u64 = line.split_whitespace().nth(1).context("bad VmHWM")?.parse()?;
    Ok(kb * 1024)
}

/// The child process of a memory point: run `trials` trials of `samples` samples and print the peak RSS.
pub fn child(samples: usize, trials: usize) -> anyhow::Result<()> {
    let model = model_path("two_link_arm.xml")?;
    experiment_seconds(&model, samples, trials)?;
    println!("{}", peak_rss()?);
    Ok(())
}

fn child_rss(samples: usize, trials: usize) -> anyhow::Result<u64> {
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(exe)
        .args(["bench-child", "--samples", &samples.to_string(), "--trials", &trials.to_string()])
        .output()?;
    if !out.status.success() {
        bail!("bench child failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().parse()?)
}

/// The child process of a sweep point: a sweep of `points` one-trial points of 100 samples on `threads`
/// threads, through [`ilnn_experiment::Sweep`] (every point writes its run folder); prints points per second
/// and the peak RSS.
pub fn sweep_child(points: usize, threads: usize) -> anyhow::Result<()> {
    use rayon::prelude::*;
    let model = model_path("two_link_arm.xml")?;
    let dir = std::env::temp_dir().join(format!("ilnn-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let exp = dir.join("point.toml");
    std::fs::write(
        &exp,
        format!(
            "trials = 1\n[plant]\nmodel = {:?}\ncontrol_period = 0.001\n[reference]\nkind = \"rest_to_rest\"\n\
             duration = 0.1\nstart = [0.0, 0.0]\ngoal = [0.3, -0.2]\n[output]\ntraces = \"none\"\ncheckpoint_every = 0\n",
            std::fs::canonicalize(&model)?
        ),
    )?;
    let values: Vec<String> = (0..points).map(|p| format!("[{:e}]", 1e-5 * (1.0 + p as f64 / points as f64))).collect();
    let grid = ilnn_experiment::Grid::parse(&[format!("controller.deadzone={}", values.join(","))])?;
    let spec = ilnn_experiment::SweepSpec { experiment: exp, grid, trials: None, allow_unstable: false };
    let sweep = ilnn_experiment::Sweep::prepare(spec, &dir.join("sweep"), true)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let t = Instant::now();
    let done = pool
        .install(|| (0..points).into_par_iter().map(|point| sweep.run_point(point)).collect::<Result<Vec<_>, _>>())?;
    let seconds = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    if done.iter().any(|r| r.status != ilnn_experiment::PointStatus::Ok) {
        bail!("a bench sweep point did not end ok");
    }
    println!("{} {}", points as f64 / seconds, peak_rss()?);
    Ok(())
}

/// Points per second and peak RSS of a sweep child.
fn sweep_child_run(points: usize, threads: usize) -> anyhow::Result<(f64, u64)> {
    let exe = std::env::current_exe()?;
    let out = std::process::Command::new(exe)
        .args(["bench-sweep-child", "--points", &points.to_string(), "--threads", &threads.to_string()])
        .output()?;
    if !out.status.success() {
        bail!("bench sweep child failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let mut it = text.split_whitespace();
    Ok((it.next().context("no rate")?.parse()?, it.next().context("no rss")?.parse()?))
}

/// `bench.json`.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    /// Whether `--quick` shortened the runs.
    pub quick: bool,
    /// Machine description.
    pub machine: String,
    /// Seconds per raw `mj_step` of the two-link model.
    pub mj_step_seconds: f64,
    /// Item 1: whole ILNN experiment over the same number of raw `mj_step` calls, the median of the rounds.
    pub overhead_ratio: f64,
    /// Its least and largest over the rounds.
    pub overhead_ratio_range: [f64; 2],
    /// Rounds of item 1 (each the bare physics and the experiment back to back).
    pub overhead_rounds: usize,
    /// Trials and samples of item 1.
    pub overhead_trials: usize,
    /// Item 2: per-sample controller cost over one raw `mj_step`, by controller.
    pub per_sample_ratio: BTreeMap<String, f64>,
    /// Seconds per sample, by controller.
    pub per_sample_seconds: BTreeMap<String, f64>,
    /// Seconds per between-trial update (`end_trial`) of a 2000-sample trial, by controller.
    pub between_trial_seconds: BTreeMap<String, f64>,
    /// RBF neurons per network (its cost grows with them).
    pub rbf_neurons: usize,
    /// Item 3: peak RSS by reference length (samples), bytes.
    pub peak_rss_bytes: BTreeMap<String, u64>,
    /// Learned state per sample, measured (serialised `IlnnState` arrays) and by the formula.
    pub state_bytes_per_sample: BTreeMap<String, usize>,
    /// Item 4: peak RSS after 10 and 1,000 trials of 2,000 samples, bytes.
    pub peak_rss_after_trials: BTreeMap<String, u64>,
    /// Item 5: wall time of 4 independent experiments (a sweep of 4 points) run one after the other, and on
    /// 2 threads as `ilnn sweep` runs them, s; and their ratio.
    pub sweep_sequential_seconds: f64,
    /// See `sweep_sequential_seconds`.
    pub sweep_parallel_seconds: f64,
    /// `sweep_sequential_seconds / sweep_parallel_seconds`.
    pub sweep_speedup: f64,
    /// The 7-joint arm: controller per-sample cost and raw `mj_step`, if the model is present.
    pub seven_dof: Option<BTreeMap<String, f64>>,
    /// Item 6: points per second per thread of a sweep of one-trial points (run folders written), by threads.
    pub sweep_points_per_second_per_thread: BTreeMap<String, f64>,
    /// Item 6: peak RSS of a one-thread sweep process after that many points, bytes (flat: memory does not
    /// grow with the number of points).
    pub sweep_peak_rss_after_points: BTreeMap<String, u64>,
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!("{cpu}, {} logical cores", std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Per-sample and between-trial costs of every controller on `model` with an `N`-sample reference.
#[allow(clippy::type_complexity)]
fn controller_costs(
    model: &Path,
    samples: usize,
    trials: usize,
) -> anyhow::Result<(BTreeMap<String, f64>, BTreeMap<String, f64>, usize)> {
    let dof = plant(model)?.input_dim();
    let r = reference(samples, dof)?;
    let (states, _) = recorded_trial(model, &r)?;
    let (mut out, mut between) = (BTreeMap::new(), BTreeMap::new());
    // Every controller of the registry, from its default settings.
    for entry in Registry::builtin().entries() {
        let mut exact = || -> Result<Box<dyn ArmDynamics + Send>, CoreError> {
            plant(model)
                .map(|p| Box::new(p) as Box<dyn ArmDynamics + Send>)
                .map_err(|e| CoreError::PlantSetup(ilnn_core::PlantError::Simulator(e.to_string())))
        };
        let mut ctrl = entry.build_default(&r, &mut exact)?;
        let (s, b) = controller_seconds(ctrl.as_mut(), &states, trials, dof)?;
        out.insert(entry.kind().name().to_string(), s);
        between.insert(entry.kind().name().to_string(), b);
    }
    let neurons = Rbf::new(&RbfConfig::default(), &r)?.nodes();
    Ok((out, between, neurons))
}

/// Run the benchmark.
pub fn bench(quick: bool, out: Option<&Path>) -> anyhow::Result<()> {
    let model = model_path("two_link_arm.xml")?;
    let trials = if quick { 10 } else { 100 };
    let samples = 2000;
    // Warm up caches and the CPU clock.
    raw_mj_step(&model, 20_000)?;
    // Item 1.
    let rounds = if quick { 5 } else { 7 };
    let (step, [overhead_ratio, least, largest]) = overhead(&model, samples, trials, rounds)?;
    // Item 2.
    let (secs, between, rbf_neurons) = controller_costs(&model, samples, if quick { 3 } else { 20 })?;
    let ratios: BTreeMap<String, f64> = secs.iter().map(|(k, v)| (k.clone(), v / step)).collect();
    // Item 3.
    let sizes: &[usize] = if quick { &[2_000, 20_000] } else { &[2_000, 20_000, 200_000] };
    let mut rss = BTreeMap::new();
    for &n in sizes {
        rss.insert(n.to_string(), child_rss(n, 2)?);
    }
    let state_bytes = state_bytes_per_sample(samples)?;
    // Item 4.
    let mut after = BTreeMap::new();
    for t in if quick { [10, 100] } else { [10, 1000] } {
        after.insert(t.to_string(), child_rss(samples, t)?);
    }
    // Item 5.
    let (sequential, parallel) = sweep_speedup(&model, samples, if quick { 5 } else { 20 })?;
    let seven_dof = seven_dof_costs(samples)?;
    // Item 6.
    let (per_thread, sweep_rss) = sweep_scaling(quick)?;
    let report = BenchReport {
        quick,
        machine: machine(),
        mj_step_seconds: step,
        overhead_ratio,
        overhead_ratio_range: [least, largest],
        overhead_rounds: rounds,
        overhead_trials: trials,
        per_sample_ratio: ratios,
        per_sample_seconds: secs,
        between_trial_seconds: between,
        rbf_neurons,
        peak_rss_bytes: rss,
        state_bytes_per_sample: state_bytes,
        peak_rss_after_trials: after,
        sweep_sequential_seconds: sequential,
        sweep_parallel_seconds: parallel,
        sweep_speedup: sequential / parallel,
        seven_dof,
        sweep_points_per_second_per_thread: per_thread,
        sweep_peak_rss_after_points: sweep_rss,
    };
    print_report(&report);
    if let Some(dir) = out {
        write_report(dir, &report)?;
    }
    Ok(())
}

/// Item 1, measured in `rounds` rounds, each the bare physics and the experiment back to back (which goes
/// first alternating from round to round, so that a drift of the machine's state falls on both): the
/// median seconds of one bare `mj_step`, and the median, least and largest of the rounds' ratios of the
/// experiment's time over the bare physics' for `trials` trials of `samples`.
fn overhead(model: &Path, samples: usize, trials: usize, rounds: usize) -> anyhow::Result<(f64, [f64; 3])> {
    let steps = trials * samples;
    let (mut step, mut ratio) = (Vec::with_capacity(rounds), Vec::with_capacity(rounds));
    for round in 0..rounds {
        let (raw, exp) = if round % 2 == 0 {
            let raw = raw_mj_step(model, steps)?;
            (raw, experiment_seconds(model, samples, trials)?)
        } else {
            let exp = experiment_seconds(model, samples, trials)?;
            (raw_mj_step(model, steps)?, exp)
        };
        step.push(raw);
        ratio.push(exp / (raw * steps as f64));
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (least, largest) =
        (ratio.iter().copied().fold(f64::INFINITY, f64::min), ratio.iter().copied().fold(0.0, f64::max));
    Ok((median(&mut step), [median(&mut ratio), least, largest]))
}

/// The ILNN's learned state per sample, bytes: measured on a fresh controller and by the formula.
fn state_bytes_per_sample(samples: usize) -> anyhow::Result<BTreeMap<String, usize>> {
    let r = reference(samples, 2)?;
    let c = ilnn_for(&r, 2)?;
    let st = c.state();
    let measured = 8 * (st.xdot.len() + st.wf.len() + st.wg.len() + st.g_offset.len()) / st.samples + 4;
    let formula = IlnnState::bytes_per_sample(st.n, st.basis_len, st.m, st.modes);
    Ok(BTreeMap::from([("measured".to_string(), measured), ("formula".to_string(), formula)]))
}

/// Item 5: a 4-point sweep of `trials` trials each, sequential and on 2 threads, seconds.
fn sweep_speedup(model: &Path, samples: usize, trials: usize) -> anyhow::Result<(f64, f64)> {
    let t = Instant::now();
    for _ in 0..4 {
        experiment_seconds(model, samples, trials)?;
    }
    let sequential = t.elapsed().as_secs_f64();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let t = Instant::now();
    pool.install(|| {
        use rayon::prelude::*;
        (0..4).into_par_iter().map(|_| experiment_seconds(model, samples, trials)).collect::<anyhow::Result<Vec<_>>>()
    })?;
    Ok((sequential, t.elapsed().as_secs_f64()))
}

/// The 7-joint arm's `mj_step` and the ILNN's per-sample cost on it, where the model is present.
fn seven_dof_costs(samples: usize) -> anyhow::Result<Option<BTreeMap<String, f64>>> {
    let Ok(m7) = model_path("seven_dof_arm.xml") else {
        return Ok(None);
    };
    let step7 = raw_mj_step(&m7, 50_000)?;
    let (c7, _, _) = controller_costs(&m7, samples, 3)?;
    let mut map = BTreeMap::from([("mj_step_seconds".to_string(), step7)]);
    map.insert("ilnn_seconds".to_string(), c7["ilnn"]);
    map.insert("ilnn_ratio".to_string(), c7["ilnn"] / step7);
    Ok(Some(map))
}

/// Item 6: a sweep's points per second per thread (on 1 and on every core), and its peak memory on one
/// thread against the number of points (more threads add their own allocator arenas, whatever the number of
/// points).
#[allow(clippy::type_complexity)]
fn sweep_scaling(quick: bool) -> anyhow::Result<(BTreeMap<String, f64>, BTreeMap<String, u64>)> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (small, large) = if quick { (50, 200) } else { (100, 1000) };
    let (_, rss_small) = sweep_child_run(small, 1)?;
    let (rate_1, rss_large) = sweep_child_run(large, 1)?;
    let (rate_n, _) = sweep_child_run(small * cores, cores)?;
    let per_thread = BTreeMap::from([("1".to_string(), rate_1), (cores.to_string(), rate_n / cores as f64)]);
    let sweep_rss = BTreeMap::from([(small.to_string(), rss_small), (large.to_string(), rss_large)]);
    Ok((per_thread, sweep_rss))
}

/// `dir/bench.json`, written to a temporary name and renamed.
fn write_report(dir: &Path, report: &BenchReport) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let tmp = dir.join(".bench.json.tmp");
    std::fs::write(&tmp, serde_json::to_vec_pretty(report)?)?;
    std::fs::rename(&tmp, dir.join("bench.json"))?;
    println!("-> {}", dir.join("bench.json").display());
    Ok(())
}

fn print_report(r: &BenchReport) {
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    println!("machine: {}", r.machine);
    println!("raw mj_step (two_link_arm.xml): {:.0} ns", r.mj_step_seconds * 1e9);
    println!(
        "1. {}-trial ILNN experiment / {} raw mj_step: overhead ratio {:.3} (median of {} interleaved rounds, {:.3} to {:.3})",
        r.overhead_trials,
        r.overhead_trials * 2000,
        r.overhead_ratio,
        r.overhead_rounds,
        r.overhead_ratio_range[0],
        r.overhead_ratio_range[1]
    );
    println!("2. per-sample controller cost / raw mj_step, and the between-trial update of a 2000-sample trial:");
    let w = r.per_sample_ratio.keys().map(String::len).fold(13, usize::max);
    for (k, v) in &r.per_sample_ratio {
        let extra = if k == "rbf" { format!("  ({} neurons per joint)", r.rbf_neurons) } else { String::new() };
        let between = r.between_trial_seconds[k];
        println!(
            "   {k:<w$} {:>8.3}  ({:.0} ns)  between trials {:>9.3} ms{extra}",
            v,
            r.per_sample_seconds[k] * 1e9,
            between * 1e3
        );
    }
    println!("3. peak RSS by reference length:");
    for (k, v) in &r.peak_rss_bytes {
        println!("   {k:>7} samples: {:>8.1} MiB", mib(*v));
    }
    println!(
        "   learned state: {} bytes/sample measured, {} by the formula",
        r.state_bytes_per_sample["measured"], r.state_bytes_per_sample["formula"]
    );
    println!("4. peak RSS after trials (2000 samples):");
    for (k, v) in &r.peak_rss_after_trials {
        println!("   {k:>5} trials: {:>8.1} MiB", mib(*v));
    }
    println!(
        "5. sweep of 4 points: sequential {:.2} s, on 2 threads {:.2} s: speed-up {:.2}",
        r.sweep_sequential_seconds, r.sweep_parallel_seconds, r.sweep_speedup
    );
    println!("6. sweep of one-trial points (run folders written), points per second per thread:");
    for (k, v) in &r.sweep_points_per_second_per_thread {
        println!("   {k:>3} threads: {v:>8.1}");
    }
    for (k, v) in &r.sweep_peak_rss_after_points {
        println!("   peak RSS after {k:>5} points: {:>8.1} MiB", mib(*v));
    }
    if let Some(s) = &r.seven_dof {
        println!(
            "7-joint arm: raw mj_step {:.0} ns, ILNN {:.0} ns per sample (ratio {:.3})",
            s["mj_step_seconds"] * 1e9,
            s["ilnn_seconds"] * 1e9,
            s["ilnn_ratio"]
        );
    }
}
