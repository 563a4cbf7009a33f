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
    write_json(&out.join("field.json"), &field_report(sim)?)?;
    match lanes_table(header, rows) {
        Some(text) => write_atomic(&out.join("lanes.csv"), text.as_bytes()),
        None => Ok(()),
    }
}

/// `field.json`'s content: the area some track passed over [m²], the rut and berm volumes
/// [m³], the deepest rut [m], the stored tiles and the rut-depth histogram over
/// [`DEPTH_BINS_M`] (cells and area per bin). Reads every stored tile back once.
pub fn field_report(sim: &mut Simulation) -> Result<serde_json::Value, Error> {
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
    Ok(json!({
        "disturbed_area_m2": disturbed as f64 * area,
        "rut_m3": vol.rut_m3,
        "berm_m3": vol.berm_m3,
        "deepest_rut_m": deepest,
        "stored_tiles": sim.grid().stored_tiles(),
        "depth_histogram": bins,
    }))
}

/// Share of a lane, about its middle, that the `mid.*` columns of `lanes.csv` average: the
/// driver settles onto a lane after a turn and begins the next turn before the lane ends
/// (pure pursuit looks ahead), and those few metres carry the turns' slip asymmetry.
pub const LANE_MIDDLE_SHARE: f64 = 0.6;

/// `lanes.csv` from a time series with `path.lane`, `path.s_m` and `body.sinkage_m`: per
/// lane (a waypoint path's legs are its lanes) its rows (t > 0, not turning in place by
/// `mission.state`), mean body sinkage and each track's mean slip, then the same over the
/// rows in the middle [`LANE_MIDDLE_SHARE`] of the lane's distance along the path; then,
/// with `input_power_W` and `path.cross_track_m` in the series: the time on the lane [s]
/// (first row to last of each run of consecutive rows), the distance along the path from
/// its first row to its last [m], mean speed [m/s], the energy the tracks took in over that
/// time (input power by the trapezoid rule) [kWh], and over its rows the RMS and largest
/// |cross-track error| [m]. `None` without the first three columns.
pub fn lanes_table(header: &[String], rows: &[Vec<f64>]) -> Option<String> {
    let (names, table) = lanes(header, rows)?;
    let mut text = names.join(",") + "\n";
    for r in table {
        let cells: Vec<String> = r.iter().map(|v| v.to_string()).collect();
        text += &(cells.join(",") + "\n");
    }
    Some(text)
}

