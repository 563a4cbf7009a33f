//! Line plots for reports (time series, drawbar curves, comparisons): panels of series
//! with engineering units, a shared legend and markers that keep overlapping series apart,
//! drawn with plotters into a bitmap with the embedded font of [`super::picture`].

use std::path::Path;

use plotters::prelude::*;

use super::picture::{at, register_font, save_rgb, tick_label, FONT};
use crate::error::Error;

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

/// Twelve colours a reader tells apart (Tableau 10 and two more), for up to 12 series.
pub const SERIES_COLOURS: [(u8, u8, u8); 12] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (0, 0, 0),
    (174, 199, 232),
];

/// At most this many points in a series get a marker at each one (a sparse series, whose
/// straight segments must not read as data).
pub const MARKER_POINTS: usize = 40;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeriesStyle {
    /// Index into [`SERIES_COLOURS`].
    pub colour: usize,
    /// Dashed (closed forms, and the second round of colours past twelve).
    pub dashed: bool,
    /// A marker at every point.
    pub markers: bool,
}

/// A series' group: its name without " (closed form)", ": closed form", " (grid)" or
/// ": grid", so a grid result and its closed form share a colour.
fn series_group(name: &str) -> &str {
    for suffix in [" (closed form)", ": closed form", " (grid)", ": grid"] {
        if let Some(b) = name.strip_suffix(suffix) {
            return b;
        }
    }
    name
}

/// The style of each series of a panel: closed forms dashed, everything else solid;
/// one colour per group (a grid result and its closed form share one); past twelve
/// groups the colours repeat dashed; markers on sparse series and on grid results drawn
/// against a closed form. Every series of a panel gets its own (colour, dash) pair unless
/// two share a name.
pub fn series_styles(series: &[(String, Vec<(f64, f64)>)]) -> Vec<SeriesStyle> {
    let mut groups: Vec<&str> = Vec::new();
    series
        .iter()
        .map(|(name, pts)| {
            let g = series_group(name);
            let k = groups.iter().position(|x| *x == g).unwrap_or_else(|| {
                groups.push(g);
                groups.len() - 1
            });
            let closed = name.contains("closed form");
            let has_pair = series
                .iter()
                .any(|(n, _)| n != name && series_group(n) == g);
            SeriesStyle {
                colour: k % SERIES_COLOURS.len(),
                dashed: closed ^ (k / SERIES_COLOURS.len() % 2 == 1),
                markers: pts.len() <= MARKER_POINTS || (has_pair && !closed),
            }
        })
        .collect()
}

