//! CPU twin of `shaders/contact.wgsl`.

use glam::Vec3;

use super::belt::belt_row;
use super::footprints::{
    best_footprint, face_footprint, footprint_reach, in_band, ring_footprint, row_span,
    span_columns, store_cell, store_committed, Best, FaceOf,
};
use super::footprints::{cell_soil, tile_at};
use super::soil::eval_cell;
use super::soil::{committed, passive_face, release_changes, released, Eval, Face, MIN_NZ};
use crate::footprint::Footprint;
use crate::grid::{Cell, ContactGroups, DispatchParams, TILE, TILE_CELLS};
use crate::soil::{SoilGpu, SoilTable, BULLDOZING_PASSIVE, PRESSURE_PEAT};
use crate::wrench::*;

/// Twin of `contribution` in contact.wgsl.
pub fn contribution(s: &SoilGpu, fp: &Footprint, e: &Eval) -> [f32; NCOMP] {
    let mut o = [0.0f32; NCOMP];
    let inv_nz = 1.0 / e.n.z.max(MIN_NZ);
    let fn_ = e.n * (e.p * e.area * inv_nz);
    let w = e.area * inv_nz * fp.shear_width_factor;
    let fs = e.sf * w;
    let uh = Vec3::new(fp.cos_yaw, fp.sin_yaw, 0.0);
    let vh = Vec3::new(-fp.sin_yaw, fp.cos_yaw, 0.0);
    let cu = e.sdir.dot(uh);
    let cv = e.sdir.dot(vh);
    o[W_SHEAR_DFDV_ALONG] = w * (e.k_perp + (e.k_par - e.k_perp) * cu * cu);
    o[W_SHEAR_DFDV_ACROSS] = w * (e.k_perp + (e.k_par - e.k_perp) * cv * cv);
    let f = fn_ + fs;
    let m = e.rel.cross(f);
    let thrust = fs.dot(uh);
    o[W_FX] = f.x;
    o[W_FY] = f.y;
    o[W_FZ] = f.z;
    o[W_MX] = m.x;
    o[W_MY] = m.y;
    o[W_MZ] = m.z;
    if e.d >= 0.0 {
        o[W_NORMAL_FRONT] = fn_.z;
        o[W_THRUST_FRONT] = thrust;
    } else {
        o[W_NORMAL_REAR] = fn_.z;
        o[W_THRUST_REAR] = thrust;
    }
    o[W_AREA] = e.area;
    o[W_CELLS] = 1.0;
    o[W_PRESSURE_ALONG] = fn_.dot(uh);
    o[W_MAX_ZC] = e.zc;
    o[W_BOGGED] = if s.pressure_model == PRESSURE_PEAT && e.zc > s.mat_thickness_m {
        1.0
    } else {
        0.0
    };
    o[W_PRESSURE_FORCE] = e.p * e.area;
    if e.rut {
        o[W_RUT_AREA] = e.area;
        o[W_RUT_DROP] = e.area * e.drop;
        o[W_RUT_Z1] = e.area * e.z1s;
    }
    o[W_DISPLACED] = e.area * e.dz1;
    o
}

/// Twin of `face_contribution` in contact.wgsl: a cell's share of the passive force on a
/// footprint's leading face, its moment about the footprint centre and its along-track part.
pub fn face_contribution(face: &Face, o: &mut [f32; NCOMP]) {
    let m = face.rel.cross(face.f);
    o[W_FX] = face.f.x;
    o[W_FY] = face.f.y;
    o[W_FZ] = face.f.z;
    o[W_MX] = m.x;
    o[W_MY] = m.y;
    o[W_MZ] = m.z;
    o[W_PASSIVE] = face.along;
}

