//! A run as an MCAP file: the force history and the per-step diagnostics as JSON messages, the
//! resolved scene and the provenance as metadata, the scene file as an attachment.
//!
//! Layout (format `icepic-run/1`):
//! - channel `/force`, schema `icepic.ForceSample` (jsonschema): one message per step with
//!   `t, fx, fy, fx_line, fy_line, max_stress` (s, N, N/m), as [`icepic_solver::ForceSample`];
//! - channel `/diagnostics`, schema `icepic.StepDiagnostics`: one message per step, the serde
//!   form of [`icepic_solver::StepDiagnostics`] (pseudo-iterations, SOR sweeps, residual history,
//!   ice volume and area, outflow, ridging, wall-clock stage times);
//! - log and publish times are the simulation time in nanoseconds, the sequence is the step;
//! - metadata `icepic.run`: the resolved scene (TOML), its FNV-1a hash, solver version, git
//!   commit, build profile, creation date, the `--set` overrides and the run summary;
//! - metadata `icepic.golden` (golden files only): the golden's name and per-field tolerances;
//! - attachment: the scene file as given (or the resolved scene for the built-in default).
//! - optional further JSON channels ([`ExtraChannel`]), e.g. the field snapshots `/fields/cells`
//!   and `/fields/nodes` (`foxglove.Grid`) that `icepic run` writes when `record.fields_every > 0`.
//!
//! Messages are chunked and zstd-compressed, with chunk and data-section CRCs; the writer is
//! single-threaded and the header's library string is pinned, so a file's bytes depend only on
//! its content. Numbers are written by serde_json with the `float_roundtrip` feature on
//! reading: every f64 comes back bit for bit.
//!
//! Reading checks everything it can: magic at both ends, chunk CRCs, the data-section CRC, the
//! schemas and channels, one message per step on both channels, and the metadata. Any failure
//! is a [`RecordingError`] naming the file.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use icepic_solver::{RunOutput, Scene};
use serde_json::Value;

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
    /// Reading or writing the file failed, or its content is not a valid icepic recording.
    #[error("{}: {reason}", .path.display())]
    File { path: PathBuf, reason: String },
}

impl RecordingError {
    fn file(path: &Path, reason: impl Into<String>) -> RecordingError {
        RecordingError::File { path: path.to_path_buf(), reason: reason.into() }
    }
}

/// Where a run came from, recorded in the `icepic.run` metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    pub solver_version: String,
    /// `git rev-parse HEAD` of the source tree, with `+dirty` when tracked files are modified.
    pub git_commit: Option<String>,
    /// `release` or `debug-assertions` (dev and test profiles).
    pub build_profile: String,
    /// UTC, RFC 3339, to the second.
    pub created_utc: String,
}

impl Provenance {
    /// The provenance of this process: solver version, build profile, date, and the git commit
    /// of the source tree this binary was built from when that tree is still there.
    pub fn current() -> Provenance {
        Provenance {
            solver_version: icepic_solver::VERSION.to_string(),
            git_commit: SOURCE_COMMIT.get_or_init(|| git_commit(Path::new(env!("CARGO_MANIFEST_DIR")))).clone(),
            build_profile: if cfg!(debug_assertions) { "debug-assertions" } else { "release" }.to_string(),
            created_utc: utc_now(),
        }
    }
}

/// Asked once per process, so that the golden files a refresh writes do not make the runs
/// after them look "dirty".
static SOURCE_COMMIT: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();

/// `git rev-parse HEAD` in `dir`, or `None` without git or outside a repository; `+dirty` when
/// tracked files other than `golden/*.mcap` differ from it.
pub fn git_commit(dir: &Path) -> Option<String> {
    let run = |args: &[&str]| {
        let out = std::process::Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
        out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    let head = run(&["rev-parse", "HEAD"])?;
    let dirty = run(&["status", "--porcelain", "--untracked-files=no", "--", ":(top)", ":(top,exclude)golden/*.mcap"])
        .is_some_and(|s| !s.is_empty());
    Some(if dirty { format!("{head}+dirty") } else { head })
}

/// The current UTC time as `YYYY-MM-DDTHH:MM:SSZ` (civil-from-days, H. Hinnant's algorithm).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem / 60 % 60, rem % 60)
}

