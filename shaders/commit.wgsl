// commit.wgsl — end-of-step soil update: history (z1, p1), shear displacement, pass count,
// slip sinkage, surface (follows the track down, rebounds elastically when it leaves),
// and this step's scratch pressure / shear stress for output.
// soil.wgsl and footprints.wgsl (bindings 0–4, `best_footprint`) are prepended.
// CPU twin: src/cpu/commit.rs `commit`.
//
// Runs over the tiles active this step and the previous one, so cells that just left
// contact rebound and end their pass. Each cell is touched by exactly one invocation.
// Tile entries carry the footprint mask as in contact.wgsl; tiles that are only in the
// previous step's list have mask 0.

fn commit_cell(c: Cell, x: f32, y: f32, mask: u32) -> Cell {
    let best = best_footprint(c, x, y, mask);
    if (!best.e.engaged) {
        return released(cell_soil(c), c);
    }
    return committed(cell_soil(c), c, best.e);
}

@compute @workgroup_size(16, 16)
fn commit(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let at = tile_at(ti);
    let ix = at.ix0 + lid.x;
    let iy = at.iy0 + lid.y;
    if (ix >= P.nx || iy >= P.ny) {
        return;
    }
    let idx = at.slot * TILE_CELLS + lid.y * TILE + lid.x;
    let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
    let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
    store_cell(idx, commit_cell(load_cell(idx), x, y, at.mask));
}
