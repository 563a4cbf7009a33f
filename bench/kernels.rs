//! The benchmark: kernel throughput, step cost against terrain length, whole-scene wall time,
//! memory — on the selected adapter and on the CPU twin, measured in one run.
//!
//! `cargo bench --bench kernels` (or `cargo run --release --bench kernels`). Prints one JSON
//! object per case on stdout, a table on stderr, and writes everything to
//! bench/results.json. Options via env:
//! - `RUTGRID_BENCH_CELLS` — kernel cases' cell sizes [m], comma-separated
//!   (default `0.02,0.01,0.005,0.002`);
//! - `RUTGRID_BENCH_SECONDS` — time spent per kernel case and backend [s] (default 2); the
//!   backends take turns in blocks of consecutive calls and each reports its median call;
//! - `RUTGRID_BENCH_BLOCK_S` — the least length of such a block [s] (default 0.04; 0 takes
//!   turns call by call);
//! - `RUTGRID_BENCH_SCENE_S` — simulated seconds of the whole-scene runs of
//!   `scenes/xia2023_four_track.toml` at 2 cm and 1 cm (default 45, the scene's own;
//!   0 skips them);
//! - `RUTGRID_BENCH_SCENE_CELLS` — their cell sizes (default `0.02,0.01`);
//! - `RUTGRID_BENCH_TERRAIN` — `0` skips the terrain-length cases;
//! - `RUTGRID_BENCH_BULLDOZING_S` — simulated seconds of the bulldozing case (default 45):
//!   `scenes/xia2023_four_track_bulldozing.toml` and the plain scene at 2 cm on the adapter,
//!   whole runs one after the other at their own time steps and the ratio of their wall
//!   times, then both at the bulldozing scene's dt stepping in turns (`interleaved`) and the
//!   ratio of their costs per step (0 skips it);
//! - `RUTGRID_BENCH_BELT_S` — simulated seconds of the belt case (default 15; 0 skips it):
//!   the rigid Xia scene, `scenes/xia2023_four_track_road_wheels.toml` (belt lower runs on
//!   three road wheels) and that scene held straight (T0 = 1e12 N, held) at 1 cm on the
//!   adapter, stepping in turns, and their costs per step over the rigid run's
//!   (`belt_vs_rigid_1cm`: `straight_belt_over_rigid_step` is what the belt rows, the solve
//!   and the profile cost a step at the rigid run's grid work; `belt_over_rigid_step` adds
//!   what the belt's own physics changes: deeper ruts, more cells in contact);
//! - `RUTGRID_BENCH_API_STEPS` — steps of the terrain-API case (default 1500; 0 skips it): the
//!   Xia vehicle's steps at 2 cm through `Simulation::step`, then the same track states
//!   replayed through `Terrain::step`, and the ratio of their costs per step.
//!
//! Backends: `gpu` (the adapter), `cpu_twin` (the CPU twin on one core, the yardstick the
//! speedups divide by) and `cpu_twin_all_cores` (the twin's tiles over every core, as
//! `--adapter cpu` runs).
//!
//! The adapter is chosen as by `--adapter auto` (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME`
//! honoured), so the same command runs unchanged on a hardware GPU.

use std::time::Instant;

use glam::Vec3;
use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::cpu::CpuKernels;
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{Cell, GridSpec, InitialSurface};
use rutgrid::output::runs::{self, Frames, RunOutputs};
use rutgrid::render::MapRequest;
use rutgrid::soil::{single_soil, SoilGpu, SHEAR_WONG};
use rutgrid::terrain::{BodyId, Terrain};
use rutgrid::{Kernels, Params, Simulation, SoilGrid};
use serde_json::{json, Value};

fn xia_soil() -> SoilGpu {
    SoilGpu {
        kc: 0.81e3,
        kphi: 3.88e4,
        n: 0.48,
        rs: 0.1,
        c: 5000.0,
        tan_phi: 6f32.to_radians().tan(),
        tan_phir: 4.46f32.to_radians().tan(),
        k_jh: 0.025,
        kr: 0.42,
        kw: 0.037,
        shear_model: SHEAR_WONG,
        sheared_after_m: 0.001,
        residual_on_sheared: 1,
        mat_thickness_m: f32::MAX,
        ..Default::default()
    }
}

