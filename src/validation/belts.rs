//! Belt lower runs (docs/physics.md, "Track systems"): the sag against its closed form, the
//! supports' loads against the run's load, the rigid limit, more road wheels against fewer
//! (Wong; Rahman §4.5), and a peaked pressure against a uniform one.

use super::{column, scene, sets, KernelSource, Row};
use crate::error::Error;
use crate::sim::Simulation;
use crate::track_system::belt::{solve, BeltLoad, Wheel};

const XIA_WHEELS: (&str, &str) = (
    "scenes/xia2023_four_track_road_wheels.toml",
    include_str!("../../scenes/xia2023_four_track_road_wheels.toml"),
);
const RAHMAN_SEVEN: (&str, &str) = (
    "scenes/rahman_designed_vehicle_road_wheels.toml",
    include_str!("../../scenes/rahman_designed_vehicle_road_wheels.toml"),
);

/// Every belt row.
pub(super) fn belts(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    sag(rows);
    supports(quick, kernels, rows)?;
    rigid_limit(quick, kernels, rows)?;
    more_wheels(quick, kernels, rows)?;
    peaked_pressure(rows)?;
    Ok(())
}

/// The grid the belt rows run on: 4 cm for the quick run, 2 cm for the full one.
fn grid_cell(quick: bool) -> &'static str {
    if quick {
        "terrain.cell_m=0.04"
    } else {
        "terrain.cell_m=0.02"
    }
}

/// A belt between two road wheels 0.35 m apart (Xia's spacing) under a uniform 20 kPa on a
/// 0.55 m track at 20 kN: its mid-span rise against b·p·s²/(8T), the small-sag closed form.
/// The wheels are 1 cm in radius: a belt wrapping a wheel of radius r leaves it a distance
/// r·slope from its bottom, which shortens the free span by 2·r·slope (11 % less sag with
/// Xia's 0.1 m wheels at his 5 kN, where the slope is 0.38).
fn sag(rows: &mut Vec<Row>) {
    let (b, p, s, t) = (0.55, 20.0e3, 0.35, 20.0e3);
    let (n, len) = (141, 1.05);
    let ds = len / (n - 1) as f64;
    let q = vec![b * p * ds; n];
    let wheels = [0.35, 0.70].map(|x| Wheel { x, z: 0.0, r: 0.01 });
    let shape = solve(&BeltLoad {
        length: len,
        q: &q,
        shear: &vec![0.0; n],
        t_front: t,
        wheels: &wheels,
        cap: 0.2,
        start: None,
    });
    let mid = shape.z[(0.525 / ds).round() as usize];
    rows.push(Row {
        quantity: "belt between two road wheels under a uniform pressure, mid-span rise (0.35 m apart, 20 kPa, 0.55 m, 20 kN)".into(),
        reference: "b·p·s²/(8T) (docs/physics.md, \"Track systems\")".into(),
        expected: b * p * s * s / (8.0 * t),
        value: mid,
        unit: "m",
        tolerance: 0.02,
        why: "the small-sag form: it takes the tension for its horizontal part (the slope's cosine, 0.5 % here) and the wheels for points (their wrap, 1 %)",
    });
}

