//! The terrain as a contact partner (src/terrain.rs): built from a scene with no body
//! table, bodies added by shape under handles, their states set, evaluated, stepped. The
//! static press of a plate against Bekker's closed form; the soil's history between steps;
//! refusals; and rutgrid's own bodies driving theirs through it.

mod common;

use common::*;
use glam::Vec3;
use rutgrid::footprint::{FootprintPose, FootprintShape};
use rutgrid::terrain::{BodyId, Terrain};
use rutgrid::{Params, Simulation};

fn terrain_scene() -> Params {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/terrain_only.toml");
    Params::load(&path, &[]).expect("a terrain alone loads")
}

/// A plate of 0.40 × 0.20 m centred on the origin, its bottom `z` below the surface: its
/// edges on cell edges (1 cm cells from x = −1 m, y = −0.5 m), so it covers whole cells.
fn plate_at(z: f32) -> FootprintPose {
    FootprintPose {
        center: Vec3::new(0.0, 0.0, -z),
        ..Default::default()
    }
}

/// Bekker's p = (kc/b + kφ)·z^n on the terrain's soil, times the plate's area [N].
fn bekker_force(z: f64) -> f64 {
    let (b, a) = (0.20, 0.40 * 0.20);
    (810.0 / b + 3.88e4) * z.powf(0.48) * a
}

/// Pressed statically (dt = 0) into virgin soil, the plate carries Bekker's force at its
/// depth; the tolerance is f32 summation over its 800 cells (it covers them whole).
#[test]
fn a_plate_pressed_into_the_terrain_carries_bekkers_force() {
    for kernels in [gpu_kernels(), cpu_kernels()] {
        let mut t = Terrain::new(&terrain_scene(), kernels).unwrap();
        let id = t.add_body(FootprintShape::plate(0.40, 0.20)).unwrap();
        for z in [0.01f32, 0.03, 0.08] {
            t.set_state(id, plate_at(z)).unwrap();
            let w = t.evaluate(0.0).unwrap();
            let want = bekker_force(z as f64);
            let got = w[0].force.z as f64;
            assert!(
                (got - want).abs() < 1e-5 * want,
                "z {z}: {got} N vs Bekker {want} N"
            );
        }
    }
}

/// Bodies evaluated and stepped before any state is set stand stacked at the origin
/// (every tile shared: the contact kernel's multi group alone, which crashed lavapipe the
/// first time it ran, src/gpu/mod.rs). Two plates pressed to one depth on one spot carry
/// one plate's Bekker force, all of it on the first: a cell belongs to one body (the
/// lowest there, the first on a tie).
#[test]
fn bodies_stacked_on_one_spot_evaluate_before_their_first_state() {
    for kernels in [gpu_kernels(), cpu_kernels()] {
        let mut t = Terrain::new(&terrain_scene(), kernels).unwrap();
        let ids: Vec<BodyId> = (0..2)
            .map(|_| t.add_body(FootprintShape::plate(0.40, 0.20)).unwrap())
            .collect();
        for w in [t.evaluate(0.0).unwrap(), t.step(0.01).unwrap()] {
            assert!(w.iter().all(|w| w.force.z == 0.0), "{w:?}");
        }
        for &id in &ids {
            t.set_state(id, plate_at(0.03)).unwrap();
        }
        let w = t.evaluate(0.0).unwrap();
        let want = bekker_force(0.03);
        assert!(
            (w[0].force.z as f64 - want).abs() < 1e-5 * want && w[1].force.z == 0.0,
            "{} N and {} N; one plate {want} N",
            w[0].force.z,
            w[1].force.z
        );
    }
}

