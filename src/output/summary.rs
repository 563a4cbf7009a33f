//! `summary.json`: what ran where, how long it took, and per command its results (docs/guide.md).

use std::path::Path;

use serde_json::{json, Value};

use super::{decimal, write_atomic};
use crate::error::Error;
use crate::sim::{Body, Simulation};

/// The fields every command's summary has: scene, status, adapter, grid, steps, times,
/// provenance, and `notes` (the scene's warnings, [`crate::params::Params::warnings`]; a
/// run adds its own after them).
pub fn base(sim: &Simulation, wall_s: f64) -> Value {
    let g = sim.grid().spec();
    let p = sim.params();
    json!({
        "scene": p.name,
        "status": sim.status(),
        "adapter": sim.backend_info(),
        "grid": { "nx": g.nx, "ny": g.ny, "cell_m": decimal(g.cell_m) },
        "steps": sim.clock().steps,
        "sim_time_s": sim.time_s(),
        "wall_time_s": wall_s,
        "provenance": provenance(p),
        "notes": p.warnings,
    })
}

/// How the run was made: the scene file, its overrides (`--set KEY=VALUE`, `~KEY` for an
/// `--unset`) in the order applied, the soil preset, and the rutgrid version and the commit
/// it was built from; `scene.resolved.toml` beside the summary holds the scene they make.
pub fn provenance(p: &crate::params::Params) -> Value {
    json!({
        "scene_file": p.source.display().to_string(),
        "overrides": p.provenance.overrides,
        "soil_preset": p.provenance.soil_preset,
        "resolved_scene": RESOLVED_SCENE,
        "rutgrid_version": env!("CARGO_PKG_VERSION"),
        "rutgrid_commit": env!("RUTGRID_COMMIT"),
    })
}

/// The name of the resolved scene written beside every run's summary.
pub const RESOLVED_SCENE: &str = "scene.resolved.toml";

/// The summary of a vehicle run with its time-series `rows`: storage, real-time factor,
/// mean, min and max of every column over `report.window_s`, the headline pull
/// `drawbar_pull_N` (its mean there) and, for a stalled run, `stall` saying why.
pub fn vehicle(sim: &Simulation, rows: &[Vec<f64>], wall_s: f64) -> Value {
    let p = sim.params();
    let mut s = base(sim, wall_s);
    s["stored_tiles"] = json!(sim.grid().stored_tiles());
    s["cell_bytes"] = json!(sim.grid().cell_bytes());
    s["real_time_factor"] = json!((sim.time_s() + p.clock.settle_s as f64) / wall_s.max(1e-9));
    s["report_window_s"] = json!(p.report_window_s.map(decimal));
    let stats = window_stats(&sim.header(), rows, p.report_window_s);
    for key in ["mean", "min", "max"] {
        s[key] = stats[key].clone();
    }
    // The headline pull: the grid's, over the report window.
    s["drawbar_pull_N"] = stats["mean"]["drawbar_pull_N"].clone();
    if let Some(why) = sim.vehicle_run().and_then(|v| v.stall_reason()) {
        s["stall"] = json!(why);
    }
    if let Some(m) = sim.vehicle_run().and_then(|v| v.mission_end()) {
        s["mission"] = json!({
            "status": m.status,
            "at": {"x_m": decimal(m.at[0]), "y_m": decimal(m.at[1]), "t_s": decimal(m.at[2])},
            "progress_m": m.progress_m,
            "path_length_m": m.length_m,
            "least_time_s": m.least_time_s,
        });
    }
    s
}

/// The summary of a bevameter run: the state at the end of each target.
pub fn plate(sim: &Simulation, wall_s: f64) -> Value {
    let mut s = base(sim, wall_s);
    if let Body::Plate(run) = sim.body() {
        s["phases"] = json!(run
            .phases
            .iter()
            .map(|p| json!({"target_pa": p.target_pa, "sinkage_m": p.sinkage_m, "pressure_pa": p.pressure_pa}))
            .collect::<Vec<_>>());
    }
    s
}

/// The summary of a drawbar run: the base fields, the slips and passes, and the rig as run
/// (`rig.from_track`: the vehicle track it was built from, or null for `[rig]`), and
/// `balance_residual_max`, the largest equilibrium residual it stood in (share of the load).
pub fn drawbar(sim: &Simulation, wall_s: f64) -> Value {
    let mut s = base(sim, wall_s);
    if let Body::Drawbar(run) = sim.body() {
        s["slips"] = json!(run.slips().len());
        s["passes"] = json!(run.passes());
        s["balance_residual_max"] = json!(run.worst_residual());
    }
    if let Some(r) = &sim.params().rig {
        s["rig"] = json!({
            "from_track": r.from_track,
            "length_m": decimal(r.length_m),
            "width_m": decimal(r.width_m),
            "load_n": decimal(r.load_n),
            "belt_speed_mps": decimal(r.belt_speed_mps),
            "grouser_h_m": decimal(r.grouser_h_m),
            "side_shear": r.side_shear,
            "wheel_radius_m": decimal(r.wheel_radius_m),
            "pitch_free": r.pitch_free,
        });
    }
    s
}

/// Write a JSON value, pretty-printed with a final newline, atomically.
pub fn write_json(path: &Path, v: &Value) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e.into(),
    })? + "\n";
    write_atomic(path, text.as_bytes())
}

/// mean, min and max of every column over rows with t in [t0, t1].
pub fn window_stats(header: &[String], rows: &[Vec<f64>], window: [f32; 2]) -> serde_json::Value {
    let sel: Vec<&Vec<f64>> = rows
        .iter()
        .filter(|r| r[0] >= window[0] as f64 - 1e-9 && r[0] <= window[1] as f64 + 1e-9)
        .collect();
    let mut mean = serde_json::Map::new();
    let mut min = serde_json::Map::new();
    let mut max = serde_json::Map::new();
    for (c, name) in header.iter().enumerate() {
        if sel.is_empty() {
            continue;
        }
        let vals = sel.iter().map(|r| r[c]);
        let n = sel.len() as f64;
        mean.insert(
            name.clone(),
            serde_json::json!(vals.clone().sum::<f64>() / n),
        );
        min.insert(
            name.clone(),
            serde_json::json!(vals.clone().fold(f64::INFINITY, f64::min)),
        );
        max.insert(
            name.clone(),
            serde_json::json!(vals.fold(f64::NEG_INFINITY, f64::max)),
        );
    }
    serde_json::json!({ "rows": sel.len(), "mean": mean, "min": min, "max": max })
}
