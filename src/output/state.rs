//! Saved grid states (`run --save-state`, read by `rutgrid render`): format version 7
//! (version 7 made a cell's shear a state: its stress vector and accumulated displacement
//! in place of the displacement vector and its largest value, and the soil record holds the
//! shear state's parameters, so older files are refused: save them again; version 6 added
//! a scene's several soils and its soil map; version 5 grew the soil record by its layers
//! and c(z); version 4 reordered the cell's fields, [`Cell`]).
//!
//! Layout, all little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `RUTGRIDS` |
//! | 4 | format version (u32, [`STATE_VERSION`]) |
//! | 4 | reserved, 0 |
//! | 8 | header length H (u64) |
//! | 8 | payload length (u64): H + tile table + cells, = file length − 40 |
//! | 8 | CRC-32 of the payload (u64, high half 0) |
//! | H | JSON header: scene, grid (nx, ny, cell_m, x0, y0), stored tile count, surface, soil; with several soils also the soil table and the soil map's size and extent |
//! | 4·T | tile table: for each of the grid's T tiles, its index among the stored tiles or 0xFFFFFFFF |
//! | 12 288·S | the S stored tiles, 256 cells of 48 bytes each ([`Cell`]) |
//! | W·H | with a soil map only: its soil ids, a byte per pixel, row-major from the top row |
//!
//! Reading computes every size in u64 with overflow checks and against the file's length
//! before allocating, verifies the checksum, and range-checks every field, so truncated,
//! padded, forged or foreign files are refused in one line. A grid with no stored tile (an
//! untouched terrain) is a valid state.

use std::path::Path;

use super::write_atomic;
use crate::error::Error;
use crate::grid::soil_map::SoilMap;
use crate::grid::tiles::{NO_SLOT, TILE_ID_MASK};
use crate::grid::{Cell, GridSpec, InitialSurface, TILE, TILE_CELLS};
use crate::kernels::Kernels;
use crate::render::{MapRequest, RenderedMap};
use crate::scene::validate::WORLD_M;
use crate::sim::Simulation;
use crate::soil::{SoilGpu, SoilTable, MAX_SOILS};
use crate::soil_grid::SoilGrid;

