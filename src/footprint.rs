//! Rigid track footprints: the bottom profile the contact kernel presses into the grid,
//! and the CPU twins of `profile_bottom` / `eval_cell` from `shaders/soil.wgsl`.

use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3};

use crate::grid::{Cell, F_IN_CONTACT, F_SHEARED_PREV, PASS_MASK};
use crate::soil::{self, SoilGpu};

/// Capped 1/n_z on steep arc ends (see `MIN_NZ` in soil.wgsl).
pub const MIN_NZ: f32 = 0.3;
const BIG: f32 = 1.0e30;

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
    /// Padding.
    pub pad0: f32,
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
            pad0: 0.0,
        }
    }

    /// World-space horizontal bounding box (xmin, xmax, ymin, ymax) of everything the
    /// footprint can touch, padded by `margin` [m].
    pub fn bounds(&self, margin: f32) -> (f32, f32, f32, f32) {
        let along = self.half_len * self.cos_pitch.abs() + self.r_front.max(self.r_rear);
        let lat = self.half_width;
        let ex = along * self.cos_yaw.abs() + lat * self.sin_yaw.abs() + margin;
        let ey = along * self.sin_yaw.abs() + lat * self.cos_yaw.abs() + margin;
        (self.cx - ex, self.cx + ex, self.cy - ey, self.cy + ey)
    }
}

/// Result of evaluating one cell against one footprint (twin of `struct Eval`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Eval {
    /// The cell is pressed (p > 0).
    pub hit: bool,
    /// Pressed, or a pass under way with the grousers still in the soil (gap < h_g).
    pub engaged: bool,
    /// Compression sinkage below the slip-lowered original surface [m].
    pub zc: f32,
    /// Track bottom height at the cell [m].
    pub bottom: f32,
    /// Normal pressure [Pa].
    pub p: f32,
    /// Shear stress [Pa].
    pub tau: f32,
    /// Loaded horizontal area [m²].
    pub area: f32,
    /// Unit bottom normal (up).
    pub n: Vec3,
    /// Tangential slip velocity of the track relative to the soil [m/s].
    pub vs: Vec3,
    /// Shear displacement after this step [m].
    pub j: Vec2,
    /// Along-track horizontal coordinate [m], ≥ 0 in the front half.
    pub d: f32,
    /// Cell point relative to the footprint centre [m].
    pub rel: Vec3,
}

/// Twin of `profile_bottom` in soil.wgsl: (height above cz, normal along, normal up, along coverage).
pub fn profile_bottom(fp: &Footprint, d: f32, h: f32) -> [f32; 4] {
    let ct = fp.cos_pitch;
    let st = fp.sin_pitch;
    let seg = fp.half_len * ct;
    let r_end = if d >= 0.0 { fp.r_front } else { fp.r_rear };
    let mut cov = 1.0f32;
    if r_end <= 0.0 {
        cov = ((seg - d.abs()) / h + 0.5).clamp(0.0, 1.0);
    }
    let mut best = BIG;
    let mut na = 0.0f32;
    let mut nu = 1.0f32;
    if d.abs() <= seg || (r_end <= 0.0 && cov > 0.0) {
        best = d * st / ct;
        na = -st;
        nu = ct;
        let xr = (d / ct).abs() - (fp.half_len - fp.trap_len);
        if fp.trap_len > 0.0 && xr > 0.0 {
            let slope = fp.trap_rise / fp.trap_len
                * if d > 0.0 {
                    1.0
                } else if d < 0.0 {
                    -1.0
                } else {
                    0.0
                };
            best += xr.min(fp.trap_len) * slope.abs() * ct;
            let nl = 1.0 / (1.0 + slope * slope).sqrt();
            na = (-slope * ct - st) * nl;
            nu = (-slope * st + ct) * nl;
        }
        if fp.grouser_pitch > 0.0 {
            let q = (d / ct + fp.belt_phase) / fp.grouser_pitch;
            let g = (q - q.floor()) * fp.grouser_pitch;
            if g < fp.grouser_t {
                best -= fp.grouser_h;
            }
        }
    }
    for (r, sign) in [(fp.r_front, 1.0f32), (fp.r_rear, -1.0f32)] {
        if r > 0.0 {
            let rz = r + fp.trap_rise;
            let dc = sign * fp.half_len * ct - rz * st;
            let hc = sign * fp.half_len * st + rz * ct;
            let q = d - dc;
            if q.abs() < r {
                let hh = hc - (r * r - q * q).sqrt();
                if hh < best {
                    best = hh;
                    na = -q / r;
                    nu = (hc - hh) / r;
                }
            }
        }
    }
    [best, na, nu, cov]
}

