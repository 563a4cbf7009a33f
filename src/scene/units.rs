//! Units caught before the run (docs/guide.md, "Units caught before the run"): the Bekker
//! static sinkage of the scene's body under its load, which a modulus in kN given as N or
//! a mass in tonnes given as kg puts metres deep or under a micrometre; soil angles under
//! 1° (radians given for degrees); SSP constants that miss the law's conditions; and, for a run that diverges, the stiffness that made it.

use super::validate::Check;
use super::{Scene, SceneError, SoilSpec};
use crate::params::Params;
use crate::soil::closed_form::static_sinkage;
use crate::soil::{SoilGpu, PRESSURE_BEKKER};

/// Static sinkages below this are refused (a load or a modulus off by 1000s) [m].
pub const SINKAGE_MIN_M: f64 = 1e-6;
/// Static sinkages beyond this many body lengths are refused [-].
pub const SINKAGE_MAX_LENGTHS: f64 = 2.0;

/// The scene's loaded body as the unit check sees it: its mean pressure on the soil.
#[derive(Clone, Debug, PartialEq)]
pub struct Load {
    /// What is pressed: "the vehicle's", "the plate's", "the rig's".
    pub body: &'static str,
    /// The key and value that set the load, for the message.
    pub load_key: String,
    /// Mean pressure on the footprint [Pa].
    pub pressure_pa: f64,
    /// The footprint's width b (the smaller side) [m].
    pub width_m: f64,
    /// The footprint's length along travel [m].
    pub length_m: f64,
}

/// The loads of every body the scene holds: vehicle, plate, rig.
pub fn loads(p: &Params) -> Vec<Load> {
    [vehicle_load(p), plate_load(p), rig_load(p)]
        .into_iter()
        .flatten()
        .collect()
}

/// The vehicle's weight spread over its tracks' footprints, on the first track's width.
pub fn vehicle_load(p: &Params) -> Option<Load> {
    let v = p.vehicle.as_ref().filter(|v| !v.tracks.is_empty())?;
    let area: f64 = v
        .tracks
        .iter()
        .map(|t| t.length_m as f64 * t.width_m as f64)
        .sum();
    let load_key = if v.weight_given {
        format!("vehicle.weight_n = {} N", v.weight_n)
    } else {
        format!("vehicle.mass_kg = {} kg", v.mass_kg)
    };
    Some(Load {
        body: "the vehicle's",
        load_key,
        pressure_pa: v.weight_n as f64 / area,
        width_m: v.tracks[0].width_m as f64,
        length_m: v.tracks.iter().map(|t| t.length_m).fold(0.0, f32::max) as f64,
    })
}

/// The plate at its highest target pressure.
pub fn plate_load(p: &Params) -> Option<Load> {
    let pl = p.plate.as_ref()?;
    let top = pl.targets_pa.iter().copied().fold(0.0, f32::max) as f64;
    Some(Load {
        body: "the plate's",
        load_key: format!("plate.targets_pa up to {top} Pa"),
        pressure_pa: top,
        width_m: pl.length_m.min(pl.width_m) as f64,
        length_m: pl.length_m.max(pl.width_m) as f64,
    })
}

/// The rig's load on its footprint.
pub fn rig_load(p: &Params) -> Option<Load> {
    let r = p.rig.as_ref()?;
    let (l, b) = (r.length_m as f64, r.width_m as f64);
    Some(Load {
        body: "the rig's",
        load_key: format!("rig.load_n = {} N", r.load_n),
        pressure_pa: r.load_n as f64 / (l * b),
        width_m: b,
        length_m: l,
    })
}

/// Bekker's static sinkage of `soil` under `load` [m], for a Bekker soil (`None` for peat).
/// NaN when kc/b + kφ ≤ 0 (no bearing strength).
pub fn static_sinkage_m(soil: &SoilGpu, load: &Load) -> Option<f64> {
    (soil.pressure_model == PRESSURE_BEKKER).then(|| {
        let k = soil.kc as f64 / load.width_m + soil.kphi as f64;
        if k <= 0.0 {
            f64::NAN
        } else {
            static_sinkage(
                soil.kc as f64,
                soil.kphi as f64,
                soil.n as f64,
                load.width_m,
                load.pressure_pa,
            )
        }
    })
}

/// A length for a message: millimetres to metres as read, tiny and huge ones in e-notation.
fn metres(z: f64) -> String {
    if !(1e-3..1e3).contains(&z) {
        format!("{z:.2e} m")
    } else if z >= 1.0 {
        format!("{z:.2} m")
    } else {
        format!("{z:.4} m")
    }
}

/// A pressure for a message, in Pa under 1 kPa, else in kPa.
fn pressure(p: f64) -> String {
    if p < 1e3 {
        format!("{p:.3} Pa")
    } else {
        format!("{:.3} kPa", p / 1e3)
    }
}

