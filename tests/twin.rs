//! GPU kernels vs their CPU twins on identical inputs: random grids with random histories
//! under random poses and soil models, and a physical case (the four Xia tracks).
//!
//! Tolerance: 1e-5 relative, plus an absolute floor of 1e-5 of the field's (or the
//! wrench's) scale. The floor is needed because (a) per-footprint sums over thousands of
//! cells cancel (lateral force, moments), so their error is relative to the summed
//! magnitudes, not to the small result; and (b) cells exactly at the contact threshold
//! carry pressures near zero that differ by pow/exp ULPs between lavapipe and libm
//! (p and τ get a 1e-4 floor, see `compare_cells`).

mod common;

use common::*;
use glam::Vec3;
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{Cell, GridSpec, InitialSurface, F_IN_CONTACT, F_SHEARED_PREV};
use rutgrid::kernels::{Pass, Schedule, StepInputs};
use rutgrid::soil::{single_soil, LayerGpu, SoilGpu, SoilTable};
use rutgrid::{SoilGrid, Wrench};

fn random_soil(r: &mut Rng) -> SoilGpu {
    let mut s = xia_soil();
    s.pressure_model = r.pick(2);
    s.kp = 2.0e5;
    s.mm = 5.0e4;
    s.mat_thickness_m = 0.15;
    s.reload_law = r.pick(2);
    s.kcr = 2.45e3;
    s.kphir = 1.17e5;
    s.shear_model = r.pick(3);
    s.k_omega = 0.02;
    s.cpm = 0.3;
    s.cpr = 0.1;
    s.kpm = 1.2;
    s.kpr = 0.8;
    s.ssp_res_ratio = 0.5;
    s.slip_sinkage = r.pick(3);
    s.residual_on_sheared = r.pick(2);
    s
}

/// A 2 cm grid of 150–209 × 90–129 cells, its origin at (−1.7, −1.1) m.
fn random_spec(r: &mut Rng) -> GridSpec {
    GridSpec {
        nx: 150 + r.pick(60),
        ny: 90 + r.pick(40),
        cell_m: 0.02,
        x0: -1.7,
        y0: -1.1,
    }
}

fn random_cells(spec: &GridSpec, soil: &SoilGpu, r: &mut Rng) -> Vec<Cell> {
    let mut cells = vec![Cell::default(); spec.storage_len()];
    for iy in 0..spec.ny {
        for ix in 0..spec.nx {
            let z0 = r.f(-0.02, 0.02);
            let z1 = if r.pick(3) == 0 { 0.0 } else { r.f(0.0, 0.3) };
            let mut c = Cell::virgin(z0);
            c.z1 = z1;
            c.p1 = rutgrid::cpu::soil::virgin_pressure(soil, 0.55, 0.8, z1);
            c.ss = if r.pick(4) == 0 { r.f(0.0, 0.03) } else { 0.0 };
            c.zf = if r.pick(4) == 0 {
                r.f(-0.01, 0.03)
            } else {
                0.0
            };
            c.z1s = if r.pick(2) == 0 {
                r.f(0.0, z1.max(1e-3))
            } else {
                0.0
            };
            c.sx = r.f(-3.0e3, 3.0e3);
            c.sy = r.f(-3.0e3, 3.0e3);
            c.j = r.f(0.0, 0.08);
            let passes = r.pick(4);
            c.flags = passes
                | if passes > 0 && r.pick(2) == 0 {
                    F_IN_CONTACT
                } else {
                    0
                }
                | if r.pick(2) == 0 { F_SHEARED_PREV } else { 0 };
            c.surf = z0 - c.ss + c.zf - z1 * 0.9;
            // A cell out of contact is as `released` left it (the state every step keeps,
            // which lets the fused step skip storing it).
            if c.flags & F_IN_CONTACT == 0 {
                c = rutgrid::cpu::soil::released(soil, &c);
            }
            cells[spec.index(ix, iy)] = c;
        }
    }
    cells
}

