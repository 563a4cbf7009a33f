// belt.wgsl — a belt lower run's profile (docs/physics.md, "Track systems"): the node
// heights a footprint with a belt presses with, and the rows the contact kernel sums its
// load into. Composed after soil.wgsl, pressure.wgsl and shear.wgsl (src/gpu/shaders.rs);
// profile_bottom in soil.wgsl reads it. CPU twin: src/cpu/belt.rs.

// Belt lower runs (docs/physics.md, "Track systems"; kept in sync with src/wrench.rs): a
// footprint with a belt carries a height profile of at most MAX_BELT_NODES nodes over its
// straight run, and the contact kernel sums its pressure and shear force by node (rows) in
// fixed point of 1/BELT_ROW_SCALE N, so the integer sums are the same in any order.
const MAX_BELT_NODES: u32 = 128u;
const BELT_ROW_SCALE: f32 = 4096.0;
// Node heights of every footprint's belt above the straight run's line [m], footprint k's
// from k·MAX_BELT_NODES on (set by the host each step from the belt solve). A uniform: the
// software adapter reads a storage buffer lane by lane with a bounds check each. Bound by
// the contact and commit kernels; kernels that never reach profile_bottom leave it unbound.
@group(0) @binding(15) var<uniform> BELT_H: array<vec4<f32>, 256>;

// Node i of footprint fp's belt profile [m].
fn belt_node(fp: Footprint, i: u32) -> f32 {
    let at = (fp.belt >> 16u) * MAX_BELT_NODES + i;
    return BELT_H[at / 4u][at % 4u];
}

// The belt's height above the straight run's line [m] and its slope at x' [m] along the
// run (from its rear end −half_len to its front end half_len, the nodes evenly spaced),
// linear between nodes; the ends hold their node's height.
fn belt_offset(fp: Footprint, xp: f32) -> vec2<f32> {
    let n = fp.belt & 0xFFFFu;
    let ds = 2.0 * fp.half_len / f32(n - 1u);
    let u = clamp((xp + fp.half_len) / ds, 0.0, f32(n - 1u));
    let i = min(u32(u), n - 2u);
    let h0 = belt_node(fp, i);
    let h1 = belt_node(fp, i + 1u);
    return vec2<f32>(h0 + (h1 - h0) * (u - f32(i)), (h1 - h0) / ds);
}

// The belt profile node whose row holds x' [m] along the run (rows are centred on the
// nodes, the end rows half as long; the end wheels' arcs are in none).
fn belt_row(fp: Footprint, xp: f32) -> u32 {
    let n = fp.belt & 0xFFFFu;
    let ds = 2.0 * fp.half_len / f32(n - 1u);
    return u32(clamp(floor((xp + fp.half_len) / ds + 0.5), 0.0, f32(n - 1u)));
}
