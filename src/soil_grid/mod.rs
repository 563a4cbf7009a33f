//! The soil grid: the stored tiles (a slot table over the terrain's tiles), the footprints
//! of the current pose with the tile lists they reach, and the one set of kernels (GPU or
//! CPU twin) that runs contact → reduce → commit. It is the only caller of [`Kernels`];
//! [`crate::sim::Simulation`] is the only owner of a `SoilGrid` in a run.
//!
//! It keeps no clock: every evaluation names the time step over which shear
//! displacement grows (0 for a static press), and a commit commits exactly the footprints
//! and time step last evaluated.

mod flow;
mod read;
mod store;

pub use store::TileStore;

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::soil_map::SoilMap;
use crate::grid::tiles::{entry_mask, entry_tile, merge_entries, TILE_ID_MASK};
use crate::grid::{DispatchParams, GridSpec, InitialSurface};
use crate::kernels::{BackendInfo, Kernels, Pass, Schedule, StepInputs};
use crate::soil::{SoilGpu, SoilTable};
use crate::wrench::{decode, Wrench, MAX_FP};

/// Most cells one map pixel may pool (see [`SoilGrid::render`]).
pub const MAX_CELLS_PER_PIXEL: u64 = 65_535;

/// How far past a footprint's outline its step reaches [m]: two cells, or the passive
/// bulldozing strip ahead of each face that carries its force, or with soil flow the
/// deposit band (the relaxation sweeps these tiles too, so a berm spreads within them
/// while the footprint is near, and over every tile when the run ends).
fn reach_margin(spec: &GridSpec, soil: &SoilGpu) -> f32 {
    let strip = if soil.bulldozing == crate::soil::BULLDOZING_PASSIVE {
        crate::grid::PASSIVE_STRIP_CELLS * spec.cell_m
    } else {
        0.0
    };
    let band = if soil.flow_fraction > 0.0 {
        soil.flow_band_m
    } else {
        0.0
    };
    2.0 * spec.cell_m + band.max(strip)
}

/// The tiles `fps` reach on `spec` with `soil` (the scene's `[soil]`), counted before
/// anything is listed or allocated: a footprint larger than a step can reduce is refused
/// with the number and the limit `max`. [`crate::sim::Simulation::check_plate`] calls it before
/// a device is opened, [`SoilGrid`] at every step.
pub(crate) fn check_reach(
    spec: &GridSpec,
    soil: &SoilGpu,
    fps: &[Footprint],
    max: usize,
) -> Result<u64, Error> {
    let margin = reach_margin(spec, soil);
    let reach: u64 = fps
        .iter()
        .map(|fp| {
            let (x0, x1, y0, y1) = fp.bounds(margin);
            spec.tile_count_in_rect(x0, x1, y0, y1)
        })
        .sum();
    if reach > max as u64 {
        return Err(Error::TooManyActiveTiles {
            tiles: reach as usize,
            max,
        });
    }
    Ok(reach)
}

/// Refuses a terrain with more tiles than a tile id names.
pub(crate) fn check_tiles(spec: &GridSpec) -> Result<(), Error> {
    if spec.n_tiles() as u64 > TILE_ID_MASK as u64 {
        return Err(Error::TooManyTiles {
            tiles: spec.n_tiles() as u64,
            max: TILE_ID_MASK as u64,
        });
    }
    Ok(())
}

/// A soil grid with its kernels.
pub struct SoilGrid {
    spec: GridSpec,
    soils: SoilTable,
    soil_map: Option<std::sync::Arc<SoilMap>>,
    surface: InitialSurface,
    kernels: Box<dyn Kernels>,
    /// The stored tiles and their slots.
    store: TileStore,
    fps: Vec<Footprint>,
    /// Time step of the footprints set last [s].
    dt_s: f32,
    tiles: Vec<[u32; 2]>,
    commit_tiles: Vec<[u32; 2]>,
    /// Tiles committed last step but out of reach now (the fused step's commit list).
    leaving_tiles: Vec<[u32; 2]>,
    last_committed: Vec<u32>,
    step: u32,
    /// Wrenches of the last evaluation (what a commit commits).
    last_wrenches: Vec<Wrench>,
    /// The footprints' belt profiles for the next evaluation or step (`BELT_H`; empty
    /// without belts).
    belt_h: Vec<f32>,
    flow: FlowTotals,
    /// The pass lists of its calls, from the soil's switches.
    schedule: Schedule,
}

