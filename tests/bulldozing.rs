//! Bulldozing and soil flow on the grid (SPEC §3.4) and the rut-aware estimators (SPEC §6)
//! on the GPU path (software adapter in CI).

mod common;

use common::*;
use glam::Vec3;
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{GridSpec, F_IN_CONTACT};
use rutgrid::soil::estimators;
use rutgrid::soil::resistance::{Resistances, Rut, TrackLoad};
use rutgrid::Simulation;

/// A level, flat-ended rig (vertical front wall) of 1.0 × 0.4 m on the LETE rig scene with
/// the soil keys `soil` swapped in, sunk to about `z_b` by its load, bulldozing on.
fn wall_rig(cell: f32, soil: &[&str], kc: f64, kphi: f64, n: f64, z_b: f64) -> rutgrid::Params {
    let load = (kc / 0.4 + kphi) * z_b.powf(n) * 0.4;
    let mut sets: Vec<String> = [
        "rig.length_m=1.0",
        "rig.width_m=0.4",
        "rig.wheel_radius_m=0.0",
        "rig.pitch_free=false",
        "rig.settle_lengths=1.05",
        "rig.measure_lengths=0.1",
        "terrain.size_m=[2.5, 0.6]",
        "soil.bulldozing=passive",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    sets.push(format!("terrain.cell_m={cell}"));
    sets.push(format!("rig.load_n={load}"));
    sets.push(format!("soil.kc={kc}"));
    sets.push(format!("soil.kphi={kphi}"));
    sets.push(format!("soil.n={n}"));
    sets.extend(soil.iter().map(|s| s.to_string()));
    let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    scene_with("lete_sand_track.toml", &sets)
}

/// SPEC §3.4: a vertical wall of width b at buried depth zB moving through level soil feels
/// Rb = b·[0.67·c·zB·Kc + 0.5·zB²·γs·Kγ]. Tolerance 2 % (issue). The cells around the wall
/// share its whole buried face with hat weights that sum to one wherever the wall stands,
/// lateral edge cells carry their covered width: on an aligned grid the sum is exact to
/// f32 at any spacing.
#[test]
fn vertical_wall_feels_the_rankine_passive_closed_form() {
    // (label, soil keys, kc, kφ, n): Xia's clay (φ = 6°), Baek's silty sand at DR 60 %
    // (c = 8.8 kPa, φ = 36.4°, γd = 15.2 kN/m³; the source gave no Bekker moduli, LETE's
    // are used), NIOT's φ = 0 seabed clay (c = 2 kPa, ρ = 1100 kg/m³; Xia's moduli, as in
    // the Janarthanan scenes).
    let cases: [(&str, Vec<&str>, f64, f64, f64); 3] = [
        (
            "Xia clay",
            vec![
                "soil.c_pa=5000.0",
                "soil.phi_deg=6.0",
                "soil.gamma_n_m3=14157.0",
                "soil.nc=7.77",
                "soil.ngamma=0.65",
            ],
            810.0,
            38800.0,
            0.48,
        ),
        (
            "Baek sand DR60",
            vec![
                "soil.c_pa=8800.0",
                "soil.phi_deg=36.4",
                "soil.gamma_n_m3=15200.0",
            ],
            102e3,
            5301e3,
            0.79,
        ),
        (
            "phi = 0 clay",
            vec![
                "soil.c_pa=2000.0",
                "soil.phi_deg=0.0",
                "soil.gamma_n_m3=10791.0",
            ],
            810.0,
            38800.0,
            0.48,
        ),
    ];
    for (label, soil, kc, kphi, n) in cases {
        let mut errs = Vec::new();
        for cell in [0.02f32, 0.01] {
            let p = wall_rig(cell, &soil, kc, kphi, n, 0.06);
            let e = p.estimators;
            let c = p.soil.c as f64;
            let mut sim = Simulation::drawbar(p, gpu_kernels(), vec![0.1], 1).unwrap();
            let rows = sim.record().unwrap();
            let h = sim.header();
            let col = |name: &str| rows[0][h.iter().position(|x| x == name).unwrap()];
            let z_b = col("sinkage_rear_m");
            assert!(
                (col("sinkage_front_m") - z_b).abs() < 1e-6,
                "{label}: the rig is held level"
            );
            let want = estimators::bulldozing(0.4, c, e.phi, e.gamma_n_m3, e.nc, e.ngamma, z_b);
            let got = col("R_passive_N");
            let err = (got - want) / want;
            eprintln!("{label} h = {cell}: zB {z_b:.4} m, R_passive {got:.1} N, closed form {want:.1} N ({err:+.2e})");
            assert!(err.abs() < 0.02, "{label} h = {cell}: {got} vs {want}");
            // The grid's resistance is the passive force here (a level flat bottom).
            assert!((col("R_grid_N") - got).abs() < 1e-3 * got);
            errs.push(err.abs());
        }
        assert!(
            errs[1] <= errs[0] + 1e-4,
            "{label}: no worse at the finer spacing"
        );
    }
}

/// Soil flow over a whole (short, coarse) Xia run with bulldozing: what the grid holds as
/// loose soil equals what was deposited (1e-4 relative), deposited + compacted = displaced,
/// and after the final relaxation no loose soil stands steeper than the repose angle
/// anywhere on the grid (2 % of the repose rise per cell: the relaxation converges
/// geometrically and stops after a fixed number of sweeps).
#[test]
fn soil_flow_conserves_volume_and_relaxes_to_repose() {
    let p = scene_with(
        "xia2023_four_track.toml",
        &[
            "terrain.cell_m=0.04",
            "sim.dt_s=0.004",
            "sim.settle_s=2.0",
            "sim.duration_s=3.0",
            "report.window_s=[0.0, 3.0]",
            "soil.bulldozing=passive",
            "soil.flow_fraction=0.3",
            "soil.repose_deg=35.0",
        ],
    );
    let h = p.grid.cell_m as f64;
    let tan_a = p.soil.tan_repose;
    let mut sim = Simulation::vehicle(p, gpu_kernels()).unwrap();
    let rows = sim.record().unwrap();
    assert_eq!(sim.status(), "ok");
    assert!(!rows.is_empty());
    let v = sim.grid().flow_totals();
    eprintln!("volumes: {v:?}");
    assert!(v.displaced_m3 > 0.05, "the tracks displace soil: {v:?}");
    assert!((v.deposited_m3 - 0.3 * v.displaced_m3).abs() < 1e-6 * v.displaced_m3);
    assert!((v.deposited_m3 + v.compacted_m3 - v.displaced_m3).abs() < 1e-9 * v.displaced_m3);
    let g = *sim.grid().spec();
    let cells = sim.cells().unwrap();
    let loose: f64 = cells.iter().map(|c| c.zf as f64).sum::<f64>() * h * h;
    eprintln!(
        "loose soil on the grid {loose:.6} m³ vs deposited {:.6} m³",
        v.deposited_m3
    );
    assert!(
        (loose - v.deposited_m3).abs() < 1e-4 * v.deposited_m3,
        "grid {loose} vs deposited {}",
        v.deposited_m3
    );
    assert!(
        cells.iter().all(|c| c.zf >= 0.0),
        "loose soil never negative"
    );
    let rise = g.cell_m * tan_a;
    let mut worst = 0.0f32;
    let mut berm = 0.0f32;
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            let c = cells[g.index(ix, iy)];
            berm = berm.max(c.surf - c.z0);
            if c.zf <= 1e-7 || c.flags & F_IN_CONTACT != 0 {
                continue;
            }
            for (jx, jy) in [
                (ix + 1, iy),
                (ix.wrapping_sub(1), iy),
                (ix, iy + 1),
                (ix, iy.wrapping_sub(1)),
            ] {
                if jx >= g.nx || jy >= g.ny {
                    continue;
                }
                let n = cells[g.index(jx, jy)];
                if n.flags & F_IN_CONTACT != 0 {
                    continue;
                }
                worst = worst.max((c.surf - n.surf - rise) / rise);
            }
        }
    }
    eprintln!(
        "steepest loose slope beyond repose: {:+.3} of the repose rise; tallest berm {berm:.3} m",
        worst
    );
    assert!(berm > 0.01, "berms rise above the original surface: {berm}");
    assert!(
        worst < 0.02,
        "loose soil steeper than repose by {worst} of the rise"
    );
}

