//! `--set KEY.PATH=VALUE` overrides, applied to the parsed TOML before it meets the schema,
//! so an override is checked exactly like a key written in the file.

use super::SceneError;

/// The prefix that marks an override as an unset (`--unset KEY` is passed on as `~KEY`).
pub const UNSET: char = '~';

/// Whether `key` is a key path as scenes spell them: names of ASCII letters, digits, `_` and
/// `-`, joined by `.`, each optionally indexed `[i]` or `[*]` (every entry:
/// `vehicle.tracks[*].grouser_h_m`). An API
/// that builds `KEY=VALUE` from a key it is handed checks it first: a key holding `=` would
/// be split there.
pub fn key_path_ok(key: &str) -> bool {
    let name_ok = |n: &str| {
        !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    !key.is_empty()
        && key.split('.').all(
            |part| match part.strip_suffix(']').and_then(|p| p.split_once('[')) {
                Some((name, idx)) => {
                    name_ok(name)
                        && (idx == "*"
                            || !idx.is_empty() && idx.chars().all(|c| c.is_ascii_digit()))
                }
                None => name_ok(part),
            },
        )
}

/// Whether `arg` has an override's shape: `KEY.PATH=VALUE`, or `~KEY.PATH` (an unset), with
/// no empty key segment; refused as [`apply_overrides`] would refuse it. What the value is
/// and whether the key is the scene's are checked when it is applied. A caller that holds
/// overrides for later (a sweep's plan) checks them at once with this.
pub fn check_shape(arg: &str) -> Result<(), SceneError> {
    let (key, unset) = match arg.strip_prefix(UNSET) {
        Some(k) => (k, true),
        None => match arg.split_once('=') {
            Some((k, _)) => (k, false),
            None => {
                return Err(SceneError::Override {
                    arg: arg.to_string(),
                    reason: "expected KEY.PATH=VALUE".into(),
                })
            }
        },
    };
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|p| p.is_empty()) {
        let reason = "empty key segment".to_string();
        return Err(match unset {
            true => SceneError::Unset {
                key: key.to_string(),
                reason,
            },
            false => SceneError::Override {
                arg: arg.to_string(),
                reason,
            },
        });
    }
    Ok(())
}

/// Apply `KEY.PATH=VALUE` overrides to a parsed TOML table. VALUE is read as a TOML value,
/// falling back to a plain string (so `--set soil.shear.model=wong` works unquoted).
/// `soil.preset=NAME` replaces the whole `[soil]` table by `{ preset = NAME }` and is
/// applied before every other override, so `--set soil.c_pa=…` lands on the preset whatever
/// the order; `~KEY.PATH` (from `--unset`, which the CLI passes after every `--set`) removes
/// a key. The rest apply in order (docs/guide.md, "Soils by name"). `name[i]` picks the
/// i-th entry of an array of tables, `name[*]` every entry.
pub fn apply_overrides(table: &mut toml::Table, sets: &[String]) -> Result<(), SceneError> {
    let is_preset = |a: &String| {
        a.split_once('=')
            .is_some_and(|(k, _)| k.trim() == "soil.preset")
    };
    let is_unset = |a: &String| a.starts_with(UNSET);
    let ordered = sets
        .iter()
        .filter(|a| is_preset(a))
        .chain(sets.iter().filter(|a| !is_preset(a)));
    for arg in ordered {
        if is_unset(arg) {
            unset(table, arg)?;
            continue;
        }
        if is_preset(arg) {
            table.insert("soil".into(), toml::Value::Table(toml::Table::new()));
        }
        check_shape(arg)?;
        let (key, raw) = arg.split_once('=').expect("an override's shape holds '='");
        let key = key.trim();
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
        set_path(table, &parts, &value).map_err(bad)?;
    }
    Ok(())
}