fn random_footprints(spec: &GridSpec, r: &mut Rng) -> Vec<Footprint> {
    let n = 1 + r.pick(4) as usize;
    (0..n)
        .map(|_| {
            let shape = FootprintShape {
                length: r.f(0.3, 1.5),
                width: r.f(0.15, 0.6),
                r_front: if r.pick(2) == 0 { 0.0 } else { r.f(0.05, 0.3) },
                r_rear: if r.pick(2) == 0 { 0.0 } else { r.f(0.05, 0.3) },
                grouser_h: r.f(0.0, 0.05),
                side_shear: r.pick(2) == 0,
                grousers: if r.pick(2) == 0 {
                    Some((r.f(0.05, 0.2), r.f(0.01, 0.04)))
                } else {
                    None
                },
                trapezoid: if r.pick(2) == 0 {
                    Some((r.f(0.05, 0.3), r.f(0.0, 0.05)))
                } else {
                    None
                },
            };
            let w = spec.nx as f32 * spec.cell_m;
            let h = spec.ny as f32 * spec.cell_m;
            let pose = FootprintPose {
                center: Vec3::new(
                    spec.x0 + r.f(0.2, 0.8) * w,
                    spec.y0 + r.f(0.2, 0.8) * h,
                    r.f(-0.3, -0.02),
                ),
                yaw: r.f(-std::f32::consts::PI, std::f32::consts::PI),
                pitch: r.f(-0.2, 0.2),
                roll: r.f(-0.05, 0.05),
                velocity: Vec3::new(r.f(-1.0, 1.0), r.f(-0.3, 0.3), r.f(-0.1, 0.1)),
                omega: Vec3::new(r.f(-0.1, 0.1), r.f(-0.1, 0.1), r.f(-0.5, 0.5)),
                v_belt: r.f(-1.0, 1.0),
                slip: r.f(-0.5, 0.9),
                belt_phase: r.f(0.0, 3.0),
            };
            Footprint::new(&shape, &pose)
        })
        .collect()
}

fn close(a: f32, b: f32, scale: f32) -> bool {
    (a - b).abs() <= 1e-5 * b.abs() + 1e-5 * scale
}

fn compare_wrenches(case: &str, g: &[Wrench], c: &[Wrench]) {
    assert_eq!(g.len(), c.len());
    for (k, (g, c)) in g.iter().zip(c).enumerate() {
        let fscale =
            c.force.length() + c.pressure_force.abs() + c.thrust_front.abs() + c.thrust_rear.abs();
        let mscale = fscale * 3.0;
        let dscale = c.dfdv_along.abs() + c.dfdv_across.abs();
        let pairs = [
            ("Fx", g.force.x, c.force.x, fscale),
            ("Fy", g.force.y, c.force.y, fscale),
            ("Fz", g.force.z, c.force.z, fscale),
            ("Mx", g.moment.x, c.moment.x, mscale),
            ("My", g.moment.y, c.moment.y, mscale),
            ("Mz", g.moment.z, c.moment.z, mscale),
            ("normal_front", g.normal_front, c.normal_front, fscale),
            ("normal_rear", g.normal_rear, c.normal_rear, fscale),
            ("thrust_front", g.thrust_front, c.thrust_front, fscale),
            ("thrust_rear", g.thrust_rear, c.thrust_rear, fscale),
            ("area", g.area, c.area, c.area),
            ("cells", g.cells, c.cells, c.cells.max(1.0) * 1e2),
            ("pressure_along", g.pressure_along, c.pressure_along, fscale),
            ("max_sinkage", g.max_sinkage, c.max_sinkage, 1.0),
            (
                "bogged",
                g.bogged_cells,
                c.bogged_cells,
                c.cells.max(1.0) * 1e2,
            ),
            ("pressure_force", g.pressure_force, c.pressure_force, fscale),
            ("passive_along", g.passive_along, c.passive_along, fscale),
            ("rut_area", g.rut_area, c.rut_area, c.area),
            ("rut_drop", g.rut_drop, c.rut_drop, c.area * 0.1),
            ("rut_z1", g.rut_z1, c.rut_z1, c.area * 0.3),
            ("displaced", g.displaced, c.displaced, c.area * 0.3),
            (
                "ring_area",
                g.ring_area,
                c.ring_area,
                c.ring_area.max(c.area),
            ),
            // Each cell's term mixes its elastic stiffness with the envelope's slope, which
            // is negative past a hump's peak: a sum that cancels is held to the scale of
            // both sums together.
            ("dfdv_along", g.dfdv_along, c.dfdv_along, dscale),
            ("dfdv_across", g.dfdv_across, c.dfdv_across, dscale),
        ];
        for (name, a, b, scale) in pairs {
            assert!(
                close(a, b, scale),
                "{case}: footprint {k} {name}: gpu {a} vs cpu {b} (scale {scale})"
            );
        }
    }
}