/// Twin of `add_belt_row` in contact.wgsl: a pressed cell of the straight run's pressure
/// force and shear force along the track, from its contribution `o`, added to its belt row of `rows` (the twin
/// of `belt_rows`) in fixed point; integer sums are the same in any order, so the twin's
/// threads each keep their own rows and add them up after.
pub fn add_belt_row(rows: &mut [i32], fp: &Footprint, e: &Eval, o: &[f32; NCOMP]) {
    let at =
        2 * ((fp.belt >> 16) as usize * MAX_BELT_NODES + belt_row(fp, e.d / fp.cos_pitch) as usize);
    let fixed = |v: f32| (v * BELT_ROW_SCALE).round_ties_even() as i32;
    rows[at] = rows[at].wrapping_add(fixed(o[W_PRESSURE_FORCE]));
    rows[at + 1] = rows[at + 1].wrapping_add(fixed(o[W_THRUST_FRONT] + o[W_THRUST_REAR]));
}

/// Twin of `accumulate` in contact.wgsl: add a cell's contribution to the row partial
/// `part` (sums, the max-reduced slot W_MAX_ZC by max).
pub fn accumulate(part: &mut [f32], o: &[f32; NCOMP]) {
    for (i, (a, v)) in part.iter_mut().zip(o).enumerate() {
        *a = if i == W_MAX_ZC { a.max(*v) } else { *a + v };
    }
}

/// [`crate::kernels::Pass::Contact`]: `contact` over the list's tiles.
pub(super) fn contact_pass(k: &mut super::CpuKernels, i: &crate::kernels::StepInputs) {
    let threads = k.threads;
    let belt = Belt {
        heights: i.belt,
        rows: &mut k.belt_rows,
    };
    contact(
        i.contact_params,
        i.soils,
        i.fps,
        belt,
        i.tiles,
        &mut k.cells,
        &mut k.partials,
        threads,
    );
}

/// The twins of the contact kernel's belt bindings: `BELT_H` (every footprint's profile
/// heights, `MAX_BELT_NODES` each; empty without belts) and `belt_rows` (cleared by each
/// contact pass, `2 × MAX_FP × MAX_BELT_NODES` when some footprint has a belt).
pub struct Belt<'a> {
    /// `BELT_H`.
    pub heights: &'a [f32],
    /// `belt_rows`.
    pub rows: &'a mut Vec<i32>,
}

/// Twin of the `contact` kernel (with `p.fused == 1` it also commits each cell, as the
/// fused step does): per tile row (one invocation each), its cells in column order, each
/// added to its footprint's row partial `[row][footprint][component]`. Tiles are spread
/// over up to `threads` threads, as workgroups over a device's cores: every row's sum is
/// the same whichever thread runs it, so the result does not depend on `threads`.
#[allow(clippy::too_many_arguments)]
pub fn contact(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    belt: Belt,
    tiles: &[[u32; 2]],
    cells: &mut [Cell],
    partials: &mut Vec<f32>,
    threads: usize,
) {
    let heights = belt.heights;
    let n_rows = if fps.iter().any(|f| f.belt != 0) {
        2 * MAX_FP * MAX_BELT_NODES
    } else {
        0
    };
    belt.rows.clear();
    belt.rows.resize(n_rows, 0);
    let per_tile = TILE as usize * MAX_FP * NCOMP;
    partials.clear();
    partials.resize(tiles.len() * per_tile, 0.0);
    let n = (p.n_tiles as usize).min(tiles.len());
    // Each active tile owns its storage slot (a tile is stored once) and its partial rows.
    let mut slots: Vec<Option<&mut [Cell]>> =
        cells.chunks_mut(TILE_CELLS as usize).map(Some).collect();
    let mut work: Vec<(u32, &mut [Cell], &mut [f32])> = tiles[..n]
        .iter()
        .zip(partials.chunks_mut(per_tile))
        .map(|(&[entry, slot], part)| {
            let cells = slots[slot as usize]
                .take()
                .expect("a storage slot is listed by one active tile");
            (entry, cells, part)
        })
        .collect();
    // A thread costs tens of µs to start: small dispatches stay on this one.
    let threads = threads.clamp(1, 1 + work.len() / MIN_TILES_PER_THREAD);
    if threads == 1 {
        for (entry, cells, part) in work.iter_mut() {
            contact_tile(p, soils, fps, heights, *entry, cells, part, belt.rows);
        }
        return;
    }
    let chunk = work.len().div_ceil(threads);
    let mut sums: Vec<Vec<i32>> = Vec::new();
    std::thread::scope(|sc| {
        let handles: Vec<_> = work
            .chunks_mut(chunk)
            .map(|batch| {
                sc.spawn(move || {
                    let mut rows = vec![0i32; n_rows];
                    for (entry, cells, part) in batch.iter_mut() {
                        contact_tile(p, soils, fps, heights, *entry, cells, part, &mut rows);
                    }
                    rows
                })
            })
            .collect();
        sums = handles
            .into_iter()
            .map(|h| h.join().expect("a contact thread does not panic"))
            .collect();
    });
    for part in sums {
        for (a, b) in belt.rows.iter_mut().zip(part) {
            *a = a.wrapping_add(b);
        }
    }
}

