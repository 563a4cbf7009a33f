//! CPU twin of `shaders/commit.wgsl`.

use super::footprints::{best_footprint, cell_soil, load_cell, store_cell, tile_at};
use super::soil::{committed, released};
use crate::footprint::Footprint;
use crate::grid::{Cell, DispatchParams, TILE, TILE_CELLS};
use crate::soil::SoilTable;

/// Twin of `commit_cell` in commit.wgsl.
#[allow(clippy::too_many_arguments)]
pub fn commit_cell(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    belt: &[f32],
    c: &Cell,
    x: f32,
    y: f32,
    mask: u32,
) -> Cell {
    let best = best_footprint(p, soils, fps, belt, c, x, y, mask);
    let s = cell_soil(soils, c);
    if !best.e.engaged {
        return released(s, c);
    }
    committed(s, c, &best.e)
}

/// Twin of the `commit` kernel over the tiles in `tiles`.
pub fn commit(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    belt: &[f32],
    tiles: &[[u32; 2]],
    cells: &mut [Cell],
) {
    for &e in tiles.iter().take(p.n_tiles as usize) {
        let at = tile_at(p, e);
        for row in 0..TILE {
            let iy = at.iy0 + row;
            for col in 0..TILE {
                let ix = at.ix0 + col;
                if ix >= p.nx || iy >= p.ny {
                    continue;
                }
                let idx = (at.slot * TILE_CELLS + row * TILE + col) as usize;
                let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
                let c = commit_cell(p, soils, fps, belt, &load_cell(cells, idx), x, y, at.mask);
                store_cell(cells, idx, c);
            }
        }
    }
}

/// [`crate::kernels::Pass::Commit`]: `commit` over the commit tiles.
pub(super) fn commit_pass(k: &mut super::CpuKernels, i: &crate::kernels::StepInputs) {
    commit(
        i.commit_params,
        i.soils,
        i.fps,
        i.belt,
        i.commit_tiles,
        &mut k.cells,
    );
}
