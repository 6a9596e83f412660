//! A run as Python hears it: its progress through `logging` (the `ilnn` logger), every trial to an
//! `on_trial` callback that may stop the run, and its warnings through `warnings.warn` as `ilnn.RunWarning`.

use std::sync::atomic::{AtomicBool, Ordering};

use ilnn_core::TrialSummary;
use ilnn_experiment::{Observer, Started};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(
    ilnn,
    RunWarning,
    pyo3::exceptions::PyUserWarning,
    "A warning about a run (a `UserWarning`): the set-up's (a gain that the model does not allow, a saturated \
     torque) and the run's own (it did not learn, it fell and grew back). Each is also in the summary's \
     `warnings`."
);

/// The observer of one run from Python: logs each trial on the `ilnn` logger (`INFO`), calls `on_trial`
/// with the trial's row as a dict, and sets `stop` when the callback returns `False` or raises (the run then
/// ends after this trial; the exception is kept for the caller).
pub(crate) struct PyObserver {
    on_trial: Option<Py<PyAny>>,
    stop: &'static AtomicBool,
    /// What the callback raised.
    pub(crate) raised: Option<PyErr>,
}

impl PyObserver {
    /// An observer with `on_trial` (or none), stopping the run through `stop`.
    pub(crate) fn new(on_trial: Option<Py<PyAny>>, stop: &'static AtomicBool) -> Self {
        Self { on_trial, stop, raised: None }
    }

    fn log(py: Python<'_>, message: String) {
        // Logging that fails (a broken handler) must not stop the run.
        let _ =
            py.import("logging").and_then(|l| l.call_method1("getLogger", ("ilnn",))?.call_method1("info", (message,)));
    }
}

impl Observer for PyObserver {
    fn started(&mut self, s: &Started<'_>) {
        Python::attach(|py| {
            Self::log(
                py,
                format!(
                    "{}: {} on {}, {} samples of {} s, trials {}..{}",
                    s.experiment.display(),
                    s.controller,
                    s.joints.join(", "),
                    s.samples,
                    s.period,
                    s.first_trial,
                    s.trials
                ),
            )
        });
    }

    fn trial(&mut self, t: &TrialSummary) {
        Python::attach(|py| {
            Self::log(py, format!("trial {}: max error {:.4e}, rms {:.4e}", t.trial, t.max_abs_error, t.rms_error));
            let Some(callback) = &self.on_trial else { return };
            let row = match serde_json::to_string(t) {
                Ok(json) => crate::convert::from_json(py, &json),
                Err(e) => Err(pyo3::exceptions::PyRuntimeError::new_err(e.to_string())),
            };
            match row.and_then(|row| callback.bind(py).call1((row,))) {
                Ok(answer) if answer.is(pyo3::types::PyBool::new(py, false)) => self.stop.store(true, Ordering::SeqCst),
                Ok(_) => {}
                Err(e) => {
                    self.raised.get_or_insert(e);
                    self.stop.store(true, Ordering::SeqCst);
                }
            }
        });
    }
}

/// Each of a run's `warnings` through `warnings.warn` as `ilnn.RunWarning`, pointing at the caller's line.
pub(crate) fn warn_all(py: Python<'_>, summary: &Bound<'_, PyAny>) -> PyResult<()> {
    let Ok(d) = summary.cast::<PyDict>() else { return Ok(()) };
    let Some(warnings) = d.get_item("warnings")? else { return Ok(()) };
    let category = py.get_type::<RunWarning>();
    for w in warnings.try_iter()? {
        let text: String = w?.extract()?;
        let message = std::ffi::CString::new(text.replace('\0', " ")).expect("no NUL left");
        PyErr::warn(py, &category, &message, 1)?;
    }
    Ok(())
}
