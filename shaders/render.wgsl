// render.wgsl — rut maps rendered on the device: `pool` reduces the cells under each
// output pixel (max of the field, so the deepest rut survives; mean depth for the shading
// relief) and tracks the field's maximum; `render` colour-maps the pooled field and
// hill-shades the relief, writing packed RGBA8. Only the image comes back.
// soil.wgsl is prepended. CPU twin: src/cpu/render.rs `pool` and `render`.
// RenderParams is kept in sync with src/render.rs `RenderParams`.

struct RenderParams {
    nx: u32,      // cells of the rendered region along x
    ny: u32,      // … along y
    ntx: u32,     // tiles of the whole grid along x
    field: u32,   // FIELD_*
    out_w: u32,
    out_h: u32,
    ix0: u32,     // region's first cell along x
    iy0: u32,     // region's first cell along y
    cell_m: f32,
    px_x: f32,    // cells per pixel along x
    px_y: f32,    // cells per pixel along y
    vmin: f32,
    vmax: f32,    // ≤ vmin: use the pooled maximum
    exag: f32,    // vertical exaggeration of the relief for shading
    shade: f32,   // 0: flat colours, 1: full hill-shading
    pad2: f32,
}

@group(0) @binding(0) var<uniform> R: RenderParams;
@group(0) @binding(1) var<storage, read> table: array<u32>;
@group(0) @binding(2) var<storage, read> cells: array<Cell>;
@group(0) @binding(3) var<storage, read_write> pooled: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> range: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read> lut: array<u32>;
@group(0) @binding(6) var<storage, read_write> image: array<u32>;
// The scene's soils, for fields recomputed from the stored state (the shear stress).
@group(0) @binding(7) var<uniform> SOILS: array<Soil, MAX_SOILS>;

fn field_value(c: Cell) -> f32 {
    switch R.field {
        case FIELD_PRESSURE: { return c.p; }
        case FIELD_SHEAR: { return cell_shear_stress(SOILS[soil_id(c)], c); }
        case FIELD_SOIL: { return f32(soil_id(c)); }
        case FIELD_PASSES: { return f32(c.flags & PASS_MASK); }
        case FIELD_SLIP_SINKAGE: { return c.ss; }
        default: { return c.z0 - c.surf; }
    }
}

fn span(i: u32, per: f32, n: u32) -> vec2<u32> {
    let a = min(u32(floor(f32(i) * per)), n - 1u);
    let b = clamp(u32(floor(f32(i + 1u) * per)), a + 1u, n);
    return vec2<u32>(a, b);
}

@compute @workgroup_size(8, 8)
fn pool(@builtin(global_invocation_id) gid: vec3<u32>) {
    let px = gid.x;
    let py = gid.y;
    if (px >= R.out_w || py >= R.out_h) {
        return;
    }
    let sx = span(px, R.px_x, R.nx);
    let sy = span(R.out_h - 1u - py, R.px_y, R.ny);
    var vmax = 0.0;
    var dsum = 0.0;
    for (var ry = sy.x; ry < sy.y; ry++) {
        for (var rx = sx.x; rx < sx.y; rx++) {
            let ix = R.ix0 + rx;
            let iy = R.iy0 + ry;
            let s = table[(iy / TILE) * R.ntx + ix / TILE];
            if (s != NO_SLOT) {
                let c = cells[s * TILE_CELLS + (iy % TILE) * TILE + ix % TILE];
                vmax = max(vmax, field_value(c));
                dsum += c.z0 - c.surf;
            }
        }
    }
    let n = f32((sx.y - sx.x) * (sy.y - sy.x));
    pooled[py * R.out_w + px] = vec2<f32>(vmax, -dsum / n);
    atomicMax(&range[0], bitcast<u32>(max(vmax, 0.0)));
    if (R.field == FIELD_DEPTH && vmax <= 0.0) {
        atomicMax(&range[1], bitcast<u32>(max(-dsum / n, 0.0)));
    }
}

// Berms (soil above the original surface, docs/physics.md) in their own hue, so they never read
// as undisturbed ground or as a rut: from a third of the way from the colormap's low end
// to full berm colour at the tallest berm.
const BERM_RGB: vec3<f32> = vec3<f32>(214.0, 122.0, 38.0);

fn berm_rgb(low: vec3<f32>, height: f32, top: f32) -> vec3<f32> {
    var t = 1.0;
    if (top > 0.0) {
        t = clamp(height / top, 0.0, 1.0);
    }
    return mix(low, BERM_RGB, 0.35 + 0.65 * t);
}

fn unpack_rgb(v: u32) -> vec3<f32> {
    return vec3<f32>(f32(v & 255u), f32((v >> 8u) & 255u), f32((v >> 16u) & 255u));
}

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) gid: vec3<u32>) {
    let px = gid.x;
    let py = gid.y;
    if (px >= R.out_w || py >= R.out_h) {
        return;
    }
    let w = R.out_w;
    var vmax = R.vmax;
    if (vmax <= R.vmin) {
        vmax = bitcast<f32>(atomicLoad(&range[0]));
    }
    let v = pooled[py * w + px].x;
    var t = 0.0;
    if (vmax > R.vmin) {
        t = clamp((v - R.vmin) / (vmax - R.vmin), 0.0, 1.0);
    }
    var rgb = unpack_rgb(lut[u32(round(t * 255.0))]);
    let raised = pooled[py * w + px].y;
    if (R.field == FIELD_DEPTH && v <= 0.0 && raised > 0.0) {
        rgb = berm_rgb(unpack_rgb(lut[0]), raised, bitcast<f32>(atomicLoad(&range[1])));
    }
    // Relief gradient by central differences over at least one cell (an upsampled map
    // would otherwise see each cell as a flat plateau with a cliff); one-sided at the
    // edges; +y is up the image.
    let stx = max(1u, u32(ceil(1.0 / R.px_x)));
    let sty = max(1u, u32(ceil(1.0 / R.px_y)));
    let xl = px - min(px, stx);
    let xr = min(px + stx, w - 1u);
    let yu = py - min(py, sty);
    let yd = min(py + sty, R.out_h - 1u);
    let dx = max(f32(xr - xl), 1.0) * R.px_x * R.cell_m;
    let dy = max(f32(yd - yu), 1.0) * R.px_y * R.cell_m;
    let dzdx = (pooled[py * w + xr].y - pooled[py * w + xl].y) / dx;
    let dzdy = (pooled[yu * w + px].y - pooled[yd * w + px].y) / dy;
    let n = normalize(vec3<f32>(-R.exag * dzdx, -R.exag * dzdy, 1.0));
    // Light from the north-west, 45° up; a flat surface keeps the colormap's colour.
    let l = normalize(vec3<f32>(-0.5, 0.5, 0.70710678));
    let shade = clamp(dot(n, l) / l.z, 0.0, 1.5);
    let f = 1.0 + R.shade * (shade - 1.0);
    let c = clamp(round(rgb * f), vec3<f32>(0.0), vec3<f32>(255.0));
    image[py * w + px] = u32(c.x) | (u32(c.y) << 8u) | (u32(c.z) << 16u) | (255u << 24u);
}
