//! The coupled vehicle ↔ grid loop on the GPU path (software adapter in CI), on the Xia
//! et al. 2023 vehicle at a coarse grid (4 cm, dt 4 ms) so the suite stays short.

mod common;

use common::*;
use rutgrid::soil::closed_form::static_sinkage;
use rutgrid::{Params as Scene, Simulation};

/// What a vehicle run produced.
struct RunResult {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
    status: String,
}

fn scene_file(name: &str, sets: &[&str]) -> Scene {
    // The scenes' report windows lie beyond these short runs: report from t = 0.
    let mut all = vec![
        "terrain.cell_m=0.04",
        "sim.dt_s=0.004",
        "sim.settle_s=3.0",
        "report.window_s=[0.0, 0.02]",
    ];
    all.extend_from_slice(sets);
    scene_with(name, &all)
}

/// The scene's vehicle through `Simulation` on the GPU kernels, to the end.
fn run(scene: &Scene) -> (RunResult, Simulation) {
    let mut sim = Simulation::vehicle(scene.clone(), gpu_kernels()).expect("simulation");
    let rows = sim.record().expect("run");
    let res = RunResult {
        header: sim.header(),
        rows,
        status: sim.status().to_string(),
    };
    assert_eq!(res.status, "ok");
    (res, sim)
}