/// Four Xia tracks (1.41 × 0.55 m, 1.6 m apart, 0.4 m front/rear gap) centred at x = `x`,
/// driven at 20 % slip.
fn tracks(x: f32, z: f32) -> Vec<Footprint> {
    let shape = FootprintShape {
        length: 1.41,
        width: 0.55,
        r_front: 0.175,
        r_rear: 0.226,
        grouser_h: 0.045,
        side_shear: false,
        grousers: None,
        trapezoid: None,
    };
    let mut v = Vec::new();
    for (dx, y) in [(0.905, 0.8), (0.905, -0.8), (-0.905, 0.8), (-0.905, -0.8)] {
        let pose = FootprintPose {
            center: Vec3::new(x + dx, y, z),
            velocity: Vec3::new(0.4, 0.0, 0.0),
            v_belt: 0.5,
            slip: 0.2,
            ..Default::default()
        };
        v.push(Footprint::new(&shape, &pose));
    }
    v
}

fn env_list(name: &str, default: &str) -> Vec<f32> {
    std::env::var(name)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// One backend's kernel case: its grid and what the timings are divided by.
struct KernelCase {
    backend: &'static str,
    grid: SoilGrid,
    visited: f64,
    in_contact: f64,
}

/// The Xia footprints on a 4.5 × 2.4 m grid at `cell_m`.
fn kernel_case(backend: &'static str, kernels: Box<dyn Kernels>, cell_m: f32) -> KernelCase {
    let spec = GridSpec {
        nx: (4.5 / cell_m) as u32,
        ny: (2.4 / cell_m) as u32,
        cell_m,
        x0: -2.25,
        y0: -1.2,
    };
    let mut grid = SoilGrid::new(
        spec,
        single_soil(xia_soil()),
        None,
        &InitialSurface::Flat { height: 0.0 },
        kernels,
    )
    .expect("grid");
    let in_contact = grid
        .evaluate(&tracks(0.0, -0.25), DT)
        .unwrap()
        .iter()
        .map(|w| w.cells)
        .sum::<f32>() as f64;
    let visited = (grid.active_tiles().len() * 256) as f64;
    KernelCase {
        backend,
        grid,
        visited,
        in_contact,
    }
}

/// The kernel cases' time step [s].
const DT: f32 = 1e-3;

/// Median of `v` (sorted in place).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Per-call times of `f` on every case, the cases taking turns in blocks of consecutive
/// calls (each at least `block_s` long, at least one call) until `budget_s` is spent (at
/// least 5 calls each, after 2 warm-up calls each): a machine whose speed drifts (a shared
/// VM) slows every backend alike, so their ratios hold. Blocks, not single calls, because a
/// backend steps back to back in a run: a GPU call right after a twin's call finds
/// lavapipe's threads and the idle core asleep and pays to wake them (README, "Speed").
fn interleaved(
    cases: &mut [KernelCase],
    budget_s: f64,
    block_s: f64,
    mut f: impl FnMut(&mut SoilGrid),
) -> Vec<Vec<f64>> {
    for c in cases.iter_mut() {
        f(&mut c.grid);
        f(&mut c.grid);
    }
    let mut times = vec![Vec::new(); cases.len()];
    let t0 = Instant::now();
    while times[0].len() < 5 || (t0.elapsed().as_secs_f64() < budget_s && times[0].len() < 10_000) {
        for (c, t) in cases.iter_mut().zip(times.iter_mut()) {
            let b0 = Instant::now();
            loop {
                let t1 = Instant::now();
                f(&mut c.grid);
                t.push(t1.elapsed().as_secs_f64());
                if b0.elapsed().as_secs_f64() >= block_s {
                    break;
                }
            }
        }
    }
    times
}

/// The kernels at `cell_m` on every backend, interleaved: evaluate (contact + reduce +
/// readback) and the fused step, median time per call.
fn kernel_cases(
    mut cases: Vec<KernelCase>,
    cell_m: f32,
    budget_s: f64,
    block_s: f64,
) -> Vec<Value> {
    let fps = tracks(0.0, -0.25);
    let mut eval = interleaved(&mut cases, budget_s / 2.0, block_s, |g| {
        g.evaluate(&fps, DT).unwrap();
    });
    let mut step = interleaved(&mut cases, budget_s / 2.0, block_s, |g| {
        g.step(&fps, DT).unwrap();
    });
    cases
        .iter()
        .zip(eval.iter_mut().zip(step.iter_mut()))
        .map(|(c, (e, s))| {
            let info = c.grid.backend_info();
            let (n_eval, n_step) = (e.len(), s.len());
            let (eval_s, step_s) = (median(e), median(s));
            json!({
                "case": "kernels",
                "backend": c.backend,
                "adapter": info.name,
                "api": info.backend,
                "cell_m": cell_m,
                "tiles": c.grid.active_tiles().len(),
                "cells_visited": c.visited,
                "cells_in_contact": c.in_contact,
                "evaluate_s": eval_s,
                "step_s": step_s,
                "iterations": [n_eval, n_step],
                "ns_per_visited_cell_step": step_s * 1e9 / c.visited,
                "ns_per_contact_cell_step": step_s * 1e9 / c.in_contact,
                "ns_per_contact_cell_evaluate": eval_s * 1e9 / c.in_contact,
            })
        })
        .collect()
}

/// Step cost of the four tracks driving at the far end of a `length` × 4 m terrain at 1 cm,
/// for each of `lengths`: 300 steps at 0.4 m/s and dt 2 ms (new tiles are stored as they
/// go), after 20 warm-up steps. The terrains take turns step by step, so a drift of the
/// machine's speed (a shared VM) slows each alike and their ratio holds; one after the
/// other, the 1000 m case once came out 13 % above the 10 m one and once 24 % below.
fn terrain_cases(
    backend: &str,
    mut kernels: impl FnMut() -> Box<dyn Kernels>,
    lengths: &[f32],
) -> Vec<Value> {
    let cell_m = 0.01;
    let (dt, v) = (0.002f32, 0.4f32);
    let mut runs: Vec<(f32, GridSpec, SoilGrid, f64)> = lengths
        .iter()
        .map(|&length_m| {
            let spec = GridSpec {
                nx: (length_m / cell_m) as u32,
                ny: (4.0 / cell_m) as u32,
                cell_m,
                x0: 0.0,
                y0: -2.0,
            };
            let grid = SoilGrid::new(
                spec,
                single_soil(xia_soil()),
                None,
                &InitialSurface::Flat { height: 0.0 },
                kernels(),
            )
            .expect("grid");
            (length_m, spec, grid, 0.0)
        })
        .collect();
    let n = 300;
    for k in 0..20 + n {
        for (length_m, _, grid, spent) in runs.iter_mut() {
            let fps = tracks(*length_m - 4.0 + v * dt * k as f32, -0.25);
            let t = Instant::now();
            grid.step(&fps, dt).unwrap();
            if k >= 20 {
                *spent += t.elapsed().as_secs_f64();
            }
        }
    }
    runs.into_iter()
        .map(|(length_m, spec, grid, spent)| {
            json!({
                "case": "terrain",
                "backend": backend,
                "adapter": grid.backend_info().name,
                "terrain_length_m": length_m,
                "cell_m": cell_m,
                "terrain_cells": spec.nx as u64 * spec.ny as u64,
                "stored_tiles": grid.stored_tiles(),
                "device_cell_bytes": grid.cell_bytes(),
                "step_s": spent / n as f64,
            })
        })
        .collect()
}

/// The Xia scene through `Simulation` and the `run` outputs (CSV, JSON, PNG), wall time
/// including the outputs.
fn scene_case(backend: &str, kernels: Box<dyn Kernels>, cell_m: f32, duration_s: f64) -> Value {
    scene_case_of("xia2023_four_track", backend, kernels, cell_m, duration_s)
}

/// As [`scene_case`] for scene `scenes/{scene}.toml`.
fn scene_case_of(
    scene: &str,
    backend: &str,
    kernels: Box<dyn Kernels>,
    cell_m: f32,
    duration_s: f64,
) -> Value {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{scene}.toml"));
    let sets = vec![
        format!("terrain.cell_m={cell_m}"),
        format!("sim.duration_s={duration_s:?}"),
        format!(
            "report.window_s=[{:?}, {duration_s:?}]",
            (duration_s - 40.0).clamp(0.0, 5.0)
        ),
    ];
    let p = Params::load(&path, &sets).expect("scene");
    let out = std::env::temp_dir().join(format!("rutgrid-bench-{}-{cell_m}", std::process::id()));
    std::fs::create_dir_all(&out).expect("bench output folder");
    let t = Instant::now();
    let mut sim = Simulation::vehicle(p.clone(), kernels).expect("simulation");
    let opts = RunOutputs {
        map: MapRequest::default(),
        frames: Frames::new(None, &out, MapRequest::default()).unwrap(),
        save_state: None,
        export: Vec::new(),
        progress: false,
        section: None,
        animation: None,
        view: None,
        allow_stall: true,
    };
    let done = runs::vehicle(&mut sim, &out, opts).expect("run");
    let wall = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out);
    let simulated = duration_s + p.clock.settle_s as f64;
    json!({
        "case": "scene",
        "backend": backend,
        "adapter": sim.backend_info().name,
        "scene": scene,
        "cell_m": cell_m,
        "dt_s": p.clock.dt_s,
        "simulated_s": simulated,
        "steps": sim.clock().steps,
        "wall_s": wall,
        "real_time_factor": simulated / wall,
        "status": done.summary["status"],
        "stored_tiles": sim.grid().stored_tiles(),
    })
}

