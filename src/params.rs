//! `Params`: a scene resolved once — the types every body, output and test reads, and every
//! default, written here once with its unit ([`defaults`]). The resolution itself
//! (`Params::load`, `Params::from_scene`: defaults filled, required keys checked, the
//! heightmap read once, every value range-checked with its key path) lives beside the
//! schema in `scene/resolve.rs`; nothing reads the raw [`crate::scene::Scene`] after it.

use std::path::PathBuf;

use serde::Deserialize;

use crate::grid::{GridSpec, InitialSurface};
pub use crate::soil::resistance::EstimatorSoil;
use crate::soil::SoilGpu;

/// Every default of a scene key that is not zero, false or empty, with its unit.
pub mod defaults {
    /// `vehicle.track_system.suspension_travel_m`: upward travel of a sprung road wheel [m].
    pub const SUSPENSION_TRAVEL_M: f32 = 0.05;
    /// `vehicle.track_system.stiffness_n`: a track's longitudinal stiffness EA [N] (a steel
    /// link track).
    pub const TRACK_STIFFNESS_N: f32 = 1.0e8;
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
    /// `soil.repose_deg`: repose angle of loose, deposited soil [deg] (dry sand 30–35°).
    pub const REPOSE_DEG: f32 = 35.0;
    /// `soil.flow_band_m`: width of a footprint's deposit band [cells of terrain.cell_m].
    pub const FLOW_BAND_CELLS: f32 = 3.0;
    /// `soil.flow_iterations`: repose relaxation sweeps per step.
    pub const FLOW_ITERATIONS: u32 = 4;
    /// Most relaxation sweeps over the tiles whose loose soil still moves when a run with
    /// soil flow ends (`SoilGrid::relax_all`).
    pub const FINAL_RELAX_ITERATIONS: u32 = 1000;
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
    /// `vehicle.ci`: internal resistance coefficient of the constant model [-] (docs/physics.md, "Resistance estimators": 3–8 %).
    pub const CI: f32 = 0.05;
    /// `vehicle.v0_mps`: Xia's reference speed V0 [m/s].
    pub const V0_MPS: f32 = 0.5;
    /// `vehicle.tracks[].limit_deg`: ± pitch limit of a rotatable track [deg] (docs/physics.md, "Reference cases and their inputs").
    pub const LIMIT_DEG: f32 = 15.0;
    /// `vehicle.tracks[].stop_stiffness_nm_rad` [N·m/rad].
    pub const STOP_STIFFNESS_NM_RAD: f32 = 1.0e6;
    /// `vehicle.tracks[].stop_damping_nms_rad` [N·m·s/rad].
    pub const STOP_DAMPING_NMS_RAD: f32 = 2.0e4;
    /// `vehicle.tracks[].hinge_damping_nms_rad` [N·m·s/rad].
    pub const HINGE_DAMPING_NMS_RAD: f32 = 5.0e3;
    /// `vehicle.path.lookahead_m`: pure-pursuit lookahead [longest track lengths].
    pub const LOOKAHEAD_TRACK_LENGTHS: f32 = 1.0;
    /// `vehicle.path.accel_mps2`: rate limit of the commanded speed [m/s²].
    pub const PATH_ACCEL_MPS2: f32 = 0.1;
    /// `vehicle.path.steer_gain` [-].
    pub const STEER_GAIN: f32 = 1.0;
    /// `vehicle.path.yaw_rate_gain_per_s`: integral gain of the driver's yaw-rate loop [1/s].
    pub const YAW_RATE_GAIN_PER_S: f32 = 2.0;
    /// `vehicle.path.pivot_speed_mps`: belt speed of a turn in place [fraction of speed_mps].
    pub const PIVOT_SPEED_FRACTION: f32 = 0.5;
    /// `vehicle.path.pivot_above_deg`: corners sharper than this are turned in place [deg].
    pub const PIVOT_ABOVE_DEG: f32 = 60.0;
    /// `vehicle.path.end_tolerance_m`: the path is done this close to its end [m].
    pub const END_TOLERANCE_M: f32 = 0.05;
    /// `vehicle.motor.inertia_kgm2`: a side's drive train and belts at the sprocket, as
    /// this fraction of the vehicle's mass at the sprocket radius, the drive train reflected
    /// through its gearbox (chosen) [-].
    pub const MOTOR_INERTIA_MASS_FRACTION: f32 = 0.5;
    /// `vehicle.motor.speed_gain_nms_rad`: full torque at this fraction of the base speed
    /// as speed error [-].
    pub const MOTOR_FULL_TORQUE_ERROR: f32 = 0.02;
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
    /// How a vehicle run begins (`sim.start`, default settled).
    pub start: Start,
    /// Interval between time-series rows [s] (`output.every_s`).
    pub output_every_s: f32,
}

