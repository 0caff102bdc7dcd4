//! A run as an MCAP file: the force history and the per-step diagnostics as JSON messages, the
//! resolved scene and the provenance as metadata, the scene file as an attachment.
//!
//! Layout (format `icepic-run/1`):
//! - channel `/force`, schema `icepic.ForceSample` (jsonschema): one message per step with
//!   `t, fx, fy, fx_line, fy_line, max_stress` (s, N, N/m), as [`icepic_solver::ForceSample`];
//! - channel `/diagnostics`, schema `icepic.StepDiagnostics`: one message per step, the serde
//!   form of [`icepic_solver::StepDiagnostics`] (pseudo-iterations, SOR sweeps, residual history,
//!   ice volume and area, outflow, ridging, wall-clock stage times); absent when the scene has
//!   `record.diagnostics = false` (the summary in the metadata is computed from them either way);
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
//! schemas and channels, one message per step on both channels (none on `/diagnostics` for a
//! scene that does not record them), and the metadata. Any failure
//! is a [`RecordingError`] naming the file.
//!
//! The code: `write.rs` (the storable check and the encoding, [`encode`]), `read.rs` (decoding
//! and every check on the way in, [`decode`]), `schema.rs` (the JSON schemas of `/force` and
//! `/diagnostics`), `provenance.rs` ([`Provenance`], [`settings_hash`]), [`fields`] (the field
//! snapshots as `foxglove.Grid` messages) and [`capture`] (the run loop of `icepic run` that
//! captures them).

pub mod capture;
pub mod fields;
mod format;
mod provenance;
mod read;
mod reference;
mod schema;
mod write;

use icepic_solver::{ForceSample, RunOutput};
use serde_json::Value;

pub use format::*;
pub use provenance::{git_commit, settings_hash, utc_now, Provenance};
pub use read::{decode, read, read_channel};
pub use reference::run_file_reference_markdown;
pub use schema::UndescribedKey;
pub use write::{
    check_storable, encode, encode_recording, encode_recording_with, encode_with_channels, write, ExtraChannel,
};

/// A numeric series asked of a [`Recording`] that it does not have.
#[derive(Debug, thiserror::Error)]
pub enum SeriesError {
    #[error("/force message {index}: {source}")]
    Force { index: usize, source: serde_json::Error },
    #[error("field '{field}' has no topic")]
    NoTopic { field: String },
    #[error("field '{field}': unknown topic '{topic}'")]
    UnknownTopic { field: String, topic: String },
    #[error("{field} missing or not a number in message {index}")]
    Missing { field: String, index: usize },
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
        let diagnostics = if input.scene.record.diagnostics {
            out.diagnostics.iter().map(|d| serde_json::to_value(d).expect("StepDiagnostics serializes")).collect()
        } else {
            Vec::new()
        };
        Ok(Recording {
            run: write::run_metadata(out, input),
            golden: input.golden.clone(),
            force_times: out.forces.iter().map(|f| log_time(f.t)).collect(),
            force,
            diagnostics,
            attachments: vec![write::attachment_of(input)],
        })
    }

    /// The `/force` messages as force samples.
    pub fn forces(&self) -> Result<Vec<ForceSample>, SeriesError> {
        self.force
            .iter()
            .enumerate()
            .map(|(index, v)| serde_json::from_value(v.clone()).map_err(|source| SeriesError::Force { index, source }))
            .collect()
    }

    /// One numeric series: `force.<key>` or `diagnostics.<key>` (a `/`-separated JSON pointer
    /// below the message, e.g. `diagnostics.momentum/residual`).
    pub fn series(&self, field: &str) -> Result<Vec<f64>, SeriesError> {
        let (topic, key) = field.split_once('.').ok_or_else(|| SeriesError::NoTopic { field: field.into() })?;
        let messages = match topic {
            "force" => &self.force,
            "diagnostics" => &self.diagnostics,
            _ => return Err(SeriesError::UnknownTopic { field: field.into(), topic: topic.into() }),
        };
        let pointer = format!("/{key}");
        messages
            .iter()
            .enumerate()
            .map(|(index, m)| {
                m.pointer(&pointer)
                    .and_then(Value::as_f64)
                    .ok_or_else(|| SeriesError::Missing { field: field.into(), index })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use icepic_solver::{ForceSample, Scene, StepDiagnostics};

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
    fn a_scene_without_diagnostics_is_recorded_without_the_diagnostics_channel() {
        let out = tiny_output(4);
        let scene = tiny_scene(4).with_override("record.diagnostics=false").unwrap();
        let bytes = encode(&out, &input(&scene)).unwrap();
        assert!(read_channel(&bytes, DIAGNOSTICS_TOPIC).unwrap().is_empty(), "no /diagnostics messages");
        let rec = decode(&bytes).unwrap();
        assert!(rec.diagnostics.is_empty());
        assert_eq!(rec.series("force.fx").unwrap().len(), 4);
        // The summary is still that of the whole run (it is computed from the diagnostics).
        assert_eq!(rec.run["summary"], serde_json::to_string(&out.summary).unwrap());
        // A file that lacks the channel while its scene asks for it is refused.
        let with = tiny_scene(4);
        let mut r = Recording::from_run(&out, &input(&with)).unwrap();
        r.diagnostics.clear();
        assert!(decode(&encode_recording(&r).unwrap()).is_err());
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
}
