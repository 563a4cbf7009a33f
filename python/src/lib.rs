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

/// The runtime folder `adapter::quiet_mesa` made for this process (when XDG_RUNTIME_DIR
/// was unset), removed at interpreter exit by `_remove_runtime_dir` (registered with
/// `atexit` in rutgrid/__init__.py).
static RUNTIME_DIR: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Quiet Mesa once, remembering the folder it made.
fn quiet() {
    let mut d = RUNTIME_DIR.lock().unwrap_or_else(|p| p.into_inner());
    if d.is_none() {
        *d = adapter::quiet_mesa();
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

/// A Python value as the VALUE of `--set KEY=VALUE`.
/// A finite f64 as a TOML float, in its shortest round-trip form (0.04, 1e-5, 2.0).
fn toml_float(f: f64) -> PyResult<String> {
    if !f.is_finite() {
        return Err(msg(format!("value {f}: must be finite")));
    }
    Ok(format!("{f:?}"))
}

/// A Python value as the TOML text `--set` would take: bools, ints, floats, strings, lists
/// and tuples, and numpy scalars and arrays of any width (a float32 keeps its shortest
/// decimal: np.float32(0.04) is 0.04, not 0.03999999910593033).
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.str()?.to_string());
    }
    if v.is_instance_of::<PyFloat>() {
        // Python floats and np.float64 (a float subclass whose repr is "np.float64(…)").
        return toml_float(v.extract::<f64>()?);
    }
    if v.is_instance_of::<PyString>() {
        // A Python str is a string, never TOML to be read again ("true" stays the text
        // "true"): written as a JSON string, which is a TOML basic string (JSON's escapes are
        // a subset of TOML's).
        return Ok(serde_json::to_string(&v.extract::<String>()?).unwrap_or_default());
    }
    // numpy: arrays as lists of their elements, scalars by their dtype.
    if let Ok(dtype) = v.getattr("dtype") {
        let ndim: usize = v.getattr("ndim")?.extract()?;
        if ndim > 0 {
            return list_value(v);
        }
        let kind: String = dtype.getattr("kind")?.extract()?;
        let size: usize = dtype.getattr("itemsize")?.extract()?;
        return match kind.as_str() {
            "b" => Ok(if v.is_truthy()? { "true" } else { "false" }.into()),
            "i" | "u" => Ok(v.call_method0("__index__")?.str()?.to_string()),
            "f" if size <= 4 => {
                let f: f32 = v.extract()?;
                if !f.is_finite() {
                    return Err(msg(format!("value {f}: must be finite")));
                }
                Ok(format!("{f:?}"))
            }
            "f" => toml_float(v.extract::<f64>()?),
            _ => Err(msg(format!(
                "value {}: expected a bool, number, string or list",
                v.repr()?
            ))),
        };
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        return list_value(v);
    }
    // A dict is a table (`soil_map`, an entry of `soils`), its keys names.
    if let Ok(d) = v.cast::<PyDict>() {
        let mut parts = Vec::new();
        for (k, item) in d.iter() {
            let Ok(k) = k.extract::<String>() else {
                return Err(msg(format!("value {}: a table's keys are str", v.repr()?)));
            };
            parts.push(format!(
                "{} = {}",
                serde_json::to_string(&k).unwrap_or_default(),
                toml_value(&item)?
            ));
        }
        return Ok(format!("{{{}}}", parts.join(", ")));
    }
    // Other real numbers (e.g. fractions, decimals).
    if let Ok(f) = v.extract::<f64>() {
        return toml_float(f);
    }
    Err(msg(format!(
        "value {}: expected a bool, number, string, list or dict",
        v.repr()?
    )))
}

/// A list, tuple or numpy array as a TOML array of its elements' values.
/// `key` if it is a key path (see `rutgrid::scene::key_path_ok`), else the one-line error.
fn key_path(key: &str) -> PyResult<&str> {
    if rutgrid::scene::key_path_ok(key) {
        Ok(key)
    } else {
        Err(msg(format!(
            "key {key:?}: not a key path; allowed names of letters, digits, '_' and '-' joined by '.', each optionally indexed [i] (e.g. \"vehicle.tracks[0].length_m\")"
        )))
    }
}

