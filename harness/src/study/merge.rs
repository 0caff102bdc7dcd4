//! Collecting a study's result files from one or more folders (a local run, or the per-shard
//! folders of a cluster job): every `scene-*.json`, the `plan.json` that says what the whole
//! study contains, and the `shard-*.json` timing records. A scene found twice must have the
//! same result (wall time aside).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::plan::Shard;
use super::run::{read_result, PlanFile, SceneResult, PLAN_KIND};

/// The record a shard writes when it has finished.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardRecord {
    pub kind: String,
    pub shard: Shard,
    pub scenes: usize,
    pub ran: usize,
    pub skipped: usize,
    pub wall_seconds: f64,
    /// Sum of the scenes' own wall times (s).
    pub scene_seconds: f64,
    pub threads: usize,
    pub host: String,
}

pub const SHARD_KIND: &str = "icepic.study.shard";

pub fn shard_file_name(shard: Shard) -> String {
    format!("shard-{}-of-{}.json", shard.index, shard.count)
}

/// Everything found under some folders.
#[derive(Debug, Clone, Default)]
pub struct Collected {
    pub plan: Option<PlanFile>,
    /// By key.
    pub results: BTreeMap<String, SceneResult>,
    pub shards: Vec<ShardRecord>,
    pub files: usize,
}

/// Why study folders cannot be merged; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("{}: not a folder", .0.display())]
    NotAFolder(PathBuf),
    #[error("{}: {source}", .path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}: {source}", .path.display())]
    Json { path: PathBuf, source: serde_json::Error },
    #[error("{}: not a study result", .0.display())]
    NotAResult(PathBuf),
    #[error("{}: a different result for scene {key} was already found", .path.display())]
    Conflict { path: PathBuf, key: String },
    #[error("{}: not a study plan", .0.display())]
    NotAPlan(PathBuf),
    #[error("{}: a different study's plan (the folders mix two studies)", .0.display())]
    MixedStudies(PathBuf),
}

/// Walk `dirs` (and their sub-folders, three levels deep) for study files.
pub fn collect(dirs: &[PathBuf]) -> Result<Collected, MergeError> {
    let mut c = Collected::default();
    for d in dirs {
        if !d.is_dir() {
            return Err(MergeError::NotAFolder(d.clone()));
        }
        walk(d, 0, &mut c)?;
    }
    c.shards.sort_by_key(|s| (s.shard.count, s.shard.index));
    Ok(c)
}

fn walk(dir: &Path, depth: usize, c: &mut Collected) -> Result<(), MergeError> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| MergeError::Io { path: dir.to_path_buf(), source })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("").to_string();
        if p.is_dir() {
            if depth < 3 {
                walk(&p, depth + 1, c)?;
            }
        } else if name.starts_with("scene-") && name.ends_with(".json") {
            let r = read_result(&p).ok_or_else(|| MergeError::NotAResult(p.clone()))?;
            c.files += 1;
            if let Some(old) = c.results.get(&r.key) {
                if !old.same_result(&r) {
                    return Err(MergeError::Conflict { path: p.clone(), key: r.key.clone() });
                }
            } else {
                c.results.insert(r.key.clone(), r);
            }
        } else if name == "plan.json" {
            let text = std::fs::read_to_string(&p).map_err(|source| MergeError::Io { path: p.clone(), source })?;
            let plan: PlanFile =
                serde_json::from_str(&text).map_err(|source| MergeError::Json { path: p.clone(), source })?;
            if plan.kind != PLAN_KIND {
                return Err(MergeError::NotAPlan(p.clone()));
            }
            match &c.plan {
                Some(old) if old.scenes != plan.scenes => return Err(MergeError::MixedStudies(p.clone())),
                Some(_) => {}
                None => c.plan = Some(plan),
            }
        } else if name.starts_with("shard-") && name.ends_with(".json") {
            let text = std::fs::read_to_string(&p).map_err(|source| MergeError::Io { path: p.clone(), source })?;
            if let Ok(s) = serde_json::from_str::<ShardRecord>(&text) {
                if s.kind == SHARD_KIND && !c.shards.iter().any(|o| o.shard == s.shard) {
                    c.shards.push(s);
                }
            }
        }
    }
    Ok(())
}
