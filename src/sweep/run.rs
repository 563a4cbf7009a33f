//! One point run idempotently (`sweep run`), and the state of every point (`sweep status`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{Command, Point};
use crate::adapter::AdapterChoice;
use crate::error::Error;
use crate::params::Params;
use crate::sim::Simulation;

/// This host's name (locks from another host are never judged stale here).
fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// `points/.NNNNNN.lock`: held while a process runs the point, created exclusively, holding
/// `host pid`. A lock whose process is gone (same host, no /proc/PID) is stale and taken
/// over; removed when dropped.
struct PointLock(PathBuf);

impl PointLock {
    /// The lock, or `None` when a live process holds it.
    fn take(dir: &Path, index: usize) -> Result<Option<Self>, Error> {
        let path = dir.join("points").join(format!(".{index:06}.lock"));
        let me = format!("{} {}", host(), std::process::id());
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    f.write_all(me.as_bytes()).map_err(|e| Error::Io {
                        path: path.clone(),
                        source: e,
                    })?;
                    return Ok(Some(PointLock(path)));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut it = holder.split_whitespace();
                    let (h, pid) = (it.next().unwrap_or(""), it.next().unwrap_or(""));
                    let gone =
                        h == host() && !pid.is_empty() && !Path::new("/proc").join(pid).exists();
                    if !gone {
                        return Ok(None);
                    }
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(Error::Io { path, source: e }),
            }
        }
        Ok(None)
    }
}

impl Drop for PointLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// The manifest's points.
pub fn read_manifest(dir: &Path) -> Result<Vec<Point>, Error> {
    let path = dir.join("manifest.jsonl");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::Io {
        path: path.clone(),
        source: e,
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let p: Point = serde_json::from_str(l)
                .map_err(|e| Error::Argument(format!("{}: line {}: {e}", path.display(), i + 1)))?;
            if p.index != i {
                return Err(Error::Argument(format!(
                    "{}: line {} holds point {}",
                    path.display(),
                    i + 1,
                    p.index
                )));
            }
            Ok(p)
        })
        .collect()
}

/// The folder of point `index`.
pub fn point_dir(dir: &Path, index: usize) -> PathBuf {
    dir.join("points").join(format!("{index:06}"))
}

/// The files a finished point of `command` holds.
fn outputs(command: Command) -> &'static [&'static str] {
    match command {
        Command::Run => &["timeseries.csv", "summary.json", "status.json"],
        Command::Drawbar => &["drawbar.csv", "summary.json", "status.json"],
        Command::Plate => &["plate.csv", "summary.json", "status.json"],
    }
}

/// Where one point stands.
#[derive(Clone, Debug, PartialEq)]
pub enum PointState {
    /// Finished: every output there, exit status 0 recorded.
    Done,
    /// Ran and failed, with the one-line reason.
    Failed(String),
    /// Not run yet (or killed before it finished).
    Missing,
}

/// A recorded text as it may reach a terminal: control characters (newlines, escape
/// sequences) written as their Rust escapes, so a status file cannot move the cursor, colour
/// the screen or split a point's line.
fn printable(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

fn state_of(dir: &Path, p: &Point) -> PointState {
    let d = point_dir(dir, p.index);
    let Ok(text) = std::fs::read_to_string(d.join("status.json")) else {
        return PointState::Missing;
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return PointState::Missing;
    };
    // A result recorded for another version of the point (another scene text, other
    // overrides) is stale: the point counts as not run.
    if v["key"].as_str().unwrap_or("") != p.key {
        return PointState::Missing;
    }
    match v["status"].as_str() {
        Some("done") if outputs(p.command).iter().all(|f| d.join(f).is_file()) => PointState::Done,
        Some("failed") => PointState::Failed(printable(v["error"].as_str().unwrap_or("?"))),
        _ => PointState::Missing,
    }
}

/// Run point `index` of the sweep in `dir` on `adapter` (`None`: the adapter the plan
/// named, else `auto`), unless it is done already.
/// Returns `Ok(false)` when it was skipped. The outputs appear at once, complete, by a
/// rename; a failure records its reason in `points/NNNNNN/status.json` and is returned.
pub fn run_point(dir: &Path, index: usize, adapter: Option<AdapterChoice>) -> Result<bool, Error> {
    let points = read_manifest(dir)?;
    let p = points.get(index).ok_or_else(|| {
        Error::Argument(format!(
            "sweep run --index {index}: the sweep in {} has points 0 … {}",
            dir.display(),
            points.len().saturating_sub(1)
        ))
    })?;
    let adapter = match (adapter, &p.adapter) {
        (Some(a), _) => a,
        (None, Some(planned)) => planned
            .parse()
            .map_err(|e: String| Error::Argument(format!("sweep point {index}: manifest {e}")))?,
        (None, None) => AdapterChoice::Auto,
    };
    if state_of(dir, p) == PointState::Done {
        return Ok(false);
    }
    // One runner per point: a point another live process holds is left to it.
    let Some(_lock) = PointLock::take(dir, index)? else {
        return Ok(false);
    };
    if state_of(dir, p) == PointState::Done {
        return Ok(false);
    }
    let final_dir = point_dir(dir, index);
    let tmp = dir
        .join("points")
        .join(format!(".{index:06}.tmp-{}", std::process::id()));
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e| Error::Io { path, source: e }
    };
    // Leftovers of killed runs of this point (with the lock held, no live process is
    // writing one).
    if let Ok(rd) = std::fs::read_dir(dir.join("points")) {
        let prefix = format!(".{index:06}.tmp-");
        for e in rd.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    let wall = Instant::now();
    let result = run_into(dir, p, adapter, &tmp);
    // An interrupted point is not a failed one: nothing is recorded, nothing left.
    if matches!(result, Err(Error::Interrupted)) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(Error::Interrupted);
    }
    let mut status = serde_json::json!({
        "index": index,
        "key": p.key,
        "overrides": p.overrides,
        "wall_s": wall.elapsed().as_secs_f64(),
    });
    match &result {
        Ok(backend) => {
            status["status"] = "done".into();
            status["exit"] = 0.into();
            status["backend"] = backend.clone();
        }
        Err(e) => {
            status["status"] = "failed".into();
            status["exit"] = 1.into();
            status["error"] = crate::error::one_line(e).into();
        }
    }
    crate::output::write_atomic(
        &tmp.join("status.json"),
        (serde_json::to_string_pretty(&status).unwrap_or_default() + "\n").as_bytes(),
    )?;
    if final_dir.exists() {
        std::fs::remove_dir_all(&final_dir).map_err(io(&final_dir))?;
    }
    std::fs::rename(&tmp, &final_dir).map_err(io(&final_dir))?;
    result.map(|_| true)
}

