//! `sweep collect`: one table of every finished point — the overrides as columns, then
//! the summary means (`run`) or every row of the command's table (`drawbar`, `plate`) —
//! as `results.csv` and `results.parquet`, and a plot of one metric over one or two axes.

use std::path::Path;

use super::results_files::{cell_text, write_csv, write_failed, write_parquet, Results};
use super::run::{point_dir, read_manifest, PointState};
use super::{Command, Point};
use crate::error::Error;
use crate::output::line_plot::{write_plot_png, Panel};

/// What to plot.
#[derive(Clone, Debug, Default)]
pub struct CollectOptions {
    /// The metric (a result column) on the y axis; `None`: no plot.
    pub metric: Option<String>,
    /// The column on the x axis (default: the first axis of numbers, or `slip` for drawbar
    /// sweeps).
    pub x: Option<String>,
    /// A second axis: one line per value.
    pub by: Option<String>,
    /// One row per lane of each mission point (its lanes.csv's columns) instead of one per
    /// point; a `run` point without lanes (not a mission) is refused.
    pub per_lane: bool,
}

fn csv_rows(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), Error> {
    let io = |e: csv::Error| Error::Argument(format!("{}: {e}", path.display()));
    let mut r = csv::Reader::from_path(path).map_err(io)?;
    let header: Vec<String> = r.headers().map_err(io)?.iter().map(String::from).collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(io)?;
        rows.push(rec.iter().map(|v| v.parse().unwrap_or(f64::NAN)).collect());
    }
    Ok((header, rows))
}

/// A point's metrics: (column, value) pairs, the value a number or, for a status, text.
type Metrics = Vec<(String, serde_json::Value)>;

/// The numbers under `v` as columns `prefix.key.key…` (text and lists left out).
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Metrics) {
    match v {
        serde_json::Value::Number(n) => out.push((
            prefix.to_string(),
            serde_json::json!(n.as_f64().unwrap_or(f64::NAN)),
        )),
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                flatten(&format!("{prefix}.{k}"), x, out);
            }
        }
        _ => {}
    }
}

/// A JSON file of a done point, parsed.
fn read_json(path: &Path) -> Result<serde_json::Value, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Argument(format!("{}: {e}", path.display())))
}

/// A mission's outcome as columns: `mission.status` (text: completed, incomplete — a
/// stalled point is failed, not done), `mission.progress_m`, `mission.path_length_m`,
/// `mission.least_time_s` and
/// where it ended, `mission.at.t_s`, `mission.at.x_m`, `mission.at.y_m`; then from
/// field.json `field.disturbed_area_m2`, `field.deepest_rut_m` and `field.stored_tiles`
/// (its rut and berm volumes are the `soil_volume.*` columns already; its depth histogram
/// stays in the point's folder).
fn mission_columns(
    mission: &serde_json::Value,
    field: Option<&serde_json::Value>,
    out: &mut Metrics,
) {
    if let Some(s) = mission["status"].as_str() {
        out.push(("mission.status".into(), serde_json::Value::from(s)));
    }
    flatten("mission", mission, out);
    if let Some(f) = field {
        for k in ["disturbed_area_m2", "deepest_rut_m", "stored_tiles"] {
            flatten(&format!("field.{k}"), &f[k], out);
        }
    }
}

/// A belted run's pressure peaks (summary.json's `belts`) as columns, named as the time
/// series names its road wheels: `belts.<track>.mean_pressure_kPa` and
/// `belts.<track>.wheel<i>_peak_over_mean` (i from 1, in the scene's order; left empty
/// where the profile has no local maximum under that wheel).
fn belt_columns(belts: &serde_json::Value, out: &mut Metrics) {
    let Some(tracks) = belts["tracks"].as_object() else {
        return;
    };
    for (name, b) in tracks {
        if let Some(m) = b["mean_pressure_kPa"].as_f64() {
            out.push((
                format!("belts.{name}.mean_pressure_kPa"),
                serde_json::json!(m),
            ));
        }
        for (i, x) in b["road_wheel_peak_over_mean"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            if let Some(v) = x.as_f64() {
                out.push((
                    format!("belts.{name}.wheel{}_peak_over_mean", i + 1),
                    serde_json::json!(v),
                ));
            }
        }
    }
}

