//! The thrust–slip rig finds its equilibrium where it once lost it (each case a former
//! failure): Baek's model track held level under slip sinkage, a soft pressure law (n = 2)
//! whose static sinkage lies deeper than the old step cap reached, n = 2 with Baek's slip
//! sinkage, and the CPU twin on the quick Baek grid where an undamped Newton step once threw
//! the pitch away. The software adapter runs them; the twin case runs both.

mod common;

use common::*;
use rutgrid::kernels::Kernels;
use rutgrid::sim::drawbar::DrawbarPoint;
use rutgrid::sim::Body;
use rutgrid::{Params, Simulation};

const BAEK60: &str = "baek2020_model_track_dr60.toml";

fn rig(p: &Params, kernels: Box<dyn Kernels>, slips: &[f32]) -> Vec<DrawbarPoint> {
    let mut sim = Simulation::drawbar(p.clone(), kernels, slips.to_vec(), 1).expect("rig");
    sim.record().unwrap_or_else(|e| panic!("rig run: {e}"));
    let Body::Drawbar(d) = sim.body() else {
        unreachable!()
    };
    d.points.clone()
}

/// Baek's eq. 6 as printed: z_j/z0 = 2.78·(1 − e^(−0.009·j^1.77)), j in mm.
fn eq6(j_mm: f64) -> f64 {
    2.78 * (1.0 - (-0.009 * j_mm.powf(1.77)).exp())
}

/// Held level (`rig.pitch_free = false`) at slip 0.3 the track sinks to the depth D at which
/// cells on their virgin curve with compression D/(1 + z_j/z0), j = i·x, carry the load
/// (3 % on the 3 mm grid, first order in h: measured +1.2 %), no deeper than 3.78 times the
/// static sinkage. (Before, slip sinkage taken from the compression left after the last
/// lowering overshot, unloaded the cells, and the level track ran away to 38 mm.)
#[test]
fn level_held_track_settles_at_its_slip_sinkage_depth() {
    let p = scene_with(BAEK60, &["terrain.cell_m=0.003", "rig.pitch_free=false"]);
    let r = p.rig.clone().unwrap();
    let (b, l, w) = (r.width_m as f64, r.length_m as f64, r.load_n as f64);
    let k = p.soil.kc as f64 / b + p.soil.kphi as f64;
    let n = p.soil.n as f64;
    let i = 0.3;
    let m = 4000;
    let mean: f64 = (0..m)
        .map(|q| (1.0 + eq6(i * (q as f64 + 0.5) / m as f64 * l * 1000.0)).powf(-n))
        .sum::<f64>()
        / m as f64;
    let depth = (w / (b * l * k * mean)).powf(1.0 / n);
    let pts = rig(&p, gpu_kernels(), &[0.0, i as f32]);
    let (z0, z) = (pts[0].sinkage_front_m, pts[1].sinkage_front_m);
    eprintln!("level rig: static {z0:.5} m, at i = 0.3 {z:.5} m, quadrature {depth:.5} m");
    assert!(((z - depth) / depth).abs() < 0.03, "{z} vs {depth}");
    assert!(z < 3.78 * z0, "{z} deeper than 3.78·z0 = {}", 3.78 * z0);
    assert!((pts[1].sinkage_rear_m - z).abs() < 1e-9, "held level");
}

/// n = 2 (no stiffness at the surface) with the moduli that sink the model track 0.19 m:
/// the static press reaches (p/k)^(1/n) to 1 % (the old ±3 mm cap on each of 60 steps
/// stopped it at 18 cm: "no equilibrium").
#[test]
fn soft_law_reaches_a_deep_static_equilibrium() {
    let p = scene_with(
        BAEK60,
        &[
            "terrain.cell_m=0.003",
            "soil.n=2",
            "soil.kc=5300.0",
            "soil.kphi=2.6e5",
            "soil.slip_sinkage=none",
        ],
    );
    let r = p.rig.clone().unwrap();
    let k = p.soil.kc as f64 / r.width_m as f64 + p.soil.kphi as f64;
    let z = (r.load_n as f64 / (r.width_m * r.length_m) as f64 / k).sqrt();
    let pts = rig(&p, gpu_kernels(), &[0.0]);
    eprintln!(
        "n = 2: sinkage {:.5} m, closed form {z:.5} m",
        pts[0].sinkage_rear_m
    );
    assert!(z > 0.18);
    assert!(((pts[0].sinkage_rear_m - z) / z).abs() < 0.01);
    assert!((pts[0].normal_n - r.load_n as f64).abs() < 1e-3 * r.load_n as f64);
}

/// n = 2 with Baek's slip sinkage (moduli for a 5 mm static sinkage), pitch free: the rig
/// carries its load at slip 0.3, its rear deeper than its front.
#[test]
fn soft_law_with_slip_sinkage_trims_and_carries_the_load() {
    let p = scene_with(
        BAEK60,
        &["terrain.cell_m=0.003", "soil.n=2", "soil.kphi=4.24e8"],
    );
    let w = p.rig.as_ref().unwrap().load_n as f64;
    let pts = rig(&p, gpu_kernels(), &[0.0, 0.3]);
    let (s, t) = (&pts[0], &pts[1]);
    eprintln!(
        "n = 2, Baek: static {:.5} m; at 0.3 front {:.5} rear {:.5} m, pitch {:.2}°",
        s.sinkage_rear_m, t.sinkage_front_m, t.sinkage_rear_m, t.pitch_deg
    );
    assert!((s.sinkage_rear_m - 0.005).abs() < 2e-4);
    assert!(t.sinkage_rear_m > t.sinkage_front_m + s.sinkage_rear_m);
    // Tilted, the track's normal force is its share of the load across the bottom.
    assert!(
        t.normal_n > 0.8 * w && t.normal_n <= 1.0001 * w,
        "{}",
        t.normal_n
    );
}

/// The CPU twin runs the quick Baek rig (3 mm, slips 0 and 0.5) to the end and agrees with
/// the software adapter: sinkages to 1e-3 relative, thrust to 1e-3 (summation order and
/// the solver's path differ; each balance stops within 1e-4·W).
#[test]
fn cpu_twin_finds_the_baek_equilibrium_the_adapter_finds() {
    let p = scene_with(BAEK60, &["terrain.cell_m=0.003"]);
    let cpu = rig(&p, cpu_kernels(), &[0.0, 0.5]);
    let gpu = rig(&p, gpu_kernels(), &[0.0, 0.5]);
    for (a, b) in cpu.iter().zip(&gpu) {
        eprintln!(
            "slip {}: cpu rear {:.6} thrust {:.3}; adapter rear {:.6} thrust {:.3}",
            a.slip, a.sinkage_rear_m, a.thrust_n, b.sinkage_rear_m, b.thrust_n
        );
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-9);
        assert!(rel(a.sinkage_rear_m, b.sinkage_rear_m) < 1e-3);
        assert!(rel(a.sinkage_front_m, b.sinkage_front_m) < 1e-3);
        if b.thrust_n.abs() > 1.0 {
            assert!(rel(a.thrust_n, b.thrust_n) < 1e-3);
        }
    }
}
