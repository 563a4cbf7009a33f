//! The stall test (docs/guide.md, "Stalled runs"): sums over the driven steps at the end of
//! a run, or over each second of a mission, and the verdict: stuck, or not (moving,
//! turning, still starting).

use crate::vehicle::Vehicle;
use glam::Vec3;

/// The status of a run whose vehicle got stuck (docs/guide.md, "Stalled runs").
pub const STALLED: &str = "stalled";
/// The stretch at the end of a run the stall test looks at [s].
pub const STALL_WINDOW_S: f32 = 1.0;
/// Mean track slip (weighted by belt speed) above which a driven vehicle is stalled [-].
pub const STALL_SLIP: f64 = 0.9;
/// CG ground speed [m/s] and yaw rate [deg/s] below which a driven vehicle is stalled.
pub const STALL_SPEED_MPS: f64 = 0.005;
/// See [`STALL_SPEED_MPS`].
pub const STALL_YAW_DPS: f64 = 0.5;

/// Sums over the steps at the end of a run for the stall test: a vehicle is stalled when
/// its sprockets turn and either its tracks' mean slip, weighted by belt speed, exceeds
/// [`STALL_SLIP`] or it neither moves nor turns ([`STALL_SPEED_MPS`], [`STALL_YAW_DPS`]).
/// A pivot turn moves its tracks (slip well below 1), so it is not a stall. Nor is a run
/// still starting: when its driven belts are still speeding up (their mean speed at the
/// window's last driven step more than [`STALL_RAMP`] times that at its first: the drive
/// ramps in, a short run from rest ends while its tracks spin up with slip near 1) or the
/// vehicle is still gaining speed (by [`STALL_SPEED_MPS`] or more over the window), there is
/// no verdict: a stall is a steady drive that gets nowhere.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct StallWindow {
    driven: u32,
    slip: f64,
    speed: f64,
    yaw_rate: f64,
    /// Speed the way the belts drive and mean driven belt speed at the first and the last
    /// driven step [m/s].
    first_speed: f64,
    last_speed: f64,
    first_belt: f64,
    last_belt: f64,
}

/// Ratio of the driven belts' speed at the end of the stall window to that at its start
/// above which the drive is still ramping in ([`StallWindow`]) [-].
pub const STALL_RAMP: f64 = 1.05;

impl StallWindow {
    pub(super) fn add(&mut self, veh: &Vehicle, t: f32) {
        let tracks: Vec<(f32, f32)> = (0..veh.spec.tracks.len())
            .map(|k| veh.kin(k, t))
            .map(|k| (k.v_belt, k.slip))
            .collect();
        let speed = (veh.vel.x as f64).hypot(veh.vel.y as f64);
        // Progress the way the belts drive: a vehicle sliding back down a slope while its
        // belts spin forward gains speed, but not progress.
        let belts: f32 = tracks.iter().map(|(v, _)| v).sum();
        let heading = veh.rot * Vec3::X;
        let forward = (veh.vel.dot(heading) * belts.signum()) as f64;
        self.add_step(&tracks, speed, forward, veh.omega_world().z as f64);
    }

    /// One step: each track's belt speed [m/s] and slip, the CG's ground speed and its speed
    /// the way the belts drive [m/s], and the yaw rate [rad/s]. The step's slip is the driven tracks' mean weighted by belt speed
    /// (with every belt driven forward, 1 − Σ v_ground / Σ v_belt): a slow inner track in a
    /// turn, whose slip swings far on a small belt speed, counts for what it drives.
    fn add_step(&mut self, tracks: &[(f32, f32)], speed: f64, forward: f64, yaw_rate: f64) {
        let driven = tracks.iter().filter(|(v, _)| v.abs() > 1e-3);
        let (w, ws) = driven.fold((0.0f64, 0.0f64), |(w, ws), &(v, s)| {
            (w + v.abs() as f64, ws + v.abs() as f64 * s as f64)
        });
        if w == 0.0 {
            return;
        }
        let belt = w / driven_count(tracks) as f64;
        if self.driven == 0 {
            self.first_speed = forward;
            self.first_belt = belt;
        }
        self.last_speed = forward;
        self.last_belt = belt;
        self.driven += 1;
        self.slip += ws / w;
        self.speed += speed;
        self.yaw_rate += yaw_rate.abs();
    }

