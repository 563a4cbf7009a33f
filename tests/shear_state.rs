//! The cell's shear state (docs/physics.md, "Shear as a state") on the CPU twin, one cell
//! under a plate, against closed forms: monotonic loading gives each law's τ(j), a reversal
//! runs down the elastic branch k_e = τmax/elastic_m, a held plate's energy decays.
//! The kernels' agreement with the twin is tests/twin.rs's.

mod common;

use common::*;
use glam::Vec3;
use rutgrid::cpu::soil::{committed, eval_cell, shear_envelope, shear_scale, Eval};
use rutgrid::footprint::{Footprint, FootprintPose, FootprintShape};
use rutgrid::grid::{Cell, F_IN_CONTACT};
use rutgrid::soil::{SoilGpu, SHEAR_JH, SHEAR_SSP, SHEAR_WONG};

const H: f32 = 0.02;
const P: f32 = 20_000.0;

/// The plate's sinkage that gives pressure P on virgin soil.
fn zc(s: &SoilGpu) -> f32 {
    (P / (s.kc / 0.5 + s.kphi)).powf(1.0 / s.n)
}

fn plate(s: &SoilGpu, vx: f32) -> Footprint {
    Footprint::new(
        &FootprintShape::plate(1.0, 0.5),
        &FootprintPose {
            center: Vec3::new(0.0, 0.0, -zc(s)),
            velocity: Vec3::new(vx, 0.0, 0.0),
            ..Default::default()
        },
    )
}

/// A virgin cell at the plate's centre, pressed to the plate's sinkage once (so its pass
/// is under way and its history holds p = P).
fn pressed(s: &SoilGpu) -> Cell {
    let c = Cell::virgin(0.0);
    let e = eval_cell(s, &plate(s, 0.0), &[], &c, 0.5 * H, 0.5 * H, H, 1e-3);
    assert!(e.hit);
    committed(s, &c, &e)
}

fn step(s: &SoilGpu, c: &Cell, vx: f32, dt: f32) -> (Cell, Eval) {
    let e = eval_cell(s, &plate(s, vx), &[], c, 0.5 * H, 0.5 * H, H, dt);
    assert!(e.hit && e.engaged);
    (committed(s, c, &e), e)
}

fn soils() -> Vec<(&'static str, SoilGpu)> {
    let xia = xia_soil();
    let mut jh = xia;
    jh.shear_model = SHEAR_JH;
    jh.k_jh = 0.025;
    jh.elastic_m = 0.0025;
    let mut ssp = xia;
    ssp.shear_model = SHEAR_SSP;
    ssp.k_omega = 0.02;
    ssp.cpm = 0.5;
    ssp.cpr = 1.0;
    ssp.kpm = 4.0;
    ssp.kpr = 1.0;
    ssp.ssp_res_ratio = 0.5;
    ssp.elastic_m = 0.1 * rutgrid::soil::shear_state::elastic_limit_m(&ssp);
    assert_eq!(xia.shear_model, SHEAR_WONG);
    vec![("wong", xia), ("jh", jh), ("ssp", ssp)]
}

/// Monotonic loading at a constant slip velocity: every step yields, j grows by v·dt, and
/// the stress on the plate is the law's τ(j) against the slip, to 1e-5 relative with an
/// absolute floor of 1e-6·τmax (the f32 round-off of j near 0, where τ ≈ 0). The residual
/// law the same on a cell sheared in an earlier pass.
#[test]
fn monotonic_loading_equals_each_law() {
    for (name, s) in soils() {
        for residual in [false, true] {
            let mut c = pressed(&s);
            if residual {
                c.flags |= rutgrid::grid::F_SHEARED_PREV;
            }
            let (v, dt) = (0.05f32, 0.004f32);
            let tmax = shear_scale(&s, P, residual);
            for n in 1..=400 {
                let (next, e) = step(&s, &c, v, dt);
                let j = n as f32 * v * dt;
                assert!((e.j - j).abs() <= 1e-5 * j, "{name}: j {} vs {j}", e.j);
                let want = shear_envelope(&s, e.j, e.p, residual).x;
                let got = -e.sf.x;
                assert!(
                    (got - want).abs() <= 1e-5 * want.abs() + 1e-6 * tmax,
                    "{name} residual {residual} step {n}: τ {got} vs law {want}"
                );
                assert!(e.sf.y.abs() < 1e-6 * tmax && e.sf.z.abs() < 1e-6 * tmax);
                c = next;
            }
        }
    }
}

