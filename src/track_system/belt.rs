//! The shape of a belt lower run hanging between its supports under the soil's load
//! (docs/physics.md, "Track systems"): a string under tension, pinned at the end wheels'
//! bottoms and held down by the road wheels it wraps, loaded from below by the soil.
//!
//! In the run's frame (x along the straight run from its rear end, z up from the line the
//! end wheels' bottoms define) a massless belt under horizontal tension H(x) and a load
//! q(x) per unit length from the soil balances as −(H·z′)′ = q − λ, where λ ≥ 0 is the
//! downward load of a road wheel wherever the belt touches it (z = the wheel's lower arc)
//! and 0 elsewhere (z below the arc). Loads per horizontal length make this exact for any
//! sag, not only a small one: H is the tension's horizontal part, T = H·√(1 + z′²). Along a
//! free span H is constant but for the soil's shear, which adds to it rearward
//! (dH/dx = −τ·b going forward); across a road wheel the tension T itself carries on (a
//! free-rolling wheel turns the belt without pulling it), so H changes there with the
//! slope. T_front is the tension where the run leaves its front wheel. The equation is
//! solved on the grid's belt nodes by finite differences (exact for a parabola: a uniform
//! load's sag), with the contact set found by an active-set iteration.

/// A road wheel under the run: where its lowest point is and its radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wheel {
    /// Along the run from its rear end [m].
    pub x: f64,
    /// Height of its lowest point above the run's line [m] (0: in line with the end
    /// wheels' bottoms; < 0 below it).
    pub z: f64,
    /// Radius [m].
    pub r: f64,
}

/// One belt solve's inputs, for a run of `n` nodes evenly spaced from x = 0 (rear end) to
/// x = `length` (front end).
#[derive(Clone, Debug)]
pub struct BeltLoad<'a> {
    /// Length of the straight run [m].
    pub length: f64,
    /// The soil's load normal to the run on each node's row [N] (rear first).
    pub q: &'a [f64],
    /// The soil's shear force along the track on each node's row [N], > 0 forward.
    pub shear: &'a [f64],
    /// Tension where the run leaves its front wheel [N] (> 0).
    pub t_front: f64,
    /// The road wheels.
    pub wheels: &'a [Wheel],
    /// Highest the belt can rise above the line [m] (where the track frame stops it).
    pub cap: f64,
    /// Where to start: the last solve's shape (its held nodes and heights), or `None`
    /// (the straight run, nothing held). The result does not depend on it; the work does.
    pub start: Option<&'a BeltShape>,
}

/// The run's equilibrium shape and the loads its supports carry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BeltShape {
    /// Height above the run's line at each node [m].
    pub z: Vec<f64>,
    /// Downward load each node's support puts on the belt [N] (0 where the belt is free):
    /// the end wheels at the end nodes, a road wheel or the frame cap elsewhere.
    pub reaction: Vec<f64>,
    /// Each road wheel's load [N] (the reactions of the nodes on its arc).
    pub wheel_loads: Vec<f64>,
    /// The rear and front end wheels' loads from the lower run [N].
    pub end_loads: [f64; 2],
    /// Tension along each segment between nodes [N], rear first.
    pub tension: Vec<f64>,
    /// The run's length along the belt less its straight length [m].
    pub excess_m: f64,
    /// The nodes a support holds (the end nodes always).
    pub held: Vec<bool>,
}

/// The highest each node may rise: the lowest road-wheel arc above it, else the frame cap;
/// with the wheel whose arc it is.
fn upper_bounds(load: &BeltLoad, xs: &[f64]) -> Vec<(f64, Option<usize>)> {
    xs.iter()
        .map(|&x| {
            let mut best = (load.cap, None);
            for (k, w) in load.wheels.iter().enumerate() {
                let d = x - w.x;
                if d.abs() < w.r {
                    let arc = w.z + w.r - (w.r * w.r - d * d).sqrt();
                    if arc < best.0 {
                        best = (arc, Some(k));
                    }
                }
            }
            best
        })
        .collect()
}

/// Solve the tridiagonal system `a·z_{i−1} + b·z_i + c·z_{i+1} = d` (Thomas).
fn thomas(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut cp = vec![0.0; n];
    let mut dp = vec![0.0; n];
    for i in 0..n {
        let m = b[i] - if i > 0 { a[i] * cp[i - 1] } else { 0.0 };
        cp[i] = c[i] / m;
        dp[i] = (d[i] - if i > 0 { a[i] * dp[i - 1] } else { 0.0 }) / m;
    }
    let mut z = vec![0.0; n];
    for i in (0..n).rev() {
        z[i] = dp[i] - if i + 1 < n { cp[i] * z[i + 1] } else { 0.0 };
    }
    z
}

