// footprints.wgsl — the bindings and the footprint choice shared by the two per-step kernels,
// contact.wgsl and commit.wgsl; composed after soil.wgsl and before either of them
// (src/gpu/shaders.rs). CPU twin: src/cpu/footprints.rs (`best_footprint`).
// The binding numbers are kept in sync with the explicit layouts in src/gpu/bind.rs.

@group(0) @binding(0) var<uniform> P: DispatchParams;
// The scene's soils: SOILS[0] is `[soil]`, whose flow and bulldozing settings hold for all.
@group(0) @binding(1) var<uniform> SOILS: array<Soil, MAX_SOILS>;
// A uniform, not a storage buffer: the software adapter reads a storage buffer lane by
// lane (with a bounds check each) even at a uniform index, a uniform at one once.
@group(0) @binding(2) var<uniform> fps: array<Footprint, MAX_FP>;
@group(0) @binding(3) var<storage, read> tiles: array<vec2<u32>>;
// Three vec4s per cell (the 48-byte Cell): the software adapter loads and stores a
// storage buffer one lane at a time in a loop per access, so a Cell read field by field
// costs twelve such loops and as three vec4s three (load_cell, store_cell).
@group(0) @binding(4) var<storage, read_write> cells: array<vec4<f32>>;

// The soil of a cell with these flags (SOILS[0] unless the scene has several).
fn flags_soil(flags: u32) -> Soil {
    if (VARYING) {
        return SOILS[(flags >> SOIL_SHIFT) & SOIL_ID_MASK];
    }
    return SOILS[0];
}

// The soil of cell `c`.
fn cell_soil(c: Cell) -> Soil {
    return flags_soil(c.flags);
}

// Cell `i` of the cell buffer.
fn load_cell(i: u32) -> Cell {
    let a = cells[3u * i];
    let b = cells[3u * i + 1u];
    let d = cells[3u * i + 2u];
    return Cell(a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w, d.x, d.y, d.z, bitcast<u32>(d.w));
}

// Write cell `i` of the cell buffer.
fn store_cell(i: u32, c: Cell) {
    cells[3u * i] = vec4<f32>(c.surf, c.p, c.sx, c.sy);
    cells[3u * i + 1u] = vec4<f32>(c.j, c.ss, c.z1, c.p1);
    cells[3u * i + 2u] = vec4<f32>(c.z0, c.z1s, c.zf, bitcast<f32>(c.flags));
}

// Write cell `i` of the cell buffer after a footprint engaged it (or released it): its
// first two vec4s, and its third (z0, z1s, zf, flags) only where `c`'s differs bit for bit
// from `old`'s, what the buffer holds. That vec4 changes only as a pass begins or ends
// (z1s, flags) or soil flows (zf); the first two hold what changes every step under a
// track (surf, p, sx, sy; j, ss, z1, p1). Why: on the software adapter each vec4 store
// is a loop over the lanes, a third of the fused step's time at 2 mm; a masked store skips
// the lanes whose vec4 is unchanged.
fn store_committed(i: u32, old: Cell, c: Cell) {
    cells[3u * i] = vec4<f32>(c.surf, c.p, c.sx, c.sy);
    cells[3u * i + 1u] = vec4<f32>(c.j, c.ss, c.z1, c.p1);
    let n = vec4<u32>(bitcast<u32>(c.z0), bitcast<u32>(c.z1s), bitcast<u32>(c.zf), c.flags);
    let o = vec4<u32>(bitcast<u32>(old.z0), bitcast<u32>(old.z1s), bitcast<u32>(old.zf), old.flags);
    if (any(n != o)) {
        cells[3u * i + 2u] = bitcast<vec4<f32>>(n);
    }
}

// A listed tile (entry `ti` of `tiles`): its id, the mask of the footprints that reach it,
// its storage slot, and the grid column and row of its first cell. Every kernel over the
// listed tiles starts here.
struct TileAt {
    tile: u32,
    mask: u32,
    slot: u32,
    ix0: u32,
    iy0: u32,
}

fn tile_at(ti: u32) -> TileAt {
    let entry = tiles[ti].x;
    let tile = entry & TILE_ID_MASK;
    return TileAt(tile, entry >> TILE_MASK_SHIFT, tiles[ti].y, (tile % P.ntx) * TILE, (tile / P.ntx) * TILE);
}

// The footprint that acts on a cell, and its evaluation.
struct Best {
    e: Eval,
    k: u32,
    fp: Footprint, // fps[k], kept so no caller reads fps at a per-cell index
}

// Columns [x, y) of the tile row at height y (tile column tx) that a footprint in `mask`
// can reach: the union of their bounding boxes' x extents over the rows they cross (with
// their deposit bands under soil flow), conservative by a cell. Cells outside it cannot be
// engaged, so the kernels skip their evaluation (the software adapter would run it all).
fn row_span(y: f32, tx: u32, mask: u32) -> vec2<u32> {
    var lo = BIG;
    var hi = -BIG;
    var m = mask & ((1u << P.n_fp) - 1u);
    while (m != 0u) {
        let k = firstTrailingBit(m);
        m = m & (m - 1u);
        let r = footprint_reach(fps[k], y);
        lo = min(lo, r.x);
        hi = max(hi, r.y);
    }
    return span_columns(lo, hi, tx);
}

