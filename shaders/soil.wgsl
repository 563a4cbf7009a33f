// soil.wgsl — structs, shared constants and the per-cell contact, passive face and commit;
// with pressure.wgsl (pressure–sinkage), shear.wgsl (the shear law and state, slip
// sinkage) and belt.wgsl (a belt lower run's profile) prepended to every kernel at load
// time (see src/gpu/shaders.rs).
//
// Every struct here is kept in sync with its #[repr(C)] Pod twin in Rust:
//   Cell           <-> src/grid/cell.rs    `Cell`
//   DispatchParams <-> src/grid/dispatch.rs `DispatchParams`
//   Soil           <-> src/soil/params.rs  `SoilGpu`
//   Footprint      <-> src/footprint.rs    `Footprint`
// every constant below has a Rust twin of the same name (kept in sync with the file named
// beside it), and every function has a CPU twin of the same name in src/cpu/soil.rs
// (pressure.wgsl's in src/cpu/pressure.rs, shear.wgsl's in src/cpu/shear.rs, belt.wgsl's
// in src/cpu/belt.rs).
// tests/layout.rs checks sizes, field offsets, constants and twin names with naga.

// Tiles (kept in sync with src/grid/tiles.rs).
const TILE: u32 = 16u;
const TILE_CELLS: u32 = 256u;
// A tile entry is (tile_id | footprint_mask << TILE_MASK_SHIFT, storage slot).
const TILE_ID_MASK: u32 = 0xFFFFFFu;
const TILE_MASK_SHIFT: u32 = 24u;
// Slot-table value of a tile that was never stored (its cells are virgin).
const NO_SLOT: u32 = 0xFFFFFFFFu;
// Workgroups per dispatch dimension; longer tile lists wrap into y.
const MAX_GROUPS_X: u32 = 65535u;
// The contact kernel's copy of the listed tiles' cells (contact.wgsl `tile_cell`): a
// tile is 3·TILE_CELLS texels of one texture row, TEX_TILES_PER_ROW tiles to a row.
const TEX_TILES_PER_ROW: u32 = 10u;
// Rows per block of the wrench reduction (reduce.wgsl).
const REDUCE_BLOCK: u32 = 64u;

// Wrench reduction (kept in sync with src/wrench.rs): MAX_FP footprints × NCOMP slots.
const MAX_FP: u32 = 8u;
const NCOMP: u32 = 24u;
const W_FX: u32 = 0u;              // force, world [N]
const W_FY: u32 = 1u;
const W_FZ: u32 = 2u;
const W_MX: u32 = 3u;              // moment about the footprint centre [N·m]
const W_MY: u32 = 4u;
const W_MZ: u32 = 5u;
const W_NORMAL_FRONT: u32 = 6u;    // vertical normal force, front half [N]
const W_NORMAL_REAR: u32 = 7u;
const W_THRUST_FRONT: u32 = 8u;    // shear force along the track axis, front half [N]
const W_THRUST_REAR: u32 = 9u;
const W_AREA: u32 = 10u;           // loaded horizontal area [m²]
const W_CELLS: u32 = 11u;          // cells in contact
const W_PRESSURE_ALONG: u32 = 12u; // pressure force along the track axis [N]
const W_MAX_ZC: u32 = 13u;         // deepest compression sinkage [m] (max-reduced)
const W_BOGGED: u32 = 14u;         // cells pressed through the peat mat
const W_PRESSURE_FORCE: u32 = 15u; // Σ p·area [N]
const W_RUT_AREA: u32 = 16u;       // loaded area on cells loaded in an earlier pass [m²]
const W_RUT_DROP: u32 = 17u;       // Σ area·(ss − zf) over those [m³]
const W_RUT_Z1: u32 = 18u;         // Σ area·z1s over those: the earlier passes' front [m³]
const W_PASSIVE: u32 = 19u;        // passive earth pressure force along the track axis [N]
const W_DISPLACED: u32 = 20u;      // volume pushed below the compression front this step [m³]
const W_RING_AREA: u32 = 21u;      // area of the cells that receive this footprint's flow [m²]
const W_SHEAR_DFDV_ALONG: u32 = 22u;  // −∂(shear force along the track)/∂(slip velocity along it) within the step [N·s/m]
const W_SHEAR_DFDV_ACROSS: u32 = 23u; // the same across the track [N·s/m] (the vehicle's implicit step)

