//! Virtual bevameter physics on the GPU path (software adapter in CI) against docs/physics.md, "Pressure–sinkage"
//! closed forms, with the Xia et al. 2023 seafloor soil (docs/physics.md, "Reference cases and their inputs").

mod common;

use common::*;
use rutgrid::sim::plate::PhaseEnd;
use rutgrid::soil::closed_form::static_sinkage;
use rutgrid::{Params as Scene, Simulation};

const KC: f64 = 0.81e3;
const KPHI: f64 = 3.88e4;
const N: f64 = 0.48;
const B: f64 = 0.55;

fn xia_scene(sets: &[&str]) -> Scene {
    scene_with("xia2023_plate.toml", sets)
}

/// One `plate.csv` row.
#[derive(Debug)]
struct Row {
    t_s: f64,
    sinkage_m: f64,
    pressure_pa: f64,
}

struct PlateRun {
    rows: Vec<Row>,
    phases: Vec<PhaseEnd>,
}

/// The scene's plate through `Simulation` on the GPU kernels.
fn run(scene: &Scene) -> (PlateRun, Simulation) {
    let mut sim = Simulation::plate(scene.clone(), gpu_kernels()).expect("simulation");
    let rows = sim
        .record()
        .expect("plate run")
        .into_iter()
        .map(|r| Row {
            t_s: r[0],
            sinkage_m: r[1],
            pressure_pa: r[2],
        })
        .collect();
    let phases = sim.plate_run().unwrap().phases.clone();
    (PlateRun { rows, phases }, sim)
}

fn static_error(cell_m: f32, yaw_deg: f32) -> (f64, f64) {
    let cell = format!("terrain.cell_m={cell_m}");
    let yaw = format!("plate.yaw_deg={yaw_deg}");
    let s = xia_scene(&[
        &cell,
        &yaw,
        "terrain.size_m=[2.0, 1.6]",
        "plate.targets_pa=[22150.0]",
        "plate.rate_mps=0.5",
    ]);
    let (run, _) = run(&s);
    let z = run.phases[0].sinkage_m;
    let exact = static_sinkage(KC, KPHI, N, B, 22150.0);
    (z, (z - exact).abs() / exact)
}

/// docs/physics.md, "Pressure–sinkage": z = (p/(kc/b + kφ))^(1/n) = 0.2878 m at 22.15 kPa. Tolerance 1 % (issue);
/// the plate's edge cells are weighted by their covered fraction, so an axis-aligned plate
/// is exact up to f32 and the bisection; a yawed plate shows the O(h²) corner error.
#[test]
fn static_sinkage_matches_bekker_and_converges() {
    let exact = static_sinkage(KC, KPHI, N, B, 22150.0);
    eprintln!("static sinkage at 22.15 kPa, exact {exact:.6} m");
    eprintln!(
        "{:>8} {:>8} {:>12} {:>12}",
        "cell_m", "yaw_deg", "z_m", "rel_err"
    );
    for yaw in [0.0f32, 30.0] {
        let mut errs = Vec::new();
        for cell in [0.02f32, 0.01, 0.005] {
            let (z, err) = static_error(cell, yaw);
            eprintln!("{cell:>8} {yaw:>8} {z:>12.6} {err:>12.3e}");
            assert!(
                err < 0.01,
                "cell {cell} yaw {yaw}: sinkage {z} vs {exact}, error {err}"
            );
            errs.push(err);
        }
        if yaw == 0.0 {
            // Aligned: edge coverage is exact, what remains is f32 round-off.
            assert!(errs.iter().all(|&e| e < 2e-5), "aligned plate: {errs:?}");
        } else {
            // Shrinks with h until it meets the f32/bisection floor (~1e-5).
            assert!(
                errs[1] < errs[0],
                "yaw {yaw}: error must shrink with h: {errs:?}"
            );
            assert!(
                errs[2] <= errs[1].max(1e-5),
                "yaw {yaw}: error must shrink with h: {errs:?}"
            );
        }
    }
}