fn list_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    let mut parts = Vec::new();
    for item in v.try_iter()? {
        let item = item?;
        parts.push(toml_value(&item)?);
    }
    Ok(format!("[{}]", parts.join(", ")))
}

/// A scene file with `--set` overrides, validated as the CLI validates it.
#[pyclass(module = "rutgrid._rutgrid", frozen)]
struct Scene {
    text: String,
    path: PathBuf,
    sets: Mutex<Vec<String>>,
}

impl Scene {
    fn sets(&self) -> Vec<String> {
        self.sets.lock().expect("scene lock").clone()
    }
    fn params_with(&self, sets: &[String]) -> PyResult<Params> {
        let s = rutgrid::scene::parse(&self.text, &self.path, sets).map_err(scene_err)?;
        Params::from_scene(&s).map_err(err)
    }
    fn params(&self) -> PyResult<Params> {
        self.params_with(&self.sets())
    }
}

#[pymethods]
impl Scene {
    /// Read a scene file (TOML); errors as `rutgrid run FILE` reports them.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Scene> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            scene_err(rutgrid::scene::SceneError::Read {
                path: path.clone(),
                reason: e.to_string(),
            })
        })?;
        Scene::from_toml(text, Some(path))
    }

    /// A scene from TOML text; `path` names it in errors and anchors relative heightmaps.
    #[staticmethod]
    #[pyo3(signature = (text, path=None))]
    fn from_toml(text: String, path: Option<PathBuf>) -> PyResult<Scene> {
        let scene = Scene {
            text,
            path: path.unwrap_or_else(|| PathBuf::from("<string>.toml")),
            sets: Mutex::new(Vec::new()),
        };
        scene.params()?;
        Ok(scene)
    }

    /// Override one key (`--set KEY=VALUE`). The key path and the value's type are checked
    /// at once (the scene is unchanged on error); ranges and the checks across keys (a
    /// report window inside the duration, a vehicle on the terrain) when the scene is used
    /// or `check()`ed, so several related keys can be changed one after the other.
    fn set(&self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let arg = format!("{}={}", key_path(key)?, toml_value(value)?);
        let mut sets = self.sets();
        sets.push(arg);
        rutgrid::scene::parse(&self.text, &self.path, &sets).map_err(scene_err)?;
        *self.sets.lock().expect("scene lock") = sets;
        Ok(())
    }

    /// Remove a key the scene file (or an earlier `set`) sets, so its default applies
    /// (`--unset KEY`); raises when the scene does not set it.
    fn unset(&self, key: &str) -> PyResult<()> {
        let mut sets = self.sets();
        sets.push(format!("{}{}", rutgrid::scene::UNSET, key_path(key)?));
        rutgrid::scene::parse(&self.text, &self.path, &sets).map_err(scene_err)?;
        *self.sets.lock().expect("scene lock") = sets;
        Ok(())
    }

    /// Several overrides at once, from a mapping of key path → value (checked as `set`).
    fn update(&self, values: &Bound<'_, PyDict>) -> PyResult<()> {
        let mut sets = self.sets();
        for (k, v) in values.iter() {
            sets.push(format!(
                "{}={}",
                key_path(&k.extract::<String>()?)?,
                toml_value(&v)?
            ));
        }
        rutgrid::scene::parse(&self.text, &self.path, &sets).map_err(scene_err)?;
        *self.sets.lock().expect("scene lock") = sets;
        Ok(())
    }

    /// Resolve the scene as a run would (every range and cross-key check); raises
    /// `RutgridError` with the CLI's message.
    fn check(&self) -> PyResult<()> {
        self.params().map(|_| ())
    }

    /// The value at dotted key `key` (e.g. `"soil.kphi"`, `"vehicle.tracks[0].length_m"`)
    /// as the file and the overrides set it; `None` when neither sets it (its default
    /// applies, see scenes/README.md).
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match rutgrid::scene::value_json(&self.text, &self.path, &self.sets(), key)
            .map_err(scene_err)?
        {
            Some(j) => py.import("json")?.call_method1("loads", (j,)),
            None => Ok(py.None().into_bound(py)),
        }
    }

    /// What the scene sets that runs but looks wrong (an angle under 1°, a nearly rigid
    /// preset soil), one line each, as the CLI's `warning:` lines; `Simulation(scene)`
    /// issues each as a Python `UserWarning`.
    #[getter]
    fn warnings(&self) -> PyResult<Vec<String>> {
        Ok(self.params()?.warnings)
    }

    /// The overrides so far, as `KEY=VALUE` strings.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.sets()
    }

    /// The scene file's path.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The scene's name (`scene` key, else the file stem).
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.params()?.name)
    }

    /// The scene with its overrides as TOML text (comments are not kept).
    fn to_toml(&self) -> PyResult<String> {
        rutgrid::scene::merged_toml(&self.text, &self.path, &self.sets()).map_err(scene_err)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({:?}, overrides={:?})",
            self.path.display().to_string(),
            self.sets()
        )
    }
}

