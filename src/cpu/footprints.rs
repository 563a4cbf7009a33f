//! CPU twin of `shaders/footprints.wgsl`: the footprint choice shared by `contact` and `commit`.

use super::soil::{eval_cell, passive_face, Eval, Face, BIG, PASSIVE_STRIP_CELLS};
use crate::footprint::Footprint;
use crate::grid::tiles::{TILE_ID_MASK, TILE_MASK_SHIFT};
use crate::grid::{Cell, DispatchParams, TILE};
use crate::grid::{SOIL_ID_MASK, SOIL_SHIFT};
use crate::soil::{SoilGpu, SoilTable, BULLDOZING_PASSIVE};
use crate::wrench::MAX_FP;

/// Twin of `struct TileAt` in footprints.wgsl: a listed tile's id, footprint mask, storage
/// slot and first cell's grid column and row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileAt {
    /// Tile id.
    pub tile: u32,
    /// Mask of the footprints that reach it.
    pub mask: u32,
    /// Storage slot.
    pub slot: u32,
    /// Grid column of its first cell.
    pub ix0: u32,
    /// Grid row of its first cell.
    pub iy0: u32,
}

/// Twin of `tile_at` in footprints.wgsl: the listed tile `e` (entry, slot).
pub fn tile_at(p: &DispatchParams, e: [u32; 2]) -> TileAt {
    let tile = e[0] & TILE_ID_MASK;
    TileAt {
        tile,
        mask: e[0] >> TILE_MASK_SHIFT,
        slot: e[1],
        ix0: (tile % p.ntx) * TILE,
        iy0: (tile / p.ntx) * TILE,
    }
}

/// The footprint that acts on a cell, and its evaluation (twin of `struct Best`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Best {
    /// The evaluation; `e.engaged` is false when no footprint acts on the cell.
    pub e: Eval,
    /// Index of the footprint.
    pub k: usize,
    /// That footprint (`fps[k]`; the kernel keeps it so no caller reads `fps` at a
    /// per-cell index).
    pub fp: Footprint,
}

/// Twin of `flags_soil` in footprints.wgsl: the soil of a cell with these flags.
pub fn flags_soil(soils: &SoilTable, flags: u32) -> &SoilGpu {
    &soils[((flags >> SOIL_SHIFT) & SOIL_ID_MASK) as usize]
}

/// Twin of `cell_soil` in footprints.wgsl: the soil of cell `c`.
pub fn cell_soil<'a>(soils: &'a SoilTable, c: &Cell) -> &'a SoilGpu {
    flags_soil(soils, c.flags)
}

/// Twin of `load_cell` in footprints.wgsl: cell `i` of the cell store (the kernel reads it
/// as three vec4s, the software adapter's cheapest storage-buffer access).
pub fn load_cell(cells: &[Cell], i: usize) -> Cell {
    cells[i]
}

/// Twin of `store_cell` in footprints.wgsl: write cell `i` of the cell store.
pub fn store_cell(cells: &mut [Cell], i: usize, c: Cell) {
    cells[i] = c;
}

/// Twin of `store_committed` in footprints.wgsl: write cell `i` after a footprint engaged (or
/// released) it — its first eight words, and its last four (z0, z1s, zf, flags) only where
/// they differ bit for bit from `old`'s, what the store holds.
pub fn store_committed(cells: &mut [Cell], i: usize, old: &Cell, c: Cell) {
    let o: [[u32; 4]; 3] = bytemuck::cast(*old);
    let n: [[u32; 4]; 3] = bytemuck::cast(c);
    let mut out: [[u32; 4]; 3] = bytemuck::cast(cells[i]);
    out[0] = n[0];
    out[1] = n[1];
    if n[2] != o[2] {
        out[2] = n[2];
    }
    cells[i] = bytemuck::cast(out);
}

/// Twin of `row_span` in footprints.wgsl: columns `[lo, hi)` of the tile row at height `y` (tile
/// column `tx`) that a footprint in `mask` can reach.
pub fn row_span(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    y: f32,
    tx: u32,
    mask: u32,
) -> (u32, u32) {
    let mut lo = BIG;
    let mut hi = -BIG;
    let mut m = mask & ((1u32 << p.n_fp) - 1);
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let (a, b) = footprint_reach(p, s, &fps[k], y);
        lo = lo.min(a);
        hi = hi.max(b);
    }
    span_columns(p, lo, hi, tx)
}

