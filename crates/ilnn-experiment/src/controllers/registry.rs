//! The controllers an experiment can run: a [`Registry`] of [`ControllerEntry`] values, the ILNN and every
//! baseline one entry each. Everything that lists controllers (the CLI's defaults and help, `compare`,
//! `validate`, `bench`, the conformance tests) iterates it, and a user's crate adds its own with
//! [`Registry::with`] (or [`crate::Experiment::with_controller`]).
//!
//! A built-in baseline is its file in `ilnn_baselines` (`joint`, `task` or `lifted`) plus one line in the list of
//! `baselines_config.rs`, which declares its typed `[baselines.<section>]` and its entry. A baseline of
//! another crate is any [`ilnn_core::Baseline`] wrapped in [`crate::BaselineEntry::new`]; its section is
//! read from the file's `[baselines.<section>]` when it is registered.

use std::fmt;
use std::sync::Arc;

use ilnn_core::{ConfigError, CoreError, ExactModel, FeedbackScale, GainChoice, Reference};

use crate::config::baselines_config::BaselinesConfig;
use crate::config::loaded::LoadedExperiment;
use crate::controllers::built::Built;
use crate::controllers::runnable::Runnable;
use crate::error::Result;
use crate::kind::ControllerKind;
use crate::setup::experiment_setup::Setup;
use crate::setup::report::SetupReport;

/// What a controller's build is given: the experiment, the registry it is built from (a baseline's
/// derived feedback covers the sections of all its baselines, as `experiment.toml` records them), and the
/// ILNN's gain choice for the experiment ([`crate::plumbing::ilnn_gain_choice`]), which a baseline's feedback
/// follows (the ILNN makes its own).
pub struct BuildContext<'a> {
    /// The experiment.
    pub le: &'a LoadedExperiment,
    /// The controllers it can run.
    pub registry: &'a Registry,
    /// The ILNN's gain choice, when one was made.
    pub ilnn_gains: Option<&'a GainChoice>,
}

/// One controller of a [`Registry`]: its name, its config section, the check of that section, the
/// feedback gains derived for it, and its build for an experiment.
pub trait ControllerEntry: Send + Sync {
    /// Its kind (its name).
    fn kind(&self) -> ControllerKind;
    /// One line on what it is, for help texts.
    fn summary(&self) -> &'static str;
    /// Its section of `[baselines]` (`None` for the ILNN, whose section is `[controller]`).
    fn section(&self) -> Option<&str>;
    /// Whether it tracks task-space coordinates (`[task]`); a controller that does not tracks joints only.
    fn task_space(&self) -> bool {
        false
    }
    /// Check its section of `baselines` for `reference`; the error names the key. The ILNN's settings are
    /// checked with the plant ([`crate::plumbing::ilnn_settings`]), so its entry finds nothing here.
    fn check(&self, baselines: &BaselinesConfig, reference: &Reference) -> std::result::Result<(), ConfigError>;
    /// Set the feedback gains of its section that are not `given` (a key of the section, as `kp`) from
    /// `scale`; returns the dotted keys set (as `pd.kp`).
    fn derive_feedback(
        &self,
        baselines: &mut BaselinesConfig,
        scale: &FeedbackScale,
        given: &dyn Fn(&str) -> bool,
    ) -> std::result::Result<Vec<String>, ConfigError>;
    /// Its section as JSON (`None` for the ILNN).
    fn section_json(&self, baselines: &BaselinesConfig) -> Option<serde_json::Value>;
    /// Its feedback gains as `key=[values] (units)` as the experiment runs it, for comparison tables.
    fn describe_feedback(&self, le: &LoadedExperiment) -> String;
    /// Build it for the experiment set up in `setup`, with what it derived.
    fn build(&self, cx: &BuildContext<'_>, setup: &mut Setup) -> Result<Built>;
    /// Its warnings about the set-up, given the build's `report` (by default the plant's).
    fn warnings(&self, le: &LoadedExperiment, _report: &SetupReport) -> Vec<String> {
        le.plant_warnings()
    }
    /// Build it outside an experiment, for `reference` (joint space, as many inputs as tracked joints), from
    /// `settings` (its section as JSON, as `[baselines.<section>]` or `[controller]` would give it; `None`:
    /// every default), with `model` the plant's exact model: for a loop of the user's own (the Python
    /// package's `ilnn.Controller`), benchmarks and the conformance tests of every entry. Nothing is derived
    /// from a plant here: the settings are used as given.
    fn build_standalone(
        &self,
        settings: Option<&serde_json::Value>,
        reference: &Reference,
        model: ExactModel<'_>,
    ) -> std::result::Result<Box<dyn Runnable>, CoreError>;
    /// [`ControllerEntry::build_standalone`] from every default.
    fn build_default(
        &self,
        reference: &Reference,
        model: ExactModel<'_>,
    ) -> std::result::Result<Box<dyn Runnable>, CoreError> {
        self.build_standalone(None, reference, model)
    }
}

/// `settings` (a controller's section as JSON, `None` for the defaults) as its config type; a bad key or
/// value is a config error of `section`'s key.
pub(crate) fn section_settings<T: serde::de::DeserializeOwned + Default>(
    settings: Option<&serde_json::Value>,
    section: &str,
) -> std::result::Result<T, CoreError> {
    let Some(v) = settings else { return Ok(T::default()) };
    serde_path_to_error::deserialize(v.clone()).map_err(|e| {
        let path = e.path().to_string();
        let key = if path == "." { section.to_string() } else { format!("{section}.{path}") };
        CoreError::Config(ConfigError::new(key, e.inner().to_string()))
    })
}

/// The controllers an experiment can run, in the default order of a comparison: a cheap value to clone.
#[derive(Clone)]
pub struct Registry {
    entries: Vec<Arc<dyn ControllerEntry>>,
}

impl fmt::Debug for Registry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.kinds().map(ControllerKind::name)).finish()
    }
}

