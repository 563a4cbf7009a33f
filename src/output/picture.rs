//! Pictures for reports: the rut map with its colour bar and scale bar, and line plots, all
//! drawn with plotters into a bitmap with an embedded font (DejaVu Sans; no system fonts).

use std::path::Path;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::write_atomic;
use crate::error::Error;
use crate::render::{rgb, viridis_lut, Field, RenderedMap};

const FONT: &str = "sans-serif";

fn draw_err(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |reason| Error::Draw {
        path: path.to_path_buf(),
        reason,
    }
}

/// Make the embedded font known to plotters (once per process).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Fails only on a malformed font, which the embedded DejaVu is not.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Encode an RGB buffer as PNG and write it atomically.
pub fn save_rgb(path: &Path, w: u32, h: u32, buf: Vec<u8>) -> Result<(), Error> {
    let img =
        image::RgbImage::from_raw(w, h, buf).ok_or_else(|| draw_err(path)("buffer size".into()))?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| draw_err(path)(e.to_string()))?;
    write_atomic(path, &bytes)
}

/// Right margin holding the colour bar and its labels [px].
pub const BAR_MARGIN: u32 = 150;
/// Bottom margin holding the scale bar [px].
pub const SCALE_MARGIN: u32 = 44;
/// x offset of the colour bar's left edge from the map's right edge [px].
pub const BAR_X: u32 = 16;
/// Colour bar width [px].
pub const BAR_W: u32 = 22;
/// Top margin [px].
pub const TOP: u32 = 28;

