//! Range checks of every resolved value, run once by [`crate::params::Params::from_scene`]
//! before anything uses them, and the only place a scene's value is checked against its
//! allowed range: resolve calls in here for the few it needs before it can go on (the grid's
//! sizes, a soil's). Errors name the file, the key path and the allowed range. The soils'
//! checks are in [`soil`], the vehicle's in [`vehicle`], what must lie on the terrain in
//! [`placement`].

use std::path::Path;

use super::schema::*;
use super::SceneError;
use crate::params::Params;

mod placement;
mod soil;
mod vehicle;
use placement::{corners, on_terrain, place_path, place_vehicle};
pub(super) use soil::{
    check_layer, check_phi_r_source, check_shear_state, check_soil, ssp_warning,
};
pub use soil::{SSP_PEAK_TOL, SSP_RESIDUAL_TOL};
use vehicle::validate_vehicle;

/// The checker: every failure names `path`.
pub struct Check<'a> {
    /// The scene file.
    pub path: &'a Path,
}

impl Check<'_> {
    /// lo < v ≤ hi (`open_lo`) or lo ≤ v ≤ hi, and finite.
    pub fn range(
        &self,
        key: &str,
        v: f32,
        lo: f32,
        hi: f32,
        open_lo: bool,
    ) -> Result<(), SceneError> {
        let ok = v.is_finite() && (if open_lo { v > lo } else { v >= lo }) && v <= hi;
        if ok {
            return Ok(());
        }
        // No upper bound is written "∞)": the value must still be finite, so "inf]" would
        // read as if inf were allowed.
        let upper = if hi == f32::MAX {
            "∞)".to_string()
        } else {
            format!("{hi}]")
        };
        // A value written finite but beyond f32 (1e39) arrives as inf: say so.
        let value = if v.is_infinite() {
            format!("{v} (infinite, or past f32's ±3.4e38)")
        } else {
            format!("{v}")
        };
        Err(SceneError::Range {
            path: self.path.to_path_buf(),
            key: key.into(),
            value,
            range: format!("{}{lo}, {upper}", if open_lo { "(" } else { "[" }),
        })
    }
    /// v > 0, finite.
    pub fn pos(&self, key: &str, v: f32) -> Result<(), SceneError> {
        self.range(key, v, 0.0, f32::MAX, true)
    }
    /// v ≥ 0, finite.
    pub fn nonneg(&self, key: &str, v: f32) -> Result<(), SceneError> {
        self.range(key, v, 0.0, f32::MAX, false)
    }
    /// A key a model requires.
    pub fn required(&self, key: &str, v: Option<f32>, why: &str) -> Result<f32, SceneError> {
        v.ok_or_else(|| SceneError::Schema {
            path: self.path.to_path_buf(),
            key: key.into(),
            reason: format!("missing; required {why}"),
        })
    }
}

/// How far from the world origin the terrain may reach [m]: positions are f32 on the
/// device, whose spacing at 1e4 m is 1 mm (a tenth of a 1 cm cell).
pub const WORLD_M: f32 = 1.0e4;

/// Each component of `v` in [lo, hi], named `key[i]`.
pub(super) fn each(c: &Check, key: &str, v: &[f32], lo: f32, hi: f32) -> Result<(), SceneError> {
    for (i, x) in v.iter().enumerate() {
        c.range(&format!("{key}[{i}]"), *x, lo, hi, false)?;
    }
    Ok(())
}

/// The grid's sizes, checked first: its cell count is computed from them.
pub(super) fn check_grid_sizes(c: &Check, t: &Terrain) -> Result<(), SceneError> {
    c.range("terrain.cell_m", t.cell_m, 0.0005, 1.0, false)?;
    c.pos("terrain.size_m[0]", t.size_m[0])?;
    c.pos("terrain.size_m[1]", t.size_m[1])
}

