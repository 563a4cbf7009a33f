//! The vehicle step loop: settle, drive, couple the CPU vehicle and the soil grid, guards,
//! time-series rows and the summary statistics.
//!
//! Each step: footprints from the vehicle state go up → contact + reduce + commit in one
//! submission → the wrenches come back → the vehicle integrates. Before t = 0 the weight
//! is ramped in over the first half of `sim.settle_s` and held over the second, drive off,
//! with viscous damping of time constant settle_s/10 on every degree of freedom.

use glam::Vec3;

use crate::backend::SoilGrid;
use crate::error::Error;
use crate::grid::InitialSurface;
use crate::resistance::{Resistances, TrackLoad};
use crate::scene::{Scene, VehicleSpec};
use crate::vehicle::Vehicle;
use crate::wrench::Wrench;

/// A finished (or stopped) vehicle run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Column names (SPEC §9).
    pub header: Vec<String>,
    /// One row per output interval.
    pub rows: Vec<Vec<f64>>,
    /// "ok", or why the run stopped.
    pub status: String,
    /// Steps integrated.
    pub steps: u64,
    /// Simulated time reached (from t = 0) [s].
    pub sim_time_s: f64,
    /// The vehicle at the end.
    pub vehicle: Vehicle,
}

/// The time-series header for a vehicle (SPEC §9 plus per-half forces and hinge angles).
pub fn header(v: &VehicleSpec) -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "z_m",
        "vx_mps",
        "yaw_deg",
        "body.pitch_deg",
        "body.roll_deg",
        "body.sinkage_m",
        "R_internal_N",
        "R_water_N",
        "drawbar_N",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for t in &v.tracks {
        for col in [
            "pitch_deg",
            "slip",
            "sinkage_front_m",
            "sinkage_rear_m",
            "normal_N",
            "thrust_N",
            "torque_Nm",
            "R_compaction_N",
            "R_bulldozing_N",
            "normal_front_N",
            "normal_rear_N",
            "thrust_front_N",
            "thrust_rear_N",
            "hinge_deg",
            "R_grid_N",
        ] {
            h.push(format!("{}.{col}", t.name));
        }
    }
    h
}

#[allow(clippy::too_many_arguments)]
fn row(
    veh: &Vehicle,
    est: &Resistances,
    rutted: &[bool],
    surface: &InitialSurface,
    grid: &SoilGrid,
    w: &[Wrench],
    t: f32,
    loads: crate::vehicle::Loads,
) -> Vec<f64> {
    let g = grid.spec();
    let spec = &veh.spec;
    let vx = veh.vel.x as f64;
    let body_sink = surface.height(veh.pos.x, veh.pos.y, g) + spec.cg_height_m - veh.pos.z;
    let mut per_track = Vec::new();
    let mut thrust_sum = 0.0;
    let mut res_sum = 0.0;
    for (k, tr) in spec.tracks.iter().enumerate() {
        let kin = veh.kin(k, t);
        let half = 0.5 * tr.length_m * kin.forward;
        let sink_at = |p: Vec3| (surface.height(p.x, p.y, g) - p.z) as f64;
        let (zf, zr) = (sink_at(kin.center + half), sink_at(kin.center - half));
        let wr = w.get(k).copied().unwrap_or_default();
        let (rc, rb) = est.track(&TrackLoad {
            rutted: rutted[k],
            width_m: tr.width_m as f64,
            length_m: tr.length_m as f64,
            grouser_h_m: tr.grouser_h_m as f64,
            sinkage_front_m: zf,
            sinkage_rear_m: zr,
            slip: kin.slip as f64,
            vx_mps: vx,
            load_n: wr.normal() as f64,
        });
        thrust_sum += wr.thrust() as f64;
        res_sum += rc + rb;
        per_track.extend([
            (kin.pitch as f64).to_degrees(),
            kin.slip as f64,
            zf,
            zr,
            wr.normal() as f64,
            wr.thrust() as f64,
            (wr.thrust() * tr.sprocket_radius_m) as f64,
            rc,
            rb,
            wr.normal_front as f64,
            wr.normal_rear as f64,
            wr.thrust_front as f64,
            wr.thrust_rear as f64,
            (veh.hinges[k].angle as f64).to_degrees(),
            -wr.pressure_along as f64,
        ]);
    }
    let drawbar = thrust_sum - res_sum - loads.internal_n as f64 - loads.water_n as f64;
    let mut r = vec![
        t as f64,
        veh.pos.x as f64,
        veh.pos.y as f64,
        veh.pos.z as f64,
        vx,
        (veh.yaw() as f64).to_degrees(),
        (veh.pitch() as f64).to_degrees(),
        (veh.roll() as f64).to_degrees(),
        body_sink as f64,
        loads.internal_n as f64,
        loads.water_n as f64,
        drawbar,
    ];
    r.extend(per_track);
    r
}