/// Twin of `eval_cell` in soil.wgsl: evaluate cell `c` at world (x, y), changing nothing.
pub fn eval_cell(s: &SoilGpu, fp: &Footprint, c: &Cell, x: f32, y: f32, h: f32, dt: f32) -> Eval {
    let mut e = Eval {
        bottom: BIG,
        n: Vec3::Z,
        ..Default::default()
    };
    let dx = x - fp.cx;
    let dy = y - fp.cy;
    let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
    let sl = -dx * fp.sin_yaw + dy * fp.cos_yaw;
    e.d = d;
    let cov_s = ((fp.half_width - sl.abs()) / h + 0.5).clamp(0.0, 1.0);
    if cov_s <= 0.0 {
        return e;
    }
    let pb = profile_bottom(fp, d, h);
    if pb[0] >= BIG || pb[3] <= 0.0 {
        return e;
    }
    let bottom = fp.cz + pb[0] + sl * fp.tan_roll;
    let base = c.z0 - c.ss;
    let zc = base - bottom;
    let passes = c.flags & PASS_MASK;
    let new_pass = c.flags & F_IN_CONTACT == 0;
    let earlier_passes = if new_pass {
        passes
    } else {
        passes.wrapping_sub(1)
    };
    let p = soil::cell_pressure(
        s,
        fp.bekker_b,
        fp.hyd_diam,
        c.z1,
        c.p1,
        zc,
        earlier_passes > 0,
    );
    if p <= 0.0 {
        let gap = soil::rebound_sinkage(s, c.z1) - zc;
        if new_pass || gap >= fp.grouser_h {
            return e;
        }
    } else {
        e.hit = true;
        e.area = h * h * cov_s * pb[3];
    }
    e.engaged = true;
    e.zc = zc;
    e.bottom = bottom;
    e.p = p.max(0.0);
    let uh = Vec3::new(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = Vec3::new(-fp.sin_yaw, fp.cos_yaw, 0.0);
    e.n = (pb[1] * uh + pb[2] * Vec3::Z - pb[2] * fp.tan_roll * vh).normalize();
    let t = pb[2] * uh - pb[1] * Vec3::Z;
    e.rel = Vec3::new(dx, dy, bottom - fp.cz);
    let vframe = Vec3::new(fp.vx, fp.vy, fp.vz) + Vec3::new(fp.wx, fp.wy, fp.wz).cross(e.rel);
    let vbp = vframe - fp.v_belt * t;
    e.vs = vbp - vbp.dot(e.n) * e.n;
    let j0 = if new_pass {
        Vec2::ZERO
    } else {
        Vec2::new(c.jx, c.jy)
    };
    let src = Vec2::new(e.vs.x, e.vs.y) * dt;
    if fp.v_belt.abs() > 1.0e-6 {
        let sgn = fp.v_belt.signum();
        let a = fp.v_belt.abs() - sgn * vframe.dot(t);
        let xr = fp.half_len * fp.cos_pitch - sgn * d;
        let mut xb = xr;
        if xr < 0.5 * h {
            xb = (0.5 * (xr + 0.5 * h)).max(0.05 * h);
        }
        if a >= 0.0 {
            e.j = (j0 + src) / (1.0 + a * dt / xb);
        } else {
            e.j = j0 + src - j0 * (a * dt / xb);
        }
    } else {
        e.j = j0 + src;
    }
    let mut residual = c.flags & F_SHEARED_PREV != 0;
    if new_pass {
        residual = c.jmax >= s.sheared_after_m && passes > 0;
    }
    residual = residual && s.residual_on_sheared == 1;
    if e.hit {
        e.tau = soil::shear_stress(s, e.j.length(), p, residual);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fp(trapezoid: Option<(f32, f32)>, r: f32) -> Footprint {
        let shape = FootprintShape {
            length: 1.4,
            width: 0.5,
            r_front: r,
            r_rear: r,
            grouser_h: 0.0,
            side_shear: false,
            grousers: None,
            trapezoid,
        };
        Footprint::new(&shape, &FootprintPose::default())
    }

    #[test]
    fn trapezoid_ends_rise_linearly_and_tilt_the_normal() {
        let f = fp(Some((0.2, 0.03)), 0.2);
        let h = 0.01;
        assert_eq!(profile_bottom(&f, 0.0, h)[0], 0.0);
        assert_eq!(profile_bottom(&f, 0.45, h)[0], 0.0);
        let mid = profile_bottom(&f, 0.6, h);
        assert!(
            (mid[0] - 0.015).abs() < 1e-6,
            "half way up the raised end: {mid:?}"
        );
        let nl = 1.0 / 1.0225f32.sqrt();
        assert!(
            (mid[1] + 0.15 * nl).abs() < 1e-5 && (mid[2] - nl).abs() < 1e-5,
            "front end leans back: {mid:?}"
        );
        let rear = profile_bottom(&f, -0.6, h);
        assert!((rear[0] - 0.015).abs() < 1e-6 && rear[1] > 0.0);
        // The wheel sits on the raised end: its lowest point is at the rise.
        assert!((profile_bottom(&f, 0.7, h)[0] - 0.03).abs() < 1e-5);
        assert!(profile_bottom(&f, 0.8, h)[0] > 0.03);
        // Without the trapezoid the run is straight to its ends.
        assert_eq!(profile_bottom(&fp(None, 0.2), 0.6, h)[0], 0.0);
    }
}
