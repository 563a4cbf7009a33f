//! Tracks as their makers build them (docs/physics.md, "Track systems"): sprocket, idler
//! and road wheels under a belt in tension, whose lower run hangs between its supports
//! under the soil's load instead of standing as a rigid hull. The scene's
//! `[vehicle.track_system]` (`scene::TrackSystemSpec`) is resolved to a [`TrackSystem`]
//! (in [`crate::params`]); each track carries a [`BeltRun`] that, every step, turns the
//! grid's rows of load along the run into the run's shape for the next step and its
//! wheels' loads and travel.

pub mod belt;
pub mod outline;

pub use crate::params::{RoadWheel, Suspension, TrackSystem};
use belt::{BeltLoad, BeltShape, Wheel};

/// The number of belt nodes for a run of `length` [m] on cells of `cell_m` [m]: as many as
/// fit at least a cell apart (a row narrower than a cell would catch no cell at some
/// headings), at most [`crate::wrench::MAX_BELT_NODES`].
pub fn node_count(length: f32, cell_m: f32) -> usize {
    ((length / cell_m).floor() as usize + 1).clamp(3, crate::wrench::MAX_BELT_NODES)
}

/// Under each of `ts`'s road wheels: the peak of the pressure profile `p` (any unit, at the
/// nodes `x` [m] along the run from its centre, forward positive) over the profile's mean,
/// where it has a local maximum under the wheel (the highest node within a wheel radius of
/// its axle stands above the nodes at both ends of that window), else `None`.
pub fn wheel_peaks(p: &[f64], x: &[f64], ts: &TrackSystem) -> Vec<Option<f64>> {
    let mean = p.iter().sum::<f64>() / p.len().max(1) as f64;
    ts.road_wheels
        .iter()
        .map(|w| {
            let under: Vec<usize> = (0..p.len().min(x.len()))
                .filter(|&i| (x[i] - w.x_m as f64).abs() <= w.radius_m as f64)
                .collect();
            let (&first, &last) = (under.first()?, under.last()?);
            let top = under
                .iter()
                .copied()
                .max_by(|&a, &b| p[a].total_cmp(&p[b]))?;
            (mean > 0.0 && p[top] > p[first] && p[top] > p[last]).then(|| p[top] / mean)
        })
        .collect()
}

/// One track's belt lower run as it runs: its shape, its wheels' travel and its tension.
#[derive(Clone, Debug, PartialEq)]
pub struct BeltRun {
    /// Length of the straight run [m].
    pub length_m: f64,
    /// How high the run may rise [m]: the smallest wheel radius (the wheels' axles and the
    /// frame stand there).
    pub cap_m: f64,
    /// Length of the whole loop [m] (the belt stretch's reference length).
    pub loop_m: f64,
    /// Link pitch [m] (0: a belt).
    pub pitch_m: f64,
    /// Node count.
    pub nodes: usize,
    /// Each road wheel's upward travel [m].
    pub travel_m: Vec<f64>,
    /// Tension where the run leaves the front wheel [N].
    pub t_front_n: f64,
    /// The last solve.
    pub shape: BeltShape,
    /// The run's excess length at rest, unloaded, wheels at rest [m]: the tension is T0 there.
    pub excess_rest_m: f64,
    /// Width of the track [m] (a row's pressure is its force over its area).
    pub width_m: f64,
    /// The last rows the run settled under: per node the pressure force and the shear
    /// force along the track [N].
    pub rows: Vec<[f64; 2]>,
}

