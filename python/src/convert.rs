//! Rust values to Python ones and back: row tables, field arrays, map requests, extents.

use super::*;

pub(crate) fn columns<'py>(
    py: Python<'py>,
    header: &[String],
    rows: &[Vec<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (i, h) in header.iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[i]).collect();
        d.set_item(h, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// A field as `rutgrid.Field`: the 2-D array with its cell-centre coordinates.
pub(crate) fn array2<'py>(
    py: Python<'py>,
    name: &str,
    f: FieldArray,
) -> PyResult<Bound<'py, PyAny>> {
    let (rows, cols, [x0, y0], h) = (f.rows, f.cols, f.origin_m, f.cell_m);
    let a = PyArray1::from_vec(py, f.values).reshape([rows, cols])?;
    // Centres as exact decimals (x0 + i·h, in f64 from the decimal origin and spacing).
    let centres = |o: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| rutgrid::decimal::decimal_sum(o, i as i64, h))
            .collect()
    };
    let x = PyArray1::from_vec(py, centres(x0, cols));
    let y = PyArray1::from_vec(py, centres(y0, rows));
    py.import("rutgrid")?
        .getattr("Field")?
        .call1((a, x, y, h, name))
}

/// A region tuple as the library takes it: the library refuses one that is not finite or
/// is reversed (`MapRequest::check_on`, the CLI's path too), so Python is refused where the
/// CLI is (in its own words, `region=(…)`) and nothing is swapped.
pub(crate) fn to_region(r: Option<(f32, f32, f32, f32)>) -> Option<[f32; 4]> {
    r.map(|(a, b, c, d)| [a, b, c, d])
}

pub(crate) fn map_request(
    map: &str,
    size: Option<(u32, u32)>,
    range: Option<(f32, f32)>,
    region: Option<(f32, f32, f32, f32)>,
) -> PyResult<MapRequest> {
    let field: Field = map.parse().map_err(msg)?;
    MapRequest::from_values(field, size, range, to_region(region)).map_err(|e| msg(e.0))
}

pub(crate) fn extent(g: &rutgrid::grid::GridSpec) -> (f64, f64, f64, f64) {
    let d = rutgrid::output::decimal;
    let (x0, y0) = (d(g.x0), d(g.y0));
    let h = d(g.cell_m);
    (x0, x0 + g.nx as f64 * h, y0, y0 + g.ny as f64 * h)
}

/// Grid field `name` over `region` as a 2-D array (`Simulation.field`, `State.field`): the
/// name parsed, the region converted, the field read by `read`.
pub(crate) fn field_of<'py>(
    py: Python<'py>,
    name: &str,
    region: Option<(f32, f32, f32, f32)>,
    read: impl FnOnce(GridField, Option<[f32; 4]>) -> Result<FieldArray, rutgrid::Error>,
) -> PyResult<Bound<'py, PyAny>> {
    let f = GridField::parse(name).map_err(err)?;
    let a = read(f, to_region(region)).map_err(err)?;
    array2(py, name, a)
}
