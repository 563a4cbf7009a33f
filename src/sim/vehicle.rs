//! The vehicle as a driven body: settle, drive, couple the CPU vehicle and the soil grid,
//! guards, and one time-series row per output interval.
//!
//! Each step: footprints from the vehicle state go up → contact + reduce + commit in one
//! submission → the wrenches come back → the vehicle integrates. Before t = 0 the weight
//! is ramped in over the first half of `sim.settle_s` and held over the second, drive off,
//! with viscous damping of time constant settle_s/10 on every degree of freedom.

use glam::Vec3;

use super::{Clock, Driven};
use crate::error::Error;
use crate::grid::{GridSpec, InitialSurface};
use crate::params::steps_in;
use crate::params::{Params, VehicleParams};
use crate::path::{Driver, Pose};
use crate::soil::resistance::{Resistances, Rut, TrackLoad};
use crate::terrain::{BodyId, Terrain};
use crate::vehicle::Vehicle;
use crate::wrench::Wrench;

mod mission;
mod settle;
mod stall;
use mission::mission_row;
pub use mission::{mission_header, MissionEnd, MISSION_STALLED};
use settle::SettleWatch;
use stall::StallWindow;
pub use stall::{STALLED, STALL_RAMP, STALL_SLIP, STALL_SPEED_MPS, STALL_WINDOW_S, STALL_YAW_DPS};

/// The time-series header for a vehicle (docs/guide.md plus per-half forces and hinge angles).
/// `t_s` is the step's exact decimal time (step index × `sim.dt_s`). `vx_mps`/`vy_mps` are
/// the CG's velocity in the world frame, `u_mps`/`v_mps` the same velocity in the body
/// frame (forward along the chassis, v > 0 to its left). `drawbar_pull_N` is the pull:
/// Σ thrust − Σ R_grid − loads (the tow a steady vehicle holds; `R_grid_N` includes the
/// passive face force `R_passive_N`); `drawbar_pull_estimate_N` the classical estimator form
/// Σ thrust − Σ (compaction + bulldozing) − loads, a diagnostic. `drawbar_power_W` =
/// drawbar_pull_N × vx, `input_power_W` = Σ sprocket torque × ω (`<track>.power_W`),
/// `tractive_efficiency` = their ratio (0 with no input power).
/// `tow_N` the tow's pull against +x (the constant tow and the tow spring, > 0 holding the
/// vehicle back). `motion_resistance_coefficient` = Σ R_grid / W, the soil's motion resistance over the
/// weight with no internal term (Rahman's), `motion_resistance_coefficient_estimate` the
/// same of the estimators, Σ (compaction + bulldozing) / W. Turning: `yaw_rate_dps`,
/// `turn_radius_m` (the CG path's radius, 0 while not turning), `sideslip_deg` (velocity
/// angle from the heading, > 0 to the left) and per side the sums `inner.*`/`outer.*` of
/// normal load, thrust, sprocket torque and power (inner: toward the turn's centre).
/// With `segments` (`soil.estimator_segments`), per track the estimators' resistance
/// (compaction + bulldozing) of each of Rahman's segments, `R_idler_N`, `R_straight_N` and
/// `R_sprocket_N` (front wheel, straight part, rear wheel), summing to the track's.
pub fn header(v: &VehicleParams, segments: bool) -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "z_m",
        "vx_mps",
        "vy_mps",
        "u_mps",
        "v_mps",
        "yaw_deg",
        "body.pitch_deg",
        "body.roll_deg",
        "body.sinkage_m",
        "R_internal_N",
        "R_water_N",
        "tow_N",
        "drawbar_pull_estimate_N",
        "drawbar_pull_N",
        "drawbar_power_W",
        "input_power_W",
        "tractive_efficiency",
        "motion_resistance_coefficient",
        "motion_resistance_coefficient_estimate",
        "yaw_rate_dps",
        "turn_radius_m",
        "sideslip_deg",
        "inner.normal_N",
        "outer.normal_N",
        "inner.thrust_N",
        "outer.thrust_N",
        "inner.torque_Nm",
        "outer.torque_Nm",
        "inner.power_W",
        "outer.power_W",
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
            "R_passive_N",
            "rut_floor_m",
            "z_r_m",
            "power_W",
        ] {
            h.push(format!("{}.{col}", t.name));
        }
    }
    if segments {
        for t in &v.tracks {
            for col in crate::soil::resistance::SEGMENT_COLUMNS {
                h.push(format!("{}.{col}", t.name));
            }
        }
    }
    h.extend(mission_header(v));
    h
}