/// A "nice" length (1, 2 or 5 × 10^k) close to `x`.
fn nice(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

/// Compose the map with a colour bar (labelled values) and a scale bar, and write a PNG.
/// The map occupies pixels [0, w) × [TOP, TOP + h) of the picture.
pub fn write_map_png(
    path: &Path,
    map: &RenderedMap,
    field: Field,
    metres_per_px: f64,
) -> Result<(), Error> {
    write_picture_png(path, map, field, Some(metres_per_px), None)
}

/// [`write_map_png`] for the oblique view: no scale bar (a perspective has none), the
/// `caption` (camera, exaggeration) above the picture.
pub fn write_view_png(
    path: &Path,
    view: &crate::view::ViewImage,
    field: Field,
    caption: &str,
) -> Result<(), Error> {
    let map = RenderedMap {
        width: view.width,
        height: view.height,
        pixels: view
            .rgba
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect(),
        vmin: view.vmin,
        vmax: view.vmax,
        berm_max: view.berm_max,
    };
    write_picture_png(path, &map, field, None, Some(caption))
}

fn write_picture_png(
    path: &Path,
    map: &RenderedMap,
    field: Field,
    scale_bar: Option<f64>,
    caption: Option<&str>,
) -> Result<(), Error> {
    register_font();
    let (mw, mh) = (map.width, map.height);
    let (w, h) = (mw + BAR_MARGIN, mh + TOP + SCALE_MARGIN);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    for y in 0..mh {
        for x in 0..mw {
            let [r, g, b] = rgb(map.pixels[(y * mw + x) as usize]);
            let i = (((y + TOP) * w + x) * 3) as usize;
            buf[i..i + 3].copy_from_slice(&[r, g, b]);
        }
    }
    // Colour bar: the colormap bottom (vmin) to top (vmax), beside the map.
    let lut = viridis_lut();
    let bx = mw + BAR_X;
    for y in 0..mh {
        let t = 1.0 - y as f32 / (mh.max(2) - 1) as f32;
        let [r, g, b] = rgb(lut[(t * 255.0).round() as usize]);
        for x in bx..bx + BAR_W {
            let i = (((y + TOP) * w + x) * 3) as usize;
            buf[i..i + 3].copy_from_slice(&[r, g, b]);
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let err = draw_err(path);
        let font = |size: u32| (FONT, size).into_font().color(&BLACK);
        let (title, unit) = field.label();
        let scale = field.display_scale();
        let head = if unit.is_empty() {
            title.to_string()
        } else {
            format!("{title} [{unit}]")
        };
        root.draw(&Text::new(head, ((mw + 6) as i32, 6), font(14)))
            .map_err(|e| err(e.to_string()))?;
        for k in 0..=4 {
            let f = k as f64 / 4.0;
            let v = (map.vmin as f64 + f * (map.vmax - map.vmin) as f64) * scale;
            let y = TOP as i32 + ((1.0 - f) * (mh.max(2) - 1) as f64) as i32;
            let x = (bx + BAR_W) as i32;
            root.draw(&PathElement::new(vec![(x, y), (x + 5, y)], BLACK))
                .map_err(|e| err(e.to_string()))?;
            root.draw(&Text::new(fmt_value(v), (x + 8, y - 7), font(13)))
                .map_err(|e| err(e.to_string()))?;
        }
        if let Some(c) = caption {
            root.draw(&Text::new(c.to_string(), (10, 6), font(14)))
                .map_err(|e| err(e.to_string()))?;
        }
        let metres_per_px = scale_bar.unwrap_or(1.0);
        // Scale bar: a round length near a fifth of the map width.
        let len_m = nice(mw as f64 * metres_per_px / 5.0);
        let len_px = if scale_bar.is_some() {
            (len_m / metres_per_px).round() as i32
        } else {
            -90
        };
        let (x0, y0) = (10, (TOP + mh + 16) as i32);
        let bar = |pts: Vec<(i32, i32)>| PathElement::new(pts, BLACK.stroke_width(2));
        if scale_bar.is_some() {
            root.draw(&bar(vec![(x0, y0), (x0 + len_px, y0)]))
                .map_err(|e| err(e.to_string()))?;
            root.draw(&bar(vec![(x0, y0 - 5), (x0, y0 + 5)]))
                .map_err(|e| err(e.to_string()))?;
            root.draw(&bar(vec![(x0 + len_px, y0 - 5), (x0 + len_px, y0 + 5)]))
                .map_err(|e| err(e.to_string()))?;
            root.draw(&Text::new(
                if len_m >= 1.0 {
                    format!("{len_m:.0} m")
                } else {
                    format!("{} m", format!("{len_m:.3}").trim_end_matches('0'))
                },
                (x0 + len_px + 8, y0 - 8),
                font(13),
            ))
            .map_err(|e| err(e.to_string()))?;
        }
        if map.berm_max > 0.0 {
            // Berms are drawn in their own hue (render.wgsl `berm_rgb`): say so and how tall.
            let [r, g, b] = crate::render::BERM_RGB.map(|v| v as u8);
            let x = (x0 + len_px + 90).max(w as i32 / 3);
            root.draw(&Rectangle::new(
                [(x, y0 - 7), (x + 22, y0 + 7)],
                RGBColor(r, g, b).filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
            root.draw(&Text::new(
                format!(
                    "berm: soil above the original surface, up to {} m",
                    fmt_value(map.berm_max as f64)
                ),
                (x + 28, y0 - 8),
                font(13),
            ))
            .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    save_rgb(path, w, h, buf)
}

/// One panel of a line plot: a title, axis labels and named series of (x, y) points.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// (name, points).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// An x interval shaded grey with its label (the settle phase before t = 0).
    pub shade: Option<(f64, f64, String)>,
}

fn bounds(points: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in points.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + hi.abs()) {
        return (
            lo - 0.5 * (1.0 + lo.abs()) * 1e-3 - 1e-9,
            hi + 0.5 * (1.0 + hi.abs()) * 1e-3 + 1e-9,
        );
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Width of the legend column at the right of every panel [px].
pub const LEGEND_W: u32 = 300;
const LEGEND_ROW: i32 = 20;

/// Where one panel was drawn: its plotting rectangle (inside the axes) and its legend
/// box, as [x0, y0, x1, y1] pixels (x1, y1 exclusive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelRects {
    /// The plotting area (where the curves are).
    pub plot: [i32; 4],
    /// The legend box (empty width when the panel has no series).
    pub legend: [i32; 4],
}

/// Draw `panels` stacked vertically into a `w × h` RGB buffer: each panel's legend in a
/// column to the right of its axes, never over the curves; a panel's `shade` as a grey
/// band. Returns the pixels and where each panel's plot and legend went.
pub fn draw_plot(w: u32, h: u32, panels: &[Panel]) -> Result<(Vec<u8>, Vec<PanelRects>), Error> {
    register_font();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let mut rects = Vec::new();
    {
        let err = |reason: String| Error::Draw {
            path: "(plot)".into(),
            reason,
        };
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, p) in areas.iter().zip(panels) {
            let (chart_area, legend_area) = area.split_horizontally(w.saturating_sub(LEGEND_W));
            let (x0, x1) = bounds(p.series.iter().flat_map(|(_, s)| s.iter().map(|q| q.0)));
            let (y0, y1) = bounds(p.series.iter().flat_map(|(_, s)| s.iter().map(|q| q.1)));
            let mut chart = ChartBuilder::on(&chart_area)
                .caption(&p.title, (FONT, 18))
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(78)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            if let Some((a, b, label)) = &p.shade {
                let (a, b) = (a.max(x0), b.min(x1));
                if b > a {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(a, y0), (b, y1)],
                            RGBColor(120, 120, 120).mix(0.18).filled(),
                        )))
                        .map_err(|e| err(e.to_string()))?;
                    let top = y1 - 0.04 * (y1 - y0);
                    chart
                        .draw_series(std::iter::once(Text::new(
                            label.clone(),
                            (a + 0.01 * (x1 - x0), top),
                            (FONT, 13).into_font().color(&RGBColor(80, 80, 80)),
                        )))
                        .map_err(|e| err(e.to_string()))?;
                }
            }
            for (k, (_, pts)) in p.series.iter().enumerate() {
                let color = Palette99::pick(k).to_rgba();
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().copied().filter(|q| q.1.is_finite()),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(e.to_string()))?;
            }
            let (px, py) = chart.plotting_area().get_pixel_range();
            // The legend: one row per series, in the column right of the axes.
            let (lx, ly) = legend_area.get_pixel_range();
            let n = p.series.len() as i32;
            let legend = if n == 0 {
                [lx.start, ly.start, lx.start, ly.start]
            } else {
                let top = py.start;
                let bottom = (top + 8 + n * LEGEND_ROW).min(ly.end - 1);
                [lx.start + 4, top, lx.end - 6, bottom]
            };
            if n > 0 {
                root.draw(&Rectangle::new(
                    [(legend[0], legend[1]), (legend[2] - 1, legend[3] - 1)],
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
                for (k, (name, _)) in p.series.iter().enumerate() {
                    let y = legend[1] + 4 + k as i32 * LEGEND_ROW + LEGEND_ROW / 2;
                    if y + LEGEND_ROW / 2 > legend[3] {
                        break;
                    }
                    let color = Palette99::pick(k).to_rgba();
                    root.draw(&PathElement::new(
                        vec![(legend[0] + 8, y), (legend[0] + 30, y)],
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(e.to_string()))?;
                    root.draw(&Text::new(
                        name.clone(),
                        (legend[0] + 36, y - 7),
                        (FONT, 13).into_font(),
                    ))
                    .map_err(|e| err(e.to_string()))?;
                }
            }
            rects.push(PanelRects {
                plot: [px.start, py.start, px.end, py.end],
                legend,
            });
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok((buf, rects))
}

/// Stack `panels` vertically into a `w × h` PNG (see [`draw_plot`]).
pub fn write_plot_png(path: &Path, w: u32, h: u32, panels: &[Panel]) -> Result<(), Error> {
    let (buf, _) = draw_plot(w, h, panels).map_err(|e| match e {
        Error::Draw { reason, .. } => Error::Draw {
            path: path.to_path_buf(),
            reason,
        },
        other => other,
    })?;
    save_rgb(path, w, h, buf)
}
