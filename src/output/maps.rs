//! Rut maps as files: render on the device, then compose the picture (colour bar, scale bar).

use std::path::Path;

use super::picture::write_map_png;
use crate::error::Error;
use crate::grid::GridSpec;
use crate::render::{MapRequest, RenderedMap};

/// Write `map` (rendered from grid `g` for `req`) as a PNG with its colour and scale bars.
pub fn write_map(
    g: &GridSpec,
    req: &MapRequest,
    map: &RenderedMap,
    path: &Path,
) -> Result<(), Error> {
    let (_, _, nx, _) = req.cell_region(g);
    let mpp = nx as f64 * g.cell_m as f64 / map.width as f64;
    write_map_png(path, map, req.field, mpp)
}

/// Render the simulation's grid for `req` and write the map to `path`.
pub fn write_sim_map(
    sim: &mut crate::sim::Simulation,
    req: &MapRequest,
    path: &Path,
) -> Result<(), Error> {
    let map = sim.render(req)?;
    write_map(sim.grid().spec(), req, &map, path)
}
