//! Tiles and their packing: cells live in 16 × 16 tiles, each stored contiguously in a
//! slot of the device's cell buffer once a footprint can reach it. A dispatch gets a list
//! of tile entries `[tile_id | footprint_mask << TILE_MASK_SHIFT, slot]`.
//!
//! Every constant here is kept in sync with the constant of the same name in
//! `shaders/soil.wgsl` (checked by `tests/layout.rs`).

/// Cells along one edge of a tile.
pub const TILE: u32 = 16;
/// Cells per tile.
pub const TILE_CELLS: u32 = TILE * TILE;
/// Low bits of a tile entry: the tile id.
pub const TILE_ID_MASK: u32 = 0xFF_FFFF;
/// Shift of the footprint mask in a tile entry (one bit per footprint above the id).
pub const TILE_MASK_SHIFT: u32 = 24;
/// Slot-table value of a tile that has never been stored (its cells are virgin).
pub const NO_SLOT: u32 = u32::MAX;
/// Workgroups per dispatch dimension (wgpu's limit); longer tile lists wrap into y.
pub const MAX_GROUPS_X: u32 = 65535;
/// Tiles per row of the contact kernel's cell texture (each tile is `3 × TILE_CELLS`
/// rgba32float texels: 7 680 texels to a row, within every adapter's 8 192).
pub const TEX_TILES_PER_ROW: u32 = 10;

/// Pack a tile id and the mask of footprints that can reach it.
pub fn tile_entry(tile: u32, mask: u32) -> u32 {
    tile | mask << TILE_MASK_SHIFT
}

/// The tile id of an entry.
pub fn entry_tile(entry: u32) -> u32 {
    entry & TILE_ID_MASK
}

/// The footprint mask of an entry.
pub fn entry_mask(entry: u32) -> u32 {
    entry >> TILE_MASK_SHIFT
}

/// Merge sorted (tile, footprint-bit) pairs into one entry per tile. Pairs with bit 0
/// (tiles listed only so that they are committed) are kept when `keep_empty`.
pub fn merge_entries(pairs: &[(u32, u32)], keep_empty: bool) -> Vec<u32> {
    let mut out: Vec<u32> = Vec::new();
    let mut last = u32::MAX;
    for &(t, m) in pairs {
        if m == 0 && !keep_empty {
            continue;
        }
        match out.last_mut() {
            Some(e) if t == last => *e |= m << TILE_MASK_SHIFT,
            _ => {
                out.push(tile_entry(t, m));
                last = t;
            }
        }
    }
    out
}

/// Group index of the tiles several footprints reach in [`contact_groups`] (after the
/// single-footprint groups 0 … MAX_FP − 1).
pub const MULTI_GROUP: usize = crate::wrench::MAX_FP;

/// The contact kernel's dispatch groups of the tile list `tiles` (entries
/// `[tile entry, slot]`) with `n_fp` footprints in use: `order` lists tile indices, group
/// by group — first the tiles that only footprint 0 reaches, then only footprint 1, …,
/// then ([`MULTI_GROUP`]) those that several reach — each group in list order; `ranges[g]`
/// is group g's `(first, count)` in `order`. Each tile appears once. A single-footprint
/// group runs a pipeline that reads its footprint once per dispatch (contact.wgsl).
pub fn contact_groups(tiles: &[[u32; 2]], n_fp: u32) -> (Vec<u32>, [(u32, u32); MULTI_GROUP + 1]) {
    let live = |e: u32| entry_mask(e) & ((1u32 << n_fp) - 1);
    let group = |e: u32| {
        let m = live(e);
        if m.count_ones() == 1 {
            m.trailing_zeros() as usize
        } else {
            MULTI_GROUP
        }
    };
    let mut counts = [0u32; MULTI_GROUP + 1];
    for t in tiles {
        counts[group(t[0])] += 1;
    }
    let mut ranges = [(0u32, 0u32); MULTI_GROUP + 1];
    let mut first = 0;
    for (r, &c) in ranges.iter_mut().zip(&counts) {
        *r = (first, c);
        first += c;
    }
    let mut next: Vec<u32> = ranges.iter().map(|r| r.0).collect();
    let mut order = vec![0u32; tiles.len()];
    for (i, t) in tiles.iter().enumerate() {
        let g = group(t[0]);
        order[next[g] as usize] = i as u32;
        next[g] += 1;
    }
    (order, ranges)
}

/// Where each listed tile's cells go in the contact kernel's cell texture: the rank of its
/// slot among the listed tiles' slots. Returns that place per list entry and the slots in
/// place order. Why not the list position: the list is in tile order and slots are handed
/// out in allocation order, so neighbours in the list are seldom neighbours in storage, and
/// every such break costs one buffer-to-texture copy; in slot order the tiles one
/// footprint has just reached are consecutive and go up in a few copies
/// (`texture_pieces` in src/gpu/mod.rs). Slots of a list are distinct.
pub fn texture_places(tiles: &[[u32; 2]]) -> (Vec<u32>, Vec<u32>) {
    let mut by_slot: Vec<u32> = (0..tiles.len() as u32).collect();
    by_slot.sort_unstable_by_key(|&i| tiles[i as usize][1]);
    let mut place = vec![0u32; tiles.len()];
    for (r, &i) in by_slot.iter().enumerate() {
        place[i as usize] = r as u32;
    }
    let slots = by_slot.iter().map(|&i| tiles[i as usize][1]).collect();
    (place, slots)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Places follow the slots' order: every list entry gets its own place, and the slot at
    /// a place is that entry's slot.
    #[test]
    fn texture_places_rank_the_slots() {
        let tiles = [
            [tile_entry(4, 1), 9],
            [tile_entry(5, 1), 2],
            [tile_entry(9, 2), 5],
            [tile_entry(12, 3), 3],
        ];
        let (place, slots) = texture_places(&tiles);
        assert_eq!(place, vec![3, 0, 2, 1]);
        assert_eq!(slots, vec![2, 3, 5, 9]);
        for (i, t) in tiles.iter().enumerate() {
            assert_eq!(slots[place[i] as usize], t[1]);
        }
        assert_eq!(texture_places(&[]), (vec![], vec![]));
    }

    #[test]
    fn entries_pack_and_merge() {
        let e = tile_entry(12345, 0b101);
        assert_eq!((entry_tile(e), entry_mask(e)), (12345, 0b101));
        let pairs = [(3, 1), (3, 2), (5, 0), (7, 4)];
        assert_eq!(
            merge_entries(&pairs, false),
            vec![tile_entry(3, 3), tile_entry(7, 4)]
        );
        assert_eq!(
            merge_entries(&pairs, true),
            vec![tile_entry(3, 3), tile_entry(5, 0), tile_entry(7, 4)]
        );
    }
}
