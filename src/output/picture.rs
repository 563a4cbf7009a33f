//! Pictures for reports: the rut map with its colour bar and scale bar, drawn with plotters
//! into a bitmap with an embedded font (DejaVu Sans; no system fonts). The line plots are
//! in [`super::plot`].

use std::path::Path;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::write_atomic;
use crate::error::Error;
use crate::render::{rgb, viridis_lut, Field, RenderedMap};

pub(super) const FONT: &str = "sans-serif";

fn draw_err(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |reason| Error::Draw {
        path: path.to_path_buf(),
        reason,
    }
}

/// A drawing error from an in-memory picture, told about the file it was for.
pub(super) fn at(path: &Path) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::Draw { reason, .. } => Error::Draw {
            path: path.to_path_buf(),
            reason,
        },
        other => other,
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

/// Left margin holding the y axis of a map [px].
pub const LEFT_MARGIN: u32 = 64;
/// Margin under a map holding its x axis [px].
pub const AXIS_MARGIN: u32 = 40;

/// Compose the map with x/y axes in metres over `extent` ([x0, x1, y0, y1], the rendered
/// cells' outer edges), a colour bar (labelled values) and a scale bar, and write a PNG.
/// The map occupies pixels [LEFT_MARGIN, LEFT_MARGIN + w) × [TOP, TOP + h).
pub fn write_map_png(
    path: &Path,
    map: &RenderedMap,
    field: Field,
    metres_per_px: f64,
    extent: [f64; 4],
) -> Result<(), Error> {
    write_picture_png(path, map, field, Some((metres_per_px, extent)), None)
}

/// The map's pixels alone, as a PNG (`--bare`: a texture).
pub fn write_bare_png(path: &Path, map: &RenderedMap) -> Result<(), Error> {
    let buf = map.pixels.iter().flat_map(|p| rgb(*p)).collect::<Vec<u8>>();
    save_rgb(path, map.width, map.height, buf)
}

/// Round tick positions from `lo` to `hi` about `n` apart in count.
fn ticks(lo: f64, hi: f64, n: f64) -> Vec<f64> {
    let step = nice((hi - lo).abs().max(1e-9) / n);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// [`write_map_png`] for the oblique view: no scale bar (a perspective has none), the
/// `caption` (camera, exaggeration) above the picture; with `req.bare` the view's pixels
/// alone, as [`write_bare_png`] writes a map.
pub fn write_view_png(
    path: &Path,
    view: &crate::view::ViewImage,
    req: &crate::render::MapRequest,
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
        field_max: view.field_max,
    };
    if req.bare {
        return write_bare_png(path, &map);
    }
    write_picture_png(path, &map, req.field, None, Some(caption))
}

fn write_picture_png(
    path: &Path,
    map: &RenderedMap,
    field: Field,
    scale_bar: Option<(f64, [f64; 4])>,
    caption: Option<&str>,
) -> Result<(), Error> {
    let (w, h, buf) = compose_picture(map, field, scale_bar, caption).map_err(at(path))?;
    save_rgb(path, w, h, buf)
}

/// The berm key's words for berms up to `max_m`.
fn berm_key_text(max_m: f64) -> String {
    format!(
        "berm: soil above the original surface, up to {} m",
        fmt_value(max_m)
    )
}

/// The width [px] of the berm key drawn for `text`: its swatch, the gap, the words.
fn berm_key_width(text: &str) -> u32 {
    register_font();
    let words = (FONT, 13)
        .into_font()
        .box_size(text)
        .map_or(7 * text.len() as u32, |(w, _)| w);
    28 + words
}

/// Where the berm key may start at the earliest, right of the scale bar and its label, in
/// a picture of a `mw` px wide map (`axes`: a map seen from above, with its scale bar
/// `len_px` long; the oblique view has none).
fn berm_key_x0(axes: bool, len_px: i32) -> i32 {
    if axes {
        (LEFT_MARGIN + 10) as i32 + len_px + 90
    } else {
        10
    }
}

