//! Exports for the tools people look at terrain with: the grid as VTK image data (`.vti`,
//! every per-cell field, for ParaView), the deformed surface as a PLY mesh coloured by rut
//! depth (for Blender, MeshLab), and the vehicle's path as VTK poly data (`.vtp`).
//! Layout (docs/guide.md, "Exports"): the `.vti`'s cells are the grid's cells (value [iy, ix]
//! covers x0 + ix·h … x0 + (ix + 1)·h); the mesh's vertices sit at cell centres.

use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;

use super::export::field_rows;
use super::write_atomic;
use crate::error::Error;
use crate::grid::{Cell, GridSpec, PASS_MASK};
use crate::soil::SoilGpu;

/// Which export `--export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportKind {
    /// `surface`/`depth` as `.npy` float32 and 16-bit PNG with a JSON sidecar.
    Npy,
    /// `grid.vti` (every per-cell field) and `path.vtp` (the vehicle's path), for ParaView.
    Vtk,
    /// `surface.ply`: the deformed surface, vertices at cell centres, coloured by depth.
    Ply,
}

/// The per-cell fields of `grid.vti`: name, unit, value.
type CellField = (&'static str, fn(&SoilGpu, &Cell) -> f32);

const VTI_FIELDS: [CellField; 8] = [
    ("surface_m", |_, c| c.surf),
    ("depth_m", |_, c| c.depth()),
    ("berm_m", |_, c| (-c.depth()).max(0.0)),
    ("pressure_pa", |_, c| c.p),
    ("shear_pa", |s, c| crate::cpu::soil::cell_shear_stress(s, c)),
    ("passes", |_, c| (c.flags & PASS_MASK) as f32),
    ("shear_displacement_m", |_, c| c.j),
    ("slip_sinkage_m", |_, c| c.ss),
];

/// Memory `grid.vti` needs for grid `g` [bytes]: the fields, raw and in base64.
pub fn vti_bytes(g: &GridSpec) -> f64 {
    g.nx as f64 * g.ny as f64 * VTI_FIELDS.len() as f64 * 4.0 * (1.0 + 4.0 / 3.0)
}

/// Memory `surface.ply` needs for grid `g` [bytes]: 15 B a vertex, 13 B a triangle.
pub fn ply_bytes(g: &GridSpec) -> f64 {
    g.nx as f64 * g.ny as f64 * (15.0 + 2.0 * 13.0)
}

/// A little-endian float32 array as a VTK XML "binary" DataArray body: base64 of a UInt32
/// byte count followed by the bytes.
fn vtk_binary(values: &[f32]) -> String {
    let mut raw = Vec::with_capacity(4 + values.len() * 4);
    raw.extend_from_slice(&((values.len() * 4) as u32).to_le_bytes());
    for v in values {
        raw.extend_from_slice(&v.to_le_bytes());
    }
    base64::engine::general_purpose::STANDARD.encode(raw)
}

/// Write `grid.vti`: VTK ImageData whose cells are the grid's cells (origin at the grid's
/// corner, spacing h, one layer), with every field of `VTI_FIELDS` as cell data.
pub fn write_vti(dir: &Path, spec: &GridSpec, soil: &SoilGpu, cells: &[Cell]) -> Result<(), Error> {
    let (nx, ny, h) = (spec.nx, spec.ny, spec.cell_m);
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        x,
        r#"<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt32">"#
    );
    let _ = writeln!(
        x,
        r#"  <ImageData WholeExtent="0 {nx} 0 {ny} 0 0" Origin="{} {} 0" Spacing="{h} {h} {h}">"#,
        spec.x0, spec.y0
    );
    let _ = writeln!(x, r#"    <Piece Extent="0 {nx} 0 {ny} 0 0">"#);
    let _ = writeln!(x, r#"      <CellData Scalars="depth_m">"#);
    for (name, f) in VTI_FIELDS {
        let values = field_rows(spec, cells, |c| f(soil, c));
        let _ = writeln!(
            x,
            r#"        <DataArray type="Float32" Name="{name}" format="binary">{}</DataArray>"#,
            vtk_binary(&values)
        );
    }
    let _ = writeln!(x, "      </CellData>");
    let _ = writeln!(x, "    </Piece>");
    let _ = writeln!(x, "  </ImageData>");
    let _ = writeln!(x, "</VTKFile>");
    write_atomic(&dir.join("grid.vti"), x.as_bytes())
}

/// Write `path.vtp`: the CG's path through `points` (x, y, z [m]) as one polyline, with
/// each of `data` (name, one value per point) as point data; the first is the default
/// scalar.
pub fn write_path_vtp(
    dir: &Path,
    points: &[[f64; 3]],
    data: &[(&str, Vec<f64>)],
) -> Result<(), Error> {
    write_lines_vtp(&dir.join("path.vtp"), &[points.to_vec()], data, "t_s")
}

/// Write a VTK PolyData file at `path`: one polyline per entry of `lines` (x, y, z [m]),
/// with per-point `data` over all lines' points in order (`first`: the default scalar's
/// name when there is no data).
pub fn write_lines_vtp(
    path: &Path,
    lines: &[Vec<[f64; 3]>],
    data: &[(&str, Vec<f64>)],
    first: &str,
) -> Result<(), Error> {
    write_polydata_vtp(path, &[], lines, data, first)
}

/// [`write_lines_vtp`] with a vertex at each of `verts` too: the points are the vertices
/// first, then the lines' points, and `data` runs over them in that order.
pub fn write_polydata_vtp(
    path: &Path,
    verts: &[[f64; 3]],
    lines: &[Vec<[f64; 3]>],
    data: &[(&str, Vec<f64>)],
    first: &str,
) -> Result<(), Error> {
    let nv = verts.len();
    let n: usize = nv + lines.iter().map(Vec::len).sum::<usize>();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        x,
        r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">"#
    );
    let _ = writeln!(x, "  <PolyData>");
    let _ = writeln!(
        x,
        r#"    <Piece NumberOfPoints="{n}" NumberOfVerts="{nv}" NumberOfLines="{}" NumberOfStrips="0" NumberOfPolys="0">"#,
        lines.len()
    );
    let _ = writeln!(
        x,
        r#"      <PointData Scalars="{}">"#,
        data.first().map_or(first, |d| d.0)
    );
    for (name, values) in data {
        let vs: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
        let _ = writeln!(
            x,
            r#"        <DataArray type="Float64" Name="{name}" format="ascii">{}</DataArray>"#,
            vs.join(" ")
        );
    }
    let _ = writeln!(x, "      </PointData>");
    let _ = writeln!(x, "      <Points>");
    let ps: Vec<String> = verts
        .iter()
        .chain(lines.iter().flatten())
        .map(|p| format!("{} {} {}", p[0], p[1], p[2]))
        .collect();
    let _ = writeln!(
        x,
        r#"        <DataArray type="Float64" NumberOfComponents="3" format="ascii">{}</DataArray>"#,
        ps.join(" ")
    );
    let _ = writeln!(x, "      </Points>");
    if nv > 0 {
        let ids: Vec<String> = (0..nv).map(|i| i.to_string()).collect();
        let offsets: Vec<String> = (1..=nv).map(|i| i.to_string()).collect();
        let _ = writeln!(x, "      <Verts>");
        let _ = writeln!(
            x,
            r#"        <DataArray type="Int64" Name="connectivity" format="ascii">{}</DataArray>"#,
            ids.join(" ")
        );
        let _ = writeln!(
            x,
            r#"        <DataArray type="Int64" Name="offsets" format="ascii">{}</DataArray>"#,
            offsets.join(" ")
        );
        let _ = writeln!(x, "      </Verts>");
    }
    let _ = writeln!(x, "      <Lines>");
    let ids: Vec<String> = (nv..n).map(|i| i.to_string()).collect();
    let _ = writeln!(
        x,
        r#"        <DataArray type="Int64" Name="connectivity" format="ascii">{}</DataArray>"#,
        ids.join(" ")
    );
    let offsets: Vec<String> = lines
        .iter()
        .scan(0usize, |at, l| {
            *at += l.len();
            Some(at.to_string())
        })
        .collect();
    let _ = writeln!(
        x,
        r#"        <DataArray type="Int64" Name="offsets" format="ascii">{}</DataArray>"#,
        offsets.join(" ")
    );
    let _ = writeln!(x, "      </Lines>");
    let _ = writeln!(x, "    </Piece>");
    let _ = writeln!(x, "  </PolyData>");
    let _ = writeln!(x, "</VTKFile>");
    write_atomic(path, x.as_bytes())
}

/// Write `surface.ply` (binary little-endian): a vertex at each cell centre at the cell's
/// surface height, coloured by rut depth (viridis from 0 to the deepest rut; berms take
/// the 0 colour) and carrying the depth itself as the vertex property `depth` [m], two
/// triangles between each four neighbouring centres.
pub fn write_ply(dir: &Path, spec: &GridSpec, cells: &[Cell]) -> Result<(), Error> {
    let (nx, ny) = (spec.nx as usize, spec.ny as usize);
    let surf = field_rows(spec, cells, |c| c.surf);
    let depth = field_rows(spec, cells, |c| c.depth());
    let deepest = depth.iter().copied().fold(0.0f32, f32::max);
    let lut = crate::render::viridis_lut();
    let faces = if nx > 1 && ny > 1 {
        2 * (nx - 1) * (ny - 1)
    } else {
        0
    };
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment rutgrid surface: vertices at cell centres, colour = rut depth 0 … {deepest} m (viridis), depth = rut depth [m] (below the original surface > 0)\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty float depth\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n",
        nx * ny
    );
    let mut b = Vec::with_capacity(header.len() + nx * ny * 19 + faces * 13);
    b.extend_from_slice(header.as_bytes());
    let h = spec.cell_m as f64;
    for iy in 0..ny {
        for ix in 0..nx {
            let k = iy * nx + ix;
            let x = spec.x0 as f64 + (ix as f64 + 0.5) * h;
            let y = spec.y0 as f64 + (iy as f64 + 0.5) * h;
            for v in [x as f32, y as f32, surf[k]] {
                b.extend_from_slice(&v.to_le_bytes());
            }
            let u = if deepest > 0.0 {
                (depth[k].max(0.0) / deepest).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let rgb = crate::render::rgb(lut[(u * 255.0).round() as usize]);
            b.extend_from_slice(&rgb);
            b.extend_from_slice(&depth[k].to_le_bytes());
        }
    }
    for iy in 0..ny.saturating_sub(1) {
        for ix in 0..nx.saturating_sub(1) {
            let a = (iy * nx + ix) as i32;
            let (r, u, ur) = (a + 1, a + nx as i32, a + nx as i32 + 1);
            for tri in [[a, r, ur], [a, ur, u]] {
                b.push(3);
                for i in tri {
                    b.extend_from_slice(&i.to_le_bytes());
                }
            }
        }
    }
    write_atomic(&dir.join("surface.ply"), &b)
}
