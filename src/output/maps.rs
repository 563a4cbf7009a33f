//! Rut maps as files: render on the device, then compose the picture (axes in metres,
//! colour bar, scale bar), or write the bare map (`--bare`).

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
    if req.bare {
        return super::picture::write_bare_png(path, map);
    }
    let (mpp, extent) = map_scale(g, req, map.width);
    write_map_png(path, map, req.field, mpp, extent)
}

/// Metres per pixel of a map `width` px wide rendered from `g` for `req`, and the rendered
/// cells' outer edges [x0, x1, y0, y1] (for the axes in metres).
pub fn map_scale(g: &GridSpec, req: &MapRequest, width: u32) -> (f64, [f64; 4]) {
    let (ix0, iy0, nx, ny) = req.cell_region(g);
    let h = g.cell_m as f64;
    let mpp = nx as f64 * h / width as f64;
    let (x0, y0) = (g.x0 as f64 + ix0 as f64 * h, g.y0 as f64 + iy0 as f64 * h);
    (mpp, [x0, x0 + nx as f64 * h, y0, y0 + ny as f64 * h])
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