fn compare_cells(case: &str, spec: &GridSpec, g: &[Cell], c: &[Cell], input: &[Cell]) {
    let scale = |f: fn(&Cell) -> f32| c.iter().map(|x| f(x).abs()).fold(0.0f32, f32::max);
    type Field = (&'static str, fn(&Cell) -> f32);
    let fields: [Field; 11] = [
        ("z0", |x| x.z0),
        ("surf", |x| x.surf),
        ("z1", |x| x.z1),
        ("p1", |x| x.p1),
        ("sx", |x| x.sx),
        ("sy", |x| x.sy),
        ("j", |x| x.j),
        ("ss", |x| x.ss),
        ("p", |x| x.p),
        ("z1s", |x| x.z1s),
        ("zf", |x| x.zf),
    ];
    let p_scale = scale(|x| x.p);
    // p passes through the rutted reload law, whose slope (kcr/b + kφr)·n·(z − z_u)^(n−1)
    // is unbounded at the rebound surface for n < 1: a cell just above it turns one ulp of
    // z into a large relative change of p. Their floor is 1e-4 of the field's scale.
    let scales: Vec<f32> = fields
        .iter()
        .map(|(name, f)| scale(*f) * if *name == "p" { 10.0 } else { 1.0 })
        .collect();
    let mut hits = 0;
    for iy in 0..spec.ny {
        for ix in 0..spec.nx {
            let i = spec.index(ix, iy);
            let (a, b) = (&g[i], &c[i]);
            if b.p > 0.0 {
                hits += 1;
            }
            if a.flags != b.flags {
                // Only a cell at the contact threshold may decide differently.
                assert!(
                    a.p.max(b.p) < 1e-4 * p_scale,
                    "{case}: cell ({ix},{iy}) flags gpu {:#x} vs cpu {:#x} with p {} / {}",
                    a.flags,
                    b.flags,
                    a.p,
                    b.p
                );
                continue;
            }
            for ((name, f), &s) in fields.iter().zip(&scales) {
                assert!(
                    close(f(a), f(b), s),
                    "{case}: cell ({ix},{iy}) {name}: gpu {} vs cpu {}\n gpu   {a:?}\n cpu   {b:?}\n input {:?}",
                    f(a),
                    f(b),
                    input[i]
                );
            }
        }
    }
    assert!(hits > 0, "{case}: the case must press some cells");
}

/// Both kernel sets over two steps (evaluate + commit, then a fused step); returns the
/// CPU twin's wrenches of both steps and its cells.
fn run_both(
    case: &str,
    spec: GridSpec,
    soil: SoilGpu,
    cells: &[Cell],
    fps: &[Footprint],
    dt: f32,
) -> (Vec<Wrench>, Vec<Cell>) {
    run_both_soils(case, spec, single_soil(soil), cells, fps, dt)
}

/// [`run_both`] with a table of soils, each cell's soil by the id in its flags.
fn run_both_soils(
    case: &str,
    spec: GridSpec,
    soils: SoilTable,
    cells: &[Cell],
    fps: &[Footprint],
    dt: f32,
) -> (Vec<Wrench>, Vec<Cell>) {
    let grid = |k| {
        SoilGrid::new(spec, soils, None, &InitialSurface::Flat { height: 0.0 }, k).expect("grid")
    };
    let mut grids: Vec<SoilGrid> = vec![
        grid(gpu_kernels()),
        grid(cpu_kernels()),
        grid(gpu_kernels_device_reduce()),
    ];
    let mut w = Vec::new();
    let mut out = Vec::new();
    for g in grids.iter_mut() {
        g.upload_cells(cells).unwrap();
        w.push(g.evaluate(fps, dt).unwrap());
        g.commit().unwrap();
        // A second, moved step exercises the pass logic on committed state.
        w.push(g.step(&common::moved(fps), dt).unwrap());
        out.push(g.cells().unwrap());
    }
    compare_wrenches(&format!("{case} step 1"), &w[0], &w[2]);
    compare_wrenches(&format!("{case} step 2"), &w[1], &w[3]);
    compare_cells(case, &spec, &out[0], &out[1], cells);
    // The reduction on the device (reduce.wgsl) sums in the same order as on the host.
    compare_wrenches(&format!("{case} step 1, device reduce"), &w[4], &w[2]);
    compare_wrenches(&format!("{case} step 2, device reduce"), &w[5], &w[3]);
    let mut both = w[2].clone();
    both.extend_from_slice(&w[3]);
    (both, out.swap_remove(1))
}

#[test]
fn gpu_matches_cpu_twin_on_random_grids_and_poses() {
    let mut r = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut singles, mut multis) = (0, 0);
    for case in 0..12 {
        let spec = random_spec(&mut r);
        let soil = random_soil(&mut r);
        let cells = random_cells(&spec, &soil, &mut r);
        let fps = random_footprints(&spec, &mut r);
        let (single, multi) = dispatch_groups(spec, soil, &fps);
        singles += single;
        multis += multi;
        run_both(
            &format!("random case {case}"),
            spec,
            soil,
            &cells,
            &fps,
            r.f(1e-4, 5e-2),
        );
    }
    // The contact kernel's two pipelines (tiles one footprint reaches, tiles several reach)
    // both ran and agreed.
    assert!(
        singles > 0 && multis > 0,
        "single {singles}, multi {multis}"
    );
}

