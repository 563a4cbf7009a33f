//! The chassis velocities (linear and angular, world) over one step, implicit in the
//! sideways part of the tracks' shear forces.
//!
//! Why: a track's shear force points against its slip velocity v_s (contact.wgsl), so the
//! part across the track turns with v_s at a rate S/|v_s| (S = Σ|shear force|; about
//! 10⁶ N·s/m per Xia track at 1 % slip). Integrated explicitly that bounds dt by
//! 2m/(S/|v_s|), a few ms: beyond it the chassis chatters sideways and in yaw every other
//! step (a Coulomb-friction two-cycle of amplitude dt·S/2m, which a linearised implicit
//! step does not remove either) and the chatter biases the mean slips. The same lateral
//! forces act a CG height below the chassis, so roll is as stiff (roll inertia is small).
//!
//! Here each track's shear force is modelled over the step as f_k = −S_k·v_s/|v_s|, with
//! the grid's S_k (`Wrench::shear_force`) acting at the grid's shear centroid
//! (`shear_moment / shear_force` along the track), and only its slip across the track
//! taken at the step's end: the step solves
//! M·u = M·u_explicit + dt·Σ_k c_k·ŷ_k·(f_k(v_k + ŷ_k·c_k·u) − f_k(v_k)),
//! u = (Δv, Δω) the increments, ŷ_k the track's lateral axis and c_k = (ŷ_k, r_k × ŷ_k) the
//! map from u to the lateral velocity of the centroid at r_k from the CG. Along the track the shear force follows j, which the grid
//! integrates from the slip (a spring, not a friction: stable far beyond these steps, and
//! an implicit share of it here would lag the grid's j by a step). At u = 0 the model adds
//! nothing, so a steady state is the grid's own at any dt. The equation is the gradient
//! of a strictly convex function (M plus a friction potential), so Newton's method with
//! a backtracking line search converges from u = 0.

use glam::{DMat3, DVec3};

/// Slip speed that regularises |v_s| at rest [m/s]: the shear force's direction is
/// undefined there, and below this speed it turns smoothly.
pub const SLIP_EPS_MPS: f64 = 1.0e-5;

/// Six generalised velocities: (vx, vy, vz, ωx, ωy, ωz), world.
pub type V6 = [f64; 6];

/// One track's shear force model for the step.
#[derive(Clone, Copy, Debug)]
pub struct TrackShear {
    /// Slip velocity at the shear centroid at the step's start (world) [m/s]: the track's
    /// velocity there minus the belt's.
    pub vs0: DVec3,
    /// Shear centroid minus the chassis CG (world) [m].
    pub rel: DVec3,
    /// The track's lateral unit vector (world).
    pub lateral: DVec3,
    /// Σ |shear force| [N].
    pub force: f64,
}