fn columns<'py>(
    py: Python<'py>,
    header: &[String],
    rows: &[Vec<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (i, h) in header.iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[i]).collect();
        d.set_item(h, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// A field as `rutgrid.Field`: the 2-D array with its cell-centre coordinates.
fn array2<'py>(py: Python<'py>, name: &str, f: FieldArray) -> PyResult<Bound<'py, PyAny>> {
    let (rows, cols, [x0, y0], h) = (f.rows, f.cols, f.origin_m, f.cell_m);
    let a = PyArray1::from_vec(py, f.values).reshape([rows, cols])?;
    // Centres as exact decimals (x0 + i·h, in f64 from the decimal origin and spacing).
    let centres = |o: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| rutgrid::decimal::decimal_sum(o, i as i64, h))
            .collect()
    };
    let x = PyArray1::from_vec(py, centres(x0, cols));
    let y = PyArray1::from_vec(py, centres(y0, rows));
    py.import("rutgrid")?
        .getattr("Field")?
        .call1((a, x, y, h, name))
}

/// A region tuple as the library takes it: the library refuses one that is not finite or
/// is reversed (`MapRequest::check_on`, the CLI's path too), so Python sees the CLI's
/// message and nothing is swapped.
fn to_region(r: Option<(f32, f32, f32, f32)>) -> Option<[f32; 4]> {
    r.map(|(a, b, c, d)| [a, b, c, d])
}

fn map_request(
    map: &str,
    size: Option<(u32, u32)>,
    range: Option<(f32, f32)>,
    region: Option<(f32, f32, f32, f32)>,
) -> PyResult<MapRequest> {
    let field: Field = map.parse().map_err(msg)?;
    let size = size.map(|(w, h)| format!("{w}x{h}"));
    let range = range.map(|(a, b)| format!("{a}:{b}"));
    let region = region.map(|(a, b, c, d)| format!("{a}:{b}:{c}:{d}"));
    MapRequest::from_args(field, size.as_deref(), range.as_deref(), region.as_deref())
        .map_err(|e| msg(e.to_string()))
}

struct Inner {
    sim: rutgrid::Simulation,
    rows: Vec<Vec<f64>>,
}

/// A vehicle run of a scene on the chosen adapter, stepped from Python.
#[pyclass(module = "rutgrid._rutgrid", frozen)]
struct Simulation {
    inner: Mutex<Inner>,
    header: Vec<String>,
    tracks: Vec<(String, usize)>,
}

