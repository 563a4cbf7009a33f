//! `--set KEY.PATH=VALUE` overrides, applied to the parsed TOML before it meets the schema,
//! so an override is checked exactly like a key written in the file.

use super::SceneError;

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