/// FNV-1a, 64 bit, of the resolved scene TOML, as `fnv1a64:<16 hex digits>`. Not a
/// cryptographic hash: it answers "were these two runs set up alike?" at a glance, and the full
/// TOML is stored beside it for anything stronger. Written out here (six lines) rather than
/// taken from a crate, so that its value can never change under a dependency upgrade.
pub fn settings_hash(scene_toml: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in scene_toml.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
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
    /// Log times (ns) and messages of `/force` and `/diagnostics`, in step order.
    pub force_times: Vec<u64>,
    pub force: Vec<Value>,
    pub diagnostics: Vec<Value>,
    pub attachments: Vec<SceneFile>,
}

impl Recording {
    /// The resolved scene TOML.
    pub fn scene_toml(&self) -> &str {
        self.run.get("scene_toml").map_or("", String::as_str)
    }

    /// A fresh run in the form a file reads back as (same JSON values, bit for bit).
    pub fn from_run(out: &RunOutput, input: &RecordingInput) -> Result<Recording, RecordingError> {
        check_storable(out)?;
        let force = out.forces.iter().map(|f| serde_json::to_value(f).expect("ForceSample serializes")).collect();
        let diagnostics =
            out.diagnostics.iter().map(|d| serde_json::to_value(d).expect("StepDiagnostics serializes")).collect();
        Ok(Recording {
            run: run_metadata(out, input),
            golden: input.golden.clone(),
            force_times: out.forces.iter().map(|f| log_time(f.t)).collect(),
            force,
            diagnostics,
            attachments: vec![attachment_of(input)],
        })
    }

    /// One numeric series: `force.<key>` or `diagnostics.<key>` (a `/`-separated JSON pointer
    /// below the message, e.g. `diagnostics.momentum/residual`).
    pub fn series(&self, field: &str) -> Result<Vec<f64>, String> {
        let (topic, key) = field.split_once('.').ok_or_else(|| format!("field '{field}' has no topic"))?;
        let messages = match topic {
            "force" => &self.force,
            "diagnostics" => &self.diagnostics,
            _ => return Err(format!("field '{field}': unknown topic '{topic}'")),
        };
        let pointer = format!("/{key}");
        messages
            .iter()
            .enumerate()
            .map(|(k, m)| {
                m.pointer(&pointer)
                    .and_then(Value::as_f64)
                    .ok_or_else(|| format!("{field} missing or not a number in message {k}"))
            })
            .collect()
    }
}

/// Simulation time (s) as an MCAP log time (ns).
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// A run we can store: every number finite (the solver already stops at the first non-finite
/// value; this is the recorder's own chokepoint).
pub fn check_storable(out: &RunOutput) -> Result<(), RecordingError> {
    if out.forces.is_empty() {
        return Err(RecordingError::Refused("the run has no steps".into()));
    }
    if out.forces.len() != out.diagnostics.len() {
        return Err(RecordingError::Refused(format!(
            "{} force samples but {} diagnostics (set record.diagnostics = true)",
            out.forces.len(),
            out.diagnostics.len()
        )));
    }
    for f in &out.forces {
        for (name, v) in [
            ("t", f.t),
            ("fx", f.fx),
            ("fy", f.fy),
            ("fx_line", f.fx_line),
            ("fy_line", f.fy_line),
            ("max_stress", f.max_stress),
        ] {
            if !v.is_finite() {
                return Err(RecordingError::Refused(format!("non-finite force.{name} = {v} at t = {} s", f.t)));
            }
        }
        if f.t < 0.0 {
            return Err(RecordingError::Refused(format!("negative time {} s", f.t)));
        }
    }
    for d in &out.diagnostics {
        let v = serde_json::to_value(d).expect("StepDiagnostics serializes");
        if let Some(path) = first_non_finite(&v, String::new()) {
            return Err(RecordingError::Refused(format!("non-finite diagnostics{path} at t = {} s", d.t)));
        }
    }
    Ok(())
}

