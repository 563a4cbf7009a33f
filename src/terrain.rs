//! The soil as a contact partner: a [`SoilGrid`] and the bodies on it, each a footprint
//! shape ([`FootprintShape`]: a track's lower run, a plate) under a handle. Each step the
//! caller sets every body's state ([`FootprintPose`]: where it is, how it moves, its belt
//! speed) and steps the terrain; each body's wrench comes back (force and moment about the
//! body's centre, world frame, with its contact diagnostics). rutgrid's own vehicle, plate
//! and rig drive their bodies through it, so there is one contact path for every client.

use crate::error::Error;
use crate::footprint::{Footprint, FootprintPose, FootprintShape};
use crate::grid::InitialSurface;
use crate::kernels::Kernels;
use crate::params::Params;
use crate::soil_grid::SoilGrid;
use crate::wrench::{Wrench, BELT_ROW_SCALE, MAX_BELT_NODES, MAX_FP};

/// A body's handle: the order it was added in (its footprint's place in every step).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BodyId(pub usize);

/// A body's contact diagnostics in its current state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Sinkage of the lower run's front end below the original surface [m].
    pub sinkage_front_m: f32,
    /// Sinkage of its rear end [m].
    pub sinkage_rear_m: f32,
    /// Slip (belt speed − ground speed along the track) / belt speed [-]; 0 with the belt
    /// (nearly) still.
    pub slip: f32,
}

/// One contact body: its shape, and its state for the next evaluation or step.
#[derive(Clone, Debug)]
struct Body {
    shape: FootprintShape,
    state: FootprintPose,
    /// Whether the grid's passive bulldozing acts on the body (off while a vehicle settles).
    bulldozing: bool,
    /// A belt lower run's node heights above its straight line [m] (empty: rigid run).
    belt: Vec<f32>,
}

/// The soil grid with the contact bodies on it.
pub struct Terrain {
    grid: SoilGrid,
    bodies: Vec<Body>,
}

impl Terrain {
    /// The terrain of a resolved scene (`[terrain]`, `[soil]`, `[[soils]]`, `[soil_map]`;
    /// no body table needed) on `kernels`, with no bodies yet.
    pub fn new(p: &Params, kernels: Box<dyn Kernels>) -> Result<Self, Error> {
        let grid = SoilGrid::new(
            p.grid,
            p.soil_table(),
            p.soil_map.clone(),
            &p.surface,
            kernels,
        )?;
        Ok(Terrain {
            grid,
            bodies: Vec::new(),
        })
    }

    /// Add a body of `shape` (at rest at the origin until its state is set); at most
    /// [`MAX_FP`] bodies.
    pub fn add_body(&mut self, shape: FootprintShape) -> Result<BodyId, Error> {
        check_shape(&shape)?;
        if self.bodies.len() >= MAX_FP {
            return Err(Error::TooManyFootprints {
                n: self.bodies.len() + 1,
                max: MAX_FP,
            });
        }
        self.bodies.push(Body {
            shape,
            state: FootprintPose::default(),
            bulldozing: true,
            belt: Vec::new(),
        });
        Ok(BodyId(self.bodies.len() - 1))
    }

    /// Add the tracks of a scene's `[vehicle]` as its own run builds them (profiled ends,
    /// grousers, trapezoid), in the scene's order; their ids, or an error naming the
    /// missing table.
    pub fn add_tracks_of(&mut self, p: &Params) -> Result<Vec<BodyId>, Error> {
        let v = p.vehicle.as_ref().ok_or_else(|| {
            Error::Argument(format!(
                "{}: vehicle: missing; the scene's tracks need a [vehicle] table",
                p.source.display()
            ))
        })?;
        crate::vehicle::track_shapes(v)
            .into_iter()
            .map(|s| self.add_body(s))
            .collect()
    }

    /// The bodies added so far.
    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    fn body(&mut self, id: BodyId) -> Result<&mut Body, Error> {
        let n = self.bodies.len();
        self.bodies
            .get_mut(id.0)
            .ok_or_else(|| no_such_body(id.0 as i64, n))
    }

