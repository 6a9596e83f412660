//! How a Python object holds a controller: behind a lock that the per-sample calls pass (`Shared`), with its
//! learned state as plain data (`PyLearned`), the recipe that makes it again for pickling (`Recipe`), and
//! any registry entry as one type (`Registered`).

use ilnn_core::{Controller, Learner};
use ilnn_experiment::Runnable;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{plain, value_error};

/// A controller's learned state to and from Python's plain data.
pub(crate) trait PyLearned {
    /// The learned state as JSON text, `None` if it learns nothing.
    fn state_json(&self) -> Result<Option<String>, serde_json::Error>;
    /// Restore a state `state()` gave.
    fn restore_py(&mut self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()>;
}

impl<T: Learner> PyLearned for T {
    fn state_json(&self) -> Result<Option<String>, serde_json::Error> {
        self.learned_state().map(|s| serde_json::to_string(&s)).transpose()
    }
    fn restore_py(&mut self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let s: T::State = plain(py, state, "state")?;
        self.restore_state(s).map_err(value_error)
    }
}

/// A controller behind a mutex, so that its Python object can be used from any thread (pyo3 needs its
/// classes `Send` and `Sync`): the per-sample calls take `&mut` and reach it without locking
/// (`Mutex::get_mut`); only `&self` queries (name, parameters, state) lock. A trial belongs to the thread
/// that began it: a per-sample call from another thread during it is refused (each call holds the GIL
/// whole, so two threads' calls would otherwise interleave into one trial without an error).
pub struct Shared<T>(std::sync::Mutex<T>, Option<std::thread::ThreadId>);

impl<T> Shared<T> {
    pub(crate) fn new(inner: T) -> Self {
        Self(std::sync::Mutex::new(inner), None)
    }

    /// A trial begins on this thread.
    pub(crate) fn begin_here(&mut self) {
        self.1 = Some(std::thread::current().id());
    }

    /// The trial (if one began) is this thread's; else `RuntimeError` saying what to do.
    pub(crate) fn on_trial_thread(&self) -> PyResult<()> {
        match self.1 {
            Some(owner) if owner != std::thread::current().id() => Err(pyo3::exceptions::PyRuntimeError::new_err(
                "this controller's trial was begun on another thread: one controller cannot be stepped by two \
                 threads; give each thread its own (copy.deepcopy(ctl), or another controller)",
            )),
            _ => Ok(()),
        }
    }

    /// The trial ended: any thread may begin the next.
    pub(crate) fn end_here(&mut self) {
        self.1 = None;
    }

    /// The controller, for a `&mut` call (no lock: the borrow is exclusive).
    pub(crate) fn get(&mut self) -> &mut T {
        self.0.get_mut().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// `f` of the controller, under the lock.
    pub(crate) fn with<R>(&self, f: impl FnOnce(&T) -> R) -> R {
        f(&self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner))
    }
}

/// How to make a controller again, for `pickle`, `copy` and `multiprocessing`: `factory(*args, **kwargs)`
/// (the class, or `Ilnn.from_experiment`, with deep copies of the arguments it was made with), then its
/// learned state restored. A copy continues from the learned state at a trial boundary.
pub struct Recipe {
    factory: Py<PyAny>,
    args: Py<PyTuple>,
    kwargs: Py<PyDict>,
}

impl Recipe {
    /// `factory(*args, **kwargs)`, the arguments deep-copied (a settings dict changed later does not change
    /// the copy).
    pub(crate) fn of(
        py: Python<'_>,
        factory: Bound<'_, PyAny>,
        args: Vec<Bound<'_, PyAny>>,
        kwargs: &[(&str, Bound<'_, PyAny>)],
    ) -> PyResult<Self> {
        let deepcopy = py.import("copy")?.getattr("deepcopy")?;
        let args = deepcopy.call1((PyTuple::new(py, args)?,))?.cast_into::<PyTuple>()?.unbind();
        let d = PyDict::new(py);
        for (k, v) in kwargs {
            d.set_item(k, deepcopy.call1((v,))?)?;
        }
        Ok(Self { factory: factory.unbind(), args, kwargs: d.unbind() })
    }

    /// `(ilnn._restore, (factory, args, kwargs, state))`: what `__reduce__` returns.
    pub(crate) fn reduce<'py>(&self, py: Python<'py>, state: Py<PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("ilnn")?.getattr("_restore")?;
        let inner = PyTuple::new(
            py,
            [
                self.factory.clone_ref(py).into_bound(py),
                self.args.bind(py).clone().into_any(),
                self.kwargs.bind(py).clone().into_any(),
                state.into_bound(py),
            ],
        )?;
        PyTuple::new(py, [restore, inner.into_any()])
    }
}

/// `v` as a Python object.
pub(crate) fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> PyResult<Bound<'py, PyAny>> {
    pyo3::IntoPyObjectExt::into_bound_py_any(v, py)
}

/// An optional argument as a Python object (`None` when absent).
pub(crate) fn opt<'py>(py: Python<'py>, v: Option<&Bound<'py, PyAny>>) -> Bound<'py, PyAny> {
    v.map_or_else(|| py.None().into_bound(py), |v| v.clone())
}

/// Any controller of the registry, as the experiment layer builds it.
pub struct Registered(pub(crate) Box<dyn Runnable>);

impl PyLearned for Registered {
    fn state_json(&self) -> Result<Option<String>, serde_json::Error> {
        self.0.save_state().map(|s| serde_json::to_string(&s)).transpose()
    }
    fn restore_py(&mut self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let s: serde_json::Value = plain(py, state, "state")?;
        self.0.load_state(s).map_err(value_error)
    }
}

impl Controller for Registered {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn begin_trial(&mut self, trial: usize) -> Result<(), ilnn_core::CoreError> {
        self.0.begin_trial(trial)
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), ilnn_core::CoreError> {
        self.0.control(k, x, u)
    }
    fn end_trial(&mut self, k_end: usize, x_end: &[f64]) -> Result<ilnn_core::TrialNotes, ilnn_core::CoreError> {
        self.0.end_trial(k_end, x_end)
    }
    fn parameter_count(&self) -> usize {
        self.0.parameter_count()
    }
}

/// The dimensions every controller class reports: the reference's samples and period, the tracked joints and
/// the inputs.
pub(crate) struct Sizes {
    /// Control samples per trial `N`.
    pub samples: usize,
    /// Sample period `T`, s.
    pub period: f64,
    /// Tracked joints.
    pub joints: usize,
    /// Inputs (the length of `u`).
    pub inputs: usize,
}

impl Sizes {
    /// The sizes of a controller of `inputs` inputs on `reference`.
    pub fn of(reference: &ilnn_core::Reference, inputs: usize) -> Self {
        Self { samples: reference.intervals(), period: reference.period, joints: reference.tracked, inputs }
    }
}