/// What a row needs to write its time ([`crate::decimal::row_time`]).
#[derive(Clone, Copy, Debug)]
struct RowClock {
    dt: f32,
    every: i64,
    every_s: f32,
}

/// Drawbar power / input power (0 while no power goes in: standing, coasting).
pub fn tractive_efficiency(drawbar_power_w: f64, input_power_w: f64) -> f64 {
    if input_power_w > 1e-9 {
        drawbar_power_w / input_power_w
    } else {
        0.0
    }
}

#[allow(clippy::too_many_arguments)]
fn row(
    veh: &Vehicle,
    est: &Resistances,
    rs: f32,
    surface: &InitialSurface,
    g: &GridSpec,
    w: &[Wrench],
    k: i64,
    clock: RowClock,
    loads: crate::vehicle::Loads,
) -> Vec<f64> {
    let t = k as f32 * clock.dt;
    let spec = &veh.spec;
    let vx = veh.vel.x as f64;
    let body_sink = surface.height(veh.pos.x, veh.pos.y, g) + spec.cg_height_m - veh.pos.z;
    let mut per_track = Vec::new();
    let mut per_segment = Vec::new();
    let mut thrust_sum = 0.0;
    let mut res_sum = 0.0;
    let mut grid_sum = 0.0;
    let mut input_power = 0.0;
    // Per side [left, right]: normal load, thrust, sprocket torque, power.
    let mut sides = [[0.0f64; 4]; 2];
    for (k, tr) in spec.tracks.iter().enumerate() {
        let kin = veh.kin(k, t);
        let half = 0.5 * tr.length_m * kin.forward;
        let sink_at = |p: Vec3| (surface.height(p.x, p.y, g) - p.z) as f64;
        let (zf, zr) = (sink_at(kin.center + half), sink_at(kin.center - half));
        let wr = w.get(k).copied().unwrap_or_default();
        let load = TrackLoad {
            rut: Rut::from_wrench(&wr, rs),
            width_m: tr.width_m as f64,
            length_m: tr.length_m as f64,
            grouser_h_m: tr.grouser_h_m as f64,
            sinkage_front_m: zf,
            sinkage_rear_m: zr,
            slip: kin.slip as f64,
            vx_mps: vx,
            load_n: wr.normal() as f64,
        };
        let e = est.track(&load);
        if est.segmented() {
            per_segment.extend(est.segments(&load).map(|s| s.compaction_n + s.bulldozing_n));
        }
        let (rc, rb) = (e.compaction_n, e.bulldozing_n);
        thrust_sum += wr.thrust() as f64;
        res_sum += rc + rb;
        grid_sum += wr.r_grid() as f64;
        // Sprocket torque × ω = thrust × belt speed.
        let power = wr.thrust() as f64 * (tr.sprocket_radius_m * veh.sprocket_omega(k, t)) as f64;
        input_power += power;
        let side = &mut sides[matches!(tr.side, crate::scene::Side::Right) as usize];
        side[0] += wr.normal() as f64;
        side[1] += wr.thrust() as f64;
        side[2] += (wr.thrust() * tr.sprocket_radius_m) as f64;
        side[3] += power;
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
            wr.r_grid() as f64,
            0.0 - wr.passive_along as f64,
            e.rut_floor_m,
            e.z_r_m,
            power,
        ]);
    }
    let drawbar = thrust_sum - res_sum - loads.internal_n as f64 - loads.water_n as f64;
    let drawbar_grid = thrust_sum - grid_sum - loads.internal_n as f64 - loads.water_n as f64;
    let body_vel = veh.rot.inverse() * veh.vel;
    let mut r = vec![
        crate::decimal::row_time(k, clock.dt, clock.every, clock.every_s),
        veh.pos.x as f64,
        veh.pos.y as f64,
        veh.pos.z as f64,
        vx,
        veh.vel.y as f64,
        body_vel.x as f64,
        body_vel.y as f64,
        (veh.yaw() as f64).to_degrees(),
        (veh.pitch() as f64).to_degrees(),
        (veh.roll() as f64).to_degrees(),
        body_sink as f64,
        loads.internal_n as f64,
        loads.water_n as f64,
        loads.tow_n as f64,
        drawbar,
        drawbar_grid,
        drawbar_grid * vx,
        input_power,
        tractive_efficiency(drawbar_grid * vx, input_power),
        grid_sum / veh.weight_n as f64,
        res_sum / veh.weight_n as f64,
    ];
    // Turning: yaw rate, radius of the CG's path (0 while not turning), sideslip (the
    // angle of the CG's velocity from the heading); the inner side is the one toward the
    // turn's centre (left for a left turn, yaw rate > 0).
    let yaw_rate = veh.omega_world().z as f64;
    let heading = veh.yaw();
    let (vf, vl) = (
        (veh.vel.x * heading.cos() + veh.vel.y * heading.sin()) as f64,
        (-veh.vel.x * heading.sin() + veh.vel.y * heading.cos()) as f64,
    );
    let speed = (vf * vf + vl * vl).sqrt();
    let radius = if yaw_rate.abs() > 1e-4 && speed > 1e-4 {
        speed / yaw_rate.abs()
    } else {
        0.0
    };
    let sideslip = if speed > 1e-4 {
        vl.atan2(vf).to_degrees()
    } else {
        0.0
    };
    let (inner, outer) = if yaw_rate >= 0.0 {
        (sides[0], sides[1])
    } else {
        (sides[1], sides[0])
    };
    r.extend([yaw_rate.to_degrees(), radius, sideslip]);
    r.extend((0..4).flat_map(|q| [inner[q], outer[q]]));
    r.extend(per_track);
    r.extend(per_segment);
    r
}

