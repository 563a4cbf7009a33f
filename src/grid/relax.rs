//! The repose relaxation's host-side tables (docs/physics.md, "Soil flow"): each listed
//! tile's neighbours for the kernels (`flow_neighbours`), and, for the relaxation at the end
//! of a run, which tiles still hold loose soil steeper than repose (`steep_tiles`).

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::tiles::{entry_tile, texture_places, NO_SLOT};
use super::{Cell, GridSpec, InitialSurface, F_IN_CONTACT, TILE};

/// Sweeps of [`crate::soil_grid::SoilGrid::relax_all`] between its checks for tiles that became stable.
pub const RELAX_ROUND: u32 = 50;

/// [`crate::soil_grid::SoilGrid::relax_all`] keeps sweeping a tile while some loose soil in it stands steeper
/// than the repose slope by more than this share of the repose rise across a cell (as far
/// as the loose soil reaches: a cohesive rut wall below it stands).
pub const RELAX_STEEP: f32 = 0.005;

/// The tiles of `candidates` where loose soil stands steeper than the repose slope by more
/// than [`RELAX_STEEP`] of the repose rise (`tan_repose`: tan of the repose angle) against
/// an out-of-contact 4-neighbour; `cells`
/// holds the cells of every tile that may be asked for (256 a tile).
pub fn steep_tiles(
    g: &GridSpec,
    tan_repose: f32,
    candidates: &BTreeSet<u32>,
    cells: &HashMap<u32, Vec<Cell>>,
) -> BTreeSet<u32> {
    let rise = g.cell_m * tan_repose;
    let cell = |ix: i64, iy: i64| -> Option<&Cell> {
        if ix < 0 || iy < 0 || ix >= g.nx as i64 || iy >= g.ny as i64 {
            return None;
        }
        let (ix, iy) = (ix as u32, iy as u32);
        let t = (iy / TILE) * g.ntx() + ix / TILE;
        cells
            .get(&t)
            .map(|c| &c[((iy % TILE) * TILE + ix % TILE) as usize])
    };
    let mut out = BTreeSet::new();
    for &t in candidates {
        let (x0, y0) = ((t % g.ntx()) * TILE, (t / g.ntx()) * TILE);
        'cells: for ly in 0..TILE {
            for lx in 0..TILE {
                let (ix, iy) = ((x0 + lx) as i64, (y0 + ly) as i64);
                let Some(c) = cell(ix, iy) else { continue };
                if c.zf <= 0.0 || c.flags & F_IN_CONTACT != 0 {
                    continue;
                }
                for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                    if let Some(n) = cell(ix + dx, iy + dy) {
                        let excess = (c.surf - n.surf - rise).min(c.zf);
                        if n.flags & F_IN_CONTACT == 0 && excess > RELAX_STEEP * rise {
                            out.insert(t);
                            break 'cells;
                        }
                    }
                }
            }
        }
    }
    out
}

/// The tiles to the right, left, up and down of tile `t` (+x, −x, +y, −y), `None` off the
/// grid.
pub fn tile_neighbours(g: &GridSpec, t: u32) -> [Option<u32>; 4] {
    let ntx = g.ntx();
    let nty = g.n_tiles() / ntx;
    let (tx, ty) = (t % ntx, t / ntx);
    [
        (tx + 1 < ntx).then(|| t + 1),
        (tx > 0).then(|| t.wrapping_sub(1)),
        (ty + 1 < nty).then(|| t + ntx),
        (ty > 0).then(|| t.wrapping_sub(ntx)),
    ]
}

/// Add to `known` the cells of every 4-neighbour tile of `ids` it lacks: from host memory
/// (`host`) where the tile was moved there, else virgin on `surface`.
pub fn beside(
    g: &GridSpec,
    surface: &InitialSurface,
    host: &BTreeMap<u32, Vec<Cell>>,
    known: &mut HashMap<u32, Vec<Cell>>,
    ids: &BTreeSet<u32>,
) {
    for &t in ids {
        for n in tile_neighbours(g, t).into_iter().flatten() {
            known.entry(n).or_insert_with(|| match host.get(&n) {
                Some(c) => c.clone(),
                None => g.virgin_tile(n, surface),
            });
        }
    }
}

/// The relaxation's neighbour table for `tiles` (sorted by tile id, as [entry, slot]): two
/// entries per tile, first the places in the kernels' copy of the listed tiles
/// ([`texture_places`]) of the listed tiles to its right, left, up and down (+x, −x, +y, −y;
/// [`NO_SLOT`] where that tile is not listed or off the grid), then its own place (first
/// element). Soil moves only between listed tiles, so what one cell loses another gains.
pub fn flow_neighbours(spec: &GridSpec, tiles: &[[u32; 2]]) -> Vec<[u32; 4]> {
    let (place, _) = texture_places(tiles);
    let place_of = |t: Option<u32>| -> u32 {
        t.and_then(|t| {
            tiles
                .binary_search_by_key(&t, |e| entry_tile(e[0]))
                .ok()
                .map(|i| place[i])
        })
        .unwrap_or(NO_SLOT)
    };
    let mut out = Vec::with_capacity(2 * tiles.len());
    for (i, e) in tiles.iter().enumerate() {
        out.push(tile_neighbours(spec, entry_tile(e[0])).map(place_of));
        out.push([place[i], 0, 0, 0]);
    }
    out
}