fn col(res: &RunResult, name: &str) -> usize {
    res.header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn at_t0(res: &RunResult) -> &Vec<f64> {
    res.rows
        .iter()
        .find(|r| r[0].abs() < 1e-6)
        .expect("a row at t = 0")
}

const TRACKS: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

fn mean_track_sinkage(res: &RunResult, row: &[f64]) -> f64 {
    let mut s = 0.0;
    for t in TRACKS {
        s += row[col(res, &format!("{t}.sinkage_front_m"))]
            + row[col(res, &format!("{t}.sinkage_rear_m"))];
    }
    s / 8.0
}

/// docs/physics.md, "The vehicle" to "Reference cases and their inputs": with flat footprints the settled vehicle sits at the Bekker static sinkage
/// under p = W/A (28.7 cm) within 3 %; the profiled footprint (arcs add loaded area) sits
/// no deeper.
#[test]
fn settle_reaches_static_sinkage_and_profiled_is_not_deeper() {
    let flat = scene_file(
        "xia2023_four_track.toml",
        &["vehicle.footprint=flat", "sim.duration_s=0.02"],
    );
    let (res, _) = run(&flat);
    let z_flat = mean_track_sinkage(&res, at_t0(&res));
    let p = 7000.0 * 9.81 / (4.0 * 1.41 * 0.55);
    let exact = static_sinkage(0.81e3, 3.88e4, 0.48, 0.55, p);
    eprintln!("settle: flat {z_flat:.4} m vs Bekker {exact:.4} m");
    assert!(
        ((z_flat - exact) / exact).abs() < 0.03,
        "flat settle {z_flat} vs {exact}"
    );
    let prof = scene_file("xia2023_four_track.toml", &["sim.duration_s=0.02"]);
    let (res, _) = run(&prof);
    let z_prof = mean_track_sinkage(&res, at_t0(&res));
    eprintln!("settle: profiled {z_prof:.4} m");
    assert!(
        z_prof <= z_flat + 1e-4 && z_prof > 0.1,
        "profiled {z_prof} vs flat {z_flat}"
    );
}

/// A straight run on uniform soil: left/right symmetric, rotatable tracks within their
/// limits, and the rear tracks run in the front tracks' ruts (pass count 2 on the grid).
#[test]
fn straight_run_symmetric_limits_held_and_rear_tracks_in_ruts() {
    let s = scene_file("xia2023_four_track.toml", &["sim.duration_s=5.0"]);
    let (res, mut sim) = run(&s);
    let (yaw, y) = (col(&res, "yaw_deg"), col(&res, "y_m"));
    for r in &res.rows {
        assert!(r[yaw].abs() < 0.05, "yaw drift {} at t = {}", r[yaw], r[0]);
        assert!(r[y].abs() < 2e-3, "lateral drift {} at t = {}", r[y], r[0]);
        for t in TRACKS {
            let h = r[col(&res, &format!("{t}.hinge_deg"))];
            assert!(h.abs() <= 15.5, "{t} hinge {h}° beyond ±15° (+ soft stop)");
        }
        for (l, rr) in [("front_left", "front_right"), ("rear_left", "rear_right")] {
            let (a, b) = (
                r[col(&res, &format!("{l}.normal_N"))],
                r[col(&res, &format!("{rr}.normal_N"))],
            );
            assert!(
                (a - b).abs() <= 5e-3 * a.abs().max(b.abs()) + 1.0,
                "{l} {a} vs {rr} {b} at t = {}",
                r[0]
            );
        }
    }
    let last = res.rows.last().unwrap();
    assert!(
        last[col(&res, "vx_mps")] > 0.3,
        "the vehicle drives: {}",
        last[col(&res, "vx_mps")]
    );
    // The front tracks pressed x ∈ [0.4, 1.8] at the start; by now the rear tracks (whose
    // contact started at x ≤ −0.4) have run over x ∈ [0.5, 0.9] on both sides.
    let g = *sim.grid().spec();
    let cells = sim.cells().unwrap();
    for y in [0.8f32, -0.8] {
        for x in [0.5f32, 0.7, 0.9] {
            let (ix, iy) = g.cell_at(x, y).unwrap();
            let c = cells[g.index(ix, iy)];
            assert_eq!(c.passes(), 2, "cell at ({x}, {y}): {} passes", c.passes());
        }
        // Between the tracks' start positions only the rear track has passed.
        let (ix, iy) = g.cell_at(0.0, y).unwrap();
        assert_eq!(cells[g.index(ix, iy)].passes(), 1);
    }
}

#[test]
fn fixed_tracks_pitch_with_the_body() {
    let s = scene_file("xia2023_four_track_fixed.toml", &["sim.duration_s=3.0"]);
    let (res, _) = run(&s);
    let bp = col(&res, "body.pitch_deg");
    let mut moved = 0.0f64;
    for r in &res.rows {
        for t in TRACKS {
            let tp = r[col(&res, &format!("{t}.pitch_deg"))];
            assert!(
                (tp - r[bp]).abs() < 1e-3,
                "{t} pitch {tp} vs body {} at t = {}",
                r[bp],
                r[0]
            );
            assert_eq!(r[col(&res, &format!("{t}.hinge_deg"))], 0.0);
        }
        moved = moved.max(r[bp].abs());
    }
    assert!(
        moved > 0.01,
        "the body does pitch (so the check means something): {moved}"
    );
}

/// Skid steering: the left side at half the right side's sprocket speed turns the vehicle
/// toward the slower (left) side, i.e. yaw grows.
#[test]
fn skid_steer_turns_toward_the_slower_side() {
    let s = scene_file(
        "xia2023_four_track.toml",
        &[
            "sim.duration_s=4.0",
            "vehicle.drive.left=[[0.0, 1.0, 0.0, 63.38]]",
            "vehicle.drive.right=[[0.0, 1.0, 0.0, 126.7606]]",
        ],
    );
    let (res, _) = run(&s);
    let last = res.rows.last().unwrap();
    let yaw = last[col(&res, "yaw_deg")];
    assert!(yaw > 0.2, "yaw {yaw}° should turn left");
    assert!(last[col(&res, "y_m")] > 0.0);
    // Turning outputs: a left turn (yaw rate > 0), the radius of the CG's path = speed /
    // yaw rate, the left side inner with its sums of the left tracks.
    let rate = last[col(&res, "yaw_rate_dps")];
    assert!(rate > 0.0, "yaw rate {rate}");
    let (vx, vy) = (last[col(&res, "vx_mps")], 0.0);
    let radius = last[col(&res, "turn_radius_m")];
    let speed_over_rate = (vx * vx + vy * vy).sqrt() / rate.to_radians();
    assert!(
        radius > 0.8,
        "radius {radius} m is inside the track spacing"
    );
    assert!(
        (radius - speed_over_rate).abs() < 0.05 * radius,
        "radius {radius} vs |v|/ω {speed_over_rate} (vx only: sideslip is small)"
    );
    let side_sum = |side: &str, q: &str| -> f64 {
        res.header
            .iter()
            .enumerate()
            .filter(|(_, h)| h.ends_with(&format!(".{q}")) && h.contains(side))
            .map(|(i, _)| last[i])
            .sum()
    };
    let inner = last[col(&res, "inner.thrust_N")];
    assert!((inner - side_sum("_left", "thrust_N")).abs() < 1e-6 * inner.abs().max(1.0));
    let outer = last[col(&res, "outer.normal_N")];
    assert!((outer - side_sum("_right", "normal_N")).abs() < 1e-6 * outer.abs().max(1.0));
    assert!(last[col(&res, "outer.power_W")] > last[col(&res, "inner.power_W")]);
    assert!(last[col(&res, "sideslip_deg")].abs() < 10.0);
}

/// Discrete plates: grousers standing h_g proud of the belt press marks into the rut at the
/// plate pitch. The depth along a rear track's centre line, behind the vehicle, is periodic
/// with a period of 0.133 m (within the 1-cell resolution of the grid's spacing).
#[test]
fn grousers_leave_marks_at_the_plate_pitch() {
    let s = scene_file(
        "xia2023_four_track.toml",
        &[
            "vehicle.grousers=true",
            "terrain.cell_m=0.01",
            "sim.dt_s=0.002",
            "sim.settle_s=2.0",
            "sim.duration_s=3.0",
            "terrain.size_m=[8.0, 3.2]",
        ],
    );
    let (res, mut sim) = run(&s);
    assert_eq!(res.status, "ok");
    let g = *sim.grid().spec();
    let cells = sim.cells().unwrap();
    // The left tracks' line at y = 0.8 over x ∈ [-1.6, -0.5]: pressed by the rear left track
    // at the start, and left behind it since.
    let (_, iy) = g.cell_at(0.0, 0.8).unwrap();
    let xs: Vec<u32> = (0..g.nx)
        .filter(|&ix| (-1.6..-0.5).contains(&g.center(ix, iy).0))
        .collect();
    let depth: Vec<f64> = xs
        .iter()
        .map(|&ix| cells[g.index(ix, iy)].depth() as f64)
        .collect();
    let mean = depth.iter().sum::<f64>() / depth.len() as f64;
    let amplitude = depth.iter().fold(0.0f64, |m, d| m.max((d - mean).abs()));
    assert!(
        amplitude > 0.01,
        "grouser marks are at least 1 cm deep: {amplitude}"
    );
    // Dominant period by the discrete Fourier magnitude over candidate periods 5…40 cm.
    let h = g.cell_m as f64;
    let power = |period: f64| {
        let (mut c, mut s_) = (0.0, 0.0);
        for (k, d) in depth.iter().enumerate() {
            let ph = 2.0 * std::f64::consts::PI * k as f64 * h / period;
            c += (d - mean) * ph.cos();
            s_ += (d - mean) * ph.sin();
        }
        c * c + s_ * s_
    };
    let best = (50..=400)
        .map(|mm| mm as f64 / 1000.0)
        .max_by(|a, b| power(*a).total_cmp(&power(*b)))
        .unwrap();
    eprintln!("grouser marks: amplitude {amplitude:.4} m, period {best:.3} m");
    assert!(
        (best - 0.133).abs() < 0.01,
        "dominant period {best} m vs plate pitch 0.133 m"
    );
}

/// Horizontal force balance of the coupled loop at steady speed: the grid's longitudinal
/// force on the tracks (thrust − R_grid) carries internal resistance, water drag and a tow
/// force at the hitch. A 1 kN tow raises the slip. (Much more stalls the Xia vehicle: past
/// the Wong hump's peak its thrust falls as slip grows.)
#[test]
fn steady_speed_balances_grid_forces_against_external_loads() {
    let mean = |res: &RunResult, name: &str| {
        let c = col(res, name);
        let rows: Vec<&Vec<f64>> = res.rows.iter().filter(|r| r[0] >= 4.0).collect();
        rows.iter().map(|r| r[c]).sum::<f64>() / rows.len() as f64
    };
    let mut slips = Vec::new();
    for tow in [0.0f64, 1_000.0] {
        let t = format!("vehicle.loads.tow_n=[{}, 0.0, 0.0]", -tow);
        let s = scene_file("xia2023_four_track.toml", &["sim.duration_s=7.0", &t]);
        let (res, _) = run(&s);
        let grid: f64 = TRACKS
            .iter()
            .map(|k| mean(&res, &format!("{k}.thrust_N")) - mean(&res, &format!("{k}.R_grid_N")))
            .sum();
        let external = mean(&res, "R_internal_N") + mean(&res, "R_water_N") + tow;
        eprintln!(
            "tow {tow}: grid longitudinal {grid:.0} N vs external {external:.0} N, vx {:.3}",
            mean(&res, "vx_mps")
        );
        assert!(
            (grid - external).abs() < 0.05 * external,
            "tow {tow}: grid {grid} vs external {external}"
        );
        slips.push(mean(&res, "front_left.slip"));
    }
    assert!(slips[1] > slips[0] + 0.005, "towing raises slip: {slips:?}");
}

/// Buoyancy: a heavier vehicle with a buoyancy volume whose effective weight equals the
/// Xia vehicle's settles at the same Bekker sinkage.
#[test]
fn buoyancy_reduces_the_effective_weight() {
    // 9000 kg − 1025 kg/m³ · 1.95122 m³ = 7000 kg of effective mass.
    let s = scene_file(
        "xia2023_four_track.toml",
        &[
            "vehicle.footprint=flat",
            "sim.duration_s=0.02",
            "vehicle.mass_kg=9000.0",
            "vehicle.buoyancy_volume_m3=1.95122",
        ],
    );
    let (res, _) = run(&s);
    let z = mean_track_sinkage(&res, at_t0(&res));
    let exact = static_sinkage(
        0.81e3,
        3.88e4,
        0.48,
        0.55,
        7000.0 * 9.81 / (4.0 * 1.41 * 0.55),
    );
    assert!(((z - exact) / exact).abs() < 0.03, "settle {z} vs {exact}");
}

/// docs/physics.md, "The vehicle": `hinge_height_m` is the lever of the ground forces about a rotatable track's
/// hinge. The front tracks push forward (thrust > grid resistance); the higher the hinge
/// above the ground, the more that net forward force turns them nose up, so their hinge
/// angle grows. The default is the wheel centres' mean height (0.2005 m on Xia).
#[test]
fn hinge_height_sets_the_lever_of_the_ground_forces() {
    let mean_hinge = |sets: &[&str]| {
        let mut all = vec!["sim.duration_s=5.0"];
        all.extend_from_slice(sets);
        let s = scene_file("xia2023_four_track.toml", &all);
        let (res, _) = run(&s);
        let rows: Vec<&Vec<f64>> = res.rows.iter().filter(|r| r[0] >= 3.0).collect();
        let c = col(&res, "front_left.hinge_deg");
        rows.iter().map(|r| r[c]).sum::<f64>() / rows.len() as f64
    };
    let default = mean_hinge(&[]);
    let mut sets = Vec::new();
    for k in 0..4 {
        sets.push(format!("vehicle.tracks[{k}].hinge_height_m=0.6"));
        let mount = if k < 2 { 1.1055 } else { -1.1055 };
        let side = if k % 2 == 0 { 0.8 } else { -0.8 };
        sets.push(format!(
            "vehicle.tracks[{k}].mount_m=[{mount}, {side}, -0.4]"
        ));
    }
    let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let high = mean_hinge(&sets);
    eprintln!("front hinge angle: {default:.3}° at the default 0.2005 m, {high:.3}° at 0.6 m");
    assert!(high > default + 0.1, "{high} vs {default}");
}

/// The time step (docs/physics.md, "The time step"): with the shear a state of the cells
/// and the tracks' shear taken implicitly (src/vehicle/implicit.rs), the Xia scene's
/// dt = 0.1 s / 6 ≈ 16.7 ms gives the dt = 2 ms answer: the mean slips, speed and pitch over a
/// window past the rear tracks' transient. Tolerances: 2 % on slips (the dt study's 45 s runs
/// at 2 cm and 1 cm agree to 0.83 % against 1 ms; these 20 s runs at 4 cm carry more of the
/// transient), 0.2 % on speed. With the force along −v_s a 10 ms run surged (the along-track slip
/// changing sign within a step) and its front slip came out 3.5× high. In a skid-steer turn (the Rahman carrier, 4 cm) 5 ms keeps the 2 ms
/// yaw rate within 0.5 % (14.510 vs 14.508 °/s over 3–15 s) and the sideslip (≈ 0.4°) within
/// 0.25°.
#[test]
fn larger_step_keeps_the_answer() {
    let run_at = |dt: &str, sets: &[&str]| {
        let mut all = vec![dt];
        all.extend_from_slice(sets);
        let s = scene_file("xia2023_four_track.toml", &all);
        let mut sim = Simulation::vehicle(s, cpu_kernels()).expect("simulation");
        let rows = sim.record().expect("run");
        assert_eq!(sim.status(), "ok");
        (sim.header(), rows)
    };
    let mean = |(h, rows): &(Vec<String>, Vec<Vec<f64>>), name: &str, t0: f64, t1: f64| {
        let i = h.iter().position(|x| x == name).expect(name);
        let sel: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] >= t0 && r[0] <= t1)
            .map(|r| r[i])
            .collect();
        sel.iter().sum::<f64>() / sel.len() as f64
    };
    let straight = ["sim.duration_s=20.0"];
    let (a, b) = (
        run_at("sim.dt_s=0.002", &straight),
        run_at("sim.dt_s=0.0166667", &straight),
    );
    for (name, rel, abs) in [
        ("front_left.slip", 0.02, 1e-4),
        ("rear_left.slip", 0.02, 1e-4),
        ("vx_mps", 0.002, 0.0),
        ("body.pitch_deg", 0.01, 0.01),
    ] {
        let (x, y) = (mean(&a, name, 12.0, 19.0), mean(&b, name, 12.0, 19.0));
        assert!(
            (x - y).abs() <= rel * x.abs() + abs,
            "{name}: dt 2 ms {x} vs 16.7 ms {y}"
        );
    }
    let turn = |dt: &str| {
        let s = scene_with(
            "rahman_peat_carrier_turning.toml",
            &[
                "terrain.cell_m=0.04",
                "sim.duration_s=8.0",
                "report.window_s=[3.0, 8.0]",
                dt,
            ],
        );
        let mut sim = Simulation::vehicle(s, cpu_kernels()).expect("simulation");
        let rows = sim.record().expect("run");
        assert_eq!(sim.status(), "ok");
        (sim.header(), rows)
    };
    let (a, b) = (turn("sim.dt_s=0.002"), turn("sim.dt_s=0.005"));
    let (x, y) = (
        mean(&a, "yaw_rate_dps", 3.0, 8.0),
        mean(&b, "yaw_rate_dps", 3.0, 8.0),
    );
    assert!(
        x > 10.0 && (x - y).abs() <= 0.005 * x,
        "yaw rate: 2 ms {x} vs 5 ms {y} °/s"
    );
    let (x, y) = (
        mean(&a, "sideslip_deg", 3.0, 8.0),
        mean(&b, "sideslip_deg", 3.0, 8.0),
    );
    assert!((x - y).abs() <= 0.25, "sideslip: 2 ms {x} vs 5 ms {y}°");
}

