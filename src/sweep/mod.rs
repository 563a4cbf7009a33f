//! Parameter sweeps as self-contained shards that existing engines run (GNU parallel, Slurm
//! job arrays, Kubernetes Indexed Jobs, Dask): [`plan`] expands a sweep file into a
//! manifest of points (each a base scene plus `--set` overrides) and writes the launchers;
//! [`run_point`] runs one point idempotently; [`status`] and [`collect`] gather them.
//!
//! A sweep folder:
//! - `manifest.jsonl` — one [`Point`] per line, in index order;
//! - `sweep.toml` — the sweep file as planned; `scenes/` — copies of the base scenes;
//! - `points/NNNNNN/` — a finished point's outputs (as the command writes them) and its
//!   `status.json`; a point runs in `points/.NNNNNN.tmp-PID` and is renamed into place, so a
//!   killed run leaves no half point;
//! - `slurm.sbatch`, `k8s-job.yaml`, `parallel.sh` — launchers; `logs/`;
//! - after `collect`: `results.csv`, `results.parquet`, `results.png`.

mod collect;
mod file;
mod launchers;
mod results_files;
mod run;

pub use collect::{collect, CollectOptions};
pub use file::{Axis, Command, Mode, Sample, SweepFile};
pub use launchers::{LauncherOptions, MAX_PARALLEL};
pub use results_files::Results;
pub use run::{point_dir, read_manifest, run_point, status, PointState, Skipped, StatusReport};

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// One point of a sweep: what `sweep run --index I` runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// Index (0-based, the line of the manifest).
    pub index: usize,
    /// Base scene, relative to the sweep folder (a copy in `scenes/`).
    pub scene: String,
    /// The command: run, drawbar or plate.
    pub command: Command,
    /// Drawbar slips, `FROM:TO:STEP`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<String>,
    /// Drawbar passes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passes: Option<u32>,
    /// The axes' values at this point, by key path (the scene axis as `scene`).
    pub overrides: serde_json::Map<String, serde_json::Value>,
    /// Every override applied, in order, as `KEY=VALUE` (the sweep's `set`, the plan's
    /// `--set`, then the axes').
    pub sets: Vec<String>,
    /// Output folder, relative to the sweep folder.
    pub out: String,
    /// The adapter `plan --adapter` named: what `sweep run` uses without `--adapter`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adapter: Option<String>,
    /// A hash of everything the point's result depends on (its scene's text, command,
    /// slips, passes and overrides): a result recorded under another key is stale and is
    /// never counted as done.
    #[serde(default)]
    pub key: String,
}

impl Point {
    /// The key of this point's inputs with its scene's text `scene_text`: what
    /// [`Point::key`] holds when the scene copy is the one planned.
    fn key_with(&self, scene_text: &str) -> String {
        point_key(&[
            scene_text,
            &format!("{:?}", self.command),
            self.slip.as_deref().unwrap_or(""),
            &self.passes.unwrap_or(1).to_string(),
            &self.sets.join("\n"),
        ])
    }
}

