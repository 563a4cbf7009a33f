//! Thrust–slip rig: one rigid track carried over fresh soil at a fixed slip — belt speed v,
//! ground speed v·(1 − i) — under a vertical load, until steady state.
//!
//! Each step the track advances h/2 over the ground (so the step count does not depend on
//! the slip; the shear displacement grows by i·h/2 per step either way), its height — and,
//! with `rig.pitch_free`, its pitch — are iterated until the soil carries the load at the
//! track centre (|Fz − W| and |My|/(L/2) ≤ 1e-4·W), and the soil is committed. The track starts pressed statically at the grid's −x end, so
//! the first track length of travel is a start-up transient; thrust and sinkage are
//! averaged over `measure_lengths` after `settle_lengths`.

use glam::Vec3;

use crate::backend::SoilGrid;
use crate::error::Error;
use crate::footprint::{Footprint, FootprintPose, FootprintShape};
use crate::grid::{GridSpec, InitialSurface};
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
    /// Mean track pitch [deg] (nose up > 0; tail-down trim < 0).
    pub pitch_deg: f64,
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
        grousers: None,
        trapezoid: None,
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
    surface_z: f32,
}

/// Rig state: height of the track centre and pitch (nose up > 0).
#[derive(Clone, Copy, Debug)]
struct State {
    cz: f32,
    pitch: f32,
}

impl Track<'_> {
    fn footprint(&self, x_center: f32, st: State) -> Footprint {
        let pose = FootprintPose {
            center: Vec3::new(x_center, self.y, st.cz),
            pitch: st.pitch,
            velocity: Vec3::new(self.v * (1.0 - self.slip), 0.0, 0.0),
            v_belt: self.v,
            slip: self.slip,
            ..Default::default()
        };
        Footprint::new(&self.shape, &pose)
    }

    fn eval(&self, grid: &mut SoilGrid, x: f32, st: State) -> Result<(Wrench, [f32; 2]), Error> {
        grid.set_footprints(&[self.footprint(x, st)])?;
        let w = grid.evaluate()?[0];
        // Residuals: vertical force minus the load, and the pitch moment about the centre
        // (where the load acts), scaled to a force by the half length.
        let r = [
            w.force.z - self.spec.load_n,
            w.moment.y / (0.5 * self.spec.length_m),
        ];
        Ok((w, r))
    }

    fn jacobian(
        &self,
        grid: &mut SoilGrid,
        x: f32,
        st: State,
        r: [f32; 2],
    ) -> Result<[[f32; 2]; 2], Error> {
        let dz = 1e-4f32.max(1e-3 * (self.surface_z - st.cz).abs());
        let (_, rz) = self.eval(
            grid,
            x,
            State {
                cz: st.cz + dz,
                ..st
            },
        )?;
        let mut j = [[(rz[0] - r[0]) / dz, 0.0], [(rz[1] - r[1]) / dz, 0.0]];
        if self.spec.pitch_free {
            let dp = dz / (0.5 * self.spec.length_m);
            let (_, rp) = self.eval(
                grid,
                x,
                State {
                    pitch: st.pitch + dp,
                    ..st
                },
            )?;
            j[0][1] = (rp[0] - r[0]) / dp;
            j[1][1] = (rp[1] - r[1]) / dp;
        }
        Ok(j)
    }

    /// Find the state at which the soil carries the load (and, with a free pitch, at which
    /// the pitch moment about the centre vanishes): Newton with Broyden updates, the
    /// Jacobian re-measured by finite differences when progress stalls.
    fn balance(
        &self,
        grid: &mut SoilGrid,
        x: f32,
        mut st: State,
        jac: &mut Option<[[f32; 2]; 2]>,
    ) -> Result<(State, Wrench), Error> {
        let w = self.spec.load_n;
        let tol = 1e-4 * w;
        let (mut wr, mut r) = self.eval(grid, x, st)?;
        let free = self.spec.pitch_free;
        let done = |r: &[f32; 2]| r[0].abs() <= tol && (!free || r[1].abs() <= tol);
        let cap_z = 0.02 * self.spec.length_m.max(0.1);
        for it in 0..60 {
            if done(&r) {
                return Ok((st, wr));
            }
            if jac.is_none()
                || it % 12 == 11
                || r[0] > 0.5 * w && jac.is_some_and(|j| j[0][0] >= 0.0)
            {
                // Off the surface the soil gives no stiffness: step down until it does.
                if wr.cells == 0.0 {
                    st.cz -= 0.25 * cap_z;
                    (wr, r) = self.eval(grid, x, st)?;
                    continue;
                }
                *jac = Some(self.jacobian(grid, x, st, r)?);
            }
            let j = jac.expect("set above");
            let (dz, dp) = if free {
                let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
                if det.abs() < 1e-12 {
                    *jac = None;
                    continue;
                }
                (
                    (-r[0] * j[1][1] + r[1] * j[0][1]) / det,
                    (-r[1] * j[0][0] + r[0] * j[1][0]) / det,
                )
            } else {
                if j[0][0].abs() < 1e-12 {
                    *jac = None;
                    continue;
                }
                (-r[0] / j[0][0], 0.0)
            };
            let dz = dz.clamp(-cap_z, cap_z);
            let dp = dp.clamp(-0.05, 0.05);
            let next = State {
                cz: st.cz + dz,
                pitch: st.pitch + dp,
            };
            let (wn, rn) = self.eval(grid, x, next)?;
            // Broyden update of the Jacobian with the step just taken.
            let dx = [dz, dp];
            let dr = [rn[0] - r[0], rn[1] - r[1]];
            let n2 = dz * dz + dp * dp;
            if n2 > 0.0 {
                let mut jn = j;
                for (row, &dri) in dr.iter().enumerate() {
                    let pred = j[row][0] * dx[0] + j[row][1] * dx[1];
                    for col in 0..2 {
                        jn[row][col] += (dri - pred) * dx[col] / n2;
                    }
                }
                *jac = Some(jn);
            }
            st = next;
            wr = wn;
            r = rn;
        }
        Err(Error::Physics(format!(
            "rig: no equilibrium for load {w} N at x = {x:.3} m (soil force {:.1} N, pitch moment {:.1} N·m)",
            wr.force.z, wr.moment.y
        )))
    }
}