/// Twin of `single_footprint` in contact.wgsl: footprint `k` (`fp`) and its evaluation of
/// a cell that only it can reach (what `best_footprint` gives for a one-bit mask: that
/// evaluation, engaged or not, whose fields are read only where it is).
#[allow(clippy::too_many_arguments)]
pub fn single_footprint(
    p: &DispatchParams,
    soils: &SoilTable,
    fp: &Footprint,
    belt: &[f32],
    k: usize,
    c: &Cell,
    x: f32,
    y: f32,
) -> Best {
    Best {
        e: eval_cell(cell_soil(soils, c), fp, belt, c, x, y, p.cell_m, p.dt_s),
        k,
        fp: *fp,
    }
}

/// Twin of `group_first` in contact.wgsl: the first entry of dispatch group `g` in the
/// contact kernel's tile order.
pub fn group_first(groups: &ContactGroups, g: usize) -> u32 {
    groups.first[g / 4][g % 4]
}

/// Twin of `group_of` in contact.wgsl: the single-footprint group holding entry `o` of the
/// tile order (`o < group_first(MAX_FP)`). The twin evaluates a tile by its own mask
/// instead; `contact_groups`' test checks the two agree.
pub fn group_of(groups: &ContactGroups, o: u32) -> usize {
    (1..MAX_FP).filter(|&g| o >= group_first(groups, g)).count()
}

/// Twin of `tile_cell` in contact.wgsl: cell `li` of a listed tile. The kernel reads the
/// copy of the tile's cells made in a texture before the dispatch, which holds the same
/// values; the twin reads the tile's cells `tile` themselves.
pub fn tile_cell(tile: &[Cell], li: usize) -> Cell {
    tile[li]
}

/// Twin of `footprint_columns` in contact.wgsl: the columns `[lo, hi)` of tile column `tx`
/// that footprint `k` can reach on the row at height `y`; none for `k >= MAX_FP`.
pub fn footprint_columns(
    p: &DispatchParams,
    s: &SoilGpu,
    fps: &[Footprint],
    k: u32,
    y: f32,
    tx: u32,
) -> (u32, u32) {
    if k as usize >= MAX_FP {
        return (0, 0);
    }
    let (a, b) = footprint_reach(p, s, &fps[k as usize], y);
    span_columns(p, a, b, tx)
}

/// Twin of `column_mask` in contact.wgsl: the footprints of `live` that `best_footprint`
/// evaluates at column `col` (the first two, `ka` and `kb`, only inside their columns `sa`,
/// `sb`; outside them a footprint neither presses nor engages a cell, so the choice is the
/// same as over all of `live`).
pub fn column_mask(live: u32, col: u32, ka: u32, sa: (u32, u32), kb: u32, sb: (u32, u32)) -> u32 {
    let out_a = (ka as usize) < MAX_FP && (col < sa.0 || col >= sa.1);
    let out_b = (kb as usize) < MAX_FP && (col < sb.0 || col >= sb.1);
    let bit = |k: u32, out: bool| if out { 1u32 << (k & 31) } else { 0 };
    live & !(bit(ka, out_a) | bit(kb, out_b))
}

/// Active tiles per extra thread before `contact` starts one.
const MIN_TILES_PER_THREAD: usize = 16;

