//! Reading a run file, checking everything it can on the way in: magic at both ends, chunk
//! CRCs, the data-section CRC, the schemas and channels, one message per step on both channels,
//! and the metadata.

use std::collections::BTreeMap;
use std::path::Path;

use icepic_solver::Scene;
use serde_json::Value;

use super::format::{
    DecodeError, Recording, RecordingError, SceneFile, DIAGNOSTICS_TOPIC, FORCE_TOPIC, FORMAT, GOLDEN_METADATA,
    RUN_METADATA,
};
use super::provenance::settings_hash;

/// The messages (log time in ns, JSON value) of one topic, in file order; empty when the file
/// has no such channel.
pub fn read_channel(buf: &[u8], topic: &str) -> Result<Vec<(u64, Value)>, DecodeError> {
    let mut channel = None;
    let mut out = Vec::new();
    let opts = enumset::EnumSet::only(mcap::read::Options::ValidateChunkCrcs);
    let records = mcap::read::ChunkFlattener::new_with_options(buf, opts).map_err(DecodeError::NotMcap)?;
    for r in records {
        use mcap::records::Record;
        match r.map_err(DecodeError::Corrupt)? {
            Record::Channel(c) if c.topic == topic => channel = Some(c.id),
            Record::Message { header, data } if Some(header.channel_id) == channel => {
                let value: Value = serde_json::from_slice(&data).map_err(|source| DecodeError::MessageNotJson {
                    topic: topic.to_string(),
                    sequence: header.sequence,
                    source,
                })?;
                out.push((header.log_time, value));
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Read and fully check a recording; every error names the file.
pub fn read(path: &Path) -> Result<Recording, RecordingError> {
    let bytes = std::fs::read(path).map_err(|source| RecordingError::Read { path: path.to_path_buf(), source })?;
    decode(&bytes).map_err(|source| RecordingError::Decode { path: path.to_path_buf(), source: Box::new(source) })
}

/// Decode and check MCAP bytes as an icepic recording.
pub fn decode(buf: &[u8]) -> Result<Recording, DecodeError> {
    if buf.is_empty() {
        return Err(DecodeError::Empty);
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
    let records = mcap::read::ChunkFlattener::new_with_options(buf, opts).map_err(DecodeError::NotMcap)?;
    for r in records {
        let r = r.map_err(DecodeError::Corrupt)?;
        use mcap::records::Record;
        match r {
            Record::Channel(c) => {
                channels.insert(c.id, c.topic.clone());
            }
            Record::Message { header, data } => {
                let topic = channels.get(&header.channel_id).ok_or(DecodeError::UnknownChannel(header.channel_id))?;
                let value: Value = serde_json::from_slice(&data).map_err(|source| DecodeError::MessageNotJson {
                    topic: topic.clone(),
                    sequence: header.sequence,
                    source,
                })?;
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
                    .map_err(|_| DecodeError::AttachmentNotUtf8 { name: header.name.clone() })?;
                attachments.push(SceneFile { name: header.name, text });
            }
            _ => {}
        }
    }
    let run = run.ok_or(DecodeError::NoRunMetadata)?;
    match run.get("format") {
        Some(f) if f == FORMAT => {}
        other => return Err(DecodeError::Format { found: other.cloned() }),
    }
    for key in ["scene_toml", "solver_version", "settings_hash"] {
        if !run.contains_key(key) {
            return Err(DecodeError::MissingRunKey(key));
        }
    }
    if settings_hash(&run["scene_toml"]) != run["settings_hash"] {
        return Err(DecodeError::HashMismatch);
    }
    let scene = Scene::from_toml(&run["scene_toml"]).map_err(|e| DecodeError::StoredScene(Box::new(e)))?;
    if force.is_empty() {
        return Err(DecodeError::NoForce);
    }
    if scene.time.adaptive {
        // An adaptive run's step count is known only at its end: it must reach the duration.
        let last = force.last().and_then(|f| f["t"].as_f64()).unwrap_or(0.0);
        if (last - scene.time.duration).abs() > 1e-9 * scene.time.duration {
            return Err(DecodeError::AdaptiveTruncated { last, duration: scene.time.duration });
        }
    } else if force.len() != scene.steps() {
        return Err(DecodeError::StepCount { messages: force.len(), steps: scene.steps() });
    }
    // A scene with record.diagnostics = false is recorded without the channel.
    let expected = if scene.record.diagnostics { force.len() } else { 0 };
    if diagnostics.len() != expected || (expected > 0 && diag_times != force_times) {
        return Err(DecodeError::DiagnosticsCount {
            diagnostics: diagnostics.len(),
            force: force.len(),
            recorded: scene.record.diagnostics,
        });
    }
    if force_times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(DecodeError::TimesNotIncreasing);
    }
    Ok(Recording { run, golden, force_times, force, diagnostics, attachments })
}

/// The footer's summary CRC and the data-end record's data-section CRC (CRC-32 as the MCAP
/// spec, via crc32fast, which the mcap crate also uses).
fn check_crcs(buf: &[u8]) -> Result<(), DecodeError> {
    let footer = mcap::read::footer(buf).map_err(DecodeError::NoFooter)?;
    let summary_start = footer.summary_start as usize;
    // Data End record: opcode (1), length (8), data_section_crc (4), just before the summary.
    if summary_start < 8 + 13 || summary_start > buf.len() {
        return Err(DecodeError::NoSummary);
    }
    let data_end = &buf[summary_start - 13..summary_start];
    if data_end[0] != 0x0F {
        return Err(DecodeError::NoDataEnd);
    }
    let stored = u32::from_le_bytes(data_end[9..13].try_into().expect("4 bytes"));
    let computed = crc32fast::hash(&buf[..summary_start - 13]);
    if stored != 0 && stored != computed {
        return Err(DecodeError::DataCrc { stored, computed });
    }
    if footer.summary_crc != 0 {
        let computed = crc32fast::hash(&buf[summary_start..buf.len() - 8 - 4]);
        if computed != footer.summary_crc {
            return Err(DecodeError::SummaryCrc { stored: footer.summary_crc, computed });
        }
    }
    Ok(())
}
