//! `Simulation` driven from the library, without the CLI: stepping on the CPU twin, the
//! same run on the GPU path, and the outputs (summary, files) built in-process.

mod common;

use common::*;
use rutgrid::output::{runs, summary};
use rutgrid::sim::Body;
use rutgrid::soil::closed_form::static_sinkage;
use rutgrid::Simulation;

fn coarse_plate() -> rutgrid::Params {
    scene_with(
        "xia2023_plate.toml",
        &[
            "terrain.cell_m=0.02",
            "plate.rate_mps=0.2",
            "plate.targets_pa=[22150.0, 0.0]",
        ],
    )
}

/// Stepping by hand: the first step emits the unloaded row, every later step one row, the
/// clock counts the commits, and the first target is reached at Bekker's static sinkage.
#[test]
fn plate_steps_on_the_cpu_twin() {
    let mut sim = Simulation::plate(coarse_plate(), cpu_kernels()).unwrap();
    assert_eq!(sim.header(), ["t_s", "sinkage_m", "pressure_pa"]);
    assert_eq!(sim.step().unwrap(), Some(vec![0.0, 0.0, 0.0]));
    assert_eq!(sim.clock().steps, 0);
    let mut rows = 1;
    while !sim.finished() {
        let row = sim.step().unwrap().expect("each plate step emits a row");
        assert_eq!(row.len(), 3);
        rows += 1;
    }
    assert_eq!(sim.clock().steps, rows - 1);
    assert_eq!(sim.backend_info().name, "CPU twin");
    let phases = &sim.plate_run().unwrap().phases;
    assert_eq!(phases.len(), 2);
    let exact = static_sinkage(0.81e3, 3.88e4, 0.48, 0.55, 22150.0);
    let z = phases[0].sinkage_m;
    assert!((z - exact).abs() < 1e-3 * exact, "{z} vs {exact}");
    // Unloaded, the surface rebounds by rs·z1.
    assert!((phases[1].sinkage_m - 0.9 * z).abs() < 1e-3 * z);
}

/// The same plate run through `Simulation` on the GPU path and on the CPU twin agrees
/// (the twins are the oracle: 1e-5 relative on the reached sinkages).
#[test]
fn plate_on_gpu_and_cpu_twin_agree() {
    let mut out = Vec::new();
    for kernels in [gpu_kernels(), cpu_kernels()] {
        let mut sim = Simulation::plate(coarse_plate(), kernels).unwrap();
        let rows = sim.record().unwrap();
        out.push((rows.len(), sim.plate_run().unwrap().phases.clone()));
    }
    assert_eq!(out[0].0, out[1].0, "same number of steps");
    for (g, c) in out[0].1.iter().zip(&out[1].1) {
        assert!(
            (g.sinkage_m - c.sinkage_m).abs() <= 1e-5 * c.sinkage_m.abs().max(1e-3),
            "GPU {g:?} vs CPU {c:?}"
        );
    }
}

/// The vehicle on the CPU twin: rows every `output.every_s`, header and rows of one
/// width, settle rows with negative t, the clock counting every step.
#[test]
fn vehicle_steps_on_the_cpu_twin_and_rows_follow_the_output_interval() {
    let p = scene_with(
        "xia2023_four_track.toml",
        &[
            "terrain.cell_m=0.08",
            "terrain.size_m=[12.0, 3.2]",
            "sim.dt_s=0.004",
            "sim.settle_s=0.4",
            "sim.duration_s=0.4",
            "report.window_s=[0.0, 0.4]",
            "output.every_s=0.04",
        ],
    );
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    let width = sim.header().len();
    let rows = sim.record().unwrap();
    assert_eq!(sim.status(), "ok");
    // 0.8 s in 4 ms steps, both ends included, a row every 10 steps.
    assert_eq!(sim.clock().steps, 201);
    assert_eq!(rows.len(), 21);
    assert!(rows.iter().all(|r| r.len() == width));
    assert!((rows[0][0] + 0.4).abs() < 1e-6, "first row at -settle_s");
    assert!((rows.last().unwrap()[0] - 0.4).abs() < 1e-6);
    let Body::Vehicle(v) = sim.body() else {
        unreachable!()
    };
    assert_eq!(v.vehicle.spec.tracks.len(), 4);
    assert!(sim.grid().stored_tiles() > 0);
}

