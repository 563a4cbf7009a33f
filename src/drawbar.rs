//! Thrust–slip rig: one rigid track carried over fresh soil at a fixed slip — belt speed v,
//! ground speed v·(1 − i) — under a vertical load, until steady state.
//!
//! Each step the track advances h/2 over the ground (so the step count does not depend on
//! the slip; the shear displacement grows by i·h/2 per step either way), its height is
//! corrected by secant iterations until the soil carries the load (|Fz − W| ≤ 1e-4·W),
//! and the soil is committed. The track starts pressed statically at the grid's −x end, so
//! the first track length of travel is a start-up transient; thrust and sinkage are
//! averaged over `measure_lengths` after `settle_lengths`.

use glam::Vec3;

use crate::backend::SoilGrid;
use crate::error::Error;
use crate::footprint::{Footprint, FootprintPose, FootprintShape};
use crate::scene::RigSpec;
use crate::wrench::Wrench;

/// Steady-state result at one slip.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DrawbarPoint {
    /// Slip i [-].
    pub slip: f64,
    /// Mean thrust (shear force along the track) [N].
    pub thrust_n: f64,
    /// Mean vertical normal force [N] (= the load, by construction).
    pub normal_n: f64,
    /// Mean longitudinal soil force from pressure on inclined faces [N] (< 0: resistance).
    pub pressure_along_n: f64,
    /// Mean sinkage of the track's front end below the original surface [m].
    pub sinkage_front_m: f64,
    /// Mean sinkage of the rear end [m].
    pub sinkage_rear_m: f64,
    /// Mean thrust of the front half [N].
    pub thrust_front_n: f64,
    /// Mean thrust of the rear half [N].
    pub thrust_rear_n: f64,
    /// Loaded area [m²].
    pub area_m2: f64,
}

/// How to run the rig.
#[derive(Clone, Copy, Debug)]
pub struct DrawbarRig {
    /// Original surface height (flat terrain) [m].
    pub surface_z: f32,
    /// Lateral position of the track centre line [m].
    pub y: f32,
    /// x of the track's rear end at the start [m].
    pub x_start: f32,
}

/// The rig's track shape.
pub fn rig_shape(spec: &RigSpec) -> FootprintShape {
    FootprintShape {
        length: spec.length_m,
        width: spec.width_m,
        r_front: spec.wheel_radius_m,
        r_rear: spec.wheel_radius_m,
        grouser_h: spec.grouser_h_m,
        side_shear: spec.side_shear,
    }
}

/// Ground travel needed by the rig [m] (start to end of the measuring stretch).
pub fn travel_m(spec: &RigSpec) -> f32 {
    spec.length_m * (spec.settle_lengths.unwrap_or(1.5) + spec.measure_lengths.unwrap_or(1.0))
}

struct Track<'a> {
    spec: &'a RigSpec,
    shape: FootprintShape,
    v: f32,
    slip: f32,
    y: f32,
}

impl Track<'_> {
    fn footprint(&self, x_center: f32, cz: f32, vz: f32) -> Footprint {
        let pose = FootprintPose {
            center: Vec3::new(x_center, self.y, cz),
            velocity: Vec3::new(self.v * (1.0 - self.slip), 0.0, vz),
            v_belt: self.v,
            slip: self.slip,
            ..Default::default()
        };
        Footprint::new(&self.shape, &pose)
    }

    /// Find the height at which the soil carries the load; returns (cz, wrench).
    fn balance(&self, grid: &mut SoilGrid, x: f32, cz0: f32) -> Result<(f32, Wrench), Error> {
        let w = self.spec.load_n;
        let eval = |grid: &mut SoilGrid, cz: f32| -> Result<Wrench, Error> {
            grid.set_footprints(&[self.footprint(x, cz, 0.0)])?;
            Ok(grid.evaluate()?[0])
        };
        let mut cz = cz0;
        let mut wr = eval(grid, cz)?;
        // Secant on F(cz) − W with a bracketing fallback; F decreases as cz rises.
        let mut prev: Option<(f32, f32)> = None;
        for _ in 0..40 {
            let f = wr.force.z - w;
            if f.abs() <= 1e-4 * w {
                return Ok((cz, wr));
            }
            let slope = match prev {
                Some((pz, pf)) if (cz - pz).abs() > 1e-9 && (f - pf).abs() > 0.0 => (f - pf) / (cz - pz),
                _ => -(w.max(wr.force.z) / (self.spec.length_m * 0.01).max(1e-3)),
            };
            let mut step = -f / slope.min(-1e-3);
            let cap = 0.02 * self.spec.length_m.max(0.1);
            step = step.clamp(-cap, cap);
            prev = Some((cz, f));
            cz += step;
            wr = eval(grid, cz)?;
        }
        Err(Error::Physics(format!(
            "rig: no vertical equilibrium for load {w} N at x = {x:.3} m (soil force {:.1} N)",
            wr.force.z
        )))
    }
}

