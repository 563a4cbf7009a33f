//! The line plots each command writes: which columns go in which panel.

use std::path::Path;

use super::line_plot::{write_plot_png, Panel};
use crate::error::Error;

/// (t, value) pairs of column `col` (empty when there is no such column).
pub fn series(header: &[String], rows: &[Vec<f64>], col: &str) -> Vec<(f64, f64)> {
    match header.iter().position(|h| h == col) {
        Some(c) => rows.iter().map(|r| (r[0], r[c])).collect(),
        None => Vec::new(),
    }
}

/// Agreement (of the column's largest magnitude) below which two tracks' columns count as
/// mirror images: 1 %, about the width of a drawn line in a panel, so merging hides
/// nothing the picture could show.
pub const MIRROR_TOL: f64 = 1e-2;

/// The track on the other side (`front_left` ↔ `front_right`, `left` ↔ `right`).
fn mirror_name(t: &str) -> Option<String> {
    if t.contains("left") {
        Some(t.replace("left", "right"))
    } else if t.contains("right") {
        Some(t.replace("right", "left"))
    } else {
        None
    }
}

/// Whether the per-track columns `cols` (all of them when empty) of `a` equal `b`'s within
/// [`MIRROR_TOL`] of the column's scale.
pub fn mirror_images(
    header: &[String],
    rows: &[Vec<f64>],
    a: &str,
    b: &str,
    cols: &[&str],
) -> bool {
    let mut any = false;
    for (i, h) in header.iter().enumerate() {
        let Some(col) = h.strip_prefix(&format!("{a}.")) else {
            continue;
        };
        if !cols.is_empty() && !cols.contains(&col) {
            continue;
        }
        let Some(j) = header.iter().position(|x| *x == format!("{b}.{col}")) else {
            return false;
        };
        let scale = rows
            .iter()
            .map(|r| r[i].abs().max(r[j].abs()))
            .fold(0.0f64, f64::max)
            .max(1e-9);
        if rows
            .iter()
            .any(|r| (r[i] - r[j]).abs() > MIRROR_TOL * scale)
        {
            return false;
        }
        any = true;
    }
    any
}

/// The tracks to draw, each with its label: a track whose mirror image agrees (in every
/// column; see [`drawn_tracks_for`]) is drawn once, as "front (left = right)".
pub fn drawn_tracks(
    header: &[String],
    rows: &[Vec<f64>],
    tracks: &[String],
) -> Vec<(String, String)> {
    drawn_tracks_for(header, rows, tracks, &[])
}

/// [`drawn_tracks`] judged on the columns `cols` only (a panel's own): a symmetric run's
/// sinkage and slip agree while its thrust ripples apart.
pub fn drawn_tracks_for(
    header: &[String],
    rows: &[Vec<f64>],
    tracks: &[String],
    cols: &[&str],
) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut skip: Vec<String> = Vec::new();
    for t in tracks {
        if skip.contains(t) {
            continue;
        }
        match mirror_name(t) {
            Some(m) if tracks.contains(&m) && mirror_images(header, rows, t, &m, cols) => {
                let base = t
                    .replace("_left", "")
                    .replace("left_", "")
                    .replace("left", "")
                    .trim_matches('_')
                    .to_string();
                let label = if base.is_empty() {
                    "left = right".to_string()
                } else {
                    format!("{base} (left = right)")
                };
                out.push((t.clone(), label));
                skip.push(m);
            }
            _ => out.push((t.clone(), t.clone())),
        }
    }
    out
}

