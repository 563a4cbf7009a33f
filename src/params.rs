//! `Params`: a scene resolved once. Every default is written here, once, with its unit
//! ([`defaults`]); the heightmap is read once; the soil is turned into the kernels' record;
//! every value is then range-checked ([`crate::scene::validate`]) with its key path. All
//! the library's bodies (vehicle, plate, rig) and outputs read `Params`, never the raw
//! [`Scene`].

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::grid::{GridSpec, InitialSurface};
use crate::scene::validate::Check;
use crate::scene::{
    self, FootprintMode, HingeKind, InternalResistance, LoadsSpec, PressureModel, ReloadLaw,
    Scene, SceneError, ShearModel, Side, SlipSinkage, SoilSpec, SprocketEnd, StepSegment,
    SurfaceKind,
};
use crate::soil::{self, estimators, SoilGpu};

/// Every default of a scene key that is not zero, false or empty, with its unit.
pub mod defaults {
    /// `soil.rs`: sinkage ratio [-] (Ce ≈ 0.1–0.2·Cc for cohesive soil).
    pub const RS: f32 = 0.1;
    /// `soil.shear.k_m`: J-H shear deformation modulus K [m].
    pub const K_JH_M: f32 = 0.025;
    /// `soil.shear.kr`: Wong Kr = τres/τmax [-] (Xia's seafloor clay).
    pub const WONG_KR: f32 = 0.42;
    /// `soil.shear.kw_m`: Wong Kw [m] (Xia's seafloor clay).
    pub const WONG_KW_M: f32 = 0.037;
    /// `soil.shear.residual_on_sheared`: sheared cells use the residual J-H law.
    pub const RESIDUAL_ON_SHEARED: bool = true;
    /// `soil.shear.sheared_after_m`: |j| from which a cell counts as sheared [m].
    pub const SHEARED_AFTER_M: f32 = 0.001;
    /// `soil.mat_thickness_m`: peat mat thickness [m]; the default never bogs.
    pub const MAT_THICKNESS_M: f32 = f32::MAX;
    /// `terrain.heightmap_scale_m`: height of pixel value 65535 [m].
    pub const HEIGHTMAP_SCALE_M: f32 = 1.0;
    /// `sim.dt_s`: time step [s].
    pub const DT_S: f32 = 1e-3;
    /// `output.every_s`: interval between time-series rows [s].
    pub const OUTPUT_EVERY_S: f32 = 0.1;
    /// `plate.rate_mps`: plate speed while loading or unloading [m/s].
    pub const PLATE_RATE_MPS: f32 = 0.02;
    /// `rig.belt_speed_mps`: belt speed of the drawbar rig [m/s].
    pub const RIG_BELT_SPEED_MPS: f32 = 0.5;
    /// `rig.pitch_free`: the rig's track trims freely in pitch.
    pub const RIG_PITCH_FREE: bool = true;
    /// `rig.settle_lengths`: travel before measuring [track lengths].
    pub const RIG_SETTLE_LENGTHS: f32 = 1.5;
    /// `rig.measure_lengths`: travel averaged for the steady state [track lengths].
    pub const RIG_MEASURE_LENGTHS: f32 = 1.0;
    /// `vehicle.gravity_mps2` [m/s²].
    pub const GRAVITY_MPS2: f32 = 9.81;
    /// `vehicle.ci`: internal resistance coefficient of the constant model [-] (SPEC §6: 3–8 %).
    pub const CI: f32 = 0.05;
    /// `vehicle.v0_mps`: Xia's reference speed V0 [m/s].
    pub const V0_MPS: f32 = 0.5;
    /// `vehicle.tracks[].limit_deg`: ± pitch limit of a rotatable track [deg] (SPEC §8).
    pub const LIMIT_DEG: f32 = 15.0;
    /// `vehicle.tracks[].stop_stiffness_nm_rad` [N·m/rad].
    pub const STOP_STIFFNESS_NM_RAD: f32 = 1.0e6;
    /// `vehicle.tracks[].stop_damping_nms_rad` [N·m·s/rad].
    pub const STOP_DAMPING_NMS_RAD: f32 = 2.0e4;
    /// `vehicle.tracks[].hinge_damping_nms_rad` [N·m·s/rad].
    pub const HINGE_DAMPING_NMS_RAD: f32 = 5.0e3;
}

