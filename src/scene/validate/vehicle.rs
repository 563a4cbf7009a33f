//! The vehicle's range checks: `[vehicle]`, its tracks, drive, path and motor.

use super::{each, Check, WORLD_M};
use crate::scene::schema::*;
use crate::scene::SceneError;

pub(super) fn validate_vehicle(
    c: &Check,
    v: &VehicleSpec,
    vp: &crate::params::VehicleParams,
) -> Result<(), SceneError> {
    c.range("vehicle.mass_kg", v.mass_kg, 0.0, 1.0e8, true)?;
    if let Some(i) = v.inertia_kgm2 {
        for (k, x) in i.iter().enumerate() {
            c.pos(&format!("vehicle.inertia_kgm2[{k}]"), *x)?;
        }
    } else if let Some(b) = v.inertia_box_m {
        for (k, x) in b.iter().enumerate() {
            c.pos(&format!("vehicle.inertia_box_m[{k}]"), *x)?;
        }
    } else {
        c.required("vehicle.inertia_kgm2", None, "(or vehicle.inertia_box_m)")?;
    }
    c.range("vehicle.gravity_mps2", vp.gravity_mps2, 0.0, 100.0, true)?;
    if let Some(w) = v.weight_n {
        c.pos("vehicle.weight_n", w)?;
    }
    c.nonneg("vehicle.buoyancy_volume_m3", v.buoyancy_volume_m3)?;
    c.range(
        "vehicle.water_density_kg_m3",
        v.water_density_kg_m3,
        0.0,
        2000.0,
        false,
    )?;
    c.nonneg("vehicle.frontal_area_m2", v.frontal_area_m2)?;
    c.range("vehicle.drag_cd", v.drag_cd, 0.0, 10.0, false)?;
    c.range("vehicle.ci", vp.ci, 0.0, 0.5, false)?;
    c.range("vehicle.v0_mps", vp.v0_mps, 0.0, 100.0, true)?;
    c.range("vehicle.cg_height_m", v.cg_height_m, -10.0, 50.0, false)?;
    c.range(
        "vehicle (effective weight = mass·g − buoyancy, N)",
        vp.weight_n,
        0.0,
        f32::MAX,
        true,
    )?;
    let n = v.tracks.len() as f32;
    c.range(
        "vehicle.tracks (count)",
        n,
        2.0,
        crate::wrench::MAX_FP as f32,
        false,
    )?;
    let mut names = std::collections::HashSet::new();
    for (k, (t, tp)) in v.tracks.iter().zip(&vp.tracks).enumerate() {
        let key = |f: &str| format!("vehicle.tracks[{k}].{f}");
        let valid = !t.name.is_empty()
            && t.name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
        if !valid || !names.insert(t.name.clone()) {
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: key("name"),
                reason: format!(
                    "{:?} must be unique and made of letters, digits and _",
                    t.name
                ),
            });
        }
        c.range(&key("length_m"), t.length_m, 0.0, 100.0, true)?;
        c.range(&key("width_m"), t.width_m, 0.0, 20.0, true)?;
        c.range(&key("grouser_h_m"), t.grouser_h_m, 0.0, 1.0, false)?;
        c.range(
            &key("sprocket_radius_m"),
            t.sprocket_radius_m,
            0.0,
            5.0,
            true,
        )?;
        c.range(&key("idler_radius_m"), t.idler_radius_m, 0.0, 5.0, true)?;
        c.range(&key("hinge_height_m"), tp.hinge_height_m, 0.0, 10.0, false)?;
        // The vehicle is placed with its CG cg_height_m above the surface: the lower runs
        // start on it only when the hinge sits hinge_height_m above each of them.
        let z = tp.hinge_height_m - v.cg_height_m;
        c.range(
            &format!(
                "{} (must equal hinge_height_m − cg_height_m = {z}, ± 0.001)",
                key("mount_m[2]")
            ),
            t.mount_m[2],
            z - 1e-3,
            z + 1e-3,
            false,
        )?;
        c.range(&key("limit_deg"), tp.limit_deg, 0.0, 89.0, false)?;
        c.range(
            &key("trapezoid_end_m"),
            t.trapezoid_end_m,
            0.0,
            0.5 * t.length_m,
            false,
        )?;
        c.range(
            &key("trapezoid_rise_m"),
            t.trapezoid_rise_m,
            0.0,
            0.5,
            false,
        )?;
        c.nonneg(&key("stop_stiffness_nm_rad"), tp.stop_stiffness_nm_rad)?;
        c.nonneg(&key("stop_damping_nms_rad"), tp.stop_damping_nms_rad)?;
        c.nonneg(&key("hinge_damping_nms_rad"), tp.hinge_damping_nms_rad)?;
        if v.grousers {
            let why = "when vehicle.grousers = true";
            c.range(
                &format!("{} ({why})", key("plate_pitch_m")),
                t.plate_pitch_m,
                0.0,
                10.0,
                true,
            )?;
            c.range(
                &format!("{} ({why})", key("grouser_t_m")),
                t.grouser_t_m,
                0.0,
                t.plate_pitch_m,
                true,
            )?;
            c.range(
                &format!("{} ({why})", key("grouser_h_m")),
                t.grouser_h_m,
                0.0,
                1.0,
                true,
            )?;
        }
        if let Some(i) = t.pitch_inertia_kgm2 {
            c.pos(&key("pitch_inertia_kgm2"), i)?;
        }
    }
    check_path_and_motor(c, v)?;
    let drive = v.drive.as_ref();
    for (side, segs) in [
        ("left", drive.map(|d| &d.left)),
        ("right", drive.and_then(|d| d.right.as_ref())),
    ] {
        let Some(segs) = segs else { continue };
        let mut t_prev = f32::MIN;
        for (k, sg) in segs.iter().enumerate() {
            let key = format!("vehicle.drive.{side}[{k}]");
            c.range(
                &format!("{key}[0] (t0_s)"),
                sg[0],
                t_prev.max(-1.0e6),
                1.0e6,
                false,
            )?;
            c.range(&format!("{key}[1] (t1_s)"), sg[1], sg[0], 1.0e6, true)?;
            c.range(
                &format!("{key}[2] (from_deg_s)"),
                sg[2],
                -1.0e5,
                1.0e5,
                false,
            )?;
            c.range(&format!("{key}[3] (to_deg_s)"), sg[3], -1.0e5, 1.0e5, false)?;
            t_prev = sg[1];
        }
    }
    c.nonneg("vehicle.loads.tow_spring_n_m", v.loads.tow_spring_n_m)?;
    let l = &v.loads;
    each(c, "vehicle.loads.constant_n", &l.constant_n, -1.0e8, 1.0e8)?;
    each(c, "vehicle.loads.tow_n", &l.tow_n, -1.0e8, 1.0e8)?;
    each(c, "vehicle.loads.hitch_m", &l.hitch_m, -50.0, 50.0)?;
    c.range(
        "vehicle.loads.tow_anchor_x_m",
        l.tow_anchor_x_m,
        -WORLD_M,
        WORLD_M,
        false,
    )?;
    each(
        c,
        "vehicle.buoyancy_center_m",
        &v.buoyancy_center_m,
        -50.0,
        50.0,
    )?;
    each(c, "vehicle.current_mps", &v.current_mps, -20.0, 20.0)?;
    c.range(
        "vehicle.start_yaw_deg",
        v.start_yaw_deg,
        -360.0,
        360.0,
        false,
    )?;
    each(c, "vehicle.start_m", &v.start_m, -WORLD_M, WORLD_M)?;
    for (k, t) in v.tracks.iter().enumerate() {
        each(
            c,
            &format!("vehicle.tracks[{k}].mount_m"),
            &t.mount_m[..2],
            -50.0,
            50.0,
        )?;
    }
    if let (Some(ts), Some(tsp)) = (&v.track_system, &vp.track_system) {
        validate_track_system(c, v, ts, tsp)?;
    }
    Ok(())
}

