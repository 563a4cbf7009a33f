//! Paths and the driver that follows them (docs/guide.md, "Missions"): the path as a dense
//! polyline with its arc length, the lanes generator, and a pure-pursuit driver on the body
//! pose that steers by skid steering, turns in place at sharp corners and stops at the end.

use glam::Vec2;

use crate::params::{LaneTurn, LanesParams, PathParams, Route};

/// Longest piece of an arc in the polyline [m]; arcs are cut finer where their radius is
/// small (5° of turn at most).
const ARC_PIECE_M: f32 = 0.05;

/// A path: points, their arc length, the points where the driver turns in place, and which
/// lane each point belongs to (0 on turns and crossings).
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// Points [m].
    pub points: Vec<Vec2>,
    /// Arc length at each point [m].
    pub s: Vec<f32>,
    /// Indices of the points where the driver stops and turns in place.
    pub pivots: Vec<usize>,
    /// Lane number (1, 2, …) of the segment starting at each point; 0 off the lanes.
    pub lane: Vec<u32>,
}

impl Path {
    /// The path of a scene's `[vehicle.path]`.
    pub fn new(p: &PathParams) -> Self {
        match &p.route {
            Route::Waypoints(w) => Self::from_waypoints(w, p.pivot_above_deg),
            Route::Lanes(l) => Self::from_lanes(l),
        }
    }

    fn push(&mut self, q: Vec2, lane: u32) {
        if let Some(&last) = self.points.last() {
            let d = q.distance(last);
            if d < 1e-6 {
                // The same point again: it starts the segment of the later label.
                if let Some(l) = self.lane.last_mut() {
                    *l = lane;
                }
                return;
            }
            let s = self.s.last().copied().unwrap_or(0.0) + d;
            self.s.push(s);
        } else {
            self.s.push(0.0);
        }
        self.points.push(q);
        self.lane.push(lane);
    }

    fn empty() -> Self {
        Path {
            points: Vec::new(),
            s: Vec::new(),
            pivots: Vec::new(),
            lane: Vec::new(),
        }
    }

    /// Straight segments between waypoints, each its own lane (1, 2, … in order: a survey's
    /// legs, reported one by one as the lanes of a lanes path are); corners that turn by
    /// more than `pivot_above_deg` are turned in place.
    pub fn from_waypoints(w: &[[f32; 2]], pivot_above_deg: f32) -> Self {
        let mut p = Self::empty();
        for q in w {
            let leg = p.points.len() as u32 + 1;
            p.push(Vec2::from(*q), leg);
        }
        for i in 1..p.points.len().saturating_sub(1) {
            let a = p.points[i] - p.points[i - 1];
            let b = p.points[i + 1] - p.points[i];
            if a.angle_to(b).abs().to_degrees() > pivot_above_deg {
                p.pivots.push(i);
            }
        }
        p
    }

    /// `count` lanes joined by headland turns: two quarter circles of the turn radius with the
    /// straight between them, or turns in place at both ends of the crossing.
    pub fn from_lanes(l: &LanesParams) -> Self {
        let mut p = Self::empty();
        let h0 = l.heading_deg.to_radians();
        let along = Vec2::new(h0.cos(), h0.sin());
        let across = Vec2::new(-along.y, along.x) * l.side;
        let origin = Vec2::from(l.origin_m);
        for i in 0..l.count {
            let dir = if i % 2 == 0 { along } else { -along };
            let start = origin
                + across * (i as f32 * l.spacing_m)
                + if i % 2 == 0 {
                    Vec2::ZERO
                } else {
                    along * l.length_m
                };
            let end = start + dir * l.length_m;
            p.push(start, i + 1);
            if i + 1 == l.count {
                p.push(end, 0);
                break;
            }
            match l.turn {
                LaneTurn::Arc => {
                    p.push(end, 0);
                    // Counter-clockwise when the next lane lies to the left of this one's
                    // direction.
                    let sense = dir.perp_dot(across).signum();
                    let r = l.turn_radius_m;
                    let c1 = end + across * r;
                    p.arc(c1, r, end - c1, sense * std::f32::consts::FRAC_PI_2);
                    let straight = l.spacing_m - 2.0 * r;
                    let a = end + dir * r + across * r;
                    let b = a + across * straight;
                    p.push(b, 0);
                    let c2 = b - dir * r;
                    p.arc(c2, r, b - c2, sense * std::f32::consts::FRAC_PI_2);
                }
                LaneTurn::InPlace => {
                    p.push(end, 0);
                    p.pivots.push(p.points.len() - 1);
                    p.push(end + across * l.spacing_m, 0);
                    p.pivots.push(p.points.len() - 1);
                }
            }
        }
        p
    }

