//! The tile store: which terrain tiles hold cells on the device (a slot table), which were
//! moved to host memory to make room (longest unused first), and reading them back.
//! Untouched tiles are virgin and stored nowhere.

use std::collections::{BTreeMap, HashMap};

use crate::error::Error;
use crate::grid::soil_map::SoilMap;
use crate::grid::tiles::NO_SLOT;
use crate::grid::{Cell, GridSpec, InitialSurface, TILE, TILE_CELLS};
use crate::kernels::Kernels;

use super::SoilGrid;

/// Bytes of one stored tile.
pub(super) const TILE_BYTES: u64 = (TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64;

/// The slot table and the tiles in host memory.
pub struct TileStore {
    /// Storage slot of every tile on the device, [`NO_SLOT`] while it is untouched (virgin)
    /// or held in host memory.
    pub(super) slot_of: Vec<u32>,
    /// Device slots ever used (the high-water mark; some may be free).
    pub(super) n_slots: usize,
    /// Most tiles held on the device at once: the adapter's storage-binding limit, or lower.
    pub(super) resident_cap: usize,
    /// Tile held by each slot ([`NO_SLOT`] for a free slot).
    tile_of_slot: Vec<u32>,
    /// Step at which each slot was last dispatched: eviction takes the oldest first.
    used_at: Vec<u32>,
    /// Slots freed by eviction, reused before new ones.
    free: Vec<u32>,
    /// Tiles moved to host memory to make room, by tile id (256 cells each).
    pub(super) host: BTreeMap<u32, Vec<Cell>>,
}

impl TileStore {
    /// An empty store for `n_tiles` tiles, at most `resident_cap` on the device.
    pub fn new(n_tiles: usize, resident_cap: usize) -> Self {
        TileStore {
            slot_of: vec![NO_SLOT; n_tiles],
            n_slots: 0,
            resident_cap,
            tile_of_slot: Vec::new(),
            used_at: Vec::new(),
            free: Vec::new(),
            host: BTreeMap::new(),
        }
    }

    /// Forget every tile (they are virgin again).
    pub fn clear(&mut self) {
        self.slot_of.iter_mut().for_each(|s| *s = NO_SLOT);
        self.n_slots = 0;
        self.tile_of_slot.clear();
        self.used_at.clear();
        self.free.clear();
        self.host.clear();
    }

    /// Device slot of tile `tile`, if it is on the device.
    pub fn slot(&self, tile: u32) -> Option<u32> {
        self.slot_of
            .get(tile as usize)
            .copied()
            .filter(|&s| s != NO_SLOT)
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
        self.n_slots as u64 * TILE_BYTES
    }

    /// Host memory of the tiles moved off the device [bytes].
    pub fn host_cell_bytes(&self) -> u64 {
        self.host.len() as u64 * TILE_BYTES
    }

    /// Give every tile in `ids` (this step's dispatch, step `step`) a storage slot: virgin
    /// cells for new tiles, the saved cells for tiles coming back from host memory; mark
    /// them used now.
    pub fn allocate(
        &mut self,
        k: &mut dyn Kernels,
        spec: &GridSpec,
        surface: &InitialSurface,
        map: Option<&SoilMap>,
        ids: &[u32],
        step: u32,
    ) -> Result<(), Error> {
        let mut new_ids = Vec::new();
        for &t in ids {
            match self.slot(t) {
                Some(s) => self.used_at[s as usize] = step,
                None => new_ids.push(t),
            }
        }
        if new_ids.is_empty() {
            return Ok(());
        }
        let room = self.free.len() + self.resident_cap.saturating_sub(self.n_slots);
        if new_ids.len() > room {
            self.evict(k, new_ids.len() - room, new_ids.len(), step)?;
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
            self.used_at[s as usize] = step;
            match self.host.remove(&t) {
                Some(c) => cells.extend(c),
                None => cells.extend(spec.virgin_tile_on(t, surface, map)),
            }
            slots.push(s);
        }
        k.reserve_slots(self.n_slots)?;
        k.write_tiles(&slots, &cells)
    }

    /// Move at least `n` tiles not dispatched at step `step` to host memory, the longest
    /// unused first (an eighth of the device's tiles at once, so the copies are few and
    /// large), to make room for `wanted` new ones.
    fn evict(
        &mut self,
        k: &mut dyn Kernels,
        n: usize,
        wanted: usize,
        step: u32,
    ) -> Result<(), Error> {
        let mut cand: Vec<(u32, u32)> = (0..self.n_slots)
            .filter(|&s| self.tile_of_slot[s] != NO_SLOT && self.used_at[s] < step)
            .map(|s| (self.used_at[s], s as u32))
            .collect();
        if cand.len() < n {
            // This step's tiles: those already on the device and dispatched now, and the new.
            let reach = self.n_slots - self.free.len() - cand.len() + wanted;
            return Err(Error::GridTooLarge {
                cells: reach * TILE_CELLS as usize,
                bytes: reach as u64 * TILE_BYTES,
                limit: self.resident_cap as u64 * TILE_BYTES,
            });
        }
        cand.sort_unstable();
        let m = n.max(self.resident_cap / 8).min(cand.len());
        let mut slots: Vec<u32> = cand[..m].iter().map(|c| c.1).collect();
        slots.sort_unstable();
        let cells = k.read_tiles(&slots)?;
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

    /// Restore stored tiles (a saved state's slot table and cells): the first tiles the
    /// device can hold go onto it, the rest into host memory.
    pub fn load(
        &mut self,
        k: &mut dyn Kernels,
        table: &[u32],
        cells: &[Cell],
    ) -> Result<(), Error> {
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
        self.clear();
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
        k.reserve_slots(self.n_slots)?;
        k.write_tiles(&slots, &up)
    }

    /// Every stored tile (on the device or in host memory) in tile order: a table from tile
    /// id to an index into the cells (or [`NO_SLOT`]), and 256 cells per index.
    pub fn stored(&self, k: &mut dyn Kernels) -> Result<(Vec<u32>, Vec<Cell>), Error> {
        let resident = k.read_slots(self.n_slots)?;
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

    /// The tiles `tiles` as stored (read back from the device, from host memory, or
    /// virgin), by tile id.
    pub fn tiles(
        &self,
        k: &mut dyn Kernels,
        spec: &GridSpec,
        surface: &InitialSurface,
        map: Option<&SoilMap>,
        tiles: &[u32],
    ) -> Result<HashMap<u32, Vec<Cell>>, Error> {
        let slots: Vec<u32> = tiles
            .iter()
            .map(|&t| self.slot_of[t as usize])
            .filter(|&s| s != NO_SLOT)
            .collect();
        let resident = if slots.is_empty() {
            Vec::new()
        } else {
            k.read_tiles(&slots)?
        };
        let tc = TILE_CELLS as usize;
        let mut by_tile: HashMap<u32, Vec<Cell>> = HashMap::with_capacity(tiles.len());
        let mut next = 0;
        for &t in tiles {
            let cells = match self.slot_of[t as usize] {
                NO_SLOT => match self.host.get(&t) {
                    Some(c) => c.clone(),
                    None => spec.virgin_tile_on(t, surface, map),
                },
                _ => {
                    next += 1;
                    resident[(next - 1) * tc..next * tc].to_vec()
                }
            };
            by_tile.insert(t, cells);
        }
        Ok(by_tile)
    }

    /// The tile box (lowest and highest tile column and row) of every stored tile, if any.
    pub fn stored_box(&self, ntx: u32) -> Option<((u32, u32), (u32, u32))> {
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0u32, 0u32));
        for (t, &slot) in self.slot_of.iter().enumerate() {
            if slot == NO_SLOT && !self.host.contains_key(&(t as u32)) {
                continue;
            }
            let (tx, ty) = (t as u32 % ntx, t as u32 / ntx);
            lo = (lo.0.min(tx), lo.1.min(ty));
            hi = (hi.0.max(tx), hi.1.max(ty));
        }
        (lo.0 != u32::MAX).then_some((lo, hi))
    }
}

/// The tile of cell (ix, iy) and the cell's index in it.
pub fn tile_and_index(ix: u32, iy: u32, ntx: u32) -> (u32, usize) {
    (
        (iy / TILE) * ntx + ix / TILE,
        ((iy % TILE) * TILE + ix % TILE) as usize,
    )
}

/// The grid's view of its store.
impl SoilGrid {
    /// Hold at most `tiles` tiles on the device (at least the footprints' reach must fit):
    /// beyond it the tiles dispatched longest ago move to host memory and come back when a
    /// footprint reaches them again. The default is the adapter's storage-binding limit.
    pub fn set_resident_limit(&mut self, tiles: usize) {
        self.store.resident_cap = tiles.clamp(1, self.kernels.max_slots());
    }

    /// Most tiles held on the device at once.
    pub fn resident_limit(&self) -> usize {
        self.store.resident_cap
    }

    /// Give every tile in `ids` (this step's dispatch) a storage slot (see
    /// [`TileStore::allocate`]).
    pub(super) fn allocate(&mut self, ids: &[u32]) -> Result<(), Error> {
        self.store.allocate(
            self.kernels.as_mut(),
            &self.spec,
            &self.surface,
            self.soil_map.as_deref(),
            ids,
            self.step,
        )
    }

    /// Tiles stored so far: on the device and in host memory.
    pub fn stored_tiles(&self) -> usize {
        self.store.stored_tiles()
    }

    /// Tiles on the device now.
    pub fn resident_tiles(&self) -> usize {
        self.store.resident_tiles()
    }

    /// Device memory of the cell store [bytes] (every slot ever used).
    pub fn cell_bytes(&self) -> u64 {
        self.store.cell_bytes()
    }

    /// Host memory of the tiles moved off the device [bytes].
    pub fn host_cell_bytes(&self) -> u64 {
        self.store.host_cell_bytes()
    }

    /// Device slot of tile `tile`, if it is on the device.
    pub fn slot(&self, tile: u32) -> Option<u32> {
        self.store.slot(tile)
    }

    /// Restore stored tiles (a saved state's slot table and cells).
    pub fn load_tiles(&mut self, table: &[u32], cells: &[Cell]) -> Result<(), Error> {
        self.store.load(self.kernels.as_mut(), table, cells)
    }

    /// Every stored tile (on the device or in host memory) in tile order: a table from tile
    /// id to an index into the cells (or [`NO_SLOT`]), and 256 cells per index. Costs the
    /// rut's size in transfer: for saved states, final renders and tests.
    pub fn stored(&mut self) -> Result<(Vec<u32>, Vec<Cell>), Error> {
        self.store.stored(self.kernels.as_mut())
    }
}
