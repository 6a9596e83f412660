//! The `ilnn` Python package's extension module (`ilnn._ilnn`): experiments, and the controllers for the
//! user's own MuJoCo loop. Built by maturin from `python/pyproject.toml`; see docs/python.md.

mod controllers;
mod convert;
mod experiment;
mod held;
mod observe;
mod stepped;

use pyo3::prelude::*;

/// The version of the MuJoCo library the extension runs on: the copy the wheel carries, whatever `mujoco`
/// package is installed beside it.
#[pyfunction]
fn mujoco_version() -> &'static str {
    ilnn_mujoco::mujoco_rs::mujoco_version()
}

/// The `ilnn` command on the command line `args` (the program's name first), its exit code; the GIL is
/// released meanwhile. `python -m ilnn` calls it (`ilnn/__main__.py`).
#[pyfunction]
fn _cli(py: Python<'_>, args: Vec<String>) -> u8 {
    py.detach(|| ilnn_cli::run_cli(args))
}

/// The extension module.
#[pymodule]
fn _ilnn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<experiment::Experiment>()?;
    m.add_class::<experiment::RunResult>()?;
    m.add_class::<controllers::Ilnn>()?;
    m.add_class::<controllers::AdaptiveRbf>()?;
    m.add_class::<controllers::Pd>()?;
    m.add_class::<controllers::PdIlc>()?;
    m.add_class::<controllers::ComputedTorque>()?;
    m.add_class::<controllers::RegisteredController>()?;
    m.add_function(wrap_pyfunction!(controllers::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::resume, m)?)?;
    m.add_function(wrap_pyfunction!(mujoco_version, m)?)?;
    m.add_function(wrap_pyfunction!(_cli, m)?)?;
    m.add("ConfigError", m.py().get_type::<convert::ConfigError>())?;
    m.add("RunWarning", m.py().get_type::<observe::RunWarning>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
