//! CPU twin of `shaders/flow.wgsl`: deposit the flow on the band cells, then relax loose
//! soil to the repose angle (each sweep's exchange computed from a copy of the old state and
//! applied in place).

use super::footprints::tile_at;
use super::footprints::{flags_soil, in_band};
use super::soil::loose_surface;
use crate::footprint::Footprint;
use crate::grid::tiles::{texture_places, NO_SLOT};
use crate::grid::{Cell, DispatchParams, F_IN_CONTACT, TILE, TILE_CELLS};
use crate::soil::{SoilGpu, SoilTable};

/// Twin of the `deposit` kernel.
pub fn deposit(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    tiles: &[[u32; 2]],
    cells: &mut [Cell],
) {
    let s = &soils[0];
    for &e in tiles.iter().take(p.n_tiles as usize) {
        let at = tile_at(p, e);
        let mask = at.mask;
        for ly in 0..TILE {
            for lx in 0..TILE {
                let ix = at.ix0 + lx;
                let iy = at.iy0 + ly;
                if ix >= p.nx || iy >= p.ny {
                    continue;
                }
                let idx = (at.slot * TILE_CELLS + ly * TILE + lx) as usize;
                let c = load_loose(cells, idx);
                if !c.free {
                    continue;
                }
                let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
                let add = deposit_share(p, s, fps, x, y, mask);
                if add == 0.0 {
                    continue;
                }
                add_loose(soils, cells, idx, add);
            }
        }
    }
}

/// Twin of `deposit_share`: the loose soil [m] this step's flow deposits on the cell at
/// (x, y) of a tile with footprint mask `mask` (the first band footprint's `deposit_m`, 0
/// off every band).
pub fn deposit_share(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    x: f32,
    y: f32,
    mask: u32,
) -> f32 {
    let mut share = 0.0f32;
    let mut found = false;
    for (k, fp) in fps.iter().enumerate().take(p.n_fp as usize) {
        let hit = !found && (mask >> k) & 1 != 0 && in_band(s, fp, x, y);
        if hit {
            share = fp.deposit_m;
        }
        found = found || hit;
    }
    share
}

/// Twin of `struct TileFps`: a tile's footprints as the sweep's deposit reads them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileFps {
    /// The lowest footprint of the tile's mask (default where the mask is empty).
    pub a: Footprint,
    /// The next one (default where there is none).
    pub b: Footprint,
    /// `a` is one of the tile's.
    pub a_ok: bool,
    /// `b` is one of the tile's.
    pub b_ok: bool,
    /// The bits of any further footprints.
    pub others: u32,
}

/// Twin of `tile_fps`: the footprints of a tile with mask `mask`.
pub fn tile_fps(p: &DispatchParams, fps: &[Footprint], mask: u32) -> TileFps {
    let live = mask & ((1u32 << p.n_fp) - 1);
    let rest = live & live.wrapping_sub(1);
    let at = |m: u32| {
        fps.get(m.trailing_zeros() as usize)
            .copied()
            .unwrap_or_default()
    };
    TileFps {
        a: at(live),
        b: at(rest),
        a_ok: live != 0,
        b_ok: rest != 0,
        others: rest & rest.wrapping_sub(1),
    }
}

/// Twin of `deposit_two`: [`deposit_share`] for a tile with footprints `t`.
pub fn deposit_two(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    x: f32,
    y: f32,
    t: &TileFps,
) -> f32 {
    let hit_a = t.a_ok && in_band(s, &t.a, x, y);
    let hit_b = t.b_ok && in_band(s, &t.b, x, y);
    let mut share = if hit_a {
        t.a.deposit_m
    } else if hit_b {
        t.b.deposit_m
    } else {
        0.0
    };
    if t.others != 0 && !hit_a && !hit_b {
        share = deposit_share(p, s, fps, x, y, t.others);
    }
    share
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
    loose_of(Copied { c: cells[i] })
}

/// Twin of `add_loose`: `d` [m] of loose soil onto cell `i`, its surface as `released`
/// would set it.
pub fn add_loose(soils: &SoilTable, cells: &mut [Cell], i: usize, d: f32) {
    let c = &mut cells[i];
    c.zf += d;
    c.surf = loose_surface(flags_soil(soils, c.flags), c.z0, c.ss, c.zf, c.z1);
}

/// Twin of `struct Near`: where a neighbour lies in the copy of the listed tiles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Near {
    /// Its tile's place in the copy.
    pub t: u32,
    /// Its cell in that tile.
    pub li: u32,
    /// There is one.
    pub ok: bool,
}