/// `[vehicle.track_system]` of a belt lower run: every road wheel within every track's
/// straight run, no trapezoid beside it, and each value in its range.
fn validate_track_system(
    c: &Check,
    v: &VehicleSpec,
    s: &TrackSystemSpec,
    ts: &crate::params::TrackSystem,
) -> Result<(), SceneError> {
    let key = |f: &str| format!("vehicle.track_system.{f}");
    c.range(
        &key("initial_tension_n"),
        ts.initial_tension_n,
        0.0,
        1.0e15,
        true,
    )?;
    if ts.stiffness_n != 0.0 {
        c.range(
            &format!("{} (or 0: the tension held)", key("stiffness_n")),
            ts.stiffness_n,
            1.0e3,
            1.0e12,
            false,
        )?;
    }
    c.range(&key("tensioner_n_m"), ts.tensioner_n_m, 0.0, 1.0e10, false)?;
    c.range(
        &key("road_wheel_drop_m"),
        s.road_wheel_drop_m,
        -0.5,
        0.5,
        false,
    )?;
    c.range(&key("suspension_n_m"), s.suspension_n_m, 0.0, 1.0e10, false)?;
    c.range(
        &key("suspension_damping_ns_m"),
        s.suspension_damping_ns_m,
        0.0,
        1.0e9,
        false,
    )?;
    c.range(
        &key("suspension_preload_n"),
        s.suspension_preload_n,
        0.0,
        1.0e8,
        false,
    )?;
    if let Some(t) = ts.suspension {
        c.range(&key("suspension_travel_m"), t.travel_m, 0.0, 1.0, true)?;
    }
    c.range(
        &key("road_wheels_x_m (count)"),
        ts.road_wheels.len() as f32,
        0.0,
        32.0,
        false,
    )?;
    let shortest = v.tracks.iter().map(|t| t.length_m).fold(f32::MAX, f32::min);
    // The run's shape stays within a wheel's radius above its line and the wheels' drop
    // below it; both within half the run keep its profile one a run can take.
    for w in &ts.road_wheels {
        c.range(
            &format!(
                "{} (at most half the shortest track's length)",
                key("road_wheel_radius_m")
            ),
            w.radius_m,
            0.0,
            (0.5 * shortest).min(2.0),
            true,
        )?;
    }
    c.range(
        &format!(
            "{} (within half the shortest track's length)",
            key("road_wheel_drop_m")
        ),
        s.road_wheel_drop_m,
        -0.5 * shortest,
        0.5 * shortest,
        false,
    )?;
    // Positions along the run by their index in the scene (the resolved lists are sorted
    // rear first).
    let along = |name: &str, xs: &[f32], open_lo: bool| {
        xs.iter().enumerate().try_for_each(|(k, &x)| {
            c.range(
                &format!(
                    "{} (within the shortest track's straight run, ± length_m/2)",
                    key(&format!("{name}[{k}]"))
                ),
                x,
                -0.5 * shortest,
                0.5 * shortest,
                open_lo,
            )
        })
    };
    along("road_wheels_x_m", &s.road_wheels_x_m, true)?;
    // Neighbouring road wheels' rims may touch, not overlap (the list is sorted rear first).
    for pair in ts.road_wheels.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let gap = b.x_m - a.x_m;
        if gap < a.radius_m + b.radius_m {
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: key("road_wheels_x_m"),
                reason: format!(
                    "road wheels at x = {} and {} m stand {gap} m apart; allowed at least two radii ({} m): their rims would overlap",
                    a.x_m,
                    b.x_m,
                    a.radius_m + b.radius_m
                ),
            });
        }
    }
    c.range(
        &key("carrier_rollers_x_m (count)"),
        s.carrier_rollers_x_m.len() as f32,
        0.0,
        32.0,
        false,
    )?;
    along("carrier_rollers_x_m", &s.carrier_rollers_x_m, false)?;
    for (k, t) in v.tracks.iter().enumerate() {
        if t.trapezoid_end_m > 0.0 {
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: format!("vehicle.tracks[{k}].trapezoid_end_m"),
                reason: "with a belt lower run (vehicle.track_system); the belt's shape comes from its wheels, give one".into(),
            });
        }
    }
    if v.footprint != FootprintMode::Profiled {
        return Err(SceneError::Schema {
            path: c.path.to_path_buf(),
            key: "vehicle.footprint".into(),
            reason: "must be \"profiled\" with a belt lower run (vehicle.track_system)".into(),
        });
    }
    Ok(())
}

