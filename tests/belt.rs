//! Belt lower runs on the grid (docs/physics.md, "Track systems"): the profile the contact
//! kernel presses with and the rows it sums the run's load into, on the GPU path against
//! the CPU twin, and against the rigid run they generalise.
//!
//! Tolerances: wrenches and cells as tests/twin.rs (1e-5 relative with a floor of 1e-5 of
//! the sum's scale: pow/exp differ by ULPs between lavapipe and libm). A row is a sum of
//! its cells' forces each rounded to 1/4096 N: a cell whose force differs by an ULP between
//! the backends can round the other way, so a row may differ by one unit per cell in it;
//! the rows are held to that plus 1e-5 of the row.

mod common;

use common::*;
use glam::Vec3;
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{GridSpec, InitialSurface};
use rutgrid::soil::SoilGpu;
use rutgrid::wrench::{BELT_ROW_SCALE, MAX_BELT_NODES, MAX_FP};
use rutgrid::{SoilGrid, Wrench};

fn spec() -> GridSpec {
    GridSpec {
        nx: 450,
        ny: 240,
        cell_m: 0.01,
        x0: -2.25,
        y0: -1.2,
    }
}

/// Give footprints `with` (index, nodes) belts whose heights come from `h(k, node, n)`;
/// returns the footprints and the `BELT_H` block.
fn with_belts(
    mut fps: Vec<Footprint>,
    with: &[(usize, usize)],
    h: impl Fn(usize, usize, usize) -> f32,
) -> (Vec<Footprint>, Vec<f32>) {
    let mut heights = vec![0.0f32; MAX_FP * MAX_BELT_NODES];
    for &(k, n) in with {
        fps[k].belt = n as u32 | (k as u32) << 16;
        for i in 0..n {
            heights[k * MAX_BELT_NODES + i] = h(k, i, n);
        }
    }
    (fps, heights)
}

/// Two steps on `kernels` (an evaluation and its commit, then a fused step 3 cm on): the
/// wrenches and rows of both and the cells after.
fn two_steps(
    soil: SoilGpu,
    kernels: Box<dyn rutgrid::Kernels>,
    fps: &[Footprint],
    heights: &[f32],
) -> (Vec<Vec<Wrench>>, Vec<Vec<i32>>, Vec<rutgrid::grid::Cell>) {
    let mut g = SoilGrid::new(
        spec(),
        rutgrid::soil::single_soil(soil),
        None,
        &InitialSurface::Flat { height: 0.0 },
        kernels,
    )
    .unwrap();
    g.set_belt_heights(heights.to_vec());
    let dt = 1e-3;
    let w1 = g.evaluate(fps, dt).unwrap();
    let r1 = g.belt_rows().to_vec();
    g.commit().unwrap();
    let w2 = g.step(&common::moved(fps), dt).unwrap();
    let r2 = g.belt_rows().to_vec();
    (vec![w1, w2], vec![r1, r2], g.cells().unwrap())
}

fn close(a: f32, b: f32, scale: f32) -> bool {
    (a - b).abs() <= 1e-5 * b.abs() + 1e-5 * scale
}