impl Simulation {
    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        // A panic inside a step poisons the lock; the state is still what the last
        // completed step left, so go on with it.
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[pymethods]
impl Simulation {
    /// `scene` on `adapter` ("auto", "gpu", "software" or "cpu": the CPU twins).
    #[new]
    #[pyo3(signature = (scene, adapter="auto"))]
    fn new(py: Python<'_>, scene: &Scene, adapter: &str) -> PyResult<Self> {
        let p = scene.params()?;
        for w in &p.warnings {
            let msg = std::ffi::CString::new(format!("{}: {w}", scene.path.display()))
                .unwrap_or_default();
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                &msg,
                1,
            )?;
        }
        let k = kernels(py, adapter)?;
        let sim = py
            .detach(|| rutgrid::Simulation::vehicle(p, k))
            .map_err(err)?;
        let header = sim.header();
        let tracks = sim
            .params()
            .vehicle
            .as_ref()
            .map(|v| {
                v.tracks
                    .iter()
                    .enumerate()
                    .map(|(k, t)| (t.name.clone(), k))
                    .collect()
            })
            .unwrap_or_default();
        Ok(Simulation {
            inner: Mutex::new(Inner {
                sim,
                rows: Vec::new(),
            }),
            header,
            tracks,
        })
    }

    /// Advance up to `n` steps (fewer when the run ends); returns the steps taken. The
    /// GIL is released while the kernels run; Ctrl-C raises KeyboardInterrupt between steps.
    #[pyo3(signature = (n=1))]
    fn step(&self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let mut done = 0u64;
        while done < n {
            let (taken, result) = py.detach(|| {
                let mut g = self.lock();
                let start = Instant::now();
                let mut taken = 0u64;
                while done + taken < n && !g.sim.finished() {
                    match g.sim.step() {
                        Ok(Some(row)) => g.rows.push(row),
                        Ok(None) => {}
                        Err(e) => return (taken, Err(e)),
                    }
                    taken += 1;
                    if start.elapsed() > SIGNAL_EVERY {
                        break;
                    }
                }
                if g.sim.finished() && g.sim.status() == "ok" {
                    if let Err(e) = g.sim.settle_flow() {
                        return (taken, Err(e));
                    }
                }
                (taken, Ok(()))
            });
            result.map_err(err)?;
            done += taken;
            py.check_signals()?;
            if taken == 0 {
                break;
            }
        }
        Ok(done)
    }

    /// Whether the run is over (its duration reached, or stopped: see `status`).
    #[getter]
    fn finished(&self) -> bool {
        self.lock().sim.finished()
    }

    /// "ok", or why the run stopped early.
    #[getter]
    fn status(&self) -> String {
        self.lock().sim.status().to_string()
    }

