//! The controllers, stepped by the user's own loop: `ctl.begin_trial(i)`, `u = ctl.control(k, x)` for every
//! sample, `ctl.end_trial(k_end, x_end)`; `ctl.state()` gives the learned state as plain data.

use ilnn_baselines::ComputedTorque as CoreCt;
use ilnn_baselines::{ComputedTorqueConfig, Pd as CorePd, PdConfig, PdIlc as CorePdIlc, PdIlcConfig, Rbf, RbfConfig};
use ilnn_core::{Baseline, Controller, Ilnn as CoreIlnn, IlnnConfig, IlnnState, Learner, Reference};
use ilnn_mujoco::{ModelSource, MujocoPlant, MujocoPlantOptions};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyFloatingPointError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{
    core_error, experiment_error, from_json, matrix, plain, value_error, values, vector, with_keywords,
};
use crate::experiment::Experiment;
use crate::held::{PyLearned, Recipe, Registered, Shared, Sizes, obj, opt};
use crate::stepped::stepped;
use ilnn_experiment::{BuiltController, ControllerKind, Registry};

/// A reference from `q_des` and `qd_des` arrays of shape `(N + 1, joints)` at `period` s.
fn reference(q_des: &Bound<'_, PyAny>, qd_des: &Bound<'_, PyAny>, period: f64) -> PyResult<Reference> {
    let (rows, dof, q) = matrix(q_des, "q_des")?;
    let (rows2, dof2, qd) = matrix(qd_des, "qd_des")?;
    if (rows, dof) != (rows2, dof2) {
        return Err(PyValueError::new_err(format!(
            "`q_des` has shape ({rows}, {dof}) and `qd_des` ({rows2}, {dof2}); they must match"
        )));
    }
    let r = Reference { period, tracked: dof, q, qd };
    r.validate().map_err(|e| {
        let why = match e {
            ilnn_core::CoreError::Reference(why) => why,
            e => e.to_string(),
        };
        PyValueError::new_err(format!("invalid reference: {why}"))
    })?;
    Ok(r)
}

/// `x` when every value is finite; `FloatingPointError` naming the first that is not, before the controller
/// sees it (so nothing learned changes).
fn finite<'a>(x: &'a [f64], name: &str) -> PyResult<&'a [f64]> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(x),
        Some(i) => Err(PyFloatingPointError::new_err(format!(
            "`{name}[{i}]` is {}: a state must be finite (the controller was not stepped and learned nothing)",
            x[i]
        ))),
    }
}

/// `v` as an index: `ValueError` naming the argument `name` (`what`: "a sample") when it is negative.
fn index(v: i64, name: &str, what: &str) -> PyResult<usize> {
    usize::try_from(v)
        .map_err(|_| PyValueError::new_err(format!("`{name}` = {v} is negative: {what} index counts from 0")))
}

/// `out` borrowed for writing: `ValueError` when it is read-only.
fn writable<'py>(o: &Bound<'py, PyArray1<f64>>) -> PyResult<numpy::PyReadwriteArray1<'py, f64>> {
    o.try_readwrite().map_err(|e| {
        PyValueError::new_err(format!("`out` cannot be written ({e}): pass a writable float64 array, or no `out`"))
    })
}

/// The MuJoCo model `path` (MJCF or URDF) with its controlled joints `joints` (default every motor's), as the
/// exact model of a model-based controller.
fn exact_model(path: &std::path::Path, joints: Option<Vec<String>>) -> Result<MujocoPlant, ilnn_mujoco::MujocoError> {
    MujocoPlant::load(&ModelSource::Path(path.to_path_buf()), &MujocoPlantOptions { joints, ..Default::default() })
}

