//! `stepped!`: the methods every controller class shares (the per-sample protocol, the learned state, the
//! dimensions, pickling, the repr), written once for the classes of `controllers.rs`. The names it uses
//! (`finite`, `vector`, `writable`, `runtime_error`, `PyLearned`, ...) are those in scope where it expands.

/// The per-sample protocol and the state, the same for every controller class.
macro_rules! stepped {
    ($class:ident, $inner:ty) => {
        #[pymethods]
        impl $class {
            /// Prepare trial `i` (0-based).
            #[pyo3(signature = (i = 0))]
            fn begin_trial(&mut self, i: i64) -> PyResult<()> {
                let i = index(i, "i", "a trial")?;
                self.inner.begin_here();
                self.inner.get().begin_trial(i).map_err(runtime_error)
            }

            /// `u(k)` from the state `x = [q, qd]` (float64, shape `(2·joints,)`) measured at sample `k`;
            /// written into `out` (float64, shape `(inputs,)`) when given, else returned in a new array.
            #[pyo3(signature = (k, x, out = None))]
            fn control<'py>(
                &mut self,
                py: Python<'py>,
                k: i64,
                x: &Bound<'py, PyAny>,
                out: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let k = index(k, "k", "a sample")?;
                self.inner.on_trial_thread()?;
                if k >= self.sizes.samples {
                    return Err(PyValueError::new_err(format!(
                        "sample k = {k} is past the reference's last control sample {}",
                        self.sizes.samples - 1
                    )));
                }
                let x = finite(values(vector(x, "x", 2 * self.sizes.joints)?), "x")?;
                // `out` is checked before anything runs: a read-only array (over `bytes`, or with
                // `flags.writeable = False`) is refused, never written.
                let target = match out {
                    Some(o) => {
                        let o = vector(o, "out", self.u.len())?;
                        Some((o, writable(o)?))
                    }
                    None => None,
                };
                self.inner.get().control(k, x, &mut self.u).map_err(runtime_error)?;
                match target {
                    Some((o, mut w)) => {
                        w.as_slice_mut()
                            .map_err(|e| PyValueError::new_err(format!("`out`: {e}")))?
                            .copy_from_slice(&self.u);
                        Ok(o.clone())
                    }
                    None => Ok(PyArray1::from_slice(py, &self.u)),
                }
            }

            /// Finish the trial with the last measured sample `k_end` and its state; the trial's notes.
            fn end_trial(&mut self, py: Python<'_>, k_end: i64, x_end: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
                let k_end = index(k_end, "k_end", "a sample")?;
                self.inner.on_trial_thread()?;
                let x = finite(values(vector(x_end, "x_end", 2 * self.sizes.joints)?), "x_end")?;
                let notes = self.inner.get().end_trial(k_end, x).map_err(runtime_error)?;
                self.inner.end_here();
                from_json(py, &serde_json::to_string(&notes).map_err(runtime_error)?)
            }

            /// The learned state as plain data (dicts, lists), or `None` if it learns nothing.
            fn state(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
                match self.inner.with(|c| PyLearned::state_json(c)).map_err(runtime_error)? {
                    Some(s) => from_json(py, &s),
                    None => Ok(py.None()),
                }
            }

            /// Restore a state [`state`] gave.
            fn restore_state(&mut self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<()> {
                PyLearned::restore_py(self.inner.get(), py, state)
            }

            /// Learned parameters.
            #[getter]
            fn parameter_count(&self) -> usize {
                self.inner.with(|c| c.parameter_count())
            }

            /// Tracked joints: the state `x = [q, qd]` has twice as many values.
            #[getter]
            fn joints(&self) -> usize {
                self.sizes.joints
            }

            /// Inputs: the length of `u`.
            #[getter]
            fn inputs(&self) -> usize {
                self.sizes.inputs
            }

            /// Control samples per trial `N` (`control` takes `k` in `0..N`).
            #[getter]
            fn samples(&self) -> usize {
                self.sizes.samples
            }

            /// Sample period `T`, s.
            #[getter]
            fn period(&self) -> f64 {
                self.sizes.period
            }

            /// Its name in the registry (`"ilnn"`, `"pd"`, ...).
            #[getter]
            fn name(&self) -> String {
                self.inner.with(|c| c.name().to_string())
            }

            /// Pickling and copying: made again from its arguments, its learned state restored.
            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
                let py = slf.py();
                let me = slf.borrow();
                let state = me.state(py)?;
                me.recipe.reduce(py, state)
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                let class = slf.get_type().name()?.to_string();
                let me = slf.borrow();
                Ok(format!(
                    "{class}('{}', inputs={}, states={}, samples={}, parameters={})",
                    me.inner.with(|c| c.name().to_string()),
                    me.u.len(),
                    2 * me.sizes.joints,
                    me.sizes.samples,
                    me.inner.with(|c| c.parameter_count())
                ))
            }
        }
    };
}

pub(crate) use stepped;