/// Static friction from the soil's shear state (docs/physics.md, "Shear as a state"): the
/// Xia vehicle at 4 cm on fresh soil, settled, then its sprockets held for 5 s, on level
/// ground and on a 5° plane facing up it (its clay holds that: about 23 kN of peak shear
/// against 6 kN of slope load). Over the last 2 s its mean |vx| stays below 1 mm/s, and
/// where a track's thrust exceeds 1 % of the weight it changes sign on fewer than 5 % of
/// the steps (a row every step). Measured: 0.000 mm/s, no sign change, 0.4 mm moved on the
/// plane; with the force along −v_s (before) 11.4 and 12.6 mm/s, sign changes on 95–100 %
/// of the steps, 60 mm down the plane.
#[test]
fn a_held_vehicle_stands_still() {
    for slope in ["0.0", "5.0"] {
        let dt = scene_with("xia2023_four_track.toml", &[]).clock.dt_s;
        let every = format!("output.every_s={dt}");
        let plane = format!("terrain.slope_x_deg={slope}");
        let s = scene_with(
            "xia2023_four_track.toml",
            &[
                "terrain.cell_m=0.04",
                "sim.duration_s=5.0",
                "report.window_s=[0.0, 5.0]",
                "vehicle.drive.left=[[0.0, 5.0, 0.0, 0.0]]",
                "terrain.surface=plane",
                &plane,
                &every,
            ],
        );
        let weight = s.vehicle.as_ref().unwrap().weight_n as f64;
        let mut sim = Simulation::vehicle(s, gpu_kernels()).expect("simulation");
        let rows = sim.record().expect("run");
        assert_eq!(sim.status(), "ok");
        let h = sim.header();
        let c = |n: &str| h.iter().position(|x| x == n).expect(n);
        let held: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] > 0.0).collect();
        let last: Vec<&&Vec<f64>> = held.iter().filter(|r| r[0] > 3.0).collect();
        let vx = last.iter().map(|r| r[c("vx_mps")].abs()).sum::<f64>() / last.len() as f64;
        eprintln!(
            "{slope}°: mean |vx| over the last 2 s {vx:.2e} m/s over {} steps",
            held.len()
        );
        assert!(
            held.len() as f32 > 0.9 * 5.0 / dt && vx < 1e-3,
            "{slope}°: mean |vx| {vx} m/s"
        );
        for t in TRACKS {
            let k = c(&format!("{t}.thrust_N"));
            let (mut loaded, mut flips) = (0, 0);
            for w in held.windows(2) {
                let (a, b) = (w[0][k], w[1][k]);
                if a.abs().max(b.abs()) > 0.01 * weight {
                    loaded += 1;
                    flips += ((a > 0.0) != (b > 0.0)) as u32;
                }
            }
            eprintln!(
                "{slope}° {t}: thrust changes sign on {flips} of {} steps ({loaded} loaded)",
                held.len()
            );
            assert!(
                (flips as f64) < 0.05 * held.len() as f64,
                "{slope}° {t}: thrust changes sign on {flips} of {} steps ({loaded} loaded)",
                held.len()
            );
        }
    }
}

