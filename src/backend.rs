//! The soil grid front end: owns the footprints, the active-tile lists and the step
//! counter, and drives one set of kernels (GPU or CPU twin) through contact → reduce → commit.

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::{Cell, GridSpec, InitialSurface, Params, TILE_CELLS};
use crate::soil::SoilGpu;
use crate::wrench::{decode, Wrench, MAX_FP};

/// Low 24 bits of a tile entry: the tile id; the high 8 bits are the footprint mask.
pub const TILE_ID_MASK: u32 = 0xFF_FFFF;
/// Slot table value of a tile that has never been touched (its cells are virgin).
pub const NO_SLOT: u32 = u32::MAX;

/// What a kernel set needs for one evaluation / commit.
pub struct StepInputs<'a> {
    /// Params for contact/reduce (n_tiles = active tiles).
    pub contact_params: &'a Params,
    /// Params for commit (n_tiles = active ∪ previously active tiles).
    pub commit_params: &'a Params,
    /// Soil.
    pub soil: &'a SoilGpu,
    /// Footprints.
    pub fps: &'a [Footprint],
    /// Tiles under the footprints now: [tile_id | footprint_mask << 24, storage slot].
    pub tiles: &'a [[u32; 2]],
    /// Tiles to commit, same form.
    pub commit_tiles: &'a [[u32; 2]],
}

/// Which device ran the kernels (for summary.json).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BackendInfo {
    /// Adapter name.
    pub name: String,
    /// Device type (DiscreteGpu, Cpu, ...).
    pub device_type: String,
    /// Graphics backend (Vulkan, ...).
    pub backend: String,
}

