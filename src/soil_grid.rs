//! The soil grid: the stored tiles (a slot table over the terrain's tiles), the footprints
//! of the current pose with the tile lists they reach, and the one set of kernels (GPU or
//! CPU twin) that runs contact → reduce → commit. It is the only caller of [`Kernels`];
//! [`crate::sim::Simulation`] is the only owner of a `SoilGrid` in a run.
//!
//! It keeps no clock: every evaluation names the time step over which shear
//! displacement grows (0 for a static press), and a commit commits exactly the footprints
//! and time step last evaluated.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::relax::{beside, flow_neighbours, steep_tiles, tile_neighbours, RELAX_ROUND};
use crate::grid::tiles::{entry_mask, entry_tile, merge_entries, NO_SLOT, TILE_ID_MASK};
use crate::grid::{Cell, DispatchParams, GridSpec, InitialSurface, TILE, TILE_CELLS};
use crate::kernels::{BackendInfo, Kernels, StepInputs};
use crate::render::{MapRequest, RenderedMap, MAX_MAP_SIDE};
use crate::soil::SoilGpu;
use crate::wrench::{decode, Wrench, MAX_FP};

/// Most cells one map pixel may pool (see [`SoilGrid::render`]).
pub const MAX_CELLS_PER_PIXEL: u64 = 65_535;

