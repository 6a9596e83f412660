//! An experiment as loaded: its config, the folder its paths resolve against, and what the file gives
//! (the rest is derived from the model and the sample period).

use std::path::{Path, PathBuf};

use ilnn_core::{Formulation, GAIN_KEYS, GainOverrides, Gains, NominalG, Reference};
use ilnn_mujoco::MujocoPlantOptions;

use crate::config::file::{ExperimentConfig, PlantBackend};
use crate::config::given::Given;
use crate::config::input_detail::at_path;
use crate::config::table_edits::{apply_override, apply_preset, default_formulation_kind, default_nominal_kind};
use crate::config::toml_keys::toml_error;
use crate::error::{ExperimentError, InputKind, Result, bad_input, input};
use crate::plant::experiment_plant::{ExperimentPlant, PlantSource};

/// A loaded experiment with the folder its relative paths are resolved against.
#[derive(Debug, Clone)]
pub struct LoadedExperiment {
    /// The file.
    pub path: PathBuf,
    /// Its folder.
    pub base: PathBuf,
    /// The content.
    pub exp: ExperimentConfig,
    /// What the file (or `--set`) gives; the rest is derived from the model and the sample period.
    pub given: Given,
    /// Run even when given gains break the sample-rate margin (`--allow-unstable`).
    pub allow_unstable: bool,
    /// A plant of the user's own that replaces the file's `[plant]` ([`crate::Experiment::with_plant`]).
    pub plant_source: Option<PlantSource>,
    /// The MuJoCo model, compiled once for every plant instance of the experiment (shared by its clones).
    #[cfg(feature = "mujoco")]
    pub model_cache: crate::plant::model_cache::ModelCache,
}

impl LoadedExperiment {
    /// Read an experiment file whose relative paths resolve against `base` (a saved `experiment.toml`).
    pub fn read_in(path: &Path, base: &Path) -> Result<Self> {
        let mut le = Self::read_with(path, &[])?;
        le.base = base.to_path_buf();
        Ok(le)
    }