/// A set of kernels over a resident store of tiles (256 cells each, addressed by slot).
pub trait Kernels {
    /// Make room for at least `slots` tiles, keeping what is stored.
    fn reserve_slots(&mut self, slots: usize) -> Result<(), Error>;
    /// Store `cells` (256 per slot, in the order of `slots`) at the given slots.
    fn write_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), Error>;
    /// Read slots `0..n` back (tests and final outputs only: it costs the rut's size).
    fn read_slots(&mut self, n: usize) -> Result<Vec<Cell>, Error>;
    /// Bytes copied back from the device so far (0 for the CPU twin).
    fn bytes_read_back(&self) -> u64 {
        0
    }
    /// contact + reduce; returns `MAX_FP × NCOMP` reduced components. Changes no history.
    fn evaluate(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error>;
    /// commit the step for the given footprints.
    fn commit(&mut self, i: &StepInputs) -> Result<(), Error>;
    /// A fused step (one submission on the GPU): contact with `contact_params.fused = 1`
    /// commits the cells it evaluates; commit then releases `commit_tiles` (the tiles left
    /// behind).
    fn step(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        let w = self.evaluate(i)?;
        self.commit(i)?;
        Ok(w)
    }
    /// Render a rut map from the stored tiles (`table`: tile id → slot) with colormap `lut`.
    fn render(
        &mut self,
        p: &crate::render::RenderParams,
        table: &[u32],
        lut: &[u32],
    ) -> Result<crate::render::RenderedMap, Error>;
    /// The device behind these kernels.
    fn describe(&self) -> BackendInfo;
}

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
    tiles: Vec<[u32; 2]>,
    commit_tiles: Vec<[u32; 2]>,
    /// Tiles committed last step but out of reach now (the fused step's commit list).
    leaving_tiles: Vec<[u32; 2]>,
    last_committed: Vec<u32>,
    step: u32,
    dt_s: f32,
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
            return Err(Error::Physics(format!(
                "grid of {} tiles exceeds the {} tiles a tile entry can address; use a coarser terrain.cell_m",
                spec.n_tiles(),
                TILE_ID_MASK
            )));
        }
        Ok(SoilGrid {
            spec,
            soil,
            surface: surface.clone(),
            kernels,
            slot_of: vec![NO_SLOT; spec.n_tiles() as usize],
            n_slots: 0,
            fps: Vec::new(),
            tiles: Vec::new(),
            commit_tiles: Vec::new(),
            leaving_tiles: Vec::new(),
            last_committed: Vec::new(),
            step: 0,
            dt_s: 1e-3,
        })
    }

    /// The grid, soil and original surface a scene describes, on `kernels`.
    pub fn for_scene(
        scene: &crate::scene::Scene,
        kernels: Box<dyn Kernels>,
    ) -> Result<Self, Error> {
        SoilGrid::new(
            scene.grid_spec(),
            scene.soil_gpu()?,
            &scene.initial_surface()?,
            kernels,
        )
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

    /// The kernels (for rendering and transfer accounting).
    pub fn kernels_mut(&mut self) -> &mut dyn Kernels {
        self.kernels.as_mut()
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
    /// Set the time step used for shear-displacement growth [s].
    pub fn set_dt(&mut self, dt_s: f32) {
        self.dt_s = dt_s;
    }

    /// Set the footprints of this step (at most [`MAX_FP`]) and the tiles they can touch.
    pub fn set_footprints(&mut self, fps: &[Footprint]) -> Result<(), Error> {
        if fps.len() > MAX_FP {
            return Err(Error::TooManyFootprints {
                n: fps.len(),
                max: MAX_FP,
            });
        }
        self.fps = fps.to_vec();
        // Tile entries are `tile_id | footprint_mask << 24` (see contact.wgsl).
        let margin = 2.0 * self.spec.cell_m;
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let mut ids = Vec::new();
        for (k, fp) in fps.iter().enumerate() {
            let (x0, x1, y0, y1) = fp.bounds(margin);
            ids.clear();
            self.spec.tiles_in_rect(x0, x1, y0, y1, &mut ids);
            pairs.extend(ids.iter().map(|&t| (t, 1u32 << k)));
        }
        for &t in &self.last_committed {
            pairs.push((t & TILE_ID_MASK, 0));
        }
        pairs.sort_unstable();
        let merge = |pairs: &[(u32, u32)], keep_empty: bool| -> Vec<u32> {
            let mut out: Vec<u32> = Vec::new();
            let mut last = u32::MAX;
            for &(t, m) in pairs {
                if m == 0 && !keep_empty {
                    continue;
                }
                if t == last {
                    *out.last_mut().expect("pushed before") |= m << 24;
                } else {
                    out.push(t | m << 24);
                    last = t;
                }
            }
            out
        };
        let tiles = merge(&pairs, false);
        let commit_tiles = merge(&pairs, true);
        self.allocate(commit_tiles.iter().map(|e| e & TILE_ID_MASK))?;
        let with_slot = |v: Vec<u32>, slot_of: &[u32]| -> Vec<[u32; 2]> {
            v.into_iter()
                .map(|e| [e, slot_of[(e & TILE_ID_MASK) as usize]])
                .collect()
        };
        self.tiles = with_slot(tiles, &self.slot_of);
        self.commit_tiles = with_slot(commit_tiles, &self.slot_of);
        // Both lists are sorted by tile id: the leaving tiles are those with mask 0.
        self.leaving_tiles = self
            .commit_tiles
            .iter()
            .copied()
            .filter(|e| e[0] >> 24 == 0)
            .collect();
        Ok(())
    }

    /// Tiles under the current footprints, as [`tile_id | footprint_mask << 24`, slot].
    pub fn active_tiles(&self) -> &[[u32; 2]] {
        &self.tiles
    }

    fn params(&self, n_tiles: usize) -> Params {
        Params {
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
        self.last_committed = self.tiles.iter().map(|e| e[0] & TILE_ID_MASK).collect();
        self.step += 1;
    }

    /// Soil wrench on each footprint at the current poses, without changing the soil.
    pub fn evaluate(&mut self) -> Result<Vec<Wrench>, Error> {
        let n = self.fps.len();
        let raw = self.run(false, |k, i| k.evaluate(i))?;
        Ok(decode(&raw, n))
    }

    /// Commit the current poses into the soil history.
    pub fn commit(&mut self) -> Result<(), Error> {
        self.run(false, |k, i| k.commit(i))?;
        self.after_commit();
        Ok(())
    }

    /// Evaluate and commit in one go; returns the wrenches at the current poses.
    pub fn step(&mut self) -> Result<Vec<Wrench>, Error> {
        let n = self.fps.len();
        let raw = self.run(true, |k, i| k.step(i))?;
        self.after_commit();
        Ok(decode(&raw, n))
    }

    /// Restore stored tiles (a saved state's slot table and cells).
    pub fn load_tiles(&mut self, table: &[u32], cells: &[Cell]) -> Result<(), Error> {
        if table.len() != self.slot_of.len() || !cells.len().is_multiple_of(TILE_CELLS as usize) {
            return Err(Error::Physics("saved state does not match the grid".into()));
        }
        let n = cells.len() / TILE_CELLS as usize;
        self.kernels.reserve_slots(n)?;
        let slots: Vec<u32> = (0..n as u32).collect();
        self.kernels.write_tiles(&slots, cells)?;
        self.slot_of.copy_from_slice(table);
        self.n_slots = n;
        Ok(())
    }

    /// Render a rut map on the kernels' device; only the image comes back.
    pub fn render(
        &mut self,
        req: &crate::render::MapRequest,
    ) -> Result<crate::render::RenderedMap, Error> {
        let p = req.params(&self.spec);
        if p.out_w == 0 || p.out_h == 0 || p.out_w > 16384 || p.out_h > 16384 {
            return Err(Error::Physics(format!(
                "map size {}×{} px; allowed 1…16384 per side",
                p.out_w, p.out_h
            )));
        }
        let lut = crate::render::viridis_lut();
        self.kernels.render(&p, &self.slot_of, &lut)
    }

    /// Start over on virgin soil on `surface`.
    pub fn reset(&mut self, surface: &InitialSurface) -> Result<(), Error> {
        self.surface = surface.clone();
        self.slot_of.iter_mut().for_each(|s| *s = NO_SLOT);
        self.n_slots = 0;
        self.last_committed.clear();
        self.fps.clear();
        self.tiles.clear();
        self.commit_tiles.clear();
        self.leaving_tiles.clear();
        self.step = 0;
        Ok(())
    }

    /// Replace every cell (tile-major order, see [`GridSpec::index`]); for saved states and
    /// tests. Every tile is stored afterwards.
    pub fn upload_cells(&mut self, cells: &[Cell]) -> Result<(), Error> {
        if cells.len() != self.spec.storage_len() {
            return Err(Error::Physics(format!(
                "cell state has {} cells, the grid needs {}",
                cells.len(),
                self.spec.storage_len()
            )));
        }
        self.allocate(0..self.spec.n_tiles())?;
        let slots: Vec<u32> = (0..self.spec.n_tiles())
            .map(|t| self.slot_of[t as usize])
            .collect();
        self.kernels.write_tiles(&slots, cells)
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
