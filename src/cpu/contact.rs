//! CPU twin of `shaders/contact.wgsl`.

use glam::Vec3;

use crate::backend::TILE_ID_MASK;
use crate::footprint::{eval_cell, Eval, Footprint, MIN_NZ};
use crate::grid::{Cell, Params, TILE, TILE_CELLS};
use crate::soil::{SoilGpu, PRESSURE_PEAT};
use crate::wrench::{MAX_FP, NCOMP, SLOT_MAX_ZC};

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
    let f = fn_ + fs;
    let m = e.rel.cross(f);
    let uh = Vec3::new(fp.cos_yaw, fp.sin_yaw, 0.0);
    let thrust = fs.dot(uh);
    o[0] = f.x;
    o[1] = f.y;
    o[2] = f.z;
    o[3] = m.x;
    o[4] = m.y;
    o[5] = m.z;
    if e.d >= 0.0 {
        o[6] = fn_.z;
        o[8] = thrust;
    } else {
        o[7] = fn_.z;
        o[9] = thrust;
    }
    o[10] = e.area;
    o[11] = 1.0;
    o[12] = fn_.dot(uh);
    o[13] = e.zc;
    o[14] = if s.pressure_model == PRESSURE_PEAT && e.zc > s.mat_thickness_m {
        1.0
    } else {
        0.0
    };
    o[15] = e.p * e.area;
    o
}

/// The footprint that presses a cell (the deepest), else one whose pass is still engaged,
/// among those in `mask`; shared by contact and commit
/// (the loop both kernels run).
pub(crate) fn best_footprint(
    p: &Params,
    s: &SoilGpu,
    fps: &[Footprint],
    mask: u32,
    c: &Cell,
    x: f32,
    y: f32,
) -> Option<(usize, Eval)> {
    let mut best: Option<(usize, Eval)> = None;
    for (k, fp) in fps.iter().enumerate().take(p.n_fp as usize) {
        if mask & (1 << k) == 0 {
            continue;
        }
        let e = eval_cell(s, fp, c, x, y, p.cell_m, p.dt_s);
        let better = match &best {
            None => e.engaged,
            Some((_, b)) => (e.hit && (!b.hit || e.bottom < b.bottom)) || (e.engaged && !b.engaged),
        };
        if better {
            best = Some((k, e));
        }
    }
    best
}

/// Twin of the `contact` kernel (with `p.fused == 1` it also commits each cell, as the
/// fused step does): per-cell contributions of a tile (the workgroup memory),
/// then one sum per tile row and footprint, columns in order, into row partials
/// `[row][footprint][component]`.
pub fn contact(
    p: &Params,
    s: &SoilGpu,
    fps: &[Footprint],
    tiles: &[[u32; 2]],
    cells: &mut [Cell],
    partials: &mut Vec<f32>,
) {
    let rows = tiles.len() * TILE as usize;
    partials.clear();
    partials.resize(rows * MAX_FP * NCOMP, 0.0);
    let mut sh = [[0.0f32; NCOMP]; TILE_CELLS as usize];
    for (ti, &[entry, slot]) in tiles.iter().enumerate().take(p.n_tiles as usize) {
        let tile = entry & TILE_ID_MASK;
        let mask = entry >> 24;
        let tx = tile % p.ntx;
        let ty = tile / p.ntx;
        for row in 0..TILE {
            for col in 0..TILE {
                let li = (row * TILE + col) as usize;
                let ix = tx * TILE + col;
                let iy = ty * TILE + row;
                let mut o = [0.0f32; NCOMP];
                if ix < p.nx && iy < p.ny {
                    let at = (slot * TILE_CELLS) as usize + li;
                    let c = cells[at];
                    let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
                    let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
                    let best = best_footprint(p, s, fps, mask, &c, x, y);
                    if let Some((kb, e)) = best.as_ref().filter(|(_, e)| e.hit) {
                        o = contribution(s, &fps[*kb], e);
                        o[11] = (kb + 1) as f32;
                    }
                    if p.fused == 1 {
                        cells[at] = match &best {
                            Some((kb, e)) => super::commit::committed(s, &fps[*kb], &c, e),
                            None => super::commit::released(s, &c),
                        };
                    }
                }
                sh[li] = o;
            }
        }
        for row in 0..TILE as usize {
            let base = (ti * TILE as usize + row) * MAX_FP * NCOMP;
            for k in 0..p.n_fp as usize {
                let mut a = [0.0f32; NCOMP];
                if mask & (1 << k) != 0 {
                    for cc in 0..TILE as usize {
                        let q = &sh[row * TILE as usize + cc];
                        if q[11] == (k + 1) as f32 {
                            for i in 0..NCOMP {
                                a[i] = match i {
                                    11 => a[i] + 1.0,
                                    SLOT_MAX_ZC => a[i].max(q[i]),
                                    _ => a[i] + q[i],
                                };
                            }
                        }
                    }
                }
                partials[base + k * NCOMP..base + (k + 1) * NCOMP].copy_from_slice(&a);
            }
        }
    }
}
