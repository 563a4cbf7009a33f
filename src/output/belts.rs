//! A belt lower run's pressure along its length (docs/physics.md, "Track systems"): per
//! track, `belt_pressure_<track>.npy` (float32 [kPa], one row per output row of the time
//! series, one column per belt node from the rear end) and `belt_pressure.png`, every
//! track's mean profile over the report window along the run with its road wheels marked
//! (its peaks under the wheels go to summary.json, [`summary`]); and,
//! with `--export vtk`, `belts.vtp`: each track system's last shape in the world (the lower
//! run with its pressure, the wheels, the top run and its carrier rollers).

use std::path::Path;

use super::export::npy_bytes;
use super::line_plot::{write_plot_png, Panel};
use super::write_atomic;
use crate::error::Error;
use crate::track_system::outline::outline;
use crate::track_system::Belts;

/// Each track's mean pressure profile over a window of the run's output rows, which the
/// plot and summary.json's `belts` both show.
pub struct WindowProfiles {
    /// Per track, per node from the rear end [kPa].
    pub profiles: Vec<Vec<f64>>,
    /// The first and last output row's time it averages [s].
    pub window_s: [f64; 2],
}

/// Each track's mean pressure profile [kPa] over the output rows at times `t_s` [s] (one
/// per row of the belts' history) within `window` [s]; the last row's where none falls
/// in it.
pub fn window_profiles(belts: &Belts, t_s: &[f64], window: [f64; 2]) -> WindowProfiles {
    let inside: Vec<usize> = (0..t_s.len())
        .filter(|&i| t_s[i] >= window[0] - 1e-9 && t_s[i] <= window[1] + 1e-9)
        .collect();
    let profiles = belts
        .history
        .iter()
        .map(|h| {
            let rows: Vec<&Vec<f32>> = if inside.is_empty() {
                h.last().into_iter().collect()
            } else {
                inside.iter().filter_map(|&i| h.get(i)).collect()
            };
            let n = rows.first().map_or(0, |r| r.len());
            (0..n)
                .map(|j| rows.iter().map(|r| r[j] as f64).sum::<f64>() / rows.len() as f64)
                .collect()
        })
        .collect();
    let window_s = match (inside.first(), inside.last()) {
        (Some(&a), Some(&b)) => [t_s[a], t_s[b]],
        _ => {
            let t = t_s.last().copied().unwrap_or(0.0);
            [t, t]
        }
    };
    WindowProfiles { profiles, window_s }
}

/// summary.json's `belts` (none for rigid runs): per track, over the window of `w`, its
/// mean pressure profile's mean [kPa] and, for each road wheel (rear first), the
/// profile's local peak under it over that mean (null where the profile has no local
/// maximum under the wheel).
pub fn summary(belts: &Belts, w: &WindowProfiles) -> Option<serde_json::Value> {
    let ts = belts.system()?;
    let mut tracks = serde_json::Map::new();
    for ((name, run), p) in belts.names().iter().zip(&belts.runs).zip(&w.profiles) {
        let mean = p.iter().sum::<f64>() / p.len().max(1) as f64;
        let peaks = crate::track_system::wheel_peaks(p, &run.node_x_m(), ts);
        tracks.insert(
            name.clone(),
            serde_json::json!({
                "mean_pressure_kPa": mean,
                "road_wheel_peak_over_mean": peaks,
            }),
        );
    }
    Some(serde_json::json!({ "window_s": w.window_s, "tracks": tracks }))
}

