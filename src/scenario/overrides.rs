//! `--set key.path=value` overrides, applied to the parsed TOML before it is deserialised, so
//! an override is validated exactly like the file.

use toml::{Table, Value};

use super::locate::{parse_path, Seg};

/// A `--set` that is not `KEY=VALUE` of a known field, or whose value does not parse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--set {}: {}", super::ranges::tame(arg), super::ranges::tame(reason))]
pub struct OverrideError {
    /// The argument as given.
    pub arg: String,
    /// What is wrong with it.
    pub reason: String,
}

/// Parses the right-hand side as a TOML value (`5`, `0.9`, `true`, `[1, 2]`, `"text"`); a bare
/// word that is not TOML is taken as a string (`--set soil.preset=dry-sand`).
fn parse_value(raw: &str) -> Value {
    let doc = format!("v = {raw}");
    match doc.parse::<Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    }
}

/// Applies one `path=value` override. Returns the field path it set.
pub fn apply(root: &mut Table, arg: &str) -> Result<String, OverrideError> {
    let err = |reason: String| OverrideError {
        arg: arg.to_string(),
        reason,
    };
    let (path, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected key.path=value".into()))?;
    let path = path.trim();
    let segs = parse_path(path);
    if segs.is_empty() {
        return Err(err("empty field path".into()));
    }
    let value = parse_value(raw.trim());
    set_in_table(root, &segs, value).map_err(err)?;
    Ok(path.to_string())
}

fn set_in_table(t: &mut Table, segs: &[Seg], value: Value) -> Result<(), String> {
    match segs {
        [Seg::Key(k)] => {
            t.insert(k.clone(), value);
            Ok(())
        }
        [Seg::Key(k), rest @ ..] => {
            let child = t
                .entry(k.clone())
                .or_insert_with(|| Value::Table(Table::new()));
            set_in_value(child, rest, value)
        }
        [Seg::Index(i), ..] => Err(format!("[{i}] must follow a field name")),
        [] => Err("empty field path".into()),
    }
}

fn set_in_value(v: &mut Value, segs: &[Seg], value: Value) -> Result<(), String> {
    match (v, segs.first()) {
        (Value::Table(t), Some(Seg::Key(_))) => set_in_table(t, segs, value),
        (Value::Array(a), Some(Seg::Index(i))) => {
            let len = a.len();
            let slot = a.get_mut(*i).ok_or_else(|| {
                format!("index [{i}] is out of range (the array has {len} entries)")
            })?;
            if segs.len() == 1 {
                *slot = value;
                Ok(())
            } else {
                set_in_value(slot, &segs[1..], value)
            }
        }
        (_, Some(Seg::Key(k))) => Err(format!("cannot set `{k}`: its parent is not a table")),
        (_, Some(Seg::Index(i))) => Err(format!("[{i}] indexes something that is not an array")),
        (_, None) => Err("empty field path".into()),
    }
}

/// Applies every override in order; returns the paths set.
pub(crate) fn apply_all(root: &mut Table, args: &[String]) -> Result<Vec<String>, OverrideError> {
    args.iter().map(|a| apply(root, a)).collect()
}