    /// The path the driver follows as an (n, 2) float64 array of points [m] (arcs cut into
    /// pieces of at most 5 cm), or None without `[vehicle.path]`.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let g = self.lock();
        let Some(d) = g.sim.vehicle_run().and_then(|v| v.driver.as_ref()) else {
            return Ok(None);
        };
        let flat: Vec<f64> = d
            .path
            .points
            .iter()
            .flat_map(|p| [p.x as f64, p.y as f64])
            .collect();
        let n = d.path.points.len();
        Ok(Some(
            PyArray1::from_vec(py, flat).reshape([n, 2])?.into_any(),
        ))
    }

    /// How the mission ended (status, x_m, y_m, t_s, progress_m, path_length_m), or None
    /// while it runs or without a path.
    #[getter]
    fn mission<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let g = self.lock();
        let Some(m) = g.sim.vehicle_run().and_then(|v| v.mission_end()) else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("status", m.status)?;
        d.set_item("x_m", m.at[0] as f64)?;
        d.set_item("y_m", m.at[1] as f64)?;
        d.set_item("t_s", m.at[2] as f64)?;
        d.set_item("progress_m", m.progress_m)?;
        d.set_item("path_length_m", m.length_m)?;
        Ok(Some(d))
    }

    /// Time of the last step [s] (negative while settling, before the drive starts).
    #[getter]
    fn t(&self) -> f64 {
        let g = self.lock();
        let settle = g.sim.params().clock.settle_s as f64;
        g.sim.current_row().map_or(-settle, |r| r[0])
    }

    /// Settling time before t = 0 [s].
    #[getter]
    fn settle_s(&self) -> f64 {
        self.lock().sim.params().clock.settle_s as f64
    }

    /// Time step [s].
    #[getter]
    fn dt_s(&self) -> f64 {
        self.lock().sim.clock().dt_s as f64
    }

    /// Fraction of the run done, 0…1.
    #[getter]
    fn progress(&self) -> f64 {
        self.lock().sim.progress()
    }

    /// Column names of the time series (as timeseries.csv).
    #[getter]
    fn header(&self) -> Vec<String> {
        self.header.clone()
    }

    /// Track names in scene order.
    #[getter]
    fn tracks(&self) -> Vec<String> {
        self.tracks.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Each track's fixed data, in scene order: name, side ("left"/"right"), length_m,
    /// width_m, grouser_h_m, sprocket_radius_m, mount_m [x, y, z] (body frame) [m].
    #[getter]
    fn track_specs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let g = self.lock();
        let Some(v) = g.sim.params().vehicle.as_ref() else {
            return Ok(Vec::new());
        };
        let mut out = Vec::new();
        for t in &v.tracks {
            let d = PyDict::new(py);
            d.set_item("name", &t.name)?;
            let side = match t.side {
                rutgrid::scene::Side::Left => "left",
                rutgrid::scene::Side::Right => "right",
            };
            d.set_item("side", side)?;
            let f = rutgrid::output::decimal;
            d.set_item("length_m", f(t.length_m))?;
            d.set_item("width_m", f(t.width_m))?;
            d.set_item("grouser_h_m", f(t.grouser_h_m))?;
            d.set_item("sprocket_radius_m", f(t.sprocket_radius_m))?;
            d.set_item("mount_m", t.mount_m.map(f).to_vec())?;
            out.push(d);
        }
        Ok(out)
    }

    /// The state after the last step: every time-series column by name (units in the
    /// name: `_m`, `_mps`, `_deg`, `_N`, …), and `tracks`: per track its columns without
    /// the track prefix. None before the first step.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(row) = self.lock().sim.current_row() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        let tracks = PyDict::new(py);
        for (name, _) in &self.tracks {
            tracks.set_item(name, PyDict::new(py))?;
        }
        for (h, v) in self.header.iter().zip(&row) {
            d.set_item(h, v)?;
            if let Some((track, col)) = h.split_once('.') {
                if let Some(t) = tracks.get_item(track)? {
                    t.cast::<PyDict>()?.set_item(col, v)?;
                }
            }
        }
        d.set_item("tracks", tracks)?;
        Ok(Some(d))
    }

    /// The output rows so far (every `output.every_s`) as a dict of float64 arrays.
    fn timeseries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.lock();
        columns(py, &self.header, &g.rows)
    }

    /// Write the rows so far as CSV, exactly as `rutgrid run` writes timeseries.csv.
    fn write_csv(&self, path: PathBuf) -> PyResult<()> {
        let g = self.lock();
        let mut t = rutgrid::output::Table::new(&self.header);
        for r in &g.rows {
            t.row(r);
        }
        t.save(&path).map_err(err)
    }

    /// Drive the sprockets of one side or both at a speed [deg/s] from the next step on,
    /// instead of the scene's schedule; `None` leaves that side as it is.
    #[pyo3(signature = (left_dps=None, right_dps=None))]
    fn set_drive(&self, left_dps: Option<f64>, right_dps: Option<f64>) -> PyResult<()> {
        let mut g = self.lock();
        for (side, w) in [(0usize, left_dps), (1, right_dps)] {
            if let Some(w) = w {
                g.sim.set_drive(side, Some(w as f32)).map_err(err)?;
            }
        }
        Ok(())
    }

    /// Both sides back on the scene's schedule.
    fn clear_drive(&self) -> PyResult<()> {
        let mut g = self.lock();
        for side in 0..2 {
            g.sim.set_drive(side, None).map_err(err)?;
        }
        Ok(())
    }

    /// A grid field over `region` (x0, x1, y0, y1) [m] (None: the whole terrain) as a 2-D
    /// float32 array, row 0 at the region's −y edge (`imshow(..., origin="lower")`); only
    /// the tiles the region touches are read back. Fields: depth [m, down], surface [m],
    /// pressure [Pa], shear [Pa], passes, slip_sinkage [m].
    #[pyo3(signature = (name, region=None))]
    fn field<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        region: Option<(f32, f32, f32, f32)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = GridField::parse(name).map_err(err)?;
        let r = to_region(region);
        let a = py
            .detach(|| fields::field(&mut self.lock().sim, f, r))
            .map_err(err)?;
        array2(py, name, a)
    }

    /// The extent of the terrain (x0, x1, y0, y1) [m], for `imshow(extent=...)`.
    #[getter]
    fn extent(&self) -> (f64, f64, f64, f64) {
        let g = *self.lock().sim.grid().spec();
        extent(&g)
    }

    /// Render a map PNG as `rutgrid run` writes rut.png (map: depth, pressure, shear,
    /// passes, slip_sinkage; size (w, h) px; range (lo, hi) in the field's unit; region
    /// (x0, x1, y0, y1) m).
    #[pyo3(signature = (path, map="depth", size=None, range=None, region=None))]
    fn render_png(
        &self,
        py: Python<'_>,
        path: PathBuf,
        map: &str,
        size: Option<(u32, u32)>,
        range: Option<(f32, f32)>,
        region: Option<(f32, f32, f32, f32)>,
    ) -> PyResult<()> {
        let req = map_request(map, size, range, region)?;
        py.detach(|| rutgrid::output::maps::write_sim_map(&mut self.lock().sim, &req, &path))
            .map_err(err)
    }

    /// Save the grid state (as `run --save-state`); `rutgrid.load_state` reads it.
    fn save_state(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| rutgrid::output::state::save_state(&mut self.lock().sim, &path))
            .map_err(err)
    }

    /// The adapter running the kernels.
    #[getter]
    fn adapter(&self) -> String {
        self.lock().sim.backend_info().name
    }

    /// The backend ("Vulkan", …, or "rust" for the CPU twins).
    #[getter]
    fn backend(&self) -> String {
        self.lock().sim.backend_info().backend
    }
}