/// The clock of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClockParams {
    /// Time step [s] (`sim.dt_s`).
    pub dt_s: f32,
    /// Simulated time from t = 0 [s] (`sim.duration_s`; plate: upper limit).
    pub duration_s: f32,
    /// Settle time before t = 0 [s] (`sim.settle_s`, default 0).
    pub settle_s: f32,
    /// Interval between time-series rows [s] (`output.every_s`).
    pub output_every_s: f32,
}

/// Inputs of the SPEC §6 estimators beyond the kernels' soil record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorSoil {
    /// Bekker virgin law (else the peat mat).
    pub bekker: bool,
    /// γs [N/m³] (`soil.gamma_n_m3`, default 0).
    pub gamma_n_m3: f64,
    /// φ [rad].
    pub phi: f64,
    /// φr [rad] (as the kernels use it).
    pub phi_r: f64,
    /// Nc (`soil.nc`, default Prandtl's from φ).
    pub nc: f64,
    /// Nγ (`soil.ngamma`, default Vesić's from φ).
    pub ngamma: f64,
    /// Nc of rutted soil (`soil.ncr`, default from φr).
    pub ncr: f64,
    /// Nγ of rutted soil (`soil.ngammar`, default from φr).
    pub ngammar: f64,
}

/// One track, resolved (`[[vehicle.tracks]]`; see [`scene::TrackSpec`] for the keys).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackParams {
    /// Name used in the time-series columns.
    pub name: String,
    /// Hinge point relative to the CG, body frame [m].
    pub mount_m: [f32; 3],
    /// Contact length L [m].
    pub length_m: f32,
    /// Width b [m].
    pub width_m: f32,
    /// Grouser height h_g [m].
    pub grouser_h_m: f32,
    /// Grouser thickness [m].
    pub grouser_t_m: f32,
    /// Sprocket pitch radius [m].
    pub sprocket_radius_m: f32,
    /// Idler radius [m].
    pub idler_radius_m: f32,
    /// Length of each raised end of a trapezoid lower run [m] (0: straight).
    pub trapezoid_end_m: f32,
    /// Rise at the ends [m].
    pub trapezoid_rise_m: f32,
    /// Sprocket end.
    pub sprocket: SprocketEnd,
    /// Plate pitch [m].
    pub plate_pitch_m: f32,
    /// Plate count.
    pub plate_count: u32,
    /// Hinge kind.
    pub hinge: HingeKind,
    /// ± pitch limit [deg].
    pub limit_deg: f32,
    /// Soft-stop stiffness [N·m/rad].
    pub stop_stiffness_nm_rad: f32,
    /// Soft-stop damping [N·m·s/rad].
    pub stop_damping_nms_rad: f32,
    /// Hinge damping [N·m·s/rad].
    pub hinge_damping_nms_rad: f32,
    /// Pitch inertia about the hinge [kg·m²] (default 1/12 of the track's share of the mass
    /// times (L + r_s + r_i)²).
    pub pitch_inertia_kgm2: f32,
    /// Shear over b + 2·h_g.
    pub side_shear: bool,
    /// Drive schedule it follows (default left for mount y ≥ 0).
    pub side: Side,
}

/// The vehicle, resolved (`[vehicle]`; see [`scene::VehicleSpec`] for the keys).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    /// Footprint mode.
    pub footprint: FootprintMode,
    /// Discrete grousers on the belts.
    pub grousers: bool,
    /// Total mass [kg].
    pub mass_kg: f32,
    /// Principal inertia [kg·m²] (given, or of the uniform `inertia_box_m`).
    pub inertia_kgm2: [f32; 3],
    /// Gravity [m/s²].
    pub gravity_mps2: f32,
    /// Effective weight [N]: `weight_n` if given, else mass·g − buoyancy.
    pub weight_n: f32,
    /// Whether `weight_n` was given (then buoyancy is not applied separately).
    pub weight_given: bool,
    /// Buoyancy volume [m³].
    pub buoyancy_volume_m3: f32,
    /// Centre of buoyancy relative to the CG, body frame [m].
    pub buoyancy_center_m: [f32; 3],
    /// Water density [kg/m³].
    pub water_density_kg_m3: f32,
    /// Frontal area [m²].
    pub frontal_area_m2: f32,
    /// Drag coefficient [-].
    pub drag_cd: f32,
    /// Water current [m/s].
    pub current_mps: [f32; 2],
    /// Internal resistance model.
    pub internal_resistance: InternalResistance,
    /// Ci [-].
    pub ci: f32,
    /// V0 [m/s].
    pub v0_mps: f32,
    /// Xia's CsV on the estimators.
    pub velocity_coefficient: bool,
    /// CG height above the lower runs [m].
    pub cg_height_m: f32,
    /// Initial CG position [m].
    pub start_m: [f32; 2],
    /// Initial heading [deg].
    pub start_yaw_deg: f32,
    /// Tracks.
    pub tracks: Vec<TrackParams>,
    /// Left schedule (STEP segments, deg/s).
    pub drive_left: Vec<StepSegment>,
    /// Right schedule (default: the left one).
    pub drive_right: Vec<StepSegment>,
    /// External loads.
    pub loads: LoadsSpec,
}