/// The terrain API against the internal vehicle (issue 42): the Xia vehicle's run at
/// `cell_m` for `steps` steps through `Simulation::step` (its integration and rows
/// included), each step's track states read off its terrain; then a fresh `Terrain` with
/// the same bodies replays those states through `Terrain::step`, as a caller would. Both
/// do the same grid work; `api_over_internal_step` is the API's cost per step over the
/// internal step's.
fn api_case(ctx: &adapter::GpuContext, cell_m: f32, steps: usize) -> Value {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_four_track.toml");
    let p = Params::load(&path, &[format!("terrain.cell_m={cell_m}")]).expect("scene");
    let mut sim = Simulation::vehicle(p.clone(), gpu(ctx)).expect("simulation");
    let n = p.vehicle.as_ref().map_or(0, |v| v.tracks.len());
    let ids: Vec<BodyId> = (0..n).map(BodyId).collect();
    let mut states = Vec::with_capacity(steps);
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().expect("step");
        states.push(
            ids.iter()
                .map(|&i| sim.terrain().state(i).unwrap())
                .collect::<Vec<_>>(),
        );
    }
    let internal = t.elapsed().as_secs_f64() / steps as f64;
    let mut terrain = Terrain::new(&p, gpu(ctx)).expect("terrain");
    let bodies = terrain.add_tracks_of(&p).expect("bodies");
    let dt = p.clock.dt_s;
    let t = Instant::now();
    for step in &states {
        for (&id, &(pose, bulldozing)) in bodies.iter().zip(step) {
            terrain.set_state(id, pose).unwrap();
            terrain.set_bulldozing(id, bulldozing).unwrap();
        }
        terrain.step(dt).expect("terrain step");
    }
    let api = t.elapsed().as_secs_f64() / steps as f64;
    json!({
        "case": "api",
        "backend": "gpu",
        "cell_m": cell_m,
        "steps": steps,
        "internal_step_s": internal,
        "api_step_s": api,
        "api_over_internal_step": api / internal,
    })
}