/// One workgroup of the `contact` kernel: the tile `entry` (id and footprint mask) with its
/// stored cells `cells` and its rows' partials `part`.
#[allow(clippy::too_many_arguments)]
fn contact_tile(
    p: &DispatchParams,
    soils: &SoilTable,
    fps: &[Footprint],
    belt: &[f32],
    entry: u32,
    cells: &mut [Cell],
    part: &mut [f32],
    rows: &mut [i32],
) {
    // The scene's soil: its flow and bulldozing settings hold for every soil.
    let s = &soils[0];
    let te = tile_at(p, [entry, 0]);
    let mask = te.mask;
    // The kernel runs a tile that one footprint reaches in a SINGLE dispatch
    // (`contact_groups`): the same evaluation, without the loop over the mask.
    let live = mask & ((1u32 << p.n_fp) - 1);
    let single = (live.count_ones() == 1).then(|| live.trailing_zeros() as usize);
    // The tile's first two footprints (32 for none, as firstTrailingBit's "none" in the
    // kernel: both are ≥ MAX_FP).
    let ka = live.trailing_zeros();
    let kb = (live & live.wrapping_sub(1)).trailing_zeros();
    let tx = te.tile % p.ntx;
    for row in 0..TILE {
        let iy = te.iy0 + row;
        let base = row as usize * MAX_FP * NCOMP;
        part[base..base + p.n_fp as usize * NCOMP].fill(0.0);
        if iy >= p.ny {
            continue;
        }
        let y = p.y0 + (iy as f32 + 0.5) * p.cell_m;
        let ncol = TILE.min(p.nx - tx * TILE);
        // As the kernel: the single footprint's span, or the row span and the first two
        // footprints' own columns.
        let ((lo, hi), sa, sb) = match single {
            Some(k) => {
                let (a, b) = footprint_reach(p, s, &fps[k], y);
                (span_columns(p, a, b, tx), (0, 0), (0, 0))
            }
            None => (
                row_span(p, s, fps, y, tx, mask),
                footprint_columns(p, s, fps, ka, y, tx),
                footprint_columns(p, s, fps, kb, y, tx),
            ),
        };
        let (c0, c1) = (lo.min(ncol), hi.min(ncol));
        if p.fused == 1 {
            for col in (0..c0).chain(c1..ncol) {
                let at = (row * TILE + col) as usize;
                let c = tile_cell(cells, at);
                let cs = cell_soil(soils, &c);
                if release_changes(cs, &c) {
                    store_cell(cells, at, released(cs, &c));
                }
            }
        }
        for col in c0..c1 {
            let ix = tx * TILE + col;
            let at = (row * TILE + col) as usize;
            let c = tile_cell(cells, at);
            let x = p.x0 + (ix as f32 + 0.5) * p.cell_m;
            let best = match single {
                Some(k) => single_footprint(p, soils, &fps[k], belt, k, &c, x, y),
                None => {
                    let m = column_mask(live, col, ka, sa, kb, sb);
                    best_footprint(p, soils, fps, belt, &c, x, y, m)
                }
            };
            let mut o = [0.0f32; NCOMP];
            let mut own = MAX_FP;
            if best.e.hit {
                o = contribution(s, &best.fp, &best.e);
                own = best.k;
                // As the kernel: the straight run's cells only.
                let on_run =
                    best.fp.belt != 0 && best.e.d.abs() <= best.fp.half_len * best.fp.cos_pitch;
                if on_run {
                    add_belt_row(rows, &best.fp, &best.e, &o);
                }
            } else if !best.e.engaged {
                if s.flow_fraction > 0.0 {
                    // As the kernel: the SINGLE pipeline tests its footprint directly.
                    let k = match single {
                        Some(k) if in_band(s, &fps[k], x, y) => k,
                        Some(_) => MAX_FP,
                        None => ring_footprint(p, s, fps, x, y, mask),
                    };
                    if k < MAX_FP {
                        o[W_RING_AREA] = p.cell_m * p.cell_m;
                        own = k;
                    }
                }
                if s.bulldozing == BULLDOZING_PASSIVE {
                    // As the kernel: the SINGLE pipeline evaluates its footprint directly.
                    let fo = match single {
                        Some(k) => {
                            let face =
                                passive_face(cell_soil(soils, &c), &fps[k], &c, x, y, p.cell_m);
                            FaceOf {
                                face,
                                k: if face.along != 0.0 { k } else { MAX_FP },
                            }
                        }
                        None => face_footprint(p, soils, fps, &c, x, y, mask),
                    };
                    if fo.k < MAX_FP && (own >= MAX_FP || own == fo.k) {
                        face_contribution(&fo.face, &mut o);
                        own = fo.k;
                    }
                }
            }
            // (The kernel sums the tile's first two footprints in registers: the same
            // additions in the same order as here.)
            let cs = cell_soil(soils, &c);
            if p.fused == 1 && (best.e.engaged || release_changes(cs, &c)) {
                let nc = if best.e.engaged {
                    committed(cs, &c, &best.e)
                } else {
                    released(cs, &c)
                };
                store_committed(cells, at, &c, nc);
            }
            if own < MAX_FP {
                let b = base + own * NCOMP;
                accumulate(&mut part[b..b + NCOMP], &o);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpu::soil::virgin_pressure;
    use crate::footprint::{test_shape, FootprintPose};
    use crate::grid::tiles::{contact_groups, entry_mask, tile_entry, MULTI_GROUP};
    use crate::grid::{F_IN_CONTACT, F_SHEARED_PREV};

    /// A small deterministic generator (xorshift), so the cells are the same every run.
    struct Rng(u64);
    impl Rng {
        fn f(&mut self, lo: f32, hi: f32) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * ((self.0 >> 40) as f32 / (1u64 << 24) as f32)
        }
    }

    /// `column_mask` leaves `best_footprint`'s choice as it is over the whole mask: on rows
    /// of tiles that two pressing tracks share (nose to tail, pitched, yawed), with cells of
    /// random depths and histories (passes under way among them), every cell gets the same
    /// footprint and the same evaluation, bit for bit. Not vacuous: the masks drop a
    /// footprint for many cells, keep both for some, and cells are pressed and engaged.
    #[test]
    fn column_mask_keeps_the_footprint_choice() {
        let h = 0.02f32;
        let p = DispatchParams {
            nx: 320,
            ny: 160,
            ntx: 320 / TILE,
            cell_m: h,
            dt_s: 1e-3,
            n_fp: 2,
            x0: -3.2,
            y0: -1.6,
            ..Default::default()
        };
        let s = crate::soil::SoilGpu {
            kc: 0.81e3,
            kphi: 3.88e4,
            n: 0.48,
            c: 5000.0,
            tan_phi: 0.105,
            k_jh: 0.025,
            kr: 0.42,
            kw: 0.037,
            mat_thickness_m: f32::MAX,
            ..Default::default()
        };
        let mut r = Rng(0x9E37_79B9_7F4A_7C15);
        let (mut dropped, mut both, mut pressed, mut engaged) = (0, 0, 0, 0);
        for (yaw, pitch) in [(0.0f32, 0.0f32), (0.0, 0.08), (0.3, -0.05), (1.2, 0.1)] {
            let (c, sn) = (yaw.cos(), yaw.sin());
            let fps: Vec<Footprint> = [0.905f32, -0.905]
                .iter()
                .map(|&d| {
                    let pose = FootprintPose {
                        center: Vec3::new(d * c, d * sn, -0.22),
                        yaw,
                        pitch,
                        velocity: Vec3::new(0.4 * c, 0.4 * sn, 0.0),
                        v_belt: 0.5,
                        slip: 0.2,
                        ..Default::default()
                    };
                    Footprint::new(&test_shape(0.175, 0.226, None), &pose)
                })
                .collect();
            let live = 0b11u32;
            let (ka, kb) = (0u32, 1u32);
            for iy in 0..p.ny {
                let y = p.y0 + (iy as f32 + 0.5) * h;
                for tx in 0..p.ntx {
                    let (c0, c1) = row_span(&p, &s, &fps, y, tx, live);
                    let sa = footprint_columns(&p, &s, &fps, ka, y, tx);
                    let sb = footprint_columns(&p, &s, &fps, kb, y, tx);
                    for col in c0..c1 {
                        let x = p.x0 + ((tx * TILE + col) as f32 + 0.5) * h;
                        let z0 = r.f(-0.02, 0.02);
                        let mut cell = Cell::virgin(z0);
                        cell.z1 = r.f(0.0, 0.25);
                        cell.p1 = virgin_pressure(&s, 0.55, 0.8, cell.z1);
                        cell.sx = r.f(-3.0e3, 3.0e3);
                        cell.j = r.f(0.0, 0.08);
                        let passes = (r.f(0.0, 3.99)) as u32;
                        cell.flags = passes
                            | if passes > 0 && r.f(0.0, 1.0) < 0.5 {
                                F_IN_CONTACT | F_SHEARED_PREV
                            } else {
                                0
                            };
                        let full = best_footprint(
                            &p,
                            &crate::soil::single_soil(s),
                            &fps,
                            &[],
                            &cell,
                            x,
                            y,
                            live,
                        );
                        let m = column_mask(live, col, ka, sa, kb, sb);
                        let cut = best_footprint(
                            &p,
                            &crate::soil::single_soil(s),
                            &fps,
                            &[],
                            &cell,
                            x,
                            y,
                            m,
                        );
                        assert_eq!(
                            full.e.hit, cut.e.hit,
                            "yaw {yaw}, pitch {pitch}: ({x}, {y})"
                        );
                        assert_eq!(full.e.engaged, cut.e.engaged, "({x}, {y})");
                        if full.e.engaged {
                            assert_eq!(full.k, cut.k, "({x}, {y})");
                            assert_eq!(full.e, cut.e, "({x}, {y})");
                        }
                        dropped += (m != live) as u32;
                        both += (m == live) as u32;
                        pressed += full.e.hit as u32;
                        engaged += (full.e.engaged && !full.e.hit) as u32;
                    }
                }
            }
        }
        assert!(
            dropped > 1000 && both > 100,
            "dropped {dropped}, both {both}"
        );
        assert!(
            pressed > 1000 && engaged > 10,
            "pressed {pressed}, engaged {engaged}"
        );
    }

    /// Every tile lands once, in the group of its only footprint or in the multi group,
    /// in list order within a group; mask bits beyond `n_fp` are ignored.
    #[test]
    fn contact_groups_partition_the_list() {
        let tiles = [
            [tile_entry(10, 0b0010), 7],
            [tile_entry(11, 0b0011), 3],
            [tile_entry(12, 0b0001), 9],
            [tile_entry(13, 0b0010), 1],
            [tile_entry(14, 0b1100), 2],
            [tile_entry(15, 0b10100), 4],
        ];
        let (order, ranges) = contact_groups(&tiles, 4);
        assert_eq!(ranges[0], (0, 1));
        assert_eq!(ranges[1], (1, 2));
        assert_eq!(ranges[2], (3, 1));
        assert_eq!(ranges[3], (4, 0));
        assert_eq!(ranges[MULTI_GROUP], (4, 2));
        assert_eq!(order, vec![2, 0, 3, 5, 1, 4]);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..tiles.len() as u32).collect::<Vec<_>>());
        assert_eq!(contact_groups(&[], 4).0, Vec::<u32>::new());
        // The kernel finds an entry's single group from the group starts alone (group_of),
        // across the empty group 3 and the unused 4 … 7.
        let g = crate::grid::ContactGroups::from_ranges(&ranges);
        let singles = ranges[MULTI_GROUP].0;
        for o in 0..singles {
            let t = tiles[order[o as usize] as usize][0];
            let live = entry_mask(t) & 0b1111;
            assert_eq!(group_of(&g, o), live.trailing_zeros() as usize, "entry {o}");
        }
        assert_eq!(group_first(&g, MULTI_GROUP + 1), 6);
    }
}
