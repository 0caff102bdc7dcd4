//! `--set KEY=VALUE` overrides: a dotted key path (`rheology.friction_angle_deg`,
//! `structure[1].center`) and a TOML value. The scene is turned into a TOML tree, the values are
//! set, and the tree is parsed again, so an override meets the same checks as a file.

use super::Scene;
use crate::error::SceneError;

impl Scene {
    /// Apply one override, e.g. `rheology.friction_angle_deg=35`.
    pub fn with_override(&self, assignment: &str) -> Result<Scene, SceneError> {
        self.with_overrides(&[assignment])
    }

    /// Apply several overrides, then validate once, so that together they may change things
    /// that must agree (shrink the domain and the ice with it). An unknown key or a wrong type
    /// is reported against its own assignment; a range error against the assignment that set
    /// that key, or on its own when the key was not set directly.
    pub fn with_overrides<S: AsRef<str>>(&self, assignments: &[S]) -> Result<Scene, SceneError> {
        let mut root = toml::Value::try_from(self).expect("a scene always converts to TOML");
        let mut keys = Vec::with_capacity(assignments.len());
        for a in assignments {
            let a = a.as_ref();
            let key = assign(&mut root, a)?;
            parse(&root).map_err(|e| e.in_override(a))?;
            keys.push((key, a));
        }
        let scene = parse(&root)?;
        scene.validate().map_err(|e| match &e {
            SceneError::Range { key, .. } => match keys.iter().rev().find(|(k, _)| k == key) {
                Some((_, a)) => e.in_override(a),
                None => e,
            },
            _ => e,
        })?;
        Ok(scene)
    }
}

/// Deserialize (with the key paths of errors) without validating.
fn parse(root: &toml::Value) -> Result<Scene, SceneError> {
    let text = toml::to_string(root).expect("a TOML tree serializes");
    let de = toml::Deserializer::parse(&text).map_err(|e| SceneError::from_toml_in(e, &text))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        SceneError::from_toml_at(e.into_inner(), &text, Some(&path))
    })
}

/// Set the value of `assignment` in `root`; returns the key as written (trimmed).
fn assign(root: &mut toml::Value, assignment: &str) -> Result<String, SceneError> {
    let bad = |reason: String| SceneError::Override { assignment: assignment.to_string(), reason };
    let (path, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. rheology.friction_angle_deg=35".into()))?;
    let (path, value_text) = (path.trim(), value.trim());
    if path.is_empty() {
        return Err(bad("the key before '=' is empty".into()));
    }
    // A bare word that is not TOML (square, direct) is taken as a string.
    let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value_text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value_text.to_string()));
    let parts: Vec<&str> = path.split('.').collect();
    let mut node = root;
    for (n, part) in parts.iter().enumerate() {
        let so_far = parts[..n].join(".");
        let (name, index) = split_index(part).ok_or_else(|| bad(format!("'{part}' is not NAME or NAME[INDEX]")))?;
        let here = if so_far.is_empty() { name.to_string() } else { format!("{so_far}.{name}") };
        let table = node.as_table_mut().ok_or_else(|| bad(format!("'{so_far}' is a value, not a table")))?;
        let last = n + 1 == parts.len();
        if last && index.is_none() {
            table.insert(name.to_string(), value);
            return Ok(path.to_string());
        }
        node = table.entry(name.to_string()).or_insert_with(|| toml::Value::Table(Default::default()));
        match index {
            Some(k) => {
                let array = node.as_array_mut().ok_or_else(|| {
                    bad(format!("'{here}' is a single table, not an array of [[{name}]] tables: drop the [{k}]"))
                })?;
                let len = array.len();
                node = array
                    .get_mut(k)
                    .ok_or_else(|| bad(format!("'{here}' has {len} entries, so [{k}] is out of range")))?;
            }
            None if node.is_array() => {
                return Err(bad(format!(
                    "'{here}' is an array of [[{name}]] tables: write {name}[INDEX].{}, INDEX from 0",
                    parts[n + 1..].join(".")
                )));
            }
            None => {}
        }
    }
    // The path ended in an index: replace that whole entry.
    *node = value;
    Ok(path.to_string())
}

/// `name` or `name[index]`.
fn split_index(part: &str) -> Option<(&str, Option<usize>)> {
    match part.split_once('[') {
        None => Some((part, None)),
        Some((name, rest)) => Some((name, Some(rest.strip_suffix(']')?.trim().parse().ok()?))),
    }
}