#[test]
fn gpu_matches_cpu_twin_with_belt_profiles() {
    // Two tracks with belts (37 and 128 nodes, sagging and rising by a few cm), two rigid.
    let (fps, heights) = with_belts(
        xia_tracks(0.0, -0.26, 0.03),
        &[(0, 37), (3, 128)],
        |k, i, n| {
            let x = i as f32 / (n - 1) as f32;
            let wave = (x * std::f32::consts::PI * (3 + k) as f32).sin();
            0.03 * wave * (1.0 - (2.0 * x - 1.0).powi(8))
        },
    );
    let soil = xia_soil();
    let (wg, rg, cg) = two_steps(soil, gpu_kernels(), &fps, &heights);
    let (wc, rc, cc) = two_steps(soil, cpu_kernels(), &fps, &heights);
    for step in 0..2 {
        for (k, (g, c)) in wg[step].iter().zip(&wc[step]).enumerate() {
            let scale = c.force.length() + c.pressure_force.abs();
            for (name, a, b) in [
                ("Fx", g.force.x, c.force.x),
                ("Fz", g.force.z, c.force.z),
                ("My", g.moment.y, c.moment.y),
                ("pressure_force", g.pressure_force, c.pressure_force),
            ] {
                assert!(
                    close(a, b, scale),
                    "step {step} footprint {k} {name}: gpu {a} vs cpu {b}"
                );
            }
        }
        assert_eq!(rg[step].len(), 2 * MAX_FP * MAX_BELT_NODES);
        assert_eq!(rc[step].len(), rg[step].len());
        for (i, (a, b)) in rg[step].iter().zip(&rc[step]).enumerate() {
            // One unit per cell a row may hold (a 1 cm row across a 0.55 m track: 56).
            let tol = 60.0 + 1e-5 * b.abs() as f64;
            assert!(
                ((a - b) as f64).abs() <= tol,
                "step {step} row {i}: gpu {a} vs cpu {b}"
            );
        }
        // Only the belt footprints have rows: their straight runs' share of the pressure
        // force (the end wheels' arcs carry the rest).
        for (k, w) in wc[step].iter().enumerate() {
            let at = 2 * k * MAX_BELT_NODES;
            let sum: f64 = (0..MAX_BELT_NODES)
                .map(|i| rc[step][at + 2 * i] as f64)
                .sum::<f64>()
                / BELT_ROW_SCALE as f64;
            if k == 0 || k == 3 {
                // Each cell's force is rounded to 1/4096 N: at most half a unit a cell.
                let tol = 0.5 * w.cells as f64 / BELT_ROW_SCALE as f64 + 1e-5 * sum.abs();
                let all = w.pressure_force as f64;
                assert!(
                    sum <= all + tol && sum > 0.5 * all,
                    "step {step} footprint {k}: rows {sum} N of pressure force {all} N"
                );
            } else {
                assert_eq!(sum, 0.0, "rigid footprint {k} has rows");
            }
        }
    }
    let mut differ = 0;
    for (g, c) in cg.iter().zip(&cc) {
        if !close(g.surf, c.surf, 0.3) || !close(g.p, c.p, 1e5) {
            differ += 1;
        }
    }
    assert_eq!(differ, 0, "{differ} cells differ between gpu and cpu");
}

/// A belt with every node at height 0 is the rigid run: the same bits on either backend.
#[test]
fn a_flat_belt_presses_exactly_as_the_rigid_run() {
    let soil = xia_soil();
    let rigid = xia_tracks(0.0, -0.26, 0.03);
    let (flat, heights) = with_belts(rigid.clone(), &[(0, 2), (1, 64), (2, 128)], |_, _, _| 0.0);
    for make in [
        gpu_kernels as fn() -> Box<dyn rutgrid::Kernels>,
        cpu_kernels,
    ] {
        let (wr, _, cr) = two_steps(soil, make(), &rigid, &[]);
        let (wb, rows, cb) = two_steps(soil, make(), &flat, &heights);
        assert_eq!(wr, wb, "wrenches");
        assert!(cr == cb, "cells");
        assert!(rows[1].iter().any(|&r| r != 0));
    }
}