/// Soil volume bookkeeping of the flow model (docs/physics.md, Soil flow), accumulated in f64 from the
/// per-step reductions of committed steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct FlowTotals {
    /// Volume pushed below the compression fronts [m³].
    pub displaced_m3: f64,
    /// Of it, deposited as loose soil on the footprints' bands [m³].
    pub deposited_m3: f64,
    /// The rest, compacted in place [m³].
    pub compacted_m3: f64,
}

/// The soil moved by a run: the flow model's bookkeeping and what the cells show now
/// (`summary.json`'s `soil_volume`; docs/guide.md, "summary.json").
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SoilVolume {
    /// Volume pushed below the compression fronts [m³]. Without soil flow, the rut
    /// volume: all of it compacted in place.
    pub displaced_m3: f64,
    /// Of it, deposited as loose soil on the footprints' bands [m³] (0 without flow).
    pub deposited_m3: f64,
    /// The rest, compacted in place [m³]. Without soil flow, the rut volume.
    pub compacted_m3: f64,
    /// Volume below the original surface now, summed over the cells [m³].
    pub rut_m3: f64,
    /// Volume above the original surface now (berms) [m³].
    pub berm_m3: f64,
}

impl SoilGrid {
    /// What the run did to the soil's volume. Reads every stored tile back once.
    pub fn soil_volume(&mut self) -> Result<SoilVolume, Error> {
        let (_, cells) = self.stored()?;
        let area = (self.spec.cell_m as f64).powi(2);
        let (mut rut, mut berm) = (0.0f64, 0.0f64);
        for c in &cells {
            let d = c.depth() as f64;
            if d > 0.0 {
                rut += d * area;
            } else {
                berm -= d * area;
            }
        }
        let f = self.flow;
        Ok(if self.flow_on() {
            SoilVolume {
                displaced_m3: f.displaced_m3,
                deposited_m3: f.deposited_m3,
                compacted_m3: f.compacted_m3,
                rut_m3: rut,
                berm_m3: berm,
            }
        } else {
            SoilVolume {
                displaced_m3: rut,
                deposited_m3: 0.0,
                compacted_m3: rut,
                rut_m3: rut,
                berm_m3: berm,
            }
        })
    }

    /// A grid of virgin cells on `surface`, of the soils `soils` (entry 0 the scene's
    /// `[soil]`; [`crate::soil::single_soil`] for one), each virgin cell's soil from `map`
    /// (`None`: entry 0 everywhere). Tiles are stored on the device only once a footprint
    /// can reach them, so memory grows with the rut, not with the terrain.
    pub fn new(
        spec: GridSpec,
        soils: SoilTable,
        map: Option<SoilMap>,
        surface: &InitialSurface,
        kernels: Box<dyn Kernels>,
    ) -> Result<Self, Error> {
        check_tiles(&spec)?;
        let resident_cap = kernels.max_slots();
        Ok(SoilGrid {
            spec,
            soils,
            soil_map: map.map(std::sync::Arc::new),
            surface: surface.clone(),
            kernels,
            store: TileStore::new(spec.n_tiles() as usize, resident_cap),
            fps: Vec::new(),
            dt_s: 0.0,
            tiles: Vec::new(),
            commit_tiles: Vec::new(),
            leaving_tiles: Vec::new(),
            last_committed: Vec::new(),
            step: 0,
            last_wrenches: Vec::new(),
            belt_h: Vec::new(),
            flow: FlowTotals::default(),
            schedule: Schedule::new(soils[0].flow_fraction > 0.0, soils[0].flow_iterations),
        })
    }

