//! Nothing bad gets in: one test per class of bad input (values the validator did not look
//! at, inputs that mean nothing, forged or damaged state files, runs that would report
//! non-finite numbers), plus fuzz properties over the scene and state parsers and the CLI.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use common::*;
use proptest::prelude::*;
use rutgrid::error::Error;
use rutgrid::kernels::{BackendInfo, Pass, StepInputs};
use rutgrid::output::state::{parse_state, render_state, save_state};
use rutgrid::render::{MapRequest, RenderParams, RenderedMap};
use rutgrid::{Kernels, Params, Simulation};

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

fn load(name: &str, sets: &[&str]) -> Result<Params, Error> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Params::load(&scene(name), &sets)
}

/// `sets` on scene `name` are refused in one line naming the file, `key` and the range.
fn refused(name: &str, sets: &[&str], key: &str, also: &str) {
    let e = load(name, sets)
        .err()
        .unwrap_or_else(|| panic!("{sets:?} accepted"));
    let msg = e.to_string();
    assert_eq!(msg.lines().count(), 1, "{msg}");
    for m in [name, key, also] {
        assert!(msg.contains(m), "{sets:?}: {msg:?} lacks {m:?}");
    }
}

/// Every float key the validator used to skip is checked: non-finite and absurd values,
/// each naming its key path and the allowed range.
#[test]
fn every_float_key_is_range_checked() {
    let xia = "xia2023_four_track.toml";
    let cases: &[(&str, &[&str], &str)] = &[
        (xia, &["terrain.origin_m=[nan, 0.0]"], "terrain.origin_m[0]"),
        (xia, &["terrain.origin_m=[0.0, 1e9]"], "terrain.origin_m[1]"),
        (xia, &["terrain.height_m=inf"], "terrain.height_m"),
        (xia, &["vehicle.start_m=[nan, 0.0]"], "vehicle.start_m[0]"),
        (xia, &["vehicle.start_yaw_deg=nan"], "vehicle.start_yaw_deg"),
        (
            xia,
            &["vehicle.tracks[1].mount_m=[nan, 0.8, -0.7995]"],
            "vehicle.tracks[1].mount_m[0]",
        ),
        (
            xia,
            &["vehicle.current_mps=[inf, 0.0]"],
            "vehicle.current_mps[0]",
        ),
        (
            xia,
            &["vehicle.buoyancy_center_m=[0.0, 0.0, nan]"],
            "vehicle.buoyancy_center_m[2]",
        ),
        (
            xia,
            &["vehicle.loads.hitch_m=[nan, 0.0, 0.0]"],
            "vehicle.loads.hitch_m[0]",
        ),
        (
            xia,
            &["vehicle.loads.tow_n=[1e12, 0.0, 0.0]"],
            "vehicle.loads.tow_n[0]",
        ),
        (
            xia,
            &["vehicle.loads.constant_n=[0.0, nan, 0.0]"],
            "vehicle.loads.constant_n[1]",
        ),
        (
            xia,
            &["vehicle.loads.tow_anchor_x_m=-inf"],
            "vehicle.loads.tow_anchor_x_m",
        ),
        (
            "xia2023_plate.toml",
            &["plate.center_m=[nan, 0.0]"],
            "plate.center_m[0]",
        ),
        // A track system's positions by their index in the scene, whatever their order.
        (
            "xia2023_four_track_road_wheels.toml",
            &["vehicle.track_system.road_wheels_x_m=[0.3, 0.0, 5.0, -0.3]"],
            "vehicle.track_system.road_wheels_x_m[2]",
        ),
        (
            "xia2023_four_track_road_wheels.toml",
            &["vehicle.track_system.road_wheels_x_m=[nan, 0.0]"],
            "vehicle.track_system.road_wheels_x_m[0]",
        ),
        (
            "xia2023_four_track_road_wheels.toml",
            &["vehicle.track_system.carrier_rollers_x_m=[0.0, 3.0]"],
            "vehicle.track_system.carrier_rollers_x_m[1]",
        ),
        (
            "xia2023_four_track_road_wheels.toml",
            &["vehicle.track_system.road_wheel_drop_m=nan"],
            "vehicle.track_system.road_wheel_drop_m",
        ),
        // A road wheel larger than half its run (the run's profile must stay one a run
        // can take: within ± its length).
        (
            "xia2023_four_track_road_wheels.toml",
            &[
                "vehicle.track_system.road_wheel_radius_m=0.8",
                "vehicle.track_system.road_wheels_x_m=[0.0]",
            ],
            "vehicle.track_system.road_wheel_radius_m (at most half the shortest track's length)",
        ),
    ];
    for (name, sets, key) in cases {
        refused(name, sets, key, "allowed");
    }
    // Road wheels whose rims would overlap (0.1 m wheels 0.15 m apart).
    refused(
        "xia2023_four_track_road_wheels.toml",
        &["vehicle.track_system.road_wheels_x_m=[0.15, 0.0, -0.3525]"],
        "vehicle.track_system.road_wheels_x_m",
        "allowed at least two radii (0.2 m)",
    );
    let ssp = [
        "soil.shear.model=ssp",
        "soil.shear.k_omega_m=0.02",
        "soil.shear.tau_res_ratio=0.5",
        "soil.shear.cpm=0.5",
        "soil.shear.cpr=1.0",
        "soil.shear.kpm=3.4",
        "soil.shear.kpr=1.0",
    ];
    assert!(load("xia2023_plate.toml", &ssp).is_ok(), "a valid SSP soil");
    // SSP constants that miss docs/physics.md's conditions: the earlier Wang constants
    // (τ(∞) = τmax − 0.4·τres), a residual term off τres, a peak far above τmax. Measured
    // constants are the user's to run: one warning naming the key, not a refusal.
    let ssp_base = &ssp[..3];
    for (shape, key) in [
        (
            ["cpm=0.3", "cpr=0.1", "kpm=2.5", "kpr=0.5"],
            "soil.shear.cpm",
        ),
        (
            ["cpm=0.5", "cpr=0.8", "kpm=3.4", "kpr=1.0"],
            "soil.shear.cpr",
        ),
        (
            ["cpm=0.5", "cpr=1.0", "kpm=5.0", "kpr=1.0"],
            "soil.shear.kpm",
        ),
    ] {
        let mut sets: Vec<String> = ssp_base.iter().map(|s| s.to_string()).collect();
        sets.extend(shape.iter().map(|s| format!("soil.shear.{s}")));
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        let p = load("xia2023_plate.toml", &sets).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p.warnings.len(), 1, "{:?}", p.warnings);
        assert!(
            p.warnings[0].starts_with(&format!("{key}:")),
            "{:?}",
            p.warnings
        );
    }
    for (k, bad) in [
        ("cpm", "nan"),
        ("cpr", "inf"),
        ("kpm", "1e6"),
        ("kpr", "-inf"),
    ] {
        let mut sets = ssp.to_vec();
        let s = format!("soil.shear.{k}={bad}");
        sets.push(&s);
        refused(
            "xia2023_plate.toml",
            &sets,
            &format!("soil.shear.{k}"),
            "allowed",
        );
    }
}

