//! CPU twin of `shaders/belt.wgsl`: a belt lower run's profile (the node heights a footprint
//! presses with) and the row a cell's load is summed into.

use crate::footprint::Footprint;
use crate::wrench::MAX_BELT_NODES;

/// Twin of `belt_node` in belt.wgsl: node `i` of `fp`'s belt profile [m] in `belt` (the
/// twin of the kernels' `BELT_H`: every footprint's nodes, `MAX_BELT_NODES` each).
pub fn belt_node(belt: &[f32], fp: &Footprint, i: u32) -> f32 {
    belt[((fp.belt >> 16) * MAX_BELT_NODES as u32 + i) as usize]
}

/// Twin of `belt_offset` in belt.wgsl: the belt's height above the straight run's line
/// [m] and its slope at `xp` [m] along the run.
pub fn belt_offset(belt: &[f32], fp: &Footprint, xp: f32) -> [f32; 2] {
    let n = fp.belt & 0xFFFF;
    let ds = 2.0 * fp.half_len / (n - 1) as f32;
    let u = ((xp + fp.half_len) / ds).clamp(0.0, (n - 1) as f32);
    let i = (u as u32).min(n - 2);
    let h0 = belt_node(belt, fp, i);
    let h1 = belt_node(belt, fp, i + 1);
    [h0 + (h1 - h0) * (u - i as f32), (h1 - h0) / ds]
}

/// Twin of `belt_row` in belt.wgsl: the profile node whose row holds `xp` [m] (the end
/// rows half as long as the others).
pub fn belt_row(fp: &Footprint, xp: f32) -> u32 {
    let n = fp.belt & 0xFFFF;
    let ds = 2.0 * fp.half_len / (n - 1) as f32;
    ((xp + fp.half_len) / ds + 0.5)
        .floor()
        .clamp(0.0, (n - 1) as f32) as u32
}