/// Write the profiles of `belts` into `out` (nothing for rigid runs); the plot shows each
/// track's mean profile over the window of `w`.
pub fn write(belts: &Belts, out: &Path, w: &WindowProfiles) -> Result<(), Error> {
    let Some(ts) = belts.system() else {
        return Ok(());
    };
    for (name, h) in belts.names().iter().zip(&belts.history) {
        let cols = h.first().map_or(0, |r| r.len());
        let data: Vec<f32> = h.iter().flatten().copied().collect();
        write_atomic(
            &out.join(format!("belt_pressure_{name}.npy")),
            &npy_bytes(h.len(), cols, &data),
        )?;
    }
    let mut series: Vec<(String, Vec<(f64, f64)>)> = belts
        .names()
        .iter()
        .zip(&belts.runs)
        .zip(&w.profiles)
        .map(|((name, run), p)| {
            (
                name.clone(),
                run.node_x_m().into_iter().zip(p.iter().copied()).collect(),
            )
        })
        .collect();
    let top = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.1))
        .fold(0.0f64, f64::max);
    for (k, wheel) in ts.road_wheels.iter().enumerate() {
        let x = wheel.x_m as f64;
        series.push((format!("road wheel {}", k + 1), vec![(x, 0.0), (x, top)]));
    }
    let panel = Panel {
        title: format!(
            "Pressure along the lower run, mean over {:.1}–{:.1} s",
            w.window_s[0], w.window_s[1]
        ),
        x_label: "along the track from its centre, forward [m]".into(),
        y_label: "mean pressure of the row [kPa]".into(),
        series,
        shade: None,
    };
    write_plot_png(&out.join("belt_pressure.png"), 1000, 500, &[panel])
}

/// `belts.vtp`: each track system as it stood at the end, placed by its footprint `fps`
/// (in track order): the lower run (the shape the grid pressed, links and all) with its
/// nodes' pressure [kPa], each road wheel's rim where its suspension held it, the end
/// wheels, the top run between their tops (polylines), and a vertex where each carrier
/// roller holds the top run ([`crate::track_system::outline`]). Point data: `pressure_kPa`
/// (0 off the lower run), `track` (its number in the scene) and `part` (0 lower run, 1
/// road wheel, 2 end wheel, 3 top run, 4 carrier roller).
pub fn write_vtp(
    belts: &Belts,
    fps: &[crate::footprint::Footprint],
    out: &Path,
) -> Result<(), Error> {
    let Some(ts) = belts.system() else {
        return Ok(());
    };
    let (mut lines, mut verts) = (Vec::new(), Vec::new());
    let (mut pressure, mut track, mut part) = (Vec::new(), Vec::new(), Vec::new());
    let (mut v_track, mut v_part) = (Vec::new(), Vec::new());
    for (k, (run, fp)) in belts.runs.iter().zip(fps).enumerate() {
        let o = outline(run, ts, fp.r_rear as f64, fp.r_front as f64, fp.belt_phase);
        let along = [
            fp.cos_yaw * fp.cos_pitch,
            fp.sin_yaw * fp.cos_pitch,
            fp.sin_pitch,
        ];
        let up = [
            -fp.cos_yaw * fp.sin_pitch,
            -fp.sin_yaw * fp.sin_pitch,
            fp.cos_pitch,
        ];
        let c = [fp.cx, fp.cy, fp.cz];
        let world = |p: &[f64; 2]| {
            [0, 1, 2].map(|i| c[i] as f64 + p[0] * along[i] as f64 + p[1] * up[i] as f64)
        };
        let mut add = |pts: &[[f64; 2]], what: f64, p: Option<Vec<f64>>| {
            lines.push(pts.iter().map(world).collect::<Vec<_>>());
            pressure.extend(p.unwrap_or_else(|| vec![0.0; pts.len()]));
            track.extend(std::iter::repeat_n(k as f64, pts.len()));
            part.extend(std::iter::repeat_n(what, pts.len()));
        };
        add(
            &o.lower,
            0.0,
            Some(run.pressure_pa().iter().map(|p| p * 1e-3).collect()),
        );
        for rim in &o.road_wheels {
            add(rim, 1.0, None);
        }
        for rim in &o.ends {
            add(rim, 2.0, None);
        }
        add(&o.top, 3.0, None);
        verts.extend(o.carrier_rollers.iter().map(world));
        v_track.extend(std::iter::repeat_n(k as f64, o.carrier_rollers.len()));
        v_part.extend(std::iter::repeat_n(4.0, o.carrier_rollers.len()));
    }
    // The vertices' points come first.
    let n_v = verts.len();
    let data = [
        ("pressure_kPa", [vec![0.0; n_v], pressure].concat()),
        ("track", [v_track, track].concat()),
        ("part", [v_part, part].concat()),
    ];
    super::viewers::write_polydata_vtp(
        &out.join("belts.vtp"),
        &verts,
        &lines,
        &data,
        "pressure_kPa",
    )
}
