//! What must lie on the terrain: a plate's corners, every track's lower-run corners at the
//! vehicle's start, and along its path.

use super::Check;
use crate::params::Params;
use crate::scene::schema::*;
use crate::scene::SceneError;

/// The terrain's extent [x0, x1, y0, y1] [m].
fn terrain_rect(p: &Params) -> [f32; 4] {
    let g = &p.grid;
    [
        g.x0,
        g.x0 + g.nx as f32 * g.cell_m,
        g.y0,
        g.y0 + g.ny as f32 * g.cell_m,
    ]
}

/// Every point of `pts` must lie on the terrain: else `key = value` is out of range, the
/// allowed range naming the terrain's extent and what had to fit.
pub(super) fn on_terrain(
    c: &Check,
    p: &Params,
    key: &str,
    value: String,
    what: &str,
    pts: &[[f32; 2]],
) -> Result<(), SceneError> {
    let [x0, x1, y0, y1] = terrain_rect(p);
    let inside = |q: &[f32; 2]| {
        q[0].is_finite() && q[1].is_finite() && q[0] >= x0 && q[0] <= x1 && q[1] >= y0 && q[1] <= y1
    };
    if let Some(q) = pts.iter().find(|q| !inside(q)) {
        let [ex0, ex1, ey0, ey1] = p.grid.extent_shown();
        return Err(SceneError::Range {
            path: c.path.to_path_buf(),
            key: key.into(),
            value,
            range: format!(
                "{what} inside the terrain x ∈ [{ex0}, {ex1}], y ∈ [{ey0}, {ey1}] m (one is at ({}, {}))",
                crate::grid::shown(q[0] as f64),
                crate::grid::shown(q[1] as f64)
            ),
        });
    }
    Ok(())
}

/// Corners of a `len` × `wid` rectangle centred at `c`, turned by `yaw` [rad].
pub(super) fn corners(c: [f32; 2], yaw: f32, len: f32, wid: f32) -> [[f32; 2]; 4] {
    let (s, co) = yaw.sin_cos();
    let mut out = [[0.0; 2]; 4];
    for (k, (a, b)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .enumerate()
    {
        let (dx, dy) = (a * 0.5 * len, b * 0.5 * wid);
        out[k] = [c[0] + dx * co - dy * s, c[1] + dx * s + dy * co];
    }
    out
}

/// Every track's lower-run corners with the CG at `at`, heading `yaw` [rad].
fn track_corners(v: &VehicleSpec, at: [f32; 2], yaw: f32) -> Vec<[f32; 2]> {
    let (s, co) = yaw.sin_cos();
    let mut pts = Vec::new();
    for t in &v.tracks {
        let [mx, my, _] = t.mount_m;
        let centre = [at[0] + mx * co - my * s, at[1] + mx * s + my * co];
        pts.extend(corners(centre, yaw, t.length_m, t.width_m));
    }
    pts
}

/// A path's vehicle must stay on the terrain: at every point of the path (the lanes' turns
/// included, as `Path` builds them), with the heading of the segment it starts or ends,
/// every track's corners lie on the terrain; where the driver turns in place, at every
/// heading. Found only when a track left the terrain, such a path failed tens of seconds
/// into the run.
pub(super) fn place_path(
    c: &Check,
    p: &Params,
    v: &VehicleSpec,
    vp: &crate::params::VehicleParams,
) -> Result<(), SceneError> {
    let Some(pp) = &vp.path else { return Ok(()) };
    let path = crate::path::Path::new(pp);
    let key = match pp.route {
        crate::params::Route::Waypoints(_) => "vehicle.path.waypoints",
        crate::params::Route::Lanes(_) => "vehicle.path.lanes",
    };
    let pts = &path.points;
    for (i, q) in pts.iter().enumerate() {
        let mut headings = Vec::new();
        for (a, b) in [(i.wrapping_sub(1), i), (i, i + 1)] {
            if let (Some(a), Some(b)) = (pts.get(a), pts.get(b)) {
                let d = *b - *a;
                if d.length() > 1e-6 {
                    headings.push(d.y.atan2(d.x));
                }
            }
        }
        if path.pivots.contains(&i) {
            headings.extend((0..16).map(|k| k as f32 * std::f32::consts::TAU / 16.0));
        }
        for yaw in headings {
            on_terrain(
                c,
                p,
                key,
                format!("a path point at ({:.2}, {:.2})", q.x, q.y),
                "every track's lower-run corners along the path (its turns included)",
                &track_corners(v, [q.x, q.y], yaw),
            )?;
        }
    }
    Ok(())
}

pub(super) fn place_vehicle(c: &Check, p: &Params, v: &VehicleSpec) -> Result<(), SceneError> {
    let pts = track_corners(v, v.start_m, v.start_yaw_deg.to_radians());
    on_terrain(
        c,
        p,
        "vehicle.start_m",
        format!("[{}, {}]", v.start_m[0], v.start_m[1]),
        "every track's lower-run corners (with vehicle.start_yaw_deg and the tracks' mount_m)",
        &pts,
    )
}
