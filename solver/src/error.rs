//! Errors a caller can match on: a bad scene (named key, value, allowed range) and a run that
//! went non-finite (stage, step, cell).

use std::fmt;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The TOML did not parse, or a key was unknown or of the wrong type.
    #[error("{}", fmt_parse(.message, .line, .column, .suggestion))]
    Parse { message: String, line: Option<usize>, column: Option<usize>, suggestion: Option<String> },
    /// A value outside its allowed range.
    #[error("{key} = {value}: allowed is {allowed}")]
    Range { key: String, value: String, allowed: String },
    /// The scene would need more memory than we agree to allocate.
    #[error("scene too large: {what}; {limit}")]
    TooLarge { what: String, limit: String },
    /// A `--set KEY=VALUE` override that could not be applied.
    #[error("--set {assignment}: {reason}")]
    Override { assignment: String, reason: String },
}

fn fmt_parse(message: &str, line: &Option<usize>, column: &Option<usize>, suggestion: &Option<String>) -> String {
    let mut s = match (line, column) {
        (Some(l), Some(c)) => format!("line {l}, column {c}: {message}"),
        _ => message.to_string(),
    };
    if let Some(hint) = suggestion {
        s.push_str(&format!(" (did you mean `{hint}`?)"));
    }
    s
}

impl SceneError {
    pub fn range(key: &str, value: impl fmt::Display, allowed: impl Into<String>) -> SceneError {
        SceneError::Range { key: key.to_string(), value: value.to_string(), allowed: allowed.into() }
    }

    /// Convert a TOML error, with line and column (1-based) from its span in `text`.
    pub fn from_toml_in(err: toml::de::Error, text: &str) -> SceneError {
        let (line, column) = match err.span() {
            Some(span) => {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.len() - before.rfind('\n').map_or(0, |p| p + 1) + 1;
                (Some(line), Some(column))
            }
            None => (None, None),
        };
        let message = err.message().trim().to_string();
        let suggestion = suggest_field(&message);
        SceneError::Parse { message, line, column, suggestion }
    }

    /// Attribute an error raised while applying a `--set` override to it.
    pub fn in_override(self, assignment: &str) -> SceneError {
        let reason = match self {
            SceneError::Parse { message, suggestion, .. } => fmt_parse(&message, &None, &None, &suggestion),
            other => other.to_string(),
        };
        SceneError::Override { assignment: assignment.to_string(), reason }
    }
}

/// From serde's "unknown field `x`, expected one of `a`, `b`", the expected name nearest to x.
fn suggest_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let (given, expected) = rest.split_once('`')?;
    expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|cand| (edit_distance(given, cand), cand))
        .filter(|(d, cand)| *d <= (cand.len().max(given.len()) / 2).max(2))
        .min()
        .map(|(_, c)| c.to_string())
}

/// Levenshtein distance, for key suggestions only.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// A run that produced a non-finite value, or was asked to do something it cannot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("non-finite {quantity} in stage '{stage}' at step {step} (t = {time} s), {location}")]
    NonFinite { stage: &'static str, step: usize, time: f64, quantity: &'static str, location: String },
    #[error("invalid scene: {0}")]
    Scene(#[from] SceneError),
}

/// Range checks that name the key and the allowed range.
pub mod check {
    use super::SceneError;

    pub fn finite(key: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() { Ok(()) } else { Err(SceneError::range(key, v, "a finite number")) }
    }
    pub fn positive(key: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err(SceneError::range(key, v, "a finite number > 0")) }
    }
    pub fn non_negative(key: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(SceneError::range(key, v, "a finite number >= 0")) }
    }
    pub fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(SceneError::range(key, v, format!("[{lo}, {hi}]")))
        }
    }
    pub fn in_range_open(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > lo && v < hi { Ok(()) } else { Err(SceneError::range(key, v, format!("({lo}, {hi})"))) }
    }
    pub fn in_range_open_closed(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > lo && v <= hi { Ok(()) } else { Err(SceneError::range(key, v, format!("({lo}, {hi}]"))) }
    }
}