    /// The id of the body added `k`-th (from 0), refused with one line naming the count
    /// when there is none (a caller's integer, as the C and Python surfaces pass it).
    pub fn body_id(&self, k: i64) -> Result<BodyId, Error> {
        usize::try_from(k)
            .ok()
            .filter(|&i| i < self.bodies.len())
            .map(BodyId)
            .ok_or_else(|| no_such_body(k, self.bodies.len()))
    }

    /// Set body `id`'s state for the next evaluation or step: every value finite, pitch and
    /// roll within (−90°, 90°) (a lower run turned past vertical has no bottom to press).
    pub fn set_state(&mut self, id: BodyId, state: FootprintPose) -> Result<(), Error> {
        let body = self.body(id)?;
        check_pose(id, &state)?;
        body.state = state;
        Ok(())
    }

    /// Body `id`'s contact diagnostics in its current state: its ends' sinkage below the
    /// original surface and its slip, as the vehicle's time series reports them.
    pub fn diagnostics(&self, id: BodyId) -> Option<Diagnostics> {
        let b = self.bodies.get(id.0)?;
        let s = &b.state;
        let forward = glam::Vec3::new(
            s.yaw.cos() * s.pitch.cos(),
            s.yaw.sin() * s.pitch.cos(),
            s.pitch.sin(),
        );
        let half = 0.5 * b.shape.length * forward;
        let (g, surface) = (self.grid.spec(), self.grid.surface());
        let sink = |p: glam::Vec3| surface.height(p.x, p.y, g) - p.z;
        let fh = glam::Vec3::new(forward.x, forward.y, 0.0).normalize_or_zero();
        let v_ground = s.velocity.dot(fh);
        let slip = if s.v_belt.abs() > 1e-3 {
            (s.v_belt - v_ground) / s.v_belt
        } else {
            0.0
        };
        Some(Diagnostics {
            sinkage_front_m: sink(s.center + half),
            sinkage_rear_m: sink(s.center - half),
            slip,
        })
    }

    /// Every body's diagnostics, in id order.
    pub fn all_diagnostics(&self) -> Vec<Diagnostics> {
        (0..self.bodies.len())
            .filter_map(|k| self.diagnostics(BodyId(k)))
            .collect()
    }

    /// Body `id`'s state as last set, and whether bulldozing acts on it.
    pub fn state(&self, id: BodyId) -> Option<(FootprintPose, bool)> {
        self.bodies.get(id.0).map(|b| (b.state, b.bulldozing))
    }

    /// Whether the grid's passive bulldozing pushes back on body `id` (default on).
    pub fn set_bulldozing(&mut self, id: BodyId, on: bool) -> Result<(), Error> {
        self.body(id)?.bulldozing = on;
        Ok(())
    }

    /// Give body `id` a belt lower run (docs/physics.md, "Track systems"): `heights` [m]
    /// (finite, each within ± the straight run's length)
    /// above the straight run's line at 2 to [`MAX_BELT_NODES`] evenly spaced nodes from its
    /// rear end to its front end (linear between them); empty: a rigid run again. The next
    /// evaluations press the soil with that shape, and [`Terrain::belt_rows`] gives the
    /// run's load by node.
    pub fn set_belt(&mut self, id: BodyId, heights: &[f32]) -> Result<(), Error> {
        let n = heights.len();
        if n == 1 || n > MAX_BELT_NODES {
            return Err(Error::Argument(format!(
                "body {}: belt profile of {n} nodes; allowed 2 to {MAX_BELT_NODES} (or none for a rigid run)",
                id.0
            )));
        }
        if let Some(h) = heights.iter().find(|h| !h.is_finite()) {
            return Err(Error::Argument(format!(
                "body {}: belt profile height {h}; allowed finite heights [m]",
                id.0
            )));
        }
        let b = self.body(id)?;
        if n > 0 && b.shape.length <= 0.0 {
            return Err(Error::Argument(format!(
                "body {}: a belt profile needs a straight run of length > 0",
                id.0
            )));
        }
        // A run cannot rise or sag by more than its own length; past it the profile's slopes
        // overflow the contact's geometry.
        let l = b.shape.length;
        if let Some(h) = heights.iter().find(|h| h.abs() > l) {
            return Err(Error::Argument(format!(
                "body {}: belt profile height {h} m; allowed within ± the straight run's length ({l} m)",
                id.0
            )));
        }
        b.belt = heights.to_vec();
        Ok(())
    }