impl BeltRun {
    /// A run of `length` [m] with end wheels `r_front`, `r_rear` [m] and links of `pitch`
    /// [m], on `nodes` nodes, at rest under `ts`'s tension.
    pub fn new(
        ts: &TrackSystem,
        shape: &crate::footprint::FootprintShape,
        pitch: f32,
        nodes: usize,
    ) -> Self {
        let (l, rf, rr) = (
            shape.length as f64,
            shape.r_front as f64,
            shape.r_rear as f64,
        );
        let mut run = BeltRun {
            length_m: l,
            // The run rises no higher than the road wheels' axles (the frame is there).
            cap_m: ts
                .road_wheels
                .iter()
                .map(|w| w.radius_m as f64)
                .fold(rf.min(rr), f64::min)
                .max(0.01),
            loop_m: 2.0 * l + std::f64::consts::PI * (rf + rr),
            pitch_m: pitch as f64,
            nodes,
            travel_m: vec![0.0; ts.road_wheels.len()],
            t_front_n: ts.initial_tension_n as f64,
            shape: BeltShape {
                z: vec![0.0; nodes],
                ..Default::default()
            },
            excess_rest_m: 0.0,
            width_m: shape.width as f64,
            rows: vec![[0.0; 2]; nodes],
        };
        let zero = vec![0.0; nodes];
        let wheels = run.wheels(ts);
        run.shape = belt::solve(&BeltLoad {
            length: l,
            q: &zero,
            shear: &zero,
            t_front: run.t_front_n,
            wheels: &wheels,
            cap: run.cap_m,
            start: None,
        });
        run.excess_rest_m = run.shape.excess_m;
        run
    }

    /// The road wheels where they stand now, in the solver's frame (x from the rear end).
    fn wheels(&self, ts: &TrackSystem) -> Vec<Wheel> {
        ts.road_wheels
            .iter()
            .zip(&self.travel_m)
            .map(|(w, &u)| Wheel {
                x: w.x_m as f64 + 0.5 * self.length_m,
                z: -(w.drop_m as f64) + u,
                r: w.radius_m as f64,
            })
            .collect()
    }

    /// The run's node heights for the grid [m] (the chain through its joints when it has
    /// links; `phase`: the belt's travel [m]).
    pub fn profile(&self, phase: f32) -> Vec<f32> {
        let ds = self.length_m / (self.nodes - 1) as f64;
        belt::chain(&self.shape.z, ds, self.pitch_m, -(phase as f64))
            .into_iter()
            .map(|z| z as f32)
            .collect()
    }

    /// Along-run position of each node from the run's centre, forward positive [m].
    pub fn node_x_m(&self) -> Vec<f64> {
        let ds = self.length_m / (self.nodes - 1) as f64;
        (0..self.nodes)
            .map(|i| i as f64 * ds - 0.5 * self.length_m)
            .collect()
    }