// The world x extent (lo, hi) footprint `fp` can reach on the row at height y, or
// (BIG, −BIG) where its box does not cross the row.
fn footprint_reach(fp: Footprint, y: f32) -> vec2<f32> {
    var band = 0.0;
    if (FLOW && SOILS[0].flow_fraction > 0.0) {
        band = SOILS[0].flow_band_m;
    }
    // The bottom reaches no further along the track than its end circles: centres at
    // ±half_len·cos(pitch) − (r + trap_rise)·sin(pitch), radius r (profile_bottom).
    // Passive bulldozing: the strip ahead of the face that carries its force (passive_face).
    var strip = 0.0;
    if (BULLDOZING && SOILS[0].bulldozing == BULLDOZING_PASSIVE) {
        strip = PASSIVE_STRIP_CELLS * P.cell_m;
    }
    let r = max(max(fp.r_front, fp.r_rear), 0.0);
    let along = fp.half_len * abs(fp.cos_pitch) + (r + fp.trap_rise) * abs(fp.sin_pitch) + r + P.cell_m + max(band, strip);
    let across = fp.half_width + P.cell_m + band;
    let ex = abs(fp.cos_yaw) * along + abs(fp.sin_yaw) * across;
    let ey = abs(fp.sin_yaw) * along + abs(fp.cos_yaw) * across;
    if (abs(y - fp.cy) <= ey) {
        return vec2<f32>(fp.cx - ex, fp.cx + ex);
    }
    return vec2<f32>(BIG, -BIG);
}

// The columns [x, y) of tile column tx that the world x extent [lo, hi] covers.
fn span_columns(lo: f32, hi: f32, tx: u32) -> vec2<u32> {
    let x_tile = P.x0 + f32(tx * TILE) * P.cell_m;
    let c0 = clamp(floor((lo - x_tile) / P.cell_m), 0.0, f32(TILE));
    let c1 = clamp(ceil((hi - x_tile) / P.cell_m), 0.0, f32(TILE));
    return vec2<u32>(u32(c0), u32(max(c1, c0)));
}

// Among the footprints in `mask`: the deepest one that presses the cell, else the first
// whose pass is still engaged (tracks never share a cell in practice). `best.e.engaged`
// is false when none acts on the cell.
fn best_footprint(c: Cell, x: f32, y: f32, mask: u32) -> Best {
    var best: Best;
    best.e.hit = false;
    best.e.engaged = false;
    best.k = 0u;
    // Only the footprints whose bit is set, lowest first (a skipped iteration would still
    // be executed on the software adapter).
    var m = mask & ((1u << P.n_fp) - 1u);
    while (m != 0u) {
        let k = firstTrailingBit(m);
        m = m & (m - 1u);
        let fp = fps[k];
        let e = eval_cell(cell_soil(c), fp, c, x, y, P.cell_m, P.dt_s);
        if ((e.hit && (!best.e.hit || e.bottom < best.e.bottom)) || (e.engaged && !best.e.engaged)) {
            best.e = e;
            best.k = k;
            best.fp = fp;
        }
    }
    return best;
}

// Soil flow: the first footprint in `mask` whose deposit band holds the cell at (x, y),
// or MAX_FP for none (in_band). Every footprint is tested, in order, with the mask as a
// condition: a footprint index read from the mask (a buffer) is a per-lane gather of each
// of its fields on the software adapter, the loop counter a uniform read.
fn ring_footprint(x: f32, y: f32, mask: u32) -> u32 {
    var found = MAX_FP;
    for (var k = 0u; k < P.n_fp; k++) {
        let listed = ((mask >> k) & 1u) != 0u;
        found = select(found, k, found >= MAX_FP && listed && in_band(fps[k], x, y));
    }
    return found;
}

// Whether the cell at (x, y) lies in footprint `fp`'s deposit band: SOILS[0].flow_band_m wide,
// ahead of the footprint's horizontal extent and beside it (not behind it, where its rut
// is; all round while it stands still).
fn in_band(fp: Footprint, x: f32, y: f32) -> bool {
    let dx = x - fp.cx;
    let dy = y - fp.cy;
    let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
    let sl = abs(-dx * fp.sin_yaw + dy * fp.cos_yaw);
    let v_along = fp.vx * fp.cos_yaw + fp.vy * fp.sin_yaw;
    var dir = 1.0;
    if (v_along < 0.0) {
        dir = -1.0;
    }
    let seg = fp.half_len * fp.cos_pitch;
    var ahead = fp.r_front;
    var behind = fp.r_rear;
    if (dir < 0.0) {
        ahead = fp.r_rear;
        behind = fp.r_front;
    }
    let da = d * dir;
    let front = seg + ahead;
    var back = -(seg + behind);
    if (abs(v_along) <= 1.0e-6) {
        back = back - SOILS[0].flow_band_m;
    }
    let inside = sl <= fp.half_width && da <= front && da >= -(seg + behind);
    let near = sl <= fp.half_width + SOILS[0].flow_band_m && da <= front + SOILS[0].flow_band_m && da >= back;
    return near && !inside;
}

// Passive bulldozing: the first footprint in `mask` whose leading face the cell at (x, y)
// carries a share of (passive_face), with that share; k = MAX_FP for none.
struct FaceOf {
    face: Face,
    k: u32,
}

fn face_footprint(c: Cell, x: f32, y: f32, mask: u32) -> FaceOf {
    var o: FaceOf;
    o.k = MAX_FP;
    o.face.f = vec3<f32>(0.0, 0.0, 0.0);
    o.face.rel = vec3<f32>(0.0, 0.0, 0.0);
    o.face.along = 0.0;
    var m = mask & ((1u << P.n_fp) - 1u);
    while (m != 0u) {
        let k = firstTrailingBit(m);
        m = m & (m - 1u);
        let f = passive_face(cell_soil(c), fps[k], c, x, y, P.cell_m);
        if (o.k >= MAX_FP && f.along != 0.0) {
            o.face = f;
            o.k = k;
        }
    }
    return o;
}