/// 64-bit FNV-1a of `parts` (each followed by a 0 byte), as 16 hex digits: a point's key.
fn point_key(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain([0u8]) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// What `sweep plan` did.
#[derive(Clone, Debug)]
pub struct Planned {
    /// The points.
    pub points: Vec<Point>,
    /// The sweep folder.
    pub dir: PathBuf,
    /// The GNU parallel line.
    pub parallel: String,
}

impl Planned {
    /// What `sweep plan` prints: the point count and how to run them.
    pub fn instructions(&self) -> String {
        let d = self.dir.display().to_string();
        format!(
            "sweep plan: {} points in {d}; run them with\n  {}\n  {}\n  kubectl apply -f {}",
            self.points.len(),
            self.parallel,
            launchers::sbatch_line(&d),
            launchers::q(&format!("{d}/k8s-job.yaml"))
        )
    }
}

/// Run the points `indices` of the sweep in `dir` on `adapter` (`None`: the plan's), calling
/// `done(i, outcome)` after each (`Err(why)` for a point skipped: done already, or running in
/// another process). With `keep_going`, a failed point is recorded
/// and the rest run; the error then lists every failure.
pub fn run_points(
    dir: &Path,
    indices: &[usize],
    adapter: Option<crate::adapter::AdapterChoice>,
    keep_going: bool,
    mut done: impl FnMut(usize, Result<(), Skipped>),
) -> Result<(), Error> {
    let mut failed = Vec::new();
    for &i in indices {
        match run_point(dir, i, adapter) {
            Ok(ran) => done(i, ran),
            Err(Error::Interrupted) => return Err(Error::Interrupted),
            Err(e) if keep_going => failed.push(format!("{i}: {}", crate::error::one_line(&e))),
            Err(e) => {
                return Err(Error::Argument(format!(
                    "sweep point {i}: {}",
                    crate::error::one_line(&e)
                )))
            }
        }
    }
    if !failed.is_empty() {
        return Err(Error::Argument(format!(
            "sweep run --all: {} points failed ({})",
            failed.len(),
            failed.join("; ")
        )));
    }
    Ok(())
}

/// The points a `sweep run` runs: every point of the manifest with `--all`, else the one
/// [`point_index`] names.
pub fn point_indices(dir: &Path, index: Option<usize>, all: bool) -> Result<Vec<usize>, Error> {
    if all {
        Ok((0..read_manifest(dir)?.len()).collect())
    } else {
        Ok(vec![point_index(index)?])
    }
}

/// The point a `sweep run` without `--all` runs: `index`, else the array task id of a
/// Slurm job array (`SLURM_ARRAY_TASK_ID`) or a Kubernetes Indexed Job
/// (`JOB_COMPLETION_INDEX`).
pub fn point_index(index: Option<usize>) -> Result<usize, Error> {
    if let Some(i) = index {
        return Ok(i);
    }
    for var in ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"] {
        if let Ok(v) = std::env::var(var) {
            return v
                .trim()
                .parse()
                .map_err(|_| Error::Argument(format!("{var}={v:?} is not a point index")));
        }
    }
    Err(Error::Argument(
        "sweep run: no point index; pass --index I or --all, or run under a Slurm array (SLURM_ARRAY_TASK_ID) or a Kubernetes Indexed Job (JOB_COMPLETION_INDEX)".into(),
    ))
}

