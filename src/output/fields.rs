//! Grid fields as plain arrays (Python's `Simulation.field`, exports): one f32 per cell of
//! a region, row-major from the region's −y edge, the same quantities `--map` draws.

use crate::error::Error;
use crate::grid::{Cell, GridSpec, PASS_MASK};
use crate::output::decimal;
use crate::render::MapRequest;
use crate::sim::Simulation;
use crate::soil::SoilTable;
use crate::soil_grid::SoilGrid;

/// A per-cell quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridField {
    /// Rut depth below the original surface [m] (positive down, negative on a berm).
    Depth,
    /// Current surface height [m].
    Surface,
    /// Normal pressure of the last committed step [Pa].
    Pressure,
    /// Shear stress of the last committed step [Pa].
    Shear,
    /// Passes so far [-].
    Passes,
    /// Slip sinkage so far [m].
    SlipSinkage,
    /// The cell's soil: its index in the scene's soils (`[soil]` 0, `[[soils]]` 1, 2, …).
    Soil,
}

/// The names [`GridField::parse`] takes, in order.
pub const FIELD_NAMES: [&str; 7] = [
    "depth",
    "surface",
    "pressure",
    "shear",
    "passes",
    "slip_sinkage",
    "soil",
];

impl GridField {
    /// The field called `name` (one of [`FIELD_NAMES`]).
    pub fn parse(name: &str) -> Result<Self, Error> {
        Ok(match name {
            "depth" => GridField::Depth,
            "surface" => GridField::Surface,
            "pressure" => GridField::Pressure,
            "shear" => GridField::Shear,
            "passes" => GridField::Passes,
            "slip_sinkage" => GridField::SlipSinkage,
            "soil" => GridField::Soil,
            _ => {
                return Err(Error::Argument(format!(
                    "unknown field {name:?}; allowed: {}",
                    FIELD_NAMES.join(", ")
                )))
            }
        })
    }

    /// The unit of the field's values.
    pub fn unit(self) -> &'static str {
        match self {
            GridField::Pressure | GridField::Shear => "Pa",
            GridField::Passes | GridField::Soil => "1",
            _ => "m",
        }
    }

    /// The field's value at one cell (the quantities of `render.wgsl`'s `field_value`, and
    /// the surface height).
    pub fn value(self, soils: &SoilTable, c: &Cell) -> f32 {
        let id = crate::cpu::soil::soil_id(c);
        match self {
            GridField::Depth => c.depth(),
            GridField::Surface => c.surf,
            GridField::Pressure => c.p,
            GridField::Shear => crate::cpu::soil::cell_shear_stress(&soils[id as usize], c),
            GridField::Passes => (c.flags & PASS_MASK) as f32,
            GridField::SlipSinkage => c.ss,
            GridField::Soil => id as f32,
        }
    }
}

/// A field over a region of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldArray {
    /// Rows (cells along y).
    pub rows: usize,
    /// Columns (cells along x).
    pub cols: usize,
    /// World (x, y) of the centre of the first cell [m].
    pub origin_m: [f64; 2],
    /// Cell spacing [m].
    pub cell_m: f64,
    /// Values, row-major from the −y edge.
    pub values: Vec<f32>,
}

/// `field` over `region` ([x0, x1, y0, y1] m, as `--region`; `None`: the whole terrain),
/// reading back only the tiles the region touches.
pub fn field(
    sim: &mut Simulation,
    field: GridField,
    region: Option<[f32; 4]>,
) -> Result<FieldArray, Error> {
    let (g, soils) = (*sim.grid().spec(), *sim.grid().soils());
    field_of(&g, &soils, field, region, |ix0, iy0, nx, ny| {
        sim.window_cells(ix0, iy0, nx, ny)
    })
}

/// [`field`] on a bare grid (a loaded state's).
pub fn grid_field(
    grid: &mut SoilGrid,
    field: GridField,
    region: Option<[f32; 4]>,
) -> Result<FieldArray, Error> {
    let (g, soils) = (*grid.spec(), *grid.soils());
    field_of(&g, &soils, field, region, |ix0, iy0, nx, ny| {
        grid.window_cells(ix0, iy0, nx, ny)
    })
}

fn field_of(
    g: &GridSpec,
    soils: &SoilTable,
    field: GridField,
    region: Option<[f32; 4]>,
    read: impl FnOnce(u32, u32, u32, u32) -> Result<Vec<Cell>, Error>,
) -> Result<FieldArray, Error> {
    let req = MapRequest {
        region,
        ..Default::default()
    };
    req.check_on(g)?;
    let (ix0, iy0, nx, ny) = req.cell_region(g);
    crate::budget::check(
        &format!("the field over {nx} × {ny} cells (a region would read less)"),
        nx as f64 * ny as f64 * (std::mem::size_of::<Cell>() + 4) as f64,
    )?;
    let cells = read(ix0, iy0, nx, ny)?;
    let (x, y) = g.center(ix0, iy0);
    Ok(FieldArray {
        rows: ny as usize,
        cols: nx as usize,
        origin_m: [decimal(x), decimal(y)],
        cell_m: decimal(g.cell_m),
        values: cells.iter().map(|c| field.value(soils, c)).collect(),
    })
}
