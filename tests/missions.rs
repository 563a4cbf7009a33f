//! Missions (docs/guide.md, "Missions"; docs/physics.md, "Motors" and "Soils that vary"):
//! the path-following driver on a straight line and round a headland, the motor's
//! torque–speed envelope on firm and on weakening soil, soils side by side, a stiff layer,
//! c growing with depth, the GPU path against its twin on a map with layers, the field
//! scene at a coarse grid and a mission that stalls. Runs the binary on the default adapter (and `--adapter cpu`).

mod common;

use common::csv_text;
use std::path::{Path, PathBuf};
use std::process::Command;

fn file(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn out_dir(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rutgrid-missions-{tag}-{}", std::process::id()))
}

/// `rutgrid CMD SCENE --out DIR --quiet ARGS…`: the out folder; panics unless it succeeds.
fn rutgrid(cmd: &str, scene: &str, tag: &str, args: &[&str]) -> PathBuf {
    let out = out_dir(tag);
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args([cmd, &file(scene), "--out", out.to_str().unwrap(), "--quiet"])
        .args(args)
        .output()
        .expect("run rutgrid");
    assert!(
        o.status.success(),
        "{tag}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// The time series as (header, rows of numbers).
fn series(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let (h, rows) = csv_text(&out.join("timeseries.csv"));
    let rows = rows
        .iter()
        .map(|r| r.iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

const CARRIER: &str = "tests/scenes/firm_carrier_path.toml";

#[test]
fn a_straight_path_started_1_m_off_converges_and_the_mission_completes() {
    let out = rutgrid("run", CARRIER, "straight", &[]);
    let (h, rows) = series(&out);
    let (x, cte) = (col(&h, "x_m"), col(&h, "path.cross_track_m"));
    // Within 10 cm of the line from 8 m on (the driver's lookahead is one track length,
    // 1.85 m; the overshoot of a 1 m offset dies out within about four lookaheads).
    for r in rows.iter().filter(|r| r[x] > 8.0) {
        assert!(
            r[cte].abs() < 0.1,
            "cross-track {} m at x = {}",
            r[cte],
            r[x]
        );
    }
    let s = summary(&out);
    assert_eq!(s["mission"]["status"], "completed", "{s}");
    let end = s["mission"]["at"]["x_m"].as_f64().unwrap();
    assert!((end - 16.0).abs() < 0.2, "stopped at x = {end}");
    // 16 m at 0.5 m/s ramped at 0.1 m/s², done 5 cm short: 36 s by hand (src/path.rs); the
    // crawler, slipping and started 1 m off the line, takes longer, but not by a tenth.
    let least = s["mission"]["least_time_s"].as_f64().unwrap();
    assert!((least - 36.0).abs() < 1e-4, "{least}");
    let t = s["mission"]["at"]["t_s"].as_f64().unwrap();
    assert!(t > least && t < 1.1 * least, "{t} s against {least} s");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn a_headland_half_circle_is_driven_at_its_radius() {
    let out = rutgrid(
        "run",
        CARRIER,
        "uturn",
        &[
            "--unset",
            "vehicle.path.waypoints",
            "--set",
            "vehicle.path.lanes={origin_m=[0.0,0.0],length_m=8.0,spacing_m=4.0,count=2}",
            "--set",
            "vehicle.start_m=[0.0,0.0]",
            "--set",
            "sim.duration_s=60",
        ],
    );
    let (h, rows) = series(&out);
    let (cte, yaw, radius) = (
        col(&h, "path.cross_track_m"),
        col(&h, "yaw_deg"),
        col(&h, "turn_radius_m"),
    );
    // Firm sand: within 25 cm of the path everywhere, the 2 m half circle included.
    let worst = rows.iter().map(|r| r[cte].abs()).fold(0.0, f64::max);
    assert!(worst < 0.25, "worst cross-track error {worst} m");
    // Mid-turn (heading 45°…135°) the CG's path radius is the lanes' 2 m within 10 %.
    let mid: Vec<f64> = rows
        .iter()
        .filter(|r| r[yaw] > 45.0 && r[yaw] < 135.0)
        .map(|r| r[radius])
        .collect();
    assert!(mid.len() > 10);
    let mean = mid.iter().sum::<f64>() / mid.len() as f64;
    assert!((mean - 2.0).abs() < 0.2, "turn radius {mean} m");
    assert_eq!(summary(&out)["mission"]["status"], "completed");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn a_right_angle_is_rounded_by_pure_pursuit_or_turned_in_place() {
    let corner = |tag: &str, pivot_above: &str| {
        let out = rutgrid(
            "run",
            CARRIER,
            tag,
            &[
                "--set",
                "vehicle.path.waypoints=[[0.0,0.0],[8.0,0.0],[8.0,6.0]]",
                "--set",
                "vehicle.start_m=[0.0,0.0]",
                "--set",
                &format!("vehicle.path.pivot_above_deg={pivot_above}"),
                "--set",
                "sim.duration_s=80",
            ],
        );
        let (h, rows) = series(&out);
        let (t, cte, state, yaw) = (
            col(&h, "t_s"),
            col(&h, "path.cross_track_m"),
            col(&h, "mission.state"),
            col(&h, "yaw_deg"),
        );
        let run: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] > 0.0).collect();
        let worst = run.iter().map(|r| r[cte].abs()).fold(0.0, f64::max);
        let pivoted = run.iter().any(|r| r[state] == 1.0);
        let last_yaw = run.last().unwrap()[yaw];
        assert_eq!(summary(&out)["mission"]["status"], "completed", "{tag}");
        // Each leg is a lane of lanes.csv: 8 m then 6 m along the path, and a turn in place
        // is in neither leg's rows (its slips, near ±1, would swamp the leg's).
        let (lh, legs) = csv_text(&out.join("lanes.csv"));
        assert_eq!(legs.len(), 2, "{tag}: {legs:?}");
        let turning = run.iter().filter(|r| r[state] == 1.0).count();
        for (leg, want_m) in legs.iter().zip([8.0, 6.0]) {
            let get = |name: &str| -> f64 { leg[col(&lh, name)].parse().unwrap() };
            let d = get("distance_m");
            assert!(
                d > want_m - 1.0 && d <= want_m + 0.05,
                "{tag}: leg of {d} m"
            );
            for side in ["left", "right"] {
                let slip = get(&format!("{side}.slip"));
                assert!(slip.abs() < 0.2, "{tag}: {side} slip {slip}");
            }
        }
        let leg_rows: f64 = legs
            .iter()
            .map(|l| l[col(&lh, "rows")].parse::<f64>().unwrap())
            .sum();
        assert_eq!(
            leg_rows as usize + turning,
            run.len(),
            "{tag}: every other row a leg's"
        );
        std::fs::remove_dir_all(out).ok();
        (worst, pivoted, last_yaw)
    };
    // Rounded: the goal point runs round the corner one lookahead (1.85 m) ahead, so the
    // path is cut by less than the chord's distance from the corner, ℓ/(2√2) = 0.65 m.
    let (worst, pivoted, yaw) = corner("rounded", "120");
    assert!(!pivoted && worst < 0.5, "rounded corner: worst {worst} m");
    assert!((yaw - 90.0).abs() < 3.0, "heading {yaw}°");
    // Turned in place: the carrier stops on the corner, turns and drives on; off the path by
    // no more than its stopping error.
    let (worst, pivoted, yaw) = corner("pivot", "60");
    assert!(pivoted && worst < 0.1, "pivot: worst {worst} m");
    assert!((yaw - 90.0).abs() < 3.0, "heading {yaw}°");
}

#[test]
fn the_motor_gives_full_torque_to_base_speed_then_full_power() {
    let out = rutgrid(
        "run",
        CARRIER,
        "motor",
        &[
            "--unset",
            "vehicle.path",
            "--set",
            "vehicle.drive={left=[[0.0,0.5,0.0,240.0]]}",
            "--set",
            "vehicle.motor={max_torque_nm=300.0,base_speed_dps=60.0}",
            "--set",
            "sim.duration_s=12",
        ],
    );
    let (h, rows) = series(&out);
    let (t, w, tq, pw, vx) = (
        col(&h, "t_s"),
        col(&h, "left.sprocket_dps"),
        col(&h, "left.motor_torque_Nm"),
        col(&h, "left.motor_power_W"),
        col(&h, "vx_mps"),
    );
    let limit = 300.0 * 60f64.to_radians();
    let run: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] > 0.05).collect();
    // Commanded 240 °/s: below the base speed the motor gives its 300 N·m…
    let low: Vec<_> = run.iter().filter(|r| r[w] < 55.0).collect();
    assert!(!low.is_empty());
    for r in &low {
        assert!(
            (r[tq] - 300.0).abs() < 1.0,
            "torque {} at {} deg/s",
            r[tq],
            r[w]
        );
    }
    // …above it its power limit. The belt rings a little against the stiff sand's shear
    // (a row's power is the torque set at the step's start times the speed at its end):
    // nine rows in ten within 5 % of the limit, their mean within 2 %.
    let high: Vec<_> = run.iter().filter(|r| r[w] > 66.0).collect();
    assert!(high.len() > 50);
    let mut near = 0;
    for r in &high {
        assert!(r[tq] <= 300.0 + 1e-3);
        near += ((r[pw] - limit).abs() < 0.05 * limit) as usize;
    }
    assert!(
        near * 10 >= high.len() * 9,
        "{near} of {} rows within 5 %",
        high.len()
    );
    let mean_power = high.iter().map(|r| r[pw]).sum::<f64>() / high.len() as f64;
    assert!(
        (mean_power - limit).abs() < 0.02 * limit,
        "mean power {mean_power} W"
    );
    // Power-limited, the carrier still gains speed: faster over the last 2 s than at 3–5 s.
    let mean = |a: f64, b: f64| {
        let v: Vec<f64> = run
            .iter()
            .filter(|r| r[t] >= a && r[t] < b)
            .map(|r| r[vx])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(mean(10.0, 12.0) > mean(3.0, 5.0) + 0.05);
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn on_weaker_clay_the_power_limited_crawler_slows_and_slips_more() {
    // The Xia crawler with a 2.5 kW motor per side, commanded past what the power allows.
    let mut last = (f64::MAX, f64::MIN);
    for c in ["5000", "2750", "1750"] {
        let out = rutgrid(
            "run",
            "scenes/xia2023_four_track.toml",
            &format!("weak{c}"),
            &[
                "--set",
                "vehicle.drive={left=[[0.0,1.0,0.0,180.0]]}",
                "--set",
                "vehicle.motor={max_torque_nm=6000.0,base_speed_dps=60.0,power_limit_w=2500.0}",
                "--set",
                "sim.duration_s=15",
                "--set",
                "report.window_s=[10.0,15.0]",
                "--set",
                &format!("soil.c_pa={c}"),
                "--allow-stall",
            ],
        );
        let m = &summary(&out)["mean"];
        let (v, slip) = (
            m["vx_mps"].as_f64().unwrap(),
            m["front_left.slip"].as_f64().unwrap(),
        );
        assert!(
            v < last.0 && slip > last.1,
            "c = {c}: speed {v}, slip {slip} after {last:?}"
        );
        // Slower than commanded: the sprockets turn below the 180 °/s asked for on firm
        // ground (power-limited), or the tracks spin on weak ground.
        last = (v, slip);
        std::fs::remove_dir_all(out).ok();
    }
}

const TWO: &str = "tests/scenes/two_soils_plate.toml";

/// Bekker's static sinkage of a 0.2 m plate at `p` [Pa].
fn bekker(kc: f64, kphi: f64, n: f64, p: f64) -> f64 {
    (p / (kc / 0.2 + kphi)).powf(1.0 / n)
}

fn plate_sinkage(out: &Path) -> f64 {
    summary(out)["phases"][0]["sinkage_m"].as_f64().unwrap()
}

#[test]
fn soils_side_by_side_each_take_their_own_plate_and_share_a_straddling_one() {
    let sand = (102e3, 5301e3, 0.79);
    let clay = (13.19e3, 692.15e3, 0.5);
    for (cx, s) in [("-0.3", sand), ("0.3", clay)] {
        let out = rutgrid(
            "plate",
            TWO,
            &format!("side{cx}"),
            &["--set", &format!("plate.center_m=[{cx},0.0]")],
        );
        let z = plate_sinkage(&out);
        let want = bekker(s.0, s.1, s.2, 40000.0);
        // The plate's bisection stops within 0.1 % of the target pressure.
        assert!((z - want).abs() < 0.01 * want, "x = {cx}: {z} vs {want}");
        std::fs::remove_dir_all(out).ok();
    }
    // Half on each: the sinkage where the area-weighted mean of the two laws is 40 kPa.
    let out = rutgrid(
        "plate",
        TWO,
        "straddle",
        &["--set", "plate.center_m=[0.0,0.0]"],
    );
    let z = plate_sinkage(&out);
    let p = |z: f64, s: (f64, f64, f64)| (s.0 / 0.2 + s.1) * z.powf(s.2);
    let (mut lo, mut hi) = (0.0, 0.1);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if 0.5 * p(m, sand) + 0.5 * p(m, clay) < 40000.0 {
            lo = m
        } else {
            hi = m
        }
    }
    assert!((z - lo).abs() < 0.02 * lo, "straddling: {z} vs {lo}");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn a_stiff_layer_bends_the_plate_curve_where_the_rule_says() {
    // Clay over sand from 3 mm down, pressed to 60 kPa on the clay half.
    let out = rutgrid(
        "plate",
        TWO,
        "layer",
        &[
            "--set",
            "plate.center_m=[0.3,0.0]",
            "--set",
            "plate.targets_pa=[60000.0]",
            "--set",
            "plate.rate_mps=0.002",
            "--set",
            "soils[0].layers=[{top_m=0.003,kc=102e3,kphi=5301e3,n=0.79}]",
        ],
    );
    let (_, rows) = csv_text(&out.join("plate.csv"));
    let (k1, n1) = (13.19e3 / 0.2 + 692.15e3, 0.5);
    let (k2, n2) = (102e3 / 0.2 + 5301e3, 0.79);
    let d = 0.003f64;
    let zs = (k1 * d.powf(n1) / k2).powf(1.0 / n2);
    let rule = |z: f64| {
        if z <= d {
            k1 * z.powf(n1)
        } else {
            k2 * (z - d + zs).powf(n2)
        }
    };
    let mut below = 0;
    for r in &rows {
        let (z, p): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        if z > 2e-4 {
            // The plate's cells straddle no boundary (a rigid plate): the rule to 0.5 %.
            assert!(
                (p - rule(z)).abs() < 0.005 * rule(z) + 1.0,
                "z {z}: {p} vs {}",
                rule(z)
            );
            below += (z > d) as usize;
        }
    }
    assert!(below > 3, "the plate reached the layer");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn the_gpu_path_matches_its_twin_on_a_soil_map_with_layers_and_c_growing_with_depth() {
    let args = [
        "--set",
        "plate.center_m=[0.02,0.0]",
        "--set",
        "soils[0].layers=[{top_m=0.002,kc=102e3,kphi=5301e3,n=0.79,c_pa=3000.0}]",
        "--set",
        "soil.c_gradient_pa_m=20000.0",
    ];
    let gpu = rutgrid("plate", TWO, "twin-gpu", &args);
    let mut cpu_args = args.to_vec();
    cpu_args.extend(["--adapter", "cpu"]);
    let cpu = rutgrid("plate", TWO, "twin-cpu", &cpu_args);
    let (_, a) = csv_text(&gpu.join("plate.csv"));
    let (_, b) = csv_text(&cpu.join("plate.csv"));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        for (u, v) in x.iter().zip(y) {
            let (u, v): (f64, f64) = (u.parse().unwrap(), v.parse().unwrap());
            assert!(
                (u - v).abs() <= 1e-5 * u.abs().max(v.abs()) + 1e-9,
                "{u} vs {v}"
            );
        }
    }
    std::fs::remove_dir_all(gpu).ok();
    std::fs::remove_dir_all(cpu).ok();
}

#[test]
fn the_field_scene_runs_its_lanes_at_a_coarse_grid() {
    let out = rutgrid(
        "run",
        "scenes/nodule_field_lanes.toml",
        "field",
        &[
            "--set",
            "terrain.cell_m=0.04",
            "--set",
            "vehicle.path.lanes.length_m=6.0",
            "--set",
            "vehicle.path.lanes.count=2",
        ],
    );
    assert_eq!(summary(&out)["mission"]["status"], "completed");
    let f: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("field.json")).unwrap()).unwrap();
    assert!(f["disturbed_area_m2"].as_f64().unwrap() > 2.0 * 6.0 * 2.0 * 0.8 * 0.8);
    assert!(f["rut_m3"].as_f64().unwrap() > 0.0);
    let (h, lanes) = csv_text(&out.join("lanes.csv"));
    assert_eq!(h[0], "lane");
    assert_eq!(lanes.len(), 2);
    // Each lane's middle three fifths: fewer rows than the lane, some, and slips near the
    // lane's own.
    for lane in &lanes {
        let get = |name: &str| -> f64 { lane[col(&h, name)].parse().unwrap() };
        let (all, mid) = (get("rows"), get("mid.rows"));
        assert!(mid > 0.4 * all && mid < 0.8 * all, "{mid} of {all} rows");
        for side in ["left", "right"] {
            let s = get(&format!("mid.{side}.slip"));
            assert!(s.is_finite() && s.abs() < 0.5, "{side} {s}");
        }
    }
    assert!(out.join("rut.png").exists());
    std::fs::remove_dir_all(out).ok();
}

/// A headland turn must not leave the crawler surging (the shear a state of the cells,
/// docs/physics.md "Shear as a state"): at the field scene's own step (16.7 ms), 2 cm, the
/// lane after a turn slips as the first lane does, within 1.3× (the mean of its two sides;
/// each side within 1.5×), and its thrust varies from row to row by under 10 % of its
/// mean (RMS of the row-to-row change). Measured (CPU twin): 0.0087 against 0.0094 (left
/// 1.24×, right 0.62×: the near track runs beside the last lane's berm), 4.1 % and 6.1 %. With the force
/// along −v_s a 7.69 ms run surged after the turn (slip 3.9 %, thrust ±114 % of its mean)
/// and the scene ran at 5 ms.
#[test]
fn the_lane_after_a_turn_runs_as_steadily_as_the_first() {
    let out = rutgrid(
        "run",
        "scenes/nodule_field_lanes.toml",
        "after-turn",
        &[
            "--set",
            "vehicle.path.lanes.count=2",
            "--set",
            "vehicle.path.lanes.spacing_m=3.0",
            "--set",
            "vehicle.path.lanes.length_m=16.0",
            "--set",
            "terrain.size_m=[26.0,8.0]",
        ],
    );
    let (h, lanes) = csv_text(&out.join("lanes.csv"));
    let mid = |lane: usize, side: &str| -> f64 {
        lanes[lane][col(&h, &format!("mid.{side}.slip"))]
            .parse()
            .unwrap()
    };
    let first = 0.5 * (mid(0, "left") + mid(0, "right"));
    let second = 0.5 * (mid(1, "left") + mid(1, "right"));
    assert!(first > 0.0 && second > 0.0);
    assert!(second < 1.3 * first, "lane 2 {second} vs lane 1 {first}");
    for side in ["left", "right"] {
        assert!(
            mid(1, side) < 1.5 * first,
            "{side}: {} vs {first}",
            mid(1, side)
        );
    }
    let (h, rows) = series(&out);
    let (lane, x) = (col(&h, "path.lane"), col(&h, "x_m"));
    for side in ["left", "right"] {
        let thrust = col(&h, &format!("{side}.thrust_N"));
        let on: Vec<f64> = rows
            .iter()
            .filter(|r| r[lane] == 2.0 && r[x] > 4.0 && r[x] < 12.0)
            .map(|r| r[thrust])
            .collect();
        let mean = on.iter().sum::<f64>() / on.len() as f64;
        let rms = (on.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>()
            / (on.len() - 1) as f64)
            .sqrt();
        assert!(
            on.len() > 20 && rms < 0.1 * mean,
            "{side} thrust {mean}, row to row {rms} over {} rows",
            on.len()
        );
    }
    std::fs::remove_dir_all(out).ok();
}

/// Stuck is an outcome: the field crawler sent up a 12° plane of its clay spins its tracks
/// in place; the mission ends `stalled at x, y, t` in summary.json, stderr and the time
/// series' last row (`mission.state` 3), with the field's outputs written; the run exits
/// non-zero unless `--allow-stall`.
#[test]
fn a_crawler_that_cannot_climb_ends_its_mission_stalled_where_it_stuck() {
    let run = |tag: &str, extra: &[&str]| {
        let out = out_dir(tag);
        let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args(["run", &file("scenes/nodule_field_lanes.toml"), "--out"])
            .arg(&out)
            .arg("--quiet")
            .args([
                "--set",
                "terrain.cell_m=0.04",
                "--set",
                "vehicle.path.lanes.length_m=10.0",
                "--set",
                "vehicle.path.lanes.count=1",
                "--set",
                "terrain.surface=plane",
                "--set",
                "terrain.slope_x_deg=12",
            ])
            .args(extra)
            .output()
            .expect("run rutgrid");
        (o, out)
    };
    let (o, out) = run("stall", &[]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "a stalled mission exits non-zero");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(": stalled at x = ") && err.contains("--allow-stall"),
        "{err}"
    );
    let s = summary(&out);
    let m = &s["mission"];
    assert_eq!(m["status"], "stalled", "{s}");
    assert_eq!(s["status"], "stalled");
    assert!(s["stall"].as_str().unwrap().starts_with("stalled at x = "));
    let (x, t) = (
        m["at"]["x_m"].as_f64().unwrap(),
        m["at"]["t_s"].as_f64().unwrap(),
    );
    // Stuck near the start, long before the 10 m lane's end.
    assert!(m["progress_m"].as_f64().unwrap() < 1.0 && x < 1.0, "{m}");
    let (h, rows) = series(&out);
    let last = rows.last().unwrap();
    assert_eq!(last[col(&h, "mission.state")], 3.0);
    assert!(
        (last[col(&h, "t_s")] - t).abs() < 1e-3,
        "{} vs {t}",
        last[0]
    );
    assert!((last[col(&h, "x_m")] - x).abs() < 1e-3);
    for f in ["field.json", "lanes.csv", "rut.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&out).ok();
    let (o, out) = run("stall-allowed", &["--allow-stall"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&out)["mission"]["status"], "stalled");
    std::fs::remove_dir_all(&out).ok();
    // An animation cut at its frame limit is said before the stall's error (300 frames of
    // one 16.7 ms step reach 5 s; the stall is found at 6 s), and the run still fails.
    let gif = out_dir("stall-animated").with_extension("gif");
    let g = gif.to_str().unwrap();
    let (o, out) = run(
        "stall-animated",
        &["--animate", g, "--animate-every", "0.01"],
    );
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("warning: --animate ") && lines[0].contains("stops at its 300 frames"),
        "{err}"
    );
    assert!(lines[1].contains(": stalled at x = "), "{err}");
    std::fs::remove_dir_all(&out).ok();
    std::fs::remove_file(gif).ok();
}

#[test]
fn a_vehicle_crossing_a_soft_patch_sinks_there_and_the_map_shows_the_patch() {
    // The carrier's straight path over LETE sand with a soft patch across it from x = 6 m
    // to 10 m: Wong's Rubicon sandy loam with kφ lowered from 752 to 200 kN/m^(n+2), so that
    // Bekker's static sinkage under the carrier's 9.2 kPa (8.4 mm) stands well clear of the
    // sand's (0.3 mm) and of what the 4 cm grid adds under a firm track (about 1 mm; on the
    // loam itself, 1.2 mm, the two sinkages differed by 1.04–1.15× with the adapter and the
    // shear update).
    let out = rutgrid(
        "run",
        CARRIER,
        "patch",
        &[
            "--set",
            "vehicle.start_m=[0.0,0.0]",
            "--set",
            "soils=[{kc=6.9e3,kphi=200e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
            "--set",
            "soil_map={polygons=[{soil=1,points=[[6.0,-8.0],[10.0,-8.0],[10.0,8.0],[6.0,8.0]]}]}",
            "--map",
            "soil",
            "--export",
            "npy",
        ],
    );
    let (h, rows) = series(&out);
    let (x, sink) = (col(&h, "x_m"), col(&h, "left.sinkage_rear_m"));
    let mean = |a: f64, b: f64| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r[x] > a && r[x] < b)
            .map(|r| r[sink])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (sand, clay) = (mean(2.0, 5.0), mean(7.5, 9.5));
    // Under the same 9 kPa the patch's weaker law lets the tracks sink deeper: measured
    // 11.2 mm against 1.4 mm (lavapipe and the CPU twin).
    assert!(
        clay > 4.0 * sand && clay > 0.008,
        "sinkage on sand {sand} m, on the patch {clay} m"
    );
    assert_eq!(summary(&out)["mission"]["status"], "completed");
    // The soil map: soil 1 on the patch only (every cell, touched or not).
    let png = image::open(out.join("rut.png")).unwrap().to_rgb8();
    assert!(png.width() > 100);
    // soil.npy: a float32 array, soil 1 on the 4 m × 16 m patch (10 000 cells of 4 cm).
    let npy = std::fs::read(out.join("soil.npy")).expect("soil.npy");
    let header = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    assert!(String::from_utf8_lossy(&npy[10..10 + header]).contains("<f4"));
    let ones = npy[10 + header..]
        .chunks_exact(4)
        .filter(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]) == 1.0)
        .count();
    assert_eq!(ones, 100 * 400, "cells of soil 1");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn a_soil_map_image_is_stretched_over_the_terrain_and_bad_ones_are_refused() {
    let dir = out_dir("image");
    std::fs::create_dir_all(&dir).unwrap();
    // The two-soil plate scene with its polygon replaced by a 2 × 1 px map: soil 0 on the
    // left half, soil 1 on the right.
    let scene = common::two_soils_plate_with_image_map();
    let scene_file = dir.join("scene.toml");
    std::fs::write(&scene_file, scene).unwrap();
    let map = |name: &str, px: [u8; 2]| {
        image::GrayImage::from_raw(2, 1, px.to_vec())
            .unwrap()
            .save(dir.join(name))
            .unwrap();
    };
    map("map.png", [0, 1]);
    let plate = |x: &str| {
        let out = dir.join(format!("out{x}"));
        let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args(["plate", scene_file.to_str().unwrap(), "--out"])
            .arg(&out)
            .args(["--quiet", "--set", &format!("plate.center_m=[{x},0.0]")])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        plate_sinkage(&out)
    };
    let (sand, clay) = (plate("-0.3"), plate("0.3"));
    assert!((sand - bekker(102e3, 5301e3, 0.79, 40000.0)).abs() < 0.01 * sand);
    assert!((clay - bekker(13.19e3, 692.15e3, 0.5, 40000.0)).abs() < 0.01 * clay);
    // A value past the scene's soils, and a 16-bit map, are refused in one line naming the key.
    let refused = |why: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args(["plate", scene_file.to_str().unwrap(), "--out"])
            .arg(dir.join("refused"))
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!o.status.success() && e.lines().count() == 1, "{why}: {e}");
        assert!(e.contains("soil_map.image"), "{why}: {e}");
    };
    map("map.png", [0, 3]);
    refused("pixel value 3 with two soils");
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(2, 1, vec![0, 1])
        .unwrap()
        .save(dir.join("map.png"))
        .unwrap();
    refused("a 16-bit map");
    // A polygon's soil past the scene's soils, as a range (it read "soil: = 5; allowed …").
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(["plate", &file(TWO), "--out"])
        .arg(dir.join("refused"))
        .args([
            "--set",
            "soil_map.polygons=[{soil=5,points=[[0.0,0.0],[1.0,0.0],[1.0,1.0]]}]",
        ])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        !o.status.success()
            && e.trim_end().ends_with("soil_map.polygons[0].soil = 5 is out of range; allowed 1 … 1 (the [[soils]] entries)"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn mission_keys_are_checked_before_the_run() {
    let refuse = |args: &[&str], key: &str| {
        let out = out_dir("keys");
        let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args(["run", &file(CARRIER), "--out", out.to_str().unwrap()])
            .args(args)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(
            !o.status.success() && e.lines().count() == 1,
            "{args:?}: {e}"
        );
        assert!(e.contains(key), "{args:?} should name {key}: {e}");
        assert!(!out.exists(), "{args:?} wrote outputs");
    };
    refuse(&["--unset", "vehicle.path"], "vehicle.drive");
    refuse(
        &["--set", "vehicle.drive={left=[[0.0,1.0,0.0,90.0]]}"],
        "vehicle.drive",
    );
    refuse(
        &[
            "--unset",
            "vehicle.path.waypoints",
            "--set",
            "vehicle.path.lanes={origin_m=[0.0,0.0],length_m=8.0,spacing_m=4.0,count=2,turn_radius_m=2.5}",
        ],
        "vehicle.path.lanes.turn_radius_m = 2.5 is out of range; allowed (0, 2] m, half of vehicle.path.lanes.spacing_m = 4",
    );
    // A spacing out of its own range is named as such, not through the turn radius it
    // halves (it read "turn_radius_m: = -2 is more than half of lanes.spacing_m (-4)").
    refuse(
        &[
            "--unset",
            "vehicle.path.waypoints",
            "--set",
            "vehicle.path.lanes={origin_m=[0.0,0.0],length_m=8.0,spacing_m=-4.0,count=2}",
        ],
        "vehicle.path.lanes.spacing_m = -4 is out of range; allowed (0, 1000]",
    );
    refuse(
        &["--set", "vehicle.path.waypoints=[[0.0,0.0]]"],
        "vehicle.path.waypoints",
    );
    refuse(
        &["--set", "vehicle.path.speed_mps=0"],
        "vehicle.path.speed_mps",
    );
    refuse(
        &[
            "--set",
            "vehicle.motor={max_torque_nm=-1.0,base_speed_dps=60.0}",
        ],
        "vehicle.motor.max_torque_nm",
    );
    refuse(
        &["--set", "soil.layers=[{top_m=0.1},{top_m=0.05}]"],
        "soil.layers[1].top_m",
    );
    refuse(&["--set", "soils=[{kc=1e3,kphi=1e5,n=0.5}]"], "soil_map");
}

/// The LETE rig at 4 cm and 5 % slip with Rubicon sandy loam as soil 1 where `map` says.
fn loam_rig(tag: &str, map: &str) -> PathBuf {
    rutgrid(
        "drawbar",
        "scenes/lete_sand_track.toml",
        tag,
        &[
            "--slip",
            "0.05",
            "--set",
            "terrain.cell_m=0.04",
            "--set",
            "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
            "--set",
            map,
        ],
    )
}

#[test]
fn a_track_straddling_two_soils_feels_their_area_weighted_mix() {
    // The LETE rig track (2 m × 0.5 m, 50 kN) with its right half on Rubicon sandy loam
    // (y < 0), at 5 % slip.
    let out = loam_rig(
        "straddle-track",
        "soil_map={polygons=[{soil=1,points=[[-10.0,-5.0],[10.0,-5.0],[10.0,0.0],[-10.0,0.0]]}]}",
    );
    let (h, rows) = csv_text(&out.join("drawbar.csv"));
    let get = |name: &str| -> f64 { rows[0][col(&h, name)].parse().unwrap() };
    let (z, thrust) = (get("sinkage_rear_m"), get("thrust_N"));
    let (b, l, i) = (0.5f64, 2.0f64, 0.05f64);
    let p = |z: f64, kc: f64, kphi: f64, n: f64| (kc / b + kphi) * z.powf(n);
    // Each half carries its soil's pressure at the common sinkage.
    let (mut lo, mut hi) = (0.0, 0.2);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if 0.5 * p(m, 102e3, 5301e3, 0.79) + 0.5 * p(m, 6.9e3, 752e3, 0.66) < 50e3 {
            lo = m
        } else {
            hi = m
        }
    }
    assert!((z - lo).abs() < 0.005 * lo, "sinkage {z} vs {lo}");
    // J-H thrust per half: (A/2·c + W_half·tan φ)·(1 − K/(iL)·(1 − e^(−iL/K))).
    let half = |c: f64, phi: f64, k: f64, w: f64| {
        (b * l / 2.0 * c + w * phi.to_radians().tan())
            * (1.0 - k / (i * l) * (1.0 - (-i * l / k).exp()))
    };
    let a2 = b * l / 2.0;
    let want = half(1300.0, 31.1, 0.012, p(z, 102e3, 5301e3, 0.79) * a2)
        + half(3700.0, 29.8, 0.025, p(z, 6.9e3, 752e3, 0.66) * a2);
    // The rig's thrust on one soil at this grid is within 0.6 % of its closed form; the
    // boundary's cells add about 1 %.
    assert!(
        (thrust - want).abs() < 0.03 * want,
        "thrust {thrust} vs {want}"
    );
    // The rig's own column is this mix, its halves' pressures scaled to carry the load
    // exactly (measured: within 1.5 % of the grid).
    let (p0, p1) = (p(z, 102e3, 5301e3, 0.79), p(z, 6.9e3, 752e3, 0.66));
    let scale = 50e3 / (a2 * (p0 + p1));
    let column_want =
        half(1300.0, 31.1, 0.012, scale * p0 * a2) + half(3700.0, 29.8, 0.025, scale * p1 * a2);
    let column = get("thrust_closed_form_N");
    assert!(
        (column - column_want).abs() < 1e-4 * column_want,
        "column {column} vs {column_want}"
    );
    assert!(get("thrust_rel_error").abs() < 0.03);
    std::fs::remove_dir_all(out).ok();
}