    /// The pass lists this grid runs.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    fn flow_on(&self) -> bool {
        self.soils[0].flow_fraction > 0.0
    }

    /// The soil-flow bookkeeping so far.
    pub fn flow_totals(&self) -> FlowTotals {
        self.flow
    }

    /// Bytes the kernels have copied back from their device so far.
    pub fn bytes_read_back(&self) -> u64 {
        self.kernels.bytes_read_back()
    }

    /// The original surface.
    pub fn surface(&self) -> &InitialSurface {
        &self.surface
    }

    /// The grid's geometry.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }
    /// The soil.
    pub fn soil(&self) -> &SoilGpu {
        &self.soils[0]
    }

    /// The scene's soils (entry 0: the scene's `[soil]`).
    pub fn soils(&self) -> &SoilTable {
        &self.soils
    }

    /// The soil map, when the scene has several soils.
    pub fn soil_map(&self) -> Option<&SoilMap> {
        self.soil_map.as_deref()
    }

    /// The device running the kernels.
    pub fn backend_info(&self) -> BackendInfo {
        self.kernels.describe()
    }
    /// Steps committed so far.
    pub fn steps(&self) -> u32 {
        self.step
    }

    /// Set the footprints (at most [`MAX_FP`]) and the time step `dt_s` [s] of the next
    /// evaluation or step, and the tiles they can touch.
    fn set_footprints(&mut self, fps: &[Footprint], dt_s: f32) -> Result<(), Error> {
        if fps.len() > MAX_FP {
            return Err(Error::TooManyFootprints {
                n: fps.len(),
                max: MAX_FP,
            });
        }
        let nodes = crate::wrench::MAX_BELT_NODES;
        for (k, f) in fps.iter().enumerate().filter(|(_, f)| f.belt != 0) {
            let (n, at) = ((f.belt & 0xFFFF) as usize, (f.belt >> 16) as usize);
            if n < 2 || n > nodes || at >= MAX_FP || self.belt_h.len() != MAX_FP * nodes {
                return Err(Error::Argument(format!(
                    "footprint {k}: belt of {n} nodes at profile {at} with {} heights set; allowed 2 to {nodes} nodes, profile below {MAX_FP}, {} heights",
                    self.belt_h.len(),
                    MAX_FP * nodes
                )));
            }
        }
        self.fps = fps.to_vec();
        self.dt_s = dt_s;
        let margin = reach_margin(&self.spec, &self.soils[0]);
        let max_tiles = self.kernels.max_step_tiles();
        let reach = check_reach(&self.spec, &self.soils[0], fps, max_tiles)?;
        // The tiles stored so far, and for those the footprints reach: the store, the
        // contact kernel's copy and the read-back.
        crate::budget::check(
            "the footprints' tiles (terrain.cell_m)",
            (3 * reach + self.store.stored_tiles() as u64) as f64 * store::TILE_BYTES as f64,
        )?;
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let mut ids = Vec::new();
        for (k, fp) in fps.iter().enumerate() {
            let (x0, x1, y0, y1) = fp.bounds(margin);
            ids.clear();
            self.spec.tiles_in_rect(x0, x1, y0, y1, &mut ids);
            pairs.extend(ids.iter().map(|&t| (t, 1u32 << k)));
        }
        // Tiles pressed last step and out of reach now still get committed (released).
        for &t in &self.last_committed {
            pairs.push((t, 0));
        }
        pairs.sort_unstable();
        let tiles = merge_entries(&pairs, false);
        let commit_tiles = merge_entries(&pairs, true);
        let ids: Vec<u32> = commit_tiles.iter().map(|&e| entry_tile(e)).collect();
        self.allocate(&ids)?;
        let with_slot = |v: Vec<u32>, slot_of: &[u32]| -> Vec<[u32; 2]> {
            v.into_iter()
                .map(|e| [e, slot_of[entry_tile(e) as usize]])
                .collect()
        };
        if tiles.len() > max_tiles {
            return Err(Error::TooManyActiveTiles {
                tiles: tiles.len(),
                max: max_tiles,
            });
        }
        self.tiles = with_slot(tiles, &self.store.slot_of);
        self.commit_tiles = with_slot(commit_tiles, &self.store.slot_of);
        // Both lists are sorted by tile id: the leaving tiles are those with mask 0.
        self.leaving_tiles = self
            .commit_tiles
            .iter()
            .copied()
            .filter(|e| entry_mask(e[0]) == 0)
            .collect();
        Ok(())
    }

    /// The belt profiles of the footprints the next evaluation or step is given: for each
    /// footprint whose `belt` field is set, [`crate::wrench::MAX_BELT_NODES`] node heights
    /// [m] from its index on (`MAX_FP` blocks; empty when no footprint has a belt).
    pub fn set_belt_heights(&mut self, heights: Vec<f32>) {
        self.belt_h = heights;
    }

    /// The last evaluation's or step's belt rows (see [`Kernels::belt_rows`]).
    pub fn belt_rows(&self) -> &[i32] {
        self.kernels.belt_rows()
    }

    /// Tiles under the current footprints, as [tile entry, slot].
    pub fn active_tiles(&self) -> &[[u32; 2]] {
        &self.tiles
    }

    fn params(&self, n_tiles: usize) -> DispatchParams {
        DispatchParams {
            nx: self.spec.nx,
            ny: self.spec.ny,
            ntx: self.spec.ntx(),
            n_tiles: n_tiles as u32,
            cell_m: self.spec.cell_m,
            dt_s: self.dt_s,
            step: self.step,
            n_fp: self.fps.len() as u32,
            x0: self.spec.x0,
            y0: self.spec.y0,
            fused: 0,
            pad1: 0,
        }
    }

    /// Run one of the schedule's lists (`which` picks it) over the current footprints and
    /// tiles, with the sweeps' neighbour table `nbr`; the reduced components when it reduces.
    fn run(
        &mut self,
        fused: bool,
        which: fn(&Schedule) -> &[Pass],
        nbr: &[[u32; 4]],
    ) -> Result<Vec<f32>, Error> {
        let mut cp = self.params(self.tiles.len());
        cp.fused = fused as u32;
        let commit_tiles = if fused {
            &self.leaving_tiles
        } else {
            &self.commit_tiles
        };
        let mp = self.params(commit_tiles.len());
        let inputs = StepInputs {
            contact_params: &cp,
            commit_params: &mp,
            soils: &self.soils,
            fps: &self.fps,
            tiles: &self.tiles,
            commit_tiles,
            nbr,
            belt: &self.belt_h,
        };
        self.kernels.run(which(&self.schedule), &inputs)
    }

    fn after_commit(&mut self) {
        self.last_committed = self.tiles.iter().map(|e| entry_tile(e[0])).collect();
        self.step += 1;
    }

    /// Soil wrench on each of `fps` with shear growing over `dt_s` [s] (0: a static
    /// press), without changing the soil. [`SoilGrid::commit`] then commits exactly this.
    pub fn evaluate(&mut self, fps: &[Footprint], dt_s: f32) -> Result<Vec<Wrench>, Error> {
        self.set_footprints(fps, dt_s)?;
        let raw = self.run(false, |s| &s.evaluate, &[])?;
        let w = decode(&raw, fps.len());
        self.last_wrenches.clone_from(&w);
        Ok(w)
    }

    /// Commit the footprints and time step last evaluated into the soil history (and,
    /// with soil flow, move the flow of that evaluation).
    pub fn commit(&mut self) -> Result<(), Error> {
        self.run(false, |s| &s.commit, &[])?;
        let w = std::mem::take(&mut self.last_wrenches);
        self.after_flow(&w)?;
        self.last_wrenches = w;
        self.after_commit();
        Ok(())
    }

    /// Evaluate `fps` over `dt_s` [s] and commit in one go (one submission on the GPU);
    /// returns the wrenches.
    pub fn step(&mut self, fps: &[Footprint], dt_s: f32) -> Result<Vec<Wrench>, Error> {
        self.set_footprints(fps, dt_s)?;
        let raw = self.run(true, |s| &s.step, &[])?;
        let w = decode(&raw, fps.len());
        self.after_flow(&w)?;
        self.after_commit();
        Ok(w)
    }

    /// Start over on virgin soil on `surface`.
    pub fn reset(&mut self, surface: &InitialSurface) {
        self.surface = surface.clone();
        self.store.clear();
        self.last_committed.clear();
        self.fps.clear();
        self.tiles.clear();
        self.commit_tiles.clear();
        self.leaving_tiles.clear();
        self.step = 0;
        self.flow = FlowTotals::default();
    }
}
