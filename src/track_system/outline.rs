//! A track system as its maker draws it, in the track's own frame: x along the track from
//! its centre (forward positive), h up from the straight run's line [m] (the line through
//! the sprocket's and idler's bottoms). The lower run as the grid pressed it, each road
//! wheel where its suspension holds it, the end wheels, the top run between their tops and
//! where the carrier rollers hold it. `belts.vtp` places it in the world.

use super::{BeltRun, TrackSystem};

/// Points on each circle of the outline (the first repeated at the end, so a polyline
/// closes it).
pub const CIRCLE_POINTS: usize = 33;

/// One track system's outline (x, h) [m].
#[derive(Clone, Debug, PartialEq)]
pub struct Outline {
    /// The lower run's nodes, rear end first.
    pub lower: Vec<[f64; 2]>,
    /// Each road wheel's rim, rear first.
    pub road_wheels: Vec<Vec<[f64; 2]>>,
    /// The rear end wheel's rim, then the front one's.
    pub ends: [Vec<[f64; 2]>; 2],
    /// The top run: from the top of the front end wheel to the top of the rear one.
    pub top: [[f64; 2]; 2],
    /// Where each carrier roller holds the top run, rear first.
    pub carrier_rollers: Vec<[f64; 2]>,
}

fn rim(x: f64, h: f64, r: f64) -> Vec<[f64; 2]> {
    (0..CIRCLE_POINTS)
        .map(|i| {
            let a = std::f64::consts::TAU * (i % (CIRCLE_POINTS - 1)) as f64
                / (CIRCLE_POINTS - 1) as f64;
            [x + r * a.cos(), h + r * a.sin()]
        })
        .collect()
}

/// The outline of `run` under `ts`, its end wheels of radii `r_rear` and `r_front` [m],
/// the lower run as the grid saw it at belt travel `phase` [m] ([`BeltRun::profile`]).
pub fn outline(run: &BeltRun, ts: &TrackSystem, r_rear: f64, r_front: f64, phase: f32) -> Outline {
    let half = 0.5 * run.length_m;
    let lower = run
        .node_x_m()
        .into_iter()
        .zip(run.profile(phase))
        .map(|(x, h)| [x, h as f64])
        .collect();
    // A road wheel's lowest point stands its drop below the line, raised by its travel.
    let road_wheels = ts
        .road_wheels
        .iter()
        .zip(&run.travel_m)
        .map(|(w, &u)| {
            let r = w.radius_m as f64;
            rim(w.x_m as f64, -(w.drop_m as f64) + u + r, r)
        })
        .collect();
    let top = [[half, 2.0 * r_front], [-half, 2.0 * r_rear]];
    let top_at = |x: f64| {
        let t = ((x + half) / run.length_m).clamp(0.0, 1.0);
        2.0 * r_rear + t * 2.0 * (r_front - r_rear)
    };
    Outline {
        lower,
        road_wheels,
        ends: [rim(-half, r_rear, r_rear), rim(half, r_front, r_front)],
        top,
        carrier_rollers: ts
            .carrier_rollers_x_m
            .iter()
            .map(|&x| [x as f64, top_at(x as f64)])
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footprint::FootprintShape;
    use crate::params::RoadWheel;

    fn system() -> TrackSystem {
        TrackSystem {
            road_wheels: [-0.3, 0.0, 0.3]
                .iter()
                .map(|&x| RoadWheel {
                    x_m: x,
                    radius_m: 0.1,
                    drop_m: 0.01,
                })
                .collect(),
            suspension: None,
            carrier_rollers_x_m: vec![-0.2, 0.4],
            initial_tension_n: 5000.0,
            tensioner_n_m: 0.0,
            stiffness_n: 0.0,
        }
    }

    /// At rest each road wheel's rim touches the run at its axle's x (the run hangs from
    /// the wheels, so it lies on their lowest points), the end wheels sit on the line at
    /// the run's ends, and the carrier rollers hold the top run between the end wheels'
    /// tops.
    #[test]
    fn wheels_sit_on_the_run_and_rollers_under_the_top_run() {
        let ts = system();
        let shape = FootprintShape {
            length: 1.2,
            width: 0.4,
            r_front: 0.15,
            r_rear: 0.2,
            ..FootprintShape::plate(1.2, 0.4)
        };
        let run = BeltRun::new(&ts, &shape, 0.0, 61);
        let o = outline(&run, &ts, 0.2, 0.15, 0.0);
        assert_eq!(o.lower.len(), 61);
        assert_eq!(o.road_wheels.len(), 3);
        for (w, rim) in ts.road_wheels.iter().zip(&o.road_wheels) {
            assert_eq!(rim.len(), CIRCLE_POINTS);
            assert_eq!(rim.first(), rim.last());
            let lowest = rim.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
            assert!((lowest + 0.01).abs() < 1e-9, "{lowest}");
            let node = o
                .lower
                .iter()
                .min_by(|a, b| {
                    (a[0] - w.x_m as f64)
                        .abs()
                        .total_cmp(&(b[0] - w.x_m as f64).abs())
                })
                .unwrap();
            assert!(
                (node[1] - lowest).abs() < 1e-6,
                "node {node:?}, rim bottom {lowest}"
            );
        }
        let rear_bottom = o.ends[0].iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        let front_bottom = o.ends[1].iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        assert!(rear_bottom.abs() < 1e-12 && front_bottom.abs() < 1e-12);
        let near =
            |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6;
        assert!(
            near(o.top[0], [0.6, 0.3]) && near(o.top[1], [-0.6, 0.4]),
            "{:?}",
            o.top
        );
        // Between the tops (0.4 at the rear end, 0.3 at the front), linearly.
        assert!(near(o.carrier_rollers[0], [-0.2, 0.4 - 0.1 * 0.4 / 1.2]));
        assert!(near(o.carrier_rollers[1], [0.4, 0.4 - 0.1 * 1.0 / 1.2]));
    }
}
