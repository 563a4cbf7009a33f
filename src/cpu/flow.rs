//! CPU twin of `shaders/flow.wgsl`: deposit the flow on the band cells, then relax loose
//! soil to the repose angle (exchange computed from the old state, then applied).

use super::step::ring_footprint;
use crate::footprint::Footprint;
use crate::grid::tiles::{entry_mask, entry_tile, NO_SLOT, TILE_ID_MASK};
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
                let c = load_loose(cells, idx);
                if !c.free {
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
                add_loose(cells, idx, add);
            }
        }
    }
}

/// Twin of `struct Loose`: what the relaxation reads of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loose {
    /// Surface height [m].
    pub surf: f32,
    /// Loose soil [m].
    pub zf: f32,
    /// Out of contact.
    pub free: bool,
}

/// Twin of `load_loose`: the surface, loose soil and contact flag of cell `i`.
pub fn load_loose(cells: &[Cell], i: usize) -> Loose {
    let c = &cells[i];
    Loose {
        surf: c.surf,
        zf: c.zf,
        free: c.flags & F_IN_CONTACT == 0,
    }
}

/// Twin of `add_loose`: `d` [m] of loose soil onto cell `i` (surface and loose soil rise).
pub fn add_loose(cells: &mut [Cell], i: usize, d: f32) {
    cells[i].surf += d;
    cells[i].zf += d;
}

/// Twin of `neighbour_index`: storage index of a neighbour (in the cell's own tile `slot`
/// at `li_in` when `inside`, else in tile slot `other` at `li_out`), or `NO_SLOT`.
pub fn neighbour_index(
    inside: bool,
    slot: u32,
    li_in: u32,
    other: u32,
    li_out: u32,
    on_grid: bool,
) -> u32 {
    let s = if inside { slot } else { other };
    let li = if inside { li_in } else { li_out };
    if on_grid && s != NO_SLOT {
        s * TILE_CELLS + li
    } else {
        NO_SLOT
    }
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

/// Twin of `exchange`: `net` plus what flows into cell `c` (storage index `own`, `live`: on
/// the grid and free) from the neighbour at storage index `at` (`NO_SLOT`: none) less what
/// flows out to it.
#[allow(clippy::too_many_arguments)]
pub fn exchange(
    p: &DispatchParams,
    s: &SoilGpu,
    cells: &[Cell],
    net: f32,
    c: Loose,
    live: bool,
    own: u32,
    at: u32,
) -> f32 {
    let ok = at != NO_SLOT;
    let n = load_loose(cells, if ok { at } else { own } as usize);
    let use_it = live && ok && n.free;
    let out = net
        - if use_it {
            repose_flux(p, s, c.surf, n.surf, c.zf)
        } else {
            0.0
        };
    out + if use_it {
        repose_flux(p, s, n.surf, c.surf, n.zf)
    } else {
        0.0
    }
}

/// Twin of the `relax` kernel: each listed cell's net exchange into `dz`; `nbr` holds each
/// listed tile's neighbouring slots (right, left, up, down; `NO_SLOT` where none is listed).
pub fn relax(
    p: &DispatchParams,
    s: &SoilGpu,
    tiles: &[[u32; 2]],
    nbr: &[[u32; 4]],
    cells: &[Cell],
    dz: &mut Vec<f32>,
) {
    dz.clear();
    dz.resize(p.n_tiles as usize * TILE_CELLS as usize, 0.0);
    for (ti, &[entry, slot]) in tiles.iter().enumerate().take(p.n_tiles as usize) {
        let tile = entry & TILE_ID_MASK;
        let nb = nbr[ti];
        for ly in 0..TILE {
            for lx in 0..TILE {
                let li = ly * TILE + lx;
                let ix = (tile % p.ntx) * TILE + lx;
                let iy = (tile / p.ntx) * TILE + ly;
                let own = slot * TILE_CELLS + li;
                let c = load_loose(cells, own as usize);
                let live = ix < p.nx && iy < p.ny && c.free;
                let at = [
                    neighbour_index(lx + 1 < TILE, slot, li + 1, nb[0], ly * TILE, ix + 1 < p.nx),
                    neighbour_index(
                        lx > 0,
                        slot,
                        li.wrapping_sub(1),
                        nb[1],
                        ly * TILE + TILE - 1,
                        ix > 0,
                    ),
                    neighbour_index(ly + 1 < TILE, slot, li + TILE, nb[2], lx, iy + 1 < p.ny),
                    neighbour_index(
                        ly > 0,
                        slot,
                        li.wrapping_sub(TILE),
                        nb[3],
                        (TILE - 1) * TILE + lx,
                        iy > 0,
                    ),
                ];
                let mut net = 0.0f32;
                for a in at {
                    net = exchange(p, s, cells, net, c, live, own, a);
                }
                dz[ti * TILE_CELLS as usize + li as usize] = net;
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
            add_loose(cells, slot as usize * TILE_CELLS as usize + li, d);
        }
    }
}