    /// Read an experiment file and apply `key=value` overrides (dotted keys, TOML values; a value that is
    /// not valid TOML is taken as a string).
    pub fn read_with(path: &Path, overrides: &[String]) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| input!(Config; "cannot read experiment file `{}`: {e}", path.display()))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_text(path, &base, &text, overrides)
    }

    /// An experiment from the TOML `text` of a file shown as `path` in messages, whose relative paths
    /// resolve against `base`, with `key=value` overrides.
    pub fn from_text(path: &Path, base: &Path, text: &str, overrides: &[String]) -> Result<Self> {
        let table: toml::Table = toml::from_str(text).map_err(|e| ExperimentError::from(toml_error(path, text, &e)))?;
        if table.contains_key("experiments") && !table.contains_key("plant") {
            return Err(input!(Config;
                "{}: a suite file (`experiments = [...]`), not an experiment; run it with `ilnn suite {} --out <dir>`",
                path.display(),
                path.display()
            ));
        }
        Self::from_table(path, base, Some(text), table, overrides)
    }

    /// An experiment built in code. A key at its default value counts as not given, like a key left out of
    /// a file: the gains, the nominal and the projection band at their defaults are derived from the model
    /// and the sample period. `base` is the folder relative paths resolve against.
    pub fn from_config(config: &ExperimentConfig, base: &Path) -> Result<Self> {
        let mut table =
            toml::Table::try_from(config).map_err(|e| input!("the experiment cannot be written as TOML: {e}"))?;
        let defaults = toml::Table::try_from(ExperimentConfig::new(config.plant.clone(), config.reference.clone()))
            .map_err(|e| input!("the experiment cannot be written as TOML: {e}"))?;
        strip_defaults(&mut table, &defaults, &["controller", "baselines"]);
        Self::from_table(Path::new("(experiment built in code)"), base, None, table, &[])
    }

    /// The experiment of a TOML table (`text`: the file it came from, for line numbers in errors).
    fn from_table(
        path: &Path,
        base: &Path,
        text: Option<&str>,
        mut table: toml::Table,
        overrides: &[String],
    ) -> Result<Self> {
        for o in overrides {
            apply_override(&mut table, o).map_err(|e| input!("--set {o}: {e}"))?;
        }
        let preset = apply_preset(&mut table).map_err(|e| at_path(path, e))?;
        let formulation = default_formulation_kind(&mut table);
        let nominal = default_nominal_kind(&mut table);
        let defaulted = formulation || nominal || preset;
        let exp: ExperimentConfig = match text {
            Some(text) if overrides.is_empty() && !defaulted => {
                toml::from_str(text).map_err(|e| ExperimentError::from(toml_error(path, text, &e)))?
            }
            _ => serde_path_to_error::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
                let with = if overrides.is_empty() { "" } else { " (with --set)" };
                let message = e.inner().message().split_whitespace().collect::<Vec<_>>().join(" ");
                let message = crate::config::plain_terms::plain_terms(&message);
                // An unknown key is reported at its table (or at its table's `kind`): name the key itself.
                let at = e.path().to_string();
                let (key, message) = crate::config::toml_keys::unknown_field(&at, &message)
                    .unwrap_or_else(|| (override_under(&at, overrides), message));
                input!(Config @ key.clone(); "{}{with}: invalid `{key}`: {message}", path.display())
            })?,
        };
        let base = base.to_path_buf();
        let given = Given::of_table(&table)?;
        let mut exp = exp;
        if !given.nominal {
            // MuJoCo plants know their model: the default nominal is the full M⁻¹ at each reference posture
            // q_d(t_k) in joint space; J M⁻¹ at the start posture in task space (whose path is not in joints);
            // for a pose, J M⁻¹ where each network first acts, since the orientation rows J_l(φ)⁻¹ J_ω turn
            // with the frame (docs/task-space.md measures both).
            let pose = exp.task.as_ref().is_some_and(|t| crate::Tracked::of_axes(&t.axes) == crate::Tracked::Pose);
            let along_path = exp.task.is_none() || pose;
            exp.controller.nominal = NominalG::Model {
                scale: 1.0,
                diagonal: false,
                along_path,
                f: ilnn_core::NominalF::Zero,
                from: ilnn_core::NominalFrom::Auto,
            };
        }
        Ok(Self {
            path: path.to_path_buf(),
            base,
            exp,
            given,
            allow_unstable: false,
            plant_source: None,
            #[cfg(feature = "mujoco")]
            model_cache: crate::plant::model_cache::ModelCache::default(),
        })
    }

    /// Set the ILNN gains `gains` gives (`Some`) into the config and count them as given
    /// ([`crate::Experiment::with_given_gains`]).
    pub fn pin_gains(&mut self, gains: &GainOverrides) -> Result<()> {
        let cfg = &mut self.exp.controller;
        let composite = matches!(cfg.formulation, Formulation::Composite { .. });
        let feedback = [(GAIN_KEYS.lambda, &gains.lambda), (GAIN_KEYS.kp, &gains.kp), (GAIN_KEYS.kd, &gains.kd)];
        for (key, v) in feedback {
            if v.is_some() && !composite {
                return Err(input!(
                    Config @ key;
                    "`{key}` is a gain of the composite formulation; set `controller.formulation.kind = \"composite\"` \
                     to give it"
                ));
            }
        }
        if let Some(current) = Gains::of_config(cfg) {
            current.zip(gains.clone()).map(|_, (now, new)| new.unwrap_or(now)).write_into(cfg);
        } else {
            cfg.gamma = gains.gamma.clone().unwrap_or_else(|| cfg.gamma.clone());
            cfg.gamma_f = gains.gamma_f.clone().unwrap_or_else(|| cfg.gamma_f.clone());
        }
        self.given.gains = self.given.gains.clone().zip(gains.clone()).map(|_, (was, new)| new.or(was));
        Ok(())
    }

    /// What the experiment tracks: a site's position (or pose) when it has a `[task]`, else the joints.
    pub fn tracked(&self) -> crate::Tracked {
        match &self.exp.task {
            None => crate::Tracked::Joints,
            Some(t) => crate::Tracked::of_axes(&t.axes),
        }
    }

    /// The model path resolved against the experiment's folder.
    pub fn model_path(&self) -> PathBuf {
        self.base.join(&self.exp.plant.model)
    }

    /// Plant options, with `[plant] packages` folders resolved against the experiment's folder.
    pub fn plant_options(&self) -> MujocoPlantOptions {
        let mut options = self.exp.plant.options.clone();
        for dir in options.packages.values_mut() {
            *dir = self.base.join(&*dir);
        }
        options.task = self.exp.task.as_ref().map(|t| ilnn_mujoco::TaskSpace {
            site: t.site.clone(),
            body: t.body.clone(),
            offset: t.offset,
            axes: t.axes.clone(),
            // The orientation coordinates are rotation vectors from the frame's initial orientation.
            origin: self.exp.initial.as_ref().map(|i| i.q.clone()),
        });
        options
    }

    /// What loading the plant leaves out that the user should know of: a URDF's geometry dropped by
    /// `[plant] meshes = "none"`.
    pub fn plant_warnings(&self) -> Vec<String> {
        if ilnn_mujoco::is_urdf(Path::new(&self.exp.plant.model))
            && self.exp.plant.options.meshes == ilnn_mujoco::MeshSelect::None
        {
            vec![format!(
                "`[plant] meshes = \"none\"` drops every visual and collision geometry of `{}`: nothing collides and \
                 nothing is drawn; the dynamics come from its `<inertial>`s",
                self.exp.plant.model
            )]
        } else {
            vec![]
        }
    }

    /// A new instance of the plant: the user's own ([`crate::Experiment::with_plant`]), else the file's
    /// `[plant]` on its backend.
    pub fn plant(&self) -> Result<Box<dyn ExperimentPlant>> {
        if let Some(source) = &self.plant_source {
            return (source.make)()
                .map_err(|e| input!(Model; "{}: the plant `{}`: {e}", self.path.display(), source.name));
        }
        match self.exp.plant.backend {
            PlantBackend::Analytic => Ok(Box::new(self.analytic_plant()?)),
            PlantBackend::Mujoco => self.mujoco_plant(),
            PlantBackend::External => Err(input!(
                Config @ "plant.backend";
                "{}: `[plant] backend = \"external\"` runs the plant given in code: give it with \
                 `Experiment::with_plant`",
                self.path.display()
            )),
        }
    }

    /// The MuJoCo plant of `[plant]`.
    #[cfg(feature = "mujoco")]
    fn mujoco_plant(&self) -> Result<Box<dyn ExperimentPlant>> {
        let opts = self.plant_options();
        let plant = self
            .model_cache
            .model(&self.model_path(), &opts)
            .and_then(|model| ilnn_mujoco::MujocoPlant::from_model(model, &opts));
        match plant {
            Ok(p) => Ok(Box::new(p)),
            Err(e) => {
                let message = match e.key() {
                    // `Invalid` names its key in its own message.
                    Some(key) if !matches!(e, ilnn_mujoco::MujocoError::Invalid { .. }) => {
                        format!("{}: invalid `{key}`: {e}", self.path.display())
                    }
                    _ => format!("{}: {e}", self.path.display()),
                };
                let kind = if e.key().is_some() { InputKind::Config } else { InputKind::Model };
                let mut err = crate::error::InputError::new(kind, message).in_file(&self.path);
                err.key = e.key().map(str::to_string);
                Err(err.into())
            }
        }
    }

    /// Without the `mujoco` feature, the MuJoCo backend is not built.
    #[cfg(not(feature = "mujoco"))]
    fn mujoco_plant(&self) -> Result<Box<dyn ExperimentPlant>> {
        Err(input!(
            Config @ "plant.backend";
            "{}: `[plant] backend = \"mujoco\"` (the default) needs ilnn-experiment's `mujoco` feature; build with it, \
             or use `backend = \"analytic\"`",
            self.path.display()
        ))
    }

    /// The analytic two-link arm of `[plant.analytic]`, its sample period `plant.control_period` when given.
    /// The MuJoCo plant's other keys do not apply to it and are refused, each by name.
    fn analytic_plant(&self) -> Result<ilnn_core::TwoLinkArm> {
        let file = self.path.display();
        let mut params = self.exp.plant.analytic.clone().unwrap_or_default();
        let opts = &self.exp.plant.options;
        if let Some(t) = opts.control_period {
            params.sample_period = t;
        }
        if let Some(joints) = &opts.joints
            && joints.iter().map(String::as_str).ne(["shoulder", "elbow"])
        {
            let message = format!(
                "{file}: invalid `plant.joints`: the analytic arm's joints are [\"shoulder\", \"elbow\"]; leave it out"
            );
            return Err(bad_input(InputKind::Config, &self.path, Some("plant.joints"), message));
        }
        if self.exp.task.is_some() {
            return Err(
                input!(Config @ "plant.backend"; "{file}: task space (`[task]`) needs `[plant] backend = \"mujoco\"` (a site to track)"),
            );
        }
        let given = toml::Table::try_from(opts).unwrap_or_default();
        let default = toml::Table::try_from(MujocoPlantOptions::default()).unwrap_or_default();
        let other = given
            .iter()
            .find(|(k, v)| !matches!(k.as_str(), "joints" | "control_period") && default.get(*k) != Some(*v));
        if let Some((key, _)) = other {
            let message = format!(
                "{file}: invalid `plant.{key}`: it applies to MuJoCo plants; the analytic arm takes its parameters \
                 from `[plant.analytic]` (p, gravity, viscous, coulomb, substeps)"
            );
            return Err(bad_input(InputKind::Config, &self.path, Some(&format!("plant.{key}")), message));
        }
        ilnn_core::TwoLinkArm::new(params).map_err(|e| {
            let key = format!("plant.analytic{}", e.key.strip_prefix("plant").unwrap_or(""));
            let message = format!("{file}: invalid `{key}`: {}", e.reason);
            bad_input(InputKind::Config, &self.path, Some(&key), message)
        })
    }

    /// Check the top-level values.
    pub fn validate_top(&self) -> Result<()> {
        let opts = ilnn_core::ExperimentOptions {
            trials: self.exp.trials,
            divergence_limit: self.exp.divergence_limit,
            traces: self.exp.output.traces,
            scenario: self.exp.scenario.clone(),
            keep_trials: true,
            stop: None,
        };
        opts.validate().map_err(|e| at_path(&self.path, e))?;
        if let Some(s) = &self.exp.segmental {
            s.validate().map_err(|e| at_path(&self.path, e))?;
        }
        self.exp.safeguard.check().map_err(|e| at_path(&self.path, ilnn_core::CoreError::Config(e)))?;
        self.check_packages()
    }

    /// Every `[plant] packages` folder exists: a folder that does not would be passed over for another copy
    /// of the package that the URDF's ancestors may hold.
    fn check_packages(&self) -> Result<()> {
        for (name, dir) in &self.exp.plant.options.packages {
            let full = self.base.join(dir);
            if !full.is_dir() {
                let key = format!("plant.packages.{name}");
                return Err(input!(
                    Config @ key.clone();
                    "{}: invalid `{key}`: the folder `{}` does not exist ({}); give the folder of the ROS package \
                     `{name}` (the one holding its package.xml), relative to the experiment file",
                    self.path.display(),
                    dir.display(),
                    full.display()
                ));
            }
        }
        Ok(())
    }

    /// The initial state of every trial: `[initial]` or `x_d(0)`.
    pub fn initial_state(&self, reference: &Reference) -> Result<Vec<f64>> {
        let dof = reference.tracked;
        let layout = ilnn_core::StateLayout::joint_space(dof);
        let mut x0 = vec![0.0; layout.state_dim()];
        reference.state_at(0, &mut x0);
        if let Some(init) = &self.exp.initial {
            let qd = if init.qd.is_empty() { vec![0.0; dof] } else { init.qd.clone() };
            let q = if init.q.is_empty() { layout.joint_positions(&x0).to_vec() } else { init.q.clone() };
            if q.len() != dof || qd.len() != dof || q.iter().chain(&qd).any(|v| !v.is_finite()) {
                return Err(input!(
                    Config @ "initial";
                    "{}: invalid `initial`: q and qd need {dof} finite values each (one per controlled joint)",
                    self.path.display()
                ));
            }
            layout.joint_positions_mut(&mut x0).copy_from_slice(&q);
            layout.joint_rates_mut(&mut x0).copy_from_slice(&qd);
        }
        Ok(x0)
    }

    /// Build the reference at the plant's sample period, checking its joint count.
    pub fn reference(&self, period: f64, dof: usize) -> Result<Reference> {
        self.exp
            .reference
            .check_coordinates("reference", dof, self.coordinate_name())
            .map_err(|e| at_path(&self.path, e))?;
        let r = self.exp.reference.build(period, &self.base).map_err(|e| at_path(&self.path, e))?;
        if r.tracked != dof {
            return Err(input!(
                Config @ "reference";
                "{}: invalid `reference`: it describes {} joints, the plant controls {dof}",
                self.path.display(),
                r.tracked
            ));
        }
        Ok(r)
    }
}

