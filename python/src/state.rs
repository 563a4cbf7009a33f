//! `rutgrid.State`: a saved grid state, read back and rendered.

use super::*;

#[pyclass(module = "rutgrid._rutgrid", frozen)]
pub(crate) struct State {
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
        field_of(py, name, region, |f, r| {
            let mut g = self.grid.lock().unwrap_or_else(|p| p.into_inner());
            fields::grid_field(&mut g, f, r)
        })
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
pub(crate) fn load_state(py: Python<'_>, path: PathBuf) -> PyResult<State> {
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