/// The bevameter plate, resolved (`[plate]`).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateParams {
    /// Length along x [m].
    pub length_m: f32,
    /// Width along y [m].
    pub width_m: f32,
    /// Speed while loading or unloading [m/s].
    pub rate_mps: f32,
    /// Target pressures in order [Pa].
    pub targets_pa: Vec<f32>,
    /// Yaw [deg].
    pub yaw_deg: f32,
    /// Centre [m].
    pub center_m: [f32; 2],
}

/// The drawbar rig, resolved (`[rig]`).
#[derive(Clone, Debug, PartialEq)]
pub struct RigParams {
    /// Contact length L [m].
    pub length_m: f32,
    /// Width b [m].
    pub width_m: f32,
    /// Vertical load W [N].
    pub load_n: f32,
    /// Belt speed [m/s].
    pub belt_speed_mps: f32,
    /// Grouser height [m].
    pub grouser_h_m: f32,
    /// Shear over b + 2·h_g.
    pub side_shear: bool,
    /// Wheel radius [m] (0: vertical ends).
    pub wheel_radius_m: f32,
    /// Free pitch (else held level).
    pub pitch_free: bool,
    /// Travel before measuring [track lengths].
    pub settle_lengths: f32,
    /// Travel averaged [track lengths].
    pub measure_lengths: f32,
}

/// A scene resolved once: what every run, output and test reads.
#[derive(Clone, Debug)]
pub struct Params {
    /// Scene name (`scene`, default the file stem).
    pub name: String,
    /// The scene file.
    pub source: PathBuf,
    /// The grid.
    pub grid: GridSpec,
    /// The original surface (heightmap read).
    pub surface: InitialSurface,
    /// The kernels' soil record.
    pub soil: SoilGpu,
    /// Estimator inputs.
    pub estimators: EstimatorSoil,
    /// The clock.
    pub clock: ClockParams,
    /// Summary window [t0, t1] [s].
    pub report_window_s: [f32; 2],
    /// The vehicle (`rutgrid run`).
    pub vehicle: Option<VehicleParams>,
    /// The plate (`rutgrid plate`).
    pub plate: Option<PlateParams>,
    /// The rig (`rutgrid drawbar`).
    pub rig: Option<RigParams>,
}

fn box_inertia(m: f32, b: [f32; 3]) -> [f32; 3] {
    let [x, y, z] = b;
    [
        m * (y * y + z * z) / 12.0,
        m * (x * x + z * z) / 12.0,
        m * (x * x + y * y) / 12.0,
    ]
}

