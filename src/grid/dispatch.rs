//! Per-dispatch uniform parameters shared by the per-step kernels.

use bytemuck::{Pod, Zeroable};

/// Grid and step parameters of one dispatch (uniform buffer, 48 bytes).
///
/// Kept in sync with `struct DispatchParams` in `shaders/soil.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DispatchParams {
    /// Cells along x.
    pub nx: u32,
    /// Cells along y.
    pub ny: u32,
    /// Tiles along x.
    pub ntx: u32,
    /// Number of tiles in the tile list of this dispatch.
    pub n_tiles: u32,
    /// Cell spacing h [m].
    pub cell_m: f32,
    /// Time step over which shear displacement grows [s] (0: a static press).
    pub dt_s: f32,
    /// Step counter (informational).
    pub step: u32,
    /// Number of footprints in use (≤ [`crate::wrench::MAX_FP`]).
    pub n_fp: u32,
    /// World x of the grid's lower-left corner [m].
    pub x0: f32,
    /// World y of the grid's lower-left corner [m].
    pub y0: f32,
    /// 1: the contact kernel also commits the cells it evaluates (a fused step).
    pub fused: u32,
    /// Padding to a 16-byte multiple (uniform buffer rule).
    pub pad1: u32,
}

/// Where the contact kernel's dispatch groups lie in its tile order (uniform, 48 bytes):
/// group g — the tiles only footprint g reaches for g < `MAX_FP`, then the tiles several
/// reach — is entries `first[g] .. first[g + 1]`; see
/// [`crate::grid::tiles::contact_groups`].
///
/// Kept in sync with `struct ContactGroups` in `shaders/contact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ContactGroups {
    /// The groups' first entries (`MAX_FP` + 2 used: the end of the last group too).
    pub first: [[u32; 4]; 3],
}

impl ContactGroups {
    /// The record for groups `ranges` (`(first, count)` per group, as
    /// [`crate::grid::tiles::contact_groups`] gives them).
    pub fn from_ranges(ranges: &[(u32, u32)]) -> Self {
        let mut g = ContactGroups::default();
        for (k, &(first, _)) in ranges.iter().enumerate() {
            g.first[k / 4][k % 4] = first;
        }
        if let Some(&(first, count)) = ranges.last() {
            let k = ranges.len();
            g.first[k / 4][k % 4] = first + count;
        }
        g
    }
}

/// Rows summed per block by `reduce_blocks` (kept in sync with `REDUCE_BLOCK` in
/// shaders/soil.wgsl).
pub const REDUCE_BLOCK: u32 = 64;

/// The most tiles one dispatch may reduce: `reduce` sums at most 65 535 blocks (the
/// software adapter's cap on loop trips).
pub const MAX_REDUCED_TILES: usize = 65_535 * REDUCE_BLOCK as usize / super::TILE as usize;

/// Cells beyond a footprint's reach that its tile lists and row spans add under passive
/// bulldozing: the strip ahead of the face that carries its force (`passive_face`) lies
/// within 2.5 cells of it (kept in sync with `PASSIVE_STRIP_CELLS` in soil.wgsl).
pub const PASSIVE_STRIP_CELLS: f32 = 3.0;