fn runtime_error(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Controller `kind` built for `exp` exactly as `ilnn run --controller <kind>` builds it, the GIL released
/// meanwhile (a gain search takes a while on a large arm).
fn built_for(py: Python<'_>, exp: &Experiment, kind: ControllerKind) -> PyResult<BuiltController> {
    let rust = exp.rust();
    py.detach(|| rust.build_controller(kind)).map_err(experiment_error)
}

/// `(q_des, qd_des)` of `r` as `(N + 1, joints)` float64 arrays.
fn reference_arrays<'py>(py: Python<'py>, r: &Reference) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let make = |v: &[f64]| -> PyResult<Bound<'py, PyAny>> {
        Ok(PyArray1::from_slice(py, v).reshape([v.len() / r.tracked, r.tracked])?.into_any())
    };
    Ok((make(&r.q)?, make(&r.qd)?))
}

/// A baseline's settings as it runs for an experiment, as a dict (`None`: every default).
fn settings_dict<'py>(py: Python<'py>, built: &BuiltController) -> PyResult<Option<Bound<'py, PyAny>>> {
    built.settings.as_ref().map(|s| Ok(from_json(py, &s.to_string())?.into_bound(py))).transpose()
}

/// The `Experiment` argument of a `from_experiment`: the object itself, or one loaded from a file path.
fn experiment_of<'py>(
    py: Python<'py>,
    experiment: &Bound<'py, PyAny>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, Experiment>> {
    if let Ok(exp) = experiment.cast::<Experiment>() {
        if overrides.is_some() {
            return Err(PyValueError::new_err(
                "`overrides` go with an experiment file's path; an `Experiment` already has its own",
            ));
        }
        return Ok(exp.clone());
    }
    let path: std::path::PathBuf = experiment
        .extract()
        .map_err(|_| PyTypeError::new_err("`experiment` is an `ilnn.Experiment` or the path of an experiment file"))?;
    Bound::new(py, Experiment::from_toml(py, path, overrides, false)?)
}

/// The ILNN controller.
#[doc = include_str!(concat!(env!("OUT_DIR"), "/settings_controller.txt"))]
#[pyclass(module = "ilnn")]
pub struct Ilnn {
    inner: Shared<CoreIlnn>,
    u: Vec<f64>,
    sizes: Sizes,
    reference: Reference,
    x0: Vec<f64>,
    recipe: Recipe,
    /// `q_des`, `qd_des` as numpy arrays, made on first access.
    arrays: std::sync::OnceLock<ReferenceArrays>,
}

/// The reference as two read-only numpy arrays `(q_des, qd_des)`.
type ReferenceArrays = (Py<numpy::PyArray2<f64>>, Py<numpy::PyArray2<f64>>);

impl Ilnn {
    /// `(q_des, qd_des)`, made on the first access and kept.
    fn reference_arrays(&self, py: Python<'_>) -> PyResult<&ReferenceArrays> {
        if let Some(a) = self.arrays.get() {
            return Ok(a);
        }
        let r = &self.reference;
        let make = |v: &[f64]| -> PyResult<Py<numpy::PyArray2<f64>>> {
            let a = PyArray1::from_slice(py, v).reshape([v.len() / r.tracked, r.tracked])?;
            a.getattr("flags")?.setattr("writeable", false)?;
            Ok(a.unbind())
        };
        let made = (make(&r.q)?, make(&r.qd)?);
        // Another thread may have made them first: either pair is the same data.
        Ok(self.arrays.get_or_init(|| made))
    }

    fn wrap(inner: CoreIlnn, reference: Reference, inputs: usize, x0: Vec<f64>, recipe: Recipe) -> Self {
        Self {
            recipe,
            arrays: std::sync::OnceLock::new(),
            inner: Shared::new(inner),
            u: vec![0.0; inputs],
            sizes: Sizes::of(&reference, inputs),
            reference,
            x0,
        }
    }
}

