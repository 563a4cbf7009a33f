//! The soil grid front end: owns the footprints, the active-tile lists and the step
//! counter, and drives one set of kernels (GPU or CPU twin) through contact → reduce → commit.

use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::{Cell, GridSpec, InitialSurface, Params};
use crate::soil::SoilGpu;
use crate::wrench::{decode, Wrench, MAX_FP};

/// Low 24 bits of a tile entry: the tile id; the high 8 bits are the footprint mask.
pub const TILE_ID_MASK: u32 = 0xFF_FFFF;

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
    /// Tiles under the footprints now.
    pub tiles: &'a [u32],
    /// Tiles to commit.
    pub commit_tiles: &'a [u32],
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

/// A set of kernels over a resident cell buffer.
pub trait Kernels {
    /// Replace the cell buffer.
    fn upload_cells(&mut self, cells: &[Cell]) -> Result<(), Error>;
    /// Read the whole cell buffer back (tests and final outputs only: it costs the grid's size).
    fn read_cells(&mut self) -> Result<Vec<Cell>, Error>;
    /// contact + reduce; returns `MAX_FP × NCOMP` reduced components. Changes no history.
    fn evaluate(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error>;
    /// commit the step for the given footprints.
    fn commit(&mut self, i: &StepInputs) -> Result<(), Error>;
    /// contact + reduce + commit in one go (one submission on the GPU).
    fn step(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        let w = self.evaluate(i)?;
        self.commit(i)?;
        Ok(w)
    }
    /// The device behind these kernels.
    fn describe(&self) -> BackendInfo;
}

/// A soil grid with its kernels.
pub struct SoilGrid {
    spec: GridSpec,
    soil: SoilGpu,
    kernels: Box<dyn Kernels>,
    fps: Vec<Footprint>,
    tiles: Vec<u32>,
    commit_tiles: Vec<u32>,
    last_committed: Vec<u32>,
    step: u32,
    dt_s: f32,
}

impl SoilGrid {
    /// Build a grid of virgin cells on `surface` and upload it to `kernels`.
    pub fn new(
        spec: GridSpec,
        soil: SoilGpu,
        surface: &InitialSurface,
        mut kernels: Box<dyn Kernels>,
    ) -> Result<Self, Error> {
        kernels.upload_cells(&spec.build_cells(surface))?;
        Ok(SoilGrid {
            spec,
            soil,
            kernels,
            fps: Vec::new(),
            tiles: Vec::new(),
            commit_tiles: Vec::new(),
            last_committed: Vec::new(),
            step: 0,
            dt_s: 1e-3,
        })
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
        self.tiles = merge(&pairs, false);
        self.commit_tiles = merge(&pairs, true);
        Ok(())
    }

    /// Tiles under the current footprints, as `tile_id | footprint_mask << 24`.
    pub fn active_tiles(&self) -> &[u32] {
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
            pad0: 0,
            pad1: 0,
        }
    }

    fn run<T>(
        &mut self,
        f: impl FnOnce(&mut dyn Kernels, &StepInputs) -> Result<T, Error>,
    ) -> Result<T, Error> {
        let cp = self.params(self.tiles.len());
        let mp = self.params(self.commit_tiles.len());
        let inputs = StepInputs {
            contact_params: &cp,
            commit_params: &mp,
            soil: &self.soil,
            fps: &self.fps,
            tiles: &self.tiles,
            commit_tiles: &self.commit_tiles,
        };
        f(self.kernels.as_mut(), &inputs)
    }

    fn after_commit(&mut self) {
        self.last_committed.clone_from(&self.tiles);
        self.step += 1;
    }

    /// Soil wrench on each footprint at the current poses, without changing the soil.
    pub fn evaluate(&mut self) -> Result<Vec<Wrench>, Error> {
        let n = self.fps.len();
        let raw = self.run(|k, i| k.evaluate(i))?;
        Ok(decode(&raw, n))
    }

    /// Commit the current poses into the soil history.
    pub fn commit(&mut self) -> Result<(), Error> {
        self.run(|k, i| k.commit(i))?;
        self.after_commit();
        Ok(())
    }

    /// Evaluate and commit in one go; returns the wrenches at the current poses.
    pub fn step(&mut self) -> Result<Vec<Wrench>, Error> {
        let n = self.fps.len();
        let raw = self.run(|k, i| k.step(i))?;
        self.after_commit();
        Ok(decode(&raw, n))
    }

    /// Start over on virgin soil.
    pub fn reset(&mut self, surface: &InitialSurface) -> Result<(), Error> {
        self.kernels.upload_cells(&self.spec.build_cells(surface))?;
        self.last_committed.clear();
        self.fps.clear();
        self.tiles.clear();
        self.commit_tiles.clear();
        self.step = 0;
        Ok(())
    }

    /// Replace every cell (tile-major order, see [`GridSpec::index`]); for saved states and tests.
    pub fn upload_cells(&mut self, cells: &[Cell]) -> Result<(), Error> {
        if cells.len() != self.spec.storage_len() {
            return Err(Error::Physics(format!(
                "cell state has {} cells, the grid needs {}",
                cells.len(),
                self.spec.storage_len()
            )));
        }
        self.kernels.upload_cells(cells)
    }

    /// Read every cell back (tile-major order, see [`GridSpec::index`]).
    pub fn cells(&mut self) -> Result<Vec<Cell>, Error> {
        self.kernels.read_cells()
    }
}