// Pipeline-overridable feature switches (kept in sync with `Features` in src/gpu/mod.rs):
// the GPU path sets them from the soil record and the footprints when it creates the
// contact/commit pipelines, so a model or shape feature nobody uses compiles out (the
// software adapter runs the body of every branch). Each guards a run-time test of the same
// flag, so a pipeline with every switch on (the default) is right for any input; the CPU
// twins test the flags at run time only.
override BULLDOZING: bool = true;     // soil.bulldozing == BULLDOZING_PASSIVE
override FLOW: bool = true;           // soil.flow_fraction > 0
override PEAT: bool = true;           // soil.pressure_model == PRESSURE_PEAT
override RUTTED_RELOAD: bool = true;  // soil.reload_law == RELOAD_RUTTED
override WONG: bool = true;           // soil.shear_model == SHEAR_WONG
override SSP: bool = true;            // soil.shear_model == SHEAR_SSP
override REECE: bool = true;          // soil.slip_sinkage == SLIP_REECE
override BAEK: bool = true;           // soil.slip_sinkage == SLIP_BAEK
override RESIDUAL: bool = true;       // soil.residual_on_sheared == 1
override GROUSER_PLATES: bool = true; // some footprint has grouser_pitch > 0
override TRAPEZOID: bool = true;      // some footprint has trap_len > 0
override ROUND_ENDS: bool = true;     // some footprint has r_front > 0 or r_rear > 0
override VARYING: bool = true;        // the scene has several soils (a soil map)
override LAYERS: bool = true;         // some soil has layers below its top (n_layers > 0)
override BELT: bool = true;           // some footprint has a belt lower run (belt != 0)


// Soils (kept in sync with src/soil/params.rs): a scene's soils, chosen per cell by the
// soil id in its flags (bits SOIL_SHIFT…, kept in sync with src/grid/cell.rs); each soil
// with at most MAX_LAYERS layers below its top.
const MAX_SOILS: u32 = 8u;
const MAX_LAYERS: u32 = 4u;
const SOIL_SHIFT: u32 = 24u;
const SOIL_ID_MASK: u32 = 7u;

// Bulldozing models (kept in sync with src/soil/params.rs).
const BULLDOZING_NONE: u32 = 0u;
const BULLDOZING_PASSIVE: u32 = 1u;

// Model ids (kept in sync with src/soil/params.rs).
const PRESSURE_BEKKER: u32 = 0u;
const PRESSURE_PEAT: u32 = 1u;
const RELOAD_LINEAR: u32 = 0u;
const RELOAD_RUTTED: u32 = 1u;
const SHEAR_JH: u32 = 0u;
const SHEAR_WONG: u32 = 1u;
const SHEAR_SSP: u32 = 2u;
const SLIP_NONE: u32 = 0u;
const SLIP_REECE: u32 = 1u;
const SLIP_BAEK: u32 = 2u;

// Rut-map fields (kept in sync with src/render.rs).
const FIELD_DEPTH: u32 = 0u;
const FIELD_PRESSURE: u32 = 1u;
const FIELD_SHEAR: u32 = 2u;
const FIELD_PASSES: u32 = 3u;
const FIELD_SLIP_SINKAGE: u32 = 4u;
const FIELD_SOIL: u32 = 5u;

const BIG: f32 = 1.0e30;
// Cells beyond a footprint's reach that its tile lists and row spans add under passive
// bulldozing: the strip ahead of the face that carries its force (passive_face) lies
// within 2.5 cells of it.
const PASSIVE_STRIP_CELLS: f32 = 3.0;
// Steep parts of the sprocket/idler arcs: the Bekker law is a vertical-pressure law, so
// the reaction on an inclined element is p·A_h·n/n_z. Capping 1/n_z keeps a near-vertical
// arc end from producing unbounded horizontal force (slope ≤ ~72.5°).
const MIN_NZ: f32 = 0.3;

// Cell flag bits (low 16 bits: pass count; kept in sync with src/grid/cell.rs).
const PASS_MASK: u32 = 0xFFFFu;
const F_IN_CONTACT: u32 = 0x10000u;
const F_SHEARED_PREV: u32 = 0x20000u;
const F_BOGGED: u32 = 0x40000u;