/// serde_json turns NaN and infinities into `null`; find the first such value.
fn first_non_finite(v: &Value, path: String) -> Option<String> {
    match v {
        Value::Null => Some(path),
        Value::Array(a) => a.iter().enumerate().find_map(|(k, x)| first_non_finite(x, format!("{path}[{k}]"))),
        Value::Object(o) => o.iter().find_map(|(k, x)| first_non_finite(x, format!("{path}.{k}"))),
        _ => None,
    }
}

fn run_metadata(out: &RunOutput, input: &RecordingInput) -> BTreeMap<String, String> {
    let scene_toml = input.scene.to_toml();
    let p = &input.provenance;
    let mut m = BTreeMap::new();
    m.insert("format".into(), FORMAT.into());
    m.insert("solver_version".into(), p.solver_version.clone());
    m.insert("git_commit".into(), p.git_commit.clone().unwrap_or_else(|| "unknown".into()));
    m.insert("build_profile".into(), p.build_profile.clone());
    m.insert("created_utc".into(), p.created_utc.clone());
    m.insert("settings_hash".into(), settings_hash(&scene_toml));
    m.insert("scene_toml".into(), scene_toml);
    m.insert("scene_source".into(), input.scene_file.as_ref().map_or("built-in default".into(), |f| f.name.clone()));
    m.insert("overrides".into(), serde_json::to_string(input.overrides).expect("strings serialize"));
    m.insert("summary".into(), serde_json::to_string(&out.summary).expect("summary serializes"));
    m
}

fn attachment_of(input: &RecordingInput) -> SceneFile {
    input.scene_file.clone().unwrap_or_else(|| SceneFile { name: "scene.toml".into(), text: input.scene.to_toml() })
}

/// A JSON schema for an example message: types inferred from the values, with descriptions.
fn schema_of(title: &str, example: &Value, describe: &dyn Fn(&str) -> Option<&'static str>) -> Value {
    fn infer(v: &Value, path: &str, describe: &dyn Fn(&str) -> Option<&'static str>) -> Value {
        let mut s = match v {
            Value::Bool(_) => serde_json::json!({"type": "boolean"}),
            Value::Number(n) if n.is_u64() || n.is_i64() => serde_json::json!({"type": "integer"}),
            Value::Number(_) => serde_json::json!({"type": "number"}),
            Value::String(_) => serde_json::json!({"type": "string"}),
            Value::Array(_) => serde_json::json!({"type": "array", "items": {"type": "number"}}),
            Value::Object(o) => {
                let props: serde_json::Map<String, Value> =
                    o.iter().map(|(k, x)| (k.clone(), infer(x, &format!("{path}{k}."), describe))).collect();
                serde_json::json!({"type": "object", "properties": props})
            }
            Value::Null => serde_json::json!({}),
        };
        if let Some(d) = describe(path.trim_end_matches('.')) {
            s["description"] = Value::String(d.into());
        }
        s
    }
    let mut s = infer(example, "", describe);
    s["title"] = Value::String(title.into());
    s["$schema"] = Value::String("https://json-schema.org/draft/2020-12/schema".into());
    s
}

fn describe_force(key: &str) -> Option<&'static str> {
    Some(match key {
        "t" => "simulation time (s)",
        "dt" => "time step of this step (s)",
        "rejected" => {
            "attempts at this step the adaptive time step rejected (dt, reason, residual), each retried with dt halved"
        }
        "fx" => "force along the drift by the mask reaction, method (a) (N)",
        "fy" => "force across the drift by the mask reaction (N)",
        "fx_line" => "force along the drift by the face line, method (b) (N)",
        "fy_line" => "force across the drift by the face line (N)",
        "max_stress" => "largest compressive -sigma_xx next to the structure (N/m)",
        _ => return None,
    })
}

