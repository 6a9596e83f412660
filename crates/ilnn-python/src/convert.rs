//! Python values to and from the crates' data: settings dicts (through JSON, the error naming the key),
//! `--set`-style overrides, float64 arrays with their shapes checked.

use ilnn_experiment::InputKind;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileExistsError, PyFileNotFoundError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::de::DeserializeOwned;

pyo3::create_exception!(
    ilnn,
    ConfigError,
    PyValueError,
    "A setting, an override or an experiment file that is not valid (a `ValueError`). `key` is the dotted \
     key at fault (`controller.deadzone`), or None when no one key is; `problems` lists every problem found \
     as `(key, message)` pairs."
);

/// `ConfigError` with `message`, its `key` and its `problems` (`(key, message)` pairs; this one alone when
/// empty).
pub fn config_error(key: Option<&str>, message: &str, problems: &[(Option<String>, String)]) -> PyErr {
    Python::attach(|py| {
        let e = ConfigError::new_err(message.to_string());
        let listed: Vec<(Option<String>, String)> =
            if problems.is_empty() { vec![(key.map(str::to_string), message.to_string())] } else { problems.to_vec() };
        let value = e.value(py);
        if value.setattr("key", key).and_then(|_| value.setattr("problems", listed)).is_err() {
            return PyValueError::new_err(message.to_string());
        }
        e
    })
}

/// `FileNotFoundError` unless `path` is a file.
pub fn experiment_file(path: &std::path::Path) -> PyResult<()> {
    if path.is_file() {
        return Ok(());
    }
    Err(PyFileNotFoundError::new_err(format!("no experiment file `{}`", path.display())))
}

/// An experiment error as the Python exception for it: an output folder that exists `FileExistsError`, other
/// bad input `ConfigError` with its key, a failure to write or a folder in use `OSError`; the command line's
/// flags named as this API's arguments.
pub fn experiment_error(e: ilnn_experiment::ExperimentError) -> PyErr {
    let text = python_terms(&e.to_string());
    match e.input().map(|i| i.kind) {
        Some(InputKind::Folder) if text.contains("exists") || text.contains("is not empty") => {
            PyFileExistsError::new_err(text)
        }
        Some(_) => config_error(e.key(), &text, &[]),
        None => PyOSError::new_err(text),
    }
}

/// Every problem `ilnn validate` found, as one `ConfigError` (one problem: its own exception) whose
/// `problems` name each key.
pub fn experiment_problems(problems: Vec<ilnn_experiment::ExperimentError>) -> PyErr {
    if problems.len() == 1 {
        return experiment_error(problems.into_iter().next().expect("one problem"));
    }
    let listed: Vec<(Option<String>, String)> =
        problems.iter().map(|p| (p.key().map(str::to_string), python_terms(&p.to_string()))).collect();
    let text: Vec<&str> = listed.iter().map(|(_, m)| m.as_str()).collect();
    config_error(None, &text.join("\n"), &listed)
}

/// A message of the command line in this API's terms: `--force` is `force=True`, `--set` is `overrides`.
fn python_terms(text: &str) -> String {
    text.replace("pass --force", "pass force=True")
        .replace("choose another --out", "choose another `out`")
        .replace("--set ", "overrides ")
        .replace("(with --set)", "(with overrides)")
}

/// A core error as `ConfigError` when a setting is at fault (with its key), else `ValueError`.
pub fn core_error(e: ilnn_core::CoreError) -> PyErr {
    match e.key() {
        Some(key) => config_error(Some(key), &e.to_string(), &[]),
        None => PyValueError::new_err(e.to_string()),
    }
}

/// `ValueError` with the message of `e`.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A settings dict (or `None`: every default) as `T`, the error naming the key under `prefix`
/// (`controller`, `baselines.rbf`).
pub fn settings<T: DeserializeOwned + Default>(
    py: Python<'_>,
    d: Option<&Bound<'_, PyAny>>,
    prefix: &str,
) -> PyResult<T> {
    match d.filter(|d| !d.is_none()) {
        Some(d) => plain(py, d, prefix),
        None => Ok(T::default()),
    }
}

