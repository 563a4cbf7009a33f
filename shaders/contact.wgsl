// contact.wgsl — per-cell track–soil contact (evaluation only; history is changed by commit.wgsl).
// soil.wgsl is prepended. CPU twin: src/cpu/contact.rs `contact` (same loop structure).
//
// One invocation per tile row (16 cells, processed in order), one workgroup per active tile.
// Each invocation sums its cells' contributions per footprint into `partials`
// (row-major: [row][footprint][component]); reduce.wgsl then sums rows in a fixed order,
// so the result is deterministic without float atomics or barrier trees.

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<uniform> S: Soil;
@group(0) @binding(2) var<storage, read> fps: array<Footprint>;
@group(0) @binding(3) var<storage, read> tiles: array<u32>;
@group(0) @binding(4) var<storage, read> cells: array<Cell>;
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

@compute @workgroup_size(16)
fn contact(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let slot = wid.y * 65535u + wid.x;
    if (slot >= P.n_tiles) {
        return;
    }
    let tile = tiles[slot];
    let tx = tile % P.ntx;
    let ty = tile / P.ntx;
    let row = lid.x;
    var acc: array<array<f32, 16>, 8>;
    for (var k = 0u; k < MAX_FP; k++) {
        for (var q = 0u; q < NCOMP; q++) {
            acc[k][q] = 0.0;
        }
    }
    let iy = ty * TILE + row;
    for (var col = 0u; col < TILE; col++) {
        let ix = tx * TILE + col;
        if (ix >= P.nx || iy >= P.ny) {
            continue;
        }
        let c = cells[tile * TILE_CELLS + row * TILE + col];
        let x = P.x0 + (f32(ix) + 0.5) * P.cell_m;
        let y = P.y0 + (f32(iy) + 0.5) * P.cell_m;
        // The deepest footprint over the cell wins (tracks never share a cell in practice).
        var best: Eval;
        best.hit = false;
        var kb = 0u;
        for (var k = 0u; k < P.n_fp; k++) {
            let e = eval_cell(S, fps[k], c, x, y, P.cell_m, P.dt_s);
            if (e.hit && (!best.hit || e.bottom < best.bottom)) {
                best = e;
                kb = k;
            }
        }
        if (best.hit) {
            let o = contribution(fps[kb], best);
            for (var q = 0u; q < NCOMP; q++) {
                if (q == 13u) {
                    acc[kb][q] = max(acc[kb][q], o[q]);
                } else {
                    acc[kb][q] += o[q];
                }
            }
        }
    }
    let base = (slot * TILE + row) * MAX_FP * NCOMP;
    for (var k = 0u; k < P.n_fp; k++) {
        for (var q = 0u; q < NCOMP; q++) {
            partials[base + k * NCOMP + q] = acc[k][q];
        }
    }
}
