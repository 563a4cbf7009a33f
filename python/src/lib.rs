//! `rutgrid._rutgrid`: the Rust core behind `import rutgrid` (the pure-Python layer in
//! `python/rutgrid/` adds progress, pandas and the dataclass-free conveniences).
//!
//! Every error the library reports becomes `rutgrid.RutgridError` carrying the CLI's
//! one-line message. The kernels run with the GIL released; long calls check for signals
//! between steps, so Ctrl-C raises `KeyboardInterrupt` with the simulation still usable.

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::output::fields::{self, FieldArray, GridField};
use rutgrid::params::Params;
use rutgrid::render::{Field, MapRequest};

// The CLI's own source, compiled in for the wheel's `rutgrid` console entry.
#[path = "../../src/main.rs"]
#[allow(dead_code)]
mod cli_main;

create_exception!(
    _rutgrid,
    RutgridError,
    pyo3::exceptions::PyException,
    "A scene, input or run error; the message is the CLI's one-line error."
);

/// How long the kernels run between two looks at Python's signals (Ctrl-C).
const SIGNAL_EVERY: Duration = Duration::from_millis(100);

fn err(e: rutgrid::Error) -> PyErr {
    RutgridError::new_err(rutgrid::error::one_line(&e))
}

fn scene_err(e: rutgrid::scene::SceneError) -> PyErr {
    err(rutgrid::Error::from(e))
}

fn msg(m: impl Into<String>) -> PyErr {
    RutgridError::new_err(m.into())
}

fn choice(adapter: &str) -> PyResult<AdapterChoice> {
    adapter.parse().map_err(msg)
}

/// The runtime folder `adapter::prepare_mesa` made for this process (when XDG_RUNTIME_DIR
/// was unset), removed at interpreter exit by `_remove_runtime_dir` (registered with
/// `atexit` in rutgrid/__init__.py).
static RUNTIME_DIR: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Prepare Mesa once (lavapipe's threads, its runtime folder), remembering the folder it made.
fn quiet() {
    let mut d = RUNTIME_DIR.lock().unwrap_or_else(|p| p.into_inner());
    if d.is_none() {
        *d = adapter::prepare_mesa();
    }
}

/// Remove the runtime folder this process made for Mesa, if any (called at exit).
#[pyfunction]
fn _remove_runtime_dir() {
    let d = RUNTIME_DIR.lock().unwrap_or_else(|p| p.into_inner()).take();
    adapter::remove_quiet_dir(d);
}

fn kernels(py: Python<'_>, adapter: &str) -> PyResult<Box<dyn rutgrid::Kernels>> {
    let c = choice(adapter)?;
    quiet();
    py.detach(|| adapter::open_kernels(c)).map_err(err)
}

mod convert;
mod runs;
mod scene;
mod simulation;
mod state;
mod terrain;

use convert::*;
use runs::{
    adapters, cli, drawbar, field_names, plate, soils, sweep_collect, sweep_plan, sweep_run,
    sweep_status,
};
use scene::Scene;
use simulation::Simulation;
use state::{load_state, State};
use terrain::Terrain;

#[pymodule]
fn _rutgrid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Refusals name keyword arguments (`size=(0, 0)`), not the CLI's flags.
    rutgrid::face::set(rutgrid::face::Face::Python);
    m.add("RutgridError", m.py().get_type::<RutgridError>())?;
    m.add_class::<Scene>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<State>()?;
    m.add_class::<Terrain>()?;
    m.add_function(wrap_pyfunction!(load_state, m)?)?;
    m.add_function(wrap_pyfunction!(plate, m)?)?;
    m.add_function(wrap_pyfunction!(drawbar, m)?)?;
    m.add_function(wrap_pyfunction!(adapters, m)?)?;
    m.add_function(wrap_pyfunction!(field_names, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_status, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_collect, m)?)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(soils, m)?)?;
    m.add_function(wrap_pyfunction!(_remove_runtime_dir, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