    /// Points along the circle about `c` of radius `r` from `c + from` through `angle` [rad]
    /// (> 0: counter-clockwise), the first one left out.
    fn arc(&mut self, c: Vec2, r: f32, from: Vec2, angle: f32) {
        let a0 = from.y.atan2(from.x);
        let piece = ARC_PIECE_M.min(r * 5f32.to_radians());
        let n = ((r * angle.abs()) / piece).ceil().max(1.0) as usize;
        for k in 1..=n {
            let a = a0 + angle * k as f32 / n as f32;
            self.push(c + r * Vec2::new(a.cos(), a.sin()), 0);
        }
    }

    /// Total length [m].
    pub fn length(&self) -> f32 {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// The point at arc length `s` (clamped to the path) and the segment it lies on.
    pub fn at(&self, s: f32) -> (Vec2, usize) {
        let s = s.clamp(0.0, self.length());
        let i = match self.s.binary_search_by(|x| x.total_cmp(&s)) {
            Ok(i) => i.min(self.points.len().saturating_sub(2)),
            Err(i) => i.saturating_sub(1).min(self.points.len().saturating_sub(2)),
        };
        let (a, b) = (self.points[i], self.points[i + 1]);
        let f = ((s - self.s[i]) / (self.s[i + 1] - self.s[i])).clamp(0.0, 1.0);
        (a + (b - a) * f, i)
    }

    /// Unit tangent of segment `i`.
    pub fn tangent(&self, i: usize) -> Vec2 {
        (self.points[i + 1] - self.points[i]).normalize_or_zero()
    }

    /// The nearest point to `q` with arc length in [s_lo, s_hi]: its arc length, the signed
    /// distance (> 0: `q` lies left of the path) and the segment.
    pub fn nearest(&self, q: Vec2, s_lo: f32, s_hi: f32) -> (f32, f32, usize) {
        let mut best = (s_lo, f32::MAX, 0usize);
        for i in 0..self.points.len() - 1 {
            if self.s[i + 1] < s_lo || self.s[i] > s_hi {
                continue;
            }
            let (a, b) = (self.points[i], self.points[i + 1]);
            let ab = b - a;
            let f = ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            let s = (self.s[i] + f * (self.s[i + 1] - self.s[i])).clamp(s_lo, s_hi);
            let (on, _) = self.at(s);
            let d = q.distance(on);
            if d < best.1.abs() {
                let side = ab.perp_dot(q - on).signum();
                best = (s, d * side, i);
            }
        }
        best
    }

    /// Arc length of the first pivot after `s` (the end of the path if none).
    pub fn next_stop(&self, s: f32) -> f32 {
        self.pivots
            .iter()
            .map(|&i| self.s[i])
            .find(|&x| x > s + 1e-4)
            .unwrap_or(self.length())
    }
}

/// What the driver is doing (the time series' `mission.state`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// Following the path.
    #[default]
    Driving = 0,
    /// Turning on the spot at a pivot.
    Pivoting = 1,
    /// At the end, stopping.
    Done = 2,
}

/// The vehicle's pose as the driver sees it.
#[derive(Clone, Copy, Debug)]
pub struct Pose {
    /// CG position [m].
    pub pos: Vec2,
    /// Heading [rad].
    pub yaw: f32,
    /// Yaw rate [rad/s].
    pub yaw_rate: f32,
}

