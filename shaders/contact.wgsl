// contact.wgsl — per-cell track–soil contact. Evaluation only (history is changed by
// commit.wgsl), unless Params.fused = 1: then each cell is also committed in place, so a
// plain step evaluates every cell once.
// soil.wgsl is prepended. CPU twin: src/cpu/contact.rs `contact` (same loop structure).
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

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<uniform> S: Soil;
@group(0) @binding(2) var<storage, read> fps: array<Footprint>;
@group(0) @binding(3) var<storage, read> tiles: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read_write> cells: array<Cell>;
@group(0) @binding(5) var<storage, read_write> partials: array<f32>;

// Component slots of a per-footprint wrench (kept in sync with src/wrench.rs).
// 0..2 force, 3..5 moment about the footprint centre, 6/7 normal force front/rear,
// 8/9 thrust (shear force along the track axis) front/rear, 10 loaded area,
// 11 cells in contact, 12 pressure force along the track axis, 13 max compression
// sinkage (max-reduced), 14 bogged cells, 15 sum p·area.
fn contribution(fp: Footprint, e: Eval) -> array<f32, 16> {
    var o: array<f32, 16>;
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
    let f = fn_ + fs;
    let m = cross(e.rel, f);
    let uh = vec3<f32>(fp.cos_yaw, fp.sin_yaw, 0.0);
    let thrust = dot(fs, uh);
    o[0] = f.x;
    o[1] = f.y;
    o[2] = f.z;
    o[3] = m.x;
    o[4] = m.y;
    o[5] = m.z;
    if (e.d >= 0.0) {
        o[6] = fn_.z;
        o[8] = thrust;
    } else {
        o[7] = fn_.z;
        o[9] = thrust;
    }
    o[10] = e.area;
    o[11] = 1.0;
    o[12] = dot(fn_, uh);
    o[13] = e.zc;
    o[14] = select(0.0, 1.0, S.pressure_model == 1u && e.zc > S.mat_thickness_m);
    o[15] = e.p * e.area;
    return o;
}

const TILE_ID_MASK: u32 = 0xFFFFFFu;

// Contributions of the tile's cells. Slot 11 (cell count) holds kb + 1 here (0: no contact);
// the row sums turn it back into a count.
var<workgroup> sh: array<array<vec4<f32>, 4>, 256>;

@compute @workgroup_size(16, 16)
fn contact(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let ti = wid.y * 65535u + wid.x;
    if (ti >= P.n_tiles) {
        return;
    }
    let entry = tiles[ti].x;
    let slot = tiles[ti].y;
    let tile = entry & TILE_ID_MASK;
    let mask = entry >> 24u;
    let tx = tile % P.ntx;
    let ty = tile / P.ntx;
    let row = lid.y;
    let col = lid.x;
    let li = row * TILE + col;
    let ix = tx * TILE + col;
    let iy = ty * TILE + row;
    var o: array<f32, 16>;
    if (ix < P.nx && iy < P.ny) {
        let c = cells[slot * TILE_CELLS + li];
        let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
        let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
        // The deepest footprint over the cell wins (tracks never share a cell in practice).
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
        if (best.hit) {
            o = contribution(fps[kb], best);
            o[11] = f32(kb + 1u);
        }
        // Fused step: this cell is evaluated once and committed here (its own invocation
        // only, so reading and writing in place is race-free).
        if (P.fused == 1u) {
            if (best.engaged) {
                cells[slot * TILE_CELLS + li] = committed(S, fps[kb], c, best);
            } else {
                cells[slot * TILE_CELLS + li] = released(S, c);
            }
        }
    }
    sh[li][0] = vec4<f32>(o[0], o[1], o[2], o[3]);
    sh[li][1] = vec4<f32>(o[4], o[5], o[6], o[7]);
    sh[li][2] = vec4<f32>(o[8], o[9], o[10], o[11]);
    sh[li][3] = vec4<f32>(o[12], o[13], o[14], o[15]);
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
        if ((mask & (1u << k)) != 0u) {
            for (var cc = 0u; cc < TILE; cc++) {
                let q = sh[row * TILE + cc];
                if (q[2].w == f32(k + 1u)) {
                    a0 += q[0];
                    a1 += q[1];
                    a2 += vec4<f32>(q[2].xyz, 1.0);
                    a3 = vec4<f32>(a3.x + q[3].x, max(a3.y, q[3].y), a3.z + q[3].z, a3.w + q[3].w);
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
    }
}
