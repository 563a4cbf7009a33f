//! Thrust–slip rig as a driven body: one rigid track carried over fresh soil at a fixed
//! slip — belt speed v, ground speed v·(1 − i) — under a vertical load, until steady state;
//! one `drawbar.csv` row per slip.
//!
//! Each step the track advances h/2 over the ground (so the step count does not depend on
//! the slip; the shear displacement grows by i·h/2 per step either way), its height — and,
//! with `rig.pitch_free`, its pitch — are iterated until the soil carries the load at the
//! track centre (|Fz − W| and |My|/(L/2) ≤ 1e-4·W), and the soil is committed. The track starts pressed statically at the grid's −x end, so
//! the first track length of travel is a start-up transient; thrust and sinkage are
//! averaged over `measure_lengths` after `settle_lengths`.

use super::rig_balance::{State, Track};
use super::rig_closed_form::{closed_form_thrust, closed_form_thrust_over_soils};
use super::{Clock, Driven};
use crate::decimal::decimal;
use crate::error::Error;
use crate::footprint::FootprintShape;
use crate::grid::{GridSpec, InitialSurface};
use crate::params::{defaults, Params, RigParams};
use crate::scene::SceneError;
use crate::soil::resistance::{Resistances, Rut, TrackLoad, SEGMENT_COLUMNS};
use crate::terrain::{BodyId, Terrain};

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
    /// Mean passive face force along the track [N] (< 0: resistance).
    pub passive_along_n: f64,
    /// Mean loaded area on soil loaded in an earlier pass [m²].
    pub rut_area_m2: f64,
    /// Mean Σ area·(ss − zf) over it [m³].
    pub rut_drop_m3: f64,
    /// Mean Σ area·z1s over it [m³].
    pub rut_z1_m3: f64,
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
pub fn rig_shape(spec: &RigParams) -> FootprintShape {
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
pub fn travel_m(spec: &RigParams) -> f32 {
    spec.length_m * (spec.settle_lengths + spec.measure_lengths)
}

/// Where the rig runs on grid `g`: the track's rear starts at the −x end (behind a margin
/// for the wheels) on the grid's centre line. Errors name the terrain key that is too small.
pub fn placement(
    g: &GridSpec,
    spec: &RigParams,
    surface: &InitialSurface,
) -> Result<DrawbarRig, (&'static str, String)> {
    let margin = spec.wheel_radius_m + 3.0 * g.cell_m;
    let x_start = g.x0 + margin;
    let need = spec.length_m + travel_m(spec) + 2.0 * margin;
    let have = g.nx as f32 * g.cell_m;
    if need > have {
        return Err((
            "terrain.size_m[0]",
            format!("{have} m is too short for the rig; allowed >= {need:.3} m (length·(1 + settle_lengths + measure_lengths) + margins)"),
        ));
    }
    let width = g.ny as f32 * g.cell_m;
    if spec.width_m + 4.0 * g.cell_m > width {
        return Err((
            "terrain.size_m[1]",
            format!(
                "{width} m is narrower than the track; allowed >= {:.3} m",
                spec.width_m + 4.0 * g.cell_m
            ),
        ));
    }
    let y = g.y0 + 0.5 * width;
    Ok(DrawbarRig {
        surface_z: surface.height(x_start, y, g),
        y,
        x_start,
    })
}

/// Most track positions over the measuring stretch at which the closed form over several
/// soils is evaluated (evenly spread; the grid averages every step).
const CLOSED_FORM_POSITIONS: usize = 32;

/// Track centres [m] of the measured steps (after `settle_lengths`), at most
/// [`CLOSED_FORM_POSITIONS`] of them evenly spread, ends included.
pub fn measured_centres(spec: &RigParams, x_start: f32, cell_m: f32) -> Vec<f32> {
    let ds = 0.5 * cell_m;
    let x0 = x_start + 0.5 * spec.length_m;
    let last = steps(spec, cell_m);
    let first = (settle_steps(spec, cell_m) + 1).min(last);
    let n = ((last - first + 1) as usize).min(CLOSED_FORM_POSITIONS);
    (0..n)
        .map(|q| {
            let k = if n == 1 {
                first
            } else {
                first + ((last - first) as f64 * q as f64 / (n - 1) as f64).round() as u32
            };
            x0 + k as f32 * ds
        })
        .collect()
}

/// Refuse 0 passes (`--passes`, Python's `passes=`): the rig runs each slip at least once.
pub fn check_passes(passes: u32) -> Result<(), Error> {
    match passes {
        0 => Err(Error::Argument(format!(
            "{}: allowed 1 or more",
            crate::face::opt("passes", 0)
        ))),
        _ => Ok(()),
    }
}

/// Parse `--slip FROM:TO:STEP` (or one value) into the list of slips, TO included within
/// round-off; each in [-0.95, 0.99], at most 10 001 of them.
pub fn parse_slips(arg: &str) -> Result<Vec<f32>, String> {
    let parts: Vec<&str> = arg.split(':').collect();
    let bad = || {
        format!("--slip {arg}: expected FROM:TO:STEP with -0.95 <= FROM <= TO <= 0.99 and STEP > 0 (e.g. 0.02:0.5:0.02)")
    };
    let nums: Vec<f64> = match parts.len() {
        1 => vec![parts[0].trim().parse().map_err(|_| bad())?; 2]
            .into_iter()
            .chain([1.0])
            .collect(),
        3 => parts
            .iter()
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?,
        _ => return Err(bad()),
    };
    let (from, to, step) = (nums[0], nums[1], nums[2]);
    if !(from.is_finite() && to.is_finite() && step.is_finite())
        || step <= 0.0
        || from > to
        || from < -0.95
        || to > 0.99
    {
        return Err(bad());
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    if n > 10_000 {
        return Err(bad());
    }
    Ok((0..=n)
        .map(|k| ((from + k as f64 * step) * 1e9).round() as f32 / 1e9)
        .collect())
}

/// Columns of `drawbar.csv`, one row per slip. `drawbar_pull_N` is the drawbar pull:
/// thrust minus the grid's own resistance `R_grid_N` (what `compare` scales by default and
/// the power columns use); `drawbar_pull_estimate_N` is thrust minus the classical
/// estimators' compaction and bulldozing resistance, the papers' form, kept beside it.
/// With `soil.estimator_segments` three more follow, [`SEGMENT_COLUMNS`].
pub const DRAWBAR_HEADER: [&str; 20] = [
    "slip",
    "thrust_N",
    "normal_N",
    "R_compaction_N",
    "R_bulldozing_N",
    "drawbar_pull_estimate_N",
    "sinkage_front_m",
    "sinkage_rear_m",
    "thrust_front_N",
    "thrust_rear_N",
    "R_grid_N",
    "thrust_closed_form_N",
    "thrust_rel_error",
    "R_passive_N",
    "rut_floor_m",
    "z_r_m",
    "drawbar_power_W",
    "input_power_W",
    "tractive_efficiency",
    "drawbar_pull_N",
];

/// One pass under way: the rig's pose, its Jacobian and the running sums.
struct Pass {
    /// Next step: 0 is the static press at the start.
    k: u32,
    st: State,
    jac: Option<[[f32; 2]; 2]>,
    acc: DrawbarPoint,
    n: u32,
}

/// The rig driven over a list of slips, `passes` passes over the same rut at each.
pub struct DrawbarRun {
    spec: RigParams,
    rig: DrawbarRig,
    est: Resistances,
    slips: Vec<f32>,
    passes: u32,
    slip_i: usize,
    pass_i: u32,
    pass: Option<Pass>,
    /// Simulated time over every pass so far [s]: each rolling step's dt (half a cell of
    /// ground travel at its slip); the static press at a pass's start takes none.
    sim_t: f64,
    /// This slip's step [s]: half a cell of ground travel at its slip (`sim.dt_s` before
    /// the first).
    dt_s: f32,
    /// The rig's contact body on the terrain.
    body: Option<BodyId>,
    /// Its belt lower run, when the vehicle's tracks have one: settled after each
    /// committed step, pressed into the next (docs/physics.md, "Track systems").
    belt: Option<crate::track_system::BeltRun>,
    /// The largest equilibrium residual of any accepted state so far, as a share of the
    /// load: |Fz − W|, and |My| over half the length with a free pitch [-].
    worst_residual: f64,
    /// Steady state of the last pass at each slip done so far.
    pub points: Vec<DrawbarPoint>,
}

impl DrawbarRun {
    /// After a committed step: settle the belt run under its rows and press the next step
    /// with its shape (the chain's joints held where the rig's start put them).
    fn settle_belt(&mut self, terrain: &mut Terrain) -> Result<(), Error> {
        let (Some(run), Some(body), Some((ts, _))) =
            (self.belt.as_mut(), self.body, &self.spec.belt)
        else {
            return Ok(());
        };
        if let Some(rows) = terrain.belt_rows(body)? {
            run.update(ts, &rows, self.dt_s.max(1e-6) as f64);
        }
        terrain.set_belt(body, &run.profile(0.0))
    }

    /// The scene's rig placed at the terrain's −x end (errors if the scene has no `[rig]`,
    /// the terrain is too small for it, or `passes` is 0).
    pub fn new(p: &Params, slips: Vec<f32>, passes: u32) -> Result<Self, Error> {
        let spec = p.rig.clone().ok_or_else(|| Error::MissingBody {
            path: p.source.clone(),
            table: "rig",
            command: "drawbar",
        })?;
        check_passes(passes)?;
        if slips.is_empty() || slips.len() > 10_001 {
            return Err(Error::Argument(format!(
                "{} slips: allowed 1 to 10001",
                slips.len()
            )));
        }
        if let Some(i) = slips
            .iter()
            .find(|i| !(i.is_finite() && (-0.95..=0.99).contains(*i)))
        {
            return Err(Error::Argument(format!("slip {i}: allowed [-0.95, 0.99]")));
        }
        let rig =
            placement(&p.grid, &spec, &p.surface).map_err(|(key, reason)| SceneError::Schema {
                path: p.source.clone(),
                key: key.into(),
                reason,
            })?;
        // The rig has no velocity coefficient (no V0 in a rig scene).
        let est = Resistances::new(p.soil(), &p.estimators, defaults::V0_MPS as f64, false);
        Ok(DrawbarRun {
            spec,
            rig,
            est,
            slips,
            passes,
            slip_i: 0,
            pass_i: 0,
            pass: None,
            sim_t: 0.0,
            dt_s: p.clock.dt_s,
            body: None,
            belt: None,
            worst_residual: 0.0,
            points: Vec::new(),
        })
    }

    /// Where the rig runs.
    pub fn placement(&self) -> DrawbarRig {
        self.rig
    }

    /// The slips, in order.
    pub fn slips(&self) -> &[f32] {
        &self.slips
    }

    /// The largest equilibrium residual of any state the rig stood in, as a share of its
    /// load (within 1e-4, or at most `rig_balance::LOOSE_TOL` where the grid's force moves
    /// in steps) [-].
    pub fn worst_residual(&self) -> f64 {
        self.worst_residual
    }

    fn note_residual(&mut self, w: &crate::wrench::Wrench) {
        let load = self.spec.load_n as f64;
        let mut r = (w.force.z as f64 - load).abs();
        if self.spec.pitch_free {
            r = r.max((w.moment.y as f64 / (0.5 * self.spec.length_m as f64)).abs());
        }
        self.worst_residual = self.worst_residual.max(r / load);
    }

    /// Passes per slip.
    pub fn passes(&self) -> u32 {
        self.passes
    }

    fn track(&self, slip: f32, dt: f32) -> Result<Track<'_>, Error> {
        let body = self
            .body
            .ok_or_else(|| Error::Argument("the rig is not on a terrain".into()))?;
        Ok(Track {
            spec: &self.spec,
            body,
            v: self.spec.belt_speed_mps,
            slip,
            y: self.rig.y,
            surface_z: self.rig.surface_z,
            dt,
        })
    }

    /// The `drawbar.csv` row of one slip's steady state: the resistance estimators (docs/physics.md, "Resistance estimators") at its
    /// sinkages, the drawbar pull, the grid's own resistance and the closed form (docs/physics.md, "Shear laws").
    fn row(&self, p: &Params, pt: &DrawbarPoint) -> Vec<f64> {
        let rig = &self.spec;
        let i = pt.slip as f32;
        let residual = self.passes > 1 && p.soil().residual_on_sheared == 1;
        // On later passes the grid reports the rut under the track.
        let rut = Rut::from_sums(
            pt.area_m2,
            pt.rut_area_m2,
            pt.rut_drop_m3,
            pt.rut_z1_m3,
            p.soil().rs as f64,
        );
        let load = TrackLoad {
            rut,
            width_m: rig.width_m as f64,
            length_m: rig.length_m as f64,
            grouser_h_m: rig.grouser_h_m as f64,
            sinkage_front_m: pt.sinkage_front_m,
            sinkage_rear_m: pt.sinkage_rear_m,
            slip: i as f64,
            vx_mps: 0.0,
            load_n: rig.load_n as f64,
        };
        let e = self.est.track(&load);
        let (rc, rb) = (e.compaction_n, e.bulldozing_n);
        // The soil's shear values at the rig's mean sinkage (a level rig has one sinkage),
        // as the kernels take them (`soil_at`: c grown with depth): the closed form then
        // holds for c(z) too.
        let z = (0.5 * (pt.sinkage_front_m + pt.sinkage_rear_m)).max(0.0);
        let cf = if p.soils.len() > 1 || p.soil().n_layers > 0 {
            let centres = measured_centres(rig, self.rig.x_start, p.grid.cell_m);
            closed_form_thrust_over_soils(
                rig,
                &p.soils,
                p.soil_map.as_ref(),
                self.rig.y,
                &centres,
                z,
                i as f64,
                residual,
            )
        } else {
            let soil = crate::cpu::soil::soil_at(p.soil(), z as f32);
            closed_form_thrust(rig, &soil, i as f64, residual)
        };
        let err = if cf.abs() > 0.0 {
            (pt.thrust_n - cf) / cf.abs()
        } else {
            0.0
        };
        // Belt speed v, ground speed v·(1 − i): drawbar power (of the drawbar pull) over
        // sprocket power.
        let v = rig.belt_speed_mps as f64;
        let drawbar = pt.thrust_n - rc - rb;
        let r_grid = -pt.pressure_along_n - pt.passive_along_n;
        let p_drawbar = (pt.thrust_n - r_grid) * v * (1.0 - i as f64);
        let p_input = pt.thrust_n * v;
        let mut row = vec![
            decimal(i),
            pt.thrust_n,
            pt.normal_n,
            rc,
            rb,
            drawbar,
            pt.sinkage_front_m,
            pt.sinkage_rear_m,
            pt.thrust_front_n,
            pt.thrust_rear_n,
            r_grid,
            cf,
            err,
            0.0 - pt.passive_along_n,
            e.rut_floor_m,
            e.z_r_m,
            p_drawbar,
            p_input,
            crate::sim::vehicle::tractive_efficiency(p_drawbar, p_input),
            pt.thrust_n - r_grid,
        ];
        if self.est.segmented() {
            row.extend(
                self.est
                    .segments(&load)
                    .map(|s| s.compaction_n + s.bulldozing_n),
            );
        }
        row
    }
}

impl Driven for DrawbarRun {
    fn attach(&mut self, terrain: &mut Terrain) -> Result<(), Error> {
        let shape = rig_shape(&self.spec);
        let body = terrain.add_body(shape)?;
        self.body = Some(body);
        if let Some((ts, pitch)) = &self.spec.belt {
            let nodes = crate::track_system::node_count(shape.length, terrain.grid().spec().cell_m);
            let run = crate::track_system::BeltRun::new(ts, &shape, *pitch, nodes);
            terrain.set_belt(body, &run.profile(0.0))?;
            self.belt = Some(run);
        }
        Ok(())
    }

    fn header(&self) -> Vec<String> {
        let mut h = DRAWBAR_HEADER.map(String::from).to_vec();
        if self.est.segmented() {
            h.extend(SEGMENT_COLUMNS.map(String::from));
        }
        h
    }

    fn step(
        &mut self,
        p: &Params,
        terrain: &mut Terrain,
        clock: &mut Clock,
    ) -> Result<Option<Vec<f64>>, Error> {
        let Some(&slip) = self.slips.get(self.slip_i) else {
            return Ok(None);
        };
        let h = p.grid.cell_m;
        let ds = 0.5 * h;
        let l = self.spec.length_m;
        let x0 = self.rig.x_start + 0.5 * l;
        let Some(mut pass) = self.pass.take() else {
            // A new pass: fresh soil at the first one, the static press at the start with
            // no shear displacement yet.
            if self.pass_i == 0 {
                terrain.reset(&p.surface);
            }
            let ground_v = (self.spec.belt_speed_mps * (1.0 - slip)).abs().max(1e-6);
            self.dt_s = ds / ground_v;
            let mut jac = None;
            let (st, w0) = self.track(slip, 0.0)?.balance(
                terrain,
                x0,
                State {
                    cz: self.rig.surface_z,
                    pitch: 0.0,
                },
                &mut jac,
            )?;
            self.note_residual(&w0);
            terrain.commit()?;
            self.settle_belt(terrain)?;
            clock.steps += 1;
            self.pass = Some(Pass {
                k: 1,
                st,
                jac,
                acc: DrawbarPoint {
                    slip: slip as f64,
                    ..Default::default()
                },
                n: 0,
            });
            return Ok(None);
        };
        let steps = steps(&self.spec, h);
        let settle_steps = settle_steps(&self.spec, h);
        let k = pass.k;
        let x = x0 + k as f32 * ds;
        let (next, wr) =
            self.track(slip, self.dt_s)?
                .balance(terrain, x, pass.st, &mut pass.jac)?;
        self.note_residual(&wr);
        pass.st = next;
        terrain.commit()?;
        self.settle_belt(terrain)?;
        clock.steps += 1;
        self.sim_t += self.dt_s as f64;
        let st = pass.st;
        if k > settle_steps {
            let acc = &mut pass.acc;
            let dz_end = 0.5 * l * st.pitch.sin();
            acc.thrust_n += wr.thrust() as f64;
            acc.normal_n += wr.normal() as f64;
            acc.pressure_along_n += wr.pressure_along as f64;
            acc.sinkage_front_m += (self.rig.surface_z - (st.cz + dz_end)) as f64;
            acc.sinkage_rear_m += (self.rig.surface_z - (st.cz - dz_end)) as f64;
            acc.thrust_front_n += wr.thrust_front as f64;
            acc.thrust_rear_n += wr.thrust_rear as f64;
            acc.area_m2 += wr.area as f64;
            acc.pitch_deg += st.pitch.to_degrees() as f64;
            acc.passive_along_n += wr.passive_along as f64;
            acc.rut_area_m2 += wr.rut_area as f64;
            acc.rut_drop_m3 += wr.rut_drop as f64;
            acc.rut_z1_m3 += wr.rut_z1 as f64;
            pass.n += 1;
        }
        if k < steps {
            pass.k += 1;
            self.pass = Some(pass);
            return Ok(None);
        }
        let mut acc = pass.acc;
        let n = pass.n.max(1) as f64;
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
            &mut acc.passive_along_n,
            &mut acc.rut_area_m2,
            &mut acc.rut_drop_m3,
            &mut acc.rut_z1_m3,
        ] {
            *v /= n;
        }
        self.pass_i += 1;
        if self.pass_i < self.passes {
            return Ok(None);
        }
        self.pass_i = 0;
        self.slip_i += 1;
        self.points.push(acc);
        Ok(Some(self.row(p, &acc)))
    }

    fn finished(&self) -> bool {
        self.slip_i >= self.slips.len()
    }
    fn status(&self) -> &str {
        "ok"
    }
    fn dt_s(&self, _p: &Params) -> f32 {
        self.dt_s
    }

    fn time_s(&self) -> f64 {
        self.sim_t
    }
    fn progress(&self) -> f64 {
        self.slip_i as f64 / self.slips.len().max(1) as f64
    }
}

