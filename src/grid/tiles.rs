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

#[cfg(test)]
mod tests {
    use super::*;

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
