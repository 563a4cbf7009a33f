//! One folder, one command's outputs: before `run`, `plate` or `drawbar` writes into a
//! folder, the outputs an earlier one of them left there are removed, so a folder never
//! holds a mission's `lanes.csv` beside a later schedule run's `summary.json`, and a run
//! that stops half way leaves only its own files.

use std::path::{Path, PathBuf};

use crate::error::Error;

/// Every file `run`, `plate` and `drawbar` may write into their `--out` folder, by name
/// (`*` stands for a track's or frame's name or number). Kept true by tests/cli.rs, which
/// runs each command with every output switched on and finds no file missing here. Not
/// listed, so kept: `scene.resolved.toml` (the scene a rerun may be reading from this very
/// folder; every command rewrites it), `--save-state` and `--animate` files (named by the
/// user), the run's [`inputs`] whatever their names, and anything else.
pub const OUTPUT_FILES: &[&str] = &[
    "timeseries.csv",
    "timeseries.png",
    "summary.json",
    "rut.png",
    "view.png",
    "field.json",
    "lanes.csv",
    "section.csv",
    "section.png",
    "belt_pressure.png",
    "belt_pressure_*.npy",
    "belts.vtp",
    "grid.vti",
    "path.vtp",
    "surface.ply",
    "surface.npy",
    "surface.png",
    "surface.json",
    "depth.npy",
    "depth.png",
    "depth.json",
    "soil.npy",
    "soil.png",
    "soil.json",
    "plate.csv",
    "plate.png",
    "drawbar.csv",
    "drawbar.png",
    "frames/frame_*.png",
];

/// Whether `name` matches `pattern` (at most one `*`, standing for any run of characters).
fn matches(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        Some((head, tail)) => {
            name.len() >= head.len() + tail.len() && name.starts_with(head) && name.ends_with(tail)
        }
        None => name == pattern,
    }
}

/// Whether a file at `rel` (relative to an output folder, `/`-separated) is one a command
/// writes.
pub fn is_output(rel: &str) -> bool {
    OUTPUT_FILES
        .iter()
        .any(|p| match (p.split_once('/'), rel.split_once('/')) {
            (Some((pd, pf)), Some((rd, rf))) => pd == rd && matches(pf, rf),
            (None, None) => matches(p, rel),
            _ => false,
        })
}

/// The files the run of `p` reads: its scene, and its heightmap and soil-map image (by
/// the absolute paths the resolved scene holds), so that an input named like an output
/// (a soil map `soil.png` in the folder the run writes into) is never removed.
pub fn inputs(p: &crate::params::Params) -> Vec<PathBuf> {
    let mut out = vec![p.source.clone()];
    if let Ok(t) = p.provenance.resolved_toml.parse::<toml::Table>() {
        for (table, key) in crate::scene::IMAGE_KEYS {
            if let Some(f) = t
                .get(table)
                .and_then(|v| v.get(key))
                .and_then(|v| v.as_str())
            {
                out.push(PathBuf::from(f));
            }
        }
    }
    out
}

/// Remove from `dir` (and its `frames/`) the files [`OUTPUT_FILES`] names, but for those
/// in `keep` (the run's [`inputs`]); a folder that does not exist yet has none. Only plain
/// files are removed, never a folder.
pub fn clear_earlier_outputs(dir: &Path, keep: &[PathBuf]) -> Result<(), Error> {
    let keep: Vec<PathBuf> = keep.iter().filter_map(|k| k.canonicalize().ok()).collect();
    for (sub, prefix) in [(dir.to_path_buf(), ""), (dir.join("frames"), "frames/")] {
        let Ok(entries) = std::fs::read_dir(&sub) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            let Some(name) = name.to_str() else {
                continue;
            };
            let is_file = e.file_type().is_ok_and(|t| t.is_file());
            let kept = || e.path().canonicalize().is_ok_and(|c| keep.contains(&c));
            if is_file && is_output(&format!("{prefix}{name}")) && !kept() {
                std::fs::remove_file(e.path()).map_err(|source| Error::Io {
                    path: e.path(),
                    source,
                })?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_whole_or_around_their_star() {
        assert!(is_output("summary.json"));
        assert!(is_output("belt_pressure_front_left.npy"));
        assert!(is_output("frames/frame_00012.png"));
        assert!(!is_output("frames/notes.png"));
        assert!(!is_output("scene.resolved.toml"));
        assert!(!is_output("state.bin"));
        assert!(!is_output("my_summary.json"));
        assert!(!is_output("frame_00012.png"));
    }
}
