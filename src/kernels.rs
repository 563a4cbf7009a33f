//! The seam between the soil grid and the devices that run its kernels: the [`Kernels`]
//! trait (implemented by [`crate::gpu::GpuKernels`] and its CPU twin
//! [`crate::cpu::CpuKernels`]), the inputs of one dispatch, and the description of the
//! device for reports. Only [`crate::soil_grid::SoilGrid`] calls a `Kernels`.

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::{Cell, DispatchParams};
use crate::render::{RenderParams, RenderedMap};
use crate::soil::SoilTable;

/// What a kernel set needs for one evaluation / commit.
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
    /// Soil flow over `i.tiles` (docs/physics.md, "Soil flow"), after a commit: with
    /// `deposit`, the last reduction's flow goes onto each footprint's band cells; then
    /// `iterations` repose-relaxation sweeps. `nbr` is the sweep's neighbour table
    /// ([`crate::grid::relax::flow_neighbours`] of `i.tiles`).
    fn flow(
        &mut self,
        i: &StepInputs,
        nbr: &[[u32; 4]],
        deposit: bool,
        iterations: u32,
    ) -> Result<(), Error>;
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