fn extent(g: &rutgrid::grid::GridSpec) -> (f64, f64, f64, f64) {
    let d = rutgrid::output::decimal;
    let (x0, y0) = (d(g.x0), d(g.y0));
    let h = d(g.cell_m);
    (x0, x0 + g.nx as f64 * h, y0, y0 + g.ny as f64 * h)
}

/// A saved grid state (`run --save-state`, `Simulation.save_state`).
#[pyclass(module = "rutgrid._rutgrid", frozen)]
struct State {
    grid: Mutex<rutgrid::SoilGrid>,
    saved: rutgrid::output::state::SavedState,
}

#[pymethods]
impl State {
    /// A grid field of the state (see `Simulation.field`).
    #[pyo3(signature = (name, region=None))]
    fn field<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        region: Option<(f32, f32, f32, f32)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = GridField::parse(name).map_err(err)?;
        let r = to_region(region);
        let mut g = self.grid.lock().unwrap_or_else(|p| p.into_inner());
        let a = fields::grid_field(&mut g, f, r).map_err(err)?;
        array2(py, name, a)
    }

    /// The extent of the terrain (x0, x1, y0, y1) [m].
    #[getter]
    fn extent(&self) -> (f64, f64, f64, f64) {
        extent(&self.saved.spec)
    }

    /// Render a map PNG of the state on `adapter` (as `rutgrid render`).
    #[pyo3(signature = (path, map="depth", size=None, range=None, region=None, adapter="auto"))]
    #[allow(clippy::too_many_arguments)]
    fn render_png(
        &self,
        py: Python<'_>,
        path: PathBuf,
        map: &str,
        size: Option<(u32, u32)>,
        range: Option<(f32, f32)>,
        region: Option<(f32, f32, f32, f32)>,
        adapter: &str,
    ) -> PyResult<()> {
        let req = map_request(map, size, range, region)?;
        let k = kernels(py, adapter)?;
        py.detach(|| {
            let m = rutgrid::output::state::render_state(&self.saved, k, &req)?;
            rutgrid::output::maps::write_map(&self.saved.spec, &req, &m, &path)
        })
        .map_err(err)
    }
}

