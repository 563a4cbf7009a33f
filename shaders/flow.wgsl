// flow.wgsl — soil flow (docs/physics.md, "Soil flow"): the share `flow_fraction` of the volume each footprint
// pushed below the compression front this step is deposited as loose soil on its deposit
// band (`deposit`), then loose soil slides down every slope steeper than the repose angle
// (`relax`: each cell's exchange with its four neighbours, computed from a copy of the old
// state and applied in place). soil.wgsl and footprints.wgsl are prepended. CPU twin: src/cpu/flow.rs.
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
// Bindings 0–4 are declared in footprints.wgsl.

// Two vec4s per listed tile t (src/grid/relax.rs `flow_neighbours`): nbr[2t] the places in
// cell_tex of the listed tiles to its right, left, up and down (+x, −x, +y, −y; NO_SLOT
// where none is listed), nbr[2t + 1].x its own place.
@group(0) @binding(6) var<storage, read> nbr: array<vec4<u32>>;
// The listed tiles' cells as they stood before this sweep, copied from `cells` (the
// contact kernel's texture and layout, src/gpu/mod.rs `copy_listed_cells`): the sweep
// reads the old state here and writes the new one to `cells` in place, so no scratch and no
// second pass are needed. The software adapter fetches texels for all lanes at once but
// loads a storage buffer lane by lane.
@group(0) @binding(7) var cell_tex: texture_2d<f32>;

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
    let at = tile_at(ti);
    let mask = at.mask;
    let ix = at.ix0 + lid.x;
    let iy = at.iy0 + lid.y;
    if (ix >= P.nx || iy >= P.ny) {
        return;
    }
    let idx = at.slot * TILE_CELLS + lid.y * TILE + lid.x;
    if (!load_loose(idx).free) {
        return;
    }
    let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
    let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
    let add = deposit_share(x, y, mask);
    if (add == 0.0) {
        return;
    }
    add_loose(idx, add);
}

// A tile's footprints as the sweep's deposit reads them: the two lowest of its mask (`a`,
// there when `a_ok`; `b`, when `b_ok`), read once per invocation (a per-lane gather of each
// field, outside the column loop), and the bits of any further ones.
struct TileFps {
    a: Footprint,
    b: Footprint,
    a_ok: bool,
    b_ok: bool,
    others: u32,
}

fn tile_fps(mask: u32) -> TileFps {
    let live = mask & ((1u << P.n_fp) - 1u);
    let rest = live & (live - 1u);
    return TileFps(
        fps[min(firstTrailingBit(live), MAX_FP - 1u)],
        fps[min(firstTrailingBit(rest), MAX_FP - 1u)],
        live != 0u,
        rest != 0u,
        rest & (rest - 1u),
    );
}

// deposit_share for a tile with footprints `t`: the same first footprint in mask order and
// the same share, from two band tests in registers where deposit_share reads and tests
// every footprint of the scene for each cell. The further footprints (tiles three
// footprints reach) are tested in a loop of at most one trip, which the software adapter
// skips when no lane enters it.
fn deposit_two(x: f32, y: f32, t: TileFps) -> f32 {
    let hit_a = t.a_ok && in_band(t.a, x, y);
    let hit_b = t.b_ok && in_band(t.b, x, y);
    var share = select(select(0.0, t.b.deposit_m, hit_b), t.a.deposit_m, hit_a);
    for (var r = select(1u, 0u, t.others != 0u && !hit_a && !hit_b); r < 1u; r++) {
        share = deposit_share(x, y, t.others);
    }
    return share;
}

// The loose soil [m] this step's flow deposits on the cell at (x, y) of a tile with
// footprint mask `mask`: the deposit of the first footprint whose band holds it (its
// `deposit_m`, flow_fraction · volume / band area, set by the host from this step's
// reduction), or 0 off every band. Every footprint is tested with the mask as a condition,
// so its fields are uniform reads (a footprint index from the mask would be a per-lane
// gather on the software adapter, a wrench slot a per-lane storage load).
fn deposit_share(x: f32, y: f32, mask: u32) -> f32 {
    var share = 0.0;
    var found = false;
    for (var k = 0u; k < P.n_fp; k++) {
        let fp = fps[k];
        let hit = !found && ((mask >> k) & 1u) != 0u && in_band(fp, x, y);
        share = select(share, fp.deposit_m, hit);
        found = found || hit;
    }
    return share;
}

