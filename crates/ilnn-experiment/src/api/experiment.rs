//! The experiment API: load an experiment (a file, a TOML text, or a config built in code), run it — in
//! memory, or saving its outputs and checkpoints as `ilnn run` does — compare controllers on it, resume it.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use crate::api::comparison::Comparison;
use crate::config::file::ExperimentConfig;
use crate::config::loaded::LoadedExperiment;
use crate::controllers::baseline_setup::ilnn_gain_choice;
use crate::controllers::build::build;
use crate::controllers::built::Built;
use crate::controllers::registry::{BuildContext, ControllerEntry, Registry};
use crate::error::{Result, input};
use crate::kind::ControllerKind;
use crate::plant::experiment_plant::{ExperimentPlant, PlantQueryError, PlantSource};
use crate::record::checkpoint::{CheckpointSink, check_against, model_sha256, read_checkpoint, relative_base};
use crate::record::out_dir::OutDir;
use crate::record::run_folder;
use crate::run::execute::{Executed, Execution, execute};
use crate::run::observer::{Observer, Silent};
use crate::run::outcome::Outcome;
use crate::run::output::write_run;
use crate::setup::experiment_setup::{Setup, setup};
use crate::setup::ilnn_setup::record_gains;
use ilnn_core::{GainChoice, GainOverrides};

/// An experiment, loaded and ready to run.
///
/// ```
/// use ilnn_experiment::Experiment;
/// // (doc tests run in crates/ilnn-experiment; the analytic arm, so that they run without MuJoCo too)
/// let outcome = Experiment::from_file("../../examples/analytic_two_link.toml")?.with_trials(3).run()?;
/// assert!(!outcome.diverged() && outcome.final_error().unwrap() < 1e-4, "{:?}", outcome.errors());
/// # Ok::<(), ilnn_experiment::ExperimentError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Experiment {
    le: LoadedExperiment,
    stop: Option<&'static AtomicBool>,
    registry: Registry,
}