    /// Body `id`'s load by belt node in the last evaluation or step, rear end first:
    /// (pressure force [N], shear force along the track [N]) of the cells whose along-run
    /// position on the straight run is nearest each node (the end wheels' arcs bear on those
    /// wheels and are in no row); `None` for a rigid run or before any step; an error for an
    /// id no body has.
    pub fn belt_rows(&self, id: BodyId) -> Result<Option<Vec<[f64; 2]>>, Error> {
        let n = self.bodies.len();
        let b = self
            .bodies
            .get(id.0)
            .ok_or_else(|| no_such_body(id.0 as i64, n))?;
        let rows = self.grid.belt_rows();
        if b.belt.is_empty() || rows.is_empty() {
            return Ok(None);
        }
        let at = 2 * id.0 * MAX_BELT_NODES;
        let unit = 1.0 / BELT_ROW_SCALE as f64;
        Ok(Some(
            (0..b.belt.len())
                .map(|i| {
                    let r = &rows[at + 2 * i..at + 2 * i + 2];
                    [r[0] as f64 * unit, r[1] as f64 * unit]
                })
                .collect(),
        ))
    }

    /// Every body's footprint in its current state, in the order they were added.
    pub fn footprints(&self) -> Vec<Footprint> {
        self.bodies
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let mut f = Footprint::new(&b.shape, &b.state);
                if !b.bulldozing {
                    f.passive_gain = 0.0;
                }
                if !b.belt.is_empty() {
                    f.belt = b.belt.len() as u32 | (k as u32) << 16;
                }
                f
            })
            .collect()
    }

    /// The belt profiles for the grid (`BELT_H`), empty when no body has a belt.
    fn belt_heights(&self) -> Vec<f32> {
        if self.bodies.iter().all(|b| b.belt.is_empty()) {
            return Vec::new();
        }
        let mut h = vec![0.0f32; MAX_FP * MAX_BELT_NODES];
        for (k, b) in self.bodies.iter().enumerate() {
            h[k * MAX_BELT_NODES..k * MAX_BELT_NODES + b.belt.len()].copy_from_slice(&b.belt);
        }
        h
    }

    /// Every body's wrench over `dt_s` [s] in its current state, without changing the soil;
    /// [`Terrain::commit`] then commits exactly this.
    pub fn evaluate(&mut self, dt_s: f32) -> Result<Vec<Wrench>, Error> {
        check_dt("dt_s", dt_s as f64)?;
        let fps = self.footprints();
        self.grid.set_belt_heights(self.belt_heights());
        self.grid.evaluate(&fps, dt_s)
    }

    /// Commit the last evaluation into the soil's history.
    pub fn commit(&mut self) -> Result<(), Error> {
        self.grid.commit()
    }

    /// Evaluate and commit in one go (one submission on the GPU): every body's wrench over
    /// `dt_s` [s], the soil's history updated.
    pub fn step(&mut self, dt_s: f32) -> Result<Vec<Wrench>, Error> {
        check_dt("dt_s", dt_s as f64)?;
        let fps = self.footprints();
        self.grid.set_belt_heights(self.belt_heights());
        self.grid.step(&fps, dt_s)
    }

    /// Start over on virgin soil on `surface` (the bodies stay).
    pub fn reset(&mut self, surface: &InitialSurface) {
        self.grid.reset(surface);
    }

    /// The soil grid (fields, maps, saved states).
    pub fn grid(&self) -> &SoilGrid {
        &self.grid
    }

    /// The soil grid, mutable (reading cells back, soil flow's final relaxation).
    pub fn grid_mut(&mut self) -> &mut SoilGrid {
        &mut self.grid
    }
}

