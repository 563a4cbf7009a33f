//! Rut cross-sections: the surface across the grid at one x, beside the original surface,
//! as `section.csv` (`y_m, surface_m, original_m, depth_m`) and `section.png`.

use std::path::Path;

use super::line_plot::{write_plot_png, Panel};
use super::Table;
use crate::error::Error;
use crate::sim::Simulation;

/// (y, surface, original) of the cells of the grid column containing world x = `x` [m].
pub fn cross_section(sim: &mut Simulation, x: f32) -> Result<Vec<[f64; 3]>, Error> {
    let g = *sim.grid().spec();
    let Some((ix, _)) = g.cell_at(x, g.y0 + 0.5 * g.cell_m) else {
        let [x0, x1, ..] = g.extent_shown();
        return Err(Error::Argument(format!(
            "--section {x}: allowed {x0} … {x1} m (the terrain's x extent)"
        )));
    };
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
