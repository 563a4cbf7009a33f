//! Kernel throughput: the contact kernel (evaluate = contact + reduce + 512-byte readback)
//! and commit, on the selected adapter and on the CPU twin, measured in one run.
//!
//! `cargo bench --bench kernels` (or `cargo run --release --bench kernels`). Prints one JSON
//! object per case on stdout and writes them all to bench/results.json.
//! Options via env: RUTGRID_BENCH_CELL_M (default 0.01), RUTGRID_BENCH_ITERS (default 200).

use std::time::Instant;

use glam::Vec3;
use rutgrid::adapter::{self, AdapterChoice};
use rutgrid::cpu::CpuKernels;
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{GridSpec, InitialSurface};
use rutgrid::soil::{SoilGpu, SHEAR_WONG};
use rutgrid::{Kernels, SoilGrid};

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

/// Four Xia tracks (1.41 × 0.55 m, 1.6 m apart, 0.4 m front/rear gap), driven at 20 % slip.
fn tracks(z: f32) -> Vec<Footprint> {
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
    for (x, y) in [(0.905, 0.8), (0.905, -0.8), (-0.905, 0.8), (-0.905, -0.8)] {
        let pose = FootprintPose {
            center: Vec3::new(x, y, z),
            velocity: Vec3::new(0.4, 0.0, 0.0),
            v_belt: 0.5,
            slip: 0.2,
            ..Default::default()
        };
        v.push(Footprint::new(&shape, &pose));
    }
    v
}

fn measure(name: &str, kernels: Box<dyn Kernels>, cell_m: f32, iters: u32) -> serde_json::Value {
    let spec = GridSpec {
        nx: (4.5 / cell_m) as u32,
        ny: (2.4 / cell_m) as u32,
        cell_m,
        x0: -2.25,
        y0: -1.2,
    };
    let mut grid = SoilGrid::new(
        spec,
        xia_soil(),
        &InitialSurface::Flat { height: 0.0 },
        kernels,
    )
    .expect("grid");
    let info = grid.backend_info();
    let dt = 1e-3;
    let fps = tracks(-0.25);
    let cells_in_contact = grid
        .evaluate(&fps, dt)
        .unwrap()
        .iter()
        .map(|w| w.cells)
        .sum::<f32>() as f64;
    let tiles = grid.active_tiles().len();
    // warm-up
    for _ in 0..5 {
        grid.evaluate(&fps, dt).unwrap();
    }
    let t = Instant::now();
    for _ in 0..iters {
        grid.evaluate(&fps, dt).unwrap();
    }
    let eval_s = t.elapsed().as_secs_f64() / iters as f64;
    let t = Instant::now();
    for _ in 0..iters {
        grid.step(&fps, dt).unwrap();
    }
    let step_s = t.elapsed().as_secs_f64() / iters as f64;
    let visited = (tiles * 256) as f64;
    serde_json::json!({
        "case": name,
        "adapter": info.name,
        "backend": info.backend,
        "cell_m": cell_m,
        "tiles": tiles,
        "cells_visited": visited,
        "cells_in_contact": cells_in_contact,
        "evaluate_s": eval_s,
        "step_s": step_s,
        "contact_cells_per_s": visited / eval_s,
        "step_cells_per_s": visited / step_s,
    })
}

fn main() {
    let cell_m: f32 = std::env::var("RUTGRID_BENCH_CELL_M")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.01);
    let iters: u32 = std::env::var("RUTGRID_BENCH_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let ctx = adapter::open(AdapterChoice::Auto).expect("adapter");
    let gpu = measure(
        "gpu",
        Box::new(ctx.kernels().expect("kernels")),
        cell_m,
        iters,
    );
    println!("{gpu}");
    let cpu = measure(
        "cpu_twin",
        Box::new(CpuKernels::default()),
        cell_m,
        (iters / 10).max(3),
    );
    println!("{cpu}");
    let ratio = cpu["evaluate_s"].as_f64().unwrap() / gpu["evaluate_s"].as_f64().unwrap();
    let summary = serde_json::json!({"results": [gpu, cpu], "gpu_over_cpu_twin_speedup_evaluate": ratio,
        "gpu_over_cpu_twin_speedup_step": cpu["step_s"].as_f64().unwrap() / gpu["step_s"].as_f64().unwrap()});
    println!("{}", serde_json::json!({"speedup_evaluate": ratio}));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("bench/results.json");
    rutgrid::output::write_atomic(
        &path,
        (serde_json::to_string_pretty(&summary).unwrap() + "\n").as_bytes(),
    )
    .expect("write results");
}