fn describe_diagnostics(key: &str) -> Option<&'static str> {
    Some(match key {
        "t" => "simulation time (s)",
        "dt" => "time step of this step (s)",
        "rejected" => {
            "attempts at this step the adaptive time step rejected (dt, reason, residual), each retried with dt halved"
        }
        "momentum.pseudo_iterations" => "pseudo-time iterations of the momentum solve",
        "momentum.residual" => "final scaled nonlinear residual (m/s)",
        "momentum.max_sweeps" => "largest SOR sweep count of one linear solve (0 for the direct solver)",
        "particle_volume" => "ice volume on the particles (m^3)",
        "grid_volume" => "ice volume on the grid (m^3)",
        "outflow_volume" => "ice volume that has left through the open edges so far (m^3)",
        "particle_area" => "total particle area (m^2)",
        "times" => "wall-clock seconds per stage of the step",
        _ => return None,
    })
}

/// Encode a run as MCAP bytes. Refuses a run with a non-finite value or no steps.
pub fn encode(out: &RunOutput, input: &RecordingInput) -> Result<Vec<u8>, RecordingError> {
    encode_with_channels(out, input, &[])
}

/// A JSON channel beside `/force` and `/diagnostics` (e.g. the `foxglove.Grid` field snapshots
/// of `icepic-viz`): its topic, schema (a JSON schema) and messages with their log times (ns).
/// [`decode`] skips such channels; [`read_channel`] reads one back.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtraChannel {
    pub topic: String,
    pub schema_name: String,
    pub schema: Value,
    pub messages: Vec<(u64, Value)>,
}

/// [`encode`] with extra JSON channels; their messages are interleaved with the steps' by log
/// time (a message at time t is written after the step at t).
pub fn encode_with_channels(
    out: &RunOutput,
    input: &RecordingInput,
    extra: &[ExtraChannel],
) -> Result<Vec<u8>, RecordingError> {
    let rec = Recording::from_run(out, input)?;
    encode_recording_with(&rec, extra).map_err(|e| RecordingError::Refused(format!("MCAP writer: {e}")))
}

