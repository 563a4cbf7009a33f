//! Scenes as written: the TOML schema (every table `deny_unknown_fields`), `--set`
//! overrides, and the range checks ([`validate`]) that
//! [`crate::params::Params`] runs on every resolved value. Every key is documented in
//! `scenes/README.md`.

mod drive;
mod flat_ends;
mod overrides;
pub mod presets;
mod resolve;
mod schema;
pub mod units;
pub mod validate;

pub use crate::error::SceneError;
pub use overrides::{apply_overrides, check_shape, key_path_ok, UNSET};
pub use schema::*;

use std::path::Path;

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Parse scene text (as if read from `path`) with overrides against the schema. Ranges are
/// checked when the scene is resolved ([`crate::params::Params::from_scene`]).
pub fn parse(text: &str, path: &Path, sets: &[String]) -> Result<Scene, SceneError> {
    let table = merged_table(text, path, sets)?;
    let resolved = resolved_toml(&table, path)?;
    let de = toml::Value::Table(table);
    let mut scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        SceneError::Schema {
            path: path.to_path_buf(),
            key: if key == "." {
                "(top level)".into()
            } else {
                key
            },
            reason: one_line(&e.into_inner().to_string()),
        }
    })?;
    if scene.scene.is_none() {
        scene.scene = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    }
    scene.source = path.to_path_buf();
    scene.overrides = sets.to_vec();
    scene.resolved = resolved;
    Ok(scene)
}

/// The scene keys that name an image file, relative to the scene's folder: (table, key).
/// A scene's resolved text makes them absolute; an FMU packs the files they name.
pub const IMAGE_KEYS: [(&str, &str); 2] = [("terrain", "heightmap"), ("soil_map", "image")];

/// The scene table after overrides and presets as TOML that reproduces the run from any
/// folder: `scene` written out (else a copy would take its own file's stem), and the
/// heightmap and soil-map image made absolute (they are relative to the scene's folder).
fn resolved_toml(table: &toml::Table, path: &Path) -> Result<String, SceneError> {
    let mut t = table.clone();
    if !t.contains_key("scene") {
        if let Some(stem) = path.file_stem() {
            t.insert(
                "scene".into(),
                toml::Value::String(stem.to_string_lossy().into_owned()),
            );
        }
    }
    // A scene named by its file name alone has the empty parent, which canonicalize
    // refuses: the current folder, or the paths would stay relative.
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    for (table, key) in IMAGE_KEYS {
        if let Some(toml::Value::Table(sub)) = t.get_mut(table) {
            if let Some(toml::Value::String(rel)) = sub.get(key) {
                let p = Path::new(rel);
                if p.is_relative() {
                    let abs = dir.join(p).display().to_string();
                    sub.insert(key.into(), toml::Value::String(abs));
                }
            }
        }
    }
    toml::to_string(&t).map_err(|e| SceneError::Syntax {
        path: path.to_path_buf(),
        reason: one_line(&e.to_string()),
    })
}

/// Scene text (as if read from `path`) with overrides and presets applied: what the
/// overrides make of the file, its paths as written ([`Scene::resolved`] makes them absolute).
fn merged_table(text: &str, path: &Path, sets: &[String]) -> Result<toml::Table, SceneError> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| SceneError::Syntax {
            path: path.to_path_buf(),
            reason: one_line(e.message()),
        })?;
    apply_overrides(&mut table, sets)?;
    presets::expand(&mut table, path)?;
    Ok(table)
}

/// The value at dotted key `key` (`soil.shear.kw_m`, `vehicle.tracks[0].length_m`) of the
/// scene text with its overrides, as JSON text (Python's `Scene.get`); `None` when the file
/// and the overrides leave it unset (its default applies, see `scenes/README.md`); a key
/// path no scene holds is refused as `--set` refuses it.
pub fn value_json(
    text: &str,
    path: &Path,
    sets: &[String],
    key: &str,
) -> Result<Option<String>, SceneError> {
    let mut at = toml::Value::Table(merged_table(text, path, sets)?);
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let i = rest.trim_end_matches(']').parse::<usize>().map_err(|_| {
                    SceneError::Schema {
                        path: path.to_path_buf(),
                        key: key.into(),
                        reason: format!("{part:?} is not NAME[INDEX]"),
                    }
                })?;
                (n, Some(i))
            }
            None => (part, None),
        };
        let Some(next) = at.get(name).cloned() else {
            return unset_or_unknown(text, path, sets, key);
        };
        at = match index {
            Some(i) => match next.get(i) {
                Some(v) => v.clone(),
                None => return Ok(None),
            },
            None => next,
        };
    }
    Ok(Some(serde_json::to_string(&at).map_err(|e| {
        SceneError::Syntax {
            path: path.to_path_buf(),
            reason: e.to_string(),
        }
    })?))
}

/// `None` for a key the scene leaves unset, or the refusal `--set KEY=…` would give a key
/// path no scene holds (a misspelt key read as its default otherwise). The probe sets it
/// to 0 and parses: a key that exists fails, if at all, on the value's type, not its name.
fn unset_or_unknown(
    text: &str,
    path: &Path,
    sets: &[String],
    key: &str,
) -> Result<Option<String>, SceneError> {
    let mut probe = sets.to_vec();
    probe.push(format!("{key}=0"));
    match parse(text, path, &probe) {
        Err(e @ SceneError::Schema { .. }) if e.to_string().contains("unknown field") => Err(e),
        _ => Ok(None),
    }
}

/// Read a scene file and apply overrides (schema-checked, not yet resolved).
pub fn load(path: &Path, sets: &[String]) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::Read {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    parse(&text, path, sets)
}
