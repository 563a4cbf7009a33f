//! The rigid vehicle on the CPU: a 6-DOF chassis with 2…8 track frames, each on a revolute
//! pitch hinge through its centre (soft stops beyond ±limit) or fixed, driven by sprocket
//! schedules, loaded by the soil wrenches from the grid and by external loads.
//!
//! Integration is semi-implicit (symplectic) Euler at the scene's dt: velocities first,
//! then positions with the new velocities; body rotation by Euler's equations in the body
//! frame with a unit-quaternion update. Track frames carry only their pitch inertia
//! about the hinge (their mass is in the chassis mass): a hinge passes the soil force and
//! the moment components off its axis to the chassis; the axial moment turns the track.

pub mod implicit;
pub mod motor;
mod schedule;

pub use motor::Motor;
pub use schedule::Schedule;

use glam::{DVec3, Quat, Vec3};

use crate::footprint::{Footprint, FootprintPose, FootprintShape};
use crate::grid::{GridSpec, InitialSurface};
use crate::params::VehicleParams;
use crate::scene::{FootprintMode, HingeKind, InternalResistance, Side, SprocketEnd};
use crate::wrench::Wrench;

/// One track's joint state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hinge {
    /// Pitch of the track relative to the chassis [rad], nose up > 0.
    pub angle: f32,
    /// Its rate [rad/s].
    pub rate: f32,
}

/// Kinematics of one track at the current state.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrackKin {
    /// Centre of the lower run's bottom (world) [m].
    pub center: Vec3,
    /// Hinge point (world) [m].
    pub hinge: Vec3,
    /// Forward axis of the track (world).
    pub forward: Vec3,
    /// Belt speed [m/s].
    pub v_belt: f32,
    /// Slip (v_belt − v_ground)/v_belt [-], 0 without belt speed.
    pub slip: f32,
    /// Ground speed of the track's centre along its horizontal forward axis [m/s].
    pub v_ground: f32,
    /// Absolute pitch [rad], nose up > 0.
    pub pitch: f32,
}

/// External loads of one step (for the outputs).
#[derive(Clone, Copy, Debug, Default)]
pub struct Loads {
    /// Internal resistance magnitude [N].
    pub internal_n: f32,
    /// Water drag magnitude [N].
    pub water_n: f32,
    /// The tow's pull on the vehicle against +x, the constant tow and the tow spring
    /// together (`[vehicle.loads]`) [N]: > 0 when it holds the vehicle back.
    pub tow_n: f32,
}

/// The vehicle's state and fixed data.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// Resolved scene data.
    pub spec: VehicleParams,
    /// CG position (world) [m].
    pub pos: Vec3,
    /// Orientation body → world.
    pub rot: Quat,
    /// CG velocity (world) [m/s].
    pub vel: Vec3,
    /// Angular velocity in the body frame [rad/s].
    pub omega_b: Vec3,
    /// Track joints.
    pub hinges: Vec<Hinge>,
    /// Belt travel of each track so far [m].
    pub belt_travel: Vec<f32>,
    shapes: Vec<FootprintShape>,
    pitch_inertia: Vec<f32>,
    inertia: Vec3,
    schedules: [Schedule; 2],
    /// Sprocket speeds [rad/s] set from outside (a controller in the loop), per side
    /// [left, right]; `None`: the path's driver, else the scene's schedule.
    pub drive_override: [Option<f32>; 2],
    /// Sprocket speeds [rad/s] the path's driver commands, per side [left, right].
    pub path_command: Option<[f32; 2]>,
    /// The motors [left, right] when the scene has `[vehicle.motor]`.
    pub motors: Option<[Motor; 2]>,
    /// Sprocket radius of each side [left, right] (its first track's) [m].
    pub side_radius_m: [f32; 2],
    /// Effective weight (gravity − buoyancy) [N].
    pub weight_n: f32,
}

