// Pressure–sinkage of a cell (docs/physics.md, "Pressure–sinkage", "Soils that vary"):
// the virgin laws (Bekker, layered, Wong's peat mat), the soil at a depth, the rebound and
// the unload/reload line. Appended to soil.wgsl (its structs and constants) in every
// kernel; kept in sync with src/cpu/pressure.rs.

// The soil id of a cell (its index in the scene's soils).
fn soil_id(c: Cell) -> u32 {
    return (c.flags >> SOIL_SHIFT) & SOIL_ID_MASK;
}

fn virgin_pressure(s: Soil, b: f32, dh: f32, z: f32) -> f32 {
    if (z <= 0.0) {
        return 0.0;
    }
    if (PEAT && s.pressure_model == PRESSURE_PEAT) {
        return s.kp * z + (4.0 * s.mm / dh) * z * z;
    }
    if (LAYERS && s.n_layers > 0u) {
        return layered_pressure(s, b, z);
    }
    return (s.kc / b + s.kphi) * pow(z, s.n);
}

// Virgin pressure of a layered soil at sinkage z (docs/physics.md, "Soils that vary"): each
// layer's own Bekker curve, entered at the pressure the layer above reached at its top, so
// the curve is continuous and bends at each boundary: below the top d_i of layer i,
// p = k_i·(z − d_i + z_i)^n_i with k_i·z_i^n_i = p(d_i).
fn layered_pressure(s: Soil, b: f32, z: f32) -> f32 {
    var k = s.kc / b + s.kphi;
    var n = s.n;
    var top = 0.0;
    var off = 0.0;
    for (var i = 0u; i < min(s.n_layers, MAX_LAYERS); i++) {
        let l = s.layers[i];
        if (z > l.top_m) {
            let pb = k * pow(l.top_m - top + off, n);
            k = l.kc / b + l.kphi;
            n = l.n;
            off = pow(pb / k, 1.0 / n);
            top = l.top_m;
        }
    }
    return k * pow(z - top + off, n);
}

// The soil's shear parameters at depth z (compression sinkage below the original surface):
// the layer's c, tan φ and K where a layer lies there, and c grown by c_per_m·z.
fn soil_at(s: Soil, z: f32) -> Soil {
    var o = s;
    var grow = s.c_per_m;
    if (LAYERS) {
        for (var i = 0u; i < min(s.n_layers, MAX_LAYERS); i++) {
            let l = s.layers[i];
            if (z > l.top_m) {
                o.c = l.c - l.c_per_m * l.top_m;
                grow = l.c_per_m;
                o.tan_phi = l.tan_phi;
                o.k_jh = select(o.k_jh, l.k_m, s.shear_model == SHEAR_JH);
                o.kw = select(o.kw, l.k_m, s.shear_model == SHEAR_WONG);
                o.k_omega = select(o.k_omega, l.k_m, s.shear_model == SHEAR_SSP);
            }
        }
    }
    o.c = o.c + grow * max(z, 0.0);
    return o;
}

// Sinkage (below the slip-lowered original surface) of the unloaded, rebounded surface.
fn rebound_sinkage(s: Soil, z1: f32) -> f32 {
    return z1 * (1.0 - s.rs);
}

// Pressure at compression sinkage zc for a cell whose history is (z1, p1).
// `earlier` is true when the cell was loaded in an earlier pass (rutted-soil reload).
// Bekker's virgin curve and the rutted reload are the same power law of different bases,
// so one pow serves both: the software adapter evaluates every branch.
fn cell_pressure(s: Soil, b: f32, dh: f32, z1: f32, p1: f32, zc: f32, earlier: bool) -> f32 {
    let virgin = zc >= z1 || z1 <= 0.0;
    let zu = rebound_sinkage(s, z1);
    let rutted = RUTTED_RELOAD && s.reload_law == RELOAD_RUTTED && earlier;
    let k = select(s.kcr / b + s.kphir, s.kc / b + s.kphi, virgin);
    let power = k * pow(max(select(zc - zu, zc, virgin), 0.0), s.n);
    if (virgin) {
        if (zc <= 0.0) {
            return 0.0;
        }
        if ((PEAT && s.pressure_model == PRESSURE_PEAT) || (LAYERS && s.n_layers > 0u)) {
            return virgin_pressure(s, b, dh, zc);
        }
        return power;
    }
    if (zc <= zu) {
        return 0.0;
    }
    if (rutted) {
        return min(power, p1);
    }
    // Linear law: k = p1/(z1·rs) so that p(zu) = 0.
    return p1 * (1.0 - (z1 - zc) / (z1 * s.rs));
}