/// The messages (log time in ns, JSON value) of one topic, in file order; empty when the file
/// has no such channel.
pub fn read_channel(buf: &[u8], topic: &str) -> Result<Vec<(u64, Value)>, String> {
    let mut channel = None;
    let mut out = Vec::new();
    let opts = enumset::EnumSet::only(mcap::read::Options::ValidateChunkCrcs);
    let records =
        mcap::read::ChunkFlattener::new_with_options(buf, opts).map_err(|e| format!("not a valid MCAP file: {e}"))?;
    for r in records {
        use mcap::records::Record;
        match r.map_err(|e| format!("corrupt or truncated MCAP file: {e}"))? {
            Record::Channel(c) if c.topic == topic => channel = Some(c.id),
            Record::Message { header, data } if Some(header.channel_id) == channel => {
                let value: Value = serde_json::from_slice(&data)
                    .map_err(|e| format!("{topic} message {} is not JSON: {e}", header.sequence))?;
                out.push((header.log_time, value));
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Encode a recording (from a run, or read back and edited) as MCAP bytes.
pub fn encode_recording(rec: &Recording) -> Result<Vec<u8>, mcap::McapError> {
    encode_recording_with(rec, &[])
}

/// [`encode_recording`] with extra JSON channels (see [`encode_with_channels`]).
pub fn encode_recording_with(rec: &Recording, extra: &[ExtraChannel]) -> Result<Vec<u8>, mcap::McapError> {
    let options = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .profile("")
        .library(format!("icepic {} ({FORMAT})", icepic_solver::VERSION));
    let mut w = options.create(Cursor::new(Vec::new()))?;
    let force_schema = schema_of("icepic.ForceSample", &rec.force[0], &describe_force);
    let diag_schema = schema_of("icepic.StepDiagnostics", &rec.diagnostics[0], &describe_diagnostics);
    let fs = w.add_schema("icepic.ForceSample", "jsonschema", &serde_json::to_vec(&force_schema).expect("json"))?;
    let ds = w.add_schema("icepic.StepDiagnostics", "jsonschema", &serde_json::to_vec(&diag_schema).expect("json"))?;
    let fc = w.add_channel(fs, FORCE_TOPIC, "json", &BTreeMap::new())?;
    let dc = w.add_channel(ds, DIAGNOSTICS_TOPIC, "json", &BTreeMap::new())?;
    let mut extra_ids = Vec::with_capacity(extra.len());
    for e in extra {
        let sid = w.add_schema(&e.schema_name, "jsonschema", &serde_json::to_vec(&e.schema).expect("json"))?;
        extra_ids.push(w.add_channel(sid, &e.topic, "json", &BTreeMap::new())?);
    }
    let mut next = vec![0usize; extra.len()];
    let mut write_extra = |w: &mut mcap::Writer<Cursor<Vec<u8>>>, until: u64| -> Result<(), mcap::McapError> {
        for (c, e) in extra.iter().enumerate() {
            while let Some((time, msg)) = e.messages.get(next[c]).filter(|(t, _)| *t <= until) {
                next[c] += 1;
                let header = mcap::records::MessageHeader {
                    channel_id: extra_ids[c],
                    sequence: next[c] as u32,
                    log_time: *time,
                    publish_time: *time,
                };
                w.write_to_known_channel(&header, &serde_json::to_vec(msg).expect("json"))?;
            }
        }
        Ok(())
    };
    for (k, ((f, d), &time)) in rec.force.iter().zip(&rec.diagnostics).zip(&rec.force_times).enumerate() {
        let sequence = (k + 1) as u32;
        for (channel_id, msg) in [(fc, f), (dc, d)] {
            let header = mcap::records::MessageHeader { channel_id, sequence, log_time: time, publish_time: time };
            w.write_to_known_channel(&header, &serde_json::to_vec(msg).expect("json"))?;
        }
        write_extra(&mut w, time)?;
    }
    write_extra(&mut w, u64::MAX)?;
    w.write_metadata(&mcap::records::Metadata { name: RUN_METADATA.into(), metadata: rec.run.clone() })?;
    if let Some(g) = &rec.golden {
        w.write_metadata(&mcap::records::Metadata { name: GOLDEN_METADATA.into(), metadata: g.clone() })?;
    }
    for a in &rec.attachments {
        w.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: a.name.clone(),
            media_type: "application/toml".into(),
            data: std::borrow::Cow::Borrowed(a.text.as_bytes()),
        })?;
    }
    w.finish()?;
    Ok(w.into_inner().into_inner())
}

/// Write `bytes` to `path` atomically: into a temporary file in the same folder, synced, then
/// renamed over `path`. On any failure the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RecordingError> {
    use std::io::Write;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| RecordingError::file(path, "not a file name"))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        RecordingError::file(path, format!("writing through {}: {e}", tmp.display()))
    })
}

/// Encode and write atomically: a refused run writes nothing.
pub fn write(path: &Path, out: &RunOutput, input: &RecordingInput) -> Result<(), RecordingError> {
    let bytes = encode(out, input)?;
    write_atomic(path, &bytes)
}

/// Read and fully check a recording; every error names the file.
pub fn read(path: &Path) -> Result<Recording, RecordingError> {
    let bytes = std::fs::read(path).map_err(|e| RecordingError::file(path, format!("cannot read: {e}")))?;
    decode(&bytes).map_err(|reason| RecordingError::file(path, reason))
}

