//! `rutgrid.Terrain`: the soil as a contact partner for a Python integrator. Bodies added
//! by shape, their states set each step, the terrain stepped with the GIL released, every
//! body's wrench back as numpy arrays.

use super::*;

use rutgrid::footprint::{FootprintPose, FootprintShape};

/// Three numbers from any sequence (a tuple, a list, a numpy array) named `what`.
fn vec3(what: &str, v: Vec<f32>) -> PyResult<glam::Vec3> {
    match v.as_slice() {
        [x, y, z] => Ok(glam::Vec3::new(*x, *y, *z)),
        _ => Err(msg(format!("{what}: {} numbers; allowed 3", v.len()))),
    }
}

/// A scene's terrain and soils (its body tables are not used) on the chosen adapter, with
/// contact bodies a Python model moves.
#[pyclass(module = "rutgrid._rutgrid", frozen)]
pub(crate) struct Terrain {
    inner: Mutex<rutgrid::terrain::Terrain>,
    params: Params,
}

impl Terrain {
    fn lock(&self) -> std::sync::MutexGuard<'_, rutgrid::terrain::Terrain> {
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The wrenches and diagnostics of every body as a dict of numpy arrays, one row per body.
    fn wrenches<'py>(
        py: Python<'py>,
        w: &[rutgrid::Wrench],
        diag: &[rutgrid::terrain::Diagnostics],
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let flat3 = |f: fn(&rutgrid::Wrench) -> [f32; 3]| -> Vec<f64> {
            w.iter().flat_map(|x| f(x).map(f64::from)).collect()
        };
        let one = |f: fn(&rutgrid::Wrench) -> f32| -> Vec<f64> {
            w.iter().map(|x| f(x) as f64).collect()
        };
        d.set_item(
            "force_N",
            PyArray1::from_vec(py, flat3(|x| x.force.to_array())).reshape([w.len(), 3])?,
        )?;
        d.set_item(
            "moment_Nm",
            PyArray1::from_vec(py, flat3(|x| x.moment.to_array())).reshape([w.len(), 3])?,
        )?;
        d.set_item("normal_N", PyArray1::from_vec(py, one(|x| x.normal())))?;
        d.set_item("thrust_N", PyArray1::from_vec(py, one(|x| x.thrust())))?;
        d.set_item("R_grid_N", PyArray1::from_vec(py, one(|x| x.r_grid())))?;
        d.set_item("area_m2", PyArray1::from_vec(py, one(|x| x.area)))?;
        let of = |f: fn(&rutgrid::terrain::Diagnostics) -> f32| -> Vec<f64> {
            diag.iter().map(|x| f(x) as f64).collect()
        };
        d.set_item(
            "sinkage_front_m",
            PyArray1::from_vec(py, of(|x| x.sinkage_front_m)),
        )?;
        d.set_item(
            "sinkage_rear_m",
            PyArray1::from_vec(py, of(|x| x.sinkage_rear_m)),
        )?;
        d.set_item("slip", PyArray1::from_vec(py, of(|x| x.slip)))?;
        Ok(d)
    }
}

#[pymethods]
impl Terrain {
    /// `scene`'s `[terrain]`, `[soil]`, `[[soils]]` and `[soil_map]` on `adapter` ("auto",
    /// "gpu", "software" or "cpu": the CPU twins), with no bodies yet.
    #[new]
    #[pyo3(signature = (scene, adapter="auto"))]
    fn new(py: Python<'_>, scene: &Scene, adapter: &str) -> PyResult<Self> {
        let p = scene.params()?;
        let k = kernels(py, adapter)?;
        let t = py
            .detach(|| rutgrid::terrain::Terrain::new(&p, k))
            .map_err(err)?;
        Ok(Terrain {
            inner: Mutex::new(t),
            params: p,
        })
    }

    /// Add a track's lower run (or, with both radii 0, a plate): straight length and width
    /// [m], front and rear wheel radii [m], grouser height [m]. Returns its id (0, 1, …).
    #[pyo3(signature = (length_m, width_m, r_front_m=0.0, r_rear_m=0.0, grouser_h_m=0.0))]
    fn add_track(
        &self,
        length_m: f32,
        width_m: f32,
        r_front_m: f32,
        r_rear_m: f32,
        grouser_h_m: f32,
    ) -> PyResult<usize> {
        let mut shape = FootprintShape::plate(length_m, width_m);
        shape.r_front = r_front_m;
        shape.r_rear = r_rear_m;
        shape.grouser_h = grouser_h_m;
        Ok(self.lock().add_body(shape).map_err(err)?.0)
    }

    /// Add the scene's `[vehicle]` tracks as its own run builds them (profiled ends,
    /// grousers, trapezoid); returns their ids, in the scene's order.
    fn add_scene_tracks(&self) -> PyResult<Vec<usize>> {
        let ids = self.lock().add_tracks_of(&self.params).map_err(err)?;
        Ok(ids.into_iter().map(|i| i.0).collect())
    }