/// The size [px] of a composed picture of a `mw` × `mh` map: with axes in metres and a
/// scale bar (`axes`, a map seen from above), or without (the oblique view). At least as
/// wide as the berm key needs beside the scale bar, so a narrow map's key is never cut
/// (reserved whether or not the map has berms: an animation's frames share one size).
pub fn picture_size(mw: u32, mh: u32, axes: bool) -> (u32, u32) {
    let (lm, am) = if axes {
        (LEFT_MARGIN, AXIS_MARGIN)
    } else {
        (0, 0)
    };
    // The scale bar is a round length near a fifth of the map: at most 4/15 of it.
    let bar = (mw as f64 * 4.0 / 15.0).ceil() as i32 + 1;
    let key = berm_key_x0(axes, bar) as u32 + berm_key_width(&berm_key_text(88.888)) + 8;
    (
        (lm + mw + BAR_MARGIN).max(key),
        mh + TOP + am + SCALE_MARGIN,
    )
}

/// The map composed as `rut.png` is (axes in metres and the scale bar when `scale_bar`
/// gives metres per pixel and the extent, the colour bar, the berm key, the `caption`):
/// its width, height and RGB bytes. The animation composes each frame so.
pub fn compose_picture(
    map: &RenderedMap,
    field: Field,
    scale_bar: Option<(f64, [f64; 4])>,
    caption: Option<&str>,
) -> Result<(u32, u32, Vec<u8>), Error> {
    register_font();
    let path = Path::new("(picture)");
    let (mw, mh) = (map.width, map.height);
    // A map gets axes in metres (left and below); the oblique view has none.
    let (lm, am) = if scale_bar.is_some() {
        (LEFT_MARGIN, AXIS_MARGIN)
    } else {
        (0, 0)
    };
    let (w, h) = picture_size(mw, mh, scale_bar.is_some());
    let mut buf = vec![255u8; (w * h * 3) as usize];
    for y in 0..mh {
        for x in 0..mw {
            let [r, g, b] = rgb(map.pixels[(y * mw + x) as usize]);
            let i = (((y + TOP) * w + x + lm) * 3) as usize;
            buf[i..i + 3].copy_from_slice(&[r, g, b]);
        }
    }
    // Colour bar: the colormap bottom (vmin) to top (vmax), beside the map.
    let lut = viridis_lut();
    let bx = lm + mw + BAR_X;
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
        if let Some((_, [ex0, ex1, ey0, ey1])) = scale_bar {
            // Axes in metres: ticks at round values along the map's left and bottom edges.
            let (left, top, bottom) = (lm as i32, TOP as i32, (TOP + mh) as i32);
            let line = |pts: Vec<(i32, i32)>| PathElement::new(pts, BLACK.stroke_width(1));
            root.draw(&line(vec![
                (left - 1, top),
                (left - 1, bottom),
                (left + mw as i32, bottom),
            ]))
            .map_err(|e| err(e.to_string()))?;
            let span_x = ex1 - ex0;
            for v in ticks(ex0, ex1, (mw as f64 / 120.0).max(2.0)) {
                let px = left + ((v - ex0) / span_x * mw as f64).round() as i32;
                root.draw(&line(vec![(px, bottom), (px, bottom + 5)]))
                    .map_err(|e| err(e.to_string()))?;
                let t = tick_label(v, span_x);
                root.draw(&Text::new(
                    t.clone(),
                    (px - 4 * t.len() as i32, bottom + 8),
                    font(12),
                ))
                .map_err(|e| err(e.to_string()))?;
            }
            let span_y = ey1 - ey0;
            for v in ticks(ey0, ey1, (mh as f64 / 40.0).clamp(3.0, 8.0)) {
                let py = bottom - ((v - ey0) / span_y * mh as f64).round() as i32;
                root.draw(&line(vec![(left - 6, py), (left - 1, py)]))
                    .map_err(|e| err(e.to_string()))?;
                let t = tick_label(v, span_y);
                root.draw(&Text::new(
                    t.clone(),
                    (left - 10 - 7 * t.len() as i32, py - 7),
                    font(12),
                ))
                .map_err(|e| err(e.to_string()))?;
            }
            root.draw(&Text::new(
                "x [m]",
                (left + mw as i32 / 2 - 14, bottom + 22),
                font(13),
            ))
            .map_err(|e| err(e.to_string()))?;
            root.draw(&Text::new("y [m]", (4, 6), font(13)))
                .map_err(|e| err(e.to_string()))?;
        }
        let (title, unit) = field.label();
        let scale = field.display_scale();
        let head = if unit.is_empty() {
            title.to_string()
        } else {
            format!("{title} [{unit}]")
        };
        root.draw(&Text::new(head, ((lm + mw + 6) as i32, 6), font(14)))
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
        let metres_per_px = scale_bar.map_or(1.0, |s| s.0);
        // Scale bar: a round length near a fifth of the map width.
        let len_m = nice(mw as f64 * metres_per_px / 5.0);
        let len_px = if scale_bar.is_some() {
            (len_m / metres_per_px).round() as i32
        } else {
            -90
        };
        let (x0, y0) = ((lm + 10) as i32, (TOP + mh + am + 16) as i32);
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
            let text = berm_key_text(map.berm_max as f64);
            // A third of the way across a wide picture, never past its right edge.
            let x = berm_key_x0(scale_bar.is_some(), len_px)
                .max(w as i32 / 3)
                .min(w as i32 - berm_key_width(&text) as i32 - 8);
            root.draw(&Rectangle::new(
                [(x, y0 - 7), (x + 22, y0 + 7)],
                RGBColor(r, g, b).filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
            root.draw(&Text::new(text, (x + 28, y0 - 8), font(13)))
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok((w, h, buf))
}

/// A tick label: as many decimals as the finest tick spacing of an axis spanning `span`
/// needs (plotters places up to about 50 ticks), no trailing zeros or point, never "-0".
pub fn tick_label(v: f64, span: f64) -> String {
    let step = (span.abs() / 50.0).max(1e-12);
    let decimals = (-step.log10().floor()).clamp(0.0, 9.0) as usize;
    let mut t = format!("{v:.decimals$}");
    if t.contains('.') {
        t = t.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if t == "-0" {
        t = "0".into();
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The berm key of a map a few dozen pixels wide lies whole inside the picture, right of
    /// the scale bar's label, with white to its right: the picture widens for it (a 200 px
    /// map once cut it at "…the original surfac").
    #[test]
    fn a_narrow_maps_berm_key_is_never_cut() {
        for (mw, mpp) in [(24u32, 0.08), (200, 0.08), (600, 0.02)] {
            let mh = 30;
            let map = RenderedMap {
                width: mw,
                height: mh,
                pixels: vec![0xff00_0000; (mw * mh) as usize],
                vmin: 0.0,
                vmax: 0.2,
                berm_max: 0.084,
                field_max: 0.2,
            };
            let extent = [0.0, mw as f64 * mpp, 0.0, mh as f64 * mpp];
            let (w, h, buf) =
                compose_picture(&map, Field::Depth, Some((mpp, extent)), None).unwrap();
            assert_eq!((w, h), picture_size(mw, mh, true));
            let dark = |x: u32, y: u32| {
                let i = ((y * w + x) * 3) as usize;
                buf[i..i + 3].iter().map(|&v| v as u32).sum::<u32>() < 3 * 160
            };
            // The key's row, below the x axis: its last dark pixel is its text's last.
            let y0 = TOP + mh + AXIS_MARGIN + 16;
            let rows = y0 - 8..y0 + 8;
            let right = (0..w)
                .rev()
                .find(|&x| rows.clone().any(|y| dark(x, y)))
                .unwrap();
            assert!(
                right + 4 < w,
                "map {mw} px: key text reaches column {right} of {w}"
            );
            // And it is the key's text, not the scale bar's label.
            let len = (nice(mw as f64 * mpp / 5.0) / mpp).round() as u32;
            assert!(
                right > LEFT_MARGIN + 10 + len + 90 + 28 + 200,
                "map {mw} px"
            );
        }
    }
}
