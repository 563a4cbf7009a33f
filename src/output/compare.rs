//! `rutgrid compare`: two `drawbar` results scaled to whole vehicles (the rig is one of a
//! vehicle's identical tracks), drawbar pull against slip on one chart, the difference per
//! slip in a table, and one line saying which vehicle pulls more and by how much.

use std::path::Path;

use super::line_plot::{write_plot_png, Panel};
use super::Table;
use crate::error::Error;

/// One side of a comparison: a `drawbar` output folder and its vehicle's track count.
#[derive(Clone, Debug)]
pub struct Side {
    /// Label (the folder's name).
    pub label: String,
    /// (slip, drawbar pull of the whole vehicle [N], its normal load [N]) per row of its
    /// drawbar.csv.
    pub points: Vec<(f64, f64, f64)>,
}

/// Which drawbar pull `compare` reads (`--metric`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    /// `drawbar_pull_N`, the drawbar pull: thrust minus the grid's own resistance.
    Pull,
    /// `drawbar_pull_estimate_N`: thrust minus the classical estimators' resistances.
    Estimate,
}

impl Metric {
    /// The drawbar.csv column.
    pub fn column(self) -> &'static str {
        match self {
            Metric::Pull => "drawbar_pull_N",
            Metric::Estimate => "drawbar_pull_estimate_N",
        }
    }

    /// `--metric`'s value: `pull` or `estimate`; the names before the rename are refused
    /// with the new one.
    pub fn parse(s: &str) -> Result<Metric, String> {
        match s {
            "pull" => Ok(Metric::Pull),
            "estimate" => Ok(Metric::Estimate),
            "grid" => Err("`grid` is now `pull` (drawbar_pull_N, the drawbar pull)".into()),
            "estimated" => Err("`estimated` is now `estimate` (drawbar_pull_estimate_N)".into()),
            _ => Err(format!("{s:?}: allowed pull or estimate")),
        }
    }
}

/// Result columns renamed when the grid's pull became the drawbar pull: (old, new). A
/// sweep metric or an axis naming an old one is refused with the new name.
pub const RENAMED_COLUMNS: [(&str, &str); 2] = [
    ("drawbar_grid_N", "drawbar_pull_N"),
    ("drawbar_estimated_N", "drawbar_pull_estimate_N"),
];

/// Share of the vehicle's weight below which both pulls at a slip count as none: such a
/// slip is listed, not averaged (their ratio says nothing) [-].
pub const NEGLIGIBLE_PULL: f64 = 0.01;

/// The most identical tracks `compare` scales one rig track to (the vehicles the scenes
/// describe have 2 to 8).
pub const MAX_TRACKS: f64 = 8.0;

/// Parse `DIR:N` and read `DIR/drawbar.csv`, scaling `metric`'s column and `normal_N` by N.
pub fn read_side(arg: &str, metric: Metric) -> Result<Side, Error> {
    let (dir, n) = match arg.rsplit_once(':') {
        Some((d, n)) => (d, n),
        None => (arg, "1"),
    };
    let n: f64 = n
        .parse()
        .ok()
        .filter(|v: &f64| (1.0..=MAX_TRACKS).contains(v) && v.fract() == 0.0)
        .ok_or_else(|| {
            Error::Argument(format!(
                "compare {arg}: expected DIR:N with N the vehicle's number of identical tracks (1…8)"
            ))
        })?;
    let path = Path::new(dir).join("drawbar.csv");
    if Path::new(dir).is_dir() && !path.exists() {
        return Err(Error::Argument(format!(
            "compare {arg}: {dir} holds no drawbar.csv; allowed a folder `rutgrid drawbar --out` wrote"
        )));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::Io {
        path: path.clone(),
        source: e,
    })?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let bad = |why: String| Error::Argument(format!("{}: {why}", path.display()));
    let header = r.headers().map_err(|e| bad(e.to_string()))?.clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| bad(format!("no {name} column (not a drawbar.csv)")))
    };
    let (ci, cd, cn) = (col("slip")?, col(metric.column())?, col("normal_N")?);
    let mut points = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let get = |c: usize| -> Result<f64, Error> {
            rec.get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "row {}: {} = {:?} is not a finite number",
                        points.len() + 1,
                        &header[c],
                        rec.get(c).unwrap_or_default()
                    ))
                })
        };
        points.push((get(ci)?, n * get(cd)?, n * get(cn)?));
    }
    if points.is_empty() {
        return Err(bad("no rows".into()));
    }
    let label = Path::new(dir)
        .file_name()
        .map_or_else(|| dir.to_string(), |s| s.to_string_lossy().into_owned());
    Ok(Side {
        label: format!("{label} (×{n})"),
        points,
    })
}

