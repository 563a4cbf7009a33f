//! The vehicle's tables as written: `[vehicle]`, its tracks, drive, path, lanes and motor.

use serde::Deserialize;

use super::*;

/// `[vehicle]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Footprint mode (default "profiled").
    #[serde(default)]
    pub footprint: FootprintMode,
    /// Discrete plates: grousers (each track's `grouser_h_m`, `grouser_t_m`, at
    /// `plate_pitch_m`) stand proud of the lower run and move with the belt, pressing grouser
    /// marks into the rut (default false: smooth belt).
    #[serde(default)]
    pub grousers: bool,
    /// Total mass (chassis + tracks) [kg].
    pub mass_kg: f32,
    /// Principal inertia [Ixx, Iyy, Izz] [kg·m²] (default: from `inertia_box_m`).
    #[serde(default)]
    pub inertia_kgm2: Option<[f32; 3]>,
    /// Box [x, y, z] [m] whose uniform-density inertia is used when `inertia_kgm2` is absent.
    #[serde(default)]
    pub inertia_box_m: Option<[f32; 3]>,
    /// Gravity [m/s²] (default 9.81).
    #[serde(default)]
    pub gravity_mps2: Option<f32>,
    /// Effective (underwater) weight [N]; overrides mass·g − buoyancy when given.
    #[serde(default)]
    pub weight_n: Option<f32>,
    /// Buoyancy volume [m³] (default 0).
    #[serde(default)]
    pub buoyancy_volume_m3: f32,
    /// Centre of buoyancy relative to the CG, body frame [m] (default [0, 0, 0]).
    #[serde(default)]
    pub buoyancy_center_m: [f32; 3],
    /// Water density [kg/m³] for buoyancy and drag (default 0: in air, no water drag).
    #[serde(default)]
    pub water_density_kg_m3: f32,
    /// Frontal area for water drag [m²] (default 0).
    #[serde(default)]
    pub frontal_area_m2: f32,
    /// Drag coefficient Cd (default 0).
    #[serde(default)]
    pub drag_cd: f32,
    /// Water current [vx, vy] [m/s] (default none).
    #[serde(default)]
    pub current_mps: [f32; 2],
    /// Internal resistance model (default "constant").
    #[serde(default)]
    pub internal_resistance: InternalResistance,
    /// Ci for the constant model [-] (default 0.05).
    #[serde(default)]
    pub ci: Option<f32>,
    /// V0 [m/s] for the velocity coefficient and the velocity-dependent internal resistance (default 0.5).
    #[serde(default)]
    pub v0_mps: Option<f32>,
    /// Apply Xia's velocity coefficient CsV to the bulldozing and compaction estimators (default false).
    #[serde(default)]
    pub velocity_coefficient: bool,
    /// CG height above the tracks' lower runs with all tracks level [m].
    pub cg_height_m: f32,
    /// Initial CG position [x, y] [m] (default [0, 0]).
    #[serde(default)]
    pub start_m: [f32; 2],
    /// Initial heading [deg] (default 0: +x).
    #[serde(default)]
    pub start_yaw_deg: f32,
    /// The tracks (2 or more, at most 8).
    pub tracks: Vec<TrackSpec>,
    /// Sprocket schedules (required unless `path` is given; not with it).
    #[serde(default)]
    pub drive: Option<DriveSpec>,
    /// A path to follow, steered by skid steering (docs/guide.md, "Missions").
    #[serde(default)]
    pub path: Option<PathSpec>,
    /// A motor per side: the sprockets turn under torque (docs/physics.md, "Motors").
    #[serde(default)]
    pub motor: Option<MotorSpec>,
    /// The running gear every track shares: road wheels, belt tension, suspension
    /// (docs/physics.md, "Track systems"; default none: rigid lower runs).
    #[serde(default)]
    pub track_system: Option<TrackSystemSpec>,
    /// External loads.
    #[serde(default)]
    pub loads: LoadsSpec,
}

