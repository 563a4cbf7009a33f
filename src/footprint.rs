//! Rigid track footprints: the kernel record (Pod, mirrored in WGSL), the shape of a
//! track's or plate's bottom in its own frame, and its pose. The per-cell evaluation
//! against a footprint lives with the other soil.wgsl twins in [`crate::cpu::soil`].

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// Speed scale of the passive face force's regularisation [m/s]: the force is
/// σp·tanh(v/0.01 m/s), full strength above a few cm/s and zero at rest, so a vehicle at
/// rest never sees it flip sign between steps.
pub const PASSIVE_V_REG_MPS: f32 = 0.01;

/// One rigid footprint (a track's lower run with its end arcs, or a plate), 120 bytes.
///
/// Kept in sync with `struct Footprint` in `shaders/soil.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Footprint {
    /// Centre of the lower run's bottom, world x [m].
    pub cx: f32,
    /// Centre, world y [m].
    pub cy: f32,
    /// Centre, world z [m].
    pub cz: f32,
    /// cos(yaw).
    pub cos_yaw: f32,
    /// sin(yaw).
    pub sin_yaw: f32,
    /// cos(pitch); pitch > 0 is nose up.
    pub cos_pitch: f32,
    /// sin(pitch).
    pub sin_pitch: f32,
    /// tan(roll): lateral slope of the bottom, roll > 0 raises the left (+y) side.
    pub tan_roll: f32,
    /// Half the straight lower run [m].
    pub half_len: f32,
    /// Half the width [m].
    pub half_width: f32,
    /// Radius of the front wheel (idler or sprocket) [m]; 0 = vertical end.
    pub r_front: f32,
    /// Radius of the rear wheel [m]; 0 = vertical end.
    pub r_rear: f32,
    /// Smaller dimension of the loaded area, Bekker's b [m].
    pub bekker_b: f32,
    /// Hydraulic diameter 2Lb/(L + b) for the peat model [m].
    pub hyd_diam: f32,
    /// Belt speed relative to the frame [m/s]; > 0 drives forward.
    pub v_belt: f32,
    /// Track slip [-] (used by Reece slip sinkage).
    pub slip: f32,
    /// Velocity of the centre, x [m/s].
    pub vx: f32,
    /// Velocity of the centre, y [m/s].
    pub vy: f32,
    /// Velocity of the centre, z [m/s].
    pub vz: f32,
    /// Angular velocity, x [rad/s].
    pub wx: f32,
    /// Angular velocity, y [rad/s].
    pub wy: f32,
    /// Angular velocity, z [rad/s].
    pub wz: f32,
    /// Grouser height h_g [m].
    pub grouser_h: f32,
    /// Shear width factor: (b + 2·h_g)/b with grouser side faces, else 1.
    pub shear_width_factor: f32,
    /// Plate pitch of discrete grousers on the lower run [m]; 0 = smooth belt.
    pub grouser_pitch: f32,
    /// Grouser thickness [m].
    pub grouser_t: f32,
    /// Belt travel [m]: grousers sit where (x' + phase) mod pitch < thickness.
    pub belt_phase: f32,
    /// Length of each raised end of a trapezoid lower run [m]; 0 = straight.
    pub trap_len: f32,
    /// Rise of the lower run at its ends [m].
    pub trap_rise: f32,
    /// Gain of the passive face force (`passive_face`): tanh(v_along / [`PASSIVE_V_REG_MPS`])
    /// of the centre's along-track speed, set by [`Footprint::new`]; its sign picks the
    /// leading face, and a settling vehicle sets it to 0 (no bulldozing while it settles).
    pub passive_gain: f32,
    /// Soil flow: this step's deposit on the band cells [m], flow_fraction · displaced
    /// volume / band area from the step's reduction (set by the grid before its flow
    /// kernels; 0 otherwise).
    pub deposit_m: f32,
    /// A belt lower run (docs/physics.md, "Track systems"): the number of nodes of its
    /// height profile in the low 16 bits (0: a rigid run), the footprint's index in the
    /// step's list (its place in `BELT_H` and the belt rows) above them; set by the grid.
    /// The struct stays 128 bytes: a uniform array's stride is a multiple of 16.
    pub belt: u32,
}

/// Geometry of a footprint in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootprintShape {
    /// Length of the straight lower run L [m].
    pub length: f32,
    /// Width b [m].
    pub width: f32,
    /// Front wheel radius [m] (0: vertical end, as a plate or the "flat" footprint).
    pub r_front: f32,
    /// Rear wheel radius [m].
    pub r_rear: f32,
    /// Grouser height [m].
    pub grouser_h: f32,
    /// Count the two grouser side faces in the shear width.
    pub side_shear: bool,
    /// Discrete grousers: (plate pitch, grouser thickness) [m]; `None` = smooth belt.
    pub grousers: Option<(f32, f32)>,
    /// Trapezoid lower run: (length of each raised end, rise at the ends) [m]; `None` = straight.
    pub trapezoid: Option<(f32, f32)>,
}