fn dot6(a: &V6, b: &V6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl TrackShear {
    /// The map from u to the centroid's lateral velocity change.
    fn c(&self) -> V6 {
        let l = self.lateral;
        let rl = self.rel.cross(l);
        [l.x, l.y, l.z, rl.x, rl.y, rl.z]
    }

    fn vs(&self, u: &V6) -> DVec3 {
        self.vs0 + self.lateral * dot6(&self.c(), u)
    }

    fn sigma(vs: DVec3) -> f64 {
        (vs.length_squared() + SLIP_EPS_MPS * SLIP_EPS_MPS).sqrt()
    }

    /// The friction potential S·|v_s| (its gradient in v_s is −f).
    fn potential(&self, u: &V6) -> f64 {
        self.force * Self::sigma(self.vs(u))
    }

    /// The lateral component of the modelled shear force at u [N].
    fn lateral_force(&self, u: &V6) -> f64 {
        let vs = self.vs(u);
        -vs.dot(self.lateral) * (self.force / Self::sigma(vs))
    }
}

/// The velocity increments of one step (world, `V6`): `u_explicit` are the explicit ones
/// (all forces at the step's start, dt·M⁻¹·F); the mass matrix is diag(m, m, m) and the
/// world inertia tensor `inertia`.
pub fn increments(mass: f64, inertia: DMat3, u_explicit: V6, dt: f64, tracks: &[TrackShear]) -> V6 {
    if tracks.is_empty() {
        return u_explicit;
    }
    let mut m = [[0.0f64; 6]; 6];
    for (i, row) in m.iter_mut().enumerate().take(3) {
        row[i] = mass;
    }
    for r in 0..3 {
        for c in 0..3 {
            m[3 + r][3 + c] = inertia.col(c)[r];
        }
    }
    let mul = |a: &[[f64; 6]; 6], x: &V6| -> V6 { std::array::from_fn(|i| dot6(&a[i], x)) };
    let mue = mul(&m, &u_explicit);
    let cs: Vec<V6> = tracks.iter().map(|t| t.c()).collect();
    // b = M·u_e − dt·Σ c_k·f_k(0).
    let mut b = mue;
    for (t, c) in tracks.iter().zip(&cs) {
        let f0 = t.lateral_force(&[0.0; 6]);
        for i in 0..6 {
            b[i] -= dt * c[i] * f0;
        }
    }
    let phi = |u: &V6| {
        0.5 * dot6(u, &mul(&m, u)) - dot6(u, &b)
            + dt * tracks.iter().map(|t| t.potential(u)).sum::<f64>()
    };
    let mut u = [0.0f64; 6];
    let mut val = phi(&u);
    for _ in 0..50 {
        let mu = mul(&m, &u);
        let mut g: V6 = std::array::from_fn(|i| mu[i] - b[i]);
        let mut h = m;
        for (t, c) in tracks.iter().zip(&cs) {
            let vs = t.vs(&u);
            let s = TrackShear::sigma(vs);
            let nl = vs.dot(t.lateral) / s;
            // ∂(S·v_s/σ)/∂v_s = (S/σ)(I − n̂n̂ᵀ), taken across the track.
            let hl = t.force / s * (1.0 - nl * nl);
            for i in 0..6 {
                g[i] += dt * c[i] * t.force * nl;
                for j in 0..6 {
                    h[i][j] += dt * hl * c[i] * c[j];
                }
            }
        }
        let Some(d) = solve_spd(h, g) else { break };
        let step: V6 = std::array::from_fn(|i| -d[i]);
        let slope = dot6(&g, &step);
        // Not a descent direction (or NaN): nothing left to gain.
        if slope.is_nan() || slope >= 0.0 {
            break;
        }
        let mut a = 1.0;
        let at = |a: f64| -> V6 { std::array::from_fn(|i| u[i] + a * step[i]) };
        let mut next = phi(&at(a));
        while next > val + 1e-4 * a * slope && a > 1e-6 {
            a *= 0.5;
            next = phi(&at(a));
        }
        u = at(a);
        val = next;
        // Converged to well below f32 velocities.
        if step.iter().all(|x| (x * a).abs() < 1e-12) {
            break;
        }
    }
    u
}

/// Solve H·x = g for a symmetric positive definite H (Cholesky); `None` if it is not.
fn solve_spd(h: [[f64; 6]; 6], g: V6) -> Option<V6> {
    let mut l = [[0.0f64; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let s: f64 = h[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s.is_nan() || s <= 0.0 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0f64; 6];
    for i in 0..6 {
        y[i] = (g[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = [0.0f64; 6];
    for i in (0..6).rev() {
        x[i] = (y[i] - (i + 1..6).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: f64 = 7000.0;

    fn inertia() -> DMat3 {
        DMat3::from_diagonal(DVec3::new(7583.0, 26250.0, 23333.0))
    }

    fn track(vs0: DVec3, rel: DVec3, force: f64) -> TrackShear {
        TrackShear {
            vs0,
            rel,
            lateral: DVec3::Y,
            force,
        }
    }

    /// The solution satisfies the implicit equation it stands for.
    #[test]
    fn solves_the_implicit_equation() {
        let ts = [
            track(
                DVec3::new(-0.004, 0.003, 0.0),
                DVec3::new(1.1, 0.8, -1.0),
                4000.0,
            ),
            track(
                DVec3::new(-0.006, -0.002, 0.0),
                DVec3::new(-1.1, -0.8, -1.0),
                3000.0,
            ),
        ];
        let (dt, ue) = (0.012, [0.001, -0.01, 0.0005, 0.003, -0.001, 0.002]);
        let u = increments(M, inertia(), ue, dt, &ts);
        let i = inertia();
        let mass = |x: &V6| -> V6 {
            let w = i * DVec3::new(x[3], x[4], x[5]);
            [M * x[0], M * x[1], M * x[2], w.x, w.y, w.z]
        };
        let mut rhs = mass(&ue);
        for t in &ts {
            let df = t.lateral_force(&u) - t.lateral_force(&[0.0; 6]);
            let c = t.c();
            for k in 0..6 {
                rhs[k] += c[k] * df * dt;
            }
        }
        let lhs = mass(&u);
        for k in 0..6 {
            assert!((lhs[k] - rhs[k]).abs() < 1e-9, "{k}: {lhs:?} vs {rhs:?}");
        }
        // Along the tracks (x here) and vertically nothing is implicit.
        assert!((u[0] - ue[0]).abs() < 1e-15 && (u[2] - ue[2]).abs() < 1e-15);
    }

    /// A sideways velocity against a track's Coulomb-like shear force: explicitly it
    /// overshoots every step (the two-cycle), implicitly it comes to rest and stays there.
    #[test]
    fn sideways_chatter_is_removed() {
        let s = 16_000.0;
        let dt = 0.012;
        let mut vy = 0.0137;
        for _ in 0..20 {
            let ts = [track(DVec3::new(-0.004, vy, 0.0), DVec3::ZERO, s)];
            let f = ts[0].lateral_force(&[0.0; 6]);
            let ue = [0.0, f * dt / M, 0.0, 0.0, 0.0, 0.0];
            vy += increments(M, inertia(), ue, dt, &ts)[1];
        }
        assert!(vy.abs() < 1e-6, "vy = {vy}");
        let mut ve = 0.0137f64;
        let mut flips = 0;
        for _ in 0..20 {
            let f = -s * ve / (ve * ve + 0.004 * 0.004).sqrt();
            let next = ve + f * dt / M;
            flips += (next.signum() != ve.signum()) as u32;
            ve = next;
        }
        assert!(flips >= 19, "explicit flips {flips}");
    }

    /// Roll: the same lateral force acts a CG height below the chassis. A sideways slip
    /// of the contact (from vy and the roll rate) that the explicit step flips every step
    /// (roll inertia is small) comes to rest.
    #[test]
    fn roll_chatter_is_removed() {
        let s = 16_000.0;
        let dt = 0.012;
        let rel = DVec3::new(0.0, 0.0, -1.0);
        let step = |vy: f64, wx: f64, implicit: bool| -> (f64, f64) {
            // Lateral velocity at the track: vy + (ω × r)·ŷ = vy + ωx.
            let ts = [track(DVec3::new(-0.004, vy + wx, 0.0), rel, s)];
            let f = ts[0].lateral_force(&[0.0; 6]);
            let torque_x = rel.cross(DVec3::Y * f).x;
            let ue = [0.0, f * dt / M, 0.0, torque_x * dt / 7583.0, 0.0, 0.0];
            let u = if implicit {
                increments(M, inertia(), ue, dt, &ts)
            } else {
                ue
            };
            (vy + u[1], wx + u[3])
        };
        let (mut vy, mut wx) = (0.0, 0.01);
        for _ in 0..30 {
            (vy, wx) = step(vy, wx, true);
        }
        assert!((vy + wx).abs() < 1e-6, "lateral slip {}", vy + wx);
        let (mut vy, mut wx) = (0.0, 0.01);
        let mut flips = 0;
        for _ in 0..30 {
            let before = vy + wx;
            (vy, wx) = step(vy, wx, false);
            flips += ((vy + wx).signum() != before.signum()) as u32;
        }
        assert!(flips >= 29, "explicit flips {flips}");
    }

    /// No shear: the explicit increments pass through.
    #[test]
    fn no_tracks_no_change() {
        let ue = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        assert_eq!(increments(1.0, DMat3::IDENTITY, ue, 0.01, &[]), ue);
    }

    /// The Cholesky solve against a known system.
    #[test]
    fn spd_solve() {
        let mut h: [[f64; 6]; 6] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                if i == j {
                    4.0
                } else {
                    1.0 / (1.0 + (i + j) as f64)
                }
            })
        });
        let x = [1.0, -2.0, 3.0, -4.0, 5.0, -6.0];
        let g: V6 = std::array::from_fn(|i| dot6(&h[i], &x));
        let y = solve_spd(h, g).unwrap();
        for k in 0..6 {
            assert!((x[k] - y[k]).abs() < 1e-12);
        }
        h[0][0] = -1.0;
        assert!(solve_spd(h, g).is_none());
    }
}
