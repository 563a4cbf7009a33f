//! `rutgrid.Scene`: a scene file with `--set` overrides, Python values written as TOML.

use super::*;

/// A finite f64 as a TOML float, in its shortest round-trip form (0.04, 1e-5, 2.0).
pub(crate) fn toml_float(f: f64) -> PyResult<String> {
    if !f.is_finite() {
        return Err(msg(format!("value {f}: must be finite")));
    }
    Ok(format!("{f:?}"))
}

/// A Python value as the TOML text `--set` would take: bools, ints, floats, strings, lists
/// and tuples, and numpy scalars and arrays of any width (a float32 keeps its shortest
/// decimal: np.float32(0.04) is 0.04, not 0.03999999910593033).
pub(crate) fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if v.is_instance_of::<PyInt>() {
        // TOML's integers are 64-bit: a larger one would be read back as a bare string.
        if v.extract::<i64>().is_err() {
            return Err(msg(format!(
                "value {}: an integer past TOML's 64-bit range; write it as a float (e.g. 1e30)",
                v.repr()?
            )));
        }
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
pub(crate) fn key_path(key: &str) -> PyResult<&str> {
    if rutgrid::scene::key_path_ok(key) {
        Ok(key)
    } else {
        Err(msg(format!(
            "key {key:?}: not a key path; allowed names of letters, digits, '_' and '-' joined by '.', each optionally indexed [i] (e.g. \"vehicle.tracks[0].length_m\")"
        )))
    }
}

pub(crate) fn list_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    let mut parts = Vec::new();
    for item in v.try_iter()? {
        let item = item?;
        parts.push(toml_value(&item)?);
    }
    Ok(format!("[{}]", parts.join(", ")))
}

/// A scene file with `--set` overrides, validated as the CLI validates it.
#[pyclass(module = "rutgrid._rutgrid", frozen)]
pub(crate) struct Scene {
    pub(crate) text: String,
    pub(crate) path: PathBuf,
    pub(crate) sets: Mutex<Vec<String>>,
}

impl Scene {
    fn sets(&self) -> Vec<String> {
        self.sets.lock().expect("scene lock").clone()
    }
    fn params_with(&self, sets: &[String]) -> PyResult<Params> {
        let s = rutgrid::scene::parse(&self.text, &self.path, sets).map_err(scene_err)?;
        Params::from_scene(&s).map_err(err)
    }
    pub(crate) fn params(&self) -> PyResult<Params> {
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
    /// applies, see scenes/README.md); a key path no scene holds raises, as `set` would.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match rutgrid::scene::value_json(&self.text, &self.path, &self.sets(), key)
            .map_err(scene_err)?
        {
            Some(j) => py.import("json")?.call_method1("loads", (j,)),
            None => Ok(py.None().into_bound(py)),
        }
    }

    /// What the scene sets that runs but looks wrong (an angle under 1°, a nearly rigid
    /// preset soil, a mission whose `sim.duration_s` cannot hold its path), one line each, as the CLI's `warning:` lines; `Simulation(scene)`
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

    /// The scene with its overrides as TOML text that gives the same scene from any folder
    /// (`scene.resolved.toml`'s text): `scene` written out, presets expanded, the
    /// heightmap and soil-map image absolute; comments are not kept.
    fn to_toml(&self) -> PyResult<String> {
        Ok(rutgrid::scene::parse(&self.text, &self.path, &self.sets())
            .map_err(scene_err)?
            .resolved)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({:?}, overrides={:?})",
            self.path.display().to_string(),
            self.sets()
        )
    }
}