    /// The mean pressure on each node's row in the last rows [Pa]: its force over its
    /// area (the end rows are half a spacing long).
    pub fn pressure_pa(&self) -> Vec<f64> {
        let ds = self.length_m / (self.nodes - 1) as f64;
        let n = self.nodes;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let len = if i == 0 || i == n - 1 { 0.5 * ds } else { ds };
                r[0] / (len * self.width_m)
            })
            .collect()
    }

    /// Under each of `ts`'s road wheels: the pressure peak there over the run's mean
    /// pressure, where the last rows' pressure has a local maximum under the wheel (the
    /// highest node within a wheel radius of its axle stands above the nodes at both ends
    /// of that window), else `None`.
    pub fn wheel_peaks(&self, ts: &TrackSystem) -> Vec<Option<f64>> {
        wheel_peaks(&self.pressure_pa(), &self.node_x_m(), ts)
    }

    /// Take the step's rows (`rows`: per node the pressure force and the shear force along
    /// the track [N], rear first) and settle the run under them: its shape, its sprung
    /// wheels' travel (spring and damper over `dt` [s]) and its tension (the stretch the
    /// sag takes up, against the belt's stiffness and the tensioner).
    pub fn update(&mut self, ts: &TrackSystem, rows: &[[f64; 2]], dt: f64) {
        self.rows = rows.to_vec();
        let q: Vec<f64> = rows.iter().map(|r| r[0].max(0.0)).collect();
        let shear: Vec<f64> = rows.iter().map(|r| r[1]).collect();
        let t0 = ts.initial_tension_n as f64;
        // Compliance of the tension against the loop's length: the belt's stretch, and a
        // tensioner's idler travel (two strands on it: a length change dL moves it dL/2,
        // and its spring's force change is shared by the strands).
        // (`stiffness_n = 0`: the tension held at T0, as a source that assumes it constant.)
        let mut compliance = self.loop_m / ts.stiffness_n as f64;
        if ts.tensioner_n_m > 0.0 {
            compliance += 4.0 / ts.tensioner_n_m as f64;
        }
        let prev = self.travel_m.clone();
        let spacing = self.length_m / (ts.road_wheels.len() + 1) as f64;
        for _ in 0..8 {
            let wheels = self.wheels(ts);
            let shape = belt::solve(&BeltLoad {
                length: self.length_m,
                q: &q,
                shear: &shear,
                t_front: self.t_front_n,
                wheels: &wheels,
                cap: self.cap_m,
                start: Some(&self.shape),
            });
            // The tension the run's stretch balances: T = T0 + (excess − excess at rest) /
            // compliance. The excess falls as T rises, about as 1/T² (a parabola's is
            // 8δ²/(3s), δ ∝ 1/T), so f(T) = T − T0 − (excess − rest)/C has the slope
            // f′ ≈ 1 + 2·(excess − rest)/(T·C); one Newton step a solve (within a factor 2),
            // so the tension follows the run's stretch a step behind, as the shape follows
            // the soil. A plain fixed-point step T ← T0 + (excess − rest)/C diverges on a
            // stiff belt.
            let t = self.t_front_n;
            let stretch = (shape.excess_m - self.excess_rest_m).max(0.0);
            let t_new = if compliance.is_finite() {
                let f = t - t0 - stretch / compliance;
                let slope = 1.0 + 2.0 * stretch / (t * compliance);
                (t - f / slope).clamp(0.5 * t, 2.0 * t).max(1e-3 * t0)
            } else {
                t0
            };
            let mut moved = (t_new - self.t_front_n).abs() / t0.max(1.0);
            self.t_front_n = t_new;
            if let Some(s) = ts.suspension {
                // Each sprung wheel: the belt's load against spring, preload and damper,
                // stepped by the stiffness of the spans beside it (the belt stiffens the
                // wheel by about 2T/spacing on each side).
                let (k, c) = (s.k_n_m as f64, s.c_ns_m as f64);
                let stiff = k + c / dt + 4.0 * self.t_front_n / spacing;
                for (i, u) in self.travel_m.iter_mut().enumerate() {
                    let force = s.preload_n as f64 + k * *u + c * (*u - prev[i]) / dt;
                    let next =
                        (*u + (shape.wheel_loads[i] - force) / stiff).clamp(0.0, s.travel_m as f64);
                    moved = moved.max((next - *u).abs() / s.travel_m as f64);
                    *u = next;
                }
            }
            self.shape = shape;
            // Without springs one solve a step; with them, until they settle.
            if ts.suspension.is_none() || moved < 1e-6 {
                break;
            }
        }
    }
}

/// Every track's belt lower run on a vehicle (none without `[vehicle.track_system]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Belts {
    system: Option<TrackSystem>,
    /// Per track, in the scene's order.
    pub runs: Vec<BeltRun>,
    names: Vec<String>,
    /// Each output row's pressure profile per track [kPa] (rows × nodes, in track order).
    pub history: Vec<Vec<Vec<f32>>>,
}

impl Belts {
    /// The belt runs of `v`'s tracks (their contact shapes `shapes`, in track order) on
    /// cells of `cell_m` [m]; a track with a plate pitch is a chain of links that long.
    pub fn new(
        v: &crate::params::VehicleParams,
        shapes: &[crate::footprint::FootprintShape],
        cell_m: f32,
    ) -> Self {
        let Some(ts) = v.track_system.clone() else {
            return Belts::default();
        };
        let runs: Vec<BeltRun> = v
            .tracks
            .iter()
            .zip(shapes)
            .map(|(t, s)| BeltRun::new(&ts, s, t.plate_pitch_m, node_count(s.length, cell_m)))
            .collect();
        Belts {
            history: vec![Vec::new(); runs.len()],
            system: Some(ts),
            runs,
            names: v.tracks.iter().map(|t| t.name.clone()).collect(),
        }
    }