/// An axis' engineering unit for values up to `max_abs` in `label`'s unit (the text in
/// its last brackets): N → kN or MN, Pa → kPa or MPa, W → kW, m → mm below 1 m. Returns
/// the factor the values are multiplied by and the label with the new unit.
pub fn engineering(label: &str, max_abs: f64) -> (f64, String) {
    let Some(open) = label.rfind('[') else {
        return (1.0, label.to_string());
    };
    let unit = label[open + 1..].trim_end_matches(']');
    let (f, u) = match unit {
        "N" | "Pa" | "W" | "N·m" | "Nm" if max_abs >= 1e7 => (1e-6, format!("M{unit}")),
        "N" | "Pa" | "W" | "N·m" | "Nm" if max_abs >= 1e4 => (1e-3, format!("k{unit}")),
        "m" if max_abs > 0.0 && max_abs < 1.0 => (1e3, "mm".to_string()),
        _ => return (1.0, label.to_string()),
    };
    (f, format!("{}[{u}]", &label[..open]))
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
            // The y values in the panel's engineering unit (kN, kPa, mm, …).
            let max_abs = p
                .series
                .iter()
                .flat_map(|(_, s)| s.iter().map(|q| q.1.abs()))
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max);
            let (yf, y_label) = engineering(&p.y_label, max_abs);
            let series: Vec<(String, Vec<(f64, f64)>)> = p
                .series
                .iter()
                .map(|(n, s)| (n.clone(), s.iter().map(|&(x, y)| (x, y * yf)).collect()))
                .collect();
            let styles = series_styles(&series);
            let (x0, x1) = bounds(series.iter().flat_map(|(_, s)| s.iter().map(|q| q.0)));
            let (y0, y1) = bounds(series.iter().flat_map(|(_, s)| s.iter().map(|q| q.1)));
            let mut chart = ChartBuilder::on(&chart_area)
                .caption(&p.title, (FONT, 18))
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(78)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(e.to_string()))?;
            let (xs, ys) = (x1 - x0, y1 - y0);
            let fx = move |v: &f64| tick_label(*v, xs);
            let fy = move |v: &f64| tick_label(*v, ys);
            chart
                .configure_mesh()
                .x_desc(p.x_label.as_str())
                .y_desc(y_label.as_str())
                .x_label_formatter(&fx)
                .y_label_formatter(&fy)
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
            for ((_, pts), st) in series.iter().zip(&styles) {
                let (r, g, b) = SERIES_COLOURS[st.colour];
                let color = RGBColor(r, g, b);
                // A value that is not finite breaks the line: no segment joins the points
                // on either side of a gap, as if the quantity were known there.
                for run in pts.split(|q| !q.1.is_finite()).filter(|r| !r.is_empty()) {
                    let run = run.iter().copied();
                    if st.dashed {
                        chart
                            .draw_series(DashedLineSeries::new(run, 9, 6, color.stroke_width(2)))
                            .map_err(|e| err(e.to_string()))?;
                    } else {
                        chart
                            .draw_series(LineSeries::new(run, color.stroke_width(2)))
                            .map_err(|e| err(e.to_string()))?;
                    }
                }
                if st.markers {
                    chart
                        .draw_series(
                            pts.iter()
                                .filter(|q| q.1.is_finite())
                                .map(|&q| Circle::new(q, 3, color.filled())),
                        )
                        .map_err(|e| err(e.to_string()))?;
                }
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
                for (k, ((name, _), st)) in series.iter().zip(&styles).enumerate() {
                    let y = legend[1] + 4 + k as i32 * LEGEND_ROW + LEGEND_ROW / 2;
                    if y + LEGEND_ROW / 2 > legend[3] {
                        break;
                    }
                    let (r, g, b) = SERIES_COLOURS[st.colour];
                    let color = RGBColor(r, g, b);
                    let (a0, a1) = (legend[0] + 8, legend[0] + 30);
                    if st.dashed {
                        for x in [a0, a0 + 9, a0 + 18] {
                            root.draw(&PathElement::new(
                                vec![(x, y), ((x + 5).min(a1), y)],
                                color.stroke_width(2),
                            ))
                            .map_err(|e| err(e.to_string()))?;
                        }
                    } else {
                        root.draw(&PathElement::new(
                            vec![(a0, y), (a1, y)],
                            color.stroke_width(2),
                        ))
                        .map_err(|e| err(e.to_string()))?;
                    }
                    if st.markers {
                        root.draw(&Circle::new((a0 + 11, y), 3, color.filled()))
                            .map_err(|e| err(e.to_string()))?;
                    }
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
    let (buf, _) = draw_plot(w, h, panels).map_err(at(path))?;
    save_rgb(path, w, h, buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_carry_no_trailing_zeros_or_negative_zero() {
        for span in [1e-4, 0.003, 0.25, 1.0, 7.5, 60.0, 3e4, 2e6] {
            for k in -12..=12 {
                let v = k as f64 * span / 10.0;
                let t = tick_label(v, span);
                assert_ne!(t, "-0", "{v}");
                if t.contains('.') {
                    assert!(
                        !t.ends_with('0') && !t.ends_with('.'),
                        "{v} over {span}: {t}"
                    );
                }
                // The label reads back to the value at the axis' resolution.
                let back: f64 = t.parse().unwrap();
                assert!((back - v).abs() <= span / 20.0, "{v} over {span}: {t}");
            }
        }
        assert_eq!(tick_label(30000.0, 40000.0), "30000");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(-1e-9, 1.0), "0");
        assert_eq!(tick_label(0.25, 1.0), "0.25");
    }

    #[test]
    fn engineering_units_per_panel() {
        assert_eq!(engineering("force [N]", 3e4), (1e-3, "force [kN]".into()));
        assert_eq!(engineering("force [N]", 800.0), (1.0, "force [N]".into()));
        assert_eq!(
            engineering("pressure [Pa]", 5e7),
            (1e-6, "pressure [MPa]".into())
        );
        assert_eq!(
            engineering("sinkage [m]", 0.3),
            (1e3, "sinkage [mm]".into())
        );
        assert_eq!(engineering("x [m]", 12.0), (1.0, "x [m]".into()));
        assert_eq!(engineering("slip [-]", 0.3), (1.0, "slip [-]".into()));
    }

    #[test]
    fn overlapping_series_stay_distinguishable() {
        let pts = |n: usize| (0..n).map(|i| (i as f64, 1.0)).collect::<Vec<_>>();
        // Ten series as in thrust vs slip: five grid results and their closed forms, on
        // top of each other.
        let mut s = Vec::new();
        for case in ["J-H", "Wong", "SSP", "residual", "peat"] {
            s.push((format!("{case}: grid"), pts(10)));
            s.push((format!("{case}: closed form"), pts(10)));
        }
        let st = series_styles(&s);
        for i in 0..s.len() {
            for j in 0..i {
                assert!(
                    (st[i].colour, st[i].dashed) != (st[j].colour, st[j].dashed),
                    "{} and {} look alike",
                    s[i].0,
                    s[j].0
                );
            }
        }
        // A pair shares its colour, the closed form dashed, the grid solid with markers.
        assert_eq!(st[0].colour, st[1].colour);
        assert!(!st[0].dashed && st[0].markers && st[1].dashed);
        // Up to 24 dense series: 12 colours, then the same colours dashed.
        let many: Vec<_> = (0..24).map(|k| (format!("series {k}"), pts(500))).collect();
        let st = series_styles(&many);
        let mut seen = std::collections::HashSet::new();
        for x in &st {
            assert!(seen.insert((x.colour, x.dashed)));
            assert!(!x.markers);
        }
    }
}