// Add `d` [m] of loose soil to cell `i`: its loose soil, and its surface as `released`
// would set it (loose_surface), so releasing it stays a no-op (release_changes).
fn add_loose(i: u32, d: f32) {
    let a = cells[3u * i];
    let b = cells[3u * i + 1u];
    let e = cells[3u * i + 2u];
    let zf = e.z + d;
    cells[3u * i] = vec4<f32>(loose_surface(flags_soil(bitcast<u32>(e.w)), e.x, b.y, zf, b.z), a.y, a.z, a.w);
    cells[3u * i + 2u] = vec4<f32>(e.x, e.y, zf, e.w);
}

// Where a neighbour of a cell lies in cell_tex: its tile's place `t` and cell `li`, and
// whether there is one.
struct Near {
    t: u32,
    li: u32,
    ok: bool,
}

// The neighbour in the cell's own tile (place `t_in`, cell `li_in`) when `inside`, else in
// the neighbouring tile (place `t_out`, NO_SLOT for none, cell `li_out`); `on_grid`: the
// neighbour lies on the grid.
fn near(inside: bool, t_in: u32, li_in: u32, t_out: u32, li_out: u32, on_grid: bool) -> Near {
    let t = select(t_out, t_in, inside);
    return Near(t, select(li_out, li_in, inside), on_grid && t != NO_SLOT);
}

// The first and third vec4 of cell `li` of the tile at place `t` of cell_tex (surf, p, sx,
// sy; z0, z1s, zf, flags).
struct Copied {
    a: vec4<f32>,
    b: vec4<f32>,
    d: vec4<f32>,
}

fn copied(t: u32, li: u32) -> Copied {
    let x = i32((t % TEX_TILES_PER_ROW) * 3u * TILE_CELLS + 3u * li);
    let y = i32(t / TEX_TILES_PER_ROW);
    return Copied(
        textureLoad(cell_tex, vec2<i32>(x, y), 0),
        textureLoad(cell_tex, vec2<i32>(x + 1, y), 0),
        textureLoad(cell_tex, vec2<i32>(x + 2, y), 0),
    );
}

fn loose_of(c: Copied) -> Loose {
    return Loose(c.a.x, c.d.z, (bitcast<u32>(c.d.w) & F_IN_CONTACT) == 0u);
}

// The neighbour `n` as it stood before the sweep, or cell `li` of place `t` where there is
// none (two fetches that need no branch).
fn near_loose(n: Near, t: u32, li: u32) -> Loose {
    let x = i32((select(t, n.t, n.ok) % TEX_TILES_PER_ROW) * 3u * TILE_CELLS + 3u * select(li, n.li, n.ok));
    let y = i32(select(t, n.t, n.ok) / TEX_TILES_PER_ROW);
    let a = textureLoad(cell_tex, vec2<i32>(x, y), 0);
    let d = textureLoad(cell_tex, vec2<i32>(x + 2, y), 0);
    return Loose(a.x, d.z, (bitcast<u32>(d.w) & F_IN_CONTACT) == 0u);
}

// Loose soil moving from a cell at surface `hi_s` holding `loose` to a neighbour at `lo_s`
// [m]: an eighth of the excess over the repose slope (four neighbours, two sides: stable),
// at most a quarter of what the cell holds.
fn repose_flux(hi_s: f32, lo_s: f32, loose: f32) -> f32 {
    let excess = hi_s - lo_s - P.cell_m * SOILS[0].tan_repose;
    if (excess <= 0.0 || loose <= 0.0) {
        return 0.0;
    }
    return min(0.125 * excess, 0.25 * loose);
}

// `net` plus the exchange of cell `c` (`live`: on the grid and free) with neighbour `n`
// (`ok`: there is one): what flows in less what flows out.
fn exchange(net: f32, c: Loose, live: bool, n: Loose, ok: bool) -> f32 {
    let use_it = live && ok && n.free;
    let out = net - select(0.0, repose_flux(c.surf, n.surf, c.zf), use_it);
    return out + select(0.0, repose_flux(n.surf, c.surf, n.zf), use_it);
}

// One workgroup per listed tile, one invocation per two tile rows (a and b = a + 1), their
// 16 cells in column order: each cell's left neighbour is the cell before it and its right
// neighbour the cell after it (fetched once for both); row a's upper neighbour is row b's
// own cell and row b's lower one row a's, so two cells cost ten texel fetches (the two right
// neighbours' three each, a's lower and b's upper two each) instead of seven apiece on one
// row. Eight invocations: one vector of the software adapter. Rows and columns at the
// tile's edges read the neighbouring tiles at the places `nbr` gives. A cell's new state
// goes straight to `cells` (only where soil moved); what it computes, and in what order
// (right, left, up, down), is a cell's own, so the pairing leaves every bit as it was.
// The relaxation's first sweep of a step is built with DEPOSIT = true: it also adds the
// step's deposit to each band cell (deposit_two), so no separate pass visits every cell
// for it. Both sum to the same volume: the exchange is antisymmetric, the deposits add up
// to flow_fraction × the displaced volume.
override DEPOSIT: bool = false;

