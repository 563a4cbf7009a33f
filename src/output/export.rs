//! Exports for other tools: `.npy` float32 arrays (numpy/matplotlib), 16-bit PNG heightmaps
//! with a JSON sidecar giving the vertical scale, offset and cell spacing, and saved grid
//! states that `rutgrid render` can re-render.

use std::path::Path;

use super::{decimal, write_atomic};
use crate::error::Error;
use crate::grid::tiles::NO_SLOT;
use crate::grid::{Cell, GridSpec, InitialSurface, TILE_CELLS};
use crate::kernels::Kernels;
use crate::render::{MapRequest, RenderedMap};
use crate::sim::Simulation;
use crate::soil::SoilGpu;
use crate::soil_grid::SoilGrid;

/// Encode a row-major float32 array of shape (rows, cols) as NumPy `.npy` (format 1.0).
pub fn npy_bytes(rows: usize, cols: usize, data: &[f32]) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // magic (6) + version (2) + header length (2) + header, padded to a multiple of 64.
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - total % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len() * 4);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Parse a `.npy` written by [`npy_bytes`]: (rows, cols, values).
pub fn npy_parse(bytes: &[u8]) -> Option<(usize, usize, Vec<f32>)> {
    if bytes.len() < 10 || &bytes[..8] != b"\x93NUMPY\x01\x00" {
        return None;
    }
    let hl = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(bytes.get(10..10 + hl)?).ok()?;
    if !header.contains("'descr': '<f4'") || !header.contains("'fortran_order': False") {
        return None;
    }
    let shape = header.split("'shape': (").nth(1)?.split(')').next()?;
    let dims: Vec<usize> = shape
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let (rows, cols) = (*dims.first()?, *dims.get(1)?);
    let data: Vec<f32> = bytes[10 + hl..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (data.len() == rows * cols).then_some((rows, cols, data))
}

/// A grid field as a row-major (ny, nx) array, row 0 at y = y0 (numpy's origin="lower").
pub fn field_rows(spec: &GridSpec, cells: &[Cell], f: impl Fn(&Cell) -> f32) -> Vec<f32> {
    let mut out = Vec::with_capacity((spec.nx * spec.ny) as usize);
    for iy in 0..spec.ny {
        for ix in 0..spec.nx {
            out.push(f(&cells[spec.index(ix, iy)]));
        }
    }
    out
}

/// Write `name.npy`, `name.png` (16-bit, row 0 at +y) and `name.json` (scale, offset,
/// spacing) for one field. Value = offset_m + pixel·scale_m.
pub fn write_field(dir: &Path, name: &str, spec: &GridSpec, values: &[f32]) -> Result<(), Error> {
    let (nx, ny) = (spec.nx as usize, spec.ny as usize);
    write_atomic(&dir.join(format!("{name}.npy")), &npy_bytes(ny, nx, values))?;
    let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let scale = if hi > lo {
        (hi - lo) as f64 / 65535.0
    } else {
        1.0
    };
    let mut img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(spec.nx, spec.ny);
    for (iy, row) in values.chunks(nx).enumerate() {
        for (ix, v) in row.iter().enumerate() {
            let q = ((*v as f64 - lo as f64) / scale)
                .round()
                .clamp(0.0, 65535.0) as u16;
            img.put_pixel(ix as u32, (ny - 1 - iy) as u32, image::Luma([q]));
        }
    }
    let mut bytes = Vec::new();
    image::DynamicImage::ImageLuma16(img)
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| Error::Draw {
            path: dir.join(format!("{name}.png")),
            reason: e.to_string(),
        })?;
    write_atomic(&dir.join(format!("{name}.png")), &bytes)?;
    let sidecar = serde_json::json!({
        "field": name,
        "unit": "m",
        "value": "offset_m + pixel * scale_m",
        "scale_m": scale,
        "offset_m": lo,
        "cell_m": decimal(spec.cell_m),
        "nx": spec.nx,
        "ny": spec.ny,
        "origin_m": [decimal(spec.x0), decimal(spec.y0)],
        "png_row0": "+y edge (top)",
        "npy_row0": "y0 edge (origin='lower')",
    });
    write_atomic(
        &dir.join(format!("{name}.json")),
        (serde_json::to_string_pretty(&sidecar).unwrap_or_default() + "\n").as_bytes(),
    )
}

/// Export the final surface and rut depth of the simulation's grid into `dir`.
pub fn export_surfaces(sim: &mut Simulation, dir: &Path) -> Result<(), Error> {
    let spec = *sim.grid().spec();
    let cells = sim.cells()?;
    export_fields(&spec, &cells, dir)
}

/// Write `surface` and `depth` (.npy, 16-bit PNG, sidecar) of `cells` (tile-major, as
/// [`crate::soil_grid::SoilGrid::cells`] returns them) into `dir`.
pub fn export_fields(spec: &GridSpec, cells: &[Cell], dir: &Path) -> Result<(), Error> {
    let spec = *spec;
    write_field(dir, "surface", &spec, &field_rows(&spec, cells, |c| c.surf))?;
    write_field(
        dir,
        "depth",
        &spec,
        &field_rows(&spec, cells, |c| c.depth()),
    )
}

const MAGIC: &[u8; 8] = b"RUTGRID2";

