//! Experiments from Python: `Experiment.from_toml(path, overrides=...)`, `.run(out=None)`, `.compare([...])`,
//! and the result with the summary as a dict and the trials and traces as numpy arrays.

use ilnn_core::{Trace, TrialSummary};
use ilnn_experiment::{ControllerKind, Outcome, Silent};
use numpy::{PyArray1, PyArrayMethods};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{config_error, experiment_error as error, experiment_file, experiment_problems, from_json};
use crate::observe::PyObserver;

/// A stop flag of its own for one run (a few bytes that live as long as the process: the library's stop
/// flag is `&'static`).
fn stop_flag() -> &'static AtomicBool {
    Box::leak(Box::new(AtomicBool::new(false)))
}

/// `work` on a worker thread with the GIL released, Python's signal handlers run every 20 ms meanwhile: when
/// one raises (Ctrl-C's `KeyboardInterrupt`) `flag` is set, so the run stops at its next sample, and
/// its exception is returned beside the work's result. A panic of the work is a `RuntimeError`.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    flag: &'static AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<(T, Option<PyErr>)> {
    std::thread::scope(|scope| {
        let handle = scope.spawn(work);
        let mut raised = None;
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(20)));
            if raised.is_none()
                && let Err(e) = py.check_signals()
            {
                flag.store(true, Ordering::SeqCst);
                raised = Some(e);
            }
        }
        let out = handle.join().map_err(|_| PyRuntimeError::new_err("the run failed unexpectedly (a panic)"))?;
        Ok((out, raised))
    })
}

/// What an experiment was loaded from, carried by its pickles and copies so that they never read a file
/// again: the experiment file's text (or the dict), the folder its relative paths resolve against (made
/// absolute, so a pickle loads the same from any working folder), and the model file's sha256.
enum Source {
    /// An experiment file's text, and its path as given (shown in messages).
    Text { text: String, path: PathBuf },
    /// A dict of the file's tables (a deep copy).
    Dict { config: Py<PyAny> },
}

/// An experiment file, loaded and checked.
#[pyclass(module = "ilnn")]
pub struct Experiment {
    inner: ilnn_experiment::Experiment,
    source: Source,
    /// The folder relative paths resolve against, absolute.
    base: PathBuf,
    /// The model file's sha256 when it was loaded (`None`: no model file, as on the analytic backend).
    model_sha256: Option<String>,
    /// The overrides it was loaded with (a deep copy, or `None`), for pickling.
    overrides: Py<PyAny>,
}

/// A deep copy of `value` (`None` stays `None`).
fn deep_copy(py: Python<'_>, value: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
    match value {
        Some(v) => Ok(py.import("copy")?.call_method1("deepcopy", (v,))?.unbind()),
        None => Ok(py.None()),
    }
}

impl Experiment {
    /// `loaded` with `allow_unstable`, checked now for every problem `ilnn validate` finds (not at `run()`).
    fn checked(
        py: Python<'_>,
        loaded: ilnn_experiment::Experiment,
        allow_unstable: bool,
        source: Source,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let inner = loaded.allow_unstable(allow_unstable);
        ilnn_experiment::validate(inner.loaded()).map_err(experiment_problems)?;
        let given = &inner.loaded().base;
        let given = if given.as_os_str().is_empty() { std::path::Path::new(".") } else { given.as_path() };
        let base = std::path::absolute(given).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let model_sha256 = ilnn_experiment::plumbing::model_sha256(inner.loaded()).map_err(error)?;
        Ok(Self { inner, source, base, model_sha256, overrides: deep_copy(py, overrides.map(|d| d.as_any()))? })
    }

    /// The experiment as the library runs it.
    pub(crate) fn rust(&self) -> &ilnn_experiment::Experiment {
        &self.inner
    }
}