/// An evaluation leaves the soil as it was; a step presses it: afterwards the plate at
/// half the depth is on the rebound, carrying less than virgin soil there would.
#[test]
fn a_step_writes_the_soil_history_and_an_evaluation_does_not() {
    let mut t = Terrain::new(&terrain_scene(), gpu_kernels()).unwrap();
    let id = t.add_body(FootprintShape::plate(0.40, 0.20)).unwrap();
    t.set_state(id, plate_at(0.06)).unwrap();
    t.evaluate(0.0).unwrap();
    t.set_state(id, plate_at(0.03)).unwrap();
    let fresh = t.evaluate(0.0).unwrap()[0].force.z as f64;
    assert!((fresh - bekker_force(0.03)).abs() < 1e-5 * fresh);
    t.set_state(id, plate_at(0.06)).unwrap();
    let pressed = t.step(0.0).unwrap()[0].force.z as f64;
    assert!((pressed - bekker_force(0.06)).abs() < 1e-5 * pressed);
    t.set_state(id, plate_at(0.03)).unwrap();
    let reloaded = t.evaluate(0.0).unwrap()[0].force.z as f64;
    assert!(
        reloaded < 0.9 * fresh,
        "on the rebound {reloaded} N, virgin {fresh} N"
    );
}

/// A scene with a body still needs its clock and window: without `[sim]` (or `[report]`)
/// it is refused in one line naming the table.
#[test]
fn a_scene_with_a_body_needs_sim_and_report() {
    let dir = std::env::temp_dir().join(format!("rutgrid-terrain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plate = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/xia2023_plate.toml"),
    )
    .unwrap();
    for table in ["sim", "report"] {
        let start = plate.find(&format!("[{table}]")).unwrap();
        let end = plate[start + 1..]
            .find("\n[")
            .map_or(plate.len(), |e| start + 1 + e);
        let path = dir.join(format!("no_{table}.toml"));
        std::fs::write(&path, format!("{}{}", &plate[..start], &plate[end..])).unwrap();
        let e = Params::load(&path, &[]).unwrap_err().to_string();
        assert!(
            e.ends_with(&format!(
                "{table}: missing; a scene with a [vehicle], [plate] or [rig] needs a [{table}] table"
            )),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Bodies beyond the reduction's footprints, and a handle never given, are refused in one
/// line.
#[test]
fn too_many_bodies_and_unknown_handles_are_refused() {
    let mut t = Terrain::new(&terrain_scene(), cpu_kernels()).unwrap();
    for _ in 0..rutgrid::MAX_FP {
        t.add_body(FootprintShape::plate(0.1, 0.1)).unwrap();
    }
    let e = t
        .add_body(FootprintShape::plate(0.1, 0.1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 8"), "{e}");
    let e = t
        .set_state(BodyId(99), plate_at(0.0))
        .unwrap_err()
        .to_string();
    assert_eq!(e, "body 99 of 8: no such body");
    // Every call that takes an id refuses the same way; a body without a belt has no rows.
    let e = t.belt_rows(BodyId(8)).unwrap_err().to_string();
    assert_eq!(e, "body 8 of 8: no such body");
    let e = t.set_belt(BodyId(8), &[]).unwrap_err().to_string();
    assert_eq!(e, "body 8 of 8: no such body");
    assert_eq!(
        t.body_id(-1).unwrap_err().to_string(),
        "body -1 of 8: no such body"
    );
    assert_eq!(t.body_id(7).unwrap(), BodyId(7));
    assert_eq!(t.belt_rows(BodyId(7)).unwrap(), None);
    // A profile no run can take (heights of kilometres on a 0.1 m plate; 1e30 overflowed
    // the contact's slopes into NaN forces) is refused in one line; one within it is taken.
    for h in [1e30f32, -1.0e3, 0.11] {
        let e = t.set_belt(BodyId(7), &[h, 0.0]).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!(
                "body 7: belt profile height {h} m; allowed within ±"
            )),
            "{e}"
        );
    }
    t.set_belt(BodyId(7), &[0.1, -0.1]).unwrap();
    assert_eq!(t.n_bodies(), rutgrid::MAX_FP);
}

/// What a caller passes in is checked where the terrain takes it, for every surface (the
/// C calls and Python hold no checks of their own): a shape without length or with a NaN,
/// a state with a NaN or a lower run turned past vertical, a step of negative or NaN
/// length. Each is refused in one line and leaves the terrain as it was.
#[test]
fn shapes_states_and_steps_no_run_can_take_are_refused() {
    let mut t = Terrain::new(&terrain_scene(), cpu_kernels()).unwrap();
    let plate = |l: f32, w: f32| FootprintShape::plate(l, w);
    let mut bad_shapes = vec![
        plate(0.0, 0.2),
        plate(f32::NAN, 0.2),
        plate(1e6, 0.2),
        plate(0.4, -1.0),
    ];
    for (r, g) in [(-0.1, 0.0), (0.0, 100.0), (f32::INFINITY, 0.0)] {
        let mut s = plate(0.4, 0.2);
        s.r_front = r;
        s.grouser_h = g;
        bad_shapes.push(s);
    }
    for s in bad_shapes {
        let e = t.add_body(s).unwrap_err().to_string();
        assert!(
            e.starts_with("track: length ")
                && e.ends_with(
                    "allowed length and width (0, 100] m, radii [0, 5] m, grousers [0, 1] m"
                ),
            "{e}"
        );
    }
    // A trapezoid's ends past half the length, grousers thicker than their pitch.
    let trapezoid = FootprintShape {
        trapezoid: Some((0.3, 0.01)),
        ..plate(0.4, 0.2)
    };
    let grousers = FootprintShape {
        grousers: Some((0.1, 0.2)),
        ..plate(0.4, 0.2)
    };
    for (s, refusal) in [
        (
            trapezoid,
            "track: trapezoid ends 0.3 m rising 0.01 m; allowed",
        ),
        (
            grousers,
            "track: grouser pitch 0.1 m, thickness 0.2 m; allowed",
        ),
    ] {
        let e = t.add_body(s).unwrap_err().to_string();
        assert!(e.starts_with(refusal), "{e}");
    }
    assert_eq!(t.n_bodies(), 0);
    let id = t.add_body(plate(0.4, 0.2)).unwrap();
    let bad_states = [
        (
            FootprintPose {
                center: Vec3::new(f32::NAN, 0.0, 0.0),
                ..plate_at(0.01)
            },
            "body 0: a state value is NaN; allowed finite values",
        ),
        (
            FootprintPose {
                yaw: f32::INFINITY,
                ..plate_at(0.01)
            },
            "body 0: a state value is inf; allowed finite values",
        ),
        (
            FootprintPose {
                pitch: 1.6,
                ..plate_at(0.01)
            },
            "body 0: pitch = 1.6 rad; allowed (−π/2, π/2)",
        ),
        (
            FootprintPose {
                roll: -1.6,
                ..plate_at(0.01)
            },
            "body 0: roll = -1.6 rad; allowed (−π/2, π/2)",
        ),
    ];
    for (pose, msg) in bad_states {
        assert_eq!(t.set_state(id, pose).unwrap_err().to_string(), msg);
    }
    // The state set before a refusal stays.
    t.set_state(id, plate_at(0.02)).unwrap();
    assert!(t
        .set_state(
            id,
            FootprintPose {
                pitch: 2.0,
                ..plate_at(0.05)
            }
        )
        .is_err());
    assert_eq!(t.state(id).unwrap().0, plate_at(0.02));
    let before = t.grid_mut().cells().unwrap();
    for dt in [-1e-3f32, f32::NAN, 1.5] {
        for e in [t.evaluate(dt).unwrap_err(), t.step(dt).unwrap_err()] {
            assert_eq!(
                e.to_string(),
                format!("dt_s = {}; allowed [0, 1] s", dt as f64)
            );
        }
    }
    // The refused steps pressed nothing; a good one presses.
    assert!(t.grid_mut().cells().unwrap() == before);
    let w = t.step(1e-3).unwrap();
    assert!(w[0].force.z > 0.0);
    assert!(t.grid_mut().cells().unwrap() != before);
}

/// rutgrid's own bodies are clients of the terrain: a vehicle's tracks, the plate and the
/// rig are its bodies, one each.
#[test]
fn the_vehicle_plate_and_rig_drive_their_bodies_through_the_terrain() {
    let xia = scene_with("xia2023_four_track.toml", &["terrain.cell_m=0.04"]);
    let sim = Simulation::vehicle(xia, cpu_kernels()).unwrap();
    assert_eq!(sim.terrain().n_bodies(), 4);
    let plate = scene_with("xia2023_plate.toml", &[]);
    assert_eq!(
        Simulation::plate(plate, cpu_kernels())
            .unwrap()
            .terrain()
            .n_bodies(),
        1
    );
    let rig = scene_with("lete_sand_track.toml", &[]);
    let sim = Simulation::drawbar(rig, cpu_kernels(), vec![0.1], 1).unwrap();
    assert_eq!(sim.terrain().n_bodies(), 1);
}

/// Random bodies (1 to 8, random shapes, poses and motions), stacked on one spot, 1 cm
/// apart, overlapping or apart, on the Xia scene's terrain at 4 cm: three steps (a fused
/// step, an evaluation then its commit, a fused step, each a little further and deeper)
/// give the same wrenches on the GPU as on the twin (1e-5 of the largest force component,
/// f32 sums in another grouping), and none takes the process down.
#[test]
fn random_bodies_stacked_overlapping_or_apart_match_the_twin() {
    let p = common::scene_with("xia2023_four_track.toml", &["terrain.cell_m=0.04"]);
    let mut r = Rng(0x5EED_0FB0_D1E5);
    for case in 0..12 {
        let n = 1 + r.pick(8) as usize;
        let shapes: Vec<FootprintShape> = (0..n)
            .map(|_| FootprintShape {
                length: r.f(0.2, 2.0),
                width: r.f(0.1, 0.8),
                r_front: r.f(0.0, 0.2),
                r_rear: r.f(0.0, 0.2),
                grouser_h: r.f(0.0, 0.05),
                side_shear: r.pick(2) == 0,
                grousers: None,
                trapezoid: None,
            })
            .collect();
        let base = Vec3::new(r.f(-2.0, 20.0), r.f(-1.0, 1.0), 0.0);
        let spread = [0.0, 0.01, 0.3, 2.0][case % 4];
        let poses: Vec<FootprintPose> = (0..n)
            .map(|_| FootprintPose {
                center: base
                    + Vec3::new(
                        r.f(-spread, spread + 1e-9),
                        r.f(-spread, spread + 1e-9),
                        r.f(-0.15, 0.05),
                    ),
                yaw: r.f(-3.0, 3.0),
                pitch: r.f(-0.3, 0.3),
                roll: r.f(-0.2, 0.2),
                velocity: Vec3::new(r.f(-1.0, 1.0), r.f(-0.3, 0.3), r.f(-0.1, 0.1)),
                omega: Vec3::new(r.f(-0.2, 0.2), r.f(-0.2, 0.2), r.f(-0.5, 0.5)),
                v_belt: r.f(-1.0, 1.0),
                slip: r.f(-0.5, 0.5),
                ..Default::default()
            })
            .collect();
        let mut runs = Vec::new();
        for kernels in [gpu_kernels(), cpu_kernels()] {
            let mut t = Terrain::new(&p, kernels).unwrap();
            let ids: Vec<BodyId> = shapes.iter().map(|s| t.add_body(*s).unwrap()).collect();
            let mut out = Vec::new();
            for step in 0..3 {
                for (id, pose) in ids.iter().zip(&poses) {
                    let mut q = *pose;
                    q.center += Vec3::new(0.02, 0.0, -0.005) * step as f32;
                    t.set_state(*id, q).unwrap();
                }
                out.push(if step == 1 {
                    let w = t.evaluate(0.01).unwrap();
                    t.commit().unwrap();
                    w
                } else {
                    t.step(0.01).unwrap()
                });
            }
            runs.push(out);
        }
        for (step, (g, c)) in runs[0].iter().zip(&runs[1]).enumerate() {
            for (k, (g, c)) in g.iter().zip(c).enumerate() {
                let scale = c.force.abs().max_element().max(1.0);
                assert!(
                    (g.force - c.force).abs().max_element() <= 1e-5 * scale,
                    "case {case} ({n} bodies, spread {spread} m), step {step}, body {k}: GPU {:?}, twin {:?}",
                    g.force,
                    c.force
                );
            }
        }
    }
}
