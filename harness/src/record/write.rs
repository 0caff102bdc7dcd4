//! Writing a run file: the storable check, the MCAP encoding of a run (with optional further
//! JSON channels, interleaved by log time) and the atomic write.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use icepic_solver::RunOutput;
use serde_json::Value;

use super::format::{
    Recording, RecordingError, RecordingInput, SceneFile, DIAGNOSTICS_TOPIC, FORCE_TOPIC, FORMAT, GOLDEN_METADATA,
    RUN_METADATA,
};
use super::provenance::settings_hash;
use super::schema::{describe_diagnostics, describe_force, schema_of};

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

pub(super) fn run_metadata(out: &RunOutput, input: &RecordingInput) -> BTreeMap<String, String> {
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

pub(super) fn attachment_of(input: &RecordingInput) -> SceneFile {
    input.scene_file.clone().unwrap_or_else(|| SceneFile { name: "scene.toml".into(), text: input.scene.to_toml() })
}

/// Encode a run as MCAP bytes. Refuses a run with a non-finite value or no steps.
pub fn encode(out: &RunOutput, input: &RecordingInput) -> Result<Vec<u8>, RecordingError> {
    encode_with_channels(out, input, &[])
}

/// A JSON channel beside `/force` and `/diagnostics` (e.g. the `foxglove.Grid` field snapshots
/// of [`super::fields`]): its topic, schema (a JSON schema) and messages with their log times (ns).
/// [`super::decode`] skips such channels; [`super::read_channel`] reads one back.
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
    let fs = w.add_schema("icepic.ForceSample", "jsonschema", &serde_json::to_vec(&force_schema).expect("json"))?;
    // No /diagnostics channel for a scene with record.diagnostics = false.
    let ds = match rec.diagnostics.first() {
        Some(d) => {
            let diag_schema = schema_of("icepic.StepDiagnostics", d, &describe_diagnostics);
            Some(w.add_schema(
                "icepic.StepDiagnostics",
                "jsonschema",
                &serde_json::to_vec(&diag_schema).expect("json"),
            )?)
        }
        None => None,
    };
    let fc = w.add_channel(fs, FORCE_TOPIC, "json", &BTreeMap::new())?;
    let dc = match ds {
        Some(ds) => Some(w.add_channel(ds, DIAGNOSTICS_TOPIC, "json", &BTreeMap::new())?),
        None => None,
    };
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
    for (k, (f, &time)) in rec.force.iter().zip(&rec.force_times).enumerate() {
        let sequence = (k + 1) as u32;
        let diagnostics = dc.zip(rec.diagnostics.get(k));
        for (channel_id, msg) in std::iter::once((fc, f)).chain(diagnostics) {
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

/// Encode and write atomically: a refused run writes nothing.
pub fn write(path: &Path, out: &RunOutput, input: &RecordingInput) -> Result<(), RecordingError> {
    let bytes = encode(out, input)?;
    Ok(crate::files::write_atomic(path, &bytes)?)
}
