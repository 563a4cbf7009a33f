//! CPU twin of `shaders/step.wgsl`: the footprint choice shared by `contact` and `commit`.

use super::cell::{eval_cell, Eval};
use crate::footprint::Footprint;
use crate::grid::{Cell, DispatchParams};
use crate::soil::SoilGpu;
use crate::wrench::MAX_FP;

/// The footprint that acts on a cell, and its evaluation (twin of `struct Best`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Best {
    /// The evaluation; `e.engaged` is false when no footprint acts on the cell.
    pub e: Eval,
    /// Index of the footprint.
    pub k: usize,
}

/// Twin of `best_footprint`: among the footprints in `mask`, the deepest one that presses
/// the cell, else the first whose pass is still engaged.
#[allow(clippy::too_many_arguments)]
pub fn best_footprint(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    c: &Cell,
    x: f32,
    y: f32,
    mask: u32,
) -> Best {
    let mut best = Best::default();
    let mut m = mask & ((1u32 << p.n_fp) - 1);
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let fp = &fps[k];
        let e = eval_cell(s, fp, c, x, y, p.cell_m, p.dt_s);
        if (e.hit && (!best.e.hit || e.bottom < best.e.bottom)) || (e.engaged && !best.e.engaged) {
            best.e = e;
            best.k = k;
        }
    }
    best
}

/// Twin of `ring_footprint` in step.wgsl: the first footprint in `mask` whose deposit band
/// holds the cell at (x, y), or `MAX_FP` for none.
pub fn ring_footprint(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    x: f32,
    y: f32,
    mask: u32,
) -> usize {
    let mut m = mask & ((1u32 << p.n_fp) - 1);
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let fp = &fps[k];
        let dx = x - fp.cx;
        let dy = y - fp.cy;
        let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
        let sl = (-dx * fp.sin_yaw + dy * fp.cos_yaw).abs();
        let v_along = fp.vx * fp.cos_yaw + fp.vy * fp.sin_yaw;
        let dir = if v_along < 0.0 { -1.0f32 } else { 1.0 };
        let seg = fp.half_len * fp.cos_pitch;
        let (ahead, behind) = if dir < 0.0 {
            (fp.r_rear, fp.r_front)
        } else {
            (fp.r_front, fp.r_rear)
        };
        let da = d * dir;
        let front = seg + ahead;
        let mut back = -(seg + behind);
        if v_along.abs() <= 1.0e-6 {
            back -= s.flow_band_m;
        }
        let inside = sl <= fp.half_width && da <= front && da >= -(seg + behind);
        let near = sl <= fp.half_width + s.flow_band_m && da <= front + s.flow_band_m && da >= back;
        if near && !inside {
            return k;
        }
    }
    MAX_FP
}