/// Inputs that mean nothing: a vehicle or plate off the terrain, a report window outside
/// the run, a map region off the terrain.
#[test]
fn inputs_that_select_nothing_are_refused() {
    let xia = "xia2023_four_track.toml";
    refused(
        xia,
        &["vehicle.start_m=[24.0, 0.0]"],
        "vehicle.start_m",
        "inside the terrain",
    );
    refused(
        xia,
        &["vehicle.start_yaw_deg=90.0"],
        "vehicle.start_m",
        "inside the terrain",
    );
    refused(
        "xia2023_plate.toml",
        &["plate.center_m=[5.0, 0.0]"],
        "plate.center_m",
        "inside the terrain",
    );
    refused(
        xia,
        &["report.window_s=[50.0, 60.0]"],
        "report.window_s",
        "at least one output row",
    );
    refused(
        xia,
        &["report.window_s=[10.01, 10.02]", "output.every_s=0.1"],
        "report.window_s",
        "at least one output row",
    );
    // A run shortened below the scene's window is told the window that covers it.
    refused(
        xia,
        &["sim.duration_s=3"],
        "report.window_s",
        "to sim.duration_s = 3 s (the whole run: [0, 3])",
    );
    assert!(
        load(xia, &["report.window_s=[40.0, 100.0]"]).is_ok(),
        "overlapping windows are fine"
    );
    // Rows and the settle in whole steps: 0.1 s is 12.5 steps of 8 ms.
    refused(
        xia,
        &["sim.dt_s=0.008"],
        "output.every_s",
        "a whole number of sim.dt_s = 0.008 s steps (this is 12.500)",
    );
    refused(
        xia,
        &["sim.settle_s=4.01"],
        "sim.settle_s",
        "a whole number of sim.dt_s",
    );
    // Xia's start has no settling: a settle time beside it is refused, not ignored.
    refused(
        xia,
        &["sim.start=\"touching\""],
        "sim.settle_s",
        "4 s with sim.start = \"touching\"",
    );
    refused(xia, &["sim.start=\"dropped\""], "sim", "touching");
    assert!(load(xia, &["sim.dt_s=0.005"]).is_ok());
    // A region entirely off the terrain, refused before the run starts.
    let out = std::env::temp_dir().join(format!("rutgrid-rob-region-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args([
            "run",
            scene(xia).to_str().unwrap(),
            "--adapter",
            "cpu",
            "--quiet",
        ])
        .args(["--region", "100:101:0:1", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--region") && err.contains("outside the terrain"),
        "{err}"
    );
    // Refused before the run, not after it: a run writes its time series first.
    assert!(!out.join("timeseries.csv").exists());
}

/// Kernels that corrupt the soil force on the first footprint from step `after` on (to
/// exercise the run's own checks; the CPU twin does the work): component `slot` becomes
/// `value`.
struct Corrupt {
    inner: Box<dyn Kernels>,
    after: u32,
    steps: u32,
    slot: usize,
    value: f32,
}

impl Corrupt {
    fn spoil(&mut self, mut w: Vec<f32>) -> Vec<f32> {
        self.steps += 1;
        if self.steps > self.after {
            w[self.slot] = self.value;
        }
        w
    }
}

impl Kernels for Corrupt {
    fn reserve_slots(&mut self, slots: usize) -> Result<(), Error> {
        self.inner.reserve_slots(slots)
    }
    fn write_tiles(&mut self, slots: &[u32], cells: &[rutgrid::grid::Cell]) -> Result<(), Error> {
        self.inner.write_tiles(slots, cells)
    }
    fn read_slots(&mut self, n: usize) -> Result<Vec<rutgrid::grid::Cell>, Error> {
        self.inner.read_slots(n)
    }
    fn read_tiles(&mut self, slots: &[u32]) -> Result<Vec<rutgrid::grid::Cell>, Error> {
        self.inner.read_tiles(slots)
    }
    fn max_slots(&self) -> usize {
        self.inner.max_slots()
    }
    fn run(&mut self, passes: &[Pass], i: &StepInputs) -> Result<Vec<f32>, Error> {
        let w = self.inner.run(passes, i)?;
        Ok(if passes.contains(&Pass::Reduce) {
            self.spoil(w)
        } else {
            w
        })
    }
    fn render(
        &mut self,
        p: &RenderParams,
        table: &[u32],
        lut: &[u32],
        soil: &rutgrid::soil::SoilTable,
    ) -> Result<RenderedMap, Error> {
        self.inner.render(p, table, lut, soil)
    }
    fn describe(&self) -> BackendInfo {
        self.inner.describe()
    }
}

fn coarse_xia(sets: &[&str]) -> Params {
    let mut all = vec![
        "terrain.cell_m=0.05",
        "sim.dt_s=0.004",
        "sim.settle_s=1.0",
        "sim.duration_s=2.0",
        "report.window_s=[0.0, 2.0]",
    ];
    all.extend_from_slice(sets);
    scene_with("xia2023_four_track.toml", &all)
}

/// A non-finite soil force stops the run, naming the track and the time; the rows before
/// it are all finite, and the status is not "ok".
#[test]
fn a_non_finite_soil_force_stops_the_run_and_names_it() {
    let k = Corrupt {
        inner: cpu_kernels(),
        after: 400,
        steps: 0,
        slot: rutgrid::wrench::W_FZ,
        value: f32::NAN,
    };
    let mut sim = Simulation::vehicle(coarse_xia(&[]), Box::new(k)).unwrap();
    let rows = sim.record().unwrap();
    let status = sim.status().to_string();
    assert!(
        status.starts_with("stopped at t = ")
            && status.contains("soil force on track front_left is not finite"),
        "{status}"
    );
    assert!(!rows.is_empty());
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
}

/// A vehicle rolled over (a soil moment no vehicle meets, finite) stops physically once a
/// track turns past vertical, naming it, and keeps its rows, as when a track leaves the
/// terrain. Its poses' roll, an arcsine, reads a track upside down as level.
#[test]
fn a_vehicle_rolled_past_vertical_stops_the_run_and_names_the_track() {
    let k = Corrupt {
        inner: cpu_kernels(),
        after: 400,
        steps: 0,
        slot: rutgrid::wrench::W_MX,
        value: 2.0e6,
    };
    // Its tracks on the frame, on a terrain wide enough to roll over on.
    let p = scene_with(
        "xia2023_four_track_fixed.toml",
        &[
            "terrain.cell_m=0.05",
            "sim.dt_s=0.004",
            "sim.settle_s=1.0",
            "sim.duration_s=2.0",
            "report.window_s=[0.0, 2.0]",
            "terrain.size_m=[29.0, 20.0]",
            "terrain.origin_m=[-3.5, -10.0]",
        ],
    );
    let mut sim = Simulation::vehicle(p, Box::new(k)).unwrap();
    let rows = sim.record().unwrap();
    let status = sim.status().to_string();
    assert!(
        status.starts_with("stopped at t = ")
            && status.contains(": track front_left turned past vertical (")
            && status.ends_with("° from upright)"),
        "{status}"
    );
    assert!(!rows.is_empty());
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
}

/// A plate whose force turns non-finite: the row check stops the run, naming the column.
#[test]
fn a_non_finite_row_stops_the_run_and_names_the_column() {
    let k = Corrupt {
        inner: cpu_kernels(),
        after: 20,
        steps: 0,
        slot: rutgrid::wrench::W_FZ,
        value: f32::NAN,
    };
    let p = scene_with(
        "xia2023_plate.toml",
        &["terrain.cell_m=0.02", "plate.rate_mps=0.2"],
    );
    let mut sim = Simulation::plate(p, Box::new(k)).unwrap();
    let rows = sim.record().unwrap();
    let status = sim.status();
    assert!(
        status.contains("is not finite") && status.contains("stopped at t = "),
        "{status}"
    );
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
}

/// A vehicle lifted off the ground by its loads is reported as not touching the soil,
/// not as an "ok" run.
#[test]
fn a_vehicle_that_never_touches_the_soil_is_reported() {
    let p = coarse_xia(&["vehicle.loads.constant_n=[0.0, 0.0, 1.0e7]"]);
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    sim.record().unwrap();
    assert!(
        sim.status()
            .contains("no track touches the soil after settling"),
        "{}",
        sim.status()
    );
}

/// A stiff soil on which the vehicle bounces at the scene's step (issue 39, class 14):
/// Wong's heavy clay at 25 % moisture (n = 0.13, a nearly rigid contact for this vehicle)
/// at 9.09 ms, off the soil on a third of the late settling steps. It is stopped at t = 0
/// with why — the steps off the soil, the step, the static sinkage against the cell — not
/// run on as a bounce, nor reported as "no track touches"; at 0.5 ms it lands now and
/// then (0.3 % of the steps) and runs.
#[test]
fn a_vehicle_that_does_not_settle_is_stopped_with_why() {
    let stiff = [
        "soil.preset=heavy_clay_wes_25",
        "terrain.cell_m=0.08",
        // The bounce as it was measured: Ci = 5 % (Xia's velocity law, the scene's now,
        // gives almost no internal resistance at rest, and this vehicle then lands).
        "vehicle.internal_resistance=constant",
        "vehicle.ci=0.05",
        "sim.dt_s=0.0090909",
        "sim.settle_s=2.0",
        "sim.duration_s=0.5",
        "report.window_s=[0.0, 0.5]",
    ];
    let st = run_status(coarse_xia(&stiff));
    contains_all(
        &st,
        &[
            "stopped at t = 0.000 s: the vehicle does not settle",
            "settling steps",
            "sim.dt_s = 0.0090909 s",
            "bounces",
            "static sinkage",
            "terrain.cell_m",
        ],
    );
    let mut fine = stiff.to_vec();
    fine[4] = "sim.dt_s=0.0005";
    let mut sim = Simulation::vehicle(coarse_xia(&fine), cpu_kernels()).unwrap();
    sim.record().unwrap();
    assert_eq!(sim.status(), "ok");
}

/// A short run from rest (issue 39, class 13): 0.2 s after settling, the tracks still spin
/// up (slip 1.14, reported "stalled" before) while the vehicle gains speed; that is a
/// start, not a stall.
#[test]
fn a_short_run_from_rest_is_not_a_stall() {
    let p = coarse_xia(&[
        "terrain.cell_m=0.08",
        "sim.settle_s=0.4",
        "sim.dt_s=0.0090909",
        "sim.duration_s=0.2",
        "report.window_s=[0.0, 0.2]",
    ]);
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    sim.record().unwrap();
    assert_eq!(sim.status(), "ok");
}

/// A valid state: a short coarse run's saved grid, and an untouched one.
fn saved_state(steps: bool) -> Vec<u8> {
    let p = coarse_xia(&["sim.duration_s=0.2"]);
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    if steps {
        sim.record().unwrap();
    }
    let path =
        std::env::temp_dir().join(format!("rutgrid-rob-{}-{steps}.state", std::process::id()));
    save_state(&mut sim, &path).unwrap();
    let b = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    b
}

/// Re-seal a payload edit: recompute the prefix's lengths and checksum, as a forger would.
fn reseal(mut b: Vec<u8>) -> Vec<u8> {
    let payload_len = (b.len() - 40) as u64;
    b[24..32].copy_from_slice(&payload_len.to_le_bytes());
    let crc = crc32fast::hash(&b[40..]) as u64;
    b[32..40].copy_from_slice(&crc.to_le_bytes());
    b
}

/// The JSON header of a state and the rest of its payload.
fn split_header(b: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let hl = u64::from_le_bytes(b[16..24].try_into().unwrap()) as usize;
    (
        serde_json::from_slice(&b[40..40 + hl]).unwrap(),
        b[40 + hl..].to_vec(),
    )
}

fn with_header(b: &[u8], h: &serde_json::Value, rest: &[u8]) -> Vec<u8> {
    let json = serde_json::to_vec(h).unwrap();
    let mut out = b[..40].to_vec();
    out[16..24].copy_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(rest);
    reseal(out)
}

fn refuse_state(b: &[u8], must: &str) {
    let e = parse_state(b)
        .err()
        .unwrap_or_else(|| panic!("accepted ({must})"));
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains(must), "{e:?} lacks {must:?}");
}

