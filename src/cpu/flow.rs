//! CPU twin of `shaders/flow.wgsl`: deposit the flow on the band cells, then relax loose
//! soil to the repose angle (exchange computed from the old state, then applied).

use super::step::{load_cell, ring_footprint, store_cell};
use crate::footprint::Footprint;
use crate::grid::tiles::{entry_mask, entry_tile, TILE_ID_MASK};
use crate::grid::{Cell, DispatchParams, F_IN_CONTACT, TILE, TILE_CELLS};
use crate::soil::SoilGpu;
use crate::wrench::{MAX_FP, NCOMP, W_DISPLACED, W_RING_AREA};

/// Twin of the `deposit` kernel.
pub fn deposit(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    tiles: &[[u32; 2]],
    cells: &mut [Cell],
    wrenches: &[f32],
) {
    for &[entry, slot] in tiles.iter().take(p.n_tiles as usize) {
        let tile = entry_tile(entry);
        let mask = entry_mask(entry);
        for ly in 0..TILE {
            for lx in 0..TILE {
                let ix = (tile % p.ntx) * TILE + lx;
                let iy = (tile / p.ntx) * TILE + ly;
                if ix >= p.nx || iy >= p.ny {
                    continue;
                }
                let idx = (slot * TILE_CELLS + ly * TILE + lx) as usize;
                let c = load_cell(cells, idx);
                if c.flags & F_IN_CONTACT != 0 {
                    continue;
                }
                let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
                let k = ring_footprint(p, s, fps, x, y, mask);
                if k >= MAX_FP {
                    continue;
                }
                let area = wrenches[k * NCOMP + W_RING_AREA];
                let vol = wrenches[k * NCOMP + W_DISPLACED];
                if area <= 0.0 || vol <= 0.0 {
                    continue;
                }
                let add = s.flow_fraction * vol / area;
                let mut o = c;
                o.zf = c.zf + add;
                o.surf = c.surf + add;
                store_cell(cells, idx, o);
            }
        }
    }
}

/// Twin of `listed`: index of tile `t` in the tile-sorted dispatch list, or n_tiles.
pub fn listed(p: &DispatchParams, tiles: &[[u32; 2]], t: u32) -> u32 {
    let (mut lo, mut hi) = (0u32, p.n_tiles);
    while lo < hi {
        let mid = (lo + hi) / 2;
        let m = tiles[mid as usize][0] & TILE_ID_MASK;
        if m == t {
            return mid;
        }
        if m < t {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    p.n_tiles
}

/// Twin of `neighbour`: the cell (ix, iy) when its tile is listed and it is out of contact.
pub fn neighbour(
    p: &DispatchParams,
    tiles: &[[u32; 2]],
    table: &[u32],
    cells: &[Cell],
    ix: i32,
    iy: i32,
) -> Option<Cell> {
    if ix < 0 || iy < 0 || ix as u32 >= p.nx || iy as u32 >= p.ny {
        return None;
    }
    let (ux, uy) = (ix as u32, iy as u32);
    let t = (uy / TILE) * p.ntx + ux / TILE;
    if listed(p, tiles, t) >= p.n_tiles {
        return None;
    }
    let slot = table[t as usize];
    let c = load_cell(
        cells,
        (slot * TILE_CELLS + (uy % TILE) * TILE + ux % TILE) as usize,
    );
    (c.flags & F_IN_CONTACT == 0).then_some(c)
}

/// Twin of `repose_flux`: loose soil moving from a cell at `hi_s` holding `loose` to a
/// neighbour at `lo_s` [m].
pub fn repose_flux(p: &DispatchParams, s: &SoilGpu, hi_s: f32, lo_s: f32, loose: f32) -> f32 {
    let excess = hi_s - lo_s - p.cell_m * s.tan_repose;
    if excess <= 0.0 || loose <= 0.0 {
        return 0.0;
    }
    (0.125 * excess).min(0.25 * loose)
}

/// Twin of the `relax` kernel: each listed cell's net exchange into `dz`.
pub fn relax(
    p: &DispatchParams,
    s: &SoilGpu,
    tiles: &[[u32; 2]],
    table: &[u32],
    cells: &[Cell],
    dz: &mut Vec<f32>,
) {
    dz.clear();
    dz.resize(p.n_tiles as usize * TILE_CELLS as usize, 0.0);
    for (ti, &[entry, slot]) in tiles.iter().enumerate().take(p.n_tiles as usize) {
        let tile = entry & TILE_ID_MASK;
        for ly in 0..TILE {
            for lx in 0..TILE {
                let li = (ly * TILE + lx) as usize;
                let ix = (tile % p.ntx) * TILE + lx;
                let iy = (tile / p.ntx) * TILE + ly;
                let mut net = 0.0f32;
                if ix < p.nx && iy < p.ny {
                    let c = load_cell(cells, slot as usize * TILE_CELLS as usize + li);
                    if c.flags & F_IN_CONTACT == 0 {
                        for (ox, oy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                            let n =
                                neighbour(p, tiles, table, cells, ix as i32 + ox, iy as i32 + oy);
                            if let Some(n) = n {
                                net -= repose_flux(p, s, c.surf, n.surf, c.zf);
                                net += repose_flux(p, s, n.surf, c.surf, n.zf);
                            }
                        }
                    }
                }
                dz[ti * TILE_CELLS as usize + li] = net;
            }
        }
    }
}

/// Twin of the `relax_apply` kernel.
pub fn relax_apply(p: &DispatchParams, tiles: &[[u32; 2]], cells: &mut [Cell], dz: &[f32]) {
    for (ti, &[_, slot]) in tiles.iter().enumerate().take(p.n_tiles as usize) {
        for li in 0..TILE_CELLS as usize {
            let d = dz[ti * TILE_CELLS as usize + li];
            if d == 0.0 {
                continue;
            }
            let idx = slot as usize * TILE_CELLS as usize + li;
            let mut o = load_cell(cells, idx);
            o.zf += d;
            o.surf += d;
            store_cell(cells, idx, o);
        }
    }
}