/// Decode and check MCAP bytes as an icepic recording.
pub fn decode(buf: &[u8]) -> Result<Recording, String> {
    if buf.is_empty() {
        return Err("empty file (not an MCAP file)".into());
    }
    check_crcs(buf)?;
    let mut run = None;
    let mut golden = None;
    let mut attachments = Vec::new();
    let mut channels: BTreeMap<u16, String> = BTreeMap::new();
    let mut force = Vec::new();
    let mut diagnostics = Vec::new();
    let mut force_times = Vec::new();
    let mut diag_times = Vec::new();
    let opts = enumset::EnumSet::only(mcap::read::Options::ValidateChunkCrcs);
    let records =
        mcap::read::ChunkFlattener::new_with_options(buf, opts).map_err(|e| format!("not a valid MCAP file: {e}"))?;
    for r in records {
        let r = r.map_err(|e| format!("corrupt or truncated MCAP file: {e}"))?;
        use mcap::records::Record;
        match r {
            Record::Channel(c) => {
                channels.insert(c.id, c.topic.clone());
            }
            Record::Message { header, data } => {
                let topic = channels
                    .get(&header.channel_id)
                    .ok_or_else(|| format!("message on unknown channel {}", header.channel_id))?;
                let value: Value = serde_json::from_slice(&data)
                    .map_err(|e| format!("{topic} message {} is not JSON: {e}", header.sequence))?;
                match topic.as_str() {
                    FORCE_TOPIC => {
                        force_times.push(header.log_time);
                        force.push(value);
                    }
                    DIAGNOSTICS_TOPIC => {
                        diag_times.push(header.log_time);
                        diagnostics.push(value);
                    }
                    _ => {}
                }
            }
            Record::Metadata(m) if m.name == RUN_METADATA => run = Some(m.metadata),
            Record::Metadata(m) if m.name == GOLDEN_METADATA => golden = Some(m.metadata),
            Record::Attachment { header, data, .. } => {
                let text = String::from_utf8(data.into_owned())
                    .map_err(|_| format!("attachment {} is not UTF-8", header.name))?;
                attachments.push(SceneFile { name: header.name, text });
            }
            _ => {}
        }
    }
    let run = run.ok_or_else(|| format!("no '{RUN_METADATA}' metadata record (not an icepic recording)"))?;
    match run.get("format") {
        Some(f) if f == FORMAT => {}
        other => return Err(format!("format {other:?}, expected {FORMAT:?}")),
    }
    for key in ["scene_toml", "solver_version", "settings_hash"] {
        if !run.contains_key(key) {
            return Err(format!("'{RUN_METADATA}' metadata lacks '{key}'"));
        }
    }
    if settings_hash(&run["scene_toml"]) != run["settings_hash"] {
        return Err("settings_hash does not match the stored scene".into());
    }
    let scene = Scene::from_toml(&run["scene_toml"]).map_err(|e| format!("stored scene does not parse: {e}"))?;
    if force.is_empty() {
        return Err(format!("no {FORCE_TOPIC} messages"));
    }
    if scene.time.adaptive {
        // An adaptive run's step count is known only at its end: it must reach the duration.
        let last = force.last().and_then(|f| f["t"].as_f64()).unwrap_or(0.0);
        if (last - scene.time.duration).abs() > 1e-9 * scene.time.duration {
            return Err(format!(
                "{FORCE_TOPIC} ends at t = {last} s, but the stored adaptive scene runs to {} s (truncated?)",
                scene.time.duration
            ));
        }
    } else if force.len() != scene.steps() {
        return Err(format!(
            "{} {FORCE_TOPIC} messages, but the stored scene has {} steps (truncated?)",
            force.len(),
            scene.steps()
        ));
    }
    if diagnostics.len() != force.len() || diag_times != force_times {
        return Err(format!(
            "{} {DIAGNOSTICS_TOPIC} messages do not match the {} {FORCE_TOPIC} messages",
            diagnostics.len(),
            force.len()
        ));
    }
    if force_times.windows(2).any(|w| w[1] <= w[0]) {
        return Err("force log times are not increasing".into());
    }
    Ok(Recording { run, golden, force_times, force, diagnostics, attachments })
}