// 48 bytes per cell. The soil column's top (its "base") is z0 − ss + zf; z1 and the
// elastic rebound are measured below it.
struct Cell {
    surf: f32,  // current surface height [m]
    p: f32,     // this step's normal pressure [Pa] (scratch; τ is recomputed from it)
    sx: f32,    // tangential stress of the soil on the track, world x [Pa] (shear state)
    sy: f32,    // tangential stress of the soil on the track, world y [Pa]
    j: f32,     // accumulated (yielding) shear displacement of this pass [m]
    ss: f32,    // slip sinkage applied (permanent lowering) [m]
    z1: f32,    // deepest compression sinkage reached [m], below the base
    p1: f32,    // pressure at z1 [Pa]
    z0: f32,    // original surface height [m]
    z1s: f32,   // z1 when the current (or last) pass began: the earlier passes' front [m]
    zf: f32,    // soil flow: loose soil deposited minus eroded here [m] (raises the base)
    flags: u32, // pass count | F_* bits
}

struct DispatchParams {
    nx: u32,
    ny: u32,
    ntx: u32,
    n_tiles: u32,
    cell_m: f32,
    dt_s: f32,
    step: u32,
    n_fp: u32,
    x0: f32,
    y0: f32,
    fused: u32,   // 1: contact.wgsl also commits the cells it evaluates (one pass per step)
    pad1: u32,
}

struct Soil {
    pressure_model: u32, // PRESSURE_*
    reload_law: u32,     // RELOAD_*
    shear_model: u32,    // SHEAR_*
    slip_sinkage: u32,   // SLIP_*
    kc: f32,
    kphi: f32,
    n: f32,
    rs: f32,
    kcr: f32,
    kphir: f32,
    kp: f32,
    mm: f32,
    c: f32,
    tan_phi: f32,
    tan_phir: f32,
    k_jh: f32,
    kr: f32,
    kw: f32,
    k_omega: f32,
    ssp_res_ratio: f32,
    cpm: f32,
    cpr: f32,
    kpm: f32,
    kpr: f32,
    sheared_after_m: f32,
    mat_thickness_m: f32,
    residual_on_sheared: u32,
    bulldozing: u32,        // BULLDOZING_*
    passive_c: f32,         // 0.67·c·Kc of virgin soil [Pa] (local failure: c', φ')
    passive_g: f32,         // γs·Kγ of virgin soil [N/m³]
    passive_cr: f32,        // the same for soil loaded in an earlier pass (φr, Ncr, Nγr)
    passive_gr: f32,
    flow_fraction: f32,     // share of the displaced volume moved to berms [-]
    tan_repose: f32,        // tan of the loose soil's repose angle
    flow_band_m: f32,       // width of the band around a footprint that receives its flow [m]
    flow_iterations: u32,   // repose relaxation sweeps per step
    c_per_m: f32,           // growth of c with depth below the original surface [Pa/m]
    n_layers: u32,          // layers below the top one (docs/physics.md, "Soils that vary")
    elastic_m: f32,         // shear state: displacement over which the elastic branch rises by τmax [m]
    damping_s: f32,         // shear state: damping time of the elastic branch [s]
    layers: array<Layer, MAX_LAYERS>,
}

// A layer of a soil from depth top_m down: its own Bekker and shear parameters (kept in
// sync with src/soil/params.rs `LayerGpu`).
struct Layer {
    top_m: f32,   // depth of its top below the original surface, as compression sinkage [m]
    kc: f32,
    kphi: f32,
    n: f32,
    c: f32,       // cohesion at its top [Pa]
    tan_phi: f32,
    k_m: f32,     // shear deformation modulus of the soil's shear law [m]
    c_per_m: f32, // growth of c with depth [Pa/m]
}