/// A step length `name` = `dt_s` [s] as a caller passes it: finite, within [0, 1] s (0: a
/// static press). The C calls and the FMU's communication step use it too.
pub fn check_dt(name: &str, dt_s: f64) -> Result<(), Error> {
    if dt_s.is_finite() && (0.0..=1.0).contains(&dt_s) {
        Ok(())
    } else {
        Err(Error::Argument(format!(
            "{name} = {dt_s}; allowed [0, 1] s"
        )))
    }
}

/// A body's shape as a caller passes it: length and width within (0, 100] m, wheel radii
/// within [0, 5] m and grousers within [0, 1] m (the scene's bounds for a track); a
/// trapezoid's raised ends within half the length, rising [0, 0.5] m; discrete grousers'
/// pitch within (0, 100] m, their thickness within (0, pitch].
fn check_shape(s: &FootprintShape) -> Result<(), Error> {
    let within = |v: f32, lo: f32, hi: f32, open_lo: bool| {
        v.is_finite() && v <= hi && (v > lo || (!open_lo && v == lo))
    };
    let ok = within(s.length, 0.0, 100.0, true)
        && within(s.width, 0.0, 100.0, true)
        && within(s.r_front, 0.0, 5.0, false)
        && within(s.r_rear, 0.0, 5.0, false)
        && within(s.grouser_h, 0.0, 1.0, false);
    if !ok {
        return Err(Error::Argument(format!(
            "track: length {} m, width {} m, wheel radii {} and {} m, grousers {} m; allowed length and width (0, 100] m, radii [0, 5] m, grousers [0, 1] m",
            s.length, s.width, s.r_front, s.r_rear, s.grouser_h
        )));
    }
    if let Some((len, rise)) = s.trapezoid {
        if !(within(len, 0.0, 0.5 * s.length, false) && within(rise, 0.0, 0.5, false)) {
            return Err(Error::Argument(format!(
                "track: trapezoid ends {len} m rising {rise} m; allowed ends within [0, length/2], a rise within [0, 0.5] m"
            )));
        }
    }
    if let Some((pitch, thick)) = s.grousers {
        if !(within(pitch, 0.0, 100.0, true) && within(thick, 0.0, pitch, true)) {
            return Err(Error::Argument(format!(
                "track: grouser pitch {pitch} m, thickness {thick} m; allowed a pitch within (0, 100] m, a thickness within (0, pitch]"
            )));
        }
    }
    Ok(())
}

/// A body's state as a caller passes it: every value finite; pitch and roll within
/// (−90°, 90°).
fn check_pose(id: BodyId, p: &FootprintPose) -> Result<(), Error> {
    let values = [
        p.center.to_array(),
        p.velocity.to_array(),
        p.omega.to_array(),
        [p.yaw, p.v_belt, p.slip],
    ];
    if let Some(v) = values
        .iter()
        .flatten()
        .chain(&[p.pitch, p.roll, p.belt_phase])
        .find(|v| !v.is_finite())
    {
        return Err(Error::Argument(format!(
            "body {}: a state value is {v}; allowed finite values",
            id.0
        )));
    }
    let right = std::f32::consts::FRAC_PI_2;
    for (name, v) in [("pitch", p.pitch), ("roll", p.roll)] {
        if v.abs() >= right {
            return Err(Error::Argument(format!(
                "body {}: {name} = {v} rad; allowed (−π/2, π/2)",
                id.0
            )));
        }
    }
    Ok(())
}

/// The refusal of body id `k` on a terrain of `n` bodies.
fn no_such_body(k: i64, n: usize) -> Error {
    Error::Argument(format!("body {k} of {n}: no such body"))
}