/// Several soils on one grid (random ids per cell), some layered, some with c growing with
/// depth: the table lookup, the layered curve and c(z) agree with their twins.
#[test]
fn gpu_matches_cpu_twin_with_a_soil_map_layers_and_cohesion_growing_with_depth() {
    use rutgrid::grid::SOIL_SHIFT;
    let mut r = Rng(0x5EED_50F1_0000_0031);
    for case in 0..4 {
        let spec = GridSpec {
            nx: 150 + r.pick(40),
            ny: 90 + r.pick(30),
            cell_m: 0.02,
            x0: -1.7,
            y0: -1.1,
        };
        let mut soils = single_soil(random_soil(&mut r));
        for (k, s) in soils.iter_mut().enumerate().skip(1).take(3) {
            *s = random_soil(&mut r);
            s.pressure_model = rutgrid::soil::PRESSURE_BEKKER;
            s.c_per_m = r.f(0.0, 3.0e4);
            s.n_layers = (k as u32) % 3;
            let mut top = 0.0;
            for l in 0..s.n_layers as usize {
                top += r.f(0.01, 0.08);
                s.layers[l] = LayerGpu {
                    top_m: top,
                    kc: r.f(0.5e3, 20e3),
                    kphi: r.f(2e4, 8e5),
                    n: r.f(0.4, 1.1),
                    c: r.f(1e3, 8e3),
                    tan_phi: r.f(0.0, 0.4),
                    k_m: r.f(0.01, 0.05),
                    c_per_m: r.f(0.0, 2e4),
                };
            }
        }
        let mut cells = random_cells(&spec, &soils[0], &mut r);
        for c in cells.iter_mut() {
            c.flags |= r.pick(4) << SOIL_SHIFT;
        }
        let fps = random_footprints(&spec, &mut r);
        run_both_soils(
            &format!("soil map case {case}"),
            spec,
            soils,
            &cells,
            &fps,
            r.f(1e-4, 5e-2),
        );
    }
}

/// Tiles in the contact kernel's single-footprint groups and in its multi group when
/// `fps` are evaluated on a grid of `spec` (`contact_groups` of the active tiles).
fn dispatch_groups(spec: GridSpec, soil: SoilGpu, fps: &[Footprint]) -> (u32, u32) {
    use rutgrid::grid::tiles::{contact_groups, MULTI_GROUP};
    let mut g = flat_grid(spec, soil, cpu_kernels());
    g.evaluate(fps, 1e-3).unwrap();
    let (_, ranges) = contact_groups(g.active_tiles(), fps.len() as u32);
    let single = ranges[..MULTI_GROUP].iter().map(|r| r.1).sum();
    (single, ranges[MULTI_GROUP].1)
}

/// Bulldozing (passive pressure on leading faces) and soil flow (deposit on the bands,
/// repose relaxation) on random grids, poses and soils: the new kernels and reduction slots
/// agree with their twins like the others.
#[test]
fn gpu_matches_cpu_twin_with_bulldozing_and_soil_flow() {
    let mut r = Rng(0x2545_F491_4F6C_DD1D);
    let (mut passive, mut moved) = (0, 0);
    for case in 0..8 {
        let spec = random_spec(&mut r);
        let mut soil = random_soil(&mut r);
        soil.bulldozing = rutgrid::soil::BULLDOZING_PASSIVE;
        soil.passive_c = r.f(0.0, 3.0e4);
        soil.passive_g = r.f(1.0e4, 6.0e4);
        soil.passive_cr = r.f(0.0, 3.0e4);
        soil.passive_gr = r.f(1.0e4, 6.0e4);
        soil.flow_fraction = if case % 4 == 3 { 0.0 } else { r.f(0.1, 0.6) };
        soil.tan_repose = r.f(0.3, 1.0);
        soil.flow_band_m = r.f(0.02, 0.1);
        soil.flow_iterations = 1 + r.pick(4);
        let cells = random_cells(&spec, &soil, &mut r);
        let fps = random_footprints(&spec, &mut r);
        let (w, out) = run_both(
            &format!("bulldozing/flow case {case}"),
            spec,
            soil,
            &cells,
            &fps,
            r.f(1e-4, 5e-2),
        );
        passive += w.iter().filter(|w| w.passive_along != 0.0).count();
        if soil.flow_fraction > 0.0 {
            moved += out.iter().zip(&cells).filter(|(o, i)| o.zf != i.zf).count();
        }
    }
    assert!(passive > 0, "no case pressed a leading face");
    assert!(moved > 100, "soil flow moved only {moved} cells");
}