/// Set `parts` (a key path split at `.`) in `cur` to `value`: `name[i]` steps into the i-th
/// table of an array of tables ([[vehicle.tracks]]), `name[*]` into each of them.
fn set_path(cur: &mut toml::Table, parts: &[&str], value: &toml::Value) -> Result<(), String> {
    let (part, rest) = (parts[0], &parts[1..]);
    if rest.is_empty() {
        cur.insert(part.to_string(), value.clone());
        return Ok(());
    }
    if let Some((name, idx)) = part.strip_suffix(']').and_then(|p| p.split_once('[')) {
        let arr = match cur.get_mut(name) {
            Some(toml::Value::Array(a)) => a,
            _ => return Err(format!("{name} is not an array of tables")),
        };
        let len = arr.len();
        let picked: Vec<usize> = if idx == "*" {
            if len == 0 {
                return Err(format!("{part}: {name} has no entries"));
            }
            (0..len).collect()
        } else {
            let i: usize = idx
                .parse()
                .map_err(|_| format!("{part}: index must be a number or *"))?;
            if i >= len {
                return Err(format!("{part}: index out of range; allowed 0..{len}"));
            }
            vec![i]
        };
        for i in picked {
            match &mut arr[i] {
                toml::Value::Table(t) => set_path(t, rest, value)?,
                _ => return Err(format!("{name}[{i}] is not a table")),
            }
        }
        return Ok(());
    }
    let entry = cur
        .entry(part.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    match entry {
        toml::Value::Table(t) => set_path(t, rest, value),
        _ => Err(format!("{part} is not a table")),
    }
}

/// Remove the key `~KEY.PATH` names (`name[i]` steps into an array of tables). A key that
/// is not there is an error: a typo must not pass silently.
fn unset(table: &mut toml::Table, arg: &str) -> Result<(), SceneError> {
    check_shape(arg)?;
    let key = arg.trim_start_matches(UNSET).trim();
    let bad = |reason: String| SceneError::Unset {
        key: key.to_string(),
        reason,
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = &mut *table;
    for part in &parts[..parts.len() - 1] {
        let next = match part.strip_suffix(']').and_then(|p| p.split_once('[')) {
            Some((name, idx)) => {
                let i: usize = idx
                    .parse()
                    .map_err(|_| bad(format!("{part}: index must be a number")))?;
                cur.get_mut(name)
                    .and_then(|v| v.as_array_mut())
                    .and_then(|a| a.get_mut(i))
            }
            None => cur.get_mut(*part),
        };
        cur = match next {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(bad(format!("{part} is not a table of the scene"))),
        };
    }
    let last = parts[parts.len() - 1];
    if cur.remove(last).is_none() {
        let mut keys: Vec<&String> = cur.keys().collect();
        keys.sort();
        let keys: Vec<&str> = keys.iter().map(|s| s.as_str()).collect();
        let parent = parts[..parts.len() - 1].join(".");
        let within = if parent.is_empty() {
            "its top level".to_string()
        } else {
            format!("[{parent}]")
        };
        return Err(bad(format!(
            "the scene does not set it; {within} sets: {}",
            keys.join(", ")
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> toml::Table {
        "[vehicle]\nmass_kg = 1.0\n[[vehicle.tracks]]\nname = \"a\"\nw = 1.0\n[[vehicle.tracks]]\nname = \"b\"\nw = 1.0\n"
            .parse()
            .unwrap()
    }

    fn ws(t: &toml::Table) -> Vec<f64> {
        t["vehicle"]["tracks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["w"].as_float().unwrap())
            .collect()
    }

    /// `tracks[*]` sets the key in every entry, `tracks[1]` in one; a bad index is refused.
    #[test]
    fn a_star_index_sets_every_entry() {
        let mut t = table();
        apply_overrides(&mut t, &["vehicle.tracks[*].w=2.5".into()]).unwrap();
        assert_eq!(ws(&t), vec![2.5, 2.5]);
        apply_overrides(&mut t, &["vehicle.tracks[1].w=4.0".into()]).unwrap();
        assert_eq!(ws(&t), vec![2.5, 4.0]);
        for bad in [
            "vehicle.tracks[2].w=1.0",
            "vehicle.tracks[x].w=1.0",
            "vehicle.nope[*].w=1",
        ] {
            let e = apply_overrides(&mut t, &[bad.into()])
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(bad.split('=').next().unwrap()) || e.contains("tracks"),
                "{e}"
            );
        }
        assert!(key_path_ok("vehicle.tracks[*].grouser_h_m"));
        assert!(!key_path_ok("vehicle.tracks[].w"));
    }
}