/// Write `compare.csv` and `compare.png` into `out`; returns the verdict line. At each
/// slip both have, the leader X's margin over the other Y is X/Y − 1 ((X − Y)/|Y|, the
/// same for positive pulls): B/A − 1 where B pulls more, A/B − 1 where A does. Slips where
/// both pulls are below [`NEGLIGIBLE_PULL`] of the heavier vehicle's weight are left out of
/// the average, and the table's `compared` column says which.
pub fn compare(a: &Side, b: &Side, metric: Metric, out: &Path) -> Result<String, Error> {
    let col = metric.column();
    let mut t = Table::new(&[
        "slip".to_string(),
        format!("A_{col} ({})", a.label),
        format!("B_{col} ({})", b.label),
        "A_minus_B_N".into(),
        "A_over_B_minus_1".into(),
        "B_over_A_minus_1".into(),
        "compared".into(),
    ]);
    let margin = |x: f64, y: f64| {
        if y.abs() > 1e-9 {
            (x - y) / y.abs()
        } else {
            f64::NAN
        }
    };
    let mut rel = Vec::new();
    for &(i, da, wa) in &a.points {
        let Some(&(_, db, wb)) = b.points.iter().find(|(j, ..)| (j - i).abs() < 1e-6) else {
            continue;
        };
        let floor = NEGLIGIBLE_PULL * wa.abs().max(wb.abs());
        let compared = da.abs().max(db.abs()) >= floor;
        if compared {
            rel.push((i, da, db));
        }
        t.row(&[
            i,
            da,
            db,
            da - db,
            margin(da, db),
            margin(db, da),
            compared as u8 as f64,
        ]);
    }
    if rel.is_empty() {
        return Err(Error::Argument(format!(
            "compare: the two drawbar results share no slip where either {col} reaches {} % of the weight",
            NEGLIGIBLE_PULL * 100.0
        )));
    }
    t.save(&out.join("compare.csv"))?;
    let panel = Panel {
        title: format!(
            "drawbar pull of the whole vehicle ({col}): {} vs {}",
            a.label, b.label
        ),
        x_label: "slip [-]".into(),
        y_label: "drawbar pull [N]".into(),
        series: vec![
            (
                a.label.clone(),
                a.points.iter().map(|p| (p.0, p.1)).collect(),
            ),
            (
                b.label.clone(),
                b.points.iter().map(|p| (p.0, p.1)).collect(),
            ),
        ],
        ..Default::default()
    };
    write_plot_png(&out.join("compare.png"), 1200, 800, &[panel])?;
    let left_out = left_out(a, b, &rel);
    let (first, last) = (rel[0].0, rel[rel.len() - 1].0);
    // The same pull at every slip (a result against itself, or two that agree to the
    // last digit): no leader to name.
    if rel.iter().all(|r| r.1 == r.2) {
        return Ok(format!(
            "{} and {} pull the same at every slip compared ({first:.2}…{last:.2}, {col}){left_out}",
            a.label, b.label
        ));
    }
    // The leader over the compared slips: the larger total pull.
    let (sa, sb): (f64, f64) = rel.iter().fold((0.0, 0.0), |(x, y), r| (x + r.1, y + r.2));
    let a_leads = sa >= sb;
    let (more, less, name) = if a_leads {
        (&a.label, &b.label, "A/B − 1")
    } else {
        (&b.label, &a.label, "B/A − 1")
    };
    let m: Vec<(f64, f64)> = rel
        .iter()
        .map(|&(i, da, db)| {
            (
                i,
                if a_leads {
                    margin(da, db)
                } else {
                    margin(db, da)
                },
            )
        })
        .filter(|r| r.1.is_finite())
        .collect();
    let lo = m.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let hi = m.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
    let mean = m.iter().map(|r| r.1).sum::<f64>() / m.len().max(1) as f64;
    let every = if lo >= 0.0 {
        "at every slip compared"
    } else {
        "on average (the lead changes with slip)"
    };
    Ok(format!(
        "{more} pulls more than {less} {every}: {name} = {:+.1} % on average ({:+.1} … {:+.1} % over slips {first:.2}…{last:.2}, {col}){left_out}",
        100.0 * mean,
        100.0 * lo,
        100.0 * hi,
    ))
}

/// ", slips … left out (both pulls below 1 % of the weight)" for the shared slips not
/// compared, else "".
fn left_out(a: &Side, b: &Side, rel: &[(f64, f64, f64)]) -> String {
    let out: Vec<String> = a
        .points
        .iter()
        .filter(|(i, ..)| b.points.iter().any(|(j, ..)| (j - i).abs() < 1e-6))
        .filter(|(i, ..)| !rel.iter().any(|r| (r.0 - i).abs() < 1e-6))
        .map(|(i, ..)| format!("{i}"))
        .collect();
    if out.is_empty() {
        String::new()
    } else {
        format!(
            "; slips {} left out (both pulls below {} % of the weight)",
            out.join(", "),
            NEGLIGIBLE_PULL * 100.0
        )
    }
}
