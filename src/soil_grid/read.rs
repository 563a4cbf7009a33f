//! What comes back from the grid: rut maps and the oblique view rendered on the kernels'
//! device, and cells read back (a window, every cell, or replaced wholesale).

use super::store::tile_and_index;
use super::{SoilGrid, MAX_CELLS_PER_PIXEL};
use crate::error::Error;
use crate::footprint::Footprint;
use crate::grid::tiles::NO_SLOT;
use crate::grid::{Cell, TILE, TILE_CELLS};
use crate::render::{MapOption, MapRequest, RenderedMap, MAX_MAP_SIDE};

impl SoilGrid {
    /// Render a rut map on the kernels' device; only the image comes back.
    pub fn render(&mut self, req: &MapRequest) -> Result<RenderedMap, Error> {
        req.check_on(&self.spec)?;
        let p = req.params(&self.spec);
        // A pixel pools its cells in one loop, and the software adapter stops every loop
        // after 65 535 trips: a pixel may cover at most that many cells.
        let per_px = (p.px_x.ceil() as u64 + 1) * (p.px_y.ceil() as u64 + 1);
        if per_px > MAX_CELLS_PER_PIXEL {
            let side = |n: u32| n.div_ceil(250).max(1);
            let f = crate::face::get();
            let (lw, lh) = (side(p.nx), side(p.ny));
            return Err(Error::Argument(format!(
                "{}: a pixel would pool up to {per_px} cells of the {}×{} region, at most {MAX_CELLS_PER_PIXEL}; use at least {} px",
                MapOption::Size.given(f, &[p.out_w.to_string(), p.out_h.to_string()]),
                p.nx,
                p.ny,
                crate::face::pick_for(f, format!("{lw}x{lh}"), format!("({lw}, {lh})")),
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
        if req.field == crate::render::Field::Soil {
            return Ok(self.render_soil(&p, &lut));
        }
        if self.store.host.is_empty() {
            return self
                .kernels
                .render(&p, &self.store.slot_of, &lut, &self.soils);
        }
        // Part of the rut is in host memory: render it all with the CPU twin of the kernels.
        let (table, cells) = self.stored()?;
        let (pooled, top, berm) = crate::cpu::render::pool(&p, &table, &cells, &self.soils);
        Ok(crate::cpu::render::render(&p, &pooled, top, berm, &lut))
    }

    /// The soil map on the host: each pixel the largest soil id among its cells, flat
    /// colours. The ids come from the soil map, which every cell's record was labelled
    /// from (a cell's soil never changes), so untouched tiles need not be stored.
    fn render_soil(&self, p: &crate::render::RenderParams, lut: &[u32]) -> RenderedMap {
        let mut pooled = vec![[0.0f32; 2]; (p.out_w * p.out_h) as usize];
        let mut top = 0.0f32;
        if let Some(m) = self.soil_map.as_deref() {
            for py in 0..p.out_h {
                for px in 0..p.out_w {
                    let sx = crate::cpu::render::span(px, p.px_x, p.nx);
                    let sy = crate::cpu::render::span(p.out_h - 1 - py, p.px_y, p.ny);
                    let mut v = 0u32;
                    for ry in sy.0..sy.1 {
                        for rx in sx.0..sx.1 {
                            let (x, y) = self.spec.center(p.ix0 + rx, p.iy0 + ry);
                            v = v.max(m.id_at(x, y));
                        }
                    }
                    pooled[(py * p.out_w + px) as usize][0] = v as f32;
                    top = top.max(v as f32);
                }
            }
        }
        let flat = crate::render::RenderParams { shade: 0.0, ..*p };
        crate::cpu::render::render(&flat, &pooled, top, 0.0, lut)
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
        if !self.store.host.is_empty() {
            return Err(Error::Argument(
                "--view oblique: part of the grid is in host memory; save the state and render it"
                    .into(),
            ));
        }
        let (pool, v, lines, base) = crate::view::frame(
            req,
            view,
            &self.spec,
            &self.surface,
            self.store.stored_box(self.spec.ntx()),
            fps,
        );
        let lut = crate::render::viridis_lut();
        self.kernels.view(
            &pool,
            &v,
            &self.store.slot_of,
            &lut,
            &self.soils,
            &lines,
            &base,
            view.size,
        )
    }

    /// Replace every cell (tile-major order, see [`crate::grid::GridSpec::index`]); for saved states and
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
            .map(|t| self.store.slot_of[t as usize])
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
        let by_tile = self.store.tiles(
            self.kernels.as_mut(),
            &g,
            &self.surface,
            self.soil_map.as_deref(),
            &tiles,
        )?;
        let mut out = Vec::with_capacity(nx as usize * ny as usize);
        for iy in iy0..iy0 + ny {
            for ix in ix0..ix0 + nx {
                let (t, i) = tile_and_index(ix, iy, g.ntx());
                out.push(by_tile[&t][i]);
            }
        }
        Ok(out)
    }

    /// Every cell in tile-major order (see [`crate::grid::GridSpec::index`]): stored tiles read back,
    /// untouched tiles virgin. Costs the stored tiles' size in transfer and the whole grid
    /// in host memory: for tests and small grids; renders pool on the device instead.
    pub fn cells(&mut self) -> Result<Vec<Cell>, Error> {
        let (table, stored) = self.stored()?;
        let tc = TILE_CELLS as usize;
        let mut out = Vec::with_capacity(self.spec.storage_len());
        for t in 0..self.spec.n_tiles() {
            match table[t as usize] {
                NO_SLOT => out.extend(self.spec.virgin_tile_on(
                    t,
                    &self.surface,
                    self.soil_map.as_deref(),
                )),
                i => out.extend_from_slice(&stored[i as usize * tc..(i as usize + 1) * tc]),
            }
        }
        Ok(out)
    }
}
