// commit.wgsl — end-of-step soil update: history (z1, p1), shear displacement, pass count,
// slip sinkage, surface (follows the track down, rebounds elastically when it leaves),
// and this step's scratch pressure / shear stress for output.
// soil.wgsl is prepended. CPU twin: src/cpu/commit.rs `commit`.
//
// Runs over the tiles active this step and the previous one, so cells that just left
// contact rebound and end their pass. Each cell is touched by exactly one invocation.
// Tile entries carry the footprint mask as in contact.wgsl; tiles that are only in the
// previous step's list have mask 0.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<uniform> S: Soil;
@group(0) @binding(2) var<storage, read> fps: array<Footprint>;
@group(0) @binding(3) var<storage, read> tiles: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read_write> cells: array<Cell>;

fn commit_cell(c: Cell, x: f32, y: f32, mask: u32) -> Cell {
    var best: Eval;
    best.hit = false;
    best.engaged = false;
    var kb = 0u;
    for (var k = 0u; k < P.n_fp; k++) {
        if ((mask & (1u << k)) == 0u) {
            continue;
        }
        let e = eval_cell(S, fps[k], c, x, y, P.cell_m, P.dt_s);
        if ((e.hit && (!best.hit || e.bottom < best.bottom)) || (e.engaged && !best.engaged)) {
            best = e;
            kb = k;
        }
    }
    if (!best.engaged) {
        return released(S, c);
    }
    return committed(S, fps[kb], c, best);
}

@compute @workgroup_size(16, 16)
fn commit(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * 65535u + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let entry = tiles[ti].x;
    let slot = tiles[ti].y;
    let tile = entry & 0xFFFFFFu;
    let mask = entry >> 24u;
    let tx = tile % P.ntx;
    let ty = tile / P.ntx;
    let ix = tx * TILE + lid.x;
    let iy = ty * TILE + lid.y;
    if (ix >= P.nx || iy >= P.ny) {
        return;
    }
    let idx = slot * TILE_CELLS + lid.y * TILE + lid.x;
    let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
    let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
    cells[idx] = commit_cell(cells[idx], x, y, mask);
}
