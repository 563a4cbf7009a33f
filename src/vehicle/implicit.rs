//! The chassis velocities (linear and angular, world) over one step, implicit in the
//! tracks' shear forces.
//!
//! Why: a cell's shear stress is a state that moves elastically with the slip (stiffness
//! k_e, docs/physics.md, "Shear as a state") and yields onto its envelope. Over a step the
//! force the grid returns depends on the velocity the step starts with, through the
//! displacement v_s·dt; a velocity change u changes it by −D·u, D the within-step
//! derivative the grid reduces per track along and across it (`Wrench::dfdv_along`,
//! `Wrench::dfdv_across`: Σ area·∂τ/∂v, k_e·dt plus the damping on the elastic branch,
//! the envelope's slope or the yield surface's curvature where it yields). Taken
//! explicitly the elastic branch is a spring between the soil and the chassis whose period
//! bounds dt; here the step solves
//! (M + dt·Σ_k D_k·c_k·c_kᵀ)·u = M·u_explicit,
//! c_k = (ê_k, r_k × ê_k) the map from u to the velocity of track k's centre along ê_k (its
//! forward or its lateral axis), r_k from the CG: a linear solve, and at u = 0 it adds
//! nothing, so a steady state is the grid's own at any dt. The matrix is M plus a sum of
//! positive semi-definite terms, so Cholesky always succeeds.

use glam::{DMat3, DVec3};

/// Six generalised velocities: (vx, vy, vz, ωx, ωy, ωz), world.
pub type V6 = [f64; 6];

/// One track's shear stiffness for the step.
#[derive(Clone, Copy, Debug)]
pub struct TrackShear {
    /// The track centre minus the chassis CG (world) [m].
    pub rel: DVec3,
    /// The track's forward unit vector (world).
    pub forward: DVec3,
    /// The track's lateral unit vector (world).
    pub lateral: DVec3,
    /// −∂(shear force along the track)/∂(velocity along it) within the step [N·s/m].
    pub along: f64,
    /// The same across the track [N·s/m].
    pub across: f64,
}

fn dot6(a: &V6, b: &V6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The map from u to the velocity of a point at `rel` from the CG along `axis`.
fn map(rel: DVec3, axis: DVec3) -> V6 {
    let r = rel.cross(axis);
    [axis.x, axis.y, axis.z, r.x, r.y, r.z]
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
    let b: V6 = std::array::from_fn(|i| dot6(&m[i], &u_explicit));
    let mut h = m;
    for t in tracks {
        for (axis, d) in [(t.forward, t.along), (t.lateral, t.across)] {
            let c = map(t.rel, axis);
            let d = d.max(0.0) * dt;
            for i in 0..6 {
                for j in 0..6 {
                    h[i][j] += d * c[i] * c[j];
                }
            }
        }
    }
    solve_spd(h, b).unwrap_or(u_explicit)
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

    fn track(rel: DVec3, along: f64, across: f64) -> TrackShear {
        TrackShear {
            rel,
            forward: DVec3::X,
            lateral: DVec3::Y,
            along,
            across,
        }
    }

    /// The solution satisfies the implicit equation it stands for.
    #[test]
    fn solves_the_implicit_equation() {
        let ts = [
            track(DVec3::new(1.1, 0.8, -1.0), 4.0e5, 6.0e5),
            track(DVec3::new(-1.1, -0.8, -1.0), 3.0e5, 2.0e5),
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
            for (axis, d) in [(t.forward, t.along), (t.lateral, t.across)] {
                let c = map(t.rel, axis);
                let dv = dot6(&c, &u);
                for k in 0..6 {
                    rhs[k] -= c[k] * d * dv * dt;
                }
            }
        }
        let lhs = mass(&u);
        for k in 0..6 {
            assert!((lhs[k] - rhs[k]).abs() < 1e-9, "{k}: {lhs:?} vs {rhs:?}");
        }
    }

    /// A mass on the elastic branch of its tracks (stiffness K, the grid's force −K·x with x
    /// advanced by the step's starting velocity, D = K·dt within the step): explicitly past
    /// ω·dt = 2 it grows without bound, implicitly it stays within twice its start.
    #[test]
    fn a_stiff_elastic_branch_stays_bounded() {
        let k = 1.0e8;
        let dt = 0.02;
        assert!((k / M).sqrt() * dt > 2.0);
        let run = |implicit: bool| -> f64 {
            let (mut x, mut v) = (0.0f64, 0.01f64);
            let mut most = 0.0f64;
            for _ in 0..200 {
                x += v * dt;
                let f = -k * x;
                let ue = [f * dt / M, 0.0, 0.0, 0.0, 0.0, 0.0];
                let u = if implicit {
                    increments(M, inertia(), ue, dt, &[track(DVec3::ZERO, k * dt, 0.0)])
                } else {
                    ue
                };
                v += u[0];
                most = most.max(v.abs());
            }
            most
        };
        assert!(run(true) <= 0.02, "implicit {}", run(true));
        assert!(run(false) > 1.0, "explicit {}", run(false));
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
