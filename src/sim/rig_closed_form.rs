//! The rig's closed-form steady thrust (docs/physics.md, "Shear laws", "Soils that vary"):
//! the whole-track forms of [`crate::soil::closed_form`] applied to the rig's track, on one
//! soil or on the soils a map lays under it; the drawbar rows' `thrust_closed_form_N` and
//! the tests' oracle.

use crate::params::RigParams;
use crate::soil::closed_form::*;

/// Closed-form steady thrust [N] of the rig's track on fresh soil (or, with `residual`,
/// on soil sheared in an earlier pass) for the scene's shear model (docs/physics.md, "Shear laws").
pub fn closed_form_thrust(
    spec: &RigParams,
    soil: &crate::soil::SoilGpu,
    slip: f64,
    residual: bool,
) -> f64 {
    let (l, b) = (spec.length_m as f64, spec.width_m as f64);
    let area = l * b;
    let w = spec.load_n as f64;
    let factor = if spec.side_shear {
        (b + 2.0 * spec.grouser_h_m as f64) / b
    } else {
        1.0
    };
    let (c, tphi) = (soil.c as f64, soil.tan_phi as f64);
    let f = if residual {
        thrust_residual(w, soil.tan_phir as f64, slip, l, soil.k_jh as f64)
    } else {
        match soil.shear_model {
            crate::soil::SHEAR_WONG => {
                thrust_wong(area, w, c, tphi, slip, l, soil.kr as f64, soil.kw as f64)
            }
            crate::soil::SHEAR_SSP => thrust_ssp(area, w, c, tphi, slip, l, Ssp::of(soil)),
            _ => thrust_jh(area, w, c, tphi, slip, l, soil.k_jh as f64),
        }
    };
    f * factor
}

/// Closed-form steady thrust [N] of the rig's level track, flat L × b at sinkage `z_m`,
/// over the scene's soils (docs/physics.md, "Soils that vary" and "Shear laws"), averaged
/// over the track centres `centres_x`. Each point of the track takes the soil `map` names
/// there (soil 0 without a map), that soil's shear parameters at `z_m` (its layer, c grown
/// with depth) and its virgin pressure at `z_m`, the pressures scaled together so that
/// they carry the load; τ integrates along the track with j = i·s from the front, each
/// soil's stretch of each strip in closed form. One soil without layers gives
/// [`closed_form_thrust`].
#[allow(clippy::too_many_arguments)]
pub fn closed_form_thrust_over_soils(
    spec: &RigParams,
    soils: &[crate::soil::SoilGpu],
    map: Option<&crate::grid::soil_map::SoilMap>,
    y: f32,
    centres_x: &[f32],
    z_m: f64,
    slip: f64,
    residual: bool,
) -> f64 {
    // Strips across the track and samples along each: where a soil's stretch of a strip
    // starts and ends is known to L/SAMPLES, a small share of a stretch of a map's pixels.
    const STRIPS: usize = 64;
    const SAMPLES: usize = 1024;
    let (l, b) = (spec.length_m as f64, spec.width_m as f64);
    let dh = 2.0 * l * b / (l + b);
    let factor = if spec.side_shear {
        (b + 2.0 * spec.grouser_h_m as f64) / b
    } else {
        1.0
    };
    let at: Vec<crate::soil::SoilGpu> = soils
        .iter()
        .map(|s| crate::cpu::soil::soil_at(s, z_m as f32))
        .collect();
    let pressure: Vec<f64> = soils
        .iter()
        .map(|s| crate::cpu::soil::virgin_pressure(s, b as f32, dh as f32, z_m as f32) as f64)
        .collect();
    let shape = |s: &crate::soil::SoilGpu| {
        if residual {
            return ShearShape::jh(s.k_jh as f64);
        }
        match s.shear_model {
            crate::soil::SHEAR_WONG => ShearShape::wong(s.kr as f64, s.kw as f64),
            crate::soil::SHEAR_SSP => ShearShape::ssp(Ssp::of(s)),
            _ => ShearShape::jh(s.k_jh as f64),
        }
    };
    let shapes: Vec<ShearShape> = at.iter().map(shape).collect();
    let (dy, ds) = (b / STRIPS as f64, l / SAMPLES as f64);
    let mut total = 0.0;
    for &xc in centres_x {
        let front = xc as f64 + 0.5 * l;
        // Per soil: area [m²] and ∫ τ/τmax dA [m²].
        let mut area = vec![0.0; soils.len()];
        let mut shear = vec![0.0; soils.len()];
        for q in 0..STRIPS {
            let yq = y - 0.5 * b as f32 + ((q as f64 + 0.5) * dy) as f32;
            let id_at = |m: usize| {
                let x = (front - (m as f64 + 0.5) * ds) as f32;
                map.map_or(0, |m| m.id_at(x, yq) as usize)
                    .min(soils.len() - 1)
            };
            let mut start = 0;
            let mut id = id_at(0);
            for m in 1..=SAMPLES {
                let next = if m < SAMPLES { id_at(m) } else { usize::MAX };
                if next != id {
                    let (sa, sb) = (start as f64 * ds, m as f64 * ds);
                    area[id] += (sb - sa) * dy;
                    shear[id] += shapes[id].integral(slip, sa, sb) * dy;
                    start = m;
                    id = next;
                }
            }
        }
        let carried: f64 = area.iter().zip(&pressure).map(|(a, p)| a * p).sum();
        // The soils' pressures at z_m scaled to carry the load (at z_m = 0, uniform W/A).
        let w = spec.load_n as f64;
        let p_of = |k: usize| {
            if carried > 0.0 {
                pressure[k] * w / carried
            } else {
                w / (l * b)
            }
        };
        total += (0..soils.len())
            .map(|k| {
                let s = &at[k];
                let tmax = if residual {
                    p_of(k) * s.tan_phir as f64
                } else {
                    s.c as f64 + p_of(k) * s.tan_phi as f64
                };
                tmax * shear[k]
            })
            .sum::<f64>();
    }
    factor * total / centres_x.len().max(1) as f64
}