/// The 4.5 × 2.4 m grid centred on the origin that holds the four Xia tracks
/// (`xia_tracks`), at `cell_m`.
fn xia_tracks_grid(cell_m: f32) -> GridSpec {
    GridSpec {
        nx: (4.5 / cell_m).round() as u32,
        ny: (2.4 / cell_m).round() as u32,
        cell_m,
        x0: -2.25,
        y0: -1.2,
    }
}

#[test]
fn gpu_matches_cpu_twin_on_xia_tracks() {
    let spec = xia_tracks_grid(0.01);
    let soil = xia_soil();
    let fps = xia_tracks(0.0, -0.28, 0.02);
    let cells = spec.build_cells(&rutgrid::grid::InitialSurface::Flat { height: 0.0 });
    run_both("xia four tracks", spec, soil, &cells, &fps, 1e-3);
}

/// Footprints stacked on one spot (as the terrain API's bodies stand before their first
/// state): every tile is shared, so the contact kernel's only groups are the multi group's,
/// the first dispatch each fresh device sees (lavapipe crashed there, src/gpu/mod.rs). The
/// GPU agrees with the twin, and the stack carries what one footprint alone carries: a cell
/// belongs to one footprint (the lowest there, the first on a tie), so the others get nothing.
#[test]
fn footprints_stacked_on_one_spot_match_the_twin_and_one_footprint() {
    let spec = xia_tracks_grid(0.02);
    let soil = xia_soil();
    let cells = spec.build_cells(&rutgrid::grid::InitialSurface::Flat { height: 0.0 });
    let one = vec![xia_tracks(-0.905, -0.1, 0.02)[0]];
    let (alone, _) = run_both("one footprint", spec, soil, &cells, &one, 1e-3);
    for n in [2, 4] {
        let fps = vec![one[0]; n];
        assert_eq!(dispatch_groups(spec, soil, &fps).0, 0, "no single group");
        let (w, _) = run_both(&format!("{n} stacked"), spec, soil, &cells, &fps, 1e-3);
        // Both steps: the evaluation, then the fused step, moved.
        for (step, (a, stack)) in alone.iter().zip(w.chunks(n)).enumerate() {
            let fz = stack[0].force[2];
            assert!(
                (fz - a.force[2]).abs() <= 1e-5 * a.force[2].abs() && a.force[2] > 1e3,
                "{n} stacked, step {step}: {fz} N against {} N alone",
                a.force[2]
            );
            for (k, other) in stack.iter().enumerate().skip(1) {
                assert_eq!(other.cells, 0.0, "{n} stacked, step {step}, footprint {k}");
            }
        }
    }
}

/// The fused step (contact commits as it evaluates) leaves exactly the state and wrenches
/// of a separate evaluate + commit, on the GPU and on the CPU twin.
#[test]
fn fused_step_equals_evaluate_then_commit() {
    let mut r = Rng(0xD1B5_4A32_D192_ED03);
    for case in 0..4 {
        let spec = GridSpec {
            nx: 160,
            ny: 100,
            cell_m: 0.02,
            x0: -1.6,
            y0: -1.0,
        };
        let soil = random_soil(&mut r);
        let cells = random_cells(&spec, &soil, &mut r);
        let fps = random_footprints(&spec, &mut r);
        for (name, make) in [
            ("gpu", gpu_kernels as fn() -> Box<dyn rutgrid::Kernels>),
            ("cpu", cpu_kernels),
        ] {
            let mut out = Vec::new();
            for fused in [false, true] {
                let mut g = flat_grid(spec, soil, make());
                g.upload_cells(&cells).unwrap();
                let dt = 0.01;
                let mut w = Vec::new();
                for step in 0..3 {
                    let moved: Vec<Footprint> = fps
                        .iter()
                        .map(|f| Footprint {
                            cx: f.cx + 0.04 * step as f32,
                            ..*f
                        })
                        .collect();
                    if fused {
                        w.push(g.step(&moved, dt).unwrap());
                    } else {
                        w.push(g.evaluate(&moved, dt).unwrap());
                        g.commit().unwrap();
                    }
                }
                out.push((w, g.cells().unwrap()));
            }
            assert_eq!(out[0].0, out[1].0, "{name} case {case}: wrenches");
            assert!(
                out[0].1 == out[1].1,
                "{name} case {case}: cells differ between fused and separate steps"
            );
        }
    }
}