/// Twin of `footprint_reach` in footprints.wgsl: the world x extent `(lo, hi)` footprint `fp`
/// can reach on the row at height `y`, or `(BIG, −BIG)` where its box misses the row.
pub fn footprint_reach(p: &DispatchParams, s: &SoilGpu, fp: &Footprint, y: f32) -> (f32, f32) {
    let band = if s.flow_fraction > 0.0 {
        s.flow_band_m
    } else {
        0.0
    };
    let strip = if s.bulldozing == BULLDOZING_PASSIVE {
        PASSIVE_STRIP_CELLS * p.cell_m
    } else {
        0.0
    };
    let r = fp.r_front.max(fp.r_rear).max(0.0);
    let along = fp.half_len * fp.cos_pitch.abs()
        + (r + fp.trap_rise) * fp.sin_pitch.abs()
        + r
        + p.cell_m
        + band.max(strip);
    let across = fp.half_width + p.cell_m + band;
    let ex = fp.cos_yaw.abs() * along + fp.sin_yaw.abs() * across;
    let ey = fp.sin_yaw.abs() * along + fp.cos_yaw.abs() * across;
    if (y - fp.cy).abs() <= ey {
        (fp.cx - ex, fp.cx + ex)
    } else {
        (BIG, -BIG)
    }
}

/// Twin of `span_columns` in footprints.wgsl: the columns `[lo, hi)` of tile column `tx` that
/// the world x extent `[x_lo, x_hi]` covers.
pub fn span_columns(p: &DispatchParams, x_lo: f32, x_hi: f32, tx: u32) -> (u32, u32) {
    let x_tile = p.x0 + (tx * TILE) as f32 * p.cell_m;
    let c0 = ((x_lo - x_tile) / p.cell_m).floor().clamp(0.0, TILE as f32);
    let c1 = ((x_hi - x_tile) / p.cell_m).ceil().clamp(0.0, TILE as f32);
    (c0 as u32, c1.max(c0) as u32)
}

/// Twin of `best_footprint`: among the footprints in `mask`, the deepest one that presses
/// the cell, else the first whose pass is still engaged.
#[allow(clippy::too_many_arguments)]
pub fn best_footprint(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    belt: &[f32],
    c: &Cell,
    x: f32,
    y: f32,
    mask: u32,
) -> Best {
    let mut best = Best::default();
    let mut m = mask & ((1u32 << p.n_fp) - 1);
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let fp = &fps[k];
        let e = eval_cell(cell_soil(soils, c), fp, belt, c, x, y, p.cell_m, p.dt_s);
        if (e.hit && (!best.e.hit || e.bottom < best.e.bottom)) || (e.engaged && !best.e.engaged) {
            best.e = e;
            best.k = k;
            best.fp = *fp;
        }
    }
    best
}

/// Twin of `ring_footprint` in footprints.wgsl: the first footprint in `mask` whose deposit band
/// holds the cell at (x, y) ([`in_band`]), or `MAX_FP` for none.
pub fn ring_footprint(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    x: f32,
    y: f32,
    mask: u32,
) -> usize {
    let mut found = MAX_FP;
    for (k, fp) in fps.iter().enumerate().take(p.n_fp as usize) {
        let listed = (mask >> k) & 1 != 0;
        if found >= MAX_FP && listed && in_band(s, fp, x, y) {
            found = k;
        }
    }
    found
}