/// Scenes stepped in turns in one process: each arm (`scenes/{scene}.toml` with its
/// overrides) a `Simulation` on the adapter, all stepped for `seconds` of the first arm's
/// steps in turns of `block` steps, each turn timed. Taking turns this finely puts the VM's drifts on every arm alike,
/// where whole runs one after the other differ by tens of percent; `over_first` is each
/// arm's time per step over the first arm's.
fn interleaved_case(
    ctx: &adapter::GpuContext,
    name: &str,
    arms: &[(&str, Vec<String>)],
    seconds: f64,
    block: usize,
) -> Value {
    let mut steps = 0;
    let mut sims: Vec<Simulation> = arms
        .iter()
        .map(|(scene, sets)| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("scenes/{scene}.toml"));
            let p = Params::load(&path, sets).expect("scene");
            if steps == 0 {
                steps = (seconds / p.clock.dt_s as f64).round().max(1.0) as usize;
            }
            let mut sim = Simulation::vehicle(p, gpu(ctx)).expect("simulation");
            sim.step().expect("step");
            sim
        })
        .collect();
    let mut spent = vec![0.0f64; sims.len()];
    let mut done = 0;
    while done < steps {
        let n = block.min(steps - done);
        for (sim, s) in sims.iter_mut().zip(&mut spent) {
            let t = Instant::now();
            for _ in 0..n {
                sim.step().expect("step");
            }
            *s += t.elapsed().as_secs_f64();
        }
        done += n;
    }
    let per_step: Vec<f64> = spent.iter().map(|s| s / steps as f64).collect();
    json!({
        "case": "interleaved",
        "name": name,
        "backend": "gpu",
        "arms": arms.iter().map(|(scene, sets)| json!({"scene": scene, "sets": sets})).collect::<Vec<_>>(),
        "steps": steps,
        "block": block,
        "step_s": per_step,
        "over_first": per_step.iter().map(|s| s / per_step[0]).collect::<Vec<f64>>(),
    })
}