/// The vehicle driven over its schedule: the CPU vehicle, its estimators, and the step
/// counter from −settle to the end of `sim.duration_s`.
pub struct VehicleRun {
    /// The vehicle (state and resolved data).
    pub vehicle: Vehicle,
    est: Resistances,
    /// Step index: negative while settling, 0 at t = 0.
    k: i64,
    settle_steps: i64,
    run_steps: i64,
    every: i64,
    t: f32,
    status: String,
    done: bool,
    /// Over the run's last second (or the whole run if shorter): driven steps, Σ of their
    /// mean track slip (weighted by belt speed), Σ |CG ground speed| [m/s], Σ |yaw rate| [rad/s].
    stall: StallWindow,
    /// Why the run was judged stalled (`status` is then [`STALLED`]).
    stall_reason: Option<String>,
    /// The path's driver, when the scene has `[vehicle.path]`.
    pub driver: Option<Driver>,
    /// A mission's stall test: the current one-second block.
    block: StallWindow,
    /// What settling saw of the contact (a vehicle must stand on the soil at t = 0).
    settle: SettleWatch,
    /// How the mission ended, once it has.
    mission_end: Option<MissionEnd>,
    /// Each track's contact body on the terrain.
    bodies: Vec<BodyId>,
    /// The tracks' belt lower runs (docs/physics.md, "Track systems"; none for rigid runs).
    belts: crate::track_system::Belts,
    /// The last committed step's wrenches, loads, step index and clock (for
    /// [`VehicleRun::current_row`]).
    last: Option<(Vec<Wrench>, crate::vehicle::Loads, i64, RowClock)>,
}

impl VehicleRun {
    /// Place the scene's vehicle at its start (errors if the scene has no `[vehicle]`).
    pub fn new(p: &Params) -> Result<Self, Error> {
        let spec = p.vehicle.as_ref().ok_or_else(|| Error::MissingBody {
            path: p.source.clone(),
            table: "vehicle",
            command: "run",
        })?;
        let est = Resistances::new(
            p.soil(),
            &p.estimators,
            spec.v0_mps as f64,
            spec.velocity_coefficient,
        );
        let settle_steps = steps_in(p.clock.settle_s, p.clock.dt_s);
        Ok(VehicleRun {
            vehicle: Vehicle::new(spec, &p.surface, &p.grid, p.clock.start),
            est,
            k: -settle_steps,
            settle_steps,
            run_steps: steps_in(p.clock.duration_s, p.clock.dt_s),
            every: steps_in(p.clock.output_every_s, p.clock.dt_s).max(1),
            t: 0.0,
            status: "ok".to_string(),
            done: false,
            stall: StallWindow::default(),
            stall_reason: None,
            driver: None,
            block: StallWindow::default(),
            settle: SettleWatch::default(),
            mission_end: None,
            bodies: Vec::new(),
            belts: crate::track_system::Belts::default(),
            last: None,
        }
        .with_driver())
    }