/// `[vehicle.path]` and `[vehicle.motor]`: ranges.
fn check_path_and_motor(c: &Check, v: &VehicleSpec) -> Result<(), SceneError> {
    if let Some(p) = &v.path {
        c.range("vehicle.path.speed_mps", p.speed_mps, 0.0, 20.0, true)?;
        if let Some(x) = p.lookahead_m {
            c.range("vehicle.path.lookahead_m", x, 0.0, 1000.0, true)?;
        }
        if let Some(x) = p.accel_mps2 {
            c.range("vehicle.path.accel_mps2", x, 0.0, 100.0, true)?;
        }
        if let Some(x) = p.steer_gain {
            c.range("vehicle.path.steer_gain", x, 0.0, 100.0, true)?;
        }
        if let Some(x) = p.yaw_rate_gain_per_s {
            c.range("vehicle.path.yaw_rate_gain_per_s", x, 0.0, 1000.0, false)?;
        }
        if let Some(x) = p.pivot_speed_mps {
            c.range("vehicle.path.pivot_speed_mps", x, 0.0, 20.0, true)?;
        }
        if let Some(x) = p.pivot_above_deg {
            c.range("vehicle.path.pivot_above_deg", x, 0.0, 180.0, false)?;
        }
        if let Some(x) = p.end_tolerance_m {
            c.range("vehicle.path.end_tolerance_m", x, 0.0, 100.0, true)?;
        }
        if let Some(w) = &p.waypoints {
            if w.len() < 2 || w.len() > 10_000 {
                return Err(SceneError::Schema {
                    path: c.path.to_path_buf(),
                    key: "vehicle.path.waypoints".into(),
                    reason: format!("has {} points; allowed 2 to 10000", w.len()),
                });
            }
            for (k, q) in w.iter().enumerate() {
                each(
                    c,
                    &format!("vehicle.path.waypoints[{k}]"),
                    q,
                    -WORLD_M,
                    WORLD_M,
                )?;
                if k > 0 && (q[0] - w[k - 1][0]).hypot(q[1] - w[k - 1][1]) < 1e-3 {
                    return Err(SceneError::Schema {
                        path: c.path.to_path_buf(),
                        key: format!("vehicle.path.waypoints[{k}]"),
                        reason: "repeats the point before it (closer than 1 mm)".into(),
                    });
                }
            }
        }
        if let Some(l) = &p.lanes {
            each(
                c,
                "vehicle.path.lanes.origin_m",
                &l.origin_m,
                -WORLD_M,
                WORLD_M,
            )?;
            c.range(
                "vehicle.path.lanes.heading_deg",
                l.heading_deg,
                -360.0,
                360.0,
                false,
            )?;
            c.range(
                "vehicle.path.lanes.length_m",
                l.length_m,
                0.0,
                WORLD_M,
                true,
            )?;
            c.range(
                "vehicle.path.lanes.spacing_m",
                l.spacing_m,
                0.0,
                1000.0,
                true,
            )?;
            c.range(
                "vehicle.path.lanes.count",
                l.count as f32,
                1.0,
                1000.0,
                false,
            )?;
            if let Some(r) = l.turn_radius_m {
                c.range("vehicle.path.lanes.turn_radius_m", r, 0.0, 500.0, true)?;
            }
        }
    }
    if let Some(m) = &v.motor {
        c.range(
            "vehicle.motor.max_torque_nm",
            m.max_torque_nm,
            0.0,
            1.0e9,
            true,
        )?;
        c.range(
            "vehicle.motor.base_speed_dps",
            m.base_speed_dps,
            0.0,
            1.0e5,
            true,
        )?;
        if let Some(x) = m.power_limit_w {
            c.range("vehicle.motor.power_limit_w", x, 0.0, 1.0e12, true)?;
        }
        if let Some(x) = m.inertia_kgm2 {
            c.range("vehicle.motor.inertia_kgm2", x, 0.0, 1.0e9, true)?;
        }
        if let Some(x) = m.speed_gain_nms_rad {
            c.range("vehicle.motor.speed_gain_nms_rad", x, 0.0, 1.0e12, true)?;
        }
    }
    Ok(())
}