/// Number of steps the rig takes for one pass (the track's final centre is at
/// `x_start + L/2 + steps·h/2`).
pub fn steps(spec: &RigParams, cell_m: f32) -> u32 {
    (travel_m(spec) / (0.5 * cell_m)).ceil() as u32
}

/// Steps of a pass before the measuring stretch (`settle_lengths` of travel); the steps
/// after it are averaged.
pub fn settle_steps(spec: &RigParams, cell_m: f32) -> u32 {
    (spec.length_m * spec.settle_lengths / (0.5 * cell_m)).ceil() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lete(sets: &[&str]) -> Params {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lete_sand_track.toml");
        Params::load(&path, &sets).unwrap()
    }

    #[test]
    fn one_soil_over_soils_is_the_whole_track_closed_form() {
        // The LETE rig at a few mm with c growing with depth, and on residual soil: the
        // strip-by-strip form over one soil is the whole-track one (the pressures scale
        // to W/A; each strip's stretch is the whole length).
        let p = lete(&["soil.c_gradient_pa_m=2e6"]);
        let rig = p.rig.clone().unwrap();
        let centres = measured_centres(&rig, 0.0, p.grid.cell_m);
        assert_eq!(centres.len(), CLOSED_FORM_POSITIONS);
        for residual in [false, true] {
            for i in [-0.2, 0.05, 0.5] {
                let z = 0.004;
                let soil = crate::cpu::soil::soil_at(p.soil(), z as f32);
                let whole = closed_form_thrust(&rig, &soil, i, residual);
                let strips = closed_form_thrust_over_soils(
                    &rig, &p.soils, None, 0.0, &centres, z, i, residual,
                );
                assert!(
                    (strips - whole).abs() < 1e-6 * whole.abs(),
                    "{i} {residual}: {strips} vs {whole}"
                );
            }
        }
    }

    #[test]
    fn a_soil_boundary_across_the_track_splits_its_thrust_along_it() {
        // Soil 1 ahead of x = xb: the front stretch [0, s1] of the track on it, the rest on
        // soil 0, at one track centre. J-H on both: each soil's (c + p·tanφ)·b·∫(1 − e^(−is/K)).
        let p = lete(&[
            "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
            "soil_map={polygons=[{soil=1,points=[[1.5,-5.0],[10.0,-5.0],[10.0,5.0],[1.5,5.0]]}]}",
        ]);
        let rig = p.rig.clone().unwrap();
        let (l, b, w) = (rig.length_m as f64, rig.width_m as f64, rig.load_n as f64);
        let xc = 1.0f32;
        let (i, z) = (0.1, 0.01);
        let f = closed_form_thrust_over_soils(
            &rig,
            &p.soils,
            p.soil_map.as_ref(),
            0.0,
            &[xc],
            z,
            i,
            false,
        );
        // The map's boundary lies on a cell edge: the front 0.5 m on soil 1.
        let s1 = xc as f64 + 0.5 * l - 1.5;
        let bekker =
            |s: &crate::soil::SoilGpu| (s.kc as f64 / b + s.kphi as f64) * z.powf(s.n as f64);
        let (p0, p1) = (bekker(&p.soils[0]), bekker(&p.soils[1]));
        let scale = w / (b * (s1 * p1 + (l - s1) * p0));
        let jh = |sa: f64, sb: f64, k: f64| {
            (sb - sa) - k / i * ((-i * sa / k).exp() - (-i * sb / k).exp())
        };
        let t = |s: &crate::soil::SoilGpu, p: f64| s.c as f64 + p * scale * s.tan_phi as f64;
        let want = b
            * (t(&p.soils[1], p1) * jh(0.0, s1, p.soils[1].k_jh as f64)
                + t(&p.soils[0], p0) * jh(s1, l, p.soils[0].k_jh as f64));
        assert!((f - want).abs() < 2e-3 * want, "{f} vs {want}");
    }
}