/// What the driver measured and commanded this step.
#[derive(Clone, Copy, Debug, Default)]
pub struct DriverOutput {
    /// Commanded belt speeds [left, right] [m/s].
    pub belt_mps: [f32; 2],
    /// Signed distance of the CG from the path [m] (> 0: left of it).
    pub cross_track_m: f32,
    /// Heading less the path's direction at the nearest point [deg] (> 0: to the left).
    pub heading_error_deg: f32,
    /// Progress along the path [m].
    pub s_m: f32,
    /// Lane number, 0 off the lanes.
    pub lane: u32,
    /// What the driver is doing.
    pub mode: Mode,
}

/// Pure pursuit on the body pose, converted to side belt speeds by skid-steer kinematics:
/// the goal point lies `lookahead_m` ahead of the nearest point along the path (never past
/// the next pivot or the end); the arc through it has curvature κ = 2·y_b/ℓ² (y_b the goal
/// sideways in the body frame, ℓ its distance), and the sides run at
/// v·(1 ∓ gain·κ·B/2) with B the track gauge. Skid steering turns less than those speeds
/// say (the tracks slip sideways and along), so a yaw-rate loop adds the integral of the
/// yaw-rate error, `yaw_rate_gain_per_s` × ∫(v·κ − ω_z)dt, to the commanded yaw rate. The
/// speed ramps at `accel_mps2` and slows to stop at each pivot and at the end
/// (v ≤ √(2·a·d)).
#[derive(Clone, Debug)]
pub struct Driver {
    /// The path.
    pub path: Path,
    p: PathParams,
    gauge_m: f32,
    s: f32,
    speed: f32,
    mode: Mode,
    pivot_s: f32,
    /// The yaw-rate loop's integral [rad/s].
    yaw_int: f32,
    last: DriverOutput,
}

/// A turn in place ends when the heading is this close to the next segment's [deg].
const PIVOT_DONE_DEG: f32 = 2.0;
/// Within this angle of the next segment's heading a turn in place slows in proportion
/// [deg] ...
const PIVOT_SLOW_DEG: f32 = 20.0;
/// ... to no less than this fraction of the pivot speed.
const PIVOT_SLOWEST: f32 = 0.2;
/// The driver's progress may step back this far to the nearest point [m].
const BACKTRACK_M: f32 = 0.5;

impl Driver {
    /// A driver at the start of `p`'s path for a vehicle of track gauge `gauge_m` (distance
    /// between the left and right tracks' centre lines).
    pub fn new(p: &PathParams, gauge_m: f32) -> Self {
        Driver {
            path: Path::new(p),
            p: p.clone(),
            gauge_m,
            s: 0.0,
            speed: 0.0,
            mode: Mode::Driving,
            pivot_s: -1.0,
            yaw_int: 0.0,
            last: DriverOutput::default(),
        }
    }

    /// The driver of vehicle `v`'s path (`[vehicle.path]`) on its gauge, as its run follows
    /// it; `None` without a path.
    pub fn of_vehicle(v: &crate::params::VehicleParams) -> Option<Self> {
        v.path.as_ref().map(|p| Self::new(p, v.gauge_m()))
    }

    /// The least time [s] this driver takes over its path, on a vehicle whose tracks do not
    /// slip: each stretch between stops (the turns in place, the end) from rest at
    /// `accel_mps2` up to `speed_mps` and down again as the driver slows for the stop
    /// (v ≤ √(2·a·d), until it is within `end_tolerance_m`), and each turn in place at the
    /// yaw rate 2·`pivot_speed_mps`/gauge, slowed within [`PIVOT_SLOW_DEG`] of the heading as
    /// the driver slows it. A vehicle that goes where its belts say takes it to 0.1 %, arcs
    /// cut inside their radius up to 1 % less (the tests below); slip, the motor's and the
    /// body's lag and the way from the start onto the path add to it.
    pub fn least_time_s(&self) -> f32 {
        let p = &self.p;
        let (v, a, tol) = (
            p.speed_mps as f64,
            p.accel_mps2 as f64,
            p.end_tolerance_m as f64,
        );
        let path = &self.path;
        let stops = path.pivots.iter().map(|&i| path.s[i]);
        let mut from = 0.0f64;
        let mut t = 0.0f64;
        for to in stops.chain([path.length()]) {
            t += stretch_s(to as f64 - from, v, a, tol);
            from = to as f64;
        }
        let yaw_deg_s = (2.0 * p.pivot_speed_mps as f64 / self.gauge_m as f64).to_degrees();
        for &i in &path.pivots {
            let turn = path
                .tangent(i - 1)
                .angle_to(path.tangent(i))
                .abs()
                .to_degrees();
            t += pivot_s(turn as f64, yaw_deg_s);
        }
        t as f32
    }

