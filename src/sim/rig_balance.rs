//! The rig's equilibrium: the track's height (and pitch) at which the soil carries the load
//! and the pitching moment about the centre vanishes, by Newton with Broyden updates and a
//! backtracking line search (docs/physics.md, "The thrust–slip rig").

use glam::Vec3;

use crate::error::Error;
use crate::footprint::FootprintPose;
use crate::params::RigParams;
use crate::terrain::{BodyId, Terrain};
use crate::wrench::Wrench;

/// Tries within this pitch [rad] bound the same height bracket.
const PITCH_SAME: f32 = 1e-5;

/// The heights known to give too much (`lo`) and too little (`up`) vertical force at one
/// pitch: the root lies between.
struct Bracket {
    lo: f32,
    up: f32,
    pitch: f32,
}

impl Bracket {
    fn bound(&mut self, st: State, r0: f32) {
        if (st.pitch - self.pitch).abs() > PITCH_SAME {
            *self = Bracket {
                lo: f32::NEG_INFINITY,
                up: f32::INFINITY,
                pitch: st.pitch,
            };
        }
        if r0 > 0.0 {
            self.lo = self.lo.max(st.cz);
        } else {
            self.up = self.up.min(st.cz);
        }
        if self.lo >= self.up {
            // A kink or noise crossed it: keep only this try.
            (self.lo, self.up) = if r0 > 0.0 {
                (st.cz, f32::INFINITY)
            } else {
                (f32::NEG_INFINITY, st.cz)
            };
        }
    }
    fn inside(&self, cz: f32) -> bool {
        cz > self.lo && cz < self.up
    }
    fn closed(&self) -> bool {
        self.lo.is_finite() && self.up.is_finite()
    }
}

/// The residual, as a share of the load, within which the rig's best state is kept when
/// the tries run out (the vertical force, and the pitch moment over half the length) [-].
pub const LOOSE_TOL: f32 = 2e-3;

/// Pitches [rad] this close with pitch moments of opposite sign (and the vertical force
/// within [`LOOSE_TOL`]) bracket the equilibrium at a jump of the moment: a belt's links and
/// wheels make the grid's moment jump by more than the loose tolerance as one row of cells
/// changes, so no pitch zeroes it.
pub const PITCH_JUMP: f32 = 1e-4;

/// The tries with the smallest pitch moment of each sign whose vertical force is within
/// the loose tolerance: [positive, negative].
#[derive(Default)]
struct Jump([Option<(State, Wrench, [f32; 2])>; 2]);

impl Jump {
    fn note(&mut self, st: State, wr: Wrench, r: [f32; 2], loose: f32) {
        if r[0].abs() > loose || r[1] == 0.0 {
            return;
        }
        let side = &mut self.0[(r[1] < 0.0) as usize];
        if side.as_ref().is_none_or(|s| r[1].abs() < s.2[1].abs()) {
            *side = Some((st, wr, r));
        }
    }

    /// The side nearer zero when the two sides lie within [`PITCH_JUMP`] of each other.
    fn closed(&self) -> Option<(State, Wrench, [f32; 2])> {
        let [Some(a), Some(b)] = &self.0 else {
            return None;
        };
        ((a.0.pitch - b.0.pitch).abs() <= PITCH_JUMP).then(|| {
            if a.2[1].abs() <= b.2[1].abs() {
                *a
            } else {
                *b
            }
        })
    }
}

pub(super) struct Track<'a> {
    pub(super) spec: &'a RigParams,
    /// The rig's contact body on the terrain.
    pub(super) body: BodyId,
    pub(super) v: f32,
    pub(super) slip: f32,
    pub(super) y: f32,
    pub(super) surface_z: f32,
    /// Time step of the evaluations [s] (0: the static press at the start).
    pub(super) dt: f32,
}

/// Rig state: height of the track centre and pitch (nose up > 0).
#[derive(Clone, Copy, Debug)]
pub(super) struct State {
    pub(super) cz: f32,
    pub(super) pitch: f32,
}