fn run_into(
    dir: &Path,
    p: &Point,
    adapter: AdapterChoice,
    out: &Path,
) -> Result<serde_json::Value, Error> {
    let params = Params::load(&dir.join(&p.scene), &p.sets)?;
    let kernels = crate::adapter::open_kernels(adapter)?;
    let backend = serde_json::to_value(kernels.describe()).unwrap_or_default();
    match p.command {
        Command::Run => {
            let mut sim = Simulation::vehicle(params, kernels)?;
            let o = crate::output::runs::RunOutputs {
                map: Default::default(),
                frames: crate::output::runs::Frames::new(None, out, Default::default())?,
                save_state: None,
                export: Vec::new(),
                progress: false,
                section: None,
                animation: None,
                view: None,
                // A stalled point is recorded as failed, its reason in failed.csv.
                allow_stall: false,
            };
            crate::output::runs::vehicle(&mut sim, out, o)?;
        }
        Command::Plate => {
            let mut sim = Simulation::plate(params, kernels)?;
            crate::output::runs::plate(&mut sim, out)?;
        }
        Command::Drawbar => {
            let slips = crate::sim::parse_slips(p.slip.as_deref().unwrap_or(""))
                .map_err(Error::Argument)?;
            let mut sim = Simulation::drawbar(params, kernels, slips, p.passes.unwrap_or(1))?;
            crate::output::runs::drawbar(&mut sim, out, |_| {})?;
        }
    }
    Ok(backend)
}

/// Every point's state.
#[derive(Clone, Debug)]
pub struct StatusReport {
    /// (index, state) in index order.
    pub points: Vec<(usize, PointState)>,
}

impl StatusReport {
    /// How many are done, failed, missing.
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for (_, s) in &self.points {
            match s {
                PointState::Done => c.0 += 1,
                PointState::Failed(_) => c.1 += 1,
                PointState::Missing => c.2 += 1,
            }
        }
        c
    }

    /// The report as lines: the counts, then each failure with its reason.
    pub fn lines(&self) -> Vec<String> {
        let (d, f, m) = self.counts();
        let mut out = vec![format!(
            "{} points: {d} done, {f} failed, {m} missing",
            self.points.len()
        )];
        for (i, s) in &self.points {
            if let PointState::Failed(r) = s {
                out.push(format!("failed {i}: {r}"));
            }
        }
        let missing: Vec<String> = self
            .points
            .iter()
            .filter(|(_, s)| *s == PointState::Missing)
            .map(|(i, _)| i.to_string())
            .collect();
        if !missing.is_empty() {
            out.push(format!("missing: {}", missing.join(",")));
        }
        out
    }
}

/// The state of every point of the sweep in `dir`.
pub fn status(dir: &Path) -> Result<StatusReport, Error> {
    let points = read_manifest(dir)?;
    Ok(StatusReport {
        points: points.iter().map(|p| (p.index, state_of(dir, p))).collect(),
    })
}