/// A dispatch of more than 4096 tiles (65 536 row partials): the reduction's loops stay
/// under the software adapter's 65 535-trip cap, so every row counts (one invocation summing
/// all rows once lost the last ones there). A 3 × 1.6 m plate at 2 mm, 4 700 tiles.
#[test]
fn gpu_matches_cpu_twin_over_many_tiles() {
    use glam::Vec3;
    use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
    let spec = rutgrid::grid::GridSpec {
        nx: 1600,
        ny: 900,
        cell_m: 0.002,
        x0: -1.6,
        y0: -0.9,
    };
    let fp = Footprint::new(
        &FootprintShape::plate(3.0, 1.6),
        &FootprintPose {
            center: Vec3::new(0.0, 0.0, -0.05),
            ..Default::default()
        },
    );
    let mut out = Vec::new();
    for k in [gpu_kernels(), cpu_kernels(), gpu_kernels_device_reduce()] {
        let mut g = flat_grid(spec, xia_soil(), k);
        let w = g.evaluate(&[fp], 0.0).unwrap();
        assert!(
            g.active_tiles().len() > 4096,
            "{} tiles",
            g.active_tiles().len()
        );
        out.push(w[0]);
    }
    let (gw, cw) = (out[0], out[1]);
    assert_eq!(gw.cells, cw.cells);
    // The device reduction (two passes, no loop over 65 535 trips) sums every row too.
    assert_eq!(out[2].cells, cw.cells);
    assert!((out[2].force.z - cw.force.z).abs() <= 1e-5 * cw.force.z);
    assert!(
        (gw.force.z - cw.force.z).abs() <= 1e-5 * cw.force.z,
        "{gw:?} vs {cw:?}"
    );
    // Every cell under the plate is in contact: 1500 × 800, plus the partly covered edge.
    assert!(
        (1500.0 * 800.0..=1502.0 * 802.0).contains(&cw.cells),
        "{}",
        cw.cells
    );
}

/// The invariant the fused step's skipped stores rest on (`release_changes`): after a run
/// through the commit kernel, which stores every cell it visits, every cell out of contact
/// is exactly what releasing it gives, so not storing it changes nothing. The four Xia
/// tracks at 2 cm drive 0.3 m, so cells enter and leave contact; without soil flow.
#[test]
fn cells_out_of_contact_are_as_released_left_them() {
    let spec = xia_tracks_grid(0.02);
    let soil = xia_soil();
    assert_eq!(soil.flow_fraction, 0.0);
    for (name, make) in [
        ("gpu", gpu_kernels as fn() -> Box<dyn rutgrid::Kernels>),
        ("cpu", cpu_kernels),
    ] {
        let mut g = flat_grid(spec, soil, make());
        for step in 0..30 {
            let fps = xia_tracks(-0.3 + 0.01 * step as f32, -0.05, 0.0);
            g.evaluate(&fps, 0.01).unwrap();
            g.commit().unwrap();
        }
        let cells = g.cells().unwrap();
        let (mut out, mut pressed) = (0, 0);
        for (i, c) in cells.iter().enumerate() {
            if c.flags & F_IN_CONTACT != 0 {
                continue;
            }
            out += 1;
            pressed += (c.z1 > 0.0) as usize;
            let r = rutgrid::cpu::soil::released(&soil, c);
            assert!(
                bytemuck::bytes_of(&r) == bytemuck::bytes_of(c),
                "{name}: cell {i} out of contact changes when released again: {c:?} -> {r:?}"
            );
        }
        assert!(
            pressed > 500,
            "{name}: only {pressed} of {out} cells out of contact were pressed"
        );
    }
}

/// Kernels that log every pass list they are asked to run, so a test can see what ran.
struct Logged {
    inner: Box<dyn rutgrid::Kernels>,
    log: std::sync::Arc<std::sync::Mutex<Vec<Vec<Pass>>>>,
}

impl rutgrid::Kernels for Logged {
    fn reserve_slots(&mut self, slots: usize) -> Result<(), rutgrid::Error> {
        self.inner.reserve_slots(slots)
    }
    fn write_tiles(&mut self, slots: &[u32], cells: &[Cell]) -> Result<(), rutgrid::Error> {
        self.inner.write_tiles(slots, cells)
    }
    fn read_slots(&mut self, n: usize) -> Result<Vec<Cell>, rutgrid::Error> {
        self.inner.read_slots(n)
    }
    fn read_tiles(&mut self, slots: &[u32]) -> Result<Vec<Cell>, rutgrid::Error> {
        self.inner.read_tiles(slots)
    }
    fn max_slots(&self) -> usize {
        self.inner.max_slots()
    }
    fn run(&mut self, passes: &[Pass], i: &StepInputs) -> Result<Vec<f32>, rutgrid::Error> {
        self.log.lock().unwrap().push(passes.to_vec());
        self.inner.run(passes, i)
    }
    fn render(
        &mut self,
        p: &rutgrid::render::RenderParams,
        table: &[u32],
        lut: &[u32],
        soils: &SoilTable,
    ) -> Result<rutgrid::render::RenderedMap, rutgrid::Error> {
        self.inner.render(p, table, lut, soils)
    }
    fn describe(&self) -> rutgrid::BackendInfo {
        self.inner.describe()
    }
}

