//! Errors a caller can match on: a bad scene (named key, value, allowed range) and a run that
//! went non-finite (stage, step, cell).

use std::fmt;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The TOML did not parse, or a key was unknown or of the wrong type. `key` is the dotted
    /// path of the offending key (`structure[1].width`) when the error is about one.
    #[error("{}", fmt_parse(.key, .message, .line, .column, .suggestion))]
    Parse {
        key: Option<String>,
        message: String,
        line: Option<usize>,
        column: Option<usize>,
        suggestion: Option<String>,
    },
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

fn fmt_parse(
    key: &Option<String>,
    message: &str,
    line: &Option<usize>,
    column: &Option<usize>,
    suggestion: &Option<String>,
) -> String {
    let mut s = String::new();
    if let Some(key) = key {
        s.push_str(&format!("{key}: "));
    }
    if let (Some(l), Some(c)) = (line, column) {
        s.push_str(&format!("line {l}, column {c}: "));
    }
    s.push_str(message);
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
        SceneError::from_toml_at(err, text, None)
    }

    /// Convert a TOML error met at `path`, the dotted key as `serde_path_to_error` prints it
    /// ("." or empty for the root; for an unknown key it ends with that key). The suggestion
    /// for an unknown key is the nearest valid full key.
    pub fn from_toml_at(err: toml::de::Error, text: &str, path: Option<&str>) -> SceneError {
        let (line, column) = match err.span() {
            Some(span) => {
                let (l, c) = line_column(text, span.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        let message = err.message().trim().to_string();
        let key = path.filter(|p| !p.is_empty() && *p != ".").map(str::to_string);
        let suggestion = suggest_field(&message).map(|cand| match key.as_deref().and_then(|k| k.rsplit_once('.')) {
            Some((parent, _)) => format!("{parent}.{cand}"),
            None => cand,
        });
        SceneError::Parse { key, message, line, column, suggestion }
    }

    /// Attribute an error raised while applying a `--set` override to it.
    pub fn in_override(self, assignment: &str) -> SceneError {
        // Line and column would point into the re-serialized scene, not at anything the user wrote.
        let reason = match self {
            SceneError::Parse { key, message, suggestion, .. } => fmt_parse(&key, &message, &None, &None, &suggestion),
            other => other.to_string(),
        };
        SceneError::Override { assignment: assignment.to_string(), reason }
    }
}

/// 1-based line and column (in characters) of byte offset `at`; never panics, even when `at`
/// is past the end or inside a multi-byte character.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..at.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    // Count characters by their first bytes (UTF-8 continuation bytes are 0b10xxxxxx).
    let column = before[line_start..].iter().filter(|&&b| b & 0xC0 != 0x80).count() + 1;
    (line, column)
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

/// The stage of a step ([`crate::simulation`]) that produced a non-finite value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Advect,
    Pressure,
    Momentum,
    Force,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            Stage::Advect => "advect",
            Stage::Pressure => "pressure",
            Stage::Momentum => "momentum",
            Stage::Force => "force",
        })
    }
}

/// A run that produced a non-finite value, or was asked to do something it cannot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("non-finite {quantity} in stage '{stage}' at step {step} (t = {time} s), {location}")]
    NonFinite { stage: Stage, step: usize, time: f64, quantity: &'static str, location: String },
    /// The nonlinear solve of a step ended far from balance: its velocities are not a result.
    #[error(
        "momentum solve diverged at step {step} (t = {time} s): residual {residual:.3e} m/s at {location} after \
         {iterations} iterations; reduce time.dt (now {dt} s, try {suggested_dt} s)"
    )]
    Diverged { step: usize, time: f64, residual: f64, location: String, iterations: u32, dt: f64, suggested_dt: f64 },
    /// A linear system of the momentum solve was not positive definite in floating point.
    #[error(
        "momentum solve failed at step {step} (t = {time} s): linear system not positive definite at {location}; \
         reduce time.dt (now {dt} s) or raise solver.delta_min"
    )]
    NotPositiveDefinite { step: usize, time: f64, location: String, dt: f64 },
    /// An adaptive run whose step failed at every time step from the controller's down to
    /// `time.dt_min` ([`crate::step_control`]).
    #[error(
        "adaptive time step: the step from t = {time} s failed at every dt down to time.dt_min = {dt_min} s \
         ({attempts} attempts); last attempt: {last}"
    )]
    StepControl { time: f64, dt_min: f64, attempts: usize, last: Box<RunError> },
    #[error("invalid scene: {0}")]
    Scene(#[from] SceneError),
}

/// Range checks that name the key and the allowed range.
pub mod check {
    use super::SceneError;

    pub fn finite(key: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(SceneError::range(key, v, "a finite number"))
        }
    }
    pub fn positive(key: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(SceneError::range(key, v, "a finite number > 0"))
        }
    }
    pub fn non_negative(key: &str, v: f64) -> Result<(), SceneError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(SceneError::range(key, v, "a finite number >= 0"))
        }
    }
    pub fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(SceneError::range(key, v, format!("[{lo}, {hi}]")))
        }
    }
    pub fn in_range_open(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > lo && v < hi {
            Ok(())
        } else {
            Err(SceneError::range(key, v, format!("({lo}, {hi})")))
        }
    }
    pub fn in_range_open_closed(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > lo && v <= hi {
            Ok(())
        } else {
            Err(SceneError::range(key, v, format!("({lo}, {hi}]")))
        }
    }
}