#[pymethods]
impl Experiment {
    /// Load an experiment file (TOML; its keys: the ilnn project's docs/config.md) with `overrides` as `ilnn run --set` gives them
    /// (`{"trials": 5, "controller.gamma": [100.0]}`).
    /// `path` is a `str` or a `pathlib.Path`; a missing file raises `FileNotFoundError`, bad input
    /// `ilnn.ConfigError` naming the key (every problem `ilnn validate` finds, checked here, not at `run()`).
    /// `allow_unstable` runs given gains that break the sample-rate margin.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = None, allow_unstable = false))]
    pub(crate) fn from_toml(
        py: Python<'_>,
        path: PathBuf,
        overrides: Option<&Bound<'_, PyDict>>,
        allow_unstable: bool,
    ) -> PyResult<Self> {
        experiment_file(&path)?;
        let sets = crate::convert::overrides(overrides)?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| config_error(None, &format!("cannot read experiment file `{}`: {e}", path.display()), &[]))?;
        let base = path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
        let le = ilnn_experiment::LoadedExperiment::from_text(&path, &base, &text, &sets).map_err(error)?;
        let source = Source::Text { text, path };
        Self::checked(py, ilnn_experiment::Experiment::from_loaded(le), allow_unstable, source, overrides)
    }

    /// An experiment from `config`, a dict of the experiment file's tables
    /// (`{"plant": {"model": "models/two_link_arm.xml"}, "reference": {...}}`), read as `from_toml` reads a
    /// file, with the same `overrides` and `allow_unstable`; its relative paths resolve against `base` (a
    /// folder; default: the working folder).
    #[staticmethod]
    #[pyo3(signature = (config, base = None, overrides = None, allow_unstable = false))]
    fn from_dict(
        py: Python<'_>,
        config: &Bound<'_, PyDict>,
        base: Option<PathBuf>,
        overrides: Option<&Bound<'_, PyDict>>,
        allow_unstable: bool,
    ) -> PyResult<Self> {
        let base = base.unwrap_or_else(|| PathBuf::from("."));
        let text = crate::convert::toml_text(config)?;
        let sets = crate::convert::overrides(overrides)?;
        let shown = std::path::Path::new("(the dict)");
        let le = ilnn_experiment::LoadedExperiment::from_text(shown, &base, &text, &sets).map_err(error)?;
        let source = Source::Dict { config: deep_copy(py, Some(config.as_any()))? };
        Self::checked(py, ilnn_experiment::Experiment::from_loaded(le), allow_unstable, source, overrides)
    }

    /// An experiment from a pickle's content (`__reduce__`): the file's `text` (shown as `path`) or the
    /// `config` dict, its folder `base`, and the model's sha256 when it was pickled, checked against the
    /// model file now (a model that changed is refused by name).
    #[staticmethod]
    #[pyo3(signature = (text, path, config, base, overrides, allow_unstable, model_sha256))]
    #[allow(clippy::too_many_arguments)]
    fn _from_content(
        py: Python<'_>,
        text: Option<String>,
        path: PathBuf,
        config: Option<&Bound<'_, PyDict>>,
        base: PathBuf,
        overrides: Option<&Bound<'_, PyDict>>,
        allow_unstable: bool,
        model_sha256: Option<String>,
    ) -> PyResult<Self> {
        let sets = crate::convert::overrides(overrides)?;
        let (source, text) = match (text, config) {
            (Some(text), _) => (Source::Text { text: text.clone(), path: path.clone() }, text),
            (None, Some(config)) => {
                (Source::Dict { config: deep_copy(py, Some(config.as_any()))? }, crate::convert::toml_text(config)?)
            }
            (None, None) => return Err(PyValueError::new_err("a pickled experiment has its text or its dict")),
        };
        let le = ilnn_experiment::LoadedExperiment::from_text(&path, &base, &text, &sets).map_err(error)?;
        // The model is checked before anything else: a changed model is refused by name, not by what it breaks.
        let now = ilnn_experiment::plumbing::model_sha256(&le).map_err(error)?;
        if now != model_sha256 {
            let short = |h: &Option<String>| h.as_deref().map_or("none".to_string(), |h| h[..12].to_string());
            let message = format!(
                "plant.model: `{}` is not the model this experiment was pickled with (sha256 {}… then, {}… now); \
                 load the experiment again (ilnn.Experiment.from_toml) to run the changed model",
                le.model_path().display(),
                short(&model_sha256),
                short(&now)
            );
            return Err(config_error(Some("plant.model"), &message, &[]));
        }
        Self::checked(py, ilnn_experiment::Experiment::from_loaded(le), allow_unstable, source, overrides)
    }

    fn __repr__(&self) -> String {
        let trials = self.inner.config().trials;
        match &self.source {
            Source::Text { path, .. } => format!("Experiment('{}', trials={trials})", path.display()),
            Source::Dict { .. } => {
                format!("Experiment(<dict>, base='{}', trials={trials})", self.inner.loaded().base.display())
            }
        }
    }

    /// An experiment cannot change once loaded: a copy is the object itself.
    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// An experiment cannot change once loaded: a deep copy is the object itself (a pickle carries its
    /// content).
    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling carries the experiment's content, never a path to read again: the file's text (or
    /// the dict), the overrides, its folder (absolute) and the model file's sha256, which unpickling checks
    /// (a model file that changed is refused as `ConfigError` on `plant.model`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        use pyo3::IntoPyObjectExt;
        let py = slf.py();
        let me = slf.borrow();
        let (text, path, config) = match &me.source {
            Source::Text { text, path } => {
                (text.into_bound_py_any(py)?, path.into_bound_py_any(py)?, py.None().into_bound(py))
            }
            Source::Dict { config } => {
                (py.None().into_bound(py), "(the dict)".into_bound_py_any(py)?, config.bind(py).clone())
            }
        };
        let args = vec![
            text,
            path,
            config,
            me.base.clone().into_bound_py_any(py)?,
            me.overrides.bind(py).clone(),
            me.inner.loaded().allow_unstable.into_bound_py_any(py)?,
            me.model_sha256.clone().into_bound_py_any(py)?,
        ];
        let factory = py.get_type::<Self>().getattr("_from_content")?;
        PyTuple::new(py, [factory, PyTuple::new(py, args)?.into_any()])
    }

    /// Run the ILNN through every trial; with `out`, save every output as `ilnn run --out` does (an existing
    /// non-empty folder needs `force`). Each trial is logged on the `ilnn` logger (`INFO`) and given to
    /// `on_trial` (a callable taking the trial's row as a dict: `trial`, `max_abs_error`, `rms_error`, ...;
    /// returning `False` stops the run after that trial; an exception it raises stops the run
    /// and is raised with the run so far as its `result`). The run's warnings are issued as
    /// `ilnn.RunWarning`. Ctrl-C stops it within a sample (the trial under way discarded) and raises `KeyboardInterrupt` with the run
    /// so far as its `result` (a saving run keeps its checkpoint: resume it with `ilnn resume`).
    #[pyo3(signature = (out = None, force = false, on_trial = None))]
    fn run(
        &self,
        py: Python<'_>,
        out: Option<PathBuf>,
        force: bool,
        on_trial: Option<Py<PyAny>>,
    ) -> PyResult<RunResult> {
        let flag = stop_flag();
        let exp = self.inner.clone().stop_on(flag);
        let mut observer = PyObserver::new(on_trial, flag);
        let obs = &mut observer;
        let (outcome, raised) = interruptible(py, flag, move || match out {
            Some(dir) => exp.run_saving(&dir, force, obs),
            None => exp.run_controller(ControllerKind::ILNN, obs),
        })?;
        finish(py, outcome, raised.or(observer.raised.take()))
    }

    /// Run each controller of `controllers` (names of `ilnn.controllers()`) through the same trials; a dict
    /// of results by name. Ctrl-C stops it and raises `KeyboardInterrupt` with the results so far as its
    /// `result`.
    fn compare<'py>(&self, py: Python<'py>, controllers: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
        let kinds = controllers
            .iter()
            .map(|c| self.inner.registry().parse(c))
            .collect::<Result<Vec<ControllerKind>, String>>()
            .map_err(PyValueError::new_err)?;
        let flag = stop_flag();
        let exp = self.inner.clone().stop_on(flag);
        let (cmp, raised) = interruptible(py, flag, move || exp.compare(&kinds, &mut Silent))?;
        let d = PyDict::new(py);
        for o in cmp.map_err(error)?.outcomes() {
            d.set_item(o.summary().run.controller.clone(), RunResult::of(o)?)?;
        }
        match raised {
            Some(e) => {
                e.value(py).setattr("result", &d)?;
                Err(e)
            }
            None => Ok(d),
        }
    }

    /// Trials in all.
    #[getter]
    fn trials(&self) -> usize {
        self.inner.config().trials
    }

    /// The model file, resolved against the experiment's folder (what `mujoco.MjModel.from_xml_path` takes).
    #[getter]
    fn model(&self) -> String {
        self.inner.loaded().model_path().display().to_string()
    }

    /// The controlled joints' names, in state order (the file's `plant.joints`, or every motor's joint).
    #[getter]
    fn joints(&self) -> PyResult<Vec<String>> {
        Ok(self.inner.loaded().plant().map_err(error)?.joint_names())
    }
}

