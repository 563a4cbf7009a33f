//! Plots a reader takes in at a glance: legends beside the axes (inside the picture,
//! outside every plotting rectangle), mirror-image tracks drawn once as "left = right",
//! the grid's forces and the estimators in panels of their own, the settle phase shaded.

use rutgrid::output::line_plot::{draw_plot, LEGEND_W};
use rutgrid::output::plots::{drawn_tracks, timeseries_panels};

const TRACKS: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

/// A vehicle time series from t = −1 s: every per-track column a smooth function of t;
/// the right tracks equal the left ones times (1 + `asym`).
fn series(asym: f64) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut h: Vec<String> = [
        "t_s",
        "vx_mps",
        "body.pitch_deg",
        "R_internal_N",
        "R_water_N",
        "drawbar_pull_estimate_N",
        "drawbar_pull_N",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let cols = [
        "slip",
        "sinkage_front_m",
        "sinkage_rear_m",
        "pitch_deg",
        "thrust_N",
        "R_grid_N",
        "R_compaction_N",
        "R_bulldozing_N",
    ];
    for t in TRACKS {
        for c in cols {
            h.push(format!("{t}.{c}"));
        }
    }
    let rows = (0..60)
        .map(|k| {
            let t = -1.0 + k as f64 * 0.1;
            let mut r = vec![
                t,
                0.4 * t.max(0.0),
                1.0,
                300.0,
                50.0,
                -20000.0 * t.max(0.0),
                100.0,
            ];
            for tr in TRACKS {
                let f = if tr.ends_with("right") {
                    1.0 + asym
                } else {
                    1.0
                };
                let rear = if tr.starts_with("rear") { 1.2 } else { 1.0 };
                for (j, _) in cols.iter().enumerate() {
                    r.push(f * rear * (1.0 + j as f64) * (0.5 + 0.5 * (t + j as f64).sin()));
                }
            }
            r
        })
        .collect();
    (h, rows)
}

fn tracks() -> Vec<String> {
    TRACKS.iter().map(|s| s.to_string()).collect()
}

#[test]
fn legends_are_inside_the_picture_and_outside_every_plot() {
    let (h, rows) = series(0.05);
    let panels = timeseries_panels(&h, &rows, &tracks());
    let (w, ht) = (1500u32, 1900u32);
    let (buf, rects) = draw_plot(w, ht, &panels).unwrap();
    assert_eq!(rects.len(), panels.len());
    for (k, r) in rects.iter().enumerate() {
        let l = r.legend;
        assert!(
            l[0] >= 0 && l[1] >= 0 && l[2] <= w as i32 && l[3] <= ht as i32,
            "legend {k} {l:?}"
        );
        assert!(l[2] > l[0] && l[3] > l[1], "legend {k} is empty");
        assert!(
            l[0] >= (w - LEGEND_W) as i32,
            "legend {k} not in the right column"
        );
        for (j, o) in rects.iter().enumerate() {
            let p = o.plot;
            let overlap = l[0] < p[2] && p[0] < l[2] && l[1] < p[3] && p[1] < l[3];
            assert!(!overlap, "legend {k} {l:?} over plot {j} {p:?}");
        }
        // The legend was drawn: its box holds dark text pixels.
        let dark = (l[1]..l[3])
            .flat_map(|y| (l[0]..l[2]).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = ((y as u32 * w + x as u32) * 3) as usize;
                buf[i] < 80 && buf[i + 1] < 80 && buf[i + 2] < 80
            })
            .count();
        assert!(dark > 50, "legend {k}: {dark} dark pixels");
    }
    // The settle phase (t < 0) is shaded: a pixel inside the first panel's plot near its
    // left edge is grey, one near its right edge white (no curve at the very top).
    let p = rects[0].plot;
    let px = |x: i32, y: i32| {
        let i = ((y as u32 * w + x as u32) * 3) as usize;
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    let y = p[1] + (p[3] - p[1]) / 6;
    let left = px(p[0] + 40, y);
    assert!(
        left[0] < 245 && left[0] > 150 && left[0] == left[1],
        "{left:?}"
    );
}

#[test]
fn mirror_image_tracks_are_drawn_once() {
    let (h, rows) = series(0.0);
    let d = drawn_tracks(&h, &rows, &tracks());
    assert_eq!(
        d,
        vec![
            ("front_left".to_string(), "front (left = right)".to_string()),
            ("rear_left".to_string(), "rear (left = right)".to_string())
        ]
    );
    let panels = timeseries_panels(&h, &rows, &tracks());
    let slip = panels.iter().find(|p| p.title.starts_with("slip")).unwrap();
    let names: Vec<&str> = slip.series.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["front (left = right)", "rear (left = right)"]);
    // 0.5 % apart: within a line's width, merged; 5 % apart: both drawn.
    assert_eq!(drawn_tracks(&h, &series(0.005).1, &tracks()).len(), 2);
    let (h, rows) = series(0.05);
    assert_eq!(drawn_tracks(&h, &rows, &tracks()).len(), 4);
}