struct Footprint {
    cx: f32,  // centre of the lower run's bottom, world [m]
    cy: f32,
    cz: f32,
    cos_yaw: f32,
    sin_yaw: f32,
    cos_pitch: f32, // pitch > 0: nose up
    sin_pitch: f32,
    tan_roll: f32,  // lateral slope of the bottom (roll > 0: left side up)
    half_len: f32,  // half the straight lower run [m]
    half_width: f32,
    r_front: f32,   // idler/sprocket radius at the front end; 0 = vertical end
    r_rear: f32,
    bekker_b: f32,  // smaller dimension of the loaded area [m]
    hyd_diam: f32,  // 2Lb/(L+b) for the peat model [m]
    v_belt: f32,    // belt speed relative to the frame [m/s], > 0 drives forward
    slip: f32,      // track slip (for Reece slip sinkage)
    vx: f32,        // velocity of the centre [m/s]
    vy: f32,
    vz: f32,
    wx: f32,        // angular velocity [rad/s]
    wy: f32,
    wz: f32,
    grouser_h: f32,
    shear_width_factor: f32, // (b + 2 h_g)/b with side faces, else 1
    grouser_pitch: f32, // plate pitch of discrete grousers on the lower run; 0 = smooth belt
    grouser_t: f32,     // grouser thickness
    belt_phase: f32,    // belt travel [m]: grousers sit where (x' + phase) mod pitch < t
    trap_len: f32,      // length of each raised end of a trapezoid lower run [m]; 0 = straight
    trap_rise: f32,     // rise of the lower run at its ends [m]
    passive_gain: f32,  // tanh(along-track speed / 0.01 m/s), 0 while settling (passive_face)
    deposit_m: f32,     // soil flow: this step's deposit on its band cells [m] (flow.wgsl deposit_share)
    belt: u32,          // belt lower run: its profile's nodes n (0 = rigid run) | footprint index << 16 (BELT_H)
}

// Result of evaluating one cell against one footprint.
struct Eval {
    hit: bool,     // pressed: p > 0
    engaged: bool, // pressed, or a pass under way with the grousers still in the soil
    zc: f32,       // compression sinkage below the slip-lowered original surface [m]
    bottom: f32,   // track bottom height at the cell [m]
    p: f32,
    area: f32,     // loaded horizontal area h²·coverage [m²]
    n: vec3<f32>,  // unit bottom normal (up, into the track)
    vs: vec3<f32>, // tangential slip velocity of the track relative to the soil [m/s]
    j: f32,        // accumulated shear displacement after this step [m]
    st: vec2<f32>, // shear state after this step (world x, y) [Pa]: what the cell keeps
    sf: vec3<f32>, // tangential stress of the soil on the track this step [Pa]: the state plus damping
    sdir: vec3<f32>, // unit direction of the trial stress (the yield's direction)
    k_par: f32,    // −∂|stress|/∂(slip velocity) along sdir within the step [Pa·s/m]
    k_perp: f32,   // the same across sdir [Pa·s/m]
    d: f32,        // along-track coordinate (horizontal) of the cell, + = front half
    rel: vec3<f32>, // cell point relative to the track centre [m]
    rut: bool,     // the cell was loaded in an earlier pass
    z1s: f32,      // the earlier passes' compression front [m]
    drop: f32,     // ss − zf: how far the base lies below the original surface [m]
    dz1: f32,      // advance of the compression front this step [m]
    ss: f32,       // slip sinkage after this step [m]
    z1: f32,       // compression front after this step's slip sinkage, before loading [m]
    p1: f32,       // pressure at z1 [Pa]
}