/// `[[vehicle.tracks]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Name used in the time-series columns (e.g. "front_left").
    pub name: String,
    /// Hinge point relative to the CG, body frame [m]: halfway along the track,
    /// `hinge_height_m` above the lower run (so mount_m[2] = hinge_height_m − cg_height_m).
    pub mount_m: [f32; 3],
    /// Height of the pitch hinge above the lower run [m] (default: the wheel centres' mean
    /// height, (sprocket_radius_m + idler_radius_m)/2). The moment of thrust and resistance at
    /// the ground about it pitches a rotatable track.
    #[serde(default)]
    pub hinge_height_m: Option<f32>,
    /// Contact length of the lower run L [m].
    pub length_m: f32,
    /// Width b [m].
    pub width_m: f32,
    /// Grouser height h_g [m] (default 0).
    #[serde(default)]
    pub grouser_h_m: f32,
    /// Grouser thickness [m] (informational; default 0).
    #[serde(default)]
    pub grouser_t_m: f32,
    /// Sprocket pitch radius [m].
    pub sprocket_radius_m: f32,
    /// Idler radius [m].
    pub idler_radius_m: f32,
    /// Trapezoid lower run: length of each raised end [m] (default 0: straight run).
    #[serde(default)]
    pub trapezoid_end_m: f32,
    /// Trapezoid lower run: rise at the ends [m] (default 0).
    #[serde(default)]
    pub trapezoid_rise_m: f32,
    /// Sprocket end (default "rear").
    #[serde(default)]
    pub sprocket: SprocketEnd,
    /// Plate length (pitch) [m] (informational; default 0).
    #[serde(default)]
    pub plate_pitch_m: f32,
    /// Plate count (informational; default 0).
    #[serde(default)]
    pub plate_count: u32,
    /// Hinge (default "rotatable").
    #[serde(default)]
    pub hinge: HingeKind,
    /// Pitch limit of a rotatable track, ± [deg] (default 15).
    #[serde(default)]
    pub limit_deg: Option<f32>,
    /// Stiffness of the soft stops beyond the limit [N·m/rad] (default 1e6).
    #[serde(default)]
    pub stop_stiffness_nm_rad: Option<f32>,
    /// Damping of the soft stops [N·m·s/rad] (default 2e4).
    #[serde(default)]
    pub stop_damping_nms_rad: Option<f32>,
    /// Hinge damping everywhere [N·m·s/rad] (default 5e3).
    #[serde(default)]
    pub hinge_damping_nms_rad: Option<f32>,
    /// Pitch inertia of the track frame about its hinge [kg·m²] (default: 1/12 of the
    /// track's share of the mass times (L + r_s + r_i)²).
    #[serde(default)]
    pub pitch_inertia_kgm2: Option<f32>,
    /// Shear over b + 2·h_g (grouser side faces) (default false).
    #[serde(default)]
    pub side_shear: bool,
    /// Drive schedule (default: "left" for mount y > 0, else "right").
    #[serde(default)]
    pub side: Option<Side>,
}

/// `[vehicle.drive]`: sprocket angular-velocity schedules per side.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    /// Left-side schedule: STEP segments in time order.
    pub left: Vec<StepSegment>,
    /// Right-side schedule (default: same as left).
    #[serde(default)]
    pub right: Option<Vec<StepSegment>>,
}

/// `[vehicle.path]`: the path a pure-pursuit driver follows by skid steering.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Corner points [[x, y], …] [m] (2 to 10 000), or `lanes`.
    #[serde(default)]
    pub waypoints: Option<Vec<[f32; 2]>>,
    /// Parallel lanes with headland turns, instead of waypoints.
    #[serde(default)]
    pub lanes: Option<LanesSpec>,
    /// Target ground speed [m/s].
    pub speed_mps: f32,
    /// Pure-pursuit lookahead distance [m] (default: the longest track's length).
    #[serde(default)]
    pub lookahead_m: Option<f32>,
    /// Rate limit of the commanded speed, speeding up and slowing down [m/s²] (default 0.1).
    #[serde(default)]
    pub accel_mps2: Option<f32>,
    /// Steering gain on the pure-pursuit side-speed difference [-] (default 1).
    #[serde(default)]
    pub steer_gain: Option<f32>,
    /// Integral gain of the yaw-rate loop [1/s] (default 2).
    #[serde(default)]
    pub yaw_rate_gain_per_s: Option<f32>,
    /// Belt speed of a turn in place [m/s] (default half of speed_mps).
    #[serde(default)]
    pub pivot_speed_mps: Option<f32>,
    /// Waypoint corners sharper than this are turned in place [deg] (default 60).
    #[serde(default)]
    pub pivot_above_deg: Option<f32>,
    /// The path is done when the driver's progress is this close to its end [m] (default 0.05).
    #[serde(default)]
    pub end_tolerance_m: Option<f32>,
}