    /// Whether the tracks have belt lower runs.
    pub fn any(&self) -> bool {
        self.system.is_some()
    }

    /// Give each track's body (`bodies`, in track order) its run's current shape;
    /// `phases`: each belt's travel [m].
    pub fn press(
        &self,
        terrain: &mut crate::terrain::Terrain,
        bodies: &[crate::terrain::BodyId],
        phases: &[f32],
    ) -> Result<(), crate::error::Error> {
        for ((run, &id), &phase) in self.runs.iter().zip(bodies).zip(phases) {
            terrain.set_belt(id, &run.profile(phase))?;
        }
        Ok(())
    }

    /// After a committed step of `dt` [s]: settle each run under the rows the step left.
    pub fn settle(
        &mut self,
        terrain: &crate::terrain::Terrain,
        bodies: &[crate::terrain::BodyId],
        dt: f32,
    ) -> Result<(), crate::error::Error> {
        let Some(ts) = &self.system else {
            return Ok(());
        };
        for (run, &id) in self.runs.iter_mut().zip(bodies) {
            if let Some(rows) = terrain.belt_rows(id)? {
                run.update(ts, &rows, dt as f64);
            }
        }
        Ok(())
    }

    /// The time-series columns the runs add: per track the tension where the run leaves
    /// its front wheel, then each road wheel's load and, when sprung, its travel.
    pub fn header(&self) -> Vec<String> {
        let Some(ts) = &self.system else {
            return Vec::new();
        };
        let mut h = Vec::new();
        for name in &self.names {
            h.push(format!("{name}_belt_tension_N"));
            for i in 0..ts.road_wheels.len() {
                h.push(format!("{name}_wheel{}_load_N", i + 1));
            }
            if ts.suspension.is_some() {
                for i in 0..ts.road_wheels.len() {
                    h.push(format!("{name}_wheel{}_travel_m", i + 1));
                }
            }
        }
        h
    }

    /// The tracks' names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The running gear (`None` for rigid runs).
    pub fn system(&self) -> Option<&TrackSystem> {
        self.system.as_ref()
    }

    /// Keep each track's pressure profile now for [`Belts::history`] (at each output row).
    pub fn record(&mut self) {
        for (h, run) in self.history.iter_mut().zip(&self.runs) {
            h.push(
                run.pressure_pa()
                    .iter()
                    .map(|p| (p * 1e-3) as f32)
                    .collect(),
            );
        }
    }