/// A belt sagging below the run's line between its ends presses deeper there: more force
/// in the middle rows than the rigid run gives them, and a larger total at the same height.
#[test]
fn a_sagging_belt_loads_its_middle_rows() {
    let soil = xia_soil();
    let n = 64;
    let sag = |_: usize, i: usize, n: usize| {
        let x = i as f32 / (n - 1) as f32;
        -0.02 * (std::f32::consts::PI * x).sin()
    };
    let (flat, h0) = with_belts(xia_tracks(0.0, -0.2, 0.0), &[(0, n)], |_, _, _| 0.0);
    let (sagged, h1) = with_belts(xia_tracks(0.0, -0.2, 0.0), &[(0, n)], sag);
    let (wf, rf, _) = two_steps(soil, cpu_kernels(), &flat, &h0);
    let (ws, rs, _) = two_steps(soil, cpu_kernels(), &sagged, &h1);
    let mid = 2 * (n / 2);
    assert!(rs[0][mid] > rf[0][mid], "{} vs {}", rs[0][mid], rf[0][mid]);
    // p ∝ z^0.48: a mean 1.3 cm deeper at 0.2 m presses about 3 % harder.
    let gain = ws[0][0].pressure_force / wf[0][0].pressure_force;
    assert!(gain > 1.02 && gain < 1.06, "gain {gain}");
    // The other tracks are untouched.
    assert_eq!(ws[0][1], wf[0][1]);
}

/// Road wheels are repeated loads (issue 41, item 3): a cell the run passes over is pressed
/// under each of five road wheels, unloads where the belt rises between them and reloads
/// under the next, out of its own history. The run is held at a constant height and level
/// while it drives over the cell, its profile five dips 0.4 m apart (the belt 1 cm higher
/// between them) on a soil that rebounds by half its sinkage (rs = 0.5, so the cell stays
/// in contact between the wheels: a cell out of contact keeps its last pressure); the
/// cell's pressure has five peaks, one under each wheel. The same run with a straight
/// bottom loads it once.
#[test]
fn a_cell_under_five_road_wheels_sees_five_load_peaks() {
    let spec = GridSpec {
        nx: 400,
        ny: 48,
        cell_m: 0.01,
        x0: -1.5,
        y0: -0.24,
    };
    let (n, len) = (121usize, 2.4f32);
    let wheels = [-0.8f32, -0.4, 0.0, 0.4, 0.8];
    // Heights above the line: 0 at each wheel, up to 2 cm between (parabolic arcs); the
    // ends, 0.4 m from the outer wheels, on the line too.
    let dip = |x: f32| {
        let mut z: f32 = 0.01;
        for w in wheels {
            let d = ((x - w).abs() / 0.2).min(1.0);
            z = z.min(0.01 * d * (2.0 - d));
        }
        z
    };
    let soil = SoilGpu {
        rs: 0.5,
        ..xia_soil()
    };
    let peaks = |belt: bool| -> usize {
        let mut g = SoilGrid::new(
            spec,
            rutgrid::soil::single_soil(soil),
            None,
            &InitialSurface::Flat { height: 0.0 },
            gpu_kernels(),
        )
        .unwrap();
        let shape = FootprintShape::plate(len, 0.3);
        let mut heights = vec![0.0f32; MAX_FP * MAX_BELT_NODES];
        for (i, h) in heights.iter_mut().take(n).enumerate() {
            *h = dip(-0.5 * len + len * i as f32 / (n - 1) as f32);
        }
        g.set_belt_heights(if belt { heights } else { Vec::new() });
        // The cell at x = 0.5 m, on the centre line.
        let (ix, iy) = (200usize, 24usize);
        let ntx = spec.nx as usize / 16;
        let at = ((iy / 16) * ntx + ix / 16) * 256 + (iy % 16) * 16 + ix % 16;
        let mut p = Vec::new();
        for step in 0..300 {
            let mut fp = Footprint::new(
                &shape,
                &FootprintPose {
                    center: Vec3::new(-1.3 + 0.01 * step as f32, 0.0, -0.06),
                    velocity: Vec3::new(0.5, 0.0, 0.0),
                    v_belt: 0.5,
                    ..Default::default()
                },
            );
            if belt {
                fp.belt = n as u32;
            }
            g.step(&[fp], 0.02).unwrap();
            p.push(g.cells().unwrap()[at].p);
        }
        // Peaks: local maxima standing 20 % above the trough before them.
        let top = p.iter().cloned().fold(0.0f32, f32::max);
        assert!(top > 1e3, "the cell was pressed ({top} Pa)");
        let mut count = 0;
        let mut low = f32::MAX;
        let mut rising = false;
        for w in p.windows(2) {
            low = low.min(w[0]);
            if w[1] > w[0] {
                rising = true;
            } else if rising && w[1] < w[0] {
                if w[0] > 1.2 * low.max(0.05 * top) {
                    count += 1;
                }
                low = w[1];
                rising = false;
            }
        }
        count
    };
    assert_eq!(peaks(true), 5, "under the belt");
    assert!(peaks(false) <= 1, "under the straight run");
}

