//! The dense heightfield grid: cell layout, tile addressing and packing, initial surfaces.
//!
//! Cells are stored tile-major: 16 × 16 cell tiles, each tile's 256 cells contiguous,
//! tiles in row-major order. Kernels only visit the tiles a footprint can touch, so a
//! step costs in proportion to the contact patch, and a later sparse store only has to
//! map tile ids to slots.

mod cell;
mod dispatch;
pub mod relax;
pub mod soil_map;
mod surface;
pub mod tiles;

pub use cell::{Cell, F_BOGGED, F_IN_CONTACT, F_SHEARED_PREV, PASS_MASK, SOIL_ID_MASK, SOIL_SHIFT};
pub use dispatch::{
    ContactGroups, DispatchParams, MAX_REDUCED_TILES, PASSIVE_STRIP_CELLS, REDUCE_BLOCK,
};
pub use surface::{InitialSurface, SurfaceError};
pub use tiles::{TILE, TILE_CELLS};

/// Size and placement of a grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    /// Cells along x.
    pub nx: u32,
    /// Cells along y.
    pub ny: u32,
    /// Cell spacing h [m].
    pub cell_m: f32,
    /// World x of the lower-left corner [m].
    pub x0: f32,
    /// World y of the lower-left corner [m].
    pub y0: f32,
}

/// `v` to six significant digits, as a message shows a length computed in f32 (which
/// holds about seven): 2.6650002 reads 2.665.
pub fn shown(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(5 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

impl GridSpec {
    /// Tiles along x.
    pub fn ntx(&self) -> u32 {
        self.nx.div_ceil(TILE)
    }
    /// Tiles along y.
    pub fn nty(&self) -> u32 {
        self.ny.div_ceil(TILE)
    }
    /// Total tiles.
    pub fn n_tiles(&self) -> u32 {
        self.ntx() * self.nty()
    }
    /// Length of the cell buffer (whole tiles, so edge tiles are padded).
    pub fn storage_len(&self) -> usize {
        self.n_tiles() as usize * TILE_CELLS as usize
    }
    /// Storage index of cell (ix, iy).
    pub fn index(&self, ix: u32, iy: u32) -> usize {
        let tile = (iy / TILE) * self.ntx() + ix / TILE;
        (tile * TILE_CELLS + (iy % TILE) * TILE + ix % TILE) as usize
    }
    /// The terrain's x0, x1, y0, y1 [m] as messages show them ([`shown`]): 1450 cells of
    /// 0.02 m from −3.5 end at 25.5, where f32 arithmetic gives 25.499999.
    pub fn extent_shown(&self) -> [f64; 4] {
        let (x0, y0, h) = (self.x0 as f64, self.y0 as f64, self.cell_m as f64);
        [
            shown(x0),
            shown(x0 + self.nx as f64 * h),
            shown(y0),
            shown(y0 + self.ny as f64 * h),
        ]
    }
    /// World (x, y) of the centre of cell (ix, iy).
    pub fn center(&self, ix: u32, iy: u32) -> (f32, f32) {
        (
            self.x0 + (ix as f32 + 0.5) * self.cell_m,
            self.y0 + (iy as f32 + 0.5) * self.cell_m,
        )
    }
    /// Cell containing world point (x, y), if inside the grid.
    pub fn cell_at(&self, x: f32, y: f32) -> Option<(u32, u32)> {
        let fx = ((x - self.x0) / self.cell_m).floor();
        let fy = ((y - self.y0) / self.cell_m).floor();
        if fx < 0.0 || fy < 0.0 || fx >= self.nx as f32 || fy >= self.ny as f32 {
            return None;
        }
        Some((fx as u32, fy as u32))
    }
    /// The tile columns and rows [tx0, tx1] × [ty0, ty1] (inclusive) the world rectangle
    /// [xmin, xmax] × [ymin, ymax] overlaps, clipped to the grid; `None` off the grid.
    fn tile_span(&self, xmin: f32, xmax: f32, ymin: f32, ymax: f32) -> Option<[i64; 4]> {
        let span = self.cell_m * TILE as f32;
        let clampi = |v: f32, n: u32| -> i64 { (v.floor() as i64).clamp(0, n as i64 - 1) };
        let x_end = self.x0 + self.nx as f32 * self.cell_m;
        let y_end = self.y0 + self.ny as f32 * self.cell_m;
        if xmax < self.x0 || ymax < self.y0 || xmin > x_end || ymin > y_end {
            return None;
        }
        Some([
            clampi((xmin - self.x0) / span, self.ntx()),
            clampi((xmax - self.x0) / span, self.ntx()),
            clampi((ymin - self.y0) / span, self.nty()),
            clampi((ymax - self.y0) / span, self.nty()),
        ])
    }

    /// How many tiles [`GridSpec::tiles_in_rect`] would list, without listing them (so a
    /// huge footprint is refused before anything is allocated for it).
    pub fn tile_count_in_rect(&self, xmin: f32, xmax: f32, ymin: f32, ymax: f32) -> u64 {
        self.tile_span(xmin, xmax, ymin, ymax)
            .map_or(0, |[tx0, tx1, ty0, ty1]| {
                ((tx1 - tx0 + 1) * (ty1 - ty0 + 1)) as u64
            })
    }

    /// Ids of the tiles overlapping the world rectangle [xmin, xmax] × [ymin, ymax].
    pub fn tiles_in_rect(&self, xmin: f32, xmax: f32, ymin: f32, ymax: f32, out: &mut Vec<u32>) {
        let Some([tx0, tx1, ty0, ty1]) = self.tile_span(xmin, xmax, ymin, ymax) else {
            return;
        };
        for ty in ty0..=ty1 {
            for tx in tx0..=tx1 {
                out.push(ty as u32 * self.ntx() + tx as u32);
            }
        }
    }
    /// [`GridSpec::virgin_tile`] with each cell's soil id from `map` (soil 0 without one).
    pub fn virgin_tile_on(
        &self,
        tile: u32,
        surface: &InitialSurface,
        map: Option<&soil_map::SoilMap>,
    ) -> Vec<Cell> {
        let mut cells = self.virgin_tile(tile, surface);
        if let Some(m) = map {
            m.label_tile(self, tile, &mut cells);
        }
        cells
    }

    /// The 256 virgin cells of tile `tile` on `surface` (cells beyond the grid edge padded).
    pub fn virgin_tile(&self, tile: u32, surface: &InitialSurface) -> Vec<Cell> {
        let (tx, ty) = (tile % self.ntx(), tile / self.ntx());
        let mut out = Vec::with_capacity(TILE_CELLS as usize);
        for ly in 0..TILE {
            for lx in 0..TILE {
                let (ix, iy) = (tx * TILE + lx, ty * TILE + ly);
                out.push(if ix < self.nx && iy < self.ny {
                    let (x, y) = self.center(ix, iy);
                    Cell::virgin(surface.height(x, y, self))
                } else {
                    Cell::default()
                });
            }
        }
        out
    }

    /// Cell buffer for a grid whose cells start virgin at the heights of `surface`.
    pub fn build_cells(&self, surface: &InitialSurface) -> Vec<Cell> {
        let mut cells = vec![Cell::default(); self.storage_len()];
        for iy in 0..self.ny {
            for ix in 0..self.nx {
                let (x, y) = self.center(ix, iy);
                cells[self.index(ix, iy)] = Cell::virgin(surface.height(x, y, self));
            }
        }
        cells
    }
}
