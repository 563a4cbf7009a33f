//! Rut maps: which field, at what size, with which colour range (a [`MapRequest`], parsed
//! from the CLI's `--map/--size/--range/--region`), the render kernels' uniforms, and the
//! viridis lookup table both the GPU kernel and its CPU twin use. The picture around the
//! map is drawn in [`crate::output::picture`].

use bytemuck::{Pod, Zeroable};

use crate::face::{self, Face};
use crate::grid::GridSpec;

/// Largest side of a rendered map [px].
pub const MAX_MAP_SIDE: u32 = 16384;
/// Most pixels in one rendered map: the render kernel's output (8 bytes a pixel on the
/// device) must stay under the 2 GiB a wgpu buffer may hold.
pub const MAX_MAP_PIXELS: u64 = 1 << 27;
/// Default size cap for a one-pixel-per-cell map [px per side].
pub const DEFAULT_MAP_SIDE: u32 = 4096;

/// Field codes of the render kernels (kept in sync with `FIELD_*` in soil.wgsl).
/// Rut depth below the original surface.
pub const FIELD_DEPTH: u32 = 0;
/// Last committed normal pressure.
pub const FIELD_PRESSURE: u32 = 1;
/// Last committed shear stress.
pub const FIELD_SHEAR: u32 = 2;
/// Pass count.
pub const FIELD_PASSES: u32 = 3;
/// Slip sinkage.
pub const FIELD_SLIP_SINKAGE: u32 = 4;
/// The cell's soil id.
pub const FIELD_SOIL: u32 = 5;

/// Uniforms of `shaders/render.wgsl` (64 bytes). Kept in sync with `struct RenderParams` there.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RenderParams {
    /// Cells of the rendered region along x.
    pub nx: u32,
    /// Cells of the rendered region along y.
    pub ny: u32,
    /// Tiles of the whole grid along x.
    pub ntx: u32,
    /// [`Field`] as u32.
    pub field: u32,
    /// Image width [px].
    pub out_w: u32,
    /// Image height [px].
    pub out_h: u32,
    /// First cell of the region along x.
    pub ix0: u32,
    /// First cell of the region along y.
    pub iy0: u32,
    /// Cell spacing [m].
    pub cell_m: f32,
    /// Cells per pixel along x.
    pub px_x: f32,
    /// Cells per pixel along y.
    pub px_y: f32,
    /// Field value at the colormap's low end.
    pub vmin: f32,
    /// Field value at the high end; ≤ vmin: the field's maximum.
    pub vmax: f32,
    /// Vertical exaggeration of the relief for hill-shading.
    pub exag: f32,
    /// Hill-shading strength, 0 (flat colours) to 1.
    pub shade: f32,
    /// Padding.
    pub pad2: f32,
}

/// What a rut map shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Field {
    /// Rut depth below the original surface [m].
    #[default]
    Depth,
    /// Last committed normal pressure [Pa].
    Pressure,
    /// Last committed shear stress [Pa].
    Shear,
    /// Number of passes.
    Passes,
    /// Slip sinkage [m].
    SlipSinkage,
    /// The soil each cell has (its index in the scene's soils).
    Soil,
}

impl std::str::FromStr for Field {
    type Err = String;
    /// `depth`, `pressure`, `shear`, `passes`, `slip-sinkage` or `soil` (as `--map` takes them;
    /// `slip_sinkage` too, as Python spells it).
    fn from_str(s: &str) -> Result<Self, String> {
        use clap::ValueEnum;
        <Self as ValueEnum>::from_str(&s.replace('_', "-"), false).map_err(|_| {
            let names: Vec<String> = Self::value_variants()
                .iter()
                .filter_map(|v| v.to_possible_value())
                .map(|p| p.get_name().replace('-', "_"))
                .collect();
            format!("map {s:?}: allowed {}", names.join(", "))
        })
    }
}