/// The metrics of a done point: (name, value) rows.
fn point_rows(dir: &Path, p: &Point, per_lane: bool) -> Result<Vec<Metrics>, Error> {
    let d = point_dir(dir, p.index);
    match p.command {
        Command::Run if per_lane => {
            let lanes = d.join("lanes.csv");
            if !lanes.is_file() {
                return Err(Error::Argument(format!(
                    "sweep collect --per-lane: point {} has no lanes.csv (not a mission: its scene has no [vehicle.path]); allowed a sweep of missions",
                    p.index
                )));
            }
            Ok(table_rows(&lanes)?)
        }
        Command::Run => {
            let v = read_json(&d.join("summary.json"))?;
            let mut out = Vec::new();
            if let Some(m) = v["mean"].as_object() {
                for (k, x) in m {
                    flatten(&format!("mean.{k}"), x, &mut out);
                }
            }
            flatten("soil_volume", &v["soil_volume"], &mut out);
            belt_columns(&v["belts"], &mut out);
            if v["mission"].is_object() {
                let field = d.join("field.json");
                let field = if field.exists() {
                    Some(read_json(&field)?)
                } else {
                    None
                };
                mission_columns(&v["mission"], field.as_ref(), &mut out);
            }
            Ok(vec![out])
        }
        Command::Drawbar | Command::Plate => {
            let file = if p.command == Command::Drawbar {
                "drawbar.csv"
            } else {
                "plate.csv"
            };
            table_rows(&d.join(file))
        }
    }
}

/// A point's CSV table (drawbar.csv, plate.csv, lanes.csv) as rows of metrics.
fn table_rows(path: &Path) -> Result<Vec<Metrics>, Error> {
    let (h, rows) = csv_rows(path)?;
    Ok(rows
        .into_iter()
        .map(|r| {
            h.iter()
                .cloned()
                .zip(r.into_iter().map(|x| serde_json::json!(x)))
                .collect()
        })
        .collect())
}

/// Gather every done point of the sweep in `dir` into `results.csv`, `results.parquet`
/// and, with a metric, `results.png`.
pub fn collect(dir: &Path, opts: &CollectOptions) -> Result<Results, Error> {
    let points = read_manifest(dir)?;
    let status = super::status(dir)?;
    // The axes in the sweep file's order (the manifest's maps are sorted by key).
    let mut axis_keys: Vec<String> = Vec::new();
    if let Ok(text) = std::fs::read_to_string(dir.join("sweep.toml")) {
        if let Ok(f) = super::SweepFile::parse(&text, &dir.join("sweep.toml")) {
            if f.scenes.as_ref().is_some_and(|s| s.len() > 1) {
                axis_keys.push("scene".into());
            }
            axis_keys.extend(f.axis.iter().map(|a| a.key.clone()));
        }
    }
    for p in &points {
        for k in p.overrides.keys() {
            if !axis_keys.contains(k) {
                axis_keys.push(k.clone());
            }
        }
    }
    let mut metric_keys: Vec<String> = Vec::new();
    let mut per_point = Vec::new();
    let mut res = Results::default();
    for (p, (_, st)) in points.iter().zip(&status.points) {
        match st {
            PointState::Done => {
                let rows = point_rows(dir, p, opts.per_lane)?;
                for r in &rows {
                    for (k, _) in r {
                        if !metric_keys.contains(k) {
                            metric_keys.push(k.clone());
                        }
                    }
                }
                per_point.push((p, rows));
            }
            PointState::Failed(why) => res.skipped.push((p.index, format!("failed: {why}"))),
            PointState::Missing => res.skipped.push((p.index, "missing".into())),
        }
    }
    let text_axis: Vec<bool> = axis_keys
        .iter()
        .map(|k| {
            points
                .iter()
                .any(|p| p.overrides.get(k).is_some_and(|v| !v.is_number()))
        })
        .collect();
    res.columns = ["index".to_string(), "scene".into()]
        .into_iter()
        .chain(axis_keys.iter().map(|k| {
            if k == "scene" {
                "scene_name".into()
            } else {
                k.clone()
            }
        }))
        .chain(metric_keys.iter().cloned())
        .collect();
    res.text = [false, true]
        .into_iter()
        .chain(text_axis.iter().copied())
        .chain(metric_keys.iter().map(|k| {
            per_point
                .iter()
                .flat_map(|(_, rows)| rows)
                .any(|r| r.iter().any(|(n, x)| n == k && x.is_string()))
        }))
        .collect();
    for (p, rows) in per_point {
        for r in rows {
            let mut row = vec![
                serde_json::Value::from(p.index as u64),
                serde_json::Value::from(p.scene.clone()),
            ];
            for (k, t) in axis_keys.iter().zip(&text_axis) {
                let v = p
                    .overrides
                    .get(k)
                    .cloned()
                    .unwrap_or(serde_json::Value::Null);
                row.push(match (t, &v) {
                    (true, serde_json::Value::String(_)) => v,
                    (true, _) => serde_json::Value::String(v.to_string()),
                    (false, _) => v,
                });
            }
            for k in &metric_keys {
                let x = r.iter().find(|(n, _)| n == k).map(|(_, x)| x.clone());
                row.push(x.unwrap_or(serde_json::Value::Null));
            }
            res.rows.push(row);
        }
    }
    // A metric, x axis or --by column the results lack is refused before anything is
    // written.
    let by = match &opts.by {
        Some(b) => by_names(b)?,
        None => Vec::new(),
    };
    for name in opts
        .metric
        .iter()
        .map(String::as_str)
        .chain(opts.x.as_deref())
        .chain(by)
    {
        result_column(&res, name)?;
    }
    // The plot is laid out before anything is written too: its refusals (an x axis that is
    // not numbers, too many panels) leave no tables behind that look like its answer.
    let plot = opts
        .metric
        .as_ref()
        .map(|metric| plot_panels(&res, metric, opts, &axis_keys))
        .transpose()?;
    write_csv(&dir.join("results.csv"), &res)?;
    write_parquet(&dir.join("results.parquet"), &res)?;
    write_failed(&dir.join("failed.csv"), &res)?;
    if let Some(panels) = plot {
        let h = if panels.len() == 1 {
            800
        } else {
            450 * panels.len() as u32
        };
        write_plot_png(&dir.join("results.png"), 1200, h, &panels)?;
    }
    Ok(res)
}

