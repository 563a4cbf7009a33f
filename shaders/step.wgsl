// step.wgsl — the bindings and the footprint choice shared by the two per-step kernels,
// contact.wgsl and commit.wgsl; composed after soil.wgsl and before either of them
// (src/gpu/shaders.rs). CPU twin: src/cpu/step.rs (`best_footprint`).
// The binding numbers are kept in sync with the explicit layouts in src/gpu/bind.rs.

@group(0) @binding(0) var<uniform> P: DispatchParams;
@group(0) @binding(1) var<uniform> S: Soil;
@group(0) @binding(2) var<storage, read> fps: array<Footprint>;
@group(0) @binding(3) var<storage, read> tiles: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read_write> cells: array<Cell>;

// The footprint that acts on a cell, and its evaluation.
struct Best {
    e: Eval,
    k: u32,
}

// Among the footprints in `mask`: the deepest one that presses the cell, else the first
// whose pass is still engaged (tracks never share a cell in practice). `best.e.engaged`
// is false when none acts on the cell.
fn best_footprint(c: Cell, x: f32, y: f32, mask: u32) -> Best {
    var best: Best;
    best.e.hit = false;
    best.e.engaged = false;
    best.k = 0u;
    for (var k = 0u; k < P.n_fp; k++) {
        if ((mask & (1u << k)) == 0u) {
            continue;
        }
        let e = eval_cell(S, fps[k], c, x, y, P.cell_m, P.dt_s);
        if ((e.hit && (!best.e.hit || e.bottom < best.e.bottom)) || (e.engaged && !best.e.engaged)) {
            best.e = e;
            best.k = k;
        }
    }
    return best;
}
