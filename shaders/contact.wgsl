// contact.wgsl — per-cell track–soil contact. Evaluation only (history is changed by
// commit.wgsl), unless Params.fused = 1: then each cell is also committed in place, so a
// plain step evaluates every cell once.
// soil.wgsl and step.wgsl are prepended. CPU twin: src/cpu/contact.rs `contact` (same
// loop structure).
//
// One workgroup per active tile, one invocation per tile row, which sums its cells'
// contributions per footprint (columns in order) into `partials`
// ([row][footprint][component]); reduce.wgsl then sums rows in a fixed order.
// Deterministic without float atomics.
//
// A tile entry is (`tile_id | mask << 24`, storage slot): the mask says which footprints'
// bounds overlap the tile, so cells skip the others (uniform across the workgroup); the
// slot says where the tile's cells are stored (only touched tiles are stored).
// Bindings 0–4 are declared in step.wgsl.

@group(0) @binding(5) var<storage, read_write> partials: array<vec4<f32>>;

// The fused step's pipeline (Params.fused = 1) is built with FUSED = true, the evaluation's
// without, so an evaluation does not run the commit's code masked off (src/gpu/mod.rs).
override FUSED: bool = false;

// One cell's share of its footprint's wrench, by the W_* slots of soil.wgsl.
fn contribution(fp: Footprint, e: Eval) -> array<f32, NCOMP> {
    var o: array<f32, NCOMP>;
    let inv_nz = 1.0 / max(e.n.z, MIN_NZ);
    let fn_ = e.n * (e.p * e.area * inv_nz);
    var dir = vec3<f32>(0.0, 0.0, 0.0);
    let vsl = length(e.vs);
    let jl = length(e.j);
    if (vsl > 1.0e-9) {
        dir = -e.vs / vsl;
    } else if (jl > 0.0) {
        dir = -vec3<f32>(e.j.x, e.j.y, 0.0) / jl;
    }
    let fs = dir * (e.tau * e.area * inv_nz * fp.shear_width_factor);
    let uh = vec3<f32>(fp.cos_yaw, fp.sin_yaw, 0.0);
    var f = fn_ + fs;
    var m = cross(e.rel, f);
    if (BULLDOZING && S.bulldozing == BULLDOZING_PASSIVE) {
        f = f + e.fpass;
        m = m + cross(vec3<f32>(e.rel.x, e.rel.y, e.zpass), e.fpass);
        o[W_PASSIVE] = dot(e.fpass, uh);
    }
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
    o[W_BOGGED] = select(0.0, 1.0, PEAT && S.pressure_model == PRESSURE_PEAT && e.zc > S.mat_thickness_m);
    o[W_PRESSURE_FORCE] = e.p * e.area;
    if (e.rut) {
        o[W_RUT_AREA] = e.area;
        o[W_RUT_DROP] = e.area * e.drop;
        o[W_RUT_Z1] = e.area * e.z1s;
    }
    o[W_DISPLACED] = e.area * e.dz1;
    return o;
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
    let ti = wid.y * MAX_GROUPS_X + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let entry = tiles[ti].x;
    let slot = tiles[ti].y;
    let tile = entry & TILE_ID_MASK;
    let mask = entry >> TILE_MASK_SHIFT;
    let tx = tile % P.ntx;
    let ty = tile / P.ntx;
    let row = lid.x;
    let iy = ty * TILE + row;
    let base = (ti * TILE + row) * MAX_FP * NVEC;
    for (var i = 0u; i < P.n_fp * NVEC; i++) {
        partials[base + i] = vec4<f32>(0.0);
    }
    if (iy >= P.ny) {
        return;
    }
    let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
    // Only the columns a footprint can reach are evaluated; in a fused step the others are
    // released (their passes end), as commit.wgsl would.
    let ncol = min(TILE, P.nx - tx * TILE);
    let span = row_span(y, tx, mask);
    let c0 = min(span.x, ncol);
    let c1 = min(span.y, ncol);
    if (FUSED) {
        for (var col = 0u; col < c0; col++) {
            let at = slot * TILE_CELLS + row * TILE + col;
            cells[at] = released(S, cells[at]);
        }
        for (var col = c1; col < ncol; col++) {
            let at = slot * TILE_CELLS + row * TILE + col;
            cells[at] = released(S, cells[at]);
        }
    }
    for (var col = c0; col < c1; col++) {
        let ix = tx * TILE + col;
        let li = row * TILE + col;
        let c = cells[slot * TILE_CELLS + li];
        let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
        let best = best_footprint(c, x, y, mask);
        var o: array<f32, NCOMP>;
        var own = MAX_FP;
        if (best.e.hit) {
            o = contribution(fps[best.k], best.e);
            own = best.k;
        } else if (FLOW && S.flow_fraction > 0.0 && !best.e.engaged) {
            // A cell of a footprint's deposit band: it counts toward the band's area.
            let k = ring_footprint(x, y, mask);
            if (k < MAX_FP) {
                o[W_RING_AREA] = P.cell_m * P.cell_m;
                own = k;
            }
        }
        // Fused step: this cell is evaluated once and committed here (by its row's
        // invocation only, so reading and writing in place is race-free).
        if (FUSED) {
            if (best.e.engaged) {
                cells[slot * TILE_CELLS + li] = committed(S, fps[best.k], c, best.e);
            } else {
                cells[slot * TILE_CELLS + li] = released(S, c);
            }
        }
        if (own < MAX_FP) {
            accumulate(base + own * NVEC, o);
        }
    }
}
