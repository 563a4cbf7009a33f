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

/// One dispatch's group of the contact kernel's tile list (uniform, 16 bytes, bound at a
/// dynamic offset of [`CONTACT_GROUP_STRIDE`] per group; a single group's footprint is
/// bound beside it at the same offset): see [`crate::grid::tiles::contact_groups`].
///
/// Kept in sync with `struct ContactGroup` in `shaders/contact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ContactGroup {
    /// The group's first entry in the contact kernel's tile order.
    pub first: u32,
    /// Tiles in the group.
    pub count: u32,
    /// Padding to a 16-byte multiple (uniform buffer rule).
    pub pad0: u32,
    /// Padding.
    pub pad1: u32,
}

/// Bytes between two groups' records (and two group footprints) in their uniform buffers:
/// wgpu's default `min_uniform_buffer_offset_alignment`, which every adapter meets.
pub const CONTACT_GROUP_STRIDE: u64 = 256;