impl Params {
    /// Read a scene file with `--set` overrides and resolve it.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, Error> {
        Self::from_scene(&scene::load(path, sets)?)
    }

    /// Resolve a parsed scene: defaults, required keys, the heightmap, ranges.
    pub fn from_scene(s: &Scene) -> Result<Self, Error> {
        let path = &s.source;
        let c = Check { path };
        let t = &s.terrain;
        // Sizes first: the grid's cell count depends on them.
        c.range("terrain.cell_m", t.cell_m, 0.0005, 1.0, false)?;
        c.pos("terrain.size_m[0]", t.size_m[0])?;
        c.pos("terrain.size_m[1]", t.size_m[1])?;
        let nx = (t.size_m[0] / t.cell_m).round().max(1.0) as u32;
        let ny = (t.size_m[1] / t.cell_m).round().max(1.0) as u32;
        let [x0, y0] = t
            .origin_m
            .unwrap_or([-0.5 * nx as f32 * t.cell_m, -0.5 * ny as f32 * t.cell_m]);
        let grid = GridSpec {
            nx,
            ny,
            cell_m: t.cell_m,
            x0,
            y0,
        };
        let (soil, estimators) = resolve_soil(&s.soil, &c)?;
        let vehicle = s.vehicle.as_ref().map(resolve_vehicle).transpose()?;
        let p = Params {
            name: s.scene.clone().unwrap_or_default(),
            source: s.source.clone(),
            grid,
            surface: InitialSurface::Flat { height: 0.0 },
            soil,
            estimators,
            clock: ClockParams {
                dt_s: s.sim.dt_s.unwrap_or(defaults::DT_S),
                duration_s: s.sim.duration_s,
                settle_s: s.sim.settle_s,
                output_every_s: s.output.every_s.unwrap_or(defaults::OUTPUT_EVERY_S),
            },
            report_window_s: s.report.window_s,
            vehicle,
            plate: s.plate.as_ref().map(|p| PlateParams {
                length_m: p.length_m,
                width_m: p.width_m,
                rate_mps: p.rate_mps.unwrap_or(defaults::PLATE_RATE_MPS),
                targets_pa: p.targets_pa.clone(),
                yaw_deg: p.yaw_deg,
                center_m: p.center_m,
            }),
            rig: s.rig.as_ref().map(|r| RigParams {
                length_m: r.length_m,
                width_m: r.width_m,
                load_n: r.load_n,
                belt_speed_mps: r.belt_speed_mps.unwrap_or(defaults::RIG_BELT_SPEED_MPS),
                grouser_h_m: r.grouser_h_m,
                side_shear: r.side_shear,
                wheel_radius_m: r.wheel_radius_m,
                pitch_free: r.pitch_free.unwrap_or(defaults::RIG_PITCH_FREE),
                settle_lengths: r.settle_lengths.unwrap_or(defaults::RIG_SETTLE_LENGTHS),
                measure_lengths: r.measure_lengths.unwrap_or(defaults::RIG_MEASURE_LENGTHS),
            }),
        };
        scene::validate::check(&p, s)?;
        // The heightmap is read last, once, after every value is known to be sane.
        let surface = match t.surface {
            SurfaceKind::Flat => InitialSurface::Flat { height: t.height_m },
            SurfaceKind::Plane => InitialSurface::Plane {
                height: t.height_m,
                tan_x: t.slope_x_deg.to_radians().tan(),
                tan_y: t.slope_y_deg.to_radians().tan(),
            },
            SurfaceKind::Heightmap => {
                let rel = t.heightmap.clone().unwrap_or_default();
                let file = s.source.parent().map(|d| d.join(&rel)).unwrap_or(rel);
                InitialSurface::heightmap(
                    &file,
                    t.heightmap_scale_m.unwrap_or(defaults::HEIGHTMAP_SCALE_M),
                    t.height_m,
                )?
            }
        };
        Ok(Params { surface, ..p })
    }

    /// The scene file's name for messages.
    pub fn file(&self) -> &Path {
        &self.source
    }
}