/// A state from a scene with a soil map (the left part of the Xia terrain on a second
/// soil) keeps the table and the map; a forged map id, soil table, map size or extent is
/// refused in one line, as the rest of the file is.
#[test]
fn forged_soil_tables_and_maps_in_states_are_refused() {
    let p = coarse_xia(&[
        "sim.duration_s=0.2",
        "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
        "soil_map={polygons=[{soil=1,points=[[-4.0,-2.0],[0.0,-2.0],[0.0,2.0],[-4.0,2.0]]}]}",
    ]);
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    sim.record().unwrap();
    let path = std::env::temp_dir().join(format!("rutgrid-rob-{}-soils.state", std::process::id()));
    save_state(&mut sim, &path).unwrap();
    let good = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    let st = parse_state(&good).expect("a state with a soil map loads");
    let map = st.soil_map.as_ref().expect("its map");
    assert!(map.ids.contains(&0) && map.ids.contains(&1));
    assert_eq!(st.soils, *sim.grid().soils());
    let mut bad_id = good.clone();
    *bad_id.last_mut().unwrap() = 9;
    refuse_state(&reseal(bad_id), "soil id 9; allowed 0…7");
    let (h, rest) = split_header(&good);
    let mut few = h.clone();
    few["soils"].as_array_mut().unwrap().pop();
    refuse_state(&with_header(&good, &few, &rest), "7 soils with a soil map");
    let mut none = h.clone();
    none.as_object_mut().unwrap().remove("soil_map");
    let without_ids = &rest[..rest.len() - (map.width * map.height) as usize];
    refuse_state(
        &with_header(&good, &none, without_ids),
        "8 soils with no soil map",
    );
    let mut wide = h.clone();
    wide["soil_map"]["width"] = (map.width + 1).into();
    refuse_state(&with_header(&good, &wide, &rest), "the header describes");
    let mut flat = h.clone();
    flat["soil_map"]["size_m"] = serde_json::json!([0.0, 3.2]);
    refuse_state(&with_header(&good, &flat, &rest), "size > 0");
    let mut other = h.clone();
    other["soils"][0] = h["soils"][1].clone();
    refuse_state(&with_header(&good, &other, &rest), "soils[0] differs");
}

/// Truncated, padded, bit-flipped, forged and foreign state files are refused in one line;
/// the crafted 2^20 × 2^20 grid with one tile no longer passes as a tiny one.
#[test]
fn damaged_and_forged_states_are_refused() {
    let good = saved_state(true);
    assert!(parse_state(&good).is_ok());
    refuse_state(&good[..good.len() - 1], "truncated or padded");
    refuse_state(&good[..30], "truncated");
    let mut padded = good.clone();
    padded.push(0);
    refuse_state(&padded, "truncated or padded");
    let mut flipped = good.clone();
    let at = flipped.len() - 100;
    flipped[at] ^= 0x10;
    refuse_state(&flipped, "checksum");
    refuse_state(b"PK\x03\x04 not a state at all, a zip file", "bad magic");
    let mut v2 = good.clone();
    v2[8..12].copy_from_slice(&2u32.to_le_bytes());
    refuse_state(&v2, "format version 2");
    let (h, rest) = split_header(&good);
    // The crafted grid: 2^20 × 2^20 cells, one stored tile.
    let mut huge = h.clone();
    huge["nx"] = (1u32 << 20).into();
    huge["ny"] = (1u32 << 20).into();
    refuse_state(&with_header(&good, &huge, &rest), "exceeds");
    let mut zero = h.clone();
    zero["nx"] = 0.into();
    refuse_state(&with_header(&good, &zero, &rest), "grid of 0");
    let mut cell = h.clone();
    cell["cell_m"] = 0.0.into();
    refuse_state(&with_header(&good, &cell, &rest), "cell_m = 0");
    let mut more = h.clone();
    more["stored_tiles"] = (h["stored_tiles"].as_u64().unwrap() + 1).into();
    refuse_state(&with_header(&good, &more, &rest), "the header describes");
    let mut hm = h.clone();
    hm["surface"] = serde_json::json!({"Heightmap": {"width": 4, "height": 4, "scale": 1.0, "offset": 0.0, "values": []}});
    refuse_state(
        &with_header(&good, &hm, &rest),
        "heightmap of 4 × 4 px with 0 values",
    );
    let mut soil = h.clone();
    soil["soil"][0] = 99.into();
    refuse_state(
        &with_header(&good, &soil, &rest),
        "soil record: pressure_model = 99",
    );
    // A table entry pointing past the stored tiles.
    let hl = serde_json::to_vec(&h).unwrap().len();
    let mut table = good.clone();
    table[40 + hl..40 + hl + 4].copy_from_slice(&1_000_000u32.to_le_bytes());
    refuse_state(&reseal(table), "tile table");
}

/// An untouched grid (no stored tile) is a valid state and renders, on the GPU path (no
/// undersized buffer) and on the CPU twin.
#[test]
fn an_untouched_grid_is_a_valid_state_and_renders() {
    let b = saved_state(false);
    let st = parse_state(&b).unwrap();
    assert!(st.cells.is_empty());
    for kernels in [gpu_kernels(), cpu_kernels()] {
        let map = render_state(&st, kernels, &MapRequest::default()).unwrap();
        assert!(map.width > 0 && map.pixels.len() == (map.width * map.height) as usize);
    }
}

// ---- fuzzing -------------------------------------------------------------------------

const SHIPPED: &[&str] = &[
    "xia2023_four_track.toml",
    "xia2023_plate.toml",
    "lete_sand_track.toml",
    "janarthanan2024_two_track.toml",
    "xia2023_four_track_bulldozing.toml",
];

/// Replacement values of every TOML type, including the ones that broke things before.
const VALUES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e30",
    "-1e30",
    "0.0",
    "1e-30",
    "\"text\"",
    "true",
    "[]",
    "[1.0]",
    "[nan, nan, nan]",
    "{}",
    "{ a = 1 }",
    "2147483648",
    "-0.0",
    "[1.0, 2.0, 3.0, 4.0, 5.0]",
];

/// The shipped sweep files the sweep property mutates.
const SWEEPS: &[&str] = &["small_xia_speed.toml", "two_vs_four_strength.toml"];

/// Names a sweep file might carry: plain ones, and ones built to break out of a script.
const EVIL_NAMES: &[&str] = &[
    "plain name-1.0",
    "x\ntouch /tmp/rutgrid-canary",
    "x$(touch /tmp/rutgrid-canary)",
    "x`touch /tmp/rutgrid-canary`",
    "x'; touch /tmp/rutgrid-canary; '",
    "x\"; touch /tmp/rutgrid-canary; \"",
    "",
    "a very long name that is far longer than sixty-four characters, which is refused",
];