    fn with_driver(mut self) -> Self {
        self.driver = Driver::of_vehicle(&self.vehicle.spec);
        self
    }

    /// How the mission ended (`None` without a path, or while it runs).
    pub fn mission_end(&self) -> Option<&MissionEnd> {
        self.mission_end.as_ref()
    }

    fn end_mission(&mut self, status: &'static str, t: f32) {
        let v = &self.vehicle;
        if let Some(d) = &self.driver {
            self.mission_end = Some(MissionEnd {
                status,
                at: [v.pos.x, v.pos.y, t],
                progress_m: d.output().s_m as f64,
                length_m: d.path.length() as f64,
                least_time_s: d.least_time_s() as f64,
            });
        }
    }

    /// Why the run was judged stalled, when the run's status is [`STALLED`].
    pub fn stall_reason(&self) -> Option<&str> {
        self.stall_reason.as_deref()
    }

    /// Step index of the last step: negative while settling, 0 at t = 0.
    pub fn step_index(&self) -> i64 {
        self.k - 1
    }

    /// The output row (columns as [`header`]) of the state after the last committed step,
    /// whether or not that step was due an output row; `None` before the first step.
    pub fn current_row(&self, p: &Params) -> Option<Vec<f64>> {
        let (w, loads, k, clock) = self.last.as_ref()?;
        let mut r = row(
            &self.vehicle,
            &self.est,
            p.soil().rs,
            &p.surface,
            &p.grid,
            w,
            *k,
            *clock,
            *loads,
        );
        r.extend(self.mission_columns(*k as f32 * clock.dt));
        r.extend(self.belts.columns());
        Some(r)
    }

    fn mission_columns(&self, t: f32) -> Vec<f64> {
        let stalled = self
            .mission_end
            .as_ref()
            .is_some_and(|m| m.status == STALLED);
        mission_row(&self.vehicle, self.driver.as_ref(), stalled, t)
    }
}

impl VehicleRun {
    /// The tracks' belt lower runs (empty for rigid runs).
    pub fn belts(&self) -> &crate::track_system::Belts {
        &self.belts
    }
}

impl Driven for VehicleRun {
    fn attach(&mut self, terrain: &mut Terrain) -> Result<(), Error> {
        for shape in self.vehicle.shapes() {
            self.bodies.push(terrain.add_body(*shape)?);
        }
        let cell_m = terrain.grid().spec().cell_m;
        self.belts =
            crate::track_system::Belts::new(&self.vehicle.spec, self.vehicle.shapes(), cell_m);
        Ok(())
    }

    fn header(&self) -> Vec<String> {
        let mut h = header(&self.vehicle.spec, self.est.segmented());
        h.extend(self.belts.header());
        h
    }

