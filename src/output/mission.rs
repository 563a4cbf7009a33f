//! A mission's field outputs (docs/guide.md, "Missions"): `field.json` — the disturbed
//! area, the rut and berm volumes, the stored tiles and the rut-depth histogram — and
//! `lanes.csv`, each lane's mean slip and sinkage from the time series.

use std::path::Path;

use serde_json::json;

use super::{summary::write_json, write_atomic};
use crate::error::Error;
use crate::grid::PASS_MASK;
use crate::sim::Simulation;

/// Edges of the rut-depth histogram's bins [m]: 0, 1, 2, 5, 10, 20, 50 cm and deeper.
pub const DEPTH_BINS_M: [f64; 7] = [0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5];

/// Write `field.json` and `lanes.csv` for a run with a path (`header`, `rows`: its time
/// series). Reads every stored tile back once.
pub fn write(
    sim: &mut Simulation,
    header: &[String],
    rows: &[Vec<f64>],
    out: &Path,
) -> Result<(), Error> {
    let cell_m = sim.grid().spec().cell_m as f64;
    let area = cell_m * cell_m;
    let (_, cells) = sim.stored()?;
    let mut disturbed = 0usize;
    let mut hist = vec![0usize; DEPTH_BINS_M.len()];
    let mut deepest = 0.0f64;
    for c in &cells {
        if c.flags & PASS_MASK == 0 {
            continue;
        }
        disturbed += 1;
        let depth = (c.z0 - c.surf) as f64;
        deepest = deepest.max(depth);
        let bin = DEPTH_BINS_M.iter().rposition(|&e| depth >= e).unwrap_or(0);
        hist[bin] += 1;
    }
    let vol = sim.soil_volume()?;
    let bins: Vec<_> = DEPTH_BINS_M
        .iter()
        .zip(&hist)
        .enumerate()
        .map(|(i, (lo, n))| {
            json!({
                "from_m": lo,
                "to_m": DEPTH_BINS_M.get(i + 1),
                "cells": n,
                "area_m2": *n as f64 * area,
            })
        })
        .collect();
    write_json(
        &out.join("field.json"),
        &json!({
            "disturbed_area_m2": disturbed as f64 * area,
            "rut_m3": vol.rut_m3,
            "berm_m3": vol.berm_m3,
            "deepest_rut_m": deepest,
            "stored_tiles": sim.grid().stored_tiles(),
            "depth_histogram": bins,
        }),
    )?;
    // Per lane: the rows on it (path.lane = k), mean slip of each track, mean body sinkage.
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(lane), Some(sink)) = (col("path.lane"), col("body.sinkage_m")) else {
        return Ok(());
    };
    let slips: Vec<(String, usize)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.strip_suffix(".slip").map(|t| (t.to_string(), i)))
        .collect();
    let mut text = String::from("lane,rows,body_sinkage_m");
    for (t, _) in &slips {
        text += &format!(",{t}.slip");
    }
    text += "\n";
    let lanes = rows.iter().map(|r| r[lane] as u32).max().unwrap_or(0);
    for k in 1..=lanes {
        let on: Vec<&Vec<f64>> = rows
            .iter()
            .filter(|r| r[lane] as u32 == k && r[0] > 0.0)
            .collect();
        if on.is_empty() {
            continue;
        }
        let mean = |i: usize| on.iter().map(|r| r[i]).sum::<f64>() / on.len() as f64;
        text += &format!("{k},{},{}", on.len(), mean(sink));
        for (_, i) in &slips {
            text += &format!(",{}", mean(*i));
        }
        text += "\n";
    }
    write_atomic(&out.join("lanes.csv"), text.as_bytes())
}
