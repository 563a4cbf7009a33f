//! Soil flow on the grid: the volume bookkeeping and the flow kernels after each committed
//! step, and the final relaxation of every stored tile (docs/physics.md, "Soil flow").

use std::collections::{BTreeSet, HashMap};

use super::SoilGrid;
use crate::error::Error;
use crate::grid::relax::{beside, flow_neighbours, steep_tiles, tile_neighbours, RELAX_ROUND};
use crate::grid::{Cell, DispatchParams, TILE_CELLS};
use crate::kernels::{Schedule, StepInputs};
use crate::wrench::Wrench;

impl SoilGrid {
    /// After a committed step with wrenches `w`: add to the volume bookkeeping and run the
    /// flow kernels (deposit, then this step's relaxation sweeps).
    pub(super) fn after_flow(&mut self, w: &[Wrench]) -> Result<(), Error> {
        if !self.flow_on() {
            return Ok(());
        }
        let f = self.soils[0].flow_fraction as f64;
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
                self.soils[0].flow_fraction * x.displaced / x.ring_area
            } else {
                0.0
            };
        }
        let nbr = flow_neighbours(&self.spec, &self.tiles);
        self.run(false, |s| &s.flow, &nbr).map(|_| ())
    }

    /// Relax loose soil to the repose angle over the tiles on the device (at most
    /// `iterations` sweeps), e.g. once at the end of a run: the tiles the footprints left
    /// behind were only relaxed while they were under way. It sweeps, in rounds of
    /// [`RELAX_ROUND`] sweeps, the tiles where loose soil stands steeper than repose by more
    /// than [`crate::grid::relax::RELAX_STEEP`] of the repose rise and their neighbours
    /// (storing virgin ones a berm reaches), checking again after each round. Tiles moved
    /// to host memory keep their state.
    pub fn relax_all(&mut self, iterations: u32) -> Result<(), Error> {
        if !self.flow_on() || self.store.n_slots == 0 || iterations == 0 {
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
        beside(&g, &self.surface, &self.store.host, &mut known, &candidates);
        let mut hot = steep_tiles(&g, self.soils[0].tan_repose, &candidates, &known);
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
            let nbr = flow_neighbours(&self.spec, &all);
            let inputs = StepInputs {
                contact_params: &params,
                commit_params: &params,
                soils: &self.soils,
                fps: &[],
                tiles: &all,
                commit_tiles: &[],
                nbr: &nbr,
                belt: &[],
            };
            self.kernels.run(&Schedule::sweeps(n, false), &inputs)?;
            done += n;
            let after = self
                .kernels
                .read_tiles(&all.iter().map(|e| e[1]).collect::<Vec<_>>())?;
            for (i, e) in all.iter().enumerate() {
                known.insert(e[0], after[i * tc..(i + 1) * tc].to_vec());
            }
            beside(&g, &self.surface, &self.store.host, &mut known, &list);
            hot = steep_tiles(&g, self.soils[0].tan_repose, &list, &known);
        }
        Ok(())
    }
}
