//! The soil grid: the stored tiles (a slot table over the terrain's tiles), the footprints
//! of the current pose with the tile lists they reach, and the one set of kernels (GPU or
//! CPU twin) that runs contact → reduce → commit. It is the only caller of [`Kernels`];
//! [`crate::sim::Simulation`] is the only owner of a `SoilGrid` in a run.
//!
//! It keeps no clock: every evaluation names the time step over which shear
//! displacement grows (0 for a static press), and a commit commits exactly the footprints
//! and time step last evaluated.

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::tiles::{entry_mask, entry_tile, merge_entries, NO_SLOT, TILE_ID_MASK};
use crate::grid::{Cell, DispatchParams, GridSpec, InitialSurface, TILE_CELLS};
use crate::kernels::{BackendInfo, Kernels, StepInputs};
use crate::render::{MapRequest, RenderedMap, MAX_MAP_SIDE};
use crate::soil::SoilGpu;
use crate::wrench::{decode, Wrench, MAX_FP};

/// How far beyond a footprint's deposit band its berm may spread while the footprint is
/// near [m]: the tiles within it are dispatched (and relaxed) with the footprint.
pub const FLOW_REACH_M: f32 = 0.25;

/// A soil grid with its kernels.
pub struct SoilGrid {
    spec: GridSpec,
    soil: SoilGpu,
    surface: InitialSurface,
    kernels: Box<dyn Kernels>,
    /// Storage slot of every tile, [`NO_SLOT`] while it is untouched (virgin).
    slot_of: Vec<u32>,
    n_slots: usize,
    fps: Vec<Footprint>,
    /// Time step of the footprints set last [s].
    dt_s: f32,
    tiles: Vec<[u32; 2]>,
    commit_tiles: Vec<[u32; 2]>,
    /// Tiles committed last step but out of reach now (the fused step's commit list).
    leaving_tiles: Vec<[u32; 2]>,
    last_committed: Vec<u32>,
    step: u32,
    /// The slot table changed since the kernels last received it.
    table_changed: bool,
    /// Wrenches of the last evaluation (what a commit commits).
    last_wrenches: Vec<Wrench>,
    flow: FlowTotals,
}

/// Soil volume bookkeeping of the flow model (SPEC §3.4), accumulated in f64 from the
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

impl SoilGrid {
    /// A grid of virgin cells on `surface`. Tiles are stored on the device only once a
    /// footprint can reach them, so memory grows with the rut, not with the terrain.
    pub fn new(
        spec: GridSpec,
        soil: SoilGpu,
        surface: &InitialSurface,
        kernels: Box<dyn Kernels>,
    ) -> Result<Self, Error> {
        if spec.n_tiles() as u64 > TILE_ID_MASK as u64 {
            return Err(Error::TooManyTiles {
                tiles: spec.n_tiles() as u64,
                max: TILE_ID_MASK as u64,
            });
        }
        Ok(SoilGrid {
            spec,
            soil,
            surface: surface.clone(),
            kernels,
            slot_of: vec![NO_SLOT; spec.n_tiles() as usize],
            n_slots: 0,
            fps: Vec::new(),
            dt_s: 0.0,
            tiles: Vec::new(),
            commit_tiles: Vec::new(),
            leaving_tiles: Vec::new(),
            last_committed: Vec::new(),
            step: 0,
            table_changed: true,
            last_wrenches: Vec::new(),
            flow: FlowTotals::default(),
        })
    }

    fn flow_on(&self) -> bool {
        self.soil.flow_fraction > 0.0
    }

    /// The soil-flow bookkeeping so far.
    pub fn flow_totals(&self) -> FlowTotals {
        self.flow
    }

    /// After a committed step with wrenches `w`: add to the volume bookkeeping and run the
    /// flow kernels (deposit, then this step's relaxation sweeps).
    fn after_flow(&mut self, w: &[Wrench]) -> Result<(), Error> {
        if !self.flow_on() {
            return Ok(());
        }
        let f = self.soil.flow_fraction as f64;
        for x in w {
            let v = x.displaced as f64;
            self.flow.displaced_m3 += v;
            let dep = if x.ring_area > 0.0 && x.displaced > 0.0 {
                f * v
            } else {
                0.0
            };
            self.flow.deposited_m3 += dep;
            self.flow.compacted_m3 += v - dep;
        }
        let iterations = self.soil.flow_iterations;
        let changed = std::mem::replace(&mut self.table_changed, false);
        let table = std::mem::take(&mut self.slot_of);
        let res = self.run(false, |k, i| k.flow(i, &table, changed, true, iterations));
        self.slot_of = table;
        res
    }