const MAGIC: &[u8; 8] = b"RUTGRIDS";
/// The state format this build writes and reads.
pub const STATE_VERSION: u32 = 7;
/// The oldest state format this build reads (version 7: cells with a shear state).
const OLDEST_READ: u32 = 7;
const PREFIX: usize = 40;
/// Largest grid a state may describe (cells), as a scene may (`terrain.size_m / cell_m`).
const MAX_CELLS: u64 = 400_000_000;

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct StateHeader {
    scene: String,
    nx: u32,
    ny: u32,
    cell_m: f32,
    x0: f32,
    y0: f32,
    stored_tiles: u64,
    surface: SurfaceRecord,
    /// The kernels' soil record as words (fields recomputed from the cells need it).
    soil: Vec<u32>,
    /// The vehicle's footprints when the state was saved (for the oblique view's boxes):
    /// centre x, y, z, cos/sin yaw, cos/sin pitch, half length, half width.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    footprints: Vec<[f32; 9]>,
    /// With a soil map: the whole soil table ([`MAX_SOILS`] records as words, entry 0 the
    /// same as `soil`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    soils: Vec<Vec<u32>>,
    /// The soil map's size and extent; its ids follow the cells.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    soil_map: Option<SoilMapRecord>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SoilMapRecord {
    width: u32,
    height: u32,
    origin_m: [f32; 2],
    size_m: [f32; 2],
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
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

/// Save the simulation's grid (stored tiles, tile table, geometry, original surface, soils
/// and soil map) to `path`, atomically, with its vehicle's footprints.
pub fn save_state(sim: &mut Simulation, path: &Path) -> Result<(), Error> {
    let fps = sim
        .vehicle_run()
        .map(|v| v.vehicle.footprints(sim.time_s() as f32))
        .unwrap_or_default();
    let name = sim.params().name.clone();
    save_grid(sim.grid_for_state()?, &name, &fps, path)
}

/// Save a terrain's grid to `path` as [`save_state`] does, with its bodies' footprints.
pub fn save_terrain(
    terrain: &mut crate::terrain::Terrain,
    scene: &str,
    path: &Path,
) -> Result<(), Error> {
    let fps = terrain.footprints();
    save_grid(terrain.grid_mut(), scene, &fps, path)
}

/// The state file of `grid` (scene name `scene`, the footprints drawn in the view `fps`).
fn save_grid(
    grid: &mut crate::soil_grid::SoilGrid,
    scene: &str,
    fps: &[crate::footprint::Footprint],
    path: &Path,
) -> Result<(), Error> {
    let map = grid.soil_map().cloned();
    let soils: Vec<Vec<u32>> = match map {
        Some(_) => grid
            .soils()
            .iter()
            .map(|s| bytemuck::cast_slice(bytemuck::bytes_of(s)).to_vec())
            .collect(),
        None => Vec::new(),
    };
    let spec = *grid.spec();
    let surface = match grid.surface().clone() {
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
    let (table, stored) = grid.stored()?;
    let header = StateHeader {
        scene: scene.to_string(),
        nx: spec.nx,
        ny: spec.ny,
        cell_m: spec.cell_m,
        x0: spec.x0,
        y0: spec.y0,
        stored_tiles: (stored.len() / TILE_CELLS as usize) as u64,
        surface,
        soil: bytemuck::cast_slice(bytemuck::bytes_of(grid.soil())).to_vec(),
        footprints: fps
            .iter()
            .map(|f| {
                [
                    f.cx,
                    f.cy,
                    f.cz,
                    f.cos_yaw,
                    f.sin_yaw,
                    f.cos_pitch,
                    f.sin_pitch,
                    f.half_len,
                    f.half_width,
                ]
            })
            .collect(),
        soils,
        soil_map: map.as_ref().map(|m| SoilMapRecord {
            width: m.width,
            height: m.height,
            origin_m: m.origin_m,
            size_m: m.size_m,
        }),
    };
    let json = serde_json::to_vec(&header).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e.into(),
    })?;
    let ids: &[u8] = map.as_ref().map_or(&[], |m| &m.ids);
    let mut payload = Vec::with_capacity(
        json.len() + table.len() * 4 + std::mem::size_of_val(&stored[..]) + ids.len(),
    );
    payload.extend_from_slice(&json);
    payload.extend_from_slice(bytemuck::cast_slice(&table));
    payload.extend_from_slice(bytemuck::cast_slice(&stored));
    payload.extend_from_slice(ids);
    let mut out = Vec::with_capacity(PREFIX + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&STATE_VERSION.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&(crc32fast::hash(&payload) as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    write_atomic(path, &out)
}

/// A saved state: the grid geometry, its original surface, scene name, tile table and cells.
#[derive(Debug)]
pub struct SavedState {
    /// Scene name.
    pub scene: String,
    /// Geometry.
    pub spec: GridSpec,
    /// Original surface.
    pub surface: InitialSurface,
    /// Tile id → index into `cells` (256 cells per index), or `NO_SLOT`.
    pub table: Vec<u32>,
    /// Stored cells, 256 per stored tile.
    pub cells: Vec<Cell>,
    /// The soil the state was made with (`[soil]`, soil 0).
    pub soil: SoilGpu,
    /// Every soil of the scene (entry 0 is `soil`; all `soil` with one soil).
    pub soils: SoilTable,
    /// Which soil each virgin cell starts with, when the scene had several.
    pub soil_map: Option<SoilMap>,
    /// The vehicle's footprints when it was saved (empty for plates and rigs).
    pub footprints: Vec<crate::footprint::Footprint>,
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// Read and verify a state written by [`save_state`].
pub fn load_state(path: &Path) -> Result<SavedState, Error> {
    let io = |e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    // The magic and the size are looked at before the file is read: a multi-GB file of
    // anything else is refused at once, naming it.
    let len = std::fs::metadata(path).map_err(io)?.len();
    let mut head = [0u8; 8];
    {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(io)?;
        let n = f.read(&mut head).map_err(io)?;
        if n < 8 || &head != MAGIC {
            return Err(Error::BadState {
                path: path.to_path_buf(),
                reason: "not a rutgrid state file (bad magic)".into(),
            });
        }
    }
    crate::budget::check(
        &format!("{} ({len} bytes)", path.display()),
        len as f64 * 2.0,
    )?;
    let bytes = std::fs::read(path).map_err(io)?;
    parse_state(&bytes).map_err(|reason| Error::BadState {
        path: path.to_path_buf(),
        reason,
    })
}

/// [`load_state`] on bytes in memory; the error says in one line what is wrong.
pub fn parse_state(bytes: &[u8]) -> Result<SavedState, String> {
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err("not a rutgrid state file (bad magic)".into());
    }
    if bytes.len() < PREFIX {
        return Err(format!(
            "truncated: {} bytes, shorter than the {PREFIX}-byte prefix",
            bytes.len()
        ));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if !(OLDEST_READ..=STATE_VERSION).contains(&version) {
        return Err(format!(
            "format version {version}; this build reads versions {OLDEST_READ}…{STATE_VERSION} (save the state again)"
        ));
    }
    let header_len = u64_at(bytes, 16);
    let payload_len = u64_at(bytes, 24);
    let crc = u64_at(bytes, 32);
    let actual = (bytes.len() - PREFIX) as u64;
    if payload_len != actual {
        return Err(format!(
            "{} after the prefix: the prefix says {payload_len} (truncated or padded)",
            plural(actual, "byte")
        ));
    }
    if header_len > payload_len {
        return Err(format!(
            "header length {header_len} exceeds the payload of {payload_len} bytes"
        ));
    }
    let payload = &bytes[PREFIX..];
    if crc > u32::MAX as u64 || crc32fast::hash(payload) as u64 != crc {
        return Err("checksum mismatch: the file is corrupt".into());
    }
    let hl = header_len as usize;
    let h: StateHeader = serde_json::from_slice(&payload[..hl])
        .map_err(|e| format!("header: {}", first_line(&e.to_string())))?;
    // Every size in u64, checked before anything is allocated from it.
    if h.nx == 0 || h.ny == 0 {
        return Err(format!("grid of {} × {} cells", h.nx, h.ny));
    }
    let cells_total = h.nx as u64 * h.ny as u64;
    if cells_total > MAX_CELLS {
        return Err(format!(
            "grid of {} × {} cells exceeds {MAX_CELLS} cells",
            h.nx, h.ny
        ));
    }
    let n_tiles = (h.nx as u64).div_ceil(TILE as u64) * (h.ny as u64).div_ceil(TILE as u64);
    if n_tiles > TILE_ID_MASK as u64 {
        return Err(format!("{n_tiles} tiles exceed {TILE_ID_MASK}"));
    }
    if h.stored_tiles > n_tiles {
        return Err(format!(
            "{} stored tiles in a grid of {n_tiles} tiles",
            h.stored_tiles
        ));
    }
    let tile_bytes = (TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64;
    let map_bytes = h
        .soil_map
        .as_ref()
        .map_or(0, |m| m.width as u64 * m.height as u64);
    let expect = (hl as u64)
        .checked_add(n_tiles * 4)
        .and_then(|v| v.checked_add(h.stored_tiles.checked_mul(tile_bytes)?))
        .and_then(|v| v.checked_add(map_bytes))
        .ok_or("sizes overflow")?;
    if expect != payload_len {
        return Err(format!(
            "payload of {payload_len} bytes, the header describes {expect} ({n_tiles} tiles, {} stored{})",
            h.stored_tiles,
            if map_bytes > 0 { format!(", a soil map of {map_bytes} px") } else { String::new() }
        ));
    }
    if !(h.cell_m.is_finite() && (0.0005..=1.0).contains(&h.cell_m)) {
        return Err(format!("cell_m = {}; allowed [0.0005, 1] m", h.cell_m));
    }
    let (x1, y1) = (h.x0 + h.nx as f32 * h.cell_m, h.y0 + h.ny as f32 * h.cell_m);
    for (name, v) in [
        ("x0", h.x0),
        ("y0", h.y0),
        ("x0 + nx·cell_m", x1),
        ("y0 + ny·cell_m", y1),
    ] {
        if !(v.is_finite() && v.abs() <= WORLD_M) {
            return Err(format!("{name} = {v}; allowed [-{WORLD_M}, {WORLD_M}] m"));
        }
    }
    let surface = match h.surface {
        SurfaceRecord::Flat(height) => {
            finite_in("surface height", height, WORLD_M)?;
            InitialSurface::Flat { height }
        }
        SurfaceRecord::Plane(height, tan_x, tan_y) => {
            finite_in("surface height", height, WORLD_M)?;
            finite_in("surface tan_x", tan_x, 2.0)?;
            finite_in("surface tan_y", tan_y, 2.0)?;
            InitialSurface::Plane {
                height,
                tan_x,
                tan_y,
            }
        }
        SurfaceRecord::Heightmap {
            width,
            height,
            scale,
            offset,
            values,
        } => {
            if width == 0 || height == 0 || values.len() as u64 != width as u64 * height as u64 {
                return Err(format!(
                    "heightmap of {width} × {height} px with {} values",
                    values.len()
                ));
            }
            finite_in("heightmap scale", scale, WORLD_M)?;
            finite_in("heightmap offset", offset, WORLD_M)?;
            InitialSurface::Heightmap {
                values,
                width,
                height,
                scale,
                offset,
            }
        }
    };
    let soil = soil_record(&h.soil).map_err(|e| format!("soil record: {e}"))?;
    let mut soils = crate::soil::single_soil(soil);
    match (&h.soil_map, h.soils.len()) {
        (None, 0) => {}
        (Some(_), n) if n == MAX_SOILS => {
            for (k, words) in h.soils.iter().enumerate() {
                soils[k] = soil_record(words).map_err(|e| format!("soils[{k}]: {e}"))?;
            }
            if soils[0] != soil {
                return Err("soils[0] differs from the soil record".into());
            }
        }
        (map, n) => {
            return Err(format!(
                "{n} soils with {} soil map; allowed none without a map, {MAX_SOILS} with one",
                if map.is_some() { "a" } else { "no" }
            ))
        }
    }
    let t0 = hl;
    let c0 = t0 + n_tiles as usize * 4;
    let table: Vec<u32> = payload[t0..c0]
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let mut seen = vec![false; h.stored_tiles as usize];
    for (t, &s) in table.iter().enumerate() {
        if s == NO_SLOT {
            continue;
        }
        match seen.get_mut(s as usize) {
            Some(v) if !*v => *v = true,
            Some(_) => return Err(format!("tile table: stored tile {s} named twice")),
            None => {
                return Err(format!(
                    "tile table: tile {t} points at stored tile {s} of {}",
                    h.stored_tiles
                ))
            }
        }
    }
    if let Some(s) = seen.iter().position(|v| !v) {
        return Err(format!("tile table: stored tile {s} belongs to no tile"));
    }
    let m0 = c0 + (h.stored_tiles * tile_bytes) as usize;
    let cells: Vec<Cell> = bytemuck::pod_collect_to_vec(&payload[c0..m0]);
    let soil_map = match h.soil_map {
        None => None,
        Some(m) => {
            if m.width == 0 || m.height == 0 {
                return Err(format!("soil map of {} × {} px", m.width, m.height));
            }
            let ok = |v: [f32; 2], positive: bool| {
                v.iter()
                    .all(|x| x.is_finite() && x.abs() <= WORLD_M && (!positive || *x > 0.0))
            };
            if !ok(m.origin_m, false) || !ok(m.size_m, true) {
                return Err(format!(
                    "soil map origin {:?} m, size {:?} m; allowed finite, within ±{WORLD_M} m, size > 0",
                    m.origin_m, m.size_m
                ));
            }
            let ids = payload[m0..].to_vec();
            if let Some(&v) = ids.iter().find(|&&v| v as usize >= MAX_SOILS) {
                return Err(format!(
                    "soil map: soil id {v}; allowed 0…{}",
                    MAX_SOILS - 1
                ));
            }
            Some(SoilMap {
                width: m.width,
                height: m.height,
                ids,
                origin_m: m.origin_m,
                size_m: m.size_m,
            })
        }
    };
    // A cell's soil id (3 bits) always names an entry of the table.
    if let Some(i) = cells.iter().position(|c| !c.is_finite()) {
        return Err(format!(
            "stored tile {} holds a non-finite cell value",
            i / TILE_CELLS as usize
        ));
    }
    if h.footprints.len() > 64 || h.footprints.iter().flatten().any(|v| !v.is_finite()) {
        return Err("footprints: at most 64, every value finite".into());
    }
    let footprints = h
        .footprints
        .iter()
        .map(|f| crate::footprint::Footprint {
            cx: f[0],
            cy: f[1],
            cz: f[2],
            cos_yaw: f[3],
            sin_yaw: f[4],
            cos_pitch: f[5],
            sin_pitch: f[6],
            half_len: f[7],
            half_width: f[8],
            ..Default::default()
        })
        .collect();
    Ok(SavedState {
        footprints,
        scene: h.scene,
        spec: GridSpec {
            nx: h.nx,
            ny: h.ny,
            cell_m: h.cell_m,
            x0: h.x0,
            y0: h.y0,
        },
        surface,
        table,
        cells,
        soil,
        soils,
        soil_map,
    })
}

/// A soil record from its words, checked.
fn soil_record(words: &[u32]) -> Result<SoilGpu, String> {
    if words.len() * 4 != std::mem::size_of::<SoilGpu>() {
        return Err(format!(
            "{} words, this build's has {}",
            words.len(),
            std::mem::size_of::<SoilGpu>() / 4
        ));
    }
    let soil: SoilGpu = bytemuck::pod_read_unaligned(bytemuck::cast_slice(words));
    soil.check_record()?;
    Ok(soil)
}

fn finite_in(name: &str, v: f32, max: f32) -> Result<(), String> {
    if v.is_finite() && v.abs() <= max {
        Ok(())
    } else {
        Err(format!("{name} = {v}; allowed [-{max}, {max}]"))
    }
}

fn plural(n: u64, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").chars().take(200).collect()
}

/// The saved state's grid on `kernels`, its stored tiles loaded.
pub fn grid_of(st: &SavedState, kernels: Box<dyn Kernels>) -> Result<SoilGrid, Error> {
    let mut grid = SoilGrid::new(st.spec, st.soils, st.soil_map.clone(), &st.surface, kernels)?;
    grid.load_tiles(&st.table, &st.cells)?;
    Ok(grid)
}

/// Render a saved state on `kernels` (the state's grid, stored tiles loaded).
pub fn render_state(
    st: &SavedState,
    kernels: Box<dyn Kernels>,
    req: &MapRequest,
) -> Result<RenderedMap, Error> {
    grid_of(st, kernels)?.render(req)
}

/// `rutgrid render`: draw a saved state on `kernels` and write it to `path`, as its plan-view
/// map (`view` `None`) or its oblique view.
pub fn render_state_to(
    st: &SavedState,
    kernels: Box<dyn Kernels>,
    req: &MapRequest,
    view: Option<&crate::view::ViewRequest>,
    path: &Path,
) -> Result<(), Error> {
    match view {
        Some(v) => write_state_view(st, kernels, req, v, path),
        None => super::maps::write_map(&st.spec, req, &render_state(st, kernels, req)?, path),
    }
}

/// Draw a saved state's oblique view (with the footprints it saved) on `kernels` and
/// write it to `path`.
pub fn write_state_view(
    st: &SavedState,
    kernels: Box<dyn Kernels>,
    req: &MapRequest,
    view: &crate::view::ViewRequest,
    path: &Path,
) -> Result<(), Error> {
    let img = grid_of(st, kernels)?.view(req, view, &st.footprints)?;
    let caption = crate::view::caption(&st.scene, req, view);
    super::picture::write_view_png(path, &img, req, &caption)
}