/// Closed-form steady thrust [N] of the rig's track on fresh soil (or, with `residual`,
/// on soil sheared in an earlier pass) for the scene's shear model (SPEC §4).
pub fn closed_form_thrust(spec: &RigSpec, soil: &crate::soil::SoilGpu, slip: f64, residual: bool) -> f64 {
    use crate::soil::closed_form::*;
    let (l, b) = (spec.length_m as f64, spec.width_m as f64);
    let area = l * b;
    let w = spec.load_n as f64;
    let factor = if spec.side_shear { (b + 2.0 * spec.grouser_h_m as f64) / b } else { 1.0 };
    let (c, tphi) = (soil.c as f64, soil.tan_phi as f64);
    let f = if residual {
        thrust_residual(w, soil.tan_phir as f64, slip, l, soil.k_jh as f64)
    } else {
        match soil.shear_model {
            crate::soil::SHEAR_WONG => thrust_wong(area, w, c, tphi, slip, l, soil.kr as f64, soil.kw as f64),
            crate::soil::SHEAR_SSP => thrust_ssp(
                area,
                w,
                c,
                tphi,
                slip,
                l,
                Ssp {
                    k_omega: soil.k_omega as f64,
                    cpm: soil.cpm as f64,
                    cpr: soil.cpr as f64,
                    kpm: soil.kpm as f64,
                    kpr: soil.kpr as f64,
                    res_ratio: soil.ssp_res_ratio as f64,
                },
            ),
            _ => thrust_jh(area, w, c, tphi, slip, l, soil.k_jh as f64),
        }
    };
    f * factor
}

/// Run the rig at one slip on `grid` (which must hold fresh or previously rutted soil).
pub fn run_drawbar(grid: &mut SoilGrid, spec: &RigSpec, rig: DrawbarRig, slip: f32) -> Result<DrawbarPoint, Error> {
    let h = grid.spec().cell_m;
    let track = Track {
        spec,
        shape: rig_shape(spec),
        v: spec.belt_speed_mps.unwrap_or(0.5),
        slip,
        y: rig.y,
    };
    let ds = 0.5 * h;
    let ground_v = (track.v * (1.0 - slip)).abs().max(1e-6);
    let dt = ds / ground_v;
    grid.set_dt(dt);
    let l = spec.length_m;
    let mut x = rig.x_start + 0.5 * l;
    // Static press at the start: no shear displacement yet (dt = 0 for this step).
    grid.set_dt(0.0);
    let (mut cz, _) = track.balance(grid, x, rig.surface_z)?;
    grid.commit()?;
    grid.set_dt(dt);
    let settle = l * spec.settle_lengths.unwrap_or(1.5);
    let measure_end = travel_m(spec);
    let mut travelled = 0.0f32;
    let mut acc = DrawbarPoint { slip: slip as f64, ..Default::default() };
    let mut n = 0u32;
    while travelled < measure_end {
        x += ds;
        travelled += ds;
        let (z, wr) = track.balance(grid, x, cz)?;
        cz = z;
        grid.commit()?;
        if travelled > settle {
            let sink = (rig.surface_z - cz) as f64;
            acc.thrust_n += wr.thrust() as f64;
            acc.normal_n += wr.normal() as f64;
            acc.pressure_along_n += wr.pressure_along as f64;
            acc.sinkage_front_m += sink;
            acc.sinkage_rear_m += sink;
            acc.thrust_front_n += wr.thrust_front as f64;
            acc.thrust_rear_n += wr.thrust_rear as f64;
            acc.area_m2 += wr.area as f64;
            n += 1;
        }
    }
    let k = n.max(1) as f64;
    for v in [
        &mut acc.thrust_n,
        &mut acc.normal_n,
        &mut acc.pressure_along_n,
        &mut acc.sinkage_front_m,
        &mut acc.sinkage_rear_m,
        &mut acc.thrust_front_n,
        &mut acc.thrust_rear_n,
        &mut acc.area_m2,
    ] {
        *v /= k;
    }
    Ok(acc)
}
