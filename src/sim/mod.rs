//! `Simulation`: the one owner of a run. It holds the resolved [`Params`], the
//! [`Terrain`] (the [`SoilGrid`] and through it the kernels, with the body's contact
//! bodies on it), the clock, and the driven body — the vehicle
//! (`rutgrid run`), the bevameter plate (`rutgrid plate`) or the drawbar rig
//! (`rutgrid drawbar`). [`Simulation::step`] advances one step; [`Simulation::run`] runs to
//! the end, handing every output row to an [`Observer`].
//!
//! A step: the body sets its contact bodies' states on the terrain → the grid evaluates
//! contact, reduces the wrenches and commits the cells (one submission on the GPU) → the
//! body integrates under the wrenches → the body may emit a row. The plate and the rig
//! evaluate several trial poses before they commit one (bisection, Newton); that too
//! happens inside their step. Nothing outside `sim/` reaches into the grid.

pub mod drawbar;
pub mod plate;
mod rig_balance;
pub mod rig_closed_form;
pub mod rig_of_vehicle;
pub mod vehicle;

use crate::error::Error;
use crate::kernels::{BackendInfo, Kernels};
use crate::params::Params;
use crate::render::{MapRequest, RenderedMap};
use crate::soil_grid::SoilGrid;
use crate::terrain::Terrain;

pub use drawbar::{check_passes, parse_slips, DrawbarRun};
pub use plate::PlateRun;
pub use vehicle::VehicleRun;

static INTERRUPT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Ask every running [`Simulation::run`] to stop before its next step (the binary calls it
/// on SIGINT/SIGTERM): the run returns [`Error::Interrupted`] and its caller's clean-up runs.
pub fn request_interrupt() {
    INTERRUPT.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// Whether [`request_interrupt`] was called.
pub fn interrupted() -> bool {
    INTERRUPT.load(std::sync::atomic::Ordering::SeqCst)
}

/// The step count. The time step has one holder: `sim.dt_s` in [`Params::clock`] for the
/// vehicle and the plate, the rig's own for each slip ([`Simulation::dt_s`] asks the body).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Steps taken so far (grid commits of the driven body).
    pub steps: u64,
}

/// The body a simulation drives.
pub enum Body {
    /// A vehicle on its drive schedule.
    Vehicle(Box<VehicleRun>),
    /// A bevameter plate pressed through target pressures.
    Plate(PlateRun),
    /// The thrust–slip rig over a list of slips.
    Drawbar(Box<DrawbarRun>),
}

/// What a driven body does each step.
pub(crate) trait Driven {
    /// Column names of the rows this body emits.
    fn header(&self) -> Vec<String>;
    /// Add the body's contact bodies to `terrain` (once, before the first step).
    fn attach(&mut self, terrain: &mut Terrain) -> Result<(), Error>;
    /// Advance one step on `terrain`; `Some(row)` when the step produced an output row.
    fn step(
        &mut self,
        p: &Params,
        terrain: &mut Terrain,
        clock: &mut Clock,
    ) -> Result<Option<Vec<f64>>, Error>;
    /// The step [s] the body takes next.
    fn dt_s(&self, p: &Params) -> f32;
    /// Whether the body has nothing left to do.
    fn finished(&self) -> bool;
    /// "ok", or why the body stopped early.
    fn status(&self) -> &str;
    /// Simulated time reached [s] (from t = 0).
    fn time_s(&self) -> f64;
    /// Fraction of the run done, 0…1.
    fn progress(&self) -> f64;
}

/// Receives what a run produces.
pub trait Observer {
    /// One output row (columns as [`Simulation::header`]).
    fn row(&mut self, _row: &[f64]) -> Result<(), Error> {
        Ok(())
    }
    /// Called after every step that left the run going (frames, progress bars,
    /// controllers that change the drive between steps).
    fn after_step(&mut self, _sim: &mut Simulation) -> Result<(), Error> {
        Ok(())
    }
}

/// An observer that keeps every row.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// The rows in order.
    pub rows: Vec<Vec<f64>>,
}

impl Observer for Recorder {
    fn row(&mut self, row: &[f64]) -> Result<(), Error> {
        self.rows.push(row.to_vec());
        Ok(())
    }
}

fn check_first_reach(params: &Params, fps: &[crate::footprint::Footprint]) -> Result<(), Error> {
    crate::soil_grid::check_tiles(&params.grid)?;
    // The device may bind fewer (Kernels::max_step_tiles): that is checked at the step.
    let max = crate::grid::MAX_REDUCED_TILES;
    crate::soil_grid::check_reach(&params.grid, params.soil(), fps, max).map(|_| ())
}

