//! Outputs that mean what their names say: `t_s` on exact decimals, the body-frame
//! velocity beside the world one, the pull named for what it is, `soil_volume` true on a
//! compaction-only run, and a stalled vehicle reported as stalled (docs/guide.md,
//! "`rutgrid run` outputs" and "Stalled runs"). Runs the binary on the default adapter.

mod common;

use common::csv_text;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn out_dir(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rutgrid-outputs-{tag}-{}", std::process::id()))
}

/// Run `rutgrid run SCENE --out DIR --quiet ARGS…`: (exit ok, stderr).
fn run(scene_file: &str, out: &Path, args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(["run", scene_file, "--out", out.to_str().unwrap(), "--quiet"])
        .args(args)
        .output()
        .expect("run rutgrid");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

const COARSE: [&str; 8] = [
    "--set",
    "terrain.cell_m=0.05",
    "--set",
    "sim.settle_s=1.0",
    "--set",
    "sim.duration_s=3.0",
    "--set",
    "report.window_s=[1.0, 3.0]",
];

#[test]
fn a_straight_run_writes_exact_times_the_named_pull_and_a_true_soil_volume() {
    let out = out_dir("straight");
    let mut args = COARSE.to_vec();
    // 0.1 s / 13: a step that does not divide a row's time in binary.
    args.extend(["--set", "sim.dt_s=0.0076923", "--export"]);
    let (ok, err) = run(&scene("xia2023_four_track.toml"), &out, &args);
    assert!(ok, "{err}");
    let (h, rows) = csv_text(&out.join("timeseries.csv"));
    // The pull's two forms under their own names; the old ambiguous name is gone.
    for c in [
        "drawbar_pull_estimate_N",
        "drawbar_pull_N",
        "u_mps",
        "v_mps",
        "vy_mps",
    ] {
        col(&h, c);
    }
    assert!(!h.iter().any(|c| c == "drawbar_N"));
    // Rows every 0.1 s from −1 s: the text of t_s is n/10 exactly (dt_s = 0.0076923 is
    // 13 steps per row), so "2.9" and not "2.8999956".
    let t = col(&h, "t_s");
    for (n, r) in rows.iter().enumerate() {
        let want = (n as f64 - 10.0) / 10.0;
        assert_eq!(r[t].parse::<f64>().unwrap(), want, "row {n}: t_s {}", r[t]);
        assert!(r[t].len() <= 4, "row {n}: t_s written as {}", r[t]);
    }
    // Driving straight along +x: the body-frame forward speed is the world vx.
    let (vx, u, v) = (col(&h, "vx_mps"), col(&h, "u_mps"), col(&h, "v_mps"));
    let last = rows.last().unwrap();
    let f = |c: usize| last[c].parse::<f64>().unwrap();
    assert!(f(u) > 0.1, "u {}", f(u));
    assert!((f(u) - f(vx)).abs() < 0.01 * f(vx).abs() + 1e-4);
    assert!(f(v).abs() < 1e-3);
    let s = summary(&out);
    assert_eq!(s["status"], "ok");
    // The headline pull is the grid's, its window mean.
    assert_eq!(s["drawbar_pull_N"], s["mean"]["drawbar_pull_N"]);
    // No soil flow here: every rut is compaction, and the rut volume is what the exported
    // depth map holds below the surface.
    let vol = &s["soil_volume"];
    let num = |k: &str| vol[k].as_f64().unwrap_or_else(|| panic!("soil_volume.{k}"));
    let bytes = std::fs::read(out.join("depth.npy")).unwrap();
    let (_, _, depth) = rutgrid::output::export::npy_parse(&bytes).unwrap();
    let from_map: f64 = depth
        .iter()
        .map(|d| (*d as f64).max(0.0) * 0.05 * 0.05)
        .sum();
    assert!(from_map > 0.01, "ruts of {from_map} m³");
    assert!(
        (num("rut_m3") - from_map).abs() < 1e-6 * from_map,
        "rut_m3 {} vs depth map {from_map}",
        num("rut_m3")
    );
    assert_eq!(num("compacted_m3"), num("rut_m3"));
    assert_eq!(num("displaced_m3"), num("rut_m3"));
    assert_eq!(num("deposited_m3"), 0.0);
}

#[test]
fn in_a_turn_the_body_frame_speed_stays_forward() {
    let out = out_dir("turn");
    let (ok, err) = run(
        &scene("rahman_peat_carrier_turning.toml"),
        &out,
        &["--set", "terrain.cell_m=0.05"],
    );
    assert!(ok, "{err}");
    let (h, rows) = csv_text(&out.join("timeseries.csv"));
    let c = |n: &str| col(&h, n);
    let (vx, vy, u, v, yaw) = (
        c("vx_mps"),
        c("vy_mps"),
        c("u_mps"),
        c("v_mps"),
        c("yaw_deg"),
    );
    let mut turned = 0;
    for r in &rows {
        let g = |i: usize| r[i].parse::<f64>().unwrap();
        let psi = g(yaw).to_radians();
        // Chassis frame = heading frame up to pitch and roll (a few degrees here).
        let fwd = g(vx) * psi.cos() + g(vy) * psi.sin();
        let side = -g(vx) * psi.sin() + g(vy) * psi.cos();
        let speed = g(vx).hypot(g(vy));
        assert!(
            (g(u) - fwd).abs() < 0.01 * speed + 1e-4,
            "u {} vs {fwd}",
            g(u)
        );
        assert!(
            (g(v) - side).abs() < 0.01 * speed + 1e-4,
            "v {} vs {side}",
            g(v)
        );
        if psi.abs() > 1.0 && speed > 0.1 {
            turned += 1;
            // Past 57° of heading the world vx no longer tells the forward speed.
            assert!((g(u) - g(vx)).abs() > 0.1 * speed);
        }
    }
    assert!(turned > 0, "the scene never turned past 57°");
}

#[test]
fn a_stalled_vehicle_says_so_and_fails_unless_allowed() {
    // A 10° climb on the seafloor clay: the tracks spin in place (slip ≈ 1).
    let mut args = COARSE.to_vec();
    args.extend([
        "--set",
        "terrain.surface=plane",
        "--set",
        "terrain.slope_x_deg=10",
    ]);
    let out = out_dir("stall");
    let (ok, err) = run(&scene("xia2023_four_track.toml"), &out, &args);
    assert!(!ok, "a stall must exit non-zero");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("stalled") && lines[0].contains("--allow-stall"));
    let s = summary(&out);
    assert_eq!(s["status"], "stalled");
    assert!(
        s["stall"].as_str().unwrap().contains("slip"),
        "{}",
        s["stall"]
    );
    assert!(out.join("timeseries.csv").exists() && out.join("rut.png").exists());

    let out2 = out_dir("stall-allowed");
    args.push("--allow-stall");
    let (ok, err) = run(&scene("xia2023_four_track.toml"), &out2, &args);
    assert!(ok, "--allow-stall: {err}");
    assert_eq!(summary(&out2)["status"], "stalled");

    // The same vehicle without the tow is not stalled.
    let out3 = out_dir("no-stall");
    let (ok, err) = run(&scene("xia2023_four_track.toml"), &out3, &COARSE);
    assert!(ok, "{err}");
    assert_eq!(summary(&out3)["status"], "ok");
    assert!(summary(&out3).get("stall").is_none());
}

