// flow.wgsl — soil flow (SPEC §3.4): the share `flow_fraction` of the volume each footprint
// pushed below the compression front this step is deposited as loose soil on its deposit
// band (`deposit`), then loose soil slides down every slope steeper than the repose angle
// (`relax` computes each cell's exchange with its four neighbours, `relax_apply` applies
// it). soil.wgsl and step.wgsl are prepended. CPU twin: src/cpu/flow.rs.
// Every kernel is one invocation per cell of each listed tile, branch-light, no search and
// no loop over the tile list (the software adapter runs every branch and loads storage
// lane by lane).
//
// Deterministic and conserving without atomics: a footprint's band area and volume come
// from the fixed-order reduction (W_RING_AREA, W_DISPLACED), and a flux between two cells
// is computed by both from the same two old states with the same expression, so what one
// loses the other gains bit for bit. Only loose soil (zf > 0) moves: a cohesive rut wall
// stands (its critical height 4c/γ is metres), a berm slumps. Cells under a footprint are
// held by it; cells of tiles outside the dispatch take no part.
// Bindings 0–4 are declared in step.wgsl.

@group(0) @binding(5) var<storage, read> wrenches: array<f32>;
// Per listed tile: the slots of the listed tiles to its right, left, up and down (+x, −x,
// +y, −y; NO_SLOT where none is listed).
@group(0) @binding(6) var<storage, read> nbr: array<vec4<u32>>;
@group(0) @binding(7) var<storage, read_write> dz: array<f32>;

// What the relaxation reads of a cell: its surface, its loose soil, and whether it is free
// (out of contact). Two of the cell's three vec4s: the software adapter loads a storage
// buffer lane by lane, one loop per vec4.
struct Loose {
    surf: f32,
    zf: f32,
    free: bool,
}

fn load_loose(i: u32) -> Loose {
    let a = cells[3u * i];
    let d = cells[3u * i + 2u];
    return Loose(a.x, d.z, (bitcast<u32>(d.w) & F_IN_CONTACT) == 0u);
}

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
    let c = load_loose(idx);
    if (!c.free) {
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
    add_loose(idx, add);
}

// Add `d` [m] of loose soil to cell `i`: its surface and its loose soil rise together (only
// the two vec4s that hold surf and zf are written).
fn add_loose(i: u32, d: f32) {
    let a = cells[3u * i];
    let e = cells[3u * i + 2u];
    cells[3u * i] = vec4<f32>(a.x + d, a.y, a.z, a.w);
    cells[3u * i + 2u] = vec4<f32>(e.x, e.y, e.z + d, e.w);
}

// Storage index of a neighbour of a cell, or NO_SLOT where there is none: `inside` when it
// lies in the cell's own tile (slot `slot`, cell `li_in`), else in the neighbouring tile's
// slot `other` (NO_SLOT when that tile is not listed, src/soil_grid.rs `flow_neighbours`)
// at cell `li_out`; `on_grid`: the neighbour lies on the grid.
fn neighbour_index(inside: bool, slot: u32, li_in: u32, other: u32, li_out: u32, on_grid: bool) -> u32 {
    let s = select(other, slot, inside);
    let li = select(li_out, li_in, inside);
    return select(NO_SLOT, s * TILE_CELLS + li, on_grid && s != NO_SLOT);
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

// `net` plus the exchange of cell `c` (storage index `own`, `live`: on the grid and free)
// with the neighbour at storage index `at` (NO_SLOT: none): what flows in less what flows
// out. A missing neighbour reads the cell itself and counts nothing (no branch).
fn exchange(net: f32, c: Loose, live: bool, own: u32, at: u32) -> f32 {
    let ok = at != NO_SLOT;
    let n = load_loose(select(own, at, ok));
    let use_it = live && ok && n.free;
    let out = net - select(0.0, repose_flux(c.surf, n.surf, c.zf), use_it);
    return out + select(0.0, repose_flux(n.surf, c.surf, n.zf), use_it);
}

// One invocation per cell of each listed tile, its four neighbours found without a search:
// in its own tile, or in the neighbouring tile whose slot `nbr` gives (right, left, up,
// down), and loaded branch-free (a missing neighbour reads the cell itself and counts
// nothing).
@compute @workgroup_size(16, 16)
fn relax(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let li = lid.y * TILE + lid.x;
    let tile = tiles[ti].x & TILE_ID_MASK;
    let slot = tiles[ti].y;
    let nb = nbr[ti];
    let ix = (tile % P.ntx) * TILE + lid.x;
    let iy = (tile / P.ntx) * TILE + lid.y;
    let own = slot * TILE_CELLS + li;
    let c = load_loose(own);
    let live = ix < P.nx && iy < P.ny && c.free;
    var net = 0.0;
    net = exchange(net, c, live, own, neighbour_index(lid.x + 1u < TILE, slot, li + 1u, nb.x, lid.y * TILE, ix + 1u < P.nx));
    net = exchange(net, c, live, own, neighbour_index(lid.x > 0u, slot, li - 1u, nb.y, lid.y * TILE + TILE - 1u, ix > 0u));
    net = exchange(net, c, live, own, neighbour_index(lid.y + 1u < TILE, slot, li + TILE, nb.z, lid.x, iy + 1u < P.ny));
    net = exchange(net, c, live, own, neighbour_index(lid.y > 0u, slot, li - TILE, nb.w, (TILE - 1u) * TILE + lid.x, iy > 0u));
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
    add_loose(tiles[ti].y * TILE_CELLS + li, d);
}