/// `thrust_closed_form_N` over a soil map takes the soils under the rig where it measures:
/// with the sandy loam over the whole measuring stretch it is the loam's closed form, not
/// `[soil]`'s (13 % apart here); with the boundary crossed during the measurement the grid
/// follows it within 3 % (measured 0.9 %).
#[test]
fn the_rig_s_closed_form_follows_the_soil_map_under_it() {
    let run = |xb: f64, tag: &str| {
        let map = format!(
            "soil_map={{polygons=[{{soil=1,points=[[{xb},-5.0],[10.0,-5.0],[10.0,5.0],[{xb},5.0]]}}]}}"
        );
        let out = loam_rig(tag, &map);
        let (h, rows) = csv_text(&out.join("drawbar.csv"));
        let get = |name: &str| -> f64 { rows[0][col(&h, name)].parse().unwrap() };
        let r = (get("thrust_N"), get("thrust_closed_form_N"));
        std::fs::remove_dir_all(out).ok();
        r
    };
    let (b, l, i, w) = (0.5f64, 2.0f64, 0.05f64, 50e3f64);
    let jh = |c: f64, phi: f64, k: f64| {
        (b * l * c + w * phi.to_radians().tan()) * (1.0 - k / (i * l) * (1.0 - (-i * l / k).exp()))
    };
    // The terrain runs from x = −3.7 m; the rig measures with its centre from 0.42 to 2.42 m.
    let (thrust, column) = run(-1.0, "map-column-loam");
    let loam = jh(3700.0, 29.8, 0.025);
    assert!((column - loam).abs() < 1e-5 * loam, "{column} vs {loam}");
    assert!(
        (thrust - loam).abs() < 0.03 * loam,
        "grid {thrust} vs {loam}"
    );
    assert!((loam - jh(1300.0, 31.1, 0.012)).abs() > 0.1 * loam);
    let (thrust, column) = run(2.4, "map-column-crossing");
    assert!(column > loam && column < jh(1300.0, 31.1, 0.012) * 1.05);
    assert!(
        (thrust - column).abs() < 0.03 * column,
        "grid {thrust} vs {column}"
    );
}