/// Twin of `in_band` in footprints.wgsl: whether the cell at (x, y) lies in footprint `fp`'s
/// deposit band (ahead and beside, not behind; all round at rest).
pub fn in_band(s: &SoilGpu, fp: &Footprint, x: f32, y: f32) -> bool {
    let dx = x - fp.cx;
    let dy = y - fp.cy;
    let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
    let sl = (-dx * fp.sin_yaw + dy * fp.cos_yaw).abs();
    let v_along = fp.vx * fp.cos_yaw + fp.vy * fp.sin_yaw;
    let dir = if v_along < 0.0 { -1.0f32 } else { 1.0 };
    let seg = fp.half_len * fp.cos_pitch;
    let (ahead, behind) = if dir < 0.0 {
        (fp.r_rear, fp.r_front)
    } else {
        (fp.r_front, fp.r_rear)
    };
    let da = d * dir;
    let front = seg + ahead;
    let mut back = -(seg + behind);
    if v_along.abs() <= 1.0e-6 {
        back -= s.flow_band_m;
    }
    let inside = sl <= fp.half_width && da <= front && da >= -(seg + behind);
    let near = sl <= fp.half_width + s.flow_band_m && da <= front + s.flow_band_m && da >= back;
    near && !inside
}

/// Twin of `struct FaceOf` in footprints.wgsl.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaceOf {
    /// The share of the face's passive force.
    pub face: Face,
    /// Its footprint ([`MAX_FP`] for none).
    pub k: usize,
}

/// Twin of `face_footprint` in footprints.wgsl: the first footprint in `mask` whose leading face
/// the cell at (x, y) carries a share of ([`passive_face`]), with that share.
#[allow(clippy::too_many_arguments)]
pub fn face_footprint(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    c: &Cell,
    x: f32,
    y: f32,
    mask: u32,
) -> FaceOf {
    let mut o = FaceOf {
        face: Face::default(),
        k: MAX_FP,
    };
    let mut m = mask & ((1u32 << p.n_fp) - 1);
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let f = passive_face(cell_soil(soils, c), &fps[k], c, x, y, p.cell_m);
        if o.k >= MAX_FP && f.along != 0.0 {
            o.face = f;
            o.k = k;
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::soil::profile_bottom;
    use crate::footprint::{test_shape, FootprintPose};
    use glam::Vec3;

    /// `row_span` holds every cell a pitched, yawed footprint's bottom lies over: the
    /// kernels skip the columns outside it.
    #[test]
    fn row_span_holds_every_cell_under_the_bottom() {
        let h = 0.005f32;
        let (nx, ny) = (800u32, 800u32);
        let p = DispatchParams {
            nx,
            ny,
            ntx: nx / TILE,
            cell_m: h,
            n_fp: 1,
            x0: -2.0,
            y0: -2.0,
            ..Default::default()
        };
        let s = SoilGpu::default();
        let shape = test_shape(0.175, 0.226, Some((0.2, 0.05)));
        for pitch_deg in [-25.0f32, -5.0, 0.0, 3.0, 25.0] {
            for yaw_deg in [0.0f32, 30.0, 90.0] {
                let pose = FootprintPose {
                    center: Vec3::new(0.1, -0.05, 0.3),
                    yaw: yaw_deg.to_radians(),
                    pitch: pitch_deg.to_radians(),
                    ..Default::default()
                };
                let fps = [Footprint::new(&shape, &pose)];
                let fp = &fps[0];
                let mut under = 0;
                for iy in 0..ny {
                    let y = p.y0 + (iy as f32 + 0.5) * h;
                    for tx in 0..p.ntx {
                        let (c0, c1) = row_span(&p, &s, &fps, y, tx, 1);
                        for col in 0..TILE {
                            let x = p.x0 + ((tx * TILE + col) as f32 + 0.5) * h;
                            let (dx, dy) = (x - fp.cx, y - fp.cy);
                            let d = dx * fp.cos_yaw + dy * fp.sin_yaw;
                            let sl = -dx * fp.sin_yaw + dy * fp.cos_yaw;
                            let pb = profile_bottom(fp, &[], d, h);
                            let covered = (fp.half_width - sl.abs()) / h + 0.5 > 0.0;
                            if pb[0] >= BIG || pb[3] <= 0.0 || !covered {
                                continue;
                            }
                            under += 1;
                            assert!(
                                (c0..c1).contains(&col),
                                "pitch {pitch_deg}°, yaw {yaw_deg}°: cell ({x}, {y}) under the \
                                 bottom, column {col} outside {c0}..{c1}"
                            );
                        }
                    }
                }
                assert!(under > 10_000, "{under} cells under the bottom");
            }
        }
    }
}
