//! The sweep file (TOML): base scene(s), the command, the axes of overrides and how they
//! combine. Documented key by key in `sweeps/README.md`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::params::Params;

/// The command each point runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Command {
    /// `rutgrid run`: a vehicle scene.
    Run,
    /// `rutgrid drawbar`: the rig over `slip`.
    Drawbar,
    /// `rutgrid plate`: the bevameter.
    Plate,
}

/// How the axes combine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Every combination (the first axis varies slowest).
    #[default]
    Grid,
    /// The i-th value of every axis together (all axes of one length).
    Zip,
}

/// One axis: a key path and its values (exactly one of `values`, `range`, `log_range`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Scene key path, as `--set` takes it (e.g. `rig.grouser_h_m`).
    pub key: String,
    /// Explicit values (numbers, strings, booleans or arrays).
    pub values: Option<Vec<toml::Value>>,
    /// `[from, to, count]`: count values evenly spaced, both ends included.
    pub range: Option<[f64; 3]>,
    /// `[from, to, count]`: count values evenly spaced in log10, both ends included (> 0).
    pub log_range: Option<[f64; 3]>,
}

/// Random sampling of the combinations.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sample {
    /// How many distinct combinations to keep (at most all of them).
    pub count: usize,
    /// Seed of the generator (the same seed keeps the same points).
    #[serde(default)]
    pub seed: u64,
}

/// A sweep file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name (default: the file stem).
    pub name: Option<String>,
    /// One base scene, relative to the sweep file.
    pub scene: Option<String>,
    /// Several base scenes (an outermost axis `scene`).
    pub scenes: Option<Vec<String>>,
    /// The command each point runs.
    pub command: Command,
    /// Drawbar slips `FROM:TO:STEP` (drawbar only; required there).
    pub slip: Option<String>,
    /// Drawbar passes (drawbar only; default 1).
    pub passes: Option<u32>,
    /// Overrides applied to every point, `KEY=VALUE`.
    #[serde(default)]
    pub set: Vec<String>,
    /// grid (default) or zip.
    #[serde(default)]
    pub mode: Mode,
    /// The axes.
    #[serde(default)]
    pub axis: Vec<Axis>,
    /// Keep a random sample of the combinations.
    pub sample: Option<Sample>,
}

/// At most this many points in one sweep (`plan` validates every point's scene, so the
/// limit keeps a plan to minutes; split larger studies into several sweeps).
pub const MAX_POINTS: usize = 100_000;