/// The footer's summary CRC and the data-end record's data-section CRC (CRC-32 as the MCAP
/// spec, via crc32fast, which the mcap crate also uses).
fn check_crcs(buf: &[u8]) -> Result<(), String> {
    let footer = mcap::read::footer(buf).map_err(|e| format!("not a complete MCAP file (truncated?): {e}"))?;
    let summary_start = footer.summary_start as usize;
    // Data End record: opcode (1), length (8), data_section_crc (4), just before the summary.
    if summary_start < 8 + 13 || summary_start > buf.len() {
        return Err("no summary section (not written by icepic)".into());
    }
    let data_end = &buf[summary_start - 13..summary_start];
    if data_end[0] != 0x0F {
        return Err("no data-end record before the summary (corrupt)".into());
    }
    let stored = u32::from_le_bytes(data_end[9..13].try_into().expect("4 bytes"));
    let computed = crc32fast::hash(&buf[..summary_start - 13]);
    if stored != 0 && stored != computed {
        return Err(format!(
            "data section CRC mismatch (stored {stored:08x}, computed {computed:08x}): the file is corrupt"
        ));
    }
    if footer.summary_crc != 0 {
        let computed = crc32fast::hash(&buf[summary_start..buf.len() - 8 - 4]);
        if computed != footer.summary_crc {
            return Err(format!(
                "summary CRC mismatch (stored {:08x}, computed {computed:08x}): the file is corrupt",
                footer.summary_crc
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use icepic_solver::{ForceSample, StepDiagnostics};

    fn tiny_output(n: usize) -> RunOutput {
        let forces = (1..=n)
            .map(|k| {
                let t = k as f64 * 0.1;
                ForceSample {
                    t,
                    fx: 0.1 + 0.2 * t,
                    fy: -0.0,
                    fx_line: 1e-300 * t,
                    fy_line: 5e-324,
                    max_stress: 1.7976931348623157e308 * (t / 10.0),
                }
            })
            .collect::<Vec<_>>();
        let diagnostics = forces
            .iter()
            .enumerate()
            .map(|(k, f)| StepDiagnostics { step: k + 1, t: f.t, particle_volume: 1.0 / 3.0, ..Default::default() })
            .collect();
        RunOutput { forces, diagnostics, summary: Default::default() }
    }

    fn tiny_scene(n: usize) -> Scene {
        Scene::default()
            .with_override("time.dt=0.1")
            .unwrap()
            .with_override(&format!("time.duration={}", n as f64 * 0.1))
            .unwrap()
    }

    fn input(scene: &Scene) -> RecordingInput<'_> {
        RecordingInput { scene, scene_file: None, overrides: &[], provenance: Provenance::current(), golden: None }
    }

    #[test]
    fn values_read_back_bit_for_bit() {
        let (out, scene) = (tiny_output(7), tiny_scene(7));
        let bytes = encode(&out, &input(&scene)).unwrap();
        let rec = decode(&bytes).unwrap();
        for (field, get) in [
            ("force.fx", (|f: &ForceSample| f.fx) as fn(&ForceSample) -> f64),
            ("force.fy", |f| f.fy),
            ("force.fx_line", |f| f.fx_line),
            ("force.fy_line", |f| f.fy_line),
            ("force.max_stress", |f| f.max_stress),
            ("force.t", |f| f.t),
        ] {
            let got = rec.series(field).unwrap();
            let want: Vec<u64> = out.forces.iter().map(|f| get(f).to_bits()).collect();
            assert_eq!(got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), want, "{field}");
        }
        assert_eq!(rec.force_times[0], 100_000_000, "log time is simulation time in ns");
        assert_eq!(
            rec,
            Recording::from_run(&out, &input(&scene))
                .map(|mut r| {
                    r.run = rec.run.clone();
                    r
                })
                .unwrap()
        );
    }

    #[test]
    fn non_finite_run_is_refused_and_writes_nothing() {
        let mut out = tiny_output(3);
        out.forces[1].fx = f64::NAN;
        let scene = tiny_scene(3);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        let err = write(&path, &out, &input(&scene)).unwrap_err();
        assert!(err.to_string().contains("non-finite force.fx"), "{err}");
        assert!(!path.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no temporary file left");
    }

    #[test]
    fn settings_hash_is_fnv1a_64() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(settings_hash(""), "fnv1a64:cbf29ce484222325");
        assert_eq!(settings_hash("a"), "fnv1a64:af63dc4c8601ec8c");
    }

    #[test]
    fn utc_now_has_rfc3339_shape() {
        let s = utc_now();
        assert_eq!(s.len(), 20, "{s}");
        assert!(s.starts_with("20") && s.ends_with('Z'), "{s}");
    }
}