/// The panels of `timeseries.png` for a vehicle with `tracks`: mirror-image tracks drawn
/// once; the grid's own forces and the classical estimators in panels of their own (the
/// estimators' drawbar pull can be far off the grid's); the settle phase (t < 0) shaded.
pub fn timeseries_panels(header: &[String], rows: &[Vec<f64>], tracks: &[String]) -> Vec<Panel> {
    let t0 = rows.first().map_or(0.0, |r| r[0]);
    let shade = (t0 < 0.0).then(|| (t0, 0.0, "settle".to_string()));
    let panel = |title: &str, y: &str, cols: Vec<(String, String)>| Panel {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series: cols
            .into_iter()
            .map(|(name, col)| (name, series(header, rows, &col)))
            .filter(|(_, s)| !s.is_empty())
            .collect(),
        shade: shade.clone(),
    };
    let drawn = |cols: &[&str]| drawn_tracks_for(header, rows, tracks, cols);
    let per = |suffix: &str| {
        drawn(&[suffix])
            .iter()
            .map(|(t, label)| (label.clone(), format!("{t}.{suffix}")))
            .collect::<Vec<_>>()
    };
    let mut sink = Vec::new();
    for (t, label) in &drawn(&["sinkage_front_m", "sinkage_rear_m"]) {
        sink.push((format!("{label} front"), format!("{t}.sinkage_front_m")));
        sink.push((format!("{label} rear"), format!("{t}.sinkage_rear_m")));
    }
    let mut pitch = vec![("body".to_string(), "body.pitch_deg".to_string())];
    pitch.extend(per("pitch_deg"));
    let mut grid = vec![
        ("drawbar pull".to_string(), "drawbar_pull_N".to_string()),
        ("internal".to_string(), "R_internal_N".to_string()),
        ("water drag".to_string(), "R_water_N".to_string()),
    ];
    for (t, label) in &drawn(&["thrust_N", "R_grid_N"]) {
        grid.push((format!("{label} thrust"), format!("{t}.thrust_N")));
        grid.push((format!("{label} resistance"), format!("{t}.R_grid_N")));
    }
    let mut est = vec![(
        "drawbar pull, estimated".to_string(),
        "drawbar_pull_estimate_N".to_string(),
    )];
    for (t, label) in &drawn(&["R_compaction_N", "R_bulldozing_N"]) {
        est.push((format!("{label} compaction"), format!("{t}.R_compaction_N")));
        est.push((format!("{label} bulldozing"), format!("{t}.R_bulldozing_N")));
    }
    // Slip diverges as a belt slows to a stop (v_belt → 0 at a schedule's end), and a
    // standing belt's is written 0 (there is no belt speed to divide by; a mission's inner
    // belt held at 0 in a tight turn): such points are gaps in the line, and the title says
    // so. A belt stands where its power is zero at a nonzero torque (power = torque × ω).
    let slips = per("slip");
    let mut slip = panel(
        "slip (not drawn: |slip| > 1, a belt slowing to a stop, and a standing belt's)",
        "slip [-]",
        slips.clone(),
    );
    for ((_, pts), (_, col)) in slip.series.iter_mut().zip(&slips) {
        let track = col.strip_suffix(".slip").unwrap_or(col);
        let at = |n: &str| header.iter().position(|h| *h == format!("{track}.{n}"));
        let standing = |r: &[f64]| match (at("power_W"), at("torque_Nm")) {
            (Some(p), Some(q)) => r[p] == 0.0 && r[q] != 0.0,
            _ => false,
        };
        for (q, r) in pts.iter_mut().zip(rows) {
            if q.1.abs() > 1.0 || standing(r) {
                q.1 = f64::NAN;
            }
        }
    }
    vec![
        panel(
            "speed",
            "speed [m/s]",
            vec![
                ("u (forward, chassis frame)".into(), "u_mps".into()),
                ("vx (world)".into(), "vx_mps".into()),
            ],
        ),
        slip,
        panel("sinkage (front / rear ends)", "sinkage [m]", sink),
        panel("pitch", "pitch [deg]", pitch),
        panel("soil forces on the tracks (the grid's)", "force [N]", grid),
        panel(
            "classical estimators: the estimated pull and its resistances (docs/physics.md, \"Resistance estimators\")",
            "force [N]",
            est,
        ),
    ]
}

/// `timeseries.png` (1500 × 1900).
pub fn write_timeseries_png(
    path: &Path,
    header: &[String],
    rows: &[Vec<f64>],
    tracks: &[String],
    label: &str,
) -> Result<(), Error> {
    let mut panels = timeseries_panels(header, rows, tracks);
    if let Some(first) = panels.first_mut() {
        first.title = format!("{label}: {}", first.title);
    }
    write_plot_png(path, 1500, 1900, &panels)
}

/// What a plot's title names the run by: the scene, and its soil preset when it has one
/// (a `--set soil.preset=…` run is titled by that soil, not the scene's own).
pub fn run_label(p: &crate::params::Params) -> String {
    match &p.provenance.soil_preset {
        Some(preset) => format!("{}, soil {preset}", p.name),
        None => p.name.clone(),
    }
}

/// `plate.png` (1000 × 700): pressure against sinkage, from `plate.csv` rows; `label` names
/// the run ([`run_label`]).
pub fn write_plate_png(path: &Path, rows: &[Vec<f64>], label: &str) -> Result<(), Error> {
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r[1], r[2] / 1000.0)).collect();
    write_plot_png(
        path,
        1000,
        700,
        &[Panel {
            title: format!("{label}: virtual bevameter"),
            x_label: "sinkage [m]".into(),
            y_label: "pressure [kPa]".into(),
            series: vec![("plate".into(), pts)],
            ..Default::default()
        }],
    )
}

/// `drawbar.png` (1200 × 800): the drawbar pull, the grid's thrust and resistance, the
/// thrust's closed form, and the estimated pull with its estimators beside them, against slip, from `drawbar.csv` rows (columns as
/// [`crate::sim::drawbar::DRAWBAR_HEADER`]); `scene` names the run ([`run_label`]).
pub fn write_drawbar_png(path: &Path, scene: &str, rows: &[Vec<f64>]) -> Result<(), Error> {
    let names = [
        "drawbar pull",
        "thrust (grid)",
        "R_grid",
        "thrust (closed form)",
        "drawbar pull, estimated",
        "R_compaction (estimate)",
        "R_bulldozing (estimate)",
    ];
    let cols = [19usize, 1, 10, 11, 5, 3, 4];
    let panel = Panel {
        title: format!("{scene}: thrust, resistances and drawbar pull vs slip"),
        x_label: "slip [-]".into(),
        y_label: "force [N]".into(),
        series: names
            .iter()
            .zip(cols)
            .map(|(n, c)| (n.to_string(), rows.iter().map(|r| (r[0], r[c])).collect()))
            .collect(),
        ..Default::default()
    };
    write_plot_png(path, 1200, 800, &[panel])
}