/// Whole steps of `dt_s` [s] in `seconds` [s], to the nearest step: the one place seconds
/// become steps (settle, run, output rows, frames, animation).
pub fn steps_in(seconds: f32, dt_s: f32) -> i64 {
    (seconds / dt_s).round() as i64
}

impl Params {
    /// The scene's `[soil]`: the first entry of [`Params::soils`], its one holder.
    pub fn soil(&self) -> &SoilGpu {
        &self.soils[0]
    }

    /// The kernels' table of the scene's soils (unused entries repeat `[soil]`).
    pub fn soil_table(&self) -> crate::soil::SoilTable {
        let mut t = crate::soil::single_soil(*self.soil());
        for (k, s) in self.soils.iter().enumerate().take(t.len()) {
            t[k] = *s;
        }
        t
    }
}

/// One track, resolved (`[[vehicle.tracks]]`; see [`crate::scene::TrackSpec`] for the keys).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackParams {
    /// Name used in the time-series columns.
    pub name: String,
    /// Hinge point relative to the CG, body frame [m].
    pub mount_m: [f32; 3],
    /// Height of the hinge above the lower run [m].
    pub hinge_height_m: f32,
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

/// The vehicle, resolved (`[vehicle]`; see [`crate::scene::VehicleSpec`] for the keys).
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
    /// The path its driver follows (`[vehicle.path]`), instead of the schedules.
    pub path: Option<PathParams>,
    /// The motor on each side (`[vehicle.motor]`): the sprockets turn under torque, not at
    /// the commanded speed.
    pub motor: Option<MotorParams>,
    /// The tracks' running gear (`[vehicle.track_system]`): `None` for rigid lower runs.
    pub track_system: Option<TrackSystem>,
}

impl VehicleParams {
    /// Distance between the left and the right tracks' centre lines [m] (the mean mount y
    /// of each side's tracks).
    pub fn gauge_m(&self) -> f32 {
        let mean = |side: Side| {
            let ys: Vec<f32> = self
                .tracks
                .iter()
                .filter(|t| t.side == side)
                .map(|t| t.mount_m[1])
                .collect();
            ys.iter().sum::<f32>() / ys.len().max(1) as f32
        };
        (mean(Side::Left) - mean(Side::Right)).abs()
    }
}

/// `[vehicle.path]`, resolved: what the path-following driver needs (docs/guide.md,
/// "Missions").
#[derive(Clone, Debug, PartialEq)]
pub struct PathParams {
    /// The path's corner points [m], in order, or the lanes they were generated from.
    pub route: Route,
    /// Target ground speed [m/s].
    pub speed_mps: f32,
    /// Pure-pursuit lookahead distance [m].
    pub lookahead_m: f32,
    /// Limit of the commanded speed's rate of change [m/s²].
    pub accel_mps2: f32,
    /// Steering gain: the side-speed difference is gain × the pure-pursuit curvature ×
    /// half the track gauge × speed [-].
    pub steer_gain: f32,
    /// Gain of the yaw-rate loop's integral [1/s].
    pub yaw_rate_gain_per_s: f32,
    /// Belt speed of a turn in place [m/s].
    pub pivot_speed_mps: f32,
    /// A corner of the waypoints sharper than this is turned in place [deg].
    pub pivot_above_deg: f32,
    /// Progress from the end at which the path is done [m].
    pub end_tolerance_m: f32,
}

/// Where a path goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Route {
    /// Straight segments between waypoints [m].
    Waypoints(Vec<[f32; 2]>),
    /// Parallel lanes joined by headland turns.
    Lanes(LanesParams),
}

