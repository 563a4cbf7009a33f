//! Per-footprint force sums read back from the reduction.

use glam::Vec3;

/// Components per footprint in the reduction output (kept in sync with `NCOMP` in soil.wgsl).
pub const NCOMP: usize = 16;
/// Most footprints one grid evaluates at once (kept in sync with `MAX_FP` in soil.wgsl).
pub const MAX_FP: usize = 8;
/// Slot of the max-reduced component (max compression sinkage).
pub const SLOT_MAX_ZC: usize = 13;

/// Soil forces on one footprint, summed over its cells (world frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Total force on the track (normal + shear) [N].
    pub force: Vec3,
    /// Moment about the footprint centre [N·m].
    pub moment: Vec3,
    /// Vertical component of the normal (pressure) force on the front half [N].
    pub normal_front: f32,
    /// Same on the rear half [N].
    pub normal_rear: f32,
    /// Shear force along the track axis on the front half [N] (thrust, > 0 forward).
    pub thrust_front: f32,
    /// Same on the rear half [N].
    pub thrust_rear: f32,
    /// Loaded horizontal area [m²].
    pub area: f32,
    /// Cells in contact.
    pub cells: f32,
    /// Pressure force along the track axis [N] (< 0: resists forward motion).
    pub pressure_along: f32,
    /// Deepest compression sinkage under the footprint [m].
    pub max_sinkage: f32,
    /// Cells pressed through the peat surface mat.
    pub bogged_cells: f32,
    /// Σ p·A [N] (= vertical normal force on flat bottoms).
    pub pressure_force: f32,
}

impl Wrench {
    /// Decode one footprint's 16 reduced components.
    pub fn from_slots(s: &[f32]) -> Self {
        Wrench {
            force: Vec3::new(s[0], s[1], s[2]),
            moment: Vec3::new(s[3], s[4], s[5]),
            normal_front: s[6],
            normal_rear: s[7],
            thrust_front: s[8],
            thrust_rear: s[9],
            area: s[10],
            cells: s[11],
            pressure_along: s[12],
            max_sinkage: s[13],
            bogged_cells: s[14],
            pressure_force: s[15],
        }
    }
    /// Total vertical normal force [N].
    pub fn normal(&self) -> f32 {
        self.normal_front + self.normal_rear
    }
    /// Total thrust [N].
    pub fn thrust(&self) -> f32 {
        self.thrust_front + self.thrust_rear
    }
    /// Mean pressure over the loaded area [Pa].
    pub fn mean_pressure(&self) -> f32 {
        if self.area > 0.0 {
            self.pressure_force / self.area
        } else {
            0.0
        }
    }
}

/// Decode the reduction output of `n` footprints.
pub fn decode(raw: &[f32], n: usize) -> Vec<Wrench> {
    (0..n)
        .map(|k| Wrench::from_slots(&raw[k * NCOMP..(k + 1) * NCOMP]))
        .collect()
}
