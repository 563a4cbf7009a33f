//! The line plots each command writes: which columns go in which panel.

use std::path::Path;

use super::picture::{write_plot_png, Panel};
use crate::error::Error;

/// (t, value) pairs of column `col` (empty when there is no such column).
pub fn series(header: &[String], rows: &[Vec<f64>], col: &str) -> Vec<(f64, f64)> {
    match header.iter().position(|h| h == col) {
        Some(c) => rows.iter().map(|r| (r[0], r[c])).collect(),
        None => Vec::new(),
    }
}

/// The panels of `timeseries.png` for a vehicle with `tracks`.
pub fn timeseries_panels(header: &[String], rows: &[Vec<f64>], tracks: &[String]) -> Vec<Panel> {
    let panel = |title: &str, y: &str, cols: Vec<(String, String)>| Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series: cols
            .into_iter()
            .map(|(name, col)| (name, series(header, rows, &col)))
            .collect(),
    };
    let per = |suffix: &str| {
        tracks
            .iter()
            .map(|t| (t.to_string(), format!("{t}.{suffix}")))
            .collect::<Vec<_>>()
    };
    let mut sink = Vec::new();
    for t in tracks {
        sink.push((format!("{t} front"), format!("{t}.sinkage_front_m")));
        sink.push((format!("{t} rear"), format!("{t}.sinkage_rear_m")));
    }
    let mut pitch = vec![("body".to_string(), "body.pitch_deg".to_string())];
    pitch.extend(per("pitch_deg"));
    let mut res_cols = vec![
        ("internal".to_string(), "R_internal_N".to_string()),
        ("water".to_string(), "R_water_N".to_string()),
        ("drawbar".to_string(), "drawbar_N".to_string()),
    ];
    for t in tracks {
        res_cols.push((format!("{t} compaction"), format!("{t}.R_compaction_N")));
        res_cols.push((format!("{t} bulldozing"), format!("{t}.R_bulldozing_N")));
    }
    vec![
        panel("velocity", "vx [m/s]", vec![("vx".into(), "vx_mps".into())]),
        panel("slip", "slip [-]", per("slip")),
        panel("sinkage (front / rear ends)", "sinkage [m]", sink),
        panel("pitch", "pitch [deg]", pitch),
        panel("resistances and drawbar pull", "force [N]", res_cols),
    ]
}

/// `timeseries.png` (1400 × 1600).
pub fn write_timeseries_png(
    path: &Path,
    header: &[String],
    rows: &[Vec<f64>],
    tracks: &[String],
) -> Result<(), Error> {
    write_plot_png(path, 1400, 1600, &timeseries_panels(header, rows, tracks))
}

/// `plate.png` (1000 × 700): pressure against sinkage, from `plate.csv` rows.
pub fn write_plate_png(path: &Path, rows: &[Vec<f64>]) -> Result<(), Error> {
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r[1], r[2] / 1000.0)).collect();
    write_plot_png(
        path,
        1000,
        700,
        &[Panel {
            title: "virtual bevameter".into(),
            x_label: "sinkage [m]".into(),
            y_label: "pressure [kPa]".into(),
            series: vec![("plate".into(), pts)],
        }],
    )
}

/// `drawbar.png` (1200 × 800): grid thrust, its closed form, the estimators and the
/// drawbar pull against slip, from `drawbar.csv` rows (columns as
/// [`crate::sim::drawbar::DRAWBAR_HEADER`]).
pub fn write_drawbar_png(path: &Path, scene: &str, rows: &[Vec<f64>]) -> Result<(), Error> {
    let names = [
        "thrust (grid)",
        "thrust (closed form)",
        "R_compaction",
        "R_bulldozing",
        "drawbar",
    ];
    let cols = [1usize, 11, 3, 4, 5];
    let panel = Panel {
        title: format!("{scene}: thrust, resistances and drawbar pull vs slip"),
        x_label: "slip [-]".into(),
        y_label: "force [N]".into(),
        series: names
            .iter()
            .zip(cols)
            .map(|(n, c)| (n.to_string(), rows.iter().map(|r| (r[0], r[c])).collect()))
            .collect(),
    };
    write_plot_png(path, 1200, 800, &[panel])
}