    /// The last step's output.
    pub fn output(&self) -> DriverOutput {
        self.last
    }

    /// Whether the path is done (the driver has stopped commanding motion).
    pub fn done(&self) -> bool {
        self.mode == Mode::Done
    }

    /// One step of `dt` [s] at pose `q`: the commanded belt speeds.
    pub fn step(&mut self, q: Pose, dt: f32) -> DriverOutput {
        let path = &self.path;
        let total = path.length();
        let la = self.p.lookahead_m;
        let (s, cte, seg) = path.nearest(q.pos, (self.s - BACKTRACK_M).max(0.0), self.s + la);
        // Never past a pivot not yet turned.
        let stop = path.next_stop(self.pivot_s.max(self.s - 1e-3));
        self.s = s.min(stop);
        let tangent = path.tangent(seg);
        let heading = Vec2::new(q.yaw.cos(), q.yaw.sin());
        let herr = tangent.angle_to(heading);
        let a = self.p.accel_mps2;
        let mut belt = [0.0f32; 2];
        let to_stop = stop - self.s;
        if self.mode == Mode::Driving && to_stop <= self.p.end_tolerance_m {
            if stop >= total - 1e-4 {
                self.mode = Mode::Done;
            } else {
                self.mode = Mode::Pivoting;
                self.pivot_s = stop;
            }
            self.speed = 0.0;
        }
        match self.mode {
            Mode::Driving => {
                let cap = (2.0 * a * to_stop).sqrt().max(0.05 * self.p.speed_mps);
                let target = self.p.speed_mps.min(cap);
                self.speed = if target > self.speed {
                    (self.speed + a * dt).min(target)
                } else {
                    (self.speed - a * dt).max(target)
                };
                let (goal, _) = path.at((self.s + la).min(stop));
                let d = goal - q.pos;
                let yb = -heading.y * d.x + heading.x * d.y;
                let l2 = d.length_squared().max(1e-6);
                let kappa = 2.0 * yb / l2;
                let want = self.speed * kappa;
                let v = self.speed.max(1e-3);
                let turn = self.p.steer_gain * kappa * 0.5 * self.gauge_m
                    + self.yaw_int * 0.5 * self.gauge_m / v;
                // The integral stops growing while the steering is saturated.
                if turn.abs() < 1.0 {
                    self.yaw_int += self.p.yaw_rate_gain_per_s * (want - q.yaw_rate) * dt;
                }
                let turn = turn.clamp(-1.0, 1.0);
                belt = [self.speed * (1.0 - turn), self.speed * (1.0 + turn)];
            }
            Mode::Pivoting => {
                let (_, i) = path.at(self.pivot_s + 1e-3);
                let want = path.tangent(i);
                let err = heading.angle_to(want);
                if err.abs().to_degrees() < PIVOT_DONE_DEG {
                    self.mode = Mode::Driving;
                    self.yaw_int = 0.0;
                    self.s = self.pivot_s + 1e-3;
                } else {
                    // Slow down into the heading: full pivot speed beyond PIVOT_SLOW_DEG.
                    let v =
                        self.p.pivot_speed_mps * (err.abs() / PIVOT_SLOW_DEG.to_radians()).min(1.0);
                    let v = v.max(PIVOT_SLOWEST * self.p.pivot_speed_mps) * err.signum();
                    belt = [-v, v];
                }
            }
            Mode::Done => {}
        }
        self.last = DriverOutput {
            belt_mps: belt,
            cross_track_m: cte,
            heading_error_deg: herr.to_degrees(),
            s_m: self.s,
            lane: path.lane[seg],
            mode: self.mode,
        };
        self.last
    }
}

