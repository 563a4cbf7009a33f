//! `rutgrid.Simulation`: a vehicle run stepped from Python, its rows, fields and pictures.

use super::*;

pub(crate) struct Inner {
    sim: rutgrid::Simulation,
    rows: Vec<Vec<f64>>,
}

/// A vehicle run of a scene on the chosen adapter, stepped from Python.
#[pyclass(module = "rutgrid._rutgrid", frozen)]
pub(crate) struct Simulation {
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
        // A scene it cannot run is refused before its warnings are said (as the CLI does).
        rutgrid::Simulation::check_vehicle(&p).map_err(err)?;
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

    /// How the mission ended (status, x_m, y_m, t_s, progress_m, path_length_m,
    /// least_time_s), or None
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
        d.set_item("least_time_s", m.least_time_s)?;
        Ok(Some(d))
    }

    /// lanes.csv's table from the rows so far (per lane its mean slips and sinkage, time,
    /// distance, energy, cross-track errors) as columns, or None without `[vehicle.path]`.
    fn lanes<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let g = self.lock();
        rutgrid::output::mission::lanes(&self.header, &g.rows)
            .map(|(h, r)| columns(py, &h, &r))
            .transpose()
    }

    /// field.json's content for the grid as it stands, as JSON text.
    fn field_report_json(&self, py: Python<'_>) -> PyResult<String> {
        py.detach(|| rutgrid::output::mission::field_report(&mut self.lock().sim))
            .map(|v| v.to_string())
            .map_err(err)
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
        self.lock().sim.dt_s() as f64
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
        field_of(py, name, region, |f, r| {
            py.detach(|| fields::field(&mut self.lock().sim, f, r))
        })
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