/// Run the scene's vehicle on `grid`. `progress(fraction)` is called now and then.
/// A physical failure (divergence, leaving the terrain) ends the run with a status, not an error.
pub fn run_vehicle(
    grid: &mut SoilGrid,
    scene: &Scene,
    progress: impl FnMut(f64),
) -> Result<RunResult, Error> {
    run_vehicle_with_frames(grid, scene, progress, None, |_, _| Ok(()))
}

/// [`run_vehicle`], calling `frame(grid, t)` every `frame_every_s` of simulated time from
/// t = 0 (for animation frames).
pub fn run_vehicle_with_frames(
    grid: &mut SoilGrid,
    scene: &Scene,
    mut progress: impl FnMut(f64),
    frame_every_s: Option<f32>,
    mut frame: impl FnMut(&mut SoilGrid, f32) -> Result<(), Error>,
) -> Result<RunResult, Error> {
    let spec = scene
        .vehicle
        .clone()
        .ok_or_else(|| Error::Physics("scene has no [vehicle] table".into()))?;
    let surface = scene.initial_surface()?;
    let est = Resistances::new(
        scene,
        spec.v0_mps.unwrap_or(0.5) as f64,
        spec.velocity_coefficient,
    )?;
    let rutted = crate::resistance::rutted_tracks(&spec);
    let g = *grid.spec();
    let mut veh = Vehicle::new(&spec, &surface, &g);
    let dt = scene.sim.dt_s;
    grid.set_dt(dt);
    let settle_steps = (scene.sim.settle_s / dt).round() as i64;
    let run_steps = (scene.sim.duration_s / dt).round() as i64;
    let every = ((scene.output.every_s / dt).round() as i64).max(1);
    let frame_every = frame_every_s.map(|f| ((f / dt).round() as i64).max(1));
    let header = header(&spec);
    let mut rows = Vec::new();
    let mut status = "ok".to_string();
    let (x_end, y_end) = (g.x0 + g.nx as f32 * g.cell_m, g.y0 + g.ny as f32 * g.cell_m);
    let total = (settle_steps + run_steps).max(1);
    let mut steps = 0u64;
    let mut t = 0.0f32;
    for k in -settle_steps..=run_steps {
        t = k as f32 * dt;
        let gravity = if k >= 0 || settle_steps == 0 {
            1.0
        } else {
            let s = (k + settle_steps) as f32 / (0.5 * settle_steps as f32);
            s.min(1.0)
        };
        let fps = veh.footprints(t);
        if let Some(fp) = fps.iter().find(|f| {
            let (x0, x1, y0, y1) = f.bounds(0.0);
            x0 < g.x0 || y0 < g.y0 || x1 > x_end || y1 > y_end
        }) {
            status = format!(
                "stopped at t = {t:.3} s: a track left the terrain (at x = {:.2} m, y = {:.2} m)",
                fp.cx, fp.cy
            );
            break;
        }
        grid.set_footprints(&fps)?;
        let w = grid.step()?;
        let tau = if k < 0 { 0.1 * scene.sim.settle_s } else { 0.0 };
        let loads = veh.step(&w, t, dt, gravity, tau);
        steps += 1;
        if !veh.is_sane() {
            status = format!(
                "diverged at t = {t:.3} s (non-finite or runaway state); try a smaller sim.dt_s"
            );
            break;
        }
        if (k + settle_steps) % every == 0 {
            rows.push(row(&veh, &est, &rutted, &surface, grid, &w, t, loads));
        }
        if let Some(fe) = frame_every {
            if k >= 0 && k % fe == 0 {
                frame(grid, t)?;
            }
        }
        if (k + settle_steps) % 500 == 0 {
            progress((k + settle_steps) as f64 / total as f64);
        }
    }
    progress(1.0);
    Ok(RunResult {
        header,
        rows,
        status,
        steps,
        sim_time_s: t.max(0.0) as f64,
        vehicle: veh,
    })
}

/// mean, min and max of every column over rows with t in [t0, t1].
pub fn window_stats(res: &RunResult, window: [f32; 2]) -> serde_json::Value {
    let sel: Vec<&Vec<f64>> = res
        .rows
        .iter()
        .filter(|r| r[0] >= window[0] as f64 - 1e-9 && r[0] <= window[1] as f64 + 1e-9)
        .collect();
    let mut mean = serde_json::Map::new();
    let mut min = serde_json::Map::new();
    let mut max = serde_json::Map::new();
    for (c, name) in res.header.iter().enumerate() {
        if sel.is_empty() {
            continue;
        }
        let vals = sel.iter().map(|r| r[c]);
        let n = sel.len() as f64;
        mean.insert(
            name.clone(),
            serde_json::json!(vals.clone().sum::<f64>() / n),
        );
        min.insert(
            name.clone(),
            serde_json::json!(vals.clone().fold(f64::INFINITY, f64::min)),
        );
        max.insert(
            name.clone(),
            serde_json::json!(vals.fold(f64::NEG_INFINITY, f64::max)),
        );
    }
    serde_json::json!({ "rows": sel.len(), "mean": mean, "min": min, "max": max })
}