/// The rig built from a vehicle with road wheels runs the same belt lower run (issue 41,
/// item 5): on Rahman's seven-wheel design it carries the same load as the rigid rig, its
/// thrust within 2 % of it (the shear law is the same; the run's shape moves where along
/// it the soil presses), and it sinks deeper, the wheels pressing the soil the run between
/// them leaves.
#[test]
fn the_rig_runs_the_vehicles_belt() {
    use rutgrid::{Params, Simulation};
    let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let sets = ["terrain.cell_m=0.04".to_string()];
    let point = |name: &str| {
        let p = Params::load(&scenes.join(name), &sets).unwrap();
        let mut sim = Simulation::drawbar(p, gpu_kernels(), vec![0.15], 1).unwrap();
        let out = sim.record().unwrap();
        let h = sim.header();
        let col = |c: &str| out[0][h.iter().position(|x| x == c).unwrap()];
        (col("thrust_N"), col("normal_N"), col("sinkage_rear_m"))
    };
    let rigid = point("rahman_designed_vehicle.toml");
    let belt = point("rahman_designed_vehicle_road_wheels.toml");
    assert!(
        (belt.1 - rigid.1).abs() < 1e-3 * rigid.1,
        "{belt:?} vs {rigid:?}"
    );
    assert!(
        (belt.0 - rigid.0).abs() < 0.02 * rigid.0,
        "{belt:?} vs {rigid:?}"
    );
    assert!(belt.2 > rigid.2, "{belt:?} vs {rigid:?}");
}

/// Xia's road-wheel track on the rig built from his vehicle (issue 41, item 5) pitches to
/// where its pitch moment jumps: the run's links and wheels make the grid's moment jump by
/// more than the rig's loose tolerance as one row of cells changes (+44 to −46 of the
/// tolerance's units across 1e-5 rad at slip 0.1), so no pitch zeroes it and the rig
/// stopped with "no equilibrium". It now takes the pitch that moments of both signs bracket
/// within `PITCH_JUMP`: the load is carried within the loose tolerance, the moment's
/// residual stands a little past it (a jump's half), the rear end, the sprocket's, sinks
/// deeper, and the thrust is the closed form's.
#[test]
fn the_rig_balances_a_belted_track_where_its_moment_jumps() {
    use rutgrid::sim::Body;
    use rutgrid::{Params, Simulation};
    let scenes = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let p = Params::load(&scenes.join("xia2023_four_track_road_wheels.toml"), &[]).unwrap();
    let mut sim = Simulation::drawbar(p, gpu_kernels(), vec![0.1], 1).unwrap();
    let out = sim.record().unwrap_or_else(|e| panic!("{e}"));
    let h = sim.header();
    let col = |c: &str| out[0][h.iter().position(|x| x == c).unwrap()];
    let Body::Drawbar(d) = sim.body() else {
        unreachable!()
    };
    // The vertical force within the loose tolerance (2e-3 of the load) at every step, the
    // moment past it by a jump's half at most, not by a failed search.
    assert!(d.worst_residual() < 5e-3, "{}", d.worst_residual());
    assert!(col("sinkage_rear_m") > col("sinkage_front_m"));
    // The thrust is the closed form's within the 4 % the rigid rig holds (the idler arc and
    // the discrete grid, tests/rig.rs): 3 999 N against 4 026 N measured.
    let e = col("thrust_N") / col("thrust_closed_form_N") - 1.0;
    assert!(
        e.abs() < 0.04,
        "thrust {} vs {}",
        col("thrust_N"),
        col("thrust_closed_form_N")
    );
}