/// `settings` with the keyword arguments `kwargs` added (`Pd(None, q_des, qd_des, T, kp=150)`): a new dict,
/// or `settings` itself when there are none. A key given both ways is a `ConfigError`.
pub fn with_keywords<'py>(
    py: Python<'py>,
    settings: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let settings = settings.filter(|s| !s.is_none());
    let Some(kwargs) = kwargs.filter(|k| !k.is_empty()) else { return Ok(settings.cloned()) };
    let merged = PyDict::new(py);
    if let Some(s) = settings {
        let d = s.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err("`settings` must be a dict (or None) when settings are given as keywords too")
        })?;
        merged.update(d.as_mapping())?;
    }
    for (k, v) in kwargs.iter() {
        if merged.contains(&k)? {
            let key = k.to_string();
            let text = format!("`{key}` is given both in `settings` and as a keyword argument; give it once");
            return Err(config_error(Some(&key), &text, &[]));
        }
        merged.set_item(k, v)?;
    }
    Ok(Some(merged.into_any()))
}

/// Plain data (dicts, lists, numbers) as `T`, the error naming the key under `prefix`.
pub fn plain<T: DeserializeOwned>(py: Python<'_>, d: &Bound<'_, PyAny>, prefix: &str) -> PyResult<T> {
    // JSON has no NaN or infinity: a non-finite number is named by its key and index before it is written.
    if let Some((key, index)) = non_finite(d, prefix)? {
        let at = index.map_or(String::new(), |i| format!(" at index {i}"));
        let text = format!("invalid `{key}`: the value{at} is not finite (NaN or infinity)");
        return Err(config_error(Some(&key), &text, &[]));
    }
    // numpy arrays and numpy scalars are written through their `tolist()`.
    let kwargs = PyDict::new(py);
    kwargs.set_item("default", py.import("operator")?.call_method1("methodcaller", ("tolist",))?)?;
    let text: String = py
        .import("json")?
        .call_method("dumps", (d,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("`{prefix}` must be plain data (dicts, lists, numbers): {e}")))?
        .extract()?;
    let mut de = serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let key = if path == "." { prefix.to_string() } else { format!("{prefix}.{path}") };
        let message = ilnn_experiment::plumbing::plain_terms(&e.inner().to_string());
        config_error(Some(&key), &format!("invalid `{key}`: {message}"), &[])
    })
}

/// The key (under `key`) and list index of the first non-finite float in plain data `v` (dicts, lists,
/// tuples, numpy arrays through `tolist()`); `None` when every number is finite.
fn non_finite(v: &Bound<'_, PyAny>, key: &str) -> PyResult<Option<(String, Option<usize>)>> {
    if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        return Ok((!x.is_finite()).then(|| (key.to_string(), None)));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        for (k, x) in d.iter() {
            if let Some(found) = non_finite(&x, &format!("{key}.{k}"))? {
                return Ok(Some(found));
            }
        }
        return Ok(None);
    }
    let items =
        if v.hasattr("tolist")? && !v.is_instance_of::<PyString>() { v.call_method0("tolist")? } else { v.clone() };
    if items.is_instance_of::<PyFloat>() {
        return non_finite(&items, key);
    }
    if let Ok(list) = items.cast::<pyo3::types::PyList>() {
        for (i, x) in list.iter().enumerate() {
            if x.is_instance_of::<PyFloat>() && !x.extract::<f64>()?.is_finite() {
                return Ok(Some((key.to_string(), Some(i))));
            }
            if let Some(found) = non_finite(&x, key)? {
                return Ok(Some(found));
            }
        }
    } else if let Ok(tuple) = items.cast::<pyo3::types::PyTuple>() {
        return non_finite(&tuple.to_list().into_any(), key);
    }
    Ok(None)
}