/// `[vehicle.path.lanes]`: `count` lanes of `length_m`, `spacing_m` apart.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LanesSpec {
    /// Start of the first lane [x, y] [m].
    pub origin_m: [f32; 2],
    /// Direction of the first lane [deg from +x] (default 0).
    #[serde(default)]
    pub heading_deg: f32,
    /// Lane length [m].
    pub length_m: f32,
    /// Distance between neighbouring lanes' centre lines [m].
    pub spacing_m: f32,
    /// Number of lanes (1 to 1000).
    pub count: u32,
    /// Headland turn: "arc" (default) or "in_place".
    #[serde(default)]
    pub turn: crate::params::LaneTurn,
    /// Radius of an arc turn [m] (default spacing_m/2; at most spacing_m/2).
    #[serde(default)]
    pub turn_radius_m: Option<f32>,
    /// Which side of the first lane the next one lies: "left" (default) or "right".
    #[serde(default)]
    pub side: Option<Side>,
}

/// `[vehicle.motor]`: the same motor on each side, at the sprocket.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// Torque up to the base speed [N·m].
    pub max_torque_nm: f32,
    /// Sprocket speed from which the power limit holds [deg/s].
    pub base_speed_dps: f32,
    /// Power limit [W] (default max_torque_nm × base speed).
    #[serde(default)]
    pub power_limit_w: Option<f32>,
    /// A side's drive train and belts at the sprocket [kg·m²] (default 0.5 × mass × the
    /// first track's sprocket radius²).
    #[serde(default)]
    pub inertia_kgm2: Option<f32>,
    /// Speed-loop gain [N·m·s/rad] (default: full torque at 2 % of the base speed as error).
    #[serde(default)]
    pub speed_gain_nms_rad: Option<f32>,
}

/// How a track's lower run is modelled (`track_system.model`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunModel {
    /// A rigid hull: flat (or trapezoid) bottom, rounded ends (the default).
    #[default]
    Rigid,
    /// A belt under tension between sprocket, idler and road wheels.
    Belt,
}

/// `[vehicle.track_system]`: the running gear every track of the vehicle shares.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSystemSpec {
    /// "belt" or "rigid" (default "belt" when road wheels are given, else "rigid").
    #[serde(default)]
    pub model: Option<RunModel>,
    /// Road wheel positions along the track from its centre, forward positive [m]
    /// (default none).
    #[serde(default)]
    pub road_wheels_x_m: Vec<f32>,
    /// Road wheel radius [m] (required with road wheels).
    #[serde(default)]
    pub road_wheel_radius_m: Option<f32>,
    /// How far the road wheels' lowest points stand below the line of the sprocket's and
    /// idler's bottoms [m] (default 0: in line).
    #[serde(default)]
    pub road_wheel_drop_m: f32,
    /// Suspension spring per road wheel [N/m] (default 0: the wheels are on the frame).
    #[serde(default)]
    pub suspension_n_m: f32,
    /// Suspension damper per road wheel [N·s/m] (default 0).
    #[serde(default)]
    pub suspension_damping_ns_m: f32,
    /// Upward travel of a sprung road wheel from its rest position [m] (default 0.05).
    #[serde(default)]
    pub suspension_travel_m: Option<f32>,
    /// Preload of a sprung road wheel's spring at rest [N] (default 0).
    #[serde(default)]
    pub suspension_preload_n: f32,
    /// Carrier roller positions along the track from its centre [m] (they hold the top
    /// run: no part in the contact; drawn in `belts.vtp`; default none).
    #[serde(default)]
    pub carrier_rollers_x_m: Vec<f32>,
    /// Tension of the belt at rest [N] (required for "belt").
    #[serde(default)]
    pub initial_tension_n: Option<f32>,
    /// Tensioner spring on the idler [N/m] (default 0: the idler is fixed).
    #[serde(default)]
    pub tensioner_n_m: f32,
    /// The track's longitudinal stiffness EA [N] (default 1e8: a steel link track; 0: the
    /// tension held at `initial_tension_n`, as a source that assumes it constant).
    #[serde(default)]
    pub stiffness_n: Option<f32>,
}