/// `[vehicle.path.lanes]`, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct LanesParams {
    /// Start of the first lane [m].
    pub origin_m: [f32; 2],
    /// Direction of the first lane [deg from +x].
    pub heading_deg: f32,
    /// Lane length [m].
    pub length_m: f32,
    /// Distance between neighbouring lanes' centre lines [m].
    pub spacing_m: f32,
    /// Number of lanes.
    pub count: u32,
    /// Headland turn.
    pub turn: LaneTurn,
    /// Radius of an arc turn [m] (≤ spacing/2; a straight joins the two arcs).
    pub turn_radius_m: f32,
    /// +1: each lane lies to the left of the one before, −1: to the right.
    pub side: f32,
}

/// `vehicle.path.lanes.turn`: how a lane's end joins the next lane's start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LaneTurn {
    /// Two quarter circles of `turn_radius_m` and the straight between them.
    #[default]
    Arc,
    /// Stop, turn on the spot by 90°, cross to the next lane, turn again.
    InPlace,
}

/// `[vehicle.motor]`, resolved: one motor per side, at the sprocket (docs/physics.md,
/// "Motors").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorParams {
    /// Torque available up to the base speed [N·m].
    pub max_torque_nm: f32,
    /// Sprocket speed from which the motor is power-limited [rad/s].
    pub base_speed_rad_s: f32,
    /// Power limit [W] (max_torque × base speed unless given lower or higher).
    pub power_limit_w: f32,
    /// Rotating inertia of a side's drive train and belts, at the sprocket [kg·m²].
    pub inertia_kgm2: f32,
    /// Speed-loop gain: torque per sprocket speed error [N·m·s/rad].
    pub speed_gain_nms_rad: f32,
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
    /// The vehicle track the rig was built from (a scene without `[rig]`), or `None` for
    /// the scene's `[rig]`.
    pub from_track: Option<String>,
    /// A belt lower run, from the vehicle's `[vehicle.track_system]`: its running gear and
    /// the track's link pitch [m] (`None`: the rigid run).
    pub belt: Option<(TrackSystem, f32)>,
}

impl RigParams {
    /// What `rutgrid drawbar` says of a rig built from a vehicle's track (`None` for a
    /// scene's own `[rig]`).
    pub fn from_track_line(&self) -> Option<String> {
        self.from_track.as_ref().map(|name| {
            format!(
                "rig: track {name} of the vehicle: {} × {} m, load {:.0} N, grousers {} m, leading end radius {} m, belt {:.3} m/s",
                self.length_m, self.width_m, self.load_n, self.grouser_h_m, self.wheel_radius_m, self.belt_speed_mps
            )
        })
    }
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
    /// Every soil of the scene: `[soil]` first (never empty: [`Params::soil`] is its first
    /// entry), then `[[soils]]` (docs/guide.md, "Soils that vary").
    pub soils: Vec<SoilGpu>,
    /// Which soil each cell starts with (with `[[soils]]`).
    pub soil_map: Option<crate::grid::soil_map::SoilMap>,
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
    /// Where it came from: the overrides, the soil preset, the resolved scene text.
    pub provenance: Provenance,
    /// What the scene sets that runs but looks wrong (an angle under 1°, a nearly rigid
    /// preset soil; docs/guide.md, "Units caught before the run"), one line each: the CLI
    /// prints them as `warning:` lines and every summary.json lists them as `notes`.
    pub warnings: Vec<String>,
}

/// How a resolved scene was made (summary.json's `provenance`, `scene.resolved.toml`).
#[derive(Clone, Debug, Default)]
pub struct Provenance {
    /// The `--set` overrides and `~KEY` unsets, in the order applied.
    pub overrides: Vec<String>,
    /// `soil.preset`, when the scene names one.
    pub soil_preset: Option<String>,
    /// The scene after presets and overrides, as TOML that `rutgrid run` reads from any
    /// folder ([`crate::scene::Scene::resolved`]).
    pub resolved_toml: String,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use std::path::Path;

    fn xia(sets: &[&str]) -> Result<Params, Error> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_four_track.toml");
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Params::load(&path, &sets)
    }

    #[test]
    fn defaults_fill_what_the_scene_leaves_out() {
        let p = xia(&[]).unwrap();
        let v = p.vehicle.as_ref().unwrap();
        assert_eq!(p.soil().rs, 0.1);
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
        assert_eq!((p.clock.dt_s, p.soil().rs), (0.004, 0.2));
        let e = xia(&["soil.rs=0"]).unwrap_err().to_string();
        assert!(
            e.contains("soil.rs = 0 is out of range; allowed (0, 1]"),
            "{e}"
        );
    }
}

