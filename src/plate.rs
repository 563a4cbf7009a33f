//! Virtual bevameter: a rigid flat plate pressed into the grid at a given rate, through a
//! list of target pressures (load, unload, reload, ...).
//!
//! The plate moves `rate·dt` per step; the step that would cross a target is replaced by a
//! bisection on the plate height (evaluations only, no commit) so every target is hit to
//! ~0.1 µm, and only then committed. The pressure reported is the plate force over the
//! plate's nominal area.

use glam::Vec3;

use crate::backend::SoilGrid;
use crate::error::Error;
use crate::footprint::{Footprint, FootprintPose, FootprintShape};
use crate::scene::PlateSpec;

/// One row of `plate.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateRow {
    /// Time [s].
    pub t_s: f64,
    /// Plate sinkage below the original surface at its centre [m].
    pub sinkage_m: f64,
    /// Plate force / plate area [Pa].
    pub pressure_pa: f64,
}

/// The state at the end of one target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseEnd {
    /// The target pressure [Pa].
    pub target_pa: f64,
    /// Sinkage where it was reached [m] (for target 0: where contact is lost, i.e. the rebounded surface).
    pub sinkage_m: f64,
    /// Pressure reached [Pa].
    pub pressure_pa: f64,
}

/// A whole bevameter run.
#[derive(Clone, Debug, Default)]
pub struct PlateRun {
    /// Every step.
    pub rows: Vec<PlateRow>,
    /// One entry per target.
    pub phases: Vec<PhaseEnd>,
}

/// Options of the rig beyond the scene's `[plate]`.
#[derive(Clone, Copy, Debug)]
pub struct PlateRig {
    /// Time step [s].
    pub dt_s: f32,
    /// Give up after this simulated time [s].
    pub max_time_s: f32,
    /// Original surface height under the plate centre [m].
    pub surface_z: f32,
}

fn plate_footprint(spec: &PlateSpec, bottom_z: f32, vz: f32) -> Footprint {
    let shape = FootprintShape::plate(spec.length_m, spec.width_m);
    let pose = FootprintPose {
        center: Vec3::new(spec.center_m[0], spec.center_m[1], bottom_z),
        yaw: spec.yaw_deg.to_radians(),
        velocity: Vec3::new(0.0, 0.0, vz),
        ..Default::default()
    };
    Footprint::new(&shape, &pose)
}

/// Run the bevameter on `grid`.
pub fn run_plate(grid: &mut SoilGrid, spec: &PlateSpec, rig: PlateRig) -> Result<PlateRun, Error> {
    grid.set_dt(rig.dt_s);
    let area = (spec.length_m * spec.width_m) as f64;
    let rate = spec.rate_mps.unwrap_or(0.02);
    let mut run = PlateRun::default();
    let mut h = rig.surface_z;
    let mut p_cur = 0.0f64;
    let mut t = 0.0f64;
    let pressure_at = |grid: &mut SoilGrid, h: f32, vz: f32| -> Result<f64, Error> {
        grid.set_footprints(&[plate_footprint(spec, h, vz)])?;
        let w = grid.evaluate()?;
        Ok(w[0].force.z as f64 / area)
    };
    run.rows.push(PlateRow {
        t_s: 0.0,
        sinkage_m: 0.0,
        pressure_pa: 0.0,
    });
    for &target in &spec.targets_pa {
        let target = target as f64;
        let down = target > p_cur;
        let dir = if down { -1.0f32 } else { 1.0 };
        let reached = |p: f64| if down { p >= target } else { p <= target };
        if reached(p_cur) && (p_cur - target).abs() < 1e-9 * target.max(1.0) {
            run.phases.push(PhaseEnd {
                target_pa: target,
                sinkage_m: (rig.surface_z - h) as f64,
                pressure_pa: p_cur,
            });
            continue;
        }
        loop {
            if t > rig.max_time_s as f64 {
                return Err(Error::Physics(format!(
                    "plate did not reach {target} Pa within sim.duration_s = {} s (at {:.4} m sinkage, {:.1} Pa); raise sim.duration_s or plate.rate_mps",
                    rig.max_time_s,
                    rig.surface_z - h,
                    p_cur
                )));
            }
            let h_new = h + dir * rate * rig.dt_s;
            let p = pressure_at(grid, h_new, dir * rate)?;
            if reached(p) {
                // Bisect [h (not reached), h_new (reached)] for the exact crossing height.
                let (mut a, mut b) = (h, h_new);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if m == a || m == b {
                        break;
                    }
                    if reached(pressure_at(grid, m, dir * rate)?) {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                let p_end = pressure_at(grid, b, dir * rate)?;
                grid.commit()?;
                t += rig.dt_s as f64 * ((b - h) / (h_new - h)) as f64;
                h = b;
                p_cur = p_end;
                let sinkage = (rig.surface_z - h) as f64;
                run.rows.push(PlateRow {
                    t_s: t,
                    sinkage_m: sinkage,
                    pressure_pa: p_end,
                });
                run.phases.push(PhaseEnd {
                    target_pa: target,
                    sinkage_m: sinkage,
                    pressure_pa: p_end,
                });
                break;
            }
            grid.commit()?;
            t += rig.dt_s as f64;
            h = h_new;
            p_cur = p;
            run.rows.push(PlateRow {
                t_s: t,
                sinkage_m: (rig.surface_z - h) as f64,
                pressure_pa: p,
            });
        }
    }
    Ok(run)
}