#[test]
fn cohesion_growing_with_depth_raises_the_rig_s_thrust_by_its_closed_form() {
    // The LETE rig track with c(z) = 1.3 kPa + 2 MPa/m·z (steep, so that the few mm of
    // sinkage matter): J-H thrust (A·c(z) + W·tan φ)·(1 − K/(iL)·(1 − e^(−iL/K))) at the
    // rig's sinkage.
    let rig = |tag: &str, gradient: &str| {
        let set = format!("soil.c_gradient_pa_m={gradient}");
        let args = [
            "--slip",
            "0.05",
            "--set",
            "terrain.cell_m=0.04",
            "--set",
            &set,
        ];
        let out = rutgrid("drawbar", "scenes/lete_sand_track.toml", tag, &args);
        let (h, rows) = csv_text(&out.join("drawbar.csv"));
        std::fs::remove_dir_all(out).ok();
        move |name: &str| -> f64 { rows[0][col(&h, name)].parse().unwrap() }
    };
    let get = rig("cz-rig", "2e6");
    let (z, thrust, w) = (get("sinkage_rear_m"), get("thrust_N"), get("normal_N"));
    let (b, l, i, k) = (0.5f64, 2.0f64, 0.05f64, 0.012f64);
    let c = 1300.0 + 2e6 * z;
    let want = (b * l * c + w * 31.1f64.to_radians().tan())
        * (1.0 - k / (i * l) * (1.0 - (-i * l / k).exp()));
    // Measured 1.4 %, as with c constant: the grid's error at 4 cm (0.7 % at 2 cm).
    assert!(
        (thrust - want).abs() < 0.03 * want,
        "thrust {thrust} vs {want}"
    );
    // And c grows the thrust: more than the constant-c closed form by most of c's growth.
    let flat = (b * l * 1300.0 + w * 31.1f64.to_radians().tan())
        * (1.0 - k / (i * l) * (1.0 - (-i * l / k).exp()));
    assert!(
        thrust > flat + 0.8 * (want - flat),
        "{thrust} vs constant-c {flat}"
    );
    // The rig's own closed-form column takes c at its sinkage (with the load for W).
    let column = get("thrust_closed_form_N");
    assert!(
        (column - want).abs() < 1e-3 * want,
        "column {column} vs {want}"
    );
    // The grid misses c(z)'s closed form by what it misses constant c's by: c(z) adds no
    // error of its own (measured: the same 1.4356 % and 1.4354 %).
    let flat_error = rig("flat-c-rig", "0.0")("thrust_rel_error");
    let error = get("thrust_rel_error");
    assert!(error.abs() < 0.03);
    assert!(
        (error - flat_error).abs() < 1e-3,
        "c(z) {error} vs constant c {flat_error}"
    );
}