impl SweepFile {
    /// Parse a sweep file's text (`path` names it in errors); checks the axes.
    pub fn parse(text: &str, path: &Path) -> Result<Self, Error> {
        let bad = |key: &str, reason: String| {
            Error::Argument(format!("{}: {key}: {reason}", path.display()))
        };
        let words = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| bad("(syntax)", words(e.message())))?;
        let s: SweepFile =
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                let key = e.path().to_string();
                bad(&key, words(&e.into_inner().to_string()))
            })?;
        match (&s.scene, &s.scenes) {
            (Some(_), Some(_)) => {
                return Err(bad("scenes", "give scene or scenes, not both".into()))
            }
            (None, None) => return Err(bad("scene", "missing: the base scene file".into())),
            (None, Some(v)) if v.is_empty() => return Err(bad("scenes", "empty".into())),
            _ => {}
        }
        match (s.command, &s.slip) {
            (Command::Drawbar, None) => {
                return Err(bad(
                    "slip",
                    "required for command = \"drawbar\" (FROM:TO:STEP)".into(),
                ))
            }
            (Command::Drawbar, Some(sl)) => {
                crate::sim::parse_slips(sl).map_err(|e| bad("slip", e))?;
            }
            (_, Some(_)) => return Err(bad("slip", "only for command = \"drawbar\"".into())),
            _ => {}
        }
        if s.passes.is_some() && s.command != Command::Drawbar {
            return Err(bad("passes", "only for command = \"drawbar\"".into()));
        }
        if s.passes == Some(0) {
            return Err(bad("passes", "allowed 1 or more".into()));
        }
        for (i, a) in s.set.iter().enumerate() {
            crate::scene::check_shape(a).map_err(|e| match e {
                crate::scene::SceneError::Override { reason, .. }
                | crate::scene::SceneError::Unset { reason, .. } => {
                    bad(&format!("set[{i}]"), format!("{a:?}: {reason}"))
                }
                other => other.into(),
            })?;
        }
        for (i, a) in s.axis.iter().enumerate() {
            let k = |f: &str| format!("axis[{i}].{f}");
            if a.key.trim().is_empty() || a.key.contains('=') {
                return Err(bad(&k("key"), format!("{:?}: a scene key path", a.key)));
            }
            let given = [a.values.is_some(), a.range.is_some(), a.log_range.is_some()]
                .iter()
                .filter(|x| **x)
                .count();
            if given != 1 {
                return Err(bad(
                    &k("values"),
                    "give exactly one of values, range, log_range".into(),
                ));
            }
            if let Some(v) = &a.values {
                if v.is_empty() {
                    return Err(bad(&k("values"), "empty".into()));
                }
            }
            for (f, r) in [("range", a.range), ("log_range", a.log_range)] {
                if let Some([lo, hi, n]) = r {
                    if !(lo.is_finite() && hi.is_finite()) || n < 1.0 || n.fract() != 0.0 || n > 1e6
                    {
                        return Err(bad(&k(f), format!("[{lo}, {hi}, {n}]: [from, to, count] with count a whole number ≥ 1")));
                    }
                    if f == "log_range" && (lo <= 0.0 || hi <= 0.0) {
                        return Err(bad(
                            &k(f),
                            format!("[{lo}, {hi}, {n}]: from and to must be > 0"),
                        ));
                    }
                }
            }
        }
        for (i, a) in s.axis.iter().enumerate() {
            if let Some(j) = s.axis[..i]
                .iter()
                .position(|b| b.key.trim() == a.key.trim())
            {
                return Err(bad(
                    &format!("axis[{i}].key"),
                    format!(
                        "{:?} is also axis[{j}]'s key: each key at most one axis",
                        a.key
                    ),
                ));
            }
        }
        if s.mode == Mode::Zip {
            let lens: Vec<usize> = s.axis.iter().map(|a| a.len()).collect();
            if lens.windows(2).any(|w| w[0] != w[1]) {
                return Err(bad(
                    "mode",
                    format!("zip needs axes of one length; they have {lens:?}"),
                ));
            }
        }
        if let Some(sm) = s.sample {
            if sm.count == 0 {
                return Err(bad("sample.count", "allowed 1 or more".into()));
            }
        }
        // Counted before a single value is expanded, so an oversized plan is refused at once.
        let scenes = s.scenes.as_ref().map_or(1, |v| v.len()) as f64;
        let per_scene = match s.mode {
            Mode::Zip => s.axis.first().map_or(1.0, |a| a.len() as f64),
            Mode::Grid => s.axis.iter().map(|a| a.len() as f64).product(),
        };
        let mut total = per_scene * scenes;
        if let Some(sm) = s.sample {
            total = total.min(sm.count as f64);
        }
        if total > MAX_POINTS as f64 {
            return Err(bad(
                "axis",
                format!("{total} points; allowed at most {MAX_POINTS} in one sweep (split it, or sample it with [sample] count)"),
            ));
        }
        Ok(s)
    }

    /// The base scenes, resolved against the sweep file's folder.
    pub fn scene_paths(&self, base: &Path) -> Result<Vec<PathBuf>, Error> {
        let list: Vec<&String> = match (&self.scene, &self.scenes) {
            (Some(s), _) => vec![s],
            (_, Some(v)) => v.iter().collect(),
            _ => Vec::new(),
        };
        Ok(list.into_iter().map(|s| base.join(s)).collect())
    }

    /// Every point as (scene number, one value per axis), in index order: the scenes
    /// outermost, then the axes as `mode` combines them, then the sample if any.
    pub fn combinations(&self, scenes: usize) -> Result<Vec<(usize, Vec<toml::Value>)>, Error> {
        let axes: Vec<Vec<toml::Value>> = self.axis.iter().map(|a| a.values()).collect();
        let per_scene: Vec<Vec<toml::Value>> = match self.mode {
            Mode::Zip => {
                let n = axes.first().map_or(1, |a| a.len());
                (0..n)
                    .map(|i| axes.iter().map(|a| a[i].clone()).collect())
                    .collect()
            }
            Mode::Grid => {
                let mut out = vec![Vec::new()];
                for a in &axes {
                    out = out
                        .into_iter()
                        .flat_map(|prefix: Vec<toml::Value>| {
                            a.iter().map(move |v| {
                                let mut p = prefix.clone();
                                p.push(v.clone());
                                p
                            })
                        })
                        .collect();
                }
                out
            }
        };
        let mut all: Vec<(usize, Vec<toml::Value>)> = (0..scenes)
            .flat_map(|s| per_scene.iter().map(move |v| (s, v.clone())))
            .collect();
        if let Some(sm) = self.sample {
            if sm.count < all.len() {
                // Partial Fisher–Yates with xorshift64*: a seed gives the same points on
                // every machine; kept in their original order.
                let mut state = sm.seed ^ 0x9E37_79B9_7F4A_7C15;
                let mut next = || {
                    state ^= state >> 12;
                    state ^= state << 25;
                    state ^= state >> 27;
                    state.wrapping_mul(0x2545_F491_4F6C_DD1D)
                };
                let mut idx: Vec<usize> = (0..all.len()).collect();
                for i in 0..sm.count {
                    let j = i + (next() % (idx.len() - i) as u64) as usize;
                    idx.swap(i, j);
                }
                let mut keep = idx[..sm.count].to_vec();
                keep.sort_unstable();
                all = keep.into_iter().map(|i| all[i].clone()).collect();
            }
        }
        Ok(all)
    }

    /// The resolved scene has the table the command drives.
    pub fn check_body(&self, p: &Params, index: usize) -> Result<(), Error> {
        let (has, table, command) = match self.command {
            Command::Run => (p.vehicle.is_some(), "vehicle", "run"),
            Command::Drawbar => (p.rig.is_some(), "rig", "drawbar"),
            Command::Plate => (p.plate.is_some(), "plate", "plate"),
        };
        if !has {
            return Err(Error::Argument(format!(
                "sweep point {index}: {} has no [{table}] table for command = \"{command}\"",
                p.source.display(),
            )));
        }
        // The body the point's run will build, built now: what only the body checks (the
        // rig's terrain length, the plate's targets, the vehicle on the terrain) fails the
        // plan, not the point.
        let built = match self.command {
            Command::Run => crate::sim::vehicle::VehicleRun::new(p).map(|_| ()),
            Command::Plate => crate::sim::plate::PlateRun::new(p).map(|_| ()),
            Command::Drawbar => {
                let slips = crate::sim::drawbar::parse_slips(self.slip.as_deref().unwrap_or(""))
                    .map_err(Error::Argument)?;
                crate::sim::drawbar::DrawbarRun::new(p, slips, self.passes.unwrap_or(1)).map(|_| ())
            }
        };
        built.map_err(|e| {
            Error::Argument(format!(
                "sweep point {index}: {}",
                crate::error::one_line(&e)
            ))
        })
    }
}