/// The Xia scene with road wheels: the road wheels and end wheels together carry the run's
/// load from the grid's rows, and the middle road wheel the load of its two spans.
fn supports(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let p = scene(
        XIA_WHEELS,
        &sets(&[
            grid_cell(quick),
            "sim.duration_s=3.0",
            "report.window_s=[1.0, 3.0]",
        ]),
    )?;
    let weight = p.vehicle.as_ref().map_or(1.0, |v| v.weight_n as f64);
    let system = p
        .vehicle
        .as_ref()
        .and_then(|v| v.track_system.clone())
        .expect("the scene has a track system");
    let mut sim = Simulation::vehicle(p, kernels()?)?;
    sim.record()?;
    let run = sim
        .vehicle_run()
        .and_then(|v| v.belts().runs.first().cloned())
        .expect("the scene's tracks have belts");
    let load: f64 = run.rows.iter().map(|r| r[0].max(0.0)).sum();
    let s = &run.shape;
    let carried = s.wheel_loads.iter().sum::<f64>() + s.end_loads[0] + s.end_loads[1];
    rows.push(Row {
        quantity: "Xia with road wheels, front-left run: road wheels + sprocket + idler loads over the run's load from the grid".into(),
        reference: "vertical equilibrium of the run: Σ support loads = Σ row pressure forces (docs/physics.md, \"Track systems\")".into(),
        expected: 1.0,
        value: carried / load,
        unit: "",
        tolerance: 1e-4 * weight / load,
        why: "1e-4 of the weight: the rows are summed in f64 from the grid's fixed-point rows",
    });
    // The road wheels as repeated loads: a local pressure maximum under each. How high the
    // peaks stand over the run's mean (in the row's name) follows the track's trim more
    // than the belt (docs/physics.md, "Track systems").
    let peaks = run.wheel_peaks(&system);
    let shown: Vec<String> = peaks
        .iter()
        .map(|p| p.map_or("none".into(), |v| format!("{v:.2}")))
        .collect();
    rows.push(Row {
        quantity: format!(
            "Xia with road wheels, front-left run: road wheels (rear first) with a local pressure maximum under them, their peaks over the run's mean {}",
            shown.join(" / ")
        ),
        reference: "every road wheel a reload peak (docs/physics.md, \"Track systems\")".into(),
        expected: peaks.len() as f64,
        value: peaks.iter().filter(|p| p.is_some()).count() as f64,
        unit: "",
        tolerance: 0.0,
        why: "a count: the highest node within a wheel radius of the axle above both ends of that window",
    });
    // The middle wheel: the tent-weighted load of its two spans, plus the tension's turn
    // where the run's slopes either side differ (exact for the string).
    let ds = run.length_m / (run.nodes - 1) as f64;
    let xw = 0.5 * run.length_m;
    let spacing = 0.3525;
    let tent: f64 = run
        .rows
        .iter()
        .enumerate()
        .map(|(i, r)| r[0].max(0.0) * (1.0 - (i as f64 * ds - xw).abs() / spacing).max(0.0))
        .sum();
    let z = &s.z;
    let at = |x: f64| {
        let u = x / ds;
        let i = (u as usize).min(run.nodes - 2);
        z[i] + (z[i + 1] - z[i]) * (u - i as f64)
    };
    // The wheels either side sit at ±spacing: the chords from them to the middle wheel.
    let kink =
        run.t_front_n * ((at(xw) - at(xw - spacing)) - (at(xw + spacing) - at(xw))) / spacing;
    rows.push(Row {
        quantity: "Xia with road wheels, front-left run: middle road wheel's load".into(),
        reference: "its two spans' pressure integral, tent-weighted, with the chords' turn T·Δslope (docs/physics.md, \"Track systems\")".into(),
        expected: tent + kink,
        value: s.wheel_loads[1],
        unit: "N",
        tolerance: 1e-4 * weight / (tent + kink).abs().max(1.0) + 0.05,
        why: "the wheel's arc, the tension's rearward growth by the thrust and its horizontal part (5 %)",
    });
    Ok(())
}

/// With the tension unbounded the belt run is the rigid run: the Xia scene with road wheels
/// at 1e12 N against the rigid scene, body sinkage and drawbar pull over the same window.
fn rigid_limit(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let cell = grid_cell(quick);
    let common = ["sim.duration_s=3.0", "report.window_s=[1.0, 3.0]", cell];
    let mut run = |src: (&str, &str), extra: &[&str]| -> Result<(f64, f64), Error> {
        let mut all: Vec<&str> = common.to_vec();
        all.extend_from_slice(extra);
        let mut sim = Simulation::vehicle(scene(src, &sets(&all))?, kernels()?)?;
        let out = sim.record()?;
        let h = sim.header();
        let last = out.last().expect("rows");
        Ok((
            column(&h, last, "body.sinkage_m")?,
            column(&h, last, "front_left.normal_rear_N")?,
        ))
    };
    let rigid = run(super::XIA, &[])?;
    let tight = run(
        XIA_WHEELS,
        &[
            "vehicle.track_system.initial_tension_n=1e12",
            "vehicle.track_system.tensioner_n_m=0",
        ],
    )?;
    for (name, a, b, unit) in [
        ("body sinkage", rigid.0, tight.0, "m"),
        ("front-left rear-half normal force", rigid.1, tight.1, "N"),
    ] {
        rows.push(Row {
            quantity: format!("Xia, belt at 1e12 N against the rigid run: {name} at 3 s"),
            reference: "the rigid run (docs/physics.md, \"Track systems\": T → ∞ leaves the line)"
                .into(),
            expected: a,
            value: b,
            unit,
            tolerance: 1e-4,
            why: "the belt's rise at 1e12 N is below 1e-8 m",
        });
    }
    Ok(())
}