    fn step(
        &mut self,
        p: &Params,
        terrain: &mut Terrain,
        clock: &mut Clock,
    ) -> Result<Option<Vec<f64>>, Error> {
        if self.done {
            return Ok(None);
        }
        let k = self.k;
        let dt = p.clock.dt_s;
        let g = p.grid;
        let (x_end, y_end) = (g.x0 + g.nx as f32 * g.cell_m, g.y0 + g.ny as f32 * g.cell_m);
        let settle_steps = self.settle_steps;
        let t = k as f32 * dt;
        self.t = t;
        self.k += 1;
        if self.k > self.run_steps {
            self.done = true;
        }
        let gravity = if k >= 0 || settle_steps == 0 {
            1.0
        } else {
            let s = (k + settle_steps) as f32 / (0.5 * settle_steps as f32);
            s.min(1.0)
        };
        if k >= 0 {
            if let Some(d) = self.driver.as_mut() {
                let v = &self.vehicle;
                let o = d.step(
                    Pose {
                        pos: glam::Vec2::new(v.pos.x, v.pos.y),
                        yaw: v.yaw(),
                        yaw_rate: v.omega_world().z,
                    },
                    dt,
                );
                let r = v.side_radius_m;
                self.vehicle.path_command = Some([o.belt_mps[0] / r[0], o.belt_mps[1] / r[1]]);
            }
        }
        let veh = &mut self.vehicle;
        let poses = veh.poses(t);
        // A track turned past vertical (the vehicle rolled or pitched over) has no bottom to
        // press: a physical end of the run, as leaving the terrain is.
        if let Some((i, tilt)) = veh.turned_over() {
            self.status = format!(
                "stopped at t = {t:.3} s: track {} turned past vertical ({:.0}° from upright)",
                veh.spec.tracks[i].name,
                tilt.to_degrees()
            );
            self.done = true;
            return Ok(None);
        }
        for (&id, pose) in self.bodies.iter().zip(&poses) {
            terrain.set_state(id, *pose)?;
            // No bulldozing while the vehicle settles (docs/physics.md, "Bulldozing").
            terrain.set_bulldozing(id, k >= 0)?;
        }
        if self.belts.any() {
            let phases: Vec<f32> = poses.iter().map(|s| s.belt_phase).collect();
            self.belts.press(terrain, &self.bodies, &phases)?;
        }
        let fps = terrain.footprints();
        if let Some(fp) = fps.iter().find(|f| {
            let (x0, x1, y0, y1) = f.bounds(0.0);
            x0 < g.x0 || y0 < g.y0 || x1 > x_end || y1 > y_end
        }) {
            self.status = format!(
                "stopped at t = {t:.3} s: a track left the terrain (at x = {:.2} m, y = {:.2} m)",
                fp.cx, fp.cy
            );
            self.done = true;
            return Ok(None);
        }
        let w = terrain.step(dt)?;
        self.belts.settle(terrain, &self.bodies, dt)?;
        if let Some(i) = w.iter().position(|x| !x.is_finite()) {
            self.status = format!(
                "stopped at t = {t:.3} s: the soil force on track {} is not finite",
                veh.spec.tracks[i].name
            );
            self.done = true;
            return Ok(None);
        }
        // Settled onto nothing, or still bouncing: every later row would be a free fall or a
        // bounce, not a run on soil.
        if k < 0 {
            self.settle.add(k, settle_steps, &w);
        } else if k == 0 && settle_steps > 0 {
            if let Some(why) = self.settle.verdict(p, &w) {
                self.status = why;
                self.done = true;
                return Ok(None);
            }
        }
        let tau = if k < 0 { 0.1 * p.clock.settle_s } else { 0.0 };
        let loads = veh.step(&w, t, dt, gravity, tau);
        clock.steps += 1;
        let clock = RowClock {
            dt,
            every: self.every,
            every_s: p.clock.output_every_s,
        };
        self.last = Some((w.clone(), loads, k, clock));
        if !veh.is_sane() {
            let stiff = crate::scene::units::stiffness_note(p)
                .map(|n| format!(": {n}"))
                .unwrap_or_default();
            self.status = format!(
                "diverged at t = {t:.3} s (non-finite or runaway state){stiff}; try a smaller sim.dt_s"
            );
            self.done = true;
            return Ok(None);
        }
        if self.driver.is_some() {
            self.mission_step(p, k, t);
        } else {
            let veh = &self.vehicle;
            if k >= 0 && k >= self.run_steps - steps_in(STALL_WINDOW_S, p.clock.dt_s) {
                self.stall.add(veh, t);
            }
            if self.done && self.status == "ok" {
                if let Some(why) = self.stall.verdict() {
                    self.status = STALLED.to_string();
                    self.stall_reason = Some(why);
                }
            }
        }
        if (k + settle_steps) % self.every == 0 || (self.done && self.driver.is_some()) {
            let mut r = row(
                &self.vehicle,
                &self.est,
                p.soil().rs,
                &p.surface,
                &g,
                &w,
                k,
                clock,
                loads,
            );
            r.extend(self.mission_columns(t));
            r.extend(self.belts.columns());
            self.belts.record();
            return Ok(Some(r));
        }
        Ok(None)
    }

    fn finished(&self) -> bool {
        self.done
    }
    fn status(&self) -> &str {
        &self.status
    }
    fn dt_s(&self, p: &Params) -> f32 {
        p.clock.dt_s
    }

    fn time_s(&self) -> f64 {
        self.t.max(0.0) as f64
    }
    fn progress(&self) -> f64 {
        let total = (self.settle_steps + self.run_steps).max(1);
        ((self.k + self.settle_steps) as f64 / total as f64).min(1.0)
    }
}