impl Track<'_> {
    fn pose(&self, x_center: f32, st: State) -> FootprintPose {
        FootprintPose {
            center: Vec3::new(x_center, self.y, st.cz),
            pitch: st.pitch,
            velocity: Vec3::new(self.v * (1.0 - self.slip), 0.0, 0.0),
            v_belt: self.v,
            slip: self.slip,
            ..Default::default()
        }
    }

    fn eval(&self, terrain: &mut Terrain, x: f32, st: State) -> Result<(Wrench, [f32; 2]), Error> {
        terrain.set_state(self.body, self.pose(x, st))?;
        let w = terrain.evaluate(self.dt)?[0];
        // Residuals: vertical force minus the load, and the pitch moment about the centre
        // (where the load acts), scaled to a force by the half length.
        let r = [
            w.force.z - self.spec.load_n,
            w.moment.y / (0.5 * self.spec.length_m),
        ];
        Ok((w, r))
    }

    fn jacobian(
        &self,
        terrain: &mut Terrain,
        x: f32,
        st: State,
        r: [f32; 2],
    ) -> Result<[[f32; 2]; 2], Error> {
        let dz = 1e-4f32.max(1e-3 * (self.surface_z - st.cz).abs());
        let (_, rz) = self.eval(
            terrain,
            x,
            State {
                cz: st.cz + dz,
                ..st
            },
        )?;
        let mut j = [[(rz[0] - r[0]) / dz, 0.0], [(rz[1] - r[1]) / dz, 0.0]];
        if self.spec.pitch_free {
            let dp = dz / (0.5 * self.spec.length_m);
            let (_, rp) = self.eval(
                terrain,
                x,
                State {
                    pitch: st.pitch + dp,
                    ..st
                },
            )?;
            j[0][1] = (rp[0] - r[0]) / dp;
            j[1][1] = (rp[1] - r[1]) / dp;
        }
        Ok(j)
    }

    /// Find the state at which the soil carries the load (and, with a free pitch, at which
    /// the pitch moment about the centre vanishes): Newton with Broyden updates and a
    /// backtracking line search on |r|², the Jacobian re-measured by finite differences
    /// when a step fails to reduce |r|² or progress stalls. A step may at most double the
    /// track's sinkage (or move it by 2 % of its length), so a soft law (n > 1, no
    /// stiffness at the surface) still reaches a deep equilibrium within the iterations.
    ///
    /// The height is also kept in a bracket: every try with too little vertical force
    /// bounds the root from above, every one with too much from below. A Newton step that
    /// leaves the bracket is replaced by its midpoint, so a concave law (n < 1, whose Newton
    /// steps from deep overshoot above the surface) and a force with kinks (a rounded end's
    /// cells entering, reload meeting virgin loading) still close in. Off the soil the
    /// sinkage doubles per try from 0.1 mm. When the tries run out, the best state is kept
    /// if its residuals are within [`LOOSE_TOL`] of the load (the grid's force moves in
    /// steps as cells enter); otherwise the error names the residual that missed.
    pub(super) fn balance(
        &self,
        terrain: &mut Terrain,
        x: f32,
        mut st: State,
        jac: &mut Option<[[f32; 2]; 2]>,
    ) -> Result<(State, Wrench), Error> {
        let w = self.spec.load_n;
        let tol = 1e-4 * w;
        let (mut wr, mut r) = self.eval(terrain, x, st)?;
        let free = self.spec.pitch_free;
        let loose = LOOSE_TOL * w;
        let mut jump = Jump::default();
        jump.note(st, wr, r, loose);
        let done = |r: &[f32; 2]| r[0].abs() <= tol && (!free || r[1].abs() <= tol);
        let merit = |r: &[f32; 2]| {
            let (a, b) = (r[0] as f64, if free { r[1] as f64 } else { 0.0 });
            a * a + b * b
        };
        let cap_z = 0.02 * self.spec.length_m.max(0.1);
        // Bracket on the height at one pitch: the root lies in (lo, up). A try at another
        // pitch (by more than PITCH_SAME) starts it again from that try: the vertical force
        // at a height depends on the pitch, so only tries at one pitch bound it.
        let mut bracket = Bracket {
            lo: f32::NEG_INFINITY,
            up: f32::INFINITY,
            pitch: st.pitch,
        };
        bracket.bound(st, r[0]);
        let mut best = (merit(&r), st, wr, r);
        let mut fresh = false;
        for it in 0..80 {
            if done(&r) {
                return Ok((st, wr));
            }
            if jac.is_none()
                || it % 12 == 11
                || r[0] > 0.5 * w && jac.is_some_and(|j| j[0][0] >= 0.0)
            {
                // Off the surface the soil gives no stiffness: sink further until it does.
                if wr.cells == 0.0 {
                    let s = (self.surface_z - st.cz).max(0.0);
                    st.cz = self.surface_z - (2.0 * s).max(1e-4);
                    (wr, r) = self.eval(terrain, x, st)?;
                    bracket.bound(st, r[0]);
                    continue;
                }
                *jac = Some(self.jacobian(terrain, x, st, r)?);
                fresh = true;
            }
            let j = jac.expect("set above");
            let (dz, dp) = if free {
                let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
                if det.abs() < 1e-12 {
                    *jac = None;
                    continue;
                }
                (
                    (-r[0] * j[1][1] + r[1] * j[0][1]) / det,
                    (-r[1] * j[0][0] + r[0] * j[1][0]) / det,
                )
            } else {
                if j[0][0].abs() < 1e-12 {
                    *jac = None;
                    continue;
                }
                (-r[0] / j[0][0], 0.0)
            };
            let cap = cap_z.max(self.surface_z - st.cz);
            let (mut dz, mut dp) = (dz.clamp(-cap, cap), dp.clamp(-0.05, 0.05));
            let bisect = (st.pitch + dp - bracket.pitch).abs() <= PITCH_SAME
                && !bracket.inside(st.cz + dz)
                && bracket.closed();
            if bisect {
                dz = 0.5 * (bracket.lo + bracket.up) - st.cz;
            }
            let m0 = merit(&r);
            let mut trial = None;
            for _ in 0..6 {
                let next = State {
                    cz: st.cz + dz,
                    pitch: st.pitch + dp,
                };
                let (wn, rn) = self.eval(terrain, x, next)?;
                bracket.bound(next, rn[0]);
                jump.note(next, wn, rn, loose);
                let better = merit(&rn) < m0;
                trial = Some((next, wn, rn, dz, dp));
                // A bisection step is taken whatever it does to |r|²: the bracket shrinks.
                if better || !fresh || bisect {
                    break;
                }
                dz *= 0.5;
                dp *= 0.5;
            }
            let (next, wn, rn, dz, dp) = trial.expect("at least one trial");
            if merit(&rn) < best.0 {
                best = (merit(&rn), next, wn, rn);
            }
            if merit(&rn) >= m0 && !fresh && !bisect {
                // The updated Jacobian has gone stale: measure it again and retry.
                *jac = Some(self.jacobian(terrain, x, st, r)?);
                fresh = true;
                continue;
            }
            fresh = false;
            // Broyden update of the Jacobian with the step just taken.
            let dx = [dz, dp];
            let dr = [rn[0] - r[0], rn[1] - r[1]];
            let n2 = dz * dz + dp * dp;
            if n2 > 0.0 {
                let mut jn = j;
                for (row, &dri) in dr.iter().enumerate() {
                    let pred = j[row][0] * dx[0] + j[row][1] * dx[1];
                    for col in 0..2 {
                        jn[row][col] += (dri - pred) * dx[col] / n2;
                    }
                }
                *jac = Some(jn);
            }
            st = next;
            wr = wn;
            r = rn;
        }
        let (_, bst, bwr, br) = best;
        if br[0].abs() <= loose && (!free || br[1].abs() <= loose) {
            return Ok((bst, bwr));
        }
        if let Some((jst, jwr, _)) = jump.closed().filter(|_| free) {
            return Ok((jst, jwr));
        }
        let (st, wr) = (bst, bwr);
        let arm = 0.5 * self.spec.length_m;
        let mut miss = Vec::new();
        if br[0].abs() > loose {
            miss.push(format!(
                "the vertical force missed the load by {:.1} N",
                br[0]
            ));
        }
        if free && br[1].abs() > loose {
            miss.push(format!("the pitch moment stayed at {:.1} N·m", br[1] * arm));
        }
        Err(Error::NoEquilibrium {
            miss: format!(
                "{}, allowed {:.1} N and {:.1} N·m ({} % of the load, over half the length for the moment)",
                miss.join(" and "),
                loose,
                loose * arm,
                100.0 * LOOSE_TOL
            ),
            load_n: w,
            x_m: x,
            force_n: wr.force.z,
            moment_nm: wr.moment.y,
            sinkage_m: self.surface_z - st.cz,
            pitch_deg: st.pitch.to_degrees(),
        })
    }
}