// Height of the track bottom above fp.cz along the horizontal along-track coordinate d,
// as (height, normal_along, normal_up, along_coverage). height = BIG where no bottom.
// The bottom is the lower envelope of the convex hull of the lower run and both end
// circles (all tangent to the run's line), rotated by the pitch.
fn profile_bottom(fp: Footprint, d: f32, h: f32) -> vec4<f32> {
    let ct = fp.cos_pitch;
    let st = fp.sin_pitch;
    let seg = fp.half_len * ct;
    var r_end = fp.r_rear;
    if (d >= 0.0) {
        r_end = fp.r_front;
    }
    var cov = 1.0;
    if (r_end <= 0.0) {
        // Vertical end: partial coverage of the cell straddling it (exact when aligned).
        cov = clamp((seg - abs(d)) / h + 0.5, 0.0, 1.0);
    }
    var best = BIG;
    var na = 0.0;
    var nu = 1.0;
    if (abs(d) <= seg || (r_end <= 0.0 && cov > 0.0)) {
        best = d * st / ct;
        na = -st;
        nu = ct;
        // Trapezoid: the ends of the run rise linearly over trap_len (x' ≈ d/cosθ; the
        // rise is a few cm, so its horizontal shift under pitch is negligible).
        let xr = abs(d / ct) - (fp.half_len - fp.trap_len);
        if (TRAPEZOID && fp.trap_len > 0.0 && xr > 0.0) {
            let slope = fp.trap_rise / fp.trap_len * sign(d);
            best = best + min(xr, fp.trap_len) * abs(slope) * ct;
            let nl = inverseSqrt(1.0 + slope * slope);
            na = (-slope * ct - st) * nl;
            nu = (-slope * st + ct) * nl;
        }
        // A belt lower run: its height and slope from the profile between its nodes.
        if (BELT && fp.belt != 0u) {
            let bo = belt_offset(fp, d / ct);
            best = best + bo.x * ct;
            let nl = inverseSqrt(1.0 + bo.y * bo.y);
            na = (-bo.y * ct - st) * nl;
            nu = (-bo.y * st + ct) * nl;
        }
        // Discrete plates: grouser tips stand h_g proud of the belt and move with it.
        if (GROUSER_PLATES && fp.grouser_pitch > 0.0) {
            let g = fract((d / ct + fp.belt_phase) / fp.grouser_pitch) * fp.grouser_pitch;
            if (g < fp.grouser_t) {
                best = best - fp.grouser_h;
            }
        }
    }
    if (ROUND_ENDS && fp.r_front > 0.0) {
        let r = fp.r_front;
        let rz = r + fp.trap_rise;
        let dc = fp.half_len * ct - rz * st;
        let hc = fp.half_len * st + rz * ct;
        let q = d - dc;
        if (abs(q) < r) {
            let hh = hc - sqrt(r * r - q * q);
            if (hh < best) {
                best = hh;
                na = -q / r;
                nu = (hc - hh) / r;
            }
        }
    }
    if (ROUND_ENDS && fp.r_rear > 0.0) {
        let r = fp.r_rear;
        let rz = r + fp.trap_rise;
        let dc = -fp.half_len * ct - rz * st;
        let hc = -fp.half_len * st + rz * ct;
        let q = d - dc;
        if (abs(q) < r) {
            let hh = hc - sqrt(r * r - q * q);
            if (hh < best) {
                best = hh;
                na = -q / r;
                nu = (hc - hh) / r;
            }
        }
    }
    return vec4<f32>(best, na, nu, cov);
}