/// docs/physics.md, "Pressure–sinkage", linear law: full unloading rebounds the surface by rs·z1; reloading to p1
/// compresses it by rs·z1 again (back to z1); loading beyond p1 follows the virgin curve.
/// Tolerance 1 % of the rebound (issue).
#[test]
fn unload_rebounds_by_rs_z1_and_reload_returns_to_virgin_curve() {
    let s = xia_scene(&["plate.rate_mps=0.1"]);
    let (run, mut sim) = run(&s);
    let ph = &run.phases;
    assert_eq!(ph.len(), 4);
    let z1 = ph[0].sinkage_m;
    let rs = 0.1;
    let rebound = z1 - ph[1].sinkage_m;
    assert!(
        (rebound - rs * z1).abs() < 0.01 * rs * z1,
        "rebound {rebound} vs rs·z1 {}",
        rs * z1
    );
    let recompress = ph[2].sinkage_m - ph[1].sinkage_m;
    assert!(
        (recompress - rs * z1).abs() < 0.01 * rs * z1,
        "reload compression {recompress} vs {}",
        rs * z1
    );
    let z30 = static_sinkage(KC, KPHI, N, B, 30000.0);
    assert!(
        (ph[3].sinkage_m - z30).abs() < 0.01 * z30,
        "virgin continuation {} vs {z30}",
        ph[3].sinkage_m
    );
    // The unloading branch is the straight line p = p1·(1 − (z1 − z)/(z1·rs)).
    let p1 = ph[0].pressure_pa;
    let mut checked = 0;
    let unload_rows = run.rows.iter().skip_while(|r| {
        r.t_s
            <= run
                .rows
                .iter()
                .find(|r| r.pressure_pa >= 22150.0)
                .unwrap()
                .t_s
    });
    for r in unload_rows.take_while(|r| r.pressure_pa > 0.0 && r.sinkage_m <= z1) {
        let expect = p1 * (1.0 - (z1 - r.sinkage_m) / (z1 * rs));
        assert!(
            (r.pressure_pa - expect).abs() < 0.01 * p1,
            "unload row {r:?}: expected {expect}"
        );
        checked += 1;
    }
    assert!(checked > 5, "unloading rows checked: {checked}");
    // The grid remembers: every cell under the plate has z1 at the final sinkage and two passes.
    let cells = sim.cells().unwrap();
    let g = *sim.grid().spec();
    let (ix, iy) = g.cell_at(0.0, 0.0).unwrap();
    let c = cells[g.index(ix, iy)];
    assert_eq!(c.passes(), 2, "load and reload are two contact episodes");
    assert!(
        (c.z1 as f64 - ph[3].sinkage_m).abs() < 1e-4,
        "z1 {} vs {}",
        c.z1,
        ph[3].sinkage_m
    );
}

/// docs/physics.md, "Pressure–sinkage", rutted-soil law: on reload the cell follows the stiffer rutted Bekker curve
/// from its rebounded surface, capped at p1, so at half of p1 it is compressed less than
/// the linear law gives, and it still hands over to the virgin curve beyond z1.
#[test]
fn rutted_reload_is_stiffer_than_linear_and_hands_over_at_z1() {
    let run_with = |law: &str| {
        let s = xia_scene(&[
            &format!("soil.reload_law={law}"),
            "plate.targets_pa=[22150.0, 0.0, 11075.0, 30000.0]",
            "plate.rate_mps=0.1",
        ]);
        run(&s).0
    };
    let lin = run_with("linear");
    let rut = run_with("rutted");
    let zu = lin.phases[1].sinkage_m;
    let z1 = lin.phases[0].sinkage_m;
    let lin_half = lin.phases[2].sinkage_m - zu;
    let rut_half = rut.phases[2].sinkage_m - zu;
    // Linear: half of p1 at half of rs·z1. Rutted: (p/(kcr/b + kφr))^(1/n).
    assert!(
        (lin_half - 0.5 * 0.1 * z1).abs() < 0.01 * 0.1 * z1,
        "linear half reload {lin_half}"
    );
    let expect = (11075.0 / (2.45e3 / B + 1.17e5)).powf(1.0 / N);
    assert!(
        (rut_half - expect).abs() < 0.01 * expect,
        "rutted half reload {rut_half} vs {expect}"
    );
    assert!(rut_half < lin_half);
    let z30 = static_sinkage(KC, KPHI, N, B, 30000.0);
    assert!((rut.phases[3].sinkage_m - z30).abs() < 0.01 * z30);
}