impl Field {
    /// Kernel code.
    pub fn code(self) -> u32 {
        match self {
            Field::Depth => FIELD_DEPTH,
            Field::Pressure => FIELD_PRESSURE,
            Field::Shear => FIELD_SHEAR,
            Field::Passes => FIELD_PASSES,
            Field::SlipSinkage => FIELD_SLIP_SINKAGE,
            Field::Soil => FIELD_SOIL,
        }
    }
    /// Title and unit for the colour bar.
    pub fn label(self) -> (&'static str, &'static str) {
        match self {
            Field::Depth => ("rut depth", "m"),
            Field::Pressure => ("pressure", "kPa"),
            Field::Shear => ("shear stress", "kPa"),
            Field::Passes => ("passes", ""),
            Field::SlipSinkage => ("slip sinkage", "m"),
            Field::Soil => ("soil", ""),
        }
    }
    /// Factor from the field's SI value to the unit shown.
    pub fn display_scale(self) -> f64 {
        match self {
            Field::Pressure | Field::Shear => 1e-3,
            _ => 1.0,
        }
    }
}

/// The viridis colormap as a polynomial fit (6th order per channel, within ~2/255 of
/// matplotlib's table), evaluated in f64 and rounded once: 256 packed RGB entries.
pub fn viridis_lut() -> Vec<u32> {
    const C: [[f64; 3]; 7] = [
        [
            0.277_727_327_223_417_7,
            0.005_407_344_544_966_578,
            0.334_099_805_335_306_1,
        ],
        [
            0.105_093_043_108_577_4,
            1.404_613_529_898_575,
            1.384_590_162_594_685,
        ],
        [
            -0.330_861_828_725_556_3,
            0.214_847_559_468_213,
            0.095_095_163_028_236_59,
        ],
        [
            -4.634_230_498_983_486,
            -5.799_100_973_351_585,
            -19.332_440_956_279_87,
        ],
        [
            6.228_269_936_347_081,
            14.179_933_366_805_09,
            56.690_552_600_681_05,
        ],
        [
            4.776_384_997_670_288,
            -13.745_145_377_746_01,
            -65.353_032_633_372_34,
        ],
        [
            -5.435_455_855_934_631,
            4.645_852_612_178_535,
            26.312_435_249_583_2,
        ],
    ];
    (0..256)
        .map(|i| {
            let t = i as f64 / 255.0;
            let mut rgb = [0u32; 3];
            for (ch, out) in rgb.iter_mut().enumerate() {
                let mut v = C[6][ch];
                for k in (0..6).rev() {
                    v = C[k][ch] + t * v;
                }
                *out = (v.clamp(0.0, 1.0) * 255.0).round() as u32;
            }
            rgb[0] | rgb[1] << 8 | rgb[2] << 16
        })
        .collect()
}

/// Unpack a LUT or image entry to RGB bytes.
pub fn rgb(v: u32) -> [u8; 3] {
    [(v & 255) as u8, (v >> 8 & 255) as u8, (v >> 16 & 255) as u8]
}

/// Berm colour of the maps and the view's legend, RGB 0…255 (kept in sync with `BERM_RGB`
/// in render.wgsl).
pub const BERM_RGB: [f32; 3] = [214.0, 122.0, 38.0];

/// How to render one map.
#[derive(Clone, Copy, Debug)]
pub struct MapRequest {
    /// Field.
    pub field: Field,
    /// Image size [px]; `None`: one pixel per cell, scaled down to fit 4096 × 4096.
    pub size: Option<(u32, u32)>,
    /// Colour range; `None`: 0 to the field's maximum.
    pub range: Option<(f32, f32)>,
    /// Vertical exaggeration for the hill-shading (default 1: true relief).
    pub exaggeration: f32,
    /// Hill-shading strength 0…1 (default 0.6).
    pub shade: f32,
    /// World rectangle [x0, x1, y0, y1] to render [m]; `None`: the whole grid.
    pub region: Option<[f32; 4]>,
    /// Write the map's pixels only, without axes, colour bar or scale bar (a texture).
    pub bare: bool,
}

impl Default for MapRequest {
    fn default() -> Self {
        MapRequest {
            field: Field::Depth,
            size: None,
            range: None,
            exaggeration: 1.0,
            shade: 0.6,
            region: None,
            bare: false,
        }
    }
}

/// A map option that cannot be used, in the caller's words ([`crate::face`]): the CLI's
/// `--size 0x0: …` or Python's `size=(0, 0): …`.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct MapArgError(pub String);

/// The map options, with the words each face spells them in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapOption {
    /// The image size: `--size WxH`, `size=(w, h)` [px].
    Size,
    /// The colour range: `--range LO:HI`, `range=(lo, hi)` [the field's SI unit].
    Range,
    /// The world rectangle: `--region X0:X1:Y0:Y1`, `region=(x0, x1, y0, y1)` [m].
    Region,
}