/// [`lanes_table`]'s columns and rows, one row per lane, as numbers (the lane and row
/// counts are whole numbers).
pub fn lanes(header: &[String], rows: &[Vec<f64>]) -> Option<(Vec<String>, Vec<Vec<f64>>)> {
    let col = |name: &str| header.iter().position(|h| h == name);
    let (lane, sink, s_col) = (col("path.lane")?, col("body.sinkage_m")?, col("path.s_m")?);
    let slips: Vec<(String, usize)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.strip_suffix(".slip").map(|t| (t.to_string(), i)))
        .collect();
    let mut names: Vec<String> = ["lane", "rows", "body_sinkage_m"]
        .map(String::from)
        .to_vec();
    names.extend(slips.iter().map(|(t, _)| format!("{t}.slip")));
    names.extend(["mid.rows", "mid.body_sinkage_m"].map(String::from));
    names.extend(slips.iter().map(|(t, _)| format!("mid.{t}.slip")));
    let work = col("input_power_W").zip(col("path.cross_track_m"));
    if work.is_some() {
        names.extend(
            [
                "duration_s",
                "distance_m",
                "mean_speed_mps",
                "energy_kWh",
                "cross_track_rms_m",
                "cross_track_max_m",
            ]
            .map(String::from),
        );
    }
    let mut table = Vec::new();

    let lanes = rows.iter().map(|r| r[lane] as u32).max().unwrap_or(0);
    let means = |on: &[&Vec<f64>]| -> Vec<f64> {
        let mean = |i: usize| on.iter().map(|r| r[i]).sum::<f64>() / on.len() as f64;
        std::iter::once(mean(sink))
            .chain(slips.iter().map(|(_, i)| mean(*i)))
            .collect()
    };
    // A turn in place is no part of the lane it ends (its rows keep that lane's number):
    // its slip is the turn's, and the lane's time is the time spent driving it. So a lane's
    // rows can come in runs (the few rows after a turn whose CG is still short of the
    // corner), and its time and energy add up over each run of consecutive rows.
    let state = col("mission.state");
    let pivoting = crate::path::Mode::Pivoting as u8 as f64;
    for k in 1..=lanes {
        let at: Vec<usize> = (0..rows.len())
            .filter(|&i| rows[i][lane] as u32 == k && rows[i][0] > 0.0)
            .filter(|&i| state.is_none_or(|c| rows[i][c] != pivoting))
            .collect();
        let on: Vec<&Vec<f64>> = at.iter().map(|&i| &rows[i]).collect();
        if on.is_empty() {
            continue;
        }
        let (lo, hi) = on.iter().fold((f64::MAX, f64::MIN), |(lo, hi), r| {
            (lo.min(r[s_col]), hi.max(r[s_col]))
        });
        let margin = 0.5 * (1.0 - LANE_MIDDLE_SHARE) * (hi - lo);
        let mid: Vec<&Vec<f64>> = on
            .iter()
            .filter(|r| r[s_col] >= lo + margin && r[s_col] <= hi - margin)
            .copied()
            .collect();
        let mut row = vec![k as f64, on.len() as f64];
        row.extend(means(&on));
        row.push(mid.len() as f64);
        row.extend(means(&mid));
        if let Some((power, cross)) = work {
            let runs: Vec<&[usize]> = at.chunk_by(|a, b| b == &(a + 1)).collect();
            let duration: f64 = runs
                .iter()
                .map(|r| rows[r[r.len() - 1]][0] - rows[r[0]][0])
                .sum();
            let distance = on[on.len() - 1][s_col] - on[0][s_col];
            let speed = if duration > 0.0 {
                distance / duration
            } else {
                0.0
            };
            let energy_kwh = runs
                .iter()
                .flat_map(|r| r.windows(2))
                .map(|w| {
                    let (a, b) = (&rows[w[0]], &rows[w[1]]);
                    0.5 * (a[power] + b[power]) * (b[0] - a[0])
                })
                .sum::<f64>()
                / 3.6e6;
            let rms =
                (on.iter().map(|r| r[cross] * r[cross]).sum::<f64>() / on.len() as f64).sqrt();
            let max = on.iter().map(|r| r[cross].abs()).fold(0.0, f64::max);
            row.extend([duration, distance, speed, energy_kwh, rms, max]);
        }
        table.push(row);
    }
    Some((names, table))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lane_s_middle_leaves_out_its_ends() {
        // Lane 1 over s = 0 … 10 m: slip 0.3 on the left within 2 m of its ends, 0.1 between;
        // lane 0 (a turn) and the settle row (t < 0) are left out.
        let header: Vec<String> = [
            "t_s",
            "body.sinkage_m",
            "left.slip",
            "right.slip",
            "path.s_m",
            "path.lane",
        ]
        .map(String::from)
        .to_vec();
        let mut rows = vec![vec![-1.0, 9.0, 9.0, 9.0, 0.0, 1.0]];
        for q in 0..=20 {
            let s = q as f64 * 0.5;
            let end = !(2.0..=8.0).contains(&s);
            let left = if end { 0.3 } else { 0.1 };
            rows.push(vec![1.0 + s, 0.15, left, 0.1, s, 1.0]);
        }
        rows.push(vec![30.0, 0.5, 0.9, 0.9, 11.0, 0.0]);
        let text = lanes_table(&header, &rows).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "lane,rows,body_sinkage_m,left.slip,right.slip,mid.rows,mid.body_sinkage_m,mid.left.slip,mid.right.slip"
        );
        assert_eq!(lines.len(), 2);
        let v: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
        // All 21 rows: 8 at the ends (0 … 1.5 and 8.5 … 10) at 0.3, 13 at 0.1.
        assert_eq!(v[1], 21.0);
        assert!((v[3] - (8.0 * 0.3 + 13.0 * 0.1) / 21.0).abs() < 1e-12);
        // The middle 60 %: s in [2, 8], 13 rows, all at 0.1.
        assert_eq!(v[5], 13.0);
        assert!((v[6] - 0.15).abs() < 1e-12 && (v[7] - 0.1).abs() < 1e-12);
        assert!(lanes_table(&header[..4], &rows).is_none());
    }

    /// With input power and cross-track error in the series: each lane's duration, distance,
    /// mean speed, energy and cross-track RMS and maximum, from rows every 0.5 s.
    #[test]
    fn a_lane_s_time_energy_and_cross_track_error() {
        let header: Vec<String> = [
            "t_s",
            "body.sinkage_m",
            "path.s_m",
            "path.lane",
            "input_power_W",
            "path.cross_track_m",
        ]
        .map(String::from)
        .to_vec();
        // Lane 1: 8 rows at 0.5 s, 0.25 m apart (0.5 m/s), 3.6 kW, cross-track ±0.1 / 0.2 m.
        let mut rows = vec![vec![0.0, 0.1, 0.0, 1.0, 0.0, 0.0]];
        for q in 1..=8 {
            let e = if q == 4 { -0.2 } else { 0.1 };
            rows.push(vec![0.5 * q as f64, 0.1, 0.25 * q as f64, 1.0, 3600.0, e]);
        }
        let text = lanes_table(&header, &rows).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].ends_with(
            ",duration_s,distance_m,mean_speed_mps,energy_kWh,cross_track_rms_m,cross_track_max_m"
        ));
        let v: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
        let n = v.len();
        assert_eq!(v[n - 6], 3.5); // rows from t = 0.5 to 4 s
        assert!((v[n - 5] - 1.75).abs() < 1e-12); // s from 0.25 to 2.0 m
        assert!((v[n - 4] - 0.5).abs() < 1e-12);
        assert!((v[n - 3] - 3600.0 * 3.5 / 3.6e6).abs() < 1e-15);
        let rms = ((7.0 * 0.01 + 0.04) / 8.0f64).sqrt();
        assert!((v[n - 2] - rms).abs() < 1e-12);
        assert_eq!(v[n - 1], 0.2);
    }

    /// A turn in place at a waypoint corner keeps the leg's number in `path.lane`, but its
    /// rows (mission.state 1) are not the leg's: not in its slip, its time or its energy.
    /// The leg's last rows, after the turn (the CG a few cm short of the corner), count.
    #[test]
    fn a_turn_in_place_is_no_part_of_the_leg_it_ends() {
        let header: Vec<String> = [
            "t_s",
            "body.sinkage_m",
            "left.slip",
            "path.s_m",
            "path.lane",
            "mission.state",
            "input_power_W",
            "path.cross_track_m",
        ]
        .map(String::from)
        .to_vec();
        // Leg 1: 4 rows driving at slip 0.1, 1 kW; 6 rows turning at slip 0.9, 9 kW; 2 rows
        // driving on; then leg 2.
        let mut rows = Vec::new();
        let mut t = 0.0f64;
        for (n, slip, state, power, lane) in [
            (4, 0.1, 0.0, 1000.0, 1.0),
            (6, 0.9, 1.0, 9000.0, 1.0),
            (2, 0.1, 0.0, 1000.0, 1.0),
            (3, 0.2, 0.0, 1000.0, 2.0),
        ] {
            for _ in 0..n {
                t += 0.5;
                rows.push(vec![t, 0.1, slip, t.min(2.0), lane, state, power, 0.0]);
            }
        }
        let text = lanes_table(&header, &rows).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        let v: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
        let n = v.len();
        assert_eq!(v[1], 6.0); // 4 + 2 rows driving
        assert!((v[3] - 0.1).abs() < 1e-12, "slip {}", v[3]);
        // Time: 0.5 … 2.0 s and 5.5 … 6.0 s.
        assert!((v[n - 6] - 2.0).abs() < 1e-12, "duration {}", v[n - 6]);
        assert!(
            (v[n - 3] - 1000.0 * 2.0 / 3.6e6).abs() < 1e-15,
            "energy {}",
            v[n - 3]
        );
    }
}