/// Every pass has exactly one CPU twin in `KERNELS`, and the schedule follows the scene's
/// switches: no flow list without soil flow, the deposit alone with no sweep, else the
/// first sweep carrying it, each sweep after its own copy.
#[test]
fn every_pass_has_one_twin_and_the_schedule_follows_the_switches() {
    let registered: Vec<Pass> = rutgrid::cpu::KERNELS.iter().map(|(p, _)| *p).collect();
    assert_eq!(registered, Pass::ALL.to_vec());
    use Pass::*;
    let s = Schedule::new(false, 3);
    assert_eq!(s.evaluate, vec![Contact, Reduce]);
    assert_eq!(s.commit, vec![Commit]);
    assert_eq!(s.step, vec![Contact, Reduce, Commit]);
    assert!(s.flow.is_empty());
    assert_eq!(Schedule::new(true, 0).flow, vec![Deposit]);
    assert_eq!(
        Schedule::new(true, 2).flow,
        vec![Copy, RelaxDeposit, Copy, Relax]
    );
    assert_eq!(Schedule::sweeps(2, false), vec![Copy, Relax, Copy, Relax]);
}

/// One schedule for both backends: on random grids with soil flow, the GPU kernels and the
/// CPU twins are handed the same pass lists (logged) for an evaluation, its commit, a fused
/// step and the final relaxation, and every cell agrees after each.
#[test]
fn one_schedule_runs_alike_on_both_backends() {
    let mut r = Rng(0xD1B5_4A32_D192_ED03);
    let mut moved = 0;
    for case in 0..6 {
        let spec = random_spec(&mut r);
        let mut soil = random_soil(&mut r);
        soil.flow_fraction = r.f(0.1, 0.6);
        soil.tan_repose = r.f(0.3, 1.0);
        soil.flow_band_m = r.f(0.02, 0.1);
        soil.flow_iterations = r.pick(4);
        let cells = random_cells(&spec, &soil, &mut r);
        let fps = random_footprints(&spec, &mut r);
        let dt = r.f(1e-4, 5e-2);
        let moved_fps = common::moved(&fps);
        let logs: Vec<_> = (0..2)
            .map(|_| std::sync::Arc::new(std::sync::Mutex::new(Vec::new())))
            .collect();
        let mut grids: Vec<SoilGrid> = [gpu_kernels(), cpu_kernels()]
            .into_iter()
            .zip(&logs)
            .map(|(inner, log)| {
                let k = Box::new(Logged {
                    inner,
                    log: log.clone(),
                });
                let flat = InitialSurface::Flat { height: 0.0 };
                SoilGrid::new(spec, single_soil(soil), None, &flat, k).expect("grid")
            })
            .collect();
        let case = format!("schedule case {case}");
        // Each call's wrenches (an evaluation's, a step's), then every cell after it (an
        // evaluation changes none).
        type Call = fn(&mut SoilGrid, &[Footprint], &[Footprint], f32) -> Vec<Wrench>;
        let calls: [(&str, Call); 4] = [
            ("evaluate", |g, f, _, dt| g.evaluate(f, dt).unwrap()),
            ("commit", |g, _, _, _| {
                g.commit().unwrap();
                Vec::new()
            }),
            ("step", |g, _, m, dt| g.step(m, dt).unwrap()),
            ("relax_all", |g, _, _, _| {
                g.relax_all(8).unwrap();
                Vec::new()
            }),
        ];
        for g in grids.iter_mut() {
            g.upload_cells(&cells).unwrap();
        }
        for (name, call) in calls {
            let (mut w, mut out) = (Vec::new(), Vec::new());
            for g in grids.iter_mut() {
                w.push(call(g, &fps, &moved_fps, dt));
                out.push(g.cells().unwrap());
            }
            compare_wrenches(&format!("{case} {name}"), &w[0], &w[1]);
            if name == "evaluate" {
                assert!(
                    out[0] == cells && out[1] == cells,
                    "{case}: evaluate changed cells"
                );
                continue;
            }
            compare_cells(
                &format!("{case} after {name}"),
                &spec,
                &out[0],
                &out[1],
                &cells,
            );
            if name == "relax_all" {
                moved += out[1]
                    .iter()
                    .zip(&cells)
                    .filter(|(o, i)| o.zf != i.zf)
                    .count();
            }
        }
        let (gpu_log, cpu_log) = (logs[0].lock().unwrap(), logs[1].lock().unwrap());
        assert_eq!(*gpu_log, *cpu_log, "{case}: the backends ran other lists");
        let s = grids[0].schedule();
        assert!(gpu_log.contains(&s.step) && gpu_log.contains(&s.evaluate));
        assert!(gpu_log.contains(&s.flow), "{case}: no flow list ran");
    }
    assert!(moved > 100, "soil flow moved only {moved} cells");
}

