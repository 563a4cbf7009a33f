//! CPU twin of `shaders/reduce.wgsl`.

use crate::grid::{DispatchParams, TILE};
use crate::wrench::{MAX_FP, NCOMP, W_MAX_ZC};

/// Twin of the `reduce` kernel: two-level sum per (footprint, component), rows in order.
pub fn reduce(p: &DispatchParams, partials: &[f32]) -> Vec<f32> {
    let mut out = vec![0.0f32; MAX_FP * NCOMP];
    for (idx, o) in out.iter_mut().enumerate() {
        let k = idx / NCOMP;
        let q = idx % NCOMP;
        let mut s = 0.0f32;
        if k < p.n_fp as usize {
            let rows = p.n_tiles as usize * TILE as usize;
            let mut r = 0usize;
            while r < rows {
                let end = (r + 64).min(rows);
                let mut blk = 0.0f32;
                while r < end {
                    let v = partials[r * MAX_FP * NCOMP + idx];
                    if q == W_MAX_ZC {
                        blk = blk.max(v);
                    } else {
                        blk += v;
                    }
                    r += 1;
                }
                if q == W_MAX_ZC {
                    s = s.max(blk);
                } else {
                    s += blk;
                }
            }
        }
        *o = s;
    }
    out
}
