//! The soil library (`soils/library.toml`, built into the binary): named soils that a scene
//! selects with `soil.preset = "NAME"` (docs/guide.md, "Soils by name").
//!
//! The rule for what replaces what:
//! - a preset is a whole `[soil]` table; keys written beside `preset` in the scene file,
//!   and `--set soil.KEY=…`, override single keys of it;
//! - `--set soil.preset=NAME` replaces the scene's whole `[soil]` table (its moduli, its
//!   shear law, everything) by the preset; the other `--set soil.…` still apply on top;
//! - `--set soil.KEY=…` without a preset replaces that one key and nothing else;
//! - `--unset KEY` removes a key, so its default (or the preset's value) applies.

use super::SceneError;
use std::path::Path;

/// The library's text (kept in the repository as `soils/library.toml`).
pub const LIBRARY: &str = include_str!("../../soils/library.toml");

/// One named soil.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// The name for `soil.preset`.
    pub name: String,
    /// Where the numbers come from (table and row).
    pub source: String,
    /// What was chosen rather than read from the source.
    pub note: String,
    /// The `[soil]` table it stands for.
    pub soil: toml::Table,
}

/// Every preset, by name.
pub fn all() -> Vec<Preset> {
    let lib: toml::Table = match LIBRARY.parse() {
        Ok(t) => t,
        // The library is part of the build and parsed by a test; an unreadable one is empty.
        Err(_) => return Vec::new(),
    };
    let text = |t: &toml::Table, k: &str| {
        t.get(k)
            .and_then(|v| v.as_str())
            .unwrap_or_default()
            .to_string()
    };
    lib.iter()
        .filter_map(|(name, v)| {
            let t = v.as_table()?;
            Some(Preset {
                name: name.clone(),
                source: text(t, "source"),
                note: text(t, "note"),
                soil: t.get("soil")?.as_table()?.clone(),
            })
        })
        .collect()
}

/// The preset called `name`.
pub fn get(name: &str) -> Option<Preset> {
    all().into_iter().find(|p| p.name == name)
}

/// Keys of `over` laid over `base`, sub-tables merged key by key.
fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Expand `soil.preset` in a parsed scene: the preset's table with the scene's own soil
/// keys laid over it. `preset` itself stays, so the resolved scene says where it came from.
pub fn expand(table: &mut toml::Table, path: &Path) -> Result<(), SceneError> {
    let Some(toml::Value::Table(soil)) = table.get_mut("soil") else {
        return Ok(());
    };
    let Some(v) = soil.get("preset") else {
        return Ok(());
    };
    let bad = |reason: String| SceneError::Schema {
        path: path.to_path_buf(),
        key: "soil.preset".into(),
        reason,
    };
    let Some(name) = v.as_str() else {
        return Err(bad(format!(
            "{v} is not a name; allowed: {}",
            names().join(", ")
        )));
    };
    let Some(p) = get(name) else {
        return Err(bad(format!(
            "unknown soil {name:?}; allowed: {} ({} lists them)",
            names().join(", "),
            crate::face::pick("`rutgrid soils`", "`rutgrid.soils()`")
        )));
    };
    let mut merged = p.soil;
    merge(&mut merged, soil);
    *soil = merged;
    Ok(())
}

/// The presets' names.
pub fn names() -> Vec<String> {
    all().into_iter().map(|p| p.name).collect()
}

/// What `rutgrid soils` prints: without a name, one line per preset (name, source); with
/// one, that soil as a `[soil]` table under its source and note, to paste into a scene.
pub fn listing(name: Option<&str>) -> Result<String, crate::error::Error> {
    let Some(n) = name else {
        let lines: Vec<String> = all()
            .iter()
            .map(|p| format!("{:<26} {}", p.name, p.source))
            .collect();
        return Ok(lines.join("\n"));
    };
    let p = get(n).ok_or_else(|| {
        crate::error::Error::Argument(format!(
            "soils {n}: no such soil; allowed: {}",
            names().join(", ")
        ))
    })?;
    let mut doc = toml::Table::new();
    doc.insert("soil".into(), toml::Value::Table(p.soil));
    let table = toml::to_string(&doc).unwrap_or_default();
    Ok(format!(
        "# {}\n# {}\n{}",
        p.source,
        p.note,
        table.trim_end()
    ))
}