    /// Relax loose soil to the repose angle over every stored tile (`iterations` sweeps),
    /// e.g. once at the end of a run: the tiles the footprints left behind were only relaxed
    /// while they were under way.
    pub fn relax_all(&mut self, iterations: u32) -> Result<(), Error> {
        if !self.flow_on() || self.n_slots == 0 || iterations == 0 {
            return Ok(());
        }
        let mut all: Vec<[u32; 2]> = (0..self.spec.n_tiles())
            .filter_map(|t| self.slot(t).map(|s| [t, s]))
            .collect();
        all.sort_unstable();
        let params = DispatchParams {
            n_tiles: all.len() as u32,
            ..self.params(0)
        };
        let inputs = StepInputs {
            contact_params: &params,
            commit_params: &params,
            soil: &self.soil,
            fps: &[],
            tiles: &all,
            commit_tiles: &[],
        };
        let changed = std::mem::replace(&mut self.table_changed, false);
        self.kernels
            .flow(&inputs, &self.slot_of, changed, false, iterations)
    }

    /// Give every tile in `ids` a storage slot, uploading virgin cells for new ones.
    fn allocate(&mut self, ids: impl Iterator<Item = u32>) -> Result<(), Error> {
        let mut new_ids = Vec::new();
        for t in ids {
            if self.slot_of[t as usize] == NO_SLOT {
                self.slot_of[t as usize] = self.n_slots as u32;
                self.n_slots += 1;
                new_ids.push(t);
            }
        }
        if new_ids.is_empty() {
            return Ok(());
        }
        self.kernels.reserve_slots(self.n_slots)?;
        let mut cells = Vec::with_capacity(new_ids.len() * TILE_CELLS as usize);
        for &t in &new_ids {
            cells.extend(self.spec.virgin_tile(t, &self.surface));
        }
        let slots: Vec<u32> = new_ids.iter().map(|&t| self.slot_of[t as usize]).collect();
        self.table_changed = true;
        self.kernels.write_tiles(&slots, &cells)
    }

    /// Tiles stored on the device so far.
    pub fn stored_tiles(&self) -> usize {
        self.n_slots
    }