/// Continue the run folder `out` (written by `Experiment.run(out=...)` or `ilnn run --out`) from its
/// checkpoint up to `trials` trials in all (default: the experiment's), exactly as if it had never stopped, and
/// save it there again, as `ilnn resume` does. Ctrl-C stops it as it stops `run`.
#[pyfunction]
#[pyo3(signature = (out, trials = None))]
pub fn resume(py: Python<'_>, out: PathBuf, trials: Option<usize>) -> PyResult<RunResult> {
    let flag = stop_flag();
    interruptible_run(py, flag, move || ilnn_experiment::resume(&out, trials, &mut Silent, Some(flag)))
}

/// One run (`work`, stopped through `flag`) by [`interruptible`]: its result, or the `KeyboardInterrupt` that
/// stopped it with the run so far as its `result`.
fn interruptible_run(
    py: Python<'_>,
    flag: &'static AtomicBool,
    work: impl FnOnce() -> ilnn_experiment::Result<Outcome> + Send,
) -> PyResult<RunResult> {
    let (outcome, raised) = interruptible(py, flag, work)?;
    finish(py, outcome, raised)
}

/// A run's result, its warnings issued as `ilnn.RunWarning`; or `raised` (what stopped it: Ctrl-C's
/// `KeyboardInterrupt`, an `on_trial` callback's exception) with the run so far as its `result`.
fn finish(py: Python<'_>, outcome: ilnn_experiment::Result<Outcome>, raised: Option<PyErr>) -> PyResult<RunResult> {
    let result = RunResult::of(&outcome.map_err(error)?)?;
    match raised {
        Some(e) => {
            e.value(py).setattr("result", Py::new(py, result)?)?;
            Err(e)
        }
        None => {
            crate::observe::warn_all(py, result.summary(py)?.bind(py))?;
            Ok(result)
        }
    }
}

