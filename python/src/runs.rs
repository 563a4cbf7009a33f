//! Whole runs and listings: the plate and the rig, adapters, fields, sweeps, the soil
//! library and the command line.

use super::*;

/// Run a whole body (plate or rig) with the GIL released, checking signals between steps.
pub(crate) fn record(
    py: Python<'_>,
    mut sim: rutgrid::Simulation,
) -> PyResult<(Vec<String>, Vec<Vec<f64>>)> {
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
pub(crate) fn plate<'py>(
    py: Python<'py>,
    scene: &Scene,
    adapter: &str,
) -> PyResult<Bound<'py, PyDict>> {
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
pub(crate) fn drawbar<'py>(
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
pub(crate) fn adapters() -> Vec<(String, String, bool)> {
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
pub(crate) fn field_names() -> Vec<&'static str> {
    fields::FIELD_NAMES.to_vec()
}

/// Plan a sweep file into `out` (as `rutgrid sweep plan`); returns the number of points.
/// `force`: replace another plan already in `out` (its points and results are deleted).
#[pyfunction]
#[pyo3(signature = (file, out, sets=Vec::new(), adapter="auto", max_parallel=None, force=false))]
pub(crate) fn sweep_plan(
    py: Python<'_>,
    file: PathBuf,
    out: PathBuf,
    sets: Vec<String>,
    adapter: &str,
    max_parallel: Option<i64>,
    force: bool,
) -> PyResult<usize> {
    choice(adapter)?;
    let max_parallel = match max_parallel {
        None => rutgrid::sweep::LauncherOptions::cores(),
        Some(k) => usize::try_from(k).map_err(|_| {
            msg(format!(
                "max_parallel={k}: allowed 1 to {}",
                rutgrid::sweep::MAX_PARALLEL
            ))
        })?,
    };
    let o = rutgrid::sweep::LauncherOptions {
        adapter: adapter.to_string(),
        max_parallel,
        exe: "rutgrid".into(),
        force,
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
pub(crate) fn sweep_run(
    py: Python<'_>,
    dir: PathBuf,
    index: i64,
    adapter: Option<&str>,
) -> PyResult<String> {
    let c = adapter.map(choice).transpose()?;
    let index = usize::try_from(index)
        .map_err(|_| msg(format!("sweep point {index}: a point index is 0 or more")))?;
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
pub(crate) fn sweep_status(dir: PathBuf) -> PyResult<Vec<(usize, String)>> {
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

/// Collect the sweep in `dir` (as `rutgrid sweep collect`, `per_lane` as `--per-lane`: a
/// row per lane of each mission point): writes results.csv and results.parquet; returns
/// the number of rows.
#[pyfunction]
#[pyo3(signature = (dir, per_lane=false))]
pub(crate) fn sweep_collect(py: Python<'_>, dir: PathBuf, per_lane: bool) -> PyResult<usize> {
    let opts = rutgrid::sweep::CollectOptions {
        per_lane,
        ..Default::default()
    };
    py.detach(|| rutgrid::sweep::collect(&dir, &opts))
        .map(|r| r.rows.len())
        .map_err(err)
}

/// The soil library (`soil.preset = "NAME"`): per soil (name, source, note, its [soil]
/// table as JSON text).
#[pyfunction]
pub(crate) fn soils() -> Vec<(String, String, String, String)> {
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
pub(crate) fn cli(py: Python<'_>, argv: Vec<String>, exe: Option<String>) -> i32 {
    let args = argv.into_iter().map(Into::into).collect();
    // The command line speaks in its flags, also inside this Python process; the module's
    // own calls go on in keyword arguments afterwards.
    let was = rutgrid::face::set(rutgrid::face::Face::Cli);
    let code = py.detach(|| cli_main::main_with(args, exe));
    rutgrid::face::set(was);
    code
}