/// The one `--set` key under `key` (`reference.duration` for `reference`), where serde reports a bad value at
/// its table (an internally tagged table such as `[reference]` loses the field's path); else `key`.
fn override_under(key: &str, overrides: &[String]) -> String {
    let prefix = format!("{key}.");
    let mut under =
        overrides.iter().filter_map(|o| o.split_once('=')).map(|(k, _)| k.trim()).filter(|k| k.starts_with(&prefix));
    match (under.next(), under.next()) {
        (Some(one), None) => one.to_string(),
        _ => key.to_string(),
    }
}

impl LoadedExperiment {
    /// What one value of the reference's per-coordinate fields is of: `"joint"`, or `"task axis"` in task
    /// space.
    pub fn coordinate_name(&self) -> &'static str {
        if self.exp.task.is_some() { "task axis" } else { "joint" }
    }
}

/// Remove from `table`'s `sections` every key whose value equals `defaults`' (recursively), so that a config
/// built in code gives only what differs from the defaults.
fn strip_defaults(table: &mut toml::Table, defaults: &toml::Table, sections: &[&str]) {
    fn strip(t: &mut toml::Table, d: &toml::Table) {
        let keys: Vec<String> = t.keys().cloned().collect();
        for k in keys {
            match (t.get_mut(&k), d.get(&k)) {
                // The tag of a tagged table (`kind = ...`) stays: the table's other keys need it.
                (Some(v), Some(dv)) if v == dv && k != "kind" => {
                    t.remove(&k);
                }
                (Some(toml::Value::Table(sub)), Some(toml::Value::Table(dsub))) => {
                    strip(sub, dsub);
                }
                _ => {}
            }
        }
    }
    for s in sections {
        if let (Some(toml::Value::Table(t)), Some(toml::Value::Table(d))) = (table.get_mut(*s), defaults.get(*s)) {
            strip(t, d);
        }
    }
}
