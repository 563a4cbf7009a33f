//! The per-cell soil state stored in the GPU grid buffer.

use bytemuck::{Pod, Zeroable};

/// Low 16 bits of [`Cell::flags`]: number of distinct contact episodes (passes).
pub const PASS_MASK: u32 = 0xFFFF;
/// Flag: the cell was in contact at the last commit (a pass is under way).
pub const F_IN_CONTACT: u32 = 0x1_0000;
/// Flag: the cell had been sheared (j ≥ `soil.shear.sheared_after_m` in some earlier pass)
/// before the current pass.
pub const F_SHEARED_PREV: u32 = 0x2_0000;
/// Flag: peat cell pressed deeper than the surface-mat thickness ("bogged").
pub const F_BOGGED: u32 = 0x4_0000;
/// Bits of [`Cell::flags`] from which the cell's soil id (its index in the scene's soils)
/// is stored (kept in sync with `SOIL_SHIFT` in soil.wgsl).
pub const SOIL_SHIFT: u32 = 24;
/// Mask of the soil id after the shift (kept in sync with `SOIL_ID_MASK` in soil.wgsl).
pub const SOIL_ID_MASK: u32 = 7;

/// One soil cell: 48 bytes (12 × 4-byte words), no padding.
///
/// Kept in sync with `struct Cell` in `shaders/soil.wgsl` (checked by `tests/layout.rs`).
/// Sinkages are positive downward. `z1` and the elastic rebound are measured from the
/// column's top, its base `z0 − ss + zf` (slip sinkage lowers it, deposited loose soil
/// raises it); the unloaded surface lies `z1·(1 − rs)` below it. The shear stress of the
/// shear stress is a state of the cell (`sx, sy`, with the accumulated displacement `j`:
/// docs/physics.md, "Shear as a state").
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Cell {
    /// Current surface height [m]: the track bottom while in contact, the rebounded surface after.
    pub surf: f32,
    /// Normal pressure of the last committed step [Pa] (scratch, for output).
    pub p: f32,
    /// Tangential stress of the soil on the track, world x [Pa]: the shear state of the
    /// current/last pass (0 at its start).
    pub sx: f32,
    /// Tangential stress of the soil on the track, world y [Pa].
    pub sy: f32,
    /// Accumulated shear displacement of the current/last pass [m]: grows by the step's
    /// displacement on the steps that yield, carried along the belt as the stress is.
    pub j: f32,
    /// Slip sinkage applied so far [m] (permanent lowering of the surface).
    pub ss: f32,
    /// Deepest compression sinkage ever reached [m] (virgin-compression front).
    pub z1: f32,
    /// Pressure at `z1` [Pa].
    pub p1: f32,
    /// Original surface height [m].
    pub z0: f32,
    /// `z1` when the current (or last) pass began: the compression front the earlier
    /// passes left [m] (0 on virgin soil); the rut floor is `(1 − rs)·z1s` below the base.
    pub z1s: f32,
    /// Soil flow: loose soil deposited here minus soil eroded from here [m].
    pub zf: f32,
    /// Pass count in the low 16 bits, `F_*` flags above.
    pub flags: u32,
}

impl Cell {
    /// Whether every float field is finite.
    pub fn is_finite(&self) -> bool {
        [
            self.z0, self.surf, self.z1, self.p1, self.sx, self.sy, self.j, self.ss, self.p,
            self.z1s, self.zf,
        ]
        .iter()
        .all(|v| v.is_finite())
    }

    /// A virgin cell with its surface at height `z0` [m].
    pub fn virgin(z0: f32) -> Self {
        Cell {
            z0,
            surf: z0,
            ..Default::default()
        }
    }

    /// Number of passes (contact episodes) so far.
    pub fn passes(&self) -> u32 {
        self.flags & PASS_MASK
    }

    /// Rut depth below the original surface [m] (positive down; negative on a berm).
    pub fn depth(&self) -> f32 {
        self.z0 - self.surf
    }
}
