//! Per-footprint force sums read back from the reduction, and the slots they occupy.
//!
//! The slot constants are kept in sync with the `W_*` constants of the same names in
//! `shaders/soil.wgsl` (checked by `tests/layout.rs`).

use glam::Vec3;

/// Components per footprint in the reduction output.
pub const NCOMP: usize = 24;
/// Most footprints one grid evaluates at once.
pub const MAX_FP: usize = 8;
/// Most nodes of one footprint's belt profile (kept in sync with soil.wgsl): the profile
/// heights `BELT_H` and the belt rows are `MAX_FP × MAX_BELT_NODES` long.
pub const MAX_BELT_NODES: usize = 128;
/// The belt rows' fixed point: a row sums its cells' forces as integers of 1/BELT_ROW_SCALE
/// N (kept in sync with soil.wgsl), so the sums are the same in any order, on either
/// backend, and exact to 0.25 mN a cell.
pub const BELT_ROW_SCALE: f32 = 4096.0;
/// Force x, world [N].
pub const W_FX: usize = 0;
/// Force y [N].
pub const W_FY: usize = 1;
/// Force z [N].
pub const W_FZ: usize = 2;
/// Moment x about the footprint centre [N·m].
pub const W_MX: usize = 3;
/// Moment y [N·m].
pub const W_MY: usize = 4;
/// Moment z [N·m].
pub const W_MZ: usize = 5;
/// Vertical normal force on the front half [N].
pub const W_NORMAL_FRONT: usize = 6;
/// Vertical normal force on the rear half [N].
pub const W_NORMAL_REAR: usize = 7;
/// Shear force along the track axis, front half [N].
pub const W_THRUST_FRONT: usize = 8;
/// Shear force along the track axis, rear half [N].
pub const W_THRUST_REAR: usize = 9;
/// Loaded horizontal area [m²].
pub const W_AREA: usize = 10;
/// Cells in contact.
pub const W_CELLS: usize = 11;
/// Pressure force along the track axis [N].
pub const W_PRESSURE_ALONG: usize = 12;
/// Deepest compression sinkage [m]: the one max-reduced slot.
pub const W_MAX_ZC: usize = 13;
/// Cells pressed through the peat surface mat.
pub const W_BOGGED: usize = 14;
/// Σ p·area [N].
pub const W_PRESSURE_FORCE: usize = 15;
/// Loaded area on cells loaded in an earlier pass [m²].
pub const W_RUT_AREA: usize = 16;
/// Σ area·(ss − zf) over those [m³].
pub const W_RUT_DROP: usize = 17;
/// Σ area·z1s over those: the earlier passes' compression front [m³].
pub const W_RUT_Z1: usize = 18;
/// Passive earth pressure force along the track axis [N] (< 0: resists forward motion).
pub const W_PASSIVE: usize = 19;
/// Volume pushed below the compression front this step [m³].
pub const W_DISPLACED: usize = 20;
/// Area of the cells that receive this footprint's soil flow [m²].
pub const W_RING_AREA: usize = 21;
/// Σ over the cells of −∂(shear force along the track)/∂(slip velocity along it) within
/// the step [N·s/m] (the vehicle's implicit step, the motors).
pub const W_SHEAR_DFDV_ALONG: usize = 22;
/// The same across the track [N·s/m].
pub const W_SHEAR_DFDV_ACROSS: usize = 23;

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
    /// Loaded area on cells loaded in an earlier pass [m²].
    pub rut_area: f32,
    /// Σ area·(ss − zf) over those [m³].
    pub rut_drop: f32,
    /// Σ area·z1s over those [m³].
    pub rut_z1: f32,
    /// Passive earth pressure force along the track axis [N] (< 0: resists forward motion).
    pub passive_along: f32,
    /// Volume pushed below the compression front this step [m³].
    pub displaced: f32,
    /// Area of the cells receiving this footprint's soil flow [m²].
    pub ring_area: f32,
    /// How fast the shear force along the track falls as the slip velocity along it grows,
    /// within one step [N·s/m]: Σ area·∂τ/∂v over the cells, from each cell's shear state
    /// (its elastic branch, or the envelope's slope where it yields).
    pub dfdv_along: f32,
    /// The same across the track [N·s/m].
    pub dfdv_across: f32,
}

impl Wrench {
    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.force.is_finite()
            && self.moment.is_finite()
            && [
                self.normal_front,
                self.normal_rear,
                self.thrust_front,
                self.thrust_rear,
                self.area,
                self.cells,
                self.pressure_along,
                self.max_sinkage,
                self.bogged_cells,
                self.pressure_force,
                self.rut_area,
                self.rut_drop,
                self.rut_z1,
                self.passive_along,
                self.displaced,
                self.ring_area,
                self.dfdv_along,
                self.dfdv_across,
            ]
            .iter()
            .all(|v| v.is_finite())
    }

    /// Decode one footprint's reduced components.
    pub fn from_slots(s: &[f32]) -> Self {
        Wrench {
            force: Vec3::new(s[W_FX], s[W_FY], s[W_FZ]),
            moment: Vec3::new(s[W_MX], s[W_MY], s[W_MZ]),
            normal_front: s[W_NORMAL_FRONT],
            normal_rear: s[W_NORMAL_REAR],
            thrust_front: s[W_THRUST_FRONT],
            thrust_rear: s[W_THRUST_REAR],
            area: s[W_AREA],
            cells: s[W_CELLS],
            pressure_along: s[W_PRESSURE_ALONG],
            max_sinkage: s[W_MAX_ZC],
            bogged_cells: s[W_BOGGED],
            pressure_force: s[W_PRESSURE_FORCE],
            rut_area: s[W_RUT_AREA],
            rut_drop: s[W_RUT_DROP],
            rut_z1: s[W_RUT_Z1],
            passive_along: s[W_PASSIVE],
            displaced: s[W_DISPLACED],
            ring_area: s[W_RING_AREA],
            dfdv_along: s[W_SHEAR_DFDV_ALONG],
            dfdv_across: s[W_SHEAR_DFDV_ACROSS],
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
    /// Longitudinal motion resistance the grid exerts on the track [N] (> 0 resists forward
    /// motion): pressure on inclined faces plus passive earth pressure.
    pub fn r_grid(&self) -> f32 {
        -self.pressure_along - self.passive_along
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