/// The time [s] to drive a stretch of `l` [m] from rest toward a stop at its end: the speed
/// min(v, √(2·a·x), √(2·a·(l − x))) at x, until x = l − `tol` ([`Driver::least_time_s`]).
fn stretch_s(l: f64, v: f64, a: f64, tol: f64) -> f64 {
    let end = l - tol;
    if end <= 0.0 {
        return 0.0;
    }
    let ramp = v * v / (2.0 * a);
    // The ramp up ends at full speed, halfway, or at the stop, whichever comes first; the
    // cruise at full speed where the ramp down starts.
    let x1 = ramp.min(0.5 * l).min(end);
    let x2 = (l - ramp).max(x1).min(end);
    let mut t = (2.0 * x1 / a).sqrt() + (x2 - x1) / v;
    if end > x2 {
        t += (2.0 * (l - x2) / a).sqrt() - (2.0 * tol / a).sqrt();
    }
    t
}

/// The time [s] of a turn in place through `turn_deg` at full yaw rate `yaw_deg_s`, which
/// the driver lowers in proportion within [`PIVOT_SLOW_DEG`] of the heading (so the error
/// falls exponentially there), to no less than [`PIVOT_SLOWEST`] of it, until the error is
/// under [`PIVOT_DONE_DEG`].
fn pivot_s(turn_deg: f64, yaw_deg_s: f64) -> f64 {
    let (slow, done) = (PIVOT_SLOW_DEG as f64, PIVOT_DONE_DEG as f64);
    let floor = done.max(PIVOT_SLOWEST as f64 * slow);
    let mut t = (turn_deg - slow).max(0.0) / yaw_deg_s;
    let e1 = turn_deg.min(slow);
    if e1 > floor {
        t += slow / yaw_deg_s * (e1 / floor).ln();
    }
    let e2 = e1.min(floor);
    if e2 > done {
        t += (e2 - done) / (PIVOT_SLOWEST as f64 * yaw_deg_s);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes(turn: LaneTurn) -> LanesParams {
        LanesParams {
            origin_m: [1.0, 2.0],
            heading_deg: 0.0,
            length_m: 10.0,
            spacing_m: 4.0,
            count: 3,
            turn,
            turn_radius_m: 2.0,
            side: 1.0,
        }
    }

    #[test]
    fn lanes_are_parallel_and_joined_by_semicircles() {
        let p = Path::from_lanes(&lanes(LaneTurn::Arc));
        // Three 10 m lanes and two half circles of radius 2 m.
        let want = 30.0 + 2.0 * std::f32::consts::PI * 2.0;
        assert!((p.length() - want).abs() < 0.01, "{} vs {want}", p.length());
        let last = *p.points.last().unwrap();
        assert!(last.distance(Vec2::new(11.0, 10.0)) < 1e-4, "{last}");
        assert_eq!(p.lane[0], 1);
        assert!(p.pivots.is_empty());
        // Every turn point lies 2 m from its circle's centre.
        let c = Vec2::new(11.0, 4.0);
        for (q, l) in p.points.iter().zip(&p.lane) {
            if *l == 0 && q.x > 11.0 + 1e-4 {
                assert!((q.distance(c) - 2.0).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn in_place_turns_mark_their_pivots() {
        let p = Path::from_lanes(&lanes(LaneTurn::InPlace));
        assert_eq!(p.pivots.len(), 4);
        assert!((p.length() - (30.0 + 8.0)).abs() < 1e-4);
        let w = Path::from_waypoints(&[[0.0, 0.0], [5.0, 0.0], [5.0, 5.0], [6.0, 6.0]], 60.0);
        assert_eq!(w.pivots, vec![1]);
        // Each leg between waypoints is a lane of its own, numbered in order.
        assert_eq!(w.lane[..3], [1, 2, 3]);
        assert_eq!(w.lane[w.at(7.0).1], 2);
    }

    fn driving(route: Route) -> PathParams {
        use crate::params::defaults as d;
        PathParams {
            route,
            speed_mps: 0.5,
            lookahead_m: 1.85,
            accel_mps2: d::PATH_ACCEL_MPS2,
            steer_gain: d::STEER_GAIN,
            yaw_rate_gain_per_s: d::YAW_RATE_GAIN_PER_S,
            pivot_speed_mps: 0.25,
            pivot_above_deg: d::PIVOT_ABOVE_DEG,
            end_tolerance_m: d::END_TOLERANCE_M,
        }
    }

    /// A straight 16 m at 0.5 m/s, ramped at 0.1 m/s² and done 5 cm short of the end:
    /// 5 s up to speed (1.25 m), 4 s down to √(2·0.1·0.05) = 0.1 m/s (1.2 m), 13.5 m at
    /// speed (27 s): 36 s. A 90° turn in place at yaw rate 2·0.25/1.2 rad/s (23.87°/s): 70°
    /// at full rate, 16° at a rate falling with the error (20/23.87·ln 5 s), the last 2° at
    /// a fifth of it.
    #[test]
    fn the_least_time_is_the_drivers_speed_profile_by_hand() {
        let straight = Driver::new(
            &driving(Route::Waypoints(vec![[0.0, 0.0], [16.0, 0.0]])),
            1.2,
        );
        let t = straight.least_time_s() as f64;
        assert!((t - 36.0).abs() < 1e-4, "{t}");
        let w = (2.0f64 * 0.25 / 1.2).to_degrees();
        let turn = 70.0 / w + 20.0 / w * 5f64.ln() + 2.0 / (0.2 * w);
        // A short leg never reaches full speed: 0.8 m up to √(0.1·0.8) and down.
        let short = 2.0 * (0.8f64 / 0.1).sqrt() - (2.0f64 * 0.05 / 0.1).sqrt();
        let corner = Driver::new(
            &driving(Route::Waypoints(vec![[0.0, 0.0], [16.0, 0.0], [16.0, 0.8]])),
            1.2,
        );
        let t = corner.least_time_s() as f64;
        let want = 36.0 + turn + short;
        assert!((t - want).abs() < 1e-3, "{t} vs {want}");
    }

    /// The driver on a vehicle that goes where its belts say (no slip, no lag: speed the
    /// mean of the belts, yaw rate their difference over the gauge), stepped at 1 ms until
    /// it is done, takes the least time: to 0.1 % on straight legs and turns in place (the
    /// ramps are taken a·dt a step, the pure pursuit settles after each turn), to 1 % on
    /// lanes joined by arcs (cut inside their radius, which shortens them).
    #[test]
    fn a_vehicle_that_does_not_slip_takes_the_least_time() {
        let gauge = 1.2f32;
        let cases = [
            (
                Route::Waypoints(vec![[0.0, 0.0], [8.0, 0.0], [8.0, 6.0], [2.0, 6.0]]),
                0.001,
            ),
            (Route::Lanes(lanes(LaneTurn::InPlace)), 0.001),
            (Route::Lanes(lanes(LaneTurn::Arc)), 0.01),
        ];
        for (route, tol) in cases {
            let p = driving(route);
            let mut d = Driver::new(&p, gauge);
            let start = d.path.points[0];
            let mut q = Pose {
                pos: start,
                yaw: d.path.tangent(0).to_angle(),
                yaw_rate: 0.0,
            };
            let dt = 1e-3f32;
            let mut t = 0.0f64;
            while !d.done() && t < 1000.0 {
                let b = d.step(q, dt).belt_mps;
                let v = 0.5 * (b[0] + b[1]);
                q.yaw_rate = (b[1] - b[0]) / gauge;
                q.yaw += q.yaw_rate * dt;
                q.pos += v * Vec2::new(q.yaw.cos(), q.yaw.sin()) * dt;
                t += dt as f64;
            }
            let least = d.least_time_s() as f64;
            assert!(d.done(), "{:?}: not done in {t} s", p.route);
            assert!(
                (t - least).abs() <= tol * least,
                "{:?}: driven in {t:.3} s, least {least:.3} s",
                p.route
            );
        }
    }

    #[test]
    fn nearest_points_are_signed_left_positive() {
        let p = Path::from_waypoints(&[[0.0, 0.0], [10.0, 0.0]], 60.0);
        let (s, d, _) = p.nearest(Vec2::new(3.0, 0.5), 0.0, 10.0);
        assert!((s - 3.0).abs() < 1e-6 && (d - 0.5).abs() < 1e-6);
        let (_, d, _) = p.nearest(Vec2::new(3.0, -0.25), 0.0, 10.0);
        assert!((d + 0.25).abs() < 1e-6);
    }
}