/// Twin of `near`: the neighbour in the cell's own tile (place `t_in`, cell `li_in`) when
/// `inside`, else in the neighbouring tile (place `t_out`, `NO_SLOT` for none, cell
/// `li_out`); `on_grid`: it lies on the grid.
pub fn near(inside: bool, t_in: u32, li_in: u32, t_out: u32, li_out: u32, on_grid: bool) -> Near {
    let t = if inside { t_in } else { t_out };
    Near {
        t,
        li: if inside { li_in } else { li_out },
        ok: on_grid && t != NO_SLOT,
    }
}

/// Twin of `struct Copied`: a cell of the copy (the kernel reads its first and third vec4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Copied {
    /// The cell as it stood before the sweep.
    pub c: Cell,
}

/// Twin of `copied`: cell `li` of the tile at place `t` of the copy `tex` (the listed
/// tiles' cells by place, [`copy_listed_cells`]).
pub fn copied(tex: &[Cell], t: u32, li: u32) -> Copied {
    Copied {
        c: tex[(t * TILE_CELLS + li) as usize],
    }
}

/// Twin of `loose_of`.
pub fn loose_of(c: Copied) -> Loose {
    Loose {
        surf: c.c.surf,
        zf: c.c.zf,
        free: c.c.flags & F_IN_CONTACT == 0,
    }
}

/// Twin of `near_loose`: neighbour `n` of the copy, or cell `li` of place `t` for none.
pub fn near_loose(tex: &[Cell], n: Near, t: u32, li: u32) -> Loose {
    loose_of(copied(
        tex,
        if n.ok { n.t } else { t },
        if n.ok { n.li } else { li },
    ))
}