/// A step's error as the scene's user reads it: a step that reaches more tiles than the
/// adapter reduces names the scene file, its cell size and a coarser one that would do.
fn in_scene(params: &Params, e: Error) -> Error {
    match e {
        Error::TooManyActiveTiles { tiles, max } => {
            let cell_m = params.grid.cell_m;
            let exact = cell_m as f64 * (tiles as f64 / max as f64).sqrt();
            // Two significant digits, rounded up.
            let unit = 10f64.powf(exact.log10().floor() - 1.0);
            Error::SceneStepTooLarge {
                path: params.source.clone(),
                cell_m,
                tiles,
                max,
                coarser: ((exact / unit).ceil() * unit) as f32,
            }
        }
        e => e,
    }
}

/// A simulation: resolved parameters, the terrain, the clock and the driven body.
pub struct Simulation {
    params: Params,
    terrain: Terrain,
    clock: Clock,
    body: Body,
    /// Why the run stopped early on a non-finite output (see [`Simulation::step`]).
    stopped: Option<String>,
}

impl Simulation {
    fn with_body(params: Params, kernels: Box<dyn Kernels>, mut body: Body) -> Result<Self, Error> {
        let mut terrain = Terrain::new(&params, kernels)?;
        match &mut body {
            Body::Vehicle(v) => v.attach(&mut terrain)?,
            Body::Plate(p) => p.attach(&mut terrain)?,
            Body::Drawbar(d) => d.attach(&mut terrain)?,
        }
        Ok(Simulation {
            clock: Clock { steps: 0 },
            params,
            terrain,
            body,
            stopped: None,
        })
    }

    /// Refuses, before a device is opened, what a vehicle run's first step would refuse:
    /// a terrain with more tiles than a tile id names, or tracks whose footprints at the
    /// start reach more tiles than one step reduces (the CLI calls it before it opens an
    /// adapter, so a too-fine `terrain.cell_m` is refused at once).
    pub fn check_vehicle(params: &Params) -> Result<(), Error> {
        let run = VehicleRun::new(params)?;
        check_first_reach(params, &run.vehicle.footprints(0.0))
    }

    /// As [`Simulation::check_vehicle`], for the scene's bevameter plate.
    pub fn check_plate(params: &Params) -> Result<(), Error> {
        let run = PlateRun::new(params)?;
        check_first_reach(params, &[run.first_footprint()])
    }

    /// The scene's vehicle on `kernels` (errors if the scene has no `[vehicle]`).
    pub fn vehicle(params: Params, kernels: Box<dyn Kernels>) -> Result<Self, Error> {
        let run = VehicleRun::new(&params)?;
        Self::with_body(params, kernels, Body::Vehicle(Box::new(run)))
    }

    /// The scene's bevameter plate on `kernels` (errors if the scene has no `[plate]`).
    pub fn plate(params: Params, kernels: Box<dyn Kernels>) -> Result<Self, Error> {
        let run = PlateRun::new(&params)?;
        Self::with_body(params, kernels, Body::Plate(run))
    }

    /// The scene's rig at each of `slips`, `passes` passes over the same rut per slip
    /// (the last one reported), on `kernels` (errors if the scene has no `[rig]` or the
    /// terrain is too small for it).
    /// The drawbar rig of the scene's `[rig]`, or, without one, of its vehicle's first
    /// driven track ([`rig_of_vehicle::with_rig`]; `--track` picks another beforehand).
    pub fn drawbar(
        params: Params,
        kernels: Box<dyn Kernels>,
        slips: Vec<f32>,
        passes: u32,
    ) -> Result<Self, Error> {
        let params = rig_of_vehicle::with_rig(params, None)?;
        let run = DrawbarRun::new(&params, slips, passes)?;
        Self::with_body(params, kernels, Body::Drawbar(Box::new(run)))
    }

    fn driven(&self) -> &dyn Driven {
        match &self.body {
            Body::Vehicle(v) => v.as_ref(),
            Body::Plate(p) => p,
            Body::Drawbar(d) => d.as_ref(),
        }
    }