/// Read a saved state.
#[pyfunction]
fn load_state(py: Python<'_>, path: PathBuf) -> PyResult<State> {
    py.detach(|| {
        let saved = rutgrid::output::state::load_state(&path)?;
        // The fields are read on the host: the CPU twins hold the state's tiles.
        let grid =
            rutgrid::output::state::grid_of(&saved, Box::new(rutgrid::cpu::CpuKernels::default()))?;
        Ok(State {
            grid: Mutex::new(grid),
            saved,
        })
    })
    .map_err(err)
}

/// Run a whole body (plate or rig) with the GIL released, checking signals between steps.
fn record(py: Python<'_>, mut sim: rutgrid::Simulation) -> PyResult<(Vec<String>, Vec<Vec<f64>>)> {
    let mut rows = Vec::new();
    loop {
        let r = py.detach(|| {
            let start = Instant::now();
            while !sim.finished() {
                if let Some(row) = sim.step()? {
                    rows.push(row);
                }
                if start.elapsed() > SIGNAL_EVERY {
                    return Ok(false);
                }
            }
            sim.settle_flow()?;
            Ok::<bool, rutgrid::Error>(true)
        });
        if r.map_err(err)? {
            break;
        }
        py.check_signals()?;
    }
    if sim.status() != "ok" {
        return Err(msg(format!(
            "{}: {}",
            sim.params().source.display(),
            sim.status()
        )));
    }
    Ok((sim.header(), rows))
}

/// The bevameter plate of the scene's `[plate]` through its target pressures; the table
/// `rutgrid plate` writes as plate.csv, as a dict of float64 arrays.
#[pyfunction]
#[pyo3(signature = (scene, adapter="auto"))]
fn plate<'py>(py: Python<'py>, scene: &Scene, adapter: &str) -> PyResult<Bound<'py, PyDict>> {
    let p = scene.params()?;
    let k = kernels(py, adapter)?;
    let sim = rutgrid::Simulation::plate(p, k).map_err(err)?;
    let (h, rows) = record(py, sim)?;
    columns(py, &h, &rows)
}

/// The thrust–slip rig of the scene's `[rig]` at each slip (−0.95 … 0.99), `passes` over
/// the same rut; the table `rutgrid drawbar` writes as drawbar.csv. Without `[rig]` the rig
/// is built from the vehicle's track `track` (default the first driven one), as
/// `rutgrid drawbar --track` builds it.
#[pyfunction]
#[pyo3(signature = (scene, slips, passes=1, adapter="auto", track=None))]
fn drawbar<'py>(
    py: Python<'py>,
    scene: &Scene,
    slips: Vec<f32>,
    passes: u32,
    adapter: &str,
    track: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    if slips.is_empty() {
        return Err(msg("drawbar: give at least one slip"));
    }
    let p = rutgrid::sim::rig_of_vehicle::with_rig(scene.params()?, track).map_err(err)?;
    let k = kernels(py, adapter)?;
    let sim = rutgrid::Simulation::drawbar(p, k, slips, passes).map_err(err)?;
    let (h, rows) = record(py, sim)?;
    columns(py, &h, &rows)
}

/// The adapters present, as `rutgrid adapters` lists them: (name, backend, software).
#[pyfunction]
fn adapters() -> Vec<(String, String, bool)> {
    quiet();
    let mut v: Vec<(String, String, bool)> = adapter::list()
        .into_iter()
        .map(|a| (a.info.name, format!("{:?}", a.info.backend), a.software))
        .collect();
    v.push(("CPU twin".into(), "cpu".into(), false));
    v
}