/// A reversal: loaded forward to j0 = 2 cm, the plate turns back at the same speed. The
/// stress runs down the elastic branch, S(u) = τ0 − k_e·u over the reverse displacement u
/// (closed form, to 1e-4 of τmax), through zero, while j holds; it reaches the bound on
/// the other side at u* = (τ0 + τ(j0))/k_e, and from there yields with j growing again
/// (isotropic: the strength mobilised forward holds backward).
#[test]
fn a_reversal_follows_the_elastic_branch() {
    for (name, s) in soils() {
        let mut c = pressed(&s);
        let (v, dt) = (0.05f32, 0.002f32);
        for _ in 0..200 {
            c = step(&s, &c, v, dt).0;
        }
        let j0 = c.j;
        let tau0 = -c.sx;
        assert!((j0 - 0.02).abs() < 1e-5, "{name}: j0 {j0}");
        let ke = shear_scale(&s, P, false) / s.elastic_m;
        let tmax = shear_scale(&s, P, false);
        let ustar = (tau0 + shear_envelope(&s, j0, P, false).x) / ke;
        let du = v * dt;
        let mut crossed = false;
        let mut n = 0;
        loop {
            n += 1;
            let u = n as f32 * du;
            let (next, e) = step(&s, &c, -v, dt);
            if u < ustar - 1e-6 {
                let want = tau0 - ke * u;
                assert!(
                    (-e.st.x - want).abs() < 1e-4 * tmax,
                    "{name}: elastic S({u}) = {} vs {want}",
                    -e.st.x
                );
                assert_eq!(e.j, j0, "{name}: j holds on the elastic branch");
                crossed |= want < 0.0;
            } else {
                // Yielding backward: the state sits on the envelope at the grown j.
                assert!(e.j > j0, "{name}: j grows again");
                let want = shear_envelope(&s, e.j, e.p, false).x;
                assert!(
                    (e.st.x - want).abs() <= 1e-5 * want + 1e-6 * tmax,
                    "{name}: backward yield {} vs {want}",
                    e.st.x
                );
                if u > ustar + 5.0 * du {
                    break;
                }
            }
            c = next;
            assert!(n < 100_000);
        }
        assert!(crossed, "{name}: the elastic branch passes through zero");
    }
}

/// A held plate carrying a mass m on one cell, let go with its shear state loaded: the elastic
/// branch makes it oscillate, the damping term takes the energy ½·m·v² + ½·A·|S|²/k_e out
/// (below 1 % of its start within 2 s at the scenes' step); with damping_s = 0 the
/// oscillation keeps at least half of it.
#[test]
fn a_held_plates_energy_decays() {
    let base = xia_soil();
    let area = H * H;
    let ke = shear_scale(&base, P, false) / base.elastic_m;
    // A mass whose elastic oscillation on this cell has ω = 30 rad/s.
    let m = area * ke / 900.0;
    let energy = |v: f32, c: &Cell| 0.5 * m * v * v + 0.5 * area * (c.sx * c.sx + c.sy * c.sy) / ke;
    for (damping, bound) in [(base.damping_s, 0.01f32), (0.0, f32::INFINITY)] {
        let mut s = base;
        s.damping_s = damping;
        // Sheared 1 cm forward and partly unloaded: its state a third of the envelope, then
        // the plate let go at rest.
        let mut c = pressed(&s);
        c.j = 0.01;
        c.sx = -shear_envelope(&s, c.j, P, false).x / 3.0;
        assert!(c.flags & F_IN_CONTACT != 0);
        let dt = 0.0076923f32;
        let mut v = 0.0f32;
        let e0 = energy(v, &c);
        for _ in 0..260 {
            let (next, e) = step(&s, &c, v, dt);
            let f = e.sf.x * e.area;
            v += f / m * dt;
            c = next;
        }
        let e1 = energy(v, &c);
        if bound.is_finite() {
            assert!(e1 < bound * e0, "damped: {e1} of {e0}");
        } else {
            assert!(e1 > 0.5 * e0, "undamped: {e1} of {e0}");
        }
    }
}

/// A cell passing under a belt at a steady slip i holds Wong's j = i·x, x its belt
/// distance from the front of the contact, whatever the step: the belt element's
/// displacement is integrated with the cell moving along the belt during the step
/// (docs/physics.md, "The time step"). j/(i·x) at 10 and 20 ms equals that at 1 ms to 2e-4
/// (it moves by 6e-5; with x held fixed over the step, as before, by 5e-4 and 9e-4: j lagged
/// the cell's motion along the belt). Against i·x itself j is high by what the cell
/// gathered while it straddled the front edge, under i·h/2 (0.45 cells here), a cell-size
/// error that shrinks with h.
#[test]
fn a_belt_at_steady_slip_holds_slip_times_distance_at_any_step() {
    let s = xia_soil();
    let (v_belt, i) = (0.5f32, 0.02f32);
    let v = v_belt * (1.0 - i);
    let xc = 0.5 * H;
    let shape = FootprintShape::plate(1.0, 0.5);
    let mut ratio_1ms = None;
    for dt in [0.001f32, 0.01, 0.02] {
        let mut c = Cell::virgin(0.0);
        // The front of the contact just behind the cell.
        let cx0 = xc - 0.5 - 0.5 * H - 1e-4;
        let mut k = 0u32;
        let (j, x) = loop {
            let cx = cx0 + v * k as f32 * dt;
            let fp = Footprint::new(
                &shape,
                &FootprintPose {
                    center: Vec3::new(cx, 0.0, -zc(&s)),
                    velocity: Vec3::new(v, 0.0, 0.0),
                    v_belt,
                    slip: i,
                    ..Default::default()
                },
            );
            let e = eval_cell(&s, &fp, &[], &c, xc, 0.5 * H, H, dt);
            c = committed(&s, &c, &e);
            let x = 0.5 - (xc - cx);
            if x > 0.6 {
                assert!(e.hit, "dt {dt}: the cell left the contact at x = {x}");
                break (c.j, x);
            }
            k += 1;
        };
        assert!(
            (j - i * x).abs() < 0.5 * i * H,
            "dt {dt}: j = {j} at x = {x}, i·x = {}",
            i * x
        );
        let ratio = j / (i * x);
        let r1 = *ratio_1ms.get_or_insert(ratio);
        assert!(
            (ratio / r1 - 1.0).abs() < 2e-4,
            "dt {dt}: j/(i·x) = {ratio}, at 1 ms {r1}"
        );
    }
}