/// The summary and files of a command, built in-process: the CSV has the contract's
/// columns, summary.json names the device and the phases, nothing is left half-written.
#[test]
fn plate_outputs_are_written_by_the_library() {
    let dir = std::env::temp_dir().join(format!("rutgrid-sim-plate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut sim = Simulation::plate(coarse_plate(), cpu_kernels()).unwrap();
    let done = runs::plate(&mut sim, &dir).unwrap();
    assert!(done.message.starts_with("plate: "), "{}", done.message);
    let csv = std::fs::read_to_string(dir.join("plate.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("t_s,sinkage_m,pressure_pa"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s, done.summary);
    assert_eq!(s["adapter"]["name"], "CPU twin");
    assert_eq!(s["status"], "ok");
    assert_eq!(s["phases"].as_array().unwrap().len(), 2);
    assert_eq!(s["steps"], sim.clock().steps);
    for f in ["plate.png", "rut.png"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    // The summary is a pure function of the simulation (no files needed).
    let again = summary::plate(&sim, 0.0);
    assert_eq!(again["phases"], s["phases"]);
}

/// The drawbar rig through `Simulation` on the CPU twin: one 13-column row per slip, with
/// the drawbar pull = thrust − estimators and the closed-form comparison in it.
#[test]
fn drawbar_rows_carry_estimators_and_closed_form() {
    let p = scene_with(
        "lete_sand_track.toml",
        &["terrain.cell_m=0.04", "terrain.size_m=[7.4, 0.8]"],
    );
    let mut sim = Simulation::drawbar(p, cpu_kernels(), vec![0.1, 0.3], 1).unwrap();
    let rows = sim.record().unwrap();
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r.len(), sim.header().len());
        assert!((r[5] - (r[1] - r[3] - r[4])).abs() < 1e-9 * r[1].abs());
        // h = L/50: the grid's first-order error is ~+1 %.
        assert!(r[12].abs() < 0.03, "thrust vs closed form {:+.4}", r[12]);
    }
    assert!(rows[1][1] > rows[0][1], "thrust grows with slip");
}

/// A scene without the body a command drives is one clear error naming the table.
#[test]
fn missing_body_names_the_table() {
    let err = Simulation::vehicle(coarse_plate(), cpu_kernels())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("vehicle: missing"), "{err}");
    let err = Simulation::drawbar(coarse_plate(), cpu_kernels(), vec![0.1], 1)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("rig: missing"), "{err}");
}

/// A vehicle run that holds only a few tiles on the device (the rest moved to host memory
/// as the vehicle leaves them) gives byte-identical rows to one that keeps them all.
#[test]
fn vehicle_run_with_tiles_in_host_memory_is_unchanged() {
    let p = scene_with(
        "xia2023_four_track.toml",
        &[
            "terrain.cell_m=0.04",
            "sim.dt_s=0.004",
            "sim.settle_s=1.0",
            "sim.duration_s=6.0",
            "report.window_s=[0.0, 6.0]",
        ],
    );
    let mut out: Vec<(Vec<Vec<f64>>, _)> = Vec::new();
    let mut stored = 0;
    for pass in 0..2 {
        // The second run holds two thirds of what the first one stored.
        let limit = (pass == 1).then_some(stored * 2 / 3);
        let mut sim = Simulation::vehicle(p.clone(), cpu_kernels()).unwrap();
        if let Some(n) = limit {
            sim.set_resident_limit(n);
        }
        let rows = sim.record().unwrap();
        if let Some(n) = limit {
            assert!(sim.grid().resident_tiles() <= n);
            assert!(sim.grid().host_cell_bytes() > 0, "nothing left the device");
        }
        stored = sim.grid().stored_tiles();
        out.push((rows, sim.stored().unwrap()));
    }
    eprintln!("{stored} tiles stored");
    assert_eq!(out[0].0, out[1].0);
    assert!(out[0].1 == out[1].1, "the stored tiles differ");
}

/// Powers and tractive efficiency (docs/physics.md, "Reference cases and their inputs", Rahman): input power is the sum of the tracks'
/// sprocket torque × ω, drawbar power the grid drawbar × vx, their ratio the efficiency —
/// in (0, 1) for a vehicle towing a load at speed, and 0 while standing.
#[test]
fn vehicle_rows_carry_powers_and_tractive_efficiency() {
    let p = scene_with(
        "xia2023_four_track.toml",
        &[
            "terrain.cell_m=0.08",
            "terrain.size_m=[12.0, 3.2]",
            "sim.dt_s=0.004",
            "sim.settle_s=0.4",
            "sim.duration_s=3.0",
            "report.window_s=[0.0, 3.0]",
            "vehicle.loads.tow_n=[-3000.0, 0.0, 0.0]",
        ],
    );
    let tracks: Vec<String> = p
        .vehicle
        .as_ref()
        .unwrap()
        .tracks
        .iter()
        .map(|t| t.name.clone())
        .collect();
    let mut sim = Simulation::vehicle(p, cpu_kernels()).unwrap();
    let rows = sim.record().unwrap();
    let h = sim.header();
    let c = |n: &str| {
        h.iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let (cd, ci, ce, cv, cg) = (
        c("drawbar_power_W"),
        c("input_power_W"),
        c("tractive_efficiency"),
        c("vx_mps"),
        c("drawbar_pull_N"),
    );
    for r in &rows {
        let sum: f64 = tracks.iter().map(|t| r[c(&format!("{t}.power_W"))]).sum();
        assert!((r[ci] - sum).abs() <= 1e-9 * sum.abs().max(1.0));
        assert!((r[cd] - r[cg] * r[cv]).abs() <= 1e-9 * r[cd].abs().max(1.0));
        if r[0] <= 0.0 {
            assert_eq!(r[ce], 0.0, "standing: no input power");
        }
    }
    let last = rows.last().unwrap();
    assert!(last[cv] > 0.2, "moving: {}", last[cv]);
    assert!(last[ce] > 0.05 && last[ce] < 1.0, "efficiency {}", last[ce]);
}

fn small_xia(extra: &[&str]) -> rutgrid::Params {
    let mut sets = vec![
        "terrain.cell_m=0.08",
        "terrain.size_m=[12.0, 3.2]",
        "sim.dt_s=0.004",
        "sim.settle_s=0.4",
        "sim.duration_s=0.6",
        "report.window_s=[0.0, 0.6]",
        "output.every_s=0.04",
    ];
    sets.extend_from_slice(extra);
    scene_with("xia2023_four_track.toml", &sets)
}

/// `current_row` is the row of the state after every step: where a step emits a row the
/// two are equal, and it exists between output rows too (for Python's `state`).
#[test]
fn current_row_is_the_state_after_every_step() {
    let mut sim = Simulation::vehicle(small_xia(&[]), cpu_kernels()).unwrap();
    assert!(sim.current_row().is_none());
    let (mut emitted, mut between) = (0, 0);
    while !sim.finished() {
        let row = sim.step().unwrap();
        let now = sim.current_row().expect("a row after a step");
        match row {
            Some(r) => {
                assert_eq!(r, now);
                emitted += 1;
            }
            None => {
                assert_eq!(now.len(), sim.header().len());
                between += 1;
            }
        }
    }
    assert_eq!(emitted, 26);
    assert!(between > 200, "{between}");
}

/// `set_drive` replaces one side's schedule from the next step on (that side's tracks
/// spin, the other side's do not), `None` restores it; bad sides and speeds are refused,
/// and bodies without sprockets say so.
#[test]
fn set_drive_overrides_one_side_and_refuses_bad_input() {
    let col = |sim: &Simulation, name: &str| {
        let i = sim.header().iter().position(|h| h == name).unwrap();
        sim.current_row().unwrap()[i]
    };
    let mut a = Simulation::vehicle(small_xia(&[]), cpu_kernels()).unwrap();
    let mut b = Simulation::vehicle(small_xia(&[]), cpu_kernels()).unwrap();
    for _ in 0..150 {
        a.step().unwrap();
        b.step().unwrap();
    }
    b.set_drive(1, Some(300.0)).unwrap();
    for _ in 0..40 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let (ia, ib) = (col(&a, "front_right.slip"), col(&b, "front_right.slip"));
    assert!(ib > ia + 0.3, "right slip {ib} vs {ia}");
    assert!(col(&b, "front_left.slip") < 0.2);
    b.set_drive(1, None).unwrap();
    for _ in 0..40 {
        b.step().unwrap();
    }
    assert!(col(&b, "front_right.slip") < 0.2);
    for (side, w) in [(2, Some(10.0)), (0, Some(f32::NAN)), (1, Some(1e6))] {
        let e = b.set_drive(side, w).unwrap_err().to_string();
        assert!(e.contains("allowed") || e.contains("side"), "{e}");
    }
    let plate = scene_with("xia2023_plate.toml", &["terrain.cell_m=0.08"]);
    let mut p = Simulation::plate(plate, cpu_kernels()).unwrap();
    assert!(p
        .set_drive(0, Some(10.0))
        .unwrap_err()
        .to_string()
        .contains("sprockets"));
}

/// A window of the grid reads the same cells as the whole grid, and the fields of
/// `output::fields` are the cells' quantities.
#[test]
fn window_cells_and_fields_read_the_grid_in_part() {
    use rutgrid::output::fields::{field, GridField, FIELD_NAMES};
    let mut sim = Simulation::vehicle(small_xia(&[]), cpu_kernels()).unwrap();
    sim.record().unwrap();
    let g = *sim.grid().spec();
    let all = sim.cells().unwrap();
    let (ix0, iy0, nx, ny) = (5, 7, 40, 21);
    let w = sim.window_cells(ix0, iy0, nx, ny).unwrap();
    for j in 0..ny {
        for i in 0..nx {
            assert_eq!(
                w[(j * nx + i) as usize],
                all[g.index(ix0 + i, iy0 + j)],
                "cell {i},{j}"
            );
        }
    }
    assert!(sim.window_cells(0, 0, g.nx + 1, 1).is_err());
    assert!(sim.window_cells(0, 0, 0, 1).is_err());
    let d = field(&mut sim, GridField::Depth, None).unwrap();
    assert_eq!((d.rows, d.cols), (g.ny as usize, g.nx as usize));
    let deepest = d.values.iter().cloned().fold(0.0f32, f32::max);
    assert!(deepest > 0.1, "{deepest}");
    let part = field(&mut sim, GridField::Passes, Some([-1.0, 1.0, 0.3, 1.3])).unwrap();
    assert!(part.rows < d.rows && part.cols < d.cols);
    assert!(
        part.values.iter().any(|&v| v >= 1.0),
        "the left tracks pressed the region"
    );
    for name in FIELD_NAMES {
        GridField::parse(name).unwrap();
    }
    let e = GridField::parse("heat").unwrap_err().to_string();
    assert!(e.contains("depth, surface"), "{e}");
    assert!(field(&mut sim, GridField::Depth, Some([900.0, 901.0, 0.0, 1.0])).is_err());
}

/// The rig refuses slips outside [-0.95, 0.99] and an empty list, whoever calls it.
#[test]
fn drawbar_refuses_bad_slips() {
    let p = scene_with("lete_sand_track.toml", &["terrain.cell_m=0.08"]);
    for slips in [vec![], vec![0.1, 1.5], vec![f32::NAN], vec![-0.99]] {
        let e = Simulation::drawbar(p.clone(), cpu_kernels(), slips.clone(), 1)
            .err()
            .unwrap_or_else(|| panic!("{slips:?} accepted"))
            .to_string();
        assert!(e.contains("allowed"), "{e}");
    }
}

/// One line: causes the message already quotes are not repeated, newlines are folded.
#[test]
fn one_line_error_chain() {
    #[derive(Debug)]
    struct Outer(std::io::Error);
    impl std::fmt::Display for Outer {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "reading x\nfailed")
        }
    }
    impl std::error::Error for Outer {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }
    let e = Outer(std::io::Error::other("disk on fire"));
    assert_eq!(
        rutgrid::error::one_line(&e),
        "reading x failed: disk on fire"
    );
    let quoted = rutgrid::Error::Argument("bad thing".into());
    assert_eq!(rutgrid::error::one_line(&quoted), "bad thing");
}