    /// Why the vehicle counts as stalled, or `None`.
    pub(super) fn verdict(&self) -> Option<String> {
        let starting = self.last_belt > STALL_RAMP * self.first_belt
            || self.last_speed - self.first_speed >= STALL_SPEED_MPS;
        if self.driven == 0 || starting {
            return None;
        }
        let n = self.driven as f64;
        let (slip, speed, yaw) = (
            self.slip / n,
            self.speed / n,
            (self.yaw_rate / n).to_degrees(),
        );
        if slip > STALL_SLIP {
            Some(format!(
                "mean track slip {slip:.3} (weighted by belt speed) over the last {STALL_WINDOW_S} s (above {STALL_SLIP})"
            ))
        } else if speed < STALL_SPEED_MPS && yaw < STALL_YAW_DPS {
            Some(format!(
                "the driven vehicle stands still over the last {STALL_WINDOW_S} s (speed {speed:.4} m/s, yaw rate {yaw:.2} deg/s)"
            ))
        } else {
            None
        }
    }
}

/// How many of `tracks` (belt speed [m/s], slip) are driven (belt faster than 1 mm/s).
fn driven_count(tracks: &[(f32, f32)]) -> usize {
    tracks.iter().filter(|(v, _)| v.abs() > 1e-3).count().max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(tracks: &[(f32, f32)], speed: f64) -> StallWindow {
        let mut w = StallWindow::default();
        for _ in 0..10 {
            w.add_step(tracks, speed, speed, 0.0);
        }
        w
    }

    #[test]
    fn a_slow_inner_track_counts_for_its_belt_speed_in_the_stall_test() {
        // Turning: the outer belt at 0.5 m/s slips 10 %, the inner one crawls at 0.02 m/s
        // and is dragged forward (slip −3): weighted (0.05 − 0.06)/0.52.
        let w = window(&[(0.5, 0.1), (0.02, -3.0)], 0.3);
        assert!((w.slip / w.driven as f64 - (0.05 - 0.06) / 0.52).abs() < 1e-6);
        assert!(w.verdict().is_none());
        // Dug in: the outer belt spins at 0.5 m/s (slip 0.98), the inner crawls at
        // 0.02 m/s with slip 0.2. Plainly averaged, 0.59: not stalled; weighted, 0.95.
        let w = window(&[(0.5, 0.98), (0.02, 0.2)], 0.01);
        let v = w.verdict().expect("a dug-in crawler is stalled");
        assert!(v.contains("0.950"), "{v}");
        // Turning with the inner track held back (slip 2.5 on 0.02 m/s): plainly averaged
        // 1.3, a false stall; weighted 0.19.
        let w = window(&[(0.5, 0.1), (0.02, 2.5)], 0.3);
        assert!(w.verdict().is_none(), "{:?}", w.verdict());
        // Starting from rest: the belts spin (slip 1.1) while the vehicle gains 12 mm/s in
        // the window; the same slip at a steady 4 mm/s is a stall.
        let mut w = StallWindow::default();
        for i in 0..10 {
            let u = 0.012 * i as f64 / 9.0;
            w.add_step(&[(0.5, 1.1), (0.5, 1.1)], u, u, 0.0);
        }
        assert!(w.verdict().is_none(), "{:?}", w.verdict());
        let w = window(&[(0.5, 1.1), (0.5, 1.1)], 0.004);
        assert!(w.verdict().is_some());
        // The drive still ramping in (belts 0.1 → 0.5 m/s), the vehicle slow: no verdict;
        // belts steady within 5 %, a verdict.
        let mut w = StallWindow::default();
        for i in 0..10 {
            let v = 0.1 + 0.4 * i as f32 / 9.0;
            w.add_step(&[(v, 0.95), (v, 0.95)], 0.002, 0.002, 0.0);
        }
        assert!(w.verdict().is_none(), "{:?}", w.verdict());
        let mut w = StallWindow::default();
        for i in 0..10 {
            let v = 0.5 + 0.02 * i as f32 / 9.0;
            w.add_step(&[(v, 0.95), (v, 0.95)], 0.002, 0.002, 0.0);
        }
        assert!(w.verdict().is_some());
        // Gaining a little less than STALL_SPEED_MPS over the window is no start.
        let mut w = StallWindow::default();
        for i in 0..10 {
            let u = 0.004 * i as f64 / 9.0;
            w.add_step(&[(0.5, 0.95)], u, u, 0.0);
        }
        assert!(w.verdict().is_some());
        // Sliding back down a slope, faster and faster, while the belts spin forward: a stall.
        let mut w = StallWindow::default();
        for i in 0..10 {
            let u = 0.02 * i as f64 / 9.0;
            w.add_step(&[(0.5, 1.5)], u, -u, 0.0);
        }
        assert!(w.verdict().is_some());
        // Undriven tracks (belt below 1 mm/s) are left out; no driven track, no verdict.
        assert!(window(&[(0.0, 0.0), (0.0005, 5.0)], 0.0)
            .verdict()
            .is_none());
    }
}