/// One mutation of a scene's text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Cut the text at this fraction of its length.
    Truncate(f64),
    /// Replace the value of the k-th `key = value` line.
    Value(usize, usize),
    /// Delete the k-th line.
    Delete(usize),
    /// Add an unknown key after the k-th line.
    Unknown(usize),
    /// Rename the key of the k-th assignment.
    Rename(usize),
    /// Multiply every number of the k-th assignment by `FACTORS[f]` (near-valid scenes
    /// that reach validation and the run).
    Scale(usize, usize),
}

const FACTORS: &[f64] = &[0.0, -1.0, 0.5, 2.0, 10.0, 1e3, 1e-3, 1e9];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0f64..1.0).prop_map(Mutation::Truncate),
        (0usize..400, 0..VALUES.len()).prop_map(|(k, v)| Mutation::Value(k, v)),
        (0usize..400).prop_map(Mutation::Delete),
        (0usize..400).prop_map(Mutation::Unknown),
        (0usize..400).prop_map(Mutation::Rename),
        (0usize..400, 0..FACTORS.len()).prop_map(|(k, f)| Mutation::Scale(k, f)),
    ]
}

fn mutate(text: &str, ms: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for m in ms {
        let assigns: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].contains(" = ") && !lines[i].trim_start().starts_with('#'))
            .collect();
        match *m {
            Mutation::Truncate(f) => {
                let t = lines.join("\n");
                let mut cut = (t.len() as f64 * f) as usize;
                while !t.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = t[..cut].lines().map(String::from).collect();
            }
            Mutation::Value(k, v) if !assigns.is_empty() => {
                let i = assigns[k % assigns.len()];
                let key = lines[i].split(" = ").next().unwrap().to_string();
                lines[i] = format!("{key} = {}", VALUES[v]);
            }
            Mutation::Delete(k) if !lines.is_empty() => {
                lines.remove(k % lines.len());
            }
            Mutation::Unknown(k) if !lines.is_empty() => {
                lines.insert(k % lines.len() + 1, "no_such_key = 1.0".into());
            }
            Mutation::Scale(k, f) if !assigns.is_empty() => {
                let i = assigns[k % assigns.len()];
                let (key, value) = lines[i].split_once(" = ").unwrap();
                let scaled: Vec<String> = value
                    .split([',', '[', ']', ' '])
                    .map(|tok| match tok.parse::<f64>() {
                        Ok(v) => format!("{:?}", v * FACTORS[f]),
                        Err(_) => tok.to_string(),
                    })
                    .collect();
                // Rebuild arrays with the same punctuation.
                let mut out = String::new();
                let mut it = scaled.into_iter();
                for ch in value.chars() {
                    if matches!(ch, ',' | '[' | ']' | ' ') {
                        out.push_str(&it.next().unwrap_or_default());
                        out.push(ch);
                    }
                }
                out.push_str(&it.next().unwrap_or_default());
                lines[i] = format!("{key} = {out}");
            }
            Mutation::Rename(k) if !assigns.is_empty() => {
                let i = assigns[k % assigns.len()];
                lines[i] = format!("x{}", lines[i].trim_start());
            }
            _ => {}
        }
    }
    lines.join("\n") + "\n"
}

fn fuzz_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("rutgrid-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    /// Mutated shipped scenes (values of every type, deleted, renamed and unknown keys,
    /// truncation) resolve or are refused: never a panic, one line naming the file.
    #[test]
    fn mutated_scenes_resolve_or_are_refused_in_one_line(
        which in 0..SHIPPED.len(),
        ms in prop::collection::vec(mutation(), 1..4),
    ) {
        let text = std::fs::read_to_string(scene(SHIPPED[which])).unwrap();
        let path = fuzz_dir().join(SHIPPED[which]);
        let res = std::panic::catch_unwind(|| {
            rutgrid::scene::parse(&mutate(&text, &ms), &path, &[])
                .map_err(Error::from)
                .and_then(|s| Params::from_scene(&s))
                .map(|_| ())
        });
        let res = res.map_err(|_| TestCaseError::fail(format!("panicked on {ms:?}")))?;
        if let Err(e) = res {
            let msg = e.to_string();
            prop_assert_eq!(msg.lines().count(), 1, "{}", msg);
            prop_assert!(msg.contains(SHIPPED[which]), "{}", msg);
        }
    }

    /// Mutated shipped sweep files, and hostile names (newlines, quotes, `$()`, backticks),
    /// parse and expand or are refused in one line, never a panic; a name the launchers
    /// accept holds nothing a shell reads as code.
    #[test]
    fn mutated_sweep_files_are_refused_in_one_line_or_safe(
        which in 0..SWEEPS.len(),
        ms in prop::collection::vec(mutation(), 0..4),
        evil in 0..EVIL_NAMES.len(),
    ) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps").join(SWEEPS[which]);
        let text = std::fs::read_to_string(&path).unwrap();
        let text = format!("name = {}\n{}", toml::Value::String(EVIL_NAMES[evil].into()),
            text.lines().filter(|l| !l.starts_with("name")).collect::<Vec<_>>().join("\n"));
        let text = mutate(&text, &ms);
        let res = std::panic::catch_unwind(|| {
            let s = rutgrid::sweep::SweepFile::parse(&text, &path)?;
            if let Some(n) = &s.name {
                rutgrid::sweep::LauncherOptions::default().check(n, Path::new("/tmp/s"), &path)?;
                assert!(n.chars().all(|c| c.is_ascii_alphanumeric() || " _.-".contains(c)), "{n:?}");
            }
            s.combinations(s.scenes.as_ref().map_or(1, |v| v.len())).map(|_| ())
        });
        let res = res.map_err(|_| TestCaseError::fail(format!("panicked on {ms:?}")))?;
        if let Err(e) = res {
            let msg = e.to_string();
            prop_assert_eq!(msg.lines().count(), 1, "{}", msg);
        }
    }

    /// A valid state with bit flips, truncation, padding or forged length fields (checksum
    /// recomputed) is refused in one line or, if still consistent, renders on the CPU
    /// twin: never a panic, never a hang.
    #[test]
    fn damaged_states_are_refused_or_render(
        flips in prop::collection::vec((0usize..1 << 20, 0u8..8), 0..4),
        cut in prop::option::of(0usize..1 << 20),
        pad in 0usize..3,
        forge in prop::option::of((0usize..40, any::<u8>())),
        seal in any::<bool>(),
    ) {
        let good = state_fixture();
        let mut b = good.to_vec();
        for (at, bit) in &flips {
            let i = at % b.len();
            b[i] ^= 1 << bit;
        }
        if let Some((at, v)) = forge {
            b[at] = v;
        }
        if let Some(c) = cut {
            b.truncate(c % b.len());
        }
        b.extend(std::iter::repeat_n(0u8, pad));
        if seal && b.len() >= 40 {
            b = reseal(b);
        }
        let res = std::panic::catch_unwind(|| match parse_state(&b) {
            Ok(st) => render_state(&st, cpu_kernels(), &MapRequest {
                size: Some((64, 16)),
                ..Default::default()
            })
            .map(|_| ())
            .map_err(|e| e.to_string()),
            Err(e) => Err(e),
        });
        let res = res.map_err(|_| TestCaseError::fail("panicked"))?;
        if let Err(e) = res {
            prop_assert_eq!(e.lines().count(), 1, "{}", e);
        }
    }
}

fn state_fixture() -> &'static [u8] {
    static S: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    S.get_or_init(|| saved_state(true))
}

