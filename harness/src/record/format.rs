//! The names a recording is made of (its topics, metadata keys and format tag), what it holds
//! ([`Recording`]) and why one cannot be read or written: shared by the reader and the writer,
//! so that neither imports the other or their parent.

use std::collections::BTreeMap;
use std::path::PathBuf;

use icepic_solver::{Scene, SceneError};
use serde_json::Value;

use super::provenance::Provenance;

/// Written into every file's `icepic.run` metadata; bump when the layout changes.
pub const FORMAT: &str = "icepic-run/1";
pub const FORCE_TOPIC: &str = "/force";
pub const DIAGNOSTICS_TOPIC: &str = "/diagnostics";
pub const RUN_METADATA: &str = "icepic.run";
pub const GOLDEN_METADATA: &str = "icepic.golden";

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The run produced something we refuse to store.
    #[error("refusing to record: {0}")]
    Refused(String),
    /// The file could not be read.
    #[error("{}: cannot read: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// The file's content is not a valid icepic recording.
    #[error("{}: {source}", .path.display())]
    Decode { path: PathBuf, source: Box<DecodeError> },
    /// Writing the file failed.
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
}

/// The scene file as given, stored as an attachment.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFile {
    pub name: String,
    pub text: String,
}

/// What to write besides the run itself.
#[derive(Debug, Clone)]
pub struct RecordingInput<'a> {
    pub scene: &'a Scene,
    pub scene_file: Option<SceneFile>,
    /// The `--set KEY=VALUE` overrides applied to the scene file.
    pub overrides: &'a [String],
    pub provenance: Provenance,
    /// For golden files: `icepic.golden` metadata (name, tolerances).
    pub golden: Option<BTreeMap<String, String>>,
}

/// A recording read back (or a fresh run in the same form, see [`Recording::from_run`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// `icepic.run` metadata.
    pub run: BTreeMap<String, String>,
    /// `icepic.golden` metadata, if present.
    pub golden: Option<BTreeMap<String, String>>,
    /// Log times (ns) and messages of `/force` and `/diagnostics`, in step order (no
    /// diagnostics when the scene has `record.diagnostics = false`).
    pub force_times: Vec<u64>,
    pub force: Vec<Value>,
    pub diagnostics: Vec<Value>,
    pub attachments: Vec<SceneFile>,
}

/// Why MCAP bytes are not a readable icepic recording (each message says what is wrong).
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    #[error("empty file (not an MCAP file)")]
    Empty,
    #[error("not a valid MCAP file: {0}")]
    NotMcap(#[source] mcap::McapError),
    #[error("corrupt or truncated MCAP file: {0}")]
    Corrupt(#[source] mcap::McapError),
    #[error("not a complete MCAP file (truncated?): {0}")]
    NoFooter(#[source] mcap::McapError),
    #[error("no summary section (not written by icepic)")]
    NoSummary,
    #[error("no data-end record before the summary (corrupt)")]
    NoDataEnd,
    #[error("data section CRC mismatch (stored {stored:08x}, computed {computed:08x}): the file is corrupt")]
    DataCrc { stored: u32, computed: u32 },
    #[error("summary CRC mismatch (stored {stored:08x}, computed {computed:08x}): the file is corrupt")]
    SummaryCrc { stored: u32, computed: u32 },
    #[error("{topic} message {sequence} is not JSON: {source}")]
    MessageNotJson { topic: String, sequence: u32, source: serde_json::Error },
    #[error("message on unknown channel {0}")]
    UnknownChannel(u16),
    #[error("attachment {name} is not UTF-8")]
    AttachmentNotUtf8 { name: String },
    #[error("no '{RUN_METADATA}' metadata record (not an icepic recording)")]
    NoRunMetadata,
    #[error("format {found:?}, expected {FORMAT:?}")]
    Format { found: Option<String> },
    #[error("'{RUN_METADATA}' metadata lacks '{0}'")]
    MissingRunKey(&'static str),
    #[error("settings_hash does not match the stored scene")]
    HashMismatch,
    #[error("stored scene does not parse: {0}")]
    StoredScene(#[source] Box<SceneError>),
    #[error("no {FORCE_TOPIC} messages")]
    NoForce,
    #[error("{FORCE_TOPIC} ends at t = {last} s, but the stored adaptive scene runs to {duration} s (truncated?)")]
    AdaptiveTruncated { last: f64, duration: f64 },
    #[error("{messages} {FORCE_TOPIC} messages, but the stored scene has {steps} steps (truncated?)")]
    StepCount { messages: usize, steps: usize },
    #[error(
        "{diagnostics} {DIAGNOSTICS_TOPIC} messages do not match the {force} {FORCE_TOPIC} messages (record.diagnostics = {recorded})"
    )]
    DiagnosticsCount { diagnostics: usize, force: usize, recorded: bool },
    #[error("force log times are not increasing")]
    TimesNotIncreasing,
}

/// Simulation time (s) as an MCAP log time (ns).
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round() as u64
}
