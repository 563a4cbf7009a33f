//! CPU twin of `shaders/contact.wgsl`.

use glam::Vec3;

use super::cell::{committed, released, Eval, MIN_NZ};
use super::step::{best_footprint, ring_footprint, row_span};
use crate::footprint::Footprint;
use crate::grid::tiles::{entry_mask, entry_tile};
use crate::grid::{Cell, DispatchParams, TILE, TILE_CELLS};
use crate::soil::{SoilGpu, BULLDOZING_PASSIVE, PRESSURE_PEAT};
use crate::wrench::*;

/// Twin of `contribution` in contact.wgsl.
pub fn contribution(s: &SoilGpu, fp: &Footprint, e: &Eval) -> [f32; NCOMP] {
    let mut o = [0.0f32; NCOMP];
    let inv_nz = 1.0 / e.n.z.max(MIN_NZ);
    let fn_ = e.n * (e.p * e.area * inv_nz);
    let vsl = e.vs.length();
    let jl = e.j.length();
    let dir = if vsl > 1.0e-9 {
        -e.vs / vsl
    } else if jl > 0.0 {
        -Vec3::new(e.j.x, e.j.y, 0.0) / jl
    } else {
        Vec3::ZERO
    };
    let fs = dir * (e.tau * e.area * inv_nz * fp.shear_width_factor);
    let uh = Vec3::new(fp.cos_yaw, fp.sin_yaw, 0.0);
    let mut f = fn_ + fs;
    let mut m = e.rel.cross(f);
    if s.bulldozing == BULLDOZING_PASSIVE {
        f += e.fpass;
        m += Vec3::new(e.rel.x, e.rel.y, e.zpass).cross(e.fpass);
        o[W_PASSIVE] = e.fpass.dot(uh);
    }
    let thrust = fs.dot(uh);
    o[W_FX] = f.x;
    o[W_FY] = f.y;
    o[W_FZ] = f.z;
    o[W_MX] = m.x;
    o[W_MY] = m.y;
    o[W_MZ] = m.z;
    if e.d >= 0.0 {
        o[W_NORMAL_FRONT] = fn_.z;
        o[W_THRUST_FRONT] = thrust;
    } else {
        o[W_NORMAL_REAR] = fn_.z;
        o[W_THRUST_REAR] = thrust;
    }
    o[W_AREA] = e.area;
    o[W_CELLS] = 1.0;
    o[W_PRESSURE_ALONG] = fn_.dot(uh);
    o[W_MAX_ZC] = e.zc;
    o[W_BOGGED] = if s.pressure_model == PRESSURE_PEAT && e.zc > s.mat_thickness_m {
        1.0
    } else {
        0.0
    };
    o[W_PRESSURE_FORCE] = e.p * e.area;
    if e.rut {
        o[W_RUT_AREA] = e.area;
        o[W_RUT_DROP] = e.area * e.drop;
        o[W_RUT_Z1] = e.area * e.z1s;
    }
    o[W_DISPLACED] = e.area * e.dz1;
    o
}

/// Twin of `accumulate` in contact.wgsl: add a cell's contribution to the row partial
/// `part` (sums, the max-reduced slot W_MAX_ZC by max).
pub fn accumulate(part: &mut [f32], o: &[f32; NCOMP]) {
    for (i, (a, v)) in part.iter_mut().zip(o).enumerate() {
        *a = if i == W_MAX_ZC { a.max(*v) } else { *a + v };
    }
}

/// Twin of the `contact` kernel (with `p.fused == 1` it also commits each cell, as the
/// fused step does): per tile row (one invocation each), its cells in column order, each
/// added to its footprint's row partial `[row][footprint][component]`.
pub fn contact(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    tiles: &[[u32; 2]],
    cells: &mut [Cell],
    partials: &mut Vec<f32>,
) {
    let rows = tiles.len() * TILE as usize;
    partials.clear();
    partials.resize(rows * MAX_FP * NCOMP, 0.0);
    for (ti, &[entry, slot]) in tiles.iter().enumerate().take(p.n_tiles as usize) {
        let tile = entry_tile(entry);
        let mask = entry_mask(entry);
        let tx = tile % p.ntx;
        let ty = tile / p.ntx;
        for row in 0..TILE {
            let iy = ty * TILE + row;
            let base = (ti * TILE as usize + row as usize) * MAX_FP * NCOMP;
            partials[base..base + p.n_fp as usize * NCOMP].fill(0.0);
            if iy >= p.ny {
                continue;
            }
            let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
            let ncol = TILE.min(p.nx - tx * TILE);
            let (lo, hi) = row_span(p, s, fps, y, tx, mask);
            let (c0, c1) = (lo.min(ncol), hi.min(ncol));
            if p.fused == 1 {
                for col in (0..c0).chain(c1..ncol) {
                    let at = (slot * TILE_CELLS + row * TILE + col) as usize;
                    cells[at] = released(s, &cells[at]);
                }
            }
            for col in c0..c1 {
                let ix = tx * TILE + col;
                let li = (row * TILE + col) as usize;
                let at = (slot * TILE_CELLS) as usize + li;
                let c = cells[at];
                let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                let best = best_footprint(p, s, fps, &c, x, y, mask);
                let mut o = [0.0f32; NCOMP];
                let mut own = MAX_FP;
                if best.e.hit {
                    o = contribution(s, &fps[best.k], &best.e);
                    own = best.k;
                } else if s.flow_fraction > 0.0 && !best.e.engaged {
                    let k = ring_footprint(p, s, fps, x, y, mask);
                    if k < MAX_FP {
                        o[W_RING_AREA] = p.cell_m * p.cell_m;
                        own = k;
                    }
                }
                if p.fused == 1 {
                    cells[at] = if best.e.engaged {
                        committed(s, &fps[best.k], &c, &best.e)
                    } else {
                        released(s, &c)
                    };
                }
                if own < MAX_FP {
                    let b = base + own * NCOMP;
                    accumulate(&mut partials[b..b + NCOMP], &o);
                }
            }
        }
    }
}
