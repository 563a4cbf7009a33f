// flow.wgsl — soil flow (SPEC §3.4): the share `flow_fraction` of the volume each footprint
// pushed below the compression front this step is deposited as loose soil on its deposit
// band (`deposit`), then loose soil slides down every slope steeper than the repose angle
// (`relax` computes each cell's exchange with its four neighbours, `relax_apply` applies
// it). soil.wgsl and step.wgsl are prepended. CPU twin: src/cpu/flow.rs.
//
// Deterministic and conserving without atomics: a footprint's band area and volume come
// from the fixed-order reduction (W_RING_AREA, W_DISPLACED), and a flux between two cells
// is computed by both from the same two old states with the same expression, so what one
// loses the other gains bit for bit. Only loose soil (zf > 0) moves: a cohesive rut wall
// stands (its critical height 4c/γ is metres), a berm slumps. Cells under a footprint are
// held by it; cells of tiles outside the dispatch take no part.
// Bindings 0–4 are declared in step.wgsl.

@group(0) @binding(5) var<storage, read> wrenches: array<f32>;
@group(0) @binding(6) var<storage, read> table: array<u32>;
@group(0) @binding(7) var<storage, read_write> dz: array<f32>;

// Deposit this step's flow on the band cells (one invocation per cell of each listed tile).
@compute @workgroup_size(16, 16)
fn deposit(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let entry = tiles[ti].x;
    let slot = tiles[ti].y;
    let tile = entry & TILE_ID_MASK;
    let mask = entry >> TILE_MASK_SHIFT;
    let ix = (tile % P.ntx) * TILE + lid.x;
    let iy = (tile / P.ntx) * TILE + lid.y;
    if (ix >= P.nx || iy >= P.ny) {
        return;
    }
    let idx = slot * TILE_CELLS + lid.y * TILE + lid.x;
    let c = load_cell(idx);
    if ((c.flags & F_IN_CONTACT) != 0u) {
        return;
    }
    let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
    let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
    let k = ring_footprint(x, y, mask);
    if (k >= MAX_FP) {
        return;
    }
    let area = wrenches[k * NCOMP + W_RING_AREA];
    let vol = wrenches[k * NCOMP + W_DISPLACED];
    if (area <= 0.0 || vol <= 0.0) {
        return;
    }
    let add = S.flow_fraction * vol / area;
    var o = c;
    o.zf = c.zf + add;
    o.surf = c.surf + add;
    store_cell(idx, o);
}

// Index of tile `t` in the (tile-sorted) dispatch list, or n_tiles when it is not listed.
fn listed(t: u32) -> u32 {
    var lo = 0u;
    var hi = P.n_tiles;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        let m = tiles[mid].x & TILE_ID_MASK;
        if (m == t) {
            return mid;
        }
        if (m < t) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return P.n_tiles;
}

// The cell (ix, iy) if its tile is listed this dispatch, with `ok` false otherwise.
struct Neighbour {
    c: Cell,
    ok: bool,
}

fn neighbour(ix: i32, iy: i32) -> Neighbour {
    var n: Neighbour;
    n.ok = false;
    if (ix < 0 || iy < 0 || u32(ix) >= P.nx || u32(iy) >= P.ny) {
        return n;
    }
    let ux = u32(ix);
    let uy = u32(iy);
    let t = (uy / TILE) * P.ntx + ux / TILE;
    if (listed(t) >= P.n_tiles) {
        return n;
    }
    let slot = table[t];
    n.c = load_cell(slot * TILE_CELLS + (uy % TILE) * TILE + ux % TILE);
    n.ok = (n.c.flags & F_IN_CONTACT) == 0u;
    return n;
}

// Loose soil moving from a cell at surface `hi_s` holding `loose` to a neighbour at `lo_s`
// [m]: an eighth of the excess over the repose slope (four neighbours, two sides: stable),
// at most a quarter of what the cell holds.
fn repose_flux(hi_s: f32, lo_s: f32, loose: f32) -> f32 {
    let excess = hi_s - lo_s - P.cell_m * S.tan_repose;
    if (excess <= 0.0 || loose <= 0.0) {
        return 0.0;
    }
    return min(0.125 * excess, 0.25 * loose);
}

@compute @workgroup_size(16, 16)
fn relax(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let li = lid.y * TILE + lid.x;
    let tile = tiles[ti].x & TILE_ID_MASK;
    let slot = tiles[ti].y;
    let ix = (tile % P.ntx) * TILE + lid.x;
    let iy = (tile / P.ntx) * TILE + lid.y;
    var net = 0.0;
    if (ix < P.nx && iy < P.ny) {
        let c = load_cell(slot * TILE_CELLS + li);
        if ((c.flags & F_IN_CONTACT) == 0u) {
            for (var q = 0u; q < 4u; q++) {
                var ox = 0;
                var oy = 0;
                switch q {
                    case 0u: { ox = 1; }
                    case 1u: { ox = -1; }
                    case 2u: { oy = 1; }
                    default: { oy = -1; }
                }
                let n = neighbour(i32(ix) + ox, i32(iy) + oy);
                if (n.ok) {
                    net = net - repose_flux(c.surf, n.c.surf, c.zf);
                    net = net + repose_flux(n.c.surf, c.surf, n.c.zf);
                }
            }
        }
    }
    dz[ti * TILE_CELLS + li] = net;
}

@compute @workgroup_size(16, 16)
fn relax_apply(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let li = lid.y * TILE + lid.x;
    let d = dz[ti * TILE_CELLS + li];
    if (d == 0.0) {
        return;
    }
    let idx = tiles[ti].y * TILE_CELLS + li;
    var o = load_cell(idx);
    o.zf = o.zf + d;
    o.surf = o.surf + d;
    store_cell(idx, o);
}