/// A dict of an experiment file's tables as the TOML text of that file.
pub fn toml_text(config: &Bound<'_, PyDict>) -> PyResult<String> {
    match toml_value(config.as_any())? {
        toml::Value::Table(t) => toml::to_string(&t).map_err(|e| PyTypeError::new_err(format!("`config`: {e}"))),
        _ => unreachable!("a dict is a table"),
    }
}

/// A Python value as TOML text (numbers, booleans, strings, lists, dicts as inline tables).
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract()?, toml_value(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.hasattr("tolist")? {
        // A numpy array or scalar: its plain Python value.
        return toml_value(&v.call_method0("tolist")?);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.extract()?;
        return Ok(toml::Value::Array(items.iter().map(toml_value).collect::<PyResult<_>>()?));
    }
    Err(PyTypeError::new_err(format!("cannot write {} as a TOML value", v.get_type().name()?)))
}

/// `{key: value}` overrides as `key=value` assignments (the CLI's `--set`).
pub fn overrides(d: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(d) = d else { return Ok(vec![]) };
    d.iter()
        .map(|(k, v)| {
            let key: String = k.extract()?;
            let value = toml_value(&v)?;
            let text = match &value {
                toml::Value::Table(t) => {
                    let parts: Vec<String> = t.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                    format!("{{{}}}", parts.join(", "))
                }
                v => v.to_string(),
            };
            Ok(format!("{key}={text}"))
        })
        .collect()
}

/// A C-contiguous float64 array of `shape`'s rank, with a clear error otherwise.
fn float64<'py>(x: &Bound<'py, PyAny>, name: &str, want: &str) -> PyResult<Bound<'py, numpy::PyUntypedArray>> {
    let arr = x.cast::<numpy::PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!("`{name}` must be a numpy float64 array {want}, not {}", type_name(x)))
    })?;
    let dtype = arr.dtype().to_string();
    if dtype != "float64" {
        return Err(PyTypeError::new_err(format!("`{name}` must be float64 {want}, not {dtype}")));
    }
    Ok(arr.clone())
}

fn type_name(x: &Bound<'_, PyAny>) -> String {
    x.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// A 1-D contiguous float64 array of length `n`. The fast path is one type check (no string is made, no
/// borrow is registered); the detailed error is built only when it fails.
pub fn vector<'a, 'py>(x: &'a Bound<'py, PyAny>, name: &str, n: usize) -> PyResult<&'a Bound<'py, PyArray1<f64>>> {
    if let Ok(a) = x.cast::<PyArray1<f64>>()
        && a.len() == n
        && a.is_contiguous()
    {
        return Ok(a);
    }
    let want = format!("of shape ({n},)");
    let arr = float64(x, name, &want)?;
    if arr.shape() != [n] {
        return Err(PyValueError::new_err(format!("`{name}` must have shape ({n},), not {:?}", arr.shape())));
    }
    Err(PyValueError::new_err(format!("`{name}` must be contiguous (np.ascontiguousarray)")))
}

/// The values of an array [`vector`] accepted.
pub fn values<'a>(a: &'a Bound<'_, PyArray1<f64>>) -> &'a [f64] {
    // SAFETY: `vector` checked that it is contiguous float64; the slice is read during one call with the GIL
    // held and dropped before Python runs again.
    unsafe { a.as_slice().expect("contiguous") }
}

/// A 2-D float64 array `(rows, cols)` as row-major values.
pub fn matrix(x: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize, Vec<f64>)> {
    let arr = float64(x, name, "of shape (samples, joints)")?;
    if arr.ndim() != 2 {
        return Err(PyValueError::new_err(format!("`{name}` must be 2-D (samples, joints), not {:?}", arr.shape())));
    }
    let a = arr.cast::<PyArray2<f64>>().map_err(|e| PyTypeError::new_err(e.to_string()))?;
    let (r, c) = (a.shape()[0], a.shape()[1]);
    Ok((r, c, a.readonly().as_array().iter().copied().collect()))
}

/// JSON text as a Python object (dicts, lists, floats).
pub fn from_json(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}