/// The binary on mutated scenes (CPU twin, a coarse grid and a short run so that valid
/// ones finish quickly): exit 0, or non-zero with at most 4 lines on stderr and no panic
/// (a hang is killed after [`HANG_S`]); and nothing incomplete in `--out` (no temp files, every CSV and
/// JSON parses, every PNG decodes).
#[test]
fn the_binary_on_mutated_scenes_fails_cleanly() {
    let mut rng = Rng(0x5eed_cafe);
    let cases = 120;
    let mut succeeded = 0;
    let t_all = Instant::now();
    for case in 0..cases {
        let which = rng.pick(SHIPPED.len() as u32) as usize;
        let ms: Vec<Mutation> = (0..1 + rng.pick(3))
            .map(|_| match rng.pick(8) {
                0 => Mutation::Truncate(rng.f(0.0, 1.0) as f64),
                1 => Mutation::Value(
                    rng.pick(400) as usize,
                    rng.pick(VALUES.len() as u32) as usize,
                ),
                2 => Mutation::Delete(rng.pick(400) as usize),
                3 => Mutation::Unknown(rng.pick(400) as usize),
                4 => Mutation::Rename(rng.pick(400) as usize),
                _ => Mutation::Scale(
                    rng.pick(400) as usize,
                    rng.pick(FACTORS.len() as u32) as usize,
                ),
            })
            .collect();
        let text = std::fs::read_to_string(scene(SHIPPED[which])).unwrap();
        let dir = fuzz_dir().join(format!("cli{case}"));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(SHIPPED[which]);
        std::fs::write(&path, mutate(&text, &ms)).unwrap();
        let out = dir.join("out");
        let cmd = if SHIPPED[which].contains("plate") {
            "plate"
        } else if SHIPPED[which].contains("lete") {
            "drawbar"
        } else {
            "run"
        };
        let mut c = Command::new(env!("CARGO_BIN_EXE_rutgrid"));
        c.env_remove("XDG_RUNTIME_DIR")
            .args([
                cmd,
                path.to_str().unwrap(),
                "--adapter",
                "cpu",
                "--quiet",
                "--out",
            ])
            .arg(&out)
            .args(["--set", "terrain.cell_m=0.05"]);
        match cmd {
            "run" => {
                c.args(["--set", "sim.duration_s=0.3", "--set", "sim.settle_s=0.2"])
                    .args(["--set", "report.window_s=[0.0, 0.3]"]);
            }
            "drawbar" => {
                c.args(["--slip", "0.1:0.1:0.1"]);
            }
            _ => {}
        }
        let o = output_within(c, Duration::from_secs(HANG_S))
            .unwrap_or_else(|| panic!("case {case} {ms:?}: still running after {HANG_S} s"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "case {case} {ms:?}: {err}");
        if o.status.success() {
            succeeded += 1;
        } else {
            assert!(err.lines().count() <= 4, "case {case} {ms:?}: {err}");
        }
        if out.exists() {
            for f in std::fs::read_dir(&out).unwrap() {
                let f = f.unwrap().path();
                let name = f.file_name().unwrap().to_string_lossy().into_owned();
                assert!(
                    !name.ends_with(".tmp"),
                    "case {case}: temp file {name} left"
                );
                let bytes = std::fs::read(&f).unwrap_or_default();
                match f.extension().and_then(|e| e.to_str()) {
                    Some("json") => {
                        serde_json::from_slice::<serde_json::Value>(&bytes)
                            .unwrap_or_else(|e| panic!("case {case}: {name}: {e}"));
                    }
                    Some("csv") => {
                        let mut r = csv::Reader::from_reader(&bytes[..]);
                        let n = r.headers().unwrap().len();
                        for rec in r.records() {
                            assert_eq!(rec.unwrap().len(), n, "case {case}: {name}");
                        }
                    }
                    Some("png") => {
                        image::load_from_memory(&bytes)
                            .unwrap_or_else(|e| panic!("case {case}: {name}: {e}"));
                    }
                    _ => {}
                }
            }
        }
    }
    eprintln!(
        "{cases} CLI fuzz cases ({succeeded} ran to the end) in {:?}",
        t_all.elapsed()
    );
}

/// A hang guard, not a speed bound: a child still running after this long is killed, so a
/// hang fails its test naming the case instead of stalling the suite. The slowest child it
/// guards runs for seconds; nothing here asserts how long a case took [s].
const HANG_S: u64 = 300;

/// Run `c` to its end, or kill it after `limit` (then `None`).
fn output_within(mut c: Command, limit: Duration) -> Option<std::process::Output> {
    use std::process::Stdio;
    let mut child = c
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn rutgrid");
    let t = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        if t.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A map so small that a pixel would pool more cells than one kernel loop may visit is
/// refused with the smallest size that works, instead of silently dropping cells.
#[test]
fn a_map_too_small_for_its_grid_is_refused() {
    let spec = rutgrid::grid::GridSpec {
        nx: 20_000,
        ny: 4_000,
        cell_m: 0.01,
        x0: 0.0,
        y0: 0.0,
    };
    let mut g = flat_grid(spec, xia_soil(), cpu_kernels());
    let e = g
        .render(&MapRequest {
            size: Some((2, 2)),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("at most 65535") && e.contains("use at least 80x16 px"),
        "{e}"
    );
    assert!(g
        .render(&MapRequest {
            size: Some((80, 16)),
            ..Default::default()
        })
        .is_ok());
}

/// The names of the entries in `dir`.
fn names_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// The address space the binary may map in [`run_bounded`] [KiB]: room for lavapipe and a
/// run's grid, far below what the refused inputs would need (16 GB and more), so a refusal
/// that came after an allocation of the need fails the test at once (the allocation fails
/// and the process aborts), on any machine however fast or busy.
const ADDRESS_SPACE_KIB: u64 = 4 << 20;

/// How the binary meets [`run_bounded`]'s call.
#[derive(Clone, Copy, PartialEq)]
enum Adapter {
    /// As the environment picks it.
    Any,
    /// None can be opened (`WGPU_ADAPTER_NAME` names none): a refusal made after the
    /// adapter was opened, that is after the run started, would be that one instead.
    None,
}

/// Run the binary with a private TMPDIR, an 8 GiB memory budget and at most
/// [`ADDRESS_SPACE_KIB`] of address space; (exit code, stderr, whatever was left in that
/// TMPDIR).
fn run_bounded(args: &[&str], tmp: &Path, adapter: Adapter) -> (i32, String, Vec<String>) {
    let _ = std::fs::remove_dir_all(tmp);
    std::fs::create_dir_all(tmp).unwrap();
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg(format!(
            "ulimit -v {ADDRESS_SPACE_KIB} && exec \"$0\" \"$@\""
        ))
        .arg(env!("CARGO_BIN_EXE_rutgrid"))
        .args(args)
        .env_remove("XDG_RUNTIME_DIR")
        .env("TMPDIR", tmp)
        .env("RUTGRID_MEMORY_GB", "8");
    if adapter == Adapter::None {
        c.env("WGPU_ADAPTER_NAME", "no adapter has this name");
    }
    let o = c.output().unwrap();
    let left = names_in(tmp);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        left,
    )
}

/// A 16-bit grayscale PNG whose header claims `w` × `h` pixels (no pixel data follows).
fn png_header(w: u32, h: u32) -> Vec<u8> {
    png_header_bits(w, h, 16)
}

/// A grayscale PNG of `bits` per pixel whose header claims `w` × `h` pixels.
fn png_header_bits(w: u32, h: u32, bits: u8) -> Vec<u8> {
    let mut v = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([bits, 0, 0, 0, 0]);
    v.extend(13u32.to_be_bytes());
    v.extend(&ihdr);
    v.extend(crc32fast::hash(&ihdr).to_be_bytes());
    // An empty IDAT (the decoder reads the header up to the first one) and IEND.
    for name in [&b"IDAT"[..], &b"IEND"[..]] {
        v.extend(0u32.to_be_bytes());
        v.extend(name);
        v.extend(crc32fast::hash(name).to_be_bytes());
    }
    v
}

/// Inputs that would need 16 GB or more are refused before anything is allocated (the binary
/// runs in 4 GiB of address space, [`run_bounded`]): exit 1, one line naming the input, the
/// need and the budget; nothing is left in TMPDIR or beside the target.
#[test]
fn inputs_needing_more_memory_than_the_budget_are_refused_at_once() {
    let base = std::env::temp_dir().join(format!("rutgrid-rob-mem-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let xia = scene("xia2023_four_track.toml");
    let plate = scene("xia2023_plate.toml");
    let out = base.join("out");
    let o = out.to_str().unwrap();
    // A plate of 19 m × 19 m on a 1 mm grid: 1.4 million tiles in one step.
    let big_plate = [
        "plate",
        plate.to_str().unwrap(),
        "--out",
        o,
        "--set",
        "terrain.cell_m=0.001",
        "--set",
        "terrain.size_m=[20.0, 20.0]",
        "--set",
        "plate.length_m=19.0",
        "--set",
        "plate.width_m=19.0",
    ];
    // The export of a 4e8-cell terrain: 19 GB of cells.
    let big_export = [
        "run",
        xia.to_str().unwrap(),
        "--out",
        o,
        "--export",
        "--set",
        "terrain.cell_m=0.001",
        "--set",
        "terrain.size_m=[40.0, 10.0]",
        "--set",
        "terrain.origin_m=[-5.0, -5.0]",
    ];
    // A heightmap whose header says 100 000 × 100 000 px: 40 GB to decode.
    std::fs::write(base.join("huge.png"), png_header(100_000, 100_000)).unwrap();
    let hm = format!(
        "terrain.heightmap={:?}",
        base.join("huge.png").display().to_string()
    );
    let big_hm = [
        "run",
        xia.to_str().unwrap(),
        "--out",
        o,
        "--set",
        "terrain.surface=heightmap",
        "--set",
        &hm,
    ];
    // A soil map whose header says 200 000 × 100 000 px of 8 bits: 40 GB to decode.
    std::fs::write(
        base.join("huge-map.png"),
        png_header_bits(200_000, 100_000, 8),
    )
    .unwrap();
    let map = format!(
        "soil_map.image={:?}",
        base.join("huge-map.png").display().to_string()
    );
    let big_map = [
        "run",
        xia.to_str().unwrap(),
        "--out",
        o,
        "--set",
        "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]",
        "--set",
        &map,
    ];
    // A state file of 20 GB (sparse) that starts like one.
    let st = base.join("huge.state");
    {
        use std::io::Write;
        let mut f = std::fs::File::create(&st).unwrap();
        f.write_all(b"RUTGRIDS").unwrap();
        f.set_len(20 << 30).unwrap();
    }
    let png_out = base.join("r.png");
    let big_state = [
        "render",
        st.to_str().unwrap(),
        "--out",
        png_out.to_str().unwrap(),
    ];
    for (args, must) in [
        (&big_plate[..], "tiles"),
        (&big_export[..], "--export"),
        (&big_hm[..], "terrain.heightmap"),
        (&big_map[..], "soil_map.image"),
        (&big_state[..], "huge.state"),
    ] {
        let (code, err, left) = run_bounded(args, &base.join("tmp"), Adapter::Any);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(must), "{args:?}: {err}");
        assert!(left.is_empty(), "{args:?} left {left:?} in TMPDIR");
        assert!(!out.exists() && !png_out.exists(), "{args:?} left outputs");
    }
    let (_, err, _) = run_bounded(&big_export, &base.join("tmp"), Adapter::Any);
    assert!(
        err.contains("GiB") && err.contains("budget is 8.00 GiB"),
        "{err}"
    );
    let _ = std::fs::remove_file(&st);
}

/// Refusals name their culprit and come before any work; two inputs once refused work.
#[test]
fn refusals_come_first_and_name_their_culprit() {
    let base = std::env::temp_dir().join(format!("rutgrid-rob-first-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    let tmp = base.join("tmp");
    // validate --out naming a file: refused at once, not after the whole run (with no
    // adapter to open, a refusal after the first case would be about the adapter).
    let file = base.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let (code, err, _) = run_bounded(
        &["validate", "--quick", "--out", file.to_str().unwrap()],
        &tmp,
        Adapter::None,
    );
    assert!(
        code == 1 && err.contains("--out") && err.contains("is a file; allowed a folder"),
        "{err}"
    );
    // compare with an absurd track count names the argument and the range.
    let (code, err, _) = run_bounded(
        &[
            "compare",
            "x:1000000",
            "y:2",
            "--out",
            base.join("c").to_str().unwrap(),
        ],
        &tmp,
        Adapter::Any,
    );
    assert!(
        code == 1 && err.contains("x:1000000") && err.contains("1…8"),
        "{err}"
    );
    // A map the device could not hold is refused before the run, naming --size (no adapter
    // to open, as above).
    let xia = scene("xia2023_four_track.toml");
    let (code, err, _) = run_bounded(
        &[
            "run",
            xia.to_str().unwrap(),
            "--out",
            base.join("m").to_str().unwrap(),
            "--size",
            "16384x16384",
        ],
        &tmp,
        Adapter::None,
    );
    assert!(code == 1 && err.contains("--size 16384x16384"), "{err}");
    assert!(!base.join("m").exists());
    // An empty heightmap path names the key.
    let e = load(
        "xia2023_four_track.toml",
        &["terrain.surface=heightmap", "terrain.heightmap=\"\""],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("terrain.heightmap") && e.contains("empty"),
        "{e}"
    );
    // A heightmap path without an extension is read by its content.
    let mut img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(4, 2);
    img.put_pixel(1, 1, image::Luma([40000]));
    img.save_with_format(base.join("hm"), image::ImageFormat::Png)
        .unwrap();
    let hm = format!(
        "terrain.heightmap={:?}",
        base.join("hm").display().to_string()
    );
    load(
        "xia2023_four_track.toml",
        &["terrain.surface=heightmap", &hm],
    )
    .expect("heightmap without extension");
}

/// SIGINT in the middle of a run with an animation: exit 130, one line, no temp file
/// beside the target and nothing in TMPDIR (Mesa's runtime dir removed too).
#[test]
fn an_interrupted_run_leaves_nothing_behind() {
    let base = std::env::temp_dir().join(format!("rutgrid-rob-int-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let tmp = base.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let out = base.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let xia = scene("xia2023_four_track.toml");
    let child = Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args([
            "run",
            xia.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        // A run far longer than the wait, so the signal finds it running on any machine.
        .args([
            "--set",
            "terrain.cell_m=0.01",
            "--set",
            "sim.duration_s=900",
        ])
        .arg("--animate")
        .arg(out.join("a.gif"))
        .env_remove("XDG_RUNTIME_DIR")
        .env("TMPDIR", &tmp)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2500));
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted") && err.lines().count() == 1,
        "{err}"
    );
    let left = names_in(&out);
    assert!(left.is_empty(), "left beside the target: {left:?}");
    let left = names_in(&tmp);
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

/// A step may list at most `Kernels::max_step_tiles` tiles: on the GPU path the reduction's
/// partials (12 KiB a tile) must fit one storage binding (10 922 tiles under lavapipe's
/// 128 MiB). A footprint reaching one tile more is refused with the numbers, not with
/// wgpu's binding error; one reaching fewer (here about 85 % of the limit, with the
/// two-cell margin) is pressed and read back.
#[test]
fn a_step_reaching_more_tiles_than_the_device_binds_is_refused_with_the_limit() {
    use glam::Vec3;
    use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
    use rutgrid::grid::GridSpec;
    let kernels = gpu_kernels();
    let limit = kernels.max_step_tiles();
    assert!((1024..=rutgrid::grid::MAX_REDUCED_TILES).contains(&limit));
    let cell = 0.02f32;
    let tile_m = 16.0 * cell;
    // Square plates centred on a tile corner: the outline plus two cells each side covers
    // side/tile_m + 1 tiles per row once the side is a whole number of tiles.
    let plate = |tiles_per_side: usize| {
        let side = tiles_per_side as f32 * tile_m - 6.0 * cell;
        Footprint::new(
            &FootprintShape::plate(side, side),
            &FootprintPose {
                center: Vec3::new(0.0, 0.0, -0.01),
                ..Default::default()
            },
        )
    };
    let over = (limit as f64).sqrt().ceil() as usize + 1;
    let n = 2 * over + 4;
    let spec = GridSpec {
        nx: (n * 16) as u32,
        ny: (n * 16) as u32,
        cell_m: cell,
        x0: -(n as f32) * tile_m / 2.0,
        y0: -(n as f32) * tile_m / 2.0,
    };
    let mut g = flat_grid(spec, xia_soil(), kernels);
    match g.evaluate(&[plate(over)], 0.0) {
        Err(e @ Error::TooManyActiveTiles { tiles, max }) => {
            assert_eq!(max, limit);
            assert!(tiles > limit, "{tiles} tiles");
            let m = e.to_string();
            assert_eq!(m.lines().count(), 1, "{m}");
            assert!(
                m.contains(&limit.to_string()) && m.contains("terrain.cell_m"),
                "{m}"
            );
        }
        other => panic!("over the limit: {:?}", other.map(|w| w.len())),
    }
    let under = ((0.85 * limit as f64).sqrt() as usize).saturating_sub(1);
    let w = g
        .evaluate(&[plate(under)], 0.0)
        .expect("a plate under the limit is pressed");
    assert!(
        w[0].force.z > 0.0,
        "the plate carries load: {:?}",
        w[0].force
    );
}

/// Every soil a scene resolves goes through the same range checks (issue 39, classes 1 and
/// 2): an entry of `[[soils]]` with a NaN or out-of-range value is refused naming
/// `soils[k].…` as `[soil]`'s would be, and `c_gradient_pa_m` (top soil, a `[[soils]]`
/// entry, a layer) must be finite in f32 and keep c ≥ 0 down to 10 m. The shear state's
/// keys (`soil.shear.elastic_m` against the law's steepest slope, `damping_s`) are refused
/// the same way.
#[test]
fn every_soil_goes_through_the_range_checks() {
    let xia = "xia2023_four_track.toml";
    let map = "soil_map={polygons=[{soil=1,points=[[6.0,-8.0],[10.0,-8.0],[10.0,8.0],[6.0,8.0]]}]}";
    let loam = |extra: &str| {
        format!("soils=[{{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8{extra}}}]")
    };
    let cases: [(String, &str, &str); 6] = [
        (
            "soils=[{kc=nan,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=29.8}]".into(),
            "soils[0].kc",
            "NaN",
        ),
        (
            "soils=[{kc=6.9e3,kphi=752e3,n=0.66,c_pa=3700.0,phi_deg=95.0}]".into(),
            "soils[0].phi_deg",
            "[0, 60]",
        ),
        (loam(",rs=0.0"), "soils[0].rs", "(0, 1]"),
        (
            loam(",c_gradient_pa_m=nan"),
            "soils[0].c_gradient_pa_m",
            "NaN",
        ),
        (
            loam(",c_gradient_pa_m=-1e3"),
            "soils[0].c_gradient_pa_m",
            "[-370, 10000000]",
        ),
        (
            loam(",shear={model=\"jh\",k_m=0.02,elastic_m=0.05}"),
            "soils[0].shear.elastic_m",
            "(0, 0.02]",
        ),
    ];
    for (soils, key, also) in &cases {
        refused(xia, &[soils, map], key, also);
    }
    for (v, also) in [
        ("nan", "NaN"),
        ("inf", "inf"),
        ("1e40", "inf"),
        ("-600.0", "[-500, 10000000]"),
    ] {
        refused(
            xia,
            &[&format!("soil.c_gradient_pa_m={v}")],
            "soil.c_gradient_pa_m",
            also,
        );
    }
    refused(
        xia,
        &["soil.layers=[{top_m=0.1,c_pa=1000.0,c_gradient_pa_m=-200.0}]"],
        "soil.layers[0].c_gradient_pa_m",
        "[-100, 10000000]",
    );
    // What no key's own check catches, the record's gate does (the one every soil and a
    // saved state's pass): a peat mat thickness finite in f64, not in f32.
    refused(
        xia,
        &["soil.mat_thickness_m=1e39"],
        "soil",
        "the resolved soil record: mat_thickness_m = inf (infinite, or past f32's ±3.4e38); must be finite",
    );
    refused(
        xia,
        &[&loam(",mat_thickness_m=1e39"), map],
        "soils[0]",
        "the resolved soil record: mat_thickness_m = inf (infinite, or past f32's ±3.4e38); must be finite",
    );
    // A key's own range check says the same of such a value.
    refused(
        xia,
        &["terrain.slope_x_deg=1e39"],
        "terrain.slope_x_deg",
        "= inf (infinite, or past f32's ±3.4e38) is out of range; allowed [-60, 60]",
    );
    refused(
        xia,
        &["soil.shear.elastic_m=0.02"],
        "soil.shear.elastic_m",
        "(0, 0.010339",
    );
    refused(
        xia,
        &["soil.shear.damping_s=-1.0"],
        "soil.shear.damping_s",
        "[0, 1]",
    );
    // A valid second soil with c(z) and a shear state of its own loads.
    load(
        xia,
        &[
            &loam(",c_gradient_pa_m=-300.0,shear={model=\"jh\",k_m=0.02,elastic_m=0.002}"),
            map,
        ],
    )
    .expect("a valid second soil");
}

/// A saved state's soil record goes through the scene's rules too (issue 39, class 3): a
/// forged layer count, a layer out of order or NaN, a c gradient that turns c negative, or
/// a shear state outside its law's range are refused in one line naming the field.
#[test]
fn a_states_soil_layers_and_gradient_are_checked() {
    let good = saved_state(false);
    parse_state(&good).expect("the state loads");
    let (h, rest) = split_header(&good);
    // The soil record's words (src/soil/params.rs `SoilGpu`, kept in sync with soil.wgsl).
    const C: usize = 12;
    const C_PER_M: usize = 36;
    const N_LAYERS: usize = 37;
    const ELASTIC_M: usize = 38;
    const LAYER0: usize = 40;
    let forge = |edits: &[(usize, u32)]| {
        let mut f = h.clone();
        for &(i, w) in edits {
            f["soil"][i] = w.into();
        }
        with_header(&good, &f, &rest)
    };
    let bits = |v: f32| v.to_bits();
    let c = f32::from_bits(h["soil"][C].as_u64().unwrap() as u32);
    assert!(c > 0.0);
    refuse_state(&forge(&[(N_LAYERS, 99)]), "n_layers = 99; allowed 0…4");
    refuse_state(&forge(&[(C_PER_M, bits(f32::NAN))]), "c_per_m = NaN");
    refuse_state(&forge(&[(C_PER_M, bits(-c))]), "c ≥ 0 down to 10 m");
    // One layer at 0.1 m with the top's Bekker and shear constants, then broken field by field.
    let layer = |top: f32, n: f32, c_l: f32, grad: f32| -> Vec<(usize, u32)> {
        [top, 810.0, 38_800.0, n, c_l, 0.1, 0.03, grad]
            .iter()
            .enumerate()
            .map(|(k, v)| (LAYER0 + k, bits(*v)))
            .chain([(N_LAYERS, 1)])
            .collect()
    };
    parse_state(&forge(&layer(0.1, 0.5, 2000.0, 0.0))).expect("a valid layer");
    refuse_state(
        &forge(&layer(f32::NAN, 0.5, 2000.0, 0.0)),
        "layers[0].top_m = NaN",
    );
    refuse_state(&forge(&layer(0.0, 0.5, 2000.0, 0.0)), "layers[0].top_m = 0");
    refuse_state(&forge(&layer(0.1, 3.0, 2000.0, 0.0)), "layers[0].n = 3");
    refuse_state(
        &forge(&layer(0.1, 0.5, 2000.0, -1000.0)),
        "layers[0].c_per_m = -1000",
    );
    refuse_state(&forge(&[(ELASTIC_M, bits(1.0))]), "elastic_m = 1");
}

/// `RUTGRID_MEMORY_GB` set to something that is not a budget (0, NaN, text, below 1 MiB) is
/// refused in one line naming the variable before anything runs (issue 39, class 8); a
/// valid one is taken, and a refusal then writes a small need in a unit that fits.
#[test]
fn a_memory_budget_that_is_not_one_is_refused() {
    let plate = scene("xia2023_plate.toml");
    let out = std::env::temp_dir().join(format!("rutgrid-rob-budget-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let run = |budget: &str, extra: &[&str]| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_rutgrid"));
        c.args(["plate", plate.to_str().unwrap(), "--out", o, "--quiet"])
            .args(extra)
            .env("RUTGRID_MEMORY_GB", budget);
        let r = c.output().unwrap();
        (
            r.status.code(),
            String::from_utf8_lossy(&r.stderr).into_owned(),
        )
    };
    for bad in ["0", "nan", "NaN", "lots", "-4", "inf", "0.0000001", ""] {
        let (code, err) = run(bad, &[]);
        assert_eq!(code, Some(1), "{bad:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{bad:?}: {err}");
        assert!(
            err.contains("RUTGRID_MEMORY_GB") && err.contains("not a memory budget"),
            "{bad:?}: {err}"
        );
        assert!(!out.exists(), "{bad:?} wrote outputs");
    }
    // 2 MiB: a 2 cm plate's grid is refused with its need in MiB, not as "0.0 GiB".
    let (code, err) = run("0.002", &["--set", "terrain.cell_m=0.005"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("MiB") && !err.contains("0.0 GiB"), "{err}");
    let _ = std::fs::remove_dir_all(&out);
}

/// An ffmpeg that floods its standard error (4 MB, far past a pipe's buffer) before it
/// reads a frame no longer deadlocks `--animate run.mp4` (issue 39, class 7): its stderr is
/// drained while the frames are written, and the run ends with the file in place. A
/// stand-in ffmpeg on PATH does the flooding; with stderr read only after the last frame
/// the run hung here until killed.
#[test]
fn an_ffmpeg_that_floods_its_stderr_does_not_hang_the_run() {
    use std::os::unix::fs::PermissionsExt;
    let base = std::env::temp_dir().join(format!("rutgrid-rob-ffmpeg-{}", std::process::id()));
    let bin = base.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    std::fs::write(
        &fake,
        "#!/bin/sh\n\
         head -c 4000000 /dev/zero | tr '\\000' x >&2\n\
         for a in \"$@\"; do out=\"$a\"; done\n\
         cat > /dev/null\n\
         printf 'stand-in' > \"$out\"\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = base.join("out");
    let mp4 = base.join("run.mp4");
    let mut c = xia_run_on_the_twins(&out);
    c.args(["--set", "terrain.cell_m=0.05", "--set", "sim.settle_s=0.5"])
        .args([
            "--set",
            "sim.duration_s=1.0",
            "--set",
            "report.window_s=[0.0, 1.0]",
        ])
        .args(["--animate", mp4.to_str().unwrap(), "--animate-every", "0.2"])
        .env("PATH", path);
    let o = output_within(c, Duration::from_secs(HANG_S)).expect("the run hung on ffmpeg's stderr");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&mp4).unwrap(), b"stand-in");
    let _ = std::fs::remove_dir_all(&base);
}

/// A path that takes the vehicle off the terrain is refused when the scene loads, naming
/// the key and the first point that does not fit (issue 39, class 11), instead of failing
/// when a track leaves the terrain tens of seconds into the run: a waypoint beyond the
/// terrain's end, lanes more than the terrain holds (their headland turns included), lanes
/// far beyond the world's bounds.
#[test]
fn a_path_off_the_terrain_is_refused_at_load() {
    let field = "nodule_field_lanes.toml";
    refused(
        field,
        &["vehicle.path.lanes.count=12"],
        "vehicle.path.lanes",
        "inside the terrain",
    );
    refused(
        field,
        &["vehicle.path.lanes.length_m=5000.0"],
        "vehicle.path.lanes",
        "inside the terrain",
    );
    refused(
        field,
        &["vehicle.path.lanes.origin_m=[9000.0, 0.0]"],
        "vehicle.path.lanes",
        "(its turns included)",
    );
    let carrier = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenes/firm_carrier_path.toml");
    let sets = vec!["vehicle.path.waypoints=[[0.0, 0.0], [30.0, 0.0]]".to_string()];
    let e = Params::load(&carrier, &sets)
        .expect_err("accepted")
        .to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("vehicle.path.waypoints") && e.contains("(30.00, 0.00)"),
        "{e}"
    );
    // The shipped field fits, and so do its lanes at the edge of what the terrain holds.
    load(field, &[]).expect("the field scene");
    load(field, &["vehicle.path.lanes.count=5"]).expect("five lanes");
}

/// Units caught before the run (issue 38, item 4): a mass in tonnes given as kg and a kφ in
/// kN given as N put the static sinkage under 1 µm or beyond 2 track lengths, refused in
/// one line naming kc, kφ, n with their units and the load; every soil of the table is
/// judged; a library preset that is this stiff is said, not refused.
#[test]
fn a_unit_mistake_is_refused_before_the_run() {
    let xia = "xia2023_four_track.toml";
    refused(
        xia,
        &["vehicle.mass_kg=7"],
        "soil.kc, soil.kphi, soil.n",
        "under 1 µm",
    );
    refused(
        xia,
        &["vehicle.mass_kg=7"],
        "kphi = 38800 N/m^(n+2)",
        "vehicle.mass_kg = 7 kg",
    );
    refused(
        xia,
        &["soil.kphi=38.8"],
        "soil.kphi",
        "more than 2 × its length",
    );
    refused(xia, &["soil.kc=-1e6"], "soil.kc", "bears no load");
    let map = "soil_map={polygons=[{soil=1,points=[[6.0,-8.0],[10.0,-8.0],[10.0,8.0],[6.0,8.0]]}]}";
    refused(
        xia,
        &[
            "soils=[{kc=810.0,kphi=38.8,n=0.48,c_pa=3700.0,phi_deg=6.0}]",
            map,
        ],
        "soils[0].kc, soils[0].kphi, soils[0].n",
        "more than 2 × its length",
    );
    // The rig and the plate are judged on their own loads.
    refused(
        "xia2023_plate.toml",
        &["soil.kphi=38.8"],
        "the plate's static sinkage",
        "plate.targets_pa",
    );
    let p = load(xia, &["soil.preset=heavy_clay_wes_25"]).expect("a preset is not refused");
    assert_eq!(p.warnings.len(), 1, "{:?}", p.warnings);
    assert!(p.warnings[0].contains("heavy_clay_wes_25") && p.warnings[0].contains("under 1 µm"));
}

/// No shipped scene warns about its units: the check does not cry wolf. The four with a
/// vertical-ended rig (Baek's model track, the Lete sand track: the papers' flat plates) get
/// the one flat-end note, and nothing else.
#[test]
fn no_shipped_scene_warns() {
    for e in std::fs::read_dir(scene("")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            let p = Params::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            let name = path.file_name().unwrap().to_string_lossy();
            let flat_rig = name.starts_with("baek2020") || name == "lete_sand_track.toml";
            if flat_rig {
                assert_eq!(p.warnings.len(), 1, "{name}: {:?}", p.warnings);
                assert!(
                    p.warnings[0].starts_with("rig.wheel_radius_m = 0:"),
                    "{name}: {:?}",
                    p.warnings
                );
            } else {
                assert!(p.warnings.is_empty(), "{name}: {:?}", p.warnings);
            }
        }
    }
}

/// A footprint whose front end nothing pushes back on is said (issue 38, item 2): the flat
/// rig, a wheel radius under the static sinkage, a flat vehicle footprint, each with
/// passive bulldozing off; a rounded end or passive bulldozing silences it.
#[test]
fn a_footprint_with_nothing_ahead_of_it_warns() {
    let warned = |name: &str, sets: &[&str]| load(name, sets).unwrap().warnings;
    let w = warned("lete_sand_track.toml", &[]);
    assert!(
        w.len() == 1 && w[0].contains("soil.bulldozing = \"passive\""),
        "{w:?}"
    );
    assert!(warned("lete_sand_track.toml", &["rig.wheel_radius_m=0.3"]).is_empty());
    assert!(warned("lete_sand_track.toml", &["soil.bulldozing=\"passive\""]).is_empty());
    let rig = "rig={length_m=1.41,width_m=0.55,load_n=17167.0,wheel_radius_m=0.05}";
    let w = warned("xia2023_four_track.toml", &[rig]);
    assert!(
        w.len() == 1 && w[0].contains("under the rig's static sinkage"),
        "{w:?}"
    );
    let w = warned("xia2023_four_track.toml", &["vehicle.footprint=\"flat\""]);
    assert!(
        w.len() == 1 && w[0].starts_with("vehicle.footprint = \"flat\""),
        "{w:?}"
    );
}

/// An angle given in radians (φ = 0.105) runs with one `warning:` line naming the key, and
/// summary.json lists it under `notes`; φ = 0 (an undrained clay) is silent.
#[test]
fn an_angle_under_one_degree_warns() {
    let out = std::env::temp_dir().join(format!("rutgrid-rob-radians-{}", std::process::id()));
    let run = |phi: &str| {
        let o = xia_run_on_the_twins(&out)
            .args(["--set", &format!("soil.phi_deg={phi}")])
            .args(["--set", "terrain.cell_m=0.1", "--set", "sim.settle_s=0.5"])
            .args([
                "--set",
                "sim.duration_s=0.2",
                "--set",
                "report.window_s=[0.0, 0.2]",
            ])
            .output()
            .unwrap();
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        (String::from_utf8_lossy(&o.stderr).to_string(), summary)
    };
    let (err, summary) = run("0.105");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("soil.phi_deg = 0.105") && warnings[0].contains("radians?"),
        "{err}"
    );
    assert_eq!(summary["notes"].as_array().unwrap().len(), 1, "{summary}");
    let (err, summary) = run("0.0");
    assert!(!err.contains("warning:"), "{err}");
    assert!(summary["notes"].as_array().unwrap().is_empty());
    let _ = std::fs::remove_dir_all(&out);
}

/// A run that diverges names what makes it stiff: a 7 kg vehicle given a 68.7 kN weight
/// heaves on the Xia clay with a period of 2π·√(m·z0/(n·W)) ≈ 49 ms, 5 steps of 9.09 ms.
#[test]
fn a_diverged_run_names_the_mass_against_the_soil_stiffness() {
    let p = coarse_xia(&[
        "vehicle.mass_kg=7",
        "vehicle.weight_n=68670",
        "sim.dt_s=0.0090909",
        "terrain.cell_m=0.08",
    ]);
    let note = rutgrid::scene::units::stiffness_note(&p).unwrap();
    let v = p.vehicle.as_ref().unwrap();
    let load = &rutgrid::scene::units::vehicle_load(&p).unwrap();
    let z0 = rutgrid::scene::units::static_sinkage_m(p.soil(), load).unwrap();
    let heave_ms =
        std::f64::consts::TAU * (7.0 * z0 / (p.soil().n as f64 * v.weight_n as f64)).sqrt() * 1e3;
    assert!(
        note.contains(&format!("heaves with a period of {heave_ms:.3} ms")),
        "{heave_ms}: {note}"
    );
    contains_all(
        &run_status(p),
        &[
            "diverged",
            "vehicle.mass_kg = 7 kg",
            "static stiffness",
            "steps of sim.dt_s",
        ],
    );
}

/// `rutgrid run` of the Xia scene on the CPU twins, quiet, into `out`; the caller adds its
/// `--set`s.
fn xia_run_on_the_twins(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rutgrid"));
    c.args(["run", scene("xia2023_four_track.toml").to_str().unwrap()])
        .args([
            "--adapter",
            "cpu",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
    c
}

/// The status a vehicle run of `p` ends with, on the CPU twins.
fn run_status(p: Params) -> String {
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    sim.record().unwrap();
    sim.status().to_string()
}

fn contains_all(s: &str, wants: &[&str]) {
    for want in wants {
        assert!(s.contains(want), "{want:?}: {s}");
    }
}