fn resolve_vehicle(v: &scene::VehicleSpec) -> Result<VehicleParams, SceneError> {
    let n = v.tracks.len() as f32;
    let g = v.gravity_mps2.unwrap_or(defaults::GRAVITY_MPS2);
    let tracks = v
        .tracks
        .iter()
        .map(|t| TrackParams {
            name: t.name.clone(),
            mount_m: t.mount_m,
            length_m: t.length_m,
            width_m: t.width_m,
            grouser_h_m: t.grouser_h_m,
            grouser_t_m: t.grouser_t_m,
            sprocket_radius_m: t.sprocket_radius_m,
            idler_radius_m: t.idler_radius_m,
            trapezoid_end_m: t.trapezoid_end_m,
            trapezoid_rise_m: t.trapezoid_rise_m,
            sprocket: t.sprocket,
            plate_pitch_m: t.plate_pitch_m,
            plate_count: t.plate_count,
            hinge: t.hinge,
            limit_deg: t.limit_deg.unwrap_or(defaults::LIMIT_DEG),
            stop_stiffness_nm_rad: t
                .stop_stiffness_nm_rad
                .unwrap_or(defaults::STOP_STIFFNESS_NM_RAD),
            stop_damping_nms_rad: t
                .stop_damping_nms_rad
                .unwrap_or(defaults::STOP_DAMPING_NMS_RAD),
            hinge_damping_nms_rad: t
                .hinge_damping_nms_rad
                .unwrap_or(defaults::HINGE_DAMPING_NMS_RAD),
            pitch_inertia_kgm2: t.pitch_inertia_kgm2.unwrap_or_else(|| {
                let span = t.length_m + t.sprocket_radius_m + t.idler_radius_m;
                v.mass_kg / n * span * span / 12.0
            }),
            side_shear: t.side_shear,
            side: t.side.unwrap_or(if t.mount_m[1] >= 0.0 {
                Side::Left
            } else {
                Side::Right
            }),
        })
        .collect();
    let inertia_kgm2 = match (v.inertia_kgm2, v.inertia_box_m) {
        (Some(i), _) => i,
        (None, Some(b)) => box_inertia(v.mass_kg, b),
        // Checked by validate::check (names the key); a unit box keeps this total.
        (None, None) => box_inertia(v.mass_kg, [1.0; 3]),
    };
    Ok(VehicleParams {
        footprint: v.footprint,
        grousers: v.grousers,
        mass_kg: v.mass_kg,
        inertia_kgm2,
        gravity_mps2: g,
        weight_n: v
            .weight_n
            .unwrap_or(v.mass_kg * g - v.buoyancy_volume_m3 * v.water_density_kg_m3 * g),
        weight_given: v.weight_n.is_some(),
        buoyancy_volume_m3: v.buoyancy_volume_m3,
        buoyancy_center_m: v.buoyancy_center_m,
        water_density_kg_m3: v.water_density_kg_m3,
        frontal_area_m2: v.frontal_area_m2,
        drag_cd: v.drag_cd,
        current_mps: v.current_mps,
        internal_resistance: v.internal_resistance,
        ci: v.ci.unwrap_or(defaults::CI),
        v0_mps: v.v0_mps.unwrap_or(defaults::V0_MPS),
        velocity_coefficient: v.velocity_coefficient,
        cg_height_m: v.cg_height_m,
        start_m: v.start_m,
        start_yaw_deg: v.start_yaw_deg,
        tracks,
        drive_left: v.drive.left.clone(),
        drive_right: v
            .drive
            .right
            .clone()
            .unwrap_or_else(|| v.drive.left.clone()),
        loads: v.loads.clone(),
    })
}