/// Position and motion of a footprint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FootprintPose {
    /// Centre of the lower run's bottom [m].
    pub center: Vec3,
    /// Yaw [rad] (0: forward = +x).
    pub yaw: f32,
    /// Pitch [rad], nose up positive.
    pub pitch: f32,
    /// Roll [rad], left side up positive.
    pub roll: f32,
    /// Velocity of the centre [m/s].
    pub velocity: Vec3,
    /// Angular velocity [rad/s].
    pub omega: Vec3,
    /// Belt speed relative to the frame [m/s].
    pub v_belt: f32,
    /// Slip [-].
    pub slip: f32,
    /// Belt travel so far [m] (positions the discrete grousers).
    pub belt_phase: f32,
}

impl FootprintShape {
    /// A rigid flat plate `length × width` with vertical ends, no grousers, smooth bottom.
    pub fn plate(length: f32, width: f32) -> Self {
        FootprintShape {
            length,
            width,
            r_front: 0.0,
            r_rear: 0.0,
            grouser_h: 0.0,
            side_shear: false,
            grousers: None,
            trapezoid: None,
        }
    }
}

impl Footprint {
    /// Build the kernel record of `shape` at `pose`.
    pub fn new(shape: &FootprintShape, pose: &FootprintPose) -> Self {
        let (l, b) = (shape.length, shape.width);
        Footprint {
            cx: pose.center.x,
            cy: pose.center.y,
            cz: pose.center.z,
            cos_yaw: pose.yaw.cos(),
            sin_yaw: pose.yaw.sin(),
            cos_pitch: pose.pitch.cos(),
            sin_pitch: pose.pitch.sin(),
            tan_roll: pose.roll.tan(),
            half_len: 0.5 * l,
            half_width: 0.5 * b,
            r_front: shape.r_front,
            r_rear: shape.r_rear,
            bekker_b: l.min(b),
            hyd_diam: 2.0 * l * b / (l + b),
            v_belt: pose.v_belt,
            slip: pose.slip,
            vx: pose.velocity.x,
            vy: pose.velocity.y,
            vz: pose.velocity.z,
            wx: pose.omega.x,
            wy: pose.omega.y,
            wz: pose.omega.z,
            grouser_h: shape.grouser_h,
            shear_width_factor: if shape.side_shear && b > 0.0 {
                (b + 2.0 * shape.grouser_h) / b
            } else {
                1.0
            },
            grouser_pitch: shape.grousers.map_or(0.0, |g| g.0),
            grouser_t: shape.grousers.map_or(0.0, |g| g.1),
            belt_phase: pose.belt_phase,
            trap_len: shape.trapezoid.map_or(0.0, |t| t.0.min(0.5 * l)),
            trap_rise: shape.trapezoid.map_or(0.0, |t| t.1),
            passive_gain: ((pose.velocity.x * pose.yaw.cos() + pose.velocity.y * pose.yaw.sin())
                / PASSIVE_V_REG_MPS)
                .tanh(),
            deposit_m: 0.0,
            belt: 0,
        }
    }

    /// World-space horizontal bounding box (xmin, xmax, ymin, ymax) of everything the
    /// footprint can touch, padded by `margin` [m].
    pub fn bounds(&self, margin: f32) -> (f32, f32, f32, f32) {
        // As row_span in footprints.wgsl: the end circles' centres sit at
        // ±half_len·cos(pitch) − (r + trap_rise)·sin(pitch), radius r.
        let r = self.r_front.max(self.r_rear).max(0.0);
        let along =
            self.half_len * self.cos_pitch.abs() + (r + self.trap_rise) * self.sin_pitch.abs() + r;
        let lat = self.half_width;
        let ex = along * self.cos_yaw.abs() + lat * self.sin_yaw.abs() + margin;
        let ey = along * self.sin_yaw.abs() + lat * self.cos_yaw.abs() + margin;
        (self.cx - ex, self.cx + ex, self.cy - ey, self.cy + ey)
    }
}

/// A Xia track's shape (1.41 × 0.55 m, grousers 45 mm) with the given end radii and
/// trapezoid, for the unit tests of the bounds here and of `row_span`.
#[cfg(test)]
pub(crate) fn test_shape(
    r_front: f32,
    r_rear: f32,
    trapezoid: Option<(f32, f32)>,
) -> FootprintShape {
    FootprintShape {
        length: 1.41,
        width: 0.55,
        r_front,
        r_rear,
        grouser_h: 0.045,
        side_shear: false,
        grousers: None,
        trapezoid,
    }
}