/// The grid fields `Simulation.field` takes.
#[pyfunction]
fn field_names() -> Vec<&'static str> {
    fields::FIELD_NAMES.to_vec()
}

/// Plan a sweep file into `out` (as `rutgrid sweep plan`); returns the number of points.
#[pyfunction]
#[pyo3(signature = (file, out, sets=Vec::new(), adapter="auto", max_parallel=None))]
fn sweep_plan(
    py: Python<'_>,
    file: PathBuf,
    out: PathBuf,
    sets: Vec<String>,
    adapter: &str,
    max_parallel: Option<usize>,
) -> PyResult<usize> {
    choice(adapter)?;
    let o = rutgrid::sweep::LauncherOptions {
        adapter: adapter.to_string(),
        max_parallel: max_parallel.unwrap_or_else(rutgrid::sweep::LauncherOptions::cores),
        exe: "rutgrid".into(),
        ..Default::default()
    };
    py.detach(|| rutgrid::sweep::plan(&file, &sets, &out, &o))
        .map(|p| p.points.len())
        .map_err(err)
}

/// Run point `index` of the sweep in `dir` (as `rutgrid sweep run --index`): "done", or
/// "skipped (already done)" / "skipped (running in another process: …)"; a failure raises
/// (and is recorded in the point), and so does a lock file that is not a lock.
/// `adapter` None: the one the plan was made with.
#[pyfunction]
#[pyo3(signature = (dir, index, adapter=None))]
fn sweep_run(
    py: Python<'_>,
    dir: PathBuf,
    index: usize,
    adapter: Option<&str>,
) -> PyResult<String> {
    let c = adapter.map(choice).transpose()?;
    quiet();
    py.detach(|| rutgrid::sweep::run_point(&dir, index, c))
        .map(|ran| match ran {
            Ok(()) => "done".to_string(),
            Err(why) => format!("skipped ({why})"),
        })
        .map_err(err)
}

/// The points of a sweep folder: their count, and per point (index, "done" | "failed: …" |
/// "missing").
#[pyfunction]
fn sweep_status(dir: PathBuf) -> PyResult<Vec<(usize, String)>> {
    let r = rutgrid::sweep::status(&dir).map_err(err)?;
    Ok(r.points
        .into_iter()
        .map(|(i, s)| {
            let s = match s {
                rutgrid::sweep::PointState::Done => "done".to_string(),
                rutgrid::sweep::PointState::Failed(why) => format!("failed: {why}"),
                rutgrid::sweep::PointState::Missing => "missing".to_string(),
            };
            (i, s)
        })
        .collect())
}

/// Collect the sweep in `dir` (as `rutgrid sweep collect`): writes results.csv and
/// results.parquet; returns the number of rows.
#[pyfunction]
fn sweep_collect(py: Python<'_>, dir: PathBuf) -> PyResult<usize> {
    py.detach(|| rutgrid::sweep::collect(&dir, &Default::default()))
        .map(|r| r.rows.len())
        .map_err(err)
}

/// The soil library (`soil.preset = "NAME"`): per soil (name, source, note, its [soil]
/// table as JSON text).
#[pyfunction]
fn soils() -> Vec<(String, String, String, String)> {
    rutgrid::scene::presets::all()
        .into_iter()
        .map(|p| {
            let json = serde_json::to_string(&p.soil).unwrap_or_default();
            (p.name, p.source, p.note, json)
        })
        .collect()
}

/// The `rutgrid` command line (what the wheel's console entry runs): `argv` with the
/// program first; returns the exit code. `exe` is the program sweep launchers call (the
/// console script, not the Python interpreter).
#[pyfunction]
#[pyo3(signature = (argv, exe=None))]
fn cli(py: Python<'_>, argv: Vec<String>, exe: Option<String>) -> i32 {
    let args = argv.into_iter().map(Into::into).collect();
    py.detach(|| cli_main::main_with(args, exe))
}

#[pymodule]
fn _rutgrid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RutgridError", m.py().get_type::<RutgridError>())?;
    m.add_class::<Scene>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<State>()?;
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
