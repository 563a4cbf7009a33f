//! A mission's part of the vehicle run (docs/guide.md, "Missions"): the columns a path or
//! motors add to the time series, how a mission ends (completed, stalled, incomplete), and
//! its end tests each step.

use super::{StallWindow, VehicleRun, STALLED, STALL_WINDOW_S};
use crate::params::steps_in;
use crate::params::{Params, VehicleParams};
use crate::path::Driver;
use crate::scene::Side;
use crate::vehicle::Vehicle;

/// The columns a path or motors add (docs/guide.md, "Missions"): the driver's progress,
/// cross-track and heading errors, lane and state; per side the commanded and achieved belt
/// speeds; with motors their torque, sprocket speed and power.
pub fn mission_header(v: &VehicleParams) -> Vec<String> {
    let mut h = Vec::new();
    if v.path.is_some() {
        for c in [
            "path.s_m",
            "path.cross_track_m",
            "path.heading_error_deg",
            "path.lane",
            "mission.state",
        ] {
            h.push(c.to_string());
        }
    }
    if v.path.is_some() || v.motor.is_some() {
        for side in ["left", "right"] {
            h.push(format!("{side}.cmd_mps"));
            h.push(format!("{side}.belt_mps"));
            h.push(format!("{side}.ground_mps"));
        }
    }
    if v.motor.is_some() {
        for side in ["left", "right"] {
            h.push(format!("{side}.motor_torque_Nm"));
            h.push(format!("{side}.sprocket_dps"));
            h.push(format!("{side}.motor_power_W"));
        }
    }
    h
}

/// `mission.state` in the time series: driving, turning in place, done (stopping at the
/// end), stalled.
pub const MISSION_STALLED: f64 = 3.0;

pub(super) fn mission_row(
    veh: &Vehicle,
    driver: Option<&Driver>,
    stalled: bool,
    t: f32,
) -> Vec<f64> {
    let spec = &veh.spec;
    let mut r = Vec::new();
    if let Some(d) = driver {
        let o = d.output();
        r.extend([
            o.s_m as f64,
            o.cross_track_m as f64,
            o.heading_error_deg as f64,
            o.lane as f64,
            if stalled {
                MISSION_STALLED
            } else {
                o.mode as u8 as f64
            },
        ]);
    }
    if spec.path.is_some() || spec.motor.is_some() {
        for side in 0..2 {
            let rad = veh.side_radius_m[side];
            let actual = match &veh.motors {
                Some(m) => m[side].omega,
                None => veh.command_omega(side, t),
            };
            r.push((veh.command_omega(side, t) * rad) as f64);
            r.push((actual * rad) as f64);
            // The side's tracks' mean ground speed along them.
            let want = if side == 0 { Side::Left } else { Side::Right };
            let ground: Vec<f64> = (0..spec.tracks.len())
                .filter(|&k| spec.tracks[k].side == want)
                .map(|k| veh.kin(k, t).v_ground as f64)
                .collect();
            r.push(ground.iter().sum::<f64>() / ground.len().max(1) as f64);
        }
    }
    if let Some(m) = &veh.motors {
        for side in m {
            r.push(side.torque as f64);
            r.push((side.omega as f64).to_degrees());
            r.push(side.power() as f64);
        }
    }
    r
}

/// How a mission ended (`mission` in summary.json).
#[derive(Clone, Debug, PartialEq)]
pub struct MissionEnd {
    /// "completed", "stalled" or "incomplete" (sim.duration_s ran out first).
    pub status: &'static str,
    /// Where and when [x_m, y_m, t_s].
    pub at: [f32; 3],
    /// Progress along the path [m].
    pub progress_m: f64,
    /// The path's length [m].
    pub length_m: f64,
    /// The least time the path takes on tracks that do not slip [s]
    /// ([`crate::path::Driver::least_time_s`]): the mission's time over it is what slip,
    /// lag and the way onto the path cost.
    pub least_time_s: f64,
}

impl VehicleRun {
    /// A mission's end tests after step `k` (time `t`): completed once the driver is done
    /// and the vehicle has stopped; stalled when a one-second block of driven steps fails
    /// the stall test (from t = 1 s on; the run ends there); incomplete when time runs out.
    pub(super) fn mission_step(&mut self, p: &Params, k: i64, t: f32) {
        if k < 0 || self.mission_end.is_some() {
            return;
        }
        let v = &self.vehicle;
        let done = self.driver.as_ref().is_some_and(|d| d.done());
        let speed = v.vel.x.hypot(v.vel.y);
        if done && speed < 0.01 && v.omega_world().z.abs() < 0.5f32.to_radians() {
            self.end_mission("completed", t);
            self.done = true;
            return;
        }
        let block = steps_in(STALL_WINDOW_S, p.clock.dt_s).max(1);
        if t >= STALL_WINDOW_S {
            self.block.add(v, t);
            if (k + 1) % block == 0 {
                if let Some(why) = self.block.verdict() {
                    let (x, y) = (v.pos.x, v.pos.y);
                    self.status = STALLED.to_string();
                    self.stall_reason = Some(format!(
                        "stalled at x = {x:.2} m, y = {y:.2} m, t = {t:.2} s: {why}"
                    ));
                    self.end_mission(STALLED, t);
                    self.done = true;
                    return;
                }
                self.block = StallWindow::default();
            }
        }
        if self.done {
            self.end_mission("incomplete", t);
        }
    }
}