impl MapOption {
    /// The option with the values given, as `face` writes it: `--size 0x0`, `size=(0, 0)`.
    pub fn given(self, face: Face, values: &[String]) -> String {
        let (flag, sep) = match self {
            MapOption::Size => ("size", "x"),
            MapOption::Range => ("range", ":"),
            MapOption::Region => ("region", ":"),
        };
        face::pick_for(
            face,
            format!("--{flag} {}", values.join(sep)),
            format!("{flag}=({})", values.join(", ")),
        )
    }

    /// What the option allows, as `face` writes it.
    pub fn expected(self, face: Face) -> &'static str {
        match self {
            MapOption::Size => face::pick_for(
                face,
                "expected WIDTHxHEIGHT, each 1…16384 and at most 134 217 728 pixels in all (e.g. 2000x400)",
                "expected (width, height) in pixels, each 1…16384 and at most 134 217 728 pixels in all (e.g. (2000, 400))",
            ),
            MapOption::Range => face::pick_for(
                face,
                "expected LO:HI with HI > LO (e.g. 0:0.3)",
                "expected (lo, hi), finite, with hi > lo (e.g. (0, 0.3))",
            ),
            MapOption::Region => face::pick_for(
                face,
                "expected X0:X1:Y0:Y1 in metres, finite, with X1 > X0 and Y1 > Y0",
                "expected (x0, x1, y0, y1) in metres, finite, with x1 > x0 and y1 > y0",
            ),
        }
    }

    /// The refusal of `values` given for this option, in this process's words.
    fn refusal(self, values: &[String]) -> MapArgError {
        let f = face::get();
        MapArgError(format!("{}: {}", self.given(f, values), self.expected(f)))
    }
}

