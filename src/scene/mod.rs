//! Scenes: the TOML schema (every table `deny_unknown_fields`), `--set` overrides and
//! validation with key paths. Every key is documented in `scenes/README.md`.

mod schema;
mod validate;

pub use schema::*;
pub use validate::soil_gpu;

use std::path::{Path, PathBuf};

/// A scene that cannot be used, always naming the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: cannot read scene: {reason}")]
    Read {
        /// The file.
        path: PathBuf,
        /// OS message.
        reason: String,
    },
    /// Not valid TOML.
    #[error("{path}: malformed TOML: {reason}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Parser message (one line).
        reason: String,
    },
    /// Wrong type, unknown key or missing key.
    #[error("{path}: {key}: {reason}")]
    Schema {
        /// The file.
        path: PathBuf,
        /// Dotted key path.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error("{path}: {key} = {value} is out of range; allowed {range}")]
    Range {
        /// The file.
        path: PathBuf,
        /// Dotted key path.
        key: String,
        /// The value given.
        value: String,
        /// The allowed range, e.g. "(0, 2]".
        range: String,
    },
    /// A malformed `--set` override.
    #[error("--set {arg}: {reason}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Apply `KEY.PATH=VALUE` overrides to a parsed TOML table. VALUE is read as a TOML value,
/// falling back to a plain string (so `--set soil.shear.model=wong` works unquoted).
pub fn apply_overrides(table: &mut toml::Table, sets: &[String]) -> Result<(), SceneError> {
    for arg in sets {
        let (key, raw) = arg.split_once('=').ok_or_else(|| SceneError::Override {
            arg: arg.clone(),
            reason: "expected KEY.PATH=VALUE".into(),
        })?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(|p| p.is_empty()) {
            return Err(SceneError::Override {
                arg: arg.clone(),
                reason: "empty key segment".into(),
            });
        }
        let value = match format!("v = {raw}").parse::<toml::Table>() {
            Ok(mut t) => t
                .remove("v")
                .unwrap_or_else(|| toml::Value::String(raw.to_string())),
            Err(_) => toml::Value::String(raw.trim().to_string()),
        };
        let parts: Vec<&str> = key.split('.').collect();
        let bad = |reason: String| SceneError::Override {
            arg: arg.clone(),
            reason,
        };
        let mut cur = &mut *table;
        for part in &parts[..parts.len() - 1] {
            // `name[i]` steps into the i-th table of an array of tables ([[vehicle.tracks]]).
            if let Some((name, idx)) = part.strip_suffix(']').and_then(|p| p.split_once('[')) {
                let i: usize = idx
                    .parse()
                    .map_err(|_| bad(format!("{part}: index must be a number")))?;
                let arr = match cur.get_mut(name) {
                    Some(toml::Value::Array(a)) => a,
                    _ => return Err(bad(format!("{name} is not an array of tables"))),
                };
                let len = arr.len();
                cur = match arr.get_mut(i) {
                    Some(toml::Value::Table(t)) => t,
                    Some(_) => return Err(bad(format!("{part} is not a table"))),
                    None => {
                        return Err(bad(format!("{part}: index out of range; allowed 0..{len}")))
                    }
                };
                continue;
            }
            let entry = cur
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            cur = match entry {
                toml::Value::Table(t) => t,
                _ => return Err(bad(format!("{part} is not a table"))),
            };
        }
        cur.insert(parts[parts.len() - 1].to_string(), value);
    }
    Ok(())
}

/// Parse scene text (as if read from `path`) with overrides, and validate it.
pub fn parse(text: &str, path: &Path, sets: &[String]) -> Result<Scene, SceneError> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| SceneError::Syntax {
            path: path.to_path_buf(),
            reason: one_line(e.message()),
        })?;
    apply_overrides(&mut table, sets)?;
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
    validate::validate(&scene, path)?;
    Ok(scene)
}

/// Read, override and validate a scene file.
pub fn load(path: &Path, sets: &[String]) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::Read {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    parse(&text, path, sets)
}

impl Scene {
    /// The grid this scene describes.
    pub fn grid_spec(&self) -> crate::grid::GridSpec {
        let t = &self.terrain;
        let nx = (t.size_m[0] / t.cell_m).round().max(1.0) as u32;
        let ny = (t.size_m[1] / t.cell_m).round().max(1.0) as u32;
        let [x0, y0] = t
            .origin_m
            .unwrap_or([-0.5 * nx as f32 * t.cell_m, -0.5 * ny as f32 * t.cell_m]);
        crate::grid::GridSpec {
            nx,
            ny,
            cell_m: t.cell_m,
            x0,
            y0,
        }
    }

    /// The original surface (loads the heightmap, relative to the scene file).
    pub fn initial_surface(
        &self,
    ) -> Result<crate::grid::InitialSurface, crate::grid::SurfaceError> {
        use crate::grid::InitialSurface;
        let t = &self.terrain;
        Ok(match t.surface {
            SurfaceKind::Flat => InitialSurface::Flat { height: t.height_m },
            SurfaceKind::Plane => InitialSurface::Plane {
                height: t.height_m,
                tan_x: t.slope_x_deg.to_radians().tan(),
                tan_y: t.slope_y_deg.to_radians().tan(),
            },
            SurfaceKind::Heightmap => {
                let rel = t.heightmap.clone().unwrap_or_default();
                let path = self.source.parent().map(|d| d.join(&rel)).unwrap_or(rel);
                InitialSurface::heightmap(&path, t.heightmap_scale_m.unwrap_or(1.0), t.height_m)?
            }
        })
    }

    /// The kernels' soil record.
    pub fn soil_gpu(&self) -> Result<crate::soil::SoilGpu, SceneError> {
        soil_gpu(&self.soil, &self.source)
    }
}