    /// Advance one step; returns the output row when this step produced one. A row with a
    /// non-finite value is not returned: the run stops, its status naming the first such
    /// column and the time, so an "ok" run has only finite rows.
    pub fn step(&mut self) -> Result<Option<Vec<f64>>, Error> {
        if self.stopped.is_some() {
            return Ok(None);
        }
        let Simulation {
            params,
            terrain,
            clock,
            body,
            ..
        } = self;
        let driven: &mut dyn Driven = match body {
            Body::Vehicle(v) => v.as_mut(),
            Body::Plate(p) => p,
            Body::Drawbar(d) => d.as_mut(),
        };
        let row = driven
            .step(params, terrain, clock)
            .map_err(|e| in_scene(params, e))?;
        if let Some(r) = &row {
            if let Some(i) = r.iter().position(|v| !v.is_finite()) {
                let header = self.header();
                let name = header.get(i).map_or("?", |s| s.as_str());
                self.stopped = Some(format!(
                    "stopped at t = {:.3} s: {name} is not finite ({})",
                    self.time_s(),
                    r[i]
                ));
                return Ok(None);
            }
        }
        Ok(row)
    }

    /// Run to the end, handing each row to `obs`. A physical stop (divergence, a track
    /// leaving the terrain) ends the run with [`Simulation::status`] saying why; only
    /// device and input failures are errors.
    pub fn run(&mut self, obs: &mut dyn Observer) -> Result<(), Error> {
        while !self.finished() {
            if interrupted() {
                return Err(Error::Interrupted);
            }
            if let Some(row) = self.step()? {
                obs.row(&row)?;
            }
            if self.status() == "ok" {
                obs.after_step(self)?;
            }
        }
        self.settle_flow()
    }

    /// With soil flow: relax the loose soil of every stored tile to the repose angle
    /// ([`crate::params::defaults::FINAL_RELAX_ITERATIONS`] sweeps), as at the end of
    /// [`Simulation::run`]; the tiles the footprints left were relaxed only while near them.
    pub fn settle_flow(&mut self) -> Result<(), Error> {
        self.terrain
            .grid_mut()
            .relax_all(crate::params::defaults::FINAL_RELAX_ITERATIONS)
    }

    /// Run to the end and keep every row.
    pub fn record(&mut self) -> Result<Vec<Vec<f64>>, Error> {
        let mut rec = Recorder::default();
        self.run(&mut rec)?;
        Ok(rec.rows)
    }