/// Each value's own text (`{}`), for [`MapOption::given`].
fn texts<T: std::fmt::Display>(v: &[T]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

/// Whether `(w, h)` is a map size the kernels draw: each side 1…[`MAX_MAP_SIDE`] and at
/// most [`MAX_MAP_PIXELS`] in all.
fn size_ok((w, h): (u32, u32)) -> bool {
    (1..=MAX_MAP_SIDE).contains(&w)
        && (1..=MAX_MAP_SIDE).contains(&h)
        && w as u64 * h as u64 <= MAX_MAP_PIXELS
}

/// Whether `(lo, hi)` is a colour range: finite, hi > lo.
fn range_ok((lo, hi): (f32, f32)) -> bool {
    lo.is_finite() && hi.is_finite() && hi > lo
}

impl MapRequest {
    /// This request with vertical exaggeration `e` (`--exaggeration`; `None` keeps it),
    /// allowed (0, 100].
    pub fn with_exaggeration(mut self, e: Option<f32>) -> Result<Self, MapArgError> {
        if let Some(e) = e {
            if !(e.is_finite() && e > 0.0 && e <= 100.0) {
                return Err(MapArgError(format!("--exaggeration {e}: allowed (0, 100]")));
            }
            self.exaggeration = e;
        }
        Ok(self)
    }

    /// A request from the CLI's map options: `size` "WxH", `range` "LO:HI" (SI units),
    /// `region` "X0:X1:Y0:Y1" (world metres). A refusal quotes the text given.
    pub fn from_args(
        field: Field,
        size: Option<&str>,
        range: Option<&str>,
        region: Option<&str>,
    ) -> Result<Self, MapArgError> {
        let bad = |o: MapOption, text: &str| {
            MapArgError(format!(
                "{}: {}",
                o.given(Face::Cli, &[text.to_string()]),
                o.expected(Face::Cli)
            ))
        };
        let size = size
            .map(|s| {
                s.split_once(['x', 'X'])
                    .and_then(|(w, h)| {
                        Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?))
                    })
                    .filter(|&wh| size_ok(wh))
                    .ok_or_else(|| bad(MapOption::Size, s))
            })
            .transpose()?;
        let range = range
            .map(|r| {
                r.split_once(':')
                    .and_then(|(a, b)| {
                        Some((a.trim().parse::<f32>().ok()?, b.trim().parse::<f32>().ok()?))
                    })
                    .filter(|&lh| range_ok(lh))
                    .ok_or_else(|| bad(MapOption::Range, r))
            })
            .transpose()?;
        let region = region
            .map(|r| {
                // Every field must parse: dropping the ones that do not turned "0:a:1:2:3"
                // into a valid four-field region.
                let v: Vec<f32> = r
                    .split(':')
                    .map(|x| x.trim().parse().unwrap_or(f32::NAN))
                    .collect();
                <[f32; 4]>::try_from(v)
                    .ok()
                    .filter(|&v| region_ok(v))
                    .ok_or_else(|| bad(MapOption::Region, r))
            })
            .transpose()?;
        Ok(MapRequest {
            field,
            size,
            range,
            region,
            ..Default::default()
        })
    }

    /// A request from map options given as numbers (Python's `size=(w, h)`,
    /// `range=(lo, hi)`, `region=(x0, x1, y0, y1)`), checked as [`MapRequest::from_args`]
    /// checks text; a refusal is in this process's words ([`crate::face`]).
    pub fn from_values(
        field: Field,
        size: Option<(u32, u32)>,
        range: Option<(f32, f32)>,
        region: Option<[f32; 4]>,
    ) -> Result<Self, MapArgError> {
        if let Some((w, h)) = size.filter(|&wh| !size_ok(wh)) {
            return Err(MapOption::Size.refusal(&texts(&[w, h])));
        }
        if let Some((lo, hi)) = range.filter(|&lh| !range_ok(lh)) {
            return Err(MapOption::Range.refusal(&texts(&[lo, hi])));
        }
        if let Some(r) = region.filter(|&r| !region_ok(r)) {
            return Err(MapOption::Region.refusal(&texts(&r)));
        }
        Ok(MapRequest {
            field,
            size,
            range,
            region,
            ..Default::default()
        })
    }

    /// Whether the request can be drawn from grid `g`: its region must be a region (see
    /// [`region_ok`]; every caller, the CLI's flags and Python's tuples alike, passes here)
    /// and overlap the terrain.
    pub fn check_on(&self, g: &GridSpec) -> Result<(), crate::error::Error> {
        if let Some(r @ [x0, x1, y0, y1]) = self.region {
            if !region_ok(r) {
                return Err(crate::error::Error::Argument(
                    MapOption::Region.refusal(&texts(&r)).0,
                ));
            }
            let (gx1, gy1) = (g.x0 + g.nx as f32 * g.cell_m, g.y0 + g.ny as f32 * g.cell_m);
            if x1 <= g.x0 || x0 >= gx1 || y1 <= g.y0 || y0 >= gy1 {
                let [ex0, ex1, ey0, ey1] = g.extent_shown();
                return Err(crate::error::Error::Argument(format!(
                    "{} lies outside the terrain; allowed a region overlapping x ∈ [{ex0}, {ex1}], y ∈ [{ey0}, {ey1}] m",
                    MapOption::Region.given(face::get(), &texts(&r))
                )));
            }
        }
        Ok(())
    }

    /// The region in cells: (ix0, iy0, nx, ny), clipped to the grid. Half-open: the cells
    /// whose centres lie in [x0, x1) × [y0, y1), so 10 m at 4 cm is 250 columns; a region
    /// narrower than a cell holds the one cell its lower corner lies in.
    pub fn cell_region(&self, g: &GridSpec) -> (u32, u32, u32, u32) {
        let Some([x0, x1, y0, y1]) = self.region else {
            return (0, 0, g.nx, g.ny);
        };
        let h = crate::decimal::decimal(g.cell_m);
        // First cell whose centre is at or past v (in decimal metres, so 10 m / 0.04 m
        // lands on 250, not 249.99998).
        let first = |v: f32, o: f32, n: u32| -> u32 {
            let c = (crate::decimal::decimal(v) - crate::decimal::decimal(o)) / h - 0.5;
            (((c - 1e-9).ceil()).clamp(0.0, n as f64)) as u32
        };
        let span = |a: f32, b: f32, o: f32, n: u32| -> (u32, u32) {
            let (lo, hi) = (a.min(b), a.max(b));
            let (i0, i1) = (first(lo, o, n), first(hi, o, n));
            if i1 > i0 {
                (i0, i1 - i0)
            } else {
                let c = (((lo - o) / g.cell_m).floor().max(0.0) as u32).min(n - 1);
                (c, 1)
            }
        };
        let (ix0, nx) = span(x0, x1, g.x0, g.nx);
        let (iy0, ny) = span(y0, y1, g.y0, g.ny);
        (ix0, iy0, nx, ny)
    }

    /// Kernel uniforms for grid `g`.
    pub fn params(&self, g: &GridSpec) -> RenderParams {
        let (ix0, iy0, nx, ny) = self.cell_region(g);
        let (w, h) = self.size.unwrap_or_else(|| {
            let k = (nx.max(ny) as f32 / DEFAULT_MAP_SIDE as f32).max(1.0);
            (
                ((nx as f32 / k).round() as u32).max(1),
                ((ny as f32 / k).round() as u32).max(1),
            )
        });
        let (vmin, vmax) = self.range.unwrap_or((0.0, -1.0));
        RenderParams {
            nx,
            ny,
            ntx: g.ntx(),
            field: self.field.code(),
            out_w: w,
            out_h: h,
            ix0,
            iy0,
            cell_m: g.cell_m,
            px_x: nx as f32 / w as f32,
            px_y: ny as f32 / h as f32,
            vmin,
            vmax,
            exag: self.exaggeration,
            shade: self.shade,
            ..Default::default()
        }
    }
}

