//! CPU twins of the WGSL kernels (same names and loop structure). They are the oracle the
//! tests compare the GPU path against, and a backend in their own right for tiny runs.

mod commit;
mod contact;
mod reduce;
pub mod render;

pub use commit::{commit, commit_cell};
pub use contact::{contact, contribution};
pub use reduce::reduce;

use crate::backend::{Kernels, StepInputs};
use crate::error::Error;
use crate::grid::{Cell, TILE_CELLS};

/// The kernels run on the CPU, over a cell vector in the same tile-major layout.
#[derive(Default)]
pub struct CpuKernels {
    cells: Vec<Cell>,
    partials: Vec<f32>,
}

impl Kernels for CpuKernels {
    fn reserve_slots(&mut self, slots: usize) -> Result<(), Error> {
        let n = slots * TILE_CELLS as usize;
        if self.cells.len() < n {
            self.cells.resize(n, Cell::default());
        }
        Ok(())
    }
    fn write_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), Error> {
        let tc = TILE_CELLS as usize;
        for (k, &s) in slots.iter().enumerate() {
            let at = s as usize * tc;
            self.cells[at..at + tc].copy_from_slice(&cells[k * tc..(k + 1) * tc]);
        }
        Ok(())
    }
    fn read_slots(&mut self, n: usize) -> Result<Vec<Cell>, Error> {
        Ok(self.cells[..n * TILE_CELLS as usize].to_vec())
    }
    fn evaluate(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        contact(
            i.contact_params,
            i.soil,
            i.fps,
            i.tiles,
            &mut self.cells,
            &mut self.partials,
        );
        Ok(reduce(i.contact_params, &self.partials))
    }
    fn commit(&mut self, i: &StepInputs) -> Result<(), Error> {
        commit(
            i.commit_params,
            i.soil,
            i.fps,
            i.commit_tiles,
            &mut self.cells,
        );
        Ok(())
    }
    fn render(
        &mut self,
        p: &crate::render::RenderParams,
        table: &[u32],
        lut: &[u32],
    ) -> Result<crate::render::RenderedMap, Error> {
        let (pooled, top) = render::pool(p, table, &self.cells);
        Ok(render::render(p, &pooled, top, lut))
    }
    fn describe(&self) -> crate::backend::BackendInfo {
        crate::backend::BackendInfo {
            name: "CPU twin".into(),
            device_type: "Cpu".into(),
            backend: "rust".into(),
        }
    }
}