/// Peak resident memory of this process [bytes] (Linux; 0 elsewhere).
fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

fn gpu(ctx: &adapter::GpuContext) -> Box<dyn Kernels> {
    Box::new(ctx.kernels().expect("kernels"))
}

/// The CPU twin on one core: the yardstick for the GPU path.
fn cpu() -> Box<dyn Kernels> {
    Box::new(CpuKernels::with_threads(1))
}

/// The CPU twin on every core (`--adapter cpu`).
fn cpu_all() -> Box<dyn Kernels> {
    Box::new(CpuKernels::default())
}

fn main() {
    let _ = adapter::prepare_mesa();
    let cells = env_list("RUTGRID_BENCH_CELLS", "0.02,0.01,0.005,0.002");
    let budget = env_f64("RUTGRID_BENCH_SECONDS", 2.0);
    let block_s = env_f64("RUTGRID_BENCH_BLOCK_S", 0.04);
    let scene_s = env_f64("RUTGRID_BENCH_SCENE_S", 45.0);
    let scene_cells = env_list("RUTGRID_BENCH_SCENE_CELLS", "0.02,0.01");
    let terrain = env_f64("RUTGRID_BENCH_TERRAIN", 1.0) != 0.0;
    let bulldozing_s = env_f64("RUTGRID_BENCH_BULLDOZING_S", 45.0);
    let api_steps = env_f64("RUTGRID_BENCH_API_STEPS", 1500.0) as usize;
    let belt_s = env_f64("RUTGRID_BENCH_BELT_S", 15.0);
    let ctx = adapter::open(AdapterChoice::Auto).expect("adapter");
    let mut results = Vec::new();
    let mut speedups = Vec::new();
    let emit = |v: Value, results: &mut Vec<Value>| {
        println!("{v}");
        results.push(v);
    };
    for &c in &cells {
        let cases = vec![
            kernel_case("gpu", gpu(&ctx), c),
            kernel_case("cpu_twin", cpu(), c),
            kernel_case("cpu_twin_all_cores", cpu_all(), c),
        ];
        let mut r = kernel_cases(cases, c, budget * 3.0, block_s).into_iter();
        let (g, t, a) = (r.next().unwrap(), r.next().unwrap(), r.next().unwrap());
        speedups.push(json!({
            "cell_m": c,
            "gpu_over_cpu_twin_speedup_evaluate": t["evaluate_s"].as_f64().unwrap() / g["evaluate_s"].as_f64().unwrap(),
            "gpu_over_cpu_twin_speedup_step": t["step_s"].as_f64().unwrap() / g["step_s"].as_f64().unwrap(),
        }));
        emit(g, &mut results);
        emit(t, &mut results);
        emit(a, &mut results);
    }
    if terrain {
        let lengths = [10.0f32, 100.0, 1000.0];
        for r in terrain_cases("gpu", || gpu(&ctx), &lengths) {
            emit(r, &mut results);
        }
        for r in terrain_cases("cpu_twin", cpu, &lengths) {
            emit(r, &mut results);
        }
    }
    if scene_s > 0.0 {
        for &c in &scene_cells {
            emit(scene_case("gpu", gpu(&ctx), c, scene_s), &mut results);
            emit(
                scene_case("cpu_twin_all_cores", cpu_all(), c, scene_s),
                &mut results,
            );
        }
    }
    // Bulldozing and soil flow against the plain scene: both whole, at 2 cm, on the adapter.
    let mut bulldozing = Value::Null;
    if bulldozing_s > 0.0 {
        let plain = scene_case("gpu", gpu(&ctx), 0.02, bulldozing_s);
        let b = scene_case_of(
            "xia2023_four_track_bulldozing",
            "gpu",
            gpu(&ctx),
            0.02,
            bulldozing_s,
        );
        // Step for step at the bulldozing scene's dt (0.1 s/13) for both, in turns.
        let dt = "sim.dt_s=0.0076923".to_string();
        let cell = "terrain.cell_m=0.02".to_string();
        let turns = interleaved_case(
            &ctx,
            "bulldozing_vs_plain_equal_dt_2cm",
            &[
                ("xia2023_four_track", vec![cell.clone(), dt.clone()]),
                ("xia2023_four_track_bulldozing", vec![cell, dt]),
            ],
            bulldozing_s,
            20,
        );
        bulldozing = json!({
            "simulated_s": bulldozing_s,
            "plain_wall_s": plain["wall_s"],
            "bulldozing_wall_s": b["wall_s"],
            "bulldozing_over_plain_wall": b["wall_s"].as_f64().unwrap() / plain["wall_s"].as_f64().unwrap(),
            "equal_dt_step_s": turns["step_s"],
            "bulldozing_over_plain_step_equal_dt": turns["over_first"][1],
        });
        emit(turns, &mut results);
        emit(plain, &mut results);
        emit(b, &mut results);
    }
    let mut belt = Value::Null;
    if belt_s > 0.0 {
        // Three arms at 1 cm stepping in turns: the rigid Xia scene, the road-wheel scene,
        // and the road-wheel scene held straight (the tension out of reach of any load, the
        // run's rise 1e-8 of a sag), whose grid work is the rigid run's, so its cost over
        // the rigid run's is the belt's own machinery: the rows, the solve, the profile's
        // upload and the kernels' reading of it.
        let cell = "terrain.cell_m=0.01".to_string();
        let held = vec![
            cell.clone(),
            "vehicle.track_system.initial_tension_n=1e12".to_string(),
            "vehicle.track_system.stiffness_n=0".to_string(),
        ];
        let turns = interleaved_case(
            &ctx,
            "belt_vs_rigid_1cm",
            &[
                ("xia2023_four_track", vec![cell.clone()]),
                ("xia2023_four_track_road_wheels", vec![cell]),
                ("xia2023_four_track_road_wheels", held),
            ],
            belt_s,
            20,
        );
        belt = json!({
            "simulated_s": belt_s,
            "step_s": turns["step_s"],
            "belt_over_rigid_step": turns["over_first"][1],
            "straight_belt_over_rigid_step": turns["over_first"][2],
        });
        emit(turns, &mut results);
    }
    let mut api = Value::Null;
    if api_steps > 0 {
        api = api_case(&ctx, 0.02, api_steps);
        emit(api.clone(), &mut results);
    }
    let step_at = |len: f32, backend: &str| {
        results
            .iter()
            .find(|r| {
                r["case"] == "terrain" && r["backend"] == backend && r["terrain_length_m"] == len
            })
            .and_then(|r| r["step_s"].as_f64())
            .unwrap_or(f64::NAN)
    };
    let info = ctx.backend_info();
    let summary = json!({
        "adapter": info.name,
        "device_type": info.device_type,
        "api": info.backend,
        "cpu_cores": std::thread::available_parallelism().map_or(0, |n| n.get()),
        // lavapipe's worker threads as this run had them (adapter::prepare_mesa's default
        // or the caller's LP_NUM_THREADS); a hardware adapter ignores it.
        "lp_num_threads": std::env::var("LP_NUM_THREADS").ok(),
        "kernel_block_s": block_s,
        "results": results,
        "speedups": speedups,
        // The headline figure, at 1 cm (cell sizes travel as f32: compare loosely).
        "gpu_over_cpu_twin_speedup_step": speedups
            .iter()
            .find(|s| (s["cell_m"].as_f64().unwrap_or(0.0) - 0.01).abs() < 1e-6)
            .map(|s| s["gpu_over_cpu_twin_speedup_step"].clone()),
        "step_cost_1000m_over_10m": {
            "gpu": step_at(1000.0, "gpu") / step_at(10.0, "gpu"),
            "cpu_twin": step_at(1000.0, "cpu_twin") / step_at(10.0, "cpu_twin"),
        },
        "bulldozing_vs_plain_2cm": bulldozing,
        "api_vs_internal_2cm": api,
        "belt_vs_rigid_1cm": belt,
        "bytes_per_stored_cell": std::mem::size_of::<Cell>(),
        "peak_resident_bytes": peak_rss(),
    });
    eprintln!("{}", table(&summary));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/results.json");
    rutgrid::output::write_atomic(
        &path,
        (serde_json::to_string_pretty(&summary).unwrap() + "\n").as_bytes(),
    )
    .expect("write results");
}