/// Expand `sweep_file` (with `sets` applied to every point) into `out`: validate every
/// point's scene (a bad point fails the plan, naming its index and key), copy the base
/// scenes, write `manifest.jsonl` and the launchers.
pub fn plan(
    sweep_file: &Path,
    sets: &[String],
    out: &Path,
    launch: &LauncherOptions,
) -> Result<Planned, Error> {
    let text = std::fs::read_to_string(sweep_file).map_err(|e| Error::Io {
        path: sweep_file.to_path_buf(),
        source: e,
    })?;
    let sweep = SweepFile::parse(&text, sweep_file)?;
    // The plan's own overrides, as given (not as point 0's failure).
    for a in sets {
        crate::scene::check_shape(a)?;
    }
    // Every value bound for a launcher is checked before anything is written.
    crate::output::check_out_dir(crate::face::pick("sweep plan --out", "out"), out)?;
    let abs = std::path::absolute(out).unwrap_or_else(|_| out.to_path_buf());
    launch.check(&launchers::job_name(&sweep, &abs), &abs, sweep_file)?;
    let base = sweep_file.parent().unwrap_or(Path::new("."));
    let scenes = sweep.scene_paths(base)?;
    // Copies of the base scenes under unique names; a heightmap and a soil-map image keep
    // pointing at the original files (by absolute path), so the copy resolves where the
    // original did. They
    // are written once every point has passed its checks and the folder is known to take
    // this plan: a refused plan leaves the folder, and the plan already in it, as they were.
    let mut copies = Vec::new();
    for (k, s) in scenes.iter().enumerate() {
        let scene_text = std::fs::read_to_string(s).map_err(|e| Error::Io {
            path: s.clone(),
            source: e,
        })?;
        let stem = s
            .file_stem()
            .map_or("scene".into(), |x| x.to_string_lossy().into_owned());
        let name = format!("{k:02}_{stem}.toml");
        let parsed = crate::scene::parse(&scene_text, s, &[])?;
        let mut extra = Vec::new();
        let image = parsed.soil_map.as_ref().and_then(|m| m.image.as_ref());
        for (key, file) in [
            ("terrain.heightmap", parsed.terrain.heightmap.as_ref()),
            ("soil_map.image", image),
        ] {
            if let Some(f) = file {
                let abs = s.parent().unwrap_or(Path::new(".")).join(f);
                let abs = abs.canonicalize().unwrap_or(abs);
                extra.push(format!("{key}={:?}", abs.display().to_string()));
            }
        }
        copies.push((format!("scenes/{name}"), s.clone(), extra, scene_text));
    }
    let combos = sweep.combinations(scenes.len())?;
    let mut points = Vec::with_capacity(combos.len());
    for (index, (scene_k, values)) in combos.into_iter().enumerate() {
        let (rel, original, extra, scene_text) = &copies[scene_k];
        let mut all = extra.clone();
        all.extend(sweep.set.iter().cloned());
        all.extend(sets.iter().cloned());
        let mut overrides = serde_json::Map::new();
        if scenes.len() > 1 {
            overrides.insert(
                "scene".into(),
                serde_json::Value::String(
                    original
                        .file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned(),
                ),
            );
        }
        for (axis, v) in sweep.axis.iter().zip(&values) {
            all.push(format!("{}={}", axis.key, file::toml_literal(v)));
            overrides.insert(axis.key.clone(), file::to_json(v));
        }
        // Checked now, not on the cluster: the scene as the point will load it.
        let parsed = crate::scene::parse(scene_text, original, &all)
            .map_err(Error::from)
            .and_then(|s| crate::params::Params::from_scene(&s))
            .map_err(|e| {
                Error::Argument(format!(
                    "sweep point {index} ({}): {}",
                    describe(&overrides),
                    crate::error::one_line(&e)
                ))
            })?;
        sweep.check_body(&parsed, index)?;
        let mut point = Point {
            index,
            scene: rel.clone(),
            command: sweep.command,
            slip: sweep.slip.clone(),
            passes: sweep.passes,
            overrides,
            sets: all,
            out: format!("points/{index:06}"),
            adapter: Some(launch.adapter.clone()),
            key: String::new(),
        };
        point.key = point.key_with(scene_text);
        points.push(point);
    }
    let mut manifest = String::new();
    for p in &points {
        manifest.push_str(&serde_json::to_string(p).expect("a point serialises"));
        manifest.push('\n');
    }
    // One folder, one plan: the same plan again keeps its results; another is refused
    // unless --force, which clears the old plan's points and results first.
    let old = out.join("manifest.jsonl");
    if let Ok(before) = std::fs::read_to_string(&old) {
        if before != manifest {
            if !launch.force {
                let (given, force) = crate::face::pick(
                    (format!("sweep plan --out {}", out.display()), "--force"),
                    (
                        crate::face::opt_str("out", &out.display().to_string()),
                        "force=True",
                    ),
                );
                return Err(Error::Argument(format!(
                    "{given}: the folder holds another plan ({} points); plan into a new folder, or pass {force} to clear it",
                    before.lines().filter(|l| !l.trim().is_empty()).count()
                )));
            }
            // Not `scenes/`: the new copies replace the old ones by name, and a folder planned
            // into beside a user's own `scenes/` must not lose it.
            for sub in ["points", "logs"] {
                let d = out.join(sub);
                if d.exists() {
                    std::fs::remove_dir_all(&d).map_err(|e| Error::Io { path: d, source: e })?;
                }
            }
            for f in [
                "results.csv",
                "results.parquet",
                "results.png",
                "failed.csv",
            ] {
                let _ = std::fs::remove_file(out.join(f));
            }
        }
    }
    for (rel, _, _, scene_text) in &copies {
        crate::output::write_atomic(&out.join(rel), scene_text.as_bytes())?;
    }
    crate::output::write_atomic(&out.join("manifest.jsonl"), manifest.as_bytes())?;
    crate::output::write_atomic(&out.join("sweep.toml"), text.as_bytes())?;
    std::fs::create_dir_all(out.join("points")).map_err(|e| Error::Io {
        path: out.join("points"),
        source: e,
    })?;
    std::fs::create_dir_all(out.join("logs")).map_err(|e| Error::Io {
        path: out.join("logs"),
        source: e,
    })?;
    let dir = out.canonicalize().unwrap_or_else(|_| out.to_path_buf());
    let parallel = launchers::write(&dir, &sweep, points.len(), launch)?;
    Ok(Planned {
        points,
        dir,
        parallel,
    })
}

fn describe(o: &serde_json::Map<String, serde_json::Value>) -> String {
    o.iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}
