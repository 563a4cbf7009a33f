//! The seam between the soil grid and the devices that run its kernels: the [`Kernels`]
//! trait (implemented by [`crate::gpu::GpuKernels`] and its CPU twin
//! [`crate::cpu::CpuKernels`]), the passes a step is made of and their [`Schedule`], the
//! inputs of one dispatch, and the description of the device for reports. Only
//! [`crate::soil_grid::SoilGrid`] calls a `Kernels`.

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::{Cell, DispatchParams};
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilTable;

/// One pass of the soil's kernels, by the kernel it runs. Each kind of grid call is a list of
/// them ([`Schedule`]): the GPU records a list into one command encoder, the CPU twins run
/// it in order through [`crate::cpu::KERNELS`], so both backends follow one schedule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    /// `contact` over the listed tiles' dispatch groups (with `contact_params.fused` it
    /// commits the cells it evaluates). On the GPU it reads the tiles' copy in the cell
    /// texture, which the pass makes first; the twin reads the same values in place.
    Contact,
    /// `reduce_blocks` then `reduce`: the per-footprint sums, which come back as the list's
    /// result.
    Reduce,
    /// `commit` over the commit tiles.
    Commit,
    /// `deposit`: each footprint's flow onto its band cells (a flow step with no sweep).
    Deposit,
    /// `copy_listed_cells`: the listed tiles as they stand, for the sweep after it to read.
    Copy,
    /// `relax`: one repose sweep over the listed tiles, reading their copy.
    Relax,
    /// `relax` with the deposit on it: the first sweep of a step that deposits.
    RelaxDeposit,
}

impl Pass {
    /// Every pass, in the order [`crate::cpu::KERNELS`] registers their twins.
    pub const ALL: [Pass; 7] = [
        Pass::Contact,
        Pass::Reduce,
        Pass::Commit,
        Pass::Deposit,
        Pass::Copy,
        Pass::Relax,
        Pass::RelaxDeposit,
    ];

    /// Whether the pass moves soil (the flow kernels' bindings).
    pub fn is_flow(self) -> bool {
        matches!(
            self,
            Pass::Deposit | Pass::Copy | Pass::Relax | Pass::RelaxDeposit
        )
    }
}

/// The pass lists of the grid's calls, built once by [`crate::soil_grid::SoilGrid`] from
/// the scene's switches (soil flow on, its sweeps per step).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// A trial evaluation: contact, reduce (no history changes).
    pub evaluate: Vec<Pass>,
    /// The commit of the last evaluation.
    pub commit: Vec<Pass>,
    /// A fused step: contact (committing as it evaluates), reduce, commit (the tiles left
    /// behind).
    pub step: Vec<Pass>,
    /// After a committed step, the soil flow (empty without it): the deposit, or, with
    /// sweeps, the first sweep carrying it and the rest.
    pub flow: Vec<Pass>,
}

impl Schedule {
    /// The lists for a scene whose soil flows (`flow`) with `iterations` sweeps per step.
    pub fn new(flow: bool, iterations: u32) -> Self {
        Schedule {
            evaluate: vec![Pass::Contact, Pass::Reduce],
            commit: vec![Pass::Commit],
            step: vec![Pass::Contact, Pass::Reduce, Pass::Commit],
            flow: if flow {
                Self::sweeps(iterations, true)
            } else {
                Vec::new()
            },
        }
    }

    /// `n` repose sweeps, each reading a fresh copy of the tiles; with `deposit` the first
    /// carries the deposit (or, with no sweep, the deposit runs alone).
    pub fn sweeps(n: u32, deposit: bool) -> Vec<Pass> {
        if n == 0 {
            return if deposit {
                vec![Pass::Deposit]
            } else {
                Vec::new()
            };
        }
        (0..n)
            .flat_map(|k| {
                let relax = if deposit && k == 0 {
                    Pass::RelaxDeposit
                } else {
                    Pass::Relax
                };
                [Pass::Copy, relax]
            })
            .collect()
    }
}

