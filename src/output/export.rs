//! Exports for other tools: `.npy` float32 arrays (numpy/matplotlib) and 16-bit PNG
//! heightmaps with a JSON sidecar giving the vertical scale, offset and cell spacing.
//! (Saved grid states are in [`super::state`].)

use std::path::Path;

use super::{decimal, write_atomic};
use crate::error::Error;
use crate::grid::{Cell, GridSpec};
use crate::sim::Simulation;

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
        "placement": "cell centres: value [iy, ix] is the cell centred at x = origin_m[0] + (ix + 0.5) * cell_m, y = origin_m[1] + (iy + 0.5) * cell_m",
    });
    write_atomic(
        &dir.join(format!("{name}.json")),
        (serde_json::to_string_pretty(&sidecar).unwrap_or_default() + "\n").as_bytes(),
    )
}

/// Export the final surface and rut depth of the simulation's grid into `dir`.
pub fn export_surfaces(sim: &mut Simulation, dir: &Path) -> Result<(), Error> {
    let spec = *sim.grid().spec();
    check_export(&spec)?;
    let cells = sim.cells()?;
    export_fields(&spec, &cells, dir)
}

/// What `--export` holds in memory for grid `g` [bytes]: every cell (48 B, tile-padded),
/// two float32 fields, their 16-bit PNGs and the `.npy` bytes.
pub fn export_bytes(g: &GridSpec) -> f64 {
    let padded = g.n_tiles() as f64 * crate::grid::TILE_CELLS as f64;
    let cells = g.nx as f64 * g.ny as f64;
    padded * std::mem::size_of::<Cell>() as f64 + cells * 2.0 * (4.0 + 4.0 + 2.0 + 2.0)
}

/// Refuse `--export` on a grid too large for the memory budget (before the run).
pub fn check_export(g: &GridSpec) -> Result<(), Error> {
    Ok(crate::budget::check(
        &format!("--export of {} × {} cells", g.nx, g.ny),
        export_bytes(g),
    )?)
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
    )?;
    // A scene with several soils: each cell's soil id too.
    if cells.iter().any(|c| crate::cpu::soil::soil_id(c) != 0) {
        write_field(
            dir,
            "soil",
            &spec,
            &field_rows(&spec, cells, |c| crate::cpu::soil::soil_id(c) as f32),
        )?;
    }
    Ok(())
}