/// The shape under horizontal tensions `h` (per segment) with the nodes in `held` pinned
/// at their bounds; the ends at 0.
fn shape_with(q: &[f64], h: &[f64], ds: f64, held: &[Option<f64>]) -> Vec<f64> {
    let n = q.len();
    let m = n - 2;
    let (mut a, mut b, mut c, mut d) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for j in 0..m {
        let i = j + 1;
        if let Some(v) = held[i] {
            b[j] = 1.0;
            d[j] = v;
        } else {
            // H_{i−1}(z_i − z_{i−1})/ds − H_i(z_{i+1} − z_i)/ds = q_i; the ends are 0.
            a[j] = if j > 0 { -h[i - 1] / ds } else { 0.0 };
            c[j] = if j + 1 < m { -h[i] / ds } else { 0.0 };
            b[j] = (h[i - 1] + h[i]) / ds;
            d[j] = q[i];
        }
    }
    let inner = thomas(&a, &b, &c, &d);
    let mut z = vec![0.0; n];
    z[1..n - 1].copy_from_slice(&inner);
    z
}

/// Node i's support reaction for shape `z` (what the tension and the load leave over).
fn reactions(q: &[f64], h: &[f64], ds: f64, z: &[f64]) -> Vec<f64> {
    let n = q.len();
    (0..n)
        .map(|i| {
            let left = if i > 0 {
                h[i - 1] * (z[i] - z[i - 1]) / ds
            } else {
                0.0
            };
            let right = if i + 1 < n {
                h[i] * (z[i + 1] - z[i]) / ds
            } else {
                0.0
            };
            q[i] - (left - right)
        })
        .collect()
}

/// The run's shape and its supports' loads under `load` (at least 3 nodes).
pub fn solve(load: &BeltLoad) -> BeltShape {
    let n = load.q.len();
    assert!(n >= 3 && load.shear.len() == n, "a belt run has ≥ 3 nodes");
    let ds = load.length / (n - 1) as f64;
    let xs: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    let bounds = upper_bounds(load, &xs);
    let (mut z, mut held): (Vec<f64>, Vec<Option<f64>>) = match load.start {
        Some(s) if s.z.len() == n && s.held.len() == n => (
            s.z.clone(),
            (0..n)
                .map(|i| (s.held[i] && i > 0 && i < n - 1).then_some(bounds[i].0))
                .collect(),
        ),
        _ => (vec![0.0; n], vec![None; n]),
    };
    let mut h = vec![load.t_front; n - 1];
    let mut tension = h.clone();
    let release = 1e-6 * load.q.iter().fold(1.0, |m: f64, q| m.max(q.abs()));
    for _ in 0..8 {
        let before = z.clone();
        // The horizontal tension of each segment from the last shape, walking rearward from
        // the front end, where the run leaves its wheel at T_front: across a free node the
        // horizontal tension is kept (the soil's load there is normal to the run's line),
        // across a wheel the tension itself (a free-rolling wheel turns the belt, it does
        // not pull it); either way the row's shear adds. A belt cannot push: at least a
        // thousandth of the front tension.
        let floor = 1e-3 * load.t_front;
        let cos = |j: usize| {
            let s = (z[j + 1] - z[j]) / ds;
            1.0 / (1.0 + s * s).sqrt()
        };
        tension[n - 2] = (load.t_front + load.shear[n - 1]).max(floor);
        h[n - 2] = tension[n - 2] * cos(n - 2);
        for j in (0..n - 2).rev() {
            let i = j + 1;
            if held[i].is_some() {
                tension[j] = (tension[j + 1] + load.shear[i]).max(floor);
                h[j] = tension[j] * cos(j);
            } else {
                h[j] = (h[j + 1] + load.shear[i]).max(floor);
                tension[j] = h[j] / cos(j);
            }
        }
        // Active set: pin nodes that rise past their bound, free pinned nodes the support
        // would have to pull down on (a wheel only pushes). Within a nanometre and a
        // millionth of the largest row load, so a node on the edge of an arc does not
        // flip between the two.
        for _ in 0..4 * n {
            z = shape_with(load.q, &h, ds, &held);
            let r = reactions(load.q, &h, ds, &z);
            let mut changed = false;
            for i in 1..n - 1 {
                match held[i] {
                    None if z[i] > bounds[i].0 + 1e-9 => {
                        held[i] = Some(bounds[i].0);
                        changed = true;
                    }
                    Some(_) if r[i] < -release => {
                        held[i] = None;
                        changed = true;
                    }
                    _ => {}
                }
            }
            if !changed {
                break;
            }
        }
        // The horizontal tension follows the slopes: done once the shape stands still (to
        // a µm: a thousandth of a 1 mm cell, far below what a cell's sinkage resolves).
        let step = z
            .iter()
            .zip(&before)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if step < 1e-10 {
            break;
        }
    }
    let reaction = reactions(load.q, &h, ds, &z);
    let mut wheel_loads = vec![0.0; load.wheels.len()];
    for i in 1..n - 1 {
        if let (Some(_), Some(k)) = (held[i], bounds[i].1) {
            wheel_loads[k] += reaction[i];
        }
    }
    let excess_m = (0..n - 1)
        .map(|j| ((z[j + 1] - z[j]).powi(2) + ds * ds).sqrt() - ds)
        .sum();
    let mut held: Vec<bool> = held.iter().map(Option::is_some).collect();
    held[0] = true;
    held[n - 1] = true;
    BeltShape {
        end_loads: [reaction[0], reaction[n - 1]],
        z,
        reaction,
        wheel_loads,
        tension,
        excess_m,
        held,
    }
}