/// The report window must hold at least one output row of the run (vehicle runs, whose rows
/// are written every `output.every_s` from t = 0 to `sim.duration_s`).
fn check_window(c: &Check, p: &Params) -> Result<(), SceneError> {
    let k = &p.clock;
    let [w0, w1] = p.report_window_s;
    let every = k.output_every_s as f64;
    let first = ((w0 as f64 - 1e-6) / every).ceil().max(0.0) * every;
    if first > (w1.min(k.duration_s) as f64) + 1e-6 {
        return Err(SceneError::Range {
            path: c.path.to_path_buf(),
            key: "report.window_s".into(),
            value: format!("[{w0}, {w1}]"),
            range: format!(
                "a window holding at least one output row: rows every {} s from 0 to sim.duration_s = {} s (the whole run: [0, {}])",
                k.output_every_s, k.duration_s, k.duration_s
            ),
        });
    }
    Ok(())
}

/// A vehicle run writes a row every round(output.every_s / dt) steps and settles for
/// round(settle_s / dt): both must be whole numbers of steps, or the rows would come at
/// another interval than the one asked for (dt = 8 ms and rows every 0.1 s gave a row every
/// 0.104 s and none at t = 0).
fn check_whole_steps(c: &Check, p: &Params) -> Result<(), SceneError> {
    let k = &p.clock;
    let dt = k.dt_s as f64;
    for (key, v) in [
        ("output.every_s", k.output_every_s),
        ("sim.settle_s", k.settle_s),
    ] {
        let steps = v as f64 / dt;
        if (steps - steps.round()).abs() > 0.01 {
            return Err(SceneError::Range {
                path: c.path.to_path_buf(),
                key: key.into(),
                value: format!("{v}"),
                range: format!(
                    "a whole number of sim.dt_s = {} s steps (this is {steps:.3})",
                    k.dt_s
                ),
            });
        }
    }
    Ok(())
}