    /// Device memory of the stored cells [bytes].
    pub fn cell_bytes(&self) -> u64 {
        (self.n_slots * TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64
    }

    /// Storage slot of tile `tile`, if it has been touched.
    pub fn slot(&self, tile: u32) -> Option<u32> {
        self.slot_of
            .get(tile as usize)
            .copied()
            .filter(|&s| s != NO_SLOT)
    }

    /// The slot table (tile id → slot or [`NO_SLOT`]).
    pub fn slot_table(&self) -> &[u32] {
        &self.slot_of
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
        &self.soil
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
        self.fps = fps.to_vec();
        self.dt_s = dt_s;
        // With soil flow the tiles must also hold each footprint's deposit band and the
        // reach of the berm's relaxation.
        let margin = if self.flow_on() {
            2.0 * self.spec.cell_m + self.soil.flow_band_m + FLOW_REACH_M
        } else {
            2.0 * self.spec.cell_m
        };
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
        self.allocate(commit_tiles.iter().map(|&e| entry_tile(e)))?;
        let with_slot = |v: Vec<u32>, slot_of: &[u32]| -> Vec<[u32; 2]> {
            v.into_iter()
                .map(|e| [e, slot_of[entry_tile(e) as usize]])
                .collect()
        };
        self.tiles = with_slot(tiles, &self.slot_of);
        self.commit_tiles = with_slot(commit_tiles, &self.slot_of);
        // Both lists are sorted by tile id: the leaving tiles are those with mask 0.
        self.leaving_tiles = self
            .commit_tiles
            .iter()
            .copied()
            .filter(|e| entry_mask(e[0]) == 0)
            .collect();
        Ok(())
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

    fn run<T>(
        &mut self,
        fused: bool,
        f: impl FnOnce(&mut dyn Kernels, &StepInputs) -> Result<T, Error>,
    ) -> Result<T, Error> {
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
            soil: &self.soil,
            fps: &self.fps,
            tiles: &self.tiles,
            commit_tiles,
        };
        f(self.kernels.as_mut(), &inputs)
    }

    fn after_commit(&mut self) {
        self.last_committed = self.tiles.iter().map(|e| entry_tile(e[0])).collect();
        self.step += 1;
    }

    /// Soil wrench on each of `fps` with shear growing over `dt_s` [s] (0: a static
    /// press), without changing the soil. [`SoilGrid::commit`] then commits exactly this.
    pub fn evaluate(&mut self, fps: &[Footprint], dt_s: f32) -> Result<Vec<Wrench>, Error> {
        self.set_footprints(fps, dt_s)?;
        let raw = self.run(false, |k, i| k.evaluate(i))?;
        let w = decode(&raw, fps.len());
        self.last_wrenches.clone_from(&w);
        Ok(w)
    }

    /// Commit the footprints and time step last evaluated into the soil history (and,
    /// with soil flow, move the flow of that evaluation).
    pub fn commit(&mut self) -> Result<(), Error> {
        self.run(false, |k, i| k.commit(i))?;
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
        let raw = self.run(true, |k, i| k.step(i))?;
        let w = decode(&raw, fps.len());
        self.after_flow(&w)?;
        self.after_commit();
        Ok(w)
    }

    /// Restore stored tiles (a saved state's slot table and cells).
    pub fn load_tiles(&mut self, table: &[u32], cells: &[Cell]) -> Result<(), Error> {
        if table.len() != self.slot_of.len() {
            return Err(Error::StateMismatch(format!(
                "slot table of {} tiles, the grid has {}",
                table.len(),
                self.slot_of.len()
            )));
        }
        if !cells.len().is_multiple_of(TILE_CELLS as usize) {
            return Err(Error::StateMismatch(format!(
                "{} cells is not a whole number of {TILE_CELLS}-cell tiles",
                cells.len()
            )));
        }
        let n = cells.len() / TILE_CELLS as usize;
        self.kernels.reserve_slots(n)?;
        let slots: Vec<u32> = (0..n as u32).collect();
        self.kernels.write_tiles(&slots, cells)?;
        self.slot_of.copy_from_slice(table);
        self.n_slots = n;
        self.table_changed = true;
        Ok(())
    }

    /// Render a rut map on the kernels' device; only the image comes back.
    pub fn render(&mut self, req: &MapRequest) -> Result<RenderedMap, Error> {
        let p = req.params(&self.spec);
        if p.out_w == 0 || p.out_h == 0 || p.out_w > MAX_MAP_SIDE || p.out_h > MAX_MAP_SIDE {
            return Err(Error::MapSize {
                width: p.out_w,
                height: p.out_h,
                max: MAX_MAP_SIDE,
            });
        }
        let lut = crate::render::viridis_lut();
        self.kernels.render(&p, &self.slot_of, &lut, &self.soil)
    }

    /// Start over on virgin soil on `surface`.
    pub fn reset(&mut self, surface: &InitialSurface) {
        self.surface = surface.clone();
        self.slot_of.iter_mut().for_each(|s| *s = NO_SLOT);
        self.n_slots = 0;
        self.last_committed.clear();
        self.fps.clear();
        self.tiles.clear();
        self.commit_tiles.clear();
        self.leaving_tiles.clear();
        self.step = 0;
        self.table_changed = true;
        self.flow = FlowTotals::default();
    }

    /// Replace every cell (tile-major order, see [`GridSpec::index`]); for saved states and
    /// tests. Every tile is stored afterwards.
    pub fn upload_cells(&mut self, cells: &[Cell]) -> Result<(), Error> {
        if cells.len() != self.spec.storage_len() {
            return Err(Error::CellCount {
                got: cells.len(),
                need: self.spec.storage_len(),
            });
        }
        self.allocate(0..self.spec.n_tiles())?;
        let slots: Vec<u32> = (0..self.spec.n_tiles())
            .map(|t| self.slot_of[t as usize])
            .collect();
        self.kernels.write_tiles(&slots, cells)
    }

    /// The stored tiles as they are on the device (slots `0..stored_tiles()`).
    pub fn stored_cells(&mut self) -> Result<Vec<Cell>, Error> {
        self.kernels.read_slots(self.n_slots)
    }

    /// Every cell in tile-major order (see [`GridSpec::index`]): stored tiles read back,
    /// untouched tiles virgin. Costs the stored tiles' size in transfer and the whole grid
    /// in host memory: for tests and small grids; renders pool on the device instead.
    pub fn cells(&mut self) -> Result<Vec<Cell>, Error> {
        let stored = self.kernels.read_slots(self.n_slots)?;
        let tc = TILE_CELLS as usize;
        let mut out = Vec::with_capacity(self.spec.storage_len());
        for t in 0..self.spec.n_tiles() {
            match self.slot(t) {
                Some(s) => out.extend_from_slice(&stored[s as usize * tc..(s as usize + 1) * tc]),
                None => out.extend(self.spec.virgin_tile(t, &self.surface)),
            }
        }
        Ok(out)
    }
}
