//! The vehicle's drive and running gear, resolved: `[vehicle.path]` (the route and its
//! driver's gains), `[vehicle.motor]` and `[vehicle.track_system]`, with their defaults.

use super::schema::{MotorSpec, PathSpec, RunModel, TrackSystemSpec};
use super::validate::Check;
use super::{SceneError, Side, VehicleSpec};
use crate::params::{
    defaults, LaneTurn, LanesParams, MotorParams, PathParams, RoadWheel, Route, Suspension,
    TrackSystem,
};

/// `[vehicle.track_system]` resolved (`None` without one, or for a rigid run), a missing
/// key named.
pub(super) fn resolve_track_system(
    v: &VehicleSpec,
    c: &Check,
) -> Result<Option<TrackSystem>, SceneError> {
    v.track_system
        .as_ref()
        .map(track_system)
        .transpose()
        .map_err(|(key, reason)| SceneError::Schema {
            path: c.path.to_path_buf(),
            key,
            reason,
        })
        .map(Option::flatten)
}

/// `[vehicle.path]` with its defaults; the lanes' turn radius checked against their spacing.
pub(super) fn resolve_path(
    p: &PathSpec,
    v: &VehicleSpec,
    c: &Check,
) -> Result<PathParams, SceneError> {
    let schema = |key: &str, reason: String| SceneError::Schema {
        path: c.path.to_path_buf(),
        key: key.into(),
        reason,
    };
    let route = match (&p.waypoints, &p.lanes) {
        (Some(w), None) => Route::Waypoints(w.clone()),
        (None, Some(l)) => {
            let radius = l.turn_radius_m.unwrap_or(0.5 * l.spacing_m);
            // Against the spacing only where both are in their own ranges (scene/validate
            // names a spacing or radius of zero or less on its own).
            let half = 0.5 * l.spacing_m;
            if l.turn == LaneTurn::Arc && half > 0.0 && radius > half * (1.0 + 1e-6) {
                return Err(SceneError::Range {
                    path: c.path.to_path_buf(),
                    key: "vehicle.path.lanes.turn_radius_m".into(),
                    value: radius.to_string(),
                    range: format!(
                        "(0, {half}] m, half of vehicle.path.lanes.spacing_m = {}: an arc turn joins neighbouring lanes",
                        l.spacing_m
                    ),
                });
            }
            Route::Lanes(LanesParams {
                origin_m: l.origin_m,
                heading_deg: l.heading_deg,
                length_m: l.length_m,
                spacing_m: l.spacing_m,
                count: l.count,
                turn: l.turn,
                turn_radius_m: radius,
                side: match l.side.unwrap_or(Side::Left) {
                    Side::Left => 1.0,
                    Side::Right => -1.0,
                },
            })
        }
        _ => {
            return Err(schema(
                "vehicle.path",
                "needs exactly one of waypoints and lanes".into(),
            ))
        }
    };
    let longest = v.tracks.iter().map(|t| t.length_m).fold(0.0f32, f32::max);
    Ok(PathParams {
        route,
        speed_mps: p.speed_mps,
        lookahead_m: p
            .lookahead_m
            .unwrap_or(defaults::LOOKAHEAD_TRACK_LENGTHS * longest),
        accel_mps2: p.accel_mps2.unwrap_or(defaults::PATH_ACCEL_MPS2),
        steer_gain: p.steer_gain.unwrap_or(defaults::STEER_GAIN),
        yaw_rate_gain_per_s: p
            .yaw_rate_gain_per_s
            .unwrap_or(defaults::YAW_RATE_GAIN_PER_S),
        pivot_speed_mps: p
            .pivot_speed_mps
            .unwrap_or(defaults::PIVOT_SPEED_FRACTION * p.speed_mps),
        pivot_above_deg: p.pivot_above_deg.unwrap_or(defaults::PIVOT_ABOVE_DEG),
        end_tolerance_m: p.end_tolerance_m.unwrap_or(defaults::END_TOLERANCE_M),
    })
}

