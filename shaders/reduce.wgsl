// reduce.wgsl — per-footprint wrench reduction of the row partials written by contact.wgsl.
// soil.wgsl is prepended. CPU twin: src/cpu/reduce.rs (`reduce_blocks`, `reduce`).
//
// Two passes, each a sum in a fixed order (the same inputs give the same bits, no atomics,
// no barrier tree, which on the software adapter cost more than the whole contact pass):
// `reduce_blocks` — one invocation per (block of REDUCE_BLOCK rows, footprint, vec4 of
// components) sums its block's rows in order (the rows of tiles that footprint reaches); `reduce` — one invocation per (footprint, component) sums
// the blocks in order. The f32 round-off grows with REDUCE_BLOCK + rows/REDUCE_BLOCK, and
// no loop runs more than 65 535 times (the software adapter caps every loop there, which
// silently dropped rows when one invocation summed them all).

@group(0) @binding(0) var<uniform> P: DispatchParams;
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> wrenches: array<f32>;
@group(0) @binding(3) var<storage, read_write> blocks: array<vec4<f32>>;
// The tile list the partials belong to: a row counts for footprint k only where k is in
// its tile's mask (the contact kernel does not write the other footprints' rows).
@group(0) @binding(4) var<storage, read> tiles: array<vec2<u32>>;

// The row partials' vec4s per footprint (kept in sync with NVEC in contact.wgsl).
const NVEC4: u32 = 6u;

fn fold(q: u32, a: f32, v: f32) -> f32 {
    if (q == W_MAX_ZC) {
        return max(a, v);
    }
    return a + v;
}

// The sum of four components at once: vec4 `w` of a footprint's partial holds components
// 4w … 4w + 3; W_MAX_ZC = 13 is the second of the fourth.
fn fold4(w: u32, a: vec4<f32>, v: vec4<f32>) -> vec4<f32> {
    let s = a + v;
    if (w == 3u) {
        return vec4<f32>(s.x, max(a.y, v.y), s.z, s.w);
    }
    return s;
}

// One invocation per (block, footprint, vec4 of components): a storage read costs the
// software adapter a loop over the lanes whatever its width, so each reads four components.
@compute @workgroup_size(64)
fn reduce_blocks(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let g = (wid.y * MAX_GROUPS_X + wid.x) * 64u + lid.x;
    let rows = P.n_tiles * TILE;
    let n_blocks = (rows + REDUCE_BLOCK - 1u) / REDUCE_BLOCK;
    if (g >= n_blocks * MAX_FP * NVEC4) {
        return;
    }
    let blk = g / (MAX_FP * NVEC4);
    let idx = g % (MAX_FP * NVEC4);
    let k = idx / NVEC4;
    let w = idx % NVEC4;
    var s = vec4<f32>(0.0);
    if (k < P.n_fp) {
        let end = min((blk + 1u) * REDUCE_BLOCK, rows);
        for (var r = blk * REDUCE_BLOCK; r < end; r++) {
            if (((tiles[r / TILE].x >> (TILE_MASK_SHIFT + k)) & 1u) != 0u) {
                s = fold4(w, s, partials[r * MAX_FP * NVEC4 + idx]);
            }
        }
    }
    blocks[g] = s;
}

@compute @workgroup_size(64)
fn reduce(@builtin(global_invocation_id) gid: vec3<u32>) {
    let idx = gid.x;
    if (idx >= MAX_FP * NCOMP) {
        return;
    }
    let k = idx / NCOMP;
    let q = idx % NCOMP;
    var s = 0.0;
    if (k < P.n_fp) {
        let n_blocks = (P.n_tiles * TILE + REDUCE_BLOCK - 1u) / REDUCE_BLOCK;
        for (var b = 0u; b < n_blocks; b++) {
            s = fold(q, s, blocks[(b * MAX_FP * NCOMP + idx) / 4u][idx % 4u]);
        }
    }
    wrenches[idx] = s;
}