#[pymethods]
impl Ilnn {
    /// An ILNN from `settings` (the `[controller]` table as a dict; `None`: every default) for the reference
    /// `q_des`, `qd_des` (float64, shape `(N + 1, joints)`) at `period` s, with `inputs` inputs (default: one
    /// per joint).
    #[new]
    #[pyo3(signature = (settings, q_des, qd_des, period, inputs = None, **keywords))]
    fn new(
        py: Python<'_>,
        settings: Option<&Bound<'_, PyAny>>,
        q_des: &Bound<'_, PyAny>,
        qd_des: &Bound<'_, PyAny>,
        period: f64,
        inputs: Option<usize>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let settings = with_keywords(py, settings, keywords)?;
        let settings = settings.as_ref();
        let r = reference(q_des, qd_des, period)?;
        let cfg: IlnnConfig = crate::convert::settings(py, settings, "controller")?;
        let m = inputs.unwrap_or(r.tracked);
        let s = cfg.validate(r.tracked, m).map_err(core_error)?;
        s.check_against(&r, 2 * r.tracked).map_err(core_error)?;
        let inner = CoreIlnn::new(s, &r).map_err(core_error)?;
        let mut x0 = vec![0.0; 2 * r.tracked];
        r.state_at(0, &mut x0);
        let args = vec![opt(py, settings), q_des.clone(), qd_des.clone(), obj(py, period)?];
        let recipe = Recipe::of(py, py.get_type::<Self>().into_any(), args, &[("inputs", obj(py, inputs)?)])?;
        Ok(Self::wrap(inner, r, m, x0, recipe))
    }

    /// The ILNN exactly as `ilnn run` builds it for `experiment` (an `ilnn.Experiment`, or an experiment
    /// file's path with `overrides` as `--set` gives them, `{"controller.gamma": [100.0]}`): the gains chosen
    /// from the model and the sample period, the nominal from the model along the reference, the projection
    /// band around it. It pickles with the experiment's content (never a path to read again). Joint space
    /// only.
    #[staticmethod]
    #[pyo3(signature = (experiment, overrides = None))]
    fn from_experiment(
        py: Python<'_>,
        experiment: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let exp = experiment_of(py, experiment, overrides)?;
        let factory = py.get_type::<Self>().getattr("from_experiment")?;
        let recipe = Recipe::of(py, factory, vec![exp.clone().into_any()], &[])?;
        let le = exp.borrow().rust().loaded().clone();
        if le.exp.task.is_some() {
            return Err(PyValueError::new_err("from_experiment drives joint-space experiments; this one has [task]"));
        }
        // The gain search takes a while on a large arm: other Python threads run meanwhile.
        let (inner, setup) = py
            .detach(move || {
                let mut setup = ilnn_experiment::plumbing::setup(&le)?;
                let (inner, _) = ilnn_experiment::plumbing::build_ilnn(&le, &mut setup)?;
                Ok::<_, ilnn_experiment::ExperimentError>((inner, setup))
            })
            .map_err(experiment_error)?;
        let m = setup.plant.input_dim();
        Ok(Self::wrap(inner, setup.reference, m, setup.x0, recipe))
    }

    /// An ILNN from `settings` and the reference, continuing from a learned `state` (as `state()` gave it).
    #[staticmethod]
    #[pyo3(signature = (settings, q_des, qd_des, period, state, inputs = None))]
    fn from_state(
        py: Python<'_>,
        settings: Option<&Bound<'_, PyAny>>,
        q_des: &Bound<'_, PyAny>,
        qd_des: &Bound<'_, PyAny>,
        period: f64,
        state: &Bound<'_, PyAny>,
        inputs: Option<usize>,
    ) -> PyResult<Self> {
        let mut c = Self::new(py, settings, q_des, qd_des, period, inputs, None)?;
        let st: IlnnState = plain(py, state, "state")?;
        c.inner.get().restore_state(st).map_err(value_error)?;
        Ok(c)
    }

    /// The desired positions `q_des`, shape `(N + 1, joints)`: one read-only array, the same object at every
    /// access (made once).
    #[getter]
    fn q_des<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        Ok(self.reference_arrays(py)?.0.bind(py).clone())
    }

    /// The desired velocities `qd_des`, shape `(N + 1, joints)`: read-only, made once.
    #[getter]
    fn qd_des<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        Ok(self.reference_arrays(py)?.1.bind(py).clone())
    }

    /// The initial state of every trial `x0 = [q, qd]`.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.x0)
    }
}