/// Four footprints over one spot at random yaws: tiles that three or four of them reach.
fn crowded_footprints(spec: &GridSpec, r: &mut Rng) -> Vec<Footprint> {
    let w = spec.nx as f32 * spec.cell_m;
    let h = spec.ny as f32 * spec.cell_m;
    let (cx, cy) = (spec.x0 + 0.5 * w, spec.y0 + 0.5 * h);
    (0..4)
        .map(|_| {
            let shape = FootprintShape {
                length: r.f(0.3, 0.8),
                width: r.f(0.1, 0.3),
                r_front: r.f(0.05, 0.2),
                r_rear: r.f(0.05, 0.2),
                grouser_h: 0.0,
                side_shear: false,
                grousers: None,
                trapezoid: None,
            };
            let pose = FootprintPose {
                center: Vec3::new(cx + r.f(-0.1, 0.1), cy + r.f(-0.1, 0.1), r.f(-0.2, -0.02)),
                yaw: r.f(-std::f32::consts::PI, std::f32::consts::PI),
                velocity: Vec3::new(r.f(-1.0, 1.0), r.f(-0.3, 0.3), 0.0),
                v_belt: r.f(-1.0, 1.0),
                slip: r.f(-0.5, 0.9),
                ..Default::default()
            };
            Footprint::new(&shape, &pose)
        })
        .collect()
}

/// The sweep's deposit from the tile's two lowest footprints (`deposit_two`, the others by
/// bits) is `deposit_share`'s, bit for bit: the same first band footprint in mask order at
/// every point, for every mask of four crowded footprints. Exact: both pick one footprint's
/// `deposit_m`. Then the GPU's sweeps agree with the twin's where three and four footprints
/// share tiles (the further footprints' path).
#[test]
fn the_sweeps_deposit_picks_the_first_band_footprint_of_the_tiles_mask() {
    use rutgrid::cpu::flow::{deposit_share, deposit_two, tile_fps};
    let mut r = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut by_others, mut hits) = (0, 0);
    for case in 0..6 {
        let spec = random_spec(&mut r);
        let mut soil = random_soil(&mut r);
        soil.flow_band_m = r.f(0.05, 0.3);
        let mut fps = crowded_footprints(&spec, &mut r);
        for (k, fp) in fps.iter_mut().enumerate() {
            fp.deposit_m = 1e-3 * (k + 1) as f32;
        }
        let p = rutgrid::grid::DispatchParams {
            nx: spec.nx,
            ny: spec.ny,
            ntx: spec.ntx(),
            n_tiles: 1,
            cell_m: spec.cell_m,
            dt_s: 0.01,
            step: 0,
            n_fp: fps.len() as u32,
            x0: spec.x0,
            y0: spec.y0,
            fused: 0,
            pad1: 0,
        };
        for mask in 0u32..16 {
            let band = tile_fps(&p, &fps, mask);
            let others = band.others;
            for _ in 0..400 {
                let (x, y) = (fps[0].cx + r.f(-0.8, 0.8), fps[0].cy + r.f(-0.8, 0.8));
                let want = deposit_share(&p, &soil, &fps, x, y, mask);
                let got = deposit_two(&p, &soil, &fps, x, y, &band);
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "case {case} mask {mask:#b} at ({x}, {y})"
                );
                hits += (want != 0.0) as usize;
                let k = (want * 1e3).round() as u32;
                by_others += (k > 0 && others & (1 << (k - 1)) != 0) as usize;
            }
        }
        soil.flow_fraction = r.f(0.1, 0.6);
        soil.tan_repose = r.f(0.3, 1.0);
        soil.flow_iterations = 1 + r.pick(3);
        let cells = random_cells(&spec, &soil, &mut r);
        run_both(
            &format!("crowded flow case {case}"),
            spec,
            soil,
            &cells,
            &fps,
            r.f(1e-4, 5e-2),
        );
    }
    assert!(hits > 1000, "only {hits} points in a band");
    assert!(
        by_others > 100,
        "the further footprints decided only {by_others} points"
    );
}
