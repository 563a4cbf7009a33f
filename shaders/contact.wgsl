// contact.wgsl — per-cell track–soil contact. Evaluation only (history is changed by
// commit.wgsl), unless Params.fused = 1: then each cell is also committed in place, so a
// plain step evaluates every cell once.
// soil.wgsl and footprints.wgsl are prepended. CPU twin: src/cpu/contact.rs `contact` (same
// loop structure).
//
// One workgroup per active tile, one invocation per tile row, which sums its cells'
// contributions per footprint (columns in order) into `partials`
// ([row][footprint][component]); reduce.wgsl then sums rows in a fixed order.
// Deterministic without float atomics.
//
// A step is two dispatches over the tile list split into groups (src/grid/tiles.rs
// `contact_groups`): first, through the pipeline built with SINGLE = true, the tiles only
// one footprint reaches, grouped by that footprint; then, through the general pipeline, the
// tiles several reach. `order` lists the tiles group by group by their index in the tile
// list, so the partials, the texture copy and the reduction keep the list's order and the
// sums are the same; `G` says where each group starts. Why: the software adapter cannot
// tell that a footprint index read from a buffer is the same in every lane, so each field
// of `fps[k]` was a gather per cell; a single group's k comes from the workgroup index and
// uniforms only (`group_of`), which its compiler folds to one read per invocation. The
// single pipeline also has no loop over the mask, no choice between footprints and no
// second accumulator. The groups run as two dispatches, not one per group: each dispatch
// has a fixed cost on the software adapter (measurements: docs/performance.md).
//
// A tile entry is (`tile_id | mask << 24`, storage slot): the mask says which footprints'
// bounds overlap the tile, so cells skip the others (uniform across the workgroup); the
// slot says where the tile's cells are stored (only touched tiles are stored).
// Bindings 0–4 are declared in footprints.wgsl.

@group(0) @binding(5) var<storage, read_write> partials: array<vec4<f32>>;
// The listed tiles' cells, copied from `cells` before the dispatch (src/gpu/mod.rs), the
// tile at place t (its slot's rank in the list, src/grid/tiles.rs `texture_places`) at
// texel row t / TEX_TILES_PER_ROW. The software adapter fetches texels for all
// lanes at once but loads a storage buffer lane by lane, one loop per access; the kernel
// reads its cells here and writes them to `cells`.
@group(0) @binding(6) var cell_tex: texture_2d<f32>;

// Where the dispatch groups lie in `order` (kept in sync with src/grid/dispatch.rs
// `ContactGroups`): group g (single footprint g for g < MAX_FP, then the multi group) is
// entries first(g) … first(g + 1) − 1. An entry of `order` is (index in the tile list,
// place in cell_tex).
struct ContactGroups {
    first: array<vec4<u32>, 3>,
}
@group(0) @binding(7) var<uniform> G: ContactGroups;
@group(0) @binding(8) var<storage, read> order: array<vec2<u32>>;
// Belt lower runs: each footprint's pressure force and shear force along the track [N], by
// profile node (belt_row), as [footprint][node][2] integers of 1/BELT_ROW_SCALE N. Cleared
// before each contact dispatch pair; integer adds in any order give the same sums.
@group(0) @binding(9) var<storage, read_write> belt_rows: array<atomic<i32>>;

// Add a pressed cell of the straight run's pressure force and shear force along the track
// (from its contribution `o`) to its belt row.
fn add_belt_row(fp: Footprint, e: Eval, o: array<f32, NCOMP>) {
    let at = 2u * ((fp.belt >> 16u) * MAX_BELT_NODES + belt_row(fp, e.d / fp.cos_pitch));
    atomicAdd(&belt_rows[at], i32(round(o[W_PRESSURE_FORCE] * BELT_ROW_SCALE)));
    atomicAdd(&belt_rows[at + 1u], i32(round((o[W_THRUST_FRONT] + o[W_THRUST_REAR]) * BELT_ROW_SCALE)));
}

// The first entry in `order` of dispatch group g.
fn group_first(g: u32) -> u32 {
    return G.first[g / 4u][g % 4u];
}