/// Each track's footprint shape (its contact body on a terrain): its straight run, width,
/// wheel radii at its ends (none with `vehicle.footprint = "flat"`), grousers and trapezoid.
pub fn track_shapes(spec: &VehicleParams) -> Vec<FootprintShape> {
    spec.tracks
        .iter()
        .map(|t| {
            let (rf, rr) = match t.sprocket {
                SprocketEnd::Rear => (t.idler_radius_m, t.sprocket_radius_m),
                SprocketEnd::Front => (t.sprocket_radius_m, t.idler_radius_m),
            };
            let flat = spec.footprint == FootprintMode::Flat;
            FootprintShape {
                length: t.length_m,
                width: t.width_m,
                r_front: if flat { 0.0 } else { rf },
                r_rear: if flat { 0.0 } else { rr },
                grouser_h: t.grouser_h_m,
                side_shear: t.side_shear,
                grousers: spec.grousers.then_some((t.plate_pitch_m, t.grouser_t_m)),
                trapezoid: (t.trapezoid_end_m > 0.0 && t.trapezoid_rise_m > 0.0)
                    .then_some((t.trapezoid_end_m, t.trapezoid_rise_m)),
            }
        })
        .collect()
}

impl Vehicle {
    /// Place the vehicle with its lower runs level on the original surface at its start point;
    /// with `start` touching and discrete grousers (`vehicle.grousers`), higher by the
    /// tallest grouser, so that the grouser tips touch it (without discrete grousers the
    /// lower run is the tips' level).
    pub fn new(
        spec: &VehicleParams,
        surface: &InitialSurface,
        grid: &GridSpec,
        start: crate::params::Start,
    ) -> Self {
        let shapes = track_shapes(spec);
        let pitch_inertia = spec.tracks.iter().map(|t| t.pitch_inertia_kgm2).collect();
        let inertia = Vec3::from(spec.inertia_kgm2);
        let [x, y] = spec.start_m;
        let tips = if start == crate::params::Start::Touching && spec.grousers {
            spec.tracks
                .iter()
                .map(|t| t.grouser_h_m)
                .fold(0.0, f32::max)
        } else {
            0.0
        };
        let z = surface.height(x, y, grid) + spec.cg_height_m + tips;
        Vehicle {
            spec: spec.clone(),
            pos: Vec3::new(x, y, z),
            rot: Quat::from_rotation_z(spec.start_yaw_deg.to_radians()),
            vel: Vec3::ZERO,
            omega_b: Vec3::ZERO,
            hinges: vec![Hinge::default(); spec.tracks.len()],
            belt_travel: vec![0.0; spec.tracks.len()],
            shapes,
            pitch_inertia,
            inertia,
            schedules: [
                Schedule::new(&spec.drive_left),
                Schedule::new(&spec.drive_right),
            ],
            drive_override: [None; 2],
            path_command: None,
            motors: spec.motor.map(|_| [Motor::default(); 2]),
            side_radius_m: [Side::Left, Side::Right].map(|side| {
                spec.tracks
                    .iter()
                    .find(|t| t.side == side)
                    .map(|t| t.sprocket_radius_m)
                    .unwrap_or(1.0)
            }),
            weight_n: spec.weight_n,
        }
    }

    /// Distance between the left and the right tracks' centre lines [m]
    /// ([`VehicleParams::gauge_m`]).
    pub fn gauge_m(&self) -> f32 {
        self.spec.gauge_m()
    }

    /// The sprocket speed side `side` is commanded at `t` [rad/s] (0 during settle): the
    /// override when one is set, else the path's driver, else the scene's schedule.
    pub fn command_omega(&self, side: usize, t: f32) -> f32 {
        if t < 0.0 {
            return 0.0;
        }
        match (self.drive_override[side], self.path_command) {
            (Some(w), _) => w,
            (None, Some(c)) => c[side],
            (None, None) => self.schedules[side].omega(t),
        }
    }