/// What a run gave.
#[pyclass(module = "ilnn")]
#[derive(serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    summary: String,
    trials: Vec<TrialSummary>,
    traces: Vec<(usize, Trace)>,
    state: Option<String>,
    saved_to: Option<String>,
    /// `controller=…, trials=…, final_error=…, diverged=…` for the repr.
    shown: String,
}

impl RunResult {
    fn of(o: &Outcome) -> PyResult<Self> {
        Ok(Self {
            summary: serde_json::to_string(o.summary()).map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
            trials: o.trials().map_err(error)?.into_owned(),
            traces: o.log().traces.clone(),
            state: o.state_json().map(|s| s.to_string()),
            saved_to: o.saved_to().map(|p| p.display().to_string()),
            shown: format!(
                "controller='{}', trials={}, final_error={}, diverged={}",
                o.summary().run.controller,
                o.summary().trials_run,
                o.final_error().map_or("None".into(), |e| format!("{e:.3e}")),
                if o.diverged() { "True" } else { "False" }
            ),
        })
    }
}

#[pymethods]
impl RunResult {
    fn __repr__(&self) -> String {
        format!("RunResult({})", self.shown)
    }

    /// Pickling and copying: the whole result as JSON (floats round-trip exactly).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let text = serde_json::to_string(&*slf.borrow()).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let factory = py.get_type::<Self>().getattr("_from_json")?;
        PyTuple::new(py, [factory, PyTuple::new(py, [text])?.into_any()])
    }

    /// A result from the JSON `__reduce__` wrote.
    #[staticmethod]
    fn _from_json(text: &str) -> PyResult<Self> {
        serde_json::from_str(text).map_err(|e| PyValueError::new_err(format!("not a pickled RunResult: {e}")))
    }

    /// The summary (the schema of `summary.json`) as a dict.
    #[getter]
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        from_json(py, &self.summary)
    }

    /// `max_abs_error` of every trial, rad.
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.trials.iter().map(|t| t.max_abs_error))
    }

    /// `max_abs_error` of the last whole-trajectory trial, rad (None if none completed).
    #[getter]
    fn final_error(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        self.summary(py)?.bind(py).get_item("final_max_abs_error")?.extract()
    }

    /// Whether the run diverged.
    #[getter]
    fn diverged(&self, py: Python<'_>) -> PyResult<bool> {
        self.summary(py)?.bind(py).get_item("diverged")?.extract()
    }

    /// The per-trial records as a numpy structured array (a record array: `trials["rms_error"]` and
    /// `trials.rms_error` are a column, `trials[3]` a trial), its fields named as the columns of
    /// `trials.csv`: `trial`, `horizon`, `completed`, `max_abs_error`, `rms_error`, `max_abs_torque`,
    /// `saturated_fraction`, `max_error_sample`, `sv_clamped`, `learned_samples`, `windup_held`. `to_pandas()` makes it a
    /// DataFrame.
    #[getter]
    fn trials<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.trials;
        let columns: Vec<(&str, Bound<'py, PyAny>)> = vec![
            ("trial", PyArray1::from_iter(py, t.iter().map(|t| t.trial as i64)).into_any()),
            ("horizon", PyArray1::from_iter(py, t.iter().map(|t| t.horizon as i64)).into_any()),
            ("completed", PyArray1::from_iter(py, t.iter().map(|t| t.completed)).into_any()),
            ("max_abs_error", PyArray1::from_iter(py, t.iter().map(|t| t.max_abs_error)).into_any()),
            ("rms_error", PyArray1::from_iter(py, t.iter().map(|t| t.rms_error)).into_any()),
            ("max_abs_torque", PyArray1::from_iter(py, t.iter().map(|t| t.max_abs_torque)).into_any()),
            ("saturated_fraction", PyArray1::from_iter(py, t.iter().map(|t| t.saturated_fraction)).into_any()),
            ("max_error_sample", PyArray1::from_iter(py, t.iter().map(|t| t.max_error_sample as i64)).into_any()),
            ("sv_clamped", PyArray1::from_iter(py, t.iter().map(|t| t.notes.sv_clamped as i64)).into_any()),
            ("learned_samples", PyArray1::from_iter(py, t.iter().map(|t| t.notes.learned_samples as i64)).into_any()),
            ("windup_held", PyArray1::from_iter(py, t.iter().map(|t| t.notes.windup_held as i64)).into_any()),
        ];
        let (names, arrays): (Vec<&str>, Vec<Bound<'py, PyAny>>) = columns.into_iter().unzip();
        let kwargs = PyDict::new(py);
        kwargs.set_item("names", names)?;
        py.import("numpy")?.getattr("rec")?.call_method("fromarrays", (arrays,), Some(&kwargs))
    }

    /// The per-trial records (`trials`) as a `pandas.DataFrame`; `ImportError` naming the install when
    /// pandas is missing.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err("to_pandas needs pandas; install it with: pip install pandas")
        })?;
        pandas.getattr("DataFrame")?.call1((self.trials(py)?,))
    }

    /// The kept traces by trial: `{trial: {"q", "qd", "q_des", "qd_des": (samples, joints), "u": (samples − 1,
    /// inputs), "t": (samples,)}}`.
    #[getter]
    fn traces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (i, tr) in &self.traces {
            let d = PyDict::new(py);
            let rows = tr.samples();
            let shape = |v: &Vec<f64>, cols: usize| PyArray1::from_slice(py, v).reshape([v.len() / cols.max(1), cols]);
            d.set_item("q", shape(&tr.q, tr.tracked)?)?;
            d.set_item("qd", shape(&tr.qd, tr.tracked)?)?;
            d.set_item("q_des", shape(&tr.q_des, tr.tracked)?)?;
            d.set_item("qd_des", shape(&tr.qd_des, tr.tracked)?)?;
            d.set_item("u", shape(&tr.u, tr.m)?)?;
            d.set_item("t", PyArray1::from_iter(py, (0..rows).map(|k| k as f64 * tr.period)))?;
            out.set_item(*i, d)?;
        }
        Ok(out)
    }

    /// The learned state as plain data, or None.
    #[getter]
    fn state(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match &self.state {
            Some(s) => from_json(py, s),
            None => Ok(py.None()),
        }
    }

    /// The folder the run was saved to, if it was.
    #[getter]
    fn saved_to(&self) -> Option<String> {
        self.saved_to.clone()
    }
}