// The single-footprint group that holds entry o of `order` (o < group_first(MAX_FP)): the
// number of groups after the first that start at or before it (an empty group starts
// where the next one does).
fn group_of(o: u32) -> u32 {
    var k = 0u;
    for (var g = 1u; g < MAX_FP; g++) {
        k = k + select(0u, 1u, o >= group_first(g));
    }
    return k;
}

// Cell `li` of the tile at place `t` of cell_tex (its copy there).
fn tile_cell(t: u32, li: u32) -> Cell {
    let x = i32((t % TEX_TILES_PER_ROW) * 3u * TILE_CELLS + 3u * li);
    let y = i32(t / TEX_TILES_PER_ROW);
    let a = textureLoad(cell_tex, vec2<i32>(x, y), 0);
    let b = textureLoad(cell_tex, vec2<i32>(x + 1, y), 0);
    let d = textureLoad(cell_tex, vec2<i32>(x + 2, y), 0);
    return Cell(a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w, d.x, d.y, d.z, bitcast<u32>(d.w));
}

// The fused step's pipeline (Params.fused = 1) is built with FUSED = true, the evaluation's
// without, so an evaluation does not run the commit's code masked off (src/gpu/mod.rs).
override FUSED: bool = false;
// The pipeline for the groups of tiles that one footprint reaches is built with
// SINGLE = true: it evaluates that footprint only (fps[group_of(o)]).
override SINGLE: bool = false;

// Footprint `fp` (number k) and its evaluation of a cell of a SINGLE group: what
// best_footprint gives for a one-bit mask (that evaluation, engaged or not).
fn single_footprint(fp: Footprint, k: u32, c: Cell, x: f32, y: f32) -> Best {
    var best: Best;
    best.e = eval_cell(cell_soil(c), fp, c, x, y, P.cell_m, P.dt_s);
    best.k = k;
    best.fp = fp;
    return best;
}

// The columns [x, y) of tile column tx that footprint k can reach on the row at height y;
// none for k >= MAX_FP (a missing footprint: firstTrailingBit of an empty mask).
fn footprint_columns(k: u32, y: f32, tx: u32) -> vec2<u32> {
    if (k >= MAX_FP) {
        return vec2<u32>(0u, 0u);
    }
    let r = footprint_reach(fps[k], y);
    return span_columns(r.x, r.y, tx);
}

// The footprints of `live` that best_footprint evaluates at column `col` of a row: the
// tile's first two (ka, kb) only inside their own columns (sa, sb), any further ones
// everywhere. Outside its columns a footprint neither presses nor engages a cell (what the
// release of the cells outside the row span relies on), so the choice is the same as over
// all of `live`; why: where two footprints' boxes share a tile, mostly only one reaches a
// given column, and the software adapter runs best_footprint's loop as many times as the
// most footprints any lane has, each a whole eval_cell.
fn column_mask(live: u32, col: u32, ka: u32, sa: vec2<u32>, kb: u32, sb: vec2<u32>) -> u32 {
    let out_a = ka < MAX_FP && (col < sa.x || col >= sa.y);
    let out_b = kb < MAX_FP && (col < sb.x || col >= sb.y);
    return live & ~(select(0u, 1u << (ka & 31u), out_a) | select(0u, 1u << (kb & 31u), out_b));
}