impl Registry {
    /// A registry of `entries`, in order.
    pub(crate) fn from_entries(entries: Vec<Arc<dyn ControllerEntry>>) -> Self {
        Self { entries }
    }

    /// This registry with `entry` added after the others; refused when its name or section is taken.
    ///
    /// ```
    /// use ilnn_experiment::{BaselineEntry, Registry};
    /// let err = Registry::builtin().with(BaselineEntry::<ilnn_experiment::baselines::Pd>::new()).unwrap_err();
    /// assert!(err.to_string().contains("`pd` is registered already"));
    /// ```
    pub fn with(mut self, entry: impl ControllerEntry + 'static) -> Result<Self> {
        let kind = entry.kind();
        if let Some(taken) =
            self.entries.iter().find(|e| e.kind() == kind || (e.section().is_some() && e.section() == entry.section()))
        {
            return Err(crate::error::input!(
                "controller `{kind}` cannot be registered: `{}` is registered already (with section {})",
                taken.kind(),
                taken.section().map_or("[controller]".to_string(), |s| format!("[baselines.{s}]"))
            ));
        }
        self.entries.push(Arc::new(entry));
        Ok(self)
    }

    /// Every controller's kind, in order.
    pub fn kinds(&self) -> impl Iterator<Item = ControllerKind> + '_ {
        self.entries.iter().map(|e| e.kind())
    }

    /// Every entry, in order.
    pub fn entries(&self) -> impl Iterator<Item = &dyn ControllerEntry> + '_ {
        self.entries.iter().map(|e| e.as_ref())
    }

    /// The entry of `kind`.
    pub fn get(&self, kind: ControllerKind) -> Option<&dyn ControllerEntry> {
        self.entries().find(|e| e.kind() == kind)
    }

    /// The names of every controller, comma-separated (for messages and help).
    pub fn names(&self) -> String {
        self.kinds().map(ControllerKind::name).collect::<Vec<_>>().join(", ")
    }

    /// A controller by its name, or by its section's name (`pd-ilc` or `pd_ilc`).
    ///
    /// ```
    /// use ilnn_experiment::{ControllerKind, Registry};
    /// let r = Registry::builtin();
    /// assert_eq!(r.parse("pd-ilc"), Ok(ControllerKind::PD_ILC));
    /// assert_eq!(r.parse("pd_ilc"), Ok(ControllerKind::PD_ILC));
    /// assert!(r.parse("pid").unwrap_err().contains("choose from ilnn, rbf, pd, pd-ilc, ct, osc, task-pd, noilc, gradient-ilc, inversion-ilc, model-free-ilc"));
    /// ```
    pub fn parse(&self, name: &str) -> std::result::Result<ControllerKind, String> {
        let name = name.trim();
        self.entries()
            .find(|e| e.kind().name() == name || e.section() == Some(name))
            .map(|e| e.kind())
            .ok_or_else(|| format!("unknown controller `{name}`; choose from {}", self.names()))
    }

    /// Check every entry's section of `baselines` for `reference`: every problem, each naming its key. (A
    /// section no entry owns is [`Registry::unknown_sections`].)
    pub fn problems(&self, baselines: &BaselinesConfig, reference: &Reference) -> Vec<ConfigError> {
        self.entries().filter_map(|e| e.check(baselines, reference).err()).collect()
    }

    /// The sections of `baselines` that no entry owns (a misspelt or unregistered baseline), refused by
    /// every build and by `validate`, before anything runs.
    pub fn unknown_sections(&self, baselines: &BaselinesConfig) -> Vec<ConfigError> {
        let sections: Vec<&str> = self.entries().filter_map(|e| e.section()).collect();
        baselines
            .other
            .keys()
            .filter(|s| !sections.contains(&s.as_str()))
            .map(|s| {
                ConfigError::new(
                    format!("baselines.{s}"),
                    format!(
                        "no registered controller has this section; the baselines' sections are {} (a controller \
                         of your own is registered with `Experiment::with_controller`)",
                        sections.join(", ")
                    ),
                )
            })
            .collect()
    }

    /// Set every feedback gain the experiment does not give (`given.baselines`) from `scale`; the dotted keys
    /// set (as `pd.kp`).
    pub fn derive_feedback(
        &self,
        baselines: &mut BaselinesConfig,
        scale: &FeedbackScale,
        given: &crate::config::given::Given,
    ) -> std::result::Result<Vec<String>, ConfigError> {
        let mut set = Vec::new();
        for e in self.entries() {
            let section = e.section().unwrap_or_default().to_string();
            set.extend(e.derive_feedback(baselines, scale, &|k| given.baseline(&section, k))?);
        }
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_sections_match_the_config() {
        let r = Registry::builtin();
        assert_eq!(
            r.names(),
            "ilnn, rbf, pd, pd-ilc, ct, osc, task-pd, noilc, gradient-ilc, inversion-ilc, model-free-ilc"
        );
        let v = serde_json::to_value(BaselinesConfig::default()).unwrap();
        for e in r.entries() {
            assert_eq!(r.parse(e.kind().name()), Ok(e.kind()));
            if let Some(section) = e.section() {
                assert!(v.get(section).is_some(), "{section} is a field of BaselinesConfig");
                assert_eq!(section, e.kind().name().replace('-', "_"));
                assert_eq!(e.section_json(&BaselinesConfig::default()).as_ref(), v.get(section));
            }
        }
    }

    #[test]
    fn a_section_nobody_owns_is_a_problem_naming_it() {
        let cfg: BaselinesConfig = toml::from_str("[pid]\nkp = [1.0]\n[pd]\nkp = [2.0]").unwrap();
        assert_eq!(cfg.pd.kp, vec![2.0]);
        let r = Reference { period: 0.01, tracked: 1, q: vec![0.0; 3], qd: vec![0.0; 3] };
        assert!(Registry::builtin().problems(&cfg, &r).is_empty());
        let problems = Registry::builtin().unknown_sections(&cfg);
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert_eq!(problems[0].key, "baselines.pid");
    }
}