@compute @workgroup_size(8)
fn relax(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let at = tile_at(ti);
    let mask = at.mask;
    let slot = at.slot;
    let nb = nbr[2u * ti];
    let t = nbr[2u * ti + 1u].x;
    let ra = 2u * lid.x;
    let rb = ra + 1u;
    let iya = at.iy0 + ra;
    let iyb = iya + 1u;
    let down = near(ra > 0u, t, (ra - 1u) * TILE, nb.w, (TILE - 1u) * TILE, iya > 0u);
    let up = near(rb + 1u < TILE, t, (rb + 1u) * TILE, nb.z, 0u, iyb + 1u < P.ny);
    // Row a's upper neighbour is row b (there when row b is on the grid); row b's lower
    // neighbour is row a, always there.
    let a_up_ok = iya + 1u < P.ny;
    let left0a = near(false, t, 0u, nb.y, ra * TILE + TILE - 1u, at.ix0 > 0u);
    let left0b = near(false, t, 0u, nb.y, rb * TILE + TILE - 1u, at.ix0 > 0u);
    let band = tile_fps(mask);
    var left_a = near_loose(left0a, t, ra * TILE);
    var left_b = near_loose(left0b, t, rb * TILE);
    var left_ok = left0a.ok;
    var ca = copied(t, ra * TILE);
    var cb = copied(t, rb * TILE);
    for (var col = 0u; col < TILE; col++) {
        let ix = at.ix0 + col;
        let lia = ra * TILE + col;
        let lib = rb * TILE + col;
        let right_ok = ix + 1u < P.nx;
        let r_a = near(col + 1u < TILE, t, lia + 1u, nb.x, ra * TILE, right_ok);
        let r_b = near(col + 1u < TILE, t, lib + 1u, nb.x, rb * TILE, right_ok);
        let right_a = copied(select(t, r_a.t, r_a.ok), select(lia, r_a.li, r_a.ok));
        let right_b = copied(select(t, r_b.t, r_b.ok), select(lib, r_b.li, r_b.ok));
        let d = Near(down.t, down.li + col, down.ok);
        let u = Near(up.t, up.li + col, up.ok);
        let own_a = loose_of(ca);
        let own_b = loose_of(cb);
        let live_a = ix < P.nx && iya < P.ny && own_a.free;
        let live_b = ix < P.nx && iyb < P.ny && own_b.free;
        var net_a = 0.0;
        net_a = exchange(net_a, own_a, live_a, loose_of(right_a), r_a.ok);
        net_a = exchange(net_a, own_a, live_a, left_a, left_ok);
        net_a = exchange(net_a, own_a, live_a, own_b, a_up_ok);
        net_a = exchange(net_a, own_a, live_a, near_loose(d, t, lia), d.ok);
        var net_b = 0.0;
        net_b = exchange(net_b, own_b, live_b, loose_of(right_b), r_b.ok);
        net_b = exchange(net_b, own_b, live_b, left_b, left_ok);
        net_b = exchange(net_b, own_b, live_b, near_loose(u, t, lib), u.ok);
        net_b = exchange(net_b, own_b, live_b, own_a, true);
        if (DEPOSIT) {
            let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
            let ya = P.y0 + (f32(iya) + 0.5) * P.cell_m;
            let yb = P.y0 + (f32(iyb) + 0.5) * P.cell_m;
            net_a = net_a + select(0.0, deposit_two(x, ya, band), live_a);
            net_b = net_b + select(0.0, deposit_two(x, yb, band), live_b);
        }
        if (net_a != 0.0) {
            let i = slot * TILE_CELLS + lia;
            let zf = ca.d.z + net_a;
            cells[3u * i] = vec4<f32>(loose_surface(flags_soil(bitcast<u32>(ca.d.w)), ca.d.x, ca.b.y, zf, ca.b.z), ca.a.y, ca.a.z, ca.a.w);
            cells[3u * i + 2u] = vec4<f32>(ca.d.x, ca.d.y, zf, ca.d.w);
        }
        if (net_b != 0.0) {
            let i = slot * TILE_CELLS + lib;
            let zf = cb.d.z + net_b;
            cells[3u * i] = vec4<f32>(loose_surface(flags_soil(bitcast<u32>(cb.d.w)), cb.d.x, cb.b.y, zf, cb.b.z), cb.a.y, cb.a.z, cb.a.w);
            cells[3u * i + 2u] = vec4<f32>(cb.d.x, cb.d.y, zf, cb.d.w);
        }
        left_a = own_a;
        left_b = own_b;
        left_ok = true;
        ca = right_a;
        cb = right_b;
    }
}