    fn side(&self, k: usize) -> usize {
        match self.spec.tracks[k].side {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// Sprocket angular velocity of track `k` at `t` [rad/s] (0 during settle, t < 0): its
    /// side's motor's speed with `[vehicle.motor]`, else the commanded speed
    /// ([`Vehicle::command_omega`]).
    pub fn sprocket_omega(&self, k: usize, t: f32) -> f32 {
        if t < 0.0 {
            return 0.0;
        }
        let side = self.side(k);
        match &self.motors {
            Some(m) => m[side].omega,
            None => self.command_omega(side, t),
        }
    }

    /// World angular velocity of the chassis.
    pub fn omega_world(&self) -> Vec3 {
        self.rot * self.omega_b
    }

    fn track_rot(&self, k: usize) -> Quat {
        self.rot * Quat::from_rotation_y(-self.hinges[k].angle)
    }

    /// The first track whose lower run no longer faces the ground (its normal level or
    /// pointing up: the vehicle rolled or pitched over), with the angle [rad] between that
    /// normal and the vertical. The poses' pitch and roll (arcsines, within ±90°) cannot
    /// show it: a track upside down reads as level.
    pub fn turned_over(&self) -> Option<(usize, f32)> {
        (0..self.spec.tracks.len()).find_map(|k| {
            let up = (self.track_rot(k) * Vec3::Z).z;
            (up <= 0.0).then(|| (k, up.clamp(-1.0, 1.0).acos()))
        })
    }

    /// Kinematics of track `k` at time `t`.
    pub fn kin(&self, k: usize, t: f32) -> TrackKin {
        let tr = &self.spec.tracks[k];
        let hinge = self.pos + self.rot * Vec3::from(tr.mount_m);
        let q = self.track_rot(k);
        let up = q * Vec3::Z;
        let forward = q * Vec3::X;
        let center = hinge - up * tr.hinge_height_m;
        let v_belt = tr.sprocket_radius_m * self.sprocket_omega(k, t);
        let vc = self.point_velocity(k, center);
        let fh = Vec3::new(forward.x, forward.y, 0.0).normalize_or_zero();
        let v_ground = vc.dot(fh);
        let slip = if v_belt.abs() > 1e-3 {
            (v_belt - v_ground) / v_belt
        } else {
            0.0
        };
        TrackKin {
            center,
            hinge,
            forward,
            v_belt,
            slip,
            v_ground,
            pitch: forward.z.clamp(-1.0, 1.0).asin(),
        }
    }

    fn track_omega(&self, k: usize) -> Vec3 {
        self.omega_world() - self.hinges[k].rate * (self.rot * Vec3::Y)
    }

    fn point_velocity(&self, k: usize, p: Vec3) -> Vec3 {
        let hinge = self.pos + self.rot * Vec3::from(self.spec.tracks[k].mount_m);
        let w = self.omega_world();
        self.vel + w.cross(hinge - self.pos) + self.track_omega(k).cross(p - hinge)
    }

    /// Each track's footprint shape (its contact body on the terrain).
    pub fn shapes(&self) -> &[FootprintShape] {
        &self.shapes
    }

    /// Each track's state at time `t`: where its lower run is and how it moves (its contact
    /// body's state on the terrain).
    pub fn poses(&self, t: f32) -> Vec<FootprintPose> {
        (0..self.spec.tracks.len())
            .map(|k| {
                let kin = self.kin(k, t);
                let q = self.track_rot(k);
                let lateral = q * Vec3::Y;
                FootprintPose {
                    center: kin.center,
                    yaw: kin.forward.y.atan2(kin.forward.x),
                    pitch: kin.pitch,
                    roll: lateral.z.clamp(-1.0, 1.0).asin(),
                    velocity: self.point_velocity(k, kin.center),
                    omega: self.track_omega(k),
                    v_belt: kin.v_belt,
                    slip: kin.slip,
                    belt_phase: self.belt_travel[k],
                }
            })
            .collect()
    }

    /// The footprints of all tracks at time `t` (their shapes in their states).
    pub fn footprints(&self, t: f32) -> Vec<Footprint> {
        self.shapes
            .iter()
            .zip(self.poses(t))
            .map(|(shape, pose)| Footprint::new(shape, &pose))
            .collect()
    }

    /// Body pitch [rad], nose up > 0.
    pub fn pitch(&self) -> f32 {
        (self.rot * Vec3::X).z.clamp(-1.0, 1.0).asin()
    }
    /// Body roll [rad], left side up > 0.
    pub fn roll(&self) -> f32 {
        (self.rot * Vec3::Y).z.clamp(-1.0, 1.0).asin()
    }
    /// Heading [rad].
    pub fn yaw(&self) -> f32 {
        let f = self.rot * Vec3::X;
        f.y.atan2(f.x)
    }

    /// Advance one step under the soil wrenches `w` (one per track, at time `t`).
    /// `gravity` scales the weight (settle ramp). `settle_tau` > 0 adds viscous damping of
    /// every degree of freedom with that time constant (2·m/τ, 2·I/τ): used during settle
    /// only, so the vehicle creeps into equilibrium instead of overshooting into plastic
    /// soil that would never give the overshoot back. Returns the external loads applied.
    pub fn step(&mut self, w: &[Wrench], t: f32, dt: f32, gravity: f32, settle_tau: f32) -> Loads {
        let spec = &self.spec;
        let mut force = Vec3::ZERO;
        let mut torque = Vec3::ZERO; // world, about the CG
        let g = spec.gravity_mps2;
        if !spec.weight_given && spec.buoyancy_volume_m3 > 0.0 {
            force.z -= spec.mass_kg * g * gravity;
            let fb = Vec3::Z * (spec.buoyancy_volume_m3 * spec.water_density_kg_m3 * g * gravity);
            force += fb;
            torque += (self.rot * Vec3::from(spec.buoyancy_center_m)).cross(fb);
        } else {
            force.z -= self.weight_n * gravity;
        }
        let axis = self.rot * Vec3::Y;
        let mut hinge_acc = vec![0.0f32; self.hinges.len()];
        // The tracks' kinematics at the step's start, for the loads and the implicit step.
        let kins: Vec<TrackKin> = (0..w.len()).map(|k| self.kin(k, t)).collect();
        for (k, wr) in w.iter().enumerate() {
            let kin = kins[k];
            let m_h = wr.moment + (kin.center - kin.hinge).cross(wr.force);
            force += wr.force;
            torque += (kin.hinge - self.pos).cross(wr.force);
            let tr = &spec.tracks[k];
            match tr.hinge {
                HingeKind::Fixed => torque += m_h,
                HingeKind::Rotatable => {
                    let m_axis = m_h.dot(axis);
                    let h = self.hinges[k];
                    let lim = tr.limit_deg.to_radians();
                    let over = if h.angle > lim {
                        h.angle - lim
                    } else if h.angle < -lim {
                        h.angle + lim
                    } else {
                        0.0
                    };
                    let mut joint = -tr.hinge_damping_nms_rad * h.rate;
                    if over != 0.0 {
                        joint +=
                            -tr.stop_stiffness_nm_rad * over - tr.stop_damping_nms_rad * h.rate;
                    }
                    // Nose-up angle turns about −axis; the joint torque acts back on the chassis.
                    hinge_acc[k] = (-m_axis + joint) / self.pitch_inertia[k];
                    torque += m_h - m_axis * axis + joint * axis;
                }
            }
        }
        // External loads.
        let vh = Vec3::new(self.vel.x, self.vel.y, 0.0);
        let speed = vh.length();
        let v0 = spec.v0_mps;
        let rin = match spec.internal_resistance {
            InternalResistance::Constant => spec.ci * self.weight_n,
            InternalResistance::Velocity => {
                let c = (8.0 - 2.94 * (-(speed / v0 - 1.0)).exp()) / 100.0;
                c.clamp(0.0, 0.08) * self.weight_n
            }
        } * gravity;
        // Smoothed sign: resistance vanishes at rest instead of chattering.
        let rin_now = rin * (speed / 0.01).tanh();
        if speed > 0.0 {
            force -= vh / speed * rin_now;
        }
        let cur = Vec3::new(spec.current_mps[0], spec.current_mps[1], 0.0);
        let vrel = vh - cur;
        let drag = 0.5
            * spec.drag_cd
            * spec.water_density_kg_m3
            * spec.frontal_area_m2
            * vrel.length_squared();
        if vrel.length() > 0.0 {
            force -= vrel.normalize() * drag;
        }
        let l = &spec.loads;
        force += Vec3::from(l.constant_n);
        let hitch = self.rot * Vec3::from(l.hitch_m);
        let mut tow = Vec3::from(l.tow_n);
        if l.tow_spring_n_m > 0.0 {
            tow.x += -l.tow_spring_n_m * (self.pos.x + hitch.x - l.tow_anchor_x_m);
        }
        force += tow;
        torque += hitch.cross(tow);
        let damp = if settle_tau > 0.0 {
            2.0 / settle_tau
        } else {
            0.0
        };
        force -= self.vel * (damp * spec.mass_kg);
        // Integrate (semi-implicit Euler), the chassis velocities implicit in the tracks'
        // shear (`implicit_increments`).
        let i = self.inertia;
        let wb = self.omega_b;
        let tb = self.rot.inverse() * torque - wb * i * damp;
        let wdot = (tb - wb.cross(i * wb)) / i;
        let (dv, dw) = self.implicit_increments(
            w,
            &kins,
            force / spec.mass_kg * dt,
            self.rot * (wdot * dt),
            dt,
        );
        self.vel += dv;
        self.pos += self.vel * dt;
        self.omega_b += self.rot.inverse() * dw;
        let dq = Quat::from_scaled_axis(self.omega_b * dt);
        self.rot = (self.rot * dq).normalize();
        for k in 0..self.belt_travel.len() {
            let vb = self.spec.tracks[k].sprocket_radius_m * self.sprocket_omega(k, t);
            self.belt_travel[k] += vb * dt;
        }
        // The motors turn under their torque against the soil's thrust on their side's belts.
        // Within a step that thrust falls as the belt speeds up at the rate the grid's shear
        // states give (`Wrench::dfdv_along`: the elastic branch's k_e·dt, or the envelope's
        // slope where the cells yield), which the motors take implicitly (`Motor::step`).
        if let (Some(mp), true) = (self.spec.motor, t >= 0.0) {
            let mut load = [0.0f32; 2];
            let mut damping = [0.0f32; 2];
            for (k, wr) in w.iter().enumerate() {
                let r = self.spec.tracks[k].sprocket_radius_m;
                let side = self.side(k);
                load[side] += wr.thrust() * r;
                damping[side] += r * r * wr.dfdv_along;
            }
            let cmd = [self.command_omega(0, t), self.command_omega(1, t)];
            if let Some(m) = self.motors.as_mut() {
                for side in 0..2 {
                    m[side].step(&mp, cmd[side], load[side], damping[side], dt);
                }
            }
        }
        for (h, a) in self.hinges.iter_mut().zip(hinge_acc) {
            h.rate += (a - damp * h.rate) * dt;
            h.angle += h.rate * dt;
        }
        Loads {
            internal_n: rin_now,
            water_n: drag,
            tow_n: -tow.x,
        }
    }

    /// The velocity increments (Δv, Δω, world) of one step, implicit in the tracks' shear
    /// forces along and across each track (see [`implicit`]); `dv`, `dw` are the explicit
    /// ones, `kins` the tracks' kinematics at the step's start.
    fn implicit_increments(
        &self,
        w: &[Wrench],
        kins: &[TrackKin],
        dv: Vec3,
        dw: Vec3,
        dt: f32,
    ) -> (Vec3, Vec3) {
        let tracks: Vec<implicit::TrackShear> = w
            .iter()
            .enumerate()
            .filter(|(_, wr)| wr.dfdv_along > 0.0 || wr.dfdv_across > 0.0)
            .map(|(k, wr)| {
                let kin = kins[k];
                let q = self.track_rot(k);
                implicit::TrackShear {
                    rel: (kin.center - self.pos).as_dvec3(),
                    forward: kin.forward.as_dvec3(),
                    lateral: (q * Vec3::Y).as_dvec3(),
                    along: wr.dfdv_along as f64,
                    across: wr.dfdv_across as f64,
                }
            })
            .collect();
        let r = glam::DMat3::from_quat(self.rot.as_dquat());
        let inertia = r * glam::DMat3::from_diagonal(self.inertia.as_dvec3()) * r.transpose();
        let (dv, dw) = (dv.as_dvec3(), dw.as_dvec3());
        let u = implicit::increments(
            self.spec.mass_kg as f64,
            inertia,
            [dv.x, dv.y, dv.z, dw.x, dw.y, dw.z],
            dt as f64,
            &tracks,
        );
        (
            DVec3::new(u[0], u[1], u[2]).as_vec3(),
            DVec3::new(u[3], u[4], u[5]).as_vec3(),
        )
    }

    /// Whether every state value is finite and the speeds are physical.
    pub fn is_sane(&self) -> bool {
        let ok = |v: Vec3| v.is_finite() && v.length() < 1.0e3;
        ok(self.pos)
            && ok(self.vel)
            && ok(self.omega_b)
            && self.rot.is_finite()
            && self
                .hinges
                .iter()
                .all(|h| h.angle.is_finite() && h.rate.abs() < 1.0e3)
            && self
                .motors
                .iter()
                .flatten()
                .all(|m| m.omega.is_finite() && m.omega.abs() < 1.0e4)
    }
}