// The scene's kinds that the resolved parameters carry as they are (the schema in
// `scene/schema.rs` reads them from TOML).

/// One RecurDyn-style STEP segment [t0_s, t1_s, from_deg_s, to_deg_s]: the sprocket speed
/// goes from `from` to `to` by h0 + (h1 − h0)·Δ²·(3 − 2Δ), Δ = (t − t0)/(t1 − t0).
pub type StepSegment = [f32; 4];

/// `vehicle.footprint`: how track bottoms press the soil (docs/physics.md, "The vehicle").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FootprintMode {
    /// The real bottom profile: lower run plus sprocket and idler arcs.
    #[default]
    Profiled,
    /// Flat rectangles of the nominal contact length with vertical ends (Bekker's assumption).
    Flat,
}

/// Which end of a track carries the sprocket.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SprocketEnd {
    /// Rear-sprocket drive.
    #[default]
    Rear,
    /// Front-sprocket drive.
    Front,
}

/// How a track frame is joined to the chassis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HingeKind {
    /// Revolute pitch hinge through the track centre, with soft angle stops.
    #[default]
    Rotatable,
    /// Rigidly attached.
    Fixed,
}

/// Which drive schedule a track follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// `vehicle.drive.left`.
    Left,
    /// `vehicle.drive.right`.
    Right,
}

/// How a vehicle run begins (`sim.start`; docs/physics.md, "The vehicle").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// Gravity ramped in over `sim.settle_s` with the drive off, then driven from t = 0
    /// (the default).
    #[default]
    Settled,
    /// The tracks placed with their grouser tips on the surface and driven from t = 0 under
    /// full gravity, with no settling (`sim.settle_s` must be 0): Xia 2023's start.
    Touching,
}

/// Internal-resistance model (docs/physics.md, "Resistance estimators").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InternalResistance {
    /// Rin = Ci·W.
    #[default]
    Constant,
    /// Rin = (8 − 2.94·e^(−(Vx/V0 − 1)))/100·W, capped at 8 % of W.
    Velocity,
}

/// `[vehicle.loads]`: external loads on the chassis.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadsSpec {
    /// Constant force at the CG, world frame [N] (cable, umbilical) (default 0).
    #[serde(default)]
    pub constant_n: [f32; 3],
    /// Hitch point relative to the CG, body frame [m] (default [0, 0, 0]).
    #[serde(default)]
    pub hitch_m: [f32; 3],
    /// Constant tow force at the hitch, world frame [N] (default 0).
    #[serde(default)]
    pub tow_n: [f32; 3],
    /// Tow spring stiffness along x between the hitch and `tow_anchor_x_m` [N/m] (default 0: none).
    #[serde(default)]
    pub tow_spring_n_m: f32,
    /// World x of the tow spring's anchor [m].
    #[serde(default)]
    pub tow_anchor_x_m: f32,
}

/// One road wheel, resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadWheel {
    /// Along the track from its centre, forward positive [m].
    pub x_m: f32,
    /// Radius [m].
    pub radius_m: f32,
    /// Lowest point below the sprocket's and idler's bottoms at rest [m].
    pub drop_m: f32,
}

/// A sprung road wheel's suspension (the same for every wheel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Suspension {
    /// Spring [N/m].
    pub k_n_m: f32,
    /// Damper [N·s/m].
    pub c_ns_m: f32,
    /// Upward travel [m].
    pub travel_m: f32,
    /// Spring preload at rest [N].
    pub preload_n: f32,
}

/// `[vehicle.track_system]`, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackSystem {
    /// The road wheels, rear first.
    pub road_wheels: Vec<RoadWheel>,
    /// Their suspension (`None`: on the frame).
    pub suspension: Option<Suspension>,
    /// Carrier rollers along the track from its centre [m], rear first.
    pub carrier_rollers_x_m: Vec<f32>,
    /// Tension at rest [N].
    pub initial_tension_n: f32,
    /// Tensioner spring [N/m] (0: fixed idler).
    pub tensioner_n_m: f32,
    /// Longitudinal stiffness EA [N].
    pub stiffness_n: f32,
}