/// Check every value of `p` (resolved from `s`) against its allowed range.
pub fn check(p: &Params, s: &Scene) -> Result<(), SceneError> {
    let c = Check { path: &s.source };
    let t = &s.terrain;
    let (nx, ny) = (p.grid.nx as f32, p.grid.ny as f32);
    c.range("terrain.size_m[0]", t.size_m[0], 0.0, 2.0 * WORLD_M, true)?;
    c.range("terrain.size_m[1]", t.size_m[1], 0.0, 2.0 * WORLD_M, true)?;
    if let Some(o) = t.origin_m {
        c.range(
            "terrain.origin_m[0]",
            o[0],
            -WORLD_M,
            WORLD_M - t.size_m[0],
            false,
        )?;
        c.range(
            "terrain.origin_m[1]",
            o[1],
            -WORLD_M,
            WORLD_M - t.size_m[1],
            false,
        )?;
    }
    c.range("terrain.height_m", t.height_m, -WORLD_M, WORLD_M, false)?;
    c.range(
        "terrain.size_m / terrain.cell_m (cells)",
        nx * ny,
        1.0,
        4.0e8,
        false,
    )?;
    c.range("terrain.slope_x_deg", t.slope_x_deg, -60.0, 60.0, false)?;
    c.range("terrain.slope_y_deg", t.slope_y_deg, -60.0, 60.0, false)?;
    // A slope on a flat or heightmap surface would be dropped without a word.
    for (key, v) in [
        ("terrain.slope_x_deg", t.slope_x_deg),
        ("terrain.slope_y_deg", t.slope_y_deg),
    ] {
        if v != 0.0 && t.surface != SurfaceKind::Plane {
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: key.into(),
                reason: format!(
                    "{v}° has no effect unless terrain.surface = \"plane\" (add {})",
                    crate::face::pick(
                        "--set terrain.surface=plane",
                        "Scene.set(\"terrain.surface\", \"plane\")"
                    )
                ),
            });
        }
    }
    if t.heightmap
        .as_ref()
        .is_some_and(|h| h.as_os_str().to_string_lossy().trim().is_empty())
    {
        return Err(SceneError::Schema {
            path: c.path.to_path_buf(),
            key: "terrain.heightmap".into(),
            reason: "empty; a path (relative to the scene file) to a 16-bit grayscale PNG".into(),
        });
    }
    if t.surface == SurfaceKind::Heightmap && t.heightmap.is_none() {
        c.required(
            "terrain.heightmap",
            None,
            "when terrain.surface = \"heightmap\"",
        )?;
    }
    if let Some(scale) = t.heightmap_scale_m {
        c.pos("terrain.heightmap_scale_m", scale)?;
    }
    let k = &p.clock;
    c.range("sim.dt_s", k.dt_s, 1e-6, 0.1, false)?;
    // A terrain alone is stepped by its caller: it has no run to last.
    if p.vehicle.is_some() || p.plate.is_some() || p.rig.is_some() {
        c.pos("sim.duration_s", k.duration_s)?;
    }
    c.nonneg("sim.settle_s", k.settle_s)?;
    if k.start == crate::params::Start::Touching && k.settle_s > 0.0 {
        return Err(SceneError::Schema {
            path: c.path.to_path_buf(),
            key: "sim.settle_s".into(),
            reason: format!(
                "{} s with sim.start = \"touching\" (grouser tips on the surface, driven from t = 0 with no settling); allowed 0, or sim.start = \"settled\"",
                k.settle_s
            ),
        });
    }
    let [w0, w1] = p.report_window_s;
    c.nonneg("report.window_s[0]", w0)?;
    c.range("report.window_s[1]", w1, w0, f32::MAX, false)?;
    if let Some(pl) = &p.plate {
        c.range("plate.length_m", pl.length_m, 0.0, 100.0, true)?;
        c.range("plate.width_m", pl.width_m, 0.0, 100.0, true)?;
        c.range("plate.rate_mps", pl.rate_mps, 0.0, 10.0, true)?;
        if pl.targets_pa.is_empty() {
            return Err(SceneError::Schema {
                path: c.path.to_path_buf(),
                key: "plate.targets_pa".into(),
                reason: "needs at least one target pressure".into(),
            });
        }
        for (i, v) in pl.targets_pa.iter().enumerate() {
            c.range(&format!("plate.targets_pa[{i}]"), *v, 0.0, 1.0e8, false)?;
        }
        c.range("plate.yaw_deg", pl.yaw_deg, -360.0, 360.0, false)?;
        each(&c, "plate.center_m", &pl.center_m, -WORLD_M, WORLD_M)?;
        on_terrain(
            &c,
            p,
            "plate.center_m",
            format!("[{}, {}]", pl.center_m[0], pl.center_m[1]),
            "the plate's corners",
            &corners(
                pl.center_m,
                pl.yaw_deg.to_radians(),
                pl.length_m,
                pl.width_m,
            ),
        )?;
    }
    c.range("output.every_s", k.output_every_s, 0.0, 1.0e4, true)?;
    if let (Some(v), Some(vp)) = (&s.vehicle, &p.vehicle) {
        validate_vehicle(&c, v, vp)?;
        place_vehicle(&c, p, v)?;
        place_path(&c, p, v, vp)?;
        check_whole_steps(&c, p)?;
        check_window(&c, p)?;
    }
    if let Some(r) = &p.rig {
        c.range("rig.length_m", r.length_m, 0.0, 100.0, true)?;
        c.range("rig.width_m", r.width_m, 0.0, 100.0, true)?;
        c.pos("rig.load_n", r.load_n)?;
        c.range("rig.belt_speed_mps", r.belt_speed_mps, 0.0, 50.0, true)?;
        c.range("rig.grouser_h_m", r.grouser_h_m, 0.0, 1.0, false)?;
        c.range("rig.wheel_radius_m", r.wheel_radius_m, 0.0, 5.0, false)?;
        c.range("rig.settle_lengths", r.settle_lengths, 1.05, 100.0, false)?;
        c.range("rig.measure_lengths", r.measure_lengths, 0.0, 100.0, true)?;
    }
    Ok(())
}