/// The run as a chain of rigid links of `pitch` [m] (0: a belt): the polygon through
/// `z` (node heights, spacing `ds`) at the joints, which sit `phase` [m] along from the
/// rear end and every pitch after it (they move with the belt's travel), and nowhere above
/// `z`: where a road wheel presses a link, the link lies on the wheel's arc (a polygon's
/// chord across a wheel would stand above it), and between wheels, where the run bulges
/// up, the chords lie below the curve anyway.
pub fn chain(z: &[f64], ds: f64, pitch: f64, phase: f64) -> Vec<f64> {
    if pitch <= ds {
        return z.to_vec();
    }
    let n = z.len();
    let len = ds * (n - 1) as f64;
    let at = |x: f64| {
        let u = (x / ds).clamp(0.0, (n - 1) as f64);
        let i = (u as usize).min(n - 2);
        z[i] + (z[i + 1] - z[i]) * (u - i as f64)
    };
    let first = phase.rem_euclid(pitch);
    let mut joints = vec![0.0];
    let mut x = first;
    while x < len {
        if x > 0.0 {
            joints.push(x);
        }
        x += pitch;
    }
    joints.push(len);
    (0..n)
        .map(|i| {
            let x = i as f64 * ds;
            let k = joints
                .partition_point(|&j| j <= x)
                .clamp(1, joints.len() - 1);
            let (x0, x1) = (joints[k - 1], joints[k]);
            let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
            (at(x0) + (at(x1) - at(x0)) * t).min(z[i])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(n: usize, per_node: f64) -> Vec<f64> {
        vec![per_node; n]
    }

    /// A uniform load w per length over a span s under horizontal tension H rises
    /// w·s²/(8H) at mid-span (the parabola, which the differences solve exactly); H is the
    /// front tension's horizontal part, and for a small sag w·s²/(8T) holds within 2 %.
    #[test]
    fn a_uniform_load_sags_by_the_closed_form() {
        for (t, small) in [(3.0e4, false), (3.0e5, true)] {
            let (n, len, w) = (101, 0.5, 0.55 * 3.0e4);
            let ds = len / (n - 1) as f64;
            let q = uniform(n, w * ds);
            let s = solve(&BeltLoad {
                length: len,
                q: &q,
                shear: &vec![0.0; n],
                t_front: t,
                wheels: &[],
                cap: 1.0,
                start: None,
            });
            let slope = (s.z[n - 1] - s.z[n - 2]) / ds;
            let h = t / (1.0 + slope * slope).sqrt();
            let mid = s.z[n / 2];
            let exact = w * len * len / (8.0 * h);
            // (The slope iteration converges to 1e-6.)
            assert!((mid - exact).abs() < 1e-5 * exact, "{mid} vs {exact}");
            let closed = w * len * len / (8.0 * t);
            let tol = if small { 1e-3 } else { 2e-2 };
            assert!((mid - closed).abs() < tol * closed, "{mid} vs {closed}");
            // The ends carry everything.
            let total: f64 = q.iter().sum();
            assert!((s.end_loads[0] + s.end_loads[1] - total).abs() < 1e-9 * total);
        }
    }

    /// Three road wheels in line: the belt touches each at its bottom, the supports carry
    /// the whole load, and each road wheel carries the tent-weighted load of its two spans
    /// (exact where H is the same on both sides of it: here the slopes are 1e-4).
    #[test]
    fn road_wheels_carry_the_load_of_their_spans() {
        let (n, len) = (121, 1.2);
        let ds = len / (n - 1) as f64;
        let q: Vec<f64> = (0..n)
            .map(|i| 200.0 + 50.0 * (i as f64 * 0.37).sin())
            .collect();
        let wheels = [0.3, 0.6, 0.9].map(|x| Wheel { x, z: 0.0, r: 0.1 });
        let s = solve(&BeltLoad {
            length: len,
            q: &q,
            shear: &vec![0.0; n],
            t_front: 1.0e6,
            wheels: &wheels,
            cap: 0.1,
            start: None,
        });
        let total: f64 = q.iter().sum();
        let carried: f64 = s.wheel_loads.iter().sum::<f64>() + s.end_loads[0] + s.end_loads[1];
        assert!(
            (carried - total).abs() < 1e-9 * total,
            "{carried} vs {total}"
        );
        for (k, w) in wheels.iter().enumerate() {
            let tent: f64 = (0..n)
                .map(|i| {
                    let d = (i as f64 * ds - w.x).abs();
                    q[i] * (1.0 - d / 0.3).max(0.0)
                })
                .sum();
            assert!(
                (s.wheel_loads[k] - tent).abs() < 1e-6 * total,
                "wheel {k}: {} vs {tent}",
                s.wheel_loads[k]
            );
            assert!(s.z[(w.x / ds).round() as usize].abs() < 1e-12);
        }
        assert!(s.z.iter().all(|z| (-1e-12..=0.1).contains(z)));
    }

    /// With the tension unbounded the run is the straight line.
    #[test]
    fn an_infinitely_tight_belt_is_straight() {
        let n = 64;
        let q = uniform(n, 300.0);
        let s = solve(&BeltLoad {
            length: 1.41,
            q: &q,
            shear: &vec![10.0; n],
            t_front: 1.0e15,
            wheels: &[Wheel {
                x: 0.7,
                z: 0.0,
                r: 0.1,
            }],
            cap: 0.1,
            start: None,
        });
        assert!(s.z.iter().all(|z| z.abs() < 1e-10), "{:?}", s.z);
    }

    /// Tension rises rearward by the thrust the run carries (a light load: the run nearly
    /// straight, so T ≈ H).
    #[test]
    fn tension_grows_rearward_by_the_thrust() {
        let n = 11;
        let s = solve(&BeltLoad {
            length: 1.0,
            q: &uniform(n, 0.01),
            shear: &uniform(n, 50.0),
            t_front: 1000.0,
            wheels: &[],
            cap: 1.0,
            start: None,
        });
        assert!((s.tension[n - 2] - 1050.0).abs() < 1e-6);
        assert!((s.tension[0] - (1000.0 + 50.0 * (n - 1) as f64)).abs() < 1e-6);
    }

    /// A wheel that the soil cannot reach takes no load: the belt leaves it.
    #[test]
    fn a_raised_wheel_carries_nothing() {
        let n = 81;
        let q = uniform(n, 10.0);
        let s = solve(&BeltLoad {
            length: 0.8,
            q: &q,
            shear: &vec![0.0; n],
            t_front: 5.0e4,
            wheels: &[Wheel {
                x: 0.4,
                z: 0.05,
                r: 0.1,
            }],
            cap: 0.2,
            start: None,
        });
        assert_eq!(s.wheel_loads[0], 0.0);
        assert!(s.z[40] < 0.05);
    }

    /// Rigid links: the polygon through the joints, straight between them.
    #[test]
    fn a_chain_is_straight_between_its_joints() {
        let n = 101;
        let ds = 0.01;
        // A bulge (concave): the chords lie under it, the chain is the polygon.
        let z: Vec<f64> = (0..n).map(|i| (i as f64 * ds * 3.0).sin() * 0.02).collect();
        let c = chain(&z, ds, 0.2, 0.05);
        // Joints at 0, 0.05, 0.25, 0.45, …: the chain meets the curve there.
        for x in [0.05f64, 0.25, 0.45, 0.65, 0.85] {
            let i = (x / ds).round() as usize;
            assert!((c[i] - z[i]).abs() < 1e-12, "joint at {x}");
        }
        // Straight between 0.25 and 0.45.
        let (a, b) = (c[25], c[45]);
        assert!((c[35] - 0.5 * (a + b)).abs() < 1e-12);
        assert_eq!(chain(&z, ds, 0.0, 0.0), z);
        // A dip (a wheel's arc): the chain follows it, never above the curve.
        let dip: Vec<f64> = (0..n).map(|i| (i as f64 * ds - 0.5).abs() * 0.1).collect();
        let c = chain(&dip, ds, 0.2, 0.05);
        assert!(c.iter().zip(&dip).all(|(a, b)| a <= b));
        assert_eq!(c[50], 0.0);
    }
}