impl Experiment {
    /// Load an experiment file (TOML; `docs/config.md`). Relative paths in it resolve against its folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_file_with(path, &[])
    }

    /// Load an experiment file with `key=value` overrides, as `--set` gives them
    /// (`controller.gamma=[100]`).
    pub fn from_file_with(path: impl AsRef<Path>, overrides: &[String]) -> Result<Self> {
        Ok(Self::from_loaded(LoadedExperiment::read_with(path.as_ref(), overrides)?))
    }

    /// An experiment from a TOML text whose relative paths resolve against `base_dir`.
    pub fn from_toml(text: &str, base_dir: impl AsRef<Path>) -> Result<Self> {
        let shown = Path::new("(experiment text)");
        Ok(Self::from_loaded(LoadedExperiment::from_text(shown, base_dir.as_ref(), text, &[])?))
    }

    /// An experiment built in code, whose relative paths resolve against `base_dir`. A key left at its
    /// default counts as not given, as in a file: the ILNN's gains, nominal and projection band and the
    /// baselines' feedback gains at their defaults are derived from the model and the sample period.
    pub fn from_config(config: &ExperimentConfig, base_dir: impl AsRef<Path>) -> Result<Self> {
        Ok(Self::from_loaded(LoadedExperiment::from_config(config, base_dir.as_ref())?))
    }

    /// The experiment with the ILNN gains `gains` gives (`Some`) set and pinned: kept as given, even at their
    /// default values, never chosen from the model (in a file, a key written is given whatever its value;
    /// in code, this says so). Refused for `Λ`, `K_p`, `K_d` when the formulation is not composite.
    ///
    /// ```
    /// use ilnn_experiment::{Experiment, ExperimentConfig, GainOverrides};
    /// let config: ExperimentConfig = toml::from_str(
    ///     "[plant]\nbackend = \"analytic\"\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.5\n\
    ///      start = [0.0, 0.0]\ngoal = [0.1, 0.1]",
    /// ).unwrap();
    /// // K_p at its default value, 400: left alone it counts as not given...
    /// assert!(Experiment::from_config(&config, ".").unwrap().loaded().given.gains.kp.is_none());
    /// // ...and pinned it is kept.
    /// let pinned = GainOverrides { kp: Some(vec![400.0]), ..Default::default() };
    /// let exp = Experiment::from_config(&config, ".").unwrap().with_given_gains(&pinned).unwrap();
    /// assert_eq!(exp.loaded().given.gains.kp, Some(vec![400.0]));
    /// ```
    pub fn with_given_gains(mut self, gains: &GainOverrides) -> Result<Self> {
        self.le.pin_gains(gains)?;
        Ok(self)
    }

    /// An experiment from a [`LoadedExperiment`].
    pub fn from_loaded(le: LoadedExperiment) -> Self {
        Self { le, stop: None, registry: Registry::builtin() }
    }

    /// Run `trials` trials in all instead of the file's.
    pub fn with_trials(mut self, trials: usize) -> Self {
        self.le.exp.trials = trials;
        self
    }

    /// The experiment with one more controller it can run and compare: a baseline of your own crate
    /// ([`crate::BaselineEntry`]) or any [`ControllerEntry`]; refused when its name or section is taken. Its
    /// `[baselines.<section>]` is read from the experiment.
    pub fn with_controller(mut self, entry: impl ControllerEntry + 'static) -> Result<Self> {
        self.registry = self.registry.with(entry)?;
        Ok(self)
    }

    /// The experiment on a plant of your own instead of its file's `[plant]`: another simulator, a
    /// hardware-in-the-loop rig, an analytic model. `make` gives a new instance each time one is needed (the
    /// plant that runs, and as models: the gain choice a baseline's feedback follows, computed torque's exact
    /// model, the ILNN's nominal along a task-space path); `name` names it in messages. The reference, the
    /// controllers and every other section come from the experiment as before.
    ///
    /// ```
    /// use ilnn_experiment::core::{TwoLinkArm, TwoLinkParams};
    /// use ilnn_experiment::{Experiment, ExperimentPlant};
    ///
    /// let text = r#"
    ///     trials = 3
    ///     [plant]
    ///     backend = "analytic"
    ///     [reference]
    ///     kind = "rest_to_rest"
    ///     duration = 1.0
    ///     start = [0.0, 0.0]
    ///     goal = [0.5, -0.4]
    /// "#;
    /// // A heavier forearm than the file's analytic arm (p2, p3, p5 larger).
    /// let heavy = TwoLinkParams { p: [2.9, 1.0, 1.0, 3.04, 1.0], ..TwoLinkParams::default() };
    /// let exp = Experiment::from_toml(text, ".")?.with_plant("heavy arm", move || {
    ///     Ok(Box::new(TwoLinkArm::new(heavy.clone())?) as Box<dyn ExperimentPlant>)
    /// });
    /// let outcome = exp.run()?;
    /// assert!(!outcome.diverged());
    /// # Ok::<(), ilnn_experiment::ExperimentError>(())
    /// ```
    pub fn with_plant(
        mut self,
        name: impl Into<String>,
        make: impl Fn() -> Result<Box<dyn ExperimentPlant>, PlantQueryError> + Send + Sync + 'static,
    ) -> Self {
        self.le.plant_source = Some(PlantSource { name: name.into(), make: std::sync::Arc::new(make) });
        self
    }

    /// The controllers it can run.
    pub fn registry(&self) -> &Registry {
        &self.registry
    }

    /// The registry's controllers that fit this experiment, in order: every one in joint space; under
    /// `[task]`, those that track a task frame (what `ilnn compare` runs when no `--controllers` are given).
    ///
    /// ```
    /// use ilnn_experiment::Experiment;
    /// let exp = Experiment::from_file("../../examples/three_link_task_space.toml").unwrap();
    /// let names: Vec<&str> = exp.fitting_controllers().iter().map(|k| k.name()).collect();
    /// assert_eq!(names, ["ilnn", "osc", "task-pd"]);
    /// ```
    pub fn fitting_controllers(&self) -> Vec<ControllerKind> {
        let task = self.le.exp.task.is_some();
        self.registry.entries().filter(|e| !task || e.task_space()).map(|e| e.kind()).collect()
    }

    /// Run even when given gains break the sample-rate margin (they are refused otherwise, as bad input).
    pub fn allow_unstable(mut self, allow: bool) -> Self {
        self.le.allow_unstable = allow;
        self
    }

    /// Stop at the next sample once `flag` is set (a Ctrl-C handler sets it), the trial under way discarded with
    /// its learning; the outcome is then
    /// `interrupted`, and a saving run keeps its checkpoint.
    pub fn stop_on(mut self, flag: &'static AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// The experiment's settings.
    pub fn config(&self) -> &ExperimentConfig {
        &self.le.exp
    }

    /// The experiment as loaded (its file, folder, and the keys it gives).
    pub fn loaded(&self) -> &LoadedExperiment {
        &self.le
    }

    /// Controller `kind` of the registry built exactly as `ilnn run --controller <kind>` builds it (the
    /// ILNN's gains chosen from the model and the sample period, a baseline's feedback derived from them),
    /// for a loop of the caller's own: the controller, the reference and initial state it tracks, and what
    /// the build derived.
    ///
    /// ```
    /// use ilnn_experiment::{ControllerKind, Experiment};
    /// let exp = Experiment::from_file("../../examples/analytic_two_link.toml")?;
    /// let built = exp.build_controller(ControllerKind::PD)?;
    /// assert_eq!(built.x0.len(), 4);
    /// assert_eq!((built.reference.intervals() + 1) * 2, built.reference.q.len());
    /// # Ok::<(), ilnn_experiment::ExperimentError>(())
    /// ```
    pub fn build_controller(&self, kind: ControllerKind) -> Result<BuiltController> {
        let mut s = setup(&self.le)?;
        let built = build_for(kind, &self.registry, &self.le, &mut s, &mut None)?;
        let settings = match (self.registry.get(kind), &built.report.baseline) {
            (Some(entry), Some(b)) => entry.section_json(&b.derivation.config),
            _ => None,
        };
        Ok(BuiltController {
            settings,
            inputs: s.plant.input_dim(),
            controller: built.controller,
            reference: s.reference,
            x0: s.x0,
            report: built.report,
        })
    }

    /// Run the ILNN through every trial, in memory, silently.
    pub fn run(&self) -> Result<Outcome> {
        self.run_controller(ControllerKind::ILNN, &mut Silent)
    }

    /// Run one controller through every trial, in memory, telling `observer` of its progress.
    pub fn run_controller(&self, kind: ControllerKind, observer: &mut dyn Observer) -> Result<Outcome> {
        let mut le = self.le.clone();
        let mut s = setup(&le)?;
        let mut built = build_for(kind, &self.registry, &le, &mut s, &mut None)?;
        record_gains(&mut le, &built.report);
        let ex = execute(in_memory(&le, &mut s, &mut built, self.stop), observer)?;
        Ok(Outcome::new(ex, le, None))
    }

    /// Run the ILNN as `ilnn run` does: into `out` (an existing non-empty folder needs `force`), with a
    /// checkpoint every `output.checkpoint_every` trials; every output is written into a temporary folder
    /// that replaces `out` only at the end.
    pub fn run_saving(&self, out: &Path, force: bool, observer: &mut dyn Observer) -> Result<Outcome> {
        self.run_controller_saving(ControllerKind::ILNN, out, force, observer)
    }

    /// [`Experiment::run_saving`] of any controller of the registry: its run folder resumes as the ILNN's
    /// does ([`resume`]), and a baseline's feedback is derived as in [`Experiment::compare`].
    pub fn run_controller_saving(
        &self,
        kind: ControllerKind,
        out: &Path,
        force: bool,
        observer: &mut dyn Observer,
    ) -> Result<Outcome> {
        let mut le = self.le.clone();
        let mut s = setup(&le)?;
        let mut built = build_for(kind, &self.registry, &le, &mut s, &mut None)?;
        record_gains(&mut le, &built.report);
        let dir = OutDir::create(out, force)?;
        // The folder is resumable from its first checkpoint on: the experiment is in it before that.
        dir.write(run_folder::EXPERIMENT, toml::to_string(&le.exp)?.as_bytes())?;
        let sink = CheckpointSink {
            out: &dir,
            every: le.exp.output.checkpoint_every,
            base_dir: relative_base(&le.base, out),
            model_sha256: model_sha256(&le)?,
        };
        let run = Execution { sink: Some(&sink), ..in_memory(&le, &mut s, &mut built, self.stop) };
        let ex = execute(run, observer)?;
        save(le, ex, dir)
    }

    /// Run every controller of `kinds` through the same plant, reference, resets and trials, in memory. Every
    /// controller is built before any runs, so a bad setting fails before anything runs.
    pub fn compare(&self, kinds: &[ControllerKind], observer: &mut dyn Observer) -> Result<Comparison> {
        if kinds.is_empty() {
            return Err(input!("no controllers to compare; choose from {}", self.registry.names()));
        }
        let mut le = self.le.clone();
        let mut runs = Vec::new();
        // The ILNN's gain choice, which the baselines' feedback derives from, is made once.
        let mut chosen = None;
        for kind in kinds {
            let mut s = setup(&le)?;
            let built = build_for(*kind, &self.registry, &le, &mut s, &mut chosen)?;
            runs.push((s, built));
        }
        for (_, built) in &runs {
            record_gains(&mut le, &built.report);
        }
        let mut outcomes = Vec::new();
        for (s, built) in runs.iter_mut() {
            let ex = execute(in_memory(&le, s, built, self.stop), observer)?;
            outcomes.push(Outcome::new(ex, le.clone(), None));
        }
        Ok(Comparison::new(outcomes, le, self.registry.clone()))
    }
}