/// Refuse a scene whose static sinkage shows a unit mistake, and collect the warnings
/// (angles under 1°; a library preset's sinkage under 1 µm, which is the soil, not a slip of
/// units). Every Bekker soil of the table is judged under every body's load.
pub(super) fn check(p: &Params, s: &Scene, c: &Check) -> Result<Vec<String>, SceneError> {
    let mut warnings = Vec::new();
    let specs: Vec<(String, &SoilSpec)> = std::iter::once(("soil".to_string(), &s.soil))
        .chain(
            s.soils
                .iter()
                .enumerate()
                .map(|(k, sp)| (format!("soils[{k}]"), sp)),
        )
        .collect();
    for ((name, spec), soil) in specs.iter().zip(&p.soils) {
        angle_warnings(name, spec, &mut warnings);
        if let Some((key, why)) = super::validate::ssp_warning(soil) {
            warnings.push(format!("{name}.{key}: {why}"));
        }
        for load in loads(p) {
            let Some(z) = static_sinkage_m(soil, &load) else {
                continue;
            };
            let deep = SINKAGE_MAX_LENGTHS * load.length_m;
            let why = if z.is_nan() {
                format!(
                    "kc/b + kphi = {} ≤ 0 on b = {} m: the soil bears no load",
                    (soil.kc as f64 / load.width_m + soil.kphi as f64) as f32,
                    load.width_m as f32
                )
            } else if z > deep && spec.layers.is_empty() {
                format!(
                    "{} static sinkage would be {}, more than {SINKAGE_MAX_LENGTHS} × its length ({})",
                    load.body,
                    metres(z),
                    metres(load.length_m)
                )
            } else if z < SINKAGE_MIN_M {
                let why = format!(
                    "{} static sinkage would be {}, under 1 µm",
                    load.body,
                    metres(z)
                );
                // A published soil's constants carry their units: a nearly rigid soil, not
                // a slip. It is said, not refused.
                if name == "soil" && p.provenance.soil_preset.is_some() {
                    warnings.push(format!(
                        "soil.preset = {:?}: {why} (Bekker, at {} on b = {} m): a nearly rigid soil for this load; its landings want a small sim.dt_s",
                        p.provenance.soil_preset.as_deref().unwrap_or_default(),
                        pressure(load.pressure_pa),
                        load.width_m as f32
                    ));
                    continue;
                }
                why
            } else {
                continue;
            };
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: format!("{name}.kc, {name}.kphi, {name}.n"),
                reason: format!(
                    "{why} (Bekker, (p/(kc/b + kphi))^(1/n) at p = {} on b = {} m); check their units: kc = {} N/m^(n+1), kphi = {} N/m^(n+2), n = {} (dimensionless; a modulus in kN is 1000 × its value in N), and the load, {}",
                    pressure(load.pressure_pa),
                    load.width_m as f32,
                    soil.kc,
                    soil.kphi,
                    soil.n,
                    load.load_key
                ),
            });
        }
    }
    Ok(warnings)
}

/// Soil angles above 0 and under 1°: radians given where degrees are read (φ = 0, an
/// undrained clay, stays silent).
fn angle_warnings(name: &str, s: &SoilSpec, out: &mut Vec<String>) {
    let mut angles = vec![
        (format!("{name}.phi_deg"), Some(s.phi_deg)),
        (format!("{name}.phi_r_deg"), s.phi_r_deg),
        (format!("{name}.repose_deg"), s.repose_deg),
    ];
    for (i, l) in s.layers.iter().enumerate() {
        angles.push((format!("{name}.layers[{i}].phi_deg"), l.phi_deg));
    }
    for (key, v) in angles {
        if let Some(v) = v.filter(|v| *v > 0.0 && *v < 1.0) {
            out.push(format!(
                "{key} = {v}: an angle under 1° — radians? ({v} rad = {:.1}°); angles are read in degrees",
                (v as f64).to_degrees()
            ));
        }
    }
}

/// For a run that diverged: the vehicle's mass and pitch inertia against the soil's
/// static stiffness (n·W/z0 at the static sinkage z0, the slope of Bekker's load curve),
/// as the heave and pitch periods in steps of `sim.dt_s`. `None` off a Bekker soil.
pub fn stiffness_note(p: &Params) -> Option<String> {
    let v = p.vehicle.as_ref()?;
    let load = vehicle_load(p)?;
    let z0 = static_sinkage_m(&p.soils[0], &load).filter(|z| z.is_finite() && *z > 0.0)?;
    let w = v.weight_n as f64;
    let k = p.soils[0].n as f64 * w / z0;
    let area: f64 = v
        .tracks
        .iter()
        .map(|t| t.length_m as f64 * t.width_m as f64)
        .sum();
    // Each track's share of k, at its mount and over its own length.
    let k_pitch: f64 = v
        .tracks
        .iter()
        .map(|t| {
            let (l, x) = (t.length_m as f64, t.mount_m[0] as f64);
            k * l * t.width_m as f64 / area * (x * x + l * l / 12.0)
        })
        .sum();
    let tau = std::f64::consts::TAU;
    let heave = tau * (v.mass_kg as f64 / k).sqrt();
    let pitch = tau * (v.inertia_kgm2[1] as f64 / k_pitch).sqrt();
    let dt = p.clock.dt_s as f64;
    Some(format!(
        "the vehicle (vehicle.mass_kg = {} kg, pitch inertia {} kg·m²) on the soil's static stiffness ({k:.3e} N/m at its static sinkage {}) heaves with a period of {:.3} ms and pitches with {:.3} ms, {:.1} steps of sim.dt_s = {} s (an explicit step wants 10 or more): check the units of vehicle.mass_kg, vehicle.inertia_kgm2 and soil.kc, soil.kphi, soil.n",
        v.mass_kg,
        v.inertia_kgm2[1],
        metres(z0),
        heave * 1e3,
        pitch * 1e3,
        heave.min(pitch) / dt,
        p.clock.dt_s
    ))
}