#[derive(serde::Serialize, serde::Deserialize)]
struct StateHeader {
    scene: String,
    nx: u32,
    ny: u32,
    cell_m: f32,
    x0: f32,
    y0: f32,
    stored_tiles: usize,
    surface: SurfaceRecord,
    /// The kernels' soil record as words (fields recomputed from the cells need it).
    soil: Vec<u32>,
}

#[derive(serde::Serialize, serde::Deserialize)]
enum SurfaceRecord {
    Flat(f32),
    Plane(f32, f32, f32),
    Heightmap {
        width: u32,
        height: u32,
        scale: f32,
        offset: f32,
        values: Vec<u16>,
    },
}

/// Save the simulation's grid (stored tiles, slot table, geometry, original surface) to
/// `path`.
pub fn save_state(sim: &mut Simulation, path: &Path) -> Result<(), Error> {
    let spec = *sim.grid().spec();
    let scene = sim.params().name.clone();
    let surface = match sim.grid().surface().clone() {
        InitialSurface::Flat { height } => SurfaceRecord::Flat(height),
        InitialSurface::Plane {
            height,
            tan_x,
            tan_y,
        } => SurfaceRecord::Plane(height, tan_x, tan_y),
        InitialSurface::Heightmap {
            values,
            width,
            height,
            scale,
            offset,
        } => SurfaceRecord::Heightmap {
            width,
            height,
            scale,
            offset,
            values,
        },
    };
    let (table, stored) = sim.stored()?;
    let header = StateHeader {
        scene,
        nx: spec.nx,
        ny: spec.ny,
        cell_m: spec.cell_m,
        x0: spec.x0,
        y0: spec.y0,
        stored_tiles: stored.len() / TILE_CELLS as usize,
        surface,
        soil: bytemuck::cast_slice(bytemuck::bytes_of(sim.grid().soil())).to_vec(),
    };
    let json = serde_json::to_vec(&header).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e.into(),
    })?;
    let mut out = Vec::with_capacity(16 + json.len() + stored.len() * std::mem::size_of::<Cell>());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(bytemuck::cast_slice(&table));
    out.extend_from_slice(bytemuck::cast_slice(&stored));
    write_atomic(path, &out)
}

/// A saved state: the grid geometry, its original surface, scene name, slot table and cells.
pub struct SavedState {
    /// Scene name.
    pub scene: String,
    /// Geometry.
    pub spec: GridSpec,
    /// Original surface.
    pub surface: InitialSurface,
    /// Tile id → slot.
    pub table: Vec<u32>,
    /// Stored cells, 256 per slot.
    pub cells: Vec<Cell>,
    /// The soil the state was made with.
    pub soil: SoilGpu,
}

/// Read a state written by [`save_state`].
pub fn load_state(path: &Path) -> Result<SavedState, Error> {
    let bad = |why: &str| Error::BadState {
        path: path.to_path_buf(),
        reason: why.to_string(),
    };
    let bytes = std::fs::read(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(bad("bad magic"));
    }
    let hl = u64::from_le_bytes(bytes[8..16].try_into().map_err(|_| bad("short"))?) as usize;
    let h: StateHeader =
        serde_json::from_slice(bytes.get(16..16 + hl).ok_or_else(|| bad("short header"))?)
            .map_err(|e| bad(&e.to_string()))?;
    let spec = GridSpec {
        nx: h.nx,
        ny: h.ny,
        cell_m: h.cell_m,
        x0: h.x0,
        y0: h.y0,
    };
    let nt = spec.n_tiles() as usize;
    let t0 = 16 + hl;
    let c0 = t0 + nt * 4;
    let cell_bytes = h.stored_tiles * 256 * std::mem::size_of::<Cell>();
    if bytes.len() != c0 + cell_bytes {
        return Err(bad("size does not match its header"));
    }
    let table: Vec<u32> = bytes[t0..c0]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if table
        .iter()
        .any(|&s| s != NO_SLOT && s as usize >= h.stored_tiles)
    {
        return Err(bad("slot table points past the stored tiles"));
    }
    let cells: Vec<Cell> = bytemuck::pod_collect_to_vec(&bytes[c0..]);
    let soil_words = std::mem::size_of::<SoilGpu>() / 4;
    if h.soil.len() != soil_words {
        return Err(bad("soil record of the wrong size"));
    }
    let soil: SoilGpu = bytemuck::pod_read_unaligned(bytemuck::cast_slice(&h.soil));
    let surface = match h.surface {
        SurfaceRecord::Flat(height) => InitialSurface::Flat { height },
        SurfaceRecord::Plane(height, tan_x, tan_y) => InitialSurface::Plane {
            height,
            tan_x,
            tan_y,
        },
        SurfaceRecord::Heightmap {
            width,
            height,
            scale,
            offset,
            values,
        } => InitialSurface::Heightmap {
            values,
            width,
            height,
            scale,
            offset,
        },
    };
    Ok(SavedState {
        scene: h.scene,
        spec,
        surface,
        table,
        cells,
        soil,
    })
}

/// Render a saved state on `kernels` (the state's grid, stored tiles loaded).
pub fn render_state(
    st: &SavedState,
    kernels: Box<dyn Kernels>,
    req: &MapRequest,
) -> Result<RenderedMap, Error> {
    let mut grid = SoilGrid::new(st.spec, st.soil, &st.surface, kernels)?;
    grid.load_tiles(&st.table, &st.cells)?;
    grid.render(req)
}