    /// The values of [`Belts::header`]'s columns now.
    pub fn columns(&self) -> Vec<f64> {
        let Some(ts) = &self.system else {
            return Vec::new();
        };
        let mut r = Vec::new();
        for run in &self.runs {
            r.push(run.t_front_n);
            let n = ts.road_wheels.len();
            r.extend((0..n).map(|i| run.shape.wheel_loads.get(i).copied().unwrap_or(0.0)));
            if ts.suspension.is_some() {
                r.extend(run.travel_m.iter().copied());
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn system(suspension: Option<Suspension>, stiffness_n: f32) -> TrackSystem {
        TrackSystem {
            road_wheels: [-0.35f32, 0.0, 0.35]
                .iter()
                .map(|&x_m| RoadWheel {
                    x_m,
                    radius_m: 0.1,
                    drop_m: 0.0,
                })
                .collect(),
            suspension,
            carrier_rollers_x_m: Vec::new(),
            initial_tension_n: 5000.0,
            tensioner_n_m: 0.0,
            stiffness_n,
        }
    }

    fn run(ts: &TrackSystem) -> BeltRun {
        let shape = crate::footprint::FootprintShape {
            r_front: 0.2,
            r_rear: 0.2,
            ..crate::footprint::FootprintShape::plate(1.4, 0.5)
        };
        BeltRun::new(ts, &shape, 0.0, 71)
    }

    /// The peak finder: bumps under the wheels on a rearward rise are peaks; the rise
    /// alone (pressure highest at a window's rear end) has none.
    #[test]
    fn a_peak_under_a_wheel_is_found_and_a_monotone_rise_is_not() {
        let ts = system(None, 1e8);
        let mut r = run(&ts);
        let x = r.node_x_m();
        let n = r.nodes;
        let ds = r.length_m / (n - 1) as f64;
        let area = |i: usize| if i == 0 || i == n - 1 { 0.5 * ds } else { ds } * r.width_m;
        // A rise toward the rear with a bump of 30 % under each wheel.
        let bump = |xi: f64| {
            ts.road_wheels
                .iter()
                .map(|w| 0.3 * (-((xi - w.x_m as f64) / 0.03).powi(2)).exp())
                .sum::<f64>()
        };
        r.rows = (0..n)
            .map(|i| [(1.0 - 0.2 * x[i] + bump(x[i])) * 1e4 * area(i), 0.0])
            .collect();
        let peaks = r.wheel_peaks(&ts);
        assert_eq!(peaks.len(), ts.road_wheels.len());
        assert!(
            peaks.iter().all(|p| p.is_some_and(|v| v > 1.0)),
            "{peaks:?}"
        );
        r.rows = (0..n)
            .map(|i| [(1.0 - 0.2 * x[i]) * 1e4 * area(i), 0.0])
            .collect();
        assert!(r.wheel_peaks(&ts).iter().all(Option::is_none));
    }

    /// Sprung road wheels settle where spring and preload carry the belt's load on them.
    #[test]
    fn sprung_wheels_settle_where_their_springs_carry_the_load() {
        let s = Suspension {
            k_n_m: 2.0e5,
            c_ns_m: 0.0,
            travel_m: 0.05,
            preload_n: 500.0,
        };
        let ts = system(Some(s), 0.0);
        let mut r = run(&ts);
        let rows = vec![[100.0, 0.0]; r.nodes];
        for _ in 0..50 {
            r.update(&ts, &rows, 0.01);
        }
        for (i, u) in r.travel_m.iter().enumerate() {
            let spring = s.preload_n as f64 + s.k_n_m as f64 * u;
            let load = r.shape.wheel_loads[i];
            assert!(*u > 0.0 && *u < 0.05, "wheel {i}: travel {u}");
            assert!(
                (spring - load).abs() < 1e-3 * load,
                "wheel {i}: {spring} vs {load}"
            );
        }
        // A stiffer spring travels less.
        let stiff = Suspension { k_n_m: 2.0e6, ..s };
        let ts2 = system(Some(stiff), 0.0);
        let mut r2 = run(&ts2);
        for _ in 0..50 {
            r2.update(&ts2, &rows, 0.01);
        }
        assert!(r2.travel_m[1] < r.travel_m[1]);
    }

    /// The tension held (stiffness 0) stays at T0; with a stiffness the sag stretches the
    /// belt and the tension rises until the stretch balances it.
    #[test]
    fn the_tension_rises_with_the_stretch_it_balances() {
        let held = system(None, 0.0);
        let mut r = run(&held);
        let rows = vec![[200.0, 0.0]; r.nodes];
        r.update(&held, &rows, 0.01);
        assert_eq!(r.t_front_n, 5000.0);
        let ts = system(None, 1.0e7);
        let mut r = run(&ts);
        for _ in 0..100 {
            r.update(&ts, &rows, 0.01);
        }
        let stretch = r.shape.excess_m - r.excess_rest_m;
        let balance = 5000.0 + stretch * 1.0e7 / r.loop_m;
        assert!(r.t_front_n > 5000.0);
        assert!(
            (r.t_front_n - balance).abs() < 1e-3 * balance,
            "{} vs {balance}",
            r.t_front_n
        );
    }
}