/// A controller built for an experiment as `ilnn run` builds it ([`Experiment::build_controller`]).
pub struct BuiltController {
    /// The controller.
    pub controller: Box<dyn crate::controllers::runnable::Runnable>,
    /// The reference it tracks, at the plant's sample period.
    pub reference: ilnn_core::Reference,
    /// The initial state of every trial.
    pub x0: Vec<f64>,
    /// The plant's inputs (the length of `u`).
    pub inputs: usize,
    /// A baseline's section of `[baselines]` as it runs, derived gains included (`None` for the ILNN,
    /// whose settings as run are in `report`).
    pub settings: Option<serde_json::Value>,
    /// What its build derived (gains, warnings).
    pub report: crate::setup::report::SetupReport,
}

/// Continue a run folder written by [`Experiment::run_saving`] (or `ilnn run`) from its checkpoint up to
/// `trials` trials in all (default: the experiment's), exactly as if it had never stopped, and save it
/// there again.
pub fn resume(
    dir: &Path,
    trials: Option<usize>,
    observer: &mut dyn Observer,
    stop: Option<&'static AtomicBool>,
) -> Result<Outcome> {
    resume_with(&Registry::builtin(), dir, trials, observer, stop)
}

/// [`resume`] of a run of any controller of `registry` (a controller of your own crate included).
pub fn resume_with(
    registry: &Registry,
    dir: &Path,
    trials: Option<usize>,
    observer: &mut dyn Observer,
    stop: Option<&'static AtomicBool>,
) -> Result<Outcome> {
    let (cp, le, elapsed) = read_checkpoint(dir, trials)?;
    let mut s = setup(&le)?;
    check_against(&cp, &s, dir)?;
    let kind = registry.parse(&cp.controller).map_err(|e: String| input!("{}: {e}", dir.display()))?;
    let mut built = build_for(kind, registry, &le, &mut s, &mut None)?;
    if cp.gains.is_some() {
        built.report.gains.clone_from(&cp.gains);
    }
    if let (Some(b), Some(saved)) = (built.report.baseline.as_mut(), &cp.baseline_settings) {
        b.settings = Some(saved.clone());
    }
    let out = OutDir::open_live(dir)?;
    let sink = CheckpointSink {
        out: &out,
        every: le.exp.output.checkpoint_every,
        base_dir: cp.base_dir.clone(),
        model_sha256: cp.model_sha256.clone(),
    };
    let run = Execution { resume: Some((cp, elapsed)), sink: Some(&sink), ..in_memory(&le, &mut s, &mut built, stop) };
    let ex = execute(run, observer)?;
    save(le, ex, out)
}

