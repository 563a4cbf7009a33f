// reduce.wgsl — per-footprint wrench reduction of the row partials written by contact.wgsl.
// soil.wgsl is prepended. CPU twin: src/cpu/reduce.rs `reduce`.
//
// One invocation per (footprint, component) sums all rows in row order:
// a fixed order, so the same inputs give the same bits, and no barrier tree (which on the
// software adapter cost more than the whole contact pass).

@group(0) @binding(0) var<uniform> P: DispatchParams;
@group(0) @binding(1) var<storage, read> partials: array<f32>;
@group(0) @binding(2) var<storage, read_write> wrenches: array<f32>;

@compute @workgroup_size(64)
fn reduce(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= MAX_FP * NCOMP) {
        return;
    }
    let k = idx / NCOMP;
    let q = idx % NCOMP;
    // Two-level sum (blocks of 64 rows, then the blocks): same fixed order every time, and
    // the f32 round-off grows with 64 + rows/64 instead of rows.
    var s = 0.0;
    if (k < P.n_fp) {
        let rows = P.n_tiles * TILE;
        var r = 0u;
        while (r < rows) {
            let end = min(r + 64u, rows);
            var blk = 0.0;
            for (; r < end; r++) {
                let v = partials[r * MAX_FP * NCOMP + idx];
                if (q == W_MAX_ZC) {
                    blk = max(blk, v);
                } else {
                    blk += v;
                }
            }
            if (q == W_MAX_ZC) {
                s = max(s, blk);
            } else {
                s += blk;
            }
        }
    }
    wrenches[idx] = s;
}