/// A rendered map: packed RGBA pixels, row 0 at the top (+y), and the colour range used.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderedMap {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// Packed RGBA8 (r in the low byte).
    pub pixels: Vec<u32>,
    /// Field value at the low end of the colormap.
    pub vmin: f32,
    /// Field value at the high end.
    pub vmax: f32,
    /// Tallest berm, soil above the original surface, drawn in the berm hue [m] (0: none).
    pub berm_max: f32,
    /// The field's largest value in the region, whatever the colour range (the animation
    /// grows its pinned range from it).
    pub field_max: f32,
}

/// Whether `[x0, x1, y0, y1]` [m] is a region: finite, with x1 > x0 and y1 > y0 (a
/// reversed one is refused, not swapped: it is a typo more often than a wish).
pub fn region_ok([x0, x1, y0, y1]: [f32; 4]) -> bool {
    [x0, x1, y0, y1].iter().all(|v| v.is_finite()) && x1 > x0 && y1 > y0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--region` takes exactly four numbers: a garbage field is refused, not dropped
    /// (issue 39, class 12), as are a missing or a fifth field and an empty region.
    #[test]
    fn a_region_is_four_numbers() {
        let ok = MapRequest::from_args(Field::Depth, None, None, Some("0:2:-1:1")).unwrap();
        assert_eq!(ok.region, Some([0.0, 2.0, -1.0, 1.0]));
        for bad in [
            "0:a:1:2:3",
            "0:1:2:3:4",
            "0:1:2",
            "0:x:1:2",
            "",
            "0:1:1:0",
            "0:nan:0:1",
        ] {
            let e = MapRequest::from_args(Field::Depth, None, None, Some(bad)).unwrap_err();
            assert!(e.to_string().contains("--region"), "{bad:?}: {e}");
        }
    }

    /// Options given as numbers pass the same checks as text; in this (the CLI's) face
    /// their refusals read as the flags would (Python's words are tested from Python).
    #[test]
    fn options_as_numbers_are_checked_as_text_is() {
        let ok = MapRequest::from_values(Field::Depth, Some((40, 10)), Some((0.0, 0.3)), None);
        assert_eq!(ok.unwrap().size, Some((40, 10)));
        let e = |r: Result<MapRequest, MapArgError>| r.unwrap_err().to_string();
        let size = e(MapRequest::from_values(
            Field::Depth,
            Some((0, 10)),
            None,
            None,
        ));
        assert!(
            size.starts_with("--size 0x10: expected WIDTHxHEIGHT"),
            "{size}"
        );
        let range = e(MapRequest::from_values(
            Field::Depth,
            None,
            Some((1.0, 0.5)),
            None,
        ));
        assert_eq!(
            range,
            "--range 1:0.5: expected LO:HI with HI > LO (e.g. 0:0.3)"
        );
        let region = [0.0, f32::NAN, 0.0, 1.0];
        let reg = e(MapRequest::from_values(
            Field::Depth,
            None,
            None,
            Some(region),
        ));
        assert!(
            reg.starts_with("--region 0:NaN:0:1: expected X0:X1:Y0:Y1"),
            "{reg}"
        );
    }
}