#[test]
fn grid_forces_and_estimators_have_their_own_panels() {
    let (h, rows) = series(0.05);
    let panels = timeseries_panels(&h, &rows, &tracks());
    let grid = panels
        .iter()
        .find(|p| p.title.contains("the grid's"))
        .unwrap();
    let est = panels
        .iter()
        .find(|p| p.title.contains("estimators"))
        .unwrap();
    let gn: Vec<&str> = grid.series.iter().map(|(n, _)| n.as_str()).collect();
    let en: Vec<&str> = est.series.iter().map(|(n, _)| n.as_str()).collect();
    assert!(
        gn.contains(&"drawbar pull") && !gn.iter().any(|n| n.contains("compaction")),
        "{gn:?}"
    );
    assert!(
        en.contains(&"drawbar pull, estimated") && !en.iter().any(|n| n.contains("thrust")),
        "{en:?}"
    );
    assert!(
        panels.iter().all(|p| p.shade.is_some()),
        "the settle phase is shaded in every panel"
    );
}

/// Mirror images are judged per panel: tracks whose slips agree are merged in the slip
/// panel even when their thrusts ripple apart (and are drawn apart in the force panel).
#[test]
fn mirror_images_are_judged_per_panel() {
    let (h, mut rows) = series(0.0);
    let c = h.iter().position(|x| x == "front_right.thrust_N").unwrap();
    for (k, r) in rows.iter_mut().enumerate() {
        r[c] *= 1.0 + 0.1 * (k % 2) as f64;
    }
    let panels = timeseries_panels(&h, &rows, &tracks());
    let names = |title: &str| -> Vec<String> {
        panels
            .iter()
            .find(|p| p.title.contains(title))
            .unwrap()
            .series
            .iter()
            .map(|(n, _)| n.clone())
            .collect()
    };
    assert_eq!(
        names("slip"),
        ["front (left = right)", "rear (left = right)"]
    );
    let grid = names("the grid's");
    assert!(
        grid.contains(&"front_left thrust".to_string())
            && grid.contains(&"front_right thrust".to_string()),
        "{grid:?}"
    );
    assert!(
        grid.contains(&"rear (left = right) thrust".to_string()),
        "{grid:?}"
    );
}

/// A standing belt's slip (written 0: no belt speed to divide by) and a slip past ±1 are
/// gaps in the slip panel, and a gap is drawn as one: no segment joins the points on its
/// two sides.
#[test]
fn a_standing_belts_slip_is_a_gap_in_the_line() {
    let h: Vec<String> = ["t_s", "left.slip", "left.power_W", "left.torque_Nm"]
        .map(String::from)
        .to_vec();
    // Belt standing (power 0 at a torque) from t = 2 to 4 s, slip 3 at t = 6 s, an idle
    // track (no torque, no power) at t = 8 s.
    let rows: Vec<Vec<f64>> = (0..10)
        .map(|k| {
            let t = k as f64;
            let stands = (2.0..=4.0).contains(&t);
            let slip = if stands {
                0.0
            } else if k == 6 {
                3.0
            } else {
                0.1
            };
            let (power, torque) = match k {
                _ if stands => (-0.0, -700.0),
                8 => (0.0, 0.0),
                _ => (50.0, 500.0),
            };
            vec![t, slip, power, torque]
        })
        .collect();
    let panels = timeseries_panels(&h, &rows, &["left".to_string()]);
    let slip = panels.iter().find(|p| p.title.starts_with("slip")).unwrap();
    let pts = &slip.series[0].1;
    let drawn: Vec<bool> = pts.iter().map(|q| q.1.is_finite()).collect();
    assert_eq!(
        drawn,
        [true, true, false, false, false, true, false, true, true, true]
    );
    // Drawn alone: the points at t = 1 and t = 5 differ in height, so a segment between
    // them would cross the plot's middle column (t = 3 of 0…6 in the middle of the range).
    let gap = rutgrid::output::line_plot::Panel {
        series: vec![(
            "left".into(),
            vec![
                (0.0, 0.0),
                (1.0, 0.0),
                (3.0, f64::NAN),
                (5.0, 1.0),
                (6.0, 1.0),
            ],
        )],
        shade: None,
        ..slip.clone()
    };
    let (w, ht) = (800u32, 400u32);
    let (buf, rects) = draw_plot(w, ht, std::slice::from_ref(&gap)).unwrap();
    let p = rects[0].plot;
    let (r, g, b) = rutgrid::output::line_plot::SERIES_COLOURS[0];
    let coloured = |x: i32| {
        (p[1]..p[3]).any(|y| {
            let i = ((y as u32 * w + x as u32) * 3) as usize;
            buf[i..i + 3] == [r, g, b]
        })
    };
    let mid = (p[0] + p[2]) / 2;
    assert!(!coloured(mid), "a segment crosses the gap");
    assert!(
        coloured(p[0] + (p[2] - p[0]) / 12),
        "the line before the gap"
    );
}
