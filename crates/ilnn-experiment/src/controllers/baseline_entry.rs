//! Any [`Baseline`] as a registry entry: its section of `[baselines]` (a typed field for the built-in ones,
//! TOML read on use for those of other crates), its check, its derived feedback and its build.

use std::marker::PhantomData;

use ilnn_core::{Baseline, ConfigError, CoreError, ExactModel, FeedbackScale, Reference};

use crate::config::baselines_config::BaselinesConfig;
use crate::config::loaded::LoadedExperiment;
use crate::controllers::baseline_setup::build_baseline;
use crate::controllers::built::Built;
use crate::controllers::registry::{BuildContext, ControllerEntry};
use crate::controllers::runnable::Runnable;
use crate::error::Result;
use crate::kind::ControllerKind;
use crate::setup::experiment_setup::Setup;

/// Where an entry's settings live in [`BaselinesConfig`].
enum Slot<C> {
    /// A typed field (a built-in baseline).
    Field { get: fn(&BaselinesConfig) -> &C, get_mut: fn(&mut BaselinesConfig) -> &mut C },
    /// `other[section]`, parsed on use (a baseline of another crate).
    Other,
}

/// Baseline `B` as a [`ControllerEntry`]: `[baselines.<section>]` configures it, where the section is its
/// name with `-` as `_` (`pd-ilc` → `pd_ilc`).
///
/// A baseline of your own crate, registered and compared with the ILNN:
///
/// ```no_run
/// use ilnn_experiment::{BaselineEntry, ControllerKind, Experiment, Silent};
/// # type MyBaseline = ilnn_experiment::baselines::Pd;
/// let exp = Experiment::from_file("arm.toml")?.with_controller(BaselineEntry::<MyBaseline>::new())?;
/// let cmp = exp.compare(&[ControllerKind::ILNN, ControllerKind::of::<MyBaseline>()], &mut Silent)?;
/// # Ok::<(), ilnn_experiment::ExperimentError>(())
/// ```
pub struct BaselineEntry<B: Baseline> {
    section: String,
    slot: Slot<B::Config>,
    _baseline: PhantomData<fn() -> B>,
}

impl<B: Baseline> BaselineEntry<B> {
    /// `B`, configured by `[baselines.<its name with - as _>]` of the experiment file.
    pub fn new() -> Self {
        Self { section: B::NAME.replace('-', "_"), slot: Slot::Other, _baseline: PhantomData }
    }

    /// A built-in baseline, whose section is a typed field of [`BaselinesConfig`].
    pub(crate) fn builtin(
        section: &'static str,
        get: fn(&BaselinesConfig) -> &B::Config,
        get_mut: fn(&mut BaselinesConfig) -> &mut B::Config,
    ) -> Self {
        Self { section: section.to_string(), slot: Slot::Field { get, get_mut }, _baseline: PhantomData }
    }

    /// Its settings in `baselines` (the defaults when the section is absent).
    pub fn config(&self, baselines: &BaselinesConfig) -> std::result::Result<B::Config, ConfigError> {
        match &self.slot {
            Slot::Field { get, .. } => Ok(get(baselines).clone()),
            Slot::Other => match baselines.other.get(&self.section) {
                None => Ok(B::Config::default()),
                Some(v) => v.clone().try_into().map_err(|e: toml::de::Error| {
                    ConfigError::new(
                        format!("baselines.{}", self.section),
                        e.message().split_whitespace().collect::<Vec<_>>().join(" "),
                    )
                }),
            },
        }
    }

    /// Replace its settings in `baselines` with `config`.
    fn set(&self, baselines: &mut BaselinesConfig, config: B::Config) -> std::result::Result<(), ConfigError> {
        match &self.slot {
            Slot::Field { get_mut, .. } => *get_mut(baselines) = config,
            Slot::Other => {
                let v = toml::Value::try_from(&config)
                    .map_err(|e| ConfigError::new(format!("baselines.{}", self.section), e.to_string()))?;
                baselines.other.insert(self.section.clone(), v);
            }
        }
        Ok(())
    }
}

impl<B: Baseline> Default for BaselineEntry<B> {
    fn default() -> Self {
        Self::new()
    }
}

impl<B: Baseline> ControllerEntry for BaselineEntry<B> {
    fn kind(&self) -> ControllerKind {
        ControllerKind::of::<B>()
    }

    fn summary(&self) -> &'static str {
        B::SUMMARY
    }

    fn section(&self) -> Option<&str> {
        Some(&self.section)
    }

    fn task_space(&self) -> bool {
        B::TASK_SPACE
    }

    fn check(&self, baselines: &BaselinesConfig, reference: &Reference) -> std::result::Result<(), ConfigError> {
        B::check(&self.config(baselines)?, reference).map(|_| ())
    }

    fn derive_feedback(
        &self,
        baselines: &mut BaselinesConfig,
        scale: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> std::result::Result<Vec<String>, ConfigError> {
        let section = &self.section;
        let mut config = self.config(baselines)?;
        let keys = B::derive_feedback(&mut config, scale, given);
        self.set(baselines, config)?;
        Ok(keys.into_iter().map(|k| format!("{section}.{k}")).collect())
    }

    fn section_json(&self, baselines: &BaselinesConfig) -> Option<serde_json::Value> {
        self.config(baselines).ok().and_then(|c| serde_json::to_value(c).ok())
    }

    fn describe_feedback(&self, le: &LoadedExperiment) -> String {
        self.config(&le.exp.baselines).map(|c| B::describe_feedback(&c)).unwrap_or_default()
    }

    fn build(&self, cx: &BuildContext<'_>, setup: &mut Setup) -> Result<Built> {
        build_baseline(
            self.kind(),
            cx,
            setup,
            Box::new(|baselines, reference, model| {
                let settings = B::check(&self.config(baselines)?, reference)?;
                let built = B::build(settings, reference, model)?;
                // The runner and the outputs know a controller by the name it gives.
                if built.name() != B::NAME {
                    let reason = format!(
                        "baseline `{}` names itself `{}`: its `Controller::name` must return `Baseline::NAME`",
                        B::NAME,
                        built.name()
                    );
                    return Err(ConfigError::new(format!("baselines.{}", self.section), reason).into());
                }
                Ok(Box::new(built) as Box<dyn Runnable>)
            }),
        )
    }

    fn build_standalone(
        &self,
        settings: Option<&serde_json::Value>,
        reference: &Reference,
        model: ExactModel<'_>,
    ) -> std::result::Result<Box<dyn Runnable>, CoreError> {
        let config: B::Config =
            crate::controllers::registry::section_settings(settings, &format!("baselines.{}", self.section))?;
        let checked = B::check(&config, reference)?;
        Ok(Box::new(B::build(checked, reference, model)?))
    }
}