// Evaluate cell `c` at world (x, y) against footprint `fp`, without changing anything.
fn eval_cell(s: Soil, fp: Footprint, c: Cell, x: f32, y: f32, h: f32, dt: f32) -> Eval {
    var e: Eval;
    e.hit = false;
    e.engaged = false;
    e.zc = 0.0;
    e.bottom = BIG;
    e.p = 0.0;
    e.area = 0.0;
    e.n = vec3<f32>(0.0, 0.0, 1.0);
    e.vs = vec3<f32>(0.0, 0.0, 0.0);
    e.j = 0.0;
    e.st = vec2<f32>(0.0, 0.0);
    e.sf = vec3<f32>(0.0, 0.0, 0.0);
    e.sdir = vec3<f32>(0.0, 0.0, 0.0);
    e.k_par = 0.0;
    e.k_perp = 0.0;
    e.rel = vec3<f32>(0.0, 0.0, 0.0);
    e.rut = false;
    e.z1s = 0.0;
    e.drop = 0.0;
    e.dz1 = 0.0;
    e.ss = c.ss;
    e.z1 = c.z1;
    e.p1 = c.p1;
    let dx = x - fp.cx;
    let dy = y - fp.cy;
    let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
    let sl = -dx * fp.sin_yaw + dy * fp.cos_yaw;
    e.d = d;
    let cov_s = clamp((fp.half_width - abs(sl)) / h + 0.5, 0.0, 1.0);
    if (cov_s <= 0.0) {
        return e;
    }
    let pb = profile_bottom(fp, d, h);
    if (pb.x >= BIG || pb.w <= 0.0) {
        return e;
    }
    let bottom = fp.cz + pb.x + sl * fp.tan_roll;
    let passes = c.flags & PASS_MASK;
    let new_pass = (c.flags & F_IN_CONTACT) == 0u;
    var earlier_passes = passes;
    if (!new_pass) {
        earlier_passes = passes - 1u;
    }
    let uh = vec3<f32>(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = vec3<f32>(-fp.sin_yaw, fp.cos_yaw, 0.0);
    let nrm = normalize(pb.y * uh + pb.z * vec3<f32>(0.0, 0.0, 1.0) - pb.z * fp.tan_roll * vh);
    let t = pb.z * uh - pb.y * vec3<f32>(0.0, 0.0, 1.0);
    let rel = vec3<f32>(dx, dy, bottom - fp.cz);
    let vframe = vec3<f32>(fp.vx, fp.vy, fp.vz) + cross(vec3<f32>(fp.wx, fp.wy, fp.wz), rel);
    let vbp = vframe - fp.v_belt * t;
    let vs = vbp - dot(vbp, nrm) * nrm;
    // The shear displacement belongs to the belt element above the cell, which carries it
    // from the front of the contact (Wong: j = i·x at steady slip). Seen from a fixed cell
    // that is dj/dt = v_s − a·∂j/∂x, a = belt speed relative to the ground along the belt,
    // with ∂j/∂x ≈ j/x and x the belt distance from the front end of the lower run
    // (`belt_distance`): steady slip gives j = v_s·x/v_belt = i·x exactly, and a track
    // spinning on the spot builds j → x from rest. Integrated exactly over the step when it
    // damps (a ≥ 0), with x moving from x0 (where the frame's motion had the cell a step
    // ago) to xb: x held fixed over the step made j lag the cell's motion along the belt,
    // a first-order error that drifted the slip with dt (docs/physics.md, "The time step").
    // Without a belt (plates) j is the plain time integral of the slip velocity.
    var j0 = c.j;
    var s0 = vec2<f32>(c.sx, c.sy);
    if (new_pass) {
        j0 = 0.0;
        s0 = vec2<f32>(0.0, 0.0);
    }
    // The step carries the belt element's state by (f, g): what it held is kept as ·f, this
    // step's displacement enters as ·g (1, 1 without a belt).
    var f = 1.0;
    var g = 1.0;
    if (abs(fp.v_belt) > 1.0e-6) {
        let sgn = sign(fp.v_belt);
        let a = abs(fp.v_belt) - sgn * dot(vframe, t);
        let xr = fp.half_len * fp.cos_pitch - sgn * d;
        let xb = belt_distance(xr, h);
        let x0 = belt_distance(xr - sgn * dot(vframe, uh) * dt, h);
        if (a >= 0.0) {
            // Exact over the step for constant v_s and a, x linear in time from x0 to xb:
            // with u = (xb − x0)/xb (x0 ≥ 0.05 cells, so u < 1), l = −ln(1 − u)/u and
            // q = ∫a/x dt = a·dt·l/xb, j = j0·e^(−q) + v_s·dt·g with
            // g = (xb − x0·e^(−q))/(a·dt + xb − x0) = l·φ1(−(q + u·l)), which is i·x at
            // steady slip at any dt. Written through φ1, g has no difference of near-equal
            // terms, also where the frame moves the cell forward along the belt about as
            // fast as the belt runs (a·dt + xb − x0 near 0, a removable 0/0). l by its
            // series below 0.1 (error < 2e-7): the closed form loses digits there.
            let dx = xb - x0;
            let u = dx / xb;
            var l = 1.0 + u * (0.5 + u * (1.0 / 3.0 + u * (0.25 + u * (0.2 + u / 6.0))));
            if (abs(u) > 0.1) {
                l = -log(1.0 - u) / u;
            }
            let q = a * dt / xb * l;
            f = exp(-q);
            g = l * phi1(-(q + u * l));
        } else {
            f = 1.0 - a * dt / xb;
        }
    }
    // The accumulated shear displacement if the step yields: all of its displacement counts
    // (so monotonic loading accumulates |j| exactly as the displacement law j = i·x does).
    let jpl = j0 * f + length(vs.xy) * dt * g;
    // Slip sinkage takes soil off the top of the column this step, before the track
    // presses it: the compression front keeps its height (z1 shrinks with the base), so a
    // cell being lowered stays on the curve it was on (docs/physics.md, "Slip sinkage").
    var ss = c.ss;
    var z1 = c.z1;
    var p1 = c.p1;
    if (REECE || BAEK) {
        ss = max(c.ss, slip_sinkage_target(s, fp, jpl, c.z0 + c.zf - bottom));
        if (ss > c.ss) {
            z1 = max(c.z1 - (ss - c.ss), 0.0);
            p1 = virgin_pressure(s, fp.bekker_b, fp.hyd_diam, z1);
        }
    }
    let zc = c.z0 - ss + c.zf - bottom;
    let p = cell_pressure(s, fp.bekker_b, fp.hyd_diam, z1, p1, zc, earlier_passes > 0u);
    if (p <= 0.0) {
        // A pass survives a gap smaller than the grouser height: the grousers still shear
        // the soil (no pressure, no force), so j keeps growing. Plates (h_g = 0) end it.
        let gap = rebound_sinkage(s, z1) - zc;
        if (new_pass || gap >= fp.grouser_h) {
            return e;
        }
    } else {
        e.hit = true;
        e.area = h * h * cov_s * pb.w;
    }
    e.engaged = true;
    e.zc = zc;
    e.bottom = bottom;
    e.p = max(p, 0.0);
    e.n = nrm;
    e.rel = rel;
    e.vs = vs;
    e.ss = ss;
    e.z1 = z1;
    e.p1 = p1;
    var residual = (c.flags & F_SHEARED_PREV) != 0u;
    if (new_pass) {
        residual = (residual || c.j >= s.sheared_after_m) && passes > 0u;
    }
    residual = residual && RESIDUAL && s.residual_on_sheared == 1u;
    // Out of pressure (grousers still in the soil) there is no stress: the soil yields.
    e.j = jpl;
    if (e.hit) {
        shear_step(&e, soil_at(s, zc), s0, j0 * f, f, g, dt, residual);
    }
    e.rut = earlier_passes > 0u;
    e.z1s = c.z1s;
    if (new_pass) {
        e.z1s = c.z1;
    }
    e.drop = ss - c.zf;
    if (e.hit) {
        e.dz1 = max(zc - z1, 0.0);
    }
    return e;
}

// Rankine passive earth pressure on a footprint's leading face (docs/physics.md,
// "Bulldozing"), carried by the cells just ahead of it. Only face area that no
// pressure–sinkage law loads gets it: the vertical end of a flat footprint, and on a
// profiled one the part of the face above the profile's highest point (the wheel centre,
// r + trap_rise above the lower run), taken as a vertical face there. The soil pressed by
// an inclined bottom already pushes back through its Bekker pressure. The face stands
// from that edge up to the wall top of the cell ahead: its surface less the elastic
// rebound of earlier passes (a rut's floor is recompressed, not pushed), berms included.
// σp(z) = γs·Kγ·z + 0.67·c·Kc, z down from the wall top, integrated exactly over the face;
// soil heaped above the original surface is remoulded (c = 0, φr). The cells of a strip
// of two cells ahead of the face share it with hat weights that sum to one for any position
// of the face, so Σ weight·h·coverage over the strip is the face's width. The footprint's
// passive_gain (tanh of its along-track speed over 0.01 m/s, 0 while settling) picks the
// leading face by its sign and fades the force out at rest, so it never chatters.
struct Face {
    f: vec3<f32>,   // passive force on the track [N]
    rel: vec3<f32>, // its point of action relative to the footprint centre [m]
    along: f32,     // its part along the track axis [N] (< 0: resists forward motion)
}

fn passive_face(s: Soil, fp: Footprint, c: Cell, x: f32, y: f32, h: f32) -> Face {
    var o: Face;
    o.f = vec3<f32>(0.0, 0.0, 0.0);
    o.rel = vec3<f32>(0.0, 0.0, 0.0);
    o.along = 0.0;
    let dir = select(-1.0, 1.0, fp.passive_gain >= 0.0);
    let dx = x - fp.cx;
    let dy = y - fp.cy;
    let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
    let sl = -dx * fp.sin_yaw + dy * fp.cos_yaw;
    let cov_s = clamp((fp.half_width - abs(sl)) / h + 0.5, 0.0, 1.0);
    let ct = fp.cos_pitch;
    let st = fp.sin_pitch;
    let seg = fp.half_len * ct;
    var r = fp.r_rear;
    if (dir > 0.0) {
        r = fp.r_front;
    }
    // Flat end: the bottom at the end of the run (raised by a trapezoid's rise); its edge
    // cell is partly under the footprint, so the strip starts half a cell on.
    var tip = dir * seg;
    var edge = dir * seg * st / ct;
    if (fp.trap_len > 0.0) {
        edge = edge + fp.trap_rise * ct;
    }
    var start = 0.5 * h;
    if (r > 0.0) {
        let rz = r + fp.trap_rise;
        tip = dir * fp.half_len * ct - rz * st + dir * r;
        edge = dir * fp.half_len * st + rz * ct;
        start = 0.0;
    }
    let ahead = dir * (d - tip) - start;
    let w = max(1.0 - abs(ahead - h) / h, 0.0);
    let top = c.surf - s.rs * c.z1;
    let lo = fp.cz + edge + sl * fp.tan_roll;
    let zt = top - lo;
    if (w <= 0.0 || cov_s <= 0.0 || zt <= 0.0 || fp.passive_gain == 0.0) {
        return o;
    }
    // Above the original surface: remoulded heap (c = 0, φr); below it: the soil as it is.
    let hb = clamp(top - c.z0, 0.0, zt);
    var g = s.passive_g;
    var cp = s.passive_c;
    if ((c.flags & PASS_MASK) > 0u) {
        g = s.passive_gr;
        cp = s.passive_cr;
    }
    let gh = s.passive_gr;
    let per_width = 0.5 * gh * hb * hb + 0.5 * g * (zt * zt - hb * hb) + cp * (zt - hb);
    let moment = gh * hb * hb * hb / 3.0 + g * (zt * zt * zt - hb * hb * hb) / 3.0 + 0.5 * cp * (zt * zt - hb * hb);
    let uh = vec3<f32>(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = vec3<f32>(-fp.sin_yaw, fp.cos_yaw, 0.0);
    o.along = -fp.passive_gain * (w * h * cov_s * per_width);
    o.f = o.along * uh;
    o.rel = uh * tip + vh * sl + vec3<f32>(0.0, 0.0, top - moment / per_width - fp.cz);
    return o;
}

// The shear stress of a cell's last committed step [Pa]: the magnitude of its shear state
// (0 out of pressure).
fn cell_shear_stress(s: Soil, c: Cell) -> f32 {
    return select(0.0, length(vec2<f32>(c.sx, c.sy)), c.p > 0.0);
}

// The cell after this step when no footprint engages it: the pass ends, the surface
// rebounds elastically. Shared by commit.wgsl and the fused step in contact.wgsl.
fn released(s: Soil, c: Cell) -> Cell {
    var o = c;
    o.flags = c.flags & ~F_IN_CONTACT;
    o.surf = loose_surface(s, c.z0, c.ss, c.zf, c.z1);
    o.p = 0.0;
    return o;
}

// The surface of a cell out of contact [m]: its base z0 − ss + zf less the elastic rebound
// of its history. `released` and soil flow (which changes zf) both derive it here, so a
// cell flow touched releases to the same bits.
fn loose_surface(s: Soil, z0: f32, ss: f32, zf: f32, z1: f32) -> f32 {
    return z0 - ss + zf - rebound_sinkage(s, z1);
}

// Whether released(s, c) can differ from c, bit for bit. A cell out of contact was last
// written by `released` (or is virgin, or was loaded so), and nothing but soil flow changes
// it until a footprint engages it again, which sets zf and surf through loose_surface as
// `released` would: releasing it again gives back the same bits. The fused step stores
// only cells for which this holds or that a footprint engages: on the software adapter
// every store is a loop over the lanes, and the cells of a tile row outside the footprints'
// reach were a tenth of a 2 cm step.
fn release_changes(s: Soil, c: Cell) -> bool {
    return (c.flags & F_IN_CONTACT) != 0u;
}

// The cell after this step under the footprint that engages it with evaluation `e`:
// pass count, z1/p1, shear displacement, slip sinkage, surface, scratch fields.
fn committed(s: Soil, c: Cell, e: Eval) -> Cell {
    var o = c;
    var passes = c.flags & PASS_MASK;
    var flags = c.flags;
    if ((c.flags & F_IN_CONTACT) == 0u) {
        o.z1s = c.z1;
        // Sheared before this pass: in an earlier pass flagged so, or in the last one.
        let sheared = (c.flags & F_SHEARED_PREV) != 0u || c.j >= s.sheared_after_m;
        flags = flags & ~F_SHEARED_PREV;
        if (passes > 0u && sheared) {
            flags = flags | F_SHEARED_PREV;
        }
        passes = min(passes + 1u, PASS_MASK);
    }
    flags = (flags & ~PASS_MASK) | passes | F_IN_CONTACT;
    if (PEAT && s.pressure_model == PRESSURE_PEAT && e.zc > s.mat_thickness_m) {
        flags = flags | F_BOGGED;
    }
    o.flags = flags;
    o.z1 = e.z1;
    o.p1 = e.p1;
    if (e.hit && e.zc > e.z1) {
        o.z1 = e.zc;
        o.p1 = e.p;
    }
    o.sx = e.st.x;
    o.sy = e.st.y;
    o.j = e.j;
    o.ss = e.ss;
    if (e.hit) {
        o.surf = e.bottom;
    } else {
        o.surf = c.z0 - o.ss + c.zf - rebound_sinkage(s, o.z1);
    }
    o.p = e.p;
    return o;
}