/// Xia's start (docs/physics.md, "The vehicle"): `sim.start = "touching"` places the tracks
/// on the surface at t = 0 with no settling and drives from t = 0 under full gravity; the
/// 7 t vehicle then drops past the depth the settled start gives it (at 4 cm: 0.40 m
/// against 0.17 m at t = 0 settled) and is under way within the schedule's 1 s ramp.
/// With discrete grousers the tips, h_g below the lower run, are what touch.
#[test]
fn a_touching_start_drops_from_the_surface_and_drives_at_once() {
    let run = |sets: &[&str]| {
        let mut all = vec![
            "terrain.cell_m=0.04",
            "sim.duration_s=2.0",
            "report.window_s=[0.0, 2.0]",
        ];
        all.extend_from_slice(sets);
        let s = scene_with("xia2023_four_track.toml", &all);
        let mut sim = Simulation::vehicle(s, cpu_kernels()).expect("simulation");
        let rows = sim.record().expect("run");
        assert_eq!(sim.status(), "ok");
        (sim.header(), rows)
    };
    let at = |(h, rows): &(Vec<String>, Vec<Vec<f64>>), name: &str, t: f64| {
        let i = h.iter().position(|x| x == name).expect(name);
        rows.iter()
            .find(|r| (r[0] - t).abs() < 1e-6)
            .map(|r| r[i])
            .expect("row")
    };
    let deepest = |(h, rows): &(Vec<String>, Vec<Vec<f64>>)| {
        let i = h.iter().position(|x| x == "body.sinkage_m").unwrap();
        rows.iter().map(|r| r[i]).fold(f64::MIN, f64::max)
    };
    let settled = run(&[]);
    let touching = run(&["sim.start=\"touching\"", "sim.settle_s=0.0"]);
    let z0 = at(&touching, "body.sinkage_m", 0.0);
    assert!(z0.abs() < 0.005, "touching: sinkage {z0} m at t = 0");
    let settled_z0 = at(&settled, "body.sinkage_m", 0.0);
    assert!(settled_z0 > 0.1, "settled: {settled_z0} m at t = 0");
    let drop = deepest(&touching);
    assert!(
        drop > 1.5 * settled_z0,
        "the drop {drop} m vs settled {settled_z0} m"
    );
    assert!(at(&touching, "vx_mps", 1.0) > 0.3, "under way by 1 s");
    // Discrete grousers: the tips touch, so the lower run starts h_g = 45 mm up.
    let plates = run(&[
        "sim.start=\"touching\"",
        "sim.settle_s=0.0",
        "vehicle.grousers=true",
    ]);
    let zg = at(&plates, "body.sinkage_m", 0.0);
    assert!(
        (zg + 0.045).abs() < 0.005,
        "grousers: sinkage {zg} m at t = 0"
    );
}
