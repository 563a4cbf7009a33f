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

/// `points/.NNNNNN.lock`: held while a process runs the point, holding `host pid`. It is
/// written whole to a temp file and hard-linked into place, so it never exists empty or half
/// written: a lock that is not `host pid` (empty, garbage, a host without a PID, a folder) was
/// not left by rutgrid, and is refused with its path rather than read as "held" forever. A
/// lock whose process is gone (same host, no /proc/PID) is stale and taken over; removed when
/// dropped.
struct PointLock(PathBuf);

/// Why a point was not run.
#[derive(Clone, Debug, PartialEq)]
pub enum Skipped {
    /// Its outputs are there, with exit status 0.
    Done,
    /// Another process holds its lock: who, and the lock's path.
    Running(String),
}

impl std::fmt::Display for Skipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Skipped::Done => write!(f, "already done"),
            Skipped::Running(who) => write!(f, "running in another process: {who}"),
        }
    }
}

/// The holder a lock's text names: `(host, pid)`, or `None` when it is not a lock's text.
fn lock_holder(text: &str) -> Option<(&str, u32)> {
    let mut it = text.split_whitespace();
    let (host, pid) = (it.next()?, it.next()?.parse::<u32>().ok()?);
    (it.next().is_none() && pid > 0).then_some((host, pid))
}

impl PointLock {
    /// The lock, or who holds it.
    fn take(dir: &Path, index: usize) -> Result<Result<Self, Skipped>, Error> {
        let path = dir.join("points").join(format!(".{index:06}.lock"));
        let me = format!("{} {}", host(), std::process::id());
        let io = |p: &Path, e| Error::Io {
            path: p.to_path_buf(),
            source: e,
        };
        let tmp = dir
            .join("points")
            .join(format!(".{index:06}.lock-{}", std::process::id()));
        std::fs::write(&tmp, &me).map_err(|e| io(&tmp, e))?;
        let result = (|| {
            for _ in 0..2 {
                match std::fs::hard_link(&tmp, &path) {
                    Ok(()) => return Ok(Ok(PointLock(path.clone()))),
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                    Err(e) => return Err(io(&path, e)),
                }
                let bad = |what: String| {
                    Error::Argument(format!(
                        "the lock {} {what}, not this point's lock (\"HOST PID\"); if no `sweep run` is running this point, remove it and run again",
                        path.display()
                    ))
                };
                if path.is_dir() {
                    return Err(bad("is a folder".into()));
                }
                let text = match std::fs::read(&path) {
                    Ok(b) => b,
                    // Released between the link and the read: try again.
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                    Err(e) => return Err(io(&path, e)),
                };
                let text = String::from_utf8_lossy(&text);
                let Some((h, pid)) = lock_holder(&text) else {
                    let shown: String = text.chars().take(40).collect();
                    return Err(bad(format!("holds {:?}", shown)));
                };
                let gone = h == host() && !Path::new("/proc").join(pid.to_string()).exists();
                if !gone {
                    return Ok(Err(Skipped::Running(format!(
                        "pid {pid} on host {h} holds {}{}",
                        path.display(),
                        if h == host() {
                            ""
                        } else {
                            " (another host: remove it if that process is gone)"
                        }
                    ))));
                }
                let _ = std::fs::remove_file(&path);
            }
            Ok(Err(Skipped::Running(format!(
                "the lock {} was taken again at once",
                path.display()
            ))))
        })();
        let _ = std::fs::remove_file(&tmp);
        result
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
    // A point's status is written whole (a temp file renamed into place), so one that does
    // not parse was damaged after the run: said as a failure, which `sweep run` reruns.
    let v = match serde_json::from_str::<serde_json::Value>(&text) {
        Ok(v) => v,
        Err(e) => {
            return PointState::Failed(printable(&format!("its status.json is damaged ({e})")))
        }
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
/// Returns `Ok(Err(why))` when it was skipped, done or held by another live process; a lock
/// that is not one is refused with its path. The outputs appear at once, complete, by a
/// rename; a failure records its reason in `points/NNNNNN/status.json` and is returned.
pub fn run_point(
    dir: &Path,
    index: usize,
    adapter: Option<AdapterChoice>,
) -> Result<Result<(), Skipped>, Error> {
    let points = read_manifest(dir)?;
    let p = points.get(index).ok_or_else(|| {
        Error::Argument(format!(
            "{}: the sweep in {} has points 0 … {}",
            crate::face::pick(
                format!("sweep run --index {index}"),
                format!("index={index}")
            ),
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
        return Ok(Err(Skipped::Done));
    }
    // One runner per point: a point another live process holds is left to it.
    let _lock = match PointLock::take(dir, index)? {
        Ok(l) => l,
        Err(why) => return Ok(Err(why)),
    };
    if state_of(dir, p) == PointState::Done {
        return Ok(Err(Skipped::Done));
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
    result.map(|_| Ok(()))
}

fn run_into(
    dir: &Path,
    p: &Point,
    adapter: AdapterChoice,
    out: &Path,
) -> Result<serde_json::Value, Error> {
    // The scene copy must be the one planned: results run on another would be filed under
    // this point's key as if they were its own. (A manifest from before keys has none.)
    let scene = dir.join(&p.scene);
    let text = std::fs::read_to_string(&scene).map_err(|e| Error::Io {
        path: scene.clone(),
        source: e,
    })?;
    if !p.key.is_empty() && p.key_with(&text) != p.key {
        return Err(Error::Argument(format!(
            "{} is not the scene this point was planned with (it changed after the plan); plan the sweep again, which writes it anew",
            scene.display()
        )));
    }
    let params = Params::from_scene(&crate::scene::parse(&text, &scene, &p.sets)?)?;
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