    /// Set body `id`'s state for the next step: the centre of its lower run's bottom [m],
    /// yaw, pitch (nose up > 0) and roll (left up > 0) [rad], the centre's velocity [m/s]
    /// and the angular velocity [rad/s] (world frame), the belt speed relative to the frame
    /// [m/s] (> 0 drives forward) and the slip [-] (Reece's slip sinkage reads it). The
    /// vectors are any sequence of three numbers (tuple, list, numpy array).
    #[pyo3(signature = (id, center_m, yaw=0.0, pitch=0.0, roll=0.0, velocity_mps=vec![0.0; 3], omega_rps=vec![0.0; 3], belt_mps=0.0, slip=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn set_state(
        &self,
        id: i64,
        center_m: Vec<f32>,
        yaw: f32,
        pitch: f32,
        roll: f32,
        velocity_mps: Vec<f32>,
        omega_rps: Vec<f32>,
        belt_mps: f32,
        slip: f32,
    ) -> PyResult<()> {
        let pose = FootprintPose {
            center: vec3("center_m", center_m)?,
            yaw,
            pitch,
            roll,
            velocity: vec3("velocity_mps", velocity_mps)?,
            omega: vec3("omega_rps", omega_rps)?,
            v_belt: belt_mps,
            slip,
            belt_phase: 0.0,
        };
        let mut t = self.lock();
        let id = t.body_id(id).map_err(err)?;
        t.set_state(id, pose).map_err(err)
    }

    /// Every body's wrench over `dt_s` [s] in its current state, the soil unchanged: a dict
    /// of arrays, one row per body (`force_N` and `moment_Nm` (n, 3) about each body's
    /// centre, world frame; `normal_N`, `thrust_N`, `R_grid_N`, `area_m2`; the diagnostics
    /// `sinkage_front_m`, `sinkage_rear_m` below the original surface and `slip`).
    fn evaluate<'py>(&self, py: Python<'py>, dt_s: f32) -> PyResult<Bound<'py, PyDict>> {
        let (w, diag) = py
            .detach(|| {
                let mut t = self.lock();
                t.evaluate(dt_s).map(|w| (w, t.all_diagnostics()))
            })
            .map_err(err)?;
        Self::wrenches(py, &w, &diag)
    }

    /// Step the soil over `dt_s` [s] with every body in its current state (the soil's history
    /// updated; the GIL released meanwhile); returns the wrenches as `evaluate` does.
    fn step<'py>(&self, py: Python<'py>, dt_s: f32) -> PyResult<Bound<'py, PyDict>> {
        let (w, diag) = py
            .detach(|| {
                let mut t = self.lock();
                t.step(dt_s).map(|w| (w, t.all_diagnostics()))
            })
            .map_err(err)?;
        Self::wrenches(py, &w, &diag)
    }

    /// A grid field over `region` ([x0, x1, y0, y1] m; `None`: the whole terrain), as
    /// `Simulation.field` gives it (`rutgrid.field_names()`).
    #[pyo3(signature = (name, region=None))]
    fn field<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        region: Option<(f32, f32, f32, f32)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        field_of(py, name, region, |f, r| {
            py.detach(|| fields::grid_field(self.lock().grid_mut(), f, r))
        })
    }

    /// Save the terrain's grid to `path` (a state file: `rutgrid.load_state`, `rutgrid
    /// render`), with its bodies' footprints.
    fn save_state(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let name = self.params.name.clone();
        py.detach(|| rutgrid::output::state::save_terrain(&mut self.lock(), &name, &path))
            .map_err(err)
    }

    /// Give body `id` a belt lower run (docs/physics.md, "Track systems"): `heights_m`, 2
    /// to 128 node heights [m] above the straight run's line, evenly spaced from its rear
    /// end to its front end (any sequence of finite heights within ± the run's length;
    /// empty: the rigid run again). The next steps press the soil with that shape.
    fn set_belt(&self, id: i64, heights_m: Vec<f32>) -> PyResult<()> {
        let mut t = self.lock();
        let id = t.body_id(id).map_err(err)?;
        t.set_belt(id, &heights_m).map_err(err)
    }

    /// Body `id`'s load by belt node in the last step (rear end first), an (n, 2) array:
    /// the pressure force and the shear force along the track [N] of the straight run's
    /// cells nearest each node; `None` for a rigid run or before a step; refused for an id
    /// no body has.
    fn belt_rows<'py>(&self, py: Python<'py>, id: i64) -> PyResult<Option<Bound<'py, PyAny>>> {
        let t = self.lock();
        let Some(rows) = t.belt_rows(t.body_id(id).map_err(err)?).map_err(err)? else {
            return Ok(None);
        };
        let n = rows.len();
        let flat: Vec<f64> = rows.into_iter().flatten().collect();
        Ok(Some(
            PyArray1::from_vec(py, flat).reshape([n, 2])?.into_any(),
        ))
    }

    /// The bodies added so far.
    #[getter]
    fn n_bodies(&self) -> usize {
        self.lock().n_bodies()
    }
}