#[test]
fn the_rig_writes_both_pulls() {
    let out = out_dir("rig");
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args([
            "drawbar",
            &scene("lete_sand_track.toml"),
            "--slip",
            "0.2:0.2:0.1",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--set",
            "terrain.cell_m=0.04",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = csv_text(&out.join("drawbar.csv"));
    let g = |n: &str| rows[0][col(&h, n)].parse::<f64>().unwrap();
    let thrust = g("thrust_N");
    assert!(
        (g("drawbar_pull_estimate_N") - (thrust - g("R_compaction_N") - g("R_bulldozing_N"))).abs()
            < 1e-9 * thrust.abs()
    );
    assert!((g("drawbar_pull_N") - (thrust - g("R_grid_N"))).abs() < 1e-9 * thrust.abs());
}

/// Every output folder says how it was made (issue 38, item 5): `scene.resolved.toml` (the
/// scene after the preset, `--set` and `--unset`) run again from another folder repeats
/// the run byte for byte; summary.json records the overrides in order, the preset, the
/// version and commit; the report window is clipped to the run and printed so; the
/// drawbar summary's simulated time is the rig's.
#[test]
fn an_output_folder_says_how_it_was_made_and_repeats_the_run() {
    let out = out_dir("provenance");
    let sets = [
        "--adapter",
        "cpu",
        "--set",
        "terrain.cell_m=0.08",
        "--set",
        "sim.settle_s=1.0",
        "--set",
        "sim.duration_s=8.0",
        "--set",
        "sim.dt_s=0.005",
        "--set",
        "soil.preset=clayey_soil_thailand_38",
        "--unset",
        "vehicle.frontal_area_m2",
    ];
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(["run", &scene("xia2023_four_track.toml"), "--out"])
        .arg(&out)
        .args(sets)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The scene's window is [5, 44] s; the run lasts 8 s.
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("over [5.0, 8.0] s"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let s = summary(&out);
    assert_eq!(s["report_window_s"], serde_json::json!([5.0, 8.0]));
    let pv = &s["provenance"];
    assert_eq!(
        pv["overrides"],
        serde_json::json!([
            "terrain.cell_m=0.08",
            "sim.settle_s=1.0",
            "sim.duration_s=8.0",
            "sim.dt_s=0.005",
            "soil.preset=clayey_soil_thailand_38",
            "~vehicle.frontal_area_m2"
        ])
    );
    assert_eq!(pv["soil_preset"], "clayey_soil_thailand_38");
    assert_eq!(pv["rutgrid_version"], env!("CARGO_PKG_VERSION"));
    let commit = pv["rutgrid_commit"].as_str().unwrap();
    assert!(
        commit == "unknown"
            || (commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{commit}"
    );
    // Again from the resolved scene alone, run from another folder (no --set at all).
    let again = out_dir("provenance-again");
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args([
            "run",
            "scene.resolved.toml",
            "--adapter",
            "cpu",
            "--quiet",
            "--out",
        ])
        .arg(&again)
        .current_dir(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = std::fs::read(out.join("timeseries.csv")).unwrap();
    let b = std::fs::read(again.join("timeseries.csv")).unwrap();
    assert!(a == b, "the resolved scene did not repeat the run");
    assert_eq!(
        summary(&again)["provenance"]["overrides"],
        serde_json::json!([])
    );
    // The drawbar rig's summary counts the time its passes simulated.
    let rig = out_dir("provenance-rig");
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args([
            "drawbar",
            &scene("lete_sand_track.toml"),
            "--adapter",
            "cpu",
            "--quiet",
            "--slip",
            "0.2",
            "--set",
            "terrain.cell_m=0.04",
            "--out",
        ])
        .arg(&rig)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = summary(&rig)["sim_time_s"].as_f64().unwrap();
    assert!(t > 1.0, "drawbar sim_time_s {t}");
    assert!(rig.join("scene.resolved.toml").is_file());
}

/// The images a scene reads travel with what is made of it: a scene named by its bare file
/// name, its heightmap beside it, writes a `scene.resolved.toml` that finds the heightmap
/// from any folder and repeats the run; its FMU holds the heightmap beside its own scene,
/// so the FMU, unpacked elsewhere with the original gone, reads the same surface.
#[test]
fn a_scenes_images_travel_with_its_resolved_scene_and_its_fmu() {
    let d = out_dir("images");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let mut img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(8, 4);
    for (x, y, p) in img.enumerate_pixels_mut() {
        *p = image::Luma([(x * 6000 + y * 2000) as u16]);
    }
    img.save(d.join("hm.png")).unwrap();
    let base = std::fs::read_to_string(scene("xia2023_four_track.toml")).unwrap();
    let text = base.replace(
        "origin_m = [-3.5, -1.6]",
        "origin_m = [-3.5, -1.6]\nsurface = \"heightmap\"\nheightmap = \"hm.png\"\nheightmap_scale_m = 0.05",
    );
    assert_ne!(text, base);
    std::fs::write(d.join("hm.toml"), text).unwrap();
    let sets = [
        "terrain.cell_m=0.08",
        "sim.settle_s=0.2",
        "sim.duration_s=0.4",
        "report.window_s=[0.0, 0.4]",
    ];
    let set_args: Vec<&str> = sets.iter().flat_map(|s| ["--set", *s]).collect();
    let rutgrid = |dir: &Path, args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args(args)
            .current_dir(dir)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let mut first = vec![
        "run",
        "hm.toml",
        "--adapter",
        "cpu",
        "--quiet",
        "--out",
        "o",
    ];
    first.extend(&set_args);
    rutgrid(&d, &first);
    let again = d.join("again");
    let again_s = again.to_str().unwrap();
    rutgrid(
        &d.join("o"),
        &[
            "run",
            "scene.resolved.toml",
            "--adapter",
            "cpu",
            "--quiet",
            "--out",
            again_s,
        ],
    );
    assert!(
        std::fs::read(d.join("o/timeseries.csv")).unwrap()
            == std::fs::read(again.join("timeseries.csv")).unwrap(),
        "the resolved scene did not repeat the run"
    );
    // The FMU (any file stands in for the library: only its bytes are packed).
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let p = rutgrid::Params::load(&d.join("hm.toml"), &sets).unwrap();
    let fmu = d.join("t.fmu");
    rutgrid::fmu::write(&p, &d.join("hm.toml"), &fmu).unwrap();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let res = d.join("unpacked/resources");
    std::fs::create_dir_all(&res).unwrap();
    for name in ["scene.toml", "heightmap.png"] {
        let mut f = zip.by_name(&format!("resources/{name}")).unwrap();
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut bytes).unwrap();
        std::fs::write(res.join(name), bytes).unwrap();
    }
    assert_eq!(
        std::fs::read(res.join("heightmap.png")).unwrap(),
        std::fs::read(d.join("hm.png")).unwrap()
    );
    std::fs::remove_file(d.join("hm.png")).unwrap();
    let q = rutgrid::Params::load(&res.join("scene.toml"), &[]).unwrap();
    for (x, y) in [(-3.0f32, -1.2f32), (0.0, 0.0), (10.0, 1.0), (20.0, -0.5)] {
        let (a, b) = (
            p.surface.height(x, y, &p.grid),
            q.surface.height(x, y, &q.grid),
        );
        assert_eq!(
            a.to_bits(),
            b.to_bits(),
            "surface at ({x}, {y}): {a} vs {b}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The files in `dir` (and its `frames/`), as `name` or `frames/name`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for (sub, prefix) in [(dir.to_path_buf(), ""), (dir.join("frames"), "frames/")] {
        for e in std::fs::read_dir(&sub).into_iter().flatten().flatten() {
            if e.file_type().unwrap().is_file() {
                out.push(format!("{prefix}{}", e.file_name().to_string_lossy()));
            }
        }
    }
    out.sort();
    out
}

/// A folder holds one command's outputs: a mission with every export, then a road-wheel
/// run with every export, then a plate, each into the same folder, leave exactly what each
/// writes into a fresh folder (no earlier lanes.csv beside a later summary.json), and keep
/// a file that is not an output. Every file the three write is one
/// `output::stale::OUTPUT_FILES` names, so the list cannot fall behind a new output.
#[test]
fn a_folder_holds_only_the_last_commands_outputs() {
    let (shared, fresh) = (out_dir("one-folder"), out_dir("one-folder-fresh"));
    let _ = std::fs::remove_dir_all(&shared);
    std::fs::create_dir_all(&shared).unwrap();
    std::fs::write(shared.join("notes.txt"), "mine").unwrap();
    let exports = [
        "--export",
        "npy",
        "--export",
        "vtk",
        "--export",
        "ply",
        "--section",
        "1.0",
        "--png-every",
        "0.5",
        "--adapter",
        "cpu",
    ];
    let mission = [
        "--set",
        "terrain.cell_m=0.08",
        "--set",
        "terrain.size_m=[16.0, 10.0]",
        "--set",
        "vehicle.path.lanes.length_m=4.0",
        "--set",
        "vehicle.path.lanes.count=1",
        "--set",
        "sim.duration_s=3.0",
        "--set",
        "report.window_s=[0.5, 3.0]",
    ];
    let wheels = [
        "--set",
        "terrain.cell_m=0.08",
        "--set",
        "sim.settle_s=0.4",
        "--set",
        "sim.duration_s=1.0",
        "--set",
        "report.window_s=[0.2, 1.0]",
    ];
    let mut seen = Vec::new();
    for (name, sets) in [
        ("nodule_field_lanes.toml", &mission[..]),
        ("xia2023_four_track_road_wheels.toml", &wheels[..]),
    ] {
        let args: Vec<&str> = sets.iter().chain(&exports).copied().collect();
        let _ = std::fs::remove_dir_all(&fresh);
        for dir in [&fresh, &shared] {
            let (ok, err) = run(&scene(name), dir, &args);
            assert!(ok, "{name}: {err}");
        }
        let want = listing(&fresh);
        let mut got = listing(&shared);
        got.retain(|f| f != "notes.txt");
        assert_eq!(got, want, "{name}");
        seen.extend(want);
    }
    assert!(seen.iter().any(|f| f == "lanes.csv"));
    assert!(seen.iter().any(|f| f.starts_with("belt_pressure_")));
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(["plate", &scene("xia2023_plate.toml"), "--out"])
        .arg(&shared)
        .args([
            "--quiet",
            "--adapter",
            "cpu",
            "--set",
            "terrain.cell_m=0.02",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let after_plate = listing(&shared);
    assert_eq!(
        after_plate,
        [
            "notes.txt",
            "plate.csv",
            "plate.png",
            "rut.png",
            "scene.resolved.toml",
            "summary.json"
        ]
    );
    seen.extend(after_plate);
    for f in seen {
        assert!(
            rutgrid::output::stale::is_output(&f) || f == "scene.resolved.toml" || f == "notes.txt",
            "{f} is written but not in output::stale::OUTPUT_FILES"
        );
    }
    let _ = std::fs::remove_dir_all(&shared);
    let _ = std::fs::remove_dir_all(&fresh);
}

/// A run's own inputs are never taken for an earlier run's outputs: a plate scene whose
/// soil map is `soil.png` (the name of the soil export), run from and into its own folder
/// twice, keeps its map, and the second run gives the first's table.
#[test]
fn an_input_named_like_an_output_is_kept() {
    let d = out_dir("inputs-kept");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let scene = common::two_soils_plate_with_image_map().replace("map.png", "soil.png");
    std::fs::write(d.join("scene.toml"), &scene).unwrap();
    let map = image::GrayImage::from_raw(2, 1, vec![0, 1]).unwrap();
    map.save(d.join("soil.png")).unwrap();
    let mut tables = Vec::new();
    for _ in 0..2 {
        let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
            .args([
                "plate",
                "scene.toml",
                "--out",
                ".",
                "--quiet",
                "--adapter",
                "cpu",
            ])
            .current_dir(&d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(image::open(d.join("soil.png")).unwrap().to_luma8(), map);
        tables.push(std::fs::read(d.join("plate.csv")).unwrap());
    }
    assert_eq!(tables[0], tables[1]);
    assert!(d.join("scene.toml").is_file());
    let _ = std::fs::remove_dir_all(&d);
}