/// The columns `--by` names: one, or two as A,B.
fn by_names(b: &str) -> Result<Vec<&str>, Error> {
    let names: Vec<&str> = b.split(',').map(str::trim).collect();
    if names.len() > 2 || names.iter().any(|n| n.is_empty()) {
        return Err(Error::Argument(format!(
            "sweep collect: --by {b:?}: allowed one column or two, A,B (a panel per A, a line per B)"
        )));
    }
    Ok(names)
}

/// The index of result column `name`, or a one-line refusal naming the columns (and the
/// new name of a renamed one).
fn result_column(r: &Results, name: &str) -> Result<usize, Error> {
    r.columns.iter().position(|c| c == name).ok_or_else(|| {
        // `drawbar_grid_N`, or a summary's `mean.drawbar_grid_N`.
        let renamed = crate::output::compare::RENAMED_COLUMNS
            .iter()
            .find(|(old, _)| name == *old || name.ends_with(&format!(".{old}")));
        Error::Argument(match renamed {
            Some((old, new)) => format!(
                "sweep collect: {name} is now {} (the grid's pull is the drawbar pull)",
                name.replace(old, new)
            ),
            None => format!(
                "sweep collect: no column {name:?}; the columns are {}",
                r.columns.join(", ")
            ),
        })
    })
}

