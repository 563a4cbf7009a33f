//! Rut cross-sections: the surface across the grid at one x, beside the original surface,
//! as `section.csv` (`y_m, surface_m, original_m, depth_m`) and `section.png`.

use std::path::Path;

use super::line_plot::{write_plot_png, Panel};
use super::Table;
use crate::error::Error;
use crate::grid::GridSpec;
use crate::sim::Simulation;

/// The grid column of `g` that a section at world x = `x` [m] cuts: `x` finite, within
/// the terrain's x extent [x0, x1) and in one of its cells, else the `--section` refusal.
/// `rutgrid run` asks before the run, [`cross_section`] after it.
pub fn column_at(g: &GridSpec, x: f32) -> Result<u32, Error> {
    let x1 = g.x0 + g.nx as f32 * g.cell_m;
    match g.cell_at(x, g.y0 + 0.5 * g.cell_m) {
        Some((ix, _)) if x.is_finite() && x >= g.x0 && x < x1 => Ok(ix),
        _ => {
            let [ex0, ex1, ..] = g.extent_shown();
            Err(Error::Argument(format!(
                "--section {x}: allowed {ex0} … {ex1} m (the terrain's x extent)"
            )))
        }
    }
}

/// (y, surface, original) of the cells of the grid column containing world x = `x` [m].
pub fn cross_section(sim: &mut Simulation, x: f32) -> Result<Vec<[f64; 3]>, Error> {
    let g = *sim.grid().spec();
    let ix = column_at(&g, x)?;
    let cells = sim.cells()?;
    Ok((0..g.ny)
        .map(|iy| {
            let c = cells[g.index(ix, iy)];
            let (_, y) = g.center(ix, iy);
            [y as f64, c.surf as f64, c.z0 as f64]
        })
        .collect())
}

/// Write `section.csv` and `section.png` of the cross-section at x = `x` into `dir`.
pub fn write(sim: &mut Simulation, x: f32, dir: &Path) -> Result<(), Error> {
    let rows = cross_section(sim, x)?;
    let mut t = Table::new(&["y_m", "surface_m", "original_m", "depth_m"]);
    for r in &rows {
        t.row(&[r[0], r[1], r[2], r[2] - r[1]]);
    }
    t.save(&dir.join("section.csv"))?;
    write_plot_png(
        &dir.join("section.png"),
        1200,
        500,
        &[Panel {
            title: format!("cross-section at x = {x} m: ruts and berms"),
            x_label: "y [m]".into(),
            y_label: "height [m]".into(),
            series: vec![
                (
                    "surface".into(),
                    rows.iter().map(|r| (r[0], r[1])).collect(),
                ),
                (
                    "original surface".into(),
                    rows.iter().map(|r| (r[0], r[2])).collect(),
                ),
            ],
            ..Default::default()
        }],
    )
}
