// contact.wgsl — per-cell track–soil contact. Evaluation only (history is changed by
// commit.wgsl), unless Params.fused = 1: then each cell is also committed in place, so a
// plain step evaluates every cell once.
// soil.wgsl and step.wgsl are prepended. CPU twin: src/cpu/contact.rs `contact` (same
// loop structure).
//
// One workgroup per active tile, one invocation per cell. Each cell's contribution goes to
// workgroup memory; after one barrier, 16 invocations each sum one tile row per footprint
// (columns in order) into `partials` ([row][footprint][component]); reduce.wgsl then sums
// rows in a fixed order. Deterministic without float atomics, and no barrier tree (a
// 256-wide tree cost more than the whole contact pass on the software adapter).
// Private arrays indexed by a run-time footprint index were slow there too, so the row
// sums loop over footprints with plain vec4 accumulators.
//
// A tile entry is (`tile_id | mask << 24`, storage slot): the mask says which footprints'
// bounds overlap the tile, so cells skip the others (uniform across the workgroup); the
// slot says where the tile's cells are stored (only touched tiles are stored).
// Bindings 0–4 are declared in step.wgsl.

@group(0) @binding(5) var<storage, read_write> partials: array<f32>;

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
    if (S.bulldozing == BULLDOZING_PASSIVE) {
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
    o[W_BOGGED] = select(0.0, 1.0, S.pressure_model == PRESSURE_PEAT && e.zc > S.mat_thickness_m);
    o[W_PRESSURE_FORCE] = e.p * e.area;
    if (e.rut) {
        o[W_RUT_AREA] = e.area;
        o[W_RUT_DROP] = e.area * e.drop;
        o[W_RUT_Z1] = e.area * e.z1s;
    }
    o[W_DISPLACED] = e.area * e.dz1;
    return o;
}

// Contributions of the tile's cells as NCOMP/4 vec4s (slots 0–3, 4–7, …), and the
// footprint each belongs to (k + 1; 0: none).
const NVEC: u32 = 6u;
var<workgroup> sh: array<array<vec4<f32>, NVEC>, TILE_CELLS>;
var<workgroup> owner: array<u32, TILE_CELLS>;

@compute @workgroup_size(16, 16)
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
    let row = lid.y;
    let col = lid.x;
    let li = row * TILE + col;
    let ix = tx * TILE + col;
    let iy = ty * TILE + row;
    var o: array<f32, NCOMP>;
    var own = 0u;
    if (ix < P.nx && iy < P.ny) {
        let c = cells[slot * TILE_CELLS + li];
        let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
        let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
        let best = best_footprint(c, x, y, mask);
        if (best.e.hit) {
            o = contribution(fps[best.k], best.e);
            own = best.k + 1u;
        } else if (S.flow_fraction > 0.0 && !best.e.engaged) {
            // A cell of a footprint's deposit band: it counts toward the band's area.
            let k = ring_footprint(x, y, mask);
            if (k < MAX_FP) {
                o[W_RING_AREA] = P.cell_m * P.cell_m;
                own = k + 1u;
            }
        }
        // Fused step: this cell is evaluated once and committed here (its own invocation
        // only, so reading and writing in place is race-free).
        if (P.fused == 1u) {
            if (best.e.engaged) {
                cells[slot * TILE_CELLS + li] = committed(S, fps[best.k], c, best.e);
            } else {
                cells[slot * TILE_CELLS + li] = released(S, c);
            }
        }
    }
    sh[li][0] = vec4<f32>(o[0], o[1], o[2], o[3]);
    sh[li][1] = vec4<f32>(o[4], o[5], o[6], o[7]);
    sh[li][2] = vec4<f32>(o[8], o[9], o[10], o[11]);
    sh[li][3] = vec4<f32>(o[12], o[13], o[14], o[15]);
    sh[li][4] = vec4<f32>(o[16], o[17], o[18], o[19]);
    sh[li][5] = vec4<f32>(o[20], o[21], o[22], o[23]);
    owner[li] = own;
    workgroupBarrier();
    if (col != 0u) {
        return;
    }
    let base = (ti * TILE + row) * MAX_FP * NCOMP;
    for (var k = 0u; k < P.n_fp; k++) {
        var a0 = vec4<f32>(0.0);
        var a1 = vec4<f32>(0.0);
        var a2 = vec4<f32>(0.0);
        var a3 = vec4<f32>(0.0);
        var a4 = vec4<f32>(0.0);
        var a5 = vec4<f32>(0.0);
        if ((mask & (1u << k)) != 0u) {
            for (var cc = 0u; cc < TILE; cc++) {
                let q = sh[row * TILE + cc];
                if (owner[row * TILE + cc] == k + 1u) {
                    a0 += q[0];
                    a1 += q[1];
                    a2 += q[2];
                    // a3.y is slot W_MAX_ZC = 13, the one max-reduced slot.
                    a3 = vec4<f32>(a3.x + q[3].x, max(a3.y, q[3].y), a3.z + q[3].z, a3.w + q[3].w);
                    a4 += q[4];
                    a5 += q[5];
                }
            }
        }
        let b = base + k * NCOMP;
        partials[b + 0u] = a0.x;
        partials[b + 1u] = a0.y;
        partials[b + 2u] = a0.z;
        partials[b + 3u] = a0.w;
        partials[b + 4u] = a1.x;
        partials[b + 5u] = a1.y;
        partials[b + 6u] = a1.z;
        partials[b + 7u] = a1.w;
        partials[b + 8u] = a2.x;
        partials[b + 9u] = a2.y;
        partials[b + 10u] = a2.z;
        partials[b + 11u] = a2.w;
        partials[b + 12u] = a3.x;
        partials[b + 13u] = a3.y;
        partials[b + 14u] = a3.z;
        partials[b + 15u] = a3.w;
        partials[b + 16u] = a4.x;
        partials[b + 17u] = a4.y;
        partials[b + 18u] = a4.z;
        partials[b + 19u] = a4.w;
        partials[b + 20u] = a5.x;
        partials[b + 21u] = a5.y;
        partials[b + 22u] = a5.z;
        partials[b + 23u] = a5.w;
    }
}