/// SPEC §6 (Xia eqs. 24–27): a track entering a rut a plate pressed to z1 = 0.25 m reads
/// the rut from the grid — its share of the contact, the floor (1 − rs)·z1 left after
/// rebound, the front z1 — and its estimators follow the hand-evaluated formulas.
#[test]
fn track_entering_a_plate_rut_reads_the_rut_from_the_grid() {
    let p = scene_with("xia2023_four_track.toml", &[]);
    let spec = GridSpec {
        nx: 200,
        ny: 60,
        cell_m: 0.02,
        x0: -2.0,
        y0: -0.6,
    };
    let soil = p.soil;
    let mut grid = flat_grid(spec, soil, gpu_kernels());
    let z1 = 0.25f32;
    // A 1.0 m long plate from x = 0.01 (mid-cell: no cell sits exactly on its edge)
    // presses the rut, then lifts off (rebound).
    let plate = Footprint::new(
        &FootprintShape::plate(1.0, 0.55),
        &FootprintPose {
            center: Vec3::new(0.51, 0.0, -z1),
            ..Default::default()
        },
    );
    grid.step(&[plate], 1e-3).unwrap();
    grid.step(&[], 1e-3).unwrap();
    // A flat track (1.41 × 0.55 m) driving forward with its front 0.705 m over the rut.
    let track = Footprint::new(
        &FootprintShape::plate(1.41, 0.55),
        &FootprintPose {
            center: Vec3::new(0.0, 0.0, -0.26),
            velocity: Vec3::new(0.5, 0.0, 0.0),
            v_belt: 0.5,
            ..Default::default()
        },
    );
    let w = grid.evaluate(&[track], 1e-3).unwrap()[0];
    let rut = Rut::from_wrench(&w, soil.rs);
    eprintln!("rut under the track: {rut:?}");
    assert!(
        (rut.share - 0.5).abs() < 0.02,
        "half the track is in the rut: {}",
        rut.share
    );
    assert!(
        (rut.floor_m - 0.9 * 0.25).abs() < 1e-5,
        "floor {}",
        rut.floor_m
    );
    assert!((rut.front_m - 0.25).abs() < 1e-5, "front {}", rut.front_m);
    let est = Resistances::new(&p, 0.5, false);
    let load = TrackLoad {
        rut,
        width_m: 0.55,
        length_m: 1.41,
        sinkage_front_m: 0.26,
        sinkage_rear_m: 0.26,
        ..Default::default()
    };
    let e = est.track(&load);
    // By hand: z_r = max(0.26, 0.25) − 0.225 = 0.035; virgin part past z1 added.
    let (b, n, s) = (0.55f64, 0.48f64, rut.share);
    let zr = 0.26 - rut.floor_m;
    assert!((e.z_r_m - zr).abs() < 1e-12);
    let rc_r = b / (n + 1.0) * (2.45e3 / b + 1.17e5) * zr.powf(n + 1.0)
        + b / (n + 1.0)
            * (0.81e3 / b + 3.88e4)
            * (0.26f64.powf(n + 1.0) - rut.front_m.powf(n + 1.0));
    let rc_v = b / (n + 1.0) * (0.81e3 / b + 3.88e4) * 0.26f64.powf(n + 1.0);
    let want_rc = (1.0 - s) * rc_v + s * rc_r;
    // 1e-6: the soil record holds kc, kφ, n as f32.
    assert!(
        (e.compaction_n - want_rc).abs() < 1e-6 * want_rc,
        "{} vs {want_rc}",
        e.compaction_n
    );
    let kx = |phi: f64, nc: f64, ng: f64| {
        let (t, c2) = (phi.to_radians().tan(), phi.to_radians().cos().powi(2));
        ((nc - t) * c2, (2.0 * ng / t + 1.0) * c2)
    };
    let (kc, kg) = kx(6.0, 7.77, 0.65);
    let (kcr, kgr) = kx(4.46, 7.15, 0.45);
    let rb_v = b * (0.67 * 5000.0 * 0.26 * kc + 0.5 * 0.26 * 0.26 * 14157.0 * kg);
    let rb_r = b * (0.67 * 5000.0 * zr * kcr + 0.5 * zr * zr * 14157.0 * kgr);
    let want_rb = (1.0 - s) * rb_v + s * rb_r;
    assert!(
        (e.bulldozing_n - want_rb).abs() < 1e-6 * want_rb,
        "{} vs {want_rb}",
        e.bulldozing_n
    );
    // Fully in the rut, the rutted bulldozing is a small fraction of the virgin one.
    let full = est.track(&TrackLoad {
        rut: Rut { share: 1.0, ..rut },
        ..load
    });
    assert!(
        full.bulldozing_n < 0.2 * rb_v,
        "{} vs virgin {rb_v}",
        full.bulldozing_n
    );
}