/// Where the rig runs on grid `g`: the track's rear starts at the −x end (behind a margin
/// for the wheels) on the grid's centre line. Errors name the terrain key that is too small.
pub fn placement(
    g: &GridSpec,
    spec: &RigSpec,
    surface: &InitialSurface,
) -> Result<DrawbarRig, String> {
    let margin = spec.wheel_radius_m + 3.0 * g.cell_m;
    let x_start = g.x0 + margin;
    let need = spec.length_m + travel_m(spec) + 2.0 * margin;
    let have = g.nx as f32 * g.cell_m;
    if need > have {
        return Err(format!(
            "terrain.size_m[0] = {have} m is too short for the rig; allowed >= {need:.3} m (length·(1 + settle_lengths + measure_lengths) + margins)"
        ));
    }
    let width = g.ny as f32 * g.cell_m;
    if spec.width_m + 4.0 * g.cell_m > width {
        return Err(format!(
            "terrain.size_m[1] = {width} m is narrower than the track; allowed >= {:.3} m",
            spec.width_m + 4.0 * g.cell_m
        ));
    }
    let y = g.y0 + 0.5 * width;
    Ok(DrawbarRig {
        surface_z: surface.height(x_start, y, g),
        y,
        x_start,
    })
}

/// Run `passes` passes at one slip over the same rut (starting from whatever soil `grid`
/// holds) and return the last pass's steady state.
pub fn run_passes(
    grid: &mut SoilGrid,
    spec: &RigSpec,
    rig: DrawbarRig,
    slip: f32,
    passes: u32,
) -> Result<DrawbarPoint, Error> {
    let mut pt = run_drawbar(grid, spec, rig, slip)?;
    for _ in 1..passes {
        pt = run_drawbar(grid, spec, rig, slip)?;
    }
    Ok(pt)
}