/// The `--metric` plot's panels: `metric` over `--x` (or the default axis), a panel per
/// value of `--by`'s first column when it names two, a line per value of its last one;
/// without `--by`, a line per combination of the other axes' values (and of the scenes), so
/// points of different settings are never joined into one zig-zag. The title names the
/// lines' columns; a line's label is its values.
fn plot_panels(
    r: &Results,
    metric: &str,
    opts: &CollectOptions,
    axes: &[String],
) -> Result<Vec<Panel>, Error> {
    let col = |name: &str| result_column(r, name);
    let y = col(metric)?;
    if r.text[y] {
        return Err(Error::Argument(format!(
            "sweep collect: --metric {metric} is text, not numbers"
        )));
    }
    let x_name = match &opts.x {
        Some(x) => x.clone(),
        None if r.columns.iter().any(|c| c == "slip") && !axes.iter().any(|a| a == "slip") => {
            "slip".into()
        }
        // The first axis of numbers: an axis of lists (a drive schedule) or of text has no
        // place on an x axis, and the user did not name it.
        None => axes
            .iter()
            .find(|a| *a != "scene" && result_column(r, a).is_ok_and(|c| !r.text[c]))
            .cloned()
            .ok_or_else(|| {
                Error::Argument(format!(
                    "sweep collect: no axis of numbers to plot over (axes: {}); give --x",
                    axes.join(", ")
                ))
            })?,
    };
    let x = col(&x_name)?;
    if r.text[x] {
        return Err(Error::Argument(format!(
            "sweep collect: --x {x_name} is not numeric"
        )));
    }
    // `--by A` draws one line per value of A; `--by A,B` one panel per value of A (small
    // multiples) with one line per value of B, so two axes never join into one zig-zag.
    let by: Vec<usize> = match &opts.by {
        Some(b) => by_names(b)?
            .iter()
            .map(|n| col(n))
            .collect::<Result<_, _>>()?,
        // One line per scene (a sweep over several) and per value of every other axis, and
        // per lane of a per-lane table.
        None => axes
            .iter()
            .filter(|a| **a != x_name)
            .map(|a| {
                if a == "scene" {
                    "scene_name"
                } else {
                    a.as_str()
                }
            })
            .chain(opts.per_lane.then_some("lane").filter(|l| *l != x_name))
            .filter_map(|a| col(a).ok())
            .collect(),
    };
    let (facet, lines): (Option<usize>, &[usize]) = match (&opts.by, by.as_slice()) {
        (Some(_), [a, b]) => (Some(*a), std::slice::from_ref(b)),
        _ => (None, &by),
    };
    let mut panels: Vec<(String, Vec<Series>)> = Vec::new();
    for row in &r.rows {
        // The lines' columns are named once in the title, so each label holds only values:
        // the legend's column is narrow, and a cut label loses what tells lines apart.
        let per_line = match lines {
            [] => String::new(),
            _ => {
                let names: Vec<&str> = lines.iter().map(|&b| r.columns[b].as_str()).collect();
                format!(", a line per {}", names.join(", "))
            }
        };
        let title = match facet {
            Some(a) => format!(
                "{metric} over {x_name}, {} = {}{per_line}",
                r.columns[a],
                cell_text(&row[a])
            ),
            None => format!("{metric} over {x_name}{per_line}"),
        };
        let label = match lines {
            [] => metric.to_string(),
            _ => lines
                .iter()
                .map(|&b| cell_text(&row[b]))
                .collect::<Vec<_>>()
                .join(", "),
        };
        let pt = (
            row[x].as_f64().unwrap_or(f64::NAN),
            row[y].as_f64().unwrap_or(f64::NAN),
        );
        let series = match panels.iter_mut().find(|(t, _)| *t == title) {
            Some((_, s)) => s,
            None => {
                panels.push((title, Vec::new()));
                &mut panels.last_mut().expect("just pushed").1
            }
        };
        match series.iter_mut().find(|(l, _)| *l == label) {
            Some((_, v)) => v.push(pt),
            None => series.push((label, vec![pt])),
        }
    }
    if panels.len() > MAX_PANELS {
        return Err(Error::Argument(format!(
            "sweep collect: --by {}: {} panels, at most {MAX_PANELS}; put the column with fewer values first",
            opts.by.as_deref().unwrap_or_default(),
            panels.len()
        )));
    }
    Ok(panels
        .into_iter()
        .map(|(title, mut series)| {
            for (_, v) in &mut series {
                v.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            Panel {
                title,
                x_label: x_name.clone(),
                y_label: metric.to_string(),
                series,
                ..Default::default()
            }
        })
        .collect())
}

/// A plot line: its label and its (x, y) points.
type Series = (String, Vec<(f64, f64)>);

/// The most panels `--by A,B` draws (one per value of A).
const MAX_PANELS: usize = 12;

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// Six points over a drive schedule (a list, so text) and a cohesion: without `--x`
    /// the plot runs over the cohesion, the one axis of numbers, with a line per schedule;
    /// no line joins points of different schedules.
    #[test]
    fn the_default_plot_runs_over_numbers_with_a_line_per_other_setting() {
        let axes = vec!["vehicle.drive.left".to_string(), "soil.c_pa".to_string()];
        let mut r = Results {
            columns: [
                "index",
                "scene",
                "vehicle.drive.left",
                "soil.c_pa",
                "mean.vx_mps",
            ]
            .map(String::from)
            .to_vec(),
            text: vec![false, true, true, false, false],
            ..Default::default()
        };
        for (i, (drive, c)) in [("a", 4000.0), ("a", 6000.0), ("b", 4000.0), ("b", 6000.0)]
            .into_iter()
            .enumerate()
        {
            r.rows.push(vec![
                json!(i),
                json!("s"),
                json!(drive),
                json!(c),
                json!(i as f64),
            ]);
        }
        let opts = CollectOptions {
            metric: Some("mean.vx_mps".into()),
            ..Default::default()
        };
        let panels = plot_panels(&r, "mean.vx_mps", &opts, &axes).unwrap();
        assert_eq!(panels.len(), 1);
        assert_eq!(panels[0].x_label, "soil.c_pa");
        assert_eq!(
            panels[0].title,
            "mean.vx_mps over soil.c_pa, a line per vehicle.drive.left"
        );
        let series: Vec<(&str, &[(f64, f64)])> = panels[0]
            .series
            .iter()
            .map(|(l, v)| (l.as_str(), v.as_slice()))
            .collect();
        assert_eq!(
            series,
            [
                ("a", &[(4000.0, 0.0), (6000.0, 1.0)][..]),
                ("b", &[(4000.0, 2.0), (6000.0, 3.0)][..]),
            ]
        );
        // Only text axes: no axis to plot over, said so.
        let e = plot_panels(&r, "mean.vx_mps", &opts, &axes[..1]).unwrap_err();
        assert!(
            e.to_string()
                .contains("no axis of numbers to plot over (axes: vehicle.drive.left); give --x"),
            "{e}"
        );
    }
}