impl Axis {
    /// How many values the axis has, without expanding them.
    pub fn len(&self) -> usize {
        match (&self.values, self.range, self.log_range) {
            (Some(v), _, _) => v.len(),
            (_, Some([_, _, n]), _) | (_, _, Some([_, _, n])) => n as usize,
            _ => 0,
        }
    }

    /// Whether the axis has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis' values in order.
    pub fn values(&self) -> Vec<toml::Value> {
        if let Some(v) = &self.values {
            return v.clone();
        }
        let (lin, [lo, hi, n]) = match (self.range, self.log_range) {
            (Some(r), _) => (true, r),
            (_, Some(r)) => (false, r),
            _ => return Vec::new(),
        };
        let n = n as usize;
        (0..n)
            .map(|i| {
                let f = if n == 1 {
                    0.0
                } else {
                    i as f64 / (n - 1) as f64
                };
                let v = if lin {
                    lo + (hi - lo) * f
                } else {
                    10f64.powf(lo.log10() + (hi.log10() - lo.log10()) * f)
                };
                // 12 significant digits: 0.1 + 0.2 stays 0.3 in the manifest and the CSV.
                let v: f64 = format!("{v:.12e}").parse().unwrap_or(v);
                toml::Value::Float(v)
            })
            .collect()
    }
}

/// A TOML value as the VALUE of `--set KEY=VALUE`.
pub fn toml_literal(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("{s:?}"),
        toml::Value::Float(f) => {
            let s = format!("{f:?}");
            if s.contains(['.', 'e', 'E', 'n', 'i']) {
                s
            } else {
                format!("{s}.0")
            }
        }
        other => other.to_string(),
    }
}

/// A TOML value as JSON (the manifest's `overrides`).
pub fn to_json(v: &toml::Value) -> serde_json::Value {
    serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
}
