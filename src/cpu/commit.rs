//! CPU twin of `shaders/commit.wgsl`.

use crate::footprint::{Eval, Footprint};
use crate::grid::{
    Cell, Params, F_BOGGED, F_IN_CONTACT, F_SHEARED_PREV, PASS_MASK, TILE, TILE_CELLS,
};
use crate::soil::{self, SoilGpu, PRESSURE_PEAT};

use super::contact::best_footprint;
use crate::backend::TILE_ID_MASK;

/// Twin of `commit_cell` in commit.wgsl.
pub fn commit_cell(
    p: &Params,
    s: &SoilGpu,
    fps: &[Footprint],
    mask: u32,
    c: &Cell,
    x: f32,
    y: f32,
) -> Cell {
    match best_footprint(p, s, fps, mask, c, x, y) {
        Some((kb, best)) if best.engaged => committed(s, &fps[kb], c, &best),
        _ => released(s, c),
    }
}

/// Twin of `released` in soil.wgsl: the pass ends, the surface rebounds elastically.
pub fn released(s: &SoilGpu, c: &Cell) -> Cell {
    let mut o = *c;
    o.flags = c.flags & !F_IN_CONTACT;
    o.surf = c.z0 - c.ss - soil::rebound_sinkage(s, c.z1);
    o.p = 0.0;
    o.tau = 0.0;
    o
}

/// Twin of `committed` in soil.wgsl: the cell after this step under footprint `fp`.
pub fn committed(s: &SoilGpu, fp: &Footprint, c: &Cell, e: &Eval) -> Cell {
    let mut o = *c;
    let mut passes = c.flags & PASS_MASK;
    let mut flags = c.flags;
    if c.flags & F_IN_CONTACT == 0 {
        flags &= !F_SHEARED_PREV;
        if passes > 0 && c.jmax >= s.sheared_after_m {
            flags |= F_SHEARED_PREV;
        }
        passes = (passes + 1).min(PASS_MASK);
    }
    flags = (flags & !PASS_MASK) | passes | F_IN_CONTACT;
    if s.pressure_model == PRESSURE_PEAT && e.zc > s.mat_thickness_m {
        flags |= F_BOGGED;
    }
    o.flags = flags;
    if e.hit && e.zc > c.z1 {
        o.z1 = e.zc;
        o.p1 = e.p;
    }
    let jl = e.j.length();
    o.jx = e.j.x;
    o.jy = e.j.y;
    o.jmax = c.jmax.max(jl);
    o.ss = c.ss.max(soil::slip_sinkage_target(
        s,
        fp.slip,
        fp.grouser_h,
        fp.half_len,
        jl,
        e.zc,
    ));
    o.surf = if e.hit {
        e.bottom
    } else {
        c.z0 - o.ss - soil::rebound_sinkage(s, c.z1)
    };
    o.p = e.p;
    o.tau = e.tau;
    o
}

/// Twin of the `commit` kernel over the tiles in `tiles`.
pub fn commit(p: &Params, s: &SoilGpu, fps: &[Footprint], tiles: &[[u32; 2]], cells: &mut [Cell]) {
    for &[entry, slot] in tiles.iter().take(p.n_tiles as usize) {
        let tile = entry & TILE_ID_MASK;
        let mask = entry >> 24;
        let tx = tile % p.ntx;
        let ty = tile / p.ntx;
        for row in 0..TILE {
            let iy = ty * TILE + row;
            for col in 0..TILE {
                let ix = tx * TILE + col;
                if ix >= p.nx || iy >= p.ny {
                    continue;
                }
                let idx = (slot * TILE_CELLS + row * TILE + col) as usize;
                let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
                cells[idx] = commit_cell(p, s, fps, mask, &cells[idx], x, y);
            }
        }
    }
}