/// Closed-form steady thrust [N] of the rig's track on fresh soil (or, with `residual`,
/// on soil sheared in an earlier pass) for the scene's shear model (SPEC §4).
pub fn closed_form_thrust(
    spec: &RigSpec,
    soil: &crate::soil::SoilGpu,
    slip: f64,
    residual: bool,
) -> f64 {
    use crate::soil::closed_form::*;
    let (l, b) = (spec.length_m as f64, spec.width_m as f64);
    let area = l * b;
    let w = spec.load_n as f64;
    let factor = if spec.side_shear {
        (b + 2.0 * spec.grouser_h_m as f64) / b
    } else {
        1.0
    };
    let (c, tphi) = (soil.c as f64, soil.tan_phi as f64);
    let f = if residual {
        thrust_residual(w, soil.tan_phir as f64, slip, l, soil.k_jh as f64)
    } else {
        match soil.shear_model {
            crate::soil::SHEAR_WONG => {
                thrust_wong(area, w, c, tphi, slip, l, soil.kr as f64, soil.kw as f64)
            }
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
pub fn run_drawbar(
    grid: &mut SoilGrid,
    spec: &RigSpec,
    rig: DrawbarRig,
    slip: f32,
) -> Result<DrawbarPoint, Error> {
    let h = grid.spec().cell_m;
    let track = Track {
        spec,
        shape: rig_shape(spec),
        v: spec.belt_speed_mps.unwrap_or(0.5),
        slip,
        y: rig.y,
        surface_z: rig.surface_z,
    };
    let ds = 0.5 * h;
    let ground_v = (track.v * (1.0 - slip)).abs().max(1e-6);
    let dt = ds / ground_v;
    let l = spec.length_m;
    let mut x = rig.x_start + 0.5 * l;
    let mut jac = None;
    // Static press at the start: no shear displacement yet (dt = 0 for this step).
    grid.set_dt(0.0);
    let (mut st, _) = track.balance(
        grid,
        x,
        State {
            cz: rig.surface_z,
            pitch: 0.0,
        },
        &mut jac,
    )?;
    grid.commit()?;
    grid.set_dt(dt);
    let settle = l * spec.settle_lengths.unwrap_or(1.5);
    let steps = (travel_m(spec) / ds).ceil() as u32;
    let settle_steps = (settle / ds).ceil() as u32;
    let mut acc = DrawbarPoint {
        slip: slip as f64,
        ..Default::default()
    };
    let mut n = 0u32;
    for k in 1..=steps {
        x = rig.x_start + 0.5 * l + k as f32 * ds;
        let (next, wr) = track.balance(grid, x, st, &mut jac)?;
        st = next;
        grid.commit()?;
        if k > settle_steps {
            let dz_end = 0.5 * l * st.pitch.sin();
            acc.thrust_n += wr.thrust() as f64;
            acc.normal_n += wr.normal() as f64;
            acc.pressure_along_n += wr.pressure_along as f64;
            acc.sinkage_front_m += (rig.surface_z - (st.cz + dz_end)) as f64;
            acc.sinkage_rear_m += (rig.surface_z - (st.cz - dz_end)) as f64;
            acc.thrust_front_n += wr.thrust_front as f64;
            acc.thrust_rear_n += wr.thrust_rear as f64;
            acc.area_m2 += wr.area as f64;
            acc.pitch_deg += st.pitch.to_degrees() as f64;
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
        &mut acc.pitch_deg,
    ] {
        *v /= k;
    }
    Ok(acc)
}

/// Number of steps the rig takes for one pass (the track's final centre is at
/// `x_start + L/2 + steps·h/2`).
pub fn steps(spec: &RigSpec, cell_m: f32) -> u32 {
    (travel_m(spec) / (0.5 * cell_m)).ceil() as u32
}
