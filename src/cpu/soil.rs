//! CPU twins of the per-cell functions of `shaders/soil.wgsl` (the contact of a cell, the
//! passive face, the commit), one Rust function per WGSL function with the same name,
//! arguments and branches (tests/layout.rs checks that every WGSL function has its twin
//! here). The kernels' twins (`contact`, `commit`, `reduce`, `render`) call these exactly
//! where the WGSL kernels call theirs. The pressure–sinkage twins are in
//! [`super::pressure`], the shear's in [`super::shear`]; both are re-exported here.

use glam::{Vec2, Vec3};

use super::belt::belt_offset;
use crate::footprint::Footprint;
use crate::grid::{Cell, F_BOGGED, F_IN_CONTACT, F_SHEARED_PREV, PASS_MASK};
use crate::soil::{SoilGpu, PRESSURE_PEAT, SLIP_NONE};

/// Cap on 1/n_z on steep arc ends (kept in sync with `MIN_NZ` in soil.wgsl): the Bekker
/// law is a vertical-pressure law, so the reaction on an inclined element is p·A_h·n/n_z;
/// capping keeps a near-vertical arc end from producing unbounded horizontal force.
pub const MIN_NZ: f32 = 0.3;
/// "No bottom here" height (kept in sync with `BIG` in soil.wgsl).
pub const BIG: f32 = 1.0e30;
pub use crate::grid::PASSIVE_STRIP_CELLS;

pub use super::pressure::{
    cell_pressure, layered_pressure, rebound_sinkage, soil_at, soil_id, virgin_pressure,
};
pub use super::shear::{
    belt_distance, lift_stress, phi1, shear_envelope, shear_scale, shear_step, shear_stress,
    slip_sinkage_target,
};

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
    /// Loaded horizontal area [m²].
    pub area: f32,
    /// Unit bottom normal (up).
    pub n: Vec3,
    /// Tangential slip velocity of the track relative to the soil [m/s].
    pub vs: Vec3,
    /// Accumulated shear displacement after this step [m].
    pub j: f32,
    /// Shear state after this step (world x, y) [Pa]: what the cell keeps.
    pub st: Vec2,
    /// Tangential stress of the soil on the track this step [Pa]: the state plus damping.
    pub sf: Vec3,
    /// Unit direction of the trial stress (the yield's direction).
    pub sdir: Vec3,
    /// −∂|stress|/∂(slip velocity) along `sdir` within the step [Pa·s/m].
    pub k_par: f32,
    /// The same across `sdir` [Pa·s/m].
    pub k_perp: f32,
    /// Along-track horizontal coordinate [m], ≥ 0 in the front half.
    pub d: f32,
    /// Cell point relative to the footprint centre [m].
    pub rel: Vec3,
    /// The cell was loaded in an earlier pass.
    pub rut: bool,
    /// The earlier passes' compression front [m].
    pub z1s: f32,
    /// ss − zf: how far the base lies below the original surface [m].
    pub drop: f32,
    /// Advance of the compression front this step [m].
    pub dz1: f32,
    /// Slip sinkage after this step [m].
    pub ss: f32,
    /// Compression front after this step's slip sinkage, before loading [m].
    pub z1: f32,
    /// Pressure at `z1` [Pa].
    pub p1: f32,
}