/// The kernels' soil record and the estimators' inputs from `[soil]`, with the keys each
/// model requires.
fn resolve_soil(s: &SoilSpec, c: &Check) -> Result<(SoilGpu, EstimatorSoil), SceneError> {
    let sh = &s.shear;
    let mut g = SoilGpu {
        rs: s.rs.unwrap_or(defaults::RS),
        c: s.c_pa,
        mat_thickness_m: s.mat_thickness_m.unwrap_or(defaults::MAT_THICKNESS_M),
        residual_on_sheared: sh
            .residual_on_sheared
            .unwrap_or(defaults::RESIDUAL_ON_SHEARED) as u32,
        sheared_after_m: sh.sheared_after_m.unwrap_or(defaults::SHEARED_AFTER_M),
        k_jh: sh.k_m.unwrap_or(defaults::K_JH_M),
        ..Default::default()
    };
    g.tan_phi = s.phi_deg.to_radians().tan();
    let phir = match (s.phi_r_deg, s.ip_percent) {
        (Some(v), _) => v,
        (None, Some(ip)) => {
            c.range("soil.ip_percent", ip, 1.0, 500.0, false)?;
            soil::closed_form::phi_r_from_ip_deg(ip as f64) as f32
        }
        (None, None) => s.phi_deg,
    };
    g.tan_phir = phir.to_radians().tan();
    match s.pressure_model {
        PressureModel::Bekker => {
            let why = "when soil.pressure_model = \"bekker\"";
            g.pressure_model = soil::PRESSURE_BEKKER;
            g.kc = c.required("soil.kc", s.kc, why)?;
            g.kphi = c.required("soil.kphi", s.kphi, why)?;
            g.n = c.required("soil.n", s.n, why)?;
        }
        PressureModel::Peat => {
            let why = "when soil.pressure_model = \"peat\"";
            g.pressure_model = soil::PRESSURE_PEAT;
            g.kp = c.required("soil.kp", s.kp, why)?;
            g.mm = c.required("soil.mm", s.mm, why)?;
            // The mat law is linear plus quadratic in z; n only enters the rutted reload.
            g.n = 1.0;
        }
    }
    if s.reload_law == ReloadLaw::Rutted {
        let why = "when soil.reload_law = \"rutted\"";
        g.reload_law = soil::RELOAD_RUTTED;
        g.kcr = c.required("soil.kcr", s.kcr, why)?;
        g.kphir = c.required("soil.kphir", s.kphir, why)?;
    }
    match sh.model {
        ShearModel::Jh => g.shear_model = soil::SHEAR_JH,
        ShearModel::Wong => {
            g.shear_model = soil::SHEAR_WONG;
            g.kr = sh.kr.unwrap_or(defaults::WONG_KR);
            g.kw = sh.kw_m.unwrap_or(defaults::WONG_KW_M);
        }
        ShearModel::Ssp => {
            let why = "when soil.shear.model = \"ssp\"";
            g.shear_model = soil::SHEAR_SSP;
            g.k_omega = c.required("soil.shear.k_omega_m", sh.k_omega_m, why)?;
            g.cpm = c.required("soil.shear.cpm", sh.cpm, why)?;
            g.cpr = c.required("soil.shear.cpr", sh.cpr, why)?;
            g.kpm = c.required("soil.shear.kpm", sh.kpm, why)?;
            g.kpr = c.required("soil.shear.kpr", sh.kpr, why)?;
            g.ssp_res_ratio = c.required("soil.shear.tau_res_ratio", sh.tau_res_ratio, why)?;
        }
    }
    g.slip_sinkage = match s.slip_sinkage {
        SlipSinkage::None => soil::SLIP_NONE,
        SlipSinkage::Reece => soil::SLIP_REECE,
        SlipSinkage::Baek => soil::SLIP_BAEK,
    };
    let phi = (s.phi_deg as f64).to_radians();
    let phi_r = (g.tan_phir as f64).atan();
    let (nc0, ng0) = estimators::bearing_factors(phi);
    let (ncr0, ngr0) = estimators::bearing_factors(phi_r);
    let est = EstimatorSoil {
        bekker: s.pressure_model == PressureModel::Bekker,
        gamma_n_m3: s.gamma_n_m3 as f64,
        phi,
        phi_r,
        nc: s.nc.map_or(nc0, f64::from),
        ngamma: s.ngamma.map_or(ng0, f64::from),
        ncr: s.ncr.map_or(ncr0, f64::from),
        ngammar: s.ngammar.map_or(ngr0, f64::from),
    };
    Ok((g, est))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xia(sets: &[&str]) -> Result<Params, Error> {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_four_track.toml");
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Params::load(&path, &sets)
    }

    #[test]
    fn defaults_fill_what_the_scene_leaves_out() {
        let p = xia(&[]).unwrap();
        let v = p.vehicle.as_ref().unwrap();
        assert_eq!(p.soil.rs, 0.1);
        assert_eq!(v.ci, 0.05);
        assert_eq!(v.drive_right, v.drive_left);
        assert_eq!(v.tracks[0].limit_deg, 15.0);
        assert_eq!(v.tracks[0].side, Side::Left);
        assert_eq!(v.tracks[1].side, Side::Right);
        // Xia's effective weight: 7 t × 9.81 with no separate buoyancy.
        assert!((v.weight_n - 7000.0 * 9.81).abs() < 1e-2);
        assert!(p.plate.is_none() && p.rig.is_none());
    }

    #[test]
    fn overrides_reach_the_resolved_values_and_ranges_are_checked() {
        let p = xia(&["sim.dt_s=0.004", "soil.rs=0.2"]).unwrap();
        assert_eq!((p.clock.dt_s, p.soil.rs), (0.004, 0.2));
        let e = xia(&["soil.rs=0"]).unwrap_err().to_string();
        assert!(e.contains("soil.rs = 0 is out of range; allowed (0, 1]"), "{e}");
    }
}
