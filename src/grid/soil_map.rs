//! The soil map: which of the scene's soils each cell starts with (docs/guide.md, "Soils
//! that vary"). An 8-bit image stretched over the terrain (pixel value v: soil v), or
//! polygons drawn into one; a virgin cell takes the id of the pixel under its centre and
//! keeps it in its flags (`SOIL_SHIFT`) for the rest of the run.

use super::{Cell, GridSpec, SOIL_ID_MASK, SOIL_SHIFT};

/// Most pixels along a side of a map drawn from polygons.
pub const MAX_POLYGON_MAP_SIDE: u32 = 4096;

/// Soil ids over the terrain, row 0 at the terrain's top (largest y), as an image is read.
#[derive(Clone, Debug, PartialEq)]
pub struct SoilMap {
    /// Pixels along x.
    pub width: u32,
    /// Pixels along y.
    pub height: u32,
    /// Soil id per pixel, row-major from the top row.
    pub ids: Vec<u8>,
    /// The terrain's lower-left corner [m].
    pub origin_m: [f32; 2],
    /// The terrain's size [m].
    pub size_m: [f32; 2],
}

impl SoilMap {
    /// The soil id at world (x, y): the pixel under it, the edge pixels beyond the terrain.
    pub fn id_at(&self, x: f32, y: f32) -> u32 {
        let u = ((x - self.origin_m[0]) / self.size_m[0] * self.width as f32).floor();
        let v =
            ((self.origin_m[1] + self.size_m[1] - y) / self.size_m[1] * self.height as f32).floor();
        let px = (u.max(0.0) as u32).min(self.width - 1);
        let py = (v.max(0.0) as u32).min(self.height - 1);
        self.ids[(py * self.width + px) as usize] as u32
    }

    /// A map of `spec`'s terrain drawn from polygons: `(soil id, corners)` in order, a later
    /// polygon over an earlier one, soil 0 outside them all; at most
    /// [`MAX_POLYGON_MAP_SIDE`] pixels a side, at most a cell per pixel. A pixel belongs to
    /// a polygon when its centre lies inside (even-odd rule).
    pub fn from_polygons(spec: &GridSpec, polygons: &[(u8, Vec<[f32; 2]>)]) -> Self {
        let size_m = [spec.nx as f32 * spec.cell_m, spec.ny as f32 * spec.cell_m];
        let width = spec.nx.min(MAX_POLYGON_MAP_SIDE);
        let height = spec.ny.min(MAX_POLYGON_MAP_SIDE);
        let mut ids = vec![0u8; (width * height) as usize];
        for py in 0..height {
            let y = spec.y0 + size_m[1] - (py as f32 + 0.5) * size_m[1] / height as f32;
            for px in 0..width {
                let x = spec.x0 + (px as f32 + 0.5) * size_m[0] / width as f32;
                for (id, poly) in polygons {
                    if inside(poly, x, y) {
                        ids[(py * width + px) as usize] = *id;
                    }
                }
            }
        }
        SoilMap {
            width,
            height,
            ids,
            origin_m: [spec.x0, spec.y0],
            size_m,
        }
    }

    /// Give the virgin cells of tile `tile` their soil ids.
    pub fn label_tile(&self, spec: &GridSpec, tile: u32, cells: &mut [Cell]) {
        let (tx, ty) = (tile % spec.ntx(), tile / spec.ntx());
        for (li, c) in cells.iter_mut().enumerate() {
            let (ix, iy) = (
                tx * super::TILE + li as u32 % super::TILE,
                ty * super::TILE + li as u32 / super::TILE,
            );
            if ix < spec.nx && iy < spec.ny {
                let (x, y) = spec.center(ix, iy);
                c.flags = (c.flags & !(SOIL_ID_MASK << SOIL_SHIFT))
                    | ((self.id_at(x, y) & SOIL_ID_MASK) << SOIL_SHIFT);
            }
        }
    }

    /// The soil ids present, each once, in order.
    pub fn ids_used(&self) -> Vec<u8> {
        let mut seen = [false; 256];
        for &v in &self.ids {
            seen[v as usize] = true;
        }
        (0..=255u8).filter(|&v| seen[v as usize]).collect()
    }
}

/// Whether (x, y) lies inside the polygon (even-odd rule).
fn inside(poly: &[[f32; 2]], x: f32, y: f32) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let [xi, yi] = poly[i];
        let [xj, yj] = poly[(i + n - 1) % n];
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_draw_later_over_earlier_and_cells_take_their_pixel() {
        let spec = GridSpec {
            nx: 32,
            ny: 16,
            cell_m: 0.5,
            x0: 0.0,
            y0: 0.0,
        };
        let right = vec![[8.0, -1.0], [20.0, -1.0], [20.0, 9.0], [8.0, 9.0]];
        let corner = vec![[12.0, 4.0], [20.0, 4.0], [20.0, 9.0], [12.0, 9.0]];
        let m = SoilMap::from_polygons(&spec, &[(1, right), (2, corner)]);
        assert_eq!(m.id_at(2.0, 2.0), 0);
        assert_eq!(m.id_at(10.0, 2.0), 1);
        assert_eq!(m.id_at(14.0, 6.0), 2);
        assert_eq!(m.ids_used(), vec![0, 1, 2]);
        let mut cells = spec.virgin_tile(1, &super::super::InitialSurface::Flat { height: 0.0 });
        m.label_tile(&spec, 1, &mut cells);
        // Tile 1 spans x 8…16 m, y 0…8 m: its left-bottom cell is soil 1, top-right soil 2.
        assert_eq!((cells[0].flags >> SOIL_SHIFT) & SOIL_ID_MASK, 1);
        assert_eq!((cells[255].flags >> SOIL_SHIFT) & SOIL_ID_MASK, 2);
    }
}