stepped!(Ilnn, CoreIlnn);

/// A baseline class: `Class(settings, q_des, qd_des, period)`.
macro_rules! baseline_class {
    ($class:ident, $inner:ty, $config:ty, $section:literal, $kind:expr, $doc:literal, $settings:literal) => {
        #[doc = $doc]
        #[doc = include_str!(concat!(env!("OUT_DIR"), "/", $settings))]
        #[pyclass(module = "ilnn")]
        pub struct $class {
            recipe: Recipe,
            inner: Shared<$inner>,
            u: Vec<f64>,
            sizes: Sizes,
        }

        #[pymethods]
        impl $class {
            /// Built from `settings` (the experiment file's section as a dict; `None`: every default) for the
            /// reference `q_des`, `qd_des` (float64, shape `(N + 1, joints)`) at `period` s.
            #[new]
            #[pyo3(signature = (settings, q_des, qd_des, period, **keywords))]
            fn new(
                py: Python<'_>,
                settings: Option<&Bound<'_, PyAny>>,
                q_des: &Bound<'_, PyAny>,
                qd_des: &Bound<'_, PyAny>,
                period: f64,
                keywords: Option<&Bound<'_, PyDict>>,
            ) -> PyResult<Self> {
                let settings = with_keywords(py, settings, keywords)?;
                let settings = settings.as_ref();
                let r = reference(q_des, qd_des, period)?;
                let cfg: $config = crate::convert::settings(py, settings, $section)?;
                let checked = <$inner as Baseline>::check(&cfg, &r).map_err(|e| core_error(e.into()))?;
                let inner = <$inner as Baseline>::build(checked, &r, &mut || {
                    Err(ilnn_core::CoreError::State("this baseline needs no model".into()))
                })
                .map_err(core_error)?;
                let args = vec![opt(py, settings), q_des.clone(), qd_des.clone(), obj(py, period)?];
                Ok(Self {
                    recipe: Recipe::of(py, py.get_type::<Self>().into_any(), args, &[])?,
                    inner: Shared::new(inner),
                    u: vec![0.0; r.tracked],
                    sizes: Sizes::of(&r, r.tracked),
                })
            }

            /// Built exactly as `ilnn run --controller <name>` builds it for `experiment` (an
            /// `ilnn.Experiment`): its settings as run (the feedback derived from the model where the file
            /// leaves it out) and the experiment's reference. Joint space only.
            #[staticmethod]
            fn from_experiment(py: Python<'_>, experiment: &Bound<'_, Experiment>) -> PyResult<Self> {
                let built = built_for(py, &experiment.borrow(), $kind)?;
                let (q, qd) = reference_arrays(py, &built.reference)?;
                let settings = settings_dict(py, &built)?;
                Self::new(py, settings.as_ref(), &q, &qd, built.reference.period, None)
            }

            /// Built as `Class(settings, q_des, qd_des, period)`, continuing from a learned `state` (as
            /// `state()` gave it).
            #[staticmethod]
            fn from_state(
                py: Python<'_>,
                settings: Option<&Bound<'_, PyAny>>,
                q_des: &Bound<'_, PyAny>,
                qd_des: &Bound<'_, PyAny>,
                period: f64,
                state: &Bound<'_, PyAny>,
            ) -> PyResult<Self> {
                let mut c = Self::new(py, settings, q_des, qd_des, period, None)?;
                let s: <$inner as Learner>::State = plain(py, state, "state")?;
                c.inner.get().restore_state(s).map_err(value_error)?;
                Ok(c)
            }
        }

        stepped!($class, $inner);
    };
}

