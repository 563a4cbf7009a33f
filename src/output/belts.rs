//! A belt lower run's pressure along its length (docs/physics.md, "Track systems"): per
//! track, `belt_pressure_<track>.npy` (float32 [kPa], one row per output row of the time
//! series, one column per belt node from the rear end) and `belt_pressure.png`, every
//! track's last profile over its position along the run with its road wheels marked.

use std::path::Path;

use super::export::npy_bytes;
use super::line_plot::{write_plot_png, Panel};
use super::write_atomic;
use crate::error::Error;
use crate::track_system::Belts;

/// Write the profiles of `belts` into `out` (nothing for rigid runs).
pub fn write(belts: &Belts, out: &Path) -> Result<(), Error> {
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
        .map(|(name, run)| {
            let p = run.pressure_pa();
            (
                name.clone(),
                run.node_x_m()
                    .into_iter()
                    .zip(p.iter().map(|p| p * 1e-3))
                    .collect(),
            )
        })
        .collect();
    let top = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.1))
        .fold(0.0f64, f64::max);
    for (k, w) in ts.road_wheels.iter().enumerate() {
        let x = w.x_m as f64;
        series.push((format!("road wheel {}", k + 1), vec![(x, 0.0), (x, top)]));
    }
    let panel = Panel {
        title: "Pressure along the lower run, last step".into(),
        x_label: "along the track from its centre, forward [m]".into(),
        y_label: "mean pressure of the row [kPa]".into(),
        series,
        shade: None,
    };
    write_plot_png(&out.join("belt_pressure.png"), 1000, 500, &[panel])
}
