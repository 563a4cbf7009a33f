//! CPU twin of `shaders/step.wgsl`: the footprint choice shared by `contact` and `commit`.

use super::cell::{eval_cell, Eval};
use crate::footprint::Footprint;
use crate::grid::{Cell, DispatchParams};
use crate::soil::SoilGpu;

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
    for (k, fp) in fps.iter().enumerate().take(p.n_fp as usize) {
        if mask & (1 << k) == 0 {
            continue;
        }
        let e = eval_cell(s, fp, c, x, y, p.cell_m, p.dt_s);
        if (e.hit && (!best.e.hit || e.bottom < best.e.bottom)) || (e.engaged && !best.e.engaged)
        {
            best.e = e;
            best.k = k;
        }
    }
    best
}