/// A state saved from a scene with several soils keeps its soil table and its map: loaded,
/// it holds the scene's second soil and the polygon's pixels; `render --map soil` of it
/// draws the run's own soil map pixel for pixel, the patch where the carrier drove (stored
/// tiles, their ids in the cells) and where it did not (virgin tiles, labelled from the map).
#[test]
fn a_state_with_several_soils_keeps_its_soils_and_map() {
    let state = std::env::temp_dir().join(format!("rutgrid-missions-{}.state", std::process::id()));
    let out = rutgrid(
        "run",
        CARRIER,
        "state",
        &[
            "--set",
            "vehicle.start_m=[0.0,0.0]",
            "--set",
            "sim.duration_s=4.0",
            "--set",
            "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
            "--set",
            "soil_map={polygons=[{soil=1,points=[[1.0,-8.0],[9.0,-8.0],[9.0,0.3],[1.0,0.3]]}]}",
            "--map",
            "soil",
            "--save-state",
            state.to_str().unwrap(),
        ],
    );
    let st = rutgrid::output::state::load_state(&state).expect("the state loads");
    assert_eq!(st.soils[0], st.soil);
    assert!(
        (st.soils[1].kc - 6.9e3).abs() < 1e-3,
        "soil 1 kc {}",
        st.soils[1].kc
    );
    let map = st.soil_map.as_ref().expect("the soil map is kept");
    assert!(map.ids.contains(&1) && map.ids.contains(&0));
    let rendered = out.join("soil_from_state.png");
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(["render", state.to_str().unwrap(), "--out"])
        .arg(&rendered)
        .args(["--map", "soil", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = image::open(out.join("rut.png")).unwrap().to_rgba8();
    let b = image::open(&rendered).unwrap().to_rgba8();
    assert_eq!(a.dimensions(), b.dimensions());
    assert!(
        a == b,
        "render --map soil of the state differs from the run's soil map"
    );
    std::fs::remove_file(&state).ok();
    std::fs::remove_dir_all(out).ok();
}

/// Determinism over varying soil: the carrier's path across a patch of a second soil, with
/// a stiff layer 2 cm down and cohesion growing with depth, run twice on the same adapter,
/// writes byte-identical `timeseries.csv` and `field.json`.
#[test]
fn a_mission_over_varying_soil_is_byte_identical_twice() {
    let mut outs = Vec::new();
    for k in 0..2 {
        let out = rutgrid(
            "run",
            CARRIER,
            &format!("det{k}"),
            &[
                "--set",
                "vehicle.start_m=[0.0,0.0]",
                "--set",
                "sim.duration_s=12.0",
                "--set",
                "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
                "--set",
                "soil_map={polygons=[{soil=1,points=[[2.0,-8.0],[5.0,-8.0],[5.0,8.0],[2.0,8.0]]}]}",
                "--set",
                "soil.layers=[{top_m=0.02,kc=1.0e4,kphi=2.0e6,n=0.8}]",
                "--set",
                "soil.c_gradient_pa_m=20000.0",
            ],
        );
        let files: Vec<Vec<u8>> = ["timeseries.csv", "field.json"]
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap())
            .collect();
        std::fs::remove_dir_all(&out).ok();
        outs.push(files);
    }
    assert!(outs[0][0].len() > 10_000);
    assert!(
        outs[0][0] == outs[1][0],
        "timeseries.csv differs between two runs"
    );
    assert!(
        outs[0][1] == outs[1][1],
        "field.json differs between two runs"
    );
}

/// A GIF's frame count.
fn gif_frames(path: &Path) -> usize {
    use image::AnimationDecoder;
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(path).unwrap(),
    ))
    .unwrap();
    dec.into_frames().count()
}

