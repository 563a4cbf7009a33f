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
    let k = p.soil().kc as f64 / b + p.soil().kphi as f64;
    let n = p.soil().n as f64;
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
    let k = p.soil().kc as f64 / r.width_m as f64 + p.soil().kphi as f64;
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

fn cli(args: &[&str]) -> (bool, String, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rutgrid"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

fn scene_path(name: &str) -> String {
    format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `rutgrid drawbar` on a vehicle scene (issue 38, item 3): without `[rig]` the rig is the
/// first driven track, its length, width, grousers and leading end (the idler of a
/// rear-drive track), under its share of the weight; `--track` picks another; a wrong name,
/// `--track` beside a `[rig]` and a scene with neither are refused in one line.
#[test]
fn a_vehicle_scene_builds_its_rig_from_a_track() {
    let out = std::env::temp_dir().join(format!("rutgrid-rig-veh-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let xia = scene_path("xia2023_four_track.toml");
    let (ok, so, se) = cli(&["drawbar", &xia, "--slip", "0.1:0.5:0.2", "--out", o]);
    assert!(ok, "{so}{se}");
    assert!(so.contains("rig: track front_left of the vehicle"), "{so}");
    let csv = std::fs::read_to_string(out.join("drawbar.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let p = scene_with("xia2023_four_track.toml", &[]);
    let v = p.vehicle.as_ref().unwrap();
    let t = &v.tracks[0];
    assert_eq!(s["rig"]["from_track"], "front_left");
    let load = s["rig"]["load_n"].as_f64().unwrap();
    assert!(
        (load - v.weight_n as f64 / 4.0).abs() < 0.01 * load,
        "{load}"
    );
    assert_eq!(
        s["rig"]["wheel_radius_m"].as_f64().unwrap() as f32,
        t.idler_radius_m
    );
    assert_eq!(s["rig"]["length_m"].as_f64().unwrap() as f32, t.length_m);
    let worst = s["balance_residual_max"].as_f64().unwrap();
    assert!(worst <= 1e-4 + 1e-7, "{worst}");

    let (ok, so, se) = cli(&[
        "drawbar",
        &xia,
        "--slip",
        "0.2:0.2:0.1",
        "--track",
        "rear_right",
        "--quiet",
        "--out",
        o,
    ]);
    assert!(ok, "{so}{se}");
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["rig"]["from_track"], "rear_right");
    for (args, want) in [
        (vec![xia.as_str(), "--track", "nope"], "--track nope: "),
        (
            vec![xia.as_str(), "--track", "nope"],
            "allowed front_left, front_right, rear_left, rear_right",
        ),
        (
            vec![&scene_path("lete_sand_track.toml"), "--track", "left"],
            "has a [rig]",
        ),
        (
            vec![&scene_path("xia2023_plate.toml")],
            "rig: missing; `rutgrid drawbar` needs a [rig] table, or a [vehicle]",
        ),
    ] {
        let mut a = vec!["drawbar"];
        a.extend(&args);
        a.extend(["--slip", "0.1:0.1:0.1", "--out", o]);
        let (ok, _, se) = cli(&a);
        // One line: the scene's warnings (here the Lete rig's flat ends) are not said for a
        // scene the command refuses.
        let lines: Vec<&str> = se.lines().collect();
        assert!(
            !ok && lines.len() == 1 && lines[0].contains(want),
            "{args:?}: {se}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The two cases where the rig once stopped "no equilibrium" (issue 38): rounded ends
/// (0.2 m) on the Xia clay at slip 0.5, where the grid's force has kinks as the end's cells
/// enter and reload meets virgin loading; and a 6 m track on Lete sand at 0.3 mm of sinkage,
/// where a Newton step from the first try overshot above the surface. Both now stand in
/// equilibrium at every step within the strict 1e-4 of the load, and their thrust is the
/// closed form's within 4 % (the idler arc and the discrete grid: +0.1 … +3.6 % measured).
#[test]
fn the_rig_finds_equilibrium_on_rounded_ends_and_long_tracks() {
    let cases: [(&str, &[&str]); 2] = [
        (
            "xia2023_four_track.toml",
            &["rig={length_m=1.41,width_m=0.55,load_n=17167.0,wheel_radius_m=0.2,grouser_h_m=0.03}"],
        ),
        (
            "lete_sand_track.toml",
            &["rig.length_m=6.0", "terrain.size_m=[30.0, 4.0]"],
        ),
    ];
    for (name, sets) in cases {
        let p = scene_with(name, sets);
        let slips = [0.1f32, 0.3, 0.5];
        let mut sim = Simulation::drawbar(p.clone(), gpu_kernels(), slips.to_vec(), 1).unwrap();
        sim.record().unwrap_or_else(|e| panic!("{name}: {e}"));
        let Body::Drawbar(d) = sim.body() else {
            unreachable!()
        };
        assert!(
            d.worst_residual() <= 1e-4 + 1e-7,
            "{name}: {}",
            d.worst_residual()
        );
        let rig = p.rig.as_ref().unwrap();
        for pt in &d.points {
            let cf =
                rutgrid::sim::rig_closed_form::closed_form_thrust(rig, p.soil(), pt.slip, false);
            let e = pt.thrust_n / cf - 1.0;
            eprintln!(
                "{name}: slip {} thrust {:.1} N, closed form {cf:.1} N ({:+.2} %)",
                pt.slip,
                pt.thrust_n,
                100.0 * e
            );
            assert!(e.abs() < 0.04, "{name} at {}: {e}", pt.slip);
        }
    }
}