/// The execution of `built` in memory, from the first trial.
fn in_memory<'a>(
    le: &'a LoadedExperiment,
    setup: &'a mut Setup,
    built: &'a mut Built,
    stop: Option<&'static AtomicBool>,
) -> Execution<'a> {
    Execution { le, setup, built, stop, resume: None, sink: None }
}

/// Build controller `kind`; a baseline with its feedback derived from the ILNN's gain choice `chosen`, made
/// once, when first needed (by the ILNN's own build, or as it would make it), and kept for the next.
fn build_for(
    kind: ControllerKind,
    registry: &Registry,
    le: &LoadedExperiment,
    setup: &mut Setup,
    chosen: &mut Option<Option<GainChoice>>,
) -> Result<Built> {
    if kind == ControllerKind::ILNN {
        let built = build(kind, &BuildContext { le, registry, ilnn_gains: None }, setup)?;
        // The baselines follow the gains chosen on the rigid body's nominal with the least norm: where the
        // ILNN took the control period's inertia or the least joint acceleration they are made again
        // (`ilnn_gain_choice`).
        let ilnn = built.report.ilnn.as_ref();
        let on_period = ilnn.and_then(|i| i.nominal.as_ref()).is_some_and(|n| n.extra.is_some());
        let weighted = ilnn.and_then(|i| i.task_law.as_ref()).is_some_and(|t| t.weights.is_some());
        if !on_period && !weighted {
            chosen.get_or_insert_with(|| built.report.gains.clone());
        }
        return Ok(built);
    }
    let gains = chosen.get_or_insert_with(|| ilnn_gain_choice(le, setup)).clone();
    build(kind, &BuildContext { le, registry, ilnn_gains: gains.as_ref() }, setup)
}

/// Write every output and the final checkpoint of a run into `out`, and commit the folder.
fn save(le: LoadedExperiment, ex: Executed, out: OutDir) -> Result<Outcome> {
    write_run(&out, &le, &ex, &ex.checkpoint)?;
    let dir = out.commit()?;
    Ok(Outcome::new(ex, le, Some(dir)))
}