    /// Column names of the rows.
    pub fn header(&self) -> Vec<String> {
        self.driven().header()
    }
    /// Whether the run is over.
    pub fn finished(&self) -> bool {
        self.stopped.is_some() || self.driven().finished()
    }
    /// "ok", or why the run stopped early.
    pub fn status(&self) -> &str {
        match &self.stopped {
            Some(s) => s,
            None => self.driven().status(),
        }
    }
    /// Simulated time reached [s] (from t = 0; settle not included).
    pub fn time_s(&self) -> f64 {
        self.driven().time_s()
    }
    /// Fraction done, 0…1.
    pub fn progress(&self) -> f64 {
        self.driven().progress()
    }
    /// The step [s] the body takes next: `sim.dt_s`, or the rig's for its current slip.
    pub fn dt_s(&self) -> f32 {
        self.driven().dt_s(&self.params)
    }
    /// The clock.
    pub fn clock(&self) -> &Clock {
        &self.clock
    }
    /// The resolved parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The driven body.
    pub fn body(&self) -> &Body {
        &self.body
    }
    /// The terrain: the grid and the body's contact bodies on it.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }
    /// The grid (geometry, stored tiles, device; read-only).
    pub fn grid(&self) -> &SoilGrid {
        self.terrain.grid()
    }
    /// The device running the kernels.
    pub fn backend_info(&self) -> BackendInfo {
        self.terrain.grid().backend_info()
    }
    /// What the run did to the soil's volume (see [`crate::soil_grid::SoilVolume`]).
    pub fn soil_volume(&mut self) -> Result<crate::soil_grid::SoilVolume, Error> {
        self.terrain.grid_mut().soil_volume()
    }
    /// Render a rut map of the grid on its device.
    pub fn render(&mut self, req: &MapRequest) -> Result<RenderedMap, Error> {
        self.terrain.grid_mut().render(req)
    }
    /// The oblique 3-D view of the grid (see [`SoilGrid::view`]).
    pub fn view(
        &mut self,
        req: &MapRequest,
        view: &crate::view::ViewRequest,
        fps: &[crate::footprint::Footprint],
    ) -> Result<crate::view::ViewImage, Error> {
        self.terrain.grid_mut().view(req, view, fps)
    }
    /// Every cell, read back (see [`SoilGrid::cells`]; tests, exports, small grids).
    pub fn cells(&mut self) -> Result<Vec<crate::grid::Cell>, Error> {
        self.terrain.grid_mut().cells()
    }
    /// The cells of a window of the grid, row-major (see [`SoilGrid::window_cells`]).
    pub fn window_cells(
        &mut self,
        ix0: u32,
        iy0: u32,
        nx: u32,
        ny: u32,
    ) -> Result<Vec<crate::grid::Cell>, Error> {
        self.terrain.grid_mut().window_cells(ix0, iy0, nx, ny)
    }
    /// Drive one side's sprockets at `omega_dps` [deg/s] from the next step on, instead of
    /// the scene's schedule (`None`: back to the schedule). Side 0 is left, 1 right. For
    /// controllers in the loop; only a vehicle has sprockets.
    pub fn set_drive(&mut self, side: usize, omega_dps: Option<f32>) -> Result<(), Error> {
        let Body::Vehicle(v) = &mut self.body else {
            return Err(Error::Argument(
                "only a vehicle run has sprockets to drive".into(),
            ));
        };
        if side > 1 {
            return Err(Error::Argument(format!(
                "side {side}: 0 (left) or 1 (right)"
            )));
        }
        if let Some(w) = omega_dps {
            if !w.is_finite() || w.abs() > 36_000.0 {
                return Err(Error::Argument(format!(
                    "sprocket speed {w} deg/s: allowed [-36000, 36000]"
                )));
            }
        }
        v.vehicle.drive_override[side] = omega_dps.map(f32::to_radians);
        Ok(())
    }
    /// The row (columns as [`Simulation::header`]) of the state after the last step,
    /// whether or not it was due an output row; `None` before the first step or for
    /// bodies other than a vehicle.
    pub fn current_row(&self) -> Option<Vec<f64>> {
        match &self.body {
            Body::Vehicle(v) => v.current_row(&self.params),
            _ => None,
        }
    }
    /// Hold at most `tiles` tiles of the grid on the device; older ones move to host memory
    /// and back (see [`SoilGrid::set_resident_limit`]). Results do not change.
    pub fn set_resident_limit(&mut self, tiles: usize) {
        self.terrain.grid_mut().set_resident_limit(tiles);
    }
    /// Every stored tile, compacted in tile order (see [`SoilGrid::stored`]).
    pub fn stored(&mut self) -> Result<(Vec<u32>, Vec<crate::grid::Cell>), Error> {
        self.terrain.grid_mut().stored()
    }
    /// The grid, for writing its state file ([`crate::output::state::save_state`]).
    pub(crate) fn grid_for_state(&mut self) -> Result<&mut SoilGrid, Error> {
        Ok(self.terrain.grid_mut())
    }
    /// The vehicle run, when the body is a vehicle.
    pub fn vehicle_run(&self) -> Option<&VehicleRun> {
        match &self.body {
            Body::Vehicle(v) => Some(v),
            _ => None,
        }
    }
    /// The plate run, when the body is a plate.
    pub fn plate_run(&self) -> Option<&PlateRun> {
        match &self.body {
            Body::Plate(p) => Some(p),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_past_the_adapters_tiles_names_the_scene_its_cell_and_a_coarser_one() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_four_track.toml");
        let p = Params::load(&path, &["terrain.cell_m = 0.0005".to_string()]).unwrap();
        let e = in_scene(
            &p,
            Error::TooManyActiveTiles {
                tiles: 65_520,
                max: 10_922,
            },
        );
        let Error::SceneStepTooLarge { coarser, .. } = &e else {
            panic!("not mapped: {e}");
        };
        // Tiles scale with 1/h²: the suggestion brings 65 520 tiles to at most the limit,
        // and is the smallest two-digit value that does.
        let tiles_at = |h: f32| 65_520.0 * (0.0005 / h as f64).powi(2);
        assert!(tiles_at(*coarser) <= 10_922.0, "{coarser}");
        assert!(tiles_at(*coarser - 0.0001) > 10_922.0, "{coarser}");
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!("{}: terrain.cell_m = 0.0005 ", path.display())),
            "{msg}"
        );
        assert!(
            msg.contains("65520 tiles")
                && msg.contains("at most 10922")
                && msg.contains("about 0.0013 m or coarser"),
            "{msg}"
        );
        assert!(!msg.contains('\n'));
        // Any other error passes through as it is.
        let other = in_scene(&p, Error::Argument("x".into()));
        assert!(matches!(other, Error::Argument(_)));
    }
}