/// What the GPU copies into its cell texture before a sweep: the listed tiles' cells, the
/// tile with rank `p` among the listed slots at place `p` ([`texture_places`]).
pub fn copy_listed_cells(tiles: &[[u32; 2]], cells: &[Cell]) -> Vec<Cell> {
    let (_, slots) = texture_places(tiles);
    let tc = TILE_CELLS as usize;
    let mut tex = Vec::with_capacity(slots.len() * tc);
    for s in slots {
        tex.extend_from_slice(&cells[s as usize * tc..(s as usize + 1) * tc]);
    }
    tex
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

/// Twin of `exchange`: `net` plus what flows into cell `c` (`live`: on the grid and free)
/// from neighbour `n` (`ok`: there is one) less what flows out to it.
pub fn exchange(
    p: &DispatchParams,
    s: &SoilGpu,
    net: f32,
    c: Loose,
    live: bool,
    n: Loose,
    ok: bool,
) -> f32 {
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

/// Twin of the `relax` kernel (`deposit`: the DEPOSIT variant, the step's first sweep,
/// which also adds the step's deposit to each band cell): one sweep over the listed tiles,
/// read from the copy `tex` of their cells as they stood before it ([`copy_listed_cells`]),
/// written to `cells` in place; two tile rows at a time (a and b = a + 1, one invocation of
/// the kernel), their cells in column order (the left neighbour the cell before, the right
/// one the cell after; a's upper neighbour is b's own cell, b's lower one a's). `nbr` holds
/// two entries per listed tile: the places of its listed neighbours (right, left, up, down;
/// `NO_SLOT` for none), then its own place first.
#[allow(clippy::too_many_arguments)]
pub fn relax(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    deposit: bool,
    tiles: &[[u32; 2]],
    nbr: &[[u32; 4]],
    tex: &[Cell],
    cells: &mut [Cell],
) {
    let s = &soils[0];
    for (ti, &e) in tiles.iter().enumerate().take(p.n_tiles as usize) {
        let at = tile_at(p, e);
        let (mask, slot) = (at.mask, at.slot);
        let nb = nbr[2 * ti];
        let t = nbr[2 * ti + 1][0];
        for ra in (0..TILE).step_by(2) {
            let rb = ra + 1;
            let (iya, iyb) = (at.iy0 + ra, at.iy0 + rb);
            let down = near(
                ra > 0,
                t,
                ra.wrapping_sub(1).wrapping_mul(TILE),
                nb[3],
                (TILE - 1) * TILE,
                iya > 0,
            );
            let up = near(rb + 1 < TILE, t, (rb + 1) * TILE, nb[2], 0, iyb + 1 < p.ny);
            let a_up_ok = iya + 1 < p.ny;
            let left0a = near(false, t, 0, nb[1], ra * TILE + TILE - 1, at.ix0 > 0);
            let left0b = near(false, t, 0, nb[1], rb * TILE + TILE - 1, at.ix0 > 0);
            let band = tile_fps(p, fps, mask);
            let mut left_a = near_loose(tex, left0a, t, ra * TILE);
            let mut left_b = near_loose(tex, left0b, t, rb * TILE);
            let mut left_ok = left0a.ok;
            let mut ca = copied(tex, t, ra * TILE);
            let mut cb = copied(tex, t, rb * TILE);
            for col in 0..TILE {
                let ix = at.ix0 + col;
                let (lia, lib) = (ra * TILE + col, rb * TILE + col);
                let right_ok = ix + 1 < p.nx;
                let r_a = near(col + 1 < TILE, t, lia + 1, nb[0], ra * TILE, right_ok);
                let r_b = near(col + 1 < TILE, t, lib + 1, nb[0], rb * TILE, right_ok);
                let right = |r: Near, li: u32| {
                    copied(
                        tex,
                        if r.ok { r.t } else { t },
                        if r.ok { r.li } else { li },
                    )
                };
                let (right_a, right_b) = (right(r_a, lia), right(r_b, lib));
                let d = Near {
                    li: down.li + col,
                    ..down
                };
                let u = Near {
                    li: up.li + col,
                    ..up
                };
                let (own_a, own_b) = (loose_of(ca), loose_of(cb));
                let live_a = ix < p.nx && iya < p.ny && own_a.free;
                let live_b = ix < p.nx && iyb < p.ny && own_b.free;
                let mut net_a = 0.0f32;
                net_a = exchange(p, s, net_a, own_a, live_a, loose_of(right_a), r_a.ok);
                net_a = exchange(p, s, net_a, own_a, live_a, left_a, left_ok);
                net_a = exchange(p, s, net_a, own_a, live_a, own_b, a_up_ok);
                net_a = exchange(p, s, net_a, own_a, live_a, near_loose(tex, d, t, lia), d.ok);
                let mut net_b = 0.0f32;
                net_b = exchange(p, s, net_b, own_b, live_b, loose_of(right_b), r_b.ok);
                net_b = exchange(p, s, net_b, own_b, live_b, left_b, left_ok);
                net_b = exchange(p, s, net_b, own_b, live_b, near_loose(tex, u, t, lib), u.ok);
                net_b = exchange(p, s, net_b, own_b, live_b, own_a, true);
                if deposit {
                    let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                    let share = |iy: u32, live: bool| {
                        let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
                        if live {
                            deposit_two(p, s, fps, x, y, &band)
                        } else {
                            0.0
                        }
                    };
                    net_a += share(iya, live_a);
                    net_b += share(iyb, live_b);
                }
                for (net, c, li) in [(net_a, &ca, lia), (net_b, &cb, lib)] {
                    if net != 0.0 {
                        let o = &mut cells[(slot * TILE_CELLS + li) as usize];
                        o.zf = c.c.zf + net;
                        o.surf = loose_surface(
                            flags_soil(soils, c.c.flags),
                            c.c.z0,
                            c.c.ss,
                            o.zf,
                            c.c.z1,
                        );
                    }
                }
                left_a = own_a;
                left_b = own_b;
                left_ok = true;
                ca = right_a;
                cb = right_b;
            }
        }
    }
}

/// [`crate::kernels::Pass::Deposit`]: `deposit` over the listed tiles.
pub(super) fn deposit_pass(k: &mut super::CpuKernels, i: &crate::kernels::StepInputs) {
    deposit(i.contact_params, i.soils, i.fps, i.tiles, &mut k.cells);
}

/// [`crate::kernels::Pass::Copy`]: the listed tiles' copy the next sweep reads.
pub(super) fn copy_pass(k: &mut super::CpuKernels, i: &crate::kernels::StepInputs) {
    k.tex = copy_listed_cells(i.tiles, &k.cells);
}

/// [`crate::kernels::Pass::Relax`]: one sweep, reading the copy.
pub(super) fn relax_pass(k: &mut super::CpuKernels, i: &crate::kernels::StepInputs) {
    let p = i.contact_params;
    relax(
        p,
        i.soils,
        i.fps,
        false,
        i.tiles,
        i.nbr,
        &k.tex,
        &mut k.cells,
    );
}

/// [`crate::kernels::Pass::RelaxDeposit`]: one sweep carrying the step's deposit.
pub(super) fn relax_deposit_pass(k: &mut super::CpuKernels, i: &crate::kernels::StepInputs) {
    let p = i.contact_params;
    relax(
        p,
        i.soils,
        i.fps,
        true,
        i.tiles,
        i.nbr,
        &k.tex,
        &mut k.cells,
    );
}
