//! CPU twins of the WGSL kernels: one file per shader, each function named and structured
//! as its WGSL original (`soil.rs` twins `soil.wgsl`, `footprints.rs` twins `footprints.wgsl`). They are
//! the oracle the tests compare the GPU path against, and the `--adapter cpu` backend for
//! machines without any Vulkan driver. Their structure follows the kernels, never the
//! other way round.

pub mod belt;
mod commit;
mod contact;
pub mod flow;
pub mod footprints;
pub mod pressure;
pub mod reduce;
pub mod render;
pub mod shear;
pub mod soil;

pub use commit::{commit, commit_cell};
pub use contact::{contact, contribution, group_first, group_of};
pub use reduce::{reduce, reduce_blocks};

use crate::error::Error;
use crate::grid::{Cell, TILE_CELLS};
use crate::kernels::{BackendInfo, Kernels, Pass, StepInputs};
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilTable;

/// The kernels run on the CPU, over a cell vector in the device's slot layout; the contact
/// kernel's tiles spread over `threads` threads ([`CpuKernels::default`]: one per core).
pub struct CpuKernels {
    threads: usize,
    cells: Vec<Cell>,
    partials: Vec<f32>,
    /// The listed tiles' copy a sweep reads (the GPU's cell texture).
    tex: Vec<Cell>,
    /// The last reduction's components.
    wrenches: Vec<f32>,
    /// The last contact pass's belt rows (the GPU's `belt_rows`).
    belt_rows: Vec<i32>,
}

/// A pass's CPU twin: one signature for all, the kernels' state and the list's inputs.
pub type CpuPass = fn(&mut CpuKernels, &StepInputs);

/// The twin of every [`Pass`], registered beside its kernel's twin; [`CpuKernels`] runs a
/// list through it (as the GPU records the same list). `tests/twin.rs` checks every pass
/// has one.
pub static KERNELS: [(Pass, CpuPass); 7] = [
    (Pass::Contact, contact::contact_pass),
    (Pass::Reduce, reduce::reduce_pass),
    (Pass::Commit, commit::commit_pass),
    (Pass::Deposit, flow::deposit_pass),
    (Pass::Copy, flow::copy_pass),
    (Pass::Relax, flow::relax_pass),
    (Pass::RelaxDeposit, flow::relax_deposit_pass),
];

/// The twin [`KERNELS`] registers for `pass`.
pub fn twin_of(pass: Pass) -> CpuPass {
    KERNELS
        .iter()
        .find(|(p, _)| *p == pass)
        .map(|(_, f)| *f)
        .expect("every pass has its twin in KERNELS")
}

impl Default for CpuKernels {
    /// One thread per core the process may use.
    fn default() -> Self {
        Self::with_threads(std::thread::available_parallelism().map_or(1, |n| n.get()))
    }
}

impl CpuKernels {
    /// The kernels on at most `threads` threads (1: the one calling, as the benchmark's
    /// one-core twin); results do not depend on it.
    pub fn with_threads(threads: usize) -> Self {
        CpuKernels {
            threads: threads.max(1),
            cells: Vec::new(),
            partials: Vec::new(),
            tex: Vec::new(),
            wrenches: Vec::new(),
            belt_rows: Vec::new(),
        }
    }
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
    fn read_tiles(&mut self, slots: &[u32]) -> Result<Vec<Cell>, Error> {
        let tc = TILE_CELLS as usize;
        let mut out = Vec::with_capacity(slots.len() * tc);
        for &s in slots {
            out.extend_from_slice(&self.cells[s as usize * tc..(s as usize + 1) * tc]);
        }
        Ok(out)
    }
    fn max_slots(&self) -> usize {
        // Host memory is the limit; a tile entry addresses at most this many tiles anyway.
        crate::grid::tiles::TILE_ID_MASK as usize
    }
    fn run(&mut self, passes: &[Pass], i: &StepInputs) -> Result<Vec<f32>, Error> {
        for &p in passes {
            twin_of(p)(self, i);
        }
        Ok(if passes.contains(&Pass::Reduce) {
            std::mem::take(&mut self.wrenches)
        } else {
            Vec::new()
        })
    }
    fn belt_rows(&self) -> &[i32] {
        &self.belt_rows
    }
    fn render(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soil: &SoilTable,
    ) -> Result<RenderedMap, Error> {
        let (pooled, top, berm) = render::pool(p, table, &self.cells, soil);
        Ok(render::render(p, &pooled, top, berm, lut))
    }
    fn describe(&self) -> BackendInfo {
        BackendInfo {
            name: "CPU twin".into(),
            device_type: "Cpu".into(),
            backend: "rust".into(),
        }
    }
}