// One cell's share of its footprint's wrench, by the W_* slots of soil.wgsl.
fn contribution(fp: Footprint, e: Eval) -> array<f32, NCOMP> {
    var o: array<f32, NCOMP>;
    let inv_nz = 1.0 / max(e.n.z, MIN_NZ);
    let fn_ = e.n * (e.p * e.area * inv_nz);
    let w = e.area * inv_nz * fp.shear_width_factor;
    let fs = e.sf * w;
    let uh = vec3<f32>(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = vec3<f32>(-fp.sin_yaw, fp.cos_yaw, 0.0);
    // The shear force's within-step derivative along and across the track, for the
    // vehicle's implicit step (src/vehicle/implicit.rs) and the motors: the cell's tangent
    // (k_par along the yield direction, k_perp across it) projected on each axis.
    let cu = dot(e.sdir, uh);
    let cv = dot(e.sdir, vh);
    o[W_SHEAR_DFDV_ALONG] = w * (e.k_perp + (e.k_par - e.k_perp) * cu * cu);
    o[W_SHEAR_DFDV_ACROSS] = w * (e.k_perp + (e.k_par - e.k_perp) * cv * cv);
    let f = fn_ + fs;
    let m = cross(e.rel, f);
    let thrust = dot(fs, uh);
    o[W_FX] = f.x;
    o[W_FY] = f.y;
    o[W_FZ] = f.z;
    o[W_MX] = m.x;
    o[W_MY] = m.y;
    o[W_MZ] = m.z;
    if (e.d >= 0.0) {
        o[W_NORMAL_FRONT] = fn_.z;
        o[W_THRUST_FRONT] = thrust;
    } else {
        o[W_NORMAL_REAR] = fn_.z;
        o[W_THRUST_REAR] = thrust;
    }
    o[W_AREA] = e.area;
    o[W_CELLS] = 1.0;
    o[W_PRESSURE_ALONG] = dot(fn_, uh);
    o[W_MAX_ZC] = e.zc;
    o[W_BOGGED] = select(0.0, 1.0, PEAT && SOILS[0].pressure_model == PRESSURE_PEAT && e.zc > SOILS[0].mat_thickness_m);
    o[W_PRESSURE_FORCE] = e.p * e.area;
    if (e.rut) {
        o[W_RUT_AREA] = e.area;
        o[W_RUT_DROP] = e.area * e.drop;
        o[W_RUT_Z1] = e.area * e.z1s;
    }
    o[W_DISPLACED] = e.area * e.dz1;
    return o;
}

// A cell's share of the passive force on a footprint's leading face (passive_face): the
// force, its moment about the footprint centre and its along-track part.
fn face_contribution(face: Face, o: ptr<function, array<f32, NCOMP>>) {
    let m = cross(face.rel, face.f);
    (*o)[W_FX] = face.f.x;
    (*o)[W_FY] = face.f.y;
    (*o)[W_FZ] = face.f.z;
    (*o)[W_MX] = m.x;
    (*o)[W_MY] = m.y;
    (*o)[W_MZ] = m.z;
    (*o)[W_PASSIVE] = face.along;
}

// Each footprint's row partial is NCOMP/4 vec4s ([row][footprint][component] as f32s,
// which reduce.wgsl reads).
const NVEC: u32 = 6u;

// Add one cell's contribution `o` to the row partial starting at vec4 `b`: sums, except
// the one max-reduced slot W_MAX_ZC = 13 (the second component of the fourth vec4).
fn accumulate(b: u32, o: array<f32, NCOMP>) {
    partials[b] = partials[b] + vec4<f32>(o[0], o[1], o[2], o[3]);
    partials[b + 1u] = partials[b + 1u] + vec4<f32>(o[4], o[5], o[6], o[7]);
    partials[b + 2u] = partials[b + 2u] + vec4<f32>(o[8], o[9], o[10], o[11]);
    let q = partials[b + 3u];
    partials[b + 3u] = vec4<f32>(q.x + o[12], max(q.y, o[13]), q.z + o[14], q.w + o[15]);
    partials[b + 4u] = partials[b + 4u] + vec4<f32>(o[16], o[17], o[18], o[19]);
    partials[b + 5u] = partials[b + 5u] + vec4<f32>(o[20], o[21], o[22], o[23]);
}

// One workgroup per active tile, one invocation per tile row: it evaluates (and in a fused
// step commits) its 16 cells in column order and adds each to its footprint's row partial.
// No workgroup memory and no barrier: the software adapter runs every lane through every
// branch, and a barrier splits a kernel into costly pieces there.
@compute @workgroup_size(16)
fn contact(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let gi = wid.y * MAX_GROUPS_X + wid.x;
    // The SINGLE dispatch runs every single group, the other the multi group.
    var o = gi;
    var end = group_first(MAX_FP);
    if (!SINGLE) {
        o = group_first(MAX_FP) + gi;
        end = group_first(MAX_FP + 1u);
    }
    if (o >= end) {
        return;
    }
    // Computed from the workgroup index and uniforms only, so the software adapter's
    // compiler sees the same footprint index in every lane and reads fps[k] once.
    let group_fp = fps[group_of(o)];
    let ti = order[o].x;
    let place = order[o].y;
    let te = tile_at(ti);
    let slot = te.slot;
    let mask = te.mask;
    let tx = te.tile % P.ntx;
    let row = lid.x;
    let iy = te.iy0 + row;
    let base = (ti * TILE + row) * MAX_FP * NVEC;
    // The tile's first two footprints (its lowest mask bits) sum in registers and are
    // written once per row, below; the row partials of any further ones start at zero.
    // The footprints not in the mask keep whatever their rows held: the reduction skips
    // them (reduce.wgsl). A loop over set bits, not an `if` per footprint: the software
    // adapter skips a loop no lane enters, but runs an `if` masked.
    let all = (1u << P.n_fp) - 1u;
    let live = mask & all;
    let ka = firstTrailingBit(live);
    let kb = firstTrailingBit(live & (live - 1u));
    var others = live & ~((1u << ka) | (1u << kb));
    while (others != 0u) {
        let k = firstTrailingBit(others);
        others = others & (others - 1u);
        for (var i = 0u; i < NVEC; i++) {
            partials[base + k * NVEC + i] = vec4<f32>(0.0);
        }
    }
    let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
    // Only the columns a footprint can reach are evaluated; in a fused step the others are
    // released (their passes end), as commit.wgsl would. A row past the grid has none.
    let ncol = select(0u, min(TILE, P.nx - tx * TILE), iy < P.ny);
    var span: vec2<u32>;
    var sa = vec2<u32>(0u, 0u);
    var sb = vec2<u32>(0u, 0u);
    if (SINGLE) {
        let r = footprint_reach(group_fp, y);
        span = span_columns(r.x, r.y, tx);
    } else {
        span = row_span(y, tx, mask);
        sa = footprint_columns(ka, y, tx);
        sb = footprint_columns(kb, y, tx);
    }
    let c0 = min(span.x, ncol);
    let c1 = min(span.y, ncol);
    if (FUSED) {
        for (var col = 0u; col < c0; col++) {
            let at = slot * TILE_CELLS + row * TILE + col;
            let c = tile_cell(place, row * TILE + col);
            if (release_changes(cell_soil(c), c)) {
                store_cell(at, released(cell_soil(c), c));
            }
        }
        for (var col = c1; col < ncol; col++) {
            let at = slot * TILE_CELLS + row * TILE + col;
            let c = tile_cell(place, row * TILE + col);
            if (release_changes(cell_soil(c), c)) {
                store_cell(at, released(cell_soil(c), c));
            }
        }
    }
    // Any footprints beyond the first two (footprints whose boxes share a tile) add to
    // their row partial in storage. On the software adapter every storage access is a
    // per-lane loop, and a loop with no trip, unlike an `if`, is skipped: the common tile
    // pays for neither. Each sum adds the same values in the same (column) order as the
    // twin's `accumulate`; the other footprints' cells add exact zeros.
    let rest = select(0u, 1u, countOneBits(live) > 2u);
    var a0 = vec4<f32>(0.0);
    var a1 = vec4<f32>(0.0);
    var a2 = vec4<f32>(0.0);
    var a3 = vec4<f32>(0.0);
    var a4 = vec4<f32>(0.0);
    var a5 = vec4<f32>(0.0);
    var b0 = vec4<f32>(0.0);
    var b1 = vec4<f32>(0.0);
    var b2 = vec4<f32>(0.0);
    var b3 = vec4<f32>(0.0);
    var b4 = vec4<f32>(0.0);
    var b5 = vec4<f32>(0.0);
    for (var col = c0; col < c1; col++) {
        let ix = tx * TILE + col;
        let li = row * TILE + col;
        let c = tile_cell(place, li);
        let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
        var best: Best;
        if (SINGLE) {
            best = single_footprint(group_fp, ka, c, x, y);
        } else {
            best = best_footprint(c, x, y, column_mask(live, col, ka, sa, kb, sb));
        }
        var o: array<f32, NCOMP>;
        var own = MAX_FP;
        if (best.e.hit) {
            o = contribution(best.fp, best.e);
            own = best.k;
            // A loop of at most one trip, not an `if`: the software adapter skips a loop
            // no lane enters (a rigid run's cells, or a scene without belts). Only the
            // straight run's cells: the end wheels' arcs bear on those wheels directly.
            if (BELT) {
                let on_run = best.fp.belt != 0u && abs(best.e.d) <= best.fp.half_len * best.fp.cos_pitch;
                for (var r = select(1u, 0u, on_run); r < 1u; r++) {
                    add_belt_row(best.fp, best.e, o);
                }
            }
        } else if (!best.e.engaged) {
            if (FLOW && SOILS[0].flow_fraction > 0.0) {
                // A cell of a footprint's deposit band: it counts toward the band's area.
                var k: u32;
                if (SINGLE) {
                    k = select(MAX_FP, ka, in_band(group_fp, x, y));
                } else {
                    k = ring_footprint(x, y, mask);
                }
                if (k < MAX_FP) {
                    o[W_RING_AREA] = P.cell_m * P.cell_m;
                    own = k;
                }
            }
            if (BULLDOZING && SOILS[0].bulldozing == BULLDOZING_PASSIVE) {
                // A cell just ahead of a leading face carries a share of its passive force
                // (for the band's footprint only: a band cell counts for one footprint).
                var fo: FaceOf;
                if (SINGLE) {
                    fo.face = passive_face(cell_soil(c), group_fp, c, x, y, P.cell_m);
                    fo.k = select(MAX_FP, ka, fo.face.along != 0.0);
                } else {
                    fo = face_footprint(c, x, y, mask);
                }
                if (fo.k < MAX_FP && (own >= MAX_FP || own == fo.k)) {
                    face_contribution(fo.face, &o);
                    own = fo.k;
                }
            }
        }
        // Fused step: this cell is evaluated once and committed here (by its row's
        // invocation only, so reading and writing in place is race-free); one store, none
        // for a cell that releasing leaves as it is.
        if (FUSED) {
            var nc = released(cell_soil(c), c);
            if (best.e.engaged) {
                nc = committed(cell_soil(c), c, best.e);
            }
            if (best.e.engaged || release_changes(cell_soil(c), c)) {
                // c is what the buffer holds: the texture was copied from it before the
                // dispatch, and only this invocation writes the cell.
                store_committed(slot * TILE_CELLS + li, c, nc);
            }
        }
        let v0 = vec4<f32>(o[0], o[1], o[2], o[3]);
        let v1 = vec4<f32>(o[4], o[5], o[6], o[7]);
        let v2 = vec4<f32>(o[8], o[9], o[10], o[11]);
        let v3 = vec4<f32>(o[12], o[13], o[14], o[15]);
        let v4 = vec4<f32>(o[16], o[17], o[18], o[19]);
        let v5 = vec4<f32>(o[20], o[21], o[22], o[23]);
        let wa = select(0.0, 1.0, own == ka);
        let wb = select(0.0, 1.0, own == kb);
        a0 = a0 + v0 * wa;
        a1 = a1 + v1 * wa;
        a2 = a2 + v2 * wa;
        a3 = vec4<f32>(a3.x + v3.x * wa, max(a3.y, v3.y * wa), a3.z + v3.z * wa, a3.w + v3.w * wa);
        a4 = a4 + v4 * wa;
        a5 = a5 + v5 * wa;
        if (!SINGLE) {
            b0 = b0 + v0 * wb;
            b1 = b1 + v1 * wb;
            b2 = b2 + v2 * wb;
            b3 = vec4<f32>(b3.x + v3.x * wb, max(b3.y, v3.y * wb), b3.z + v3.z * wb, b3.w + v3.w * wb);
            b4 = b4 + v4 * wb;
            b5 = b5 + v5 * wb;
            for (var r = 0u; r < rest; r++) {
                if (own < MAX_FP && own != ka && own != kb) {
                    accumulate(base + own * NVEC, o);
                }
            }
        }
    }
    if (ka < MAX_FP) {
        let at = base + ka * NVEC;
        partials[at] = a0;
        partials[at + 1u] = a1;
        partials[at + 2u] = a2;
        partials[at + 3u] = a3;
        partials[at + 4u] = a4;
        partials[at + 5u] = a5;
    }
    if (!SINGLE && kb < MAX_FP) {
        let at = base + kb * NVEC;
        partials[at] = b0;
        partials[at + 1u] = b1;
        partials[at + 2u] = b2;
        partials[at + 3u] = b3;
        partials[at + 4u] = b4;
        partials[at + 5u] = b5;
    }
}
