//! CPU twins of `shaders/pressure.wgsl`: a cell's pressure–sinkage (the virgin laws, the
//! soil at a depth, the rebound, the unload/reload line), one Rust function per WGSL
//! function with the same name, arguments and branches.

use crate::grid::{Cell, SOIL_ID_MASK, SOIL_SHIFT};
use crate::soil::{
    SoilGpu, MAX_LAYERS, PRESSURE_PEAT, RELOAD_RUTTED, SHEAR_JH, SHEAR_SSP, SHEAR_WONG,
};

/// Virgin loading pressure [Pa] at sinkage `z` [m] (Bekker, or peat with hydraulic diameter `dh`).
/// Twin of `virgin_pressure` in pressure.wgsl.
pub fn virgin_pressure(s: &SoilGpu, b: f32, dh: f32, z: f32) -> f32 {
    if z <= 0.0 {
        return 0.0;
    }
    if s.pressure_model == PRESSURE_PEAT {
        return s.kp * z + (4.0 * s.mm / dh) * z * z;
    }
    if s.n_layers > 0 {
        return layered_pressure(s, b, z);
    }
    (s.kc / b + s.kphi) * z.powf(s.n)
}

/// Twin of `soil_id` in pressure.wgsl: the cell's index in the scene's soils.
pub fn soil_id(c: &Cell) -> u32 {
    (c.flags >> SOIL_SHIFT) & SOIL_ID_MASK
}

/// Twin of `layered_pressure` in pressure.wgsl: the virgin pressure of a layered soil, each
/// layer's curve entered at the pressure the layer above reached at its top.
pub fn layered_pressure(s: &SoilGpu, b: f32, z: f32) -> f32 {
    let mut k = s.kc / b + s.kphi;
    let mut n = s.n;
    let mut top = 0.0;
    let mut off = 0.0;
    for l in &s.layers[..(s.n_layers as usize).min(MAX_LAYERS)] {
        if z > l.top_m {
            let pb = k * (l.top_m - top + off).powf(n);
            k = l.kc / b + l.kphi;
            n = l.n;
            off = (pb / k).powf(1.0 / n);
            top = l.top_m;
        }
    }
    k * (z - top + off).powf(n)
}

/// Twin of `soil_at` in pressure.wgsl: the shear parameters at depth `z` (the layer's c, tan φ
/// and K, c grown by its c_per_m).
pub fn soil_at(s: &SoilGpu, z: f32) -> SoilGpu {
    let mut o = *s;
    let mut grow = s.c_per_m;
    for l in &s.layers[..(s.n_layers as usize).min(MAX_LAYERS)] {
        if z > l.top_m {
            o.c = l.c - l.c_per_m * l.top_m;
            grow = l.c_per_m;
            o.tan_phi = l.tan_phi;
            if s.shear_model == SHEAR_JH {
                o.k_jh = l.k_m;
            }
            if s.shear_model == SHEAR_WONG {
                o.kw = l.k_m;
            }
            if s.shear_model == SHEAR_SSP {
                o.k_omega = l.k_m;
            }
        }
    }
    o.c += grow * z.max(0.0);
    o
}

/// Sinkage of the rebounded surface after unloading from `z1`. Twin of `rebound_sinkage`.
pub fn rebound_sinkage(s: &SoilGpu, z1: f32) -> f32 {
    z1 * (1.0 - s.rs)
}

/// Twin of `cell_pressure` in pressure.wgsl: pressure at compression sinkage `zc` for a cell
/// whose history is (z1, p1); `earlier`: loaded in an earlier pass (rutted reload). One
/// power law serves the virgin curve and the rutted reload, as in the kernel.
#[allow(clippy::too_many_arguments)]
pub fn cell_pressure(
    s: &SoilGpu,
    b: f32,
    dh: f32,
    z1: f32,
    p1: f32,
    zc: f32,
    earlier: bool,
) -> f32 {
    let virgin = zc >= z1 || z1 <= 0.0;
    let zu = rebound_sinkage(s, z1);
    let rutted = s.reload_law == RELOAD_RUTTED && earlier;
    let k = if virgin {
        s.kc / b + s.kphi
    } else {
        s.kcr / b + s.kphir
    };
    let power = k * (if virgin { zc } else { zc - zu }).max(0.0).powf(s.n);
    if virgin {
        if zc <= 0.0 {
            return 0.0;
        }
        if s.pressure_model == PRESSURE_PEAT || s.n_layers > 0 {
            return virgin_pressure(s, b, dh, zc);
        }
        return power;
    }
    if zc <= zu {
        return 0.0;
    }
    if rutted {
        return power.min(p1);
    }
    p1 * (1.0 - (z1 - zc) / (z1 * s.rs))
}