/// Twin of `profile_bottom` in soil.wgsl: (height above cz, normal along, normal up, along
/// coverage); `belt` is the twin of `BELT_H` (read only for a footprint with a belt).
pub fn profile_bottom(fp: &Footprint, belt: &[f32], d: f32, h: f32) -> [f32; 4] {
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
        if fp.belt != 0 {
            let bo = belt_offset(belt, fp, d / ct);
            best += bo[0] * ct;
            let nl = 1.0 / (1.0 + bo[1] * bo[1]).sqrt();
            na = (-bo[1] * ct - st) * nl;
            nu = (-bo[1] * st + ct) * nl;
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

/// Twin of `eval_cell` in soil.wgsl: evaluate cell `c` at world (x, y), changing nothing
/// (`belt`: the twin of the kernels' `BELT_H`, empty where no footprint has a belt).
#[allow(clippy::too_many_arguments)]
pub fn eval_cell(
    s: &SoilGpu,
    fp: &Footprint,
    belt: &[f32],
    c: &Cell,
    x: f32,
    y: f32,
    h: f32,
    dt: f32,
) -> Eval {
    let mut e = Eval {
        bottom: BIG,
        n: Vec3::Z,
        ss: c.ss,
        z1: c.z1,
        p1: c.p1,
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
    let pb = profile_bottom(fp, belt, d, h);
    if pb[0] >= BIG || pb[3] <= 0.0 {
        return e;
    }
    let bottom = fp.cz + pb[0] + sl * fp.tan_roll;
    let passes = c.flags & PASS_MASK;
    let new_pass = c.flags & F_IN_CONTACT == 0;
    let earlier_passes = if new_pass {
        passes
    } else {
        passes.wrapping_sub(1)
    };
    let uh = Vec3::new(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = Vec3::new(-fp.sin_yaw, fp.cos_yaw, 0.0);
    let nrm = (pb[1] * uh + pb[2] * Vec3::Z - pb[2] * fp.tan_roll * vh).normalize();
    let t = pb[2] * uh - pb[1] * Vec3::Z;
    let rel = Vec3::new(dx, dy, bottom - fp.cz);
    let vframe = Vec3::new(fp.vx, fp.vy, fp.vz) + Vec3::new(fp.wx, fp.wy, fp.wz).cross(rel);
    let vbp = vframe - fp.v_belt * t;
    let vs = vbp - vbp.dot(nrm) * nrm;
    let (j0, s0) = if new_pass {
        (0.0, Vec2::ZERO)
    } else {
        (c.j, Vec2::new(c.sx, c.sy))
    };
    // The step carries the belt element's state by (f, g) (see the kernel).
    let mut f = 1.0f32;
    let mut g = 1.0f32;
    if fp.v_belt.abs() > 1.0e-6 {
        let sgn = fp.v_belt.signum();
        let a = fp.v_belt.abs() - sgn * vframe.dot(t);
        let xr = fp.half_len * fp.cos_pitch - sgn * d;
        let xb = belt_distance(xr, h);
        let x0 = belt_distance(xr - sgn * vframe.dot(uh) * dt, h);
        if a >= 0.0 {
            let dx = xb - x0;
            let u = dx / xb;
            let mut l = 1.0 + u * (0.5 + u * (1.0 / 3.0 + u * (0.25 + u * (0.2 + u / 6.0))));
            if u.abs() > 0.1 {
                l = -(1.0 - u).ln() / u;
            }
            let q = a * dt / xb * l;
            f = (-q).exp();
            g = l * phi1(-(q + u * l));
        } else {
            f = 1.0 - a * dt / xb;
        }
    }
    let jpl = j0 * f + Vec2::new(vs.x, vs.y).length() * dt * g;
    // Slip sinkage takes soil off the top before the track presses it; the compression
    // front keeps its height (see the kernel).
    let mut ss = c.ss;
    let mut z1 = c.z1;
    let mut p1 = c.p1;
    if s.slip_sinkage != SLIP_NONE {
        ss =
            c.ss.max(slip_sinkage_target(s, fp, jpl, c.z0 + c.zf - bottom));
        if ss > c.ss {
            z1 = (c.z1 - (ss - c.ss)).max(0.0);
            p1 = virgin_pressure(s, fp.bekker_b, fp.hyd_diam, z1);
        }
    }
    let zc = c.z0 - ss + c.zf - bottom;
    let p = cell_pressure(s, fp.bekker_b, fp.hyd_diam, z1, p1, zc, earlier_passes > 0);
    if p <= 0.0 {
        let gap = rebound_sinkage(s, z1) - zc;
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
    e.n = nrm;
    e.rel = rel;
    e.vs = vs;
    e.ss = ss;
    e.z1 = z1;
    e.p1 = p1;
    let mut residual = c.flags & F_SHEARED_PREV != 0;
    if new_pass {
        residual = (residual || c.j >= s.sheared_after_m) && passes > 0;
    }
    residual = residual && s.residual_on_sheared == 1;
    e.j = jpl;
    if e.hit {
        shear_step(&mut e, &soil_at(s, zc), s0, j0 * f, f, g, dt, residual);
    }
    e.rut = earlier_passes > 0;
    e.z1s = if new_pass { c.z1 } else { c.z1s };
    e.drop = ss - c.zf;
    if e.hit {
        e.dz1 = (zc - z1).max(0.0);
    }
    e
}

/// Twin of `struct Face` in soil.wgsl: a cell's share of the passive force on a leading face.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Face {
    /// Passive force on the track [N].
    pub f: Vec3,
    /// Its point of action relative to the footprint centre [m].
    pub rel: Vec3,
    /// Its part along the track axis [N] (< 0: resists forward motion).
    pub along: f32,
}

/// Twin of `passive_face` in soil.wgsl: Rankine passive earth pressure on footprint `fp`'s
/// leading face, the share carried by cell `c` at (x, y) just ahead of it (docs/physics.md,
/// "Bulldozing"). Only face area no pressure–sinkage law loads gets it: a flat footprint's
/// vertical end, or the part of a profiled footprint's face above its wheel centre; the face
/// stands from there to the cell's surface less the elastic rebound of earlier passes
/// (berms included, remoulded above the original surface). A strip of two cells ahead of
/// the face shares it with hat weights summing to one; `fp.passive_gain` picks the face and
/// fades the force out at rest.
pub fn passive_face(s: &SoilGpu, fp: &Footprint, c: &Cell, x: f32, y: f32, h: f32) -> Face {
    let mut o = Face::default();
    let dir = if fp.passive_gain >= 0.0 { 1.0f32 } else { -1.0 };
    let dx = x - fp.cx;
    let dy = y - fp.cy;
    let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
    let sl = -dx * fp.sin_yaw + dy * fp.cos_yaw;
    let cov_s = ((fp.half_width - sl.abs()) / h + 0.5).clamp(0.0, 1.0);
    let ct = fp.cos_pitch;
    let st = fp.sin_pitch;
    let seg = fp.half_len * ct;
    let mut r = fp.r_rear;
    if dir > 0.0 {
        r = fp.r_front;
    }
    let mut tip = dir * seg;
    let mut edge = dir * seg * st / ct;
    if fp.trap_len > 0.0 {
        edge += fp.trap_rise * ct;
    }
    let mut start = 0.5 * h;
    if r > 0.0 {
        let rz = r + fp.trap_rise;
        tip = dir * fp.half_len * ct - rz * st + dir * r;
        edge = dir * fp.half_len * st + rz * ct;
        start = 0.0;
    }
    let ahead = dir * (d - tip) - start;
    let w = (1.0 - (ahead - h).abs() / h).max(0.0);
    let top = c.surf - s.rs * c.z1;
    let lo = fp.cz + edge + sl * fp.tan_roll;
    let zt = top - lo;
    if w <= 0.0 || cov_s <= 0.0 || zt <= 0.0 || fp.passive_gain == 0.0 {
        return o;
    }
    let hb = (top - c.z0).clamp(0.0, zt);
    let (mut g, mut cp) = (s.passive_g, s.passive_c);
    if c.flags & PASS_MASK > 0 {
        g = s.passive_gr;
        cp = s.passive_cr;
    }
    let gh = s.passive_gr;
    let per_width = 0.5 * gh * hb * hb + 0.5 * g * (zt * zt - hb * hb) + cp * (zt - hb);
    let moment = gh * hb * hb * hb / 3.0
        + g * (zt * zt * zt - hb * hb * hb) / 3.0
        + 0.5 * cp * (zt * zt - hb * hb);
    let uh = Vec3::new(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = Vec3::new(-fp.sin_yaw, fp.cos_yaw, 0.0);
    o.along = -fp.passive_gain * (w * h * cov_s * per_width);
    o.f = o.along * uh;
    o.rel = uh * tip + vh * sl + Vec3::new(0.0, 0.0, top - moment / per_width - fp.cz);
    o
}

/// Twin of `cell_shear_stress` in soil.wgsl: the last committed step's shear stress [Pa],
/// the magnitude of the cell's shear state (0 out of pressure).
pub fn cell_shear_stress(_s: &SoilGpu, c: &Cell) -> f32 {
    if c.p > 0.0 {
        Vec2::new(c.sx, c.sy).length()
    } else {
        0.0
    }
}

/// Twin of `released` in soil.wgsl: the pass ends, the surface rebounds elastically.
pub fn released(s: &SoilGpu, c: &Cell) -> Cell {
    let mut o = *c;
    o.flags = c.flags & !F_IN_CONTACT;
    o.surf = loose_surface(s, c.z0, c.ss, c.zf, c.z1);
    o.p = 0.0;
    o
}

/// Twin of `loose_surface` in soil.wgsl: the surface of a cell out of contact [m], its base
/// z0 − ss + zf less the elastic rebound of its history (what `released` and soil flow set).
pub fn loose_surface(s: &SoilGpu, z0: f32, ss: f32, zf: f32, z1: f32) -> f32 {
    z0 - ss + zf - rebound_sinkage(s, z1)
}

/// Twin of `release_changes` in soil.wgsl: whether `released(s, c)` can differ from `c` (a
/// cell in contact: soil flow keeps the others' surface as `released` sets it); the fused
/// step stores no other unengaged cell.
pub fn release_changes(_s: &SoilGpu, c: &Cell) -> bool {
    c.flags & F_IN_CONTACT != 0
}

/// Twin of `committed` in soil.wgsl: the cell after this step under the footprint that engages it.
pub fn committed(s: &SoilGpu, c: &Cell, e: &Eval) -> Cell {
    let mut o = *c;
    let mut passes = c.flags & PASS_MASK;
    let mut flags = c.flags;
    if c.flags & F_IN_CONTACT == 0 {
        o.z1s = c.z1;
        // Sheared before this pass: in an earlier pass flagged so, or in the last one.
        let sheared = c.flags & F_SHEARED_PREV != 0 || c.j >= s.sheared_after_m;
        flags &= !F_SHEARED_PREV;
        if passes > 0 && sheared {
            flags |= F_SHEARED_PREV;
        }
        passes = (passes + 1).min(PASS_MASK);
    }
    flags = (flags & !PASS_MASK) | passes | F_IN_CONTACT;
    if s.pressure_model == PRESSURE_PEAT && e.zc > s.mat_thickness_m {
        flags |= F_BOGGED;
    }
    o.flags = flags;
    o.z1 = e.z1;
    o.p1 = e.p1;
    if e.hit && e.zc > e.z1 {
        o.z1 = e.zc;
        o.p1 = e.p;
    }
    o.sx = e.st.x;
    o.sy = e.st.y;
    o.j = e.j;
    o.ss = e.ss;
    o.surf = if e.hit {
        e.bottom
    } else {
        c.z0 - o.ss + c.zf - rebound_sinkage(s, o.z1)
    };
    o.p = e.p;
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footprint::{test_shape, FootprintPose, FootprintShape};

    #[test]
    fn cohesion_growing_with_depth_gives_its_closed_form_shear() {
        // J-H with c(z) = c0 + k·z: τ = (c0 + k·z + p·tan φ)(1 − e^(−j/K)), and below a
        // layer's top its own c, gradient, φ and K.
        let mut s = SoilGpu {
            c: 2000.0,
            c_per_m: 20000.0,
            tan_phi: 0.1,
            k_jh: 0.02,
            ..Default::default()
        };
        let (z, p, j) = (0.05f32, 30000.0f32, 0.03f32);
        let want = (2000.0 + 20000.0 * z + p * 0.1) * (1.0 - (-j / 0.02).exp());
        let got = shear_stress(&soil_at(&s, z), j, p, false);
        assert!((got - want).abs() <= 1e-5 * want, "{got} vs {want}");
        s.n_layers = 1;
        s.layers[0] = crate::soil::LayerGpu {
            top_m: 0.04,
            c: 5000.0,
            c_per_m: 1000.0,
            tan_phi: 0.2,
            k_m: 0.01,
            ..Default::default()
        };
        let want = (5000.0 + 1000.0 * (z - 0.04) + p * 0.2) * (1.0 - (-j / 0.01).exp());
        let got = shear_stress(&soil_at(&s, z), j, p, false);
        assert!((got - want).abs() <= 1e-5 * want, "{got} vs {want}");
    }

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
        assert_eq!(profile_bottom(&f, &[], 0.0, h)[0], 0.0);
        assert_eq!(profile_bottom(&f, &[], 0.45, h)[0], 0.0);
        let mid = profile_bottom(&f, &[], 0.6, h);
        assert!(
            (mid[0] - 0.015).abs() < 1e-6,
            "half way up the raised end: {mid:?}"
        );
        let nl = 1.0 / 1.0225f32.sqrt();
        assert!(
            (mid[1] + 0.15 * nl).abs() < 1e-5 && (mid[2] - nl).abs() < 1e-5,
            "front end leans back: {mid:?}"
        );
        let rear = profile_bottom(&f, &[], -0.6, h);
        assert!((rear[0] - 0.015).abs() < 1e-6 && rear[1] > 0.0);
        // The wheel sits on the raised end: its lowest point is at the rise.
        assert!((profile_bottom(&f, &[], 0.7, h)[0] - 0.03).abs() < 1e-5);
        assert!(profile_bottom(&f, &[], 0.8, h)[0] > 0.03);
        // Without the trapezoid the run is straight to its ends.
        assert_eq!(profile_bottom(&fp(None, 0.2), &[], 0.6, h)[0], 0.0);
    }

    /// Every point of the bottom lies inside `bounds`, at any pitch and yaw, so the tiles a
    /// footprint lists hold every cell it can press. (The end circles move along the track
    /// by (r + trap_rise)·sin θ under pitch; a bound without that term fails here from a
    /// few degrees on.)
    #[test]
    fn bounds_hold_the_whole_bottom() {
        let h = 0.001;
        let shapes = [
            (0.175, 0.226, None),
            (0.0, 0.0, None),
            (0.3, 0.1, Some((0.2, 0.05))),
        ];
        for (r_front, r_rear, trapezoid) in shapes {
            let shape = test_shape(r_front, r_rear, trapezoid);
            for pitch_deg in [-30.0f32, -8.0, -1.0, 0.0, 2.0, 10.0, 30.0] {
                for yaw_deg in [0.0f32, 20.0, 90.0, 135.0] {
                    let pose = FootprintPose {
                        center: Vec3::new(1.0, -2.0, 0.3),
                        yaw: yaw_deg.to_radians(),
                        pitch: pitch_deg.to_radians(),
                        ..Default::default()
                    };
                    let fp = Footprint::new(&shape, &pose);
                    let (x0, x1, y0, y1) = fp.bounds(h);
                    let mut points = 0;
                    for i in -3000..=3000 {
                        let d = i as f32 * h;
                        let pb = profile_bottom(&fp, &[], d, h);
                        if pb[0] >= BIG || pb[3] <= 0.0 {
                            continue;
                        }
                        points += 1;
                        for side in [-1.0f32, 0.0, 1.0] {
                            let sl = side * fp.half_width;
                            let x = fp.cx + d * fp.cos_yaw - sl * fp.sin_yaw;
                            let y = fp.cy + d * fp.sin_yaw + sl * fp.cos_yaw;
                            assert!(
                                x >= x0 && x <= x1 && y >= y0 && y <= y1,
                                "r {r_front}/{r_rear}, pitch {pitch_deg}°, yaw {yaw_deg}°: \
                                 bottom at d = {d} ({x}, {y}) outside {:?}",
                                (x0, x1, y0, y1)
                            );
                        }
                    }
                    assert!(points > 1000, "the bottom was sampled ({points} points)");
                }
            }
        }
    }
}