baseline_class!(
    AdaptiveRbf,
    Rbf,
    RbfConfig,
    "baselines.rbf",
    ControllerKind::RBF,
    "Adaptive RBF neural-network control.",
    "settings_rbf.txt"
);
baseline_class!(Pd, CorePd, PdConfig, "baselines.pd", ControllerKind::PD, "PD feedback.", "settings_pd.txt");
baseline_class!(
    PdIlc,
    CorePdIlc,
    PdIlcConfig,
    "baselines.pd_ilc",
    ControllerKind::PD_ILC,
    "PD-type iterative learning control.",
    "settings_pd_ilc.txt"
);

/// Computed torque with an exact model: MuJoCo's of `model` (an MJCF or URDF file).
#[doc = include_str!(concat!(env!("OUT_DIR"), "/settings_ct.txt"))]
#[pyclass(module = "ilnn")]
pub struct ComputedTorque {
    recipe: Recipe,
    inner: Shared<CoreCt>,
    u: Vec<f64>,
    sizes: Sizes,
}

#[pymethods]
impl ComputedTorque {
    /// Built from `settings` (`[baselines.ct]` as a dict; `None`: every default) for the reference at
    /// `period` s, around the MuJoCo model `model` (its controlled joints: `joints`, default every motor's).
    #[new]
    #[pyo3(signature = (settings, q_des, qd_des, period, model, joints = None, **keywords))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        settings: Option<&Bound<'_, PyAny>>,
        q_des: &Bound<'_, PyAny>,
        qd_des: &Bound<'_, PyAny>,
        period: f64,
        model: std::path::PathBuf,
        joints: Option<Vec<String>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let settings = with_keywords(py, settings, keywords)?;
        let settings = settings.as_ref();
        let r = reference(q_des, qd_des, period)?;
        let cfg: ComputedTorqueConfig = crate::convert::settings(py, settings, "baselines.ct")?;
        let args = vec![opt(py, settings), q_des.clone(), qd_des.clone(), obj(py, period)?, obj(py, &model)?];
        let recipe = Recipe::of(py, py.get_type::<Self>().into_any(), args, &[("joints", obj(py, joints.clone())?)])?;
        let plant = exact_model(&model, joints).map_err(value_error)?;
        let inner = CoreCt::new(&cfg, &r, Box::new(plant)).map_err(core_error)?;
        Ok(Self { recipe, inner: Shared::new(inner), u: vec![0.0; r.tracked], sizes: Sizes::of(&r, r.tracked) })
    }
}

#[pymethods]
impl ComputedTorque {
    /// Built exactly as `ilnn run --controller ct` builds it for `experiment` (an `ilnn.Experiment`): its
    /// settings as run, the experiment's reference, and the experiment's model and joints as its exact model.
    #[staticmethod]
    fn from_experiment(py: Python<'_>, experiment: &Bound<'_, Experiment>) -> PyResult<Self> {
        let exp = experiment.borrow();
        let built = built_for(py, &exp, ControllerKind::CT)?;
        let (q, qd) = reference_arrays(py, &built.reference)?;
        let settings = settings_dict(py, &built)?;
        let model = exp.rust().loaded().model_path();
        let joints = exp.rust().loaded().plant().map_err(experiment_error)?.joint_names();
        Self::new(py, settings.as_ref(), &q, &qd, built.reference.period, model, Some(joints), None)
    }
}

stepped!(ComputedTorque, CoreCt);

/// Any controller of the registry by its name (`ilnn.controllers()` lists them): `Controller(name, settings,
/// q_des, qd_des, period, model=None, joints=None)`. `settings` is its section as a dict (`[controller]` for
/// the ILNN, `[baselines.<section>]` for a baseline; `None`: every default), used as given (nothing is derived
/// from a plant); `model` (an MJCF or URDF file, its controlled joints `joints`) is the exact model a
/// model-based controller needs; settings may also be given as keyword arguments. (`ilnn.Controller` is the
/// Python class in front of this one: it builds one, and `isinstance` checks the per-sample protocol.)
#[pyclass(name = "Controller", module = "ilnn._ilnn")]
pub struct RegisteredController {
    recipe: Recipe,
    inner: Shared<Registered>,
    u: Vec<f64>,
    sizes: Sizes,
}