/// The results as a Markdown table, for the terminal and the README.
fn table(s: &Value) -> String {
    let mut t = format!(
        "adapter: {} ({}), LP_NUM_THREADS={}\n\n",
        s["adapter"], s["api"], s["lp_num_threads"]
    );
    t += "| case | backend | cell [m] | visited | in contact | evaluate [ms] | step [ms] | ns/contact cell (step) |\n|---|---|---|---|---|---|---|---|\n";
    let rs = s["results"].as_array().unwrap();
    for r in rs.iter().filter(|r| r["case"] == "kernels") {
        t += &format!(
            "| kernels | {} | {} | {} | {} | {:.3} | {:.3} | {:.1} |\n",
            r["backend"].as_str().unwrap(),
            r["cell_m"].as_f64().unwrap() as f32,
            r["cells_visited"],
            r["cells_in_contact"],
            r["evaluate_s"].as_f64().unwrap() * 1e3,
            r["step_s"].as_f64().unwrap() * 1e3,
            r["ns_per_contact_cell_step"].as_f64().unwrap(),
        );
    }
    t += "\n| terrain length [m] | backend | step [ms] | stored tiles |\n|---|---|---|---|\n";
    for r in rs.iter().filter(|r| r["case"] == "terrain") {
        t += &format!(
            "| {} | {} | {:.3} | {} |\n",
            r["terrain_length_m"],
            r["backend"].as_str().unwrap(),
            r["step_s"].as_f64().unwrap() * 1e3,
            r["stored_tiles"]
        );
    }
    let scenes: Vec<&Value> = rs.iter().filter(|r| r["case"] == "scene").collect();
    if !scenes.is_empty() {
        t += "\n| scene | backend | cell [m] | simulated [s] | wall [s] | real-time factor |\n|---|---|---|---|---|---|\n";
        for r in scenes {
            t += &format!(
                "| {} | {} | {} | {} | {:.1} | {:.2} |\n",
                r["scene"].as_str().unwrap(),
                r["backend"].as_str().unwrap(),
                r["cell_m"].as_f64().unwrap() as f32,
                r["simulated_s"],
                r["wall_s"].as_f64().unwrap(),
                r["real_time_factor"].as_f64().unwrap()
            );
        }
    }
    if let Some(r) = s["bulldozing_vs_plain_2cm"]["bulldozing_over_plain_wall"].as_f64() {
        t += &format!("\nbulldozing scene over the plain scene, wall time at 2 cm: {r:.2}×\n");
    }
    if let Some(r) = s["api_vs_internal_2cm"]["api_over_internal_step"].as_f64() {
        t += &format!(
            "terrain API step over the internal vehicle's step at 2 cm: {r:.3}× ({:.3} ms against {:.3} ms)\n",
            s["api_vs_internal_2cm"]["api_step_s"].as_f64().unwrap_or(0.0) * 1e3,
            s["api_vs_internal_2cm"]["internal_step_s"].as_f64().unwrap_or(0.0) * 1e3
        );
    }
    t += &format!(
        "\nbytes per stored cell: {}; peak resident memory: {:.1} MiB\n",
        s["bytes_per_stored_cell"],
        s["peak_resident_bytes"].as_f64().unwrap_or(0.0) / 1048576.0
    );
    t
}