/// What a kernel set needs for one list of passes.
pub struct StepInputs<'a> {
    /// Uniforms for contact/reduce (n_tiles = active tiles).
    pub contact_params: &'a DispatchParams,
    /// Uniforms for commit (n_tiles = the commit list's length).
    pub commit_params: &'a DispatchParams,
    /// The scene's soils (entry 0: `[soil]`).
    pub soils: &'a SoilTable,
    /// Footprints.
    pub fps: &'a [Footprint],
    /// Tiles under the footprints now: `[tile entry, storage slot]` (see [`crate::grid::tiles`]).
    pub tiles: &'a [[u32; 2]],
    /// Tiles to commit, same form.
    pub commit_tiles: &'a [[u32; 2]],
    /// The sweeps' neighbour table ([`crate::grid::relax::flow_neighbours`] of `tiles`;
    /// empty for lists without a sweep).
    pub nbr: &'a [[u32; 4]],
    /// The footprints' belt profiles (`BELT_H`: [`crate::wrench::MAX_BELT_NODES`] node
    /// heights [m] per footprint, in list order; empty when no footprint has a belt).
    pub belt: &'a [f32],
}

/// Which device ran the kernels (for summary.json).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BackendInfo {
    /// Adapter name.
    pub name: String,
    /// Device type (DiscreteGpu, Cpu, ...).
    pub device_type: String,
    /// Graphics backend (Vulkan, ...; "rust" for the CPU twin).
    pub backend: String,
}

/// A set of kernels over a resident store of tiles (256 cells each, addressed by slot).
pub trait Kernels: Send {
    /// Make room for at least `slots` tiles, keeping what is stored.
    fn reserve_slots(&mut self, slots: usize) -> Result<(), Error>;
    /// Store `cells` (256 per slot, in the order of `slots`) at the given slots.
    fn write_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), Error>;
    /// Read slots `0..n` back (tests and final outputs only: it costs the rut's size).
    fn read_slots(&mut self, n: usize) -> Result<Vec<Cell>, Error>;
    /// Read the given slots back, 256 cells each in the order of `slots` (tiles leaving
    /// the device for host memory).
    fn read_tiles(&mut self, slots: &[u32]) -> Result<Vec<Cell>, Error>;
    /// The most slots one cell store can hold (the device's storage-binding limit).
    fn max_slots(&self) -> usize;
    /// The most tiles one step may list: [`crate::grid::MAX_REDUCED_TILES`] (what
    /// `reduce` sums), or fewer where the device binds less.
    fn max_step_tiles(&self) -> usize {
        crate::grid::MAX_REDUCED_TILES
    }
    /// Bytes copied back from the device so far (0 for the CPU twin).
    fn bytes_read_back(&self) -> u64 {
        0
    }
    /// Run `passes` in order ([`Schedule`]); returns the `MAX_FP × NCOMP` reduced
    /// components when the list has [`Pass::Reduce`], else nothing.
    fn run(&mut self, passes: &[Pass], i: &StepInputs) -> Result<Vec<f32>, Error>;
    /// The belt rows of the last list with [`Pass::Reduce`] whose footprints had a belt:
    /// per footprint and profile node, the pressure force and the shear force along the
    /// track, in integers of 1/[`crate::wrench::BELT_ROW_SCALE`] N
    /// (`2 × MAX_FP × MAX_BELT_NODES`); empty otherwise.
    fn belt_rows(&self) -> &[i32] {
        &[]
    }
    /// Render a rut map from the stored tiles (`table`: tile id → slot) with colormap `lut`
    /// (`soils`: for fields recomputed from the cell state, the shear stress).
    fn render(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soils: &SoilTable,
    ) -> Result<RenderedMap, Error>;
    /// The device behind these kernels.
    /// Render the oblique 3-D view: pool the region into the mesh `pool` describes, draw it
    /// with `v`'s camera and light and the footprint `lines` (pairs of points) into a
    /// `size` image. Only the GPU path has a raster pipeline.
    #[allow(clippy::too_many_arguments)]
    fn view(
        &mut self,
        _pool: &RenderParams,
        _v: &crate::view::ViewParams,
        _table: &[u32],
        _lut: &[u32],
        _soils: &SoilTable,
        _lines: &[[f32; 3]],
        _base: &[f32],
        _size: (u32, u32),
    ) -> Result<crate::view::ViewImage, Error> {
        Err(Error::Argument(
            "--view oblique needs a Vulkan adapter (a GPU or the software one); --adapter cpu has no raster pipeline".into(),
        ))
    }
    /// The device's name, type and backend.
    fn describe(&self) -> BackendInfo;
}