/// A soil grid with its kernels.
pub struct SoilGrid {
    spec: GridSpec,
    soil: SoilGpu,
    surface: InitialSurface,
    kernels: Box<dyn Kernels>,
    /// Storage slot of every tile on the device, [`NO_SLOT`] while it is untouched (virgin)
    /// or held in host memory.
    slot_of: Vec<u32>,
    /// Device slots ever used (the high-water mark; some may be free).
    n_slots: usize,
    /// Most tiles held on the device at once: the adapter's storage-binding limit, or lower.
    resident_cap: usize,
    /// Tile held by each slot ([`NO_SLOT`] for a free slot).
    tile_of_slot: Vec<u32>,
    /// Step at which each slot was last dispatched: eviction takes the oldest first.
    used_at: Vec<u32>,
    /// Slots freed by eviction, reused before new ones.
    free: Vec<u32>,
    /// Tiles moved to host memory to make room, by tile id (256 cells each).
    host: BTreeMap<u32, Vec<Cell>>,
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
    flow: FlowTotals,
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
        let resident_cap = kernels.max_slots();
        Ok(SoilGrid {
            spec,
            soil,
            surface: surface.clone(),
            kernels,
            slot_of: vec![NO_SLOT; spec.n_tiles() as usize],
            n_slots: 0,
            resident_cap,
            tile_of_slot: Vec::new(),
            used_at: Vec::new(),
            free: Vec::new(),
            host: BTreeMap::new(),
            fps: Vec::new(),
            dt_s: 0.0,
            tiles: Vec::new(),
            commit_tiles: Vec::new(),
            leaving_tiles: Vec::new(),
            last_committed: Vec::new(),
            step: 0,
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
        // Each footprint's deposit on its band cells, as the kernels lay it.
        for (fp, x) in self.fps.iter_mut().zip(w) {
            fp.deposit_m = if x.ring_area > 0.0 && x.displaced > 0.0 {
                self.soil.flow_fraction * x.displaced / x.ring_area
            } else {
                0.0
            };
        }
        let iterations = self.soil.flow_iterations;
        let nbr = flow_neighbours(&self.spec, &self.tiles);
        self.run(false, |k, i| k.flow(i, &nbr, true, iterations))
    }

    /// Relax loose soil to the repose angle over the tiles on the device (at most
    /// `iterations` sweeps), e.g. once at the end of a run: the tiles the footprints left
    /// behind were only relaxed while they were under way. It sweeps, in rounds of
    /// [`RELAX_ROUND`] sweeps, the tiles where loose soil stands steeper than repose by more
    /// than [`crate::grid::relax::RELAX_STEEP`] of the repose rise and their neighbours
    /// (storing virgin ones a berm reaches), checking again after each round. Tiles moved
    /// to host memory keep their state.
    pub fn relax_all(&mut self, iterations: u32) -> Result<(), Error> {
        if !self.flow_on() || self.n_slots == 0 || iterations == 0 {
            return Ok(());
        }
        let g = self.spec;
        let tc = TILE_CELLS as usize;
        // The host's copy of every tile a round may look at: the stored ones (updated after
        // each round from the tiles it swept) and virgin ones beside them.
        let stored: Vec<[u32; 2]> = (0..g.n_tiles())
            .filter_map(|t| self.slot(t).map(|s| [t, s]))
            .collect();
        let read = self
            .kernels
            .read_tiles(&stored.iter().map(|e| e[1]).collect::<Vec<_>>())?;
        let mut known: HashMap<u32, Vec<Cell>> = HashMap::with_capacity(stored.len());
        for (i, e) in stored.iter().enumerate() {
            known.insert(e[0], read[i * tc..(i + 1) * tc].to_vec());
        }
        let candidates: BTreeSet<u32> = stored.iter().map(|e| e[0]).collect();
        beside(&g, &self.surface, &self.host, &mut known, &candidates);
        let mut hot = steep_tiles(&g, self.soil.tan_repose, &candidates, &known);
        let mut done = 0u32;
        while !hot.is_empty() && done < iterations {
            let mut list: BTreeSet<u32> = hot.clone();
            for &t in &hot {
                list.extend(tile_neighbours(&g, t).into_iter().flatten());
            }
            // A berm may slump onto tiles no footprint reached: they are stored (virgin)
            // as it reaches them.
            let ids: Vec<u32> = list.iter().copied().collect();
            self.allocate(&ids)?;
            let all: Vec<[u32; 2]> = ids
                .into_iter()
                .filter_map(|t| self.slot(t).map(|s| [t, s]))
                .collect();
            let n = RELAX_ROUND.min(iterations - done);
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
            let nbr = flow_neighbours(&self.spec, &all);
            self.kernels.flow(&inputs, &nbr, false, n)?;
            done += n;
            let after = self
                .kernels
                .read_tiles(&all.iter().map(|e| e[1]).collect::<Vec<_>>())?;
            for (i, e) in all.iter().enumerate() {
                known.insert(e[0], after[i * tc..(i + 1) * tc].to_vec());
            }
            beside(&g, &self.surface, &self.host, &mut known, &list);
            hot = steep_tiles(&g, self.soil.tan_repose, &list, &known);
        }
        Ok(())
    }

    /// Hold at most `tiles` tiles on the device (at least the footprints' reach must fit):
    /// beyond it the tiles dispatched longest ago move to host memory and come back when a
    /// footprint reaches them again. The default is the adapter's storage-binding limit.
    pub fn set_resident_limit(&mut self, tiles: usize) {
        self.resident_cap = tiles.clamp(1, self.kernels.max_slots());
    }

    /// Most tiles held on the device at once.
    pub fn resident_limit(&self) -> usize {
        self.resident_cap
    }

    /// Give every tile in `ids` (this step's dispatch) a storage slot: virgin cells for new
    /// tiles, the saved cells for tiles coming back from host memory; mark them used now.
    fn allocate(&mut self, ids: &[u32]) -> Result<(), Error> {
        let mut new_ids = Vec::new();
        for &t in ids {
            match self.slot(t) {
                Some(s) => self.used_at[s as usize] = self.step,
                None => new_ids.push(t),
            }
        }
        if new_ids.is_empty() {
            return Ok(());
        }
        let room = self.free.len() + self.resident_cap.saturating_sub(self.n_slots);
        if new_ids.len() > room {
            self.evict(new_ids.len() - room)?;
        }
        let mut slots = Vec::with_capacity(new_ids.len());
        let mut cells = Vec::with_capacity(new_ids.len() * TILE_CELLS as usize);
        for &t in &new_ids {
            let s = match self.free.pop() {
                Some(s) => s,
                None => {
                    self.tile_of_slot.push(NO_SLOT);
                    self.used_at.push(0);
                    self.n_slots += 1;
                    (self.n_slots - 1) as u32
                }
            };
            self.slot_of[t as usize] = s;
            self.tile_of_slot[s as usize] = t;
            self.used_at[s as usize] = self.step;
            match self.host.remove(&t) {
                Some(c) => cells.extend(c),
                None => cells.extend(self.spec.virgin_tile(t, &self.surface)),
            }
            slots.push(s);
        }
        self.kernels.reserve_slots(self.n_slots)?;
        self.kernels.write_tiles(&slots, &cells)
    }

    /// Move at least `k` tiles not dispatched this step to host memory, the longest unused
    /// first (an eighth of the device's tiles at once, so the copies are few and large).
    fn evict(&mut self, k: usize) -> Result<(), Error> {
        let mut cand: Vec<(u32, u32)> = (0..self.n_slots)
            .filter(|&s| self.tile_of_slot[s] != NO_SLOT && self.used_at[s] < self.step)
            .map(|s| (self.used_at[s], s as u32))
            .collect();
        let tile_bytes = (TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64;
        if cand.len() < k {
            let reach = self.n_slots - self.free.len() - cand.len() + k;
            return Err(Error::GridTooLarge {
                cells: reach * TILE_CELLS as usize,
                bytes: reach as u64 * tile_bytes,
                limit: self.resident_cap as u64 * tile_bytes,
            });
        }
        cand.sort_unstable();
        let n = k.max(self.resident_cap / 8).min(cand.len());
        let mut slots: Vec<u32> = cand[..n].iter().map(|c| c.1).collect();
        slots.sort_unstable();
        let cells = self.kernels.read_tiles(&slots)?;
        let tc = TILE_CELLS as usize;
        for (i, &s) in slots.iter().enumerate() {
            let t = self.tile_of_slot[s as usize];
            self.host.insert(t, cells[i * tc..(i + 1) * tc].to_vec());
            self.slot_of[t as usize] = NO_SLOT;
            self.tile_of_slot[s as usize] = NO_SLOT;
        }
        // Highest first, so that `pop` hands out the lowest slot.
        self.free.extend(slots.iter().rev());
        self.free.sort_unstable_by(|a, b| b.cmp(a));
        Ok(())
    }

    /// Tiles stored so far: on the device and in host memory.
    pub fn stored_tiles(&self) -> usize {
        self.resident_tiles() + self.host.len()
    }

    /// Tiles on the device now.
    pub fn resident_tiles(&self) -> usize {
        self.n_slots - self.free.len()
    }

    /// Device memory of the cell store [bytes] (every slot ever used).
    pub fn cell_bytes(&self) -> u64 {
        (self.n_slots * TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64
    }

    /// Host memory of the tiles moved off the device [bytes].
    pub fn host_cell_bytes(&self) -> u64 {
        (self.host.len() * TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64
    }

    /// Device slot of tile `tile`, if it is on the device.
    pub fn slot(&self, tile: u32) -> Option<u32> {
        self.slot_of
            .get(tile as usize)
            .copied()
            .filter(|&s| s != NO_SLOT)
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
        // Passive bulldozing: also the strip ahead of each face that carries its force.
        let strip = if self.soil.bulldozing == crate::soil::BULLDOZING_PASSIVE {
            crate::cpu::cell::PASSIVE_STRIP_CELLS * self.spec.cell_m
        } else {
            0.0
        };
        // With soil flow, also the deposit band: the relaxation sweeps these tiles too, so
        // a berm spreads within them while the footprint is near, and over every tile when
        // the run ends (relax_all).
        let band = if self.flow_on() {
            self.soil.flow_band_m
        } else {
            0.0
        };
        let margin = 2.0 * self.spec.cell_m + band.max(strip);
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
        if tiles.len() > crate::cpu::reduce::MAX_REDUCED_TILES {
            return Err(Error::TooManyActiveTiles {
                tiles: tiles.len(),
                max: crate::cpu::reduce::MAX_REDUCED_TILES,
            });
        }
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
        if let Some(&bad) = table.iter().find(|&&s| s != NO_SLOT && s as usize >= n) {
            return Err(Error::StateMismatch(format!(
                "slot table names slot {bad}, the state holds {n} tiles"
            )));
        }
        self.slot_of.iter_mut().for_each(|s| *s = NO_SLOT);
        self.tile_of_slot.clear();
        self.used_at.clear();
        self.free.clear();
        self.host.clear();
        // The first tiles the device can hold go onto it, the rest into host memory.
        let tc = TILE_CELLS as usize;
        let mut slots = Vec::new();
        let mut up = Vec::new();
        for (t, &i) in table.iter().enumerate() {
            if i == NO_SLOT {
                continue;
            }
            let c = &cells[i as usize * tc..(i as usize + 1) * tc];
            if slots.len() < self.resident_cap {
                let s = slots.len() as u32;
                self.slot_of[t] = s;
                self.tile_of_slot.push(t as u32);
                self.used_at.push(0);
                slots.push(s);
                up.extend_from_slice(c);
            } else {
                self.host.insert(t as u32, c.to_vec());
            }
        }
        self.n_slots = slots.len();
        self.kernels.reserve_slots(self.n_slots)?;
        self.kernels.write_tiles(&slots, &up)?;
        Ok(())
    }

    /// Every stored tile (on the device or in host memory) in tile order: a table from tile
    /// id to an index into the cells (or [`NO_SLOT`]), and 256 cells per index. Costs the
    /// rut's size in transfer: for saved states, final renders and tests.
    pub fn stored(&mut self) -> Result<(Vec<u32>, Vec<Cell>), Error> {
        let resident = self.kernels.read_slots(self.n_slots)?;
        let tc = TILE_CELLS as usize;
        let mut table = vec![NO_SLOT; self.slot_of.len()];
        let mut cells = Vec::with_capacity(self.stored_tiles() * tc);
        let mut n = 0u32;
        for (t, entry) in table.iter_mut().enumerate() {
            let src = match self.slot_of[t] {
                NO_SLOT => match self.host.get(&(t as u32)) {
                    Some(c) => c.as_slice(),
                    None => continue,
                },
                s => &resident[s as usize * tc..(s as usize + 1) * tc],
            };
            cells.extend_from_slice(src);
            *entry = n;
            n += 1;
        }
        Ok((table, cells))
    }

    /// Render a rut map on the kernels' device; only the image comes back.
    pub fn render(&mut self, req: &MapRequest) -> Result<RenderedMap, Error> {
        req.check_on(&self.spec)?;
        let p = req.params(&self.spec);
        // A pixel pools its cells in one loop, and the software adapter stops every loop
        // after 65 535 trips: a pixel may cover at most that many cells.
        let per_px = (p.px_x.ceil() as u64 + 1) * (p.px_y.ceil() as u64 + 1);
        if per_px > MAX_CELLS_PER_PIXEL {
            let side = |n: u32| n.div_ceil(250).max(1);
            return Err(Error::Argument(format!(
                "--size {}x{}: a pixel would pool up to {per_px} cells of the {}×{} region, at most {MAX_CELLS_PER_PIXEL}; use at least {}x{} px",
                p.out_w,
                p.out_h,
                p.nx,
                p.ny,
                side(p.nx),
                side(p.ny)
            )));
        }
        if p.out_w == 0 || p.out_h == 0 || p.out_w > MAX_MAP_SIDE || p.out_h > MAX_MAP_SIDE {
            return Err(Error::MapSize {
                width: p.out_w,
                height: p.out_h,
                max: MAX_MAP_SIDE,
            });
        }
        let lut = crate::render::viridis_lut();
        if self.host.is_empty() {
            return self.kernels.render(&p, &self.slot_of, &lut, &self.soil);
        }
        // Part of the rut is in host memory: render it all with the CPU twin of the kernels.
        let (table, cells) = self.stored()?;
        let (pooled, top, berm) = crate::cpu::render::pool(&p, &table, &cells, &self.soil);
        Ok(crate::cpu::render::render(&p, &pooled, top, berm, &lut))
    }

    /// Render the oblique 3-D view of `req`'s region (field, range, exaggeration) for
    /// `view`, with boxes around `fps`; on the kernels' device, only the image comes back.
    pub fn view(
        &mut self,
        req: &MapRequest,
        view: &crate::view::ViewRequest,
        fps: &[Footprint],
    ) -> Result<crate::view::ViewImage, Error> {
        req.check_on(&self.spec)?;
        let (w, h) = view.size;
        if w == 0 || h == 0 || w > MAX_MAP_SIDE || h > MAX_MAP_SIDE {
            return Err(Error::MapSize {
                width: w,
                height: h,
                max: MAX_MAP_SIDE,
            });
        }
        if !self.host.is_empty() {
            return Err(Error::Argument(
                "--view oblique: part of the grid is in host memory; save the state and render it"
                    .into(),
            ));
        }
        // Without a region: the stored tiles (where the tracks went) and a metre around.
        let mut req = *req;
        if req.region.is_none() {
            let g = self.spec;
            let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0u32, 0u32));
            for (t, &slot) in self.slot_of.iter().enumerate() {
                if slot == NO_SLOT && !self.host.contains_key(&(t as u32)) {
                    continue;
                }
                let (tx, ty) = (t as u32 % g.ntx(), t as u32 / g.ntx());
                lo = (lo.0.min(tx), lo.1.min(ty));
                hi = (hi.0.max(tx), hi.1.max(ty));
            }
            if lo.0 != u32::MAX {
                let t = TILE as f32 * g.cell_m;
                let (gx1, gy1) = (g.x0 + g.nx as f32 * g.cell_m, g.y0 + g.ny as f32 * g.cell_m);
                req.region = Some([
                    (g.x0 + lo.0 as f32 * t - 1.0).max(g.x0),
                    (g.x0 + (hi.0 + 1) as f32 * t + 1.0).min(gx1),
                    (g.y0 + lo.1 as f32 * t - 1.0).max(g.y0),
                    (g.y0 + (hi.1 + 1) as f32 * t + 1.0).min(gy1),
                ]);
            }
        }
        let req = &req;
        let (pool, mut v) = crate::view::mesh(req, &self.spec);
        let (target, radius) = crate::view::target(&v);
        v.view_proj = view
            .camera
            .view_proj(target, radius, w as f32 / h as f32)
            .to_cols_array_2d();
        v.light = match view.light {
            Some([x, y, z]) => {
                let n = (x * x + y * y + z * z).sqrt().max(1e-12);
                [x / n, y / n, z / n, 0.0]
            }
            None => crate::view::light_from(&view.camera),
        };
        let lines = crate::view::footprint_boxes(fps, view.box_height_m);
        let lut = crate::render::viridis_lut();
        self.kernels.view(
            &pool,
            &v,
            &self.slot_of,
            &lut,
            &self.soil,
            &lines,
            view.size,
        )
    }

    /// Start over on virgin soil on `surface`.
    pub fn reset(&mut self, surface: &InitialSurface) {
        self.surface = surface.clone();
        self.slot_of.iter_mut().for_each(|s| *s = NO_SLOT);
        self.n_slots = 0;
        self.tile_of_slot.clear();
        self.used_at.clear();
        self.free.clear();
        self.host.clear();
        self.last_committed.clear();
        self.fps.clear();
        self.tiles.clear();
        self.commit_tiles.clear();
        self.leaving_tiles.clear();
        self.step = 0;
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
        let all: Vec<u32> = (0..self.spec.n_tiles()).collect();
        self.allocate(&all)?;
        let slots: Vec<u32> = (0..self.spec.n_tiles())
            .map(|t| self.slot_of[t as usize])
            .collect();
        self.kernels.write_tiles(&slots, cells)
    }

    /// The cells of the window of `nx` × `ny` cells from cell (`ix0`, `iy0`), row by row
    /// from the window's −y edge (row-major, x fastest). Only the tiles the window touches
    /// are read back; untouched tiles are virgin.
    pub fn window_cells(
        &mut self,
        ix0: u32,
        iy0: u32,
        nx: u32,
        ny: u32,
    ) -> Result<Vec<Cell>, Error> {
        let g = self.spec;
        if nx == 0 || ny == 0 || ix0 + nx > g.nx || iy0 + ny > g.ny {
            return Err(Error::Argument(format!(
                "window of {nx}×{ny} cells from ({ix0}, {iy0}) is not inside the {}×{} grid",
                g.nx, g.ny
            )));
        }
        let (tx0, tx1) = (ix0 / TILE, (ix0 + nx - 1) / TILE);
        let (ty0, ty1) = (iy0 / TILE, (iy0 + ny - 1) / TILE);
        let tiles: Vec<u32> = (ty0..=ty1)
            .flat_map(|ty| (tx0..=tx1).map(move |tx| ty * g.ntx() + tx))
            .collect();
        let slots: Vec<u32> = tiles
            .iter()
            .map(|&t| self.slot_of[t as usize])
            .filter(|&s| s != NO_SLOT)
            .collect();
        let resident = if slots.is_empty() {
            Vec::new()
        } else {
            self.kernels.read_tiles(&slots)?
        };
        let tc = TILE_CELLS as usize;
        let mut by_tile: HashMap<u32, Vec<Cell>> = HashMap::with_capacity(tiles.len());
        let mut next = 0;
        for &t in &tiles {
            let cells = match self.slot_of[t as usize] {
                NO_SLOT => match self.host.get(&t) {
                    Some(c) => c.clone(),
                    None => g.virgin_tile(t, &self.surface),
                },
                _ => {
                    next += 1;
                    resident[(next - 1) * tc..next * tc].to_vec()
                }
            };
            by_tile.insert(t, cells);
        }
        let mut out = Vec::with_capacity(nx as usize * ny as usize);
        for iy in iy0..iy0 + ny {
            for ix in ix0..ix0 + nx {
                let t = (iy / TILE) * g.ntx() + ix / TILE;
                out.push(by_tile[&t][((iy % TILE) * TILE + ix % TILE) as usize]);
            }
        }
        Ok(out)
    }

    /// Every cell in tile-major order (see [`GridSpec::index`]): stored tiles read back,
    /// untouched tiles virgin. Costs the stored tiles' size in transfer and the whole grid
    /// in host memory: for tests and small grids; renders pool on the device instead.
    pub fn cells(&mut self) -> Result<Vec<Cell>, Error> {
        let (table, stored) = self.stored()?;
        let tc = TILE_CELLS as usize;
        let mut out = Vec::with_capacity(self.spec.storage_len());
        for t in 0..self.spec.n_tiles() {
            match table[t as usize] {
                NO_SLOT => out.extend(self.spec.virgin_tile(t, &self.surface)),
                i => out.extend_from_slice(&stored[i as usize * tc..(i as usize + 1) * tc]),
            }
        }
        Ok(out)
    }
}
