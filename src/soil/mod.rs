//! Pure per-cell soil physics (SPEC §3–§5) in plain Rust: the CPU twins of the functions in
//! `shaders/soil.wgsl` (same names, same branches), plus the closed forms used as oracles.

pub mod closed_form;
pub mod estimators;
mod params;

pub use params::*;

/// Virgin loading pressure [Pa] at sinkage `z` [m] (Bekker, or peat with hydraulic diameter `dh`).
/// Twin of `virgin_pressure` in soil.wgsl.
pub fn virgin_pressure(s: &SoilGpu, b: f32, dh: f32, z: f32) -> f32 {
    if z <= 0.0 {
        return 0.0;
    }
    if s.pressure_model == PRESSURE_PEAT {
        return s.kp * z + (4.0 * s.mm / dh) * z * z;
    }
    (s.kc / b + s.kphi) * z.powf(s.n)
}

/// Sinkage of the rebounded surface after unloading from `z1`. Twin of `rebound_sinkage`.
pub fn rebound_sinkage(s: &SoilGpu, z1: f32) -> f32 {
    z1 * (1.0 - s.rs)
}

/// Pressure at compression sinkage `zc` of a cell with history (z1, p1). Twin of `cell_pressure`.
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
    if zc >= z1 || z1 <= 0.0 {
        return virgin_pressure(s, b, dh, zc);
    }
    let zu = rebound_sinkage(s, z1);
    if zc <= zu {
        return 0.0;
    }
    if s.reload_law == RELOAD_RUTTED && earlier {
        let pr = (s.kcr / b + s.kphir) * (zc - zu).powf(s.n);
        return pr.min(p1);
    }
    p1 * (1.0 - (z1 - zc) / (z1 * s.rs))
}

/// Shear stress [Pa] at shear displacement `j` [m] under pressure `p`. Twin of `shear_stress`.
pub fn shear_stress(s: &SoilGpu, j: f32, p: f32, residual: bool) -> f32 {
    if residual {
        return p.max(0.0) * s.tan_phir * (1.0 - (-j / s.k_jh).exp());
    }
    let tmax = s.c + p.max(0.0) * s.tan_phi;
    if s.shear_model == SHEAR_WONG {
        let a = 1.0 / (s.kr * (1.0 - (-1.0f32).exp())) - 1.0;
        return tmax * s.kr * (1.0 + a * (1.0 - j / s.kw).exp()) * (1.0 - (-j / s.kw).exp());
    }
    if s.shear_model == SHEAR_SSP {
        let e = (-j / s.k_omega).exp();
        let m = (1.0 - s.cpm) * (1.0 - s.cpm) - (e - s.cpm) * (e - s.cpm);
        let r = (e - s.cpr) * (e - s.cpr) - (1.0 - s.cpr) * (1.0 - s.cpr);
        return s.kpm * m * tmax + s.kpr * r * (s.ssp_res_ratio * tmax);
    }
    tmax * (1.0 - (-j / s.k_jh).exp())
}

/// Slip sinkage [m] a cell should have reached at |j| and compression `zc`, for a footprint
/// with slip `slip`, grouser height `grouser_h` and half length `half_len`.
/// Twin of `slip_sinkage_target`.
pub fn slip_sinkage_target(
    s: &SoilGpu,
    slip: f32,
    grouser_h: f32,
    half_len: f32,
    j: f32,
    zc: f32,
) -> f32 {
    if s.slip_sinkage == SLIP_REECE {
        let i = slip.clamp(0.0, 0.95);
        if i <= 0.0 {
            return 0.0;
        }
        return grouser_h * i / (1.0 - i) * (j / (i * 2.0 * half_len)).min(1.0);
    }
    if s.slip_sinkage == SLIP_BAEK {
        let jm = 0.009 * (j * 1000.0);
        return zc * 2.78 * (1.0 - (-jm.powf(1.77)).exp());
    }
    0.0
}