/// A mission's `sim.duration_s` is an upper limit, so `--animate-every` is taken as given:
/// every 0.5 s over a 400 s limit (801 frames planned, once refused) gives a frame every
/// 0.5 s of the mission actually driven; an interval whose frames outrun the 300 allowed
/// stops at 300 and says so, naming one that holds the whole run.
#[test]
fn a_missions_animation_takes_its_interval_and_stops_at_the_frame_limit() {
    let coarse = [
        "--set",
        "terrain.cell_m=0.08",
        "--set",
        "sim.dt_s=0.01",
        "--adapter",
        "cpu",
    ];
    let tag = "animate-every";
    let gif = out_dir(tag).with_extension("gif");
    let g = gif.to_str().unwrap();
    let mut args = vec![
        "--set",
        "sim.duration_s=400",
        "--animate",
        g,
        "--animate-every",
        "0.5",
    ];
    args.extend(coarse);
    let out = rutgrid("run", CARRIER, tag, &args);
    let s = summary(&out);
    assert_eq!(s["mission"]["status"], "completed", "{s}");
    let t_end = s["sim_time_s"].as_f64().unwrap();
    assert!(t_end < 60.0, "{t_end}");
    assert_eq!(gif_frames(&gif), (t_end / 0.5 + 1e-6).floor() as usize + 1);

    // The carrier again into the same folder and GIF, on the coarse grid, with `args`.
    let again = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args(["run", &file(CARRIER), "--out", out.to_str().unwrap()])
            .arg("--quiet")
            .args(["--animate", g])
            .args(args)
            .args(coarse)
            .output()
            .unwrap()
    };
    let o = again(&["--animate-every", "0.08"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(gif_frames(&gif), 300);
    // 300 frames 0.08 s apart: the last at 23.92 s.
    let want = format!("the animation stops at its 300 frames, before t = 24.0 s, and the mission ran to t = {:.1} s", summary(&out)["sim_time_s"].as_f64().unwrap());
    assert!(
        err.starts_with("warning: --animate ") && err.contains(&want),
        "{err}"
    );
    let every: f64 = err
        .split("--animate-every ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(every > 0.08 && every < 0.2, "{err}");
    // The scene's 40 s hold the path's 36 s (src/path.rs works them out by hand).
    assert!(!err.contains("shorter than vehicle.path"), "{err}");
    // summary.json keeps it with the scene's warnings (a stopped run returns no `Done`).
    let notes = summary(&out)["notes"].clone();
    assert!(
        notes
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains(&want)),
        "{notes}"
    );

    // Without --animate-every, a mission's frames span twice its path's least time, 36 s
    // (within its 400 s): 7 200 steps of 10 ms in 299 intervals, 25 steps (0.25 s) apart, so
    // its 36–37 s give about 150 frames. Spread over the 400 s they were 1.34 s apart (28).
    let o = again(&["--set", "sim.duration_s=400"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t_end = summary(&out)["sim_time_s"].as_f64().unwrap();
    assert_eq!(gif_frames(&gif), (t_end / 0.25 + 1e-6).floor() as usize + 1);
    assert!(gif_frames(&gif) > 140, "{}", gif_frames(&gif));
    std::fs::remove_dir_all(out).ok();
    std::fs::remove_file(gif).ok();
}

/// A mission whose `sim.duration_s` cannot hold its path even without slip is told so
/// before the run (16 m at 0.5 m/s, ramped at 0.1 m/s²: 36 s), and ends incomplete, its
/// last line naming that time.
#[test]
fn a_mission_shorter_than_its_path_is_warned_of_before_the_run() {
    let out = out_dir("short-mission");
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(["run", &file(CARRIER), "--out", out.to_str().unwrap()])
        .args(["--set", "sim.duration_s=2", "--set", "terrain.cell_m=0.08"])
        .args(["--set", "sim.dt_s=0.01", "--adapter", "cpu"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let want = format!(
        "warning: {}: sim.duration_s = 2 s is shorter than vehicle.path takes without slip, 36.0 s (16.0 m at speed_mps = 0.5 m/s): the mission will end incomplete",
        file(CARRIER)
    );
    assert_eq!(err.trim_end(), want);
    assert_eq!(summary(&out)["mission"]["status"], "incomplete");
    // The last line says how far it got, and the path's time without slip beside it.
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("mission incomplete at ")
            && said.contains(" of 16.0 m; 36.0 s without slip); over "),
        "{said}"
    );
    std::fs::remove_dir_all(out).ok();
}