/// Rahman's designed vehicle with seven road wheels against three, at the same load and
/// tension: the peak pressure along the run, the sinkage and the motion resistance fall.
fn more_wheels(quick: bool, kernels: KernelSource, rows: &mut Vec<Row>) -> Result<(), Error> {
    let cell = grid_cell(quick);
    let mut run = |extra: &[&str]| -> Result<[f64; 3], Error> {
        let mut all = vec!["sim.duration_s=3.0", "report.window_s=[2.0, 3.0]", cell];
        all.extend_from_slice(extra);
        let mut sim = Simulation::vehicle(scene(RAHMAN_SEVEN, &sets(&all))?, kernels()?)?;
        let out = sim.record()?;
        let h = sim.header();
        let last = out.last().expect("rows");
        let belts = sim
            .vehicle_run()
            .map(|v| v.belts().clone())
            .unwrap_or_default();
        let peak = belts
            .runs
            .iter()
            .map(|r| {
                let p = r.pressure_pa();
                p[1..p.len() - 1].iter().cloned().fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        Ok([
            peak,
            column(&h, last, "body.sinkage_m")?,
            column(&h, last, "motion_resistance_coefficient")?,
        ])
    };
    let seven = run(&[])?;
    let three = run(&["vehicle.track_system.road_wheels_x_m=[-0.5, 0.0, 0.5]"])?;
    for (k, name) in [
        "peak pressure",
        "body sinkage",
        "motion resistance coefficient",
    ]
    .iter()
    .enumerate()
    {
        let ratio = seven[k] / three[k];
        rows.push(Row {
            quantity: format!(
                "Rahman's design, seven road wheels over three: {name} ratio {ratio:.4} (1 = below one)"
            ),
            reference: "Wong; Rahman §4.5: more road wheels, lower peak pressure, less sinkage and motion resistance (docs/physics.md, \"Track systems\")".into(),
            expected: 1.0,
            value: if ratio < 1.0 { 1.0 } else { 0.0 },
            unit: "",
            tolerance: 0.0,
            why: "a sign: the sources give the direction, not the size",
        });
    }
    Ok(())
}

/// A peaked pressure sinks a cell further than a uniform one of the same mean: under
/// Bekker's law z = (p/k)^(1/n) the deepest sinkage follows the peak, so a peak 1.5 times
/// the mean sinks 1.5^(1/n) times as deep; the kernels' pressure law (its CPU twin)
/// inverted against the closed form on Xia's clay.
fn peaked_pressure(rows: &mut Vec<Row>) -> Result<(), Error> {
    let p = scene(super::XIA, &[])?;
    let soil = *p.soil();
    let b = 0.55f32;
    let sinkage = |p: f32| {
        // Bisection on the virgin curve of the twin's law.
        let (mut lo, mut hi) = (0.0f32, 2.0f32);
        for _ in 0..60 {
            let z = 0.5 * (lo + hi);
            let q = crate::cpu::pressure::cell_pressure(&soil, b, b, 0.0, 0.0, z, false);
            if q < p {
                lo = z;
            } else {
                hi = z;
            }
        }
        0.5 * (lo + hi) as f64
    };
    let mean = 20.0e3f32;
    rows.push(Row {
        quantity: "sinkage under a peak of 1.5 × the mean pressure over that under the mean (Xia clay, 20 kPa)".into(),
        reference: "1.5^(1/n) from z = (p/(kc/b + kφ))^(1/n) (docs/physics.md, \"Pressure–sinkage\")".into(),
        expected: 1.5f64.powf(1.0 / soil.n as f64),
        value: sinkage(1.5 * mean) / sinkage(mean),
        unit: "",
        tolerance: 1e-4,
        why: "f32 pressure law, bisected to its last bit",
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The sag row alone (the others run the grid: `rutgrid validate`).
    #[test]
    fn the_sag_row_passes() {
        let mut rows = Vec::new();
        super::sag(&mut rows);
        assert!(rows[0].pass(), "{:?} (error {})", rows[0], rows[0].error());
    }
}