/// A mission whose path takes longer than `sim.duration_s` even on tracks that do not slip
/// ([`crate::path::Driver::least_time_s`]) can only end incomplete: said before the run.
pub(super) fn mission_duration_warning(p: &crate::params::Params) -> Option<String> {
    let v = p.vehicle.as_ref()?;
    let (driver, path) = (crate::path::Driver::of_vehicle(v)?, v.path.as_ref()?);
    let least = driver.least_time_s();
    let turns = driver.path.pivots.len();
    (p.clock.duration_s < least).then(|| {
        format!(
            "sim.duration_s = {} s is shorter than vehicle.path takes without slip, {least:.1} s ({:.1} m at speed_mps = {} m/s{}): the mission will end incomplete",
            p.clock.duration_s,
            driver.path.length(),
            path.speed_mps,
            match turns {
                0 => String::new(),
                1 => ", 1 turn in place".to_string(),
                n => format!(", {n} turns in place"),
            }
        )
    })
}

/// `[vehicle.motor]` with its defaults.
pub(super) fn resolve_motor(m: &MotorSpec, v: &VehicleSpec) -> MotorParams {
    let base = m.base_speed_dps.to_radians();
    let r = v.tracks.first().map(|t| t.sprocket_radius_m).unwrap_or(0.0);
    MotorParams {
        max_torque_nm: m.max_torque_nm,
        base_speed_rad_s: base,
        power_limit_w: m.power_limit_w.unwrap_or(m.max_torque_nm * base),
        inertia_kgm2: m
            .inertia_kgm2
            .unwrap_or(defaults::MOTOR_INERTIA_MASS_FRACTION * v.mass_kg * r * r),
        speed_gain_nms_rad: m
            .speed_gain_nms_rad
            .unwrap_or(m.max_torque_nm / (defaults::MOTOR_FULL_TORQUE_ERROR * base.max(1e-6))),
    }
}

/// `spec` resolved, or `None` for a rigid run; `Err((key, reason))` for a missing key.
fn track_system(spec: &TrackSystemSpec) -> Result<Option<TrackSystem>, (String, String)> {
    let model = spec.model.unwrap_or(if spec.road_wheels_x_m.is_empty() {
        RunModel::Rigid
    } else {
        RunModel::Belt
    });
    if model == RunModel::Rigid {
        return Ok(None);
    }
    let key = |k: &str| format!("vehicle.track_system.{k}");
    let radius = match (spec.road_wheel_radius_m, spec.road_wheels_x_m.is_empty()) {
        (Some(r), _) => r,
        (None, true) => 0.0,
        (None, false) => {
            return Err((
                key("road_wheel_radius_m"),
                "missing; road wheels need a radius [m]".into(),
            ))
        }
    };
    let t0 = spec.initial_tension_n.ok_or_else(|| {
        (
            key("initial_tension_n"),
            "missing; a belt lower run needs its tension at rest [N]".into(),
        )
    })?;
    let mut xs = spec.road_wheels_x_m.clone();
    xs.sort_by(f32::total_cmp);
    Ok(Some(TrackSystem {
        road_wheels: xs
            .iter()
            .map(|&x_m| RoadWheel {
                x_m,
                radius_m: radius,
                drop_m: spec.road_wheel_drop_m,
            })
            .collect(),
        suspension: (spec.suspension_n_m > 0.0).then(|| Suspension {
            k_n_m: spec.suspension_n_m,
            c_ns_m: spec.suspension_damping_ns_m,
            travel_m: spec
                .suspension_travel_m
                .unwrap_or(crate::params::defaults::SUSPENSION_TRAVEL_M),
            preload_n: spec.suspension_preload_n,
        }),
        carrier_rollers_x_m: {
            let mut xs = spec.carrier_rollers_x_m.clone();
            xs.sort_by(f32::total_cmp);
            xs
        },
        initial_tension_n: t0,
        tensioner_n_m: spec.tensioner_n_m,
        stiffness_n: spec
            .stiffness_n
            .unwrap_or(crate::params::defaults::TRACK_STIFFNESS_N),
    }))
}