#[pymethods]
impl RegisteredController {
    #[new]
    #[pyo3(signature = (name, settings, q_des, qd_des, period, model = None, joints = None, **keywords))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        name: &str,
        settings: Option<&Bound<'_, PyAny>>,
        q_des: &Bound<'_, PyAny>,
        qd_des: &Bound<'_, PyAny>,
        period: f64,
        model: Option<std::path::PathBuf>,
        joints: Option<Vec<String>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let settings = with_keywords(py, settings, keywords)?;
        let settings = settings.as_ref();
        let registry = Registry::builtin();
        let kind = registry.parse(name).map_err(PyValueError::new_err)?;
        let entry = registry.get(kind).expect("a parsed name has an entry");
        let r = reference(q_des, qd_des, period)?;
        let args = vec![obj(py, name)?, opt(py, settings), q_des.clone(), qd_des.clone(), obj(py, period)?];
        let kwargs = [("model", obj(py, model.clone())?), ("joints", obj(py, joints.clone())?)];
        let recipe = Recipe::of(py, py.get_type::<Self>().into_any(), args, &kwargs)?;
        let settings: Option<serde_json::Value> = settings.map(|s| plain(py, s, "settings")).transpose()?;
        let mut exact = || -> Result<Box<dyn ilnn_core::ArmDynamics + Send>, ilnn_core::CoreError> {
            let Some(path) = &model else {
                return Err(ilnn_core::CoreError::State(format!("`{name}` needs the exact model: pass model=")));
            };
            let plant = exact_model(path, joints.clone()).map_err(|e| ilnn_core::CoreError::State(e.to_string()))?;
            Ok(Box::new(plant))
        };
        let inner = entry.build_standalone(settings.as_ref(), &r, &mut exact).map_err(core_error)?;
        Ok(Self {
            recipe,
            inner: Shared::new(Registered(inner)),
            u: vec![0.0; r.tracked],
            sizes: Sizes::of(&r, r.tracked),
        })
    }

    /// Controller `name` of the registry built exactly as `ilnn run --controller <name>` (and `compare`)
    /// builds it for `experiment` (an `ilnn.Experiment`): the ILNN's gains chosen from the model, a
    /// baseline's feedback derived from them, a model-based one on the experiment's model. It pickles with
    /// the experiment's content.
    #[staticmethod]
    fn from_experiment(py: Python<'_>, name: &str, experiment: &Bound<'_, Experiment>) -> PyResult<Self> {
        let exp = experiment.borrow();
        let kind = exp.rust().registry().parse(name).map_err(PyValueError::new_err)?;
        let built = built_for(py, &exp, kind)?;
        let factory = py.get_type::<Self>().getattr("from_experiment")?;
        let recipe = Recipe::of(py, factory, vec![obj(py, name)?, experiment.clone().into_any()], &[])?;
        Ok(Self {
            recipe,
            inner: Shared::new(Registered(built.controller)),
            u: vec![0.0; built.inputs],
            sizes: Sizes::of(&built.reference, built.inputs),
        })
    }
}

stepped!(RegisteredController, Registered);

/// The registry's controllers, in a comparison's default order: each a dict of `name`, `section` (its
/// experiment-file section), `summary` and `task_space`.
#[pyfunction]
pub fn controllers(py: Python<'_>) -> PyResult<Vec<Py<PyDict>>> {
    Registry::builtin()
        .entries()
        .map(|e| {
            let d = PyDict::new(py);
            d.set_item("name", e.kind().name())?;
            d.set_item("section", e.section().map_or("controller".to_string(), |s| format!("baselines.{s}")))?;
            d.set_item("summary", e.summary())?;
            d.set_item("task_space", e.task_space())?;
            Ok(d.unbind())
        })
        .collect()
}
